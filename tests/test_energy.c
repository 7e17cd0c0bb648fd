/*
 * Energy balance of the core's forward dynamics. A fine RK4 integration (state in double,
 * accelerations from rtd_fd) with no torque and no friction must conserve
 * rtd_kinetic_energy + rtd_potential_energy; with friction (RTD_DYN_FRICTION) the energy must
 * fall at the rate the friction law predicts, dE/dt = -qd . tau_f(qd): the integrated
 * dissipated work (tau_f written again in tests/support/oracle.c) must equal the energy lost.
 * Also rtd_kinetic_energy = 1/2 qd^T M qd.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dyn_test.h"
#include "oracle.h"
#include "rtd/dynamics.h"
#include "rtd/models.h"

#define NMAX 16 /* the largest model these tests build (larger ones: test_ws_sizes.c) */
#define DT 1e-4        /* s */
#define DURATION 0.5   /* s */
#define N_STARTS 4


static double energy(const rtd_model_t *m, rtd_ws_t *ws, const double *q, const double *qd)
{
    rtd_real_t rq[NMAX], rqd[NMAX];
    to_real(rq, q, m->n);
    to_real(rqd, qd, m->n);
    return rtd_to_double(rtd_kinetic_energy(m, ws, rq, rqd)) + rtd_to_double(rtd_potential_energy(m, ws, rq));
}

/* x = (q, qd, W): W the work done by the friction torques on the arm's motion so far. */
typedef struct {
    const rtd_model_t *m;
    const orc_model_t *o;
    rtd_ws_t *ws;
    unsigned flags;
} sys_t;

static void deriv(const sys_t *s, const double *x, double *dx)
{
    const int n = s->m->n;
    rtd_real_t rq[NMAX] = { 0 }, rqd[NMAX] = { 0 }, tau[NMAX] = { 0 }, qdd[NMAX];
    to_real(rq, x, n);
    to_real(rqd, x + n, n);
    rtd_fd(s->m, s->ws, rq, rqd, tau, NULL, s->flags, qdd);
    memcpy(dx, x + n, sizeof(double) * (size_t)n);
    to_double(dx + n, qdd, n);
    /* the power the friction dissipates, at the velocity the core saw */
    double qd[NMAX], tf[NMAX];
    to_double(qd, rqd, n);
    orc_friction(s->o, qd, tf);
    double P = 0;
    for (int i = 0; i < n; i++) P += qd[i] * tf[i];
    dx[2 * n] = s->flags & RTD_DYN_FRICTION ? P : 0;
}

static void rk4_step(const sys_t *s, double *x, double h)
{
    const int dim = 2 * s->m->n + 1;
    double k1[2 * NMAX + 1], k2[2 * NMAX + 1], k3[2 * NMAX + 1], k4[2 * NMAX + 1], y[2 * NMAX + 1];
    deriv(s, x, k1);
    for (int i = 0; i < dim; i++) y[i] = x[i] + 0.5 * h * k1[i];
    deriv(s, y, k2);
    for (int i = 0; i < dim; i++) y[i] = x[i] + 0.5 * h * k2[i];
    deriv(s, y, k3);
    for (int i = 0; i < dim; i++) y[i] = x[i] + h * k3[i];
    deriv(s, y, k4);
    for (int i = 0; i < dim; i++) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

typedef struct {
    double worst_balance; /* max_t |E(t) + W(t) - E(0)|, J */
    double E_swing;       /* max_t |E(t) - E(0)|: how much energy moved (with friction: was lost) */
    double W_end;         /* dissipated work at the end, J */
    double T_max;         /* largest kinetic energy seen, J */
    int monotone;         /* E never rose by more than the balance tolerance */
} run_t;

static run_t simulate(const rtd_model_t *m, unsigned flags, const double *q0, const double *qd0, double tol)
{
    orc_model_t o;
    orc_load(&o, m);
    RTD_WS_DEFINE(ws, NMAX);
    const sys_t s = { m, &o, &ws, flags };
    const int n = m->n;
    double x[2 * NMAX + 1];
    memcpy(x, q0, sizeof(double) * (size_t)n);
    memcpy(x + n, qd0, sizeof(double) * (size_t)n);
    x[2 * n] = 0;
    const double E0 = energy(m, &ws, x, x + n);
    run_t r = { 0, 0, 0, 0, 1 };
    double E_prev = E0;
    const int steps = (int)lround(DURATION / DT);
    for (int k = 0; k < steps; k++) {
        rk4_step(&s, x, DT);
        const double E = energy(m, &ws, x, x + n);
        rtd_real_t rq[NMAX], rqd[NMAX];
        to_real(rq, x, n);
        to_real(rqd, x + n, n);
        r.T_max = fmax(r.T_max, rtd_to_double(rtd_kinetic_energy(m, &ws, rq, rqd)));
        r.worst_balance = fmax(r.worst_balance, fabs(E + x[2 * n] - E0));
        r.E_swing = fmax(r.E_swing, fabs(E - E0));
        if (E > E_prev + tol) r.monotone = 0;
        E_prev = E;
    }
    r.W_end = x[2 * n];
    return r;
}

static void start_state(const rtd_model_t *m, double *q, double *qd)
{
    dyn_random_state(m, 0, q, qd, NULL);
    for (int i = 0; i < m->n; i++) qd[i] = dyn_exact(0.5 * qd[i]);
}

static void test_energy_conserved_without_torque_and_friction(void **state)
{
    (void)state;
    const double tol = TOL(2e-8, 1e-4); /* J, over 0.5 s of motion */
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        double worst = 0, T_max = 0;
        for (int k = 0; k < N_STARTS; k++) {
            double q[NMAX], qd[NMAX];
            start_state(m, q, qd);
            const run_t r = simulate(m, 0, q, qd, tol);
            if (!(r.worst_balance <= tol))
                fail_msg("%s, start %d: energy drifted by %.3g J > %.3g J", m->name, k, r.worst_balance, tol);
            assert_true(r.W_end == 0);
            worst = fmax(worst, r.worst_balance);
            T_max = fmax(T_max, r.T_max);
        }
        printf("  %s: no friction, RK4 dt %g s for %g s x %d: |E(t) - E(0)| <= %.2e J (tol %.0e J; "
               "kinetic energy up to %.2f J)\n",
               m->name, DT, DURATION, N_STARTS, worst, tol, T_max);
        assert_true(T_max > 1.0); /* the arm really moved */
    }
}

