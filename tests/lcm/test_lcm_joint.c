/*
 * The LCM joint transport's receive path on its own socket (rtd/linux/lcm_udpm.h, rtd/linux/lcmio.h part 3)
 * and the LCM threads, with raw datagrams written byte by byte here (not with the code under
 * test) and injected on a socket inside this test's namespace:
 *  - the wire format: URLs, every prefix of a datagram, random bytes (exact-size heap copies:
 *    the sanitizers see any read past the end);
 *  - freshness: serial-number arithmetic and the restart rule (rtd_lcm_fresh_check); over the
 *    socket, a duplicate, a replay of an older state, an out-of-order pair and a utime that went
 *    back are stale, counted, and leave the loop's feedback as it was (seq does not move);
 *  - wrong channel, flood of distinct channel names (VmRSS does not move; liblcm's figure beside
 *    it), bad fingerprint, truncated datagrams, an LC03 fragment: counted and dropped;
 *  - the per-period bound: N + k datagrams queued, N read by one poll, k by the next;
 *  - nothing is allocated while receiving (glibc's heap statistics);
 *  - liblcm reads what the transport sends, byte for byte;
 *  - the monitor's and the command receiver's threads: SCHED_FIFO at the given priority,
 *    SCHED_OTHER when refused (a child without privileges), SIGINT and SIGTERM blocked in them so
 *    that a signal to the process reaches the main thread.
 */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <malloc.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "lcm_test.h"
#include "rtd/linux/lcm_transport.h"
#include "rtd/linux/lcm_udpm.h"
#include "rtd/linux/lcmio.h"
#include "rtd_test.h"

#define NJ 3

static void sleep_ms(int ms)
{
    const struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000L };
    nanosleep(&ts, NULL);
}

static long proc_status_kb(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long v = -1;
    const size_t n = strlen(key);
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, key, n) && line[n] == ':')
            v = strtol(line + n + 1, NULL, 10);
    if (f)
        fclose(f);
    return v;
}

/* ---------------------------------------------------------------- raw datagrams */
typedef struct {
    int fd;
    struct sockaddr_in to;
} inj_t;

static void inj_open(inj_t *j, int port)
{
    j->fd = socket(AF_INET, SOCK_DGRAM, 0);
    assert_true(j->fd >= 0);
    const unsigned char ttl = 0;
    const int one = 1;
    assert_int_equal(setsockopt(j->fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl), 0);
    assert_int_equal(setsockopt(j->fd, IPPROTO_IP, IP_MULTICAST_LOOP, &one, sizeof one), 0);
    memset(&j->to, 0, sizeof j->to);
    j->to.sin_family = AF_INET;
    j->to.sin_port = htons((uint16_t)port);
    assert_int_equal(inet_aton("239.255.76.67", &j->to.sin_addr), 1);
}

static void inj_raw(const inj_t *j, const void *d, size_t len)
{
    assert_int_equal(sendto(j->fd, d, len, 0, (const struct sockaddr *)&j->to, sizeof j->to), (ssize_t)len);
}

static void be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8), p[3] = (uint8_t)v;
}

/* "LC02", counter, channel, NUL, payload: LCM's small message, written here by hand. */
static size_t dgram(uint8_t *out, const char *channel, const void *payload, size_t plen)
{
    static uint32_t counter;
    be32(out, 0x4c433032u);
    be32(out + 4, counter++);
    const size_t n = strlen(channel);
    memcpy(out + 8, channel, n + 1);
    memcpy(out + 9 + n, payload, plen);
    return 9 + n + plen;
}

static void inj_msg(const inj_t *j, const char *channel, const void *payload, size_t plen)
{
    static uint8_t d[8192];
    inj_raw(j, d, dgram(d, channel, payload, plen));
}

static int enc_state(uint8_t *buf, int32_t seq, int64_t utime, double q0)
{
    rtd_joint_state_t m;
    memset(&m, 0, sizeof m);
    m.seq = seq;
    m.utime = utime;
    m.n = NJ;
    m.q[0] = q0;
    return rtd_joint_state_t_encode(buf, 0, 4096, &m);
}

static void inj_state(const inj_t *j, int32_t seq, int64_t utime, double q0)
{
    uint8_t p[4096];
    const int len = enc_state(p, seq, utime, q0);
    assert_true(len > 0);
    inj_msg(j, RTD_LCM_CH_JOINT_STATE, p, (size_t)len);
}

/* Poll (without waiting) until `want` datagrams were read in all, or 2 s passed. */
static int drain(rtd_lcm_joint_t *t, uint32_t want)
{
    int got = 0;
    for (int i = 0; i < 2000 && t->diag.rx_read < want; i++) {
        got |= rtd_lcm_joint_poll(t, 0);
        if (t->diag.rx_read < want)
            sleep_ms(1);
    }
    return got;
}

