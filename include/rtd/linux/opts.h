/*
 * rtd/linux/opts.h - the programs' command lines: a table of long options read by getopt_long.
 *
 * Each program lists its options once (name, what kind of value, where it goes); rtd_opts_parse
 * reads argv in the order given and stops at the first word that is not an option, so a value
 * that starts with '-' after a command (rtd-lcm-send setpoint -0.5,0) is never an option.
 * --NAME=VALUE and unambiguous abbreviations are getopt_long's. Messages go to stderr and name
 * the program, the option and the value: "PROG: --rate: '0' is not a rate in Hz (1..100000)".
 * Not thread-safe (getopt's state): start-up only.
 */
#ifndef RTD_LINUX_OPTS_H
#define RTD_LINUX_OPTS_H

typedef enum {
    RTD_OPT_SET,  /* no value: *flag = set */
    RTD_OPT_TEXT, /* *text = the value as it is */
    RTD_OPT_NUM,  /* *num = a finite number in [lo, hi] */
    RTD_OPT_INT,  /* *num = a whole decimal number in [lo, hi] */
    RTD_OPT_CALL, /* call(ctx, value): 0, or -1 after its own message */
    RTD_OPT_HELP  /* no value: call(ctx, NULL) prints, and the program exits 0 (-h: the first) */
} rtd_opt_kind_t;

typedef struct {
    const char *name; /* the long option, without its dashes */
    rtd_opt_kind_t kind;
    int *flag, set;
    const char **text;
    double *num, lo, hi;
    const char *what; /* NUM, INT: the message's end, e.g. "is not a rate in Hz (1..100000)"; NULL:
                       * "expected a number in [lo, hi]" */
    int (*call)(void *ctx, const char *value);
} rtd_opt_t;

#define RTD_OPTS_GO_ON (-1)
#define RTD_OPTS_MAX 48

/* Read argv[1..] by the n options of table. Returns RTD_OPTS_GO_ON, 0 after a HELP option, or 2
 * after a message. rest: where the words after the options begin (rest == argc: none); NULL: any
 * such word is refused ("unexpected argument"). */
int rtd_opts_parse(const char *prog, const rtd_opt_t *table, int n, int argc, char **argv, void *ctx, int *rest);

#endif /* RTD_LINUX_OPTS_H */
