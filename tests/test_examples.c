/*
 * test_examples.c - what the example controllers' runs must show, read from
 * their log.csv and events.csv (tests/examples/run.sh runs them with an
 * installed marie, then this program on the folder of their outputs):
 *
 *   test_examples OUT
 *
 * OUT/trajectory, OUT/pmc_direct, OUT/sbc1 .. OUT/sbc3 (seeds 1 to 3),
 * OUT/sbc1_again (seed 1 once more), OUT/sbc_off (seed 1, avoidance off) and
 * OUT/sbc_dropout (seed 1, the ring's five forward transducers dropped out)
 * are output folders of `marie run`; OUT/hall_boxes_S.yaml the world of seed
 * S. Ground truth is log.csv's x, y, theta (the robot frame: the rear axle's
 * midpoint); every figure is printed, pass or fail.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "world.h"

#define SBC_SEEDS 3
#define WAYPOINT_MISS 0.05  /* m, the trajectory example's target */
#define SBC_MIN_DISTANCE 20 /* m the cart must have driven in each SBC run */

static const char *out_dir;

/* --- files ------------------------------------------------------------------ */

static char *slurp(const char *dir, const char *name, size_t *len)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", out_dir, dir);
    size_t n = strlen(path);
    snprintf(path + n, sizeof path - n, "/%s", name);
    FILE *f = fopen(path, "rb");
    if (!f) {
        print_error("cannot open %s\n", path);
        return NULL;
    }
    size_t cap = 1 << 16, used = 0;
    char *buf = malloc(cap);
    while (buf) {
        used += fread(buf + used, 1, cap - used - 1, f);
        if (used < cap - 1)
            break;
        char *b = realloc(buf, cap *= 2);
        if (!b)
            free(buf);
        buf = b;
    }
    fclose(f);
    if (buf)
        buf[used] = '\0';
    if (len)
        *len = used;
    return buf;
}

/* One row of events.csv: t, robot, event, detail (unquoted). */
typedef struct event {
    double t;
    char kind[64];
    char detail[1024];
} event;

/* The events of a run, in order; *n of them. */
static event *read_events(const char *dir, int *n)
{
    char *text = slurp(dir, "events.csv", NULL);
    if (!text)
        return NULL;
    int cap = 64;
    event *ev = malloc(sizeof *ev * (size_t)cap);
    *n = 0;
    char *line = strchr(text, '\n'); /* after the header */
    while (ev && line && *++line) {
        char *end = strchr(line, '\n');
        if (*n == cap) {
            event *e = realloc(ev, sizeof *ev * (size_t)(cap *= 2));
            if (!e) {
                free(ev);
                ev = NULL;
                break;
            }
            ev = e;
        }
        event *e = &ev[*n];
        memset(e, 0, sizeof *e);
        e->t = strtod(line, &line);
        /* the robot, then the kind: plain fields */
        char *c1 = strchr(line + 1, ','), *c2 = c1 ? strchr(c1 + 1, ',') : NULL;
        if (!c1 || !c2)
            break;
        snprintf(e->kind, sizeof e->kind, "%.*s", (int)(c2 - c1 - 1), c1 + 1);
        /* the detail, quoted when it holds a comma or a quote */
        char *p = c2 + 1;
        size_t k = 0;
        if (*p == '"') {
            /* a quoted field ends at a lone quote; "" is a quote */
            for (p++; *p && !(p[0] == '"' && p[1] != '"'); p++) {
                if (p[0] == '"')
                    p++;
                if (k + 1 < sizeof e->detail)
                    e->detail[k++] = *p;
            }
            end = strchr(p, '\n');
        } else {
            for (; *p && *p != '\n'; p++)
                if (k + 1 < sizeof e->detail)
                    e->detail[k++] = *p;
        }
        e->detail[k] = '\0';
        (*n)++;
        line = end;
    }
    free(text);
    return ev;
}

static int count_kind(const event *ev, int n, const char *kind)
{
    int c = 0;
    for (int i = 0; i < n; i++)
        c += !strcmp(ev[i].kind, kind);
    return c;
}

static int count_detail(const event *ev, int n, const char *kind, const char *words)
{
    int c = 0;
    for (int i = 0; i < n; i++)
        c += !strcmp(ev[i].kind, kind) && strstr(ev[i].detail, words) != NULL;
    return c;
}

/* The true poses of log.csv (one robot): t, x, y, theta per row. */
typedef struct pose {
    double t, x, y, theta;
} pose;

