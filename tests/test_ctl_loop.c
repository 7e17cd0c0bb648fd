/*
 * The loop (rtd/linux/loop.h) with a simulated clock and a fake transport whose drives hold the arm
 * of the model (the dynamics integrated between periods, torque held as a drive holds it) and
 * inject faults: stalls that overrun a period, refused frames, lost replies.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/linux/loop.h"
#include "rtd/models.h"
#include "rtd_test.h"

#define T_NS 1000000
static const rtd_model_t *const M = &rtd_model_arm5;

/* ------------------------------------------------------------------ the simulated clock */
typedef struct {
    int64_t now;
    int64_t wake_latency;    /* added to every wake-up */
    int64_t releases[20000]; /* every release the loop slept until */
    int n_rel;
} fclock_t;

static int64_t fc_now(void *ctx)
{
    fclock_t *c = ctx;
    c->now += 200; /* every reading costs a little time */
    return c->now;
}

static void fc_sleep(void *ctx, int64_t t)
{
    fclock_t *c = ctx;
    if (c->n_rel < 20000) c->releases[c->n_rel++] = t;
    if (t > c->now) c->now = t;
    c->now += c->wake_latency;
}

/* ------------------------------------------------------------------ the fake drives */
typedef struct {
    fclock_t *clk;
    double q[5], qd[5];
    int motor;                 /* in motor mode */
    rtd_ctl_cmd_t last[5];     /* the commands the drives hold */
    int64_t last_t;            /* the plant's time */
    uint64_t period;           /* receive calls */
    /* fault injection */
    uint64_t stall_from, stall_to;   /* receive stalls 1.6 T in these periods */
    uint64_t refuse_from, refuse_to; /* send refuses every frame */
    uint64_t drop_from, drop_to;     /* no replies */
    /* what reached the "bus" */
    int frames_exit, frames_enter, frames_set;
    double max_tau_step;
    double prev_tff[5];
    int had_set[5];
} fake_t;

RTD_WS_DEFINE(WS, RTD_MAX_JOINTS);

static void plant_deriv(const fake_t *f, const double *x, double *dx)
{
    rtd_real_t q[5], qd[5], tau[5], qdd[5];
    to_real(q, x, 5);
    to_real(qd, x + 5, 5);
    for (int j = 0; j < 5; j++) {
        const rtd_ctl_cmd_t *c = &f->last[j];
        double t = 0;
        if (f->motor && c->kind == RTD_CMD_SET) {
            t = rtd_to_double(c->t_ff) + rtd_to_double(c->kp) * (rtd_to_double(c->p_des) - x[j]) +
                rtd_to_double(c->kd) * (rtd_to_double(c->v_des) - x[5 + j]);
        }
        tau[j] = rtd_from_double(t);
    }
    rtd_fd(M, &WS, q, qd, tau, NULL, 0, qdd);
    for (int j = 0; j < 5; j++) {
        dx[j] = x[5 + j];
        dx[5 + j] = rtd_to_double(qdd[j]);
    }
}

static void plant_advance(fake_t *f, double dt)
{
    if (!f->motor) { /* brakes on: the arm stays */
        memset(f->qd, 0, sizeof f->qd);
        return;
    }
    const int sub = 4;
    const double h = dt / sub;
    for (int s = 0; s < sub; s++) {
        double x[10], k1[10], k2[10], k3[10], k4[10], y[10];
        memcpy(x, f->q, sizeof f->q);
        memcpy(x + 5, f->qd, sizeof f->qd);
        plant_deriv(f, x, k1);
        for (int i = 0; i < 10; i++) y[i] = x[i] + h / 2 * k1[i];
        plant_deriv(f, y, k2);
        for (int i = 0; i < 10; i++) y[i] = x[i] + h / 2 * k2[i];
        plant_deriv(f, y, k3);
        for (int i = 0; i < 10; i++) y[i] = x[i] + h * k3[i];
        plant_deriv(f, y, k4);
        for (int i = 0; i < 10; i++) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        memcpy(f->q, x, sizeof f->q);
        memcpy(f->qd, x + 5, sizeof f->qd);
    }
}

static rtd_err_t f_open(void *self)
{
    (void)self;
    return RTD_OK;
}

static int64_t f_stamp(void *self)
{
    fake_t *f = self;
    return f->clk->now;
}

static void f_receive(void *self, rtd_ctl_fb_t *fb, int n, rtd_bus_status_t *st)
{
    fake_t *f = self;
    (void)st;
    const uint64_t k = f->period++;
    plant_advance(f, (double)(f->clk->now - f->last_t) * 1e-9);
    f->last_t = f->clk->now;
    if (k >= f->stall_from && k < f->stall_to) {
        f->clk->now += 3 * T_NS / 2 + T_NS / 10; /* 1.6 T of work in this period */
    }
    if (k >= f->drop_from && k < f->drop_to) return;
    for (int j = 0; j < n; j++) {
        fb[j].q = rtd_from_double(f->q[j]);
        fb[j].qd = rtd_from_double(f->qd[j]);
        fb[j].tau = rtd_zero();
        fb[j].seq++;
        fb[j].rx_ns = f->clk->now - 1000;
    }
}

