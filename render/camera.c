/* camera.c - view matrices of the plan, chase and fixed views, and projection. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "context_priv.h"

void render_mat_mul(double out[16], const double a[16], const double b[16])
{
    double r[16];
    for (int c = 0; c < 4; c++)
        for (int i = 0; i < 4; i++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += a[k * 4 + i] * b[c * 4 + k];
            r[c * 4 + i] = s;
        }
    memcpy(out, r, sizeof r);
}

void render_mat_pose(double m[16], double x, double y, double z, double yaw)
{
    double c = cos(yaw), s = sin(yaw);
    double t[16] = {c, s, 0, 0, -s, c, 0, 0, 0, 0, 1, 0, x, y, z, 1};
    memcpy(m, t, sizeof t);
}

static void ortho(double m[16], double l, double r, double b, double t, double n, double f)
{
    double o[16] = {2.0 / (r - l), 0, 0, 0,
                    0, 2.0 / (t - b), 0, 0,
                    0, 0, -2.0 / (f - n), 0,
                    -(r + l) / (r - l), -(t + b) / (t - b), -(f + n) / (f - n), 1};
    memcpy(m, o, sizeof o);
}

static void perspective(double m[16], double fovy, double aspect, double n, double f)
{
    double c = 1.0 / tan(0.5 * fovy);
    double p[16] = {c / aspect, 0, 0, 0,
                    0, c, 0, 0,
                    0, 0, (f + n) / (n - f), -1,
                    0, 0, 2.0 * f * n / (n - f), 0};
    memcpy(m, p, sizeof p);
}

static void look_at(double m[16], const double eye[3], const double at[3])
{
    double f[3] = {at[0] - eye[0], at[1] - eye[1], at[2] - eye[2]};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int i = 0; i < 3; i++)
        f[i] /= fl;
    /* Up is z, unless we look straight down or up: then north is up in the image. */
    double upv[3] = {0, 0, 1};
    if (fabs(f[2]) > 0.999) {
        upv[1] = 1;
        upv[2] = 0;
    }
    double s[3] = {f[1] * upv[2] - f[2] * upv[1], f[2] * upv[0] - f[0] * upv[2],
                   f[0] * upv[1] - f[1] * upv[0]};
    double sl = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int i = 0; i < 3; i++)
        s[i] /= sl;
    double u[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
    double v[16] = {s[0], u[0], -f[0], 0,
                    s[1], u[1], -f[1], 0,
                    s[2], u[2], -f[2], 0,
                    -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]),
                    -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]),
                    f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2], 1};
    memcpy(m, v, sizeof v);
}

/* The chase eye stops this far (m) in front of an obstacle it would be behind. */
#define CHASE_CLEARANCE 0.15
/* Most crossings of one obstacle's outline kept for the sight line. */
#define CHASE_CROSSINGS 64

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Whether (x, y) lies inside a polygon (even-odd rule). */
static bool inside(const world_polygon *g, double x, double y)
{
    bool in = false;
    for (int i = 0, j = g->n - 1; i < g->n; j = i++) {
        world_vec2 a = g->v[i], b = g->v[j];
        if ((a.y > y) != (b.y > y) && x < a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y))
            in = !in;
    }
    return in;
}

/*
 * Where the sight line from p (u = 0) to the eye (u = 1) first runs into an
 * obstacle, 1 if nowhere. An obstacle is its outline between two heights;
 * the line is inside the outline from a crossing of its edges to the next
 * (from u = 0 when p is under or over it, to u = 1 when the eye is), and
 * inside the prism where its height is in range too.
 */
static double sight_blocked(const world_db *w, const double p[3], const double eye[3])
{
    double dx = eye[0] - p[0], dy = eye[1] - p[1], dz = eye[2] - p[2];
    double first = 1.0;
    for (int i = 0; i < w->nobstacles; i++) {
        const world_obstacle *o = &w->obstacles[i];
        double u[CHASE_CROSSINGS];
        int n = 0;
        if (inside(&o->shape, p[0], p[1]))
            u[n++] = 0.0;
        for (int k = 0; k < o->shape.n && n < CHASE_CROSSINGS - 1; k++) {
            world_vec2 a = o->shape.v[k], b = o->shape.v[(k + 1) % o->shape.n];
            double ex = b.x - a.x, ey = b.y - a.y;
            double den = dx * ey - dy * ex;
            if (den == 0.0)
                continue;
            double ax = a.x - p[0], ay = a.y - p[1];
            double t = (ax * ey - ay * ex) / den; /* along the sight line */
            double s = (ax * dy - ay * dx) / den; /* along the edge, its start in */
            if (t > 0.0 && t <= 1.0 && s >= 0.0 && s < 1.0)
                u[n++] = t;
        }
        if (n == 0)
            continue;
        qsort(u, (size_t)n, sizeof *u, cmp_double);
        if (n % 2)
            u[n++] = 1.0;
        /* Heights: z = p[2] + u dz within [z_bottom, z_top]. */
        double lo = 0.0, hi = 1.0;
        if (dz != 0.0) {
            double u0 = (o->z_bottom - p[2]) / dz, u1 = (o->z_top - p[2]) / dz;
            lo = fmax(lo, fmin(u0, u1));
            hi = fmin(hi, fmax(u0, u1));
        } else if (p[2] < o->z_bottom || p[2] > o->z_top) {
            continue;
        }
        for (int k = 0; k + 1 < n; k += 2) {
            double in = fmax(u[k], lo), out = fmin(u[k + 1], hi);
            if (in <= out && in < first)
                first = in;
        }
    }
    return first;
}

