/*
 * The control step (rtd/ctl.h): judgement, supervisor, law, limits. Fault rows refer to
 * faults-and-safety.md.
 */
#include <stddef.h>

#include "rtd/ctl.h"

/* Katz firmware defaults (mit-can-protocol.md): +-12.5 rad, +-65 rad/s, 16-bit position. */
#define KATZ_P_MAX 12.5
#define KATZ_V_MAX 65.0

void rtd_ctl_params_default(rtd_ctl_params_t *p, const rtd_model_t *model)
{
    p->law = RTD_LAW_CT;
    p->dyn_flags = 0;
    p->period = RTD_K(0.001);
    p->overrun_ratio = RTD_K(1.5);
    p->jump_factor = RTD_K(2.0);
    p->pos_margin = RTD_K(0.05);
    p->vel_stop_ratio = RTD_K(1.25);
    p->sup = rtd_sup_params_default();
    for (int j = 0; j < RTD_MAX_JOINTS; j++) {
        rtd_ctl_joint_t *J = &p->joint[j];
        const rtd_link_t *L = j < model->n ? &model->links[j] : NULL;
        J->kp = RTD_K(100.0);
        J->kd = RTD_K(20.0);
        J->stop_kd = RTD_K(1.0);
        J->lim.tau_max = L ? L->tau_max : RTD_K(1.0);
        J->lim.step_max = RTD_K(1.0);
        J->lim.has_q_limits = L ? (uint8_t)((L->flags & RTD_LINK_CONTINUOUS) == 0) : 0;
        J->lim.q_min = L ? L->q_min : RTD_K(-1.0);
        J->lim.q_max = L ? L->q_max : RTD_K(1.0);
        J->lim.qd_max = L ? L->qd_max : RTD_K(1.0);
        J->lim.temp_warn_c = RTD_K(70.0);
        J->lim.temp_max_c = RTD_K(85.0);
        J->lim.derate_min = RTD_K(0.3);
        J->q_soft_min = L ? L->q_soft_min : RTD_K(-1.0);
        J->q_soft_max = L ? L->q_soft_max : RTD_K(1.0);
        J->traj_qd_max = rtd_mul(RTD_K(0.5), J->lim.qd_max);
        J->traj_qdd_max = rtd_mul(RTD_K(2.0), J->lim.qd_max);
        if (J->lim.has_q_limits) {
            J->plaus_q_min = rtd_sub(J->lim.q_min, RTD_K(0.5));
            J->plaus_q_max = rtd_add(J->lim.q_max, RTD_K(0.5));
        } else {
            J->plaus_q_min = RTD_K(-KATZ_P_MAX);
            J->plaus_q_max = RTD_K(KATZ_P_MAX);
        }
        J->plaus_qd_max = RTD_K(KATZ_V_MAX);
        J->plaus_tau_max = rtd_mul(RTD_K(4.0), J->lim.tau_max);
        J->q_res = RTD_K(2.0 * KATZ_P_MAX / 65535.0);
    }
}

#define CHECK(cond, name, j)            \
    do {                                \
        if (!(cond)) {                  \
            if (what) *what = (name);   \
            if (joint) *joint = (j);    \
            return RTD_E_ARG;           \
        }                               \
    } while (0)

static int pos(const rtd_real_t x) { return rtd_isfinite(x) && rtd_gt(x, rtd_zero()); }
static int nonneg(const rtd_real_t x) { return rtd_isfinite(x) && rtd_ge(x, rtd_zero()); }

