/*
 * The SocketCAN transport and the MIT codec on real vcan sockets: needs vcan0 and vcan1 up
 * (tools/vcan-run provides them: a network namespace where the kernel has vcan, otherwise a
 * QEMU guest). Faults the virtual bus cannot produce (ENOBUFS) go through the seam; the rest is
 * the kernel's own behaviour (ENETDOWN from an interface set down, error frames, filters).
 *
 * Leaves in $RTD_VCAN_OUT (default build/vcan): candump.log, a `candump -L` log of a real run,
 * and expected.jsonl, what the project's codec made of every frame in it, for the DBC check
 * (tools/check-dbc-log).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <malloc.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include "rtd/linux/can.h"
#include "rtd/mit.h"
#include "rtd_test.h"

#define NJ 4
static const char *const IFACES[2] = { "vcan0", "vcan1" };
static const char *const MODEL_NAME[NJ] = { "AK80_9", "AK10_9", "AK80_64", "AK80_9" };

static void make_joints(rtd_mit_joint_t j[NJ])
{
    const rtd_mit_range_t a = RTD_MIT_RANGE_AK80_9, b = RTD_MIT_RANGE_AK10_9, c = RTD_MIT_RANGE_AK80_64;
    memset(j, 0, sizeof(rtd_mit_joint_t) * NJ);
    j[0] = (rtd_mit_joint_t){ .can_id = 1, .reply_id = 0, .bus = 0, .reply_len = 8, .sign = 1, .range = a };
    j[1] = (rtd_mit_joint_t){ .can_id = 2, .reply_id = 0, .bus = 0, .reply_len = 8, .sign = 1, .range = b };
    j[2] = (rtd_mit_joint_t){ .can_id = 3, .reply_id = 0, .bus = 1, .reply_len = 6, .sign = 1, .range = c };
    j[3] = (rtd_mit_joint_t){ .can_id = 4, .reply_id = 0x10, .bus = 1, .reply_len = 6, .sign = 1, .range = a };
}

/* The drive side: receives the commands of its drives on each bus. */
static rtd_err_t open_drives(rtd_can_t *can, const rtd_can_ops_t *ops, void *ctx)
{
    rtd_can_bus_cfg_t cfg[2] = { { .ifname = "vcan0", .rx_ids = { 1, 2 }, .n_rx_ids = 2 },
                                 { .ifname = "vcan1", .rx_ids = { 3, 4 }, .n_rx_ids = 2 } };
    return rtd_can_open(can, cfg, 2, ops, ctx);
}

/* The host (the controller's sockets for the joints j, filtered to their replies) and a peer on
 * both buses: the drives (filtered to their commands) or, unfiltered, any other node. */
static void open_pair(rtd_mit_joint_t *j, rtd_can_t *host, rtd_can_t *peer, const int drives)
{
    make_joints(j);
    assert_int_equal(rtd_can_open_mit(host, IFACES, 2, j, NJ, NULL, NULL), RTD_OK);
    if (drives) {
        assert_int_equal(open_drives(peer, NULL, NULL), RTD_OK);
    } else {
        rtd_can_bus_cfg_t cfg[2] = { { .ifname = "vcan0" }, { .ifname = "vcan1" } };
        assert_int_equal(rtd_can_open(peer, cfg, 2, NULL, NULL), RTD_OK);
    }
}

static void close_pair(rtd_can_t *host, rtd_can_t *peer)
{
    rtd_can_close(host);
    rtd_can_close(peer);
}

static int64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static void sleep_ms(int ms)
{
    const struct timespec t = { ms / 1000, (long)(ms % 1000) * 1000000L };
    nanosleep(&t, NULL);
}

/* Poll until `want` frames arrived or 5 s passed; returns how many arrived. */
static int recv_n(rtd_can_t *can, rtd_can_frame_t *out, int want, int max)
{
    int got = 0;
    for (int i = 0; i < 5000 && got < want; i++) {
        got += rtd_can_recv(can, out + got, max - got);
        if (got < want) sleep_ms(1);
    }
    return got;
}

