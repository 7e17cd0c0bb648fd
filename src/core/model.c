/* Model validation, done once at start-up so that the algorithms need no checks of their own. */
#include <stddef.h>
#include <stdint.h>

#include "rtd/model.h"

const char *rtd_err_str(const int err)
{
    switch (err) {
    case RTD_OK: return "ok";
#define RTD_ERR_CASE_(name, value, text)                                                           \
    case name: return text;
        RTD_ERR_LIST(RTD_ERR_CASE_)
#undef RTD_ERR_CASE_
    default: return "unknown error";
    }
}

/* Relative tolerance of the checks: loose enough for tables printed with a few digits, tight
 * enough to catch a wrong sign or a swapped row. */
#define TOL RTD_K(1e-9 + 1000.0 * RTD_REAL_EPS)

static int finite_v3(const rtd_vec3_t v) { return rtd_isfinite(v.x) && rtd_isfinite(v.y) && rtd_isfinite(v.z); }

static int finite_m3(const rtd_mat3_t *R)
{
    for (int r = 0; r < 3; r++) {
        if (!finite_v3(rtd_v3(R->m[r][0], R->m[r][1], R->m[r][2]))) {
            return 0;
        }
    }
    return 1;
}

static int near(const rtd_real_t a, const rtd_real_t b, const rtd_real_t tol) { return rtd_le(rtd_abs(rtd_sub(a, b)), tol); }

static int is_rotation(const rtd_mat3_t *R)
{
    const rtd_mat3_t Rt = rtd_m3_transpose(R);
    const rtd_mat3_t P = rtd_m3_mul(&Rt, R);
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
            if (!near(P.m[r][c], r == c ? rtd_one() : rtd_zero(), TOL)) {
                return 0;
            }
        }
    }
    /* det = c0 . (c1 x c2) */
    const rtd_real_t det = rtd_v3_dot(rtd_m3_col(R, 0), rtd_v3_cross(rtd_m3_col(R, 1), rtd_m3_col(R, 2)));
    return rtd_gt(det, rtd_zero());
}

/* Positive semi-definite by all principal minors, each allowed a small negative part scaled by
 * the tensor's size (a PSD test by leading minors alone would pass diag(1, 0, -1)). */
static int is_psd(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c, const rtd_real_t xy,
                  const rtd_real_t xz, const rtd_real_t yz)
{
    const rtd_real_t s = rtd_add(rtd_add(rtd_abs(a), rtd_abs(b)), rtd_abs(c));
    const rtd_real_t t1 = rtd_neg(rtd_mul(TOL, s));
    const rtd_real_t t2 = rtd_mul(t1, s);
    const rtd_real_t t3 = rtd_mul(t2, s);
    if (rtd_lt(a, t1) || rtd_lt(b, t1) || rtd_lt(c, t1)) {
        return 0;
    }
    if (rtd_lt(rtd_mdiff(a, b, xy, xy), t2) || rtd_lt(rtd_mdiff(a, c, xz, xz), t2) ||
        rtd_lt(rtd_mdiff(b, c, yz, yz), t2)) {
        return 0;
    }
    const rtd_real_t det = rtd_add(rtd_sub(rtd_mul(a, rtd_mdiff(b, c, yz, yz)), rtd_mul(xy, rtd_mdiff(xy, c, yz, xz))),
                                   rtd_mul(xz, rtd_mdiff(xy, yz, b, xz)));
    return !rtd_lt(det, t3);
}

/* ------------------------------------------------------------------ derived constants */

static rtd_sym3_t second_moment(const rtd_link_t *L)
{
    const rtd_sym3_t *I = &L->inertia;
    const rtd_vec3_t c = L->com, h = rtd_v3_scale(c, L->mass);
    const rtd_real_t half_tr = rtd_mul(RTD_K(0.5), rtd_add(rtd_add(I->xx, I->yy), I->zz));
    rtd_sym3_t J;
    J.xx = rtd_madd(h.x, c.x, rtd_sub(half_tr, I->xx));
    J.yy = rtd_madd(h.y, c.y, rtd_sub(half_tr, I->yy));
    J.zz = rtd_madd(h.z, c.z, rtd_sub(half_tr, I->zz));
    J.xy = rtd_madd(h.x, c.y, rtd_neg(I->xy));
    J.xz = rtd_madd(h.x, c.z, rtd_neg(I->xz));
    J.yz = rtd_madd(h.y, c.z, rtd_neg(I->yz));
    return J;
}

