/*
 * src/core/crba.h - the mass matrix by composite rigid bodies and forward dynamics by its
 * tree-sparse L^T D L factorisation, in RBDA's (Featherstone's) terms: composite inertias
 * I^c, the momentum F of a unit joint rate, H = L^T D L.
 *
 * A part of dynamics.c (see its header): included by it, after the joint frames, never
 * compiled alone. Static functions only.
 */
#if !defined(RTD_DYNAMICS_PART_)
#error "a part of src/core/dynamics.c: included by it, never alone"
#endif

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
