/* rtd-side.h - the rtdyn side of bench-compare (rtd-side.c, plain C built with the project's
 * flags): a URDF loaded at run time with rtd_urdf_load, or the same robot's table generated with
 * kernels at build time (rtdb_compiled), a workspace sized by rtd_ws_bytes, and
 * one entry point per algorithm with the harness's signature void (void *ctx, int k), k the
 * state. Outputs go to static arrays. */
#ifndef BENCH_RTD_SIDE_H
#define BENCH_RTD_SIDE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RTDB_MAX_N 32      /* degrees of freedom */
#define RTDB_MAX_STATES 64

typedef struct rtdb rtdb_t;

/* locks: "J[=V],..." or "" ; tip: a link name or NULL. NULL on error (err says why). */
rtdb_t *rtdb_load(const char *urdf, const char *tip, const char *locks, char *err, size_t err_len);
/* The same robot as the table generated with kernels at build time (rtd/kernels.h; the robot's
 * name as on the command line), states and names following `like`. NULL on error. */
rtdb_t *rtdb_compiled(const rtdb_t *like, const char *robot, char *err, size_t err_len);
void rtdb_free(rtdb_t *b);
int rtdb_n(const rtdb_t *b);
const char *rtdb_joint_name(const rtdb_t *b, int i);
const char *rtdb_tip(const rtdb_t *b); /* the link whose frame fk reports, or NULL */
/* Limits of joint i for sampling: unknown position limits -> -pi..pi, unknown velocity -> 2 rad/s,
 * unknown effort -> 50. */
void rtdb_limits(const rtdb_t *b, int i, double *q_lo, double *q_hi, double *qd_max, double *tau_max);
/* State k (k < RTDB_MAX_STATES): n values each, copied into static arrays. */
void rtdb_set_state(rtdb_t *b, int k, const double *q, const double *qd, const double *qdd, const double *tau);

/* Entry points (ctx: the rtdb_t). */
void rtdb_rnea(void *ctx, int k);
void rtdb_gravity(void *ctx, int k);
void rtdb_crba(void *ctx, int k);
void rtdb_aba(void *ctx, int k);
void rtdb_fk(void *ctx, int k);

/* The last output: n values (rnea, gravity, aba), n*n row-major (crba), or for fk 12: the tool
 * position then its rotation row by row. */
const double *rtdb_out(const rtdb_t *b);
void rtdb_fk_out(const rtdb_t *b, double out12[12]);

#ifdef __cplusplus
}
#endif
#endif
