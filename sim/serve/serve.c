/*
 * serve.c - the module server (docs/protocol.md): one ZMQ_ROUTER socket,
 * the scenario's modules started and welcomed before time runs, each a
 * controller of the instance whose step sends its tick and waits for its
 * reply, faults (a module that ends, closes or stays silent) turned into
 * an event, the robot's brake and the scenario's ending, and the end of
 * the run told to every module. It takes part in sim_run() through the
 * run's hook, so that the run keeps its folder, writers and summary.
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>
#include <zmq.h>

#include "serve_priv.h"

#define ID_MAX 256
/* Wall-clock slice of a wait between looks at the modules' processes, s. */
#define SLICE 0.02

typedef struct sv_server sv_server;

typedef struct sv_module {
    sv_server *sv;
    const sim_module_entry *e;
    int robot;
    unsigned char id[ID_MAX];
    size_t idlen;
    bool welcomed;
    bool gone;   /* faulted: sent nothing more */
    bool closed; /* said bye before the end */
    pid_t pid;   /* 0: started by hand */
    bool reaped;
    int outfd;
    unsigned subscribe;
    int npatterns;
    char patterns[SV_MAX_PATTERNS][WORLD_NAME_MAX];
    long long seq;
    double timeout;                /* s of wall clock */
    int ctl, sampler;              /* controller ids, -1 none */
    sv_pmc_axis (*ring)[PMC_AXES]; /* the board's registers at each pending tick */
    int cap, head, count;
    sv_buf refused;
} sv_module;

struct sv_server {
    serve_def *def;
    const sim_run_def *run;
    const sim_scenario *sc;
    sim_instance *s;
    void *zctx, *sock;
    char endpoint[4200];
    char sockpath[128]; /* the socket file to remove, "" if none */
    bool sock_in_dir;   /* it is DIR/serve.sock, in the manifest */
    int n;
    sv_module *m;
    int nfiles;
    const char **files; /* the manifest's entries for the hook */
    char **file_store;
    sv_buf out;
    sv_msg *msg;
    bool started;
    bool fault_ended;
    double wall0;
    /* The console (serve_def.console): its identity once it said `console`,
       whether it was welcomed (once the run waits for it), the line it
       sent, and whether it has gone (bye). */
    bool has_console, console_welcomed, console_gone, has_line, driving, in_line;
    unsigned char console_id[ID_MAX];
    size_t console_idlen;
};

serve_def serve_default_def(void)
{
    return (serve_def){.endpoint = NULL,
                       .listen_any = false,
                       .timeout = 0,
                       .connect_timeout = 30,
                       .realtime = 0,
                       .no_modules = false,
                       .announce = false};
}

/* --- endpoints ----------------------------------------------------------------------- */

static bool loopback_host(const char *h, size_t n)
{
    if (n == 9 && !strncmp(h, "localhost", 9))
        return true;
    if (n == 5 && !strncmp(h, "[::1]", 5))
        return true;
    if (n < 7 || strncmp(h, "127.", 4))
        return false;
    for (size_t i = 4; i < n; i++)
        if (!(h[i] == '.' || (h[i] >= '0' && h[i] <= '9')))
            return false;
    return true;
}

int serve_check_endpoint(const char *ep, bool listen_any, char *err, size_t errlen)
{
    if (!strncmp(ep, "ipc://", 6)) {
        size_t n = strlen(ep + 6);
        if (n == 0 || n > 107) {
            snprintf(err, errlen, "endpoint %s: a socket file path of 1..107 bytes", ep);
            return -1;
        }
        return 0;
    }
    if (!strncmp(ep, "tcp://", 6)) {
        const char *h = ep + 6, *colon = strrchr(h, ':');
        if (!colon || colon == h || !colon[1]) {
            snprintf(err, errlen, "endpoint %s: tcp://HOST:PORT", ep);
            return -1;
        }
        if (!listen_any && !loopback_host(h, (size_t)(colon - h))) {
            snprintf(err, errlen,
                     "endpoint %s: %.*s is not a loopback address (127.x.x.x, "
                     "[::1], localhost); --listen-any allows it",
                     ep, (int)(colon - h), h);
            return -1;
        }
        return 0;
    }
    snprintf(err, errlen, "endpoint %s: ipc://PATH or tcp://HOST:PORT", ep);
    return -1;
}

/* The default endpoint: DIR/serve.sock when it fits, else one named with the pid. */
static void default_endpoint(sv_server *sv, const char *out_dir)
{
    char cwd[PATH_MAX] = "";
    char path[8400];
    if (out_dir[0] != '/' && !getcwd(cwd, sizeof cwd))
        cwd[0] = '\0';
    snprintf(path, sizeof path, "%s%s%s/serve.sock", cwd, cwd[0] ? "/" : "", out_dir);
    if (strlen(path) <= 107) {
        snprintf(sv->sockpath, sizeof sv->sockpath, "%s", path);
        sv->sock_in_dir = true;
        return;
    }
    const char *run = getenv("XDG_RUNTIME_DIR");
    snprintf(path, sizeof path, "%s/marie-%ld.sock", run && run[0] == '/' ? run : "/tmp",
             (long)getpid());
    if (strlen(path) > 107)
        snprintf(path, sizeof path, "/tmp/marie-%ld.sock", (long)getpid());
    snprintf(sv->sockpath, sizeof sv->sockpath, "%s", path);
}

