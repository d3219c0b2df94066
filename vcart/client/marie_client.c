/*
 * marie_client.c - the connection of a module to marie's module server
 * (docs/protocol.md): hello and welcome, each tick's inputs read into what
 * the proxies answer, the reply with the calls queued, the end.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zmq.h>

#include "client_priv.h"

/* A module's message, at most (docs/protocol.md). */
#define MC_MAX_BYTES 65536

mc_options mc_default_options(void)
{
    return (mc_options){.endpoint = NULL,
                        .name = NULL,
                        .robot = NULL,
                        .rate = -1,
                        .latency = -1,
                        .subscribe = MC_SUB_DEFAULT,
                        .nsensors = 0,
                        .sensors = NULL,
                        .timeout = 3600};
}

void mc_num(char *buf, size_t len, double v)
{
    if (v == 0 || !isfinite(v))
        snprintf(buf, len, "0");
    else
        snprintf(buf, len, "%.17g", v);
}

static int fail(char *err, size_t errlen, const char *fmt, const char *a, const char *b)
{
    snprintf(err, errlen, fmt, a, b);
    return -1;
}

/* Receives one message within the client's timeout, parsed. */
static json_t *receive(mc_client *c, char *err, size_t errlen)
{
    zmq_pollitem_t it = {.socket = c->sock, .events = ZMQ_POLLIN};
    int rc = zmq_poll(&it, 1, (long)(c->timeout * 1000));
    if (rc <= 0) {
        snprintf(err, errlen, "no message from the server within %g s", c->timeout);
        return NULL;
    }
    zmq_msg_t m;
    zmq_msg_init(&m);
    if (zmq_msg_recv(&m, c->sock, 0) < 0) {
        fail(err, errlen, "receiving: %s%s", zmq_strerror(errno), "");
        zmq_msg_close(&m);
        return NULL;
    }
    json_error_t je;
    json_t *o = json_loadb(zmq_msg_data(&m), zmq_msg_size(&m), 0, &je);
    zmq_msg_close(&m);
    if (!o || !json_is_object(o)) {
        json_decref(o);
        fail(err, errlen, "the server's message is not a JSON object%s%s", "", "");
        return NULL;
    }
    return o;
}

static const char *str(json_t *o, const char *k)
{
    const char *s = json_string_value(json_object_get(o, k));
    return s ? s : "";
}

static double num(json_t *o, const char *k)
{
    return json_number_value(json_object_get(o, k));
}

/* An error from the server, as a message. */
static int server_error(json_t *o, char *err, size_t errlen)
{
    snprintf(err, errlen, "server: %s: %s", str(o, "code"), str(o, "error"));
    return -1;
}

static int send_text(mc_client *c, const char *text, size_t len, char *err, size_t errlen)
{
    if (len > MC_MAX_BYTES) {
        snprintf(err, errlen, "message of %zu bytes: at most %d", len, MC_MAX_BYTES);
        return -1;
    }
    if (zmq_send(c->sock, text, len, 0) < 0)
        return fail(err, errlen, "sending: %s%s", zmq_strerror(errno), "");
    return 0;
}

static int hello(mc_client *c, const mc_options *o, const char *name, char *err, size_t errlen)
{
    json_t *h = json_pack("{s:i, s:s, s:s}", "v", 1, "type", "hello", "name", name);
    if (o->robot)
        json_object_set_new(h, "robot", json_string(o->robot));
    if (o->rate >= 0)
        json_object_set_new(h, "rate", json_real(o->rate));
    if (o->latency >= 0)
        json_object_set_new(h, "latency", json_real(o->latency));
    static const char *const words[] = {"pose", "status", "events", "sensors", "pmc", "truth"};
    json_t *sub = json_array();
    for (int i = 0; i < 6; i++)
        if (o->subscribe & (1u << i))
            json_array_append_new(sub, json_string(words[i]));
    json_object_set_new(h, "subscribe", sub);
    if (o->nsensors > 0) {
        json_t *s = json_array();
        for (int i = 0; i < o->nsensors; i++)
            json_array_append_new(s, json_string(o->sensors[i]));
        json_object_set_new(h, "sensors", s);
    }
    char *text = json_dumps(h, JSON_COMPACT);
    json_decref(h);
    if (!text)
        return fail(err, errlen, "out of memory%s%s", "", "");
    int rc = send_text(c, text, strlen(text), err, errlen);
    free(text);
    if (rc)
        return -1;
    json_t *w = receive(c, err, errlen);
    if (!w)
        return -1;
    if (!strcmp(str(w, "type"), "error")) {
        server_error(w, err, errlen);
        json_decref(w);
        return -1;
    }
    if (strcmp(str(w, "type"), "welcome")) {
        json_decref(w);
        return fail(err, errlen, "expected a welcome from the server%s%s", "", "");
    }
    snprintf(c->name, sizeof c->name, "%s", str(w, "name"));
    snprintf(c->robot, sizeof c->robot, "%s", str(w, "robot"));
    c->rate = num(w, "rate");
    c->latency = num(w, "latency");
    c->duration = num(w, "duration");
    c->vcart_period = num(w, "vcart_period");
    c->pmc_period = num(w, "pmc_sample_period");
    c->seed = (unsigned long long)json_integer_value(json_object_get(w, "seed"));
    json_decref(w);
    return 0;
}

