/*
 * rtd/real.h - the scalar of the core.
 *
 * One source, several scalars. The build defines exactly one of
 *   RTD_SCALAR_F64     double (default)
 *   RTD_SCALAR_F32     float
 *   RTD_SCALAR_STRUCT  a struct around a double: compile-only check that no core file applies a
 *                      raw arithmetic operator to a real (it would not compile)
 *   RTD_SCALAR_Q16     fixed point, int32 Q16.16 (rtd/q16.h: scaling, rounding, saturation)
 *   RTD_SCALAR_COUNT   the struct around a double, counting every operation into rtd_op_count
 *                      (a global the counting program defines): `make bench` prints the
 *                      multiplications and additions of each algorithm (tools/bench/opcount.c)
 *
 * Core code touches reals only through the operations below; the small vector layer (rtd/vec.h)
 * hides most of them, so the algorithms read as vector algebra.
 *
 * Integers: rtd_from_int(i) is exact for |i| <= 2^24 (f32), <= RTD_Q_MAX's integer part (q16,
 * saturating and counted beyond); rtd_trunc(a) rounds toward zero and needs |a| < 2^31. Neither
 * uses double arithmetic, so the core can convert counts and field values on an MCU.
 *
 * Constants: RTD_C(x) in static initialisers (it is an aggregate initialiser in the struct build),
 * RTD_K(x) inside expressions. Both take a floating literal and are evaluated at compile time.
 *
 * Memory: none. Thread safety: pure functions.
 */
#ifndef RTD_REAL_H
#define RTD_REAL_H

#include <stdint.h>

#if !defined(RTD_SCALAR_F64) && !defined(RTD_SCALAR_F32) && !defined(RTD_SCALAR_STRUCT) && \
    !defined(RTD_SCALAR_Q16) && !defined(RTD_SCALAR_COUNT)
#define RTD_SCALAR_F64 1
#endif

#if defined(RTD_SCALAR_F64) || defined(RTD_SCALAR_STRUCT) || defined(RTD_SCALAR_COUNT)
#define RTD_REAL_DOUBLE_BASED 1
#endif

/*
 * RTD_KNOWN_ZERO_(x): x is a zero the compiler knows, in a table's kernels (RTD_DYN_KERNELS,
 * rtd/kernels.h) only. There the floating scalars drop a product with such a zero and a sum
 * with one, as a generator of straight-line code omits a term its table makes zero (IEEE
 * rules keep x * 0 when x could be infinite or NaN, and x + 0 for the sign of a zero; a table's
 * zero entries are structure, not measurements). Fixed point folds its integer zeros anyway.
 * gcc decides __builtin_constant_p before it has unrolled every loop, so zeros carried from one
 * unrolled step to the next escape this test; the kernels' flags (KERNEL_ZERO_FLAGS in the
 * Makefile) catch those, and this test remains for the counting scalar and other compilers.
 */
#if defined(RTD_DYN_KERNELS) && defined(__GNUC__)
#define RTD_KNOWN_ZERO_(x) (__builtin_constant_p((x) == 0) && (x) == 0)
#else
#define RTD_KNOWN_ZERO_(x) 0
#endif

#if defined(RTD_SCALAR_F64)
/* ---------------------------------------------------------------- double */
#include <math.h>
#include <string.h>
typedef double rtd_real_t;
#define RTD_SCALAR_NAME "f64"
#define RTD_C(x) (x)
#define RTD_K(x) (x)
#define RTD_REAL_EPS 2.220446049250313e-16
static inline rtd_real_t rtd_add(rtd_real_t a, rtd_real_t b) { return RTD_KNOWN_ZERO_(a) ? b : RTD_KNOWN_ZERO_(b) ? a : a + b; }
static inline rtd_real_t rtd_sub(rtd_real_t a, rtd_real_t b) { return RTD_KNOWN_ZERO_(b) ? a : RTD_KNOWN_ZERO_(a) ? -b : a - b; }
static inline rtd_real_t rtd_mul(rtd_real_t a, rtd_real_t b) { return RTD_KNOWN_ZERO_(a) || RTD_KNOWN_ZERO_(b) ? RTD_K(0.0) : a * b; }
static inline rtd_real_t rtd_div(rtd_real_t a, rtd_real_t b) { return a / b; }
static inline rtd_real_t rtd_neg(rtd_real_t a) { return -a; }
static inline int rtd_lt(rtd_real_t a, rtd_real_t b) { return a < b; }
static inline int rtd_le(rtd_real_t a, rtd_real_t b) { return a <= b; }
static inline rtd_real_t rtd_sqrt(rtd_real_t a) { return sqrt(a); }
/*
 * sin and cos together, without libm: Cody-Waite reduction by pi/2 in three parts, then the
 * minimax polynomials of fdlibm's __kernel_sin and __kernel_cos (degree 13 and 14, error below
 * 2^-58 on [-pi/4, pi/4]), so the result is within a few ulp of the true value. The quadrant is
 * applied without a branch (a swap and two sign flips on the bits): with random joint angles a
 * switch on it mispredicted most of the time. About six times faster than glibc's sincos,
 * which dominated the RNEA. Accurate for |a| < 1e6 rad; beyond that (a joint wound up a
 * hundred thousand turns) it falls back to libm, as it does for NaN and infinities (except in
 * a table's kernels, whose flags let the compiler assume finite values: rtd/kernels.h).
 */
