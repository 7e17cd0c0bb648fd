/*
 * rtd/linux/config.h - the configuration file of rtd-ctl and the simulators: one plain-text file,
 * read once at start-up.
 *
 * Format: lines of `key = value`, `# comments` (whole lines or after a value), blank lines, and
 * section headers:
 *   (top)                  the robot, the loop: rate, controller, scheduling, transport
 *   [supervisor]           the fault table's numbers
 *   [joint NAME]           one per moving joint of the model (NAME as in the model table, for a
 *                          URDF the joint's URDF name): its bus and CAN ids, drive ranges, gains,
 *                          limits (defaults: the model's), home pose
 *   [trajectory]           `waypoint = q1 q2 ... qn` lines, run in order once the arm is up
 * Every key, its meaning, unit and default: rtd-ctl --help-config (the table in ctl_config.c).
 * Errors name the file, the line and the key ("arm.conf:12: key 'kp': not a number: '1O'");
 * unknown sections and keys, repeated keys, bad values, joints the model does not have and
 * joints without a section are all rejected.
 *
 * The robot: exactly one of `model = NAME` (a table compiled into the program, one of `models`)
 * and `urdf = FILE` (read at start-up by rtd/urdf.h; FILE is relative to the configuration's
 * folder unless absolute; `lock = J[=V],...` fixes joints, `tip = LINK` names the tool frame's
 * link). The loader's error or warnings carry the URDF's FILE:LINE after the configuration's
 * FILE:LINE:key. A limit the model does not know (RTD_LINK_POS_UNKNOWN, qd_max or tau_max 0) must
 * be given in the joint's section, else the file is refused naming the section and the key.
 * Each joint's `home` (default 0) must lie inside its position limits.
 *
 * Memory: rtd_ctl_config_t holds everything but a URDF model, which the load allocates once
 * (rtd_urdf_load) and rtd_ctl_config_free releases; nothing after start-up. Not thread-safe
 * (start-up only).
 */
#ifndef RTD_LINUX_CONFIG_H
#define RTD_LINUX_CONFIG_H

#include <stddef.h>
#include <stdint.h>

#include "rtd/linux/can.h"
#include "rtd/ctl.h"
#include "rtd/mit.h"
#include "rtd/urdf.h"

/* The models linked into the program, chosen by name. */
typedef struct {
    const char *name;
    const rtd_model_t *model;
} rtd_ctl_model_entry_t;

#define RTD_CTL_MAX_WARN 16
#define RTD_CTL_MAX_LOCKS 64 /* lock = entries */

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
    /* the robot's source: a compiled-in table (urdf NULL) or a URDF loaded at start-up */
    rtd_urdf_t *urdf;          /* owned: rtd_ctl_config_free */
    char urdf_path[1024];      /* the file as opened (resolved against the configuration's folder) */
    double home[RTD_MAX_JOINTS]; /* rad (m): each joint's home key; the simulators start there */
    /* what the configuration is accepted with but should be looked at ("FILE:LINE: key 'K': ...") */
    char warning[RTD_CTL_MAX_WARN][800];
    int n_warning;             /* may exceed RTD_CTL_MAX_WARN: the rest are counted, not kept */
} rtd_ctl_config_t;

/* Parse text (the contents of the file called `path`, for messages and for resolving `urdf`).
 * Returns 0, or -1 with a message of the form "PATH:LINE: key 'KEY': what is wrong" in err (and
 * nothing kept). cfg is overwritten: free an earlier parse into it first. */
int rtd_ctl_config_parse(const char *path, const char *text, const rtd_ctl_model_entry_t *models, int n_models,
                         rtd_ctl_config_t *cfg, char *err, size_t errlen);

/* Release what a parse kept (the URDF model); cfg is then empty. Safe on a zeroed or freed cfg. */
void rtd_ctl_config_free(rtd_ctl_config_t *cfg);

/* Read and parse the file. */
int rtd_ctl_config_load(const char *path, const rtd_ctl_model_entry_t *models, int n_models, rtd_ctl_config_t *cfg,
                        char *err, size_t errlen);

/* For the tests: every key's default as rtd_ctl_config_help prints it, against the value cfg (a
 * parse of a file that gives no optional key; joint keys: the first joint's) holds. 0, or -1 with
 * the first key that differs named in msg. */
int rtd_ctl_config_defaults_differ(rtd_ctl_config_t *cfg, char *msg, size_t len);

/* Print every key with its section, unit, default and meaning. */
void rtd_ctl_config_help(void *file);

/* The models linked into the program (rtd-ctl, rtd-sim, rtd-sim-lcm and the tools that share
 * their configuration): a table generated by mk/ctl.mk from the project's model list
 * (BENCH_MODELS: the hand-written tables and the ones generated from URDF). */
extern const rtd_ctl_model_entry_t rtd_ctl_models[];
extern const int rtd_ctl_n_models;

#endif /* RTD_LINUX_CONFIG_H */
