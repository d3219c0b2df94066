/*
 * trajectory.c - a controller plugin that drives a cart through a list of
 * waypoints in bicycle segments (vcart.h), from its dead-reckoned pose.
 *
 * Each tick it aims at a point `lookahead` metres ahead along the present
 * leg (the straight line from the waypoint passed last to the next one),
 * never beyond that waypoint, and commands the arc through that point
 * (pure pursuit: curvature 2 y / d^2, the point at x, y in the robot
 * frame, d its distance) as a new segment whose length is the path left to
 * the last waypoint: if the controller stops, the cart stops by itself at
 * the end of the route. Within `commit` metres of a waypoint the curvature
 * is held, so that the cart rolls through the waypoint on one arc rather
 * than chasing a point beside it.
 *
 * The cart is done with a waypoint when it is within 2 cm of it, or has
 * drawn level with it (the waypoint behind the rear axle) inside the
 * lookahead distance, or has stopped at the end of the route. It has then
 * passed the waypoint if its dead-reckoned distance is within `tolerance`,
 * else missed it, and goes on to the next one either way (a cart on its
 * tightest circle could orbit a point beside it for ever). Once the end of
 * the route lies within the braking distance, the last segment issued ends
 * on the last waypoint and no other follows.
 *
 * Arguments (`args` of the scenario's controller entry):
 *   waypoints     [[x, y], ...]  m, world frame, required, 1..1000 points
 *   speed         m/s            cruise speed (default 0.5)
 *   acceleration  m/s^2          speed ramps and the final stop (default 0.5)
 *   lookahead     m              pure-pursuit distance along a leg (default 0.8)
 *   commit        m              curvature held this close to a waypoint (default 0.3)
 *   tolerance     m              dead-reckoned distance that counts as passed
 *                                (default 0.05)
 *
 * Events (events.csv, kind "trajectory"): the route at the first tick,
 * each waypoint passed or missed with its dead-reckoned distance, the end
 * of the route, or why it was abandoned (a bumper contact, a following
 * error, a command the cart refused as blocked).
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

#define MAX_WAYPOINTS 1000
#define CAPTURE 0.02 /* m: a waypoint this close counts as passed */
#define KIND "trajectory"

typedef struct route {
    int robot;
    int n;                 /* waypoints */
    double (*wp)[2];       /* m, world frame */
    double speed;          /* m/s */
    double acceleration;   /* m/s^2 */
    double lookahead;      /* m */
    double commit;         /* m */
    double tolerance;      /* m */
    double max_curvature;  /* 1/m, the cart's */
    double period;         /* s, between ticks */
    int next;              /* first waypoint not passed */
    double from[2];        /* m, start of the present leg */
    bool held;             /* curvature held near the next waypoint */
    double held_curvature; /* 1/m */
    bool started, last_issued, done;
} route;

int marie_controller_abi = SIM_PLUGIN_ABI;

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

static int read_waypoints(route *r, const sim_arg *args, char *err, size_t errlen)
{
    const sim_arg *w = sim_arg_get(args, "waypoints");
    if (!w)
        return bad(err, errlen, "args: 'waypoints' is required: [[x, y], ...] in m");
    if (w->kind != SIM_ARG_LIST || w->n < 1 || w->n > MAX_WAYPOINTS)
        return bad(err, errlen,
                   "args: 'waypoints' (line %d, column %d) must be a list of 1 to %d [x, y] "
                   "pairs (m)",
                   w->line, w->col, MAX_WAYPOINTS);
    r->wp = calloc((size_t)w->n, sizeof *r->wp);
    if (!r->wp)
        return bad(err, errlen, "out of memory");
    r->n = w->n;
    for (int i = 0; i < w->n; i++) {
        const sim_arg *p = &w->items[i];
        if (p->kind != SIM_ARG_LIST || p->n != 2 || p->items[0].kind != SIM_ARG_NUMBER ||
            p->items[1].kind != SIM_ARG_NUMBER)
            return bad(err, errlen,
                       "args: waypoint %d (line %d, column %d) must be [x, y], two numbers in m",
                       i + 1, p->line, p->col);
        r->wp[i][0] = p->items[0].number;
        r->wp[i][1] = p->items[1].number;
    }
    return 0;
}

