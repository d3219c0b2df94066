/*
 * cmd_priv.h - the subcommands of marie. Each takes (argc, argv) with argv[0] the
 * command name, prints its own --help, and returns the process exit status.
 */
#ifndef MARIE_TOOLS_CMD_H
#define MARIE_TOOLS_CMD_H

#include <stdbool.h>

#include "sim.h"
#include "world.h"

int cmd_check(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_sense(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_diff(int argc, char **argv);
int cmd_bench(int argc, char **argv);
int cmd_serve(int argc, char **argv);

/* What `marie check SCENARIO` prints of its modules: each one's robot,
   rate, latency and command, which `marie run` starts. */
void cmd_print_modules(const sim_scenario *sc, const world_db *w);

/* sim_run() of a scenario that names modules, through the module server
   (serve.h); no_modules refuses one that names module commands. */
sim_status cmd_serve_run(const sim_scenario *sc, const world_db *w, const sim_run_def *def,
                         bool no_modules, sim_run_result *res, char *err, size_t errlen);
int cmd_sweep(int argc, char **argv);
int cmd_study(int argc, char **argv);
int cmd_repl(int argc, char **argv);

/* True when the file is a YAML mapping with a top-level `world:` key: a
   scenario rather than a world. */
bool cmd_is_scenario(const char *path);

/*
 * Applies one --place NAME=x,y,yaw_deg argument (x, y in m, yaw in degrees,
 * finite) to the loaded world: robot NAME moves there. 0; or 2, with a
 * message "marie CMD: ..." on stderr, for a bad argument or an unknown robot.
 */
int cmd_place(const char *cmd, world_db *w, const char *arg);

/*
 * Checks where the world's robots stand (after cmd_place), by
 * world_place_check(): each outline within the floor's extent, clear of
 * every obstacle and of every other robot whose heights it meets. 0; 2 with a message "marie CMD: ..." on stderr naming
 * the first robot out of place and what is in the way; 3 if out of memory.
 */
int cmd_check_placement(const char *cmd, const world_db *w);

#endif