static int f_send(void *self, const rtd_ctl_cmd_t *cmd, int n)
{
    fake_t *f = self;
    const uint64_t k = f->period - 1;
    if (k >= f->refuse_from && k < f->refuse_to) return n;
    for (int j = 0; j < n; j++) {
        f->last[j] = cmd[j];
        if (cmd[j].kind == RTD_CMD_ENTER) f->frames_enter++, f->motor = 1;
        if (cmd[j].kind == RTD_CMD_EXIT) f->frames_exit++, f->motor = 0;
        if (cmd[j].kind == RTD_CMD_SET) {
            f->frames_set++;
            const double t = rtd_to_double(cmd[j].t_ff);
            if (f->had_set[j]) f->max_tau_step = fmax(f->max_tau_step, fabs(t - f->prev_tff[j]));
            f->prev_tff[j] = t;
            f->had_set[j] = 1;
        } else {
            f->had_set[j] = 0;
        }
    }
    return 0;
}

static void f_close(void *self) { (void)self; }

static const rtd_transport_ops_t FAKE_OPS = { "fake", f_open, f_receive, f_send, f_stamp, f_close };

/* ------------------------------------------------------------------ the rig */
static fclock_t CLK;
static fake_t F;
static rtd_ctl_t CTL;
static rtd_loop_t L;
static rtd_ctl_params_t P;

static void rig(rtd_law_t law)
{
    memset(&CLK, 0, sizeof CLK);
    memset(&F, 0, sizeof F);
    CLK.now = 5 * 1000000000LL;
    CLK.wake_latency = 3000;
    F.clk = &CLK;
    F.last_t = CLK.now;
    F.stall_from = F.refuse_from = F.drop_from = UINT64_MAX;
    const double q0[5] = { 0.1, 0.3, 0.02, -0.2, 0.1 };
    memcpy(F.q, q0, sizeof q0);
    rtd_ctl_params_default(&P, M);
    P.law = law;
    P.sup.ramp_s = rtd_from_double(0.2);
    P.dyn_flags = 0;
    for (int j = 0; j < 5; j++) {
        P.joint[j].kp = rtd_from_double(100);
        P.joint[j].kd = rtd_from_double(20);
        P.joint[j].lim.step_max = rtd_from_double(5);
    }
    assert_int_equal(rtd_ctl_init(&CTL, M, &P), RTD_OK);
    memset(&L, 0, sizeof L);
    L.ctl = &CTL;
    L.tr.ops = &FAKE_OPS;
    L.tr.self = &F;
    L.clk.now_ns = fc_now;
    L.clk.sleep_until = fc_sleep;
    L.clk.ctx = &CLK;
    L.period_ns = T_NS;
    rtd_loop_prepare(&L);
}

static const rtd_real_t *WP;
static void submit_hook(void *ctx, const rtd_ctl_t *ctl, rtd_ctl_in_t *next)
{
    int *done = ctx;
    if (!*done && ctl->sup.state == RTD_SUP_RUN && rtd_ge(ctl->sup.ramp, rtd_one())) {
        next->wp = WP;
        next->wp_count = 1;
        *done = 1;
    }
}

static void test_ctl_loop_brings_up_and_tracks_on_the_dynamics(void **state)
{
    (void)state;
    rig(RTD_LAW_CT);
    static rtd_real_t wp[5];
    const double goal[5] = { 0.6, -0.3, 0.1, 0.5, -0.4 };
    to_real(wp, goal, 5);
    WP = wp;
    int done = 0;
    L.hook = submit_hook;
    L.hook_ctx = &done;
    rtd_loop_run(&L, 4000);
    assert_int_equal(L.st.periods, 4000u);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_RUN);
    assert_int_equal(done, 1);
    assert_int_equal(CTL.diag.traj_accepted, 1u);
    assert_int_equal(F.frames_enter, 5);
    assert_int_equal(F.frames_exit, 5 * 9); /* polls in INIT until the tenth fresh period */
    /* the arm reached the goal (computed torque at 1 kHz, torque held between periods) */
    for (int j = 0; j < 5; j++) assert_near(F.q[j], goal[j], TOL(2e-3, 5e-3));
    /* every torque on the bus moved by at most step_max per period */
    assert_true(F.max_tau_step <= 5.0 + 1e-9);
    /* statistics: one sample per period, no overrun, the releases on the grid */
    assert_int_equal(L.st.wake.count, 4000u);
    assert_int_equal(L.st.compute.count, 4000u);
    assert_int_equal(L.st.jitter.count, 3999u);
    assert_int_equal(L.st.overruns, 0u);
    for (int k = 1; k < CLK.n_rel; k++) assert_int_equal(CLK.releases[k] - CLK.releases[k - 1], T_NS);
    assert_true(L.st.wake.min >= 3000u);
    assert_int_equal(CTL.diag.miss_periods, 0u);
}

