/*
 * Trajectories: continuity of position, velocity and acceleration across segments and on
 * replacement, limits respected (checked by dense sampling, independent of the planner's own
 * peak search), the waypoints hit, rejection of bad input.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/traj.h"
#include "rtd_test.h"

#define N 3

static rtd_traj_limits_t lim;

static int setup(void **state)
{
    (void)state;
    memset(&lim, 0, sizeof lim);
    const double vmax[N] = { 1.0, 2.0, 0.5 }, amax[N] = { 3.0, 5.0, 2.0 };
    for (int j = 0; j < N; j++) {
        lim.q_min[j] = rtd_from_double(-3.0);
        lim.q_max[j] = rtd_from_double(3.0);
        lim.qd_max[j] = rtd_from_double(vmax[j]);
        lim.qdd_max[j] = rtd_from_double(amax[j]);
    }
    return 0;
}

static void sample(const rtd_traj_t *tr, double t, double *q, double *qd, double *qdd)
{
    rtd_real_t a[N], b[N], c[N];
    rtd_traj_sample(tr, rtd_from_double(t), a, b, c);
    to_double(q, a, N);
    to_double(qd, b, N);
    to_double(qdd, c, N);
}

/* Dense sampling: limits respected everywhere; continuity at every segment boundary. */
static void check_traj(const rtd_traj_t *tr, const double *q0, const double *qd0, const double *qdd0)
{
    double q[N], qd[N], qdd[N];
    sample(tr, 0, q, qd, qdd);
    for (int j = 0; j < N; j++) {
        assert_near(q[j], q0[j], TOL(1e-12, 1e-5));
        assert_near(qd[j], qd0[j], TOL(1e-12, 1e-5));
        assert_near(qdd[j], qdd0[j], TOL(1e-10, 1e-4));
    }
    const double T = rtd_to_double(tr->duration);
    const int steps = 20000;
    for (int k = 0; k <= steps; k++) {
        sample(tr, T * k / steps, q, qd, qdd);
        for (int j = 0; j < N; j++) {
            assert_true(fabs(qd[j]) <= rtd_to_double(lim.qd_max[j]) * (1 + 1e-5) + TOL(1e-9, 1e-4));
            assert_true(fabs(qdd[j]) <= rtd_to_double(lim.qdd_max[j]) * (1 + 1e-5) + TOL(1e-9, 1e-3));
            assert_true(q[j] >= rtd_to_double(lim.q_min[j]) - 1e-9 && q[j] <= rtd_to_double(lim.q_max[j]) + 1e-9);
        }
    }
    /* continuity across each boundary: both segments' polynomials at the knot */
    double t = 0;
    for (int s = 0; s + 1 < tr->n_seg; s++) {
        const double h = rtd_to_double(tr->seg[s].h);
        t += h;
        for (int j = 0; j < N; j++) {
            const rtd_real_t *a = tr->seg[s].c[j], *b = tr->seg[s + 1].c[j];
            double ca[6], cb[6];
            to_double(ca, a, 6);
            to_double(cb, b, 6);
            const double pe = ca[0] + h * (ca[1] + h * (ca[2] + h * (ca[3] + h * (ca[4] + h * ca[5]))));
            const double ve = ca[1] + h * (2 * ca[2] + h * (3 * ca[3] + h * (4 * ca[4] + h * 5 * ca[5])));
            const double ae = 2 * ca[2] + h * (6 * ca[3] + h * (12 * ca[4] + h * 20 * ca[5]));
            assert_near(pe, cb[0], TOL(1e-10, 1e-4));
            assert_near(ve, cb[1], TOL(1e-9, 1e-3));
            assert_near(ae, 2 * cb[2], TOL(1e-8, 2e-2));
        }
    }
    /* at rest at the end, held after */
    sample(tr, T, q, qd, qdd);
    for (int j = 0; j < N; j++) {
        assert_near(qd[j], 0, TOL(1e-9, 1e-4));
        assert_near(qdd[j], 0, TOL(1e-8, 1e-3));
    }
    double qe[N];
    sample(tr, T + 5, qe, qd, qdd);
    for (int j = 0; j < N; j++) {
        assert_near(qe[j], q[j], TOL(1e-10, 1e-4));
        assert_near(qd[j], 0, 0);
    }
}

