/*
 * Closed-loop tests over vcan: rtd-ctl drives rtd-sim's UR5 through real SocketCAN buses, two
 * of them, exactly as it would drive hardware. Every verdict comes from the simulator's frame
 * log (what reached the bus) and its state trace (what the arm did); the controller's recording
 * gives only the reference q_des. Both programs keep one virtual clock (rtd/linux/lockstep.h): fault
 * and event times are simulated time, "within k periods" means k of the controller's periods,
 * and no wall-clock delay decides anything, so every verdict is the same on an idle and on a
 * loaded machine (test_hil_runs_are_the_same_under_load proves it).
 *
 * One scenario runs configs/panda-two-buses.conf as shipped: a 7-joint Panda read from its URDF
 * at start-up by both programs, started at the configuration's home pose.
 *
 * Run by tools/vcan-run (a network namespace where the kernel has vcan, else a QEMU guest).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "hil.h"
#include "rtd_test.h"

#define N 6
/* The loop's rate. Both programs run in lockstep (rtd-sim --lockstep, rtd-ctl --lockstep): a
 * guest without acceleration wakes a sleeping thread 0.2-80 ms late, far too late for a
 * real-time 1 kHz loop, and lockstep makes every run deterministic. The controller's own
 * real-time loop runs in make demo where the kernel has vcan, and in make soak over LCM. */
#define RATE_HZ 1000
#define T (1.0 / RATE_HZ)
#define STR2(x) #x
#define STR(x) STR2(x)

/* UR5 on two buses; the law and the trajectory are appended per test. The gravity law's
 * damping runs on the drives (N m s/rad, within the drives' 0..5 kd range). */
/* tau_step 1 N m per period at 1 kHz: 1000 N m/s, libfranka's rate limit. */
static const char UR5_BASE[] =
    "model = ur5\n"
    "rate_hz = " STR(RATE_HZ) "\n"
    "stop_ms = 100\n"
    "[supervisor]\n"
    "ramp_s = 0.2\n"
    "[joint shoulder_pan_joint]\ntau_step = 1\nbus = vcan0\ncan_id = 1\ndrive = AK80_64\ntau_max = 140\nstop_kd = 5\n%s"
    "[joint shoulder_lift_joint]\ntau_step = 1\nbus = vcan0\ncan_id = 2\ndrive = AK80_64\ntau_max = 140\nstop_kd = 5\n%s"
    "[joint elbow_joint]\ntau_step = 1\nbus = vcan0\ncan_id = 3\ndrive = AK80_64\nsign = -1\ntau_max = 140\nstop_kd = 5\n%s"
    "[joint wrist_1_joint]\ntau_step = 1\nbus = vcan1\ncan_id = 4\ndrive = AK10_9\nstop_kd = 2\n%s"
    "[joint wrist_2_joint]\ntau_step = 1\nbus = vcan1\ncan_id = 5\ndrive = AK10_9\nstop_kd = 2\n%s"
    "[joint wrist_3_joint]\ntau_step = 1\nbus = vcan1\ncan_id = 6\ndrive = AK10_9\nstop_kd = 1\n%s";

static const char *const HOME_ARGS[] = { "--q0", "0,-1.57,1.57,-1.57,-1.57,0", "--brakes", NULL };
/* the controlled stop's drive damping, distinct from the gravity law's so that the frame log
 * tells the two apart */
static const double STOP_KD[N] = { 5, 5, 5, 2, 2, 1 };
static const double GRAV_KD[N] = { 4, 4, 4, 1, 1, 0.5 };
/* one LSB of each drive's 12-bit torque field: AK80-64 +-144 N m, AK10-9 +-65 N m */
static const double TAU_LSB[N] = { 288.0 / 4095, 288.0 / 4095, 288.0 / 4095, 130.0 / 4095, 130.0 / 4095, 130.0 / 4095 };
static const char *const GRAVITY_KD[N] = { "kd = 4\n", "kd = 4\n", "kd = 4\n", "kd = 1\n", "kd = 1\n", "kd = 0.5\n" };
#define CT_GAIN "kp = 900\nkd = 60\n" /* 1/s^2, 1/s: a 30 rad/s loop */
static const char *const CT_GAINS[N] = { CT_GAIN, CT_GAIN, CT_GAIN, CT_GAIN, CT_GAIN, CT_GAIN };

static char cfg_buf[4096];
static const char *config(const char *top, const char *const gains[N], const char *traj)
{
    char body[3000];
    snprintf(body, sizeof body, UR5_BASE, gains[0], gains[1], gains[2], gains[3], gains[4], gains[5]);
    snprintf(cfg_buf, sizeof cfg_buf, "%s%s%s", top, body, traj ? traj : "");
    return cfg_buf;
}

/* Time the controller first sent running torque on every joint (all joints in motor mode). */
static double running_since(const hil_run_t *r)
{
    for (int k = 0; k < r->n_states; k++) {
        if (r->states[k].motor_on == (1u << N) - 1u) return r->states[k].t;
    }
    return INFINITY;
}

/* The first time at or after t0 that a stop command (the stop's drive-side damping) or an exit
 * reached any drive; INFINITY if none. */
static double first_stop(const hil_run_t *r, double t0, int want_exit)
{
    for (int k = 0; k < r->n_frames; k++) {
        const hil_frame_t *f = &r->frames[k];
        if (f->t < t0 - 1e-9) continue;
        if (want_exit ? f->kind == 'x' : (f->kind == 'c' && fabs(f->kd - STOP_KD[f->joint]) < 0.01)) return f->t;
    }
    return INFINITY;
}

/* The first exit-motor-mode frame after t0 (the run's own shutdown ends with them). */
static double first_exit_after(const hil_run_t *r, double t0)
{
    for (int k = 0; k < r->n_frames; k++) {
        if (r->frames[k].t >= t0 && r->frames[k].kind == 'x') return r->frames[k].t;
    }
    return INFINITY;
}

/* Run the scenario and check that it ran as intended before any verdict on what it did: both
 * programs ended as expected (the simulator cleanly, rtd-ctl with expect_ctl: 0 nothing latched,
 * 1 a fault latched, -9 killed), every joint was powered and running (the trace), and the
 * controller's recording has periods in RUN (when it lived to write it). */
static void run_or_fail(const hil_spec_t *s, hil_run_t *r, int expect_ctl)
{
    if (hil_run(s, N, r)) fail_msg("scenario %s did not run", s->name);
    printf("%s: %d frames logged, %d trace lines, %d recorded periods, rtd-ctl exit %d, rtd-sim exit %d\n", s->name,
           r->n_frames, r->n_states, r->n_rec, r->ctl_status, r->sim_status);
    assert_true(r->n_frames > 100);
    assert_int_equal(r->sim_status, 0);
    assert_int_equal(r->ctl_status, expect_ctl);
    assert_true(running_since(r) < INFINITY);
    if (expect_ctl >= 0) {
        int in_run = 0;
        for (int k = 0; k < r->n_rec; k++) in_run += r->rec[k].state == 1;
        assert_true(in_run > 0);
        assert_non_null(strstr(r->ctl_text, "clock: LOCKSTEP"));
        assert_null(strstr(r->ctl_text, "LOCKSTEP ENDED EARLY"));
    }
}

/* The first fault the controller latched, by name (its report). */
static void assert_first_fault(const hil_run_t *r, const char *name)
{
    char want[64];
    snprintf(want, sizeof want, "(first: %s)", name);
    if (!strstr(r->ctl_text, want)) {
        const char *f = strstr(r->ctl_text, "(first: ");
        fail_msg("expected the first latched fault %s, the report says %.40s", name, f ? f : "nothing");
    }
}

/* How many fault lines of this kind the frame log has (what the simulator really did). */
static int faults_applied(const hil_run_t *r, const char *kind)
{
    int k = 0;
    for (int i = 0; i < r->n_frames; i++) k += r->frames[i].kind == 'f' && !strcmp(r->frames[i].fault, kind);
    return k;
}

/* Largest |q - q(t_from)| per joint over [t_from, t_to] of the trace; fails if any joint was
 * out of motor mode in between. */