/* ---------------------------------------------------------------- the wire format */
static void test_url_parse(void **state)
{
    (void)state;
    rtd_lcm_url_t u;
    char why[200];
    assert_int_equal(rtd_lcm_url_parse("udpm://239.255.76.67:7667?ttl=0", &u, why, sizeof why), RTD_OK);
    assert_int_equal(u.port, 7667);
    assert_int_equal(u.ttl, 0);
    assert_int_equal(u.recv_buf_size, 0);
    assert_int_equal(ntohl(u.group.s_addr), 0xefff4c43u);
    assert_int_equal(rtd_lcm_url_parse("udpm://239.1.2.3:9000?ttl=1&recv_buf_size=65536", &u, why, sizeof why),
                     RTD_OK);
    assert_int_equal(u.port, 9000);
    assert_int_equal(u.ttl, 1);
    assert_int_equal(u.recv_buf_size, 65536);
    assert_int_equal(rtd_lcm_url_parse("udpm://", &u, why, sizeof why), RTD_OK);
    assert_int_equal(u.port, 7667);
    assert_int_equal(rtd_lcm_url_parse("udpm://239.1.2.3", &u, why, sizeof why), RTD_OK);
    assert_int_equal(u.port, 7667);
    assert_int_equal(rtd_lcm_url_parse("udpm://239.1.2.3:7001?", &u, why, sizeof why), RTD_OK);
    static const char *const bad[] = {
        "memq://", "file:///tmp/x.lcmlog?mode=w", "udp://239.1.2.3:7000", "udpm://10.0.0.1:7000",
        "udpm://239.1.2.3:0", "udpm://239.1.2.3:70000", "udpm://239.1.2.3:7x", "udpm://nowhere:7000",
        "udpm://239.1.2.3:7000?ttl=300", "udpm://239.1.2.3:7000?ttl=", "udpm://239.1.2.3:7000?transmit_only=1",
        "udpm://239.1.2.3:7000?recv_buf_size=-5", "udpm://239.1.2.3:7000?ttl",
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        why[0] = 0;
        if (rtd_lcm_url_parse(bad[k], &u, why, sizeof why) != RTD_E_LCM_INIT)
            fail_msg("accepted '%s'", bad[k]);
        assert_true(strlen(why) > 0);
    }
    printf("e.g. %s\n", why);
    /* NULL: the environment's URL, else LCM's default */
    setenv("LCM_DEFAULT_URL", "udpm://239.9.9.9:7123?ttl=0", 1);
    assert_int_equal(rtd_lcm_url_parse(NULL, &u, NULL, 0), RTD_OK);
    assert_int_equal(u.port, 7123);
    unsetenv("LCM_DEFAULT_URL");
    assert_int_equal(rtd_lcm_url_parse("", &u, NULL, 0), RTD_OK);
    assert_int_equal(u.port, 7667);
}

/* Every prefix of a datagram, from an exact-size heap copy. */
static void test_dgram_parse_every_prefix(void **state)
{
    (void)state;
    uint8_t full[700];
    uint8_t p[4096];
    const int plen = enc_state(p, 1, 2, 0.5);
    const size_t len = dgram(full, RTD_LCM_CH_JOINT_STATE, p, (size_t)plen);
    const size_t head = 8 + strlen(RTD_LCM_CH_JOINT_STATE) + 1;
    for (size_t n = 0; n <= len; n++) {
        uint8_t *exact = malloc(n ? n : 1);
        memcpy(exact, full, n);
        const char *ch = NULL;
        const uint8_t *pl = NULL;
        size_t pn = 0;
        const rtd_lcm_dg_kind_t k = rtd_lcm_dgram_parse(exact, n, &ch, &pl, &pn);
        if (n < head) {
            assert_int_equal(k, RTD_LCM_DG_JUNK);
        } else {
            assert_int_equal(k, RTD_LCM_DG_MSG);
            assert_string_equal(ch, RTD_LCM_CH_JOINT_STATE);
            assert_ptr_equal(pl, exact + head);
            assert_int_equal(pn, n - head);
        }
        free(exact);
    }
    /* a fragment's magic, another magic, an empty name, a name of 63 and one of 64 characters */
    uint8_t d[200];
    const char *ch;
    const uint8_t *pl;
    size_t pn;
    memset(d, 'A', sizeof d);
    be32(d, 0x4c433033u);
    assert_int_equal(rtd_lcm_dgram_parse(d, 40, &ch, &pl, &pn), RTD_LCM_DG_FRAGMENT);
    be32(d, 0x4c433031u);
    assert_int_equal(rtd_lcm_dgram_parse(d, 40, &ch, &pl, &pn), RTD_LCM_DG_JUNK);
    be32(d, 0x4c433032u);
    d[8] = 0;
    assert_int_equal(rtd_lcm_dgram_parse(d, 40, &ch, &pl, &pn), RTD_LCM_DG_JUNK);
    d[8] = 'A';
    d[8 + 63] = 0;
    assert_int_equal(rtd_lcm_dgram_parse(d, 100, &ch, &pl, &pn), RTD_LCM_DG_MSG);
    assert_int_equal(strlen(ch), 63);
    assert_int_equal(pn, 100 - 72);
    d[8 + 63] = 'A';
    d[8 + 64] = 0;
    assert_int_equal(rtd_lcm_dgram_parse(d, 100, &ch, &pl, &pn), RTD_LCM_DG_JUNK);
    /* the header writer against these bytes */
    uint8_t h[100];
    assert_int_equal(rtd_lcm_dgram_header(h, sizeof h, RTD_LCM_CH_MODE), 8 + 9);
    assert_memory_equal(h, "LC02\0\0\0\0RTD_MODE", 17);
    assert_int_equal(rtd_lcm_dgram_header(h, sizeof h, ""), -1);
    assert_int_equal(rtd_lcm_dgram_header(h, 10, RTD_LCM_CH_MODE), -1);
    char long_name[80];
    memset(long_name, 'x', 64);
    long_name[64] = 0;
    assert_int_equal(rtd_lcm_dgram_header(h, sizeof h, long_name), -1);
}

