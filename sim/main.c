/*
 * rtd-sim - the simulated arm and its MIT drives on SocketCAN buses (see sim/sim.h).
 *
 * Reads the controller's own configuration file (the model, the joint-to-bus map, the drive
 * ranges), so both ends of the bus agree by construction, then answers the controller's frames
 * until the duration is over or a signal arrives.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "rtd/can.h"
#include "rtd/lockstep.h"
#include "sim/events.h"
#include "sim/sim.h"
#include "sim/sim_config.h"

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: rtd-sim --config FILE [options]\n"
            "\n"
            "Emulates the arm of FILE's model and one MIT drive per joint on FILE's CAN buses.\n"
            "\n"
            "  --config FILE      the controller's configuration: the robot (urdf = FILE, read at start-up,\n"
            "                     or model = NAME), buses, drive ranges, home pose\n"
            "  --lockstep         keep the run's virtual clock with rtd-ctl --lockstep over a local clock\n"
            "                     channel (rtd/lockstep.h): a period ends when every frame the controller\n"
            "                     sent in it has been applied; no wall-clock deadline (deterministic)\n"
            "  --clock NAME       the clock channel (default " RTD_LS_DEFAULT_CLOCK "; '@': abstract, local to\n"
            "                     the network namespace)\n"
            "  --watchdog S       lockstep: give up (exit 4) when the controller has not connected or\n"
            "                     sent its period's tick for S s of wall time (default 5)\n"
            "  --at 'T [lcm=N] CMD'  lockstep: run the shell command CMD when the simulated time reaches\n"
            "                     T s, with the controller waiting (repeatable): a signal, a bus going\n"
            "                     down, a command sent from outside lands in the same period every run;\n"
            "                     lcm=N: CMD sends N LCM commands that rtd-ctl must have handled before\n"
            "                     its next period\n"
            "  --coast S          lockstep: after the controller closes the clock, go on S s of simulated\n"
            "                     time without it (its drives' watchdog takes over), then stop\n"
            "  --realtime         run on the wall clock, answer each command at once (default)\n"
            "  --period S         lockstep period, s (default: the configuration's rate)\n"
            "  --substep S        longest integration step, s (default 1e-4: 10 kHz)\n"
            "  --integrator NAME  euler (semi-implicit, default) or rk4\n"
            "  --no-friction      leave the model's friction out of the plant\n"
            "  --brakes           a joint is held by a brake until its drive, in motor mode, has a command\n"
            "  --q0 A,B,...       initial joint positions, rad or m, in the model's joint order (default:\n"
            "                     the configuration's home pose, each joint's 'home' key)\n"
            "  --noise-q SD       sensor noise on positions, rad (standard deviation)\n"
            "  --noise-qd SD      sensor noise on velocities, rad/s\n"
            "  --fault SPEC       inject a fault (repeatable); SPEC is\n"
            "                     KIND [joint=J|all] [from=T0] [to=T1] [p=PROB] [value=V]\n"
            "                     KIND: drop delay stale corrupt short rtr eff flood drive-error\n"
            "                     over-temp silent restart jump bus-off (value = the bus); times\n"
            "                     in s since start\n"
            "  --script FILE      faults from a file, one SPEC per line ('#' comments)\n"
            "  --log FILE         frame log: every frame received, with time and decoded values, and\n"
            "                     every fault applied to a reply (drop, stale, corrupt, ...)\n"
            "  --state FILE       at exit, write the final time and joint positions and velocities\n"
            "  --trace FILE       the plant's state (q, qd, applied torque) every round or period\n"
            "  --duration S       stop after S seconds of simulated time (default: until a signal)\n"
            "  --seed N           seed of noise and random faults (default 1)\n"
            "  --priority P       run under SCHED_FIFO at priority P (1..99) with memory locked,\n"
            "                     when allowed (a controller under test needs a prompt partner)\n"
            "  --help             this text\n");
}

static int parse_num(const char *opt, const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    const double x = strtod(v, &end);
    if (end == v || *end != '\0' || errno || !isfinite(x) || x < lo || x > hi) {
        fprintf(stderr, "rtd-sim: %s '%s': expected a number in [%g, %g]\n", opt, v, lo, hi);
        return -1;
    }
    *out = x;
    return 0;
}

static int parse_list(const char *v, int n, double *out)
{
    char buf[512];
    if (strlen(v) >= sizeof buf) {
        fprintf(stderr, "rtd-sim: --q0: list too long\n");
        return -1;
    }
    strcpy(buf, v);
    int k = 0;
    char *save = NULL;
    for (char *w = strtok_r(buf, ",", &save); w; w = strtok_r(NULL, ",", &save)) {
        if (k >= n || parse_num("--q0", w, -1e3, 1e3, &out[k])) {
            if (k >= n) fprintf(stderr, "rtd-sim: --q0: more than %d values\n", n);
            return -1;
        }
        k++;
    }
    if (k != n) {
        fprintf(stderr, "rtd-sim: --q0: %d values for %d joints\n", k, n);
        return -1;
    }
    return 0;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static rtd_sim_t sim;
static rtd_can_t can;
static rtd_sim_config_t cfg;

static rtd_sim_events_t events; /* --at, in simulated time (lockstep) */

