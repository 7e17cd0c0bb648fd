/*
 * The programs' command-line reader (rtd/linux/opts.h): rtd_opts_parse stops at the first word
 * (rtd-lcm-send's command and its -0.5,0), rtd_opts_parse_words takes the words anywhere
 * (rtd-urdf2c FILE --name x) and hands them back last in argv, in their order; short letters,
 * an option without its value, "--", and POSIXLY_CORRECT, which changes neither.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtd/linux/opts.h"
#include "rtd_test.h"

typedef struct {
    const char *name, *source;
    int flag, helped, usages;
    double num;
    char why[200];
} got_t;

static int on_help(void *ctx, const char *v)
{
    (void)v;
    ((got_t *)ctx)->helped++;
    return 0;
}

static void on_usage(void *ctx, const char *why)
{
    got_t *const g = ctx;
    g->usages++;
    snprintf(g->why, sizeof g->why, "%s", why);
}

/* The table every case reads, into *g. */
#define TABLE(g)                                                                        \
    const rtd_opt_t table[] = {                                                         \
        { "help", RTD_OPT_HELP, .call = on_help },                                      \
        { "name", RTD_OPT_TEXT, .text = &(g)->name },                                   \
        { "source", RTD_OPT_TEXT, .text = &(g)->source, .letter = 'o' },                \
        { "flag", RTD_OPT_SET, .flag = &(g)->flag, .set = 1 },                          \
        { "num", RTD_OPT_NUM, .num = &(g)->num, .lo = 0, .hi = 10 },                    \
    };                                                                                  \
    const int n_table = (int)(sizeof table / sizeof table[0])

#define ARGC(a) ((int)(sizeof(a) / sizeof(a)[0]) - 1)

static void test_opts_parse_stops_at_the_first_word(void **state)
{
    (void)state;
    got_t g = { 0 };
    TABLE(&g);
    char *argv[] = { "p", "--name", "x", "cmd", "-0.5,0", "--flag", NULL };
    int rest = -1;
    assert_int_equal(rtd_opts_parse("p", table, n_table, ARGC(argv), argv, &g, &rest), RTD_OPTS_GO_ON);
    assert_int_equal(rest, 3);
    assert_string_equal(g.name, "x");
    assert_int_equal(g.flag, 0);
    assert_string_equal(argv[3], "cmd");
    assert_string_equal(argv[4], "-0.5,0");
    char *stray[] = { "p", "--flag", "extra", NULL };
    assert_int_equal(rtd_opts_parse("p", table, n_table, ARGC(stray), stray, &g, NULL), 2);
}

static void test_opts_words_anywhere_come_back_last_in_order(void **state)
{
    (void)state;
    got_t g = { 0 };
    TABLE(&g);
    char *argv[] = { "p", "FILE", "--name", "x", "-o", "out.c", "-", "--flag", "--num=2.5", "--", "--not", "-h", NULL };
    int first = -1;
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(argv), argv, &g, on_usage, &first), RTD_OPTS_GO_ON);
    assert_string_equal(g.name, "x");
    assert_string_equal(g.source, "out.c");
    assert_int_equal(g.flag, 1);
    assert_true(g.num == 2.5);
    assert_int_equal(g.helped, 0);
    assert_int_equal(first, ARGC(argv) - 4);
    const char *const words[] = { "FILE", "-", "--not", "-h" };
    for (int k = 0; k < 4; k++) {
        assert_string_equal(argv[first + k], words[k]);
    }
    assert_string_equal(argv[0], "p");
    assert_string_equal(argv[1], "--name");
}

static void test_opts_words_none_and_short_letters(void **state)
{
    (void)state;
    got_t g = { 0 };
    TABLE(&g);
    char *argv[] = { "p", "-oout.c", "--sou", "again.c", NULL };
    int first = -1;
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(argv), argv, &g, on_usage, &first), RTD_OPTS_GO_ON);
    assert_int_equal(first, ARGC(argv));
    assert_string_equal(g.source, "again.c");
    char *plain[] = { "p", "-o", "x.c", NULL };
    int rest = -1;
    assert_int_equal(rtd_opts_parse("p", table, n_table, ARGC(plain), plain, &g, &rest), RTD_OPTS_GO_ON);
    assert_int_equal(rest, ARGC(plain));
    assert_string_equal(g.source, "x.c");
}

static void test_opts_words_errors(void **state)
{
    (void)state;
    got_t g = { 0 };
    TABLE(&g);
    int first = -1;
    char *missing[] = { "p", "FILE", "--name", NULL };
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(missing), missing, &g, on_usage, &first), 2);
    assert_int_equal(g.usages, 1);
    assert_string_equal(g.why, "--name needs a value");
    char *missing_short[] = { "p", "-o", NULL };
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(missing_short), missing_short, &g, on_usage, &first), 2);
    assert_string_equal(g.why, "-o needs a value");
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(missing), missing, &g, NULL, &first), 2);
    char *unknown[] = { "p", "FILE", "--bogus", NULL };
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(unknown), unknown, &g, on_usage, &first), 2);
    char *range[] = { "p", "--num", "11", NULL };
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(range), range, &g, on_usage, &first), 2);
    assert_int_equal(g.usages, 2);
    assert_int_equal(first, -1);
    char *help[] = { "p", "FILE", "-h", "--bogus", NULL };
    assert_int_equal(rtd_opts_parse_words("p", table, n_table, ARGC(help), help, &g, on_usage, &first), 0);
    assert_int_equal(g.helped, 1);
}

static void test_opts_words_whatever_posixly_correct_says(void **state)
{
    (void)state;
    got_t g = { 0 };
    TABLE(&g);
    setenv("POSIXLY_CORRECT", "1", 1);
    char *argv[] = { "p", "FILE", "--flag", NULL };
    int first = -1;
    const int r = rtd_opts_parse_words("p", table, n_table, ARGC(argv), argv, &g, on_usage, &first);
    unsetenv("POSIXLY_CORRECT");
    assert_int_equal(r, RTD_OPTS_GO_ON);
    assert_int_equal(g.flag, 1);
    assert_int_equal(first, 2);
    assert_string_equal(argv[2], "FILE");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_opts_parse_stops_at_the_first_word),
        cmocka_unit_test(test_opts_words_anywhere_come_back_last_in_order),
        cmocka_unit_test(test_opts_words_none_and_short_letters),
        cmocka_unit_test(test_opts_words_errors),
        cmocka_unit_test(test_opts_words_whatever_posixly_correct_says),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
