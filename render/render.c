/* render.c - render contexts, views, frames and images. */
#include <assert.h>
#include <fnmatch.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "context_priv.h"

int render_image_alloc(render_image *im, int w, int h, char *err, size_t errlen)
{
    memset(im, 0, sizeof *im);
    if (w < 1 || h < 1 || w > 65536 || h > 65536) {
        snprintf(err, errlen, "image size %dx%d: each side must be 1..65536", w, h);
        return -1;
    }
    im->px = calloc((size_t)w * (size_t)h, 4);
    if (!im->px) {
        snprintf(err, errlen, "out of memory for a %dx%d image", w, h);
        return -1;
    }
    im->width = w;
    im->height = h;
    im->stride = 4 * w;
    return 0;
}

void render_image_free(render_image *im)
{
    free(im->px);
    memset(im, 0, sizeof *im);
}

uint32_t render_image_pixel(const render_image *im, int x, int y)
{
    assert(x >= 0 && x < im->width && y >= 0 && y < im->height);
    return ((const uint32_t *)((const unsigned char *)im->px + (size_t)y * (size_t)im->stride))[x];
}

int render_gl_parse(const char *s, render_gl *out)
{
    for (int g = 0; g < RENDER_GL_BACKENDS; g++)
        if (!strcmp(s, render_gl_name((render_gl)g))) {
            *out = (render_gl)g;
            return 0;
        }
    return -1;
}

static const char *const view_names[RENDER_VIEWS] = {"top", "chase", "fixed", "sensors"};

const char *render_view_name(render_view_kind k)
{
    assert(k >= 0 && k < RENDER_VIEWS);
    return view_names[k];
}

int render_view_parse(const char *s, render_view_kind *out)
{
    for (int k = 0; k < RENDER_VIEWS; k++)
        if (!strcmp(s, view_names[k])) {
            *out = (render_view_kind)k;
            return 0;
        }
    return -1;
}

static const char *const corner_names[RENDER_CORNERS] = {"top_left", "top_right", "bottom_left",
                                                         "bottom_right"};

const char *render_corner_name(render_corner c)
{
    assert(c >= 0 && c < RENDER_CORNERS);
    return corner_names[c];
}

int render_corner_parse(const char *s, render_corner *out)
{
    for (int k = 0; k < RENDER_CORNERS; k++)
        if (!strcmp(s, corner_names[k])) {
            *out = (render_corner)k;
            return 0;
        }
    return -1;
}

int render_view_add_sensor_pattern(render_view *v, const char *pattern)
{
    size_t n = strlen(pattern);
    if (v->nsensor_patterns >= RENDER_SENSOR_PATTERNS || n == 0 || n >= WORLD_NAME_MAX)
        return -1;
    memcpy(v->sensor_patterns[v->nsensor_patterns++], pattern, n + 1);
    return 0;
}

bool render_view_shows_sensor(const render_view *v, const char *name)
{
    if (!v->sensors)
        return false;
    if (v->nsensor_patterns == 0)
        return true;
    for (int i = 0; i < v->nsensor_patterns; i++)
        if (fnmatch(v->sensor_patterns[i], name, 0) == 0)
            return true;
    return false;
}

render_def render_default_def(void)
{
    return (render_def){.width = 640, .height = 480, .gl = RENDER_GL_OSMESA, .font_size = 0.0};
}

render_view render_default_view(const world_db *w, render_view_kind kind)
{
    render_view v = {
        .kind = kind,
        .robot = 0,
        .margin = 0.5,
        .eye = {-6.0, -6.0, 6.0},
        .target = {0.0, 0.0, 0.0},
        .fov = 50.0 * M_PI / 180.0,
        .chase_back = 3.0,
        .chase_height = 2.0,
        .chase_ahead = 1.5,
        .overlay = true,
        .overlay_corner = RENDER_CORNER_TOP_LEFT,
        .sensors = true,
    };
    if (w) {
        /* From beyond the south-west corner, up at 60 % of the floor's larger side. */
        const world_floor *f = &w->floor;
        double d = fmax(f->max.x - f->min.x, f->max.y - f->min.y);
        v.eye[0] = f->min.x - 0.15 * d;
        v.eye[1] = f->min.y - 0.15 * d;
        v.eye[2] = 0.6 * d;
        v.target[0] = 0.5 * (f->min.x + f->max.x);
        v.target[1] = 0.5 * (f->min.y + f->max.y);
        v.target[2] = 0.0;
    }
    return v;
}

render_robot_state render_robot_state_at_rest(const world_db *w, int i)
{
    assert(i >= 0 && i < w->nrobots);
    render_robot_state s = {0};
    s.x = w->robots[i].x;
    s.y = w->robots[i].y;
    s.yaw = w->robots[i].yaw;
    return s;
}

