/*
 * Workspaces sized per model (rtd/dynamics.h): models past the old fixed 16 links - a 64-link
 * random tree and a 29-joint chain (a humanoid's joint count) built at run time - pass
 * rtd_model_check, and rtd_rnea, rtd_crba and rtd_fd match the oracles with workspaces of
 * exactly n links (memory of rtd_ws_bytes(n) bytes from malloc, so the sanitizer build
 * catches any access past n; and RTD_WS_DEFINE(ws, 29)). rtd_ws_init refuses memory that is
 * too small, and a workspace declared with RTD_WS_DEFINE(ws, 6) holds 6 links.
 * rtd-test: q16 (the workspace tests only: Q16.16 is not meant for 29-link chains)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dyn_test.h"
#include "oracle.h"
#include "random_model.h"
#include "rtd/dynamics.h"
#include "rtd/models.h"

#define N_BIG 64
#define N_CHAIN 29
#define N_STATES 3

#if !defined(RTD_SCALAR_Q16)
static rtd_link_t links_big[N_BIG], links_chain[N_CHAIN];

/* rnea = M qdd + C qd + g of the oracle's Lagrangian, crba = the oracle's M, fd(rnea) = qdd
 * (friction and external wrenches on), on n_states random states, with workspace ws. */
static void match_oracles(const rtd_model_t *m, rtd_ws_t *ws, const char *what)
{
    const int n = m->n;
    assert_true(rtd_ws_fits(ws, m));
    /* Rounding and the oracle's finite differences grow with the depth of the tree (29 and up
     * to 64 links here): wider than the 16-link random trees. */
    dyn_err_t eM = { "crba vs oracle M", TOL(1e-12, 3e-4), 0 };
    dyn_err_t eL = { "rnea vs oracle Lagrangian M qdd + C qd + g", TOL(1e-8, 5e-3), 0 };
    dyn_err_t eF = { "fd(rnea(qdd), friction, wrenches) vs qdd", TOL(1e-9, 5e-2), 0 };
    orc_model_t o;
    orc_load(&o, m);
    for (int s = 0; s < N_STATES; s++) {
        double q[N_BIG], qd[N_BIG], qdd[N_BIG], M_ref[N_BIG * N_BIG], tau_ref[N_BIG];
        rtd_real_t rq[N_BIG], rqd[N_BIG], rqdd[N_BIG], rM[N_BIG * N_BIG], rtau[N_BIG], rqdd2[N_BIG];
        dyn_random_state(m, 5, q, qd, qdd);
        to_real(rq, q, n);
        to_real(rqd, qd, n);
        to_real(rqdd, qdd, n);

        rtd_crba(m, ws, rq, rM);
        orc_mass_matrix(&o, q, M_ref);
        for (int e = 0; e < n * n; e++) DYN_CHECK(&eM, rtd_to_double(rM[e]), M_ref[e]);

        rtd_rnea(m, ws, rq, rqd, rqdd, NULL, 0, rtau);
        orc_inverse_dynamics(&o, q, qd, qdd, 1e-3, tau_ref);
        for (int i = 0; i < n; i++) DYN_CHECK(&eL, rtd_to_double(rtau[i]), tau_ref[i]);

        rtd_wrench_t w[N_BIG];
        for (int i = 0; i < n; i++) {
            w[i].f = rtd_v3(rtd_from_double(rtd_test_uniform(-10, 10)), rtd_from_double(rtd_test_uniform(-10, 10)),
                            rtd_from_double(rtd_test_uniform(-10, 10)));
            w[i].n = rtd_v3(rtd_from_double(rtd_test_uniform(-1, 1)), rtd_from_double(rtd_test_uniform(-1, 1)),
                            rtd_from_double(rtd_test_uniform(-1, 1)));
        }
        rtd_rnea(m, ws, rq, rqd, rqdd, w, RTD_DYN_FRICTION, rtau);
        rtd_fd(m, ws, rq, rqd, rtau, w, RTD_DYN_FRICTION, rqdd2);
        for (int i = 0; i < n; i++) DYN_CHECK(&eF, rtd_to_double(rqdd2[i]), qdd[i]);
    }
    printf("  %s: %d links\n", what, n);
    dyn_report(&eM);
    dyn_report(&eL);
    dyn_report(&eF);
}

