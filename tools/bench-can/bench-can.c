/*
 * bench-can - what the CAN path costs on this kernel (real vcan0 and vcan1: run it through
 * tools/vcan-run, `make bench-can`). A report, never a test.
 *
 *   null     one getppid(): the price of entering the kernel at all
 *   pair     one send() of a classic frame on vcan0 and its recv() on a second socket
 *   period   one control period of the MIT exchange, 4 joints on 2 buses: the host (rtd-ctl's
 *            transport, rtd/linux/mit_transport.h) sends a command per joint, the drives (rtd/linux/can.h)
 *            read them and answer in one rtd_can_send, the host's receive drains its buses
 *
 * The period's system calls are counted through the transport's seam (every call rtd_can makes
 * goes through rtd_can_ops_t), per side and per kind; the host's side is what rtd-ctl pays.
 *
 * usage: bench-can [PERIODS [CALLS]]   (default 20000 periods; the null and pair loops run CALLS
 *        times, default 10 x PERIODS; 0 leaves them out, e.g. for a count under strace -c); a
 *        third word is a usage error. Read by the programs' shared reader (rtd/linux/opts.h).
 */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>

#include "rtd/linux/can.h"
#include "rtd/mit.h"
#include "rtd/linux/mit_transport.h"
#include "rtd/linux/opts.h"

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* ------------------------------------------------------------------ the counting seam */

typedef struct {
    long sendmmsg, recvmmsg;
} counts_t;

static counts_t *cnt(void *c)
{
    return c;
}
static int c_sendmmsg(void *c, int fd, struct mmsghdr *m, unsigned int vlen, int flags)
{
    cnt(c)->sendmmsg++;
    return rtd_can_sys_ops.sendmmsg(NULL, fd, m, vlen, flags);
}
static int c_recvmmsg(void *c, int fd, struct mmsghdr *m, unsigned int vlen, int flags)
{
    cnt(c)->recvmmsg++;
    return rtd_can_sys_ops.recvmmsg(NULL, fd, m, vlen, flags);
}

static rtd_can_ops_t counting_ops(void)
{
    rtd_can_ops_t o = rtd_can_sys_ops;
    o.sendmmsg = c_sendmmsg;
    o.recvmmsg = c_recvmmsg;
    return o;
}

static long total(const counts_t *k)
{
    return k->sendmmsg + k->recvmmsg;
}

/* ------------------------------------------------------------------------- the loops */

static void bench_null(long n)
{
    const int64_t t0 = now_ns();
    for (long i = 0; i < n; i++) (void)getppid();
    printf("null     getppid                       %8.0f ns\n", (double)(now_ns() - t0) / (double)n);
}

static int raw_socket(int ifindex)
{
    const int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    struct sockaddr_can a;
    memset(&a, 0, sizeof a);
    a.can_family = AF_CAN;
    a.can_ifindex = ifindex;
    if (s < 0 || bind(s, (struct sockaddr *)&a, sizeof a) < 0) {
        perror("bench-can: CAN_RAW socket on vcan0");
        exit(2);
    }
    return s;
}

static void bench_pair(long n)
{
    const int ifindex = (int)if_nametoindex("vcan0");
    const int tx = raw_socket(ifindex), rx = raw_socket(ifindex);
    struct can_frame f = { .can_id = 0x123, .len = 8 }, g;
    const int64_t t0 = now_ns();
    for (long i = 0; i < n; i++) {
        f.data[0] = (uint8_t)i;
        if (send(tx, &f, sizeof f, 0) != (ssize_t)sizeof f || recv(rx, &g, sizeof g, 0) != (ssize_t)sizeof g) {
            perror("bench-can: pair");
            exit(1);
        }
    }
    printf("pair     send + recv of one frame      %8.0f ns\n", (double)(now_ns() - t0) / (double)n);
    close(tx);
    close(rx);
}

#define NJ 4