render_context *render_create(const world_db *w, const render_def *def, char *err,
                              size_t errlen)
{
    if (def->width < 16 || def->width > 8192 || def->height < 16 || def->height > 8192) {
        snprintf(err, errlen, "frame size %dx%d: each side must be 16..8192 px", def->width,
                 def->height);
        return NULL;
    }
    if (def->gl < 0 || def->gl >= RENDER_GL_BACKENDS) {
        snprintf(err, errlen, "unknown GL backend %d", (int)def->gl);
        return NULL;
    }
    if (!isfinite(def->font_size) || def->font_size > 0.5 * def->height) {
        snprintf(err, errlen, "font size %g px: must be finite and at most half the height",
                 def->font_size);
        return NULL;
    }
    render_context *rc = calloc(1, sizeof *rc);
    if (!rc) {
        snprintf(err, errlen, "out of memory for the render context");
        return NULL;
    }
    rc->w = w;
    rc->def = *def;
    rc->font_size = def->font_size > 0.0 ? def->font_size : fmax(11.0, def->height / 40.0);
    rc->gl = render_glctx_create(def->gl, def->width, def->height, err, errlen);
    if (!rc->gl) {
        free(rc);
        return NULL;
    }
    if (render_scene_build(&rc->scene, &rc->gl->gl, w, err, errlen)) {
        render_destroy(rc);
        return NULL;
    }
    return rc;
}

void render_destroy(render_context *rc)
{
    if (!rc)
        return;
    char err[256];
    if (rc->gl && render_glctx_make_current(rc->gl, err, sizeof err) == 0)
        render_scene_free(&rc->scene, &rc->gl->gl);
    else
        free(rc->scene.types);
    render_glctx_destroy(rc->gl);
    free(rc);
}

static bool finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

int render_check(const render_context *rc, const render_view *v, const render_frame *f,
                 char *err, size_t errlen)
{
    if (v->kind < 0 || v->kind >= RENDER_VIEWS) {
        snprintf(err, errlen, "unknown view %d", (int)v->kind);
        return -1;
    }
    if (v->overlay_corner < 0 || v->overlay_corner >= RENDER_CORNERS ||
        v->nsensor_patterns < 0 || v->nsensor_patterns > RENDER_SENSOR_PATTERNS) {
        snprintf(err, errlen, "view: overlay corner %d or %d sensor patterns out of range",
                 (int)v->overlay_corner, v->nsensor_patterns);
        return -1;
    }
    for (int i = 0; i < v->nsensor_patterns; i++)
        if (!memchr(v->sensor_patterns[i], '\0', WORLD_NAME_MAX) || !v->sensor_patterns[i][0]) {
            snprintf(err, errlen, "view: sensor pattern %d is empty or not terminated", i);
            return -1;
        }
    if (f->nrobots != rc->w->nrobots || (f->nrobots > 0 && !f->robots)) {
        snprintf(err, errlen, "the frame has %d robot states, the world %d robots", f->nrobots,
                 rc->w->nrobots);
        return -1;
    }
    bool needs_robot = v->kind == RENDER_VIEW_CHASE || v->kind == RENDER_VIEW_SENSORS;
    if ((needs_robot || f->nrobots > 0) && (v->robot < 0 || v->robot >= f->nrobots)) {
        snprintf(err, errlen, "view robot %d: the world has %d robots", v->robot, f->nrobots);
        return -1;
    }
    if (!isfinite(f->t)) {
        snprintf(err, errlen, "frame time is not finite");
        return -1;
    }
    for (int i = 0; i < f->nrobots; i++) {
        const render_robot_state *r = &f->robots[i];
        bool ok = isfinite(r->x) && isfinite(r->y) && isfinite(r->yaw) &&
                  isfinite(r->steer_left) && isfinite(r->steer_right) && isfinite(r->speed) &&
                  isfinite(r->curvature);
        for (int k = 0; k < RENDER_WHEELS; k++)
            ok = ok && isfinite(r->wheel_angle[k]);
        if (!ok) {
            snprintf(err, errlen, "robot %s: state has a NaN or infinite value",
                     rc->w->robots[i].name);
            return -1;
        }
    }
    if (!(v->margin >= 0.0) || !isfinite(v->margin) || !finite3(v->eye) || !finite3(v->target) ||
        !(v->fov > 0.0 && v->fov < M_PI) || !isfinite(v->chase_back) ||
        !isfinite(v->chase_height) || !isfinite(v->chase_ahead)) {
        snprintf(err, errlen, "view: margin must be >= 0, the field of view in (0, pi) rad, "
                              "and every camera value finite");
        return -1;
    }
    if (v->kind == RENDER_VIEW_FIXED && v->eye[0] == v->target[0] && v->eye[1] == v->target[1] &&
        v->eye[2] == v->target[2]) {
        snprintf(err, errlen, "fixed view: the eye and the target are the same point");
        return -1;
    }
    if (v->kind == RENDER_VIEW_CHASE && v->chase_back == 0.0 && v->chase_ahead == 0.0 &&
        v->chase_height == 0.0) {
        snprintf(err, errlen, "chase view: the eye sits on the target");
        return -1;
    }
    return 0;
}

