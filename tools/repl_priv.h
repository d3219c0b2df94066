/*
 * repl_priv.h - the interpreter of `marie repl`: a session holds one
 * simulation instance of a world or a scenario, and repl_exec() carries out
 * one command line on it, writing what it prints to a stream. Nothing here
 * knows of a terminal: cmd_repl.c adds line editing, history and completion,
 * and any other front end can feed the same lines.
 *
 * Units at the prompt: lengths m, times s, speeds m/s, angles degrees (as in
 * world and scenario files); text output says its units, JSON output is SI
 * with angles in radians, as the logs.
 */
#ifndef MARIE_TOOLS_REPL_H
#define MARIE_TOOLS_REPL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "sim.h"

/* What repl_exec() returns: the exit status a script stops with. */
enum {
    REPL_OK = 0,
    REPL_E_USAGE = 2,   /* the line is wrong: a command, an argument, a refused request */
    REPL_E_RUNTIME = 3, /* the simulation failed, or a file could not be written */
};

/* One command of the interpreter. argv[0] is the command's name. */
typedef struct repl_session repl_session;
typedef struct repl_cmd {
    const char *name;
    const char *form;  /* "place ROBOT X Y YAW" */
    const char *units; /* "m m degrees", or NULL */
    const char *help;  /* what it does, a few lines */
    int (*run)(repl_session *rs, int argc, char **argv, FILE *out);
    bool journal; /* it changes the instance: kept for `save` */
} repl_cmd;

/* The longest line repl_exec() takes, and the most words in it. */
#define REPL_LINE_MAX 4096
#define REPL_ARGS_MAX 64

struct repl_session {
    world_db w;
    bool has_world;
    sim_scenario sc;
    bool has_scenario;
    char source[WORLD_PATH_MAX]; /* the world or scenario file, as given */
    bool has_seed;               /* the seed below, not the scenario's */
    uint64_t seed;
    sim_instance *s;
    sim_writer *events; /* prints events while `log on` */
    bool log;
    bool quit;           /* `quit` was given */
    FILE *out;           /* where a running command prints events */
    const repl_cmd *cmd; /* the command being run, for messages */
    char err[2048];      /* what the last failing line said */
    char **journal;      /* the lines that changed the instance, in order */
    int njournal, capjournal;
    bool attached;  /* s, w and sc are borrowed (repl_attach): not freed, not replaced */
    bool unchanged; /* set by a journal command that changed nothing */
    bool replaying; /* `load` is running a journal: print nothing */
};

/*
 * Opens a session on a world or scenario file (told apart by a top-level
 * `world:` key); seed 0 keeps the scenario's (or 1). REPL_OK, or an exit
 * status with the message in err.
 */
int repl_open(repl_session *rs, const char *path, bool has_seed, uint64_t seed, char *err,
              size_t errlen);
void repl_close(repl_session *rs);

/*
 * Opens a session over an instance it does not own (the one `marie serve
 * --console` runs), made of world w and scenario sc (NULL: none) of the
 * file path: the session reads them, attaches its events writer, and
 * repl_close() leaves them as they are. `load` is refused. The instance
 * must outlive the session's lines; repl_close() may come after it is
 * destroyed. REPL_OK, or REPL_E_* with the message in err.
 */
int repl_attach(repl_session *rs, sim_instance *s, const world_db *w, const sim_scenario *sc,
                const char *path, char *err, size_t errlen);

/*
 * Carries out one line: words separated by blanks, "..." for a word with
 * blanks, `#` to the end of the line a comment; an empty line does nothing.
 * Its output goes to out. REPL_OK, or REPL_E_* with a message in rs->err
 * naming the command, the argument and the form it takes.
 */
int repl_exec(repl_session *rs, const char *line, FILE *out);

/* The commands, in the order of `help`, ending with a NULL name. */
extern const repl_cmd repl_commands[];
const repl_cmd *repl_find_command(const char *name);

/* --- for the commands' files --------------------------------------------- */

