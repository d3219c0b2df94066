/*
 * sbc.c - sensor-based collision avoidance on the sonar ring, as a
 * controller plugin: the cart wanders, and the ring's echoes make it slow
 * down, steer away and stop before it touches anything.
 *
 * Every tick:
 *   1. Echoes. Each sonar that pinged since the last tick gives its range,
 *      if anything came back, as a point on the transducer's axis, placed
 *      in the world frame with the dead-reckoned pose at the ping's time
 *      (interpolated between ticks). A reading that matches the path of a
 *      shorter echo of a transducer fired with it (its firing group) is
 *      that neighbour's echo, crosstalk, and is dropped; a point counts once
 *      another ping (the transducer's previous one, or a neighbour's) has
 *      heard something within 0.2 m of it in the last 0.6 s, which drops
 *      the lone short echoes of the floor and of stray bounces. A point that
 *      counts is remembered with two more, `spread` degrees to either side
 *      (the beam is wide, the reflector somewhere in it), for `memory`
 *      seconds. The transducers are the robot type's sonars, their mounts
 *      in the robot frame.
 *   2. Arcs. The points, brought into the present robot frame, are checked
 *      against the cart's outline (its bounding box) grown by `clearance`
 *      metres, moved along each of a fan of 15 arcs (curvatures from -k_max
 *      to k_max): an arc's free length is how far the cart can go on it, up
 *      to `horizon` metres, before a point is inside the grown outline.
 *   3. Choice. The arc taken has the best free length (its first 1.5 m
 *      counting three times), less a cost for departing from the wander's
 *      curvature, plus a bonus for turning away from the side of the nearest
 *      point when one is within 1.5 m: in the open the cart wanders, near an
 *      obstacle it turns away. Its speed lets the cart stop within the free
 *      length at the segment's acceleration, and the segment ends there: the
 *      cart stops short of the obstacle even if no other tick comes.
 *   4. Way out. With no arc free, the fan is tried again with half the
 *      clearance, at a creep (0.15 m/s), for a passage the cart is already
 *      in. With none free even so, the cart is blocked: it backs off 0.6 m
 *      at 0.2 m/s on the reverse arc that swings its nose away from the
 *      nearest point (or the freest of a few others), then wanders toward
 *      that side for 4 s; blocked again within 15 s, it backs off the same
 *      way 0.3 m further each time, up to 1.5 m, a many-point turn. Boxed in
 *      both ways, it stands until the echoes say otherwise.
 * The wander is a seeded sequence: a new curvature, uniform in
 * [-wander_curvature, wander_curvature], every 2 to 6 s of simulated time,
 * drawn from a splitmix64 stream of `seed`: the same seed, the same run.
 * With `avoid: false` the cart wanders alone, blind: the SBC is off.
 *
 * Arguments (`args` of the scenario's controller entry):
 *   seed              integer     the wander's stream (default 1)
 *   avoid             bool        collision avoidance on (default true)
 *   speed             m/s         cruise speed (default 0.5)
 *   acceleration      m/s^2       speed ramps and stops (default 0.5)
 *   clearance         m           kept free around the outline (default 0.2)
 *   horizon           m           how far each arc is checked (default 3)
 *   memory            s           how long an echo is kept (default 1.5)
 *   spread            degrees     echo points either side of the axis (default 7.5)
 *   wander_curvature  1/m         largest wander curvature (default 0.5)
 *
 * Events (events.csv, kind "sbc"): the set-up; each time the cart is
 * blocked and backs off, when it goes on, when it is boxed in; a bumper or
 * following error that stopped it (then it stays stopped).
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

#define KIND "sbc"
#define ARCS 15           /* the fan of curvatures */
#define STEP 0.05         /* m, path step of the arc check */
#define MAX_POINTS 4096   /* remembered echo points */
#define BLOCKED 0.10      /* m: a free length below this blocks an arc */
#define BACKOFF 0.6       /* m, how far the cart backs off ... */
#define BACKOFF_STEP 0.3  /* m, ... and further each time it is blocked again ... */
#define BACKOFF_MAX 1.5   /* m, ... up to this */
#define REPEAT 15.0       /* s: blocked again within this, "again" */
#define AWAY 4.0          /* s, wandering toward the escape side afterwards */
#define NEAR 1.5          /* m: an echo this close to the outline pushes the arc away */
#define XTALK 0.10        /* m: a reading this close to a neighbour's path is crosstalk */
#define CONFIRM 0.20      /* m: two echoes this close confirm each other ... */
#define CONFIRM_AGE 0.6   /* s: ... when heard within this time */
#define BACKOFF_SPEED 0.2 /* m/s */
#define CREEP_SPEED 0.15  /* m/s, with half the clearance */

