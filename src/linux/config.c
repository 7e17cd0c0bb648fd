/* The configuration file of rtd-ctl (rtd/linux/config.h): read every line, then apply by section. */
#include "rtd/linux/config.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum { S_TOP, S_SUP, S_JOINT, S_TRAJ } sec_t;

/* How a key's value is read. */
typedef enum {
    V_FIRST,  /* model, urdf, lock, tip: read by the first pass (find_robot) */
    V_INT,    /* an integer (decimal or 0x hex) in lo..hi */
    V_NUM,    /* a finite number >= lo (> lo when lo_open), <= hi */
    V_BOOL,   /* yes/no, true/false, 1/0 */
    V_CHOICE, /* one of choices[]: its index */
    V_TEXT,   /* bus: an interface name (apply_bus) */
    V_DRIVE,  /* drive: a name of rtd/mit.h's list (drive_ranges) */
    V_LIST    /* waypoint: a value per joint (apply_traj) */
} vtype_t;

/* Where a value goes: the configuration, its controller parameters, the supervisor's numbers,
 * the joint's controller parameters or its MIT drive (the section's joint), the joint's home;
 * NOWHERE: a value another step uses (the drive's ranges, read by drive_ranges). */
typedef enum { NOWHERE, CFG, PARAMS, SUP, JOINT, MIT, HOME } at_t;
/* ... and as what */
typedef enum { AS_NONE, AS_INT, AS_U8, AS_I8, AS_U16, AS_U32, AS_REAL, AS_DOUBLE, AS_FLAG } as_t;

typedef struct {
    sec_t sec;
    const char *key, *unit, *def, *help;
    vtype_t type;
    double lo, hi;
    int lo_open;
    const char *(*refuse)(long v);     /* V_INT: why a value inside lo..hi is refused, or NULL */
    const char *const *choices;        /* V_CHOICE, NULL-terminated */
    at_t at;
    size_t off;                        /* offsetof the field in its struct */
    as_t as;
    unsigned flag;                     /* AS_FLAG: the bit a yes sets */
} keydef_t;

static const char *reply_len_gap(const long v)
{
    return v == 7 ? "replies have 6 or 8 bytes" : NULL;
}
static const char *sign_gap(const long v)
{
    return v == 0 ? "the sign is 1 or -1" : NULL;
}
static const char *const LAWS[] = { "gravity", "pd", "computed_torque", "mit", NULL }; /* rtd_law_t's order */

#define INF HUGE_VAL
#define FIRST(key, def, help) { S_TOP, key, "", def, help, V_FIRST, 0, 0, 0, NULL, NULL, NOWHERE, 0, AS_NONE, 0 }
#define INT(sec, key, unit, def, lo, hi, at, type, field, as, help) \
    { sec, key, unit, def, help, V_INT, lo, hi, 0, NULL, NULL, at, offsetof(type, field), as, 0 }
#define NUM(sec, key, unit, def, lo, open, hi, at, type, field, as, help) \
    { sec, key, unit, def, help, V_NUM, lo, hi, open, NULL, NULL, at, offsetof(type, field), as, 0 }
#define RANGE(key, unit, help) { S_JOINT, key, unit, "drive", help, V_NUM, 0, INF, 1, NULL, NULL, NOWHERE, 0, AS_NONE, 0 }
/* " NAME" for each drive model of rtd/mit.h, for the key's help text */
#define DRIVE_NAME(NAME, p, v, t, kp, kd) " " #NAME

/* Every key: the single description of the format (section, name, unit, default, meaning, how
 * it is read and checked, where it goes), printed by --help-config and applied by apply_key.
 * The defaults are set by rtd_ctl_params_default and parse(); test_ctl_config checks them
 * against this table's (rtd_ctl_config_defaults_differ). */
