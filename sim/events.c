/* Events in simulated time and the simulators' side of the lockstep clock (sim/events.h). */
#define _GNU_SOURCE
#include "sim/events.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* T of 'T [lcm=N] CMD' into e->t; what follows its blanks, or NULL when T is no time >= 0
 * followed by a blank. */
static const char *parse_event_time(rtd_sim_event_t *e, const char *v)
{
    char *end;
    errno = 0;
    e->t = strtod(v, &end);
    if (end == v || errno || !isfinite(e->t) || e->t < 0 || (*end != ' ' && *end != '\t')) {
        return NULL;
    }
    return end + strspn(end, " \t");
}

/* The lcm=N at p, if there is one, into e->lcm (else 0); what follows its blanks, or NULL when N
 * is no count 0..1000 followed by a blank. */
static const char *parse_event_lcm(rtd_sim_event_t *e, const char *p)
{
    e->lcm = 0;
    if (strncmp(p, "lcm=", 4) != 0) return p;
    char *end;
    const long k = strtol(p + 4, &end, 10);
    if (end == p + 4 || k < 0 || k > 1000 || (*end != ' ' && *end != '\t')) {
        return NULL;
    }
    e->lcm = (int)k;
    return end + strspn(end, " \t");
}

int rtd_sim_event_parse(rtd_sim_events_t *ev, const char *prog, const char *v)
{
    if (ev->n >= RTD_SIM_MAX_EVENTS) {
        fprintf(stderr, "%s: more than %d --at options\n", prog, RTD_SIM_MAX_EVENTS);
        return -1;
    }
    rtd_sim_event_t *e = &ev->e[ev->n];
    const char *p = parse_event_time(e, v);
    if (!p) {
        fprintf(stderr, "%s: --at '%s': expected 'T [lcm=N] CMD' with T a time in s >= 0\n", prog, v);
        return -1;
    }
    p = parse_event_lcm(e, p);
    if (!p) {
        fprintf(stderr, "%s: --at '%s': lcm=N needs a count 0..1000 and then the command\n", prog, v);
        return -1;
    }
    if (!*p || strlen(p) >= sizeof e->cmd) {
        fprintf(stderr, "%s: --at '%s': %s\n", prog, v, *p ? "the command is too long" : "no command");
        return -1;
    }
    strcpy(e->cmd, p);
    e->done = 0;
    ev->n++;
    return 0;
}

int rtd_sim_events_run(rtd_sim_events_t *ev, const char *prog, const double t, FILE *log)
{
    int lcm = 0;
    for (int k = 0; k < ev->n; k++) {
        rtd_sim_event_t *e = &ev->e[k];
        if (e->done || e->t > t + 1e-9) continue;
        e->done = 1;
        if (log) {
            fprintf(log, "# %.6f event: %s\n", t, e->cmd);
            fflush(log);
        }
        const int rc = system(e->cmd);
        if (rc != 0) fprintf(stderr, "%s: --at %.6f '%s': exit status %d\n", prog, e->t, e->cmd, rc);
        lcm += e->lcm;
    }
    return lcm;
}

/* The watchdog: 1 (and why, on stderr) when the controller has made no progress for
 * watchdog_s of wall time since `since`. */
static int overdue(const rtd_sim_clocked_t *c, const double since, const uint64_t period, const char *what)
{
    if (rtd_ls_wall_s() - since <= c->watchdog_s) return 0;
    fprintf(stderr, "%s: lockstep: period %llu: the controller has not %s for %g s (wall time)\n", c->prog,
            (unsigned long long)period, what, c->watchdog_s);
    return 1;
}

/* Listen on the clock and wait for the controller, the watchdog's wall time at most: its
 * descriptor, or -1 with the run's exit status in *status (0 when a signal came first). */
static int accept_controller(const rtd_sim_clocked_t *c, int *status)
{
    char err[300];
    const int lfd = rtd_ls_listen(c->clock, err, sizeof err);
    if (lfd < 0) {
        fprintf(stderr, "%s: --lockstep: %s\n", c->prog, err);
        *status = 2;
        return -1;
    }
    fprintf(stderr, "%s: lockstep clock %s: waiting for the controller (watchdog %g s)\n", c->prog, c->clock,
            c->watchdog_s);
    int fd = -2;
    const double t_listen = rtd_ls_wall_s();
    while (fd == -2 && !*c->stop) {
        fd = rtd_ls_accept(lfd, 100);
        if (fd == -2 && rtd_ls_wall_s() - t_listen > c->watchdog_s) {
            fprintf(stderr, "%s: lockstep: no controller connected to %s within %g s (wall time)\n", c->prog, c->clock,
                    c->watchdog_s);
            close(lfd);
            *status = RTD_LS_EXIT_PEER;
            return -1;
        }
    }
    close(lfd);
    if (fd < 0) *status = *c->stop ? 0 : 1;
    return fd;
}

