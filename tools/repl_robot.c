/*
 * repl_robot.c - the commands of `marie repl` on robots, sensors, the clock
 * and frames: place, mount, unmount, sensors, read, truth, step, run, time,
 * render. Angles typed are degrees; readings print as `marie sense` prints
 * them (reading.c).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "reading_priv.h"
#include "render.h"
#include "repl_priv.h"

int repl_cmd_place(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    int robot, rc = repl_nargs(rs, argc, 4, 4);
    double x, y, yaw;
    if (rc || (rc = repl_robot(rs, argv[1], &robot)) || (rc = repl_number(rs, "X", argv[2], &x)) ||
        (rc = repl_number(rs, "Y", argv[3], &y)) || (rc = repl_number(rs, "YAW", argv[4], &yaw)))
        return rc;
    /* Degrees to radians as `marie sense --place` converts them. */
    yaw *= WORLD_DEG;
    char err[512];
    sim_status st = sim_robot_place(rs->s, robot, x, y, yaw, err, sizeof err);
    if (st)
        return repl_sim_error(rs, st, err);
    vcart *vc = sim_robot_vcart(rs->s, robot);
    if (vc)
        vcart_set_pose(vc, x, y, yaw);
    return REPL_OK;
}

static int parse_kind(const char *s, world_sensor_kind *k)
{
    for (int i = 0; i < WORLD_SENSOR_KINDS; i++)
        if (!strcmp(s, world_sensor_kind_name((world_sensor_kind)i))) {
            *k = (world_sensor_kind)i;
            return 0;
        }
    return -1;
}

int repl_cmd_mount(repl_session *rs, int argc, char **argv, FILE *out)
{
    int robot, rc = repl_nargs(rs, argc, 7, 9);
    if (rc || (rc = repl_robot(rs, argv[1], &robot)))
        return rc;
    world_sensor_def d;
    world_sensor_kind kind;
    int like = sim_sensor_find(rs->s, robot, argv[3]);
    if (like >= 0)
        d = *sensors_def(sim_sensors(rs->s), robot, like);
    else if (!parse_kind(argv[3], &kind))
        world_sensor_default(&d, kind);
    else
        return repl_usage(rs, "LIKE '%s' is neither a sensor kind nor a sensor of %s", argv[3],
                          argv[1]);
    if (strlen(argv[2]) >= sizeof d.name)
        return repl_usage(rs, "NAME '%s' is longer than %d characters", argv[2],
                          (int)sizeof d.name - 1);
    strcpy(d.name, argv[2]);
    double yaw, pitch = d.pitch / WORLD_DEG;
    if ((rc = repl_number(rs, "X", argv[4], &d.x)) || (rc = repl_number(rs, "Y", argv[5], &d.y)) ||
        (rc = repl_number(rs, "Z", argv[6], &d.z)) ||
        (rc = repl_number(rs, "YAW", argv[7], &yaw)) ||
        (argc > 8 && (rc = repl_number(rs, "PITCH", argv[8], &pitch))) ||
        (argc > 9 && (rc = repl_number(rs, "RATE", argv[9], &d.rate))))
        return rc;
    d.yaw = yaw * WORLD_DEG;
    d.pitch = pitch * WORLD_DEG;
    char err[512];
    int index;
    sim_status st = sim_sensor_mount(rs->s, robot, &d, &index, err, sizeof err);
    if (st)
        return repl_sim_error(rs, st, err);
    if (!rs->replaying)
        fprintf(out, "%s/%s mounted in slot %d\n", argv[1], d.name, index);
    return REPL_OK;
}

int repl_cmd_unmount(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    int robot, sensor, rc = repl_nargs(rs, argc, 2, 2);
    if (rc || (rc = repl_robot(rs, argv[1], &robot)) ||
        (rc = repl_sensor(rs, robot, argv[2], &sensor)))
        return rc;
    sim_status st = sim_sensor_unmount(rs->s, robot, sensor);
    return st ? repl_sim_error(rs, st, NULL) : REPL_OK;
}

