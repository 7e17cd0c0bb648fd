/*
 * rtd/q16.h - the fixed-point scalar of the core (RTD_SCALAR_Q16), included by rtd/real.h.
 *
 * Format: a real x is the int32 value round(x 2^F), F = RTD_Q_FRAC fractional bits, 16 by
 * default (Q16.16, CMSIS-style name "q16"): resolution 2^-16 = 1.53e-5, range +-32767.99998.
 * `-DRTD_Q_FRAC=20` gives Q12.20 (9.5e-7, +-2048) from the same source; `make accuracy` measures
 * both (see README, "Fixed point").
 *
 * The range is symmetric: every operation returns a value in [-RTD_Q_MAX, +RTD_Q_MAX] with
 * RTD_Q_MAX = INT32_MAX, so negation never overflows. The two rails are the "saturated" values:
 * an operation whose exact result lies outside the range returns the rail of its sign and
 * increments a diagnostics counter (rtd_q16_diag_get); it never wraps. rtd_isfinite() is false
 * on a rail, so a saturated result, or a model parameter too large for the format, is caught by
 * the same checks that catch an infinity in floating point (rtd_model_check: RTD_E_NOT_FINITE).
 * INT32_MIN is never produced; given as an operand, it is treated as the number it is.
 *
 * Rounding: every operation computes its exact result in 64 bits (products of two int32 need
 * 62 bits) and rounds once to the nearest representable value, ties away from zero (symmetric:
 * f(-x) = -f(x)). Rounding is done on magnitudes: no right shift of a negative value (which
 * C leaves implementation-defined) and no left shift of a negative value (undefined). On a
 * target without a 64-bit multiply (Cortex-M0) the products, the division and the square root
 * are computed in 32-bit pieces instead (RTD_Q16_MUL32, below), with the same results bit for
 * bit.
 *
 * Scaling and overflow of each operation (a, b, c, d in the format, E the exact result):
 *   rtd_add, rtd_sub   E = a +- b, exact; saturates when |E| > max            (counter: add)
 *   rtd_neg            E = -a, exact; saturates only for INT32_MIN             (counter: add)
 *   rtd_mul            E = a b 2^-F, 64-bit product, one rounding              (counter: mul)
 *   rtd_madd(a, b, c)  E = a b + c: fused, both terms in 64 bits, one rounding (counter: mul)
 *   rtd_mdiff          E = a b - c d: fused, one rounding                      (counter: mul)
 *   rtd_div            E = a 2^F / b, 64-bit dividend, one rounding; b = 0 gives the rail of
 *                      a's sign (0 for a = 0) and counts                       (counter: div)
 *   rtd_sqrt           E = sqrt(a 2^F), exact integer square root rounded to nearest; never
 *                      overflows; a < 0 gives 0 and counts                     (counter: sqrt)
 *   rtd_sincos         sin and cos of the angle a 2^-F rad, any a (a quarter-wave table of 512
 *                      intervals with linear interpolation in Q1.30, the angle reduced modulo
 *                      2 pi in 32-bit turns); error at most 0.6 LSB of the result for
 *                      |a| <= 1000 rad (tests/test_q16.c measures it); never saturates
 *   rtd_lt, rtd_le     exact integer comparisons
 *   rtd_isfinite       false on the rails (and INT32_MIN), true elsewhere
 *   rtd_from_double    round to nearest; outside the range or NaN gives the rail (0 for NaN)
 *                      and counts                                          (counter: convert)
 *                      (uses double arithmetic: for hosts and tests, never called by the core)
 *   rtd_to_double      exact
 *   RTD_C(x), RTD_K(x) the same rounding and saturation as rtd_from_double, folded at compile
 *                      time (x must be a constant expression); they never count
 *
 * Diagnostics: the counters are the only state of the scalar layer, one set per program (a
 * per-call context would have to be threaded through every operation of the core and change
 * every signature). They are written only on saturation, never on the normal path. Concurrent
 * callers may lose increments of one another (plain read-modify-write), but a counter that saw
 * a saturation never reads 0 until it is reset. Read them with rtd_q16_diag_get and clear them
 * with rtd_q16_diag_reset, e.g. once per control cycle from the supervisor.
 *
 * Memory: the counters (20 bytes) and a 2 KB sine table in read-only data. No heap.
 */
