/* The simulated arm and drives on the bus: command rounds, replies, faults, the frame log. */
#include "sim.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* What a fault kind's `value` must be, beyond a finite number. */
typedef enum { VALUE_ANY, VALUE_INDEX, VALUE_NOT_NEGATIVE } value_rule_t;

/* The fault kinds in rtd_sim_fault_kind_t's order: the name, the default of `value`, and the
 * rule `value` obeys (VALUE_INDEX: an integer 0..below - 1, `what` says of what). */
static const struct {
    const char *name;
    double value;
    value_rule_t rule;
    int below;
    const char *what;
} fault_kinds[RTD_SIM_FAULT__COUNT] = {
    [RTD_SIM_FAULT_DROP] = { "drop", 0, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_DELAY] = { "delay", 0.005, VALUE_NOT_NEGATIVE, 0, NULL },
    [RTD_SIM_FAULT_STALE] = { "stale", 0, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_CORRUPT] = { "corrupt", 0, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_SHORT] = { "short", 3, VALUE_INDEX, 6, "a length" },
    [RTD_SIM_FAULT_RTR] = { "rtr", 0, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_EFF] = { "eff", 0, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_FLOOD] = { "flood", 20, VALUE_NOT_NEGATIVE, 0, NULL },
    [RTD_SIM_FAULT_DRIVE_ERROR] = { "drive-error", RTD_MIT_DRIVE_OVER_CURRENT, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_OVER_TEMP] = { "over-temp", 120, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_SILENT] = { "silent", 0, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_RESTART] = { "restart", 0, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_JUMP] = { "jump", 0.5, VALUE_ANY, 0, NULL },
    [RTD_SIM_FAULT_BUS_OFF] = { "bus-off", 0, VALUE_INDEX, RTD_CAN_MAX_BUSES, "a bus index" },
};