/*
 * Whether the socket file may be made at path: absent, or a socket no one
 * listens at any more (a run that was killed), which is removed. Binding
 * would remove whatever is there (libzmq does): a file that is no socket,
 * or one another server listens at, is refused instead. 0, or -1.
 */
static int socket_file_free(const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (lstat(path, &st))
        return 0;
    if (!S_ISSOCK(st.st_mode)) {
        snprintf(err, errlen, "%s exists and is not a socket: it is not replaced", path);
        return -1;
    }
    struct sockaddr_un a = {.sun_family = AF_UNIX};
    snprintf(a.sun_path, sizeof a.sun_path, "%s", path);
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    int live = fd >= 0 && connect(fd, (const struct sockaddr *)&a, sizeof a) == 0;
    if (fd >= 0)
        close(fd);
    if (live) {
        snprintf(err, errlen, "%s: another server listens there", path);
        return -1;
    }
    unlink(path);
    return 0;
}

/* --- sending ------------------------------------------------------------------------- */

static void send_to(sv_server *sv, const unsigned char *id, size_t idlen, const char *text,
                    size_t len)
{
    if (zmq_send(sv->sock, id, idlen, ZMQ_SNDMORE) >= 0)
        zmq_send(sv->sock, text, len, 0);
}

static void send_error(sv_server *sv, const unsigned char *id, size_t idlen, long long seq,
                       const char *code, const char *what)
{
    sv_buf b = {.limit = 4096};
    sv_printf(&b, "{\"v\":%d,\"type\":\"error\",\"seq\":", MARIE_PROTO_VERSION);
    if (seq >= 0)
        sv_printf(&b, "%lld", seq);
    else
        sv_puts(&b, "null");
    sv_printf(&b, ",\"code\":\"%s\",\"error\":", code);
    sv_str(&b, what);
    sv_puts(&b, "}");
    if (!b.failed)
        send_to(sv, id, idlen, b.p, b.len);
    free(b.p);
}

/* --- messages in --------------------------------------------------------------------- */

static sv_module *by_id(sv_server *sv, const unsigned char *id, size_t idlen)
{
    for (int i = 0; i < sv->n; i++)
        if (sv->m[i].welcomed && sv->m[i].idlen == idlen && !memcmp(sv->m[i].id, id, idlen))
            return &sv->m[i];
    return NULL;
}

/* An error answered and logged as a `module` event. */
static void refuse(sv_server *sv, sv_module *m, const unsigned char *id, size_t idlen,
                   long long seq, const char *code, const char *what)
{
    send_error(sv, id, idlen, seq, code, what);
    char detail[1200];
    if (m)
        snprintf(detail, sizeof detail, "module '%s': %s message refused: %s", m->e->name, code,
                 what);
    else
        snprintf(detail, sizeof detail, "a peer that has not said hello: %s message refused: %s",
                 code, what);
    sim_log_event(sv->s, m ? m->robot : -1, "module", detail);
}

static void welcome(sv_server *sv, sv_module *m)
{
    sim_instance *s = sv->s;
    const sim_scenario *sc = sv->sc;
    sv_buf b = {.limit = MARIE_PROTO_MAX_SERVER_BYTES};
    sv_printf(&b, "{\"v\":%d,\"type\":\"welcome\",\"name\":", MARIE_PROTO_VERSION);
    sv_str(&b, m->e->name);
    sv_puts(&b, ",\"robot\":");
    sv_str(&b, sim_robot_name(s, m->robot));
    sv_printf(&b, ",\"robot_index\":%d,\"rate\":", m->robot);
    sv_num(&b, m->e->rate);
    sv_puts(&b, ",\"latency\":");
    sv_num(&b, m->e->latency);
    sv_puts(&b, ",\"phase\":");
    sv_num(&b, m->e->phase);
    sv_puts(&b, ",\"physics_dt\":");
    sv_num(&b, sim_physics_dt(s));
    sv_puts(&b, ",\"duration\":");
    sv_num(&b, sc->duration);
    sv_printf(&b, ",\"seed\":%llu,\"vcart_period\":", (unsigned long long)sc->seed);
    vcart *vc = sim_robot_vcart(s, m->robot);
    sv_num(&b, vc ? vcart_period(vc) : 0);
    sv_puts(&b, ",\"pmc_sample_period\":");
    sv_num(&b, pmc_sample_period(sim_robot_pmc(s, m->robot)));
    sv_puts(&b, ",\"sensors\":[");
    const sensors_sim *ss = sim_sensors(s);
    for (int k = 0, first = 1; ss && k < sim_sensor_count(s, m->robot); k++) {
        const world_sensor_def *d = sensors_def(ss, m->robot, k);
        if (!d)
            continue;
        sv_puts(&b, first ? "{\"name\":" : ",{\"name\":");
        sv_str(&b, d->name);
        sv_puts(&b, ",\"kind\":");
        sv_str(&b, world_sensor_kind_name(d->kind));
        /* The mount in the robot frame, as the cart's software knows it. */
        const double mount[4] = {d->x, d->y, d->z, d->yaw};
        static const char *const mk[4] = {"x", "y", "z", "yaw"};
        for (int i = 0; i < 4; i++) {
            sv_printf(&b, ",\"%s\":", mk[i]);
            sv_num(&b, mount[i]);
        }
        sv_puts(&b, "}");
        first = 0;
    }
    /* What the cart's software knows of its cart: the outline and the
       control model's limits. */
    const world_db *w = sim_world(s);
    const world_robot_type *t = &w->types[w->robots[m->robot].type];
    sv_puts(&b, "],\"outline\":[");
    for (int i = 0; i < t->shape.n; i++) {
        sv_puts(&b, i ? ",[" : "[");
        sv_num(&b, t->shape.v[i].x);
        sv_puts(&b, ",");
        sv_num(&b, t->shape.v[i].y);
        sv_puts(&b, "]");
    }
    const world_control_model_def *cm = &t->model;
    sv_puts(&b, "],\"limits\":{\"max_speed\":");
    sv_num(&b, cm->max_speed);
    sv_puts(&b, ",\"max_acceleration\":");
    sv_num(&b, cm->max_acceleration);
    sv_puts(&b, ",\"max_curvature\":");
    sv_num(&b, cm->max_curvature);
    sv_puts(&b, ",\"max_curvature_rate\":");
    sv_num(&b, cm->max_curvature_rate);
    sv_puts(&b, ",\"max_steer_rate\":");
    sv_num(&b, cm->max_steer_rate);
    sv_puts(&b, "}");
    static const char *const words[] = {"pose", "status", "events", "sensors", "pmc", "truth"};
    sv_puts(&b, ",\"subscribe\":[");
    for (int i = 0, first = 1; i < 6; i++)
        if (m->subscribe & (1u << i)) {
            sv_printf(&b, "%s\"%s\"", first ? "" : ",", words[i]);
            first = 0;
        }
    sv_printf(&b, "],\"truth\":%s}", (m->subscribe & SV_SUB_TRUTH) ? "true" : "false");
    if (!b.failed)
        send_to(sv, m->id, m->idlen, b.p, b.len);
    free(b.p);
    m->welcomed = true;
    if (m->subscribe & SV_SUB_TRUTH)
        sim_log_event(s, m->robot, "module", "ground truth granted to a module (a test harness)");
}

