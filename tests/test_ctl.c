/*
 * The control step: each law against the dynamics alone (no bus), then the fault table's rows
 * at the step level with direct inputs (a rig that plays the drives' replies and injects
 * faults), and the output invariants under random faults.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/ctl.h"
#include "rtd/models.h"
#include "rtd_test.h"

#define T_S 0.001
#define T_NS 1000000
static const rtd_model_t *const M5 = &rtd_model_arm5;

/* ------------------------------------------------------------ laws on the dynamics alone */

typedef enum { LAW_GRAV, LAW_PD, LAW_CT, LAW_MIT } law_t;

typedef struct {
    law_t law;
    const rtd_traj_t *tr;  /* desired trajectory, sampled at the integrator's time */
    const rtd_model_t *m;
    double kp[RTD_MAX_JOINTS], kd[RTD_MAX_JOINTS];
} sim_t;

RTD_WS_DEFINE(WS, RTD_MAX_JOINTS);

/* x = (q, qd): the closed loop evaluated continuously (the law inside the integrator). */
static void deriv(const sim_t *s, double t, const double *x, double *dx)
{
    const int n = s->m->n;
    rtd_real_t q[RTD_MAX_JOINTS], qd[RTD_MAX_JOINTS], qdd[RTD_MAX_JOINTS], tau[RTD_MAX_JOINTS];
    rtd_real_t q_d[RTD_MAX_JOINTS], qd_d[RTD_MAX_JOINTS], qdd_d[RTD_MAX_JOINTS], kp[RTD_MAX_JOINTS], kd[RTD_MAX_JOINTS];
    to_real(q, x, n);
    to_real(qd, x + n, n);
    to_real(kp, s->kp, n);
    to_real(kd, s->kd, n);
    rtd_traj_sample(s->tr, rtd_from_double(t), q_d, qd_d, qdd_d);
    switch (s->law) {
    case LAW_GRAV: rtd_ctl_law_gravity(s->m, &WS, q, qd, kd, tau); break;
    case LAW_PD: rtd_ctl_law_pd(s->m, &WS, q, qd, q_d, qd_d, kp, kd, tau); break;
    case LAW_CT: rtd_ctl_law_ct(s->m, &WS, q, qd, q_d, qd_d, qdd_d, kp, kd, RTD_DYN_FRICTION, tau); break;
    case LAW_MIT:
        rtd_ctl_law_mit_ff(s->m, &WS, q_d, qd_d, qdd_d, RTD_DYN_FRICTION, tau);
        for (int j = 0; j < n; j++) { /* what the drive adds */
            tau[j] = rtd_add(tau[j], rtd_from_double(s->kp[j] * (rtd_to_double(q_d[j]) - x[j]) +
                                                     s->kd[j] * (rtd_to_double(qd_d[j]) - x[n + j])));
        }
        break;
    }
    rtd_fd(s->m, &WS, q, qd, tau, NULL, RTD_DYN_FRICTION, qdd);
    for (int j = 0; j < n; j++) {
        dx[j] = x[n + j];
        dx[n + j] = rtd_to_double(qdd[j]);
    }
}

