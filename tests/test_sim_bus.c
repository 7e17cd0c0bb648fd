/*
 * The simulator as the controller sees it on the bus, without a bus: frames packed and decoded
 * by the real codec (rtd/mit.h), handed to rtd_sim_on_frame(), replies taken with rtd_sim_take().
 * Lockstep rounds, gravity compensation holding the arm, every injected fault, the frame log.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include <unistd.h>

#include "rtd/dynamics.h"
#include "rtd/mit.h"
#include "rtd/models.h"
#include "rtd_test.h"
#include "sim/sim.h"

static rtd_sim_t sim;
static rtd_mit_joint_t joints[2];
static const rtd_model_t *const model = &rtd_model_lecture_2link;

static void setup_joints(int reply_len)
{
    const rtd_mit_joint_t j0 = { .can_id = 1, .reply_id = 0, .bus = 0, .reply_len = (uint8_t)reply_len, .sign = 1,
                                 .q_zero = RTD_C(0.0), .range = RTD_MIT_RANGE_AK10_9 };
    joints[0] = j0;
    joints[1] = j0;
    joints[1].can_id = 2;
    joints[1].sign = -1; /* an inverted drive: the sim must undo it like the controller */
    int bad;
    assert_int_equal(rtd_mit_config_check(joints, 2, &bad), RTD_OK);
}

static int setup(void **state)
{
    (void)state;
    setup_joints(8);
    const double q0[2] = { 0.3, -0.4 };
    rtd_sim_init(&sim, model, joints, q0, 42);
    sim.lockstep = 1;
    return 0;
}

static void send_special(int j, rtd_mit_special_t which, double t)
{
    rtd_can_frame_t f;
    rtd_mit_pack_special(&joints[j], which, &f);
    rtd_sim_on_frame(&sim, &f, t);
}

static void send_torque(int j, double tau, double t)
{
    rtd_can_frame_t f;
    const rtd_mit_cmd_t c = { RTD_C(0.0), RTD_C(0.0), RTD_C(0.0), RTD_C(0.0), rtd_from_double(tau) };
    rtd_mit_pack_cmd(&joints[j], &c, &f, NULL);
    rtd_sim_on_frame(&sim, &f, t);
}

/* Replies due at t, decoded; returns how many decoded, rejected ones counted in *rejected. */
static int collect(double t, rtd_mit_reply_t *by_joint, int *got, int *rejected)
{
    rtd_can_frame_t out[64];
    const int k = rtd_sim_take(&sim, t, out, 64);
    int ok = 0;
    if (rejected) *rejected = 0;
    for (int i = 0; i < k; i++) {
        rtd_mit_reply_t r;
        const int j = rtd_mit_decode_reply(joints, 2, &out[i], &r, NULL);
        if (j >= 0) {
            by_joint[j] = r;
            got[j]++;
            ok++;
        } else if (rejected) {
            (*rejected)++;
        }
    }
    return ok;
}

/* One controller period of gravity compensation with damping (kd = 5 N m s/rad) from the last
 * replies; returns replies seen. */
static int gravity_round(double t, rtd_mit_reply_t *r, int *got, int *rejected)
{
    RTD_WS_DEFINE(ws, 16);
    rtd_real_t q[2] = { r[0].q, r[1].q }, g[2];
    rtd_gravity(model, &ws, q, g);
    send_torque(0, rtd_to_double(g[0]) - 5.0 * rtd_to_double(r[0].qd), t);
    send_torque(1, rtd_to_double(g[1]) - 5.0 * rtd_to_double(r[1].qd), t);
    return collect(t, r, got, rejected);
}

static void start(rtd_mit_reply_t *r, int *got)
{
    send_special(0, RTD_MIT_ENTER_MOTOR_MODE, 0);
    send_special(1, RTD_MIT_ENTER_MOTOR_MODE, 0);
    assert_int_equal(collect(0, r, got, NULL), 2); /* one round: both replied */
    assert_true(sim.drive[0].motor_on && sim.drive[1].motor_on);
}

static void test_sim_bus_lockstep_round_replies_once_per_joint(void **state)
{
    (void)state;
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 };
    start(r, got);
    /* half a round: no physics, no reply */
    send_torque(0, 0, 0.001);
    assert_int_equal(collect(0.001, r, got, NULL), 0);
    assert_near(sim.plant.t, 0.001, 1e-12);
    send_torque(1, 0, 0.001);
    assert_int_equal(collect(0.001, r, got, NULL), 2);
    assert_near(sim.plant.t, 0.002, 1e-12);
    assert_int_equal((int)sim.rounds, 2);
    /* the inverted joint is reported on the joint side */
    assert_near(rtd_to_double(r[1].q), sim.plant.q[1], 2 * 25.0 / 65535);
}

