/*
 * rtd-ctl - the control loop: drives on SocketCAN (MIT protocol), one configuration file.
 *
 * Start-up (may block, may allocate nothing): configuration, transport, context, real-time set
 * up, then the loop (rtd/linux/loop.h). At SIGINT / SIGTERM or the end of duration_s: a controlled
 * stop for stop_ms, exit motor mode on every drive, and the timing report.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "rtd/linux/config.h"
#include "rtd/linux/lcm_transport.h"
#include "rtd/linux/lcmio.h"
#include "rtd/linux/lockstep.h"
#include "rtd/linux/loop.h"
#include "rtd/linux/mit_transport.h"
#include "rtd/linux/opts.h"

static const char USAGE[] =
    "usage: rtd-ctl --config FILE [--check] [--duration S] [--rate HZ] [--waypoint \"Q1 .. Qn\"]... [--no-rt]\n"
    "               [--transport can|lcm] [--lcm] [--lcm-decim N] [--lcm-url URL] [--lcm-joint-url URL]\n"
    "               [--lcm-rx-budget N] [--lockstep [--clock NAME] [--watchdog S]] [--record FILE]\n"
    "       rtd-ctl --help | --help-config\n"
    "\n"
    "The control loop of rtdyn: reads every drive's reply, judges it, runs the supervisor, the\n"
    "controller, the limits and the torque rate limiter, and sends one MIT command frame per joint\n"
    "on SocketCAN, once per period, released by clock_nanosleep(TIMER_ABSTIME) on CLOCK_MONOTONIC.\n"
    "\n"
    "options:\n"
    "  --config FILE   the configuration (required): the robot (urdf = FILE, read at start-up, or\n"
    "                  model = NAME, a compiled-in table), joint-to-bus map, CAN ids, drive ranges,\n"
    "                  gains, limits, home pose, rate, fault-table numbers, waypoints. Read once; any\n"
    "                  error names the file, line and key, and rtd-ctl exits with status 2.\n"
    "  --check         check the configuration, print the plan (joints, buses, bus load, limits)\n"
    "                  and exit without opening any bus.\n"
    "  --duration S    run S seconds, then stop (overrides duration_s; 0 = until a signal).\n"
    "  --rate HZ       control rate (overrides rate_hz).\n"
    "  --waypoint \"Q1 .. Qn\"\n"
    "                  a waypoint, one value per joint in the model's order (rad or m); repeat for\n"
    "                  more (up to 16). Replaces the configuration's [trajectory]; run once the arm\n"
    "                  is up and ramped in, ending at rest on the last one.\n"
    "  --no-rt         do not ask for SCHED_FIFO or mlockall (the report says what the loop got).\n"
    "  --lockstep      for closed loops against rtd-sim --lockstep (CAN) or, with --transport lcm,\n"
    "                  rtd-sim-lcm --lockstep: the loop's clock is virtual and kept by the simulator\n"
    "                  over a local clock channel (rtd/linux/lockstep.h): a period begins when the\n"
    "                  simulator has applied every frame (LCM: command message) of the last one and\n"
    "                  every reply it sent (LCM: joint state datagram, stale or rejected ones\n"
    "                  included) has been received, and every LCM command its events sent handled;\n"
    "                  no wall-clock deadline decides anything, so a run is the same on an idle and\n"
    "                  on a loaded machine (compute times stay real).\n"
    "  --clock NAME    the clock channel (default " RTD_LS_DEFAULT_CLOCK "; '@' = abstract, local to the\n"
    "                  network namespace).\n"
    "  --watchdog S    lockstep: end the run when the simulator has not answered for S s of wall\n"
    "                  time (default 5): the report says so and rtd-ctl exits with status 4.\n"
    "  --record FILE   keep the last 120 s of periods (state, q, q_des, commanded torque) in memory\n"
    "                  reserved before the first period, and write them to FILE at exit.\n"
    "  --transport T   can (default): the configured buses; lcm: joint states and commands over LCM\n"
    "                  (rtd.joint_state_t on RTD_JOINT_STATE, rtd.joint_command_t on RTD_JOINT_COMMAND,\n"
    "                  e.g. with rtd-sim-lcm); the CAN part of the configuration is then not used.\n"
    "  --lcm           monitoring and commands on LCM: rtd.controller_status_t on RTD_STATUS from a\n"
    "                  thread fed through a lock-free ring (drops counted), trajectories, setpoints\n"
    "                  and mode commands in on RTD_TRAJECTORY, RTD_SETPOINT, RTD_MODE (validated).\n"
    "  --lcm-decim N   publish the status every N periods (default 10).\n"
    "  --lcm-url URL   the LCM URL (default: LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0).\n"
    "  --lcm-joint-url URL  the joint transport's own URL (default: --lcm-url). A port of its own keeps\n"
    "                  the 2 kHz joint traffic out of the command receiver's socket (UDP drops what\n"
    "                  does not fit while a thread is descheduled).\n"
    "  --lcm-rx-budget N  datagrams the LCM joint transport reads per period at most (default 8); the\n"
    "                  rest waits in the socket for the next period.\n"
    "  --help          this text.\n"
    "  --help-config   every configuration key with its unit, default and meaning.\n"
    "\n"
    "At SIGINT or SIGTERM: controlled stop (gravity compensation, damping on the drives) for\n"
    "stop_ms, exit motor mode on every drive, then the timing report (wake-up latency, compute\n"
    "time, receive-to-send latency, period jitter: min, p50, p99, p99.9, max; overruns), the\n"
    "supervisor's faults and its periods per state, in the run and in the shutdown.\n"
    "\n"
    "exit status: 0 stopped on request with no latched fault; 1 a fault was latched during the run;\n"
    "2 usage or configuration error; 3 the buses could not be opened; 4 lockstep: the simulator\n"
    "stopped answering (or never answered) on the clock channel.\n";

static volatile sig_atomic_t g_stop;
static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

/* Everything lives in static storage: allocated and touched before the first period. */
static rtd_ctl_config_t g_cfg;
static rtd_ctl_t g_ctl;
static rtd_mit_transport_t g_tr;
static rtd_lcm_transport_t g_ltr;
static rtd_loop_t g_loop;
static rtd_lcm_mon_t g_mon;
static rtd_lcm_cmdin_t g_cmdin;

/* --lockstep: the loop's clock is virtual and kept by the simulator (rtd/linux/lockstep.h). now_ns
 * is the period's virtual release time, exactly, at the wake-up (so the step's dt is an exact
 * multiple of T), and after it the release time plus the real time since the wake-up (capped
 * below one period: in virtual time nothing overruns unless rtd-ctl-fi stretches it), so compute
 * and receive-to-send times stay real. sleep_until is one exchange on the clock channel: the
 * TICK with what this period sent, then the TOCK, then every reply and command the TOCK
 * announces, received into the loop's feedback as they come. Only the watchdog looks at the
 * wall clock, and only to end a run whose simulator has stopped answering. */
typedef struct {
    int on;
    const char *clock;
    double watchdog_s;
    int fd;
    int64_t virt_ns, wake_real_ns, t0_ns;
    int64_t stretch_ns;   /* rtd-ctl-fi's injected overrun: now_ns at least virt_ns + this */
    int fresh;            /* the next reading is the wake-up's: the release time itself */
    uint64_t ticks;
    int failed;           /* the watchdog or the channel ended the exchange */
    char why[256];
    rtd_loop_t *L;
} lockstep_t;
static lockstep_t g_ls = { .watchdog_s = RTD_LS_DEFAULT_WATCHDOG_S, .fd = -1 };
static struct rusage g_ru_run[2]; /* the loop thread's counters before and after the run */
static volatile sig_atomic_t g_stop_boundary; /* lockstep: g_stop, taken over at a period's end */

