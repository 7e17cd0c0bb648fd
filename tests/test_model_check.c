/*
 * rtd_model_check: every error code it can return, each asserted with the offending link index.
 * Each case copies a shipped table into writable storage and breaks one field.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/inertia.h"
#include "rtd/models.h"
#include "oracle.h"
#include "rtd_test.h"

#define OLD_MAX 16 /* the fixed link count before workspaces were sized per model */

typedef struct {
    rtd_model_t m;
    rtd_link_t links[OLD_MAX + 1];
} table_t;

static void copy_model(table_t *t, const rtd_model_t *src)
{
    memset(t, 0, sizeof *t);
    t->m = *src;
    memcpy(t->links, src->links, sizeof(rtd_link_t) * src->n);
    t->m.links = t->links;
}

/* A fresh writable copy of arm5 (not returned by value: m.links points into the copy). */
#define ARM5(t) copy_model(&(t), &rtd_model_arm5)

static rtd_real_t R(double x) { return rtd_from_double(x); }

/* The first warning of a table that passes the check (rtd_model_next_warning from the start). */
#define assert_warning(t, code, link)                                                               \
    do {                                                                                            \
        assert_check(t, RTD_OK, -1);                                                                \
        int at_ = -1;                                                                               \
        const rtd_err_t w_ = rtd_model_next_warning(&(t).m, &at_);                                  \
        if (w_ != (code) || at_ != (link))                                                          \
            fail_msg("%s:%d: warning %d (%s) at link %d, expected %d (%s) at link %d", __FILE__,     \
                     __LINE__, w_, rtd_err_str(w_), at_, (code), rtd_err_str(code), (link));        \
    } while (0)

/* A table edited in place gets its derived constants refreshed, as any editor of a table must
 * (rtd_link_derive); assert_check_raw checks the table exactly as it stands. */
static void refresh(table_t *t)
{
    for (int i = 0; i < t->m.n && i <= OLD_MAX; i++) {
        rtd_link_derive(&t->links[i]);
    }
}

#define assert_check(t, code, link)                                                                 \
    do {                                                                                            \
        refresh(&(t));                                                                              \
        assert_check_raw(t, code, link);                                                            \
    } while (0)

#define assert_check_raw(t, code, link)                                                             \
    do {                                                                                            \
        int bad_ = 1234;                                                                            \
        const rtd_err_t e_ = rtd_model_check(&(t).m, &bad_);                                        \
        if (e_ != (code) || bad_ != (link))                                                         \
            fail_msg("%s:%d: got %d (%s) at link %d, expected %d (%s) at link %d", __FILE__, __LINE__, \
                     e_, rtd_err_str(e_), bad_, (code), rtd_err_str(code), (link));                 \
    } while (0)

static void test_model_check_shipped_models_pass(void **state)
{
    (void)state;
    const rtd_model_t *models[] = { &rtd_model_arm5, &rtd_model_lecture_2link };
    for (unsigned k = 0; k < 2; k++) {
        int bad = 99;
        assert_int_equal(rtd_model_check(models[k], &bad), RTD_OK);
        assert_int_equal(bad, -1);
        assert_int_equal(rtd_model_check(models[k], NULL), RTD_OK); /* bad_link is optional */
    }
    /* A writable copy passes too: the breakage below is the only change in each case. */
    table_t t;
    ARM5(t);
    assert_check(t, RTD_OK, -1);
}

static void test_model_check_null_arguments(void **state)
{
    (void)state;
    int bad = 99;
    assert_int_equal(rtd_model_check(NULL, &bad), RTD_E_ARG);
    assert_int_equal(bad, -1);
    table_t t;
    ARM5(t);
    t.m.links = NULL;
    assert_check(t, RTD_E_ARG, -1);
}