static uint32_t rnd_u(uint32_t n)
{
    const uint32_t u = (uint32_t)rtd_test_uniform(0.0, (double)n);
    return u >= n ? n - 1 : u;
}

static void iface(const char *name, const char *updown)
{
    char cmd[96];
    snprintf(cmd, sizeof cmd, "ip link set %s %s", name, updown);
    assert_int_equal(system(cmd), 0);
}

/* ------------------------------------------------------------------------------------ tests */

static void test_vcan_commands_and_replies_through_two_sockets(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    rtd_can_t host, drives;
    open_pair(j, &host, &drives, 1);
    for (int round = 0; round < 50; round++) {
        rtd_can_frame_t cmd[NJ], got[16];
        rtd_mit_cmd_t want[NJ];
        for (int i = 0; i < NJ; i++) {
            const rtd_mit_range_t *r = &j[i].range;
            want[i] = (rtd_mit_cmd_t){ rtd_test_uniform(-12, 12), rtd_test_uniform(-7, 7), rtd_test_uniform(0, 500),
                                       rtd_test_uniform(0, 5), rtd_test_uniform(rtd_to_double(r->t_min), rtd_to_double(r->t_max)) };
            rtd_mit_pack_cmd(&j[i], &want[i], &cmd[i], NULL);
        }
        const int64_t t0 = now_ns();
        rtd_err_t st[NJ];
        assert_int_equal(rtd_can_send(&host, cmd, NJ, st), NJ);
        for (int i = 0; i < NJ; i++) assert_int_equal(st[i], RTD_OK);
        assert_int_equal(recv_n(&drives, got, NJ, 16), NJ);
        const int64_t t1 = now_ns();
        int seen = 0;
        for (int k = 0; k < NJ; k++) {
            rtd_mit_cmd_t c;
            const int ji = rtd_mit_decode_cmd(j, NJ, &got[k], &c, NULL, NULL, NULL);
            assert_true(ji >= 0);
            seen |= 1 << ji;
            assert_int_equal(got[k].bus, j[ji].bus);
            assert_memory_equal(got[k].data, cmd[ji].data, 8);
            assert_true(got[k].timestamp_ns >= t0 - 1000000 && got[k].timestamp_ns <= t1 + 1000000);
            assert_near(rtd_to_double(c.q), rtd_to_double(want[ji].q), 25.0 / 65535);
            /* the drives answer */
            rtd_can_frame_t rep;
            rtd_mit_pack_reply(&j[ji], c.q, c.qd, c.tau, (int16_t)(30 + ji), 0, &rep);
            assert_int_equal(rtd_can_send(&drives, &rep, 1, NULL), 1);
        }
        assert_int_equal(seen, 0xF);
        assert_int_equal(recv_n(&host, got, NJ, 16), NJ);
        seen = 0;
        rtd_mit_diag_t d = { 0 };
        for (int k = 0; k < NJ; k++) {
            rtd_mit_reply_t r;
            const int ji = rtd_mit_decode_reply(j, NJ, &got[k], &r, &d);
            assert_true(ji >= 0);
            seen |= 1 << ji;
            assert_near(rtd_to_double(r.q), rtd_to_double(want[ji].q), 2 * 25.0 / 65535);
            assert_int_equal(r.temp_c, j[ji].reply_len == 8 ? 30 + ji : 0);
        }
        assert_int_equal(seen, 0xF);
        assert_int_equal(d.rx_ok, NJ);
    }
    /* Neither side hears its own frames, nor the other side's frames for ids it does not own. */
    rtd_can_frame_t extra[4];
    assert_int_equal(rtd_can_recv(&host, extra, 4), 0);
    assert_int_equal(rtd_can_recv(&drives, extra, 4), 0);
    assert_int_equal(host.bus[0].diag.tx_frames, 100);
    assert_int_equal(host.bus[1].diag.rx_frames, 100);
    close_pair(&host, &drives);
}

