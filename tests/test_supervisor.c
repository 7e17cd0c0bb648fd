/*
 * The supervisor's state machine, branch by branch (`make coverage` measures it): every state,
 * every event in every state where it acts, latching, reset, severity, ramp, counters.
 */
#include <math.h>
#include <string.h>

#include "rtd/supervisor.h"
#include "rtd_test.h"

#define DT 0.001

static rtd_sup_params_t P;

static rtd_sup_events_t fresh(void)
{
    rtd_sup_events_t e;
    memset(&e, 0, sizeof e);
    e.all_fresh = 1;
    return e;
}

static rtd_sup_events_t missing(void)
{
    rtd_sup_events_t e;
    memset(&e, 0, sizeof e);
    return e;
}

static void step(rtd_sup_t *s, rtd_sup_events_t e) { rtd_sup_step(s, &P, &e, rtd_from_double(DT)); }

/* INIT -> RUN after fresh_needed fresh periods; entering on the transition period. */
static void to_run(rtd_sup_t *s)
{
    rtd_sup_init(s);
    for (int k = 0; k < P.fresh_needed; k++) {
        assert_int_equal(s->state, RTD_SUP_INIT);
        step(s, fresh());
    }
    assert_int_equal(s->state, RTD_SUP_RUN);
    assert_int_equal(s->entering, 1);
}

static int setup(void **state)
{
    (void)state;
    P = rtd_sup_params_default();
    return 0;
}

static void test_supervisor_defaults_are_the_fault_table(void **state)
{
    (void)state;
    assert_int_equal(P.miss_stop, 3);
    assert_int_equal(P.miss_disable, 20);
    assert_int_equal(P.fresh_needed, 10);
    assert_int_equal(P.txfail_stop, 3);
    assert_int_equal(P.txfail_disable, 20);
    assert_int_equal(P.overrun_stop, 3);
    assert_near(rtd_to_double(P.ramp_s), 1.0, 0);
}

static void test_supervisor_init_waits_for_ten_fresh_periods(void **state)
{
    (void)state;
    rtd_sup_t s;
    rtd_sup_init(&s);
    /* row 25: a joint missing at start; every gap restarts the count */
    for (int k = 0; k < 9; k++) step(&s, fresh());
    step(&s, missing());
    assert_int_equal(s.state, RTD_SUP_INIT);
    assert_int_equal(s.fresh_run, 0);
    for (int k = 0; k < 50; k++) step(&s, missing());
    assert_int_equal(s.state, RTD_SUP_INIT); /* missing in INIT is not a fault */
    assert_int_equal(s.faults, 0u);
    for (int k = 0; k < 9; k++) step(&s, fresh());
    /* a refused transmit means the polls did not go out: the count restarts */
    rtd_sup_events_t e = fresh();
    e.tx_refused = 1;
    step(&s, e);
    assert_int_equal(s.state, RTD_SUP_INIT);
    assert_int_equal(s.fresh_run, 0);
    /* overruns and refused transmits in INIT are not faults either */
    for (int k = 0; k < 30; k++) step(&s, e);
    e = fresh();
    e.overrun = 1;
    for (int k = 0; k < 5; k++) step(&s, e);
    assert_int_equal(s.faults, 0u);
    for (int k = 0; k < 4; k++) step(&s, fresh());
    assert_int_equal(s.state, RTD_SUP_INIT);
    step(&s, fresh());
    assert_int_equal(s.state, RTD_SUP_RUN);
    assert_int_equal(s.entering, 1);
    assert_near(rtd_to_double(s.ramp), 0.0, 0);
    step(&s, fresh());
    assert_int_equal(s.entering, 0);
    assert_int_equal(s.transitions, 1u);
}

static void test_supervisor_ramp_in_over_ramp_s(void **state)
{
    (void)state;
    rtd_sup_t s;
    to_run(&s);
    for (int k = 0; k < 500; k++) step(&s, fresh());
    assert_near(rtd_to_double(s.ramp), 0.5, TOL(1e-9, 1e-4));
    for (int k = 0; k < 600; k++) step(&s, fresh());
    assert_near(rtd_to_double(s.ramp), 1.0, 0);
    /* a hold period does not advance the ramp */
    P.ramp_s = rtd_from_double(1.0);
    to_run(&s);
    step(&s, fresh());
    step(&s, missing());
    assert_int_equal(s.hold, 1);
    assert_near(rtd_to_double(s.ramp), 0.001, TOL(1e-12, 1e-6));
    /* ramp_s = 0: the controller at once */
    P.ramp_s = rtd_zero();
    to_run(&s);
    step(&s, fresh());
    assert_near(rtd_to_double(s.ramp), 1.0, 0);
}