/* A hello before the run: checked against the scenario's entry. */
static void hello(sv_server *sv, const unsigned char *id, size_t idlen, const sv_msg *h)
{
    char why[512] = "";
    sv_module *m = NULL;
    for (int i = 0; i < sv->n && !m; i++)
        if (!strcmp(sv->m[i].e->name, h->name))
            m = &sv->m[i];
    if (sv->started)
        snprintf(why, sizeof why, "hello from '%s' after the run started", h->name);
    else if (!m)
        snprintf(why, sizeof why, "no module '%s' in the scenario's modules", h->name);
    else if (m->welcomed)
        snprintf(why, sizeof why, "module '%s' is already connected", h->name);
    else if (h->robot[0] && strcmp(h->robot, sim_robot_name(sv->s, m->robot)))
        snprintf(why, sizeof why, "module '%s': robot '%s', but the scenario says '%s'", h->name,
                 h->robot, sim_robot_name(sv->s, m->robot));
    else if (h->has_rate && fabs(h->rate - m->e->rate) > 1e-9)
        snprintf(why, sizeof why, "module '%s': rate %g Hz, but the scenario says %g Hz", h->name,
                 h->rate, m->e->rate);
    else if (h->has_latency && fabs(h->latency - m->e->latency) > 1e-9)
        snprintf(why, sizeof why, "module '%s': latency %g s, but the scenario says %g s", h->name,
                 h->latency, m->e->latency);
    else if (h->has_phase && fabs(h->phase - m->e->phase) > 1e-9)
        snprintf(why, sizeof why, "module '%s': phase %g s, but the scenario says %g s", h->name,
                 h->phase, m->e->phase);
    else if (idlen > ID_MAX)
        snprintf(why, sizeof why, "routing identity over %d bytes", ID_MAX);
    if (why[0]) {
        refuse(sv, NULL, id, idlen, -1,
               sv->started || (m && m->welcomed) ? "unexpected" : "refused", why);
        return;
    }
    memcpy(m->id, id, idlen);
    m->idlen = idlen;
    m->subscribe = h->subscribe;
    m->npatterns = h->npatterns;
    memcpy(m->patterns, h->patterns, sizeof m->patterns);
    welcome(sv, m);
}

typedef enum { GOT_NOTHING, GOT_REPLY, GOT_BYE } got;

static void console_welcome(sv_server *sv);

static bool is_console(const sv_server *sv, const unsigned char *id, size_t idlen)
{
    return sv->has_console && sv->console_idlen == idlen && !memcmp(sv->console_id, id, idlen);
}

/* A console's error answer, logged as a `console` event. */
static void refuse_console(sv_server *sv, const unsigned char *id, size_t idlen, const char *code,
                           const char *what)
{
    send_error(sv, id, idlen, -1, code, what);
    char detail[1200];
    snprintf(detail, sizeof detail, "console: message refused (%s): %s", code, what);
    sim_log_event(sv->s, -1, "console", detail);
}

/* A console's message (or any message from the console's peer): its line
   is kept for the run's loop (serve_drive), which alone runs it. */
