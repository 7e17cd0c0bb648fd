/*
 * The monitor (rtd_lcm_mon_t) and fault row 17: a monitor that is absent, slow or failing
 * leaves the loop's behaviour unchanged (its outputs bit-identical to a run without any
 * monitor), every push succeeds without waiting, the oldest snapshots are dropped and the
 * drops are counted and published; decimation keeps one period in decim.
 * The loop here is a deterministic closed loop of its own (the simulator's plant on the
 * 2-link arm under a PD law) so this test needs no controller program; the push cost is
 * reported as a figure, never asserted.
 */
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "lcm_test.h"
#include "rtd/linux/lcmio.h"
#include "rtd/models.h"
#include "rtd_test.h"
#include "sim/plant.h"

static rtd_lcm_mon_t mon;

/* ---------------------------------------------------------------- a subscriber */
static rtd_controller_status_t last;
static int n_status;
static int64_t prev_period;
static int order_bad;
static void on_status(const lcm_recv_buf_t *rb, const char *ch, const rtd_controller_status_t *m, void *u)
{
    (void)rb; (void)ch; (void)u;
    if (n_status > 0 && m->period <= prev_period)
        order_bad++;
    prev_period = m->period;
    last = *m;
    n_status++;
}

static void sleep_us(long us)
{
    const struct timespec ts = { us / 1000000, (us % 1000000) * 1000L };
    nanosleep(&ts, NULL);
}

/* ---------------------------------------------------------------- the publish seams */
static _Atomic int slow_calls;
static int slow_publish(void *ctx, lcm_t *l, const char *ch, const void *data, unsigned len)
{
    (void)ctx;
    atomic_fetch_add(&slow_calls, 1);
    sleep_us(20000); /* a congested channel: 20 ms per message */
    return lcm_publish(l, ch, data, len);
}
/* Records what the monitor hands to LCM (the wire may lose a burst: LCM is UDP), then sends it. */
static rtd_controller_status_t captured[RTD_LCM_MON_CAP + 8];
static int n_captured;
static int capture_publish(void *ctx, lcm_t *l, const char *ch, const void *data, unsigned len)
{
    (void)ctx;
    if (n_captured < (int)(sizeof captured / sizeof captured[0]))
        assert_int_equal(rtd_controller_status_t_decode(data, 0, (int)len, &captured[n_captured++]), (int)len);
    return lcm_publish(l, ch, data, len);
}
static int failing_publish(void *ctx, lcm_t *l, const char *ch, const void *data, unsigned len)
{
    (void)ctx; (void)l; (void)ch; (void)data; (void)len;
    return -1;
}

/* ---------------------------------------------------------------- the loop */
#define PERIODS 400
typedef struct {
    double q[PERIODS][2], tau[PERIODS][2];
    uint64_t push_ns[PERIODS];
} trace_t;

static uint64_t now_ns(void) { return (uint64_t)rtd_lcm_now_ns(); }

/* A PD loop on the plant; with m, it fills and pushes a snapshot every period. */
static void run_loop(trace_t *tr, rtd_lcm_mon_t *m, long sleep_each_us)
{
    static rtd_sim_plant_t plant;
    const double q0[2] = { 0.3, -0.2 };
    rtd_sim_plant_init(&plant, &rtd_model_lecture_2link, q0);
    rtd_controller_status_t snap;
    memset(&snap, 0, sizeof snap);
    snap.n = 2;
    for (int k = 0; k < PERIODS; k++) {
        const double qd_des[2] = { 0, 0 }, q_des[2] = { 0.5 * sin(k * 0.01), 0.2 };
        double tau[2];
        for (int j = 0; j < 2; j++)
            tau[j] = 40.0 * (q_des[j] - plant.q[j]) + 4.0 * (qd_des[j] - plant.qd[j]);
        rtd_sim_plant_step(&plant, 1e-3, tau);
        for (int j = 0; j < 2; j++) {
            tr->q[k][j] = plant.q[j];
            tr->tau[k][j] = tau[j];
        }
        if (m) {
            snap.period = k;
            snap.periods = (int64_t)k + 1;
            snap.state = RTD_CONTROLLER_STATUS_T_STATE_RUN;
            for (int j = 0; j < 2; j++) {
                snap.q[j] = plant.q[j];
                snap.qd[j] = plant.qd[j];
                snap.q_des[j] = q_des[j];
                snap.tau_cmd[j] = tau[j];
            }
            const uint64_t t0 = now_ns();
            const int ok = rtd_lcm_mon_push(m, &snap);
            tr->push_ns[k] = now_ns() - t0;
            assert_int_equal(ok, 1);
        }
        if (sleep_each_us)
            sleep_us(sleep_each_us);
    }
}

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}
static void report(const char *what, trace_t *tr)
{
    uint64_t s[PERIODS];
    memcpy(s, tr->push_ns, sizeof s);
    qsort(s, PERIODS, sizeof s[0], cmp_u64);
    printf("figure: push %s: p50 %llu ns, p99 %llu ns, max %llu ns over %d periods\n", what,
           (unsigned long long)s[PERIODS / 2], (unsigned long long)s[PERIODS * 99 / 100],
           (unsigned long long)s[PERIODS - 1], PERIODS);
}

