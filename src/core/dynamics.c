/*
 * Recursive Newton-Euler inverse dynamics, composite-rigid-body mass matrix, forward dynamics
 * by a tree-sparse L^T D L factorisation, kinematics and energy.
 *
 * Symbols follow the lecture (omega, omega_dot, v_dot, f_c, n_c, u) in the Newton-Euler passes
 * and RBDA (Featherstone) in the mass-matrix and factorisation code. Every quantity of link i is
 * in link i's coordinates, about link i's origin, unless its name says otherwise.
 *
 * One text, two ways to compile it:
 *   - on its own (librtd.a): the algorithms walk whatever table they are given, and the rtd_*
 *     entry points at the end of the file call them (or a table's own kernels, below);
 *   - included by a table generated with kernels (rtd-urdf2c --kernels, rtd/kernels.h), with
 *     RTD_DYN_KERNELS defined: the same algorithms on that one constant table. Every loop over
 *     the links is then unrolled (UNROLL), the tree walks become counted loops (FOR_PATH), so
 *     the compiler sees each link's constants and drops what they make trivial: permutation
 *     picks become moves, products with a structural zero disappear (rtd/real.h). The entry
 *     points are left out; the table's file defines its own (RTD_KERNELS_DEFINE).
 */
#include <stdint.h>

#include "rtd/dynamics.h"
#include "rtd/kernels.h"

/* The small helpers of the passes, and the RNEA body that has_qd / has_qdd specialise: gcc's
 * -O2 heuristics left some of them out of line, which cost more than the calls themselves
 * (no specialisation, every operand through memory). */
#if defined(__GNUC__)
#define HOT_INLINE inline __attribute__((always_inline))
#else
#define HOT_INLINE inline
#endif

#if defined(RTD_DYN_KERNELS)
#define UNROLL _Pragma("GCC unroll 64")
/* The path from link `start` to the base (start itself first, then its ancestors): a loop over
 * every lower index whose test the constant table decides, so that it unrolls to the path's
 * bodies alone. */
