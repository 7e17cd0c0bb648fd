/*
 * rtd/mit.h - the MIT actuator protocol ("MIT mode" of the Mini Cheetah / CubeMars drives):
 * command and reply frames, special frames, per-joint configuration, unwrapping, bus load.
 *
 * One joint per frame, classic CAN, standard 11-bit ids, fields big-endian (see
 * shared/reference/mit-can-protocol.md). The layout tables below are the single description of
 * the protocol: the codec packs and unpacks through them, and tools/rtd-dbc reads this header to
 * generate the DBC file, so the two cannot drift apart.
 *
 * Joint side and drive side. Configuration maps the joint (what the controller sees) to the
 * drive (what is on the wire):
 *     p_drive = sign (q - q_zero)     v_drive = sign qd     t_drive = sign tau
 * kp and kd are the same on both sides (sign^2 = 1). Commands are given and replies returned on
 * the joint side, in SI units (rad, rad/s, N m, N m/rad, N m s/rad).
 *
 * Quantisation, the rounding rule: a value x of a field with range [lo, hi] and n bits is first
 * clamped to [lo, hi] (the firmware does not clamp: an out-of-range value would corrupt the
 * neighbouring field), then
 *     u = trunc((x - lo) * (2^n - 1) / (hi - lo))
 * the firmware's float_to_uint(): truncation towards zero, which is floor since the operand is
 * >= 0. In f64 and f32 it is evaluated in rtd_real_t in exactly the firmware's order, so it is
 * the firmware's result bit for bit in that scalar; in q16 it is evaluated on the fixed-point
 * integers in 64 bits, exactly (no double, no float anywhere in this codec). The result is also
 * clamped to [0, 2^n - 1] as an integer, so no rounding can reach a neighbouring field.
 * Truncation makes the decoded value lie in (x - 1 LSB, x]: never above the command. With this
 * rule an all-zero command packs to 7F FF 7F F0 00 00 07 FF, as the drives' own tools do.
 * Decoding is the firmware's uint_to_float(): x = u (hi - lo) / (2^n - 1) + lo (in q16 rounded
 * to nearest once, on the integers).
 * (cantools and some drivers round to nearest instead: they differ by at most one LSB.)
 *
 * Decoder invariants (rtd_mit_decode_reply, rtd_mit_decode_cmd), tested in tests/test_mit*.c:
 *   1. it never reads data[i] for i >= frame->len, whatever len holds (0..255);
 *   2. it rejects error frames, remote frames (RTR), extended ids (EFF), frames whose length is
 *      not the joint's configured reply length, frames whose id no joint on that bus replies
 *      with, and replies whose drive-id byte names no joint on that bus;
 *   3. each rejection increments exactly one counter of rtd_mit_diag_t, each acceptance rx_ok;
 *   4. on rejection *out is not written; on acceptance every field of *out is written;
 *   5. it never writes through any pointer but out and diag, and never fails on any byte value.
 * Counters saturate at UINT32_MAX, they never wrap.
 *
 * Memory: none; every object is the caller's. Thread safety: all functions are reentrant; a
 * diagnostics struct or an unwrap state must not be shared between threads.
 */
#ifndef RTD_MIT_H
#define RTD_MIT_H

#include <stdint.h>

#include "rtd/can_frame.h"
#include "rtd/err.h"
#include "rtd/joints.h"
#include "rtd/real.h"

/* Field layouts. X(field, dbc_name, msb_offset, bits): msb_offset counts bits from the most
 * significant bit of data[0] (bit 0) towards the least significant bit of data[7] (bit 63). */
#define RTD_MIT_CMD_LAYOUT(X) \
    X(p, p_des, 0, 16)        \
    X(v, v_des, 16, 12)       \
    X(kp, kp, 28, 12)         \
    X(kd, kd, 40, 12)         \
    X(t, t_ff, 52, 12)
