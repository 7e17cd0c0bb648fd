/*
 * rtd-sim-lcm - the simulated arm on LCM: joint commands in, joint states out (one plant period
 * per command message, or with --lockstep one per period of the clock kept with rtd-ctl
 * --lockstep). The CAN simulator's plant and drives, without a bus.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/lcmio.h"
#include "rtd/models.h"
#include "rtd/lockstep.h"
#include "sim/events.h"
#include "sim/lcm/sim_lcm.h"
#include "sim/sim_config.h"

static const char USAGE[] =
    "usage: rtd-sim-lcm [--config FILE | --model arm5|2link] [--q0 Q1,Q2,...] [--period-ms MS] [--url URL]\n"
    "                   [--log FILE] [--silent FROM:TO] [--duration S] [--idle-exit S]\n"
    "                   [--lockstep [--clock NAME] [--watchdog S] [--at 'T [lcm=N] CMD']... [--coast S]]\n"
    "  Receives rtd.joint_command_t on " RTD_LCM_CH_JOINT_COMMAND " (a command whose seq and utime are not\n"
    "  newer than the last one's is stale and not applied), applies it to the emulated drives,\n"
    "  advances the plant one period (default 1 ms) and publishes rtd.joint_state_t on\n"
    "  " RTD_LCM_CH_JOINT_STATE ".\n"
    "  --config FILE     the controller's configuration: its robot (urdf = FILE, read at start-up, or\n"
    "                    model = NAME), rate (the period) and home pose (each joint's 'home' key)\n"
    "  --model NAME      without --config: a compiled-in model, arm5 or 2link, from q = 0\n"
    "  --q0 Q1,Q2,...    initial joint positions, rad or m (default: the configuration's home pose)\n"
    "  --silent FROM:TO  no replies (and commands not applied) for simulated FROM <= t < TO s\n"
    "  --duration S      stop after S simulated seconds (0: never)\n"
    "  --idle-exit S     stop after S wall-clock seconds without a command (default 10; 0: never;\n"
    "                    not with --lockstep, whose watchdog does that)\n"
    "  --log FILE        one line per command received (time, seq, per joint kind p v kp kd t_ff),\n"
    "                    and '# T event: CMD' for each --at event run\n"
    "  --lockstep        keep the run's virtual clock with rtd-ctl --transport lcm --lockstep over a\n"
    "                    local clock channel (rtd/lockstep.h): per TICK, wait until every command\n"
    "                    datagram it counts has arrived, apply the newest command of the period,\n"
    "                    advance the plant to the tick's time, run the events due, publish the state\n"
    "                    (unless --silent), answer with a TOCK; no wall-clock deadline\n"
    "  --clock NAME      the clock channel (default " RTD_LS_DEFAULT_CLOCK "; '@': abstract, local to the\n"
    "                    network namespace)\n"
    "  --watchdog S      lockstep: give up (exit 4) when the controller has not connected, sent its\n"
    "                    tick or let its commands arrive for S s of wall time (default 5)\n"
    "  --at 'T [lcm=N] CMD'  lockstep: run the shell command CMD when the simulated time reaches T s,\n"
    "                    with the controller waiting (repeatable); lcm=N: CMD sends N LCM commands\n"
    "                    that rtd-ctl must have handled before its next period\n"
    "  --coast S         lockstep: after the controller closes the clock, go on S s of simulated time\n"
    "                    without it (its drives' watchdog takes over), then exit 0\n";

static volatile sig_atomic_t stop;
static rtd_sim_lcm_t sim;
static int64_t last_cmd_ns;

/* Every command is answered, in order (lockstep), even when several arrived at once. */
static void on_command(void *ctx, rtd_lcm_joint_t *tr)
{
    (void)ctx;
    last_cmd_ns = rtd_lcm_now_ns();
    if (rtd_sim_lcm_on_command(&sim, &tr->cmd)) {
        rtd_joint_state_t st;
        rtd_sim_lcm_state(&sim, &st);
        (void)!rtd_lcm_joint_send_state(tr, &st); /* a failure counts in tr->diag.tx_fail: a missing reply */
    }
}
static void on_signal(int sig) { (void)sig; stop = 1; }

/* --lockstep: the clocked run's parts (sim/events.h). */
static rtd_lcm_joint_t tr;
static int cmd_fresh; /* a fresh command arrived in this period: the newest is in tr.cmd */
static int reply_due;

