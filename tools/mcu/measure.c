/*
 * The measurement image of `make mcu` (a report, not a test): for every golden model, each
 * algorithm called once on the first golden state between two calls of rtd_mcu_mark(), which
 * tools/mcu/report finds in QEMU's instruction trace (-singlestep -d exec,nochain: one trace
 * line per executed instruction) to count the instructions of the call. The same calls run
 * with the free stack painted first, so the image also prints the stack each call really used,
 * library helpers (soft float, 64-bit division) included.
 */
#include "golden.h"
#include "mcu.h"

#define PAINT 0x5AA5C33Cu
#define PAINT_BYTES 6144u

__attribute__((noinline)) void rtd_mcu_mark(void);
__attribute__((noinline)) void rtd_mcu_mark(void) { __asm__ volatile("" ::: "memory"); }

/* Sized for the largest golden model (RTD_GOLDEN_MAX_N = 6): the image pays for 6 links. */
RTD_WS_DEFINE(ws, RTD_GOLDEN_MAX_N);
static rtd_real_t q[RTD_GOLDEN_MAX_N], qd[RTD_GOLDEN_MAX_N], qdd[RTD_GOLDEN_MAX_N], out[RTD_GOLDEN_MAX_N * RTD_GOLDEN_MAX_N];

/* NONE first: the harness overhead (a call of call() that does nothing), subtracted by the report. */
enum { NONE, RNEA, GRAVITY, CRBA, FD, FK, N_ALGOS };
static const char *const names[N_ALGOS] = { "none", "rnea", "gravity", "crba", "fd", "fk" };

static __attribute__((noinline)) void call(const rtd_model_t *m, const int algo)
{
    rtd_pose_t tool;
    switch (algo) {
    case RNEA: rtd_rnea(m, &ws, q, qd, qdd, 0, RTD_DYN_FRICTION, out); break;
    case GRAVITY: rtd_gravity(m, &ws, q, out); break;
    case CRBA: rtd_crba(m, &ws, q, out); break;
    case FD: rtd_fd(m, &ws, q, qd, qdd, 0, RTD_DYN_FRICTION, out); break;
    case FK: rtd_fk(m, &ws, q, &tool); break;
    default: break;
    }
}

/* Paint the PAINT_BYTES below the caller's frame, run the call, return the bytes overwritten. */
static __attribute__((noinline)) uint32_t stack_used(const rtd_model_t *m, const int algo)
{
    volatile uint32_t *const top = (volatile uint32_t *)(rtd_mcu_sp() - 64u);
    volatile uint32_t *const bottom = top - PAINT_BYTES / 4u;
    for (volatile uint32_t *p = bottom; p < top; p++) {
        *p = PAINT;
    }
    const uintptr_t sp_before = rtd_mcu_sp();
    call(m, algo);
    volatile uint32_t *p = bottom;
    while (p < top && *p == PAINT) {
        p++;
    }
    return (uint32_t)(sp_before - (uintptr_t)p);
}

int main(void)
{
    rtd_mcu_puts("mcu measure: " RTD_SCALAR_NAME "\n");
    for (int k = 0; k < rtd_golden_count; k++) {
        const rtd_golden_t *gd = &rtd_golden[k];
        const int n = gd->model->n;
        if (rtd_model_check(gd->model, 0) != RTD_OK) {
            rtd_mcu_puts("mcu measure: model check failed\n");
            return 1;
        }
        if (!rtd_ws_fits(&ws, gd->model)) {
            rtd_mcu_puts("mcu measure: model larger than the workspace (RTD_GOLDEN_MAX_N)\n");
            return 1;
        }
        for (int i = 0; i < n; i++) {
            q[i] = rtd_from_double(gd->in[i]);
            qd[i] = rtd_from_double(gd->in[n + i]);
            qdd[i] = rtd_from_double(gd->in[2 * n + i]);
        }
        for (int a = 0; a < N_ALGOS; a++) {
            rtd_mcu_mark();
            call(gd->model, a);
            rtd_mcu_mark();
            const uint32_t used = stack_used(gd->model, a);
            rtd_mcu_puts("call ");
            rtd_mcu_puts(gd->name);
            rtd_mcu_puts(" ");
            rtd_mcu_puts(names[a]);
            rtd_mcu_puts(" stack ");
            rtd_mcu_putu(used);
            rtd_mcu_puts("\n");
        }
    }
    return 0;
}