/* Every frame waiting on the buses in, every reply due by time t out (t: simulated time in
 * lockstep, seconds since start in real time). */
static int by_time(const void *a, const void *b)
{
    const int64_t x = ((const rtd_can_frame_t *)a)->timestamp_ns, y = ((const rtd_can_frame_t *)b)->timestamp_ns;
    return (x > y) - (x < y);
}

/* ---------------------------------------------------------------- lockstep on the clock */
/* The frames of one controller period, in the order the kernel received them; ties (one
 * timestamp for two frames) in the order the controller sends them: by joint. */
typedef struct {
    rtd_can_frame_t f;
    int joint, index;
} pending_t;
#define MAX_PENDING 1024
static pending_t pend[MAX_PENDING];
static int n_pend;

static int by_arrival(const void *a, const void *b)
{
    const pending_t *x = a, *y = b;
    if (x->f.timestamp_ns != y->f.timestamp_ns) return x->f.timestamp_ns < y->f.timestamp_ns ? -1 : 1;
    if (x->joint != y->joint) return x->joint < y->joint ? -1 : 1;
    return (x->index > y->index) - (x->index < y->index);
}

static void drain(void)
{
    rtd_can_frame_t in[64];
    int got;
    while (n_pend < MAX_PENDING && (got = rtd_can_recv(&can, in, 64)) > 0) {
        for (int i = 0; i < got && n_pend < MAX_PENDING; i++) {
            if (in[i].flags & RTD_CAN_FLAG_ERR) continue;
            pending_t *p = &pend[n_pend];
            p->f = in[i];
            p->index = n_pend++;
            p->joint = sim.n;
            for (int j = 0; j < sim.n; j++) {
                if (cfg.joints[j].can_id == in[i].id && cfg.joints[j].bus == in[i].bus) p->joint = j;
            }
        }
    }
}

/* A frame the controller's kernel filter passes (rtd_can_open_mit: standard data frames on the
 * reply ids of the bus, and error frames): what its side of the clock counts. */
static int ctl_receives(const rtd_can_frame_t *f)
{
    if (f->flags & RTD_CAN_FLAG_ERR) return 1;
    if (f->flags & (RTD_CAN_FLAG_EFF | RTD_CAN_FLAG_RTR)) return 0;
    for (int j = 0; j < sim.n; j++) {
        if (cfg.joints[j].bus == f->bus && cfg.joints[j].reply_id == f->id) return 1;
    }
    return 0;
}

/* The clocked run's parts (sim/events.h): the frames of the tick in, applied, the plant on to
 * the tick's time, the replies out and counted as the controller's filter sees them. */
static uint64_t to_ctl[RTD_LS_MAX_BUS];

static int frames_in(void *ctx, const rtd_ls_msg_t *m)
{
    (void)ctx;
    drain();
    if (n_pend >= MAX_PENDING) return 1;
    for (int b = 0; b < cfg.n_bus; b++) {
        if (can.bus[b].diag.rx_frames < m->frames[b]) return 0;
    }
    return 1;
}

static void wait_frames(void *ctx)
{
    (void)ctx;
    struct pollfd p[RTD_CAN_MAX_BUSES];
    for (int b = 0; b < cfg.n_bus; b++) p[b] = (struct pollfd){ can.bus[b].fd, POLLIN, 0 };
    (void)poll(p, (nfds_t)cfg.n_bus, 100);
}

static void apply_frames(void *ctx, const double t_end)
{
    (void)ctx;
    qsort(pend, (size_t)n_pend, sizeof pend[0], by_arrival);
    for (int i = 0; i < n_pend; i++) rtd_sim_on_frame(&sim, &pend[i].f, sim.plant.t);
    n_pend = 0;
    rtd_sim_end_round(&sim, t_end);
}