static void drift(const hil_run_t *r, double t_from, double t_to, double *d)
{
    double q0[N];
    int have = 0;
    for (int j = 0; j < N; j++) d[j] = 0;
    for (int k = 0; k < r->n_states; k++) {
        const hil_state_t *st = &r->states[k];
        if (st->t < t_from || st->t > t_to) continue;
        if (!have) {
            memcpy(q0, st->q, sizeof q0);
            have = 1;
        }
        for (int j = 0; j < N; j++) d[j] = fmax(d[j], fabs(st->q[j] - q0[j]));
        assert_int_equal(st->motor_on, (1u << N) - 1u); /* powered the whole time */
        have++;
    }
    /* one trace line a period over the whole window: the run did last that long */
    assert_true(have >= (int)((t_to - t_from) * RATE_HZ) - 1);
}

/* The k-th frame to the first drive (vcan0, id 1) is the controller's k-th period: it sends
 * each drive one frame a period in every state. Returns that frame's index, or -1. */
static int period_frame(const hil_run_t *r, int k)
{
    for (int i = 0; i < r->n_frames; i++) {
        const hil_frame_t *f = &r->frames[i];
        if (f->bus == 0 && f->id == 1 && f->kind != 'f' && --k == 0) return i;
    }
    return -1;
}

/* The first period (as above) whose frame to the first drive is the controlled stop's. */
static int first_stop_period(const hil_run_t *r)
{
    int k = 0;
    for (int i = 0; i < r->n_frames; i++) {
        const hil_frame_t *f = &r->frames[i];
        if (f->bus != 0 || f->id != 1 || f->kind == 'f') continue;
        k++;
        if (f->kind == 'c' && fabs(f->kd - STOP_KD[0]) < 0.01) return k;
    }
    return -1;
}

static unsigned latched_faults(const hil_run_t *r)
{
    const char *lat = strstr(r->ctl_text, "faults latched 0x");
    unsigned faults = 0;
    assert_non_null(lat);
    assert_int_equal(sscanf(lat, "faults latched 0x%x", &faults), 1);
    return faults;
}

/* The index of the last frame the simulator received on bus b (fault lines aside), or -1. */
static int last_frame_on(const hil_run_t *r, int b)
{
    int last = -1;
    for (int k = 0; k < r->n_frames; k++) {
        if (r->frames[k].bus == b && r->frames[k].kind != 'f') last = k;
    }
    return last;
}

/* After frame k0, the controller's periods counted by its frames to the first drive (vcan0,
 * id 1), in the log's order (with one bus cut off the simulator's rounds, and its clock, lag a
 * frame): the period of the first stop frame and of the first exit frame (-1 where none), and
 * the exit frame's index. */
static void periods_after(const hil_run_t *r, int k0, int *p_stop, int *p_exit, int *k_exit)
{
    int periods = 0;
    *p_stop = *p_exit = *k_exit = -1;
    for (int k = k0 + 1; k < r->n_frames && *p_exit < 0; k++) {
        const hil_frame_t *f = &r->frames[k];
        if (f->bus != 0) continue;
        if (f->id == 1 && f->kind != 'f') periods++;
        if (*p_stop < 0 && f->kind == 'c' && fabs(f->kd - STOP_KD[f->joint]) < 0.01) *p_stop = periods;
        if (f->kind == 'x') {
            *p_exit = periods;
            *k_exit = k;
        }
    }
}

/* Gravity compensation with the drives' damping holds UR5 still: drift under 1 mrad over 5 s.
 * On the frictionless model nothing but the damping resists a constant torque error, and the
 * wire format makes one: every field truncates, so each command's torque falls short by up to
 * one LSB (zero itself is not a code) and each reply reads half an LSB low. Left so, a joint
 * creeps at up to LSB / kd (wrist 3: 0.032 N m / 0.5 N m s/rad = 63 mrad/s). rtd-ctl's debias
 * (on by default) carries each command's truncation into the next frame and reads replies at
 * the centres of their codes; the test runs both ways and shows the creep it removes. */
static void test_hil_gravity_compensation_holds_ur5(void **state)
{
    (void)state;
    hil_spec_t s = { .name = "gravity-hold", .config = config("controller = gravity\n", GRAVITY_KD, NULL),
                     .sim_args = HOME_ARGS, .duration_s = 6.0 };
    hil_run_t r;
    run_or_fail(&s, &r, 0);
    const double t_run = running_since(&r);
    assert_true(t_run < 1.0);
    assert_true(first_stop(&r, 0, 0) > t_run + 5.5); /* held by the controller, not stopped */
    double d[N];
    drift(&r, t_run + 0.5, t_run + 5.5, d);
    printf("gravity-hold: drift over 5 s (mrad):");
    for (int j = 0; j < N; j++) printf(" %.3f", 1e3 * d[j]);
    printf("\n");
    for (int j = 0; j < N; j++) assert_true(d[j] < 1e-3);
    hil_free(&r);

    /* the same without debias: the truncation's creep, far above the target */
    hil_spec_t s2 = s;
    s2.name = "gravity-hold-no-debias";
    s2.config = config("controller = gravity\ndebias = no\n", GRAVITY_KD, NULL);
    run_or_fail(&s2, &r, 0);
    drift(&r, running_since(&r) + 0.5, running_since(&r) + 5.5, d);
    double worst = 0;
    printf("gravity-hold without debias: drift over 5 s (mrad):");
    for (int j = 0; j < N; j++) {
        printf(" %.2f (bound %.0f)", 1e3 * d[j], 1e3 * 5.0 * TAU_LSB[j] / GRAV_KD[j]);
        assert_true(d[j] <= 2 * 5.0 * TAU_LSB[j] / GRAV_KD[j]); /* the torque field's creep, and the replies' */
        worst = fmax(worst, d[j]);
    }
    printf("\n");
    assert_true(worst > 5e-3);
    hil_free(&r);
}

/* Joint PD plus gravity holds the arm still: the same torque error now meets a position gain,
 * and leaves an offset of LSB / kp (0.7 mrad at kp = 100 N m/rad on AK80-64). */
static void test_hil_pd_and_gravity_hold_ur5_within_1_mrad(void **state)
{
    (void)state;
    static const char *const PD[N] = { "kp = 600\nkd = 20\n", "kp = 600\nkd = 20\n", "kp = 600\nkd = 20\n",
                                       "kp = 200\nkd = 3\n", "kp = 200\nkd = 3\n", "kp = 200\nkd = 1\n" };
    hil_spec_t s = { .name = "pd-hold", .config = config("controller = pd\n", PD, NULL), .sim_args = HOME_ARGS,
                     .duration_s = 6.5 };
    hil_run_t r;
    run_or_fail(&s, &r, 0);
    const double t_run = running_since(&r);
    assert_true(t_run < 1.0);
    double d[N], worst = 0;
    drift(&r, t_run + 1.0, t_run + 6.0, d); /* once settled */
    for (int j = 0; j < N; j++) worst = fmax(worst, d[j]);
    printf("pd-hold: largest drift over 5 s: %.3f mrad\n", 1e3 * worst);
    assert_true(worst < 1e-3);
    hil_free(&r);
}

#define CT_TRAJ "[trajectory]\nwaypoint = 0.4 -1.2 1.2 -1.3 -1.2 0.4\nwaypoint = 0.0 -1.57 1.57 -1.57 -1.57 0.0\n"

/* Tracking error in RUN from the trajectory's start, over every joint (the controller's
 * recording: q as accepted, q_des); returns the RMS, *worst and *travel in rad. Travel is
 * measured from q_des where RUN begins (the arm at rest at home), so a trajectory that never
 * ran has none; the controller must have accepted exactly one trajectory. */
