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

#include "rtd/linux/lcmio.h"
#include "rtd/models.h"
#include "rtd/linux/lockstep.h"
#include "rtd/linux/opts.h"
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
    "  --period-ms MS    the plant's period, ms, in (0, 100] (default 1, or the configuration's rate)\n"
    "  --url URL         the LCM URL, udpm:// (default: $LCM_DEFAULT_URL, else\n"
    "                    " RTD_LCM_DEFAULT_URL ")\n"
    "  --silent FROM:TO  no replies (and commands not applied) for simulated FROM <= t < TO s\n"
    "  --duration S      stop after S simulated seconds (0: never)\n"
    "  --idle-exit S     stop after S wall-clock seconds without a command (default 10; 0: never;\n"
    "                    not with --lockstep, whose watchdog does that)\n"
    "  --log FILE        one line per command received (time, seq, per joint kind p v kp kd t_ff),\n"
    "                    and '# T event: CMD' for each --at event run\n"
    "  --lockstep        keep the run's virtual clock with rtd-ctl --transport lcm --lockstep over a\n"
    "                    local clock channel (rtd/linux/lockstep.h): per TICK, wait until every command\n"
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
    "                    without it (its drives' watchdog takes over), then exit 0\n"
    "  -h, --help        this text\n";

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

/* ---------------------------------------------------------------- the command line */
/* What the command line asks for (USAGE). */
typedef struct {
    const rtd_model_t *model;
    double q0[RTD_MAX_JOINTS];
    int have_q0;           /* q0 is the start pose (else: q = 0) */
    double period_ms, duration, idle_exit, silent_from, silent_to, watchdog, coast;
    const char *url, *log_path, *q0_text, *clock;
    int lockstep;
} options_t;

/* What a step of main returns to say that the program goes on (else: its exit status). */
enum { GO_ON = RTD_OPTS_GO_ON };

static rtd_sim_events_t events; /* --at */

static int opt_model(void *ctx, const char *v)
{
    options_t *o = ctx;
    if (!strcmp(v, "arm5"))
        o->model = &rtd_model_arm5;
    else if (!strcmp(v, "2link") || !strcmp(v, "lecture_2link"))
        o->model = &rtd_model_lecture_2link;
    else {
        fprintf(stderr, "rtd-sim-lcm: --model: unknown model '%s' (arm5, 2link)\n", v);
        return -1;
    }
    return 0;
}

/* --config, read where it stands: the model, the period and the start pose; a later --model or
 * --period-ms overrides its part, a later --config all of it (--q0, read after the options,
 * overrides the pose wherever it stands). */
static int opt_config(void *ctx, const char *v)
{
    options_t *o = ctx;
    static rtd_sim_config_t sc;
    char err[1500];
    if (rtd_sim_config_load(v, &sc, err, sizeof err)) {
        fprintf(stderr, "rtd-sim-lcm: %s\n", err);
        return -1;
    }
    o->model = sc.model;
    o->period_ms = sc.period * 1e3;
    for (int j = 0; j < o->model->n; j++)
        o->q0[j] = sc.q0[j];
    o->have_q0 = 1;
    return 0;
}

static int opt_at(void *ctx, const char *v)
{
    (void)ctx;
    return rtd_sim_event_parse(&events, "rtd-sim-lcm", v);
}

static int opt_silent(void *ctx, const char *v)
{
    options_t *o = ctx;
    if (sscanf(v, "%lf:%lf", &o->silent_from, &o->silent_to) != 2 || !(o->silent_from < o->silent_to)) {
        fprintf(stderr, "rtd-sim-lcm: --silent: '%s' is not FROM:TO with FROM < TO (seconds)\n", v);
        return -1;
    }
    return 0;
}

static int print_usage(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    fputs(USAGE, stdout);
    return 0;
}

/* The command line into o, options in the order given (a --config is read where it stands); no
 * reordering: the first word that is not an option ends them, and is refused. GO_ON, or the exit
 * status (0 after --help, 2 for a bad command line). */
static int parse_options(int argc, char **argv, options_t *o)
{
    *o = (options_t){ .model = &rtd_model_arm5, .period_ms = 1.0, .idle_exit = 10, .clock = RTD_LS_DEFAULT_CLOCK,
                      .watchdog = RTD_LS_DEFAULT_WATCHDOG_S };
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_usage },
        { "model", RTD_OPT_CALL, .call = opt_model },
        { "config", RTD_OPT_CALL, .call = opt_config },
        { "q0", RTD_OPT_TEXT, .text = &o->q0_text },
        { "period-ms", RTD_OPT_NUM, .num = &o->period_ms, .lo = 1e-6, .hi = 100, .what = "is not a period in ms (0..100]" },
        { "duration", RTD_OPT_NUM, .num = &o->duration, .lo = 0, .hi = 1e12, .what = "is not a number of seconds >= 0" },
        { "idle-exit", RTD_OPT_NUM, .num = &o->idle_exit, .lo = 0, .hi = 1e12, .what = "is not a number of seconds >= 0" },
        { "url", RTD_OPT_TEXT, .text = &o->url },
        { "log", RTD_OPT_TEXT, .text = &o->log_path },
        { "lockstep", RTD_OPT_SET, .flag = &o->lockstep, .set = 1 },
        { "clock", RTD_OPT_TEXT, .text = &o->clock },
        { "watchdog", RTD_OPT_NUM, .num = &o->watchdog, .lo = 0.1, .hi = 3600,
          .what = "is not a number of seconds (0.1..3600)" },
        { "at", RTD_OPT_CALL, .call = opt_at },
        { "coast", RTD_OPT_NUM, .num = &o->coast, .lo = 0, .hi = 1e4, .what = "is not a number of seconds (0..10000)" },
        { "silent", RTD_OPT_CALL, .call = opt_silent },
    };
    return rtd_opts_parse("rtd-sim-lcm", table, (int)(sizeof table / sizeof table[0]), argc, argv, o, NULL);
}