static void check_model(const rtd_model_t *m)
{
    int bad = 0;
    const rtd_err_t err = rtd_model_check(m, &bad);
    if (err != RTD_OK) fail_msg("%d-link table: %s at link %d", m->n, rtd_err_str(err), bad);
}

static void test_ws_64_link_tree(void **state)
{
    (void)state;
    rtd_model_t m;
    rtd_test_random_model(&m, links_big, N_BIG, 0);
    check_model(&m);
    /* exactly n links, from the heap, as a program that loads its model at run time has it */
    const size_t bytes = rtd_ws_bytes(N_BIG);
    void *mem = malloc(bytes);
    assert_non_null(mem);
    rtd_ws_t ws;
    assert_int_equal(rtd_ws_init(&ws, mem, bytes, N_BIG), RTD_OK);
    assert_int_equal(ws.cap, N_BIG);
    match_oracles(&m, &ws, "64-link random tree, malloc'd workspace of 64");
    free(mem);
}

static void test_ws_29_joint_chain(void **state)
{
    (void)state;
    rtd_model_t m;
    rtd_test_random_model(&m, links_chain, N_CHAIN, 1);
    check_model(&m);
    for (int i = 0; i < N_CHAIN; i++) assert_int_equal(m.links[i].parent, i - 1);
    RTD_WS_DEFINE(ws, N_CHAIN);
    assert_int_equal(ws.cap, N_CHAIN);
    match_oracles(&m, &ws, "29-joint chain, RTD_WS_DEFINE(ws, 29)");
    /* and a malloc'd one of exactly 29 (the sanitizer build sees any access past it) */
    const size_t bytes = rtd_ws_bytes(N_CHAIN);
    void *mem = malloc(bytes);
    assert_non_null(mem);
    rtd_ws_t ws2;
    assert_int_equal(rtd_ws_init(&ws2, mem, bytes, N_CHAIN), RTD_OK);
    match_oracles(&m, &ws2, "29-joint chain, malloc'd workspace of 29");
    free(mem);
}

#endif /* !RTD_SCALAR_Q16 */