static void console_message(sv_server *sv, const unsigned char *id, size_t idlen, const sv_msg *msg)
{
    bool mine = is_console(sv, id, idlen);
    if (msg->type == SV_CONSOLE) {
        if (!sv->def->console)
            refuse_console(sv, id, idlen, "refused",
                           "this server takes no console (marie serve --console)");
        else if (mine)
            refuse_console(sv, id, idlen, "unexpected", "a second console message");
        else if (sv->has_console)
            refuse_console(sv, id, idlen, "refused",
                           "a console is attached already (one at a time)");
        else if (idlen > ID_MAX)
            refuse_console(sv, id, idlen, "refused", "routing identity over 256 bytes");
        else {
            memcpy(sv->console_id, id, idlen);
            sv->console_idlen = idlen;
            sv->has_console = true;
            if (sv->driving)
                console_welcome(sv);
        }
    } else if (!mine)
        refuse_console(sv, id, idlen, "unexpected",
                       "a command from a peer that is not the console");
    else if (msg->type == SV_BYE)
        sv->console_gone = true;
    else if (msg->type != SV_COMMAND)
        refuse_console(sv, id, idlen, "unexpected", "a console sends command or bye only");
    else if (!sv->console_welcomed || sv->in_line || sv->has_line)
        refuse_console(sv, id, idlen, "unexpected",
                       sv->console_welcomed ? "a command while the console's line runs"
                                            : "a command before the console's welcome");
    else
        sv->has_line = true;
}

/* One message from a peer; what it means for the module awaited (or NULL). */
static got handle(sv_server *sv, sv_module *awaited, const unsigned char *id, size_t idlen,
                  const char *body, size_t len, bool several)
{
    sv_module *m = by_id(sv, id, idlen);
    long long seq = m && m == awaited ? m->seq : -1;
    char err[1024];
    const char *code = NULL;
    if (several || sv_parse(body, len, sv->msg, &code, err, sizeof err)) {
        if (several)
            code = "malformed", snprintf(err, sizeof err, "a message of several frames");
        if (is_console(sv, id, idlen))
            refuse_console(sv, id, idlen, code, err);
        else
            refuse(sv, m, id, idlen, seq, code, err);
        return GOT_NOTHING;
    }
    const sv_msg *msg = sv->msg;
    if (msg->type == SV_CONSOLE || msg->type == SV_COMMAND || is_console(sv, id, idlen)) {
        console_message(sv, id, idlen, msg);
        return GOT_NOTHING;
    }
    if (msg->type == SV_HELLO) {
        if (m)
            refuse(sv, m, id, idlen, seq, "unexpected", "a second hello");
        else
            hello(sv, id, idlen, msg);
        return GOT_NOTHING;
    }
    if (!m) {
        if (msg->type != SV_BYE)
            refuse(sv, NULL, id, idlen, -1, "unexpected", "no hello yet");
        return GOT_NOTHING;
    }
    if (msg->type == SV_BYE) {
        if (m == awaited)
            return GOT_BYE;
        m->closed = true;
        return GOT_NOTHING;
    }
    if (m != awaited) {
        snprintf(err, sizeof err, "reply seq %lld while no tick of this module waits", msg->seq);
        refuse(sv, m, id, idlen, -1, "unexpected", err);
        return GOT_NOTHING;
    }
    if (msg->seq != m->seq) {
        snprintf(err, sizeof err, "reply seq %lld, but the tick waiting is seq %lld", msg->seq,
                 m->seq);
        refuse(sv, m, id, idlen, seq, "unexpected", err);
        return GOT_NOTHING;
    }
    return GOT_REPLY;
}

/*
 * Waits up to `wait` seconds for one message and handles it. 1 when a
 * message came (*what says what it was for awaited), 0 when none came.
 */
static int receive(sv_server *sv, sv_module *awaited, double wait, got *what)
{
    *what = GOT_NOTHING;
    zmq_pollitem_t it = {.socket = sv->sock, .events = ZMQ_POLLIN};
    long ms = wait > 0 ? (long)ceil(wait * 1000) : 0;
    if (zmq_poll(&it, 1, ms) <= 0 || !(it.revents & ZMQ_POLLIN))
        return 0;
    unsigned char id[ID_MAX + 1];
    int idn = zmq_recv(sv->sock, id, sizeof id, ZMQ_DONTWAIT);
    if (idn < 0)
        return 0;
    int more = 0;
    size_t ml = sizeof more;
    zmq_getsockopt(sv->sock, ZMQ_RCVMORE, &more, &ml);
    if (!more)
        return 1;
    zmq_msg_t body;
    zmq_msg_init(&body);
    if (zmq_msg_recv(&body, sv->sock, 0) < 0) {
        zmq_msg_close(&body);
        return 1;
    }
    bool several = zmq_msg_more(&body);
    for (int again = several; again;) {
        zmq_msg_t rest;
        zmq_msg_init(&rest);
        again = zmq_msg_recv(&rest, sv->sock, 0) >= 0 && zmq_msg_more(&rest);
        zmq_msg_close(&rest);
    }
    size_t idlen = (size_t)idn < sizeof id ? (size_t)idn : sizeof id;
    *what = handle(sv, awaited, id, idlen, zmq_msg_data(&body), zmq_msg_size(&body), several);
    zmq_msg_close(&body);
    return 1;
}

/* --- faults -------------------------------------------------------------------------- */

