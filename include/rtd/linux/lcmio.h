/*
 * rtd/linux/lcmio.h - LCM around the control loop (Linux only: src/linux/lcmio.c). Not for the core.
 *
 * Three parts, each with sockets of its own, so none of them waits on another:
 *
 *  1. The monitor (rtd_lcm_mon_t). The loop calls rtd_lcm_mon_push once per period with a
 *     status snapshot (an rtd_controller_status_t it fills); the push is a copy into a
 *     drop-oldest SPSC ring (rtd/ring.h): wait-free, no system call, no lock, no allocation,
 *     the same work whether the monitor thread is fast, slow, stuck or absent (fault row 17).
 *     The monitor thread pops, keeps one snapshot in `decim` periods (by period index, so drops
 *     do not shift it), stamps the ring's counters into it (mon_pushed, mon_dropped,
 *     mon_publish_failed), encodes it into its own buffer (_encode, never _publish) and
 *     publishes it with lcm_publish on the status channel (liblcm: its lcm_t never subscribes,
 *     so liblcm starts no thread of its own).
 *
 *  2. The command receiver (rtd_lcm_cmdin_t). A thread that reads the trajectory, setpoint and
 *     mode channels on a socket of its own (rtd/linux/lcm_udpm.h, not liblcm: liblcm keeps every
 *     channel name it ever sees, so a flood of names would grow the process without bound);
 *     every message is checked by rtd_lcm_cmd_parse (below) and only a valid one goes to the
 *     loop through a second, refuse-new SPSC ring (a stop is never overwritten); the loop takes
 *     them with rtd_lcm_cmdin_take (wait-free). Rejections are counted per reason, the last
 *     error and channel kept; nothing invalid ever reaches the loop.
 *
 *  3. The joint transport (rtd_lcm_joint_t): joint states in, joint commands out, for a
 *     controller and a simulator that have no CAN bus between them. No thread: the loop's own
 *     thread reads its socket (rtd/linux/lcm_udpm.h) without blocking, at most rx_budget datagrams per
 *     call, parses LCM's wire format and decodes into a fixed-size message itself, and sends on
 *     its own socket without blocking. liblcm is not on this path at all.
 *
 * Untrusted input (rtd_lcm_cmd_parse, the command receiver and the joint transport's receive).
 * Invariants, tested:
 *  - never reads past len (datagrams: rtd/linux/lcm_udpm.h's parse; a datagram longer than
 *    RTD_LCM_DGRAM_MAX is truncated, and on one of our channels rejected as RTD_E_LCM_SIZE);
 *  - a datagram on another channel, a fragment or a datagram that is not LCM is counted and
 *    dropped; nothing about it is stored (memory is the same after any number of names);
 *  - a message shorter than its type is RTD_E_LCM_DECODE, one with bytes past its end
 *    RTD_E_LCM_SIZE;
 *  - the first 8 bytes must be the type's fingerprint (RTD_E_LCM_FINGERPRINT);
 *  - the joint count must be the controller's, the waypoint count 1..RTD_LCM_MAX_WP
 *    (RTD_E_LCM_SIZE);
 *  - every value used is finite (RTD_E_NOT_FINITE) and every position inside the joint's soft
 *    limits (RTD_E_LIMITS); a mode is one of mode_command_t's (RTD_E_LCM_MODE);
 *  - joint states and joint commands must be fresh by their seq and utime (rtd_lcm_fresh_check:
 *    RTD_E_LCM_STALE otherwise).
 * A rejected message changes nothing but the counters.
 *
 * URLs: NULL means LCM's default (LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0). The
 * command receiver and the joint transport read udpm:// URLs only (rtd/linux/lcm_udpm.h). Tests use
 * LCM only inside a network namespace of their own (tests/lcm/).
 *
 * Memory: every object is the caller's (static: the monitor holds its ring, tens of KiB; the
 * command receiver and the joint transport their receive buffers, RTD_LCM_RX_BATCH x
 * RTD_LCM_DGRAM_MAX = 64 KiB each); liblcm allocates inside lcm_create (the monitor's); nothing
 * here allocates, and nothing grows with what arrives.
 * Threads: push (monitor), take (commands) and the joint transport's calls are the loop's. The
 * monitor and the command receiver each run a thread of their own between start and close,
 * created with explicit attributes (nothing inherited from the caller): SCHED_FIFO at the
 * priority in their configuration (the caller gives one below the loop's: the loop waits on
 * neither), SCHED_OTHER when that is 0 or when SCHED_FIFO is refused (sched_priority and
 * sched_errno say what the thread got), a stack of RTD_LCM_THREAD_STACK bytes, and SIGINT and
 * SIGTERM blocked, so that a signal to the process is delivered to another thread (the loop's).
 */
#ifndef RTD_LCMIO_H
#define RTD_LCMIO_H

