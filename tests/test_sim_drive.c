/* The emulated drive: motor mode, the kp/kd/t_ff law, saturation, the 25 ms watchdog, heating. */
#include <math.h>

#include "rtd_test.h"
#include "sim/drive.h"

static void test_sim_drive_applies_nothing_until_motor_mode(void **state)
{
    (void)state;
    rtd_sim_drive_t d;
    rtd_sim_drive_init(&d, 18);
    rtd_sim_drive_command(&d, 0, 0, 0, 0, 0, 5.0);
    assert_near(rtd_sim_drive_update(&d, 0.001, 0.001, 0, 0), 0, 0);
    rtd_sim_drive_enter(&d, 0.001);
    rtd_sim_drive_command(&d, 0.002, 0, 0, 0, 0, 5.0);
    assert_near(rtd_sim_drive_update(&d, 0.002, 0.001, 0, 0), 5.0, 0);
    rtd_sim_drive_exit(&d);
    assert_near(rtd_sim_drive_update(&d, 0.003, 0.001, 0, 0), 0, 0);
}

static void test_sim_drive_law_and_saturation(void **state)
{
    (void)state;
    rtd_sim_drive_t d;
    rtd_sim_drive_init(&d, 18);
    rtd_sim_drive_enter(&d, 0);
    rtd_sim_drive_command(&d, 0, 1.0, 0.5, 10, 2, 0.25);
    /* 10 (1 - 0.2) + 2 (0.5 - (-0.1)) + 0.25 = 8 + 1.2 + 0.25 */
    assert_near(rtd_sim_drive_update(&d, 0.001, 0.001, 0.2, -0.1), 9.45, 1e-12);
    rtd_sim_drive_command(&d, 0.001, 10.0, 0, 100, 0, 0);
    assert_near(rtd_sim_drive_update(&d, 0.002, 0.001, 0, 0), 18, 0);
    rtd_sim_drive_command(&d, 0.002, -10.0, 0, 100, 0, 0);
    assert_near(rtd_sim_drive_update(&d, 0.003, 0.001, 0, 0), -18, 0);
}

static void test_sim_drive_watchdog_zeroes_after_25ms(void **state)
{
    (void)state;
    rtd_sim_drive_t d;
    rtd_sim_drive_init(&d, 18);
    rtd_sim_drive_enter(&d, 0);
    rtd_sim_drive_command(&d, 0.0, 0, 0, 0, 0, 3.0);
    assert_near(rtd_sim_drive_update(&d, 0.024, 0.001, 0, 0), 3.0, 0);
    assert_near(rtd_sim_drive_update(&d, 0.0255, 0.001, 0, 0), 0.0, 0);
    assert_true(d.watchdog_tripped);
    assert_true(d.motor_on);
    rtd_sim_drive_command(&d, 0.03, 0, 0, 0, 0, 2.0); /* a fresh command re-arms it */
    assert_near(rtd_sim_drive_update(&d, 0.031, 0.001, 0, 0), 2.0, 0);
}

static void test_sim_drive_overheats_at_sustained_full_torque(void **state)
{
    (void)state;
    rtd_sim_drive_t d;
    rtd_sim_drive_init(&d, 18);
    rtd_sim_drive_enter(&d, 0);
    double t = 0;
    while (d.error == RTD_SIM_DRIVE_OK && t < 600) {
        rtd_sim_drive_command(&d, t, 0, 0, 0, 0, 18);
        rtd_sim_drive_update(&d, t, 0.01, 0, 0);
        t += 0.01;
    }
    assert_int_equal(d.error, RTD_SIM_DRIVE_OVER_TEMP);
    assert_true(t > 1.0); /* it takes a while: no instant trip */
    rtd_sim_drive_command(&d, t, 0, 0, 0, 0, 18);
    assert_near(rtd_sim_drive_update(&d, t, 0.01, 0, 0), 0, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sim_drive_applies_nothing_until_motor_mode),
        cmocka_unit_test(test_sim_drive_law_and_saturation),
        cmocka_unit_test(test_sim_drive_watchdog_zeroes_after_25ms),
        cmocka_unit_test(test_sim_drive_overheats_at_sustained_full_torque),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
