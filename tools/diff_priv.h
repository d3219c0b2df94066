/*
 * diff_priv.h - `marie diff` (cmd_diff.c) and what it does with a pair of
 * images or of folders of images: the comparison, the reports (text, JSON,
 * JUnit XML), the diff image or contact sheet, and --update (diff_set.c).
 */
#ifndef MARIE_TOOLS_DIFF_PRIV_H
#define MARIE_TOOLS_DIFF_PRIV_H

#include <stdbool.h>
#include <stdio.h>

#include "render.h"

/* What became of one image name. */
typedef enum diff_status {
    DIFF_PASS = 0,   /* within tolerance */
    DIFF_FAIL,       /* beyond it */
    DIFF_SIZE,       /* the sizes differ */
    DIFF_MISSING,    /* in A only: the reference has it, B lacks it */
    DIFF_EXTRA,      /* in B only */
    DIFF_UNREADABLE, /* one side could not be read (message in error) */
} diff_status;

/* One compared name. */
typedef struct diff_item {
    char name[256]; /* file name (two folders), or B's path (two files) */
    diff_status status;
    render_diff_result r; /* with DIFF_PASS, DIFF_FAIL (and same_size false with DIFF_SIZE) */
    int size[2][2];       /* width, height of A and B, 0 when unread */
    char error[512];      /* with DIFF_UNREADABLE */
} diff_item;

/* How marie diff was asked to run. */
typedef struct diff_job {
    const char *a, *b; /* the two paths */
    bool folders;      /* both folders (else both files) */
    render_diff_def def;
    long long max_pixels;
    const char *out;   /* diff image (files) or contact sheet (folders), or NULL */
    const char *junit; /* JUnit XML report, or NULL */
    bool json;         /* the report as JSON on stdout */
    bool update;       /* make A match B */
    bool force;        /* replace existing outputs */
} diff_job;

/* Exit statuses, as every marie command's. */
enum { DIFF_EXIT_PASS = 0, DIFF_EXIT_FAIL = 1, DIFF_EXIT_INPUT = 2, DIFF_EXIT_WRITE = 3 };

/* Compares the two folders of job and writes every report. Returns the exit status. */
int diff_folders(const diff_job *job);

/* The reports of a finished comparison of n items: text or JSON on stdout
   (f), then the JUnit file when asked. Returns 0, or -1 when the JUnit file
   could not be written (message on stderr); an existing one is kept unless
   force (-2). */
int diff_report(const diff_job *job, const diff_item *items, int n, FILE *f);

/* Writes path whole (a temporary beside it, renamed over it). 0, or -1 with a message. */
int diff_write_file(const char *path, const void *data, size_t len, char *err, size_t errlen);

/* Copies file src over dst through diff_write_file. 0, or -1 with a message. */
int diff_copy_file(const char *src, const char *dst, char *err, size_t errlen);

#endif