static void send_replies(void *ctx, rtd_ls_msg_t *tock)
{
    (void)ctx;
    rtd_can_frame_t out[RTD_SIM_OUT_QUEUE];
    rtd_err_t st[RTD_SIM_OUT_QUEUE];
    const int k = rtd_sim_take(&sim, sim.plant.t, out, RTD_SIM_OUT_QUEUE);
    if (k > 0) rtd_can_send(&can, out, k, st);
    for (int i = 0; i < k; i++) {
        if (st[i] == RTD_OK && ctl_receives(&out[i]) && out[i].bus < RTD_LS_MAX_BUS) to_ctl[out[i].bus]++;
    }
    memcpy(tock->frames, to_ctl, sizeof tock->frames);
}

static void coast_round(void *ctx)
{
    (void)ctx;
    rtd_sim_end_round(&sim, sim.plant.t + sim.period);
}

static void exchange(double t)
{
    rtd_can_frame_t in[256], out[RTD_SIM_OUT_QUEUE];
    int k = 0, got;
    while (k < 256 && (got = rtd_can_recv(&can, in + k, 256 - k)) > 0) k += got;
    /* rtd_can_recv drains bus 0 before bus 1: put the frames of all buses back in the order the
     * kernel received them, so one controller period stays one command round */
    qsort(in, (size_t)k, sizeof in[0], by_time);
    for (int i = 0; i < k; i++) {
        if (!(in[i].flags & RTD_CAN_FLAG_ERR)) rtd_sim_on_frame(&sim, &in[i], sim.lockstep ? sim.plant.t : t);
    }
    const int m = rtd_sim_take(&sim, sim.lockstep ? sim.plant.t : t, out, RTD_SIM_OUT_QUEUE);
    if (m > 0) rtd_can_send(&can, out, m, NULL);
}

