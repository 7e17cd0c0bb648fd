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
    char frames_path[600], trace_path[600], rec_path[600]; /* the run's files (copies in outdir) */
    char *ctl_text;       /* what rtd-ctl printed (its plan and report) */
    int sim_status;
    char dir[512];        /* where this run's files are */
} hil_run_t;

/* Both programs run in lockstep on a clock channel of the run's own (rtd/linux/lockstep.h): a
 * period ends when the simulator has applied the controller's frames and the controller has its
 * replies, never after a wall-clock delay. Every event of a scenario (a signal, a kill, a
 * command from outside, a bus going down) is an rtd-sim --at event in simulated time, run while
 * the controller waits: it lands in the same period in every run, on any machine. */
#define HIL_MAX_AT 8
/* rtd-sim --at events for the common cases; $RTD_HIL_CTL_PIDFILE holds rtd-ctl's pid */
#define HIL_TERM_AT(t) #t " kill -TERM $(cat \"$RTD_HIL_CTL_PIDFILE\")"
#define HIL_KILL_AT(t) #t " kill -KILL $(cat \"$RTD_HIL_CTL_PIDFILE\")"

typedef struct {
    const char *name;        /* files: $RTD_VCAN_OUT/hil-NAME.* */
    const char *config;      /* the configuration text, written to a file for both programs */
    const char *const *sim_args; /* extra rtd-sim arguments, NULL-terminated (may be NULL) */
    const char *const *ctl_args; /* extra rtd-ctl arguments */
    double duration_s;       /* rtd-ctl --duration (simulated time) */
    const char *at[HIL_MAX_AT]; /* rtd-sim --at 'T [lcm=N] CMD' events, NULL-terminated; CMD sees
                                $RTD_HIL_DIR (the run's folder) and $RTD_HIL_CTL_PIDFILE */
    double coast_s;          /* rtd-sim --coast: simulated time after the controller is gone */
    const char *shell_undo;  /* run after the scenario, whatever happened */
    int fault_injection;     /* run rtd-ctl-fi, the build with --inject, in place of rtd-ctl */
    int busy;                /* > 0: this many busy processes compete with the run (a loaded host) */
} hil_spec_t;

/* Run one scenario; returns 0, or -1 with a message (failures to start are test failures). */
int hil_run(const hil_spec_t *spec, int n_joints, hil_run_t *run);
void hil_free(hil_run_t *run);

#endif
