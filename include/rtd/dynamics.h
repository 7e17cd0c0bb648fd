/*
 * rtd/dynamics.h - inverse and forward dynamics, mass matrix, kinematics, energy.
 *
 * The equation of motion (lecture eq. 8.1, with armature and Coulomb friction):
 *   tau = M(q) qdd + n(q, qd) + g(q) + tau_f(qd) - J^T-terms of external wrenches
 * M includes each joint's armature on its diagonal.
 *
 * Every call takes the const model (validated once by rtd_model_check) and a caller-owned
 * workspace, which holds scratch only: no result of one call is read by another, except where a
 * function says so (rtd_jacobian and the energies read nothing from earlier calls either; they
 * run their own kinematics). Arrays are indexed by link (= joint) and have model->n entries;
 * matrices are row-major with n columns.
 *
 * Memory: none beyond the workspace; no recursion; stack use is reported by `make stack`.
 * Complexity: O(n) for rnea, gravity, bias, fk, energies; O(n d) for crba and the jacobian and
 * O(n d^2) for fd, d the depth of the tree.
 * Thread safety: reentrant; one workspace per concurrent caller.
 * Failure: none on a validated model and finite input. Non-finite input gives non-finite output
 * (the caller checks, see the control layer).
 */
#ifndef RTD_DYNAMICS_H
#define RTD_DYNAMICS_H

#include "rtd/model.h"

/* A wrench that link i exerts on its environment (the lecture's f_N, n_N: a payload's weight, a
 * contact), in link i's coordinates, moment about link i's origin. The joint torques needed to
 * hold it are J^T (f, n) added to the free-space torques. */
typedef struct {
    rtd_vec3_t f; /* N */
    rtd_vec3_t n; /* N m */
} rtd_wrench_t;

typedef struct {
    rtd_mat3_t R; /* orientation: baseRframe */
    rtd_vec3_t p; /* origin in base coordinates, m */
} rtd_pose_t;

/* Scratch of every algorithm; size fixed by RTD_MAX_LINKS. Contents undefined between calls. */
typedef struct {
    rtd_mat3_t R[RTD_MAX_LINKS];         /* parentRlink */
    rtd_vec3_t p[RTD_MAX_LINKS];         /* link origin in parent coordinates */
    rtd_vec3_t omega[RTD_MAX_LINKS];     /* angular velocity, link coordinates */
    rtd_vec3_t omega_dot[RTD_MAX_LINKS]; /* angular acceleration */
    rtd_vec3_t v_dot[RTD_MAX_LINKS];     /* linear acceleration of the link origin, gravity included */
    rtd_vec3_t f[RTD_MAX_LINKS];         /* force on link i from its parent, link coordinates */
    rtd_vec3_t n[RTD_MAX_LINKS];         /* moment on link i from its parent, about its origin */
    rtd_real_t mc[RTD_MAX_LINKS];        /* composite mass */
    rtd_vec3_t hc[RTD_MAX_LINKS];        /* composite first moment of mass, about the link origin */
    rtd_sym3_t Ic[RTD_MAX_LINKS];        /* composite rotational inertia about the link origin */
    rtd_pose_t X0[RTD_MAX_LINKS];        /* link frames in the base frame (rtd_fk) */
    rtd_real_t M[RTD_MAX_LINKS * RTD_MAX_LINKS]; /* mass matrix and its factor (rtd_fd) */
    rtd_real_t tmp[RTD_MAX_LINKS];
} rtd_ws_t;

/* rtd_rnea / rtd_bias / rtd_fd flags */
#define RTD_DYN_FRICTION 0x01u /* include damping and Coulomb friction */

/*
 * Inverse dynamics by the recursive Newton-Euler algorithm (lecture: forward iteration of
 * velocities and accelerations, backward iteration of forces; gravity as a base acceleration).
 * q, qd, qdd: positions, velocities, accelerations; qd or qdd may be NULL for zero.
 * f_ext: NULL, or n wrenches (one per link) that the links exert on their environment.
 * tau: out, n joint torques (forces for prismatic joints).
 */
void rtd_rnea(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const rtd_real_t *qdd, const rtd_wrench_t *f_ext, unsigned flags, rtd_real_t *tau);

/* g(q): the torques that hold the arm still against gravity. */
void rtd_gravity(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *g);

/* n(q, qd) + g(q) [+ tau_f(qd) with RTD_DYN_FRICTION]: the torques at zero acceleration. */
void rtd_bias(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              unsigned flags, rtd_real_t *h);

/* tau_f(qd): damping and smooth Coulomb friction only. */
void rtd_friction(const rtd_model_t *model, const rtd_real_t *qd, rtd_real_t *tau_f);

/* M(q), armature included, by the composite rigid body algorithm (RBDA table 6.2). M: n x n,
 * full (both triangles written). */
void rtd_crba(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *M);

/*
 * Forward dynamics: qdd = M^-1 (tau - bias - J^T-terms), by the mass matrix and its sparse
 * L^T D L factorisation (RBDA table 6.3: no square roots, fill-in limited to the tree's
 * ancestors). Arguments as for rtd_rnea; tau: in, qdd: out.
 */
void rtd_fd(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
            const rtd_real_t *tau, const rtd_wrench_t *f_ext, unsigned flags, rtd_real_t *qdd);

/* Forward kinematics: every link frame into ws->X0[i] (base coordinates), and the tool pose
 * (tool frame, or the last link's frame when the model has none) into *tool if not NULL. */
void rtd_fk(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_pose_t *tool);

/*
 * Geometric Jacobian of a point fixed to link k at `point` (link coordinates), in base
 * coordinates: J is 6 x n, rows 0-2 the point's linear velocity, rows 3-5 the link's angular
 * velocity, columns of joints that do not move link k are zero. Runs rtd_fk itself.
 */
void rtd_jacobian_point(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, int k,
                        rtd_vec3_t point, rtd_real_t *J);
/* The tool frame's Jacobian (its origin), as above. */
void rtd_jacobian(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *J);

/* Kinetic energy 1/2 qd^T M qd (armature included), J. */
rtd_real_t rtd_kinetic_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q,
                              const rtd_real_t *qd);
/* Potential energy -sum m_i g . c_i (lecture), zero at the base origin, J. */
rtd_real_t rtd_potential_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q);

#endif /* RTD_DYNAMICS_H */
