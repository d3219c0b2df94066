/*
 * run.c - `marie run`: a scenario on the simulation clock, and what it
 * writes: log.csv, events.csv, sensors.jsonl, frames/, video.mp4, path.png,
 * summary.json (docs/scenario.md describes every column and key).
 */
#include <errno.h>
#include <jansson.h>
#include <libfyaml.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cairo.h>

#include "render.h"
#include "sim_priv.h"

#define NS 1000000000LL

const char *const sim_event_names[SIM_EVENT_NAMES] = {
    "script", "bumper", "following_error", "segment_complete", "limit", "invalid_command",
};

typedef struct run_out {
    const sim_run_def *def;
    FILE *log, *sensors;
    render_context *rc;
    render_view view;
    render_sequence *seq;
    render_robot_state *rstate;
    long frames;
    char *json;          /* sensors.jsonl line buffer */
    char *log_buf, *sensors_buf; /* stdio buffers of log.csv and sensors.jsonl */
    size_t json_len;
    bool *sensor_on;     /* per (robot, sensor) flat index: written to sensors.jsonl */
    int *sensor_base;    /* first flat index of each robot */
} run_out;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* --- log.csv ------------------------------------------------------------------ */

static const char log_header[] =
    "t,robot,x,y,theta,est_x,est_y,est_theta,v,omega,cmd_v,cmd_curvature,"
    "steer_left,steer_right,w_rl,w_rr,w_fl,w_fr,u_left,u_right,u_steer,"
    "i_left,i_right,i_steer,slip_rl,slip_rr,slip_fl,slip_fr,"
    "bumper_front,bumper_rear,bumper_left,bumper_right,exceptions\n";

static void on_log(sim_instance *s, void *ctx)
{
    run_out *o = ctx;
    double t = (double)s->t / NS;
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        plant_robot_state st;
        vcart_pose est, ref;
        vcart_state vs;
        plant_state(s->plant, i, &st);
        vcart_estimate(r->vc, &est);
        vcart_reference(r->vc, &ref);
        vcart_get_state(r->vc, &vs);
        if (sim_path_push(&r->truth, st.x, st.y) || sim_path_push(&r->est, est.x, est.y) ||
            sim_path_push(&r->cmd, ref.x, ref.y)) {
            s->status = 3;
            snprintf(s->error, sizeof s->error, "out of memory for the path plot");
            return;
        }
        if (!o->log)
            continue;
        FILE *f = o->log;
        char num[64];
        sim_format_fixed(num, sizeof num, t, 6);
        fputs(num, f);
        fputc(',', f);
        sim_csv_field(f, s->w->robots[i].name);
        const double six[] = {st.x, st.y, st.yaw, est.x, est.y, est.theta, st.v, st.omega,
                              vs.speed, vs.curvature, st.steer_left, st.steer_right};
        const double five[] = {st.wheel_speed[0], st.wheel_speed[1], st.wheel_speed[2],
                               st.wheel_speed[3], st.motor_output[0], st.motor_output[1],
                               st.motor_output[2], st.motor_current[0], st.motor_current[1],
                               st.motor_current[2], st.slip[0], st.slip[1], st.slip[2],
                               st.slip[3]};
        /* Columns in the order of log_header: 12 with six decimals, 14 with five. */
        for (size_t k = 0; k < sizeof six / sizeof six[0]; k++) {
            num[0] = ',';
            fwrite(num, 1, 1 + (size_t)sim_format_fixed(num + 1, sizeof num - 1, six[k], 6), f);
        }
        for (size_t k = 0; k < sizeof five / sizeof five[0]; k++) {
            num[0] = ',';
            fwrite(num, 1, 1 + (size_t)sim_format_fixed(num + 1, sizeof num - 1, five[k], 5), f);
        }
        for (int z = 0; z < WORLD_ZONES; z++)
            fputs(st.bumper[z] ? ",1" : ",0", f);
        fprintf(f, ",%u\n", vs.exceptions);
    }
}

/* --- sensors.jsonl ------------------------------------------------------------- */

