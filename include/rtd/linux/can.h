/*
 * rtd/linux/can.h - the SocketCAN transport (Linux only: src/linux/can.c). Not for the core.
 *
 * One non-blocking CAN_RAW socket per bus (interface). Each socket has
 *   - a kernel filter that passes only the standard-id data frames the bus owns (remote and
 *     extended frames never pass it: the mask includes the EFF and RTR flags);
 *   - every error class subscribed (bus-off, controller problems, protocol violations, no
 *     acknowledgement, TX timeout, restarts): error frames come back from rtd_can_recv with
 *     RTD_CAN_FLAG_ERR and update the bus's state and counters;
 *   - receive timestamps (SO_TIMESTAMPNS, the kernel's CLOCK_REALTIME) and the kernel's count of
 *     frames dropped for a full receive queue (SO_RXQ_OVFL).
 *
 * Memory: rtd_can_t is the caller's (static or on a stack); every buffer it needs is inside it.
 * No allocation happens at all, before or after open. Thread safety: one thread per rtd_can_t
 * (the control loop); rtd_can_errno and rtd_can_state_str are pure.
 *
 * Errors. Every errno becomes an rtd_err_t (rtd_can_errno):
 *   EAFNOSUPPORT, EPROTONOSUPPORT -> RTD_E_CAN_NO_CAN    ENODEV, ENXIO -> RTD_E_CAN_NO_IFACE
 *   ENETDOWN -> RTD_E_CAN_DOWN       ENOBUFS -> RTD_E_CAN_TX_FULL    EAGAIN -> RTD_E_CAN_AGAIN
 *   EPERM, EACCES -> RTD_E_CAN_PERM  EINVAL, EMSGSIZE -> RTD_E_CAN_FRAME
 *   EMFILE, ENFILE, ENOMEM -> RTD_E_CAN_RESOURCE         anything else -> RTD_E_CAN_IO
 *
 * System calls: a batch per bus. rtd_can_recv reads up to RTD_CAN_BATCH frames per recvmmsg,
 * each with its own timestamp and drop count; rtd_can_send gives each bus its frames in one
 * sendmmsg (RTD_CAN_BATCH at a time), in their order within the bus; the order between buses
 * is not kept (they are separate sockets on separate interfaces). A period of rtd-ctl costs one
 * call per bus each way, where a frame per call cost one per frame plus an empty read per bus.
 *
 * The paths of a failed send (rtd_can_send), per frame, never blocking, never retrying (the
 * next period's command supersedes a lost one):
 *   ENOBUFS  (transmit queue full; on a real bus usually: nothing acknowledges, drives off)
 *            the frame is dropped with RTD_E_CAN_TX_FULL, tx_no_buffer counts it, and the rest
 *            of this batch's frames for that bus are not attempted (RTD_E_CAN_TX_FULL, counted
 *            in tx_skipped): sending them would only fail again or overtake the queue.
 *   EAGAIN   (socket send buffer full) the same with RTD_E_CAN_AGAIN and tx_again.
 *   ENETDOWN (interface down) RTD_E_CAN_DOWN, tx_down counts it, the bus's state becomes
 *            RTD_CAN_STATE_DOWN and the rest of the batch for that bus is skipped; the next
 *            batch tries again, and a frame that goes out sets the state back to active.
 *   EINVAL and others: that frame only (RTD_E_CAN_FRAME / RTD_E_CAN_IO, tx_other).
 * Other buses are never affected by one bus's failure.
 *
 * The seam: every system call goes through an rtd_can_ops_t. rtd_can_sys_ops makes the real
 * calls; tests wrap it to inject faults (ENOBUFS on the n-th frame sent, a failure at each step
 * of open in turn) while the rest still runs on real vcan sockets.
 */
#ifndef RTD_CAN_H
#define RTD_CAN_H

#include <stddef.h>
#include <stdint.h>
#include <sys/socket.h>
#include <sys/types.h>