static int64_t real_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000LL + t.tv_nsec;
}
static int64_t ls_now(void *ctx)
{
    lockstep_t *c = ctx;
    if (c->fresh) {
        c->fresh = 0;
        return c->virt_ns;
    }
    const int64_t elapsed = real_ns() - c->wake_real_ns;
    const int64_t cap = c->L->period_ns - 1; /* a virtual period never overruns */
    const int64_t v = elapsed < cap ? elapsed : cap;
    return c->virt_ns + (v > c->stretch_ns ? v : c->stretch_ns);
}

static int g_use_lcm_transport, g_lcm_on;

/* What this side has sent (tx) or received (rx) on bus b since the start, as the clock
 * channel counts it: on CAN every frame the kernel took or gave, error frames included; on the
 * LCM joint transport (one "bus") the commands published, and every datagram that came on the
 * joint state channel, whatever its verdict (a stale or bad state came too: waiting for it would
 * only wait for the watchdog). */
static uint64_t ls_count(const int b, const int tx)
{
    if (g_use_lcm_transport) return b == 0 ? (tx ? g_ltr.j.diag.tx_msgs : g_ltr.j.diag.rx_arrived) : 0;
    if (b >= g_tr.can.n_bus) return 0;
    const rtd_can_bus_diag_t *d = &g_tr.can.bus[b].diag;
    return tx ? d->tx_frames : (uint64_t)d->rx_frames + d->rx_error_frames;
}

/* The exchange cannot go on (c->why says why): the run ends at this period's end. */
static void ls_fail(lockstep_t *c)
{
    c->failed = 1;
    g_stop = 1;
}

static int ls_cmds_in(const rtd_ls_msg_t *m)
{
    return !g_lcm_on || atomic_load_explicit(&g_cmdin.diag.handled, memory_order_acquire) >= m->cmds;
}

/* Wait until done() says 1 (or -1: failed), sleeping in poll() on the clock channel alone
 * (on_bus 0: the replies wait in their sockets meanwhile, so one wake-up a period suffices) or
 * on the transport's sockets alone (on_bus 1: the buses, or the LCM joint transport's receive
 * socket, receiving into the loop's feedback as replies come); 0, or -1 when the watchdog ran
 * out. The command receiver's thread has no descriptor to wait on: while the commands the TOCK
 * announces are not all handled, a short nap between looks. */
static int ls_wait(lockstep_t *c, int (*done)(lockstep_t *, const rtd_ls_msg_t *), const rtd_ls_msg_t *m,
                   const int on_bus)
{
    const int n = c->L->ctl->model->n;
    struct pollfd p[RTD_CAN_MAX_BUSES];
    int np = 0;
    if (!on_bus) {
        p[np++] = (struct pollfd){ c->fd, POLLIN, 0 };
    } else if (g_use_lcm_transport) {
        p[np++] = (struct pollfd){ g_ltr.j.sock.rx_fd, POLLIN, 0 };
    } else {
        for (int b = 0; b < g_tr.can.n_bus; b++) {
            if (g_tr.can.bus[b].fd >= 0) p[np++] = (struct pollfd){ g_tr.can.bus[b].fd, POLLIN, 0 };
        }
    }
    const double start = rtd_ls_wall_s();
    for (;;) {
        if (on_bus) {
            rtd_bus_status_t bs;
            c->L->tr.ops->receive(c->L->tr.self, c->L->fb, n, &bs);
        }
        const int d = done(c, m);
        if (d) return d > 0 ? 0 : -1;
        if (rtd_ls_wall_s() - start > c->watchdog_s) return -1;
        (void)poll(p, (nfds_t)np, on_bus && !ls_cmds_in(m) ? 1 : 100);
    }
}

static rtd_ls_msg_t g_tock;
static int ls_have_tock(lockstep_t *c, const rtd_ls_msg_t *m)
{
    (void)m;
    const int r = rtd_ls_recv(c->fd, &g_tock);
    if (r == 1 && g_tock.kind == RTD_LS_TOCK && g_tock.period == c->ticks) return 1;
    if (r == 1) {
        snprintf(c->why, sizeof c->why, "lockstep: the simulator answered period %llu with a %s for period %llu",
                 (unsigned long long)c->ticks, g_tock.kind == RTD_LS_TOCK ? "TOCK" : "TICK",
                 (unsigned long long)g_tock.period);
        return -1;
    }
    if (r < 0) {
        snprintf(c->why, sizeof c->why, "lockstep: the simulator %s the clock channel in period %llu",
                 r == -1 ? "closed" : "sent garbage on", (unsigned long long)c->ticks);
        return -1;
    }
    return 0;
}
static int ls_replies_in(lockstep_t *c, const rtd_ls_msg_t *m)
{
    (void)c;
    for (int b = 0; b < RTD_LS_MAX_BUS; b++) {
        if (ls_count(b, 0) < m->frames[b]) return 0;
    }
    return ls_cmds_in(m);
}

static void ls_exchange(lockstep_t *c, const int64_t t_ns)
{
    rtd_ls_msg_t tick;
    memset(&tick, 0, sizeof tick);
    tick.kind = RTD_LS_TICK;
    tick.period = c->ticks;
    tick.t_ns = t_ns - c->t0_ns + c->L->period_ns; /* the first period begins at T */
    for (int b = 0; b < RTD_LS_MAX_BUS; b++) tick.frames[b] = ls_count(b, 1);
    if (rtd_ls_send(c->fd, &tick) != 0) {
        snprintf(c->why, sizeof c->why, "lockstep: the clock channel failed in period %llu: %s",
                 (unsigned long long)c->ticks, strerror(errno));
        ls_fail(c);
        return;
    }
    c->why[0] = '\0';
    if (ls_wait(c, ls_have_tock, NULL, 0) != 0) {
        if (!c->why[0])
            snprintf(c->why, sizeof c->why, "lockstep: the simulator has not answered period %llu for %g s (wall time)",
                     (unsigned long long)c->ticks, c->watchdog_s);
        ls_fail(c);
        return;
    }
    if (ls_wait(c, ls_replies_in, &g_tock, 1) != 0) {
        snprintf(c->why, sizeof c->why, "lockstep: period %llu: the simulator announced replies or commands that did "
                 "not arrive within %g s (wall time)", (unsigned long long)c->ticks, c->watchdog_s);
        ls_fail(c);
        return;
    }
    c->ticks++;
}

static void ls_sleep_until(void *ctx, const int64_t t_ns)
{
    lockstep_t *c = ctx;
    if (!c->failed) ls_exchange(c, t_ns);
    /* once failed, time goes on without the simulator: the shutdown's periods run at once */
    c->virt_ns = t_ns;
    c->wake_real_ns = real_ns();
    c->stretch_ns = 0;
    c->fresh = 1;
}