static pose *read_truth(const char *dir, int *n)
{
    char *text = slurp(dir, "log.csv", NULL);
    if (!text)
        return NULL;
    if (strncmp(text, "t,robot,x,y,theta,", 18)) {
        print_error("%s/log.csv: not the columns t, robot, x, y, theta first\n", dir);
        free(text);
        return NULL;
    }
    int cap = 1024;
    pose *p = malloc(sizeof *p * (size_t)cap);
    *n = 0;
    char *line = strchr(text, '\n');
    while (p && line && *++line) {
        if (*n == cap) {
            pose *q = realloc(p, sizeof *p * (size_t)(cap *= 2));
            if (!q) {
                free(p);
                p = NULL;
                break;
            }
            p = q;
        }
        char *s = line;
        pose *r = &p[*n];
        r->t = strtod(s, &s);
        s = strchr(s + 1, ','); /* past the robot's name */
        if (!s)
            break;
        r->x = strtod(s + 1, &s);
        r->y = strtod(s + 1, &s);
        r->theta = strtod(s + 1, &s);
        (*n)++;
        line = strchr(s, '\n');
    }
    free(text);
    return p;
}

/* --- geometry ----------------------------------------------------------------- */

static double point_segment(double px, double py, world_vec2 a, world_vec2 b)
{
    double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    double u = l2 > 0 ? ((px - a.x) * dx + (py - a.y) * dy) / l2 : 0;
    u = u < 0 ? 0 : u > 1 ? 1 : u;
    return hypot(a.x + u * dx - px, a.y + u * dy - py);
}

/* Distance between two polygons, 0 when they overlap or touch. */
static double polygon_distance(const world_vec2 *a, int na, const world_vec2 *b, int nb)
{
    if (world_polygons_overlap(a, na, b, nb))
        return 0;
    double d = INFINITY;
    for (int i = 0; i < na; i++)
        for (int j = 0; j < nb; j++) {
            d = fmin(d, point_segment(a[i].x, a[i].y, b[j], b[(j + 1) % nb]));
            d = fmin(d, point_segment(b[j].x, b[j].y, a[i], a[(i + 1) % na]));
        }
    return d;
}

/* --- trajectory ----------------------------------------------------------- */

/* Each waypoint of the route passed within WAYPOINT_MISS on ground truth,
   in the route's order. */
static void trajectory_passes_every_waypoint(void **state)
{
    (void)state;
    int nev, np;
    event *ev = read_events("trajectory", &nev);
    pose *p = read_truth("trajectory", &np);
    assert_non_null(ev);
    assert_non_null(p);
    assert_true(np > 1);
    /* The route as the plugin read it: "route of N waypoints (m): x y; x y; ..." */
    const char *route = NULL;
    for (int i = 0; i < nev && !route; i++)
        if (!strcmp(ev[i].kind, "trajectory") && !strncmp(ev[i].detail, "route of ", 9))
            route = ev[i].detail;
    assert_non_null(route);
    int nw = atoi(route + 9);
    assert_in_range(nw, 1, 1000);
    const char *s = strchr(route, ':');
    assert_non_null(s);
    double worst = 0;
    int last = -1;
    for (int w = 0; w < nw; w++) {
        char *e;
        double wx = strtod(s + 1, &e), wy = strtod(e, &e);
        assert_true(e > s + 1);
        s = e;
        if (*s == ';')
            s++;
        double best = INFINITY;
        int at = -1;
        for (int i = 0; i + 1 < np; i++) {
            double d = point_segment(wx, wy, (world_vec2){p[i].x, p[i].y},
                                     (world_vec2){p[i + 1].x, p[i + 1].y});
            if (d < best) {
                best = d;
                at = i;
            }
        }
        printf("trajectory: waypoint %d (%.3f, %.3f) m: closest %.4f m at t = %.2f s\n", w + 1, wx,
               wy, best, p[at].t);
        worst = fmax(worst, best);
        assert_true(best <= WAYPOINT_MISS);
        assert_true(at >= last); /* in the route's order */
        last = at;
    }
    printf("trajectory: worst miss %.4f m (target %.2f m)\n", worst, WAYPOINT_MISS);
    assert_int_equal(count_detail(ev, nev, "trajectory", "route complete"), 1);
    assert_int_equal(count_detail(ev, nev, "trajectory", "missed"), 0);
    assert_int_equal(count_kind(ev, nev, "bumper"), 0);
    free(ev);
    free(p);
}

/* --- sbc ---------------------------------------------------------------------- */

/* The closest the cart's outline came to an obstacle of its height (m), on
   ground truth, and the path length it drove (m). */