int mc_connect(const mc_options *o, mc_client **out, char *err, size_t errlen)
{
    *out = NULL;
    mc_options d = mc_default_options();
    if (!o)
        o = &d;
    const char *ep = o->endpoint ? o->endpoint : getenv("MARIE_ENDPOINT");
    const char *name = o->name ? o->name : getenv("MARIE_MODULE");
    if (!ep || !ep[0])
        return fail(err, errlen, "no endpoint: set MARIE_ENDPOINT (marie serve prints it)%s%s", "",
                    "");
    if (!name || !name[0])
        return fail(err, errlen,
                    "no module name: set MARIE_MODULE (the scenario's "
                    "modules.name)%s%s",
                    "", "");
    mc_client *c = calloc(1, sizeof *c);
    if (!c)
        return fail(err, errlen, "out of memory%s%s", "", "");
    c->timeout = o->timeout > 0 ? o->timeout : 3600;
    c->vc.c = c;
    c->board.c = c;
    int zero = 0;
    if (!(c->zctx = zmq_ctx_new()) || !(c->sock = zmq_socket(c->zctx, ZMQ_DEALER))) {
        mc_close(c);
        return fail(err, errlen, "cannot make a ZeroMQ socket: %s%s", zmq_strerror(errno), "");
    }
    zmq_setsockopt(c->sock, ZMQ_LINGER, &zero, sizeof zero);
    if (zmq_connect(c->sock, ep)) {
        fail(err, errlen, "cannot connect to %s: %s", ep, zmq_strerror(errno));
        mc_close(c);
        return -1;
    }
    if (hello(c, o, name, err, errlen)) {
        mc_close(c);
        return -1;
    }
    *out = c;
    return 0;
}

/* --- a tick's inputs ----------------------------------------------------------------- */

static unsigned mask_of(json_t *list)
{
    static const char *const names[] = {"front", "rear", "left", "right", "following"};
    unsigned m = 0;
    for (size_t i = 0; i < json_array_size(list); i++) {
        const char *s = json_string_value(json_array_get(list, i));
        for (int k = 0; s && k < 5; k++)
            if (!strcmp(s, names[k]))
                m |= 1u << k;
    }
    return m;
}

static vcart_event_kind kind_of(const char *s)
{
    for (int k = 0; k < VCART_EV_KINDS; k++)
        if (!strcmp(s, vcart_event_name((vcart_event_kind)k)))
            return (vcart_event_kind)k;
    return VCART_EV_INVALID_COMMAND;
}

static void read_events(mc_client *c, json_t *t)
{
    json_t *ev = json_object_get(t, "events");
    c->lost += (unsigned long)json_integer_value(json_object_get(t, "events_lost"));
    for (size_t i = 0; i < json_array_size(ev); i++) {
        json_t *e = json_array_get(ev, i);
        vcart_event x = {.kind = kind_of(str(e, "kind")),
                         .time = num(e, "t"),
                         .zone = (int)json_integer_value(json_object_get(e, "zone")),
                         .axis = (int)json_integer_value(json_object_get(e, "axis"))};
        snprintf(x.detail, sizeof x.detail, "%s", str(e, "detail"));
        if (c->qcount == MC_EVENTS) {
            c->qhead = (c->qhead + 1) % MC_EVENTS;
            c->qcount--;
            c->lost++;
        }
        c->queue[(c->qhead + c->qcount) % MC_EVENTS] = x;
        c->qcount++;
        if (c->cb)
            c->cb(c->cbctx, &x);
    }
}

