/*
 * Recursive Newton-Euler inverse dynamics, composite-rigid-body mass matrix, forward dynamics
 * by a tree-sparse L^T D L factorisation, kinematics and energy.
 *
 * Symbols follow the lecture (omega, omega_dot, v_dot, f_c, n_c, u) in the Newton-Euler passes
 * and RBDA (Featherstone) in the mass-matrix and factorisation code. Every quantity of link i is
 * in link i's coordinates, about link i's origin, unless its name says otherwise.
 */
#include <stdint.h>

#include "rtd/dynamics.h"

#if defined(__GNUC__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

/* ------------------------------------------------------------------ the workspace */

/* Bytes per link of the per-link arrays of RTD_WS_STORAGE. */
#define WS_PER_LINK                                                                                \
    (sizeof(rtd_mat3_t) + 7 * sizeof(rtd_vec3_t) + sizeof(rtd_real_t) + sizeof(rtd_sym3_t) +       \
     sizeof(rtd_pose_t) + 2 * sizeof(rtd_real_t))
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
    w.R = take(&at, N, sizeof *w.R);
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
    *ws = w;
    return RTD_OK;
}

/* ------------------------------------------------------------------ the algorithms */

/* parentRlink and the link origin in parent coordinates for joint value q (rtd/model.h). */
static ALWAYS_INLINE void joint_placement(const rtd_link_t *L, const rtd_real_t q, rtd_mat3_t *R, rtd_vec3_t *p)
{
    if (L->type == RTD_JOINT_REVOLUTE) {
        rtd_real_t s, c;
        rtd_sincos(q, &s, &c);
        *R = rtd_m3_mul_rz(&L->E, c, s);
        *p = L->p;
    } else {
        *R = L->E;
        *p = rtd_v3_axpy(L->p, q, rtd_m3_col(&L->E, 2));
    }
}

