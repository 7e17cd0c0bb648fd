/*
 * The SocketCAN transport's logic through its seam, on any host (no CAN needed): errno mapping,
 * a failure injected at each system call of open in turn, every send failure path, error
 * frames, timestamps and drop counts on receive, and the batches (sendmmsg and recvmmsg: a
 * partial send, a failure in the middle of a batch, mixed frames in one read). tests/vcan/ runs
 * the same transport on real vcan sockets.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <string.h>
#include <sys/socket.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "rtd/linux/can.h"
#include "rtd_test.h"

/* ------------------------------------------------------------------ a scripted fake kernel */

#define MAX_Q 64
typedef struct {
    int next_fd;
    int open_fds;     /* sockets open now */
    int calls;        /* set-up system calls so far */
    int fail_at;      /* the set-up call number that fails (-1 none) */
    int fail_errno;
    /* sendmmsg: messages count across calls (on send_fail_fd only, when it is >= 0) */
    int send_calls;   /* sendmmsg calls */
    int send_msgs;    /* messages the kernel took or refused */
    int send_fd_msgs; /* of those, on send_fail_fd */
    int send_fail_fd; /* -1: any */
    int send_fail_at; /* message number that fails (-1 none) */
    int send_errno;
    int send_partial; /* > 0: at most this many messages per call, without an error */
    int send_short;   /* each message is sent short */
    struct can_frame sent[MAX_Q];
    int sent_fd[MAX_Q];
    int n_sent;
    /* receive queue: frames with the fd they arrive on, or an errno to return */
    struct { int fd; struct can_frame cf; int err; int64_t ts_ns; int drops; int size; } q[MAX_Q];
    int nq, qi;
    int recv_calls;
    int recv_max_vlen;
    int setsockopt_names[32];
    int n_setsockopt;
} fake_t;

static int step(fake_t *f)
{
    if (f->calls++ == f->fail_at) {
        errno = f->fail_errno;
        return -1;
    }
    return 0;
}
static int f_socket(void *c, int d, int t, int p)
{
    fake_t *f = c;
    assert_int_equal(d, PF_CAN);
    assert_true(t & SOCK_NONBLOCK);
    assert_int_equal(p, CAN_RAW);
    if (step(f) < 0) return -1;
    f->open_fds++;
    return f->next_fd++;
}
static int f_setsockopt(void *c, int fd, int level, int name, const void *val, socklen_t len)
{
    fake_t *f = c;
    (void)fd, (void)level, (void)val, (void)len;
    if (step(f) < 0) return -1;
    if (f->n_setsockopt < 32) f->setsockopt_names[f->n_setsockopt++] = name;
    return 0;
}
static int f_ifindex(void *c, int fd, const char *name)
{
    (void)fd;
    if (step(c) < 0) return -1;
    return (int)strlen(name); /* any positive index */
}
static int f_bind(void *c, int fd, const struct sockaddr *a, socklen_t len)
{
    (void)fd, (void)a, (void)len;
    return step(c);
}
/* The kernel's sendmmsg: messages in order until one fails; -1 with errno when the first fails,
 * else the number done (the failing one is then first in the caller's next call). */
static int f_sendmmsg(void *c, int fd, struct mmsghdr *m, unsigned int vlen, int flags)
{
    fake_t *f = c;
    assert_true(flags & MSG_DONTWAIT);
    assert_true(vlen >= 1 && vlen <= RTD_CAN_BATCH);
    f->send_calls++;
    int done = 0;
    for (unsigned int k = 0; k < vlen; k++) {
        if (f->send_partial > 0 && done == f->send_partial) break;
        assert_int_equal(m[k].msg_hdr.msg_iovlen, 1);
        assert_int_equal(m[k].msg_hdr.msg_iov[0].iov_len, sizeof(struct can_frame));
        const int counted = f->send_fail_fd < 0 || f->send_fail_fd == fd;
        const int n = f->send_fail_fd < 0 ? f->send_msgs : f->send_fd_msgs;
        if (counted && n == f->send_fail_at) {
            if (done > 0) break; /* reported by the next call */
            f->send_msgs++;
            f->send_fd_msgs++;
            errno = f->send_errno;
            return -1;
        }
        f->send_msgs++;
        f->send_fd_msgs += counted;
        if (f->n_sent < MAX_Q) {
            memcpy(&f->sent[f->n_sent], m[k].msg_hdr.msg_iov[0].iov_base, sizeof(struct can_frame));
            f->sent_fd[f->n_sent++] = fd;
        }
        m[k].msg_len = f->send_short ? 5 : (unsigned int)sizeof(struct can_frame);
        done++;
    }
    return done;
}
/* One message of the queue into m: a timestamp, then the drop count, as the kernel writes them. */
static void deliver(fake_t *f, const int i, struct mmsghdr *mm)
{
    struct msghdr *m = &mm->msg_hdr;
    memcpy(m->msg_iov[0].iov_base, &f->q[i].cf, sizeof(struct can_frame));
    char *p = m->msg_control;
    size_t used = 0;
    struct cmsghdr *h = (struct cmsghdr *)(void *)p;
    h->cmsg_level = SOL_SOCKET;
    h->cmsg_type = SCM_TIMESTAMPNS;
    h->cmsg_len = CMSG_LEN(sizeof(struct timespec));
    const struct timespec ts = { (time_t)(f->q[i].ts_ns / 1000000000), (long)(f->q[i].ts_ns % 1000000000) };
    memcpy(CMSG_DATA(h), &ts, sizeof ts);
    used += CMSG_SPACE(sizeof ts);
    h = (struct cmsghdr *)(void *)(p + used);
    h->cmsg_level = SOL_SOCKET;
    h->cmsg_type = SO_RXQ_OVFL;
    h->cmsg_len = CMSG_LEN(sizeof(uint32_t));
    const uint32_t d = (uint32_t)f->q[i].drops;
    memcpy(CMSG_DATA(h), &d, sizeof d);
    used += CMSG_SPACE(sizeof d);
    assert_true(used <= m->msg_controllen);
    m->msg_controllen = used;
    m->msg_flags = 0;
    mm->msg_len = f->q[i].size ? (unsigned int)f->q[i].size : (unsigned int)sizeof(struct can_frame);
}
/* The kernel's recvmmsg without waiting: queued messages of this fd up to vlen; an error first
 * in line fails the call, one after messages waits for the next call. */