#define RTD_MIT_CMD_LEN 8u
/* The reply; bytes 6 and 7 only in 8-byte replies (newer CubeMars firmware). */
#define RTD_MIT_REPLY_LAYOUT(X)  \
    X(id, drive_id, 0, 8)        \
    X(p, p, 8, 16)               \
    X(v, v, 24, 12)              \
    X(t, t, 36, 12)              \
    X(temp, temperature_degc, 48, 8) \
    X(err, error_code, 56, 8)
#define RTD_MIT_REPLY_LEN_SHORT 6u
#define RTD_MIT_REPLY_LEN_LONG 8u

/* Drive models: X(NAME, p_max, v_max, t_max, kp_max, kd_max); ranges are [-max, max] for
 * p, v, t and [0, max] for kp, kd. Ranges depend on the drive and its firmware version:
 * check the drive's manual; these are starting points, not facts about your drive. */
#define RTD_MIT_MODELS(X)                      \
    X(AK80_9, 12.5, 50.0, 18.0, 500.0, 5.0)   \
    X(AK10_9, 12.5, 50.0, 65.0, 500.0, 5.0)   \
    X(AK80_64, 12.5, 8.0, 144.0, 500.0, 5.0)
/* The model a configuration gets when it names none. */
#define RTD_MIT_MODEL_DEFAULT "AK80_9"

/* Initialiser of an rtd_mit_range_t from a model of RTD_MIT_MODELS, e.g. RTD_MIT_RANGE_AK80_9 (the
 * named ones must hold the list's numbers: tests/test_mit.c compares them). */
#define RTD_MIT_RANGE_SYM(p, v, t, kp, kd) \
    { RTD_C(-(p)), RTD_C(p), RTD_C(-(v)), RTD_C(v), RTD_C(-(t)), RTD_C(t), RTD_C(0.0), RTD_C(kp), RTD_C(0.0), RTD_C(kd) }
#define RTD_MIT_RANGE_AK80_9 RTD_MIT_RANGE_SYM(12.5, 50.0, 18.0, 500.0, 5.0)
#define RTD_MIT_RANGE_AK10_9 RTD_MIT_RANGE_SYM(12.5, 50.0, 65.0, 500.0, 5.0)
#define RTD_MIT_RANGE_AK80_64 RTD_MIT_RANGE_SYM(12.5, 8.0, 144.0, 500.0, 5.0)

/* Ranges of the drive's fields, drive side. Each lo < hi. */
typedef struct {
    rtd_real_t p_min, p_max;   /* rad */
    rtd_real_t v_min, v_max;   /* rad/s */
    rtd_real_t t_min, t_max;   /* N m */
    rtd_real_t kp_min, kp_max; /* N m/rad */
    rtd_real_t kd_min, kd_max; /* N m s/rad */
} rtd_mit_range_t;

/* One joint: which drive, on which bus, how its numbers map to the joint. */
typedef struct {
    uint16_t can_id;    /* the drive's id, 1..0x7FF: commands go to it; its low byte is the
                           drive-id byte of its replies */
    uint16_t reply_id;  /* the id the drive replies with (the host's id, 0 by default) */
    uint8_t bus;        /* bus index, < RTD_CAN_MAX_BUSES */
    uint8_t reply_len;  /* 6 or 8 (RTD_MIT_REPLY_LEN_*) */
    int8_t sign;        /* +1 or -1: -1 where the drive's axis is inverted */
    rtd_real_t q_zero;  /* joint position at which the drive reports p = 0, rad */
    rtd_mit_range_t range;
} rtd_mit_joint_t;

/* A command, joint side. */
typedef struct {
    rtd_real_t q;   /* desired position, rad */
    rtd_real_t qd;  /* desired velocity, rad/s */
    rtd_real_t kp;  /* N m/rad */
    rtd_real_t kd;  /* N m s/rad */
    rtd_real_t tau; /* feed-forward torque, N m */
} rtd_mit_cmd_t;

/* Raw field values, as on the wire. */
typedef struct {
    uint16_t p;
    uint16_t v, kp, kd, t;
} rtd_mit_raw_cmd_t;

