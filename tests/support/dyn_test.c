/* Out-of-line helpers of dyn_test.h. */
#include "dyn_test.h"

void dyn_random_both(const rtd_model_t *m, double qdd_max, double *q, double *qd, double *qdd, rtd_real_t *rq,
                     rtd_real_t *rqd, rtd_real_t *rqdd)
{
    dyn_random_state(m, qdd_max, q, qd, qdd);
    if (rq) to_real(rq, q, m->n);
    if (rqd) to_real(rqd, qd, m->n);
    if (rqdd) to_real(rqdd, qdd, m->n);
}