/* A module's fault: the event, the robot's brake, the scenario's ending. */
static void fault(sv_module *m, const char *why)
{
    sv_server *sv = m->sv;
    sim_instance *s = sv->s;
    char detail[512];
    snprintf(detail, sizeof detail,
             "module '%s' %s; the robot's control cycle stops and its "
             "board brakes",
             m->e->name, why);
    sim_log_event(s, m->robot, "module_fault", detail);
    /* The control cycle dies: the board stops the cart one braking
       distance past the last set-point, by itself (docs/vcart.md). A cart
       already detached has its axes stopped as its driver's exit does. */
    if (sim_robot_vcart(s, m->robot))
        sim_robot_detach_vcart(s, m->robot);
    else
        for (int a = 0; a < PMC_AXES; a++)
            pmc_stop(sim_robot_pmc(s, m->robot), a, PMC_STOP_SMOOTH);
    m->gone = true;
    if (m->sampler >= 0)
        sim_remove_controller(s, m->sampler);
    if (m->ctl >= 0)
        sim_remove_controller(s, m->ctl);
    m->sampler = m->ctl = -1;
    if (!m->e->on_fault_continue) {
        sv->fault_ended = true;
        sim_fail(s, SIM_E_RUNTIME, "module '%s' of robot %s at t = %.6f s: %s (on_fault: end)",
                 m->e->name, sim_robot_name(s, m->robot), sim_time(s), why);
    }
}

/* Whether the module's process has ended: the reason in why. */
static bool ended(sv_module *m, char *why, size_t len)
{
    if (m->pid <= 0 || m->reaped)
        return false;
    if (!sv_reaped(m->pid, why, len))
        return false;
    m->reaped = true;
    return true;
}

/* --- the controllers ---------------------------------------------------------------- */

/* At each tick, with no latency: the board's registers, for the tick that
   runs latency later. */
static int sample_pmc(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                      size_t errlen)
{
    sv_module *m = ctx;
    (void)in;
    if (m->count == m->cap) {
        snprintf(err, errlen, "module '%s': more ticks pending than its latency allows",
                 m->e->name);
        return -1;
    }
    sv_read_pmc(sim_robot_pmc(s, m->robot), m->ring[(m->head + m->count) % m->cap]);
    m->count++;
    return 0;
}

static void pace(sv_server *sv, double now)
{
    double until = sv->wall0 + now / sv->def->realtime, left = until - sv_wall();
    if (left > 0) {
        struct timespec ts = {(time_t)left, (long)((left - floor(left)) * 1e9)};
        nanosleep(&ts, NULL);
    }
}

/* At tick + latency: the exchange. */
static int module_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                       size_t errlen)
{
    sv_module *m = ctx;
    sv_server *sv = m->sv;
    const sv_pmc_axis *pmc = NULL;
    if (m->sampler >= 0 && m->count) {
        pmc = m->ring[m->head];
        m->head = (m->head + 1) % m->cap;
        m->count--;
    }
    char why[128];
    if (m->closed) {
        fault(m, "closed its connection (bye)");
        return 0;
    }
    if (ended(m, why, sizeof why)) {
        fault(m, why);
        return 0;
    }
    if (sv->def->realtime > 0)
        pace(sv, in->now);
    sv_tick_def td = {.seq = m->seq,
                      .subscribe = m->subscribe,
                      .npatterns = m->npatterns,
                      .patterns = (const char(*)[WORLD_NAME_MAX])m->patterns,
                      .pmc = pmc,
                      .refused = m->refused.p ? m->refused.p : ""};
    sv_write_tick(&sv->out, s, in, &td);
    if (sv->out.failed) {
        snprintf(err, errlen, "module '%s': its tick is over %d bytes, or out of memory",
                 m->e->name, MARIE_PROTO_MAX_SERVER_BYTES);
        return -1;
    }
    m->refused.len = 0;
    if (m->refused.p)
        m->refused.p[0] = '\0';
    double t0 = sv_wall(), deadline = t0 + m->timeout;
    send_to(sv, m->id, m->idlen, sv->out.p, sv->out.len);
    for (;;) {
        double now = sv_wall();
        if (sv->run->stop && *sv->run->stop)
            return 0;
        if (now >= deadline) {
            snprintf(why, sizeof why, "gave no reply within %g s", m->timeout);
            fault(m, why);
            return 0;
        }
        got what;
        double wait = deadline - now < SLICE ? deadline - now : SLICE;
        if (receive(sv, m, wait, &what)) {
            if (what == GOT_REPLY) {
                sv->def->exchange_wall += sv_wall() - t0;
                sv->def->exchanges++;
                m->seq++;
                sv_apply(s, m->robot, sv->msg, &m->refused);
                if (sv->msg->has_log) {
                    char detail[SV_LOG_MAX + 80];
                    snprintf(detail, sizeof detail, "module '%s': %s", m->e->name, sv->msg->log);
                    sim_log_event(s, m->robot, "module", detail);
                }
                return 0;
            }
            if (what == GOT_BYE) {
                fault(m, "closed its connection (bye)");
                return 0;
            }
            continue;
        }
        if (ended(m, why, sizeof why)) {
            fault(m, why);
            return 0;
        }
    }
}