#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "rtd/ctl.h"
#include "rtd/linux/err.h"
#include "rtd/linux/lcm_udpm.h"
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

/* The sizes of the message types' fixed arrays, taken from the C types lcm-gen made of them: the
 * files in lcm/ are the one place they are written (src/linux/lcmio.c checks every other array
 * against these). */
#define RTD_LCM_ARRAY_LEN_(type, field) ((int)(sizeof(((const type *)0)->field) / sizeof(((const type *)0)->field[0])))
#define RTD_LCM_MAX_JOINTS RTD_LCM_ARRAY_LEN_(rtd_joint_state_t, q)
#define RTD_LCM_MAX_WP RTD_LCM_ARRAY_LEN_(rtd_trajectory_t, wp) /* trajectory_t's waypoints */

#define RTD_LCM_CH_STATUS "RTD_STATUS"
#define RTD_LCM_CH_TRAJECTORY "RTD_TRAJECTORY"
#define RTD_LCM_CH_SETPOINT "RTD_SETPOINT"
#define RTD_LCM_CH_MODE "RTD_MODE"
#define RTD_LCM_CH_JOINT_STATE "RTD_JOINT_STATE"
#define RTD_LCM_CH_JOINT_COMMAND "RTD_JOINT_COMMAND"

#define RTD_LCM_THREAD_STACK (256 * 1024) /* bytes of the monitor's and the receiver's stacks */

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
    int priority;             /* the thread's SCHED_FIFO priority (below the loop's); 0: SCHED_OTHER */
} rtd_lcm_mon_cfg_t;

