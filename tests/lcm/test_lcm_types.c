/*
 * Every LCM type through real LCM (udpm multicast inside the test's network namespace):
 * published with the generated _publish and with _encode + lcm_publish into a buffer of our
 * own, received with the generated _subscribe, equal field for field; encoded sizes fixed
 * (fixed-size arrays: nothing allocates on decode).
 */
#include <math.h>
#include <stdio.h>

#include "lcm_test.h"
#include "rtd/linux/lcmio.h"
#include "rtd_test.h"

static lcm_t *lcm;

static int setup(void **state)
{
    (void)state;
    lcm = lcm_create(lcm_test_url(7701));
    return lcm ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    lcm_destroy(lcm);
    return 0;
}

static void fill_bytes(void *p, size_t n, unsigned seed)
{
    unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        b[i] = (unsigned char)((seed + i * 131u) >> 1);
}
static void fill_d(double *x, int n) { rtd_test_fill(x, n, -10, 10); }

/* One type: fill, publish both ways, receive, compare. */
#define ROUND_TRIP(T, FILL)                                                                      \
    static T got_##T;                                                                            \
    static int count_##T;                                                                        \
    static void cb_##T(const lcm_recv_buf_t *rb, const char *ch, const T *msg, void *user)       \
    {                                                                                            \
        (void)rb; (void)ch; (void)user;                                                          \
        got_##T = *msg;                                                                          \
        count_##T++;                                                                             \
    }                                                                                            \
    static void test_round_trip_##T(void **state)                                                \
    {                                                                                            \
        (void)state;                                                                             \
        T m;                                                                                     \
        memset(&m, 0, sizeof m);                                                                 \
        FILL;                                                                                    \
        T##_subscription_t *sub = T##_subscribe(lcm, #T, cb_##T, NULL);                          \
        assert_non_null(sub);                                                                    \
        memset(&got_##T, 0, sizeof got_##T);                                                     \
        count_##T = 0;                                                                           \
        assert_int_equal(T##_publish(lcm, #T, &m), 0);                                           \
        lcm_test_wait(lcm, &count_##T, 1, 2000);                                                 \
        assert_int_equal(count_##T, 1);                                                          \
        assert_memory_equal(&got_##T, &m, sizeof m);                                             \
        unsigned char buf[4096];                                                                 \
        const int len = T##_encode(buf, 0, (int)sizeof buf, &m);                                 \
        assert_int_equal(len, T##_encoded_size(&m));                                             \
        printf(#T ": %d bytes\n", len);                                                          \
        m.utime += 1;                                                                            \
        assert_int_equal(T##_encode(buf, 0, (int)sizeof buf, &m), len);                          \
        assert_int_equal(lcm_publish(lcm, #T, buf, (unsigned)len), 0);                           \
        lcm_test_wait(lcm, &count_##T, 2, 2000);                                                 \
        assert_int_equal(count_##T, 2);                                                          \
        assert_memory_equal(&got_##T, &m, sizeof m);                                             \
        T##_unsubscribe(lcm, sub);                                                               \
    }

ROUND_TRIP(rtd_joint_state_t, {
    m.utime = 123456789; m.seq = -5; m.n = 7;
    fill_d(m.q, 16); fill_d(m.qd, 16); fill_d(m.tau, 16); fill_d(m.temp_c, 16);
    fill_bytes(m.has_temp, 16, 1); fill_bytes(m.err, 16, 2);
})
ROUND_TRIP(rtd_joint_command_t, {
    m.utime = -1; m.seq = 0x7fffffff; m.n = 16;
    fill_bytes(m.kind, 16, 3);
    fill_d(m.p_des, 16); fill_d(m.v_des, 16); fill_d(m.kp, 16); fill_d(m.kd, 16); fill_d(m.t_ff, 16);
})
ROUND_TRIP(rtd_controller_status_t, {
    m.utime = 42; m.period = 1ll << 40; m.state = RTD_CONTROLLER_STATUS_T_STATE_SOFT_STOP;
    m.faults = 0x1801; m.first_fault = 0x800; m.ramp = 0.25; m.n = 6;
    fill_d(m.q, 16); fill_d(m.qd, 16); fill_d(m.q_des, 16); fill_d(m.qd_des, 16);
    fill_d(m.tau_cmd, 16); fill_d(m.tau_meas, 16); fill_bytes(m.fresh, 16, 4);
    m.periods = 99; m.overruns = 1; m.miss_periods = 2; m.hold_periods = 3; m.clamped = 4;
    m.rate_limited = 5; m.traj_accepted = 6; m.traj_rejected = 7; m.tx_refused = 8; m.good_last100 = 97;
    m.cmd_accepted = 9; m.cmd_rejected = 10; m.cmd_ring_full = 11; m.cmd_last_error = RTD_E_LCM_FINGERPRINT;
    m.mon_pushed = 1000; m.mon_dropped = 12; m.mon_publish_failed = 13;
    m.period_p50_ns = 1000000; m.period_p99_ns = 1000500; m.period_max_ns = 1003000;
    m.compute_p50_ns = 2000; m.compute_p99_ns = 3000; m.compute_max_ns = 9000;
    m.latency_p50_ns = 50000; m.latency_p99_ns = 60000; m.latency_max_ns = 90000;
    m.n_bus = 2; m.bus_load[0] = 0.31; m.bus_load[1] = NAN;
})
ROUND_TRIP(rtd_trajectory_t, {
    m.utime = 7; m.seq = 8; m.n = 5; m.n_wp = 16;
    for (int k = 0; k < 16; k++) fill_d(m.wp[k], 16);
})
ROUND_TRIP(rtd_setpoint_t, { m.utime = 9; m.seq = 10; m.n = 3; fill_d(m.q, 16); })
ROUND_TRIP(rtd_mode_command_t, { m.utime = 11; m.seq = 12; m.mode = RTD_MODE_COMMAND_T_RESET; })

/* The NaN in bus_load above went through bit for bit (memory compare); a NaN is data here,
 * while commands reject it (test_lcm_cmd). Fingerprints differ between every pair of types. */
static void test_fingerprints_distinct(void **state)
{
    (void)state;
    const int64_t h[] = { __rtd_joint_state_t_get_hash(), __rtd_joint_command_t_get_hash(),
                          __rtd_controller_status_t_get_hash(), __rtd_trajectory_t_get_hash(),
                          __rtd_setpoint_t_get_hash(), __rtd_mode_command_t_get_hash() };
    for (int i = 0; i < 6; i++)
        for (int j = i + 1; j < 6; j++)
            assert_true(h[i] != h[j]);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_rtd_joint_state_t),
        cmocka_unit_test(test_round_trip_rtd_joint_command_t),
        cmocka_unit_test(test_round_trip_rtd_controller_status_t),
        cmocka_unit_test(test_round_trip_rtd_trajectory_t),
        cmocka_unit_test(test_round_trip_rtd_setpoint_t),
        cmocka_unit_test(test_round_trip_rtd_mode_command_t),
        cmocka_unit_test(test_fingerprints_distinct),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
