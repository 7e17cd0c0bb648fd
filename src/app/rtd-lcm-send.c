/*
 * rtd-lcm-send - send one command to a running rtd-ctl over LCM (the operator's side):
 *   rtd-lcm-send [--url URL] [--n N] mode enable|reset|stop|disable
 *   rtd-lcm-send [--url URL] --n N setpoint Q1,Q2,...
 *   rtd-lcm-send [--url URL] --n N trajectory Q1,Q2,... [Q1,Q2,... ...]   (one argument per waypoint)
 *   rtd-lcm-send [--url URL] raw CHANNEL HEXBYTES                        (for tests: any bytes)
 *   rtd-lcm-send [--url URL] --n N flood state|names RATE SECONDS        (for benchmarks)
 *   rtd-lcm-send --help
 * --n N is the controller's joint count (1..16): the numbers per setpoint and per waypoint, and
 * the joints of flood's state message; mode, raw and flood names ignore it. Options come before
 * the command (a value such as -0.5,0 is never an option); anything after the command's own
 * arguments is refused.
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
#include "rtd/linux/opts.h"

static const char USAGE[] =
    "usage: rtd-lcm-send [--url URL] mode enable|reset|stop|disable\n"
    "       rtd-lcm-send [--url URL] --n N setpoint Q1,Q2,...\n"
    "       rtd-lcm-send [--url URL] --n N trajectory Q1,Q2,... [Q1,Q2,... ...]\n"
    "       rtd-lcm-send [--url URL] raw CHANNEL HEXBYTES\n"
    "       rtd-lcm-send [--url URL] --n N flood state|names RATE SECONDS\n";

/* --help: the usage above, then this. */
static const char HELP[] =
    "Sends one command to a running rtd-ctl over LCM; values are sent as given (nan and inf\n"
    "included: rtd-ctl checks them).\n"
    "  --url URL    the LCM URL (default: $LCM_DEFAULT_URL, else LCM's own,\n"
    "               " RTD_LCM_DEFAULT_URL ")\n"
    "  --n N        the controller's joint count, 1..16: the numbers per setpoint and per waypoint,\n"
    "               and the joints of flood's state message (mode, raw and flood names ignore it)\n"
    "  -h, --help   this text\n"
    "Options come before the command; after it, a value such as -0.5,0 is an argument.\n"
    "  mode M                  an rtd.mode_command_t on " RTD_LCM_CH_MODE "\n"
    "  setpoint Q1,Q2,...      an rtd.setpoint_t of N positions on " RTD_LCM_CH_SETPOINT "\n"
    "  trajectory ROW...       an rtd.trajectory_t on " RTD_LCM_CH_TRAJECTORY ", one argument of N\n"
    "                          comma-separated positions per waypoint (1..16 waypoints)\n"
    "  raw CHANNEL HEXBYTES    any bytes on any channel (for tests)\n"
    "  flood state|names RATE SECONDS  RATE messages per second for SECONDS, in bursts every\n"
    "                          millisecond: 'state', one valid rtd.joint_state_t of N joints at rest on\n"
    "                          " RTD_LCM_CH_JOINT_STATE " (a replay); 'names', 8 bytes on a new channel name\n"
    "                          each message (FLOOD_00000000, ...) (for benchmarks)\n";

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

/* flood's message into buf: for `names` 8 bytes, for `state` an rtd.joint_state_t of n joints
 * at rest. Returns its length, or -1 (told on stderr) for a kind or n that does not fit. */
static int flood_message(const int n, const char *kind, unsigned char *buf, const int size)
{
    if (!strcmp(kind, "names")) {
        memset(buf, 0xa5, 8);
        return 8;
    }
    if (strcmp(kind, "state")) {
        fprintf(stderr, "rtd-lcm-send: flood: '%s' is neither state nor names\n", kind);
        return -1;
    }
    if (n < 1 || n > RTD_LCM_MAX_JOINTS) {
        fprintf(stderr, "rtd-lcm-send: flood state needs --n N (1..16)\n");
        return -1;
    }
    rtd_joint_state_t m;
    memset(&m, 0, sizeof m);
    m.n = (int8_t)n;
    const int len = rtd_joint_state_t_encode(buf, 0, size, &m);
    if (len < 0)
        fprintf(stderr, "rtd-lcm-send: could not encode the message\n");
    return len;
}