static void read_pmc(mc_client *c, json_t *t)
{
    json_t *p = json_object_get(t, "pmc");
    for (size_t i = 0; i < json_array_size(p) && i < PMC_AXES; i++) {
        json_t *a = json_array_get(p, i), *f = json_object_get(a, "filter");
        mc_axis *x = &c->axis[i];
        x->position = (int32_t)json_integer_value(json_object_get(a, "position"));
        x->desired_position = (int32_t)json_integer_value(json_object_get(a, "desired_position"));
        x->integration_sum = (int32_t)json_integer_value(json_object_get(a, "integration_sum"));
        x->index_position = (int32_t)json_integer_value(json_object_get(a, "index_position"));
        x->velocity = num(a, "velocity");
        x->desired_velocity = num(a, "desired_velocity");
        x->output = num(a, "output");
        x->status = (uint8_t)json_integer_value(json_object_get(a, "status"));
        x->filter = (pmc_filter){(int)json_integer_value(json_object_get(f, "kp")),
                                 (int)json_integer_value(json_object_get(f, "ki")),
                                 (int)json_integer_value(json_object_get(f, "kd")),
                                 (int)json_integer_value(json_object_get(f, "il")),
                                 num(f, "derivative_interval")};
    }
}

static void read_tick(mc_client *c, json_t *t)
{
    json_decref(c->tick);
    c->tick = t;
    c->has_tick = true;
    c->replied = false;
    c->seq = json_integer_value(json_object_get(t, "seq"));
    c->tick_t = num(t, "tick");
    c->now = num(t, "now");
    json_t *p = json_object_get(t, "pose"), *s = json_object_get(t, "status");
    if (p)
        c->pose = (vcart_pose){num(p, "x"), num(p, "y"),     num(p, "theta"),
                               num(p, "v"), num(p, "omega"), num(p, "time")};
    if (s) {
        c->state =
            (vcart_state){.time = num(s, "time"),
                          .speed = num(s, "speed"),
                          .acceleration = num(s, "acceleration"),
                          .curvature = num(s, "curvature"),
                          .turn_rate = num(s, "turn_rate"),
                          .remaining = num(s, "remaining"),
                          .knuckle_angle = num(s, "knuckle_angle"),
                          .segment_active = json_is_true(json_object_get(s, "segment_active")),
                          .exceptions = mask_of(json_object_get(s, "exceptions")),
                          .bumpers = mask_of(json_object_get(s, "bumpers"))};
    }
    read_events(c, t);
    read_pmc(c, t);
}

int mc_wait_tick(mc_client *c, char *err, size_t errlen)
{
    for (;;) {
        json_t *m = receive(c, err, errlen);
        if (!m)
            return -1;
        const char *type = str(m, "type");
        if (!strcmp(type, "tick")) {
            read_tick(c, m);
            return 1;
        }
        if (!strcmp(type, "end")) {
            snprintf(c->end_reason, sizeof c->end_reason, "%s", str(m, "reason"));
            c->end_time = num(m, "time");
            c->has_tick = false;
            json_decref(m);
            return 0;
        }
        if (!strcmp(type, "error")) {
            server_error(m, err, errlen);
            c->replied = false;
            json_decref(m);
            return -1;
        }
        json_decref(m);
    }
}

int mc_queue(mc_client *c, const char *call)
{
    size_t n = strlen(call);
    if (c->ncalls >= 64 || c->len + n + 2 > MC_MAX_BYTES - 1024) {
        c->overflow = true;
        return -1;
    }
    if (c->len + n + 2 > c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 1024;
        while (cap < c->len + n + 2)
            cap *= 2;
        char *p = realloc(c->calls, cap);
        if (!p) {
            c->overflow = true;
            return -1;
        }
        c->calls = p;
        c->cap = cap;
    }
    if (c->len)
        c->calls[c->len++] = ',';
    memcpy(c->calls + c->len, call, n + 1);
    c->len += n;
    c->ncalls++;
    return 0;
}