static int f_recvmmsg(void *c, int fd, struct mmsghdr *m, unsigned int vlen, int flags)
{
    fake_t *f = c;
    assert_true(flags & MSG_DONTWAIT);
    assert_true(vlen >= 1 && vlen <= RTD_CAN_BATCH);
    f->recv_calls++;
    if ((int)vlen > f->recv_max_vlen) f->recv_max_vlen = (int)vlen;
    int done = 0;
    while (done < (int)vlen && f->qi < f->nq && f->q[f->qi].fd == fd) {
        if (f->q[f->qi].err) {
            if (done > 0) break;
            errno = f->q[f->qi++].err;
            return -1;
        }
        deliver(f, f->qi++, &m[done++]);
    }
    if (done == 0) {
        errno = EAGAIN;
        return -1;
    }
    return done;
}
static int f_close(void *c, int fd)
{
    fake_t *f = c;
    (void)fd;
    f->open_fds--;
    return 0;
}
static const rtd_can_ops_t fake_ops = { f_socket, f_setsockopt, f_ifindex, f_bind, f_sendmmsg, f_recvmmsg, f_close };

static void fake_init(fake_t *f)
{
    memset(f, 0, sizeof *f);
    f->next_fd = 10;
    f->fail_at = -1;
    f->send_fail_fd = -1;
    f->send_fail_at = -1;
}

static const rtd_can_bus_cfg_t two_buses[2] = {
    { .ifname = "can0", .rx_ids = { 0 }, .n_rx_ids = 1 },
    { .ifname = "can1", .rx_ids = { 0, 0x100 }, .n_rx_ids = 2 },
};

/* ------------------------------------------------------------------------------------ tests */

static void test_can_errno_mapping(void **state)
{
    (void)state;
    const struct { int e; rtd_err_t want; } m[] = {
        { 0, RTD_OK },
        { EAFNOSUPPORT, RTD_E_CAN_NO_CAN },     { EPROTONOSUPPORT, RTD_E_CAN_NO_CAN },
        { ENODEV, RTD_E_CAN_NO_IFACE },         { ENXIO, RTD_E_CAN_NO_IFACE },
        { ENETDOWN, RTD_E_CAN_DOWN },           { ENOBUFS, RTD_E_CAN_TX_FULL },
        { EAGAIN, RTD_E_CAN_AGAIN },            { EWOULDBLOCK, RTD_E_CAN_AGAIN },
        { EPERM, RTD_E_CAN_PERM },              { EACCES, RTD_E_CAN_PERM },
        { EINVAL, RTD_E_CAN_FRAME },            { EMSGSIZE, RTD_E_CAN_FRAME },
        { EMFILE, RTD_E_CAN_RESOURCE },         { ENFILE, RTD_E_CAN_RESOURCE },
        { ENOMEM, RTD_E_CAN_RESOURCE },         { EIO, RTD_E_CAN_IO },
        { EBADF, RTD_E_CAN_IO },                { 12345, RTD_E_CAN_IO },
    };
    for (size_t i = 0; i < sizeof m / sizeof m[0]; i++) {
        assert_int_equal(rtd_can_errno(m[i].e), m[i].want);
        /* every code has its own text */
        assert_string_not_equal(rtd_linux_err_str(m[i].want), "unknown error");
    }
    assert_string_equal(rtd_can_state_str(RTD_CAN_STATE_BUS_OFF), "bus-off");
}

/* nanopb's habit: fail each system call of open in turn; every failure maps to its error, no
 * socket stays open, failed_bus names the bus. */
