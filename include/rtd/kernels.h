/*
 * rtd/kernels.h - the dynamics compiled for one constant table.
 *
 * A table generated with `rtd-urdf2c --kernels` (or `make model ... KERNELS=1`) carries the
 * core's own algorithms (src/core/dynamics.c, the same text) compiled for that table alone:
 * its loops unrolled, its joint frames and structural zeros known to the compiler. The table
 * points at them (rtd_model_t.kernels) and rtd_rnea, rtd_gravity, rtd_bias, rtd_crba, rtd_fd
 * and rtd_fk call them for that table; nothing else changes for a caller. They give the same
 * results as the general code to rounding (tests/test_kernels.c). Products with a structural
 * zero are dropped, so a zero may change sign, and an input that meets only zeros no longer
 * reaches the result: at rest, a NaN in UR5's base angle gives NaN torques in the general code
 * and finite ones here (gravity does not depend on that angle). The results are specified for
 * finite inputs whose intermediate values stay finite (no overflow): the host compiles kernels
 * with -fno-signed-zeros -ffinite-math-only (the Makefile's KERNEL_ZERO_FLAGS, so that gcc drops
 * the zero products that appear once loops are unrolled), and a NaN or an infinity in any input
 * may then give any output, not necessarily a NaN. The controller checks its feedback, its
 * setpoints and the computed-torque law's reference acceleration before using them.
 *
 * A copy of such a table, or a table edited at run time, is not the one the kernels were
 * compiled for: rtd_kernels_of() returns NULL for it and the general code runs. Memory: none.
 * Portable (no OS, no heap).
 */
#ifndef RTD_KERNELS_H
#define RTD_KERNELS_H

#include "rtd/dynamics.h"

typedef void rtd_rnea_fn(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                         const rtd_real_t *qdd, const rtd_wrench_t *f_ext, unsigned flags, rtd_real_t *tau);
typedef void rtd_gravity_fn(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *g);
typedef void rtd_bias_fn(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                         unsigned flags, rtd_real_t *h);
typedef void rtd_crba_fn(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *M);
typedef void rtd_fd_fn(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                       const rtd_real_t *tau, const rtd_wrench_t *f_ext, unsigned flags, rtd_real_t *qdd);
typedef void rtd_fk_fn(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_pose_t *tool);

/* Each function has its rtd_* namesake's contract; its model argument is ignored (the table is
 * compiled in). */
struct rtd_kernels {
    const rtd_model_t *model; /* the table they were compiled for */
    rtd_rnea_fn *rnea;
    rtd_gravity_fn *gravity;
    rtd_bias_fn *bias;
    rtd_crba_fn *crba;
    rtd_fd_fn *fd;
    rtd_fk_fn *fk;
};

/* The kernels compiled for this very table, or NULL. */
static inline const rtd_kernels_t *rtd_kernels_of(const rtd_model_t *model)
{
    return model->kernels && model->kernels->model == model ? model->kernels : 0;
}

#endif /* RTD_KERNELS_H */