#define FOR_PATH(a, start, links)                                                                  \
    UNROLL for (int a##_below = (start), a = a##_below; a >= 0; a--)                               \
        if ((a == a##_below || (links)[a##_below].parent == a) && ((a##_below = a), 1))
#else
#define UNROLL
/* The path from link `start` to the base, by the parent links: O(depth). */
#define FOR_PATH(a, start, links) for (int a = (start); a >= 0; a = (links)[a].parent)
#endif
/* The ancestors of link i, nearest first. */
#define FOR_ANCESTORS(a, i, links) FOR_PATH(a, (links)[i].parent, links)

#if !defined(RTD_DYN_KERNELS)
/* ------------------------------------------------------------------ the workspace */

/* Bytes per link of the per-link arrays of RTD_WS_STORAGE. */
#define WS_PER_LINK                                                                                \
    (sizeof(rtd_mat3_t) + 7 * sizeof(rtd_vec3_t) + sizeof(rtd_real_t) + sizeof(rtd_sym3_t) +       \
     sizeof(rtd_pose_t) + 4 * sizeof(rtd_real_t))
#define WS_BYTES(n) ((size_t)(n) * WS_PER_LINK + (size_t)(n) * (size_t)(n) * sizeof(rtd_real_t))

_Static_assert(sizeof(RTD_WS_STORAGE(1)) == WS_BYTES(1), "RTD_WS_STORAGE has padding");
_Static_assert(sizeof(RTD_WS_STORAGE(7)) == WS_BYTES(7), "RTD_WS_STORAGE has padding");
_Static_assert(sizeof(RTD_WS_STORAGE(29)) == WS_BYTES(29), "RTD_WS_STORAGE has padding");

size_t rtd_ws_bytes(const int n)
{
    return n >= 1 && n <= RTD_MODEL_MAX_N ? WS_BYTES(n) : 0;
}

/* The next `count` elements of `size` bytes at *at. */
static void *take(unsigned char **at, const size_t count, const size_t size)
{
    void *const p = *at;
    *at += count * size;
    return p;
}

rtd_err_t rtd_ws_init(rtd_ws_t *ws, void *mem, const size_t bytes, const int n)
{
    if (!ws || !mem || n < 1 || n > RTD_MODEL_MAX_N) {
        return RTD_E_ARG;
    }
    const size_t misalign = (size_t)((uintptr_t)mem % RTD_WS_ALIGN);
    const size_t pad = misalign ? RTD_WS_ALIGN - misalign : 0;
    if (bytes < pad || bytes - pad < WS_BYTES(n)) {
        return RTD_E_TOO_MANY_LINKS;
    }
    unsigned char *at = (unsigned char *)mem + pad;
    const size_t N = (size_t)n;
    rtd_ws_t w;
    w.cap = n;
    w.W = take(&at, N, sizeof *w.W);
    w.p = take(&at, N, sizeof *w.p);
    w.omega = take(&at, N, sizeof *w.omega);
    w.omega_dot = take(&at, N, sizeof *w.omega_dot);
    w.v_dot = take(&at, N, sizeof *w.v_dot);
    w.f = take(&at, N, sizeof *w.f);
    w.n = take(&at, N, sizeof *w.n);
    w.mc = take(&at, N, sizeof *w.mc);
    w.hc = take(&at, N, sizeof *w.hc);
    w.Ic = take(&at, N, sizeof *w.Ic);
    w.X0 = take(&at, N, sizeof *w.X0);
    w.M = take(&at, N * N, sizeof *w.M);
    w.tmp = take(&at, N, sizeof *w.tmp);
    w.aux = take(&at, N, sizeof *w.aux);
    w.cos_q = take(&at, N, sizeof *w.cos_q);
    w.sin_q = take(&at, N, sizeof *w.sin_q);
    *ws = w;
    return RTD_OK;
}

#endif /* !RTD_DYN_KERNELS: the workspace */

/* ------------------------------------------------------------------ joint frames */

/* A link's rotation parentRlink = E Rz(q) is applied, never formed: E^T or E first (a signed
 * permutation when link->perm says so: components picked and negated, no multiplication), then
 * Rz's 4 multiplications. c, s: cos q, sin q of a revolute joint (rtd_ws_t.cos_q, sin_q). */

/* The permutation a link's E is applied by, or 0 for its matrix. On a Cortex-M4F in f32 the
 * matrix: a fused multiply-add is one instruction there and a pick three or four (measured, UR5
 * on the M4F: RNEA 2,715 instructions against 3,241, CRBA 3,536 against 4,539). Elsewhere the
 * permutation (x86-64: UR5 RNEA 0.20 of Pinocchio's time against 0.24 by the matrix; fixed point
 * and soft float, where every product is dear). RTD_E_BY_MATRIX=1 forces the matrix (a check). */
#if !defined(RTD_E_BY_MATRIX)
#if defined(__ARM_FEATURE_FMA) && defined(RTD_SCALAR_F32)
#define RTD_E_BY_MATRIX 1
#else
#define RTD_E_BY_MATRIX 0
#endif
#endif
#define PERM_OF(L) (RTD_E_BY_MATRIX ? 0u : (unsigned)(L)->perm)
static HOT_INLINE rtd_real_t pick(const rtd_vec3_t v, const unsigned r) { return r == 0 ? v.x : (r == 1 ? v.y : v.z); }
static HOT_INLINE rtd_real_t flip(const rtd_real_t x, const unsigned neg) { return rtd_neg_if(x, neg); }

/* E^T v: component k is s_k v[r_k] (rtd/model.h, RTD_PERM). */
static HOT_INLINE rtd_vec3_t e_tmul(const rtd_link_t *L, const rtd_vec3_t v)
{
    const unsigned P = PERM_OF(L);
    if (!P) {
        return rtd_m3_tmul_v(&L->E, v);
    }
    return rtd_v3(flip(pick(v, RTD_PERM_ROW(P, 0)), RTD_PERM_NEG(P, 0)), flip(pick(v, RTD_PERM_ROW(P, 1)), RTD_PERM_NEG(P, 1)),
                  flip(pick(v, RTD_PERM_ROW(P, 2)), RTD_PERM_NEG(P, 2)));
}

/* E v: E^T's code applied the way E^T v applies E's (rtd/model.h, RTD_PERM_T). */
static HOT_INLINE rtd_vec3_t e_mul(const rtd_link_t *L, const rtd_vec3_t v)
{
    const unsigned P = PERM_OF(L);
    if (!P) {
        return rtd_m3_mul_v(&L->E, v);
    }
    const unsigned T = RTD_PERM_T(P);
    return rtd_v3(flip(pick(v, RTD_PERM_ROW(T, 0)), RTD_PERM_NEG(T, 0)), flip(pick(v, RTD_PERM_ROW(T, 1)), RTD_PERM_NEG(T, 1)),
                  flip(pick(v, RTD_PERM_ROW(T, 2)), RTD_PERM_NEG(T, 2)));
}


/* linkRparent v: a parent quantity in this link's coordinates. */
static HOT_INLINE rtd_vec3_t to_link(const rtd_link_t *L, const rtd_real_t c, const rtd_real_t s, const rtd_vec3_t v)
{
    const rtd_vec3_t w = e_tmul(L, v);
    return L->type == RTD_JOINT_REVOLUTE ? rtd_rz_tmul_v(c, s, w) : w;
}

/* parentRlink v: a link quantity in its parent's coordinates. */
static HOT_INLINE rtd_vec3_t to_parent(const rtd_link_t *L, const rtd_real_t c, const rtd_real_t s, const rtd_vec3_t v)
{
    return e_mul(L, L->type == RTD_JOINT_REVOLUTE ? rtd_rz_mul_v(c, s, v) : v);
}

/*
 * The mass matrix turns whole tensors and walks vectors held in registers from link to link.
 * Where a fused multiply-add costs no more than a move (x86-64 with FMA: the host build), E is
 * applied there by its matrix, 0s and 1s multiplied: picking components cost more instructions
 * and mispredictions (measured, UR5 CRBA: 2,862 against 3,651 instructions, 0.61 against 0.65
 * of Pinocchio's time). Where multiplications are dear (fixed point, soft float, a Cortex-M)
 * the permutation is applied by picking, as in the RNEA.
 */
#if defined(__FMA__) && (defined(RTD_SCALAR_F64) || defined(RTD_SCALAR_F32))
#define CRBA_E_BY_MATRIX 1
#else
#define CRBA_E_BY_MATRIX 0
#endif

/* parentRlink v for the mass matrix (above). */
static HOT_INLINE rtd_vec3_t to_parent_m(const rtd_link_t *L, const rtd_real_t c, const rtd_real_t s, const rtd_vec3_t v)
{
    if (CRBA_E_BY_MATRIX) {
        return rtd_m3_mul_v(&L->E, L->type == RTD_JOINT_REVOLUTE ? rtd_rz_mul_v(c, s, v) : v);
    }
    return to_parent(L, c, s, v);
}

/* The link origin in parent coordinates: p, or p + q E e_z for a sliding joint. */
static HOT_INLINE rtd_vec3_t joint_origin(const rtd_link_t *L, const rtd_real_t q)
{
    if (L->type == RTD_JOINT_REVOLUTE) {
        return L->p;
    }
    return rtd_v3_add(L->p, PERM_OF(L) ? e_mul(L, rtd_v3(rtd_zero(), rtd_zero(), q)) : rtd_v3_scale(rtd_m3_col(&L->E, 2), q));
}

/* All sines and cosines of a call first, in one loop: its iterations are independent, so the
 * polynomials overlap instead of waiting on the recursion's chain of dependencies. */
static void joint_trig(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q)
{
    rtd_sincos_n(q, ws->sin_q, ws->cos_q, model->n);
    UNROLL for (int i = 0; i < model->n; i++) {
        if (model->links[i].type != RTD_JOINT_REVOLUTE) {
            ws->sin_q[i] = rtd_zero();
            ws->cos_q[i] = rtd_one();
        }
    }
}

/* parentRlink as a matrix, E Rz(q): for kinematics, which composes frames. */
static rtd_mat3_t joint_rotation(const rtd_link_t *L, const rtd_real_t c, const rtd_real_t s)
{
    return L->type == RTD_JOINT_REVOLUTE ? rtd_m3_mul_rz(&L->E, c, s) : L->E;
}

/* A R for A a frame's rotation and R = E Rz(q) of link L: A E picks (and negates) A's columns
 * when E is a permutation, then Rz mixes the first two. */
static rtd_mat3_t compose(const rtd_mat3_t *A, const rtd_link_t *L, const rtd_real_t c, const rtd_real_t s)
{
    rtd_mat3_t AE;
    const unsigned P = PERM_OF(L);
    if (P) {
        for (int r = 0; r < 3; r++) {
            const rtd_vec3_t row = rtd_v3(A->m[r][0], A->m[r][1], A->m[r][2]);
            const rtd_vec3_t picked = e_tmul(L, row); /* (A E)[r][k] = s_k A[r][r_k] */
            AE.m[r][0] = picked.x;
            AE.m[r][1] = picked.y;
            AE.m[r][2] = picked.z;
        }
    } else {
        AE = rtd_m3_mul(A, &L->E);
    }
    if (L->type != RTD_JOINT_REVOLUTE) {
        return AE;
    }
    return rtd_m3_mul_rz(&AE, c, s);
}

/* The smooth sign qd / sqrt(qd^2 + v0^2) of rtd/model.h, written so that no square of a small
 * number is formed: in fixed point qd^2 and v0^2 = 1e-4 would keep only a few LSBs (Q16.16:
 * 1.5e-5), which cost up to 3 % of the Coulomb term near zero velocity. Both branches are the
 * same function; the squared ratio is at most 1. */
static rtd_real_t smooth_sign(const rtd_real_t qd, const rtd_real_t v0)
{
    if (rtd_le(rtd_abs(qd), v0)) {
        const rtd_real_t x = rtd_div(qd, v0);
        return rtd_div(x, rtd_sqrt(rtd_add(rtd_sq(x), rtd_one())));
    }
    const rtd_real_t r = rtd_div(v0, qd);
    const rtd_real_t s = rtd_div(rtd_one(), rtd_sqrt(rtd_add(rtd_sq(r), rtd_one())));
    return rtd_lt(qd, rtd_zero()) ? rtd_neg(s) : s;
}

static inline void friction(const rtd_model_t *model, const rtd_real_t *qd, rtd_real_t *tau_f)
{
    UNROLL for (int i = 0; i < model->n; i++) {
        const rtd_link_t *L = &model->links[i];
        tau_f[i] = rtd_madd(L->damping, qd[i], rtd_mul(L->coulomb, smooth_sign(qd[i], model->coulomb_v)));
    }
}

/* ------------------------------------------------------------------ inverse dynamics */

/* W = skew(omega_dot) + skew(omega)^2: the acceleration of a point r of the body relative to
 * its origin is W r (6 multiplications). */
static HOT_INLINE rtd_mat3_t accel_tensor(const rtd_vec3_t w, const rtd_vec3_t wd)
{
    const rtd_real_t xx = rtd_sq(w.x), yy = rtd_sq(w.y), zz = rtd_sq(w.z);
    const rtd_real_t xy = rtd_mul(w.x, w.y), xz = rtd_mul(w.x, w.z), yz = rtd_mul(w.y, w.z);
    rtd_mat3_t W;
    W.m[0][0] = rtd_neg(rtd_add(yy, zz));
    W.m[1][1] = rtd_neg(rtd_add(xx, zz));
    W.m[2][2] = rtd_neg(rtd_add(xx, yy));
    W.m[0][1] = rtd_sub(xy, wd.z);
    W.m[1][0] = rtd_add(xy, wd.z);
    W.m[0][2] = rtd_add(xz, wd.y);
    W.m[2][0] = rtd_sub(xz, wd.y);
    W.m[1][2] = rtd_sub(yz, wd.x);
    W.m[2][1] = rtd_add(yz, wd.x);
    return W;
}

/* The moment about the origin of the body's inertial forces relative to it,
 * integral of r x (W r) dm = vect(W J - (W J)^T), J the second moment (rtd/model.h): the Euler
 * equation I omega_dot + omega x I omega about the origin in 18 multiplications. */
static HOT_INLINE rtd_vec3_t euler_moment(const rtd_mat3_t *W, const rtd_sym3_t *J)
{
    /* (W J)[a][b] for the six off-diagonal entries */
    const rtd_real_t A01 = rtd_madd(W->m[0][2], J->yz, rtd_madd(W->m[0][1], J->yy, rtd_mul(W->m[0][0], J->xy)));
    const rtd_real_t A10 = rtd_madd(W->m[1][2], J->xz, rtd_madd(W->m[1][1], J->xy, rtd_mul(W->m[1][0], J->xx)));
    const rtd_real_t A02 = rtd_madd(W->m[0][2], J->zz, rtd_madd(W->m[0][1], J->yz, rtd_mul(W->m[0][0], J->xz)));
    const rtd_real_t A20 = rtd_madd(W->m[2][2], J->xz, rtd_madd(W->m[2][1], J->xy, rtd_mul(W->m[2][0], J->xx)));
    const rtd_real_t A12 = rtd_madd(W->m[1][2], J->zz, rtd_madd(W->m[1][1], J->yz, rtd_mul(W->m[1][0], J->xz)));
    const rtd_real_t A21 = rtd_madd(W->m[2][2], J->yz, rtd_madd(W->m[2][1], J->yy, rtd_mul(W->m[2][0], J->xy)));
    return rtd_v3(rtd_sub(A21, A12), rtd_sub(A02, A20), rtd_sub(A10, A01));
}

/*
 * In fixed point and single precision the Newton-Euler equations are taken at the centre of
 * mass, the lecture's form: J about the origin holds m c c^T, large beside the inertia about
 * the centre, and vect(W J - (W J)^T) subtracts nearly equal products. Measured (`make
 * accuracy`), Q16.16 worst torque error in LSB of the MIT field: 0.0762 against 0.0233 on the
 * double pendulum, 0.0654 against 0.0348 on the 2-link arm, for 6 more multiplications a link;
 * f32 torque RMS up to 20 % larger about the origin (double pendulum joint 2), for 66 more
 * instructions on the Cortex-M4F (UR5 RNEA 2,782 -> 2,854). At rest the moment is c x (m a)
 * too: in fixed point h = m c is as coarse as c but multiplies a alone, not m a, which costs
 * light links (double pendulum, 0.3 kg: gravity error 5x). Double precision keeps the origin
 * form and its folded constants.
 */
#if defined(RTD_SCALAR_Q16) || defined(RTD_SCALAR_F32)
#define EULER_AT_COM 1
#else
#define EULER_AT_COM 0
#endif

/*
 * The RNEA proper (lecture, "Newton-Euler": a forward iteration of velocities and
 * accelerations from the base, a backward iteration of forces from the tips; eq. 8.1 term by
 * term with qd or qdd zero). has_qd / has_qdd are constants at every call site, so the compiler
 * keeps one specialised copy each for rnea, bias and gravity. The joint sines and cosines are
 * in ws (joint_trig) before the call.
 *
 * Per link i, parent j, all in link coordinates (the lecture's omega, omega_dot, v_dot, f, n):
 *   omega_i     = R^T omega_j + qd e_z
 *   omega_dot_i = R^T omega_dot_j + (R^T omega_j) x qd e_z + qdd e_z
 *   v_dot_i     = R^T (v_dot_j + W_j p_i)      (+ 2 omega x qd e_z + qdd e_z when it slides)
 *   f_i         = m v_dot_i + W_i h            (Newton, for the whole body about its origin)
 *   n_i         = vect(W_i J - (W_i J)^T) + h x v_dot_i               (Euler, about the origin)
 * with W = skew(omega_dot) + skew(omega)^2, h = m c and J the link's derived constants: the
 * centre-of-mass form of the lecture, f = m (v_dot + W c), n = I_c omega_dot + omega x I_c omega
 * + c x f, regrouped about the origin so that the table's constants are used as they stand
 * (Balafoutis). Backward: f_j += R f_i, n_j += R n_i + p_i x R f_i, tau_i = n_i . e_z (f_i . e_z
 * for a slide) + armature qdd.
 */
static HOT_INLINE void rnea_impl(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q,
                             const rtd_real_t *qd, const rtd_real_t *qdd, const rtd_wrench_t *f_ext,
                             const int has_qd, const int has_qdd, rtd_real_t *tau)
{
    const int n = model->n;
    const int moving = has_qd || has_qdd;
    /* Gravity enters once, as an upward acceleration of the base (lecture: 0 v_dot_0 = g'). */
    const rtd_vec3_t v_dot_base = rtd_v3_neg(model->gravity);

    /* Forward iteration: velocities and accelerations from the base outward. */
    UNROLL for (int i = 0; i < n; i++) {
        const rtd_link_t *L = &model->links[i];
        const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
        const rtd_vec3_t p = joint_origin(L, q[i]);
        const int j = L->parent;

        rtd_vec3_t a_p = v_dot_base; /* acceleration of this origin as a point of the parent */
        rtd_vec3_t omega_p = rtd_v3_zero(), omega_dot = rtd_v3_zero();
        if (j >= 0) {
            a_p = ws->v_dot[j];
            if (moving) {
                a_p = rtd_v3_add(a_p, rtd_m3_mul_v(&ws->W[j], p));
                omega_p = to_link(L, c, s, ws->omega[j]);
                omega_dot = to_link(L, c, s, ws->omega_dot[j]);
            }
        }
        rtd_vec3_t v_dot = to_link(L, c, s, a_p);
        rtd_vec3_t omega = omega_p;
        if (L->type == RTD_JOINT_REVOLUTE) {
            if (has_qd) {
                omega.z = rtd_add(omega.z, qd[i]);
                omega_dot = rtd_v3_add(omega_dot, rtd_v3_cross_z(omega_p, qd[i]));
            }
            if (has_qdd) {
                omega_dot.z = rtd_add(omega_dot.z, qdd[i]);
            }
        } else {
            if (has_qd) { /* Coriolis term of the sliding joint: 2 omega x (d_dot e_z) */
                v_dot = rtd_v3_add(v_dot, rtd_v3_cross_z(omega_p, rtd_add(qd[i], qd[i])));
            }
            if (has_qdd) {
                v_dot.z = rtd_add(v_dot.z, qdd[i]);
            }
        }
        ws->v_dot[i] = v_dot;

        /* Newton and Euler equations about the origin. */
        rtd_vec3_t f_i = rtd_v3_scale(v_dot, L->mass);
        rtd_vec3_t n_i = EULER_AT_COM ? rtd_v3_cross(L->com, f_i) : rtd_v3_cross(L->h, v_dot);
        if (moving) {
            ws->omega[i] = omega;
            ws->omega_dot[i] = omega_dot;
            ws->W[i] = accel_tensor(omega, omega_dot);
            if (EULER_AT_COM) { /* f = m (v_dot + W c), n = I_c omega_dot + omega x I_c omega + c x f */
                f_i = rtd_v3_scale(rtd_v3_add(v_dot, rtd_m3_mul_v(&ws->W[i], L->com)), L->mass);
                n_i = rtd_v3_add(rtd_v3_add(rtd_s3_mul_v(&L->inertia, omega_dot),
                                            rtd_v3_cross(omega, rtd_s3_mul_v(&L->inertia, omega))),
                                 rtd_v3_cross(L->com, f_i));
            } else {
                f_i = rtd_v3_add(f_i, rtd_m3_mul_v(&ws->W[i], L->h));
                n_i = rtd_v3_add(n_i, euler_moment(&ws->W[i], &L->J));
            }
        }
        if (f_ext) {
            f_i = rtd_v3_add(f_i, f_ext[i].f);
            n_i = rtd_v3_add(n_i, f_ext[i].n);
        }
        ws->f[i] = f_i;
        ws->n[i] = n_i;
    }

    /* Backward iteration: forces from the outermost links to the base. */
    UNROLL for (int i = n - 1; i >= 0; i--) {
        const rtd_link_t *L = &model->links[i];
        const rtd_vec3_t f_i = ws->f[i], n_i = ws->n[i]; /* read before tau[i] is stored */
        rtd_real_t tau_i = L->type == RTD_JOINT_REVOLUTE ? n_i.z : f_i.z;
        if (has_qdd) {
            tau_i = rtd_madd(L->armature, qdd[i], tau_i);
        }
        tau[i] = tau_i;
        const int j = L->parent;
        if (j >= 0) {
            const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
            const rtd_vec3_t Rf = to_parent(L, c, s, f_i);
            ws->f[j] = rtd_v3_add(ws->f[j], Rf);
            ws->n[j] = rtd_v3_add(ws->n[j], rtd_v3_add(to_parent(L, c, s, n_i), rtd_v3_cross(joint_origin(L, q[i]), Rf)));
        }
    }
}

static void add_friction(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *qd, rtd_real_t *tau)
{
    friction(model, qd, ws->tmp);
    UNROLL for (int i = 0; i < model->n; i++) {
        tau[i] = rtd_add(tau[i], ws->tmp[i]);
    }
}

/* rtd_rnea on joint sines and cosines already in ws. */
static void rnea_trig_done(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                           const rtd_real_t *qdd, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *tau)
{
    if (qd && qdd) {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 1, 1, tau);
    } else if (qd) {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 1, 0, tau);
    } else if (qdd) {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 0, 1, tau);
    } else {
        rnea_impl(model, ws, q, qd, qdd, f_ext, 0, 0, tau);
    }
    if (qd && (flags & RTD_DYN_FRICTION)) {
        add_friction(model, ws, qd, tau);
    }
}

