/*
 * Helpers of the dynamics tests: random states inside a model's limits, and a check that both
 * asserts and records the worst error seen, so every test can print the figure it reached.
 */
#ifndef RTD_DYN_TEST_H
#define RTD_DYN_TEST_H

#include <math.h>
#include <stdio.h>

#include "oracle.h"
#include "rtd/dynamics.h"
#include "rtd/model.h"
#include "rtd/models.h"
#include "rtd_test.h"

/* The hand-written models every oracle test runs on. */
static const rtd_model_t *const dyn_models[] = { &rtd_model_arm5, &rtd_model_lecture_2link };
#define DYN_N_MODELS (int)(sizeof dyn_models / sizeof dyn_models[0])

/* Rounded to the build's scalar, so that the core and a double oracle see the same number. */
static inline double dyn_exact(double x) { return rtd_to_double(rtd_from_double(x)); }

/* q inside the hard limits (+-pi when continuous), qd inside +-qd_max, qdd inside +-qdd_max;
 * every value exactly representable in the build's scalar. */
static inline void dyn_random_state(const rtd_model_t *m, double qdd_max, double *q, double *qd, double *qdd)
{
    for (int i = 0; i < m->n; i++) {
        const rtd_link_t *L = &m->links[i];
        const int cont = (L->flags & RTD_LINK_CONTINUOUS) != 0;
        const double lo = cont ? -M_PI : rtd_to_double(L->q_min), hi = cont ? M_PI : rtd_to_double(L->q_max);
        const double v = rtd_to_double(L->qd_max);
        if (q) q[i] = dyn_exact(rtd_test_uniform(lo, hi));
        if (qd) qd[i] = dyn_exact(rtd_test_uniform(-v, v));
        if (qdd) qdd[i] = dyn_exact(rtd_test_uniform(-qdd_max, qdd_max));
    }
}

/* The oracle tests' loop: for each of dyn_models, its oracle and a workspace, then n_states
 * calls of one_state (which draws its own random state). */
typedef void (*dyn_state_fn)(const rtd_model_t *m, const orc_model_t *o, rtd_ws_t *ws, void *ctx);
static inline void dyn_each_state(const int n_states, dyn_state_fn one_state, void *ctx)
{
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        orc_model_t o;
        orc_load(&o, dyn_models[mi]);
        RTD_WS_DEFINE(ws, 16);
        for (int s = 0; s < n_states; s++) one_state(dyn_models[mi], &o, &ws, ctx);
    }
}

/* dyn_random_state, and the same values as reals for the core (any of rq, rqd, rqdd NULL:
 * not wanted). Out of line (dyn_test.c): inline, gcc cannot see that it writes rq. */
void dyn_random_both(const rtd_model_t *m, double qdd_max, double *q, double *qd, double *qdd, rtd_real_t *rq,
                     rtd_real_t *rqd, rtd_real_t *rqdd);

/* A random wrench on every link: forces within +-f_max, moments within +-n_max. */
static inline void dyn_random_wrenches(const int n, const double f_max, const double n_max, rtd_wrench_t *w)
{
    for (int i = 0; i < n; i++) {
        w[i].f = rtd_v3(rtd_from_double(rtd_test_uniform(-f_max, f_max)), rtd_from_double(rtd_test_uniform(-f_max, f_max)),
                        rtd_from_double(rtd_test_uniform(-f_max, f_max)));
        w[i].n = rtd_v3(rtd_from_double(rtd_test_uniform(-n_max, n_max)), rtd_from_double(rtd_test_uniform(-n_max, n_max)),
                        rtd_from_double(rtd_test_uniform(-n_max, n_max)));
    }
}

/* The worst of |a - ref| / max(1, |ref|) over a test. */
typedef struct {
    const char *what;
    double tol;
    double worst;
} dyn_err_t;

static inline void dyn_check(dyn_err_t *e, double a, double ref, const char *expr, const char *file, int line)
{
    const double rel = fabs(a - ref) / fmax(1.0, fabs(ref));
    if (!(rel <= e->worst)) e->worst = isnan(rel) ? INFINITY : fmax(e->worst, rel);
    rtd_test_assert_near(a, ref, e->tol * fmax(1.0, fabs(ref)), expr, file, line);
}
#define DYN_CHECK(e, a, ref) dyn_check((e), (a), (ref), #a " ~ " #ref, __FILE__, __LINE__)

static inline void dyn_report(const dyn_err_t *e)
{
    printf("  %-52s worst %.2e  tol %.0e (" RTD_SCALAR_NAME ")\n", e->what, e->worst, e->tol);
}

#endif
