/* The test oracle (oracle.h): homogeneous transforms and the Lagrangian, in double. */
#include "oracle.h"

#include <math.h>
#include <string.h>

static double d(rtd_real_t x) { return rtd_to_double(x); }

static void tf_identity(orc_tf_t T)
{
    memset(T, 0, sizeof(orc_tf_t));
    for (int i = 0; i < 4; i++) T[i][i] = 1.0;
}

static void tf_from(const rtd_mat3_t *R, rtd_vec3_t p, orc_tf_t T)
{
    tf_identity(T);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) T[r][c] = d(R->m[r][c]);
    T[0][3] = d(p.x);
    T[1][3] = d(p.y);
    T[2][3] = d(p.z);
}

void orc_tf_mul(const orc_tf_t a, const orc_tf_t b, orc_tf_t c)
{
    orc_tf_t t;
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            double s = 0;
            for (int j = 0; j < 4; j++) s += a[r][j] * b[j][k];
            t[r][k] = s;
        }
    memcpy(c, t, sizeof(orc_tf_t));
}

void orc_load(orc_model_t *o, const rtd_model_t *m)
{
    memset(o, 0, sizeof *o);
    o->n = m->n;
    for (int i = 0; i < m->n; i++) {
        const rtd_link_t *L = &m->links[i];
        o->parent[i] = L->parent;
        o->prismatic[i] = L->type == RTD_JOINT_PRISMATIC;
        tf_from(&L->E, L->p, o->X_tree[i]);
        o->mass[i] = d(L->mass);
        o->com[i][0] = d(L->com.x);
        o->com[i][1] = d(L->com.y);
        o->com[i][2] = d(L->com.z);
        const rtd_sym3_t *S = &L->inertia;
        const double I[3][3] = { { d(S->xx), d(S->xy), d(S->xz) },
                                 { d(S->xy), d(S->yy), d(S->yz) },
                                 { d(S->xz), d(S->yz), d(S->zz) } };
        memcpy(o->I[i], I, sizeof I);
        o->armature[i] = d(L->armature);
        o->damping[i] = d(L->damping);
        o->coulomb[i] = d(L->coulomb);
    }
    o->gravity[0] = d(m->gravity.x);
    o->gravity[1] = d(m->gravity.y);
    o->gravity[2] = d(m->gravity.z);
    o->coulomb_v = d(m->coulomb_v);
    if (m->tool_link >= 0) {
        o->tool_link = m->tool_link;
        tf_from(&m->tool_R, m->tool_p, o->T_tool);
    } else {
        o->tool_link = m->n - 1;
        tf_identity(o->T_tool);
    }
}