static double tracking(const hil_run_t *r, double *worst, double *travel)
{
    double sum = 0;
    int count = 0, moving = 0, k_run = -1;
    *worst = *travel = 0;
    assert_non_null(strstr(r->ctl_text, "trajectories accepted 1, rejected 0"));
    for (int k = 0; k < r->n_rec; k++) {
        const hil_rec_t *p = &r->rec[k];
        if (p->state != 1) continue; /* RUN */
        if (k_run < 0) k_run = k;
        const hil_rec_t *home = &r->rec[k_run];
        /* from the trajectory's start (after the ramp-in, the arm at rest at its start) */
        for (int j = 0; j < N && !moving; j++) moving = fabs(p->q_des[j] - home->q_des[j]) > 1e-9;
        if (!moving) continue;
        for (int j = 0; j < N; j++) {
            const double e = p->q[j] - p->q_des[j];
            sum += e * e;
            *worst = fmax(*worst, fabs(e));
            *travel = fmax(*travel, fabs(p->q_des[j] - home->q_des[j]));
        }
        count += N;
    }
    assert_true(k_run >= 0);
    assert_true(count > 0);
    return sqrt(sum / count);
}

static void test_hil_computed_torque_tracks_a_quintic(void **state)
{
    (void)state;
    hil_spec_t s = { .name = "ct-track", .config = config("controller = computed_torque\n", CT_GAINS, CT_TRAJ),
                     .sim_args = HOME_ARGS, .duration_s = 6 };
    hil_run_t r;
    run_or_fail(&s, &r, 0);
    assert_true(r.n_rec > 400);
    double worst, travel;
    const double rms = tracking(&r, &worst, &travel);
    printf("ct-track: travel %.3f rad, RMS error %.3f mrad, largest %.3f mrad\n", travel, 1e3 * rms, 1e3 * worst);
    assert_true(travel > 0.3);
    assert_true(rms < 1e-3);
    assert_true(worst < 5e-3);
    hil_free(&r);
}

/* A fault window opens at t0 (simulated time); the fault must have been applied (the frame
 * log's fault lines of kind `applied`), and the arm must stop within `within` periods, by a
 * controlled stop (or a disable), not before t0, for the reason `first` (the first fault the
 * controller latched). */
static void fault_row_cfg(const char *name, const char *fault, double t0, int within, int want_exit, const char *cfg,
                          const char *applied, const char *first)
{
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--fault", fault, NULL };
    hil_spec_t s = { .name = name, .config = cfg, .sim_args = args, .duration_s = t0 + within * T + 0.1 };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, first);
    if (applied) assert_true(faults_applied(&r, applied) > 0);
    const double t_run = running_since(&r);
    assert_true(t_run < t0);
    assert_true(first_stop(&r, 0, 0) >= t0 - 1e-9);    /* nothing stopped before the fault */
    const double t_stop = first_stop(&r, t0, want_exit);
    printf("%s: fault at %.3f s, %s after %.0f periods\n", name, t0, want_exit ? "disable" : "stop",
           (t_stop - t0) / T);
    assert_true(t_stop <= t0 + within * T + 1e-9);
    hil_free(&r);
}

static void fault_row(const char *name, const char *fault, double t0, int within, int want_exit, const char *applied,
                      const char *first)
{
    fault_row_cfg(name, fault, t0, within, want_exit, config("controller = gravity\n", GRAVITY_KD, NULL), applied, first);
}

static void test_hil_row1_two_missing_periods_are_held(void **state)
{
    (void)state;
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--fault", "drop from=0.5 to=0.502", NULL };
    hil_spec_t s = { .name = "row1", .config = config("controller = gravity\n", GRAVITY_KD, NULL), .sim_args = args,
                     .duration_s = 1 };
    hil_run_t r;
    run_or_fail(&s, &r, 0);                      /* no fault latched */
    assert_int_equal(faults_applied(&r, "drop"), 2 * N); /* two periods with every reply lost */
    assert_true(first_exit_after(&r, 0.3) > 0.95); /* no disable before the run's own end */
    hil_free(&r);
}
static void test_hil_row2_three_missing_stop(void **state)
{
    (void)state;
    fault_row("row2", "drop from=0.5 to=0.52", 0.5, 4, 0, "drop", "missing");
}
static void test_hil_row3_twenty_missing_disable(void **state)
{
    (void)state;
    fault_row("row3", "drop from=0.5 to=0.55", 0.5, 21, 1, "drop", "missing");
}
static void test_hil_row4_one_silent_joint_stops_the_arm(void **state)
{
    (void)state;
    fault_row("row4", "silent joint=4 from=0.5 to=0.52", 0.5, 4, 0, "silent", "missing");
}
/* Row 5: each reply lost with probability 5 % (the simulator's seeded generator; its frame log
 * names every reply it dropped). With six joints about a quarter of the periods miss a reply,
 * so runs of one and two incomplete periods are common and must be held, and a run of three
 * comes within a second or so: the stop must be on the bus in the period after the third miss
 * of the first such run, and not before. The report's success rate over the last 100 periods
 * must match the drops the log shows. */
static void test_hil_row5_random_loss_stops_only_on_three_in_a_row(void **state)
{
    (void)state;
    const double t0 = 0.8;
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--seed", "5", "--fault", "drop p=0.05 from=0.8",
                           NULL };
    hil_spec_t s = { .name = "row5", .config = config("controller = gravity\n", GRAVITY_KD, NULL), .sim_args = args,
                     .duration_s = 2.5 };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, "missing");
    assert_true(running_since(&r) < t0);
    /* rounds: the distinct times of command frames; a round is incomplete if a reply of it
     * was dropped (faults are logged at the round's time) */
    enum { MAXR = 4000 };
    static double rt[MAXR];
    static int bad[MAXR];
    int nr = 0;
    for (int k = 0; k < r.n_frames; k++) {
        const hil_frame_t *f = &r.frames[k];
        if (f->kind == 'f') {
            assert_string_equal(f->fault, "drop");
            for (int i = nr - 1; i >= 0 && i >= nr - 2; i--) {
                if (fabs(rt[i] - f->t) < 1e-7) bad[i] = 1;
            }
            continue;
        }
        if (f->kind != 'c' && f->kind != 'x' && f->kind != 'e') continue;
        if (nr > 0 && fabs(rt[nr - 1] - f->t) < 1e-7) continue;
        assert_true(nr < MAXR);
        rt[nr] = f->t;
        bad[nr] = 0;
        nr++;
    }
    int run = 0, held1 = 0, held2 = 0, i3 = -1, n_bad = 0;
    for (int i = 0; i < nr; i++) {
        n_bad += bad[i];
        if (bad[i]) {
            run++;
        } else {
            if (i3 < 0 && run == 1) held1++;
            if (i3 < 0 && run == 2) held2++;
            run = 0;
        }
        if (run == 3 && i3 < 0) i3 = i;
    }
    assert_true(i3 > 0);
    const double t3 = rt[i3], t_stop = first_stop(&r, 0, 0);
    printf("row5: %d rounds, %d incomplete (%.1f %%); before the first three in a row (round at %.3f s) %d single "
           "and %d double misses were held; stop on the bus at %.3f s\n",
           nr, n_bad, 100.0 * n_bad / nr, t3, held1, held2, t_stop);
    assert_true(held1 > 0 && held2 > 0);
    assert_true(t_stop > t3 + 1e-9);         /* never before the third miss */
    assert_true(t_stop <= t3 + T + 1e-9);     /* in the next period */
    /* the reported success rate: the rounds judged in the last 100 periods (the last round is
     * the shutdown's exit frames, whose replies nobody judges) */
    const char *g = strstr(r.ctl_text, "good in the last ");
    assert_non_null(g);
    unsigned win = 0, good = 0;
    assert_int_equal(sscanf(g, "good in the last %u periods: %u", &win, &good), 2);
    assert_int_equal(win, 100);
    int truth = 0;
    assert_true(nr > 101);
    for (int i = nr - 1 - 100; i < nr - 1; i++) truth += !bad[i];
    printf("row5: reported good %u of the last 100 periods; the frame log's drops give %d\n", good, truth);
    assert_true(abs((int)good - truth) <= 2); /* the window's edges: which round pairs with which period */
    hil_free(&r);
}

