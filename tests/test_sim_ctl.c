/*
 * The control step in closed loop with the simulated drives and arm (sim/), frame by frame
 * through the real MIT codec on both sides (rtd/linux/mit_transport.h on the controller's, the
 * simulator's own decoder on the drives'), in lockstep: the fault table's rows injected by the
 * simulator and judged from what the drives received and applied.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/ctl.h"
#include "rtd/linux/mit_transport.h"
#include "rtd/models.h"
#include "rtd_test.h"
#include "sim/sim.h"

#define T 0.001
static const rtd_model_t *const M = &rtd_model_arm5;

static rtd_sim_t SIM;
static rtd_mit_transport_t MT;
static rtd_ctl_t C;
static rtd_ctl_params_t P;
static rtd_ctl_fb_t FB[RTD_MAX_JOINTS];
static rtd_ctl_cmd_t CMD[RTD_MAX_JOINTS];
static long K;          /* period index */
static int64_t TX_NS;   /* when the previous commands went out */
static double MAX_STEP; /* largest change of a drive's t_ff between two periods, N m */
static double PREV_TFF[5];
static int HAD[5];
static const rtd_real_t *WP;
static int WP_N;
static int RESET;

static void setup_rig(const char *const *faults, int n_faults)
{
    memset(&MT, 0, sizeof MT);
    for (int j = 0; j < 5; j++) {
        rtd_mit_joint_t *mj = &MT.joints[j];
        mj->can_id = (uint16_t)(j + 1);
        mj->reply_id = 0;
        mj->bus = 0;
        mj->reply_len = 8;
        mj->sign = (int8_t)(j == 1 ? -1 : 1);
        mj->q_zero = rtd_zero();
        /* per joint, as real drives: the big joints 144 N m, the slide 250 N, the small ones 18 N m
         * (a torque LSB of 0.0088 N m: the wrist's inertia is 0.007 kg m^2) */
        const rtd_mit_range_t big = RTD_MIT_RANGE_AK80_64, slide = RTD_MIT_RANGE_SYM(12.5, 8.0, 250.0, 500.0, 5.0),
                              small = RTD_MIT_RANGE_AK80_9;
        mj->range = j < 2 ? big : j == 2 ? slide : small;
    }
    MT.n = 5;
    int bad;
    assert_int_equal(rtd_mit_config_check(MT.joints, 5, &bad), RTD_OK);
    rtd_mit_transport_reset(&MT);
    const double q0[5] = { 0.1, 0.3, 0.02, -0.2, 0.1 };
    rtd_sim_init(&SIM, M, MT.joints, q0, 12345);
    SIM.lockstep = 1;
    SIM.period = T;
    char err[200];
    for (int k = 0; k < n_faults; k++) {
        rtd_sim_fault_t f;
        if (rtd_sim_parse_fault(faults[k], 5, &f, err, sizeof err)) fail_msg("fault '%s': %s", faults[k], err);
        assert_int_equal(rtd_sim_add_fault(&SIM, &f), 0);
    }
    rtd_ctl_params_default(&P, M);
    P.law = RTD_LAW_CT;
    P.dyn_flags = RTD_DYN_FRICTION;
    P.sup.ramp_s = rtd_from_double(0.2);
    for (int j = 0; j < 5; j++) {
        P.joint[j].lim.step_max = rtd_from_double(5);
        P.joint[j].kp = rtd_from_double(400); /* 20 rad/s: stiff enough against the friction */
        P.joint[j].kd = rtd_from_double(40);
        P.joint[j].lim.tau_max = rtd_min(P.joint[j].lim.tau_max, MT.joints[j].range.t_max);
        P.joint[j].stop_kd = rtd_from_double(2);
        P.joint[j].plaus_qd_max = MT.joints[j].range.v_max;
        P.joint[j].plaus_tau_max = MT.joints[j].range.t_max;
    }
    assert_int_equal(rtd_ctl_init(&C, M, &P), RTD_OK);
    memset(FB, 0, sizeof FB);
    K = 0;
    TX_NS = 0;
    MAX_STEP = 0;
    memset(HAD, 0, sizeof HAD);
    WP = NULL;
    RESET = 0;
}