static inline void inverse_dynamics(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const rtd_real_t *qdd, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *tau)
{
    joint_trig(model, ws, q);
    rnea_trig_done(model, ws, q, qd, qdd, f_ext, flags, tau);
}

/* Fold composite body i into its parent j: its mass, and its first moment turned into the
 * parent's coordinates (Rh = R h_i') and taken about the parent's origin (+ m_i' p_i). The
 * composite bodies of gravity and of the mass matrix. */
static HOT_INLINE void fold_mass(rtd_ws_t *ws, const int i, const int j, const rtd_vec3_t Rh, const rtd_vec3_t p)
{
    ws->hc[j] = rtd_v3_add(ws->hc[j], rtd_v3_axpy(Rh, ws->mc[i], p));
    ws->mc[j] = rtd_add(ws->mc[j], ws->mc[i]);
}

/*
 * g(q) by composite bodies. At rest the RNEA's forces are gravity's alone: every link's upward
 * acceleration a is the base's turned into its coordinates, so the force and moment that joint
 * i carries are those of the whole subtree i under a: f_i = m_i' a_i and n_i = h_i' x a_i, with
 * m_i' and h_i' the subtree's mass and first moment about link i's origin (the same sums as the
 * mass matrix's composite bodies). tau_i = (h_i' x a_i) . e_z, or m_i' a_i . e_z for a slide:
 * one rotation a link forward, one back, against the RNEA's three.
 *
 * Fixed point takes the RNEA at rest instead, the moments at the centres of mass (EULER_AT_COM):
 * the subtree's first moment h' is as coarse as a lever arm but multiplies a alone, and
 * the torque inherits its absolute rounding times 9.81 (Q16.16, double pendulum: gravity's
 * RMS error 6.9e-5 N m against 1.4e-5).
 */
