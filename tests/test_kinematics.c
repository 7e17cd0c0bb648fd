/*
 * Forward kinematics and Jacobians: rtd_fk against the oracle's 4x4 homogeneous transforms
 * (tests/support/oracle.c), and rtd_jacobian / rtd_jacobian_point against central differences
 * of rtd_fk (linear rows from the point's position, angular rows from dR/dq R^T) and against
 * the oracle's geometric Jacobian.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dyn_test.h"
#include "oracle.h"
#include "rtd/dynamics.h"
#include "rtd/models.h"

#define NMAX 16 /* the largest model these tests build (larger ones: test_ws_sizes.c) */
#define N_STATES 1000


static void test_kinematics_fk_matches_homogeneous_transforms(void **state)
{
    (void)state;
    dyn_err_t e = { "rtd_fk links and tool vs oracle 4x4 products", TOL(1e-14, 2e-6), 0 };
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        orc_model_t o;
        orc_load(&o, m);
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < N_STATES; k++) {
            double q[NMAX];
            rtd_real_t rq[NMAX];
            dyn_random_both(m, 0, q, NULL, NULL, rq, NULL, NULL);
            rtd_pose_t tool;
            rtd_fk(m, &ws, rq, &tool);
            orc_tf_t T[ORC_MAX], Tt;
            orc_fk(&o, q, T, &Tt);
            for (int i = 0; i <= n; i++) {
                const rtd_pose_t *X = i < n ? &ws.X0[i] : &tool;
                const double(*ref)[4] = i < n ? T[i] : Tt;
                for (int r = 0; r < 3; r++) {
                    for (int c = 0; c < 3; c++) DYN_CHECK(&e, rtd_to_double(X->R.m[r][c]), ref[r][c]);
                }
                DYN_CHECK(&e, rtd_to_double(X->p.x), ref[0][3]);
                DYN_CHECK(&e, rtd_to_double(X->p.y), ref[1][3]);
                DYN_CHECK(&e, rtd_to_double(X->p.z), ref[2][3]);
            }
        }
    }
    dyn_report(&e);
}

/* A model without a tool frame reports the last link's frame. */
static void test_kinematics_no_tool_is_last_link(void **state)
{
    (void)state;
    rtd_model_t m = rtd_model_arm5;
    m.tool_link = -1;
    RTD_WS_DEFINE(ws, NMAX);
    double q[NMAX];
    rtd_real_t rq[NMAX];
    dyn_random_state(&m, 0, q, NULL, NULL);
    to_real(rq, q, m.n);
    rtd_pose_t tool;
    rtd_fk(&m, &ws, rq, &tool);
    assert_memory_equal(&tool, &ws.X0[m.n - 1], sizeof tool);
    rtd_fk(&m, &ws, rq, NULL); /* NULL tool is allowed */
}

/* The point's position and the link's rotation, in doubles. */
static void point_pose(const rtd_model_t *m, rtd_ws_t *ws, const double *q, int k, const double pt[3], double p[3],
                       double Rm[3][3])
{
    rtd_real_t rq[NMAX];
    to_real(rq, q, m->n);
    rtd_fk(m, ws, rq, NULL);
    const rtd_pose_t *X = &ws->X0[k];
    for (int r = 0; r < 3; r++) {
        p[r] = rtd_to_double(X->p.x) * (r == 0) + rtd_to_double(X->p.y) * (r == 1) + rtd_to_double(X->p.z) * (r == 2);
        for (int c = 0; c < 3; c++) {
            Rm[r][c] = rtd_to_double(X->R.m[r][c]);
            p[r] += Rm[r][c] * pt[c];
        }
    }
}

/* J of the point pt on link k by 5-point central differences of rtd_fk. */
static void jacobian_by_differences(const rtd_model_t *m, rtd_ws_t *ws, const double *q, int k, const double pt[3],
                                    double h, double *J)
{
    static const double x[4] = { -2, -1, 1, 2 }, wt[4] = { 1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12 };
    const int n = m->n;
    double p0[3], R0[3][3];
    point_pose(m, ws, q, k, pt, p0, R0);
    for (int j = 0; j < n; j++) {
        double dp[3] = { 0 }, dR[3][3] = { { 0 } };
        for (int t = 0; t < 4; t++) {
            double qq[NMAX], p[3], Rm[3][3];
            memcpy(qq, q, sizeof(double) * (size_t)n);
            qq[j] += x[t] * h;
            point_pose(m, ws, qq, k, pt, p, Rm);
            for (int r = 0; r < 3; r++) {
                dp[r] += wt[t] * p[r] / h;
                for (int c = 0; c < 3; c++) dR[r][c] += wt[t] * Rm[r][c] / h;
            }
        }
        /* W = dR R^T is skew, W = [omega]x */
        double W[3][3];
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) W[r][c] = dR[r][0] * R0[c][0] + dR[r][1] * R0[c][1] + dR[r][2] * R0[c][2];
        const double w[3] = { 0.5 * (W[2][1] - W[1][2]), 0.5 * (W[0][2] - W[2][0]), 0.5 * (W[1][0] - W[0][1]) };
        for (int r = 0; r < 3; r++) {
            J[r * n + j] = dp[r];
            J[(r + 3) * n + j] = w[r];
        }
    }
}

