/*
 * draw_sensors.c - what the sensors see, drawn into the world: laser beams
 * and hit points, sonar cones with their echoes, ideal-range rays, bumper
 * contacts, grid-line and transponder detectors.
 *
 * Everything but the thin lines is made of triangles: llvmpipe draws wide
 * lines and large points through a slow path, so hit points and thick lines
 * are built here as quads facing the camera, sized in pixels.
 */
#include <math.h>

#include "context_priv.h"

static const float up[3] = {0.0f, 0.0f, 1.0f};

typedef struct rgba {
    unsigned char c[4];
} rgba;

/* The frame's sensor geometry, and what sizes marks in pixels. */
typedef struct layers {
    render_vbuf *tris;  /* translucent fills (sonar cones), drawn first */
    render_vbuf *lines; /* one-pixel lines */
    render_vbuf *marks; /* hit points and thick lines, drawn last */
    const render_camera *cam;
    double px;          /* half side of a mark, half width of a thick line, px */
    double right[3], upv[3]; /* the camera's axes in the world */
} layers;

static void line(layers *L, const double a[3], const double e[3], rgba c)
{
    render_vbuf_push(L->lines, (float)a[0], (float)a[1], (float)a[2], up, c.c);
    render_vbuf_push(L->lines, (float)e[0], (float)e[1], (float)e[2], up, c.c);
}

static void tri(layers *L, const double a[3], const double b[3], const double e[3], rgba c)
{
    render_vbuf_push(L->tris, (float)a[0], (float)a[1], (float)a[2], up, c.c);
    render_vbuf_push(L->tris, (float)b[0], (float)b[1], (float)b[2], up, c.c);
    render_vbuf_push(L->tris, (float)e[0], (float)e[1], (float)e[2], up, c.c);
}

static void quad(render_vbuf *b, const double q[4][3], rgba c)
{
    static const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int k = 0; k < 6; k++)
        render_vbuf_push(b, (float)q[order[k]][0], (float)q[order[k]][1], (float)q[order[k]][2], up,
                         c.c);
}

/* Metres per pixel at world point p. */
static double metres_per_px(const layers *L, const double p[3])
{
    const render_camera *c = L->cam;
    if (c->ortho)
        return 1.0 / c->px_per_m;
    double depth = -(c->mv[2] * p[0] + c->mv[6] * p[1] + c->mv[10] * p[2] + c->mv[14]);
    return fmax(depth, 0.05) * 2.0 * tan(0.5 * c->fov) / c->height;
}

/* A square mark, 2 L->px pixels on a side, facing the camera. */
static void mark(layers *L, const double p[3], rgba c)
{
    double s = L->px * metres_per_px(L, p), q[4][3];
    for (int k = 0; k < 3; k++) {
        q[0][k] = p[k] - s * L->right[k] - s * L->upv[k];
        q[1][k] = p[k] + s * L->right[k] - s * L->upv[k];
        q[2][k] = p[k] + s * L->right[k] + s * L->upv[k];
        q[3][k] = p[k] - s * L->right[k] + s * L->upv[k];
    }
    quad(L->marks, q, c);
}

/* A line 2 L->px pixels wide, as a quad facing the camera. */
static void thick(layers *L, const double a[3], const double b[3], rgba c)
{
    const render_camera *cam = L->cam;
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3];
    for (int k = 0; k < 3; k++)
        v[k] = cam->ortho ? (k == 2 ? -1.0 : 0.0) : 0.5 * (a[k] + b[k]) - cam->eye[k];
    /* Across both the line and the line of sight. */
    double n[3] = {d[1] * v[2] - d[2] * v[1], d[2] * v[0] - d[0] * v[2], d[0] * v[1] - d[1] * v[0]};
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len <= 0.0)
        return;
    double sa = L->px * metres_per_px(L, a) / len, sb = L->px * metres_per_px(L, b) / len, q[4][3];
    for (int k = 0; k < 3; k++) {
        q[0][k] = a[k] - sa * n[k];
        q[1][k] = b[k] - sb * n[k];
        q[2][k] = b[k] + sb * n[k];
        q[3][k] = a[k] + sa * n[k];
    }
    quad(L->marks, q, c);
}

