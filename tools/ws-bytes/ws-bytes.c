/*
 * ws-bytes - the workspace bytes of models of n links in the build's scalar (a report for
 * `make stack`): rtd_ws_bytes(n) and sizeof(RTD_WS_STORAGE(n)), which must agree, and the
 * contexts whose per-joint arrays hold RTD_MAX_JOINTS (rtd/joints.h).
 */
#include <stdio.h>
#include <stdlib.h>

#include "rtd/ctl.h"
#include "rtd/dynamics.h"
#include "rtd/linux/opts.h"

#define ROW(N)                                                                                     \
    do {                                                                                           \
        const size_t b = rtd_ws_bytes(N), s = sizeof(RTD_WS_STORAGE(N));                           \
        printf("  n = %-4d %8zu bytes%s\n", N, b, b == s ? "" : "  (differs from sizeof!)");       \
        bad |= b != s;                                                                             \
    } while (0)

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    printf("usage: ws-bytes [N...]\n"
           "       ws-bytes -h | --help\n"
           "The workspace bytes of models of n links in this build's scalar (%s), a report of make\n"
           "stack: rtd_ws_bytes(n) and sizeof(RTD_WS_STORAGE(n)), which must agree, for n = 6, 7, 29\n"
           "and 64, and the contexts whose per-joint arrays hold RTD_MAX_JOINTS.\n"
           "  N           also rtd_ws_bytes(N) for these numbers of links\n"
           "  -h, --help  this text\n"
           "Exit status: 0 done; 1 rtd_ws_bytes and sizeof differ; 2 a usage error.\n",
           RTD_SCALAR_NAME);
    return 0;
}

int main(int argc, char **argv)
{
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
    };
    int first; /* the words N... are argv[first..] */
    const int r = rtd_opts_parse_words("ws-bytes", table, (int)(sizeof table / sizeof table[0]), argc, argv, NULL, NULL,
                                       &first);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    int bad = 0;
    printf("workspace: rtd_ws_bytes(n) = sizeof(RTD_WS_STORAGE(n)), scalar %s (%zu-byte real), n (53 + n) reals\n",
           RTD_SCALAR_NAME, sizeof(rtd_real_t));
    ROW(6);
    ROW(7);
    ROW(29);
    ROW(64);
    for (int a = first; a < argc; a++) {
        const int n = atoi(argv[a]);
        printf("  n = %-4d %8zu bytes\n", n, rtd_ws_bytes(n));
    }
    printf("per-joint contexts (RTD_MAX_JOINTS = %d): rtd_ctl_t %zu bytes (its workspace %zu, 2 trajectories %zu)\n",
           RTD_MAX_JOINTS, sizeof(rtd_ctl_t), sizeof(RTD_WS_STORAGE(RTD_MAX_JOINTS)), 2 * sizeof(rtd_traj_t));
    return bad;
}
