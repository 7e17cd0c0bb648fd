/* LCM around the control loop (rtd/linux/lcmio.h). */
#define _GNU_SOURCE
#include "rtd/linux/lcmio.h"

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* The controller's and simulator's per-joint state (RTD_MAX_JOINTS) may hold more joints than
 * the .lcm types (RTD_LCM_MAX_JOINTS): every entry point that takes a joint count refuses a
 * larger one, saying so, and never truncates. */
static int too_many_joints(const int n, const char *what)
{
    if (n <= RTD_LCM_MAX_JOINTS)
        return 0;
    fprintf(stderr, "%s: the model has %d joints, the LCM message types hold %d (RTD_LCM_MAX_JOINTS): no LCM for it\n",
            what, n, RTD_LCM_MAX_JOINTS);
    return 1;
}
_Static_assert(RTD_TRAJ_MAX_WP == RTD_LCM_MAX_WP, "trajectory_t holds the planner's waypoints");
/* Every per-joint array of every message type (the files in lcm/) holds RTD_LCM_MAX_JOINTS. */
#define RTD_LCM_JOINT_ARRAYS_(X)                                                                                  \
    X(rtd_controller_status_t, q) X(rtd_controller_status_t, qd) X(rtd_controller_status_t, q_des)                 \
    X(rtd_controller_status_t, qd_des) X(rtd_controller_status_t, tau_cmd) X(rtd_controller_status_t, tau_meas)   \
    X(rtd_controller_status_t, fresh) X(rtd_joint_command_t, kind) X(rtd_joint_command_t, p_des)                  \
    X(rtd_joint_command_t, v_des) X(rtd_joint_command_t, kp) X(rtd_joint_command_t, kd) X(rtd_joint_command_t, t_ff) \
    X(rtd_joint_state_t, q) X(rtd_joint_state_t, qd) X(rtd_joint_state_t, tau) X(rtd_joint_state_t, temp_c)       \
    X(rtd_joint_state_t, has_temp) X(rtd_joint_state_t, err) X(rtd_setpoint_t, q) X(rtd_trajectory_t, wp[0])
#define RTD_LCM_HOLDS_JOINTS_(type, field)                                                                         \
    _Static_assert(RTD_LCM_ARRAY_LEN_(type, field) == RTD_LCM_MAX_JOINTS, #type "." #field " holds RTD_LCM_MAX_JOINTS");
RTD_LCM_JOINT_ARRAYS_(RTD_LCM_HOLDS_JOINTS_)
_Static_assert(RTD_CMD_NONE == RTD_JOINT_COMMAND_T_KIND_NONE && RTD_CMD_EXIT == RTD_JOINT_COMMAND_T_KIND_EXIT &&
                   RTD_CMD_ENTER == RTD_JOINT_COMMAND_T_KIND_ENTER && RTD_CMD_SET == RTD_JOINT_COMMAND_T_KIND_SET,
               "command kinds map one to one");
_Static_assert(RTD_SUP_INIT == RTD_CONTROLLER_STATUS_T_STATE_INIT && RTD_SUP_RUN == RTD_CONTROLLER_STATUS_T_STATE_RUN &&
                   RTD_SUP_SOFT_STOP == RTD_CONTROLLER_STATUS_T_STATE_SOFT_STOP &&
                   RTD_SUP_DISABLED == RTD_CONTROLLER_STATUS_T_STATE_DISABLED,
               "supervisor states map one to one");

int64_t rtd_lcm_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t rtd_lcm_stamp_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t rtd_lcm_utime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static void inc(_Atomic uint32_t *c) { atomic_fetch_add_explicit(c, 1u, memory_order_relaxed); }

static lcm_t *open_lcm(const char *url, const char *who)
{
    lcm_t *l = lcm_create(url);
    if (!l)
        fprintf(stderr, "%s: cannot open LCM at %s (is multicast routed? e.g. ip route add 224.0.0.0/4 dev lo)\n",
                who, url ? url : "the default URL (LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0)");
    return l;
}

static void copy_channel(char dst[64], const char *src, const char *dflt)
{
    snprintf(dst, 64, "%s", src ? src : dflt);
}

static int create_thread(pthread_t *th, void *(*fn)(void *), void *arg, const int policy, const int priority)
{
    pthread_attr_t a;
    int e = pthread_attr_init(&a);
    if (e)
        return e;
    const struct sched_param sp = { .sched_priority = priority };
    e = pthread_attr_setinheritsched(&a, PTHREAD_EXPLICIT_SCHED);
    if (!e)
        e = pthread_attr_setschedpolicy(&a, policy);
    if (!e)
        e = pthread_attr_setschedparam(&a, &sp);
    if (!e)
        e = pthread_attr_setstacksize(&a, RTD_LCM_THREAD_STACK);
    if (!e)
        e = pthread_create(th, &a, fn, arg);
    pthread_attr_destroy(&a);
    return e;
}

/* A thread that takes nothing from its creator (rtd/linux/lcmio.h, Threads): the creator may be the
 * loop's thread at its SCHED_FIFO priority, and a thread created with default attributes would
 * inherit that policy and priority. SIGINT and SIGTERM are blocked in it (the mask is inherited
 * at creation; the creator's own mask is restored after), so the kernel delivers them to a
 * thread that has them unblocked: the loop's. */
static rtd_err_t start_thread(pthread_t *th, void *(*fn)(void *), void *arg, const int priority, int *got,
                              int *why)
{
    sigset_t block, old;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, &old);
    *got = 0;
    *why = 0;
    int e = -1;
    if (priority > 0) {
        e = create_thread(th, fn, arg, SCHED_FIFO, priority);
        if (e == 0)
            *got = priority;
        else
            *why = e; /* EPERM without CAP_SYS_NICE or RLIMIT_RTPRIO; EINVAL out of 1..99 */
    }
    if (e != 0)
        e = create_thread(th, fn, arg, SCHED_OTHER, 0);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    return e == 0 ? RTD_OK : RTD_E_LCM_THREAD;
}

