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
 * Memory: none beyond the workspace (sized per model, below); no recursion; stack use is reported by `make stack`.
 * Complexity: O(n) for rnea, gravity, bias, fk, energies; O(n d) for crba and the jacobian and
 * O(n d^2) for fd, d the depth of the tree.
 * Thread safety: reentrant; one workspace per concurrent caller.
 * Failure: none on a validated model and finite input. Non-finite input gives non-finite output
 * in the general code; a table with kernels (rtd/kernels.h) specifies its results for finite
 * inputs only, so the caller checks its inputs first (see the control layer).
 */
#ifndef RTD_DYNAMICS_H
#define RTD_DYNAMICS_H

#include <stddef.h>

#include "rtd/model.h"

/* A wrench that link i exerts on its environment (the lecture's f_N, n_N: a payload's weight, a
 * contact), in link i's coordinates, moment about link i's origin. The joint torques needed to
 * hold it are J^T (f, n) added to the free-space torques.
 * Against Pinocchio: its rnea(model, data, q, v, a, fext) takes fext[j], the force the
 * environment exerts ON body j, in joint j's local frame. So the sign is the opposite, rtd's
 * (f, n) = -fext, and the frame differs by a constant rotation: rtd's link frame is Pinocchio's
 * joint frame turned so that z is the joint axis (rtd/model.h, "Frames"; the same frame where
 * the URDF axis is already z). Both take the moment about the joint origin. rtdyn keeps the
 * lecture's convention (f_N, n_N: what the end effector applies to its environment, e.g. the
 * push of a tool against a workpiece). */
typedef struct {
    rtd_vec3_t f; /* N */
    rtd_vec3_t n; /* N m */
} rtd_wrench_t;

typedef struct {
    rtd_mat3_t R; /* orientation: baseRframe */
    rtd_vec3_t p; /* origin in base coordinates, m */
} rtd_pose_t;

/*
 * The workspace: scratch of every algorithm, sized for a model (CMSIS-DSP style: a small
 * instance struct pointing into caller-owned storage). Contents undefined between calls.
 * Every algorithm assumes ws->cap >= model->n and does not check it (a per-call check in a
 * 1 kHz loop buys nothing): check once at start-up with rtd_ws_fits.
 *
 * Storage, three ways (each pays for n links: a 6-joint firmware pays for 6):
 *   RTD_WS_DEFINE(ws, 6);          a static workspace for 6 links, file or function scope:
 *                                  declares `static rtd_ws_t ws` bound to static storage
 *   RTD_WS_STORAGE(6) mem;         the storage as a struct type (a member of a larger state,
 *   RTD_WS_BIND(&ws, &mem, 6)      an object of its own); sizeof mem == rtd_ws_bytes(6)
 *   rtd_ws_init(&ws, p, bytes, n)  memory the caller got elsewhere (a Linux program mallocs
 *                                  rtd_ws_bytes(n) once at start-up for a model loaded at run
 *                                  time); p is aligned up to RTD_WS_ALIGN if it is not already
 * Bytes: n (53 + n) reals (f64: 6 links 2.8 KB, 29 links 19.0 KB; 8 n^2 of it is the matrix).
 * The struct itself holds pointers only, so copying an rtd_ws_t shares the storage. Every
 * array has cap entries (M cap x cap).
 * Layout: one array per quantity, as the fixed-size struct had. Measured alternatives: one
 * struct per link (one base pointer) saves 2 % instructions in rtd_rnea but made rtd_crba
 * 10-20 % slower in time (it walks the joint frames and p up the ancestors); restrict-qualified locals
 * changed nothing (gcc already keeps the pointers in registers).
 */
