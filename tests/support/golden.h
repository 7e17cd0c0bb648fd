/*
 * Golden vectors: states and their f64 results from the host build (generated at build time
 * by tools/accuracy/report golden into build/golden/golden.c), and the check that recomputes
 * them in the build's scalar. Shared by tests/test_q16_golden.c and the test images that run on
 * emulated Cortex-M chips (tools/mcu/), so it uses no stdio and no heap.
 */
#ifndef RTD_GOLDEN_H
#define RTD_GOLDEN_H

#include "rtd/dynamics.h"

typedef struct {
    const char *name;
    const rtd_model_t *model;
    int count;          /* states */
    const double *in;   /* count x 3n: q, qd, qdd */
    const double *tau;  /* count x n: rtd_rnea(q, qd, qdd) with friction */
    const double *g;    /* count x n: rtd_gravity(q) */
    const double *M;    /* count x n n: rtd_crba(q) */
    const double *tool; /* count x 3: tool position from rtd_fk(q) */
} rtd_golden_t;

/* The largest golden model (ur5): the Cortex-M images declare their workspace and arrays for
 * it (RTD_WS_DEFINE), so they pay for 6 links; the generated golden.c asserts every model fits. */
#define RTD_GOLDEN_MAX_N 6

extern const rtd_golden_t rtd_golden[];
extern const int rtd_golden_count;

/*
 * Tolerances per scalar. Torques: a fraction of one LSB of the MIT protocol's 12-bit torque
 * field over +-tau_max of the joint (LSB = 2 tau_max / 4095), the resolution the bus carries.
 * Mass matrix (kg m^2) and tool position (m): absolute.
 * The q16 bound, 1/10 LSB, is about three times the worst torque error `make accuracy` measures
 * over 10,000 states per model (0.035 LSB, README "Fixed point"), and ten times below the goal
 * of one LSB; M and the tool position get 2.5 and 3.5 times their measured worst (1.96e-4 kg m^2
 * on the UR5, 5.8e-5 m on arm5). f32 is held to 1/100 LSB (measured 1e-3 at most), f64 to 1e-6 LSB.
 */
#if defined(RTD_SCALAR_Q16)
#define RTD_GOLDEN_TAU_LSB 0.1
#define RTD_GOLDEN_M_TOL 5e-4
#define RTD_GOLDEN_TOOL_TOL 2e-4
#elif defined(RTD_SCALAR_F32)
#define RTD_GOLDEN_TAU_LSB 0.01
#define RTD_GOLDEN_M_TOL 1e-5
#define RTD_GOLDEN_TOOL_TOL 1e-5
#else
#define RTD_GOLDEN_TAU_LSB 1e-6
#define RTD_GOLDEN_M_TOL 1e-12
#define RTD_GOLDEN_TOOL_TOL 1e-12
#endif

typedef struct {
    int checked;       /* values compared */
    int failed;        /* values outside their tolerance */
    double worst;      /* largest error / tolerance */
    double worst_lsb;  /* largest torque error (tau or g) in MIT LSBs */
    int worst_state;   /* where the largest error / tolerance occurred */
    char worst_what;   /* 't' tau, 'g' gravity, 'M' mass matrix, 'p' tool position */
} rtd_golden_result_t;

/* Recompute every state of one model in the build's scalar and compare. The workspace is the
 * caller's (it must fit the model: rtd_ws_fits); the state arrays are static, for models of up
 * to RTD_GOLDEN_MAX_N links (not reentrant). Adds to *r (zero it first). */
void rtd_golden_check(const rtd_golden_t *gd, rtd_ws_t *ws, rtd_golden_result_t *r);

#endif