/* Fails the running command: "CMD: message (FORM: UNITS)". Returns REPL_E_USAGE. */
int repl_usage(repl_session *rs, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Fails it with a message alone ("CMD: message"). Returns code. */
int repl_fail(repl_session *rs, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Checks the number of words after the command: lo..hi. */
int repl_nargs(repl_session *rs, int argc, int lo, int hi);
/* A finite number; what names the argument in the message. */
int repl_number(repl_session *rs, const char *what, const char *s, double *out);
/* A whole number within lo..hi. */
int repl_integer(repl_session *rs, const char *what, const char *s, long lo, long hi, long *out);
/* A robot by name. */
int repl_robot(repl_session *rs, const char *s, int *robot);
/* A sensor of a robot by name (mounted). */
int repl_sensor(repl_session *rs, int robot, const char *s, int *sensor);
/* Name of a mounted sensor slot (a type's or one mounted at run time). */
const char *repl_sensor_name(const repl_session *rs, int robot, int sensor);

/*
 * Arguments given by position or as NAME=VALUE: names[] lists them in order
 * (NULL-ended); vals[i] gets the text of each (NULL when absent). A name
 * not in the list, one given twice, or too many positional words fail.
 */
int repl_named(repl_session *rs, int argc, char **argv, const char *const *names,
               const char **vals);

/*
 * A fresh instance of the same world and scenario, for `load`: begin sets
 * the present instance and journal aside (the session then has none), make
 * creates the new one, end keeps the new (freeing the old) or goes back to
 * the old (freeing whatever the new has become).
 */
typedef struct repl_saved {
    sim_instance *s;
    sim_writer *events;
    char **journal;
    int njournal, capjournal;
} repl_saved;
void repl_renew_begin(repl_session *rs, repl_saved *old);
int repl_renew_make(repl_session *rs);
void repl_renew_end(repl_session *rs, repl_saved *old, bool keep_new);

/* Reports a sim_status with err (the instance's own message when it failed). */
int repl_sim_error(repl_session *rs, sim_status st, const char *err);

/* The commands, one group per file. */
int repl_cmd_place(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_mount(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_unmount(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_sensors(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_read(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_truth(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_step(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_run(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_time(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_render(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_bicycle(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_wheelchair(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_stop(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_reset(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_status(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_pmc(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_regs(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_save(repl_session *rs, int argc, char **argv, FILE *out);
int repl_cmd_load(repl_session *rs, int argc, char **argv, FILE *out);

/* The PMC's driver calls, for `help pmc` and completion, NULL-ended. */
extern const char *const repl_pmc_calls[];

/* --- front ends (cmd_repl.c) -------------------------------------------------- */

/*
 * What the terminal and script front end of cmd_repl.c runs lines on: a
 * session of this process, or one of a `marie serve --console` reached
 * over the protocol (repl_connect.c). exec runs a line, its output on
 * stdout, and returns its status (REPL_*), the message in err(); done
 * says the session has ended (quit, or the served run's end). The names
 * are those completion offers.
 */
typedef struct repl_front {
    void *ctx;
    const char *source; /* for the banner */
    int (*exec)(void *ctx, const char *line);
    const char *(*err)(void *ctx);
    bool (*done)(void *ctx);
    const char *(*command)(void *ctx, int i); /* NULL past the last */
    const char *(*pmc_call)(void *ctx, int i);
    int (*robots)(void *ctx);
    const char *(*robot)(void *ctx, int i);
    int (*sensors)(void *ctx, int robot); /* robot by index */
    const char *(*sensor)(void *ctx, int robot, int k);
    int (*find_robot)(void *ctx, const char *name);
} repl_front;

/*
 * Connects to a `marie serve --console` at endpoint and waits (timeout s)
 * for its welcome: a front whose lines run on the server. REPL_OK, or
 * REPL_E_* with the message in err; repl_disconnect() ends the console
 * (bye, unless it quit or the run ended) and frees it.
 */
int repl_connect(const char *endpoint, double timeout, repl_front *f, char *err, size_t errlen);
void repl_disconnect(repl_front *f);

#endif
