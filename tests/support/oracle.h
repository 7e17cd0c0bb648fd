/*
 * An independent dynamics oracle for the tests, in double whatever the build's scalar.
 *
 * It shares no code with src/core: it reads the link table once into plain doubles and then
 * works with 4x4 homogeneous transforms, geometric Jacobians and the Lagrangian
 *   M(q)   = sum_i m_i Jv_i^T Jv_i + Jw_i^T (R_i I_i R_i^T) Jw_i + diag(armature)
 *   c_ijk  = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)      (Christoffel symbols)
 *   g(q)   = dV/dq,  V = -sum_i m_i g0 . c_i                   (gradient of the potential)
 *   tau    = M qdd + C(q, qd) qd + g,  C_ij = sum_k c_ijk qd_k
 * Derivatives are 5-point central differences (error O(h^4) + O(eps/h)).
 *
 * Matrices are row-major n x n (M, C) or 6 x n (J: rows 0-2 linear, 3-5 angular velocity).
 */
#ifndef RTD_ORACLE_H
#define RTD_ORACLE_H

#include "rtd/model.h"

#define ORC_MAX 64 /* the 64-link tree of tests/test_ws_sizes.c */

typedef double orc_tf_t[4][4]; /* homogeneous transform, aTb: x_a = R x_b + p */

typedef struct {
    int n;
    int parent[ORC_MAX];
    int prismatic[ORC_MAX];
    orc_tf_t X_tree[ORC_MAX]; /* parent link frame -> joint frame at q = 0 */
    double mass[ORC_MAX];
    double com[ORC_MAX][3];
    double I[ORC_MAX][3][3]; /* full matrix about the centre of mass, link coordinates */
    double armature[ORC_MAX], damping[ORC_MAX], coulomb[ORC_MAX];
    double gravity[3];
    double coulomb_v;
    int tool_link; /* the link that carries the tool (the last one when the model has none) */
    orc_tf_t T_tool; /* link -> tool */
} orc_model_t;

/* Read a table (whatever the scalar) into doubles. */
void orc_load(orc_model_t *o, const rtd_model_t *m);

/* Base -> link i for every link into T, and base -> tool into T_tool if not NULL. */
void orc_fk(const orc_model_t *o, const double *q, orc_tf_t *T, orc_tf_t *T_tool);

/* Geometric 6 x n Jacobian of a point fixed to link k (point in link coordinates), from the
 * frames T of orc_fk. */
void orc_jacobian_point(const orc_model_t *o, const orc_tf_t *T, int k, const double point[3], double *J);

/* Tool Jacobian (its origin). */
void orc_jacobian_tool(const orc_model_t *o, const double *q, double *J);

void orc_mass_matrix(const orc_model_t *o, const double *q, double *M);
double orc_kinetic_energy(const orc_model_t *o, const double *q, const double *qd);
double orc_potential_energy(const orc_model_t *o, const double *q);
/* g(q) by a central difference of orc_potential_energy with step h. */
void orc_gravity(const orc_model_t *o, const double *q, double h, double *g);
/* dM/dq_k by a central difference with step h: dM[k*n*n + i*n + j]. */
void orc_mass_matrix_derivative(const orc_model_t *o, const double *q, double h, double *dM);
/* C(q, qd) from the Christoffel symbols of dM. */
void orc_coriolis_matrix(int n, const double *dM, const double *qd, double *C);
/* tau = M qdd + C qd + g (no friction); qd, qdd may not be NULL. */
void orc_inverse_dynamics(const orc_model_t *o, const double *q, const double *qd, const double *qdd, double h,
                          double *tau);
/* tau_f = damping qd + coulomb qd / sqrt(qd^2 + coulomb_v^2) (rtd/model.h, written again). */
void orc_friction(const orc_model_t *o, const double *qd, double *tau_f);

/* Small dense helpers. */
/* Cholesky A = L L^T of a symmetric n x n matrix; returns the smallest pivot (the smallest L_ii^2
 * before the square root), <= 0 when A is not positive definite. L may be NULL. */
double orc_cholesky(int n, const double *A, double *L);
void orc_tf_mul(const orc_tf_t a, const orc_tf_t b, orc_tf_t c);

#endif