/* LCM at url (NULL: LCM's default), or NULL after saying so. */
static lcm_t *open_lcm(const char *url)
{
    lcm_t *l = lcm_create(url);
    if (!l)
        fprintf(stderr, "rtd-lcm-send: cannot open LCM at %s\n", url ? url : "the default URL");
    return l;
}

/* The sending: from t0 to end, a burst every millisecond up to RATE messages per second so far;
 * `names`: each message on a channel of its own. Counts into *sent and *failed. */
static void flood_bursts(lcm_t *l, const int names, const unsigned char *buf, const int len, const double rate,
                         const int64_t t0, const int64_t end, uint64_t *sent_out, uint64_t *failed_out)
{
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
    *sent_out = sent;
    *failed_out = failed;
}

/* RATE messages per second for SECONDS, a burst every millisecond (the rate's share of it). */
static int flood(const char *url, const int n, const char *kind, const double rate, const double seconds)
{
    static unsigned char buf[4096];
    const int len = flood_message(n, kind, buf, (int)sizeof buf);
    if (len < 0) {
        return 2;
    }
    if (!(rate > 0 && rate <= 1e7 && seconds > 0 && seconds <= 86400)) {
        fprintf(stderr, "rtd-lcm-send: flood: RATE (0, 1e7] per second, SECONDS (0, 86400]\n");
        return 2;
    }
    lcm_t *l = open_lcm(url);
    if (!l)
        return 1;
    const int64_t t0 = mono_ns(), end = t0 + (int64_t)(seconds * 1e9);
    uint64_t sent, failed;
    flood_bursts(l, !strcmp(kind, "names"), buf, len, rate, t0, end, &sent, &failed);
    lcm_destroy(l);
    printf("rtd-lcm-send: flood %s: %llu sent, %llu failed in %.1f s\n", kind, (unsigned long long)sent,
           (unsigned long long)failed, (double)(mono_ns() - t0) * 1e-9);
    return failed ? 1 : 0;
}

/* The options, before the command. */
typedef struct {
    const char *url; /* NULL: LCM's default */
    int n;           /* --n: the controller's joint count; 0 when not given */
} options_t;

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    fputs(USAGE, stdout);
    fputs(HELP, stdout);
    return 0;
}

/* Parse the options into *o; argv[*first] is then the command ('+': the options end at it, so
 * that its arguments, -0.5,0, are never taken for options). Returns -1 to go on, else the exit
 * status (0 after --help). */
static int parse_options(int argc, char **argv, options_t *o, int *first)
{
    double n = 0;
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
        { "url", RTD_OPT_TEXT, .text = &o->url },
        { "n", RTD_OPT_INT, .num = &n, .lo = 1, .hi = RTD_LCM_MAX_JOINTS,
          .what = "is not a joint count (1..16, the controller's)" },
    };
    const int r = rtd_opts_parse("rtd-lcm-send", table, (int)(sizeof table / sizeof table[0]), argc, argv, NULL, first);
    o->n = (int)n;
    return r;
}

/* One message to publish: bytes on a channel. */
typedef struct {
    const char *channel;
    unsigned char buf[8192];
    int len; /* < 0: could not be encoded */
} message_t;

static int encode_mode(const options_t *o, char **arg, const int count, message_t *msg)
{
    (void)o, (void)count;
    static const char *const names[] = { "enable", "reset", "stop", "disable" };
    rtd_mode_command_t m = { .utime = rtd_lcm_utime() };
    for (int k = 0; k < 4; k++)
        if (!strcmp(arg[0], names[k]))
            m.mode = (int8_t)(k + 1);
    if (!m.mode) {
        fprintf(stderr, "rtd-lcm-send: mode: '%s' is not enable, reset, stop or disable\n", arg[0]);
        return 2;
    }
    msg->channel = RTD_LCM_CH_MODE;
    msg->len = rtd_mode_command_t_encode(msg->buf, 0, (int)sizeof msg->buf, &m);
    return 0;
}

/* setpoint and trajectory need the controller's joint count. */
static int need_n(const options_t *o, const char *what)
{
    if (o->n < 1 || o->n > RTD_LCM_MAX_JOINTS) {
        fprintf(stderr, "rtd-lcm-send: %s needs --n N, the controller's joint count (1..16)\n", what);
        return 2;
    }
    return 0;
}

