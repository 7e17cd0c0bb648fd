/*
 * bench - ns per call of each core algorithm on one linked model (a report, not a test).
 *
 * Built once per model: -DBENCH_MODEL=<symbol> -DBENCH_HEADER=<header> name the table.
 * Method: 1024 random states within the joint limits (fixed seed, so runs compare), each
 * algorithm called over all states for BATCH rounds; the median of REPEATS such batches is
 * reported per call. These machines are shared and noisy: compare only figures taken side by
 * side in one run.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rtd/dynamics.h"
#include "rtd/linux/opts.h"
#include BENCH_HEADER

#define N_STATES 1024
#define REPEATS 15
#define MAX_N 64 /* the largest model this bench holds states for */

static double q[N_STATES][MAX_N], qd[N_STATES][MAX_N], qdd[N_STATES][MAX_N];
static rtd_real_t rq[N_STATES][MAX_N], rqd[N_STATES][MAX_N], rqdd[N_STATES][MAX_N];
static rtd_real_t out[MAX_N * MAX_N];
static volatile double sink;

static uint64_t rng = 0x243F6A8885A308D3ull;
static double uniform(double lo, double hi)
{
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return lo + (hi - lo) * ((double)((rng * 0x2545F4914F6CDD1Dull) >> 11) / 9007199254740992.0);
}

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

enum { RNEA, GRAVITY, BIAS, CRBA, FD, FK, JAC, N_ALGOS };
static const char *const names[N_ALGOS] = { "rnea", "gravity", "bias", "crba", "aba (fd)", "fk", "jacobian" };

static void run(const rtd_model_t *m, rtd_ws_t *ws, int algo, int k)
{
    switch (algo) {
    case RNEA: rtd_rnea(m, ws, rq[k], rqd[k], rqdd[k], NULL, 0, out); break;
    case GRAVITY: rtd_gravity(m, ws, rq[k], out); break;
    case BIAS: rtd_bias(m, ws, rq[k], rqd[k], 0, out); break;
    case CRBA: rtd_crba(m, ws, rq[k], out); break;
    case FD: rtd_fd(m, ws, rq[k], rqd[k], rqdd[k], NULL, 0, out); break;
    case FK: {
        rtd_pose_t tool;
        rtd_fk(m, ws, rq[k], &tool);
        out[0] = tool.p.x;
        break;
    }
    case JAC: rtd_jacobian(m, ws, rq[k], out); break;
    }
}

static int print_help(void *ctx, const char *v)
{
    const char *const prog = ctx;
    const rtd_model_t *const m = &BENCH_MODEL;
    (void)v;
    printf("usage: %s [ROUNDS]\n"
           "       %s -h | --help\n"
           "ns per call of each core algorithm on the linked model %s, scalar %s (make bench; a report,\n"
           "not a test): %d random states within the joint limits (a fixed seed, so runs compare), each\n"
           "algorithm called over all of them ROUNDS times (default 20) per batch; the median of %d\n"
           "batches per call, with their min and max. Compare only figures taken side by side.\n"
           "  ROUNDS      rounds over the states per batch (make bench: BENCH_ROUNDS)\n"
           "  -h, --help  this text\n"
           "Exit status: 0 done; 1 the model fails rtd_model_check or is too large; 2 a usage error.\n",
           prog, prog, m->name, RTD_SCALAR_NAME, N_STATES, REPEATS);
    return 0;
}

/* The command line: GO_ON with *batch (ROUNDS, default 20), or the exit status (0 after --help). */
static int parse_args(const char *prog, const int argc, char **argv, int *batch)
{
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
    };
    int first;
    const int r = rtd_opts_parse_words(prog, table, (int)(sizeof table / sizeof table[0]), argc, argv, (void *)prog,
                                       NULL, &first);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    if (argc - first > 1) {
        fprintf(stderr, "%s: one ROUNDS at most, not '%s' too (%s --help)\n", prog, argv[first + 1], prog);
        return 2;
    }
    *batch = first < argc ? atoi(argv[first]) : 20;
    return RTD_OPTS_GO_ON;
}

int main(int argc, char **argv)
{
    const rtd_model_t *m = &BENCH_MODEL;
    const char *const slash = strrchr(argv[0], '/'), *const prog = slash ? slash + 1 : argv[0];
    int batch;
    const int r = parse_args(prog, argc, argv, &batch);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    int bad;
    const rtd_err_t e = rtd_model_check(m, &bad);
    if (e != RTD_OK) {
        fprintf(stderr, "bench: model %s rejected: %s (link %d)\n", m->name, rtd_err_str(e), bad);
        return 1;
    }
    const int n = m->n;
    if (n > MAX_N) {
        fprintf(stderr, "bench: model %s has %d links, this bench holds %d\n", m->name, n, MAX_N);
        return 1;
    }
    for (int k = 0; k < N_STATES; k++) {
        for (int i = 0; i < n; i++) {
            const rtd_link_t *L = &m->links[i];
            const int cont = (L->flags & RTD_LINK_CONTINUOUS) != 0;
            const double lo = cont ? -M_PI : rtd_to_double(L->q_min), hi = cont ? M_PI : rtd_to_double(L->q_max);
            q[k][i] = uniform(lo, hi);
            qd[k][i] = uniform(-1, 1) * rtd_to_double(L->qd_max);
            qdd[k][i] = uniform(-10, 10);
            rq[k][i] = rtd_from_double(q[k][i]);
            rqd[k][i] = rtd_from_double(qd[k][i]);
            rqdd[k][i] = rtd_from_double(qdd[k][i]);
        }
    }
    /* A workspace of exactly n links, as a program that loads its model at run time has it. */
    rtd_ws_t ws;
    const size_t ws_bytes = rtd_ws_bytes(n);
    void *ws_mem = calloc(1, ws_bytes);
    if (!ws_mem || rtd_ws_init(&ws, ws_mem, ws_bytes, n) != RTD_OK) {
        fprintf(stderr, "bench: no workspace for %d links\n", n);
        return 1;
    }
    printf("bench: model %s (%d dof), scalar %s, %d states x %d rounds, median of %d, ns per call\n", m->name, n,
           RTD_SCALAR_NAME, N_STATES, batch, REPEATS);
    for (int a = 0; a < N_ALGOS; a++) {
        double t[REPEATS];
        for (int k = 0; k < N_STATES; k++) run(m, &ws, a, k); /* warm up */
        for (int r = 0; r < REPEATS; r++) {
            const double t0 = now_ns();
            for (int b = 0; b < batch; b++) {
                for (int k = 0; k < N_STATES; k++) run(m, &ws, a, k);
            }
            t[r] = (now_ns() - t0) / ((double)batch * N_STATES);
            sink = rtd_to_double(out[0]);
        }
        qsort(t, REPEATS, sizeof t[0], cmp);
        printf("  %-10s %8.1f ns   (min %.1f, max %.1f)\n", names[a], t[REPEATS / 2], t[0], t[REPEATS - 1]);
    }
    free(ws_mem);
    return 0;
}
