/*
 * writers.c - the writers of `marie run`: log.csv, events.csv,
 * sensors.jsonl, path.png and the frames (docs/scenario.md describes every
 * column and key). Each reads the instance through sim.h alone.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"
#include "sim_priv.h"

/* --- log.csv ------------------------------------------------------------------ */

static const char log_header[] =
    "t,robot,x,y,theta,est_x,est_y,est_theta,v,omega,cmd_v,cmd_curvature,"
    "steer_left,steer_right,w_rl,w_rr,w_fl,w_fr,u_left,u_right,u_steer,"
    "i_left,i_right,i_steer,slip_rl,slip_rr,slip_fl,slip_fr,"
    "bumper_front,bumper_rear,bumper_left,bumper_right,exceptions,faults\n";

typedef struct log_writer {
    sim_out_file f;
} log_writer;

/* The cart's part of a row: NaN once it is detached. */
static void cart_view(sim_instance *s, int i, vcart_pose *est, vcart_pose *ref, vcart_state *vs)
{
    vcart *vc = sim_robot_vcart(s, i);
    if (vc) {
        vcart_estimate(vc, est);
        vcart_reference(vc, ref);
        vcart_get_state(vc, vs);
        return;
    }
    *est = (vcart_pose){.x = NAN, .y = NAN, .theta = NAN};
    *ref = *est;
    *vs = (vcart_state){.speed = NAN, .curvature = NAN};
}

static int log_sample(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    log_writer *lw = ctx;
    sim_out_file *f = &lw->f;
    double t = sim_time(s);
    for (int i = 0; i < sim_robot_count(s); i++) {
        sim_truth tr;
        vcart_pose est, ref;
        vcart_state vs;
        sim_robot_truth(s, i, &tr);
        const plant_robot_state *st = &tr.state;
        cart_view(s, i, &est, &ref, &vs);
        char num[64];
        sim_out_put(f, num, (size_t)sim_format_fixed(num, sizeof num, t, 6));
        sim_out_put(f, ",", 1);
        sim_out_csv_field(f, sim_robot_name(s, i));
        const double six[] = {st->x, st->y, st->yaw, est.x, est.y, est.theta, st->v, st->omega,
                              vs.speed, vs.curvature, st->steer_left, st->steer_right};
        const double five[] = {st->wheel_speed[0], st->wheel_speed[1], st->wheel_speed[2],
                               st->wheel_speed[3], st->motor_output[0], st->motor_output[1],
                               st->motor_output[2], st->motor_current[0], st->motor_current[1],
                               st->motor_current[2], st->slip[0], st->slip[1], st->slip[2],
                               st->slip[3]};
        /* Columns in the order of log_header: 12 with six decimals, 14 with five. */
        for (size_t k = 0; k < sizeof six / sizeof six[0]; k++) {
            num[0] = ',';
            sim_out_put(f, num, 1 + (size_t)sim_format_fixed(num + 1, sizeof num - 1, six[k], 6));
        }
        for (size_t k = 0; k < sizeof five / sizeof five[0]; k++) {
            num[0] = ',';
            sim_out_put(f, num, 1 + (size_t)sim_format_fixed(num + 1, sizeof num - 1, five[k], 5));
        }
        for (int z = 0; z < WORLD_ZONES; z++)
            sim_out_put(f, st->bumper[z] ? ",1" : ",0", 2);
        int n = snprintf(num, sizeof num, ",%u,", vs.exceptions);
        sim_out_put(f, num, (size_t)n);
        char active[512];
        sim_faults_active(s, i, active, sizeof active);
        sim_out_csv_field(f, active);
        sim_out_put(f, "\n", 1);
        if (sim_out_line_end(f, err, errlen))
            return -1;
    }
    return 0;
}

static int log_close(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    (void)s;
    log_writer *lw = ctx;
    return sim_out_file_close(&lw->f, err, errlen);
}

static void log_free(void *ctx)
{
    log_writer *lw = ctx;
    char err[8];
    sim_out_file_close(&lw->f, err, sizeof err);
    free(lw);
}

