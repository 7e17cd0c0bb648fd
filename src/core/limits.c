/* Torque limits and the rate limiter (rtd/limits.h). */
#include "rtd/limits.h"

rtd_real_t rtd_limit_derate(const rtd_limit_t *L, const int has_temp, const rtd_real_t temp_c)
{
    if (!has_temp || rtd_lt(temp_c, L->temp_warn_c)) {
        return rtd_one();
    }
    if (!rtd_lt(temp_c, L->temp_max_c) || !rtd_lt(L->temp_warn_c, L->temp_max_c)) {
        return L->derate_min;
    }
    const rtd_real_t x = rtd_div(rtd_sub(temp_c, L->temp_warn_c), rtd_sub(L->temp_max_c, L->temp_warn_c));
    return rtd_sub(rtd_one(), rtd_mul(rtd_sub(rtd_one(), L->derate_min), x));
}

rtd_real_t rtd_limit_torque(const rtd_limit_t *L, const rtd_real_t target, const rtd_real_t prev, const rtd_real_t bias,
                            const rtd_real_t q, const rtd_real_t qd, const int has_temp, const rtd_real_t temp_c,
                            unsigned *flags)
{
    unsigned f = 0;
    const rtd_real_t derate = rtd_limit_derate(L, has_temp, temp_c);
    if (rtd_lt(derate, rtd_one())) {
        f |= RTD_LIM_DERATED;
    }
    const rtd_real_t lim = rtd_mul(L->tau_max, derate);
    /* bounds of the total torque tau + bias */
    rtd_real_t lo = rtd_neg(lim), hi = lim;
    const rtd_real_t total = rtd_add(target, bias);
    if (rtd_gt(total, hi) || rtd_lt(total, lo)) {
        f |= RTD_LIM_CLAMPED;
    }
    if (L->has_q_limits) {
        if (rtd_ge(q, L->q_max) && rtd_gt(hi, rtd_zero())) {
            hi = rtd_zero();
            if (rtd_gt(total, hi)) f |= RTD_LIM_POS;
        }
        if (rtd_le(q, L->q_min) && rtd_lt(lo, rtd_zero())) {
            lo = rtd_zero();
            if (rtd_lt(total, lo)) f |= RTD_LIM_POS;
        }
    }
    if (rtd_gt(qd, L->qd_max)) {
        hi = rtd_min(hi, rtd_zero());
        if (rtd_gt(total, hi)) f |= RTD_LIM_VEL;
    }
    if (rtd_lt(qd, rtd_neg(L->qd_max))) {
        lo = rtd_max(lo, rtd_zero());
        if (rtd_lt(total, lo)) f |= RTD_LIM_VEL;
    }
    /* 1. rate */
    rtd_real_t tau = rtd_clamp(target, rtd_sub(prev, L->step_max), rtd_add(prev, L->step_max));
    if (!rtd_is_zero(rtd_sub(tau, target))) {
        f |= RTD_LIM_RATE;
    }
    /* 2. bounds, on tau + bias */
    tau = rtd_clamp(tau, rtd_sub(lo, bias), rtd_sub(hi, bias));
    *flags = f;
    return tau;
}
