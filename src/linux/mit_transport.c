/* MIT frames on SocketCAN as an rtd_transport_t (rtd/linux/mit_transport.h). */
#include <time.h>

#include "rtd/linux/mit_transport.h"

static rtd_err_t mt_open(void *self)
{
    rtd_mit_transport_t *t = self;
    int bad;
    rtd_err_t err = rtd_mit_config_check(t->joints, t->n, &bad);
    if (err != RTD_OK) {
        return err;
    }
    rtd_mit_transport_reset(t);
    if (t->rx_budget <= 0) {
        t->rx_budget = 4 * t->n + 16;
    }
    return rtd_can_open_mit(&t->can, t->ifnames, t->n_bus, t->joints, t->n, t->ops, t->ops_ctx);
}

static int64_t mt_stamp(void *self)
{
    (void)self;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

void rtd_mit_transport_reset(rtd_mit_transport_t *t)
{
    for (int j = 0; j < t->n; j++) {
        rtd_mit_unwrap_reset(&t->unwrap[j]);
        t->carry[j] = rtd_zero();
    }
}

int rtd_mit_transport_take(rtd_mit_transport_t *t, const rtd_can_frame_t *f, rtd_ctl_fb_t *fb, const int n,
                           const int64_t now_ns)
{
    rtd_mit_reply_t r;
    const int j = rtd_mit_decode_reply(t->joints, t->n, f, &r, &t->diag);
    if (j < 0 || j >= n) {
        return -1;
    }
    fb[j].q = rtd_mit_unwrap(&t->unwrap[j], &t->joints[j], r.p_raw);
    if (t->debias) {
        const rtd_real_t q_code = r.q;
        rtd_mit_centre_reply(&t->joints[j], &r);
        fb[j].q = rtd_add(fb[j].q, rtd_sub(r.q, q_code));
    }
    fb[j].qd = r.qd;
    fb[j].tau = r.tau;
    fb[j].has_temp = r.has_status;
    fb[j].temp_c = rtd_from_double((double)r.temp_c);
    fb[j].err = r.has_status ? r.error_code : 0;
    fb[j].rx_ns = r.timestamp_ns ? r.timestamp_ns : now_ns;
    fb[j].seq++;
    return j;
}

static void mt_receive(void *self, rtd_ctl_fb_t *fb, const int n, rtd_bus_status_t *st)
{
    rtd_mit_transport_t *t = self;
    int budget = t->rx_budget;
    while (budget > 0) {
        const int ask = budget < RTD_MIT_RX_BATCH ? budget : RTD_MIT_RX_BATCH;
        const int got = rtd_can_recv(&t->can, t->rx, ask);
        if (got <= 0) {
            break;
        }
        budget -= got;
        const int64_t now = mt_stamp(self);
        for (int k = 0; k < got; k++) {
            (void)rtd_mit_transport_take(t, &t->rx[k], fb, n, now);
        }
        if (got < ask) {
            break; /* every bus had nothing left: asking again would cost an empty read per bus */
        }
    }
    if (budget <= 0) {
        t->rx_budget_hit++;
    }
    for (int b = 0; b < t->can.n_bus; b++) {
        const rtd_can_state_t s = t->can.bus[b].state;
        if (s == RTD_CAN_STATE_DOWN) st->link_down = 1;
        if (s == RTD_CAN_STATE_BUS_OFF) st->bus_off = 1;
        if (s == RTD_CAN_STATE_PASSIVE) st->error_passive = 1;
    }
}

int rtd_mit_transport_pack(rtd_mit_transport_t *t, const rtd_ctl_cmd_t *cmd, const int n)
{
    int m = 0;
    for (int j = 0; j < n && j < t->n; j++) {
        switch (cmd[j].kind) {
        case RTD_CMD_SET: {
            const rtd_mit_cmd_t c = { cmd[j].p_des, cmd[j].v_des, cmd[j].kp, cmd[j].kd, cmd[j].t_ff };
            if (t->debias) { /* the carry assumes the frame gets there; one refused costs < 1 LSB once */
                rtd_mit_pack_cmd_carry(&t->joints[j], &c, &t->carry[j], &t->tx[m++], &t->diag);
            } else {
                rtd_mit_pack_cmd(&t->joints[j], &c, &t->tx[m++], &t->diag);
            }
            break;
        }
        case RTD_CMD_ENTER:
            t->carry[j] = rtd_zero();
            rtd_mit_pack_special(&t->joints[j], RTD_MIT_ENTER_MOTOR_MODE, &t->tx[m++]);
            break;
        case RTD_CMD_EXIT:
            t->carry[j] = rtd_zero();
            rtd_mit_pack_special(&t->joints[j], RTD_MIT_EXIT_MOTOR_MODE, &t->tx[m++]);
            break;
        default:
            break;
        }
    }
    return m;
}

static int mt_send(void *self, const rtd_ctl_cmd_t *cmd, const int n)
{
    rtd_mit_transport_t *t = self;
    const int m = rtd_mit_transport_pack(t, cmd, n);
    if (m == 0) {
        return 0;
    }
    const int sent = rtd_can_send(&t->can, t->tx, m, t->tx_status);
    return m - sent;
}

static void mt_close(void *self)
{
    rtd_mit_transport_t *t = self;
    rtd_can_close(&t->can);
}

const rtd_transport_ops_t rtd_mit_transport_ops = { "mit-socketcan", mt_open, mt_receive, mt_send, mt_stamp, mt_close };
