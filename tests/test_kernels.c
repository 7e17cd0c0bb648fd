/*
 * Tables generated with kernels (rtd-urdf2c --kernels, rtd/kernels.h) against the general code
 * on the same numbers. Each table is called twice per random state: as itself (its kernels) and
 * as a copy (not the table the kernels were compiled for, so the general code runs). Both must
 * agree on every output of rtd_rnea (every combination of qd, qdd and external wrenches, with
 * and without friction), rtd_gravity, rtd_bias, rtd_crba, rtd_fd and rtd_fk (every link frame).
 * The tables: UR5 (a chain of signed-permutation frames), xArm7 (frames turned 1.5708 about x:
 * the kernels' rotation about x), and from tests/urdf a tree, a file of general rotations and
 * axes with a slide, and a chain of slides (mk/unit.mk generates them, with armature and
 * friction). The general code itself is checked against the oracles
 * elsewhere (test_random_trees, test-urdf against Pinocchio); here: that the kernels are it.
 * Floating scalars only: the fixed-point host build compiles tables alone (Makefile,
 * KERNEL_CFLAGS; its kernels gave the same bits as the general code when built once).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dyn_test.h"
#include "rtd/dynamics.h"
#include "rtd/kernels.h"
#include "rtd_model_k_feature_axes.h"
#include "rtd_model_k_feature_prismatic.h"
#include "rtd_model_k_feature_tree.h"
#include "rtd_model_k_xarm7.h"
#include "rtd_model_ur5.h"

#define NMAX 8
#define N_STATES 40

static const rtd_model_t *const tables[] = { &rtd_model_ur5, &rtd_model_k_feature_tree, &rtd_model_k_feature_axes,
                                             &rtd_model_k_feature_prismatic, &rtd_model_k_xarm7 };
#define N_TABLES (int)(sizeof tables / sizeof tables[0])

/* Relative to the output's largest entry: the kernels drop zero products and contract other
 * multiply-adds than the general code, so their rounding differs. */
static const double tol = TOL(1e-12, 1e-5);

static double worst;

static void agree(const char *what, const rtd_model_t *m, const rtd_real_t *k, const rtd_real_t *g, const int count)
{
    double scale = 1.0;
    for (int i = 0; i < count; i++) {
        scale = fmax(scale, fabs(rtd_to_double(g[i])));
    }
    for (int i = 0; i < count; i++) {
        const double d = fabs(rtd_to_double(k[i]) - rtd_to_double(g[i])) / scale;
        worst = fmax(worst, d);
        if (!(d <= tol)) {
            fail_msg("%s on %s, entry %d: kernels %.17g, general code %.17g (relative %.2e > %.0e)", what, m->name, i,
                     rtd_to_double(k[i]), rtd_to_double(g[i]), d, tol);
        }
    }
}

static void agree_pose(const char *what, const rtd_model_t *m, const rtd_pose_t *k, const rtd_pose_t *g)
{
    rtd_real_t a[12], b[12];
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
            a[3 * r + c] = k->R.m[r][c];
            b[3 * r + c] = g->R.m[r][c];
        }
    }
    a[9] = k->p.x, a[10] = k->p.y, a[11] = k->p.z;
    b[9] = g->p.x, b[10] = g->p.y, b[11] = g->p.z;
    agree(what, m, a, b, 12);
}

static void test_tables_have_kernels(void **state)
{
    (void)state;
    for (int t = 0; t < N_TABLES; t++) {
        const rtd_model_t *m = tables[t];
        int bad = -2;
        assert_int_equal(rtd_model_check(m, &bad), RTD_OK);
        assert_non_null(rtd_kernels_of(m));
        assert_ptr_equal(rtd_kernels_of(m)->model, m);
        const rtd_model_t copy = *m; /* same numbers, another table: the general code */
        assert_null(rtd_kernels_of(&copy));
    }
}


static void test_kernels_are_the_general_code(void **state)
{
    (void)state;
    worst = 0;
    RTD_WS_DEFINE(ws_k, NMAX);
    RTD_WS_DEFINE(ws_g, NMAX);
    for (int t = 0; t < N_TABLES; t++) {
        const rtd_model_t *K = tables[t];
        const rtd_model_t copy = *K;
        const rtd_model_t *G = &copy;
        const int n = K->n;
        assert_true(n <= NMAX);
        for (int s = 0; s < N_STATES; s++) {
            double dq[NMAX], dqd[NMAX], dqdd[NMAX];
            rtd_real_t q[NMAX], qd[NMAX], qdd[NMAX], tau[NMAX];
            rtd_real_t k[NMAX * NMAX], g[NMAX * NMAX];
            rtd_wrench_t w[NMAX];
            dyn_random_both(K, 5.0, dq, dqd, dqdd, q, qd, qdd);
            for (int i = 0; i < n; i++) {
                tau[i] = rtd_from_double(rtd_test_uniform(-10, 10));
            }
            dyn_random_wrenches(n, 5, 1, w);
            for (int v = 0; v < 16; v++) { /* qd, qdd, wrenches, friction: on or off */
                const rtd_real_t *vqd = v & 1 ? qd : NULL, *vqdd = v & 2 ? qdd : NULL;
                const rtd_wrench_t *vw = v & 4 ? w : NULL;
                const unsigned flags = v & 8 ? RTD_DYN_FRICTION : 0u;
                rtd_rnea(K, &ws_k, q, vqd, vqdd, vw, flags, k);
                rtd_rnea(G, &ws_g, q, vqd, vqdd, vw, flags, g);
                agree("rtd_rnea", K, k, g, n);
                rtd_fd(K, &ws_k, q, vqd, tau, vw, flags, k);
                rtd_fd(G, &ws_g, q, vqd, tau, vw, flags, g);
                agree("rtd_fd", K, k, g, n);
            }
            rtd_gravity(K, &ws_k, q, k);
            rtd_gravity(G, &ws_g, q, g);
            agree("rtd_gravity", K, k, g, n);
            rtd_bias(K, &ws_k, q, qd, RTD_DYN_FRICTION, k);
            rtd_bias(G, &ws_g, q, qd, RTD_DYN_FRICTION, g);
            agree("rtd_bias", K, k, g, n);
            rtd_crba(K, &ws_k, q, k);
            rtd_crba(G, &ws_g, q, g);
            agree("rtd_crba", K, k, g, n * n);
            rtd_pose_t tk, tg;
            rtd_fk(K, &ws_k, q, &tk);
            rtd_fk(G, &ws_g, q, &tg);
            agree_pose("rtd_fk tool", K, &tk, &tg);
            for (int i = 0; i < n; i++) {
                agree_pose("rtd_fk link frame", K, &ws_k.X0[i], &ws_g.X0[i]);
            }
        }
    }
    printf("  kernels against the general code, %d tables x %d states: worst %.2e  tol %.0e (" RTD_SCALAR_NAME ")\n",
           N_TABLES, N_STATES, worst, tol);
}


int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tables_have_kernels),
        cmocka_unit_test(test_kernels_are_the_general_code),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