static sim_status add_controllers(sv_server *sv, char *err, size_t errlen)
{
    for (int i = 0; i < sv->n; i++) {
        sv_module *m = &sv->m[i];
        sim_controller_def d = sim_controller_default_def();
        d.name = m->e->name;
        d.robot = m->robot;
        d.rate = m->e->rate;
        d.phase = m->e->phase;
        d.ctx = m;
        sim_status st;
        if (m->subscribe & SV_SUB_PMC) {
            m->cap = (int)(m->e->latency * m->e->rate) + 2;
            if (!(m->ring = calloc((size_t)m->cap, sizeof *m->ring)))
                return SIM_E_NOMEM;
            d.step = sample_pmc;
            if ((st = sim_add_controller(sv->s, &d, &m->sampler, err, errlen)))
                return st;
        }
        d.latency = m->e->latency;
        d.truth = (m->subscribe & SV_SUB_TRUTH) != 0;
        d.step = module_step;
        if ((st = sim_add_controller(sv->s, &d, &m->ctl, err, errlen)))
            return st;
    }
    return SIM_OK;
}

/* --- the console ----------------------------------------------------------------------- */

/* The robots and their mounted sensors, as the console's names. */
static void put_robots(sv_buf *b, sim_instance *s)
{
    const sensors_sim *ss = sim_sensors(s);
    sv_puts(b, "\"robots\":[");
    for (int r = 0; r < sim_robot_count(s); r++) {
        sv_puts(b, r ? ",{\"name\":" : "{\"name\":");
        sv_str(b, sim_robot_name(s, r));
        sv_puts(b, ",\"sensors\":[");
        for (int k = 0, first = 1; ss && k < sim_sensor_count(s, r); k++) {
            const world_sensor_def *d = sensors_def(ss, r, k);
            if (!d)
                continue;
            if (!first)
                sv_puts(b, ",");
            sv_str(b, d->name);
            first = 0;
        }
        sv_puts(b, "]}");
    }
    sv_puts(b, "]");
}

static void put_words(sv_buf *b, const char *key, const char *const *words)
{
    sv_printf(b, ",\"%s\":[", key);
    for (int i = 0; words && words[i]; i++) {
        if (i)
            sv_puts(b, ",");
        sv_str(b, words[i]);
    }
    sv_puts(b, "]");
}

static void send_console(sv_server *sv, sv_buf *b)
{
    if (!b->failed)
        send_to(sv, sv->console_id, sv->console_idlen, b->p, b->len);
    else
        send_error(sv, sv->console_id, sv->console_idlen, -1, "invalid",
                   "the answer is over the protocol's bound on a server's message");
    free(b->p);
}

static void console_welcome(sv_server *sv)
{
    sv_buf b = {.limit = MARIE_PROTO_MAX_SERVER_BYTES};
    sv_printf(&b, "{\"v\":%d,\"type\":\"console_welcome\",\"scenario\":", MARIE_PROTO_VERSION);
    sv_str(&b, sv->sc->path);
    sv_puts(&b, ",\"time\":");
    sv_num(&b, sim_time(sv->s));
    sv_puts(&b, ",\"duration\":");
    sv_num(&b, sv->sc->duration);
    sv_puts(&b, ",");
    put_robots(&b, sv->s);
    put_words(&b, "commands", sv->def->console_commands);
    put_words(&b, "pmc_calls", sv->def->console_pmc_calls);
    sv_puts(&b, "}");
    send_console(sv, &b);
    sv->console_welcomed = true;
}

/* Why the run ends after a line, or NULL while it goes on. */
static const char *run_ended(sv_server *sv, double until)
{
    sim_status st = sim_state(sv->s);
    if (sv->fault_ended)
        return "fault";
    if (st == SIM_E_STOPPED)
        return "stopped";
    if (st != SIM_OK)
        return "failed";
    return sim_time(sv->s) >= until ? "completed" : NULL;
}

/* Runs the console's line and answers it; true when the run is to end. */
static bool console_line(sv_server *sv, const char *line, double until)
{
    serve_console_result r = {0};
    sv->in_line = true;
    int rc = sv->def->console(sv->def->console_ctx, sv->s, line, &r);
    sv->in_line = false;
    const char *end = run_ended(sv, until);
    sv_buf b = {.limit = MARIE_PROTO_MAX_SERVER_BYTES};
    sv_printf(&b, "{\"v\":%d,\"type\":\"output\",\"status\":%d,\"text\":", MARIE_PROTO_VERSION, rc);
    char *text = r.text ? r.text : (char *)"";
    sv_str(&b, text);
    sv_puts(&b, ",\"error\":");
    sv_str(&b, rc ? r.error : "");
    sv_printf(&b, ",\"quit\":%s,\"end\":", r.quit ? "true" : "false");
    if (end)
        sv_str(&b, end);
    else
        sv_puts(&b, "null");
    sv_puts(&b, ",\"time\":");
    sv_num(&b, sim_time(sv->s));
    sv_puts(&b, ",");
    put_robots(&b, sv->s);
    sv_puts(&b, "}");
    free(r.text);
    send_console(sv, &b);
    /* Told the end by this output, the console is not sent `end`. */
    sv->console_gone = sv->console_gone || r.quit || end;
    return sv->console_gone;
}

/* The run's time, advanced by the console's lines (sim_run_hook.drive). */
static sim_status sv_drive(void *ctx, sim_instance *s, double until, char *err, size_t errlen)
{
    sv_server *sv = ctx;
    (void)s;
    sv->driving = true;
    if (sv->has_console && !sv->console_welcomed)
        console_welcome(sv);
    char line[SV_LINE_MAX];
    for (;;) {
        if (sv->run->stop && *sv->run->stop) {
            snprintf(err, errlen, "interrupted while the console drove the run");
            return SIM_E_STOPPED;
        }
        if (sv->console_gone)
            return SIM_OK;
        if (sv->has_line) {
            memcpy(line, sv->msg->line, sizeof line);
            sv->has_line = false;
            if (console_line(sv, line, until))
                return SIM_OK;
            continue;
        }
        got what;
        receive(sv, NULL, SLICE, &what);
    }
}