#if defined(RTD_SCALAR_Q16)
#define GRAVITY_BY_RNEA 1
#else
#define GRAVITY_BY_RNEA 0
#endif
static inline void gravity_torques(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *g)
{
    const int n = model->n;
    joint_trig(model, ws, q);
    if (GRAVITY_BY_RNEA) {
        rnea_trig_done(model, ws, q, 0, 0, 0, 0, g);
        return;
    }
    UNROLL for (int i = 0; i < n; i++) { /* a_i (in ws->v_dot), and the subtree sums' start */
        const rtd_link_t *L = &model->links[i];
        const int j = L->parent;
        const rtd_vec3_t a_p = j >= 0 ? ws->v_dot[j] : rtd_v3_neg(model->gravity);
        ws->v_dot[i] = to_link(L, ws->cos_q[i], ws->sin_q[i], a_p);
        ws->mc[i] = L->mass;
        ws->hc[i] = L->h;
    }
    UNROLL for (int i = n - 1; i >= 0; i--) {
        const rtd_link_t *L = &model->links[i];
        const rtd_vec3_t a = ws->v_dot[i], h = ws->hc[i];
        g[i] = L->type == RTD_JOINT_REVOLUTE ? rtd_mdiff(h.x, a.y, h.y, a.x) : rtd_mul(ws->mc[i], a.z);
        const int j = L->parent;
        if (j >= 0) { /* fold subtree i into its parent: h_j' += R h_i' + m_i' p_i */
            fold_mass(ws, i, j, to_parent(L, ws->cos_q[i], ws->sin_q[i], h), joint_origin(L, q[i]));
        }
    }
}