#ifndef RTD_Q16_H
#define RTD_Q16_H

#include <stdint.h>

#ifndef RTD_Q_FRAC
#define RTD_Q_FRAC 16
#endif
#if RTD_Q_FRAC < 14 || RTD_Q_FRAC > 24
#error "RTD_Q_FRAC must be between 14 and 24"
#endif

typedef int32_t rtd_real_t;
#if RTD_Q_FRAC == 16
#define RTD_SCALAR_NAME "q16"
#else
#define RTD_SCALAR_NAME "q" RTD_Q_STR_(RTD_Q_FRAC)
#endif
#define RTD_Q_STR_(x) RTD_Q_STR2_(x)
#define RTD_Q_STR2_(x) #x

#define RTD_Q_MAX INT32_MAX
#define RTD_Q_ONE ((int64_t)1 << RTD_Q_FRAC)
#define RTD_Q_SCALE ((double)(1L << RTD_Q_FRAC))
/* One LSB, in double (compile-time constant). */
#define RTD_REAL_EPS (1.0 / RTD_Q_SCALE)

/* Compile-time conversion: round to nearest (ties away from zero), saturate to the rails. */
#define RTD_Q_CONST_(x)                                                                        \
    ((x) * RTD_Q_SCALE >= 2147483646.5    ? (int32_t)2147483647                                \
     : (x) * RTD_Q_SCALE <= -2147483646.5 ? (int32_t)-2147483647                               \
                                          : (int32_t)((x) * RTD_Q_SCALE + ((x) < 0 ? -0.5 : 0.5)))
#define RTD_C(x) RTD_Q_CONST_(x)
#define RTD_K(x) RTD_Q_CONST_(x)

typedef struct {
    uint32_t add;     /* add, sub, neg */
    uint32_t mul;     /* mul, madd, mdiff */
    uint32_t div;     /* quotient out of range, or division by zero */
    uint32_t sqrt;    /* square root of a negative number */
    uint32_t convert; /* rtd_from_double out of range or NaN */
} rtd_q16_diag_t;

enum { RTD_Q16_ADD, RTD_Q16_MUL, RTD_Q16_DIV, RTD_Q16_SQRT, RTD_Q16_CONVERT };

/* Copy the counters into *out. Any thread (see the note on concurrency above). */
void rtd_q16_diag_get(rtd_q16_diag_t *out);
/* Clear the counters. */
void rtd_q16_diag_reset(void);
/* Sum of all counters: 0 when nothing has saturated since the last reset. */
uint32_t rtd_q16_diag_total(void);

/*
 * RTD_Q16_MUL32: 1 selects the forms of the operations written in 32-bit arithmetic, for targets
 * without a 32x32->64 multiply (ARMv6-M: Cortex-M0/M0+/M1, and Thumb-1 code in general, where
 * gcc makes each 64-bit product a call of __aeabi_lmul and each 64-bit division one of
 * __aeabi_uldivmod); 0 the 64-bit forms, the reference, which the M4F (SMULL) and a 64-bit host
 * do in a few instructions. Unset, it is 1 on those targets and 0 elsewhere. Both give the same
 * results bit for bit; both are compiled everywhere, so the host tests compare them
 * (tests/test_q16_mul32.c).
 */
#if !defined(RTD_Q16_MUL32)
#if defined(__ARM_ARCH_6M__) || (defined(__thumb__) && !defined(__thumb2__))
#define RTD_Q16_MUL32 1
#else
#define RTD_Q16_MUL32 0
#endif
#endif

#if defined(__GNUC__)
/* Helpers that are a part of one operation, which gcc -Os would otherwise call. */
#define RTD_Q16_INLINE_ static inline __attribute__((always_inline))
#define RTD_Q16_COLD_ __attribute__((cold))
#else
#define RTD_Q16_INLINE_ static inline
#define RTD_Q16_COLD_
#endif

/* The slow paths, out of line (src/core/q16.c). Division, square root, sine and cosine in both
 * forms. */
