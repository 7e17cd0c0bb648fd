/* The simulated arm: rtd_fd plus end stops, integrated in substeps. */
#include "plant.h"

#include <math.h>
#include <string.h>

void rtd_sim_plant_init(rtd_sim_plant_t *p, const rtd_model_t *model, const double *q0)
{
    memset(p, 0, sizeof *p);
    p->model = model;
    RTD_WS_BIND(&p->ws, &p->ws_mem, RTD_MAX_JOINTS); /* its own storage: RTD_MAX_JOINTS links */
    p->integrator = RTD_SIM_EULER;
    p->substep = 1e-4;
    p->friction = 1;
    p->stop_k = 2e4;
    p->stop_b = 200;
    for (int i = 0; i < model->n; i++) {
        p->q[i] = q0 ? q0[i] : 0.0;
    }
}

static double stop_torque(const rtd_sim_plant_t *p, int i, double q, double qd)
{
    const rtd_link_t *L = &p->model->links[i];
    if (L->flags & (RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN)) {
        return 0; /* no end stops: none, or none known (rtd/model.h) */
    }
    const double lo = rtd_to_double(L->q_min), hi = rtd_to_double(L->q_max);
    if (q > hi) {
        return -p->stop_k * (q - hi) - p->stop_b * qd;
    }
    if (q < lo) {
        return -p->stop_k * (q - lo) - p->stop_b * qd;
    }
    return 0;
}

/* qdd = f(q, qd) for the held motor torques. */
static void accel(rtd_sim_plant_t *p, const double *q, const double *qd, const double *tau, double *qdd)
{
    const int n = p->model->n;
    rtd_real_t rq[RTD_MAX_JOINTS] = { 0 }, rqd[RTD_MAX_JOINTS] = { 0 }, rtau[RTD_MAX_JOINTS] = { 0 }, rqdd[RTD_MAX_JOINTS];
    for (int i = 0; i < n; i++) {
        rq[i] = rtd_from_double(q[i]);
        rqd[i] = rtd_from_double(qd[i]);
        rtau[i] = rtd_from_double(tau[i] + p->tau_ext[i] + stop_torque(p, i, q[i], qd[i]));
    }
    rtd_fd(p->model, &p->ws, rq, rqd, rtau, NULL, p->friction ? RTD_DYN_FRICTION : 0u, rqdd);
    for (int i = 0; i < n; i++) {
        qdd[i] = rtd_to_double(rqdd[i]);
    }
}

static void substep_euler(rtd_sim_plant_t *p, double h, const double *tau)
{
    accel(p, p->q, p->qd, tau, p->qdd);
    for (int i = 0; i < p->model->n; i++) {
        p->qd[i] += h * p->qdd[i];
        p->q[i] += h * p->qd[i];
    }
}

/* One RK4 stage: the state base + h (kq, kv) into (q, qd), its acceleration into a. */
static void stage(rtd_sim_plant_t *p, double h, const double *kq, const double *kv, const double *tau,
                  double *q, double *qd, double *a)
{
    for (int i = 0; i < p->model->n; i++) {
        q[i] = p->q[i] + h * kq[i];
        qd[i] = p->qd[i] + h * kv[i];
    }
    accel(p, q, qd, tau, a);
}

static void substep_rk4(rtd_sim_plant_t *p, double h, const double *tau)
{
    const int n = p->model->n;
    double a1[RTD_MAX_JOINTS], a2[RTD_MAX_JOINTS], a3[RTD_MAX_JOINTS], a4[RTD_MAX_JOINTS];
    double v2[RTD_MAX_JOINTS], v3[RTD_MAX_JOINTS], v4[RTD_MAX_JOINTS], q_tmp[RTD_MAX_JOINTS];
    accel(p, p->q, p->qd, tau, a1);
    stage(p, 0.5 * h, p->qd, a1, tau, q_tmp, v2, a2);
    stage(p, 0.5 * h, v2, a2, tau, q_tmp, v3, a3);
    stage(p, h, v3, a3, tau, q_tmp, v4, a4);
    for (int i = 0; i < n; i++) {
        p->q[i] += h / 6 * (p->qd[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
        p->qd[i] += h / 6 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
        p->qdd[i] = a1[i];
    }
}

void rtd_sim_plant_step(rtd_sim_plant_t *p, double dt, const double *tau)
{
    if (!(dt > 0)) {
        return;
    }
    const int steps = (int)ceil(dt / p->substep - 1e-9);
    const double h = dt / steps;
    for (int s = 0; s < steps; s++) {
        if (p->integrator == RTD_SIM_RK4) {
            substep_rk4(p, h, tau);
        } else {
            substep_euler(p, h, tau);
        }
    }
    p->t += dt;
}

double rtd_sim_plant_energy(rtd_sim_plant_t *p)
{
    const int n = p->model->n;
    rtd_real_t rq[RTD_MAX_JOINTS], rqd[RTD_MAX_JOINTS];
    for (int i = 0; i < n; i++) {
        rq[i] = rtd_from_double(p->q[i]);
        rqd[i] = rtd_from_double(p->qd[i]);
    }
    return rtd_to_double(rtd_kinetic_energy(p->model, &p->ws, rq, rqd)) +
           rtd_to_double(rtd_potential_energy(p->model, &p->ws, rq));
}
