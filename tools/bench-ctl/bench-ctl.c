/*
 * bench-ctl - compute time of one control period (rtd_ctl_step: judgement, supervisor, law,
 * limits) for each model and law, with the arm running: it starts at rest in the middle of every
 * joint's soft range and follows trajectories through random waypoints within the soft limits
 * (the middle half of each joint's soft range; a new one each time the arm has come to rest on
 * the last); the feedback is the previous desired state, so every
 * joint is fresh every period. Each step is timed alone with CLOCK_MONOTONIC; the figures are the
 * fixed histogram's (rtd/tstats.h, 3 % buckets, never optimistic). Periods that planned a new
 * trajectory are reported apart. A report, never a test.
 *
 * Validity: timing starts once the supervisor is in RUN with the ramp-in done; every timed
 * period is then counted by the state the step left the supervisor in (RUN computing the law,
 * RUN repeating the last command, entering, INIT, SOFT_STOP, DISABLED), and a row whose timed
 * periods were not all RUN computing the law, or that had a trajectory refused, prints no
 * figure: an error naming the states, and bench-ctl exits 1. (A figure of a disabled arm times
 * the disabled path: q = 0 is outside the Panda's joint 4 range, so a bench that feeds it
 * measures nothing of the controller.)
 *
 * usage: bench-ctl [--periods N | N] [--urdf NAME:FILE:TIP:LOCKS]... [MODEL...]
 *          default 200000 periods, every model: the compiled-in tables (rtd-ctl's) and each
 *          --urdf robot (read at start-up by rtd/urdf.h; TIP and LOCKS '-' for none; LOCKS
 *          J[=V],...), e.g. --urdf panda:build/robots/panda_description/urdf/panda.urdf:panda_hand:panda_finger_joint1,panda_finger_joint2
 *        bench-ctl --loop [SECONDS] [MODEL] [--urdf ...]  the real loop (rtd/linux/loop.h: clock_nanosleep,
 *          SCHED_FIFO when allowed) at 1 kHz for SECONDS (10) on MODEL (ur5), the drives replaced
 *          by a fake that reports the arm at rest at its start pose: wake-up latency, compute,
 *          receive-to-send, jitter, and the periods per supervisor state
 * Each row ends with the 1-minute load average (/proc/loadavg) when it was done: the machine may
 * be shared. The command line is read by the programs' shared reader (rtd/linux/opts.h): options
 * and words in any order, the first word a count when it is a number (SECONDS with --loop,
 * wherever --loop stands), every other word a model.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../bench/bench-load.h"

#include "rtd/linux/config.h"
#include "rtd/ctl.h"
#include "rtd/linux/loop.h"
#include "rtd/linux/opts.h"
#include "rtd/tstats.h"
#include "rtd/urdf.h"

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static uint64_t rng = 88172645463325252ull;
static double uniform(double lo, double hi)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return lo + (hi - lo) * (double)(rng >> 11) / 9007199254740992.0;
}

static const char *loadavg(void) { return rtd_bench_loadavg(); }

static rtd_ctl_t C;
static rtd_tstats_t S_STEP, S_PLAN;
static const char *const LAWS[] = { "gravity", "pd", "computed_torque", "mit" };

/* Limits the model does not know (rtd/model.h: RTD_LINK_POS_UNKNOWN, qd_max or tau_max 0): what a
 * configuration would give; a benchmark has none, so one turn, 10 rad/s and 10 N m. */
static void fill_unknown_limits(rtd_ctl_params_t *p, const rtd_model_t *m)
{
    for (int j = 0; j < m->n; j++) {
        rtd_ctl_joint_t *J = &p->joint[j];
        const rtd_link_t *L = &m->links[j];
        if (L->flags & RTD_LINK_POS_UNKNOWN) {
            J->lim.q_min = J->q_soft_min = RTD_K(-3.14);
            J->lim.q_max = J->q_soft_max = RTD_K(3.14);
            J->plaus_q_min = RTD_K(-3.64);
            J->plaus_q_max = RTD_K(3.64);
        }
        if (!rtd_gt(L->qd_max, rtd_zero())) {
            J->lim.qd_max = RTD_K(10.0);
            J->traj_qd_max = RTD_K(5.0);
            J->traj_qdd_max = RTD_K(20.0);
        }
        if (!rtd_gt(L->tau_max, rtd_zero())) {
            J->lim.tau_max = RTD_K(10.0);
            J->plaus_tau_max = RTD_K(40.0);
        }
    }
}

