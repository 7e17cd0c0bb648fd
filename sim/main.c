/*
 * rtd-sim - the simulated arm and its MIT drives on SocketCAN buses (see sim/sim.h).
 *
 * Reads the controller's own configuration file (the model, the joint-to-bus map, the drive
 * ranges), so both ends of the bus agree by construction, then answers the controller's frames
 * until the duration is over or a signal arrives.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "rtd/linux/can.h"
#include "rtd/linux/lockstep.h"
#include "rtd/linux/opts.h"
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
            "                     channel (rtd/linux/lockstep.h): a period ends when every frame the controller\n"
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

/* The value v of option --name: a number in [lo, hi]. */
static int parse_num(const char *name, const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    const double x = strtod(v, &end);
    if (end == v || *end != '\0' || errno || !isfinite(x) || x < lo || x > hi) {
        fprintf(stderr, "rtd-sim: --%s '%s': expected a number in [%g, %g]\n", name, v, lo, hi);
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
        if (k >= n || parse_num("q0", w, -1e3, 1e3, &out[k])) {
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

/* ---------------------------------------------------------------- the command line */
/* What the command line asks for (usage()). */
typedef struct {
    const char *config, *q0_text, *script, *log_path, *state_path, *trace_path, *clock;
    const char *faults[RTD_SIM_MAX_FAULTS];
    int n_faults, lockstep, brakes, friction, rk4;
    double watchdog, coast, period, substep, noise_q, noise_qd, duration, seed, priority;
} options_t;

/* What a step of main returns to say that the program goes on (else: its exit status). */
enum { GO_ON = RTD_OPTS_GO_ON };

static int add_event(void *ctx, const char *v)
{
    (void)ctx;
    return rtd_sim_event_parse(&events, "rtd-sim", v);
}

static int set_integrator(void *ctx, const char *v)
{
    options_t *o = ctx;
    if (strcmp(v, "euler") == 0) {
        o->rk4 = 0;
    } else if (strcmp(v, "rk4") == 0) {
        o->rk4 = 1;
    } else {
        fprintf(stderr, "rtd-sim: --integrator '%s': expected euler or rk4\n", v);
        return -1;
    }
    return 0;
}

/* A --fault is kept as text: it is parsed once the configuration gives the number of joints. */
static int add_fault_text(void *ctx, const char *v)
{
    options_t *o = ctx;
    if (o->n_faults >= RTD_SIM_MAX_FAULTS) {
        fprintf(stderr, "rtd-sim: more than %d --fault options\n", RTD_SIM_MAX_FAULTS);
        return -1;
    }
    o->faults[o->n_faults++] = v;
    return 0;
}

static int print_usage(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    usage(stdout);
    return 0;
}

/* The command line into o, options in the order given; GO_ON, or the exit status (0 after
 * --help, 2 for a bad command line). */
static int parse_options(int argc, char **argv, options_t *o)
{
    *o = (options_t){ .clock = RTD_LS_DEFAULT_CLOCK, .friction = 1, .watchdog = RTD_LS_DEFAULT_WATCHDOG_S,
                      .substep = 1e-4, .duration = INFINITY, .seed = 1 };
    const rtd_opt_t table[] = {
        { "config", RTD_OPT_TEXT, .text = &o->config },
        { "lockstep", RTD_OPT_SET, .flag = &o->lockstep, .set = 1 },
        { "realtime", RTD_OPT_SET, .flag = &o->lockstep, .set = 0 },
        { "period", RTD_OPT_NUM, .num = &o->period, .lo = 1e-5, .hi = 1 },
        { "clock", RTD_OPT_TEXT, .text = &o->clock },
        { "watchdog", RTD_OPT_NUM, .num = &o->watchdog, .lo = 0.1, .hi = 3600 },
        { "at", RTD_OPT_CALL, .call = add_event },
        { "coast", RTD_OPT_NUM, .num = &o->coast, .lo = 0, .hi = 1e4 },
        { "substep", RTD_OPT_NUM, .num = &o->substep, .lo = 1e-6, .hi = 1e-2 },
        { "integrator", RTD_OPT_CALL, .call = set_integrator },
        { "no-friction", RTD_OPT_SET, .flag = &o->friction, .set = 0 },
        { "brakes", RTD_OPT_SET, .flag = &o->brakes, .set = 1 },
        { "q0", RTD_OPT_TEXT, .text = &o->q0_text },
        { "noise-q", RTD_OPT_NUM, .num = &o->noise_q, .lo = 0, .hi = 1 },
        { "noise-qd", RTD_OPT_NUM, .num = &o->noise_qd, .lo = 0, .hi = 10 },
        { "fault", RTD_OPT_CALL, .call = add_fault_text },
        { "script", RTD_OPT_TEXT, .text = &o->script },
        { "log", RTD_OPT_TEXT, .text = &o->log_path },
        { "state", RTD_OPT_TEXT, .text = &o->state_path },
        { "trace", RTD_OPT_TEXT, .text = &o->trace_path },
        { "duration", RTD_OPT_NUM, .num = &o->duration, .lo = 0, .hi = 1e7 },
        { "seed", RTD_OPT_NUM, .num = &o->seed, .lo = 0, .hi = 1e15 },
        { "priority", RTD_OPT_NUM, .num = &o->priority, .lo = 1, .hi = 99 },
        { "help", RTD_OPT_HELP, .call = print_usage },
    };
    const int r = rtd_opts_parse("rtd-sim", table, (int)(sizeof table / sizeof table[0]), argc, argv, o, NULL);
    if (r != GO_ON) return r;
    if (!o->config) {
        fprintf(stderr, "rtd-sim: --config FILE is required (see --help)\n");
        return 2;
    }
    return GO_ON;
}

/* ---------------------------------------------------------------- set-up */
/* The start pose: the configuration's home pose, or --q0 (warned of outside the limits). */
static int initial_pose(const options_t *o, double q0[RTD_MAX_JOINTS])
{
    memcpy(q0, cfg.q0, sizeof cfg.q0);
    if (!o->q0_text) return 0;
    if (parse_list(o->q0_text, cfg.model->n, q0)) return -1;
    rtd_sim_warn_q0("rtd-sim", cfg.model, q0);
    return 0;
}

/* The plant's and the drives' settings from the command line. */
static void configure_sim(const options_t *o)
{
    sim.brakes = o->brakes;
    sim.period = o->period > 0 ? o->period : cfg.period;
    sim.plant.substep = o->substep;
    sim.plant.integrator = o->rk4 ? RTD_SIM_RK4 : RTD_SIM_EULER;
    sim.plant.friction = o->friction;
    sim.noise_q = o->noise_q;
    sim.noise_qd = o->noise_qd;
}

/* Every --fault, then the faults of the --script. */
static int add_faults(const options_t *o)
{
    char err[1500];
    for (int k = 0; k < o->n_faults; k++) {
        rtd_sim_fault_t f;
        if (rtd_sim_parse_fault(o->faults[k], cfg.model->n, &f, err, sizeof err) || rtd_sim_add_fault(&sim, &f)) {
            fprintf(stderr, "rtd-sim: --fault '%s': %s\n", o->faults[k], err);
            return -1;
        }
    }
    if (o->script && rtd_sim_load_script(&sim, o->script, err, sizeof err)) {
        fprintf(stderr, "rtd-sim: --script: %s\n", err);
        return -1;
    }
    return 0;
}

/* The frame log and the state trace, those asked for. */
static int open_outputs(const options_t *o)
{
    if (o->log_path && rtd_sim_open_log(&sim, o->log_path)) {
        fprintf(stderr, "rtd-sim: --log %s: %s\n", o->log_path, strerror(errno));
        return -1;
    }
    if (o->trace_path && rtd_sim_open_trace(&sim, o->trace_path)) {
        fprintf(stderr, "rtd-sim: --trace %s: %s\n", o->trace_path, strerror(errno));
        return -1;
    }
    return 0;
}

/* The configuration, then the simulator with its faults, log and trace; GO_ON, or the exit
 * status. */
static int set_up(const options_t *o)
{
    char err[1500];
    if (rtd_sim_config_load(o->config, &cfg, err, sizeof err)) {
        fprintf(stderr, "rtd-sim: %s\n", err);
        return 2;
    }
    double q0[RTD_MAX_JOINTS];
    if (initial_pose(o, q0)) return 2;
    rtd_sim_init(&sim, cfg.model, cfg.joints, q0, (uint64_t)o->seed);
    sim.lockstep = o->lockstep;
    sim.clocked = o->lockstep;
    if (events.n && !o->lockstep) {
        fprintf(stderr, "rtd-sim: --at needs --lockstep (events happen in simulated time)\n");
        return 2;
    }
    configure_sim(o);
    if (add_faults(o) || open_outputs(o)) return 2;
    return GO_ON;
}

/* The drives' side of the bus: receive the commands (the drives' ids), send replies; GO_ON, or
 * the exit status. */
static int open_bus(void)
{
    rtd_can_bus_cfg_t bus[RTD_CAN_MAX_BUSES];
    memset(bus, 0, sizeof bus);
    for (int b = 0; b < cfg.n_bus; b++) bus[b].ifname = cfg.ifname[b];
    for (int j = 0; j < cfg.model->n; j++) {
        rtd_can_bus_cfg_t *bc = &bus[cfg.joints[j].bus];
        bc->rx_ids[bc->n_rx_ids++] = cfg.joints[j].can_id;
    }
    const rtd_err_t e = rtd_can_open(&can, bus, cfg.n_bus, NULL, NULL);
    if (e != RTD_OK) {
        fprintf(stderr, "rtd-sim: opening bus %d (%s): %s\n", can.failed_bus,
                can.failed_bus >= 0 ? cfg.ifname[can.failed_bus] : "?", rtd_linux_err_str(e));
        return 1;
    }
    return GO_ON;
}

/* --priority: SCHED_FIFO and locked memory, when allowed (said either way). */
static void take_priority(double priority)
{
    if (priority <= 0) return;
    const struct sched_param sp = { .sched_priority = (int)priority };
    const int fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
    const int locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    fprintf(stderr, "rtd-sim: SCHED_FIFO %d %s, memory %s\n", (int)priority, fifo ? "obtained" : "refused",
            locked ? "locked" : "not locked");
}

/* ---------------------------------------------------------------- the run */
/* Lockstep: the clocked run (sim/events.h) with this program's parts; its exit status. */
static int run_lockstep(const options_t *o)
{
    const rtd_sim_clocked_t run = { .prog = "rtd-sim", .clock = o->clock, .watchdog_s = o->watchdog,
                                    .duration_s = o->duration, .coast_s = o->coast, .stop = &stop_requested,
                                    .inputs = "let the frames its tick counts arrive", .events = &events,
                                    .log = sim.log, .t = &sim.plant.t, .inputs_in = frames_in,
                                    .wait_inputs = wait_frames, .advance = apply_frames, .reply = send_replies,
                                    .coast_step = coast_round };
    return rtd_sim_clocked_run(&run);
}

/* Real time: the plant on the wall clock, every command answered at once, until the duration
 * is over or a signal arrives. */
static void run_realtime(double duration)
{
    struct pollfd pfd[RTD_CAN_MAX_BUSES];
    for (int b = 0; b < cfg.n_bus; b++) {
        pfd[b].fd = can.bus[b].fd;
        pfd[b].events = POLLIN;
    }
    const double t_start = now_s();
    while (!stop_requested) {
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

/* The run, lockstep or real time, after the banner; its exit status. */
static int run(const options_t *o)
{
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    fprintf(stderr, "rtd-sim: %s, %d joints on %d bus(es), %s, period %.6f s, substep %.6f s (%s)\n",
            cfg.model->name, cfg.model->n, cfg.n_bus, o->lockstep ? "lockstep" : "real time", sim.period, o->substep,
            o->rk4 ? "rk4" : "semi-implicit euler");
    if (o->lockstep) return run_lockstep(o);
    run_realtime(o->duration);
    return 0;
}

/* ---------------------------------------------------------------- the end */
/* The frame log and the buses closed, and what the run did, on stderr. */
static void finish(void)
{
    rtd_sim_close_log(&sim);
    rtd_can_close(&can);
    fprintf(stderr, "rtd-sim: stopped at t = %.3f s: %llu rounds, %llu frames in, %llu out, %u rejected\n",
            sim.plant.t, (unsigned long long)sim.rounds, (unsigned long long)sim.frames_in,
            (unsigned long long)sim.frames_out,
            sim.diag.rx_bad_len + sim.diag.rx_rtr + sim.diag.rx_eff + sim.diag.rx_foreign_id);
}

/* --state: the final time and joint positions and velocities. */
static int write_state(const char *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp) {
        fprintf(stderr, "rtd-sim: --state %s: %s\n", path, strerror(errno));
        return -1;
    }
    fprintf(fp, "t %.9f\nq", sim.plant.t);
    for (int j = 0; j < sim.n; j++) fprintf(fp, " %.9g", sim.plant.q[j]);
    fprintf(fp, "\nqd");
    for (int j = 0; j < sim.n; j++) fprintf(fp, " %.9g", sim.plant.qd[j]);
    fprintf(fp, "\n");
    fclose(fp);
    return 0;
}

int main(int argc, char **argv)
{
    options_t o;
    int status = parse_options(argc, argv, &o);
    if (status == GO_ON) status = set_up(&o);
    if (status == GO_ON) status = open_bus();
    if (status != GO_ON) return status;
    take_priority(o.priority);
    status = run(&o);
    finish();
    if (o.state_path && write_state(o.state_path)) return 1;
    return status;
}
