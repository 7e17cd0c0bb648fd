/*
 * The Newton-Euler core against an independent Lagrangian (tests/support/oracle.c): M from the
 * kinetic energy through the oracle's own homogeneous-transform kinematics and Jacobians,
 * Christoffel symbols from central differences of M, g as the central-difference gradient of
 * the potential energy. The oracle always computes in double; in the f32 build it reads the
 * same (float) table, so the differences measure the core's float arithmetic.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dyn_test.h"
#include "oracle.h"
#include "rtd/dynamics.h"
#include "rtd/models.h"

#define N_STATES 2000
/* Finite-difference step of the oracle (5-point stencil): truncation ~h^4, rounding ~1e-16/h. */
#define H_ORACLE 1e-3


static void mass_matrix_case(const rtd_model_t *m, const orc_model_t *o, rtd_ws_t *ws, void *e)
{
    const int n = m->n;
    double q[ORC_MAX], M_ref[ORC_MAX * ORC_MAX], M[ORC_MAX * ORC_MAX];
    rtd_real_t rq[ORC_MAX], rM[ORC_MAX * ORC_MAX];
    dyn_random_both(m, 0, q, NULL, NULL, rq, NULL, NULL);
    rtd_crba(m, ws, rq, rM);
    to_double(M, rM, n * n);
    orc_mass_matrix(o, q, M_ref);
    for (int k = 0; k < n * n; k++) DYN_CHECK(e, M[k], M_ref[k]);
}
static void test_lagrange_mass_matrix_from_kinetic_energy(void **state)
{
    (void)state;
    dyn_err_t e = { "crba M vs oracle sum m Jv'Jv + Jw'RIR'Jw + armature", TOL(1e-13, 2e-6), 0 };
    dyn_each_state(N_STATES, mass_matrix_case, &e);
    dyn_report(&e);
}

static void gravity_case(const rtd_model_t *m, const orc_model_t *o, rtd_ws_t *ws, void *e)
{
    double q[ORC_MAX], g_ref[ORC_MAX], g[ORC_MAX];
    rtd_real_t rq[ORC_MAX], rg[ORC_MAX];
    dyn_random_both(m, 0, q, NULL, NULL, rq, NULL, NULL);
    rtd_gravity(m, ws, rq, rg);
    to_double(g, rg, m->n);
    orc_gravity(o, q, H_ORACLE, g_ref);
    for (int k = 0; k < m->n; k++) DYN_CHECK(e, g[k], g_ref[k]);
}
static void test_lagrange_gravity_is_potential_gradient(void **state)
{
    (void)state;
    dyn_err_t e = { "rtd_gravity vs central-difference grad V", TOL(5e-11, 1e-5), 0 };
    dyn_each_state(N_STATES, gravity_case, &e);
    dyn_report(&e);
}

static void rnea_case(const rtd_model_t *m, const orc_model_t *o, rtd_ws_t *ws, void *e)
{
    double q[ORC_MAX], qd[ORC_MAX], qdd[ORC_MAX], tau_ref[ORC_MAX], tau[ORC_MAX];
    rtd_real_t rq[ORC_MAX], rqd[ORC_MAX], rqdd[ORC_MAX], rtau[ORC_MAX];
    dyn_random_both(m, 10, q, qd, qdd, rq, rqd, rqdd);
    rtd_rnea(m, ws, rq, rqd, rqdd, NULL, 0, rtau);
    to_double(tau, rtau, m->n);
    orc_inverse_dynamics(o, q, qd, qdd, H_ORACLE, tau_ref);
    for (int k = 0; k < m->n; k++) DYN_CHECK(e, tau[k], tau_ref[k]);
}
static void test_lagrange_rnea_matches_lagrangian(void **state)
{
    (void)state;
    dyn_err_t e = { "rtd_rnea vs M qdd + C(q,qd) qd + g (Christoffel)", TOL(1e-10, 5e-5), 0 };
    dyn_each_state(N_STATES, rnea_case, &e);
    dyn_report(&e);
}

/* The velocity terms alone (qdd = 0, gravity off by comparing with rtd_gravity): a mistake in a
 * Coriolis or centripetal term cannot hide behind the larger inertial and gravity torques. */