/* The loop's own fields and the supervisor's. */
static rtd_err_t check_loop(const rtd_ctl_params_t *p, const char **what, int *joint)
{
    CHECK(p->law == RTD_LAW_GRAVITY || p->law == RTD_LAW_PD || p->law == RTD_LAW_CT || p->law == RTD_LAW_MIT, "law", -1);
    CHECK(pos(p->period), "period", -1);
    CHECK(rtd_isfinite(p->overrun_ratio) && rtd_gt(p->overrun_ratio, rtd_one()), "overrun_ratio", -1);
    CHECK(pos(p->jump_factor), "jump_factor", -1);
    CHECK(nonneg(p->pos_margin), "pos_margin", -1);
    CHECK(rtd_isfinite(p->vel_stop_ratio) && rtd_ge(p->vel_stop_ratio, rtd_one()), "vel_stop_ratio", -1);
    CHECK(p->sup.miss_stop >= 1, "miss_stop", -1);
    CHECK(p->sup.miss_disable >= p->sup.miss_stop, "miss_disable", -1);
    CHECK(p->sup.fresh_needed >= 1, "fresh_needed", -1);
    CHECK(p->sup.txfail_stop >= 1, "txfail_stop", -1);
    CHECK(p->sup.txfail_disable >= p->sup.txfail_stop, "txfail_disable", -1);
    CHECK(p->sup.overrun_stop >= 1, "overrun_stop", -1);
    CHECK(nonneg(p->sup.ramp_s), "ramp_s", -1);
    return RTD_OK;
}

/* Joint j's gains, its torque limits and its position and temperature ranges. */
static rtd_err_t check_joint_limits(const rtd_ctl_joint_t *J, const int j, const char **what, int *joint)
{
    CHECK(nonneg(J->kp), "kp", j);
    CHECK(nonneg(J->kd), "kd", j);
    CHECK(nonneg(J->stop_kd), "stop_kd", j);
    CHECK(pos(J->lim.tau_max), "tau_max", j);
    CHECK(pos(J->lim.step_max), "tau_step_max", j);
    CHECK(pos(J->lim.qd_max), "qd_max", j);
    CHECK(rtd_isfinite(J->lim.q_min) && rtd_isfinite(J->lim.q_max) && rtd_le(J->lim.q_min, J->lim.q_max), "q_min/q_max", j);
    /* a joint whose model does not know its range (RTD_LINK_POS_UNKNOWN: 0 .. 0) needs one */
    CHECK(!J->lim.has_q_limits || rtd_lt(J->lim.q_min, J->lim.q_max), "q_min/q_max (an empty range: unknown in the model?)", j);
    CHECK(rtd_isfinite(J->q_soft_min) && rtd_isfinite(J->q_soft_max) && rtd_le(J->q_soft_min, J->q_soft_max) &&
              (!J->lim.has_q_limits || (rtd_ge(J->q_soft_min, J->lim.q_min) && rtd_le(J->q_soft_max, J->lim.q_max))),
          "q_soft_min/q_soft_max", j);
    CHECK(rtd_isfinite(J->lim.temp_warn_c) && rtd_isfinite(J->lim.temp_max_c) &&
              rtd_lt(J->lim.temp_warn_c, J->lim.temp_max_c), "temp_warn/temp_max", j);
    CHECK(nonneg(J->lim.derate_min) && rtd_le(J->lim.derate_min, rtd_one()), "derate_min", j);
    return RTD_OK;
}

/* Joint j's trajectory limits, the plausible ranges of its feedback and its resolution. */
static rtd_err_t check_joint_feedback(const rtd_ctl_joint_t *J, const int j, const char **what, int *joint)
{
    CHECK(pos(J->traj_qd_max), "traj_vel", j);
    CHECK(pos(J->traj_qdd_max), "traj_acc", j);
    CHECK(rtd_isfinite(J->plaus_q_min) && rtd_isfinite(J->plaus_q_max) && rtd_lt(J->plaus_q_min, J->plaus_q_max),
          "plausible q range", j);
    CHECK(pos(J->plaus_qd_max), "plausible qd range", j);
    CHECK(pos(J->plaus_tau_max), "plausible tau range", j);
    CHECK(nonneg(J->q_res), "q_res", j);
    return RTD_OK;
}

rtd_err_t rtd_ctl_params_check(const rtd_ctl_params_t *p, const rtd_model_t *model, const char **what, int *joint)
{
    CHECK(p && model && model->n >= 1 && model->n <= RTD_MAX_JOINTS, "model", -1);
    rtd_err_t err = check_loop(p, what, joint);
    for (int j = 0; err == RTD_OK && j < model->n; j++) {
        err = check_joint_limits(&p->joint[j], j, what, joint);
        if (err == RTD_OK) {
            err = check_joint_feedback(&p->joint[j], j, what, joint);
        }
    }
    if (err != RTD_OK) {
        return err;
    }
    if (what) *what = NULL;
    if (joint) *joint = -1;
    return RTD_OK;
}