/* The code of E if it is exactly a proper signed permutation, else 0. */
static uint32_t perm_of(const rtd_mat3_t *E)
{
    unsigned row[3], neg[3], used = 0;
    for (int k = 0; k < 3; k++) {
        int found = 0;
        for (int r = 0; r < 3; r++) {
            const rtd_real_t e = E->m[r][k];
            if (rtd_is_zero(e)) {
                continue;
            }
            const int pos = rtd_is_zero(rtd_sub(e, rtd_one())), negv = rtd_is_zero(rtd_add(e, rtd_one()));
            if ((!pos && !negv) || found) {
                return 0;
            }
            found = 1;
            row[k] = (unsigned)r;
            neg[k] = (unsigned)negv;
        }
        if (!found || (used & (1u << row[k]))) {
            return 0;
        }
        used |= 1u << row[k];
    }
    /* proper: the determinant is the permutation's parity times the product of the signs */
    const unsigned odd = (unsigned)((row[0] > row[1]) + (row[0] > row[2]) + (row[1] > row[2]));
    if (((odd + neg[0] + neg[1] + neg[2]) & 1u) != 0) {
        return 0;
    }
    return RTD_PERM(row[0], neg[0], row[1], neg[1], row[2], neg[2]);
}

void rtd_link_derive(rtd_link_t *L)
{
    L->h = rtd_v3_scale(L->com, L->mass);
    L->J = second_moment(L);
    L->perm = perm_of(&L->E);
}

/* Derived constants within rounding of what rtd_link_derive gives (a static table computed them
 * in double, once: a few units of the scalar's last place apart). */
static int derived_ok(const rtd_link_t *L)
{
    if (L->perm != 0 && L->perm != perm_of(&L->E)) {
        return 0;
    }
    const rtd_sym3_t J = second_moment(L), *I = &L->inertia;
    const rtd_vec3_t h = rtd_v3_scale(L->com, L->mass);
    const rtd_real_t c2 = rtd_v3_dot(L->com, L->com);
    const rtd_real_t scale = rtd_add(rtd_mul(rtd_abs(L->mass), rtd_add(c2, rtd_one())),
                                     rtd_add(rtd_add(rtd_abs(I->xx), rtd_abs(I->yy)), rtd_abs(I->zz)));
    const rtd_real_t tol = rtd_madd(TOL, scale, RTD_K(8.0 * RTD_REAL_EPS));
    const rtd_real_t got[9] = { L->h.x, L->h.y, L->h.z, L->J.xx, L->J.yy, L->J.zz, L->J.xy, L->J.xz, L->J.yz };
    const rtd_real_t want[9] = { h.x, h.y, h.z, J.xx, J.yy, J.zz, J.xy, J.xz, J.yz };
    for (int k = 0; k < 9; k++) {
        if (!rtd_isfinite(got[k]) || !near(got[k], want[k], tol)) {
            return 0;
        }
    }
    return 1;
}

static rtd_err_t check_link(const rtd_model_t *model, const int i)
{
    const rtd_link_t *L = &model->links[i];
    if (L->parent < -1 || L->parent >= i) {
        return RTD_E_PARENT;
    }
    if (L->type != RTD_JOINT_REVOLUTE && L->type != RTD_JOINT_PRISMATIC) {
        return RTD_E_JOINT_TYPE;
    }
    const rtd_sym3_t *I = &L->inertia;
    const rtd_real_t scalars[] = { L->mass, I->xx, I->yy, I->zz, I->xy, I->xz, I->yz, L->armature, L->damping,
                                   L->coulomb, L->qd_max, L->tau_max };
    for (unsigned k = 0; k < sizeof scalars / sizeof scalars[0]; k++) {
        if (!rtd_isfinite(scalars[k])) {
            return RTD_E_NOT_FINITE;
        }
    }
    if (!finite_m3(&L->E) || !finite_v3(L->p) || !finite_v3(L->com)) {
        return RTD_E_NOT_FINITE;
    }
    if (!(L->flags & (RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN))) {
        const rtd_real_t lim[] = { L->q_min, L->q_soft_min, L->q_soft_max, L->q_max };
        for (unsigned k = 0; k < 4; k++) {
            if (!rtd_isfinite(lim[k])) {
                return RTD_E_NOT_FINITE;
            }
            if (k > 0 && rtd_lt(lim[k], lim[k - 1])) {
                return RTD_E_LIMITS;
            }
        }
    }
    if (rtd_lt(L->qd_max, rtd_zero()) || rtd_lt(L->tau_max, rtd_zero())) {
        return RTD_E_LIMITS;
    }
    if (!is_rotation(&L->E)) {
        return RTD_E_ROTATION;
    }
    if (rtd_lt(L->mass, rtd_zero())) {
        return RTD_E_MASS;
    }
    if (rtd_lt(L->armature, rtd_zero()) || rtd_lt(L->damping, rtd_zero()) || rtd_lt(L->coulomb, rtd_zero())) {
        return RTD_E_FRICTION;
    }
    if (!derived_ok(L)) {
        return RTD_E_DERIVED;
    }
    return RTD_OK;
}

