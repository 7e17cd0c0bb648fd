/*
 * rtd/linux/mit_transport.h - the MIT drive protocol on SocketCAN as an rtd_transport_t (Linux only,
 * src/linux/mit_transport.c), built on the codec (rtd/mit.h) and the transport (rtd/linux/can.h).
 *
 * receive: drains every bus (rtd_can_recv) up to rx_budget frames per period (row 9: bounded
 *   work; the kernel filter passes only the reply ids the joints use, so a flood of unknown ids
 *   never reaches this loop); each frame goes through rtd_mit_decode_reply, which rejects and
 *   counts malformed frames before decoding (row 7); an accepted reply updates its joint's
 *   feedback: the position multi-turn unwrapped (rtd_mit_unwrap), velocity, torque,
 *   temperature and error code (8-byte replies), seq + 1 and rx_ns = the kernel's timestamp
 *   (CLOCK_REALTIME; the receive time when the kernel gave none). The bus states give the
 *   status: any bus DOWN -> link_down, BUS_OFF -> bus_off, PASSIVE -> error_passive.
 * send: one frame per joint: RTD_CMD_SET -> rtd_mit_pack_cmd (mapped to the drive side,
 *   clamped into the drive's ranges), ENTER / EXIT -> the special frames; all in one
 *   rtd_can_send; returns the frames that did not go out.
 * stamp_ns: CLOCK_REALTIME, the clock of the kernel's receive timestamps.
 *
 * Memory: everything inside rtd_mit_transport_t. Thread safety: the loop's thread only.
 */
#ifndef RTD_MIT_TRANSPORT_H
#define RTD_MIT_TRANSPORT_H

#include "rtd/linux/can.h"
#include "rtd/joints.h"
#include "rtd/mit.h"
#include "rtd/transport.h"

#define RTD_MIT_RX_BATCH 64

typedef struct {
    /* configuration, set before open */
    rtd_mit_joint_t joints[RTD_MAX_JOINTS];
    int n;
    const char *ifnames[RTD_CAN_MAX_BUSES];
    int n_bus;
    int rx_budget;               /* frames read per period at most (default 4 per joint + 16) */
    const rtd_can_ops_t *ops;    /* NULL: the real system calls */
    void *ops_ctx;
    int debias;                  /* 1: undo the truncation bias of the wire format: commands carry
                                    their torque error (rtd_mit_pack_cmd_carry), replies are read
                                    at the centre of each field's code (rtd_mit_centre_reply) */
    /* state */
    rtd_can_t can;
    rtd_mit_diag_t diag;
    rtd_mit_unwrap_t unwrap[RTD_MAX_JOINTS];
    rtd_real_t carry[RTD_MAX_JOINTS];  /* each joint's torque-field error, drive side */
    rtd_can_frame_t rx[RTD_MIT_RX_BATCH];
    rtd_can_frame_t tx[RTD_MAX_JOINTS];
    rtd_err_t tx_status[RTD_MAX_JOINTS];
    uint32_t rx_budget_hit;      /* periods that ended with frames still waiting */
} rtd_mit_transport_t;

extern const rtd_transport_ops_t rtd_mit_transport_ops;

/* The codec halves of receive and send, without sockets (simulators and tests use them on
 * frames they move themselves; the ops above use them on SocketCAN). */
/* Forget the unwrap state (the next reply's position is taken as it is) and the torque carry. */
void rtd_mit_transport_reset(rtd_mit_transport_t *t);
/* One received frame: a reply of a joint updates fb[j] as receive does (rx_ns = the frame's
 * timestamp, or now_ns when it has none); returns j, or -1 for a rejected frame (counted). */
int rtd_mit_transport_take(rtd_mit_transport_t *t, const rtd_can_frame_t *f, rtd_ctl_fb_t *fb, int n, int64_t now_ns);
/* The frames of this period's commands into t->tx; returns their number. */
int rtd_mit_transport_pack(rtd_mit_transport_t *t, const rtd_ctl_cmd_t *cmd, int n);

static inline rtd_transport_t rtd_mit_transport(rtd_mit_transport_t *t)
{
    rtd_transport_t tr = { &rtd_mit_transport_ops, t };
    return tr;
}

#endif /* RTD_MIT_TRANSPORT_H */
