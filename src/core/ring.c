/* The SPSC ring (rtd/ring.h). The seqlock follows H.-J. Boehm, "Can seqlocks get along with
 * programming language memory models?" (MSPC 2012): relaxed atomic data, a release fence after
 * the odd sequence store, an acquire fence before the second sequence load. */
#include "rtd/ring.h"

#include <string.h>

static rtd_ring_word_t *slot_of(const rtd_ring_t *r, uint32_t i)
{
    return r->store + (size_t)(i & (r->cap - 1u)) * (1u + r->words);
}

rtd_err_t rtd_ring_init(rtd_ring_t *r, rtd_ring_word_t *store, const size_t store_words, const uint32_t cap,
                        const uint32_t rec_bytes, const rtd_ring_policy_t policy)
{
    if (!r || !store || cap == 0u || cap > (1u << 30) || (cap & (cap - 1u)) != 0u || rec_bytes == 0u ||
        store_words < RTD_RING_STORAGE(cap, rec_bytes) ||
        (policy != RTD_RING_REFUSE_NEW && policy != RTD_RING_DROP_OLDEST))
        return RTD_E_ARG;
    r->store = store;
    r->cap = cap;
    r->words = (uint32_t)RTD_RING_WORDS(rec_bytes);
    r->rec_bytes = rec_bytes;
    r->policy = policy;
    for (uint32_t s = 0; s < cap; s++) {
        /* slot s is "record s - cap, complete": never equal to what a pop of a record >= 0 expects */
        atomic_init(slot_of(r, s), 2u * (s - cap) + 2u);
        for (uint32_t w = 0; w < r->words; w++)
            atomic_init(slot_of(r, s) + 1 + w, 0u);
    }
    atomic_init(&r->head, 0u);
    atomic_init(&r->tail, 0u);
    atomic_init(&r->refused, 0u);
    atomic_init(&r->popped, 0u);
    atomic_init(&r->dropped, 0u);
    return RTD_OK;
}

int rtd_ring_push(rtd_ring_t *r, const void *rec)
{
    const uint32_t h = atomic_load_explicit(&r->head, memory_order_relaxed);
    if (r->policy == RTD_RING_REFUSE_NEW) {
        const uint32_t t = atomic_load_explicit(&r->tail, memory_order_acquire);
        if (h - t >= r->cap) {
            atomic_store_explicit(&r->refused, atomic_load_explicit(&r->refused, memory_order_relaxed) + 1u,
                                  memory_order_relaxed);
            return 0;
        }
    }
    rtd_ring_word_t *const slot = slot_of(r, h);
    atomic_store_explicit(&slot[0], 2u * h + 1u, memory_order_relaxed);
    atomic_thread_fence(memory_order_release);
    const unsigned char *src = (const unsigned char *)rec;
    const uint32_t full = r->rec_bytes / 4u;
    for (uint32_t w = 0; w < full; w++) { /* constant-size copies: compiled to plain loads */
        uint32_t v;
        memcpy(&v, src + 4u * w, 4);
        atomic_store_explicit(&slot[1 + w], v, memory_order_relaxed);
    }
    if (full < r->words) {
        uint32_t v = 0;
        memcpy(&v, src + 4u * full, r->rec_bytes - 4u * full);
        atomic_store_explicit(&slot[1 + full], v, memory_order_relaxed);
    }
    atomic_store_explicit(&slot[0], 2u * h + 2u, memory_order_release);
    atomic_store_explicit(&r->head, h + 1u, memory_order_release);
    return 1;
}

int rtd_ring_pop(rtd_ring_t *r, void *rec)
{
    uint32_t t = atomic_load_explicit(&r->tail, memory_order_relaxed);
    uint32_t dropped = 0;
    int got = 0;
    for (;;) {
        const uint32_t h = atomic_load_explicit(&r->head, memory_order_acquire);
        if (h == t)
            break;
        if (h - t > r->cap) { /* lapped: the oldest are gone */
            dropped += h - t - r->cap;
            t = h - r->cap;
        }
        const rtd_ring_word_t *const slot = slot_of(r, t);
        const uint32_t s1 = atomic_load_explicit(&slot[0], memory_order_acquire);
        if (s1 != 2u * t + 2u) { /* being rewritten for a later record */
            dropped++;
            t++;
            continue;
        }
        unsigned char *dst = (unsigned char *)rec;
        const uint32_t full = r->rec_bytes / 4u;
        for (uint32_t w = 0; w < full; w++) {
            const uint32_t v = atomic_load_explicit(&slot[1 + w], memory_order_relaxed);
            memcpy(dst + 4u * w, &v, 4);
        }
        if (full < r->words) {
            const uint32_t v = atomic_load_explicit(&slot[1 + full], memory_order_relaxed);
            memcpy(dst + 4u * full, &v, r->rec_bytes - 4u * full);
        }
        atomic_thread_fence(memory_order_acquire);
        const uint32_t s2 = atomic_load_explicit(&slot[0], memory_order_relaxed);
        t++;
        if (s2 != s1) { /* overwritten while copying: the copy may be torn */
            dropped++;
            continue;
        }
        got = 1;
        break;
    }
    if (dropped)
        atomic_store_explicit(&r->dropped, atomic_load_explicit(&r->dropped, memory_order_relaxed) + dropped,
                              memory_order_relaxed);
    if (got)
        atomic_store_explicit(&r->popped, atomic_load_explicit(&r->popped, memory_order_relaxed) + 1u,
                              memory_order_relaxed);
    atomic_store_explicit(&r->tail, t, memory_order_release);
    return got;
}

uint32_t rtd_ring_pushed(const rtd_ring_t *r) { return atomic_load_explicit(&r->head, memory_order_relaxed); }
uint32_t rtd_ring_dropped(const rtd_ring_t *r) { return atomic_load_explicit(&r->dropped, memory_order_relaxed); }
uint32_t rtd_ring_refused(const rtd_ring_t *r) { return atomic_load_explicit(&r->refused, memory_order_relaxed); }