/* The fingerprint check before decoding: a wrong type is told apart from a broken one. */
static int fingerprint_is(const void *data, size_t len, int64_t hash)
{
    if (len < 8)
        return 0;
    const uint8_t *b = data;
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v = (v << 8) | b[i];
    return (int64_t)v == hash;
}

/* ================================================================ 1. monitor */
static int default_publish(void *ctx, lcm_t *lcm, const char *channel, const void *data, unsigned len)
{
    (void)ctx;
    return lcm_publish(lcm, channel, data, len);
}

rtd_err_t rtd_lcm_mon_open(rtd_lcm_mon_t *m, const rtd_lcm_mon_cfg_t *cfg)
{
    if (!m)
        return RTD_E_ARG;
    memset(m, 0, sizeof *m);
    if (cfg)
        m->cfg = *cfg;
    if (m->cfg.decim == 0)
        m->cfg.decim = 1;
    if (m->cfg.idle_us == 0)
        m->cfg.idle_us = 1000;
    if (!m->cfg.publish)
        m->cfg.publish = default_publish;
    copy_channel(m->channel, m->cfg.channel, RTD_LCM_CH_STATUS);
    rtd_err_t e = rtd_ring_init(&m->ring, m->store, sizeof m->store / sizeof m->store[0], RTD_LCM_MON_CAP,
                                sizeof(rtd_controller_status_t), RTD_RING_DROP_OLDEST);
    if (e != RTD_OK)
        return e;
    m->lcm = open_lcm(m->cfg.url, "monitor");
    return m->lcm ? RTD_OK : RTD_E_LCM_INIT;
}

int rtd_lcm_mon_push(rtd_lcm_mon_t *m, const rtd_controller_status_t *snap)
{
    return rtd_ring_push(&m->ring, snap);
}

int rtd_lcm_mon_poll(rtd_lcm_mon_t *m)
{
    int published = 0;
    while (rtd_ring_pop(&m->ring, &m->msg)) {
        if (m->msg.period < m->next_period) {
            inc(&m->skipped);
            continue;
        }
        m->next_period = m->msg.period + m->cfg.decim;
        m->msg.mon_pushed = rtd_ring_pushed(&m->ring);
        m->msg.mon_dropped = rtd_ring_dropped(&m->ring);
        m->msg.mon_publish_failed = (int32_t)atomic_load_explicit(&m->publish_failed, memory_order_relaxed);
        const int len = rtd_controller_status_t_encode(m->buf, 0, (int)sizeof m->buf, &m->msg);
        if (len < 0 || !m->lcm || m->cfg.publish(m->cfg.publish_ctx, m->lcm, m->channel, m->buf, (unsigned)len) != 0) {
            inc(&m->publish_failed);
            continue;
        }
        inc(&m->published);
        published++;
        if (atomic_load_explicit(&m->stop, memory_order_relaxed))
            break;
    }
    return published;
}

static void *mon_thread(void *arg)
{
    rtd_lcm_mon_t *m = arg;
    const struct timespec idle = { 0, (long)m->cfg.idle_us * 1000L };
    while (!atomic_load_explicit(&m->stop, memory_order_relaxed)) {
        if (rtd_lcm_mon_poll(m) == 0)
            nanosleep(&idle, NULL);
    }
    return NULL;
}

rtd_err_t rtd_lcm_mon_start(rtd_lcm_mon_t *m)
{
    if (!m || !m->lcm || m->running)
        return RTD_E_ARG;
    atomic_store(&m->stop, 0);
    const rtd_err_t e = start_thread(&m->thread, mon_thread, m, m->cfg.priority, &m->sched_priority, &m->sched_errno);
    if (e != RTD_OK)
        return e;
    m->running = 1;
    return RTD_OK;
}