static void test_can_open_fails_at_every_step_and_leaks_nothing(void **state)
{
    (void)state;
    fake_t f;
    fake_init(&f);
    rtd_can_t can;
    assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
    const int total = f.calls; /* socket, ifindex, 4 setsockopt, bind: per bus */
    assert_int_equal(total, 14);
    assert_int_equal(f.open_fds, 2);
    /* the options asked for: filter, error filter, timestamps, drop count */
    const int want_opts[4] = { CAN_RAW_FILTER, CAN_RAW_ERR_FILTER, SO_TIMESTAMPNS, SO_RXQ_OVFL };
    for (int i = 0; i < 4; i++) assert_int_equal(f.setsockopt_names[i], want_opts[i]);
    rtd_can_close(&can);
    assert_int_equal(f.open_fds, 0);
    rtd_can_close(&can); /* idempotent */
    assert_int_equal(f.open_fds, 0);
    const int errs[3] = { ENOBUFS, EPERM, EAFNOSUPPORT };
    for (int at = 0; at < total; at++) {
        for (int k = 0; k < 3; k++) {
            fake_init(&f);
            f.fail_at = at;
            f.fail_errno = errs[k];
            const rtd_err_t e = rtd_can_open(&can, two_buses, 2, &fake_ops, &f);
            assert_int_equal(e, rtd_can_errno(errs[k]));
            assert_int_equal(f.open_fds, 0);
            assert_int_equal(can.failed_bus, at / 7);
            assert_int_equal(can.bus[at / 7].last_err, e);
            for (int b = 0; b < RTD_CAN_MAX_BUSES; b++) assert_int_equal(can.bus[b].fd, -1);
            /* a failed open leaves nothing to send on */
            const rtd_can_frame_t fr = { .id = 1, .len = 8, .bus = 0 };
            rtd_err_t st = RTD_OK;
            assert_int_equal(rtd_can_send(&can, &fr, 1, &st), 0);
            assert_int_equal(st, RTD_E_ARG);
        }
    }
}

static void test_can_open_rejects_bad_configuration(void **state)
{
    (void)state;
    fake_t f;
    fake_init(&f);
    rtd_can_t can;
    rtd_can_bus_cfg_t c = { .ifname = "a_name_longer_than_15", .n_rx_ids = 0 };
    assert_int_equal(rtd_can_open(&can, &c, 1, &fake_ops, &f), RTD_E_CAN_NO_IFACE);
    c.ifname = "";
    assert_int_equal(rtd_can_open(&can, &c, 1, &fake_ops, &f), RTD_E_CAN_NO_IFACE);
    c.ifname = "can0";
    c.n_rx_ids = RTD_CAN_MAX_RX_IDS + 1;
    assert_int_equal(rtd_can_open(&can, &c, 1, &fake_ops, &f), RTD_E_CAN_FILTER);
    c.n_rx_ids = 1;
    c.rx_ids[0] = 0x800; /* not a standard id */
    assert_int_equal(rtd_can_open(&can, &c, 1, &fake_ops, &f), RTD_E_CAN_FILTER);
    assert_int_equal(rtd_can_open(&can, &c, 0, &fake_ops, &f), RTD_E_ARG);
    assert_int_equal(rtd_can_open(&can, &c, RTD_CAN_MAX_BUSES + 1, &fake_ops, &f), RTD_E_ARG);
    assert_int_equal(f.open_fds, 0);
    assert_int_equal(f.calls, 0);
}

/* On this machine's kernel, the real calls: no CAN at all gives RTD_E_CAN_NO_CAN; a kernel
 * with CAN but without the interface gives RTD_E_CAN_NO_IFACE. Either way, a clear error. */
static void test_can_open_on_this_kernel_says_what_is_missing(void **state)
{
    (void)state;
    const int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    const int has_can = s >= 0;
    if (s >= 0) close(s);
    rtd_can_t can;
    const rtd_can_bus_cfg_t c = { .ifname = "rtdnope0", .n_rx_ids = 0 };
    const rtd_err_t e = rtd_can_open(&can, &c, 1, NULL, NULL);
    assert_int_equal(e, has_can ? RTD_E_CAN_NO_IFACE : RTD_E_CAN_NO_CAN);
    assert_int_equal(can.failed_bus, 0);
    printf("this kernel: %s\n", rtd_linux_err_str(e));
}

static rtd_can_frame_t frame_on(uint8_t bus, uint32_t id)
{
    rtd_can_frame_t fr;
    memset(&fr, 0, sizeof fr);
    fr.bus = bus;
    fr.id = id;
    fr.len = 8;
    for (int i = 0; i < 8; i++) fr.data[i] = (uint8_t)(id + (uint32_t)i);
    return fr;
}