int main(int argc, char **argv)
{
    enum { O_CONFIG = 1, O_LOCKSTEP, O_REALTIME, O_CLOCK, O_WATCHDOG, O_AT, O_COAST, O_PERIOD, O_SUBSTEP, O_INTEGRATOR, O_NOFRICTION, O_BRAKES, O_Q0, O_NOISE_Q,
           O_NOISE_QD, O_FAULT, O_SCRIPT, O_LOG, O_STATE, O_TRACE, O_DURATION, O_SEED, O_PRIORITY, O_HELP };
    static const struct option opts[] = {
        { "config", required_argument, 0, O_CONFIG }, { "lockstep", no_argument, 0, O_LOCKSTEP },
        { "realtime", no_argument, 0, O_REALTIME }, { "period", required_argument, 0, O_PERIOD },
        { "clock", required_argument, 0, O_CLOCK }, { "watchdog", required_argument, 0, O_WATCHDOG },
        { "at", required_argument, 0, O_AT }, { "coast", required_argument, 0, O_COAST },
        { "substep", required_argument, 0, O_SUBSTEP }, { "integrator", required_argument, 0, O_INTEGRATOR },
        { "no-friction", no_argument, 0, O_NOFRICTION },
        { "brakes", no_argument, 0, O_BRAKES }, { "q0", required_argument, 0, O_Q0 },
        { "noise-q", required_argument, 0, O_NOISE_Q }, { "noise-qd", required_argument, 0, O_NOISE_QD },
        { "fault", required_argument, 0, O_FAULT }, { "script", required_argument, 0, O_SCRIPT },
        { "log", required_argument, 0, O_LOG }, { "state", required_argument, 0, O_STATE },
        { "trace", required_argument, 0, O_TRACE },
        { "duration", required_argument, 0, O_DURATION }, { "seed", required_argument, 0, O_SEED },
        { "priority", required_argument, 0, O_PRIORITY },
        { "help", no_argument, 0, O_HELP }, { 0, 0, 0, 0 },
    };
    const char *config = NULL, *q0_text = NULL, *script = NULL, *log_path = NULL, *state_path = NULL, *trace_path = NULL;
    const char *faults[RTD_SIM_MAX_FAULTS];
    int n_faults = 0, lockstep = 0, brakes = 0, friction = 1, rk4 = 0;
    const char *clock = RTD_LS_DEFAULT_CLOCK;
    double watchdog = RTD_LS_DEFAULT_WATCHDOG_S, coast = 0;
    double period = 0, substep = 1e-4, noise_q = 0, noise_qd = 0, duration = INFINITY, seed = 1, priority = 0;
    int c;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (c) {
        case O_CONFIG: config = optarg; break;
        case O_LOCKSTEP: lockstep = 1; break;
        case O_REALTIME: lockstep = 0; break;
        case O_CLOCK: clock = optarg; break;
        case O_WATCHDOG: if (parse_num("--watchdog", optarg, 0.1, 3600, &watchdog)) return 2; break;
        case O_AT: if (rtd_sim_event_parse(&events, "rtd-sim", optarg)) return 2; break;
        case O_COAST: if (parse_num("--coast", optarg, 0, 1e4, &coast)) return 2; break;
        case O_PERIOD: if (parse_num("--period", optarg, 1e-5, 1, &period)) return 2; break;
        case O_SUBSTEP: if (parse_num("--substep", optarg, 1e-6, 1e-2, &substep)) return 2; break;
        case O_INTEGRATOR:
            if (strcmp(optarg, "euler") == 0) rk4 = 0;
            else if (strcmp(optarg, "rk4") == 0) rk4 = 1;
            else {
                fprintf(stderr, "rtd-sim: --integrator '%s': expected euler or rk4\n", optarg);
                return 2;
            }
            break;
        case O_NOFRICTION: friction = 0; break;
        case O_BRAKES: brakes = 1; break;
        case O_Q0: q0_text = optarg; break;
        case O_NOISE_Q: if (parse_num("--noise-q", optarg, 0, 1, &noise_q)) return 2; break;
        case O_NOISE_QD: if (parse_num("--noise-qd", optarg, 0, 10, &noise_qd)) return 2; break;
        case O_FAULT:
            if (n_faults >= RTD_SIM_MAX_FAULTS) {
                fprintf(stderr, "rtd-sim: more than %d --fault options\n", RTD_SIM_MAX_FAULTS);
                return 2;
            }
            faults[n_faults++] = optarg;
            break;
        case O_SCRIPT: script = optarg; break;
        case O_LOG: log_path = optarg; break;
        case O_STATE: state_path = optarg; break;
        case O_TRACE: trace_path = optarg; break;
        case O_DURATION: if (parse_num("--duration", optarg, 0, 1e7, &duration)) return 2; break;
        case O_SEED: if (parse_num("--seed", optarg, 0, 1e15, &seed)) return 2; break;
        case O_PRIORITY: if (parse_num("--priority", optarg, 1, 99, &priority)) return 2; break;
        case O_HELP: usage(stdout); return 0;
        default:
            fprintf(stderr, "rtd-sim: unknown or incomplete option '%s' (see --help)\n", argv[optind - 1]);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "rtd-sim: unexpected argument '%s' (see --help)\n", argv[optind]);
        return 2;
    }
    if (!config) {
        fprintf(stderr, "rtd-sim: --config FILE is required (see --help)\n");
        return 2;
    }
    char err[1500];
    if (rtd_sim_config_load(config, &cfg, err, sizeof err)) {
        fprintf(stderr, "rtd-sim: %s\n", err);
        return 2;
    }
    const int n = cfg.model->n;
    double q0[RTD_MAX_JOINTS];
    memcpy(q0, cfg.q0, sizeof q0);
    if (q0_text && parse_list(q0_text, n, q0)) return 2;
    if (q0_text) rtd_sim_warn_q0("rtd-sim", cfg.model, q0);

    rtd_sim_init(&sim, cfg.model, cfg.joints, q0, (uint64_t)seed);
    sim.lockstep = lockstep;
    sim.clocked = lockstep;
    if (events.n && !lockstep) {
        fprintf(stderr, "rtd-sim: --at needs --lockstep (events happen in simulated time)\n");
        return 2;
    }
    sim.brakes = brakes;
    sim.period = period > 0 ? period : cfg.period;
    sim.plant.substep = substep;
    sim.plant.integrator = rk4 ? RTD_SIM_RK4 : RTD_SIM_EULER;
    sim.plant.friction = friction;
    sim.noise_q = noise_q;
    sim.noise_qd = noise_qd;
    for (int k = 0; k < n_faults; k++) {
        rtd_sim_fault_t f;
        if (rtd_sim_parse_fault(faults[k], n, &f, err, sizeof err) || rtd_sim_add_fault(&sim, &f)) {
            fprintf(stderr, "rtd-sim: --fault '%s': %s\n", faults[k], err);
            return 2;
        }
    }
    if (script && rtd_sim_load_script(&sim, script, err, sizeof err)) {
        fprintf(stderr, "rtd-sim: --script: %s\n", err);
        return 2;
    }
    if (log_path && rtd_sim_open_log(&sim, log_path)) {
        fprintf(stderr, "rtd-sim: --log %s: %s\n", log_path, strerror(errno));
        return 2;
    }
    if (trace_path && rtd_sim_open_trace(&sim, trace_path)) {
        fprintf(stderr, "rtd-sim: --trace %s: %s\n", trace_path, strerror(errno));
        return 2;
    }
    /* The drives' side of the bus: receive the commands (the drives' ids), send replies. */
    rtd_can_bus_cfg_t bus[RTD_CAN_MAX_BUSES];
    memset(bus, 0, sizeof bus);
    for (int b = 0; b < cfg.n_bus; b++) bus[b].ifname = cfg.ifname[b];
    for (int j = 0; j < n; j++) {
        rtd_can_bus_cfg_t *bc = &bus[cfg.joints[j].bus];
        bc->rx_ids[bc->n_rx_ids++] = cfg.joints[j].can_id;
    }
    const rtd_err_t e = rtd_can_open(&can, bus, cfg.n_bus, NULL, NULL);
    if (e != RTD_OK) {
        fprintf(stderr, "rtd-sim: opening bus %d (%s): %s\n", can.failed_bus,
                can.failed_bus >= 0 ? cfg.ifname[can.failed_bus] : "?", rtd_err_str(e));
        return 1;
    }
    if (priority > 0) {
        const struct sched_param sp = { .sched_priority = (int)priority };
        const int fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
        const int locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
        fprintf(stderr, "rtd-sim: SCHED_FIFO %d %s, memory %s\n", (int)priority, fifo ? "obtained" : "refused",
                locked ? "locked" : "not locked");
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    struct pollfd pfd[RTD_CAN_MAX_BUSES];
    for (int b = 0; b < cfg.n_bus; b++) {
        pfd[b].fd = can.bus[b].fd;
        pfd[b].events = POLLIN;
    }
    fprintf(stderr, "rtd-sim: %s, %d joints on %d bus(es), %s, period %.6f s, substep %.6f s (%s)\n",
            cfg.model->name, n, cfg.n_bus, lockstep ? "lockstep" : "real time", sim.period, substep,
            rk4 ? "rk4" : "semi-implicit euler");
    const double t_start = now_s();
    int status = 0;
    if (lockstep) {
        const rtd_sim_clocked_t run = { .prog = "rtd-sim", .clock = clock, .watchdog_s = watchdog, .duration_s = duration,
                                        .coast_s = coast, .stop = &stop_requested,
                                        .inputs = "let the frames its tick counts arrive", .events = &events,
                                        .log = sim.log, .t = &sim.plant.t, .inputs_in = frames_in,
                                        .wait_inputs = wait_frames, .advance = apply_frames, .reply = send_replies,
                                        .coast_step = coast_round };
        status = rtd_sim_clocked_run(&run);
    }
    while (!lockstep && !stop_requested) {
        {
            const double t = now_s() - t_start;
            if (t >= duration) break;
            poll(pfd, (nfds_t)cfg.n_bus, 0);
            rtd_sim_advance(&sim, t);
            exchange(t);
            if (sim.trace && t >= sim.trace_next) {
                rtd_sim_trace(&sim);
                sim.trace_next = t + sim.period;
            }
            struct timespec nap = { 0, 50000 };
            nanosleep(&nap, NULL);
        }
    }
    rtd_sim_close_log(&sim);
    rtd_can_close(&can);
    fprintf(stderr, "rtd-sim: stopped at t = %.3f s: %llu rounds, %llu frames in, %llu out, %u rejected\n",
            sim.plant.t, (unsigned long long)sim.rounds, (unsigned long long)sim.frames_in,
            (unsigned long long)sim.frames_out,
            sim.diag.rx_bad_len + sim.diag.rx_rtr + sim.diag.rx_eff + sim.diag.rx_foreign_id);
    if (state_path) {
        FILE *fp = fopen(state_path, "w");
        if (!fp) {
            fprintf(stderr, "rtd-sim: --state %s: %s\n", state_path, strerror(errno));
            return 1;
        }
        fprintf(fp, "t %.9f\nq", sim.plant.t);
        for (int j = 0; j < n; j++) fprintf(fp, " %.9g", sim.plant.q[j]);
        fprintf(fp, "\nqd");
        for (int j = 0; j < n; j++) fprintf(fp, " %.9g", sim.plant.qd[j]);
        fprintf(fp, "\n");
        fclose(fp);
    }
    return status;
}