static inline void bias_forces(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const unsigned flags, rtd_real_t *h)
{
    inverse_dynamics(model, ws, q, qd, 0, 0, flags, h);
}

/* ------------------------------------------------------------------ mass matrix */

/* S(a, b) = 2 (a . b) E - a b^T - b a^T, the symmetric cross term of a shifted inertia:
 * m (p.p E - p p^T) = S(p, m p / 2). */
static rtd_sym3_t sym_cross(const rtd_vec3_t a, const rtd_vec3_t b)
{
    rtd_sym3_t S;
    S.xx = rtd_mul(RTD_K(2.0), rtd_madd(a.y, b.y, rtd_mul(a.z, b.z)));
    S.yy = rtd_mul(RTD_K(2.0), rtd_madd(a.x, b.x, rtd_mul(a.z, b.z)));
    S.zz = rtd_mul(RTD_K(2.0), rtd_madd(a.x, b.x, rtd_mul(a.y, b.y)));
    S.xy = rtd_neg(rtd_madd(a.x, b.y, rtd_mul(a.y, b.x)));
    S.xz = rtd_neg(rtd_madd(a.x, b.z, rtd_mul(a.z, b.x)));
    S.yz = rtd_neg(rtd_madd(a.y, b.z, rtd_mul(a.z, b.y)));
    return S;
}

/*
 * Rz X Rz^T: the 2x2 block turns by the double angle (c2, s2 of 2q). Written around the sum,
 * twice the turned half difference u2 = c2 (xx - yy) - 2 s2 xy and twice the new xy, each
 * rounded once and halved last: in floating point the same bits as halving first (halving is
 * exact there), in fixed point one rounding fewer per entry (Q16.16 mass matrix RMS error, `make
 * accuracy`: arm5 1.82e-5 -> 1.76e-5, UR5 1.26e-5 -> 1.15e-5). 14 products.
 */
static rtd_sym3_t rz_rotate(const rtd_real_t c, const rtd_real_t s, const rtd_sym3_t *X)
{
    const rtd_real_t c2 = rtd_mdiff(c, c, s, s), s2 = rtd_mul(c, rtd_add(s, s));
    const rtd_real_t sum = rtd_add(X->xx, X->yy), diff = rtd_sub(X->xx, X->yy);
    const rtd_real_t u2 = rtd_mdiff(c2, diff, rtd_add(s2, s2), X->xy);
    rtd_sym3_t Y;
    Y.xx = rtd_mul(RTD_K(0.5), rtd_add(sum, u2));
    Y.yy = rtd_mul(RTD_K(0.5), rtd_sub(sum, u2));
    Y.zz = X->zz;
    Y.xy = rtd_mul(RTD_K(0.5), rtd_madd(s2, diff, rtd_mul(rtd_add(c2, c2), X->xy)));
    Y.xz = rtd_mdiff(c, X->xz, s, X->yz);
    Y.yz = rtd_madd(s, X->xz, rtd_mul(c, X->yz));
    return Y;
}

/* Rx X Rx^T, Rx = [1 0 0; 0 c -s; 0 s c] (c, s of its angle): the (y, z) block turns by the
 * double angle, as in rz_rotate. */
static rtd_sym3_t rx_rotate(const rtd_real_t c, const rtd_real_t s, const rtd_sym3_t *X)
{
    const rtd_real_t c2 = rtd_mdiff(c, c, s, s), s2 = rtd_mul(c, rtd_add(s, s));
    const rtd_real_t sum = rtd_add(X->yy, X->zz), diff = rtd_sub(X->yy, X->zz);
    const rtd_real_t u2 = rtd_mdiff(c2, diff, rtd_add(s2, s2), X->yz);
    rtd_sym3_t Y;
    Y.xx = X->xx;
    Y.yy = rtd_mul(RTD_K(0.5), rtd_add(sum, u2));
    Y.zz = rtd_mul(RTD_K(0.5), rtd_sub(sum, u2));
    Y.yz = rtd_mul(RTD_K(0.5), rtd_madd(s2, diff, rtd_mul(rtd_add(c2, c2), X->yz)));
    Y.xy = rtd_mdiff(c, X->xy, s, X->xz);
    Y.xz = rtd_madd(s, X->xy, rtd_mul(c, X->xz));
    return Y;
}

/* E is a rotation about x (its first row and column those of the identity). Asked in kernels
 * only, where the table answers it at compile time: there, for an E that is no permutation, the
 * double-angle form takes 10 products where E's matrix takes 22 (xArm7's joint frames, 1.5708
 * about x); a permutation's matrix costs nothing once its zeros and ones are known. */
