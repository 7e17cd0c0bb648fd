/*
 * Commands in (rtd_lcm_cmd_parse, rtd_lcm_cmdin_t) and the joint transport's input checks:
 * malformed, truncated, wrong-fingerprint, trailing-byte, wrong-count, non-finite, out-of-limit
 * and unknown-mode messages are rejected with their reason and counted, over real LCM as well
 * as directly; nothing rejected reaches the loop's ring; random mutations never crash.
 */
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "lcm_test.h"
#include "rtd/linux/lcmio.h"
#include "rtd_test.h"

#define NJ 3

static rtd_lcm_cmd_limits_t lim3(void)
{
    rtd_lcm_cmd_limits_t l;
    memset(&l, 0, sizeof l);
    l.n = NJ;
    for (int j = 0; j < NJ; j++) {
        l.q_min[j] = -1.0 - j;
        l.q_max[j] = 1.0 + j;
    }
    return l;
}

static int enc_traj(unsigned char *buf, int n, int n_wp, double v)
{
    rtd_trajectory_t m;
    memset(&m, 0, sizeof m);
    m.seq = 1;
    m.n = (int8_t)n;
    m.n_wp = (int16_t)n_wp;
    for (int k = 0; k < 16; k++)
        for (int j = 0; j < 16; j++)
            m.wp[k][j] = (k < n_wp && j < n) ? v * (k + 1) / (n_wp + 1) : 0.0;
    return rtd_trajectory_t_encode(buf, 0, 4096, &m);
}

static int enc_setpoint(unsigned char *buf, int n, const double *q)
{
    rtd_setpoint_t m;
    memset(&m, 0, sizeof m);
    m.n = (int8_t)n;
    for (int j = 0; j < n; j++)
        m.q[j] = q[j];
    return rtd_setpoint_t_encode(buf, 0, 4096, &m);
}

static int enc_mode(unsigned char *buf, int mode)
{
    rtd_mode_command_t m = { .utime = 5, .seq = 6, .mode = (int8_t)mode };
    return rtd_mode_command_t_encode(buf, 0, 4096, &m);
}

static void test_cmd_parse_accepts_valid(void **state)
{
    (void)state;
    const rtd_lcm_cmd_limits_t L = lim3();
    unsigned char buf[4096];
    rtd_lcm_cmd_t c;
    int len = enc_traj(buf, NJ, 4, 0.9);
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len, &L, &c, NULL, NULL), RTD_OK);
    assert_int_equal(c.kind, RTD_LCM_CMD_TRAJ);
    assert_int_equal(c.n_wp, 4);
    assert_near(rtd_to_double(c.wp[3 * NJ + 2]), 0.9 * 4 / 5, TOLQ(1e-15, 1e-7, 1e-4));
    const double q[NJ] = { 0.5, -1.5, 2.9 };
    len = enc_setpoint(buf, NJ, q);
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_SETPOINT, buf, (size_t)len, &L, &c, NULL, NULL), RTD_OK);
    assert_int_equal(c.kind, RTD_LCM_CMD_TRAJ);
    assert_int_equal(c.n_wp, 1);
    assert_near(rtd_to_double(c.wp[1]), -1.5, TOLQ(1e-15, 1e-7, 1e-4));
    for (int mode = 1; mode <= 4; mode++) {
        len = enc_mode(buf, mode);
        assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_MODE, buf, (size_t)len, &L, &c, NULL, NULL), RTD_OK);
        assert_int_equal(c.kind, RTD_LCM_CMD_MODE);
        assert_int_equal(c.mode, mode);
    }
}

