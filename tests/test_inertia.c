/*
 * The inertia helpers against the lecture's printed formulas and the textbook ones:
 * the cuboid about its corner (with the products of inertia m/4 wl, m/4 hw, m/4 hl, which a
 * rtd_sym3_t stores negated: it holds the matrix entries) and about its centre, Steiner's
 * theorem both ways, rotation of a tensor, solid cylinder, sphere and point mass.
 */
#include <math.h>
#include <stdio.h>

#include "dyn_test.h"
#include "random_model.h"
#include "rtd/inertia.h"

#define N_CASES 2000

static rtd_real_t R(double x) { return rtd_from_double(x); }
static double D(rtd_real_t x) { return rtd_to_double(x); }

/* I as a full 3x3 matrix of doubles. */
static void full(const rtd_sym3_t *I, double A[3][3])
{
    A[0][0] = D(I->xx), A[1][1] = D(I->yy), A[2][2] = D(I->zz);
    A[0][1] = A[1][0] = D(I->xy);
    A[0][2] = A[2][0] = D(I->xz);
    A[1][2] = A[2][1] = D(I->yz);
}

static void check_tensor(dyn_err_t *e, const rtd_sym3_t *I, const double ref[3][3])
{
    double A[3][3];
    full(I, A);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) DYN_CHECK(e, A[r][c], ref[r][c]);
}

static void test_inertia_cuboid_about_centre_and_corner(void **state)
{
    (void)state;
    dyn_err_t ec = { "cuboid about its centre vs m/12 (l^2 + h^2) ...", TOL(1e-14, 1e-6), 0 };
    dyn_err_t ea = { "cuboid about its corner vs m/3 (l^2+h^2), -m/4 wl ...", TOL(1e-14, 1e-6), 0 };
    for (int k = 0; k < N_CASES; k++) {
        const double m = dyn_exact(rtd_test_uniform(0.1, 10)), w = dyn_exact(rtd_test_uniform(0.01, 1)),
                     l = dyn_exact(rtd_test_uniform(0.01, 1)), h = dyn_exact(rtd_test_uniform(0.01, 1));
        const rtd_sym3_t C = rtd_inertia_cuboid(R(m), R(w), R(l), R(h));
        const double C_ref[3][3] = { { m / 12 * (h * h + l * l), 0, 0 },
                                     { 0, m / 12 * (w * w + h * h), 0 },
                                     { 0, 0, m / 12 * (l * l + w * w) } };
        check_tensor(&ec, &C, C_ref);
        const rtd_sym3_t A = rtd_inertia_cuboid_corner(R(m), R(w), R(l), R(h));
        const double A_ref[3][3] = { { m / 3 * (l * l + h * h), -m / 4 * w * l, -m / 4 * h * w },
                                     { -m / 4 * w * l, m / 3 * (w * w + h * h), -m / 4 * h * l },
                                     { -m / 4 * h * w, -m / 4 * h * l, m / 3 * (l * l + w * w) } };
        check_tensor(&ea, &A, A_ref);
        /* The sign convention spelled out: the stored off-diagonal is minus the product
         * i_xy = integral of x y dm = m/4 w l > 0 for a body in the positive octant. */
        assert_true(D(A.xy) < 0 && D(A.xz) < 0 && D(A.yz) < 0);
    }
    /* The lecture's numbers for one cuboid: m = 12, w = 1, l = 2, h = 3. */
    const rtd_sym3_t A = rtd_inertia_cuboid_corner(R(12), R(1), R(2), R(3));
    assert_near(D(A.xx), 52, TOL(1e-13, 2e-5));
    assert_near(D(A.yy), 40, TOL(1e-13, 2e-5));
    assert_near(D(A.zz), 20, TOL(1e-13, 2e-5));
    assert_near(D(A.xy), -6, TOL(1e-13, 2e-5));
    assert_near(D(A.xz), -9, TOL(1e-13, 2e-5));
    assert_near(D(A.yz), -18, TOL(1e-13, 2e-5));
    dyn_report(&ec);
    dyn_report(&ea);
}

/* A random symmetric positive definite tensor (not necessarily physical; Steiner does not care). */
static rtd_sym3_t random_tensor(void)
{
    rtd_sym3_t I;
    I.xx = R(rtd_test_uniform(0.1, 1));
    I.yy = R(rtd_test_uniform(0.1, 1));
    I.zz = R(rtd_test_uniform(0.1, 1));
    I.xy = R(rtd_test_uniform(-0.05, 0.05));
    I.xz = R(rtd_test_uniform(-0.05, 0.05));
    I.yz = R(rtd_test_uniform(-0.05, 0.05));
    return I;
}