static void test_ctl_loop_overrun_skips_to_next_boundary(void **state)
{
    (void)state;
    rig(RTD_LAW_CT);
    F.stall_from = 500;
    F.stall_to = 501;
    rtd_loop_run(&L, 1000);
    /* one overrun, one boundary skipped, no catch-up: releases stay on the grid and each is
     * later than the one before */
    assert_int_equal(L.st.overruns, 1u);
    assert_int_equal(L.st.skipped, 1u);
    int gaps2 = 0;
    for (int k = 1; k < CLK.n_rel; k++) {
        const int64_t d = CLK.releases[k] - CLK.releases[k - 1];
        assert_true(d == T_NS || d == 2 * T_NS);
        assert_int_equal((CLK.releases[k] - CLK.releases[0]) % T_NS, 0);
        gaps2 += d == 2 * T_NS;
    }
    assert_int_equal(gaps2, 1);
    /* the true dt (2 T) reached the step: counted, still running */
    assert_int_equal(CTL.diag.overruns, 1u);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_RUN);
    assert_true(L.st.jitter.max >= (uint64_t)T_NS);
}

static void test_ctl_loop_three_overruns_stop(void **state)
{
    (void)state;
    rig(RTD_LAW_CT);
    F.stall_from = 300;
    F.stall_to = 303;
    rtd_loop_run(&L, 600);
    assert_int_equal(L.st.overruns, 3u);
    assert_int_equal(L.st.overrun_run_max, 3u);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_SOFT_STOP);
    assert_true(CTL.sup.faults & RTD_FAULT_OVERRUN);
}

static void test_ctl_loop_refused_frames_stop_then_disable(void **state)
{
    (void)state;
    rig(RTD_LAW_PD);
    F.refuse_from = 300;
    F.refuse_to = 302;
    rtd_loop_run(&L, 400);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_RUN); /* two refused periods: kept running */
    assert_int_equal(L.st.tx_refused, 10u);
    rig(RTD_LAW_PD);
    F.refuse_from = 300;
    F.refuse_to = 303;
    rtd_loop_run(&L, 310);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_SOFT_STOP);
    rig(RTD_LAW_PD);
    F.refuse_from = 300;
    F.refuse_to = 320;
    const int exits_before = 0;
    rtd_loop_run(&L, 400);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_DISABLED);
    assert_true(CTL.sup.faults & RTD_FAULT_TX_LONG);
    assert_int_equal(F.motor, 0); /* the exit-motor-mode frames went out once the bus took them */
    assert_true(F.frames_exit > exits_before);
}

static void test_ctl_loop_lost_replies_hold_then_stop(void **state)
{
    (void)state;
    rig(RTD_LAW_CT);
    F.drop_from = 400;
    F.drop_to = 402;
    rtd_loop_run(&L, 500);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_RUN);
    assert_int_equal(CTL.diag.hold_periods, 2u);
    rig(RTD_LAW_CT);
    F.drop_from = 400;
    F.drop_to = 1000;
    rtd_loop_run(&L, 403);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_SOFT_STOP);
    /* the arm is held by gravity compensation and the drives' damping: it barely moves */
    double q_at_stop[5];
    memcpy(q_at_stop, F.q, sizeof q_at_stop);
    rtd_loop_run(&L, 415);
    for (int j = 0; j < 5; j++) assert_near(F.q[j], q_at_stop[j], 0.02);
    rtd_loop_run(&L, 430);
    assert_int_equal(rtd_ctl_state(&CTL), RTD_SUP_DISABLED);
}

static volatile sig_atomic_t STOP;
static void stop_hook(void *ctx, const rtd_ctl_t *ctl, rtd_ctl_in_t *next)
{
    (void)ctx;
    (void)next;
    if (ctl->diag.periods == 250) STOP = 1;
}

static void test_ctl_loop_stop_flag_ends_the_loop(void **state)
{
    (void)state;
    rig(RTD_LAW_GRAVITY);
    STOP = 0;
    L.stop = &STOP;
    L.hook = stop_hook;
    rtd_loop_run(&L, 0);
    assert_int_equal(L.st.periods, 250u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ctl_loop_brings_up_and_tracks_on_the_dynamics),
        cmocka_unit_test(test_ctl_loop_overrun_skips_to_next_boundary),
        cmocka_unit_test(test_ctl_loop_three_overruns_stop),
        cmocka_unit_test(test_ctl_loop_refused_frames_stop_then_disable),
        cmocka_unit_test(test_ctl_loop_lost_replies_hold_then_stop),
        cmocka_unit_test(test_ctl_loop_stop_flag_ends_the_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