sim_writer *sim_writer_log(const char *path, double rate, char *err, size_t errlen)
{
    if (!path || !isfinite(rate) || !(rate > 0)) {
        snprintf(err, errlen, "log: a path and a rate > 0 Hz are needed");
        return NULL;
    }
    log_writer *lw = calloc(1, sizeof *lw);
    if (!lw) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    /* Chunks of 64 KiB: the kernel's cost of a write fell to a third with them. */
    if (sim_out_file_open(&lw->f, path, (size_t)1 << 16, err, errlen)) {
        free(lw);
        return NULL;
    }
    sim_out_put(&lw->f, log_header, sizeof log_header - 1);
    sim_writer_def d = {.name = "log.csv", .ctx = lw, .rate = rate, .on_sample = log_sample,
                        .on_close = log_close, .on_free = log_free};
    sim_writer *wr = sim_writer_create(&d);
    if (!wr) {
        snprintf(err, errlen, "out of memory");
        log_free(lw);
    }
    return wr;
}

/* --- events.csv --------------------------------------------------------------- */

typedef struct events_writer {
    sim_out_file f;
} events_writer;

/* Each line is written as it comes: events are rare, and every one counts. */
static int events_event(void *ctx, sim_instance *s, const sim_event *ev, char *err,
                        size_t errlen)
{
    events_writer *ew = ctx;
    sim_out_file *f = &ew->f;
    char t[64];
    int n = snprintf(t, sizeof t, "%.6f,", ev->t);
    sim_out_put(f, t, (size_t)n);
    sim_out_csv_field(f, ev->robot < 0 ? "" : sim_robot_name(s, ev->robot));
    sim_out_put(f, ",", 1);
    sim_out_csv_field(f, ev->kind);
    sim_out_put(f, ",", 1);
    sim_out_csv_field(f, ev->detail);
    sim_out_put(f, "\n", 1);
    return sim_out_line_end(f, err, errlen);
}

static int events_close(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    (void)s;
    events_writer *ew = ctx;
    return sim_out_file_close(&ew->f, err, errlen);
}

static void events_free(void *ctx)
{
    events_writer *ew = ctx;
    char err[8];
    sim_out_file_close(&ew->f, err, sizeof err);
    free(ew);
}

sim_writer *sim_writer_events(const char *path, char *err, size_t errlen)
{
    if (!path) {
        snprintf(err, errlen, "events: no path");
        return NULL;
    }
    events_writer *ew = calloc(1, sizeof *ew);
    if (!ew) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    static const char header[] = "t,robot,event,detail\n";
    if (sim_out_file_open(&ew->f, path, 0, err, errlen) ||
        sim_out_put(&ew->f, header, sizeof header - 1) ||
        sim_out_line_end(&ew->f, err, errlen)) {
        events_free(ew);
        return NULL;
    }
    sim_writer_def d = {.name = "events.csv", .ctx = ew, .on_event = events_event,
                        .on_close = events_close, .on_free = events_free};
    sim_writer *wr = sim_writer_create(&d);
    if (!wr) {
        snprintf(err, errlen, "out of memory");
        events_free(ew);
    }
    return wr;
}

/* --- sensors.jsonl ------------------------------------------------------------ */

typedef struct sensors_writer {
    sim_out_file f;
    bool echoes;
    int nfilter;
    char (*filter)[2 * WORLD_NAME_MAX + 2];
    char *json;
    size_t json_len;
} sensors_writer;

static bool sensor_wanted(const sensors_writer *sw, sim_instance *s, const sensors_reading *r)
{
    if (sw->nfilter == 0)
        return true;
    const world_sensor_def *d = sensors_def(sim_sensors(s), r->robot, r->sensor);
    if (!d)
        return false;
    char name[2 * WORLD_NAME_MAX + 2];
    snprintf(name, sizeof name, "%s/%s", sim_robot_name(s, r->robot), d->name);
    for (int f = 0; f < sw->nfilter; f++)
        if (!strcmp(name, sw->filter[f]))
            return true;
    return false;
}

static int sensors_reading_out(void *ctx, sim_instance *s, const sensors_reading *r, char *err,
                               size_t errlen)
{
    sensors_writer *sw = ctx;
    if (!sensor_wanted(sw, s, r))
        return 0;
    int n = sensors_reading_json_grow(sim_sensors(s), r, sw->echoes, &sw->json, &sw->json_len);
    if (n < 0) {
        snprintf(err, errlen, "out of memory for sensors.jsonl");
        return -1;
    }
    sim_out_put(&sw->f, sw->json, (size_t)n);
    sim_out_put(&sw->f, "\n", 1);
    return sim_out_line_end(&sw->f, err, errlen);
}

static int sensors_close(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    (void)s;
    sensors_writer *sw = ctx;
    return sim_out_file_close(&sw->f, err, errlen);
}

static void sensors_free(void *ctx)
{
    sensors_writer *sw = ctx;
    char err[8];
    sim_out_file_close(&sw->f, err, sizeof err);
    free(sw->filter);
    free(sw->json);
    free(sw);
}

