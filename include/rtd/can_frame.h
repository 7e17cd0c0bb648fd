/*
 * rtd/can_frame.h - a classic CAN frame as the portable core sees it, and its size on the wire.
 *
 * The core's codecs (rtd/mit.h) read and write this type; the SocketCAN transport (rtd/linux/can.h)
 * converts it to and from struct can_frame, so no core file needs a Linux header.
 *
 * Memory: plain value type. Thread safety: the inline function is pure.
 */
#ifndef RTD_CAN_FRAME_H
#define RTD_CAN_FRAME_H

#include <stdint.h>

#define RTD_CAN_MAX_DLEN 8u     /* classic CAN */
#define RTD_CAN_SFF_MASK 0x7FFu /* standard (11-bit) identifier */
#define RTD_CAN_EFF_MASK 0x1FFFFFFFu

/* rtd_can_frame_t.flags */
#define RTD_CAN_FLAG_EFF 0x01u /* extended 29-bit identifier */
#define RTD_CAN_FLAG_RTR 0x02u /* remote transmission request (no data) */
#define RTD_CAN_FLAG_ERR 0x04u /* error frame from the controller: id holds the error class bits
                                  (Linux CAN_ERR_* of <linux/can/error.h>), data[] the details */

/* Maximum number of buses (interfaces) a robot uses; a bus index is below this. */
#define RTD_CAN_MAX_BUSES 8

/* data[] is the last member, so a test can end the frame at data[len] on a guard page and see
 * that a decoder never reads past the length. */
typedef struct {
    uint32_t id;          /* identifier without flag bits: 11 bits, or 29 with RTD_CAN_FLAG_EFF */
    int64_t timestamp_ns; /* receive time (the kernel's, CLOCK_REALTIME, ns since the epoch);
                             0 when unknown or for frames to send */
    uint8_t flags;        /* RTD_CAN_FLAG_* */
    uint8_t len;          /* data length in bytes; valid frames have 0..8. A decoder must not
                             trust it: it is untrusted input like the data */
    uint8_t bus;          /* index of the bus the frame came from / goes to */
    uint8_t reserved;
    uint8_t data[RTD_CAN_MAX_DLEN];
} rtd_can_frame_t;

/*
 * Worst-case length on the wire, in bits, of a classic data frame with len data bytes
 * (Davis, Burns, Bril, Lukkien, "Controller Area Network (CAN) schedulability analysis:
 * refuted, revisited and revised", Real-Time Systems 35, 2007, eq. 3):
 *
 *   bits = g + 8 len + 13 + floor((g + 8 len - 1) / 4)
 *
 * g = 34 for an 11-bit identifier (54 for 29-bit): the bits from start of frame to the end of
 * the CRC that bit stuffing applies to, without the data; 13 = CRC delimiter, ACK slot, ACK
 * delimiter, 7 bits end of frame and 3 bits interframe space, which are never stuffed; the
 * floor term is the worst case of one stuff bit per 4 bits after the first 5. 8 bytes: 135 bits
 * (111 without stuffing); 6 bytes: 115 bits. len above 8 is taken as 8.
 */
static inline uint32_t rtd_can_frame_bits_max(uint32_t len, int extended)
{
    const uint32_t g = extended ? 54u : 34u;
    const uint32_t n = len > RTD_CAN_MAX_DLEN ? RTD_CAN_MAX_DLEN : len;
    return g + 8u * n + 13u + (g + 8u * n - 1u) / 4u;
}

#endif /* RTD_CAN_FRAME_H */
