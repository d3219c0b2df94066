/*
 * hall_boxes.c - writes a world for the SBC example's runs: the hall
 * (worlds/hall.yaml) with N boxes at random free places and one MARIE cart
 * (cart1, at its hall pose), from a seed. examples/sbc/hall_boxes.yaml is
 * its output for seed 1 and 20 boxes.
 *
 *   hall_boxes HALL.yaml SEED N OUT.yaml
 *
 * Each box is 0.3 to 0.9 m a side, 0.6 to 1.2 m high, at a random yaw, of
 * one of the hall's materials, and kept 1 m clear of the hall's obstacles,
 * of the other boxes and of the floor's edge; none within 2.5 m of the
 * cart's start. The draws are a splitmix64 stream of SEED: the same seed
 * gives the same file on any machine. The output is the text of HALL.yaml
 * up to its `robots:` section, the boxes appended to its obstacles, then a
 * robots section of cart1 alone; the robot type `marie` is looked up as
 * for any world (docs/worlds.md: beside the world, MARIE_PATH, the data
 * folder). The file written is loaded back and checked. Exit status 0, or
 * 2 with a message.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "world.h"

#define GAP 1.0        /* m, kept free around each box */
#define KEEP_START 2.5 /* m, from the cart's start to a box's centre */
#define TRIES 10000

static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

/* Uniform in [lo, hi). */
static double uniform(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * ((double)(splitmix64(s) >> 11) * 0x1.0p-53);
}

/* The four corners of a box of half sides hx, hy at cx, cy turned by yaw. */
static void corners(double cx, double cy, double hx, double hy, double yaw, world_vec2 v[4])
{
    const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    double c = cos(yaw), s = sin(yaw);
    for (int i = 0; i < 4; i++) {
        double x = sx[i] * hx, y = sy[i] * hy;
        v[i] = (world_vec2){cx + x * c - y * s, cy + x * s + y * c};
    }
}

static int fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int fail(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "hall_boxes: ");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return 2;
}

typedef struct box {
    double cx, cy, hx, hy, yaw, top; /* m, m, m, m, rad, m */
    int material;                    /* index into the materials below */
} box;