static void test_hil_row6_stale_replies_are_missing(void **state)
{
    (void)state;
    /* a joint at rest that repeats its reply looks like a joint at rest: staleness shows only
     * while it moves, so the arm follows a trajectory here (the shoulder lifts 0.6 rad) */
    fault_row_cfg("row6", "stale joint=0 from=0.7", 0.7, 5, 0,
                  config("controller = computed_torque\n", CT_GAINS,
                         "[trajectory]\nwaypoint = 1.5 -1.57 1.57 -1.57 -1.57 0.0\n"),
                  "stale", "missing");
}
static void test_hil_row7_malformed_frames_are_missing(void **state)
{
    (void)state;
    fault_row("row7", "short joint=2 from=0.5 to=0.52", 0.5, 4, 0, "short", "missing");
}
static void test_hil_row8_implausible_jumps_stop(void **state)
{
    (void)state;
    fault_row("row8", "jump joint=3 value=0.5 from=0.5", 0.5, 4, 0, "jump", "missing");
}
static void test_hil_row16_drive_fault_stops(void **state)
{
    (void)state;
    fault_row("row16", "drive-error joint=0 value=2 from=0.5", 0.5, 2, 0, NULL, "drive");
}

/* Rows 12 and 13 from the frame log: a shoulder limited to 10 N m (it needs about 15 to hold
 * the arm, so it sinks, and the velocity limit stops it later), and every joint's running
 * torque moving away from zero by at most tau_step (1 N m) per period. One LSB of slack each: the values are
 * as the drives decoded them. */
static void test_hil_rows12_13_15_torque_clamped_rate_limited_overspeed_stops(void **state)
{
    (void)state;
    char cfg[4096];
    snprintf(cfg, sizeof cfg, "%s", config("controller = computed_torque\n", CT_GAINS,
                                           "[trajectory]\nwaypoint = 0.8 -1.57 1.57 -1.2 -1.57 0.5\n"));
    /* the shoulder's own limit, 10 N m, replaces its 140 */
    char *sh = strstr(cfg, "[joint shoulder_lift_joint]");
    assert_non_null(sh);
    char *lim = strstr(sh, "tau_max = 140");
    assert_non_null(lim);
    memcpy(lim, "tau_max = 10 ", 13);
    hil_spec_t s = { .name = "row12-13", .config = cfg, .sim_args = HOME_ARGS, .duration_s = 2.0 };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, "velocity");
    assert_non_null(strstr(r.ctl_text, "trajectories accepted 1"));
    double last[N], worst_step = 0, worst_shoulder = 0;
    int have[N] = { 0 }, cmds = 0;
    for (int k = 0; k < r.n_frames; k++) {
        const hil_frame_t *f = &r.frames[k];
        /* running torque only: computed torque sends kp = kd = 0; a controlled stop hands the
         * damping to the drive (kd > 0) and bounds t_ff plus that damping's torque instead */
        if (f->kind != 'c' || f->kp > 0.01 || f->kd > 0.01) {
            if (f->kind != 'c' || f->joint >= 0) memset(have, 0, sizeof have);
            continue;
        }
        const int j = f->joint;
        /* a safety bound (position or velocity limit, row 14, 15) may pull a torque towards
         * zero faster than the rate limit; any other step is bounded. On the wire each frame
         * lies within one LSB of the law's torque either way (debias carries the truncation
         * into the next frame), so two frames differ by the step plus up to two LSB. */
        if (have[j] && !(fabs(f->tau) < fabs(last[j]))) {
            worst_step = fmax(worst_step, fabs(f->tau - last[j]) - 2 * TAU_LSB[j]);
        }
        if (j == 1) worst_shoulder = fmax(worst_shoulder, fabs(f->tau));
        last[j] = f->tau;
        have[j] = 1;
        cmds++;
    }
    printf("row12-13: %d running torque commands; largest step between periods %.3f N m beyond two LSB (limit 1), "
           "largest shoulder torque %.3f N m (limit 10)\n", cmds, worst_step, worst_shoulder);
    assert_true(cmds > 1000);
    assert_true(worst_step <= 1.0 + 1e-6);
    assert_true(worst_shoulder <= 10.0 + TAU_LSB[1]);
    assert_true(worst_shoulder > 9.0); /* the limit was reached: the clamp acted */
    /* Row 15 in the same run: the weak shoulder sinks ever faster; once the plant's speed passes
     * 1.25 qd_max (UR5: 3.15 rad/s), the stop reaches the drives within 2 periods (the next
     * reply carries the speed, the period after it sends the stop). */
    double t_fast = INFINITY;
    for (int k = 0; k < r.n_states && t_fast == INFINITY; k++) {
        for (int j = 0; j < N; j++) {
            if (fabs(r.states[k].qd[j]) > 1.25 * 3.15) t_fast = r.states[k].t;
        }
    }
    const double t_stop = first_stop(&r, 0, 0);
    printf("row15: faster than 1.25 qd_max at %.3f s, stop on the bus at %.3f s (%.0f periods)\n", t_fast, t_stop,
           (t_stop - t_fast) / T);
    assert_true(t_fast < INFINITY);
    assert_true(t_stop >= t_fast - 1e-9 && t_stop <= t_fast + 2 * T + 1e-9);
    hil_free(&r);
}

/* The command channel: rtd-ctl takes setpoints and mode requests on LCM (--lcm), sent by
 * rtd-lcm-send inside the run's namespace (tools/vcan-run routes multicast on its loopback). */
#define LCM_SEND "${RTD_BIN:-build/f64}/rtd-lcm-send"
static const char *const LCM_ARGS[] = { "--lcm", NULL };

/* Row 10: a valid setpoint moves the shoulder to 0.3 rad; then a NaN, an Inf and a huge one
 * come on the command channel. Each is rejected (reported: two non-finite, one beyond the
 * limits), the last valid setpoint is kept: the arm stays at 0.3 rad, powered, with no stop
 * on the bus until the run's own end. */
static void test_hil_row10_bad_setpoints_are_rejected(void **state)
{
    (void)state;
    hil_spec_t s = { .name = "row10", .config = config("controller = computed_torque\n", CT_GAINS, NULL),
                     .sim_args = HOME_ARGS, .ctl_args = LCM_ARGS, .duration_s = 60,
                     .at = { "1.0 lcm=1 " LCM_SEND " --n 6 setpoint 0.3,-1.57,1.57,-1.57,-1.57,0",
                             "3.0 lcm=1 " LCM_SEND " --n 6 setpoint nan,-1.57,1.57,-1.57,-1.57,0",
                             "3.3 lcm=1 " LCM_SEND " --n 6 setpoint 0.3,-1.57,inf,-1.57,-1.57,0",
                             "3.6 lcm=1 " LCM_SEND " --n 6 setpoint 0.3,-1.57,1.57,-1.57,1e9,0", HIL_TERM_AT(4.6) } };
    hil_run_t r;
    run_or_fail(&s, &r, 0);
    const double t_stop = first_stop(&r, 0, 0); /* the SIGTERM's controlled stop */
    double t_at = INFINITY, worst = 0;
    for (int k = 0; k < r.n_states; k++) {
        const hil_state_t *st = &r.states[k];
        if (st->t >= t_stop) break;
        if (t_at == INFINITY && fabs(st->q[0] - 0.3) < 1e-3) t_at = st->t;
        if (t_at < INFINITY) {
            worst = fmax(worst, fabs(st->q[0] - 0.3));
            assert_int_equal(st->motor_on, (1u << N) - 1u);
        }
    }
    const char *c = strstr(r.ctl_text, "LCM commands: ");
    assert_non_null(c);
    unsigned rec = 0, acc = 0, nonfin = 0, lim = 0;
    assert_int_equal(sscanf(c, "LCM commands: %u received, %u accepted", &rec, &acc), 2);
    const char *nf = strstr(c, "non-finite "), *li = strstr(c, "limits ");
    assert_true(nf && li && sscanf(nf, "non-finite %u", &nonfin) == 1 && sscanf(li, "limits %u", &lim) == 1);
    printf("row10: shoulder at 0.3 rad from %.3f s, off by at most %.2f mrad until the stop at %.3f s; "
           "commands received %u, accepted %u, rejected non-finite %u, limits %u\n",
           t_at, 1e3 * worst, t_stop, rec, acc, nonfin, lim);
    assert_true(t_stop >= 4.6 && t_stop <= 4.6 + 2 * T + 1e-9); /* the SIGTERM's own period */
    assert_true(t_at > 1.0 && t_at < 3.0); /* it got there after the setpoint, before the bad ones */
    assert_true(worst < 2e-3);
    assert_non_null(strstr(r.ctl_text, "(first: stop_request)")); /* nothing latched before the shutdown */
    assert_int_equal(latched_faults(&r), 0x3000u);                /* nor during it */
    assert_int_equal(rec, 4);
    assert_int_equal(acc, 1);
    assert_int_equal(nonfin, 2);
    assert_int_equal(lim, 1);
    hil_free(&r);
}

