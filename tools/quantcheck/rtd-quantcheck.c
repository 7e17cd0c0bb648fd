/*
 * rtd-quantcheck - what a link table loses when it is quantised to the fixed-point scalar.
 *
 * Usage and options: help_text below (rtd-quantcheck --help prints it).
 *
 * The rule is rtd/quant.h's (src/urdf/quant.c), the one the URDF reader applies for
 * rtd-urdf2c --q-frac F: every parameter rounded as RTD_C does, its loss measured against the
 * scale the dynamics see it at; the worst one is named. Each input prints one line
 * "rtd-quantcheck: INPUT: ok|warning|refused: MESSAGE" (ok on stdout, the others on stderr).
 *
 * Exit status: 0 every input ok or only warned (above 1 %), 1 one refused (above 25 %, or a value
 * outside the format's range), 2 an unreadable input or a command-line error.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/linux/config.h"
#include "rtd/linux/opts.h"
#include "rtd/quant.h"
#include "rtd/urdf.h"

#define PROG "rtd-quantcheck"
#define MAX_INPUTS 64
#define MAX_LOCKS 1024

typedef struct {
    int frac;
    const char *urdf[MAX_INPUTS], *model[MAX_INPUTS];
    int n_urdf, n_model;
    char *locks;
    rtd_urdf_opts_t opts;
    rtd_urdf_joint_value_t lockv[MAX_LOCKS];
} args_t;

static const char help_text[] =
    "usage: rtd-quantcheck [--frac F] --urdf FILE [--lock J[=V],...] [--tip LINK]\n"
    "       rtd-quantcheck [--frac F] --model NAME [--model NAME ...]\n"
    "       rtd-quantcheck -h | --help\n"
    "What a link table loses when it is quantised to the fixed-point scalar: every parameter rounded\n"
    "as RTD_C does (rtd/quant.h, the rule rtd-urdf2c --q-frac applies), its loss measured against the\n"
    "scale the dynamics see it at; the worst one is named. Each input prints one line\n"
    "\"rtd-quantcheck: INPUT: ok|warning|refused: MESSAGE\" (ok on stdout, the others on stderr).\n"
    "\n"
    "options:\n"
    "  --frac F        fractional bits of the fixed-point build (14 to 24; default 16, Q16.16)\n"
    "  --urdf FILE     a URDF file, read by the project's reader (rtd/urdf.h) as the f64 build sees it;\n"
    "                  may be repeated\n"
    "  --lock J[=V],...  (--urdf only) joints treated as fixed at V (rad or m, default 0), as rtd-urdf2c's\n"
    "  --tip LINK      (--urdf only) the link of the tool frame, as rtd-urdf2c's\n"
    "  --model NAME    a compiled-in table: the ones rtd-ctl links (an unknown NAME lists them); may be\n"
    "                  repeated\n"
    "  -h, --help      this text\n"
    "\n"
    "Exit status: 0 every input ok or only warned (a loss above 1 %); 1 one refused (above 25 %, or a\n"
    "value outside the format's range); 2 an unreadable input or a command-line error.\n";

static int usage(const char *why)
{
    fprintf(stderr,
            "%s: %s\nusage: %s [--frac F] --urdf FILE [--lock J[=V],...] [--tip LINK]\n"
            "       %s [--frac F] --model NAME [--model NAME ...]\n",
            PROG, why, PROG, PROG);
    return 2;
}

static void list_models(void)
{
    fprintf(stderr, "%s: compiled-in models:", PROG);
    for (int i = 0; i < rtd_ctl_n_models; i++) {
        fprintf(stderr, " %s", rtd_ctl_models[i].name);
    }
    fprintf(stderr, "\n");
}

static int add_input(const char **list, int *n, const char *v)
{
    if (*n >= MAX_INPUTS) {
        usage("too many inputs");
        return -1;
    }
    list[(*n)++] = v;
    return 0;
}

/* The options' calls (rtd/linux/opts.h): 0, or -1 after the message and the usage. */
static int take_urdf(void *ctx, const char *v)
{
    args_t *const A = ctx;
    return add_input(A->urdf, &A->n_urdf, v);
}

static int take_model(void *ctx, const char *v)
{
    args_t *const A = ctx;
    return add_input(A->model, &A->n_model, v);
}

static int take_frac(void *ctx, const char *v)
{
    char *end;
    const long f = strtol(v, &end, 10);
    if (end == v || *end || f < RTD_QUANT_FRAC_MIN || f > RTD_QUANT_FRAC_MAX) {
        char why[200];
        snprintf(why, sizeof why, "--frac %.100s: need %d to %d (rtd/q16.h)", v, RTD_QUANT_FRAC_MIN, RTD_QUANT_FRAC_MAX);
        usage(why);
        return -1;
    }
    ((args_t *)ctx)->frac = (int)f;
    return 0;
}

/* --lock, repeated: one comma-joined list. */
static int take_lock(void *ctx, const char *v)
{
    args_t *const A = ctx;
    const size_t n = A->locks ? strlen(A->locks) : 0;
    char *const l = realloc(A->locks, n + strlen(v) + 2);
    if (!l) {
        usage("out of memory");
        return -1;
    }
    snprintf(l + n, strlen(v) + 2, "%s%s", n ? "," : "", v);
    A->locks = l;
    return 0;
}

