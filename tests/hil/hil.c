/* Process orchestration and log parsing of the closed-loop tests. */
#define _GNU_SOURCE
#include "hil.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *bindir(void)
{
    const char *b = getenv("RTD_BIN");
    return b && *b ? b : "build/f64";
}

static const char *outdir(void)
{
    const char *o = getenv("RTD_VCAN_OUT");
    return o && *o ? o : "build/vcan";
}

/* The programs write their logs to a local folder (the guest's tmpfs), not to the project's 9p
 * share, where every flush of a log would stall the simulator for milliseconds; the files are
 * copied to outdir() afterwards for a look after a failure. */
static const char *workdir(void)
{
    static char dir[64];
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/rtd-hil-%d", (int)getpid());
        mkdir(dir, 0755);
    }
    return dir;
}

static void copy_out(const char *path)
{
    char dst[700];
    const char *base = strrchr(path, '/');
    snprintf(dst, sizeof dst, "%s/%s", outdir(), base ? base + 1 : path);
    FILE *in = fopen(path, "rb"), *out = in ? fopen(dst, "wb") : NULL;
    char buf[65536];
    size_t k;
    while (in && out && (k = fread(buf, 1, sizeof buf, in)) > 0) fwrite(buf, 1, k, out);
    if (in) fclose(in);
    if (out) fclose(out);
}

static void sleep_s(double s)
{
    struct timespec t = { (time_t)s, (long)((s - (double)(time_t)s) * 1e9) };
    while (nanosleep(&t, &t) == -1 && errno == EINTR) {
    }
}

/* pidfile (may be NULL): the child writes its pid there before it becomes the program, so the
 * file is there before the program can take part in the run. */
static pid_t spawn(char *const argv[], const char *log, const char *pidfile)
{
    const pid_t pid = fork();
    if (pid == 0) {
        if (pidfile) {
            FILE *pf = fopen(pidfile, "w");
            if (pf) {
                fprintf(pf, "%d\n", (int)getpid());
                fclose(pf);
            }
        }
        const int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        execv(argv[0], argv);
        fprintf(stderr, "exec %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    return pid;
}

/* Wait for the program to end; returns the exit status or -signal. No deadline decides a
 * verdict: both programs end themselves (the run's end, or their lockstep watchdog when the
 * other stops answering). HIL_SAFETY_S only keeps a broken build from hanging CI for ever;
 * past it the program is killed and -1000 returned. */
#define HIL_SAFETY_S 1800.0
static int wait_for(pid_t pid)
{
    for (double t = 0; t < HIL_SAFETY_S; t += 0.01) {
        int st;
        const pid_t r = waitpid(pid, &st, WNOHANG);
        if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
        sleep_s(0.01);
    }
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    return -1000;
}

/* The lockstep watchdog of both programs: wall seconds without an answer before a run is
 * declared broken (RTD_HIL_WATCHDOG overrides). It decides nothing in a run that works. */
static const char *watchdog_s(void)
{
    const char *w = getenv("RTD_HIL_WATCHDOG");
    return w && *w ? w : "60";
}

static int read_frames(const char *path, hil_run_t *r)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return -1;
    int cap = 4096;
    r->frames = malloc(sizeof *r->frames * (size_t)cap);
    char line[512];
    while (fgets(line, sizeof line, fp)) {
        if (line[0] == '#') continue;
        if (r->n_frames == cap) {
            cap *= 2;
            r->frames = realloc(r->frames, sizeof *r->frames * (size_t)cap);
        }
        hil_frame_t *f = &r->frames[r->n_frames];
        memset(f, 0, sizeof *f);
        char data[32], kind[16];
        unsigned id;
        if (sscanf(line, "%lf %d %x %d %31s %15s", &f->t, &f->bus, &id, &f->len, data, kind) != 6) continue;
        f->id = (int)id;
        f->joint = -1;
        if (strcmp(kind, "cmd") == 0) {
            f->kind = 'c';
            const char *p = strstr(line, " cmd ");
            if (sscanf(p, " cmd %d %lf %lf %lf %lf %lf", &f->joint, &f->q, &f->qd, &f->kp, &f->kd, &f->tau) != 6) continue;
        } else if (strcmp(kind, "special") == 0) {
            f->kind = strstr(line, "enter") ? 'e' : strstr(line, "exit") ? 'x' : 'z';
        } else if (strcmp(kind, "fault") == 0) {
            f->kind = 'f';
            const char *p = strstr(line, " fault ");
            if (sscanf(p, " fault %d %11s", &f->joint, f->fault) != 2) continue;
        } else {
            f->kind = 'r';
        }
        r->n_frames++;
    }
    fclose(fp);
    return 0;
}

static int read_numbers(char *line, double *v, int max)
{
    int k = 0;
    char *save = NULL;
    for (char *w = strtok_r(line, " \t\n", &save); w && k < max; w = strtok_r(NULL, " \t\n", &save)) v[k++] = strtod(w, NULL);
    return k;
}

static int read_states(const char *path, hil_run_t *r)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return -1;
    int cap = 4096;
    r->states = malloc(sizeof *r->states * (size_t)cap);
    char line[2048];
    double v[3 * HIL_MAX_J + 2];
    while (fgets(line, sizeof line, fp)) {
        if (line[0] == '#') continue;
        if (read_numbers(line, v, 3 * HIL_MAX_J + 2) != 3 * r->n + 2) continue;
        if (r->n_states == cap) {
            cap *= 2;
            r->states = realloc(r->states, sizeof *r->states * (size_t)cap);
        }
        hil_state_t *s = &r->states[r->n_states++];
        s->t = v[0];
        for (int j = 0; j < r->n; j++) {
            s->q[j] = v[1 + j];
            s->qd[j] = v[1 + r->n + j];
            s->tau[j] = v[1 + 2 * r->n + j];
        }
        s->motor_on = (unsigned)v[1 + 3 * r->n];
    }
    fclose(fp);
    return 0;
}