static void test_model_check_link_count(void **state)
{
    (void)state;
    table_t t;
    ARM5(t);
    t.m.n = 0;
    assert_check(t, RTD_E_TOO_MANY_LINKS, -1);
    /* Tables past the old fixed size are accepted; RTD_MODEL_MAX_N + 1 is not. */
    for (int i = t.m.n = 5; i < OLD_MAX + 1; i++) {
        t.links[i] = rtd_model_arm5.links[4];
        t.links[i].parent = (int16_t)(i - 1);
    }
    t.m.n = OLD_MAX;
    assert_check(t, RTD_OK, -1);
    t.m.n = OLD_MAX + 1;
    assert_check(t, RTD_OK, -1);
    t.m.n = RTD_MODEL_MAX_N + 1; /* refused before a link is read */
    assert_check(t, RTD_E_TOO_MANY_LINKS, -1);
}

static void test_model_check_parent_order(void **state)
{
    (void)state;
    const int16_t bad_parents[][2] = { { 0, 0 }, { 2, 2 }, { 2, 3 }, { 4, 4 }, { 1, -2 }, { 3, 100 } };
    for (unsigned k = 0; k < sizeof bad_parents / sizeof bad_parents[0]; k++) {
        table_t t;
    ARM5(t);
        const int i = bad_parents[k][0];
        t.links[i].parent = bad_parents[k][1];
        assert_check(t, RTD_E_PARENT, i);
    }
    /* A second root is a tree too (parent -1 on a later link). */
    table_t t;
    ARM5(t);
    t.links[4].parent = -1;
    assert_check(t, RTD_OK, -1);
}

static void test_model_check_joint_type(void **state)
{
    (void)state;
    table_t t;
    ARM5(t);
    t.links[3].type = 2;
    assert_check(t, RTD_E_JOINT_TYPE, 3);
    ARM5(t);
    t.links[0].type = 255;
    assert_check(t, RTD_E_JOINT_TYPE, 0);
}

/* Every real field of a link and of the model, in turn NaN, +inf and -inf. */
static void test_model_check_not_finite(void **state)
{
    (void)state;
    const double bad_values[] = { NAN, INFINITY, -INFINITY };
    for (unsigned v = 0; v < 3; v++) {
        const rtd_real_t x = R(bad_values[v]);
        for (int field = 0;; field++) {
            table_t t;
    ARM5(t);
            const int i = 2;
            rtd_link_t *L = &t.links[i];
            int link = i;
            switch (field) {
            case 0: L->mass = x; break;
            case 1: L->inertia.xx = x; break;
            case 2: L->inertia.yy = x; break;
            case 3: L->inertia.zz = x; break;
            case 4: L->inertia.xy = x; break;
            case 5: L->inertia.xz = x; break;
            case 6: L->inertia.yz = x; break;
            case 7: L->armature = x; break;
            case 8: L->damping = x; break;
            case 9: L->coulomb = x; break;
            case 10: L->qd_max = x; break;
            case 11: L->tau_max = x; break;
            case 12: L->E.m[1][2] = x; break;
            case 13: L->p.y = x; break;
            case 14: L->com.z = x; break;
            case 15: L->q_min = x; break;
            case 16: L->q_soft_min = x; break;
            case 17: L->q_soft_max = x; break;
            case 18: L->q_max = x; break;
            case 19: t.m.gravity.z = x; link = -1; break;
            case 20: t.m.coulomb_v = x; link = -1; break;
            case 21: t.m.tool_R.m[2][0] = x; link = -1; break;
            case 22: t.m.tool_p.x = x; link = -1; break;
            default: goto next_value;
            }
            int bad = 1234;
            const rtd_err_t e = rtd_model_check(&t.m, &bad);
            if (e != RTD_E_NOT_FINITE || bad != link)
                fail_msg("field %d = %g: got %d (%s) at link %d, expected RTD_E_NOT_FINITE at link %d", field,
                         bad_values[v], e, rtd_err_str(e), bad, link);
        }
    next_value:;
    }
    /* A continuous joint's position limits are not used, so they may be infinite. */
    table_t t;
    ARM5(t);
    t.links[0].flags = RTD_LINK_CONTINUOUS;
    t.links[0].q_min = R(-INFINITY);
    t.links[0].q_max = R(INFINITY);
    assert_check(t, RTD_OK, -1);
}