void orc_fk(const orc_model_t *o, const double *q, orc_tf_t *T, orc_tf_t *T_tool)
{
    for (int i = 0; i < o->n; i++) {
        orc_tf_t J; /* the joint's own motion, along or about z of the joint frame */
        tf_identity(J);
        if (o->prismatic[i]) {
            J[2][3] = q[i];
        } else {
            J[0][0] = cos(q[i]);
            J[0][1] = -sin(q[i]);
            J[1][0] = sin(q[i]);
            J[1][1] = cos(q[i]);
        }
        orc_tf_t A;
        orc_tf_mul(o->X_tree[i], J, A);
        if (o->parent[i] < 0) {
            memcpy(T[i], A, sizeof(orc_tf_t));
        } else {
            orc_tf_mul(T[o->parent[i]], A, T[i]);
        }
    }
    if (T_tool) orc_tf_mul(T[o->tool_link], o->T_tool, *T_tool);
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

void orc_jacobian_point(const orc_model_t *o, const orc_tf_t *T, int k, const double point[3], double *J)
{
    const int n = o->n;
    double P[3];
    for (int r = 0; r < 3; r++)
        P[r] = T[k][r][0] * point[0] + T[k][r][1] * point[1] + T[k][r][2] * point[2] + T[k][r][3];
    memset(J, 0, sizeof(double) * 6 * (size_t)n);
    for (int j = k; j >= 0; j = o->parent[j]) {
        const double z[3] = { T[j][0][2], T[j][1][2], T[j][2][2] };
        if (o->prismatic[j]) {
            for (int r = 0; r < 3; r++) J[r * n + j] = z[r];
        } else {
            const double rel[3] = { P[0] - T[j][0][3], P[1] - T[j][1][3], P[2] - T[j][2][3] };
            double v[3];
            cross(z, rel, v);
            for (int r = 0; r < 3; r++) {
                J[r * n + j] = v[r];
                J[(r + 3) * n + j] = z[r];
            }
        }
    }
}

void orc_jacobian_tool(const orc_model_t *o, const double *q, double *J)
{
    orc_tf_t T[ORC_MAX];
    orc_fk(o, q, T, NULL);
    const double p[3] = { o->T_tool[0][3], o->T_tool[1][3], o->T_tool[2][3] };
    orc_jacobian_point(o, T, o->tool_link, p, J);
}

void orc_mass_matrix(const orc_model_t *o, const double *q, double *M)
{
    const int n = o->n;
    orc_tf_t T[ORC_MAX];
    orc_fk(o, q, T, NULL);
    memset(M, 0, sizeof(double) * (size_t)(n * n));
    for (int i = 0; i < n; i++) {
        double J[6 * ORC_MAX];
        orc_jacobian_point(o, T, i, o->com[i], J);
        /* I0 = R I R^T: the link's inertia about its centre of mass, base axes */
        double I0[3][3];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double s = 0;
                for (int x = 0; x < 3; x++)
                    for (int y = 0; y < 3; y++) s += T[i][a][x] * o->I[i][x][y] * T[i][b][y];
                I0[a][b] = s;
            }
        for (int r = 0; r < n; r++)
            for (int c = 0; c < n; c++) {
                double lin = 0, ang = 0;
                for (int a = 0; a < 3; a++) {
                    lin += J[a * n + r] * J[a * n + c];
                    for (int b = 0; b < 3; b++) ang += J[(a + 3) * n + r] * I0[a][b] * J[(b + 3) * n + c];
                }
                M[r * n + c] += o->mass[i] * lin + ang;
            }
    }
    for (int i = 0; i < n; i++) M[i * n + i] += o->armature[i];
}

double orc_kinetic_energy(const orc_model_t *o, const double *q, const double *qd)
{
    /* From the link velocities (Jacobians times qd), not from M. */
    const int n = o->n;
    orc_tf_t T[ORC_MAX];
    orc_fk(o, q, T, NULL);
    double E = 0;
    for (int i = 0; i < n; i++) {
        double J[6 * ORC_MAX], v[6] = { 0 };
        orc_jacobian_point(o, T, i, o->com[i], J);
        for (int r = 0; r < 6; r++)
            for (int c = 0; c < n; c++) v[r] += J[r * n + c] * qd[c];
        double w[3]; /* omega in link coordinates: R^T omega0 */
        for (int a = 0; a < 3; a++) w[a] = T[i][0][a] * v[3] + T[i][1][a] * v[4] + T[i][2][a] * v[5];
        double Iw = 0;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) Iw += w[a] * o->I[i][a][b] * w[b];
        E += 0.5 * o->mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.5 * Iw +
             0.5 * o->armature[i] * qd[i] * qd[i];
    }
    return E;
}

double orc_potential_energy(const orc_model_t *o, const double *q)
{
    orc_tf_t T[ORC_MAX];
    orc_fk(o, q, T, NULL);
    double V = 0;
    for (int i = 0; i < o->n; i++)
        for (int r = 0; r < 3; r++) {
            const double c = T[i][r][0] * o->com[i][0] + T[i][r][1] * o->com[i][1] + T[i][r][2] * o->com[i][2] +
                             T[i][r][3];
            V -= o->mass[i] * o->gravity[r] * c;
        }
    return V;
}