rtd_err_t rtd_ctl_init(rtd_ctl_t *c, const rtd_model_t *model, const rtd_ctl_params_t *p)
{
    if (!c) {
        return RTD_E_ARG;
    }
    const rtd_err_t err = rtd_ctl_params_check(p, model, NULL, NULL);
    if (err != RTD_OK) {
        return err;
    }
    const int n = model->n;
    /* Zero every byte first (counters, int64 times, flags): a byte loop, so no 64-bit constant
     * has to be loaded (see tstats.c). */
    uint8_t *b = (uint8_t *)c;
    for (size_t k = 0; k < sizeof *c; k++) {
        b[k] = 0;
    }
    c->model = model;
    RTD_WS_BIND(&c->ws, &c->ws_mem, RTD_MAX_JOINTS);
    c->p = *p;
    rtd_sup_init(&c->sup);
    c->cur = 0;
    for (int j = 0; j < RTD_MAX_JOINTS; j++) {
        const rtd_ctl_joint_t *J = &p->joint[j];
        c->tlim.q_min[j] = J->q_soft_min;
        c->tlim.q_max[j] = J->q_soft_max;
        c->tlim.qd_max[j] = J->traj_qd_max;
        c->tlim.qdd_max[j] = J->traj_qdd_max;
        c->q[j] = c->qd[j] = c->tau_meas[j] = c->temp_c[j] = rtd_zero();
        c->has_temp[j] = c->have_ref[j] = c->jump_run[j] = c->fresh[j] = 0;
        c->since[j] = rtd_zero();
        c->prev[j].kind = RTD_CMD_NONE;
        c->prev[j].hold = 0;
        c->prev[j].p_des = c->prev[j].v_des = c->prev[j].kp = c->prev[j].kd = c->prev[j].t_ff = rtd_zero();
        c->q_d[j] = c->qd_d[j] = c->qdd_d[j] = c->g[j] = c->tau_c[j] = rtd_zero();
    }
    rtd_traj_hold(&c->traj[0], n, c->q);
    rtd_traj_hold(&c->traj[1], n, c->q);
    for (int k = 0; k < RTD_CTL_WINDOW; k++) {
        c->win[k] = 0;
    }
    c->win_pos = 0;
    return RTD_OK;
}

/* ------------------------------------------------------------------ the laws */

/* The gravity and PD laws on g = g(q) already computed: a period computes gravity once and
 * hands it to its law. g may be tau (the public laws compute it there). */
static void law_gravity_of(const int n, const rtd_real_t *g, const rtd_real_t *qd, const rtd_real_t *kd,
                           rtd_real_t *tau)
{
    for (int j = 0; j < n; j++) {
        tau[j] = rtd_sub(g[j], rtd_mul(kd[j], qd[j]));
    }
}

static void law_pd_of(const int n, const rtd_real_t *g, const rtd_real_t *q, const rtd_real_t *qd,
                      const rtd_real_t *q_d, const rtd_real_t *qd_d, const rtd_real_t *kp, const rtd_real_t *kd,
                      rtd_real_t *tau)
{
    for (int j = 0; j < n; j++) {
        tau[j] = rtd_madd(kp[j], rtd_sub(q_d[j], q[j]), rtd_madd(kd[j], rtd_sub(qd_d[j], qd[j]), g[j]));
    }
}

void rtd_ctl_law_gravity(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                         const rtd_real_t *kd, rtd_real_t *tau)
{
    rtd_gravity(m, ws, q, tau);
    law_gravity_of(m->n, tau, qd, kd, tau);
}

void rtd_ctl_law_pd(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                    const rtd_real_t *q_d, const rtd_real_t *qd_d, const rtd_real_t *kp, const rtd_real_t *kd,
                    rtd_real_t *tau)
{
    rtd_gravity(m, ws, q, tau);
    law_pd_of(m->n, tau, q, qd, q_d, qd_d, kp, kd, tau);
}

