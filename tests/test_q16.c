/*
 * The fixed-point scalar (rtd/q16.h): the rounding each operation promises, its saturation and
 * counters, and the accuracy of square root, sine and cosine against libm in double. Built only
 * for SCALAR=q16 (mk/unit.mk).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/models.h"
#include "rtd_test.h"

#if !defined(RTD_SCALAR_Q16)
#error "test_q16 is for the fixed-point build"
#endif

#define LSB RTD_REAL_EPS
#define MAXV RTD_Q_MAX

static rtd_q16_diag_t diag(void)
{
    rtd_q16_diag_t d;
    rtd_q16_diag_get(&d);
    return d;
}

static int setup(void **state)
{
    (void)state;
    rtd_q16_diag_reset();
    return 0;
}

/* Exact value of a raw number, in LSB-exact double. */
static double v(const rtd_real_t a) { return rtd_to_double(a); }

static int32_t rnd(const int32_t lim) { return (int32_t)floor(rtd_test_uniform(-(double)lim, (double)lim)); }

static void test_q16_constants_round_to_nearest_and_saturate(void **state)
{
    (void)state;
    /* Static initialisers: RTD_C must fold at compile time. */
    static const rtd_real_t k[] = { RTD_C(1.0),          RTD_C(-1.0),          RTD_C(1.5 / 65536.0),
                                    RTD_C(-1.5 / 65536.0), RTD_C(0.49 / 65536.0), RTD_C(-0.51 / 65536.0),
                                    RTD_C(1e6),          RTD_C(-1e6),          RTD_C(-2.5 / 65536.0),
                                    RTD_C(32767.99999), RTD_C(-3.14159265358979) };
    assert_int_equal(k[0], 65536);
    assert_int_equal(k[1], -65536);
    assert_int_equal(k[2], 2);
    assert_int_equal(k[3], -2);
    assert_int_equal(k[4], 0);
    assert_int_equal(k[5], -1);
    assert_int_equal(k[6], MAXV);
    assert_int_equal(k[7], -MAXV);
    assert_int_equal(k[8], -3);
    assert_int_equal(k[9], MAXV);
    assert_int_equal(k[10], -205887);
    assert_int_equal(RTD_K(-0.75), -49152);
    assert_int_equal(rtd_q16_diag_total(), 0); /* constants never count */
    assert_near(RTD_REAL_EPS, 1.0 / 65536.0, 0);
}

static void test_q16_from_double_rounds_and_counts(void **state)
{
    (void)state;
    assert_int_equal(rtd_from_double(1.5 * LSB), 2);
    assert_int_equal(rtd_from_double(-1.5 * LSB), -2);
    assert_int_equal(rtd_from_double(2.5 * LSB), 3);
    assert_int_equal(rtd_from_double(0.49999 * LSB), 0);
    assert_int_equal(rtd_from_double(-0.50001 * LSB), -1);
    assert_int_equal(rtd_from_double(-12.345), -809042); /* -12.345 * 65536 = -809041.92 */
    assert_int_equal(diag().convert, 0);
    assert_int_equal(rtd_from_double(1e9), MAXV);
    assert_int_equal(rtd_from_double(-INFINITY), -MAXV);
    assert_int_equal(rtd_from_double(NAN), 0);
    assert_int_equal(rtd_from_double(32767.99999), MAXV); /* rounds onto the rail: counted */
    assert_int_equal(diag().convert, 4);
    assert_false(rtd_isfinite(MAXV));
    assert_false(rtd_isfinite(-MAXV));
    assert_false(rtd_isfinite(INT32_MIN));
    assert_true(rtd_isfinite(MAXV - 1));
    assert_true(rtd_isfinite(-MAXV + 1));
}

static void test_q16_add_sub_neg_saturate(void **state)
{
    (void)state;
    assert_int_equal(rtd_add(5, -7), -2);
    assert_int_equal(rtd_sub(MAXV - 1, MAXV - 2), 1);
    assert_int_equal(rtd_add(MAXV - 1, 1), MAXV); /* exactly the rail: a saturation too? no: */
    assert_int_equal(diag().add, 0);             /* the rail is reachable exactly, not counted */
    assert_int_equal(rtd_add(RTD_C(30000), RTD_C(30000)), MAXV);
    assert_int_equal(rtd_add(RTD_C(-30000), RTD_C(-30000)), -MAXV);
    assert_int_equal(rtd_sub(RTD_C(-30000), RTD_C(30000)), -MAXV);
    assert_int_equal(rtd_sub(RTD_C(30000), RTD_C(-30000)), MAXV);
    assert_int_equal(rtd_neg(INT32_MIN), MAXV);
    assert_int_equal(rtd_neg(-MAXV), MAXV);
    assert_int_equal(diag().add, 5);
    assert_int_equal(diag().mul + diag().div + diag().sqrt + diag().convert, 0);
}