void rtd_lcm_mon_close(rtd_lcm_mon_t *m)
{
    if (!m)
        return;
    if (m->running) {
        atomic_store(&m->stop, 1);
        pthread_join(m->thread, NULL);
        m->running = 0;
    }
    if (m->lcm)
        lcm_destroy(m->lcm);
    m->lcm = NULL;
}

void rtd_lcm_status_from_ctl(rtd_controller_status_t *s, const rtd_ctl_t *c, const int64_t period,
                             const int64_t utime)
{
    /* a program refuses LCM for a model the message does not hold (rtd_lcm_cmdin_open); never
     * write past the message's arrays should one call this anyway */
    const int n = c->model->n < RTD_LCM_MAX_JOINTS ? c->model->n : RTD_LCM_MAX_JOINTS;
    s->utime = utime;
    s->period = period;
    s->state = (int8_t)c->sup.state;
    s->faults = (int32_t)c->sup.faults;
    s->first_fault = (int32_t)c->sup.first_fault;
    s->ramp = rtd_to_double(c->sup.ramp);
    s->n = (int8_t)n;
    for (int j = 0; j < n; j++) {
        s->q[j] = rtd_to_double(c->q[j]);
        s->qd[j] = rtd_to_double(c->qd[j]);
        s->q_des[j] = rtd_to_double(c->q_d[j]);
        s->qd_des[j] = rtd_to_double(c->qd_d[j]);
        s->tau_cmd[j] = c->prev[j].kind == RTD_CMD_SET ? rtd_to_double(c->prev[j].t_ff) : 0.0;
        s->tau_meas[j] = rtd_to_double(c->tau_meas[j]);
        s->fresh[j] = (int8_t)c->fresh[j];
    }
    const rtd_ctl_diag_t *d = &c->diag;
    s->periods = (int64_t)d->periods;
    s->overruns = (int32_t)d->overruns;
    s->miss_periods = (int32_t)d->miss_periods;
    s->hold_periods = (int32_t)d->hold_periods;
    s->clamped = (int32_t)d->clamped;
    s->rate_limited = (int32_t)d->rate_limited;
    s->traj_accepted = (int32_t)d->traj_accepted;
    s->traj_rejected = (int32_t)d->traj_rejected;
    s->tx_refused = (int32_t)d->tx_refused;
    s->good_last100 = (int16_t)d->good_last100;
}

static void timing3(const rtd_tstats_t *t, int64_t *p50, int64_t *p99, int64_t *max)
{
    if (!t)
        return;
    *p50 = (int64_t)rtd_tstats_percentile(t, 500000);
    *p99 = (int64_t)rtd_tstats_percentile(t, 990000);
    *max = t->count ? (int64_t)t->max : 0;
}

void rtd_lcm_status_timing(rtd_controller_status_t *s, const rtd_tstats_t *period, const rtd_tstats_t *compute,
                           const rtd_tstats_t *latency)
{
    timing3(period, &s->period_p50_ns, &s->period_p99_ns, &s->period_max_ns);
    timing3(compute, &s->compute_p50_ns, &s->compute_p99_ns, &s->compute_max_ns);
    timing3(latency, &s->latency_p50_ns, &s->latency_p99_ns, &s->latency_max_ns);
}

/* ================================================================ 2. commands */
void rtd_lcm_cmd_limits_from_model(rtd_lcm_cmd_limits_t *lim, const rtd_model_t *model)
{
    memset(lim, 0, sizeof *lim);
    lim->n = model->n;
    for (int j = 0; j < model->n && j < RTD_LCM_MAX_JOINTS; j++) {
        const rtd_link_t *L = &model->links[j];
        const double lo = rtd_to_double(L->q_soft_min), hi = rtd_to_double(L->q_soft_max);
        if (!(L->flags & RTD_LINK_CONTINUOUS) && lo < hi) {
            lim->q_min[j] = lo;
            lim->q_max[j] = hi;
        } else { /* a continuous joint: a trajectory still must not wind it up */
            lim->q_min[j] = -4.0 * M_PI;
            lim->q_max[j] = 4.0 * M_PI;
        }
    }
}

static void set_where(int *where, int *wp_where, int j, int k)
{
    if (where)
        *where = j;
    if (wp_where)
        *wp_where = k;
}

/* Positions of k-th waypoint row: finite first (every one), then inside the limits. */
static rtd_err_t check_row(const double *q, const rtd_lcm_cmd_limits_t *lim, int k, int *where, int *wp_where)
{
    for (int j = 0; j < lim->n; j++)
        if (!isfinite(q[j])) {
            set_where(where, wp_where, j, k);
            return RTD_E_NOT_FINITE;
        }
    for (int j = 0; j < lim->n; j++)
        if (q[j] < lim->q_min[j] || q[j] > lim->q_max[j]) {
            set_where(where, wp_where, j, k);
            return RTD_E_LIMITS;
        }
    return RTD_OK;
}

