/*
 * sim/sim_config.h - what rtd-sim takes from the controller's configuration file: the model,
 * the joint-to-bus map with each drive's ranges, the bus interfaces, the rate, the start pose.
 */
#ifndef RTD_SIM_CONFIG_H
#define RTD_SIM_CONFIG_H

#include <stddef.h>

#include "rtd/linux/can.h"
#include "rtd/mit.h"
#include "rtd/model.h"

typedef struct {
    const rtd_model_t *model;
    rtd_mit_joint_t joints[RTD_MAX_JOINTS];
    int n_bus;
    char ifname[RTD_CAN_MAX_BUSES][RTD_CAN_IFNAME_MAX];
    double q0[RTD_MAX_JOINTS];  /* the configuration's home pose (each joint's home key) */
    double period; /* s */
} rtd_sim_config_t;

/* Read the configuration; 0, or -1 with a message naming file, line and key in err. Its
 * warnings (a URDF's) go to stderr. */
int rtd_sim_config_load(const char *path, rtd_sim_config_t *cfg, char *err, size_t errlen);

/* A start pose given on the command line (--q0) outside a joint's position limits is allowed (a
 * test of the controller's position fault starts there) but said on stderr, one line a joint,
 * as "PROG: warning: --q0: ...". Returns how many joints are outside. */
int rtd_sim_warn_q0(const char *prog, const rtd_model_t *model, const double *q0);

#endif