static void test_inertia_steiner_both_ways(void **state)
{
    (void)state;
    dyn_err_t et = { "steiner_to vs C I + m (r'r E3 - r r')", TOL(1e-14, 2e-6), 0 };
    dyn_err_t eb = { "steiner_from(steiner_to(I)) vs I", TOL(1e-14, 2e-6), 0 };
    dyn_err_t ec = { "steiner_from(cuboid corner, m, centre) vs cuboid", TOL(1e-14, 2e-6), 0 };
    for (int k = 0; k < N_CASES; k++) {
        const rtd_sym3_t Ic = random_tensor();
        const double m = dyn_exact(rtd_test_uniform(0.1, 10));
        const double r[3] = { dyn_exact(rtd_test_uniform(-1, 1)), dyn_exact(rtd_test_uniform(-1, 1)),
                              dyn_exact(rtd_test_uniform(-1, 1)) };
        const rtd_vec3_t rv = rtd_v3(R(r[0]), R(r[1]), R(r[2]));
        const rtd_sym3_t Ia = rtd_inertia_steiner_to(&Ic, R(m), rv);
        double ref[3][3], C[3][3];
        full(&Ic, C);
        const double rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) ref[a][b] = C[a][b] + m * ((a == b ? rr : 0) - r[a] * r[b]);
        check_tensor(&et, &Ia, ref);
        /* the lecture's scalar forms: i_zz = C i_zz + m (u_x^2 + u_y^2); stored xy = C xy - m u_x u_y */
        DYN_CHECK(&et, D(Ia.zz), D(Ic.zz) + m * (r[0] * r[0] + r[1] * r[1]));
        DYN_CHECK(&et, D(Ia.xy), D(Ic.xy) - m * r[0] * r[1]);
        const rtd_sym3_t back = rtd_inertia_steiner_from(&Ia, R(m), rv);
        check_tensor(&eb, &back, C);

        const double w = dyn_exact(rtd_test_uniform(0.01, 1)), l = dyn_exact(rtd_test_uniform(0.01, 1)),
                     h = dyn_exact(rtd_test_uniform(0.01, 1));
        const rtd_sym3_t corner = rtd_inertia_cuboid_corner(R(m), R(w), R(l), R(h));
        const rtd_sym3_t centre = rtd_inertia_steiner_from(&corner, R(m), rtd_v3(R(w / 2), R(l / 2), R(h / 2)));
        const double cub[3][3] = { { m / 12 * (h * h + l * l), 0, 0 },
                                   { 0, m / 12 * (w * w + h * h), 0 },
                                   { 0, 0, m / 12 * (l * l + w * w) } };
        check_tensor(&ec, &centre, cub);
    }
    dyn_report(&et);
    dyn_report(&eb);
    dyn_report(&ec);
}

static void test_inertia_rotate(void **state)
{
    (void)state;
    dyn_err_t e = { "rotate vs R I R' (double)", TOL(1e-14, 1e-6), 0 };
    dyn_err_t et = { "trace and the product of inertia invariants kept", TOL(1e-14, 1e-6), 0 };
    for (int k = 0; k < N_CASES; k++) {
        double Rd[3][3];
        rtd_test_random_rotation(Rd);
        rtd_mat3_t Rr;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) Rr.m[r][c] = R(Rd[r][c]), Rd[r][c] = D(Rr.m[r][c]);
        const rtd_sym3_t Ib = random_tensor();
        const rtd_sym3_t Ia = rtd_inertia_rotate(&Rr, &Ib);
        double B[3][3], ref[3][3];
        full(&Ib, B);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double s = 0;
                for (int x = 0; x < 3; x++)
                    for (int y = 0; y < 3; y++) s += Rd[a][x] * B[x][y] * Rd[b][y];
                ref[a][b] = s;
            }
        check_tensor(&e, &Ia, ref);
        DYN_CHECK(&et, D(Ia.xx) + D(Ia.yy) + D(Ia.zz), B[0][0] + B[1][1] + B[2][2]);
        double A[3][3], frob_a = 0, frob_b = 0;
        full(&Ia, A);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) frob_a += A[a][b] * A[a][b], frob_b += B[a][b] * B[a][b];
        DYN_CHECK(&et, frob_a, frob_b);
    }
    /* A quarter turn about z swaps the x and y moments and negates the xz/yz pairing. */
    const rtd_mat3_t Rz = RTD_MAT3(0, -1, 0, 1, 0, 0, 0, 0, 1);
    const rtd_sym3_t I = { R(1), R(2), R(3), R(0.1), R(0.2), R(0.3) };
    const rtd_sym3_t J = rtd_inertia_rotate(&Rz, &I);
    assert_near(D(J.xx), 2, 1e-6);
    assert_near(D(J.yy), 1, 1e-6);
    assert_near(D(J.zz), 3, 1e-6);
    assert_near(D(J.xy), -0.1, 1e-6);
    assert_near(D(J.xz), -0.3, 1e-6);
    assert_near(D(J.yz), 0.2, 1e-6);
    dyn_report(&e);
    dyn_report(&et);
}

