/*
 * serve_msg.c - a module's messages read and checked (docs/protocol.md):
 * the size bounded before anything is parsed, one JSON object with
 * `"v": 1` and a known `type`, every field of the right type, finite and
 * in range; a reply's calls turned into the C structs of vcart.h and
 * pmc.h. Also the growing text buffer the server writes its messages in.
 */
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "serve_priv.h"

const char *const sv_exception_names[5] = {"front", "rear", "left", "right", "following"};

/* --- the output buffer ------------------------------------------------------------ */

static bool grow(sv_buf *b, size_t more)
{
    if (b->failed)
        return false;
    if (b->len + more + 1 <= b->cap)
        return true;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + more + 1)
        cap *= 2;
    if (b->limit && cap > b->limit + 1)
        cap = b->limit + 1;
    if (b->len + more + 1 > cap) {
        b->failed = true;
        return false;
    }
    char *p = realloc(b->p, cap);
    if (!p) {
        b->failed = true;
        return false;
    }
    b->p = p;
    b->cap = cap;
    return true;
}

void sv_put(sv_buf *b, const char *s, size_t n)
{
    if (!grow(b, n))
        return;
    memcpy(b->p + b->len, s, n);
    b->len += n;
    b->p[b->len] = '\0';
}

void sv_puts(sv_buf *b, const char *s)
{
    sv_put(b, s, strlen(s));
}

void sv_printf(sv_buf *b, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof tmp) {
        b->failed = true;
        return;
    }
    sv_put(b, tmp, (size_t)n);
}

void sv_num(sv_buf *b, double v)
{
    if (!isfinite(v)) {
        sv_puts(b, "null");
        return;
    }
    if (v == 0) {
        sv_puts(b, "0"); /* -0 too: one spelling */
        return;
    }
    sv_printf(b, "%.17g", v);
}

void sv_str(sv_buf *b, const char *s)
{
    sv_put(b, "\"", 1);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') {
            char e[2] = {'\\', (char)*p};
            sv_put(b, e, 2);
        } else if (*p < 0x20) {
            sv_printf(b, "\\u%04x", *p);
        } else {
            sv_put(b, (const char *)p, 1);
        }
    }
    sv_put(b, "\"", 1);
}

/* --- field readers ----------------------------------------------------------------- */

/* A context for messages: where in the message a field is. */
typedef struct where {
    char *err;
    size_t errlen;
    const char *code;
} where;

static int bad(where *w, const char *code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static int bad(where *w, const char *code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->err, w->errlen, fmt, ap);
    va_end(ap);
    w->code = code;
    return -1;
}

/* An optional number: absent keeps *out. */
static int num(where *w, json_t *o, const char *ctx, const char *key, double lo, double hi,
               double *out)
{
    json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_number(v))
        return bad(w, "invalid", "%s.%s: not a number", ctx, key);
    double x = json_number_value(v);
    if (!isfinite(x) || x < lo || x > hi)
        return bad(w, "invalid", "%s.%s: %g is outside %g..%g", ctx, key, x, lo, hi);
    *out = x;
    return 0;
}

/* An optional integer: absent keeps *out. */
static int integer(where *w, json_t *o, const char *ctx, const char *key, long long lo,
                   long long hi, long long *out)
{
    json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_integer(v))
        return bad(w, "invalid", "%s.%s: not an integer", ctx, key);
    long long x = json_integer_value(v);
    if (x < lo || x > hi)
        return bad(w, "invalid", "%s.%s: %lld is outside %lld..%lld", ctx, key, x, lo, hi);
    *out = x;
    return 0;
}

static int boolean(where *w, json_t *o, const char *ctx, const char *key, bool *out)
{
    json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_boolean(v))
        return bad(w, "invalid", "%s.%s: not true or false", ctx, key);
    *out = json_is_true(v);
    return 0;
}

