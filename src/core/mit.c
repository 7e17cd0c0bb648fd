/* The MIT actuator protocol codec. The contract, the rounding rule and the decoder invariants
 * are in rtd/mit.h; the field layouts there drive both this file and tools/rtd-dbc. */
#include <stddef.h>
#include <stdint.h>

#include "rtd/mit.h"

/* Field positions in the 64-bit big-endian word of a frame: shift = 64 - msb_offset - bits. */
#define FIELD_ENUM(f, name, off, bits) CMD_##f##_SHIFT = 64 - (off) - (bits), CMD_##f##_BITS = (bits),
enum { RTD_MIT_CMD_LAYOUT(FIELD_ENUM) CMD_END_ = 0 };
#undef FIELD_ENUM
#define FIELD_ENUM(f, name, off, bits) REP_##f##_SHIFT = 64 - (off) - (bits), REP_##f##_BITS = (bits),
enum { RTD_MIT_REPLY_LAYOUT(FIELD_ENUM) REP_END_ = 0 };
#undef FIELD_ENUM

static void bump(uint32_t *const c)
{
    if (*c != UINT32_MAX) {
        (*c)++;
    }
}
#define COUNT(diag, field)             \
    do {                               \
        if ((diag) != NULL) {          \
            bump(&(diag)->field);      \
        }                              \
    } while (0)

static uint32_t umax_of(const unsigned bits) { return (1u << bits) - 1u; }

static uint64_t put(const uint64_t w, const uint32_t u, const int shift, const int bits)
{
    return w | ((uint64_t)(u & umax_of((unsigned)bits)) << shift);
}
static uint16_t get(const uint64_t w, const int shift, const int bits)
{
    return (uint16_t)((w >> shift) & umax_of((unsigned)bits));
}

static void word_to_frame(const uint64_t w, rtd_can_frame_t *const out, const uint8_t len)
{
    for (unsigned i = 0; i < RTD_CAN_MAX_DLEN; i++) {
        out->data[i] = (uint8_t)(i < len ? (w >> (56u - 8u * i)) & 0xFFu : 0u);
    }
    out->len = len;
}

/* Invariant 1 lives here: only data[0..len-1] are read, len already checked <= 8. */
static uint64_t frame_to_word(const rtd_can_frame_t *const f)
{
    uint64_t w = 0;
    for (unsigned i = 0; i < f->len && i < RTD_CAN_MAX_DLEN; i++) {
        w |= (uint64_t)f->data[i] << (56u - 8u * i);
    }
    return w;
}

static rtd_real_t apply_sign(const int8_t sign, const rtd_real_t x) { return sign < 0 ? rtd_neg(x) : x; }

static int range_ok(const rtd_real_t lo, const rtd_real_t hi)
{
    return rtd_isfinite(lo) && rtd_isfinite(hi) && rtd_lt(lo, hi);
}

/* ------------------------------------------------------------------------------ configuration */

rtd_err_t rtd_mit_joint_check(const rtd_mit_joint_t *const j)
{
    if (j == NULL) {
        return RTD_E_ARG;
    }
    const rtd_mit_range_t *const r = &j->range;
    if (j->can_id == 0 || j->can_id > RTD_CAN_SFF_MASK || j->reply_id > RTD_CAN_SFF_MASK ||
        j->bus >= RTD_CAN_MAX_BUSES ||
        (j->reply_len != RTD_MIT_REPLY_LEN_SHORT && j->reply_len != RTD_MIT_REPLY_LEN_LONG) ||
        (j->sign != 1 && j->sign != -1) || !rtd_isfinite(j->q_zero) || !range_ok(r->p_min, r->p_max) ||
        !range_ok(r->v_min, r->v_max) || !range_ok(r->t_min, r->t_max) || !range_ok(r->kp_min, r->kp_max) ||
        !range_ok(r->kd_min, r->kd_max) || rtd_lt(r->kp_min, rtd_zero()) || rtd_lt(r->kd_min, rtd_zero())) {
        return RTD_E_CAN_CONFIG;
    }
    return RTD_OK;
}