static void test_ws_init_refuses(void **state)
{
    (void)state;
    const int n = 7;
    const size_t need = rtd_ws_bytes(n);
    assert_true(need > 0);
    assert_int_equal(rtd_ws_bytes(0), 0);
    assert_int_equal(rtd_ws_bytes(-1), 0);
    assert_int_equal(rtd_ws_bytes(RTD_MODEL_MAX_N + 1), 0);
    assert_true(rtd_ws_bytes(RTD_MODEL_MAX_N) > 0);
    assert_int_equal(need, sizeof(RTD_WS_STORAGE(7)));
    assert_int_equal(need, (size_t)n * (53 + (size_t)n) * sizeof(rtd_real_t));

    unsigned char *mem = malloc(need + RTD_WS_ALIGN);
    assert_non_null(mem);
    rtd_ws_t ws, untouched;
    memset(&ws, 0xA5, sizeof ws);
    untouched = ws;
    /* too small by one byte: refused, ws untouched */
    assert_int_equal(rtd_ws_init(&ws, mem, need - 1, n), RTD_E_TOO_MANY_LINKS);
    assert_memory_equal(&ws, &untouched, sizeof ws);
    assert_int_equal(rtd_ws_init(&ws, mem, 0, n), RTD_E_TOO_MANY_LINKS);
    /* bad arguments */
    assert_int_equal(rtd_ws_init(NULL, mem, need, n), RTD_E_ARG);
    assert_int_equal(rtd_ws_init(&ws, NULL, need, n), RTD_E_ARG);
    assert_int_equal(rtd_ws_init(&ws, mem, need, 0), RTD_E_ARG);
    assert_int_equal(rtd_ws_init(&ws, mem, need, RTD_MODEL_MAX_N + 1), RTD_E_ARG);
    assert_memory_equal(&ws, &untouched, sizeof ws);
    /* misaligned memory: aligned up, so the exact size no longer fits; ALIGN - 1 spare bytes do */
    if (RTD_WS_ALIGN > 1) {
        assert_int_equal(rtd_ws_init(&ws, mem + 1, need, n), RTD_E_TOO_MANY_LINKS);
        assert_int_equal(rtd_ws_init(&ws, mem + 1, need + RTD_WS_ALIGN - 1, n), RTD_OK);
        assert_int_equal((uintptr_t)ws.W % RTD_WS_ALIGN, 0);
        assert_true((unsigned char *)(ws.sin_q + n) <= mem + 1 + need + RTD_WS_ALIGN - 1);
    }
    /* exact: every array inside the block, in order, none overlapping */
    assert_int_equal(rtd_ws_init(&ws, mem, need, n), RTD_OK);
    assert_int_equal(ws.cap, n);
    assert_ptr_equal(ws.W, mem);
    assert_ptr_equal((unsigned char *)(ws.sin_q + n), mem + need);
    assert_true((void *)(ws.W + n) <= (void *)ws.p && (void *)(ws.p + n) <= (void *)ws.omega);
    assert_true((void *)(ws.n + n) <= (void *)ws.mc && (void *)(ws.Ic + n) <= (void *)ws.X0);
    assert_true((void *)(ws.X0 + n) <= (void *)ws.M);
    assert_true((void *)(ws.M + n * n) <= (void *)ws.tmp && (void *)(ws.tmp + n) <= (void *)ws.aux);
    assert_true((void *)(ws.aux + n) <= (void *)ws.cos_q && (void *)(ws.cos_q + n) <= (void *)ws.sin_q);
    free(mem);
}

RTD_WS_DEFINE(file_ws, 6); /* at file scope */

static void test_ws_define_capacity(void **state)
{
    (void)state;
    RTD_WS_DEFINE(ws, 6);
    assert_int_equal(ws.cap, 6);
    assert_int_equal(file_ws.cap, 6);
    assert_int_equal(sizeof ws_storage, rtd_ws_bytes(6));
    assert_ptr_equal(ws.W, ws_storage.W);
    assert_ptr_equal(ws.Ic, ws_storage.Ic);
    assert_ptr_equal(ws.M, ws_storage.M);
    assert_ptr_equal(ws.aux, ws_storage.aux);
    /* fits arm5 (5 links), ur5-sized models (6), not 7 */
    assert_true(rtd_ws_fits(&ws, &rtd_model_arm5));
    rtd_model_t m7 = rtd_model_arm5;
    m7.n = 6;
    assert_true(rtd_ws_fits(&ws, &m7));
    m7.n = 7;
    assert_false(rtd_ws_fits(&ws, &m7));
    assert_false(rtd_ws_fits(NULL, &m7));
    /* RTD_WS_BIND: storage as a member of a larger state */
    struct {
        int other;
        RTD_WS_STORAGE(3) mem;
    } st;
    rtd_ws_t w3;
    RTD_WS_BIND(&w3, &st.mem, 3);
    assert_int_equal(w3.cap, 3);
    assert_ptr_equal(w3.X0, st.mem.X0);
    /* and it computes: arm5's gravity torques with the 6-link static workspace, twice the same */
    const rtd_real_t q[5] = { 0 };
    rtd_real_t g1[5], g2[5];
    rtd_gravity(&rtd_model_arm5, &ws, q, g1);
    rtd_gravity(&rtd_model_arm5, &file_ws, q, g2);
    assert_memory_equal(g1, g2, sizeof g1);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ws_init_refuses),
        cmocka_unit_test(test_ws_define_capacity),
#if !defined(RTD_SCALAR_Q16)
        cmocka_unit_test(test_ws_29_joint_chain),
        cmocka_unit_test(test_ws_64_link_tree),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