static inline uint64_t rtd_f64_bits(const double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}
static inline double rtd_f64_from_bits(const uint64_t b)
{
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}
#if defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
/* Under -ffinite-math-only (a table's kernels, KERNEL_ZERO_FLAGS) the compiler may fold isfinite()
 * to 1 (and clang warns of it): the exponent's bits decide instead. */
static inline int rtd_isfinite(rtd_real_t a)
{
    return (rtd_f64_bits(a) & 0x7ff0000000000000u) != 0x7ff0000000000000u;
}
#else
static inline int rtd_isfinite(rtd_real_t a) { return isfinite(a); }
#endif
/* The branch-free part, for |a| < 1e6. */
static inline void rtd_sincos_kernel(const double a, double *s, double *c)
{
    const double round_magic = 6755399441055744.0; /* 1.5 * 2^52: adding it rounds to an integer */
    const double shifted = a * 0.63661977236758134308 + round_magic; /* its low bits hold k */
    const double k = shifted - round_magic;
    /* pi/2 = P1 + P2 + P3, P1 and P2 with trailing zero bits so that k * P1, k * P2 are exact */
    const double r = ((a - k * 1.5707963267341256e+00) - k * 6.077100506303966e-11) - k * 2.0222662487959506e-21;
    /* Estrin's scheme rather than Horner's: the same polynomials in three levels of dependent
     * operations instead of six, since every later step of a dynamics call waits for them */
    const double z = r * r, z2 = z * z, z4 = z2 * z2;
    const double ps = (-1.66666666666666324348e-01 + z * 8.33333333332248946124e-03) +
                      z2 * (-1.98412698298579493134e-04 + z * 2.75573137070700676789e-06) +
                      z4 * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10);
    const double pc = (4.16666666666666019037e-02 + z * -1.38888888888741095749e-03) +
                      z2 * (2.48015872894767294178e-05 + z * -2.75573143513906633035e-07) +
                      z4 * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11);
    const double sr = r + (r * z) * ps;
    const double cr = (1.0 - 0.5 * z) + z2 * pc;
    /* quadrant q = k mod 4: (s, c) = (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr) */
    const uint64_t q = rtd_f64_bits(shifted) & 3u;
    const uint64_t swap = (uint64_t)0 - (q & 1u), sb = rtd_f64_bits(sr), cb = rtd_f64_bits(cr);
    *s = rtd_f64_from_bits(((sb & ~swap) | (cb & swap)) ^ ((q >> 1) & 1u) << 63);
    *c = rtd_f64_from_bits(((cb & ~swap) | (sb & swap)) ^ (((q + 1u) >> 1) & 1u) << 63);
}
static inline void rtd_sincos(rtd_real_t a, rtd_real_t *s, rtd_real_t *c)
{
    if (!(a > -1e6 && a < 1e6)) {
        *s = sin(a);
        *c = cos(a);
        return;
    }
    rtd_sincos_kernel(a, s, c);
}
/* rtd_sincos of n angles: loops without branches the compiler can vectorise, then libm for
 * any angle outside the kernel's range. Above four angles, the whole groups of four and then
 * the last four again, overlapping (the same results stored twice): for more than four angles
 * every loop's count is a multiple of AVX2's four lanes, so none has a remainder run at two
 * lanes and one (seven joints' sines and cosines took 290 instructions, a fifth of the Panda's
 * mass matrix; `make bench-compare`, kernels: Panda crba 0.271 -> 0.253, gravity 0.061 ->
 * 0.049). */