#ifdef RTD_CTL_FAULT_INJECTION
/* rtd-ctl-fi, built for the closed-loop tests only (never installed): faults that no input can
 * cause, made where they would arise.
 *   --inject nan@P        from period P on, the mass of the model's second link is NaN (a
 *                         corrupted parameter: every dynamics result is NaN; row 11)
 *   --inject overrun@P[xK] periods P .. P+K-1 each take 1.6 periods (row 21): on the wall clock
 *                         a busy wait, in lockstep the virtual clock is pushed as far
 * Periods count from 1, as the frames to any one drive do. */
#define FI_MAX 8
static struct {
    char kind; /* 'n', 'o' */
    uint64_t from, count;
} g_fi[FI_MAX];
static int g_n_fi;
static rtd_model_t g_fi_model;
static rtd_link_t g_fi_links[RTD_MAX_JOINTS];

static int fi_parse(const char *s)
{
    char kind[16];
    unsigned long long p = 0, k = 1;
    int used = 0;
    if (g_n_fi >= FI_MAX || sscanf(s, "%15[a-z]@%llu%n", kind, &p, &used) != 2 || p == 0) return -1;
    if (s[used] == 'x') {
        int more = 0;
        if (sscanf(s + used, "x%llu%n", &k, &more) != 1 || k == 0) return -1;
        used += more;
    }
    if (s[used] != '\0' || (strcmp(kind, "nan") && strcmp(kind, "overrun"))) return -1;
    if (kind[0] == 'n' && p < 2) return -1; /* spoiled in the hook of the period before */
    g_fi[g_n_fi].kind = kind[0];
    g_fi[g_n_fi].from = p;
    g_fi[g_n_fi].count = k;
    g_n_fi++;
    return 0;
}

/* In the hook of period `now` (1-based), after its step and before its send. */
static void fi_apply(const uint64_t now, const rtd_loop_t *L)
{
    for (int i = 0; i < g_n_fi; i++) {
        if (g_fi[i].kind == 'n' && now + 1 == g_fi[i].from && g_fi_model.n > 1) {
            /* the next step is period `from`; fixed point has no NaN (rtd_from_double gives 0,
             * a finite massless link): the closed-loop tests run the double build */
            g_fi_links[1].mass = rtd_from_double(NAN);
        } else if (g_fi[i].kind == 'o' && now >= g_fi[i].from && now < g_fi[i].from + g_fi[i].count) {
            const int64_t until = L->prev_wake_ns + L->period_ns * 8 / 5;
            if (g_ls.on) {
                g_ls.stretch_ns = until - g_ls.virt_ns;
            } else {
                while (L->clk.now_ns(L->clk.ctx) < until) {
                }
            }
        }
    }
}
#endif


/* --record: the last rec_cap periods (state, accepted q, q_des, commanded torque), kept in a
 * buffer allocated and touched before the first period and written out after the last. */
typedef struct {
    float q[RTD_MAX_JOINTS], q_d[RTD_MAX_JOINTS], tau[RTD_MAX_JOINTS];
    uint64_t period;
    uint8_t state;
} rec_row_t;

/* Each fault as it latched, with the host's wake-up latency then: on a host that cannot hold
 * the period (a loaded VM without real-time scheduling) the report says plainly which late
 * wake-ups stopped the arm. */
#define LATCH_MAX 8
#define WAKE_HIST 100
typedef struct {
    uint64_t period;
    uint32_t bits;        /* the faults new in that period */
    int64_t wake_ns;      /* that period's wake-up latency */
    int64_t worst_ns;     /* the largest in the WAKE_HIST periods up to it */
} latch_t;

typedef struct {
    const rtd_ctl_config_t *cfg;
    int submitted;
    uint32_t seen_faults;
    latch_t latch[LATCH_MAX];
    int n_latch;
    int64_t wake_hist[WAKE_HIST];
    int shutdown;   /* 1: request a stop once; 2: request disable once */
    rec_row_t *rec;
    uint64_t rec_cap, rec_count;
    int lcm;        /* monitor and commands on LCM */
    const rtd_loop_t *loop;
    rtd_controller_status_t snap;
    rtd_lcm_cmd_t cmd[2];   /* the command taken this period: it must live until the next step */
    int cmd_cur;
    /* periods by the state the step left the supervisor in, [0] the run, [1] the shutdown;
     * RUN periods that repeated the last command apart (index 4) */
    uint64_t sup_periods[2][5];
} hook_t;

static void record(hook_t *h, const rtd_ctl_t *ctl)
{
    rec_row_t *r = &h->rec[h->rec_count % h->rec_cap];
    r->period = h->rec_count++;
    r->state = (uint8_t)ctl->sup.state;
    for (int j = 0; j < ctl->model->n; j++) {
        r->q[j] = (float)rtd_to_double(ctl->q[j]);
        r->q_d[j] = (float)rtd_to_double(ctl->q_d[j]);
        r->tau[j] = ctl->prev[j].kind == RTD_CMD_SET ? (float)rtd_to_double(ctl->prev[j].t_ff) : 0.0f;
    }
}

static int write_record(const hook_t *h, const char *path, int n, int rate_hz)
{
    FILE *fp = fopen(path, "w");
    if (!fp) return -1;
    fprintf(fp, "# rtd-ctl --record: time_s state(0 init 1 run 2 soft_stop 3 disabled) q[%d] q_des[%d] tau_cmd[%d]\n",
            n, n, n);
    const uint64_t first = h->rec_count > h->rec_cap ? h->rec_count - h->rec_cap : 0;
    for (uint64_t k = first; k < h->rec_count; k++) {
        const rec_row_t *r = &h->rec[k % h->rec_cap];
        fprintf(fp, "%.6f %u", (double)r->period / rate_hz, r->state);
        for (int j = 0; j < n; j++) fprintf(fp, " %.7g", r->q[j]);
        for (int j = 0; j < n; j++) fprintf(fp, " %.7g", r->q_d[j]);
        for (int j = 0; j < n; j++) fprintf(fp, " %.5g", r->tau[j]);
        fputc('\n', fp);
    }
    return fclose(fp);
}

/* Monitoring and commands, inside the period: a fill of O(n), one wait-free push, one
 * wait-free pop; the percentiles (a walk over each histogram) once in 100 periods. */
static void hook_lcm(hook_t *h, const rtd_ctl_t *ctl, rtd_ctl_in_t *next)
{
    const rtd_loop_stats_t *st = &h->loop->st;
    rtd_lcm_status_from_ctl(&h->snap, ctl, (int64_t)st->periods, st->last_ns / 1000);
    if (st->periods % 100 == 1)
        rtd_lcm_status_timing(&h->snap, &st->jitter, &st->compute, &st->wake);
    h->snap.cmd_accepted = (int32_t)atomic_load_explicit(&g_cmdin.diag.accepted, memory_order_relaxed);
    h->snap.cmd_rejected = (int32_t)rtd_lcm_cmdin_rejected(&g_cmdin);
    h->snap.cmd_ring_full = (int32_t)atomic_load_explicit(&g_cmdin.diag.ring_full, memory_order_relaxed);
    h->snap.cmd_last_error = atomic_load_explicit(&g_cmdin.diag.last_err, memory_order_relaxed);
    rtd_lcm_mon_push(&g_mon, &h->snap);
    if (next->wp || next->reset || next->stop || next->disable)
        return; /* the program's own request first; the command waits a period */
    rtd_lcm_cmd_t *c = &h->cmd[h->cmd_cur];
    if (rtd_lcm_cmdin_take(&g_cmdin, c)) {
        rtd_lcm_cmd_apply(c, next);
        h->cmd_cur ^= 1;
        if (c->kind == RTD_LCM_CMD_TRAJ)
            h->submitted = 1; /* an operator's trajectory replaces the configured one */
    }
}

