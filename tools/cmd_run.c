/* cmd_run.c - `marie run SCENARIO --out DIR [--force] [--no-frames] [--no-plugins] [--quiet]`,
   and `marie run SCENARIO --dry-run`. */
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "sim.h"
#include "cmd_priv.h"

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void help(FILE *f)
{
    fprintf(f,
            "usage: marie run SCENARIO --out DIR [--force] [--no-frames] [--no-plugins] [--quiet]\n"
            "       marie run SCENARIO --dry-run\n\n"
            "Runs a scenario (YAML, see docs/scenario.md) on one deterministic clock and\n"
            "writes into DIR: log.csv, events.csv, sensors.jsonl, frames/NNNNNN.png (when\n"
            "the scenario asks for frames), video.mp4 (when asked and ffmpeg is installed),\n"
            "path.png and summary.json.\n\n"
            "A scenario that names controller plugins (robots.NAME.controllers) runs their\n"
            "code with your rights: `marie check SCENARIO` lists them first.\n\n"
            "  --out DIR     output directory; an existing non-empty one is refused, and\n"
            "                so is one another marie run is writing into\n"
            "  --force       remove what an earlier run wrote into DIR (the files its\n"
            "                DIR/.marie-run lists, frames/NNNNNN.png) first; other files stay\n"
            "  --no-frames   skip frames and video whatever the scenario says\n"
            "  --no-plugins  refuse a scenario that names controller plugins (exit 2)\n"
            "  --dry-run     check the scenario, its world and every script step against\n"
            "                the robots' limits, as `marie check SCENARIO` does, and stop\n"
            "                (no --out needed, nothing written, no plugin loaded)\n"
            "  --quiet       no progress bar (it is shown only on a terminal anyway)\n\n"
            "Exit status: 0 done, 2 bad scenario or world, or a plugin that cannot be\n"
            "loaded or refused to start (FILE:LINE:COL: message),\n"
            "3 runtime failure (also in summary.json), 4 interrupted (SIGINT/SIGTERM;\n"
            "everything written so far is kept and summary.json says so).\n");
}

int cmd_run(int argc, char **argv)
{
    const char *scenario = NULL, *out = NULL;
    bool dry_run = false;
    sim_run_def def = sim_run_default_def();
    def.progress = isatty(STDERR_FILENO);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            out = argv[++i];
        } else if (!strcmp(argv[i], "--force")) {
            def.force = true;
        } else if (!strcmp(argv[i], "--no-frames")) {
            def.no_frames = true;
        } else if (!strcmp(argv[i], "--no-plugins")) {
            def.no_plugins = true;
        } else if (!strcmp(argv[i], "--quiet")) {
            def.progress = false;
        } else if (!strcmp(argv[i], "--dry-run")) {
            dry_run = true;
        } else if (argv[i][0] == '-' || scenario) {
            fprintf(stderr, "marie run: unexpected argument '%s'\n", argv[i]);
            help(stderr);
            return 2;
        } else {
            scenario = argv[i];
        }
    }
    if (!scenario || (!out && !dry_run)) {
        fprintf(stderr, "marie run: %s\n", !scenario ? "missing SCENARIO" : "missing --out DIR");
        help(stderr);
        return 2;
    }

    char err[2048];
    sim_scenario sc;
    if (sim_scenario_load(scenario, &sc, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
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
        return 0;
    }

    struct sigaction sa = {0};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    def.out_dir = out;
    def.stop = &stop_requested;

    sim_run_result res;
    sim_status st = sim_run(&sc, &w, &def, &res, err, sizeof err);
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
    return rc;
}