/* The point at range r along (yaw, pitch) from the mount. */
static void along(const double m[4], double yaw, double pitch, double r, double out[3])
{
    out[0] = m[0] + r * cos(pitch) * cos(yaw);
    out[1] = m[1] + r * cos(pitch) * sin(yaw);
    out[2] = m[2] + r * sin(pitch);
}

/* Half-angle of the sonar's main lobe: the first null of the piston, sin = 3.8317 / ka. */
static double sonar_half_angle(const world_sonar_def *d)
{
    double c = d->speed_of_sound > 0.0 ? d->speed_of_sound
                                       : 331.3 * sqrt(1.0 + d->temperature / 273.15);
    double ka = 2.0 * M_PI * d->frequency / c * d->radius;
    return ka > 3.8317 ? asin(3.8317 / ka) : 0.5 * M_PI;
}

/*
 * The outline the scan traced (a line between neighbouring beams that both
 * returned at about the same range), every fourth beam as a faint ray, and
 * a mark at every hit.
 * Filling the swept area would be easier on the eye but costs llvmpipe
 * several milliseconds: hundreds of long sliver triangles.
 */
static void draw_laser(layers *L, const world_sensor_def *d, const sensors_reading *r)
{
    const rgba ray = {{230, 40, 40, 60}}, outline = {{230, 40, 40, 170}}, hit = {{255, 30, 30, 255}};
    double prev[3] = {0.0, 0.0, 0.0}, prev_range = NAN;
    for (int k = 0; k < r->nbeams; k++) {
        double range = r->ranges[k], e[3];
        if (!isfinite(range)) {
            prev_range = NAN;
            continue;
        }
        along(r->mount, r->mount[3] + r->angles[k], d->pitch, range, e);
        /* No outline across a jump in range: that is an edge, not a surface. */
        if (isfinite(prev_range) && fabs(range - prev_range) < 0.2 + 0.1 * fmax(range, prev_range))
            line(L, prev, e, outline);
        if (k % 4 == 0)
            line(L, r->mount, e, ray);
        mark(L, e, hit);
        for (int i = 0; i < 3; i++)
            prev[i] = e[i];
        prev_range = range;
    }
}

/*
 * The main lobe out to the detected range with a thick arc there, and a
 * mark on the axis for every other echo of its own ping above the
 * threshold. A sonar that detected nothing draws nothing; weak and
 * crosstalk echoes are shown in the sensors view only.
 */
static void draw_sonar(layers *L, const world_sensor_def *d, const sensors_reading *r, int robot)
{
    const rgba fill = {{60, 140, 230, 50}}, heard = {{120, 200, 255, 255}}, first = {{255, 230, 60, 255}};
    if (!isfinite(r->range))
        return;
    double half = sonar_half_angle(&d->u.sonar);
    enum { SEG = 6 };
    double arc[SEG + 1][3];
    for (int k = 0; k <= SEG; k++)
        along(r->mount, r->mount[3] - half + 2.0 * half * k / SEG, 0.0, r->range, arc[k]);
    /* The lobe is the polygon mount, arc[0..SEG]: one wide triangle to the ends of the
       arc, the thin cap along it fanned from arc[0]. The same area as a fan of six
       slivers from the mount, but far fewer partly covered blocks for llvmpipe. */
    tri(L, r->mount, arc[0], arc[SEG], fill);
    for (int k = 1; k < SEG; k++)
        tri(L, arc[0], arc[k], arc[k + 1], fill);
    for (int k = 0; k < SEG; k++)
        thick(L, arc[k], arc[k + 1], first);
    for (int k = 0; k < r->nechoes; k++) {
        const sensors_echo *e = &r->echoes[k];
        if (e->tx_robot != robot || e->transmitter != r->sensor || e->amplitude < r->threshold ||
            e->range == r->range)
            continue;
        double p[3];
        along(r->mount, r->mount[3], 0.0, e->range, p);
        mark(L, p, heard);
    }
}