static void sbc_figures(const char *dir, const world_db *w, double *clearance, double *driven,
                        double *at)
{
    int np;
    pose *p = read_truth(dir, &np);
    assert_non_null(p);
    assert_true(np > 1);
    const world_robot_type *t = &w->types[w->robots[0].type];
    const world_polygon *sh = &t->shape;
    world_vec2 *out = malloc(sizeof *out * (size_t)sh->n);
    assert_non_null(out);
    /* Each obstacle's bounding box, to skip the far ones. */
    double(*box)[4] = malloc(sizeof *box * (size_t)(w->nobstacles + 1));
    assert_non_null(box);
    for (int k = 0; k < w->nobstacles; k++) {
        const world_polygon *o = &w->obstacles[k].shape;
        box[k][0] = box[k][2] = INFINITY;
        box[k][1] = box[k][3] = -INFINITY;
        for (int j = 0; j < o->n; j++) {
            box[k][0] = fmin(box[k][0], o->v[j].x);
            box[k][1] = fmax(box[k][1], o->v[j].x);
            box[k][2] = fmin(box[k][2], o->v[j].y);
            box[k][3] = fmax(box[k][3], o->v[j].y);
        }
    }
    *clearance = INFINITY;
    *driven = 0;
    for (int i = 0; i < np; i++) {
        if (i)
            *driven += hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
        double c = cos(p[i].theta), s = sin(p[i].theta);
        double bx0 = INFINITY, bx1 = -INFINITY, by0 = INFINITY, by1 = -INFINITY;
        for (int j = 0; j < sh->n; j++) {
            out[j] = (world_vec2){p[i].x + sh->v[j].x * c - sh->v[j].y * s,
                                  p[i].y + sh->v[j].x * s + sh->v[j].y * c};
            bx0 = fmin(bx0, out[j].x), bx1 = fmax(bx1, out[j].x);
            by0 = fmin(by0, out[j].y), by1 = fmax(by1, out[j].y);
        }
        for (int k = 0; k < w->nobstacles; k++) {
            const world_obstacle *o = &w->obstacles[k];
            if (o->z_top <= t->shape_bottom || o->z_bottom >= t->shape_top)
                continue; /* above or below the chassis */
            double gap = fmax(fmax(box[k][0] - bx1, bx0 - box[k][1]),
                              fmax(box[k][2] - by1, by0 - box[k][3]));
            if (gap >= *clearance)
                continue;
            double d = polygon_distance(out, sh->n, o->shape.v, o->shape.n);
            if (d < *clearance) {
                *clearance = d;
                *at = p[i].t;
            }
        }
    }
    free(box);
    free(out);
    free(p);
}

/* Each seed: two minutes among the boxes without a contact, driving. */
static void sbc_never_touches(void **state)
{
    (void)state;
    for (int seed = 1; seed <= SBC_SEEDS; seed++) {
        char dir[32], path[4096], err[4096];
        snprintf(dir, sizeof dir, "sbc%d", seed);
        snprintf(path, sizeof path, "%s/hall_boxes_%d.yaml", out_dir, seed);
        world_db w;
        if (world_load(path, &w, err, sizeof err))
            fail_msg("%s", err);
        int nev;
        event *ev = read_events(dir, &nev);
        assert_non_null(ev);
        double clearance, driven, at = 0;
        sbc_figures(dir, &w, &clearance, &driven, &at);
        int bumpers = count_kind(ev, nev, "bumper");
        printf("sbc seed %d: %d bumper events, closest %.3f m (t = %.2f s), drove %.1f m, "
               "blocked %d times\n",
               seed, bumpers, clearance, at, driven, count_detail(ev, nev, "sbc", "blocked"));
        assert_int_equal(bumpers, 0);
        assert_int_equal(count_detail(ev, nev, "sbc", "stopped for good"), 0);
        assert_true(clearance > 0);
        assert_true(driven >= SBC_MIN_DISTANCE);
        free(ev);
        world_free(&w);
    }
}

/* The same cart, world, seed and wander with the SBC off runs into something. */
static void sbc_off_hits_something(void **state)
{
    (void)state;
    int nev;
    event *ev = read_events("sbc_off", &nev);
    assert_non_null(ev);
    int bumpers = count_kind(ev, nev, "bumper");
    for (int i = 0; i < nev; i++)
        if (!strcmp(ev[i].kind, "bumper")) {
            printf("sbc off, seed 1: %d bumper events, the first at t = %.2f s: %s\n", bumpers,
                   ev[i].t, ev[i].detail);
            break;
        }
    assert_true(bumpers >= 1);
    free(ev);
}