static void test_traj_point_to_point_quintic_within_limits(void **state)
{
    (void)state;
    const double q0[N] = { 0, 0.5, -1 }, z[N] = { 0 }, goal[N] = { 2, -1, -0.2 };
    rtd_real_t rq0[N], rz[N], rg[N];
    to_real(rq0, q0, N);
    to_real(rz, z, N);
    to_real(rg, goal, N);
    static rtd_traj_t tr;
    assert_int_equal(rtd_traj_plan(&tr, N, rq0, rz, rz, rg, 1, &lim), RTD_OK);
    check_traj(&tr, q0, z, z);
    /* rest-to-rest: the duration is the tightest of the closed-form bounds (15/8 D/v, and
     * sqrt(10/sqrt(3) D/a)), and that joint touches its limit */
    double hmin = 0;
    for (int j = 0; j < N; j++) {
        const double D = fabs(goal[j] - q0[j]);
        const double hv = 1.875 * D / rtd_to_double(lim.qd_max[j]), ha = sqrt(5.773502691896258 * D / rtd_to_double(lim.qdd_max[j]));
        hmin = fmax(hmin, fmax(hv, ha));
    }
    assert_near(rtd_to_double(tr.duration), hmin, TOL(1e-9, 1e-5));
    double q[N], qd[N], qdd[N];
    sample(&tr, rtd_to_double(tr.duration), q, qd, qdd);
    for (int j = 0; j < N; j++) assert_near(q[j], goal[j], TOL(1e-10, 1e-5));
    rtd_real_t vp, ap, lo, hi;
    rtd_traj_peaks(&tr, 0, &vp, &ap, &lo, &hi);
    assert_near(rtd_to_double(vp), 1.875 * 2 / hmin, TOL(1e-8, 1e-4));
    assert_near(rtd_to_double(lo), 0, TOL(1e-10, 1e-5));
    assert_near(rtd_to_double(hi), 2, TOL(1e-10, 1e-5));
}

static void test_traj_spline_through_waypoints_c2(void **state)
{
    (void)state;
    rtd_test_seed();
    static rtd_traj_t tr;
    for (int rep = 0; rep < 20; rep++) {
        double q0[N], z[N] = { 0 }, wp[6 * N];
        rtd_test_fill(q0, N, -2, 2);
        rtd_test_fill(wp, 6 * N, -2, 2);
        const int m = 1 + rep % 6;
        rtd_real_t rq0[N], rz[N], rwp[6 * N];
        to_real(rq0, q0, N);
        to_real(rz, z, N);
        to_real(rwp, wp, m * N);
        const rtd_err_t err = rtd_traj_plan(&tr, N, rq0, rz, rz, rwp, m, &lim);
        if (err == RTD_E_LIMITS) {
            continue; /* a spline overshooting +-3 between random waypoints: rejected, fine */
        }
        assert_int_equal(err, RTD_OK);
        assert_int_equal(tr.n_seg, m);
        check_traj(&tr, q0, z, z);
        /* passes through every waypoint at the segment ends */
        double t = 0;
        for (int s = 0; s < m; s++) {
            t += rtd_to_double(tr.seg[s].h);
            double q[N], qd[N], qdd[N];
            sample(&tr, t, q, qd, qdd);
            for (int j = 0; j < N; j++) assert_near(q[j], wp[s * N + j], TOL(1e-9, 1e-4));
        }
    }
}

static void test_traj_replacement_without_a_jump(void **state)
{
    (void)state;
    static rtd_traj_t a, b;
    const double q0[N] = { 0, 0, 0 }, z[N] = { 0 }, g1[N] = { 2, 2, 1 }, g2[2 * N] = { -1, 0.5, 0, 0.5, 1, -0.5 };
    rtd_real_t rq0[N], rz[N], r1[N], r2[2 * N];
    to_real(rq0, q0, N);
    to_real(rz, z, N);
    to_real(r1, g1, N);
    to_real(r2, g2, 2 * N);
    assert_int_equal(rtd_traj_plan(&a, N, rq0, rz, rz, r1, 1, &lim), RTD_OK);
    /* replace in mid-motion, where velocity and acceleration are not zero */
    const double tswitch = 0.3 * rtd_to_double(a.duration);
    for (int k = 0; k < 300; k++) rtd_traj_advance(&a, rtd_from_double(tswitch / 300));
    double q[N], qd[N], qdd[N];
    sample(&a, rtd_to_double(a.t), q, qd, qdd);
    assert_true(fabs(qd[1]) > 0.1 && fabs(qdd[1]) > 0.1);
    assert_int_equal(rtd_traj_replan(&b, &a, r2, 2, &lim), RTD_OK);
    assert_near(rtd_to_double(b.t), 0, 0);
    check_traj(&b, q, qd, qdd);
    assert_false(rtd_traj_done(&b));
    for (int k = 0; k < 100; k++) rtd_traj_advance(&b, rtd_from_double(0.1 * rtd_to_double(b.duration)));
    assert_true(rtd_traj_done(&b));
}

