/*
 * The configuration file of rtd-ctl: a good file is applied as written; every kind of mistake
 * is rejected with the file, the line and the key in the message.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rtd/linux/config.h"
#include "rtd/models.h"
#include "rtd_test.h"

/* arm5 with the shoulder's limits unknown (a source that gave none), as a compiled-in table */
static rtd_link_t UNK_LINKS[5];
static rtd_model_t UNK_MODEL;
static const rtd_ctl_model_entry_t MODELS[] = { { "arm5", &rtd_model_arm5 }, { "lecture_2link", &rtd_model_lecture_2link },
                                                { "arm5_unknown", &UNK_MODEL } };
#define N_MODELS 3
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

/* PATH: where the text claims to come from (a URDF is found relative to its folder). */
static const char *PATH = "t.conf";
static int parse(const char *text)
{
    rtd_ctl_config_free(&CFG);
    return rtd_ctl_config_parse(PATH, text, MODELS, N_MODELS, &CFG, ERR, sizeof ERR);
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

/* --help-config's defaults are the ones a file gets: the table states each once, and the
 * defaults set in code (rtd_ctl_params_default, the parser's) agree with it. */
static void test_ctl_config_help_states_the_defaults(void **state)
{
    (void)state;
    static const char minimal[] = "model = arm5\n"
                                  "[joint base_yaw]\nbus = vcan0\ncan_id = 1\nt_max = 500\n[joint shoulder]\nbus = vcan2\ncan_id = 2\nt_max = 500\n"
                                  "[joint slide]\nbus = vcan1\ncan_id = 3\nt_max = 500\n[joint wrist]\nbus = vcan1\ncan_id = 4\nt_max = 500\n"
                                  "[joint aux]\nbus = vcan1\ncan_id = 5\nt_max = 500\n";
    if (parse(minimal) != 0) fail_msg("%s", ERR);
    char msg[300];
    if (rtd_ctl_config_defaults_differ(&CFG, msg, sizeof msg) != 0) fail_msg("%s", msg);
    CFG.params.sup.miss_stop++; /* and a default that differs is found */
    assert_int_equal(rtd_ctl_config_defaults_differ(&CFG, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "key 'miss_stop'"));
}

static void test_ctl_config_bad_values(void **state)
{
    (void)state;
    static const bad_case_t cases[] = {
        { 12, "kp = 1O", NULL, "t.conf:12: key 'kp': not a finite number: '1O'", NULL },
        { 12, "kp = nan", NULL, "t.conf:12: key 'kp': not a finite number", NULL },
        { 12, "kp = 0x10", NULL, "t.conf:12: key 'kp': not a finite number: '0x10'", NULL },
        { 12, "kp = 0x1p4", NULL, "t.conf:12: key 'kp': not a finite number: '0x1p4'", NULL },
        { 9, "bus = vcan0 vcan1", NULL, "t.conf:9: key 'bus': 'vcan0 vcan1' is not one interface name", NULL },
        { 9, "bus = ..", NULL, "t.conf:9: key 'bus': '..' is not one interface name", NULL },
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
    assert_int_equal(rtd_ctl_config_load("/nonexistent/x.conf", MODELS, N_MODELS, &CFG, ERR, sizeof ERR), -1);
    assert_true(strstr(ERR, "/nonexistent/x.conf: cannot open") == ERR);
    const char *path = "build/test-ctl-config.conf";
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(variant(0, NULL, NULL), f);
    fclose(f);
    if (rtd_ctl_config_load(path, MODELS, N_MODELS, &CFG, ERR, sizeof ERR) != 0) fail_msg("%s", ERR);
    f = fopen(path, "w");
    fputs("model = arm5\n", f);
    fputc(0, f);
    fclose(f);
    assert_int_equal(rtd_ctl_config_load(path, MODELS, N_MODELS, &CFG, ERR, sizeof ERR), -1);
    assert_non_null(strstr(ERR, "NUL byte"));
    remove(path);
}

/* ---------------------------------------------------------------- the robot from a URDF */

/* tests/data/ctl_arm3.urdf: j1, j2, j3 and a finger to lock; line numbers matter below. */
static const char *const ARM3[] = {
    "urdf = ctl_arm3.urdf",          /* 1: relative to tests/data/, the file's folder */
    "lock = finger",                 /* 2 */
    "tip = tool",                    /* 3 */
    "rate_hz = 500",                 /* 4 */
    "[joint j1]",                    /* 5 */
    "bus = vcan0",                   /* 6 */
    "can_id = 1",                    /* 7 */
    "drive = AK10_9",                /* 8 */
    "[joint j2]",                    /* 9 */
    "bus = vcan0",                   /* 10 */
    "can_id = 2",                    /* 11 */
    "drive = AK10_9",                /* 12 */
    "home = 0.5",                    /* 13 */
    "[joint j3]",                    /* 14 */
    "bus = vcan1",                   /* 15 */
    "can_id = 3",                    /* 16 */
    "home = -1",                     /* 17 */
    NULL,
};

static const char *arm3(int line, const char *repl, const char *extra)
{
    TEXT[0] = 0;
    for (int k = 0; ARM3[k]; k++) {
        const char *l = k + 1 == line ? (repl ? repl : "") : ARM3[k];
        strcat(TEXT, l);
        strcat(TEXT, "\n");
    }
    if (extra) strcat(TEXT, extra);
    return TEXT;
}

static void test_ctl_config_urdf_is_loaded_with_lock_tip_and_home(void **state)
{
    (void)state;
    PATH = "tests/data/t.conf";
    if (parse(arm3(0, NULL, NULL)) != 0) fail_msg("%s", ERR);
    assert_non_null(CFG.urdf);
    assert_ptr_equal(CFG.model, rtd_urdf_model(CFG.urdf));
    assert_string_equal(CFG.urdf_path, "tests/data/ctl_arm3.urdf");
    assert_int_equal(CFG.model->n, 3); /* the finger is locked */
    assert_string_equal(CFG.model->links[0].name, "j1");
    assert_string_equal(CFG.model->links[2].name, "j3");
    assert_string_equal(rtd_urdf_tip(CFG.urdf), "tool");
    assert_true(CFG.model->tool_link == 2);
    assert_near(CFG.home[0], 0, 0);
    assert_near(CFG.home[1], 0.5, 1e-12);
    assert_near(CFG.home[2], -1, 1e-12);
    /* the limits are the URDF's */
    assert_near(rtd_to_double(CFG.params.joint[2].lim.q_min), -2.5, 1e-6);
    assert_near(rtd_to_double(CFG.params.joint[2].lim.qd_max), 4, 1e-6);
    assert_near(rtd_to_double(CFG.params.joint[1].lim.tau_max), 30, 1e-4);
    assert_int_equal(CFG.joints[2].bus, 1);
    /* an absolute path is taken as it is */
    char cwd[800], line[900];
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(line, sizeof line, "urdf = %s/tests/data/ctl_arm3.urdf", cwd);
    PATH = "/elsewhere/t.conf";
    if (parse(arm3(1, line, NULL)) != 0) fail_msg("%s", ERR);
    assert_string_equal(CFG.urdf_path, line + 7);
    rtd_ctl_config_free(&CFG);
    assert_null(CFG.urdf);
    PATH = "t.conf";
}

static void test_ctl_config_urdf_errors_name_the_key(void **state)
{
    (void)state;
    PATH = "tests/data/t.conf";
    /* exactly one of model and urdf */
    expect(arm3(4, "model = arm5", NULL), "tests/data/t.conf:4: key 'model': the robot is named twice", "give one of them");
    expect(arm3(1, "", NULL), "tests/data/t.conf: key 'model': missing", "'urdf = FILE' or 'model = NAME'");
    expect(variant(2, "lock = base_yaw", NULL), "tests/data/t.conf:2: key 'lock': applies to 'urdf = FILE' only", NULL);
    expect(variant(2, "tip = tool", NULL), "tests/data/t.conf:2: key 'tip': applies to 'urdf = FILE' only", NULL);
    expect(arm3(1, "urdf =", NULL), "tests/data/t.conf:1: key 'urdf': no value", NULL);
    /* the loader's error after the key that asked for it */
    expect(arm3(1, "urdf = nosuch.urdf", NULL), "tests/data/t.conf:1: key 'urdf': ", "tests/data/nosuch.urdf");
    expect(arm3(2, "lock = nosuch", NULL), "tests/data/t.conf:2: key 'lock': ", "nosuch");
    expect(arm3(2, "lock = finger=x", NULL), "tests/data/t.conf:2: key 'lock': ", NULL);
    expect(arm3(3, "tip = nolink", NULL), "tests/data/t.conf:3: key 'tip': ", "nolink");
    /* a fault of the file is the file's, even where its message happens to contain the tip's or a
     * lock's name ("e" is in "effort") */
    expect("urdf = ../urdf/reject_nan.urdf\ntip = e\n", "tests/data/t.conf:1: key 'urdf': ",
           "reject_nan.urdf:25: <limit> of joint 'j2': effort=");
    /* a value that does not fit is refused, not cut (a waypoint could change meaning) */
    char longline[700] = "waypoint = 0.1";
    memset(longline + strlen(longline), ' ', 520);
    strcpy(longline + 14 + 520, " 0.25");
    expect(variant(33, longline, NULL), "tests/data/t.conf:33: key 'waypoint': value longer than 511 characters", NULL);
    char longurdf[700] = "urdf = ";
    memset(longurdf + 7, 'a', 600);
    longurdf[607] = 0;
    expect(arm3(1, longurdf, NULL), "tests/data/t.conf:1: key 'urdf': value longer than 511 characters", NULL);
    /* joints by their URDF names */
    expect(arm3(9, "[joint elbow]", NULL), "tests/data/t.conf:9: section [joint elbow]: URDF tests/data/ctl_arm3.urdf has no "
           "joint 'elbow'", "(its joints: j1, j2, j3)");
    expect(arm3(0, NULL, "[joint finger]\nbus = vcan1\ncan_id = 4\n"), "tests/data/t.conf:18: section [joint finger]: the "
           "joint is locked", NULL);
    expect(arm3(2, "", NULL), "tests/data/t.conf: no section [joint finger]", NULL); /* not locked: it moves */
    /* home inside the position limits */
    expect(arm3(17, "", NULL), "tests/data/t.conf:14: key 'home': the default home pose 0 is outside the position limits "
           "[-2.5, -0.5] of joint j3", "add 'home = V' to [joint j3]");
    expect(arm3(13, "home = 1.6", NULL), "tests/data/t.conf:13: key 'home': 1.6 is outside the position limits [-1.5, 1.5]", NULL);
    expect(arm3(13, "home = x", NULL), "tests/data/t.conf:13: key 'home': not a finite number", NULL);
    /* the configuration's own limits bound home too */
    expect(arm3(13, "home = 1.2\nq_max = 1", NULL), "tests/data/t.conf:13: key 'home': 1.2 is outside the position limits "
           "[-1.5, 1]", NULL);
    PATH = "t.conf";
}

/* The lines of `base` with line l1 replaced by r1 and line l2 by r2 (0: none). */
static const char *edit2(const char *const *base, int l1, const char *r1, int l2, const char *r2)
{
    TEXT[0] = 0;
    for (int k = 0; base[k]; k++) {
        strcat(TEXT, k + 1 == l1 ? r1 : k + 1 == l2 ? r2 : base[k]);
        strcat(TEXT, "\n");
    }
    return TEXT;
}

/* "arm5_unknown": arm5 with link j's range gone (flag: RTD_LINK_POS_UNKNOWN or _CONTINUOUS). */
static void unk_model_without_range(const int j, const unsigned flag)
{
    UNK_MODEL = rtd_model_arm5;
    UNK_MODEL.name = "arm5_unknown";
    memcpy(UNK_LINKS, rtd_model_arm5.links, sizeof UNK_LINKS);
    UNK_MODEL.links = UNK_LINKS;
    UNK_LINKS[j].flags |= (uint8_t)flag;
    UNK_LINKS[j].q_min = UNK_LINKS[j].q_max = UNK_LINKS[j].q_soft_min = UNK_LINKS[j].q_soft_max = rtd_from_double(0);
}

/* A model without a limit (velocity, effort, position): refused until the file gives it. */
static void test_ctl_config_unknown_limits_are_refused_until_given(void **state)
{
    (void)state;
    PATH = "t.conf";
    unk_model_without_range(1, RTD_LINK_POS_UNKNOWN);
    UNK_LINKS[1].qd_max = rtd_from_double(0);
    UNK_LINKS[1].tau_max = rtd_from_double(0);
    assert_int_equal(rtd_model_check(&UNK_MODEL, NULL), RTD_OK);
    /* line 13 is the shoulder's section, line 17 its last key */
    static const char *const M = "model = arm5_unknown";
    expect(edit2(GOOD, 1, M, 0, NULL), "t.conf:13: key 'q_min': model 'arm5_unknown' gives joint shoulder no position "
           "limits", "add q_min and q_max (rad or m) to [joint shoulder]");
    expect(edit2(GOOD, 1, M, 17, "sign = -1\nq_min = -1"), "t.conf:13: key 'q_max': model 'arm5_unknown'", NULL);
    expect(edit2(GOOD, 1, M, 17, "sign = -1\nq_min = -1\nq_max = 1.2"), "t.conf:13: key 'qd_max': model 'arm5_unknown' "
           "gives joint shoulder no velocity limit", "add qd_max (rad/s or m/s) to [joint shoulder]");
    expect(edit2(GOOD, 1, M, 17, "sign = -1\nq_min = -1\nq_max = 1.2\nqd_max = 3"), "t.conf:13: key 'tau_max': model "
           "'arm5_unknown' gives joint shoulder no effort limit", "add tau_max (N m or N, at most the drive's t_max 144)");
    if (parse(edit2(GOOD, 1, M, 17, "sign = -1\nq_min = -1\nq_max = 1.2\nqd_max = 3\ntau_max = 100")) != 0) fail_msg("%s", ERR);
    const rtd_ctl_joint_t *J = &CFG.params.joint[1];
    assert_near(rtd_to_double(J->lim.q_min), -1, 1e-6);
    assert_near(rtd_to_double(J->lim.q_max), 1.2, 1e-6);
    assert_near(rtd_to_double(J->q_soft_min), -1, 1e-6);
    assert_near(rtd_to_double(J->q_soft_max), 1.2, 1e-6);
    assert_near(rtd_to_double(J->lim.qd_max), 3, 1e-6);
    assert_near(rtd_to_double(J->traj_qd_max), 1.5, 1e-6); /* qd_max/2 of the limit in force */
    assert_near(rtd_to_double(J->lim.tau_max), 100, 1e-4);
    assert_true(rtd_to_double(J->plaus_q_max) > 1.2);
    rtd_ctl_t *c = (rtd_ctl_t *)calloc(1, sizeof *c);
    assert_int_equal(rtd_ctl_init(c, CFG.model, &CFG.params), RTD_OK);
    free(c);
}

/* A limit beyond the model's own is the file's word, and said. */
static void test_ctl_config_wider_limit_is_warned(void **state)
{
    (void)state;
    PATH = "t.conf";
    if (parse(variant(26, "tau_max = 18\nq_max = 3", NULL)) != 0) fail_msg("%s", ERR);
    assert_int_equal(CFG.n_warning, 1);
    assert_non_null(strstr(CFG.warning[0], "t.conf:27: key 'q_max': 3 is beyond model 'arm5''s own limit 2.5 for joint wrist"));
    assert_near(rtd_to_double(CFG.params.joint[3].lim.q_max), 3, 1e-6);
    if (parse(variant(26, "tau_max = 18\nq_max = 2", NULL)) != 0) fail_msg("%s", ERR); /* narrower: nothing to say */
    assert_int_equal(CFG.n_warning, 0);
}

/* A continuous joint (arm5's base_yaw made one): no position limit to configure; its home and
 * waypoints stay within the drive's position field (AK80_64: +-12.5 rad); q_min and q_max, when
 * both are given, are enforced. */
static void test_ctl_config_continuous_joint(void **state)
{
    (void)state;
    PATH = "t.conf";
    unk_model_without_range(0, RTD_LINK_CONTINUOUS);
    assert_int_equal(rtd_model_check(&UNK_MODEL, NULL), RTD_OK);
    static const char *const M = "model = arm5_unknown";
    if (parse(edit2(GOOD, 1, M, 12, "kp = 150\nhome = 7")) != 0) fail_msg("%s", ERR);
    const rtd_ctl_joint_t *J = &CFG.params.joint[0];
    assert_int_equal(J->lim.has_q_limits, 0);
    assert_near(rtd_to_double(J->q_soft_min), -12.5, 1e-6);
    assert_near(rtd_to_double(J->q_soft_max), 12.5, 1e-6);
    assert_near(CFG.home[0], 7, 1e-12);
    rtd_ctl_t *c = (rtd_ctl_t *)calloc(1, sizeof *c);
    assert_int_equal(rtd_ctl_init(c, CFG.model, &CFG.params), RTD_OK);
    free(c);
    expect(edit2(GOOD, 1, M, 12, "kp = 150\nhome = 100"), "t.conf:13: key 'home': 100 is outside what the drive's position "
           "field carries [-12.5, 12.5] for continuous joint base_yaw", NULL);
    expect(edit2(GOOD, 1, M, 32, "waypoint = 20 0.2 0.05 0.3 -0.2"), "t.conf:32: key 'waypoint': value 1 (20, joint base_yaw)",
           NULL);
    if (parse(edit2(GOOD, 1, M, 12, "kp = 150\nq_min = -1\nq_max = 2")) != 0) fail_msg("%s", ERR);
    assert_int_equal(CFG.params.joint[0].lim.has_q_limits, 1);
    assert_near(rtd_to_double(CFG.params.joint[0].lim.q_max), 2, 1e-6);
}

/* The same from a URDF whose joint j2 has 0 for every limit: the loader keeps them unknown. */
static void test_ctl_config_urdf_without_limits_needs_them_in_the_file(void **state)
{
    (void)state;
    PATH = "tests/data/t.conf";
    static const char *const U = "urdf = ctl_arm3_zero_limits.urdf";
    expect(edit2(ARM3, 1, U, 0, NULL), "tests/data/t.conf:9: key 'q_min': URDF tests/data/ctl_arm3_zero_limits.urdf gives "
           "joint j2 no position limits", "add q_min and q_max");
    expect(edit2(ARM3, 1, U, 13, "home = 0.5\nq_min = -1\nq_max = 1"), "tests/data/t.conf:9: key 'qd_max':", "add qd_max");
    expect(edit2(ARM3, 1, U, 13, "home = 0.5\nq_min = -1\nq_max = 1\nqd_max = 2"), "tests/data/t.conf:9: key 'tau_max':",
           "add tau_max");
    if (parse(edit2(ARM3, 1, U, 13, "home = 0.5\nq_min = -1\nq_max = 1\nqd_max = 2\ntau_max = 25")) != 0) fail_msg("%s", ERR);
    assert_true(CFG.model->links[1].flags & RTD_LINK_POS_UNKNOWN);
    assert_near(rtd_to_double(CFG.params.joint[1].lim.q_max), 1, 1e-6);
    assert_near(rtd_to_double(CFG.params.joint[1].lim.qd_max), 2, 1e-6);
    assert_near(rtd_to_double(CFG.params.joint[1].lim.tau_max), 25, 1e-4);
    assert_near(CFG.home[1], 0.5, 1e-12);
    /* the loader's warnings (the zeros stored as unknown), after the key that asked for the file */
    assert_true(CFG.n_warning >= 1);
    static const char W[] = "tests/data/t.conf:1: key 'urdf': tests/data/ctl_arm3_zero_limits.urdf:";
    if (strncmp(CFG.warning[0], W, strlen(W)) != 0) fail_msg("warning '%s', expected it to start '%s'", CFG.warning[0], W);
    rtd_ctl_config_free(&CFG);
    PATH = "t.conf";
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ctl_config_good_file_is_applied),
        cmocka_unit_test(test_ctl_config_syntax_errors_name_line),
        cmocka_unit_test(test_ctl_config_unknown_and_repeated_keys),
        cmocka_unit_test(test_ctl_config_help_states_the_defaults),
        cmocka_unit_test(test_ctl_config_bad_values),
        cmocka_unit_test(test_ctl_config_model_and_joints),
        cmocka_unit_test(test_ctl_config_waypoints),
        cmocka_unit_test(test_ctl_config_bus_load_and_files),
        cmocka_unit_test(test_ctl_config_urdf_is_loaded_with_lock_tip_and_home),
        cmocka_unit_test(test_ctl_config_urdf_errors_name_the_key),
        cmocka_unit_test(test_ctl_config_unknown_limits_are_refused_until_given),
        cmocka_unit_test(test_ctl_config_continuous_joint),
        cmocka_unit_test(test_ctl_config_wider_limit_is_warned),
        cmocka_unit_test(test_ctl_config_urdf_without_limits_needs_them_in_the_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