sim_writer *sim_writer_sensors(const char *path, int nfilter, const char *const *filter,
                               bool echoes, char *err, size_t errlen)
{
    if (!path || nfilter < 0 || (nfilter > 0 && !filter)) {
        snprintf(err, errlen, "sensors: a path (and a filter list for nfilter > 0) is needed");
        return NULL;
    }
    sensors_writer *sw = calloc(1, sizeof *sw);
    if (!sw)
        goto nomem;
    sw->f.fd = -1;
    sw->echoes = echoes;
    sw->json_len = 1 << 16;
    sw->json = malloc(sw->json_len);
    sw->filter = calloc((size_t)nfilter + 1, sizeof *sw->filter);
    if (!sw->json || !sw->filter)
        goto nomem;
    sw->nfilter = nfilter;
    for (int i = 0; i < nfilter; i++)
        snprintf(sw->filter[i], sizeof sw->filter[i], "%s", filter[i]);
    /* It grows by some 250 KiB per simulated second of the reference
       scenario: chunks of 1 MiB. */
    if (sim_out_file_open(&sw->f, path, (size_t)1 << 20, err, errlen)) {
        sensors_free(sw);
        return NULL;
    }
    sim_writer_def d = {.name = "sensors.jsonl", .ctx = sw, .on_sensor = sensors_reading_out,
                        .on_close = sensors_close, .on_free = sensors_free};
    sim_writer *wr = sim_writer_create(&d);
    if (wr)
        return wr;
nomem:
    snprintf(err, errlen, "out of memory");
    if (sw)
        sensors_free(sw);
    return NULL;
}

/* --- path.png ----------------------------------------------------------------- */

typedef struct plot_writer {
    char path[4096];
    const world_db *w;        /* of the instance sampled (it outlives the writer) */
    int n;
    sim_path_series *truth, *est, *cmd;
    int nmarks, capmarks;
    sim_plot_mark *marks;     /* faults' starts and ends */
} plot_writer;

/* Each fault's start and end, marked where its robot truly is. */
static int plot_event(void *ctx, sim_instance *s, const sim_event *ev, char *err, size_t errlen)
{
    plot_writer *pw = ctx;
    if (strcmp(ev->kind, "fault") || ev->robot < 0)
        return 0;
    if (pw->nmarks == pw->capmarks) {
        int cap = pw->capmarks ? 2 * pw->capmarks : 16;
        sim_plot_mark *m = realloc(pw->marks, sizeof *m * (size_t)cap);
        if (!m) {
            snprintf(err, errlen, "out of memory for the path plot");
            return -1;
        }
        pw->marks = m;
        pw->capmarks = cap;
    }
    sim_truth tr;
    sim_robot_truth(s, ev->robot, &tr);
    pw->marks[pw->nmarks++] = (sim_plot_mark){.robot = ev->robot, .x = tr.state.x,
                                              .y = tr.state.y,
                                              .start = !strncmp(ev->detail, "start", 5)};
    return 0;
}

static int plot_sample(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    plot_writer *pw = ctx;
    pw->w = sim_world(s);
    int n = sim_robot_count(s);
    if (n > pw->n) {
        sim_path_series *a = realloc(pw->truth, sizeof *a * (size_t)n);
        if (a)
            pw->truth = a;
        sim_path_series *b = realloc(pw->est, sizeof *b * (size_t)n);
        if (b)
            pw->est = b;
        sim_path_series *c = realloc(pw->cmd, sizeof *c * (size_t)n);
        if (c)
            pw->cmd = c;
        if (!a || !b || !c) {
            snprintf(err, errlen, "out of memory for the path plot");
            return -1;
        }
        for (int i = pw->n; i < n; i++)
            pw->truth[i] = pw->est[i] = pw->cmd[i] = (sim_path_series){0};
        pw->n = n;
    }
    for (int i = 0; i < n; i++) {
        sim_truth tr;
        vcart_pose est, ref;
        vcart_state vs;
        sim_robot_truth(s, i, &tr);
        cart_view(s, i, &est, &ref, &vs);
        if (sim_path_push(&pw->truth[i], tr.state.x, tr.state.y) ||
            (isfinite(est.x) && sim_path_push(&pw->est[i], est.x, est.y)) ||
            (isfinite(ref.x) && sim_path_push(&pw->cmd[i], ref.x, ref.y))) {
            snprintf(err, errlen, "out of memory for the path plot");
            return -1;
        }
    }
    return 0;
}

