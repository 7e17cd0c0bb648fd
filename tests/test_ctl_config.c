/*
 * The configuration file of rtd-ctl: a good file is applied as written; every kind of mistake
 * is rejected with the file, the line and the key in the message.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl_config.h"
#include "rtd/models.h"
#include "rtd_test.h"

static const rtd_ctl_model_entry_t MODELS[] = { { "arm5", &rtd_model_arm5 }, { "lecture_2link", &rtd_model_lecture_2link } };
static rtd_ctl_config_t CFG;
static char ERR[600];

/* arm5 on two buses; line numbers matter to the tests below (line 1 is "model = arm5"). */
static const char *const GOOD[] = {
    "model = arm5",                 /* 1 */
    "rate_hz = 500",                /* 2 */
    "controller = pd   # a comment",/* 3 */
    "",                             /* 4 */
    "[supervisor]",                 /* 5 */
    "miss_stop = 4",                /* 6 */
    "ramp_s = 0.5",                 /* 7 */
    "[joint base_yaw]",             /* 8 */
    "bus = vcan0",                  /* 9 */
    "can_id = 1",                   /* 10 */
    "drive = AK80_64",              /* 11 */
    "kp = 150",                     /* 12 */
    "[joint shoulder]",             /* 13 */
    "bus = vcan0",                  /* 14 */
    "can_id = 0x2",                 /* 15 */
    "drive = AK80_64",              /* 16 */
    "sign = -1",                    /* 17 */
    "[joint slide]",                /* 18 */
    "bus = vcan1",                  /* 19 */
    "can_id = 3",                   /* 20 */
    "t_max = 250",                  /* 21 */
    "tau_step = 2.5",               /* 22 */
    "[joint wrist]",                /* 23 */
    "bus = vcan1",                  /* 24 */
    "can_id = 4",                   /* 25 */
    "tau_max = 18",                 /* 26 */
    "reply_len = 6",                /* 27 */
    "[joint aux]",                  /* 28 */
    "bus = vcan1",                  /* 29 */
    "can_id = 5",                   /* 30 */
    "[trajectory]",                 /* 31 */
    "waypoint = 0.1 0.2 0.05 0.3 -0.2", /* 32 */
    "waypoint = 0 0 0 0 0",         /* 33 */
    NULL,
};

/* The good file with line `line` replaced by `repl` (NULL: deleted), and `extra` appended. */
static char TEXT[8192];
static const char *variant(int line, const char *repl, const char *extra)
{
    TEXT[0] = 0;
    for (int k = 0; GOOD[k]; k++) {
        const char *l = k + 1 == line ? repl : GOOD[k];
        if (k + 1 == line && !repl) l = "";
        strcat(TEXT, l);
        strcat(TEXT, "\n");
    }
    if (extra) strcat(TEXT, extra);
    return TEXT;
}

static int parse(const char *text)
{
    return rtd_ctl_config_parse("t.conf", text, MODELS, 2, &CFG, ERR, sizeof ERR);
}

/* The parse fails and the message starts with `prefix` and contains `part`. */
static void expect(const char *text, const char *prefix, const char *part)
{
    ERR[0] = 0;
    if (parse(text) == 0) fail_msg("accepted, expected an error starting '%s'", prefix);
    if (strncmp(ERR, prefix, strlen(prefix)) != 0 || (part && !strstr(ERR, part))) {
        fail_msg("message '%s', expected it to start '%s'%s%s", ERR, prefix, part ? " and contain " : "", part ? part : "");
    }
}

/* One bad file: line `line` of the good one replaced by `repl` (or `extra` appended), and the
 * message expected of it (see expect). */
typedef struct {
    int line;
    const char *repl, *extra, *prefix, *part;
} bad_case_t;

static void expect_all(const bad_case_t *c, const int n)
{
    for (int i = 0; i < n; i++) expect(variant(c[i].line, c[i].repl, c[i].extra), c[i].prefix, c[i].part);
}

