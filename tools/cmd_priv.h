/*
 * cmd_priv.h - the subcommands of marie. Each takes (argc, argv) with argv[0] the
 * command name, prints its own --help, and returns the process exit status.
 */
#ifndef MARIE_TOOLS_CMD_H
#define MARIE_TOOLS_CMD_H

#include "world.h"

int cmd_check(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_sense(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_diff(int argc, char **argv);
int cmd_bench(int argc, char **argv);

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