/* Decode a whole message: -1 from LCM (truncated, malformed) is DECODE, fewer bytes than len
 * is SIZE (something was appended: not the message the sender encoded). */
#define DECODE_EXACT(T, data, len, msg)                                                         \
    do {                                                                                        \
        if ((len) > (size_t)INT32_MAX)                                                          \
            return RTD_E_LCM_SIZE;                                                              \
        const int used_ = T##_decode((data), 0, (int)(len), (msg));                             \
        if (used_ < 0)                                                                          \
            return RTD_E_LCM_DECODE;                                                            \
        if ((size_t)used_ != (len))                                                             \
            return RTD_E_LCM_SIZE;                                                              \
    } while (0)

/* A trajectory_t: n joints, 1..RTD_LCM_MAX_WP waypoints, each row finite and inside the limits. */
static rtd_err_t parse_trajectory(const void *data, const size_t len, const rtd_lcm_cmd_limits_t *lim,
                                  rtd_lcm_cmd_t *out, int *where, int *wp_where)
{
    const int n = lim->n;
    if (!fingerprint_is(data, len, __rtd_trajectory_t_get_hash()))
        return len < 8 ? RTD_E_LCM_DECODE : RTD_E_LCM_FINGERPRINT;
    rtd_trajectory_t msg;
    DECODE_EXACT(rtd_trajectory_t, data, len, &msg);
    if (msg.n != n || msg.n_wp < 1 || msg.n_wp > RTD_LCM_MAX_WP)
        return RTD_E_LCM_SIZE;
    for (int k = 0; k < msg.n_wp; k++) {
        const rtd_err_t e = check_row(msg.wp[k], lim, k, where, wp_where);
        if (e != RTD_OK)
            return e;
    }
    out->kind = RTD_LCM_CMD_TRAJ;
    out->mode = 0;
    out->n_wp = msg.n_wp;
    out->seq = msg.seq;
    out->utime = msg.utime;
    for (int k = 0; k < msg.n_wp; k++)
        for (int j = 0; j < n; j++)
            out->wp[k * n + j] = rtd_from_double(msg.wp[k][j]);
    return RTD_OK;
}

/* A setpoint_t: n joints, finite and inside the limits; a trajectory of one waypoint. */
static rtd_err_t parse_setpoint(const void *data, const size_t len, const rtd_lcm_cmd_limits_t *lim,
                                rtd_lcm_cmd_t *out, int *where, int *wp_where)
{
    const int n = lim->n;
    if (!fingerprint_is(data, len, __rtd_setpoint_t_get_hash()))
        return len < 8 ? RTD_E_LCM_DECODE : RTD_E_LCM_FINGERPRINT;
    rtd_setpoint_t msg;
    DECODE_EXACT(rtd_setpoint_t, data, len, &msg);
    if (msg.n != n)
        return RTD_E_LCM_SIZE;
    const rtd_err_t e = check_row(msg.q, lim, 0, where, wp_where);
    if (e != RTD_OK)
        return e;
    out->kind = RTD_LCM_CMD_TRAJ;
    out->mode = 0;
    out->n_wp = 1;
    out->seq = msg.seq;
    out->utime = msg.utime;
    for (int j = 0; j < n; j++)
        out->wp[j] = rtd_from_double(msg.q[j]);
    return RTD_OK;
}

/* A mode_command_t: enable .. disable. */
static rtd_err_t parse_mode(const void *data, const size_t len, rtd_lcm_cmd_t *out)
{
    if (!fingerprint_is(data, len, __rtd_mode_command_t_get_hash()))
        return len < 8 ? RTD_E_LCM_DECODE : RTD_E_LCM_FINGERPRINT;
    rtd_mode_command_t msg;
    DECODE_EXACT(rtd_mode_command_t, data, len, &msg);
    if (msg.mode < RTD_MODE_COMMAND_T_ENABLE || msg.mode > RTD_MODE_COMMAND_T_DISABLE)
        return RTD_E_LCM_MODE;
    out->kind = RTD_LCM_CMD_MODE;
    out->mode = (uint8_t)msg.mode;
    out->n_wp = 0;
    out->seq = msg.seq;
    out->utime = msg.utime;
    return RTD_OK;
}

rtd_err_t rtd_lcm_cmd_parse(const rtd_lcm_in_kind_t kind, const void *data, const size_t len,
                            const rtd_lcm_cmd_limits_t *lim, rtd_lcm_cmd_t *out, int *where, int *wp_where)
{
    set_where(where, wp_where, -1, -1);
    if (!data || !lim || !out || lim->n < 1 || lim->n > RTD_LCM_MAX_JOINTS)
        return RTD_E_ARG;
    switch (kind) {
    case RTD_LCM_IN_TRAJECTORY: return parse_trajectory(data, len, lim, out, where, wp_where);
    case RTD_LCM_IN_SETPOINT: return parse_setpoint(data, len, lim, out, where, wp_where);
    case RTD_LCM_IN_MODE: return parse_mode(data, len, out);
    }
    return RTD_E_ARG;
}