int repl_cmd_sensors(repl_session *rs, int argc, char **argv, FILE *out)
{
    int robot, rc = repl_nargs(rs, argc, 1, 1);
    if (rc || (rc = repl_robot(rs, argv[1], &robot)))
        return rc;
    const sensors_sim *ss = sim_sensors(rs->s);
    for (int k = 0; k < sim_sensor_count(rs->s, robot); k++) {
        const world_sensor_def *d = sensors_def(ss, robot, k);
        if (d)
            fprintf(out,
                    "%3d %-14s %-11s x %g m, y %g m, z %g m, yaw %g deg, pitch %g deg, %g Hz\n", k,
                    d->name, world_sensor_kind_name(d->kind), d->x, d->y, d->z, d->yaw / WORLD_DEG,
                    d->pitch / WORLD_DEG, d->rate);
    }
    return REPL_OK;
}

int repl_cmd_read(repl_session *rs, int argc, char **argv, FILE *out)
{
    bool json = argc > 1 && !strcmp(argv[argc - 1], "--json");
    if (json)
        argc--;
    int robot, sensor = -1, rc = repl_nargs(rs, argc, 1, 2);
    /* SENSOR ending in '*': every sensor whose name starts with the rest. */
    size_t plen = argc > 2 ? strlen(argv[2]) : 0;
    bool prefix = plen > 0 && argv[2][plen - 1] == '*';
    if (rc || (rc = repl_robot(rs, argv[1], &robot)) ||
        (argc > 2 && !prefix && (rc = repl_sensor(rs, robot, argv[2], &sensor))))
        return rc;
    int n = sim_sensor_count(rs->s, robot);
    const sensors_reading **r = malloc(sizeof *r * (size_t)(n > 0 ? n : 1));
    if (!r)
        return repl_fail(rs, REPL_E_RUNTIME, "out of memory");
    int m = 0;
    for (int k = sensor >= 0 ? sensor : 0; k < (sensor >= 0 ? sensor + 1 : n); k++) {
        const sensors_reading *rd = sim_sensor_reading(rs->s, robot, k);
        if (!rd || (prefix && strncmp(repl_sensor_name(rs, robot, k), argv[2], plen - 1)))
            continue;
        r[m++] = rd;
        if (!json && rd->t < 0)
            fprintf(out, "%s/%s (%s): no reading yet\n", argv[1], repl_sensor_name(rs, robot, k),
                    world_sensor_kind_name(rd->kind));
        else if (!json)
            reading_print_text(out, &rs->w, repl_sensor_name(rs, robot, k), rd);
    }
    rc = json && reading_print_json(out, sim_sensors(rs->s), m, r) ? REPL_E_RUNTIME : REPL_OK;
    free(r);
    if (rc)
        return repl_fail(rs, rc, "out of memory");
    if (prefix && m == 0)
        return repl_usage(rs, "SENSOR '%s' matches no sensor of %s", argv[2], argv[1]);
    return REPL_OK;
}

/* v rounded to a multiple of q, with no negative zero: text for people, to
   the millimetre and the hundredth of a degree (JSON has every digit). */
static double tidy(double v, double q)
{
    double r = round(v / q) * q;
    return r == 0 ? 0.0 : r;
}

static void truth_text(FILE *out, const char *name, double t, const sim_truth *tr)
{
    const plant_robot_state *s = &tr->state;
    fprintf(out, "%s at t %.6f s: x %.3f m, y %.3f m, yaw %.2f deg, z %.3f m\n", name, t,
            tidy(s->x, 1e-3), tidy(s->y, 1e-3), tidy(s->yaw / WORLD_DEG, 1e-2), tidy(s->z, 1e-3));
    fprintf(out, "  speed %.3f m/s, yaw rate %.2f deg/s, steering left %.2f deg, right %.2f deg\n",
            tidy(s->v, 1e-3), tidy(s->omega / WORLD_DEG, 1e-2),
            tidy(s->steer_left / WORLD_DEG, 1e-2), tidy(s->steer_right / WORLD_DEG, 1e-2));
    fprintf(out, "  motors (rad/s):");
    for (int a = 0; a < WORLD_AXES; a++)
        fprintf(out, " %.2f", tidy(s->motor_speed[a], 1e-2));
    fprintf(out, "; encoders (ticks):");
    for (int a = 0; a < WORLD_AXES; a++)
        fprintf(out, " %ld", (long)s->encoder[a]);
    fprintf(out, "\n  bumpers:");
    static const char *const zone[WORLD_ZONES] = {"front", "rear", "left", "right"};
    bool any = false;
    for (int z = 0; z < WORLD_ZONES; z++)
        if (s->bumper[z]) {
            fprintf(out, " %s", zone[z]);
            any = true;
        }
    fprintf(out, "%s; contact %s\n", any ? "" : " none", tr->contact ? "yes" : "no");
}