static void test_vcan_filters_drop_foreign_ids(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    rtd_can_t host, other;
    open_pair(j, &host, &other, 0);
    /* On vcan0 the host owns id 0 only; on vcan1 ids 0 and 0x10. */
    rtd_can_frame_t f[10];
    memset(f, 0, sizeof f);
    const uint32_t ids[8] = { 0x001, 0x010, 0x003, 0x7FF, 0x000, 0x000, 0x100, 0x000 };
    const uint8_t flags[8] = { 0, 0, 0, 0, RTD_CAN_FLAG_EFF, RTD_CAN_FLAG_RTR, 0, RTD_CAN_FLAG_EFF };
    for (int i = 0; i < 8; i++) {
        f[i].bus = 0;
        f[i].id = ids[i];
        f[i].flags = flags[i];
        f[i].len = flags[i] & RTD_CAN_FLAG_RTR ? 0 : 6;
        f[i].data[0] = 1;
    }
    f[7].id = 0x10; /* extended id 0x10 on vcan1: not the standard 0x10 the host owns */
    f[7].bus = 1;
    /* then the one owned frame per bus, last: frames from one socket arrive in order, so once
     * it is here anything foreign sent before it would have been too */
    f[8] = (rtd_can_frame_t){ .id = 0x000, .len = 6, .bus = 0, .data = { 1 } };
    f[9] = (rtd_can_frame_t){ .id = 0x010, .len = 6, .bus = 1, .data = { 4 } };
    assert_int_equal(rtd_can_send(&other, f, 10, NULL), 10);
    rtd_can_frame_t got[16];
    const int n = recv_n(&host, got, 2, 16);
    sleep_ms(20);
    const int late = rtd_can_recv(&host, got + n, 16 - n);
    assert_int_equal(n + late, 2);
    assert_int_equal(got[0].bus, 0);
    assert_int_equal(got[0].id, 0);
    assert_int_equal(got[0].flags, 0);
    assert_int_equal(got[1].bus, 1);
    assert_int_equal(got[1].id, 0x10);
    close_pair(&host, &other);
}

/* vcan has no controller to report errors, but the kernel delivers a frame sent with
 * CAN_ERR_FLAG to the sockets subscribed to its classes, as a real controller's would be. */
static void test_vcan_error_frames_are_reported(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    rtd_can_t host, other;
    open_pair(j, &host, &other, 0);
    rtd_can_frame_t e[4];
    memset(e, 0, sizeof e);
    for (int i = 0; i < 4; i++) {
        e[i].flags = RTD_CAN_FLAG_ERR;
        e[i].len = CAN_ERR_DLC;
        e[i].bus = 1;
    }
    e[0].id = CAN_ERR_CRTL;
    e[0].data[1] = CAN_ERR_CRTL_TX_WARNING;
    e[1].id = CAN_ERR_CRTL;
    e[1].data[1] = CAN_ERR_CRTL_TX_PASSIVE;
    e[2].id = CAN_ERR_BUSOFF;
    e[3].id = CAN_ERR_RESTARTED;
    const rtd_can_state_t want[4] = { RTD_CAN_STATE_WARNING, RTD_CAN_STATE_PASSIVE, RTD_CAN_STATE_BUS_OFF,
                                      RTD_CAN_STATE_ACTIVE };
    rtd_mit_diag_t d = { 0 };
    for (int i = 0; i < 4; i++) {
        rtd_err_t st;
        assert_int_equal(rtd_can_send(&other, &e[i], 1, &st), 1);
        rtd_can_frame_t got[4];
        assert_int_equal(recv_n(&host, got, 1, 4), 1);
        assert_int_equal(got[0].flags, RTD_CAN_FLAG_ERR);
        assert_int_equal(got[0].id, e[i].id);
        assert_int_equal(got[0].bus, 1);
        assert_int_equal(host.bus[1].state, want[i]);
        rtd_mit_reply_t r;
        assert_int_equal(rtd_mit_decode_reply(j, NJ, &got[0], &r, &d), RTD_MIT_REJECT_ERROR_FRAME);
    }
    assert_int_equal(host.bus[1].diag.rx_error_frames, 4);
    assert_int_equal(host.bus[1].diag.rx_busoff, 1);
    assert_int_equal(host.bus[1].diag.rx_ctrl, 2);
    assert_int_equal(host.bus[1].diag.rx_restarted, 1);
    assert_int_equal(host.bus[0].diag.rx_error_frames, 0);
    assert_int_equal(d.rx_error_frame, 4);
    close_pair(&host, &other);
}