int marie_controller_init(const sim_plugin_info *info, void **ctx, char *err, size_t errlen)
{
    route *r = calloc(1, sizeof *r);
    if (!r)
        return bad(err, errlen, "out of memory");
    *ctx = r;
    r->robot = info->robot;
    r->period = 1.0 / info->rate;
    /* The limits the cart's control model gives its virtual cart. */
    const world_db *w = sim_world(info->instance);
    const world_control_model_def *m = &w->types[w->robots[info->robot].type].model;
    r->max_curvature = m->max_curvature;
    static const char *const keys[] = {"waypoints", "speed", "acceleration", "lookahead", "commit",
                                       "tolerance", NULL};
    if (sim_arg_check_keys(info->args, keys, "", err, errlen) ||
        read_waypoints(r, info->args, err, errlen) ||
        sim_arg_number(info->args, "speed", 0.5, 0.01, m->max_speed, &r->speed, err, errlen) ||
        sim_arg_number(info->args, "acceleration", 0.5, 0.01, m->max_acceleration, &r->acceleration,
                       err, errlen) ||
        sim_arg_number(info->args, "lookahead", 0.8, 0.05, 10, &r->lookahead, err, errlen) ||
        sim_arg_number(info->args, "commit", 0.3, 0, 10, &r->commit, err, errlen) ||
        sim_arg_number(info->args, "tolerance", 0.05, 0, 10, &r->tolerance, err, errlen))
        return -1;
    if (!sim_robot_vcart(info->instance, info->robot))
        return bad(err, errlen, "the robot has no virtual cart (detached)");
    return 0;
}

void marie_controller_fini(void *ctx)
{
    route *r = ctx;
    if (r)
        free(r->wp);
    free(r);
}