/* Row 23: the drives restart (silent for 100 ms, then back out of motor mode). The controller
 * latches while they are gone and stays latched when they are back: no torque on the bus. An
 * operator's reset (LCM, once the drives have been back for a while) takes it to INIT; it
 * enters motor mode only after 10 fresh periods, and the torque comes back in from gravity
 * compensation, within the rate limit, with no jump. */
static void test_hil_row23_restart_latched_until_reset(void **state)
{
    (void)state;
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--fault", "restart from=0.6 to=0.7", NULL };
    hil_spec_t s = { .name = "row23", .config = config("controller = gravity\n", GRAVITY_KD, NULL), .sim_args = args,
                     .ctl_args = LCM_ARGS, .duration_s = 60,
                     /* the drives are back at 0.7 s; the operator's reset 0.3 s later */
                     .at = { "1.0 lcm=1 " LCM_SEND " mode reset", HIL_TERM_AT(2.5) } };
    hil_run_t r;
    run_or_fail(&s, &r, 0); /* the reset clears what had latched; the SIGTERM's stop is requested */
    double t_back = -1;
    int k_back = -1;
    for (int k = 0; k < r.n_frames; k++) {
        if (r.frames[k].kind == 'f' && !strcmp(r.frames[k].fault, "silent")) {
            t_back = r.frames[k].t;
            k_back = k;
        }
    }
    assert_true(k_back > 0);
    /* from the disable (20 periods after the drives went) to the re-entry: no torque */
    int k_exit = -1, k_enter = -1, torque_between = 0;
    for (int k = 0; k < r.n_frames && k_enter < 0; k++) {
        const hil_frame_t *f = &r.frames[k];
        if (f->t < 0.6) continue;
        if (k_exit < 0 && f->kind == 'x') k_exit = k;
        if (k > k_back && f->kind == 'e') k_enter = k;
        else if (k_exit >= 0 && f->kind == 'c') torque_between++;
    }
    assert_true(k_exit > 0 && k_exit < k_back);
    assert_true(k_enter > 0);
    /* the controller's recording: the reset (DISABLED -> INIT) and the period it powers up */
    int p_reset = -1, p_run = -1;
    for (int k = 1; k < r.n_rec; k++) {
        if (p_reset < 0 && r.rec[k - 1].state == 3 && r.rec[k].state == 0) p_reset = k;
        if (p_reset >= 0 && r.rec[k].state == 1) {
            p_run = k;
            break;
        }
    }
    /* the first running torques after the re-entry: close to the last before the restart (the
     * brakes held the pose: that is gravity compensation), then within the rate limit */
    double before[N] = { 0 }, first[N], last[N], worst_step = 0;
    int have[N] = { 0 };
    for (int k = 0; k < r.n_frames; k++) {
        const hil_frame_t *f = &r.frames[k];
        if (f->kind != 'c') continue;
        if (f->t < 0.6 && fabs(f->kd - GRAV_KD[f->joint]) < 0.01) before[f->joint] = f->tau;
        if (k > k_enter) {
            if (!have[f->joint]) first[f->joint] = f->tau;
            else worst_step = fmax(worst_step, fabs(f->tau - last[f->joint]) - 2 * TAU_LSB[f->joint]);
            last[f->joint] = f->tau;
            have[f->joint] = 1;
        }
    }
    printf("row23: drives back at %.3f s; %d torque commands between the restart and the reset; reset in period %d, "
           "running in period %d (fresh periods counted: %d); first torques after it", t_back, torque_between, p_reset, p_run,
           p_run - p_reset + 1);
    for (int j = 0; j < N; j++) printf(" %.2f (was %.2f)", have[j] ? first[j] : NAN, before[j]);
    printf("; largest step %.3f N m beyond two LSB\n", worst_step);
    assert_int_equal(torque_between, 0);
    assert_true(p_reset > 0 && p_run > p_reset);
    assert_true(p_run - p_reset + 1 >= 10); /* fresh in the reset's period and each one after it */
    for (int j = 0; j < N; j++) {
        assert_true(have[j]);
        assert_true(fabs(first[j] - before[j]) <= 1.0 + 2 * TAU_LSB[j]);
    }
    assert_true(worst_step <= 1.0 + 1e-6);
    hil_free(&r);
}

/* Row 17: the monitoring channel goes down mid-trajectory (the multicast route of the run's
 * namespace is deleted, so every LCM publish fails). The control loop is unaffected: the same
 * tracking targets as ct-track, no stop before the run's end, nothing latched; the monitor
 * counts its failures. */
static void test_hil_row17_monitor_down_leaves_the_loop_alone(void **state)
{
    (void)state;
    hil_spec_t s = { .name = "row17", .config = config("controller = computed_torque\n", CT_GAINS, CT_TRAJ),
                     .sim_args = HOME_ARGS, .ctl_args = LCM_ARGS, .duration_s = 6,
                     .at = { "2.0 ip route del 224.0.0.0/4 dev lo" }, .shell_undo = "ip route add 224.0.0.0/4 dev lo" };
    hil_run_t r;
    run_or_fail(&s, &r, 0); /* nothing latched */
    double worst, travel;
    const double rms = tracking(&r, &worst, &travel);
    const char *m = strstr(r.ctl_text, "LCM monitor: ");
    unsigned pushed = 0, published = 0, dropped = 0, failed = 0;
    assert_non_null(m);
    assert_int_equal(sscanf(m, "LCM monitor: %u snapshots pushed, %u published, %u dropped (oldest), %u publish failures",
                            &pushed, &published, &dropped, &failed), 4);
    printf("row17: monitor %u pushed, %u published, %u dropped, %u failed; tracking RMS %.3f mrad, largest %.3f mrad; "
           "rtd-ctl exit %d\n", pushed, published, dropped, failed, 1e3 * rms, 1e3 * worst, r.ctl_status);
    assert_true(failed > 0);      /* the monitor was down */
    assert_true(published > 0);   /* and had been up */
    assert_true(travel > 0.3);
    assert_true(rms < 1e-3);
    assert_true(worst < 5e-3);
    hil_free(&r);
}

/* Row 11: a non-finite value inside the dynamics (rtd-ctl-fi spoils a link's mass from period
 * 1000 on, so every dynamics result is NaN from then). Nothing non-finite reaches the bus: the
 * stop is in period 1000's own frames, holding the last finite feed-forward with the drives'
 * damping, and it stays latched (no running torque after). */
static void test_hil_row11_non_finite_dynamics_stop_in_the_same_period(void **state)
{
    (void)state;
    static const char *const inj[] = { "--inject", "nan@1000", NULL };
    hil_spec_t s = { .name = "row11", .config = config("controller = gravity\n", GRAVITY_KD, NULL),
                     .sim_args = HOME_ARGS, .ctl_args = inj, .duration_s = 1.5, .fault_injection = 1 };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, "nonfinite");
    const int k_stop = first_stop_period(&r);
    const int i999 = period_frame(&r, 999), i1000 = period_frame(&r, 1000);
    assert_true(i999 > 0 && i1000 > 0);
    /* every frame to every drive from period 1000 on: the stop's damping, a finite torque near
     * the one before (the last finite feed-forward, held), or the shutdown's exit */
    double before[N] = { 0 }, worst = 0;
    int running_after = 0;
    for (int i = 0; i < r.n_frames; i++) {
        const hil_frame_t *f = &r.frames[i];
        if (f->kind != 'c') continue;
        if (i < i1000) {
            before[f->joint] = f->tau;
            continue;
        }
        if (fabs(f->kd - STOP_KD[f->joint]) > 0.01) running_after++;
        else worst = fmax(worst, fabs(f->tau - before[f->joint]) - 2 * TAU_LSB[f->joint]);
    }
    const unsigned faults = latched_faults(&r);
    printf("row11: NaN from period 1000; first stop frame in period %d; %d running commands after; stop torque "
           "within %.3f N m (beyond two LSB) of the last finite one; latched 0x%04x\n",
           k_stop, running_after, worst, faults);
    assert_int_equal(k_stop, 1000);
    assert_int_equal(running_after, 0);
    assert_true(worst <= 1e-6);
    assert_true(faults & 0x0004u); /* RTD_FAULT_NONFINITE */
    hil_free(&r);
}