#if defined(__GNUC__)
__attribute__((cold))
#endif
void rtd_q16_saturated(int kind);
rtd_real_t rtd_q16_div64(rtd_real_t a, rtd_real_t b);
rtd_real_t rtd_q16_div32(rtd_real_t a, rtd_real_t b);
rtd_real_t rtd_q16_sqrt64(rtd_real_t a);
rtd_real_t rtd_q16_sqrt32(rtd_real_t a);
void rtd_q16_sincos64(rtd_real_t a, rtd_real_t *s, rtd_real_t *c);
void rtd_q16_sincos32(rtd_real_t a, rtd_real_t *s, rtd_real_t *c);

static inline rtd_real_t rtd_q16_sat(const int64_t v, const int kind)
{
    if (v > RTD_Q_MAX) {
        rtd_q16_saturated(kind);
        return RTD_Q_MAX;
    }
    if (v < -(int64_t)RTD_Q_MAX) {
        rtd_q16_saturated(kind);
        return -RTD_Q_MAX;
    }
    return (rtd_real_t)v;
}

/* p 2^-F rounded to nearest, ties away from zero, computed on the magnitude. |p| < 2^63. */
static inline int64_t rtd_q16_round(const int64_t p)
{
    const uint64_t m = p < 0 ? (uint64_t)0 - (uint64_t)p : (uint64_t)p;
    const int64_t r = (int64_t)((m + ((uint64_t)1 << (RTD_Q_FRAC - 1))) >> RTD_Q_FRAC);
    return p < 0 ? -r : r;
}

RTD_Q16_INLINE_ rtd_real_t rtd_q16_add64(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_sat((int64_t)a + b, RTD_Q16_ADD); }
RTD_Q16_INLINE_ rtd_real_t rtd_q16_sub64(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_sat((int64_t)a - b, RTD_Q16_ADD); }

/* x as int32 (two's complement), without the implementation-defined conversion of a value
 * above INT32_MAX; compiles to nothing. */
static inline int32_t rtd_q16_s32(const uint32_t x) { return x <= (uint32_t)INT32_MAX ? (int32_t)x : -(int32_t)~x - 1; }

/*
 * The same sums in 32 bits (RTD_Q16_MUL32): on the M0 the 64-bit sum and its two compares with
 * the rails cost twice the instructions of a 32-bit range test. a + b is inside the range, and
 * so exact, when a lies in [-2^30 + 1, 2^30] and b in [-2^30, 2^30 - 1] (a - b: both in the
 * first); anything else goes to the 64-bit form (rtd_q16_*_wide in src/core/q16.c), which
 * saturates and counts.
 */
rtd_real_t rtd_q16_add_wide(rtd_real_t a, rtd_real_t b);
rtd_real_t rtd_q16_sub_wide(rtd_real_t a, rtd_real_t b);
static inline rtd_real_t rtd_q16_add32(const rtd_real_t a, const rtd_real_t b)
{
    if (((((uint32_t)a + 0x3FFFFFFFu) | ((uint32_t)b + 0x40000000u)) >> 31) != 0) {
        return rtd_q16_add_wide(a, b);
    }
    return rtd_q16_s32((uint32_t)a + (uint32_t)b);
}
static inline rtd_real_t rtd_q16_sub32(const rtd_real_t a, const rtd_real_t b)
{
    if (((((uint32_t)a + 0x3FFFFFFFu) | ((uint32_t)b + 0x3FFFFFFFu)) >> 31) != 0) {
        return rtd_q16_sub_wide(a, b);
    }
    return rtd_q16_s32((uint32_t)a - (uint32_t)b);
}
static inline rtd_real_t rtd_q16_neg32(const rtd_real_t a) { return a == INT32_MIN ? rtd_q16_sub_wide(0, a) : -a; }