static int plot_close(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    plot_writer *pw = ctx;
    /* The world of the samples: the instance may be gone by now. */
    const world_db *w = s ? sim_world(s) : pw->w;
    if (!w)
        return 0;
    int n = w->nrobots;
    const char **names = calloc((size_t)n + 1, sizeof *names);
    sim_path_series *empty = pw->n < n ? calloc((size_t)n, sizeof *empty) : NULL;
    if (!names || (pw->n < n && !empty)) {
        free(names);
        free(empty);
        snprintf(err, errlen, "out of memory for the path plot");
        return -1;
    }
    for (int i = 0; i < n; i++)
        names[i] = w->robots[i].name;
    /* Closed before its first sample: empty paths. */
    int rc = sim_plot_paths(pw->path, w, n, names, empty ? empty : pw->truth,
                            empty ? empty : pw->est, empty ? empty : pw->cmd, pw->nmarks,
                            pw->marks, err, errlen);
    free(empty);
    free(names);
    return rc ? -1 : 0;
}

static void plot_free(void *ctx)
{
    plot_writer *pw = ctx;
    for (int i = 0; i < pw->n; i++) {
        sim_path_free(&pw->truth[i]);
        sim_path_free(&pw->est[i]);
        sim_path_free(&pw->cmd[i]);
    }
    free(pw->truth);
    free(pw->est);
    free(pw->cmd);
    free(pw->marks);
    free(pw);
}

sim_writer *sim_writer_plot(const char *path, double rate, char *err, size_t errlen)
{
    if (!path || !isfinite(rate) || !(rate > 0)) {
        snprintf(err, errlen, "plot: a path and a rate > 0 Hz are needed");
        return NULL;
    }
    plot_writer *pw = calloc(1, sizeof *pw);
    if (!pw) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    snprintf(pw->path, sizeof pw->path, "%s", path);
    sim_writer_def d = {.name = "path.png", .ctx = pw, .rate = rate, .on_sample = plot_sample,
                        .on_event = plot_event, .on_close = plot_close, .on_free = plot_free};
    sim_writer *wr = sim_writer_create(&d);
    if (!wr) {
        snprintf(err, errlen, "out of memory");
        plot_free(pw);
    }
    return wr;
}

/* --- frames ------------------------------------------------------------------- */

typedef struct frames_writer {
    char dir[4096];
    render_context *rc;
    render_view view;
    render_sequence *seq;
    render_robot_state *rstate;
    char (*exception)[32];     /* per robot: the exception latched, for the overlay */
    int nrobots;
    long frames;
} frames_writer;

static int frames_event(void *ctx, sim_instance *s, const sim_event *ev, char *err,
                        size_t errlen)
{
    (void)s;
    (void)err;
    (void)errlen;
    frames_writer *fw = ctx;
    if (ev->robot >= 0 && ev->robot < fw->nrobots &&
        (!strcmp(ev->kind, "bumper") || !strcmp(ev->kind, "following_error")))
        snprintf(fw->exception[ev->robot], sizeof fw->exception[0], "%s", ev->kind);
    return 0;
}

static int frames_sample(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    frames_writer *fw = ctx;
    for (int i = 0; i < fw->nrobots; i++) {
        sim_truth tr;
        vcart_pose est, ref;
        vcart_state vs;
        sim_robot_truth(s, i, &tr);
        cart_view(s, i, &est, &ref, &vs);
        const plant_robot_state *st = &tr.state;
        render_robot_state *rs = &fw->rstate[i];
        rs->x = st->x;
        rs->y = st->y;
        rs->yaw = st->yaw;
        rs->steer_left = st->steer_left;
        rs->steer_right = st->steer_right;
        memcpy(rs->wheel_angle, st->wheel_angle, sizeof rs->wheel_angle);
        rs->speed = st->v;
        rs->curvature = isfinite(vs.curvature) ? vs.curvature : 0;
        if (!vs.exceptions)
            fw->exception[i][0] = '\0';
        rs->exception = fw->exception[i];
    }
    render_frame fr = {.t = sim_time(s), .nrobots = fw->nrobots, .robots = fw->rstate,
                       .sensors = sim_sensors(s)};
    char msg[512], path[4200];
    snprintf(path, sizeof path, "%s/%06ld.png", fw->dir, fw->frames);
    /* Drawn and written on the sequence's threads while the simulation goes on. */
    if (render_sequence_draw(fw->seq, fw->rc, &fw->view, &fr, path, msg, sizeof msg)) {
        /* The failure may be an earlier frame's, written meanwhile: it names its file. */
        snprintf(err, errlen, "frames: %s", msg);
        return -1;
    }
    fw->frames++;
    return 0;
}