static void test_can_send_failure_paths(void **state)
{
    (void)state;
    const struct { int err; rtd_err_t code; int skips; } paths[] = {
        { ENOBUFS, RTD_E_CAN_TX_FULL, 1 },
        { EAGAIN, RTD_E_CAN_AGAIN, 1 },
        { ENETDOWN, RTD_E_CAN_DOWN, 1 },
        { EINVAL, RTD_E_CAN_FRAME, 0 },
        { EIO, RTD_E_CAN_IO, 0 },
    };
    for (size_t p = 0; p < sizeof paths / sizeof paths[0]; p++) {
        fake_t f;
        fake_init(&f);
        rtd_can_t can;
        assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
        /* bus 0: three frames, bus 1: two, interleaved; bus 0's first fails */
        const rtd_can_frame_t fr[5] = { frame_on(1, 1), frame_on(0, 2), frame_on(0, 3), frame_on(1, 4), frame_on(0, 5) };
        f.send_fail_fd = can.bus[0].fd;
        f.send_fail_at = 0;
        f.send_errno = paths[p].err;
        rtd_err_t st[5];
        const int sent = rtd_can_send(&can, fr, 5, st);
        const rtd_can_bus_t *b0 = &can.bus[0], *b1 = &can.bus[1];
        assert_int_equal(st[0], RTD_OK);
        assert_int_equal(st[1], paths[p].code);
        assert_int_equal(st[3], RTD_OK);
        if (paths[p].skips) { /* the rest of bus 0 is not attempted */
            assert_int_equal(st[2], paths[p].code);
            assert_int_equal(st[4], paths[p].code);
            assert_int_equal(sent, 2);
            assert_int_equal(f.send_msgs, 3);
            assert_int_equal(f.send_calls, 2); /* one per bus */
            assert_int_equal(b0->diag.tx_skipped, 2);
        } else {
            assert_int_equal(st[2], RTD_OK);
            assert_int_equal(st[4], RTD_OK);
            assert_int_equal(sent, 4);
            assert_int_equal(f.send_msgs, 5);
            assert_int_equal(f.send_calls, 3); /* bus 0 again after its refused first frame */
            assert_int_equal(b0->diag.tx_other, 1);
        }
        assert_int_equal(b0->last_err, paths[p].code);
        assert_int_equal(b1->last_err, RTD_OK);
        assert_int_equal(b1->diag.tx_frames, 2);
        assert_int_equal(b0->diag.tx_no_buffer, paths[p].err == ENOBUFS);
        assert_int_equal(b0->diag.tx_again, paths[p].err == EAGAIN);
        assert_int_equal(b0->diag.tx_down, paths[p].err == ENETDOWN);
        assert_int_equal(b0->state, paths[p].err == ENETDOWN ? RTD_CAN_STATE_DOWN : RTD_CAN_STATE_ACTIVE);
        /* the next batch tries again and recovers */
        f.send_fail_at = -1;
        f.send_calls = 0;
        assert_int_equal(rtd_can_send(&can, fr, 5, st), 5);
        assert_int_equal(f.send_calls, 2);
        assert_int_equal(b0->state, RTD_CAN_STATE_ACTIVE);
        rtd_can_close(&can);
    }
}

static void test_can_send_builds_kernel_frames(void **state)
{
    (void)state;
    fake_t f;
    fake_init(&f);
    rtd_can_t can;
    assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
    rtd_can_frame_t fr[5] = { frame_on(0, 0x123), frame_on(1, 0x7FF), frame_on(0, 0x1ABCDEF), frame_on(0, 9),
                              frame_on(7, 1) };
    fr[2].flags = RTD_CAN_FLAG_EFF;
    fr[3].len = 9; /* refused before the kernel */
    rtd_err_t st[5];
    assert_int_equal(rtd_can_send(&can, fr, 5, st), 3);
    assert_int_equal(st[3], RTD_E_CAN_FRAME);
    assert_int_equal(st[4], RTD_E_ARG);
    assert_int_equal(f.n_sent, 3);
    assert_int_equal(f.send_calls, 2); /* one per bus: bus 0's frames in their order, then bus 1's */
    assert_int_equal(f.sent[0].can_id, 0x123);
    assert_int_equal(f.sent[1].can_id, 0x1ABCDEF | CAN_EFF_FLAG);
    assert_int_equal(f.sent[2].can_id, 0x7FF);
    assert_int_equal(f.sent_fd[0], can.bus[0].fd);
    assert_int_equal(f.sent_fd[1], can.bus[0].fd);
    assert_int_equal(f.sent_fd[2], can.bus[1].fd);
    assert_int_equal(f.sent[0].len, 8);
    assert_memory_equal(f.sent[0].data, fr[0].data, 8);
    /* a short write is an I/O error */
    f.send_short = 1;
    assert_int_equal(rtd_can_send(&can, fr, 1, st), 0);
    assert_int_equal(st[0], RTD_E_CAN_IO);
    assert_int_equal(can.bus[0].diag.tx_other, 2); /* fr[3]'s length, then the short write */
    assert_int_equal(can.bus[0].last_err, RTD_E_CAN_IO);
    rtd_can_close(&can);
}

