/*
 * cmd_repl.c - `marie repl WORLD|SCENARIO`: the interpreter of repl.c on a
 * terminal or on a script; `marie repl --connect ENDPOINT` the same front
 * end on the interpreter of a `marie serve --console` (repl_connect.c). On
 * a terminal, lines are read through libedit (line editing, a history
 * file, completion of commands, robot and sensor names) and a bad line is
 * reported and the session goes on. With stdin not a terminal, the lines
 * are a script: each result is printed, and the first failing line ends
 * the run with its exit status (--keep-going: the run goes on, and ends
 * with the first failure's status).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <editline/readline.h>

#include "cmd_priv.h"
#include "repl_priv.h"

static void repl_usage_text(FILE *f)
{
    fprintf(f, "usage: marie repl WORLD|SCENARIO [--seed N] [--keep-going] [--echo]\n"
               "       marie repl --connect ENDPOINT [--keep-going] [--echo]\n\n"
               "An interactive session on one simulation instance of WORLD (robots idle\n"
               "at their world poses) or SCENARIO (its script and controllers run as the\n"
               "clock is stepped). Commands place robots, mount sensors, read them, step\n"
               "the clock, drive the virtual cart or the PMC board, show registers,\n"
               "render frames and save the state; 'help' lists them, 'help COMMAND'\n"
               "gives one. Lengths m, times s, angles typed in degrees; JSON output in\n"
               "SI with radians.\n\n"
               "On a terminal: line editing, history (the file MARIE_HISTORY, default\n"
               "~/.marie_history) and TAB completion; a bad line is reported and the\n"
               "session goes on. Otherwise stdin is a script: each result is printed\n"
               "to stdout, errors to stderr as 'marie repl: line N: message', and the\n"
               "first error ends the run.\n\n"
               "With --connect, the session is the console of a `marie serve SCENARIO\n"
               "--console` at ENDPOINT (ipc://PATH or tcp://HOST:PORT): each line runs\n"
               "there, on the served run's instance, whose modules exchange with it as\n"
               "it steps; the output and errors are those of a local session. quit (or\n"
               "the end of the script) ends the console and the run, whose outputs the\n"
               "server finishes.\n\n"
               "  --connect EP   the endpoint of a marie serve --console\n"
               "  --seed N       seed of the noise streams (default: the scenario's, or 1)\n"
               "  --keep-going   a script goes on after a failing line (exit status: the\n"
               "                 first failure's)\n"
               "  --echo         a script prints each line, after '> ', before its result\n"
               "  --help         show this help\n\n"
               "Exit status: 0 success, 2 bad world or scenario, bad usage or a failing\n"
               "line, 3 runtime failure (with --connect: no server answering, too).\n");
}

/* --- completion --------------------------------------------------------------- */

static repl_front *complete_f; /* the session completion looks into */

/* The candidates for the word being completed, NULL-ended, built per call. */
static const char *cands[512];
static int ncands;

static void cand(const char *s)
{
    if (s && ncands < (int)(sizeof cands / sizeof cands[0]) - 1)
        cands[ncands++] = s;
}

static char *generator(const char *text, int state)
{
    static int i;
    static size_t len;
    if (!state) {
        i = 0;
        len = strlen(text);
    }
    while (i < ncands) {
        const char *c = cands[i++];
        if (!strncmp(c, text, len))
            return strdup(c);
    }
    return NULL;
}

static bool takes_robot(const char *cmd)
{
    static const char *const with[] = {"place",  "mount",   "unmount",    "sensors", "read",
                                       "truth",  "bicycle", "wheelchair", "stop",    "reset",
                                       "status", "pmc",     "regs",       NULL};
    for (int i = 0; with[i]; i++)
        if (!strcmp(cmd, with[i]))
            return true;
    return false;
}

static void robot_cands(void)
{
    for (int i = 0; i < complete_f->robots(complete_f->ctx); i++)
        cand(complete_f->robot(complete_f->ctx, i));
}

static void sensor_cands(const char *robot_name)
{
    int r = complete_f->find_robot(complete_f->ctx, robot_name);
    for (int k = 0; r >= 0 && k < complete_f->sensors(complete_f->ctx, r); k++)
        cand(complete_f->sensor(complete_f->ctx, r, k));
}