/* The range a joint's start pose and waypoints are drawn from: its soft limits, or one turn for
 * a continuous joint (whose soft limits are unused). */
static void joint_range(const rtd_ctl_params_t *p, const rtd_model_t *m, int j, double *lo, double *hi)
{
    if (m->links[j].flags & RTD_LINK_CONTINUOUS) {
        *lo = -3.14;
        *hi = 3.14;
    } else {
        *lo = rtd_to_double(p->joint[j].q_soft_min);
        *hi = rtd_to_double(p->joint[j].q_soft_max);
    }
}

/* The start pose: the middle of every joint's range (inside its soft limits). */
static void start_pose(const rtd_ctl_params_t *p, const rtd_model_t *m, rtd_real_t *q0)
{
    for (int j = 0; j < m->n; j++) {
        double lo, hi;
        joint_range(p, m, j, &lo, &hi);
        q0[j] = rtd_from_double(0.5 * (lo + hi));
    }
}

/* What the step left the supervisor doing in a period. */
enum { K_RUN, K_HOLD, K_ENTER, K_INIT, K_SOFT_STOP, K_DISABLED, K__COUNT };
static const char *const KIND_NAMES[] = { "RUN", "RUN-hold", "RUN-entering", "INIT", "SOFT_STOP", "DISABLED" };

static int period_kind(const rtd_ctl_t *c)
{
    switch (c->sup.state) {
    case RTD_SUP_RUN: return c->sup.entering ? K_ENTER : c->sup.hold ? K_HOLD : K_RUN;
    case RTD_SUP_INIT: return K_INIT;
    case RTD_SUP_SOFT_STOP: return K_SOFT_STOP;
    default: return K_DISABLED;
    }
}

static void print_kinds(FILE *f, const uint64_t *kinds)
{
    int first = 1;
    for (int k = 0; k < K__COUNT; k++) {
        if (!kinds[k]) continue;
        fprintf(f, "%s%s %llu", first ? "" : ", ", KIND_NAMES[k], (unsigned long long)kinds[k]);
        first = 0;
    }
    if (first) fprintf(f, "none");
}

static void print_faults(FILE *f, const rtd_ctl_t *c)
{
    if (!c->sup.faults) return;
    fprintf(f, "; faults latched:");
    for (uint32_t b = 1; b; b <<= 1) {
        if (c->sup.faults & b) fprintf(f, " %s", rtd_sup_fault_name(b));
    }
}

static int sup_running(const rtd_ctl_t *c)
{
    return c->sup.state == RTD_SUP_RUN && !c->sup.entering && !c->sup.hold && rtd_ge(c->sup.ramp, rtd_one());
}

#define WARMUP_MAX 10000 /* periods allowed to reach RUN with the ramp-in done */
#define WARMUP_AFTER 100 /* periods run after that before timing starts */

