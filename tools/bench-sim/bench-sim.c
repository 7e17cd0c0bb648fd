/*
 * bench-sim - the simulator's real-time factor: simulated seconds per wall-clock second of what
 * rtd-sim computes, on one thread, without the buses. A report, never a test.
 *
 * Two rows per integrator:
 *   plant   rtd_sim_plant_step alone (sim/plant.c: forward dynamics with friction and end stops),
 *           advanced one round at a time with the torques of the same PD target as below,
 *           held over the round (no drive emulation);
 *   rtd-sim what rtd-sim does per command round in real time (sim/sim.c): every joint's MIT
 *           command frame is decoded (rtd_sim_on_frame: the plant and the drives' law integrated
 *           up to the frame's time at every substep), its reply packed and taken (rtd_sim_take).
 *           The commands are packed here each round (a PD target moving by 0.2 rad at 0.5 Hz
 *           about the home pose, so the arm moves): the controller's side, a few ns a joint.
 * The integration step is --substep (default 1e-4 s: 10 kHz, rtd-sim's default), the command
 * rounds come at --rate (default 1000 Hz). Wall time is CLOCK_MONOTONIC, CPU time the thread's
 * own (CLOCK_THREAD_CPUTIME_ID): on a shared machine the two differ by what others took. Each
 * row ends with /proc/loadavg as it was when the row was done.
 *
 * usage: bench-sim [--config FILE] [--seconds S] [--substep S] [--rate HZ] [--integrator euler|rk4|both]
 *        default configs/ur5-vcan.conf, 20 simulated seconds per row, both integrators
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../bench/bench-load.h"

#include "rtd/linux/opts.h"
#include "rtd/mit.h"
#include "sim/sim.h"
#include "sim/sim_config.h"

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *loadavg(void) { return rtd_bench_loadavg(); }

static rtd_sim_config_t CFG;
static rtd_sim_t SIM;
static rtd_sim_plant_t PLANT;

static void report(const char *what, const char *integ, double sim_s, double wall, double cpu, double substep,
                   long substeps, int rate)
{
    printf("sim-rtf %s %-7s %s substep %.0e s (%.0f kHz), rounds at %d Hz: %.1f simulated s in %.3f s wall, %.3f s CPU:"
           " real-time factor %.1f (CPU %.1f), %.2f us per substep; load %s\n",
           CFG.model->name, what, integ, substep, 1e-3 / substep, rate, sim_s, wall, cpu, sim_s / wall, sim_s / cpu,
           1e6 * cpu / (double)substeps, loadavg());
}

static void bench_plant(rtd_sim_integrator_t integ, double seconds, double substep, int rate)
{
    rtd_sim_plant_init(&PLANT, CFG.model, CFG.q0);
    PLANT.integrator = integ;
    PLANT.substep = substep;
    double tau[RTD_MAX_JOINTS] = { 0 };
    const long rounds = (long)(seconds * rate + 0.5);
    const double dt = 1.0 / rate;
    const double w0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_THREAD_CPUTIME_ID);
    for (long k = 1; k <= rounds; k++) {
        const double off = 0.2 * sin(2 * M_PI * 0.5 * (double)k * dt);
        for (int j = 0; j < CFG.model->n; j++) tau[j] = 200.0 * (CFG.q0[j] + off - PLANT.q[j]) - 5.0 * PLANT.qd[j];
        rtd_sim_plant_step(&PLANT, dt, tau);
    }
    const double w1 = clock_s(CLOCK_MONOTONIC), c1 = clock_s(CLOCK_THREAD_CPUTIME_ID);
    const long per_round = (long)ceil(dt / substep - 1e-9);
    int finite = 1;
    for (int j = 0; j < CFG.model->n; j++) finite = finite && isfinite(PLANT.q[j]);
    report("plant", integ == RTD_SIM_RK4 ? "rk4" : "euler", (double)rounds * dt, w1 - w0, c1 - c0, substep,
           rounds * per_round, rate);
    if (!finite) printf("  (the plant's state is not finite at the end)\n");
}

static int bench_sim(rtd_sim_integrator_t integ, double seconds, double substep, int rate)
{
    const int n = CFG.model->n;
    rtd_sim_init(&SIM, CFG.model, CFG.joints, CFG.q0, 1);
    SIM.plant.integrator = integ;
    SIM.plant.substep = substep;
    for (int j = 0; j < n; j++) rtd_sim_drive_enter(&SIM.drive[j], 0.0);
    const long rounds = (long)(seconds * rate + 0.5);
    const double dt = 1.0 / rate;
    rtd_can_frame_t fr[RTD_MAX_JOINTS], out[RTD_SIM_OUT_QUEUE];
    uint64_t replies = 0;
    const double w0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_THREAD_CPUTIME_ID);
    for (long k = 1; k <= rounds; k++) {
        const double t = (double)k * dt;
        const double off = 0.2 * sin(2 * M_PI * 0.5 * t);
        for (int j = 0; j < n; j++) {
            const rtd_mit_cmd_t c = { rtd_from_double(CFG.q0[j] + off), rtd_zero(), RTD_K(200.0), RTD_K(5.0), rtd_zero() };
            rtd_mit_pack_cmd(&CFG.joints[j], &c, &fr[j], NULL);
        }
        for (int j = 0; j < n; j++) rtd_sim_on_frame(&SIM, &fr[j], t);
        replies += (uint64_t)rtd_sim_take(&SIM, t, out, RTD_SIM_OUT_QUEUE);
    }
    const double w1 = clock_s(CLOCK_MONOTONIC), c1 = clock_s(CLOCK_THREAD_CPUTIME_ID);
    const long per_round = (long)ceil(dt / substep - 1e-9);
    report("rtd-sim", integ == RTD_SIM_RK4 ? "rk4" : "euler", (double)rounds * dt, w1 - w0, c1 - c0, substep,
           rounds * per_round, rate);
    int ok = replies == (uint64_t)rounds * (uint64_t)n;
    for (int j = 0; j < n; j++) ok = ok && isfinite(SIM.plant.q[j]) && SIM.drive[j].motor_on;
    if (!ok) {
        fprintf(stderr, "bench-sim: the run did not go as meant: %llu replies of %llu, or a drive left motor mode, or"
                        " the state is not finite\n", (unsigned long long)replies, (unsigned long long)rounds * (uint64_t)n);
        return 1;
    }
    return 0;
}

/* ------------------------------------------------------------------ the command line */

