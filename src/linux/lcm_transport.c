/* The LCM joint transport as an rtd_transport_t (rtd/linux/lcm_transport.h). */
#include "rtd/linux/lcm_transport.h"

#include <string.h>

static rtd_err_t lt_open(void *self)
{
    rtd_lcm_transport_t *t = self;
    const rtd_err_t e = rtd_lcm_joint_open(&t->j, t->url, t->n, 0);
    if (e == RTD_OK && t->rx_budget > 0)
        t->j.rx_budget = t->rx_budget;
    return e;
}

static void lt_receive(void *self, rtd_ctl_fb_t *fb, const int n, rtd_bus_status_t *st)
{
    rtd_lcm_transport_t *t = self;
    (void)n;
    if (rtd_lcm_joint_poll(&t->j, 0))
        rtd_lcm_joint_to_fb(&t->j, fb);
    st->link_down = 0;
    st->bus_off = 0;
    st->error_passive = 0;
}

static int lt_send(void *self, const rtd_ctl_cmd_t *cmd, const int n)
{
    rtd_lcm_transport_t *t = self;
    rtd_lcm_joint_from_cmd(cmd, n, &t->msg);
    int frames = 0;
    for (int j = 0; j < n; j++)
        frames += cmd[j].kind != RTD_CMD_NONE;
    if (frames == 0)
        return 0;
    return rtd_lcm_joint_send_cmd(&t->j, &t->msg) == RTD_OK ? 0 : frames;
}

static int64_t lt_stamp(void *self)
{
    (void)self;
    return rtd_lcm_stamp_ns();
}

static void lt_close(void *self)
{
    rtd_lcm_transport_t *t = self;
    rtd_lcm_joint_close(&t->j);
}

const rtd_transport_ops_t rtd_lcm_transport_ops = { "lcm", lt_open, lt_receive, lt_send, lt_stamp, lt_close };
