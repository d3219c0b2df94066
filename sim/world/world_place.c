/*
 * world_place.c - whether a robot can stand at a pose: its type's outline
 * inside the floor's extent, clear of every obstacle and every other robot
 * whose heights it shares. The loader, `marie sense`, `marie render` and
 * the instance's run-time placement all ask this one question.
 */
#include <math.h>
#include <stdlib.h>

#include "world.h"

/* The outline of type t at (x, y, yaw), into v (t->shape.n points). */
static void place_outline(const world_robot_type *t, double x, double y, double yaw,
                          world_vec2 *v)
{
    double c = cos(yaw), s = sin(yaw);
    for (int i = 0; i < t->shape.n; i++)
        v[i] = (world_vec2){x + c * t->shape.v[i].x - s * t->shape.v[i].y,
                            y + s * t->shape.v[i].x + c * t->shape.v[i].y};
}

static bool heights_meet(double b0, double t0, double b1, double t1)
{
    return b0 < t1 && t0 > b1;
}

int world_place_check(const world_db *w, int robot, double x, double y, double yaw,
                      const double (*poses)[3], int nothers, world_place_conflict *why)
{
    world_place_conflict none = {.obstacle = -1, .robot = -1, .off_floor = false};
    world_place_conflict *c = why ? why : &none;
    *c = none;
    if (!w || robot < 0 || robot >= w->nrobots || !isfinite(x) || !isfinite(y) ||
        !isfinite(yaw))
        return -1;
    const world_robot_type *t = &w->types[w->robots[robot].type];
    if (t->shape.n < 3)
        return 0;
    int maxn = t->shape.n;
    for (int j = 0; j < nothers && j < w->nrobots; j++)
        if (w->types[w->robots[j].type].shape.n > maxn)
            maxn = w->types[w->robots[j].type].shape.n;
    world_vec2 *v = malloc(sizeof *v * 2 * (size_t)maxn);
    if (!v)
        return -1;
    world_vec2 *u = v + maxn;
    place_outline(t, x, y, yaw, v);
    int rc = 0;
    for (int i = 0; i < t->shape.n && !rc; i++)
        if (v[i].x < w->floor.min.x || v[i].x > w->floor.max.x || v[i].y < w->floor.min.y ||
            v[i].y > w->floor.max.y) {
            c->off_floor = true;
            rc = 1;
        }
    for (int i = 0; i < w->nobstacles && !rc; i++) {
        const world_obstacle *o = &w->obstacles[i];
        /* Only obstacles at the height of the chassis can be hit by it. */
        if (heights_meet(o->z_bottom, o->z_top, t->shape_bottom, t->shape_top) &&
            world_polygons_overlap(v, t->shape.n, o->shape.v, o->shape.n)) {
            c->obstacle = i;
            rc = 1;
        }
    }
    for (int j = 0; j < nothers && j < w->nrobots && !rc; j++) {
        if (j == robot)
            continue;
        const world_robot *q = &w->robots[j];
        const world_robot_type *qt = &w->types[q->type];
        if (qt->shape.n < 3 ||
            !heights_meet(qt->shape_bottom, qt->shape_top, t->shape_bottom, t->shape_top))
            continue;
        if (poses)
            place_outline(qt, poses[j][0], poses[j][1], poses[j][2], u);
        else
            place_outline(qt, q->x, q->y, q->yaw, u);
        if (world_polygons_overlap(v, t->shape.n, u, qt->shape.n)) {
            c->robot = j;
            rc = 1;
        }
    }
    free(v);
    return rc;
}
