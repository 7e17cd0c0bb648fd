/*
 * sim/drive.h - one emulated MIT-mode drive (the motor controller, not the frames).
 *
 * Behaviour of the Mini Cheetah firmware (reference: mit-can-protocol.md):
 *   - off until "enter motor mode"; "exit motor mode" removes torque;
 *   - in motor mode: tau = kp (p_des - p) + kd (v_des - v) + t_ff, saturated to +-t_max;
 *   - watchdog: no command for watchdog_s (25 ms) zeroes kp, kd and t_ff (the drive keeps
 *     motor mode and replies, but applies no torque until the next command);
 *   - temperature from a first-order thermal model of the winding, heated by tau^2;
 *     above t_fault_c the drive reports error 1 (over-temperature) and stops applying torque.
 * Command values arrive already decoded from the wire, so the wire's quantisation is in them.
 * Times are simulated seconds. One owner, no allocation.
 */
#ifndef RTD_SIM_DRIVE_H
#define RTD_SIM_DRIVE_H

#include <stdint.h>

enum { RTD_SIM_DRIVE_OK = 0, RTD_SIM_DRIVE_OVER_TEMP = 1 };

typedef struct {
    double t_max;         /* N m, torque saturation of the drive */
    double watchdog_s;    /* default 0.025 */
    double temp_ambient_c, temp_c, heat_c_per_nm2_s, cool_tau_s, t_fault_c;
    int motor_on;
    int commanded;        /* a command has come since motor mode was entered */
    double p_des, v_des, kp, kd, t_ff;
    double last_cmd_t;    /* time of the last command, s */
    int watchdog_tripped; /* 1 while the watchdog holds the gains at zero */
    uint8_t error;        /* reported error code, RTD_SIM_DRIVE_* or injected */
    double tau;           /* torque applied in the last update, N m */
} rtd_sim_drive_t;

void rtd_sim_drive_init(rtd_sim_drive_t *d, double t_max);
void rtd_sim_drive_enter(rtd_sim_drive_t *d, double t);
void rtd_sim_drive_exit(rtd_sim_drive_t *d);
void rtd_sim_drive_command(rtd_sim_drive_t *d, double t, double p_des, double v_des, double kp, double kd,
                           double t_ff);
/* The torque applied at time t for the joint state (p, v), held for dt (heats the winding). */
double rtd_sim_drive_update(rtd_sim_drive_t *d, double t, double dt, double p, double v);

#endif