static void test_supervisor_rows_1_2_hold_then_stop_latched(void **state)
{
    (void)state;
    rtd_sup_t s;
    to_run(&s);
    step(&s, fresh());
    step(&s, missing());
    assert_int_equal(s.state, RTD_SUP_RUN);
    assert_int_equal(s.hold, 1);
    step(&s, missing());
    assert_int_equal(s.hold, 1);
    step(&s, fresh()); /* recovers: the count restarts */
    assert_int_equal(s.hold, 0);
    assert_int_equal(s.consec_miss, 0);
    step(&s, missing());
    step(&s, missing());
    step(&s, missing()); /* the third in a row: stop in this period */
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    assert_int_equal(s.hold, 0);
    assert_true(s.faults & RTD_FAULT_MISSING);
    assert_int_equal(s.first_fault, RTD_FAULT_MISSING);
    for (int k = 0; k < 100; k++) step(&s, fresh()); /* latched */
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
}

static void test_supervisor_row_3_twenty_missing_disable(void **state)
{
    (void)state;
    rtd_sup_t s;
    to_run(&s);
    for (int k = 0; k < 19; k++) step(&s, missing());
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    step(&s, missing());
    assert_int_equal(s.state, RTD_SUP_DISABLED);
    assert_true(s.faults & RTD_FAULT_SILENT);
    assert_int_equal(s.first_fault, RTD_FAULT_MISSING); /* what left RUN */
    for (int k = 0; k < 10; k++) step(&s, fresh());
    assert_int_equal(s.state, RTD_SUP_DISABLED);
}

static void test_supervisor_row_18_transmit_refused(void **state)
{
    (void)state;
    rtd_sup_t s;
    rtd_sup_events_t e = fresh();
    e.tx_refused = 1;
    to_run(&s);
    step(&s, e);
    step(&s, e);
    assert_int_equal(s.state, RTD_SUP_RUN);
    step(&s, fresh()); /* count restarts */
    step(&s, e);
    step(&s, e);
    assert_int_equal(s.state, RTD_SUP_RUN);
    step(&s, e);
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    assert_true(s.faults & RTD_FAULT_TX);
    for (int k = 3; k < 19; k++) step(&s, e);
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    step(&s, e);
    assert_int_equal(s.state, RTD_SUP_DISABLED);
    assert_true(s.faults & RTD_FAULT_TX_LONG);
}

static void test_supervisor_row_21_three_overruns_stop(void **state)
{
    (void)state;
    rtd_sup_t s;
    rtd_sup_events_t e = fresh();
    e.overrun = 1;
    to_run(&s);
    step(&s, e);
    step(&s, e);
    step(&s, fresh());
    step(&s, e);
    step(&s, e);
    assert_int_equal(s.state, RTD_SUP_RUN);
    step(&s, e);
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    assert_int_equal(s.first_fault, RTD_FAULT_OVERRUN);
}

typedef struct {
    size_t offset;
    uint32_t fault;
    rtd_sup_state_t from_run;
} event_case_t;

#define EV(field, fault, st) { offsetof(rtd_sup_events_t, field), fault, st }
static const event_case_t cases[] = {
    EV(link_down, RTD_FAULT_LINK_DOWN, RTD_SUP_DISABLED),     /* row 19 */
    EV(bus_off, RTD_FAULT_BUS_OFF, RTD_SUP_DISABLED),         /* row 20 */
    EV(disable, RTD_FAULT_DISABLE_REQ, RTD_SUP_DISABLED),
    EV(stop, RTD_FAULT_STOP_REQ, RTD_SUP_SOFT_STOP),
    EV(drive_fault, RTD_FAULT_DRIVE, RTD_SUP_SOFT_STOP),      /* row 16 */
    EV(over_temp, RTD_FAULT_OVERTEMP, RTD_SUP_SOFT_STOP),     /* row 16 */
    EV(pos_fault, RTD_FAULT_POSITION, RTD_SUP_SOFT_STOP),     /* row 14 */
    EV(vel_fault, RTD_FAULT_VELOCITY, RTD_SUP_SOFT_STOP),     /* row 15 */
};