#if defined(RTD_DYN_KERNELS)
static int e_is_rx(const rtd_mat3_t *E)
{
    return rtd_is_zero(rtd_sub(E->m[0][0], rtd_one())) && rtd_is_zero(E->m[0][1]) && rtd_is_zero(E->m[0][2]) &&
           rtd_is_zero(E->m[1][0]) && rtd_is_zero(E->m[2][0]);
}
#else
#define e_is_rx(E) 0
#endif

/* E X E^T. With CRBA_E_BY_MATRIX by E's matrix (45 fused multiply-adds: measured faster on the
 * host than any way of picking entries, 156 against 193-240 ns for the UR5 mass matrix); else,
 * for a permutation, entry (r_k, r_l) is s_k s_l X[k][l], written through a small array. */
static rtd_sym3_t e_rotate(const rtd_link_t *L, const rtd_sym3_t *X)
{
    const unsigned P = PERM_OF(L);
    if (CRBA_E_BY_MATRIX || !P) {
        if (!L->perm && e_is_rx(&L->E)) { /* a permutation costs nothing by its matrix here */
            return rx_rotate(L->E.m[1][1], L->E.m[2][1], X);
        }
        return rtd_s3_rotate(&L->E, X);
    }
    const rtd_real_t in[3][3] = { { X->xx, X->xy, X->xz }, { X->xy, X->yy, X->yz }, { X->xz, X->yz, X->zz } };
    rtd_real_t out[3][3];
    for (unsigned k = 0; k < 3; k++) {
        for (unsigned l = 0; l < 3; l++) {
            out[RTD_PERM_ROW(P, k)][RTD_PERM_ROW(P, l)] = flip(in[k][l], RTD_PERM_NEG(P, k) ^ RTD_PERM_NEG(P, l));
        }
    }
    rtd_sym3_t Y;
    Y.xx = out[0][0];
    Y.yy = out[1][1];
    Y.zz = out[2][2];
    Y.xy = out[0][1];
    Y.xz = out[0][2];
    Y.yz = out[1][2];
    return Y;
}

/* Composite inertias and the ancestor entries of M (M[i][j], j ancestor of i, and with
 * `upper_too` M[j][i] as well: a second store instead of a copying pass), RBDA table 6.2
 * written with 3-vectors, on joint sines and cosines already in ws. Other entries are left
 * untouched. */
static void crba_entries(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const int upper_too,
                         rtd_real_t *restrict M)
{
    const int n = model->n;
    UNROLL for (int i = 0; i < n; i++) {
        const rtd_link_t *L = &model->links[i];
        ws->mc[i] = L->mass;
        ws->hc[i] = L->h;
        /* rotational inertia about the origin, tr(J) 1 - J: additions only */
        const rtd_sym3_t *J = &L->J;
        rtd_sym3_t I;
        I.xx = rtd_add(J->yy, J->zz);
        I.yy = rtd_add(J->xx, J->zz);
        I.zz = rtd_add(J->xx, J->yy);
        I.xy = rtd_neg(J->xy);
        I.xz = rtd_neg(J->xz);
        I.yz = rtd_neg(J->yz);
        ws->Ic[i] = I;
    }
    UNROLL for (int i = n - 1; i >= 0; i--) {
        const rtd_link_t *L = &model->links[i];
        const int revolute = L->type == RTD_JOINT_REVOLUTE;
        const int j0 = L->parent;
        if (j0 >= 0) { /* fold the composite body i into its parent */
            const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
            const rtd_vec3_t p = joint_origin(L, q[i]);
            const rtd_vec3_t Rh = to_parent_m(L, c, s, ws->hc[i]);
            /* R I R^T = E (Rz I Rz^T) E^T */
            const rtd_sym3_t I_z = revolute ? rz_rotate(c, s, &ws->Ic[i]) : ws->Ic[i];
            const rtd_sym3_t I_rot = e_rotate(L, &I_z);
            const rtd_sym3_t I_shift = sym_cross(p, rtd_v3_axpy(Rh, rtd_mul(RTD_K(0.5), ws->mc[i]), p));
            const rtd_sym3_t I_i = rtd_s3_add(&I_rot, &I_shift);
            ws->Ic[j0] = rtd_s3_add(&ws->Ic[j0], &I_i);
            fold_mass(ws, i, j0, Rh, p);
        }
        /* Momentum of the composite body i for a unit rate of joint i: (linear F_f, angular F_n). */
        const rtd_vec3_t h = ws->hc[i];
        rtd_vec3_t F_f, F_n;
        if (revolute) {
            F_f = rtd_v3(rtd_neg(h.y), h.x, rtd_zero()); /* e_z x h */
            F_n = rtd_v3(ws->Ic[i].xz, ws->Ic[i].yz, ws->Ic[i].zz);
        } else {
            F_f = rtd_v3(rtd_zero(), rtd_zero(), ws->mc[i]);
            F_n = rtd_v3(h.y, rtd_neg(h.x), rtd_zero()); /* h x e_z */
        }
        M[i * n + i] = rtd_add(revolute ? F_n.z : F_f.z, L->armature);
        int j = i; /* the link whose joint the momentum crosses next */
        FOR_ANCESTORS(k, i, model->links) {
            const rtd_link_t *Lj = &model->links[j];
            const rtd_real_t c = ws->cos_q[j], s = ws->sin_q[j];
            F_f = to_parent_m(Lj, c, s, F_f);
            F_n = rtd_v3_add(to_parent_m(Lj, c, s, F_n), rtd_v3_cross(joint_origin(Lj, q[j]), F_f));
            M[i * n + k] = model->links[k].type == RTD_JOINT_REVOLUTE ? F_n.z : F_f.z;
            if (upper_too) {
                M[k * n + i] = M[i * n + k];
            }
            j = k;
        }
    }
}

/* Each link's parent the one before it: every pair of joints is on one path to the base. */
static int is_chain(const rtd_model_t *model)
{
    int chain = 1;
    UNROLL for (int i = 0; i < model->n; i++) {
        chain &= model->links[i].parent == i - 1;
    }
    return chain;
}

static inline void mass_matrix(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *restrict M)
{
    const int n = model->n;
    if (!is_chain(model)) { /* the entries of joints on different branches are zeros */
        UNROLL for (int k = 0; k < n * n; k++) {
            M[k] = rtd_zero();
        }
    }
    joint_trig(model, ws, q);
    crba_entries(model, ws, q, 1, M);
}

/* ------------------------------------------------------------------ forward dynamics */

