/*
 * The fixed-point build against the f64 golden vectors (build/golden/golden.c, every model of
 * BENCH_MODELS): torques and gravity within RTD_GOLDEN_TAU_LSB of one LSB of the MIT 12-bit
 * torque field, mass matrix and tool position within their absolute bounds (tests/support/
 * golden.h states and defends them), and no saturation anywhere. The same check runs on the
 * emulated Cortex-M chips (tools/mcu/).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "golden.h"
#include "rtd_test.h"

static void test_q16_golden_all_models_within_tolerance(void **state)
{
    (void)state;
    RTD_WS_DEFINE(ws, RTD_GOLDEN_MAX_N);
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

/* The check itself can fail: one torque moved by 0.15 LSB (above the 0.1 LSB bound) and one
 * mass-matrix entry by 1e-3 (above 5e-4) are each caught, at the right state. */
static void test_q16_golden_check_catches_a_wrong_value(void **state)
{
    (void)state;
    RTD_WS_DEFINE(ws, RTD_GOLDEN_MAX_N);
    const rtd_golden_t *gd = &rtd_golden[0];
    const int n = gd->model->n;
    double *tau = malloc(sizeof(double) * (size_t)(n * gd->count));
    double *M = malloc(sizeof(double) * (size_t)(n * n * gd->count));
    assert_non_null(tau);
    assert_non_null(M);
    memcpy(tau, gd->tau, sizeof(double) * (size_t)(n * gd->count));
    memcpy(M, gd->M, sizeof(double) * (size_t)(n * n * gd->count));
    const double lsb = 2.0 * rtd_to_double(gd->model->links[1].tau_max) / 4095.0;
    tau[3 * n + 1] += 0.15 * lsb;
    rtd_golden_t bad = *gd;
    bad.tau = tau;
    rtd_golden_result_t r = { 0, 0, 0.0, 0.0, -1, '-' };
    rtd_golden_check(&bad, &ws, &r);
    assert_int_equal(r.failed, 1);
    assert_int_equal(r.worst_state, 3);
    assert_int_equal(r.worst_what, 't');
    M[5 * n * n + 2] -= 1e-3;
    bad.tau = gd->tau;
    bad.M = M;
    memset(&r, 0, sizeof r);
    rtd_golden_check(&bad, &ws, &r);
    assert_int_equal(r.failed, 1);
    assert_int_equal(r.worst_state, 5);
    assert_int_equal(r.worst_what, 'M');
    free(tau);
    free(M);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_q16_golden_all_models_within_tolerance),
        cmocka_unit_test(test_q16_golden_check_catches_a_wrong_value),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