rtd_err_t rtd_mit_config_check(const rtd_mit_joint_t *const joints, const int n, int *const bad)
{
    if (bad != NULL) {
        *bad = -1;
    }
    if (joints == NULL || n < 1 || n > RTD_MIT_MAX_JOINTS) {
        return RTD_E_ARG;
    }
    for (int i = 0; i < n; i++) {
        const rtd_mit_joint_t *const a = &joints[i];
        rtd_err_t e = rtd_mit_joint_check(a);
        for (int k = 0; k < n && e == RTD_OK; k++) {
            const rtd_mit_joint_t *const b = &joints[k];
            if (b->bus != a->bus) {
                continue;
            }
            if (a->can_id == b->reply_id ||
                (k < i && (a->can_id == b->can_id ||
                           (a->reply_id == b->reply_id && (a->can_id & 0xFFu) == (b->can_id & 0xFFu))))) {
                e = RTD_E_CAN_CONFIG;
            }
        }
        if (e != RTD_OK) {
            if (bad != NULL) {
                *bad = i;
            }
            return e;
        }
    }
    return RTD_OK;
}

int rtd_mit_reply_ids(const rtd_mit_joint_t *const joints, const int n, const uint8_t bus, uint32_t *const ids,
                      const int max)
{
    int count = 0;
    for (int i = 0; i < n; i++) {
        if (joints[i].bus != bus) {
            continue;
        }
        int seen = 0;
        for (int k = 0; k < i; k++) {
            seen |= joints[k].bus == bus && joints[k].reply_id == joints[i].reply_id;
        }
        if (!seen) {
            if (count < max) {
                ids[count] = joints[i].reply_id;
            }
            count++;
        }
    }
    return count;
}

/* ------------------------------------------------------------------------------------ encode */

uint16_t rtd_mit_quantise(rtd_real_t x, const rtd_real_t lo, const rtd_real_t hi, const unsigned bits,
                          int *const clamped)
{
    const uint32_t umax = umax_of(bits);
    int c = 0;
    if (rtd_lt(x, lo)) {
        x = lo;
        c = 1;
    } else if (rtd_gt(x, hi)) {
        x = hi;
        c = 1;
    }
    if (clamped != NULL) {
        *clamped = c;
    }
#if defined(RTD_SCALAR_Q16)
    /* Q16.16 cannot hold (x - lo) (2^n - 1), up to 65535 for the position: the same formula on
     * the fixed-point integers (rtd_real_t is one here) in 64 bits, exact: the truncation of the
     * exact quotient, which the firmware's float computation matches except where its rounding
     * crosses a code boundary. */
    const int64_t above = (int64_t)x - (int64_t)lo, range = (int64_t)hi - (int64_t)lo;
    const int64_t u = above <= 0 ? 0 : above * (int64_t)umax / range;
#else
    /* The firmware's order of operations, (x - lo) * umax / span, so that the result is the
     * firmware's bit for bit in the same scalar. */
    const rtd_real_t scaled = rtd_div(rtd_mul(rtd_sub(x, lo), rtd_from_int((int32_t)umax)), rtd_sub(hi, lo));
    const int64_t u = rtd_gt(scaled, rtd_zero()) ? rtd_trunc(rtd_min(scaled, rtd_from_int((int32_t)umax))) : 0;
#endif
    return (uint16_t)(u > (int64_t)umax ? umax : (uint32_t)u); /* truncation */
}

rtd_real_t rtd_mit_dequantise(const uint32_t u, const rtd_real_t lo, const rtd_real_t hi, const unsigned bits)
{
    const rtd_real_t span = rtd_sub(hi, lo);
    const uint32_t umax = umax_of(bits);
    const uint32_t v = u > umax ? umax : u;
#if defined(RTD_SCALAR_Q16)
    /* u span would not fit: on the fixed-point integers in 64 bits, rounded to nearest once. */
    (void)span;
    const int64_t range = (int64_t)hi - (int64_t)lo;
    return (rtd_real_t)((int64_t)lo + ((int64_t)v * range + umax / 2u) / umax);
#else
    return rtd_add(rtd_div(rtd_mul(rtd_from_int((int32_t)v), span), rtd_from_int((int32_t)umax)), lo);
#endif
}

