/* rtd-side.c - the rtdyn side of bench-compare (see rtd-side.h and bench-compare.cpp). */
#include "rtd-side.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/kernels.h"
#include "rtd/urdf.h"

struct rtdb {
    rtd_urdf_t *urdf; /* NULL for a compiled table's side (rtdb_compiled) */
    const rtd_model_t *model;
    const rtdb_t *like; /* the run-time side a compiled one follows (names, limits, tip) */
    rtd_ws_t ws;
    void *ws_mem;
};

/* The tables generated with kernels for the robots (mk/bench-compare.mk: RTDB_COMPILED, a list
 * X(name) X(name)...; the symbols rtd_model_bc_NAME). */
#if defined(RTDB_COMPILED)
#define X(name) extern const rtd_model_t rtd_model_bc_##name;
RTDB_COMPILED
#undef X
static const struct {
    const char *robot;
    const rtd_model_t *model;
} compiled[] = {
#define X(name) { #name, &rtd_model_bc_##name },
    RTDB_COMPILED
#undef X
};
#define N_COMPILED (sizeof compiled / sizeof compiled[0])
#endif

static int make_ws(rtdb_t *b, char *err, size_t err_len);

/* Inputs and outputs: static storage, as firmware would have it. */
static double st_q[RTDB_MAX_STATES][RTDB_MAX_N], st_qd[RTDB_MAX_STATES][RTDB_MAX_N];
static double st_qdd[RTDB_MAX_STATES][RTDB_MAX_N], st_tau[RTDB_MAX_STATES][RTDB_MAX_N];
static double out[RTDB_MAX_N * RTDB_MAX_N];
static rtd_pose_t out_pose;

rtdb_t *rtdb_load(const char *urdf, const char *tip, const char *locks, char *err, size_t err_len)
{
    rtd_urdf_joint_value_t lock[16];
    char buf[512];
    int n_locks = 0;
    if (locks && *locks) {
        snprintf(buf, sizeof buf, "%s", locks);
        n_locks = rtd_urdf_parse_values(buf, lock, 16, 0, err, err_len);
        if (n_locks < 0)
            return NULL;
    }
    rtd_urdf_opts_t opts;
    memset(&opts, 0, sizeof opts);
    opts.tip = tip;
    opts.locks = lock;
    opts.n_locks = (size_t)n_locks;
    rtdb_t *b = calloc(1, sizeof *b);
    if (!b) {
        snprintf(err, err_len, "out of memory");
        return NULL;
    }
    if (rtd_urdf_load(urdf, &opts, &b->urdf, err, err_len) != RTD_OK) {
        free(b);
        return NULL;
    }
    b->model = rtd_urdf_model(b->urdf);
    int n = (int)b->model->n;
    if (n > RTDB_MAX_N) {
        snprintf(err, err_len, "%d degrees of freedom, more than %d", n, RTDB_MAX_N);
        rtdb_free(b);
        return NULL;
    }
    if (make_ws(b, err, err_len) != 0) {
        rtdb_free(b);
        return NULL;
    }
    return b;
}

static int make_ws(rtdb_t *b, char *err, size_t err_len)
{
    const int n = (int)b->model->n;
    const size_t bytes = rtd_ws_bytes(n);
    b->ws_mem = malloc(bytes);
    if (!b->ws_mem || rtd_ws_init(&b->ws, b->ws_mem, bytes, n) != RTD_OK || !rtd_ws_fits(&b->ws, b->model)) {
        snprintf(err, err_len, "workspace for %d links", n);
        return -1;
    }
    return 0;
}

