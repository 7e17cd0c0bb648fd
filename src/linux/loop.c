/* The periodic loop, the real clock and the real-time set-up (rtd/linux/loop.h). */
#define _GNU_SOURCE
#include <errno.h>
#include <malloc.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/utsname.h>
#include <time.h>

#include "rtd/linux/loop.h"

static int64_t sys_now(void *ctx)
{
    (void)ctx;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* Returns early on a signal (EINTR): the loop then checks its stop flag and sleeps again. */
static void sys_sleep_until(void *ctx, const int64_t t_ns)
{
    (void)ctx;
    struct timespec ts = { .tv_sec = (time_t)(t_ns / 1000000000), .tv_nsec = (long)(t_ns % 1000000000) };
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
}

const rtd_clock_t rtd_clock_sys = { sys_now, sys_sleep_until, NULL };

/* Touch up to 512 KiB of stack below this frame so that the loop never faults a stack page
 * in (with mlockall(MCL_FUTURE) the pages then stay). */
#define PREFAULT_MAX (512 * 1024)
__attribute__((noinline)) static void prefault_stack(const int bytes)
{
    volatile unsigned char buf[PREFAULT_MAX];
    const size_t n = bytes < 0 ? 0 : (size_t)bytes > sizeof buf ? sizeof buf : (size_t)bytes;
    for (size_t k = 0; k < n; k += 4096) {
        buf[sizeof buf - 1 - k] = 0;
    }
}

void rtd_rt_setup(const int priority, const int cpu, const int stack_bytes, rtd_rt_report_t *rep)
{
    memset(rep, 0, sizeof *rep);
    rep->cpu = -1;
    rep->want_fifo = priority;
    if (priority > 0) {
        struct sched_param sp = { .sched_priority = priority };
        if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
            rep->fifo_priority = priority;
        } else {
            rep->fifo_errno = errno;
        }
    }
    /* One malloc arena for every thread: glibc gives a thread's first allocation an arena of its
     * own, 64 MiB of address space reserved, which MCL_FUTURE counts as locked (and which fails
     * under a small RLIMIT_MEMLOCK). liblcm's first publish allocates in the monitor's thread. */
    mallopt(M_ARENA_MAX, 1);
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        rep->mlocked = 1;
    } else {
        rep->mlock_errno = errno;
    }
    if (cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(cpu, &set);
        if (sched_setaffinity(0, sizeof set, &set) == 0) {
            rep->cpu = cpu;
        } else {
            rep->cpu_errno = errno;
        }
    }
    prefault_stack(stack_bytes);
    struct utsname u;
    if (uname(&u) == 0) {
        size_t lr = strlen(u.release);
        if (lr > 60) lr = 60;
        memcpy(rep->kernel, u.release, lr);
        rep->kernel[lr] = ' ';
        size_t lv = strlen(u.version);
        if (lv > sizeof rep->kernel - lr - 2) lv = sizeof rep->kernel - lr - 2;
        memcpy(rep->kernel + lr + 1, u.version, lv);
        rep->kernel[lr + 1 + lv] = 0;
    }
    FILE *f = fopen("/sys/kernel/realtime", "r");
    int rt = 0;
    if (f) {
        rt = fgetc(f) == '1';
        fclose(f);
    }
    const char *p = rt || strstr(rep->kernel, "PREEMPT_RT") ? "PREEMPT_RT"
                    : strstr(rep->kernel, "PREEMPT_DYNAMIC") ? "PREEMPT_DYNAMIC"
                    : strstr(rep->kernel, "PREEMPT") ? "PREEMPT"
                                                     : "unknown";
    size_t lp = strlen(p);
    if (lp > sizeof rep->preempt - 1) lp = sizeof rep->preempt - 1;
    memcpy(rep->preempt, p, lp);
    rep->preempt[lp] = 0;
}

