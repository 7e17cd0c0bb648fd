/*
 * The golden test image for the emulated Cortex-M chips (mk/mcu.mk): every model of the golden
 * vectors (build/golden/golden.c, host f64 results) recomputed on the chip in the image's scalar
 * and compared within that scalar's tolerance (tests/support/golden.h). Exit status 0 when all
 * pass, 1 otherwise; QEMU returns it.
 */
#include "golden.h"
#include "mcu.h"

#ifndef RTD_MCU_TARGET
#define RTD_MCU_TARGET "?"
#endif

int main(void)
{
    RTD_WS_DEFINE(ws, RTD_GOLDEN_MAX_N); /* 6 links: the image pays for its largest model */
    int failed = 0;
    rtd_mcu_puts("mcu golden: " RTD_MCU_TARGET " " RTD_SCALAR_NAME "\n");
    for (int k = 0; k < rtd_golden_count; k++) {
        const rtd_golden_t *gd = &rtd_golden[k];
        rtd_golden_result_t r = { 0, 0, 0.0, 0.0, -1, '-' };
        const int ok_model = rtd_model_check(gd->model, 0) == RTD_OK;
#if defined(RTD_SCALAR_Q16)
        rtd_q16_diag_reset();
#endif
        if (ok_model) {
            rtd_golden_check(gd, &ws, &r);
        }
        uint32_t sat = 0;
#if defined(RTD_SCALAR_Q16)
        sat = rtd_q16_diag_total();
#endif
        const int bad = !ok_model || r.failed != 0 || r.checked == 0 || sat != 0;
        failed += bad;
        rtd_mcu_puts(bad ? "  FAIL " : "  ok   ");
        rtd_mcu_puts(gd->name);
        rtd_mcu_puts(ok_model ? "" : " (rtd_model_check failed)");
        rtd_mcu_puts(": ");
        rtd_mcu_putu((uint32_t)r.checked);
        rtd_mcu_puts(" values, ");
        rtd_mcu_putu((uint32_t)r.failed);
        rtd_mcu_puts(" outside tolerance, worst ");
        rtd_mcu_putd(r.worst, 3);
        rtd_mcu_puts(" of tolerance, worst torque ");
        rtd_mcu_putd(r.worst_lsb, 4);
        rtd_mcu_puts(" MIT LSB, saturations ");
        rtd_mcu_putu(sat);
        rtd_mcu_puts("\n");
    }
    rtd_mcu_puts(failed ? "mcu golden: FAILED\n" : "mcu golden: passed\n");
    return failed ? 1 : 0;
}
