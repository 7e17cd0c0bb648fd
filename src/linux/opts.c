/* The programs' command lines (rtd/linux/opts.h): a table of long options, getopt_long. */
#define _GNU_SOURCE
#include "rtd/linux/opts.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* getopt_long's value for entry k of the table (above any character it returns itself). */
#define OPT_VAL(k) (0x100 + (k))

static int number(const char *prog, const rtd_opt_t *op, const char *v)
{
    char *end;
    errno = 0;
    const double x = op->kind == RTD_OPT_INT ? (double)strtol(v, &end, 10) : strtod(v, &end);
    if (end != v && *end == '\0' && !errno && isfinite(x) && x >= op->lo && x <= op->hi) {
        *op->num = x;
        return 0;
    }
    if (op->what) {
        fprintf(stderr, "%s: --%s: '%s' %s\n", prog, op->name, v, op->what);
    } else {
        fprintf(stderr, "%s: --%s '%s': expected %s in [%g, %g]\n", prog, op->name, v,
                op->kind == RTD_OPT_INT ? "a whole number" : "a number", op->lo, op->hi);
    }
    return -1;
}

/* One option's value: 0, or -1 after a message. */
static int take(const char *prog, const rtd_opt_t *op, const char *v, void *ctx)
{
    switch (op->kind) {
    case RTD_OPT_SET: *op->flag = op->set; return 0;
    case RTD_OPT_TEXT: *op->text = v; return 0;
    case RTD_OPT_NUM:
    case RTD_OPT_INT: return number(prog, op, v);
    case RTD_OPT_CALL: return op->call(ctx, v);
    default: return -1;
    }
}

static int first_help(const rtd_opt_t *table, const int n)
{
    for (int k = 0; k < n; k++) {
        if (table[k].kind == RTD_OPT_HELP) return k;
    }
    return -1;
}

int rtd_opts_parse(const char *prog, const rtd_opt_t *table, const int n, const int argc, char **argv, void *ctx,
                   int *rest)
{
    struct option longopts[RTD_OPTS_MAX + 1];
    if (n < 0 || n > RTD_OPTS_MAX) {
        fprintf(stderr, "%s: %d options, more than rtd_opts_parse takes (%d)\n", prog, n, RTD_OPTS_MAX);
        return 2;
    }
    for (int k = 0; k < n; k++) {
        const int bare = table[k].kind == RTD_OPT_SET || table[k].kind == RTD_OPT_HELP;
        longopts[k] = (struct option){ table[k].name, bare ? no_argument : required_argument, NULL, OPT_VAL(k) };
    }
    longopts[n] = (struct option){ 0, 0, 0, 0 };
    opterr = 0;
    optind = 0; /* a fresh scan (GNU getopt) */
    for (;;) {
        const int at = optind ? optind : 1; /* the word getopt_long reads */
        const int c = getopt_long(argc, argv, "+:h", longopts, NULL);
        if (c == -1) break;
        const int k = c == 'h' ? first_help(table, n) : c - OPT_VAL(0);
        if (k < 0 || k >= n) { /* unknown, or the last word and without its value */
            fprintf(stderr, "%s: unknown or incomplete option '%s' (%s --help lists every option)\n", prog, argv[at], prog);
            return 2;
        }
        if (table[k].kind == RTD_OPT_HELP) {
            table[k].call(ctx, NULL);
            return 0;
        }
        if (take(prog, &table[k], optarg, ctx)) return 2;
    }
    if (rest) {
        *rest = optind;
    } else if (optind < argc) {
        fprintf(stderr, "%s: unexpected argument '%s': every option is --NAME [VALUE] (%s --help)\n", prog, argv[optind],
                prog);
        return 2;
    }
    return RTD_OPTS_GO_ON;
}
