/*
 * Algebraic identities between the core's algorithms, over random states on arm5 and the
 * lecture's 2-link arm:
 *   RNEA(q, qd, qdd) = M(q) qdd + RNEA(q, qd, 0)
 *   FD(q, qd, RNEA(q, qd, qdd)) = qdd      (without and with friction, with an external wrench)
 *   M symmetric positive definite           (a Cholesky written here; smallest pivot > 0)
 *   dM/dt - 2 C skew-symmetric              (dM/dt by central differences of rtd_crba; C from
 *                                            the Christoffel symbols of those differences, and
 *                                            independently by polarising the RNEA's velocity
 *                                            terms, which must agree with it)
 *   gravity = RNEA(q, 0, 0), bias = RNEA(q, qd, 0), friction = damping qd + Coulomb term
 * All arithmetic of the checks is in double.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_test.h"
#include "oracle.h"
#include "rtd/dynamics.h"
#include "rtd/models.h"

#define N_STATES 2000
#define NMAX 16 /* the largest model these tests build (larger ones: test_ws_sizes.c) */


typedef struct {
    int n;
    double q[NMAX], qd[NMAX], qdd[NMAX];
    rtd_real_t rq[NMAX], rqd[NMAX], rqdd[NMAX];
} state_t;

static void random_state(const rtd_model_t *m, state_t *s)
{
    s->n = m->n;
    dyn_random_state(m, 10, s->q, s->qd, s->qdd);
    to_real(s->rq, s->q, m->n);
    to_real(s->rqd, s->qd, m->n);
    to_real(s->rqdd, s->qdd, m->n);
}

static void rnea_d(const rtd_model_t *m, rtd_ws_t *ws, const double *q, const double *qd, const double *qdd,
                   const rtd_wrench_t *f_ext, unsigned flags, double *tau)
{
    rtd_real_t rq[NMAX], rqd[NMAX], rqdd[NMAX], rtau[NMAX];
    to_real(rq, q, m->n);
    if (qd) to_real(rqd, qd, m->n);
    if (qdd) to_real(rqdd, qdd, m->n);
    rtd_rnea(m, ws, rq, qd ? rqd : NULL, qdd ? rqdd : NULL, f_ext, flags, rtau);
    to_double(tau, rtau, m->n);
}

static void crba_d(const rtd_model_t *m, rtd_ws_t *ws, const double *q, double *M)
{
    rtd_real_t rq[NMAX], rM[NMAX * NMAX];
    to_real(rq, q, m->n);
    rtd_crba(m, ws, rq, rM);
    to_double(M, rM, m->n * m->n);
}

static void test_identities_rnea_is_mass_matrix_plus_bias(void **state)
{
    (void)state;
    dyn_err_t e = { "RNEA(q,qd,qdd) vs M qdd + RNEA(q,qd,0)", TOL(1e-13, 3e-5), 0 };
    dyn_err_t ef = { "  ... with friction and external wrenches", TOL(1e-13, 3e-5), 0 };
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < N_STATES; k++) {
            state_t s;
            random_state(m, &s);
            rtd_wrench_t w[NMAX];
            dyn_random_wrenches(n, 20, 3, w); /* payload-sized: tens of N, a few N m */
            double M[NMAX * NMAX];
            crba_d(m, &ws, s.q, M);
            for (int variant = 0; variant < 2; variant++) {
                const unsigned flags = variant ? RTD_DYN_FRICTION : 0;
                const rtd_wrench_t *f_ext = variant ? w : NULL;
                double tau[NMAX], h[NMAX];
                rnea_d(m, &ws, s.q, s.qd, s.qdd, f_ext, flags, tau);
                rnea_d(m, &ws, s.q, s.qd, NULL, f_ext, flags, h);
                for (int i = 0; i < n; i++) {
                    double Mqdd = 0;
                    for (int j = 0; j < n; j++) Mqdd += M[i * n + j] * s.qdd[j];
                    DYN_CHECK(variant ? &ef : &e, tau[i], Mqdd + h[i]);
                }
            }
        }
    }
    dyn_report(&e);
    dyn_report(&ef);
}