#if RTD_Q16_MUL32
static inline rtd_real_t rtd_add(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_add32(a, b); }
static inline rtd_real_t rtd_sub(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_sub32(a, b); }
static inline rtd_real_t rtd_neg(const rtd_real_t a) { return rtd_q16_neg32(a); }
#else
static inline rtd_real_t rtd_add(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_add64(a, b); }
static inline rtd_real_t rtd_sub(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_sub64(a, b); }
static inline rtd_real_t rtd_neg(const rtd_real_t a) { return rtd_q16_sat(-(int64_t)a, RTD_Q16_ADD); }
#endif
#if RTD_Q16_MUL32
static inline rtd_real_t rtd_div(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_div32(a, b); }
static inline rtd_real_t rtd_sqrt(const rtd_real_t a) { return rtd_q16_sqrt32(a); }
static inline void rtd_sincos(const rtd_real_t a, rtd_real_t *s, rtd_real_t *c) { rtd_q16_sincos32(a, s, c); }
#else
static inline rtd_real_t rtd_div(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_div64(a, b); }
static inline rtd_real_t rtd_sqrt(const rtd_real_t a) { return rtd_q16_sqrt64(a); }
static inline void rtd_sincos(const rtd_real_t a, rtd_real_t *s, rtd_real_t *c) { rtd_q16_sincos64(a, s, c); }
#endif
/* -a when neg is 1, a when it is 0. */
static inline rtd_real_t rtd_neg_if(const rtd_real_t a, const unsigned neg) { return neg & 1u ? rtd_neg(a) : a; }
static inline int rtd_lt(const rtd_real_t a, const rtd_real_t b) { return a < b; }
static inline int rtd_le(const rtd_real_t a, const rtd_real_t b) { return a <= b; }
static inline int rtd_isfinite(const rtd_real_t a) { return a > -RTD_Q_MAX && a < RTD_Q_MAX; }

/*
 * The products: rtd_mul, and the fused forms used by rtd/real.h in place of its generic madd /
 * mdiff. The definition is the 64-bit form below (the reference): |a b| <= 2^62 and
 * |c 2^F| <= 2^55, so neither sum can overflow 64 bits. The 64-bit forms (and add64, sub64)
 * are always inlined, so that rtd_mul and the others are, to gcc's inliner, the functions
 * they were before the 32-bit forms came (the M4F's code stays the same).
 */
#define RTD_REAL_HAS_FUSED 1
RTD_Q16_INLINE_ rtd_real_t rtd_q16_mul64(const rtd_real_t a, const rtd_real_t b)
{
    return rtd_q16_sat(rtd_q16_round((int64_t)a * b), RTD_Q16_MUL);
}
RTD_Q16_INLINE_ rtd_real_t rtd_q16_madd64(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c)
{
    return rtd_q16_sat(rtd_q16_round((int64_t)a * b + (int64_t)c * RTD_Q_ONE), RTD_Q16_MUL);
}
RTD_Q16_INLINE_ rtd_real_t rtd_q16_mdiff64(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c, const rtd_real_t d)
{
    return rtd_q16_sat(rtd_q16_round((int64_t)a * b - (int64_t)c * d), RTD_Q16_MUL);
}

/*
 * The same products in 32-bit arithmetic, for targets without a 32x32->64 multiply: on ARMv6-M
 * (Cortex-M0/M0+/M1) and in Thumb-1 code generally, MULS keeps only the low 32 bits, so gcc
 * turns each int64 product into a call of __aeabi_lmul (a 64x64 multiply, about 45
 * instructions) and the rounding and saturation into 64-bit shifts and compares; the products
 * were two thirds of the M0's instructions per RNEA. Used when RTD_Q16_MUL32 (above) is 1.
 * Written for Q16.16 only: other RTD_Q_FRAC keep the 64-bit forms everywhere.
 *
 * Each returns exactly what its 64-bit form returns, for every input (tests/test_q16_mul32.c
 * compares them): the exact product comes from four 16x16 multiplies, and a fast path handles
 * results that are clearly inside the range (below 2^30 or so in magnitude, 16384 in Q16.16;
 * the dynamics stay far below); anything else, every saturation included, goes to the 64-bit
 * form out of line (rtd_q16_*_wide, src/core/q16.c), so the counters see the same events.
 * Rounding on the fast path is that of the 64-bit form: nearest, ties away from zero, taken on
 * the magnitude of the exact result.
 */

#if RTD_Q_FRAC == 16
#define RTD_Q16_HAVE_MUL32 1