static void note_latches(hook_t *h, const rtd_ctl_t *ctl)
{
    const rtd_loop_t *L = h->loop;
    const uint64_t k = L->st.periods; /* this period, counted from 0 */
    h->wake_hist[k % WAKE_HIST] = L->prev_wake_ns - L->release_ns;
    const uint32_t fresh = ctl->sup.faults & ~h->seen_faults;
    h->seen_faults |= ctl->sup.faults;
    if (!fresh || h->n_latch >= LATCH_MAX) return;
    latch_t *e = &h->latch[h->n_latch++];
    e->period = k + 1;
    e->bits = fresh;
    e->wake_ns = h->wake_hist[k % WAKE_HIST];
    e->worst_ns = 0;
    for (uint64_t i = 0; i < WAKE_HIST && i <= k; i++) {
        const int64_t w = h->wake_hist[(k - i) % WAKE_HIST];
        if (w > e->worst_ns) e->worst_ns = w;
    }
}

static void hook(void *ctx, const rtd_ctl_t *ctl, rtd_ctl_in_t *next)
{
    hook_t *h = ctx;
    note_latches(h, ctl);
    h->sup_periods[h->shutdown ? 1 : 0][ctl->sup.state == RTD_SUP_RUN && ctl->sup.hold ? 4 : (int)ctl->sup.state]++;
    if (h->rec) record(h, ctl);
    if (h->shutdown == 1) {
        next->stop = 1;
        h->shutdown = 3;
    } else if (h->shutdown == 2) {
        next->disable = 1;
        h->shutdown = 3;
    }
    /* the configured trajectory, once the arm is up and the ramp-in is done */
    if (!h->submitted && h->cfg->n_wp > 0 && ctl->sup.state == RTD_SUP_RUN && rtd_ge(ctl->sup.ramp, rtd_one())) {
        next->wp = h->cfg->wp;
        next->wp_count = h->cfg->n_wp;
        h->submitted = 1;
    }
    if (h->lcm)
        hook_lcm(h, ctl, next);
#ifdef RTD_CTL_FAULT_INJECTION
    fi_apply(h->loop->st.periods + 1, h->loop);
#endif
    /* lockstep: a stop request ends the run at this period's end, never inside the clock's
     * exchange, so the period it takes effect in is the same in every run */
    if (g_ls.on && g_stop) g_stop_boundary = 1;
}

static void print_stat(const char *name, const rtd_tstats_t *s)
{
    if (s->count == 0) {
        printf("  %-22s (no samples)\n", name);
        return;
    }
    printf("  %-22s %9.1f %9.1f %9.1f %9.1f %9.1f   (%llu samples)\n", name, s->min / 1e3,
           rtd_tstats_percentile(s, 500000) / 1e3, rtd_tstats_percentile(s, 990000) / 1e3,
           rtd_tstats_percentile(s, 999000) / 1e3, s->max / 1e3, (unsigned long long)s->count);
}

static int in_vm(void)
{
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    int vm = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (strncmp(line, "flags", 5) == 0 && strstr(line, " hypervisor")) vm = 1;
    }
    if (f) fclose(f);
    return vm;
}

static void print_plan(const rtd_ctl_config_t *c, const char *path)
{
    static const char *const laws[] = { "gravity", "pd", "computed_torque", "mit" };
    printf("rtd-ctl: %s: model %s (%d joints), %d Hz, controller %s%s, debias %s\n", path, c->model->name,
           c->model->n, c->rate_hz, laws[c->params.law], c->params.dyn_flags ? " with friction" : "",
           c->debias ? "on" : "off");
    if (c->urdf) printf("  from URDF %s%s%s\n", c->urdf_path, rtd_urdf_tip(c->urdf) ? ", tool frame on " : "",
                        rtd_urdf_tip(c->urdf) ? rtd_urdf_tip(c->urdf) : "");
    for (int j = 0; j < c->model->n; j++) {
        const rtd_mit_joint_t *m = &c->joints[j];
        const rtd_ctl_joint_t *J = &c->params.joint[j];
        printf("  joint %-22s bus %-6s id 0x%03x reply 0x%03x/%u  tau_max %6.1f N m  step %.2f N m  qd_max %5.2f  kp %g kd %g\n",
               c->model->links[j].name, c->bus[m->bus], m->can_id, m->reply_id, m->reply_len,
               rtd_to_double(J->lim.tau_max), rtd_to_double(J->lim.step_max), rtd_to_double(J->lim.qd_max),
               rtd_to_double(J->kp), rtd_to_double(J->kd));
    }
    rtd_mit_load_cfg_t lc = { c->bitrate, (uint32_t)c->rate_hz, (uint32_t)c->load_warn_pct * 10000u,
                              (uint32_t)c->load_max_pct * 10000u };
    rtd_mit_bus_load_t load[RTD_CAN_MAX_BUSES];
    if (rtd_mit_bus_load(c->joints, c->model->n, &lc, load) != RTD_OK) printf("  bus load above the limit (see below)\n");
    for (int b = 0; b < c->n_bus; b++) {
        printf("  bus %-6s %u joints, worst case %u bit/period, %.1f %% of %u bit/s%s\n", c->bus[b], load[b].joints,
               load[b].bits_per_period, load[b].load_ppm / 1e4, c->bitrate, load[b].warn ? "  (warning: above bus_load_warn)" : "");
    }
    printf("  home:");
    for (int j = 0; j < c->model->n; j++) printf(" %.6g", c->home[j]);
    printf("\n");
    if (c->n_wp) {
        printf("  trajectory: %d waypoints after the ramp-in, the last:", c->n_wp);
        for (int j = 0; j < c->model->n; j++) printf(" %.6g", rtd_to_double(c->wp[(c->n_wp - 1) * c->model->n + j]));
        printf("\n");
    }
}

static void print_latches(const hook_t *h)
{
    for (int i = 0; i < h->n_latch; i++) {
        const latch_t *e = &h->latch[i];
        printf("  latched in period %llu:", (unsigned long long)e->period);
        for (uint32_t b = 1; b; b <<= 1) {
            if (e->bits & b) printf(" %s", rtd_sup_fault_name(b));
        }
        if (g_ls.on) printf(" (lockstep: virtual time, the host's latency plays no part)\n");
        else printf(" (wake-up latency then %.1f us, largest in the %d periods before %.1f us)\n", e->wake_ns / 1e3,
                    WAKE_HIST, e->worst_ns / 1e3);
    }
}

static void print_thread_sched(const char *what, const int asked, const int got, const int why)
{
    if (got)
        printf("  %s: SCHED_FIFO priority %d\n", what, got);
    else if (asked)
        printf("  %s: SCHED_OTHER (SCHED_FIFO %d refused: %s)\n", what, asked, strerror(why));
    else
        printf("  %s: SCHED_OTHER (below the loop, which has no SCHED_FIFO)\n", what);
}

