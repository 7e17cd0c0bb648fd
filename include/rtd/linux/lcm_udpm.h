/*
 * rtd/linux/lcm_udpm.h - LCM's UDP multicast transport ("udpm") on sockets of our own, without liblcm
 * (Linux only: src/linux/lcm_udpm.c). For the receivers that must stay bounded in time and in
 * memory whatever arrives: the joint transport, read in the loop's own thread, and the command
 * receiver (rtd/linux/lcmio.h). liblcm's programs (lcm_publish, lcm-logger, lcm-spy) and these sockets
 * share the group, the port and the datagrams.
 *
 * Wire format (LCM's UDP multicast protocol, small messages):
 *   bytes 0..3   magic 0x4c433032 ("LC02"), big-endian
 *   bytes 4..7   the sender's message counter, big-endian (the receivers here do not use it: the
 *                messages carry their own seq, which is what they check)
 *   then         the channel name, 1..63 bytes, NUL-terminated
 *   then         the payload (an encoded LCM type: its 8-byte fingerprint, then its fields)
 * Messages too big for one datagram travel as fragments (magic 0x4c433033, "LC03"); none of our
 * types needs them (the largest, trajectory_t, is 2071 bytes), so fragments are classified and
 * dropped, never reassembled: nothing is kept from one datagram to the next.
 *
 * rtd_lcm_dgram_parse (untrusted input; invariants, tested):
 *  - never reads past len;
 *  - shorter than 8 bytes, another magic, a channel not NUL-terminated within its first 64 bytes
 *    (longer than 63 or cut off) or empty: RTD_LCM_DG_JUNK;
 *  - "LC03": RTD_LCM_DG_FRAGMENT (not looked into further);
 *  - otherwise RTD_LCM_DG_MSG, *channel pointing into d (NUL-terminated there), *payload just after
 *    it, *payload_len what is left (possibly 0).
 * It stores nothing: the caller compares the channel with its own and drops the rest, so memory
 * stays what it was whatever names arrive.
 *
 * URLs: "udpm://GROUP:PORT?ttl=N&recv_buf_size=BYTES", as liblcm reads them; NULL or "" means
 * LCM_DEFAULT_URL from the environment, else RTD_LCM_DEFAULT_URL. An empty GROUP:PORT is LCM's
 * default group and port, a missing port 7667, a missing ttl 0 (the datagrams never leave the
 * host). Any other provider (memq://, file://, udp://, ...) or option is refused (RTD_E_LCM_INIT,
 * with a message on stderr naming the URL).
 *
 * Sockets (what liblcm's udpm provider does on Linux, so both coexist on one port):
 *  - receive: UDP, non-blocking, SO_REUSEADDR (SO_REUSEPORT as well where liblcm sets it: macOS
 *    and FreeBSD), bound to GROUP:PORT, IP_ADD_MEMBERSHIP on INADDR_ANY (the 224.0.0.0/4 route
 *    picks the interface: lo in the tests' namespaces), SO_TIMESTAMPNS (the kernel's receive
 *    time, CLOCK_REALTIME), SO_RXQ_OVFL (datagrams the kernel dropped for a full socket),
 *    SO_RCVBUF = recv_buf_size when the URL gives one;
 *  - send: UDP, IP_MULTICAST_TTL = ttl, IP_MULTICAST_LOOP on: every receiver on this host gets
 *    each datagram sent, this process's own receive sockets included.
 *
 * Time: every call is one system call at most (open and close: a few), none blocks except
 * rtd_lcm_udpm_wait for its timeout; one read (recvmmsg) takes up to RTD_LCM_RX_BATCH datagrams.
 * Memory: the caller's rtd_lcm_udpm_t (its receive buffers: RTD_LCM_RX_BATCH x
 * RTD_LCM_DGRAM_MAX bytes); nothing is allocated. Threads: one thread per object at a time.
 */
#ifndef RTD_LCM_UDPM_H
#define RTD_LCM_UDPM_H

#include <netinet/in.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/socket.h>
#include <time.h>

#include "rtd/linux/err.h"

#define RTD_LCM_DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"
#define RTD_LCM_MAGIC_SHORT 0x4c433032u /* "LC02": a whole message in one datagram */
#define RTD_LCM_MAGIC_LONG 0x4c433033u  /* "LC03": a fragment */
#define RTD_LCM_HEADER 8                /* bytes of the small-message header */
#define RTD_LCM_CHANNEL_MAX 63          /* characters of a channel name (LCM's limit) */
#define RTD_LCM_DGRAM_MAX 4096          /* bytes read of a datagram; a longer one is truncated */
#define RTD_LCM_RX_BATCH 16             /* datagrams read by one rtd_lcm_udpm_recv at most */