static void draw_ideal(layers *L, const world_sensor_def *d, const sensors_reading *r)
{
    /* The ideal sensor keeps its limits in the laser fields (one beam). */
    const rgba ray = {{40, 210, 90, 220}}, hit = {{40, 240, 90, 255}}, miss = {{40, 210, 90, 50}};
    double e[3];
    if (isfinite(r->range)) {
        along(r->mount, r->mount[3], d->pitch, r->range, e);
        line(L, r->mount, e, ray);
        mark(L, e, hit);
    } else {
        along(r->mount, r->mount[3], d->pitch, d->u.laser.max_range, e);
        line(L, r->mount, e, miss);
    }
}

/* True if the outward normal (nx, ny) of a shape edge faces the zone. */
static bool faces_zone(double nx, double ny, world_zone z)
{
    switch (z) {
    case WORLD_ZONE_FRONT: return nx > fabs(ny);
    case WORLD_ZONE_REAR: return -nx > fabs(ny);
    case WORLD_ZONE_LEFT: return ny > fabs(nx);
    case WORLD_ZONE_RIGHT: return -ny > fabs(nx);
    default: return false;
    }
}

/* A touching bumper: the edges of its zone, thick and red, pushed out by its margin. */
static void draw_contact(layers *L, const world_robot_type *t, const render_robot_state *st,
                         const world_sensor_def *d)
{
    const rgba red = {{255, 30, 30, 255}};
    double c = cos(st->yaw), s = sin(st->yaw), z = t->shape_top + 0.005;
    for (int k = 0; k < t->shape.n; k++) {
        const world_vec2 *a = &t->shape.v[k], *b = &t->shape.v[(k + 1) % t->shape.n];
        double ex = b->x - a->x, ey = b->y - a->y, len = hypot(ex, ey);
        if (len <= 0.0)
            continue;
        /* Outward normal of a counter-clockwise outline. */
        double nx = ey / len, ny = -ex / len, mg = d->u.collision.margin;
        if (!faces_zone(nx, ny, d->u.collision.zone))
            continue;
        double p[2][3];
        for (int j = 0; j < 2; j++) {
            const world_vec2 *v = j ? b : a;
            double lx = v->x + mg * nx, ly = v->y + mg * ny;
            p[j][0] = st->x + c * lx - s * ly;
            p[j][1] = st->y + s * lx + c * ly;
            p[j][2] = z;
        }
        thick(L, p[0], p[1], red);
    }
}

static void draw_gridline(layers *L, const world_sensor_def *d, const sensors_reading *r)
{
    const rgba lit = {{255, 220, 0, 255}}, off = {{90, 90, 90, 220}};
    double hw = 0.5 * fmax(d->u.gridline.width, 0.02), c = cos(r->mount[3]), s = sin(r->mount[3]);
    double q[4][3];
    for (int k = 0; k < 4; k++) {
        double lx = (k == 1 || k == 2) ? hw : -hw, ly = k >= 2 ? hw : -hw;
        q[k][0] = r->mount[0] + c * lx - s * ly;
        q[k][1] = r->mount[1] + s * lx + c * ly;
        q[k][2] = 0.004;
    }
    quad(L->marks, q, r->on_line ? lit : off);
}

