/* The scalar layer: rtd_sincos against libm, and the derived operations, in every scalar. */
#include <math.h>
#include <stdio.h>

#include "rtd/real.h"
#include "rtd_test.h"

static void check_sincos(double x, double tol)
{
    rtd_real_t s, c;
    rtd_sincos(rtd_from_double(x), &s, &c);
    const double xr = rtd_to_double(rtd_from_double(x)); /* the angle as the scalar holds it */
    assert_near(rtd_to_double(s), sin(xr), tol);
    assert_near(rtd_to_double(c), cos(xr), tol);
}

static void test_real_sincos_matches_libm(void **state)
{
    (void)state;
    const double tol = TOL(4e-16, 2e-7);
    for (int k = 0; k < 200000; k++) {
        check_sincos(rtd_test_uniform(-8, 8), tol);
    }
    for (int k = 0; k < 20000; k++) { /* multi-turn continuous joints */
        check_sincos(rtd_test_uniform(-1e5, 1e5), TOL(4e-16, 2e-2));
    }
    /* quadrant boundaries, where the reduction switches polynomial */
    for (int q = -8; q <= 8; q++) {
        check_sincos(q * M_PI / 4, tol);
        check_sincos(nextafter(q * M_PI / 4, 1e9), tol);
        check_sincos(nextafter(q * M_PI / 4, -1e9), tol);
    }
    check_sincos(0.0, 0.0);
    check_sincos(-0.0, 0.0);
    check_sincos(2e6, TOL(1e-15, 1.0)); /* beyond the fast path's range */
}

static void test_real_sincos_non_finite_stays_non_finite(void **state)
{
    (void)state;
#if !defined(RTD_SCALAR_Q16)
    rtd_real_t s, c;
    rtd_sincos(rtd_from_double(NAN), &s, &c);
    assert_true(isnan(rtd_to_double(s)) && isnan(rtd_to_double(c)));
    rtd_sincos(rtd_from_double(INFINITY), &s, &c);
    assert_false(rtd_isfinite(s));
    assert_false(rtd_isfinite(c));
#endif
}

static void test_real_derived_operations(void **state)
{
    (void)state;
    const rtd_real_t a = rtd_from_double(-1.5), b = rtd_from_double(2.25);
    assert_near(rtd_to_double(rtd_abs(a)), 1.5, 0);
    assert_near(rtd_to_double(rtd_min(a, b)), -1.5, 0);
    assert_near(rtd_to_double(rtd_max(a, b)), 2.25, 0);
    assert_near(rtd_to_double(rtd_clamp(rtd_from_double(3), a, b)), 2.25, 0);
    assert_near(rtd_to_double(rtd_clamp(rtd_from_double(-3), a, b)), -1.5, 0);
    assert_near(rtd_to_double(rtd_madd(a, b, rtd_one())), -1.5 * 2.25 + 1, TOL(0, 1e-6));
    assert_near(rtd_to_double(rtd_mdiff(a, b, b, a)), 0, 0);
    assert_true(rtd_is_zero(rtd_zero()));
    assert_false(rtd_is_zero(a));
    assert_true(rtd_gt(b, a) && rtd_ge(b, b) && !rtd_gt(a, b));
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_real_sincos_matches_libm),
        cmocka_unit_test(test_real_sincos_non_finite_stays_non_finite),
        cmocka_unit_test(test_real_derived_operations),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