/* A decoded reply, joint side. */
typedef struct {
    int16_t joint;        /* index into the joint table */
    uint8_t has_status;   /* 1 for 8-byte replies: temp_c and error_code are valid */
    uint8_t error_code;   /* RTD_MIT_DRIVE_* (0 none) */
    int16_t temp_c;       /* drive temperature, degrees Celsius (byte 6, as sent) */
    uint16_t p_raw;       /* the position field as sent: input of rtd_mit_unwrap() */
    uint16_t v_raw, t_raw;
    rtd_real_t q;         /* position, rad, wrapped at the drive's +-p range (see rtd_mit_unwrap) */
    rtd_real_t qd;        /* velocity, rad/s */
    rtd_real_t tau;       /* torque, N m */
    int64_t timestamp_ns; /* copied from the frame */
} rtd_mit_reply_t;

/* Error codes in byte 7 of 8-byte replies. */
enum {
    RTD_MIT_DRIVE_OK = 0,
    RTD_MIT_DRIVE_OVER_TEMPERATURE = 1,
    RTD_MIT_DRIVE_OVER_CURRENT = 2,
    RTD_MIT_DRIVE_OVER_VOLTAGE = 3,
    RTD_MIT_DRIVE_UNDER_VOLTAGE = 4,
    RTD_MIT_DRIVE_ENCODER = 5,
    RTD_MIT_DRIVE_PHASE_UNBALANCE = 6
};

/* The special frames: the last byte of FF FF FF FF FF FF FF xx. */
typedef enum {
    RTD_MIT_ENTER_MOTOR_MODE = 0xFC, /* the drive starts applying commands */
    RTD_MIT_EXIT_MOTOR_MODE = 0xFD,  /* the drive stops applying torque */
    RTD_MIT_SET_ZERO = 0xFE          /* current position becomes zero; the drive is quiet ~1 s */
} rtd_mit_special_t;

/* Runtime counters; the codec only increments them (saturating). Zero it once. */
typedef struct {
    uint32_t rx_ok;            /* replies accepted */
    uint32_t rx_error_frame;   /* rejected: error frame (RTD_CAN_FLAG_ERR) */
    uint32_t rx_rtr;           /* rejected: remote frame */
    uint32_t rx_eff;           /* rejected: extended identifier */
    uint32_t rx_foreign_id;    /* rejected: no joint on this bus replies with this id */
    uint32_t rx_unknown_drive; /* rejected: drive-id byte names no joint on this bus and id */
    uint32_t rx_bad_len;       /* rejected: length is not the joint's reply length */
    uint32_t rx_drive_error;   /* accepted replies with a non-zero error code */
    uint32_t tx_clamped;       /* command fields clamped into their range */
    uint32_t tx_not_finite;    /* commands with a non-finite field, sent limp instead */
} rtd_mit_diag_t;

/* Reasons a decoder rejects a frame (negative return values of the decoders). */
typedef enum {
    RTD_MIT_REJECT_ERROR_FRAME = -1,
    RTD_MIT_REJECT_RTR = -2,
    RTD_MIT_REJECT_EFF = -3,
    RTD_MIT_REJECT_FOREIGN_ID = -4,
    RTD_MIT_REJECT_UNKNOWN_DRIVE = -5,
    RTD_MIT_REJECT_BAD_LEN = -6,
    RTD_MIT_REJECT_SPECIAL = -7 /* rtd_mit_decode_cmd only: a special frame, see *special */
} rtd_mit_reject_t;

/* ------------------------------------------------------------------ configuration (start-up) */

/* Check one joint: ids in range, bus < RTD_CAN_MAX_BUSES, reply_len 6 or 8, sign +-1, every
 * range finite with lo < hi, kp_min and kd_min >= 0, q_zero finite. RTD_E_CAN_CONFIG otherwise. */