void rtd_ctl_law_ct(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q, const rtd_real_t *qd,
                    const rtd_real_t *q_d, const rtd_real_t *qd_d, const rtd_real_t *qdd_d, const rtd_real_t *kp,
                    const rtd_real_t *kd, const unsigned dyn_flags, rtd_real_t *tau)
{
    rtd_real_t *const qdd_ref = ws->aux; /* no algorithm touches it (rtd/dynamics.h) */
    /* A reference that overflowed (kp e beyond the scalar's range) is handed on as the torque:
     * the dynamics of a table with kernels are specified for finite inputs only (rtd/kernels.h)
     * and need not return a non-finite result, which the step's check (row 11) looks for. */
    for (int j = 0; j < m->n; j++) {
        qdd_ref[j] = rtd_madd(kp[j], rtd_sub(q_d[j], q[j]), rtd_madd(kd[j], rtd_sub(qd_d[j], qd[j]), qdd_d[j]));
        if (!rtd_isfinite(qdd_ref[j])) {
            for (int k = 0; k < m->n; k++) {
                tau[k] = qdd_ref[j];
            }
            return;
        }
    }
    rtd_rnea(m, ws, q, qd, qdd_ref, NULL, dyn_flags, tau);
}

void rtd_ctl_law_mit_ff(const rtd_model_t *m, rtd_ws_t *ws, const rtd_real_t *q_d, const rtd_real_t *qd_d,
                        const rtd_real_t *qdd_d, const unsigned dyn_flags, rtd_real_t *t_ff)
{
    rtd_rnea(m, ws, q_d, qd_d, qdd_d, NULL, dyn_flags, t_ff);
}

/* ------------------------------------------------------------------ the step */

/* Feedback that is non-finite or outside joint J's plausible ranges. */
static int implausible(const rtd_ctl_joint_t *J, const rtd_ctl_fb_t *fb)
{
    return !rtd_isfinite(fb->q) || !rtd_isfinite(fb->qd) || !rtd_isfinite(fb->tau) ||
           (fb->has_temp && !rtd_isfinite(fb->temp_c)) || rtd_lt(fb->q, J->plaus_q_min) ||
           rtd_gt(fb->q, J->plaus_q_max) || rtd_gt(rtd_abs(fb->qd), J->plaus_qd_max) ||
           rtd_gt(rtd_abs(fb->tau), J->plaus_tau_max);
}

/* A frozen repeat: q, qd, tau bit-identical to joint j's reference while qd says the joint
 * moved by more than 2 q_res in between. */
static int frozen_repeat(const rtd_ctl_t *c, const int j, const rtd_ctl_fb_t *fb, const rtd_real_t two_res)
{
    const rtd_ctl_joint_t *J = &c->p.joint[j];
    const rtd_real_t moved = rtd_mul(rtd_abs(fb->qd), c->since[j]);
    return rtd_is_zero(rtd_sub(fb->q, c->q[j])) && rtd_is_zero(rtd_sub(fb->qd, c->qd[j])) &&
           rtd_is_zero(rtd_sub(fb->tau, c->tau_meas[j])) && rtd_gt(J->q_res, rtd_zero()) && rtd_gt(moved, two_res);
}

/* A position jump beyond what qd_max allows since joint j's reference: counted, and rejected
 * (returns 1) unless INIT takes it as the new reference. */
static int jump_rejected(rtd_ctl_t *c, const int j, const rtd_ctl_fb_t *fb, const rtd_real_t two_res)
{
    const rtd_ctl_joint_t *J = &c->p.joint[j];
    const rtd_real_t allowed = rtd_madd(rtd_mul(c->p.jump_factor, J->lim.qd_max), c->since[j], two_res);
    if (!rtd_gt(rtd_abs(rtd_sub(fb->q, c->q[j])), allowed)) {
        return 0;
    }
    c->diag.jump[j]++;
    if (c->jump_run[j] < UINT8_MAX) c->jump_run[j]++;
    /* In INIT (no torque flows) a wrong reference must not lock the joint out forever:
     * after 3 rejections in a row the new value becomes the reference; the 10 fresh
     * periods that INIT needs then check that it is steady. */
    return !(c->sup.state == RTD_SUP_INIT && c->jump_run[j] >= 3);
}

/* Accepted feedback becomes joint j's state and the reference of the next judgement. */
static void accept(rtd_ctl_t *c, const int j, const rtd_ctl_fb_t *fb)
{
    c->q[j] = fb->q;
    c->qd[j] = fb->qd;
    c->tau_meas[j] = fb->tau;
    c->temp_c[j] = fb->temp_c;
    c->has_temp[j] = fb->has_temp;
    c->have_ref[j] = 1;
    c->jump_run[j] = 0;
    c->since[j] = rtd_zero();
}

