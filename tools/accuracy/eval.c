/*
 * eval - evaluate one linked model in the build's scalar over a list of states (host tool of
 * `make accuracy` and of the golden vectors; not part of the core).
 *
 * Built once per model and scalar: -DEVAL_MODEL=<symbol> -DEVAL_HEADER=<header>.
 *   eval states N SEED   print N random states within the joint limits, one per line:
 *                        q[n] qd[n] qdd[n] (%.17g). q uniform in [q_min, q_max] ([-pi, pi] for a
 *                        continuous joint or unknown limits), qd in +-qd_max (+-QD_UNKNOWN where it is
 *                        unknown), qdd in +-QDD_MAX (10 rad/s^2 or m/s^2).
 *   eval run             read such lines from stdin; for each print, %.17g, in this order:
 *                        tau[n]   rtd_rnea(q, qd, qdd) with friction
 *                        g[n]     rtd_gravity(q)
 *                        M[n*n]   rtd_crba(q)
 *                        qdd[n]   rtd_fd(q, qd, tau_ref) with friction, tau_ref = the f64 tau
 *                                 when it is given as a 4th group on the line, else this tau
 *                        tool[3]  rtd_fk tool position
 *                        sat      (q16 only: saturations counted over the line, else 0)
 * The first line of `run` output is "# model NAME n N scalar S tau_max T1 ... Tn".
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/linux/opts.h"
#include EVAL_HEADER

#define QDD_MAX 10.0
/* The velocity range sampled where the model does not know qd_max (rtd/model.h: 0): what the
 * double pendulum's table carried while the generator filled its exporter's zeros (10 rad/s). */
#define QD_UNKNOWN 10.0
#define MAX_N 64 /* the largest model eval holds */