static void say(sim_instance *s, const route *r, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void say(sim_instance *s, const route *r, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    sim_log_event(s, r->robot, KIND, msg);
}

/* The route as one event: "route of N waypoints (m): x y; x y; ...". */
static void announce(sim_instance *s, const route *r)
{
    size_t cap = 64 + (size_t)r->n * 48, len = 0;
    char *msg = malloc(cap);
    if (!msg)
        return;
    len += (size_t)snprintf(msg, cap, "route of %d waypoints (m):", r->n);
    for (int i = 0; i < r->n && len < cap; i++)
        len += (size_t)snprintf(msg + len, cap - len, "%s %.6f %.6f", i ? ";" : "", r->wp[i][0],
                                r->wp[i][1]);
    sim_log_event(s, r->robot, KIND, msg);
    free(msg);
}

/* Path length from the cart to the last waypoint: the arc to the next one
   (pure pursuit: d a / sin a for the bearing a) and the legs after it. */
static double path_left(const route *r, double d, double bearing)
{
    double a = fabs(bearing);
    double len = a > 1e-9 ? d * a / sin(a < 3.1 ? a : 3.1) : d;
    for (int i = r->next + 1; i < r->n; i++)
        len += hypot(r->wp[i][0] - r->wp[i - 1][0], r->wp[i][1] - r->wp[i - 1][1]);
    return len;
}

int marie_controller_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                          size_t errlen)
{
    route *r = ctx;
    if (r->done)
        return 0;
    vcart *vc = sim_robot_vcart(s, in->robot);
    if (!in->has_vcart || !vc) {
        snprintf(err, errlen, "the virtual cart is gone (detached)");
        return -1;
    }
    const vcart_pose *p = &in->estimate;
    if (!r->started) {
        r->started = true;
        r->from[0] = p->x;
        r->from[1] = p->y;
        announce(s, r);
    }
    bool ended = false;
    for (int i = 0; i < in->nevents; i++) {
        const vcart_event *ev = &in->events[i];
        if (ev->kind == VCART_EV_BUMPER || ev->kind == VCART_EV_FOLLOWING_ERROR) {
            say(s, r, "route abandoned at waypoint %d of %d: %s", r->next + 1, r->n, ev->detail);
            r->done = true;
            return 0;
        }
        if (ev->kind == VCART_EV_SEGMENT_COMPLETE)
            ended = true;
    }

    double c = cos(p->theta), sn = sin(p->theta);
    /* Waypoints passed since the last tick. */
    while (r->next < r->n) {
        double dx = r->wp[r->next][0] - p->x, dy = r->wp[r->next][1] - p->y;
        double d = hypot(dx, dy), ahead = dx * c + dy * sn;
        bool last = r->next == r->n - 1;
        if (!(d < CAPTURE || (ahead <= 0 && d < r->lookahead) || (last && r->last_issued && ended)))
            break;
        say(s, r, "waypoint %d of %d (%.3f %.3f m) %s; dead-reckoned distance %.4f m", r->next + 1,
            r->n, r->wp[r->next][0], r->wp[r->next][1], d <= r->tolerance ? "passed" : "missed", d);
        r->from[0] = r->wp[r->next][0];
        r->from[1] = r->wp[r->next][1];
        r->next++;
        r->held = false;
    }
    if (r->next == r->n) {
        say(s, r, "route complete");
        r->done = true;
        return 0;
    }
    if (r->last_issued)
        return 0; /* the last segment ends on the last waypoint */

    /* The point aimed at: lookahead along the leg, never past its end. */
    const double *to = r->wp[r->next];
    double lx = to[0] - r->from[0], ly = to[1] - r->from[1], leg = hypot(lx, ly);
    double gx = to[0], gy = to[1];
    bool at_waypoint = true;
    if (leg > 1e-9) {
        double ux = lx / leg, uy = ly / leg;
        double along = (p->x - r->from[0]) * ux + (p->y - r->from[1]) * uy;
        if (along < 0)
            along = 0;
        if (along + r->lookahead < leg) {
            gx = r->from[0] + ux * (along + r->lookahead);
            gy = r->from[1] + uy * (along + r->lookahead);
            at_waypoint = false;
        }
    }
    double gxr = (gx - p->x) * c + (gy - p->y) * sn, gyr = -(gx - p->x) * sn + (gy - p->y) * c;
    double d2 = gxr * gxr + gyr * gyr, k;
    if (gxr <= 0 || d2 < 1e-12)
        k = gyr >= 0 ? r->max_curvature : -r->max_curvature; /* behind: turn toward it */
    else
        k = 2 * gyr / d2;
    if (k > r->max_curvature)
        k = r->max_curvature;
    if (k < -r->max_curvature)
        k = -r->max_curvature;

    double wx = (to[0] - p->x) * c + (to[1] - p->y) * sn,
           wy = -(to[0] - p->x) * sn + (to[1] - p->y) * c;
    double d = hypot(wx, wy);
    if (at_waypoint && d < r->commit) {
        if (!r->held) {
            r->held = true;
            r->held_curvature = k;
        }
        k = r->held_curvature;
    }
    double left = path_left(r, d, atan2(wy, wx));
    if (r->next == r->n - 1) {
        double v = fabs(in->state.speed);
        if (left <= v * v / (2 * r->acceleration) + 2 * v * r->period)
            r->last_issued = true;
    }
    vcart_bicycle_segment seg = {.length = left,
                                 .velocity = r->speed,
                                 .acceleration = r->acceleration,
                                 .curvature = k,
                                 .curvature_rate = 0};
    char why[256];
    int rc = vcart_bicycle(vc, &seg, why, sizeof why);
    if (rc == VCART_E_BLOCKED) {
        say(s, r, "route abandoned at waypoint %d of %d: %s", r->next + 1, r->n, why);
        r->done = true;
        return 0;
    }
    if (rc < 0) {
        snprintf(err, errlen, "%s", why);
        return -1;
    }
    return 0;
}
