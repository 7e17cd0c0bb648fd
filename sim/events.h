/*
 * sim/events.h - what the simulators (rtd-sim on CAN, rtd-sim-lcm on LCM) share in lockstep
 * (rtd/linux/lockstep.h): events in simulated time and their side of the clock channel. Hosted C.
 *
 * Events (--at 'T [lcm=N] CMD'): the shell command CMD runs when the plant's time reaches T s,
 * while the controller waits for its period to end, so a signal, a bus going down or a command
 * sent from outside lands in the same period in every run; lcm=N says CMD sends N LCM commands
 * that the controller must have handled before its next period (the TOCK's cmds).
 *
 * The clocked run (rtd_sim_clocked_run): listen on the clock, accept the controller (watchdog),
 * then per TICK: wait until the inputs the tick counts have arrived (the program's inputs_in),
 * apply them and advance the plant to the tick's time (advance), run the events due, send the
 * replies and fill the TOCK's per-bus counts (reply), send the TOCK with the events' LCM
 * commands. At the controller's EOF, coast_s of simulated time without it (coast_step, events
 * still run), then the run ends with 0. A watchdog (wall time) that runs out ends it with
 * RTD_LS_EXIT_PEER and a message naming the wait: the connection, the tick, or the inputs.
 * One owner; no allocation.
 */
#ifndef RTD_SIM_EVENTS_H
#define RTD_SIM_EVENTS_H

#include <signal.h>
#include <stdio.h>

#include "rtd/linux/lockstep.h"

#define RTD_SIM_MAX_EVENTS 32

typedef struct {
    double t;        /* simulated s */
    int lcm;         /* LCM commands CMD sends to the controller */
    char cmd[400];
    int done;
} rtd_sim_event_t;

typedef struct {
    rtd_sim_event_t e[RTD_SIM_MAX_EVENTS];
    int n;
} rtd_sim_events_t;

/* Parse one --at value into ev; 0, or -1 with a message on stderr that names prog. */
int rtd_sim_event_parse(rtd_sim_events_t *ev, const char *prog, const char *v);
/* Run every event not yet run that is due by time t (in the order given), each noted in log
 * ("# T event: CMD") if not NULL; a command's non-zero status is reported on stderr. Returns
 * the LCM commands they sent. */
int rtd_sim_events_run(rtd_sim_events_t *ev, const char *prog, double t, FILE *log);

typedef struct {
    const char *prog;        /* the program's name, in messages */
    const char *clock;       /* the clock channel's name */
    double watchdog_s, duration_s, coast_s; /* duration_s: stop at this plant time (INFINITY: never) */
    volatile sig_atomic_t *stop; /* set by a signal: the run ends with 0 */
    const char *inputs;      /* what inputs_in waits for, in the watchdog's message */
    rtd_sim_events_t *events;
    FILE *log;               /* where events are noted, or NULL */
    const double *t;         /* the plant's time, s */
    void *ctx;
    /* read what waits; 1 when every input the tick counts has arrived */
    int (*inputs_in)(void *ctx, const rtd_ls_msg_t *tick);
    /* sleep until an input may be waiting (100 ms at most) */
    void (*wait_inputs)(void *ctx);
    /* apply the period's inputs, advance the plant to t_end */
    void (*advance)(void *ctx, double t_end);
    /* send the replies due; fill tock->frames with the cumulative counts the controller receives */
    void (*reply)(void *ctx, rtd_ls_msg_t *tock);
    /* the controller is gone: one period of simulated time without it */
    void (*coast_step)(void *ctx);
} rtd_sim_clocked_t;

/* The lockstep run; returns the program's exit status (0, 1 when the controller's descriptor
 * could not be had, 2 when the clock could not be listened on, RTD_LS_EXIT_PEER). */
int rtd_sim_clocked_run(const rtd_sim_clocked_t *c);

#endif