static void on_sensors(sim_instance *s, void *ctx)
{
    run_out *o = ctx;
    if (!o->sensors)
        return;
    double t = (double)s->t / NS;
    for (int i = 0; i < s->nrobots; i++) {
        const world_robot_type *ty = &s->w->types[s->w->robots[i].type];
        for (int k = 0; k < ty->nsensors; k++) {
            const sensors_reading *rd = sensors_get(s->sensors, i, k);
            if (!o->sensor_on[o->sensor_base[i] + k] || rd->t != t)
                continue;
            int n;
            while ((n = sensors_reading_json(s->sensors, rd, s->sc->sensors_echoes, o->json,
                                             o->json_len)) < 0) {
                char *bigger = realloc(o->json, 2 * o->json_len);
                if (!bigger) {
                    s->status = 3;
                    snprintf(s->error, sizeof s->error, "out of memory for sensors.jsonl");
                    return;
                }
                o->json = bigger;
                o->json_len *= 2;
            }
            fwrite(o->json, 1, (size_t)n, o->sensors);
            fputc('\n', o->sensors);
        }
    }
}

/* --- frames -------------------------------------------------------------------- */

static void on_frame(sim_instance *s, void *ctx)
{
    run_out *o = ctx;
    for (int i = 0; i < s->nrobots; i++) {
        plant_robot_state st;
        vcart_state vs;
        plant_state(s->plant, i, &st);
        vcart_get_state(s->robots[i].vc, &vs);
        render_robot_state *rs = &o->rstate[i];
        rs->x = st.x;
        rs->y = st.y;
        rs->yaw = st.yaw;
        rs->steer_left = st.steer_left;
        rs->steer_right = st.steer_right;
        memcpy(rs->wheel_angle, st.wheel_angle, sizeof rs->wheel_angle);
        rs->speed = st.v;
        rs->curvature = vs.curvature;
        rs->exception = s->robots[i].exception;
    }
    render_frame fr = {.t = (double)s->t / NS, .nrobots = s->nrobots, .robots = o->rstate,
                       .sensors = s->sensors};
    char err[512], path[4096];
    snprintf(path, sizeof path, "%s/frames/%06ld.png", o->def->out_dir, o->frames);
    /* Drawn and written on the sequence's threads while the simulation goes on. */
    if (render_sequence_draw(o->seq, o->rc, &o->view, &fr, path, err, sizeof err)) {
        s->status = 3;
        snprintf(s->error, sizeof s->error, "frame %ld: %s", o->frames, err);
        return;
    }
    o->frames++;
}

static int open_frames(run_out *o, const sim_instance *s, char *err, size_t errlen)
{
    const sim_scenario *sc = s->sc;
    render_def rd = render_default_def();
    rd.width = sc->frames.width;
    rd.height = sc->frames.height;
    if (render_gl_parse(sc->frames.gl, &rd.gl)) {
        snprintf(err, errlen, "%s: unknown GL backend '%s'", sc->path, sc->frames.gl);
        return -1;
    }
    if (!(o->rc = render_create(s->w, &rd, err, errlen)))
        return -1;
    render_view_kind kind;
    if (render_view_parse(sc->frames.view, &kind)) {
        snprintf(err, errlen, "%s: unknown view '%s'", sc->path, sc->frames.view);
        return -1;
    }
    o->view = render_default_view(s->w, kind);
    if (sc->frames.robot[0])
        o->view.robot = world_find_robot(s->w, sc->frames.robot);
    if (kind == RENDER_VIEW_FIXED && (sc->frames.eye[0] || sc->frames.eye[1] || sc->frames.eye[2])) {
        memcpy(o->view.eye, sc->frames.eye, sizeof o->view.eye);
        memcpy(o->view.target, sc->frames.target, sizeof o->view.target);
    }
    render_sequence_def sd = render_sequence_default_def();
    sd.queue = render_sequence_queue_for(rd.width, rd.height);
    if (!(o->seq = render_sequence_create(&sd, err, errlen)))
        return -1;
    o->rstate = calloc((size_t)(s->nrobots ? s->nrobots : 1), sizeof *o->rstate);
    if (!o->rstate) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (int i = 0; i < s->nrobots; i++)
        o->rstate[i] = render_robot_state_at_rest(s->w, i);
    return 0;
}