static void test_dgram_parse_random_bytes(void **state)
{
    (void)state;
    int kinds[3] = { 0, 0, 0 };
    for (int k = 0; k < 3000; k++) {
        const size_t n = (size_t)rtd_test_uniform(0, 120);
        uint8_t *d = malloc(n ? n : 1);
        for (size_t i = 0; i < n; i++)
            d[i] = (uint8_t)rtd_test_uniform(0, 255.99);
        if (n >= 4 && k % 2) /* half of them with a valid magic, so the name scan runs */
            be32(d, k % 4 == 1 ? 0x4c433032u : 0x4c433033u);
        const char *ch;
        const uint8_t *pl;
        size_t pn;
        const rtd_lcm_dg_kind_t r = rtd_lcm_dgram_parse(d, n, &ch, &pl, &pn);
        kinds[r]++;
        if (r == RTD_LCM_DG_MSG) {
            assert_true(pl > (const uint8_t *)ch && pl <= d + n);
            assert_int_equal(pn, (size_t)(d + n - pl));
        }
        free(d);
    }
    printf("random datagrams: %d messages, %d fragments, %d junk\n", kinds[0], kinds[1], kinds[2]);
    assert_true(kinds[0] > 0 && kinds[1] > 0 && kinds[2] > 0);
}

/* ---------------------------------------------------------------- freshness */
static void test_fresh_serial_arithmetic(void **state)
{
    (void)state;
    rtd_lcm_fresh_t f;
    memset(&f, 0, sizeof f);
    assert_int_equal(rtd_lcm_fresh_check(&f, 100, 5000), 1); /* the first */
    assert_int_equal(rtd_lcm_fresh_check(&f, 100, 5000), 0); /* a duplicate */
    assert_int_equal(rtd_lcm_fresh_check(&f, 99, 4999), 0);  /* a replay of an older one */
    assert_int_equal(rtd_lcm_fresh_check(&f, 101, 5001), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, 103, 5003), 1); /* one lost in between: fine */
    assert_int_equal(rtd_lcm_fresh_check(&f, 102, 5002), 0); /* the late one of the pair */
    assert_int_equal(rtd_lcm_fresh_check(&f, 104, 5002), 0); /* newer seq, utime went back */
    assert_int_equal(rtd_lcm_fresh_check(&f, 104, 5003), 1); /* the same utime is not backwards */
    /* the int32 wrap is a step forward */
    memset(&f, 0, sizeof f);
    assert_int_equal(rtd_lcm_fresh_check(&f, INT32_MAX - 1, 10), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, INT32_MAX, 11), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, INT32_MIN, 12), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, INT32_MIN + 1, 13), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, INT32_MAX, 14), 0); /* from before the wrap */
    /* 2^31 - 1 ahead is ahead; 2^31 ahead is not (it is also 2^31 behind) */
    memset(&f, 0, sizeof f);
    assert_int_equal(rtd_lcm_fresh_check(&f, 0, 10), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, INT32_MIN, 11), 0);
    assert_int_equal(rtd_lcm_fresh_check(&f, INT32_MAX, 12), 1);
    assert_int_equal(f.resyncs, 0);
}

static void test_fresh_restarted_sender(void **state)
{
    (void)state;
    rtd_lcm_fresh_t f;
    memset(&f, 0, sizeof f);
    for (int32_t s = 5000; s < 5010; s++)
        assert_int_equal(rtd_lcm_fresh_check(&f, s, 1000000 + s), 1);
    /* a replayed recording of older states, consecutive among themselves: never taken */
    for (int32_t s = 100; s < 120; s++)
        assert_int_equal(rtd_lcm_fresh_check(&f, s, 1000000 + s), 0);
    /* a restarted sender: seq from 0, its clock later than the last accepted state's */
    const int64_t t = 2000000;
    for (int k = 0; k < RTD_LCM_RESYNC - 1; k++)
        assert_int_equal(rtd_lcm_fresh_check(&f, k, t + k), 0);
    assert_int_equal(rtd_lcm_fresh_check(&f, RTD_LCM_RESYNC - 1, t + RTD_LCM_RESYNC - 1), 1);
    assert_int_equal(f.resyncs, 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, RTD_LCM_RESYNC, t + RTD_LCM_RESYNC), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, 5009, 1005009), 0); /* the old sender's: stale now */
    /* a run broken by a gap starts again */
    memset(&f, 0, sizeof f);
    assert_int_equal(rtd_lcm_fresh_check(&f, 1000, 100), 1);
    assert_int_equal(rtd_lcm_fresh_check(&f, 0, 200), 0);
    assert_int_equal(rtd_lcm_fresh_check(&f, 5, 201), 0);
    assert_int_equal(rtd_lcm_fresh_check(&f, 6, 202), 0);
    assert_int_equal(rtd_lcm_fresh_check(&f, 7, 203), 1);
    assert_int_equal(f.resyncs, 1);
}

/* ---------------------------------------------------------------- over the socket */
typedef struct {
    rtd_lcm_transport_t tr; /* the controller's side, as the loop drives it */
    rtd_ctl_fb_t fb[NJ];
    inj_t inj;
} rig_t;

static void rig_open(rig_t *r, int port)
{
    memset(r, 0, sizeof *r);
    r->tr.url = lcm_test_url(port);
    r->tr.n = NJ;
    assert_int_equal(rtd_lcm_transport_ops.open(&r->tr), RTD_OK);
    inj_open(&r->inj, port);
}

static void rig_close(rig_t *r)
{
    rtd_lcm_transport_ops.close(&r->tr);
    close(r->inj.fd);
}

