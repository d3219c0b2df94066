/*
 * test_mesh.c - plane geometry predicates, the prism mesh builder (counts,
 * closedness, outward normals, concave caps) and the `marie check` command
 * run as a child process.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>

#include "world.h"

#define WORLDS MARIE_SOURCE_DIR "/worlds/"
#define SCRATCH MARIE_BINARY_DIR "/tests/mesh_scratch"

extern char **environ;

#define assert_near(a, b, tol)                                                          \
    do {                                                                                \
        double a_ = (a), b_ = (b);                                                      \
        if (!(fabs(a_ - b_) <= (tol)))                                                  \
            fail_msg("%s = %.17g, expected %.17g (tolerance %g)", #a, a_, b_, (double)(tol)); \
    } while (0)

/* --- geometry ------------------------------------------------------------- */

static const world_vec2 unit_ccw[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
static const world_vec2 unit_cw[4] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
/* An L: the 2 x 2 square minus its upper right 1 x 1 quarter; area 3. */
static const world_vec2 ell[6] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};

static void test_area_contains(void **state)
{
    (void)state;
    assert_near(world_polygon_area(unit_ccw, 4), 1.0, 0.0);
    assert_near(world_polygon_area(unit_cw, 4), -1.0, 0.0);
    assert_near(world_polygon_area(ell, 6), 3.0, 0.0);
    assert_true(world_polygon_contains(ell, 6, 0.5, 1.5));
    assert_true(world_polygon_contains(ell, 6, 1.5, 0.5));
    assert_false(world_polygon_contains(ell, 6, 1.5, 1.5)); /* the notch */
    assert_false(world_polygon_contains(ell, 6, -0.1, 0.5));
    assert_true(world_polygon_contains(unit_cw, 4, 0.5, 0.5));
}

static void test_self_intersection(void **state)
{
    (void)state;
    const world_vec2 bowtie[4] = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
    const world_vec2 repeated[4] = {{0, 0}, {1, 0}, {1, 0}, {0, 1}};
    const world_vec2 spike[4] = {{0, 0}, {2, 0}, {1, 0}, {1, 1}}; /* folds back on itself */
    /* Vertex (1, 0) touches the non-adjacent edge (0, 0)-(2, 0). */
    const world_vec2 touch[5] = {{0, 0}, {2, 0}, {2, 2}, {1, 0}, {0, 2}};
    assert_false(world_polygon_self_intersects(unit_ccw, 4));
    assert_false(world_polygon_self_intersects(ell, 6));
    assert_true(world_polygon_self_intersects(bowtie, 4));
    assert_true(world_polygon_self_intersects(repeated, 4));
    assert_true(world_polygon_self_intersects(spike, 4));
    assert_true(world_polygon_self_intersects(touch, 5));
}

static void test_overlap(void **state)
{
    (void)state;
    const world_vec2 right[4] = {{1, 0}, {2, 0}, {2, 1}, {1, 1}};       /* shares an edge */
    const world_vec2 shifted[4] = {{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}};
    const world_vec2 inner[4] = {{0.4, 0.4}, {0.6, 0.4}, {0.6, 0.6}, {0.4, 0.6}};
    const world_vec2 far[4] = {{5, 5}, {6, 5}, {6, 6}, {5, 6}};
    const world_vec2 notch[4] = {{1.2, 1.2}, {1.8, 1.2}, {1.8, 1.8}, {1.2, 1.8}};
    const world_vec2 cross[4] = {{0.4, -1}, {0.6, -1}, {0.6, 2}, {0.4, 2}}; /* no vertex inside */
    assert_false(world_polygons_overlap(unit_ccw, 4, right, 4));
    assert_true(world_polygons_overlap(unit_ccw, 4, unit_cw, 4)); /* identical */
    assert_true(world_polygons_overlap(unit_ccw, 4, shifted, 4));
    assert_true(world_polygons_overlap(unit_ccw, 4, inner, 4));
    assert_true(world_polygons_overlap(inner, 4, unit_ccw, 4));
    assert_true(world_polygons_overlap(unit_ccw, 4, cross, 4));
    assert_false(world_polygons_overlap(unit_ccw, 4, far, 4));
    /* Inside the L's bounding box but in its notch. */
    assert_false(world_polygons_overlap(ell, 6, notch, 4));
    assert_true(world_polygons_overlap(ell, 6, shifted, 4));
}