/* Judge joint j's feedback (rtd/ctl.h, step 1); on acceptance take it as the joint's state. */
static int judge(rtd_ctl_t *c, const int j, const rtd_ctl_fb_t *fb, const rtd_ctl_in_t *in)
{
    const rtd_ctl_joint_t *J = &c->p.joint[j];
    rtd_ctl_diag_t *d = &c->diag;
    if (fb->seq == c->seq[j]) {
        d->missing[j]++;
        return 0;
    }
    c->seq[j] = fb->seq;
    if (in->prev_tx_ns != 0 && fb->rx_ns < in->prev_tx_ns) {
        d->stale[j]++;
        return 0;
    }
    if (implausible(J, fb)) {
        d->range[j]++;
        return 0;
    }
    const rtd_real_t two_res = rtd_add(J->q_res, J->q_res);
    if (c->have_ref[j]) {
        if (frozen_repeat(c, j, fb, two_res)) {
            d->repeated[j]++;
            return 0;
        }
        if (jump_rejected(c, j, fb, two_res)) {
            return 0;
        }
    }
    accept(c, j, fb);
    return 1;
}

static void set_all(rtd_ctl_cmd_t *cmd, const int n, const uint8_t kind)
{
    for (int j = 0; j < n; j++) {
        cmd[j].kind = kind;
        cmd[j].hold = 0;
        cmd[j].p_des = cmd[j].v_des = cmd[j].kp = cmd[j].kd = cmd[j].t_ff = rtd_zero();
    }
}

/* Where the rate limiter starts from: the previous torque command, or, in the first torque
 * period after motor mode was entered, gravity compensation of the current position (c->g,
 * computed before this is called): an arm under gravity must not fall while its torque climbs
 * from zero at step_max per period (a UR5 elbow needs 30 N m: 30 periods). */
static rtd_real_t prev_tff(const rtd_ctl_t *c, const int j)
{
    if (c->prev[j].kind == RTD_CMD_SET) {
        return c->prev[j].t_ff;
    }
    return rtd_isfinite(c->g[j]) ? c->g[j] : rtd_zero();
}

static void count_flags(rtd_ctl_diag_t *d, const unsigned f)
{
    if (f & RTD_LIM_CLAMPED) d->clamped++;
    if (f & RTD_LIM_RATE) d->rate_limited++;
    if (f & RTD_LIM_POS) d->pos_blocked++;
    if (f & RTD_LIM_VEL) d->vel_blocked++;
    if (f & RTD_LIM_DERATED) d->derated++;
}

/* SOFT_STOP: gravity compensation of the last accepted position (c->g, already computed for
 * c->q), damping on the drive. */
static void soft_stop_of_g(rtd_ctl_t *c, rtd_ctl_cmd_t *cmd)
{
    const int n = c->model->n;
    for (int j = 0; j < n; j++) {
        const rtd_ctl_joint_t *J = &c->p.joint[j];
        const rtd_real_t prev = prev_tff(c, j);
        const rtd_real_t target = rtd_isfinite(c->g[j]) ? c->g[j] : prev;
        const rtd_real_t bias = rtd_neg(rtd_mul(J->stop_kd, c->qd[j]));
        unsigned f;
        cmd[j].kind = RTD_CMD_SET;
        cmd[j].hold = 0;
        cmd[j].p_des = c->q[j];
        cmd[j].v_des = rtd_zero();
        cmd[j].kp = rtd_zero();
        cmd[j].kd = J->stop_kd;
        cmd[j].t_ff = rtd_limit_torque(&J->lim, target, prev, bias, c->q[j], c->qd[j], c->has_temp[j], c->temp_c[j],
                                       &f);
        count_flags(&c->diag, f);
    }
}

/* SOFT_STOP: as above, gravity computed here. */
static void soft_stop(rtd_ctl_t *c, rtd_ctl_cmd_t *cmd)
{
    rtd_gravity(c->model, &c->ws, c->q, c->g);
    soft_stop_of_g(c, cmd);
}