static void test_q16_mul_rounds_once_and_saturates(void **state)
{
    (void)state;
    assert_int_equal(rtd_mul(3, 0x8000), 2);   /* 1.5 LSB -> 2, ties away from zero */
    assert_int_equal(rtd_mul(-3, 0x8000), -2); /* and symmetric */
    assert_int_equal(rtd_mul(1, 0x7FFF), 0);
    assert_int_equal(rtd_mul(-1, 0x8001), -1);
    assert_int_equal(rtd_mul(RTD_C(-2.5), RTD_C(4)), RTD_C(-10));
    assert_int_equal(diag().mul, 0);
    assert_int_equal(rtd_mul(RTD_C(300), RTD_C(300)), MAXV);
    assert_int_equal(rtd_mul(RTD_C(-300), RTD_C(300)), -MAXV);
    assert_int_equal(rtd_mul(INT32_MIN, INT32_MIN), MAXV);
    assert_int_equal(diag().mul, 3);
    /* Random operands whose exact product fits a double: error <= 1/2 LSB. */
    for (int k = 0; k < 100000; k++) {
        const rtd_real_t a = rnd(1 << 23), b = rnd(1 << 23); /* |a b| < 16384 */
        assert_near(v(rtd_mul(a, b)), v(a) * v(b), 0.5 * LSB);
    }
}

static void test_q16_madd_mdiff_fused_and_saturate(void **state)
{
    (void)state;
    /* One rounding: 0.5 LSB + 0.5 LSB = 1 LSB exactly, where two roundings give 2. */
    assert_int_equal(rtd_madd(1, 0x8000, 0), 1);
    assert_int_equal(rtd_madd(1, 0x8000, rtd_mul(1, 0x8000)), 2);   /* separate rounding of one */
    assert_int_equal(rtd_mdiff(1, 0x8000, -1, 0x8000), 1);          /* fused: exactly 1 LSB */
    assert_int_equal(rtd_sub(rtd_mul(1, 0x8000), rtd_mul(-1, 0x8000)), 2); /* unfused: 2 */
    assert_int_equal(diag().mul, 0);
    for (int k = 0; k < 100000; k++) {
        const rtd_real_t a = rnd(1 << 22), b = rnd(1 << 22), c = rnd(1 << 22), d = rnd(1 << 22);
        assert_near(v(rtd_madd(a, b, c)), v(a) * v(b) + v(c), 0.5 * LSB);
        assert_near(v(rtd_mdiff(a, b, c, d)), v(a) * v(b) - v(c) * v(d), 0.5 * LSB);
    }
    assert_int_equal(rtd_madd(RTD_C(200), RTD_C(200), 0), MAXV);
    assert_int_equal(rtd_madd(RTD_C(100), RTD_C(100), RTD_C(30000)), MAXV);   /* the sum overflows */
    assert_int_equal(rtd_madd(RTD_C(-100), RTD_C(100), RTD_C(-30000)), -MAXV);
    assert_int_equal(rtd_mdiff(RTD_C(200), RTD_C(200), RTD_C(-1), RTD_C(1)), MAXV);
    assert_int_equal(rtd_mdiff(RTD_C(-200), RTD_C(200), RTD_C(1), RTD_C(1)), -MAXV);
    assert_int_equal(rtd_mdiff(INT32_MIN, INT32_MIN, INT32_MIN, MAXV), MAXV); /* 64-bit sum safe */
    assert_int_equal(diag().mul, 6);
}

static void test_q16_madd_keeps_intermediate_range(void **state)
{
    (void)state;
    /* 200 * 200 = 40000 is outside the range, 40000 - 20000 is not: the fused form gets it. */
    assert_int_equal(rtd_madd(RTD_C(200), RTD_C(200), RTD_C(-20000)), RTD_C(20000));
    assert_int_equal(rtd_mdiff(RTD_C(300), RTD_C(300), RTD_C(250), RTD_C(250)), RTD_C(27500));
    assert_int_equal(rtd_madd(RTD_C(300), RTD_C(300), RTD_C(-30000)), MAXV); /* 60000: saturates */
    assert_int_equal(diag().mul, 1);
}