static rtd_sup_events_t with(const event_case_t *c)
{
    rtd_sup_events_t e = fresh();
    ((uint8_t *)&e)[c->offset] = 1;
    return e;
}

static void test_supervisor_each_event_in_each_state(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const event_case_t *c = &cases[k];
        rtd_sup_t s;
        /* in INIT: no torque flows, every fault disables */
        rtd_sup_init(&s);
        step(&s, with(c));
        assert_int_equal(s.state, RTD_SUP_DISABLED);
        assert_int_equal(s.first_fault, c->fault);
        /* in RUN: by severity, latched */
        to_run(&s);
        step(&s, fresh());
        step(&s, with(c));
        assert_int_equal(s.state, c->from_run);
        assert_true(s.faults & c->fault);
        assert_int_equal(s.first_fault, c->fault);
        step(&s, fresh());
        assert_int_equal(s.state, c->from_run);
        /* in SOFT_STOP: disabling faults disable, others only latch */
        to_run(&s);
        rtd_sup_raise(&s, RTD_FAULT_STOP_REQ);
        assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
        step(&s, with(c));
        assert_int_equal(s.state, c->from_run == RTD_SUP_DISABLED ? RTD_SUP_DISABLED : RTD_SUP_SOFT_STOP);
        assert_true(s.faults & c->fault);
        assert_int_equal(s.first_fault, RTD_FAULT_STOP_REQ);
        /* in DISABLED: latched, nothing moves */
        rtd_sup_raise(&s, RTD_FAULT_DISABLE_REQ);
        step(&s, with(c));
        assert_int_equal(s.state, RTD_SUP_DISABLED);
    }
}

static void test_supervisor_reset_only_when_stopped(void **state)
{
    (void)state;
    rtd_sup_t s;
    rtd_sup_events_t r = fresh();
    r.reset = 1;
    /* refused in INIT and RUN */
    rtd_sup_init(&s);
    step(&s, r);
    assert_int_equal(s.resets_refused, 1u);
    to_run(&s);
    step(&s, r);
    assert_int_equal(s.state, RTD_SUP_RUN);
    assert_int_equal(s.resets_refused, 1u);
    /* from SOFT_STOP: back to INIT, latches cleared, 10 fresh periods (this one counts) */
    for (int k = 0; k < 3; k++) step(&s, missing());
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    step(&s, r);
    assert_int_equal(s.state, RTD_SUP_INIT);
    assert_int_equal(s.faults, 0u);
    assert_int_equal(s.first_fault, 0u);
    assert_int_equal(s.fresh_run, 1);
    assert_int_equal(s.resets, 1u);
    for (int k = 0; k < 8; k++) step(&s, fresh());
    assert_int_equal(s.state, RTD_SUP_INIT);
    step(&s, fresh());
    assert_int_equal(s.state, RTD_SUP_RUN);
    assert_near(rtd_to_double(s.ramp), 0.0, 0); /* row 23: ramps in again */
    /* from DISABLED, with the replies still missing: INIT, and it stays there */
    rtd_sup_raise(&s, RTD_FAULT_BUS_OFF);
    r = missing();
    r.reset = 1;
    step(&s, r);
    assert_int_equal(s.state, RTD_SUP_INIT);
    assert_int_equal(s.fresh_run, 0);
    for (int k = 0; k < 40; k++) step(&s, missing());
    assert_int_equal(s.state, RTD_SUP_INIT);
    /* a fault still present at the reset latches again at once (row 19: no automatic resume) */
    rtd_sup_raise(&s, RTD_FAULT_LINK_DOWN);
    r = fresh();
    r.reset = 1;
    r.link_down = 1;
    step(&s, r);
    assert_int_equal(s.state, RTD_SUP_DISABLED);
    assert_int_equal(s.resets, 3u);
}