rtdb_t *rtdb_compiled(const rtdb_t *like, const char *robot, char *err, size_t err_len)
{
    const rtd_model_t *m = NULL;
#if defined(RTDB_COMPILED)
    for (size_t k = 0; k < N_COMPILED; k++) {
        if (strcmp(compiled[k].robot, robot) == 0)
            m = compiled[k].model;
    }
#endif
    if (!m) {
        snprintf(err, err_len, "no table compiled for '%s'", robot);
        return NULL;
    }
    int bad = -1;
    if (rtd_model_check(m, &bad) != RTD_OK || !rtd_kernels_of(m)) {
        snprintf(err, err_len, "compiled table '%s': refused by rtd_model_check (link %d) or without kernels", robot, bad);
        return NULL;
    }
    if (m->n != like->model->n) {
        snprintf(err, err_len, "compiled table '%s': %d links, the URDF read at run time %d", robot, m->n, like->model->n);
        return NULL;
    }
    for (int i = 0; i < m->n; i++) {
        if (strcmp(m->links[i].name, like->model->links[i].name) != 0) {
            snprintf(err, err_len, "compiled table '%s': joint %d is '%s', at run time '%s'", robot, i, m->links[i].name,
                     like->model->links[i].name);
            return NULL;
        }
    }
    rtdb_t *b = calloc(1, sizeof *b);
    if (!b) {
        snprintf(err, err_len, "out of memory");
        return NULL;
    }
    b->model = m;
    b->like = like;
    if (make_ws(b, err, err_len) != 0) {
        rtdb_free(b);
        return NULL;
    }
    return b;
}

void rtdb_free(rtdb_t *b)
{
    if (!b)
        return;
    rtd_urdf_free(b->urdf);
    free(b->ws_mem);
    free(b);
}

int rtdb_n(const rtdb_t *b) { return (int)b->model->n; }
const char *rtdb_joint_name(const rtdb_t *b, int i) { return b->model->links[i].name; }
const char *rtdb_tip(const rtdb_t *b) { return rtd_urdf_tip(b->like ? b->like->urdf : b->urdf); }

void rtdb_limits(const rtdb_t *b, int i, double *q_lo, double *q_hi, double *qd_max, double *tau_max)
{
    const rtd_link_t *l = &b->model->links[i];
    int known = !(l->flags & (RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN)) && l->q_min < l->q_max;
    *q_lo = known ? l->q_min : -M_PI;
    *q_hi = known ? l->q_max : M_PI;
    *qd_max = l->qd_max > 0 ? l->qd_max : 2.0;
    *tau_max = l->tau_max > 0 ? l->tau_max : 50.0;
}

void rtdb_set_state(rtdb_t *b, int k, const double *q, const double *qd, const double *qdd, const double *tau)
{
    size_t bytes = sizeof(double) * b->model->n;
    memcpy(st_q[k], q, bytes);
    memcpy(st_qd[k], qd, bytes);
    memcpy(st_qdd[k], qdd, bytes);
    memcpy(st_tau[k], tau, bytes);
}

void rtdb_rnea(void *ctx, int k)
{
    rtdb_t *b = ctx;
    rtd_rnea(b->model, &b->ws, st_q[k], st_qd[k], st_qdd[k], NULL, 0, out);
}

void rtdb_gravity(void *ctx, int k)
{
    rtdb_t *b = ctx;
    rtd_gravity(b->model, &b->ws, st_q[k], out);
}

void rtdb_crba(void *ctx, int k)
{
    rtdb_t *b = ctx;
    rtd_crba(b->model, &b->ws, st_q[k], out);
}

void rtdb_aba(void *ctx, int k)
{
    rtdb_t *b = ctx;
    rtd_fd(b->model, &b->ws, st_q[k], st_qd[k], st_tau[k], NULL, 0, out);
}

void rtdb_fk(void *ctx, int k)
{
    rtdb_t *b = ctx;
    rtd_fk(b->model, &b->ws, st_q[k], &out_pose);
}

const double *rtdb_out(const rtdb_t *b)
{
    (void)b;
    return out;
}

void rtdb_fk_out(const rtdb_t *b, double o[12])
{
    (void)b;
    o[0] = out_pose.p.x;
    o[1] = out_pose.p.y;
    o[2] = out_pose.p.z;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            o[3 + 3 * r + c] = out_pose.R.m[r][c];
}