/* ENOBUFS cannot happen on vcan (no queue limit): injected through the seam around real calls.
 * Frame fail_at (counted over all calls) fails as the kernel's sendmmsg fails one: the frames
 * before it in the same call go out, and the call after reports the error. */
typedef struct {
    int frames_tried, fail_at, err;
} inject_t;
static int inject_sendmmsg(void *c, int fd, struct mmsghdr *m, unsigned int vlen, int flags)
{
    inject_t *x = c;
    if (x->fail_at >= x->frames_tried && x->fail_at < x->frames_tried + (int)vlen) {
        if (x->fail_at == x->frames_tried) {
            x->frames_tried++;
            errno = x->err;
            return -1;
        }
        vlen = (unsigned int)(x->fail_at - x->frames_tried);
    }
    const int r = rtd_can_sys_ops.sendmmsg(NULL, fd, m, vlen, flags);
    x->frames_tried += r > 0 ? r : 0;
    return r;
}

static void test_vcan_injected_enobufs_drops_and_recovers(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    rtd_can_ops_t ops = rtd_can_sys_ops;
    ops.sendmmsg = inject_sendmmsg;
    inject_t x = { 0, 0, ENOBUFS };
    rtd_can_t host, drives;
    assert_int_equal(rtd_can_open_mit(&host, IFACES, 2, j, NJ, &ops, &x), RTD_OK);
    assert_int_equal(open_drives(&drives, NULL, NULL), RTD_OK);
    rtd_can_frame_t cmd[NJ], got[16];
    for (int i = 0; i < NJ; i++) rtd_mit_pack_special(&j[i], RTD_MIT_ENTER_MOTOR_MODE, &cmd[i]);
    rtd_err_t st[NJ];
    /* the first frame (bus 0) meets a full queue: it and bus 0's next are dropped; bus 1 goes */
    assert_int_equal(rtd_can_send(&host, cmd, NJ, st), 2);
    assert_int_equal(st[0], RTD_E_CAN_TX_FULL);
    assert_int_equal(st[1], RTD_E_CAN_TX_FULL);
    assert_int_equal(st[2], RTD_OK);
    assert_int_equal(st[3], RTD_OK);
    assert_int_equal(x.frames_tried, 3);
    assert_int_equal(host.bus[0].diag.tx_no_buffer, 1);
    assert_int_equal(host.bus[0].diag.tx_skipped, 1);
    assert_int_equal(host.bus[0].last_err, RTD_E_CAN_TX_FULL);
    assert_int_equal(recv_n(&drives, got, 2, 16), 2);
    for (int k = 0; k < 2; k++) assert_int_equal(got[k].bus, 1);
    /* the next period all go out */
    assert_int_equal(rtd_can_send(&host, cmd, NJ, st), NJ);
    assert_int_equal(recv_n(&drives, got, NJ, 16), NJ);
    sleep_ms(10);
    assert_int_equal(rtd_can_recv(&drives, got, 16), 0);
    close_pair(&host, &drives);
}

