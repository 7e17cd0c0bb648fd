/*
 * opcount - arithmetic operations per call of each core algorithm on one linked model, counted
 * by the counting scalar (rtd/real.h, RTD_SCALAR_COUNT: every rtd_mul, rtd_add, ... executed).
 * Built once per model like bench.c, with the core's dynamics.c and model.c compiled in that
 * scalar. A report, not a test; the counts do not depend on the machine. For the RNEA it also
 * prints the lecture's count (126n - 99 multiplications, 106n - 92 additions: the Newton-Euler
 * operation count) and Balafoutis' (93n - 69, 81n - 66) for this n.
 *
 * usage: opcount-MODEL    prints "ops ALGO MODEL n N mul M add A div D sqrt S sincos C"
 *
 * A table generated with kernels (rtd/kernels.h) is counted twice: its kernels ("ops"), and the
 * general code on a copy of it ("ops-general"); the kernels' dropped products are not counted.
 */
#include <stdio.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/kernels.h"
#include "rtd/linux/opts.h"
#include BENCH_HEADER

rtd_op_count_t rtd_op_count;

#define MAX_N 64

static rtd_real_t q[MAX_N], qd[MAX_N], qdd[MAX_N], out[MAX_N * MAX_N];
static rtd_pose_t tool;

static const char *tag = "ops";

static void report(const char *algo, const rtd_model_t *m)
{
    const rtd_op_count_t c = rtd_op_count;
    printf("%s %-8s %s n %d mul %lu add %lu div %lu sqrt %lu sincos %lu\n", tag, algo, m->name, m->n, c.mul, c.add, c.div,
           c.sqrt, c.sincos);
    memset(&rtd_op_count, 0, sizeof rtd_op_count);
}

static void count_all(const rtd_model_t *m, rtd_ws_t *ws)
{
    memset(&rtd_op_count, 0, sizeof rtd_op_count);
    rtd_rnea(m, ws, q, qd, qdd, NULL, 0, out);
    report("rnea", m);
    rtd_gravity(m, ws, q, out);
    report("gravity", m);
    rtd_bias(m, ws, q, qd, 0, out);
    report("bias", m);
    rtd_crba(m, ws, q, out);
    report("crba", m);
    rtd_fd(m, ws, q, qd, qdd, NULL, 0, out);
    report("aba(fd)", m);
    rtd_fk(m, ws, q, &tool);
    report("fk", m);
}

static int print_help(void *ctx, const char *v)
{
    const char *const prog = ctx;
    (void)v;
    printf("usage: %s\n"
           "       %s -h | --help\n"
           "Arithmetic operations per call of each core algorithm on the linked model %s, counted by the\n"
           "counting scalar (rtd/real.h, RTD_SCALAR_COUNT): one line \"ops ALGO MODEL n N mul M add A div D\n"
           "sqrt S sincos C\" per algorithm, the lecture's and Balafoutis' Newton-Euler counts for this n,\n"
           "and for a table with kernels the general code's counts too (\"ops-general\"). Exact and\n"
           "machine-free (make opcount, make bench).\n"
           "  -h, --help  this text\n"
           "Exit status: 0 done; 1 the model is too large; 2 a usage error.\n",
           prog, prog, BENCH_MODEL.name);
    return 0;
}

int main(int argc, char **argv)
{
    const rtd_model_t *m = &BENCH_MODEL;
    const char *const slash = strrchr(argv[0], '/'), *const prog = slash ? slash + 1 : argv[0];
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
    };
    int rest;
    const int r = rtd_opts_parse(prog, table, (int)(sizeof table / sizeof table[0]), argc, argv, (void *)prog, &rest);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    if (rest < argc) {
        fprintf(stderr, "%s: unexpected argument '%s' (it takes no arguments; %s --help)\n", prog, argv[rest], prog);
        return 2;
    }
    if (m->n > MAX_N) {
        fprintf(stderr, "opcount: %s has %d links, more than %d\n", m->name, m->n, MAX_N);
        return 1;
    }
    RTD_WS_DEFINE(ws, MAX_N);
    for (int i = 0; i < m->n; i++) { /* any state: the counts do not depend on it */
        q[i] = rtd_from_double(0.1 * (i + 1));
        qd[i] = rtd_from_double(0.2 - 0.05 * i);
        qdd[i] = rtd_from_double(0.3 + 0.1 * i);
    }
    count_all(m, &ws);
    if (rtd_kernels_of(m)) {
        const rtd_model_t copy = *m; /* not the kernels' table: the general code */
        tag = "ops-general";
        count_all(&copy, &ws);
        tag = "ops";
    }
    const int n = m->n;
    printf("ops %-8s %s n %d mul %d add %d (the lecture's Newton-Euler count, 126n - 99, 106n - 92)\n", "lecture", m->name,
           n, 126 * n - 99, 106 * n - 92);
    printf("ops %-8s %s n %d mul %d add %d (Balafoutis' recursive Newton-Euler, 93n - 69, 81n - 66)\n", "balafoutis",
           m->name, n, 93 * n - 69, 81 * n - 66);
    return 0;
}
