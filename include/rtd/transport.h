/*
 * rtd/transport.h - how a control loop talks to its drives: a small table of operations.
 *
 * The loop (rtd/linux/loop.h) calls, once per period and never blocking:
 *   receive  every reply that has arrived, decoded into the joints' feedback: for each joint
 *            with a new reply, q, qd, tau (and temp_c, err when the drive sends them) are
 *            written, seq is incremented and rx_ns set to the reply's reception time in the
 *            transport's clock (stamp_ns below); joints without a reply are left untouched.
 *            Also reports the link state (down, bus-off, error-passive) into *st; the loop
 *            fills st->tx_refused itself from the previous send.
 *   send     this period's commands (rtd/ctl.h), one frame per joint whose kind is not NONE;
 *            returns how many frames were refused (never retried: the next period's command
 *            supersedes the lost one).
 *   stamp_ns the transport's clock, the one rx_ns is in (SocketCAN: CLOCK_REALTIME), read by
 *            the loop right before send so the control step can tell a stale reply (one received
 *            before the previous command went out) from a fresh one; before, not after: a reply
 *            can be timestamped by the kernel before send() returns.
 * open and close run outside the loop (they may allocate nothing either, but may block).
 *
 * Implementations: src/linux/mit_transport.c (MIT frames on SocketCAN, rtd/linux/mit_transport.h);
 * the tests' fake (tests/test_ctl_loop.c), which integrates the dynamics and injects faults.
 * Thread safety: one loop thread per transport.
 */
#ifndef RTD_TRANSPORT_H
#define RTD_TRANSPORT_H

#include <stdint.h>

#include "rtd/ctl.h"
#include "rtd/err.h"

typedef struct {
    const char *name;
    rtd_err_t (*open)(void *self);
    void (*receive)(void *self, rtd_ctl_fb_t *fb, int n, rtd_bus_status_t *st);
    int (*send)(void *self, const rtd_ctl_cmd_t *cmd, int n);
    int64_t (*stamp_ns)(void *self);
    void (*close)(void *self);
} rtd_transport_ops_t;

typedef struct {
    const rtd_transport_ops_t *ops;
    void *self;
} rtd_transport_t;

#endif /* RTD_TRANSPORT_H */