/* The host and the clock the loop ran on. */
static void print_host(const rtd_rt_report_t *rt, const rtd_ctl_config_t *c)
{
    int vcan = 1;
    for (int b = 0; b < c->n_bus; b++) vcan = vcan && strncmp(c->bus[b], "vcan", 4) == 0;
    printf("  kernel %s; preemption %s\n", rt->kernel, rt->preempt);
    if (rt->fifo_priority) {
        printf("  scheduling SCHED_FIFO priority %d\n", rt->fifo_priority);
    } else {
        printf("  scheduling SCHED_OTHER (SCHED_FIFO %s%s%s)\n", rt->want_fifo ? "refused: " : "not asked",
               rt->want_fifo ? strerror(rt->fifo_errno) : "", "");
    }
    printf("  memory %s\n", rt->mlocked ? "locked (mlockall)" : "NOT locked");
    if (g_ls.on) {
        printf("  clock: LOCKSTEP on %s (virtual releases kept by the simulator, %llu exchanges; watchdog %g s):\n"
               "  wake-up latency and jitter are of the virtual clock, compute and receive-to-send times are real\n",
               g_ls.clock, (unsigned long long)g_ls.ticks, g_ls.watchdog_s);
        if (g_ls.failed) printf("  LOCKSTEP ENDED EARLY: %s\n", g_ls.why);
    }
    if (rt->cpu >= 0) printf("  pinned to CPU %d\n", rt->cpu);
    printf("  running on %s%s\n", g_use_lcm_transport ? "the LCM joint transport (no CAN bus)" : vcan ? "vcan" : "CAN interfaces",
           in_vm() ? ", in a virtual machine" : "");
}

/* The loop's timing: latencies, compute, jitter, overruns, what else took the loop's CPU. */
static void print_timing(const rtd_loop_stats_t *s, const rtd_ctl_config_t *c)
{
    const double run_s = (double)(s->last_ns - s->first_ns) * 1e-9;
    printf("  run %.3f s, %llu periods of %.0f us\n", run_s, (unsigned long long)s->periods, 1e6 / c->rate_hz);
    printf("  %-22s %9s %9s %9s %9s %9s   (us)\n", "", "min", "p50", "p99", "p99.9", "max");
    print_stat("wake-up latency", &s->wake);
    print_stat("compute (step)", &s->compute);
    print_stat("receive-to-send", &s->rx_to_tx);
    print_stat("period jitter", &s->jitter);
    printf("  overruns %llu (longest run %llu), skipped releases %llu\n", (unsigned long long)s->overruns,
           (unsigned long long)s->overrun_run_max, (unsigned long long)s->skipped);
    /* this thread runs the loop: what else took its CPU while it ran (shutdown excluded) */
    printf("  loop thread: involuntary context switches %ld, voluntary %ld, major page faults %ld\n",
           g_ru_run[1].ru_nivcsw - g_ru_run[0].ru_nivcsw, g_ru_run[1].ru_nvcsw - g_ru_run[0].ru_nvcsw,
           g_ru_run[1].ru_majflt - g_ru_run[0].ru_majflt);
}

/* The supervisor: its state, the faults as they latched, its periods per state. */
static void print_supervisor(const rtd_sup_t *sup, const hook_t *h)
{
    /* first_fault holds every bit raised in the period that left RUN (or INIT): name each */
    char first[160] = "none";
    size_t used = 0;
    for (uint32_t b = 1; b && sup->first_fault; b <<= 1) {
        if ((sup->first_fault & b) && used < sizeof first) {
            used += (size_t)snprintf(first + used, sizeof first - used, "%s%s", used ? "+" : "", rtd_sup_fault_name(b));
        }
    }
    printf("\nsupervisor: %s, faults latched 0x%04x (first: %s)\n", rtd_sup_state_name(sup->state), sup->faults, first);
    print_latches(h);
    printf("  periods per state:");
    for (int ph = 0; ph < 2; ph++) {
        const uint64_t *n = h->sup_periods[ph];
        printf("%s INIT %llu, RUN %llu (held %llu), SOFT_STOP %llu, DISABLED %llu", ph ? "; shutdown" : " run",
               (unsigned long long)n[RTD_SUP_INIT], (unsigned long long)(n[RTD_SUP_RUN] + n[4]), (unsigned long long)n[4],
               (unsigned long long)n[RTD_SUP_SOFT_STOP], (unsigned long long)n[RTD_SUP_DISABLED]);
    }
    printf("\n");
}

/* The controller's counters: joints judged bad, commands limited, trajectories, the transmit side. */
static void print_ctl_diag(const rtd_ctl_diag_t *d, const rtd_loop_stats_t *s, const rtd_ctl_config_t *c)
{
    printf("  periods with a joint missing %u, held %u; good in the last %u periods: %u\n", d->miss_periods,
           d->hold_periods, d->window, d->good_last100);
    for (int j = 0; j < c->model->n; j++) {
        if (d->missing[j] || d->stale[j] || d->repeated[j] || d->jump[j] || d->range[j] || d->drive_err[j] || d->over_temp[j]) {
            printf("  joint %-22s missing %u stale %u repeated %u jump %u range %u drive-error %u over-temp %u\n",
                   c->model->links[j].name, d->missing[j], d->stale[j], d->repeated[j], d->jump[j], d->range[j],
                   d->drive_err[j], d->over_temp[j]);
        }
    }
    printf("  torque clamped %u, rate-limited %u, position-blocked %u, velocity-blocked %u, derated %u, non-finite %u\n",
           d->clamped, d->rate_limited, d->pos_blocked, d->vel_blocked, d->derated, d->nonfinite);
    printf("  trajectories accepted %u, rejected %u; transmit refused %u periods (%llu frames), link down %u, bus-off %u, "
           "error-passive %u, overrunning periods %u\n", d->traj_accepted, d->traj_rejected, d->tx_refused,
           (unsigned long long)s->tx_refused, d->link_down, d->bus_off, d->error_passive, d->overruns);
}

/* The LCM joint transport's counters. */
static void print_lcm_joint_diag(void)
{
    const rtd_lcm_joint_diag_t *j = &g_ltr.j.diag;
    printf("  LCM joint transport: states received %u, rejected %u, stale %u (resynced %u), overwritten before "
           "read %u; datagrams read %u (other channels %u, fragments %u, not LCM %u, read errors %u), at most %d "
           "per period: budget reached %u times, kernel drops %u; commands sent %u, failed %u\n", j->rx_msgs,
           j->rx_bad, j->rx_stale, j->rx_resync, j->rx_overwritten, j->rx_read, j->rx_other, j->rx_fragment,
           j->rx_junk, j->rx_error, g_ltr.j.rx_budget, j->rx_budget_hit, j->rx_kernel_drops, j->tx_msgs,
           j->tx_fail);
}

/* The LCM monitor's and command receiver's counters and threads. */
static void print_lcm_diag(void)
{
    printf("  LCM monitor: %u snapshots pushed, %u published, %u dropped (oldest), %u publish failures\n",
           rtd_ring_pushed(&g_mon.ring), atomic_load(&g_mon.published), rtd_ring_dropped(&g_mon.ring),
           atomic_load(&g_mon.publish_failed));
    print_thread_sched("LCM monitor thread", g_mon.cfg.priority, g_mon.sched_priority, g_mon.sched_errno);
    print_thread_sched("LCM command thread", g_cmdin.cfg.priority, g_cmdin.sched_priority, g_cmdin.sched_errno);
    const rtd_err_t last = atomic_load(&g_cmdin.diag.last_err);
    printf("  LCM commands: %u received, %u accepted, %u ring full; rejected: decode %u, fingerprint %u, size %u, "
           "non-finite %u, limits %u, mode %u; last error: %s; other datagrams %u\n", atomic_load(&g_cmdin.diag.received),
           atomic_load(&g_cmdin.diag.accepted), atomic_load(&g_cmdin.diag.ring_full),
           atomic_load(&g_cmdin.diag.rej_decode), atomic_load(&g_cmdin.diag.rej_fingerprint),
           atomic_load(&g_cmdin.diag.rej_size), atomic_load(&g_cmdin.diag.rej_nonfinite),
           atomic_load(&g_cmdin.diag.rej_limits), atomic_load(&g_cmdin.diag.rej_mode), last ? rtd_linux_err_str(last) : "none",
           atomic_load(&g_cmdin.diag.other));
}

