/*
 * rtd-dyn - evaluate one model's dynamics, one state per input line.
 *
 *   rtd-dyn [--friction] MODE < states                     (a model linked in)
 *   rtd-dyn --urdf FILE [--lock J[=V],...] [--tip LINK] [--strict] [--exact-frames] [--friction] MODE < states
 *   rtd-dyn -h | --help                                    (help_text below: this comment's content)
 *
 *   mode     reads (n each)   writes
 *   rnea     q qd qdd         tau (n)
 *   gravity  q                g (n)
 *   crba     q                M row by row (n*n)
 *   aba      q qd tau         qdd (n)
 *   fk       q                tool position x y z, then its rotation row by row (12)
 *   info     nothing          one line per moving joint: name type lower upper velocity effort
 *   tip      nothing          (--urdf only) the URDF name of the link fk reports, "-" for none
 *
 * info: type is revolute, continuous or prismatic; a continuous joint's lower and upper are -inf
 * and inf; a limit the model does not know (RTD_LINK_POS_UNKNOWN, qd_max or tau_max 0) is nan.
 *
 * Numbers are whitespace-separated, results printed with %.17g. Friction (damping and smooth
 * Coulomb) enters rnea and aba only with --friction, so that by default the results compare
 * with Pinocchio's plain rnea and aba. A bad line (wrong count, not a number, NaN or infinite)
 * gets a message on stderr naming its line number and no output, and so does a line whose result
 * is not finite (a model whose numbers overflow); the exit status is then 1 at
 * the end. A usage error exits 2 (an unknown option: one line naming it), a model that fails
 * rtd_model_check() exits 3.
 *
 * The model is linked in, or read at start-up. Linked in: the build defines RTD_MODEL_HEADER (a
 * string, the generated header) and RTD_MODEL_SYM (the rtd_model_t), one rtd-dyn per model
 * (mk/urdf.mk). Read: the build defines RTD_DYN_URDF and links the URDF reader (rtd/urdf.h);
 * --urdf names the file, --lock, --tip, --strict and --exact-frames mean what they mean to rtd-urdf2c, warnings go
 * to stderr and a rejected file exits 3. The workspace and the buffers are sized from the model
 * at start-up (rtd_ws_init), so any model rtd_model_check accepts runs.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/dynamics.h"
#include "rtd/joints.h"
#include "rtd/linux/opts.h"

#if defined(RTD_DYN_URDF)
#include "rtd/urdf.h"
#elif !defined(RTD_MODEL_HEADER) || !defined(RTD_MODEL_SYM)
#error "build with -DRTD_DYN_URDF, or -DRTD_MODEL_HEADER='\"model.h\"' -DRTD_MODEL_SYM=rtd_model_NAME (see mk/urdf.mk)"
#else
#include RTD_MODEL_HEADER
#endif

typedef enum { MODE_RNEA, MODE_GRAVITY, MODE_CRBA, MODE_ABA, MODE_FK, MODE_INFO, MODE_TIP } mode_t_;

static int run(const char *prog, const rtd_model_t *m, mode_t_ mode, int inputs, unsigned flags);

static const struct {
    const char *name;
    mode_t_ mode;
    int inputs; /* vectors of n numbers per line */
} modes[] = {
    { "rnea", MODE_RNEA, 3 }, { "gravity", MODE_GRAVITY, 1 }, { "crba", MODE_CRBA, 1 },
    { "aba", MODE_ABA, 3 },   { "fk", MODE_FK, 1 },           { "info", MODE_INFO, 0 },
    { "tip", MODE_TIP, 0 },
};

