/*
 * The oracles on random link tables, not just the two shipped ones: random trees of 1 to
 * RTD_MAX_LINKS links (several roots, prismatic roots, prismatic chains, long chains, stars),
 * random fixed rotations and offsets, random full inertias that obey the triangle inequality,
 * random armature and friction. Each table must pass rtd_model_check, and on random states
 *   rtd_crba = the oracle's M from the kinetic energy,
 *   rtd_rnea = M qdd + C qd + g of the oracle's Lagrangian,
 *   rtd_fd(rtd_rnea(qdd)) = qdd with friction and external wrenches,
 *   rtd_jacobian = the oracle's Jacobian.
 * A seed replays the same tables.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dyn_test.h"
#include "oracle.h"
#include "rtd/dynamics.h"
#include "rtd/inertia.h"
#include "rtd/models.h"

#define NMAX RTD_MAX_LINKS
#define N_MODELS 40
#define N_STATES 25

typedef struct {
    rtd_model_t m;
    rtd_link_t links[NMAX];
} table_t;

static rtd_real_t R(double x) { return rtd_from_double(x); }

static rtd_mat3_t random_rotation(void)
{
    double q[4], n = 0;
    for (int i = 0; i < 4; i++) {
        q[i] = rtd_test_uniform(-1, 1);
        n += q[i] * q[i];
    }
    n = sqrt(n);
    const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    const double M[3][3] = { { 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y) },
                             { 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x) },
                             { 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y) } };
    rtd_mat3_t Rm;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) Rm.m[r][c] = R(M[r][c]);
    return Rm;
}

static rtd_vec3_t random_vec(double a)
{
    return rtd_v3(R(rtd_test_uniform(-a, a)), R(rtd_test_uniform(-a, a)), R(rtd_test_uniform(-a, a)));
}

/* shape: 0 random tree, 1 chain, 2 star on link 0, 3 several roots */
static void random_table(table_t *t, int n, int shape)
{
    memset(t, 0, sizeof *t);
    for (int i = 0; i < n; i++) {
        rtd_link_t *L = &t->links[i];
        L->name = "random";
        switch (shape) {
        case 1: L->parent = (int16_t)(i - 1); break;
        case 2: L->parent = (int16_t)(i == 0 ? -1 : 0); break;
        case 3: L->parent = (int16_t)(i < 3 ? -1 : (int)rtd_test_uniform(-1, i)); break;
        default: L->parent = (int16_t)(i == 0 ? -1 : (int)rtd_test_uniform(0, i)); break;
        }
        if (L->parent >= i) L->parent = (int16_t)(i - 1);
        L->type = rtd_test_uniform(0, 1) < 0.3 ? RTD_JOINT_PRISMATIC : RTD_JOINT_REVOLUTE;
        L->E = random_rotation();
        L->p = random_vec(0.3);
        L->mass = R(rtd_test_uniform(0.2, 3));
        L->com = random_vec(0.15);
        /* principal moments a, b, c with c <= a + b (and so on), in random axes */
        const double a = rtd_test_uniform(1e-3, 2e-2), b = rtd_test_uniform(1e-3, 2e-2);
        const double c = rtd_test_uniform(fabs(a - b), a + b);
        const rtd_sym3_t D = { R(a), R(b), R(c), R(0), R(0), R(0) };
        const rtd_mat3_t Q = random_rotation();
        L->inertia = rtd_inertia_rotate(&Q, &D);
        L->armature = R(rtd_test_uniform(0, 1) < 0.5 ? 0 : rtd_test_uniform(0, 0.05));
        L->damping = R(rtd_test_uniform(0, 1));
        L->coulomb = R(rtd_test_uniform(0, 0.5));
        const int prism = L->type == RTD_JOINT_PRISMATIC;
        L->q_min = R(prism ? -0.2 : -3);
        L->q_soft_min = R(prism ? -0.19 : -2.9);
        L->q_soft_max = R(prism ? 0.19 : 2.9);
        L->q_max = R(prism ? 0.2 : 3);
        L->qd_max = R(prism ? 0.5 : 3);
        L->tau_max = R(100);
    }
    t->m.name = "random";
    t->m.n = (uint16_t)n;
    t->m.links = t->links;
    const rtd_vec3_t g = random_vec(1);
    const double gn = sqrt(rtd_to_double(rtd_v3_dot(g, g)));
    t->m.gravity = rtd_v3_scale(g, R(9.81 / gn));
    t->m.coulomb_v = R(rtd_test_uniform(0.005, 0.1));
    t->m.tool_link = (int16_t)(rtd_test_uniform(0, 1) < 0.2 ? -1 : (int)rtd_test_uniform(0, n));
    if (t->m.tool_link >= n) t->m.tool_link = (int16_t)(n - 1);
    t->m.tool_R = random_rotation();
    t->m.tool_p = random_vec(0.1);
}

