/*
 * serve.h - the module server: a scenario's instance with a time manager
 * that modules, processes of their own, drive over ZeroMQ in lockstep
 * (docs/protocol.md). `marie serve` and `marie run` of a scenario that
 * names modules go through it.
 *
 * Each module of the scenario's `modules:` is a controller of the instance
 * whose step, at tick + latency, sends the module its tick and waits for
 * its reply: simulated time advances only once every module due has
 * answered, so results do not depend on how fast the modules are.
 */
#ifndef MARIE_SERVE_H
#define MARIE_SERVE_H

#include <stdbool.h>
#include <stddef.h>

#include "sim.h"

/* The protocol's version, and its bounds on a message, bytes. */
#define MARIE_PROTO_VERSION 1
#define MARIE_PROTO_MAX_BYTES 65536
#define MARIE_PROTO_MAX_SERVER_BYTES (16 * 1024 * 1024)

/*
 * What a console's line gave (`marie serve --console`): its exit status
 * (0, 2 a wrong line, 3 a runtime failure), its output (from malloc, the
 * server frees it), the message of a failing line, and whether the line
 * ended the session (`quit`).
 */
typedef struct serve_console_result {
    int status;
    char *text;
    size_t len;
    char error[2048];
    bool quit;
} serve_console_result;

/* How the server runs. Start from serve_default_def(). */
typedef struct serve_def {
    const char *endpoint;   /* NULL: ipc:// on a socket file of the run (docs/protocol.md) */
    bool listen_any;        /* allow a tcp:// host that is not a loopback address */
    double timeout;         /* s of wall clock a tick waits; 0: each entry's (default 0) */
    double connect_timeout; /* s of wall clock for every module's hello (default 30) */
    double realtime;        /* 0: lockstep as fast as the modules go (default); > 0:
                               simulated time paced at this many times the wall clock */
    bool no_modules;        /* refuse a scenario that names module commands */
    bool announce;          /* print the endpoint on stderr (marie serve) */
    /* A console drives the run (docs/protocol.md, "Consoles"): time does not
       advance by itself; each line a console sends is given to console(),
       which runs it on the instance (marie serve --console: the
       interpreter of marie repl). NULL: no console, the run goes by
       itself. commands and pmc_calls (NULL-ended) are sent to the console
       for its completion. */
    int (*console)(void *ctx, sim_instance *s, const char *line, serve_console_result *r);
    void *console_ctx;
    const char *const *console_commands;
    const char *const *console_pmc_calls;
    /* Filled by the run: exchanges (tick sent to reply taken) and their
       wall time, s. */
    long exchanges;
    double exchange_wall;
} serve_def;

serve_def serve_default_def(void);

/*
 * Checks an endpoint as the server would bind it: ipc://PATH (a socket
 * file path of at most 107 bytes) or tcp://HOST:PORT with HOST a loopback
 * address unless listen_any. 0, or -1 with the reason in err.
 */
int serve_check_endpoint(const char *endpoint, bool listen_any, char *err, size_t errlen);

/*
 * sim_run() of a bound scenario with its modules: the server binds its
 * endpoint, starts the modules that have a command (their stdout and
 * stderr in DIR/module-NAME.stderr, listed in the manifest), waits for
 * every module's hello, runs the scenario in lockstep with them, ends them
 * and removes its socket file. def->no_modules refuses a scenario naming
 * module commands (SIM_E_PLUGIN). def's exchange figures are filled in.
 * The statuses are sim_run()'s.
 */
sim_status serve_run(const sim_scenario *sc, const world_db *w, const sim_run_def *run,
                     serve_def *def, sim_run_result *res, char *err, size_t errlen);

/*
 * The console's end of the connection (marie repl --connect): a socket
 * connected to a `marie serve --console` at endpoint (any address: the
 * console goes where it is told), or NULL with the reason in err. send
 * sends one message (0, or -1); recv waits up to timeout s (< 0: no
 * bound) for the next and returns it NUL-ended, from malloc, its length
 * in *len, or NULL on timeout or failure. close frees it, what was sent
 * last delivered first (for up to 2 s).
 */
typedef struct serve_console serve_console;
serve_console *serve_console_connect(const char *endpoint, char *err, size_t errlen);
int serve_console_send(serve_console *c, const char *text, size_t len);
char *serve_console_recv(serve_console *c, double timeout, size_t *len);
void serve_console_close(serve_console *c);

/*
 * Checks and parses one message a module could send (the fuzz target's
 * entry): 0 when it is a valid hello, reply, bye, console or command,
 * else -1 with the
 * protocol's error code and message.
 */
int serve_parse_message(const char *buf, size_t len, char *code, size_t codelen, char *err,
                        size_t errlen);

#endif
