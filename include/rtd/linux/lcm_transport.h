/*
 * rtd/linux/lcm_transport.h - the LCM joint transport as an rtd_transport_t (Linux only,
 * src/linux/lcm_transport.c): joint states in on RTD_JOINT_STATE, commands out on
 * RTD_JOINT_COMMAND (rtd/linux/lcmio.h), for a controller and a simulator without a CAN bus between
 * them (rtd-sim-lcm). The loop, the control step and the supervisor are the same as on CAN.
 *
 *   receive   reads the transport's own socket in the loop's thread, without blocking and at
 *             most rx_budget datagrams per period (rtd_lcm_joint_poll; the rest stays in the
 *             socket for the next period). When a fresh valid state arrived since the last
 *             call, every joint's feedback is written from the newest (one message carries all
 *             joints, so all are fresh or all missing), seq incremented, rx_ns = the kernel's
 *             receive time of its datagram (CLOCK_REALTIME), so a reply that waited is judged
 *             stale. A state that fails the checks (fingerprint, size, joint count, finite;
 *             diag.rx_bad) or is not newer than the last accepted one by its seq and utime
 *             (replayed, duplicated, out of order: diag.rx_stale) leaves the feedback untouched
 *             (missing), and so does anything on another channel.
 *   send      one joint_command_t with every joint, encoded into the transport's buffer and sent
 *             on its socket without blocking; a refused send refuses every joint's command
 *             (row 18 counts it).
 *   stamp_ns  CLOCK_REALTIME in ns, the clock of rx_ns (the loop reads it just before send: on
 *             a loopback the reply can arrive before the send returns).
 * LCM has no link state: link_down, bus_off and error_passive stay 0; a dead peer shows as
 * missing replies (rows 1-3).
 * Time per period: at most rx_budget recvmsg calls and decodes, one sendto. Memory: the caller's
 * rtd_lcm_transport_t (static); nothing allocated, nothing kept per datagram. No thread: the
 * loop's thread only.
 */
#ifndef RTD_LCM_TRANSPORT_H
#define RTD_LCM_TRANSPORT_H

#include "rtd/linux/lcmio.h"
#include "rtd/transport.h"

typedef struct {
    const char *url;         /* NULL: LCM's default; udpm:// only */
    int n;                   /* joints */
    int rx_budget;           /* datagrams read per period at most; 0: RTD_LCM_RX_BUDGET */
    rtd_lcm_joint_t j;
    rtd_joint_command_t msg;
} rtd_lcm_transport_t;

extern const rtd_transport_ops_t rtd_lcm_transport_ops;

static inline rtd_transport_t rtd_lcm_transport(rtd_lcm_transport_t *t)
{
    const rtd_transport_t tr = { &rtd_lcm_transport_ops, t };
    return tr;
}

#endif