/* Replacement from random running states, fast ones included: the plan either succeeds within
 * the limits and without a jump, or is refused; it never yields a non-finite trajectory (a
 * start velocity near the limit, towards a far waypoint behind, used to stretch the durations
 * past what a double can hold). */
static void test_traj_replacement_from_random_states(void **state)
{
    (void)state;
    rtd_test_seed();
    static rtd_traj_t a, b;
    int ok = 0, refused = 0;
    for (int rep = 0; rep < 150; rep++) {
        double q0[N], z[N] = { 0 }, g[N], g2[N];
        rtd_test_fill(q0, N, -2.5, 2.5);
        rtd_test_fill(g, N, -2.5, 2.5);
        rtd_test_fill(g2, N, -2.9, 2.9);
        rtd_real_t r0[N], rz[N], rg[N], rg2[N];
        to_real(r0, q0, N), to_real(rz, z, N), to_real(rg, g, N), to_real(rg2, g2, N);
        if (rtd_traj_plan(&a, N, r0, rz, rz, rg, 1, &lim) != RTD_OK) continue;
        a.t = rtd_from_double(rtd_test_uniform(0, 1) * rtd_to_double(a.duration));
        double q[N], qd[N], qdd[N];
        sample(&a, rtd_to_double(a.t), q, qd, qdd);
        const rtd_err_t err = rtd_traj_replan(&b, &a, rg2, 1, &lim);
        if (err == RTD_OK) {
            ok++;
            check_traj(&b, q, qd, qdd);
        } else {
            assert_int_equal(err, RTD_E_LIMITS);
            refused++;
        }
    }
    printf("replacements: %d planned, %d refused\n", ok, refused);
    assert_true(ok > 50);
}

static void test_traj_rejects_bad_input(void **state)
{
    (void)state;
    static rtd_traj_t tr;
    rtd_real_t z[N], wp[N], big[N];
    const double zero[N] = { 0 }, out[N] = { 0, 3.5, 0 }, bigv[N] = { 0, 0, 1.0 };
    to_real(z, zero, N);
    to_real(wp, out, N);
    to_real(big, bigv, N);
    assert_int_equal(rtd_traj_plan(&tr, N, z, z, z, wp, 1, &lim), RTD_E_LIMITS); /* waypoint outside */
    assert_int_equal(rtd_traj_plan(&tr, N, z, big, z, z, 1, &lim), RTD_E_LIMITS); /* start faster than allowed */
    assert_int_equal(rtd_traj_plan(&tr, N, z, z, z, z, 0, &lim), RTD_E_ARG);
    assert_int_equal(rtd_traj_plan(&tr, N, z, z, z, z, RTD_TRAJ_MAX_WP + 1, &lim), RTD_E_ARG);
    assert_int_equal(rtd_traj_plan(&tr, 0, z, z, z, z, 1, &lim), RTD_E_ARG);
    wp[0] = rtd_from_double(NAN);
    assert_int_equal(rtd_traj_plan(&tr, N, z, z, z, wp, 1, &lim), RTD_E_NOT_FINITE);
    wp[0] = rtd_from_double(INFINITY);
    assert_int_equal(rtd_traj_plan(&tr, N, z, z, z, wp, 1, &lim), RTD_E_NOT_FINITE);
    assert_int_equal(rtd_traj_plan(&tr, N, wp, z, z, z, 1, &lim), RTD_E_NOT_FINITE);
    /* a start moving fast towards a limit close by: the stopping path leaves the range */
    const double near[N] = { 2.9, 0, 0 }, fast[N] = { 1.0, 0, 0 }, back[N] = { 2.9, 0, 0 };
    rtd_real_t rn[N], rf[N], rb[N];
    to_real(rn, near, N);
    to_real(rf, fast, N);
    to_real(rb, back, N);
    assert_int_equal(rtd_traj_plan(&tr, N, rn, rf, z, rb, 1, &lim), RTD_E_LIMITS);
    /* a hold */
    rtd_traj_hold(&tr, N, rn);
    assert_true(rtd_traj_done(&tr));
    double q[N], qd[N], qdd[N];
    sample(&tr, 1.0, q, qd, qdd);
    assert_near(q[0], 2.9, TOL(1e-15, 1e-6));
    assert_near(qd[0], 0, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_traj_point_to_point_quintic_within_limits, setup),
        cmocka_unit_test_setup(test_traj_spline_through_waypoints_c2, setup),
        cmocka_unit_test_setup(test_traj_replacement_without_a_jump, setup),
        cmocka_unit_test_setup(test_traj_replacement_from_random_states, setup),
        cmocka_unit_test_setup(test_traj_rejects_bad_input, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