/* --help: on stdout, exit 0. */
static void help_text(void)
{
#if defined(RTD_DYN_URDF)
    fputs("usage: rtd-dyn --urdf FILE [--lock J[=V],...] [--tip LINK] [--strict] [--exact-frames] [--friction] MODE < states\n"
          "       rtd-dyn -h | --help\n"
          "Evaluates the dynamics of the robot in FILE (read at start-up by the project's URDF reader,\n"
          "rtd/urdf.h), one state per line of standard input.\n",
          stdout);
#else
    printf("usage: rtd-dyn [--friction] MODE < states\n"
           "       rtd-dyn -h | --help\n"
           "Evaluates the dynamics of the model linked into this program (%s, %d joints; make model\n"
           "built it), one state per line of standard input.\n",
           RTD_MODEL_SYM.name ? RTD_MODEL_SYM.name : "?", RTD_MODEL_SYM.n);
#endif
    fputs("\n"
          "  MODE     reads (n numbers each)  writes (%.17g)\n"
          "  rnea     q qd qdd                tau (n): inverse dynamics\n"
          "  gravity  q                       g (n): the gravity torques\n"
          "  crba     q                       M row by row (n*n): the mass matrix\n"
          "  aba      q qd tau                qdd (n): forward dynamics\n"
          "  fk       q                       the tool frame in the base frame: position x y z (m), then\n"
          "                                   its rotation row by row (12)\n"
          "  info     nothing                 one line per moving joint: name type lower upper velocity\n"
          "                                   effort (continuous joints: -inf inf; a limit the model does\n"
          "                                   not know: nan)\n",
          stdout);
#if defined(RTD_DYN_URDF)
    fputs("  tip      nothing                 the URDF name of the link fk reports, \"-\" for none\n", stdout);
#endif
    fputs("Units: rad, rad/s, rad/s^2 and N m for revolute joints; m, m/s, m/s^2 and N for prismatic ones.\n"
          "\n"
          "options:\n",
          stdout);
#if defined(RTD_DYN_URDF)
    fputs("  --urdf FILE         the robot file (required)\n"
          "  --lock J[=V],...    treat these joints as fixed at V (rad or m, default 0); may be repeated\n"
          "  --tip LINK          the link whose frame fk reports (default: the last moving link, depth-first)\n"
          "  --strict            the reader's warnings (inconsistent inertia, unknown limits) are errors\n"
          "  --exact-frames      keep joint frames as the file gives them (default: a frame within 1e-9\n"
          "                      of a signed permutation becomes it)\n",
          stdout);
#endif
    fputs("  --friction          include the joints' damping and smooth Coulomb friction in rnea and aba\n"
          "                      (default: without, as Pinocchio's plain rnea and aba)\n"
          "  -h, --help          this text\n"
          "\n"
          "Exit status: 0 every line evaluated; 1 a bad line (wrong count, not a number, NaN or infinite)\n"
          "or a result that is not finite: a message on stderr naming its line number, no output for it;\n"
          "2 a usage error; 3 a model that rtd_model_check() rejects",
          stdout);
#if defined(RTD_DYN_URDF)
    fputs(", or a file the reader refuses", stdout);
#endif
    fputs(".\n", stdout);
}

static int usage(const char *prog, const char *why)
{
#if defined(RTD_DYN_URDF)
    fprintf(stderr, "%s: %s\nusage: %s --urdf FILE [--lock J[=V],...] [--tip LINK] [--strict] [--exact-frames] [--friction] rnea|gravity|crba|aba|fk|info|tip < states\n",
            prog, why, prog);
#else
    fprintf(stderr, "%s: %s\nusage: %s [--friction] rnea|gravity|crba|aba|fk|info < states\n", prog, why, prog);
#endif
    return 2;
}

/* One result line; a result that is not finite (a model whose numbers overflow the scalar) is
 * an error of its input line, like a bad line: a message, no output, exit status 1. */
static void print_row(const rtd_real_t *x, const int n, const char *prog, const long lineno, int *status)
{
    for (int i = 0; i < n; i++) {
        if (!isfinite(rtd_to_double(x[i]))) {
            fprintf(stderr, "%s: stdin line %ld: result %d is not finite (the model's numbers overflow)\n", prog, lineno,
                    i + 1);
            *status = 1;
            return;
        }
    }
    for (int i = 0; i < n; i++) {
        printf(i ? " %.17g" : "%.17g", rtd_to_double(x[i]));
    }
    putchar('\n');
}

/* A limit, nan when the model does not know it. */
static double known(const rtd_real_t v, const int is_known) { return is_known ? rtd_to_double(v) : NAN; }