void rtd_mit_pack_raw_cmd(const rtd_mit_joint_t *const j, const rtd_mit_raw_cmd_t *const raw, rtd_can_frame_t *const out)
{
    uint64_t w = 0;
    w = put(w, raw->p, CMD_p_SHIFT, CMD_p_BITS);
    w = put(w, raw->v, CMD_v_SHIFT, CMD_v_BITS);
    w = put(w, raw->kp, CMD_kp_SHIFT, CMD_kp_BITS);
    w = put(w, raw->kd, CMD_kd_SHIFT, CMD_kd_BITS);
    w = put(w, raw->t, CMD_t_SHIFT, CMD_t_BITS);
    out->id = j->can_id;
    out->flags = 0;
    out->bus = j->bus;
    out->reserved = 0;
    out->timestamp_ns = 0;
    word_to_frame(w, out, RTD_MIT_CMD_LEN);
}

/* carry == NULL: each field quantised on its own. Otherwise the torque field also takes the
 * quantisation error of the position and velocity fields (times the gains as the drive will
 * decode them: exact, as that part does not depend on the drive's own q and qd) and the error
 * the torque field itself left last time, *carry; *carry then keeps this frame's error. The
 * field truncates, so without this every frame's torque is short by up to one LSB, half an LSB
 * on average, and v_des = 0 is not representable either (kd times half a velocity LSB). */
static void pack_cmd(const rtd_mit_joint_t *const j, const rtd_mit_cmd_t *const cmd, rtd_real_t *const carry,
                     rtd_can_frame_t *const out, rtd_mit_diag_t *const diag)
{
    const rtd_mit_range_t *const r = &j->range;
    rtd_real_t p = apply_sign(j->sign, rtd_sub(cmd->q, j->q_zero));
    rtd_real_t v = apply_sign(j->sign, cmd->qd);
    rtd_real_t kp = cmd->kp, kd = cmd->kd;
    rtd_real_t t = apply_sign(j->sign, cmd->tau);
    int finite = 1;
    if (!rtd_isfinite(p) || !rtd_isfinite(v) || !rtd_isfinite(kp) || !rtd_isfinite(kd) || !rtd_isfinite(t)) {
        COUNT(diag, tx_not_finite);
        finite = 0;
        p = rtd_zero();
        v = rtd_zero();
        kp = rtd_zero();
        kd = rtd_zero();
        t = rtd_zero();
    }
    int c[5];
    rtd_mit_raw_cmd_t raw;
    raw.p = rtd_mit_quantise(p, r->p_min, r->p_max, CMD_p_BITS, &c[0]);
    raw.v = rtd_mit_quantise(v, r->v_min, r->v_max, CMD_v_BITS, &c[1]);
    raw.kp = rtd_mit_quantise(kp, r->kp_min, r->kp_max, CMD_kp_BITS, &c[2]);
    raw.kd = rtd_mit_quantise(kd, r->kd_min, r->kd_max, CMD_kd_BITS, &c[3]);
    if (carry != NULL && finite) {
        const rtd_real_t kp_q = rtd_mit_dequantise(raw.kp, r->kp_min, r->kp_max, CMD_kp_BITS);
        const rtd_real_t kd_q = rtd_mit_dequantise(raw.kd, r->kd_min, r->kd_max, CMD_kd_BITS);
        if (!c[0]) {
            t = rtd_add(t, rtd_mul(kp_q, rtd_sub(p, rtd_mit_dequantise(raw.p, r->p_min, r->p_max, CMD_p_BITS))));
        }
        if (!c[1]) {
            t = rtd_add(t, rtd_mul(kd_q, rtd_sub(v, rtd_mit_dequantise(raw.v, r->v_min, r->v_max, CMD_v_BITS))));
        }
        t = rtd_add(t, *carry);
    }
    raw.t = rtd_mit_quantise(t, r->t_min, r->t_max, CMD_t_BITS, &c[4]);
    if (carry != NULL) {
        /* a clamped torque or a limp frame starts afresh: the error is not carried into it */
        *carry = finite && !c[4] ? rtd_sub(t, rtd_mit_dequantise(raw.t, r->t_min, r->t_max, CMD_t_BITS)) : rtd_zero();
    }
    for (int i = 0; i < 5; i++) {
        if (c[i]) {
            COUNT(diag, tx_clamped);
        }
    }
    rtd_mit_pack_raw_cmd(j, &raw, out);
}

