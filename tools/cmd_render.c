/*
 * cmd_render.c - `marie render WORLD ... --out FILE.png`: places robots by
 * hand, samples their sensors once and renders one view to a PNG file.
 */
#include <errno.h>
#include <fnmatch.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "render.h"
#include "sensors.h"
#include "world.h"
#include "cmd_priv.h"

static void render_usage(FILE *f)
{
    fprintf(f,
        "usage: marie render WORLD [--place NAME=x,y,yaw_deg]... [--view top|chase|fixed|sensors]\n"
        "                    [--robot NAME] [--size WxH] [--gl osmesa|egl] [--eye x,y,z]\n"
        "                    [--target x,y,z] [--fov DEG] [--time T] [--seed N]\n"
        "                    [--overlay CORNER|off] [--sensors LIST|none] [--force] --out FILE.png\n\n"
        "Renders one frame of the world WORLD to a PNG file: the robots at their world\n"
        "poses (or where --place puts them), with what their sensors see, sampled once.\n\n"
        "  --place NAME=x,y,yaw_deg  put robot NAME at x, y (m), heading yaw (degrees)\n"
        "  --view V        top (plan of the floor, default), chase (behind --robot),\n"
        "                  fixed (from --eye towards --target), sensors (a panel per\n"
        "                  sensor of --robot)\n"
        "  --robot NAME    robot followed, shown and named in the overlay (default: the first)\n"
        "  --size WxH      image size in pixels (default 640x480)\n"
        "  --gl B          osmesa or egl (default: osmesa, or egl where OSMesa is missing)\n"
        "  --eye x,y,z     fixed view: camera position, m (default: beyond the south-west\n"
        "                  corner of the floor, raised)\n"
        "  --target x,y,z  fixed view: point at the image centre, m (default: floor centre)\n"
        "  --fov DEG       vertical field of view of chase and fixed views (default 50)\n"
        "  --time T        simulation time in s, shown and given to the sensors (default 0)\n"
        "  --seed N        seed of the sensor noise streams (default 1)\n"
        "  --overlay C     where the text goes: top_left (default), top_right,\n"
        "                  bottom_left, bottom_right, or off (--no-overlay)\n"
        "  --sensors LIST  draw only the readings of the sensors named, a comma-separated\n"
        "                  list of names or shell patterns (laser,sonar*), each matching a\n"
        "                  sensor of some robot; none draws no reading (--no-sensors)\n"
        "  --force         overwrite FILE.png if it exists\n"
        "  --out FILE.png  the image to write\n\n"
        "Exit status: 0 written, 2 bad input or usage (a robot placed off the floor,\n"
        "inside an obstacle or on another robot among them), 3 rendering or writing failed.\n");
}

/* Parses "a,b,c" of three finite numbers. */
static int parse3(const char *s, double v[3])
{
    char *e;
    for (int i = 0; i < 3; i++) {
        errno = 0;
        v[i] = strtod(s, &e);
        if (e == s || errno == ERANGE || !isfinite(v[i]) || *e != (i < 2 ? ',' : '\0'))
            return -1;
        s = e + 1;
    }
    return 0;
}

static int parse_number(const char *s, double *v)
{
    char *e;
    errno = 0;
    *v = strtod(s, &e);
    return e == s || *e || errno == ERANGE || !isfinite(*v) ? -1 : 0;
}

static int parse_size(const char *s, int *w, int *h)
{
    char *e;
    long a = strtol(s, &e, 10);
    if (e == s || *e != 'x')
        return -1;
    const char *t = e + 1;
    long b = strtol(t, &e, 10);
    if (e == t || *e || a < 16 || a > 8192 || b < 16 || b > 8192)
        return -1;
    *w = (int)a;
    *h = (int)b;
    return 0;
}

typedef struct render_args {
    const char *world, *out, *robot;
    const char **place;
    int nplace;
    render_view_kind view;
    int width, height;
    bool gl_given;
    render_gl gl;
    bool eye_given, target_given;
    double eye[3], target[3], fov_deg, t;
    unsigned long long seed;
    bool overlay, sensors, force;
    render_corner corner;
    const char *sensor_list; /* --sensors, or NULL */
} render_args;

/*
 * The --sensors list into the view: each name or pattern must match a
 * sensor of some robot's type (a name that matches none is a typo). 0, or
 * -1 with a message.
 */