static void test_inertia_cylinder_sphere_point(void **state)
{
    (void)state;
    dyn_err_t e = { "cylinder, cylinder end, sphere, point mass formulas", TOL(1e-14, 1e-6), 0 };
    for (int k = 0; k < N_CASES; k++) {
        const double m = dyn_exact(rtd_test_uniform(0.1, 10)), r = dyn_exact(rtd_test_uniform(0.01, 0.5)),
                     h = dyn_exact(rtd_test_uniform(0.01, 1));
        const rtd_sym3_t C = rtd_inertia_cylinder(R(m), R(r), R(h));
        const double Cr = m * (3 * r * r + h * h) / 12;
        const double C_ref[3][3] = { { Cr, 0, 0 }, { 0, Cr, 0 }, { 0, 0, m * r * r / 2 } };
        check_tensor(&e, &C, C_ref);
        /* about the centre of an end face: m (3 r^2 + 4 h^2) / 12 across, m r^2 / 2 along */
        const rtd_sym3_t E = rtd_inertia_cylinder_end(R(m), R(r), R(h));
        const double Er = m * (3 * r * r + 4 * h * h) / 12;
        const double E_ref[3][3] = { { Er, 0, 0 }, { 0, Er, 0 }, { 0, 0, m * r * r / 2 } };
        check_tensor(&e, &E, E_ref);
        const rtd_sym3_t S = rtd_inertia_sphere(R(m), R(r));
        const double s = 0.4 * m * r * r;
        const double S_ref[3][3] = { { s, 0, 0 }, { 0, s, 0 }, { 0, 0, s } };
        check_tensor(&e, &S, S_ref);
        const double p[3] = { dyn_exact(rtd_test_uniform(-1, 1)), dyn_exact(rtd_test_uniform(-1, 1)),
                              dyn_exact(rtd_test_uniform(-1, 1)) };
        const rtd_sym3_t P = rtd_inertia_point(R(m), rtd_v3(R(p[0]), R(p[1]), R(p[2])));
        const double P_ref[3][3] = { { m * (p[1] * p[1] + p[2] * p[2]), -m * p[0] * p[1], -m * p[0] * p[2] },
                                     { -m * p[0] * p[1], m * (p[0] * p[0] + p[2] * p[2]), -m * p[1] * p[2] },
                                     { -m * p[0] * p[2], -m * p[1] * p[2], m * (p[0] * p[0] + p[1] * p[1]) } };
        check_tensor(&e, &P, P_ref);
    }
    /* A point mass at the origin has no inertia (the lecture: the tensor becomes zero). */
    const rtd_sym3_t Z = rtd_inertia_point(R(5), rtd_v3(R(0), R(0), R(0)));
    assert_true(D(Z.xx) == 0 && D(Z.yy) == 0 && D(Z.zz) == 0 && D(Z.xy) == 0 && D(Z.xz) == 0 && D(Z.yz) == 0);
    dyn_report(&e);
}

/* The lecture's corner tensor from its defining integrals, summed over a fine midpoint grid:
 * an independent check of the printed formulas themselves (error ~ 1/(4 N^2) relative). */
static void test_inertia_cuboid_corner_by_integration(void **state)
{
    (void)state;
    const double m = 2.5, w = 0.3, l = 0.5, h = 0.7;
    const int N = 60;
    double ixx = 0, iyy = 0, izz = 0, ixy = 0, ixz = 0, iyz = 0;
    const double dm = m / ((double)N * N * N);
    for (int a = 0; a < N; a++)
        for (int b = 0; b < N; b++)
            for (int c = 0; c < N; c++) {
                const double x = (a + 0.5) * w / N, y = (b + 0.5) * l / N, z = (c + 0.5) * h / N;
                ixx += (y * y + z * z) * dm;
                iyy += (x * x + z * z) * dm;
                izz += (x * x + y * y) * dm;
                ixy += x * y * dm;
                ixz += x * z * dm;
                iyz += y * z * dm;
            }
    const rtd_sym3_t A = rtd_inertia_cuboid_corner(R(m), R(w), R(l), R(h));
    const double tol = 1e-4 * m * (w * w + l * l + h * h);
    assert_near(D(A.xx), ixx, tol);
    assert_near(D(A.yy), iyy, tol);
    assert_near(D(A.zz), izz, tol);
    assert_near(D(A.xy), -ixy, tol); /* products of inertia are exact on a midpoint grid */
    assert_near(D(A.xz), -ixz, tol);
    assert_near(D(A.yz), -iyz, tol);
    printf("  cuboid corner vs %d^3-cell integral: |d xx| %.1e, |d xy| %.1e kg m^2\n", N, fabs(D(A.xx) - ixx),
           fabs(D(A.xy) + ixy));
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_inertia_cuboid_about_centre_and_corner),
        cmocka_unit_test(test_inertia_cuboid_corner_by_integration),
        cmocka_unit_test(test_inertia_steiner_both_ways),
        cmocka_unit_test(test_inertia_rotate),
        cmocka_unit_test(test_inertia_cylinder_sphere_point),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