static inline void rtd_sincos_n(const rtd_real_t *restrict a, rtd_real_t *restrict s, rtd_real_t *restrict c, int n)
{
    const int whole = n > 4 ? n - n % 4 : n;
    for (int i = 0; i < whole; i++) {
        rtd_sincos_kernel(a[i], &s[i], &c[i]);
    }
    if (n > 4 && n % 4) {
        for (int i = n - 4; i < n; i++) {
            rtd_sincos_kernel(a[i], &s[i], &c[i]);
        }
    }
    for (int i = 0; i < n; i++) {
        if (!(a[i] > -1e6 && a[i] < 1e6)) {
            s[i] = sin(a[i]);
            c[i] = cos(a[i]);
        }
    }
}
/* -a when neg is 1, a when it is 0. A select the compiler may branch on: the flags come from
 * the model, so the branches are the same in every call and predicted (measured faster here than
 * flipping the sign bit through an integer register: UR5 gravity 0.18 against 0.22 of Pinocchio). */
static inline rtd_real_t rtd_neg_if(rtd_real_t a, unsigned neg) { return neg & 1u ? -a : a; }
static inline rtd_real_t rtd_from_double(double a) { return a; }
static inline double rtd_to_double(rtd_real_t a) { return a; }
static inline rtd_real_t rtd_from_int(int32_t i) { return (double)i; }
static inline int32_t rtd_trunc(rtd_real_t a) { return (int32_t)a; }

#elif defined(RTD_SCALAR_F32)
/* ----------------------------------------------------------------- float */
#include <math.h>
#include <string.h>
typedef float rtd_real_t;
#define RTD_SCALAR_NAME "f32"
#define RTD_C(x) ((float)(x))
#define RTD_K(x) ((float)(x))
#define RTD_REAL_EPS 1.1920929e-7
static inline rtd_real_t rtd_add(rtd_real_t a, rtd_real_t b) { return RTD_KNOWN_ZERO_(a) ? b : RTD_KNOWN_ZERO_(b) ? a : a + b; }
static inline rtd_real_t rtd_sub(rtd_real_t a, rtd_real_t b) { return RTD_KNOWN_ZERO_(b) ? a : RTD_KNOWN_ZERO_(a) ? -b : a - b; }
static inline rtd_real_t rtd_mul(rtd_real_t a, rtd_real_t b) { return RTD_KNOWN_ZERO_(a) || RTD_KNOWN_ZERO_(b) ? RTD_K(0.0) : a * b; }
static inline rtd_real_t rtd_div(rtd_real_t a, rtd_real_t b) { return a / b; }
static inline rtd_real_t rtd_neg(rtd_real_t a) { return -a; }
static inline int rtd_lt(rtd_real_t a, rtd_real_t b) { return a < b; }
static inline int rtd_le(rtd_real_t a, rtd_real_t b) { return a <= b; }
#if defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
/* as for double: the exponent's bits, not isfinite(), under -ffinite-math-only */
static inline int rtd_isfinite(rtd_real_t a)
{
    uint32_t b;
    memcpy(&b, &a, sizeof b);
    return (b & 0x7f800000u) != 0x7f800000u;
}
#else
static inline int rtd_isfinite(rtd_real_t a) { return isfinite(a); }
#endif
static inline rtd_real_t rtd_sqrt(rtd_real_t a) { return sqrtf(a); }
/*
 * sin and cos together: Cody-Waite reduction by pi/2 in three parts (8 and 11 significant bits,
 * so k * P1 and k * P2 are exact for |k| < 2^13), then Cephes' single-precision minimax
 * polynomials on [-pi/4, pi/4], and the quadrant applied on the bits without a branch. A few
 * ulp, and about a tenth of the instructions of newlib's sinf plus cosf on a Cortex-M4F. Angles
 * beyond +-1e4 rad (or not finite) go to libm.
 */
static inline void rtd_sincos(rtd_real_t a, rtd_real_t *s, rtd_real_t *c)
{
    if (!(a > -1e4f && a < 1e4f)) {
        *s = sinf(a);
        *c = cosf(a);
        return;
    }
    const float round_magic = 12582912.0f; /* 1.5 * 2^23: adding it rounds to an integer */
    const float shifted = a * 0.636619772f + round_magic; /* its low bits hold k */
    const float k = shifted - round_magic;
    const float r = ((a - k * 1.5703125f) - k * 4.837512969970703e-4f) - k * 7.549790126404332e-8f;
    const float z = r * r;
    const float sr = r + r * z * (-1.6666654611e-1f + z * (8.3321608736e-3f + z * -1.9515295891e-4f));
    const float cr = 1.0f - 0.5f * z + z * z * (4.166664568298827e-2f + z * (-1.388731625493765e-3f + z * 2.443315711809948e-5f));
    uint32_t q, sb, cb;
    memcpy(&q, &shifted, sizeof q);
    memcpy(&sb, &sr, sizeof sb);
    memcpy(&cb, &cr, sizeof cb);
    q &= 3u;
    const uint32_t swap = (uint32_t)0 - (q & 1u);
    const uint32_t so = ((sb & ~swap) | (cb & swap)) ^ ((q >> 1) & 1u) << 31;
    const uint32_t co = ((cb & ~swap) | (sb & swap)) ^ (((q + 1u) >> 1) & 1u) << 31;
    memcpy(s, &so, sizeof so);
    memcpy(c, &co, sizeof co);
}
/* -a when neg is 1, a when it is 0: a sign flip on the bits, no branch (on a Cortex-M4F 3
 * instructions, fewer than a compare, a branch and a vneg). */
