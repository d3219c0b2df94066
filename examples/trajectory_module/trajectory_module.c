/*
 * trajectory_module.c - the trajectory example as a module: a program of
 * its own that drives a cart through a list of waypoints in bicycle
 * segments (vcart.h) from its dead-reckoned pose, over marie's module
 * protocol (docs/protocol.md).
 *
 * The control code below (follow()) is written against vcart.h alone: it
 * builds against the simulator's client (libmarie_client, as here) or the
 * real cart's libmarie_vcart unchanged. main() is the simulator's side:
 * connect, and at each tick run the control code and reply.
 *
 * Each tick it aims at a point `lookahead` metres ahead along the present
 * leg, never beyond the leg's waypoint, and commands the arc through that
 * point (pure pursuit: curvature 2 y / d^2) as a segment whose length is
 * the path left to the last waypoint, so that the cart stops by itself at
 * the end of the route should the module stop. A waypoint is passed when
 * the cart is within 5 cm of it or has drawn level with it; once the end
 * of the route is within the braking distance, the last segment ends on
 * the last waypoint and no other follows.
 *
 * usage: trajectory_module [--speed M/S] [--acceleration M/S2]
 *                          [--lookahead M] X,Y [X,Y]...
 * (MARIE_ENDPOINT and MARIE_MODULE in the environment, as marie sets them.)
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "marie_client.h"

#define MAX_WAYPOINTS 100
#define CAPTURE 0.05 /* m: a waypoint this close is passed */

typedef struct route {
    int n, next;
    double wp[MAX_WAYPOINTS][2]; /* m, world frame */
    double from[2];              /* m, start of the present leg */
    double speed, acceleration, lookahead;
    bool last_issued, done;
} route;

/* Path length from (x, y) through the waypoints left, m. */
static double path_left(const route *r, double x, double y)
{
    double len = 0, px = x, py = y;
    for (int i = r->next; i < r->n; i++) {
        len += hypot(r->wp[i][0] - px, r->wp[i][1] - py);
        px = r->wp[i][0];
        py = r->wp[i][1];
    }
    return len;
}

/* One control step on the cart: the next segment, or none. */
static int follow(route *r, vcart *vc, char *err, size_t errlen)
{
    vcart_pose p;
    vcart_state st;
    vcart_estimate(vc, &p);
    vcart_get_state(vc, &st);
    if (r->done || st.exceptions)
        return 0;
    if (r->last_issued) {
        r->done = !st.segment_active;
        return 0;
    }
    /* Passed waypoints: close, or drawn level with (behind the rear axle). */
    while (r->next < r->n) {
        const double *w = r->wp[r->next];
        double dx = w[0] - p.x, dy = w[1] - p.y;
        double ahead = dx * cos(p.theta) + dy * sin(p.theta);
        if (hypot(dx, dy) > CAPTURE && (ahead > 0 || hypot(dx, dy) > r->lookahead))
            break;
        r->from[0] = w[0];
        r->from[1] = w[1];
        r->next++;
    }
    if (r->next >= r->n) {
        r->done = true;
        return vcart_stop(vc, r->acceleration, err, errlen) < 0 ? -1 : 0;
    }
    double left = path_left(r, p.x, p.y);
    double braking = r->speed * r->speed / (2 * r->acceleration);
    const double *w = r->wp[r->next];
    /* The pursuit point: lookahead along the leg, not beyond its waypoint. */
    double lx = w[0] - r->from[0], ly = w[1] - r->from[1], ll = hypot(lx, ly);
    double ux = ll > 0 ? lx / ll : 1, uy = ll > 0 ? ly / ll : 0;
    double s = (p.x - r->from[0]) * ux + (p.y - r->from[1]) * uy + r->lookahead;
    if (s > ll)
        s = ll;
    double gx = r->from[0] + s * ux - p.x, gy = r->from[1] + s * uy - p.y;
    double yr = -gx * sin(p.theta) + gy * cos(p.theta);
    double d2 = gx * gx + gy * gy;
    double k = d2 > 1e-9 ? 2 * yr / d2 : 0;
    if (r->next == r->n - 1 && left <= braking + 0.1) {
        r->last_issued = true;
        k = 0; /* the last stretch straight onto the waypoint */
        left = hypot(w[0] - p.x, w[1] - p.y);
    }
    vcart_bicycle_segment seg = {.length = left,
                                 .velocity = r->speed,
                                 .acceleration = r->acceleration,
                                 .curvature = fmax(-1.0, fmin(1.0, k)),
                                 .curvature_rate = 0};
    return vcart_bicycle(vc, &seg, err, errlen) < 0 ? -1 : 0;
}

static int usage(void)
{
    fprintf(stderr, "usage: trajectory_module [--speed M/S] [--acceleration M/S2] "
                    "[--lookahead M] X,Y [X,Y]...\n");
    return 2;
}

static bool number(const char *s, double lo, double hi, double *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || !isfinite(v) || v < lo || v > hi)
        return false;
    *out = v;
    return true;
}

int main(int argc, char **argv)
{
    route r = {.speed = 0.5, .acceleration = 0.5, .lookahead = 0.8};
    for (int i = 1; i < argc; i++) {
        double x, y;
        char extra;
        if (!strcmp(argv[i], "--speed") && i + 1 < argc) {
            if (!number(argv[++i], 0.01, 1.5, &r.speed))
                return usage();
        } else if (!strcmp(argv[i], "--acceleration") && i + 1 < argc) {
            if (!number(argv[++i], 0.01, 1.0, &r.acceleration))
                return usage();
        } else if (!strcmp(argv[i], "--lookahead") && i + 1 < argc) {
            if (!number(argv[++i], 0.05, 10, &r.lookahead))
                return usage();
        } else if (r.n < MAX_WAYPOINTS && sscanf(argv[i], "%lf,%lf%c", &x, &y, &extra) == 2 &&
                   isfinite(x) && isfinite(y)) {
            r.wp[r.n][0] = x;
            r.wp[r.n][1] = y;
            r.n++;
        } else {
            return usage();
        }
    }
    if (r.n == 0)
        return usage();
    char err[512];
    mc_client *c;
    if (mc_connect(NULL, &c, err, sizeof err)) {
        fprintf(stderr, "trajectory_module: %s\n", err);
        return 1;
    }
    vcart *vc = mc_vcart(c);
    int rc;
    bool first = true, told = false;
    while ((rc = mc_wait_tick(c, err, sizeof err)) == 1) {
        if (first) {
            vcart_pose p;
            vcart_estimate(vc, &p);
            r.from[0] = p.x;
            r.from[1] = p.y;
            first = false;
        }
        if (follow(&r, vc, err, sizeof err)) {
            fprintf(stderr, "trajectory_module: %s\n", err);
            break;
        }
        char line[128] = "";
        if (r.done && !told) {
            vcart_pose p;
            vcart_estimate(vc, &p);
            snprintf(line, sizeof line, "route done at x %.3f m, y %.3f m", p.x, p.y);
            told = true;
        }
        if (mc_reply(c, line[0] ? line : NULL, err, sizeof err)) {
            fprintf(stderr, "trajectory_module: %s\n", err);
            break;
        }
    }
    if (rc < 0)
        fprintf(stderr, "trajectory_module: %s\n", err);
    mc_close(c);
    return rc < 0 ? 1 : 0;
}