/* 5-point central difference weights: f' ~ (f(-2h) - 8 f(-h) + 8 f(h) - f(2h)) / 12h */
static const double stencil_x[4] = { -2, -1, 1, 2 };
static const double stencil_w[4] = { 1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12 };

void orc_gravity(const orc_model_t *o, const double *q, double h, double *g)
{
    double qq[ORC_MAX];
    for (int k = 0; k < o->n; k++) {
        memcpy(qq, q, sizeof(double) * (size_t)o->n);
        double s = 0;
        for (int t = 0; t < 4; t++) {
            qq[k] = q[k] + stencil_x[t] * h;
            s += stencil_w[t] * orc_potential_energy(o, qq);
        }
        g[k] = s / h;
    }
}

void orc_mass_matrix_derivative(const orc_model_t *o, const double *q, double h, double *dM)
{
    const int n = o->n, nn = n * n;
    double qq[ORC_MAX], M[ORC_MAX * ORC_MAX];
    for (int k = 0; k < n; k++) {
        memcpy(qq, q, sizeof(double) * (size_t)n);
        memset(dM + k * nn, 0, sizeof(double) * (size_t)nn);
        for (int t = 0; t < 4; t++) {
            qq[k] = q[k] + stencil_x[t] * h;
            orc_mass_matrix(o, qq, M);
            for (int e = 0; e < nn; e++) dM[k * nn + e] += stencil_w[t] * M[e] / h;
        }
    }
}

void orc_coriolis_matrix(int n, const double *dM, const double *qd, double *C)
{
    const int nn = n * n;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int k = 0; k < n; k++) {
                const double c_ijk = 0.5 * (dM[k * nn + i * n + j] + dM[j * nn + i * n + k] - dM[i * nn + j * n + k]);
                s += c_ijk * qd[k];
            }
            C[i * n + j] = s;
        }
}

void orc_inverse_dynamics(const orc_model_t *o, const double *q, const double *qd, const double *qdd, double h,
                          double *tau)
{
    const int n = o->n;
    static double dM[ORC_MAX * ORC_MAX * ORC_MAX]; /* 2 MB: not on the stack (single-threaded tests) */
    double M[ORC_MAX * ORC_MAX], C[ORC_MAX * ORC_MAX], g[ORC_MAX];
    orc_mass_matrix(o, q, M);
    orc_mass_matrix_derivative(o, q, h, dM);
    orc_coriolis_matrix(n, dM, qd, C);
    orc_gravity(o, q, h, g);
    for (int i = 0; i < n; i++) {
        double s = g[i];
        for (int j = 0; j < n; j++) s += M[i * n + j] * qdd[j] + C[i * n + j] * qd[j];
        tau[i] = s;
    }
}

void orc_friction(const orc_model_t *o, const double *qd, double *tau_f)
{
    for (int i = 0; i < o->n; i++)
        tau_f[i] = o->damping[i] * qd[i] + o->coulomb[i] * qd[i] / sqrt(qd[i] * qd[i] + o->coulomb_v * o->coulomb_v);
}

double orc_cholesky(int n, const double *A, double *L)
{
    double l[ORC_MAX * ORC_MAX] = { 0 };
    double min_pivot = INFINITY;
    for (int j = 0; j < n; j++) {
        double s = A[j * n + j];
        for (int k = 0; k < j; k++) s -= l[j * n + k] * l[j * n + k];
        if (s < min_pivot) min_pivot = s;
        if (!(s > 0)) return s;
        l[j * n + j] = sqrt(s);
        for (int i = j + 1; i < n; i++) {
            double t = A[i * n + j];
            for (int k = 0; k < j; k++) t -= l[i * n + k] * l[j * n + k];
            l[i * n + j] = t / l[j * n + j];
        }
    }
    if (L) memcpy(L, l, sizeof(double) * (size_t)(n * n));
    return min_pivot;
}