static void test_model_check_negative_mass(void **state)
{
    (void)state;
    table_t t;
    ARM5(t);
    t.links[1].mass = R(-1e-3);
    assert_check(t, RTD_E_MASS, 1);
    ARM5(t);
    t.links[4].mass = R(0); /* zero mass is allowed (inertia and children still carry it) */
    assert_check(t, RTD_OK, -1);
}

static void set_inertia(table_t *t, int i, double xx, double yy, double zz, double xy, double xz, double yz)
{
    rtd_sym3_t *I = &t->links[i].inertia;
    I->xx = R(xx);
    I->yy = R(yy);
    I->zz = R(zz);
    I->xy = R(xy);
    I->xz = R(xz);
    I->yz = R(yz);
}

static void test_model_check_inertia_not_psd(void **state)
{
    (void)state;
    table_t t;
    ARM5(t);
    set_inertia(&t, 3, -0.01, 0.01, 0.01, 0, 0, 0); /* a negative diagonal */
    assert_warning(t, RTD_E_INERTIA, 3);
    /* Diagonal, leading minors (0, 0, 0) and determinant all >= 0, yet not PSD: the (y, z)
     * principal minor is 0.01^2 - 0.015^2 < 0. A leading-minors test would pass it. */
    ARM5(t);
    set_inertia(&t, 1, 0, 0.01, 0.01, 0, 0, 0.015);
    assert_warning(t, RTD_E_INERTIA, 1);
    /* All 2x2 minors positive, determinant negative: eigenvalues 1 + 2a < 0 with a = -0.6. */
    ARM5(t);
    set_inertia(&t, 2, 0.01, 0.01, 0.01, -0.006, -0.006, -0.006);
    assert_warning(t, RTD_E_INERTIA, 2);
    /* One 2x2 minor negative with positive diagonal. */
    ARM5(t);
    set_inertia(&t, 0, 0.01, 0.02, 0.025, 0.015, 0, 0);
    assert_warning(t, RTD_E_INERTIA, 0);
    /* Semi-definite but singular is allowed: a thin rod along z (no inertia about its axis). */
    ARM5(t);
    set_inertia(&t, 4, 0.01, 0.01, 0, 0, 0, 0);
    assert_check(t, RTD_OK, -1);
}

static void test_model_check_triangle_inequality(void **state)
{
    (void)state;
    /* diag(1, 1, 3) * 0.01 is positive definite, but 3 > 1 + 1: no mass distribution has it. */
    table_t t;
    ARM5(t);
    /* It is a warning, not an error: the algorithms do not mind, and Pinocchio accepts it. */
    set_inertia(&t, 3, 0.01, 0.01, 0.03, 0, 0, 0);
    assert_check(t, RTD_OK, -1);
    int link = -1;
    assert_int_equal(rtd_model_next_warning(&t.m, &link), RTD_E_TRIANGLE);
    assert_int_equal(link, 3);
    assert_int_equal(rtd_model_next_warning(&t.m, &link), RTD_OK);
    assert_int_equal(link, -1);
    /* The same principal moments in rotated axes (full tensor): still found, and two links are
     * found one after the other. */
    const rtd_mat3_t *Rot = &rtd_model_arm5.links[3].E;
    rtd_sym3_t D = { R(0.01), R(0.01), R(0.03), R(0), R(0), R(0) };
    t.links[2].inertia = rtd_inertia_rotate(Rot, &D);
    link = -1;
    assert_int_equal(rtd_model_next_warning(&t.m, &link), RTD_E_TRIANGLE);
    assert_int_equal(link, 2);
    assert_int_equal(rtd_model_next_warning(&t.m, &link), RTD_E_TRIANGLE);
    assert_int_equal(link, 3);
    assert_int_equal(rtd_model_next_warning(&t.m, &link), RTD_OK);
    /* The equality case (a thin plate: zz = xx + yy) is physical: no warning. */
    ARM5(t);
    set_inertia(&t, 3, 0.01, 0.02, 0.03, 0, 0, 0);
    link = -1;
    assert_int_equal(rtd_model_next_warning(&t.m, &link), RTD_OK);
    /* arm5 itself has none. */
    link = -1;
    assert_int_equal(rtd_model_next_warning(&rtd_model_arm5, &link), RTD_OK);
}