/* Drawing directly while a sequence's thread draws with the context would share its GL state. */
static int check_free(const render_context *rc, char *err, size_t errlen)
{
    if (!rc->in_sequence)
        return 0;
    snprintf(err, errlen, "the render context is drawing for a frame sequence: flush the "
                          "sequence before drawing with it directly");
    return -1;
}

static int check_image(const render_context *rc, const render_image *out, char *err,
                       size_t errlen)
{
    if (!out || !out->px || out->width != rc->def.width || out->height != rc->def.height ||
        out->stride < 4 * out->width) {
        snprintf(err, errlen, "output image must be %dx%d", rc->def.width, rc->def.height);
        return -1;
    }
    return 0;
}

int render_prepare(render_context *rc, const render_view *v, const render_frame *f,
                   render_job *job, char *err, size_t errlen)
{
    if (render_check(rc, v, f, err, errlen))
        return -1;
    if (v->kind == RENDER_VIEW_SENSORS) {
        snprintf(err, errlen, "the sensors view is not drawn with GL");
        return -1;
    }
    if (f->nrobots > job->robots_cap) {
        render_robot_state *r = realloc(job->robots, sizeof *r * (size_t)f->nrobots);
        if (!r) {
            snprintf(err, errlen, "out of memory for a frame of %d robots", f->nrobots);
            return -1;
        }
        job->robots = r;
        job->robots_cap = f->nrobots;
    }
    job->view = *v;
    job->nrobots = f->nrobots;
    for (int i = 0; i < f->nrobots; i++) {
        job->robots[i] = f->robots[i];
        job->robots[i].exception = NULL;
    }
    render_camera_of(rc, v, f, &job->cam);
    job->sensors = v->sensors && f->sensors;
    if (job->sensors) {
        render_sensor_geometry(rc, v, f, &job->cam, &job->geom);
        if (job->geom.tris.failed || job->geom.lines.failed || job->geom.marks.failed) {
            snprintf(err, errlen, "out of memory for the sensor geometry");
            return -1;
        }
    }
    job->nlines = v->overlay ? render_overlay_lines(rc, v, f, job->lines) : 0;
    return 0;
}

int render_job_draw(render_context *rc, const render_job *job, render_image *out, char *err,
                    size_t errlen)
{
    if (check_image(rc, out, err, errlen) || render_glctx_make_current(rc->gl, err, errlen))
        return -1;
    render_draw_scene(rc, job);
    if (render_glctx_read(rc->gl, out, err, errlen))
        return -1;
    if (!job->view.overlay)
        return 0;
    return render_overlay(rc, job->lines, job->nlines, job->view.overlay_corner, &job->cam,
                          job->nrobots, job->robots, out, err, errlen);
}

void render_job_free(render_job *job)
{
    free(job->robots);
    render_sensor_geom_free(&job->geom);
    memset(job, 0, sizeof *job);
}

int render_draw(render_context *rc, const render_view *v, const render_frame *f,
                render_image *out, char *err, size_t errlen)
{
    if (check_free(rc, err, errlen))
        return -1;
    return render_draw_now(rc, v, f, out, err, errlen);
}

int render_draw_now(render_context *rc, const render_view *v, const render_frame *f,
                    render_image *out, char *err, size_t errlen)
{
    if (check_image(rc, out, err, errlen) || render_check(rc, v, f, err, errlen))
        return -1;
    if (v->kind == RENDER_VIEW_SENSORS) {
        if (render_panels(rc, v, f, out, err, errlen))
            return -1;
        if (!v->overlay)
            return 0;
        render_text_line lines[RENDER_OVERLAY_LINES];
        int n = render_overlay_lines(rc, v, f, lines);
        return render_overlay(rc, lines, n, v->overlay_corner, NULL, f->nrobots, f->robots, out,
                              err, errlen);
    }
    render_job job = {0};
    int st = render_prepare(rc, v, f, &job, err, errlen) ||
             render_job_draw(rc, &job, out, err, errlen) ? -1 : 0;
    render_job_free(&job);
    return st;
}

int render_clear(render_context *rc, render_image *out, char *err, size_t errlen)
{
    if (check_free(rc, err, errlen) || check_image(rc, out, err, errlen))
        return -1;
    if (render_glctx_make_current(rc->gl, err, errlen))
        return -1;
    const render_glfn *gl = &rc->gl->gl;
    gl->Viewport(0, 0, rc->def.width, rc->def.height);
    render_gl_clear_color(gl, 0.13f, 0.14f, 0.16f, 1.0f);
    gl->ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    return render_glctx_read(rc->gl, out, err, errlen);
}

bool render_project(const render_context *rc, const render_view *v, const render_frame *f,
                    const double p[3], double *px, double *py)
{
    char err[256];
    if (v->kind == RENDER_VIEW_SENSORS || render_check(rc, v, f, err, sizeof err))
        return false;
    render_camera cam;
    render_camera_of(rc, v, f, &cam);
    return render_camera_project(&cam, rc->def.width, rc->def.height, p, px, py);
}
