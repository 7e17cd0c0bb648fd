/*
 * rtd/linux/lockstep.h - the virtual clock between a controller and a simulator (Linux only;
 * src/linux/lockstep.c). Not for the core.
 *
 * In lockstep, time is what the two programs agree it is, never the wall clock. They share a
 * local clock channel: a Unix SOCK_SEQPACKET socket (a name beginning with '@' is abstract,
 * so it exists only inside the network namespace of the run; any other name is a path). The
 * simulator listens, the controller connects. One exchange per period k:
 *
 *   controller  sends its frames for period k on the buses, then TICK { k, t_ns, frames[b] }:
 *               the virtual time the next period begins at (ns since the run began) and, per
 *               bus, every frame the kernel accepted from it since the start;
 *   simulator   reads the buses until it has received frames[b] of them on each bus (so no
 *               frame of period k is left behind, however late the kernel delivers it),
 *               applies them, advances the plant to t_ns, runs the events due by then, sends
 *               its replies, then TOCK { k, frames[b], cmds }: per bus, every frame it has
 *               sent since the start that the controller's filter passes, and how many
 *               commands its events sent to the controller by other channels (LCM);
 *   controller  reads the buses until it has received frames[b] on each bus and its command
 *               receiver has handled cmds; then period k+1 begins at t_ns.
 *
 * On the LCM joint transport (rtd-ctl --transport lcm against rtd-sim-lcm --lockstep) there is
 * one "bus", frames[0]: the controller counts the commands it published, the simulator the
 * states it published, and each side waits until that many datagrams have arrived on its
 * channel, whatever their verdict (rtd_lcm_joint_diag_t.rx_arrived: a stale or rejected one
 * came too); the simulator applies the newest command of the period.
 *
 * Counts are cumulative, so nothing is lost or counted twice when several frames or events
 * fall into one period. Nothing in this exchange has a deadline: a peer that stops answering
 * is caught by the caller's watchdog (seconds of wall time without progress), which ends the
 * run with its own message and exit status, never a drive fault. The same inputs give the same
 * periods, frames and states, however slow or loaded the machine is.
 */
#ifndef RTD_LOCKSTEP_H
#define RTD_LOCKSTEP_H

#include <stddef.h>
#include <stdint.h>

#define RTD_LS_MAX_BUS 4
#define RTD_LS_DEFAULT_CLOCK "@rtd-lockstep"
#define RTD_LS_DEFAULT_WATCHDOG_S 5.0
/* The exit status of either program when its watchdog ends a lockstep run. */
#define RTD_LS_EXIT_PEER 4

enum { RTD_LS_TICK = 1, RTD_LS_TOCK = 2 };

typedef struct {
    uint32_t magic;                  /* RTD_LS_MAGIC, set by rtd_ls_send */
    uint32_t kind;                   /* RTD_LS_TICK or RTD_LS_TOCK */
    uint64_t period;                 /* k, counted from 0 by the controller's ticks */
    int64_t t_ns;                    /* TICK: virtual start of the next period, ns */
    uint64_t frames[RTD_LS_MAX_BUS]; /* cumulative frames, per bus (LCM: messages, [0]) */
    uint64_t cmds;                   /* TOCK: cumulative commands sent by events */
} rtd_ls_msg_t;

/* The simulator's side: bind and listen on name; returns the listening descriptor or -1
 * with a message in err. */
int rtd_ls_listen(const char *name, char *err, size_t errlen);
/* Wait up to timeout_ms (-1: for ever) for the controller; returns its descriptor, -1 on
 * error, -2 when nobody connected in time. */
int rtd_ls_accept(int listen_fd, int timeout_ms);
/* The controller's side: connect to name, retrying for up to timeout_s while nobody listens
 * yet; returns the descriptor or -1 with a message in err. */
int rtd_ls_connect(const char *name, double timeout_s, char *err, size_t errlen);
/* Send one message; 0, or -1 (errno; the peer gone is EPIPE, never SIGPIPE). */
int rtd_ls_send(int fd, rtd_ls_msg_t *m);
/* Receive one message without blocking: 1 a message, 0 nothing waiting, -1 the peer closed
 * the channel, -2 an error or a malformed message (errno EPROTO). */
int rtd_ls_recv(int fd, rtd_ls_msg_t *m);
/* Wall time, seconds, CLOCK_MONOTONIC: for the watchdogs only. */
double rtd_ls_wall_s(void);

#endif /* RTD_LOCKSTEP_H */
