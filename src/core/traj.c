/*
 * Quintic Hermite segments through waypoints; knot velocities from the C2 cubic spline.
 *
 * Peaks of a polynomial on [0, h] are found without square roots or closed-form cubics: the
 * derivative chain snap -> jerk -> acceleration -> velocity is walked upward, the roots of each
 * derivative split [0, h] into pieces on which the next function is monotone, and a fixed
 * number of bisection steps finds its root in each piece that changes sign. This is exact up to
 * the bisection width and has no degenerate cases (a vanishing leading coefficient only means
 * fewer pieces).
 */
#include "rtd/traj.h"

#define BISECT_STEPS 36 /* 2^-36 h: below 1e-10 of a segment */
#define MAX_BRK 7       /* 0, h and at most 5 interior roots of a quintic's derivative */

static rtd_real_t horner(const rtd_real_t *c, const int d, const rtd_real_t x)
{
    rtd_real_t y = c[d];
    for (int k = d - 1; k >= 0; k--) {
        y = rtd_madd(y, x, c[k]);
    }
    return y;
}

/* 1..5 as reals, folded at compile time (no int-to-real conversion at run time). */
static const rtd_real_t small_int[6] = { RTD_C(0.0), RTD_C(1.0), RTD_C(2.0), RTD_C(3.0), RTD_C(4.0), RTD_C(5.0) };

static void derive(const rtd_real_t *c, const int d, rtd_real_t *out)
{
    for (int k = 0; k < d; k++) {
        out[k] = rtd_mul(small_int[k + 1], c[k + 1]);
    }
}

static int sign_of(const rtd_real_t y) { return rtd_lt(y, rtd_zero()) ? -1 : (rtd_gt(y, rtd_zero()) ? 1 : 0); }

/*
 * Roots of c (degree d) on [0, h], given the sorted breakpoints brk[0..nb-1] (0 first, h last)
 * between which c is monotone. Writes the breakpoints of the next level: 0, the roots found in
 * increasing order, h. Returns their count.
 */
