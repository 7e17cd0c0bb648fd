/*
 * The oracles on random link tables, not just the two shipped ones: random trees of 1 to
 * NMAX links (several roots, prismatic roots, prismatic chains, long chains, stars),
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
#include "random_model.h"
#include "rtd/dynamics.h"
#include "rtd/inertia.h"
#include "rtd/models.h"

#define NMAX 16 /* the largest model these tests build (larger ones: test_ws_sizes.c) */
#define N_MODELS 40
#define N_STATES 25

typedef struct {
    rtd_model_t m;
    rtd_link_t links[NMAX];
} table_t;

static rtd_real_t R(double x) { return rtd_from_double(x); }

static rtd_vec3_t random_vec(double a)
{
    return rtd_v3(R(rtd_test_uniform(-a, a)), R(rtd_test_uniform(-a, a)), R(rtd_test_uniform(-a, a)));
}

/* shape: 0 random tree, 1 chain, 2 star on link 0, 3 several roots (tests/support/random_model.h) */
static void random_table(table_t *t, int n, int shape) { rtd_test_random_model(&t->m, t->links, n, shape); }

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
        RTD_WS_DEFINE(ws, NMAX);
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

/* A joint frame given as a signed permutation (perm) is applied by picking components; the same
 * frame as a general rotation (perm = 0) by multiplying with its matrix. Both paths must give the
 * same results up to rounding, on every algorithm, for random trees half of whose frames are
 * permutations (tests/support/random_model.c). */
static void test_random_trees_permutation_path_matches_general_path(void **state)
{
    (void)state;
    dyn_err_t e = { "perm path vs general path (rnea, crba, fd, fk)", TOL(1e-12, 2e-5), 0 };
    int perms = 0;
    for (int k = 0; k < 60; k++) {
        const int n = 1 + (int)rtd_test_uniform(0, NMAX);
        table_t t, g;
        random_table(&t, n > NMAX ? NMAX : n, k % 4);
        g = t;
        g.m.links = g.links;
        for (int i = 0; i < t.m.n; i++) {
            perms += t.links[i].perm != 0;
            g.links[i].perm = 0;
        }
        assert_int_equal(rtd_model_check(&g.m, NULL), RTD_OK);
        RTD_WS_DEFINE(ws, NMAX);
        for (int s = 0; s < 20; s++) {
            double q[NMAX], qd[NMAX], qdd[NMAX];
            dyn_random_state(&t.m, 5, q, qd, qdd);
            rtd_real_t rq[NMAX], rqd[NMAX], rqdd[NMAX], a[NMAX * NMAX], b[NMAX * NMAX];
            const int nn = t.m.n;
            to_real(rq, q, nn);
            to_real(rqd, qd, nn);
            to_real(rqdd, qdd, nn);
            rtd_rnea(&t.m, &ws, rq, rqd, rqdd, NULL, RTD_DYN_FRICTION, a);
            rtd_rnea(&g.m, &ws, rq, rqd, rqdd, NULL, RTD_DYN_FRICTION, b);
            for (int i = 0; i < nn; i++) DYN_CHECK(&e, rtd_to_double(a[i]), rtd_to_double(b[i]));
            rtd_crba(&t.m, &ws, rq, a);
            rtd_crba(&g.m, &ws, rq, b);
            for (int i = 0; i < nn * nn; i++) DYN_CHECK(&e, rtd_to_double(a[i]), rtd_to_double(b[i]));
            rtd_fd(&t.m, &ws, rq, rqd, rqdd, NULL, 0, a);
            rtd_fd(&g.m, &ws, rq, rqd, rqdd, NULL, 0, b);
            for (int i = 0; i < nn; i++) DYN_CHECK(&e, rtd_to_double(a[i]), rtd_to_double(b[i]));
            rtd_pose_t pa, pb;
            rtd_fk(&t.m, &ws, rq, &pa);
            rtd_fk(&g.m, &ws, rq, &pb);
            for (int r = 0; r < 3; r++) {
                DYN_CHECK(&e, rtd_to_double(pa.R.m[r][0]), rtd_to_double(pb.R.m[r][0]));
                DYN_CHECK(&e, rtd_to_double(pa.R.m[r][2]), rtd_to_double(pb.R.m[r][2]));
            }
            DYN_CHECK(&e, rtd_to_double(pa.p.x), rtd_to_double(pb.p.x));
            DYN_CHECK(&e, rtd_to_double(pa.p.z), rtd_to_double(pb.p.z));
        }
    }
    printf("  %d joint frames given as permutations\n", perms);
    assert_true(perms > 50);
    dyn_report(&e);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_trees_match_oracles),
        cmocka_unit_test(test_random_trees_permutation_path_matches_general_path),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