typedef struct {
    struct in_addr group;               /* multicast group */
    uint16_t port;                      /* host byte order */
    uint8_t ttl;                        /* 0: the host only */
    int recv_buf_size;                  /* SO_RCVBUF in bytes; 0: the kernel's default */
} rtd_lcm_url_t;

/* Parse a udpm URL (NULL or "": LCM_DEFAULT_URL, else RTD_LCM_DEFAULT_URL). RTD_E_LCM_INIT for
 * anything else, with the reason in why (if not NULL). Pure but for getenv; any thread. */
RTD_MUST_USE rtd_err_t rtd_lcm_url_parse(const char *url, rtd_lcm_url_t *out, char *why, size_t why_size);

typedef enum {
    RTD_LCM_DG_MSG = 0,      /* a small message: channel and payload set */
    RTD_LCM_DG_FRAGMENT = 1, /* a fragment of a big message ("LC03") */
    RTD_LCM_DG_JUNK = 2      /* not an LCM datagram */
} rtd_lcm_dg_kind_t;

/* Classify one datagram (invariants above). Pure, O(64); any thread. */
rtd_lcm_dg_kind_t rtd_lcm_dgram_parse(const uint8_t *d, size_t len, const char **channel, const uint8_t **payload,
                                      size_t *payload_len);

/* Write the small-message header (counter 0) and the NUL-terminated channel into buf; the
 * payload goes at the returned offset. -1 for an empty channel, one longer than 63 characters,
 * or cap too small. Pure. */
int rtd_lcm_dgram_header(uint8_t *buf, size_t cap, const char *channel);

typedef struct {
    rtd_lcm_url_t url;
    int rx_fd, tx_fd;                   /* -1 when closed; rx_fd -1 for a send-only object */
    struct sockaddr_in dest;
    uint32_t tx_counter;                /* the header's message counter of the next send */
    uint32_t rx_kernel_drops;           /* SO_RXQ_OVFL: the kernel's running count of datagrams
                                           dropped because the receive socket was full (it comes
                                           with the next datagram queued after the drops) */
    /* the datagrams of the last rtd_lcm_udpm_recv: k < its return value */
    uint8_t rx[RTD_LCM_RX_BATCH][RTD_LCM_DGRAM_MAX];
    size_t rx_len[RTD_LCM_RX_BATCH];    /* bytes in rx[k] (at most RTD_LCM_DGRAM_MAX) */
    uint8_t rx_truncated[RTD_LCM_RX_BATCH]; /* 1: the datagram was longer; its rest is lost */
    int64_t rx_ns[RTD_LCM_RX_BATCH];    /* the kernel's receive time, CLOCK_REALTIME in ns */
    union {
        struct cmsghdr align;
        uint8_t buf[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t)) + 64];
    } cmsg[RTD_LCM_RX_BATCH];
} rtd_lcm_udpm_t;

/* Open the send socket and, when receive is 1, the receive socket (above). RTD_E_LCM_INIT with
 * a message on stderr naming the URL and the failing step (no multicast route: ENODEV,
 * ENETUNREACH). who names the caller in that message. */
RTD_MUST_USE rtd_err_t rtd_lcm_udpm_open(rtd_lcm_udpm_t *s, const char *url, int receive, const char *who);
/* Read the datagrams waiting, at most max of them (1..RTD_LCM_RX_BATCH), in one system call
 * (recvmmsg, MSG_DONTWAIT: never blocks). Returns how many were read, each in s->rx[k] with
 * rx_len, rx_truncated and rx_ns (the time of the call when the kernel gave none); 0 when none
 * is waiting; -1 on a socket error. */
int rtd_lcm_udpm_recv(rtd_lcm_udpm_t *s, int max);
/* Wait until a datagram is waiting or timeout_ms passed (poll). 1: one is waiting, 0: not. */
int rtd_lcm_udpm_wait(rtd_lcm_udpm_t *s, int timeout_ms);
/* Send one datagram that starts with a header from rtd_lcm_dgram_header: its counter is set
 * here. Never blocks (MSG_DONTWAIT): RTD_E_LCM_PUBLISH when the kernel refused it. */
RTD_MUST_USE rtd_err_t rtd_lcm_udpm_send(rtd_lcm_udpm_t *s, uint8_t *dgram, size_t len);
void rtd_lcm_udpm_close(rtd_lcm_udpm_t *s);

#endif /* RTD_LCM_UDPM_H */