static void count_rejection(rtd_lcm_cmdin_t *c, const rtd_lcm_in_kind_t kind, const rtd_err_t e)
{
    switch (e) {
    case RTD_E_LCM_FINGERPRINT: inc(&c->diag.rej_fingerprint); break;
    case RTD_E_LCM_SIZE: inc(&c->diag.rej_size); break;
    case RTD_E_NOT_FINITE: inc(&c->diag.rej_nonfinite); break;
    case RTD_E_LIMITS: inc(&c->diag.rej_limits); break;
    case RTD_E_LCM_MODE: inc(&c->diag.rej_mode); break;
    default: inc(&c->diag.rej_decode); break;
    }
    atomic_store_explicit(&c->diag.last_err, (int)e, memory_order_relaxed);
    atomic_store_explicit(&c->diag.last_kind, (int)kind, memory_order_relaxed);
    atomic_fetch_add_explicit(&c->diag.handled, 1u, memory_order_release);
}

/* One datagram as read: on one of the three channels, checked and queued or counted; anything
 * else counted in `other` and forgotten. Returns 1 for a message on our channels. */
static int on_cmd_dgram(rtd_lcm_cmdin_t *c, const uint8_t *d, const size_t len, const int truncated)
{
    const char *ch;
    const uint8_t *payload;
    size_t plen;
    if (rtd_lcm_dgram_parse(d, len, &ch, &payload, &plen) != RTD_LCM_DG_MSG) {
        inc(&c->diag.other);
        return 0;
    }
    int k = 0;
    while (k < 3 && strcmp(ch, c->channel[k]) != 0)
        k++;
    if (k == 3) {
        inc(&c->diag.other);
        return 0;
    }
    const rtd_lcm_in_kind_t kind = (rtd_lcm_in_kind_t)k;
    inc(&c->diag.received);
    const rtd_err_t e = truncated ? RTD_E_LCM_SIZE
                                  : rtd_lcm_cmd_parse(kind, payload, plen, &c->cfg.lim, &c->scratch, NULL, NULL);
    if (e != RTD_OK) {
        count_rejection(c, kind, e);
        return 1;
    }
    if (rtd_ring_push(&c->ring, &c->scratch))
        inc(&c->diag.accepted);
    else
        inc(&c->diag.ring_full);
    atomic_fetch_add_explicit(&c->diag.handled, 1u, memory_order_release);
    return 1;
}

rtd_err_t rtd_lcm_cmdin_open(rtd_lcm_cmdin_t *c, const rtd_lcm_cmdin_cfg_t *cfg)
{
    if (c && cfg && too_many_joints(cfg->lim.n, "LCM commands"))
        return RTD_E_LCM_SIZE;
    if (!c || !cfg || cfg->lim.n < 1 || cfg->lim.n > RTD_LCM_MAX_JOINTS)
        return RTD_E_ARG;
    for (int j = 0; j < cfg->lim.n; j++)
        if (!isfinite(cfg->lim.q_min[j]) || !isfinite(cfg->lim.q_max[j]) || !(cfg->lim.q_min[j] <= cfg->lim.q_max[j]))
            return RTD_E_ARG;
    const char *ch[3] = { cfg->ch_traj ? cfg->ch_traj : RTD_LCM_CH_TRAJECTORY,
                          cfg->ch_setpoint ? cfg->ch_setpoint : RTD_LCM_CH_SETPOINT,
                          cfg->ch_mode ? cfg->ch_mode : RTD_LCM_CH_MODE };
    for (int k = 0; k < 3; k++) {
        const size_t n = strnlen(ch[k], RTD_LCM_CHANNEL_MAX + 1);
        if (n == 0 || n > RTD_LCM_CHANNEL_MAX)
            return RTD_E_ARG;
    }
    memset(c, 0, sizeof *c);
    c->cfg = *cfg;
    c->sock.rx_fd = c->sock.tx_fd = -1;
    for (int k = 0; k < 3; k++)
        copy_channel(c->channel[k], ch[k], NULL);
    const rtd_err_t e = rtd_ring_init(&c->ring, c->store, sizeof c->store / sizeof c->store[0], RTD_LCM_CMD_CAP,
                                      sizeof(rtd_lcm_cmd_t), RTD_RING_REFUSE_NEW);
    if (e != RTD_OK)
        return e;
    return rtd_lcm_udpm_open(&c->sock, cfg->url, 1, "commands");
}

