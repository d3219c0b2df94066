/*
 * run_priv.h - pieces of `marie run` private to sim/: the output folder and
 * its files, the path plot.
 */
#ifndef MARIE_SIM_RUN_PRIV_H
#define MARIE_SIM_RUN_PRIV_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "world.h"

/* A growing polyline, m. */
typedef struct sim_path_series {
    int n, cap;
    double *x, *y;
} sim_path_series;

/* Appends a point; -1 when out of memory. */
int sim_path_push(sim_path_series *s, double x, double y);
void sim_path_free(sim_path_series *s);

/* A fault's start or end where its robot truly was, for path.png. */
typedef struct sim_plot_mark {
    int robot;
    double x, y;    /* m */
    bool start;     /* false: its end */
} sim_plot_mark;

/* Draws path.png: per robot the true, dead-reckoned and commanded paths,
   and the marks of its faults (a legend for them only when there are). */
int sim_plot_paths(const char *png_path, const world_db *w, int nrobots,
                   const char *const *names, const sim_path_series *truth,
                   const sim_path_series *est, const sim_path_series *cmd, int nmarks,
                   const sim_plot_mark *marks, char *err, size_t errlen);

/* --- the output folder (run_out.c) -------------------------------------------
 *
 * A run owns its folder: it holds DIR/.marie-lock (flock) while it runs, so
 * that a second run into the same folder is refused at once, and it lists
 * in DIR/.marie-run (the manifest, written before any output) every file it
 * writes there, so that --force removes what an earlier run wrote and
 * nothing else. docs/scenario.md has the rules.
 */

#define SIM_OUT_LOCK ".marie-lock"
#define SIM_OUT_MANIFEST ".marie-run"
/* The manifest's entry for every frames/NNNNNN.png (digits, at least six). */
#define SIM_OUT_FRAMES "frames/NNNNNN.png"

/* A folder claimed by a run. */
typedef struct sim_out_dir {
    char dir[4096];
    int lock;                /* fd of the lock file, locked; -1 when released */
} sim_out_dir;

/*
 * Claims dir for a run that writes the files named (relative to dir; a name
 * may be SIM_OUT_FRAMES): creates it, takes its lock, refuses a folder
 * holding anything but the lock and the manifest unless force, and with
 * force removes the files the manifest there lists and every frame; writes
 * the new manifest; creates frames/ when asked. -1 with a message naming
 * the folder (od->lock is then -1).
 */
int sim_out_claim(sim_out_dir *od, const char *dir, bool force, const char *const *names,
                  int nnames, bool frames, char *err, size_t errlen);

/* Releases the lock (closes it; the lock file stays). Safe twice. */
void sim_out_release(sim_out_dir *od);

/*
 * The guardian of a run: a small process of its own, started before the
 * run grows (a fork then costs little), that shares the folder's lock once
 * it is claimed and, should the run be killed (SIGKILL), cuts each file
 * written in lines back to its last line end before it lets the lock go.
 * Linux can end a write(2) that a fatal signal interrupts at any page
 * boundary inside it, in the middle of a line; the guardian is not killed
 * with the run. A program reading a killed run's files takes the lock
 * first (flock LOCK_EX on DIR/.marie-lock) to find whole lines.
 */
typedef struct sim_out_guard {
    long pid;                /* -1 when none (it could not start) */
    int sock;                /* -1 when none */
} sim_out_guard;

/* Starts the guardian; without one (no fork) the run goes on all the same. */
void sim_out_guard_start(sim_out_guard *g);
/* Hands it the claimed folder's lock and the files it is to mend. 0, or -1. */
int sim_out_guard_watch(sim_out_guard *g, const sim_out_dir *od, const char *const *names,
                        int nnames);
/* The run is over: the guardian lets go and ends. Safe without one. */
void sim_out_guard_stop(sim_out_guard *g);

/*
 * Writes len bytes into path by way of a temporary file beside it renamed
 * over it, so that path is always either the old file or the whole new one
 * (the temporary is removed on failure). 0, or -1 with a message.
 */
int sim_out_replace(const char *path, const char *data, size_t len, char *err, size_t errlen);
/* The temporary of sim_out_replace(): DIR/NAME's is DIR/.NAME.tmp. */
void sim_out_temp_path(char *buf, size_t len, const char *path);

/* --- output files in whole lines (run_out.c) -------------------------------
 *
 * Lines are gathered in the file's own buffer and written with write(2) in
 * chunks that end at a line end, once the buffer holds `limit` bytes (0:
 * at every line end): the file is only ever cut at a line end, by an
 * interrupted run as by a full disk (a chunk the disk took in part is cut
 * off again). The first failure is kept: later writes do nothing.
 */
typedef struct sim_out_file {
    int fd;                  /* -1 when closed */
    char *buf;
    size_t len, cap, limit;
    long long done;          /* bytes in the file: whole lines */
    int error;               /* errno of the first failure, 0 if none */
    char path[4096];
} sim_out_file;

/* Creates (or empties) path. 0, or -1 with a message. */
int sim_out_file_open(sim_out_file *f, const char *path, size_t limit, char *err,
                      size_t errlen);
/* Appends n bytes of a line. -1 once the file has failed. */
int sim_out_put(sim_out_file *f, const char *s, size_t n);
/* Appends s as one CSV field (quoted when it holds a comma, quote or newline). */
int sim_out_csv_field(sim_out_file *f, const char *s);
/* After a line's '\n': writes the lines held once they reach the limit. 0, or
   -1 with "PATH: write failed: why" (the first failure's) in err. */
int sim_out_line_end(sim_out_file *f, char *err, size_t errlen);
/* Writes what is held and closes; a file that failed with nothing written is
   removed. 0, or -1 with the first failure's message. Safe twice. */
int sim_out_file_close(sim_out_file *f, char *err, size_t errlen);

#endif
