/*
 * The MIT protocol codec (rtd/mit.h). Oracles that share no code with the codec: the byte table
 * of the reference written out by hand, the firmware's float_to_uint/uint_to_float as the
 * firmware writes them, an independent classification of every fuzzed frame, Davis et al.'s
 * frame lengths as published.
 *
 * rtd-test: q16 (also built for the fixed-point scalar; its rounding is stated where it differs)
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/mit.h"
#include "rtd_test.h"

#define NJ 4

/* Four joints, two buses; bus 0 replies to host id 0 with 8 bytes, bus 1 with 6. */
static void make_joints(rtd_mit_joint_t j[NJ])
{
    const rtd_mit_range_t ak80_9 = RTD_MIT_RANGE_AK80_9, ak10_9 = RTD_MIT_RANGE_AK10_9,
                          ak80_64 = RTD_MIT_RANGE_AK80_64;
    memset(j, 0, sizeof(rtd_mit_joint_t) * NJ);
    j[0] = (rtd_mit_joint_t){ .can_id = 1, .reply_id = 0, .bus = 0, .reply_len = 8, .sign = 1, .range = ak80_9 };
    j[1] = (rtd_mit_joint_t){ .can_id = 2, .reply_id = 0, .bus = 0, .reply_len = 8, .sign = -1, .range = ak10_9 };
    j[2] = (rtd_mit_joint_t){ .can_id = 1, .reply_id = 0, .bus = 1, .reply_len = 6, .sign = 1, .range = ak80_64 };
    j[3] = (rtd_mit_joint_t){ .can_id = 0x105, .reply_id = 0x100, .bus = 1, .reply_len = 6, .sign = -1, .range = ak80_9 };
    j[1].q_zero = rtd_from_double(0.75);
    j[3].q_zero = rtd_from_double(-2.0);
}

/* The named initialisers (RTD_MIT_RANGE_<NAME>) hold the numbers of the one list of drive models
 * (RTD_MIT_MODELS, which the configuration parser and tools/rtd-dbc read), and the default model
 * is one of them. */