/* --- start and finish ------------------------------------------------------------------ */

static sim_status start_modules(sv_server *sv, char *err, size_t errlen)
{
    for (int i = 0; i < sv->n; i++) {
        sv_module *m = &sv->m[i];
        if (m->e->argc == 0) {
            fprintf(stderr, "marie serve: waiting for module %s (robot %s) at %s\n", m->e->name,
                    sim_robot_name(sv->s, m->robot), sv->endpoint);
            continue;
        }
        char path[4200];
        snprintf(path, sizeof path, "%s/module-%s.stderr", sv->run->out_dir, m->e->name);
        m->outfd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (m->outfd < 0) {
            snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
            return SIM_E_RUNTIME;
        }
        char why[1024];
        m->pid = sv_spawn(m->e->argv, sv->endpoint, m->e->name, sim_robot_name(sv->s, m->robot),
                          m->outfd, why, sizeof why);
        if (m->pid < 0) {
            m->pid = 0;
            snprintf(err, errlen, "%s:%d:%d: module '%s': %s", sv->sc->path, m->e->line, m->e->col,
                     m->e->name, why);
            return SIM_E_INPUT;
        }
    }
    return SIM_OK;
}

/* Waits for every module's hello. */
static sim_status await_hellos(sv_server *sv, char *err, size_t errlen)
{
    double deadline = sv_wall() + sv->def->connect_timeout;
    for (;;) {
        int missing = -1;
        for (int i = sv->n - 1; i >= 0; i--)
            if (!sv->m[i].welcomed)
                missing = i;
        if (missing < 0)
            return SIM_OK;
        for (int i = 0; i < sv->n; i++) {
            char why[128];
            sv_module *m = &sv->m[i];
            if (!m->welcomed && ended(m, why, sizeof why)) {
                snprintf(err, errlen,
                         "module '%s' %s before its hello (its output: "
                         "%s/module-%s.stderr)",
                         m->e->name, why, sv->run->out_dir, m->e->name);
                return SIM_E_RUNTIME;
            }
        }
        if (sv->run->stop && *sv->run->stop) {
            snprintf(err, errlen, "interrupted while waiting for the modules");
            return SIM_E_STOPPED;
        }
        double now = sv_wall();
        if (now >= deadline) {
            snprintf(err, errlen,
                     "module '%s' did not connect to %s within %g s "
                     "(--connect-timeout)",
                     sv->m[missing].e->name, sv->endpoint, sv->def->connect_timeout);
            return SIM_E_RUNTIME;
        }
        got what;
        receive(sv, NULL, deadline - now < SLICE ? deadline - now : SLICE, &what);
    }
}

static sim_status sv_start(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    sv_server *sv = ctx;
    sv->s = s;
    for (int i = 0; i < sv->n; i++)
        sv->m[i].robot = sv->m[i].e->robot_index;
    if (!(sv->zctx = zmq_ctx_new()) || !(sv->sock = zmq_socket(sv->zctx, ZMQ_ROUTER))) {
        snprintf(err, errlen, "cannot make a ZeroMQ socket: %s", zmq_strerror(errno));
        return SIM_E_RUNTIME;
    }
    int zero = 0;
    zmq_setsockopt(sv->sock, ZMQ_LINGER, &zero, sizeof zero);
    if (sv->sockpath[0] && socket_file_free(sv->sockpath, err, errlen)) {
        sv->sockpath[0] = '\0';
        return SIM_E_INPUT;
    }
    if (zmq_bind(sv->sock, sv->endpoint)) {
        snprintf(err, errlen, "cannot listen at %s: %s", sv->endpoint, zmq_strerror(errno));
        sv->sockpath[0] = '\0';
        return SIM_E_RUNTIME;
    }
    size_t len = sizeof sv->endpoint;
    zmq_getsockopt(sv->sock, ZMQ_LAST_ENDPOINT, sv->endpoint, &len);
    if (sv->def->announce)
        fprintf(stderr, "marie serve: listening at %s\n", sv->endpoint);
    sim_status st = start_modules(sv, err, errlen);
    if (!st)
        st = await_hellos(sv, err, errlen);
    if (!st && sv->def->console && sv->def->announce)
        fprintf(stderr, "marie serve: waiting for a console (marie repl --connect %s)\n",
                sv->endpoint);
    if (!st)
        st = add_controllers(sv, err, errlen);
    sv->started = true;
    sv->wall0 = sv_wall();
    return st;
}

