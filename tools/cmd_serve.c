/* cmd_serve.c - `marie serve SCENARIO --out DIR [options]`: a scenario run in
   lockstep with its modules, processes of their own that drive its robots
   over ZeroMQ (docs/protocol.md); also what `marie run` does with a scenario
   that names modules (cmd_serve_run). */
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmd_priv.h"
#include "repl_priv.h"
#include "serve.h"
#include "sim.h"

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void help(FILE *f)
{
    fprintf(f, "usage: marie serve SCENARIO --out DIR [--set PATH=VALUE]... [--seed N]\n"
               "                   [--duration S] [--endpoint EP] [--listen-any] [--timeout S]\n"
               "                   [--connect-timeout S] [--realtime [FACTOR]] [--force]\n"
               "                   [--no-frames] [--no-plugins] [--no-modules] [--console]\n"
               "                   [--quiet]\n\n"
               "Runs a scenario as `marie run` does, with a time manager for its modules\n"
               "(`modules:`): programs of their own that drive the robots over ZeroMQ, in\n"
               "lockstep (docs/protocol.md). Modules with a `command` are started (their\n"
               "output in DIR/module-NAME.stderr); the others are waited for: start them by\n"
               "hand (in a debugger, say) against the endpoint printed. Simulated time\n"
               "advances once every module due has replied, so the same modules and seed\n"
               "give the same outputs.\n\n"
               "  --endpoint EP    ipc://PATH or tcp://HOST:PORT (default: ipc:// on\n"
               "                   DIR/serve.sock); a tcp host that is not a loopback address\n"
               "                   is refused without --listen-any\n"
               "  --listen-any     allow a tcp endpoint on any address\n"
               "  --timeout S      seconds of wall clock a tick waits for its reply, for every\n"
               "                   module (default: each entry's `timeout`, 10)\n"
               "  --connect-timeout S  seconds of wall clock for every module's hello (30)\n"
               "  --realtime [FACTOR]  pace simulated time at FACTOR (default 1) times the\n"
               "                   wall clock, at the modules' ticks; lockstep as fast as the\n"
               "                   modules go is the default\n"
               "  --no-modules     refuse a scenario that names module commands (exit 2)\n"
               "  --console        time does not run by itself: a console (marie repl\n"
               "                   --connect EP) drives it with the commands of marie repl,\n"
               "                   the modules exchanging as it steps; its quit (or its\n"
               "                   going) ends the run, the outputs finished as always\n"
               "  --out, --set, --seed, --duration, --force, --no-frames, --no-plugins,\n"
               "  --quiet          as for `marie run`\n\n"
               "Exit status: 0 done, 2 bad scenario, world or option, 3 runtime failure (a\n"
               "module's fault with `on_fault: end` among them; also in summary.json),\n"
               "4 interrupted.\n");
}

sim_status cmd_serve_run(const sim_scenario *sc, const world_db *w, const sim_run_def *def,
                         bool no_modules, sim_run_result *res, char *err, size_t errlen)
{
    serve_def sd = serve_default_def();
    sd.no_modules = no_modules;
    return serve_run(sc, w, def, &sd, res, err, errlen);
}

void cmd_print_modules(const sim_scenario *sc, const world_db *w)
{
    if (!sc->nmodules) {
        printf("modules: none\n");
        return;
    }
    int commands = 0;
    for (int i = 0; i < sc->nmodules; i++)
        commands += sc->modules[i].argc > 0;
    printf("modules: %d, %d started by marie run and marie serve, their programs running with "
           "your rights (--no-modules refuses them)\n",
           sc->nmodules, commands);
    for (int i = 0; i < sc->nmodules; i++) {
        const sim_module_entry *e = &sc->modules[i];
        int r = e->robot_index;
        printf("  %s: robot %s, rate %g Hz, latency %g s, phase %g s, timeout %g s, on_fault %s, ",
               e->name, r >= 0 && r < w->nrobots ? w->robots[r].name : "?", e->rate, e->latency,
               e->phase, e->timeout, e->on_fault_continue ? "continue" : "end");
        if (!e->argc)
            printf("started by hand (marie serve waits for it)\n");
        for (int k = 0; k < e->argc; k++)
            printf("%s%s", e->argv[k], k + 1 < e->argc ? " " : "\n");
    }
}

/* A positive finite number of an option; false with a message when not. */
static bool seconds(const char *opt, const char *arg, double *out)
{
    char *end;
    double v = strtod(arg, &end);
    if (end == arg || *end || !isfinite(v) || v <= 0 || v > 1e6) {
        fprintf(stderr, "marie serve: %s '%s': a number of seconds in (0, 1e6]\n", opt, arg);
        return false;
    }
    *out = v;
    return true;
}

/* The console's session: the interpreter of marie repl over the server's
   instance, made at the console's first line (time has not run yet). */
typedef struct console_ctx {
    repl_session rs;
    bool open;
    const world_db *w;
    const sim_scenario *sc;
    const char *path;
} console_ctx;

static int console_line(void *ctx, sim_instance *s, const char *line, serve_console_result *r)
{
    console_ctx *c = ctx;
    r->text = NULL;
    r->len = 0;
    r->quit = false;
    r->error[0] = '\0';
    if (!c->open) {
        if ((r->status = repl_attach(&c->rs, s, c->w, c->sc, c->path, r->error, sizeof r->error)))
            return r->status;
        c->open = true;
    }
    FILE *out = open_memstream(&r->text, &r->len);
    if (!out) {
        snprintf(r->error, sizeof r->error, "repl: out of memory");
        return r->status = REPL_E_RUNTIME;
    }
    r->status = repl_exec(&c->rs, line, out);
    /* Events between lines (a module's) are not the console's output. */
    c->rs.out = NULL;
    if (fclose(out) && !r->status) {
        snprintf(r->error, sizeof r->error, "repl: out of memory");
        r->status = REPL_E_RUNTIME;
    } else if (r->status) {
        snprintf(r->error, sizeof r->error, "%s", c->rs.err);
    }
    r->quit = c->rs.quit;
    return r->status;
}