/* The law's torque into c->tau_c, on the period's gravity computed here into c->g. */
static void law_torque(rtd_ctl_t *c, const rtd_real_t *kp, const rtd_real_t *kd)
{
    const rtd_model_t *m = c->model;
    const int n = m->n;
    const rtd_ctl_params_t *p = &c->p;
    rtd_gravity(m, &c->ws, c->q, c->g);
    switch (p->law) {
    case RTD_LAW_GRAVITY:
        law_gravity_of(n, c->g, c->qd, kd, c->tau_c);
        break;
    case RTD_LAW_PD:
        law_pd_of(n, c->g, c->q, c->qd, c->q_d, c->qd_d, kp, kd, c->tau_c);
        break;
    case RTD_LAW_CT:
        rtd_ctl_law_ct(m, &c->ws, c->q, c->qd, c->q_d, c->qd_d, c->qdd_d, kp, kd, p->dyn_flags, c->tau_c);
        break;
    case RTD_LAW_MIT:
        rtd_ctl_law_mit_ff(m, &c->ws, c->q_d, c->qd_d, c->qdd_d, p->dyn_flags, c->tau_c);
        break;
    }
}

/* The law's torque ramped in from gravity compensation (c->s_t), the drive's gains scaled by
 * the ramp (c->s_kp, c->s_kd: the law's gains in, the drive's out) and the torque they add
 * (c->s_bias). Returns 0 when any of it is not finite. */
static int ramp_in(rtd_ctl_t *c)
{
    const int n = c->model->n;
    const rtd_ctl_params_t *p = &c->p;
    rtd_real_t *const kp = c->s_kp, *const kd = c->s_kd, *const bias = c->s_bias, *const t = c->s_t;
    const rtd_real_t ramp = c->sup.ramp;
    const int mit = p->law == RTD_LAW_MIT;
    /* The gravity law's damping runs on the drive (kd, v_des = 0, t_ff = g): the drive sees
     * its own encoder velocity at its own rate, where the host sees a 12-bit velocity field
     * (0.024 rad/s steps on a +-50 rad/s drive) once a period, a dead band in which host-side
     * damping does nothing and an unpowered-looking joint drifts. */
    const int drive_kd = p->law == RTD_LAW_GRAVITY;
    int finite = 1;
    for (int j = 0; j < n; j++) {
        t[j] = drive_kd ? c->g[j] : rtd_madd(ramp, rtd_sub(c->tau_c[j], c->g[j]), c->g[j]);
        kp[j] = mit ? rtd_mul(ramp, kp[j]) : rtd_zero();
        kd[j] = mit || drive_kd ? rtd_mul(ramp, kd[j]) : rtd_zero();
        const rtd_real_t v_des = drive_kd ? rtd_zero() : c->qd_d[j];
        bias[j] = rtd_madd(kp[j], rtd_sub(c->q_d[j], c->q[j]), rtd_mul(kd[j], rtd_sub(v_des, c->qd[j])));
        finite = finite && rtd_isfinite(t[j]) && rtd_isfinite(bias[j]);
    }
    return finite;
}

/* The ramped torque through the limits and the rate limiter into the commands. */
static void torque_commands(rtd_ctl_t *c, rtd_ctl_cmd_t *cmd)
{
    const int n = c->model->n;
    const rtd_ctl_params_t *p = &c->p;
    const int mit = p->law == RTD_LAW_MIT;
    for (int j = 0; j < n; j++) {
        const rtd_ctl_joint_t *J = &p->joint[j];
        unsigned f;
        cmd[j].kind = RTD_CMD_SET;
        cmd[j].hold = 0;
        cmd[j].p_des = mit ? c->q_d[j] : c->q[j];
        cmd[j].v_des = mit ? c->qd_d[j] : rtd_zero();
        cmd[j].kp = c->s_kp[j];
        cmd[j].kd = c->s_kd[j];
        cmd[j].t_ff = rtd_limit_torque(&J->lim, c->s_t[j], prev_tff(c, j), c->s_bias[j], c->q[j], c->qd[j],
                                       c->has_temp[j], c->temp_c[j], &f);
        count_flags(&c->diag, f);
    }
}

/* RUN with fresh state: the law, ramped in from gravity compensation, then the limits.
 * Returns 0 when the law gave a non-finite value (nothing written to cmd; c->g holds g(c->q)). */