/* One period's receive as the loop does it (non-blocking), after the injected datagrams (want
 * read in all) have arrived. */
static void rig_receive(rig_t *r, uint32_t want)
{
    for (int i = 0; i < 2000 && r->tr.j.diag.rx_read < want; i++) {
        rtd_bus_status_t st;
        rtd_lcm_transport_ops.receive(&r->tr, r->fb, NJ, &st);
        if (r->tr.j.diag.rx_read < want)
            sleep_ms(1);
    }
    assert_int_equal(r->tr.j.diag.rx_read, want);
}

static void test_stale_states_leave_the_feedback(void **state)
{
    (void)state;
    static rig_t r;
    rig_open(&r, 7761);
    const rtd_lcm_joint_diag_t *d = &r.tr.j.diag;
    uint32_t sent = 0;
    inj_state(&r.inj, 10, 1000, 0.10), sent++;
    rig_receive(&r, sent);
    assert_int_equal(d->rx_msgs, 1);
    assert_int_equal(r.fb[0].seq, 1);
    assert_near(rtd_to_double(r.fb[0].q), 0.10, 1e-6);
    const int64_t rx0 = r.fb[0].rx_ns;
    assert_true(rx0 > 0);
    /* a duplicate: stale, the feedback as it was (seq does not move: the step sees it missing) */
    inj_state(&r.inj, 10, 1000, 0.10), sent++;
    rig_receive(&r, sent);
    assert_int_equal(d->rx_stale, 1);
    assert_int_equal(r.fb[0].seq, 1);
    assert_true(r.fb[0].rx_ns == rx0);
    /* the arm moves on; then a replay of the old state of the arm at rest */
    inj_state(&r.inj, 11, 2000, 0.11), sent++;
    inj_state(&r.inj, 12, 3000, 0.12), sent++;
    rig_receive(&r, sent);
    assert_int_equal(r.fb[0].seq, 3);
    assert_near(rtd_to_double(r.fb[0].q), 0.12, 1e-6);
    inj_state(&r.inj, 10, 1000, 0.10), sent++;
    rig_receive(&r, sent);
    assert_int_equal(d->rx_stale, 2);
    assert_int_equal(r.fb[0].seq, 3);
    assert_near(rtd_to_double(r.fb[0].q), 0.12, 1e-6);
    /* an out-of-order pair in one period: the newer is taken, the older is stale */
    inj_state(&r.inj, 14, 5000, 0.14), sent++;
    inj_state(&r.inj, 13, 4000, 0.13), sent++;
    rig_receive(&r, sent);
    assert_int_equal(d->rx_stale, 3);
    assert_int_equal(r.fb[0].seq, 4);
    assert_near(rtd_to_double(r.fb[0].q), 0.14, 1e-6);
    /* a newer seq with a utime that went back */
    inj_state(&r.inj, 15, 4500, 0.15), sent++;
    rig_receive(&r, sent);
    assert_int_equal(d->rx_stale, 4);
    assert_int_equal(r.fb[0].seq, 4);
    assert_int_equal(d->last_err, RTD_E_LCM_STALE);
    /* and on from there */
    inj_state(&r.inj, 15, 6000, 0.15), sent++;
    rig_receive(&r, sent);
    assert_int_equal(r.fb[0].seq, 5);
    assert_int_equal(r.fb[NJ - 1].seq, 5);
    assert_int_equal(d->rx_msgs, 5);
    assert_int_equal(d->rx_bad, 0);
    assert_int_equal(d->rx_other, 0);
    assert_int_equal(d->rx_arrived, d->rx_msgs + d->rx_stale); /* lockstep counts every one that came */
    printf("figure: %u read, %u accepted, %u stale\n", d->rx_read, d->rx_msgs, d->rx_stale);
    rig_close(&r);
}

