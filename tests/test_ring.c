/*
 * The SPSC ring (rtd/ring.h): both policies on one thread, then a producer and a consumer
 * thread hammering a small ring: no record is ever torn, none is returned twice or out of
 * order, and pushed = popped + dropped.
 * rtd-test: q16
 */
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>

#include "rtd/ring.h"
#include "rtd_test.h"

typedef struct {
    uint32_t index;
    uint8_t tail[37];   /* an odd size: the last word is partial */
    uint32_t check;
} rec_t;

static void make_rec(rec_t *r, uint32_t i)
{
    memset(r, 0, sizeof *r);
    r->index = i;
    for (size_t k = 0; k < sizeof r->tail; k++)
        r->tail[k] = (uint8_t)(i * 31u + k);
    r->check = i ^ 0xa5a5a5a5u;
}

static int rec_ok(const rec_t *r)
{
    for (size_t k = 0; k < sizeof r->tail; k++)
        if (r->tail[k] != (uint8_t)(r->index * 31u + k))
            return 0;
    return r->check == (r->index ^ 0xa5a5a5a5u);
}

#define CAP 8
static rtd_ring_word_t store[RTD_RING_STORAGE(CAP, sizeof(rec_t))];

static void test_ring_init_rejects(void **state)
{
    (void)state;
    rtd_ring_t r;
    const size_t n = sizeof store / sizeof store[0];
    assert_int_equal(rtd_ring_init(&r, store, n, 6, sizeof(rec_t), RTD_RING_REFUSE_NEW), RTD_E_ARG);
    assert_int_equal(rtd_ring_init(&r, store, n, 0, sizeof(rec_t), RTD_RING_REFUSE_NEW), RTD_E_ARG);
    assert_int_equal(rtd_ring_init(&r, store, n, 16, sizeof(rec_t), RTD_RING_REFUSE_NEW), RTD_E_ARG);
    assert_int_equal(rtd_ring_init(&r, store, n, CAP, 0, RTD_RING_REFUSE_NEW), RTD_E_ARG);
    assert_int_equal(rtd_ring_init(&r, NULL, n, CAP, sizeof(rec_t), RTD_RING_REFUSE_NEW), RTD_E_ARG);
    assert_int_equal(rtd_ring_init(&r, store, n, CAP, sizeof(rec_t), (rtd_ring_policy_t)7), RTD_E_ARG);
    assert_int_equal(rtd_ring_init(&r, store, n, CAP, sizeof(rec_t), RTD_RING_DROP_OLDEST), RTD_OK);
}

static void test_ring_refuse_new_keeps_everything_queued(void **state)
{
    (void)state;
    rtd_ring_t r;
    rec_t a, b;
    assert_int_equal(rtd_ring_init(&r, store, sizeof store / sizeof store[0], CAP, sizeof(rec_t),
                                   RTD_RING_REFUSE_NEW), RTD_OK);
    assert_int_equal(rtd_ring_pop(&r, &b), 0);
    for (uint32_t i = 0; i < CAP; i++) {
        make_rec(&a, i);
        assert_int_equal(rtd_ring_push(&r, &a), 1);
    }
    make_rec(&a, 99);
    assert_int_equal(rtd_ring_push(&r, &a), 0);
    assert_int_equal(rtd_ring_push(&r, &a), 0);
    assert_int_equal(rtd_ring_refused(&r), 2);
    for (uint32_t i = 0; i < 3; i++) {
        assert_int_equal(rtd_ring_pop(&r, &b), 1);
        assert_int_equal(b.index, i);
        assert_true(rec_ok(&b));
    }
    for (uint32_t i = 100; i < 103; i++) { /* room again for 3 */
        make_rec(&a, i);
        assert_int_equal(rtd_ring_push(&r, &a), 1);
    }
    make_rec(&a, 200);
    assert_int_equal(rtd_ring_push(&r, &a), 0);
    const uint32_t want[] = { 3, 4, 5, 6, 7, 100, 101, 102 };
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        assert_int_equal(rtd_ring_pop(&r, &b), 1);
        assert_int_equal(b.index, want[k]);
        assert_true(rec_ok(&b));
    }
    assert_int_equal(rtd_ring_pop(&r, &b), 0);
    assert_int_equal(rtd_ring_dropped(&r), 0);
    assert_int_equal(rtd_ring_refused(&r), 3);
}

