/*
 * marie.c - the marie command: dispatches to one subcommand per file
 * (cmd_<name>.c). Exit codes: 0 success, 1 a negative result (diff found
 * differences), 2 bad input or usage, 3 a runtime failure.
 */
#include <stdio.h>
#include <string.h>

#include "cmd_priv.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"check", cmd_check, "load and validate a world and its robot types"},
    {"run", cmd_run, "run a scenario: logs, events, sensor readings, frames, plot"},
    {"sense", cmd_sense, "place robots by hand and print what every sensor reports"},
    {"render", cmd_render, "render one frame of a world to PNG"},
    {"diff", cmd_diff, "compare two PNG images, for CI"},
    {"bench", cmd_bench, "measure the speed of every layer in one run"},
    {"serve", cmd_serve, "run a scenario in lockstep with its modules (docs/protocol.md)"},
    {"sweep", cmd_sweep, "run a scenario over a grid or a random design of overrides"},
    {"study", cmd_study, "the control model against the plant: discrepancies, drift, report"},
    {"repl", cmd_repl, "an interactive session on a world or scenario, or a script of one"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: marie COMMAND [ARGS]...\n\n"
               "A headless simulator of the MARIE cart, its control software and its sensors.\n\n"
               "Commands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-8s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\nRun 'marie help COMMAND' or 'marie COMMAND --help' for the options of a command.\n"
               "Exit status: 0 success, 1 negative result, 2 bad input, 3 runtime failure.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "help") && argc > 2) {
        /* `marie help CMD` is `marie CMD --help`. */
        for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
            if (!strcmp(argv[2], commands[i].name)) {
                char *args[] = {argv[2], "--help", NULL};
                return commands[i].run(2, args);
            }
        fprintf(stderr, "marie help: unknown command '%s'\n", argv[2]);
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("marie " MARIE_VERSION "\n");
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name))
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "marie: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
