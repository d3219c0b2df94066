/*
 * contact.c - collision zones (bumpers and whiskers), decided geometrically.
 *
 * The robot outline is split into four zones by the diagonals of its
 * bounding box: front (+x), rear (-x), left (+y) and right (-y). A zone
 * touches an obstacle or another robot when that shape comes within the
 * zone's margin (plus SENSORS_CONTACT_TOL) of the zone's part of the outline,
 * or overlaps the robot there, with the heights overlapping as well. The
 * plant's bumpers, given by sensors_set_contact(), are or'ed in.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sensors_priv.h"

/*
 * m: a zone stops this far short of the diagonals, so that a wall flush with
 * one face does not close the neighbouring zones through the shared corner.
 */
#define ZONE_INSET 1e-3

/* The two linear forms whose signs select a zone: A = x hy - y hx, B = x hy + y hx. */
static void zone_forms(world_zone z, double sa[2])
{
    static const double sign[WORLD_ZONES][2] = {
        [WORLD_ZONE_FRONT] = {1, 1}, [WORLD_ZONE_REAR] = {-1, -1},
        [WORLD_ZONE_LEFT] = {-1, 1}, [WORLD_ZONE_RIGHT] = {1, -1}};
    sa[0] = sign[z][0];
    sa[1] = sign[z][1];
}

/* Zone geometry of a robot type: the centre and half extents of its box. */
typedef struct zone_frame {
    double cx, cy, hx, hy;
} zone_frame;

static zone_frame frame_of(const world_robot_type *t)
{
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (int i = 0; i < t->shape.n; i++) {
        x0 = fmin(x0, t->shape.v[i].x);
        x1 = fmax(x1, t->shape.v[i].x);
        y0 = fmin(y0, t->shape.v[i].y);
        y1 = fmax(y1, t->shape.v[i].y);
    }
    return (zone_frame){0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (x1 - x0), 0.5 * (y1 - y0)};
}

/* Value of zone form k (signed) at point (x, y): >= 0 inside the zone's half plane. */
static double form(const zone_frame *f, const double sa[2], int k, double x, double y)
{
    double dx = x - f->cx, dy = y - f->cy;
    return sa[k] * (k == 0 ? dx * f->hy - dy * f->hx : dx * f->hy + dy * f->hx);
}

static bool in_zone(const zone_frame *f, world_zone z, double x, double y)
{
    double sa[2];
    zone_forms(z, sa);
    return form(f, sa, 0, x, y) >= 0.0 && form(f, sa, 1, x, y) >= 0.0;
}

int sensors_contact_init(sensors_sim *ss, sensors_state *st, char *err, size_t errlen)
{
    const world_collision_def *c = &st->def->u.collision;
    const world_robot_type *t = st->type;
    if ((int)c->zone < 0 || c->zone >= WORLD_ZONES || !isfinite(c->margin) ||
        !(c->margin >= 0.0) || t->shape.n < 3) {
        snprintf(err, errlen, "robot '%s' sensor '%s': %s", ss->w->robots[st->robot].name,
                 st->def->name,
                 t->shape.n < 3 ? "a collision zone needs the robot's shape"
                                : "its zone must be front, rear, left or right, "
                                  "with a margin of 0 m or more");
        return -1;
    }
    zone_frame f = frame_of(t);
    double sa[2];
    zone_forms(c->zone, sa);
    st->seg = malloc(sizeof *st->seg * (size_t)t->shape.n);
    if (!st->seg) {
        snprintf(err, errlen, "out of memory for collision zone '%s'", st->def->name);
        return -1;
    }
    /* Clip each outline edge to the zone's two half planes, set back by ZONE_INSET. */
    double inset = ZONE_INSET * hypot(f.hx, f.hy);
    for (int i = 0; i < t->shape.n; i++) {
        world_vec2 a = t->shape.v[i], b = t->shape.v[(i + 1) % t->shape.n];
        double t0 = 0.0, t1 = 1.0;
        for (int k = 0; k < 2 && t0 <= t1; k++) {
            double fa = form(&f, sa, k, a.x, a.y) - inset;
            double fb = form(&f, sa, k, b.x, b.y) - inset;
            if (fa < 0.0 && fb < 0.0)
                t1 = -1.0;
            else if (fa < 0.0)
                t0 = fmax(t0, fa / (fa - fb));
            else if (fb < 0.0)
                t1 = fmin(t1, fa / (fa - fb));
        }
        if (t0 < t1) {
            double *s = st->seg[st->nseg++];
            s[0] = a.x + t0 * (b.x - a.x);
            s[1] = a.y + t0 * (b.y - a.y);
            s[2] = a.x + t1 * (b.x - a.x);
            s[3] = a.y + t1 * (b.y - a.y);
        }
    }
    return 0;
}

/* Distance from point p to segment ab. */
static double point_segment(double px, double py, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
    double u = l2 > 0.0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0.0;
    u = u < 0.0 ? 0.0 : u > 1.0 ? 1.0 : u;
    return hypot(px - (ax + u * dx), py - (ay + u * dy));
}

static double cross(double ax, double ay, double bx, double by, double cx, double cy)
{
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/* Distance between segments s = (ax, ay, bx, by) and pq; 0 when they cross. */
static double segment_segment(const double s[4], double px, double py, double qx, double qy)
{
    double d1 = cross(s[0], s[1], s[2], s[3], px, py), d2 = cross(s[0], s[1], s[2], s[3], qx, qy);
    double d3 = cross(px, py, qx, qy, s[0], s[1]), d4 = cross(px, py, qx, qy, s[2], s[3]);
    if (((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) &&
        ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)))
        return 0.0;
    double d = point_segment(px, py, s[0], s[1], s[2], s[3]);
    d = fmin(d, point_segment(qx, qy, s[0], s[1], s[2], s[3]));
    d = fmin(d, point_segment(s[0], s[1], px, py, qx, qy));
    return fmin(d, point_segment(s[2], s[3], px, py, qx, qy));
}

