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

/* What getopt_long reads a table by: its long options, and its short ones after the order
 * ("+": stop at the first word; "-": hand each word back as 1), ':' (a missing value is ':'). */
typedef struct {
    struct option longopts[RTD_OPTS_MAX + 1];
    char shortopts[4 + 2 * RTD_OPTS_MAX];
} getopt_table_t;

static int build(const char *prog, const rtd_opt_t *table, const int n, const char order, getopt_table_t *g)
{
    if (n < 0 || n > RTD_OPTS_MAX) {
        fprintf(stderr, "%s: %d options, more than rtd_opts_parse takes (%d)\n", prog, n, RTD_OPTS_MAX);
        return 2;
    }
    size_t s = 0;
    g->shortopts[s++] = order;
    g->shortopts[s++] = ':';
    g->shortopts[s++] = 'h';
    for (int k = 0; k < n; k++) {
        const int bare = table[k].kind == RTD_OPT_SET || table[k].kind == RTD_OPT_HELP;
        g->longopts[k] = (struct option){ table[k].name, bare ? no_argument : required_argument, NULL, OPT_VAL(k) };
        if (table[k].letter) {
            g->shortopts[s++] = table[k].letter;
            if (!bare) g->shortopts[s++] = ':';
        }
    }
    g->longopts[n] = (struct option){ 0, 0, 0, 0 };
    g->shortopts[s] = '\0';
    return RTD_OPTS_GO_ON;
}

/* One reading: the program, its table, the context of its calls, and what a missing value is. */
typedef struct {
    const char *prog;
    const rtd_opt_t *table;
    int n;
    void *ctx;
    void (*usage)(void *ctx, const char *why);
} reader_t;

/* The entry of getopt_long's answer c, or -1: unknown, or (':') an option without its value. */
static int entry(const rtd_opt_t *table, const int n, const int c)
{
    if (c == 'h') return first_help(table, n);
    if (c >= OPT_VAL(0)) return c - OPT_VAL(0) < n ? c - OPT_VAL(0) : -1;
    for (int k = 0; k < n; k++) {
        if (table[k].letter && table[k].letter == c) return k;
    }
    return -1;
}

/* One answer c of getopt_long, read at the word `word`: GO_ON, 0 after HELP, or 2 after a message. */
static int answer(const reader_t *r, const int c, const char *word)
{
    const int k = entry(r->table, r->n, c);
    if (k < 0 && c == ':' && r->usage) {
        char why[160];
        snprintf(why, sizeof why, "%.100s needs a value", word);
        r->usage(r->ctx, why);
        return 2;
    }
    if (k < 0) {
        fprintf(stderr, "%s: unknown or incomplete option '%s' (%s --help lists every option)\n", r->prog, word, r->prog);
        return 2;
    }
    if (r->table[k].kind == RTD_OPT_HELP) {
        r->table[k].call(r->ctx, NULL);
        return 0;
    }
    return take(r->prog, &r->table[k], optarg, r->ctx) ? 2 : RTD_OPTS_GO_ON;
}

/* getopt_long over argv by g; with the order '-', the indices of the words it hands back go
 * into words[*n_words...]. */
static int scan(const reader_t *r, const getopt_table_t *g, const int argc, char **argv, int *words, int *n_words)
{
    opterr = 0;
    optind = 0; /* a fresh scan (GNU getopt) */
    for (;;) {
        const int at = optind ? optind : 1; /* the word getopt_long reads */
        const int c = getopt_long(argc, argv, g->shortopts, g->longopts, NULL);
        if (c == -1) return RTD_OPTS_GO_ON;
        if (c == 1) {
            words[(*n_words)++] = optind - 1;
            continue;
        }
        const int s = answer(r, c, argv[at]);
        if (s != RTD_OPTS_GO_ON) return s;
    }
}

int rtd_opts_parse(const char *prog, const rtd_opt_t *table, const int n, const int argc, char **argv, void *ctx,
                   int *rest)
{
    const reader_t rd = { prog, table, n, ctx, NULL };
    getopt_table_t g;
    int r = build(prog, table, n, '+', &g);
    if (r == RTD_OPTS_GO_ON) r = scan(&rd, &g, argc, argv, NULL, NULL);
    if (r != RTD_OPTS_GO_ON) return r;
    if (rest) {
        *rest = optind;
    } else if (optind < argc) {
        fprintf(stderr, "%s: unexpected argument '%s': every option is --NAME [VALUE] (%s --help)\n", prog, argv[optind],
                prog);
        return 2;
    }
    return RTD_OPTS_GO_ON;
}

/* Move the words (the indices at[0..n_words-1] of argv, ascending) after the other arguments, in
 * their order, through tmp (n_words places); returns where they begin. */
static int words_last(const int argc, char **argv, const int *at, const int n_words, char **tmp)
{
    for (int j = 0; j < n_words; j++) {
        tmp[j] = argv[at[j]];
    }
    int k = 1;
    for (int i = 1, j = 0; i < argc; i++) {
        if (j < n_words && at[j] == i) {
            j++;
        } else {
            argv[k++] = argv[i];
        }
    }
    for (int j = 0; j < n_words; j++) {
        argv[k + j] = tmp[j];
    }
    return n_words ? k : argc;
}

int rtd_opts_parse_words(const char *prog, const rtd_opt_t *table, const int n, const int argc, char **argv,
                         void *ctx, void (*usage)(void *ctx, const char *why), int *first)
{
    const reader_t rd = { prog, table, n, ctx, usage };
    getopt_table_t g;
    int r = build(prog, table, n, '-', &g);
    if (r != RTD_OPTS_GO_ON) return r;
    const size_t places = argc > 0 ? (size_t)argc : 1;
    int *const words = malloc(places * sizeof *words);
    char **const tmp = malloc(places * sizeof *tmp);
    int n_words = 0;
    if (!words || !tmp) {
        fprintf(stderr, "%s: out of memory\n", prog);
        r = 2;
    } else {
        r = scan(&rd, &g, argc, argv, words, &n_words);
    }
    if (r == RTD_OPTS_GO_ON) {
        for (int i = optind; i < argc; i++) { /* after "--" */
            words[n_words++] = i;
        }
        *first = words_last(argc, argv, words, n_words, tmp);
    }
    free(words);
    free(tmp);
    return r;
}