/* Wrong channel, bad fingerprint, truncated, not LCM, a fragment: each counted as what it is. */
static void test_foreign_and_broken_datagrams(void **state)
{
    (void)state;
    static rig_t r;
    rig_open(&r, 7762);
    const rtd_lcm_joint_diag_t *d = &r.tr.j.diag;
    uint8_t p[4096], raw[8192];
    uint32_t sent = 0;
    inj_state(&r.inj, 1, 100, 0.25), sent++;
    rig_receive(&r, sent);
    assert_int_equal(r.fb[0].seq, 1);
    const int plen = enc_state(p, 2, 200, 0.5);
    inj_msg(&r.inj, "RTD_JOINT_STATEX", p, (size_t)plen), sent++; /* other channels */
    inj_msg(&r.inj, "RTD_JOINT_STAT", p, (size_t)plen), sent++;
    inj_msg(&r.inj, RTD_LCM_CH_JOINT_COMMAND, p, (size_t)plen), sent++;
    rtd_joint_command_t jc;
    memset(&jc, 0, sizeof jc);
    jc.n = NJ;
    jc.seq = 3;
    jc.utime = 300;
    const int clen = rtd_joint_command_t_encode(raw, 0, 4096, &jc);
    inj_msg(&r.inj, RTD_LCM_CH_JOINT_STATE, raw, (size_t)clen), sent++; /* bad fingerprint */
    inj_msg(&r.inj, RTD_LCM_CH_JOINT_STATE, p, (size_t)plen - 1), sent++; /* truncated payload */
    inj_msg(&r.inj, RTD_LCM_CH_JOINT_STATE, p, 5), sent++;                /* shorter than a fingerprint */
    uint8_t big[RTD_LCM_DGRAM_MAX + 200]; /* longer than the receive buffer: truncated by the kernel */
    memset(big, 0, sizeof big);
    memcpy(big, p, (size_t)plen);
    inj_msg(&r.inj, RTD_LCM_CH_JOINT_STATE, big, sizeof big), sent++;
    inj_raw(&r.inj, "LC02", 4), sent++;                                    /* not LCM: cut in the header */
    memset(raw, 'A', 100);
    be32(raw, 0x4c433032u);
    inj_raw(&r.inj, raw, 100), sent++; /* no NUL within 64 bytes of the name */
    inj_raw(&r.inj, "hello, world", 12), sent++;
    /* an LC03 fragment: 20-byte header, the name, the first bytes of the payload */
    be32(raw, 0x4c433033u);
    be32(raw + 4, 7);
    be32(raw + 8, 70000);
    be32(raw + 12, 0);
    raw[16] = 0, raw[17] = 0, raw[18] = 0, raw[19] = 2;
    memcpy(raw + 20, RTD_LCM_CH_JOINT_STATE, sizeof RTD_LCM_CH_JOINT_STATE);
    memcpy(raw + 20 + sizeof RTD_LCM_CH_JOINT_STATE, p, (size_t)plen);
    inj_raw(&r.inj, raw, 20 + sizeof RTD_LCM_CH_JOINT_STATE + (size_t)plen), sent++;
    rig_receive(&r, sent);
    assert_int_equal(d->rx_other, 3);
    assert_int_equal(d->rx_bad, 4);
    assert_int_equal(d->rx_junk, 3);
    assert_int_equal(d->rx_fragment, 1);
    assert_int_equal(d->rx_msgs, 1);
    assert_int_equal(d->rx_stale, 0);
    assert_int_equal(d->rx_arrived, 1 + 4); /* on the state channel: the good one and the rejected ones */
    assert_int_equal(r.fb[0].seq, 1);
    assert_near(rtd_to_double(r.fb[0].q), 0.25, 1e-9);
    assert_int_equal(r.tr.j.state.seq, 1);
    assert_int_equal(d->rx_read, sent);
    /* what comes next is taken as usual */
    inj_state(&r.inj, 2, 200, 0.5), sent++;
    rig_receive(&r, sent);
    assert_int_equal(r.fb[0].seq, 2);
    assert_near(rtd_to_double(r.fb[0].q), 0.5, 1e-9);
    rig_close(&r);
}

/* The per-period bound: N + k queued, N read by one call, k by the next; then nothing. */
static void test_budget_per_poll(void **state)
{
    (void)state;
    static rtd_lcm_joint_t t;
    const int port = 7763, N = 5, K = 3;
    assert_int_equal(rtd_lcm_joint_open(&t, lcm_test_url(port), NJ, 0), RTD_OK);
    assert_int_equal(t.rx_budget, RTD_LCM_RX_BUDGET);
    t.rx_budget = N;
    inj_t inj;
    inj_open(&inj, port);
    for (int k = 0; k < N + K; k++)
        inj_state(&inj, k, 1000 + k, 0.01 * k);
    sleep_ms(20); /* on lo every datagram is queued before sendto returns; room for doubt */
    assert_int_equal(rtd_lcm_joint_poll(&t, 0), 1);
    assert_int_equal(t.diag.rx_read, N);
    assert_int_equal(t.diag.rx_msgs, N);
    assert_int_equal(t.diag.rx_budget_hit, 1);
    assert_int_equal(t.state.seq, N - 1);
    assert_int_equal(t.diag.rx_overwritten, N - 1); /* one poll, N states: the loop sees the newest */
    assert_int_equal(rtd_lcm_joint_poll(&t, 0), 1);
    assert_int_equal(t.diag.rx_read, N + K);
    assert_int_equal(t.state.seq, N + K - 1);
    assert_int_equal(t.diag.rx_budget_hit, 1);
    assert_int_equal(rtd_lcm_joint_poll(&t, 0), 0);
    assert_int_equal(t.diag.rx_read, N + K);
    /* a budget above one read's batch: several reads in one call, still the budget */
    t.rx_budget = RTD_LCM_RX_BATCH + 4;
    for (int k = 0; k < RTD_LCM_RX_BATCH + 10; k++)
        inj_state(&inj, 100 + k, 2000 + k, 0.0);
    sleep_ms(20);
    assert_int_equal(rtd_lcm_joint_poll(&t, 0), 1);
    assert_int_equal(t.diag.rx_read, N + K + RTD_LCM_RX_BATCH + 4);
    assert_int_equal(rtd_lcm_joint_poll(&t, 0), 1);
    assert_int_equal(t.diag.rx_read, N + K + RTD_LCM_RX_BATCH + 10);
    assert_int_equal(t.diag.rx_kernel_drops, 0);
    close(inj.fd);
    rtd_lcm_joint_close(&t);
}

/* A socket that overflows drops, and the kernel's count (SO_RXQ_OVFL) says exactly how many. */
static void test_kernel_drops_counted(void **state)
{
    (void)state;
    static rtd_lcm_joint_t t;
    const int port = 7764;
    static char url[80];
    snprintf(url, sizeof url, "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4096", port);
    assert_int_equal(rtd_lcm_joint_open(&t, url, NJ, 0), RTD_OK);
    t.rx_budget = 1000;
    inj_t inj;
    inj_open(&inj, port);
    const int sent = 200;
    for (int k = 0; k < sent; k++)
        inj_state(&inj, k, 1000 + k, 0.0);
    sleep_ms(20);
    (void)rtd_lcm_joint_poll(&t, 0);
    /* the kernel's count travels with the next datagram queued after the drops */
    inj_state(&inj, sent, 1000 + sent, 0.0);
    drain(&t, t.diag.rx_read + 1);
    printf("figure: %d states into a socket of recv_buf_size=4096: %u read, %u dropped by the kernel\n", sent + 1,
           t.diag.rx_read, t.diag.rx_kernel_drops);
    assert_true(t.diag.rx_kernel_drops > 0);
    assert_int_equal(t.diag.rx_read + t.diag.rx_kernel_drops, sent + 1);
    close(inj.fd);
    rtd_lcm_joint_close(&t);
}