typedef struct sonar {
    int slot;         /* sensor index on the robot */
    double x, y, yaw; /* m, m, rad: mount in the robot frame */
    double last;      /* s, time of the last ping taken in */
} sonar;

typedef struct point {
    double x, y; /* m, world frame (dead-reckoned) */
    double t;    /* s, when it was heard */
} point;

typedef struct candidate {
    double x, y; /* m, world frame (dead-reckoned), on the transducer's axis */
    double t;    /* s, when it was heard */
    int src;     /* the sonar that heard it */
} candidate;

typedef enum mode { FORWARD = 0, BACKING, STOPPED } mode;

typedef struct sbc {
    int robot;
    /* the cart */
    double box[4]; /* m: outline's bounding box xmin, xmax, ymin, ymax */
    double k_max;  /* 1/m */
    double a_max;  /* m/s^2 */
    int nsonars;
    sonar *sonars;
    /* arguments */
    uint64_t rng;
    bool avoid;
    double speed, acceleration, clearance, horizon, memory, spread, wander_k;
    /* state */
    point *pts;
    int npts;
    candidate *cand; /* echoes heard lately, confirmed or not */
    int ncand;
    vcart_pose prev; /* estimate at the previous tick */
    bool has_prev;
    double wander, next_wander; /* 1/m, s */
    mode mode;
    double back_from[2]; /* m, dead-reckoned place where backing off began */
    double backoff;      /* m, how far this backing off goes */
    int escape;          /* +1: the nose is turned left, -1: right */
    double back_k;       /* 1/m, curvature of the backing off */
    double blocked_at;   /* s, the last time the cart was blocked */
    bool boxed;          /* blocked both ways (told once) */
    uint64_t seed;
    double (*local)[2];            /* m, the points in the robot frame (room for MAX_POINTS) */
    const sensors_reading **fresh; /* this tick's new pings, by sonar */
    bool announced;
} sbc;

int marie_controller_abi = SIM_PLUGIN_ABI;

/* --- the seeded stream ----------------------------------------------------- */

static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static double uniform(uint64_t *s)
{
    return (double)(splitmix64(s) >> 11) * 0x1.0p-53;
}

/* --- set-up ------------------------------------------------------------------ */