#define USAGE "usage: bench-sim [--config FILE] [--seconds S] [--substep S] [--rate HZ] [--integrator euler|rk4|both]\n"

/* What the command line asks for (the defaults: rtd-sim's). */
typedef struct {
    const char *config, *integ;
    double seconds, substep, rate; /* --rate a whole number, checked against its range in main */
} args_t;

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    printf(USAGE
           "       bench-sim -h | --help\n"
           "The simulator's real-time factor: simulated seconds per wall-clock second of what rtd-sim\n"
           "computes, on one thread, without the buses (make bench-sim; a report, never a test). Two rows\n"
           "per integrator: the plant alone, and rtd-sim's work per command round (drives, frames).\n"
           "  --config FILE      the simulated robot's configuration (default configs/ur5-vcan.conf)\n"
           "  --seconds S        simulated seconds per row (default 20)\n"
           "  --substep S        the integration step in seconds, in (0, 0.01] (default 1e-4: 10 kHz)\n"
           "  --rate HZ          command rounds per second, 1..100000 (default 1000)\n"
           "  --integrator I     euler, rk4 or both (default both)\n"
           "  -h, --help         this text\n"
           "Each row ends with /proc/loadavg. Exit status: 0 done; 1 a run failed; 2 a usage error or a\n"
           "configuration it cannot read.\n");
    return 0;
}

/* An option without its value: the usage line alone, as for a word. */
static void usage_error(void *ctx, const char *why)
{
    (void)ctx, (void)why;
    fputs(USAGE, stderr);
}

/* The options into *A: GO_ON, or the exit status (0 after --help). The values' ranges are
 * main's; here a number must be one (the reader's message names the option and the value). */
static int parse_args(const int argc, char **argv, args_t *A)
{
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
        { "config", RTD_OPT_TEXT, .text = &A->config },
        { "seconds", RTD_OPT_NUM, .num = &A->seconds, .lo = -DBL_MAX, .hi = DBL_MAX, .what = "is not a number" },
        { "substep", RTD_OPT_NUM, .num = &A->substep, .lo = -DBL_MAX, .hi = DBL_MAX, .what = "is not a number" },
        { "rate", RTD_OPT_INT, .num = &A->rate, .lo = -DBL_MAX, .hi = DBL_MAX, .what = "is not a whole number" },
        { "integrator", RTD_OPT_TEXT, .text = &A->integ },
    };
    int first;
    const int r = rtd_opts_parse_words("bench-sim", table, (int)(sizeof table / sizeof table[0]), argc, argv, A,
                                       usage_error, &first);
    if (r == RTD_OPTS_GO_ON && first < argc) {
        usage_error(A, NULL); /* bench-sim takes no words */
        return 2;
    }
    return r;
}

int main(int argc, char **argv)
{
    args_t A = { .config = "configs/ur5-vcan.conf", .integ = "both", .seconds = 20, .substep = 1e-4, .rate = 1000 };
    const int r = parse_args(argc, argv, &A);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    const char *const config = A.config, *const integ = A.integ;
    const double seconds = A.seconds, substep = A.substep;
    if (!(seconds > 0) || !(substep > 0 && substep <= 0.01) || A.rate < 1 || A.rate > 100000 ||
        (strcmp(integ, "euler") && strcmp(integ, "rk4") && strcmp(integ, "both"))) {
        fprintf(stderr, "bench-sim: --seconds > 0, --substep in (0, 0.01], --rate 1..100000, --integrator euler|rk4|both\n");
        return 2;
    }
    const int rate = (int)A.rate;
    char err[1500];
    if (rtd_sim_config_load(config, &CFG, err, sizeof err)) {
        fprintf(stderr, "bench-sim: %s\n", err);
        return 2;
    }
    printf("bench-sim: %s (%s, %d joints), %g simulated s per row on one thread; real-time factor = simulated s / wall s\n",
           config, CFG.model->name, CFG.model->n, seconds);
    int bad = 0;
    for (int i = 0; i < 2; i++) {
        const rtd_sim_integrator_t it = i ? RTD_SIM_RK4 : RTD_SIM_EULER;
        if (strcmp(integ, "both") && strcmp(integ, i ? "rk4" : "euler")) continue;
        bench_plant(it, seconds, substep, rate);
        bad |= bench_sim(it, seconds, substep, rate);
    }
    return bad;
}