/* The MIT transport's frame counters. */
static void print_frame_diag(void)
{
    const rtd_mit_diag_t *m = &g_tr.diag;
    printf("  frames: replies accepted %u; rejected: error %u, rtr %u, extended %u, foreign id %u, unknown drive %u, "
           "bad length %u; commands clamped %u, non-finite %u; receive budget reached %u\n", m->rx_ok, m->rx_error_frame,
           m->rx_rtr, m->rx_eff, m->rx_foreign_id, m->rx_unknown_drive, m->rx_bad_len, m->tx_clamped, m->tx_not_finite,
           g_tr.rx_budget_hit);
}

static void print_report(const rtd_rt_report_t *rt, const rtd_loop_t *L, const rtd_ctl_config_t *c, const hook_t *h)
{
    printf("\nrtd-ctl timing report\n");
    print_host(rt, c);
    print_timing(&L->st, c);
    print_supervisor(&L->ctl->sup, h);
    print_ctl_diag(&L->ctl->diag, &L->st, c);
    if (g_use_lcm_transport) print_lcm_joint_diag();
    if (g_lcm_on) print_lcm_diag();
    if (!g_use_lcm_transport) print_frame_diag();
}

/* ---------------------------------------------------------------- the command line */

typedef struct {
    const char *path, *record_path;
    int check, no_rt, use_lcm;
    double lcm_decim, lcm_rx_budget, rate; /* whole numbers (RTD_OPT_INT) */
    const char *lcm_url, *lcm_joint_url;
    double duration;
    const char *wp_arg[RTD_TRAJ_MAX_WP];
    int n_wp_arg;
} opts_t;

/* Returned by the start-up steps below when the program goes on (anything else: the exit status). */
#define GO_ON RTD_OPTS_GO_ON

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    fputs(USAGE, stdout);
    printf("\nmodels linked into this program:");
    for (int k = 0; k < rtd_ctl_n_models; k++) printf(" %s", rtd_ctl_models[k].name);
    printf(" (model = NAME)\nany other robot: urdf = FILE, read at start-up (with lock = J[=V],... and tip = LINK)\n");
    return 0;
}

static int print_help_config(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    printf("rtd-ctl configuration: 'key = value' lines, '# comments', sections [supervisor], [joint NAME],\n"
           "[trajectory]. Every key:\n");
    rtd_ctl_config_help(stdout);
    return 0;
}

static int take_waypoint(void *ctx, const char *v)
{
    opts_t *o = ctx;
    if (o->n_wp_arg >= RTD_TRAJ_MAX_WP) {
        fprintf(stderr, "rtd-ctl: --waypoint: more than %d waypoints\n", RTD_TRAJ_MAX_WP);
        return -1;
    }
    o->wp_arg[o->n_wp_arg++] = v;
    return 0;
}

static int take_transport(void *ctx, const char *v)
{
    (void)ctx;
    if (!strcmp(v, "lcm") || !strcmp(v, "can")) {
        g_use_lcm_transport = !strcmp(v, "lcm");
        return 0;
    }
    fprintf(stderr, "rtd-ctl: --transport: '%s' is neither can nor lcm\n", v);
    return -1;
}

#ifdef RTD_CTL_FAULT_INJECTION
static int take_inject(void *ctx, const char *v)
{
    (void)ctx;
    if (fi_parse(v) == 0) return 0;
    fprintf(stderr, "rtd-ctl: --inject: '%s' is not nan@P (P >= 2) or overrun@P[xK] (P, K >= 1); at most %d\n", v, FI_MAX);
    return -1;
}
#endif

/* The command line into o: GO_ON, or the exit status (0 after --help, 2 after a message). */
static int parse_options(const int argc, char **argv, opts_t *o)
{
    *o = (opts_t){ .lcm_decim = 10, .duration = -1 };
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
        { "help-config", RTD_OPT_HELP, .call = print_help_config },
        { "config", RTD_OPT_TEXT, .text = &o->path },
        { "check", RTD_OPT_SET, .flag = &o->check, .set = 1 },
        { "duration", RTD_OPT_NUM, .num = &o->duration, .lo = 0, .hi = 1e12, .what = "is not a number of seconds >= 0" },
        { "rate", RTD_OPT_INT, .num = &o->rate, .lo = 1, .hi = 100000, .what = "is not a rate in Hz (1..100000)" },
        { "waypoint", RTD_OPT_CALL, .call = take_waypoint },
        { "no-rt", RTD_OPT_SET, .flag = &o->no_rt, .set = 1 },
        { "lockstep", RTD_OPT_SET, .flag = &g_ls.on, .set = 1 },
        { "clock", RTD_OPT_TEXT, .text = &g_ls.clock },
        { "watchdog", RTD_OPT_NUM, .num = &g_ls.watchdog_s, .lo = 0.1, .hi = 3600,
          .what = "is not a number of seconds (0.1..3600)" },
        { "record", RTD_OPT_TEXT, .text = &o->record_path },
        { "transport", RTD_OPT_CALL, .call = take_transport },
        { "lcm", RTD_OPT_SET, .flag = &o->use_lcm, .set = 1 },
        { "lcm-decim", RTD_OPT_INT, .num = &o->lcm_decim, .lo = 1, .hi = 1000000,
          .what = "is not a count of periods (1..1000000)" },
        { "lcm-url", RTD_OPT_TEXT, .text = &o->lcm_url },
        { "lcm-joint-url", RTD_OPT_TEXT, .text = &o->lcm_joint_url },
        { "lcm-rx-budget", RTD_OPT_INT, .num = &o->lcm_rx_budget, .lo = 1, .hi = 10000,
          .what = "is not a count of datagrams (1..10000)" },
#ifdef RTD_CTL_FAULT_INJECTION
        { "inject", RTD_OPT_CALL, .call = take_inject },
#endif
    };
    int rest;
    const int r = rtd_opts_parse("rtd-ctl", table, (int)(sizeof table / sizeof table[0]), argc, argv, o, &rest);
    if (r != GO_ON) return r;
    if (rest < argc && g_ls.on && argv[rest][0] >= '0' && argv[rest][0] <= '9') {
        fprintf(stderr, "rtd-ctl: --lockstep takes no deadline ('%s'): a period begins when the simulator's clock says "
                "so; --watchdog S ends a run whose simulator stopped answering\n", argv[rest]);
        return 2;
    }
    if (rest < argc) {
        fprintf(stderr, "rtd-ctl: unexpected argument '%s': every option is --NAME [VALUE] (rtd-ctl --help)\n", argv[rest]);
        return 2;
    }
    if (!o->path) {
        fprintf(stderr, "rtd-ctl: --config FILE is required\n%s", USAGE);
        return 2;
    }
    return GO_ON;
}

