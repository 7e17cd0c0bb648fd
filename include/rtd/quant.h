/*
 * rtd/quant.h - what a link table loses when it is quantised to the fixed-point scalar.
 *
 * The one implementation of the rule (hosted C: src/urdf/quant.c, in librtd-urdf.a). The URDF
 * reader applies it when asked (rtd_urdf_opts_t.q_frac: rtd-urdf2c --q-frac F, which mk/urdf.mk
 * passes for SCALAR=q16 builds); build/f64/rtd-quantcheck applies it to a URDF file or to a
 * compiled-in table. Give it the table as the f64 build sees it: a table that is already
 * fixed point has nothing left to lose.
 *
 * Every parameter is rounded to Q(32-F).F as RTD_C does (nearest, ties away from zero,
 * saturating at +-(2^31 - 1) 2^-F). Its loss is the rounding error as a fraction of the scale
 * the dynamics see it at:
 *   a scalar (mass, armature, damping, coulomb, limits, coulomb_v)   its own magnitude
 *   a vector (p, com, tool_p, gravity)                               the vector's length
 *   an inertia tensor                                                its largest diagonal entry
 *   a rotation (E, tool_R)                                           1 (its columns are unit vectors)
 * so a product of inertia of 1e-9 next to moments of 1e-2 loses nothing that matters, while a
 * moment of 2e-5 kg m^2 (about one LSB of Q16.16) loses a quarter of itself. Exact zeros lose
 * nothing; a value outside the format's range saturates and loses everything.
 *
 * Verdict on the worst parameter: above RTD_QUANT_WARN (1 %) a warning; above RTD_QUANT_REFUSE
 * (25 %), or on any saturation, a refusal: the fixed-point dynamics would be wrong by more than
 * a rounding error.
 */
#ifndef RTD_QUANT_H
#define RTD_QUANT_H

#include <stddef.h>

#include "rtd/model.h"

#define RTD_QUANT_WARN 0.01
#define RTD_QUANT_REFUSE 0.25
#define RTD_QUANT_FRAC_MIN 14 /* the formats rtd/q16.h supports */
#define RTD_QUANT_FRAC_MAX 24

typedef enum {
    RTD_QUANT_OK = 0,      /* nothing loses more than the warning bound */
    RTD_QUANT_WARNING = 1, /* the worst parameter loses more than 1 % */
    RTD_QUANT_REFUSED = 2  /* more than 25 %, or a value outside the range */
} rtd_quant_verdict_t;

typedef struct {
    rtd_quant_verdict_t verdict;
    int link;             /* the worst parameter's link; -1: a model-wide one (or none) */
    char param[300];      /* "joint 'wrist' inertia.xx", "tool_R[0][1]"; "" when nothing loses anything */
    double value;         /* the parameter, and what the format makes of it */
    double quantised;
    double loss;          /* a fraction of its scale; INFINITY when it saturates; 0 when nothing loses */
    int saturated;
    char message[1024];   /* one line: the format, the worst parameter, the bound passed and what to change */
} rtd_quant_t;

/* RTD_C(x) of a Q(32-frac).frac build, as a real number; *saturated (if not NULL) set when x is
 * outside the range (the result is then the rail). */
double rtd_quant_round(double x, int frac, int *saturated);

/* Check every parameter of the model for a build with frac fractional bits (14 to 24) and fill
 * *out. Returns out->verdict. */
rtd_quant_verdict_t rtd_quant_check(const rtd_model_t *model, int frac, rtd_quant_t *out);

#endif /* RTD_QUANT_H */