static void test_ctl_config_good_file_is_applied(void **state)
{
    (void)state;
    if (parse(variant(0, NULL, NULL)) != 0) fail_msg("%s", ERR);
    assert_ptr_equal(CFG.model, &rtd_model_arm5);
    assert_int_equal(CFG.rate_hz, 500);
    assert_near(rtd_to_double(CFG.params.period), 0.002, 1e-9);
    assert_int_equal(CFG.params.law, RTD_LAW_PD);
    assert_int_equal(CFG.params.sup.miss_stop, 4);
    assert_int_equal(CFG.params.sup.miss_disable, 20); /* default */
    assert_near(rtd_to_double(CFG.params.sup.ramp_s), 0.5, 1e-7);
    assert_int_equal(CFG.n_bus, 2);
    assert_string_equal(CFG.bus[0], "vcan0");
    assert_string_equal(CFG.bus[1], "vcan1");
    assert_int_equal(CFG.joints[0].bus, 0);
    assert_int_equal(CFG.joints[2].bus, 1);
    assert_int_equal(CFG.joints[1].can_id, 2);
    assert_int_equal(CFG.joints[1].sign, -1);
    assert_int_equal(CFG.joints[3].reply_len, 6);
    assert_int_equal(CFG.joints[4].reply_len, 8);
    assert_near(rtd_to_double(CFG.joints[0].range.t_max), 144, 1e-4); /* AK80_64 */
    assert_near(rtd_to_double(CFG.joints[4].range.t_max), 18, 1e-4);  /* AK80_9 default */
    assert_near(rtd_to_double(CFG.joints[2].range.t_max), 250, 1e-4);
    assert_near(rtd_to_double(CFG.params.joint[0].kp), 150, 1e-4);
    assert_near(rtd_to_double(CFG.params.joint[2].lim.step_max), 2.5, 1e-6);
    assert_near(rtd_to_double(CFG.params.joint[1].lim.tau_max), 120, 1e-4); /* the model's */
    assert_near(rtd_to_double(CFG.params.joint[3].lim.tau_max), 18, 1e-4);
    assert_int_equal(CFG.n_wp, 2);
    assert_near(rtd_to_double(CFG.wp[3]), 0.3, 1e-6);
    assert_near(rtd_to_double(CFG.wp[5 + 4]), 0, 0);
    /* the params pass the core's own check */
    rtd_ctl_t *c = (rtd_ctl_t *)calloc(1, sizeof *c);
    assert_int_equal(rtd_ctl_init(c, CFG.model, &CFG.params), RTD_OK);
    free(c);
    /* CRLF line ends and tabs are fine */
    char crlf[8192] = "";
    for (int k = 0; GOOD[k]; k++) {
        strcat(crlf, "\t");
        strcat(crlf, GOOD[k]);
        strcat(crlf, "\r\n");
    }
    if (parse(crlf) != 0) fail_msg("%s", ERR);
}

static void test_ctl_config_syntax_errors_name_line(void **state)
{
    (void)state;
    static const bad_case_t cases[] = {
        { 6, "miss_stop 4", NULL, "t.conf:6: expected 'key = value'", NULL },
        { 5, "[supervisor", NULL, "t.conf:5: a section header", NULL },
        { 5, "[limits]", NULL, "t.conf:5: unknown section [limits]", NULL },
        { 6, " = 4", NULL, "t.conf:6: a key is missing", NULL },
        { 7, "ramp_s =", NULL, "t.conf:7: key 'ramp_s': no value", NULL },
        { 2, "rate_hz = 500\x01", NULL, "t.conf:2: a control character", NULL },
    };
    expect_all(cases, (int)(sizeof cases / sizeof cases[0]));
    char longline[2000];
    memset(longline, 'x', sizeof longline - 1);
    longline[sizeof longline - 1] = 0;
    expect(variant(4, longline, NULL), "t.conf:4: line longer than", NULL);
}

static void test_ctl_config_unknown_and_repeated_keys(void **state)
{
    (void)state;
    static const bad_case_t cases[] = {
        { 12, "kq = 150", NULL, "t.conf:12: key 'kq': unknown key", NULL },
        { 4, "kp = 3", NULL, "t.conf:4: key 'kp': unknown in the top of the file; it belongs in [joint NAME]", NULL },
        { 7, "rate_hz = 100", NULL, "t.conf:7: key 'rate_hz': unknown in [supervisor]", NULL },
        { 4, "rate_hz = 100", NULL, "t.conf:4: key 'rate_hz': given twice (first on line 2)", NULL },
        { 0, NULL, "[joint base_yaw]\n", "t.conf:34: section [joint base_yaw] repeated (first on line 8)", NULL },
    };
    expect_all(cases, (int)(sizeof cases / sizeof cases[0]));
    if (parse(variant(17, "kp = 1", NULL)) != 0) fail_msg("a kp in another joint: %s", ERR);
}

static void test_ctl_config_bad_values(void **state)
{
    (void)state;
    static const bad_case_t cases[] = {
        { 12, "kp = 1O", NULL, "t.conf:12: key 'kp': not a finite number: '1O'", NULL },
        { 12, "kp = nan", NULL, "t.conf:12: key 'kp': not a finite number", NULL },
        { 12, "kp = -3", NULL, "t.conf:12: key 'kp': -3 must be >= 0", NULL },
        { 2, "rate_hz = 0", NULL, "t.conf:2: key 'rate_hz': 0 is out of range 1..100000", NULL },
        { 2, "rate_hz = 1e3", NULL, "t.conf:2: key 'rate_hz': not an integer: '1e3'", NULL },
        { 3, "controller = lqr", NULL, "t.conf:3: key 'controller': expected gravity, pd", NULL },
        { 17, "sign = 0", NULL, "t.conf:17: key 'sign': 0: the sign is 1 or -1", NULL },
        { 27, "reply_len = 7", NULL, "t.conf:27: key 'reply_len': 7: replies have 6 or 8 bytes", NULL },
        { 10, "can_id = 0x800", NULL, "t.conf:10: key 'can_id': 2048 is out of range 1..2047", NULL },
        { 11, "drive = AK99", NULL, "t.conf:11: key 'drive': unknown drive 'AK99'", NULL },
        { 6, "miss_stop = 0", NULL, "t.conf:6: key 'miss_stop': 0 is out of range", NULL },
        { 6, "miss_stop = 30", NULL, "t.conf: key 'miss_disable': 20 is below miss_stop 30", NULL },
        { 0, NULL, "friction = maybe\n", "t.conf:34: key 'friction'", "unknown in [trajectory]" },
        { 4, "friction = maybe", NULL, "t.conf:4: key 'friction': expected yes or no, got 'maybe'", NULL },
        { 4, "debias = maybe", NULL, "t.conf:4: key 'debias': expected yes or no, got 'maybe'", NULL },
        { 22, "tau_step = 0", NULL, "t.conf:22: key 'tau_step': 0 must be above 0", NULL },
        { 12, "derate_min = 2", NULL, "t.conf:12: key 'derate_min': 2 must be in 0..1", NULL },
    };
    expect_all(cases, (int)(sizeof cases / sizeof cases[0]));
}