static int serve_scenario(const char *scenario, const char *const *sets, int nsets,
                          sim_run_def *def, serve_def *sd)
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
    int rc = 2;
    if (sim_scenario_load_world(&sc, &w, err, sizeof err) ||
        sim_scenario_bind(&sc, &w, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        goto done;
    }
    struct sigaction sa = {0};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    def->stop = &stop_requested;
    console_ctx con = {.w = &w, .sc = &sc, .path = scenario};
    const char *commands[64];
    if (sd->console) {
        int n = 0;
        for (const repl_cmd *c = repl_commands; c->name && n < 63; c++)
            commands[n++] = c->name;
        commands[n] = NULL;
        sd->console_ctx = &con;
        sd->console_commands = commands;
        sd->console_pmc_calls = repl_pmc_calls;
    }
    sim_run_result res;
    sim_status st = serve_run(&sc, &w, def, sd, &res, err, sizeof err);
    if (con.open)
        repl_close(&con.rs);
    rc = st == SIM_OK                                                 ? 0
         : st == SIM_E_STOPPED                                        ? 4
         : st == SIM_E_ARG || st == SIM_E_INPUT || st == SIM_E_PLUGIN ? 2
                                                                      : 3;
    if (rc)
        fprintf(stderr, "marie serve: %s\n", err);
    else
        fprintf(stderr,
                "marie serve: %.3f s simulated in %.3f s (%.1fx real time), %ld "
                "exchanges with %d module%s, %ld events -> %s\n",
                res.sim_time, res.wall_time, res.real_time_factor, sd->exchanges, sc.nmodules,
                sc.nmodules == 1 ? "" : "s", res.events, def->out_dir);
done:
    world_free(&w);
    sim_scenario_free(&sc);
    free(resolved);
    return rc;
}

int cmd_serve(int argc, char **argv)
{
    const char *scenario = NULL;
    sim_run_def def = sim_run_default_def();
    def.progress = isatty(STDERR_FILENO);
    serve_def sd = serve_default_def();
    sd.announce = true;
    const char **sets = calloc((size_t)argc, sizeof *sets);
    char **made = calloc((size_t)argc, sizeof *made);
    int nsets = 0, nmade = 0, rc = 2;
    if (!sets || !made) {
        fprintf(stderr, "marie serve: out of memory\n");
        free(sets);
        free(made);
        return 3;
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        bool has = i + 1 < argc;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help(stdout);
            rc = 0;
            goto done;
        } else if (!strcmp(a, "--out") && has) {
            def.out_dir = argv[++i];
        } else if (!strcmp(a, "--set") && has) {
            sets[nsets++] = argv[++i];
        } else if ((!strcmp(a, "--seed") || !strcmp(a, "--duration")) && has) {
            size_t len = strlen(argv[i + 1]) + 16;
            if (!(made[nmade] = malloc(len))) {
                fprintf(stderr, "marie serve: out of memory\n");
                rc = 3;
                goto done;
            }
            snprintf(made[nmade], len, "%s=%s", a + 2, argv[i + 1]);
            sets[nsets++] = made[nmade++];
            i++;
        } else if (!strcmp(a, "--endpoint") && has) {
            sd.endpoint = argv[++i];
        } else if (!strcmp(a, "--listen-any")) {
            sd.listen_any = true;
        } else if (!strcmp(a, "--timeout") && has) {
            if (!seconds(a, argv[++i], &sd.timeout))
                goto done;
        } else if (!strcmp(a, "--connect-timeout") && has) {
            if (!seconds(a, argv[++i], &sd.connect_timeout))
                goto done;
        } else if (!strcmp(a, "--realtime")) {
            sd.realtime = 1;
            if (has && argv[i + 1][0] != '-' && strtod(argv[i + 1], NULL) != 0 &&
                !seconds("--realtime", argv[++i], &sd.realtime))
                goto done;
        } else if (!strcmp(a, "--force")) {
            def.force = true;
        } else if (!strcmp(a, "--no-frames")) {
            def.no_frames = true;
        } else if (!strcmp(a, "--no-plugins")) {
            def.no_plugins = true;
        } else if (!strcmp(a, "--no-modules")) {
            sd.no_modules = true;
        } else if (!strcmp(a, "--console")) {
            sd.console = console_line;
        } else if (!strcmp(a, "--quiet")) {
            def.progress = false;
        } else if (a[0] == '-' || scenario) {
            fprintf(stderr, "marie serve: unexpected argument '%s'\n", a);
            help(stderr);
            goto done;
        } else {
            scenario = a;
        }
    }
    if (!scenario || !def.out_dir) {
        fprintf(stderr, "marie serve: %s\n", !scenario ? "missing SCENARIO" : "missing --out DIR");
        help(stderr);
        goto done;
    }
    char err[512];
    if (sd.endpoint && serve_check_endpoint(sd.endpoint, sd.listen_any, err, sizeof err)) {
        fprintf(stderr, "marie serve: --endpoint: %s\n", err);
        goto done;
    }
    rc = serve_scenario(scenario, sets, nsets, &def, &sd);
done:
    for (int i = 0; i < nmade; i++)
        free(made[i]);
    free(made);
    free(sets);
    return rc;
}
