/* LCM's UDP multicast transport on sockets of our own (rtd/linux/lcm_udpm.h). */
#define _GNU_SOURCE
#include "rtd/linux/lcm_udpm.h"

#include <arpa/inet.h>
#include <errno.h>
#include <limits.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static rtd_err_t url_fail(char *why, const size_t why_size, const char *url, const char *reason)
{
    if (why && why_size)
        snprintf(why, why_size, "'%s': %s", url, reason);
    return RTD_E_LCM_INIT;
}

/* A decimal integer in [lo, hi] spanning exactly [s, end). */
static int parse_int(const char *s, const char *end, const long lo, const long hi, long *out)
{
    char buf[24];
    const size_t n = (size_t)(end - s);
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, s, n);
    buf[n] = 0;
    char *e;
    errno = 0;
    const long v = strtol(buf, &e, 10);
    if (errno || *e || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/* GROUP:PORT, the URL's [net, net_end): LCM's default group and port when empty, port 7667
 * when missing; the group must be an IPv4 multicast address. */
static rtd_err_t parse_group(const char *url, const char *net, const char *net_end, rtd_lcm_url_t *out, char *why,
                             const size_t why_size)
{
    const char *colon = memchr(net, ':', (size_t)(net_end - net));
    char host[32];
    if (net == net_end) {
        snprintf(host, sizeof host, "239.255.76.67");
        out->port = 7667;
    } else {
        const char *host_end = colon ? colon : net_end;
        if ((size_t)(host_end - net) >= sizeof host)
            return url_fail(why, why_size, url, "the group is not an IPv4 address");
        memcpy(host, net, (size_t)(host_end - net));
        host[host_end - net] = 0;
        long port = 7667;
        if (colon && parse_int(colon + 1, net_end, 1, 65535, &port))
            return url_fail(why, why_size, url, "the port is not a number in 1..65535");
        out->port = (uint16_t)port;
    }
    if (inet_aton(host, &out->group) == 0)
        return url_fail(why, why_size, url, "the group is not an IPv4 address");
    if (!IN_MULTICAST(ntohl(out->group.s_addr)))
        return url_fail(why, why_size, url, "the group is not a multicast address (224.0.0.0/4)");
    return RTD_OK;
}

/* One option, key=value in [p, end): ttl or recv_buf_size (an empty one is allowed). */
static rtd_err_t parse_option(const char *url, const char *p, const char *end, rtd_lcm_url_t *out, char *why,
                              const size_t why_size)
{
    const char *eq = memchr(p, '=', (size_t)(end - p));
    long v;
    if (!eq) {
        if (end != p)
            return url_fail(why, why_size, url, "an option without a value");
    } else if ((size_t)(eq - p) == 3 && !strncmp(p, "ttl", 3)) {
        if (parse_int(eq + 1, end, 0, 255, &v))
            return url_fail(why, why_size, url, "ttl is not a number in 0..255");
        out->ttl = (uint8_t)v;
    } else if ((size_t)(eq - p) == 13 && !strncmp(p, "recv_buf_size", 13)) {
        if (parse_int(eq + 1, end, 1, INT_MAX, &v))
            return url_fail(why, why_size, url, "recv_buf_size is not a positive number of bytes");
        out->recv_buf_size = (int)v;
    } else {
        return url_fail(why, why_size, url, "an option other than ttl and recv_buf_size");
    }
    return RTD_OK;
}

rtd_err_t rtd_lcm_url_parse(const char *url, rtd_lcm_url_t *out, char *why, const size_t why_size)
{
    if (!out)
        return RTD_E_ARG;
    if (!url || !*url)
        url = getenv("LCM_DEFAULT_URL");
    if (!url || !*url)
        url = RTD_LCM_DEFAULT_URL;
    memset(out, 0, sizeof *out);
    static const char scheme[] = "udpm://";
    if (strncmp(url, scheme, sizeof scheme - 1) != 0)
        return url_fail(why, why_size, url, "not a udpm:// URL (only UDP multicast is read without liblcm)");
    const char *net = url + sizeof scheme - 1;
    const char *args = strchr(net, '?');
    rtd_err_t e = parse_group(url, net, args ? args : net + strlen(net), out, why, why_size);
    /* options: key=value, separated by '&' (liblcm also accepts further '?') */
    for (const char *p = args; e == RTD_OK && p && *p;) {
        p++;
        const char *end = p + strcspn(p, "&?");
        e = parse_option(url, p, end, out, why, why_size);
        p = end;
    }
    return e;
}

rtd_lcm_dg_kind_t rtd_lcm_dgram_parse(const uint8_t *d, const size_t len, const char **channel,
                                      const uint8_t **payload, size_t *payload_len)
{
    if (!d || len < RTD_LCM_HEADER)
        return RTD_LCM_DG_JUNK;
    const uint32_t magic = (uint32_t)d[0] << 24 | (uint32_t)d[1] << 16 | (uint32_t)d[2] << 8 | d[3];
    if (magic == RTD_LCM_MAGIC_LONG)
        return RTD_LCM_DG_FRAGMENT;
    if (magic != RTD_LCM_MAGIC_SHORT)
        return RTD_LCM_DG_JUNK;
    const size_t room = len - RTD_LCM_HEADER;
    const uint8_t *name = d + RTD_LCM_HEADER;
    const uint8_t *nul = memchr(name, 0, room < RTD_LCM_CHANNEL_MAX + 1 ? room : RTD_LCM_CHANNEL_MAX + 1);
    if (!nul || nul == name)
        return RTD_LCM_DG_JUNK;
    *channel = (const char *)name;
    *payload = nul + 1;
    *payload_len = len - (size_t)(nul + 1 - d);
    return RTD_LCM_DG_MSG;
}

int rtd_lcm_dgram_header(uint8_t *buf, const size_t cap, const char *channel)
{
    const size_t n = channel ? strnlen(channel, RTD_LCM_CHANNEL_MAX + 1) : 0;
    if (n == 0 || n > RTD_LCM_CHANNEL_MAX || cap < RTD_LCM_HEADER + n + 1)
        return -1;
    buf[0] = (uint8_t)(RTD_LCM_MAGIC_SHORT >> 24);
    buf[1] = (uint8_t)(RTD_LCM_MAGIC_SHORT >> 16);
    buf[2] = (uint8_t)(RTD_LCM_MAGIC_SHORT >> 8);
    buf[3] = (uint8_t)RTD_LCM_MAGIC_SHORT;
    memset(buf + 4, 0, 4);
    memcpy(buf + RTD_LCM_HEADER, channel, n + 1);
    return (int)(RTD_LCM_HEADER + n + 1);
}

static rtd_err_t open_fail(rtd_lcm_udpm_t *s, const char *who, const char *url, const char *step, const int err)
{
    const int route = err == ENODEV || err == ENETUNREACH || err == EADDRNOTAVAIL;
    fprintf(stderr, "%s: cannot open LCM at %s: %s: %s%s\n", who ? who : "lcm", url ? url : "the default URL", step,
            strerror(err), route ? " (is multicast routed? e.g. ip route add 224.0.0.0/4 dev lo)" : "");
    rtd_lcm_udpm_close(s);
    return RTD_E_LCM_INIT;
}

rtd_err_t rtd_lcm_udpm_open(rtd_lcm_udpm_t *s, const char *url, const int receive, const char *who)
{
    if (!s)
        return RTD_E_ARG;
    memset(s, 0, sizeof *s);
    s->rx_fd = s->tx_fd = -1;
    char why[160];
    if (rtd_lcm_url_parse(url, &s->url, why, sizeof why) != RTD_OK) {
        fprintf(stderr, "%s: cannot open LCM: %s\n", who ? who : "lcm", why);
        return RTD_E_LCM_INIT;
    }
    s->dest.sin_family = AF_INET;
    s->dest.sin_addr = s->url.group;
    s->dest.sin_port = htons(s->url.port);
    /* a route to the group, tested as liblcm does: connect() on a socket of its own (the send
     * socket stays unconnected, as liblcm's does) */
    const int probe = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (probe < 0)
        return open_fail(s, who, url, "socket", errno);
    const int routed = connect(probe, (const struct sockaddr *)&s->dest, sizeof s->dest) == 0 ? 0 : errno;
    close(probe);
    if (routed)
        return open_fail(s, who, url, "no route to the group", routed);
    s->tx_fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (s->tx_fd < 0)
        return open_fail(s, who, url, "socket", errno);
    const unsigned char ttl = s->url.ttl;
    const int one = 1;
    if (setsockopt(s->tx_fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) < 0)
        return open_fail(s, who, url, "IP_MULTICAST_TTL", errno);
    if (setsockopt(s->tx_fd, IPPROTO_IP, IP_MULTICAST_LOOP, &one, sizeof one) < 0)
        return open_fail(s, who, url, "IP_MULTICAST_LOOP", errno);
    if (!receive)
        return RTD_OK;
    s->rx_fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (s->rx_fd < 0)
        return open_fail(s, who, url, "socket", errno);
    if (setsockopt(s->rx_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0)
        return open_fail(s, who, url, "SO_REUSEADDR", errno);
#if defined(__APPLE__) || defined(__FreeBSD__)
    if (setsockopt(s->rx_fd, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one) < 0)
        return open_fail(s, who, url, "SO_REUSEPORT", errno);
#endif
    if (s->url.recv_buf_size > 0 &&
        setsockopt(s->rx_fd, SOL_SOCKET, SO_RCVBUF, &s->url.recv_buf_size, sizeof s->url.recv_buf_size) < 0)
        return open_fail(s, who, url, "SO_RCVBUF", errno);
    if (setsockopt(s->rx_fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) < 0)
        return open_fail(s, who, url, "SO_TIMESTAMPNS", errno);
    if (setsockopt(s->rx_fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) < 0)
        return open_fail(s, who, url, "SO_RXQ_OVFL", errno);
    if (bind(s->rx_fd, (const struct sockaddr *)&s->dest, sizeof s->dest) < 0)
        return open_fail(s, who, url, "bind", errno);
    const struct ip_mreq mreq = { .imr_multiaddr = s->url.group, .imr_interface.s_addr = htonl(INADDR_ANY) };
    if (setsockopt(s->rx_fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0)
        return open_fail(s, who, url, "IP_ADD_MEMBERSHIP", errno);
    return RTD_OK;
}

static int64_t realtime_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int rtd_lcm_udpm_recv(rtd_lcm_udpm_t *s, const int max)
{
    if (s->rx_fd < 0 || max < 1)
        return -1;
    const unsigned want = (unsigned)(max < RTD_LCM_RX_BATCH ? max : RTD_LCM_RX_BATCH);
    struct mmsghdr mm[RTD_LCM_RX_BATCH];
    struct iovec iov[RTD_LCM_RX_BATCH];
    memset(mm, 0, want * sizeof mm[0]);
    for (unsigned k = 0; k < want; k++) {
        iov[k].iov_base = s->rx[k];
        iov[k].iov_len = RTD_LCM_DGRAM_MAX;
        mm[k].msg_hdr.msg_iov = &iov[k];
        mm[k].msg_hdr.msg_iovlen = 1;
        mm[k].msg_hdr.msg_control = s->cmsg[k].buf;
        mm[k].msg_hdr.msg_controllen = sizeof s->cmsg[k].buf;
    }
    int n;
    do {
        /* MSG_TRUNC: msg_len is the datagram's whole length */
        n = recvmmsg(s->rx_fd, mm, want, MSG_DONTWAIT | MSG_TRUNC, NULL);
    } while (n < 0 && errno == EINTR);
    if (n < 0)
        return errno == EAGAIN || errno == EWOULDBLOCK ? 0 : -1;
    int64_t now = 0;
    for (int k = 0; k < n; k++) {
        struct msghdr *const msg = &mm[k].msg_hdr;
        const size_t whole = mm[k].msg_len;
        s->rx_truncated[k] = whole > RTD_LCM_DGRAM_MAX || (msg->msg_flags & MSG_TRUNC) != 0;
        s->rx_len[k] = whole < RTD_LCM_DGRAM_MAX ? whole : RTD_LCM_DGRAM_MAX;
        s->rx_ns[k] = 0;
        for (struct cmsghdr *c = CMSG_FIRSTHDR(msg); c; c = CMSG_NXTHDR(msg, c)) {
            if (c->cmsg_level != SOL_SOCKET)
                continue;
            if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(struct timespec))) {
                struct timespec ts;
                memcpy(&ts, CMSG_DATA(c), sizeof ts);
                s->rx_ns[k] = (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
            } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
                memcpy(&s->rx_kernel_drops, CMSG_DATA(c), sizeof s->rx_kernel_drops);
            }
        }
        if (!s->rx_ns[k])
            s->rx_ns[k] = now ? now : (now = realtime_ns());
    }
    return n;
}

int rtd_lcm_udpm_wait(rtd_lcm_udpm_t *s, const int timeout_ms)
{
    if (s->rx_fd < 0)
        return 0;
    struct pollfd p = { .fd = s->rx_fd, .events = POLLIN };
    return poll(&p, 1, timeout_ms) > 0 && (p.revents & POLLIN);
}

rtd_err_t rtd_lcm_udpm_send(rtd_lcm_udpm_t *s, uint8_t *dgram, const size_t len)
{
    if (s->tx_fd < 0 || len < RTD_LCM_HEADER)
        return RTD_E_ARG;
    const uint32_t k = s->tx_counter++;
    dgram[4] = (uint8_t)(k >> 24);
    dgram[5] = (uint8_t)(k >> 16);
    dgram[6] = (uint8_t)(k >> 8);
    dgram[7] = (uint8_t)k;
    ssize_t n;
    do {
        n = sendto(s->tx_fd, dgram, len, MSG_DONTWAIT | MSG_NOSIGNAL, (const struct sockaddr *)&s->dest,
                   sizeof s->dest);
    } while (n < 0 && errno == EINTR);
    return n == (ssize_t)len ? RTD_OK : RTD_E_LCM_PUBLISH;
}

void rtd_lcm_udpm_close(rtd_lcm_udpm_t *s)
{
    if (!s)
        return;
    if (s->rx_fd >= 0)
        close(s->rx_fd);
    if (s->tx_fd >= 0)
        close(s->tx_fd);
    s->rx_fd = s->tx_fd = -1;
}
