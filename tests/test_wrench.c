/*
 * An external wrench adds J^T F to the joint torques. F = (f, n) is given in base coordinates
 * at the tool point (force, moment about that point), as a payload or a contact would be
 * measured; the test converts it into rtd_wrench_t terms (what the link exerts on its
 * environment, link coordinates, moment about the link origin) with the oracle's own
 * kinematics, and checks rtd_rnea(with) - rtd_rnea(without) = J^T F with J = rtd_jacobian.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dyn_test.h"
#include "oracle.h"
#include "rtd/dynamics.h"
#include "rtd/models.h"

#define NMAX 16 /* the largest model these tests build (larger ones: test_ws_sizes.c) */
#define N_STATES 2000


/* F (base coordinates, moment about the point P0) -> the wrench on link k in link terms. */
static rtd_wrench_t to_link_wrench(const orc_tf_t T_k, const double P0[3], const double F[6])
{
    const double rel[3] = { P0[0] - T_k[0][3], P0[1] - T_k[1][3], P0[2] - T_k[2][3] };
    /* moment about the link origin: n + (P - o) x f */
    const double n0[3] = { F[3] + rel[1] * F[2] - rel[2] * F[1], F[4] + rel[2] * F[0] - rel[0] * F[2],
                           F[5] + rel[0] * F[1] - rel[1] * F[0] };
    double f[3], n[3];
    for (int a = 0; a < 3; a++) { /* R^T */
        f[a] = T_k[0][a] * F[0] + T_k[1][a] * F[1] + T_k[2][a] * F[2];
        n[a] = T_k[0][a] * n0[0] + T_k[1][a] * n0[1] + T_k[2][a] * n0[2];
    }
    rtd_wrench_t w;
    w.f = rtd_v3(rtd_from_double(f[0]), rtd_from_double(f[1]), rtd_from_double(f[2]));
    w.n = rtd_v3(rtd_from_double(n[0]), rtd_from_double(n[1]), rtd_from_double(n[2]));
    return w;
}

static void random_F(double F[6])
{
    for (int i = 0; i < 3; i++) F[i] = rtd_test_uniform(-50, 50);
    for (int i = 3; i < 6; i++) F[i] = rtd_test_uniform(-5, 5);
}

static void check_JtF(dyn_err_t *e, const rtd_model_t *m, rtd_ws_t *ws, const double *q, const double *qd,
                      const double *qdd, unsigned flags, const rtd_wrench_t *w, const double *J, const double F[6])
{
    const int n = m->n;
    rtd_real_t rq[NMAX], rqd[NMAX], rqdd[NMAX], t0[NMAX], t1[NMAX];
    to_real(rq, q, n);
    to_real(rqd, qd, n);
    to_real(rqdd, qdd, n);
    rtd_rnea(m, ws, rq, rqd, rqdd, NULL, flags, t0);
    rtd_rnea(m, ws, rq, rqd, rqdd, w, flags, t1);
    for (int j = 0; j < n; j++) {
        double JtF = 0;
        for (int r = 0; r < 6; r++) JtF += J[r * n + j] * F[r];
        DYN_CHECK(e, rtd_to_double(t1[j]) - rtd_to_double(t0[j]), JtF);
    }
}

static void test_wrench_at_tool_adds_JtF(void **state)
{
    (void)state;
    dyn_err_t e = { "RNEA(f_ext) - RNEA vs J^T F, F at the tool", TOL(1e-13, 3e-5), 0 };
    for (int mi = 0; mi < DYN_N_MODELS; mi++) {
        const rtd_model_t *m = dyn_models[mi];
        const int n = m->n;
        orc_model_t o;
        orc_load(&o, m);
        RTD_WS_DEFINE(ws, NMAX);
        for (int k = 0; k < N_STATES; k++) {
            double q[NMAX], qd[NMAX], qdd[NMAX], F[6], J[6 * NMAX];
            dyn_random_state(m, 10, q, qd, qdd);
            random_F(F);
            orc_tf_t T[ORC_MAX], Tt;
            orc_fk(&o, q, T, &Tt);
            const double P0[3] = { Tt[0][3], Tt[1][3], Tt[2][3] };
            rtd_wrench_t w[NMAX];
            memset(w, 0, sizeof w);
            w[m->tool_link] = to_link_wrench(T[m->tool_link], P0, F);
            rtd_real_t rq[NMAX], rJ[6 * NMAX];
            to_real(rq, q, n);
            rtd_jacobian(m, &ws, rq, rJ);
            to_double(J, rJ, 6 * n);
            check_JtF(&e, m, &ws, q, qd, qdd, k & 1 ? RTD_DYN_FRICTION : 0, w, J, F);
        }
    }
    dyn_report(&e);
}

/* The same on every link of arm5 at a random point (rtd_jacobian_point), and the wrenches of
 * several links at once add up. */
