/*
 * rtd/tstats.h - timing statistics in a fixed histogram: no allocation, O(1) per sample.
 *
 * Samples are unsigned nanoseconds. Buckets: exact below 64 ns; above, 32 sub-buckets per
 * power of two (relative width 1/32, about 3 %), up to 2^38 ns (275 s); larger samples land
 * in the last bucket and still set max exactly. A percentile is reported as the upper edge of
 * the bucket that holds it (never optimistic by more than one bucket width); min and max are
 * exact.
 *
 * Integer arithmetic only (shifts, no division), so it runs in an interrupt as well.
 * Memory: the caller's rtd_tstats_t (about 4.5 KiB). Thread safety: one writer; read it when
 * the writer is done (or accept a torn report).
 */
#ifndef RTD_TSTATS_H
#define RTD_TSTATS_H

#include <stdint.h>

#define RTD_TSTATS_SUB_BITS 5
#define RTD_TSTATS_LINEAR 64
#define RTD_TSTATS_TOP_EXP 38
#define RTD_TSTATS_BUCKETS (RTD_TSTATS_LINEAR + (RTD_TSTATS_TOP_EXP - 6) * (1 << RTD_TSTATS_SUB_BITS))

typedef struct {
    uint64_t count;
    uint64_t sum;     /* ns, saturating */
    uint64_t min, max;  /* exact; min is meaningful once count > 0 */
    uint32_t bucket[RTD_TSTATS_BUCKETS];
} rtd_tstats_t;

void rtd_tstats_reset(rtd_tstats_t *s);
void rtd_tstats_add(rtd_tstats_t *s, uint64_t ns);
/* The value below which a fraction per_million / 1e6 of the samples lie (upper bucket edge,
 * capped at max); 0 when empty. p50 = 500000, p99 = 990000, p99.9 = 999000. */
uint64_t rtd_tstats_percentile(const rtd_tstats_t *s, uint32_t per_million);
/* Bucket index of a value and the upper edge of a bucket (for tests). */
int rtd_tstats_bucket_of(uint64_t ns);
uint64_t rtd_tstats_bucket_top(int bucket);

#endif /* RTD_TSTATS_H */