int rtd_lcm_cmdin_handle(rtd_lcm_cmdin_t *c, const int timeout_ms)
{
    if (c->sock.rx_fd < 0)
        return 0;
    if (timeout_ms > 0 && !rtd_lcm_udpm_wait(&c->sock, timeout_ms))
        return 0;
    int handled = 0;
    for (int reads = 0; reads < RTD_LCM_CMDIN_BUDGET;) {
        const int got = rtd_lcm_udpm_recv(&c->sock, RTD_LCM_CMDIN_BUDGET - reads);
        if (got <= 0)
            break;
        for (int k = 0; k < got; k++)
            handled += on_cmd_dgram(c, c->sock.rx[k], c->sock.rx_len[k], c->sock.rx_truncated[k]);
        reads += got;
    }
    return handled;
}

static void *cmdin_thread(void *arg)
{
    rtd_lcm_cmdin_t *c = arg;
    while (!atomic_load_explicit(&c->stop, memory_order_relaxed))
        rtd_lcm_cmdin_handle(c, 50);
    return NULL;
}

rtd_err_t rtd_lcm_cmdin_start(rtd_lcm_cmdin_t *c)
{
    if (!c || c->sock.rx_fd < 0 || c->running)
        return RTD_E_ARG;
    atomic_store(&c->stop, 0);
    const rtd_err_t e =
        start_thread(&c->thread, cmdin_thread, c, c->cfg.priority, &c->sched_priority, &c->sched_errno);
    if (e != RTD_OK)
        return e;
    c->running = 1;
    return RTD_OK;
}

void rtd_lcm_cmd_apply(const rtd_lcm_cmd_t *c, rtd_ctl_in_t *in)
{
    if (c->kind == RTD_LCM_CMD_TRAJ) {
        in->wp = c->wp;
        in->wp_count = c->n_wp;
        return;
    }
    switch (c->mode) {
    case RTD_MODE_COMMAND_T_ENABLE:
    case RTD_MODE_COMMAND_T_RESET: in->reset = 1; break;
    case RTD_MODE_COMMAND_T_STOP: in->stop = 1; break;
    case RTD_MODE_COMMAND_T_DISABLE: in->disable = 1; break;
    default: break;
    }
}

int rtd_lcm_cmdin_take(rtd_lcm_cmdin_t *c, rtd_lcm_cmd_t *out) { return rtd_ring_pop(&c->ring, out); }

uint32_t rtd_lcm_cmdin_rejected(const rtd_lcm_cmdin_t *c)
{
    return atomic_load(&c->diag.rej_decode) + atomic_load(&c->diag.rej_fingerprint) +
           atomic_load(&c->diag.rej_size) + atomic_load(&c->diag.rej_nonfinite) +
           atomic_load(&c->diag.rej_limits) + atomic_load(&c->diag.rej_mode);
}

void rtd_lcm_cmdin_close(rtd_lcm_cmdin_t *c)
{
    if (!c)
        return;
    if (c->running) {
        atomic_store(&c->stop, 1);
        pthread_join(c->thread, NULL);
        c->running = 0;
    }
    rtd_lcm_udpm_close(&c->sock);
}

/* ================================================================ 3. joint transport */
static int all_finite(const double *x, int n)
{
    for (int j = 0; j < n; j++)
        if (!isfinite(x[j]))
            return 0;
    return 1;
}

static rtd_err_t check_state(const rtd_lcm_joint_t *t, const void *data, size_t len, rtd_joint_state_t *m)
{
    if (!fingerprint_is(data, len, __rtd_joint_state_t_get_hash()))
        return len < 8 ? RTD_E_LCM_DECODE : RTD_E_LCM_FINGERPRINT;
    DECODE_EXACT(rtd_joint_state_t, data, len, m);
    if (m->n != t->n)
        return RTD_E_LCM_SIZE;
    if (!all_finite(m->q, t->n) || !all_finite(m->qd, t->n) || !all_finite(m->tau, t->n) ||
        !all_finite(m->temp_c, t->n))
        return RTD_E_NOT_FINITE;
    return RTD_OK;
}

static rtd_err_t check_cmd(const rtd_lcm_joint_t *t, const void *data, size_t len, rtd_joint_command_t *m)
{
    if (!fingerprint_is(data, len, __rtd_joint_command_t_get_hash()))
        return len < 8 ? RTD_E_LCM_DECODE : RTD_E_LCM_FINGERPRINT;
    DECODE_EXACT(rtd_joint_command_t, data, len, m);
    if (m->n != t->n)
        return RTD_E_LCM_SIZE;
    for (int j = 0; j < t->n; j++)
        if (m->kind[j] < RTD_JOINT_COMMAND_T_KIND_NONE || m->kind[j] > RTD_JOINT_COMMAND_T_KIND_SET)
            return RTD_E_LCM_MODE;
    if (!all_finite(m->p_des, t->n) || !all_finite(m->v_des, t->n) || !all_finite(m->kp, t->n) ||
        !all_finite(m->kd, t->n) || !all_finite(m->t_ff, t->n))
        return RTD_E_NOT_FINITE;
    return RTD_OK;
}