static int frames_close(void *ctx, sim_instance *s, char *err, size_t errlen)
{
    (void)s;
    frames_writer *fw = ctx;
    if (fw->seq && render_sequence_flush(fw->seq, err, errlen))
        return -1;
    return 0;
}

static void frames_free(void *ctx)
{
    frames_writer *fw = ctx;
    render_sequence_destroy(fw->seq);
    if (fw->rc)
        render_destroy(fw->rc);
    free(fw->rstate);
    free(fw->exception);
    free(fw);
}

sim_frames_def sim_frames_default_def(void)
{
    return (sim_frames_def){.dir = NULL, .rate = 10, .width = 640, .height = 480,
                            .view = "top", .robot = 0, .gl = "osmesa", .has_eye = false,
                            .overlay = true, .overlay_at = "top_left", .sensors = true};
}

sim_writer *sim_writer_frames(const sim_frames_def *def, const world_db *w, char *err,
                              size_t errlen)
{
    if (!def || !def->dir || !w || !isfinite(def->rate) || !(def->rate > 0)) {
        snprintf(err, errlen, "frames: a folder, a world and a rate > 0 Hz are needed");
        return NULL;
    }
    frames_writer *fw = calloc(1, sizeof *fw);
    if (!fw) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    snprintf(fw->dir, sizeof fw->dir, "%s", def->dir);
    render_def rd = render_default_def();
    rd.width = def->width;
    rd.height = def->height;
    render_view_kind kind;
    if (render_gl_parse(def->gl ? def->gl : "osmesa", &rd.gl)) {
        snprintf(err, errlen, "unknown GL backend '%s'", def->gl);
        goto fail;
    }
    if (render_view_parse(def->view ? def->view : "top", &kind)) {
        snprintf(err, errlen, "unknown view '%s'", def->view);
        goto fail;
    }
    if (!(fw->rc = render_create(w, &rd, err, errlen)))
        goto fail;
    fw->view = render_default_view(w, kind);
    if (def->robot >= 0 && def->robot < w->nrobots)
        fw->view.robot = def->robot;
    if (kind == RENDER_VIEW_FIXED && def->has_eye) {
        memcpy(fw->view.eye, def->eye, sizeof fw->view.eye);
        memcpy(fw->view.target, def->target, sizeof fw->view.target);
    }
    fw->view.overlay = def->overlay;
    fw->view.sensors = def->sensors;
    if (render_corner_parse(def->overlay_at ? def->overlay_at : "top_left",
                            &fw->view.overlay_corner)) {
        snprintf(err, errlen, "frames: unknown overlay corner '%s'", def->overlay_at);
        goto fail;
    }
    for (int i = 0; i < def->nsensor_patterns; i++)
        if (render_view_add_sensor_pattern(&fw->view, def->sensor_patterns[i])) {
            snprintf(err, errlen, "frames: sensor pattern '%s': at most %d of %d characters",
                     def->sensor_patterns[i], RENDER_SENSOR_PATTERNS, WORLD_NAME_MAX - 1);
            goto fail;
        }
    render_sequence_def sd = render_sequence_default_def();
    sd.queue = render_sequence_queue_for(rd.width, rd.height);
    if (!(fw->seq = render_sequence_create(&sd, err, errlen)))
        goto fail;
    fw->nrobots = w->nrobots;
    fw->rstate = calloc((size_t)(w->nrobots ? w->nrobots : 1), sizeof *fw->rstate);
    fw->exception = calloc((size_t)(w->nrobots ? w->nrobots : 1), sizeof *fw->exception);
    if (!fw->rstate || !fw->exception) {
        snprintf(err, errlen, "out of memory");
        goto fail;
    }
    for (int i = 0; i < w->nrobots; i++)
        fw->rstate[i] = render_robot_state_at_rest(w, i);
    sim_writer_def d = {.name = "frames", .ctx = fw, .rate = def->rate,
                        .on_sample = frames_sample, .on_event = frames_event,
                        .on_close = frames_close, .on_free = frames_free};
    sim_writer *wr = sim_writer_create(&d);
    if (wr)
        return wr;
    snprintf(err, errlen, "out of memory");
fail:
    frames_free(fw);
    return NULL;
}

long sim_writer_frames_count(const sim_writer *wr)
{
    if (!wr || wr->def.on_sample != frames_sample)
        return 0;
    return ((const frames_writer *)wr->def.ctx)->frames;
}