static int run(rtd_ctl_t *c, rtd_ctl_cmd_t *cmd)
{
    const int n = c->model->n;
    for (int j = 0; j < n; j++) {
        c->s_kp[j] = c->p.joint[j].kp;
        c->s_kd[j] = c->p.joint[j].kd;
    }
    law_torque(c, c->s_kp, c->s_kd);
    if (!ramp_in(c)) {
        return 0;
    }
    torque_commands(c, cmd);
    return 1;
}

/* The running trajectory: advance, take a new one if asked (row 10: a bad one is rejected and
 * the running one kept), and sample the desired state. */
static void trajectory(rtd_ctl_t *c, const rtd_ctl_in_t *in)
{
    rtd_traj_t *cur = &c->traj[c->cur];
    rtd_traj_advance(cur, in->dt);
    if (in->wp) {
        rtd_traj_t *next = &c->traj[c->cur ^ 1u];
        const rtd_err_t err = rtd_traj_replan(next, cur, in->wp, in->wp_count, &c->tlim);
        if (err == RTD_OK) {
            c->cur ^= 1u;
            cur = next;
            c->diag.traj_accepted++;
        } else {
            c->diag.traj_rejected++;
            c->diag.traj_last_err = err;
        }
    }
    rtd_traj_sample(cur, cur->t, c->q_d, c->qd_d, c->qdd_d);
}

/* The supervisor's events of fresh joint j (step 1): drive error, temperature, position and
 * velocity. */
static void joint_events(rtd_ctl_t *c, const int j, const rtd_ctl_fb_t *fb, rtd_sup_events_t *ev)
{
    const rtd_ctl_params_t *p = &c->p;
    const rtd_ctl_joint_t *J = &p->joint[j];
    rtd_ctl_diag_t *d = &c->diag;
    if (fb->err != 0) {
        d->drive_err[j]++;
        ev->drive_fault = 1;
    }
    if (c->has_temp[j] && rtd_ge(c->temp_c[j], J->lim.temp_max_c)) {
        d->over_temp[j]++;
        ev->over_temp = 1;
    }
    if (J->lim.has_q_limits && (rtd_gt(c->q[j], rtd_add(J->lim.q_max, p->pos_margin)) ||
                                rtd_lt(c->q[j], rtd_sub(J->lim.q_min, p->pos_margin)))) {
        ev->pos_fault = 1;
    }
    if (rtd_gt(rtd_abs(c->qd[j]), rtd_mul(p->vel_stop_ratio, J->lim.qd_max))) {
        ev->vel_fault = 1;
    }
}

/* Row 5: whether every joint was fresh, into the success rate over the last 100 periods. */
static void count_window(rtd_ctl_t *c, const int all)
{
    rtd_ctl_diag_t *d = &c->diag;
    if (!all) d->miss_periods++;
    d->good_last100 = (uint16_t)(d->good_last100 - c->win[c->win_pos] + (all ? 1 : 0));
    c->win[c->win_pos] = (uint8_t)all;
    c->win_pos = (uint16_t)((c->win_pos + 1u) % RTD_CTL_WINDOW);
    if (d->window < RTD_CTL_WINDOW) d->window++;
}

/* Step 1: judge every joint's feedback, and count the window. */
static void judge_all(rtd_ctl_t *c, const rtd_ctl_in_t *in, rtd_sup_events_t *ev)
{
    const int n = c->model->n;
    int all = 1;
    for (int j = 0; j < n; j++) {
        c->since[j] = rtd_add(c->since[j], in->dt);
        c->fresh[j] = (uint8_t)judge(c, j, &in->fb[j], in);
        all = all && c->fresh[j];
        if (c->fresh[j]) {
            joint_events(c, j, &in->fb[j], ev);
        }
    }
    ev->all_fresh = (uint8_t)all;
    count_window(c, all);
}