rtd_err_t rtd_model_check(const rtd_model_t *model, int *bad_link)
{
    int dummy;
    int *const bad = bad_link ? bad_link : &dummy;
    *bad = -1;
    if (model == NULL || model->links == NULL) {
        return RTD_E_ARG;
    }
    const int n = model->n;
    if (n < 1 || n > RTD_MODEL_MAX_N) {
        return RTD_E_TOO_MANY_LINKS;
    }
    if (!finite_v3(model->gravity) || !rtd_isfinite(model->coulomb_v) || !finite_m3(&model->tool_R) ||
        !finite_v3(model->tool_p)) {
        return RTD_E_NOT_FINITE;
    }
    if (!rtd_gt(model->coulomb_v, rtd_zero())) {
        return RTD_E_FRICTION;
    }
    if (model->tool_link < -1 || model->tool_link >= n) {
        return RTD_E_TOOL;
    }
    if (model->tool_link >= 0 && !is_rotation(&model->tool_R)) {
        return RTD_E_ROTATION;
    }
    for (int i = 0; i < n; i++) {
        const rtd_err_t e = check_link(model, i);
        if (e != RTD_OK) {
            *bad = i;
            return e;
        }
    }
    /* Each joint must move something, or M is singular and rtd_fd divides by zero. A joint
     * moves its armature; a prismatic joint also the mass of its subtree (the translation moves
     * all of it); a revolute joint its own link's inertia about the axis, I_zz + m (c_x^2 + c_y^2),
     * which is fixed in the link's frame, or any body further out with mass or inertia (a
     * heuristic there: such a body could stay on the axis). Armature further out loads only its
     * own joint and does not count, nor does inertia without mass on a prismatic joint. No
     * scratch: the subtree is searched for the first body that counts, which on a real table is
     * the next link. */
    for (int i = n - 1; i >= 0; i--) { /* outermost first, so the report names a leaf */
        const rtd_link_t *L = &model->links[i];
        const int prismatic = L->type == RTD_JOINT_PRISMATIC;
        rtd_real_t own = L->armature;
        if (prismatic) {
            own = rtd_add(own, L->mass);
        } else {
            const rtd_real_t r2 = rtd_madd(L->com.x, L->com.x, rtd_mul(L->com.y, L->com.y));
            own = rtd_add(own, rtd_madd(L->mass, r2, L->inertia.zz));
        }
        int moves = rtd_gt(own, rtd_zero());
        for (int k = i + 1; k < n && !moves; k++) {
            const rtd_link_t *B = &model->links[k];
            const rtd_real_t body = prismatic ? B->mass
                                              : rtd_add(B->mass, rtd_add(rtd_add(B->inertia.xx, B->inertia.yy), B->inertia.zz));
            if (!rtd_gt(body, rtd_zero())) {
                continue;
            }
            int a = B->parent;
            while (a > i) {
                a = model->links[a].parent;
            }
            moves = a == i;
        }
        if (!moves) {
            *bad = i;
            return RTD_E_MASSLESS;
        }
    }
    return RTD_OK;
}

rtd_err_t rtd_model_next_warning(const rtd_model_t *model, int *link)
{
    if (model == NULL || model->links == NULL || link == NULL) {
        return RTD_E_ARG;
    }
    for (int i = *link < -1 ? 0 : *link + 1; i < model->n; i++) {
        /* Triangle inequality of the principal moments <=> the second moment of the mass
         * distribution, tr(I)/2 E - I, is positive semi-definite: no eigen-decomposition needed. */
        const rtd_sym3_t *I = &model->links[i].inertia;
        if (!is_psd(I->xx, I->yy, I->zz, I->xy, I->xz, I->yz)) {
            *link = i;
            return RTD_E_INERTIA;
        }
        const rtd_real_t half_tr = rtd_mul(RTD_K(0.5), rtd_add(rtd_add(I->xx, I->yy), I->zz));
        if (!is_psd(rtd_sub(half_tr, I->xx), rtd_sub(half_tr, I->yy), rtd_sub(half_tr, I->zz), rtd_neg(I->xy),
                    rtd_neg(I->xz), rtd_neg(I->yz))) {
            *link = i;
            return RTD_E_TRIANGLE;
        }
    }
    *link = -1;
    return RTD_OK;
}
