/*
 * rtd/traj.h - joint trajectories: quintic point to point and C2 splines through waypoints.
 *
 * A trajectory is a chain of segments; each segment holds, per joint, a quintic polynomial
 *   x(tau) = c0 + c1 tau + ... + c5 tau^5,  tau in [0, duration]
 * fitted to position, velocity and acceleration at both ends (quintic Hermite), so position,
 * velocity and acceleration are continuous across segments by construction.
 *
 * Planning (rtd_traj_plan) from the start state (q0, qd0, qdd0) through m waypoints, ending at
 * rest (velocity and acceleration zero) on the last one:
 *  1. segment durations from the rest-to-rest quintic bounds of each joint's distance
 *     (peak speed 15/8 D/h, peak acceleration 10/sqrt(3) D/h^2), the slowest joint sets h;
 *  2. velocities at interior waypoints from the C2 cubic spline through the waypoints with
 *     clamped end slopes qd0 and 0 (a tridiagonal solve per joint); accelerations at interior
 *     waypoints from the same spline (continuous there); the start keeps qdd0, the end is 0.
 *     Interior segments therefore reproduce the cubic spline exactly; the first and last differ
 *     only to meet the start acceleration and the rest at the end;
 *  3. the exact peak |velocity| and |acceleration| of every segment (extremes at the roots of
 *     the next derivative, found in closed form for the quadratic and by bisection on monotone
 *     pieces for the cubic and quartic) against the limits; every duration is stretched by the
 *     worst ratio and steps 2-3 repeat (at most RTD_TRAJ_MAX_ITER times);
 *  4. the path (the extremes of position, same method) must stay inside [q_min, q_max].
 * Point to point is the case m = 1. Replacing a running trajectory without a jump: sample the
 * running one now and plan the new one from that state (rtd_traj_replan does both).
 *
 * Memory: the caller's rtd_traj_t (about 6 KiB per segment-set of 16 joints x 16 segments in
 * double: sizeof(rtd_traj_t)); no heap; no recursion. Planning is bounded:
 * O(RTD_TRAJ_MAX_ITER m n) polynomial root searches of fixed length. Sampling is O(n).
 * Thread safety: none per object.
 */
#ifndef RTD_TRAJ_H
#define RTD_TRAJ_H

#include <stdint.h>

#include "rtd/err.h"
#include "rtd/joints.h"
#include "rtd/model.h"

#define RTD_TRAJ_MAX_WP 16   /* waypoints (= segments) per trajectory */
#define RTD_TRAJ_MAX_ITER 40 /* duration-stretching rounds of the planner */

typedef struct {
    rtd_real_t h;                    /* duration, s (> 0) */
    rtd_real_t c[RTD_MAX_JOINTS][6];  /* per joint, coefficients in rad (m) and s */
} rtd_traj_seg_t;

typedef struct {
    uint16_t n;                      /* joints */
    uint16_t n_seg;                  /* 0: hold q_hold */
    rtd_real_t t;                    /* time since the start, s (advanced by rtd_traj_advance) */
    rtd_real_t duration;             /* sum of the segment durations, s */
    rtd_real_t q_hold[RTD_MAX_JOINTS];/* the end position (held after the end) */
    rtd_traj_seg_t seg[RTD_TRAJ_MAX_WP];
    /* the start state rtd_traj_replan samples into (per joint, so no stack grows with it) */
    rtd_real_t q0[RTD_MAX_JOINTS], qd0[RTD_MAX_JOINTS], qdd0[RTD_MAX_JOINTS];
} rtd_traj_t;

/* Per-joint limits of a plan. */
typedef struct {
    rtd_real_t q_min[RTD_MAX_JOINTS], q_max[RTD_MAX_JOINTS]; /* waypoints and path, rad (m) */
    rtd_real_t qd_max[RTD_MAX_JOINTS];                        /* > 0 */
    rtd_real_t qdd_max[RTD_MAX_JOINTS];                       /* > 0 */
} rtd_traj_limits_t;

/* A trajectory that stays at q (n joints), t = 0. */
void rtd_traj_hold(rtd_traj_t *tr, int n, const rtd_real_t *q);

/*
 * Plan from (q0, qd0, qdd0) through m waypoints wp (m x n, row-major), ending at rest.
 * Returns RTD_OK, or (tr's contents then undefined: plan into a spare and swap on success, as
 * the control step does):
 *   RTD_E_ARG         n or m out of range
 *   RTD_E_NOT_FINITE  a waypoint or the start state is not finite
 *   RTD_E_LIMITS      a waypoint outside [q_min, q_max]; |qd0| or |qdd0| above the limits;
 *                     the path leaves the position limits; or no duration found in
 *                     RTD_TRAJ_MAX_ITER rounds or below one hour per segment (a start
 *                     velocity that every quintic to the waypoint overshoots beyond the
 *                     limit: stretching cannot help); never a non-finite coefficient
 * On success tr->t = 0.
 */
RTD_MUST_USE rtd_err_t rtd_traj_plan(rtd_traj_t *tr, int n, const rtd_real_t *q0, const rtd_real_t *qd0,
                                     const rtd_real_t *qdd0, const rtd_real_t *wp, int m,
                                     const rtd_traj_limits_t *lim);

/* Plan into *next from the state of *cur at its current time (replacement without a jump). */
RTD_MUST_USE rtd_err_t rtd_traj_replan(rtd_traj_t *next, const rtd_traj_t *cur, const rtd_real_t *wp, int m,
                                       const rtd_traj_limits_t *lim);

/* Desired position, velocity, acceleration at time t (clamped to [0, duration]); any of the
 * outputs may be NULL. */
void rtd_traj_sample(const rtd_traj_t *tr, rtd_real_t t, rtd_real_t *q, rtd_real_t *qd, rtd_real_t *qdd);

/* Advance the trajectory's clock by dt, s. */
void rtd_traj_advance(rtd_traj_t *tr, rtd_real_t dt);

/* 1 when t has reached the end (a hold is always done). */
int rtd_traj_done(const rtd_traj_t *tr);

/* Peak |velocity| and |acceleration| of joint j over the whole trajectory (for tests and
 * reports), and its position range; outputs may be NULL. */
void rtd_traj_peaks(const rtd_traj_t *tr, int j, rtd_real_t *v_peak, rtd_real_t *a_peak, rtd_real_t *q_lo,
                    rtd_real_t *q_hi);

#endif /* RTD_TRAJ_H */
