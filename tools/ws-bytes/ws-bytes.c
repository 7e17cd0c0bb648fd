/*
 * ws-bytes - the workspace bytes of models of n links in the build's scalar (a report for
 * `make stack`): rtd_ws_bytes(n) and sizeof(RTD_WS_STORAGE(n)), which must agree, and the
 * contexts whose per-joint arrays hold RTD_MAX_JOINTS (rtd/joints.h).
 */
#include <stdio.h>
#include <stdlib.h>

#include "rtd/ctl.h"
#include "rtd/dynamics.h"

#define ROW(N)                                                                                     \
    do {                                                                                           \
        const size_t b = rtd_ws_bytes(N), s = sizeof(RTD_WS_STORAGE(N));                           \
        printf("  n = %-4d %8zu bytes%s\n", N, b, b == s ? "" : "  (differs from sizeof!)");       \
        bad |= b != s;                                                                             \
    } while (0)

int main(int argc, char **argv)
{
    int bad = 0;
    printf("workspace: rtd_ws_bytes(n) = sizeof(RTD_WS_STORAGE(n)), scalar %s (%zu-byte real), n (53 + n) reals\n",
           RTD_SCALAR_NAME, sizeof(rtd_real_t));
    ROW(6);
    ROW(7);
    ROW(29);
    ROW(64);
    for (int a = 1; a < argc; a++) {
        const int n = atoi(argv[a]);
        printf("  n = %-4d %8zu bytes\n", n, rtd_ws_bytes(n));
    }
    printf("per-joint contexts (RTD_MAX_JOINTS = %d): rtd_ctl_t %zu bytes (its workspace %zu, 2 trajectories %zu)\n",
           RTD_MAX_JOINTS, sizeof(rtd_ctl_t), sizeof(RTD_WS_STORAGE(RTD_MAX_JOINTS)), 2 * sizeof(rtd_traj_t));
    return bad;
}