static void on_any(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)rbuf;
    (void)channel;
    (*(int *)user)++;
}

static void cmdin_drain(rtd_lcm_cmdin_t *c, uint32_t want)
{
    for (int i = 0; i < 2000 && atomic_load(&c->diag.other) < want; i++)
        rtd_lcm_cmdin_handle(c, 1);
}

/* A flood of distinct channel names: counted, nothing kept; the process's memory stays. liblcm
 * on the same port for comparison (a figure, not a check: it keeps every name it sees). */
static void test_flood_of_channel_names(void **state)
{
    (void)state;
    static rtd_lcm_joint_t t;
    static rtd_lcm_cmdin_t cmdin;
    const int port = 7765, names = 60000;
    const char *url = lcm_test_url(port);
    assert_int_equal(rtd_lcm_joint_open(&t, url, NJ, 0), RTD_OK);
    t.rx_budget = 64;
    rtd_lcm_cmdin_cfg_t cc = { .url = url };
    cc.lim.n = NJ;
    for (int j = 0; j < NJ; j++)
        cc.lim.q_min[j] = -1, cc.lim.q_max[j] = 1;
    assert_int_equal(rtd_lcm_cmdin_open(&cmdin, &cc), RTD_OK);
    inj_t inj;
    inj_open(&inj, port);
    uint8_t p[4096];
    const int plen = enc_state(p, 1, 1, 0.0);
    char name[64];
    /* warm up: the first reads touch the buffers once */
    inj_msg(&inj, "WARM_UP", p, (size_t)plen);
    drain(&t, 1);
    rtd_lcm_cmdin_handle(&cmdin, 10);
    const long rss0 = proc_status_kb("VmRSS");
    uint32_t sent = 1;
    for (int k = 0; k < names; k++) {
        snprintf(name, sizeof name, "FLOOD_%08x_%s", (unsigned)k, k % 2 ? "x" : "with_a_longer_name_here");
        inj_msg(&inj, name, p, (size_t)plen), sent++;
        if (k % 32 == 31) { /* both readers keep up, so that every datagram is counted */
            drain(&t, sent - t.diag.rx_kernel_drops);
            cmdin_drain(&cmdin, sent - cmdin.sock.rx_kernel_drops);
        }
    }
    drain(&t, sent - t.diag.rx_kernel_drops);
    cmdin_drain(&cmdin, sent - cmdin.sock.rx_kernel_drops);
    const long rss1 = proc_status_kb("VmRSS");
    printf("figure: %d distinct channel names: joint transport %u other + %u kernel drops, command receiver %u "
           "other + %u kernel drops; VmRSS %ld -> %ld kB\n", names, t.diag.rx_other, t.diag.rx_kernel_drops,
           atomic_load(&cmdin.diag.other), cmdin.sock.rx_kernel_drops, rss0, rss1);
    assert_int_equal(t.diag.rx_other + t.diag.rx_kernel_drops, sent);
    assert_int_equal(atomic_load(&cmdin.diag.other) + cmdin.sock.rx_kernel_drops, sent);
    assert_int_equal(atomic_load(&cmdin.diag.received), 0);
    assert_int_equal(t.diag.rx_msgs, 0);
    assert_true(rss1 - rss0 < 256); /* nothing per name (the stack and stdio may touch a page or two) */
    /* liblcm on the same group and port (both bind it: SO_REUSEADDR), for the record */
    lcm_t *l = lcm_create(url);
    assert_non_null(l);
    int seen = 0;
    lcm_subscription_t *sub = lcm_subscribe(l, RTD_LCM_CH_JOINT_STATE, on_any, &seen);
    assert_non_null(sub);
    const long rss2 = proc_status_kb("VmRSS");
    const int lnames = names / 3;
    for (int k = 0; k < lnames; k++) {
        snprintf(name, sizeof name, "LIBLCM_%08x_%s", (unsigned)k, k % 2 ? "x" : "with_a_longer_name_here");
        inj_msg(&inj, name, p, (size_t)plen);
        if (k % 32 == 31) /* paced: liblcm's own thread reads them (and keeps each name) */
            sleep_ms(1);
    }
    /* it still reads our channel beside the transport (repeated: its socket may be full still) */
    for (int i = 0; i < 500 && !seen; i++) {
        inj_state(&inj, 2, 2, 0.0);
        lcm_handle_timeout(l, 10);
    }
    const long rss3 = proc_status_kb("VmRSS");
    printf("figure: liblcm on the same port, %d names: VmRSS %ld -> %ld kB, %.0f bytes per name (it keeps every "
           "name)\n", lnames, rss2, rss3, (double)(rss3 - rss2) * 1024.0 / lnames);
    assert_true(seen >= 1);
    lcm_unsubscribe(l, sub);
    lcm_destroy(l);
    close(inj.fd);
    rtd_lcm_cmdin_close(&cmdin);
    rtd_lcm_joint_close(&t);
}

