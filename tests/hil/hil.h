/*
 * Closed-loop tests over vcan: run rtd-sim and rtd-ctl as separate processes on real SocketCAN
 * buses (vcan0, vcan1: tools/vcan-run brings them up, in a namespace or a VM), then judge the
 * run from what reached the bus, the simulator's frame log, and from the plant's state trace;
 * never from what the controller says it did (except its recording of q_des, the reference).
 */
#ifndef RTD_HIL_H
#define RTD_HIL_H

#include <stdint.h>

#define HIL_MAX_J 8

typedef struct {          /* one frame the simulator received, or a fault it applied */
    double t;
    int bus, id, len;
    int kind;             /* 'c' command, 'e' enter, 'x' exit, 'z' zero, 'r' rejected;
                             'f' a fault applied to a reply of the joint (see fault) */
    int joint;            /* joint index for commands and faults, -1 otherwise */
    char fault[12];       /* 'f': drop, stale, corrupt, short, rtr, eff, delay, jump, silent */
    double q, qd, kp, kd, tau;
} hil_frame_t;

typedef struct {          /* one line of the state trace */
    double t;
    double q[HIL_MAX_J], qd[HIL_MAX_J], tau[HIL_MAX_J];
    unsigned motor_on;
} hil_state_t;

typedef struct {          /* one period of the controller's recording */
    double t;
    int state;
    double q[HIL_MAX_J], q_des[HIL_MAX_J], tau[HIL_MAX_J];
} hil_rec_t;

typedef struct {
    int n;                /* joints */
    hil_frame_t *frames;
    int n_frames;
    hil_state_t *states;
    int n_states;
    hil_rec_t *rec;
    int n_rec;
    int ctl_status;       /* exit status of rtd-ctl, or -signal */
    char *ctl_text;       /* what rtd-ctl printed (its plan and report) */
    int sim_status;
    char dir[512];        /* where this run's files are */
} hil_run_t;

typedef struct {
    const char *name;        /* files: $RTD_VCAN_OUT/hil-NAME.* */
    const char *config;      /* the configuration text, written to a file for both programs */
    const char *const *sim_args; /* extra rtd-sim arguments, NULL-terminated (may be NULL) */
    const char *const *ctl_args; /* extra rtd-ctl arguments */
    double duration_s;       /* rtd-ctl --duration */
    int realtime;            /* rtd-sim on the wall clock instead of lockstep (rtd-ctl stays in
                                lockstep: it sends as soon as every reply is in) */
    double kill_ctl_after_s; /* > 0: SIGKILL rtd-ctl after this long, let the sim run on */
    double sim_after_kill_s; /* how long the sim runs after the kill */
    const char *shell_cmd;   /* a command run this long after the controller starts (NULL: none);
                                $RTD_HIL_DIR names the folder of the run's files */
    double shell_after_s;
    const char *shell_undo;  /* run after the scenario, whatever happened */
    double busoff_after_s;   /* > 0: an error frame "bus-off" on vcan0 this long after the start */
    double term_after_s;     /* > 0: SIGTERM to rtd-ctl this long after those actions (it then
                                stops, disables and reports as at the end of its duration) */
    int fault_injection;     /* run rtd-ctl-fi, the build with --inject, in place of rtd-ctl */
} hil_spec_t;

/* Run one scenario; returns 0, or -1 with a message (failures to start are test failures). */
int hil_run(const hil_spec_t *spec, int n_joints, hil_run_t *run);
void hil_free(hil_run_t *run);

#endif