static uint64_t next_u64(rtd_sim_t *s)
{
    s->rng ^= s->rng >> 12;
    s->rng ^= s->rng << 25;
    s->rng ^= s->rng >> 27;
    return s->rng * 0x2545F4914F6CDD1Dull;
}
static double uniform01(rtd_sim_t *s) { return (double)(next_u64(s) >> 11) / 9007199254740992.0; }
static double gaussian(rtd_sim_t *s)
{
    const double u = uniform01(s) + 1e-300, v = uniform01(s);
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

void rtd_sim_init(rtd_sim_t *s, const rtd_model_t *model, const rtd_mit_joint_t *joints, const double *q0,
                  uint64_t seed)
{
    memset(s, 0, sizeof *s);
    s->model = model;
    s->n = model->n;
    memcpy(s->joints, joints, sizeof joints[0] * (size_t)s->n);
    rtd_sim_plant_init(&s->plant, model, q0);
    for (int i = 0; i < s->n; i++) {
        rtd_sim_drive_init(&s->drive[i], rtd_to_double(joints[i].range.t_max));
    }
    s->period = 1e-3;
    s->rng = seed ^ 0x9E3779B97F4A7C15ull;
    if (s->rng == 0) {
        s->rng = 1;
    }
}

int rtd_sim_add_fault(rtd_sim_t *s, const rtd_sim_fault_t *f)
{
    if (s->n_faults >= RTD_SIM_MAX_FAULTS || f->kind < 0 || f->kind >= RTD_SIM_FAULT__COUNT ||
        f->joint < -1 || f->joint >= s->n || !(f->t1 >= f->t0) || !(f->prob >= 0 && f->prob <= 1)) {
        return -1;
    }
    s->faults[s->n_faults++] = *f;
    return 0;
}

static int parse_double(const char *v, double *out)
{
    char *end;
    errno = 0;
    const double x = strtod(v, &end);
    if (end == v || *end != '\0' || errno != 0 || !isfinite(x)) {
        return -1;
    }
    *out = x;
    return 0;
}

/* The fault kind named word, or RTD_SIM_FAULT__COUNT when there is none. */
static rtd_sim_fault_kind_t fault_kind(const char *word)
{
    for (int k = 0; k < RTD_SIM_FAULT__COUNT; k++) {
        if (strcmp(word, fault_kinds[k].name) == 0) {
            return (rtd_sim_fault_kind_t)k;
        }
    }
    return RTD_SIM_FAULT__COUNT;
}

/* joint=J|all: the joint a fault targets, -1 for all of them. */
static int parse_fault_joint(const char *val, int n_joints, rtd_sim_fault_t *f, char *err, size_t errlen)
{
    if (strcmp(val, "all") == 0) {
        f->joint = -1;
        return 0;
    }
    double x;
    if (parse_double(val, &x) || x != floor(x) || x < 0 || x >= n_joints) {
        snprintf(err, errlen, "joint=%s: not 'all' or a joint index 0..%d", val, n_joints - 1);
        return -1;
    }
    f->joint = (int)x;
    return 0;
}

/* One key=value word of a fault description into f (word is cut at its '='). */
static int parse_fault_key(char *word, int n_joints, rtd_sim_fault_t *f, char *err, size_t errlen)
{
    char *eq = strchr(word, '=');
    if (!eq) {
        snprintf(err, errlen, "'%s': expected key=value (joint, from, to, p, value)", word);
        return -1;
    }
    *eq = '\0';
    const char *key = word, *val = eq + 1;
    if (strcmp(key, "joint") == 0) {
        return parse_fault_joint(val, n_joints, f, err, errlen);
    }
    /* The keys that take a number, and where each number goes. */
    static const char *const number_keys[] = { "from", "to", "p", "value" };
    double *const numbers[] = { &f->t0, &f->t1, &f->prob, &f->value };
    for (size_t k = 0; k < sizeof number_keys / sizeof number_keys[0]; k++) {
        if (strcmp(key, number_keys[k]) != 0) continue;
        if (parse_double(val, numbers[k])) {
            snprintf(err, errlen, "%s=%s: not a finite number", key, val);
            return -1;
        }
        return 0;
    }
    snprintf(err, errlen, "unknown key '%s' (joint, from, to, p, value)", key);
    return -1;
}

/* The kind's rule for its value (fault_kinds). */
static int check_fault_value(const rtd_sim_fault_t *f, char *err, size_t errlen)
{
    const double v = f->value;
    const value_rule_t rule = fault_kinds[f->kind].rule;
    const int below = fault_kinds[f->kind].below;
    if (rule == VALUE_INDEX && !(v >= 0 && v < below && v == floor(v))) {
        snprintf(err, errlen, "%s: value=%g must be %s 0..%d", fault_kinds[f->kind].name, v, fault_kinds[f->kind].what,
                 below - 1);
        return -1;
    }
    if (rule == VALUE_NOT_NEGATIVE && !(v >= 0)) {
        snprintf(err, errlen, "%s: value=%g must not be negative", fault_kinds[f->kind].name, v);
        return -1;
    }
    return 0;
}

/* A whole fault's checks: the window, the probability, then the kind's value. */
static int check_fault(const rtd_sim_fault_t *f, char *err, size_t errlen)
{
    if (!(f->t1 >= f->t0)) {
        snprintf(err, errlen, "to=%g is before from=%g", f->t1, f->t0);
        return -1;
    }
    if (!(f->prob >= 0 && f->prob <= 1)) {
        snprintf(err, errlen, "p=%g: a probability is between 0 and 1", f->prob);
        return -1;
    }
    return check_fault_value(f, err, errlen);
}

int rtd_sim_parse_fault(const char *text, int n_joints, rtd_sim_fault_t *f, char *err, size_t errlen)
{
    char buf[256];
    if (strlen(text) >= sizeof buf) {
        snprintf(err, errlen, "fault description longer than %zu characters", sizeof buf - 1);
        return -1;
    }
    strcpy(buf, text);
    memset(f, 0, sizeof *f);
    f->joint = -1;
    f->t1 = INFINITY;
    f->prob = 1;
    f->kind = RTD_SIM_FAULT__COUNT;
    char *save = NULL;
    char *word = strtok_r(buf, " \t", &save);
    if (!word) {
        snprintf(err, errlen, "empty fault description");
        return -1;
    }
    f->kind = fault_kind(word);
    if (f->kind == RTD_SIM_FAULT__COUNT) {
        char kinds[256] = "";
        for (int k = 0; k < RTD_SIM_FAULT__COUNT; k++) {
            snprintf(kinds + strlen(kinds), sizeof kinds - strlen(kinds), "%s%s", k ? " " : "", fault_kinds[k].name);
        }
        snprintf(err, errlen, "unknown fault '%s' (%s)", word, kinds);
        return -1;
    }
    f->value = fault_kinds[f->kind].value; /* the default of the kind's parameter */
    while ((word = strtok_r(NULL, " \t", &save)) != NULL) {
        if (parse_fault_key(word, n_joints, f, err, errlen)) {
            return -1;
        }
    }
    return check_fault(f, err, errlen);
}

int rtd_sim_load_script(rtd_sim_t *s, const char *path, char *err, size_t errlen)
{
    FILE *fp = fopen(path, "r");
    if (!fp) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    char line[512], msg[256];
    int lineno = 0;
    while (fgets(line, sizeof line, fp)) {
        lineno++;
        char *hash = strchr(line, '#');
        if (hash) *hash = '\0';
        line[strcspn(line, "\r\n")] = '\0';
        const char *p = line + strspn(line, " \t");
        if (*p == '\0') continue;
        rtd_sim_fault_t f;
        if (rtd_sim_parse_fault(p, s->n, &f, msg, sizeof msg) || rtd_sim_add_fault(s, &f)) {
            snprintf(err, errlen, "%s:%d: %s", path, lineno, msg[0] ? msg : "too many faults");
            fclose(fp);
            return -1;
        }
        msg[0] = '\0';
    }
    fclose(fp);
    return 0;
}

static const rtd_sim_fault_t *active(rtd_sim_t *s, rtd_sim_fault_kind_t kind, int joint, double t)
{
    for (int k = 0; k < s->n_faults; k++) {
        const rtd_sim_fault_t *f = &s->faults[k];
        if (f->kind == kind && (f->joint < 0 || f->joint == joint) && t >= f->t0 && t < f->t1) {
            return f;
        }
    }
    return NULL;
}

static void push(rtd_sim_t *s, const rtd_can_frame_t *f, double due);

/* An error frame as a CAN controller's driver reports bus-off (CAN_ERR_BUSOFF in the id,
 * CAN_ERR_DLC bytes): the host's sockets that subscribed to errors receive it. */
static void send_bus_off(rtd_sim_t *s, int bus, double t)
{
    rtd_can_frame_t fr;
    memset(&fr, 0, sizeof fr);
    fr.id = 0x40u; /* CAN_ERR_BUSOFF */
    fr.flags = RTD_CAN_FLAG_ERR;
    fr.bus = (uint8_t)bus;
    fr.len = 8;
    push(s, &fr, t);
    if (s->log) fprintf(s->log, "# %.6f bus-off error frame sent on bus %d\n", t, bus);
}

/* Faults that change a drive's state when their window opens. */
static void apply_state_faults(rtd_sim_t *s, double t)
{
    for (int k = 0; k < s->n_faults; k++) {
        rtd_sim_fault_t *f = &s->faults[k];
        if (f->started || t < f->t0) continue;
        f->started = 1;
        if (f->kind == RTD_SIM_FAULT_BUS_OFF) {
            send_bus_off(s, (int)f->value, t);
            continue;
        }
        for (int j = 0; j < s->n; j++) {
            if (f->joint >= 0 && f->joint != j) continue;
            if (f->kind == RTD_SIM_FAULT_RESTART) {
                const double t_max = s->drive[j].t_max;
                rtd_sim_drive_init(&s->drive[j], t_max);
            } else if (f->kind == RTD_SIM_FAULT_DRIVE_ERROR) {
                s->drive[j].error = (uint8_t)f->value;
            } else if (f->kind == RTD_SIM_FAULT_OVER_TEMP) {
                s->drive[j].temp_c = f->value;
            }
        }
    }
}

static int silent(rtd_sim_t *s, int j, double t)
{
    return active(s, RTD_SIM_FAULT_SILENT, j, t) || active(s, RTD_SIM_FAULT_RESTART, j, t);
}

static void push(rtd_sim_t *s, const rtd_can_frame_t *f, double due)
{
    if (s->n_out >= RTD_SIM_OUT_QUEUE) {
        s->queue_overflow++;
        return;
    }
    s->out[s->n_out].frame = *f;
    s->out[s->n_out].due = due;
    s->n_out++;
}

/* A line of the frame log for a fault applied to joint j's reply: the tests' ground truth of
 * what the simulator withheld or spoiled. */
static void log_fault(rtd_sim_t *s, int j, double t, const char *what)
{
    if (!s->log) return;
    const rtd_mit_joint_t *J = &s->joints[j];
    fprintf(s->log, "%.6f %u %03X 0 - fault %d %s\n", t, J->bus, (unsigned)J->reply_id, j, what);
}

/* The fault of this kind active for joint j at t, when its draw (one per reply) says it strikes
 * this reply; else NULL (and no draw when none is active). */
static const rtd_sim_fault_t *strikes(rtd_sim_t *s, rtd_sim_fault_kind_t kind, int j, double t)
{
    const rtd_sim_fault_t *f = active(s, kind, j, t);
    return f && uniform01(s) < f->prob ? f : NULL;
}

/* The position and velocity joint j's drive reports: the plant's, with sensor noise, and with
 * the jump fault's offset. */
static void measured(rtd_sim_t *s, int j, double t, double *q, double *qd)
{
    *q = s->plant.q[j];
    *qd = s->plant.qd[j];
    if (s->noise_q > 0) *q += s->noise_q * gaussian(s);
    if (s->noise_qd > 0) *qd += s->noise_qd * gaussian(s);
    const rtd_sim_fault_t *f = strikes(s, RTD_SIM_FAULT_JUMP, j, t);
    if (f) {
        *q += f->value;
        log_fault(s, j, t, "jump");
    }
}

/* The stale fault sends joint j's last reply again instead of fr; else fr becomes the last. */
static void stale_or_fresh(rtd_sim_t *s, int j, double t, rtd_can_frame_t *fr)
{
    if (s->has_last_reply[j] && strikes(s, RTD_SIM_FAULT_STALE, j, t)) {
        *fr = s->last_reply[j];
        log_fault(s, j, t, "stale");
    } else {
        s->last_reply[j] = *fr;
        s->has_last_reply[j] = 1;
    }
}

/* The faults that spoil the frame itself, in this order (each draws in turn). */
static void spoil(rtd_sim_t *s, int j, double t, rtd_can_frame_t *fr)
{
    const rtd_sim_fault_t *f;
    if (strikes(s, RTD_SIM_FAULT_CORRUPT, j, t)) {
        for (int b = 1; b < 6; b++) fr->data[b] = (uint8_t)next_u64(s);
        log_fault(s, j, t, "corrupt");
    }
    if ((f = strikes(s, RTD_SIM_FAULT_SHORT, j, t))) {
        fr->len = (uint8_t)f->value;
        log_fault(s, j, t, "short");
    }
    if (strikes(s, RTD_SIM_FAULT_RTR, j, t)) {
        fr->flags |= RTD_CAN_FLAG_RTR;
        fr->len = 0;
        log_fault(s, j, t, "rtr");
    }
    if (strikes(s, RTD_SIM_FAULT_EFF, j, t)) {
        fr->flags |= RTD_CAN_FLAG_EFF;
        log_fault(s, j, t, "eff");
    }
}

/* Joint j's reply at t, with the faults that strike it, queued (due later under the delay
 * fault); none when the drive is silent or the reply dropped. */
static void reply(rtd_sim_t *s, int j, double t)
{
    if (silent(s, j, t)) {
        log_fault(s, j, t, "silent");
        return;
    }
    if (strikes(s, RTD_SIM_FAULT_DROP, j, t)) {
        log_fault(s, j, t, "drop");
        return;
    }
    double q, qd;
    measured(s, j, t, &q, &qd);
    const rtd_sim_drive_t *d = &s->drive[j];
    const double temp = fmax(-128, fmin(127, round(d->temp_c)));
    rtd_can_frame_t fr;
    rtd_mit_pack_reply(&s->joints[j], rtd_from_double(q), rtd_from_double(qd), rtd_from_double(d->tau),
                       (int16_t)temp, d->error, &fr);
    stale_or_fresh(s, j, t, &fr);
    spoil(s, j, t, &fr);
    double due = t;
    const rtd_sim_fault_t *f = strikes(s, RTD_SIM_FAULT_DELAY, j, t);
    if (f) {
        due += f->value;
        log_fault(s, j, t, "delay");
    }
    push(s, &fr, due);
}

static void flood(rtd_sim_t *s, double t)
{
    const rtd_sim_fault_t *f = active(s, RTD_SIM_FAULT_FLOOD, -1, t);
    if (!f) return;
    if (s->log) fprintf(s->log, "%.6f %u 000 0 - fault -1 flood %d frames on unknown ids\n", t, s->joints[0].bus, (int)f->value);
    for (int k = 0; k < (int)f->value; k++) {
        rtd_can_frame_t fr;
        memset(&fr, 0, sizeof fr);
        fr.id = 0x700u + (uint32_t)(next_u64(s) % 0x80u); /* ids no drive or host of ours uses */
        fr.bus = s->joints[k % s->n].bus;
        fr.len = 8;
        for (int b = 0; b < 8; b++) fr.data[b] = (uint8_t)next_u64(s);
        push(s, &fr, t);
    }
}

/* Integrate from the plant's time to t, the drive law evaluated at every substep. */
void rtd_sim_advance(rtd_sim_t *s, double t)
{
    double dt = t - s->plant.t;
    if (!(dt > 0)) return;
    const double t_end = t;
    const int steps = (int)ceil(dt / s->plant.substep - 1e-9);
    const double h = dt / steps;
    for (int k = 0; k < steps; k++) {
        double tau[RTD_MAX_JOINTS];
        for (int j = 0; j < s->n; j++) {
            tau[j] = rtd_sim_drive_update(&s->drive[j], s->plant.t, h, s->plant.q[j], s->plant.qd[j]);
        }
        /* engage where the drive is off; release with its first command in motor mode, as a
         * servo drive opens its holding brake only once its current is there (entering motor
         * mode alone leaves the drive limp until that command comes) */
        for (int j = 0; s->brakes && j < s->n; j++) {
            const int hold = !s->drive[j].motor_on || !s->drive[j].commanded;
            if (hold && !s->braked[j]) s->brake_q[j] = s->plant.q[j];
            s->braked[j] = hold;
        }
        rtd_sim_plant_step(&s->plant, h, tau);
        for (int j = 0; s->brakes && j < s->n; j++) {
            if (s->braked[j]) {
                s->plant.q[j] = s->brake_q[j];
                s->plant.qd[j] = 0;
            }
        }
    }
    s->plant.t = t_end;
}

static void log_frame(rtd_sim_t *s, const rtd_can_frame_t *f, double t, int j, const rtd_mit_cmd_t *cmd,
                      int special)
{
    if (!s->log) return;
    fprintf(s->log, "%.6f %u %03X %u ", t, f->bus, (unsigned)f->id, f->len);
    for (unsigned b = 0; b < f->len && b < 8; b++) fprintf(s->log, "%02X", f->data[b]);
    if (f->len == 0) fputc('-', s->log);
    if (j >= 0) {
        fprintf(s->log, " cmd %d %.9g %.9g %.9g %.9g %.9g\n", j, rtd_to_double(cmd->q), rtd_to_double(cmd->qd),
                rtd_to_double(cmd->kp), rtd_to_double(cmd->kd), rtd_to_double(cmd->tau));
    } else if (j == RTD_MIT_REJECT_SPECIAL) {
        fprintf(s->log, " special %s\n", special == RTD_MIT_ENTER_MOTOR_MODE ? "enter"
                                       : special == RTD_MIT_EXIT_MOTOR_MODE ? "exit" : "zero");
    } else {
        fprintf(s->log, " reject %d\n", j);
    }
}

/* The end of a command round: physics up to t_end, then every drive of the round answers with
 * the new state (faults judged at t, the round's start). */
static void close_round(rtd_sim_t *s, double t, double t_end)
{
    const uint32_t mask = s->round_mask;
    s->round_mask = 0;
    s->rounds++;
    rtd_sim_advance(s, t_end);
    rtd_sim_trace(s);
    for (int k = 0; k < s->n; k++) {
        if (mask & (1u << k)) reply(s, k, t);
    }
    flood(s, t);
}

/* The joint whose drive listens on frame f's id and bus, or -1. */
static int joint_of(const rtd_sim_t *s, const rtd_can_frame_t *f)
{
    int j = -1;
    for (int k = 0; k < s->n; k++) {
        if (s->joints[k].can_id == f->id && s->joints[k].bus == f->bus) j = k;
    }
    return j;
}

/* A special frame (enter or leave motor mode) for frame f's joint; the joint, or -1 when the id
 * is no drive's. */
static int apply_special(rtd_sim_t *s, const rtd_can_frame_t *f, double t, rtd_mit_special_t special)
{
    const int j = joint_of(s, f);
    if (j < 0) return -1;
    if (!s->lockstep) rtd_sim_advance(s, t);
    if (!silent(s, j, t)) {
        if (special == RTD_MIT_ENTER_MOTOR_MODE) rtd_sim_drive_enter(&s->drive[j], s->plant.t);
        else if (special == RTD_MIT_EXIT_MOTOR_MODE) rtd_sim_drive_exit(&s->drive[j]);
    }
    return j;
}

/* Frame f decoded (and logged) and applied to its drive, a command or a special frame; the
 * joint, or -1 for a frame that is not ours or malformed: a real drive ignores it. */
static int apply_frame(rtd_sim_t *s, const rtd_can_frame_t *f, double t)
{
    rtd_mit_cmd_t cmd;
    rtd_mit_special_t special = RTD_MIT_SET_ZERO;
    const int j = rtd_mit_decode_cmd(s->joints, s->n, f, &cmd, NULL, &special, &s->diag);
    log_frame(s, f, t, j, &cmd, (int)special);
    if (j == RTD_MIT_REJECT_SPECIAL) return apply_special(s, f, t, special); /* which joint: the frame's id */
    if (j < 0) return -1;
    if (!s->lockstep) rtd_sim_advance(s, t);
    if (!silent(s, j, t)) {
        rtd_sim_drive_command(&s->drive[j], s->lockstep ? s->plant.t : t, rtd_to_double(cmd.q), rtd_to_double(cmd.qd),
                              rtd_to_double(cmd.kp), rtd_to_double(cmd.kd), rtd_to_double(cmd.tau));
    }
    return j;
}

void rtd_sim_on_frame(rtd_sim_t *s, const rtd_can_frame_t *f, double t)
{
    s->frames_in++;
    apply_state_faults(s, t);
    const int j = apply_frame(s, f, t);
    if (j < 0) return;
    if (!s->lockstep) {
        reply(s, j, t);
        return;
    }
    if (s->clocked) { /* the clock ends the round (rtd_sim_end_round) */
        s->round_mask |= 1u << j;
        return;
    }
    /* A second frame for a joint before the round is complete: the controller has moved on to
     * its next period (some frames of the last one were lost or late), so that round ends now
     * and this frame opens the next. */
    if (s->round_mask & (1u << j)) close_round(s, t, s->plant.t + s->period);
    s->round_mask |= 1u << j;
    if (s->round_mask == (1u << s->n) - 1u) close_round(s, t, s->plant.t + s->period);
}

void rtd_sim_end_round(rtd_sim_t *s, const double t_end)
{
    const double t = s->plant.t;
    apply_state_faults(s, t);
    close_round(s, t, t_end);
}

int rtd_sim_take(rtd_sim_t *s, double t, rtd_can_frame_t *out, int max)
{
    int taken = 0, kept = 0;
    for (int k = 0; k < s->n_out; k++) {
        if (s->out[k].due <= t && taken < max) {
            out[taken++] = s->out[k].frame;
        } else {
            s->out[kept++] = s->out[k];
        }
    }
    s->n_out = kept;
    s->frames_out += (uint64_t)taken;
    return taken;
}

int rtd_sim_open_log(rtd_sim_t *s, const char *path)
{
    s->log = fopen(path, "w");
    if (!s->log) return -1;
    fprintf(s->log, "# time_s bus id len data kind joint q qd kp kd tau (cmd) | special | reject reason | fault joint what (a reply withheld or spoiled)\n");
    return 0;
}

void rtd_sim_close_log(rtd_sim_t *s)
{
    if (s->log) fclose(s->log);
    s->log = NULL;
    if (s->trace) fclose(s->trace);
    s->trace = NULL;
}

int rtd_sim_open_trace(rtd_sim_t *s, const char *path)
{
    s->trace = fopen(path, "w");
    if (!s->trace) return -1;
    fprintf(s->trace, "# time_s, then q (rad) x n, qd (rad/s) x n, applied tau (N m) x n, motor-on mask\n");
    return 0;
}

void rtd_sim_trace(rtd_sim_t *s)
{
    if (!s->trace) return;
    fprintf(s->trace, "%.6f", s->plant.t);
    for (int j = 0; j < s->n; j++) fprintf(s->trace, " %.9g", s->plant.q[j]);
    for (int j = 0; j < s->n; j++) fprintf(s->trace, " %.9g", s->plant.qd[j]);
    unsigned mask = 0;
    for (int j = 0; j < s->n; j++) {
        fprintf(s->trace, " %.6g", s->drive[j].tau);
        if (s->drive[j].motor_on) mask |= 1u << j;
    }
    fprintf(s->trace, " %u\n", mask);
}