static void test_cmd_parse_rejects_each_reason(void **state)
{
    (void)state;
    const rtd_lcm_cmd_limits_t L = lim3();
    unsigned char buf[4096];
    rtd_lcm_cmd_t c, before;
    memset(&c, 0x5a, sizeof c);
    before = c;
    int where, wpw;
    int len = enc_traj(buf, NJ, 2, 0.5);
    /* truncated at every length */
    for (int k = 0; k < len; k++)
        assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)k, &L, &c, NULL, NULL),
                         RTD_E_LCM_DECODE);
    /* trailing bytes */
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len + 1, &L, &c, NULL, NULL), RTD_E_LCM_SIZE);
    /* a fingerprint bit flipped, and a message of another type on the channel */
    buf[3] ^= 0x10;
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len, &L, &c, NULL, NULL),
                     RTD_E_LCM_FINGERPRINT);
    buf[3] ^= 0x10;
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_SETPOINT, buf, (size_t)len, &L, &c, NULL, NULL), RTD_E_LCM_FINGERPRINT);
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_MODE, buf, (size_t)len, &L, &c, NULL, NULL), RTD_E_LCM_FINGERPRINT);
    /* counts */
    len = enc_traj(buf, NJ + 1, 2, 0.5);
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len, &L, &c, NULL, NULL), RTD_E_LCM_SIZE);
    len = enc_traj(buf, NJ, 0, 0.5);
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len, &L, &c, NULL, NULL), RTD_E_LCM_SIZE);
    len = enc_traj(buf, NJ, 17, 0.5);
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len, &L, &c, NULL, NULL), RTD_E_LCM_SIZE);
    len = enc_traj(buf, NJ, -3, 0.5);
    assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len, &L, &c, NULL, NULL), RTD_E_LCM_SIZE);
    /* non-finite in every joint, and out of the soft limits, each named */
    const double specials[] = { NAN, INFINITY, -INFINITY };
    for (int s = 0; s < 3; s++)
        for (int j = 0; j < NJ; j++) {
            double q[NJ] = { 0, 0, 0 };
            q[j] = specials[s];
            len = enc_setpoint(buf, NJ, q);
            assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_SETPOINT, buf, (size_t)len, &L, &c, &where, &wpw),
                             RTD_E_NOT_FINITE);
            assert_int_equal(where, j);
            assert_int_equal(wpw, 0);
        }
    for (int j = 0; j < NJ; j++) {
        double q[NJ] = { 0, 0, 0 };
        q[j] = L.q_max[j] + 1e-9;
        len = enc_setpoint(buf, NJ, q);
        assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_SETPOINT, buf, (size_t)len, &L, &c, &where, NULL), RTD_E_LIMITS);
        assert_int_equal(where, j);
        q[j] = 1e300;
        len = enc_setpoint(buf, NJ, q);
        assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_SETPOINT, buf, (size_t)len, &L, &c, &where, NULL), RTD_E_LIMITS);
    }
    /* a NaN in the last waypoint of a trajectory */
    {
        rtd_trajectory_t m;
        memset(&m, 0, sizeof m);
        m.n = NJ;
        m.n_wp = 3;
        m.wp[2][1] = NAN;
        len = rtd_trajectory_t_encode(buf, 0, 4096, &m);
        assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_TRAJECTORY, buf, (size_t)len, &L, &c, &where, &wpw),
                         RTD_E_NOT_FINITE);
        assert_int_equal(where, 1);
        assert_int_equal(wpw, 2);
    }
    /* unknown modes */
    const int bad_modes[] = { 0, 5, -1, 127, -128 };
    for (size_t k = 0; k < sizeof bad_modes / sizeof bad_modes[0]; k++) {
        len = enc_mode(buf, bad_modes[k]);
        assert_int_equal(rtd_lcm_cmd_parse(RTD_LCM_IN_MODE, buf, (size_t)len, &L, &c, NULL, NULL), RTD_E_LCM_MODE);
    }
    /* nothing rejected ever touched the output */
    assert_memory_equal(&c, &before, sizeof c);
}

/* Random mutations of valid messages: never a crash or a read past the length (the
 * sanitizer build checks), and whatever is accepted is finite and inside the limits. */
