/* The torque limits and the rate limiter (rtd/limits.h), rows 12-16 of the fault table. */
#include <math.h>
#include <string.h>

#include "rtd/limits.h"
#include "rtd_test.h"

static rtd_limit_t L;

static int setup(void **state)
{
    (void)state;
    L.tau_max = rtd_from_double(10.0);
    L.step_max = rtd_from_double(1.0);
    L.q_min = rtd_from_double(-1.0);
    L.q_max = rtd_from_double(1.0);
    L.has_q_limits = 1;
    L.qd_max = rtd_from_double(2.0);
    L.temp_warn_c = rtd_from_double(70.0);
    L.temp_max_c = rtd_from_double(90.0);
    L.derate_min = rtd_from_double(0.2);
    return 0;
}

static double lim(double target, double prev, double bias, double q, double qd, int has_temp, double temp, unsigned *f)
{
    return rtd_to_double(rtd_limit_torque(&L, rtd_from_double(target), rtd_from_double(prev), rtd_from_double(bias),
                                          rtd_from_double(q), rtd_from_double(qd), has_temp, rtd_from_double(temp), f));
}

static void test_limits_rate_limiter_steps_at_most_step_max(void **state)
{
    (void)state;
    unsigned f;
    /* row 13: a setpoint step becomes a ramp of 1 N m per period */
    double tau = 0;
    for (int k = 1; k <= 7; k++) {
        const double next = lim(7.5, tau, 0, 0, 0, 0, 0, &f);
        assert_near(next - tau, 1.0, TOL(1e-12, 1e-5));
        assert_true(f & RTD_LIM_RATE);
        tau = next;
    }
    assert_near(lim(7.5, tau, 0, 0, 0, 0, 0, &f), 7.5, TOL(1e-12, 1e-5));
    tau = 8.0;
    assert_int_equal(f, 0u);
    assert_near(lim(-3.0, 8.0, 0, 0, 0, 0, 0, &f), 7.0, TOL(1e-12, 1e-5));
    assert_near(lim(7.5, 8.0, 0, 0, 0, 0, 0, &f), 7.5, TOL(1e-12, 1e-5));
    assert_int_equal(f, 0u);
}

static void test_limits_clamp_counts_and_never_exceeds(void **state)
{
    (void)state;
    unsigned f;
    /* row 12 */
    assert_near(lim(25.0, 9.8, 0, 0, 0, 0, 0, &f), 10.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_CLAMPED);
    assert_near(lim(-25.0, -9.5, 0, 0, 0, 0, 0, &f), -10.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_CLAMPED);
    assert_near(lim(9.9, 9.5, 0, 0, 0, 0, 0, &f), 9.9, TOL(1e-12, 1e-5));
    assert_false(f & RTD_LIM_CLAMPED);
    /* with a drive-side torque (bias) the total stays inside: t_ff + bias <= tau_max */
    assert_near(lim(9.0, 9.0, 3.0, 0, 0, 0, 0, &f), 7.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_CLAMPED);
    /* random inputs: result always within the limit with its bias */
    rtd_test_seed();
    for (int k = 0; k < 20000; k++) {
        const double target = rtd_test_uniform(-50, 50), prev = rtd_test_uniform(-12, 12);
        const double bias = rtd_test_uniform(-5, 5), q = rtd_test_uniform(-1.5, 1.5), qd = rtd_test_uniform(-3, 3);
        const double temp = rtd_test_uniform(20, 100);
        const double t = lim(target, prev, bias, q, qd, 1, temp, &f);
        const double d = rtd_to_double(rtd_limit_derate(&L, 1, rtd_from_double(temp)));
        assert_true(isfinite(t));
        assert_true(fabs(t + bias) <= 10.0 * d * (1 + 1e-6) + 1e-6);
        if (q >= 1.0) assert_true(t + bias <= 1e-6);
        if (q <= -1.0) assert_true(t + bias >= -1e-6);
        if (qd > 2.0) assert_true(t + bias <= 1e-6);
        if (qd < -2.0) assert_true(t + bias >= -1e-6);
        /* the rate limit holds unless a bound pulled the torque towards zero total */
        if (fabs(t - prev) > 1.0 + 1e-6) {
            assert_true(fabs(t + bias) < fabs(prev + bias) + 1e-6 || (f & (RTD_LIM_POS | RTD_LIM_VEL | RTD_LIM_CLAMPED)));
        }
    }
}