typedef struct {
    int cap;                    /* links the storage holds (>= model->n of every call) */
    rtd_mat3_t *W;              /* skew(omega_dot) + skew(omega)^2 (rtd_rnea) */
    rtd_vec3_t *p;              /* unused: the passes take each link origin from the table
                                 * (kept so the layout and rtd_ws_bytes stay as they were) */
    rtd_vec3_t *omega;          /* angular velocity, link coordinates */
    rtd_vec3_t *omega_dot;      /* angular acceleration */
    rtd_vec3_t *v_dot;          /* linear acceleration of the link origin, gravity included
                                 * (rtd_kinetic_energy: the origin's velocity) */
    rtd_vec3_t *f;              /* force on link i from its parent, link coordinates */
    rtd_vec3_t *n;              /* moment on link i from its parent, about its origin */
    rtd_real_t *mc;             /* composite mass */
    rtd_vec3_t *hc;             /* composite first moment of mass, about the link origin */
    rtd_sym3_t *Ic;             /* composite rotational inertia about the link origin */
    rtd_pose_t *X0;             /* link frames in the base frame (rtd_fk) */
    rtd_real_t *M;              /* cap x cap: mass matrix and its factor (rtd_fd) */
    rtd_real_t *tmp;
    rtd_real_t *aux;            /* cap reals no algorithm here touches: the caller's (the CT
                                 * law's reference acceleration, rtd/ctl.h) */
    rtd_real_t *cos_q, *sin_q;  /* cos q, sin q of each revolute joint (1, 0 for a slide) */
} rtd_ws_t;

/* The storage for N links (N a constant expression >= 1) as a struct type. Every member is an
 * array of reals, so there is no padding: sizeof == rtd_ws_bytes(N). rtd_ws_init carves a
 * block in this layout. */
#define RTD_WS_STORAGE(N)                                                                          \
    struct {                                                                                       \
        rtd_mat3_t W[N];                                                                           \
        rtd_vec3_t p[N], omega[N], omega_dot[N], v_dot[N], f[N], n[N];                             \
        rtd_real_t mc[N];                                                                          \
        rtd_vec3_t hc[N];                                                                          \
        rtd_sym3_t Ic[N];                                                                          \
        rtd_pose_t X0[N];                                                                          \
        rtd_real_t M[(N) * (N)];                                                                   \
        rtd_real_t tmp[N], aux[N], cos_q[N], sin_q[N];                                             \
    }

/* An initialiser of an rtd_ws_t bound to storage object `mem` (an RTD_WS_STORAGE(N)); a
 * constant expression when mem is static. */
#define RTD_WS_BIND_INIT(mem, N)                                                                   \
    { (N), (mem).W, (mem).p, (mem).omega, (mem).omega_dot, (mem).v_dot, (mem).f, (mem).n,          \
      (mem).mc, (mem).hc, (mem).Ic, (mem).X0, (mem).M, (mem).tmp, (mem).aux, (mem).cos_q, (mem).sin_q }

/* `static rtd_ws_t name`, bound to static storage for N links (name##_storage). */
#define RTD_WS_DEFINE(name, N)                                                                     \
    static RTD_WS_STORAGE(N) name##_storage;                                                       \
    static rtd_ws_t name = RTD_WS_BIND_INIT(name##_storage, N)

/* Bind ws to an RTD_WS_STORAGE(n) object (or any storage of that layout): ws = {N, mem->W, ...}. */
#define RTD_WS_BIND(ws, mem, N) ((void)(*(ws) = (rtd_ws_t)RTD_WS_BIND_INIT(*(mem), N)))

/* The alignment rtd_ws_init needs (that of a real; malloc's memory has it). */
#define RTD_WS_ALIGN _Alignof(rtd_real_t)

/* Bytes of storage for n links (== sizeof(RTD_WS_STORAGE(n))); 0 for n outside
 * 1..RTD_MODEL_MAX_N. */
size_t rtd_ws_bytes(int n);

/* Bind ws to bytes of memory at mem for n links. mem is aligned up to RTD_WS_ALIGN first (pass
 * RTD_WS_ALIGN - 1 spare bytes for memory of unknown alignment). Returns RTD_OK, or
 * RTD_E_ARG (ws or mem NULL, or n outside 1..RTD_MODEL_MAX_N) or RTD_E_TOO_MANY_LINKS (fewer
 * bytes than rtd_ws_bytes(n) after alignment: more links than the memory holds); ws is
 * untouched on error. */
RTD_MUST_USE rtd_err_t rtd_ws_init(rtd_ws_t *ws, void *mem, size_t bytes, int n);

/* 1 when ws holds model's links (ws->cap >= model->n), else 0: the start-up check. */
static inline int rtd_ws_fits(const rtd_ws_t *ws, const rtd_model_t *model)
{
    return ws && model && ws->W && ws->cap >= (int)model->n;
}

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
