/*
 * bench-ctl - compute time of one control period (rtd_ctl_step: judgement, supervisor, law,
 * limits) for each linked model and law, in a running state: the arm follows a trajectory
 * through random waypoints (the feedback is the previous desired state, so every joint is fresh
 * every period). Each step is timed alone with CLOCK_MONOTONIC; the figures are the fixed
 * histogram's (rtd/tstats.h, 3 % buckets, never optimistic). Periods that planned a new
 * trajectory (one in 2000) are reported apart. A report, never a test.
 *
 * usage: bench-ctl [PERIODS] [MODEL...]   (default 200000 periods, every model)
 *        bench-ctl --loop [SECONDS] [MODEL]  the real loop (rtd/loop.h: clock_nanosleep, SCHED_FIFO
 *                 when allowed) at 1 kHz for SECONDS (10) on MODEL (ur5), the drives replaced by
 *                 a fake that reports the arm at rest: wake-up latency, compute, receive-to-send, jitter
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ctl_models.h"
#include "rtd/ctl.h"
#include "rtd/loop.h"
#include "rtd/tstats.h"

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

static rtd_ctl_t C;
static rtd_tstats_t S_STEP, S_PLAN;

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

static void bench(const rtd_model_t *m, rtd_law_t law, long periods)
{
    rtd_ctl_params_t p;
    rtd_ctl_params_default(&p, m);
    fill_unknown_limits(&p, m);
    p.law = law;
    p.sup.ramp_s = rtd_from_double(0.01);
    for (int j = 0; j < m->n; j++) p.joint[j].lim.tau_max = rtd_mul(RTD_K(10.0), p.joint[j].lim.tau_max);
    if (rtd_ctl_init(&C, m, &p) != RTD_OK) {
        printf("  %s: parameters rejected\n", m->name);
        return;
    }
    rtd_ctl_fb_t fb[RTD_MAX_JOINTS];
    rtd_ctl_cmd_t cmd[RTD_MAX_JOINTS];
    memset(fb, 0, sizeof fb);
    rtd_ctl_in_t in;
    memset(&in, 0, sizeof in);
    in.fb = fb;
    in.dt = p.period;
    rtd_real_t wp[RTD_MAX_JOINTS];
    rtd_tstats_reset(&S_STEP);
    rtd_tstats_reset(&S_PLAN);
    int64_t tx = 1000;
    for (long k = 0; k < periods + 100; k++) {
        for (int j = 0; j < m->n; j++) {
            fb[j].q = C.sup.state == RTD_SUP_RUN ? C.q_d[j] : rtd_zero();
            fb[j].qd = C.sup.state == RTD_SUP_RUN ? C.qd_d[j] : rtd_zero();
            fb[j].seq++;
            fb[j].rx_ns = tx + 100;
        }
        in.prev_tx_ns = tx;
        in.wp = NULL;
        if (k % 2000 == 150) {
            for (int j = 0; j < m->n; j++) {
                const double lo = rtd_to_double(p.joint[j].q_soft_min), hi = rtd_to_double(p.joint[j].q_soft_max);
                const double mid = 0.5 * (lo + hi), half = 0.25 * (hi - lo);
                wp[j] = rtd_from_double(uniform(mid - half, mid + half));
            }
            in.wp = wp;
            in.wp_count = 1;
        }
        const int64_t t0 = now_ns();
        rtd_ctl_step(&C, &in, cmd);
        const int64_t t1 = now_ns();
        tx += 1000000;
        if (k >= 100) rtd_tstats_add(in.wp ? &S_PLAN : &S_STEP, (uint64_t)(t1 - t0));
    }
    static const char *const laws[] = { "gravity", "pd", "computed_torque", "mit" };
    printf("  %-16s %-16s %7llu %7llu %7llu %7llu %8llu   | %7llu %7llu  (%llu plans)  %s\n", m->name, laws[law],
           (unsigned long long)S_STEP.min, (unsigned long long)rtd_tstats_percentile(&S_STEP, 500000),
           (unsigned long long)rtd_tstats_percentile(&S_STEP, 990000), (unsigned long long)rtd_tstats_percentile(&S_STEP, 999000),
           (unsigned long long)S_STEP.max, (unsigned long long)rtd_tstats_percentile(&S_PLAN, 500000),
           (unsigned long long)S_PLAN.max, (unsigned long long)S_PLAN.count,
           C.sup.state == RTD_SUP_RUN ? "" : rtd_sup_state_name(C.sup.state));
    if (C.sup.state != RTD_SUP_RUN) printf("    (left RUN: %s, faults 0x%x)\n", rtd_sup_fault_name(C.sup.first_fault), C.sup.faults);
}


/* ------------------------------------------------------------------ --loop: the real loop */

