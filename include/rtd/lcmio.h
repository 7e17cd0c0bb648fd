/*
 * rtd/lcmio.h - LCM around the control loop (Linux only: src/linux/lcmio.c). Not for the core.
 *
 * Three parts, each with its own lcm_t, so none of them waits on another:
 *
 *  1. The monitor (rtd_lcm_mon_t). The loop calls rtd_lcm_mon_push once per period with a
 *     status snapshot (an rtd_controller_status_t it fills); the push is a copy into a
 *     drop-oldest SPSC ring (rtd/ring.h): wait-free, no system call, no lock, no allocation,
 *     the same work whether the monitor thread is fast, slow, stuck or absent (fault row 17).
 *     The monitor thread pops, keeps one snapshot in `decim` periods (by period index, so drops
 *     do not shift it), stamps the ring's counters into it (mon_pushed, mon_dropped,
 *     mon_publish_failed), encodes it into its own buffer (_encode, never _publish) and
 *     publishes it with lcm_publish on the status channel.
 *
 *  2. The command receiver (rtd_lcm_cmdin_t). A thread subscribed to the trajectory, setpoint
 *     and mode channels; every message is checked by rtd_lcm_cmd_parse (below) and only a valid
 *     one goes to the loop through a second, refuse-new SPSC ring (a stop is never overwritten);
 *     the loop takes them with rtd_lcm_cmdin_take (wait-free). Rejections are counted per
 *     reason, the last error and channel kept; nothing invalid ever reaches the loop.
 *
 *  3. The joint transport (rtd_lcm_joint_t): joint states in, joint commands out, for a
 *     controller and a simulator that have no CAN bus between them. Receiving drains the
 *     socket without blocking (lcm_handle_timeout with 0 ms); sending encodes into the
 *     transport's buffer and calls lcm_publish (a UDP send). Unlike SocketCAN this path runs
 *     inside LCM's library (glib, its own receive buffers), so it is a transport for
 *     simulation and tests, not a hard real-time one.
 *
 * Untrusted input (rtd_lcm_cmd_parse and the joint transport's receive). Invariants, tested:
 *  - never reads past len; a message shorter than its type is RTD_E_LCM_DECODE, one with bytes
 *    past its end RTD_E_LCM_SIZE;
 *  - the first 8 bytes must be the type's fingerprint (RTD_E_LCM_FINGERPRINT);
 *  - the joint count must be the controller's, the waypoint count 1..RTD_LCM_MAX_WP
 *    (RTD_E_LCM_SIZE);
 *  - every value used is finite (RTD_E_NOT_FINITE) and every position inside the joint's soft
 *    limits (RTD_E_LIMITS); a mode is one of mode_command_t's (RTD_E_LCM_MODE).
 * A rejected message changes nothing but the counters.
 *
 * URLs: NULL means LCM's default (LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0). Tests
 * use LCM only inside a network namespace of their own (tests/lcm/).
 *
 * Memory: every object is the caller's (static: the monitor holds its ring, tens of KiB);
 * LCM allocates inside lcm_create and while handling; nothing here allocates.
 * Threads: push (monitor), take (commands) and the joint transport's calls are the loop's;
 * the monitor and the command receiver each run their own thread between start and close.
 */
#ifndef RTD_LCMIO_H
#define RTD_LCMIO_H

#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "rtd/ctl.h"
#include "rtd/err.h"
#include "rtd/model.h"
#include "rtd/real.h"
#include "rtd/ring.h"
#include "rtd/tstats.h"
#include "rtd_controller_status_t.h"
#include "rtd_joint_command_t.h"
#include "rtd_joint_state_t.h"
#include "rtd_mode_command_t.h"
#include "rtd_setpoint_t.h"
#include "rtd_trajectory_t.h"

#define RTD_LCM_MAX_JOINTS 16 /* the fixed arrays of the .lcm types */
#define RTD_LCM_MAX_WP 16     /* trajectory_t's waypoints */

#define RTD_LCM_CH_STATUS "RTD_STATUS"
#define RTD_LCM_CH_TRAJECTORY "RTD_TRAJECTORY"
#define RTD_LCM_CH_SETPOINT "RTD_SETPOINT"
#define RTD_LCM_CH_MODE "RTD_MODE"
#define RTD_LCM_CH_JOINT_STATE "RTD_JOINT_STATE"
#define RTD_LCM_CH_JOINT_COMMAND "RTD_JOINT_COMMAND"

/* The publish seam: lcm_publish by default; tests put a slow or failing channel here.
 * Returns 0 on success. Called from the monitor thread only. */