/* Row 21: rtd-ctl-fi stretches periods to 1.6 T: one at 800, two in a row at 1200, three in a
 * row at 1600. Each overrunning period is followed by a release at the next boundary (one
 * release skipped) and a true dt of 2 T; one or two in a row are counted and ridden out, the
 * third in a row stops: the stop is in the frames of the period that measures it (1603). */
static void test_hil_row21_three_overruns_in_a_row_stop(void **state)
{
    (void)state;
    static const char *const inj[] = { "--inject", "overrun@800", "--inject", "overrun@1200x2", "--inject",
                                       "overrun@1600x3", NULL };
    hil_spec_t s = { .name = "row21", .config = config("controller = gravity\n", GRAVITY_KD, NULL),
                     .sim_args = HOME_ARGS, .ctl_args = inj, .duration_s = 1.8, .fault_injection = 1 };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, "overrun");
    const int k_stop = first_stop_period(&r);
    unsigned overruns = 0, longest = 0, skipped = 0;
    const char *o = strstr(r.ctl_text, "  overruns ");
    assert_non_null(o);
    assert_int_equal(sscanf(o, "  overruns %u (longest run %u), skipped releases %u", &overruns, &longest, &skipped), 3);
    const unsigned faults = latched_faults(&r);
    printf("row21: first stop frame in period %d; overruns %u (longest run %u), skipped releases %u; latched 0x%04x\n",
           k_stop, overruns, longest, skipped, faults);
    assert_int_equal(k_stop, 1603);
    assert_int_equal(overruns, 6);
    assert_int_equal(longest, 3);
    assert_int_equal(skipped, 6);
    assert_true(faults & 0x0800u); /* RTD_FAULT_OVERRUN */
    hil_free(&r);
}

/* Row 18: the kernel refuses to transmit. A pfifo qdisc of length 0 on vcan1 drops every frame
 * at enqueue, and CAN_RAW's send then fails with ENOBUFS, as it does on hardware whose queue
 * is full. The loop must not block or retry: bus 0's commands go on period by period, the
 * stop reaches the drives on vcan0 within 3 periods of the first refused one and the exit
 * frames within 20, and the report counts the refusals and latches tx and tx_long. */
static void test_hil_row18_transmit_refused_stops_then_disables(void **state)
{
    (void)state;
    hil_spec_t s = { .name = "row18", .config = config("controller = gravity\n", GRAVITY_KD, NULL),
                     .sim_args = HOME_ARGS, .duration_s = 30,
                     .at = { "0.6 tc qdisc add dev vcan1 root pfifo limit 0", HIL_TERM_AT(1.0) },
                     .shell_undo = "tc qdisc del dev vcan1 root" };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, "missing"); /* the qdisc drops the drives' replies on vcan1 as well */
    const int k_last1 = last_frame_on(&r, 1); /* the last frame that got through on vcan1 */
    assert_true(k_last1 > 0);
    const double t_last1 = r.frames[k_last1].t;
    assert_true(t_last1 > 0.1);
    int round_stop, round_exit, k_exit;
    periods_after(&r, k_last1, &round_stop, &round_exit, &k_exit);
    const char *tx = strstr(r.ctl_text, "transmit refused ");
    unsigned refused = 0;
    assert_non_null(tx);
    assert_int_equal(sscanf(tx, "transmit refused %u periods", &refused), 1);
    const unsigned faults = latched_faults(&r);
    printf("row18: vcan1 refuses after t = %.3f s; on vcan0 the stop in refused period %d, exit frames in %d; "
           "%u periods refused; latched 0x%04x; rtd-ctl exit %d\n",
           t_last1, round_stop, round_exit, refused, faults, r.ctl_status);
    /* the period after the third refused one sees the third refusal (a send's result is known
     * after it), and stops; the 20th refusal, likewise, disables in the 21st */
    assert_true(round_stop >= 1 && round_stop <= 4);
    assert_true(round_exit >= round_stop && round_exit <= 21);
    assert_true(refused >= 20);
    assert_true(faults & 0x0080u); /* RTD_FAULT_TX */
    assert_true(faults & 0x0100u); /* RTD_FAULT_TX_LONG */
    /* an event at T runs when the round that ends at T is over: the controller's frames of the
     * period before got through, the next ones are refused */
    assert_true(fabs(t_last1 - (0.6 - T)) < 1e-9);
    hil_free(&r);
}

/* Row 19: the interface goes down (ip link set vcan1 down, in this namespace or guest): the
 * controller disables every drive it can still reach and latches. From the frame log: after
 * the last frame on vcan1, the drives on vcan0 get exit-motor-mode within 2 command rounds. */
static void test_hil_row19_interface_down_disables_and_latches(void **state)
{
    (void)state;
    hil_spec_t s = { .name = "row19", .config = config("controller = gravity\n", GRAVITY_KD, NULL),
                     .sim_args = HOME_ARGS, .duration_s = 30, .at = { "0.6 ip link set vcan1 down", HIL_TERM_AT(1.0) },
                     .shell_undo = "ip link set vcan1 up" };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, "link_down");
    const int k_down = last_frame_on(&r, 1);
    assert_true(k_down > 0);
    const double t_down = r.frames[k_down].t;
    int p_stop, rounds, k_exit;
    periods_after(&r, k_down, &p_stop, &rounds, &k_exit);
    const int exits_after = k_exit >= 0;
    int more_torque = 0;
    for (int k = k_exit + 1; exits_after && k < r.n_frames; k++) {
        if (r.frames[k].kind == 'c') more_torque++;
    }
    printf("row19: vcan1 down after t = %.3f s; exit frames on vcan0 in round %d; %d torque commands after; "
           "rtd-ctl exit %d\n", t_down, rounds, more_torque, r.ctl_status);
    assert_true(fabs(t_down - (0.6 - T)) < 1e-9); /* the period before the event's, as in row 18 */
    assert_true(exits_after);
    assert_true(rounds <= 2);
    assert_int_equal(more_torque, 0); /* latched: no automatic resume */
    hil_free(&r);
}

/* Row 20: the controller's socket reports bus-off on vcan0 (an error frame, as a CAN
 * controller's driver sends it): every drive is disabled and the fault latches. From the frame
 * log: exit-motor-mode on both buses, and no torque after. */
static void test_hil_row20_bus_off_disables_and_latches(void **state)
{
    (void)state;
    /* the simulator sends the error frame at 0.6 s; the SIGTERM at 1.0 s would bring the
     * shutdown's own exit frames, so the reaction must be on the bus well before that */
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--fault", "bus-off value=0 from=0.6", NULL };
    hil_spec_t s = { .name = "row20", .config = config("controller = gravity\n", GRAVITY_KD, NULL),
                     .sim_args = args, .duration_s = 30, .at = { HIL_TERM_AT(1.0) } };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    assert_first_fault(&r, "bus_off");
    double t_exit[2] = { INFINITY, INFINITY };
    for (int k = 0; k < r.n_frames; k++) {
        const hil_frame_t *f = &r.frames[k];
        if (f->kind == 'x' && f->t > 0.1 && t_exit[f->bus] == INFINITY) t_exit[f->bus] = f->t;
    }
    const double t_first = fmin(t_exit[0], t_exit[1]);
    int torque_after = 0;
    for (int k = 0; k < r.n_frames; k++) {
        if (r.frames[k].t > t_first + T && r.frames[k].kind == 'c') torque_after++;
    }
    printf("row20: exit-motor-mode at %.3f s on vcan0, %.3f s on vcan1; %d torque commands after; rtd-ctl exit %d\n",
           t_exit[0], t_exit[1], torque_after, r.ctl_status);
    assert_true(t_exit[0] < INFINITY && t_exit[1] < INFINITY);
    assert_true(fabs(t_exit[0] - t_exit[1]) <= T + 1e-9); /* the whole arm, at once */
    assert_true(t_first >= 0.6 - 1e-9 && t_first <= 0.6 + 2 * T + 1e-9); /* the bus-off's reaction */
    assert_int_equal(torque_after, 0);
    assert_non_null(strstr(r.ctl_text, "bus_off"));
    hil_free(&r);
}