static void test_limits_position_no_torque_further_outward(void **state)
{
    (void)state;
    unsigned f;
    /* row 14: at or beyond q_max no positive torque, inward torque allowed */
    assert_near(lim(5.0, 5.0, 0, 1.0, 0, 0, 0, &f), 0.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_POS);
    assert_near(lim(-3.0, -3.0, 0, 1.2, 0, 0, 0, &f), -3.0, TOL(1e-12, 1e-5));
    assert_false(f & RTD_LIM_POS);
    assert_near(lim(-5.0, -5.0, 0, -1.0, 0, 0, 0, &f), 0.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_POS);
    assert_near(lim(4.0, 4.0, 0, -1.3, 0, 0, 0, &f), 4.0, TOL(1e-12, 1e-5));
    assert_near(lim(5.0, 5.0, 0, 0.99, 0, 0, 0, &f), 5.0, TOL(1e-12, 1e-5));
    /* no limits for a continuous joint */
    L.has_q_limits = 0;
    assert_near(lim(5.0, 5.0, 0, 7.0, 0, 0, 0, &f), 5.0, TOL(1e-12, 1e-5));
    assert_int_equal(f, 0u);
}

static void test_limits_velocity_no_torque_along_motion(void **state)
{
    (void)state;
    unsigned f;
    /* row 15 */
    assert_near(lim(5.0, 5.0, 0, 0, 2.5, 0, 0, &f), 0.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_VEL);
    assert_near(lim(-5.0, -5.0, 0, 0, 2.5, 0, 0, &f), -5.0, TOL(1e-12, 1e-5)); /* braking allowed */
    assert_near(lim(-5.0, -5.0, 0, 0, -2.5, 0, 0, &f), 0.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_VEL);
    assert_near(lim(5.0, 5.0, 0, 0, 1.9, 0, 0, &f), 5.0, TOL(1e-12, 1e-5));
    assert_false(f & RTD_LIM_VEL);
    /* with drive damping as bias (-kd qd) the total still obeys */
    assert_near(lim(5.0, 5.0, -1.0, 0, 2.5, 0, 0, &f), 1.0, TOL(1e-12, 1e-5));
}

static void test_limits_temperature_derates(void **state)
{
    (void)state;
    unsigned f;
    /* row 16: linear from 1 at temp_warn to derate_min at temp_max */
    assert_near(rtd_to_double(rtd_limit_derate(&L, 0, rtd_from_double(95))), 1.0, 0);
    assert_near(rtd_to_double(rtd_limit_derate(&L, 1, rtd_from_double(60))), 1.0, 0);
    assert_near(rtd_to_double(rtd_limit_derate(&L, 1, rtd_from_double(80))), 0.6, TOL(1e-12, 1e-6));
    assert_near(rtd_to_double(rtd_limit_derate(&L, 1, rtd_from_double(90))), 0.2, TOL(1e-12, 1e-6));
    assert_near(rtd_to_double(rtd_limit_derate(&L, 1, rtd_from_double(120))), 0.2, TOL(1e-12, 1e-6));
    assert_near(lim(9.5, 9.5, 0, 0, 0, 1, 80, &f), 6.0, TOL(1e-12, 1e-5));
    assert_true(f & RTD_LIM_DERATED);
    assert_true(f & RTD_LIM_CLAMPED);
    L.temp_warn_c = L.temp_max_c; /* degenerate band: straight to derate_min */
    assert_near(rtd_to_double(rtd_limit_derate(&L, 1, rtd_from_double(90))), 0.2, TOL(1e-12, 1e-6));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_limits_rate_limiter_steps_at_most_step_max, setup),
        cmocka_unit_test_setup(test_limits_clamp_counts_and_never_exceeds, setup),
        cmocka_unit_test_setup(test_limits_position_no_torque_further_outward, setup),
        cmocka_unit_test_setup(test_limits_velocity_no_torque_along_motion, setup),
        cmocka_unit_test_setup(test_limits_temperature_derates, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