/* One period at t = K T: take the replies, step, put the commands on the "bus". */
static void period(void)
{
    const double t = (double)K * T;
    rtd_can_frame_t f[64];
    int got;
    while ((got = rtd_sim_take(&SIM, t, f, 64)) > 0) {
        for (int k = 0; k < got; k++) (void)rtd_mit_transport_take(&MT, &f[k], FB, 5, (int64_t)(t * 1e9));
    }
    rtd_ctl_in_t in;
    memset(&in, 0, sizeof in);
    in.fb = FB;
    in.dt = rtd_from_double(T);
    in.prev_tx_ns = TX_NS;
    in.wp = WP;
    in.wp_count = WP_N;
    in.reset = (uint8_t)RESET;
    WP = NULL;
    RESET = 0;
    rtd_ctl_step(&C, &in, CMD);
    const int m = rtd_mit_transport_pack(&MT, CMD, 5);
    const double t_tx = t + 50e-6;
    int had_now[5] = { 0 };
    for (int k = 0; k < m; k++) {
        rtd_sim_on_frame(&SIM, &MT.tx[k], t_tx);
        /* the torque as it is on the wire, decoded the way a drive decodes it */
        rtd_mit_cmd_t c;
        const int j = rtd_mit_decode_cmd(MT.joints, 5, &MT.tx[k], &c, NULL, NULL, NULL);
        if (j >= 0) {
            const double tff = rtd_to_double(c.tau);
            /* the rate limit, except a step towards zero that a safety bound forces (a joint
             * at its limit: rtd/limits.h) */
            if (HAD[j] && (fabs(tff) > fabs(PREV_TFF[j]) || tff * PREV_TFF[j] < 0)) {
                MAX_STEP = fmax(MAX_STEP, fabs(tff - PREV_TFF[j]));
            }
            PREV_TFF[j] = tff;
            had_now[j] = 1;
        }
    }
    memcpy(HAD, had_now, sizeof HAD);
    TX_NS = (int64_t)(t_tx * 1e9);
    K++;
}

static void periods(long n)
{
    for (long k = 0; k < n; k++) period();
}

static rtd_sup_state_t st(void) { return C.sup.state; }

static int drives_on(void)
{
    int on = 0;
    for (int j = 0; j < 5; j++) on += SIM.drive[j].motor_on;
    return on;
}

static void run_up(void)
{
    periods(400);
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_int_equal(drives_on(), 5);
}

static void test_sim_ctl_brings_up_and_tracks(void **state)
{
    (void)state;
    setup_rig(NULL, 0);
    /* row 25: polls only until ten fresh periods (the first period has no replies yet: the
     * drives answer commands) */
    periods(10);
    assert_int_equal(drives_on(), 0);
    assert_int_equal(st(), RTD_SUP_INIT);
    period();
    assert_int_equal(drives_on(), 5);
    const uint32_t miss0 = C.diag.miss_periods;
    periods(400);
    static rtd_real_t wp[10];
    const double goal[10] = { 0.6, -0.3, 0.1, 0.5, -0.4, -0.2, 0.4, 0.0, -0.5, 0.3 };
    to_real(wp, goal, 10);
    WP = wp;
    WP_N = 2;
    periods(6000);
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_int_equal(C.diag.traj_accepted, 1u);
    /* through the wire's quantisation (velocity LSB 0.024 rad/s against a Coulomb band of
     * 0.01 rad/s, torque LSB 0.009 N m on a wrist of 0.007 kg m^2): close to the goal */
    for (int j = 0; j < 5; j++) assert_near(SIM.plant.q[j], goal[5 + j], 0.03);
    assert_true(MAX_STEP <= 5.0 + 0.02); /* rate limit as received (+ one torque LSB) */
    assert_int_equal(C.diag.miss_periods, miss0);
    assert_int_equal(MT.diag.rx_ok, (uint32_t)(5 * (K - 1)));
}

static void test_sim_ctl_rows_1_2_3_dropped_replies(void **state)
{
    (void)state;
    const char *f2[] = { "drop from=0.5 to=0.5019" };
    setup_rig(f2, 1);
    run_up();
    periods(300);
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_true(C.diag.hold_periods >= 1u && C.diag.hold_periods <= 2u);
    const char *f3[] = { "drop from=0.5 to=0.6" };
    setup_rig(f3, 1);
    periods(500);
    int k = 0;
    while (st() == RTD_SUP_RUN && k++ < 10) period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_int_equal(C.diag.hold_periods, 2u);
    /* what the drives hold: the controlled stop (no position gain, the stop damping) */
    period();
    for (int j = 0; j < 5; j++) {
        assert_near(SIM.drive[j].kp, 0, 1e-9);
        assert_near(SIM.drive[j].kd, 2.0, 0.01);
    }
    periods(20);
    assert_int_equal(st(), RTD_SUP_DISABLED); /* row 3 */
    assert_int_equal(drives_on(), 0);
}

static void test_sim_ctl_row_4_one_joint_silent(void **state)
{
    (void)state;
    const char *f[] = { "silent joint=2 from=0.5 to=9" };
    setup_rig(f, 1);
    periods(503);
    assert_int_equal(st(), RTD_SUP_RUN); /* two periods without joint 2: held */
    period();
    assert_int_equal(st(), RTD_SUP_SOFT_STOP); /* the third */
    assert_true(C.sup.faults & RTD_FAULT_MISSING);
}

