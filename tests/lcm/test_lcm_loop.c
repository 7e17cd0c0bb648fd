/*
 * The control step (rtd/ctl.h) with LCM around it, on the 5-joint arm:
 *  - fault row 17 with the real step: a run without a monitor, with an absent one (never
 *    started) and with a slow one (20 ms per publish) send bit-identical commands every
 *    period; the slow and absent ones drop the oldest snapshots and count them;
 *  - the closed loop over LCM: the controller's side of the joint transport in this thread,
 *    the simulator's LCM front end (sim/lcm) in another, in lockstep; a trajectory and a mode
 *    command arrive as LCM messages through the command receiver, a bad trajectory is rejected
 *    and counted and never reaches the loop; the arm tracks, the desired state never jumps
 *    when a trajectory replaces a running one, and a stop over LCM reaches the drives as the
 *    controlled stop (checked from the simulator's log of the commands it received).
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <time.h>

#include "lcm_test.h"
#include "rtd/ctl.h"
#include "rtd/linux/lcmio.h"
#include "rtd/models.h"
#include "rtd_test.h"
#include "sim/lcm/sim_lcm.h"

#define T 1e-3
static const rtd_model_t *const model = &rtd_model_arm5;
#define N 5
static const double WP1[N] = { 0.5, -0.3, 0.05, 0.4, -0.3 };
static const double WP2[N] = { -0.4, 0.3, 0.1, -0.2, 0.2 };

static void sleep_us(long us)
{
    const struct timespec ts = { us / 1000000, (us % 1000000) * 1000L };
    nanosleep(&ts, NULL);
}

static int slow_publish(void *ctx, lcm_t *l, const char *ch, const void *data, unsigned len)
{
    (void)ctx;
    sleep_us(20000);
    return lcm_publish(l, ch, data, len);
}

/* ---------------------------------------------------------------- row 17, in process */
#define P17 3500
static rtd_ctl_cmd_t cmds[3][P17][N];

static void run17(int variant, rtd_lcm_mon_t *mon)
{
    static rtd_ctl_t c;
    static rtd_ctl_params_t p;
    static rtd_sim_lcm_t sim;
    rtd_ctl_params_default(&p, model);
    p.dyn_flags = RTD_DYN_FRICTION; /* the plant's friction is the model's */
    assert_int_equal(rtd_ctl_init(&c, model, &p), RTD_OK);
    const double q0[N] = { 0.1, 0.1, 0.0, 0.1, 0.1 };
    rtd_sim_lcm_init(&sim, model, q0, T);
    rtd_ctl_fb_t fb[N];
    memset(fb, 0, sizeof fb);
    rtd_real_t wp1[N], wp2[N];
    to_real(wp1, WP1, N);
    to_real(wp2, WP2, N);
    rtd_controller_status_t snap;
    memset(&snap, 0, sizeof snap);
    rtd_joint_command_t jc;
    rtd_joint_state_t st;
    int64_t now = 1000000; /* a simulated clock, ns: the same in every variant */
    for (int k = 0; k < P17; k++) {
        rtd_ctl_in_t in = { .fb = fb, .dt = rtd_from_double(T), .prev_tx_ns = k ? now - 500000 : 0 };
        if (k == 1200)
            in.wp = wp1, in.wp_count = 1;
        if (k == 2000)
            in.wp = wp2, in.wp_count = 1;
        rtd_ctl_step(&c, &in, cmds[variant][k]);
        if (mon) {
            rtd_lcm_status_from_ctl(&snap, &c, k, now / 1000);
            assert_int_equal(rtd_lcm_mon_push(mon, &snap), 1);
        }
        rtd_lcm_joint_from_cmd(cmds[variant][k], N, &jc);
        now += 1000000;
        if (variant == 2)
            sleep_us(200); /* paced, so the slow monitor publishes while the loop runs */
        if (rtd_sim_lcm_on_command(&sim, &jc)) {
            rtd_sim_lcm_state(&sim, &st);
            for (int j = 0; j < N; j++) {
                fb[j].q = rtd_from_double(st.q[j]);
                fb[j].qd = rtd_from_double(st.qd[j]);
                fb[j].tau = rtd_from_double(st.tau[j]);
                fb[j].temp_c = rtd_from_double(st.temp_c[j]);
                fb[j].has_temp = 1;
                fb[j].seq++;
                fb[j].rx_ns = now - 400000;
            }
        }
    }
    assert_int_equal(rtd_ctl_state(&c), RTD_SUP_RUN);
    for (int j = 0; j < N; j++)
        assert_near(sim.plant.q[j], WP2[j], 0.02);
}

