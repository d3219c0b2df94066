/*
 * bench_serve_py.c - serve_python_rtf: the real-time factor of the reference
 * scenario (bench_scenario.c: the bench's world with one MARIE cart, its
 * 24-transducer ring and 361-beam laser, physics at 1 kHz, log at 50 Hz,
 * sensors.jsonl written) driven by a 10 Hz controller in Python, a module
 * process of its own that the run starts and serves in lockstep
 * (docs/protocol.md, docs/python.md). Each tick carries the cart's pose,
 * state, events and the laser's scan (361 beams: ranges, intensities,
 * angles); the controller takes the nearest return and gives the reference
 * scenario's circle again (0.5 m/s, curvature 1/3 m). The figure is the median of three runs of
 * 30 s times --seconds (at least 1 s), each in a child process: the run's
 * real-time factor, which counts the module's ticks and replies and not
 * its start.
 *
 * The interpreter is $MARIE_PYTHON, else python3 on PATH; it must import
 * zmq (python3-zmq) and the marie package (pip install ./python, or
 * PYTHONPATH naming the source's python/). When it cannot, the figure is
 * skipped with a note and stays NAN.
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench_priv.h"
#include "cmd_priv.h"
#include "sim.h"

#define PY_RUNS 3
#define PY_DURATION 30.0 /* s simulated per run and second of the budget */

/* The controller, written into the scratch folder. */
static const char controller[] =
    "import math\n"
    "import marie\n"
    "with marie.connect(subscribe=['pose', 'status', 'events', 'sensors'],\n"
    "                   sensors=['laser']) as m:\n"
    "    for tick in m.ticks():\n"
    "        laser = tick.sensors.get('laser')\n"
    "        nearest = min(laser.ranges) if laser is not None and len(laser.ranges) else math.inf\n"
    "        v = 0.5 if nearest > 0.5 else 0.1\n"
    "        m.bicycle(length=1000, velocity=v, acceleration=0.25, curvature=1 / 3)\n";

/* The interpreter to use: $MARIE_PYTHON or python3; 0 when it imports zmq
   and marie. */
static int find_python(const char **python)
{
    const char *p = getenv("MARIE_PYTHON");
    *python = p && *p ? p : "python3";
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
            _exit(127);
        execlp(*python, *python, "-c", "import zmq, marie", (char *)NULL);
        _exit(127);
    }
    int status;
    if (waitpid(pid, &status, 0) < 0)
        return -1;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

/* True when s can go between double quotes of YAML as it is. */
static bool quotable(const char *s)
{
    return !strpbrk(s, "\"\\\n\r");
}

/* The scenario and the controller in dir. 0, or -1. */
static int write_files(const char *dir, const char *world, const char *python, double duration)
{
    if (!quotable(world) || !quotable(python)) {
        fprintf(stderr, "bench: serve_python_rtf: a quote, backslash or line end in the world's "
                        "or the interpreter's path\n");
        return -1;
    }
    char path[4200];
    snprintf(path, sizeof path, "%s/controller.py", dir);
    FILE *f = fopen(path, "w");
    if (!f || fputs(controller, f) == EOF || fclose(f))
        return -1;
    snprintf(path, sizeof path, "%s/scenario.yaml", dir);
    if (!(f = fopen(path, "w")))
        return -1;
    /* The robot is the world's first, as the reference scenario's (the
       child keeps that one only). */
    fprintf(f,
            "world: \"%s\"\n"
            "duration: %g\n"
            "seed: 1\n"
            "log: {rate: 50}\n"
            "sensors: {log: true}\n"
            "modules:\n"
            "  - name: controller\n"
            "    command: [\"%s\", \"%s/controller.py\"]\n"
            "    rate: 10\n"
            "    timeout: 60\n",
            world, duration, python, dir);
    return fclose(f) ? -1 : 0;
}

/* One run in a child process: its real-time factor through the pipe. */
static int run_child(const char *dir, double *rtf)
{
    int fd[2];
    if (pipe(fd))
        return -1;
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        close(fd[0]);
        double v = NAN;
        char err[4096], path[4200], out[4200];
        snprintf(path, sizeof path, "%s/scenario.yaml", dir);
        snprintf(out, sizeof out, "%s/out", dir);
        sim_scenario sc;
        world_db w = {0};
        if (sim_scenario_load(path, &sc, err, sizeof err)) {
            fprintf(stderr, "bench: %s\n", err);
            _exit(3);
        }
        int rc = sim_scenario_load_world(&sc, &w, err, sizeof err);
        int nrobots = w.nrobots;
        if (!rc) {
            w.nrobots = 1; /* one cart, as the reference scenario */
            rc = sim_scenario_bind(&sc, &w, err, sizeof err);
        }
        if (!rc) {
            sim_run_def def = sim_run_default_def();
            def.out_dir = out;
            def.force = true;
            sim_run_result res;
            rc = cmd_serve_run(&sc, &w, &def, false, &res, err, sizeof err);
            v = res.real_time_factor;
        }
        if (rc)
            fprintf(stderr, "bench: %s\n", err);
        w.nrobots = nrobots;
        world_free(&w);
        sim_scenario_free(&sc);
        if (write(fd[1], &v, sizeof v) != (ssize_t)sizeof v)
            _exit(3);
        _exit(rc ? 3 : 0);
    }
    close(fd[1]);
    double v = NAN;
    ssize_t got = read(fd[0], &v, sizeof v);
    close(fd[0]);
    int status;
    if (waitpid(pid, &status, 0) < 0 || got != (ssize_t)sizeof v || !WIFEXITED(status) ||
        WEXITSTATUS(status))
        return -1;
    *rtf = v;
    return 0;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int bench_serve_py(bench_report *r)
{
    const char *python;
    if (find_python(&python)) {
        fprintf(stderr,
                "bench: serve_python_rtf skipped: %s cannot import zmq and marie "
                "(python3-zmq; pip install ./python; MARIE_PYTHON names the "
                "interpreter)\n",
                python);
        return 0;
    }
    char dir[] = "/tmp/marie-bench-py-XXXXXX";
    if (!mkdtemp(dir)) {
        fprintf(stderr, "bench: no scratch folder: %s\n", strerror(errno));
        return -1;
    }
    int rc = write_files(dir, r->world, python, fmax(1.0, PY_DURATION * r->seconds));
    double v[PY_RUNS];
    for (int i = 0; i < PY_RUNS && !rc; i++)
        rc = run_child(dir, &v[i]);
    char cmdline[256];
    snprintf(cmdline, sizeof cmdline, "rm -rf '%s'", dir);
    if (system(cmdline))
        fprintf(stderr, "bench: could not remove %s\n", dir);
    if (rc)
        return -1;
    qsort(v, PY_RUNS, sizeof *v, by_value);
    r->serve_python_rtf = v[PY_RUNS / 2];
    return 0;
}