/* The batches on the kernel's own sockets: 40 frames of one bus go out in 3 sendmmsg calls
 * (16 + 16 + 8) and, once they have all arrived, come in by 3 recvmmsg calls on that bus (the
 * last one short: no empty read) and 1 on the idle bus, in order, each with its timestamp. */
typedef struct {
    int sendmmsg, recvmmsg;
} calls_t;
static int count_sendmmsg(void *c, int fd, struct mmsghdr *m, unsigned int vlen, int flags)
{
    ((calls_t *)c)->sendmmsg++;
    return rtd_can_sys_ops.sendmmsg(NULL, fd, m, vlen, flags);
}
static int count_recvmmsg(void *c, int fd, struct mmsghdr *m, unsigned int vlen, int flags)
{
    ((calls_t *)c)->recvmmsg++;
    return rtd_can_sys_ops.recvmmsg(NULL, fd, m, vlen, flags);
}

static void test_vcan_batches_cut_system_calls(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    rtd_can_ops_t ops = rtd_can_sys_ops;
    ops.sendmmsg = count_sendmmsg;
    ops.recvmmsg = count_recvmmsg;
    calls_t ch = { 0 }, cd = { 0 };
    rtd_can_t host, drives;
    assert_int_equal(rtd_can_open_mit(&host, IFACES, 2, j, NJ, &ops, &ch), RTD_OK);
    assert_int_equal(open_drives(&drives, &ops, &cd), RTD_OK);
    enum { N = 40 };
    rtd_can_frame_t f[N], got[64];
    memset(f, 0, sizeof f);
    for (int i = 0; i < N; i++) f[i] = (rtd_can_frame_t){ .id = 1u + (uint32_t)(i % 2), .len = 8, .bus = 0, .data = { (uint8_t)i } };
    rtd_err_t st[N];
    assert_int_equal(rtd_can_send(&host, f, N, st), N);
    assert_int_equal(ch.sendmmsg, 3);
    assert_int_equal(host.bus[0].diag.tx_frames, N);
    sleep_ms(20);
    assert_int_equal(rtd_can_recv(&drives, got, 64), N);
    assert_int_equal(cd.recvmmsg, 4);
    for (int i = 0; i < N; i++) {
        assert_int_equal(got[i].bus, 0);
        assert_int_equal(got[i].id, f[i].id);
        assert_int_equal(got[i].data[0], i);
        assert_true(got[i].timestamp_ns > 0);
        if (i > 0) assert_true(got[i].timestamp_ns >= got[i - 1].timestamp_ns);
    }
    assert_int_equal(drives.bus[0].diag.rx_frames, N);
    assert_int_equal(drives.bus[0].diag.rx_kernel_drops, 0);
    close_pair(&host, &drives);
}

/* ENETDOWN for real: the interface is set down under the open sockets. */
static void test_vcan_interface_down_gives_enetdown_path(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    rtd_can_t host, drives;
    open_pair(j, &host, &drives, 1);
    rtd_can_frame_t cmd[NJ], got[16];
    const rtd_mit_cmd_t zero = { 0 };
    for (int i = 0; i < NJ; i++) rtd_mit_pack_cmd(&j[i], &zero, &cmd[i], NULL);
    iface("vcan1", "down");
    rtd_err_t st[NJ];
    const int sent = rtd_can_send(&host, cmd, NJ, st);
    rtd_can_frame_t drained[16];
    const int on_down = rtd_can_recv(&host, drained, 16); /* the kernel reports ENETDOWN on read too */
    iface("vcan1", "up");
    assert_int_equal(sent, 2);
    assert_int_equal(st[0], RTD_OK);
    assert_int_equal(st[1], RTD_OK);
    assert_int_equal(st[2], RTD_E_CAN_DOWN);
    assert_int_equal(st[3], RTD_E_CAN_DOWN);
    assert_int_equal(host.bus[1].diag.tx_down, 1);
    assert_int_equal(host.bus[1].diag.tx_skipped, 1);
    assert_int_equal(on_down, 0);
    assert_int_equal(host.bus[1].state, RTD_CAN_STATE_DOWN);
    assert_int_equal(host.bus[1].last_err, RTD_E_CAN_DOWN);
    assert_int_equal(host.bus[0].state, RTD_CAN_STATE_ACTIVE);
    printf("read on the downed bus: rx_fail %u\n", host.bus[1].diag.rx_fail);
    assert_int_equal(recv_n(&drives, got, 2, 16), 2);
    (void)rtd_can_recv(&drives, got, 16); /* the drive side's own ENETDOWN report */
    /* up again: the next batch goes out and the state recovers */
    assert_int_equal(rtd_can_send(&host, cmd, NJ, st), NJ);
    assert_int_equal(host.bus[1].state, RTD_CAN_STATE_ACTIVE);
    assert_int_equal(recv_n(&drives, got, NJ, 16), NJ);
    close_pair(&host, &drives);
}