static trace_t reference, with_mon;

static int setup(void **state)
{
    (void)state;
    run_loop(&reference, NULL, 0);
    return 0;
}

/* Absent: opened, never started. */
static void test_mon_absent_loop_unchanged_drops_counted(void **state)
{
    (void)state;
    rtd_lcm_mon_cfg_t cfg = { .url = lcm_test_url(7711), .publish = capture_publish };
    assert_int_equal(rtd_lcm_mon_open(&mon, &cfg), RTD_OK);
    run_loop(&with_mon, &mon, 0);
    assert_memory_equal(&with_mon.q, &reference.q, sizeof reference.q);
    assert_memory_equal(&with_mon.tau, &reference.tau, sizeof reference.tau);
    report("no consumer", &with_mon);
    /* a late consumer finds the newest RTD_LCM_MON_CAP and the count of the rest */
    lcm_t *rx = lcm_create(lcm_test_url(7711));
    rtd_controller_status_t_subscription_t *sub = rtd_controller_status_t_subscribe(rx, RTD_LCM_CH_STATUS, on_status, NULL);
    n_status = 0;
    order_bad = 0;
    n_captured = 0;
    assert_int_equal(rtd_lcm_mon_poll(&mon), RTD_LCM_MON_CAP);
    assert_int_equal(n_captured, RTD_LCM_MON_CAP);
    for (int k = 0; k < RTD_LCM_MON_CAP; k++) {
        assert_int_equal(captured[k].period, PERIODS - RTD_LCM_MON_CAP + k);
        assert_int_equal(captured[k].mon_pushed, PERIODS);
        assert_int_equal(captured[k].mon_dropped, PERIODS - RTD_LCM_MON_CAP);
        assert_near(captured[k].q[0], reference.q[PERIODS - RTD_LCM_MON_CAP + k][0], 0);
    }
    /* and over the wire (a burst of 64 kB may lose some in the socket: LCM is lossy) */
    lcm_test_wait(rx, &n_status, RTD_LCM_MON_CAP, 1000);
    printf("figure: burst of %d status messages: %d received by a late subscriber\n", RTD_LCM_MON_CAP, n_status);
    assert_true(n_status >= 1);
    assert_int_equal(order_bad, 0);
    assert_int_equal(last.mon_dropped, PERIODS - RTD_LCM_MON_CAP);
    rtd_controller_status_t_unsubscribe(rx, sub);
    lcm_destroy(rx);
    rtd_lcm_mon_close(&mon);
}

