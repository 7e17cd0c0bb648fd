/*
 * rtd/limits.h - the limits applied to every torque after the controller and before the bus.
 *
 * For one joint, from the torque the controller asks for (target) and the one sent in the
 * previous period (prev), in this order:
 *  1. rate:     |tau - prev| <= step_max (N m per period; fault row 13);
 *  2. bounds on the total torque the joint receives, tau + bias, where bias is the torque the
 *     drive adds by itself (its own kp/kd on the drive, predicted from the measured state; 0
 *     for a pure torque command):
 *       |tau + bias| <= tau_max * derate                                           (row 12)
 *       at or beyond q_max: tau + bias <= 0; at or below q_min: tau + bias >= 0    (row 14)
 *       qd > qd_max: tau + bias <= 0; qd < -qd_max: tau + bias >= 0                (row 15)
 *     derate = 1 below temp_warn_c, falling linearly to derate_min at temp_max_c  (row 16).
 * The bounds always win over the rate: a torque that a tightened bound (a joint reaching its
 * limit) makes illegal moves towards zero at once rather than at the rate limit, so the only
 * rate-limit exceptions are steps towards zero caused by a safety bound.
 * Every bound contains zero, so the result is finite and inside the joint's limit whenever the
 * inputs are finite.
 *
 * Memory: none. O(1). Pure; any thread.
 */
#ifndef RTD_LIMITS_H
#define RTD_LIMITS_H

#include <stdint.h>

#include "rtd/real.h"

typedef struct {
    rtd_real_t tau_max;        /* N m (N), > 0 */
    rtd_real_t step_max;       /* N m per period, > 0 */
    rtd_real_t q_min, q_max;   /* rad (m); ignored when !has_q_limits */
    uint8_t has_q_limits;
    rtd_real_t qd_max;         /* rad/s (m/s), > 0 */
    rtd_real_t temp_warn_c;    /* derating starts, degrees C */
    rtd_real_t temp_max_c;     /* derating reaches derate_min (and the supervisor stops) */
    rtd_real_t derate_min;     /* 0..1 */
} rtd_limit_t;

/* rtd_limit_torque flags: which rules acted. */
#define RTD_LIM_CLAMPED 0x01u /* the target exceeded the (derated) torque limit */
#define RTD_LIM_RATE    0x02u /* the rate limit changed the torque */
#define RTD_LIM_POS     0x04u /* a position-limit bound acted */
#define RTD_LIM_VEL     0x08u /* a velocity-limit bound acted */
#define RTD_LIM_DERATED 0x10u /* the temperature derated the limit */

/* The derating factor at temperature temp_c (1 when has_temp is 0). */
rtd_real_t rtd_limit_derate(const rtd_limit_t *L, int has_temp, rtd_real_t temp_c);

/* The limited torque (see above); *flags (not NULL) receives RTD_LIM_* bits. */
rtd_real_t rtd_limit_torque(const rtd_limit_t *L, rtd_real_t target, rtd_real_t prev, rtd_real_t bias, rtd_real_t q,
                            rtd_real_t qd, int has_temp, rtd_real_t temp_c, unsigned *flags);

#endif /* RTD_LIMITS_H */