static void test_sim_ctl_row_7_malformed_frames_rejected(void **state)
{
    (void)state;
    const char *f[] = { "short joint=1 from=0.5 to=0.501", "rtr joint=2 from=0.6 to=0.601", "eff joint=3 from=0.7 to=0.701",
                        "short joint=4 value=5 from=0.8 to=0.801" };
    setup_rig(f, 4);
    periods(1000);
    assert_int_equal(st(), RTD_SUP_RUN); /* one period each: held, running */
    assert_true(MT.diag.rx_bad_len >= 2u);
    assert_true(MT.diag.rx_rtr >= 1u);
    assert_true(MT.diag.rx_eff >= 1u);
    assert_true(C.diag.hold_periods >= 4u);
}

/* Row 6 from the bus: the drive repeats its last reply instead of a fresh one while the arm
 * moves; identical bytes while the reported velocity says the joint moved by more than two
 * position LSBs are a repeat (below that speed a repeat is indistinguishable from a reading
 * and harmless: 0.76 rad/s at 1 kHz with a 16-bit +-12.5 rad field). */
static void test_sim_ctl_row_6_repeated_replies(void **state)
{
    (void)state;
    const char *f[] = { "stale joint=0 from=1.08 to=1.082" };
    setup_rig(f, 1);
    run_up();
    static rtd_real_t wp[5];
    const double goal[5] = { 1.2, 0.3, 0.02, -0.2, 0.1 };
    to_real(wp, goal, 5);
    WP = wp;
    WP_N = 1;
    periods(680); /* t = 1.08: joint 0 half-way, at its top speed (1.5 rad/s) */
    assert_true(fabs(SIM.plant.qd[0]) > 1.0);
    periods(4);
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_int_equal(C.diag.repeated[0], 2u);
    assert_int_equal(C.diag.hold_periods, 2u);
    const char *g[] = { "stale joint=0 from=1.08 to=1.083" };
    setup_rig(g, 1);
    run_up();
    WP = wp;
    WP_N = 1;
    periods(685);
    assert_int_equal(st(), RTD_SUP_SOFT_STOP); /* three in a row */
    assert_int_equal(C.diag.repeated[0], 3u);
}

static void test_sim_ctl_rows_8_9_jump_and_flood(void **state)
{
    (void)state;
    const char *f[] = { "flood value=100 from=0.5 to=0.7" };
    setup_rig(f, 1);
    run_up();
    const uint32_t miss0 = C.diag.miss_periods;
    periods(400);
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_true(MT.diag.rx_foreign_id >= 100u * 150u);
    assert_int_equal(C.diag.miss_periods, miss0);
    const char *g[] = { "jump joint=0 value=0.5 from=0.5 to=0.6" };
    setup_rig(g, 1);
    periods(504);
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(C.diag.jump[0] >= 3u);
}

static void test_sim_ctl_row_16_drive_error_and_heat(void **state)
{
    (void)state;
    const char *f[] = { "drive-error joint=3 value=2 from=0.5 to=9" };
    setup_rig(f, 1);
    periods(503);
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(C.sup.faults & RTD_FAULT_DRIVE);
    const char *g[] = { "over-temp joint=1 value=95 from=0.5 to=9" };
    setup_rig(g, 1);
    periods(2000);
    assert_int_equal(st(), RTD_SUP_SOFT_STOP);
    assert_true(C.sup.faults & (RTD_FAULT_OVERTEMP | RTD_FAULT_DRIVE));
}

static void test_sim_ctl_row_23_restart_then_reset(void **state)
{
    (void)state;
    const char *f[] = { "restart from=0.5 to=0.6" };
    setup_rig(f, 1);
    periods(700);
    assert_int_equal(st(), RTD_SUP_DISABLED); /* latched while gone */
    assert_int_equal(drives_on(), 0);
    periods(100);
    assert_int_equal(st(), RTD_SUP_DISABLED); /* back, still latched */
    RESET = 1;
    period();
    assert_int_equal(st(), RTD_SUP_INIT);
    periods(8);
    assert_int_equal(drives_on(), 0);
    periods(2);
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_int_equal(drives_on(), 5);
    periods(500);
    assert_int_equal(st(), RTD_SUP_RUN);
    assert_true(MAX_STEP <= 5.0 + 0.02);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sim_ctl_brings_up_and_tracks),
        cmocka_unit_test(test_sim_ctl_rows_1_2_3_dropped_replies),
        cmocka_unit_test(test_sim_ctl_row_4_one_joint_silent),
        cmocka_unit_test(test_sim_ctl_row_7_malformed_frames_rejected),
        cmocka_unit_test(test_sim_ctl_row_6_repeated_replies),
        cmocka_unit_test(test_sim_ctl_rows_8_9_jump_and_flood),
        cmocka_unit_test(test_sim_ctl_row_16_drive_error_and_heat),
        cmocka_unit_test(test_sim_ctl_row_23_restart_then_reset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
