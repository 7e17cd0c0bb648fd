/*
 * sim/sim.h - the simulated arm and its drives as they appear on the CAN buses.
 *
 * Bus-agnostic: frames go in through rtd_sim_on_frame() and come out of rtd_sim_take(); the
 * program (sim/main.c) moves them between this and SocketCAN, and tests can drive it directly.
 * Each joint's drive is emulated as an MIT drive (sim/drive.h) behind the same joint table as
 * the controller's (rtd/mit.h): the commands it decodes carry the wire's quantisation, and its
 * replies are packed by the same codec, so both ends see exactly what a real bus would carry.
 *
 * Time: the caller passes simulated time in seconds. In lockstep mode the plant advances
 * exactly one period when every joint has received a command (a command round), and the
 * replies of that round carry the state after the step: deterministic, as fast as the
 * controller; a second frame for a joint before the round is complete closes the round early
 * (the controller has moved on), and only the joints of a round reply. In real-time mode the
 * caller advances the plant with rtd_sim_advance() on its clock, and each command is answered
 * at once with the current state.
 *
 * Faults (rtd_sim_fault_t) are injected from the command line or a script: each is active in
 * a time window and targets one joint or all of them.
 *
 * Every frame received is written to the frame log (if open) with its time and decoded values,
 * so tests assert on what reached the bus. One owner; no allocation after rtd_sim_init().
 */
#ifndef RTD_SIM_SIM_H
#define RTD_SIM_SIM_H

#include <stdint.h>
#include <stdio.h>

#include "rtd/mit.h"
#include "sim/drive.h"
#include "sim/plant.h"

typedef enum {
    RTD_SIM_FAULT_DROP = 0,   /* replies not sent (prob = fraction, 1 = all) */
    RTD_SIM_FAULT_DELAY,      /* replies sent `value` seconds late */
    RTD_SIM_FAULT_STALE,      /* the last reply repeated instead of a fresh one */
    RTD_SIM_FAULT_CORRUPT,    /* payload bytes 1..5 replaced by random bytes */
    RTD_SIM_FAULT_SHORT,      /* reply sent with `value` bytes (default 3) */
    RTD_SIM_FAULT_RTR,        /* a remote frame on the reply id instead of the reply */
    RTD_SIM_FAULT_EFF,        /* the reply sent with an extended id */
    RTD_SIM_FAULT_FLOOD,      /* `value` frames per command round on unknown ids */
    RTD_SIM_FAULT_DRIVE_ERROR, /* the drive reports error code `value` (8-byte replies) */
    RTD_SIM_FAULT_OVER_TEMP,  /* the winding heats to `value` degrees C: the drive's own trip */
    RTD_SIM_FAULT_SILENT,     /* the drive stops replying (and applying commands) */
    RTD_SIM_FAULT_RESTART,    /* drives reset (motor mode off) at t0, silent until t1 */
    RTD_SIM_FAULT_JUMP,       /* reported position offset by `value` rad (an implausible jump) */
    RTD_SIM_FAULT_BUS_OFF,    /* at from=: one bus-off error frame on bus `value` (default 0) */
    RTD_SIM_FAULT__COUNT
} rtd_sim_fault_kind_t;

typedef struct {
    rtd_sim_fault_kind_t kind;
    int joint;         /* joint index, -1 for all */
    double t0, t1;     /* active for t0 <= t < t1, s */
    double prob;       /* probability per reply, 1 by default */
    double value;      /* the kind's parameter */
    int started;       /* internal: RESTART has happened */
} rtd_sim_fault_t;

#define RTD_SIM_MAX_FAULTS 32
#define RTD_SIM_OUT_QUEUE 512

typedef struct {
    rtd_can_frame_t frame;
    double due;        /* send at or after this time, s */
} rtd_sim_out_t;

