/*
 * sweep_exec.c - the runs of a sweep as `marie run` processes: the plan
 * kept in the sweep's folder, what each run's folder says, the command of
 * each run (for GNU parallel, xargs, Slurm), and the local engine, N runs at
 * once with a progress bar, resumable (docs/sweep.md).
 */
#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "sweep_priv.h"

#define PLAN_FILE "sweep-plan.tsv"
#define PLAN_MAGIC "# marie sweep plan 1"

/* --- the plan in the folder ----------------------------------------------------------- */

/* The plan as text, malloc'd. */
static char *plan_text(const sweep_plan *p)
{
    size_t cap = 65536 + (size_t)p->nruns * (size_t)(p->naxes + 1) * (SWEEP_TEXT + 1), n = 0;
    char *t = malloc(cap);
    if (!t)
        return NULL;
#define PUT(...) (n += (size_t)snprintf(t + n, cap - n, __VA_ARGS__))
    PUT("%s\nscenario\t%s\n", PLAN_MAGIC, p->scenario);
    for (int k = 0; k < p->nextra; k++)
        PUT("set\t%s\n", p->extra[k]);
    for (int a = 0; a < p->naxes; a++)
        PUT("axis\t%s\n", p->axis[a]);
    for (int m = 0; m < p->nmetrics; m++)
        PUT("metric\t%s\n", p->metric[m]);
    for (int k = 0; k < p->ntimes; k++)
        PUT("time\t%.17g\n", p->times[k]);
    for (int i = 0; i < p->nruns; i++) {
        PUT("run");
        for (int a = 0; a < p->naxes; a++)
            PUT("\t%s", p->value[(size_t)i * (size_t)p->naxes + (size_t)a]);
        PUT("\n");
    }
#undef PUT
    return t;
}