static int bad(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int bad(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

static int read_args(sbc *c, const sim_arg *args, const world_control_model_def *m, char *err,
                     size_t errlen)
{
    static const char *const keys[] = {
        "seed",    "avoid",  "speed",  "acceleration",     "clearance",
        "horizon", "memory", "spread", "wander_curvature", NULL};
    double seed;
    if (sim_arg_check_keys(args, keys, "", err, errlen) ||
        sim_arg_number(args, "seed", 1, 0, 9007199254740992.0, &seed, err, errlen))
        return -1;
    if (seed != floor(seed))
        return bad(err, errlen, "args: 'seed' must be a whole number, got %g", seed);
    c->rng = c->seed = (uint64_t)seed;
    c->avoid = true;
    const sim_arg *a = sim_arg_get(args, "avoid");
    if (a) {
        if (a->kind != SIM_ARG_BOOL)
            return bad(err, errlen, "args: 'avoid' (line %d, column %d) must be true or false",
                       a->line, a->col);
        c->avoid = a->boolean;
    }
    double spread_deg;
    if (sim_arg_number(args, "speed", 0.5, 0.05, m->max_speed, &c->speed, err, errlen) ||
        sim_arg_number(args, "acceleration", 0.5, 0.05, m->max_acceleration, &c->acceleration, err,
                       errlen) ||
        sim_arg_number(args, "clearance", 0.2, 0, 2, &c->clearance, err, errlen) ||
        sim_arg_number(args, "horizon", 3, 0.5, 10, &c->horizon, err, errlen) ||
        sim_arg_number(args, "memory", 1.5, 0, 10, &c->memory, err, errlen) ||
        sim_arg_number(args, "spread", 7.5, 0, 45, &spread_deg, err, errlen) ||
        sim_arg_number(args, "wander_curvature", 0.5, 0, m->max_curvature, &c->wander_k, err,
                       errlen))
        return -1;
    c->spread = spread_deg * WORLD_DEG;
    return 0;
}

int marie_controller_init(const sim_plugin_info *info, void **ctx, char *err, size_t errlen)
{
    sbc *c = calloc(1, sizeof *c);
    if (!c)
        return bad(err, errlen, "out of memory");
    *ctx = c;
    c->blocked_at = -INFINITY;
    c->robot = info->robot;
    const world_db *w = sim_world(info->instance);
    const world_robot_type *t = &w->types[w->robots[info->robot].type];
    if (read_args(c, info->args, &t->model, err, errlen))
        return -1;
    if (!sim_robot_vcart(info->instance, info->robot))
        return bad(err, errlen, "the robot has no virtual cart (detached)");
    c->k_max = t->model.max_curvature;
    c->a_max = t->model.max_acceleration;

    /* The outline's bounding box, in the robot frame. */
    if (t->shape.n < 3)
        return bad(err, errlen, "robot type '%s' has no outline", t->name);
    c->box[0] = c->box[2] = INFINITY;
    c->box[1] = c->box[3] = -INFINITY;
    for (int i = 0; i < t->shape.n; i++) {
        const world_vec2 *v = &t->shape.v[i];
        c->box[0] = fmin(c->box[0], v->x);
        c->box[1] = fmax(c->box[1], v->x);
        c->box[2] = fmin(c->box[2], v->y);
        c->box[3] = fmax(c->box[3], v->y);
    }

    /* The ring: every sonar of the robot type. */
    c->sonars = calloc((size_t)(t->nsensors ? t->nsensors : 1), sizeof *c->sonars);
    c->pts = calloc(MAX_POINTS, sizeof *c->pts);
    c->local = calloc(MAX_POINTS, sizeof *c->local);
    c->fresh = calloc((size_t)(t->nsensors ? t->nsensors : 1), sizeof *c->fresh);
    c->cand = calloc(MAX_POINTS, sizeof *c->cand);
    if (!c->sonars || !c->pts || !c->local || !c->fresh || !c->cand)
        return bad(err, errlen, "out of memory");
    for (int k = 0; k < t->nsensors; k++) {
        const world_sensor_def *d = &t->sensors[k];
        if (d->kind != WORLD_SENSOR_SONAR)
            continue;
        c->sonars[c->nsonars++] =
            (sonar){.slot = k, .x = d->x, .y = d->y, .yaw = d->yaw, .last = -1};
    }
    if (c->avoid && !c->nsonars)
        return bad(err, errlen, "robot type '%s' has no sonar", t->name);
    return 0;
}

void marie_controller_fini(void *ctx)
{
    sbc *c = ctx;
    if (!c)
        return;
    free(c->sonars);
    free(c->pts);
    free(c->local);
    free(c->fresh);
    free(c->cand);
    free(c);
}

static void say(sim_instance *s, const sbc *c, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void say(sim_instance *s, const sbc *c, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    sim_log_event(s, c->robot, KIND, msg);
}

/* --- the echo memory ------------------------------------------------------- */

static void remember(sbc *c, double x, double y, double t)
{
    if (c->npts == MAX_POINTS) { /* full: drop the oldest */
        memmove(c->pts, c->pts + 1, sizeof *c->pts * (MAX_POINTS - 1));
        c->npts--;
    }
    c->pts[c->npts++] = (point){.x = x, .y = y, .t = t};
}

static void forget(sbc *c, double now)
{
    int j = 0;
    for (int i = 0; i < c->npts; i++)
        if (now - c->pts[i].t <= c->memory)
            c->pts[j++] = c->pts[i];
    c->npts = j;
    j = 0;
    for (int i = 0; i < c->ncand; i++)
        if (now - c->cand[i].t <= CONFIRM_AGE)
            c->cand[j++] = c->cand[i];
    c->ncand = j;
}

/* The dead-reckoned pose at time t, between the previous tick and this one. */
static void pose_at(const sbc *c, const vcart_pose *now, double t, double *x, double *y, double *th)
{
    if (!c->has_prev || now->time <= c->prev.time || t >= now->time) {
        *x = now->x, *y = now->y, *th = now->theta;
        return;
    }
    double f = (t - c->prev.time) / (now->time - c->prev.time);
    if (f < 0)
        f = 0;
    *x = c->prev.x + f * (now->x - c->prev.x);
    *y = c->prev.y + f * (now->y - c->prev.y);
    *th = c->prev.theta + f * (now->theta - c->prev.theta);
}

/*
 * Crosstalk: the transducers of one firing group ping at the same instant,
 * and each takes the first echo it hears, its own or a neighbour's. Reading
 * j is taken for crosstalk of reading i (shorter, same instant) when it
 * matches the path from i's transducer to i's echo point (on i's axis) and
 * back to j's: (r_i + |q_i - m_j|) / 2.
 */
static bool crosstalk(const sbc *c, const sensors_reading *const *rd, int j)
{
    const sonar *b = &c->sonars[j];
    for (int i = 0; i < c->nsonars; i++) {
        const sonar *a = &c->sonars[i];
        if (i == j || !rd[i] || rd[i]->t != rd[j]->t || !isfinite(rd[i]->range) ||
            !(rd[i]->range < rd[j]->range))
            continue;
        double qx = a->x + rd[i]->range * cos(a->yaw), qy = a->y + rd[i]->range * sin(a->yaw);
        double heard = (rd[i]->range + hypot(qx - b->x, qy - b->y)) / 2;
        if (fabs(rd[j]->range - heard) < XTALK)
            return true;
    }
    return false;
}

/*
 * An echo counts once another ping has heard something within CONFIRM of
 * it in the last CONFIRM_AGE seconds: the transducer's own ping before, or a
 * neighbour's. A lone short echo is the floor or a stray bounce more often
 * than an obstacle (the beam's edge meets the floor 0.6 m out; an echo by
 * an obstacle and the floor can come in before the obstacle's own). The
 * echo is kept as a candidate either way.
 */
static bool confirmed(sbc *c, double x, double y, double t, int src)
{
    bool yes = false;
    for (int i = 0; i < c->ncand && !yes; i++)
        yes = (c->cand[i].t != t || c->cand[i].src != src) &&
              hypot(c->cand[i].x - x, c->cand[i].y - y) < CONFIRM;
    if (c->ncand == MAX_POINTS) {
        memmove(c->cand, c->cand + 1, sizeof *c->cand * (MAX_POINTS - 1));
        c->ncand--;
    }
    c->cand[c->ncand++] = (candidate){.x = x, .y = y, .t = t, .src = src};
    return yes;
}

static void take_echoes(sbc *c, const sim_controller_input *in)
{
    /* The readings new since the last tick, by sonar. */
    const sensors_reading **fresh = c->fresh;
    for (int i = 0; i < c->nsonars; i++) {
        sonar *so = &c->sonars[i];
        const sensors_reading *r = so->slot < in->nsensors ? in->readings[so->slot] : NULL;
        fresh[i] = r && r->t >= 0 && r->t > so->last ? r : NULL;
        if (fresh[i])
            so->last = r->t;
    }
    for (int i = 0; i < c->nsonars; i++) {
        const sensors_reading *r = fresh[i];
        if (!r || !isfinite(r->range) || crosstalk(c, fresh, i))
            continue; /* nothing came back, or a neighbour's echo */
        const sonar *so = &c->sonars[i];
        double px, py, th;
        pose_at(c, &in->estimate, r->t, &px, &py, &th);
        double ax = so->x + r->range * cos(so->yaw), ay = so->y + r->range * sin(so->yaw);
        double qx = px + ax * cos(th) - ay * sin(th), qy = py + ax * sin(th) + ay * cos(th);
        if (!confirmed(c, qx, qy, r->t, i))
            continue;
        for (int side = -1; side <= 1; side++) {
            double a = so->yaw + side * c->spread;
            double xr = so->x + r->range * cos(a), yr = so->y + r->range * sin(a);
            remember(c, px + xr * cos(th) - yr * sin(th), py + xr * sin(th) + yr * cos(th), r->t);
        }
    }
}

/* --- arcs ------------------------------------------------------------------- */

/* The points in the present robot frame, within reach of the horizon. */
static int local_points(const sbc *c, const vcart_pose *p, double (*out)[2])
{
    double cs = cos(p->theta), sn = sin(p->theta), reach = c->horizon + 2;
    int n = 0;
    for (int i = 0; i < c->npts; i++) {
        double dx = c->pts[i].x - p->x, dy = c->pts[i].y - p->y;
        double xr = dx * cs + dy * sn, yr = -dx * sn + dy * cs;
        if (fabs(xr) < reach && fabs(yr) < reach) {
            out[n][0] = xr;
            out[n][1] = yr;
            n++;
        }
    }
    return n;
}

/* Free path length (m, up to the horizon) on the arc of curvature k, forward
   (dir 1) or backward (dir -1): how far the grown outline goes before a
   point is inside it. */
static double free_length(const sbc *c, double (*pt)[2], int n, double k, int dir, double g)
{
    const double x0 = c->box[0] - g, x1 = c->box[1] + g, y0 = c->box[2] - g, y1 = c->box[3] + g;
    for (double s = 0; s <= c->horizon + 1e-9; s += STEP) {
        double ss = dir * s, th = k * ss, x, y;
        if (fabs(k) > 1e-9) {
            x = sin(th) / k;
            y = (1 - cos(th)) / k;
        } else {
            x = ss;
            y = 0;
        }
        double cs = cos(th), sn = sin(th);
        for (int i = 0; i < n; i++) {
            double dx = pt[i][0] - x, dy = pt[i][1] - y;
            double qx = dx * cs + dy * sn, qy = -dx * sn + dy * cs;
            if (qx > x0 && qx < x1 && qy > y0 && qy < y1)
                return s > STEP ? s - STEP : 0;
        }
    }
    return c->horizon;
}

/* The side of the point nearest the outline, +1 left, -1 right (0: no point),
   and its distance from the outline (m). */
static int nearest_side(const sbc *c, double (*pt)[2], int n, double *dist)
{
    double best = INFINITY;
    int side = 0;
    for (int i = 0; i < n; i++) {
        double dx = fmax(fmax(c->box[0] - pt[i][0], pt[i][0] - c->box[1]), 0);
        double dy = fmax(fmax(c->box[2] - pt[i][1], pt[i][1] - c->box[3]), 0);
        double d = hypot(dx, dy);
        if (d < best) {
            best = d;
            side = pt[i][1] >= 0 ? 1 : -1;
        }
    }
    *dist = best;
    return side;
}

/* --- the step ----------------------------------------------------------------- */

/* A segment of length len at speed v (signed) with curvature k, with the
   acceleration raised (up to the cart's limit) when the present speed
   cannot be braked within len at the usual one. */
static int drive(sbc *c, vcart *vc, double now_speed, double len, double v, double k, char *err,
                 size_t errlen)
{
    double a = c->acceleration;
    if (len > 1e-6) {
        double need = now_speed * now_speed / (2 * len) * 1.05;
        if (need > a)
            a = fmin(need, c->a_max);
    }
    if (k > c->k_max)
        k = c->k_max;
    if (k < -c->k_max)
        k = -c->k_max;
    vcart_bicycle_segment seg = {
        .length = len, .velocity = v, .acceleration = a, .curvature = k, .curvature_rate = 0};
    return vcart_bicycle(vc, &seg, err, errlen);
}

/*
 * The best free arc of the fan for clearance g: its curvature and free
 * length; false when none is free. Free length counts, its first NEAR
 * metres three times over; then keeping to the wander, and near an echo,
 * turning away from its side.
 */
static bool best_arc(const sbc *c, double (*pt)[2], int n, int side, double near, double g,
                     double *best_k, double *best_free)
{
    double best = -INFINITY;
    for (int i = 0; i < ARCS; i++) {
        double k = c->k_max * (2.0 * i / (ARCS - 1) - 1);
        double f = free_length(c, pt, n, k, 1, g);
        if (f < BLOCKED)
            continue;
        double score = f + 2 * fmin(f, NEAR) - 0.5 * fabs(k - c->wander);
        if (side && near < NEAR)
            score += 0.3 * (-side) * k / c->k_max * (NEAR - near);
        if (score > best) {
            best = score;
            *best_k = k;
            *best_free = f;
        }
    }
    return best > -INFINITY;
}

/* Avoidance on: the best arc of the fan, or backing off when none is free. */
static int avoid(sbc *c, sim_instance *s, vcart *vc, const sim_controller_input *in, char *why,
                 size_t whylen)
{
    const vcart_pose *p = &in->estimate;
    double now = in->tick, v_now = fabs(in->state.speed);
    double(*pt)[2] = c->local;
    int n = local_points(c, p, pt);
    double near;
    int side = nearest_side(c, pt, n, &near);

    /* Backing off, and finding a way out, keep half the clearance. */
    const double tight = c->clearance / 2;
    if (c->mode == BACKING) {
        double back = free_length(c, pt, n, c->back_k, -1, tight);
        double backed = hypot(p->x - c->back_from[0], p->y - c->back_from[1]);
        double left = c->backoff - backed;
        if (back >= BLOCKED && left > 0.02 && in->state.segment_active)
            return drive(c, vc, v_now, fmin(back, left), -BACKOFF_SPEED, c->back_k, why, whylen);
        c->mode = FORWARD;
        say(s, c, "backed off %.3f m; going on", backed);
    }

    /* The fan with the whole clearance; if no arc is free, with half of it,
       creeping (a narrow passage the cart got into). */
    double k, f;
    bool creep = false;
    if (!best_arc(c, pt, n, side, near, c->clearance, &k, &f)) {
        creep = best_arc(c, pt, n, side, near, tight, &k, &f);
        if (!creep)
            f = -1;
    }
    if (f >= 0) {
        /* Slow enough to stop within the free length; the segment ends there. */
        c->boxed = false;
        double len = fmax(f - STEP, 0);
        double v = fmax(fmin(c->speed, sqrt(2 * c->acceleration * len)), 0.05);
        if (creep)
            v = fmin(v, CREEP_SPEED);
        return drive(c, vc, v_now, len, v, k, why, whylen);
    }

    /* No forward arc is free: back off, turning the nose away from the
       nearest echo; blocked again soon after, the same way and further. */
    if (now - c->blocked_at < REPEAT) {
        c->backoff = fmin(c->backoff + BACKOFF_STEP, BACKOFF_MAX);
    } else {
        c->escape = side >= 0 ? -1 : 1;
        c->backoff = BACKOFF;
    }
    c->blocked_at = now;
    /* Reversing on curvature -escape k_max swings the nose toward the
       escape side; if that arc is blocked too, the freest of a few others. */
    double back = -1;
    k = 0;
    static const double turn[] = {1, 0.5, 0, -0.5, -1};
    for (size_t i = 0; i < sizeof turn / sizeof *turn; i++) {
        double ki = -c->escape * turn[i] * c->k_max;
        f = free_length(c, pt, n, ki, -1, tight);
        if (f > back + 1e-9) {
            back = f;
            k = ki;
        }
        if (i == 0 && f >= BLOCKED)
            break;
    }
    if (back < BLOCKED) {
        if (!c->boxed)
            say(s, c, "boxed in: no arc free forward or back; standing");
        c->boxed = true;
        return vcart_stop(vc, 0, why, whylen);
    }
    c->boxed = false;
    c->mode = BACKING;
    c->back_k = k;
    c->back_from[0] = p->x;
    c->back_from[1] = p->y;
    /* Afterwards, wander on toward the escape side for a while. */
    c->wander = c->escape * c->wander_k;
    c->next_wander = now + AWAY;
    say(s, c,
        "blocked (nearest echo %.3f m off the outline, on the %s); backing off %.2f m, "
        "turning %s",
        near, side >= 0 ? "left" : "right", c->backoff, c->escape > 0 ? "left" : "right");
    return drive(c, vc, v_now, fmin(back, c->backoff), -BACKOFF_SPEED, k, why, whylen);
}

int marie_controller_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                          size_t errlen)
{
    sbc *c = ctx;
    vcart *vc = sim_robot_vcart(s, in->robot);
    if (!in->has_vcart || !vc) {
        snprintf(err, errlen, "the virtual cart is gone (detached)");
        return -1;
    }
    if (!c->announced) {
        c->announced = true;
        say(s, c, "%d sonars; avoidance %s; seed %llu; speed %.3f m/s; clearance %.3f m",
            c->nsonars, c->avoid ? "on" : "off", (unsigned long long)c->seed, c->speed,
            c->clearance);
    }
    for (int i = 0; i < in->nevents && c->mode != STOPPED; i++) {
        const vcart_event *ev = &in->events[i];
        if (ev->kind == VCART_EV_BUMPER || ev->kind == VCART_EV_FOLLOWING_ERROR) {
            say(s, c, "stopped for good: %s", ev->detail);
            c->mode = STOPPED;
        }
    }
    if (c->mode == STOPPED)
        return 0;

    /* The wander's next curvature, on simulated time. */
    double now = in->tick;
    if (now >= c->next_wander) {
        c->wander = (2 * uniform(&c->rng) - 1) * c->wander_k;
        c->next_wander = now + 2 + 4 * uniform(&c->rng);
    }
    take_echoes(c, in);
    forget(c, now);
    c->prev = in->estimate;
    c->has_prev = true;

    char why[256];
    int rc = c->avoid ? avoid(c, s, vc, in, why, sizeof why)
                      : drive(c, vc, fabs(in->state.speed), c->horizon, c->speed, c->wander, why,
                              sizeof why);
    if (rc == VCART_E_BLOCKED) {
        say(s, c, "stopped for good: %s", why);
        c->mode = STOPPED;
        return 0;
    }
    if (rc < 0) {
        snprintf(err, errlen, "%s", why);
        return -1;
    }
    return 0;
}