void rtd_mit_pack_cmd(const rtd_mit_joint_t *const j, const rtd_mit_cmd_t *const cmd, rtd_can_frame_t *const out,
                      rtd_mit_diag_t *const diag)
{
    pack_cmd(j, cmd, NULL, out, diag);
}

void rtd_mit_pack_cmd_carry(const rtd_mit_joint_t *const j, const rtd_mit_cmd_t *const cmd, rtd_real_t *const carry,
                            rtd_can_frame_t *const out, rtd_mit_diag_t *const diag)
{
    pack_cmd(j, cmd, carry, out, diag);
}

static rtd_real_t half_lsb(const rtd_real_t lo, const rtd_real_t hi, const unsigned bits)
{
#if defined(RTD_SCALAR_Q16)
    /* 2 (2^16 - 1) is no Q16.16 number: on the integers, rounded to nearest */
    const int64_t range = (int64_t)hi - (int64_t)lo, d = 2 * (int64_t)umax_of(bits);
    return (rtd_real_t)((range + d / 2) / d);
#else
    return rtd_div(rtd_sub(hi, lo), rtd_from_int((int32_t)(2u * umax_of(bits))));
#endif
}

void rtd_mit_centre_reply(const rtd_mit_joint_t *const j, rtd_mit_reply_t *const r)
{
    const rtd_mit_range_t *const g = &j->range;
    r->q = rtd_add(r->q, apply_sign(j->sign, half_lsb(g->p_min, g->p_max, REP_p_BITS)));
    r->qd = rtd_add(r->qd, apply_sign(j->sign, half_lsb(g->v_min, g->v_max, REP_v_BITS)));
    r->tau = rtd_add(r->tau, apply_sign(j->sign, half_lsb(g->t_min, g->t_max, REP_t_BITS)));
}

void rtd_mit_pack_special(const rtd_mit_joint_t *const j, const rtd_mit_special_t which, rtd_can_frame_t *const out)
{
    out->id = j->can_id;
    out->flags = 0;
    out->bus = j->bus;
    out->reserved = 0;
    out->timestamp_ns = 0;
    /* Through the word like every other frame: a constant 8-byte pattern would make gcc load it
     * through an FPU register on a Cortex-M4F, which the float-use check (make mcu) rejects. */
    word_to_frame(0xFFFFFFFFFFFFFF00ull | (uint8_t)which, out, RTD_MIT_CMD_LEN);
}

