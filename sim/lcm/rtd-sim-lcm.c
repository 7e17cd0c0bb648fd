/*
 * rtd-sim-lcm - the simulated arm on LCM: joint commands in, joint states out (lockstep: one
 * plant period per command message). The CAN simulator's plant and drives, without a bus.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/lcmio.h"
#include "rtd/models.h"
#include "sim/lcm/sim_lcm.h"
#include "sim/sim_config.h"

static const char USAGE[] =
    "usage: rtd-sim-lcm [--config FILE | --model arm5|2link] [--q0 Q1,Q2,...] [--period-ms MS] [--url URL]\n"
    "                   [--log FILE] [--silent FROM:TO] [--duration S] [--idle-exit S]\n"
    "  Receives rtd.joint_command_t on " RTD_LCM_CH_JOINT_COMMAND " (a command whose seq and utime are not\n"
    "  newer than the last one's is stale and not applied), applies it to the emulated drives,\n"
    "  advances the plant one period (default 1 ms) and publishes rtd.joint_state_t on\n"
    "  " RTD_LCM_CH_JOINT_STATE ".\n"
    "  --config FILE     the controller's configuration: its model, rate (the period) and q0\n"
    "  --silent FROM:TO  no replies (and commands not applied) for simulated FROM <= t < TO s\n"
    "  --duration S      stop after S simulated seconds (0: never)\n"
    "  --idle-exit S     stop after S wall-clock seconds without a command (default 10; 0: never)\n"
    "  --log FILE        one line per command received (time, seq, per joint kind p v kp kd t_ff)\n";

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
    double q0[RTD_MAX_LINKS] = { 0 };
    int have_q0 = 0;
    double period_ms = 1.0, duration = 0, idle_exit = 10, silent_from = 0, silent_to = 0;
    const char *url = NULL, *log_path = NULL, *q0_text = NULL;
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
            char err[600];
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
    static rtd_lcm_joint_t tr;
    const rtd_err_t e = rtd_lcm_joint_open(&tr, url, model->n, 1);
    if (e != RTD_OK) {
        fprintf(stderr, "rtd-sim-lcm: %s\n", rtd_err_str(e));
        return 1;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    fprintf(stderr, "rtd-sim-lcm: model %s (%d joints), lockstep %.3f ms, LCM %s\n", model->name, model->n, period_ms,
            url ? url : "default URL");
    last_cmd_ns = rtd_lcm_now_ns();
    tr.on_msg = on_command;
    while (!stop) {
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
    return 0;
}