typedef struct {
    const rtd_model_t *model;
    int n;
    rtd_mit_joint_t joints[RTD_MAX_JOINTS];
    rtd_mit_diag_t diag;           /* what the drives' side rejected */
    rtd_sim_plant_t plant;
    rtd_sim_drive_t drive[RTD_MAX_JOINTS];
    int lockstep;
    int clocked;                   /* lockstep on the clock channel (rtd/linux/lockstep.h): a round ends
                                      at rtd_sim_end_round(), not when every joint was commanded */
    int brakes;                    /* joints out of motor mode are held by a brake (arms that
                                      would fall while unpowered have one) */
    int braked[RTD_MAX_JOINTS];
    double brake_q[RTD_MAX_JOINTS];
    double period;                 /* lockstep step, s */
    uint32_t round_mask;           /* joints commanded in the current round */
    double noise_q, noise_qd;      /* sensor noise, standard deviation, rad and rad/s */
    rtd_sim_fault_t faults[RTD_SIM_MAX_FAULTS];
    int n_faults;
    rtd_can_frame_t last_reply[RTD_MAX_JOINTS];
    int has_last_reply[RTD_MAX_JOINTS];
    rtd_sim_out_t out[RTD_SIM_OUT_QUEUE];
    int n_out;
    uint64_t rng;
    FILE *log;                     /* frame log, or NULL */
    FILE *trace;                   /* state trace, or NULL: one line per round (lockstep) or per
                                      period (real time): t, then q, qd, tau of every joint */
    double trace_next;             /* real time: next trace line due at this time */
    uint64_t frames_in, frames_out, rounds, queue_overflow;
} rtd_sim_t;

/* A simulator for model with the given joint table (validated by the caller with
 * rtd_mit_config_check), at rest at q0 (NULL: zero). */
void rtd_sim_init(rtd_sim_t *s, const rtd_model_t *model, const rtd_mit_joint_t *joints, const double *q0,
                  uint64_t seed);
/* Add a fault; returns 0, or -1 when the table is full or the fault is malformed. */
int rtd_sim_add_fault(rtd_sim_t *s, const rtd_sim_fault_t *f);
/*
 * Parse one fault description, the syntax of the command line's --fault and of a script line:
 *   KIND [joint=J|all] [from=T0] [to=T1] [p=PROB] [value=V]
 * KIND: drop delay stale corrupt short rtr eff flood drive-error over-temp silent restart jump
 * bus-off.
 * Returns 0, or -1 with a message naming the bad word in err (size errlen).
 */
int rtd_sim_parse_fault(const char *text, int n_joints, rtd_sim_fault_t *f, char *err, size_t errlen);
/* Read a script file of fault lines ('#' comments, blank lines); errors name file and line. */
int rtd_sim_load_script(rtd_sim_t *s, const char *path, char *err, size_t errlen);

/* A frame from the bus at time t. Logs it, decodes it as a command for one of the drives and
 * queues that drive's reply (lockstep: after the round completes). */
void rtd_sim_on_frame(rtd_sim_t *s, const rtd_can_frame_t *f, double t);
/* Clocked lockstep: the controller's period is over (every frame of it went through
 * rtd_sim_on_frame): physics up to t_end (s), then the replies of every drive commanded in the
 * round are queued, due at t_end; one trace line. A round with no command still advances. */
void rtd_sim_end_round(rtd_sim_t *s, double t_end);
/* Real-time mode: advance the plant from its time to t with the drives' torques. */
void rtd_sim_advance(rtd_sim_t *s, double t);
/* Frames due at time t, at most max, oldest first; returns how many were written. */
int rtd_sim_take(rtd_sim_t *s, double t, rtd_can_frame_t *out, int max);

/* Open the frame log (one line per frame received: time, bus, id, len, bytes, decoded values). */
int rtd_sim_open_log(rtd_sim_t *s, const char *path);
/* Close the frame log and the state trace. */
void rtd_sim_close_log(rtd_sim_t *s);
/* Open the state trace; rtd_sim_trace() writes a line (lockstep rounds write their own). */
int rtd_sim_open_trace(rtd_sim_t *s, const char *path);
void rtd_sim_trace(rtd_sim_t *s);

#endif