void rtd_mit_pack_reply(const rtd_mit_joint_t *const j, const rtd_real_t q, const rtd_real_t qd,
                        const rtd_real_t tau, const int16_t temp_c, const uint8_t error_code,
                        rtd_can_frame_t *const out)
{
    const rtd_mit_range_t *const r = &j->range;
    const rtd_real_t p = apply_sign(j->sign, rtd_sub(q, j->q_zero));
    /* The firmware does not clamp the position: the (int) cast truncates towards zero and the
     * 16-bit field keeps the low bits, which is the wrap rtd_mit_unwrap() undoes. Here the
     * position is first split into whole periods of the field (65536 codes) and the rest, so
     * no scalar has to hold the full count. */
    const rtd_real_t span = rtd_sub(r->p_max, r->p_min);
    const rtd_real_t period = rtd_mul(span, RTD_K(65536.0 / 65535.0));
    const rtd_real_t above = rtd_isfinite(p) ? rtd_sub(p, r->p_min) : rtd_zero();
    rtd_real_t rest = rtd_sub(above, rtd_mul(rtd_from_int(rtd_trunc(rtd_div(above, period))), period));
    if (rtd_lt(rest, rtd_zero())) {
        rest = rtd_add(rest, period);
    }
    /* floor of the code within its period; below p_min truncation toward zero is floor + 1 */
    const uint32_t code = rtd_mit_quantise(rest, rtd_zero(), span, 16, NULL) + (rtd_lt(above, rtd_zero()) ? 1u : 0u);
    const uint32_t p_raw = code & 0xFFFFu;
    uint64_t w = 0;
    w = put(w, j->can_id & 0xFFu, REP_id_SHIFT, REP_id_BITS);
    w = put(w, p_raw, REP_p_SHIFT, REP_p_BITS);
    w = put(w, rtd_mit_quantise(apply_sign(j->sign, qd), r->v_min, r->v_max, REP_v_BITS, NULL), REP_v_SHIFT, REP_v_BITS);
    w = put(w, rtd_mit_quantise(apply_sign(j->sign, tau), r->t_min, r->t_max, REP_t_BITS, NULL), REP_t_SHIFT, REP_t_BITS);
    if (j->reply_len == RTD_MIT_REPLY_LEN_LONG) {
        w = put(w, (uint32_t)(uint16_t)temp_c, REP_temp_SHIFT, REP_temp_BITS);
        w = put(w, error_code, REP_err_SHIFT, REP_err_BITS);
    }
    out->id = j->reply_id;
    out->flags = 0;
    out->bus = j->bus;
    out->reserved = 0;
    out->timestamp_ns = 0;
    word_to_frame(w, out, j->reply_len);
}

/* ------------------------------------------------------------------------------------ decode */

/* Checks shared by both decoders; returns 0 to go on or a rejection. */
static int check_frame(const rtd_can_frame_t *const f, rtd_mit_diag_t *const diag)
{
    if (f->flags & RTD_CAN_FLAG_ERR) {
        COUNT(diag, rx_error_frame);
        return RTD_MIT_REJECT_ERROR_FRAME;
    }
    if (f->flags & RTD_CAN_FLAG_RTR) {
        COUNT(diag, rx_rtr);
        return RTD_MIT_REJECT_RTR;
    }
    if ((f->flags & RTD_CAN_FLAG_EFF) || f->id > RTD_CAN_SFF_MASK) {
        COUNT(diag, rx_eff);
        return RTD_MIT_REJECT_EFF;
    }
    return 0;
}