static void test_supervisor_raise_severity_and_first_fault(void **state)
{
    (void)state;
    rtd_sup_t s;
    to_run(&s);
    rtd_sup_raise(&s, RTD_FAULT_NONFINITE); /* row 11 */
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    rtd_sup_raise(&s, RTD_FAULT_POSITION);
    assert_int_equal(s.state, RTD_SUP_SOFT_STOP);
    assert_int_equal(s.first_fault, RTD_FAULT_NONFINITE);
    rtd_sup_raise(&s, RTD_FAULT_SILENT);
    assert_int_equal(s.state, RTD_SUP_DISABLED);
    assert_int_equal(s.first_fault, RTD_FAULT_NONFINITE);
    rtd_sup_raise(&s, RTD_FAULT_DRIVE);
    assert_int_equal(s.state, RTD_SUP_DISABLED);
    assert_int_equal(s.faults, RTD_FAULT_NONFINITE | RTD_FAULT_POSITION | RTD_FAULT_SILENT | RTD_FAULT_DRIVE);
    assert_int_equal(s.transitions, 3u); /* INIT->RUN, ->SOFT_STOP, ->DISABLED */
}

static void test_supervisor_counters_saturate(void **state)
{
    (void)state;
    rtd_sup_t s;
    rtd_sup_init(&s);
    s.fresh_run = UINT16_MAX - 1;
    P.fresh_needed = UINT16_MAX;
    step(&s, fresh());
    assert_int_equal(s.fresh_run, UINT16_MAX);
    step(&s, fresh());
    assert_int_equal(s.fresh_run, UINT16_MAX);
    P = rtd_sup_params_default();
    rtd_sup_raise(&s, RTD_FAULT_DISABLE_REQ);
    s.consec_miss = UINT16_MAX;
    step(&s, missing());
    assert_int_equal(s.consec_miss, UINT16_MAX);
}

static void test_supervisor_names(void **state)
{
    (void)state;
    assert_string_equal(rtd_sup_state_name(RTD_SUP_INIT), "INIT");
    assert_string_equal(rtd_sup_state_name(RTD_SUP_RUN), "RUN");
    assert_string_equal(rtd_sup_state_name(RTD_SUP_SOFT_STOP), "SOFT_STOP");
    assert_string_equal(rtd_sup_state_name(RTD_SUP_DISABLED), "DISABLED");
    assert_string_equal(rtd_sup_state_name((rtd_sup_state_t)9), "?");
    static const char *names[] = { "missing", "silent", "nonfinite", "position", "velocity", "drive", "overtemp",
                                   "tx", "tx_long", "link_down", "bus_off", "overrun", "stop_request",
                                   "disable_request" };
    for (unsigned k = 0; k < 14; k++) {
        assert_string_equal(rtd_sup_fault_name(1u << k), names[k]);
    }
    assert_string_equal(rtd_sup_fault_name(0), "none");
    assert_string_equal(rtd_sup_fault_name(3), "?");
    /* the list (RTD_FAULT_LIST) is every bit: one name each, none beyond it, the disabling ones in it */
    assert_int_equal(RTD_FAULT__ALL, (1u << 14) - 1u);
    assert_int_equal(RTD_FAULT__DISABLING & ~RTD_FAULT__ALL, 0u);
    for (unsigned k = 14; k < 32; k++) {
        assert_string_equal(rtd_sup_fault_name(1u << k), "?");
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_supervisor_defaults_are_the_fault_table, setup),
        cmocka_unit_test_setup(test_supervisor_init_waits_for_ten_fresh_periods, setup),
        cmocka_unit_test_setup(test_supervisor_ramp_in_over_ramp_s, setup),
        cmocka_unit_test_setup(test_supervisor_rows_1_2_hold_then_stop_latched, setup),
        cmocka_unit_test_setup(test_supervisor_row_3_twenty_missing_disable, setup),
        cmocka_unit_test_setup(test_supervisor_row_18_transmit_refused, setup),
        cmocka_unit_test_setup(test_supervisor_row_21_three_overruns_stop, setup),
        cmocka_unit_test_setup(test_supervisor_each_event_in_each_state, setup),
        cmocka_unit_test_setup(test_supervisor_reset_only_when_stopped, setup),
        cmocka_unit_test_setup(test_supervisor_raise_severity_and_first_fault, setup),
        cmocka_unit_test_setup(test_supervisor_counters_saturate, setup),
        cmocka_unit_test_setup(test_supervisor_names, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