/* An optional string of at most len - 1 bytes. */
static int string(where *w, json_t *o, const char *ctx, const char *key, char *out, size_t len)
{
    json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_string(v))
        return bad(w, "invalid", "%s.%s: not a string", ctx, key);
    size_t n = json_string_length(v);
    if (n == 0 || n >= len || strlen(json_string_value(v)) != n)
        return bad(w, "invalid", "%s.%s: %zu bytes, 1..%zu without NUL", ctx, key, n, len - 1);
    memcpy(out, json_string_value(v), n + 1);
    return 0;
}

/* --- hello --------------------------------------------------------------------------- */

static int parse_subscribe(where *w, json_t *list, unsigned *out)
{
    static const char *const words[] = {"pose", "status", "events", "sensors", "pmc", "truth"};
    if (!json_is_array(list))
        return bad(w, "invalid", "hello.subscribe: not a list");
    *out = 0;
    for (size_t i = 0; i < json_array_size(list); i++) {
        json_t *v = json_array_get(list, i);
        int k = -1;
        for (int j = 0; j < 6 && json_is_string(v); j++)
            if (!strcmp(json_string_value(v), words[j]))
                k = j;
        if (k < 0)
            return bad(w, "invalid",
                       "hello.subscribe[%zu]: not one of pose, status, events, "
                       "sensors, pmc, truth",
                       i);
        *out |= 1u << k;
    }
    return 0;
}

static int parse_hello(where *w, json_t *o, sv_msg *m)
{
    if (!json_object_get(o, "name"))
        return bad(w, "invalid", "hello.name: missing");
    if (string(w, o, "hello", "name", m->name, sizeof m->name) ||
        string(w, o, "hello", "robot", m->robot, sizeof m->robot))
        return -1;
    m->has_rate = json_object_get(o, "rate") != NULL;
    m->has_latency = json_object_get(o, "latency") != NULL;
    m->has_phase = json_object_get(o, "phase") != NULL;
    if (num(w, o, "hello", "rate", 1e-3, 1e5, &m->rate) ||
        num(w, o, "hello", "latency", 0, 10, &m->latency) ||
        num(w, o, "hello", "phase", 0, 1e7, &m->phase))
        return -1;
    m->subscribe = SV_SUB_DEFAULT;
    json_t *v = json_object_get(o, "subscribe");
    if (v && parse_subscribe(w, v, &m->subscribe))
        return -1;
    if ((v = json_object_get(o, "sensors"))) {
        if (!json_is_array(v) || json_array_size(v) > SV_MAX_PATTERNS)
            return bad(w, "invalid", "hello.sensors: not a list of at most %d names",
                       SV_MAX_PATTERNS);
        for (size_t i = 0; i < json_array_size(v); i++) {
            json_t *p = json_array_get(v, i);
            size_t n = json_is_string(p) ? json_string_length(p) : 0;
            if (n == 0 || n >= WORLD_NAME_MAX || strlen(json_string_value(p)) != n)
                return bad(w, "invalid", "hello.sensors[%zu]: not a name of 1..%d bytes", i,
                           WORLD_NAME_MAX - 1);
            memcpy(m->patterns[m->npatterns++], json_string_value(p), n + 1);
        }
    }
    return 0;
}

/* --- reply --------------------------------------------------------------------------- */

static int parse_exceptions(where *w, json_t *o, const char *ctx, unsigned *out)
{
    json_t *v = json_object_get(o, "exceptions");
    *out = VCART_EXC_ALL;
    if (!v)
        return 0;
    if (json_is_integer(v)) {
        long long x = json_integer_value(v);
        if (x < 0 || x > VCART_EXC_ALL)
            return bad(w, "invalid", "%s.exceptions: %lld is outside 0..%u", ctx, x, VCART_EXC_ALL);
        *out = (unsigned)x;
        return 0;
    }
    if (!json_is_array(v))
        return bad(w, "invalid", "%s.exceptions: neither a list of names nor a mask", ctx);
    *out = 0;
    for (size_t i = 0; i < json_array_size(v); i++) {
        json_t *e = json_array_get(v, i);
        int k = -1;
        for (int j = 0; j < 5 && json_is_string(e); j++)
            if (!strcmp(json_string_value(e), sv_exception_names[j]))
                k = j;
        if (k < 0)
            return bad(w, "invalid",
                       "%s.exceptions[%zu]: not one of front, rear, left, "
                       "right, following",
                       ctx, i);
        *out |= 1u << k;
    }
    return 0;
}

