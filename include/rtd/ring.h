/*
 * rtd/ring.h - a lock-free single-producer, single-consumer ring of fixed-size records.
 *
 * Between the real-time loop and a thread that must never make it wait: the loop pushes its
 * status snapshots to the monitor, the command thread pushes validated commands to the loop.
 * One thread (or interrupt) pushes, one other thread pops; neither ever blocks, spins or
 * retries on the other: push is wait-free (a fixed number of atomic stores, O(record size)),
 * pop is lock-free (it retries only past records the producer overwrote meanwhile).
 *
 * Two policies when the consumer falls behind:
 *   RTD_RING_DROP_OLDEST  push always succeeds and overwrites the oldest record; the consumer
 *                         skips what was overwritten and counts it in `dropped` (monitoring,
 *                         fault row 17: the newest state is what an observer wants).
 *   RTD_RING_REFUSE_NEW   push fails when the ring is full and counts it in `refused`; nothing
 *                         queued is ever lost (commands: a stop must not be overwritten).
 * Every record pushed is popped exactly once or counted as dropped: pushed = popped + dropped +
 * (records still queued).
 *
 * How: each slot carries a sequence word (2i+1 while record i is written, 2i+2 once complete);
 * a record is copied in and out as 32-bit relaxed atomics and the consumer accepts a copy only
 * if the slot's sequence was 2i+2 before and after it (a seqlock per slot, C11 fences: well
 * defined, no torn record is ever returned). Only 32-bit atomic loads and stores are used (no
 * read-modify-write), so it also builds for a Cortex-M0. Indices wrap modulo 2^32, hence the
 * capacity is a power of two.
 *
 * Memory: the caller owns the ring and its storage (RTD_RING_STORAGE words); no heap.
 * Thread safety: exactly one producer and one consumer at a time; the counters may be read
 * from either side (relaxed loads). Not for several producers.
 */
#ifndef RTD_RING_H
#define RTD_RING_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "rtd/err.h"

typedef _Atomic uint32_t rtd_ring_word_t;

/* 32-bit words per record of `bytes` bytes, and the storage a ring of cap records needs. */
#define RTD_RING_WORDS(bytes) (((size_t)(bytes) + 3u) / 4u)
#define RTD_RING_STORAGE(cap, bytes) ((size_t)(cap) * (1u + RTD_RING_WORDS(bytes)))

typedef enum { RTD_RING_REFUSE_NEW = 0, RTD_RING_DROP_OLDEST = 1 } rtd_ring_policy_t;

typedef struct {
    rtd_ring_word_t *store;   /* cap slots of (1 + words) words: sequence, then the record */
    uint32_t cap;             /* records, a power of two */
    uint32_t words;           /* words per record */
    uint32_t rec_bytes;
    rtd_ring_policy_t policy;
    _Atomic uint32_t head;    /* records pushed (written by the producer) */
    _Atomic uint32_t tail;    /* records consumed or skipped (written by the consumer) */
    _Atomic uint32_t refused; /* REFUSE_NEW: pushes refused for a full ring (producer) */
    _Atomic uint32_t popped;  /* records returned by pop (consumer) */
    _Atomic uint32_t dropped; /* DROP_OLDEST: records overwritten before they were popped (consumer) */
} rtd_ring_t;

/*
 * Set up a ring of cap records of rec_bytes bytes in store (store_words words, at least
 * RTD_RING_STORAGE(cap, rec_bytes)). RTD_E_ARG: a null pointer, cap not a power of two in
 * 1..2^30, rec_bytes 0, storage too small, or an unknown policy. Not thread-safe: call it
 * before either side starts.
 */
RTD_MUST_USE rtd_err_t rtd_ring_init(rtd_ring_t *r, rtd_ring_word_t *store, size_t store_words, uint32_t cap,
                                     uint32_t rec_bytes, rtd_ring_policy_t policy);

/* Producer: copy one record (rec_bytes from rec) in. Returns 1, or 0 when a REFUSE_NEW ring
 * is full (counted in refused). Never blocks. */
int rtd_ring_push(rtd_ring_t *r, const void *rec);

/* Consumer: copy the oldest record still available to rec (rec_bytes). Returns 1, or 0 when
 * nothing is queued. Records the producer overwrote are skipped and counted in dropped. */
int rtd_ring_pop(rtd_ring_t *r, void *rec);

/* Counters (relaxed reads; either side). */
uint32_t rtd_ring_pushed(const rtd_ring_t *r);
uint32_t rtd_ring_dropped(const rtd_ring_t *r);
uint32_t rtd_ring_refused(const rtd_ring_t *r);

#endif /* RTD_RING_H */