static void test_ring_drop_oldest_keeps_the_newest(void **state)
{
    (void)state;
    rtd_ring_t r;
    rec_t a, b;
    assert_int_equal(rtd_ring_init(&r, store, sizeof store / sizeof store[0], CAP, sizeof(rec_t),
                                   RTD_RING_DROP_OLDEST), RTD_OK);
    /* no consumer at all: every push still succeeds */
    for (uint32_t i = 0; i < 10000; i++) {
        make_rec(&a, i);
        assert_int_equal(rtd_ring_push(&r, &a), 1);
    }
    for (uint32_t i = 10000 - CAP; i < 10000; i++) {
        assert_int_equal(rtd_ring_pop(&r, &b), 1);
        assert_int_equal(b.index, i);
        assert_true(rec_ok(&b));
    }
    assert_int_equal(rtd_ring_pop(&r, &b), 0);
    assert_int_equal(rtd_ring_pushed(&r), 10000);
    assert_int_equal(rtd_ring_dropped(&r), 10000 - CAP);
    assert_int_equal(rtd_ring_refused(&r), 0);
    /* interleaved: a consumer one record behind loses nothing */
    for (uint32_t i = 0; i < 100; i++) {
        make_rec(&a, 20000 + i);
        rtd_ring_push(&r, &a);
        assert_int_equal(rtd_ring_pop(&r, &b), 1);
        assert_int_equal(b.index, 20000 + i);
    }
    assert_int_equal(rtd_ring_dropped(&r), 10000 - CAP);
}

static void test_ring_indices_wrap(void **state)
{
    (void)state;
    rtd_ring_t r;
    rec_t a, b;
    assert_int_equal(rtd_ring_init(&r, store, sizeof store / sizeof store[0], CAP, sizeof(rec_t),
                                   RTD_RING_REFUSE_NEW), RTD_OK);
    /* start just below 2^32: the same as after 49 days at 1 kHz */
    const uint32_t start = 0xfffffffcu;
    atomic_store(&r.head, start);
    atomic_store(&r.tail, start);
    for (uint32_t s = 0; s < CAP; s++)
        atomic_store(&r.store[s * (1u + r.words)], 2u * (start + s - CAP) + 2u);
    for (uint32_t k = 0; k < 20; k++) {
        make_rec(&a, start + k);
        assert_int_equal(rtd_ring_push(&r, &a), 1);
        assert_int_equal(rtd_ring_pop(&r, &b), 1);
        assert_int_equal(b.index, start + k);
        assert_true(rec_ok(&b));
    }
    assert_int_equal(rtd_ring_pop(&r, &b), 0);
}

/* A record whose size is not a multiple of 4: the last word is partial, and nothing past
 * the record is written on pop. */
static void test_ring_odd_size_records(void **state)
{
    (void)state;
    static rtd_ring_word_t st7[RTD_RING_STORAGE(4, 7)];
    rtd_ring_t r;
    assert_int_equal(rtd_ring_init(&r, st7, sizeof st7 / sizeof st7[0], 4, 7, RTD_RING_DROP_OLDEST), RTD_OK);
    assert_int_equal(rtd_ring_init(&r, st7, RTD_RING_STORAGE(4, 7) - 1, 4, 7, RTD_RING_DROP_OLDEST), RTD_E_ARG);
    assert_int_equal(rtd_ring_init(&r, st7, sizeof st7 / sizeof st7[0], 4, 7, RTD_RING_DROP_OLDEST), RTD_OK);
    for (int i = 0; i < 6; i++) {
        const unsigned char in[7] = { (unsigned char)i, 1, 2, 3, 4, 5, (unsigned char)(0xf0 + i) };
        assert_int_equal(rtd_ring_push(&r, in), 1);
    }
    for (int i = 2; i < 6; i++) {
        unsigned char out[9];
        memset(out, 0xee, sizeof out);
        assert_int_equal(rtd_ring_pop(&r, out), 1);
        const unsigned char want[9] = { (unsigned char)i, 1, 2, 3, 4, 5, (unsigned char)(0xf0 + i), 0xee, 0xee };
        assert_memory_equal(out, want, sizeof want);
    }
    assert_int_equal(rtd_ring_dropped(&r), 2);
}