/* Row 14: an elbow limited to 10 N m (it needs about 16 at home) with its upper position limit
 * at 1.65 rad, 80 mrad above home: it sinks towards the limit; beyond it by more than the
 * margin (0.05 rad) the controlled stop is on the bus within 2 periods, and it latches. */
static void test_hil_row14_beyond_the_position_limit_stops(void **state)
{
    (void)state;
    char cfg[4096];
    snprintf(cfg, sizeof cfg, "%s", config("controller = gravity\n", GRAVITY_KD, NULL));
    char *el = strstr(cfg, "[joint elbow_joint]");
    assert_non_null(el);
    char *lim = strstr(el, "tau_max = 140");
    assert_non_null(lim);
    memcpy(lim, "tau_max = 10 ", 13);
    /* one more key in the elbow's section: right after its header line */
    char *eol = strchr(el, '\n');
    char rest[4096];
    snprintf(rest, sizeof rest, "%s", eol + 1);
    snprintf(eol + 1, sizeof cfg - (size_t)(eol + 1 - cfg), "q_max = 1.65\n%s", rest);
    hil_spec_t s = { .name = "row14", .config = cfg, .sim_args = HOME_ARGS, .duration_s = 2.0 };
    hil_run_t r;
    run_or_fail(&s, &r, 1);
    double t_beyond = INFINITY, q_at_stop = 0;
    for (int k = 0; k < r.n_states && t_beyond == INFINITY; k++) {
        if (r.states[k].q[2] > 1.65 + 0.05) t_beyond = r.states[k].t;
    }
    const double t_stop = first_stop(&r, 0, 0);
    for (int k = 0; k < r.n_states; k++) {
        if (r.states[k].t <= t_stop) q_at_stop = r.states[k].q[2];
    }
    printf("row14: elbow beyond 1.70 rad at %.3f s, stop on the bus at %.3f s (%.0f periods), elbow %.3f rad then; "
           "rtd-ctl exit %d\n", t_beyond, t_stop, (t_stop - t_beyond) / T, q_at_stop, r.ctl_status);
    assert_true(t_beyond < INFINITY);
    assert_true(t_stop >= t_beyond - 2 * T - 1e-9 && t_stop <= t_beyond + 2 * T + 1e-9);
    assert_first_fault(&r, "position");
    hil_free(&r);
}

static void test_hil_row9_flood_of_unknown_ids_changes_nothing(void **state)
{
    (void)state;
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--fault", "flood value=40 from=0.5", NULL };
    hil_spec_t s = { .name = "row9", .config = config("controller = gravity\n", GRAVITY_KD, NULL), .sim_args = args,
                     .duration_s = 1.2 };
    hil_run_t r;
    run_or_fail(&s, &r, 0); /* nothing latched */
    assert_true(faults_applied(&r, "flood") > 600); /* 40 frames in every period from 0.5 s */
    assert_true(first_exit_after(&r, 0.3) > 1.15);
    hil_free(&r);
}

static void test_hil_row25_no_torque_until_every_joint_is_fresh(void **state)
{
    (void)state;
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--fault", "silent joint=5 to=0.5", NULL };
    hil_spec_t s = { .name = "row25", .config = config("controller = gravity\n", GRAVITY_KD, NULL), .sim_args = args,
                     .duration_s = 1.5 };
    hil_run_t r;
    run_or_fail(&s, &r, 0);
    assert_true(faults_applied(&r, "silent") > 0);
    double first_enter = INFINITY, first_torque = INFINITY;
    for (int k = 0; k < r.n_frames; k++) {
        const hil_frame_t *f = &r.frames[k];
        if (f->kind == 'e' && first_enter == INFINITY) first_enter = f->t;
        if (f->kind == 'c' && fabs(f->tau) > 0.2 && first_torque == INFINITY) first_torque = f->t;
    }
    printf("row25: joint 5 back at 0.500 s, motor mode at %.3f s, first torque at %.3f s\n", first_enter,
           first_torque);
    assert_true(first_enter < INFINITY && first_torque < INFINITY); /* it did power up */
    assert_true(first_enter >= 0.5 + 10 * T - 1e-9);
    assert_true(first_torque >= first_enter);
    hil_free(&r);
}

static void test_hil_row24_drive_watchdog_takes_over_when_the_controller_dies(void **state)
{
    (void)state;
    hil_spec_t s = { .name = "row24", .config = config("controller = gravity\n", GRAVITY_KD, NULL),
                     .sim_args = HOME_ARGS, .duration_s = 10, .at = { HIL_KILL_AT(1.5) }, .coast_s = 0.5 };
    hil_run_t r;
    run_or_fail(&s, &r, -9);
    /* the last command reached the bus at t_last; 25 ms later every drive applies nothing */
    const double t_last = r.frames[r.n_frames - 1].t;
    int checked = 0;
    for (int k = 0; k < r.n_states; k++) {
        const hil_state_t *st = &r.states[k];
        if (st->t < t_last + 0.030) continue;
        for (int j = 0; j < N; j++) assert_near(st->tau[j], 0.0, 0.0);
        checked++;
    }
    double tau_before = 0;
    for (int k = 0; k < r.n_states; k++) {
        if (r.states[k].t < t_last - 0.01) tau_before = fabs(r.states[k].tau[1]);
    }
    printf("row24: controller killed, last frame at %.3f s; %d trace lines after +30 ms all at zero torque "
           "(shoulder held %.1f N m before)\n", t_last, checked, tau_before);
    assert_true(t_last >= 1.5 - T - 1e-9 && t_last <= 1.5 + 1e-9); /* killed in the event's period */
    assert_true(tau_before > 1.0);
    assert_true(checked > 400); /* the 0.5 s coast, less the watchdog's 25 ms */
    hil_free(&r);
}

static char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    const long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    *len = fread(buf, 1, (size_t)n, fp);
    fclose(fp);
    return buf;
}

/* Two files the same byte for byte, but for their names in nothing. */
static void assert_same_file(const char *what, const char *a, const char *b)
{
    size_t na, nb;
    char *x = slurp(a, &na), *y = slurp(b, &nb);
    size_t k = 0;
    while (k < na && k < nb && x[k] == y[k]) k++;
    if (k < na || k < nb) {
        size_t line = 1;
        for (size_t i = 0; i < k; i++) line += x[i] == '\n';
        fail_msg("%s: %s and %s differ from line %zu (%zu and %zu bytes)", what, a, b, line, na, nb);
    }
    printf("same-under-load: %s identical, %zu bytes\n", what, na);
    free(x);
    free(y);
}

/* The virtual clock is one: the same scenario twice, the second with one busy process per
 * core competing and neither program at a real-time priority, gives the same frame log, the
 * same state trace and the same recording, byte for byte (none of them holds a wall-clock
 * time). The scenario has what could let the wall clock leak in: seeded random reply loss, a
 * reply delayed by a few periods, a setpoint from outside over LCM and a SIGTERM, the last two
 * as events in simulated time. */