/* The 64-bit forms, out of line: the slow paths of the 32-bit ones. */
RTD_Q16_COLD_ rtd_real_t rtd_q16_mul_wide(rtd_real_t a, rtd_real_t b);
RTD_Q16_COLD_ rtd_real_t rtd_q16_madd_wide(rtd_real_t a, rtd_real_t b, rtd_real_t c);
RTD_Q16_COLD_ rtd_real_t rtd_q16_mdiff_wide(rtd_real_t a, rtd_real_t b, rtd_real_t c, rtd_real_t d);

/* floor(a 2^-16), without shifting a negative value (gcc makes it one arithmetic shift). */
RTD_Q16_INLINE_ int32_t rtd_q16_hi16(const int32_t a) { return (a - (int32_t)((uint32_t)a & 0xFFFFu)) / 65536; }

/*
 * a b + bias from 16-bit halves, a = ah 2^16 + al with ah = floor(a 2^-16) signed and
 * 0 <= al < 2^16 (the same for b): a b = hh 2^32 + (x + y) 2^16 + ll with hh = ah bh,
 * x = ah bl, y = al bh (each of magnitude below 2^31, so no product overflows) and
 * ll = al bl (unsigned, below 2^32 even with a bias up to 2^17 added). Returns
 * V = floor((a b + bias) 2^-16) modulo 2^32, which is V itself when V is small, and
 * *low = (ll + bias) mod 2^16, the bits below. Adds hh + floor(x 2^-16) + floor(y 2^-16) to
 * *est (modulo 2^32): that is V 2^-16 less a part in [0, 3), so a small estimate proves a
 * small V, whatever the sizes of a and b.
 */
RTD_Q16_INLINE_ uint32_t rtd_q16_prod(const int32_t a, const int32_t b, const uint32_t bias, uint32_t *est, uint32_t *low)
{
    const int32_t ah = rtd_q16_hi16(a), bh = rtd_q16_hi16(b);
    const uint32_t al = (uint32_t)a & 0xFFFFu, bl = (uint32_t)b & 0xFFFFu;
    const int32_t hh = ah * bh, x = ah * (int32_t)bl, y = (int32_t)al * bh;
    const uint32_t ll = al * bl + bias;
    *est += (uint32_t)hh + (uint32_t)rtd_q16_hi16(x) + (uint32_t)rtd_q16_hi16(y);
    *low = ll & 0xFFFFu;
    return ((uint32_t)hh << 16) + (uint32_t)x + (uint32_t)y + (ll >> 16);
}

/*
 * The fast paths take a V whose estimate lies in [-2^13, 2^13) (2^16 units), so |V| < 2^29 +
 * 2^18; the result is one such V or, for mdiff, the difference of two: below 2^31 - 1 in
 * magnitude, so nothing saturates and V modulo 2^32 is V. V = floor(E + 1/2) for the exact
 * result E is the rounding, ties away from zero, except at a tie (fraction of E exactly 1/2,
 * the bits below V zero) with E < 0, i.e. V <= 0: there it is V - 1.
 */
RTD_Q16_INLINE_ int rtd_q16_small(const uint32_t est)
{
    const int32_t e = rtd_q16_s32(est);
    return ((uint32_t)(e < 0 ? ~e : e) >> 13) == 0;
}
RTD_Q16_INLINE_ rtd_real_t rtd_q16_tie(const uint32_t v, const uint32_t low)
{
    const int32_t s = rtd_q16_s32(v);
    return low == 0 && s <= 0 ? s - 1 : s;
}

/* round(a b 2^-16) */
static inline rtd_real_t rtd_q16_mul32(const rtd_real_t a, const rtd_real_t b)
{
    uint32_t est = 0, low;
    const uint32_t v = rtd_q16_prod(a, b, 0x8000u, &est, &low);
    const rtd_real_t r = rtd_q16_tie(v, low);
    if (!rtd_q16_small(est)) {
        return rtd_q16_mul_wide(a, b);
    }
    return r;
}

