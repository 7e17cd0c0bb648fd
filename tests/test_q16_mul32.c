/*
 * The 32-bit forms of rtd/q16.h (RTD_Q16_MUL32, the forms of targets without a 64-bit multiply:
 * rtd_q16_mul32, _madd32, _mdiff32, _add32, _sub32, _neg32, and rtd_q16_div32, _sqrt32,
 * _sincos32 in src/core/q16.c) against the 64-bit forms they replace: the same result and the
 * same saturation counts for every input. Both forms are compiled on every target, so the host
 * compares them here whichever its rtd_mul uses. Inputs: every pair (mul, add, sub, div) and a
 * quarter of the triples (madd) of a set of edge values (0, +-1, powers of two and their
 * neighbours, square roots of powers of two, the rails, INT32_MIN), then millions of random ones
 * at every scale, ties (a product, sum or quotient with fraction exactly 1/2) near a change of
 * sign, sums at the rails, the magnitudes the dynamics use, every square root argument below
 * 2^20 and arguments at its rounding points, every angle within +-8 rad. Built only for
 * SCALAR=q16 (mk/unit.mk); the products only for Q16.16, the only format they are written for.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd_test.h"

#if !defined(RTD_SCALAR_Q16)
#error "test_q16_mul32 is for the fixed-point build"
#endif

/* splitmix64 from the run's seed: raw 32-bit words, which rtd_test_uniform does not give. */
static uint64_t rng;
static uint32_t next32(void)
{
    uint64_t z = (rng += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return (uint32_t)((z ^ (z >> 31)) >> 32);
}
static int32_t as_s32(const uint32_t u) { return u <= INT32_MAX ? (int32_t)u : -(int32_t)~u - 1; }
/* Any raw value, uniformly over bit lengths 0..32, so every scale of product is as likely. */
static int32_t any_scale(void)
{
    const uint32_t len = next32() % 33u;
    const uint32_t m = len == 32 ? next32() : next32() & ((1u << len) - 1u);
    return as_s32((next32() & 1u) ? 0u - m : m);
}
static int32_t small(const uint32_t bits) { return as_s32(next32() & ((1u << bits) - 1u)) - (int32_t)(1u << (bits - 1)); }

static int32_t edge[400];
static int n_edge;
static void add_edge(const int64_t v)
{
    if (v >= INT32_MIN && v <= INT32_MAX) {
        edge[n_edge++] = (int32_t)v;
        if (v != INT32_MIN) {
            edge[n_edge++] = (int32_t)-v;
        }
    }
}
static void make_edges(void)
{
    n_edge = 0;
    add_edge(0);
    add_edge(INT32_MIN);
    add_edge(RTD_Q_MAX);
    for (int k = 0; k < 31; k++) {
        add_edge((int64_t)1 << k);
        add_edge(((int64_t)1 << k) + 1);
        if (k > 1) {
            add_edge(((int64_t)1 << k) - 1);
        }
    }
    for (int k = 28; k <= 62; k++) { /* a a near 2^k: products at every threshold */
        int64_t s = (int64_t)sqrt((double)((int64_t)1 << k)) + 2;
        while (s * s > ((int64_t)1 << k)) {
            s--;
        }
        add_edge(s);
        add_edge(s + 1);
    }
    add_edge(0x8000);
    add_edge(0x18000);
    add_edge(3 * 0x8000 + 1);
    assert_true(n_edge <= (int)(sizeof edge / sizeof edge[0]));
}

static long failures;
static void report(const char *op, const int32_t *x, const int n, const rtd_real_t want, const rtd_real_t got)
{
    if (failures++ < 10) {
        printf("%s(", op);
        for (int i = 0; i < n; i++) {
            printf("%s%ld", i ? ", " : "", (long)x[i]);
        }
        printf("): 64-bit %ld, 32-bit %ld\n", (long)want, (long)got);
    }
}

#if RTD_Q16_HAVE_MUL32
/* Run the 64-bit form, then the 32-bit one; the results and the counters' increments must agree. */
static void same_counts(const char *op, const int32_t *x, const int n, const rtd_q16_diag_t *d0,
                        const rtd_q16_diag_t *d1, const rtd_q16_diag_t *d2, const rtd_real_t want, const rtd_real_t got)
{
    if (want != got || d1->mul - d0->mul != d2->mul - d1->mul || d1->add != d0->add || d2->add != d1->add ||
        d1->div + d1->sqrt + d1->convert != d0->div + d0->sqrt + d0->convert ||
        d2->div + d2->sqrt + d2->convert != d1->div + d1->sqrt + d1->convert) {
        report(op, x, n, want, got);
    }
}
static void check_mul(const int32_t a, const int32_t b)
{
    rtd_q16_diag_t d0, d1, d2;
    rtd_q16_diag_get(&d0);
    const rtd_real_t want = rtd_q16_mul64(a, b);
    rtd_q16_diag_get(&d1);
    const rtd_real_t got = rtd_q16_mul32(a, b);
    rtd_q16_diag_get(&d2);
    const int32_t x[2] = { a, b };
    same_counts("mul", x, 2, &d0, &d1, &d2, want, got);
}
static void check_madd(const int32_t a, const int32_t b, const int32_t c)
{
    rtd_q16_diag_t d0, d1, d2;
    rtd_q16_diag_get(&d0);
    const rtd_real_t want = rtd_q16_madd64(a, b, c);
    rtd_q16_diag_get(&d1);
    const rtd_real_t got = rtd_q16_madd32(a, b, c);
    rtd_q16_diag_get(&d2);
    const int32_t x[3] = { a, b, c };
    same_counts("madd", x, 3, &d0, &d1, &d2, want, got);
}
static void check_mdiff(const int32_t a, const int32_t b, const int32_t c, const int32_t d)
{
    rtd_q16_diag_t d0, d1, d2;
    rtd_q16_diag_get(&d0);
    const rtd_real_t want = rtd_q16_mdiff64(a, b, c, d);
    rtd_q16_diag_get(&d1);
    const rtd_real_t got = rtd_q16_mdiff32(a, b, c, d);
    rtd_q16_diag_get(&d2);
    const int32_t x[4] = { a, b, c, d };
    same_counts("mdiff", x, 4, &d0, &d1, &d2, want, got);
}
#endif

/* add, sub and neg: the 32-bit forms (those of the M0) against the 64-bit ones. */
static void check_add_sub(const int32_t a, const int32_t b)
{
    rtd_q16_diag_t d0, d1, d2;
    const int32_t x[2] = { a, b };
    rtd_q16_diag_get(&d0);
    rtd_real_t want = rtd_q16_add64(a, b);
    rtd_q16_diag_get(&d1);
    rtd_real_t got = rtd_q16_add32(a, b);
    rtd_q16_diag_get(&d2);
    if (want != got || d1.add - d0.add != d2.add - d1.add || d1.mul != d0.mul || d2.mul != d1.mul) {
        report("add", x, 2, want, got);
    }
    rtd_q16_diag_get(&d0);
    want = rtd_q16_sub64(a, b);
    rtd_q16_diag_get(&d1);
    got = rtd_q16_sub32(a, b);
    rtd_q16_diag_get(&d2);
    if (want != got || d1.add - d0.add != d2.add - d1.add || d1.mul != d0.mul || d2.mul != d1.mul) {
        report("sub", x, 2, want, got);
    }
    rtd_q16_diag_get(&d0);
    want = rtd_q16_sat(-(int64_t)a, RTD_Q16_ADD);
    rtd_q16_diag_get(&d1);
    got = rtd_q16_neg32(a);
    rtd_q16_diag_get(&d2);
    if (want != got || d1.add - d0.add != d2.add - d1.add) {
        report("neg", x, 1, want, got);
    }
}

static void check_div(const int32_t a, const int32_t b)
{
    rtd_q16_diag_t d0, d1, d2;
    rtd_q16_diag_get(&d0);
    const rtd_real_t want = rtd_q16_div64(a, b);
    rtd_q16_diag_get(&d1);
    const rtd_real_t got = rtd_q16_div32(a, b);
    rtd_q16_diag_get(&d2);
    const int32_t x[2] = { a, b };
    if (want != got || d1.div - d0.div != d2.div - d1.div || d1.mul + d1.add + d1.sqrt != d0.mul + d0.add + d0.sqrt ||
        d2.mul + d2.add + d2.sqrt != d1.mul + d1.add + d1.sqrt) {
        report("div", x, 2, want, got);
    }
}
static void check_sqrt(const int32_t a)
{
    rtd_q16_diag_t d0, d1, d2;
    rtd_q16_diag_get(&d0);
    const rtd_real_t want = rtd_q16_sqrt64(a);
    rtd_q16_diag_get(&d1);
    const rtd_real_t got = rtd_q16_sqrt32(a);
    rtd_q16_diag_get(&d2);
    if (want != got || d1.sqrt - d0.sqrt != d2.sqrt - d1.sqrt) {
        report("sqrt", &a, 1, want, got);
    }
}

#if RTD_Q16_HAVE_MUL32
static void check_all(const int32_t a, const int32_t b, const int32_t c, const int32_t d)
{
    check_mul(a, b);
    check_madd(a, b, c);
    check_mdiff(a, b, c, d);
}

#endif

static int setup(void **state)
{
    (void)state;
    rtd_q16_diag_reset();
    failures = 0;
    make_edges();
    return 0;
}

#if RTD_Q16_HAVE_MUL32
static void test_q16_mul32_known_values(void **state)
{
    (void)state;
    /* The cases of tests/test_q16.c, through the 32-bit forms. */
    assert_int_equal(rtd_q16_mul32(3, 0x8000), 2);
    assert_int_equal(rtd_q16_mul32(-3, 0x8000), -2);
    assert_int_equal(rtd_q16_mul32(RTD_C(-2.5), RTD_C(4)), RTD_C(-10));
    assert_int_equal(rtd_q16_mul32(RTD_C(300), RTD_C(300)), RTD_Q_MAX);
    assert_int_equal(rtd_q16_mul32(INT32_MIN, INT32_MIN), RTD_Q_MAX);
    assert_int_equal(rtd_q16_madd32(1, 0x8000, 0), 1);
    assert_int_equal(rtd_q16_madd32(1, 0x8000, -1), -1); /* 0.5 - 1 = -0.5: away from zero */
    assert_int_equal(rtd_q16_madd32(-1, 0x8000, 1), 1);  /* -0.5 + 1 = 0.5 */
    assert_int_equal(rtd_q16_madd32(RTD_C(200), RTD_C(200), RTD_C(-20000)), RTD_C(20000));
    assert_int_equal(rtd_q16_madd32(RTD_C(-100), RTD_C(100), RTD_C(-30000)), -RTD_Q_MAX);
    assert_int_equal(rtd_q16_mdiff32(1, 0x8000, -1, 0x8000), 1);
    assert_int_equal(rtd_q16_mdiff32(1, 0x8000, 0, 0), 1);
    assert_int_equal(rtd_q16_mdiff32(0, 0, 1, 0x8000), -1);
    assert_int_equal(rtd_q16_mdiff32(RTD_C(300), RTD_C(300), RTD_C(250), RTD_C(250)), RTD_C(27500));
    assert_int_equal(rtd_q16_mdiff32(INT32_MIN, INT32_MIN, INT32_MIN, RTD_Q_MAX), RTD_Q_MAX);
    rtd_q16_diag_t d;
    rtd_q16_diag_get(&d);
    assert_int_equal(d.mul, 4);
}

static void test_q16_mul32_edge_values(void **state)
{
    (void)state;
    for (int i = 0; i < n_edge; i++) {
        for (int j = 0; j < n_edge; j++) {
            check_mul(edge[i], edge[j]);
            for (int k = 0; k < n_edge; k += 4) { /* a quarter of the triples: 9 million */
                check_madd(edge[i], edge[j], edge[k]);
            }
        }
    }
    for (long t = 0; t < 2000000; t++) {
        check_mdiff(edge[next32() % (uint32_t)n_edge], edge[next32() % (uint32_t)n_edge],
                    edge[next32() % (uint32_t)n_edge], edge[next32() % (uint32_t)n_edge]);
    }
    printf("%d edge values\n", n_edge);
    assert_int_equal(failures, 0);
}

static void test_q16_mul32_random(void **state)
{
    (void)state;
    for (long t = 0; t < 1000000; t++) { /* raw words: mostly saturating products */
        check_all(as_s32(next32()), as_s32(next32()), as_s32(next32()), as_s32(next32()));
    }
    for (long t = 0; t < 3000000; t++) { /* every scale */
        check_all(any_scale(), any_scale(), any_scale(), any_scale());
    }
    for (long t = 0; t < 1000000; t++) { /* the dynamics' range, |x| < 2048 */
        check_all(small(28), small(28), small(28), small(28));
    }
    assert_int_equal(failures, 0);
}

static void test_q16_mul32_ties(void **state)
{
    (void)state;
    long ties = 0;
    for (long t = 0; t < 2000000; t++) {
        /* a b = odd 2^15 mod 2^16: a = odd 2^j, b = odd 2^(15-j), each below 2^31, any scale */
        const uint32_t j = next32() % 16u;
        const uint32_t oa = ((next32() >> 1) >> (j + next32() % (31u - j))) | 1u;
        const uint32_t ob = ((next32() >> 1) >> (15u - j + next32() % (16u + j))) | 1u;
        const int32_t a = (int32_t)(oa << j), b = (int32_t)(ob << (15u - j));
        const int32_t sa = (next32() & 1u) ? -a : a, sb = (next32() & 1u) ? -b : b;
        const int64_t p = (int64_t)sa * sb;
        const int64_t q = p >= 0 ? (p + 0x8000) / 0x10000 : -((-p + 0x8000) / 0x10000);
        for (int64_t delta = -2; delta <= 2; delta++) { /* c near -round(a b): the sum changes sign */
            const int64_t c = -q + delta;
            if (c > INT32_MIN && c <= INT32_MAX) {
                check_madd(sa, sb, (int32_t)c);
            }
        }
        check_mul(sa, sb);
        /* mdiff: c d = a b - (odd small) 2^15, so the difference is a tie near zero */
        /* mdiff: c d = a b - e 2^15 (e odd, small), so the difference is a tie near zero; a b is
         * an odd multiple of 2^15, so c d is a multiple of 2^16 and c = +-2^k, k <= 16, divides it */
        const int32_t e = small(3) | 1;
        const int64_t cd = p - (int64_t)e * 0x8000;
        const int32_t c = (int32_t)(1u << (next32() % 17u)) * ((next32() & 1u) ? 1 : -1);
        if (cd / c >= -RTD_Q_MAX && cd / c <= RTD_Q_MAX) {
            check_mdiff(sa, sb, c, (int32_t)(cd / c));
            check_mdiff(c, (int32_t)(cd / c), sa, sb);
            ties++;
        }
    }
    for (long t = 0; t < 2000000; t++) { /* small operands: ties are frequent */
        check_all(small(10), small(10), small(12), small(10));
    }
    printf("%ld mdiff ties\n", ties);
    assert_true(ties > 500000);
    assert_int_equal(failures, 0);
}

#endif

static void test_q16_add32_same_as_add64(void **state)
{
    (void)state;
    assert_int_equal(rtd_q16_add32(RTD_Q_MAX, 1), RTD_Q_MAX);
    assert_int_equal(rtd_q16_add32(-RTD_Q_MAX, -1), -RTD_Q_MAX); /* INT32_MIN is never produced */
    assert_int_equal(rtd_q16_sub32(0, INT32_MIN), RTD_Q_MAX);
    assert_int_equal(rtd_q16_neg32(INT32_MIN), RTD_Q_MAX);
    rtd_q16_diag_t d;
    rtd_q16_diag_get(&d);
    assert_int_equal(d.add, 4);
    for (int i = 0; i < n_edge; i++) {
        for (int j = 0; j < n_edge; j++) {
            check_add_sub(edge[i], edge[j]);
            check_add_sub(as_s32((uint32_t)edge[i] + ((uint32_t)edge[j] & 3u) - 1u), edge[j]); /* and neighbours */
        }
    }
    for (long t = 0; t < 2000000; t++) {
        check_add_sub(as_s32(next32()), as_s32(next32()));
        check_add_sub(any_scale(), any_scale());
        const int32_t a = as_s32(next32()); /* sums at the rails */
        check_add_sub(a, as_s32((uint32_t)(a < 0 ? INT32_MIN - a : RTD_Q_MAX - a) + (uint32_t)small(3)));
    }
    assert_int_equal(failures, 0);
}

static void test_q16_div32_same_as_div64(void **state)
{
    (void)state;
    assert_int_equal(rtd_q16_div32(RTD_C(1), RTD_C(3)), RTD_C(1.0 / 3.0));
    assert_int_equal(rtd_q16_div32(RTD_C(-1), RTD_C(3)), RTD_C(-1.0 / 3.0));
    assert_int_equal(rtd_q16_div32(RTD_C(1), 0), RTD_Q_MAX);
    assert_int_equal(rtd_q16_div32(0, 0), 0);
    assert_int_equal(rtd_q16_div32(1 << 30, RTD_C(0.5)), RTD_Q_MAX); /* 2^31: just beyond */
    for (int i = 0; i < n_edge; i++) {
        for (int j = 0; j < n_edge; j++) {
            check_div(edge[i], edge[j]);
        }
    }
    for (long t = 0; t < 2000000; t++) {
        check_div(any_scale(), any_scale());
    }
    for (long t = 0; t < 1000000; t++) {
        /* ties: a = (2 q + 1) m, b = m 2^(F+1), so a 2^F / b = q + 1/2 */
        const int64_t m = (int64_t)(next32() % ((1u << (30 - RTD_Q_FRAC)) - 1u)) + 1, h = next32() % 65536u;
        if ((2 * h + 1) * m <= RTD_Q_MAX) {
            const int32_t a = (int32_t)((2 * h + 1) * m), b = (int32_t)(m << (RTD_Q_FRAC + 1));
            check_div(a, b);
            check_div(-a, b);
            check_div(a, -b);
        }
        const int64_t q = next32() >> (next32() % 32u), b = any_scale(), a = q * b / RTD_Q_ONE; /* quotients at the rails */
        if (a >= INT32_MIN && a <= INT32_MAX) {
            check_div((int32_t)a, (int32_t)b);
        }
    }
    assert_int_equal(failures, 0);
}

static void check_sincos(const int32_t a)
{
    rtd_real_t s1, c1, s2, c2;
    rtd_q16_sincos64(a, &s1, &c1);
    rtd_q16_sincos32(a, &s2, &c2);
    if (s1 != s2) {
        report("sin", &a, 1, s1, s2);
    }
    if (c1 != c2) {
        report("cos", &a, 1, c1, c2);
    }
}

static void test_q16_sincos32_same_as_sincos64(void **state)
{
    (void)state;
    for (int i = 0; i < n_edge; i++) {
        check_sincos(edge[i]);
    }
    for (int32_t a = -(1 << 19); a < (1 << 19); a++) { /* every angle within +-8 rad */
        check_sincos(a);
    }
    for (long t = 0; t < 2000000; t++) {
        check_sincos(as_s32(next32()));
        check_sincos(any_scale());
    }
    assert_int_equal(failures, 0);
}

static void test_q16_sqrt32_same_as_sqrt64(void **state)
{
    (void)state;
    assert_int_equal(rtd_q16_sqrt32(RTD_C(4)), RTD_C(2));
    assert_int_equal(rtd_q16_sqrt32(RTD_C(-1)), 0);
    for (int i = 0; i < n_edge; i++) {
        check_sqrt(edge[i]);
    }
    for (int32_t a = 0; a < (1 << 20); a++) {
        check_sqrt(a);
    }
    for (long t = 0; t < 2000000; t++) {
        check_sqrt(any_scale());
        /* around the rounding points: a 2^F = r^2 + r (+-1) and r^2 (+-1) */
        const uint32_t r = next32() % 46341u * 256u + next32() % 256u;
        const int64_t m = (int64_t)r * r + (next32() & 1u ? (int64_t)r : 0);
        for (int64_t k = -1; k <= 1; k++) {
            const int64_t a = (m + k * RTD_Q_ONE) / RTD_Q_ONE;
            if (a >= 0 && a <= RTD_Q_MAX) {
                check_sqrt((int32_t)a);
            }
        }
    }
    assert_int_equal(failures, 0);
}

int main(void)
{
    rng = rtd_test_seed();
    const struct CMUnitTest tests[] = {
#if RTD_Q16_HAVE_MUL32 /* the 32-bit products exist for Q16.16 only */
        cmocka_unit_test_setup(test_q16_mul32_known_values, setup),
        cmocka_unit_test_setup(test_q16_mul32_edge_values, setup),
        cmocka_unit_test_setup(test_q16_mul32_random, setup),
        cmocka_unit_test_setup(test_q16_mul32_ties, setup),
#endif
        cmocka_unit_test_setup(test_q16_add32_same_as_add64, setup),
        cmocka_unit_test_setup(test_q16_div32_same_as_div64, setup),
        cmocka_unit_test_setup(test_q16_sqrt32_same_as_sqrt64, setup),
        cmocka_unit_test_setup(test_q16_sincos32_same_as_sincos64, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