static int encode_setpoint(const options_t *o, char **arg, const int count, message_t *msg)
{
    (void)count;
    if (need_n(o, "setpoint"))
        return 2;
    rtd_setpoint_t m;
    memset(&m, 0, sizeof m);
    m.utime = rtd_lcm_utime();
    m.n = (int8_t)o->n;
    if (parse_row(arg[0], o->n, m.q))
        return 2;
    msg->channel = RTD_LCM_CH_SETPOINT;
    msg->len = rtd_setpoint_t_encode(msg->buf, 0, (int)sizeof msg->buf, &m);
    return 0;
}

static int encode_trajectory(const options_t *o, char **arg, const int count, message_t *msg)
{
    if (need_n(o, "trajectory"))
        return 2;
    static rtd_trajectory_t m;
    m.utime = rtd_lcm_utime();
    m.n = (int8_t)o->n;
    m.n_wp = (int16_t)count;
    for (int k = 0; k < m.n_wp; k++)
        if (parse_row(arg[k], o->n, m.wp[k]))
            return 2;
    msg->channel = RTD_LCM_CH_TRAJECTORY;
    msg->len = rtd_trajectory_t_encode(msg->buf, 0, (int)sizeof msg->buf, &m);
    return 0;
}

/* raw CHANNEL HEXBYTES: two hex digits a byte (a last odd digit is ignored). */
static int encode_raw(const options_t *o, char **arg, const int count, message_t *msg)
{
    (void)o, (void)count;
    msg->channel = arg[0];
    const char *h = arg[1];
    msg->len = 0;
    while (h[0] && h[1] && msg->len < (int)sizeof msg->buf) {
        unsigned v;
        if (sscanf(h, "%2x", &v) != 1) {
            fprintf(stderr, "rtd-lcm-send: raw: '%s' is not hex\n", arg[1]);
            return 2;
        }
        msg->buf[msg->len++] = (unsigned char)v;
        h += 2;
    }
    return 0;
}

/* The commands, with the count of arguments each takes after its name. flood sends by itself
 * (encode NULL). */
static const struct command {
    const char *name;
    int min_args, max_args;
    int (*encode)(const options_t *o, char **arg, int count, message_t *msg);
} COMMANDS[] = {
    { "mode", 1, 1, encode_mode },
    { "setpoint", 1, 1, encode_setpoint },
    { "trajectory", 1, RTD_LCM_MAX_WP, encode_trajectory },
    { "raw", 2, 2, encode_raw },
    { "flood", 3, 3, NULL },
};

/* Publish one message; the exit status. */
static int publish(const char *url, const message_t *msg)
{
    if (msg->len < 0) {
        fprintf(stderr, "rtd-lcm-send: could not encode the message\n");
        return 1;
    }
    lcm_t *l = open_lcm(url);
    if (!l)
        return 1;
    const int r = lcm_publish(l, msg->channel, msg->buf, (unsigned)msg->len);
    lcm_destroy(l);
    if (r != 0) {
        fprintf(stderr, "rtd-lcm-send: lcm_publish on %s failed\n", msg->channel);
        return 1;
    }
    printf("rtd-lcm-send: %d bytes on %s\n", msg->len, msg->channel);
    return 0;
}

int main(int argc, char **argv)
{
    options_t o = { NULL, 0 };
    int i = 0;
    const int status = parse_options(argc, argv, &o, &i);
    if (status >= 0)
        return status;
    if (i >= argc) {
        fputs(USAGE, stderr);
        return 2;
    }
    const char *what = argv[i++];
    const struct command *cmd = NULL;
    for (size_t k = 0; k < sizeof COMMANDS / sizeof COMMANDS[0]; k++)
        if (!strcmp(what, COMMANDS[k].name))
            cmd = &COMMANDS[k];
    if (!cmd) {
        fprintf(stderr, "rtd-lcm-send: unknown command '%s'\n%s", what, USAGE);
        return 2;
    }
    const int count = argc - i;
    if (count < cmd->min_args) {
        fputs(USAGE, stderr);
        return 2;
    }
    if (count > cmd->max_args) {
        fprintf(stderr, "rtd-lcm-send: %s: unexpected argument '%s'\n%s", what, argv[i + cmd->max_args], USAGE);
        return 2;
    }
    if (!cmd->encode)
        return flood(o.url, o.n, argv[i], strtod(argv[i + 1], NULL), strtod(argv[i + 2], NULL));
    static message_t msg;
    const int err = cmd->encode(&o, argv + i, count, &msg);
    return err ? err : publish(o.url, &msg);
}
