/*
 * bench-ctl - compute time of one control period (rtd_ctl_step: judgement, supervisor, law,
 * limits) for each linked model and law, in a running state: the arm follows a trajectory
 * through random waypoints (the feedback is the previous desired state, so every joint is fresh
 * every period). Each step is timed alone with CLOCK_MONOTONIC; the figures are the fixed
 * histogram's (rtd/tstats.h, 3 % buckets, never optimistic). Periods that planned a new
 * trajectory (one in 2000) are reported apart. A report, never a test.
 *
 * usage: bench-ctl [PERIODS] [MODEL...]   (default 200000 periods, every model)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ctl_models.h"
#include "rtd/ctl.h"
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

static void bench(const rtd_model_t *m, rtd_law_t law, long periods)
{
    rtd_ctl_params_t p;
    rtd_ctl_params_default(&p, m);
    p.law = law;
    p.sup.ramp_s = rtd_from_double(0.01);
    for (int j = 0; j < m->n; j++) p.joint[j].lim.tau_max = rtd_mul(RTD_K(10.0), m->links[j].tau_max);
    if (rtd_ctl_init(&C, m, &p) != RTD_OK) {
        printf("  %s: parameters rejected\n", m->name);
        return;
    }
    rtd_ctl_fb_t fb[RTD_MAX_LINKS];
    rtd_ctl_cmd_t cmd[RTD_MAX_LINKS];
    memset(fb, 0, sizeof fb);
    rtd_ctl_in_t in;
    memset(&in, 0, sizeof in);
    in.fb = fb;
    in.dt = p.period;
    rtd_real_t wp[RTD_MAX_LINKS];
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

int main(int argc, char **argv)
{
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