static void push(fake_t *f, int fd, canid_t id, uint8_t len, const uint8_t *data, int64_t ts, int drops)
{
    if (f->qi == f->nq) f->qi = f->nq = 0; /* all read: start the queue again */
    assert_true(f->nq < MAX_Q);
    memset(&f->q[f->nq], 0, sizeof f->q[0]);
    f->q[f->nq].fd = fd;
    f->q[f->nq].cf.can_id = id;
    f->q[f->nq].cf.len = len;
    if (data) memcpy(f->q[f->nq].cf.data, data, len);
    f->q[f->nq].ts_ns = ts;
    f->q[f->nq].drops = drops;
    f->nq++;
}
static void push_err(fake_t *f, int fd, int err)
{
    push(f, fd, 0, 0, NULL, 0, 0);
    f->q[f->nq - 1].err = err;
}

static void test_can_recv_frames_errors_timestamps(void **state)
{
    (void)state;
    fake_t f;
    fake_init(&f);
    rtd_can_t can;
    assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
    const int fd0 = can.bus[0].fd, fd1 = can.bus[1].fd;
    const uint8_t d[8] = { 1, 2, 3, 4, 5, 6, 7, 8 };
    uint8_t ctrl[8] = { 0 };
    push(&f, fd0, 0x000, 8, d, 1700000000123456789LL, 0);
    push(&f, fd0, CAN_ERR_FLAG | CAN_ERR_CRTL, 8, (ctrl[1] = CAN_ERR_CRTL_TX_WARNING, ctrl), 5, 0);
    push(&f, fd0, CAN_ERR_FLAG | CAN_ERR_CRTL, 8, (ctrl[1] = CAN_ERR_CRTL_TX_PASSIVE, ctrl), 6, 0);
    push(&f, fd0, CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_ACK, 8, NULL, 7, 3);
    push(&f, fd1, 0x100, 6, d, 8, 0);
    push(&f, fd1, CAN_EFF_FLAG | 0x100, 2, d, 9, 0);
    rtd_can_frame_t out[16];
    const int n = rtd_can_recv(&can, out, 16);
    assert_int_equal(n, 6);
    assert_int_equal(out[0].bus, 0);
    assert_int_equal(out[0].id, 0);
    assert_int_equal(out[0].flags, 0);
    assert_int_equal(out[0].len, 8);
    assert_memory_equal(out[0].data, d, 8);
    assert_true(out[0].timestamp_ns == 1700000000123456789LL);
    assert_int_equal(out[1].flags, RTD_CAN_FLAG_ERR);
    assert_int_equal(out[1].id, CAN_ERR_CRTL);
    assert_int_equal(out[3].id, CAN_ERR_BUSOFF | CAN_ERR_ACK);
    const rtd_can_bus_diag_t *d0 = &can.bus[0].diag;
    assert_int_equal(d0->rx_frames, 1);
    assert_int_equal(d0->rx_error_frames, 3);
    assert_int_equal(d0->rx_ctrl, 2);
    assert_int_equal(d0->rx_busoff, 1);
    assert_int_equal(d0->rx_no_ack, 1);
    assert_int_equal(d0->rx_kernel_drops, 3);
    assert_int_equal(can.bus[0].state, RTD_CAN_STATE_BUS_OFF);
    assert_int_equal(out[4].bus, 1);
    assert_int_equal(out[4].len, 6);
    assert_int_equal(out[5].flags, RTD_CAN_FLAG_EFF);
    assert_int_equal(out[5].id, 0x100);
    /* restarted: active again */
    push(&f, fd0, CAN_ERR_FLAG | CAN_ERR_RESTARTED, 8, NULL, 10, 3);
    assert_int_equal(rtd_can_recv(&can, out, 16), 1);
    assert_int_equal(can.bus[0].state, RTD_CAN_STATE_ACTIVE);
    assert_int_equal(can.bus[0].diag.rx_restarted, 1);
    /* max bounds the drain; the rest waits */
    for (int i = 0; i < 5; i++) push(&f, fd0, 0, 8, d, i, 0);
    assert_int_equal(rtd_can_recv(&can, out, 3), 3);
    assert_int_equal(rtd_can_recv(&can, out, 16), 2);
    assert_int_equal(rtd_can_recv(&can, out, 16), 0);
    /* a read error stops that bus for this call, not the others; a wrong-size read is skipped */
    push_err(&f, fd0, ENETDOWN);
    push(&f, fd1, 0x100, 6, d, 11, 0);
    push(&f, fd1, 0x100, 6, d, 12, 0);
    f.q[f.nq - 1].size = 5;
    push(&f, fd1, 0x100, 6, d, 13, 0);
    assert_int_equal(rtd_can_recv(&can, out, 16), 2);
    assert_int_equal(can.bus[0].state, RTD_CAN_STATE_DOWN);
    assert_int_equal(can.bus[0].last_err, RTD_E_CAN_DOWN);
    assert_int_equal(can.bus[0].diag.rx_fail, 1);
    assert_int_equal(can.bus[1].diag.rx_bad, 1);
    assert_true(out[1].timestamp_ns == 13);
    /* EINTR is retried */
    push_err(&f, fd0, EINTR);
    push(&f, fd0, 0, 8, d, 14, 0);
    assert_int_equal(rtd_can_recv(&can, out, 16), 1);
    assert_int_equal(can.bus[0].state, RTD_CAN_STATE_ACTIVE); /* a frame came: up again */
    rtd_can_close(&can);
}

