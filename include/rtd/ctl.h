/*
 * rtd/ctl.h - the portable control step: one period of the loop without its I/O and clock.
 *
 * A host loop (src/linux) or a firmware timer interrupt calls rtd_ctl_step once per period
 * with every joint's decoded feedback, the true time since the previous period, the transport's
 * status and optionally a new trajectory; it gets one command per joint to pack and send.
 * Inside, in this order:
 *  1. judgement of every joint's feedback (fault rows 6, 8): a joint is fresh when a new reply
 *     arrived (its seq moved and its reception time is not before the previous send), its
 *     values are finite and inside the plausible ranges, its position did not jump more than
 *     jump_factor * qd_max * (time since the last accepted reply) + 2 q_res, and it is not a frozen
 *     repeat (q, qd, tau bit-identical to the previous reply while qd says the joint moved by
 *     more than 2 q_res in between). Anything else is missing.
 *  2. the supervisor (rtd/supervisor.h) on the judged events; rows 1-4, 14-16, 18-21, 23, 25;
 *  3. the controller (law below) on the accepted state and the trajectory's desired state,
 *     ramped in from gravity compensation; a non-finite result latches a stop in the same
 *     period (row 11);
 *  4. the limits and the rate limiter (rtd/limits.h; rows 12-16), then a last check that every
 *     field of every command is finite.
 * Commands per state: INIT polls every drive with exit-motor-mode frames; the INIT -> RUN period
 * sends enter-motor-mode; RUN sends torque (a hold period repeats the previous command);
 * SOFT_STOP sends gravity compensation of the last accepted position as t_ff with the drive's
 * own damping (kp = 0, kd = stop_kd, v_des = 0), so damping works on the drive's own velocity
 * even when replies are missing; DISABLED sends exit-motor-mode every period.
 *
 * Output invariants (tested): every t_ff is finite, inside the joint's (derated) limit
 * together with the predicted drive-side torque, within step_max of the previous one except
 * where a safety bound pulls towards zero, and no newly computed running torque is sent
 * without fresh state from every joint in that period.
 *
 * Units: SI; temperatures in degrees C (temp_c); times in ns where the name says so.
 * Memory: everything in the caller's rtd_ctl_t (tens of KiB: the dynamics workspace and two
 * trajectories); no heap; no recursion. Time: O(n) per period plus one RNEA (and one gravity
 * pass) per controller; a new trajectory adds its bounded plan (rtd/traj.h).
 * Thread safety: one rtd_ctl_t per loop, used by one thread (or interrupt) at a time.
 */
#ifndef RTD_CTL_H
#define RTD_CTL_H

#include <stdint.h>

#include "rtd/dynamics.h"
#include "rtd/limits.h"
#include "rtd/supervisor.h"
#include "rtd/traj.h"

typedef enum {
    RTD_LAW_GRAVITY = 0, /* tau = g(q) - kd qd                                   (kd: N m s/rad) */
    RTD_LAW_PD = 1,      /* tau = g(q) + kp (q_d - q) + kd (qd_d - qd)     (N m/rad, N m s/rad) */
    RTD_LAW_CT = 2,      /* tau = RNEA(q, qd, qdd_d + kp e + kd de)                 (1/s^2, 1/s) */
    RTD_LAW_MIT = 3      /* drive: kp (p_des - q) + kd (v_des - qd); t_ff = RNEA(q_d, qd_d, qdd_d) */
} rtd_law_t;

/* One joint's decoded feedback, written by the transport. */
typedef struct {
    rtd_real_t q;       /* rad (m), joint side (sign and offset applied) */
    rtd_real_t qd;      /* rad/s (m/s) */
    rtd_real_t tau;     /* measured torque, N m (N) */
    rtd_real_t temp_c;  /* drive temperature, degrees C (when has_temp) */
    uint32_t seq;       /* replies accepted for this joint since open; wraps */
    int64_t rx_ns;      /* reception time of the newest, the clock of rtd_ctl_in_t.prev_tx_ns */
    uint8_t err;        /* drive error code, 0 none */
    uint8_t has_temp;
} rtd_ctl_fb_t;

typedef enum {
    RTD_CMD_NONE = 0,   /* send nothing */
    RTD_CMD_EXIT = 1,   /* exit motor mode (also the poll while not running) */
    RTD_CMD_ENTER = 2,  /* enter motor mode */
    RTD_CMD_SET = 3     /* p_des, v_des, kp, kd, t_ff */
} rtd_cmd_kind_t;

typedef struct {
    uint8_t kind;       /* rtd_cmd_kind_t */
    uint8_t hold;       /* a repeat of the previous period's command (row 1) */
    rtd_real_t p_des, v_des, kp, kd, t_ff; /* joint side; the transport maps and clamps them */
} rtd_ctl_cmd_t;

