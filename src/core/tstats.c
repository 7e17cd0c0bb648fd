/* Fixed-histogram timing statistics (rtd/tstats.h). */
#include <stddef.h>

#include "rtd/tstats.h"

/* All zero bytes: no 64-bit constant to load (which a Cortex-M4F compiler does through its FPU
 * registers, and the q16 build must not touch the FPU). min is valid once count > 0. */
void rtd_tstats_reset(rtd_tstats_t *s)
{
    uint8_t *b = (uint8_t *)s;
    for (size_t k = 0; k < sizeof *s; k++) {
        b[k] = 0;
    }
}

static int msb(uint64_t x) /* index of the highest set bit, x > 0 */
{
    int e = 0;
    while (x >>= 1) {
        e++;
    }
    return e;
}

int rtd_tstats_bucket_of(const uint64_t ns)
{
    if (ns < RTD_TSTATS_LINEAR) {
        return (int)ns;
    }
    const int e = msb(ns); /* >= 6 */
    if (e >= RTD_TSTATS_TOP_EXP) {
        return RTD_TSTATS_BUCKETS - 1;
    }
    const int sub = (int)((ns >> (e - RTD_TSTATS_SUB_BITS)) & ((1u << RTD_TSTATS_SUB_BITS) - 1u));
    return RTD_TSTATS_LINEAR + (e - 6) * (1 << RTD_TSTATS_SUB_BITS) + sub;
}

uint64_t rtd_tstats_bucket_top(const int b)
{
    if (b < RTD_TSTATS_LINEAR) {
        return (uint64_t)b;
    }
    const int e = 6 + (b - RTD_TSTATS_LINEAR) / (1 << RTD_TSTATS_SUB_BITS);
    const uint64_t sub = (uint64_t)((b - RTD_TSTATS_LINEAR) % (1 << RTD_TSTATS_SUB_BITS));
    const uint64_t base = (uint64_t)1 << e;
    const uint64_t width = (uint64_t)1 << (e - RTD_TSTATS_SUB_BITS);
    return base + (sub + 1u) * width - 1u;
}

void rtd_tstats_add(rtd_tstats_t *s, const uint64_t ns)
{
    s->count++;
    s->sum = s->sum + ns < s->sum ? ~(uint64_t)0 : s->sum + ns;
    if (s->count == 1 || ns < s->min) s->min = ns;
    if (ns > s->max) s->max = ns;
    uint32_t *b = &s->bucket[rtd_tstats_bucket_of(ns)];
    if (*b != UINT32_MAX) (*b)++;
}

uint64_t rtd_tstats_percentile(const rtd_tstats_t *s, const uint32_t per_million)
{
    if (s->count == 0) {
        return 0;
    }
    /* rank = ceil(count * per_million / 1e6) without a 64-bit division: count < 2^44 keeps the
     * product below 2^64, and the comparison below is done in units of 1e-6 samples. */
    const uint64_t need = s->count * (uint64_t)per_million; /* in millionths of a sample */
    uint64_t seen = 0;
    for (int k = 0; k < RTD_TSTATS_BUCKETS; k++) {
        seen += s->bucket[k];
        if (seen * 1000000u >= need) {
            const uint64_t top = rtd_tstats_bucket_top(k);
            return top < s->max ? (top > s->min ? top : s->min) : s->max;
        }
    }
    return s->max;
}
