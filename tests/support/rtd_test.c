#include "rtd_test.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static uint64_t state = 0x9E3779B97F4A7C15ull;

uint64_t rtd_test_seed(void)
{
    const char *env = getenv("RTD_SEED");
    uint64_t seed = env && *env ? strtoull(env, NULL, 10) : (uint64_t)time(NULL);
    printf("random tests: seed %" PRIu64 " (replay with RTD_SEED=%" PRIu64 ")\n", seed, seed);
    state = seed ^ 0x9E3779B97F4A7C15ull;
    if (state == 0) state = 1;
    return seed;
}

static uint64_t next(void) /* xorshift64* */
{
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return state * 0x2545F4914F6CDD1Dull;
}

double rtd_test_uniform(double lo, double hi)
{
    return lo + (hi - lo) * ((double)(next() >> 11) / 9007199254740992.0);
}

void rtd_test_fill(double *x, int n, double lo, double hi)
{
    for (int i = 0; i < n; i++) x[i] = rtd_test_uniform(lo, hi);
}

void rtd_test_assert_near(double a, double b, double tol, const char *what, const char *file, int line)
{
    if (!(fabs(a - b) <= tol)) { /* NaN fails too */
        fail_msg("%s:%d: %s: %.17g vs %.17g, difference %.3g > %.3g", file, line, what, a, b, fabs(a - b), tol);
    }
}