/* Receiving and decoding allocates nothing: glibc's heap statistics do not move. */
static void test_no_allocation_while_receiving(void **state)
{
    (void)state;
    static rtd_lcm_joint_t t;
    const int port = 7766;
    assert_int_equal(rtd_lcm_joint_open(&t, lcm_test_url(port), NJ, 0), RTD_OK);
    inj_t inj;
    inj_open(&inj, port);
    uint8_t p[4096];
    static uint8_t d[1000][700];
    size_t dl[1000];
    for (int k = 0; k < 1000; k++) { /* every datagram made before the measurement */
        const int plen = enc_state(p, k, 1000 + k, 0.001 * k);
        dl[k] = dgram(d[k], k % 3 ? RTD_LCM_CH_JOINT_STATE : "SOMETHING_ELSE", p, (size_t)plen);
    }
    inj_raw(&inj, d[1], dl[1]);
    drain(&t, 1);
    const struct mallinfo2 before = mallinfo2();
    for (int k = 0; k < 1000; k++) {
        inj_raw(&inj, d[k], dl[k]);
        (void)rtd_lcm_joint_poll(&t, 0);
    }
    drain(&t, 1001);
    const struct mallinfo2 after = mallinfo2();
    assert_int_equal(t.diag.rx_read, 1001);
    assert_true(t.diag.rx_msgs > 600);
    assert_true(before.uordblks == after.uordblks);
    assert_true(before.hblkhd == after.hblkhd);
    close(inj.fd);
    rtd_lcm_joint_close(&t);
}

/* What the transport sends is LCM: liblcm's subscriber gets the same bytes on the channel. */
static void test_liblcm_reads_what_we_send(void **state)
{
    (void)state;
    static rtd_lcm_joint_t sim;
    const char *url = lcm_test_url(7767);
    assert_int_equal(rtd_lcm_joint_open(&sim, url, NJ, 1), RTD_OK);
    lcm_t *l = lcm_create(url);
    assert_non_null(l);
    static raw_sink_t sink;
    lcm_subscription_t *sub = lcm_subscribe(l, RTD_LCM_CH_JOINT_STATE, raw_sink_cb, &sink);
    assert_non_null(sub);
    rtd_joint_state_t st;
    memset(&st, 0, sizeof st);
    st.q[1] = -0.75;
    for (int k = 0; k < 3; k++)
        assert_int_equal(rtd_lcm_joint_send_state(&sim, &st), RTD_OK);
    lcm_test_wait(l, &sink.count, 3, 2000);
    assert_int_equal(sink.count, 3);
    uint8_t want[4096];
    const int len = rtd_joint_state_t_encode(want, 0, sizeof want, &st); /* st: the last one sent */
    assert_int_equal(sink.len, len);
    assert_memory_equal(sink.data, want, (size_t)len);
    assert_int_equal(st.seq, 2);
    assert_int_equal(sim.diag.tx_msgs, 3);
    lcm_unsubscribe(l, sub);
    lcm_destroy(l);
    rtd_lcm_joint_close(&sim);
}

/* ---------------------------------------------------------------- threads */
static volatile pid_t g_sig_tid;
static void on_term(int sig)
{
    (void)sig;
    g_sig_tid = (pid_t)syscall(SYS_gettid);
}

#define MAX_TASKS 64
/* The thread ids of this process. */
static int tasks(pid_t *tid)
{
    DIR *dir = opendir("/proc/self/task");
    int n = 0;
    struct dirent *e;
    while (dir && (e = readdir(dir)) && n < MAX_TASKS)
        if (e->d_name[0] != '.')
            tid[n++] = (pid_t)atoi(e->d_name);
    if (dir)
        closedir(dir);
    return n;
}

/* SigBlk of the main thread (SIGINT and SIGTERM not blocked) and of every thread not in
 * old[0..n_old) (both blocked); *threads: how many of those. */
static int new_threads_block_int_term(const pid_t *old, int n_old, int *threads)
{
    pid_t now[MAX_TASKS];
    const int n = tasks(now);
    const pid_t main_tid = getpid();
    const unsigned long want = (1ul << (SIGINT - 1)) | (1ul << (SIGTERM - 1));
    int ok = 1;
    *threads = 0;
    for (int i = 0; i < n; i++) {
        const pid_t tid = now[i];
        int known = 0;
        for (int k = 0; k < n_old; k++)
            known |= old[k] == tid;
        if (known && tid != main_tid)
            continue;
        char path[64], line[256];
        snprintf(path, sizeof path, "/proc/self/task/%d/status", tid);
        FILE *f = fopen(path, "r");
        while (f && fgets(line, sizeof line, f)) {
            if (strncmp(line, "SigBlk:", 7))
                continue;
            const unsigned long blk = strtoul(line + 7, NULL, 16);
            if (tid == main_tid) {
                ok = ok && (blk & want) == 0;
            } else {
                ok = ok && (blk & want) == want;
                (*threads)++;
            }
        }
        if (f)
            fclose(f);
    }
    return ok;
}

static void open_both(rtd_lcm_mon_t *m, rtd_lcm_cmdin_t *c, int mon_prio, int cmd_prio)
{
    rtd_lcm_mon_cfg_t mc = { .url = lcm_test_url(7768), .priority = mon_prio };
    assert_int_equal(rtd_lcm_mon_open(m, &mc), RTD_OK);
    rtd_lcm_cmdin_cfg_t cc = { .url = lcm_test_url(7768), .priority = cmd_prio };
    cc.lim.n = NJ;
    assert_int_equal(rtd_lcm_cmdin_open(c, &cc), RTD_OK);
    assert_int_equal(rtd_lcm_mon_start(m), RTD_OK);
    assert_int_equal(rtd_lcm_cmdin_start(c), RTD_OK);
}

