/*
 * rtd-dyn - evaluate one linked-in model's dynamics, one state per input line.
 *
 *   rtd-dyn [--friction] MODE < states
 *
 *   mode     reads (n each)   writes
 *   rnea     q qd qdd         tau (n)
 *   gravity  q                g (n)
 *   crba     q                M row by row (n*n)
 *   aba      q qd tau         qdd (n)
 *   fk       q                tool position x y z, then its rotation row by row (12)
 *   info     nothing          one line per moving joint: name type lower upper velocity effort
 *
 * Numbers are whitespace-separated, results printed with %.17g. Friction (damping and smooth
 * Coulomb) enters rnea and aba only with --friction, so that by default the results compare
 * with Pinocchio's plain rnea and aba. A bad line (wrong count, not a number, NaN or infinite)
 * gets a message on stderr naming its line number and no output; the exit status is then 1 at
 * the end. A usage error exits 2, a model that fails rtd_model_check() exits 3.
 *
 * The model is linked in: the build defines RTD_MODEL_HEADER (a string, the generated header)
 * and RTD_MODEL_SYM (the rtd_model_t), so there is one rtd-dyn per model (mk/urdf.mk).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/joints.h"

#if !defined(RTD_MODEL_HEADER) || !defined(RTD_MODEL_SYM)
#error "build with -DRTD_MODEL_HEADER='\"model.h\"' -DRTD_MODEL_SYM=rtd_model_NAME (see mk/urdf.mk)"
#endif
#include RTD_MODEL_HEADER

#define MAX_IN (3 * RTD_MAX_JOINTS)

typedef enum { MODE_RNEA, MODE_GRAVITY, MODE_CRBA, MODE_ABA, MODE_FK, MODE_INFO } mode_t_;

static const struct {
    const char *name;
    mode_t_ mode;
    int inputs; /* vectors of n numbers per line */
} modes[] = {
    { "rnea", MODE_RNEA, 3 }, { "gravity", MODE_GRAVITY, 1 }, { "crba", MODE_CRBA, 1 },
    { "aba", MODE_ABA, 3 },   { "fk", MODE_FK, 1 },           { "info", MODE_INFO, 0 },
};

static int usage(const char *prog, const char *why)
{
    fprintf(stderr, "%s: %s\nusage: %s [--friction] rnea|gravity|crba|aba|fk|info < states\n", prog, why, prog);
    return 2;
}

static void print_row(const rtd_real_t *x, const int n)
{
    for (int i = 0; i < n; i++) {
        printf(i ? " %.17g" : "%.17g", rtd_to_double(x[i]));
    }
    putchar('\n');
}

static void info(const rtd_model_t *m)
{
    for (int i = 0; i < m->n; i++) {
        const rtd_link_t *L = &m->links[i];
        const int unlimited = (L->flags & RTD_LINK_CONTINUOUS) != 0;
        const char *type = L->type == RTD_JOINT_PRISMATIC ? "prismatic" : (unlimited ? "continuous" : "revolute");
        printf("%s %s %.17g %.17g %.17g %.17g\n", L->name, type, unlimited ? -INFINITY : rtd_to_double(L->q_min),
               unlimited ? INFINITY : rtd_to_double(L->q_max), rtd_to_double(L->qd_max), rtd_to_double(L->tau_max));
    }
}

/* Parse the whole line into x[0..want-1]. Returns NULL or what is wrong with it. */
static const char *parse_line(char *line, const int want, double *x, char *why, const size_t why_len)
{
    int k = 0;
    for (char *tok = strtok(line, " \t\r\n\v\f"); tok; tok = strtok(NULL, " \t\r\n\v\f")) {
        if (k == want) {
            snprintf(why, why_len, "more than %d numbers", want);
            return why;
        }
        char *end;
        errno = 0;
        const double v = strtod(tok, &end);
        if (end == tok || *end != '\0') {
            snprintf(why, why_len, "'%.40s' is not a number", tok);
            return why;
        }
        if (!isfinite(v)) {
            snprintf(why, why_len, "'%.40s' is not finite", tok);
            return why;
        }
        x[k++] = v;
    }
    if (k != want) {
        snprintf(why, why_len, "%d numbers, need %d", k, want);
        return why;
    }
    return NULL;
}

