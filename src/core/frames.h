/*
 * src/core/frames.h - joint frames: a link's rotation E Rz(q) applied, never formed; the joint
 * origin; the sines and cosines of a call; joint friction.
 *
 * A part of dynamics.c (see its header): included by it, after the joint frames, never
 * compiled alone. Static functions only.
 */
#if !defined(RTD_DYNAMICS_PART_)
#error "a part of src/core/dynamics.c: included by it, never alone"
#endif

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