/* Each bus's frames in one sendmmsg per RTD_CAN_BATCH, in their order; the buses apart. */
static void test_can_send_batches_per_bus(void **state)
{
    (void)state;
    fake_t f;
    fake_init(&f);
    rtd_can_t can;
    assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
    enum { N = 2 * RTD_CAN_BATCH + 8 };
    rtd_can_frame_t fr[N];
    for (int i = 0; i < N; i++) fr[i] = frame_on((uint8_t)(i % 2), (uint32_t)i);
    rtd_err_t st[N];
    assert_int_equal(rtd_can_send(&can, fr, N, st), N);
    for (int i = 0; i < N; i++) assert_int_equal(st[i], RTD_OK);
    /* 20 frames a bus: 16 + 4 each */
    assert_int_equal(f.send_calls, 4);
    assert_int_equal(f.n_sent, N);
    uint32_t last[2] = { 0, 0 };
    int seen[2] = { 0, 0 };
    for (int k = 0; k < N; k++) {
        const int b = f.sent_fd[k] == can.bus[0].fd ? 0 : 1;
        assert_int_equal(f.sent_fd[k], can.bus[b].fd);
        assert_int_equal(f.sent[k].can_id % 2, (uint32_t)b); /* on its own bus */
        if (seen[b]++) assert_true(f.sent[k].can_id > last[b]); /* in order within the bus */
        last[b] = f.sent[k].can_id;
    }
    assert_int_equal(can.bus[0].diag.tx_frames, N / 2);
    assert_int_equal(can.bus[1].diag.tx_frames, N / 2);
    rtd_can_close(&can);
}

/* A kernel that takes fewer messages than offered, without an error: the rest go in the next
 * call; a failure in the middle of a batch: the frames before it went out, it gets its error,
 * and the blocking errors skip the rest of the bus while the others let the rest go. */
static void test_can_send_partial_and_failing_batches(void **state)
{
    (void)state;
    const rtd_can_frame_t fr[4] = { frame_on(0, 1), frame_on(0, 2), frame_on(0, 3), frame_on(0, 4) };
    rtd_err_t st[4];
    fake_t f;
    rtd_can_t can;
    fake_init(&f);
    f.send_partial = 1;
    assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
    assert_int_equal(rtd_can_send(&can, fr, 4, st), 4);
    assert_int_equal(f.send_calls, 4);
    for (int i = 0; i < 4; i++) assert_int_equal(f.sent[i].can_id, (canid_t)(i + 1));
    assert_int_equal(can.bus[0].diag.tx_frames, 4);
    rtd_can_close(&can);

    const struct { int err; rtd_err_t code; int blocks; } paths[] = {
        { ENOBUFS, RTD_E_CAN_TX_FULL, 1 }, { EAGAIN, RTD_E_CAN_AGAIN, 1 }, { ENETDOWN, RTD_E_CAN_DOWN, 1 },
        { EINVAL, RTD_E_CAN_FRAME, 0 },    { EIO, RTD_E_CAN_IO, 0 },
    };
    for (size_t p = 0; p < sizeof paths / sizeof paths[0]; p++) {
        fake_init(&f);
        assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
        f.send_fail_at = 2; /* the third of the four */
        f.send_errno = paths[p].err;
        const rtd_can_bus_diag_t *d = &can.bus[0].diag;
        if (paths[p].blocks) {
            assert_int_equal(rtd_can_send(&can, fr, 4, st), 2);
            assert_int_equal(st[3], paths[p].code);
            assert_int_equal(f.send_calls, 2); /* 2 sent, then the refusal */
            assert_int_equal(d->tx_skipped, 1);
            assert_int_equal(d->tx_other, 0);
        } else {
            assert_int_equal(rtd_can_send(&can, fr, 4, st), 3);
            assert_int_equal(st[3], RTD_OK);
            assert_int_equal(f.send_calls, 3); /* 2 sent, the refusal, the last one */
            assert_int_equal(d->tx_skipped, 0);
            assert_int_equal(d->tx_other, 1);
            assert_int_equal(f.sent[2].can_id, 4);
        }
        assert_int_equal(st[0], RTD_OK);
        assert_int_equal(st[1], RTD_OK);
        assert_int_equal(st[2], paths[p].code);
        assert_int_equal(d->tx_frames, 2 + !paths[p].blocks);
        assert_int_equal(d->tx_no_buffer, paths[p].err == ENOBUFS);
        assert_int_equal(d->tx_again, paths[p].err == EAGAIN);
        assert_int_equal(d->tx_down, paths[p].err == ENETDOWN);
        assert_int_equal(can.bus[0].last_err, paths[p].code);
        assert_int_equal(can.bus[0].state, paths[p].err == ENETDOWN ? RTD_CAN_STATE_DOWN : RTD_CAN_STATE_ACTIVE);
        rtd_can_close(&can);
    }

    /* a refusal first in a later batch of the same bus (more than RTD_CAN_BATCH frames) blocks
     * what the scan of the frames has not reached yet, too */
    fake_init(&f);
    assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
    enum { N = RTD_CAN_BATCH + 6 };
    rtd_can_frame_t many[N];
    rtd_err_t mst[N];
    for (int i = 0; i < N; i++) many[i] = frame_on(0, (uint32_t)i);
    f.send_fail_at = RTD_CAN_BATCH + 1;
    f.send_errno = ENOBUFS;
    assert_int_equal(rtd_can_send(&can, many, N, mst), RTD_CAN_BATCH + 1);
    for (int i = 0; i < N; i++) assert_int_equal(mst[i], i <= RTD_CAN_BATCH ? RTD_OK : RTD_E_CAN_TX_FULL);
    assert_int_equal(can.bus[0].diag.tx_no_buffer, 1);
    assert_int_equal(can.bus[0].diag.tx_skipped, N - RTD_CAN_BATCH - 2);
    assert_int_equal(f.send_calls, 3); /* 16, then 1 of the 6, then the refusal */
    rtd_can_close(&can);
}