static void test_model_check_limits(void **state)
{
    (void)state;
    struct { int field; double value; } cases[] = {
        { 0, 2.1 },   /* q_min above q_max (wrist: -2.5 .. 2.5) */
        { 0, -2.3 },  /* q_min above q_soft_min (-2.375) */
        { 1, 2.4 },   /* q_soft_min above q_soft_max */
        { 2, 2.45 },  /* fine on its own: soft max below hard max */
        { 2, 2.6 },   /* q_soft_max above q_max */
        { 3, -2.6 },  /* q_max below q_min */
        { 3, 2.3 },   /* q_max below q_soft_max */
        { 4, 0 },     /* qd_max zero: unknown, accepted */
        { 4, -1 },    /* qd_max negative */
        { 5, 0 },     /* tau_max zero: unknown, accepted */
        { 5, -5 },    /* tau_max negative */
    };
    for (unsigned k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        table_t t;
    ARM5(t);
        rtd_link_t *L = &t.links[3];
        rtd_real_t *f[] = { &L->q_min, &L->q_soft_min, &L->q_soft_max, &L->q_max, &L->qd_max, &L->tau_max };
        *f[cases[k].field] = R(cases[k].value);
        const rtd_err_t want = (cases[k].field == 2 && cases[k].value < 2.5) || (cases[k].field >= 4 && cases[k].value == 0)
                                   ? RTD_OK : RTD_E_LIMITS;
        int bad = 1234;
        const rtd_err_t e = rtd_model_check(&t.m, &bad);
        if (e != want || bad != (want == RTD_OK ? -1 : 3))
            fail_msg("case %u: got %d (%s) at link %d", k, e, rtd_err_str(e), bad);
    }
    /* A continuous joint ignores its position limits, but not its velocity and torque bounds. */
    table_t t;
    ARM5(t);
    t.links[0].flags = RTD_LINK_CONTINUOUS;
    t.links[0].q_min = R(1);
    t.links[0].q_max = R(-1);
    assert_check(t, RTD_OK, -1);
    t.links[0].tau_max = R(-1);
    assert_check(t, RTD_E_LIMITS, 0);
    /* Unknown position limits are not checked either (a controller must be given them). */
    ARM5(t);
    t.links[1].flags = RTD_LINK_POS_UNKNOWN;
    t.links[1].q_min = t.links[1].q_soft_min = t.links[1].q_soft_max = t.links[1].q_max = R(0);
    assert_check(t, RTD_OK, -1);
    t.links[1].flags = 0;
    t.links[1].q_min = R(0.5);
    assert_check(t, RTD_E_LIMITS, 1);
}

static rtd_mat3_t rot_x(double a)
{
    const rtd_mat3_t Rx = RTD_MAT3(1, 0, 0, 0, cos(a), -sin(a), 0, sin(a), cos(a));
    return Rx;
}

