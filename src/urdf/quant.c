/*
 * quant.c - what a link table loses when it is quantised to Q(32-F).F (rtd/quant.h): the one
 * implementation of the rule, used by the URDF reader (src/urdf/urdf.c) and rtd-quantcheck.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtd/quant.h"

typedef enum { Q_SCALAR, Q_VECTOR, Q_TENSOR, Q_ROTATION } qkind_t;

typedef struct {
    const rtd_model_t *model;
    int frac;
    rtd_quant_t *out;
} qctx_t;

double rtd_quant_round(const double x, const int frac, int *saturated)
{
    const double scale = (double)(1L << frac);
    const double v = x * scale, rail = 2147483647.0;
    int sat = 0;
    double q;
    if (v >= rail - 0.5) {
        sat = 1, q = rail / scale;
    } else if (v <= -(rail - 0.5)) {
        sat = 1, q = -rail / scale;
    } else {
        q = copysign(floor(fabs(v) + 0.5), v) / scale;
    }
    if (saturated) {
        *saturated = sat;
    }
    return q;
}

/* The scale a parameter's values are measured against (a scalar: each its own). */
static double qscale(const double *v, const qkind_t kind)
{
    if (kind == Q_VECTOR) {
        return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    if (kind == Q_TENSOR) {
        return fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
    }
    return 1.0;
}

/* "joint 'wrist' inertia.xx", "tool_R[0][1]", "mass". */
static void qname(const qctx_t *c, const int link, const char *field, const qkind_t kind, const int k)
{
    static const char *const vec[3] = { ".x", ".y", ".z" };
    static const char *const ten[6] = { ".xx", ".yy", ".zz", ".xy", ".xz", ".yz" };
    char comp[32] = ""; /* room for any two ints: no truncation to warn of */
    if (kind == Q_VECTOR) {
        snprintf(comp, sizeof comp, "%s", vec[k]);
    } else if (kind == Q_TENSOR) {
        snprintf(comp, sizeof comp, "%s", ten[k]);
    } else if (kind == Q_ROTATION) {
        snprintf(comp, sizeof comp, "[%d][%d]", k / 3, k % 3);
    }
    rtd_quant_t *const o = c->out;
    if (link < 0) {
        snprintf(o->param, sizeof o->param, "%s%s", field, comp);
    } else if (c->model->links[link].name) {
        snprintf(o->param, sizeof o->param, "joint '%.200s' %s%s", c->model->links[link].name, field, comp);
    } else {
        snprintf(o->param, sizeof o->param, "link %d %s%s", link, field, comp);
    }
}

/* One parameter of n values: keep it in *out if one of its values loses more than the worst so far. */
static void qparam(const qctx_t *c, const int link, const char *field, const double *v, const int n, const qkind_t kind)
{
    const double s = qscale(v, kind);
    rtd_quant_t *const o = c->out;
    for (int k = 0; k < n; k++) {
        int sat;
        const double q = rtd_quant_round(v[k], c->frac, &sat);
        const double scale = kind == Q_SCALAR ? fabs(v[k]) : s;
        if (!sat && !(v[k] != 0 && scale > 0)) {
            continue; /* an exact zero */
        }
        const double loss = sat ? INFINITY : fabs(q - v[k]) / scale;
        if (loss > o->loss || o->param[0] == '\0') {
            o->loss = loss, o->link = link, o->value = v[k], o->quantised = q, o->saturated = sat;
            qname(c, link, field, kind, k);
        }
    }
}

static void qscalar(const qctx_t *c, const int link, const char *field, const rtd_real_t x)
{
    const double v = rtd_to_double(x);
    qparam(c, link, field, &v, 1, Q_SCALAR);
}

static void qvec(const qctx_t *c, const int link, const char *field, const rtd_vec3_t p)
{
    const double v[3] = { rtd_to_double(p.x), rtd_to_double(p.y), rtd_to_double(p.z) };
    qparam(c, link, field, v, 3, Q_VECTOR);
}

static void qmat(const qctx_t *c, const int link, const char *field, const rtd_mat3_t *R)
{
    double v[9];
    for (int k = 0; k < 9; k++) {
        v[k] = rtd_to_double(R->m[k / 3][k % 3]);
    }
    qparam(c, link, field, v, 9, Q_ROTATION);
}

static void qlink(const qctx_t *c, const int i)
{
    const rtd_link_t *const L = &c->model->links[i];
    qscalar(c, i, "mass", L->mass);
    qvec(c, i, "com", L->com);
    const rtd_sym3_t *const I = &L->inertia;
    const double t[6] = { rtd_to_double(I->xx), rtd_to_double(I->yy), rtd_to_double(I->zz),
                          rtd_to_double(I->xy), rtd_to_double(I->xz), rtd_to_double(I->yz) };
    qparam(c, i, "inertia", t, 6, Q_TENSOR);
    qmat(c, i, "E", &L->E);
    qvec(c, i, "p", L->p);
    const struct {
        const char *name;
        rtd_real_t v;
    } s[] = { { "armature", L->armature },     { "damping", L->damping }, { "coulomb", L->coulomb },
              { "q_min", L->q_min },           { "q_max", L->q_max },     { "q_soft_min", L->q_soft_min },
              { "q_soft_max", L->q_soft_max }, { "qd_max", L->qd_max },   { "tau_max", L->tau_max } };
    for (unsigned k = 0; k < sizeof s / sizeof s[0]; k++) {
        qscalar(c, i, s[k].name, s[k].v);
    }
}

/* What to change: more fractional bits against a rounding loss, fewer against saturation. */
static void qremedy(const rtd_quant_t *o, const int frac, char *buf, const size_t len)
{
    if (o->saturated && frac > RTD_QUANT_FRAC_MIN) {
        snprintf(buf, len, "fewer fractional bits (QFRAC below %d: a wider range), other units, or SCALAR=f32", frac);
    } else if (!o->saturated && frac < RTD_QUANT_FRAC_MAX) {
        snprintf(buf, len, "more fractional bits (QFRAC above %d), other units, or SCALAR=f32", frac);
    } else {
        snprintf(buf, len, "other units, or SCALAR=f32 (QFRAC %d is the %s rtd/q16.h supports)", frac,
                 o->saturated ? "widest range" : "most fractional bits");
    }
}

static void qmessage(rtd_quant_t *o, const int frac)
{
    char what[64], fix[200];
    const size_t len = sizeof o->message;
    int n = snprintf(o->message, len, "quantised to Q%d.%d, ", 32 - frac, frac);
    if (o->param[0] == '\0') {
        snprintf(o->message + n, len - (size_t)n, "nothing to lose (every parameter is an exact zero)");
        return;
    }
    if (o->saturated) {
        snprintf(what, sizeof what, "saturates (outside the format's range, +-%.6g)", 2147483647.0 / (double)(1L << frac));
    } else {
        snprintf(what, sizeof what, "loses %.2f %%", 100 * o->loss);
    }
    n += snprintf(o->message + n, len - (size_t)n, "the worst parameter is %s = %.6g -> %.6g: %s", o->param, o->value,
                  o->quantised, what);
    qremedy(o, frac, fix, sizeof fix);
    if (o->verdict == RTD_QUANT_REFUSED) {
        char bound[64] = "";
        if (!o->saturated) {
            snprintf(bound, sizeof bound, " (more than the %.0f %% refusal bound)", 100 * RTD_QUANT_REFUSE);
        }
        snprintf(o->message + n, len - (size_t)n, "%s: the fixed-point build needs %s", bound, fix);
    } else if (o->verdict == RTD_QUANT_WARNING) {
        snprintf(o->message + n, len - (size_t)n, " (more than the %.0f %% warning bound): to keep it, build with %s",
                 100 * RTD_QUANT_WARN, fix);
    }
}

rtd_quant_verdict_t rtd_quant_check(const rtd_model_t *model, const int frac, rtd_quant_t *out)
{
    memset(out, 0, sizeof *out);
    out->link = -1;
    if (model == NULL || frac < RTD_QUANT_FRAC_MIN || frac > RTD_QUANT_FRAC_MAX || (model->n > 0 && model->links == NULL)) {
        out->verdict = RTD_QUANT_REFUSED;
        snprintf(out->message, sizeof out->message, "cannot check: no model, or %d fractional bits (rtd/q16.h supports %d to %d)",
                 frac, RTD_QUANT_FRAC_MIN, RTD_QUANT_FRAC_MAX);
        return out->verdict;
    }
    const qctx_t c = { model, frac, out };
    for (int i = 0; i < model->n; i++) {
        qlink(&c, i);
    }
    qvec(&c, -1, "gravity", model->gravity);
    qscalar(&c, -1, "coulomb_v", model->coulomb_v);
    qmat(&c, -1, "tool_R", &model->tool_R);
    qvec(&c, -1, "tool_p", model->tool_p);
    out->verdict = out->saturated || out->loss > RTD_QUANT_REFUSE ? RTD_QUANT_REFUSED
                   : out->loss > RTD_QUANT_WARN                   ? RTD_QUANT_WARNING
                                                                  : RTD_QUANT_OK;
    qmessage(out, frac);
    return out->verdict;
}