/*
 * How far the polygon q[0..n) (robot frame) is from the zone: 0 if it
 * overlaps the robot inside the zone, else the distance to the zone's edges.
 */
static double zone_distance(const sensors_state *st, const zone_frame *f, const world_vec2 *q,
                            int n)
{
    const world_polygon *shape = &st->type->shape;
    double d = INFINITY;
    for (int s = 0; s < st->nseg; s++) {
        const double *g = st->seg[s];
        for (int i = 0; i < n; i++) {
            const world_vec2 a = q[i], b = q[(i + 1) % n];
            d = fmin(d, segment_segment(g, a.x, a.y, b.x, b.y));
        }
        /* The zone's edge buried inside the other shape. */
        if (world_polygon_contains(q, n, 0.5 * (g[0] + g[2]), 0.5 * (g[1] + g[3])))
            return 0.0;
    }
    /* The other shape (a post) wholly inside the robot, in this zone. */
    for (int i = 0; i < n; i++)
        if (world_polygon_contains(shape->v, shape->n, q[i].x, q[i].y) &&
            in_zone(f, st->def->u.collision.zone, q[i].x, q[i].y))
            return 0.0;
    return d;
}

/* Polygon v[0..n) from the world into the frame of pose p; out has room for n. */
static void to_frame(const double *p, const world_vec2 *v, int n, world_vec2 *out)
{
    double c = cos(p[2]), s = sin(p[2]);
    for (int i = 0; i < n; i++) {
        double x = v[i].x - p[0], y = v[i].y - p[1];
        out[i] = (world_vec2){c * x + s * y, -s * x + c * y};
    }
}

/*
 * True if the box b (xmin, ymin, xmax, ymax) lies surely farther than r
 * from (x, y) along x or y: then so does everything inside it. The margin
 * keeps the answer on the safe side of the rounding of the exact tests it
 * spares; a NaN is never beyond.
 */
static bool box_beyond(const double b[4], double x, double y, double r)
{
    double lim = r * (1.0 + 1e-9) + 1e-9;
    return x < b[0] - lim || x > b[2] + lim || y < b[1] - lim || y > b[3] + lim;
}

void sensors_contact_sample(sensors_sim *ss, sensors_state *st)
{
    const world_db *w = ss->w;
    const world_robot_type *t = st->type;
    const double *pose = sensors_scene_pose(ss->scene, st->robot);
    double reach = st->def->u.collision.margin + SENSORS_CONTACT_TOL;
    zone_frame f = frame_of(t);
    /* Beyond this distance from the box centre nothing can touch the zone. */
    double radius = hypot(f.hx, f.hy) + reach;
    double c = cos(pose[2]), s = sin(pose[2]);
    double wcx = pose[0] + c * f.cx - s * f.cy, wcy = pose[1] + s * f.cx + c * f.cy;

    world_vec2 *q = ss->poly;
    double best = INFINITY;
    int best_obstacle = -1, best_robot = -1;
    for (int i = 0; i < w->nobstacles; i++) {
        const world_obstacle *o = &w->obstacles[i];
        if (!(o->z_bottom < t->shape_top && o->z_top > t->shape_bottom))
            continue;
        /* Most obstacles are far: their bounding box says so before any edge is tried. */
        if (box_beyond(ss->obstacle_box[i], wcx, wcy, radius))
            continue;
        bool near = false;
        for (int k = 0; k < o->shape.n && !near; k++)
            near = hypot(o->shape.v[k].x - wcx, o->shape.v[k].y - wcy) <= radius;
        /* Far vertices can still hide a near edge: test the edges too. */
        for (int k = 0; k < o->shape.n && !near; k++) {
            const world_vec2 a = o->shape.v[k], b = o->shape.v[(k + 1) % o->shape.n];
            near = point_segment(wcx, wcy, a.x, a.y, b.x, b.y) <= radius ||
                   world_polygon_contains(o->shape.v, o->shape.n, wcx, wcy);
        }
        if (!near)
            continue;
        to_frame(pose, o->shape.v, o->shape.n, q);
        double d = zone_distance(st, &f, q, o->shape.n);
        if (d < best) {
            best = d;
            best_obstacle = i;
        }
    }
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *ot = &w->types[w->robots[r].type];
        if (r == st->robot || ot->shape.n < 3 ||
            !(ot->shape_bottom < t->shape_top && ot->shape_top > t->shape_bottom))
            continue;
        /* The other robot's outline: its frame, then the world, then ours. */
        const double *op = sensors_scene_pose(ss->scene, r);
        double oc = cos(op[2]), os = sin(op[2]);
        for (int k = 0; k < ot->shape.n; k++) {
            world_vec2 v = ot->shape.v[k];
            q[k] = (world_vec2){op[0] + oc * v.x - os * v.y, op[1] + os * v.x + oc * v.y};
        }
        to_frame(pose, q, ot->shape.n, q);
        double d = zone_distance(st, &f, q, ot->shape.n);
        if (d < best) {
            best = d;
            best_obstacle = -1;
            best_robot = r;
        }
    }
    bool touch = best <= reach;
    st->r.contact_obstacle = touch ? best_obstacle : -1;
    st->r.contact_robot = touch ? best_robot : -1;
    st->r.contact = touch || ss->plant_contact[st->robot][st->def->u.collision.zone];
}