static void velocity_terms_case(const rtd_model_t *m, const orc_model_t *o, rtd_ws_t *ws, void *e)
{
    const int n = m->n;
    static double dM[ORC_MAX * ORC_MAX * ORC_MAX]; /* 2 MB: not on the stack */
    double q[ORC_MAX], qd[ORC_MAX], h[ORC_MAX], g[ORC_MAX], C[ORC_MAX * ORC_MAX];
    rtd_real_t rq[ORC_MAX], rqd[ORC_MAX], rh[ORC_MAX], rg[ORC_MAX];
    dyn_random_both(m, 0, q, qd, NULL, rq, rqd, NULL);
    rtd_bias(m, ws, rq, rqd, 0, rh);
    rtd_gravity(m, ws, rq, rg);
    to_double(h, rh, n);
    to_double(g, rg, n);
    orc_mass_matrix_derivative(o, q, H_ORACLE, dM);
    orc_coriolis_matrix(n, dM, qd, C);
    for (int i = 0; i < n; i++) {
        double Cqd = 0;
        for (int j = 0; j < n; j++) Cqd += C[i * n + j] * qd[j];
        DYN_CHECK(e, h[i] - g[i], Cqd);
    }
}
static void test_lagrange_velocity_terms_match_christoffel(void **state)
{
    (void)state;
    dyn_err_t e = { "rtd_bias - rtd_gravity vs C(q,qd) qd", TOL(1e-10, 3e-5), 0 };
    dyn_each_state(N_STATES, velocity_terms_case, &e);
    dyn_report(&e);
}

static void energies_case(const rtd_model_t *m, const orc_model_t *o, rtd_ws_t *ws, void *ctx)
{
    dyn_err_t *e = ctx; /* kinetic, potential */
    double q[ORC_MAX], qd[ORC_MAX];
    rtd_real_t rq[ORC_MAX], rqd[ORC_MAX];
    dyn_random_both(m, 0, q, qd, NULL, rq, rqd, NULL);
    DYN_CHECK(&e[0], rtd_to_double(rtd_kinetic_energy(m, ws, rq, rqd)), orc_kinetic_energy(o, q, qd));
    DYN_CHECK(&e[1], rtd_to_double(rtd_potential_energy(m, ws, rq)), orc_potential_energy(o, q));
}
static void test_lagrange_energies_match_oracle(void **state)
{
    (void)state;
    dyn_err_t e[2] = { { "rtd_kinetic_energy vs oracle sum 1/2 m v'v + 1/2 w'Iw", TOL(1e-13, 2e-6), 0 },
                       { "rtd_potential_energy vs oracle -sum m g.c", TOL(1e-13, 1e-5), 0 } };
    dyn_each_state(N_STATES, energies_case, e);
    dyn_report(&e[0]);
    dyn_report(&e[1]);
}

/* The oracle's own M must be the Hessian of its own kinetic energy: a self-check that its
 * Jacobians and its kinetic energy agree (they are written separately in oracle.c). */
static void test_lagrange_oracle_is_self_consistent(void **state)
{
    (void)state;
    dyn_err_t e = { "oracle M vs 1/2 qd'M qd from link velocities", 1e-12, 0 };
    const rtd_model_t *m = &rtd_model_arm5;
    const int n = m->n;
    orc_model_t o;
    orc_load(&o, m);
    for (int s = 0; s < 200; s++) {
        double q[ORC_MAX], qd[ORC_MAX], M[ORC_MAX * ORC_MAX];
        dyn_random_state(m, 0, q, qd, NULL);
        orc_mass_matrix(&o, q, M);
        double quad = 0;
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) quad += 0.5 * qd[i] * M[i * n + j] * qd[j];
        DYN_CHECK(&e, quad, orc_kinetic_energy(&o, q, qd));
    }
    dyn_report(&e);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lagrange_oracle_is_self_consistent),
        cmocka_unit_test(test_lagrange_mass_matrix_from_kinetic_energy),
        cmocka_unit_test(test_lagrange_gravity_is_potential_gradient),
        cmocka_unit_test(test_lagrange_velocity_terms_match_christoffel),
        cmocka_unit_test(test_lagrange_rnea_matches_lagrangian),
        cmocka_unit_test(test_lagrange_energies_match_oracle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