static inline rtd_real_t rtd_neg_if(rtd_real_t a, unsigned neg)
{
    uint32_t b;
    memcpy(&b, &a, sizeof b);
    b ^= (uint32_t)(neg & 1u) << 31;
    memcpy(&a, &b, sizeof a);
    return a;
}
static inline rtd_real_t rtd_from_double(double a) { return (float)a; }
static inline double rtd_to_double(rtd_real_t a) { return (double)a; }
static inline rtd_real_t rtd_from_int(int32_t i) { return (float)i; }
static inline int32_t rtd_trunc(rtd_real_t a) { return (int32_t)a; }

#elif defined(RTD_SCALAR_STRUCT)
/* ------------------------------------------------ struct (compile-only) */
#include <math.h>
typedef struct { double v; } rtd_real_t;
#define RTD_SCALAR_NAME "struct"
#define RTD_C(x) { (x) }
#define RTD_K(x) ((rtd_real_t){ (x) })
#define RTD_REAL_EPS 2.220446049250313e-16
static inline rtd_real_t rtd_add(rtd_real_t a, rtd_real_t b) { return RTD_K(a.v + b.v); }
static inline rtd_real_t rtd_sub(rtd_real_t a, rtd_real_t b) { return RTD_K(a.v - b.v); }
static inline rtd_real_t rtd_mul(rtd_real_t a, rtd_real_t b) { return RTD_K(a.v * b.v); }
static inline rtd_real_t rtd_div(rtd_real_t a, rtd_real_t b) { return RTD_K(a.v / b.v); }
static inline rtd_real_t rtd_neg(rtd_real_t a) { return RTD_K(-a.v); }
static inline int rtd_lt(rtd_real_t a, rtd_real_t b) { return a.v < b.v; }
static inline int rtd_le(rtd_real_t a, rtd_real_t b) { return a.v <= b.v; }
static inline int rtd_isfinite(rtd_real_t a) { return isfinite(a.v); }
static inline rtd_real_t rtd_sqrt(rtd_real_t a) { return RTD_K(sqrt(a.v)); }
static inline void rtd_sincos(rtd_real_t a, rtd_real_t *s, rtd_real_t *c) { s->v = sin(a.v); c->v = cos(a.v); }
static inline rtd_real_t rtd_neg_if(rtd_real_t a, unsigned neg) { return neg & 1u ? rtd_neg(a) : a; }
static inline rtd_real_t rtd_from_double(double a) { return RTD_K(a); }
static inline double rtd_to_double(rtd_real_t a) { return a.v; }
static inline rtd_real_t rtd_from_int(int32_t i) { return RTD_K((double)i); }
static inline int32_t rtd_trunc(rtd_real_t a) { return (int32_t)a.v; }

#elif defined(RTD_SCALAR_COUNT)
/* ------------------------------------------- struct that counts (bench only) */
#include <math.h>
typedef struct { double v; } rtd_real_t;
#define RTD_SCALAR_NAME "count"
#define RTD_C(x) { (x) }
#define RTD_K(x) ((rtd_real_t){ (x) })
#define RTD_REAL_EPS 2.220446049250313e-16
/* A multiply-add counts one of each; a negation, a comparison or a pick counts nothing (no
 * arithmetic); sincos is counted as a call, not by its polynomial. */