static void info(const rtd_model_t *m)
{
    for (int i = 0; i < m->n; i++) {
        const rtd_link_t *L = &m->links[i];
        const int unlimited = (L->flags & RTD_LINK_CONTINUOUS) != 0;
        const int pos = !(L->flags & RTD_LINK_POS_UNKNOWN);
        const char *type = L->type == RTD_JOINT_PRISMATIC ? "prismatic" : (unlimited ? "continuous" : "revolute");
        printf("%s %s %.17g %.17g %.17g %.17g\n", L->name, type, unlimited ? -INFINITY : known(L->q_min, pos),
               unlimited ? INFINITY : known(L->q_max, pos), known(L->qd_max, rtd_gt(L->qd_max, rtd_zero())),
               known(L->tau_max, rtd_gt(L->tau_max, rtd_zero())));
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

/* The command line. */
typedef struct {
    const char *prog;
    int friction; /* --friction: RTD_DYN_FRICTION */
#if defined(RTD_DYN_URDF)
    const char *urdf;
    char *locks;              /* every --lock, comma-joined */
    int strict, exact_frames; /* --strict, --exact-frames: RTD_URDF_* flags */
    rtd_urdf_opts_t opts;
#endif
} args_t;

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    help_text();
    return 0;
}

/* An option without its value: the message and the usage. */
static void usage_error(void *ctx, const char *why) { usage(((const args_t *)ctx)->prog, why); }

#if defined(RTD_DYN_URDF)
/* --lock, repeated: one comma-joined list. 0, or -1 after the message. */
static int take_lock(void *ctx, const char *v)
{
    args_t *const A = ctx;
    const size_t had = A->locks ? strlen(A->locks) : 0;
    char *const l = realloc(A->locks, had + strlen(v) + 2);
    if (!l) {
        usage(A->prog, "out of memory");
        return -1;
    }
    snprintf(l + had, strlen(v) + 2, "%s%s", had ? "," : "", v);
    A->locks = l;
    return 0;
}
#endif

/* The options into *A and the mode, the one word, into *which (an index of modes): GO_ON, or the
 * exit status (0 after --help). */
static int parse_args(const int argc, char **argv, args_t *A, int *which)
{
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
        { "friction", RTD_OPT_SET, .flag = &A->friction, .set = 1 },
#if defined(RTD_DYN_URDF)
        { "urdf", RTD_OPT_TEXT, .text = &A->urdf },
        { "lock", RTD_OPT_CALL, .call = take_lock },
        { "tip", RTD_OPT_TEXT, .text = &A->opts.tip },
        { "strict", RTD_OPT_SET, .flag = &A->strict, .set = 1 },
        { "exact-frames", RTD_OPT_SET, .flag = &A->exact_frames, .set = 1 },
#endif
    };
    int first;
    const int r = rtd_opts_parse_words(A->prog, table, (int)(sizeof table / sizeof table[0]), argc, argv, A, usage_error,
                                       &first);
    if (r != RTD_OPTS_GO_ON) {
        return r;
    }
    if (first == argc) {
        return usage(A->prog, "no mode given");
    }
    if (first + 1 < argc) {
        return usage(A->prog, "more than one mode");
    }
    for (unsigned k = 0; k < sizeof modes / sizeof modes[0]; k++) {
        if (strcmp(argv[first], modes[k].name) == 0) {
            *which = (int)k;
            return RTD_OPTS_GO_ON;
        }
    }
    char why[160];
    snprintf(why, sizeof why, "unknown mode '%.100s'", argv[first]);
    return usage(A->prog, why);
}

#if defined(RTD_DYN_URDF)
static void on_warning(void *ctx, const char *msg) { fprintf(stderr, "%s: warning: %s\n", (const char *)ctx, msg); }

/* Load the model named by --urdf: NULL with a message on failure (*status: the exit status). */
static rtd_urdf_t *load_urdf(const char *prog, args_t *u, int *status)
{
    if (!u->urdf) {
        *status = usage(prog, "no --urdf FILE given");
        return NULL;
    }
    size_t max = 1;
    for (const char *p = u->locks; p && *p; p++) {
        max += *p == ',';
    }
    rtd_urdf_joint_value_t *const locks = calloc(max, sizeof *locks);
    char err[1200];
    if (!locks) {
        *status = 1;
        return NULL;
    }
    if (u->locks) {
        const int n = rtd_urdf_parse_values(u->locks, locks, (int)max, 0, err, sizeof err);
        if (n < 0) {
            char why[1300];
            snprintf(why, sizeof why, "--lock: %s", err);
            free(locks);
            *status = usage(prog, why);
            return NULL;
        }
        u->opts.locks = locks;
        u->opts.n_locks = (size_t)n;
    }
    u->opts.flags |= (u->strict ? RTD_URDF_STRICT : 0u) | (u->exact_frames ? RTD_URDF_EXACT_FRAMES : 0u);
    u->opts.warn = on_warning;
    u->opts.warn_ctx = (void *)prog;
    rtd_urdf_t *r;
    const rtd_err_t e = rtd_urdf_load(u->urdf, &u->opts, &r, err, sizeof err);
    free(locks);
    if (e != RTD_OK) {
        fprintf(stderr, "%s: %s\n", prog, err);
        *status = 3;
        return NULL;
    }
    return r;
}

/* The mode on the model read from --urdf: the exit status. */
static int run_urdf(args_t *A, const int which)
{
    int status = 0;
    rtd_urdf_t *const urdf = load_urdf(A->prog, A, &status);
    if (!urdf) {
        return status;
    }
    if (modes[which].mode == MODE_TIP) {
        const char *const tip = rtd_urdf_tip(urdf);
        printf("%s\n", tip ? tip : "-");
    } else {
        status = run(A->prog, rtd_urdf_model(urdf), modes[which].mode, modes[which].inputs,
                     A->friction ? RTD_DYN_FRICTION : 0u);
    }
    rtd_urdf_free(urdf);
    return status;
}
#endif