typedef int (*rtd_lcm_publish_fn)(void *ctx, lcm_t *lcm, const char *channel, const void *data, unsigned len);

/* ---------------------------------------------------------------- 1. monitor */
#define RTD_LCM_MON_CAP 64 /* snapshots in the ring (power of two): 64 ms at 1 kHz */

typedef struct {
    const char *url;          /* NULL: LCM's default */
    const char *channel;      /* NULL: RTD_LCM_CH_STATUS */
    uint32_t decim;           /* publish one snapshot in decim periods; 0 or 1: every one */
    uint32_t idle_us;         /* the thread's sleep when the ring is empty (0: 1000) */
    rtd_lcm_publish_fn publish; /* NULL: lcm_publish */
    void *publish_ctx;
} rtd_lcm_mon_cfg_t;

typedef struct {
    rtd_lcm_mon_cfg_t cfg;
    char channel[64];
    lcm_t *lcm;
    rtd_ring_t ring;
    rtd_ring_word_t store[RTD_RING_STORAGE(RTD_LCM_MON_CAP, sizeof(rtd_controller_status_t))];
    pthread_t thread;
    int running;
    _Atomic int stop;
    /* the monitor thread's own */
    rtd_controller_status_t msg;
    uint8_t buf[4096];
    int64_t next_period;      /* the next period index to publish */
    _Atomic uint32_t published, publish_failed, skipped; /* skipped: decimated away */
} rtd_lcm_mon_t;

/* Open the monitor's lcm_t (RTD_E_LCM_INIT with a message on stderr naming the URL) and its
 * ring; the thread is not started. cfg may be NULL (defaults). */
RTD_MUST_USE rtd_err_t rtd_lcm_mon_open(rtd_lcm_mon_t *m, const rtd_lcm_mon_cfg_t *cfg);
/* Start the monitor thread (RTD_E_LCM_THREAD). A monitor that is opened and never started is
 * an absent monitor: pushes still succeed and overwrite the oldest snapshots. */
RTD_MUST_USE rtd_err_t rtd_lcm_mon_start(rtd_lcm_mon_t *m);
/* The loop: copy one snapshot into the ring. Wait-free; always succeeds (1). */
int rtd_lcm_mon_push(rtd_lcm_mon_t *m, const rtd_controller_status_t *snap);
/* The monitor's work, one pass: pop everything queued, publish the decimated snapshots.
 * Returns how many were published. The thread calls it; a test without the thread may. */
int rtd_lcm_mon_poll(rtd_lcm_mon_t *m);
/* Stop the thread (after its current publish), publish nothing more, destroy the lcm_t
 * (a poll after close only drains the ring: its snapshots count as publish_failed). */
void rtd_lcm_mon_close(rtd_lcm_mon_t *m);

/*
 * Fill a snapshot from the control context after its step (the loop's thread, inside the
 * period: O(n), no system call). period: the period's index; utime: the loop's clock, us.
 * Timing fields and bus loads are left as they are (set them with rtd_lcm_status_timing every
 * so many periods: a percentile walks the whole histogram); the monitor's fields are the
 * monitor's. tau_cmd is the t_ff sent this period.
 */
void rtd_lcm_status_from_ctl(rtd_controller_status_t *s, const rtd_ctl_t *c, int64_t period, int64_t utime);
/* p50, p99 and max of the period jitter, compute time and wake-up latency histograms (any may
 * be NULL: its fields stay). O(histogram), a few microseconds: not every period. */
void rtd_lcm_status_timing(rtd_controller_status_t *s, const rtd_tstats_t *period, const rtd_tstats_t *compute,
                           const rtd_tstats_t *latency);

/* ---------------------------------------------------------------- 2. commands */
typedef enum { RTD_LCM_IN_TRAJECTORY = 0, RTD_LCM_IN_SETPOINT = 1, RTD_LCM_IN_MODE = 2 } rtd_lcm_in_kind_t;

/* What the loop receives. A setpoint arrives as a trajectory of one waypoint. */
typedef enum { RTD_LCM_CMD_TRAJ = 1, RTD_LCM_CMD_MODE = 2 } rtd_lcm_cmd_kind_t;
typedef struct {
    uint8_t kind;             /* rtd_lcm_cmd_kind_t */
    uint8_t mode;             /* RTD_LCM_CMD_MODE: RTD_MODE_COMMAND_T_* (1 enable .. 4 disable) */
    int16_t n_wp;             /* RTD_LCM_CMD_TRAJ: waypoints */
    int32_t seq;              /* the message's seq */
    int64_t utime;            /* the message's utime, us */
    rtd_real_t wp[RTD_LCM_MAX_WP * RTD_LCM_MAX_JOINTS]; /* n_wp x n, row-major (rtd_ctl_in_t.wp) */
} rtd_lcm_cmd_t;

