/*
 * cmd_sweep.c - `marie sweep SWEEP --out DIR [--jobs N] [--shard K/N] [--list] [--slurm]
 * [--no-frames] [--quiet]` and `marie sweep --collect DIR` (docs/sweep.md).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmd_priv.h"
#include "sweep_priv.h"

static void help(FILE *f)
{
    fprintf(f,
            "usage: marie sweep SWEEP --out DIR [--jobs N] [--shard K/N] [--no-frames] [--quiet]\n"
            "       marie sweep SWEEP --out DIR --list [--shard K/N]\n"
            "       marie sweep SWEEP --out DIR --slurm\n"
            "       marie sweep --collect DIR\n\n"
            "Runs a base scenario many times with overrides (SWEEP, YAML: docs/sweep.md):\n"
            "a grid of axes, a list of runs or a seeded random design. Each run is a\n"
            "`marie run` of its own into DIR/runs/NNNN/; DIR/results.csv has a row per\n"
            "run (index, axes, metrics, status, error) and DIR/plots/ each metric against\n"
            "each axis. Every run is checked before any starts. A run whose summary.json\n"
            "says completed is not run again: run the same command to resume.\n\n"
            "  --out DIR      the sweep's folder (one holding another sweep is refused)\n"
            "  --jobs N       runs at once (default: the processors, %ld here)\n"
            "  --shard K/N    only the K-th of N shares of the runs (run i when i %% N = K-1)\n"
            "  --list         print one `marie run ...` command per run (of the shard) and\n"
            "                 stop, for GNU parallel or xargs; then --collect DIR\n"
            "  --slurm        write DIR/sweep.sbatch (an sbatch --array script, one task\n"
            "                 per run) and stop; then --collect DIR\n"
            "  --collect DIR  build results.csv, the plots and the contact sheet from the\n"
            "                 runs that are complete, wherever they ran\n"
            "  --no-frames    runs write no frames whatever the scenario says\n"
            "  --quiet        no progress bar and no closing line\n\n"
            "Exit status: 0 every run completed, 1 some runs failed (see results.csv),\n"
            "2 bad input (FILE:LINE:COL: message, before any run), 3 a failure of the\n"
            "sweep itself, 4 interrupted (run it again to resume).\n",
            sysconf(_SC_NPROCESSORS_ONLN));
}

/* K/N, 1 <= K <= N: shard K-1 of N. */
static int parse_shard(const char *s, int *k, int *n)
{
    char *end;
    errno = 0;
    long a = strtol(s, &end, 10);
    if (end == s || *end != '/' || errno)
        return -1;
    const char *t = end + 1;
    long b = strtol(t, &end, 10);
    if (end == t || *end || errno || b < 1 || b > 1000000 || a < 1 || a > b)
        return -1;
    *k = (int)a - 1;
    *n = (int)b;
    return 0;
}

static int write_slurm(const sweep_plan *p, const char *dir, bool frames)
{
    char path[4300], cmd[65536];
    snprintf(path, sizeof path, "%s/sweep.sbatch", dir);
    if (access(path, F_OK) == 0) {
        /* Kept: the same plan writes the same script, so it is only rewritten. */
        if (remove(path)) {
            fprintf(stderr, "marie sweep: %s: %s\n", path, strerror(errno));
            return 3;
        }
    }
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "marie sweep: %s: %s\n", path, strerror(errno));
        return 3;
    }
    fprintf(f,
            "#!/bin/sh\n"
            "# One Slurm array task per run of the sweep in this folder (marie sweep\n"
            "# --slurm); when they are done: marie sweep --collect %s\n"
            "#SBATCH --job-name=marie-sweep\n"
            "#SBATCH --array=0-%d\n"
            "#SBATCH --output=%s/logs/slurm-%%A_%%a.txt\n"
            "case \"$SLURM_ARRAY_TASK_ID\" in\n",
            dir, p->nruns - 1, dir);
    for (int i = 0; i < p->nruns; i++) {
        if (sweep_command(p, dir, i, frames, cmd, sizeof cmd)) {
            fclose(f);
            fprintf(stderr, "marie sweep: run %04d: its command is too long\n", i);
            return 3;
        }
        fprintf(f, "%d) exec %s ;;\n", i, cmd);
    }
    fprintf(f, "*) echo \"no run $SLURM_ARRAY_TASK_ID in this sweep\" >&2; exit 2 ;;\nesac\n");
    if (fclose(f)) {
        fprintf(stderr, "marie sweep: %s: %s\n", path, strerror(errno));
        return 3;
    }
    printf("%s\n", path);
    fprintf(stderr, "marie sweep: submit with `sbatch %s`, then `marie sweep --collect %s`\n", path,
            dir);
    return 0;
}

