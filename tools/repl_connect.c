/*
 * repl_connect.c - `marie repl --connect ENDPOINT`: the console of a
 * `marie serve --console` (docs/protocol.md, "Consoles"). Over the
 * connection of serve.h (serve_console_*), it says `console`, takes the
 * welcome (the names completion offers), then sends each line as a
 * `command` and prints the `output` that answers it: the text on stdout as
 * a local session prints it, the error kept for the front end to word.
 * The names are renewed by every output (a `mount` adds a sensor).
 */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "repl_priv.h"
#include "serve.h"

typedef struct remote {
    serve_console *con;
    char endpoint[512];
    char err[4096];
    bool quit, ended;
    json_t *welcome; /* commands, pmc_calls */
    json_t *robots;  /* the last names: [{"name", "sensors": [...]}] */
} remote;

/* The next message from the server, as JSON (a wait of timeout s, < 0: no
   bound). NULL with r->err on a timeout or a message that is not one. */
static json_t *receive(remote *r, double timeout)
{
    size_t len;
    char *text = serve_console_recv(r->con, timeout, &len);
    if (text) {
        json_error_t je;
        json_t *o = json_loadb(text, len, 0, &je);
        free(text);
        if (!o || !json_is_object(o)) {
            json_decref(o);
            snprintf(r->err, sizeof r->err,
                     "%s: the server sent a message that is not a JSON object", r->endpoint);
            return NULL;
        }
        return o;
    }
    snprintf(r->err, sizeof r->err,
             "no answer from %s within %g s (is a marie serve --console listening there?)",
             r->endpoint, timeout);
    return NULL;
}

static const char *str_of(json_t *o, const char *key)
{
    json_t *v = json_object_get(o, key);
    return json_is_string(v) ? json_string_value(v) : NULL;
}

/* An `error` or `end` of the server, in r->err; true when o is one. */
static bool server_said(remote *r, json_t *o)
{
    const char *type = str_of(o, "type");
    if (type && !strcmp(type, "error")) {
        snprintf(r->err, sizeof r->err, "%s: %s: %s", r->endpoint,
                 str_of(o, "code") ? str_of(o, "code") : "?",
                 str_of(o, "error") ? str_of(o, "error") : "?");
        return true;
    }
    if (type && !strcmp(type, "end")) {
        r->ended = true;
        snprintf(r->err, sizeof r->err, "%s: the run ended (%s)", r->endpoint,
                 str_of(o, "reason") ? str_of(o, "reason") : "?");
        return true;
    }
    return false;
}

static void send_text(remote *r, const char *text)
{
    serve_console_send(r->con, text, strlen(text));
}

/* --- the front's calls ------------------------------------------------------- */

static int remote_exec(void *ctx, const char *line)
{
    remote *r = ctx;
    r->err[0] = '\0';
    size_t n = strcspn(line, "\r\n");
    json_t *cmd =
        json_pack("{s:i,s:s,s:s%}", "v", MARIE_PROTO_VERSION, "type", "command", "line", line, n);
    char *text = cmd ? json_dumps(cmd, JSON_COMPACT) : NULL;
    json_decref(cmd);
    if (!text) {
        snprintf(r->err, sizeof r->err, "repl: the line is not UTF-8 text");
        return REPL_E_USAGE;
    }
    send_text(r, text);
    free(text);
    json_t *o = receive(r, -1);
    if (!o)
        return r->ended = true, REPL_E_RUNTIME;
    if (server_said(r, o)) {
        json_decref(o);
        return REPL_E_RUNTIME;
    }
    const char *out = str_of(o, "text"), *err = str_of(o, "error");
    json_t *st = json_object_get(o, "status");
    int status = json_is_integer(st) ? (int)json_integer_value(st) : REPL_E_RUNTIME;
    if (out)
        fwrite(out, 1, json_string_length(json_object_get(o, "text")), stdout);
    fflush(stdout);
    snprintf(r->err, sizeof r->err, "%s", err ? err : "");
    r->quit = json_is_true(json_object_get(o, "quit"));
    const char *end = str_of(o, "end");
    if (end && !r->quit) {
        r->ended = true;
        fprintf(stderr, "marie repl: the served run ended (%s) at t = %.6f s\n", end,
                json_number_value(json_object_get(o, "time")));
    }
    json_t *robots = json_object_get(o, "robots");
    if (json_is_array(robots)) {
        json_decref(r->robots);
        r->robots = json_incref(robots);
    }
    json_decref(o);
    return status;
}