int rtd_mit_decode_reply(const rtd_mit_joint_t *const joints, const int n, const rtd_can_frame_t *const f,
                         rtd_mit_reply_t *const out, rtd_mit_diag_t *const diag)
{
    const int rej = check_frame(f, diag);
    if (rej != 0) {
        return rej;
    }
    int id_owned = 0;
    for (int i = 0; i < n; i++) {
        id_owned |= joints[i].bus == f->bus && joints[i].reply_id == f->id;
    }
    if (!id_owned) {
        COUNT(diag, rx_foreign_id);
        return RTD_MIT_REJECT_FOREIGN_ID;
    }
    if (f->len < RTD_MIT_REPLY_LEN_SHORT || f->len > RTD_CAN_MAX_DLEN) {
        COUNT(diag, rx_bad_len);
        return RTD_MIT_REJECT_BAD_LEN;
    }
    const uint64_t w = frame_to_word(f);
    const uint16_t drive = get(w, REP_id_SHIFT, REP_id_BITS);
    int ji = -1;
    for (int i = 0; i < n && ji < 0; i++) {
        if (joints[i].bus == f->bus && joints[i].reply_id == f->id && (joints[i].can_id & 0xFFu) == drive) {
            ji = i;
        }
    }
    if (ji < 0) {
        COUNT(diag, rx_unknown_drive);
        return RTD_MIT_REJECT_UNKNOWN_DRIVE;
    }
    const rtd_mit_joint_t *const j = &joints[ji];
    if (f->len != j->reply_len) {
        COUNT(diag, rx_bad_len);
        return RTD_MIT_REJECT_BAD_LEN;
    }
    const rtd_mit_range_t *const r = &j->range;
    out->joint = (int16_t)ji;
    out->p_raw = get(w, REP_p_SHIFT, REP_p_BITS);
    out->v_raw = get(w, REP_v_SHIFT, REP_v_BITS);
    out->t_raw = get(w, REP_t_SHIFT, REP_t_BITS);
    out->q = rtd_add(j->q_zero, apply_sign(j->sign, rtd_mit_dequantise(out->p_raw, r->p_min, r->p_max, REP_p_BITS)));
    out->qd = apply_sign(j->sign, rtd_mit_dequantise(out->v_raw, r->v_min, r->v_max, REP_v_BITS));
    out->tau = apply_sign(j->sign, rtd_mit_dequantise(out->t_raw, r->t_min, r->t_max, REP_t_BITS));
    out->has_status = f->len == RTD_MIT_REPLY_LEN_LONG;
    out->temp_c = out->has_status ? (int16_t)get(w, REP_temp_SHIFT, REP_temp_BITS) : 0;
    out->error_code = out->has_status ? (uint8_t)get(w, REP_err_SHIFT, REP_err_BITS) : 0;
    out->timestamp_ns = f->timestamp_ns;
    COUNT(diag, rx_ok);
    if (out->error_code != RTD_MIT_DRIVE_OK) {
        COUNT(diag, rx_drive_error);
    }
    return ji;
}

int rtd_mit_decode_cmd(const rtd_mit_joint_t *const joints, const int n, const rtd_can_frame_t *const f,
                       rtd_mit_cmd_t *const out, rtd_mit_raw_cmd_t *const raw, rtd_mit_special_t *const special,
                       rtd_mit_diag_t *const diag)
{
    const int rej = check_frame(f, diag);
    if (rej != 0) {
        return rej;
    }
    int ji = -1;
    for (int i = 0; i < n && ji < 0; i++) {
        if (joints[i].bus == f->bus && joints[i].can_id == f->id) {
            ji = i;
        }
    }
    if (ji < 0) {
        COUNT(diag, rx_foreign_id);
        return RTD_MIT_REJECT_FOREIGN_ID;
    }
    if (f->len != RTD_MIT_CMD_LEN) {
        COUNT(diag, rx_bad_len);
        return RTD_MIT_REJECT_BAD_LEN;
    }
    const uint64_t w = frame_to_word(f);
    if ((w >> 8) == 0xFFFFFFFFFFFFFFull && (w & 0xFFu) >= RTD_MIT_ENTER_MOTOR_MODE &&
        (w & 0xFFu) <= RTD_MIT_SET_ZERO) {
        if (special != NULL) {
            *special = (rtd_mit_special_t)(w & 0xFFu);
        }
        COUNT(diag, rx_ok);
        return RTD_MIT_REJECT_SPECIAL;
    }
    const rtd_mit_joint_t *const j = &joints[ji];
    const rtd_mit_range_t *const r = &j->range;
    rtd_mit_raw_cmd_t u;
    u.p = get(w, CMD_p_SHIFT, CMD_p_BITS);
    u.v = get(w, CMD_v_SHIFT, CMD_v_BITS);
    u.kp = get(w, CMD_kp_SHIFT, CMD_kp_BITS);
    u.kd = get(w, CMD_kd_SHIFT, CMD_kd_BITS);
    u.t = get(w, CMD_t_SHIFT, CMD_t_BITS);
    out->q = rtd_add(j->q_zero, apply_sign(j->sign, rtd_mit_dequantise(u.p, r->p_min, r->p_max, CMD_p_BITS)));
    out->qd = apply_sign(j->sign, rtd_mit_dequantise(u.v, r->v_min, r->v_max, CMD_v_BITS));
    out->kp = rtd_mit_dequantise(u.kp, r->kp_min, r->kp_max, CMD_kp_BITS);
    out->kd = rtd_mit_dequantise(u.kd, r->kd_min, r->kd_max, CMD_kd_BITS);
    out->tau = apply_sign(j->sign, rtd_mit_dequantise(u.t, r->t_min, r->t_max, CMD_t_BITS));
    if (raw != NULL) {
        *raw = u;
    }
    COUNT(diag, rx_ok);
    return ji;
}