void rtd_loop_prepare(rtd_loop_t *L)
{
    memset(&L->st, 0, sizeof L->st);
    rtd_tstats_reset(&L->st.wake);
    rtd_tstats_reset(&L->st.compute);
    rtd_tstats_reset(&L->st.rx_to_tx);
    rtd_tstats_reset(&L->st.jitter);
    memset(L->fb, 0, sizeof L->fb);
    memset(L->cmd, 0, sizeof L->cmd);
    memset(&L->in, 0, sizeof L->in);
    L->in.fb = L->fb;
    L->overrun_run = 0;
    L->prev_wake_ns = 0;
    L->t0_ns = L->clk.now_ns(L->clk.ctx) + L->period_ns;
    L->release_ns = L->t0_ns;
}

static uint64_t nonneg(const int64_t x) { return x > 0 ? (uint64_t)x : 0u; }

void rtd_loop_run(rtd_loop_t *L, const uint64_t max_periods)
{
    const int n = L->ctl->model->n;
    const int64_t T = L->period_ns;
    void *const self = L->tr.self;
    const rtd_transport_ops_t *const ops = L->tr.ops;
    int refused = 0;
    int64_t prev_tx = 0;
    while (!(L->stop && *L->stop) && (max_periods == 0 || L->st.periods < max_periods)) {
        int64_t t_wake = L->clk.now_ns(L->clk.ctx);
        while (t_wake < L->release_ns) { /* a signal may end the sleep early */
            L->clk.sleep_until(L->clk.ctx, L->release_ns);
            t_wake = L->clk.now_ns(L->clk.ctx);
            if (L->stop && *L->stop) {
                return;
            }
        }
        rtd_tstats_add(&L->st.wake, nonneg(t_wake - L->release_ns));
        const int64_t dt_ns = L->prev_wake_ns ? t_wake - L->prev_wake_ns : T;
        if (L->prev_wake_ns) {
            rtd_tstats_add(&L->st.jitter, dt_ns > T ? (uint64_t)(dt_ns - T) : (uint64_t)(T - dt_ns));
        } else {
            L->st.first_ns = t_wake;
        }
        L->prev_wake_ns = t_wake;

        rtd_bus_status_t bs = { 0 };
        ops->receive(self, L->fb, n, &bs);
        bs.tx_refused = (uint16_t)(refused > 0xFFFF ? 0xFFFF : refused);
        L->in.bus = bs;
        L->in.dt = rtd_from_double((double)dt_ns * 1e-9);
        L->in.prev_tx_ns = prev_tx;
        const int64_t t_c0 = L->clk.now_ns(L->clk.ctx);
        rtd_ctl_step(L->ctl, &L->in, L->cmd);
        const int64_t t_c1 = L->clk.now_ns(L->clk.ctx);
        L->in.wp = NULL;
        L->in.wp_count = 0;
        L->in.reset = L->in.stop = L->in.disable = 0;
        if (L->hook) {
            L->hook(L->hook_ctx, L->ctl, &L->in);
        }
        /* Stamped before the send: a reply to these commands can reach the kernel (and get its
         * timestamp) before send() returns, and must not be judged stale. */
        const int64_t tx_stamp = ops->stamp_ns(self);
        refused = ops->send(self, L->cmd, n);
        prev_tx = tx_stamp;
        const int64_t t_done = L->clk.now_ns(L->clk.ctx);
        L->st.tx_refused += (uint64_t)refused;
        rtd_tstats_add(&L->st.compute, nonneg(t_c1 - t_c0));
        rtd_tstats_add(&L->st.rx_to_tx, nonneg(t_done - t_wake));
        L->st.periods++;
        L->st.last_ns = t_done;

        L->release_ns += T;
        if (t_done >= L->release_ns) { /* overrun: skip to the next boundary in the future */
            const int64_t missed = (t_done - L->release_ns) / T + 1;
            L->st.overruns++;
            L->st.skipped += (uint64_t)missed;
            L->release_ns += missed * T;
            L->overrun_run++;
            if (L->overrun_run > L->st.overrun_run_max) {
                L->st.overrun_run_max = L->overrun_run;
            }
        } else {
            L->overrun_run = 0;
        }
    }
}