static const char *remote_err(void *ctx)
{
    return ((remote *)ctx)->err;
}

static bool remote_done(void *ctx)
{
    remote *r = ctx;
    return r->quit || r->ended;
}

static const char *word(json_t *list, int i)
{
    json_t *v = json_array_get(list, (size_t)i);
    return json_is_string(v) ? json_string_value(v) : NULL;
}

static const char *remote_command(void *ctx, int i)
{
    return word(json_object_get(((remote *)ctx)->welcome, "commands"), i);
}

static const char *remote_pmc_call(void *ctx, int i)
{
    return word(json_object_get(((remote *)ctx)->welcome, "pmc_calls"), i);
}

static int remote_robots(void *ctx)
{
    return (int)json_array_size(((remote *)ctx)->robots);
}

static const char *remote_robot(void *ctx, int i)
{
    return str_of(json_array_get(((remote *)ctx)->robots, (size_t)i), "name");
}

static int remote_sensors(void *ctx, int robot)
{
    json_t *r = json_array_get(((remote *)ctx)->robots, (size_t)robot);
    return (int)json_array_size(json_object_get(r, "sensors"));
}

static const char *remote_sensor(void *ctx, int robot, int k)
{
    json_t *r = json_array_get(((remote *)ctx)->robots, (size_t)robot);
    return word(json_object_get(r, "sensors"), k);
}

static int remote_find_robot(void *ctx, const char *name)
{
    for (int i = 0; i < remote_robots(ctx); i++)
        if (remote_robot(ctx, i) && !strcmp(remote_robot(ctx, i), name))
            return i;
    return -1;
}

/* --- connecting ------------------------------------------------------------------ */

static void free_remote(remote *r)
{
    serve_console_close(r->con);
    json_decref(r->welcome);
    json_decref(r->robots);
    free(r);
}

int repl_connect(const char *endpoint, double timeout, repl_front *f, char *err, size_t errlen)
{
    char why[512];
    if (serve_check_endpoint(endpoint, true, why, sizeof why)) {
        snprintf(err, errlen, "--connect: %s", why);
        return REPL_E_USAGE;
    }
    if (strlen(endpoint) >= 512) {
        snprintf(err, errlen, "--connect: an endpoint of at most 511 bytes");
        return REPL_E_USAGE;
    }
    remote *r = calloc(1, sizeof *r);
    if (!r) {
        snprintf(err, errlen, "out of memory");
        return REPL_E_RUNTIME;
    }
    snprintf(r->endpoint, sizeof r->endpoint, "%s", endpoint);
    if (!(r->con = serve_console_connect(endpoint, err, errlen))) {
        free_remote(r);
        return REPL_E_RUNTIME;
    }
    char hello[64];
    snprintf(hello, sizeof hello, "{\"v\":%d,\"type\":\"console\"}", MARIE_PROTO_VERSION);
    send_text(r, hello);
    json_t *o = receive(r, timeout);
    const char *type = o ? str_of(o, "type") : NULL;
    if (!o || server_said(r, o) || !type || strcmp(type, "console_welcome")) {
        snprintf(err, errlen, "%s", o && !r->err[0] ? "the server's answer is no welcome" : r->err);
        json_decref(o);
        r->ended = true; /* nothing to say bye to */
        free_remote(r);
        return REPL_E_RUNTIME;
    }
    r->welcome = o;
    r->robots = json_incref(json_object_get(o, "robots"));
    const char *sc = str_of(o, "scenario");
    *f = (repl_front){.ctx = r,
                      .source = sc ? sc : r->endpoint,
                      .exec = remote_exec,
                      .err = remote_err,
                      .done = remote_done,
                      .command = remote_command,
                      .pmc_call = remote_pmc_call,
                      .robots = remote_robots,
                      .robot = remote_robot,
                      .sensors = remote_sensors,
                      .sensor = remote_sensor,
                      .find_robot = remote_find_robot};
    return REPL_OK;
}

void repl_disconnect(repl_front *f)
{
    remote *r = f->ctx;
    if (!r->quit && !r->ended) {
        char bye[64];
        snprintf(bye, sizeof bye, "{\"v\":%d,\"type\":\"bye\"}", MARIE_PROTO_VERSION);
        send_text(r, bye);
    }
    free_remote(r);
    f->ctx = NULL;
}
