/*
 * ctl_config.h - the configuration file of rtd-ctl: one plain-text file, read once at start-up.
 *
 * Format: lines of `key = value`, `# comments` (whole lines or after a value), blank lines, and
 * section headers:
 *   (top)                  the loop: model, rate, controller, scheduling, transport
 *   [supervisor]           the fault table's numbers
 *   [joint NAME]           one per joint of the model (NAME as in the model table): its bus and
 *                          CAN ids, drive ranges, gains, limits (defaults: the model's table)
 *   [trajectory]           `waypoint = q1 q2 ... qn` lines, run in order once the arm is up
 * Every key, its meaning, unit and default: rtd-ctl --help-config (the table in ctl_config.c).
 * Errors name the file, the line and the key ("arm.conf:12: key 'kp': not a number: '1O'");
 * unknown sections and keys, repeated keys, bad values, joints the model does not have and
 * joints without a section are all rejected.
 *
 * Memory: rtd_ctl_config_t holds everything (no heap). Not thread-safe (start-up only).
 */
#ifndef RTD_CTL_CONFIG_H
#define RTD_CTL_CONFIG_H

#include <stddef.h>
#include <stdint.h>

#include "rtd/can.h"
#include "rtd/ctl.h"
#include "rtd/mit.h"

/* The models linked into the program, chosen by name. */
typedef struct {
    const char *name;
    const rtd_model_t *model;
} rtd_ctl_model_entry_t;

typedef struct {
    const rtd_model_t *model;
    rtd_ctl_params_t params;
    int rate_hz;
    int priority;              /* SCHED_FIFO priority, 0 none */
    int cpu;                   /* -1 none */
    double duration_s;         /* 0: until SIGINT / SIGTERM */
    int stop_ms;               /* controlled stop on exit before disabling, ms */
    uint32_t bitrate;          /* bit/s of every bus, for the load report */
    int load_warn_pct, load_max_pct; /* worst-case bus load: warn, refuse */
    int debias;                /* undo the wire format's truncation bias (rtd_mit_transport_t) */
    rtd_mit_joint_t joints[RTD_MAX_JOINTS];
    char bus[RTD_CAN_MAX_BUSES][RTD_CAN_IFNAME_MAX];
    int n_bus;
    rtd_real_t wp[RTD_TRAJ_MAX_WP * RTD_MAX_JOINTS];
    int n_wp;
} rtd_ctl_config_t;

/* Parse text (the contents of the file called `path`, for messages). Returns 0, or -1 with a
 * message of the form "PATH:LINE: key 'KEY': what is wrong" in err. */
int rtd_ctl_config_parse(const char *path, const char *text, const rtd_ctl_model_entry_t *models, int n_models,
                         rtd_ctl_config_t *cfg, char *err, size_t errlen);

/* Read and parse the file. */
int rtd_ctl_config_load(const char *path, const rtd_ctl_model_entry_t *models, int n_models, rtd_ctl_config_t *cfg,
                        char *err, size_t errlen);

/* Print every key with its section, unit, default and meaning. */
void rtd_ctl_config_help(void *file);

#endif /* RTD_CTL_CONFIG_H */