static void truth_json(FILE *out, const char *name, double t, const sim_truth *tr)
{
    const plant_robot_state *s = &tr->state;
    fprintf(out,
            "{\"robot\":\"%s\",\"t\":%.17g,\"x\":%.17g,\"y\":%.17g,\"yaw\":%.17g,\"z\":%.17g,"
            "\"roll\":%.17g,\"pitch\":%.17g,\"v\":%.17g,\"omega\":%.17g,"
            "\"steer_left\":%.17g,\"steer_right\":%.17g,\"motor_speed\":[",
            name, t, s->x, s->y, s->yaw, s->z, s->roll, s->pitch, s->v, s->omega, s->steer_left,
            s->steer_right);
    for (int a = 0; a < WORLD_AXES; a++)
        fprintf(out, "%s%.17g", a ? "," : "", s->motor_speed[a]);
    fprintf(out, "],\"encoder\":[");
    for (int a = 0; a < WORLD_AXES; a++)
        fprintf(out, "%s%ld", a ? "," : "", (long)s->encoder[a]);
    fprintf(out, "],\"bumper\":[");
    for (int z = 0; z < WORLD_ZONES; z++)
        fprintf(out, "%s%s", z ? "," : "", s->bumper[z] ? "true" : "false");
    fprintf(out, "],\"contact\":%s}\n", tr->contact ? "true" : "false");
}

int repl_cmd_truth(repl_session *rs, int argc, char **argv, FILE *out)
{
    bool json = argc > 1 && !strcmp(argv[argc - 1], "--json");
    int robot, rc = repl_nargs(rs, argc - json, 1, 1);
    if (rc || (rc = repl_robot(rs, argv[1], &robot)))
        return rc;
    sim_truth tr;
    sim_status st = sim_robot_truth(rs->s, robot, &tr);
    if (st)
        return repl_sim_error(rs, st, NULL);
    (json ? truth_json : truth_text)(out, argv[1], sim_time(rs->s), &tr);
    return REPL_OK;
}

/* Runs the clock to t (s). */
static int advance(repl_session *rs, double t)
{
    sim_status st = sim_advance_to(rs->s, t);
    return st ? repl_sim_error(rs, st, NULL) : REPL_OK;
}

int repl_cmd_step(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    double d;
    int rc = repl_nargs(rs, argc, 0, 1);
    if (rc)
        return rc;
    if (argc == 1) {
        sim_status st = sim_step(rs->s);
        return st ? repl_sim_error(rs, st, NULL) : REPL_OK;
    }
    if ((rc = repl_number(rs, "DURATION", argv[1], &d)))
        return rc;
    if (d < 0)
        return repl_usage(rs, "DURATION %g is negative", d);
    return advance(rs, sim_time(rs->s) + d);
}

/* Steps until an event of that kind is logged, for at most timeout s. */
static int run_until_event(repl_session *rs, const char *kind, double timeout)
{
    long before = sim_event_count(rs->s, kind);
    double end = sim_time(rs->s) + timeout;
    while (sim_event_count(rs->s, kind) == before) {
        if (sim_time(rs->s) >= end)
            return repl_fail(rs, REPL_E_USAGE, "no '%s' event within %g s (until t = %.6f s)", kind,
                             timeout, sim_time(rs->s));
        sim_status st = sim_step(rs->s);
        if (st)
            return repl_sim_error(rs, st, NULL);
    }
    return REPL_OK;
}

int repl_cmd_run(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    int rc = repl_nargs(rs, argc, 2, 4);
    if (rc)
        return rc;
    if (strcmp(argv[1], "until"))
        return repl_usage(rs, "'%s' where 'until' was expected", argv[1]);
    if (!strcmp(argv[2], "event")) {
        double timeout = 60;
        if (argc < 4)
            return repl_usage(rs, "NAME of the event missing");
        if (argc > 4 && (rc = repl_number(rs, "TIMEOUT", argv[4], &timeout)))
            return rc;
        if (timeout <= 0)
            return repl_usage(rs, "TIMEOUT %g is not above 0", timeout);
        return run_until_event(rs, argv[3], timeout);
    }
    double t;
    if (argc > 3)
        return repl_usage(rs, "too many arguments after TIME");
    if ((rc = repl_number(rs, "TIME", argv[2], &t)))
        return rc;
    if (t < sim_time(rs->s))
        return repl_usage(rs, "TIME %g is before the present time %.6f s", t, sim_time(rs->s));
    return advance(rs, t);
}

