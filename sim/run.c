/*
 * run.c - `marie run`: a scenario's instance, its script, and the writers of
 * log.csv, events.csv, sensors.jsonl, frames/, path.png, then video.mp4 and
 * summary.json (docs/scenario.md describes every column and key).
 */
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

#include "run_provenance_priv.h"
#include "sim_priv.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

sim_run_def sim_run_default_def(void)
{
    return (sim_run_def){.out_dir = NULL, .force = false, .progress = false};
}

/* Encodes the frames into video.mp4 with ffmpeg, if it is installed. */
static void make_video(sim_instance *s, const sim_run_def *def)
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
    snprintf(in, sizeof in, "%s/frames/%%06d.png", def->out_dir);
    snprintf(out, sizeof out, "%s/video.mp4", def->out_dir);
    snprintf(rate, sizeof rate, "%g", s->sc->frames.rate);
    pid_t pid = fork();
    if (pid == 0) {
        execl(path, "ffmpeg", "-nostdin", "-loglevel", "error", "-y", "-framerate", rate, "-i",
              in, "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", out,
              (char *)NULL);
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status)) {
        /* What it left (a full disk, say) is no video. */
        unlink(out);
        sim_log_event(s, -1, "video", "ffmpeg failed: video.mp4 not written");
    } else
        sim_log_event(s, -1, "video", "video.mp4 written");
}

/* --- summary.json --------------------------------------------------------------- */

static json_t *pose_json(double x, double y, double th)
{
    return json_pack("{s:f, s:f, s:f}", "x", x, "y", y, "theta", th);
}

/*
 * summary.json, replaced whole: at the start (status "running"), and at the
 * end ("completed", "failed" or "interrupted").
 */
