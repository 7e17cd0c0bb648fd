/* The quantisation rule (rtd/quant.h, src/urdf/quant.c): RTD_C's rounding as a real number, the
 * scales, the bounds and the messages. The programs around it are tests/quantcheck's. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "rtd/quant.h"

#define LSB (1.0 / 65536.0)

static void test_quant_rounds_like_rtd_c(void **state)
{
    (void)state;
    const double x[] = { 1.5 * LSB, -1.5 * LSB, 2.5 * LSB, 0.49 * LSB, -0.51 * LSB, 1.0 };
    const double q[] = { 2 * LSB, -2 * LSB, 3 * LSB, 0.0, -LSB, 1.0 };
    for (unsigned k = 0; k < sizeof x / sizeof x[0]; k++) {
        int sat = -1;
        assert_true(rtd_quant_round(x[k], 16, &sat) == q[k]);
        assert_int_equal(sat, 0);
    }
    int sat;
    rtd_quant_round(1e6, 16, &sat);
    assert_int_equal(sat, 1);
    assert_true(rtd_quant_round(-40000.0, 16, &sat) == -2147483647.0 / 65536.0 && sat);
    rtd_quant_round(2000.0, 20, &sat);
    assert_int_equal(sat, 0);
    rtd_quant_round(3000.0, 20, &sat);
    assert_int_equal(sat, 1);
    assert_true(rtd_quant_round(0.25, 16, NULL) == 0.25);
}

/* One link about z, moments m, a product of inertia of 1e-9, effort limit tau. */
static rtd_link_t one_link(const double m, const double tau)
{
    const rtd_link_t L = {
        .name = "j1", .parent = -1, .type = RTD_JOINT_REVOLUTE, .E = RTD_MAT3_IDENTITY, .p = RTD_VEC3(0, 0, 0.1),
        .mass = rtd_from_double(1.0), .com = RTD_VEC3(0, 0, 0.05),
        .inertia = { rtd_from_double(m), rtd_from_double(m), rtd_from_double(m), rtd_from_double(1e-9), RTD_C(0), RTD_C(0) },
        .q_min = RTD_C(-2), .q_max = RTD_C(2), .q_soft_min = RTD_C(-1.9), .q_soft_max = RTD_C(1.9), .qd_max = RTD_C(3),
        .tau_max = rtd_from_double(tau),
    };
    return L;
}

static rtd_quant_verdict_t check(const double m, const double tau, const int frac, rtd_quant_t *q)
{
    const rtd_link_t L = one_link(m, tau);
    const rtd_model_t model = { .name = "t", .n = 1, .links = &L, .gravity = RTD_VEC3(0, 0, -9.81), .coulomb_v = RTD_C(0.01),
                                .tool_link = 0, .tool_R = RTD_MAT3_IDENTITY, .tool_p = RTD_VEC3(0, 0, 0.1) };
    return rtd_quant_check(&model, frac, q);
}

static void test_quant_bounds_and_messages(void **state)
{
    (void)state;
    rtd_quant_t q;
    assert_int_equal(check(0.01, 20, 16, &q), RTD_QUANT_OK);
    assert_null(strstr(q.param, "xy")); /* 1e-9 beside moments of 1e-2: nothing that matters */
    assert_int_equal(check(3e-4, 20, 16, &q), RTD_QUANT_WARNING);
    assert_string_equal(q.param, "joint 'j1' inertia.xx");
    assert_int_equal(q.link, 0);
    assert_true(q.loss > 0.01 && q.loss < 0.25);
    assert_non_null(strstr(q.message, "quantised to Q16.16, the worst parameter is joint 'j1' inertia.xx"));
    assert_non_null(strstr(q.message, "(more than the 1 % warning bound): to keep it, build with more fractional bits (QFRAC above 16)"));
    assert_int_equal(check(3e-4, 20, 20, &q), RTD_QUANT_OK);
    assert_int_equal(check(1e-5, 20, 16, &q), RTD_QUANT_REFUSED);
    assert_non_null(strstr(q.message, "(more than the 25 % refusal bound): the fixed-point build needs more fractional bits"));
    assert_int_equal(check(0.01, 50000, 16, &q), RTD_QUANT_REFUSED);
    assert_true(q.saturated && isinf(q.loss));
    assert_string_equal(q.param, "joint 'j1' tau_max");
    assert_non_null(strstr(q.message, "saturates"));
    assert_non_null(strstr(q.message, "fewer fractional bits (QFRAC below 16: a wider range)"));
    /* at the ends of the supported formats there are no more bits to give */
    assert_int_equal(check(1e-8, 20, 24, &q), RTD_QUANT_REFUSED);
    assert_null(strstr(q.message, "QFRAC above"));
}

static void test_quant_exact_zeros_and_bad_input(void **state)
{
    (void)state;
    const rtd_model_t zero = { .name = "z", .n = 0, .tool_link = -1 };
    rtd_quant_t q;
    assert_int_equal(rtd_quant_check(&zero, 16, &q), RTD_QUANT_OK);
    assert_string_equal(q.param, "");
    assert_non_null(strstr(q.message, "nothing to lose"));
    assert_int_equal(rtd_quant_check(&zero, 30, &q), RTD_QUANT_REFUSED);
    assert_int_equal(rtd_quant_check(NULL, 16, &q), RTD_QUANT_REFUSED);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quant_rounds_like_rtd_c),
        cmocka_unit_test(test_quant_bounds_and_messages),
        cmocka_unit_test(test_quant_exact_zeros_and_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