int main(int argc, char **argv)
{
    if (argc != 5)
        return fail("usage: hall_boxes HALL.yaml SEED N OUT.yaml");
    const char *hall = argv[1], *out = argv[4];
    char *end;
    errno = 0;
    uint64_t seed = strtoull(argv[2], &end, 10);
    if (errno || *end || end == argv[2])
        return fail("SEED '%s' is not a whole number", argv[2]);
    long n = strtol(argv[3], &end, 10);
    if (*end || n < 0 || n > 200)
        return fail("N '%s' must be 0..200", argv[3]);

    char err[4096];
    world_db w;
    if (world_load(hall, &w, err, sizeof err))
        return fail("%s", err);
    int cart = world_find_robot(&w, "cart1");
    if (cart < 0)
        return fail("%s has no robot cart1", hall);
    const world_robot *c1 = &w.robots[cart];
    static const char *const materials[] = {"concrete", "steel", "wood", "paint"};
    for (size_t m = 0; m < sizeof materials / sizeof *materials; m++)
        if (world_find_material(&w, materials[m]) < 0)
            return fail("%s has no material %s", hall, materials[m]);

    box *boxes = calloc((size_t)n + 1, sizeof *boxes);
    if (!boxes)
        return fail("out of memory");
    uint64_t rng = seed;
    const world_floor *f = &w.floor;
    for (long i = 0; i < n; i++) {
        int t;
        for (t = 0; t < TRIES; t++) {
            box b;
            b.hx = uniform(&rng, 0.15, 0.45);
            b.hy = uniform(&rng, 0.15, 0.45);
            b.yaw = uniform(&rng, 0, M_PI / 2);
            b.top = uniform(&rng, 0.6, 1.2);
            b.material = (int)(splitmix64(&rng) % 4);
            double r = hypot(b.hx, b.hy) + GAP;
            b.cx = uniform(&rng, f->min.x + r, f->max.x - r);
            b.cy = uniform(&rng, f->min.y + r, f->max.y - r);
            /* The cart's start: its outline's middle, 0.3 m ahead of the axle. */
            double sx = c1->x + 0.3 * cos(c1->yaw), sy = c1->y + 0.3 * sin(c1->yaw);
            if (hypot(b.cx - sx, b.cy - sy) < KEEP_START + r - GAP)
                continue;
            world_vec2 grown[4];
            corners(b.cx, b.cy, b.hx + GAP, b.hy + GAP, b.yaw, grown);
            bool clash = false;
            for (int k = 0; k < w.nobstacles && !clash; k++)
                clash = world_polygons_overlap(grown, 4, w.obstacles[k].shape.v,
                                               w.obstacles[k].shape.n);
            for (long k = 0; k < i && !clash; k++) {
                world_vec2 other[4];
                corners(boxes[k].cx, boxes[k].cy, boxes[k].hx, boxes[k].hy, boxes[k].yaw, other);
                clash = world_polygons_overlap(grown, 4, other, 4);
            }
            if (!clash) {
                boxes[i] = b;
                break;
            }
        }
        if (t == TRIES) {
            free(boxes);
            world_free(&w);
            return fail("no free place left for box %ld of %ld", i + 1, n);
        }
    }

    /* The hall's text up to `robots:`, with a header, name and description
       of its own, then the boxes and one cart. */
    FILE *in = fopen(hall, "r");
    if (!in)
        return fail("%s: %s", hall, strerror(errno));
    FILE *o = fopen(out, "w");
    if (!o)
        return fail("%s: %s", out, strerror(errno));
    fprintf(o,
            "# The hall of worlds/hall.yaml with %ld boxes at random free places and one\n"
            "# MARIE cart, written by tests/examples/hall_boxes.c from seed %" PRIu64 ".\n"
            "# Lengths in m, angles in degrees; every field is described in docs/worlds.md.\n",
            n, seed);
    char line[4096];
    bool robots = false, header = true;
    while (fgets(line, sizeof line, in)) {
        if (header && line[0] == '#')
            continue; /* the hall's own header */
        header = false;
        if (!strncmp(line, "robots:", 7)) {
            robots = true;
            break;
        }
        if (!strncmp(line, "name:", 5))
            fprintf(o, "name: hall_boxes_%" PRIu64 "\n", seed);
        else if (!strncmp(line, "description:", 12))
            fprintf(o, "description: industrial hall with %ld random boxes\n", n);
        else
            fputs(line, o);
    }
    fclose(in);
    if (!robots) {
        fclose(o);
        return fail("%s has no top-level 'robots:' line", hall);
    }
    fprintf(
        o, "  # %ld boxes at random free places (tests/examples/hall_boxes.c, seed %" PRIu64 ").\n",
        n, seed);
    for (long i = 0; i < n; i++) {
        world_vec2 v[4];
        corners(boxes[i].cx, boxes[i].cy, boxes[i].hx, boxes[i].hy, boxes[i].yaw, v);
        fprintf(o, "  - {name: box%ld, polygon: [", i + 1);
        for (int k = 0; k < 4; k++)
            fprintf(o, "%s[%.4f, %.4f]", k ? ", " : "", v[k].x, v[k].y);
        fprintf(o, "], z: [0, %.3f], material: %s}\n", boxes[i].top, materials[boxes[i].material]);
    }
    fprintf(o, "\nrobots:\n  - {name: cart1, type: marie, pose: [%.4f, %.4f, %.4f]}\n", c1->x,
            c1->y, c1->yaw * 180 / M_PI);
    int nhall = w.nobstacles;
    world_free(&w);
    free(boxes);
    if (fclose(o))
        return fail("%s: %s", out, strerror(errno));

    world_db back;
    if (world_load(out, &back, err, sizeof err))
        return fail("%s", err);
    int ok = back.nobstacles == nhall + n && back.nrobots == 1;
    world_free(&back);
    if (!ok)
        return fail("%s: not the hall's obstacles and the boxes, or not one robot", out);
    return 0;
}
