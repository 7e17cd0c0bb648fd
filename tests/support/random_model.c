/* Random link tables for the oracle tests (random_model.h). */
#include <math.h>
#include <string.h>

#include "random_model.h"
#include "rtd/inertia.h"
#include "rtd_test.h"

static rtd_real_t R(double x) { return rtd_from_double(x); }

void rtd_test_random_rotation(double Rm[3][3])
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
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) Rm[r][c] = M[r][c];
}

static rtd_mat3_t random_rotation(void)
{
    double M[3][3];
    rtd_test_random_rotation(M);
    rtd_mat3_t Rm;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) Rm.m[r][c] = R(M[r][c]);
    return Rm;
}

static rtd_vec3_t random_vec(double a)
{
    return rtd_v3(R(rtd_test_uniform(-a, a)), R(rtd_test_uniform(-a, a)), R(rtd_test_uniform(-a, a)));
}

/* A random proper signed permutation (most real joint frames are one: rtd/model.h, perm). */
static rtd_mat3_t random_signed_permutation(void)
{
    static const int perms[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 2, 1, 0 } };
    const int *const r = perms[(int)rtd_test_uniform(0, 6) % 6];
    rtd_mat3_t E;
    memset(&E, 0, sizeof E);
    for (int k = 0; k < 3; k++) {
        E.m[r[k]][k] = R(rtd_test_uniform(0, 1) < 0.5 ? -1.0 : 1.0);
    }
    /* det = +1: flip the last column if needed */
    const rtd_real_t det = rtd_v3_dot(rtd_m3_col(&E, 0), rtd_v3_cross(rtd_m3_col(&E, 1), rtd_m3_col(&E, 2)));
    if (rtd_lt(det, rtd_zero())) {
        E.m[r[2]][2] = rtd_neg(E.m[r[2]][2]);
    }
    return E;
}

void rtd_test_random_model(rtd_model_t *m, rtd_link_t *links, const int n, const int shape)
{
    memset(m, 0, sizeof *m);
    memset(links, 0, sizeof *links * (size_t)n);
    for (int i = 0; i < n; i++) {
        rtd_link_t *L = &links[i];
        L->name = "random";
        switch (shape) {
        case 1: L->parent = (int16_t)(i - 1); break;
        case 2: L->parent = (int16_t)(i == 0 ? -1 : 0); break;
        case 3: L->parent = (int16_t)(i < 3 ? -1 : (int)rtd_test_uniform(-1, i)); break;
        default: L->parent = (int16_t)(i == 0 ? -1 : (int)rtd_test_uniform(0, i)); break;
        }
        if (L->parent >= i) L->parent = (int16_t)(i - 1);
        L->type = rtd_test_uniform(0, 1) < 0.3 ? RTD_JOINT_PRISMATIC : RTD_JOINT_REVOLUTE;
        L->E = rtd_test_uniform(0, 1) < 0.5 ? random_rotation() : random_signed_permutation();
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
        rtd_link_derive(L);
    }
    m->name = "random";
    m->n = (uint16_t)n;
    m->links = links;
    const rtd_vec3_t g = random_vec(1);
    const double gn = sqrt(rtd_to_double(rtd_v3_dot(g, g)));
    m->gravity = rtd_v3_scale(g, R(9.81 / gn));
    m->coulomb_v = R(rtd_test_uniform(0.005, 0.1));
    m->tool_link = (int16_t)(rtd_test_uniform(0, 1) < 0.2 ? -1 : (int)rtd_test_uniform(0, n));
    if (m->tool_link >= n) m->tool_link = (int16_t)(n - 1);
    m->tool_R = random_rotation();
    m->tool_p = random_vec(0.1);
}