static void test_threads_explicit_sched_and_signals(void **state)
{
    (void)state;
    static rtd_lcm_mon_t m;
    static rtd_lcm_cmdin_t c;
    /* the creator runs SCHED_FIFO 30 here, as the loop would: nothing of it is inherited */
    struct sched_param me = { .sched_priority = 30 };
    const int fifo_ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &me) == 0;
    pid_t before[MAX_TASKS];
    const int n_before = tasks(before);
    open_both(&m, &c, 12, 11);
    int policy;
    struct sched_param sp;
    if (fifo_ok) {
        assert_int_equal(m.sched_priority, 12);
        assert_int_equal(c.sched_priority, 11);
        assert_int_equal(pthread_getschedparam(m.thread, &policy, &sp), 0);
        assert_int_equal(policy, SCHED_FIFO);
        assert_int_equal(sp.sched_priority, 12);
        assert_int_equal(pthread_getschedparam(c.thread, &policy, &sp), 0);
        assert_int_equal(policy, SCHED_FIFO);
        assert_int_equal(sp.sched_priority, 11);
    } else {
        printf("SCHED_FIFO not available here: only the fallback is checked\n");
    }
    int threads;
    assert_true(new_threads_block_int_term(before, n_before, &threads));
    assert_int_equal(threads, 2); /* the monitor and the receiver; liblcm started none */
    /* a signal to the process reaches the main thread */
    struct sigaction sa, old;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_term;
    sigaction(SIGTERM, &sa, &old);
    for (int k = 0; k < 20; k++) {
        g_sig_tid = 0;
        kill(getpid(), SIGTERM);
        for (int w = 0; w < 100 && !g_sig_tid; w++)
            sleep_ms(1);
        assert_int_equal(g_sig_tid, getpid());
    }
    sigaction(SIGTERM, &old, NULL);
    rtd_lcm_cmdin_close(&c);
    rtd_lcm_mon_close(&m);
    me.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &me);
    /* priority 0: SCHED_OTHER, not the creator's policy */
    if (fifo_ok) {
        me.sched_priority = 30;
        assert_int_equal(pthread_setschedparam(pthread_self(), SCHED_FIFO, &me), 0);
    }
    open_both(&m, &c, 0, 0);
    assert_int_equal(pthread_getschedparam(m.thread, &policy, &sp), 0);
    assert_int_equal(policy, SCHED_OTHER);
    assert_int_equal(pthread_getschedparam(c.thread, &policy, &sp), 0);
    assert_int_equal(policy, SCHED_OTHER);
    assert_int_equal(m.sched_priority, 0);
    assert_int_equal(m.sched_errno, 0);
    rtd_lcm_cmdin_close(&c);
    rtd_lcm_mon_close(&m);
    me.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &me);
}

/* Refused (a process without CAP_SYS_NICE and with RLIMIT_RTPRIO 0): SCHED_OTHER, and why. */
static void test_threads_fall_back_when_refused(void **state)
{
    (void)state;
    fflush(stdout);
    const pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        static rtd_lcm_mon_t m;
        static rtd_lcm_cmdin_t c;
        const struct rlimit none = { 0, 0 };
        const struct sched_param other = { .sched_priority = 0 };
        if (pthread_setschedparam(pthread_self(), SCHED_OTHER, &other) || setrlimit(RLIMIT_RTPRIO, &none) ||
            (getuid() == 0 && setuid(65534)))
            _exit(3);
        rtd_lcm_mon_cfg_t mc = { .url = lcm_test_url(7769), .priority = 12 };
        rtd_lcm_cmdin_cfg_t cc = { .url = lcm_test_url(7769), .priority = 11 };
        cc.lim.n = NJ;
        if (rtd_lcm_mon_open(&m, &mc) || rtd_lcm_cmdin_open(&c, &cc) || rtd_lcm_mon_start(&m) ||
            rtd_lcm_cmdin_start(&c))
            _exit(4);
        int policy;
        struct sched_param sp;
        const int ok = m.sched_priority == 0 && m.sched_errno == EPERM && c.sched_priority == 0 &&
                       c.sched_errno == EPERM && pthread_getschedparam(m.thread, &policy, &sp) == 0 &&
                       policy == SCHED_OTHER;
        rtd_lcm_cmdin_close(&c);
        rtd_lcm_mon_close(&m);
        _exit(ok ? 0 : 5);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_url_parse),
        cmocka_unit_test(test_dgram_parse_every_prefix),
        cmocka_unit_test(test_dgram_parse_random_bytes),
        cmocka_unit_test(test_fresh_serial_arithmetic),
        cmocka_unit_test(test_fresh_restarted_sender),
        cmocka_unit_test(test_stale_states_leave_the_feedback),
        cmocka_unit_test(test_foreign_and_broken_datagrams),
        cmocka_unit_test(test_budget_per_poll),
        cmocka_unit_test(test_kernel_drops_counted),
        cmocka_unit_test(test_flood_of_channel_names),
        cmocka_unit_test(test_no_allocation_while_receiving),
        cmocka_unit_test(test_liblcm_reads_what_we_send),
        cmocka_unit_test(test_threads_explicit_sched_and_signals),
        cmocka_unit_test(test_threads_fall_back_when_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