static int read_record(const char *path, hil_run_t *r)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return -1;
    int cap = 4096;
    r->rec = malloc(sizeof *r->rec * (size_t)cap);
    char line[2048];
    double v[3 * HIL_MAX_J + 2];
    while (fgets(line, sizeof line, fp)) {
        if (line[0] == '#') continue;
        if (read_numbers(line, v, 3 * HIL_MAX_J + 2) != 3 * r->n + 2) continue;
        if (r->n_rec == cap) {
            cap *= 2;
            r->rec = realloc(r->rec, sizeof *r->rec * (size_t)cap);
        }
        hil_rec_t *s = &r->rec[r->n_rec++];
        s->t = v[0];
        s->state = (int)v[1];
        for (int j = 0; j < r->n; j++) {
            s->q[j] = v[2 + j];
            s->q_des[j] = v[2 + r->n + j];
            s->tau[j] = v[2 + 2 * r->n + j];
        }
    }
    fclose(fp);
    return 0;
}

int hil_run(const hil_spec_t *spec, int n_joints, hil_run_t *r)
{
    memset(r, 0, sizeof *r);
    r->n = n_joints;
    snprintf(r->dir, sizeof r->dir, "%s", workdir());
    char conf[600], frames[600], trace[600], rec[600], sim_log[600], ctl_log[600], dur[32];
    snprintf(conf, sizeof conf, "%s/hil-%s.conf", r->dir, spec->name);
    snprintf(frames, sizeof frames, "%s/hil-%s.frames", r->dir, spec->name);
    snprintf(trace, sizeof trace, "%s/hil-%s.trace", r->dir, spec->name);
    snprintf(rec, sizeof rec, "%s/hil-%s.rec", r->dir, spec->name);
    snprintf(sim_log, sizeof sim_log, "%s/hil-%s.sim.log", r->dir, spec->name);
    snprintf(ctl_log, sizeof ctl_log, "%s/hil-%s.ctl.log", r->dir, spec->name);
    snprintf(dur, sizeof dur, "%g", spec->duration_s);
    FILE *fp = fopen(conf, "w");
    if (!fp) {
        fprintf(stderr, "hil: %s: %s\n", conf, strerror(errno));
        return -1;
    }
    fputs(spec->config, fp);
    fclose(fp);

    char sim_bin[600], ctl_bin[600], clock[96], pidfile[600];
    snprintf(sim_bin, sizeof sim_bin, "%s/rtd-sim", bindir());
    snprintf(ctl_bin, sizeof ctl_bin, "%s/%s", bindir(), spec->fault_injection ? "rtd-ctl-fi" : "rtd-ctl");
    snprintf(clock, sizeof clock, "@rtd-hil-%d-%s", (int)getpid(), spec->name);
    snprintf(pidfile, sizeof pidfile, "%s/hil-%s.ctl.pid", r->dir, spec->name);
    char coast[32];
    snprintf(coast, sizeof coast, "%g", spec->coast_s);
    /* under load (spec->busy) both programs run without a real-time priority, so that the busy
     * processes really compete with them */
    const char *sargv[64] = { sim_bin, "--config", conf, "--lockstep", "--clock", clock, "--watchdog", watchdog_s(),
                              "--log", frames, "--trace", trace, "--coast", coast, "--priority", "70" };
    int k = spec->busy ? 14 : 16;
    for (int i = 0; i < HIL_MAX_AT && spec->at[i] && k < 60; i++) {
        sargv[k++] = "--at";
        sargv[k++] = spec->at[i];
    }
    for (int i = 0; spec->sim_args && spec->sim_args[i] && k < 62; i++) sargv[k++] = spec->sim_args[i];
    sargv[k] = NULL;
    const char *cargv[64] = { ctl_bin, "--config", conf, "--duration", dur, "--record", rec, "--lockstep", "--clock", clock,
                              "--watchdog", watchdog_s(), "--no-rt" };
    k = spec->busy ? 13 : 12;
    for (int i = 0; spec->ctl_args && spec->ctl_args[i] && k < 62; i++) cargv[k++] = spec->ctl_args[i];
    cargv[k] = NULL;

    /* a loaded host: busy processes compete with both programs for the whole run */
    pid_t busy[16];
    const int n_busy = spec->busy < 16 ? spec->busy : 16;
    for (int b = 0; b < n_busy; b++) {
        busy[b] = fork();
        if (busy[b] == 0) {
            execl("/bin/sh", "sh", "-c", "while :; do :; done", (char *)NULL);
            _exit(127);
        }
    }
    setenv("RTD_HIL_DIR", r->dir, 1); /* for the events' commands */
    setenv("RTD_HIL_CTL_PIDFILE", pidfile, 1);
    unlink(pidfile);
    const pid_t sim = spawn((char *const *)sargv, sim_log, NULL);
    const pid_t ctl = spawn((char *const *)cargv, ctl_log, pidfile);
    r->ctl_status = wait_for(ctl);
    r->sim_status = wait_for(sim); /* it ends when the controller closes the clock (and --coast) */
    for (int b = 0; b < n_busy; b++) {
        kill(busy[b], SIGKILL);
        waitpid(busy[b], NULL, 0);
    }
    if (spec->shell_undo && system(spec->shell_undo) != 0) fprintf(stderr, "hil: '%s' failed\n", spec->shell_undo);
    if (read_frames(frames, r) || read_states(trace, r)) {
        copy_out(sim_log);
        copy_out(ctl_log);
        fprintf(stderr, "hil: %s: no frame log or trace (see %s, %s)\n", spec->name, sim_log, ctl_log);
        return -1;
    }
    read_record(rec, r); /* absent when the controller was killed */
    snprintf(r->frames_path, sizeof r->frames_path, "%s", frames);
    snprintf(r->trace_path, sizeof r->trace_path, "%s", trace);
    snprintf(r->rec_path, sizeof r->rec_path, "%s", rec);
    FILE *lf = fopen(ctl_log, "r");
    r->ctl_text = calloc(1, 1 << 20);
    if (lf) {
        const size_t got = fread(r->ctl_text, 1, (1 << 20) - 1, lf);
        r->ctl_text[got] = '\0';
        fclose(lf);
    }
    const char *const files[] = { conf, frames, trace, rec, sim_log, ctl_log };
    for (unsigned i = 0; i < sizeof files / sizeof files[0]; i++) copy_out(files[i]);
    return 0;
}

void hil_free(hil_run_t *r)
{
    free(r->frames);
    free(r->states);
    free(r->rec);
    free(r->ctl_text);
    memset(r, 0, sizeof *r);
}