static int next_breaks(const rtd_real_t *c, const int d, const rtd_real_t *brk, const int nb, rtd_real_t *out)
{
    int no = 0;
    out[no++] = brk[0];
    for (int k = 0; k + 1 < nb; k++) {
        rtd_real_t lo = brk[k], hi = brk[k + 1];
        const int slo = sign_of(horner(c, d, lo));
        const int shi = sign_of(horner(c, d, hi));
        if (slo == 0 || shi == 0 || slo == shi) {
            continue; /* no crossing inside (a root at a breakpoint is already a breakpoint) */
        }
        for (int it = 0; it < BISECT_STEPS; it++) {
            const rtd_real_t mid = rtd_mul(RTD_K(0.5), rtd_add(lo, hi));
            if (sign_of(horner(c, d, mid)) == slo) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if (no < MAX_BRK - 1) {
            out[no++] = rtd_mul(RTD_K(0.5), rtd_add(lo, hi));
        }
    }
    out[no++] = brk[nb - 1];
    return no;
}

typedef struct {
    rtd_real_t v_peak, a_peak, q_lo, q_hi;
} peaks_t;

/* Peaks of one joint's quintic c over [0, h]. with_q: also the position range. */
static peaks_t segment_peaks(const rtd_real_t *c, const rtd_real_t h, const int with_q)
{
    rtd_real_t V[5], A[4], J[3], K[2];
    derive(c, 5, V);
    derive(V, 4, A);
    derive(A, 3, J);
    derive(J, 2, K);
    rtd_real_t bK[MAX_BRK], bJ[MAX_BRK], bA[MAX_BRK], bV[MAX_BRK];
    int nK = 0;
    bK[nK++] = rtd_zero();
    if (!rtd_is_zero(K[1])) { /* the snap's root */
        const rtd_real_t x = rtd_neg(rtd_div(K[0], K[1]));
        if (rtd_gt(x, rtd_zero()) && rtd_lt(x, h)) {
            bK[nK++] = x;
        }
    }
    bK[nK++] = h;
    const int nJ = next_breaks(J, 2, bK, nK, bJ);
    const int nA = next_breaks(A, 3, bJ, nJ, bA);
    peaks_t pk;
    pk.v_peak = pk.a_peak = rtd_zero();
    for (int k = 0; k < nJ; k++) {
        pk.a_peak = rtd_max(pk.a_peak, rtd_abs(horner(A, 3, bJ[k])));
    }
    for (int k = 0; k < nA; k++) {
        pk.v_peak = rtd_max(pk.v_peak, rtd_abs(horner(V, 4, bA[k])));
    }
    pk.q_lo = pk.q_hi = c[0];
    if (with_q) {
        const int nV = next_breaks(V, 4, bA, nA, bV);
        for (int k = 0; k < nV; k++) {
            const rtd_real_t q = horner(c, 5, bV[k]);
            pk.q_lo = rtd_min(pk.q_lo, q);
            pk.q_hi = rtd_max(pk.q_hi, q);
        }
    }
    return pk;
}

/* Quintic Hermite on [0, h] from (p0, v0, a0) to (p1, v1, a1). */
static void quintic(rtd_real_t *c, const rtd_real_t p0, const rtd_real_t v0, const rtd_real_t a0,
                    const rtd_real_t p1, const rtd_real_t v1, const rtd_real_t a1, const rtd_real_t h)
{
    const rtd_real_t D = rtd_sub(p1, p0);
    const rtd_real_t h2 = rtd_sq(h), h3 = rtd_mul(h2, h);
    const rtd_real_t two_h3 = rtd_add(h3, h3), two_h4 = rtd_mul(two_h3, h), two_h5 = rtd_mul(two_h4, h);
    c[0] = p0;
    c[1] = v0;
    c[2] = rtd_mul(RTD_K(0.5), a0);
    /* c3 = (20 D - (8 v1 + 12 v0) h - (3 a0 - a1) h^2) / (2 h^3) */
    rtd_real_t num = rtd_mul(RTD_K(20.0), D);
    num = rtd_sub(num, rtd_mul(rtd_madd(RTD_K(8.0), v1, rtd_mul(RTD_K(12.0), v0)), h));
    num = rtd_sub(num, rtd_mul(rtd_sub(rtd_mul(RTD_K(3.0), a0), a1), h2));
    c[3] = rtd_div(num, two_h3);
    /* c4 = (-30 D + (14 v1 + 16 v0) h + (3 a0 - 2 a1) h^2) / (2 h^4) */
    num = rtd_mul(RTD_K(-30.0), D);
    num = rtd_add(num, rtd_mul(rtd_madd(RTD_K(14.0), v1, rtd_mul(RTD_K(16.0), v0)), h));
    num = rtd_add(num, rtd_mul(rtd_sub(rtd_mul(RTD_K(3.0), a0), rtd_mul(RTD_K(2.0), a1)), h2));
    c[4] = rtd_div(num, two_h4);
    /* c5 = (12 D - 6 (v1 + v0) h + (a1 - a0) h^2) / (2 h^5) */
    num = rtd_mul(RTD_K(12.0), D);
    num = rtd_sub(num, rtd_mul(rtd_mul(RTD_K(6.0), rtd_add(v1, v0)), h));
    num = rtd_add(num, rtd_mul(rtd_sub(a1, a0), h2));
    c[5] = rtd_div(num, two_h5);
}

void rtd_traj_hold(rtd_traj_t *tr, const int n, const rtd_real_t *q)
{
    tr->n = (uint16_t)n;
    tr->n_seg = 0;
    tr->t = rtd_zero();
    tr->duration = rtd_zero();
    for (int j = 0; j < n; j++) {
        tr->q_hold[j] = q[j];
    }
}

/* Knot position k (0 = start) of joint j. */
static rtd_real_t knot(const rtd_real_t *q0, const rtd_real_t *wp, const int n, const int k, const int j)
{
    return k == 0 ? q0[j] : wp[(k - 1) * n + j];
}

/* Velocities at the interior knots from the clamped C2 cubic spline (Thomas algorithm), and the
 * spline's accelerations there; writes c[1] and c[2] of every segment but the start's. */
static void spline_knots(rtd_traj_t *tr, const int n, const rtd_real_t *q0, const rtd_real_t *qd0,
                         const rtd_real_t *wp, const int m, const rtd_real_t *h)
{
    rtd_real_t cp[RTD_TRAJ_MAX_WP + 1], dp[RTD_TRAJ_MAX_WP + 1], v[RTD_TRAJ_MAX_WP + 1];
    for (int j = 0; j < n; j++) {
        v[0] = qd0[j];
        v[m] = rtd_zero();
        /* knot k (1..m-1): hR v[k-1] + 2 (hL + hR) v[k] + hL v[k+1] = rhs */
        for (int k = 1; k < m; k++) {
            const rtd_real_t hL = h[k - 1], hR = h[k];
            const rtd_real_t sL = rtd_div(rtd_sub(knot(q0, wp, n, k, j), knot(q0, wp, n, k - 1, j)), hL);
            const rtd_real_t sR = rtd_div(rtd_sub(knot(q0, wp, n, k + 1, j), knot(q0, wp, n, k, j)), hR);
            rtd_real_t rhs = rtd_mul(RTD_K(3.0), rtd_madd(hR, sL, rtd_mul(hL, sR)));
            const rtd_real_t sub = k > 1 ? hR : rtd_zero();
            const rtd_real_t sup = k < m - 1 ? hL : rtd_zero();
            if (k == 1) {
                rhs = rtd_sub(rhs, rtd_mul(hR, v[0]));
            }
            /* v[m] = 0 contributes nothing to the last row */
            const rtd_real_t diag = rtd_mul(RTD_K(2.0), rtd_add(hL, hR));
            const rtd_real_t den = k > 1 ? rtd_sub(diag, rtd_mul(sub, cp[k - 1])) : diag;
            cp[k] = rtd_div(sup, den);
            dp[k] = k > 1 ? rtd_div(rtd_sub(rhs, rtd_mul(sub, dp[k - 1])), den) : rtd_div(rhs, den);
        }
        for (int k = m - 1; k >= 1; k--) {
            v[k] = k < m - 1 ? rtd_sub(dp[k], rtd_mul(cp[k], v[k + 1])) : dp[k];
        }
        for (int k = 1; k < m; k++) {
            /* the cubic of segment k at its start: (6 s - 4 v_k - 2 v_k+1) / h */
            const rtd_real_t s = rtd_div(rtd_sub(knot(q0, wp, n, k + 1, j), knot(q0, wp, n, k, j)), h[k]);
            const rtd_real_t a = rtd_div(rtd_sub(rtd_mul(RTD_K(6.0), s), rtd_madd(RTD_K(4.0), v[k], rtd_mul(RTD_K(2.0), v[k + 1]))), h[k]);
            tr->seg[k].c[j][1] = v[k];
            tr->seg[k].c[j][2] = rtd_mul(RTD_K(0.5), a);
        }
    }
}

/* Rest-to-rest quintic: peak speed 15/8 D/h, peak acceleration 10/sqrt(3) D/h^2. */
static rtd_real_t min_duration(const rtd_real_t D, const rtd_real_t vmax, const rtd_real_t amax)
{
    const rtd_real_t d = rtd_abs(D);
    const rtd_real_t hv = rtd_div(rtd_mul(RTD_K(1.875), d), vmax);
    const rtd_real_t ha = rtd_sqrt(rtd_div(rtd_mul(RTD_K(5.773502691896258), d), amax));
    return rtd_max(hv, ha);
}

#define H_FLOOR RTD_K(0.01)     /* shortest segment, s */
#define H_MAX RTD_K(3600.0)     /* longest segment, s */
#define LIMIT_TOL RTD_K(1.000001)

/* A plan's inputs, as rtd_traj_plan takes them. */
typedef struct {
    int n, m;
    const rtd_real_t *q0, *qd0, *qdd0, *wp;
    const rtd_traj_limits_t *lim;
} plan_in_t;

/* The start state, joint by joint: finite, then its velocity and acceleration inside the limits. */
static rtd_err_t check_start(const plan_in_t *P)
{
    for (int j = 0; j < P->n; j++) {
        if (!rtd_isfinite(P->q0[j]) || !rtd_isfinite(P->qd0[j]) || !rtd_isfinite(P->qdd0[j])) {
            return RTD_E_NOT_FINITE;
        }
        if (rtd_gt(rtd_abs(P->qd0[j]), rtd_mul(P->lim->qd_max[j], LIMIT_TOL)) ||
            rtd_gt(rtd_abs(P->qdd0[j]), rtd_mul(P->lim->qdd_max[j], LIMIT_TOL))) {
            return RTD_E_LIMITS;
        }
    }
    return RTD_OK;
}

/* The waypoints in memory order: each finite and inside its joint's position limits. */
static rtd_err_t check_waypoints(const plan_in_t *P)
{
    for (int k = 0; k < P->m * P->n; k++) {
        if (!rtd_isfinite(P->wp[k])) {
            return RTD_E_NOT_FINITE;
        }
        const int j = k % P->n;
        if (rtd_lt(P->wp[k], P->lim->q_min[j]) || rtd_gt(P->wp[k], P->lim->q_max[j])) {
            return RTD_E_LIMITS;
        }
    }
    return RTD_OK;
}

/* The first durations: per segment the slowest joint's rest-to-rest time, at least H_FLOOR. */
static void first_durations(const plan_in_t *P, rtd_real_t *h)
{
    for (int k = 0; k < P->m; k++) {
        h[k] = H_FLOOR;
        for (int j = 0; j < P->n; j++) {
            const rtd_real_t D = rtd_sub(knot(P->q0, P->wp, P->n, k + 1, j), knot(P->q0, P->wp, P->n, k, j));
            h[k] = rtd_max(h[k], min_duration(D, P->lim->qd_max[j], P->lim->qdd_max[j]));
        }
    }
}

/* Segment k's quintic of joint j, from its knots' velocities and accelerations (the next
 * segment's start, still the spline's); *worst takes the stretch factor it asks for. */
static rtd_err_t fit_segment(rtd_traj_t *tr, const plan_in_t *P, const rtd_real_t *h, const int k, const int j,
                             rtd_real_t *worst)
{
    rtd_real_t *c = tr->seg[k].c[j];
    const rtd_real_t v1 = k + 1 < P->m ? tr->seg[k + 1].c[j][1] : rtd_zero();
    const rtd_real_t a1 = k + 1 < P->m ? rtd_add(tr->seg[k + 1].c[j][2], tr->seg[k + 1].c[j][2]) : rtd_zero();
    const rtd_real_t p0 = knot(P->q0, P->wp, P->n, k, j), p1 = knot(P->q0, P->wp, P->n, k + 1, j);
    quintic(c, p0, c[1], rtd_add(c[2], c[2]), p1, v1, a1, h[k]);
    for (int i = 0; i < 6; i++) {
        if (!rtd_isfinite(c[i])) {
            return RTD_E_LIMITS; /* durations beyond what the scalar can carry */
        }
    }
    const peaks_t pk = segment_peaks(c, h[k], 0);
    if (!rtd_isfinite(pk.v_peak) || !rtd_isfinite(pk.a_peak)) {
        return RTD_E_LIMITS;
    }
    *worst = rtd_max(*worst, rtd_div(pk.v_peak, P->lim->qd_max[j]));
    *worst = rtd_max(*worst, rtd_sqrt(rtd_div(pk.a_peak, P->lim->qdd_max[j])));
    return RTD_OK;
}

/* One round: every segment for the durations h; *worst: the stretch factor that the worst
 * joint asks for. */
static rtd_err_t fit_round(rtd_traj_t *tr, const plan_in_t *P, const rtd_real_t *h, rtd_real_t *worst)
{
    for (int j = 0; j < P->n; j++) {
        tr->seg[0].c[j][1] = P->qd0[j];
        tr->seg[0].c[j][2] = rtd_mul(RTD_K(0.5), P->qdd0[j]);
    }
    spline_knots(tr, P->n, P->q0, P->qd0, P->wp, P->m, h);
    *worst = rtd_zero();
    for (int k = 0; k < P->m; k++) {
        tr->seg[k].h = h[k];
        for (int j = 0; j < P->n; j++) {
            const rtd_err_t err = fit_segment(tr, P, h, k, j, worst);
            if (err != RTD_OK) {
                return err;
            }
        }
    }
    return RTD_OK;
}

/* Every joint's path (not only the knots) inside its position limits. */
static rtd_err_t check_path(const rtd_traj_t *tr, const plan_in_t *P, const rtd_real_t *h)
{
    for (int k = 0; k < P->m; k++) {
        for (int j = 0; j < P->n; j++) {
            const peaks_t pk = segment_peaks(tr->seg[k].c[j], h[k], 1);
            if (rtd_lt(pk.q_lo, P->lim->q_min[j]) || rtd_gt(pk.q_hi, P->lim->q_max[j])) {
                return RTD_E_LIMITS;
            }
        }
    }
    return RTD_OK;
}

/* An accepted plan: time zero, its duration, and the end position to hold. */
static void finish(rtd_traj_t *tr, const plan_in_t *P, const rtd_real_t *h)
{
    tr->t = rtd_zero();
    tr->duration = rtd_zero();
    for (int k = 0; k < P->m; k++) {
        tr->duration = rtd_add(tr->duration, h[k]);
    }
    for (int j = 0; j < P->n; j++) {
        tr->q_hold[j] = P->wp[(P->m - 1) * P->n + j];
    }
}

/* Pure time scaling would need exactly `worst`; the fixed start velocity and acceleration make
 * it approximate, so stretch a little more, at least 2 % and at most 4 times per round. A
 * start velocity that the quintic overshoots by more than the limit cannot be fixed by
 * stretching (the overshoot tends to a multiple of the start velocity): the durations then
 * pass H_MAX and the plan is refused. */
static rtd_err_t stretch(rtd_real_t *h, const int m, const rtd_real_t worst)
{
    const rtd_real_t factor = rtd_clamp(rtd_mul(worst, RTD_K(1.01)), RTD_K(1.02), RTD_K(4.0));
    for (int k = 0; k < m; k++) {
        h[k] = rtd_mul(h[k], factor);
        if (rtd_gt(h[k], H_MAX)) {
            return RTD_E_LIMITS;
        }
    }
    return RTD_OK;
}

rtd_err_t rtd_traj_plan(rtd_traj_t *tr, const int n, const rtd_real_t *q0, const rtd_real_t *qd0,
                        const rtd_real_t *qdd0, const rtd_real_t *wp, const int m, const rtd_traj_limits_t *lim)
{
    if (n < 1 || n > RTD_MAX_JOINTS || m < 1 || m > RTD_TRAJ_MAX_WP) {
        return RTD_E_ARG;
    }
    const plan_in_t P = { n, m, q0, qd0, qdd0, wp, lim };
    rtd_err_t err = check_start(&P);
    if (err == RTD_OK) {
        err = check_waypoints(&P);
    }
    if (err != RTD_OK) {
        return err;
    }
    rtd_real_t h[RTD_TRAJ_MAX_WP];
    first_durations(&P, h);
    tr->n = (uint16_t)n;
    tr->n_seg = (uint16_t)m;
    for (int iter = 0; iter < RTD_TRAJ_MAX_ITER; iter++) {
        rtd_real_t worst;
        err = fit_round(tr, &P, h, &worst);
        if (err != RTD_OK) {
            return err;
        }
        if (rtd_le(worst, LIMIT_TOL)) {
            err = check_path(tr, &P, h);
            if (err == RTD_OK) {
                finish(tr, &P, h);
            }
            return err;
        }
        err = stretch(h, m, worst);
        if (err != RTD_OK) {
            return err;
        }
    }
    return RTD_E_LIMITS;
}

void rtd_traj_sample(const rtd_traj_t *tr, const rtd_real_t t, rtd_real_t *q, rtd_real_t *qd, rtd_real_t *qdd)
{
    const int n = tr->n;
    rtd_real_t tau = rtd_max(t, rtd_zero());
    int k = 0;
    while (k < tr->n_seg && rtd_gt(tau, tr->seg[k].h)) {
        tau = rtd_sub(tau, tr->seg[k].h);
        k++;
    }
    for (int j = 0; j < n; j++) {
        if (k >= tr->n_seg) { /* after the end, or a hold */
            if (q) q[j] = tr->q_hold[j];
            if (qd) qd[j] = rtd_zero();
            if (qdd) qdd[j] = rtd_zero();
            continue;
        }
        const rtd_real_t *c = tr->seg[k].c[j];
        rtd_real_t V[5], A[4];
        derive(c, 5, V);
        derive(V, 4, A);
        if (q) q[j] = horner(c, 5, tau);
        if (qd) qd[j] = horner(V, 4, tau);
        if (qdd) qdd[j] = horner(A, 3, tau);
    }
}

void rtd_traj_advance(rtd_traj_t *tr, const rtd_real_t dt)
{
    tr->t = rtd_min(rtd_add(tr->t, dt), rtd_add(tr->duration, RTD_K(1.0)));
}

int rtd_traj_done(const rtd_traj_t *tr) { return tr->n_seg == 0 || rtd_ge(tr->t, tr->duration); }

rtd_err_t rtd_traj_replan(rtd_traj_t *next, const rtd_traj_t *cur, const rtd_real_t *wp, const int m,
                          const rtd_traj_limits_t *lim)
{
    /* rtd_traj_plan reads its start state from next's q0.. and never writes them */
    rtd_traj_sample(cur, cur->t, next->q0, next->qd0, next->qdd0);
    return rtd_traj_plan(next, cur->n, next->q0, next->qd0, next->qdd0, wp, m, lim);
}

void rtd_traj_peaks(const rtd_traj_t *tr, const int j, rtd_real_t *v_peak, rtd_real_t *a_peak, rtd_real_t *q_lo,
                    rtd_real_t *q_hi)
{
    peaks_t all;
    all.v_peak = all.a_peak = rtd_zero();
    all.q_lo = all.q_hi = tr->n_seg ? tr->seg[0].c[j][0] : tr->q_hold[j];
    for (int k = 0; k < tr->n_seg; k++) {
        const peaks_t pk = segment_peaks(tr->seg[k].c[j], tr->seg[k].h, 1);
        all.v_peak = rtd_max(all.v_peak, pk.v_peak);
        all.a_peak = rtd_max(all.a_peak, pk.a_peak);
        all.q_lo = rtd_min(all.q_lo, pk.q_lo);
        all.q_hi = rtd_max(all.q_hi, pk.q_hi);
    }
    if (v_peak) *v_peak = all.v_peak;
    if (a_peak) *a_peak = all.a_peak;
    if (q_lo) *q_lo = all.q_lo;
    if (q_hi) *q_hi = all.q_hi;
}