static void test_row17_monitor_never_changes_the_commands(void **state)
{
    (void)state;
    static rtd_lcm_mon_t mon;
    run17(0, NULL);
    rtd_lcm_mon_cfg_t cfg = { .url = lcm_test_url(7721) };
    assert_int_equal(rtd_lcm_mon_open(&mon, &cfg), RTD_OK); /* absent: never started */
    run17(1, &mon);
    rtd_lcm_mon_poll(&mon);
    const uint32_t dropped_absent = rtd_ring_dropped(&mon.ring);
    rtd_lcm_mon_close(&mon);
    cfg.publish = slow_publish;
    assert_int_equal(rtd_lcm_mon_open(&mon, &cfg), RTD_OK);
    assert_int_equal(rtd_lcm_mon_start(&mon), RTD_OK);
    run17(2, &mon);
    rtd_lcm_mon_close(&mon);
    rtd_lcm_mon_poll(&mon);
    const uint32_t dropped_slow = rtd_ring_dropped(&mon.ring);
    printf("figure: row 17, %d periods: absent monitor dropped %u, slow monitor (20 ms/publish) dropped %u, "
           "published %u\n", P17, dropped_absent, dropped_slow, atomic_load(&mon.published));
    assert_memory_equal(cmds[1], cmds[0], sizeof cmds[0]);
    assert_memory_equal(cmds[2], cmds[0], sizeof cmds[0]);
    assert_int_equal(dropped_absent, P17 - RTD_LCM_MON_CAP);
    assert_true(dropped_slow > 0);
}

/* ---------------------------------------------------------------- the closed loop over LCM */
typedef struct {
    rtd_sim_lcm_t sim;
    rtd_lcm_joint_t tr;
    _Atomic int stop;
} sim_thread_t;

static void *sim_main(void *arg)
{
    sim_thread_t *s = arg;
    rtd_joint_state_t st;
    while (!atomic_load(&s->stop)) {
        if (rtd_lcm_joint_poll(&s->tr, 20) && rtd_sim_lcm_on_command(&s->sim, &s->tr.cmd)) {
            rtd_sim_lcm_state(&s->sim, &st);
            if (rtd_lcm_joint_send_state(&s->tr, &st) != RTD_OK)
                continue;
        }
    }
    return NULL;
}

static void publish_traj(lcm_t *l, const double *q, double nan_at_joint)
{
    rtd_trajectory_t m;
    memset(&m, 0, sizeof m);
    m.n = N;
    m.n_wp = 1;
    for (int j = 0; j < N; j++)
        m.wp[0][j] = q[j];
    if (nan_at_joint >= 0)
        m.wp[0][(int)nan_at_joint] = NAN;
    assert_int_equal(rtd_trajectory_t_publish(l, RTD_LCM_CH_TRAJECTORY, &m), 0);
}

