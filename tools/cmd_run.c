/* cmd_run.c - `marie run SCENARIO --out DIR [--set PATH=VALUE]... [--seed N] [--duration S]
   [--force] [--no-frames] [--no-plugins] [--quiet]`, and `marie run SCENARIO --dry-run`. */
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sim.h"
#include "cmd_priv.h"

static volatile sig_atomic_t stop_requested;
/* --no-modules: refuse a scenario that names module commands. */
static bool no_modules;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void help(FILE *f)
{
    fprintf(f,
            "usage: marie run SCENARIO --out DIR [--set PATH=VALUE]... [--seed N] [--duration S]\n"
            "                 [--force] [--no-frames] [--no-plugins] [--no-modules] [--quiet]\n"
            "       marie run SCENARIO [--set PATH=VALUE]... --dry-run\n\n"
            "Runs a scenario (YAML, see docs/scenario.md) on one deterministic clock and\n"
            "writes into DIR: log.csv, events.csv, sensors.jsonl, frames/NNNNNN.png (when\n"
            "the scenario asks for frames), video.mp4 (when asked and ffmpeg is installed),\n"
            "path.png and summary.json.\n\n"
            "A scenario that names controller plugins (robots.NAME.controllers) runs their\n"
            "code with your rights: `marie check SCENARIO` lists them first.\n\n"
            "  --set PATH=VALUE  override one field of the scenario by its dotted path\n"
            "                (robots.cart1.plant.rear_left_wheel_radius=0.101), checked as\n"
            "                the file is; repeatable, applied in order; recorded in\n"
            "                summary.json\n"
            "  --seed N      the same as --set seed=N\n"
            "  --duration S  the same as --set duration=S\n"
            "  --out DIR     output directory; an existing non-empty one is refused, and\n"
            "                so is one another marie run is writing into\n"
            "  --force       remove what an earlier run wrote into DIR (the files its\n"
            "                DIR/.marie-run lists, frames/NNNNNN.png) first; other files stay\n"
            "  --no-frames   skip frames and video whatever the scenario says\n"
            "  --no-plugins  refuse a scenario that names controller plugins (exit 2)\n"
            "  --no-modules  refuse a scenario that names module commands (exit 2);\n"
            "                a scenario with `modules:` runs as `marie serve` does\n"
            "  --dry-run     check the scenario, its world and every script step against\n"
            "                the robots' limits, as `marie check SCENARIO` does, and stop\n"
            "                (no --out needed, nothing written, no plugin loaded)\n"
            "  --quiet       no progress bar (it is shown only on a terminal anyway)\n\n"
            "Exit status: 0 done, 2 bad scenario or world, or a plugin that cannot be\n"
            "loaded or refused to start (FILE:LINE:COL: message),\n"
            "3 runtime failure (also in summary.json), 4 interrupted (SIGINT/SIGTERM;\n"
            "everything written so far is kept and summary.json says so).\n");
}