/* The kernel's own count of frames dropped for a full receive queue (SO_RXQ_OVFL): flood the
 * host's socket without reading, drain it, and the next frame carries the count of the lost. */
static void test_vcan_kernel_drops_are_counted(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    rtd_can_t host, drives;
    open_pair(j, &host, &drives, 1);
    rtd_can_frame_t rep, got[64];
    rtd_mit_pack_reply(&j[0], rtd_zero(), rtd_zero(), rtd_zero(), 25, 0, &rep);
    int sent = 0;
    for (int batch = 0; batch < 40; batch++) { /* paced, so that nothing is lost before the socket */
        for (int k = 0; k < 50; k++) sent += rtd_can_send(&drives, &rep, 1, NULL);
        sleep_ms(1);
    }
    int drained = 0, n;
    while ((n = rtd_can_recv(&host, got, 64)) > 0) drained += n;
    assert_true(drained < sent); /* the queue overflowed */
    assert_int_equal(rtd_can_send(&drives, &rep, 1, NULL), 1);
    assert_int_equal(recv_n(&host, got, 1, 64), 1);
    printf("flood: %d sent, %d queued, kernel dropped %u\n", sent, drained, host.bus[0].diag.rx_kernel_drops);
    assert_int_equal(host.bus[0].diag.rx_kernel_drops, (unsigned)(sent - drained));
    close_pair(&host, &drives);
}

static void test_vcan_open_errors(void **state)
{
    (void)state;
    rtd_can_t can;
    rtd_can_bus_cfg_t cfg[2] = { { .ifname = "vcan0" }, { .ifname = "vcan9" } };
    assert_int_equal(rtd_can_open(&can, cfg, 2, NULL, NULL), RTD_E_CAN_NO_IFACE);
    assert_int_equal(can.failed_bus, 1);
    assert_int_equal(can.bus[0].fd, -1); /* the first bus was closed again */
    printf("vcan9: %s\n", rtd_linux_err_str(can.bus[1].last_err));
}

/* Nothing is allocated while the loop runs: glibc's heap statistics do not move. */
static void test_vcan_no_allocation_in_the_loop(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    rtd_can_t host, drives;
    open_pair(j, &host, &drives, 1);
    rtd_can_frame_t cmd[NJ], got[16];
    const rtd_mit_cmd_t zero = { 0 };
    for (int i = 0; i < NJ; i++) rtd_mit_pack_cmd(&j[i], &zero, &cmd[i], NULL);
    const struct mallinfo2 before = mallinfo2();
    int total = 0;
    for (int period = 0; period < 500; period++) {
        total += rtd_can_send(&host, cmd, NJ, NULL);
        int n = 0;
        for (int w = 0; w < 1000 && n < NJ; w++) n += rtd_can_recv(&drives, got + n, 16 - n);
        total -= n;
    }
    const struct mallinfo2 after = mallinfo2();
    assert_int_equal(total, 0);
    assert_true(before.uordblks == after.uordblks);
    assert_true(before.hblkhd == after.hblkhd);
    close_pair(&host, &drives);
}