/* |qdd_fd - qdd| is bounded by cond(M) eps |qdd|; tolerances are relative to max(1, |qdd|). */
static void test_identities_forward_dynamics_inverts_rnea(void **state)
{
    (void)state;
    dyn_err_t e[3] = { { "FD(q,qd,RNEA(q,qd,qdd)) vs qdd", TOL(2e-12, 5e-4), 0 },
                       { "  ... with RTD_DYN_FRICTION", TOL(2e-12, 5e-4), 0 },
                       { "  ... with friction and external wrenches", TOL(2e-12, 5e-4), 0 } };
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < N_STATES; k++) {
            state_t s;
            random_state(m, &s);
            rtd_wrench_t w[NMAX];
            dyn_random_wrenches(n, 20, 3, w); /* payload-sized: tens of N, a few N m */
            for (int variant = 0; variant < 3; variant++) {
                const unsigned flags = variant ? RTD_DYN_FRICTION : 0;
                const rtd_wrench_t *f_ext = variant == 2 ? w : NULL;
                rtd_real_t tau[NMAX], qdd[NMAX];
                rtd_rnea(m, &ws, s.rq, s.rqd, s.rqdd, f_ext, flags, tau);
                rtd_fd(m, &ws, s.rq, s.rqd, tau, f_ext, flags, qdd);
                for (int i = 0; i < n; i++) DYN_CHECK(&e[variant], rtd_to_double(qdd[i]), s.qdd[i]);
            }
        }
    }
    for (int v = 0; v < 3; v++) dyn_report(&e[v]);
}

/* FD with the velocity and the wrenches left out (NULL) is the same as with zeros. */
static void test_identities_forward_dynamics_null_arguments(void **state)
{
    (void)state;
    /* the NULL and zero paths are specialised apart (rtd_rnea), so they round apart: in f32 with
     * fused multiply-adds by up to about 10 ulp of a torque of order 1, and forward dynamics
     * multiplies that by M^-1 (seeds 100-400: up to 7.6e-6 on qdd of order 1, which failed a
     * 4e-6 bound in 12 of 301 runs) */
    dyn_err_t e_fd = { "FD(q,NULL,tau) vs FD(q,0,tau)", TOL(1e-14, 4e-5), 0 };
    dyn_err_t e = { "RNEA NULLs vs zeros", TOL(1e-14, 4e-6), 0 };
    const rtd_model_t *m = &rtd_model_arm5;
    const int n = m->n;
    RTD_WS_DEFINE(ws, NMAX);
    for (int k = 0; k < 200; k++) {
        state_t s;
        random_state(m, &s);
        rtd_real_t zero[NMAX] = { 0 }, a[NMAX], b[NMAX];
        rtd_wrench_t w0[NMAX];
        memset(w0, 0, sizeof w0);
        rtd_fd(m, &ws, s.rq, NULL, s.rqdd, NULL, RTD_DYN_FRICTION, a);
        rtd_fd(m, &ws, s.rq, zero, s.rqdd, w0, RTD_DYN_FRICTION, b);
        for (int i = 0; i < n; i++) DYN_CHECK(&e_fd, rtd_to_double(a[i]), rtd_to_double(b[i]));
        rtd_rnea(m, &ws, s.rq, s.rqd, NULL, NULL, 0, a);
        rtd_rnea(m, &ws, s.rq, s.rqd, zero, w0, 0, b);
        for (int i = 0; i < n; i++) DYN_CHECK(&e, rtd_to_double(a[i]), rtd_to_double(b[i]));
        rtd_rnea(m, &ws, s.rq, NULL, s.rqdd, NULL, RTD_DYN_FRICTION, a);
        rtd_rnea(m, &ws, s.rq, zero, s.rqdd, NULL, RTD_DYN_FRICTION, b);
        for (int i = 0; i < n; i++) DYN_CHECK(&e, rtd_to_double(a[i]), rtd_to_double(b[i]));
    }
    dyn_report(&e_fd);
    dyn_report(&e);
}

