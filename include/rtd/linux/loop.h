/*
 * rtd/linux/loop.h - the periodic control loop on Linux (src/linux/loop.c). Not for the core.
 *
 * Each period k, released at t_k = t_0 + k T by clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME):
 *   1. wake; wake-up latency = now - t_k; the true dt = now - the previous wake-up;
 *   2. receive every reply (rtd_transport_t.receive, non-blocking);
 *   3. rtd_ctl_step (compute time is measured around it alone);
 *   4. read the transport's clock, then send (non-blocking); receive-to-send latency = from
 *      before 2 to after 4;
 *   5. the next release is t_{k+1}; if the period's work ended at or after it, the period
 *      overran: it is counted and the next release is the first boundary t_0 + m T still in the
 *      future (the boundaries in between are skipped, counted, never caught up in a burst), and
 *      the late period's true dt reaches the step, which counts it and stops after 3 in a row.
 * Period jitter is |actual interval between wake-ups - T|.
 * Inside a period: no allocation, no blocking call, no stdio; the statistics are fixed
 * histograms (rtd/tstats.h). Everything is allocated and touched before the first period
 * (rtd_loop_prepare: mlockall when allowed, a pre-faulted stack, one warm-up step on a scratch
 * copy of nothing: the step's working set is the caller's context, written by rtd_ctl_init).
 *
 * The clock is a seam (rtd_clock_t): rtd_clock_sys is the real one; tests drive a simulated
 * clock to make overruns happen exactly when they want.
 * Thread safety: one loop per thread; stop_flag may be set from a signal handler.
 */
#ifndef RTD_LOOP_H
#define RTD_LOOP_H

#include <signal.h>
#include <stdint.h>

#include "rtd/ctl.h"
#include "rtd/transport.h"
#include "rtd/tstats.h"

typedef struct {
    int64_t (*now_ns)(void *ctx);                 /* CLOCK_MONOTONIC */
    void (*sleep_until)(void *ctx, int64_t t_ns); /* absolute, CLOCK_MONOTONIC */
    void *ctx;
} rtd_clock_t;

extern const rtd_clock_t rtd_clock_sys;

/* What the process got (rtd_rt_setup). */
typedef struct {
    int want_fifo;          /* the priority asked for, 0 for none */
    int fifo_priority;      /* SCHED_FIFO priority obtained, 0 if not */
    int fifo_errno;         /* why not (0 if obtained or not asked) */
    int mlocked;            /* mlockall(MCL_CURRENT | MCL_FUTURE) succeeded */
    int mlock_errno;
    int cpu;                /* CPU pinned to, -1 for none */
    int cpu_errno;
    char kernel[128];       /* uname -r -v */
    char preempt[32];       /* PREEMPT_RT, PREEMPT, PREEMPT_DYNAMIC, ... or "unknown" */
} rtd_rt_report_t;

/* Ask for SCHED_FIFO at `priority` (0: leave the policy), one malloc arena for all threads
 * (M_ARENA_MAX 1: no per-thread arena reserved under MCL_FUTURE), mlockall, pin to cpu (-1: no),
 * and pre-fault `stack_bytes` of stack. Never fails: the report says what was obtained. */
void rtd_rt_setup(int priority, int cpu, int stack_bytes, rtd_rt_report_t *rep);

typedef struct {
    rtd_tstats_t wake;      /* wake-up latency, ns */
    rtd_tstats_t compute;   /* rtd_ctl_step alone, ns */
    rtd_tstats_t rx_to_tx;  /* from before receive to after send, ns */
    rtd_tstats_t jitter;    /* |interval - T|, ns */
    uint64_t periods;
    uint64_t overruns;      /* periods whose work ended at or after the next release */
    uint64_t skipped;       /* release boundaries skipped because of them */
    uint64_t overrun_run_max; /* longest run of overrunning periods in a row */
    uint64_t tx_refused;    /* frames refused by the transport */
    int64_t first_ns, last_ns;
} rtd_loop_stats_t;

/* A hook the program runs after each step, inside the period: it may set the next period's
 * requests (a trajectory, reset, stop, disable) in *next_in. It must not block or allocate. */
typedef void (*rtd_loop_hook_t)(void *ctx, const rtd_ctl_t *ctl, rtd_ctl_in_t *next_in);

typedef struct {
    rtd_ctl_t *ctl;
    rtd_transport_t tr;
    rtd_clock_t clk;
    int64_t period_ns;
    volatile sig_atomic_t *stop;  /* the loop ends when *stop becomes non-zero (may be NULL) */
    rtd_loop_hook_t hook;
    void *hook_ctx;
    /* working state */
    rtd_ctl_fb_t fb[RTD_MAX_JOINTS];
    rtd_ctl_cmd_t cmd[RTD_MAX_JOINTS];
    rtd_ctl_in_t in;
    rtd_loop_stats_t st;
    int64_t release_ns, prev_wake_ns, t0_ns;
    uint64_t overrun_run;
} rtd_loop_t;

/* Zero the statistics and the buffers (touching them), set the first release one period from
 * now. */
void rtd_loop_prepare(rtd_loop_t *L);

/* Run until *stop or max_periods (0: no limit). */
void rtd_loop_run(rtd_loop_t *L, uint64_t max_periods);

#endif /* RTD_LOOP_H */