/* Slow: every publish takes 20 ms while the loop runs at about 1 kHz. */
static void test_mon_slow_loop_unchanged_drops_oldest(void **state)
{
    (void)state;
    lcm_t *rx = lcm_create(lcm_test_url(7712));
    rtd_controller_status_t_subscription_t *sub = rtd_controller_status_t_subscribe(rx, RTD_LCM_CH_STATUS, on_status, NULL);
    n_status = 0;
    order_bad = 0;
    rtd_lcm_mon_cfg_t cfg = { .url = lcm_test_url(7712), .publish = slow_publish };
    assert_int_equal(rtd_lcm_mon_open(&mon, &cfg), RTD_OK);
    assert_int_equal(rtd_lcm_mon_start(&mon), RTD_OK);
    run_loop(&with_mon, &mon, 1000);
    assert_memory_equal(&with_mon.q, &reference.q, sizeof reference.q);
    assert_memory_equal(&with_mon.tau, &reference.tau, sizeof reference.tau);
    report("slow consumer (20 ms per publish)", &with_mon);
    rtd_lcm_mon_close(&mon);
    lcm_test_wait(rx, &n_status, (int)atomic_load(&mon.published), 2000);
    const uint32_t dropped = rtd_ring_dropped(&mon.ring);
    printf("figure: slow monitor: %d pushed, %u published, %u dropped (oldest), %u not popped at close\n", PERIODS,
           atomic_load(&mon.published), dropped, PERIODS - atomic_load(&mon.published) - dropped);
    assert_true(dropped > 0);
    assert_true(atomic_load(&mon.published) > 0);
    /* the wire: LCM is UDP and this subscriber reads only at the end, so its socket holds about
     * 30 of these (the loopback's per-datagram overhead): count what arrived, check it is in order */
    printf("figure: slow monitor: %d of %u published received by a subscriber that reads at the end\n", n_status,
           atomic_load(&mon.published));
    assert_int_equal(atomic_load(&slow_calls), (int)atomic_load(&mon.published));
    assert_true(n_status >= 1 && n_status <= (int)atomic_load(&mon.published));
    assert_int_equal(order_bad, 0);
    assert_true(last.mon_dropped > 0); /* the drops reached the subscriber */
    assert_true(last.mon_dropped <= dropped);
    rtd_controller_status_t_unsubscribe(rx, sub);
    lcm_destroy(rx);
}

/* Failing: every publish refused; counted, the loop unchanged. */
static void test_mon_failing_publish_counted(void **state)
{
    (void)state;
    rtd_lcm_mon_cfg_t cfg = { .url = lcm_test_url(7713), .publish = failing_publish };
    assert_int_equal(rtd_lcm_mon_open(&mon, &cfg), RTD_OK);
    assert_int_equal(rtd_lcm_mon_start(&mon), RTD_OK);
    run_loop(&with_mon, &mon, 0);
    assert_memory_equal(&with_mon.tau, &reference.tau, sizeof reference.tau);
    rtd_lcm_mon_close(&mon);
    rtd_lcm_mon_poll(&mon); /* what the thread left */
    assert_int_equal(atomic_load(&mon.published), 0);
    assert_int_equal(atomic_load(&mon.publish_failed) + rtd_ring_dropped(&mon.ring), PERIODS);
}

/* Decimation by period index: one in 10 published, also across drops. */
static void test_mon_decimation(void **state)
{
    (void)state;
    lcm_t *rx = lcm_create(lcm_test_url(7714));
    rtd_controller_status_t_subscription_t *sub = rtd_controller_status_t_subscribe(rx, RTD_LCM_CH_STATUS, on_status, NULL);
    n_status = 0;
    order_bad = 0;
    rtd_lcm_mon_cfg_t cfg = { .url = lcm_test_url(7714), .decim = 10 };
    assert_int_equal(rtd_lcm_mon_open(&mon, &cfg), RTD_OK);
    rtd_controller_status_t snap;
    memset(&snap, 0, sizeof snap);
    int published = 0;
    for (int k = 0; k < 100; k++) {
        snap.period = k;
        rtd_lcm_mon_push(&mon, &snap);
        published += rtd_lcm_mon_poll(&mon);
    }
    assert_int_equal(published, 10);
    lcm_test_wait(rx, &n_status, 10, 2000);
    assert_int_equal(n_status, 10);
    assert_int_equal(last.period, 90);
    /* 200 more without a consumer: 64 survive, decimation picks by index among them */
    for (int k = 100; k < 300; k++) {
        snap.period = k;
        rtd_lcm_mon_push(&mon, &snap);
    }
    published = rtd_lcm_mon_poll(&mon);
    assert_int_equal(published, 7); /* 236, 246, ..., 296 */
    lcm_test_wait(rx, &n_status, 17, 2000);
    assert_int_equal(last.period, 296);
    assert_int_equal(last.mon_dropped, 200 - RTD_LCM_MON_CAP);
    assert_int_equal(atomic_load(&mon.skipped), 90 + (RTD_LCM_MON_CAP - 7));
    rtd_lcm_mon_close(&mon);
    rtd_controller_status_t_unsubscribe(rx, sub);
    lcm_destroy(rx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mon_absent_loop_unchanged_drops_counted),
        cmocka_unit_test(test_mon_slow_loop_unchanged_drops_oldest),
        cmocka_unit_test(test_mon_failing_publish_counted),
        cmocka_unit_test(test_mon_decimation),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