static void test_ctl_config_model_and_joints(void **state)
{
    (void)state;
    expect(variant(1, "model = ur6", NULL), "t.conf:1: key 'model': unknown model 'ur6'", "arm5, lecture_2link");
    expect(variant(1, NULL, NULL), "t.conf: key 'model': missing", NULL);
    expect(variant(13, "[joint elbow]", NULL), "t.conf:13: section [joint elbow]: model 'arm5' has no joint 'elbow'",
           "base_yaw, shoulder, slide, wrist, aux");
    /* a joint without its section, a section without can_id */
    char text[8192];
    strcpy(text, variant(0, NULL, NULL));
    char *aux = strstr(text, "[joint aux]");
    strcpy(aux, "[trajectory]\n");
    expect(text, "t.conf: no section [joint aux]", NULL);
    expect(variant(30, NULL, NULL), "t.conf:28: key 'can_id': missing in [joint aux]", NULL);
    expect(variant(26, NULL, NULL), "t.conf:23: key 'tau_max': 20 N m (the model's limit) is above the drive's t_max 18", NULL);
    expect(variant(26, "tau_max = 30", NULL), "t.conf:26: key 'tau_max': 30 N m is above the drive's t_max 18", NULL);
    expect(variant(30, "can_id = 4", NULL), "t.conf:30: key 'can_id': the CAN ids clash", NULL);
}

static void test_ctl_config_waypoints(void **state)
{
    (void)state;
    expect(variant(32, "waypoint = 0.1 0.2 0.05 0.3", NULL), "t.conf:32: key 'waypoint': 4 values for 5 joints", NULL);
    expect(variant(32, "waypoint = 0.1 0.2 0.05 0.3 0 0", NULL), "t.conf:32: key 'waypoint': more than 5 values", NULL);
    expect(variant(33, "waypoint = 0 0 0.5 0 0", NULL), "t.conf:33: key 'waypoint': value 3 (0.5, joint slide) is outside its soft limits", NULL);
    expect(variant(33, "waypoint = 0 0 x 0 0", NULL), "t.conf:33: key 'waypoint': 2 values for 5 joints", NULL);
    char many[4096] = "";
    for (int k = 0; k < RTD_TRAJ_MAX_WP + 1; k++) strcat(many, "waypoint = 0 0 0 0 0\n");
    expect(variant(0, NULL, many), "t.conf:", "more than 16 waypoints");
}

static void test_ctl_config_bus_load_and_files(void **state)
{
    (void)state;
    /* five joints on one bus at 2 kHz: far above 90 % of 1 Mbit/s */
    char text[8192];
    strcpy(text, variant(2, "rate_hz = 2000", NULL));
    for (char *p = strstr(text, "vcan1"); p; p = strstr(p, "vcan1")) p[4] = '0';
    expect(text, "t.conf: key 'bus': bus vcan0 would carry", "bus_load_max 90 %");
    /* files */
    assert_int_equal(rtd_ctl_config_load("/nonexistent/x.conf", MODELS, 2, &CFG, ERR, sizeof ERR), -1);
    assert_true(strstr(ERR, "/nonexistent/x.conf: cannot open") == ERR);
    const char *path = "build/test-ctl-config.conf";
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(variant(0, NULL, NULL), f);
    fclose(f);
    if (rtd_ctl_config_load(path, MODELS, 2, &CFG, ERR, sizeof ERR) != 0) fail_msg("%s", ERR);
    f = fopen(path, "w");
    fputs("model = arm5\n", f);
    fputc(0, f);
    fclose(f);
    assert_int_equal(rtd_ctl_config_load(path, MODELS, 2, &CFG, ERR, sizeof ERR), -1);
    assert_non_null(strstr(ERR, "NUL byte"));
    remove(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ctl_config_good_file_is_applied),
        cmocka_unit_test(test_ctl_config_syntax_errors_name_line),
        cmocka_unit_test(test_ctl_config_unknown_and_repeated_keys),
        cmocka_unit_test(test_ctl_config_bad_values),
        cmocka_unit_test(test_ctl_config_model_and_joints),
        cmocka_unit_test(test_ctl_config_waypoints),
        cmocka_unit_test(test_ctl_config_bus_load_and_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