/* --- mesh ----------------------------------------------------------------- */

/* Signed volume by the divergence theorem: sum of a . (b x c) / 6. */
static double signed_volume(const world_mesh *m)
{
    double v = 0.0;
    for (int k = 0; k < m->ntris; k++) {
        const float *a = &m->xyz[3 * m->tri[3 * k]], *b = &m->xyz[3 * m->tri[3 * k + 1]],
                    *c = &m->xyz[3 * m->tri[3 * k + 2]];
        v += (a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) +
              a[1] * ((double)b[2] * c[0] - (double)b[0] * c[2]) +
              a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0])) / 6.0;
    }
    return v;
}

/* Index of the first vertex at the same position (vertices may be repeated). */
static int canonical(const world_mesh *m, uint32_t i)
{
    for (uint32_t j = 0; j <= i; j++)
        if (!memcmp(&m->xyz[3 * j], &m->xyz[3 * i], 3 * sizeof(float)))
            return (int)j;
    return (int)i;
}

/* Every edge is used by exactly two triangles, once in each direction. */
static void assert_watertight(const world_mesh *m)
{
    int ne = 3 * m->ntris;
    int *from = malloc(sizeof *from * (size_t)ne), *to = malloc(sizeof *to * (size_t)ne);
    assert_non_null(from);
    assert_non_null(to);
    for (int k = 0; k < m->ntris; k++)
        for (int e = 0; e < 3; e++) {
            from[3 * k + e] = canonical(m, m->tri[3 * k + e]);
            to[3 * k + e] = canonical(m, m->tri[3 * k + (e + 1) % 3]);
        }
    for (int i = 0; i < ne; i++) {
        int same = 0, opposite = 0;
        for (int j = 0; j < ne; j++) {
            same += from[j] == from[i] && to[j] == to[i];
            opposite += from[j] == to[i] && to[j] == from[i];
        }
        assert_int_equal(same, 1);
        assert_int_equal(opposite, 1);
    }
    free(from);
    free(to);
}

/* Stored normals are unit and agree with the winding (a right-hand cross product). */
static void assert_normals_match_winding(const world_mesh *m)
{
    for (int k = 0; k < m->ntris; k++) {
        const float *a = &m->xyz[3 * m->tri[3 * k]], *b = &m->xyz[3 * m->tri[3 * k + 1]],
                    *c = &m->xyz[3 * m->tri[3 * k + 2]], *n = &m->normal[3 * k];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        double len = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        assert_near(sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]), 1.0,
                    1e-6);
        assert_true(len > 0.0);
        assert_near((x[0] * n[0] + x[1] * n[1] + x[2] * n[2]) / len, 1.0, 1e-5);
    }
}

static void test_convex_counts(void **state)
{
    (void)state;
    char err[256];
    for (int n = 3; n <= 16; n++) {
        world_vec2 v[16];
        /* A regular n-gon of circumradius 2 round (1, -1). */
        for (int i = 0; i < n; i++)
            v[i] = (world_vec2){1.0 + 2.0 * cos(2 * M_PI * i / n),
                              -1.0 + 2.0 * sin(2 * M_PI * i / n)};
        world_mesh m = {0};
        assert_int_equal(world_mesh_add_prism(&m, v, n, 0.5, 2.0, 7, err, sizeof err), 0);
        assert_int_equal(m.ntris, 2 * n + 2 * (n - 2));
        assert_int_equal(m.nverts, 2 * n);
        for (int k = 0; k < m.ntris; k++)
            assert_int_equal(m.owner[k], 7);
        /* Regular n-gon area n R^2 sin(2 pi / n) / 2, times the 1.5 m height. */
        double area = 0.5 * n * 4.0 * sin(2 * M_PI / n);
        assert_near(signed_volume(&m), area * 1.5, 1e-5 * area);
        assert_watertight(&m);
        assert_normals_match_winding(&m);
        world_mesh_free(&m);
    }
}