/* ------------------------------------------------------------- a logged run, for the DBC check */

static void out_path(char *buf, size_t size, const char *name)
{
    const char *dir = getenv("RTD_VCAN_OUT");
    snprintf(buf, size, "%s/%s", dir && *dir ? dir : "build/vcan", name);
}

static int log_has(const char *path, const char *needle)
{
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char line[256];
    int found = 0;
    while (!found && fgets(line, sizeof line, f)) found = strstr(line, needle) != NULL;
    fclose(f);
    return found;
}

/* Send a marker on both buses until candump has logged it on both (or 20 s). */
static int sync_marker(rtd_can_t *can, const char *log, uint32_t id)
{
    char n0[32], n1[32];
    snprintf(n0, sizeof n0, "vcan0 %03X#", id);
    snprintf(n1, sizeof n1, "vcan1 %03X#", id);
    for (int i = 0; i < 400; i++) {
        rtd_can_frame_t m[2] = { { .id = id, .len = 1, .bus = 0 }, { .id = id, .len = 1, .bus = 1 } };
        if (rtd_can_send(can, m, 2, NULL) != 2) return -1;
        sleep_ms(50);
        if (log_has(log, n0) && log_has(log, n1)) return 0;
    }
    return -1;
}

static void hex(char *s, const rtd_can_frame_t *f)
{
    for (int i = 0; i < f->len; i++) sprintf(s + 2 * i, "%02X", f->data[i]);
    s[2 * f->len] = 0;
}