int repl_cmd_time(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)argv;
    int rc = repl_nargs(rs, argc, 0, 0);
    if (!rc)
        fprintf(out, "t %.6f s, physics step %g s\n", sim_time(rs->s), sim_physics_dt(rs->s));
    return rc;
}

/* The robots as the frames writer shows them: ground truth and the cart. */
static void frame_states(repl_session *rs, render_robot_state *st)
{
    for (int i = 0; i < sim_robot_count(rs->s); i++) {
        sim_truth tr;
        sim_robot_truth(rs->s, i, &tr);
        st[i] = (render_robot_state){.x = tr.state.x,
                                     .y = tr.state.y,
                                     .yaw = tr.state.yaw,
                                     .steer_left = tr.state.steer_left,
                                     .steer_right = tr.state.steer_right,
                                     .speed = tr.state.v};
        memcpy(st[i].wheel_angle, tr.state.wheel_angle, sizeof st[i].wheel_angle);
        vcart *vc = sim_robot_vcart(rs->s, i);
        if (vc) {
            vcart_state vs;
            vcart_get_state(vc, &vs);
            st[i].curvature = isfinite(vs.curvature) ? vs.curvature : 0;
            st[i].exception = vs.exceptions ? "exception" : NULL;
        }
    }
}

static int draw(repl_session *rs, render_view *v, int width, int height, const char *path)
{
    char err[1024];
    int n = sim_robot_count(rs->s);
    render_robot_state *st = calloc((size_t)(n > 0 ? n : 1), sizeof *st);
    render_image im = {0};
    render_context *rc = NULL;
    int status = REPL_E_RUNTIME;
    if (!st) {
        snprintf(err, sizeof err, "out of memory");
        goto done;
    }
    frame_states(rs, st);
    render_def def = render_default_def();
    def.width = width;
    def.height = height;
    if (!render_gl_available(RENDER_GL_OSMESA, err, sizeof err))
        def.gl = RENDER_GL_EGL;
    render_frame f = {
        .t = sim_time(rs->s), .nrobots = n, .robots = st, .sensors = sim_sensors(rs->s)};
    render_png_def png = render_png_default_def();
    if ((rc = render_create(&rs->w, &def, err, sizeof err)) &&
        !render_image_alloc(&im, width, height, err, sizeof err) &&
        !render_draw(rc, v, &f, &im, err, sizeof err) &&
        !render_png_write(path, &im, &png, err, sizeof err))
        status = REPL_OK;
done:
    render_image_free(&im);
    render_destroy(rc);
    free(st);
    return status ? repl_fail(rs, status, "%s", err) : REPL_OK;
}

int repl_cmd_render(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    int rc = repl_nargs(rs, argc, 2, 4), robot = 0, width = 640, height = 480;
    render_view_kind kind;
    if (rc)
        return rc;
    if (render_view_parse(argv[1], &kind))
        return repl_usage(rs, "VIEW '%s' is none of top, chase, fixed, sensors", argv[1]);
    for (int i = 3; i < argc; i++) {
        char tail;
        if (sscanf(argv[i], "%dx%d%c", &width, &height, &tail) == 2) {
            if (width < 16 || height < 16 || width > 8192 || height > 8192)
                return repl_usage(rs, "SIZE %s is outside 16x16..8192x8192", argv[i]);
        } else if ((rc = repl_robot(rs, argv[i], &robot))) {
            return rc;
        }
    }
    if ((kind == RENDER_VIEW_CHASE || kind == RENDER_VIEW_SENSORS) && sim_robot_count(rs->s) == 0)
        return repl_usage(rs, "the %s view needs a robot, and %s has none", argv[1], rs->w.path);
    struct stat sb;
    if (stat(argv[2], &sb) == 0)
        return repl_usage(rs, "FILE %s exists: give another name", argv[2]);
    render_view v = render_default_view(&rs->w, kind);
    v.robot = robot;
    return draw(rs, &v, width, height, argv[2]);
}