static void test_identities_mass_matrix_symmetric_positive_definite(void **state)
{
    (void)state;
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        RTD_WS_DEFINE(ws, NMAX);
        double min_pivot = INFINITY, worst_asym = 0;
        for (int k = 0; k < N_STATES; k++) {
            state_t s;
            random_state(m, &s);
            double M[NMAX * NMAX];
            crba_d(m, &ws, s.q, M);
            for (int i = 0; i < n; i++)
                for (int j = 0; j < i; j++) {
                    worst_asym = fmax(worst_asym, fabs(M[i * n + j] - M[j * n + i]));
                    assert_true(M[i * n + j] == M[j * n + i]);
                }
            const double p = orc_cholesky(n, M, NULL);
            if (!(p > 0)) fail_msg("%s: M not positive definite at state %d: Cholesky pivot %g", m->name, k, p);
            min_pivot = fmin(min_pivot, p);
        }
        printf("  %s: M symmetric (worst |M_ij - M_ji| %.1e), Cholesky succeeds, smallest pivot %.3e\n", m->name,
               worst_asym, min_pivot);
    }
}

/* Central difference (5-point) of rtd_crba along a direction dq: dM/ds at s = 0 of M(q + s dq). */
static void mass_matrix_directional_derivative(const rtd_model_t *m, rtd_ws_t *ws, const double *q, const double *dq,
                                               double h, double *dM)
{
    static const double x[4] = { -2, -1, 1, 2 }, wt[4] = { 1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12 };
    const int n = m->n;
    memset(dM, 0, sizeof(double) * (size_t)(n * n));
    for (int t = 0; t < 4; t++) {
        double qq[NMAX], M[NMAX * NMAX];
        for (int i = 0; i < n; i++) qq[i] = q[i] + x[t] * h * dq[i];
        crba_d(m, ws, qq, M);
        for (int e = 0; e < n * n; e++) dM[e] += wt[t] * M[e] / h;
    }
}

/*
 * With dM_k = dM/dq_k (central differences of the core's M), the Christoffel matrix is
 * C_ij = sum_k 1/2 (dM_k,ij + dM_j,ik - dM_i,jk) qd_k, and dM/dt = sum_k dM_k qd_k.
 * Independently, the RNEA's velocity terms n(q, qd) = RNEA(q, qd, 0) - RNEA(q, 0, 0) are the
 * quadratic form Gamma(qd, qd) of the Christoffel symbols; polarisation gives
 * C e_j = Gamma(e_j, qd) = (n(qd + e_j) - n(qd - e_j)) / 4, a C built from the RNEA alone.
 * Checks: both C agree; dM/dt - 2C is skew for both.
 */
