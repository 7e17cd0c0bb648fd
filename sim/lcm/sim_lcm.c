/* The simulated arm behind the LCM joint transport (sim/lcm/sim_lcm.h). */
#include "sim/lcm/sim_lcm.h"

#include <string.h>

void rtd_sim_lcm_init(rtd_sim_lcm_t *s, const rtd_model_t *model, const double *q0, const double period)
{
    memset(s, 0, sizeof *s);
    s->model = model;
    s->n = model->n;
    s->period = period;
    rtd_sim_plant_init(&s->plant, model, q0);
    for (int j = 0; j < s->n; j++)
        rtd_sim_drive_init(&s->drive[j], rtd_to_double(model->links[j].tau_max));
}

static int silent_now(const rtd_sim_lcm_t *s)
{
    return s->plant.t >= s->silent_from && s->plant.t < s->silent_to;
}

void rtd_sim_lcm_apply(rtd_sim_lcm_t *s, const rtd_joint_command_t *cmd)
{
    const double t = s->plant.t;
    s->commands++;
    if (s->log) {
        fprintf(s->log, "%.6f cmd seq %d", t, cmd->seq);
        for (int j = 0; j < s->n; j++)
            fprintf(s->log, " | %d %.17g %.17g %.17g %.17g %.17g", cmd->kind[j], cmd->p_des[j], cmd->v_des[j],
                    cmd->kp[j], cmd->kd[j], cmd->t_ff[j]);
        fputc('\n', s->log);
    }
    if (silent_now(s))
        return;
    for (int j = 0; j < s->n; j++) {
        rtd_sim_drive_t *d = &s->drive[j];
        switch (cmd->kind[j]) {
        case RTD_JOINT_COMMAND_T_KIND_EXIT: rtd_sim_drive_exit(d); break;
        case RTD_JOINT_COMMAND_T_KIND_ENTER: rtd_sim_drive_enter(d, t); break;
        case RTD_JOINT_COMMAND_T_KIND_SET:
            rtd_sim_drive_command(d, t, cmd->p_des[j], cmd->v_des[j], cmd->kp[j], cmd->kd[j], cmd->t_ff[j]);
            break;
        default: break;
        }
    }
}

int rtd_sim_lcm_step(rtd_sim_lcm_t *s, const double dt)
{
    const double t = s->plant.t;
    const int silent = silent_now(s);
    double tau[RTD_MAX_JOINTS] = { 0 };
    for (int j = 0; j < s->n; j++)
        tau[j] = rtd_sim_drive_update(&s->drive[j], t, dt, s->plant.q[j], s->plant.qd[j]);
    rtd_sim_plant_step(&s->plant, dt, tau);
    return !silent;
}

int rtd_sim_lcm_count_reply(rtd_sim_lcm_t *s, const int due)
{
    if (due)
        s->replies++;
    else
        s->silenced++;
    return due;
}

int rtd_sim_lcm_on_command(rtd_sim_lcm_t *s, const rtd_joint_command_t *cmd)
{
    rtd_sim_lcm_apply(s, cmd);
    return rtd_sim_lcm_count_reply(s, rtd_sim_lcm_step(s, s->period));
}

void rtd_sim_lcm_state(const rtd_sim_lcm_t *s, rtd_joint_state_t *st)
{
    memset(st, 0, sizeof *st);
    st->n = (int8_t)s->n;
    for (int j = 0; j < s->n; j++) {
        st->q[j] = s->plant.q[j];
        st->qd[j] = s->plant.qd[j];
        st->tau[j] = s->drive[j].tau;
        st->temp_c[j] = s->drive[j].temp_c;
        st->has_temp[j] = 1;
        st->err[j] = (int8_t)s->drive[j].error;
    }
}