typedef struct {
    unsigned long mul, add, div, sqrt, sincos;
} rtd_op_count_t;
extern rtd_op_count_t rtd_op_count;
/* In kernels, what they drop is not counted (RTD_KNOWN_ZERO_). */
static inline rtd_real_t rtd_add(rtd_real_t a, rtd_real_t b)
{
    if (RTD_KNOWN_ZERO_(a.v)) return b;
    if (RTD_KNOWN_ZERO_(b.v)) return a;
    rtd_op_count.add++;
    return RTD_K(a.v + b.v);
}
static inline rtd_real_t rtd_sub(rtd_real_t a, rtd_real_t b)
{
    if (RTD_KNOWN_ZERO_(b.v)) return a;
    if (RTD_KNOWN_ZERO_(a.v)) return RTD_K(-b.v);
    rtd_op_count.add++;
    return RTD_K(a.v - b.v);
}
static inline rtd_real_t rtd_mul(rtd_real_t a, rtd_real_t b)
{
    if (RTD_KNOWN_ZERO_(a.v) || RTD_KNOWN_ZERO_(b.v)) return RTD_K(0.0);
    rtd_op_count.mul++;
    return RTD_K(a.v * b.v);
}
static inline rtd_real_t rtd_div(rtd_real_t a, rtd_real_t b) { rtd_op_count.div++; return RTD_K(a.v / b.v); }
static inline rtd_real_t rtd_neg(rtd_real_t a) { return RTD_K(-a.v); }
static inline int rtd_lt(rtd_real_t a, rtd_real_t b) { return a.v < b.v; }
static inline int rtd_le(rtd_real_t a, rtd_real_t b) { return a.v <= b.v; }
static inline int rtd_isfinite(rtd_real_t a) { return isfinite(a.v); }
static inline rtd_real_t rtd_sqrt(rtd_real_t a) { rtd_op_count.sqrt++; return RTD_K(sqrt(a.v)); }
static inline void rtd_sincos(rtd_real_t a, rtd_real_t *s, rtd_real_t *c) { rtd_op_count.sincos++; s->v = sin(a.v); c->v = cos(a.v); }
static inline rtd_real_t rtd_neg_if(rtd_real_t a, unsigned neg) { return neg & 1u ? rtd_neg(a) : a; }
static inline rtd_real_t rtd_from_double(double a) { return RTD_K(a); }
static inline double rtd_to_double(rtd_real_t a) { return a.v; }
static inline rtd_real_t rtd_from_int(int32_t i) { return RTD_K((double)i); }
static inline int32_t rtd_trunc(rtd_real_t a) { return (int32_t)a.v; }

#elif defined(RTD_SCALAR_Q16)
#include "rtd/q16.h"
#endif

/* Derived operations, written once for every scalar. */
static inline rtd_real_t rtd_zero(void) { return RTD_K(0.0); }
static inline rtd_real_t rtd_one(void) { return RTD_K(1.0); }
static inline rtd_real_t rtd_sq(rtd_real_t a) { return rtd_mul(a, a); }
static inline int rtd_gt(rtd_real_t a, rtd_real_t b) { return rtd_lt(b, a); }
static inline int rtd_ge(rtd_real_t a, rtd_real_t b) { return rtd_le(b, a); }
static inline int rtd_is_zero(rtd_real_t a) { return !rtd_lt(a, rtd_zero()) && !rtd_gt(a, rtd_zero()); }
static inline rtd_real_t rtd_abs(rtd_real_t a) { return rtd_lt(a, rtd_zero()) ? rtd_neg(a) : a; }
static inline rtd_real_t rtd_min(rtd_real_t a, rtd_real_t b) { return rtd_lt(b, a) ? b : a; }
static inline rtd_real_t rtd_max(rtd_real_t a, rtd_real_t b) { return rtd_lt(a, b) ? b : a; }
static inline rtd_real_t rtd_clamp(rtd_real_t x, rtd_real_t lo, rtd_real_t hi)
{
    return rtd_min(rtd_max(x, lo), hi);
}
#if !defined(RTD_SCALAR_F64)
/* rtd_sincos of n angles (the double scalar has a vectorisable one of its own). */
static inline void rtd_sincos_n(const rtd_real_t *a, rtd_real_t *s, rtd_real_t *c, int n)
{
    for (int i = 0; i < n; i++) {
        rtd_sincos(a[i], &s[i], &c[i]);
    }
}
#endif
#if !defined(RTD_REAL_HAS_FUSED)
/* a*b + c: one place to switch to a fused or saturating form per scalar (rtd/q16.h has its own,
 * fused with one rounding, and defines RTD_REAL_HAS_FUSED). */
static inline rtd_real_t rtd_madd(rtd_real_t a, rtd_real_t b, rtd_real_t c) { return rtd_add(rtd_mul(a, b), c); }
/* a*b - c*d, the shape of every cross-product component. */
static inline rtd_real_t rtd_mdiff(rtd_real_t a, rtd_real_t b, rtd_real_t c, rtd_real_t d)
{
    return rtd_sub(rtd_mul(a, b), rtd_mul(c, d));
}
#endif

#endif /* RTD_REAL_H */