static void test_box_normals(void **state)
{
    (void)state;
    char err[256];
    world_mesh m = {0};
    /* Given clockwise: the builder must still face every wall outwards. */
    assert_int_equal(world_mesh_add_prism(&m, unit_cw, 4, 0.0, 3.0, 0, err, sizeof err), 0);
    assert_near(signed_volume(&m), 3.0, 1e-6);
    int up = 0, down = 0;
    for (int k = 0; k < m.ntris; k++) {
        const float *n = &m.normal[3 * k];
        /* The centroid of each face lies on the side its normal points to. */
        double cx = 0, cy = 0, cz = 0;
        for (int e = 0; e < 3; e++) {
            cx += m.xyz[3 * m.tri[3 * k + e]] / 3.0;
            cy += m.xyz[3 * m.tri[3 * k + e] + 1] / 3.0;
            cz += m.xyz[3 * m.tri[3 * k + e] + 2] / 3.0;
        }
        assert_true((cx - 0.5) * n[0] + (cy - 0.5) * n[1] + (cz - 1.5) * n[2] > 0.0);
        up += n[2] == 1.0f;
        down += n[2] == -1.0f;
    }
    assert_int_equal(up, 2);
    assert_int_equal(down, 2);
    world_mesh_free(&m);
}

static void test_concave(void **state)
{
    (void)state;
    char err[256];
    world_mesh m = {0};
    assert_int_equal(world_mesh_add_prism(&m, ell, 6, 0.2, 2.2, 3, err, sizeof err), 0);
    assert_int_equal(m.ntris, 2 * 6 + 2 * 4);
    assert_near(signed_volume(&m), 3.0 * 2.0, 1e-5);
    assert_watertight(&m);
    assert_normals_match_winding(&m);
    /* Cap triangles cover the L and nothing else (not its convex hull). */
    double top_area = 0.0;
    for (int k = 0; k < m.ntris; k++) {
        if (m.normal[3 * k + 2] != 1.0f)
            continue;
        const float *a = &m.xyz[3 * m.tri[3 * k]], *b = &m.xyz[3 * m.tri[3 * k + 1]],
                    *c = &m.xyz[3 * m.tri[3 * k + 2]];
        top_area += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
        assert_true(world_polygon_contains(ell, 6, (a[0] + b[0] + c[0]) / 3.0,
                                         (a[1] + b[1] + c[1]) / 3.0));
        assert_near(a[2], 2.2, 1e-6);
    }
    assert_near(top_area, 3.0, 1e-6);
    world_mesh_free(&m);
}

static void test_collinear_and_append(void **state)
{
    (void)state;
    char err[256];
    /* A rectangle with an extra vertex in the middle of its bottom edge. */
    const world_vec2 five[5] = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {0, 1}};
    world_mesh m = {0};
    assert_int_equal(world_mesh_add_prism(&m, five, 5, 0.0, 1.0, 0, err, sizeof err), 0);
    assert_int_equal(world_mesh_add_prism(&m, ell, 6, 5.0, 6.0, 1, err, sizeof err), 0);
    assert_int_equal(m.ntris, (10 + 6) + (12 + 8));
    assert_int_equal(m.nverts, 10 + 12);
    assert_near(signed_volume(&m), 2.0 + 3.0, 1e-5);
    assert_watertight(&m);
    assert_normals_match_winding(&m);
    int owner1 = 0;
    for (int k = 0; k < m.ntris; k++)
        owner1 += m.owner[k] == 1;
    assert_int_equal(owner1, 20);
    world_mesh_free(&m);
    assert_null(m.tri);
}

static void test_prism_errors(void **state)
{
    (void)state;
    char err[256];
    world_mesh m = {0};
    const world_vec2 bowtie[4] = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
    const world_vec2 bad[3] = {{0, 0}, {NAN, 0}, {0, 1}};
    assert_int_equal(world_mesh_add_prism(&m, unit_ccw, 2, 0, 1, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "3 vertices"));
    assert_int_equal(world_mesh_add_prism(&m, unit_ccw, 4, 1, 1, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "bottom < top"));
    assert_int_equal(world_mesh_add_prism(&m, unit_ccw, 4, 0, INFINITY, 0, err, sizeof err), -1);
    assert_int_equal(world_mesh_add_prism(&m, bad, 3, 0, 1, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "finite"));
    assert_int_equal(world_mesh_add_prism(&m, bowtie, 4, 0, 1, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "self-intersecting"));
    assert_int_equal(m.ntris, 0);
    world_mesh_free(&m);
}