static void test_model_check_rotation(void **state)
{
    (void)state;
    /* A mirror: orthonormal, determinant -1. */
    table_t t;
    ARM5(t);
    for (int c = 0; c < 3; c++) t.links[3].E.m[c][0] = rtd_neg(t.links[3].E.m[c][0]);
    assert_check(t, RTD_E_ROTATION, 3);
    /* Scaled by 1.01: right handed, not orthonormal. */
    ARM5(t);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) t.links[2].E.m[r][c] = R(1.01 * rtd_to_double(t.links[2].E.m[r][c]));
    assert_check(t, RTD_E_ROTATION, 2);
    /* Sheared: one off-diagonal entry changed by 1e-3. */
    ARM5(t);
    t.links[1].E = rot_x(0.3);
    t.links[1].E.m[1][2] = R(rtd_to_double(t.links[1].E.m[1][2]) + 1e-3);
    assert_check(t, RTD_E_ROTATION, 1);
    /* Zero matrix. */
    ARM5(t);
    memset(&t.links[0].E, 0, sizeof t.links[0].E);
    assert_check(t, RTD_E_ROTATION, 0);
    /* A rotation printed with ~10 digits passes (the check's tolerance is scaled, not exact). */
    ARM5(t);
    t.links[4].E = rot_x(0.7);
    t.links[4].E.m[1][1] = R(rtd_to_double(t.links[4].E.m[1][1]) + 3e-11);
    assert_check(t, RTD_OK, -1);
    /* The tool rotation is checked too (model-wide, link -1). */
    ARM5(t);
    for (int c = 0; c < 3; c++) t.m.tool_R.m[c][2] = rtd_neg(t.m.tool_R.m[c][2]);
    assert_check(t, RTD_E_ROTATION, -1);
    ARM5(t);
    t.m.tool_R.m[0][0] = R(2);
    assert_check(t, RTD_E_ROTATION, -1);
}

static void test_model_check_tool_link(void **state)
{
    (void)state;
    const int16_t bad_tools[] = { 5, 100, -2 };
    for (unsigned k = 0; k < 3; k++) {
        table_t t;
    ARM5(t);
        t.m.tool_link = bad_tools[k];
        assert_check(t, RTD_E_TOOL, -1);
    }
    table_t t;
    ARM5(t);
    t.m.tool_link = 4; /* the last link is fine */
    assert_check(t, RTD_OK, -1);
    t.m.tool_link = -1; /* no tool */
    assert_check(t, RTD_OK, -1);
}

static void test_model_check_friction(void **state)
{
    (void)state;
    for (int field = 0; field < 3; field++) {
        table_t t;
    ARM5(t);
        rtd_link_t *L = &t.links[field + 1];
        rtd_real_t *f[] = { &L->armature, &L->damping, &L->coulomb };
        *f[field] = R(-1e-6);
        assert_check(t, RTD_E_FRICTION, field + 1);
    }
    table_t t;
    ARM5(t);
    t.m.coulomb_v = R(0);
    assert_check(t, RTD_E_FRICTION, -1);
    t.m.coulomb_v = R(-0.01);
    assert_check(t, RTD_E_FRICTION, -1);
    /* Zero friction and armature are fine. */
    ARM5(t);
    t.links[0].armature = t.links[0].damping = t.links[0].coulomb = R(0);
    assert_check(t, RTD_OK, -1);
}

static void make_massless(table_t *t, int i)
{
    t->links[i].mass = R(0);
    t->links[i].armature = R(0);
    set_inertia(t, i, 0, 0, 0, 0, 0, 0);
}

static void test_model_check_massless_subtree(void **state)
{
    (void)state;
    /* A massless leaf (the wrist, link 3, a child of the slide). */
    table_t t;
    ARM5(t);
    make_massless(&t, 3);
    assert_check(t, RTD_E_MASSLESS, 3);
    /* The slide and the wrist both massless: the whole subtree of link 2 carries nothing; the
     * check reports the outermost link first. */
    make_massless(&t, 2);
    assert_check(t, RTD_E_MASSLESS, 3);
    /* A massless link that carries a massive child is fine. */
    ARM5(t);
    make_massless(&t, 2);
    assert_check(t, RTD_OK, -1);
    ARM5(t);
    make_massless(&t, 0);
    make_massless(&t, 1);
    assert_check(t, RTD_OK, -1);
    /* Armature alone is enough to keep M regular. */
    ARM5(t);
    make_massless(&t, 4);
    assert_check(t, RTD_E_MASSLESS, 4);
    t.links[4].armature = R(1e-4);
    assert_check(t, RTD_OK, -1);
    /* The 2-link arm with a massless outer link. */
    table_t u;
    copy_model(&u, &rtd_model_lecture_2link);
    make_massless(&u, 1);
    assert_check(u, RTD_E_MASSLESS, 1);
}

