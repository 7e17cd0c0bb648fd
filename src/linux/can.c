/* SocketCAN transport: the contract (errno mapping, the failure paths of a send) is in rtd/linux/can.h. */
#define _GNU_SOURCE
#include <errno.h>
#include <net/if.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "rtd/linux/can.h"

_Static_assert(sizeof(struct can_frame) == sizeof(((rtd_can_t *)0)->rx_buf[0]), "rx_buf holds can_frames");
_Static_assert(sizeof(struct can_frame) == sizeof(((rtd_can_t *)0)->tx_buf[0]), "tx_buf holds can_frames");
_Static_assert(CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t)) <=
                   sizeof(((rtd_can_t *)0)->cmsg_buf[0]),
               "cmsg_buf holds a timestamp and a drop count per frame");
_Static_assert(RTD_CAN_IFNAME_MAX == IFNAMSIZ, "interface name size");

/* ------------------------------------------------------------------------- the real calls */

static int sys_socket(void *ctx, int domain, int type, int protocol)
{
    (void)ctx;
    return socket(domain, type, protocol);
}
static int sys_setsockopt(void *ctx, int fd, int level, int name, const void *val, socklen_t len)
{
    (void)ctx;
    return setsockopt(fd, level, name, val, len);
}
static int sys_ifindex(void *ctx, int fd, const char *ifname)
{
    (void)ctx;
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        return -1;
    }
    return ifr.ifr_ifindex;
}
static int sys_bind(void *ctx, int fd, const struct sockaddr *addr, socklen_t len)
{
    (void)ctx;
    return bind(fd, addr, len);
}
static int sys_sendmmsg(void *ctx, int fd, struct mmsghdr *msgs, unsigned int vlen, int flags)
{
    (void)ctx;
    return sendmmsg(fd, msgs, vlen, flags);
}
static int sys_recvmmsg(void *ctx, int fd, struct mmsghdr *msgs, unsigned int vlen, int flags)
{
    (void)ctx;
    return recvmmsg(fd, msgs, vlen, flags, NULL);
}
static int sys_close(void *ctx, int fd)
{
    (void)ctx;
    return close(fd);
}

const rtd_can_ops_t rtd_can_sys_ops = { sys_socket,   sys_setsockopt, sys_ifindex, sys_bind,
                                        sys_sendmmsg, sys_recvmmsg,   sys_close };

/* ---------------------------------------------------------------------------------- helpers */

static void bump(uint32_t *c)
{
    if (*c != UINT32_MAX) {
        (*c)++;
    }
}

rtd_err_t rtd_can_errno(const int err)
{
    switch (err) {
    case 0: return RTD_OK;
    case EAFNOSUPPORT:
    case EPROTONOSUPPORT: return RTD_E_CAN_NO_CAN;
    case ENODEV:
    case ENXIO: return RTD_E_CAN_NO_IFACE;
    case ENETDOWN: return RTD_E_CAN_DOWN;
    case ENOBUFS: return RTD_E_CAN_TX_FULL;
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
    case EAGAIN: return RTD_E_CAN_AGAIN;
    case EPERM:
    case EACCES: return RTD_E_CAN_PERM;
    case EINVAL:
    case EMSGSIZE: return RTD_E_CAN_FRAME;
    case EMFILE:
    case ENFILE:
    case ENOMEM: return RTD_E_CAN_RESOURCE;
    default: return RTD_E_CAN_IO;
    }
}

const char *rtd_can_state_str(const rtd_can_state_t s)
{
    switch (s) {
    case RTD_CAN_STATE_ACTIVE: return "error-active";
    case RTD_CAN_STATE_WARNING: return "error-warning";
    case RTD_CAN_STATE_PASSIVE: return "error-passive";
    case RTD_CAN_STATE_BUS_OFF: return "bus-off";
    case RTD_CAN_STATE_DOWN: return "interface down";
    default: return "unknown state";
    }
}