/* Fills the candidates for word n of a line whose words before it are w[]. */
static void fill_cands(int n, char **w)
{
    static const char *const views[] = {"top", "chase", "fixed", "sensors", NULL};
    static const char *const axes[] = {"0", "1", "2", "all", NULL};
    ncands = 0;
    if (n == 0) {
        const char *c;
        for (int i = 0; (c = complete_f->command(complete_f->ctx, i)); i++)
            cand(c);
        return;
    }
    const char *cmd = w[0];
    if (n == 1 && takes_robot(cmd))
        robot_cands();
    else if (n == 1 && !strcmp(cmd, "help"))
        fill_cands(0, w);
    else if (n == 1 && !strcmp(cmd, "log"))
        cand("on"), cand("off");
    else if (n == 1 && !strcmp(cmd, "run"))
        cand("until");
    else if (n == 2 && !strcmp(cmd, "run"))
        cand("event");
    else if (n == 1 && !strcmp(cmd, "render"))
        for (int i = 0; views[i]; i++)
            cand(views[i]);
    else if (n == 2 && (!strcmp(cmd, "read") || !strcmp(cmd, "unmount")))
        sensor_cands(w[1]);
    else if (n == 3 && !strcmp(cmd, "mount"))
        sensor_cands(w[1]);
    else if (n == 2 && !strcmp(cmd, "pmc"))
        for (int i = 0; axes[i]; i++)
            cand(axes[i]);
    else if (n == 3 && !strcmp(cmd, "pmc"))
        for (int i = 0; complete_f->pmc_call(complete_f->ctx, i); i++)
            cand(complete_f->pmc_call(complete_f->ctx, i));
}

static char **complete(const char *text, int start, int end)
{
    (void)end;
    char buf[REPL_LINE_MAX];
    char *w[REPL_ARGS_MAX];
    int n = 0;
    snprintf(buf, sizeof buf, "%.*s", start, rl_line_buffer);
    for (char *tok = strtok(buf, " \t"); tok && n < REPL_ARGS_MAX; tok = strtok(NULL, " \t"))
        w[n++] = tok;
    fill_cands(n, w);
    cands[ncands] = NULL;
    rl_attempted_completion_over = 1;
    return ncands ? rl_completion_matches(text, generator) : NULL;
}

/* --- the two ways of reading lines ------------------------------------------ */

/* The history file: MARIE_HISTORY, else ~/.marie_history, else none. */
static void history_path(char *buf, size_t len)
{
    const char *env = getenv("MARIE_HISTORY");
    const char *home = getenv("HOME");
    if (env && *env)
        snprintf(buf, len, "%s", env);
    else if (home && *home)
        snprintf(buf, len, "%s/.marie_history", home);
    else
        buf[0] = '\0';
}

static int interactive(repl_front *f)
{
    char hist[4096];
    history_path(hist, sizeof hist);
    complete_f = f;
    rl_readline_name = "marie";
    rl_attempted_completion_function = complete;
    using_history();
    if (hist[0])
        read_history(hist);
    printf("marie repl on %s: 'help' lists the commands, 'quit' ends.\n", f->source);
    char *line;
    while (!f->done(f->ctx) && (line = readline("marie> "))) {
        size_t n = strlen(line);
        while (n > 0 && (line[n - 1] == ' ' || line[n - 1] == '\t'))
            line[--n] = '\0'; /* what completion appended */
        if (line[strspn(line, " \t")]) {
            add_history(line);
            /* Said once: the session goes on without a history file. */
            if (hist[0] && write_history(hist)) {
                fprintf(stderr, "marie repl: history %s: %s; not kept\n", hist, strerror(errno));
                hist[0] = '\0';
            }
        }
        int rc = f->exec(f->ctx, line);
        fflush(stdout);
        if (rc)
            fprintf(stderr, "%s\n", f->err(f->ctx));
        free(line);
    }
    if (!f->done(f->ctx))
        printf("\n");
    return 0;
}

static int script(repl_front *f, bool keep_going, bool echo)
{
    char *line = NULL;
    size_t cap = 0;
    int status = 0;
    long lineno = 0;
    while (!f->done(f->ctx) && getline(&line, &cap, stdin) >= 0) {
        lineno++;
        if (echo) {
            printf("> %s", line);
            if (!strchr(line, '\n'))
                printf("\n");
        }
        int rc = f->exec(f->ctx, line);
        if (!rc)
            continue;
        fflush(stdout);
        fprintf(stderr, "marie repl: line %ld: %s\n", lineno, f->err(f->ctx));
        if (!status)
            status = rc;
        if (!keep_going)
            break;
    }
    free(line);
    return status;
}