/* Loads, checks and runs the scenario with its overrides: the exit status. */
static int run_scenario(const char *scenario, const char *out, bool dry_run,
                        const char *const *sets, int nsets, sim_run_def *def)
{
    char err[2048];
    sim_scenario sc;
    char *resolved = NULL;
    if (sim_scenario_load_with(scenario, sets, nsets, &sc, &resolved, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    def->noverrides = nsets;
    def->overrides = sets;
    def->resolved = resolved;
    world_db w = {0};
    world_mesh m = {0};
    if (sim_scenario_load_world(&sc, &w, err, sizeof err) ||
        sim_scenario_bind(&sc, &w, err, sizeof err) ||
        (dry_run && (world_mesh_world(&w, &m, err, sizeof err) ||
                     sim_scenario_check_plugins(&sc, err, sizeof err)))) {
        fprintf(stderr, "%s\n", err);
        world_mesh_free(&m);
        world_free(&w);
        sim_scenario_free(&sc);
        free(resolved);
        return 2;
    }
    world_mesh_free(&m);
    if (dry_run) {
        int steps = 0;
        for (int i = 0; i < sc.nrobots; i++)
            steps += sc.robots[i].ncommands;
        fprintf(stderr, "marie run: %s is valid: world %s, %d robot%s, %d script step%s "
                "within the robots' limits (dry run: nothing run or written)\n", scenario,
                w.name, w.nrobots, w.nrobots == 1 ? "" : "s", steps, steps == 1 ? "" : "s");
        world_free(&w);
        sim_scenario_free(&sc);
        free(resolved);
        return 0;
    }

    struct sigaction sa = {0};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    def->out_dir = out;
    def->stop = &stop_requested;

    sim_run_result res;
    /* A scenario that names modules runs through the module server. */
    sim_status st = sc.nmodules ? cmd_serve_run(&sc, &w, def, no_modules, &res, err, sizeof err)
                                : sim_run(&sc, &w, def, &res, err, sizeof err);
    /* Exit status: 2 bad input, 3 a failure while running, 4 interrupted. */
    int rc = st == SIM_OK ? 0
             : st == SIM_E_STOPPED ? 4
             : st == SIM_E_ARG || st == SIM_E_INPUT || st == SIM_E_PLUGIN ? 2
             : 3;
    if (rc)
        fprintf(stderr, "marie run: %s\n", err);
    else
        fprintf(stderr, "marie run: %.3f s simulated in %.3f s (%.1fx real time), %ld frames, "
                "%ld events -> %s\n", res.sim_time, res.wall_time, res.real_time_factor,
                res.frames, res.events, out);
    world_free(&w);
    sim_scenario_free(&sc);
    free(resolved);
    return rc;
}

int cmd_run(int argc, char **argv)
{
    const char *scenario = NULL, *out = NULL;
    bool dry_run = false;
    sim_run_def def = sim_run_default_def();
    def.progress = isatty(STDERR_FILENO);
    /* --set, --seed and --duration in the order given; --seed N is kept as seed=N. */
    const char **sets = calloc((size_t)argc, sizeof *sets);
    char **made = calloc((size_t)argc, sizeof *made);
    int nsets = 0, nmade = 0, rc = 2;
    if (!sets || !made) {
        fprintf(stderr, "marie run: out of memory\n");
        free(sets);
        free(made);
        return 3;
    }
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help(stdout);
            rc = 0;
            goto done;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            out = argv[++i];
        } else if (!strcmp(argv[i], "--set") && i + 1 < argc) {
            sets[nsets++] = argv[++i];
        } else if ((!strcmp(argv[i], "--seed") || !strcmp(argv[i], "--duration")) &&
                   i + 1 < argc) {
            size_t len = strlen(argv[i + 1]) + 16;
            if (!(made[nmade] = malloc(len))) {
                fprintf(stderr, "marie run: out of memory\n");
                goto done;
            }
            snprintf(made[nmade], len, "%s=%s", argv[i] + 2, argv[i + 1]);
            sets[nsets++] = made[nmade++];
            i++;
        } else if (!strcmp(argv[i], "--force")) {
            def.force = true;
        } else if (!strcmp(argv[i], "--no-frames")) {
            def.no_frames = true;
        } else if (!strcmp(argv[i], "--no-plugins")) {
            def.no_plugins = true;
        } else if (!strcmp(argv[i], "--no-modules")) {
            no_modules = true;
        } else if (!strcmp(argv[i], "--quiet")) {
            def.progress = false;
        } else if (!strcmp(argv[i], "--dry-run")) {
            dry_run = true;
        } else if (argv[i][0] == '-' || scenario) {
            fprintf(stderr, "marie run: unexpected argument '%s'\n", argv[i]);
            help(stderr);
            goto done;
        } else {
            scenario = argv[i];
        }
    }
    if (!scenario || (!out && !dry_run)) {
        fprintf(stderr, "marie run: %s\n", !scenario ? "missing SCENARIO" : "missing --out DIR");
        help(stderr);
        goto done;
    }
    rc = run_scenario(scenario, out, dry_run, sets, nsets, &def);
done:
    for (int i = 0; i < nmade; i++)
        free(made[i]);
    free(made);
    free(sets);
    return rc;
}