/* One row. Returns 0 when it printed a figure, 1 when the row is invalid (printed as an error). */
static int bench(const char *name, const rtd_model_t *m, rtd_law_t law, long periods)
{
    rtd_ctl_params_t p;
    rtd_ctl_params_default(&p, m);
    fill_unknown_limits(&p, m);
    p.law = law;
    p.sup.ramp_s = rtd_from_double(0.01);
    for (int j = 0; j < m->n; j++) p.joint[j].lim.tau_max = rtd_mul(RTD_K(10.0), p.joint[j].lim.tau_max);
    if (rtd_ctl_init(&C, m, &p) != RTD_OK) {
        printf("  %-16s %-16s NO FIGURE: parameters rejected\n", name, LAWS[law]);
        fprintf(stderr, "bench-ctl: %s %s: parameters rejected by rtd_ctl_init\n", name, LAWS[law]);
        return 1;
    }
    rtd_ctl_fb_t fb[RTD_MAX_JOINTS];
    rtd_ctl_cmd_t cmd[RTD_MAX_JOINTS];
    memset(fb, 0, sizeof fb);
    rtd_ctl_in_t in;
    memset(&in, 0, sizeof in);
    in.fb = fb;
    in.dt = p.period;
    rtd_real_t wp[RTD_MAX_JOINTS], q0[RTD_MAX_JOINTS];
    start_pose(&p, m, q0);
    rtd_tstats_reset(&S_STEP);
    rtd_tstats_reset(&S_PLAN);
    uint64_t kinds[K__COUNT] = { 0 };
    uint64_t moving = 0;
    int64_t tx = 1000;
    long warm = -1; /* the period from which timing starts, once known */
    uint32_t acc0 = 0, rej0 = 0; /* trajectory counts when timing starts */
    for (long k = 0; warm < 0 ? k < WARMUP_MAX : k < warm + periods; k++) {
        const int running = C.sup.state == RTD_SUP_RUN;
        for (int j = 0; j < m->n; j++) {
            fb[j].q = running ? C.q_d[j] : q0[j];
            fb[j].qd = running ? C.qd_d[j] : rtd_zero();
            fb[j].seq++;
            fb[j].rx_ns = tx + 100;
        }
        in.prev_tx_ns = tx;
        in.wp = NULL;
        /* a new waypoint once the arm has come to rest on the last one (a plan from rest within
         * the soft limits is never refused; one from a moving state may be, as every quintic to
         * the waypoint overshoots a limit) */
        if (running && !C.sup.entering && rtd_traj_done(&C.traj[C.cur])) {
            for (int j = 0; j < m->n; j++) {
                double lo, hi;
                joint_range(&p, m, j, &lo, &hi);
                const double mid = 0.5 * (lo + hi), half = 0.25 * (hi - lo);
                wp[j] = rtd_from_double(uniform(mid - half, mid + half));
            }
            in.wp = wp;
            in.wp_count = 1;
        }
        const int64_t t0 = now_ns();
        rtd_ctl_step(&C, &in, cmd);
        const int64_t t1 = now_ns();
        tx += (int64_t)(rtd_to_double(p.period) * 1e9);
        if (warm < 0) {
            if (sup_running(&C)) warm = k + 1 + WARMUP_AFTER;
            continue;
        }
        if (k < warm) {
            if (k + 1 == warm) {
                acc0 = C.diag.traj_accepted;
                rej0 = C.diag.traj_rejected;
            }
            continue;
        }
        kinds[period_kind(&C)]++;
        for (int j = 0; j < m->n; j++) {
            if (rtd_gt(rtd_abs(C.qd_d[j]), rtd_zero())) {
                moving++;
                break;
            }
        }
        rtd_tstats_add(in.wp ? &S_PLAN : &S_STEP, (uint64_t)(t1 - t0));
    }
    const uint32_t accepted = C.diag.traj_accepted - acc0, rejected = C.diag.traj_rejected - rej0;
    const uint64_t timed = (uint64_t)(warm < 0 ? 0 : periods);
    if (warm < 0 || kinds[K_RUN] != timed || rejected || C.diag.traj_accepted == 0) {
        FILE *outs[2] = { stdout, stderr };
        for (int o = 0; o < 2; o++) {
            FILE *f = outs[o];
            fprintf(f, "%s%s %s: NO FIGURE: ", o ? "bench-ctl: " : "  ", name, LAWS[law]);
            if (warm < 0) {
                fprintf(f, "the supervisor did not reach RUN with the ramp-in done in %d periods (now %s)", WARMUP_MAX,
                        rtd_sup_state_name(C.sup.state));
            } else {
                fprintf(f, "%llu of %llu timed periods ran the law in RUN (", (unsigned long long)kinds[K_RUN],
                        (unsigned long long)timed);
                print_kinds(f, kinds);
                fprintf(f, "); trajectories accepted %u, refused %u", accepted, rejected);
                if (rejected) fprintf(f, " (last: %s)", rtd_err_str((rtd_err_t)C.diag.traj_last_err));
            }
            print_faults(f, &C);
            fprintf(f, "\n");
        }
        return 1;
    }
    char plan[64] = "      -       -";
    if (S_PLAN.count)
        snprintf(plan, sizeof plan, "%7llu %7llu", (unsigned long long)rtd_tstats_percentile(&S_PLAN, 500000),
                 (unsigned long long)S_PLAN.max);
    printf("  %-16s %-16s %7llu %7llu %7llu %7llu %8llu   | %s  RUN %llu/%llu, moving %3.0f %%, %llu plans  load %s\n",
           name, LAWS[law], (unsigned long long)S_STEP.min, (unsigned long long)rtd_tstats_percentile(&S_STEP, 500000),
           (unsigned long long)rtd_tstats_percentile(&S_STEP, 990000),
           (unsigned long long)rtd_tstats_percentile(&S_STEP, 999000), (unsigned long long)S_STEP.max, plan,
           (unsigned long long)kinds[K_RUN], (unsigned long long)timed, 100.0 * (double)moving / (double)timed,
           (unsigned long long)S_PLAN.count, loadavg());
    return 0;
}