static int collect(const sweep_plan *p, const char *dir, bool quiet)
{
    char err[4096];
    int complete = 0;
    if (sweep_collect(p, dir, &complete, err, sizeof err)) {
        fprintf(stderr, "marie sweep: %s\n", err);
        return 3;
    }
    if (!quiet)
        fprintf(stderr, "marie sweep: %d of %d runs complete -> %s/results.csv\n", complete,
                p->nruns, dir);
    return 0;
}

typedef struct sweep_args {
    const char *file, *out, *collect;
    bool list, slurm, quiet, no_frames;
    sweep_exec ex;
} sweep_args;

static int parse_args(int argc, char **argv, sweep_args *a)
{
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    *a = (sweep_args){.ex = {.jobs = cores > 0 ? (int)cores : 1, .shard = 0, .nshards = 1}};
    a->ex.progress = isatty(STDERR_FILENO);
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i];
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            help(stdout);
            return 0;
        } else if (!strcmp(s, "--out") && i + 1 < argc) {
            a->out = argv[++i];
        } else if (!strcmp(s, "--collect") && i + 1 < argc) {
            a->collect = argv[++i];
        } else if (!strcmp(s, "--jobs") && i + 1 < argc) {
            char *end;
            long n = strtol(argv[++i], &end, 10);
            if (end == argv[i] || *end || n < 1 || n > 1024) {
                fprintf(stderr, "marie sweep: --jobs %s: expected a whole number 1..1024\n",
                        argv[i]);
                return 2;
            }
            a->ex.jobs = (int)n;
        } else if (!strcmp(s, "--shard") && i + 1 < argc) {
            if (parse_shard(argv[++i], &a->ex.shard, &a->ex.nshards)) {
                fprintf(stderr,
                        "marie sweep: --shard %s: expected K/N with 1 <= K <= N (the "
                        "K-th of N shares)\n",
                        argv[i]);
                return 2;
            }
        } else if (!strcmp(s, "--list")) {
            a->list = true;
        } else if (!strcmp(s, "--slurm")) {
            a->slurm = true;
        } else if (!strcmp(s, "--quiet")) {
            a->quiet = true;
            a->ex.progress = false;
        } else if (!strcmp(s, "--no-frames")) {
            a->no_frames = true;
        } else if (s[0] == '-' || a->file) {
            fprintf(stderr, "marie sweep: unexpected argument '%s'\n", s);
            help(stderr);
            return 2;
        } else {
            a->file = s;
        }
    }
    a->ex.frames = !a->no_frames;
    const char *bad = a->collect && (a->file || a->out || a->list || a->slurm)
                          ? "--collect DIR takes no sweep file, --out, --list or --slurm"
                      : !a->collect && !a->file ? "missing SWEEP (the sweep file)"
                      : !a->collect && !a->out  ? "missing --out DIR"
                      : a->list && a->slurm     ? "--list and --slurm are two ways of the same: "
                                                  "choose one"
                                                : NULL;
    if (bad) {
        fprintf(stderr, "marie sweep: %s\n", bad);
        help(stderr);
        return 2;
    }
    return -1;
}

int cmd_sweep(int argc, char **argv)
{
    sweep_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc >= 0)
        return rc;
    char err[8192] = "";
    sweep_plan p;
    if (a.collect) {
        if (sweep_plan_read(a.collect, &p, err, sizeof err)) {
            fprintf(stderr, "marie sweep: %s\n", err);
            return 2;
        }
        rc = collect(&p, a.collect, a.quiet);
        sweep_plan_free(&p);
        return rc;
    }
    if (sweep_plan_load(a.file, &p, err, sizeof err) || sweep_plan_check(&p, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        sweep_plan_free(&p);
        return 2;
    }
    /* Absolute: the commands of the runs work from any folder, on any host. */
    char out[4096];
    if (sweep_plan_save(&p, a.out, err, sizeof err) || !realpath(a.out, out)) {
        fprintf(stderr, "marie sweep: %s\n", err[0] ? err : strerror(errno));
        sweep_plan_free(&p);
        return 2;
    }
    a.out = out;
    if (a.list) {
        char cmd[65536];
        for (int i = 0; i < p.nruns; i++)
            if (i % a.ex.nshards == a.ex.shard &&
                !sweep_command(&p, a.out, i, a.ex.frames, cmd, sizeof cmd))
                printf("%s\n", cmd);
        sweep_plan_free(&p);
        return 0;
    }
    if (a.slurm) {
        rc = write_slurm(&p, a.out, a.ex.frames);
        sweep_plan_free(&p);
        return rc;
    }
    bool stopped = false;
    int failed = sweep_execute(&p, a.out, &a.ex, &stopped, err, sizeof err);
    if (failed < 0) {
        fprintf(stderr, "marie sweep: %s\n", err);
        sweep_plan_free(&p);
        return 3;
    }
    rc = collect(&p, a.out, a.quiet);
    sweep_plan_free(&p);
    if (stopped) {
        fprintf(stderr, "marie sweep: interrupted; run the same command again to resume\n");
        return 4;
    }
    return rc ? rc : failed ? 1 : 0;
}