/* ---------------------------------------------------------------- start-up */

/* --waypoint w (0-based) into the configuration's row w: 1, or 0 after its message. */
static int parse_waypoint(const int w, const char *s)
{
    const int n = g_cfg.model->n;
    for (int j = 0; j < n; j++) {
        char *end;
        const double d = strtod(s, &end);
        const rtd_ctl_joint_t *J = &g_cfg.params.joint[j];
        if (end == s || !(d == d) || d > 1e300 || d < -1e300) {
            fprintf(stderr, "rtd-ctl: --waypoint %d: %d numbers for the %d joints of model '%s'\n", w + 1, j, n,
                    g_cfg.model->name);
            return 0;
        }
        if (d < rtd_to_double(J->q_soft_min) || d > rtd_to_double(J->q_soft_max)) {
            fprintf(stderr, "rtd-ctl: --waypoint %d: value %d (%g, joint %s) is outside its soft limits [%g, %g]\n", w + 1,
                    j + 1, d, g_cfg.model->links[j].name, rtd_to_double(J->q_soft_min), rtd_to_double(J->q_soft_max));
            return 0;
        }
        g_cfg.wp[w * n + j] = rtd_from_double(d);
        s = end;
    }
    while (*s == ' ' || *s == '\t') s++;
    if (*s) {
        fprintf(stderr, "rtd-ctl: --waypoint %d: more than %d numbers (model '%s')\n", w + 1, n, g_cfg.model->name);
        return 0;
    }
    return 1;
}

/* The configuration file, then what the command line overrides in it: GO_ON or 2. */
static int load_config(const opts_t *o)
{
    char err[1500];
    if (rtd_ctl_config_load(o->path, rtd_ctl_models, rtd_ctl_n_models, &g_cfg, err, sizeof err)) {
        fprintf(stderr, "rtd-ctl: %s\n", err);
        return 2;
    }
    for (int k = 0; k < g_cfg.n_warning && k < RTD_CTL_MAX_WARN; k++) fprintf(stderr, "rtd-ctl: warning: %s\n", g_cfg.warning[k]);
    if (g_cfg.n_warning > RTD_CTL_MAX_WARN) fprintf(stderr, "rtd-ctl: warning: and %d more\n", g_cfg.n_warning - RTD_CTL_MAX_WARN);
    if (o->rate) {
        g_cfg.rate_hz = (int)o->rate;
        g_cfg.params.period = rtd_from_double(1.0 / (double)o->rate);
    }
    if (o->duration >= 0) g_cfg.duration_s = o->duration;
    for (int w = 0; w < o->n_wp_arg; w++) {
        if (!parse_waypoint(w, o->wp_arg[w])) return 2;
    }
    if (o->n_wp_arg) g_cfg.n_wp = o->n_wp_arg;
    return GO_ON;
}

/* The controller from the configuration (rtd-ctl-fi: on a copy of the model it may spoil). */
static int init_controller(const char *path)
{
#ifdef RTD_CTL_FAULT_INJECTION
    g_fi_model = *g_cfg.model;
    memcpy(g_fi_links, g_cfg.model->links, sizeof(rtd_link_t) * g_cfg.model->n);
    g_fi_model.links = g_fi_links;
    g_cfg.model = &g_fi_model;
    if (g_n_fi) printf("rtd-ctl: fault injection: %d fault(s) armed (rtd-ctl-fi, for tests)\n", g_n_fi);
#endif
    if (rtd_ctl_init(&g_ctl, g_cfg.model, &g_cfg.params) != RTD_OK) {
        fprintf(stderr, "rtd-ctl: %s: the parameters do not pass rtd_ctl_params_check\n", path);
        return 2;
    }
    return GO_ON;
}

/* The joint transport (the configured buses, or LCM): GO_ON with *tr open, or 3. */
static int open_transport(const opts_t *o, rtd_transport_t *tr)
{
    memcpy(g_tr.joints, g_cfg.joints, sizeof g_cfg.joints);
    g_tr.n = g_cfg.model->n;
    for (int b = 0; b < g_cfg.n_bus; b++) g_tr.ifnames[b] = g_cfg.bus[b];
    g_tr.n_bus = g_cfg.n_bus;
    g_tr.debias = g_cfg.debias;
    g_ltr.n = g_cfg.model->n;
    g_ltr.url = o->lcm_joint_url ? o->lcm_joint_url : o->lcm_url;
    g_ltr.rx_budget = (int)o->lcm_rx_budget;
    *tr = g_use_lcm_transport ? rtd_lcm_transport(&g_ltr) : rtd_mit_transport(&g_tr);
    const rtd_err_t oe = tr->ops->open(tr->self);
    if (oe == RTD_OK) return GO_ON;
    if (g_use_lcm_transport) {
        fprintf(stderr, "rtd-ctl: cannot open the LCM joint transport at %s: %s\n",
                o->lcm_url ? o->lcm_url : "the default URL", rtd_linux_err_str(oe));
    } else {
        const int fb = g_tr.can.failed_bus, named = fb >= 0 && fb < g_cfg.n_bus;
        fprintf(stderr, "rtd-ctl: cannot open %s%s: %s\n", named ? "bus " : "the buses", named ? g_cfg.bus[fb] : "",
                rtd_linux_err_str(oe));
    }
    return 3;
}

/* --lockstep: the simulator's clock channel: GO_ON, or RTD_LS_EXIT_PEER. */
static int connect_lockstep(void)
{
    if (!g_ls.on) return GO_ON;
    if (!g_ls.clock) g_ls.clock = RTD_LS_DEFAULT_CLOCK;
    char lerr[300];
    g_ls.fd = rtd_ls_connect(g_ls.clock, g_ls.watchdog_s, lerr, sizeof lerr);
    if (g_ls.fd < 0) {
        fprintf(stderr, "rtd-ctl: --lockstep: %s\n", lerr);
        return RTD_LS_EXIT_PEER;
    }
    printf("rtd-ctl: lockstep on clock %s (watchdog %g s)\n", g_ls.clock, g_ls.watchdog_s);
    return GO_ON;
}

/* --record: the buffer, written to before the first period (calloc touches nothing): GO_ON or 2. */
static int reserve_record(hook_t *h)
{
    h->rec_cap = 120u * (uint64_t)g_cfg.rate_hz;
    h->rec = calloc(h->rec_cap, sizeof *h->rec);
    if (!h->rec) {
        fprintf(stderr, "rtd-ctl: --record: no memory for %llu periods\n", (unsigned long long)h->rec_cap);
        return 2;
    }
    memset(h->rec, 0, h->rec_cap * sizeof *h->rec);
    return GO_ON;
}