int main(int argc, char **argv)
{
    const char *prog = argv[0];
    const rtd_model_t *m = &RTD_MODEL_SYM;
    unsigned flags = 0;
    const char *mode_name = NULL;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--friction") == 0) {
            flags |= RTD_DYN_FRICTION;
        } else if (argv[a][0] == '-') {
            char why[160];
            snprintf(why, sizeof why, "unknown option '%.100s'", argv[a]);
            return usage(prog, why);
        } else if (mode_name) {
            return usage(prog, "more than one mode");
        } else {
            mode_name = argv[a];
        }
    }
    if (!mode_name) {
        return usage(prog, "no mode given");
    }
    int which = -1;
    for (unsigned k = 0; k < sizeof modes / sizeof modes[0]; k++) {
        if (strcmp(mode_name, modes[k].name) == 0) {
            which = (int)k;
        }
    }
    if (which < 0) {
        char why[160];
        snprintf(why, sizeof why, "unknown mode '%.100s'", mode_name);
        return usage(prog, why);
    }
    int bad_link;
    const rtd_err_t e = rtd_model_check(m, &bad_link);
    if (e != RTD_OK) {
        fprintf(stderr, "%s: model %s fails rtd_model_check (link %d): %s\n", prog, m->name, bad_link, rtd_err_str(e));
        return 3;
    }
    const mode_t_ mode = modes[which].mode;
    if (mode == MODE_INFO) {
        info(m);
        return 0;
    }

    const int n = m->n;
    const int want = modes[which].inputs * n;
    RTD_WS_DEFINE(ws, RTD_MAX_JOINTS);
    if (n > RTD_MAX_JOINTS) {
        fprintf(stderr, "%s: model %s has %d links, this build holds %d (RTD_MAX_JOINTS)\n", prog, m->name, n, RTD_MAX_JOINTS);
        return 3;
    }
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    int status = 0;
    while (getline(&line, &cap, stdin) >= 0) {
        lineno++;
        double x[MAX_IN];
        char why[96];
        const char *bad = parse_line(line, want, x, why, sizeof why);
        if (bad) {
            fprintf(stderr, "%s: stdin line %ld: %s\n", prog, lineno, bad);
            status = 1;
            continue;
        }
        rtd_real_t in[MAX_IN], out[RTD_MAX_JOINTS * RTD_MAX_JOINTS];
        for (int k = 0; k < want; k++) {
            in[k] = rtd_from_double(x[k]);
        }
        switch (mode) {
        case MODE_RNEA:
            rtd_rnea(m, &ws, in, in + n, in + 2 * n, NULL, flags, out);
            print_row(out, n);
            break;
        case MODE_GRAVITY:
            rtd_gravity(m, &ws, in, out);
            print_row(out, n);
            break;
        case MODE_CRBA:
            rtd_crba(m, &ws, in, out);
            print_row(out, n * n);
            break;
        case MODE_ABA:
            rtd_fd(m, &ws, in, in + n, in + 2 * n, NULL, flags, out);
            print_row(out, n);
            break;
        case MODE_FK: {
            rtd_pose_t tool;
            rtd_fk(m, &ws, in, &tool);
            const rtd_real_t r[12] = { tool.p.x,      tool.p.y,      tool.p.z,      tool.R.m[0][0],
                                       tool.R.m[0][1], tool.R.m[0][2], tool.R.m[1][0], tool.R.m[1][1],
                                       tool.R.m[1][2], tool.R.m[2][0], tool.R.m[2][1], tool.R.m[2][2] };
            print_row(r, 12);
            break;
        }
        case MODE_INFO:
            break;
        }
    }
    free(line);
    if (ferror(stdin)) {
        fprintf(stderr, "%s: error reading stdin\n", prog);
        return 1;
    }
    if (fflush(stdout) != 0) {
        fprintf(stderr, "%s: error writing stdout\n", prog);
        return 1;
    }
    return status;
}