/* round(a b 2^-16 + c): c is a whole number of units, so it adds to V and to the estimate. */
static inline rtd_real_t rtd_q16_madd32(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c)
{
    uint32_t est = (uint32_t)rtd_q16_hi16(c), low;
    const uint32_t v = rtd_q16_prod(a, b, 0x8000u, &est, &low) + (uint32_t)c;
    if (!rtd_q16_small(est)) {
        return rtd_q16_madd_wide(a, b, c);
    }
    return rtd_q16_tie(v, low);
}

/* The slow path of rtd_q16_mdiff32 once c d is known exactly: round((a b - (v 2^16 + f)) 2^-16). */
RTD_Q16_COLD_ rtd_real_t rtd_q16_mdiff_wide2(rtd_real_t a, rtd_real_t b, uint32_t v, uint32_t f);

/*
 * round((a b - c d) 2^-16): c d first, truncated, as V2 2^16 + f2 (checked small, so exact:
 * then c and d are no longer needed, which spares the M0's eight registers); then a b with the
 * bias 2^15 + 2^16 - f2, so that V = floor((a b + bias) 2^-16) - V2 - 1 and the bits below are
 * those of a b - c d + 2^15. Each product is checked on its own, so a difference of two large
 * products that cancel takes the slow path.
 */
static inline rtd_real_t rtd_q16_mdiff32(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c, const rtd_real_t d)
{
    uint32_t e2 = 0, f2, low;
    const uint32_t v2 = rtd_q16_prod(c, d, 0, &e2, &f2);
    if (!rtd_q16_small(e2)) {
        return rtd_q16_mdiff_wide(a, b, c, d);
    }
    uint32_t est = 0;
    const uint32_t v = rtd_q16_prod(a, b, 0x18000u - f2, &est, &low) - v2 - 1u;
    if (!rtd_q16_small(est)) {
        return rtd_q16_mdiff_wide2(a, b, v2, f2);
    }
    return rtd_q16_tie(v, low);
}
#else
#define RTD_Q16_HAVE_MUL32 0
#endif

#if RTD_Q16_MUL32 && RTD_Q16_HAVE_MUL32
static inline rtd_real_t rtd_mul(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_mul32(a, b); }
static inline rtd_real_t rtd_madd(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c) { return rtd_q16_madd32(a, b, c); }
static inline rtd_real_t rtd_mdiff(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c, const rtd_real_t d)
{
    return rtd_q16_mdiff32(a, b, c, d);
}
#else
static inline rtd_real_t rtd_mul(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_mul64(a, b); }
static inline rtd_real_t rtd_madd(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c) { return rtd_q16_madd64(a, b, c); }
static inline rtd_real_t rtd_mdiff(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c, const rtd_real_t d)
{
    return rtd_q16_mdiff64(a, b, c, d);
}
#endif

static inline rtd_real_t rtd_from_double(const double x)
{
    if (!(x == x)) {
        rtd_q16_saturated(RTD_Q16_CONVERT);
        return 0;
    }
    const double v = x * RTD_Q_SCALE;
    if (v >= 2147483646.5 || v <= -2147483646.5) { /* would round onto a rail */
        rtd_q16_saturated(RTD_Q16_CONVERT);
        return v > 0 ? RTD_Q_MAX : -RTD_Q_MAX;
    }
    int64_t t = (int64_t)v; /* toward zero, then round on the exact remainder */
    const double rest = v - (double)t;
    if (rest >= 0.5) {
        t++;
    } else if (rest <= -0.5) {
        t--;
    }
    return rtd_q16_sat(t, RTD_Q16_CONVERT);
}
static inline double rtd_to_double(const rtd_real_t a) { return (double)a / RTD_Q_SCALE; }
/* Integers: i 2^F, saturated and counted (convert) beyond the range; truncation toward zero on
 * the magnitude (no shift of a negative value). */
static inline rtd_real_t rtd_from_int(const int32_t i) { return rtd_q16_sat((int64_t)i * RTD_Q_ONE, RTD_Q16_CONVERT); }
static inline int32_t rtd_trunc(const rtd_real_t a)
{
    const uint32_t m = a < 0 ? (uint32_t)0 - (uint32_t)a : (uint32_t)a;
    return a < 0 ? -(int32_t)(m >> RTD_Q_FRAC) : (int32_t)(m >> RTD_Q_FRAC);
}

#endif /* RTD_Q16_H */
