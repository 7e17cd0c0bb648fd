/*
 * rtd/linux/opts.h - the programs' command lines: a table of long options read by getopt_long.
 *
 * Each program lists its options once (name, what kind of value, where it goes); rtd_opts_parse
 * reads argv in the order given and stops at the first word that is not an option, so a value
 * that starts with '-' after a command (rtd-lcm-send setpoint -0.5,0) is never an option.
 * --NAME=VALUE and unambiguous abbreviations are getopt_long's. Messages go to stderr and name
 * the program, the option and the value: "PROG: --rate: '0' is not a rate in Hz (1..100000)".
 * rtd_opts_parse_words reads the same table with the words anywhere among the options
 * (rtd-urdf2c FILE --name x, rtd-dyn rnea --friction), for programs whose words are no commands.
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
    char letter; /* 0, or also the short option -LETTER (not h): -o FILE, -oFILE (rtd-urdf2c's -o) */
} rtd_opt_t;

#define RTD_OPTS_GO_ON (-1)
#define RTD_OPTS_MAX 48

/* Read argv[1..] by the n options of table. Returns RTD_OPTS_GO_ON, 0 after a HELP option, or 2
 * after a message. rest: where the words after the options begin (rest == argc: none); NULL: any
 * such word is refused ("unexpected argument"). */
int rtd_opts_parse(const char *prog, const rtd_opt_t *table, int n, int argc, char **argv, void *ctx, int *rest);

/* As rtd_opts_parse, but options and words come in any order: a word is any argument that is
 * neither an option nor an option's value ("-" is one), and every argument after "--" is a word.
 * The words then stand last in argv, in the order given: argv[*first..argc-1] (*first == argc:
 * none; getopt_long's GNU permutation, whatever POSIXLY_CORRECT says). usage: NULL, or what an
 * option given without its value (the last argument) is: usage(ctx, "--frac needs a value")
 * prints the program's "PROG: WHY" and usage lines; NULL: the unknown-or-incomplete line. Returns
 * RTD_OPTS_GO_ON, 0 after a HELP option, or 2 after a message. */
int rtd_opts_parse_words(const char *prog, const rtd_opt_t *table, int n, int argc, char **argv, void *ctx,
                         void (*usage)(void *ctx, const char *why), int *first);

#endif /* RTD_LINUX_OPTS_H */