static void test_kinematics_jacobian_matches_fk_differences(void **state)
{
    (void)state;
    dyn_err_t e = { "rtd_jacobian vs central differences of rtd_fk", TOL(3e-12, 5e-5), 0 };
    dyn_err_t eo = { "rtd_jacobian vs oracle geometric Jacobian", TOL(1e-14, 2e-6), 0 };
    const double h = TOL(1e-3, 2e-2);
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        orc_model_t o;
        orc_load(&o, m);
        RTD_WS_DEFINE(ws, NMAX);
        const double tool_p[3] = { rtd_to_double(m->tool_p.x), rtd_to_double(m->tool_p.y),
                                   rtd_to_double(m->tool_p.z) };
        for (int k = 0; k < 300; k++) {
            double q[NMAX], J[6 * NMAX], J_fd[6 * NMAX], J_o[6 * NMAX];
            rtd_real_t rq[NMAX], rJ[6 * NMAX];
            dyn_random_both(m, 0, q, NULL, NULL, rq, NULL, NULL);
            rtd_jacobian(m, &ws, rq, rJ);
            to_double(J, rJ, 6 * n);
            jacobian_by_differences(m, &ws, q, m->tool_link, tool_p, h, J_fd);
            orc_jacobian_tool(&o, q, J_o);
            for (int r = 0; r < 6 * n; r++) {
                DYN_CHECK(&e, J[r], J_fd[r]);
                DYN_CHECK(&eo, J[r], J_o[r]);
            }
        }
    }
    dyn_report(&e);
    dyn_report(&eo);
}

/* Any point on any link; columns of joints that do not move the link are exactly zero. */
static void test_kinematics_jacobian_point_any_link(void **state)
{
    (void)state;
    dyn_err_t e = { "rtd_jacobian_point vs central differences of rtd_fk", TOL(3e-12, 5e-5), 0 };
    const double h = TOL(1e-3, 2e-2);
    const rtd_model_t *m = &rtd_model_arm5;
    const int n = m->n;
    RTD_WS_DEFINE(ws, NMAX);
    for (int k = 0; k < 300; k++) {
        const int link = k % n;
        double q[NMAX], J[6 * NMAX], J_fd[6 * NMAX];
        const double pt[3] = { dyn_exact(rtd_test_uniform(-0.2, 0.2)), dyn_exact(rtd_test_uniform(-0.2, 0.2)),
                               dyn_exact(rtd_test_uniform(-0.2, 0.2)) };
        rtd_real_t rq[NMAX], rJ[6 * NMAX];
        dyn_random_both(m, 0, q, NULL, NULL, rq, NULL, NULL);
        rtd_jacobian_point(m, &ws, rq, link, rtd_v3(rtd_from_double(pt[0]), rtd_from_double(pt[1]), rtd_from_double(pt[2])),
                           rJ);
        to_double(J, rJ, 6 * n);
        jacobian_by_differences(m, &ws, q, link, pt, h, J_fd);
        for (int r = 0; r < 6 * n; r++) DYN_CHECK(&e, J[r], J_fd[r]);
        for (int j = 0; j < n; j++) {
            int ancestor = 0;
            for (int a = link; a >= 0; a = m->links[a].parent) ancestor |= a == j;
            if (!ancestor)
                for (int r = 0; r < 6; r++) assert_true(J[r * n + j] == 0.0);
        }
        /* the prismatic joint (link 2) moves no orientation */
        for (int r = 3; r < 6; r++) assert_true(J[r * n + 2] == 0.0);
    }
    dyn_report(&e);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kinematics_fk_matches_homogeneous_transforms),
        cmocka_unit_test(test_kinematics_no_tool_is_last_link),
        cmocka_unit_test(test_kinematics_jacobian_matches_fk_differences),
        cmocka_unit_test(test_kinematics_jacobian_point_any_link),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