static void test_sim_bus_gravity_compensation_holds(void **state)
{
    (void)state;
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 };
    start(r, got);
    for (int k = 1; k <= 2000; k++) {
        assert_int_equal(gravity_round(k * 1e-3, r, got, NULL), 2);
    }
    /* 2 s of torque truncated to 130 N m / 4095 = 0.032 N m per LSB: against the damping that
     * bias creeps at most 0.032 / 5 rad/s */
    assert_near(sim.plant.q[0], 0.3, 0.05);
    assert_near(sim.plant.q[1], -0.4, 0.05);
    /* without torque the same arm falls by far more */
    setup(NULL);
    start(r, got);
    for (int k = 1; k <= 300; k++) {
        send_torque(0, 0, k * 1e-3);
        send_torque(1, 0, k * 1e-3);
        collect(k * 1e-3, r, got, NULL);
    }
    assert_true(fabs(sim.plant.q[0] - 0.3) > 0.2);
}

static void test_sim_bus_drop_and_silent_faults(void **state)
{
    (void)state;
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 };
    char err[200];
    rtd_sim_fault_t f;
    assert_int_equal(rtd_sim_parse_fault("drop joint=1 from=0.0105 to=0.0205", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    assert_int_equal(rtd_sim_parse_fault("silent from=0.0305 to=0.0405", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    start(r, got);
    memset(got, 0, sizeof got);
    for (int k = 1; k <= 50; k++) gravity_round(k * 1e-3, r, got, NULL);
    /* 10 periods without joint 1, then 10 periods of silence from both */
    assert_int_equal(got[0], 40);
    assert_int_equal(got[1], 30);
}

static void test_sim_bus_malformed_reply_faults_are_rejected_by_the_codec(void **state)
{
    (void)state;
    const char *const kinds[] = { "short joint=0", "rtr joint=0", "eff joint=0" };
    for (int i = 0; i < 3; i++) {
        setup(NULL);
        rtd_mit_reply_t r[2];
        int got[2] = { 0, 0 }, rejected = 0;
        char err[200];
        rtd_sim_fault_t f;
        assert_int_equal(rtd_sim_parse_fault(kinds[i], 2, &f, err, sizeof err), 0);
        f.t0 = 0.0005;
        assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
        start(r, got);
        memset(got, 0, sizeof got);
        gravity_round(0.001, r, got, &rejected);
        assert_int_equal(got[0], 0);
        assert_int_equal(got[1], 1);
        assert_int_equal(rejected, 1);
    }
}

static void test_sim_bus_stale_repeats_the_frame(void **state)
{
    (void)state;
    rtd_can_frame_t a[8], b[8];
    char err[200];
    rtd_sim_fault_t f;
    assert_int_equal(rtd_sim_parse_fault("stale joint=0 from=0.0015", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    sim.lockstep = 0; /* real time: the arm falls, so fresh replies differ */
    send_torque(0, 0, 0.001);
    assert_int_equal(rtd_sim_take(&sim, 0.001, a, 8), 1);
    send_torque(0, 0, 0.1);
    assert_int_equal(rtd_sim_take(&sim, 0.1, b, 8), 1);
    assert_memory_equal(a[0].data, b[0].data, 8);
    send_torque(1, 0, 0.1);
    send_torque(1, 0, 0.2);
    assert_int_equal(rtd_sim_take(&sim, 0.2, b, 8), 2);
    assert_memory_not_equal(b[0].data, b[1].data, 8);
}

static void test_sim_bus_delay_holds_replies_back(void **state)
{
    (void)state;
    rtd_can_frame_t out[8];
    char err[200];
    rtd_sim_fault_t f;
    assert_int_equal(rtd_sim_parse_fault("delay value=0.004", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    sim.lockstep = 0;
    send_torque(0, 0, 0.010);
    assert_int_equal(rtd_sim_take(&sim, 0.0135, out, 8), 0);
    assert_int_equal(rtd_sim_take(&sim, 0.0141, out, 8), 1);
}

static void test_sim_bus_drive_error_and_over_temperature(void **state)
{
    (void)state;
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 };
    char err[200];
    rtd_sim_fault_t f;
    assert_int_equal(rtd_sim_parse_fault("drive-error joint=1 value=2 from=0.005", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    assert_int_equal(rtd_sim_parse_fault("over-temp joint=0 value=100 from=0.008", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    start(r, got);
    for (int k = 1; k <= 10; k++) gravity_round(k * 1e-3, r, got, NULL);
    assert_int_equal(r[1].error_code, RTD_MIT_DRIVE_OVER_CURRENT);
    assert_int_equal(r[0].error_code, RTD_MIT_DRIVE_OVER_TEMPERATURE);
    assert_true(r[0].temp_c >= 99);
    assert_near(sim.drive[0].tau, 0, 0); /* a faulted drive applies nothing */
}

static void test_sim_bus_flood_of_unknown_ids(void **state)
{
    (void)state;
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 }, rejected = 0;
    char err[200];
    rtd_sim_fault_t f;
    assert_int_equal(rtd_sim_parse_fault("flood value=30", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    start(r, got);
    rtd_mit_diag_t d;
    memset(&d, 0, sizeof d);
    send_torque(0, 0, 0.001);
    send_torque(1, 0, 0.001);
    rtd_can_frame_t out[64];
    const int k = rtd_sim_take(&sim, 0.001, out, 64);
    assert_int_equal(k, 32);
    for (int i = 0; i < k; i++) {
        rtd_mit_reply_t rr;
        if (rtd_mit_decode_reply(joints, 2, &out[i], &rr, &d) < 0) rejected++;
    }
    assert_int_equal(rejected, 30);
    assert_int_equal((int)d.rx_foreign_id, 30);
}

static void test_sim_bus_restart_resets_drives_and_goes_quiet(void **state)
{
    (void)state;
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 };
    char err[200];
    rtd_sim_fault_t f;
    assert_int_equal(rtd_sim_parse_fault("restart from=0.0045 to=0.0095", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    start(r, got);
    memset(got, 0, sizeof got);
    for (int k = 1; k <= 20; k++) gravity_round(k * 1e-3, r, got, NULL);
    assert_int_equal(got[0], 15);
    assert_false(sim.drive[0].motor_on); /* back, but out of motor mode until told again */
}

static void test_sim_bus_watchdog_in_real_time(void **state)
{
    (void)state;
    sim.lockstep = 0;
    send_special(0, RTD_MIT_ENTER_MOTOR_MODE, 0);
    send_torque(0, 5.0, 0.001);
    rtd_sim_advance(&sim, 0.010);
    assert_true(fabs(sim.drive[0].tau - 5.0) < 0.05);
    rtd_sim_advance(&sim, 0.030); /* 29 ms after the last command */
    assert_near(sim.drive[0].tau, 0, 0);
}

static void test_sim_bus_brakes_hold_until_motor_mode(void **state)
{
    (void)state;
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 };
    sim.brakes = 1;
    for (int k = 1; k <= 100; k++) { /* the controller polls with exit frames: brakes on */
        send_special(0, RTD_MIT_EXIT_MOTOR_MODE, k * 1e-3);
        send_special(1, RTD_MIT_EXIT_MOTOR_MODE, k * 1e-3);
        collect(k * 1e-3, r, got, NULL);
    }
    assert_near(sim.plant.q[0], 0.3, 0);
    assert_near(sim.plant.q[1], -0.4, 0);
    send_special(0, RTD_MIT_ENTER_MOTOR_MODE, 0.101);
    send_special(1, RTD_MIT_ENTER_MOTOR_MODE, 0.101);
    rtd_sim_advance(&sim, 0.120); /* in motor mode, no command yet: the brake stays shut */
    assert_near(sim.plant.q[0], 0.3, 0);
    assert_near(sim.plant.q[1], -0.4, 0);
    for (int k = 121; k <= 300; k++) {
        send_torque(0, 0, k * 1e-3);
        send_torque(1, 0, k * 1e-3);
        collect(k * 1e-3, r, got, NULL);
    }
    assert_true(fabs(sim.plant.q[0] - 0.3) > 0.05); /* released: zero torque lets it fall */
}

static void test_sim_bus_fault_syntax_errors_name_the_word(void **state)
{
    (void)state;
    char err[200];
    rtd_sim_fault_t f;
    assert_int_equal(rtd_sim_parse_fault("explode", 2, &f, err, sizeof err), -1);
    assert_non_null(strstr(err, "explode"));
    assert_int_equal(rtd_sim_parse_fault("drop joint=7", 2, &f, err, sizeof err), -1);
    assert_non_null(strstr(err, "joint=7"));
    assert_int_equal(rtd_sim_parse_fault("drop p=1.5", 2, &f, err, sizeof err), -1);
    assert_non_null(strstr(err, "p=1.5"));
    assert_int_equal(rtd_sim_parse_fault("drop from=2 to=1", 2, &f, err, sizeof err), -1);
    assert_int_equal(rtd_sim_parse_fault("drop from=abc", 2, &f, err, sizeof err), -1);
    assert_non_null(strstr(err, "from=abc"));
    assert_int_equal(rtd_sim_parse_fault("drop speed=3", 2, &f, err, sizeof err), -1);
    assert_non_null(strstr(err, "speed"));

    char path[] = "/tmp/rtd-sim-script-XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    const char text[] = "# faults\ndrop joint=0 from=1 to=2\n\nsilent from=3 p=2\n";
    assert_int_equal(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
    close(fd);
    assert_int_equal(rtd_sim_load_script(&sim, path, err, sizeof err), -1);
    unlink(path);
    assert_non_null(strstr(err, ":4:"));
    assert_non_null(strstr(err, "p=2"));
}

static void test_sim_bus_frame_log_records_every_frame(void **state)
{
    (void)state;
    char path[] = "/tmp/rtd-sim-log-XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(rtd_sim_open_log(&sim, path), 0);
    rtd_mit_reply_t r[2];
    int got[2] = { 0, 0 };
    start(r, got);
    rtd_sim_fault_t f;
    char err[100];
    assert_int_equal(rtd_sim_parse_fault("drop joint=1 from=0.0015 to=0.0025", 2, &f, err, sizeof err), 0);
    assert_int_equal(rtd_sim_add_fault(&sim, &f), 0);
    send_torque(0, 1.25, 0.001);
    send_torque(1, 0.5, 0.002); /* its reply is dropped, and the log says so */
    rtd_can_frame_t junk = { .id = 0x7AB, .len = 2, .data = { 1, 2 } };
    rtd_sim_on_frame(&sim, &junk, 0.001);
    rtd_sim_close_log(&sim);
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    char line[256];
    int cmds = 0, specials = 0, rejects = 0, drops = 0;
    double tau = 0;
    while (fgets(line, sizeof line, fp)) {
        int j;
        double q, qd, kp, kd, t;
        if (line[0] == '#') continue;
        if (strstr(line, " special enter")) specials++;
        if (strstr(line, " reject ")) rejects++;
        if (strstr(line, " fault 1 drop")) drops++;
        const char *c = strstr(line, " cmd ");
        if (c && sscanf(c, " cmd %d %lf %lf %lf %lf %lf", &j, &q, &qd, &kp, &kd, &t) == 6) {
            cmds++;
            if (j == 0) tau = t;
        }
    }
    fclose(fp);
    unlink(path);
    assert_int_equal(specials, 2);
    assert_int_equal(cmds, 2);
    assert_int_equal(rejects, 1);
    assert_int_equal(drops, 1);
    assert_near(tau, 1.25, 130.0 / 4095); /* the value as it reached the bus, one LSB below */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_sim_bus_lockstep_round_replies_once_per_joint, setup),
        cmocka_unit_test_setup(test_sim_bus_gravity_compensation_holds, setup),
        cmocka_unit_test_setup(test_sim_bus_drop_and_silent_faults, setup),
        cmocka_unit_test_setup(test_sim_bus_malformed_reply_faults_are_rejected_by_the_codec, setup),
        cmocka_unit_test_setup(test_sim_bus_stale_repeats_the_frame, setup),
        cmocka_unit_test_setup(test_sim_bus_delay_holds_replies_back, setup),
        cmocka_unit_test_setup(test_sim_bus_drive_error_and_over_temperature, setup),
        cmocka_unit_test_setup(test_sim_bus_flood_of_unknown_ids, setup),
        cmocka_unit_test_setup(test_sim_bus_restart_resets_drives_and_goes_quiet, setup),
        cmocka_unit_test_setup(test_sim_bus_watchdog_in_real_time, setup),
        cmocka_unit_test_setup(test_sim_bus_brakes_hold_until_motor_mode, setup),
        cmocka_unit_test_setup(test_sim_bus_fault_syntax_errors_name_the_word, setup),
        cmocka_unit_test_setup(test_sim_bus_frame_log_records_every_frame, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