/* --q0 for the model the options chose: its start pose (warned of outside the limits). */
static int parse_q0(options_t *o)
{
    const rtd_model_t *model = o->model;
    const char *p = o->q0_text;
    for (int j = 0; j < model->n; j++) {
        char *end;
        o->q0[j] = strtod(p, &end);
        if (end == p || (j + 1 < model->n && *end != ',') || (j + 1 == model->n && *end)) {
            fprintf(stderr, "rtd-sim-lcm: --q0: need %d comma-separated numbers for model %s, got '%s'\n",
                    model->n, model->name, o->q0_text);
            return -1;
        }
        p = end + 1;
    }
    o->have_q0 = 1;
    rtd_sim_warn_q0("rtd-sim-lcm", model, o->q0);
    return 0;
}

/* What the options cannot say one at a time: --q0 for the model, --at with --lockstep. GO_ON,
 * or the exit status. */
static int check_options(options_t *o)
{
    if (o->q0_text && parse_q0(o))
        return 2;
    if (events.n && !o->lockstep) {
        fprintf(stderr, "rtd-sim-lcm: --at needs --lockstep (events happen in simulated time)\n");
        return 2;
    }
    return GO_ON;
}

/* ---------------------------------------------------------------- set-up */
/* The plant and drives, the command log and the transport; GO_ON, or the exit status. */
static int set_up(const options_t *o)
{
    rtd_sim_lcm_init(&sim, o->model, o->have_q0 ? o->q0 : NULL, o->period_ms * 1e-3);
    sim.silent_from = o->silent_from;
    sim.silent_to = o->silent_to;
    if (o->log_path) {
        sim.log = fopen(o->log_path, "w");
        if (!sim.log) {
            fprintf(stderr, "rtd-sim-lcm: --log %s: %s\n", o->log_path, strerror(errno));
            return 1;
        }
    }
    const rtd_err_t e = rtd_lcm_joint_open(&tr, o->url, o->model->n, 1);
    if (e != RTD_OK) {
        fprintf(stderr, "rtd-sim-lcm: %s\n", rtd_linux_err_str(e));
        return 1;
    }
    return GO_ON;
}

/* ---------------------------------------------------------------- the run */
/* Lockstep: the clocked run (sim/events.h) with this program's parts; its exit status. */
static int run_lockstep(const options_t *o)
{
    const rtd_sim_clocked_t run = { .prog = "rtd-sim-lcm", .clock = o->clock, .watchdog_s = o->watchdog,
                                    .duration_s = o->duration > 0 ? o->duration : INFINITY, .coast_s = o->coast,
                                    .stop = &stop, .inputs = "let the command datagrams its tick counts arrive",
                                    .events = &events, .log = sim.log, .t = &sim.plant.t,
                                    .inputs_in = commands_in, .wait_inputs = wait_commands,
                                    .advance = apply_and_step, .reply = publish_state, .coast_step = coast_period };
    return rtd_sim_clocked_run(&run);
}

/* One plant period per command (on_command), until the duration is over, no command came for
 * --idle-exit s or a signal arrives. */
static void run_per_command(const options_t *o)
{
    last_cmd_ns = rtd_lcm_now_ns();
    tr.on_msg = on_command;
    while (!stop) {
        rtd_lcm_joint_poll(&tr, 100);
        if (o->duration > 0 && sim.plant.t >= o->duration)
            break;
        if (o->idle_exit > 0 && rtd_lcm_now_ns() - last_cmd_ns > (int64_t)(o->idle_exit * 1e9)) {
            fprintf(stderr, "rtd-sim-lcm: no command for %.1f s: exiting\n", o->idle_exit);
            break;
        }
    }
}

/* The run after the banner; its exit status. */
static int run(const options_t *o)
{
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    fprintf(stderr, "rtd-sim-lcm: model %s (%d joints), %s %.3f ms, LCM %s\n", o->model->name, o->model->n,
            o->lockstep ? "lockstep clock, period" : "one period per command,", o->period_ms,
            o->url ? o->url : "default URL");
    if (o->lockstep)
        return run_lockstep(o);
    run_per_command(o);
    return 0;
}

/* ---------------------------------------------------------------- the end */
/* What the run did, on stderr; the log and the transport closed. */
static void finish(void)
{
    fprintf(stderr,
            "rtd-sim-lcm: t = %.3f s, %llu commands, %llu replies, %llu silenced, %u rejected messages, %u stale "
            "(not newer than the last command: not applied)\n",
            sim.plant.t, (unsigned long long)sim.commands, (unsigned long long)sim.replies,
            (unsigned long long)sim.silenced, tr.diag.rx_bad, tr.diag.rx_stale);
    if (sim.log)
        fclose(sim.log);
    rtd_lcm_joint_close(&tr);
}

int main(int argc, char **argv)
{
    options_t o;
    int status = parse_options(argc, argv, &o);
    if (status == GO_ON)
        status = check_options(&o);
    if (status == GO_ON)
        status = set_up(&o);
    if (status != GO_ON)
        return status;
    status = run(&o);
    finish();
    return status;
}