/* Smallest Cholesky pivot of rtd_crba's M, relative to its largest diagonal entry, over a few
 * random configurations (the smallest seen). */
static double relative_min_pivot(const rtd_model_t *m)
{
    for (int i = 0; i < m->n; i++) {
        rtd_link_derive((rtd_link_t *)&m->links[i]); /* the tests' own writable tables */
    }
    RTD_WS_DEFINE(ws, 16);
    double worst = INFINITY;
    for (int k = 0; k < 20; k++) {
        rtd_real_t q[OLD_MAX], M[OLD_MAX * OLD_MAX];
        double Md[OLD_MAX * OLD_MAX], dmax = 0;
        for (int i = 0; i < m->n; i++) q[i] = rtd_from_double(rtd_test_uniform(-1, 1) * (i == 2 ? 0.1 : 2));
        rtd_crba(m, &ws, q, M);
        for (int e = 0; e < m->n * m->n; e++) Md[e] = rtd_to_double(M[e]);
        for (int i = 0; i < m->n; i++) dmax = fmax(dmax, Md[i * m->n + i]);
        worst = fmin(worst, orc_cholesky(m->n, Md, NULL) / dmax);
    }
    return worst;
}

/*
 * Tables whose every subtree carries something, yet one joint moves nothing: M is singular
 * (rtd_fd would divide by zero), so the check must reject them. Each case is shown singular
 * first, then rejected, then repaired by the smallest change and accepted with M regular.
 */
static void test_model_check_joint_that_moves_nothing(void **state)
{
    (void)state;
    const double singular = TOL(1e-12, 1e-5), regular = 1e-6;
    /* 1. A revolute leaf whose point mass sits on its own axis: the aux link, mass 0.6 kg at
     *    (0, 0, 0.1) in its frame, no inertia, no armature. */
    table_t t;
    ARM5(t);
    set_inertia(&t, 4, 0, 0, 0, 0, 0, 0);
    t.links[4].com = rtd_v3(R(0), R(0), R(0.1));
    t.links[4].armature = R(0);
    assert_true(relative_min_pivot(&t.m) <= singular);
    assert_check(t, RTD_E_MASSLESS, 4);
    set_inertia(&t, 4, 1e-4, 1e-4, 0, 0, 0, 0); /* a rod along the axis: still nothing about z */
    assert_check(t, RTD_E_MASSLESS, 4);
    t.links[4].com.x = R(0.01); /* off the axis by 1 cm */
    assert_check(t, RTD_OK, -1);
    assert_true(relative_min_pivot(&t.m) > regular);
    t.links[4].com.x = R(0);
    set_inertia(&t, 4, 1e-4, 1e-4, 1e-4, 0, 0, 0); /* or some inertia about the axis */
    assert_check(t, RTD_OK, -1);
    assert_true(relative_min_pivot(&t.m) > regular);

    /* 2. A prismatic leaf with inertia but no mass: the slide as the last of three links. */
    ARM5(t);
    t.m.n = 3;
    t.m.tool_link = 2;
    t.links[2].mass = R(0);
    t.links[2].armature = R(0);
    assert_true(relative_min_pivot(&t.m) <= singular);
    assert_check(t, RTD_E_MASSLESS, 2);
    t.links[2].armature = R(0.5); /* the drive's reflected mass is enough */
    assert_check(t, RTD_OK, -1);
    assert_true(relative_min_pivot(&t.m) > regular);

    /* 3. A massless slide whose only child (the wrist) has nothing but its own armature:
     *    the armature turns with the wrist joint only, the slide moves nothing. */
    ARM5(t);
    make_massless(&t, 2);
    make_massless(&t, 3);
    t.links[3].armature = R(0.005);
    assert_true(relative_min_pivot(&t.m) <= singular);
    assert_check(t, RTD_E_MASSLESS, 2);
    t.links[3].mass = R(0.1); /* the slide now moves the wrist's mass */
    assert_check(t, RTD_OK, -1);
    assert_true(relative_min_pivot(&t.m) > regular);
}

