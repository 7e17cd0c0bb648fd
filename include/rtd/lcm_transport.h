/*
 * rtd/lcm_transport.h - the LCM joint transport as an rtd_transport_t (Linux only,
 * src/linux/lcm_transport.c): joint states in on RTD_JOINT_STATE, commands out on
 * RTD_JOINT_COMMAND (rtd/lcmio.h), for a controller and a simulator without a CAN bus between
 * them (rtd-sim-lcm). The loop, the control step and the supervisor are the same as on CAN.
 *
 *   receive   drains LCM without blocking; when a valid state arrived since the last call,
 *             every joint's feedback is written from it (one message carries all joints, so
 *             all are fresh or all missing), seq incremented, rx_ns = the time LCM received
 *             the datagram (recv_utime, CLOCK_REALTIME), so a reply that waited is judged stale. Messages that fail the checks (fingerprint, size, joint
 *             count, finite) count in diag.rx_bad and leave the feedback untouched (missing).
 *   send      one joint_command_t with every joint (encoded into the transport's buffer, then
 *             lcm_publish); a failed publish refuses every joint's command (row 18 counts it).
 *   stamp_ns  CLOCK_REALTIME in ns, the clock of rx_ns (the loop reads it just before send: on
 *             a loopback the reply can arrive before publish returns).
 * LCM has no link state: link_down, bus_off and error_passive stay 0; a dead peer shows as
 * missing replies (rows 1-3).
 * Memory: the caller's rtd_lcm_transport_t (static); LCM allocates inside lcm_create and
 * lcm_handle. One loop thread.
 */
#ifndef RTD_LCM_TRANSPORT_H
#define RTD_LCM_TRANSPORT_H

#include "rtd/lcmio.h"
#include "rtd/transport.h"

typedef struct {
    const char *url;         /* NULL: LCM's default */
    int n;                   /* joints */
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
