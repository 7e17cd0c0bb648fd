/*
 * rtd/linux/err.h - the Linux layer's error codes: CAN sockets (rtd/linux/can.h) and LCM
 * (rtd/linux/lcmio.h, rtd/linux/lcm_udpm.h), in the blocks the core leaves free (rtd/err.h).
 *
 * rtd_linux_err_str names any code, the core's too. Thread safety: pure.
 */
#ifndef RTD_LINUX_ERR_H
#define RTD_LINUX_ERR_H

#include "rtd/err.h"

/* X(NAME, VALUE, TEXT), as RTD_ERR_LIST. */
#define RTD_LINUX_ERR_LIST(X) \
    /* CAN sockets (rtd/linux/can.h) */ \
    X(RTD_E_CAN_NO_CAN, -32, "the kernel has no CAN support (AF_CAN socket not supported)") \
    X(RTD_E_CAN_NO_IFACE, -33, "no such CAN interface") \
    X(RTD_E_CAN_DOWN, -34, "the CAN interface is down (ENETDOWN)") \
    X(RTD_E_CAN_TX_FULL, -35, "CAN transmit queue full (ENOBUFS): no drive acknowledges? frame dropped") \
    X(RTD_E_CAN_AGAIN, -36, "CAN socket would block (EAGAIN): frame dropped") \
    X(RTD_E_CAN_PERM, -37, "not permitted to open or configure the CAN socket") \
    X(RTD_E_CAN_FRAME, -38, "the kernel refused the CAN frame (EINVAL)") \
    X(RTD_E_CAN_FILTER, -39, "more CAN receive ids than the filter holds") \
    X(RTD_E_CAN_RESOURCE, -40, "out of descriptors or kernel memory for a CAN socket") \
    X(RTD_E_CAN_IO, -41, "CAN socket I/O error") \
    /* LCM (rtd/linux/lcmio.h): messages in from LCM, and the LCM transport */ \
    X(RTD_E_LCM_DECODE, -50, "LCM message does not decode (truncated or malformed)") \
    X(RTD_E_LCM_FINGERPRINT, -51, "LCM message of another type or type version (fingerprint mismatch)") \
    X(RTD_E_LCM_SIZE, -52, "LCM message with a wrong joint or waypoint count, or trailing bytes") \
    X(RTD_E_LCM_MODE, -53, "LCM mode command with an unknown mode") \
    X(RTD_E_LCM_INIT, -54, "LCM could not be opened or subscribed (URL, multicast route?)") \
    X(RTD_E_LCM_THREAD, -55, "a thread for LCM could not be started") \
    X(RTD_E_LCM_PUBLISH, -56, "LCM publish or send failed: message dropped") \
    X(RTD_E_LCM_STALE, -57, "LCM message not newer than the last accepted one (replayed, duplicated, out of order)")

enum {
#define RTD_LINUX_ERR_ENUM_(name, value, text) name = value,
    RTD_LINUX_ERR_LIST(RTD_LINUX_ERR_ENUM_)
#undef RTD_LINUX_ERR_ENUM_
};

/* One line, no trailing newline, never NULL. Both lists in one switch: a code given twice, in
 * either or across them, is a compile error. */
static inline const char *rtd_linux_err_str(const int err)
{
    switch (err) {
#define RTD_LINUX_ERR_CASE_(name, value, text) case name: return text;
        RTD_ERR_LIST(RTD_LINUX_ERR_CASE_)
        RTD_LINUX_ERR_LIST(RTD_LINUX_ERR_CASE_)
#undef RTD_LINUX_ERR_CASE_
    default: return rtd_err_str(err); /* its text for an unknown code */
    }
}

#endif /* RTD_LINUX_ERR_H */