static void test_closed_loop_over_lcm(void **state)
{
    (void)state;
    const char *url = lcm_test_url(7722);
    static sim_thread_t S;
    static rtd_ctl_t c;
    static rtd_ctl_params_t p;
    static rtd_lcm_joint_t tr;
    static rtd_lcm_cmdin_t cmdin;
    static rtd_lcm_mon_t mon;
    const double q0[N] = { 0.1, 0.1, 0.0, 0.1, 0.1 };
    rtd_sim_lcm_init(&S.sim, model, q0, T);
    char log_path[] = "build/lcm-loop-XXXXXX";
    const int fd = mkstemp(log_path);
    assert_true(fd >= 0);
    S.sim.log = fdopen(fd, "w+");
    assert_int_equal(rtd_lcm_joint_open(&S.tr, url, N, 1), RTD_OK);
    assert_int_equal(rtd_lcm_joint_open(&tr, url, N, 0), RTD_OK);
    /* this URL also carries the monitor's status, every period, and lockstep runs at several kHz:
     * the monitor thread publishes in bursts of a dozen between its sleeps, each of which reaches
     * both joint sockets; the default budget (8: what a joint port of its own needs) would end a
     * waiting poll before the reply is read */
    tr.rx_budget = S.tr.rx_budget = 64;
    /* commands on a port of their own: the joint and status traffic of a lockstep run (10 kHz)
     * would otherwise fill the receiver's socket whenever its thread is descheduled, and UDP
     * drops what does not fit (a real installation would do the same) */
    const char *cmd_url = "udpm://239.255.76.67:7724?ttl=0";
    rtd_lcm_cmdin_cfg_t ccfg = { .url = cmd_url };
    rtd_lcm_cmd_limits_from_model(&ccfg.lim, model);
    assert_int_equal(rtd_lcm_cmdin_open(&cmdin, &ccfg), RTD_OK);
    assert_int_equal(rtd_lcm_cmdin_start(&cmdin), RTD_OK);
    rtd_lcm_mon_cfg_t mcfg = { .url = url }; /* the status goes out too: tools/lcm-test-run records it */
    assert_int_equal(rtd_lcm_mon_open(&mon, &mcfg), RTD_OK);
    assert_int_equal(rtd_lcm_mon_start(&mon), RTD_OK);
    rtd_controller_status_t snap;
    memset(&snap, 0, sizeof snap);
    pthread_t th;
    assert_int_equal(pthread_create(&th, NULL, sim_main, &S), 0);
    lcm_t *op = lcm_create(cmd_url); /* the operator's side */
    rtd_ctl_params_default(&p, model);
    p.dyn_flags = RTD_DYN_FRICTION;
    assert_int_equal(rtd_ctl_init(&c, model, &p), RTD_OK);

    rtd_ctl_fb_t fb[N];
    memset(fb, 0, sizeof fb);
    rtd_ctl_cmd_t cmd[N];
    rtd_joint_command_t jc;
    rtd_lcm_cmd_t lc;
    int64_t prev_tx = 0;
    int first_run = -1, stopped_at = -1, missing = 0;
    double max_step[N] = { 0 }, q_d_prev[N] = { 0 };
    const int K = 4800;
    for (int k = 0; k < K; k++) {
        if (rtd_lcm_joint_poll(&tr, k ? 50 : 0))
            rtd_lcm_joint_to_fb(&tr, fb);
        else if (k)
            missing++;
        rtd_ctl_in_t in = { .fb = fb, .dt = rtd_from_double(T), .prev_tx_ns = prev_tx };
        /* accepted counts after the push into the ring, the rejections after the checks */
        const uint32_t before = atomic_load(&cmdin.diag.accepted) + rtd_lcm_cmdin_rejected(&cmdin);
        if (k == 1200)
            publish_traj(op, WP1, 2); /* a NaN: rejected before the loop */
        if (k == 1210)
            publish_traj(op, WP1, -1);
        if (k == 2000)
            publish_traj(op, WP2, -1); /* replaces the running one mid-motion */
        if (k == 4400) {
            rtd_mode_command_t m = { .mode = RTD_MODE_COMMAND_T_STOP };
            assert_int_equal(rtd_mode_command_t_publish(op, RTD_LCM_CH_MODE, &m), 0);
        }
        if (k == 1200 || k == 1210 || k == 2000 || k == 4400) /* lockstep: the command lands in this period */
            for (int w = 0; w < 2000 && atomic_load(&cmdin.diag.accepted) + rtd_lcm_cmdin_rejected(&cmdin) == before; w++)
                sleep_us(1000);
        if (rtd_lcm_cmdin_take(&cmdin, &lc))
            rtd_lcm_cmd_apply(&lc, &in);
        rtd_ctl_step(&c, &in, cmd);
        rtd_lcm_joint_from_cmd(cmd, N, &jc);
        prev_tx = rtd_lcm_stamp_ns(); /* before: the reply may arrive before publish returns */
        assert_int_equal(rtd_lcm_joint_send_cmd(&tr, &jc), RTD_OK);
        rtd_lcm_status_from_ctl(&snap, &c, k, rtd_lcm_utime());
        snap.cmd_accepted = (int32_t)atomic_load(&cmdin.diag.accepted);
        snap.cmd_rejected = (int32_t)rtd_lcm_cmdin_rejected(&cmdin);
        rtd_lcm_mon_push(&mon, &snap);
        if (rtd_ctl_state(&c) == RTD_SUP_RUN) {
            if (first_run < 0)
                first_run = k;
            else
                for (int j = 0; j < N; j++) {
                    const double d = fabs(rtd_to_double(c.q_d[j]) - q_d_prev[j]);
                    if (d > max_step[j])
                        max_step[j] = d;
                }
            for (int j = 0; j < N; j++)
                q_d_prev[j] = rtd_to_double(c.q_d[j]);
        }
        if (stopped_at < 0 && rtd_ctl_state(&c) == RTD_SUP_SOFT_STOP)
            stopped_at = k;
        if (k == 4399)
            for (int j = 0; j < N; j++)
                assert_near(S.sim.plant.q[j], WP2[j], 0.02);
    }
    atomic_store(&S.stop, 1);
    pthread_join(th, NULL);
    sleep_us(20000);
    rtd_lcm_mon_close(&mon);
    printf("figure: closed loop monitor: %u published, %u dropped\n", atomic_load(&mon.published),
           rtd_ring_dropped(&mon.ring));
    printf("figure: closed loop over LCM: %d periods, RUN from period %d, %d replies missing, "
           "max |q_d step| of joint 0 %.2e rad per period, stop at period %d, rejected commands %u\n",
           K, first_run, missing, max_step[0], stopped_at, rtd_lcm_cmdin_rejected(&cmdin));
    assert_true(first_run > 0 && first_run < 100);
    assert_true(missing < K / 100); /* lockstep on a loopback: losses are rare */
    assert_int_equal(atomic_load(&cmdin.diag.rej_nonfinite), 1);
    assert_int_equal(atomic_load(&cmdin.diag.accepted), 3);
    assert_int_equal(c.diag.traj_accepted, 2);
    /* no jump: the desired position moves at most by the planning speed limit per period */
    for (int j = 0; j < N; j++)
        assert_true(max_step[j] <= 1.01 * rtd_to_double(p.joint[j].traj_qd_max) * T);
    assert_int_equal(stopped_at, 4400);
    assert_int_equal(c.sup.faults & RTD_FAULT_STOP_REQ, RTD_FAULT_STOP_REQ);
    /* what reached the simulator after the stop: the controlled stop (kp 0, damping) */
    fflush(S.sim.log);
    rewind(S.sim.log);
    char line[4096];
    int soft = 0, after = 0;
    long seen = 0;
    while (fgets(line, sizeof line, S.sim.log)) {
        seen++;
        if (seen <= stopped_at + 1)
            continue;
        after++;
        char *bar = strchr(line, '|');
        int kind;
        double pd, vd, kp, kd, tff;
        if (bar && sscanf(bar + 1, "%d %lf %lf %lf %lf %lf", &kind, &pd, &vd, &kp, &kd, &tff) == 6 &&
            kind == RTD_JOINT_COMMAND_T_KIND_SET && kp == 0 && kd == rtd_to_double(p.joint[0].stop_kd) && vd == 0)
            soft++;
    }
    printf("figure: simulator log: %ld commands received, %d after the stop, %d of them the controlled stop\n", seen,
           after, soft);
    assert_true(after > 300);
    assert_int_equal(soft, after);
    fclose(S.sim.log);
    remove(log_path);
    lcm_destroy(op);
    rtd_lcm_cmdin_close(&cmdin);
    rtd_lcm_joint_close(&tr);
    rtd_lcm_joint_close(&S.tr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_row17_monitor_never_changes_the_commands),
        cmocka_unit_test(test_closed_loop_over_lcm),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