static void test_random_trees_match_oracles(void **state)
{
    (void)state;
    /* Rounding grows with the depth of the tree (up to 16 links in a chain here), so these
     * tolerances are wider than those of the 5-link arm. */
    dyn_err_t eM = { "crba vs oracle M", TOL(1e-13, 3e-5), 0 };
    dyn_err_t eL = { "rnea vs oracle Lagrangian M qdd + C qd + g", TOL(5e-10, 5e-4), 0 };
    dyn_err_t eF = { "fd(rnea(qdd), friction, wrenches) vs qdd", TOL(1e-11, 5e-3), 0 };
    dyn_err_t eJ = { "rtd_jacobian vs oracle Jacobian", TOL(1e-14, 3e-6), 0 };
    int links_total = 0, prismatic_roots = 0, multi_root = 0;
    for (int k = 0; k < N_MODELS; k++) {
        const int n = k < 4 ? 1 + k : k % 8 == 0 ? NMAX : 1 + (int)rtd_test_uniform(0, NMAX);
        table_t t;
        random_table(&t, n > NMAX ? NMAX : n, k % 4);
        const rtd_model_t *m = &t.m;
        int bad = 0;
        const rtd_err_t err = rtd_model_check(m, &bad);
        if (err != RTD_OK) fail_msg("random table %d: %s at link %d", k, rtd_err_str(err), bad);
        links_total += m->n;
        prismatic_roots += m->links[0].type == RTD_JOINT_PRISMATIC;
        for (int i = 1; i < m->n; i++) multi_root |= m->links[i].parent < 0;
        orc_model_t o;
        orc_load(&o, m);
        rtd_ws_t ws;
        for (int s = 0; s < N_STATES; s++) {
            double q[NMAX], qd[NMAX], qdd[NMAX], M_ref[NMAX * NMAX], tau_ref[NMAX], J_o[6 * NMAX];
            dyn_random_state(m, 5, q, qd, qdd);
            rtd_real_t rq[NMAX], rqd[NMAX], rqdd[NMAX], rM[NMAX * NMAX], rtau[NMAX], rqdd2[NMAX], rJ[6 * NMAX];
            to_real(rq, q, m->n);
            to_real(rqd, qd, m->n);
            to_real(rqdd, qdd, m->n);
            const int nn = m->n;

            rtd_crba(m, &ws, rq, rM);
            orc_mass_matrix(&o, q, M_ref);
            for (int e = 0; e < nn * nn; e++) DYN_CHECK(&eM, rtd_to_double(rM[e]), M_ref[e]);

            rtd_rnea(m, &ws, rq, rqd, rqdd, NULL, 0, rtau);
            orc_inverse_dynamics(&o, q, qd, qdd, 1e-3, tau_ref);
            for (int i = 0; i < nn; i++) DYN_CHECK(&eL, rtd_to_double(rtau[i]), tau_ref[i]);

            rtd_wrench_t w[NMAX];
            for (int i = 0; i < nn; i++) {
                w[i].f = random_vec(10);
                w[i].n = random_vec(1);
            }
            rtd_rnea(m, &ws, rq, rqd, rqdd, w, RTD_DYN_FRICTION, rtau);
            rtd_fd(m, &ws, rq, rqd, rtau, w, RTD_DYN_FRICTION, rqdd2);
            for (int i = 0; i < nn; i++) DYN_CHECK(&eF, rtd_to_double(rqdd2[i]), qdd[i]);

            rtd_jacobian(m, &ws, rq, rJ);
            orc_jacobian_tool(&o, q, J_o);
            for (int e = 0; e < 6 * nn; e++) DYN_CHECK(&eJ, rtd_to_double(rJ[e]), J_o[e]);
        }
    }
    printf("  %d random tables, %d links in all, %d with a prismatic root, several roots: %s\n", N_MODELS,
           links_total, prismatic_roots, multi_root ? "yes" : "no");
    assert_true(multi_root);
    dyn_report(&eM);
    dyn_report(&eL);
    dyn_report(&eF);
    dyn_report(&eJ);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_trees_match_oracles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