/* ------------------------------------------------------------------ the models */

#define MAX_MODELS 32
typedef struct {
    const char *name;
    const rtd_model_t *model;
} bench_model_t;
static bench_model_t MODELS[MAX_MODELS];
static int N_MODELS;

static void urdf_warn(void *ctx, const char *msg)
{
    fprintf(stderr, "bench-ctl: %s: warning: %s\n", (const char *)ctx, msg);
}

/* --urdf NAME:FILE:TIP:LOCKS (TIP, LOCKS '-' or empty for none). Returns 0, or 2 with a message. */
static int add_urdf(char *spec)
{
    char *f[4] = { 0 };
    int n = 0;
    for (char *s = spec; n < 4; n++) {
        f[n] = s;
        char *c = n < 3 ? strchr(s, ':') : NULL;
        if (!c) {
            n++;
            break;
        }
        *c = 0;
        s = c + 1;
    }
    if (n < 2 || !*f[0] || !*f[1]) {
        fprintf(stderr, "bench-ctl: --urdf '%s': expected NAME:FILE[:TIP[:LOCKS]]\n", spec);
        return 2;
    }
    if (N_MODELS >= MAX_MODELS) {
        fprintf(stderr, "bench-ctl: more than %d models\n", MAX_MODELS);
        return 2;
    }
    static rtd_urdf_joint_value_t locks[MAX_MODELS][64];
    rtd_urdf_opts_t o;
    memset(&o, 0, sizeof o);
    char err[1024];
    if (f[2] && *f[2] && strcmp(f[2], "-") != 0) o.tip = f[2];
    if (f[3] && *f[3] && strcmp(f[3], "-") != 0) {
        const int k = rtd_urdf_parse_values(f[3], locks[N_MODELS], 64, 0, err, sizeof err);
        if (k < 0) {
            fprintf(stderr, "bench-ctl: --urdf %s: locks: %s\n", f[0], err);
            return 2;
        }
        o.locks = locks[N_MODELS];
        o.n_locks = (size_t)k;
    }
    o.warn = urdf_warn;
    o.warn_ctx = f[0];
    rtd_urdf_t *u;
    if (rtd_urdf_load(f[1], &o, &u, err, sizeof err) != RTD_OK) {
        fprintf(stderr, "bench-ctl: --urdf %s: %s\n", f[0], err);
        return 2;
    }
    MODELS[N_MODELS].name = f[0];
    MODELS[N_MODELS].model = rtd_urdf_model(u); /* kept until exit */
    N_MODELS++;
    return 0;
}

/* ------------------------------------------------------------------ --loop: the real loop */

/* Drives that report the arm held at its start pose (no dynamics: the cost stays in the step,
 * and a stalled period cannot make the reported state jump). */
typedef struct {
    const rtd_real_t *q0;
    int64_t stamp;
} echo_t;

static rtd_err_t echo_open(void *self)
{
    (void)self;
    return RTD_OK;
}
static int64_t echo_stamp(void *self)
{
    echo_t *e = self;
    return ++e->stamp;
}
static void echo_receive(void *self, rtd_ctl_fb_t *fb, int n, rtd_bus_status_t *st)
{
    echo_t *e = self;
    (void)st;
    for (int j = 0; j < n; j++) {
        fb[j].q = e->q0[j];
        fb[j].qd = rtd_zero();
        fb[j].seq++;
        fb[j].rx_ns = ++e->stamp;
    }
}
static int echo_send(void *self, const rtd_ctl_cmd_t *cmd, int n)
{
    (void)self;
    (void)cmd;
    (void)n;
    return 0;
}
static void echo_close(void *self) { (void)self; }
static const rtd_transport_ops_t ECHO = { "echo", echo_open, echo_receive, echo_send, echo_stamp, echo_close };