static int commands_in(void *ctx, const rtd_ls_msg_t *tick)
{
    (void)ctx;
    cmd_fresh |= rtd_lcm_joint_poll(&tr, 0);
    return tr.diag.rx_arrived >= tick->frames[0]; /* stale and rejected ones came too */
}

static void wait_commands(void *ctx)
{
    (void)ctx;
    (void)rtd_lcm_udpm_wait(&tr.sock, 100);
}

static void apply_and_step(void *ctx, const double t_end)
{
    (void)ctx;
    if (cmd_fresh)
        rtd_sim_lcm_apply(&sim, &tr.cmd);
    cmd_fresh = 0;
    reply_due = rtd_sim_lcm_count_reply(&sim, rtd_sim_lcm_step(&sim, t_end - sim.plant.t));
    sim.plant.t = t_end; /* the tick's time exactly: no rounding drift over a long run */
}

static void publish_state(void *ctx, rtd_ls_msg_t *tock)
{
    (void)ctx;
    if (reply_due) {
        rtd_joint_state_t st;
        rtd_sim_lcm_state(&sim, &st);
        (void)!rtd_lcm_joint_send_state(&tr, &st); /* a refused send is not counted: never waited for */
    }
    tock->frames[0] = tr.diag.tx_msgs;
}

static void coast_period(void *ctx)
{
    (void)ctx;
    (void)rtd_sim_lcm_step(&sim, sim.period);
}