/* ---------------------------------------------------------------- two threads */
#define N_ITEMS 50000u
typedef struct {
    rtd_ring_t r;
    _Atomic int done;
    uint32_t got, bad, order, refusals;
} stress_t;

static void *producer(void *arg)
{
    stress_t *s = arg;
    rec_t a;
    for (uint32_t i = 0; i < N_ITEMS; i++) {
        make_rec(&a, i);
        while (!rtd_ring_push(&s->r, &a)) /* REFUSE_NEW: the test's producer waits; a loop would not */
            sched_yield();
        if ((i & 1023u) == 0)
            sched_yield();
    }
    atomic_store(&s->done, 1);
    return NULL;
}

static void *producer_overwrite(void *arg)
{
    stress_t *s = arg;
    rec_t a;
    for (uint32_t i = 0; i < N_ITEMS; i++) {
        make_rec(&a, i);
        if (!rtd_ring_push(&s->r, &a))
            s->refusals++; /* cmocka's asserts are not for other threads */
        for (volatile int k = 0; k < (int)(i % 512u); k++) /* vary the pace: laps and overlaps */
            ;
    }
    atomic_store(&s->done, 1);
    return NULL;
}

static void consume(stress_t *s)
{
    rec_t b;
    int64_t last = -1;
    for (;;) {
        const int done = atomic_load(&s->done);
        int any = 0;
        while (rtd_ring_pop(&s->r, &b)) {
            any = 1;
            s->got++;
            if (!rec_ok(&b))
                s->bad++;
            if ((int64_t)b.index <= last)
                s->order++;
            last = b.index;
        }
        if (done && !any)
            break;
        if (!any)
            sched_yield();
    }
}

static void run_stress(rtd_ring_policy_t policy, void *(*fn)(void *))
{
    static stress_t s;
    memset(&s, 0, sizeof s);
    assert_int_equal(rtd_ring_init(&s.r, store, sizeof store / sizeof store[0], CAP, sizeof(rec_t), policy), RTD_OK);
    pthread_t th;
    assert_int_equal(pthread_create(&th, NULL, fn, &s), 0);
    consume(&s);
    pthread_join(th, NULL);
    printf("policy %d: %u pushed, %u popped, %u dropped, %u torn, %u out of order\n", (int)policy,
           rtd_ring_pushed(&s.r), s.got, rtd_ring_dropped(&s.r), s.bad, s.order);
    assert_int_equal(s.bad, 0);
    if (policy == RTD_RING_DROP_OLDEST)
        assert_int_equal(s.refusals, 0);
    assert_int_equal(s.order, 0);
    assert_int_equal(rtd_ring_pushed(&s.r), N_ITEMS);
    assert_int_equal(s.got + rtd_ring_dropped(&s.r), N_ITEMS);
    if (policy == RTD_RING_REFUSE_NEW)
        assert_int_equal(s.got, N_ITEMS);
}

static void test_ring_two_threads_refuse_new(void **state)
{
    (void)state;
    run_stress(RTD_RING_REFUSE_NEW, producer);
}

static void test_ring_two_threads_drop_oldest(void **state)
{
    (void)state;
    run_stress(RTD_RING_DROP_OLDEST, producer_overwrite);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ring_init_rejects),
        cmocka_unit_test(test_ring_refuse_new_keeps_everything_queued),
        cmocka_unit_test(test_ring_drop_oldest_keeps_the_newest),
        cmocka_unit_test(test_ring_indices_wrap),
        cmocka_unit_test(test_ring_odd_size_records),
        cmocka_unit_test(test_ring_two_threads_refuse_new),
        cmocka_unit_test(test_ring_two_threads_drop_oldest),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