static rtd_loop_t LOOP;
static const rtd_real_t *LOOP_WP;
typedef struct {
    long k;
    int ran;                   /* RUN has been reached */
    uint64_t kinds[K__COUNT];  /* every period, by what the step left the supervisor doing */
    uint64_t after_run[K__COUNT]; /* the periods after the first RUN period */
} loop_ctx_t;
static void loop_hook(void *ctx, const rtd_ctl_t *ctl, rtd_ctl_in_t *next)
{
    loop_ctx_t *x = ctx;
    const int kind = period_kind(ctl);
    x->kinds[kind]++;
    if (x->ran) x->after_run[kind]++;
    if (kind == K_ENTER) x->ran = 1;
    if (ctl->sup.state == RTD_SUP_RUN && ++x->k % 2000 == 500) {
        next->wp = LOOP_WP + (size_t)((x->k / 2000) % 2) * (size_t)ctl->model->n;
        next->wp_count = 1;
    }
}

static void print_stat(const char *name, const rtd_tstats_t *s)
{
    printf("  %-18s %8.2f %8.2f %8.2f %8.2f %8.2f us  (%llu)\n", name, s->min / 1e3, rtd_tstats_percentile(s, 500000) / 1e3,
           rtd_tstats_percentile(s, 990000) / 1e3, rtd_tstats_percentile(s, 999000) / 1e3, s->max / 1e3,
           (unsigned long long)s->count);
}

static int loop_bench(const char *name, const rtd_model_t *m, double seconds, int rate)
{
    rtd_ctl_params_t p;
    rtd_ctl_params_default(&p, m);
    fill_unknown_limits(&p, m);
    p.law = RTD_LAW_CT;
    p.period = rtd_from_double(1.0 / rate);
    p.sup.ramp_s = rtd_from_double(0.1);
    if (rtd_ctl_init(&C, m, &p) != RTD_OK) return 1;
    static rtd_real_t wp[2 * RTD_MAX_JOINTS], q0[RTD_MAX_JOINTS];
    start_pose(&p, m, q0);
    for (int j = 0; j < m->n; j++) {
        double lo, hi;
        joint_range(&p, m, j, &lo, &hi);
        wp[j] = rtd_from_double(lo + 0.4 * (hi - lo));
        wp[m->n + j] = rtd_from_double(lo + 0.6 * (hi - lo));
    }
    LOOP_WP = wp;
    static echo_t echo;
    echo.q0 = q0;
    static loop_ctx_t x;
    const char *load0 = loadavg();
    char load_start[64];
    snprintf(load_start, sizeof load_start, "%s", load0);
    rtd_rt_report_t rt;
    rtd_rt_setup(80, -1, 256 * 1024, &rt);
    LOOP.ctl = &C;
    LOOP.tr.ops = &ECHO;
    LOOP.tr.self = &echo;
    LOOP.clk = rtd_clock_sys;
    LOOP.period_ns = 1000000000LL / rate;
    LOOP.hook = loop_hook;
    LOOP.hook_ctx = &x;
    rtd_loop_prepare(&LOOP);
    rtd_loop_run(&LOOP, (uint64_t)(seconds * rate));
    const rtd_loop_stats_t *s = &LOOP.st;
    printf("bench-ctl --loop: the real loop (clock_nanosleep TIMER_ABSTIME, CLOCK_MONOTONIC) for %s, computed torque,\n"
           "  %d Hz, %.1f s, drives replaced by a fake holding the arm at rest at its start pose (the middle of each\n"
           "  joint's soft range; no bus: timing of the loop and step only); load average %s -> %s\n",
           name, rate, seconds, load_start, loadavg());
    printf("  kernel %s, preemption %s; %s; memory %s\n", rt.kernel, rt.preempt,
           rt.fifo_priority ? "SCHED_FIFO 80" : "SCHED_OTHER (SCHED_FIFO refused)", rt.mlocked ? "locked" : "not locked");
    printf("  %-18s %8s %8s %8s %8s %8s\n", "", "min", "p50", "p99", "p99.9", "max");
    print_stat("wake-up latency", &s->wake);
    print_stat("compute (step)", &s->compute);
    print_stat("receive-to-send", &s->rx_to_tx);
    print_stat("period jitter", &s->jitter);
    printf("  periods %llu, overruns %llu (longest run %llu), skipped releases %llu; supervisor %s (%s), %u trajectories\n",
           (unsigned long long)s->periods, (unsigned long long)s->overruns, (unsigned long long)s->overrun_run_max,
           (unsigned long long)s->skipped, rtd_sup_state_name(C.sup.state), rtd_sup_fault_name(C.sup.first_fault),
           C.diag.traj_accepted);
    printf("  periods per supervisor state: ");
    print_kinds(stdout, x.kinds);
    printf("\n");
    const uint64_t after = s->periods - x.kinds[K_INIT] - x.kinds[K_ENTER];
    if (!x.ran || x.after_run[K_RUN] != after) {
        fprintf(stderr, "bench-ctl --loop: %s: the arm did not stay in RUN after it was enabled (", name);
        print_kinds(stderr, x.after_run);
        fprintf(stderr, "): these figures time other paths than the running controller\n");
        return 1;
    }
    return 0;
}

