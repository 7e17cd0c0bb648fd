/*
 * Helpers of the dynamics tests: random states inside a model's limits, and a check that both
 * asserts and records the worst error seen, so every test can print the figure it reached.
 */
#ifndef RTD_DYN_TEST_H
#define RTD_DYN_TEST_H

#include <math.h>
#include <stdio.h>

#include "rtd/model.h"
#include "rtd_test.h"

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