/* What a step of the clocked run ends in, when not the end of the run (then: its exit status). */
enum { NEXT_PERIOD = -1, CONTROLLER_GONE = -2 };

/* The tick of `period` into m (the controller's inputs wait in their sockets until it says how
 * many): NEXT_PERIOD, CONTROLLER_GONE when it closed the clock, or the run's exit status. */
static int wait_tick(const rtd_sim_clocked_t *c, const int fd, const uint64_t period, rtd_ls_msg_t *m)
{
    const double since = rtd_ls_wall_s();
    int r;
    while ((r = rtd_ls_recv(fd, m)) == 0) {
        if (*c->stop) return 0;
        if (overdue(c, since, period, "sent its tick")) return RTD_LS_EXIT_PEER;
        struct pollfd p = { fd, POLLIN, 0 };
        (void)poll(&p, 1, 100);
    }
    if (r == -1) return CONTROLLER_GONE; /* its run is over */
    if (r == -2 || m->kind != RTD_LS_TICK || m->period != period) {
        fprintf(stderr, "%s: lockstep: period %llu: not the tick expected on the clock channel\n", c->prog,
                (unsigned long long)period);
        return RTD_LS_EXIT_PEER;
    }
    return NEXT_PERIOD;
}

/* Every input the tick counts: NEXT_PERIOD once they have arrived, or the run's exit status. */
static int await_inputs(const rtd_sim_clocked_t *c, const rtd_ls_msg_t *tick, const uint64_t period)
{
    const double since = rtd_ls_wall_s();
    while (!c->inputs_in(c->ctx, tick)) {
        if (*c->stop) return 0;
        if (overdue(c, since, period, c->inputs)) return RTD_LS_EXIT_PEER;
        c->wait_inputs(c->ctx);
    }
    return NEXT_PERIOD;
}

/* One period: its tick, its inputs, the plant on to the tick's time, the events due, the replies
 * and the TOCK. NEXT_PERIOD, CONTROLLER_GONE, or the run's exit status (0 at the duration's end). */
static int run_period(const rtd_sim_clocked_t *c, const int fd, uint64_t *period, uint64_t *cmds)
{
    rtd_ls_msg_t m;
    int r = wait_tick(c, fd, *period, &m);
    if (r == NEXT_PERIOD) r = await_inputs(c, &m, *period);
    if (r != NEXT_PERIOD) return r;
    const double t_end = (double)m.t_ns * 1e-9;
    c->advance(c->ctx, t_end > *c->t ? t_end : *c->t);
    *cmds += (uint64_t)rtd_sim_events_run(c->events, c->prog, *c->t, c->log);
    rtd_ls_msg_t tock;
    memset(&tock, 0, sizeof tock);
    tock.kind = RTD_LS_TOCK;
    tock.period = (*period)++;
    c->reply(c->ctx, &tock);
    tock.cmds = *cmds;
    if (rtd_ls_send(fd, &tock) != 0) return CONTROLLER_GONE;
    return *c->t >= c->duration_s ? 0 : NEXT_PERIOD;
}

/* The controller is gone: its drives go on without it (their watchdog takes over). */
static void coast(const rtd_sim_clocked_t *c)
{
    for (const double t_stop = *c->t + c->coast_s; *c->t < t_stop - 1e-12 && !*c->stop;) {
        c->coast_step(c->ctx);
        (void)rtd_sim_events_run(c->events, c->prog, *c->t, c->log);
    }
}

int rtd_sim_clocked_run(const rtd_sim_clocked_t *c)
{
    int status;
    const int fd = accept_controller(c, &status);
    if (fd < 0) return status;
    uint64_t cmds = 0, period = 0;
    do {
        status = run_period(c, fd, &period, &cmds);
    } while (status == NEXT_PERIOD);
    if (status == CONTROLLER_GONE) {
        coast(c);
        status = 0;
    }
    close(fd);
    return status;
}
