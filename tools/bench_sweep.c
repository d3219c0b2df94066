/*
 * bench_sweep.c - what `marie sweep` costs beyond its runs, and what a
 * second job gains (docs/sweep.md, "Speed").
 *
 * sweep_overhead: a sweep of four 1-second runs (one cart of the bench's
 * world driving a circle, all outputs but frames, as long a simulated time
 * as takes one second of wall clock on this machine) with --jobs 1, per run,
 * over one `marie run` of the same scenario started as a process of its
 * own, minus 1: the checks of every run before any starts, the plan, the
 * fork and exec, results.csv and the plots. In CPU time of the processes
 * (user and system), the least of three tries: the wall clock of a shared
 * machine says more of its other users than of the sweep.
 *
 * sweep_jobs_speedup: the runs per hour of --jobs 2 over those of --jobs 1,
 * the same four runs, in wall time, the best of three tries each.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench_priv.h"

#define RUNS 4

static double timed(const char *const *argv);

/* CPU time (user and system) of the children waited for so far, s. */
static double children_cpu(void)
{
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
           1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/* Runs the program with argv (stdout and stderr to /dev/null); its wall
   time or NAN, and the CPU time of it and its children into *cpu. */
static double timed_cpu(const char *const *argv, double *cpu)
{
    double c0 = children_cpu(), t = timed(argv);
    *cpu = children_cpu() - c0;
    return t;
}

static double timed(const char *const *argv)
{
    double t0 = bench_now();
    pid_t pid = fork();
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
            _exit(127);
        execv("/proc/self/exe", (char *const *)argv);
        _exit(127);
    }
    int st = 0;
    if (pid < 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st))
        return NAN;
    return bench_now() - t0;
}

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    int bad = fputs(text, f) < 0;
    return fclose(f) || bad ? -1 : 0;
}

static void remove_tree(const char *dir)
{
    pid_t pid = fork();
    if (pid == 0) {
        execlp("rm", "rm", "-rf", "--", dir, (char *)NULL);
        _exit(127);
    }
    if (pid > 0)
        waitpid(pid, NULL, 0);
}

int bench_sweep(bench_report *r)
{
    char err[2048], dir[] = "/tmp/marie-bench-sweep-XXXXXX", world[4096];
    world_db w = {0};
    if (!realpath(r->world, world) || world_load(world, &w, err, sizeof err) || !w.nrobots) {
        fprintf(stderr, "bench sweep: %s\n", r->world);
        world_free(&w);
        return -1;
    }
    if (!mkdtemp(dir)) {
        world_free(&w);
        return -1;
    }
    char scen[4200], sweep[4200], text[8192], out[4300];
    snprintf(scen, sizeof scen, "%s/one.yaml", dir);
    snprintf(sweep, sizeof sweep, "%s/sweep.yaml", dir);
    /* A run of about one second of wall clock: its duration from a first try. */
    int rc = 0;
    double duration = 5;
    for (int k = 0; k < 2 && !rc; k++) {
        snprintf(text, sizeof text,
                 "world: %s\nduration: %.3f\nrobots:\n  %s:\n    script:\n"
                 "      - {at: 0, bicycle: {length: 1000, velocity: 0.5, acceleration: 0.25, "
                 "curvature: 0.2}}\n",
                 world, duration, w.robots[0].name);
        rc = write_file(scen, text);
        if (k == 0 && !rc) {
            snprintf(out, sizeof out, "%s/calibrate", dir);
            const char *argv[] = {"marie", "run", scen, "--out", out, "--quiet", NULL};
            double cpu, t = timed_cpu(argv, &cpu);
            rc = !(t > 0 && cpu > 0);
            duration = rc ? 1 : fmin(600, fmax(0.5, duration / cpu));
        }
    }
    snprintf(text, sizeof text,
             "scenario: one.yaml\naxes:\n  seed: {range: [1, %d]}\nmetrics: [%s.distance]\n", RUNS,
             w.robots[0].name);
    rc = rc || write_file(sweep, text);
    r->sweep_run_s = duration;
    world_free(&w);
    /* The overhead in CPU time (a shared machine's wall clock says more of
       its other users than of the sweep); the speed-up in wall time. */
    double direct = INFINITY, one = INFINITY, one_wall = INFINITY, two = INFINITY;
    for (int k = 0; k < 3 && !rc; k++) {
        double sum = 0, cpu;
        for (int i = 0; i < RUNS; i++) {
            snprintf(out, sizeof out, "%s/direct-%d-%d", dir, k, i);
            const char *argv[] = {"marie", "run", scen, "--out", out, "--quiet", NULL};
            rc |= !(timed_cpu(argv, &cpu) > 0);
            sum += cpu;
        }
        direct = fmin(direct, sum / RUNS);
        snprintf(out, sizeof out, "%s/jobs1-%d", dir, k);
        const char *a1[] = {"marie", "sweep", sweep, "--out", out, "--jobs", "1", "--quiet", NULL};
        double w1 = timed_cpu(a1, &cpu);
        rc |= !(w1 > 0);
        one = fmin(one, cpu / RUNS);
        one_wall = fmin(one_wall, w1 / RUNS);
        snprintf(out, sizeof out, "%s/jobs2-%d", dir, k);
        const char *a2[] = {"marie", "sweep", sweep, "--out", out, "--jobs", "2", "--quiet", NULL};
        double w2 = timed_cpu(a2, &cpu);
        rc |= !(w2 > 0);
        two = fmin(two, w2 / RUNS);
    }
    remove_tree(dir);
    if (rc || !isfinite(direct) || !isfinite(one) || !isfinite(two))
        return -1;
    r->sweep_overhead = one / direct - 1;
    r->sweep_jobs_speedup = one_wall / two;
    return 0;
}
