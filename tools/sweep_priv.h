/*
 * sweep_priv.h - `marie sweep` and `marie study`: a plan of runs (a base
 * scenario and the overrides of each run), its execution as separate
 * `marie run` processes on any engine, and the tables and plots gathered
 * from whatever runs are complete (docs/sweep.md).
 */
#ifndef MARIE_TOOLS_SWEEP_PRIV_H
#define MARIE_TOOLS_SWEEP_PRIV_H

#include <stdbool.h>
#include <stddef.h>

/* Axes, metrics and contact-sheet times at most; runs at most. */
#define SWEEP_MAX_AXES 32
#define SWEEP_MAX_METRICS 64
#define SWEEP_MAX_TIMES 16
#define SWEEP_MAX_RUNS 100000
/* Characters of one value, axis or metric name. */
#define SWEEP_TEXT 256

/* The runs of a sweep: run i sets axis a to value[i * naxes + a]. */
typedef struct sweep_plan {
    char source[4300];   /* the sweep file, for messages */
    char scenario[4096]; /* the base scenario, absolute */
    int naxes;
    char axis[SWEEP_MAX_AXES][SWEEP_TEXT]; /* dotted paths of the scenario */
    int axis_at[SWEEP_MAX_AXES][2];        /* line, column in the sweep file */
    int nruns;
    char (*value)[SWEEP_TEXT]; /* nruns x naxes */
    int nmetrics;
    char metric[SWEEP_MAX_METRICS][SWEEP_TEXT];
    int metric_at[SWEEP_MAX_METRICS][2];
    int ntimes; /* contact sheet: frames at these times (s) */
    double times[SWEEP_MAX_TIMES];
    int nextra; /* overrides of every run, before the axes' */
    char extra[SWEEP_MAX_AXES][SWEEP_TEXT];
} sweep_plan;

/* Reads a sweep file (docs/sweep.md). 0, or -1 with "FILE:LINE:COL: message". */
int sweep_plan_load(const char *path, sweep_plan *p, char *err, size_t errlen);

/* Adds a run (values: naxes texts); -1 when out of memory or too many. */
int sweep_plan_add(sweep_plan *p, const char *const *values, char *err, size_t errlen);

void sweep_plan_free(sweep_plan *p);

/*
 * Checks every run before any starts: its scenario with its overrides
 * loaded and bound to its world (what `marie run --dry-run` checks) and
 * every metric's name. -1 with the message naming the run and the override.
 */
int sweep_plan_check(const sweep_plan *p, char *err, size_t errlen);

/* The overrides of run i as "PATH=VALUE" into set[] (nextra + naxes of
   them at most, SWEEP_TEXT * 2 each; an axis whose value is empty is left
   as the scenario has it); returns their count. */
int sweep_run_sets(const sweep_plan *p, int i, char (*set)[2 * SWEEP_TEXT]);

/*
 * DIR/sweep-plan.tsv: the plan, written when a sweep starts and read by
 * --collect. A folder holding another plan is refused (its results are
 * never overwritten). 0, or -1 with a message.
 */
int sweep_plan_save(const sweep_plan *p, const char *dir, char *err, size_t errlen);
int sweep_plan_read(const char *dir, sweep_plan *p, char *err, size_t errlen);

/* What a run's folder says: completed, failed, interrupted, running, missing. */
typedef enum sweep_status {
    SWEEP_MISSING,
    SWEEP_RUNNING,
    SWEEP_COMPLETED,
    SWEEP_FAILED,
    SWEEP_INTERRUPTED,
} sweep_status;
const char *sweep_status_name(sweep_status st);
sweep_status sweep_run_status(const char *dir, int i);

/* DIR/runs/NNNN (four digits, more past 9999). */
void sweep_run_dir(const char *dir, int i, char *out, size_t len);

/* How runs are carried out. */
typedef struct sweep_exec {
    int jobs;           /* at once */
    int shard, nshards; /* this process runs the runs i with i % nshards == shard */
    bool progress;      /* a progress bar on stderr */
    bool quiet;         /* no closing line */
    bool frames;        /* let runs write frames (--no-frames otherwise) */
} sweep_exec;

/*
 * Runs what is missing of the plan's runs in DIR/runs/ (a run whose
 * summary.json says completed is not run again), `jobs` at once, each a
 * `marie run` process. Returns the number of runs that failed, or -1 (err)
 * if a run could not be started; *stopped is set when interrupted.
 */
int sweep_execute(const sweep_plan *p, const char *dir, const sweep_exec *ex, bool *stopped,
                  char *err, size_t errlen);

/* The shell command of run i (its output into DIR/logs/NNNN.txt). */
int sweep_command(const sweep_plan *p, const char *dir, int i, bool frames, char *out, size_t len);

/*
 * DIR/results.csv (index, each axis, each metric, status, error) in index
 * order from the runs' outputs, the plots of each metric against each axis
 * (DIR/plots/), and the contact sheet (DIR/contact_sheet.png) when the runs
 * wrote frames (at the plan's times, or the first, middle and last frame).
 * 0, or -1 with a message.
 */
int sweep_collect(const sweep_plan *p, const char *dir, int *complete, char *err, size_t errlen);

/* Metric m of run folder rundir: 0 with *v, or -1 when the run has none. */
int sweep_metric(const char *rundir, const char *metric, double *v);

/* True for a metric name marie knows (ROBOT.thing or a summary key). */
bool sweep_metric_known(const char *metric, const char *const *robots, int nrobots, char *why,
                        size_t len);

/* A scatter plot of y against x into png (cairo); -1 on failure. */
int sweep_plot(const char *png, const char *xlabel, const char *ylabel, int n, const double *x,
               const double *y, const bool *ok, char *err, size_t errlen);

#endif