static void placements(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q)
{
    for (int i = 0; i < model->n; i++) {
        joint_placement(&model->links[i], q[i], &ws->R[i], &ws->p[i]);
    }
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

void rtd_friction(const rtd_model_t *model, const rtd_real_t *qd, rtd_real_t *tau_f)
{
    for (int i = 0; i < model->n; i++) {
        const rtd_link_t *L = &model->links[i];
        tau_f[i] = rtd_madd(L->damping, qd[i], rtd_mul(L->coulomb, smooth_sign(qd[i], model->coulomb_v)));
    }
}

/*
 * The RNEA proper. has_qd / has_qdd are constants at every call site, so the compiler keeps
 * one specialised copy each for rnea, bias and gravity (the cheap special cases).
 */
static ALWAYS_INLINE void rnea_impl(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q,
                                    const rtd_real_t *qd, const rtd_real_t *qdd, const rtd_wrench_t *f_ext,
                                    const int has_qd, const int has_qdd, rtd_real_t *tau)
{
    const int n = model->n;
    /* Gravity enters once, as an upward acceleration of the base (lecture: 0 v_dot_0 = g'). */
    const rtd_vec3_t v_dot_base = rtd_v3_neg(model->gravity);

    /* Forward iteration: velocities and accelerations from the base outward. */
    for (int i = 0; i < n; i++) {
        const rtd_link_t *L = &model->links[i];
        rtd_mat3_t *const R = &ws->R[i];
        joint_placement(L, q[i], R, &ws->p[i]);
        const rtd_vec3_t u = ws->p[i]; /* lecture's i-1 u_i: parent origin to this origin */
        const int j = L->parent;

        rtd_vec3_t a_p = j < 0 ? v_dot_base : ws->v_dot[j];
        rtd_vec3_t omega_p = rtd_v3_zero(), omega_dot_p = rtd_v3_zero();
        if (j >= 0 && (has_qd || has_qdd)) {
            omega_p = rtd_m3_tmul_v(R, ws->omega[j]); /* parent's omega in this link's coordinates */
            omega_dot_p = ws->omega_dot[j];
            /* acceleration of this origin as a point of the parent body */
            a_p = rtd_v3_add(a_p, rtd_v3_add(rtd_v3_cross(omega_dot_p, u), rtd_v3_cross2(ws->omega[j], u)));
            omega_dot_p = rtd_m3_tmul_v(R, omega_dot_p);
        }
        rtd_vec3_t v_dot = rtd_m3_tmul_v(R, a_p);
        rtd_vec3_t omega = omega_p, omega_dot = omega_dot_p;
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
        ws->omega[i] = omega;
        ws->omega_dot[i] = omega_dot;
        ws->v_dot[i] = v_dot;

        /* Newton and Euler equations at the centre of mass. */
        const rtd_vec3_t u_c = L->com;
        rtd_vec3_t v_dot_c = v_dot, n_c = rtd_v3_zero();
        if (has_qd || has_qdd) {
            v_dot_c = rtd_v3_add(v_dot_c, rtd_v3_add(rtd_v3_cross(omega_dot, u_c), rtd_v3_cross2(omega, u_c)));
            n_c = rtd_v3_add(rtd_s3_mul_v(&L->inertia, omega_dot), rtd_v3_cross(omega, rtd_s3_mul_v(&L->inertia, omega)));
        }
        const rtd_vec3_t f_c = rtd_v3_scale(v_dot_c, L->mass);
        rtd_vec3_t f_i = f_c, n_i = rtd_v3_add(n_c, rtd_v3_cross(u_c, f_c));
        if (f_ext) {
            f_i = rtd_v3_add(f_i, f_ext[i].f);
            n_i = rtd_v3_add(n_i, f_ext[i].n);
        }
        ws->f[i] = f_i;
        ws->n[i] = n_i;
    }

    /* Backward iteration: forces from the outermost links to the base. */
    for (int i = n - 1; i >= 0; i--) {
        const rtd_link_t *L = &model->links[i];
        const rtd_vec3_t f_i = ws->f[i], n_i = ws->n[i]; /* read before tau[i] is stored */
        rtd_real_t tau_i = L->type == RTD_JOINT_REVOLUTE ? n_i.z : f_i.z;
        if (has_qdd) {
            tau_i = rtd_madd(L->armature, qdd[i], tau_i);
        }
        tau[i] = tau_i;
        const int j = L->parent;
        if (j >= 0) {
            const rtd_vec3_t Rf = rtd_m3_mul_v(&ws->R[i], f_i);
            ws->f[j] = rtd_v3_add(ws->f[j], Rf);
            ws->n[j] = rtd_v3_add(ws->n[j], rtd_v3_add(rtd_m3_mul_v(&ws->R[i], n_i), rtd_v3_cross(ws->p[i], Rf)));
        }
    }
}

static void add_friction(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *qd, rtd_real_t *tau)
{
    rtd_friction(model, qd, ws->tmp);
    for (int i = 0; i < model->n; i++) {
        tau[i] = rtd_add(tau[i], ws->tmp[i]);
    }
}

void rtd_rnea(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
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

void rtd_gravity(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *g)
{
    rnea_impl(model, ws, q, 0, 0, 0, 0, 0, g);
}

void rtd_bias(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
              const unsigned flags, rtd_real_t *h)
{
    rtd_rnea(model, ws, q, qd, 0, 0, flags, h);
}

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

/* Composite inertias and the ancestor entries of M (lower triangle: M[i][j], j ancestor of i),
 * RBDA table 6.2 written with 3-vectors. Other entries are left untouched. */
static void crba_lower(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *M)
{
    const int n = model->n;
    placements(model, ws, q);
    for (int i = 0; i < n; i++) {
        const rtd_link_t *L = &model->links[i];
        ws->mc[i] = L->mass;
        ws->hc[i] = rtd_v3_scale(L->com, L->mass);
        const rtd_sym3_t S = rtd_s3_steiner(L->mass, L->com);
        ws->Ic[i] = rtd_s3_add(&L->inertia, &S);
    }
    for (int i = n - 1; i >= 0; i--) {
        const rtd_link_t *L = &model->links[i];
        const int revolute = L->type == RTD_JOINT_REVOLUTE;
        const int j0 = L->parent;
        if (j0 >= 0) { /* fold the composite body i into its parent */
            const rtd_mat3_t *R = &ws->R[i];
            const rtd_vec3_t p = ws->p[i];
            const rtd_vec3_t Rh = rtd_m3_mul_v(R, ws->hc[i]);
            const rtd_sym3_t I_rot = rtd_s3_rotate(R, &ws->Ic[i]);
            const rtd_sym3_t I_shift = sym_cross(p, rtd_v3_axpy(Rh, rtd_mul(RTD_K(0.5), ws->mc[i]), p));
            const rtd_sym3_t I_i = rtd_s3_add(&I_rot, &I_shift);
            ws->Ic[j0] = rtd_s3_add(&ws->Ic[j0], &I_i);
            ws->hc[j0] = rtd_v3_add(ws->hc[j0], rtd_v3_axpy(Rh, ws->mc[i], p));
            ws->mc[j0] = rtd_add(ws->mc[j0], ws->mc[i]);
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
        for (int j = i; model->links[j].parent >= 0; j = model->links[j].parent) {
            F_f = rtd_m3_mul_v(&ws->R[j], F_f);
            F_n = rtd_v3_add(rtd_m3_mul_v(&ws->R[j], F_n), rtd_v3_cross(ws->p[j], F_f));
            const int k = model->links[j].parent;
            M[i * n + k] = model->links[k].type == RTD_JOINT_REVOLUTE ? F_n.z : F_f.z;
        }
    }
}

void rtd_crba(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *M)
{
    const int n = model->n;
    for (int k = 0; k < n * n; k++) {
        M[k] = rtd_zero();
    }
    crba_lower(model, ws, q, M);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < i; j++) {
            M[j * n + i] = M[i * n + j];
        }
    }
}

void rtd_fd(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
            const rtd_real_t *tau, const rtd_wrench_t *f_ext, const unsigned flags, rtd_real_t *qdd)
{
    const int n = model->n;
    const rtd_link_t *const links = model->links;
    rtd_real_t *const H = ws->M;

    /* qdd holds the right-hand side tau - bias until the solve overwrites it in place. */
    rtd_rnea(model, ws, q, qd, 0, f_ext, flags, qdd);
    for (int i = 0; i < n; i++) {
        qdd[i] = rtd_sub(tau[i], qdd[i]);
    }
    crba_lower(model, ws, q, H);

    /* H = L^T D L in place (RBDA table 6.3): L in the strict lower ancestor entries, D on the
     * diagonal. Only ancestor entries are read or written, so fill-in stays within the tree. */
    for (int k = n - 1; k >= 0; k--) {
        for (int i = links[k].parent; i >= 0; i = links[i].parent) {
            const rtd_real_t a = rtd_div(H[k * n + i], H[k * n + k]);
            for (int j = i; j >= 0; j = links[j].parent) {
                H[i * n + j] = rtd_sub(H[i * n + j], rtd_mul(a, H[k * n + j]));
            }
            H[k * n + i] = a;
        }
    }
    /* qdd = L^-1 D^-1 L^-T (tau - bias) (RBDA table 6.5). */
    for (int k = n - 1; k >= 0; k--) {
        for (int j = links[k].parent; j >= 0; j = links[j].parent) {
            qdd[j] = rtd_sub(qdd[j], rtd_mul(H[k * n + j], qdd[k]));
        }
    }
    for (int k = 0; k < n; k++) {
        qdd[k] = rtd_div(qdd[k], H[k * n + k]);
    }
    for (int i = 0; i < n; i++) {
        for (int j = links[i].parent; j >= 0; j = links[j].parent) {
            qdd[i] = rtd_sub(qdd[i], rtd_mul(H[i * n + j], qdd[j]));
        }
    }
}

void rtd_fk(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_pose_t *tool)
{
    for (int i = 0; i < model->n; i++) {
        rtd_mat3_t R;
        rtd_vec3_t p;
        joint_placement(&model->links[i], q[i], &R, &p);
        const int j = model->links[i].parent;
        if (j < 0) {
            ws->X0[i].R = R;
            ws->X0[i].p = p;
        } else {
            ws->X0[i].R = rtd_m3_mul(&ws->X0[j].R, &R);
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

void rtd_jacobian_point(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const int k,
                        const rtd_vec3_t point, rtd_real_t *J)
{
    const int n = model->n;
    rtd_fk(model, ws, q, 0);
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

void rtd_jacobian(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, rtd_real_t *J)
{
    if (model->tool_link >= 0) {
        rtd_jacobian_point(model, ws, q, model->tool_link, model->tool_p, J);
    } else {
        rtd_jacobian_point(model, ws, q, model->n - 1, rtd_v3_zero(), J);
    }
}

rtd_real_t rtd_kinetic_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd)
{
    /* Velocity pass; ws->v_dot holds the origin's velocity v here, not an acceleration. */
    rtd_real_t twice_T = rtd_zero();
    for (int i = 0; i < model->n; i++) {
        const rtd_link_t *L = &model->links[i];
        rtd_mat3_t R;
        rtd_vec3_t p;
        joint_placement(L, q[i], &R, &p);
        const int j = L->parent;
        rtd_vec3_t omega = rtd_v3_zero(), v = rtd_v3_zero();
        if (j >= 0) {
            omega = rtd_m3_tmul_v(&R, ws->omega[j]);
            v = rtd_m3_tmul_v(&R, rtd_v3_add(ws->v_dot[j], rtd_v3_cross(ws->omega[j], p)));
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

rtd_real_t rtd_potential_energy(const rtd_model_t *model, rtd_ws_t *ws, const rtd_real_t *q)
{
    rtd_fk(model, ws, q, 0);
    rtd_real_t V = rtd_zero();
    for (int i = 0; i < model->n; i++) {
        const rtd_pose_t *X = &ws->X0[i];
        const rtd_vec3_t c0 = rtd_v3_add(X->p, rtd_m3_mul_v(&X->R, model->links[i].com));
        V = rtd_sub(V, rtd_mul(model->links[i].mass, rtd_v3_dot(model->gravity, c0)));
    }
    return V;
}