#include "rtd/can_frame.h"
#include "rtd/linux/err.h"
#include "rtd/mit.h"

#define RTD_CAN_MAX_RX_IDS 32 /* kernel filter entries per bus */
#define RTD_CAN_IFNAME_MAX 16 /* IFNAMSIZ, with the terminating zero */
#define RTD_CAN_BATCH 16      /* frames per recvmmsg and per sendmmsg */

struct mmsghdr; /* <sys/socket.h> declares it with _GNU_SOURCE; the seam needs only the pointer */

/* The system calls the transport makes; ctx is rtd_can_t.ops_ctx. Each returns what the
 * system call returns and sets errno as it does: sendmmsg and recvmmsg the number of messages
 * done, and -1 only when the first one failed (an error after that shows on the next call),
 * msg_len of each done message its bytes. recvmmsg is called without a timeout. */
typedef struct {
    int (*socket)(void *ctx, int domain, int type, int protocol);
    int (*setsockopt)(void *ctx, int fd, int level, int name, const void *val, socklen_t len);
    int (*ifindex)(void *ctx, int fd, const char *ifname); /* ioctl SIOCGIFINDEX: index or -1 */
    int (*bind)(void *ctx, int fd, const struct sockaddr *addr, socklen_t len);
    int (*sendmmsg)(void *ctx, int fd, struct mmsghdr *msgs, unsigned int vlen, int flags);
    int (*recvmmsg)(void *ctx, int fd, struct mmsghdr *msgs, unsigned int vlen, int flags);
    int (*close)(void *ctx, int fd);
} rtd_can_ops_t;

extern const rtd_can_ops_t rtd_can_sys_ops;

typedef enum {
    RTD_CAN_STATE_ACTIVE = 0,  /* error active: all well */
    RTD_CAN_STATE_WARNING = 1, /* an error counter reached the warning level */
    RTD_CAN_STATE_PASSIVE = 2, /* error passive */
    RTD_CAN_STATE_BUS_OFF = 3, /* the controller left the bus; no frame goes out */
    RTD_CAN_STATE_DOWN = 4     /* the interface is down (ENETDOWN) */
} rtd_can_state_t;

/* Per-bus counters; the transport only increments them (saturating). */
typedef struct {
    uint32_t rx_frames;       /* data frames received */
    uint32_t rx_error_frames; /* error frames received (all classes) */
    uint32_t rx_busoff;       /* error frames with CAN_ERR_BUSOFF */
    uint32_t rx_ctrl;         /* controller problems (CAN_ERR_CRTL): warning, passive, overflow */
    uint32_t rx_prot;         /* protocol violations and bus errors */
    uint32_t rx_no_ack;       /* CAN_ERR_ACK: nothing acknowledged our frame */
    uint32_t rx_tx_timeout;   /* CAN_ERR_TX_TIMEOUT */
    uint32_t rx_restarted;    /* CAN_ERR_RESTARTED */
    uint32_t rx_kernel_drops; /* the kernel's SO_RXQ_OVFL count: frames lost for a full queue */
    uint32_t rx_bad;          /* reads that were not one classic frame (truncated, wrong size) */
    uint32_t rx_fail;         /* receive failures other than EAGAIN */
    uint32_t tx_frames;       /* frames sent */
    uint32_t tx_no_buffer;    /* ENOBUFS */
    uint32_t tx_again;        /* EAGAIN */
    uint32_t tx_down;         /* ENETDOWN */
    uint32_t tx_skipped;      /* frames not attempted after ENOBUFS/EAGAIN/ENETDOWN in a batch */
    uint32_t tx_other;        /* any other send failure, or a short write */
} rtd_can_bus_diag_t;

typedef struct {
    const char *ifname;                 /* "can0", "vcan1", ... */
    uint32_t rx_ids[RTD_CAN_MAX_RX_IDS]; /* standard ids to receive */
    int n_rx_ids;                       /* 0: receive no data frames (error frames still) */
} rtd_can_bus_cfg_t;