int main(int argc, char **argv)
{
    args_t A = { .prog = argv[0] };
    int which = -1;
    int status = parse_args(argc, argv, &A, &which);
#if defined(RTD_DYN_URDF)
    if (status == RTD_OPTS_GO_ON) {
        status = run_urdf(&A, which);
    }
    free(A.locks);
#else
    if (status == RTD_OPTS_GO_ON && modes[which].mode == MODE_TIP) {
        status = usage(A.prog, "mode tip needs --urdf (a linked-in table keeps no link names)");
    }
    if (status == RTD_OPTS_GO_ON) {
        status = run(A.prog, &RTD_MODEL_SYM, modes[which].mode, modes[which].inputs, A.friction ? RTD_DYN_FRICTION : 0u);
    }
#endif
    return status;
}

/* The evaluation of one mode: the model, its workspace and the line's buffers. */
typedef struct {
    const char *prog;
    const rtd_model_t *m;
    mode_t_ mode;
    unsigned flags;
    rtd_ws_t ws;
    void *ws_mem;
    double *x;
    rtd_real_t *in, *out;
} eval_t;

/* The buffers for lines of `want` numbers: 0, or -1 (out of memory; nothing left allocated). */
static int eval_init(eval_t *e, const int want)
{
    const int n = e->m->n;
    const size_t ws_bytes = rtd_ws_bytes(n);
    e->ws_mem = malloc(ws_bytes);
    e->x = malloc(sizeof(double) * (size_t)want + 1);
    e->in = malloc(sizeof(rtd_real_t) * (size_t)want + 1);
    e->out = malloc(sizeof(rtd_real_t) * (size_t)(n * n));
    if (!e->ws_mem || !e->x || !e->in || !e->out || rtd_ws_init(&e->ws, e->ws_mem, ws_bytes, n) != RTD_OK) {
        free(e->ws_mem), free(e->x), free(e->in), free(e->out);
        return -1;
    }
    return 0;
}

/* The mode on the state in e->in (line lineno): its result printed, or a message and *status 1. */
static void eval_line(eval_t *e, const long lineno, int *status)
{
    const rtd_model_t *const m = e->m;
    const int n = m->n;
    const rtd_real_t *const in = e->in;
    rtd_real_t *const out = e->out;
    switch (e->mode) {
    case MODE_RNEA:
        rtd_rnea(m, &e->ws, in, in + n, in + 2 * n, NULL, e->flags, out);
        print_row(out, n, e->prog, lineno, status);
        break;
    case MODE_GRAVITY:
        rtd_gravity(m, &e->ws, in, out);
        print_row(out, n, e->prog, lineno, status);
        break;
    case MODE_CRBA:
        rtd_crba(m, &e->ws, in, out);
        print_row(out, n * n, e->prog, lineno, status);
        break;
    case MODE_ABA:
        rtd_fd(m, &e->ws, in, in + n, in + 2 * n, NULL, e->flags, out);
        print_row(out, n, e->prog, lineno, status);
        break;
    case MODE_FK: {
        rtd_pose_t tool;
        rtd_fk(m, &e->ws, in, &tool);
        const rtd_real_t r[12] = { tool.p.x,      tool.p.y,      tool.p.z,      tool.R.m[0][0],
                                   tool.R.m[0][1], tool.R.m[0][2], tool.R.m[1][0], tool.R.m[1][1],
                                   tool.R.m[1][2], tool.R.m[2][0], tool.R.m[2][1], tool.R.m[2][2] };
        print_row(r, 12, e->prog, lineno, status);
        break;
    }
    case MODE_INFO:
    case MODE_TIP:
        break;
    }
}

static int run(const char *prog, const rtd_model_t *m, const mode_t_ mode, const int inputs, const unsigned flags)
{
    int bad_link;
    const rtd_err_t err = rtd_model_check(m, &bad_link);
    if (err != RTD_OK) {
        fprintf(stderr, "%s: model %s fails rtd_model_check (link %d): %s\n", prog, m->name, bad_link, rtd_err_str(err));
        return 3;
    }
    if (mode == MODE_INFO) {
        info(m);
        return 0;
    }
    const int want = inputs * m->n;
    eval_t e = { .prog = prog, .m = m, .mode = mode, .flags = flags };
    if (eval_init(&e, want) != 0) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return 1;
    }
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    int status = 0;
    while (getline(&line, &cap, stdin) >= 0) {
        lineno++;
        char why[96];
        const char *bad = parse_line(line, want, e.x, why, sizeof why);
        if (bad) {
            fprintf(stderr, "%s: stdin line %ld: %s\n", prog, lineno, bad);
            status = 1;
            continue;
        }
        for (int k = 0; k < want; k++) {
            e.in[k] = rtd_from_double(e.x[k]);
        }
        eval_line(&e, lineno, &status);
    }
    free(line);
    free(e.ws_mem), free(e.x), free(e.in), free(e.out);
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