static void test_q16_div_rounds_and_saturates(void **state)
{
    (void)state;
    assert_int_equal(rtd_div(RTD_C(1), RTD_C(3)), 21845);   /* 21845.33 */
    assert_int_equal(rtd_div(RTD_C(-1), RTD_C(3)), -21845);
    assert_int_equal(rtd_div(RTD_C(2), RTD_C(-3)), -43691); /* 43690.67 */
    assert_int_equal(rtd_div(RTD_C(-2), RTD_C(-3)), 43691);
    assert_int_equal(rtd_div(3, RTD_C(2)), 2);              /* 1.5 LSB, away from zero */
    assert_int_equal(rtd_div(-3, RTD_C(2)), -2);
    assert_int_equal(diag().div, 0);
    for (int k = 0; k < 100000; k++) {
        const rtd_real_t a = rnd(1 << 30), b = rnd(1 << 30);
        const double q = v(a) / v(b);
        if (b != 0 && fabs(q) < 32000) {
            assert_near(v(rtd_div(a, b)), q, 0.5 * LSB * (1 + 1e-9));
        }
    }
    rtd_q16_diag_reset();
    assert_int_equal(rtd_div(RTD_C(1000), RTD_C(0.001)), MAXV);
    assert_int_equal(rtd_div(RTD_C(-1000), RTD_C(0.001)), -MAXV);
    assert_int_equal(rtd_div(RTD_C(1), 0), MAXV);
    assert_int_equal(rtd_div(RTD_C(-1), 0), -MAXV);
    assert_int_equal(rtd_div(0, 0), 0);
    assert_int_equal(rtd_div(INT32_MIN, -1), MAXV);
    assert_int_equal(diag().div, 6);
}

static void test_q16_sqrt_rounds_and_counts_negative(void **state)
{
    (void)state;
    assert_int_equal(rtd_sqrt(RTD_C(4)), RTD_C(2));
    assert_int_equal(rtd_sqrt(0), 0);
    assert_int_equal(rtd_sqrt(1), 256); /* sqrt(2^-16) = 2^-8 */
    assert_near(v(rtd_sqrt(MAXV)), sqrt(v(MAXV)), 0.5 * LSB);
    for (int k = 0; k < 100000; k++) {
        const rtd_real_t a = (rtd_real_t)floor(rtd_test_uniform(0, 2147483647.0));
        assert_near(v(rtd_sqrt(a)), sqrt(v(a)), 0.5 * LSB);
    }
    assert_int_equal(diag().sqrt, 0);
    assert_int_equal(rtd_sqrt(-1), 0);
    assert_int_equal(rtd_sqrt(RTD_C(-4)), 0);
    assert_int_equal(diag().sqrt, 2);
}

/* The accuracy promised in rtd/q16.h: <= 0.6 LSB for |angle| <= 1000 rad. */
static void test_q16_sincos_accuracy(void **state)
{
    (void)state;
    double worst = 0, worst_x = 0;
    for (rtd_real_t a = RTD_C(-8 * M_PI); a <= RTD_C(8 * M_PI); a += 7) { /* every 7th value */
        rtd_real_t s, c;
        rtd_sincos(a, &s, &c);
        const double x = v(a);
        const double e = fmax(fabs(v(s) - sin(x)), fabs(v(c) - cos(x))) / LSB;
        if (e > worst) {
            worst = e;
            worst_x = x;
        }
    }
    for (int k = 0; k < 200000; k++) {
        const rtd_real_t a = rtd_from_double(rtd_test_uniform(-1000, 1000));
        rtd_real_t s, c;
        rtd_sincos(a, &s, &c);
        const double e = fmax(fabs(v(s) - sin(v(a))), fabs(v(c) - cos(v(a)))) / LSB;
        if (e > worst) {
            worst = e;
            worst_x = v(a);
        }
    }
    printf("sincos: worst error %.3f LSB (%.2e) at %.6f rad\n", worst, worst * LSB, worst_x);
    assert_true(worst <= 0.6);
    rtd_real_t s, c;
    rtd_sincos(0, &s, &c);
    assert_int_equal(s, 0);
    assert_int_equal(c, RTD_C(1));
    rtd_sincos(RTD_C(M_PI / 2), &s, &c);
    assert_int_equal(s, RTD_C(1));
    /* Any angle, even a rail, gives a bounded result and no saturation. */
    const rtd_real_t extreme[] = { MAXV, -MAXV, INT32_MIN, RTD_C(30000.123) };
    for (unsigned k = 0; k < sizeof extreme / sizeof extreme[0]; k++) {
        rtd_sincos(extreme[k], &s, &c);
        assert_near(v(s), sin(v(extreme[k])), 5e-5);
        assert_near(v(c), cos(v(extreme[k])), 5e-5);
    }
    assert_int_equal(rtd_q16_diag_total(), 0);
}

