/*
 * sim/plant.h - the simulated arm: forward dynamics with friction and joint end stops,
 * integrated in fixed substeps.
 *
 * Host code (double precision state), built on the core's rtd_fd. The plant knows nothing of
 * buses or drives: the drive emulation turns commands into the motor torques it is given.
 *
 * End stops: beyond a hard position limit (not for continuous joints) a spring-damper pushes
 * back, tau_stop = -k (q - q_lim) - b qd, the usual penalty model; k and b are per plant.
 *
 * Integrators: semi-implicit (symplectic) Euler, one rtd_fd call per substep, or classic RK4,
 * four calls. Memory: everything inside the struct. Not thread-safe: one owner.
 */
#ifndef RTD_SIM_PLANT_H
#define RTD_SIM_PLANT_H

#include "rtd/dynamics.h"
#include "rtd/joints.h"

typedef enum { RTD_SIM_EULER = 0, RTD_SIM_RK4 = 1 } rtd_sim_integrator_t;

typedef struct {
    const rtd_model_t *model;
    rtd_sim_integrator_t integrator;
    double substep;          /* s, longest integration step (default 1e-4: 10 kHz) */
    int friction;            /* nonzero: damping and Coulomb friction of the model act */
    double stop_k, stop_b;   /* end-stop stiffness (N m/rad) and damping (N m s/rad) */
    double t;                /* simulated time, s */
    double q[RTD_MAX_JOINTS], qd[RTD_MAX_JOINTS], qdd[RTD_MAX_JOINTS];
    double tau_ext[RTD_MAX_JOINTS]; /* extra joint torques (disturbances), added to the motors' */
    rtd_ws_t ws;             /* bound to ws_mem by init: do not copy an initialised plant */
    RTD_WS_STORAGE(RTD_MAX_JOINTS) ws_mem;
} rtd_sim_plant_t;

/* At rest at q0 (NULL: zero), 10 kHz semi-implicit Euler, friction on, stops 2e4 N m/rad,
 * 200 N m s/rad. */
void rtd_sim_plant_init(rtd_sim_plant_t *p, const rtd_model_t *model, const double *q0);
/* Advance by dt with the motor torques tau held constant; dt is cut into equal substeps no
 * longer than p->substep. */
void rtd_sim_plant_step(rtd_sim_plant_t *p, double dt, const double *tau);
/* Total mechanical energy (kinetic + potential), J. */
double rtd_sim_plant_energy(rtd_sim_plant_t *p);

#endif