static void test_identities_mdot_minus_2c_is_skew(void **state)
{
    (void)state;
    const double h = TOL(1e-3, 2e-2);
    dyn_err_t e_skew = { "dM/dt - 2C skew (C by polarising the RNEA)", TOL(5e-11, 2e-3), 0 };
    dyn_err_t e_skew_chr = { "dM/dt - 2C skew (C Christoffel of dM/dq)", TOL(5e-11, 2e-3), 0 };
    dyn_err_t e_c = { "C from the RNEA vs C from Christoffel symbols", TOL(1e-11, 3e-4), 0 };
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < 300; k++) {
            state_t s;
            random_state(m, &s);
            double dMk[NMAX][NMAX * NMAX], Mdot[NMAX * NMAX], C_chr[NMAX * NMAX], C_rnea[NMAX * NMAX];
            double g[NMAX];
            for (int c = 0; c < n; c++) {
                double e[NMAX] = { 0 };
                e[c] = 1;
                mass_matrix_directional_derivative(m, &ws, s.q, e, h, dMk[c]);
            }
            /* dM/dt = |qd| (dM along qd/|qd|): a unit direction keeps the step, and so the
             * truncation error, the same as for the partial derivatives. */
            double norm = 0, dir[NMAX];
            for (int i = 0; i < n; i++) norm += s.qd[i] * s.qd[i];
            norm = sqrt(norm);
            for (int i = 0; i < n; i++) dir[i] = s.qd[i] / norm;
            mass_matrix_directional_derivative(m, &ws, s.q, dir, h, Mdot);
            for (int e = 0; e < n * n; e++) Mdot[e] *= norm;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++) {
                    double c = 0;
                    for (int kk = 0; kk < n; kk++)
                        c += 0.5 * (dMk[kk][i * n + j] + dMk[j][i * n + kk] - dMk[i][j * n + kk]) * s.qd[kk];
                    C_chr[i * n + j] = c;
                }
            rnea_d(m, &ws, s.q, NULL, NULL, NULL, 0, g);
            for (int j = 0; j < n; j++) {
                double a[NMAX], b[NMAX], ta[NMAX], tb[NMAX];
                memcpy(a, s.qd, sizeof a);
                memcpy(b, s.qd, sizeof b);
                a[j] += 1;
                b[j] -= 1;
                rnea_d(m, &ws, s.q, a, NULL, NULL, 0, ta);
                rnea_d(m, &ws, s.q, b, NULL, NULL, 0, tb);
                for (int i = 0; i < n; i++) C_rnea[i * n + j] = ((ta[i] - g[i]) - (tb[i] - g[i])) / 4;
            }
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++) {
                    DYN_CHECK(&e_c, C_rnea[i * n + j], C_chr[i * n + j]);
                    const double N_ij = Mdot[i * n + j] - 2 * C_rnea[i * n + j];
                    const double N_ji = Mdot[j * n + i] - 2 * C_rnea[j * n + i];
                    DYN_CHECK(&e_skew, N_ij, -N_ji);
                    const double Nc_ij = Mdot[i * n + j] - 2 * C_chr[i * n + j];
                    const double Nc_ji = Mdot[j * n + i] - 2 * C_chr[j * n + i];
                    DYN_CHECK(&e_skew_chr, Nc_ij, -Nc_ji);
                }
            /* qd^T (dM/dt - 2C) qd = 0 is the energy form of the same identity (per |qd|^2). */
            double quad = 0, qq = 0;
            for (int i = 0; i < n; i++) {
                qq += s.qd[i] * s.qd[i];
                for (int j = 0; j < n; j++) quad += s.qd[i] * (Mdot[i * n + j] - 2 * C_rnea[i * n + j]) * s.qd[j];
            }
            DYN_CHECK(&e_skew, quad / qq, 0.0);
        }
    }
    dyn_report(&e_c);
    dyn_report(&e_skew);
    dyn_report(&e_skew_chr);
}

static void test_identities_gravity_bias_friction_are_special_cases(void **state)
{
    (void)state;
    dyn_err_t eg = { "rtd_gravity vs RNEA(q, 0, 0)", TOL(1e-14, 4e-6), 0 }; /* as above */
    dyn_err_t eb = { "rtd_bias vs RNEA(q, qd, 0), with and without friction", TOL(1e-14, 1e-6), 0 };
    dyn_err_t ef = { "RNEA friction part vs damping qd + coulomb sgn_smooth", TOL(1e-13, 2e-5), 0 };
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        orc_model_t o;
        orc_load(&o, m);
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < N_STATES; k++) {
            state_t s;
            random_state(m, &s);
            if (k % 4 == 0)
                for (int i = 0; i < n; i++) s.rqd[i] = rtd_from_double(s.qd[i] = dyn_exact(s.qd[i] * 1e-3));
            rtd_real_t zero[NMAX] = { 0 }, a[NMAX], b[NMAX], tf[NMAX];
            rtd_gravity(m, &ws, s.rq, a);
            rtd_rnea(m, &ws, s.rq, zero, zero, NULL, 0, b);
            for (int i = 0; i < n; i++) DYN_CHECK(&eg, rtd_to_double(a[i]), rtd_to_double(b[i]));
            rtd_rnea(m, &ws, s.rq, NULL, NULL, NULL, RTD_DYN_FRICTION, b);
            for (int i = 0; i < n; i++) DYN_CHECK(&eg, rtd_to_double(a[i]), rtd_to_double(b[i]));
            for (unsigned flags = 0; flags <= RTD_DYN_FRICTION; flags++) {
                rtd_bias(m, &ws, s.rq, s.rqd, flags, a);
                rtd_rnea(m, &ws, s.rq, s.rqd, zero, NULL, flags, b);
                for (int i = 0; i < n; i++) DYN_CHECK(&eb, rtd_to_double(a[i]), rtd_to_double(b[i]));
            }
            double tf_ref[NMAX];
            orc_friction(&o, s.qd, tf_ref);
            rtd_rnea(m, &ws, s.rq, s.rqd, s.rqdd, NULL, RTD_DYN_FRICTION, a);
            rtd_rnea(m, &ws, s.rq, s.rqd, s.rqdd, NULL, 0, b);
            rtd_friction(m, s.rqd, tf);
            for (int i = 0; i < n; i++) {
                DYN_CHECK(&ef, rtd_to_double(a[i]) - rtd_to_double(b[i]), tf_ref[i]);
                DYN_CHECK(&ef, rtd_to_double(tf[i]), tf_ref[i]);
            }
        }
    }
    dyn_report(&eg);
    dyn_report(&eb);
    dyn_report(&ef);
}