static void rk4(const sim_t *s, double t, double *x, double h)
{
    const int N2 = 2 * s->m->n;
    double k1[2 * RTD_MAX_JOINTS], k2[2 * RTD_MAX_JOINTS], k3[2 * RTD_MAX_JOINTS], k4[2 * RTD_MAX_JOINTS], y[2 * RTD_MAX_JOINTS] = { 0 };
    deriv(s, t, x, k1);
    for (int i = 0; i < N2; i++) y[i] = x[i] + h / 2 * k1[i];
    deriv(s, t + h / 2, y, k2);
    for (int i = 0; i < N2; i++) y[i] = x[i] + h / 2 * k2[i];
    deriv(s, t + h / 2, y, k3);
    for (int i = 0; i < N2; i++) y[i] = x[i] + h * k3[i];
    deriv(s, t + h, y, k4);
    for (int i = 0; i < N2; i++) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

static rtd_traj_t TR;

/* A trajectory for arm5 from q0 through two waypoints (inside the soft limits). */
static void arm5_traj(const double *q0)
{
    const double wp[2 * 5] = { 0.8, -0.6, 0.12, 1.0, -0.7, -0.5, 0.4, -0.05, -0.8, 0.6 };
    rtd_traj_limits_t lim;
    for (int j = 0; j < 5; j++) {
        lim.q_min[j] = M5->links[j].q_soft_min;
        lim.q_max[j] = M5->links[j].q_soft_max;
        lim.qd_max[j] = rtd_mul(RTD_K(0.8), M5->links[j].qd_max);
        lim.qdd_max[j] = rtd_mul(RTD_K(3.0), M5->links[j].qd_max);
    }
    rtd_real_t r0[5], z[5] = { 0 }, rw[10];
    to_real(r0, q0, 5);
    for (int j = 0; j < 5; j++) z[j] = rtd_zero();
    to_real(rw, wp, 10);
    assert_int_equal(rtd_traj_plan(&TR, 5, r0, z, z, rw, 2, &lim), RTD_OK);
}

/* Integrate the closed loop along TR and rest_s beyond, with steps of at most h that never
 * straddle a segment boundary (the desired acceleration has a kink in its slope there, which
 * would cost RK4 two orders). Returns the worst |q - q_d|. */
static double track_h(law_t law, const double *kp, const double *kd, double h, double rest_s, double *worst_end)
{
    const double q0[5] = { 0.1, 0.2, 0.0, -0.3, 0.2 };
    arm5_traj(q0);
    sim_t s = { .law = law, .tr = &TR, .m = M5 };
    for (int j = 0; j < 5; j++) {
        s.kp[j] = kp[j];
        s.kd[j] = kd[j];
    }
    double x[10] = { 0 };
    memcpy(x, q0, sizeof q0);
    const double T = rtd_to_double(TR.duration) + rest_s;
    double worst = 0, t0 = 0;
    for (int piece = 0; piece <= TR.n_seg; piece++) {
        const double D = piece < TR.n_seg ? rtd_to_double(TR.seg[piece].h) : rest_s;
        const int steps = (int)ceil(D / h - 1e-9);
        const double hh = D / steps;
        for (int k = 0; k < steps; k++) {
            rk4(&s, t0 + k * hh, x, hh);
            rtd_real_t q_d[5];
            rtd_traj_sample(&TR, rtd_from_double(t0 + (k + 1) * hh), q_d, NULL, NULL);
            for (int j = 0; j < 5; j++) worst = fmax(worst, fabs(x[j] - rtd_to_double(q_d[j])));
        }
        t0 += D;
    }
    if (worst_end) {
        rtd_real_t q_d[5];
        rtd_traj_sample(&TR, rtd_from_double(T), q_d, NULL, NULL);
        *worst_end = 0;
        for (int j = 0; j < 5; j++) *worst_end = fmax(*worst_end, fabs(x[j] - rtd_to_double(q_d[j])));
    }
    return worst;
}

static double track(law_t law, double kp, double kd, double h, double *worst_end)
{
    double p[5], d[5];
    for (int j = 0; j < 5; j++) p[j] = kp, d[j] = kd;
    return track_h(law, p, d, h, 0.5, worst_end);
}

/* The identity behind computed torque, at random states: FD(q, qd, CT(q, qd)) = qdd_ref. */
static void test_ctl_computed_torque_identity_on_the_dynamics(void **state)
{
    (void)state;
    rtd_test_seed();
    double worst = 0;
    for (int k = 0; k < 2000; k++) {
        double q[5], qd[5], q_d[5], qd_d[5], qdd_d[5], kp[5], kd[5];
        rtd_test_fill(q, 5, -1, 1);
        rtd_test_fill(qd, 5, -2, 2);
        rtd_test_fill(q_d, 5, -1, 1);
        rtd_test_fill(qd_d, 5, -2, 2);
        rtd_test_fill(qdd_d, 5, -5, 5);
        rtd_test_fill(kp, 5, 10, 200);
        rtd_test_fill(kd, 5, 1, 30);
        rtd_real_t a[5], b[5], c[5], d[5], e[5], f[5], g[5], tau[5], qdd[5];
        to_real(a, q, 5), to_real(b, qd, 5), to_real(c, q_d, 5), to_real(d, qd_d, 5);
        to_real(e, qdd_d, 5), to_real(f, kp, 5), to_real(g, kd, 5);
        rtd_ctl_law_ct(M5, &WS, a, b, c, d, e, f, g, RTD_DYN_FRICTION, tau);
        rtd_fd(M5, &WS, a, b, tau, NULL, RTD_DYN_FRICTION, qdd);
        for (int j = 0; j < 5; j++) {
            const double ref = qdd_d[j] + kp[j] * (q_d[j] - q[j]) + kd[j] * (qd_d[j] - qd[j]);
            worst = fmax(worst, fabs(rtd_to_double(qdd[j]) - ref) / fmax(1, fabs(ref)));
        }
    }
    printf("computed torque identity: worst relative error %.3g\n", worst);
    assert_true(worst < TOL(1e-11, 1e-3));
}

static void test_ctl_computed_torque_tracks_to_numerical_precision(void **state)
{
    (void)state;
    /* exact model, starting on the trajectory: the error dynamics e'' + kd e' + kp e = 0 start
     * at rest, so only the integrator's truncation error remains: RK4 is 4th order, so halving
     * the step divides the error by about 16 */
    const double e1 = track(LAW_CT, 100, 20, 0.002, NULL);
    const double e2 = track(LAW_CT, 100, 20, 0.001, NULL);
    printf("computed torque: worst tracking error %.3g rad (h 2 ms), %.3g rad (h 1 ms) over %.2f s\n", e1, e2,
           rtd_to_double(TR.duration));
    assert_true(e2 < TOL(1e-9, 2e-3));
#if !defined(RTD_SCALAR_F32)
    assert_true(e1 / e2 > 10);
#endif
}

static void test_ctl_mit_mode_tracks_with_drive_pd(void **state)
{
    (void)state;
    /* t_ff = ID(q_d, qd_d, qdd_d) and the drive's PD: on the trajectory the PD part is zero and
     * the arm follows the feed-forward exactly (up to the integrator, as above) */
    const double e1 = track(LAW_MIT, 50, 2, 0.002, NULL);
    const double e2 = track(LAW_MIT, 50, 2, 0.001, NULL);
    printf("MIT mode: worst tracking error %.3g rad (h 2 ms), %.3g rad (h 1 ms)\n", e1, e2);
    assert_true(e2 < TOL(1e-8, 2e-3));
#if !defined(RTD_SCALAR_F32)
    assert_true(e1 / e2 > 10);
#endif
}

static void test_ctl_pd_gravity_regulates(void **state)
{
    (void)state;
    /* PD + exact gravity: bounded tracking error in motion, converges at rest (friction only
     * adds damping) */
    /* gains per joint from the mass matrix at the start: 20 rad/s, critically damped */
    const double q0[5] = { 0.1, 0.2, 0.0, -0.3, 0.2 };
    rtd_real_t rq[5], Mq[25];
    to_real(rq, q0, 5);
    rtd_crba(M5, &WS, rq, Mq);
    double kp[5], kd[5];
    for (int j = 0; j < 5; j++) {
        kp[j] = 400 * rtd_to_double(Mq[j * 5 + j]);
        kd[j] = 40 * rtd_to_double(Mq[j * 5 + j]);
    }
    double end;
    const double worst = track_h(LAW_PD, kp, kd, 0.001, 3.0, &end);
    printf("PD + gravity: worst error %.3g rad, after 3 s at rest %.3g rad\n", worst, end);
    assert_true(worst < 0.2);
    /* at rest it creeps in against the Coulomb friction's steep smooth band */
    assert_true(end < 1e-2);
}

static void test_ctl_gravity_damping_dissipates_energy(void **state)
{
    (void)state;
    /* tau = g - Kd qd cancels gravity, so the kinetic energy alone is the Lyapunov function:
     * dT/dt = qd^T (tau - g - tau_f) = -qd^T Kd qd - qd^T tau_f <= 0 */
    const double q0[5] = { 0.3, -0.4, 0.05, 0.6, -0.2 };
    rtd_real_t r0[5];
    to_real(r0, q0, 5);
    rtd_traj_hold(&TR, 5, r0);
    sim_t s = { .law = LAW_GRAV, .tr = &TR, .m = M5 };
    for (int j = 0; j < 5; j++) s.kd[j] = 2.0;
    double x[10] = { 0.3, -0.4, 0.05, 0.6, -0.2, 1.0, -1.5, 0.2, 2.0, -1.0 };
    double E_prev = 1e300;
    for (int k = 0; k < 3000; k++) {
        rk4(&s, k * 0.001, x, 0.001);
        rtd_real_t q[5], qd[5];
        to_real(q, x, 5);
        to_real(qd, x + 5, 5);
        const double E = rtd_to_double(rtd_kinetic_energy(M5, &WS, q, qd));
        if (!(E <= E_prev + TOL(1e-9, 1e-3))) fail_msg("energy rose at step %d: %.17g -> %.17g", k, E_prev, E);
        E_prev = E;
    }
    /* and it comes to rest, held against gravity */
    for (int j = 0; j < 5; j++) assert_true(fabs(x[5 + j]) < 1e-2);
}

/* ------------------------------------------------------------ the step on a rig */

typedef struct {
    rtd_ctl_t c;
    rtd_ctl_params_t p;
    rtd_ctl_fb_t fb[RTD_MAX_JOINTS];
    rtd_ctl_cmd_t cmd[RTD_MAX_JOINTS];
    rtd_ctl_in_t in;
    int64_t now, tx;
    double q[RTD_MAX_JOINTS], qd[RTD_MAX_JOINTS];
    unsigned drop;   /* joints whose reply is missing this period (bit mask) */
    double dt;       /* true dt of the next period */
} rig_t;

static rig_t R;

static void rig_init(rtd_law_t law)
{
    memset(&R, 0, sizeof R);
    rtd_ctl_params_default(&R.p, M5);
    R.p.law = law;
    R.p.sup.ramp_s = rtd_from_double(0.1);
    for (int j = 0; j < 5; j++) {
        R.p.joint[j].kp = rtd_from_double(law == RTD_LAW_CT ? 100 : 50);
        R.p.joint[j].kd = rtd_from_double(law == RTD_LAW_CT ? 20 : 2);
        R.p.joint[j].stop_kd = rtd_from_double(1.5);
    }
    const double q0[5] = { 0.2, 0.5, 0.05, -0.3, 0.4 };
    memcpy(R.q, q0, sizeof q0);
    R.now = 1000 * (int64_t)T_NS;
    R.dt = T_S;
}

static void rig_start(void) { assert_int_equal(rtd_ctl_init(&R.c, M5, &R.p), RTD_OK); }

/* One period: the drives that are not dropped reply (after the previous send), then the step. */
static void period(void)
{
    for (int j = 0; j < 5; j++) {
        if (R.drop & (1u << j)) continue;
        R.fb[j].q = rtd_from_double(R.q[j]);
        R.fb[j].qd = rtd_from_double(R.qd[j]);
        R.fb[j].tau = rtd_from_double(0.5);
        R.fb[j].seq++;
        R.fb[j].rx_ns = R.tx ? R.tx + 200000 : R.now - 500000;
    }
    R.in.fb = R.fb;
    R.in.dt = rtd_from_double(R.dt);
    R.in.prev_tx_ns = R.tx;
    rtd_ctl_step(&R.c, &R.in, R.cmd);
    R.tx = R.now + 50000;
    R.now += (int64_t)(R.dt * 1e9);
    R.in.wp = NULL;
    R.in.reset = R.in.stop = R.in.disable = 0;
    memset(&R.in.bus, 0, sizeof R.in.bus);
}

static void periods(int k)
{
    for (int i = 0; i < k; i++) period();
}

static rtd_sup_state_t st(void) { return rtd_ctl_state(&R.c); }

static void assert_all(uint8_t kind)
{
    for (int j = 0; j < 5; j++) assert_int_equal(R.cmd[j].kind, kind);
}

/* gravity torque at the rig's position */
static double grav(int j)
{
    rtd_real_t q[5], g[5];
    to_real(q, R.q, 5);
    rtd_gravity(M5, &WS, q, g);
    return rtd_to_double(g[j]);
}

static void run_up(void)
{
    periods(9);
    assert_int_equal(st(), RTD_SUP_INIT);
    assert_all(RTD_CMD_EXIT);
    period();
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_all(RTD_CMD_ENTER);
}

static void assert_soft_stop_cmds(void)
{
    for (int j = 0; j < 5; j++) {
        assert_int_equal(R.cmd[j].kind, RTD_CMD_SET);
        assert_near(rtd_to_double(R.cmd[j].kp), 0, 0);
        assert_near(rtd_to_double(R.cmd[j].kd), 1.5, TOL(1e-12, 1e-6));
        assert_near(rtd_to_double(R.cmd[j].v_des), 0, 0);
        assert_true(isfinite(rtd_to_double(R.cmd[j].t_ff)));
    }
}

static void test_ctl_rows_23_25_start_ramp_in_from_gravity(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    /* row 25: one joint missing from the start: polls only, no torque */
    R.drop = 1u << 3;
    periods(50);
    assert_int_equal(st(), RTD_SUP_INIT);
    assert_all(RTD_CMD_EXIT);
    R.drop = 0;
    run_up();
    /* the first torque is gravity compensation (an arm under gravity must not fall while its
     * torque climbs from zero), then it moves by at most 1 N m per period */
    double prev[5];
    period();
    assert_all(RTD_CMD_SET);
    for (int j = 0; j < 5; j++) {
        prev[j] = rtd_to_double(R.cmd[j].t_ff);
        assert_near(prev[j], rtd_to_double(R.c.g[j]), TOL(1e-9, 1e-4));
    }
    for (int k = 0; k < 400; k++) {
        period();
        assert_all(RTD_CMD_SET);
        for (int j = 0; j < 5; j++) {
            const double t = rtd_to_double(R.cmd[j].t_ff);
            assert_true(fabs(t - prev[j]) <= 1.0 + 1e-9);
            prev[j] = t;
        }
    }
    /* settled: CT holding the arm where it was is gravity compensation */
    for (int j = 0; j < 5; j++) assert_near(prev[j], grav(j), TOL(1e-9, 1e-3));
    assert_int_equal(R.c.diag.clamped, 0u);
    assert_int_equal(R.c.diag.rate_limited, 0u); /* started at gravity compensation: nothing to limit */
}

static void test_ctl_rows_1_2_3_4_missing_replies(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(200);
    rtd_ctl_cmd_t last[5];
    memcpy(last, R.cmd, sizeof last);
    /* row 1: all missing for two periods: the last command is resent */
    R.drop = 0x1f;
    for (int k = 0; k < 2; k++) {
        period();
        assert_int_equal(st(), RTD_SUP_RUN);
        for (int j = 0; j < 5; j++) {
            assert_int_equal(R.cmd[j].hold, 1);
            assert_near(rtd_to_double(R.cmd[j].t_ff), rtd_to_double(last[j].t_ff), 0);
        }
    }
    assert_int_equal(R.c.diag.hold_periods, 2u);
    R.drop = 0;
    period();
    assert_int_equal(R.cmd[0].hold, 0);
    /* rows 2 and 4: one joint silent three periods: controlled stop in the third */
    R.drop = 1u << 2;
    period();
    period();
    assert_int_equal(st(), RTD_SUP_RUN);
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_soft_stop_cmds();
    for (int j = 0; j < 5; j++) assert_near(rtd_to_double(R.cmd[j].t_ff), grav(j), TOL(1e-9, 1e-3));
    /* row 3: silent for 20 periods: exit motor mode everywhere; latched */
    periods(16);
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    period();
    assert_int_equal(st(), RTD_SUP_DISABLED);
    assert_all(RTD_CMD_EXIT);
    R.drop = 0;
    periods(30);
    assert_int_equal(st(), RTD_SUP_DISABLED);
    assert_all(RTD_CMD_EXIT);
    assert_true(R.c.sup.faults & RTD_FAULT_SILENT);
    /* row 23: after the reset, 10 fresh periods, then enter and ramp in again */
    R.in.reset = 1;
    period();
    assert_int_equal(st(), RTD_SUP_INIT);
    periods(8);
    assert_int_equal(st(), RTD_SUP_INIT);
    period();
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_all(RTD_CMD_ENTER);
    period();
    for (int j = 0; j < 5; j++) assert_near(rtd_to_double(R.cmd[j].t_ff), rtd_to_double(R.c.g[j]), TOL(1e-9, 1e-4));
}

static void test_ctl_row_5_random_loss_without_three_in_a_row(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    rtd_test_seed();
    int run = 0, lost = 0;
    for (int k = 0; k < 5000; k++) {
        int drop = rtd_test_uniform(0, 1) < 0.05;
        if (drop && run == 2) drop = 0; /* never 3 in a row */
        run = drop ? run + 1 : 0;
        lost += drop;
        R.drop = drop ? 1u << (k % 5) : 0;
        period();
        assert_int_equal(st(), RTD_SUP_RUN);
    }
    assert_int_equal(R.c.diag.miss_periods, (unsigned)lost);
    assert_int_equal(R.c.diag.window, 100);
    assert_true(R.c.diag.good_last100 >= 85 && R.c.diag.good_last100 <= 100);
    /* exactly counted on a fixed pattern: one loss in every 20 periods */
    for (int k = 0; k < 200; k++) {
        R.drop = k % 20 == 0 ? 1u : 0u;
        period();
    }
    assert_int_equal(R.c.diag.good_last100, 95);
}

static void test_ctl_row_6_stale_and_repeated_are_missing(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(50);
    /* repeated: no new reply (seq unchanged) while the old values stay in place */
    R.drop = 1u;
    period();
    assert_int_equal(R.cmd[0].hold, 1);
    assert_int_equal(R.c.diag.missing[0], 1u);
    R.drop = 0;
    period();
    /* stale: a reply received before the previous send */
    R.drop = 1u << 1;
    R.fb[1].seq++;
    R.fb[1].rx_ns = R.tx - 10000;
    period();
    assert_int_equal(R.c.diag.stale[1], 1u);
    assert_int_equal(R.cmd[1].hold, 1);
    R.drop = 0;
    period();
    /* a frozen repeat: bit-identical reply while it says the joint moves at 1 rad/s */
    R.qd[4] = 1.0;
    period();
    R.drop = 1u << 4;
    R.fb[4].seq++;
    R.fb[4].rx_ns = R.tx + 200000;
    period();
    assert_int_equal(R.c.diag.repeated[4], 1u);
    R.drop = 0;
    R.q[4] += 0.002;
    period();
    assert_int_equal(R.cmd[4].hold, 0);
    /* three stale periods in a row: controlled stop */
    for (int k = 0; k < 3; k++) {
        R.drop = 1u;
        R.fb[0].seq++;
        R.fb[0].rx_ns = R.tx - 1;
        period();
    }
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
}

static void test_ctl_row_8_implausible_is_missing(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(20);
    /* a jump of 3 qd_max T is implausible; 1.5 qd_max T is not */
    const double qdm = rtd_to_double(M5->links[1].qd_max);
    R.q[1] += 1.5 * qdm * T_S;
    period();
    assert_int_equal(R.c.diag.jump[1], 0u);
    R.q[1] += 3 * qdm * T_S;
    period();
    assert_int_equal(R.c.diag.jump[1], 1u);
    assert_int_equal(R.cmd[1].hold, 1);
    R.q[1] -= 3 * qdm * T_S;
    period();
    assert_int_equal(R.cmd[1].hold, 0);
    /* out of range and non-finite values */
    R.qd[2] = 100.0;
    period();
    assert_int_equal(R.c.diag.range[2], 1u);
    R.qd[2] = 0;
    period();
    R.q[3] = NAN;
    period();
    assert_int_equal(R.c.diag.range[3], 1u);
    R.q[3] = -0.3;
    period();
    R.q[0] = 1e9;
    period();
    period();
    assert_int_equal(st(), RTD_SUP_RUN);
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_int_equal(R.c.diag.range[0], 3u);
}

static void test_ctl_row_10_bad_setpoints_rejected_last_kept(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(5);
    double wp[5] = { 0.3, 0.5, 0.05, -0.3, 0.4 };
    rtd_real_t rw[5];
    to_real(rw, wp, 5);
    R.in.wp = rw;
    R.in.wp_count = 1;
    period();
    assert_int_equal(R.c.diag.traj_accepted, 1u);
    periods(100);
    const double qd_before = rtd_to_double(R.c.q_d[0]);
    const double bad[3] = { NAN, INFINITY, 1e30 };
    for (int k = 0; k < 3; k++) {
        wp[0] = bad[k];
        to_real(rw, wp, 5);
        R.in.wp = rw;
        period();
        assert_int_equal(R.c.diag.traj_rejected, (unsigned)k + 1);
        assert_true(rtd_to_double(R.c.q_d[0]) > qd_before); /* the running one goes on */
        assert_int_equal(st(), RTD_SUP_RUN);
    }
    assert_int_equal(R.c.diag.traj_last_err, RTD_E_LIMITS);
    /* the running trajectory reaches its goal */
    periods(3000);
    assert_near(rtd_to_double(R.c.q_d[0]), 0.3, TOL(1e-9, 1e-5));
    /* a new trajectory while stopped is refused */
    R.in.stop = 1;
    period();
    wp[0] = 0.1;
    to_real(rw, wp, 5);
    R.in.wp = rw;
    period();
    assert_int_equal(R.c.diag.traj_rejected, 4u);
}

static void test_ctl_row_11_nonfinite_dynamics_never_sent(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(5);
    /* a gain so large that kp e overflows: the law's torque is not finite */
    R.c.p.joint[0].kp = rtd_from_double(INFINITY);
    R.q[0] += 0.004;
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(R.c.sup.faults & RTD_FAULT_NONFINITE);
    assert_int_equal(R.c.diag.nonfinite, 1u);
    assert_soft_stop_cmds();
    periods(10);
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_int_equal(R.c.diag.guard, 0u);
}

static void test_ctl_rows_12_13_clamp_and_rate(void **state)
{
    (void)state;
    rig_init(RTD_LAW_PD);
    R.p.joint[1].lim.tau_max = rtd_from_double(5.0);
    rig_start();
    run_up();
    periods(200);
    /* a setpoint step of 1 rad with kp 50: 50 N m asked, 5 N m sent, reached at 1 N m/period */
    double wp[5] = { 0.2, 1.5, 0.05, -0.3, 0.4 };
    rtd_real_t rw[5];
    to_real(rw, wp, 5);
    const uint32_t clamped0 = R.c.diag.clamped;
    R.c.p.joint[1].kp = rtd_from_double(500);
    R.q[1] = 0.5;
    double prev = rtd_to_double(R.cmd[1].t_ff);
    R.in.wp = rw;
    R.in.wp_count = 1;
    for (int k = 0; k < 400; k++) {
        period();
        const double t = rtd_to_double(R.cmd[1].t_ff);
        assert_true(fabs(t) <= 5.0 + 1e-9);
        assert_true(fabs(t - prev) <= 1.0 + 1e-9);
        prev = t;
    }
    assert_near(prev, 5.0, TOL(1e-9, 1e-5));
    assert_true(R.c.diag.clamped > clamped0);
}

static void test_ctl_row_14_position_limit(void **state)
{
    (void)state;
    rig_init(RTD_LAW_PD);
    rig_start();
    run_up();
    periods(200);
    /* at q_max of joint 4 (aux, 1.5 rad), with the controller pushing outward */
    R.c.p.joint[4].kp = rtd_from_double(500);
    double wp[5] = { 0.2, 0.5, 0.05, -0.3, 1.42 };
    rtd_real_t rw[5];
    to_real(rw, wp, 5);
    R.in.wp = rw;
    R.in.wp_count = 1;
    while (R.q[4] < 1.5) { /* the joint moves there at 2 rad/s */
        R.q[4] = fmin(1.5, R.q[4] + 0.002);
        R.qd[4] = 2.0;
        period();
    }
    R.qd[4] = 0;
    /* and the controller pushes outward: a desired state beyond the joint */
    R.c.traj[R.c.cur].q_hold[4] = rtd_from_double(1.6);
    periods(3000);
    if (st() != RTD_SUP_RUN) { for (int j = 0; j < 5; j++) printf("j%d miss %u stale %u rep %u jump %u range %u\n", j, R.c.diag.missing[j], R.c.diag.stale[j], R.c.diag.repeated[j], R.c.diag.jump[j], R.c.diag.range[j]); fflush(stdout); fail_msg("state %d faults %#x first %#x", st(), R.c.sup.faults, R.c.sup.first_fault); }
    assert_true(rtd_to_double(R.cmd[4].t_ff) <= 1e-12);
    assert_true(R.c.diag.pos_blocked > 0u);
    /* beyond the margin: controlled stop, latched */
    for (int k = 0; k < 30; k++) {
        R.q[4] += 0.002;
        period();
    }
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(R.c.sup.faults & RTD_FAULT_POSITION);
}

static void test_ctl_row_15_velocity_limit(void **state)
{
    (void)state;
    rig_init(RTD_LAW_PD);
    rig_start();
    run_up();
    periods(200);
    /* joint 0 faster than 3 rad/s with the PD pushing along: no torque along the motion */
    R.c.p.joint[0].kd = rtd_zero();
    R.c.traj[R.c.cur].q_hold[0] = rtd_from_double(1.0);
    R.qd[0] = 3.2;
    for (int k = 0; k < 100; k++) {
        R.q[0] += 3.2 * T_S;
        period();
        assert_true(rtd_to_double(R.cmd[0].t_ff) <= 1e-12 || k < 10);
    }
    assert_true(R.c.diag.vel_blocked > 0u);
    assert_int_equal(st(), RTD_SUP_RUN);
    /* well beyond (1.25 qd_max): controlled stop */
    R.qd[0] = 3.9;
    R.q[0] += 3.9 * T_S;
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(R.c.sup.faults & RTD_FAULT_VELOCITY);
}

static void test_ctl_row_16_drive_fault_and_temperature(void **state)
{
    (void)state;
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(300);
    /* warning band derates: at 77.5 degC the limit of joint 3 (20 N m) is 0.65 of it */
    for (int j = 0; j < 5; j++) R.fb[j].has_temp = 1, R.fb[j].temp_c = rtd_from_double(40);
    R.fb[3].temp_c = rtd_from_double(77.5);
    R.c.p.joint[3].lim.tau_max = rtd_from_double(1.0);
    periods(50);
    assert_true(R.c.diag.derated > 0u);
    assert_true(fabs(rtd_to_double(R.cmd[3].t_ff)) <= 0.65 + 1e-9);
    assert_int_equal(st(), RTD_SUP_RUN);
    /* over temperature: stop, latched */
    R.fb[3].temp_c = rtd_from_double(85);
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(R.c.sup.faults & RTD_FAULT_OVERTEMP);
    /* a drive error code: stop */
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(5);
    R.fb[1].err = 2; /* over-current */
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(R.c.sup.faults & RTD_FAULT_DRIVE);
    R.fb[1].err = 0;
    periods(10);
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
}

static void test_ctl_rows_18_19_20_21_transport_and_timing(void **state)
{
    (void)state;
    /* 18: refused transmit */
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(5);
    for (int k = 0; k < 2; k++) {
        R.in.bus.tx_refused = 5;
        period();
    }
    assert_int_equal(st(), RTD_SUP_RUN);
    R.in.bus.tx_refused = 5;
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    for (int k = 0; k < 17; k++) {
        R.in.bus.tx_refused = 1;
        period();
    }
    assert_int_equal(st(), RTD_SUP_DISABLED);
    assert_all(RTD_CMD_EXIT);
    /* 19: interface down: disable and latch; a reset while it is down does not resume */
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(5);
    R.in.bus.link_down = 1;
    period();
    assert_int_equal(st(), RTD_SUP_DISABLED);
    assert_all(RTD_CMD_EXIT);
    R.in.bus.link_down = 1;
    R.in.reset = 1;
    period();
    assert_int_equal(st(), RTD_SUP_DISABLED);
    periods(20);
    assert_int_equal(st(), RTD_SUP_DISABLED);
    /* 20: error-passive warns, bus-off disables */
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    for (int k = 0; k < 50; k++) {
        R.in.bus.error_passive = 1;
        period();
    }
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_int_equal(R.c.diag.error_passive, 50u);
    R.in.bus.bus_off = 1;
    period();
    assert_int_equal(st(), RTD_SUP_DISABLED);
    /* 21: overruns: one is counted, three in a row stop */
    rig_init(RTD_LAW_CT);
    rig_start();
    run_up();
    periods(5);
    R.dt = 1.5 * T_S;
    period();
    R.dt = T_S;
    period();
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_int_equal(R.c.diag.overruns, 1u);
    R.dt = 2 * T_S;
    periods(2);
    assert_int_equal(st(), RTD_SUP_RUN);
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(R.c.sup.faults & RTD_FAULT_OVERRUN);
}

/* The invariants under random faults, for every law: every t_ff finite and inside the limit
 * with the predicted drive torque, within the rate limit except towards zero total under a
 * safety bound, and no newly computed torque without every joint fresh. */
static void test_ctl_invariants_under_random_faults(void **state)
{
    (void)state;
    rtd_test_seed();
    const double eps = TOL(1e-6, 1e-4);
    for (int law = 0; law < 4; law++) {
        rig_init((rtd_law_t)law);
        rig_start();
        double prev[5] = { 0 };
        for (int k = 0; k < 6000; k++) {
            const double u = rtd_test_uniform(0, 1);
            R.drop = u < 0.08 ? (1u << (k % 5)) : 0;
            R.dt = u > 0.995 ? 1.6 * T_S : T_S;
            R.in.bus.tx_refused = u > 0.98 && u < 0.985;
            if (k % 1500 == 1499) R.in.reset = 1;
            if (k % 700 == 100) {
                double wp[5];
                for (int j = 0; j < 5; j++) {
                    wp[j] = rtd_test_uniform(rtd_to_double(M5->links[j].q_soft_min), rtd_to_double(M5->links[j].q_soft_max));
                }
                if (k % 1400 == 100) wp[k % 5] = NAN;
                rtd_real_t rw[5];
                to_real(rw, wp, 5);
                R.in.wp = rw;
                R.in.wp_count = 1;
                period();
            } else {
                for (int j = 0; j < 5; j++) {
                    R.q[j] += rtd_test_uniform(-1, 1) * 0.5 * rtd_to_double(M5->links[j].qd_max) * T_S;
                    R.qd[j] = rtd_test_uniform(-1, 1) * rtd_to_double(M5->links[j].qd_max) * 1.1;
                }
                period();
            }
            const int all_fresh = R.c.sup.hold == 0;
            for (int j = 0; j < 5; j++) {
                const rtd_ctl_cmd_t *c = &R.cmd[j];
                if (c->kind != RTD_CMD_SET) {
                    prev[j] = NAN; /* the next torque period starts from gravity compensation */
                    continue;
                }
                const double t = rtd_to_double(c->t_ff), kp = rtd_to_double(c->kp), kd = rtd_to_double(c->kd);
                assert_true(isfinite(t) && isfinite(kp) && isfinite(kd));
                assert_true(isfinite(rtd_to_double(c->p_des)) && isfinite(rtd_to_double(c->v_des)));
                if (c->hold) {
                    assert_near(t, prev[j], 0);
                    assert_int_equal(st(), RTD_SUP_RUN);
                    assert_false(all_fresh && R.c.fresh[j] && R.drop == 0);
                } else {
                    const double bias = kp * (rtd_to_double(c->p_des) - rtd_to_double(R.c.q[j])) +
                                        kd * (rtd_to_double(c->v_des) - rtd_to_double(R.c.qd[j]));
                    const double lim = rtd_to_double(R.p.joint[j].lim.tau_max);
                    assert_true(fabs(t + bias) <= lim * (1 + eps) + eps);
                    const double from = isnan(prev[j]) ? rtd_to_double(R.c.g[j]) : prev[j];
                    if (fabs(t - from) > 1.0 + eps) {
                        assert_true(fabs(t + bias) < fabs(from + bias) + eps);
                    }
                    if (st() == RTD_SUP_RUN) {
                        for (int i = 0; i < 5; i++) assert_int_equal(R.c.fresh[i], 1);
                    }
                }
                prev[j] = t;
            }
        }
        assert_int_equal(R.c.diag.guard, 0u);
    }
}

static void test_ctl_params_check_names_the_field(void **state)
{
    (void)state;
    rtd_ctl_params_t p;
    const char *what;
    int joint;
    rtd_ctl_params_default(&p, M5);
    assert_int_equal(rtd_ctl_params_check(&p, M5, &what, &joint), RTD_OK);
    p.joint[3].lim.tau_max = rtd_from_double(-1);
    assert_int_equal(rtd_ctl_params_check(&p, M5, &what, &joint), RTD_E_ARG);
    assert_string_equal(what, "tau_max");
    assert_int_equal(joint, 3);
    rtd_ctl_params_default(&p, M5);
    p.sup.miss_disable = 2;
    assert_int_equal(rtd_ctl_params_check(&p, M5, &what, &joint), RTD_E_ARG);
    assert_string_equal(what, "miss_disable");
    assert_int_equal(joint, -1);
    rtd_ctl_params_default(&p, M5);
    p.period = rtd_from_double(NAN);
    assert_int_equal(rtd_ctl_params_check(&p, M5, &what, &joint), RTD_E_ARG);
    assert_string_equal(what, "period");
    rtd_ctl_t *c = &R.c;
    assert_int_equal(rtd_ctl_init(c, M5, &p), RTD_E_ARG);
    assert_int_equal(rtd_ctl_init(NULL, M5, &p), RTD_E_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ctl_computed_torque_identity_on_the_dynamics),
        cmocka_unit_test(test_ctl_computed_torque_tracks_to_numerical_precision),
        cmocka_unit_test(test_ctl_mit_mode_tracks_with_drive_pd),
        cmocka_unit_test(test_ctl_pd_gravity_regulates),
        cmocka_unit_test(test_ctl_gravity_damping_dissipates_energy),
        cmocka_unit_test(test_ctl_rows_23_25_start_ramp_in_from_gravity),
        cmocka_unit_test(test_ctl_rows_1_2_3_4_missing_replies),
        cmocka_unit_test(test_ctl_row_5_random_loss_without_three_in_a_row),
        cmocka_unit_test(test_ctl_row_6_stale_and_repeated_are_missing),
        cmocka_unit_test(test_ctl_row_8_implausible_is_missing),
        cmocka_unit_test(test_ctl_row_10_bad_setpoints_rejected_last_kept),
        cmocka_unit_test(test_ctl_row_11_nonfinite_dynamics_never_sent),
        cmocka_unit_test(test_ctl_rows_12_13_clamp_and_rate),
        cmocka_unit_test(test_ctl_row_14_position_limit),
        cmocka_unit_test(test_ctl_row_15_velocity_limit),
        cmocka_unit_test(test_ctl_row_16_drive_fault_and_temperature),
        cmocka_unit_test(test_ctl_rows_18_19_20_21_transport_and_timing),
        cmocka_unit_test(test_ctl_invariants_under_random_faults),
        cmocka_unit_test(test_ctl_params_check_names_the_field),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