int rtd_lcm_fresh_check(rtd_lcm_fresh_t *f, const int32_t seq, const int64_t utime)
{
    const uint32_t s = (uint32_t)seq;
    /* serial-number arithmetic (RFC 1982): newer when 0 < s - last < 2^31, modulo 2^32 */
    const uint32_t ahead = s - f->seq;
    if (!f->have || (ahead != 0 && ahead < 0x80000000u && utime >= f->utime)) {
        f->have = 1;
        f->seq = s;
        f->utime = utime;
        f->run = 0;
        return 1;
    }
    if (utime <= f->utime) { /* a replay, a duplicate, or a clock that went back: never resyncs */
        f->run = 0;
        return 0;
    }
    const int follows = f->run > 0 && s == f->run_seq + 1u && utime >= f->run_utime;
    f->run = follows ? f->run + 1 : 1;
    f->run_seq = s;
    f->run_utime = utime;
    if (f->run < RTD_LCM_RESYNC)
        return 0;
    f->seq = s;
    f->utime = utime;
    f->run = 0;
    f->resyncs++;
    return 1;
}

/* One datagram of this side's channel: checked, judged, taken. */
static void on_joint_msg(rtd_lcm_joint_t *t, const uint8_t *payload, const size_t len, const int truncated,
                         const int64_t rx_ns)
{
    rtd_err_t e = RTD_E_LCM_SIZE;
    int32_t seq = 0;
    int64_t utime = 0;
    /* decoded into a scratch copy first: a rejected message must not touch the newest one */
    rtd_joint_command_t mc;
    rtd_joint_state_t ms;
    t->diag.rx_arrived++;
    if (!truncated) {
        if (t->sim_side) {
            e = check_cmd(t, payload, len, &mc);
            seq = mc.seq;
            utime = mc.utime;
        } else {
            e = check_state(t, payload, len, &ms);
            seq = ms.seq;
            utime = ms.utime;
        }
    }
    if (e != RTD_OK) {
        t->diag.rx_bad++;
        t->diag.last_err = e;
        return;
    }
    const uint32_t resyncs = t->fresh.resyncs;
    if (!rtd_lcm_fresh_check(&t->fresh, seq, utime)) {
        t->diag.rx_stale++;
        t->diag.last_err = RTD_E_LCM_STALE;
        return;
    }
    t->diag.rx_resync += t->fresh.resyncs - resyncs;
    if (t->sim_side)
        t->cmd = mc;
    else
        t->state = ms;
    if (t->unread)
        t->diag.rx_overwritten++;
    t->unread = 1;
    t->rx_ns = rx_ns; /* the kernel's receive time: a reply that waited in the socket is as old as it is */
    t->rx_count++;
    t->diag.rx_msgs++;
    if (t->on_msg) {
        t->unread = 0;
        t->on_msg(t->on_msg_ctx, t);
    }
}

/* Datagram k of the last read: classified, and taken when it is on this side's channel. */
static void on_joint_dgram(rtd_lcm_joint_t *t, const int k)
{
    const char *ch;
    const uint8_t *payload;
    size_t plen;
    switch (rtd_lcm_dgram_parse(t->sock.rx[k], t->sock.rx_len[k], &ch, &payload, &plen)) {
    case RTD_LCM_DG_MSG:
        if (strcmp(ch, t->rx_channel) == 0)
            on_joint_msg(t, payload, plen, t->sock.rx_truncated[k], t->sock.rx_ns[k]);
        else
            t->diag.rx_other++;
        break;
    case RTD_LCM_DG_FRAGMENT: t->diag.rx_fragment++; break;
    case RTD_LCM_DG_JUNK: t->diag.rx_junk++; break;
    }
}

rtd_err_t rtd_lcm_joint_open(rtd_lcm_joint_t *t, const char *url, const int n, const int sim_side)
{
    if (t && too_many_joints(n, "LCM joint transport"))
        return RTD_E_LCM_SIZE;
    if (!t || n < 1 || n > RTD_LCM_MAX_JOINTS)
        return RTD_E_ARG;
    memset(t, 0, sizeof *t);
    t->sock.rx_fd = t->sock.tx_fd = -1;
    t->n = n;
    t->sim_side = sim_side ? 1 : 0;
    t->rx_budget = RTD_LCM_RX_BUDGET;
    copy_channel(t->rx_channel, NULL, sim_side ? RTD_LCM_CH_JOINT_COMMAND : RTD_LCM_CH_JOINT_STATE);
    copy_channel(t->tx_channel, NULL, sim_side ? RTD_LCM_CH_JOINT_STATE : RTD_LCM_CH_JOINT_COMMAND);
    t->tx_head = rtd_lcm_dgram_header(t->tx, sizeof t->tx, t->tx_channel);
    if (t->tx_head < 0)
        return RTD_E_ARG;
    return rtd_lcm_udpm_open(&t->sock, url, 1, "joint transport");
}