static void bench_period(long periods)
{
    const rtd_mit_range_t r = RTD_MIT_RANGE_AK80_9;
    const rtd_can_ops_t ops = counting_ops();
    counts_t kh = { 0 }, kd = { 0 };
    static rtd_mit_transport_t host;
    static rtd_can_t drives;
    memset(&host, 0, sizeof host);
    const rtd_mit_joint_t j[NJ] = {
        { .can_id = 1, .reply_id = 0, .bus = 0, .reply_len = 8, .sign = 1, .range = r },
        { .can_id = 2, .reply_id = 0, .bus = 0, .reply_len = 8, .sign = 1, .range = r },
        { .can_id = 3, .reply_id = 0, .bus = 1, .reply_len = 6, .sign = 1, .range = r },
        { .can_id = 4, .reply_id = 0x10, .bus = 1, .reply_len = 6, .sign = 1, .range = r },
    };
    memcpy(host.joints, j, sizeof j);
    host.n = NJ;
    host.ifnames[0] = "vcan0";
    host.ifnames[1] = "vcan1";
    host.n_bus = 2;
    host.ops = &ops;
    host.ops_ctx = &kh;
    const rtd_transport_t tr = rtd_mit_transport(&host);
    const rtd_can_bus_cfg_t cfg[2] = { { .ifname = "vcan0", .rx_ids = { 1, 2 }, .n_rx_ids = 2 },
                                       { .ifname = "vcan1", .rx_ids = { 3, 4 }, .n_rx_ids = 2 } };
    if (tr.ops->open(tr.self) != RTD_OK || rtd_can_open(&drives, cfg, 2, &ops, &kd) != RTD_OK) {
        fprintf(stderr, "bench-can: cannot open vcan0 and vcan1\n");
        exit(2);
    }
    rtd_ctl_cmd_t cmd[NJ];
    memset(cmd, 0, sizeof cmd);
    for (int i = 0; i < NJ; i++) cmd[i].kind = RTD_CMD_SET;
    rtd_can_frame_t rep[NJ], in[64];
    for (int i = 0; i < NJ; i++) rtd_mit_pack_reply(&j[i], rtd_zero(), rtd_zero(), rtd_zero(), 30, 0, &rep[i]);
    rtd_ctl_fb_t fb[NJ];
    memset(fb, 0, sizeof fb);
    long lost = 0;
    uint32_t seq0 = 0;
    const int64_t t0 = now_ns();
    for (long p = 0; p < periods; p++) {
        lost += tr.ops->send(tr.self, cmd, NJ);
        int n = 0;
        for (int w = 0; w < 100000 && n < NJ; w++) n += rtd_can_recv(&drives, in + n, 64 - n);
        lost += NJ - n;
        lost += NJ - rtd_can_send(&drives, rep, NJ, NULL);
        rtd_bus_status_t st = { 0 };
        tr.ops->receive(tr.self, fb, NJ, &st);
    }
    const double ns = (double)(now_ns() - t0) / (double)periods;
    for (int i = 0; i < NJ; i++) seq0 += fb[i].seq;
    lost += (long)NJ * periods - (long)seq0; /* replies the host did not take */
    printf("period   4 commands + 4 replies        %8.0f ns   (%ld frames lost)\n", ns, lost);
    const double P = (double)periods;
    printf("calls per period  host: %.2f (sendmmsg %.2f, recvmmsg %.2f)\n", (double)total(&kh) / P, (double)kh.sendmmsg / P,
           (double)kh.recvmmsg / P);
    printf("                drives: %.2f (sendmmsg %.2f, recvmmsg %.2f)\n", (double)total(&kd) / P, (double)kd.sendmmsg / P,
           (double)kd.recvmmsg / P);
    tr.ops->close(tr.self);
    rtd_can_close(&drives);
}

/* ------------------------------------------------------------------ the command line */

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    printf("usage: bench-can [PERIODS [CALLS]]\n"
           "       bench-can -h | --help\n"
           "What the CAN path costs on this kernel, on real vcan0 and vcan1 (run it through tools/vcan-run:\n"
           "make bench-can; a report, never a test): ns per getppid() (null), per classic frame sent on\n"
           "vcan0 and received on a second socket (pair), and per control period of the MIT exchange, 4\n"
           "joints on 2 buses, with the system calls per period counted through the transport's seam.\n"
           "  PERIODS     control periods to time (default 20000)\n"
           "  CALLS       iterations of the null and pair loops (default 10 x PERIODS; 0 leaves them out)\n"
           "  -h, --help  this text\n"
           "Exit status: 0 done; 1 a send or receive failed; 2 a usage error, or vcan0 and vcan1 cannot\n"
           "be opened.\n");
    return 0;
}

int main(int argc, char **argv)
{
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
    };
    int first;
    const int r = rtd_opts_parse_words("bench-can", table, (int)(sizeof table / sizeof table[0]), argc, argv, NULL,
                                       NULL, &first);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    const int words = argc - first; /* PERIODS [CALLS] */
    const long periods = words > 0 ? atol(argv[first]) : 20000;
    const long calls = words > 1 ? atol(argv[first + 1]) : 10 * periods;
    if (words > 2 || periods <= 0 || calls < 0) {
        fprintf(stderr, "usage: bench-can [PERIODS [CALLS]]\n");
        return 2;
    }
    printf("bench-can: %ld periods\n", periods);
    if (calls > 0) {
        bench_null(calls);
        bench_pair(calls);
    }
    bench_period(periods);
    return 0;
}