/* Encodes the frames into video.mp4 with ffmpeg, if it is installed. */
static void make_video(sim_instance *s, run_out *o)
{
    char path[4096], in[4096], out[4096], rate[32];
    const char *env = getenv("PATH");
    bool found = false;
    for (const char *p = env ? env : "/usr/bin:/bin"; *p && !found;) {
        const char *e = strchr(p, ':');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        snprintf(path, sizeof path, "%.*s/ffmpeg", (int)n, p);
        found = access(path, X_OK) == 0;
        p += n + (e ? 1 : 0);
    }
    if (!found) {
        sim_log_event(s, -1, "video", "video.mp4 not written: ffmpeg is not installed "
                         "(apt-get install ffmpeg); the frames are in frames/");
        fprintf(stderr, "marie run: video.mp4 not written: ffmpeg is not installed "
                "(apt-get install ffmpeg)\n");
        return;
    }
    snprintf(in, sizeof in, "%s/frames/%%06d.png", o->def->out_dir);
    snprintf(out, sizeof out, "%s/video.mp4", o->def->out_dir);
    snprintf(rate, sizeof rate, "%g", s->sc->frames.rate);
    pid_t pid = fork();
    if (pid == 0) {
        execl(path, "ffmpeg", "-nostdin", "-loglevel", "error", "-y", "-framerate", rate, "-i",
              in, "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", out,
              (char *)NULL);
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status))
        sim_log_event(s, -1, "video", "ffmpeg failed: video.mp4 may be missing");
    else
        sim_log_event(s, -1, "video", "video.mp4 written");
}

/* --- summary.json --------------------------------------------------------------- */

static json_t *pose_json(double x, double y, double th)
{
    return json_pack("{s:f, s:f, s:f}", "x", x, "y", y, "theta", th);
}