int rtd_lcm_joint_poll(rtd_lcm_joint_t *t, const int timeout_ms)
{
    if (t->sock.rx_fd < 0)
        return 0;
    const int budget = t->rx_budget > 0 ? t->rx_budget : 1;
    const int64_t deadline = timeout_ms > 0 ? rtd_lcm_now_ns() + (int64_t)timeout_ms * 1000000 : 0;
    const uint32_t before = t->diag.rx_msgs;
    int reads = 0;
    for (;;) {
        while (reads < budget) {
            const int got = rtd_lcm_udpm_recv(&t->sock, budget - reads);
            if (got == 0)
                break;
            if (got < 0) {
                t->diag.rx_error++;
                reads = budget; /* no retry in this call */
                break;
            }
            reads += got;
            t->diag.rx_read += (uint32_t)got;
            for (int k = 0; k < got; k++)
                on_joint_dgram(t, k);
        }
        t->diag.rx_kernel_drops = t->sock.rx_kernel_drops;
        if (reads >= budget) {
            t->diag.rx_budget_hit++;
            break;
        }
        if (t->diag.rx_msgs != before || timeout_ms <= 0)
            break;
        const int64_t left_ms = (deadline - rtd_lcm_now_ns() + 999999) / 1000000;
        if (left_ms <= 0 || !rtd_lcm_udpm_wait(&t->sock, (int)left_ms))
            break;
    }
    const int got = t->unread;
    t->unread = 0;
    return got;
}

static rtd_err_t send_buf(rtd_lcm_joint_t *t, const int len)
{
    if (len < 0 || rtd_lcm_udpm_send(&t->sock, t->tx, (size_t)(t->tx_head + len)) != RTD_OK) {
        t->diag.tx_fail++;
        t->diag.last_err = RTD_E_LCM_PUBLISH;
        return RTD_E_LCM_PUBLISH;
    }
    t->diag.tx_msgs++;
    return RTD_OK;
}

rtd_err_t rtd_lcm_joint_send_cmd(rtd_lcm_joint_t *t, rtd_joint_command_t *cmd)
{
    if (t->sim_side)
        return RTD_E_ARG;
    cmd->utime = rtd_lcm_utime();
    cmd->seq = (int32_t)t->tx_seq++;
    cmd->n = (int8_t)t->n;
    return send_buf(t, rtd_joint_command_t_encode(t->tx, t->tx_head, (int)sizeof t->tx - t->tx_head, cmd));
}

rtd_err_t rtd_lcm_joint_send_state(rtd_lcm_joint_t *t, rtd_joint_state_t *st)
{
    if (!t->sim_side)
        return RTD_E_ARG;
    st->utime = rtd_lcm_utime();
    st->seq = (int32_t)t->tx_seq++;
    st->n = (int8_t)t->n;
    return send_buf(t, rtd_joint_state_t_encode(t->tx, t->tx_head, (int)sizeof t->tx - t->tx_head, st));
}

void rtd_lcm_joint_close(rtd_lcm_joint_t *t)
{
    if (t)
        rtd_lcm_udpm_close(&t->sock);
}

void rtd_lcm_joint_to_fb(const rtd_lcm_joint_t *t, rtd_ctl_fb_t *fb)
{
    const rtd_joint_state_t *m = &t->state;
    for (int j = 0; j < t->n; j++) {
        fb[j].q = rtd_from_double(m->q[j]);
        fb[j].qd = rtd_from_double(m->qd[j]);
        fb[j].tau = rtd_from_double(m->tau[j]);
        fb[j].temp_c = rtd_from_double(m->temp_c[j]);
        fb[j].has_temp = m->has_temp[j] ? 1 : 0;
        fb[j].err = (uint8_t)m->err[j];
        fb[j].seq = t->rx_count;
        fb[j].rx_ns = t->rx_ns;
    }
}

void rtd_lcm_joint_from_cmd(const rtd_ctl_cmd_t *cmd, const int n, rtd_joint_command_t *out)
{
    memset(out, 0, sizeof *out);
    out->n = (int8_t)n;
    for (int j = 0; j < n; j++) {
        out->kind[j] = (int8_t)cmd[j].kind; /* RTD_CMD_* = KIND_* */
        out->p_des[j] = rtd_to_double(cmd[j].p_des);
        out->v_des[j] = rtd_to_double(cmd[j].v_des);
        out->kp[j] = rtd_to_double(cmd[j].kp);
        out->kd[j] = rtd_to_double(cmd[j].kd);
        out->t_ff[j] = rtd_to_double(cmd[j].t_ff);
    }
}