/* --- the local session as a front ------------------------------------------- */

static int local_exec(void *ctx, const char *line)
{
    return repl_exec(ctx, line, stdout);
}

static const char *local_err(void *ctx)
{
    return ((repl_session *)ctx)->err;
}

static bool local_done(void *ctx)
{
    return ((repl_session *)ctx)->quit;
}

static const char *local_command(void *ctx, int i)
{
    (void)ctx;
    return repl_commands[i].name;
}

static const char *local_pmc_call(void *ctx, int i)
{
    (void)ctx;
    return repl_pmc_calls[i];
}

static int local_robots(void *ctx)
{
    return sim_robot_count(((repl_session *)ctx)->s);
}

static const char *local_robot(void *ctx, int i)
{
    return sim_robot_name(((repl_session *)ctx)->s, i);
}

static int local_sensors(void *ctx, int robot)
{
    return sim_sensor_count(((repl_session *)ctx)->s, robot);
}

static const char *local_sensor(void *ctx, int robot, int k)
{
    return repl_sensor_name(ctx, robot, k);
}

static int local_find_robot(void *ctx, const char *name)
{
    return sim_robot_find(((repl_session *)ctx)->s, name);
}

static int run_front(repl_front *f, bool keep_going, bool echo)
{
    return isatty(STDIN_FILENO) ? interactive(f) : script(f, keep_going, echo);
}

/* The console of a marie serve --console. */
static int connected(const char *endpoint, bool keep_going, bool echo)
{
    repl_front f;
    char err[2048];
    int rc = repl_connect(endpoint, 30, &f, err, sizeof err);
    if (rc) {
        fprintf(stderr, "marie repl: %s\n", err);
        return rc;
    }
    rc = run_front(&f, keep_going, echo);
    repl_disconnect(&f);
    return rc;
}

int cmd_repl(int argc, char **argv)
{
    const char *path = NULL, *endpoint = NULL;
    bool keep_going = false, echo = false, has_seed = false;
    uint64_t seed = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            repl_usage_text(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--keep-going")) {
            keep_going = true;
        } else if (!strcmp(argv[i], "--echo")) {
            echo = true;
        } else if (!strcmp(argv[i], "--connect") && i + 1 < argc) {
            endpoint = argv[++i];
        } else if (!strcmp(argv[i], "--seed") && i + 1 < argc) {
            char *end;
            errno = 0;
            seed = strtoull(argv[++i], &end, 0);
            if (*end || errno || argv[i][0] == '-' || !argv[i][0]) {
                fprintf(stderr, "marie repl: --seed takes a whole number >= 0, got '%s'\n",
                        argv[i]);
                return 2;
            }
            has_seed = true;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "marie repl: unknown or incomplete option '%s'\n", argv[i]);
            return 2;
        } else if (!path) {
            path = argv[i];
        } else {
            fprintf(stderr, "marie repl: one world or scenario only ('%s' and '%s')\n", path,
                    argv[i]);
            return 2;
        }
    }
    if (endpoint && (path || has_seed)) {
        fprintf(stderr, "marie repl: --connect takes no %s: the server's run has its own\n",
                path ? "WORLD or SCENARIO" : "--seed");
        return 2;
    }
    if (endpoint)
        return connected(endpoint, keep_going, echo);
    if (!path) {
        repl_usage_text(stderr);
        return 2;
    }
    repl_session rs;
    char err[2048];
    int rc = repl_open(&rs, path, has_seed, seed, err, sizeof err);
    if (rc) {
        fprintf(stderr, "%s\n", err);
        return rc;
    }
    repl_front f = {.ctx = &rs,
                    .source = rs.source,
                    .exec = local_exec,
                    .err = local_err,
                    .done = local_done,
                    .command = local_command,
                    .pmc_call = local_pmc_call,
                    .robots = local_robots,
                    .robot = local_robot,
                    .sensors = local_sensors,
                    .sensor = local_sensor,
                    .find_robot = local_find_robot};
    rc = run_front(&f, keep_going, echo);
    repl_close(&rs);
    return rc;
}