static void test_cmd_parse_mutations(void **state)
{
    (void)state;
    const rtd_lcm_cmd_limits_t L = lim3();
    unsigned char base[4096], buf[4096];
    int accepted = 0, rejected = 0;
    for (int trial = 0; trial < 3000; trial++) {
        const rtd_lcm_in_kind_t kind = (rtd_lcm_in_kind_t)(trial % 3);
        const double q[NJ] = { 0.1, 0.2, 0.3 };
        const int len = kind == RTD_LCM_IN_TRAJECTORY ? enc_traj(base, NJ, 3, 0.8)
                      : kind == RTD_LCM_IN_SETPOINT   ? enc_setpoint(base, NJ, q)
                                                      : enc_mode(base, 2);
        int n = len;
        memcpy(buf, base, (size_t)len);
        const int edits = 1 + (int)rtd_test_uniform(0, 4);
        for (int e = 0; e < edits; e++)
            buf[(int)rtd_test_uniform(8, len - 1e-9)] = (unsigned char)rtd_test_uniform(0, 256);
        if (trial % 7 == 0)
            n = (int)rtd_test_uniform(0, len);
        /* an exact-size copy on the heap, so the sanitizer sees any read past it */
        unsigned char *exact = malloc((size_t)(n > 0 ? n : 1));
        memcpy(exact, buf, (size_t)n);
        rtd_lcm_cmd_t c;
        const rtd_err_t r = rtd_lcm_cmd_parse(kind, exact, (size_t)n, &L, &c, NULL, NULL);
        free(exact);
        if (r == RTD_OK) {
            accepted++;
            for (int k = 0; k < c.n_wp; k++)
                for (int j = 0; j < NJ; j++) {
                    const double v = rtd_to_double(c.wp[k * NJ + j]);
                    assert_true(isfinite(v) && v >= L.q_min[j] - 1e-4 && v <= L.q_max[j] + 1e-4);
                }
            if (c.kind == RTD_LCM_CMD_MODE)
                assert_true(c.mode >= 1 && c.mode <= 4);
        } else {
            rejected++;
        }
    }
    printf("mutations: %d accepted, %d rejected\n", accepted, rejected);
    assert_true(rejected > 0 && accepted > 0);
}

/* ---------------------------------------------------------------- over LCM, with the thread */
static rtd_lcm_cmdin_t cmdin;

static void sleep_ms(int ms)
{
    const struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000L };
    nanosleep(&ts, NULL);
}

static void wait_received(uint32_t want)
{
    for (int i = 0; i < 300 && atomic_load(&cmdin.diag.received) < want; i++)
        sleep_ms(10);
}

