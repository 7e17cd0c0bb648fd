/*
 * sim/lcm/sim_lcm.h - the simulated arm behind the LCM joint transport (no CAN bus).
 *
 * The same plant (sim/plant.h) and emulated drives (sim/drive.h) as rtd-sim on CAN, driven
 * directly with the decoded joint_command_t (no wire quantisation: LCM carries doubles).
 * Without a clock: each command message is applied to the drives, then the plant advances
 * exactly one period with the drives' torques, and the state after the step is the reply, so
 * the controller's loop sets the pace. With the lockstep clock (rtd-sim-lcm --lockstep,
 * rtd/linux/lockstep.h): per TICK the newest command of the period is applied and the plant advanced
 * to the tick's time, then the state is the reply.
 * Faults: `silent_from` .. `silent_to` (simulated s): commands are logged but not answered
 * (and not applied: the drives' watchdog runs on), as fault rows 2-3 and 23 need.
 * Every command received is written to the log (if open), so tests assert on what reached the
 * simulator, not on what the controller says it sent.
 * One owner; no allocation.
 */
#ifndef RTD_SIM_LCM_H
#define RTD_SIM_LCM_H

#include <stdio.h>

#include "rtd_joint_command_t.h"
#include "rtd_joint_state_t.h"
#include "sim/drive.h"
#include "sim/plant.h"

typedef struct {
    const rtd_model_t *model;
    int n;
    double period;                     /* lockstep step, s */
    rtd_sim_plant_t plant;
    rtd_sim_drive_t drive[RTD_MAX_JOINTS];
    double silent_from, silent_to;     /* no replies in [from, to), s; from >= to: none */
    uint64_t commands, replies, silenced; /* replies: periods answered; silenced: not (--silent) */
    FILE *log;                         /* one line per command received, or NULL */
} rtd_sim_lcm_t;

/* At rest at q0 (NULL: zero); drive torque limits from the model's tau_max. */
void rtd_sim_lcm_init(rtd_sim_lcm_t *s, const rtd_model_t *model, const double *q0, double period);
/* A command arrived: log it, apply it to the drives (not while silent at the plant's time). */
void rtd_sim_lcm_apply(rtd_sim_lcm_t *s, const rtd_joint_command_t *cmd);
/* The drives' torques at the plant's time, held while the plant advances dt. Returns 1 when a
 * reply is due (fill it with rtd_sim_lcm_state), 0 while silent (judged at the step's start). */
int rtd_sim_lcm_step(rtd_sim_lcm_t *s, double dt);
/* Count a step's verdict in replies (due) or silenced; returns due. */
int rtd_sim_lcm_count_reply(rtd_sim_lcm_t *s, int due);
/* apply, step one period and count (the simulator without a clock: one period per command).
 * Returns 1 when a reply is due, 0 while silent. */
int rtd_sim_lcm_on_command(rtd_sim_lcm_t *s, const rtd_joint_command_t *cmd);
/* The state now: positions, velocities, the drives' torques and temperatures, error codes. */
void rtd_sim_lcm_state(const rtd_sim_lcm_t *s, rtd_joint_state_t *st);

#endif
