/*
 * bench_scenario.c - the real-time factor of the reference scenario:
 * worlds/hall.yaml with one MARIE cart (24-transducer sonar ring, 361-beam
 * laser at 10 Hz, its detectors) driving a circle, physics at 1 kHz, logging
 * at 50 Hz, all outputs written; once without frames and once with 640x480
 * frames at 10 Hz. Each figure is the median of five runs, each in a child
 * process, so that its peak memory is its own.
 *
 * api_step_overhead: the same scenario's instance stepped through the API,
 * one sim_step() per physics step, over the instance's own loop (one
 * sim_advance_to() per 50 ms, as `marie run` does), both without writers,
 * in CPU time of this thread, alternated five times in one process.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "sim.h"
#include "bench_priv.h"

/* What the child sends back through the pipe. */
typedef struct child_result {
    double rtf;
    int rc;
} child_result;

static int run_child(const char *world, double duration, bool frames, double *rtf,
                     double *rss_mb)
{
    int fd[2];
    if (pipe(fd))
        return -1;
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        close(fd[0]);
        child_result cr = {.rtf = NAN, .rc = 3};
        char err[2048], dir[] = "/tmp/marie-bench-XXXXXX";
        world_db w = {0};
        if (!mkdtemp(dir) || world_load(world, &w, err, sizeof err)) {
            fprintf(stderr, "bench: %s\n", err);
        } else {
            int nrobots = w.nrobots;
            w.nrobots = 1; /* the reference scenario has one cart */
            sim_command cmd = {.on = SIM_ON_TIME, .at = 0, .kind = SIM_CMD_BICYCLE,
                               .length = 1000, .velocity = 0.5, .acceleration = 0.25,
                               .curvature = 1.0 / 3.0};
            sim_robot_script rs = {.robot = 0, .ncommands = 1, .commands = &cmd,
                                   .plant = plant_override_none()};
            snprintf(rs.name, sizeof rs.name, "%s", w.robots[0].name);
            sim_scenario sc = {.duration = duration, .seed = 1, .physics_rate = 1000,
                               .log_rate = 50, .sensors_log = true, .nrobots = 1,
                               .robots = &rs};
            snprintf(sc.path, sizeof sc.path, "%s", "(reference scenario)");
            snprintf(sc.world, sizeof sc.world, "%s", world);
            sc.frames.enabled = frames;
            sc.frames.rate = 10;
            sc.frames.width = 640;
            sc.frames.height = 480;
            snprintf(sc.frames.view, sizeof sc.frames.view, "chase");
            snprintf(sc.frames.gl, sizeof sc.frames.gl, "osmesa");
            sim_run_def def = sim_run_default_def();
            def.out_dir = dir;
            def.force = true;
            sim_run_result res;
            cr.rc = sim_run(&sc, &w, &def, &res, err, sizeof err);
            if (cr.rc)
                fprintf(stderr, "bench: %s\n", err);
            cr.rtf = res.real_time_factor;
            w.nrobots = nrobots;
            world_free(&w);
            char cmdline[256];
            snprintf(cmdline, sizeof cmdline, "rm -rf '%s'", dir);
            if (system(cmdline))
                fprintf(stderr, "bench: could not remove %s\n", dir);
        }
        if (write(fd[1], &cr, sizeof cr) != (ssize_t)sizeof cr)
            _exit(3);
        _exit(cr.rc ? 3 : 0);
    }
    close(fd[1]);
    child_result cr = {.rtf = NAN, .rc = 3};
    ssize_t got = read(fd[0], &cr, sizeof cr);
    close(fd[0]);
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) < 0 || got != (ssize_t)sizeof cr || cr.rc)
        return -1;
    *rtf = cr.rtf;
    if (rss_mb)
        *rss_mb = (double)ru.ru_maxrss / 1024.0;
    return 0;
}

/* Runs of each kind: the figure is their median. */
#define RUNS 5

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/*
 * The median real-time factor of RUNS runs of `duration` simulated seconds
 * each, and the largest peak memory among them. A shared or virtual machine
 * runs the same instructions at speeds that differ by a third from one
 * second to the next; the median of short runs says what the program does
 * where one long run says what the machine did.
 */
static int median_of_runs(const char *world, double duration, bool frames, double *rtf,
                          double *rss_mb)
{
    double v[RUNS], peak = 0.0;
    for (int i = 0; i < RUNS; i++) {
        double mb = 0.0;
        if (run_child(world, duration, frames, &v[i], &mb))
            return -1;
        peak = fmax(peak, mb);
    }
    qsort(v, RUNS, sizeof *v, by_value);
    *rtf = v[RUNS / 2];
    if (rss_mb)
        *rss_mb = peak;
    return 0;
}


/* CPU time of the calling thread, s: what the instance costs, whatever else
   the machine runs meanwhile. */
static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU seconds to simulate `duration` s of the reference scenario, stepped
   one physics step at a time (api) or 50 ms at a time. NAN on failure. */
static double api_run(const world_db *w, const sim_scenario *sc, bool api)
{
    char err[1024];
    sim_instance *s = NULL;
    if (sim_create(w, sc, NULL, &s, err, sizeof err)) {
        fprintf(stderr, "bench: %s\n", err);
        return NAN;
    }
    double t0 = thread_cpu();
    sim_status st = SIM_OK;
    if (api) {
        while (!st && sim_time(s) < sc->duration - 1e-9)
            st = sim_step(s);
    } else {
        for (int k = 1; !st && k <= (int)llround(sc->duration * 20); k++)
            st = sim_advance_to(s, k / 20.0);
    }
    double t = thread_cpu() - t0;
    sim_destroy(s);
    return st ? NAN : t;
}

static int bench_api(bench_report *r)
{
    char err[2048];
    world_db w = {0};
    if (world_load(r->world, &w, err, sizeof err)) {
        fprintf(stderr, "bench: %s\n", err);
        return -1;
    }
    int nrobots = w.nrobots;
    w.nrobots = 1;
    sim_command cmd = {.on = SIM_ON_TIME, .at = 0, .kind = SIM_CMD_BICYCLE, .length = 1000,
                       .velocity = 0.5, .acceleration = 0.25, .curvature = 1.0 / 3.0};
    sim_robot_script rs = {.robot = 0, .ncommands = 1, .commands = &cmd,
                           .plant = plant_override_none()};
    snprintf(rs.name, sizeof rs.name, "%s", w.robots[0].name);
    sim_scenario sc = {.duration = fmax(2.0, 3.0 * r->seconds), .seed = 1,
                       .physics_rate = 1000, .log_rate = 50, .nrobots = 1, .robots = &rs};
    double ratio[RUNS];
    int rc = 0;
    for (int i = 0; i < RUNS && !rc; i++) {
        double loop = api_run(&w, &sc, false), api = api_run(&w, &sc, true);
        ratio[i] = api / loop;
        rc = isfinite(ratio[i]) ? 0 : -1;
    }
    if (!rc) {
        qsort(ratio, RUNS, sizeof *ratio, by_value);
        r->api_step_overhead = ratio[RUNS / 2];
    }
    w.nrobots = nrobots;
    world_free(&w);
    return rc;
}

int bench_scenario(bench_report *r)
{
    int rc = 0;
    rc |= median_of_runs(r->world, fmax(10.0, 12.0 * r->seconds), false, &r->scenario_rtf,
                         &r->peak_rss_mb);
    rc |= median_of_runs(r->world, fmax(4.0, 4.0 * r->seconds), true, &r->scenario_rtf_frames,
                         NULL);
    rc |= bench_api(r);
    return rc;
}