static void test_cmdin_over_lcm_counts_and_queues(void **state)
{
    (void)state;
    const char *url = lcm_test_url(7702);
    rtd_lcm_cmdin_cfg_t cfg = { .url = url, .lim = lim3() };
    assert_int_equal(rtd_lcm_cmdin_open(&cmdin, &cfg), RTD_OK);
    assert_int_equal(rtd_lcm_cmdin_start(&cmdin), RTD_OK);
    lcm_t *tx = lcm_create(url);
    assert_non_null(tx);
    unsigned char buf[4096];
    uint32_t sent = 0;
    /* 2 good ones */
    int len = enc_traj(buf, NJ, 2, 0.5);
    assert_int_equal(lcm_publish(tx, RTD_LCM_CH_TRAJECTORY, buf, (unsigned)len), 0), sent++;
    len = enc_mode(buf, RTD_MODE_COMMAND_T_STOP);
    assert_int_equal(lcm_publish(tx, RTD_LCM_CH_MODE, buf, (unsigned)len), 0), sent++;
    wait_received(sent);
    /* bad: truncated, wrong fingerprint (a mode on the trajectory channel), trailing byte,
     * non-finite, out of limits, wrong count, unknown mode, 3 random bytes */
    len = enc_traj(buf, NJ, 2, 0.5);
    lcm_publish(tx, RTD_LCM_CH_TRAJECTORY, buf, (unsigned)len - 9), sent++;
    len = enc_mode(buf, 1);
    lcm_publish(tx, RTD_LCM_CH_TRAJECTORY, buf, (unsigned)len), sent++;
    len = enc_mode(buf, 1);
    lcm_publish(tx, RTD_LCM_CH_MODE, buf, (unsigned)len + 1), sent++;
    const double qnan[NJ] = { 0, NAN, 0 }, qfar[NJ] = { 0, 0, 99 };
    len = enc_setpoint(buf, NJ, qnan);
    lcm_publish(tx, RTD_LCM_CH_SETPOINT, buf, (unsigned)len), sent++;
    len = enc_setpoint(buf, NJ, qfar);
    lcm_publish(tx, RTD_LCM_CH_SETPOINT, buf, (unsigned)len), sent++;
    len = enc_setpoint(buf, NJ - 1, qfar);
    lcm_publish(tx, RTD_LCM_CH_SETPOINT, buf, (unsigned)len), sent++;
    len = enc_mode(buf, 9);
    lcm_publish(tx, RTD_LCM_CH_MODE, buf, (unsigned)len), sent++;
    lcm_publish(tx, RTD_LCM_CH_MODE, "abc", 3), sent++;
    wait_received(sent);
    assert_int_equal(atomic_load(&cmdin.diag.received), sent);
    assert_int_equal(atomic_load(&cmdin.diag.accepted), 2);
    assert_int_equal(atomic_load(&cmdin.diag.rej_decode), 2);
    assert_int_equal(atomic_load(&cmdin.diag.rej_fingerprint), 1);
    assert_int_equal(atomic_load(&cmdin.diag.rej_size), 2);
    assert_int_equal(atomic_load(&cmdin.diag.rej_nonfinite), 1);
    assert_int_equal(atomic_load(&cmdin.diag.rej_limits), 1);
    assert_int_equal(atomic_load(&cmdin.diag.rej_mode), 1);
    assert_int_equal(rtd_lcm_cmdin_rejected(&cmdin), 8);
    assert_int_equal(atomic_load(&cmdin.diag.last_err), RTD_E_LCM_DECODE);
    /* the loop sees exactly the two good ones, in order */
    rtd_lcm_cmd_t c;
    assert_int_equal(rtd_lcm_cmdin_take(&cmdin, &c), 1);
    assert_int_equal(c.kind, RTD_LCM_CMD_TRAJ);
    assert_int_equal(c.n_wp, 2);
    assert_int_equal(rtd_lcm_cmdin_take(&cmdin, &c), 1);
    assert_int_equal(c.kind, RTD_LCM_CMD_MODE);
    assert_int_equal(c.mode, RTD_MODE_COMMAND_T_STOP);
    assert_int_equal(rtd_lcm_cmdin_take(&cmdin, &c), 0);
    /* a loop that does not take: the ring fills, the rest are counted, the first kept */
    for (int k = 0; k < RTD_LCM_CMD_CAP + 5; k++) {
        len = enc_mode(buf, 1 + k % 4);
        lcm_publish(tx, RTD_LCM_CH_MODE, buf, (unsigned)len), sent++;
        if (k % 4 == 3)
            wait_received(sent);
    }
    wait_received(sent);
    assert_int_equal(atomic_load(&cmdin.diag.ring_full), 5);
    for (int k = 0; k < RTD_LCM_CMD_CAP; k++) {
        assert_int_equal(rtd_lcm_cmdin_take(&cmdin, &c), 1);
        assert_int_equal(c.mode, 1 + k % 4);
    }
    assert_int_equal(rtd_lcm_cmdin_take(&cmdin, &c), 0);
    lcm_destroy(tx);
    rtd_lcm_cmdin_close(&cmdin);
}

static void test_cmdin_open_rejects_bad_limits(void **state)
{
    (void)state;
    rtd_lcm_cmdin_cfg_t cfg = { .lim = lim3() };
    cfg.lim.q_min[1] = NAN;
    assert_int_equal(rtd_lcm_cmdin_open(&cmdin, &cfg), RTD_E_ARG);
    cfg.lim = lim3();
    cfg.lim.q_min[2] = 5;
    assert_int_equal(rtd_lcm_cmdin_open(&cmdin, &cfg), RTD_E_ARG);
    cfg.lim.n = 0;
    assert_int_equal(rtd_lcm_cmdin_open(&cmdin, &cfg), RTD_E_ARG);
    /* a model with more joints than the messages hold (a 29-joint humanoid): refused, with a
     * line on stderr naming 29 and 16, never truncated */
    cfg.lim = lim3();
    cfg.lim.n = 29;
    assert_int_equal(rtd_lcm_cmdin_open(&cmdin, &cfg), RTD_E_LCM_SIZE);
    rtd_lcm_joint_t big;
    assert_int_equal(rtd_lcm_joint_open(&big, NULL, 29, 0), RTD_E_LCM_SIZE);
    assert_int_equal(rtd_lcm_joint_open(&big, NULL, RTD_LCM_MAX_JOINTS + 1, 1), RTD_E_LCM_SIZE);
}

/* The joint transport: bad states (and commands, on the simulator's side) are counted and
 * leave the newest valid one in place. */