static void test_mit_named_ranges_are_the_models_list(void **state)
{
    (void)state;
    int has_default = 0;
#define CHECK_MODEL(NAME, p, v, t, kp, kd)                                                         \
    {                                                                                              \
        const rtd_mit_range_t r = RTD_MIT_RANGE_##NAME, want = RTD_MIT_RANGE_SYM(p, v, t, kp, kd);   \
        assert_memory_equal(&r, &want, sizeof r);                                                  \
        has_default |= strcmp(#NAME, RTD_MIT_MODEL_DEFAULT) == 0;                                  \
    }
    RTD_MIT_MODELS(CHECK_MODEL)
#undef CHECK_MODEL
    assert_true(has_default);
}

static uint32_t rnd_u(uint32_t n) /* 0..n-1 */
{
    const uint32_t u = (uint32_t)rtd_test_uniform(0.0, (double)n);
    return u >= n ? n - 1 : u;
}

static rtd_mit_cmd_t cmd_of(double q, double qd, double kp, double kd, double tau)
{
    const rtd_mit_cmd_t c = { rtd_from_double(q), rtd_from_double(qd), rtd_from_double(kp), rtd_from_double(kd),
                              rtd_from_double(tau) };
    return c;
}

/* The firmware (motorcontrol, math_ops.c), in the scalar of the build: float on the drive and in
 * the f32 build, double in the f64 build. */
#if defined(RTD_SCALAR_F32)
typedef float fw_t;
#else
typedef double fw_t;
#endif
static int fw_float_to_uint(fw_t x, fw_t x_min, fw_t x_max, int bits)
{
    fw_t span = x_max - x_min;
    fw_t offset = x_min;
    return (int)((x - offset) * ((fw_t)((1 << bits) - 1)) / span);
}
static fw_t fw_uint_to_float(int x_int, fw_t x_min, fw_t x_max, int bits)
{
    fw_t span = x_max - x_min;
    fw_t offset = x_min;
    return ((fw_t)x_int) * span / ((fw_t)((1 << bits) - 1)) + offset;
}

/* The reference's byte table, written out for fields p(16) v kp kd t(12). */
static void ref_bytes(unsigned p, unsigned v, unsigned kp, unsigned kd, unsigned t, uint8_t b[8])
{
    b[0] = (uint8_t)(p >> 8);
    b[1] = (uint8_t)(p & 0xFF);
    b[2] = (uint8_t)(v >> 4);
    b[3] = (uint8_t)(((v & 0xF) << 4) | (kp >> 8));
    b[4] = (uint8_t)(kp & 0xFF);
    b[5] = (uint8_t)(kd >> 4);
    b[6] = (uint8_t)(((kd & 0xF) << 4) | (t >> 8));
    b[7] = (uint8_t)(t & 0xFF);
}

static void test_mit_zero_command_packs_to_reference_bytes(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    rtd_can_frame_t f;
    rtd_mit_diag_t d = { 0 };
    const rtd_mit_cmd_t zero = cmd_of(0, 0, 0, 0, 0);
    rtd_mit_pack_cmd(&j[0], &zero, &f, &d);
    const uint8_t want[8] = { 0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF };
    assert_int_equal(f.id, 1);
    assert_int_equal(f.len, 8);
    assert_int_equal(f.flags, 0);
    assert_memory_equal(f.data, want, 8);
    assert_int_equal(d.tx_clamped, 0);
}

static void test_mit_layout_matches_reference_byte_table(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    for (int k = 0; k < 2000; k++) {
        const rtd_mit_raw_cmd_t r = { (uint16_t)rnd_u(65536), (uint16_t)rnd_u(4096), (uint16_t)rnd_u(4096),
                                      (uint16_t)rnd_u(4096), (uint16_t)rnd_u(4096) };
        rtd_can_frame_t f;
        rtd_mit_pack_raw_cmd(&j[2], &r, &f);
        uint8_t want[8];
        ref_bytes(r.p, r.v, r.kp, r.kd, r.t, want);
        assert_memory_equal(f.data, want, 8);
        assert_int_equal(f.bus, 1);
        rtd_mit_cmd_t c;
        rtd_mit_raw_cmd_t back;
        rtd_mit_special_t sp;
        const int ji = rtd_mit_decode_cmd(j, NJ, &f, &c, &back, &sp, NULL);
        if (ji == RTD_MIT_REJECT_SPECIAL) { /* FF..FF FC..FE: vanishingly rare, still legal */
            continue;
        }
        assert_int_equal(ji, 2);
        assert_memory_equal(&back, &r, sizeof r);
    }
}

/* The rule: clamp, then the firmware's truncating float_to_uint, bit for bit in the scalar. */
static void test_mit_rounding_rule_is_firmware_truncation(void **state)
{
    (void)state;
    const double lo[3] = { -12.5, -50.0, 0.0 }, hi[3] = { 12.5, 50.0, 5.0 };
    const int bits[3] = { 16, 12, 12 };
    int exact_points = 0, q16_off = 0;
    for (int f = 0; f < 3; f++) {
        for (int k = 0; k < 20000; k++) {
            double x = rtd_test_uniform(lo[f], hi[f]);
            if (k < 4096) { /* every exact code point and its neighbourhood */
                x = lo[f] + (hi[f] - lo[f]) * (double)(k % (1 << bits[f])) / (double)((1 << bits[f]) - 1);
                exact_points++;
            }
            const rtd_real_t xr = rtd_from_double(x);
            int clamped = -1;
            const uint16_t u = rtd_mit_quantise(xr, rtd_from_double(lo[f]), rtd_from_double(hi[f]), (unsigned)bits[f],
                                                &clamped);
            const int fw = fw_float_to_uint((fw_t)rtd_to_double(xr), (fw_t)lo[f], (fw_t)hi[f], bits[f]);
#if defined(RTD_SCALAR_Q16)
            /* the ratio is rounded to 2^-16 before scaling: one code either way near boundaries */
            if (abs((int)u - fw) > 1) {
                fail_msg("field %d x=%.17g: codec %u, firmware %d", f, x, u, fw);
            }
            q16_off += u != fw;
#else
            if (u != fw) {
                fail_msg("field %d x=%.17g: codec %u, firmware %d", f, x, u, fw);
            }
#endif
            assert_int_equal(clamped, 0);
            /* Truncation: the decoded value is at most x, within one LSB below it. */
            const double lsb = (hi[f] - lo[f]) / (double)((1 << bits[f]) - 1);
            const double back = rtd_to_double(rtd_mit_dequantise(u, rtd_from_double(lo[f]), rtd_from_double(hi[f]),
                                                                 (unsigned)bits[f]));
            assert_near(back, (double)fw_uint_to_float(u, (fw_t)lo[f], (fw_t)hi[f], bits[f]),
                        TOLQ(0.0, 0.0, (hi[f] - lo[f]) / 65536.0));
            if (!(back <= x + TOLQ(1e-12, 1e-5, 2e-5) * lsb * 65536 && back > x - lsb * (1 + TOLQ(1e-9, 1e-2, 0.6)))) {
                fail_msg("field %d x=%.17g decodes to %.17g, not in (x - 1 LSB, x]", f, x, back);
            }
        }
    }
    assert_true(exact_points > 0);
    printf("codes off the firmware's by one: %d of 60000 (q16 only; 0 elsewhere)\n", q16_off);
    /* Truncation, not rounding: the midpoint 0.5 LSB above code 100 stays 100. */
    const double lsb = 25.0 / 65535.0;
    assert_int_equal(rtd_mit_quantise(rtd_from_double(-12.5 + 100.5 * lsb), rtd_from_double(-12.5), rtd_from_double(12.5),
                                      16, NULL),
                     100);
    assert_int_equal(rtd_mit_quantise(rtd_from_double(-12.5 + 100.9 * lsb), rtd_from_double(-12.5), rtd_from_double(12.5),
                                      16, NULL),
                     100);
}

static void test_mit_clamps_before_quantising(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    rtd_mit_diag_t d = { 0 };
    rtd_can_frame_t f;
    /* p far above, v far below, kp above, kd below, t above: each field saturates alone. */
    rtd_mit_cmd_t c = cmd_of(1000.0, -1e4, 1e4, -3.0, 99.0); /* inside q16's range too */
    rtd_mit_pack_cmd(&j[0], &c, &f, &d);
    uint8_t want[8];
    ref_bytes(0xFFFF, 0, 4095, 0, 4095, want);
    assert_memory_equal(f.data, want, 8);
    assert_int_equal(d.tx_clamped, 5);
    /* A clamped field does not disturb its neighbours. */
    c = cmd_of(0.0, 3e4, 0.0, 0.0, 0.0);
    rtd_mit_pack_cmd(&j[0], &c, &f, &d);
    ref_bytes(0x7FFF, 4095, 0, 0, 0x7FF, want);
    assert_memory_equal(f.data, want, 8);
    assert_int_equal(d.tx_clamped, 6);
    /* Exactly at the limits: not counted as clamped. */
    c = cmd_of(12.5, -50.0, 500.0, 0.0, -18.0);
    rtd_mit_pack_cmd(&j[0], &c, &f, &d);
    ref_bytes(0xFFFF, 0, 4095, 0, 0, want);
    assert_memory_equal(f.data, want, 8);
    assert_int_equal(d.tx_clamped, 6);
}

static void test_mit_non_finite_command_is_sent_limp(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    rtd_mit_diag_t d = { 0 };
    rtd_can_frame_t f;
#if defined(RTD_SCALAR_Q16)
    const double bad[3] = { INFINITY, -INFINITY, 1e9 }; /* no NaN in fixed point: the rails */
#else
    const double bad[3] = { NAN, INFINITY, -INFINITY };
#endif
    for (int field = 0; field < 5; field++) {
        for (int b = 0; b < 3; b++) {
            double v[5] = { 1.0, 2.0, 100.0, 1.0, 3.0 };
            v[field] = bad[b];
            const rtd_mit_cmd_t c = cmd_of(v[0], v[1], v[2], v[3], v[4]);
            rtd_mit_pack_cmd(&j[0], &c, &f, &d);
            rtd_mit_cmd_t back;
            assert_int_equal(rtd_mit_decode_cmd(j, NJ, &f, &back, NULL, NULL, NULL), 0);
            assert_near(rtd_to_double(back.kp), 0.0, 0.0);
            assert_near(rtd_to_double(back.kd), 0.0, 0.0);
            assert_near(rtd_to_double(back.tau), 0.0, 36.0 / 4095.0);
        }
    }
    assert_int_equal(d.tx_not_finite, 15);
    assert_int_equal(d.tx_clamped, 0);
}

static void test_mit_command_round_trip_with_sign_and_offset(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    for (int k = 0; k < 20000; k++) {
        const int ji = (int)rnd_u(NJ);
        const rtd_mit_joint_t *J = &j[ji];
        const rtd_mit_range_t *r = &J->range;
        const double s = J->sign, q0 = rtd_to_double(J->q_zero);
        /* Drive-side values inside the range, mapped back to the joint side. */
        const double p = rtd_test_uniform(rtd_to_double(r->p_min), rtd_to_double(r->p_max));
        const double v = rtd_test_uniform(rtd_to_double(r->v_min), rtd_to_double(r->v_max));
        const double t = rtd_test_uniform(rtd_to_double(r->t_min), rtd_to_double(r->t_max));
        const double kp = rtd_test_uniform(0, rtd_to_double(r->kp_max)), kd = rtd_test_uniform(0, rtd_to_double(r->kd_max));
        const rtd_mit_cmd_t c = cmd_of(q0 + s * p, s * v, kp, kd, s * t);
        rtd_can_frame_t f;
        rtd_mit_diag_t d = { 0 };
        rtd_mit_pack_cmd(J, &c, &f, &d);
        rtd_mit_cmd_t b;
        rtd_mit_raw_cmd_t raw;
        const int got = rtd_mit_decode_cmd(j, NJ, &f, &b, &raw, NULL, NULL);
        if (got == RTD_MIT_REJECT_SPECIAL) {
            continue;
        }
        assert_int_equal(got, ji);
        /* The raw fields are the firmware's for the drive-side values. */
        const int fw_v = fw_float_to_uint((fw_t)rtd_to_double(rtd_from_double(v)), (fw_t)rtd_to_double(r->v_min),
                                          (fw_t)rtd_to_double(r->v_max), 12);
        assert_true(abs((int)raw.v - fw_v) <= TOLQ(0, 0, 1));
        const double lp = 25.0 / 65535, lv = (rtd_to_double(r->v_max) * 2) / 4095,
                     lt = (rtd_to_double(r->t_max) * 2) / 4095;
        const double slack = TOLQ(1e-9, 5e-2, 1.5); /* f32: q0 + p loses bits before quantising; q16: the ratio is rounded to 2^-16 */
        assert_near(rtd_to_double(b.q), q0 + s * p, lp * (1 + slack) + TOLQ(1e-12, 1e-5, 1e-4));
        assert_near(rtd_to_double(b.qd), s * v, lv * (1 + slack));
        assert_near(rtd_to_double(b.tau), s * t, lt * (1 + slack));
        assert_near(rtd_to_double(b.kp), kp, 500.0 / 4095 * (1 + slack));
        assert_near(rtd_to_double(b.kd), kd, 5.0 / 4095 * (1 + slack));
        assert_int_equal(d.tx_clamped, 0);
    }
}

/* Error feedback (rtd_mit_pack_cmd_carry): hold one command for K frames against a joint that
 * sits at the commanded q and qd, so that the drive's law, computed from the fields as decoded,
 * should give exactly the feed-forward torque. Its errors telescope: the sum over the K frames
 * is off by at most one torque LSB (the carry left at the end), where truncation alone loses
 * half an LSB every frame. A clamped torque starts afresh; so does a limp (non-finite) one. */
static double drive_law(const rtd_mit_joint_t *j, const rtd_can_frame_t *f, double q, double qd)
{
    rtd_mit_cmd_t b;
    assert_true(rtd_mit_decode_cmd(j, 1, f, &b, NULL, NULL, NULL) == 0);
    return rtd_to_double(b.kp) * (rtd_to_double(b.q) - q) + rtd_to_double(b.kd) * (rtd_to_double(b.qd) - qd) +
           rtd_to_double(b.tau);
}

static void test_mit_carry_makes_the_mean_torque_exact(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    enum { K = 400 };
    double plain_err = 0, carry_worst = 0;
    int cases = 0;
    for (int c = 0; c < 200; c++) {
        rtd_mit_joint_t J = j[rnd_u(NJ)];
        J.bus = 0; /* alone in the decoder's table */
        const rtd_mit_range_t *r = &J.range;
        const double s = J.sign, q0 = rtd_to_double(J.q_zero);
        const double p = rtd_test_uniform(0.9 * rtd_to_double(r->p_min), 0.9 * rtd_to_double(r->p_max));
        const double v = c % 2 ? 0.0 : rtd_test_uniform(0.9 * rtd_to_double(r->v_min), 0.9 * rtd_to_double(r->v_max));
        const double t = rtd_test_uniform(0.8 * rtd_to_double(r->t_min), 0.8 * rtd_to_double(r->t_max));
        const double kp = c % 3 ? rtd_test_uniform(0, 0.2 * rtd_to_double(r->kp_max)) : 0.0;
        const double kd = rtd_test_uniform(0, rtd_to_double(r->kd_max));
        const rtd_mit_cmd_t cmd = cmd_of(q0 + s * p, s * v, kp, kd, s * t);
        /* the joint's state: exactly the commanded one, in the build's scalar */
        const double q = rtd_to_double(cmd.q), qd = rtd_to_double(cmd.qd), tau = rtd_to_double(cmd.tau);
        const double lsb = 2.0 * rtd_to_double(r->t_max) / 4095;
        rtd_real_t carry = rtd_zero();
        double sum_plain = 0, sum_carry = 0;
        for (int k = 0; k < K; k++) {
            rtd_can_frame_t f;
            rtd_mit_pack_cmd(&J, &cmd, &f, NULL);
            sum_plain += drive_law(&J, &f, q, qd) - tau;
            rtd_mit_pack_cmd_carry(&J, &cmd, &carry, &f, NULL);
            sum_carry += drive_law(&J, &f, q, qd) - tau;
            const double cy = rtd_to_double(carry);
            /* f32: the carry is a difference of terms up to several hundred N m, each rounded to
             * 24 bits (and fused differently where the build contracts a*b + c), and of the torque
             * field's decoded value, rounded at the field's range (t_max): a few ulp of them. (Without
             * the range, seed 1797555876 failed: carry -5.2e-6 on an AK80-64, t_max 144.) */
            const double mag = fabs(kp * (q - q0)) + fabs(kd * qd) + fabs(tau) + rtd_to_double(r->t_max) + 1.0;
            (void)mag; /* read by the f32 bounds only */
            const double below = TOLQ(1e-9, 1e-6 * mag, 1e-3);
            assert_true(cy >= -below && cy <= lsb * (1 + TOLQ(1e-9, 1e-4, 1e-2)) + TOLQ(0, 1e-6 * mag, 0));
        }
        /* f32, q16: each frame's compensation and carry are rounded (to 24 bits, to 2^-16). In f32
         * that rounding scales with the terms the compensation is computed from (kp q, kd qd and
         * tau: up to several hundred N m), and it is the same in every frame of a case, so it adds
         * up over the K frames instead of averaging out. */
        const double terms = kp * fabs(q) + kd * fabs(qd) + fabs(tau);
        (void)terms; /* f32 only */
        const double worst = fabs(sum_carry) / lsb;
        assert_true(worst <= 1.0 + TOLQ(1e-6, K * (4e-5 + FLT_EPSILON * terms) / lsb, K * 4e-4 / lsb));
        carry_worst = fmax(carry_worst, worst);
        plain_err += fabs(sum_plain) / (K * lsb);
        cases++;
    }
    printf("carry: worst |sum of K=%d errors| %.3f LSB; plain truncation: mean error %.3f LSB a frame\n", (int)K,
           carry_worst, plain_err / cases);
    assert_true(plain_err / cases > 0.2); /* what the carry removes is there to remove */

    /* a clamped torque and a limp frame leave no carry */
    rtd_mit_joint_t J = j[0];
    rtd_real_t carry = rtd_from_double(0.01);
    rtd_can_frame_t f;
    rtd_mit_diag_t d = { 0 };
    const rtd_mit_cmd_t big = cmd_of(0, 0, 0, 1, 1e4);
    rtd_mit_pack_cmd_carry(&J, &big, &carry, &f, &d);
    assert_true(rtd_to_double(carry) == 0.0);
    assert_true(d.tx_clamped == 1);
    carry = rtd_from_double(0.01);
#if defined(RTD_SCALAR_Q16)
    const rtd_mit_cmd_t limp = cmd_of(0, 0, 0, 1, INFINITY);
#else
    const rtd_mit_cmd_t limp = cmd_of(0, NAN, 0, 1, 1.0);
#endif
    rtd_mit_pack_cmd_carry(&J, &limp, &carry, &f, &d);
    assert_true(rtd_to_double(carry) == 0.0);
    assert_true(d.tx_not_finite == 1);
}

/* rtd_mit_centre_reply: the drive truncates, so the decoded field is half an LSB low on
 * average; centred, the error is within half an LSB either way and averages to zero. */
static void test_mit_centred_reply_is_unbiased(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    enum { K = 20000 };
    double mean_plain[3] = { 0 }, mean_c[3] = { 0 }, worst_c[3] = { 0 }, lsb[3] = { 0 };
    for (int k = 0; k < K; k++) {
        const int ji = (int)rnd_u(NJ);
        const rtd_mit_joint_t *J = &j[ji];
        const rtd_mit_range_t *r = &J->range;
        const double s = J->sign, q0 = rtd_to_double(J->q_zero);
        const double p = rtd_test_uniform(0.9 * rtd_to_double(r->p_min), 0.9 * rtd_to_double(r->p_max));
        const double v = rtd_test_uniform(0.9 * rtd_to_double(r->v_min), 0.9 * rtd_to_double(r->v_max));
        const double t = rtd_test_uniform(0.9 * rtd_to_double(r->t_min), 0.9 * rtd_to_double(r->t_max));
        const double truth[3] = { rtd_to_double(rtd_from_double(q0 + s * p)), rtd_to_double(rtd_from_double(s * v)),
                                  rtd_to_double(rtd_from_double(s * t)) };
        rtd_can_frame_t f;
        rtd_mit_pack_reply(J, rtd_from_double(truth[0]), rtd_from_double(truth[1]), rtd_from_double(truth[2]), 30, 0, &f);
        f.id = J->reply_id;
        rtd_mit_reply_t rep;
        assert_int_equal(rtd_mit_decode_reply(j, NJ, &f, &rep, NULL), ji);
        const double plain[3] = { rtd_to_double(rep.q), rtd_to_double(rep.qd), rtd_to_double(rep.tau) };
        rtd_mit_centre_reply(J, &rep);
        const double cen[3] = { rtd_to_double(rep.q), rtd_to_double(rep.qd), rtd_to_double(rep.tau) };
        const double l[3] = { 2 * rtd_to_double(r->p_max) / 65535, 2 * rtd_to_double(r->v_max) / 4095,
                              2 * rtd_to_double(r->t_max) / 4095 };
        for (int i = 0; i < 3; i++) {
            mean_plain[i] += s * (plain[i] - truth[i]) / l[i] / K; /* drive side, in LSB */
            mean_c[i] += s * (cen[i] - truth[i]) / l[i] / K;
            worst_c[i] = fmax(worst_c[i], fabs(cen[i] - truth[i]) / l[i]);
            lsb[i] = l[i];
        }
    }
    (void)lsb;
    for (int i = 0; i < 3; i++) {
        printf("field %d: mean error plain %+.3f LSB, centred %+.3f LSB (worst %.3f)\n", i, mean_plain[i], mean_c[i],
               worst_c[i]);
        assert_true(mean_plain[i] < -0.4);
        assert_true(fabs(mean_c[i]) < 0.05);
        /* f32: q0 + p is rounded to 24 bits before it is quantised; q16: to 2^-16 */
        assert_true(worst_c[i] <= 0.5 + TOLQ(1e-6, 0.1, 0.6));
    }
}

static void test_mit_special_frames(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    const rtd_mit_special_t which[3] = { RTD_MIT_ENTER_MOTOR_MODE, RTD_MIT_EXIT_MOTOR_MODE, RTD_MIT_SET_ZERO };
    const uint8_t last[3] = { 0xFC, 0xFD, 0xFE };
    for (int i = 0; i < 3; i++) {
        rtd_can_frame_t f;
        rtd_mit_pack_special(&j[3], which[i], &f);
        const uint8_t want[8] = { 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, last[i] };
        assert_memory_equal(f.data, want, 8);
        assert_int_equal(f.id, 0x105);
        assert_int_equal(f.bus, 1);
        assert_int_equal(f.len, 8);
        rtd_mit_special_t got = 0;
        rtd_mit_cmd_t c;
        assert_int_equal(rtd_mit_decode_cmd(j, NJ, &f, &c, NULL, &got, NULL), RTD_MIT_REJECT_SPECIAL);
        assert_int_equal(got, which[i]);
    }
}

/* Replies built byte by byte from the reference's 48-bit layout. */
static void test_mit_reply_decodes_reference_layout(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    /* Joint 1: bus 0, id 2, AK10-9 (t +-65), sign -1, q_zero 0.75, 8 bytes. */
    const unsigned p = 0x9ABC, v = 0x123, t = 0xFED;
    rtd_can_frame_t f = { .id = 0, .len = 8, .bus = 0, .timestamp_ns = 1234567 };
    f.data[0] = 2;
    f.data[1] = (uint8_t)(p >> 8);
    f.data[2] = (uint8_t)p;
    f.data[3] = (uint8_t)(v >> 4);
    f.data[4] = (uint8_t)(((v & 0xF) << 4) | (t >> 8));
    f.data[5] = (uint8_t)t;
    f.data[6] = 47;
    f.data[7] = RTD_MIT_DRIVE_OVER_CURRENT;
    rtd_mit_reply_t r;
    rtd_mit_diag_t d = { 0 };
    assert_int_equal(rtd_mit_decode_reply(j, NJ, &f, &r, &d), 1);
    assert_int_equal(r.joint, 1);
    assert_int_equal(r.p_raw, p);
    assert_int_equal(r.v_raw, v);
    assert_int_equal(r.t_raw, t);
    assert_int_equal(r.has_status, 1);
    assert_int_equal(r.temp_c, 47);
    assert_int_equal(r.error_code, 2);
    assert_int_equal(r.timestamp_ns, 1234567);
    const double tol = TOLQ(1e-12, 1e-5, 2e-5);
    assert_near(rtd_to_double(r.q), 0.75 - (p * 25.0 / 65535 - 12.5), tol * 10);
    assert_near(rtd_to_double(r.qd), -(v * 100.0 / 4095 - 50.0), tol * 100);
    assert_near(rtd_to_double(r.tau), -(t * 130.0 / 4095 - 65.0), tol * 100);
    assert_int_equal(d.rx_ok, 1);
    assert_int_equal(d.rx_drive_error, 1);
    /* Joint 3: bus 1, reply id 0x100, drive byte 0x05, 6 bytes, no status. */
    rtd_can_frame_t g = { .id = 0x100, .len = 6, .bus = 1 };
    g.data[0] = 0x05;
    g.data[1] = 0x80;
    g.data[2] = 0x00;
    g.data[3] = 0x80;
    g.data[4] = 0x08;
    g.data[5] = 0x00;
    g.data[6] = 0xEE; /* beyond len: must be ignored */
    g.data[7] = 0xEE;
    assert_int_equal(rtd_mit_decode_reply(j, NJ, &g, &r, &d), 3);
    assert_int_equal(r.has_status, 0);
    assert_int_equal(r.error_code, 0);
    assert_int_equal(r.temp_c, 0);
    assert_int_equal(r.p_raw, 0x8000);
    assert_int_equal(r.v_raw, 0x800);
    assert_int_equal(r.t_raw, 0x800);
    assert_near(rtd_to_double(r.q), -2.0 - (0x8000 * 25.0 / 65535 - 12.5), tol * 10);
    /* pack_reply produces what decode reads. */
    for (int k = 0; k < 2000; k++) {
        const int ji = (int)rnd_u(NJ);
        const rtd_mit_range_t *R = &j[ji].range;
        const double q = rtd_to_double(j[ji].q_zero) + rtd_test_uniform(-12.4, 12.4);
        const double qd = rtd_test_uniform(rtd_to_double(R->v_min), rtd_to_double(R->v_max));
        const double tau = rtd_test_uniform(rtd_to_double(R->t_min), rtd_to_double(R->t_max));
        rtd_can_frame_t h;
        rtd_mit_pack_reply(&j[ji], rtd_from_double(q), rtd_from_double(qd), rtd_from_double(tau), 33, 0, &h);
        assert_int_equal(h.len, j[ji].reply_len);
        assert_int_equal(rtd_mit_decode_reply(j, NJ, &h, &r, NULL), ji);
        assert_near(rtd_to_double(r.q), q, 25.0 / 65535 * (1 + TOLQ(1e-9, 0.1, 1.0)));
        assert_near(rtd_to_double(r.qd), qd, rtd_to_double(R->v_max) * 2 / 4095 * (1 + TOLQ(1e-9, 0.1, 0.1)));
        assert_near(rtd_to_double(r.tau), tau, rtd_to_double(R->t_max) * 2 / 4095 * (1 + TOLQ(1e-9, 0.1, 0.1)));
        assert_int_equal(r.temp_c, j[ji].reply_len == 8 ? 33 : 0);
    }
}

/* Positions beyond the range: the drive's (int) cast and 16-bit field, written as the firmware
 * writes them, against pack_reply's emulation of them. */
static void test_mit_reply_position_wraps_like_firmware(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    int exact = 0, n = 0;
    for (int k = 0; k < 20000; k++) {
        const double p = k < 10 ? -12.5 - 0.0001 * k : rtd_test_uniform(-300.0, 300.0);
        rtd_can_frame_t f;
        rtd_mit_pack_reply(&j[0], rtd_from_double(p), rtd_zero(), rtd_zero(), 0, 0, &f);
        const double pr = rtd_to_double(rtd_from_double(p));
        const int fw = fw_float_to_uint((fw_t)pr, (fw_t)-12.5, (fw_t)12.5, 16);
        const unsigned want = (unsigned)fw & 0xFFFFu, got = (unsigned)(f.data[1] << 8 | f.data[2]);
        const unsigned d = (got - want) & 0xFFFFu;
        if (d != 0 && d != 1 && d != 0xFFFF) {
            fail_msg("p=%.17g: packed %u, firmware %u", p, got, want);
        }
        exact += d == 0;
        n++;
    }
    printf("reply positions equal to the firmware's wrapped code: %d of %d\n", exact, n);
    assert_true(exact >= n * TOLQ(999, 950, 990) / 1000); /* f32: the split into periods rounds */
}

/* The classification the header promises, written independently of the codec. */
static int expected_reply(const rtd_mit_joint_t *j, const rtd_can_frame_t *f)
{
    if (f->flags & RTD_CAN_FLAG_ERR) return RTD_MIT_REJECT_ERROR_FRAME;
    if (f->flags & RTD_CAN_FLAG_RTR) return RTD_MIT_REJECT_RTR;
    if ((f->flags & RTD_CAN_FLAG_EFF) || f->id > 0x7FF) return RTD_MIT_REJECT_EFF;
    int owned = 0;
    for (int i = 0; i < NJ; i++) owned |= j[i].bus == f->bus && j[i].reply_id == f->id;
    if (!owned) return RTD_MIT_REJECT_FOREIGN_ID;
    if (f->len != 6 && f->len != 7 && f->len != 8) return RTD_MIT_REJECT_BAD_LEN;
    for (int i = 0; i < NJ; i++) {
        if (j[i].bus == f->bus && j[i].reply_id == f->id && (j[i].can_id & 0xFF) == f->data[0]) {
            return f->len == j[i].reply_len ? i : RTD_MIT_REJECT_BAD_LEN;
        }
    }
    return RTD_MIT_REJECT_UNKNOWN_DRIVE;
}

static uint32_t diag_sum(const rtd_mit_diag_t *d)
{
    return d->rx_ok + d->rx_error_frame + d->rx_rtr + d->rx_eff + d->rx_foreign_id + d->rx_unknown_drive + d->rx_bad_len;
}

/* Fuzz: random frames of every length 0..255, random flags and ids (mostly near the owned ones),
 * with a guard pattern in data[len..7]. The result must not depend on the guard bytes, must be
 * the independent classification, must count exactly once, and must leave *out alone on
 * rejection. */
static void test_mit_decoder_invariants_under_random_frames(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    const uint32_t ids[6] = { 0, 0x100, 1, 2, 0x105, 0x7FF };
    int outcomes[8] = { 0 };
    rtd_mit_diag_t d = { 0 };
    for (int k = 0; k < 200000; k++) {
        rtd_can_frame_t f;
        memset(&f, 0, sizeof f);
        const uint32_t roll = rnd_u(100);
        f.flags = (uint8_t)(roll < 4 ? RTD_CAN_FLAG_ERR : roll < 8 ? RTD_CAN_FLAG_RTR : roll < 12 ? RTD_CAN_FLAG_EFF
                                                                                         : roll < 13 ? rnd_u(8) : 0);
        f.id = rnd_u(10) < 8 ? ids[rnd_u(6)] : rnd_u(0x20000000);
        f.bus = (uint8_t)(rnd_u(10) < 9 ? rnd_u(2) : rnd_u(256));
        f.len = (uint8_t)(k % 2 ? rnd_u(256) : rnd_u(10) < 8 ? 6 + rnd_u(3) : rnd_u(9));
        for (unsigned i = 0; i < 8; i++) f.data[i] = (uint8_t)rnd_u(256);
        if (rnd_u(2)) f.data[0] = (uint8_t)(1 + rnd_u(5));
        rtd_can_frame_t g = f;
        for (unsigned i = f.len; i < 8; i++) { /* guard patterns beyond len */
            f.data[i] = 0xA5;
            g.data[i] = 0x5A;
        }
        rtd_mit_reply_t a, b;
        memset(&a, 0xCD, sizeof a);
        memset(&b, 0xCD, sizeof b);
        const rtd_mit_reply_t untouched = a;
        const uint32_t before = diag_sum(&d);
        const int ra = rtd_mit_decode_reply(j, NJ, &f, &a, &d);
        const int rb = rtd_mit_decode_reply(j, NJ, &g, &b, NULL);
        assert_int_equal(ra, rb);
        assert_int_equal(ra, expected_reply(j, &f));
        assert_int_equal(diag_sum(&d), before + 1);
        if (ra < 0) {
            assert_memory_equal(&a, &untouched, sizeof a);
            outcomes[-ra]++;
        } else {
            assert_memory_equal(&a, &b, sizeof a);
            assert_int_equal(a.joint, ra);
            outcomes[0]++;
        }
        /* The command decoder under the same frames. */
        rtd_mit_cmd_t ca, cb;
        memset(&ca, 0xCD, sizeof ca);
        memset(&cb, 0xCD, sizeof cb);
        const int sa = rtd_mit_decode_cmd(j, NJ, &f, &ca, NULL, NULL, NULL);
        const int sb = rtd_mit_decode_cmd(j, NJ, &g, &cb, NULL, NULL, NULL);
        assert_int_equal(sa, sb);
        assert_memory_equal(&ca, &cb, sizeof ca);
        if (sa >= 0) {
            assert_int_equal(f.len, 8);
            assert_int_equal(f.flags, 0);
            assert_int_equal(f.id, j[sa].can_id);
        }
    }
    for (int o = 0; o <= 6; o++) { /* every path was taken */
        if (outcomes[o] == 0) fail_msg("outcome %d never happened", -o);
    }
    printf("fuzz outcomes: ok %d err %d rtr %d eff %d foreign %d unknown %d len %d\n", outcomes[0], outcomes[1],
           outcomes[2], outcomes[3], outcomes[4], outcomes[5], outcomes[6]);
    assert_int_equal(d.rx_error_frame, outcomes[1]);
    assert_int_equal(d.rx_rtr, outcomes[2]);
    assert_int_equal(d.rx_eff, outcomes[3]);
    assert_int_equal(d.rx_foreign_id, outcomes[4]);
    assert_int_equal(d.rx_unknown_drive, outcomes[5]);
    assert_int_equal(d.rx_bad_len, outcomes[6]);
}

/* Invariant 1 without trusting the compiler: each frame lives in a heap block that ends exactly
 * at data[len]. In the SAN=1 run (part of `make test`) AddressSanitizer reports any read of a
 * byte past the length, to the byte; the other runs still check the classification. */
static void test_mit_decoder_never_reads_past_len(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    int accepted = 0;
    for (int k = 0; k < 20000; k++) {
        const unsigned len = rnd_u(9);
        const size_t size = offsetof(rtd_can_frame_t, data) + len;
        rtd_can_frame_t tmpl;
        memset(&tmpl, 0, sizeof tmpl);
        tmpl.id = rnd_u(4) ? 0 : 0x100;
        tmpl.bus = (uint8_t)rnd_u(2);
        tmpl.len = (uint8_t)len;
        tmpl.data[0] = (uint8_t)(1 + rnd_u(5));
        for (unsigned i = 1; i < 8; i++) tmpl.data[i] = (uint8_t)rnd_u(256);
        if (rnd_u(3) == 0) tmpl.id = rnd_u(2) ? 1 : 0x105; /* command ids, for decode_cmd */
        uint8_t *const mem = malloc(size);
        assert_non_null(mem);
        memcpy(mem, &tmpl, size);
        const rtd_can_frame_t *const f = (const rtd_can_frame_t *)(void *)mem;
        rtd_mit_reply_t r;
        rtd_mit_cmd_t c;
        const int got = rtd_mit_decode_reply(j, NJ, f, &r, NULL);
        assert_int_equal(got, expected_reply(j, &tmpl));
        accepted += got >= 0;
        (void)rtd_mit_decode_cmd(j, NJ, f, &c, NULL, NULL, NULL);
        free(mem);
    }
    assert_true(accepted > 0);
}

static void test_mit_counters_saturate(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    rtd_mit_diag_t d = { 0 };
    d.rx_rtr = UINT32_MAX - 1;
    const rtd_can_frame_t f = { .id = 0, .flags = RTD_CAN_FLAG_RTR };
    rtd_mit_reply_t r;
    for (int i = 0; i < 3; i++) assert_int_equal(rtd_mit_decode_reply(j, NJ, &f, &r, &d), RTD_MIT_REJECT_RTR);
    assert_true(d.rx_rtr == UINT32_MAX);
}

/* A joint turning several times: the drive's 16-bit field wraps, the host unwraps. */
static void test_mit_unwrap_multi_turn(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    const int which[2] = { 0, 1 }; /* sign +1 and sign -1 with q_zero 0.75 */
    for (int w = 0; w < 2; w++) {
        const rtd_mit_joint_t *J = &j[which[w]];
        rtd_mit_unwrap_t s;
        rtd_mit_unwrap_reset(&s);
        double q = rtd_to_double(J->q_zero) + 1.0;
        int wraps = 0;
        uint16_t prev = 0;
        const double lsb = 25.0 / 65535;
        for (int k = 0; k < 4000; k++) {
            /* forward 3 turns' worth past +12.5, back past -12.5, in uneven steps below 12 rad */
            const double step = k < 1500 ? rtd_test_uniform(0.0, 0.3) : k < 2000 ? 11.9 : -rtd_test_uniform(0.0, 0.4);
            q += step;
            rtd_can_frame_t f;
            rtd_mit_pack_reply(J, rtd_from_double(q), rtd_zero(), rtd_zero(), 0, 0, &f);
            rtd_mit_reply_t r;
            assert_int_equal(rtd_mit_decode_reply(j, NJ, &f, &r, NULL), which[w]);
            if (k > 0 && abs((int)r.p_raw - (int)prev) > 32768) wraps++;
            prev = r.p_raw;
            const double got = rtd_to_double(rtd_mit_unwrap(&s, J, r.p_raw));
            assert_near(got, q, 2 * lsb + fabs(q) * TOLQ(1e-12, 2e-6, 2e-6) + TOLQ(0, 0, 4e-4));
        }
        assert_true(wraps >= 6);
    }
    /* A jump over half the range aliases: documented, not hidden. */
    rtd_mit_unwrap_t s;
    rtd_mit_unwrap_reset(&s);
    const double q1 = rtd_to_double(rtd_mit_unwrap(&s, &j[0], 0x8000));
    const double q2 = rtd_to_double(rtd_mit_unwrap(&s, &j[0], 0x8000 + 0x7000));
    assert_near(q2 - q1, 0x7000 * 25.0 / 65535, TOLQ(1e-9, 1e-4, 1e-3));
    const double q3 = rtd_to_double(rtd_mit_unwrap(&s, &j[0], 0x8000 + 0x7000 + 0x2000 - 0x10000));
    assert_near(q3 - q2, 0x2000 * 25.0 / 65535, TOLQ(1e-9, 1e-4, 1e-3));
}

static void test_mit_config_check(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    int bad = 99;
    assert_int_equal(rtd_mit_config_check(j, NJ, &bad), RTD_OK);
    assert_int_equal(bad, -1);
#define EXPECT_BAD(idx, stmt)                                                 \
    do {                                                                      \
        make_joints(j);                                                       \
        stmt;                                                                 \
        assert_int_equal(rtd_mit_config_check(j, NJ, &bad), RTD_E_CAN_CONFIG); \
        assert_int_equal(bad, idx);                                           \
    } while (0)
    EXPECT_BAD(1, j[1].can_id = 1);                         /* duplicate id on bus 0 */
    EXPECT_BAD(0, j[0].can_id = 0);                         /* id 0 */
    EXPECT_BAD(0, j[0].can_id = 0x800);                     /* above 11 bits */
    EXPECT_BAD(2, j[2].reply_len = 7);
    EXPECT_BAD(2, j[2].sign = 0);
    EXPECT_BAD(1, j[1].bus = RTD_CAN_MAX_BUSES);
    EXPECT_BAD(0, j[0].range.p_min = j[0].range.p_max);
    EXPECT_BAD(0, j[0].range.kd_min = rtd_from_double(-1.0));
    EXPECT_BAD(0, j[0].range.t_max = rtd_from_double(TOLQ(NAN, NAN, INFINITY)));
    EXPECT_BAD(3, j[3].q_zero = rtd_from_double(INFINITY));
    EXPECT_BAD(0, j[0].can_id = 0x100; j[0].bus = 1);       /* a command id equal to a reply id */
    make_joints(j);
    j[3].can_id = 0x201; /* low byte 0x01, but reply id 0x100 differs from j2's 0: unambiguous */
    assert_int_equal(rtd_mit_config_check(j, NJ, &bad), RTD_OK);
    j[3].reply_id = 0;   /* now (0, 0x01) twice on bus 1 */
    assert_int_equal(rtd_mit_config_check(j, NJ, &bad), RTD_E_CAN_CONFIG);
    assert_int_equal(bad, 3);
    assert_int_equal(rtd_mit_config_check(j, 0, &bad), RTD_E_ARG);
    assert_int_equal(rtd_mit_config_check(NULL, 1, NULL), RTD_E_ARG);
    assert_string_equal(rtd_err_str(RTD_E_CAN_CONFIG),
                        "invalid CAN joint configuration (ids, bus, reply length, sign or ranges)");
}

static void test_mit_reply_ids_for_filters(void **state)
{
    (void)state;
    rtd_mit_joint_t j[NJ];
    make_joints(j);
    uint32_t ids[4] = { 99, 99, 99, 99 };
    assert_int_equal(rtd_mit_reply_ids(j, NJ, 0, ids, 4), 1);
    assert_int_equal(ids[0], 0);
    assert_int_equal(rtd_mit_reply_ids(j, NJ, 1, ids, 4), 2);
    assert_int_equal(ids[0], 0);
    assert_int_equal(ids[1], 0x100);
    assert_int_equal(rtd_mit_reply_ids(j, NJ, 1, ids, 1), 2); /* too small: says how many */
    assert_int_equal(rtd_mit_reply_ids(j, NJ, 5, ids, 4), 0);
}

/* Frame lengths as published by Davis et al. 2007 (135 bits for 8 bytes, 11-bit id; 160 for
 * 29-bit), and the reference's 6 joints at 1 kHz on one bus: 1.5 Mbit/s, refused. */
static void test_mit_bus_load(void **state)
{
    (void)state;
    assert_int_equal(rtd_can_frame_bits_max(8, 0), 135);
    assert_int_equal(rtd_can_frame_bits_max(6, 0), 115);
    assert_int_equal(rtd_can_frame_bits_max(0, 0), 55);
    assert_int_equal(rtd_can_frame_bits_max(8, 1), 160);
    assert_int_equal(rtd_can_frame_bits_max(200, 0), 135);
    rtd_mit_joint_t j[6];
    const rtd_mit_range_t r = RTD_MIT_RANGE_AK80_9;
    for (int i = 0; i < 6; i++) {
        j[i] = (rtd_mit_joint_t){ .can_id = (uint16_t)(i + 1), .bus = 0, .reply_len = 6, .sign = 1, .range = r };
    }
    const rtd_mit_load_cfg_t cfg = { .bitrate_bps = 1000000, .loop_hz = 1000, .warn_ppm = 400000, .limit_ppm = 700000 };
    rtd_mit_bus_load_t l[RTD_CAN_MAX_BUSES];
    assert_int_equal(rtd_mit_bus_load(j, 6, &cfg, l), RTD_E_CAN_BUS_LOAD);
    assert_int_equal(l[0].joints, 6);
    assert_int_equal(l[0].bits_per_period, 6 * (135 + 115));
    assert_true(l[0].bits_per_s == 1500000u);
    assert_int_equal(l[0].load_ppm, 1500000);
    assert_true(l[0].over && l[0].warn);
    assert_int_equal(l[1].joints, 0);
    assert_int_equal(l[1].load_ppm, 0);
    assert_false(l[1].over || l[1].warn);
    /* One bus per leg pair: 2 joints a bus, 500 kbit/s each: warned, not refused. */
    for (int i = 0; i < 6; i++) j[i].bus = (uint8_t)(i / 2);
    assert_int_equal(rtd_mit_bus_load(j, 6, &cfg, l), RTD_OK);
    for (int b = 0; b < 3; b++) {
        assert_int_equal(l[b].load_ppm, 500000);
        assert_true(l[b].warn);
        assert_false(l[b].over);
    }
    /* 8-byte replies at 500 Hz: 2 x 270 x 500 = 270 kbit/s, quiet. */
    for (int i = 0; i < 6; i++) j[i].reply_len = 8;
    rtd_mit_load_cfg_t c2 = cfg;
    c2.loop_hz = 500;
    assert_int_equal(rtd_mit_bus_load(j, 6, &c2, l), RTD_OK);
    assert_int_equal(l[0].load_ppm, 270000);
    assert_false(l[0].warn);
    c2.bitrate_bps = 0;
    assert_int_equal(rtd_mit_bus_load(j, 6, &c2, l), RTD_E_ARG);
}

int main(void)
{
    rtd_test_seed();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mit_named_ranges_are_the_models_list),
        cmocka_unit_test(test_mit_zero_command_packs_to_reference_bytes),
        cmocka_unit_test(test_mit_layout_matches_reference_byte_table),
        cmocka_unit_test(test_mit_rounding_rule_is_firmware_truncation),
        cmocka_unit_test(test_mit_clamps_before_quantising),
        cmocka_unit_test(test_mit_non_finite_command_is_sent_limp),
        cmocka_unit_test(test_mit_command_round_trip_with_sign_and_offset),
        cmocka_unit_test(test_mit_carry_makes_the_mean_torque_exact),
        cmocka_unit_test(test_mit_centred_reply_is_unbiased),
        cmocka_unit_test(test_mit_special_frames),
        cmocka_unit_test(test_mit_reply_decodes_reference_layout),
        cmocka_unit_test(test_mit_reply_position_wraps_like_firmware),
        cmocka_unit_test(test_mit_decoder_invariants_under_random_frames),
        cmocka_unit_test(test_mit_decoder_never_reads_past_len),
        cmocka_unit_test(test_mit_counters_saturate),
        cmocka_unit_test(test_mit_unwrap_multi_turn),
        cmocka_unit_test(test_mit_config_check),
        cmocka_unit_test(test_mit_reply_ids_for_filters),
        cmocka_unit_test(test_mit_bus_load),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
