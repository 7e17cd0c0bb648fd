/*
 * rtd-lcm-send - send one command to a running rtd-ctl over LCM (the operator's side):
 *   rtd-lcm-send [--url URL] [--n N] mode enable|reset|stop|disable
 *   rtd-lcm-send [--url URL] --n N setpoint Q1,Q2,...
 *   rtd-lcm-send [--url URL] --n N trajectory Q1,Q2,... [Q1,Q2,... ...]   (one argument per waypoint)
 *   rtd-lcm-send [--url URL] raw CHANNEL HEXBYTES                        (for tests: any bytes)
 *   rtd-lcm-send [--url URL] --n N flood state|names RATE SECONDS        (for benchmarks)
 * Values are sent as given (nan and inf included: rtd-ctl is the one that checks them).
 * flood sends RATE messages per second for SECONDS, in bursts every millisecond: `state`, a
 * valid rtd.joint_state_t of N joints at rest on RTD_JOINT_STATE, always the same one (seq 0,
 * utime 0: a replay); `names`, 8 bytes on a new channel name every message (FLOOD_00000000, ...).
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rtd/linux/lcmio.h"

static const char USAGE[] =
    "usage: rtd-lcm-send [--url URL] mode enable|reset|stop|disable\n"
    "       rtd-lcm-send [--url URL] --n N setpoint Q1,Q2,...\n"
    "       rtd-lcm-send [--url URL] --n N trajectory Q1,Q2,... [Q1,Q2,... ...]\n"
    "       rtd-lcm-send [--url URL] raw CHANNEL HEXBYTES\n"
    "       rtd-lcm-send [--url URL] --n N flood state|names RATE SECONDS\n";

static int parse_row(const char *text, int n, double *q)
{
    const char *p = text;
    for (int j = 0; j < n; j++) {
        char *end;
        errno = 0;
        q[j] = strtod(p, &end);
        if (end == p || (j + 1 < n && *end != ',') || (j + 1 == n && *end)) {
            fprintf(stderr, "rtd-lcm-send: '%s': need %d comma-separated numbers\n", text, n);
            return -1;
        }
        p = end + 1;
    }
    return 0;
}

static int64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* RATE messages per second for SECONDS, a burst every millisecond (the rate's share of it). */
static int flood(const char *url, const int n, const char *kind, const double rate, const double seconds)
{
    static unsigned char buf[4096];
    int len = 0;
    const int names = !strcmp(kind, "names");
    if (names) {
        len = 8;
        memset(buf, 0xa5, (size_t)len);
    } else if (!strcmp(kind, "state")) {
        if (n < 1 || n > RTD_LCM_MAX_JOINTS) {
            fprintf(stderr, "rtd-lcm-send: flood state needs --n N (1..16)\n");
            return 2;
        }
        rtd_joint_state_t m;
        memset(&m, 0, sizeof m);
        m.n = (int8_t)n;
        len = rtd_joint_state_t_encode(buf, 0, (int)sizeof buf, &m);
    } else {
        fprintf(stderr, "rtd-lcm-send: flood: '%s' is neither state nor names\n", kind);
        return 2;
    }
    if (!(rate > 0 && rate <= 1e7 && seconds > 0 && seconds <= 86400)) {
        fprintf(stderr, "rtd-lcm-send: flood: RATE (0, 1e7] per second, SECONDS (0, 86400]\n");
        return 2;
    }
    lcm_t *l = lcm_create(url);
    if (!l) {
        fprintf(stderr, "rtd-lcm-send: cannot open LCM at %s\n", url ? url : "the default URL");
        return 1;
    }
    const int64_t t0 = mono_ns(), end = t0 + (int64_t)(seconds * 1e9);
    uint64_t sent = 0, failed = 0;
    char channel[32];
    for (int64_t tick = t0; tick < end; tick += 1000000) {
        const struct timespec ts = { (time_t)(tick / 1000000000), (long)(tick % 1000000000) };
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
        const uint64_t due = (uint64_t)((double)(tick - t0 + 1000000) * 1e-9 * rate);
        for (; sent + failed < due; ) {
            if (names)
                snprintf(channel, sizeof channel, "FLOOD_%08llx", (unsigned long long)(sent + failed));
            if (lcm_publish(l, names ? channel : RTD_LCM_CH_JOINT_STATE, buf, (unsigned)len) == 0)
                sent++;
            else
                failed++;
        }
    }
    lcm_destroy(l);
    printf("rtd-lcm-send: flood %s: %llu sent, %llu failed in %.1f s\n", kind, (unsigned long long)sent,
           (unsigned long long)failed, (double)(mono_ns() - t0) * 1e-9);
    return failed ? 1 : 0;
}