static void help(void)
{
    printf("usage: bench-ctl [--periods N | N] [--urdf NAME:FILE:TIP:LOCKS]... [MODEL...]\n"
           "       bench-ctl --loop [SECONDS] [MODEL] [--urdf NAME:FILE:TIP:LOCKS]...\n"
           "       bench-ctl -h | --help\n"
           "Compute time of one control period (rtd_ctl_step: judgement, supervisor, law, limits) for each\n"
           "model and law, ns per period (p50, p99, p99.9, max), with the arm running through random\n"
           "trajectories within the soft limits (make bench-ctl; a report, never a test). A row whose timed\n"
           "periods were not all RUN computing the law prints no figure.\n"
           "  --periods N, N   timed periods per row (default 200000, at least 1000)\n"
           "  --urdf NAME:FILE:TIP:LOCKS   also this robot, read at start-up (TIP and LOCKS '-' for none;\n"
           "                   LOCKS J[=V],...); may be repeated\n"
           "  MODEL            only these models (default: every compiled-in table and every --urdf robot)\n"
           "  --loop [SECONDS] the real loop instead (rtd/loop.h: clock_nanosleep, SCHED_FIFO when allowed)\n"
           "                   at 1 kHz for SECONDS (default 10) on MODEL (default ur5), the drives replaced\n"
           "                   by a fake at rest: wake-up latency, compute, receive-to-send, jitter (us)\n"
           "  -h, --help       this text\n"
           "Each row ends with the 1-minute load average. Compiled-in models:");
    for (int k = 0; k < rtd_ctl_n_models; k++) {
        printf(" %s", rtd_ctl_models[k].name);
    }
    printf("\nExit status: 0 done; 1 a row without a figure, or the loop failed; 2 a usage error or an\n"
           "unknown model.\n");
}

/* ------------------------------------------------------------------ the command line */

/* What the command line asks for. */
typedef struct {
    long periods;                 /* --periods N, or the first word when it is a number */
    int loop;                     /* --loop */
    double seconds;               /* --loop's SECONDS: the first word when it is a number */
    const char *want[MAX_MODELS]; /* the other words: the models to run */
    int n_want;
} args_t;

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    help();
    return 0;
}

/* The options' calls (rtd/linux/opts.h): 0, or -1 after the message. --urdf reads its robot at
 * once, from a copy of its value (add_urdf cuts it into the fields it keeps until exit). */
static int take_urdf(void *ctx, const char *v)
{
    (void)ctx;
    char *const spec = strdup(v);
    if (!spec) {
        fprintf(stderr, "bench-ctl: out of memory\n");
        return -1;
    }
    return add_urdf(spec) ? -1 : 0;
}

