/* The simulated arm: it holds still under gravity compensation, falls without it, stops at its
 * end stops, conserves energy without friction (RK4) and loses it with friction. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/models.h"
#include "rtd_test.h"
#include "sim/plant.h"

static rtd_sim_plant_t plant;

static void gravity_torque(rtd_sim_plant_t *p, double *g)
{
    rtd_real_t rq[RTD_MAX_JOINTS], rg[RTD_MAX_JOINTS];
    to_real(rq, p->q, p->model->n);
    rtd_gravity(p->model, &p->ws, rq, rg);
    to_double(g, rg, p->model->n);
}

static void test_sim_plant_holds_under_gravity_compensation(void **state)
{
    (void)state;
    const double q0[5] = { 0.3, -0.5, 0.05, 1.0, 0.4 };
    rtd_sim_plant_init(&plant, &rtd_model_arm5, q0);
    for (int k = 0; k < 1000; k++) { /* 1 s at 1 kHz, torque recomputed each period */
        double g[RTD_MAX_JOINTS];
        gravity_torque(&plant, g);
        rtd_sim_plant_step(&plant, 1e-3, g);
    }
    for (int i = 0; i < 5; i++) {
        assert_near(plant.q[i], q0[i], TOL(1e-6, 1e-3));
    }
    assert_near(plant.t, 1.0, 1e-9);
}

static void test_sim_plant_falls_without_torque_and_stops_at_the_limit(void **state)
{
    (void)state;
    const double q0[2] = { 0.0, 0.0 };
    rtd_sim_plant_init(&plant, &rtd_model_lecture_2link, q0);
    const double zero[2] = { 0, 0 };
    double q_min_seen = 0;
    for (int k = 0; k < 3000; k++) {
        rtd_sim_plant_step(&plant, 1e-3, zero);
        q_min_seen = fmin(q_min_seen, plant.q[0]);
    }
    /* The horizontal arm falls (gravity along -y: q1 decreases), swings, and the friction-free
     * point masses keep swinging but never pass the end stop by more than a few mrad. */
    assert_true(q_min_seen < -1.0);
    const double lo = rtd_to_double(rtd_model_lecture_2link.links[0].q_min);
    assert_true(q_min_seen > lo - 0.05);
}

static void test_sim_plant_rk4_conserves_energy_without_friction(void **state)
{
    (void)state;
    const double q0[5] = { 0.1, 0.4, 0.02, -0.3, 0.2 };
    rtd_sim_plant_init(&plant, &rtd_model_arm5, q0);
    plant.integrator = RTD_SIM_RK4;
    plant.friction = 0;
    plant.substep = 2e-4;
    plant.qd[0] = 1.0;
    plant.qd[3] = -2.0;
    const double E0 = rtd_sim_plant_energy(&plant);
    const double zero[5] = { 0 };
    double worst = 0;
    for (int k = 0; k < 200; k++) { /* 0.2 s, away from the stops */
        rtd_sim_plant_step(&plant, 1e-3, zero);
        worst = fmax(worst, fabs(rtd_sim_plant_energy(&plant) - E0));
    }
    printf("rk4 energy drift over 0.2 s: %.3g J of %.3g J\n", worst, E0);
    assert_true(worst < TOL(1e-7, 1e-2) * fmax(1, fabs(E0)));
}

static void test_sim_plant_friction_dissipates(void **state)
{
    (void)state;
    rtd_sim_plant_init(&plant, &rtd_model_arm5, NULL);
    plant.model = &rtd_model_arm5;
    plant.qd[0] = 2.0;
    double g[RTD_MAX_JOINTS], E_prev;
    gravity_torque(&plant, g);
    E_prev = rtd_sim_plant_energy(&plant);
    for (int k = 0; k < 100; k++) {
        gravity_torque(&plant, g);
        rtd_sim_plant_step(&plant, 1e-3, g);
    }
    /* with gravity held, only friction acts on the spinning base: kinetic energy must fall */
    assert_true(fabs(plant.qd[0]) < 2.0);
    assert_true(rtd_sim_plant_energy(&plant) < E_prev);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sim_plant_holds_under_gravity_compensation),
        cmocka_unit_test(test_sim_plant_falls_without_torque_and_stops_at_the_limit),
        cmocka_unit_test(test_sim_plant_rk4_conserves_energy_without_friction),
        cmocka_unit_test(test_sim_plant_friction_dissipates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
