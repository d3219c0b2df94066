/*
 * cmd_priv.h - the subcommands of marie. Each takes (argc, argv) with argv[0] the
 * command name, prints its own --help, and returns the process exit status.
 */
#ifndef MARIE_TOOLS_CMD_H
#define MARIE_TOOLS_CMD_H

int cmd_check(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_sense(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_diff(int argc, char **argv);
int cmd_bench(int argc, char **argv);

/* Parses "x,y,yaw_deg" of --place NAME=x,y,yaw_deg. 0 on success, -1 on bad input. */
int cmd_parse_place(const char *arg, char *name, unsigned long name_len,
                    double *x, double *y, double *yaw_rad);

#endif