static int sensor_patterns(const world_db *w, const char *list, render_view *v)
{
    char buf[1024];
    if (snprintf(buf, sizeof buf, "%s", list) >= (int)sizeof buf) {
        fprintf(stderr, "marie render: --sensors: the list is longer than %zu characters\n",
                sizeof buf - 1);
        return -1;
    }
    char *save = NULL;
    for (char *p = strtok_r(buf, ",", &save); p; p = strtok_r(NULL, ",", &save)) {
        if (render_view_add_sensor_pattern(v, p)) {
            fprintf(stderr, "marie render: --sensors %s: at most %d names of %d characters\n",
                    list, RENDER_SENSOR_PATTERNS, WORLD_NAME_MAX - 1);
            return -1;
        }
        bool found = false;
        for (int t = 0; t < w->ntypes && !found; t++)
            for (int s = 0; s < w->types[t].nsensors && !found; s++)
                found = fnmatch(p, w->types[t].sensors[s].name, 0) == 0;
        if (!found) {
            fprintf(stderr, "marie render: --sensors: '%s' matches no sensor of any robot\n", p);
            return -1;
        }
    }
    if (v->nsensor_patterns == 0) {
        fprintf(stderr, "marie render: --sensors '%s': no name (none draws no reading)\n", list);
        return -1;
    }
    return 0;
}

/* 0 to go on, else the exit status (help printed: 0 is returned as -1). */
static int parse_args(int argc, char **argv, render_args *a)
{
    a->view = RENDER_VIEW_TOP;
    a->width = 640;
    a->height = 480;
    a->fov_deg = 50.0;
    a->seed = 1;
    a->overlay = a->sensors = true;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        bool takes = !strcmp(o, "--place") || !strcmp(o, "--view") || !strcmp(o, "--robot") ||
                     !strcmp(o, "--size") || !strcmp(o, "--gl") || !strcmp(o, "--eye") ||
                     !strcmp(o, "--target") || !strcmp(o, "--fov") || !strcmp(o, "--time") ||
                     !strcmp(o, "--seed") || !strcmp(o, "--out") || !strcmp(o, "--overlay") ||
                     !strcmp(o, "--sensors");
        if (takes && !val) {
            fprintf(stderr, "marie render: %s needs a value\n", o);
            return 2;
        }
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            render_usage(stdout);
            return -1;
        } else if (!strcmp(o, "--place")) {
            a->place[a->nplace++] = val;
        } else if (!strcmp(o, "--view")) {
            if (render_view_parse(val, &a->view)) {
                fprintf(stderr, "marie render: --view %s: use top, chase, fixed or sensors\n", val);
                return 2;
            }
        } else if (!strcmp(o, "--robot")) {
            a->robot = val;
        } else if (!strcmp(o, "--size")) {
            if (parse_size(val, &a->width, &a->height)) {
                fprintf(stderr, "marie render: --size %s: use WxH, each 16..8192 (e.g. 640x480)\n", val);
                return 2;
            }
        } else if (!strcmp(o, "--gl")) {
            if (render_gl_parse(val, &a->gl)) {
                fprintf(stderr, "marie render: --gl %s: use osmesa or egl\n", val);
                return 2;
            }
            a->gl_given = true;
        } else if (!strcmp(o, "--eye") || !strcmp(o, "--target")) {
            bool eye = !strcmp(o, "--eye");
            if (parse3(val, eye ? a->eye : a->target)) {
                fprintf(stderr, "marie render: %s %s: use x,y,z in metres\n", o, val);
                return 2;
            }
            *(eye ? &a->eye_given : &a->target_given) = true;
        } else if (!strcmp(o, "--fov")) {
            if (parse_number(val, &a->fov_deg) || a->fov_deg <= 0.0 || a->fov_deg >= 180.0) {
                fprintf(stderr, "marie render: --fov %s: degrees in (0, 180)\n", val);
                return 2;
            }
        } else if (!strcmp(o, "--time")) {
            if (parse_number(val, &a->t) || a->t < 0.0) {
                fprintf(stderr, "marie render: --time %s: seconds, >= 0\n", val);
                return 2;
            }
        } else if (!strcmp(o, "--seed")) {
            char *e;
            errno = 0;
            a->seed = strtoull(val, &e, 10);
            if (e == val || *e || errno || val[0] == '-') {
                fprintf(stderr, "marie render: --seed %s: a non-negative integer\n", val);
                return 2;
            }
        } else if (!strcmp(o, "--out")) {
            a->out = val;
        } else if (!strcmp(o, "--no-overlay")) {
            a->overlay = false;
        } else if (!strcmp(o, "--overlay")) {
            a->overlay = strcmp(val, "off") != 0;
            if (a->overlay && render_corner_parse(val, &a->corner)) {
                fprintf(stderr, "marie render: --overlay %s: use top_left, top_right, "
                                "bottom_left, bottom_right or off\n", val);
                return 2;
            }
        } else if (!strcmp(o, "--no-sensors")) {
            a->sensors = false;
        } else if (!strcmp(o, "--sensors")) {
            a->sensors = strcmp(val, "none") != 0;
            a->sensor_list = a->sensors ? val : NULL;
        } else if (!strcmp(o, "--force")) {
            a->force = true;
        } else if (o[0] == '-' && o[1]) {
            fprintf(stderr, "marie render: unknown option '%s'\n", o);
            render_usage(stderr);
            return 2;
        } else if (a->world) {
            fprintf(stderr, "marie render: one world file only ('%s' and '%s')\n", a->world, o);
            return 2;
        } else {
            a->world = o;
        }
        if (takes)
            i++;
    }
    if (!a->world || !a->out) {
        fprintf(stderr, "marie render: %s\n", !a->world ? "no WORLD given" : "no --out FILE.png given");
        render_usage(stderr);
        return 2;
    }
    return 0;
}