static void test_joint_transport_rejects_bad_messages(void **state)
{
    (void)state;
    const char *url = lcm_test_url(7703);
    static rtd_lcm_joint_t ctl, sim;
    assert_int_equal(rtd_lcm_joint_open(&ctl, url, NJ, 0), RTD_OK);
    assert_int_equal(rtd_lcm_joint_open(&sim, url, NJ, 1), RTD_OK);
    rtd_joint_state_t st;
    memset(&st, 0, sizeof st);
    st.q[0] = 0.25;
    assert_int_equal(rtd_lcm_joint_send_state(&sim, &st), RTD_OK);
    int got = 0;
    for (int i = 0; i < 200 && !got; i++)
        got = rtd_lcm_joint_poll(&ctl, 10);
    assert_int_equal(got, 1);
    assert_int_equal(ctl.state.q[0], 0.25);
    assert_int_equal(ctl.rx_count, 1);
    lcm_t *tx = lcm_create(url);
    unsigned char buf[4096];
    st.q[0] = NAN;
    st.n = NJ;
    int len = rtd_joint_state_t_encode(buf, 0, 4096, &st);
    lcm_publish(tx, RTD_LCM_CH_JOINT_STATE, buf, (unsigned)len);
    st.q[0] = 0.5;
    st.n = NJ + 1;
    len = rtd_joint_state_t_encode(buf, 0, 4096, &st);
    lcm_publish(tx, RTD_LCM_CH_JOINT_STATE, buf, (unsigned)len);
    st.n = NJ;
    len = rtd_joint_state_t_encode(buf, 0, 4096, &st);
    lcm_publish(tx, RTD_LCM_CH_JOINT_STATE, buf, (unsigned)len - 1);
    lcm_publish(tx, RTD_LCM_CH_JOINT_STATE, buf, 5);
    rtd_joint_command_t jc;
    memset(&jc, 0, sizeof jc);
    jc.n = NJ;
    len = rtd_joint_command_t_encode(buf, 0, 4096, &jc);
    lcm_publish(tx, RTD_LCM_CH_JOINT_STATE, buf, (unsigned)len); /* wrong type */
    for (int i = 0; i < 100 && ctl.diag.rx_bad < 5; i++)
        rtd_lcm_joint_poll(&ctl, 10);
    assert_int_equal(ctl.diag.rx_bad, 5);
    assert_int_equal(ctl.diag.rx_msgs, 1);
    assert_int_equal(ctl.state.q[0], 0.25);
    assert_int_equal(rtd_lcm_joint_poll(&ctl, 0), 0);
    /* the simulator's side: a command with an unknown kind and one with an infinite gain */
    jc.kind[1] = 9;
    len = rtd_joint_command_t_encode(buf, 0, 4096, &jc);
    lcm_publish(tx, RTD_LCM_CH_JOINT_COMMAND, buf, (unsigned)len);
    jc.kind[1] = RTD_JOINT_COMMAND_T_KIND_SET;
    jc.kp[2] = INFINITY;
    len = rtd_joint_command_t_encode(buf, 0, 4096, &jc);
    lcm_publish(tx, RTD_LCM_CH_JOINT_COMMAND, buf, (unsigned)len);
    jc.kp[2] = 30;
    assert_int_equal(rtd_lcm_joint_send_cmd(&ctl, &jc), RTD_OK);
    got = 0;
    for (int i = 0; i < 200 && sim.diag.rx_msgs + sim.diag.rx_bad < 3; i++)
        got |= rtd_lcm_joint_poll(&sim, 10);
    assert_int_equal(got, 1);
    assert_int_equal(sim.diag.rx_bad, 2);
    assert_int_equal(sim.diag.rx_msgs, 1);
    assert_int_equal(sim.cmd.kp[2], 30);
    assert_int_equal(rtd_lcm_joint_send_cmd(&sim, &jc), RTD_E_ARG);
    lcm_destroy(tx);
    rtd_lcm_joint_close(&ctl);
    rtd_lcm_joint_close(&sim);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cmd_parse_accepts_valid),
        cmocka_unit_test(test_cmd_parse_rejects_each_reason),
        cmocka_unit_test(test_cmd_parse_mutations),
        cmocka_unit_test(test_cmdin_over_lcm_counts_and_queues),
        cmocka_unit_test(test_cmdin_open_rejects_bad_limits),
        cmocka_unit_test(test_joint_transport_rejects_bad_messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
