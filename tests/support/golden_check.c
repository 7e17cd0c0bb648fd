/* The golden-vector check (tests/support/golden.h): no stdio, no heap, no libm, so that the same
 * code runs on the host and in the Cortex-M test images. */
#include "golden.h"

static double absd(const double x) { return x < 0 ? -x : x; }

static void compare(rtd_golden_result_t *r, const double got, const double want, const double tol,
                    const int state, const char what)
{
    const double ratio = absd(got - want) / tol;
    r->checked++;
    if (!(ratio <= 1.0)) { /* NaN fails too */
        r->failed++;
    }
    if (!(ratio <= r->worst)) {
        r->worst = ratio;
        r->worst_state = state;
        r->worst_what = what;
    }
}

/* The torque range assumed where the model does not know tau_max (0, rtd/model.h): what a drive's
 * configuration would give. 10 N m is what the double pendulum's table carried while the generator
 * filled its exporter's zeros (--fill-limits 10,10), so its golden test keeps the same strength. */
#define TAU_RANGE_UNKNOWN 10.0

/* One LSB of the MIT 12-bit torque field of joint i, over +-tau_max. */
static double tau_lsb(const rtd_golden_t *gd, const int i)
{
    const double tau_max = rtd_to_double(gd->model->links[i].tau_max);
    return 2.0 * (tau_max > 0 ? tau_max : TAU_RANGE_UNKNOWN) / 4095.0;
}

/* static, not on the stack: a Cortex-M image's stack is small */
static rtd_real_t q[RTD_GOLDEN_MAX_N], qd[RTD_GOLDEN_MAX_N], qdd[RTD_GOLDEN_MAX_N], out[RTD_GOLDEN_MAX_N * RTD_GOLDEN_MAX_N];

void rtd_golden_check(const rtd_golden_t *gd, rtd_ws_t *ws, rtd_golden_result_t *r)
{
    const rtd_model_t *m = gd->model;
    const int n = m->n;
    if (n > RTD_GOLDEN_MAX_N || !rtd_ws_fits(ws, m)) {
        r->failed++;
        return;
    }
    for (int k = 0; k < gd->count; k++) {
        const double *in = gd->in + 3 * n * k;
        for (int i = 0; i < n; i++) {
            q[i] = rtd_from_double(in[i]);
            qd[i] = rtd_from_double(in[n + i]);
            qdd[i] = rtd_from_double(in[2 * n + i]);
        }
        rtd_rnea(m, ws, q, qd, qdd, 0, RTD_DYN_FRICTION, out);
        for (int i = 0; i < n; i++) {
            const double lsb = tau_lsb(gd, i);
            const double e = absd(rtd_to_double(out[i]) - gd->tau[n * k + i]) / lsb;
            if (e > r->worst_lsb) {
                r->worst_lsb = e;
            }
            compare(r, rtd_to_double(out[i]), gd->tau[n * k + i], RTD_GOLDEN_TAU_LSB * lsb, k, 't');
        }
        rtd_gravity(m, ws, q, out);
        for (int i = 0; i < n; i++) {
            const double lsb = tau_lsb(gd, i);
            compare(r, rtd_to_double(out[i]), gd->g[n * k + i], RTD_GOLDEN_TAU_LSB * lsb, k, 'g');
        }
        rtd_crba(m, ws, q, out);
        for (int i = 0; i < n * n; i++) {
            compare(r, rtd_to_double(out[i]), gd->M[n * n * k + i], RTD_GOLDEN_M_TOL, k, 'M');
        }
        rtd_pose_t tool;
        rtd_fk(m, ws, q, &tool);
        compare(r, rtd_to_double(tool.p.x), gd->tool[3 * k + 0], RTD_GOLDEN_TOOL_TOL, k, 'p');
        compare(r, rtd_to_double(tool.p.y), gd->tool[3 * k + 1], RTD_GOLDEN_TOOL_TOL, k, 'p');
        compare(r, rtd_to_double(tool.p.z), gd->tool[3 * k + 2], RTD_GOLDEN_TOOL_TOL, k, 'p');
    }
}