static void test_world_mesh(void **state)
{
    (void)state;
    char err[1024];
    world_db w;
    assert_int_equal(world_load(WORLDS "hall.yaml", &w, err, sizeof err), 0);
    world_mesh m;
    assert_int_equal(world_mesh_world(&w, &m, err, sizeof err), 0);
    int expect = 0;
    double volume = 0.0;
    for (int i = 0; i < w.nobstacles; i++) {
        const world_obstacle *o = &w.obstacles[i];
        expect += 2 * o->shape.n + 2 * (o->shape.n - 2);
        volume += world_polygon_area(o->shape.v, o->shape.n) * (o->z_top - o->z_bottom);
    }
    assert_int_equal(m.ntris, expect);
    assert_int_equal(m.ntris, 260);
    assert_near(signed_volume(&m), volume, 1e-4 * volume);
    /* Every triangle's owner is the obstacle whose heights it lies between. */
    for (int k = 0; k < m.ntris; k++) {
        assert_true(m.owner[k] >= 0 && m.owner[k] < w.nobstacles);
        const world_obstacle *o = &w.obstacles[m.owner[k]];
        for (int e = 0; e < 3; e++) {
            float z = m.xyz[3 * m.tri[3 * k + e] + 2];
            assert_true(z == (float)o->z_bottom || z == (float)o->z_top);
        }
    }
    world_mesh_free(&m);
    world_free(&w);
}

/* --- marie check ---------------------------------------------------------- */

/* Runs MARIE_EXE with args, stdout and stderr into files; returns the exit status. */
static int run_marie(char *const args[], const char *out, const char *errf)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, errf, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid;
    int rc = posix_spawn(&pid, MARIE_EXE, &fa, NULL, args, environ);
    posix_spawn_file_actions_destroy(&fa);
    assert_int_equal(rc, 0);
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    return WEXITSTATUS(status);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    char *buf = calloc(1, 1 << 16);
    assert_non_null(buf);
    size_t n = fread(buf, 1, (1 << 16) - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static void test_cli(void **state)
{
    (void)state;
    mkdir(SCRATCH, 0755);
    const char *out = SCRATCH "/out.txt", *errf = SCRATCH "/err.txt";

    char *ok[] = {"marie", "check", WORLDS "hall.yaml", NULL};
    assert_int_equal(run_marie(ok, out, errf), 0);
    char *text = slurp(out);
    assert_non_null(strstr(text, "world: hall"));
    assert_non_null(strstr(text, "obstacles: 21"));
    assert_non_null(strstr(text, "triangles: 260"));
    assert_non_null(strstr(text, "robots: 2"));
    assert_non_null(strstr(text, "24 sonar"));
    free(text);

    char *help[] = {"marie", "check", "--help", NULL};
    assert_int_equal(run_marie(help, out, errf), 0);
    text = slurp(out);
    assert_non_null(strstr(text, "usage: marie check"));
    free(text);
    char *none[] = {"marie", "check", NULL};
    assert_int_equal(run_marie(none, out, errf), 2);

    /* A copy of the hall, outside worlds/, with pillar1 upside down. */
    char *hall = slurp(WORLDS "hall.yaml");
    char *p = strstr(hall, "{name: pillar1");
    assert_non_null(p);
    char *z = strstr(p, "z: [0, 3]");
    assert_non_null(z);
    memcpy(z, "z: [3, 0]", 9);
    int line = 1, col = 1;
    for (char *c = hall; c < z + 3; c++) {
        col = *c == '\n' ? 1 : col + 1;
        line += *c == '\n';
    }
    const char *broken = SCRATCH "/hall_broken.yaml";
    FILE *f = fopen(broken, "wb");
    assert_non_null(f);
    fputs(hall, f);
    fclose(f);
    free(hall);
    char *bad[] = {"marie", "check", (char *)broken, NULL};
    assert_int_equal(run_marie(bad, out, errf), 2);
    text = slurp(errf);
    char expect[1200];
    snprintf(expect, sizeof expect, "%s:%d:%d: ", broken, line, col);
    print_message("%s", text);
    assert_true(strncmp(text, expect, strlen(expect)) == 0);
    assert_non_null(strstr(text, "pillar1"));
    free(text);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_area_contains),
        cmocka_unit_test(test_self_intersection),
        cmocka_unit_test(test_overlap),
        cmocka_unit_test(test_convex_counts),
        cmocka_unit_test(test_box_normals),
        cmocka_unit_test(test_concave),
        cmocka_unit_test(test_collinear_and_append),
        cmocka_unit_test(test_prism_errors),
        cmocka_unit_test(test_world_mesh),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
