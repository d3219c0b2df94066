/*
 * floor.c - detectors looking at the floor: the grid-line detector and the
 * transponder reader.
 *
 * The grid has two families of lines through its origin, every spacing:
 * family 0 runs along the grid orientation, family 1 across it. A detector
 * senses a segment of `width` along its own y axis (across the robot when
 * mounted with yaw 0), centred on its mount point.
 */
#include <math.h>

#include "sensors_priv.h"

/* Lines met by the detector's centre between two positions: coordinates in spacings. */
static int lines_crossed(double from, double to)
{
    /* Within a billionth of a spacing of a line is on it: rounding cannot add one. */
    if (fabs(from - round(from)) < 1e-9)
        from = round(from);
    if (fabs(to - round(to)) < 1e-9)
        to = round(to);
    /* A line the detector starts on is not entered; one it ends on is. */
    double n = to >= from ? floor(to) - floor(from) : ceil(from) - ceil(to);
    return n < 1e9 ? (int)n : 1000000000;
}

void sensors_gridline_sample(sensors_sim *ss, sensors_state *st)
{
    const world_grid *g = &ss->w->floor.grid;
    const double *m = st->r.mount;
    sensors_reading *r = &st->r;
    r->on_line = false;
    r->line = 0;
    r->line_family = -1;
    r->offset = NAN;
    if (!g->enabled || !(g->spacing > 0.0))
        return;
    /* Unit normals of the two families: n0 across lines along the grid, n1 along it. */
    const double nf[2][2] = {{-sin(g->orientation), cos(g->orientation)},
                             {cos(g->orientation), sin(g->orientation)}};
    const double axis[2] = {-sin(m[3]), cos(m[3])}; /* detector's sensing direction */
    double half = 0.5 * st->def->u.gridline.width, hw = 0.5 * g->line_width;
    double px = m[0] - g->origin.x, py = m[1] - g->origin.y;
    double best = INFINITY;
    for (int f = 0; f < 2; f++) {
        double q = px * nf[f][0] + py * nf[f][1];           /* m, across family f */
        double a = axis[0] * nf[f][0] + axis[1] * nf[f][1]; /* q gained per m of axis */
        /* The nearest line of the family is the one nearest along the axis too. */
        double k = round(q / g->spacing);
        if (fabs(k * g->spacing - q) > half * fabs(a) + hw || fabs(k) > 1e9)
            continue;
        /* Where the line's centre is along the sensing axis (0 if parallel). */
        double off = fabs(a) > 1e-12 ? (k * g->spacing - q) / a : 0.0;
        if (fabs(off) < best) {
            best = fabs(off);
            r->on_line = true;
            r->line = (int)k;
            r->line_family = f;
            r->offset = off;
        }
    }
    if (st->has_prev) {
        for (int f = 0; f < 2; f++) {
            double from = (st->prev[0] * nf[f][0] + st->prev[1] * nf[f][1]) / g->spacing;
            double to = (px * nf[f][0] + py * nf[f][1]) / g->spacing;
            r->crossings += lines_crossed(from, to);
        }
    }
    st->prev[0] = px;
    st->prev[1] = py;
    st->has_prev = true;
}

void sensors_transponder_sample(sensors_sim *ss, sensors_state *st)
{
    const world_floor *fl = &ss->w->floor;
    const double *m = st->r.mount;
    double r2 = st->def->u.transponder.radius * st->def->u.transponder.radius;
    int best = -1;
    double best_d2 = INFINITY;
    for (int i = 0; i < fl->ntransponders; i++) {
        double dx = fl->transponders[i].p.x - m[0], dy = fl->transponders[i].p.y - m[1];
        double d2 = dx * dx + dy * dy;
        if (d2 <= r2 && d2 < best_d2) {
            best_d2 = d2;
            best = i;
        }
    }
    sensors_reading *r = &st->r;
    r->found = best >= 0;
    r->id = best >= 0 ? fl->transponders[best].id : -1;
    r->rel_x = r->rel_y = NAN;
    if (best < 0)
        return;
    /* Into the robot's frame (origin at the rear axle midpoint). */
    const double *p = sensors_scene_pose(ss->scene, st->robot);
    double c = cos(p[2]), s = sin(p[2]);
    double dx = fl->transponders[best].p.x - p[0], dy = fl->transponders[best].p.y - p[1];
    r->rel_x = c * dx + s * dy;
    r->rel_y = -s * dx + c * dy;
}