/* What commands are checked against: the controller's joints and soft limits. */
typedef struct {
    int n;                                   /* joints, 1..RTD_LCM_MAX_JOINTS */
    double q_min[RTD_LCM_MAX_JOINTS], q_max[RTD_LCM_MAX_JOINTS]; /* soft limits, rad (m) */
} rtd_lcm_cmd_limits_t;

/* Soft limits from the model's position limits (continuous joints: +-4 pi). */
void rtd_lcm_cmd_limits_from_model(rtd_lcm_cmd_limits_t *lim, const rtd_model_t *model);

/*
 * Check one message of the channel kind `kind` (data, len: the bytes as received) and convert
 * it into *out. Returns RTD_OK, or the first problem (RTD_E_LCM_FINGERPRINT, RTD_E_LCM_DECODE,
 * RTD_E_LCM_SIZE, RTD_E_NOT_FINITE, RTD_E_LIMITS, RTD_E_LCM_MODE, RTD_E_ARG) with *out
 * untouched; *where (if not NULL) receives the offending joint or -1, *wp_where the
 * waypoint or -1. Pure; any thread.
 */
RTD_MUST_USE rtd_err_t rtd_lcm_cmd_parse(rtd_lcm_in_kind_t kind, const void *data, size_t len,
                                         const rtd_lcm_cmd_limits_t *lim, rtd_lcm_cmd_t *out, int *where,
                                         int *wp_where);

#define RTD_LCM_CMD_CAP 16 /* commands waiting for the loop */

typedef struct {
    _Atomic uint32_t received;        /* messages on the three channels */
    _Atomic uint32_t accepted;        /* valid and queued for the loop */
    _Atomic uint32_t ring_full;       /* valid but the loop's ring was full: dropped, counted */
    _Atomic uint32_t rej_decode, rej_fingerprint, rej_size, rej_nonfinite, rej_limits, rej_mode;
    _Atomic int last_err;             /* rtd_err_t of the last rejection, 0 none */
    _Atomic int last_kind;            /* its rtd_lcm_in_kind_t */
    _Atomic uint32_t handled;         /* messages whose judgement is complete (queued, dropped or
                                         rejected): lockstep waits on it (rtd/lockstep.h) */
} rtd_lcm_cmd_diag_t;

typedef struct {
    const char *url;                  /* NULL: LCM's default */
    const char *ch_traj, *ch_setpoint, *ch_mode; /* NULL: RTD_LCM_CH_* */
    rtd_lcm_cmd_limits_t lim;
} rtd_lcm_cmdin_cfg_t;

typedef struct {
    rtd_lcm_cmdin_cfg_t cfg;
    lcm_t *lcm;
    lcm_subscription_t *sub[3];
    rtd_ring_t ring;
    rtd_ring_word_t store[RTD_RING_STORAGE(RTD_LCM_CMD_CAP, sizeof(rtd_lcm_cmd_t))];
    rtd_lcm_cmd_t scratch;            /* the receiver thread's */
    pthread_t thread;
    int running;
    _Atomic int stop;
    rtd_lcm_cmd_diag_t diag;
} rtd_lcm_cmdin_t;

/* Open and subscribe (RTD_E_LCM_INIT); RTD_E_ARG for limits that are not ordered or finite. */
RTD_MUST_USE rtd_err_t rtd_lcm_cmdin_open(rtd_lcm_cmdin_t *c, const rtd_lcm_cmdin_cfg_t *cfg);
/* Start the receiver thread (RTD_E_LCM_THREAD). */
RTD_MUST_USE rtd_err_t rtd_lcm_cmdin_start(rtd_lcm_cmdin_t *c);
/* Receive for up to timeout_ms on the calling thread (the thread's body; tests without it).
 * Returns the messages handled. */
int rtd_lcm_cmdin_handle(rtd_lcm_cmdin_t *c, int timeout_ms);
/* The loop: the oldest valid command, if any (1), else 0. Wait-free. */
int rtd_lcm_cmdin_take(rtd_lcm_cmdin_t *c, rtd_lcm_cmd_t *out);
/* The loop: put a taken command into the step's input. A trajectory sets in->wp (pointing
 * into *c, which must live until the step has run) and wp_count; modes set in->reset, stop or
 * disable (ENABLE is a reset here: the supervisor enters RUN by itself once every joint is
 * fresh, and leaves a latched stop only by a reset). */