/* One recvmmsg brings data frames, error frames and a bad read together: each frame with its own
 * timestamp, the counters as frame by frame, the drop count of the newest; a short batch means
 * the bus is empty (no further read); a long queue takes RTD_CAN_BATCH a read. */
static void test_can_recv_batches_mixed_frames(void **state)
{
    (void)state;
    fake_t f;
    fake_init(&f);
    rtd_can_t can;
    assert_int_equal(rtd_can_open(&can, two_buses, 2, &fake_ops, &f), RTD_OK);
    const int fd0 = can.bus[0].fd, fd1 = can.bus[1].fd;
    const uint8_t d[8] = { 9, 8, 7, 6, 5, 4, 3, 2 };
    uint8_t ctrl[8] = { 0 };
    push(&f, fd0, 0x000, 8, d, 100, 0);
    push(&f, fd0, CAN_ERR_FLAG | CAN_ERR_CRTL, 8, (ctrl[1] = CAN_ERR_CRTL_RX_WARNING, ctrl), 101, 0);
    push(&f, fd0, CAN_EFF_FLAG | 0x123, 4, d, 102, 1);
    push(&f, fd0, 0x000, 8, d, 103, 1);
    f.q[f.nq - 1].size = 3; /* a bad read among them */
    push(&f, fd0, CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_BUSOFF, 8, NULL, 104, 2);
    push(&f, fd0, 0x000, 2, d, 105, 5);
    push(&f, fd1, 0x100, 6, d, 106, 0);
    rtd_can_frame_t out[16];
    assert_int_equal(rtd_can_recv(&can, out, 16), 6);
    assert_int_equal(f.recv_calls, 2); /* one per bus: both batches came back short */
    const int64_t ts[6] = { 100, 101, 102, 104, 105, 106 };
    for (int i = 0; i < 6; i++) {
        assert_true(out[i].timestamp_ns == ts[i]);
        assert_int_equal(out[i].bus, i < 5 ? 0 : 1);
    }
    assert_int_equal(out[1].flags, RTD_CAN_FLAG_ERR);
    assert_int_equal(out[2].flags, RTD_CAN_FLAG_EFF);
    assert_int_equal(out[2].id, 0x123);
    assert_int_equal(out[2].len, 4);
    assert_int_equal(out[3].flags, RTD_CAN_FLAG_ERR);
    assert_int_equal(out[3].id, CAN_ERR_PROT | CAN_ERR_BUSOFF);
    assert_int_equal(out[4].flags, 0);
    assert_int_equal(out[4].len, 2);
    assert_memory_equal(out[4].data, d, 2);
    const rtd_can_bus_diag_t *d0 = &can.bus[0].diag;
    assert_int_equal(d0->rx_frames, 3);
    assert_int_equal(d0->rx_error_frames, 2);
    assert_int_equal(d0->rx_ctrl, 1);
    assert_int_equal(d0->rx_prot, 1);
    assert_int_equal(d0->rx_busoff, 1);
    assert_int_equal(d0->rx_bad, 1);
    assert_int_equal(d0->rx_kernel_drops, 5);
    assert_int_equal(can.bus[0].state, RTD_CAN_STATE_BUS_OFF); /* a later data frame does not clear it */
    assert_int_equal(can.bus[1].diag.rx_frames, 1);

    /* a failure after frames of the same batch: the frames now, the failure on the next call */
    f.recv_calls = 0;
    push(&f, fd0, 0x000, 8, d, 200, 5);
    push_err(&f, fd0, ENETDOWN);
    assert_int_equal(rtd_can_recv(&can, out, 16), 1);
    assert_int_equal(can.bus[0].diag.rx_fail, 0);
    assert_int_equal(rtd_can_recv(&can, out, 16), 0);
    assert_int_equal(can.bus[0].diag.rx_fail, 1);
    assert_int_equal(can.bus[0].state, RTD_CAN_STATE_DOWN);
    assert_int_equal(can.bus[0].last_err, RTD_E_CAN_DOWN);

    /* 40 frames waiting: 16 + 16 + 8 (short: empty), and 1 read for the empty bus 1 */
    f.recv_calls = 0;
    f.recv_max_vlen = 0;
    for (int i = 0; i < 40; i++) push(&f, fd0, 0, 8, d, 300 + i, 5);
    rtd_can_frame_t big[64];
    assert_int_equal(rtd_can_recv(&can, big, 64), 40);
    assert_int_equal(f.recv_calls, 4);
    assert_int_equal(f.recv_max_vlen, RTD_CAN_BATCH);
    for (int i = 0; i < 40; i++) assert_true(big[i].timestamp_ns == 300 + i);
    assert_int_equal(can.bus[0].state, RTD_CAN_STATE_ACTIVE); /* frames came: up again */
    /* max is the bound: no more asked of the kernel than max frames */
    f.recv_calls = 0;
    f.recv_max_vlen = 0;
    for (int i = 0; i < 5; i++) push(&f, fd0, 0, 8, d, i, 5);
    assert_int_equal(rtd_can_recv(&can, big, 3), 3);
    assert_int_equal(f.recv_calls, 1);
    assert_int_equal(f.recv_max_vlen, 3);
    assert_int_equal(rtd_can_recv(&can, big, 64), 2);
    /* a bus of bad reads only: at most 2 max messages read per call, none of them returned */
    f.recv_calls = 0;
    f.recv_max_vlen = 0;
    for (int i = 0; i < 20; i++) {
        push(&f, fd0, 0, 8, d, i, 5);
        f.q[f.nq - 1].size = 9;
    }
    const uint32_t bad0 = can.bus[0].diag.rx_bad;
    assert_int_equal(rtd_can_recv(&can, big, 4), 0);
    assert_int_equal(can.bus[0].diag.rx_bad - bad0, 8);
    assert_int_equal(f.recv_calls, 3); /* 4 + 4 on bus 0 (the bound), then bus 1's empty read */
    rtd_can_close(&can);
}