int mc_reply(mc_client *c, const char *log, char *err, size_t errlen)
{
    if (!c->has_tick || c->replied)
        return fail(err, errlen, "no tick waits for a reply%s%s", "", "");
    if (c->overflow) {
        c->overflow = false;
        c->len = 0;
        c->ncalls = 0;
        return fail(err, errlen, "more calls than a reply holds (64); none sent%s%s", "", "");
    }
    char head[96];
    int hn =
        snprintf(head, sizeof head, "{\"v\":1,\"type\":\"reply\",\"seq\":%lld,\"calls\":[", c->seq);
    json_t *l = log ? json_string(log) : NULL;
    char *ltext = l ? json_dumps(l, JSON_ENCODE_ANY) : NULL;
    json_decref(l);
    size_t total = (size_t)hn + c->len + (ltext ? strlen(ltext) + 8 : 0) + 3;
    char *msg = malloc(total);
    if (!msg) {
        free(ltext);
        return fail(err, errlen, "out of memory%s%s", "", "");
    }
    int n = snprintf(msg, total, "%s%.*s]%s%s}", head, (int)c->len, c->calls ? c->calls : "",
                     ltext ? ",\"log\":" : "", ltext ? ltext : "");
    free(ltext);
    int rc = send_text(c, msg, (size_t)n, err, errlen);
    free(msg);
    c->len = 0;
    c->ncalls = 0;
    if (!rc)
        c->replied = true;
    return rc;
}

void mc_close(mc_client *c)
{
    if (!c)
        return;
    if (c->sock) {
        static const char bye[] = "{\"v\":1,\"type\":\"bye\"}";
        /* The bye is delivered before the socket goes (up to 1 s, should
           the server be gone). */
        int linger = 1000;
        zmq_setsockopt(c->sock, ZMQ_LINGER, &linger, sizeof linger);
        zmq_send(c->sock, bye, sizeof bye - 1, ZMQ_DONTWAIT);
        zmq_close(c->sock);
    }
    if (c->zctx)
        zmq_ctx_term(c->zctx);
    json_decref(c->tick);
    free(c->sensor_text);
    free(c->calls);
    free(c);
}

/* --- what the module reads ------------------------------------------------------------ */

vcart *mc_vcart(mc_client *c)
{
    return &c->vc;
}

pmc_board *mc_pmc(mc_client *c)
{
    return &c->board;
}

long long mc_seq(const mc_client *c)
{
    return c->seq;
}

double mc_tick_time(const mc_client *c)
{
    return c->tick_t;
}

double mc_now(const mc_client *c)
{
    return c->now;
}

const char *mc_robot(const mc_client *c)
{
    return c->robot;
}

double mc_rate(const mc_client *c)
{
    return c->rate;
}

double mc_latency(const mc_client *c)
{
    return c->latency;
}

double mc_duration(const mc_client *c)
{
    return c->duration;
}

unsigned long long mc_seed(const mc_client *c)
{
    return c->seed;
}

static json_t *reading(const mc_client *c, const char *name)
{
    return c->tick ? json_object_get(json_object_get(c->tick, "sensors"), name) : NULL;
}

const char *mc_sensor_json(mc_client *c, const char *name)
{
    json_t *r = reading(c, name);
    free(c->sensor_text);
    c->sensor_text = r ? json_dumps(r, JSON_COMPACT) : NULL;
    return c->sensor_text;
}

int mc_sensor_number(const mc_client *c, const char *name, const char *key, double *out)
{
    json_t *v = json_object_get(reading(c, name), key);
    if (!json_is_number(v))
        return -1;
    *out = json_number_value(v);
    return 0;
}

int mc_truth(const mc_client *c, double *x, double *y, double *theta)
{
    json_t *t = c->tick ? json_object_get(c->tick, "truth") : NULL;
    if (!t)
        return -1;
    *x = num(t, "x");
    *y = num(t, "y");
    *theta = num(t, "theta");
    return 0;
}

int mc_refused_count(const mc_client *c)
{
    return c->tick ? (int)json_array_size(json_object_get(c->tick, "refused")) : 0;
}

const char *mc_refused(const mc_client *c, int i, int *index, int *code)
{
    json_t *r = json_array_get(json_object_get(c->tick, "refused"), (size_t)i);
    if (!r)
        return NULL;
    if (index)
        *index = (int)json_integer_value(json_object_get(r, "index"));
    if (code)
        *code = (int)json_integer_value(json_object_get(r, "code"));
    return str(r, "error");
}

const char *mc_end_reason(const mc_client *c)
{
    return c->end_reason;
}

double mc_end_time(const mc_client *c)
{
    return c->end_time;
}
