/*
 * run_priv.h - pieces of `marie run` private to sim/: output files,
 * the path plot.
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

/* Draws path.png: per robot the true, dead-reckoned and commanded paths. */
int sim_plot_paths(const char *png_path, const world_db *w, int nrobots,
                   const char *const *names, const sim_path_series *truth,
                   const sim_path_series *est, const sim_path_series *cmd,
                   char *err, size_t errlen);

/*
 * Prepares the output directory: creates it (and frames/ when asked), or
 * refuses an existing non-empty one unless force. -1 with a message.
 */
int sim_out_prepare(const char *dir, bool force, bool frames, char *err, size_t errlen);

/* Opens dir/name for writing; NULL with a message. */
FILE *sim_out_open(const char *dir, const char *name, char *err, size_t errlen);

/*
 * Gives f a stdio buffer of size bytes, to be freed after fclose(f); NULL
 * (and the default buffer kept) when out of memory. Writes of a megabyte
 * cost the kernel far less per byte than stdio's default 4 KiB ones.
 */
char *sim_out_buffer(FILE *f, size_t size);

/* Writes s as one CSV field (quoted when it holds a comma, quote or newline). */
void sim_csv_field(FILE *f, const char *s);

#endif