static void test_hil_runs_are_the_same_under_load(void **state)
{
    (void)state;
    const char *args[] = { HOME_ARGS[0], HOME_ARGS[1], HOME_ARGS[2], "--seed", "7", "--fault", "drop p=0.01 from=0.8 to=1.6",
                           "--fault", "delay joint=4 value=0.002 from=1.2 to=1.201", NULL };
    hil_spec_t s = { .name = "same-idle", .config = config("controller = computed_torque\n", CT_GAINS, NULL),
                     .sim_args = args, .ctl_args = LCM_ARGS, .duration_s = 60,
                     .at = { "1.0 lcm=1 " LCM_SEND " --n 6 setpoint 0.2,-1.5,1.5,-1.57,-1.57,0", HIL_TERM_AT(2.0) } };
    hil_run_t a, b;
    run_or_fail(&s, &a, 0);
    s.name = "same-busy";
    s.busy = (int)sysconf(_SC_NPROCESSORS_ONLN);
    run_or_fail(&s, &b, 0);
    printf("same-under-load: %d busy processes in the second run; %d frames, %d trace lines, %d periods recorded\n",
           s.busy, b.n_frames, b.n_states, b.n_rec);
    assert_true(faults_applied(&a, "drop") > 0 && faults_applied(&a, "delay") > 0);
    assert_same_file("frame log", a.frames_path, b.frames_path);
    assert_same_file("state trace", a.trace_path, b.trace_path);
    assert_same_file("recording", a.rec_path, b.rec_path);
    hil_free(&a);
    hil_free(&b);
}

/* ---------------------------------------------------------------- a robot from its URDF */

#define PANDA_N 7
/* configs/panda-two-buses.conf as shipped (a Panda read from example-robot-data's URDF at
 * start-up, no rebuild): the run's copy lives elsewhere, so its urdf path is made absolute. */
static const char *panda_config(void)
{
    static char text[16384];
    char file[12288], cwd[512];
    FILE *f = fopen("configs/panda-two-buses.conf", "r");
    if (!f || !getcwd(cwd, sizeof cwd)) fail_msg("configs/panda-two-buses.conf: cannot read");
    const size_t len = fread(file, 1, sizeof file - 1, f);
    fclose(f);
    file[len] = '\0';
    char *u = strstr(file, "\nurdf = ");
    if (!u) fail_msg("configs/panda-two-buses.conf: no 'urdf = ' line");
    u += 8;
    *(u - 1) = '\0';
    snprintf(text, sizeof text, "%s %s/configs/%s", file, cwd, u);
    return text;
}

static void test_hil_panda_from_its_urdf_starts_home_tracks_and_stops(void **state)
{
    (void)state;
    static const double HOME[PANDA_N] = { 0, -0.785, 0, -2.356, 0, 1.571, 0.785 }; /* the file's home keys */
    static const char *const args[] = { "--brakes", NULL };                     /* no --q0: the home pose */
    hil_spec_t s = { .name = "panda", .config = panda_config(), .sim_args = args, .duration_s = 8 };
    hil_run_t r;
    if (hil_run(&s, PANDA_N, &r)) fail_msg("scenario %s did not run", s.name);
    printf("%s: %d frames logged, %d trace lines, %d recorded periods, rtd-ctl exit %d, rtd-sim exit %d\n", s.name,
           r.n_frames, r.n_states, r.n_rec, r.ctl_status, r.sim_status);
    assert_int_equal(r.sim_status, 0);
    assert_int_equal(r.ctl_status, 0); /* no fault latched but the shutdown's own requests */
    assert_non_null(strstr(r.ctl_text, "from URDF "));
    assert_non_null(strstr(r.ctl_text, "clock: LOCKSTEP"));
    assert_null(strstr(r.ctl_text, "LOCKSTEP ENDED EARLY"));
    assert_non_null(strstr(r.ctl_text, "trajectories accepted 1, rejected 0"));
    /* the plant started at the home pose, inside joint 4's range (q = 0 is not) */
    assert_true(r.n_states > 0);
    for (int j = 0; j < PANDA_N; j++) assert_near(r.states[0].q[j], HOME[j], 1e-9);
    /* every joint powered and running */
    int all_on = 0;
    for (int k = 0; k < r.n_states && !all_on; k++) all_on = r.states[k].motor_on == (1u << PANDA_N) - 1u;
    assert_true(all_on);
    /* RUN, and the trajectory tracked from its start to its end (the last waypoint, home) */
    int k_run = -1, moving = 0, count = 0;
    double sum = 0, worst = 0, travel = 0;
    for (int k = 0; k < r.n_rec; k++) {
        const hil_rec_t *p = &r.rec[k];
        if (p->state != 1) continue;
        if (k_run < 0) k_run = k;
        for (int j = 0; j < PANDA_N && !moving; j++) moving = fabs(p->q_des[j] - r.rec[k_run].q_des[j]) > 1e-9;
        if (!moving) continue;
        for (int j = 0; j < PANDA_N; j++) {
            const double e = p->q[j] - p->q_des[j];
            sum += e * e;
            worst = fmax(worst, fabs(e));
            travel = fmax(travel, fabs(p->q_des[j] - HOME[j]));
        }
        count += PANDA_N;
    }
    assert_true(k_run >= 0 && count > 0);
    const double rms = sqrt(sum / count);
    int last_run = -1;
    for (int k = 0; k < r.n_rec; k++) last_run = r.rec[k].state == 1 ? k : last_run;
    double end_err = 0;
    for (int j = 0; j < PANDA_N; j++) end_err = fmax(end_err, fabs(r.rec[last_run].q_des[j] - HOME[j]));
    printf("panda: travel %.3f rad, RMS error %.3f mrad, largest %.3f mrad; q_des at the end of RUN %.2g rad from home\n",
           travel, 1e3 * rms, 1e3 * worst, end_err);
    assert_true(travel > 0.3);
    assert_true(end_err < 1e-4);
    assert_true(rms < 2e-3);
    assert_true(worst < 1e-2);
    /* a clean stop: the controlled stop, then every drive out of motor mode (the file's can_id of
     * joint j is j + 1) */
    int exited = 0;
    for (int k = 0; k < r.n_frames; k++) {
        const int id = r.frames[k].id;
        if (r.frames[k].kind == 'x' && id >= 1 && id <= PANDA_N) exited |= 1 << (id - 1);
    }
    assert_int_equal(exited, (1 << PANDA_N) - 1);
    hil_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hil_gravity_compensation_holds_ur5),
        cmocka_unit_test(test_hil_pd_and_gravity_hold_ur5_within_1_mrad),
        cmocka_unit_test(test_hil_computed_torque_tracks_a_quintic),
        cmocka_unit_test(test_hil_row1_two_missing_periods_are_held),
        cmocka_unit_test(test_hil_row2_three_missing_stop),
        cmocka_unit_test(test_hil_row3_twenty_missing_disable),
        cmocka_unit_test(test_hil_row4_one_silent_joint_stops_the_arm),
        cmocka_unit_test(test_hil_row5_random_loss_stops_only_on_three_in_a_row),
        cmocka_unit_test(test_hil_row6_stale_replies_are_missing),
        cmocka_unit_test(test_hil_row7_malformed_frames_are_missing),
        cmocka_unit_test(test_hil_row8_implausible_jumps_stop),
        cmocka_unit_test(test_hil_row9_flood_of_unknown_ids_changes_nothing),
        cmocka_unit_test(test_hil_rows12_13_15_torque_clamped_rate_limited_overspeed_stops),
        cmocka_unit_test(test_hil_row14_beyond_the_position_limit_stops),
        cmocka_unit_test(test_hil_row10_bad_setpoints_are_rejected),
        cmocka_unit_test(test_hil_row11_non_finite_dynamics_stop_in_the_same_period),
        cmocka_unit_test(test_hil_row17_monitor_down_leaves_the_loop_alone),
        cmocka_unit_test(test_hil_row18_transmit_refused_stops_then_disables),
        cmocka_unit_test(test_hil_row21_three_overruns_in_a_row_stop),
        cmocka_unit_test(test_hil_row23_restart_latched_until_reset),
        cmocka_unit_test(test_hil_row19_interface_down_disables_and_latches),
        cmocka_unit_test(test_hil_row20_bus_off_disables_and_latches),
        cmocka_unit_test(test_hil_row16_drive_fault_stops),
        cmocka_unit_test(test_hil_row25_no_torque_until_every_joint_is_fresh),
        cmocka_unit_test(test_hil_row24_drive_watchdog_takes_over_when_the_controller_dies),
        cmocka_unit_test(test_hil_runs_are_the_same_under_load),
        cmocka_unit_test(test_hil_panda_from_its_urdf_starts_home_tracks_and_stops),
    };
    const char *filter = getenv("RTD_TEST_FILTER"); /* e.g. "*row2*" */
    if (filter && *filter) cmocka_set_test_filter(filter);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