/* The friction law's shape: odd, zero at rest, continuous, tending to damping qd +- coulomb. */
static void test_identities_friction_is_smooth_and_odd(void **state)
{
    (void)state;
    const rtd_model_t *m = &rtd_model_arm5;
    const int n = m->n;
    rtd_real_t qd[NMAX] = { 0 }, neg[NMAX], tf[NMAX], tfn[NMAX];
    for (int i = 0; i < n; i++) qd[i] = rtd_from_double(0);
    rtd_friction(m, qd, tf);
    for (int i = 0; i < n; i++) assert_near(rtd_to_double(tf[i]), 0.0, 0.0);
    for (int k = -60; k <= 60; k++) {
        const double v = k == 0 ? 1e-9 : copysign(pow(10.0, abs(k) / 20.0 - 3.0), k);
        for (int i = 0; i < n; i++) {
            qd[i] = rtd_from_double(v);
            neg[i] = rtd_neg(qd[i]);
        }
        rtd_friction(m, qd, tf);
        rtd_friction(m, neg, tfn);
        for (int i = 0; i < n; i++) {
            const rtd_link_t *L = &m->links[i];
            const double dmp = rtd_to_double(L->damping), cou = rtd_to_double(L->coulomb);
            const double vv = rtd_to_double(qd[i]);
            assert_near(rtd_to_double(tf[i]), -rtd_to_double(tfn[i]), 0.0);
            /* strictly between the viscous part and the viscous part plus full Coulomb */
            assert_true(fabs(rtd_to_double(tf[i])) <= fabs(dmp * vv) + cou + TOL(1e-12, 1e-5));
            if (cou > 0) assert_true(rtd_to_double(tf[i]) * vv > 0);
        }
    }
    /* At v = coulomb_v the smooth sign is 1/sqrt(2) ~ 71 % (rtd/model.h). */
    const double v0 = rtd_to_double(m->coulomb_v);
    for (int i = 0; i < n; i++) qd[i] = m->coulomb_v;
    rtd_friction(m, qd, tf);
    for (int i = 0; i < n; i++) {
        const rtd_link_t *L = &m->links[i];
        assert_near(rtd_to_double(tf[i]), rtd_to_double(L->damping) * v0 + rtd_to_double(L->coulomb) / sqrt(2.0),
                    TOL(1e-14, 1e-6));
    }
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_identities_rnea_is_mass_matrix_plus_bias),
        cmocka_unit_test(test_identities_forward_dynamics_inverts_rnea),
        cmocka_unit_test(test_identities_forward_dynamics_null_arguments),
        cmocka_unit_test(test_identities_mass_matrix_symmetric_positive_definite),
        cmocka_unit_test(test_identities_mdot_minus_2c_is_skew),
        cmocka_unit_test(test_identities_gravity_bias_friction_are_special_cases),
        cmocka_unit_test(test_identities_friction_is_smooth_and_odd),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