static void test_wrench_on_any_link_adds_JtF(void **state)
{
    (void)state;
    dyn_err_t e = { "RNEA(f_ext) - RNEA vs sum J_k^T F_k, any link and point", TOL(1e-13, 3e-5), 0 };
    const rtd_model_t *m = &rtd_model_arm5;
    const int n = m->n;
    orc_model_t o;
    orc_load(&o, m);
    RTD_WS_DEFINE(ws, NMAX);
    for (int k = 0; k < N_STATES; k++) {
        double q[NMAX], qd[NMAX], qdd[NMAX], Fs[NMAX][6], Jsum[6 * NMAX];
        dyn_random_state(m, 10, q, qd, qdd);
        orc_tf_t T[ORC_MAX];
        orc_fk(&o, q, T, NULL);
        rtd_wrench_t w[NMAX];
        memset(w, 0, sizeof w);
        rtd_real_t rq[NMAX];
        to_real(rq, q, n);
        /* Sum of J_k^T F_k over links in a J-shaped accumulator: tau = sum_k J_k^T F_k. */
        double tau_ref[NMAX] = { 0 };
        const int single = k % (n + 1); /* n: all links at once */
        for (int link = 0; link < n; link++) {
            if (single < n && link != single) continue;
            const double pt[3] = { rtd_test_uniform(-0.2, 0.2), rtd_test_uniform(-0.2, 0.2),
                                   rtd_test_uniform(-0.2, 0.2) };
            double ptr[3];
            for (int a = 0; a < 3; a++) ptr[a] = dyn_exact(pt[a]);
            double P0[3];
            for (int r = 0; r < 3; r++)
                P0[r] = T[link][r][0] * ptr[0] + T[link][r][1] * ptr[1] + T[link][r][2] * ptr[2] + T[link][r][3];
            random_F(Fs[link]);
            w[link] = to_link_wrench(T[link], P0, Fs[link]);
            rtd_real_t rJ[6 * NMAX];
            rtd_jacobian_point(m, &ws, rq, link,
                               rtd_v3(rtd_from_double(ptr[0]), rtd_from_double(ptr[1]), rtd_from_double(ptr[2])), rJ);
            to_double(Jsum, rJ, 6 * n);
            for (int j = 0; j < n; j++)
                for (int r = 0; r < 6; r++) tau_ref[j] += Jsum[r * n + j] * Fs[link][r];
        }
        rtd_real_t rqd[NMAX], rqdd[NMAX], t0[NMAX], t1[NMAX];
        to_real(rqd, qd, n);
        to_real(rqdd, qdd, n);
        rtd_rnea(m, &ws, rq, rqd, rqdd, NULL, 0, t0);
        rtd_rnea(m, &ws, rq, rqd, rqdd, w, 0, t1);
        for (int j = 0; j < n; j++) DYN_CHECK(&e, rtd_to_double(t1[j]) - rtd_to_double(t0[j]), tau_ref[j]);
    }
    dyn_report(&e);
}

/* A payload held still: the wrench of a mass's weight at the tool point must be balanced by
 * exactly the gravity torques of that mass added to the arm (a physical reading of the sign). */
static void test_wrench_payload_weight_equals_added_mass(void **state)
{
    (void)state;
    dyn_err_t e = { "gravity(arm + point mass at tool) vs gravity + wrench", TOL(1e-13, 3e-5), 0 };
    const rtd_model_t *m = &rtd_model_arm5;
    const int n = m->n, k = m->tool_link;
    const double mp = 2.0; /* kg */
    orc_model_t o;
    orc_load(&o, m);
    rtd_link_t links[NMAX];
    memcpy(links, m->links, sizeof(rtd_link_t) * n);
    /* the tool link with the payload merged: mass, centre of mass and inertia about it */
    const rtd_link_t *L = &m->links[k];
    const double m0 = rtd_to_double(L->mass), mt = m0 + mp;
    const double c0[3] = { rtd_to_double(L->com.x), rtd_to_double(L->com.y), rtd_to_double(L->com.z) };
    const double cp[3] = { rtd_to_double(m->tool_p.x), rtd_to_double(m->tool_p.y), rtd_to_double(m->tool_p.z) };
    double c[3];
    for (int a = 0; a < 3; a++) c[a] = (m0 * c0[a] + mp * cp[a]) / mt;
    links[k].mass = rtd_from_double(mt);
    links[k].com = rtd_v3(rtd_from_double(c[0]), rtd_from_double(c[1]), rtd_from_double(c[2]));
    rtd_link_derive(&links[k]);
    rtd_model_t heavy = *m;
    heavy.links = links; /* inertia left as it is: gravity does not see it */
    RTD_WS_DEFINE(ws, NMAX);
    for (int s = 0; s < 500; s++) {
        double q[NMAX];
        dyn_random_state(m, 0, q, NULL, NULL);
        orc_tf_t T[ORC_MAX], Tt;
        orc_fk(&o, q, T, &Tt);
        const double P0[3] = { Tt[0][3], Tt[1][3], Tt[2][3] };
        /* the payload pulls on the tool with its weight; the link exerts the opposite on it */
        double F[6] = { 0 };
        for (int a = 0; a < 3; a++) F[a] = -mp * o.gravity[a];
        rtd_wrench_t w[NMAX];
        memset(w, 0, sizeof w);
        w[k] = to_link_wrench(T[k], P0, F);
        rtd_real_t rq[NMAX], g_heavy[NMAX], g_w[NMAX];
        to_real(rq, q, n);
        rtd_gravity(&heavy, &ws, rq, g_heavy);
        rtd_rnea(m, &ws, rq, NULL, NULL, w, 0, g_w);
        for (int j = 0; j < n; j++) DYN_CHECK(&e, rtd_to_double(g_w[j]), rtd_to_double(g_heavy[j]));
    }
    dyn_report(&e);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wrench_at_tool_adds_JtF),
        cmocka_unit_test(test_wrench_on_any_link_adds_JtF),
        cmocka_unit_test(test_wrench_payload_weight_equals_added_mass),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