static rtd_err_t open_bus(rtd_can_t *can, rtd_can_bus_t *b, const rtd_can_bus_cfg_t *cfg)
{
    const rtd_can_ops_t *const o = can->ops;
    void *const x = can->ops_ctx;
    if (cfg->ifname == NULL || cfg->ifname[0] == '\0' || strlen(cfg->ifname) >= IFNAMSIZ) {
        return RTD_E_CAN_NO_IFACE;
    }
    if (cfg->n_rx_ids < 0 || cfg->n_rx_ids > RTD_CAN_MAX_RX_IDS) {
        return RTD_E_CAN_FILTER;
    }
    struct can_filter filter[RTD_CAN_MAX_RX_IDS];
    for (int i = 0; i < cfg->n_rx_ids; i++) {
        if (cfg->rx_ids[i] > CAN_SFF_MASK) {
            return RTD_E_CAN_FILTER;
        }
        /* The mask includes EFF and RTR: only standard data frames with this id pass. */
        filter[i].can_id = cfg->rx_ids[i];
        filter[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    memcpy(b->ifname, cfg->ifname, strlen(cfg->ifname) + 1);
    b->fd = o->socket(x, PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (b->fd < 0) {
        b->fd = -1;
        return rtd_can_errno(errno);
    }
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    const int one = 1;
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    int rc;
    if ((b->ifindex = o->ifindex(x, b->fd, cfg->ifname)) <= 0) {
        rc = -1;
        if (b->ifindex == 0) {
            errno = ENODEV;
        }
    } else if ((rc = o->setsockopt(x, b->fd, SOL_CAN_RAW, CAN_RAW_FILTER, cfg->n_rx_ids > 0 ? filter : NULL,
                                   (socklen_t)(sizeof filter[0] * (size_t)cfg->n_rx_ids))) < 0) {
    } else if ((rc = o->setsockopt(x, b->fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask)) < 0) {
    } else if ((rc = o->setsockopt(x, b->fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one)) < 0) {
    } else if ((rc = o->setsockopt(x, b->fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one)) < 0) {
    } else {
        addr.can_ifindex = b->ifindex;
        rc = o->bind(x, b->fd, (const struct sockaddr *)&addr, sizeof addr);
    }
    if (rc < 0) {
        const int e = errno;
        o->close(x, b->fd);
        b->fd = -1;
        return rtd_can_errno(e);
    }
    return RTD_OK;
}

rtd_err_t rtd_can_open(rtd_can_t *can, const rtd_can_bus_cfg_t *cfg, const int n_bus, const rtd_can_ops_t *ops,
                       void *ops_ctx)
{
    if (can == NULL) {
        return RTD_E_ARG;
    }
    memset(can, 0, sizeof *can);
    for (int i = 0; i < RTD_CAN_MAX_BUSES; i++) {
        can->bus[i].fd = -1;
    }
    can->failed_bus = -1;
    if (cfg == NULL || n_bus < 1 || n_bus > RTD_CAN_MAX_BUSES) {
        return RTD_E_ARG;
    }
    can->ops = ops != NULL ? ops : &rtd_can_sys_ops;
    can->ops_ctx = ops_ctx;
    for (int i = 0; i < n_bus; i++) {
        const rtd_err_t e = open_bus(can, &can->bus[i], &cfg[i]);
        if (e != RTD_OK) {
            can->n_bus = i;
            rtd_can_close(can);
            can->failed_bus = i;
            can->bus[i].last_err = e;
            return e;
        }
        can->n_bus = i + 1;
    }
    return RTD_OK;
}

rtd_err_t rtd_can_open_mit(rtd_can_t *can, const char *const ifnames[], const int n_bus,
                           const rtd_mit_joint_t *joints, const int n_joints, const rtd_can_ops_t *ops, void *ops_ctx)
{
    if (ifnames == NULL || n_bus < 1 || n_bus > RTD_CAN_MAX_BUSES) {
        return RTD_E_ARG;
    }
    rtd_err_t e = rtd_mit_config_check(joints, n_joints, NULL);
    if (e != RTD_OK) {
        return e;
    }
    for (int i = 0; i < n_joints; i++) {
        if (joints[i].bus >= n_bus) {
            return RTD_E_CAN_CONFIG; /* a joint on a bus that has no interface */
        }
    }
    rtd_can_bus_cfg_t cfg[RTD_CAN_MAX_BUSES];
    memset(cfg, 0, sizeof cfg);
    for (int b = 0; b < n_bus; b++) {
        cfg[b].ifname = ifnames[b];
        cfg[b].n_rx_ids = rtd_mit_reply_ids(joints, n_joints, (uint8_t)b, cfg[b].rx_ids, RTD_CAN_MAX_RX_IDS);
        if (cfg[b].n_rx_ids > RTD_CAN_MAX_RX_IDS) {
            return RTD_E_CAN_FILTER;
        }
    }
    return rtd_can_open(can, cfg, n_bus, ops, ops_ctx);
}

void rtd_can_close(rtd_can_t *can)
{
    if (can == NULL || can->ops == NULL) {
        return;
    }
    for (int i = 0; i < RTD_CAN_MAX_BUSES; i++) {
        if (can->bus[i].fd >= 0) {
            can->ops->close(can->ops_ctx, can->bus[i].fd);
            can->bus[i].fd = -1;
        }
    }
}

/* ----------------------------------------------------------------------------------- receive */

static void note_error_frame(rtd_can_bus_t *b, const struct can_frame *cf)
{
    rtd_can_bus_diag_t *const d = &b->diag;
    const canid_t cls = cf->can_id & CAN_ERR_MASK;
    const uint8_t ctrl = cf->len > 1 ? cf->data[1] : 0;
    bump(&d->rx_error_frames);
    if (cls & CAN_ERR_TX_TIMEOUT) bump(&d->rx_tx_timeout);
    if (cls & CAN_ERR_ACK) bump(&d->rx_no_ack);
    if (cls & (CAN_ERR_PROT | CAN_ERR_BUSERROR)) bump(&d->rx_prot);
    if (cls & CAN_ERR_CRTL) {
        bump(&d->rx_ctrl);
        if (ctrl & CAN_ERR_CRTL_ACTIVE) {
            b->state = RTD_CAN_STATE_ACTIVE;
        } else if (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
            b->state = RTD_CAN_STATE_PASSIVE;
        } else if ((ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) && b->state < RTD_CAN_STATE_WARNING) {
            b->state = RTD_CAN_STATE_WARNING;
        }
    }
    if (cls & CAN_ERR_RESTARTED) {
        bump(&d->rx_restarted);
        b->state = RTD_CAN_STATE_ACTIVE;
    }
    if (cls & CAN_ERR_BUSOFF) { /* last: bus-off wins over anything else in the same frame */
        bump(&d->rx_busoff);
        b->state = RTD_CAN_STATE_BUS_OFF;
    }
}

/* One received message of bus b into out: 1 a frame written, 0 a bad read (skipped). */
static int take_frame(rtd_can_bus_t *b, const int bi, struct mmsghdr *m, rtd_can_frame_t *out)
{
    if (m->msg_len != sizeof(struct can_frame) || (m->msg_hdr.msg_flags & MSG_TRUNC)) {
        bump(&b->diag.rx_bad);
        return 0;
    }
    struct can_frame cf;
    memcpy(&cf, m->msg_hdr.msg_iov[0].iov_base, sizeof cf);
    out->timestamp_ns = 0;
    for (struct cmsghdr *c = CMSG_FIRSTHDR(&m->msg_hdr); c != NULL; c = CMSG_NXTHDR(&m->msg_hdr, c)) {
        if (c->cmsg_level != SOL_SOCKET) {
            continue;
        }
        if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(struct timespec))) {
            struct timespec ts;
            memcpy(&ts, CMSG_DATA(c), sizeof ts);
            out->timestamp_ns = (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
        } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t drops;
            memcpy(&drops, CMSG_DATA(c), sizeof drops);
            b->diag.rx_kernel_drops = drops; /* the kernel's running count for this socket */
        }
    }
    out->bus = (uint8_t)bi;
    out->reserved = 0;
    out->len = cf.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : cf.len;
    memset(out->data, 0, sizeof out->data);
    memcpy(out->data, cf.data, out->len);
    if (cf.can_id & CAN_ERR_FLAG) {
        out->flags = RTD_CAN_FLAG_ERR;
        out->id = cf.can_id & CAN_ERR_MASK;
        note_error_frame(b, &cf);
    } else {
        out->flags = (uint8_t)(((cf.can_id & CAN_EFF_FLAG) ? RTD_CAN_FLAG_EFF : 0u) |
                               ((cf.can_id & CAN_RTR_FLAG) ? RTD_CAN_FLAG_RTR : 0u));
        out->id = cf.can_id & ((cf.can_id & CAN_EFF_FLAG) ? CAN_EFF_MASK : CAN_SFF_MASK);
        bump(&b->diag.rx_frames);
        if (b->state == RTD_CAN_STATE_DOWN) { /* a frame arrived: the interface is up again */
            b->state = RTD_CAN_STATE_ACTIVE;
        }
    }
    return 1;
}

/* Drain bus bi into out[0..max): frames written. Reads RTD_CAN_BATCH messages a call; a batch
 * that comes back short means the queue was empty, so draining costs no extra empty read. */
static int recv_bus(rtd_can_t *can, const int bi, rtd_can_frame_t *out, const int max)
{
    rtd_can_bus_t *const b = &can->bus[bi];
    struct mmsghdr m[RTD_CAN_BATCH];
    struct iovec iov[RTD_CAN_BATCH];
    int got = 0;
    int taken = 0; /* messages read, bad ones included: at most 2 max */
    while (got < max && taken < 2 * max) {
        int want = max - got < 2 * max - taken ? max - got : 2 * max - taken;
        want = want < RTD_CAN_BATCH ? want : RTD_CAN_BATCH;
        memset(m, 0, sizeof m[0] * (size_t)want);
        for (int k = 0; k < want; k++) {
            iov[k].iov_base = can->rx_buf[k];
            iov[k].iov_len = sizeof(struct can_frame);
            m[k].msg_hdr.msg_iov = &iov[k];
            m[k].msg_hdr.msg_iovlen = 1;
            m[k].msg_hdr.msg_control = can->cmsg_buf[k];
            m[k].msg_hdr.msg_controllen = sizeof can->cmsg_buf[k];
        }
        const int r = can->ops->recvmmsg(can->ops_ctx, b->fd, m, (unsigned int)want, MSG_DONTWAIT);
        if (r < 0) {
            const int e = errno;
            if (e == EINTR) {
                continue;
            }
            if (e != EAGAIN && e != EWOULDBLOCK) {
                b->last_err = rtd_can_errno(e);
                if (e == ENETDOWN) {
                    b->state = RTD_CAN_STATE_DOWN;
                }
                bump(&b->diag.rx_fail);
            }
            break;
        }
        for (int k = 0; k < r && k < want; k++) {
            got += take_frame(b, bi, &m[k], &out[got]);
        }
        taken += r;
        if (r < want) {
            break; /* nothing left */
        }
    }
    return got;
}

int rtd_can_recv(rtd_can_t *can, rtd_can_frame_t *out, const int max)
{
    int got = 0;
    for (int bi = 0; bi < can->n_bus && got < max; bi++) {
        if (can->bus[bi].fd >= 0) {
            got += recv_bus(can, bi, out + got, max - got);
        }
    }
    return got;
}

/* -------------------------------------------------------------------------------------- send */

static void set_status(rtd_err_t *status, const int i, const rtd_err_t e)
{
    if (status != NULL) {
        status[i] = e;
    }
}

/* A frame the kernel refused with err: its status and counters; returns the error that blocks
 * the rest of the bus in this batch (ENOBUFS, EAGAIN, ENETDOWN), else RTD_OK. */
static rtd_err_t refused(rtd_can_bus_t *b, const int err, rtd_err_t *e)
{
    *e = rtd_can_errno(err);
    b->last_err = *e;
    if (err == ENOBUFS) {
        bump(&b->diag.tx_no_buffer);
        return *e;
    }
    if (err == EAGAIN || err == EWOULDBLOCK) {
        bump(&b->diag.tx_again);
        return *e;
    }
    if (err == ENETDOWN) {
        bump(&b->diag.tx_down);
        b->state = RTD_CAN_STATE_DOWN;
        return *e;
    }
    bump(&b->diag.tx_other);
    return RTD_OK;
}

/* The k frames frames[idx[0..k)] of bus b (in can->tx_buf) out in as few sendmmsg calls as the
 * kernel allows; statuses set; returns the frames sent. *blocked: the bus's blocking error. */
static int send_run(rtd_can_t *can, rtd_can_bus_t *b, const int *idx, const int k, rtd_err_t *blocked,
                    rtd_err_t *status)
{
    struct mmsghdr m[RTD_CAN_BATCH];
    struct iovec iov[RTD_CAN_BATCH];
    memset(m, 0, sizeof m[0] * (size_t)k);
    for (int j = 0; j < k; j++) {
        iov[j].iov_base = can->tx_buf[j];
        iov[j].iov_len = sizeof(struct can_frame);
        m[j].msg_hdr.msg_iov = &iov[j];
        m[j].msg_hdr.msg_iovlen = 1;
    }
    int sent = 0;
    int done = 0;
    while (done < k && *blocked == RTD_OK) {
        const int r = can->ops->sendmmsg(can->ops_ctx, b->fd, m + done, (unsigned int)(k - done), MSG_DONTWAIT);
        if (r < 0 && errno == EINTR) {
            continue;
        }
        if (r <= 0) { /* the first frame of the rest failed (0: a kernel that sent nothing, no errno) */
            rtd_err_t e;
            *blocked = refused(b, r < 0 ? errno : EIO, &e);
            set_status(status, idx[done++], e);
            continue;
        }
        for (int j = done; j < done + r && j < k; j++) {
            if (m[j].msg_len == sizeof(struct can_frame)) {
                bump(&b->diag.tx_frames);
                if (b->state == RTD_CAN_STATE_DOWN) {
                    b->state = RTD_CAN_STATE_ACTIVE;
                }
                set_status(status, idx[j], RTD_OK);
                sent++;
            } else { /* a short write */
                bump(&b->diag.tx_other);
                b->last_err = RTD_E_CAN_IO;
                set_status(status, idx[j], RTD_E_CAN_IO);
            }
        }
        done += r;
    }
    for (; done < k; done++) { /* after ENOBUFS, EAGAIN or ENETDOWN: not attempted */
        bump(&b->diag.tx_skipped);
        set_status(status, idx[done], *blocked);
    }
    return sent;
}

int rtd_can_send(rtd_can_t *can, const rtd_can_frame_t *frames, const int n, rtd_err_t *status)
{
    int sent = 0;
    for (int i = 0; i < n; i++) { /* frames for no open bus never reach a bus's pass below */
        if (frames[i].bus >= can->n_bus || can->bus[frames[i].bus].fd < 0) {
            set_status(status, i, RTD_E_ARG);
        }
    }
    /* Bus by bus, each bus's frames in their order, RTD_CAN_BATCH a system call. A bus whose
     * send failed with ENOBUFS, EAGAIN or ENETDOWN is skipped for the rest of this batch. */
    int idx[RTD_CAN_BATCH];
    for (int bi = 0; bi < can->n_bus; bi++) {
        rtd_can_bus_t *const b = &can->bus[bi];
        if (b->fd < 0) {
            continue;
        }
        rtd_err_t blocked = RTD_OK;
        int i = 0;
        while (i < n) {
            int k = 0;
            for (; i < n && k < RTD_CAN_BATCH; i++) {
                const rtd_can_frame_t *const f = &frames[i];
                if (f->bus != bi) {
                    continue;
                }
                if (f->len > CAN_MAX_DLEN || ((f->flags & RTD_CAN_FLAG_EFF) ? f->id > CAN_EFF_MASK : f->id > CAN_SFF_MASK)) {
                    bump(&b->diag.tx_other);
                    set_status(status, i, RTD_E_CAN_FRAME);
                } else if (blocked != RTD_OK) {
                    bump(&b->diag.tx_skipped);
                    set_status(status, i, blocked);
                } else {
                    struct can_frame cf;
                    memset(&cf, 0, sizeof cf);
                    cf.can_id = f->id | ((f->flags & RTD_CAN_FLAG_EFF) ? CAN_EFF_FLAG : 0u) |
                                ((f->flags & RTD_CAN_FLAG_RTR) ? CAN_RTR_FLAG : 0u) |
                                ((f->flags & RTD_CAN_FLAG_ERR) ? CAN_ERR_FLAG : 0u);
                    cf.len = f->len;
                    memcpy(cf.data, f->data, f->len);
                    memcpy(can->tx_buf[k], &cf, sizeof cf);
                    idx[k++] = i;
                }
            }
            if (k > 0) {
                sent += send_run(can, b, idx, k, &blocked, status);
            }
        }
    }
    return sent;
}