typedef struct {
    rtd_lcm_mon_cfg_t cfg;
    char channel[64];
    lcm_t *lcm;
    rtd_ring_t ring;
    rtd_ring_word_t store[RTD_RING_STORAGE(RTD_LCM_MON_CAP, sizeof(rtd_controller_status_t))];
    pthread_t thread;
    int running;
    int sched_priority;       /* what the started thread got: its SCHED_FIFO priority, 0 SCHED_OTHER */
    int sched_errno;          /* why not the asked priority (0: got it, or none was asked) */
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
/* Start the monitor thread (RTD_E_LCM_THREAD; its scheduling: see Threads above). A monitor that
 * is opened and never started is an absent monitor: pushes still succeed and overwrite the
 * oldest snapshots. */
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

#define RTD_LCM_CMD_CAP 16     /* commands waiting for the loop */
#define RTD_LCM_CMDIN_BUDGET 64 /* datagrams read per rtd_lcm_cmdin_handle at most */

typedef struct {
    _Atomic uint32_t received;        /* messages on the three channels */
    _Atomic uint32_t accepted;        /* valid and queued for the loop */
    _Atomic uint32_t ring_full;       /* valid but the loop's ring was full: dropped, counted */
    _Atomic uint32_t rej_decode, rej_fingerprint, rej_size, rej_nonfinite, rej_limits, rej_mode;
    _Atomic uint32_t other;           /* datagrams on other channels, fragments, not LCM: dropped,
                                         nothing stored */
    _Atomic int last_err;             /* rtd_err_t of the last rejection, 0 none */
    _Atomic int last_kind;            /* its rtd_lcm_in_kind_t */
    _Atomic uint32_t handled;         /* messages whose judgement is complete (queued, dropped or
                                         rejected): lockstep waits on it (rtd/linux/lockstep.h) */
} rtd_lcm_cmd_diag_t;

typedef struct {
    const char *url;                  /* NULL: LCM's default; udpm:// only */
    const char *ch_traj, *ch_setpoint, *ch_mode; /* NULL: RTD_LCM_CH_* */
    rtd_lcm_cmd_limits_t lim;
    int priority;                     /* the thread's SCHED_FIFO priority (below the loop's); 0: SCHED_OTHER */
} rtd_lcm_cmdin_cfg_t;

typedef struct {
    rtd_lcm_cmdin_cfg_t cfg;
    rtd_lcm_udpm_t sock;
    char channel[3][RTD_LCM_CHANNEL_MAX + 1]; /* by rtd_lcm_in_kind_t */
    rtd_ring_t ring;
    rtd_ring_word_t store[RTD_RING_STORAGE(RTD_LCM_CMD_CAP, sizeof(rtd_lcm_cmd_t))];
    rtd_lcm_cmd_t scratch;            /* the receiver thread's */
    pthread_t thread;
    int running;
    int sched_priority, sched_errno;  /* what the started thread got (as the monitor's) */
    _Atomic int stop;
    rtd_lcm_cmd_diag_t diag;
} rtd_lcm_cmdin_t;

/* Open the socket (RTD_E_LCM_INIT); RTD_E_ARG for limits that are not ordered or finite, or a
 * channel name that is empty or longer than 63 characters; RTD_E_LCM_SIZE (and a line on stderr
 * naming both numbers) for more than RTD_LCM_MAX_JOINTS joints. */
RTD_MUST_USE rtd_err_t rtd_lcm_cmdin_open(rtd_lcm_cmdin_t *c, const rtd_lcm_cmdin_cfg_t *cfg);
/* Start the receiver thread (RTD_E_LCM_THREAD; its scheduling: see Threads above). */
RTD_MUST_USE rtd_err_t rtd_lcm_cmdin_start(rtd_lcm_cmdin_t *c);
/* Receive on the calling thread (the thread's body; tests without it): wait up to timeout_ms
 * for a datagram, then read what is waiting, at most RTD_LCM_CMDIN_BUDGET datagrams. Returns
 * the messages handled on the three channels. No allocation. */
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
/* Datagrams read per poll by default: 4 times what a period brings (the peer's message and the
 * echo of this side's own send: multicast loops every datagram back to this host). */
#define RTD_LCM_RX_BUDGET 8
#define RTD_LCM_RESYNC 3 /* stale messages in a row that take up a restarted sender (below) */

/*
 * Freshness of a stream of messages by their seq and utime (pure; any thread). A message is
 * fresh when it is the first, or when its seq comes after the last accepted one in serial-number
 * arithmetic on 32 bits (RFC 1982: 0 < seq - last < 2^31 modulo 2^32, so INT32_MAX -> INT32_MIN
 * is a step forward and a seq 2^31 away is not ahead) and its utime is not before the last
 * accepted one's.
 * Anything else is stale: a duplicate, a replay of an older message, the second of an
 * out-of-order pair, a utime that went backwards.
 * A restarted sender counts its seq from 0 again: its messages are stale although their utime
 * moved on. After RTD_LCM_RESYNC stale messages in a row that follow each other (seq + 1 each,
 * utime not decreasing) and all carry a utime after the last accepted one, the last of them is
 * accepted and the stream follows the new seq (counted in resyncs). A replay of old messages
 * never qualifies (its utime is older); a sender whose clock steps back stays stale until its
 * clock passes the old time (the safe side: the supervisor sees missing states).
 */
typedef struct {
    int have;                /* a message was accepted */
    uint32_t seq;            /* the last accepted seq */
    int64_t utime;           /* its utime, us */
    int run;                 /* stale messages in a row that may come from a restarted sender */
    uint32_t run_seq;        /* the last of them */
    int64_t run_utime;
    uint32_t resyncs;
} rtd_lcm_fresh_t;

/* Judge one message: 1 fresh (it is now the last accepted one), 0 stale. O(1). */
int rtd_lcm_fresh_check(rtd_lcm_fresh_t *f, int32_t seq, int64_t utime);

typedef struct {
    uint32_t rx_msgs;        /* accepted: valid and fresh (the feedback's seq moves on these only) */
    uint32_t rx_bad;         /* on this side's channel but rejected: truncated, decode, fingerprint,
                                size, joint count, non-finite, unknown command kind */
    uint32_t rx_stale;       /* valid but not fresh (rtd_lcm_fresh_check): replayed, duplicated,
                                out of order, utime backwards */
    uint32_t rx_resync;      /* restarted senders taken up again */
    uint32_t rx_overwritten; /* accepted but replaced by a newer one before the loop read it */
    uint32_t rx_other;       /* LCM messages on other channels, this side's own sends among them
                                (multicast loops them back): dropped, nothing stored */
    uint32_t rx_fragment;    /* fragments ("LC03"): dropped */
    uint32_t rx_junk;        /* datagrams that are not LCM */
    uint32_t rx_read;        /* datagrams read: all of the above */
    uint32_t rx_budget_hit;  /* polls that read their whole budget (the rest waits in the socket) */
    uint32_t rx_kernel_drops;/* datagrams the kernel dropped for a full socket (SO_RXQ_OVFL) */
    uint32_t rx_error;       /* reads that failed */
    uint64_t rx_arrived;     /* datagrams on this side's channel, whatever their verdict: rx_msgs +
                                rx_bad + rx_stale (lockstep counts what the peer sent that came) */
    uint32_t tx_msgs;
    uint32_t tx_fail;        /* sends the kernel refused (never retried) */
    rtd_err_t last_err;
} rtd_lcm_joint_diag_t;

typedef struct rtd_lcm_joint {
    rtd_lcm_udpm_t sock;
    int sim_side;            /* 0: the controller's side, 1: the simulator's */
    char rx_channel[RTD_LCM_CHANNEL_MAX + 1], tx_channel[RTD_LCM_CHANNEL_MAX + 1];
    int n;
    int rx_budget;           /* datagrams read per poll at most, >= 1 (open: RTD_LCM_RX_BUDGET;
                                the caller may change it after open) */
    /* the newest fresh message received (the side's type) and its reception time (the
     * kernel's, CLOCK_REALTIME in ns: rtd_lcm_stamp_ns's clock) */
    rtd_joint_state_t state; /* controller side */
    rtd_joint_command_t cmd; /* simulator side */
    int64_t rx_ns;
    uint32_t rx_count;       /* fresh messages accepted so far (wraps): the feedback's seq */
    int unread;              /* a fresh message arrived since the last rtd_lcm_joint_poll */
    rtd_lcm_fresh_t fresh;
    uint32_t tx_seq;
    int tx_head;             /* bytes of the datagram's header and channel at the start of tx */
    uint8_t tx[RTD_LCM_HEADER + RTD_LCM_CHANNEL_MAX + 1 + 1024];
    rtd_lcm_joint_diag_t diag;
    /* optional: called for every fresh message, inside rtd_lcm_joint_poll, after t->state or
     * t->cmd was replaced (the simulator answers every command, not only the newest) */
    void (*on_msg)(void *ctx, struct rtd_lcm_joint *t);
    void *on_msg_ctx;
} rtd_lcm_joint_t;

/*
 * Open a joint transport of n joints on a udpm URL (rtd/linux/lcm_udpm.h: a receive and a send
 * socket; RTD_E_LCM_INIT). The controller's side receives joint_state_t on
 * RTD_LCM_CH_JOINT_STATE and sends joint_command_t on RTD_LCM_CH_JOINT_COMMAND; the
 * simulator's side the other way round. RTD_E_LCM_SIZE (and a line on stderr naming both
 * numbers) for more than RTD_LCM_MAX_JOINTS joints: the message types hold no more.
 */
RTD_MUST_USE rtd_err_t rtd_lcm_joint_open(rtd_lcm_joint_t *t, const char *url, int n, int sim_side);
/*
 * Read what has arrived, never more than rx_budget datagrams in one call, and without blocking
 * when timeout_ms is 0; with timeout_ms > 0, wait (poll) up to timeout_ms in all for a fresh
 * message, still within the budget. Datagrams beyond the budget stay in the socket for the next
 * call (rx_budget_hit counts the calls that used it all; a socket that overflows drops what
 * arrives, counted in rx_kernel_drops). Each datagram is parsed (rtd_lcm_dgram_parse); one on
 * another channel, a fragment or junk is counted and dropped; one on this side's channel is
 * checked (fingerprint, lcm-gen's _decode into the side's fixed-size type: no allocation, exact
 * size, n, finite values, command kinds; rx_bad) and judged by rtd_lcm_fresh_check (rx_stale);
 * a fresh one replaces t->state (controller side) or t->cmd (simulator side), sets rx_ns and
 * increments rx_count (rx_msgs), and calls on_msg if set.
 * Returns 1 when a fresh message arrived since the last call, else 0. Time: at most rx_budget
 * recvmsg calls and decodes (plus one poll per wait). The loop's thread (one thread per object).
 */
int rtd_lcm_joint_poll(rtd_lcm_joint_t *t, int timeout_ms);
/* Encode into the transport's buffer behind the datagram header and send it on the transport's
 * socket (MSG_DONTWAIT: never blocks): the controller's commands, the simulator's states. utime
 * (CLOCK_REALTIME, us), seq (+1 per message from 0) and n are filled in here. RTD_E_LCM_PUBLISH
 * when the kernel refused it (counted in tx_fail); RTD_E_ARG from the wrong side. */
RTD_MUST_USE rtd_err_t rtd_lcm_joint_send_cmd(rtd_lcm_joint_t *t, rtd_joint_command_t *cmd);
RTD_MUST_USE rtd_err_t rtd_lcm_joint_send_state(rtd_lcm_joint_t *t, rtd_joint_state_t *st);
void rtd_lcm_joint_close(rtd_lcm_joint_t *t);

/* The controller's side as the loop sees it: after a poll that returned 1, write the newest
 * state into fb[0..n-1] (seq = rx_count for every joint: it moves only on a fresh state; rx_ns
 * = the reception time, in rtd_lcm_stamp_ns's clock); otherwise leave fb untouched (every joint
 * missing). */
void rtd_lcm_joint_to_fb(const rtd_lcm_joint_t *t, rtd_ctl_fb_t *fb);
/* This period's commands as one joint_command_t (kinds map one to one). */
void rtd_lcm_joint_from_cmd(const rtd_ctl_cmd_t *cmd, int n, rtd_joint_command_t *out);

/* CLOCK_MONOTONIC in ns; CLOCK_REALTIME in ns (the clock of rx_ns: the kernel's receive
 * timestamps) and in us (utime). */
int64_t rtd_lcm_now_ns(void);
int64_t rtd_lcm_stamp_ns(void);
int64_t rtd_lcm_utime(void);

#endif /* RTD_LCMIO_H */
