/*
 * The fixed-point build against the f64 golden vectors (build/golden/golden.c, every model of
 * BENCH_MODELS): torques and gravity within RTD_GOLDEN_TAU_LSB of one LSB of the MIT 12-bit
 * torque field, mass matrix and tool position within their absolute bounds (tests/support/
 * golden.h states and defends them), and no saturation anywhere. The same check runs on the
 * emulated Cortex-M chips (tools/mcu/).
 */
#include <stdio.h>

#include "golden.h"
#include "rtd_test.h"

static void test_q16_golden_all_models_within_tolerance(void **state)
{
    (void)state;
    static rtd_ws_t ws;
    assert_true(rtd_golden_count >= 2);
    for (int k = 0; k < rtd_golden_count; k++) {
        const rtd_golden_t *gd = &rtd_golden[k];
        assert_int_equal(rtd_model_check(gd->model, NULL), RTD_OK);
        rtd_q16_diag_reset();
        rtd_golden_result_t r = { 0, 0, 0.0, 0.0, -1, '-' };
        rtd_golden_check(gd, &ws, &r);
        printf("golden %-14s %d values, worst %.3f of tolerance (%c, state %d), worst torque %.4f MIT LSB\n",
               gd->name, r.checked, r.worst, r.worst_what, r.worst_state, r.worst_lsb);
        assert_int_equal(rtd_q16_diag_total(), 0);
        assert_true(r.checked > 0);
        assert_int_equal(r.failed, 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_q16_golden_all_models_within_tolerance),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
