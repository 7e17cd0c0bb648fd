/*
 * Shared helpers of the cmocka tests: a printed, replayable seed; a small deterministic random
 * generator; near-equality asserts in double (cmocka 1.1's float assert casts to float); and
 * conversions between the build's scalar and double, so a test reads the same in every scalar.
 */
#ifndef RTD_TEST_H
#define RTD_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "rtd/real.h"

/* A tolerance per scalar: TOL(f64 value, f32 value), or TOLQ(f64, f32, q16) in a test that also
 * runs in the fixed-point build. Only files carrying the marker line "rtd-test: q16" are built
 * for SCALAR=q16 (mk/unit.mk); there TOL is not defined, so each of their tolerances is stated. */
#if defined(RTD_SCALAR_F32)
#define TOL(f64, f32) (f32)
#define TOLQ(f64, f32, q16) (f32)
#elif defined(RTD_SCALAR_Q16)
#define TOLQ(f64, f32, q16) (q16)
#else
#define TOL(f64, f32) (f64)
#define TOLQ(f64, f32, q16) (f64)
#endif

/* The seed of this run: $RTD_SEED if set, else from the clock; printed as "seed N" so that
 * RTD_SEED=N replays the run. Call once, before the first random draw. */
uint64_t rtd_test_seed(void);
double rtd_test_uniform(double lo, double hi);
/* n values uniform in [lo, hi] into x. */
void rtd_test_fill(double *x, int n, double lo, double hi);

void rtd_test_assert_near(double a, double b, double tol, const char *what, const char *file, int line);
/* |a - b| <= tol */
#define assert_near(a, b, tol) rtd_test_assert_near((a), (b), (tol), #a " ~ " #b, __FILE__, __LINE__)
/* |a - b| <= tol * max(1, |b|) */
#define assert_near_rel(a, b, tol) \
    rtd_test_assert_near((a), (b), (tol) * (fabs(b) > 1.0 ? fabs(b) : 1.0), #a " ~ " #b, __FILE__, __LINE__)

static inline void to_real(rtd_real_t *dst, const double *src, int n)
{
    for (int i = 0; i < n; i++) dst[i] = rtd_from_double(src[i]);
}
static inline void to_double(double *dst, const rtd_real_t *src, int n)
{
    for (int i = 0; i < n; i++) dst[i] = rtd_to_double(src[i]);
}

#endif