/* The transport's state, as seen when this period's replies were read. */
typedef struct {
    uint16_t tx_refused;    /* frames of the previous period's send that were refused */
    uint8_t link_down;
    uint8_t bus_off;
    uint8_t error_passive;  /* a warning only (row 20) */
} rtd_bus_status_t;

typedef struct {
    rtd_real_t kp, kd;      /* gains of the law (units above) */
    rtd_real_t stop_kd;     /* drive-side damping in SOFT_STOP, N m s/rad */
    rtd_limit_t lim;        /* torque, rate, position, velocity, temperature limits */
    rtd_real_t q_soft_min, q_soft_max; /* trajectories and setpoints stay inside */
    rtd_real_t traj_qd_max, traj_qdd_max; /* trajectory planning limits, > 0 */
    rtd_real_t plaus_q_min, plaus_q_max;  /* plausible feedback ranges (else missing) */
    rtd_real_t plaus_qd_max, plaus_tau_max;
    rtd_real_t q_res;       /* position resolution of the feedback, rad (m); 0 if unknown */
} rtd_ctl_joint_t;

typedef struct {
    rtd_law_t law;
    unsigned dyn_flags;       /* RTD_DYN_FRICTION: model friction in the CT and MIT laws */
    rtd_real_t period;        /* nominal period T, s */
    rtd_real_t overrun_ratio; /* dt >= ratio T is an overrunning period (1.5) */
    rtd_real_t jump_factor;   /* 2 */
    rtd_real_t pos_margin;    /* beyond q_max / q_min by more: stop (0.05 rad) */
    rtd_real_t vel_stop_ratio;/* |qd| > ratio qd_max: stop (1.25) */
    rtd_sup_params_t sup;
    rtd_ctl_joint_t joint[RTD_MAX_JOINTS];
} rtd_ctl_params_t;

/* Runtime fault counters (only ever incremented; rtd_ctl_init zeroes them). */
typedef struct {
    uint64_t periods;
    uint32_t miss_periods;    /* periods with at least one joint missing */
    uint32_t hold_periods;    /* RUN periods that repeated the previous command */
    uint32_t missing[RTD_MAX_JOINTS];  /* per joint: no new reply */
    uint32_t stale[RTD_MAX_JOINTS];    /* per joint: a reply older than the previous send */
    uint32_t repeated[RTD_MAX_JOINTS]; /* per joint: a frozen repeat */
    uint32_t jump[RTD_MAX_JOINTS];     /* per joint: an implausible position jump */
    uint32_t range[RTD_MAX_JOINTS];    /* per joint: non-finite or out-of-range values */
    uint32_t drive_err[RTD_MAX_JOINTS];/* per joint: replies with an error code */
    uint32_t over_temp[RTD_MAX_JOINTS];
    uint32_t derated;         /* joint-periods with a derated torque limit */
    uint32_t clamped;         /* joint-periods whose torque hit the torque limit (row 12) */
    uint32_t rate_limited;    /* joint-periods changed by the rate limiter (row 13) */
    uint32_t pos_blocked;     /* joint-periods with outward torque removed (row 14) */
    uint32_t vel_blocked;     /* joint-periods with torque along the motion removed (row 15) */
    uint32_t nonfinite;       /* periods whose controller gave a non-finite torque (row 11) */
    uint32_t guard;           /* commands repaired by the last finite check (should stay 0) */
    uint32_t traj_accepted;
    uint32_t traj_rejected;   /* bad trajectories or setpoints (row 10), kept the last valid */
    int traj_last_err;        /* rtd_err_t of the last rejection */
    uint32_t tx_refused;      /* periods whose previous send was refused (row 18) */
    uint32_t link_down;       /* periods with the interface down (row 19) */
    uint32_t bus_off;         /* periods with bus-off (row 20) */
    uint32_t error_passive;   /* periods with error-passive (row 20, warning) */
    uint32_t overruns;        /* periods with dt >= overrun_ratio T (row 21) */
    uint16_t good_last100;    /* periods with every joint fresh among the last 100 (row 5) */
    uint16_t window;          /* periods in that window so far (<= 100) */
} rtd_ctl_diag_t;

#define RTD_CTL_WINDOW 100

typedef struct {
    const rtd_ctl_fb_t *fb;   /* model->n entries */
    rtd_bus_status_t bus;
    rtd_real_t dt;            /* true time since the previous step, s (T on the first) */
    int64_t prev_tx_ns;       /* when the previous period's commands went out; 0: unknown */
    const rtd_real_t *wp;     /* NULL, or a new trajectory: wp_count waypoints x n, row-major */
    int wp_count;
    uint8_t reset, stop, disable; /* operator requests */
} rtd_ctl_in_t;