static const keydef_t KEYS[] = {
    FIRST("model", "(model or urdf)", "the robot: one of the tables compiled into the program (rtd-ctl --help lists them)"),
    FIRST("urdf", "(model or urdf)", "the robot: a URDF file read at start-up, relative to this file's folder unless absolute; [joint NAME] sections name its joints"),
    FIRST("lock", "none", "urdf: joints held fixed, J[=V],... (V rad or m, default 0), e.g. a gripper's fingers"),
    FIRST("tip", "last link", "urdf: the link that carries the tool frame"),
    INT(S_TOP, "rate_hz", "Hz", "1000", 1, 100000, CFG, rtd_ctl_config_t, rate_hz, AS_INT, "control rate; the period is 1/rate"),
    { S_TOP, "controller", "", "computed_torque", "gravity (g - kd qd) | pd (g + kp e + kd de) | computed_torque | mit (kp, kd on the drive, t_ff = ID of the desired state)",
      V_CHOICE, 0, 0, 0, NULL, LAWS, PARAMS, offsetof(rtd_ctl_params_t, law), AS_INT, 0 },
    { S_TOP, "friction", "", "no", "yes: include the model's friction in computed_torque and mit",
      V_BOOL, 0, 0, 0, NULL, NULL, PARAMS, offsetof(rtd_ctl_params_t, dyn_flags), AS_FLAG, RTD_DYN_FRICTION },
    { S_TOP, "debias", "", "yes", "undo the wire's truncation bias: carry each command's torque truncation into the next frame, read each reply field at the centre of its code",
      V_BOOL, 0, 0, 0, NULL, NULL, CFG, offsetof(rtd_ctl_config_t, debias), AS_INT, 0 },
    INT(S_TOP, "priority", "", "80", 0, 99, CFG, rtd_ctl_config_t, priority, AS_INT, "SCHED_FIFO priority 1..99 asked for; 0 keeps the normal policy"),
    INT(S_TOP, "cpu", "", "-1", -1, 1023, CFG, rtd_ctl_config_t, cpu, AS_INT, "pin the loop's thread to this CPU; -1: no pinning"),
    NUM(S_TOP, "duration_s", "s", "0", 0, 0, INF, CFG, rtd_ctl_config_t, duration_s, AS_DOUBLE, "stop after this long; 0: run until SIGINT or SIGTERM"),
    INT(S_TOP, "stop_ms", "ms", "200", 0, 60000, CFG, rtd_ctl_config_t, stop_ms, AS_INT, "at exit: controlled stop for this long, then exit motor mode on every drive"),
    INT(S_TOP, "bitrate", "bit/s", "1000000", 10000, 8000000, CFG, rtd_ctl_config_t, bitrate, AS_U32, "nominal bit rate of every bus (for the bus-load check)"),
    INT(S_TOP, "bus_load_warn", "%", "70", 1, 100, CFG, rtd_ctl_config_t, load_warn_pct, AS_INT, "warn when a bus's worst-case load (every frame fully bit-stuffed) is above this"),
    INT(S_TOP, "bus_load_max", "%", "90", 1, 100, CFG, rtd_ctl_config_t, load_max_pct, AS_INT, "refuse a configuration whose worst-case load on a bus is above this"),
    INT(S_SUP, "miss_stop", "periods", "3", 1, 60000, SUP, rtd_sup_params_t, miss_stop, AS_U16, "missing replies in a row that stop (fewer are held: row 1-2)"),
    INT(S_SUP, "miss_disable", "periods", "20", 1, 60000, SUP, rtd_sup_params_t, miss_disable, AS_U16, "missing replies in a row that disable (row 3)"),
    INT(S_SUP, "fresh_needed", "periods", "10", 1, 60000, SUP, rtd_sup_params_t, fresh_needed, AS_U16, "fresh periods from every joint before motor mode (rows 23, 25)"),
    INT(S_SUP, "txfail_stop", "periods", "3", 1, 60000, SUP, rtd_sup_params_t, txfail_stop, AS_U16, "refused transmits in a row that stop (row 18)"),
    INT(S_SUP, "txfail_disable", "periods", "20", 1, 60000, SUP, rtd_sup_params_t, txfail_disable, AS_U16, "refused transmits in a row that disable (row 18)"),
    INT(S_SUP, "overrun_stop", "periods", "3", 1, 60000, SUP, rtd_sup_params_t, overrun_stop, AS_U16, "overrunning periods in a row that stop (row 21)"),
    NUM(S_SUP, "overrun_ratio", "", "1.5", 1, 1, INF, PARAMS, rtd_ctl_params_t, overrun_ratio, AS_REAL, "a period whose true dt is at least this many T overran"),
    NUM(S_SUP, "ramp_s", "s", "1", 0, 0, INF, SUP, rtd_sup_params_t, ramp_s, AS_REAL, "ramp from gravity compensation to the controller after start"),
    NUM(S_SUP, "jump_factor", "", "2", 0, 1, INF, PARAMS, rtd_ctl_params_t, jump_factor, AS_REAL, "a position jump above jump_factor qd_max dt is implausible (row 8)"),
    NUM(S_SUP, "pos_margin", "rad (m)", "0.05", 0, 0, INF, PARAMS, rtd_ctl_params_t, pos_margin, AS_REAL, "beyond a position limit by more: controlled stop (row 14)"),
    NUM(S_SUP, "vel_stop_ratio", "", "1.25", 1, 0, INF, PARAMS, rtd_ctl_params_t, vel_stop_ratio, AS_REAL, "faster than this many qd_max: controlled stop (row 15)"),
    { S_JOINT, "bus", "", "(required)", "the joint's CAN interface, e.g. can0", V_TEXT, 0, 0, 0, NULL, NULL, NOWHERE, 0, AS_NONE, 0 },
    INT(S_JOINT, "can_id", "", "(required)", 1, 0x7FF, MIT, rtd_mit_joint_t, can_id, AS_U16, "the drive's CAN id, 1..0x7FF (decimal or 0x hex)"),
    INT(S_JOINT, "reply_id", "", "0", 0, 0x7FF, MIT, rtd_mit_joint_t, reply_id, AS_U16, "the id the drive replies with (the host's id)"),
    { S_JOINT, "reply_len", "bytes", "8", "6 (Katz firmware) or 8 (CubeMars: temperature and error code)",
      V_INT, 6, 8, 0, reply_len_gap, NULL, MIT, offsetof(rtd_mit_joint_t, reply_len), AS_U8, 0 },
    { S_JOINT, "drive", "", RTD_MIT_MODEL_DEFAULT, "drive model for the ranges, one of" RTD_MIT_MODELS(DRIVE_NAME) " (override with the keys below)",
      V_DRIVE, 0, 0, 0, NULL, NULL, NOWHERE, 0, AS_NONE, 0 },
    RANGE("p_max", "rad", "position range of the drive's fields, +-p_max"),
    RANGE("v_max", "rad/s", "velocity range, +-v_max"),
    RANGE("t_max", "N m", "torque range, +-t_max"),
    RANGE("kp_max", "N m/rad", "kp range, 0..kp_max"),
    RANGE("kd_max", "N m s/rad", "kd range, 0..kd_max"),
    { S_JOINT, "sign", "", "1", "1, or -1 where the drive's axis is inverted",
      V_INT, -1, 1, 0, sign_gap, NULL, MIT, offsetof(rtd_mit_joint_t, sign), AS_I8, 0 },
    NUM(S_JOINT, "zero", "rad", "0", -INF, 0, INF, MIT, rtd_mit_joint_t, q_zero, AS_REAL, "joint position at which the drive reports 0"),
    NUM(S_JOINT, "kp", "law", "100", 0, 0, INF, JOINT, rtd_ctl_joint_t, kp, AS_REAL, "position gain: N m/rad (pd, mit) or 1/s^2 (computed_torque)"),
    NUM(S_JOINT, "kd", "law", "20", 0, 0, INF, JOINT, rtd_ctl_joint_t, kd, AS_REAL, "velocity gain: N m s/rad (gravity, pd, mit) or 1/s (computed_torque)"),
    NUM(S_JOINT, "stop_kd", "N m s/rad", "1", 0, 0, INF, JOINT, rtd_ctl_joint_t, stop_kd, AS_REAL, "the drive's damping during a controlled stop"),
    NUM(S_JOINT, "tau_max", "N m", "model", 0, 1, INF, JOINT, rtd_ctl_joint_t, lim.tau_max, AS_REAL, "torque limit (row 12); at most t_max"),
    NUM(S_JOINT, "tau_step", "N m/period", "1", 0, 1, INF, JOINT, rtd_ctl_joint_t, lim.step_max, AS_REAL, "torque rate limit (row 13)"),
    NUM(S_JOINT, "q_min", "rad (m)", "model", -INF, 0, INF, JOINT, rtd_ctl_joint_t, lim.q_min, AS_REAL, "lower position limit (row 14)"),
    NUM(S_JOINT, "q_max", "rad (m)", "model", -INF, 0, INF, JOINT, rtd_ctl_joint_t, lim.q_max, AS_REAL, "upper position limit (row 14)"),
    NUM(S_JOINT, "qd_max", "rad/s (m/s)", "model", 0, 1, INF, JOINT, rtd_ctl_joint_t, lim.qd_max, AS_REAL, "velocity limit (row 15)"),
    NUM(S_JOINT, "temp_warn", "degC", "70", -INF, 0, INF, JOINT, rtd_ctl_joint_t, lim.temp_warn_c, AS_REAL, "derating of tau_max starts (row 16)"),
    NUM(S_JOINT, "temp_max", "degC", "85", -INF, 0, INF, JOINT, rtd_ctl_joint_t, lim.temp_max_c, AS_REAL, "over temperature: controlled stop; the derating reaches derate_min"),
    NUM(S_JOINT, "derate_min", "", "0.3", 0, 0, 1, JOINT, rtd_ctl_joint_t, lim.derate_min, AS_REAL, "fraction of tau_max left at temp_max"),
    NUM(S_JOINT, "traj_vel", "rad/s (m/s)", "qd_max/2", 0, 1, INF, JOINT, rtd_ctl_joint_t, traj_qd_max, AS_REAL, "trajectory speed limit"),
    NUM(S_JOINT, "traj_acc", "rad/s^2", "2 qd_max", 0, 1, INF, JOINT, rtd_ctl_joint_t, traj_qdd_max, AS_REAL, "trajectory acceleration limit"),
    { S_JOINT, "home", "rad (m)", "0", "home pose: rtd-sim and rtd-sim-lcm start the arm there (--q0 overrides); inside q_min..q_max",
      V_NUM, -INF, INF, 0, NULL, NULL, HOME, 0, AS_DOUBLE, 0 },
    { S_TRAJ, "waypoint", "rad (m)", "", "one waypoint, a value per joint in the model's order; repeat for more (up to 16)",
      V_LIST, 0, 0, 0, NULL, NULL, NOWHERE, 0, AS_NONE, 0 },
};
#define N_KEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

static const char *const SEC_NAME[] = { "top", "supervisor", "joint NAME", "trajectory" };

void rtd_ctl_config_help(void *file)
{
    FILE *f = file;
    sec_t last = (sec_t)-1;
    for (int k = 0; k < N_KEYS; k++) {
        if (KEYS[k].sec != last) {
            last = KEYS[k].sec;
            fprintf(f, last == S_TOP ? "\n(top of the file)\n" : "\n[%s]\n", SEC_NAME[last]);
        }
        fprintf(f, "  %-15s %-12s default %-16s %s\n", KEYS[k].key, KEYS[k].unit, KEYS[k].def, KEYS[k].help);
    }
}

/* ------------------------------------------------------------------ pass 1: the lines */