static int print_help(void *ctx, const char *v)
{
    (void)ctx, (void)v;
    fputs(help_text, stdout);
    printf("Compiled-in models (--model):");
    for (int i = 0; i < rtd_ctl_n_models; i++) {
        printf(" %s", rtd_ctl_models[i].name);
    }
    printf("\n");
    return 0;
}

/* An option without its value: the message and the usage. */
static void usage_error(void *ctx, const char *why)
{
    (void)ctx;
    usage(why);
}

static int parse_locks(args_t *A)
{
    if (!A->locks) {
        return 0;
    }
    char err[300], why[400];
    const int n = rtd_urdf_parse_values(A->locks, A->lockv, MAX_LOCKS, 0, err, sizeof err);
    if (n < 0) {
        snprintf(why, sizeof why, "--lock: %.300s", err);
        return usage(why);
    }
    A->opts.locks = A->lockv;
    A->opts.n_locks = (size_t)n;
    return 0;
}

/* 0: go on; -1: --help printed (exit 0); else the exit status of a command-line error. */
static int parse_args(int argc, char **argv, args_t *A)
{
    A->frac = 16;
    const rtd_opt_t table[] = {
        { "help", RTD_OPT_HELP, .call = print_help },
        { "frac", RTD_OPT_CALL, .call = take_frac },
        { "urdf", RTD_OPT_CALL, .call = take_urdf },
        { "model", RTD_OPT_CALL, .call = take_model },
        { "lock", RTD_OPT_CALL, .call = take_lock },
        { "tip", RTD_OPT_TEXT, .text = &A->opts.tip },
    };
    int first;
    const int r = rtd_opts_parse_words(PROG, table, (int)(sizeof table / sizeof table[0]), argc, argv, A, usage_error,
                                       &first);
    if (r != RTD_OPTS_GO_ON) {
        return r == 0 ? -1 : r;
    }
    if (first < argc) {
        char why[200];
        snprintf(why, sizeof why, "unrecognized argument: %.100s", argv[first]);
        return usage(why);
    }
    if (A->n_urdf + A->n_model == 0) {
        return usage("give --urdf FILE or --model NAME");
    }
    if ((A->locks || A->opts.tip) && A->n_urdf == 0) {
        return usage("--lock and --tip apply to --urdf only");
    }
    return parse_locks(A);
}

/* Print the verdict on one input; returns the exit status it asks for (0 or 1). */
static int report(const char *input, const rtd_quant_t *q)
{
    static const char *const tag[] = { "ok", "warning", "refused" };
    fprintf(q->verdict == RTD_QUANT_OK ? stdout : stderr, "%s: %s: %s: %s\n", PROG, input, tag[q->verdict], q->message);
    return q->verdict == RTD_QUANT_REFUSED;
}

static void on_warning(void *ctx, const char *msg)
{
    (void)ctx;
    fprintf(stderr, "%s: warning: %s\n", PROG, msg);
}

static int check_urdf(const args_t *A, const char *path)
{
    rtd_urdf_opts_t o = A->opts;
    o.warn = on_warning;
    rtd_urdf_t *u;
    char err[1024];
    if (rtd_urdf_load(path, &o, &u, err, sizeof err) != RTD_OK) {
        fprintf(stderr, "%s: %s\n", PROG, err);
        return 2;
    }
    rtd_quant_t q;
    rtd_quant_check(rtd_urdf_model(u), A->frac, &q);
    const rtd_urdf_link_info_t *const info = rtd_urdf_link_info(u, q.link);
    char where[1100];
    if (info) {
        snprintf(where, sizeof where, "%s:%d", path, info->line);
    } else {
        snprintf(where, sizeof where, "%s", path);
    }
    const int status = report(where, &q);
    rtd_urdf_free(u);
    return status;
}

static int check_model(const args_t *A, const char *name)
{
    for (int i = 0; i < rtd_ctl_n_models; i++) {
        if (strcmp(rtd_ctl_models[i].name, name) == 0) {
            rtd_quant_t q;
            rtd_quant_check(rtd_ctl_models[i].model, A->frac, &q);
            char where[300];
            snprintf(where, sizeof where, "model %.200s", name);
            return report(where, &q);
        }
    }
    fprintf(stderr, "%s: --model %s: no compiled-in model of this name\n", PROG, name);
    list_models();
    return 2;
}

int main(int argc, char **argv)
{
    static args_t A;
    const int bad = parse_args(argc, argv, &A);
    if (bad) {
        free(A.locks);
        return bad < 0 ? 0 : bad;
    }
    int status = 0;
    for (int i = 0; i < A.n_model; i++) {
        const int s = check_model(&A, A.model[i]);
        status = s > status ? s : status;
    }
    for (int i = 0; i < A.n_urdf; i++) {
        const int s = check_urdf(&A, A.urdf[i]);
        status = s > status ? s : status;
    }
    free(A.locks);
    return status;
}