static int write_summary(const sim_instance *s, const sim_run_def *def, bool running,
                         long frames, double wall, char *err, size_t errlen)
{
    json_t *root = json_object();
    const char *status = running ? "running"
                         : s->status == SIM_OK ? "completed"
                         : s->status == SIM_E_STOPPED ? "interrupted"
                         : "failed";
    double sim_time = s->started ? (double)s->t / SIM_NS : 0.0;
    if (sim_time < 0)
        sim_time = 0;
    json_object_set_new(root, "scenario", json_string(s->sc->path));
    json_object_set_new(root, "world", json_string(s->sc->world));
    json_object_set_new(root, "seed", json_integer((json_int_t)s->sc->seed));
    json_object_set_new(root, "duration", json_real(s->sc->duration));
    json_object_set_new(root, "sim_time", json_real(sim_time));
    json_object_set_new(root, "wall_time", json_real(wall));
    json_object_set_new(root, "real_time_factor", json_real(wall > 0 ? sim_time / wall : 0));
    json_object_set_new(root, "frames", json_integer(frames));
    json_object_set_new(root, "status", json_string(status));
    json_object_set_new(root, "completed", json_boolean(!running && s->status == 0));
    json_object_set_new(root, "error", s->status ? json_string(s->error) : json_null());

    json_t *robots = json_array();
    for (int i = 0; s->plant && i < s->nrobots; i++) {
        plant_robot_state st;
        vcart_pose est = {.x = NAN, .y = NAN, .theta = NAN};
        plant_state(s->plant, i, &st);
        if (!s->robots[i].detached)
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
    /* In the final summary: the first stays as small as it was. */
    if (!running)
        json_object_set_new(root, "provenance", sim_run_provenance(s->sc, s->w, def));

    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    json_object_set_new(root, "peak_rss_mb", json_real((double)ru.ru_maxrss / 1024.0));

    char *text = json_dumps(root, JSON_INDENT(2) | JSON_REAL_PRECISION(10));
    json_decref(root);
    if (!text) {
        snprintf(err, errlen, "%s/summary.json: out of memory", def->out_dir);
        return -1;
    }
    size_t len = strlen(text);
    /* Ended by a newline, as a text file is. */
    char *whole = realloc(text, len + 2);
    if (!whole) {
        free(text);
        snprintf(err, errlen, "%s/summary.json: out of memory", def->out_dir);
        return -1;
    }
    whole[len++] = '\n';
    char path[4200];
    snprintf(path, sizeof path, "%s/summary.json", def->out_dir);
    int rc = sim_out_replace(path, whole, len, err, errlen);
    free(whole);
    return rc;
}

static void progress(const sim_instance *s, double wall, bool final)
{
    double t = (double)s->t / SIM_NS, T = s->sc->duration;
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

/* --- the run --------------------------------------------------------------------- */

/* The writers of a run, attached in the order their samples must come, and
   the folder they write into. */
typedef struct run_writers {
    sim_writer *events, *log, *sensors, *frames, *plot;
    sim_out_dir out;
    sim_out_guard guard;
} run_writers;

/* Claims the output folder for what this run writes, and writes the first
   summary.json. */
static sim_status claim_folder(sim_instance *s, const sim_run_def *def, bool frames,
                               run_writers *rw, char *err, size_t errlen)
{
    const sim_scenario *sc = s->sc;
    /* The run's own files, then those of its hook (the module server's). */
    int nhook = def->hook ? def->hook->nfiles : 0;
    const char **names = malloc(sizeof *names * (size_t)(10 + nhook));
    if (!names) {
        snprintf(err, errlen, "out of memory");
        return SIM_E_NOMEM;
    }
    int n = 0;
    /* The files replaced whole have their temporaries beside them for a moment. */
    names[n++] = "summary.json";
    names[n++] = ".summary.json.tmp";
    names[n++] = "events.csv";
    names[n++] = "log.csv";
    if (sc->sensors_log)
        names[n++] = "sensors.jsonl";
    names[n++] = "path.png";
    names[n++] = ".path.png.tmp";
    if (frames)
        names[n++] = SIM_OUT_FRAMES;
    if (frames && sc->frames.video)
        names[n++] = "video.mp4";
    for (int i = 0; i < nhook; i++)
        names[n++] = def->hook->files[i];
    int claimed = sim_out_claim(&rw->out, def->out_dir, def->force, names, n, frames, err,
                                errlen);
    free(names);
    if (claimed)
        return SIM_E_INPUT;
    /* The files written in lines, which the guardian mends should the run be
       killed; without a guardian a kill can cut their last line. */
    const char *lines[] = {"events.csv", "log.csv", "sensors.jsonl"};
    sim_out_guard_watch(&rw->guard, &rw->out, lines, sc->sensors_log ? 3 : 2);
    /* From now on the folder says what it holds: a run that goes no further
       (killed, say) leaves a summary saying it did not complete. */
    if (write_summary(s, def, true, 0, 0.0, err, errlen))
        return SIM_E_RUNTIME;
    return SIM_OK;
}

static sim_status attach_writers(sim_instance *s, const sim_run_def *def, run_writers *rw,
                                 char *err, size_t errlen)
{
    const sim_scenario *sc = s->sc;
    const char *dir = def->out_dir;
    bool frames = sc->frames.enabled && !def->no_frames;
    sim_status claimed = claim_folder(s, def, frames, rw, err, errlen);
    if (claimed)
        return claimed;
    char path[4096];
    snprintf(path, sizeof path, "%s/log.csv", dir);
    if (!(rw->log = sim_writer_log(path, sc->log_rate, err, errlen)))
        return SIM_E_RUNTIME;
    snprintf(path, sizeof path, "%s/events.csv", dir);
    if (!(rw->events = sim_writer_events(path, err, errlen)))
        return SIM_E_RUNTIME;
    if (sc->sensors_log) {
        const char **names = calloc((size_t)sc->nsensor_filter + 1, sizeof *names);
        if (!names) {
            snprintf(err, errlen, "out of memory");
            return SIM_E_NOMEM;
        }
        for (int i = 0; i < sc->nsensor_filter; i++)
            names[i] = sc->sensor_filter[i];
        snprintf(path, sizeof path, "%s/sensors.jsonl", dir);
        rw->sensors = sim_writer_sensors(path, sc->nsensor_filter, names, sc->sensors_echoes,
                                         err, errlen);
        free(names);
        if (!rw->sensors)
            return SIM_E_RUNTIME;
    }
    if (frames) {
        char fdir[4096];
        snprintf(fdir, sizeof fdir, "%s/frames", dir);
        sim_frames_def fd = sim_frames_default_def();
        fd.dir = fdir;
        fd.rate = sc->frames.rate;
        fd.width = sc->frames.width;
        fd.height = sc->frames.height;
        fd.view = sc->frames.view;
        fd.gl = sc->frames.gl;
        fd.robot = sc->frames.robot[0] ? world_find_robot(s->w, sc->frames.robot) : -1;
        fd.has_eye = sc->frames.eye[0] || sc->frames.eye[1] || sc->frames.eye[2];
        memcpy(fd.eye, sc->frames.eye, sizeof fd.eye);
        memcpy(fd.target, sc->frames.target, sizeof fd.target);
        fd.overlay = !sc->frames.no_overlay;
        fd.overlay_at = sc->frames.overlay_at[0] ? sc->frames.overlay_at : "top_left";
        fd.sensors = !sc->frames.no_sensors;
        const char *patterns[SIM_FRAMES_SENSOR_PATTERNS];
        for (int i = 0; i < sc->frames.nsensor_patterns; i++)
            patterns[i] = sc->frames.sensor_patterns[i];
        fd.nsensor_patterns = sc->frames.nsensor_patterns;
        fd.sensor_patterns = patterns;
        char msg[1024];
        if (!(rw->frames = sim_writer_frames(&fd, s->w, msg, sizeof msg))) {
            snprintf(err, errlen, "%s: %s", sc->path, msg);
            return SIM_E_RUNTIME;
        }
    }
    snprintf(path, sizeof path, "%s/path.png", dir);
    if (!(rw->plot = sim_writer_plot(path, sc->log_rate, err, errlen)))
        return SIM_E_RUNTIME;
    /* Events first (they come as they happen), then samples in the order of
       log row, frame, plot point at each instant. */
    sim_writer *order[] = {rw->events, rw->log, rw->sensors, rw->frames, rw->plot};
    for (size_t i = 0; i < sizeof order / sizeof order[0]; i++)
        if (order[i]) {
            sim_status st = sim_attach_writer(s, order[i], err, errlen);
            if (st)
                return st;
        }
    return SIM_OK;
}

/* Closes one writer, keeping the run's first error. */
static void close_writer(sim_instance *s, sim_writer *wr)
{
    char err[1024] = "";
    if (wr && sim_writer_close(wr, err, sizeof err))
        sim_fail(s, SIM_E_RUNTIME, "%s", err);
}

static void free_writers(run_writers *rw)
{
    sim_writer_destroy(rw->events);
    sim_writer_destroy(rw->log);
    sim_writer_destroy(rw->sensors);
    sim_writer_destroy(rw->frames);
    sim_writer_destroy(rw->plot);
    sim_out_guard_stop(&rw->guard);
    sim_out_release(&rw->out);
}

sim_status sim_run(const sim_scenario *sc, const world_db *w, const sim_run_def *def,
                   sim_run_result *res, char *err, size_t errlen)
{
    memset(res, 0, sizeof *res);
    if (!def->out_dir) {
        snprintf(err, errlen, "no output directory");
        return SIM_E_ARG;
    }
    /* Modules are the module server's (serve.h), which runs them through a
       hook: without one they would be left out without a word. */
    if (sc->nmodules && !def->hook) {
        snprintf(err, errlen, "%s:%d:%d: the scenario names modules: it runs through the "
                 "module server (serve_run(), marie run, marie serve)", sc->path,
                 sc->modules[0].line, sc->modules[0].col);
        return SIM_E_INPUT;
    }
    /* The guardian first, while the process is small: a fork copies its
       page tables, and later writes of the run to pages it shares with the
       child would be copies. */
    run_writers rw = {.out = {.lock = -1}};
    sim_out_guard_start(&rw.guard);
    sim_def sd = sim_default_def();
    sd.stop = def->stop;
    sd.plugins = !def->no_plugins;
    sim_instance *s = NULL;
    sim_status st = sim_create(w, sc, &sd, &s, err, errlen);
    if (st) {
        sim_out_guard_stop(&rw.guard);
        return st;
    }
    st = attach_writers(s, def, &rw, err, errlen);
    if (st) {
        /* Claimed, the folder is the run's: its summary says what went wrong. */
        if (rw.out.lock >= 0) {
            char why[1024];
            sim_fail(s, st, "%s", err);
            /* The first failure stays the one reported, whatever this gives. */
            int rc = write_summary(s, def, false, 0, 0.0, why, sizeof why);
            (void)rc;
        }
        free_writers(&rw);
        sim_destroy(s);
        return st;
    }

    /* The hook's part (the modules, say) before time runs; its failure is
       the run's. */
    if (def->hook && def->hook->start && (st = def->hook->start(def->hook->ctx, s, err, errlen)))
        sim_fail(s, st, "%s", err);
    double t0 = now_s(), last = t0;
    /* A hook that drives the run (a console) advances time itself. */
    if (!s->status && def->hook && def->hook->drive &&
        (st = def->hook->drive(def->hook->ctx, s, (double)s->end / SIM_NS, err, errlen)))
        sim_fail(s, st, "%s", err);
    /* Steps of 50 ms of simulated time between looks at the wall clock. */
    for (int64_t until = 0; !s->status && until < s->end && !(def->hook && def->hook->drive);) {
        until = until + SIM_NS / 20 < s->end ? until + SIM_NS / 20 : s->end;
        sim_advance_to(s, (double)until / SIM_NS);
        double t = now_s();
        if (def->progress && t - last > 0.2) {
            progress(s, t - t0, false);
            last = t;
        }
    }
    if (def->hook && def->hook->finish)
        def->hook->finish(def->hook->ctx, s);
    /* The frames still being drawn and written belong to the run's time. */
    close_writer(s, rw.frames);
    double wall = now_s() - t0;
    if (def->progress)
        progress(s, wall, true);

    long frames = sim_writer_frames_count(rw.frames);
    if (!s->status && frames > 0 && sc->frames.video)
        make_video(s, def);
    close_writer(s, rw.log);
    close_writer(s, rw.sensors);
    close_writer(s, rw.events);
    close_writer(s, rw.plot);
    res->sim_time = (double)s->t / SIM_NS;
    res->wall_time = wall;
    res->real_time_factor = wall > 0 ? res->sim_time / wall : 0;
    res->frames = frames;
    res->events = s->events_total;
    res->interrupted = s->status == SIM_E_STOPPED;
    st = s->status;
    char why[1024];
    if (write_summary(s, def, false, frames, wall, why, sizeof why)) {
        /* The run's first failure stays the one reported. */
        if (st)
            snprintf(err, errlen, "%s (and summary.json still says the run is running: %s)",
                     s->error, why);
        else
            snprintf(err, errlen, "%s", why);
        st = st ? st : SIM_E_RUNTIME;
    } else if (st) {
        snprintf(err, errlen, "%s", s->error);
    }
    free_writers(&rw);
    sim_destroy(s);
    return st;
}