static int take_periods(void *ctx, const char *v)
{
    args_t *const A = ctx;
    char *end;
    A->periods = strtol(v, &end, 10);
    if (*end || A->periods < 1) {
        fprintf(stderr, "bench-ctl: --periods '%s': not a count\n", v);
        return -1;
    }
    return 0;
}

/* An option without its value (the last argument). */
static void missing_value(void *ctx, const char *why)
{
    (void)ctx;
    fprintf(stderr, "bench-ctl: %s (bench-ctl --help)\n", why);
}

/* The words, in their order: the first, when it is a number, is the count (of periods, or
 * --loop's seconds); every other word is a model. */
static void take_words(args_t *A, char **words, const int n)
{
    int positional = 0;
    for (int w = 0; w < n; w++) {
        const char *const s = words[w];
        char *end;
        if (positional == 0 && (strtod(s, &end), *end == 0)) {
            if (A->loop) {
                A->seconds = atof(s);
            } else {
                A->periods = atol(s);
            }
        } else if (A->n_want < MAX_MODELS) {
            A->want[A->n_want++] = s;
        }
        positional = 1;
    }
}

/* The options and words into *A (the compiled-in models already in MODELS, each --urdf robot
 * added to them): GO_ON, or the exit status (0 after --help). */
static int parse_args(const int argc, char **argv, args_t *A)
{
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
        { "periods", RTD_OPT_CALL, .call = take_periods },
        { "urdf", RTD_OPT_CALL, .call = take_urdf },
        { "loop", RTD_OPT_SET, .flag = &A->loop, .set = 1 },
    };
    int first;
    const int r = rtd_opts_parse_words("bench-ctl", table, (int)(sizeof table / sizeof table[0]), argc, argv, A,
                                       missing_value, &first);
    if (r == RTD_OPTS_GO_ON) {
        take_words(A, argv + first, argc - first);
    }
    return r;
}

int main(int argc, char **argv)
{
    for (int k = 0; k < rtd_ctl_n_models && N_MODELS < MAX_MODELS; k++) {
        MODELS[N_MODELS].name = rtd_ctl_models[k].name;
        MODELS[N_MODELS].model = rtd_ctl_models[k].model;
        N_MODELS++;
    }
    args_t A = { .periods = 200000, .seconds = 10.0 };
    const int r = parse_args(argc, argv, &A);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    if (A.loop) {
        const char *name = A.n_want ? A.want[0] : "ur5";
        for (int k = 0; k < N_MODELS; k++) {
            if (strcmp(MODELS[k].name, name) == 0) return loop_bench(name, MODELS[k].model, A.seconds, 1000);
        }
        fprintf(stderr, "bench-ctl: no model '%s'\n", name);
        return 2;
    }
    if (A.periods < 1000) A.periods = 1000;
    for (int w = 0; w < A.n_want; w++) {
        int found = 0;
        for (int k = 0; k < N_MODELS; k++) found |= strcmp(MODELS[k].name, A.want[w]) == 0;
        if (!found) {
            fprintf(stderr, "bench-ctl: no model '%s'\n", A.want[w]);
            return 2;
        }
    }
    printf("bench-ctl: rtd_ctl_step, ns per period (scalar %s), %ld timed periods per row, each in RUN (checked);\n"
           "  clock_gettime overhead included; load average at the start %s\n",
           RTD_SCALAR_NAME, A.periods, loadavg());
    printf("  %-16s %-16s %7s %7s %7s %7s %8s   | %7s %7s\n", "model", "law", "min", "p50", "p99", "p99.9", "max",
           "plan p50", "max");
    int bad = 0;
    for (int k = 0; k < N_MODELS; k++) {
        int sel = A.n_want == 0;
        for (int w = 0; w < A.n_want; w++) sel |= strcmp(A.want[w], MODELS[k].name) == 0;
        if (!sel) continue;
        const rtd_law_t laws[] = { RTD_LAW_CT, RTD_LAW_MIT, RTD_LAW_PD };
        for (int l = 0; l < 3; l++) bad += bench(MODELS[k].name, MODELS[k].model, laws[l], A.periods);
    }
    if (bad) {
        fprintf(stderr, "bench-ctl: %d row(s) without a figure: their timed periods were not all in RUN\n", bad);
        return 1;
    }
    return 0;
}