static void test_can_open_mit_builds_filters_from_joints(void **state)
{
    (void)state;
    const rtd_mit_range_t r = RTD_MIT_RANGE_AK80_9;
    rtd_mit_joint_t j[3] = {
        { .can_id = 1, .reply_id = 0, .bus = 0, .reply_len = 8, .sign = 1, .range = r },
        { .can_id = 2, .reply_id = 0x10, .bus = 1, .reply_len = 6, .sign = 1, .range = r },
        { .can_id = 3, .reply_id = 0x11, .bus = 1, .reply_len = 6, .sign = 1, .range = r },
    };
    const char *names[2] = { "can0", "can1" };
    fake_t f;
    fake_init(&f);
    rtd_can_t can;
    assert_int_equal(rtd_can_open_mit(&can, names, 2, j, 3, &fake_ops, &f), RTD_OK);
    assert_int_equal(can.n_bus, 2);
    rtd_can_close(&can);
    j[2].bus = 2; /* a joint on a bus with no interface */
    assert_int_equal(rtd_can_open_mit(&can, names, 2, j, 3, &fake_ops, &f), RTD_E_CAN_CONFIG);
    j[2].bus = 1;
    j[2].can_id = 2; /* duplicate */
    assert_int_equal(rtd_can_open_mit(&can, names, 2, j, 3, &fake_ops, &f), RTD_E_CAN_CONFIG);
    assert_int_equal(f.open_fds, 0);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_can_errno_mapping),
        cmocka_unit_test(test_can_open_fails_at_every_step_and_leaks_nothing),
        cmocka_unit_test(test_can_open_rejects_bad_configuration),
        cmocka_unit_test(test_can_open_on_this_kernel_says_what_is_missing),
        cmocka_unit_test(test_can_send_failure_paths),
        cmocka_unit_test(test_can_send_builds_kernel_frames),
        cmocka_unit_test(test_can_recv_frames_errors_timestamps),
        cmocka_unit_test(test_can_send_batches_per_bus),
        cmocka_unit_test(test_can_send_partial_and_failing_batches),
        cmocka_unit_test(test_can_recv_batches_mixed_frames),
        cmocka_unit_test(test_can_open_mit_builds_filters_from_joints),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
