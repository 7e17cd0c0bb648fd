/* One emulated MIT-mode drive. */
#include "drive.h"

#include <math.h>
#include <string.h>

void rtd_sim_drive_init(rtd_sim_drive_t *d, double t_max)
{
    memset(d, 0, sizeof *d);
    d->t_max = t_max;
    d->watchdog_s = 0.025;
    d->temp_ambient_c = d->temp_c = 25.0;
    /* about 40 C rise at a steady quarter of the torque limit: a warm but healthy motor */
    d->heat_c_per_nm2_s = 40.0 / (30.0 * (0.25 * t_max) * (0.25 * t_max));
    d->cool_tau_s = 30.0;
    d->t_fault_c = 90.0;
}

void rtd_sim_drive_enter(rtd_sim_drive_t *d, double t)
{
    d->motor_on = 1;
    d->commanded = 0;
    d->kp = d->kd = d->t_ff = 0;
    d->last_cmd_t = t;
}

void rtd_sim_drive_exit(rtd_sim_drive_t *d)
{
    d->motor_on = 0;
    d->commanded = 0;
    d->kp = d->kd = d->t_ff = 0;
}

void rtd_sim_drive_command(rtd_sim_drive_t *d, double t, double p_des, double v_des, double kp, double kd,
                           double t_ff)
{
    d->p_des = p_des;
    d->v_des = v_des;
    d->kp = kp;
    d->kd = kd;
    d->t_ff = t_ff;
    d->last_cmd_t = t;
    d->commanded = d->motor_on;
    d->watchdog_tripped = 0;
}

double rtd_sim_drive_update(rtd_sim_drive_t *d, double t, double dt, double p, double v)
{
    if (d->motor_on && !d->watchdog_tripped && t - d->last_cmd_t > d->watchdog_s) {
        d->watchdog_tripped = 1;
        d->kp = d->kd = d->t_ff = 0;
    }
    double tau = 0;
    if (d->motor_on && d->error == RTD_SIM_DRIVE_OK) {
        tau = d->kp * (d->p_des - p) + d->kd * (d->v_des - v) + d->t_ff;
        tau = fmax(-d->t_max, fmin(d->t_max, tau));
    }
    d->temp_c += dt * (d->heat_c_per_nm2_s * tau * tau - (d->temp_c - d->temp_ambient_c) / d->cool_tau_s);
    if (d->temp_c > d->t_fault_c && d->error == RTD_SIM_DRIVE_OK) {
        d->error = RTD_SIM_DRIVE_OVER_TEMP;
    }
    d->tau = tau;
    return tau;
}