static void test_vcan_candump_log_of_a_run(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    char log[512], exp[512];
    out_path(log, sizeof log, "candump.log");
    out_path(exp, sizeof exp, "expected.jsonl");
    unlink(log);
    const pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        const int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd < 0 || dup2(fd, 1) < 0) _exit(126);
        execlp("stdbuf", "stdbuf", "-oL", "candump", "-L", "vcan0", "vcan1", (char *)NULL);
        _exit(127);
    }
    rtd_can_t host, drives;
    assert_int_equal(rtd_can_open_mit(&host, IFACES, 2, j, NJ, NULL, NULL), RTD_OK);
    assert_int_equal(open_drives(&drives, NULL, NULL), RTD_OK);
    if (sync_marker(&host, log, 0x7FE) != 0) {
        kill(pid, SIGTERM);
        fail_msg("candump did not start logging (is can-utils installed?)");
    }
    FILE *e = fopen(exp, "w");
    assert_non_null(e);
    fprintf(e, "{\"markers\": [2045, 2046], \"joints\": [");
    for (int i = 0; i < NJ; i++) {
        fprintf(e, "%s{\"iface\": \"%s\", \"can_id\": %u, \"reply_id\": %u, \"reply_len\": %u, \"model\": \"%s\"}",
                i ? ", " : "", IFACES[j[i].bus], j[i].can_id, j[i].reply_id, j[i].reply_len, MODEL_NAME[i]);
    }
    fprintf(e, "]}\n");
    int frames = 0;
    for (int round = 0; round < 60; round++) {
        for (int i = 0; i < NJ; i++) {
            const rtd_mit_range_t *r = &j[i].range;
            /* inputs: mostly inside the ranges, sometimes beyond them (clamped) */
            const double over = round % 7 == 3 ? 1.5 : 1.0;
            const rtd_mit_cmd_t c = { rtd_test_uniform(-12.5, 12.5) * over,
                                      rtd_test_uniform(rtd_to_double(r->v_min), rtd_to_double(r->v_max)) * over,
                                      rtd_test_uniform(0, 500) * over, rtd_test_uniform(0, 5) * over,
                                      rtd_test_uniform(rtd_to_double(r->t_min), rtd_to_double(r->t_max)) * over };
            rtd_can_frame_t f, g;
            rtd_mit_pack_cmd(&j[i], &c, &f, NULL);
            assert_int_equal(rtd_can_send(&host, &f, 1, NULL), 1);
            assert_int_equal(recv_n(&drives, &g, 1, 1), 1);
            rtd_mit_cmd_t d;
            const int ji = rtd_mit_decode_cmd(j, NJ, &g, &d, NULL, NULL, NULL);
            if (ji == RTD_MIT_REJECT_SPECIAL) continue;
            assert_int_equal(ji, i);
            char h[17];
            hex(h, &g);
            fprintf(e,
                    "{\"kind\": \"cmd\", \"iface\": \"%s\", \"id\": %u, \"data\": \"%s\", "
                    "\"input\": {\"p_des\": %.17g, \"v_des\": %.17g, \"kp\": %.17g, \"kd\": %.17g, \"t_ff\": %.17g}, "
                    "\"decoded\": {\"p_des\": %.17g, \"v_des\": %.17g, \"kp\": %.17g, \"kd\": %.17g, \"t_ff\": %.17g}}\n",
                    IFACES[g.bus], g.id, h, rtd_to_double(c.q), rtd_to_double(c.qd), rtd_to_double(c.kp),
                    rtd_to_double(c.kd), rtd_to_double(c.tau), rtd_to_double(d.q), rtd_to_double(d.qd),
                    rtd_to_double(d.kp), rtd_to_double(d.kd), rtd_to_double(d.tau));
            frames++;
            /* the drive's reply: position beyond the range now and then (it wraps) */
            const double q = rtd_to_double(d.q) + (round % 5 == 0 ? 20.0 : 0.0);
            rtd_mit_pack_reply(&j[i], rtd_from_double(q), d.qd, d.tau, (int16_t)rnd_u(120),
                               (uint8_t)(round % 11 == 0 ? 1 + rnd_u(6) : 0), &f);
            assert_int_equal(rtd_can_send(&drives, &f, 1, NULL), 1);
            assert_int_equal(recv_n(&host, &g, 1, 1), 1);
            rtd_mit_reply_t rep;
            assert_int_equal(rtd_mit_decode_reply(j, NJ, &g, &rep, NULL), i);
            hex(h, &g);
            fprintf(e,
                    "{\"kind\": \"reply\", \"iface\": \"%s\", \"id\": %u, \"data\": \"%s\", "
                    "\"decoded\": {\"drive_id\": %u, \"p\": %.17g, \"v\": %.17g, \"t\": %.17g",
                    IFACES[g.bus], g.id, h, j[i].can_id & 0xFFu, rtd_to_double(rep.q), rtd_to_double(rep.qd),
                    rtd_to_double(rep.tau));
            if (rep.has_status) fprintf(e, ", \"temperature_degc\": %d, \"error_code\": %u", rep.temp_c, rep.error_code);
            fprintf(e, "}}\n");
            frames++;
        }
    }
    fclose(e);
    const int synced = sync_marker(&host, log, 0x7FD);
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    assert_int_equal(synced, 0);
    printf("logged %d protocol frames to %s\n", frames, log);
    assert_true(frames >= 2 * 60 * NJ - 4);
    close_pair(&host, &drives);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vcan_commands_and_replies_through_two_sockets),
        cmocka_unit_test(test_vcan_filters_drop_foreign_ids),
        cmocka_unit_test(test_vcan_error_frames_are_reported),
        cmocka_unit_test(test_vcan_injected_enobufs_drops_and_recovers),
        cmocka_unit_test(test_vcan_batches_cut_system_calls),
        cmocka_unit_test(test_vcan_interface_down_gives_enetdown_path),
        cmocka_unit_test(test_vcan_kernel_drops_are_counted),
        cmocka_unit_test(test_vcan_open_errors),
        cmocka_unit_test(test_vcan_no_allocation_in_the_loop),
        cmocka_unit_test(test_vcan_candump_log_of_a_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