/* A word field among choices; its index in *out (absent: 0). */
static int choice(where *w, json_t *o, const char *ctx, const char *key, const char *const *words,
                  int n, int *out)
{
    json_t *v = json_object_get(o, key);
    *out = 0;
    if (!v)
        return 0;
    for (int i = 0; i < n && json_is_string(v); i++)
        if (!strcmp(json_string_value(v), words[i])) {
            *out = i;
            return 0;
        }
    return bad(w, "invalid", "%s.%s: not one of %s, %s%s%s", ctx, key, words[0], words[1],
               n > 2 ? ", " : "", n > 2 ? words[2] : "");
}

static int parse_pmc(where *w, json_t *o, const char *ctx, sv_call *c)
{
    static const char *const fns[] = {
        "set_filter",  "load_trajectory",    "start",          "stop",
        "define_home", "set_index_position", "set_breakpoint", "set_position_error_limit",
        "reset_status"};
    json_t *f = json_object_get(o, "fn");
    int k = -1;
    for (int i = 0; i < 9 && json_is_string(f); i++)
        if (!strcmp(json_string_value(f), fns[i]))
            k = i;
    if (k < 0)
        return bad(w, "invalid",
                   "%s.fn: not a PMC driver call (set_filter, load_trajectory, "
                   "start, stop, define_home, set_index_position, set_breakpoint, "
                   "set_position_error_limit, reset_status)",
                   ctx);
    c->fn = (sv_pmc_fn)k;
    long long axis = 0, mask = 0, kp = 0, ki = 0, kd = 0, il = 0, pos = 0, ticks = 0, bits = 0;
    const long long reg = 0x3FFFFFFF;
    if (integer(w, o, ctx, "axis", 0, PMC_AXES - 1, &axis) ||
        integer(w, o, ctx, "axis_mask", 0, (1 << PMC_AXES) - 1, &mask) ||
        integer(w, o, ctx, "kp", 0, 32767, &kp) || integer(w, o, ctx, "ki", 0, 32767, &ki) ||
        integer(w, o, ctx, "kd", 0, 32767, &kd) || integer(w, o, ctx, "il", 0, 32767, &il) ||
        integer(w, o, ctx, "position", -reg, reg, &pos) ||
        integer(w, o, ctx, "ticks", 0, reg, &ticks) || integer(w, o, ctx, "bits", 0, 255, &bits))
        return -1;
    c->axis = (int)axis;
    c->axis_mask = (unsigned)mask;
    c->filter = (pmc_filter){(int)kp, (int)ki, (int)kd, (int)il, 0};
    c->position = (int32_t)pos;
    c->ticks = (int32_t)ticks;
    c->bits = (uint8_t)bits;
    static const char *const modes[] = {"position", "velocity"};
    static const char *const kinds[] = {"smooth", "abrupt", "motor_off"};
    int mode = 0, kind = 0;
    if (num(w, o, ctx, "derivative_interval", 0, 1, &c->filter.derivative_interval) ||
        num(w, o, ctx, "acceleration", -1e12, 1e12, &c->trajectory.acceleration) ||
        num(w, o, ctx, "velocity", -1e12, 1e12, &c->trajectory.velocity) ||
        boolean(w, o, ctx, "relative", &c->relative) || boolean(w, o, ctx, "stop", &c->stop) ||
        choice(w, o, ctx, "mode", modes, 2, &mode) || choice(w, o, ctx, "kind", kinds, 3, &kind))
        return -1;
    c->trajectory.mode = (pmc_mode)mode;
    c->trajectory.position = c->position;
    c->trajectory.relative = c->relative;
    c->stop_kind = (pmc_stop_kind)kind;
    return 0;
}