/* Renders and writes; returns the exit status. */
static int render_world(const world_db *w, const render_args *a, int robot)
{
    char err[1024];
    int status = 3;
    sensors_scene *scene = NULL;
    sensors_sim *ss = NULL;
    render_context *rc = NULL;
    render_robot_state *st = calloc((size_t)(w->nrobots > 0 ? w->nrobots : 1), sizeof *st);
    render_image im = {0};
    if (!st) {
        fprintf(stderr, "marie render: out of memory\n");
        return 3;
    }
    for (int i = 0; i < w->nrobots; i++)
        st[i] = render_robot_state_at_rest(w, i);
    if (a->sensors || a->view == RENDER_VIEW_SENSORS) {
        if (!(scene = sensors_scene_create(w, err, sizeof err)) ||
            !(ss = sensors_sim_create(w, scene, a->seed, err, sizeof err))) {
            fprintf(stderr, "marie render: sensors: %s\n", err);
            goto done;
        }
        sensors_sample_all(ss, a->t);
    }
    render_def def = render_default_def();
    def.width = a->width;
    def.height = a->height;
    def.gl = a->gl;
    if (!a->gl_given && !render_gl_available(RENDER_GL_OSMESA, err, sizeof err))
        def.gl = RENDER_GL_EGL;
    if (!(rc = render_create(w, &def, err, sizeof err))) {
        fprintf(stderr, "marie render: %s\n", err);
        goto done;
    }
    render_view v = render_default_view(w, a->view);
    v.robot = robot;
    v.overlay = a->overlay;
    v.overlay_corner = a->corner;
    v.sensors = a->sensors;
    if (a->sensor_list && sensor_patterns(w, a->sensor_list, &v)) {
        status = 2;
        goto done;
    }
    v.fov = a->fov_deg * (M_PI / 180.0);
    if (a->eye_given)
        memcpy(v.eye, a->eye, sizeof v.eye);
    if (a->target_given)
        memcpy(v.target, a->target, sizeof v.target);
    render_frame f = {.t = a->t, .nrobots = w->nrobots, .robots = st, .sensors = ss};
    if (render_image_alloc(&im, a->width, a->height, err, sizeof err) ||
        render_draw(rc, &v, &f, &im, err, sizeof err)) {
        fprintf(stderr, "marie render: %s\n", err);
        goto done;
    }
    render_png_def png = render_png_default_def();
    if (render_png_write(a->out, &im, &png, err, sizeof err)) {
        fprintf(stderr, "marie render: %s\n", err);
        goto done;
    }
    status = 0;
done:
    render_image_free(&im);
    render_destroy(rc);
    sensors_sim_destroy(ss);
    sensors_scene_destroy(scene);
    free(st);
    return status;
}

int cmd_render(int argc, char **argv)
{
    render_args a = {0};
    a.place = calloc((size_t)argc, sizeof *a.place);
    if (!a.place) {
        fprintf(stderr, "marie render: out of memory\n");
        return 3;
    }
    int rc = parse_args(argc, argv, &a);
    if (rc) {
        free(a.place);
        return rc < 0 ? 0 : rc;
    }
    struct stat sb;
    if (!a.force && stat(a.out, &sb) == 0) {
        fprintf(stderr, "marie render: %s exists; use --force to overwrite it\n", a.out);
        free(a.place);
        return 2;
    }
    char err[2048];
    world_db w;
    if (world_load(a.world, &w, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        free(a.place);
        return 2;
    }
    int status = 0, robot = 0;
    for (int i = 0; i < a.nplace && !status; i++)
        status = cmd_place("render", &w, a.place[i]);
    if (!status)
        status = cmd_check_placement("render", &w);
    if (status)
        goto done;
    status = 2;
    if (a.robot && (robot = world_find_robot(&w, a.robot)) < 0) {
        fprintf(stderr, "marie render: --robot %s: no such robot in %s\n", a.robot, w.path);
        goto done;
    }
    if (a.view == RENDER_VIEW_FIXED && a.eye_given && a.target_given && a.eye[0] == a.target[0] &&
        a.eye[1] == a.target[1] && a.eye[2] == a.target[2]) {
        fprintf(stderr, "marie render: --eye and --target are the same point\n");
        goto done;
    }
    if ((a.view == RENDER_VIEW_CHASE || a.view == RENDER_VIEW_SENSORS) && w.nrobots == 0) {
        fprintf(stderr, "marie render: the %s view needs a robot, and %s has none\n",
                render_view_name(a.view), w.path);
        goto done;
    }
    status = render_world(&w, &a, robot);
done:
    world_free(&w);
    free(a.place);
    return status;
}