static void draw_transponder(layers *L, const world_sensor_def *d, const sensors_reading *r,
                             const render_robot_state *st)
{
    const rgba found = {{0, 230, 230, 255}}, idle = {{0, 160, 160, 110}};
    enum { SEG = 24 };
    double rad = d->u.transponder.radius;
    for (int k = 0; k < SEG; k++) {
        double a0 = 2.0 * M_PI * k / SEG, a1 = 2.0 * M_PI * (k + 1) / SEG;
        double p0[3] = {r->mount[0] + rad * cos(a0), r->mount[1] + rad * sin(a0), 0.004};
        double p1[3] = {r->mount[0] + rad * cos(a1), r->mount[1] + rad * sin(a1), 0.004};
        line(L, p0, p1, r->found ? found : idle);
    }
    if (r->found) {
        /* rel_x, rel_y are in the robot frame. */
        double c = cos(st->yaw), s = sin(st->yaw);
        double p[3] = {st->x + c * r->rel_x - s * r->rel_y, st->y + s * r->rel_x + c * r->rel_y, 0.004};
        double m[3] = {r->mount[0], r->mount[1], 0.004};
        thick(L, m, p, found);
        mark(L, p, found);
    }
}

void render_sensor_geometry(const render_context *rc, const render_view *v,
                            const render_frame *f, const render_camera *cam,
                            render_sensor_geom *g)
{
    const world_db *w = rc->w;
    render_sensor_geom_clear(g);
    layers L = {.tris = &g->tris, .lines = &g->lines, .marks = &g->marks, .cam = cam,
                .px = fmax(1.5, 2.0 * rc->def.height / 480.0)};
    for (int k = 0; k < 3; k++) {
        L.right[k] = cam->mv[4 * k];
        L.upv[k] = cam->mv[4 * k + 1];
    }
    for (int i = 0; i < f->nrobots; i++) {
        const world_robot_type *t = &w->types[w->robots[i].type];
        /* Every sensor in force, mounted at run time or not. */
        int n = f->sensors ? sensors_count(f->sensors, i) : 0;
        for (int s = 0; s < n; s++) {
            const sensors_reading *r = sensors_get(f->sensors, i, s);
            const world_sensor_def *d = sensors_def(f->sensors, i, s);
            if (!r || !d || r->t < 0.0 || !render_view_shows_sensor(v, d->name))
                continue;
            switch (d->kind) {
            case WORLD_SENSOR_LASER: draw_laser(&L, d, r); break;
            case WORLD_SENSOR_SONAR: draw_sonar(&L, d, r, i); break;
            case WORLD_SENSOR_IDEAL: draw_ideal(&L, d, r); break;
            case WORLD_SENSOR_COLLISION:
                if (r->contact)
                    draw_contact(&L, t, &f->robots[i], d);
                break;
            case WORLD_SENSOR_GRIDLINE: draw_gridline(&L, d, r); break;
            case WORLD_SENSOR_TRANSPONDER: draw_transponder(&L, d, r, &f->robots[i]); break;
            default: break;
            }
        }
    }
}

void render_sensor_draw(const render_glfn *gl, const render_sensor_geom *g, bool ortho)
{
    /* From above the readings go on top of everything; in 3D obstacles may hide them. */
    if (ortho)
        gl->Disable(GL_DEPTH_TEST);
    else
        gl->Enable(GL_DEPTH_TEST);
    gl->DepthMask(GL_FALSE);
    gl->Disable(GL_LIGHTING);
    gl->Enable(GL_BLEND);
    render_vbuf_draw(gl, &g->tris, GL_TRIANGLES);
    render_vbuf_draw(gl, &g->lines, GL_LINES);
    render_vbuf_draw(gl, &g->marks, GL_TRIANGLES);
    gl->Disable(GL_BLEND);
    gl->DepthMask(GL_TRUE);
}

void render_sensor_geom_clear(render_sensor_geom *g)
{
    g->tris.n = g->lines.n = g->marks.n = 0;
    g->tris.failed = g->lines.failed = g->marks.failed = false;
}

void render_sensor_geom_free(render_sensor_geom *g)
{
    render_vbuf_free(&g->tris);
    render_vbuf_free(&g->lines);
    render_vbuf_free(&g->marks);
}