static int parse_call(where *w, json_t *o, int index, sv_call *c)
{
    static const char *const calls[] = {"bicycle", "wheelchair", "stop",
                                        "reset",   "set_pose",   "pmc"};
    char ctx[32];
    snprintf(ctx, sizeof ctx, "calls[%d]", index);
    if (!json_is_object(o))
        return bad(w, "invalid", "%s: not an object", ctx);
    json_t *v = json_object_get(o, "call");
    int k = -1;
    for (int i = 0; i < 6 && json_is_string(v); i++)
        if (!strcmp(json_string_value(v), calls[i]))
            k = i;
    if (k < 0)
        return bad(w, "invalid",
                   "%s.call: not one of bicycle, wheelchair, stop, reset, "
                   "set_pose, pmc",
                   ctx);
    memset(c, 0, sizeof *c);
    c->kind = (sv_call_kind)k;
    const double big = 1e9;
    switch (c->kind) {
    case SV_BICYCLE: {
        vcart_bicycle_segment *s = &c->bicycle;
        return num(w, o, ctx, "length", -big, big, &s->length) ||
                       num(w, o, ctx, "velocity", -big, big, &s->velocity) ||
                       num(w, o, ctx, "acceleration", -big, big, &s->acceleration) ||
                       num(w, o, ctx, "curvature", -big, big, &s->curvature) ||
                       num(w, o, ctx, "curvature_rate", -big, big, &s->curvature_rate)
                   ? -1
                   : 0;
    }
    case SV_WHEELCHAIR: {
        vcart_wheelchair_segment *s = &c->wheelchair;
        return num(w, o, ctx, "length", -big, big, &s->length) ||
                       num(w, o, ctx, "angle", -big, big, &s->angle) ||
                       num(w, o, ctx, "velocity", -big, big, &s->velocity) ||
                       num(w, o, ctx, "acceleration", -big, big, &s->acceleration) ||
                       num(w, o, ctx, "turn_rate", -big, big, &s->turn_rate) ||
                       num(w, o, ctx, "turn_acceleration", -big, big, &s->turn_acceleration)
                   ? -1
                   : 0;
    }
    case SV_STOP:
        return num(w, o, ctx, "acceleration", -big, big, &c->acceleration);
    case SV_RESET:
        return parse_exceptions(w, o, ctx, &c->exceptions);
    case SV_SET_POSE:
        return num(w, o, ctx, "x", -big, big, &c->x) || num(w, o, ctx, "y", -big, big, &c->y) ||
                       num(w, o, ctx, "theta", -big, big, &c->theta)
                   ? -1
                   : 0;
    case SV_PMC:
        return parse_pmc(w, o, ctx, c);
    }
    return 0;
}

static int parse_reply(where *w, json_t *o, sv_msg *m)
{
    json_t *v = json_object_get(o, "seq");
    if (!v || !json_is_integer(v) || json_integer_value(v) < 0)
        return bad(w, "invalid", "reply.seq: missing, or not a whole number >= 0");
    m->seq = json_integer_value(v);
    if ((v = json_object_get(o, "calls")) && !json_is_null(v)) {
        if (!json_is_array(v))
            return bad(w, "invalid", "reply.calls: not a list");
        if (json_array_size(v) > SV_MAX_CALLS)
            return bad(w, "invalid", "reply.calls: %zu calls, at most %d", json_array_size(v),
                       SV_MAX_CALLS);
        for (size_t i = 0; i < json_array_size(v); i++, m->ncalls++)
            if (parse_call(w, json_array_get(v, i), (int)i, &m->calls[i]))
                return -1;
    }
    if ((v = json_object_get(o, "log")) && !json_is_null(v)) {
        if (!json_is_string(v) || json_string_length(v) > SV_LOG_MAX ||
            strlen(json_string_value(v)) != json_string_length(v))
            return bad(w, "invalid", "reply.log: not a text of at most %d bytes", SV_LOG_MAX);
        memcpy(m->log, json_string_value(v), json_string_length(v) + 1);
        m->has_log = true;
    }
    return 0;
}