/* Seed 1 with the five forward transducers dropped out (docs/faults.md):
   the SBC sees what is ahead late, by the side transducers only, and comes
   closer to the boxes than with the whole ring. */
static void sbc_dropout_comes_closer(void **state)
{
    (void)state;
    char path[4096], err[4096];
    snprintf(path, sizeof path, "%s/hall_boxes_1.yaml", out_dir);
    world_db w;
    if (world_load(path, &w, err, sizeof err))
        fail_msg("%s", err);
    double whole, dropped, driven, at = 0, at_dropped = 0;
    sbc_figures("sbc1", &w, &whole, &driven, &at);
    sbc_figures("sbc_dropout", &w, &dropped, &driven, &at_dropped);
    int nev;
    event *ev = read_events("sbc_dropout", &nev);
    assert_non_null(ev);
    printf("sbc seed 1, forward sonars dropped: closest %.3f m (t = %.2f s), %d bumper "
           "events, %d fault events; whole ring: closest %.3f m\n", dropped, at_dropped,
           count_kind(ev, nev, "bumper"), count_kind(ev, nev, "fault"), whole);
    assert_int_equal(count_kind(ev, nev, "fault"), 5);
    assert_true(dropped < whole);
    free(ev);
    world_free(&w);
}

/* Runs of one seed give the same bytes. */
static void sbc_same_seed_same_bytes(void **state)
{
    (void)state;
    static const char *const files[] = {"log.csv", "events.csv"};
    for (int i = 0; i < 2; i++) {
        size_t na, nb;
        char *a = slurp("sbc1", files[i], &na), *b = slurp("sbc1_again", files[i], &nb);
        assert_non_null(a);
        assert_non_null(b);
        printf("sbc seed 1 twice: %s %zu and %zu bytes, %s\n", files[i], na, nb,
               na == nb && !memcmp(a, b, na) ? "identical" : "DIFFERENT");
        assert_true(na == nb && !memcmp(a, b, na));
        free(a);
        free(b);
    }
}

/* --- pmc_direct ----------------------------------------------------------- */

/* Every axis lands on its target counts, after each move and at the end,
   as the board's actual position (RDRP) reads them. */
static void pmc_direct_lands_exactly(void **state)
{
    (void)state;
    int nev;
    event *ev = read_events("pmc_direct", &nev);
    assert_non_null(ev);
    int landed = 0, moving = 0;
    const char *final = NULL;
    for (int i = 0; i < nev; i++) {
        if (strcmp(ev[i].kind, "pmc_direct"))
            continue;
        const char *d = ev[i].detail, *l = strstr(d, " landed at ");
        /* "move N of M started: AXIS A -> B ticks at V ticks/s; AXIS ..." */
        if (!strncmp(d, "move ", 5) && strstr(d, " started: "))
            for (const char *a = d; (a = strstr(a, " -> ")); a += 4)
                moving++;
        if (l) {
            long pos, target;
            assert_int_equal(sscanf(l, " landed at %ld ticks, target %ld", &pos, &target), 2);
            printf("pmc_direct: %.*s: %ld ticks, target %ld\n", (int)(l - d), d, pos, target);
            assert_int_equal(pos, target);
            landed++;
        }
        if (strstr(d, " gave up at "))
            fail_msg("pmc_direct: %s", d);
        if (!strncmp(d, "final: ", 7))
            final = d + 7;
    }
    /* every axis of every move landed */
    assert_true(moving >= 1);
    assert_int_equal(landed, moving);
    assert_int_equal(count_detail(ev, nev, "pmc_direct", "moves done"), 1);
    /* "left drive P ticks (target T); right drive ...; steering ..." */
    assert_non_null(final);
    printf("pmc_direct: final %s\n", final);
    static const char *const axes[] = {"left drive ", "right drive ", "steering "};
    for (int a = 0; a < 3; a++) {
        const char *s = strstr(final, axes[a]);
        assert_non_null(s);
        long pos, target;
        assert_int_equal(sscanf(s + strlen(axes[a]), "%ld ticks (target %ld)", &pos, &target), 2);
        assert_int_equal(pos, target);
    }
    assert_int_equal(count_kind(ev, nev, "following_error"), 0);
    free(ev);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_examples OUT (the folder of tests/examples/run.sh)\n");
        return 2;
    }
    out_dir = argv[1];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(trajectory_passes_every_waypoint),
        cmocka_unit_test(sbc_never_touches),
        cmocka_unit_test(sbc_off_hits_something),
        cmocka_unit_test(sbc_dropout_comes_closer),
        cmocka_unit_test(sbc_same_seed_same_bytes),
        cmocka_unit_test(pmc_direct_lands_exactly),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