/* --lcm: the monitor and the command receiver, their threads started: GO_ON, or 3. */
static int open_lcm(const opts_t *o, const rtd_rt_report_t *rt, hook_t *h)
{
    /* The loop waits on neither thread, so both run below everything it does wait on: the
     * kernel's network and IRQ threads (50 on PREEMPT_RT) and its peer (the simulator at 45
     * in tools/soak and tools/lcm-demo --rt). SCHED_OTHER when the loop has no SCHED_FIFO. */
    const int aux_priority = rt->fifo_priority > 60 ? rt->fifo_priority - 60 : rt->fifo_priority > 1 ? 1 : 0;
    const rtd_lcm_mon_cfg_t mc = { .url = o->lcm_url, .decim = (uint32_t)o->lcm_decim, .priority = aux_priority };
    rtd_lcm_cmdin_cfg_t cc = { .url = o->lcm_url, .priority = aux_priority };
    cc.lim.n = g_cfg.model->n;
    for (int j = 0; j < g_cfg.model->n && j < RTD_LCM_MAX_JOINTS; j++) { /* more: cmdin_open refuses */
        cc.lim.q_min[j] = rtd_to_double(g_cfg.params.joint[j].q_soft_min);
        cc.lim.q_max[j] = rtd_to_double(g_cfg.params.joint[j].q_soft_max);
    }
    rtd_err_t le = rtd_lcm_mon_open(&g_mon, &mc);
    if (le == RTD_OK) le = rtd_lcm_cmdin_open(&g_cmdin, &cc);
    if (le == RTD_OK) le = rtd_lcm_mon_start(&g_mon);
    if (le == RTD_OK) le = rtd_lcm_cmdin_start(&g_cmdin);
    if (le != RTD_OK) {
        fprintf(stderr, "rtd-ctl: --lcm: %s\n", rtd_linux_err_str(le));
        return 3;
    }
    if (!g_use_lcm_transport) { /* the buses' worst-case load from the plan (not measured) */
        rtd_mit_load_cfg_t lc = { g_cfg.bitrate, (uint32_t)g_cfg.rate_hz, (uint32_t)g_cfg.load_warn_pct * 10000u,
                                  (uint32_t)g_cfg.load_max_pct * 10000u };
        rtd_mit_bus_load_t load[RTD_CAN_MAX_BUSES];
        (void)!rtd_mit_bus_load(g_cfg.joints, g_cfg.model->n, &lc, load);
        h->snap.n_bus = (int8_t)(g_cfg.n_bus < 4 ? g_cfg.n_bus : 4);
        for (int b = 0; b < h->snap.n_bus; b++) h->snap.bus_load[b] = load[b].load_ppm / 1e6;
    }
    h->lcm = 1;
    g_lcm_on = 1;
    printf("rtd-ctl: LCM monitor on %s every %ld periods; commands on %s, %s, %s\n", RTD_LCM_CH_STATUS, (long)o->lcm_decim,
           RTD_LCM_CH_TRAJECTORY, RTD_LCM_CH_SETPOINT, RTD_LCM_CH_MODE);
    return GO_ON;
}

/* The loop on the transport, on the system's clock or the simulator's (--lockstep). */
static void setup_loop(const rtd_transport_t tr, hook_t *h)
{
    g_loop.ctl = &g_ctl;
    g_loop.tr = tr;
    g_loop.clk = rtd_clock_sys;
    if (g_ls.on) {
        g_ls.L = &g_loop;
        g_ls.virt_ns = 0;
        g_ls.wake_real_ns = real_ns();
        g_loop.clk.now_ns = ls_now;
        g_loop.clk.sleep_until = ls_sleep_until;
        g_loop.clk.ctx = &g_ls;
    }
    g_loop.period_ns = 1000000000LL / g_cfg.rate_hz;
    g_loop.stop = g_ls.on ? &g_stop_boundary : &g_stop;
    g_loop.hook = hook;
    g_loop.hook_ctx = h;
    rtd_loop_prepare(&g_loop);
    g_ls.t0_ns = g_loop.t0_ns; /* virtual time counts from the first release */
}

/* The run until duration_s or a signal (unblocked here, in the loop's thread), then the
 * shutdown: a controlled stop for stop_ms, then exit motor mode everywhere. */
static void run(hook_t *h, const sigset_t *old_sigs)
{
    const uint64_t max = g_cfg.duration_s > 0 ? (uint64_t)(g_cfg.duration_s * g_cfg.rate_hz + 0.5) : 0;
    (void)getrusage(RUSAGE_THREAD, &g_ru_run[0]);
    pthread_sigmask(SIG_SETMASK, old_sigs, NULL);
    rtd_loop_run(&g_loop, max);
    (void)getrusage(RUSAGE_THREAD, &g_ru_run[1]);

    g_loop.stop = NULL;
    h->shutdown = 1;
    const uint64_t stop_periods = (uint64_t)g_cfg.stop_ms * (uint64_t)g_cfg.rate_hz / 1000u + 1u;
    rtd_loop_run(&g_loop, g_loop.st.periods + stop_periods);
    h->shutdown = 2;
    rtd_loop_run(&g_loop, g_loop.st.periods + 10);
    if (g_ls.on) { /* one last exchange: the simulator applies the last period's frames */
        if (!g_ls.failed) ls_exchange(&g_ls, g_loop.release_ns);
        close(g_ls.fd);
    }
}

/* The run's exit status: the lockstep's end, a fault latched, or 0. */
static int exit_status(void)
{
    if (g_ls.failed) {
        fprintf(stderr, "rtd-ctl: %s\n", g_ls.why);
        return RTD_LS_EXIT_PEER;
    }
    const uint32_t shutdown_bits = RTD_FAULT_STOP_REQ | RTD_FAULT_DISABLE_REQ;
    return (g_ctl.sup.faults & ~shutdown_bits) ? 1 : 0;
}

int main(int argc, char **argv)
{
    static opts_t o;
    static hook_t h;
    int r = parse_options(argc, argv, &o);
    if (r == GO_ON) r = load_config(&o);
    if (r != GO_ON) return r;
    print_plan(&g_cfg, o.path);
    if ((r = init_controller(o.path)) != GO_ON) return r;
    if (o.check) {
        printf("rtd-ctl: %s: configuration ok\n", o.path);
        return 0;
    }

    /* SIGINT and SIGTERM stay blocked in every thread started from here on (LCM's among them)
     * and are unblocked in this one, the loop's, when it starts: a signal always lands here. */
    sigset_t stop_sigs, old_sigs;
    sigemptyset(&stop_sigs);
    sigaddset(&stop_sigs, SIGINT);
    sigaddset(&stop_sigs, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_sigs, &old_sigs);
    rtd_transport_t tr;
    if ((r = open_transport(&o, &tr)) != GO_ON) return r;

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    rtd_rt_report_t rt;
    r = connect_lockstep();
    if (r == GO_ON) {
        rtd_rt_setup(o.no_rt ? 0 : g_cfg.priority, o.no_rt ? -1 : g_cfg.cpu, 256 * 1024, &rt);
        if (o.no_rt) rt.want_fifo = 0;
        h.cfg = &g_cfg;
        h.loop = &g_loop;
        if (o.record_path) r = reserve_record(&h);
    }
    if (r == GO_ON && o.use_lcm) r = open_lcm(&o, &rt, &h);
    if (r != GO_ON) {
        tr.ops->close(tr.self);
        return r;
    }
    setup_loop(tr, &h);
    run(&h, &old_sigs);
    tr.ops->close(tr.self);
    if (h.lcm) {
        h.lcm = 0;
        rtd_lcm_cmdin_close(&g_cmdin);
        rtd_lcm_mon_close(&g_mon);
    }

    print_report(&rt, &g_loop, &g_cfg, &h);
    if (o.record_path && write_record(&h, o.record_path, g_cfg.model->n, g_cfg.rate_hz)) {
        fprintf(stderr, "rtd-ctl: --record %s: %s\n", o.record_path, strerror(errno));
    }
    return exit_status();
}
