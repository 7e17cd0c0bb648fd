/* The safety state machine (rtd/supervisor.h); rows refer to faults-and-safety.md. */
#include "rtd/supervisor.h"

rtd_sup_params_t rtd_sup_params_default(void)
{
    rtd_sup_params_t p;
    p.miss_stop = 3;
    p.miss_disable = 20;
    p.fresh_needed = 10;
    p.txfail_stop = 3;
    p.txfail_disable = 20;
    p.overrun_stop = 3;
    p.ramp_s = RTD_K(1.0);
    return p;
}

void rtd_sup_init(rtd_sup_t *s)
{
    s->state = RTD_SUP_INIT;
    s->faults = 0;
    s->first_fault = 0;
    s->consec_miss = 0;
    s->consec_tx = 0;
    s->consec_overrun = 0;
    s->fresh_run = 0;
    s->hold = 0;
    s->entering = 0;
    s->ramp = rtd_zero();
    s->transitions = 0;
    s->resets = 0;
    s->resets_refused = 0;
}

static uint16_t count(const uint16_t c, const int event)
{
    if (!event) {
        return 0;
    }
    return c == UINT16_MAX ? c : (uint16_t)(c + 1u);
}

/* Every caller changes the state (raise returns early otherwise). */
static void set_state(rtd_sup_t *s, const rtd_sup_state_t state)
{
    s->state = state;
    s->transitions++;
}

void rtd_sup_raise(rtd_sup_t *s, const uint32_t fault)
{
    s->faults |= fault;
    if (s->state == RTD_SUP_DISABLED) {
        return;
    }
    /* No torque flows in INIT, so there is nothing to stop under control: disable. */
    const int disable = (fault & RTD_FAULT__DISABLING) != 0 || s->state == RTD_SUP_INIT;
    if (s->state == RTD_SUP_SOFT_STOP && !disable) {
        return;
    }
    if (s->first_fault == 0) {
        s->first_fault = fault;
    }
    s->hold = 0;
    s->entering = 0;
    set_state(s, disable ? RTD_SUP_DISABLED : RTD_SUP_SOFT_STOP);
}

/* An operator reset: from SOFT_STOP or DISABLED back to INIT with the faults cleared (this
 * period counts towards the fresh ones INIT needs), refused (counted) in any other state. */
static void operator_reset(rtd_sup_t *s, const rtd_sup_events_t *ev)
{
    if (s->state == RTD_SUP_SOFT_STOP || s->state == RTD_SUP_DISABLED) {
        set_state(s, RTD_SUP_INIT);
        s->faults = 0;
        s->first_fault = 0;
        s->consec_miss = 0;
        s->consec_tx = 0;
        s->consec_overrun = 0;
        s->fresh_run = ev->all_fresh ? 1 : 0; /* this period counts towards the 10 */
        s->resets++;
    } else {
        s->resets_refused++;
    }
}

/* Faults that act in every state (rows 16, 19, 20, 14, 15; operator requests). */
static uint32_t faults_of_events(const rtd_sup_events_t *ev)
{
    uint32_t f = 0;
    if (ev->link_down) f |= RTD_FAULT_LINK_DOWN;
    if (ev->bus_off) f |= RTD_FAULT_BUS_OFF;
    if (ev->disable) f |= RTD_FAULT_DISABLE_REQ;
    if (ev->stop) f |= RTD_FAULT_STOP_REQ;
    if (ev->drive_fault) f |= RTD_FAULT_DRIVE;
    if (ev->over_temp) f |= RTD_FAULT_OVERTEMP;
    if (ev->pos_fault) f |= RTD_FAULT_POSITION;
    if (ev->vel_fault) f |= RTD_FAULT_VELOCITY;
    return f;
}

/* Faults of a running loop (rows 2-4, 18, 21), from the counts of periods in a row: in INIT
 * they only delay the start, since missing replies there are what row 25 waits out. */
static uint32_t faults_of_counts(const rtd_sup_t *s, const rtd_sup_params_t *p)
{
    if (s->state == RTD_SUP_INIT) {
        return 0;
    }
    uint32_t f = 0;
    if (s->consec_miss >= p->miss_disable) {
        f |= RTD_FAULT_SILENT;
    } else if (s->consec_miss >= p->miss_stop) {
        f |= RTD_FAULT_MISSING;
    }
    if (s->consec_tx >= p->txfail_disable) {
        f |= RTD_FAULT_TX_LONG;
    } else if (s->consec_tx >= p->txfail_stop) {
        f |= RTD_FAULT_TX;
    }
    if (s->consec_overrun >= p->overrun_stop) {
        f |= RTD_FAULT_OVERRUN;
    }
    return f;
}

/* INIT: RUN (entering, the ramp at 0) after fresh_needed fresh periods in a row whose polls
 * went out. */
static void init_step(rtd_sup_t *s, const rtd_sup_params_t *p, const rtd_sup_events_t *ev)
{
    if (ev->tx_refused) {
        s->fresh_run = 0; /* the polls did not go out */
    }
    if (s->fresh_run >= p->fresh_needed) {
        set_state(s, RTD_SUP_RUN);
        s->entering = 1;
        s->ramp = rtd_zero();
    }
}

/* RUN: a period with a joint missing holds; a fresh one advances the ramp by dt / ramp_s. */
static void run_step(rtd_sup_t *s, const rtd_sup_params_t *p, const rtd_sup_events_t *ev, const rtd_real_t dt)
{
    if (!ev->all_fresh) {
        s->hold = 1; /* row 1: fewer than miss_stop missing periods */
    } else if (rtd_le(p->ramp_s, rtd_zero())) {
        s->ramp = rtd_one();
    } else {
        s->ramp = rtd_min(rtd_one(), rtd_add(s->ramp, rtd_div(dt, p->ramp_s)));
    }
}

void rtd_sup_step(rtd_sup_t *s, const rtd_sup_params_t *p, const rtd_sup_events_t *ev, const rtd_real_t dt)
{
    s->hold = 0;
    s->entering = 0;
    s->consec_miss = count(s->consec_miss, !ev->all_fresh);
    s->fresh_run = count(s->fresh_run, ev->all_fresh);
    s->consec_tx = count(s->consec_tx, ev->tx_refused);
    s->consec_overrun = count(s->consec_overrun, ev->overrun);

    if (ev->reset) {
        operator_reset(s, ev);
    }
    const uint32_t f = faults_of_events(ev) | faults_of_counts(s, p);
    if (f) {
        rtd_sup_raise(s, f);
    }

    /* SOFT_STOP and DISABLED only latch (above). */
    if (s->state == RTD_SUP_INIT) {
        init_step(s, p, ev);
    } else if (s->state == RTD_SUP_RUN) {
        run_step(s, p, ev, dt);
    }
}

const char *rtd_sup_state_name(const rtd_sup_state_t state)
{
    switch (state) {
    case RTD_SUP_INIT: return "INIT";
    case RTD_SUP_RUN: return "RUN";
    case RTD_SUP_SOFT_STOP: return "SOFT_STOP";
    case RTD_SUP_DISABLED: return "DISABLED";
    }
    return "?";
}

const char *rtd_sup_fault_name(const uint32_t fault)
{
    switch (fault) {
    case 0: return "none";
#define RTD_FAULT_CASE_(bit, name)                                                                 \
    case bit: return name;
        RTD_FAULT_LIST(RTD_FAULT_CASE_)
#undef RTD_FAULT_CASE_
    default: return "?";
    }
}