typedef struct {
    const rtd_model_t *model;
    rtd_ctl_params_t p;
    rtd_sup_t sup;
    rtd_ws_t ws;                          /* bound to ws_mem by init: do not copy an initialised context */
    RTD_WS_STORAGE(RTD_MAX_JOINTS) ws_mem;
    rtd_traj_t traj[2];
    uint8_t cur;                          /* the running trajectory: traj[cur] */
    rtd_traj_limits_t tlim;
    /* the last accepted state of every joint */
    rtd_real_t q[RTD_MAX_JOINTS], qd[RTD_MAX_JOINTS], tau_meas[RTD_MAX_JOINTS], temp_c[RTD_MAX_JOINTS];
    uint8_t has_temp[RTD_MAX_JOINTS];
    uint8_t have_ref[RTD_MAX_JOINTS];      /* q above is a reference for the jump check */
    uint8_t jump_run[RTD_MAX_JOINTS];      /* jump rejections in a row */
    rtd_real_t since[RTD_MAX_JOINTS];      /* s since the last accepted reply */
    uint32_t seq[RTD_MAX_JOINTS];          /* seq of the last reply looked at */
    uint8_t fresh[RTD_MAX_JOINTS];         /* this period's judgement */
    rtd_ctl_cmd_t prev[RTD_MAX_JOINTS];    /* the previous period's commands */
    /* this period's desired state and controller torque (for reports and tests) */
    rtd_real_t q_d[RTD_MAX_JOINTS], qd_d[RTD_MAX_JOINTS], qdd_d[RTD_MAX_JOINTS];
    rtd_real_t g[RTD_MAX_JOINTS], tau_c[RTD_MAX_JOINTS];
    /* the step's scratch (per joint, so no stack grows with the joint count) */
    rtd_real_t s_kp[RTD_MAX_JOINTS], s_kd[RTD_MAX_JOINTS], s_bias[RTD_MAX_JOINTS], s_t[RTD_MAX_JOINTS];
    uint8_t win[RTD_CTL_WINDOW];
    uint16_t win_pos;
    rtd_ctl_diag_t diag;
} rtd_ctl_t;

/* Defaults for a model: the fault table's numbers, limits from the model's table, and
 * ranges of a Katz-firmware drive (+-12.5 rad, +-65 rad/s). law = RTD_LAW_CT, gains for a
 * 10 rad/s bandwidth (kp 100, kd 20), PD gains kp 100 N m/rad, kd 5 N m s/rad for other laws
 * are the caller's to set; step_max 1 N m; period 1 ms. */
void rtd_ctl_params_default(rtd_ctl_params_t *p, const rtd_model_t *model);

/* Check params against the model; on error *what (if not NULL) names the field and *joint
 * (if not NULL) its joint index (-1 for a field of the whole loop). */
RTD_MUST_USE rtd_err_t rtd_ctl_params_check(const rtd_ctl_params_t *p, const rtd_model_t *model, const char **what,
                                            int *joint);

/* Set up a context (copies params; model must stay valid and checked). Starts in INIT. */
RTD_MUST_USE rtd_err_t rtd_ctl_init(rtd_ctl_t *c, const rtd_model_t *model, const rtd_ctl_params_t *p);

/* One period; cmd: model->n commands out. No failure modes on an initialised context. */
void rtd_ctl_step(rtd_ctl_t *c, const rtd_ctl_in_t *in, rtd_ctl_cmd_t *cmd);

static inline rtd_sup_state_t rtd_ctl_state(const rtd_ctl_t *c) { return c->sup.state; }

/* The laws alone, for the step and for tests against the dynamics (no bus). Arrays of n; ws
 * holds n links (rtd_ws_fits). rtd_ctl_law_ct keeps its reference acceleration in ws->aux.
 * The step computes g(q) once a period and runs the gravity and PD laws' same arithmetic on
 * it (bit for bit what these return). */
void rtd_ctl_law_gravity(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                         const rtd_real_t *kd, rtd_real_t *tau);
void rtd_ctl_law_pd(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                    const rtd_real_t *q_d, const rtd_real_t *qd_d, const rtd_real_t *kp, const rtd_real_t *kd,
                    rtd_real_t *tau);
void rtd_ctl_law_ct(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                    const rtd_real_t *q_d, const rtd_real_t *qd_d, const rtd_real_t *qdd_d, const rtd_real_t *kp,
                    const rtd_real_t *kd, unsigned dyn_flags, rtd_real_t *tau);
/* MIT feed-forward: RNEA at the desired state; the drive adds kp (q_d - q) + kd (qd_d - qd). */
void rtd_ctl_law_mit_ff(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q_d, const rtd_real_t *qd_d,
                        const rtd_real_t *qdd_d, unsigned dyn_flags, rtd_real_t *t_ff);

#endif /* RTD_CTL_H */