static inline void forward_dynamics(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
            const rtd_real_t *tau, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *qdd)
{
    const int n = model->n;
    const rtd_link_t *const links = model->links;
    rtd_real_t *const H = ws->M;

    /* qdd holds the right-hand side tau - bias until the solve overwrites it in place. One set
     * of joint sines and cosines serves both passes. */
    joint_trig(model, ws, q);
    rnea_trig_done(model, ws, q, qd, 0, f_ext, flags, qdd);
    UNROLL for (int i = 0; i < n; i++) {
        qdd[i] = rtd_sub(tau[i], qdd[i]);
    }
    crba_entries(model, ws, q, 0, H);

    /* H = L^T D L in place (RBDA table 6.3): L in the strict lower ancestor entries, D on the
     * diagonal. Only ancestor entries are read or written, so fill-in stays within the tree.
     * One division per joint, 1/D[k] (kept in ws->tmp, free once the RNEA is done), and
     * products by it: a division is several times a multiplication's latency, and the
     * factorisation had one per ancestor entry. */
    rtd_real_t *const inv_d = ws->tmp;
    UNROLL for (int k = n - 1; k >= 0; k--) {
        inv_d[k] = rtd_div(rtd_one(), H[k * n + k]);
        FOR_ANCESTORS(i, k, links) {
            const rtd_real_t a = rtd_mul(H[k * n + i], inv_d[k]);
            FOR_PATH(j, i, links) {
                H[i * n + j] = rtd_sub(H[i * n + j], rtd_mul(a, H[k * n + j]));
            }
            H[k * n + i] = a;
        }
    }
    /* qdd = L^-1 D^-1 L^-T (tau - bias) (RBDA table 6.5). */
    UNROLL for (int k = n - 1; k >= 0; k--) {
        FOR_ANCESTORS(j, k, links) {
            qdd[j] = rtd_sub(qdd[j], rtd_mul(H[k * n + j], qdd[k]));
        }
    }
    UNROLL for (int k = 0; k < n; k++) {
        qdd[k] = rtd_mul(qdd[k], inv_d[k]);
    }
    UNROLL for (int i = 0; i < n; i++) {
        FOR_ANCESTORS(j, i, links) {
            qdd[i] = rtd_sub(qdd[i], rtd_mul(H[i * n + j], qdd[j]));
        }
    }
}

/* ------------------------------------------------------------------ kinematics and energy */

static inline void link_poses(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_pose_t *tool)
{
    joint_trig(model, ws, q);
    UNROLL for (int i = 0; i < model->n; i++) {
        const rtd_link_t *L = &model->links[i];
        const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
        const rtd_vec3_t p = joint_origin(L, q[i]);
        const int j = L->parent;
        if (j < 0) {
            ws->X0[i].R = joint_rotation(L, c, s);
            ws->X0[i].p = p;
        } else {
            ws->X0[i].R = compose(&ws->X0[j].R, L, c, s);
            ws->X0[i].p = rtd_v3_add(ws->X0[j].p, rtd_m3_mul_v(&ws->X0[j].R, p));
        }
    }
    if (tool) {
        if (model->tool_link >= 0) {
            const rtd_pose_t *X = &ws->X0[model->tool_link];
            tool->R = rtd_m3_mul(&X->R, &model->tool_R);
            tool->p = rtd_v3_add(X->p, rtd_m3_mul_v(&X->R, model->tool_p));
        } else {
            *tool = ws->X0[model->n - 1];
        }
    }
}

static inline void point_jacobian(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const int k,
                        const rtd_vec3_t point, rtd_real_t *J)
{
    const int n = model->n;
    link_poses(model, ws, q, 0);
    for (int r = 0; r < 6 * n; r++) {
        J[r] = rtd_zero();
    }
    const rtd_vec3_t P = rtd_v3_add(ws->X0[k].p, rtd_m3_mul_v(&ws->X0[k].R, point));
    for (int j = k; j >= 0; j = model->links[j].parent) {
        const rtd_vec3_t z = rtd_m3_col(&ws->X0[j].R, 2);
        rtd_vec3_t lin = z, ang = rtd_v3_zero();
        if (model->links[j].type == RTD_JOINT_REVOLUTE) {
            lin = rtd_v3_cross(z, rtd_v3_sub(P, ws->X0[j].p));
            ang = z;
        }
        J[0 * n + j] = lin.x;
        J[1 * n + j] = lin.y;
        J[2 * n + j] = lin.z;
        J[3 * n + j] = ang.x;
        J[4 * n + j] = ang.y;
        J[5 * n + j] = ang.z;
    }
}

static inline void tool_jacobian(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *J)
{
    if (model->tool_link >= 0) {
        point_jacobian(model, ws, q, model->tool_link, model->tool_p, J);
    } else {
        point_jacobian(model, ws, q, model->n - 1, rtd_v3_zero(), J);
    }
}

static inline rtd_real_t kinetic_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd)
{
    /* Velocity pass; ws->v_dot holds the origin's velocity v here, not an acceleration. */
    joint_trig(model, ws, q);
    rtd_real_t twice_T = rtd_zero();
    UNROLL for (int i = 0; i < model->n; i++) {
        const rtd_link_t *L = &model->links[i];
        const rtd_real_t c = ws->cos_q[i], s = ws->sin_q[i];
        const rtd_vec3_t p = joint_origin(L, q[i]);
        const int j = L->parent;
        rtd_vec3_t omega = rtd_v3_zero(), v = rtd_v3_zero();
        if (j >= 0) {
            omega = to_link(L, c, s, ws->omega[j]);
            v = to_link(L, c, s, rtd_v3_add(ws->v_dot[j], rtd_v3_cross(ws->omega[j], p)));
        }
        if (L->type == RTD_JOINT_REVOLUTE) {
            omega.z = rtd_add(omega.z, qd[i]);
        } else {
            v.z = rtd_add(v.z, qd[i]);
        }
        ws->omega[i] = omega;
        ws->v_dot[i] = v;
        const rtd_vec3_t v_c = rtd_v3_add(v, rtd_v3_cross(omega, L->com));
        twice_T = rtd_add(twice_T, rtd_mul(L->mass, rtd_v3_dot(v_c, v_c)));
        twice_T = rtd_add(twice_T, rtd_v3_dot(omega, rtd_s3_mul_v(&L->inertia, omega)));
        twice_T = rtd_add(twice_T, rtd_mul(L->armature, rtd_sq(qd[i])));
    }
    return rtd_mul(RTD_K(0.5), twice_T);
}

static inline rtd_real_t potential_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q)
{
    link_poses(model, ws, q, 0);
    rtd_real_t V = rtd_zero();
    UNROLL for (int i = 0; i < model->n; i++) {
        const rtd_pose_t *X = &ws->X0[i];
        const rtd_vec3_t c0 = rtd_v3_add(X->p, rtd_m3_mul_v(&X->R, model->links[i].com));
        V = rtd_sub(V, rtd_mul(model->links[i].mass, rtd_v3_dot(model->gravity, c0)));
    }
    return V;
}

#if !defined(RTD_DYN_KERNELS)
/* ------------------------------------------------------------------ entry points */