static void test_q16_diag_reset_and_total(void **state)
{
    (void)state;
    (void)rtd_add(MAXV, MAXV);
    (void)rtd_mul(MAXV, MAXV);
    (void)rtd_div(1, 0);
    (void)rtd_sqrt(-5);
    (void)rtd_from_double(NAN);
    const rtd_q16_diag_t d = diag();
    assert_int_equal(d.add, 1);
    assert_int_equal(d.mul, 1);
    assert_int_equal(d.div, 1);
    assert_int_equal(d.sqrt, 1);
    assert_int_equal(d.convert, 1);
    assert_int_equal(rtd_q16_diag_total(), 5);
    rtd_q16_diag_reset();
    assert_int_equal(rtd_q16_diag_total(), 0);
}

/* The shipped tables fit the format and pass the model check; a parameter beyond the range
 * becomes a rail and the check reports it as not finite. */
static void test_q16_models_check_and_range(void **state)
{
    (void)state;
    int bad = 99;
    assert_int_equal(rtd_model_check(&rtd_model_lecture_2link, &bad), RTD_OK);
    assert_int_equal(rtd_model_check(&rtd_model_arm5, &bad), RTD_OK);
    assert_int_equal(bad, -1);
    rtd_link_t links[2];
    memcpy(links, rtd_model_lecture_2link.links, sizeof links);
    links[1].tau_max = RTD_C(50000.0);
    rtd_model_t m = rtd_model_lecture_2link;
    m.links = links;
    assert_int_equal(rtd_model_check(&m, &bad), RTD_E_NOT_FINITE);
    assert_int_equal(bad, 1);
    /* A model with nothing saturating leaves the counters at zero through the algorithms. */
    RTD_WS_DEFINE(ws, 16);
    const rtd_real_t q[5] = { RTD_C(0.3), RTD_C(-0.7), RTD_C(0.05), RTD_C(1.1), RTD_C(-0.4) };
    const rtd_real_t qd[5] = { RTD_C(1), RTD_C(-2), RTD_C(0.3), RTD_C(3), RTD_C(-1) };
    rtd_real_t tau[5], M[25], qdd[5];
    rtd_rnea(&rtd_model_arm5, &ws, q, qd, qd, NULL, RTD_DYN_FRICTION, tau);
    rtd_crba(&rtd_model_arm5, &ws, q, M);
    rtd_fd(&rtd_model_arm5, &ws, q, qd, tau, NULL, RTD_DYN_FRICTION, qdd);
    assert_int_equal(rtd_q16_diag_total(), 0);
    for (int i = 0; i < 5; i++) {
        assert_near(v(qdd[i]), v(qd[i]), 0.02); /* FD(ID(qdd)) = qdd, coarsely in Q16.16 */
    }
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_q16_constants_round_to_nearest_and_saturate, setup),
        cmocka_unit_test_setup(test_q16_from_double_rounds_and_counts, setup),
        cmocka_unit_test_setup(test_q16_add_sub_neg_saturate, setup),
        cmocka_unit_test_setup(test_q16_mul_rounds_once_and_saturates, setup),
        cmocka_unit_test_setup(test_q16_madd_mdiff_fused_and_saturate, setup),
        cmocka_unit_test_setup(test_q16_madd_keeps_intermediate_range, setup),
        cmocka_unit_test_setup(test_q16_div_rounds_and_saturates, setup),
        cmocka_unit_test_setup(test_q16_sqrt_rounds_and_counts_negative, setup),
        cmocka_unit_test_setup(test_q16_sincos_accuracy, setup),
        cmocka_unit_test_setup(test_q16_diag_reset_and_total, setup),
        cmocka_unit_test_setup(test_q16_models_check_and_range, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