/*
 * The chase eye, pulled in along its sight line to the top of the robot it
 * follows when an obstacle stands between them: a tight room shows the
 * robot from closer, not the back of a wall.
 */
static void chase_eye(const render_context *rc, const render_robot_state *r, int robot,
                      double eye[3])
{
    const world_db *w = rc->w;
    double top = w->types[w->robots[robot].type].shape_top;
    double p[3] = {r->x, r->y, top};
    double u = sight_blocked(w, p, eye);
    if (u >= 1.0)
        return;
    double len = sqrt((eye[0] - p[0]) * (eye[0] - p[0]) + (eye[1] - p[1]) * (eye[1] - p[1]) +
                      (eye[2] - p[2]) * (eye[2] - p[2]));
    u = fmax(u - CHASE_CLEARANCE / len, 0.0);
    for (int k = 0; k < 3; k++)
        eye[k] = p[k] + u * (eye[k] - p[k]);
}

void render_camera_of(const render_context *rc, const render_view *v, const render_frame *f,
                      render_camera *cam)
{
    const world_floor *fl = &rc->w->floor;
    double W = rc->def.width, H = rc->def.height;
    double dx = fl->max.x - fl->min.x, dy = fl->max.y - fl->min.y;
    double cx = 0.5 * (fl->min.x + fl->max.x), cy = 0.5 * (fl->min.y + fl->max.y);
    double extent = fmax(dx, dy);
    memset(cam, 0, sizeof *cam);
    cam->height = rc->def.height;
    cam->fov = v->fov;
    if (v->kind == RENDER_VIEW_TOP) {
        /* The floor and its margin fill the image, scale equal in x and y. */
        cam->ortho = true;
        cam->px_per_m = fmin(W / (dx + 2.0 * v->margin), H / (dy + 2.0 * v->margin));
        double hw = 0.5 * W / cam->px_per_m, hh = 0.5 * H / cam->px_per_m;
        ortho(cam->proj, cx - hw, cx + hw, cy - hh, cy + hh, -(rc->scene.ztop + 10.0), 10.0);
        double id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        memcpy(cam->mv, id, sizeof id);
        return;
    }
    double eye[3], at[3];
    if (v->kind == RENDER_VIEW_CHASE) {
        const render_robot_state *r = &f->robots[v->robot];
        double c = cos(r->yaw), s = sin(r->yaw);
        eye[0] = r->x - v->chase_back * c;
        eye[1] = r->y - v->chase_back * s;
        eye[2] = v->chase_height;
        chase_eye(rc, r, v->robot, eye);
        at[0] = r->x + v->chase_ahead * c;
        at[1] = r->y + v->chase_ahead * s;
        at[2] = 0.0;
    } else {
        memcpy(eye, v->eye, sizeof eye);
        memcpy(at, v->target, sizeof at);
    }
    memcpy(cam->eye, eye, sizeof eye);
    /* Depth range from 5 cm to beyond the far corner of the floor. */
    double far = 2.0 * (extent + fabs(eye[0] - cx) + fabs(eye[1] - cy) + fabs(eye[2])) + 10.0;
    perspective(cam->proj, v->fov, W / H, 0.05, far);
    look_at(cam->mv, eye, at);
}

bool render_camera_project(const render_camera *cam, int w, int h, const double p[3],
                           double *px, double *py)
{
    double m[16];
    render_mat_mul(m, cam->proj, cam->mv);
    double c[4];
    for (int i = 0; i < 4; i++)
        c[i] = m[i] * p[0] + m[4 + i] * p[1] + m[8 + i] * p[2] + m[12 + i];
    if (c[3] <= 0.0)
        return false;
    *px = 0.5 * (c[0] / c[3] + 1.0) * w;
    *py = (1.0 - 0.5 * (c[1] / c[3] + 1.0)) * h;
    return true;
}