/* A table that carries kernels compiled for it (rtd/kernels.h) is computed by them, any other
 * table (a copy of one included) by the algorithms above: CALL(kernel, algorithm, arguments
 * after the model). */
#define CALL(kernel, algorithm, ...)                                                               \
    do {                                                                                           \
        const rtd_kernels_t *const k_ = rtd_kernels_of(model);                                     \
        if (k_) {                                                                                  \
            k_->kernel(model, __VA_ARGS__);                                                        \
        } else {                                                                                   \
            algorithm(model, __VA_ARGS__);                                                         \
        }                                                                                          \
    } while (0)

void rtd_rnea(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const rtd_real_t *qdd, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *tau)
{
    CALL(rnea, inverse_dynamics, ws, q, qd, qdd, f_ext, flags, tau);
}

void rtd_gravity(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *g)
{
    CALL(gravity, gravity_torques, ws, q, g);
}

void rtd_bias(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const unsigned flags, rtd_real_t *h)
{
    CALL(bias, bias_forces, ws, q, qd, flags, h);
}

void rtd_crba(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *M)
{
    CALL(crba, mass_matrix, ws, q, M);
}

void rtd_fd(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
            const rtd_real_t *tau, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *qdd)
{
    CALL(fd, forward_dynamics, ws, q, qd, tau, f_ext, flags, qdd);
}

void rtd_fk(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_pose_t *tool)
{
    CALL(fk, link_poses, ws, q, tool);
}

void rtd_friction(const rtd_model_t *model, const rtd_real_t *qd, rtd_real_t *tau_f) { friction(model, qd, tau_f); }

void rtd_jacobian_point(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const int k,
                        const rtd_vec3_t point, rtd_real_t *J)
{
    point_jacobian(model, ws, q, k, point, J);
}

void rtd_jacobian(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *J)
{
    tool_jacobian(model, ws, q, J);
}

rtd_real_t rtd_kinetic_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd)
{
    return kinetic_energy(model, ws, q, qd);
}

rtd_real_t rtd_potential_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q)
{
    return potential_energy(model, ws, q);
}

#else
/* ------------------------------------------------------------------ kernels of one table */

#if defined(__GNUC__)
#define KERNEL static __attribute__((flatten))
#else
#define KERNEL static
#endif

/*
 * A kernel's workspace: the arrays of one call's intermediate results in a local workspace of the
 * table's size (RTD_DYN_KERNELS_N, from the table's file), which the unrolled code keeps in
 * registers instead of memory. The caller's ws keeps what the API promises there: the link
 * frames of rtd_fk (X0) and aux, which no algorithm touches. p is left NULL: no pass reads it.
 */
#define KERNEL_WS(w, ws)                                                                           \
    rtd_mat3_t w##_W[RTD_DYN_KERNELS_N];                                                           \
    rtd_vec3_t w##_omega[RTD_DYN_KERNELS_N], w##_omega_dot[RTD_DYN_KERNELS_N];                     \
    rtd_vec3_t w##_v_dot[RTD_DYN_KERNELS_N], w##_f[RTD_DYN_KERNELS_N], w##_n[RTD_DYN_KERNELS_N];   \
    rtd_vec3_t w##_hc[RTD_DYN_KERNELS_N];                                                          \
    rtd_sym3_t w##_Ic[RTD_DYN_KERNELS_N];                                                          \
    rtd_real_t w##_mc[RTD_DYN_KERNELS_N], w##_M[RTD_DYN_KERNELS_N * RTD_DYN_KERNELS_N];            \
    rtd_real_t w##_tmp[RTD_DYN_KERNELS_N], w##_cos_q[RTD_DYN_KERNELS_N], w##_sin_q[RTD_DYN_KERNELS_N]; \
    rtd_ws_t w##_ws = { .cap = RTD_DYN_KERNELS_N, .W = w##_W, .omega = w##_omega, .omega_dot = w##_omega_dot, \
                        .v_dot = w##_v_dot, .f = w##_f, .n = w##_n, .mc = w##_mc, .hc = w##_hc, .Ic = w##_Ic, \
                        .X0 = (ws)->X0, .M = w##_M, .tmp = w##_tmp, .aux = (ws)->aux, .cos_q = w##_cos_q, \
                        .sin_q = w##_sin_q };                                                      \
    rtd_ws_t *const w = &w##_ws

/*
 * RTD_KERNELS_DEFINE(sym, constant, table): the kernels `sym` (an rtd_kernels_t) of `table`,
 * computed on `constant`, a static const copy of it in the same file (a static object's
 * initializer is always known to the compiler, an exported one's may be interposed in a shared
 * library). Written by rtd-urdf2c --kernels after its table and `#include "dynamics.c"`.
 */
#define RTD_KERNELS_DEFINE(sym, constant, table)                                                   \
    KERNEL void sym##_rnea(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,  \
                           const rtd_real_t *qdd, const rtd_wrench_t *f_ext, unsigned flags, rtd_real_t *tau) \
    {                                                                                              \
        (void)m;                                                                                   \
        KERNEL_WS(w, ws);                                                                          \
        inverse_dynamics(&(constant), w, q, qd, qdd, f_ext, flags, tau);                           \
    }                                                                                              \
    KERNEL void sym##_gravity(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *g) \
    {                                                                                              \
        (void)m;                                                                                   \
        KERNEL_WS(w, ws);                                                                          \
        gravity_torques(&(constant), w, q, g);                                                     \
    }                                                                                              \
    KERNEL void sym##_bias(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd, \
                           unsigned flags, rtd_real_t *h)                                          \
    {                                                                                              \
        (void)m;                                                                                   \
        KERNEL_WS(w, ws);                                                                          \
        bias_forces(&(constant), w, q, qd, flags, h);                                              \
    }                                                                                              \
    KERNEL void sym##_crba(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *M) \
    {                                                                                              \
        (void)m;                                                                                   \
        KERNEL_WS(w, ws);                                                                          \
        mass_matrix(&(constant), w, q, M);                                                         \
    }                                                                                              \
    KERNEL void sym##_fd(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd, \
                         const rtd_real_t *tau, const rtd_wrench_t *f_ext, unsigned flags, rtd_real_t *qdd) \
    {                                                                                              \
        (void)m;                                                                                   \
        KERNEL_WS(w, ws);                                                                          \
        forward_dynamics(&(constant), w, q, qd, tau, f_ext, flags, qdd);                           \
    }                                                                                              \
    KERNEL void sym##_fk(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, rtd_pose_t *tool) \
    {                                                                                              \
        (void)m;                                                                                   \
        KERNEL_WS(w, ws);                                                                          \
        link_poses(&(constant), w, q, tool);                                                       \
    }                                                                                              \
    const rtd_kernels_t sym = { &(table), sym##_rnea, sym##_gravity, sym##_bias, sym##_crba, sym##_fd, sym##_fk }
#endif