int main(int argc, char **argv)
{
    const char *url = NULL;
    int n = 0, i = 1;
    for (; i < argc && argv[i][0] == '-'; i++) {
        if (!strcmp(argv[i], "--url") && i + 1 < argc) {
            url = argv[++i];
        } else if (!strcmp(argv[i], "--n") && i + 1 < argc) {
            n = atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(USAGE, stdout);
            return 0;
        } else {
            fprintf(stderr, "rtd-lcm-send: unknown option '%s'\n%s", argv[i], USAGE);
            return 2;
        }
    }
    if (i >= argc) {
        fputs(USAGE, stderr);
        return 2;
    }
    const char *what = argv[i++];
    if (!strcmp(what, "flood") && i + 3 == argc)
        return flood(url, n, argv[i], strtod(argv[i + 1], NULL), strtod(argv[i + 2], NULL));
    static unsigned char buf[8192];
    int len = -1;
    const char *channel = NULL;
    if (!strcmp(what, "mode") && i + 1 == argc) {
        static const char *const names[] = { "enable", "reset", "stop", "disable" };
        rtd_mode_command_t m = { .utime = rtd_lcm_utime() };
        for (int k = 0; k < 4; k++)
            if (!strcmp(argv[i], names[k]))
                m.mode = (int8_t)(k + 1);
        if (!m.mode) {
            fprintf(stderr, "rtd-lcm-send: mode: '%s' is not enable, reset, stop or disable\n", argv[i]);
            return 2;
        }
        channel = RTD_LCM_CH_MODE;
        len = rtd_mode_command_t_encode(buf, 0, (int)sizeof buf, &m);
    } else if ((!strcmp(what, "setpoint") && i + 1 == argc) ||
               (!strcmp(what, "trajectory") && i < argc && argc - i <= RTD_LCM_MAX_WP)) {
        if (n < 1 || n > RTD_LCM_MAX_JOINTS) {
            fprintf(stderr, "rtd-lcm-send: %s needs --n N, the controller's joint count (1..16)\n", what);
            return 2;
        }
        if (!strcmp(what, "setpoint")) {
            rtd_setpoint_t m;
            memset(&m, 0, sizeof m);
            m.utime = rtd_lcm_utime();
            m.n = (int8_t)n;
            if (parse_row(argv[i], n, m.q))
                return 2;
            channel = RTD_LCM_CH_SETPOINT;
            len = rtd_setpoint_t_encode(buf, 0, (int)sizeof buf, &m);
        } else {
            static rtd_trajectory_t m;
            m.utime = rtd_lcm_utime();
            m.n = (int8_t)n;
            m.n_wp = (int16_t)(argc - i);
            for (int k = 0; k < m.n_wp; k++)
                if (parse_row(argv[i + k], n, m.wp[k]))
                    return 2;
            channel = RTD_LCM_CH_TRAJECTORY;
            len = rtd_trajectory_t_encode(buf, 0, (int)sizeof buf, &m);
        }
    } else if (!strcmp(what, "raw") && i + 2 == argc) {
        channel = argv[i];
        const char *h = argv[i + 1];
        len = 0;
        while (h[0] && h[1] && len < (int)sizeof buf) {
            unsigned v;
            if (sscanf(h, "%2x", &v) != 1) {
                fprintf(stderr, "rtd-lcm-send: raw: '%s' is not hex\n", argv[i + 1]);
                return 2;
            }
            buf[len++] = (unsigned char)v;
            h += 2;
        }
    } else {
        fputs(USAGE, stderr);
        return 2;
    }
    if (len < 0) {
        fprintf(stderr, "rtd-lcm-send: could not encode the message\n");
        return 1;
    }
    lcm_t *l = lcm_create(url);
    if (!l) {
        fprintf(stderr, "rtd-lcm-send: cannot open LCM at %s\n", url ? url : "the default URL");
        return 1;
    }
    const int r = lcm_publish(l, channel, buf, (unsigned)len);
    lcm_destroy(l);
    if (r != 0) {
        fprintf(stderr, "rtd-lcm-send: lcm_publish on %s failed\n", channel);
        return 1;
    }
    printf("rtd-lcm-send: %d bytes on %s\n", len, channel);
    return 0;
}
