/*
 * The lockstep clock channel (rtd/linux/lockstep.h): messages whole or not at all, a closed peer
 * told from an empty channel, malformed messages refused, names checked. The closed loop over
 * it is tested in tests/hil (test_hil_runs_are_the_same_under_load).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "rtd/linux/lockstep.h"
#include "rtd_test.h"

static char name[64];

/* A connected pair: *srv the simulator's end, *cli the controller's. */
static void pair(int *srv, int *cli)
{
    snprintf(name, sizeof name, "@rtd-test-lockstep-%d", (int)getpid());
    char err[256];
    const int l = rtd_ls_listen(name, err, sizeof err);
    assert_true(l >= 0);
    *cli = rtd_ls_connect(name, 1.0, err, sizeof err);
    assert_true(*cli >= 0);
    *srv = rtd_ls_accept(l, 1000);
    assert_true(*srv >= 0);
    close(l);
}

static void test_lockstep_messages_go_through_whole(void **state)
{
    (void)state;
    int s, c;
    pair(&s, &c);
    rtd_ls_msg_t m, got;
    assert_int_equal(rtd_ls_recv(s, &got), 0); /* nothing yet: not an error, not the end */
    for (uint64_t k = 0; k < 3; k++) {
        memset(&m, 0, sizeof m);
        m.kind = RTD_LS_TICK;
        m.period = k;
        m.t_ns = (int64_t)(k + 1) * 1000000;
        m.frames[0] = 3 * k;
        m.frames[1] = 3 * k + 1;
        assert_int_equal(rtd_ls_send(c, &m), 0);
    }
    for (uint64_t k = 0; k < 3; k++) { /* one message a packet, in order */
        assert_int_equal(rtd_ls_recv(s, &got), 1);
        assert_int_equal(got.kind, RTD_LS_TICK);
        assert_int_equal(got.period, k);
        assert_int_equal(got.t_ns, (int64_t)(k + 1) * 1000000);
        assert_int_equal(got.frames[1], 3 * k + 1);
    }
    assert_int_equal(rtd_ls_recv(s, &got), 0);
    close(c);
    assert_int_equal(rtd_ls_recv(s, &got), -1); /* the peer closed: the run is over */
    memset(&m, 0, sizeof m);
    m.kind = RTD_LS_TOCK;
    assert_int_equal(rtd_ls_send(s, &m), -1); /* no SIGPIPE: this test would die of it */
    assert_int_equal(errno, EPIPE);
    close(s);
}

static void test_lockstep_malformed_messages_are_refused(void **state)
{
    (void)state;
    int s, c;
    pair(&s, &c);
    rtd_ls_msg_t got;
    const char junk[5] = "junk";
    assert_int_equal(send(c, junk, sizeof junk, 0), (ssize_t)sizeof junk); /* too short */
    assert_int_equal(rtd_ls_recv(s, &got), -2);
    assert_int_equal(errno, EPROTO);
    rtd_ls_msg_t m;
    memset(&m, 0, sizeof m);
    m.kind = RTD_LS_TICK;
    assert_int_equal(send(c, &m, sizeof m, 0), (ssize_t)sizeof m); /* no magic */
    assert_int_equal(rtd_ls_recv(s, &got), -2);
    m.kind = 99;
    assert_int_equal(rtd_ls_send(c, &m), 0); /* the magic, but no such kind */
    assert_int_equal(rtd_ls_recv(s, &got), -2);
    unsigned char big[2 * sizeof m];
    memset(big, 0, sizeof big);
    assert_int_equal(send(c, big, sizeof big, 0), (ssize_t)sizeof big); /* too long */
    assert_int_equal(rtd_ls_recv(s, &got), -2);
    m.kind = RTD_LS_TOCK;
    assert_int_equal(rtd_ls_send(c, &m), 0); /* and the channel still works */
    assert_int_equal(rtd_ls_recv(s, &got), 1);
    close(c);
    close(s);
}

static void test_lockstep_names_and_absent_peers_are_reported(void **state)
{
    (void)state;
    char err[256], longname[200];
    memset(longname, 'x', sizeof longname - 1);
    longname[sizeof longname - 1] = '\0';
    assert_int_equal(rtd_ls_listen(longname, err, sizeof err), -1);
    assert_non_null(strstr(err, "the name must have"));
    assert_int_equal(rtd_ls_listen("", err, sizeof err), -1);
    /* nobody listens: connect retries for its time, then says so */
    assert_int_equal(rtd_ls_connect("@rtd-test-lockstep-nobody", 0.1, err, sizeof err), -1);
    assert_non_null(strstr(err, "no simulator listening"));
    /* nobody connects: accept says so without blocking for ever */
    snprintf(name, sizeof name, "@rtd-test-lockstep-lonely-%d", (int)getpid());
    const int l = rtd_ls_listen(name, err, sizeof err);
    assert_true(l >= 0);
    assert_int_equal(rtd_ls_accept(l, 10), -2);
    /* a second simulator on the same clock is refused, with a hint */
    assert_int_equal(rtd_ls_listen(name, err, sizeof err), -1);
    assert_non_null(strstr(err, "give each run its own --clock"));
    close(l);
    /* a path works as well as an abstract name */
    char path[64];
    snprintf(path, sizeof path, "/tmp/rtd-test-lockstep-%d.sock", (int)getpid());
    const int lp = rtd_ls_listen(path, err, sizeof err);
    assert_true(lp >= 0);
    const int c = rtd_ls_connect(path, 1.0, err, sizeof err);
    assert_true(c >= 0);
    const int s = rtd_ls_accept(lp, 1000);
    assert_true(s >= 0);
    close(c);
    close(s);
    close(lp);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lockstep_messages_go_through_whole),
        cmocka_unit_test(test_lockstep_malformed_messages_are_refused),
        cmocka_unit_test(test_lockstep_names_and_absent_peers_are_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
