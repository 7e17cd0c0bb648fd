/* The fixed timing histogram: exact min and max, percentiles within one bucket (3 %). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/tstats.h"
#include "rtd_test.h"

static rtd_tstats_t S;

static int cmp(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static void test_tstats_buckets_cover_every_value_once(void **state)
{
    (void)state;
    int prev = -1;
    for (uint64_t v = 0; v < 200000; v++) {
        const int b = rtd_tstats_bucket_of(v);
        assert_true(b == prev || b == prev + 1);
        assert_true(v <= rtd_tstats_bucket_top(b));
        if (b > 0) assert_true(v > rtd_tstats_bucket_top(b - 1));
        prev = b;
    }
    /* relative width <= 1/32 */
    for (int b = RTD_TSTATS_LINEAR + 1; b < RTD_TSTATS_BUCKETS; b++) {
        const double lo = (double)rtd_tstats_bucket_top(b - 1) + 1, hi = (double)rtd_tstats_bucket_top(b);
        assert_true((hi - lo + 1) / lo <= 1.0 / 32 + 1e-12);
    }
    assert_int_equal(rtd_tstats_bucket_of(UINT64_MAX), RTD_TSTATS_BUCKETS - 1);
}

static void test_tstats_percentiles_match_sorted_samples(void **state)
{
    (void)state;
    rtd_test_seed();
    enum { N = 100000 };
    static uint64_t v[N];
    rtd_tstats_reset(&S);
    assert_int_equal(rtd_tstats_percentile(&S, 500000), 0u);
    for (int k = 0; k < N; k++) {
        /* a latency-like distribution: mostly 20-60 us, a tail to 2 ms */
        double x = rtd_test_uniform(20000, 60000);
        if (rtd_test_uniform(0, 1) < 0.01) x = rtd_test_uniform(60000, 2000000);
        v[k] = (uint64_t)x;
        rtd_tstats_add(&S, v[k]);
    }
    qsort(v, N, sizeof v[0], cmp);
    assert_int_equal(S.count, (uint64_t)N);
    assert_int_equal(S.min, v[0]);
    assert_int_equal(S.max, v[N - 1]);
    const uint32_t pm[] = { 500000, 990000, 999000, 1000000 };
    for (int i = 0; i < 4; i++) {
        const uint64_t exact = v[(size_t)ceil((double)N * pm[i] / 1e6) - 1];
        const uint64_t got = rtd_tstats_percentile(&S, pm[i]);
        assert_true(got >= exact);                     /* never optimistic */
        assert_true((double)got <= exact * (1 + 1.0 / 32) + 1); /* within one bucket */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tstats_buckets_cover_every_value_once),
        cmocka_unit_test(test_tstats_percentiles_match_sorted_samples),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