/* The first error in link order is the one reported. */
/* Derived constants that disagree with the data they come from are refused, naming the link;
 * rtd_link_derive makes them agree again. */
static void test_model_check_derived_constants(void **state)
{
    (void)state;
    table_t t;
    ARM5(t);
    assert_check_raw(t, RTD_OK, -1);
    t.links[2].mass = R(rtd_to_double(t.links[2].mass) * 1.5); /* h and J now stale */
    assert_check_raw(t, RTD_E_DERIVED, 2);
    rtd_link_derive(&t.links[2]);
    assert_check_raw(t, RTD_OK, -1);
    t.links[3].J.xy = R(rtd_to_double(t.links[3].J.xy) + 1e-3);
    assert_check_raw(t, RTD_E_DERIVED, 3);
    rtd_link_derive(&t.links[3]);
    /* a permutation code that is not E's, and one for an E that is no permutation */
    t.links[0].perm = RTD_PERM(1, 0, 0, 1, 2, 0);
    assert_check_raw(t, RTD_E_DERIVED, 0);
    t.links[0].perm = RTD_PERM_IDENTITY;
    t.links[1].perm = RTD_PERM_IDENTITY;
    assert_check_raw(t, RTD_E_DERIVED, 1);
    /* derive finds the code of a signed permutation, and none for a general rotation */
    rtd_link_derive(&t.links[1]);
    assert_int_equal(t.links[1].perm, 0);
    t.links[1].E = (rtd_mat3_t)RTD_MAT3(0, 0, 1, -1, 0, 0, 0, -1, 0);
    rtd_link_derive(&t.links[1]);
    assert_int_equal(t.links[1].perm, RTD_PERM(1, 1, 2, 1, 0, 0));
    assert_check_raw(t, RTD_OK, -1);
    /* a reflection is no rotation: no code */
    t.links[1].E = (rtd_mat3_t)RTD_MAT3(0, 0, 1, 1, 0, 0, 0, -1, 0);
    rtd_link_derive(&t.links[1]);
    assert_int_equal(t.links[1].perm, 0);
}

static void test_model_check_reports_first_bad_link(void **state)
{
    (void)state;
    table_t t;
    ARM5(t);
    t.links[3].mass = R(-1);
    t.links[1].type = 7;
    assert_check(t, RTD_E_JOINT_TYPE, 1);
}

static void test_model_check_error_strings(void **state)
{
    (void)state;
    for (int e = 0; e > RTD_E__COUNT_NEG; e--) {
        const char *s = rtd_err_str(e);
        assert_non_null(s);
        assert_true(strlen(s) > 0);
        assert_string_not_equal(s, rtd_err_str(RTD_E__COUNT_NEG));
        for (int f = 0; f > e; f--) assert_string_not_equal(s, rtd_err_str(f));
    }
    assert_string_equal(rtd_err_str(1), rtd_err_str(-1000)); /* unknown codes share one text */
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_check_shipped_models_pass),
        cmocka_unit_test(test_model_check_null_arguments),
        cmocka_unit_test(test_model_check_link_count),
        cmocka_unit_test(test_model_check_parent_order),
        cmocka_unit_test(test_model_check_joint_type),
        cmocka_unit_test(test_model_check_not_finite),
        cmocka_unit_test(test_model_check_negative_mass),
        cmocka_unit_test(test_model_check_inertia_not_psd),
        cmocka_unit_test(test_model_check_triangle_inequality),
        cmocka_unit_test(test_model_check_limits),
        cmocka_unit_test(test_model_check_rotation),
        cmocka_unit_test(test_model_check_tool_link),
        cmocka_unit_test(test_model_check_friction),
        cmocka_unit_test(test_model_check_massless_subtree),
        cmocka_unit_test(test_model_check_joint_that_moves_nothing),
        cmocka_unit_test(test_model_check_derived_constants),
        cmocka_unit_test(test_model_check_reports_first_bad_link),
        cmocka_unit_test(test_model_check_error_strings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