/* ---------------------------------------------------------------------------------- unwrapping */

void rtd_mit_unwrap_reset(rtd_mit_unwrap_t *const s)
{
    s->counts = 0;
    s->last_raw = 0;
    s->valid = 0;
}

rtd_real_t rtd_mit_unwrap(rtd_mit_unwrap_t *const s, const rtd_mit_joint_t *const j, const uint16_t p_raw)
{
    if (!s->valid) {
        s->counts = p_raw;
        s->valid = 1;
    } else {
        int32_t d = (int32_t)p_raw - (int32_t)s->last_raw;
        if (d > 32767) {
            d -= 65536;
        } else if (d < -32768) {
            d += 65536;
        }
        s->counts += d;
    }
    s->last_raw = p_raw;
    /* counts = turns 65536 + rest: whole periods of the field and a code, so that no scalar
     * holds the full count (q16 could not) */
    const int64_t turns64 = s->counts >= 0 ? s->counts / 65536 : -((-s->counts + 65535) / 65536);
    const int32_t turns = turns64 > INT32_MAX ? INT32_MAX : turns64 < -INT32_MAX ? -INT32_MAX : (int32_t)turns64;
    const uint32_t rest = (uint32_t)(s->counts - (int64_t)turns * 65536);
    const rtd_real_t span = rtd_sub(j->range.p_max, j->range.p_min);
    const rtd_real_t period = rtd_mul(span, RTD_K(65536.0 / 65535.0));
    const rtd_real_t p = rtd_madd(rtd_from_int(turns), period,
                                  rtd_mit_dequantise(rest, j->range.p_min, j->range.p_max, 16));
    return rtd_add(j->q_zero, apply_sign(j->sign, p));
}

/* ------------------------------------------------------------------------------------ bus load */

rtd_err_t rtd_mit_bus_load(const rtd_mit_joint_t *const joints, const int n, const rtd_mit_load_cfg_t *const cfg,
                           rtd_mit_bus_load_t load[RTD_CAN_MAX_BUSES])
{
    if (joints == NULL || cfg == NULL || load == NULL || n < 0 || cfg->bitrate_bps == 0 || cfg->loop_hz == 0) {
        return RTD_E_ARG;
    }
    for (int b = 0; b < RTD_CAN_MAX_BUSES; b++) {
        load[b].joints = 0;
        load[b].bits_per_period = 0;
    }
    for (int i = 0; i < n; i++) {
        if (joints[i].bus >= RTD_CAN_MAX_BUSES) {
            return RTD_E_CAN_CONFIG;
        }
        rtd_mit_bus_load_t *const l = &load[joints[i].bus];
        l->joints++;
        l->bits_per_period += rtd_can_frame_bits_max(RTD_MIT_CMD_LEN, 0) + rtd_can_frame_bits_max(joints[i].reply_len, 0);
    }
    rtd_err_t e = RTD_OK;
    for (int b = 0; b < RTD_CAN_MAX_BUSES; b++) {
        rtd_mit_bus_load_t *const l = &load[b];
        l->bits_per_s = (uint64_t)l->bits_per_period * cfg->loop_hz;
        const uint64_t ppm = l->bits_per_s * 1000000u / cfg->bitrate_bps;
        l->load_ppm = ppm > UINT32_MAX ? UINT32_MAX : (uint32_t)ppm;
        l->warn = l->load_ppm > cfg->warn_ppm;
        l->over = l->load_ppm > cfg->limit_ppm;
        if (l->over) {
            e = RTD_E_CAN_BUS_LOAD;
        }
    }
    return e;
}