static int parse_double(const char *opt, const char *s, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(s, &end);
    if (errno || end == s || *end) {
        fprintf(stderr, "rtd-sim-lcm: %s: '%s' is not a number\n", opt, s);
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    const rtd_model_t *model = &rtd_model_arm5;
    double q0[RTD_MAX_JOINTS] = { 0 };
    int have_q0 = 0;
    double period_ms = 1.0, duration = 0, idle_exit = 10, silent_from = 0, silent_to = 0;
    const char *url = NULL, *log_path = NULL, *q0_text = NULL;
    int lockstep = 0;
    const char *clock = RTD_LS_DEFAULT_CLOCK;
    double watchdog = RTD_LS_DEFAULT_WATCHDOG_S, coast = 0;
    static rtd_sim_events_t events;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(USAGE, stdout);
            return 0;
        } else if (!strcmp(a, "--model") && v) {
            i++;
            if (!strcmp(v, "arm5"))
                model = &rtd_model_arm5;
            else if (!strcmp(v, "2link") || !strcmp(v, "lecture_2link"))
                model = &rtd_model_lecture_2link;
            else {
                fprintf(stderr, "rtd-sim-lcm: --model: unknown model '%s' (arm5, 2link)\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--config") && v) {
            static rtd_sim_config_t sc;
            char err[1500];
            if (rtd_sim_config_load(argv[++i], &sc, err, sizeof err)) {
                fprintf(stderr, "rtd-sim-lcm: %s\n", err);
                return 2;
            }
            model = sc.model;
            period_ms = sc.period * 1e3;
            for (int j = 0; j < model->n; j++)
                q0[j] = sc.q0[j];
            have_q0 = 1;
        } else if (!strcmp(a, "--q0") && v) {
            q0_text = argv[++i];
        } else if (!strcmp(a, "--period-ms") && v) {
            if (parse_double(a, argv[++i], &period_ms) || !(period_ms > 0 && period_ms <= 100)) {
                fprintf(stderr, "rtd-sim-lcm: --period-ms must be in (0, 100]\n");
                return 2;
            }
        } else if (!strcmp(a, "--duration") && v) {
            if (parse_double(a, argv[++i], &duration) || duration < 0)
                return 2;
        } else if (!strcmp(a, "--idle-exit") && v) {
            if (parse_double(a, argv[++i], &idle_exit) || idle_exit < 0)
                return 2;
        } else if (!strcmp(a, "--url") && v) {
            url = argv[++i];
        } else if (!strcmp(a, "--log") && v) {
            log_path = argv[++i];
        } else if (!strcmp(a, "--lockstep")) {
            lockstep = 1;
        } else if (!strcmp(a, "--clock") && v) {
            clock = argv[++i];
        } else if (!strcmp(a, "--watchdog") && v) {
            if (parse_double(a, argv[++i], &watchdog) || !(watchdog >= 0.1 && watchdog <= 3600)) {
                fprintf(stderr, "rtd-sim-lcm: --watchdog must be in [0.1, 3600] s\n");
                return 2;
            }
        } else if (!strcmp(a, "--at") && v) {
            if (rtd_sim_event_parse(&events, "rtd-sim-lcm", argv[++i]))
                return 2;
        } else if (!strcmp(a, "--coast") && v) {
            if (parse_double(a, argv[++i], &coast) || !(coast >= 0 && coast <= 1e4)) {
                fprintf(stderr, "rtd-sim-lcm: --coast must be in [0, 10000] s\n");
                return 2;
            }
        } else if (!strcmp(a, "--silent") && v) {
            i++;
            if (sscanf(v, "%lf:%lf", &silent_from, &silent_to) != 2 || !(silent_from < silent_to)) {
                fprintf(stderr, "rtd-sim-lcm: --silent: '%s' is not FROM:TO with FROM < TO (seconds)\n", v);
                return 2;
            }
        } else {
            fprintf(stderr, "rtd-sim-lcm: unknown or incomplete option '%s'\n%s", a, USAGE);
            return 2;
        }
    }
    if (q0_text) {
        const char *p = q0_text;
        for (int j = 0; j < model->n; j++) {
            char *end;
            q0[j] = strtod(p, &end);
            if (end == p || (j + 1 < model->n && *end != ',') || (j + 1 == model->n && *end)) {
                fprintf(stderr, "rtd-sim-lcm: --q0: need %d comma-separated numbers for model %s, got '%s'\n",
                        model->n, model->name, q0_text);
                return 2;
            }
            p = end + 1;
        }
        have_q0 = 1;
        rtd_sim_warn_q0("rtd-sim-lcm", model, q0);
    }
    if (events.n && !lockstep) {
        fprintf(stderr, "rtd-sim-lcm: --at needs --lockstep (events happen in simulated time)\n");
        return 2;
    }
    rtd_sim_lcm_init(&sim, model, have_q0 ? q0 : NULL, period_ms * 1e-3);
    sim.silent_from = silent_from;
    sim.silent_to = silent_to;
    if (log_path) {
        sim.log = fopen(log_path, "w");
        if (!sim.log) {
            fprintf(stderr, "rtd-sim-lcm: --log %s: %s\n", log_path, strerror(errno));
            return 1;
        }
    }
    const rtd_err_t e = rtd_lcm_joint_open(&tr, url, model->n, 1);
    if (e != RTD_OK) {
        fprintf(stderr, "rtd-sim-lcm: %s\n", rtd_err_str(e));
        return 1;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    fprintf(stderr, "rtd-sim-lcm: model %s (%d joints), %s %.3f ms, LCM %s\n", model->name, model->n,
            lockstep ? "lockstep clock, period" : "one period per command,", period_ms, url ? url : "default URL");
    int status = 0;
    if (lockstep) {
        const rtd_sim_clocked_t run = { .prog = "rtd-sim-lcm", .clock = clock, .watchdog_s = watchdog,
                                        .duration_s = duration > 0 ? duration : INFINITY, .coast_s = coast,
                                        .stop = &stop, .inputs = "let the command datagrams its tick counts arrive",
                                        .events = &events, .log = sim.log, .t = &sim.plant.t,
                                        .inputs_in = commands_in, .wait_inputs = wait_commands,
                                        .advance = apply_and_step, .reply = publish_state, .coast_step = coast_period };
        status = rtd_sim_clocked_run(&run);
    }
    last_cmd_ns = rtd_lcm_now_ns();
    tr.on_msg = on_command;
    while (!lockstep && !stop) {
        rtd_lcm_joint_poll(&tr, 100);
        if (duration > 0 && sim.plant.t >= duration)
            break;
        if (idle_exit > 0 && rtd_lcm_now_ns() - last_cmd_ns > (int64_t)(idle_exit * 1e9)) {
            fprintf(stderr, "rtd-sim-lcm: no command for %.1f s: exiting\n", idle_exit);
            break;
        }
    }
    fprintf(stderr,
            "rtd-sim-lcm: t = %.3f s, %llu commands, %llu replies, %llu silenced, %u rejected messages, %u stale "
            "(not newer than the last command: not applied)\n",
            sim.plant.t, (unsigned long long)sim.commands, (unsigned long long)sim.replies,
            (unsigned long long)sim.silenced, tr.diag.rx_bad, tr.diag.rx_stale);
    if (sim.log)
        fclose(sim.log);
    rtd_lcm_joint_close(&tr);
    return status;
}