RTD_MUST_USE rtd_err_t rtd_mit_joint_check(const rtd_mit_joint_t *j);
/* Check a table of n joints (1..RTD_MIT_MAX_JOINTS): each joint, and on each bus no two joints
 * with the same can_id or with the same (reply_id, low byte of can_id), and no can_id equal to
 * a reply_id. *bad is set to the index of the first offending joint (-1 when ok; may be NULL). */
#define RTD_MIT_MAX_JOINTS 32
RTD_MUST_USE rtd_err_t rtd_mit_config_check(const rtd_mit_joint_t *joints, int n, int *bad);

/* The distinct reply ids of the joints on bus `bus`, for the kernel filter: writes at most max
 * ids to ids[] and returns how many there are (may exceed max: then the filter must not be
 * built). */
int rtd_mit_reply_ids(const rtd_mit_joint_t *joints, int n, uint8_t bus, uint32_t *ids, int max);

/* ----------------------------------------------------------------------- encode (hot path) */

/* One field: clamp then quantise by the rounding rule above. Pure; *clamped set to 1 if x was
 * outside [lo, hi] (NaN is not handled here: callers check finiteness). bits 1..16. */
uint16_t rtd_mit_quantise(rtd_real_t x, rtd_real_t lo, rtd_real_t hi, unsigned bits, int *clamped);
/* Inverse: u (hi - lo) / (2^bits - 1) + lo. */
rtd_real_t rtd_mit_dequantise(uint32_t u, rtd_real_t lo, rtd_real_t hi, unsigned bits);

/* The command frame for joint j (validated by rtd_mit_joint_check): maps the joint side to the
 * drive side, clamps each field into its range (counting tx_clamped once per clamped field) and
 * packs. A command with any non-finite field is replaced by a limp one (kp = kd = tau = 0,
 * q and qd at the drive's zero) and counted in tx_not_finite. Writes every field of *out:
 * id = can_id, len 8, flags 0, bus = j->bus. O(1), no failure mode. diag may be NULL. */
void rtd_mit_pack_cmd(const rtd_mit_joint_t *j, const rtd_mit_cmd_t *cmd, rtd_can_frame_t *out,
                      rtd_mit_diag_t *diag);
/* A drive truncates each reply field: the code c stands for every value in [c, c + 1) LSB, and
 * its decoded value is the bottom of that cell, half an LSB low on average. This moves q, qd and
 * tau of a decoded reply to the centres of their cells (joint side: by sign LSB / 2). Where
 * the drive's position wraps or saturates (out of its range) the centre is no better. */
void rtd_mit_centre_reply(const rtd_mit_joint_t *j, rtd_mit_reply_t *r);

/* rtd_mit_pack_cmd with error feedback on the torque field: the torque sent also makes up
 * for the truncation of the position and velocity fields and for the torque field's own error
 * of the previous frame, kept in *carry (drive side, N m; start it at 0, one per joint), so
 * that the torque the drive applies averages to the law's over a few frames instead of
 * falling short by half an LSB (0.035 N m on an AK80-64) every period. A clamped or limp
 * frame sets *carry to 0. */
void rtd_mit_pack_cmd_carry(const rtd_mit_joint_t *j, const rtd_mit_cmd_t *cmd, rtd_real_t *carry,
                            rtd_can_frame_t *out, rtd_mit_diag_t *diag);
/* The same from raw field values (no mapping, no clamping beyond the field widths). */
void rtd_mit_pack_raw_cmd(const rtd_mit_joint_t *j, const rtd_mit_raw_cmd_t *raw, rtd_can_frame_t *out);
/* A special frame for joint j. */
void rtd_mit_pack_special(const rtd_mit_joint_t *j, rtd_mit_special_t which, rtd_can_frame_t *out);

/* A reply as drive j would send it (for simulators and tests): joint-side q (wrapped into the
 * drive's range by the field's 16-bit overflow, as the firmware does), qd, tau; temperature and
 * error code are sent when j->reply_len is 8. */
void rtd_mit_pack_reply(const rtd_mit_joint_t *j, rtd_real_t q, rtd_real_t qd, rtd_real_t tau,
                        int16_t temp_c, uint8_t error_code, rtd_can_frame_t *out);