/* Drives that report the arm held at its start pose (no dynamics: the cost stays in the step,
 * and a stalled period cannot make the reported state jump). */
typedef struct {
    const rtd_ctl_t *ctl;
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
        fb[j].q = rtd_zero();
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
static void loop_hook(void *ctx, const rtd_ctl_t *ctl, rtd_ctl_in_t *next)
{
    long *k = ctx;
    if (ctl->sup.state == RTD_SUP_RUN && ++*k % 2000 == 500) {
        next->wp = LOOP_WP + (size_t)((*k / 2000) % 2) * (size_t)ctl->model->n;
        next->wp_count = 1;
    }
}

static void print_stat(const char *name, const rtd_tstats_t *s)
{
    printf("  %-18s %8.2f %8.2f %8.2f %8.2f %8.2f us  (%llu)\n", name, s->min / 1e3, rtd_tstats_percentile(s, 500000) / 1e3,
           rtd_tstats_percentile(s, 990000) / 1e3, rtd_tstats_percentile(s, 999000) / 1e3, s->max / 1e3,
           (unsigned long long)s->count);
}

static int loop_bench(const rtd_model_t *m, double seconds, int rate)
{
    rtd_ctl_params_t p;
    rtd_ctl_params_default(&p, m);
    fill_unknown_limits(&p, m);
    p.law = RTD_LAW_CT;
    p.period = rtd_from_double(1.0 / rate);
    p.sup.ramp_s = rtd_from_double(0.1);
    if (rtd_ctl_init(&C, m, &p) != RTD_OK) return 1;
    static rtd_real_t wp[2 * RTD_MAX_JOINTS];
    for (int j = 0; j < m->n; j++) {
        const double lo = rtd_to_double(p.joint[j].q_soft_min), hi = rtd_to_double(p.joint[j].q_soft_max);
        wp[j] = rtd_from_double(lo + 0.4 * (hi - lo));
        wp[m->n + j] = rtd_from_double(lo + 0.6 * (hi - lo));
    }
    LOOP_WP = wp;
    static echo_t echo;
    echo.ctl = &C;
    static long k;
    rtd_rt_report_t rt;
    rtd_rt_setup(80, -1, 256 * 1024, &rt);
    LOOP.ctl = &C;
    LOOP.tr.ops = &ECHO;
    LOOP.tr.self = &echo;
    LOOP.clk = rtd_clock_sys;
    LOOP.period_ns = 1000000000LL / rate;
    LOOP.hook = loop_hook;
    LOOP.hook_ctx = &k;
    rtd_loop_prepare(&LOOP);
    rtd_loop_run(&LOOP, (uint64_t)(seconds * rate));
    const rtd_loop_stats_t *s = &LOOP.st;
    printf("bench-ctl --loop: the real loop (clock_nanosleep TIMER_ABSTIME, CLOCK_MONOTONIC) for %s, computed torque,\n"
           "  %d Hz, %.1f s, drives replaced by a fake holding the arm at rest (no bus: timing of the loop and step only)\n",
           m->name, rate, seconds);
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
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--loop") == 0) {
        const double seconds = argc > 2 ? atof(argv[2]) : 10.0;
        const char *name = argc > 3 ? argv[3] : "ur5";
        for (int k = 0; k < rtd_ctl_n_models; k++) {
            if (strcmp(rtd_ctl_models[k].name, name) == 0) return loop_bench(rtd_ctl_models[k].model, seconds, 1000);
        }
        fprintf(stderr, "bench-ctl: no model '%s'\n", name);
        return 2;
    }
    long periods = argc > 1 ? atol(argv[1]) : 200000;
    if (periods < 1000) periods = 1000;
    printf("bench-ctl: rtd_ctl_step, ns per period (scalar %s), %ld periods per row; clock_gettime overhead included\n",
           RTD_SCALAR_NAME, periods);
    printf("  %-16s %-16s %7s %7s %7s %7s %8s   | %7s %7s\n", "model", "law", "min", "p50", "p99", "p99.9", "max",
           "plan p50", "max");
    for (int k = 0; k < rtd_ctl_n_models; k++) {
        int want = argc <= 2;
        for (int a = 2; a < argc; a++) want |= strcmp(argv[a], rtd_ctl_models[k].name) == 0;
        if (!want) continue;
        const rtd_law_t laws[] = { RTD_LAW_CT, RTD_LAW_MIT, RTD_LAW_PD };
        for (int l = 0; l < 3; l++) bench(rtd_ctl_models[k].model, laws[l], periods);
    }
    return 0;
}