static uint64_t rng;
static double uniform(const double lo, const double hi) /* splitmix64 */
{
    uint64_t z = (rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * ((double)(z >> 11) / 9007199254740992.0);
}

static void print_row(const rtd_real_t *x, const int count)
{
    for (int i = 0; i < count; i++) {
        printf(" %.17g", rtd_to_double(x[i]));
    }
}

static uint32_t saturations(void)
{
#if defined(RTD_SCALAR_Q16)
    return rtd_q16_diag_total();
#else
    return 0;
#endif
}

/* The command line's context: the program's name and its model, for --help. */
typedef struct {
    const char *prog;
    const rtd_model_t *m;
} args_t;

static int help(void *ctx, const char *v)
{
    const args_t *const A = ctx;
    const char *const prog = A->prog;
    (void)v;
    printf("usage: %s states N SEED\n"
           "       %s run < states\n"
           "       %s -h | --help\n"
           "Evaluates the linked model %s in this build's scalar (%s) over a list of states: the host tool\n"
           "of make accuracy and of the golden vectors (tools/accuracy/report runs it).\n"
           "  states N SEED  print N random states from SEED, one per line: q[n] qd[n] qdd[n] (%%.17g); q\n"
           "                 within the joint limits (rad or m; [-pi, pi] where unknown or continuous), qd\n"
           "                 within +-qd_max (+-%g where unknown), qdd within +-%g rad/s^2 (or m/s^2)\n"
           "  run            read such lines from stdin, each optionally followed by the f64 tau[n] as the\n"
           "                 torques of FD; print a first line \"# model NAME n N scalar S tau_max T1 .. Tn\",\n"
           "                 then per line: tau[n] (rtd_rnea with friction), g[n], M[n*n], qdd[n] (rtd_fd),\n"
           "                 the tool position[3] (m) and the saturations counted (q16; else 0)\n"
           "  -h, --help     this text\n"
           "Exit status: 0 done; 1 the model fails rtd_model_check in this scalar; 2 a usage error.\n",
           prog, prog, prog, A->m->name, RTD_SCALAR_NAME, QD_UNKNOWN, QDD_MAX);
    return 0;
}

int main(int argc, char **argv)
{
    const rtd_model_t *m = &EVAL_MODEL;
    const int n = m->n;
    const char *const slash = strrchr(argv[0], '/');
    args_t A = { slash ? slash + 1 : argv[0], m };
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = help },
    };
    /* The options stop at the mode: what follows it is its own (states N SEED, run). */
    int rest;
    const int r = rtd_opts_parse(A.prog, table, (int)(sizeof table / sizeof table[0]), argc, argv, &A, &rest);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    char **const words = argv + rest;
    const int n_words = argc - rest;
    if (rtd_model_check(m, NULL) != RTD_OK) {
        fprintf(stderr, "eval: model %s fails rtd_model_check in %s\n", m->name, RTD_SCALAR_NAME);
        return 1;
    }
    if (n_words == 3 && strcmp(words[0], "states") == 0) {
        const long count = strtol(words[1], NULL, 10);
        rng = strtoull(words[2], NULL, 10);
        for (long k = 0; k < count; k++) {
            for (int i = 0; i < n; i++) {
                const rtd_link_t *L = &m->links[i];
                /* no position limits (continuous) or unknown ones (RTD_LINK_POS_UNKNOWN): one turn */
                const int cont = (L->flags & (RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN)) != 0;
                printf("%s%.17g", i ? " " : "",
                       cont ? uniform(-M_PI, M_PI) : uniform(rtd_to_double(L->q_min), rtd_to_double(L->q_max)));
            }
            for (int i = 0; i < n; i++) {
                const double lim = rtd_to_double(m->links[i].qd_max);
                const double v = lim > 0 ? lim : QD_UNKNOWN; /* 0: unknown (rtd/model.h) */
                printf(" %.17g", uniform(-v, v));
            }
            for (int i = 0; i < n; i++) {
                printf(" %.17g", uniform(-QDD_MAX, QDD_MAX));
            }
            printf("\n");
        }
        return 0;
    }
    if (n_words != 1 || strcmp(words[0], "run") != 0) {
        fprintf(stderr, "usage: %s states N SEED | run < states\n", argv[0]);
        return 2;
    }
    printf("# model %s n %d scalar %s tau_max", m->name, n, RTD_SCALAR_NAME);
    for (int i = 0; i < n; i++) {
        printf(" %.17g", rtd_to_double(m->links[i].tau_max));
    }
    printf("\n");
    if (n > MAX_N) {
        fprintf(stderr, "eval: model %s has %d links, eval holds %d\n", m->name, n, MAX_N);
        return 1;
    }
    RTD_WS_DEFINE(ws, MAX_N);
    char line[8192];
    long lineno = 0;
    while (fgets(line, sizeof line, stdin)) {
        lineno++;
        double x[4 * MAX_N];
        int got = 0;
        char *p = line, *end;
        while (got < 4 * n) {
            const double v = strtod(p, &end);
            if (end == p) {
                break;
            }
            x[got++] = v;
            p = end;
        }
        if (got != 3 * n && got != 4 * n) {
            fprintf(stderr, "eval: stdin line %ld: %d numbers, need %d or %d\n", lineno, got, 3 * n, 4 * n);
            return 1;
        }
        rtd_real_t q[MAX_N], qd[MAX_N], qdd[MAX_N], tau[MAX_N],
            tau_ref[MAX_N], g[MAX_N], M[MAX_N * MAX_N], a[MAX_N];
#if defined(RTD_SCALAR_Q16)
        rtd_q16_diag_reset();
#endif
        for (int i = 0; i < n; i++) {
            q[i] = rtd_from_double(x[i]);
            qd[i] = rtd_from_double(x[n + i]);
            qdd[i] = rtd_from_double(x[2 * n + i]);
        }
        rtd_rnea(m, &ws, q, qd, qdd, NULL, RTD_DYN_FRICTION, tau);
        for (int i = 0; i < n; i++) {
            tau_ref[i] = got == 4 * n ? rtd_from_double(x[3 * n + i]) : tau[i];
        }
        rtd_gravity(m, &ws, q, g);
        rtd_crba(m, &ws, q, M);
        rtd_fd(m, &ws, q, qd, tau_ref, NULL, RTD_DYN_FRICTION, a);
        rtd_pose_t tool;
        rtd_fk(m, &ws, q, &tool);
        print_row(tau, n);
        print_row(g, n);
        print_row(M, n * n);
        print_row(a, n);
        print_row(&tool.p.x, 1);
        print_row(&tool.p.y, 1);
        print_row(&tool.p.z, 1);
        printf(" %u\n", (unsigned)saturations());
    }
    return 0;
}