static char *read_whole(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 65536, n = 0, got;
    char *t = malloc(cap + 1);
    while (t && (got = fread(t + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            char *g = realloc(t, 2 * cap + 1);
            if (!g) {
                free(t);
                t = NULL;
            }
            t = g;
            cap *= 2;
        }
    }
    fclose(f);
    if (t)
        t[n] = '\0';
    return t;
}

static int make_dir(const char *path, char *err, size_t errlen)
{
    if (mkdir(path, 0777) && errno != EEXIST) {
        snprintf(err, errlen, "%s: cannot create the folder: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

int sweep_plan_save(const sweep_plan *p, const char *dir, char *err, size_t errlen)
{
    char path[4200], sub[4200];
    if (make_dir(dir, err, errlen))
        return -1;
    snprintf(sub, sizeof sub, "%s/runs", dir);
    if (make_dir(sub, err, errlen))
        return -1;
    snprintf(sub, sizeof sub, "%s/logs", dir);
    if (make_dir(sub, err, errlen))
        return -1;
    char *text = plan_text(p);
    if (!text) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    snprintf(path, sizeof path, "%s/%s", dir, PLAN_FILE);
    char *old = read_whole(path);
    int rc = 0;
    if (old) {
        /* The same sweep resumes; another is refused, its results kept. */
        if (strcmp(old, text)) {
            snprintf(err, errlen,
                     "%s: the folder holds another sweep (its %s differs from "
                     "this one's); choose another --out",
                     dir, PLAN_FILE);
            rc = -1;
        }
    } else {
        FILE *f = fopen(path, "wb");
        if (!f || fputs(text, f) < 0 || fclose(f)) {
            snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
            rc = -1;
        }
    }
    free(old);
    free(text);
    return rc;
}

/* The fields of one line, split at tabs in place. */
static int fields(char *line, char **f, int max)
{
    int n = 0;
    for (char *s = line; n < max;) {
        f[n++] = s;
        char *tab = strchr(s, '\t');
        if (!tab)
            break;
        *tab = '\0';
        s = tab + 1;
    }
    return n;
}

int sweep_plan_read(const char *dir, sweep_plan *p, char *err, size_t errlen)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, PLAN_FILE);
    memset(p, 0, sizeof *p);
    snprintf(p->source, sizeof p->source, "%s", path);
    char *text = read_whole(path);
    if (!text) {
        snprintf(err, errlen, "%s: cannot read it (%s): is %s the --out of a sweep?", path,
                 strerror(errno), dir);
        return -1;
    }
    int rc = strncmp(text, PLAN_MAGIC "\n", strlen(PLAN_MAGIC) + 1) ? -1 : 0, lineno = 1;
    for (char *line = strchr(text, '\n'); !rc && line && line[1]; lineno++) {
        line++;
        char *end = strchr(line, '\n');
        if (end)
            *end = '\0';
        char *f[SWEEP_MAX_AXES + 2];
        int n = fields(line, f, SWEEP_MAX_AXES + 2);
        if (!strcmp(f[0], "scenario") && n == 2)
            snprintf(p->scenario, sizeof p->scenario, "%s", f[1]);
        else if (!strcmp(f[0], "set") && n == 2 && p->nextra < SWEEP_MAX_AXES)
            snprintf(p->extra[p->nextra++], SWEEP_TEXT, "%s", f[1]);
        else if (!strcmp(f[0], "axis") && n == 2 && p->naxes < SWEEP_MAX_AXES)
            snprintf(p->axis[p->naxes++], SWEEP_TEXT, "%s", f[1]);
        else if (!strcmp(f[0], "metric") && n == 2 && p->nmetrics < SWEEP_MAX_METRICS)
            snprintf(p->metric[p->nmetrics++], SWEEP_TEXT, "%s", f[1]);
        else if (!strcmp(f[0], "time") && n == 2 && p->ntimes < SWEEP_MAX_TIMES)
            p->times[p->ntimes++] = strtod(f[1], NULL);
        else if (!strcmp(f[0], "run") && n == p->naxes + 1)
            rc = sweep_plan_add(p, (const char *const *)f + 1, err, errlen);
        else
            rc = -1;
        line = end;
    }
    if (rc && !err[0])
        snprintf(err, errlen, "%s:%d:1: not a sweep plan written by this marie", path, lineno);
    free(text);
    if (rc)
        sweep_plan_free(p);
    return rc;
}

/* --- what a run's folder says ----------------------------------------------------------- */

void sweep_run_dir(const char *dir, int i, char *out, size_t len)
{
    snprintf(out, len, "%s/runs/%04d", dir, i);
}

const char *sweep_status_name(sweep_status st)
{
    static const char *const names[] = {"missing", "running", "completed", "failed", "interrupted"};
    return names[st];
}

sweep_status sweep_run_status(const char *dir, int i)
{
    char path[4300];
    sweep_run_dir(dir, i, path, sizeof path);
    strncat(path, "/summary.json", sizeof path - strlen(path) - 1);
    json_t *j = json_load_file(path, 0, NULL);
    if (!j)
        return SWEEP_MISSING;
    const char *s = json_string_value(json_object_get(j, "status"));
    sweep_status st = !s                          ? SWEEP_MISSING
                      : !strcmp(s, "completed")   ? SWEEP_COMPLETED
                      : !strcmp(s, "failed")      ? SWEEP_FAILED
                      : !strcmp(s, "interrupted") ? SWEEP_INTERRUPTED
                                                  : SWEEP_RUNNING;
    json_decref(j);
    return st;
}

/* --- commands ---------------------------------------------------------------------- */

/* The program itself, for the runs' commands. */
static const char *self_path(void)
{
    static char self[4096];
    if (!self[0]) {
        ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
        snprintf(self + (n > 0 ? n : 0), sizeof self - (size_t)(n > 0 ? n : 0), "%s",
                 n > 0 ? "" : "marie");
    }
    return self;
}

/* Appends w to out, single-quoted when the shell would read it otherwise. */
static void shell_word(char *out, size_t len, const char *w)
{
    size_t n = strlen(out);
    bool plain = w[0] && strspn(w, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                   "0123456789_-./=:,+") == strlen(w);
    if (n + 1 < len)
        out[n++] = ' ';
    if (!plain && n + 1 < len)
        out[n++] = '\'';
    for (const char *p = w; *p && n + 5 < len; p++) {
        if (!plain && *p == '\'') {
            memcpy(out + n, "'\\''", 4);
            n += 4;
        } else {
            out[n++] = *p;
        }
    }
    if (!plain && n + 1 < len)
        out[n++] = '\'';
    out[n < len ? n : len - 1] = '\0';
}

/* The arguments of run i's `marie run`; the strings live in store. */
static int run_argv(const sweep_plan *p, const char *dir, int i, bool frames, bool force,
                    char (*set)[2 * SWEEP_TEXT], char *rundir, size_t rlen, const char **argv)
{
    int n = 0, ns = sweep_run_sets(p, i, set);
    sweep_run_dir(dir, i, rundir, rlen);
    argv[n++] = self_path();
    argv[n++] = "run";
    argv[n++] = p->scenario;
    argv[n++] = "--out";
    argv[n++] = rundir;
    argv[n++] = "--quiet";
    if (force)
        argv[n++] = "--force";
    if (!frames)
        argv[n++] = "--no-frames";
    for (int k = 0; k < ns; k++) {
        argv[n++] = "--set";
        argv[n++] = set[k];
    }
    argv[n] = NULL;
    return n;
}

int sweep_command(const sweep_plan *p, const char *dir, int i, bool frames, char *out, size_t len)
{
    char set[2 * SWEEP_MAX_AXES][2 * SWEEP_TEXT], rundir[4200], log[4300];
    const char *argv[8 + 4 * SWEEP_MAX_AXES];
    /* --force: a run that an engine starts again replaces what a failed try left. */
    run_argv(p, dir, i, frames, true, set, rundir, sizeof rundir, argv);
    out[0] = '\0';
    for (int k = 0; argv[k]; k++)
        shell_word(out, len, argv[k]);
    memmove(out, out + 1, strlen(out)); /* no leading space */
    snprintf(log, sizeof log, "%s/logs/%04d.txt", dir, i);
    size_t n = strlen(out);
    snprintf(out + n, len - n, " >");
    shell_word(out, len, log);
    n = strlen(out);
    snprintf(out + n, len - n, " 2>&1");
    return strlen(out) + 1 < len ? 0 : -1;
}

/* --- the local engine ------------------------------------------------------------------ */

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Starts run i; its pid, or -1. */
static pid_t start_run(const sweep_plan *p, const char *dir, int i, bool frames,
                       sweep_status before)
{
    char set[2 * SWEEP_MAX_AXES][2 * SWEEP_TEXT], rundir[4200], log[4300];
    const char *argv[8 + 4 * SWEEP_MAX_AXES];
    run_argv(p, dir, i, frames, before != SWEEP_MISSING, set, rundir, sizeof rundir, argv);
    snprintf(log, sizeof log, "%s/logs/%04d.txt", dir, i);
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (fd >= 0) {
            dup2(fd, STDOUT_FILENO);
            dup2(fd, STDERR_FILENO);
        }
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    return pid;
}

static void progress(int done, int total, int failed, double elapsed, int started_here, bool final)
{
    char bar[31];
    int full = total ? (int)(30.0 * done / total + 0.5) : 30;
    for (int k = 0; k < 30; k++)
        bar[k] = k < full ? '#' : '.';
    bar[30] = '\0';
    double eta = started_here > 0 && done < total ? elapsed / started_here * (total - done) : 0;
    fprintf(stderr, "\r[%s] %d/%d runs, %d failed, %.0f s elapsed, ETA %.0f s   %s", bar, done,
            total, failed, elapsed, eta, final ? "\n" : "");
}

int sweep_execute(const sweep_plan *p, const char *dir, const sweep_exec *ex, bool *stopped,
                  char *err, size_t errlen)
{
    int total = 0, done = 0, failed = 0, finished_here = 0, running = 0;
    int *todo = malloc(sizeof *todo * (size_t)(p->nruns ? p->nruns : 1)), ntodo = 0;
    sweep_status *before = malloc(sizeof *before * (size_t)(p->nruns ? p->nruns : 1));
    pid_t *pids = calloc((size_t)(ex->jobs > 0 ? ex->jobs : 1), sizeof *pids);
    int *slot_run = calloc((size_t)(ex->jobs > 0 ? ex->jobs : 1), sizeof *slot_run);
    if (!todo || !before || !pids || !slot_run) {
        free(todo);
        free(before);
        free(pids);
        free(slot_run);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (int i = 0; i < p->nruns; i++) {
        if (i % ex->nshards != ex->shard)
            continue;
        total++;
        before[i] = sweep_run_status(dir, i);
        if (before[i] == SWEEP_COMPLETED)
            done++;
        else
            todo[ntodo++] = i;
    }
    struct sigaction sa = {0}, old_int, old_term;
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    stop_requested = 0;
    double t0 = now_s();
    int next = 0, rc = 0;
    if (ex->progress)
        progress(done, total, failed, 0, 0, false);
    while ((next < ntodo && !stop_requested && !rc) || running) {
        for (int s = 0; s < ex->jobs && next < ntodo && !stop_requested && !rc; s++) {
            if (pids[s])
                continue;
            int i = todo[next++];
            pid_t pid = start_run(p, dir, i, ex->frames, before[i]);
            if (pid < 0) {
                snprintf(err, errlen, "run %04d: cannot start marie run: %s", i, strerror(errno));
                rc = -1;
                break;
            }
            pids[s] = pid;
            slot_run[s] = i;
            running++;
        }
        int status;
        pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) {
            if (errno == EINTR) {
                /* Passed on: a run stops and says so in its summary. */
                for (int s = 0; s < ex->jobs; s++)
                    if (pids[s] && stop_requested)
                        kill(pids[s], SIGTERM);
                continue;
            }
            break;
        }
        for (int s = 0; s < ex->jobs; s++) {
            if (pids[s] != pid)
                continue;
            pids[s] = 0;
            running--;
            sweep_status st = sweep_run_status(dir, slot_run[s]);
            if (st == SWEEP_COMPLETED) {
                done++;
                finished_here++;
            } else if (st != SWEEP_INTERRUPTED && !stop_requested) {
                failed++;
                done++;
                finished_here++;
            }
        }
        if (ex->progress)
            progress(done, total, failed, now_s() - t0, finished_here, false);
    }
    if (ex->progress)
        progress(done, total, failed, now_s() - t0, finished_here, true);
    *stopped = stop_requested != 0;
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    free(todo);
    free(before);
    free(pids);
    free(slot_run);
    return rc ? -1 : failed;
}