/* The events of the transport, the clock and the operator, and their counters. */
static void loop_events(rtd_ctl_t *c, const rtd_ctl_in_t *in, rtd_sup_events_t *ev)
{
    const rtd_ctl_params_t *p = &c->p;
    rtd_ctl_diag_t *d = &c->diag;
    ev->tx_refused = in->bus.tx_refused != 0;
    ev->link_down = in->bus.link_down != 0;
    ev->bus_off = in->bus.bus_off != 0;
    ev->overrun = (uint8_t)rtd_ge(in->dt, rtd_mul(p->overrun_ratio, p->period));
    ev->reset = in->reset;
    ev->stop = in->stop;
    ev->disable = in->disable;
    if (ev->tx_refused) d->tx_refused++;
    if (ev->link_down) d->link_down++;
    if (ev->bus_off) d->bus_off++;
    if (in->bus.error_passive) d->error_passive++;
    if (ev->overrun) d->overruns++;
}

/* Step 3's desired state: held where the arm is on entering RUN, the running trajectory in RUN;
 * a trajectory outside RUN is refused. */
static void desired_state(rtd_ctl_t *c, const rtd_ctl_in_t *in)
{
    const int n = c->model->n;
    if (c->sup.state == RTD_SUP_RUN && c->sup.entering) {
        rtd_traj_hold(&c->traj[0], n, c->q); /* the desired state starts where the arm is */
        c->cur = 0;
        rtd_traj_sample(&c->traj[0], rtd_zero(), c->q_d, c->qd_d, c->qdd_d);
    } else if (c->sup.state == RTD_SUP_RUN) {
        trajectory(c, in);
    } else if (in->wp) {
        c->diag.traj_rejected++; /* trajectories are taken only while running */
        c->diag.traj_last_err = RTD_E_ARG;
    }
}

/* RUN's commands: enter motor mode, repeat the previous command (hold), or the law. */
static void run_commands(rtd_ctl_t *c, rtd_ctl_cmd_t *cmd)
{
    const int n = c->model->n;
    rtd_ctl_diag_t *d = &c->diag;
    if (c->sup.entering) {
        set_all(cmd, n, RTD_CMD_ENTER);
    } else if (c->sup.hold) {
        d->hold_periods++;
        for (int j = 0; j < n; j++) {
            cmd[j] = c->prev[j];
            cmd[j].hold = 1;
        }
    } else if (!run(c, cmd)) {
        d->nonfinite++;
        rtd_sup_raise(&c->sup, RTD_FAULT_NONFINITE); /* row 11: stop in this period */
        soft_stop_of_g(c, cmd); /* run computed c->g for this c->q */
    }
}

/* Step 4: the last check, nothing non-finite leaves the step; the commands become prev. */
static void last_check(rtd_ctl_t *c, rtd_ctl_cmd_t *cmd)
{
    const int n = c->model->n;
    for (int j = 0; j < n; j++) {
        rtd_ctl_cmd_t *k = &cmd[j];
        if (k->kind == RTD_CMD_SET && !(rtd_isfinite(k->p_des) && rtd_isfinite(k->v_des) && rtd_isfinite(k->kp) &&
                                        rtd_isfinite(k->kd) && rtd_isfinite(k->t_ff))) {
            c->diag.guard++;
            k->p_des = rtd_isfinite(c->q[j]) ? c->q[j] : rtd_zero();
            k->v_des = rtd_zero();
            k->kp = rtd_zero();
            k->kd = c->p.joint[j].stop_kd;
            k->t_ff = rtd_zero();
        }
        c->prev[j] = *k;
    }
}

void rtd_ctl_step(rtd_ctl_t *c, const rtd_ctl_in_t *in, rtd_ctl_cmd_t *cmd)
{
    c->diag.periods++;

    /* 1. judgement */
    rtd_sup_events_t ev = { 0 };
    judge_all(c, in, &ev);
    loop_events(c, in, &ev);

    /* 2. supervisor */
    rtd_sup_step(&c->sup, &c->p.sup, &ev, in->dt);

    /* 3. trajectory and law */
    desired_state(c, in);
    switch (c->sup.state) {
    case RTD_SUP_INIT:
    case RTD_SUP_DISABLED:
        set_all(cmd, c->model->n, RTD_CMD_EXIT);
        break;
    case RTD_SUP_RUN:
        run_commands(c, cmd);
        break;
    case RTD_SUP_SOFT_STOP:
        soft_stop(c, cmd);
        break;
    }

    /* 4. the last check: nothing non-finite leaves the step */
    last_check(c, cmd);
}