#define MAX_ENTRIES 2048
#define MAX_VAL 512

typedef struct {
    int line;
    sec_t sec;
    int joint;            /* S_JOINT: the model's joint index */
    int key;              /* index into KEYS */
    char val[MAX_VAL];
} entry_t;

typedef struct {
    const char *path;
    char *err;
    size_t errlen;
    entry_t *e;
    int n;
    int joint_line[RTD_MAX_JOINTS]; /* the line of each joint's section header, 0 if none */
    rtd_ctl_config_t *cfg;
    int urdf_line;                /* the line of `urdf = `, 0 for a compiled-in model */
    char lock_buf[MAX_VAL];       /* `lock = `'s value, which locks[].joint point into */
    rtd_urdf_joint_value_t locks[RTD_CTL_MAX_LOCKS];
    int n_locks;
} parse_t;

static int fail(parse_t *P, const int line, const char *key, const char *fmt, ...)
{
    char msg[1400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (line > 0 && key) {
        snprintf(P->err, P->errlen, "%s:%d: key '%s': %s", P->path, line, key, msg);
    } else if (line > 0) {
        snprintf(P->err, P->errlen, "%s:%d: %s", P->path, line, msg);
    } else if (key) {
        snprintf(P->err, P->errlen, "%s: key '%s': %s", P->path, key, msg);
    } else {
        snprintf(P->err, P->errlen, "%s: %s", P->path, msg);
    }
    return -1;
}

static char *trim(char *s)
{
    while (*s && isspace((unsigned char)*s)) s++;
    char *end = s + strlen(s);
    while (end > s && isspace((unsigned char)end[-1])) *--end = 0;
    return s;
}

static int find_key(const sec_t sec, const char *key)
{
    for (int k = 0; k < N_KEYS; k++) {
        if (KEYS[k].sec == sec && strcmp(KEYS[k].key, key) == 0) return k;
    }
    return -1;
}

static int model_joint(const rtd_model_t *m, const char *name)
{
    for (int j = 0; j < m->n; j++) {
        if (m->links[j].name && strcmp(m->links[j].name, name) == 0) return j;
    }
    return -1;
}

static void joint_list(const rtd_model_t *m, char *out, size_t len)
{
    out[0] = 0;
    for (int j = 0; j < m->n; j++) {
        const size_t used = strlen(out);
        snprintf(out + used, len - used, "%s%s", j ? ", " : "", m->links[j].name ? m->links[j].name : "?");
    }
}

/* The next line of *s into buf (cap bytes), without its newline; *s moves past it. Returns the
 * line's length, or -1 (buf untouched) when it does not fit. */
static long next_line(const char **s, char *buf, const size_t cap)
{
    const char *nl = strchr(*s, '\n');
    const size_t len = nl ? (size_t)(nl - *s) : strlen(*s);
    const char *start = *s;
    *s = nl ? nl + 1 : *s + len;
    if (len >= cap) return -1;
    memcpy(buf, start, len);
    buf[len] = 0;
    return (long)len;
}

/* The value of top-level `key` (the first one: a repeat is an error of read_lines) into val;
 * its line, 0 when there is none, minus its line when the value does not fit. */
static int scan_top(const char *text, const char *key, char *val, const size_t cap)
{
    const size_t kl = strlen(key);
    int line = 0;
    const char *s = text;
    while (*s) {
        line++;
        char buf[MAX_VAL + 128];
        if (next_line(&s, buf, sizeof buf) < 0) continue;
        char *hash = strchr(buf, '#');
        if (hash) *hash = 0;
        char *t = trim(buf);
        if (*t == '[') return 0;
        char *eq = strchr(t, '=');
        if (eq && strncmp(t, key, kl) == 0 && (isspace((unsigned char)t[kl]) || t[kl] == '=')) {
            const char *v = trim(eq + 1);
            if (strlen(v) >= cap) return -line; /* too long: the caller names it */
            snprintf(val, cap, "%s", v);
            return line;
        }
    }
    return 0;
}

static void on_urdf_warning(void *ctx, const char *msg)
{
    parse_t *P = ctx;
    rtd_ctl_config_t *c = P->cfg;
    if (c->n_warning < RTD_CTL_MAX_WARN) {
        snprintf(c->warning[c->n_warning], sizeof c->warning[0], "%s:%d: key 'urdf': %s", P->path, P->urdf_line, msg);
    }
    c->n_warning++;
}

/* `urdf = FILE` (with `lock`, `tip`): load and check it. */
static int load_urdf(parse_t *P, const char *file, const int lock_line, const int tip_line, const char *tip)
{
    rtd_ctl_config_t *c = P->cfg;
    const char *slash = strrchr(P->path, '/');
    const int dir_len = file[0] == '/' || !slash ? 0 : (int)(slash - P->path) + 1;
    if (snprintf(c->urdf_path, sizeof c->urdf_path, "%.*s%s", dir_len, P->path, file) >= (int)sizeof c->urdf_path) {
        return fail(P, P->urdf_line, "urdf", "path longer than %zu characters", sizeof c->urdf_path - 1);
    }
    if (lock_line) {
        char lerr[300];
        P->n_locks = rtd_urdf_parse_values(P->lock_buf, P->locks, RTD_CTL_MAX_LOCKS, 0, lerr, sizeof lerr);
        if (P->n_locks < 0) {
            P->n_locks = 0;
            return fail(P, lock_line, "lock", "%s (the form is J[=V],...)", lerr);
        }
    }
    const rtd_urdf_opts_t o = { .tip = tip_line ? tip : NULL, .locks = P->locks, .n_locks = (size_t)P->n_locks,
                                .warn = on_urdf_warning, .warn_ctx = P };
    char uerr[1024] = "";
    const rtd_err_t e = rtd_urdf_load(c->urdf_path, &o, &c->urdf, uerr, sizeof uerr);
    if (e != RTD_OK) {
        c->urdf = NULL;
        /* the loader names what is wrong and where in the URDF; this names the key that asked */
        const size_t pl = strlen(c->urdf_path);
        const char *what = strncmp(uerr, c->urdf_path, pl) == 0 ? uerr + pl : uerr; /* past the file's name */
        int line = P->urdf_line;
        const char *key = "urdf";
        /* the loader names an option it was given as the element "--tip LINK" or "--lock J", or
         * says "--lock value": those are the keys' faults, anything else is the file's */
        if (tip_line && strstr(what, ": --tip ")) line = tip_line, key = "tip";
        if (lock_line && (strstr(what, ": --lock ") || strstr(what, ": --lock value "))) line = lock_line, key = "lock";
        return fail(P, line, key, "%s%s%s (%s)", what == uerr ? c->urdf_path : "", what == uerr && uerr[0] ? ": " : "", uerr,
                    rtd_err_str(e));
    }
    c->model = rtd_urdf_model(c->urdf);
    return 0;
}

/* The top keys that name the robot, found before any other line is read. */
typedef struct {
    char name[MAX_VAL], file[MAX_VAL], tip[MAX_VAL];
    int model_line, urdf_line, lock_line, tip_line;
} robot_keys_t;

/* `model`, `urdf`, `lock` (into P->lock_buf) and `tip`: each value, and one robot named. */
static int robot_keys(parse_t *P, const char *text, robot_keys_t *r, const char *list)
{
    static const char *const what[] = { "model", "urdf", "lock", "tip" };
    char *const vals[] = { r->name, r->file, P->lock_buf, r->tip };
    int *const lines[] = { &r->model_line, &r->urdf_line, &r->lock_line, &r->tip_line };
    for (int k = 0; k < 4; k++) {
        *lines[k] = scan_top(text, what[k], vals[k], MAX_VAL);
        if (*lines[k] < 0) return fail(P, -*lines[k], what[k], "value longer than %d characters", MAX_VAL - 1);
    }
    if (r->model_line && r->urdf_line) {
        const int model_last = r->model_line > r->urdf_line;
        return fail(P, model_last ? r->model_line : r->urdf_line, model_last ? "model" : "urdf",
                    "the robot is named twice, 'model = %s' (line %d) and 'urdf = %s' (line %d): give one of them", r->name,
                    r->model_line, r->file, r->urdf_line);
    }
    if (!r->model_line && !r->urdf_line) {
        return fail(P, 0, "model", "missing: name the robot at the top of the file, 'urdf = FILE' or 'model = NAME' (a "
                    "compiled-in table; linked into this program: %s)", list[0] ? list : "none");
    }
    for (int k = 0; k < 4; k++) {
        if (*lines[k] && !vals[k][0]) return fail(P, *lines[k], what[k], "no value");
    }
    if (r->model_line && (r->lock_line || r->tip_line)) {
        return fail(P, r->lock_line ? r->lock_line : r->tip_line, r->lock_line ? "lock" : "tip",
                    "applies to 'urdf = FILE' only: model '%s' is a compiled-in table", r->name);
    }
    return 0;
}

/* The robot first (joint sections need it to name their joints): `model = NAME`, a compiled-in
 * table, or `urdf = FILE`, loaded now. */
static int find_robot(parse_t *P, const char *text, const rtd_ctl_model_entry_t *models, const int n_models)
{
    rtd_ctl_config_t *c = P->cfg;
    static robot_keys_t r; /* 1.5 KB: off the stack, as the entries are */
    memset(&r, 0, sizeof r);
    char list[512] = "";
    for (int k = 0; k < n_models; k++) {
        const size_t used = strlen(list);
        snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", models[k].name);
    }
    if (robot_keys(P, text, &r, list)) return -1;
    if (r.urdf_line) {
        P->urdf_line = r.urdf_line;
        if (load_urdf(P, r.file, r.lock_line, r.tip_line, r.tip)) return -1;
    } else {
        for (int k = 0; k < n_models && !c->model; k++) {
            if (strcmp(models[k].name, r.name) == 0) c->model = models[k].model;
        }
        if (!c->model) return fail(P, r.model_line, "model", "unknown model '%s' (linked into this program: %s)", r.name, list);
    }
    const int cap = (int)(sizeof c->joints / sizeof c->joints[0]);
    if (c->model->n > cap) {
        return fail(P, r.urdf_line ? r.urdf_line : r.model_line, r.urdf_line ? "urdf" : "model",
                    "%d moving joints: this build drives at most %d (lock the others)", c->model->n, cap);
    }
    return 0;
}

static const char *robot_name(const parse_t *P)
{
    static char buf[1100];
    if (P->cfg->urdf) snprintf(buf, sizeof buf, "URDF %s", P->cfg->urdf_path);
    else snprintf(buf, sizeof buf, "model '%s'", P->cfg->model->name);
    return buf;
}

/* Printable ASCII and tabs only (a NUL, a control character or UTF-8 is refused, with its code). */
static int plain_text(parse_t *P, const int line, const char *buf, const size_t len)
{
    for (size_t k = 0; k < len; k++) {
        if (buf[k] == 0 || (!isprint((unsigned char)buf[k]) && buf[k] != '\t' && buf[k] != '\r')) {
            return fail(P, line, NULL, "a control character or a byte outside ASCII (code %u)", (unsigned char)buf[k]);
        }
    }
    return 0;
}

/* `[joint NAME]`: the model's joint, once. */
static int joint_header(parse_t *P, const int line, const char *jn, const rtd_model_t *m, int *joint)
{
    *joint = model_joint(m, jn);
    if (*joint < 0) {
        char list[512];
        joint_list(m, list, sizeof list);
        for (int k = 0; k < P->n_locks; k++) {
            if (strcmp(P->locks[k].joint, jn) == 0) {
                return fail(P, line, NULL, "section [joint %s]: the joint is locked (key 'lock'): only moving joints have a "
                            "section (%s)", jn, list);
            }
        }
        return fail(P, line, NULL, "section [joint %s]: %s has no joint '%s' (its joints: %s)", jn, robot_name(P), jn, list);
    }
    if (P->joint_line[*joint]) {
        return fail(P, line, NULL, "section [joint %s] repeated (first on line %d)", jn, P->joint_line[*joint]);
    }
    P->joint_line[*joint] = line;
    return 0;
}

/* A section header (t starts with '['): the section, and its joint for [joint NAME]. */
static int section_header(parse_t *P, const int line, char *t, const rtd_model_t *m, sec_t *sec, int *joint)
{
    char *close = strchr(t, ']');
    if (!close || *trim(close + 1)) return fail(P, line, NULL, "a section header is '[name]' alone on its line");
    *close = 0;
    char *name = trim(t + 1);
    if (strcmp(name, "supervisor") == 0) {
        *sec = S_SUP;
    } else if (strcmp(name, "trajectory") == 0) {
        *sec = S_TRAJ;
    } else if (strncmp(name, "joint", 5) == 0 && isspace((unsigned char)name[5])) {
        if (joint_header(P, line, trim(name + 5), m, joint)) return -1;
        *sec = S_JOINT;
    } else {
        return fail(P, line, NULL, "unknown section [%s] (sections: [supervisor], [joint NAME], [trajectory])", name);
    }
    return 0;
}

/* A key that is not in this section: where it belongs, if anywhere. */
static int misplaced_key(parse_t *P, const int line, const char *key, const sec_t sec)
{
    int other = -1;
    for (int s = S_TOP; s <= S_TRAJ && other < 0; s++) {
        if (find_key((sec_t)s, key) >= 0) other = s;
    }
    if (other < 0) return fail(P, line, key, "unknown key (rtd-ctl --help-config lists every key)");
    return fail(P, line, key, "unknown in %s%s%s; it belongs %s%s%s", sec == S_TOP ? "the top of the file" : "[",
                sec == S_TOP ? "" : SEC_NAME[sec], sec == S_TOP ? "" : "]", other == S_TOP ? "at the top of the file" : "in [",
                other == S_TOP ? "" : SEC_NAME[other], other == S_TOP ? "" : "]");
}

/* A `key = value` line of section sec (joint: its joint) into the entries. */
static int key_line(parse_t *P, const int line, char *t, const sec_t sec, const int joint)
{
    char *eq = strchr(t, '=');
    if (!eq) return fail(P, line, NULL, "expected 'key = value' or '[section]', got '%s'", t);
    *eq = 0;
    char *key = trim(t), *val = trim(eq + 1);
    if (!*key) return fail(P, line, NULL, "a key is missing before '='");
    const int k = find_key(sec, key);
    if (k < 0) return misplaced_key(P, line, key, sec);
    if (!*val) return fail(P, line, key, "no value");
    for (int i = 0; i < P->n && KEYS[k].type != V_LIST; i++) {
        if (P->e[i].key == k && P->e[i].sec == sec && (sec != S_JOINT || P->e[i].joint == joint)) {
            return fail(P, line, key, "given twice (first on line %d)", P->e[i].line);
        }
    }
    if (P->n >= MAX_ENTRIES) return fail(P, line, key, "more than %d settings", MAX_ENTRIES);
    entry_t *e = &P->e[P->n++];
    e->line = line;
    e->sec = sec;
    e->joint = sec == S_JOINT ? joint : -1;
    e->key = k;
    if (strlen(val) >= sizeof e->val) return fail(P, line, key, "value longer than %zu characters", sizeof e->val - 1);
    snprintf(e->val, sizeof e->val, "%s", val);
    return 0;
}

/* Pass 1: every line into the entries, by section; the first bad line is the error. */
static int read_lines(parse_t *P, const char *text, const rtd_model_t *m)
{
    int line = 0;
    sec_t sec = S_TOP;
    int joint = -1;
    const char *s = text;
    while (*s) {
        line++;
        char buf[MAX_VAL + 128];
        const long n = next_line(&s, buf, sizeof buf);
        if (n < 0) return fail(P, line, NULL, "line longer than %zu characters", sizeof buf - 1);
        if (plain_text(P, line, buf, (size_t)n)) return -1;
        char *hash = strchr(buf, '#');
        if (hash) *hash = 0;
        char *t = trim(buf);
        if (!*t) continue;
        if (*t == '[' ? section_header(P, line, t, m, &sec, &joint) : key_line(P, line, t, sec, joint)) return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ pass 2: the values */

#define KEY(e) (KEYS[(e)->key].key)
#define IS(e, name) (strcmp(KEY(e), name) == 0)
#define R(x) rtd_from_double(x)

static int read_int(parse_t *P, const entry_t *e, const keydef_t *k, double *out)
{
    char *end;
    errno = 0;
    const long v = strtol(e->val, &end, 0);
    if (end == e->val || *trim(end) || errno == ERANGE) return fail(P, e->line, k->key, "not an integer: '%s'", e->val);
    if (v < (long)k->lo || v > (long)k->hi) {
        return fail(P, e->line, k->key, "%ld is out of range %ld..%ld", v, (long)k->lo, (long)k->hi);
    }
    const char *why = k->refuse ? k->refuse(v) : NULL;
    if (why) return fail(P, e->line, k->key, "%ld: %s", v, why);
    *out = (double)v;
    return 0;
}

static int read_num(parse_t *P, const entry_t *e, const keydef_t *k, double *out)
{
    char *end;
    errno = 0;
    const double d = strtod(e->val, &end);
    if (end == e->val || *trim(end) || errno == ERANGE || !isfinite(d) || strpbrk(e->val, "xXpP")) {
        /* strtod takes C's hexadecimal floats (0x10, 0x1p4): a number key is decimal */
        return fail(P, e->line, k->key, "not a finite number: '%s'", e->val);
    }
    if (k->hi < INF && !(d >= k->lo && d <= k->hi)) return fail(P, e->line, k->key, "%s must be in %g..%g", e->val, k->lo, k->hi);
    if (k->lo_open && !(d > k->lo)) return fail(P, e->line, k->key, "%s must be above %g", e->val, k->lo);
    if (!(d >= k->lo)) return fail(P, e->line, k->key, "%s must be >= %g", e->val, k->lo);
    *out = d;
    return 0;
}

static int read_bool(parse_t *P, const entry_t *e, const keydef_t *k, double *out)
{
    static const char *const yes[] = { "yes", "true", "1" }, *const no[] = { "no", "false", "0" };
    for (int i = 0; i < 3; i++) {
        if (!strcmp(e->val, yes[i]) || !strcmp(e->val, no[i])) {
            *out = !strcmp(e->val, yes[i]);
            return 0;
        }
    }
    return fail(P, e->line, k->key, "expected yes or no, got '%s'", e->val);
}

static int read_choice(parse_t *P, const entry_t *e, const keydef_t *k, double *out)
{
    char list[256] = "";
    int n = 0;
    while (k->choices[n]) n++;
    for (int i = 0; i < n; i++) {
        if (!strcmp(e->val, k->choices[i])) {
            *out = i;
            return 0;
        }
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", i == 0 ? "" : i == n - 1 ? " or " : ", ",
                 k->choices[i]);
    }
    return fail(P, e->line, k->key, "expected %s, got '%s'", list, e->val);
}

/* A number, integer, yes/no or choice key's value, read and checked as the table says. */
static int read_value(parse_t *P, const entry_t *e, double *out)
{
    const keydef_t *k = &KEYS[e->key];
    switch (k->type) {
    case V_INT: return read_int(P, e, k, out);
    case V_NUM: return read_num(P, e, k, out);
    case V_BOOL: return read_bool(P, e, k, out);
    case V_CHOICE: return read_choice(P, e, k, out);
    default: return 0;
    }
}

/* The field a key's value goes to (joint j for the joint's keys), or NULL. */
static void *key_field(const keydef_t *k, rtd_ctl_config_t *c, const int j)
{
    switch (k->at) {
    case CFG: return (char *)c + k->off;
    case PARAMS: return (char *)&c->params + k->off;
    case SUP: return (char *)&c->params.sup + k->off;
    case JOINT: return (char *)&c->params.joint[j] + k->off;
    case MIT: return (char *)&c->joints[j] + k->off;
    case HOME: return &c->home[j];
    default: return NULL;
    }
}

/* Read a key's value and store it where the table says. */
static int apply_key(parse_t *P, const entry_t *e, rtd_ctl_config_t *c)
{
    const keydef_t *k = &KEYS[e->key];
    void *f = key_field(k, c, e->joint);
    double d = 0;
    if (!f) return 0; /* another step's (NOWHERE) */
    if (read_value(P, e, &d)) return -1;
    switch (k->as) {
    case AS_INT: *(int *)f = (int)d; break;
    case AS_U8: *(uint8_t *)f = (uint8_t)d; break;
    case AS_I8: *(int8_t *)f = (int8_t)d; break;
    case AS_U16: *(uint16_t *)f = (uint16_t)d; break;
    case AS_U32: *(uint32_t *)f = (uint32_t)d; break;
    case AS_REAL: *(rtd_real_t *)f = R(d); break;
    case AS_DOUBLE: *(double *)f = d; break;
    case AS_FLAG: *(unsigned *)f = d != 0 ? *(unsigned *)f | k->flag : *(unsigned *)f & ~k->flag; break;
    default: break;
    }
    return 0;
}

static const entry_t *find(const parse_t *P, const sec_t sec, const int joint, const char *key)
{
    for (int i = 0; i < P->n; i++) {
        const entry_t *e = &P->e[i];
        if (e->sec == sec && (sec != S_JOINT || e->joint == joint) && IS(e, key)) return e;
    }
    return NULL;
}

static int bus_index(rtd_ctl_config_t *c, const char *name)
{
    for (int b = 0; b < c->n_bus; b++) {
        if (strcmp(c->bus[b], name) == 0) return b;
    }
    const size_t len = strlen(name);
    if (c->n_bus >= RTD_CAN_MAX_BUSES || len >= sizeof c->bus[0]) return -1;
    memcpy(c->bus[c->n_bus], name, len + 1);
    return c->n_bus++;
}

/* A limit the model does not know (a URDF that gave none): the configuration must give it. Then
 * the trajectory's defaults follow the velocity limit in force. tm: the drive's torque range. */
static int given_unknown_limits(parse_t *P, const int j, rtd_ctl_config_t *c, const double tm)
{
    const char *jn = c->model->links[j].name;
    const rtd_link_t *L = &c->model->links[j];
    rtd_ctl_joint_t *J = &c->params.joint[j];
    if ((L->flags & RTD_LINK_POS_UNKNOWN) && !(L->flags & RTD_LINK_CONTINUOUS)) {
        static const char *const qk[] = { "q_min", "q_max" };
        for (int k = 0; k < 2; k++) {
            if (!find(P, S_JOINT, j, qk[k])) {
                return fail(P, P->joint_line[j], qk[k], "%s gives joint %s no position limits, and rtd-ctl drives no joint "
                            "with an unknown limit: add q_min and q_max (rad or m) to [joint %s]", robot_name(P), jn, jn);
            }
        }
    }
    if (!(rtd_to_double(L->qd_max) > 0) && !find(P, S_JOINT, j, "qd_max")) {
        return fail(P, P->joint_line[j], "qd_max", "%s gives joint %s no velocity limit, and rtd-ctl drives no joint with "
                    "an unknown limit: add qd_max (rad/s or m/s) to [joint %s]", robot_name(P), jn, jn);
    }
    if (!(rtd_to_double(L->tau_max) > 0) && !find(P, S_JOINT, j, "tau_max")) {
        return fail(P, P->joint_line[j], "tau_max", "%s gives joint %s no effort limit, and rtd-ctl drives no joint with "
                    "an unknown limit: add tau_max (N m or N, at most the drive's t_max %g) to [joint %s]", robot_name(P), jn,
                    tm, jn);
    }
    if (find(P, S_JOINT, j, "qd_max")) {
        if (!find(P, S_JOINT, j, "traj_vel")) J->traj_qd_max = rtd_mul(R(0.5), J->lim.qd_max);
        if (!find(P, S_JOINT, j, "traj_acc")) J->traj_qdd_max = rtd_mul(R(2.0), J->lim.qd_max);
    }
    return 0;
}

/* A limit the file sets beyond the model's own: allowed (the file is the integrator's word), but
 * said at start-up, since the URDF's limits usually come from the arm's maker. */
static void warn_wider(parse_t *P, const int j, const rtd_ctl_config_t *c)
{
    const rtd_link_t *L = &c->model->links[j];
    const rtd_ctl_joint_t *J = &c->params.joint[j];
    const int pos_known = !(L->flags & (RTD_LINK_CONTINUOUS | RTD_LINK_POS_UNKNOWN));
    const struct {
        const char *key;
        double file, model;
        int known;
    } k[] = {
        { "q_min", rtd_to_double(J->lim.q_min), rtd_to_double(L->q_min), pos_known },
        { "q_max", rtd_to_double(J->lim.q_max), rtd_to_double(L->q_max), pos_known },
        { "qd_max", rtd_to_double(J->lim.qd_max), rtd_to_double(L->qd_max), rtd_to_double(L->qd_max) > 0 },
        { "tau_max", rtd_to_double(J->lim.tau_max), rtd_to_double(L->tau_max), rtd_to_double(L->tau_max) > 0 },
    };
    for (unsigned i = 0; i < sizeof k / sizeof k[0]; i++) {
        const entry_t *e = find(P, S_JOINT, j, k[i].key);
        const int wider = i == 0 ? k[i].file < k[i].model - 1e-9 : k[i].file > k[i].model + 1e-9;
        if (!e || !k[i].known || !wider) continue;
        rtd_ctl_config_t *const cw = P->cfg;
        if (cw->n_warning < RTD_CTL_MAX_WARN) {
            snprintf(cw->warning[cw->n_warning], sizeof cw->warning[0],
                     "%.200s:%d: key '%s': %g is beyond %.300s's own limit %g for joint %.100s: this file's value is used",
                     P->path, e->line, k[i].key, k[i].file, robot_name(P), k[i].model, c->model->links[j].name);
        }
        cw->n_warning++;
    }
}

/* The home pose inside the position limits in force (the default 0 too: a Panda's joint 4 has
 * -3.07 .. -0.07, and a simulator started at 0 would stop the arm at once). */
static int home_inside(parse_t *P, const int j, const rtd_ctl_config_t *c)
{
    const char *jn = c->model->links[j].name;
    const rtd_ctl_joint_t *J = &c->params.joint[j];
    const double lo = rtd_to_double(J->lim.q_min), hi = rtd_to_double(J->lim.q_max), h = c->home[j];
    if (h >= lo && h <= hi) return 0;
    const entry_t *e = find(P, S_JOINT, j, "home");
    if (e && !J->lim.has_q_limits) {
        return fail(P, e->line, "home", "%g is outside what the drive's position field carries [%g, %g] for continuous joint %s", h,
                    lo, hi, jn);
    }
    if (e) return fail(P, e->line, "home", "%g is outside the position limits [%g, %g] of joint %s", h, lo, hi, jn);
    return fail(P, P->joint_line[j], "home", "the default home pose 0 is outside the position limits [%g, %g] of joint %s: "
                "add 'home = V' to [joint %s]", lo, hi, jn, jn);
}

/* The drive's ranges: its model's (rtd/mit.h's list), then the joint's range keys. */
typedef struct {
    double p, v, t, kp, kd;
} drive_ranges_t;

static int drive_ranges(parse_t *P, const int j, drive_ranges_t *r)
{
    static const struct {
        const char *name;
        drive_ranges_t r;
    } drives[] = {
#define DRIVE_ROW(NAME, p, vv, t, kp, kd) { #NAME, { p, vv, t, kp, kd } },
        RTD_MIT_MODELS(DRIVE_ROW)
#undef DRIVE_ROW
    };
    const int n_drives = (int)(sizeof drives / sizeof drives[0]);
    const entry_t *e = find(P, S_JOINT, j, "drive");
    const char *const model = e ? e->val : RTD_MIT_MODEL_DEFAULT;
    int drive = 0;
    while (drive < n_drives && strcmp(model, drives[drive].name) != 0) drive++;
    if (drive == n_drives) {
        char known[128] = "";
        for (int k = 0; k < n_drives; k++) {
            snprintf(known + strlen(known), sizeof known - strlen(known), "%s%s", k ? ", " : "", drives[k].name);
        }
        return fail(P, e ? e->line : P->joint_line[j], "drive", "unknown drive '%s' (known: %s)", model, known);
    }
    *r = drives[drive].r;
    static const char *const rk[] = { "p_max", "v_max", "t_max", "kp_max", "kd_max" };
    double *rv[] = { &r->p, &r->v, &r->t, &r->kp, &r->kd };
    for (int k = 0; k < 5; k++) {
        if ((e = find(P, S_JOINT, j, rk[k])) && read_value(P, e, rv[k])) return -1;
    }
    return 0;
}

/* `bus = NAME`: the joint's bus, by its index in the configuration's list of buses. */
static int apply_bus(parse_t *P, const entry_t *e, rtd_ctl_config_t *c)
{
    if (strlen(e->val) >= RTD_CAN_IFNAME_MAX) {
        return fail(P, e->line, KEY(e), "interface name longer than %d characters", RTD_CAN_IFNAME_MAX - 1);
    }
    /* Linux's rule for an interface name: no white space, no '/', no ':', not "." or ".." */
    if (strpbrk(e->val, " \t/:") || !strcmp(e->val, ".") || !strcmp(e->val, "..")) {
        return fail(P, e->line, KEY(e), "'%s' is not one interface name (one bus per joint: e.g. can0)", e->val);
    }
    const int b = bus_index(c, e->val);
    if (b < 0) return fail(P, e->line, KEY(e), "more than %d buses", RTD_CAN_MAX_BUSES);
    c->joints[e->joint].bus = (uint8_t)b;
    return 0;
}

/* The joint's section, with the keys every joint must have. */
static int joint_section(parse_t *P, const int j, const rtd_ctl_config_t *c)
{
    const char *jn = c->model->links[j].name;
    if (!P->joint_line[j]) {
        return fail(P, 0, NULL, "no section [joint %s]: every joint of %s needs its bus and CAN id", jn, robot_name(P));
    }
    static const char *const req[] = { "bus", "can_id" };
    for (int k = 0; k < 2; k++) {
        if (!find(P, S_JOINT, j, req[k])) return fail(P, P->joint_line[j], req[k], "missing in [joint %s]", jn);
    }
    return 0;
}

/* A failure named by the joint's key (its line if given, else the section's). */
static int fail_joint_key(parse_t *P, const int j, const char *key, const char *fmt, ...)
{
    const entry_t *e = find(P, S_JOINT, j, key);
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return fail(P, e ? e->line : P->joint_line[j], key, "%s", msg);
}

/* Limits and gains within what the drive's fields carry. */
static int within_drive(parse_t *P, const int j, const rtd_ctl_config_t *c, const drive_ranges_t *r)
{
    const rtd_ctl_joint_t *J = &c->params.joint[j];
    if (rtd_to_double(J->lim.tau_max) > r->t + 1e-9) {
        return fail_joint_key(P, j, "tau_max", "%g N m%s is above the drive's t_max %g N m", rtd_to_double(J->lim.tau_max),
                              find(P, S_JOINT, j, "tau_max") ? "" : " (the model's limit)", r->t);
    }
    if (rtd_to_double(J->stop_kd) > r->kd) {
        return fail_joint_key(P, j, "stop_kd", "%g is above the drive's kd_max %g", rtd_to_double(J->stop_kd), r->kd);
    }
    if (c->params.law == RTD_LAW_MIT && (rtd_to_double(J->kp) > r->kp || rtd_to_double(J->kd) > r->kd)) {
        return fail_joint_key(P, j, rtd_to_double(J->kp) > r->kp ? "kp" : "kd",
                              "with controller = mit the gains run on the drive: at most kp_max %g, kd_max %g", r->kp, r->kd);
    }
    return 0;
}

/* A continuous joint: no position limit, unless the file gives both (then they are enforced);
 * its waypoints and home stay within what the drive's position field can carry. */
static void continuous_limits(const parse_t *P, const int j, rtd_ctl_config_t *c, const double p_max)
{
    rtd_ctl_joint_t *J = &c->params.joint[j];
    if (!(c->model->links[j].flags & RTD_LINK_CONTINUOUS)) return;
    if (find(P, S_JOINT, j, "q_min") && find(P, S_JOINT, j, "q_max")) {
        J->lim.has_q_limits = 1;
        return;
    }
    const double z = rtd_to_double(c->joints[j].q_zero);
    J->lim.has_q_limits = 0;
    J->lim.q_min = J->q_soft_min = R(z - p_max);
    J->lim.q_max = J->q_soft_max = R(z + p_max);
}

/* Limits that depend on each other, named by the key that breaks them. */
static int limits_in_order(parse_t *P, const int j, const rtd_ctl_config_t *c, const drive_ranges_t *r)
{
    const rtd_ctl_joint_t *J = &c->params.joint[j];
    if (!(rtd_to_double(J->lim.q_min) < rtd_to_double(J->lim.q_max))) {
        return fail_joint_key(P, j, "q_max", "q_min %g is not below q_max %g", rtd_to_double(J->lim.q_min),
                              rtd_to_double(J->lim.q_max));
    }
    if (home_inside(P, j, c)) return -1;
    warn_wider(P, j, c);
    if (!(rtd_to_double(J->lim.temp_warn_c) < rtd_to_double(J->lim.temp_max_c))) {
        return fail_joint_key(P, j, "temp_max", "temp_warn %g is not below temp_max %g", rtd_to_double(J->lim.temp_warn_c),
                              rtd_to_double(J->lim.temp_max_c));
    }
    if (rtd_to_double(J->traj_qd_max) > rtd_to_double(J->lim.qd_max) || rtd_to_double(J->traj_qd_max) > r->v) {
        return fail_joint_key(P, j, "traj_vel", "%g is above qd_max %g or the drive's v_max %g", rtd_to_double(J->traj_qd_max),
                              rtd_to_double(J->lim.qd_max), r->v);
    }
    return 0;
}

/* What follows from the limits in force and the drive's ranges: the soft limits (inside the
 * hard ones when those were changed), the plausible feedback, the position resolution. */
static void derived_limits(rtd_ctl_joint_t *J, const drive_ranges_t *r)
{
    J->q_soft_min = R(fmax(rtd_to_double(J->q_soft_min), rtd_to_double(J->lim.q_min)));
    J->q_soft_max = R(fmin(rtd_to_double(J->q_soft_max), rtd_to_double(J->lim.q_max)));
    if (!(rtd_to_double(J->q_soft_min) < rtd_to_double(J->q_soft_max))) {
        J->q_soft_min = J->lim.q_min;
        J->q_soft_max = J->lim.q_max;
    }
    if (J->lim.has_q_limits) { /* as rtd_ctl_params_default, around the limits in force */
        J->plaus_q_min = rtd_sub(J->lim.q_min, R(0.5));
        J->plaus_q_max = rtd_add(J->lim.q_max, R(0.5));
    }
    J->plaus_qd_max = R(r->v * 1.001);
    J->plaus_tau_max = R(r->t * 1.001);
    J->q_res = R(2 * r->p / 65535.0);
}

/* One joint: its section, the drive (its ranges bound other keys), its keys, then the checks. */
static int apply_joint(parse_t *P, const int j, rtd_ctl_config_t *c)
{
    rtd_mit_joint_t *mj = &c->joints[j];
    drive_ranges_t r;
    if (joint_section(P, j, c) || drive_ranges(P, j, &r)) return -1;
    mj->range.p_min = R(-r.p), mj->range.p_max = R(r.p);
    mj->range.v_min = R(-r.v), mj->range.v_max = R(r.v);
    mj->range.t_min = R(-r.t), mj->range.t_max = R(r.t);
    mj->range.kp_min = R(0), mj->range.kp_max = R(r.kp);
    mj->range.kd_min = R(0), mj->range.kd_max = R(r.kd);
    mj->reply_id = 0;
    mj->reply_len = 8;
    mj->sign = 1;
    mj->q_zero = R(0);
    for (int i = 0; i < P->n; i++) {
        const entry_t *e = &P->e[i];
        if (e->sec != S_JOINT || e->joint != j) continue;
        if (KEYS[e->key].type == V_TEXT ? apply_bus(P, e, c) : apply_key(P, e, c)) return -1;
    }
    if (given_unknown_limits(P, j, c, r.t) || within_drive(P, j, c, &r)) return -1;
    continuous_limits(P, j, c, r.p);
    if (limits_in_order(P, j, c, &r)) return -1;
    derived_limits(&c->params.joint[j], &r);
    return 0;
}

static int apply_traj(parse_t *P, rtd_ctl_config_t *c)
{
    const int n = c->model->n;
    for (int i = 0; i < P->n; i++) {
        const entry_t *e = &P->e[i];
        if (e->sec != S_TRAJ) continue;
        if (c->n_wp >= RTD_TRAJ_MAX_WP) return fail(P, e->line, KEY(e), "more than %d waypoints", RTD_TRAJ_MAX_WP);
        const char *s = e->val;
        for (int j = 0; j < n; j++) {
            char *end;
            errno = 0;
            const double d = strtod(s, &end);
            if (end == s) {
                return fail(P, e->line, KEY(e), "%d values for %d joints (model '%s')", j, n, c->model->name);
            }
            if (errno == ERANGE || !isfinite(d)) return fail(P, e->line, KEY(e), "value %d is not a finite number", j + 1);
            const rtd_ctl_joint_t *J = &c->params.joint[j];
            if (d < rtd_to_double(J->q_soft_min) || d > rtd_to_double(J->q_soft_max)) {
                return fail(P, e->line, KEY(e), "value %d (%g, joint %s) is outside its soft limits [%g, %g]", j + 1, d,
                            c->model->links[j].name, rtd_to_double(J->q_soft_min), rtd_to_double(J->q_soft_max));
            }
            c->wp[c->n_wp * n + j] = R(d);
            s = end;
        }
        if (*trim((char *)s)) return fail(P, e->line, KEY(e), "more than %d values (model '%s' has %d joints)", n, c->model->name, n);
        c->n_wp++;
    }
    return 0;
}

/* The value a key's field holds, as a number. */
static double field_value(const keydef_t *k, const void *f)
{
    switch (k->as) {
    case AS_INT: return *(const int *)f;
    case AS_U8: return *(const uint8_t *)f;
    case AS_I8: return *(const int8_t *)f;
    case AS_U16: return *(const uint16_t *)f;
    case AS_U32: return *(const uint32_t *)f;
    case AS_REAL: return rtd_to_double(*(const rtd_real_t *)f);
    case AS_DOUBLE: return *(const double *)f;
    case AS_FLAG: return (*(const unsigned *)f & k->flag) != 0;
    default: return NAN;
    }
}

/* A key's default as the table states it, as a number; 0 when it states none (model, drive, ...). */
static int table_default(const keydef_t *k, double *out)
{
    char *end;
    if (k->type == V_BOOL) {
        *out = !strcmp(k->def, "yes");
        return !strcmp(k->def, "yes") || !strcmp(k->def, "no");
    }
    for (int i = 0; k->type == V_CHOICE && k->choices[i]; i++) {
        if (!strcmp(k->def, k->choices[i])) {
            *out = i;
            return 1;
        }
    }
    *out = strtod(k->def, &end);
    return k->type != V_CHOICE && end != k->def && *end == '\0';
}

int rtd_ctl_config_defaults_differ(rtd_ctl_config_t *cfg, char *msg, const size_t len)
{
    for (int i = 0; i < N_KEYS; i++) {
        const keydef_t *k = &KEYS[i];
        const void *f = key_field(k, cfg, 0);
        double def;
        if (!f || !table_default(k, &def)) continue;
        const double v = field_value(k, f);
        if (!(fabs(v - def) <= 1e-4 * fmax(1.0, fabs(def)))) {
            snprintf(msg, len, "key '%s': --help-config says the default is %s, a file without the key gets %g", k->key,
                     k->def, v);
            return -1;
        }
    }
    return 0;
}

void rtd_ctl_config_free(rtd_ctl_config_t *cfg)
{
    rtd_urdf_free(cfg->urdf);
    memset(cfg, 0, sizeof *cfg);
}

/* The defaults of what rtd_ctl_params_default does not set (--help-config states them too). */
static void loop_defaults(rtd_ctl_config_t *cfg)
{
    cfg->rate_hz = 1000;
    cfg->priority = 80;
    cfg->cpu = -1;
    cfg->stop_ms = 200;
    cfg->bitrate = 1000000;
    cfg->load_warn_pct = 70;
    cfg->debias = 1;
    cfg->load_max_pct = 90;
}

/* The supervisor's numbers in order: each disabling count at least its stopping one. */
static int sup_in_order(parse_t *P, const rtd_sup_params_t *s)
{
    const entry_t *e;
    if (s->miss_disable < s->miss_stop) {
        e = find(P, S_SUP, -1, "miss_disable");
        return fail(P, e ? e->line : 0, "miss_disable", "%d is below miss_stop %d", s->miss_disable, s->miss_stop);
    }
    if (s->txfail_disable < s->txfail_stop) {
        e = find(P, S_SUP, -1, "txfail_disable");
        return fail(P, e ? e->line : 0, "txfail_disable", "%d is below txfail_stop %d", s->txfail_disable, s->txfail_stop);
    }
    return 0;
}

/* The whole: the controller's own check, the CAN ids, the buses' worst-case load. */
static int whole_is_valid(parse_t *P, const rtd_ctl_config_t *cfg)
{
    const char *what;
    int joint, bad;
    if (rtd_ctl_params_check(&cfg->params, cfg->model, &what, &joint) != RTD_OK) {
        return fail(P, joint >= 0 ? P->joint_line[joint] : 0, what, "invalid%s%s", joint >= 0 ? " in [joint " : "",
                    joint >= 0 ? cfg->model->links[joint].name : "");
    }
    if (rtd_mit_config_check(cfg->joints, cfg->model->n, &bad) != RTD_OK) {
        const entry_t *e = bad >= 0 ? find(P, S_JOINT, bad, "can_id") : NULL;
        return fail(P, e ? e->line : 0, "can_id", "the CAN ids clash: two joints on one bus with the same can_id, or a can_id "
                    "equal to a reply_id%s%s", bad >= 0 ? " (joint " : "", bad >= 0 ? cfg->model->links[bad].name : "");
    }
    rtd_mit_load_cfg_t lc = { cfg->bitrate, (uint32_t)cfg->rate_hz, (uint32_t)cfg->load_warn_pct * 10000u,
                              (uint32_t)cfg->load_max_pct * 10000u };
    rtd_mit_bus_load_t load[RTD_CAN_MAX_BUSES];
    if (rtd_mit_bus_load(cfg->joints, cfg->model->n, &lc, load) == RTD_OK) return 0;
    for (int b = 0; b < cfg->n_bus; b++) {
        if (load[b].over) {
            return fail(P, 0, "bus", "bus %s would carry %.1f %% of %u bit/s at %d Hz in the worst case (%u joints; "
                        "bus_load_max %d %%): spread the joints over more buses or lower rate_hz", cfg->bus[b],
                        load[b].load_ppm / 1e4, cfg->bitrate, cfg->rate_hz, load[b].joints, cfg->load_max_pct);
        }
    }
    return 0;
}

/* The robot, the lines, then the values: the top and [supervisor], each joint, the trajectory. */
static int parse(const char *path, const char *text, const rtd_ctl_model_entry_t *models, const int n_models,
                 rtd_ctl_config_t *cfg, char *err, const size_t errlen)
{
    static entry_t entries[MAX_ENTRIES];
    parse_t P = { .path = path, .err = err, .errlen = errlen, .e = entries, .n = 0, .cfg = cfg };
    memset(cfg, 0, sizeof *cfg);
    if (find_robot(&P, text, models, n_models)) return -1;
    int bad;
    if (!cfg->urdf && rtd_model_check(cfg->model, &bad) != RTD_OK) { /* a URDF's load ends with the check */
        return fail(&P, 0, "model", "model '%s' fails its check at link %d", cfg->model->name, bad);
    }
    rtd_ctl_params_default(&cfg->params, cfg->model);
    loop_defaults(cfg);
    if (read_lines(&P, text, cfg->model)) return -1;
    for (int i = 0; i < P.n; i++) {
        const entry_t *e = &P.e[i];
        if ((e->sec == S_TOP || e->sec == S_SUP) && apply_key(&P, e, cfg)) return -1;
    }
    cfg->params.period = R(1.0 / cfg->rate_hz);
    for (int j = 0; j < cfg->model->n; j++) {
        if (apply_joint(&P, j, cfg)) return -1;
    }
    if (apply_traj(&P, cfg) || sup_in_order(&P, &cfg->params.sup)) return -1;
    return whole_is_valid(&P, cfg);
}

int rtd_ctl_config_parse(const char *path, const char *text, const rtd_ctl_model_entry_t *models, const int n_models,
                         rtd_ctl_config_t *cfg, char *err, const size_t errlen)
{
    const int r = parse(path, text, models, n_models, cfg, err, errlen);
    if (r) rtd_ctl_config_free(cfg); /* nothing kept from a refused file */
    return r;
}

int rtd_ctl_config_load(const char *path, const rtd_ctl_model_entry_t *models, const int n_models, rtd_ctl_config_t *cfg,
                        char *err, const size_t errlen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    static char text[1 << 20];
    const size_t len = fread(text, 1, sizeof text - 1, f);
    const int too_big = !feof(f);
    fclose(f);
    if (too_big) {
        snprintf(err, errlen, "%s: larger than %zu bytes", path, sizeof text - 1);
        return -1;
    }
    text[len] = 0;
    if (strlen(text) != len) {
        snprintf(err, errlen, "%s: contains a NUL byte", path);
        return -1;
    }
    return rtd_ctl_config_parse(path, text, models, n_models, cfg, err, errlen);
}