static int write_summary(const sim_instance *s, const run_out *o, double wall, char *err,
                         size_t errlen)
{
    json_t *root = json_object();
    double sim_time = s->started ? (double)s->t / NS : 0.0;
    if (sim_time < 0)
        sim_time = 0;
    json_object_set_new(root, "scenario", json_string(s->sc->path));
    json_object_set_new(root, "world", json_string(s->sc->world));
    json_object_set_new(root, "seed", json_integer((json_int_t)s->sc->seed));
    json_object_set_new(root, "duration", json_real(s->sc->duration));
    json_object_set_new(root, "sim_time", json_real(sim_time));
    json_object_set_new(root, "wall_time", json_real(wall));
    json_object_set_new(root, "real_time_factor", json_real(wall > 0 ? sim_time / wall : 0));
    json_object_set_new(root, "frames", json_integer(o->frames));
    json_object_set_new(root, "completed", json_boolean(s->status == 0));
    json_object_set_new(root, "error", s->status ? json_string(s->error) : json_null());

    json_t *robots = json_array();
    for (int i = 0; s->plant && i < s->nrobots; i++) {
        plant_robot_state st;
        vcart_pose est;
        plant_state(s->plant, i, &st);
        vcart_estimate(s->robots[i].vc, &est);
        json_t *r = json_object();
        json_object_set_new(r, "name", json_string(s->w->robots[i].name));
        json_object_set_new(r, "true_pose", pose_json(st.x, st.y, st.yaw));
        json_object_set_new(r, "estimated_pose", pose_json(est.x, est.y, est.theta));
        double dth = remainder(est.theta - st.yaw, 2 * M_PI);
        json_object_set_new(r, "dead_reckoning_error",
                            json_pack("{s:f, s:f}", "position", hypot(est.x - st.x, est.y - st.y),
                                      "heading", fabs(dth)));
        json_array_append_new(robots, r);
    }
    json_object_set_new(root, "robots", robots);

    json_t *ev = json_object();
    for (int i = 0; i < SIM_EVENT_NAMES; i++)
        json_object_set_new(ev, sim_event_names[i], json_integer(s->event_kind_count[i]));
    json_object_set_new(ev, "total", json_integer(s->events_total));
    json_object_set_new(root, "events", ev);

    json_t *lib = json_object();
    json_object_set_new(lib, "marie", json_string(MARIE_VERSION));
    json_object_set_new(lib, "ode", json_string(MARIE_ODE_VERSION));
    json_object_set_new(lib, "embree", json_string(sensors_embree_version()));
    json_object_set_new(lib, "libpng", json_string(png_libpng_ver));
    json_object_set_new(lib, "cairo", json_string(cairo_version_string()));
    json_object_set_new(lib, "jansson", json_string(jansson_version_str()));
    json_object_set_new(lib, "libfyaml", json_string(fy_library_version()));
    json_object_set_new(root, "libraries", lib);

    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    json_object_set_new(root, "peak_rss_mb", json_real((double)ru.ru_maxrss / 1024.0));

    char path[4096];
    snprintf(path, sizeof path, "%s/summary.json", o->def->out_dir);
    int rc = json_dump_file(root, path, JSON_INDENT(2) | JSON_REAL_PRECISION(10));
    json_decref(root);
    if (rc) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

/* --- the run --------------------------------------------------------------------- */

static void progress(const sim_instance *s, double wall, bool final)
{
    double t = (double)s->t / NS, T = s->sc->duration;
    double f = T > 0 ? t / T : 1, rtf = wall > 0 ? t / wall : 0;
    double left = rtf > 0 ? (T - t) / rtf : 0;
    char bar[31];
    int full = (int)(f * 30 + 0.5);
    for (int i = 0; i < 30; i++)
        bar[i] = i < full ? '#' : '.';
    bar[30] = '\0';
    fprintf(stderr, "\r[%s] %7.2f / %.2f s  %7.1fx real time  %4.0f s left%s", bar, t, T, rtf,
            left, final ? "\n" : "");
}

static int setup_outputs(run_out *o, sim_instance *s, char *err, size_t errlen)
{
    const char *dir = o->def->out_dir;
    bool frames = s->sc->frames.enabled && !o->def->no_frames;
    if (sim_out_prepare(dir, o->def->force, frames, err, errlen))
        return 2;
    if (!(o->log = sim_out_open(dir, "log.csv", err, errlen)) ||
        !(s->events = sim_out_open(dir, "events.csv", err, errlen)))
        return 3;
    /* Large stdio buffers: few, large writes (see sim_out_buffer). */
    o->log_buf = sim_out_buffer(o->log, (size_t)1 << 16);
    fputs(log_header, o->log);
    fputs("t,robot,event,detail\n", s->events);
    if (s->sc->sensors_log) {
        if (!(o->sensors = sim_out_open(dir, "sensors.jsonl", err, errlen)))
            return 3;
        /* It grows by some 250 KiB per simulated second of the reference scenario. */
        o->sensors_buf = sim_out_buffer(o->sensors, (size_t)1 << 20);
        int total = 0;
        o->sensor_base = calloc((size_t)s->nrobots + 1, sizeof *o->sensor_base);
        for (int i = 0; o->sensor_base && i < s->nrobots; i++) {
            o->sensor_base[i] = total;
            total += s->w->types[s->w->robots[i].type].nsensors;
        }
        o->sensor_on = calloc((size_t)total + 1, sizeof *o->sensor_on);
        o->json_len = 1 << 16;
        o->json = malloc(o->json_len);
        if (!o->sensor_base || !o->sensor_on || !o->json) {
            snprintf(err, errlen, "out of memory");
            return 3;
        }
        for (int i = 0; i < s->nrobots; i++) {
            const world_robot_type *t = &s->w->types[s->w->robots[i].type];
            for (int k = 0; k < t->nsensors; k++) {
                bool on = s->sc->nsensor_filter == 0;
                char name[2 * WORLD_NAME_MAX + 1];
                snprintf(name, sizeof name, "%s/%s", s->w->robots[i].name, t->sensors[k].name);
                for (int f = 0; f < s->sc->nsensor_filter; f++)
                    on |= !strcmp(name, s->sc->sensor_filter[f]);
                o->sensor_on[o->sensor_base[i] + k] = on;
            }
        }
    }
    if (frames && open_frames(o, s, err, errlen))
        return 3;
    s->hooks = (sim_hooks){
        .ctx = o,
        .log_period = llround(1e9 / s->sc->log_rate),
        .next_log = 0,
        .frame_period = frames ? llround(1e9 / s->sc->frames.rate) : INT64_MAX,
        .next_frame = frames ? 0 : INT64_MAX,
        .on_log = on_log,
        .on_frame = frames ? on_frame : NULL,
        .on_sensors = on_sensors,
    };
    return 0;
}

/* Waits for the frame writer: every frame submitted is on disk after this. */
static void finish_frames(run_out *o, sim_instance *s)
{
    char err[512];
    if (o->seq && render_sequence_flush(o->seq, err, sizeof err) && !s->status) {
        s->status = 3;
        snprintf(s->error, sizeof s->error, "%s", err);
    }
}

static void close_outputs(run_out *o, sim_instance *s)
{
    finish_frames(o, s);
    render_sequence_destroy(o->seq);
    if (o->rc)
        render_destroy(o->rc);
    free(o->rstate);
    FILE *files[3] = {o->log, o->sensors, s->events};
    for (int i = 0; i < 3; i++)
        if (files[i] && fclose(files[i]) && !s->status) {
            s->status = 3;
            snprintf(s->error, sizeof s->error, "%s: write failed: %s", o->def->out_dir,
                     strerror(errno));
        }
    s->events = NULL;
    free(o->log_buf);
    free(o->sensors_buf);
    free(o->json);
    free(o->sensor_on);
    free(o->sensor_base);
}

static void write_plot(sim_instance *s, run_out *o)
{
    const char **names = calloc((size_t)s->nrobots + 1, sizeof *names);
    sim_path_series *truth = calloc((size_t)s->nrobots + 1, sizeof *truth);
    sim_path_series *est = calloc((size_t)s->nrobots + 1, sizeof *est);
    sim_path_series *cmd = calloc((size_t)s->nrobots + 1, sizeof *cmd);
    char err[512], path[4096];
    if (names && truth && est && cmd) {
        for (int i = 0; i < s->nrobots; i++) {
            names[i] = s->w->robots[i].name;
            truth[i] = s->robots[i].truth;
            est[i] = s->robots[i].est;
            cmd[i] = s->robots[i].cmd;
        }
        snprintf(path, sizeof path, "%s/path.png", o->def->out_dir);
        if (sim_plot_paths(path, s->w, s->nrobots, names, truth, est, cmd, err, sizeof err) &&
            !s->status) {
            s->status = 3;
            snprintf(s->error, sizeof s->error, "%s", err);
        }
    }
    free(names);
    free(truth);
    free(est);
    free(cmd);
}

int sim_run(const sim_scenario *sc, const world_db *w, const sim_run_def *def,
            sim_run_result *res, char *err, size_t errlen)
{
    memset(res, 0, sizeof *res);
    if (!def->out_dir) {
        snprintf(err, errlen, "no output directory");
        return 2;
    }
    sim_instance s;
    run_out o = {.def = def};
    if (sim_instance_create(&s, sc, w, err, errlen)) {
        sim_instance_destroy(&s);
        return 2;
    }
    s.stop = def->stop;
    int rc = setup_outputs(&o, &s, err, errlen);
    if (rc) {
        close_outputs(&o, &s);
        sim_instance_destroy(&s);
        return rc;
    }

    double t0 = now_s(), last = t0;
    /* Steps of 50 ms of simulated time between looks at the wall clock. */
    for (int64_t until = 0; !s.status && until < s.end;) {
        until = until + NS / 20 < s.end ? until + NS / 20 : s.end;
        sim_instance_advance(&s, until);
        double t = now_s();
        if (def->progress && t - last > 0.2) {
            progress(&s, t - t0, false);
            last = t;
        }
    }
    /* The frames still being drawn and written belong to the run's time. */
    finish_frames(&o, &s);
    double wall = now_s() - t0;
    if (def->progress)
        progress(&s, wall, true);

    if (!s.status && o.frames > 0 && sc->frames.video)
        make_video(&s, &o);
    close_outputs(&o, &s);
    write_plot(&s, &o);
    res->sim_time = (double)s.t / NS;
    res->wall_time = wall;
    res->real_time_factor = wall > 0 ? res->sim_time / wall : 0;
    res->frames = o.frames;
    res->events = s.events_total;
    res->interrupted = s.status == 4;
    rc = s.status;
    if (rc)
        snprintf(err, errlen, "%s", s.error);
    if (write_summary(&s, &o, wall, err, errlen) && !rc)
        rc = 3;
    sim_instance_destroy(&s);
    return rc;
}
