/*
 * The lecture's 2-link planar arm with point masses against its closed form, written here from
 * the textbook equations, sharing nothing with the core but the table's constants.
 * rtd-test: q16 (also built for the fixed-point scalar; tolerances per scalar with TOLQ)
 */
#include <math.h>
#include <stdio.h>

#include "rtd/dynamics.h"
#include "rtd/models.h"
#include "rtd_test.h"

#define N_STATES 5000
#define G 9.81

typedef struct { double m1, m2, a1, a2; } arm_t;

static arm_t arm_from_table(void)
{
    const rtd_link_t *L = rtd_model_lecture_2link.links;
    const arm_t a = { rtd_to_double(L[0].mass), rtd_to_double(L[1].mass), rtd_to_double(L[1].p.x),
                      2.0 * rtd_to_double(L[1].com.x) };
    return a;
}

/* tau = M qdd + C + g, the closed form of the lecture's example. */
static void closed_form(const arm_t *a, const double q[2], const double qd[2], const double qdd[2],
                        double tau[2], double M[4])
{
    const double l1 = a->a1 / 2, l2 = a->a2 / 2;
    const double c1 = cos(q[0]), c2 = cos(q[1]), s2 = sin(q[1]), c12 = cos(q[0] + q[1]);
    M[0] = a->m1 * l1 * l1 + a->m2 * (a->a1 * a->a1 + l2 * l2 + 2 * a->a1 * l2 * c2);
    M[1] = M[2] = a->m2 * (l2 * l2 + a->a1 * l2 * c2);
    M[3] = a->m2 * l2 * l2;
    const double h = a->m2 * a->a1 * l2 * s2;
    tau[0] = M[0] * qdd[0] + M[1] * qdd[1] - h * (2 * qd[0] * qd[1] + qd[1] * qd[1]) +
             (a->m1 * l1 + a->m2 * a->a1) * G * c1 + a->m2 * l2 * G * c12;
    tau[1] = M[2] * qdd[0] + M[3] * qdd[1] + h * qd[0] * qd[0] + a->m2 * l2 * G * c12;
}

static void test_two_link_table_is_valid(void **state)
{
    (void)state;
    int bad = 99;
    assert_int_equal(rtd_model_check(&rtd_model_lecture_2link, &bad), RTD_OK);
    assert_int_equal(bad, -1);
}

static void test_two_link_rnea_crba_match_closed_form(void **state)
{
    (void)state;
    const arm_t a = arm_from_table();
    const rtd_model_t *m = &rtd_model_lecture_2link;
    RTD_WS_DEFINE(ws, 16);
    double worst_tau = 0, worst_M = 0;
    for (int k = 0; k < N_STATES; k++) {
        double q[2], qd[2], qdd[2], tau_ref[2], M_ref[4], tau[2], M[4];
        rtd_test_fill(q, 2, -M_PI, M_PI);
        rtd_test_fill(qd, 2, -5, 5);
        rtd_test_fill(qdd, 2, -20, 20);
        closed_form(&a, q, qd, qdd, tau_ref, M_ref);

        rtd_real_t rq[2], rqd[2], rqdd[2], rtau[2], rM[4];
        to_real(rq, q, 2);
        to_real(rqd, qd, 2);
        to_real(rqdd, qdd, 2);
        rtd_rnea(m, &ws, rq, rqd, rqdd, NULL, 0, rtau);
        rtd_crba(m, &ws, rq, rM);
        to_double(tau, rtau, 2);
        to_double(M, rM, 4);
        for (int i = 0; i < 2; i++) {
            assert_near_rel(tau[i], tau_ref[i], TOLQ(1e-12, 2e-5, 1e-3));
            worst_tau = fmax(worst_tau, fabs(tau[i] - tau_ref[i]) / fmax(1, fabs(tau_ref[i])));
        }
        for (int i = 0; i < 4; i++) {
            assert_near_rel(M[i], M_ref[i], TOLQ(1e-12, 2e-6, 2e-4));
            worst_M = fmax(worst_M, fabs(M[i] - M_ref[i]) / fmax(1, fabs(M_ref[i])));
        }
    }
    printf("two-link, %d states: worst relative error tau %.2e, M %.2e\n", N_STATES, worst_tau, worst_M);
}

static void test_two_link_gravity_and_fk(void **state)
{
    (void)state;
    const arm_t a = arm_from_table();
    const rtd_model_t *m = &rtd_model_lecture_2link;
    RTD_WS_DEFINE(ws, 16);
    for (int k = 0; k < N_STATES; k++) {
        double q[2], zero[2] = { 0, 0 }, g_ref[2], M_ref[4], g[2];
        rtd_test_fill(q, 2, -M_PI, M_PI);
        closed_form(&a, q, zero, zero, g_ref, M_ref);
        rtd_real_t rq[2], rg[2];
        to_real(rq, q, 2);
        rtd_gravity(m, &ws, rq, rg);
        to_double(g, rg, 2);
        assert_near_rel(g[0], g_ref[0], TOLQ(1e-12, 2e-5, 1e-3));
        assert_near_rel(g[1], g_ref[1], TOLQ(1e-12, 2e-5, 1e-3));

        rtd_pose_t tool;
        rtd_fk(m, &ws, rq, &tool);
        assert_near(rtd_to_double(tool.p.x), a.a1 * cos(q[0]) + a.a2 * cos(q[0] + q[1]), TOLQ(1e-14, 1e-6, 1e-4));
        assert_near(rtd_to_double(tool.p.y), a.a1 * sin(q[0]) + a.a2 * sin(q[0] + q[1]), TOLQ(1e-14, 1e-6, 1e-4));
        assert_near(rtd_to_double(tool.p.z), 0.0, TOLQ(1e-14, 1e-6, 1e-4));
        assert_near(rtd_to_double(tool.R.m[0][0]), cos(q[0] + q[1]), TOLQ(1e-14, 1e-6, 1e-4));
        assert_near(rtd_to_double(tool.R.m[1][0]), sin(q[0] + q[1]), TOLQ(1e-14, 1e-6, 1e-4));
    }
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_link_table_is_valid),
        cmocka_unit_test(test_two_link_rnea_crba_match_closed_form),
        cmocka_unit_test(test_two_link_gravity_and_fk),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