static void test_energy_friction_dissipates_at_predicted_rate(void **state)
{
    (void)state;
    const double tol = TOL(2e-8, 1e-4); /* J */
    const rtd_model_t *m = &rtd_model_arm5;
    double worst = 0, lost = INFINITY;
    for (int k = 0; k < N_STARTS; k++) {
        double q[NMAX], qd[NMAX];
        start_state(m, q, qd);
        const run_t r = simulate(m, RTD_DYN_FRICTION, q, qd, tol);
        if (!(r.worst_balance <= tol))
            fail_msg("start %d: E(t) + W_friction(t) - E(0) reached %.3g J > %.3g J", k, r.worst_balance, tol);
        assert_true(r.monotone);
        /* the check is not vacuous: friction took a good part of the energy */
        assert_true(r.W_end > 0.1);
        worst = fmax(worst, r.worst_balance);
        lost = fmin(lost, r.W_end);
    }
    printf("  arm5: friction, RK4 dt %g s for %g s x %d: |E(t) - E(0) + int qd.tau_f dt| <= %.2e J "
           "(tol %.0e J) while at least %.2f J was dissipated; E never rose\n",
           DT, DURATION, N_STARTS, worst, tol, lost);
}

/* The instantaneous rate: dE/dt = d/ds E(q + s qd, qd + s qdd) at s = 0 (the chain rule along
 * the motion; a 5-point central difference in s of the core's energies, qdd from rtd_fd)
 * against -qd . tau_f(qd), at random states. Errors are per unit length of (qd, qdd). */
static void test_energy_rate_equals_friction_power(void **state)
{
    (void)state;
    static const double x[4] = { -2, -1, 1, 2 }, wt[4] = { 1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12 };
    dyn_err_t e = { "dE/dt (central difference along the motion) vs -qd.tau_f", TOL(2e-10, 3e-3), 0 };
    const double h = TOL(1e-3, 3e-2);
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        orc_model_t o;
        orc_load(&o, m);
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < 500; k++) {
            double q[NMAX], qd[NMAX], qdd[NMAX], tf[NMAX];
            dyn_random_state(m, 0, q, qd, NULL);
            rtd_real_t rq[NMAX], rqd[NMAX], tau[NMAX] = { 0 }, rqdd[NMAX];
            to_real(rq, q, n);
            to_real(rqd, qd, n);
            rtd_fd(m, &ws, rq, rqd, tau, NULL, RTD_DYN_FRICTION, rqdd);
            to_double(qdd, rqdd, n);
            double norm = 0;
            for (int i = 0; i < n; i++) norm += qd[i] * qd[i] + qdd[i] * qdd[i];
            norm = sqrt(norm);
            const double ds = h / norm; /* a step of length h in (q, qd) */
            double dEdt = 0;
            for (int t = 0; t < 4; t++) {
                double qs[NMAX], qds[NMAX];
                for (int i = 0; i < n; i++) {
                    qs[i] = q[i] + x[t] * ds * qd[i];
                    qds[i] = qd[i] + x[t] * ds * qdd[i];
                }
                dEdt += wt[t] * energy(m, &ws, qs, qds) / ds;
            }
            orc_friction(&o, qd, tf);
            double P = 0;
            for (int i = 0; i < n; i++) P += qd[i] * tf[i];
            /* per unit length of (qd, qdd): the rounding floor of the difference quotient,
             * eps E / ds, grows with that length */
            const double scale = fmax(1.0, norm);
            DYN_CHECK(&e, dEdt / scale, -P / scale);
        }
    }
    dyn_report(&e);
}

static void test_energy_kinetic_is_half_qd_M_qd(void **state)
{
    (void)state;
    dyn_err_t e = { "rtd_kinetic_energy vs 1/2 qd' rtd_crba qd", TOL(1e-14, 3e-6), 0 };
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < 2000; k++) {
            double q[NMAX], qd[NMAX], M[NMAX * NMAX];
            dyn_random_state(m, 0, q, qd, NULL);
            rtd_real_t rq[NMAX], rqd[NMAX], rM[NMAX * NMAX];
            to_real(rq, q, n);
            to_real(rqd, qd, n);
            rtd_crba(m, &ws, rq, rM);
            to_double(M, rM, n * n);
            double quad = 0;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++) quad += 0.5 * qd[i] * M[i * n + j] * qd[j];
            DYN_CHECK(&e, rtd_to_double(rtd_kinetic_energy(m, &ws, rq, rqd)), quad);
        }
    }
    dyn_report(&e);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_energy_kinetic_is_half_qd_M_qd),
        cmocka_unit_test(test_energy_rate_equals_friction_power),
        cmocka_unit_test(test_energy_conserved_without_torque_and_friction),
        cmocka_unit_test(test_energy_friction_dissipates_at_predicted_rate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