static void sv_finish(void *ctx, sim_instance *s)
{
    sv_server *sv = ctx;
    sim_status st = sim_state(s);
    const char *reason = sv->fault_ended       ? "fault"
                         : st == SIM_OK        ? "completed"
                         : st == SIM_E_STOPPED ? "stopped"
                                               : "failed";
    sv_buf b = {.limit = 4096};
    sv_printf(&b, "{\"v\":%d,\"type\":\"end\",\"reason\":\"%s\",\"time\":", MARIE_PROTO_VERSION,
              reason);
    sv_num(&b, sim_time(s));
    sv_puts(&b, "}");
    for (int i = 0; sv->sock && !b.failed && i < sv->n; i++)
        if (sv->m[i].welcomed && !sv->m[i].gone)
            send_to(sv, sv->m[i].id, sv->m[i].idlen, b.p, b.len);
    if (sv->sock && !b.failed && sv->console_welcomed && !sv->console_gone)
        send_to(sv, sv->console_id, sv->console_idlen, b.p, b.len);
    free(b.p);
    for (int i = 0; i < sv->n; i++)
        if (sv->m[i].pid > 0 && !sv->m[i].reaped) {
            sv_end_process(sv->m[i].pid, 2.0);
            sv->m[i].reaped = true;
        }
    if (sv->sock)
        zmq_close(sv->sock);
    if (sv->zctx)
        zmq_ctx_term(sv->zctx);
    sv->sock = sv->zctx = NULL;
    if (sv->sockpath[0])
        unlink(sv->sockpath);
}

/* --- the run --------------------------------------------------------------------------- */

static void free_server(sv_server *sv)
{
    for (int i = 0; i < sv->n; i++) {
        if (sv->m[i].outfd >= 0)
            close(sv->m[i].outfd);
        free(sv->m[i].ring);
        free(sv->m[i].refused.p);
    }
    for (int i = 0; i < sv->nfiles; i++)
        free(sv->file_store[i]);
    free(sv->file_store);
    free(sv->files);
    free(sv->m);
    free(sv->out.p);
    free(sv->msg);
}

/* The files of the run's manifest: each module's output, the socket file. */
static int list_files(sv_server *sv)
{
    sv->files = calloc((size_t)sv->n + 1, sizeof *sv->files);
    sv->file_store = calloc((size_t)sv->n + 1, sizeof *sv->file_store);
    if (!sv->files || !sv->file_store)
        return -1;
    for (int i = 0; i < sv->n; i++) {
        if (sv->m[i].e->argc == 0)
            continue;
        size_t len = strlen(sv->m[i].e->name) + 16;
        char *f = malloc(len);
        if (!f)
            return -1;
        snprintf(f, len, "module-%s.stderr", sv->m[i].e->name);
        sv->file_store[sv->nfiles] = f;
        sv->files[sv->nfiles++] = f;
    }
    if (sv->sock_in_dir) {
        if (!(sv->file_store[sv->nfiles] = strdup("serve.sock")))
            return -1;
        sv->files[sv->nfiles] = sv->file_store[sv->nfiles];
        sv->nfiles++;
    }
    return 0;
}

sim_status serve_run(const sim_scenario *sc, const world_db *w, const sim_run_def *run,
                     serve_def *def, sim_run_result *res, char *err, size_t errlen)
{
    memset(res, 0, sizeof *res);
    def->exchanges = 0;
    def->exchange_wall = 0;
    if (!run->out_dir) {
        snprintf(err, errlen, "no output directory");
        return SIM_E_ARG;
    }
    for (int i = 0; def->no_modules && i < sc->nmodules; i++)
        if (sc->modules[i].argc) {
            snprintf(err, errlen,
                     "%s:%d:%d: module '%s' runs the command %s: --no-modules "
                     "refuses a scenario that starts module programs",
                     sc->path, sc->modules[i].line, sc->modules[i].col, sc->modules[i].name,
                     sc->modules[i].argv[0]);
            return SIM_E_PLUGIN;
        }
    sv_server sv = {.def = def, .run = run, .sc = sc, .n = sc->nmodules};
    sv.out.limit = MARIE_PROTO_MAX_SERVER_BYTES;
    if (def->endpoint) {
        if (serve_check_endpoint(def->endpoint, def->listen_any, err, errlen))
            return SIM_E_ARG;
        snprintf(sv.endpoint, sizeof sv.endpoint, "%s", def->endpoint);
        if (!strncmp(def->endpoint, "ipc://", 6))
            snprintf(sv.sockpath, sizeof sv.sockpath, "%s", def->endpoint + 6);
    } else {
        default_endpoint(&sv, run->out_dir);
        snprintf(sv.endpoint, sizeof sv.endpoint, "ipc://%s", sv.sockpath);
    }
    sv.m = calloc((size_t)(sv.n ? sv.n : 1), sizeof *sv.m);
    sv.msg = malloc(sizeof *sv.msg);
    if (!sv.m || !sv.msg) {
        free_server(&sv);
        snprintf(err, errlen, "out of memory");
        return SIM_E_NOMEM;
    }
    for (int i = 0; i < sv.n; i++) {
        sv_module *m = &sv.m[i];
        m->sv = &sv;
        m->e = &sc->modules[i];
        m->ctl = m->sampler = -1;
        m->outfd = -1;
        m->timeout = def->timeout > 0 ? def->timeout : m->e->timeout;
        m->refused.limit = MARIE_PROTO_MAX_SERVER_BYTES / 2;
    }
    if (list_files(&sv)) {
        free_server(&sv);
        snprintf(err, errlen, "out of memory");
        return SIM_E_NOMEM;
    }
    sim_run_hook hook = {.ctx = &sv,
                         .nfiles = sv.nfiles,
                         .files = sv.files,
                         .start = sv_start,
                         .finish = sv_finish,
                         .drive = def->console ? sv_drive : NULL};
    sim_run_def rd = *run;
    rd.hook = &hook;
    sim_status st = sim_run(sc, w, &rd, res, err, errlen);
    free_server(&sv);
    return st;
}
