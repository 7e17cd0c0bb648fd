/*
 * Recursive Newton-Euler inverse dynamics, composite-rigid-body mass matrix, forward dynamics
 * by a tree-sparse L^T D L factorisation, kinematics and energy.
 *
 * One file per algorithm and symbol set, each a part of this one (included below, never compiled
 * alone), so that a table's kernels still see the whole text:
 *   frames.h        joint frames: E Rz(q) applied, never formed; joint origins; friction
 *   newton_euler.h  the lecture's Newton-Euler method, in its symbols (omega, omega_dot, v_dot,
 *                   f, n, tau) and with its equations numbered: rnea, gravity, bias
 *   crba.h          RBDA's (Featherstone's) composite rigid bodies and L^T D L: crba, fd
 *   kinematics.h    link poses, Jacobians, energy
 * This file holds the workspace and the entry points. Every quantity of link i is in link i's
 * coordinates, about link i's origin, unless its name says otherwise.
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

/* ------------------------------------------------------------------ the algorithms */
#define RTD_DYNAMICS_PART_ 1
#include "frames.h"       /* joint frames, friction */
#include "newton_euler.h" /* the lecture: rtd_rnea, rtd_gravity, rtd_bias */
#include "crba.h"         /* RBDA: rtd_crba, rtd_fd */
#include "kinematics.h"   /* rtd_fk, rtd_jacobian*, energy */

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
