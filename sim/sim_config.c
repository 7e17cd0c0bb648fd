/* rtd-sim reads the controller's configuration through the controller's own parser: one file,
 * one meaning, on both ends of the bus. The model (a URDF's too) lives in `ctl` until exit. */
#define _GNU_SOURCE /* program_invocation_short_name */
#include "sim_config.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "rtd/linux/config.h"

int rtd_sim_config_load(const char *path, rtd_sim_config_t *cfg, char *err, size_t errlen)
{
    static rtd_ctl_config_t ctl;
    if (rtd_ctl_config_load(path, rtd_ctl_models, rtd_ctl_n_models, &ctl, err, errlen)) {
        return -1;
    }
    memset(cfg, 0, sizeof *cfg);
    cfg->model = ctl.model;
    memcpy(cfg->joints, ctl.joints, sizeof cfg->joints);
    cfg->n_bus = ctl.n_bus;
    for (int b = 0; b < ctl.n_bus; b++) {
        snprintf(cfg->ifname[b], sizeof cfg->ifname[b], "%s", ctl.bus[b]);
    }
    cfg->period = 1.0 / ctl.rate_hz;
    for (int j = 0; j < ctl.model->n; j++) cfg->q0[j] = ctl.home[j];
    for (int k = 0; k < ctl.n_warning && k < RTD_CTL_MAX_WARN; k++) {
        fprintf(stderr, "%s: warning: %s\n", program_invocation_short_name, ctl.warning[k]);
    }
    if (ctl.n_warning > RTD_CTL_MAX_WARN) {
        fprintf(stderr, "%s: warning: and %d more\n", program_invocation_short_name, ctl.n_warning - RTD_CTL_MAX_WARN);
    }
    return 0;
}

int rtd_sim_warn_q0(const char *prog, const rtd_model_t *model, const double *q0)
{
    int outside = 0;
    for (int j = 0; j < model->n; j++) {
        const rtd_link_t *L = &model->links[j];
        if (L->flags & (RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN)) continue;
        const double lo = rtd_to_double(L->q_min), hi = rtd_to_double(L->q_max);
        if (q0[j] < lo || q0[j] > hi) {
            fprintf(stderr, "%s: warning: --q0: joint %s starts at %g, outside its limits [%g, %g]: the controller will see a "
                    "position fault\n", prog, L->name ? L->name : "?", q0[j], lo, hi);
            outside++;
        }
    }
    return outside;
}