/* A console's line: text without NUL, newline or carriage return. */
static int parse_command(where *w, json_t *o, sv_msg *m)
{
    json_t *v = json_object_get(o, "line");
    if (!v || !json_is_string(v))
        return bad(w, "invalid", "command.line: missing or not a string");
    size_t n = json_string_length(v);
    const char *t = json_string_value(v);
    if (n >= SV_LINE_MAX)
        return bad(w, "invalid", "command.line: %zu bytes, at most %d", n, SV_LINE_MAX - 1);
    if (strlen(t) != n || strpbrk(t, "\r\n"))
        return bad(w, "invalid", "command.line: one line (no NUL, newline or carriage return)");
    memcpy(m->line, t, n + 1);
    return 0;
}

int sv_parse(const char *buf, size_t len, sv_msg *out, const char **code, char *err, size_t errlen)
{
    where w = {err, errlen, NULL};
    memset(out, 0, offsetof(sv_msg, calls));
    out->ncalls = 0;
    out->has_log = false;
    out->line[0] = '\0';
    if (len > MARIE_PROTO_MAX_BYTES) {
        bad(&w, "oversized", "message of %zu bytes: at most %d", len, MARIE_PROTO_MAX_BYTES);
        *code = w.code;
        return -1;
    }
    json_error_t je;
    json_t *o = json_loadb(buf, len, JSON_REJECT_DUPLICATES, &je);
    int rc = 0;
    json_t *v;
    if (!o)
        rc = bad(&w, "malformed", "not JSON: %s at byte %d", je.text, je.position);
    else if (!json_is_object(o))
        rc = bad(&w, "malformed", "not a JSON object");
    else if (!(v = json_object_get(o, "v")) || !json_is_integer(v) ||
             json_integer_value(v) != MARIE_PROTO_VERSION)
        rc = bad(&w, "malformed", "\"v\": missing or not %d (the protocol's version)",
                 MARIE_PROTO_VERSION);
    else if (!(v = json_object_get(o, "type")) || !json_is_string(v))
        rc = bad(&w, "malformed", "\"type\": missing or not a string");
    else if (!strcmp(json_string_value(v), "hello")) {
        out->type = SV_HELLO;
        rc = parse_hello(&w, o, out);
    } else if (!strcmp(json_string_value(v), "reply")) {
        out->type = SV_REPLY;
        rc = parse_reply(&w, o, out);
    } else if (!strcmp(json_string_value(v), "bye")) {
        out->type = SV_BYE;
    } else if (!strcmp(json_string_value(v), "console")) {
        out->type = SV_CONSOLE;
    } else if (!strcmp(json_string_value(v), "command")) {
        out->type = SV_COMMAND;
        rc = parse_command(&w, o, out);
    } else
        rc = bad(&w, "malformed", "\"type\": not hello, reply, bye, console or command");
    json_decref(o);
    *code = w.code;
    return rc;
}

int serve_parse_message(const char *buf, size_t len, char *code, size_t codelen, char *err,
                        size_t errlen)
{
    sv_msg *m = malloc(sizeof *m);
    if (!m) {
        snprintf(code, codelen, "invalid");
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    const char *c = NULL;
    int rc = sv_parse(buf, len, m, &c, err, errlen);
    snprintf(code, codelen, "%s", rc ? c : "");
    free(m);
    return rc;
}