void rtd_lcm_cmd_apply(const rtd_lcm_cmd_t *c, rtd_ctl_in_t *in);
/* Rejected messages so far (all reasons). */
uint32_t rtd_lcm_cmdin_rejected(const rtd_lcm_cmdin_t *c);
void rtd_lcm_cmdin_close(rtd_lcm_cmdin_t *c);

/* ---------------------------------------------------------------- 3. joint transport */
typedef struct {
    uint32_t rx_msgs;        /* valid messages received */
    uint32_t rx_bad;         /* rejected: decode, fingerprint, size, joint count, non-finite */
    uint32_t rx_overwritten; /* valid messages replaced by a newer one before the loop read it */
    uint32_t tx_msgs;
    uint32_t tx_fail;        /* lcm_publish failures */
    rtd_err_t last_err;
} rtd_lcm_joint_diag_t;

typedef struct rtd_lcm_joint {
    lcm_t *lcm;
    lcm_subscription_t *sub;
    int sim_side;            /* 0: the controller's side, 1: the simulator's */
    char rx_channel[64], tx_channel[64];
    int n;
    /* the newest valid message received (the side's type) and when LCM received it
     * (recv_utime: CLOCK_REALTIME, in ns; rtd_lcm_stamp_ns is the same clock) */
    rtd_joint_state_t state; /* controller side */
    rtd_joint_command_t cmd; /* simulator side */
    int64_t rx_ns;
    uint32_t rx_count;       /* valid messages received so far (wraps): the feedback's seq */
    int unread;              /* a new message arrived since the last rtd_lcm_joint_poll */
    uint32_t tx_seq;
    uint8_t buf[2048];
    rtd_lcm_joint_diag_t diag;
    /* optional: called for every valid message, inside rtd_lcm_joint_poll, after t->state or
     * t->cmd was replaced (the simulator answers every command, not only the newest) */
    void (*on_msg)(void *ctx, struct rtd_lcm_joint *t);
    void *on_msg_ctx;
} rtd_lcm_joint_t;

/*
 * Open a joint transport of n joints. The controller's side receives joint_state_t on
 * RTD_LCM_CH_JOINT_STATE and sends joint_command_t on RTD_LCM_CH_JOINT_COMMAND; the
 * simulator's side the other way round. Every received message is checked (fingerprint,
 * decode, exact size, n, finite values) before it replaces the newest one; a rejected one is
 * counted in rx_bad and changes nothing else.
 */
RTD_MUST_USE rtd_err_t rtd_lcm_joint_open(rtd_lcm_joint_t *t, const char *url, int n, int sim_side);
/* Handle every message already received, waiting at most timeout_ms for the first (0: never
 * wait). Returns 1 when a new valid message is in t->state (controller side) or t->cmd
 * (simulator side) since the last call, else 0. */
int rtd_lcm_joint_poll(rtd_lcm_joint_t *t, int timeout_ms);
/* Encode into the transport's buffer and publish: the controller's commands, the simulator's
 * states. utime and seq are filled in here. RTD_E_LCM_PUBLISH when the send failed
 * (counted); RTD_E_ARG from the wrong side. */
RTD_MUST_USE rtd_err_t rtd_lcm_joint_send_cmd(rtd_lcm_joint_t *t, rtd_joint_command_t *cmd);
RTD_MUST_USE rtd_err_t rtd_lcm_joint_send_state(rtd_lcm_joint_t *t, rtd_joint_state_t *st);
void rtd_lcm_joint_close(rtd_lcm_joint_t *t);

/* The controller's side as the loop sees it: after a poll that returned 1, write the newest
 * state into fb[0..n-1] (seq = rx_count for every joint, rx_ns = the reception time, in
 * rtd_lcm_stamp_ns's clock); otherwise leave fb untouched (every joint missing). */
void rtd_lcm_joint_to_fb(const rtd_lcm_joint_t *t, rtd_ctl_fb_t *fb);
/* This period's commands as one joint_command_t (kinds map one to one). */
void rtd_lcm_joint_from_cmd(const rtd_ctl_cmd_t *cmd, int n, rtd_joint_command_t *out);

/* CLOCK_MONOTONIC in ns; CLOCK_REALTIME in ns (the clock of rx_ns) and in us (utime). */
int64_t rtd_lcm_now_ns(void);
int64_t rtd_lcm_stamp_ns(void);
int64_t rtd_lcm_utime(void);

#endif /* RTD_LCMIO_H */