typedef struct {
    int fd;                 /* -1 when closed */
    int ifindex;
    char ifname[RTD_CAN_IFNAME_MAX];
    rtd_can_state_t state;
    rtd_err_t last_err;     /* the last failure on this bus, RTD_OK if none since open */
    rtd_can_bus_diag_t diag;
} rtd_can_bus_t;

typedef struct {
    rtd_can_bus_t bus[RTD_CAN_MAX_BUSES];
    int n_bus;
    int failed_bus;         /* after a failed open: the bus that failed, else -1 */
    const rtd_can_ops_t *ops;
    void *ops_ctx;
    /* a batch's buffers: struct can_frame each, and each received frame's control messages */
    _Alignas(8) unsigned char rx_buf[RTD_CAN_BATCH][16];
    _Alignas(8) unsigned char cmsg_buf[RTD_CAN_BATCH][64];
    _Alignas(8) unsigned char tx_buf[RTD_CAN_BATCH][16];
} rtd_can_t;

/* Open n_bus buses (1..RTD_CAN_MAX_BUSES), bus b on cfg[b].ifname. ops NULL means
 * rtd_can_sys_ops. On failure every socket opened so far is closed, can->failed_bus names the
 * bus and the error says why (RTD_E_CAN_NO_CAN on a kernel without CAN, RTD_E_CAN_NO_IFACE for
 * a missing interface or a name too long, RTD_E_CAN_FILTER for too many ids, ...). */
RTD_MUST_USE rtd_err_t rtd_can_open(rtd_can_t *can, const rtd_can_bus_cfg_t *cfg, int n_bus,
                                    const rtd_can_ops_t *ops, void *ops_ctx);

/* The same, with each bus's filter made of the reply ids of the joints on it (the host side of
 * the MIT protocol): ifnames[b] is bus b. The joint table must pass rtd_mit_config_check. */
RTD_MUST_USE rtd_err_t rtd_can_open_mit(rtd_can_t *can, const char *const ifnames[], int n_bus,
                                        const rtd_mit_joint_t *joints, int n_joints,
                                        const rtd_can_ops_t *ops, void *ops_ctx);

/* Drain every bus without blocking: reads frames, bus 0 first, until each bus has nothing left
 * or max frames were read (the rest wait for the next call). Data frames and error frames both
 * go to out[] (error frames with RTD_CAN_FLAG_ERR; they also update state and counters), each
 * with its bus index and kernel timestamp. Returns the number of frames written: fewer than
 * max only when every bus had nothing left or stopped (so a caller need not call again to
 * learn that the buses are empty). A read failure other than EAGAIN stops that bus for this
 * call (last_err, rx_fail); one that follows frames of the same batch shows on the next call.
 * Reads that are not one classic frame are skipped (rx_bad), at most max of them per bus and
 * call. O(frames), one system call per RTD_CAN_BATCH frames and bus. */
int rtd_can_recv(rtd_can_t *can, rtd_can_frame_t *out, int max);

/* Send n frames, each on frames[i].bus, without blocking; status[i] (may be NULL) receives
 * RTD_OK or the frame's error (the paths are at the top of this header; a frame for a bus that
 * is not open or with len > 8 gets RTD_E_ARG / RTD_E_CAN_FRAME without a system call). Returns
 * the number of frames sent. O(n x buses), one system call per RTD_CAN_BATCH frames and bus
 * (one more after a failure within a batch). */
int rtd_can_send(rtd_can_t *can, const rtd_can_frame_t *frames, int n, rtd_err_t *status);

/* Close every socket (idempotent). */
void rtd_can_close(rtd_can_t *can);

rtd_err_t rtd_can_errno(int err);
const char *rtd_can_state_str(rtd_can_state_t s);

#endif /* RTD_CAN_H */