/* ----------------------------------------------------------------------- decode (hot path) */

/* A received frame from bus f->bus: returns the joint index (>= 0) and fills *out, or a
 * negative rtd_mit_reject_t. Invariants: see the top of this header. O(n). diag may be NULL. */
int rtd_mit_decode_reply(const rtd_mit_joint_t *joints, int n, const rtd_can_frame_t *f,
                         rtd_mit_reply_t *out, rtd_mit_diag_t *diag);

/* A command frame as a drive receives it (simulators, tests, log checks): returns the joint
 * index and fills *out (joint side) and *raw (may be NULL), or a negative rtd_mit_reject_t;
 * special frames return RTD_MIT_REJECT_SPECIAL with *special set (may be NULL). Unlike the
 * firmware it demands len == 8. Same invariants as rtd_mit_decode_reply; diag may be NULL. */
int rtd_mit_decode_cmd(const rtd_mit_joint_t *joints, int n, const rtd_can_frame_t *f,
                       rtd_mit_cmd_t *out, rtd_mit_raw_cmd_t *raw, rtd_mit_special_t *special,
                       rtd_mit_diag_t *diag);

/* ------------------------------------------------------------------------------ unwrapping */

/* Multi-turn position from the wrapped 16-bit position field. The drive's position field
 * overflows modulo 2^16 counts (the firmware's cast to a 16-bit field), so unwrapping works on
 * counts: each new p_raw moves the count by the signed 16-bit difference to the previous one.
 * Correct while the joint moves less than half the range (12.5 rad for +-12.5) between two
 * replies. The first call after rtd_mit_unwrap_reset() takes p_raw as it is. Caller-owned state,
 * one per joint. Returns the joint-side position, rad. */
typedef struct {
    int64_t counts;   /* unwrapped position in counts above the field's zero (u = 0) */
    uint16_t last_raw;
    uint8_t valid;
} rtd_mit_unwrap_t;
void rtd_mit_unwrap_reset(rtd_mit_unwrap_t *s);
rtd_real_t rtd_mit_unwrap(rtd_mit_unwrap_t *s, const rtd_mit_joint_t *j, uint16_t p_raw);

/* -------------------------------------------------------------------------------- bus load */

typedef struct {
    uint32_t bitrate_bps; /* nominal bit rate, e.g. 1000000 */
    uint32_t loop_hz;     /* control loop rate: one command and one reply per joint per period */
    uint32_t warn_ppm;    /* warn above this load, parts per million of the bit rate */
    uint32_t limit_ppm;   /* refuse above this load (700000 = 70 %) */
} rtd_mit_load_cfg_t;

typedef struct {
    uint32_t joints;      /* joints on the bus */
    uint32_t bits_per_period; /* worst case, rtd_can_frame_bits_max() of each frame */
    uint64_t bits_per_s;
    uint32_t load_ppm;    /* bits_per_s / bitrate, parts per million (may exceed 1000000) */
    uint8_t warn;         /* load above warn_ppm */
    uint8_t over;         /* load above limit_ppm */
} rtd_mit_bus_load_t;

/* The worst-case load each bus carries: per joint and period one 8-byte command and one reply
 * of the joint's reply length, each rtd_can_frame_bits_max() bits. Fills load[b] for every b <
 * RTD_CAN_MAX_BUSES (zero for unused buses). Returns RTD_OK, RTD_E_CAN_BUS_LOAD if any bus is
 * over limit_ppm (load[] is filled anyway, so the caller can say which), RTD_E_ARG on a zero
 * bit rate or loop rate. Integer arithmetic only. */
RTD_MUST_USE rtd_err_t rtd_mit_bus_load(const rtd_mit_joint_t *joints, int n, const rtd_mit_load_cfg_t *cfg,
                                        rtd_mit_bus_load_t load[RTD_CAN_MAX_BUSES]);

#endif /* RTD_MIT_H */
