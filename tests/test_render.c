/*
 * test_render.c - the renderer through its public API, with the real GL
 * backends (OSMesa and EGL on llvmpipe), the real sensors and libpng:
 * golden images of each view, pixels and projections computed by hand,
 * PNG encoding and decoding, the image diff, frame sequences, and the
 * `marie render` and `marie diff` commands run as child processes.
 *
 * MARIE_REGEN_GOLDEN=1 ./test_render rewrites tests/golden/render_*.png
 * from the current build instead of comparing against them.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <jansson.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "render.h"
#include "sensors.h"
#include "world.h"

#define FIXTURE MARIE_SOURCE_DIR "/tests/fixtures/render_world.yaml"
#define GOLDEN_DIR MARIE_SOURCE_DIR "/tests/golden"

/* What every test shares: the fixture world, its sensors sampled once at t = 0 with seed 1. */
static world_db world;
static sensors_scene *scene;
static sensors_sim *sens;
static render_robot_state states[2];
static char tmpdir[64];
static bool regen;

static int setup(void **state)
{
    (void)state;
    char err[1024];
    if (world_load(FIXTURE, &world, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    if (world.nrobots != 2)
        return -1;
    scene = sensors_scene_create(&world, err, sizeof err);
    sens = scene ? sensors_sim_create(&world, scene, 1, err, sizeof err) : NULL;
    if (!sens) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    sensors_sample_all(sens, 0.0);
    for (int i = 0; i < world.nrobots; i++)
        states[i] = render_robot_state_at_rest(&world, i);
    snprintf(tmpdir, sizeof tmpdir, "render_test_XXXXXX");
    if (!mkdtemp(tmpdir))
        return -1;
    const char *g = getenv("MARIE_REGEN_GOLDEN");
    regen = g && !strcmp(g, "1");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    int rc = system(cmd);
    sensors_sim_destroy(sens);
    sensors_scene_destroy(scene);
    world_free(&world);
    return rc;
}

/* --- helpers ------------------------------------------------------------------ */

static render_frame frame(void)
{
    return (render_frame){.t = 0.0, .nrobots = world.nrobots, .robots = states, .sensors = sens};
}

static bool backend_ok(render_gl g)
{
    char err[512];
    if (render_gl_available(g, err, sizeof err))
        return true;
    print_message("backend %s not available here: %s\n", render_gl_name(g), err);
    return false;
}

static render_gl first_backend(void)
{
    char err[512];
    return render_gl_available(RENDER_GL_OSMESA, err, sizeof err) ? RENDER_GL_OSMESA : RENDER_GL_EGL;
}

static render_context *context(const world_db *w, render_gl g, int width, int height)
{
    char err[1024];
    render_def d = render_default_def();
    d.gl = g;
    d.width = width;
    d.height = height;
    render_context *rc = render_create(w, &d, err, sizeof err);
    if (!rc)
        fail_msg("render_create (%s): %s", render_gl_name(g), err);
    return rc;
}

/* Renders one view of the shared frame into a fresh image. */
static render_image draw(render_context *rc, const render_view *v, const render_frame *f, int w,
                         int h)
{
    char err[1024];
    render_image im;
    assert_int_equal(render_image_alloc(&im, w, h, err, sizeof err), 0);
    if (render_draw(rc, v, f, &im, err, sizeof err))
        fail_msg("render_draw: %s", err);
    return im;
}

static void golden_path(char *out, size_t n, render_view_kind k)
{
    snprintf(out, n, "%s/render_%s.png", GOLDEN_DIR, render_view_name(k));
}

static void path_in_tmp(char *out, size_t n, const char *name)
{
    snprintf(out, n, "%s/%s", tmpdir, name);
}

static uint8_t ch(uint32_t p, int shift)
{
    return (uint8_t)(p >> shift);
}

static void assert_rgb(uint32_t p, int r, int g, int b)
{
    if (ch(p, 16) != r || ch(p, 8) != g || ch(p, 0) != b)
        fail_msg("pixel is %d,%d,%d, expected %d,%d,%d", ch(p, 16), ch(p, 8), ch(p, 0), r, g, b);
}

/* sRGB encoding of a linear value, as IEC 61966-2-1 defines it. */
static int srgb(double c)
{
    double s = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
    return (int)lrint(255.0 * s);
}

/* The plan view of the fixture: floor 10 m x 8 m, margin 0.5 m, at 640 x 480. */
static const double plan_scale = 480.0 / 9.0; /* min(640 / 11, 480 / 9) px per m */

static void plan_pixel(double x, double y, int *px, int *py)
{
    *px = (int)floor(320.0 + (x - 5.0) * plan_scale);
    *py = (int)floor(240.0 - (y - 4.0) * plan_scale);
}

/* Runs a shell command line; its exit status, stdout and stderr into files of tmpdir. */
static int run(const char *args, char *out, size_t outlen)
{
    char cmd[4096], opath[128], epath[128];
    path_in_tmp(opath, sizeof opath, "stdout.txt");
    path_in_tmp(epath, sizeof epath, "stderr.txt");
    snprintf(cmd, sizeof cmd, "%s > '%s' 2> '%s'", args, opath, epath);
    int st = system(cmd);
    assert_true(WIFEXITED(st));
    out[0] = '\0';
    size_t used = 0;
    const char *paths[2] = {opath, epath};
    for (int k = 0; k < 2; k++) {
        FILE *f = fopen(paths[k], "r");
        assert_non_null(f);
        used += fread(out + used, 1, outlen - 1 - used, f);
        out[used] = '\0';
        fclose(f);
    }
    return WEXITSTATUS(st);
}

/* The whole content of a file (malloc'ed), its length in *len. */
static unsigned char *read_bytes(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *len = (size_t)n;
    return buf;
}

static bool same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    bool same = fa && fb;
    while (same) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb)
            same = false;
        if (ca == EOF || cb == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* --- golden images -------------------------------------------------------------- */

/* Each view, with each backend present, against its golden image, pixel for pixel. */
static void test_views_match_goldens(void **state)
{
    (void)state;
    char err[1024], path[512];
    int tested = 0;
    for (int g = 0; g < RENDER_GL_BACKENDS; g++) {
        if (!backend_ok((render_gl)g))
            continue;
        render_context *rc = context(&world, (render_gl)g, 640, 480);
        for (int k = 0; k < RENDER_VIEWS; k++) {
            render_view v = render_default_view(&world, (render_view_kind)k);
            render_frame f = frame();
            render_image im = draw(rc, &v, &f, 640, 480);
            golden_path(path, sizeof path, (render_view_kind)k);
            if (regen && tested == 0) {
                /* The encoding of `marie render`, so that its output can be compared
                   byte for byte. */
                render_png_def pd = render_png_default_def();
                assert_int_equal(render_png_write(path, &im, &pd, err, sizeof err), 0);
                print_message("wrote %s\n", path);
            } else {
                render_image gold;
                if (render_png_read(path, &gold, err, sizeof err))
                    fail_msg("%s (run with MARIE_REGEN_GOLDEN=1 to create the goldens)", err);
                render_diff_result r;
                render_diff_def dd = render_diff_default_def();
                assert_int_equal(render_diff(&im, &gold, &dd, &r, NULL, err, sizeof err), 0);
                if (!r.pass)
                    fail_msg("%s view, %s: %ld pixels differ from %s (largest %d, PSNR %.1f dB)",
                             render_view_name((render_view_kind)k), render_gl_name((render_gl)g),
                             r.differing, path, r.max_diff, r.psnr);
                render_image_free(&gold);
            }
            render_image_free(&im);
        }
        render_destroy(rc);
        tested++;
    }
    assert_true(tested >= 1);
}

/* Moving the pillar by 0.5 m east fails the diff, and only pixels of the old and new pillar change. */
static void test_moved_obstacle_fails(void **state)
{
    (void)state;
    char err[1024], path[512];
    int pillar = -1;
    for (int i = 0; i < world.nobstacles; i++)
        if (!strcmp(world.obstacles[i].name, "pillar"))
            pillar = i;
    assert_true(pillar >= 0);
    world_polygon *p = &world.obstacles[pillar].shape;
    for (int k = 0; k < p->n; k++)
        p->v[k].x += 0.5;
    render_context *rc = context(&world, first_backend(), 640, 480);
    for (int k = 0; k < p->n; k++)
        p->v[k].x -= 0.5;
    render_view v = render_default_view(&world, RENDER_VIEW_TOP);
    render_frame f = frame();
    render_image im = draw(rc, &v, &f, 640, 480), gold, d;
    golden_path(path, sizeof path, RENDER_VIEW_TOP);
    assert_int_equal(render_png_read(path, &gold, err, sizeof err), 0);
    render_diff_result r;
    render_diff_def dd = render_diff_default_def();
    assert_int_equal(render_diff(&im, &gold, &dd, &r, &d, err, sizeof err), 0);
    assert_true(r.same_size);
    assert_false(r.pass);
    /* The pillar's cap covers about 0.5 m x 0.5 m = 27 x 27 px; its old and
       new places both change. */
    assert_true(r.differing > 27 * 27);
    /* Every changed pixel lies in the union of the old and new pillar, x 6..7 m, y 3..3.5 m. */
    int x0, y0, x1, y1;
    plan_pixel(6.0, 3.5, &x0, &y0);
    plan_pixel(7.0, 3.0, &x1, &y1);
    for (int y = 0; y < d.height; y++)
        for (int x = 0; x < d.width; x++)
            if (ch(render_image_pixel(&d, x, y), 16) >= 128 && ch(render_image_pixel(&d, x, y), 8) == 0)
                if (x < x0 - 1 || x > x1 + 1 || y < y0 - 1 || y > y1 + 1)
                    fail_msg("pixel %d,%d changed, outside the pillar's %d..%d x %d..%d", x, y, x0,
                             x1, y0, y1);
    render_image_free(&d);
    render_image_free(&gold);
    render_image_free(&im);
    render_destroy(rc);
}

/* Two contexts drawing the same scene give the same PNG bytes; so do the two backends. */
static void test_renders_byte_identical(void **state)
{
    (void)state;
    char err[512];
    unsigned char *png[3] = {NULL, NULL, NULL};
    size_t size[3] = {0, 0, 0};
    int n = 0;
    render_png_def pd = render_png_default_def();
    for (int i = 0; i < 3; i++) {
        render_gl g = i < 2 ? first_backend() : RENDER_GL_EGL;
        if (i == 2 && (first_backend() == RENDER_GL_EGL || !backend_ok(RENDER_GL_EGL)))
            break;
        render_context *rc = context(&world, g, 640, 480);
        render_view v = render_default_view(&world, RENDER_VIEW_FIXED);
        render_frame f = frame();
        render_image im = draw(rc, &v, &f, 640, 480);
        assert_int_equal(render_png_encode(&im, &pd, &png[i], &size[i], err, sizeof err), 0);
        render_image_free(&im);
        render_destroy(rc);
        n++;
    }
    for (int i = 1; i < n; i++) {
        assert_int_equal(size[i], size[0]);
        assert_memory_equal(png[i], png[0], size[0]);
    }
    for (int i = 0; i < n; i++)
        free(png[i]);
}

/* --- geometry computed by hand -------------------------------------------------- */

/* The plan view: scale, centre, and the colours of floor, region, grid, cap and background. */
static void test_plan_view_pixels(void **state)
{
    (void)state;
    render_context *rc = context(&world, first_backend(), 640, 480);
    render_view v = render_default_view(&world, RENDER_VIEW_TOP);
    v.sensors = false;
    v.overlay = false;
    render_frame f = frame();
    double px, py;
    assert_true(render_project(rc, &v, &f, (double[3]){6.25, 3.25, 2.5}, &px, &py));
    assert_float_equal(px, 320.0 + 1.25 * plan_scale, 1e-9);
    assert_float_equal(py, 240.0 + 0.75 * plan_scale, 1e-9);
    render_image im = draw(rc, &v, &f, 640, 480);
    int x, y;
    /* The pillar is the tallest obstacle (2.5 m): its cap has the full material colour. */
    plan_pixel(6.25, 3.25, &x, &y);
    assert_rgb(render_image_pixel(&im, x, y), srgb(0.6), srgb(0.6), srgb(0.58));
    /* The box is 0.4 m high: 55 % + 45 % x 0.4 / 2.5 of its colour. */
    double k = 0.55 + 0.45 * 0.4 / 2.5;
    plan_pixel(2.5, 5.5, &x, &y);
    assert_rgb(render_image_pixel(&im, x, y), srgb(0.55 * k), srgb(0.38 * k), srgb(0.2 * k));
    /* Bare floor between grid lines, the oil region, a grid line, outside the floor. */
    plan_pixel(5.5, 6.5, &x, &y);
    assert_rgb(render_image_pixel(&im, x, y), srgb(0.45), srgb(0.45), srgb(0.42));
    plan_pixel(5.5, 1.2, &x, &y);
    assert_rgb(render_image_pixel(&im, x, y), srgb(0.2), srgb(0.18), srgb(0.12));
    plan_pixel(5.0, 6.5, &x, &y);
    assert_rgb(render_image_pixel(&im, x, y), 235, 235, 220);
    assert_rgb(render_image_pixel(&im, 3, 3), 33, 36, 41);
    render_image_free(&im);
    render_destroy(rc);
}

/* Chase camera: the aim point is the image centre; the robot origin is where the angles put it. */
static void test_chase_projection(void **state)
{
    (void)state;
    render_context *rc = context(&world, first_backend(), 640, 480);
    render_view v = render_default_view(&world, RENDER_VIEW_CHASE);
    render_frame f = frame();
    double px, py;
    /* cart1 at (3, 2) facing east; eye 3 m behind, 2 m up; aim 1.5 m ahead on the floor. */
    assert_true(render_project(rc, &v, &f, (double[3]){4.5, 2.0, 0.0}, &px, &py));
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0, 1e-9);
    assert_true(render_project(rc, &v, &f, (double[3]){3.0, 2.0, 0.0}, &px, &py));
    double below = atan(2.0 / 3.0) - atan(2.0 / 4.5);
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0 + 240.0 * tan(below) / tan(25.0 * M_PI / 180.0), 1e-9);
    /* Behind the eye: not in the image. */
    assert_false(render_project(rc, &v, &f, (double[3]){-1.0, 2.0, 2.0}, &px, &py));
    /* A fixed camera looking from above the origin at the floor centre. */
    render_view fx = render_default_view(&world, RENDER_VIEW_FIXED);
    memcpy(fx.eye, (double[3]){0.0, 0.0, 10.0}, sizeof fx.eye);
    memcpy(fx.target, (double[3]){5.0, 4.0, 0.0}, sizeof fx.target);
    assert_true(render_project(rc, &fx, &f, fx.target, &px, &py));
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0, 1e-9);
    render_destroy(rc);
}

/*
 * The chase eye never sits behind a wall: with cart1 backed up to the west
 * wall (x 0..0.2 m, 1.5 m high) the default eye, 3 m behind at 2 m, would be
 * outside the room; it comes in along its sight line to the cart's top and
 * stops in front of the wall, still aimed at the same floor point.
 */
static void test_chase_clears_walls(void **state)
{
    (void)state;
    render_context *rc = context(&world, first_backend(), 640, 480);
    render_view v = render_default_view(&world, RENDER_VIEW_CHASE);
    render_robot_state saved = states[0];
    states[0].x = 1.2;
    states[0].y = 2.0;
    states[0].yaw = 0.0;
    render_frame f = frame();
    double px, py;
    assert_true(render_project(rc, &v, &f, (double[3]){2.7, 2.0, 0.0}, &px, &py));
    assert_float_equal(px, 320.0, 1e-9);
    assert_float_equal(py, 240.0, 1e-9);
    /* The wall's inner face right behind the cart is behind the eye. */
    assert_false(render_project(rc, &v, &f, (double[3]){0.2, 2.0, 1.0}, &px, &py));
    /* And the cart itself is in the picture. */
    assert_true(render_project(rc, &v, &f, (double[3]){1.2, 2.0, 0.3}, &px, &py));
    assert_true(px > 0 && px < 640 && py > 0 && py < 480);
    states[0] = saved;
    render_destroy(rc);
}

/* Bounding box of the pixels that differ between two images; false if none. */
static bool changed_box(const render_image *a, const render_image *b, int box[4])
{
    box[0] = box[1] = 1 << 30;
    box[2] = box[3] = -1;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < a->width; x++)
            if (render_image_pixel(a, x, y) != render_image_pixel(b, x, y)) {
                box[0] = x < box[0] ? x : box[0];
                box[1] = y < box[1] ? y : box[1];
                box[2] = x > box[2] ? x : box[2];
                box[3] = y > box[3] ? y : box[3];
            }
    return box[2] >= 0;
}

/* Steering turns the front wheels about their kingpins; spin turns only the spun wheel. */
static void test_wheels_follow_state(void **state)
{
    (void)state;
    render_context *rc = context(&world, first_backend(), 640, 480);
    render_view v = render_default_view(&world, RENDER_VIEW_TOP);
    v.sensors = false;
    v.overlay = false;
    render_frame f = frame();
    render_image rest = draw(rc, &v, &f, 640, 480);
    render_robot_state saved = states[0];
    states[0].steer_left = 0.5;
    states[0].steer_right = 0.4;
    render_image steered = draw(rc, &v, &f, 640, 480);
    int box[4], x, y;
    assert_true(changed_box(&rest, &steered, box));
    /* Front axle at x = 3 + 0.65 m; the wheels reach at most 0.03 + 0.075 +
       0.02 m from their kingpins. */
    double reach = 0.03 + 0.075 + 0.02;
    plan_pixel(3.65 - reach, 2.0 + 0.22 + reach, &x, &y);
    assert_true(box[0] >= x - 1 && box[1] >= y - 1);
    plan_pixel(3.65 + reach, 2.0 - 0.22 - reach, &x, &y);
    assert_true(box[2] <= x + 1 && box[3] <= y + 1);
    states[0] = saved;
    states[0].wheel_angle[RENDER_WHEEL_RL] = M_PI / 8.0;
    render_image spun = draw(rc, &v, &f, 640, 480);
    assert_true(changed_box(&rest, &spun, box));
    /* The rear left wheel: radius 0.1 m, width 0.04 m, centred 0.25 m left of the rear axle. */
    plan_pixel(3.0 - 0.1, 2.25 + 0.02, &x, &y);
    assert_true(box[0] >= x - 1 && box[1] >= y - 1);
    plan_pixel(3.0 + 0.1, 2.25 - 0.02, &x, &y);
    assert_true(box[2] <= x + 1 && box[3] <= y + 1);
    states[0] = saved;
    render_image_free(&rest);
    render_image_free(&steered);
    render_image_free(&spun);
    render_destroy(rc);
}

/* Readings drawn where they are: a laser hit on the east wall, a touching bumper in red. */
static void test_sensor_marks(void **state)
{
    (void)state;
    const sensors_reading *laser = sensors_get(sens, 0, 0), *bump = sensors_get(sens, 1, 5);
    assert_non_null(laser);
    assert_non_null(bump);
    /* cart1's laser, 0.75 m ahead of the axle at x = 3, sees the east wall face x = 9.8;
       beam 44 of 91 over 180 degrees points 2 degrees right of ahead. */
    assert_int_equal(laser->nbeams, 91);
    double a = -2.0 * M_PI / 180.0;
    assert_float_equal(laser->angles[44], a, 1e-12);
    assert_float_equal(laser->ranges[44], (9.8 - 3.75) / cos(a), 1e-6);
    /* cart2's left whisker (margin 0.05 m) reaches the box, 0.03 m from its left side. */
    assert_true(bump->contact);
    render_context *rc = context(&world, first_backend(), 640, 480);
    render_view v = render_default_view(&world, RENDER_VIEW_TOP);
    v.overlay = false;
    render_frame f = frame();
    render_image im = draw(rc, &v, &f, 640, 480);
    int x, y;
    plan_pixel(9.8, 2.0 + (9.8 - 3.75) * tan(a), &x, &y);
    assert_rgb(render_image_pixel(&im, x, y), 255, 30, 30);
    /* The whisker line: cart2's left side (y = 4.7 + 0.3) pushed out 0.05 m, between x 2 and 3. */
    plan_pixel(2.6, 5.05, &x, &y);
    assert_rgb(render_image_pixel(&im, x, y), 255, 30, 30);
    render_image_free(&im);
    render_destroy(rc);
}

/* An active exception is written in the overlay box, and nowhere else. */
static void test_overlay_exception(void **state)
{
    (void)state;
    render_context *rc = context(&world, first_backend(), 640, 480);
    render_view v = render_default_view(&world, RENDER_VIEW_CHASE);
    v.sensors = false;
    render_frame f = frame();
    render_image plain = draw(rc, &v, &f, 640, 480);
    states[0].exception = "following error";
    render_image warned = draw(rc, &v, &f, 640, 480);
    states[0].exception = NULL;
    int box[4];
    assert_true(changed_box(&plain, &warned, box));
    /* Two lines of 12 px text (480 / 40) at 1.3 line spacing, from 4 px down, plus padding. */
    assert_true(box[3] < 4 + 6 + 2 * 16 + 6);
    bool orange = false;
    for (int y = box[1]; y <= box[3]; y++)
        for (int x = box[0]; x <= box[2]; x++) {
            uint32_t p = render_image_pixel(&warned, x, y);
            orange = orange || (ch(p, 16) > 200 && ch(p, 8) > 90 && ch(p, 8) < 150 && ch(p, 0) < 90);
        }
    assert_true(orange);
    render_image_free(&plain);
    render_image_free(&warned);
    render_destroy(rc);
}

/* --- bad input ------------------------------------------------------------------ */

static void test_refuses_bad_input(void **state)
{
    (void)state;
    char err[512];
    render_def d = render_default_def();
    d.width = 8;
    assert_null(render_create(&world, &d, err, sizeof err));
    assert_non_null(strstr(err, "16..8192"));
    d = render_default_def();
    d.font_size = NAN;
    assert_null(render_create(&world, &d, err, sizeof err));
    render_context *rc = context(&world, first_backend(), 64, 48);
    render_frame f = frame();
    render_image im;
    assert_int_equal(render_image_alloc(&im, 64, 48, err, sizeof err), 0);
    render_view v = render_default_view(&world, RENDER_VIEW_FIXED);
    v.eye[1] = NAN;
    assert_int_equal(render_draw(rc, &v, &f, &im, err, sizeof err), -1);
    assert_non_null(strstr(err, "finite"));
    v = render_default_view(&world, RENDER_VIEW_CHASE);
    v.robot = 2;
    assert_int_equal(render_draw(rc, &v, &f, &im, err, sizeof err), -1);
    assert_non_null(strstr(err, "robot 2"));
    v = render_default_view(&world, RENDER_VIEW_TOP);
    f.nrobots = 1;
    assert_int_equal(render_draw(rc, &v, &f, &im, err, sizeof err), -1);
    f = frame();
    states[1].yaw = INFINITY;
    assert_int_equal(render_draw(rc, &v, &f, &im, err, sizeof err), -1);
    assert_non_null(strstr(err, "cart2"));
    states[1] = render_robot_state_at_rest(&world, 1);
    render_image big;
    assert_int_equal(render_image_alloc(&big, 65, 48, err, sizeof err), 0);
    assert_int_equal(render_draw(rc, &v, &f, &big, err, sizeof err), -1);
    assert_non_null(strstr(err, "64x48"));
    render_image_free(&big);
    render_image_free(&im);
    render_destroy(rc);
    render_gl g;
    assert_int_equal(render_gl_parse("egl", &g), 0);
    assert_int_equal(g, RENDER_GL_EGL);
    assert_int_equal(render_gl_parse("glx", &g), -1);
    render_view_kind k;
    assert_int_equal(render_view_parse("sensors", &k), 0);
    assert_int_equal(k, RENDER_VIEW_SENSORS);
    assert_int_equal(render_view_parse("side", &k), -1);
}

/* --- PNG ----------------------------------------------------------------------- */

/* A pattern of every channel value, with alpha varying, for lossless round trips. */
static render_image pattern(int w, int h)
{
    char err[256];
    render_image im;
    assert_int_equal(render_image_alloc(&im, w, h, err, sizeof err), 0);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            im.px[y * w + x] = (uint32_t)(255 - (x % 2) * 7) << 24 | (uint32_t)((x * 7) & 255) << 16 |
                               (uint32_t)((y * 13) & 255) << 8 | (uint32_t)((x * y) & 255);
    return im;
}

static void test_png_round_trip(void **state)
{
    (void)state;
    char err[512], path[256];
    render_image im = pattern(97, 31);
    render_png_def defs[3] = {render_png_default_def(), render_png_default_def(),
                              render_png_default_def()};
    defs[1].libpng_defaults = true;
    defs[2].alpha = true;
    defs[2].filter = RENDER_PNG_FILTER_PAETH;
    defs[2].strategy = RENDER_PNG_STRATEGY_RLE;
    for (int i = 0; i < 3; i++) {
        path_in_tmp(path, sizeof path, "round.png");
        assert_int_equal(render_png_write(path, &im, &defs[i], err, sizeof err), 0);
        render_image back;
        assert_int_equal(render_png_read(path, &back, err, sizeof err), 0);
        assert_int_equal(back.width, 97);
        assert_int_equal(back.height, 31);
        for (int k = 0; k < 97 * 31; k++) {
            /* RGB files come back opaque; RGBA files keep their alpha. */
            uint32_t want = defs[i].alpha ? im.px[k] : (im.px[k] | 0xff000000u);
            assert_int_equal(back.px[k], want);
        }
        render_image_free(&back);
    }
    defs[0].level = 10;
    unsigned char *data;
    size_t size;
    assert_int_equal(render_png_encode(&im, &defs[0], &data, &size, err, sizeof err), -1);
    assert_non_null(strstr(err, "level 10"));
    render_image_free(&im);
}

/* Encodes with d, reads back and compares with im (made opaque unless alpha). */
static void assert_round_trip(const render_image *im, const render_png_def *d, const char *what)
{
    char err[512], path[256];
    path_in_tmp(path, sizeof path, "trip.png");
    if (render_png_write(path, im, d, err, sizeof err))
        fail_msg("%s: %s", what, err);
    render_image back;
    if (render_png_read(path, &back, err, sizeof err))
        fail_msg("%s: %s", what, err);
    assert_int_equal(back.width, im->width);
    assert_int_equal(back.height, im->height);
    for (int y = 0; y < im->height; y++)
        for (int x = 0; x < im->width; x++) {
            uint32_t want = render_image_pixel(im, x, y) | (d->alpha ? 0 : 0xff000000u);
            if (render_image_pixel(&back, x, y) != want)
                fail_msg("%s: pixel %d,%d is %08x, not %08x", what, x, y,
                         (unsigned)render_image_pixel(&back, x, y), (unsigned)want);
        }
    render_image_free(&back);
}

/*
 * The frame encoder (libdeflate) on what exercises it: flat colour (long
 * matches), noise (stored blocks), a smooth pattern, tiny and odd sizes,
 * rows longer than deflate's window (no matches above), RGB and RGBA.
 */
static void test_png_frame_encoder(void **state)
{
    (void)state;
    char err[512];
    static const int sizes[][2] = {{1, 1}, {3, 2}, {17, 5}, {640, 48}, {8192, 3}, {300, 700}};
    uint32_t seed = 12345;
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        int w = sizes[k][0], h = sizes[k][1];
        for (int kind = 0; kind < 4; kind++) {
            render_image im;
            assert_int_equal(render_image_alloc(&im, w, h, err, sizeof err), 0);
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++) {
                    uint32_t *p = &im.px[y * w + x];
                    seed = seed * 1664525u + 1013904223u;
                    if (kind == 0) /* flat, with a square of another colour */
                        *p = x > w / 3 && x < w / 2 && y > h / 3 && y < h / 2 ? 0xff2040c0u : 0xff808070u;
                    else if (kind == 1) /* noise, alpha too */
                        *p = seed;
                    else if (kind == 2) /* every channel value */
                        *p = (uint32_t)(255 - (x % 2) * 7) << 24 | (uint32_t)((x * 7) & 255) << 16 |
                             (uint32_t)((y * 13) & 255) << 8 | (uint32_t)((x * y) & 255);
                    else /* runs of a few pixels, each row shifted: matches above-left and above-right */
                        *p = 0xff000000u | (uint32_t)(((x + (y % 3)) / 5) % 4) * 0x3f3f3fu;
                }
            for (int alpha = 0; alpha < 2; alpha++) {
                render_png_def d = render_png_default_def();
                d.alpha = alpha;
                char what[96];
                snprintf(what, sizeof what, "%dx%d, pattern %d, %s", w, h, kind, alpha ? "RGBA" : "RGB");
                assert_round_trip(&im, &d, what);
                /* The same pixels give the same bytes. */
                unsigned char *a, *b;
                size_t na, nb;
                assert_int_equal(render_png_encode(&im, &d, &a, &na, err, sizeof err), 0);
                assert_int_equal(render_png_encode(&im, &d, &b, &nb, err, sizeof err), 0);
                assert_int_equal(na, nb);
                assert_memory_equal(a, b, na);
                if (kind == 1) {
                    /* Noise goes into stored blocks: its raw size, 5 bytes a block, the chunks. */
                    size_t raw = (size_t)(alpha ? 4 : 3) * w * h + h;
                    assert_true(na < raw + 5 * (raw / 16000 + 2) + 100);
                }
                if (kind == 0 && w * h >= 640 * 48)
                    assert_true(na < (size_t)w * h / 50);
                free(a);
                free(b);
            }
            render_image_free(&im);
        }
    }
}

/*
 * On a rendered frame the frame encoder stays within 1.25x of libpng's default
 * size (this fixture's views measured 0.88 .. 1.20; the bench's hall frames
 * 0.98: png_size_ratio).
 */
static void test_png_frame_size(void **state)
{
    (void)state;
    char err[512];
    render_context *rc = context(&world, first_backend(), 640, 480);
    render_png_def frames = render_png_default_def(), plain = frames;
    plain.libpng_defaults = true;
    for (int k = 0; k < RENDER_VIEWS; k++) {
        render_view v = render_default_view(&world, (render_view_kind)k);
        render_frame f = frame();
        render_image im = draw(rc, &v, &f, 640, 480);
        unsigned char *a, *b;
        size_t na, nb;
        assert_int_equal(render_png_encode(&im, &frames, &a, &na, err, sizeof err), 0);
        assert_int_equal(render_png_encode(&im, &plain, &b, &nb, err, sizeof err), 0);
        if ((double)na > 1.25 * (double)nb)
            fail_msg("%s view: %zu bytes, libpng's defaults %zu", render_view_name((render_view_kind)k),
                     na, nb);
        free(a);
        free(b);
        assert_round_trip(&im, &frames, render_view_name((render_view_kind)k));
        render_image_free(&im);
    }
    render_destroy(rc);
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

static void test_png_read_errors(void **state)
{
    (void)state;
    char err[512], good[256], cut[256], text[256], crc[256];
    render_image im = pattern(64, 64), out;
    unsigned char *data;
    size_t size;
    render_png_def pd = render_png_default_def();
    assert_int_equal(render_png_encode(&im, &pd, &data, &size, err, sizeof err), 0);
    path_in_tmp(good, sizeof good, "good.png");
    path_in_tmp(cut, sizeof cut, "cut.png");
    path_in_tmp(text, sizeof text, "text.png");
    path_in_tmp(crc, sizeof crc, "crc.png");
    write_bytes(good, data, size);
    write_bytes(cut, data, size / 2);
    write_bytes(text, "P6\n64 64\n255\n", 13);
    data[45] ^= 0x55; /* inside the first IDAT chunk's data: its CRC no longer matches */
    write_bytes(crc, data, size);
    free(data);
    assert_int_equal(render_png_read(good, &out, err, sizeof err), 0);
    render_image_free(&out);
    path_in_tmp(good, sizeof good, "missing.png");
    assert_int_equal(render_png_read(good, &out, err, sizeof err), -1);
    assert_non_null(strstr(err, "cannot open"));
    assert_null(out.px);
    assert_int_equal(render_png_read(cut, &out, err, sizeof err), -1);
    assert_non_null(strstr(err, "truncated"));
    assert_null(out.px);
    assert_int_equal(render_png_read(text, &out, err, sizeof err), -1);
    assert_non_null(strstr(err, "not a PNG"));
    assert_int_equal(render_png_read(crc, &out, err, sizeof err), -1);
    assert_non_null(strstr(err, crc));
    render_image_free(&im);
}

/* CRC-32 of PNG chunks (ISO 3309, as zlib's crc32). */
static uint32_t png_crc(const unsigned char *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xffffffffu;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/*
 * A 66-byte file that declares a w x h 8-bit RGB image: signature, IHDR, and
 * an IDAT whose zlib stream stops after its first bytes (no IEND). A reader
 * that allocates before checking the size asks for 4 w h bytes.
 */
static void huge_png(const char *path, uint32_t w, uint32_t h)
{
    unsigned char b[66] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
    put_be32(b + 8, 13);
    memcpy(b + 12, "IHDR", 4);
    put_be32(b + 16, w);
    put_be32(b + 20, h);
    memcpy(b + 24, (const unsigned char[]){8, 2, 0, 0, 0}, 5);
    put_be32(b + 29, png_crc(b + 12, 17));
    put_be32(b + 33, 8);
    memcpy(b + 37, "IDAT", 4);
    memcpy(b + 41, (const unsigned char[]){0x78, 0x01, 0xec, 0xc1, 0x01, 0x0d, 0x00, 0x00}, 8);
    put_be32(b + 49, png_crc(b + 37, 12));
    memcpy(b + 53, "\0\0\0\x10IDAT\x01\x02\x03\x04\x05", 13); /* a chunk cut short */
    write_bytes(path, b, sizeof b);
}

/* The pixel limit: checked from the header, before the pixels are allocated. */
static void test_png_pixel_limit(void **state)
{
    (void)state;
    char err[512], big[256], huge[256], ok[256];
    path_in_tmp(big, sizeof big, "big.png");
    path_in_tmp(huge, sizeof huge, "huge.png");
    path_in_tmp(ok, sizeof ok, "ok.png");
    huge_png(big, 20000, 20000);
    huge_png(huge, 50000, 50000);
    render_image out;
    assert_int_equal(render_png_read(big, &out, err, sizeof err), -2);
    assert_null(out.px);
    assert_non_null(strstr(err, big));
    assert_non_null(strstr(err, "20000x20000 pixels (400000000) is more than the limit of "
                                "67108864 pixels"));
    /* Over a million a side, which libpng's own limit would refuse with another message. */
    huge_png(huge, 2000000, 40);
    assert_int_equal(render_png_read(huge, &out, err, sizeof err), -2);
    assert_non_null(strstr(err, "2000000x40 pixels (80000000)"));
    huge_png(huge, 50000, 50000);
    assert_int_equal(render_png_read(huge, &out, err, sizeof err), -2);
    assert_non_null(strstr(err, "50000x50000 pixels (2500000000)"));
    /* Raised, the same file gets as far as its data, which ends early. */
    huge_png(ok, 9000, 9000);
    assert_int_equal(render_png_read(ok, &out, err, sizeof err), -2);
    assert_int_equal(render_png_read_max(ok, 81000000, &out, err, sizeof err), -1);
    assert_null(out.px);
    assert_null(strstr(err, "more than the limit"));
    /* The limit counts pixels: exactly at it is fine, one over is not. */
    render_image im = pattern(64, 48);
    render_png_def pd = render_png_default_def();
    assert_int_equal(render_png_write(ok, &im, &pd, err, sizeof err), 0);
    assert_int_equal(render_png_read_max(ok, 64 * 48, &out, err, sizeof err), 0);
    render_image_free(&out);
    assert_int_equal(render_png_read_max(ok, 64 * 48 - 1, &out, err, sizeof err), -2);
    assert_non_null(strstr(err, "64x48 pixels (3072) is more than the limit of 3071 pixels"));
    assert_int_equal(render_png_read_max(ok, 0, &out, err, sizeof err), -1);
    assert_non_null(strstr(err, "at least 1"));
    render_image_free(&im);
}

/* --- image diff ----------------------------------------------------------------- */

static void test_diff_numbers(void **state)
{
    (void)state;
    char err[256];
    render_image a, b, d;
    assert_int_equal(render_image_alloc(&a, 20, 10, err, sizeof err), 0);
    assert_int_equal(render_image_alloc(&b, 20, 10, err, sizeof err), 0);
    for (int k = 0; k < 200; k++)
        a.px[k] = b.px[k] = 0xff0a141eu; /* 10, 20, 30 */
    b.px[5] = 0xff0f141eu;  /* R + 5 */
    b.px[17] = 0xff0a3c1eu; /* G + 40 */
    b.px[123] = 0xff0a1420u; /* B + 2 */
    render_diff_def dd = {.tolerance = 4, .max_fraction = 0.0};
    render_diff_result r;
    assert_int_equal(render_diff(&a, &b, &dd, &r, &d, err, sizeof err), 0);
    assert_true(r.same_size);
    assert_int_equal(r.pixels, 200);
    assert_int_equal(r.differing, 2);
    assert_int_equal(r.max_diff, 40);
    assert_float_equal(r.fraction, 0.01, 1e-12);
    /* MSE over 3 x 200 channel values: (25 + 1600 + 4) / 600. */
    assert_float_equal(r.psnr, 10.0 * log10(255.0 * 255.0 * 600.0 / 1629.0), 1e-9);
    assert_false(r.pass);
    /* Red beyond the tolerance (brighter for larger), yellow within it, dim grey elsewhere. */
    assert_int_equal(render_image_pixel(&d, 17, 0), 0xff000000u | (uint32_t)(128 + 20) << 16);
    assert_int_equal(render_image_pixel(&d, 5, 0), 0xff000000u | (uint32_t)(128 + 2) << 16);
    assert_int_equal(render_image_pixel(&d, 3, 6), 0xffc0c000u);
    int grey = ((10 * 77 + 20 * 150 + 30 * 29) >> 8) / 3;
    assert_int_equal(render_image_pixel(&d, 0, 0), 0xff000000u | (uint32_t)(grey * 0x010101));
    render_image_free(&d);
    dd.max_fraction = 0.01;
    assert_int_equal(render_diff(&a, &b, &dd, &r, NULL, err, sizeof err), 0);
    assert_true(r.pass);
    assert_int_equal(render_diff(&a, &a, &dd, &r, NULL, err, sizeof err), 0);
    assert_true(isinf(r.psnr));
    assert_int_equal(r.max_diff, 0);
    render_image c;
    assert_int_equal(render_image_alloc(&c, 10, 20, err, sizeof err), 0);
    assert_int_equal(render_diff(&a, &c, &dd, &r, &d, err, sizeof err), 0);
    assert_false(r.same_size);
    assert_false(r.pass);
    assert_null(d.px);
    dd.tolerance = 256;
    assert_int_equal(render_diff(&a, &b, &dd, &r, NULL, err, sizeof err), -1);
    render_image_free(&a);
    render_image_free(&b);
    render_image_free(&c);
}

/* --- frame sequences ------------------------------------------------------------ */

/* Frames written by the writer thread are the frames drawn, in order; failures come back. */
static void test_sequence(void **state)
{
    (void)state;
    char err[512], path[256];
    render_context *rc = context(&world, first_backend(), 160, 120);
    render_sequence_def sd = render_sequence_default_def();
    sd.queue = 2;
    render_sequence *seq = render_sequence_create(&sd, err, sizeof err);
    assert_non_null(seq);
    render_view v = render_default_view(&world, RENDER_VIEW_TOP);
    render_frame f = frame();
    render_image im[5];
    render_robot_state saved = states[0];
    for (int i = 0; i < 5; i++) {
        states[0].x = saved.x + 0.5 * i;
        f.t = 0.1 * i;
        im[i] = draw(rc, &v, &f, 160, 120);
        snprintf(path, sizeof path, "%s/seq_%d.png", tmpdir, i);
        assert_int_equal(render_sequence_submit(seq, &im[i], path, err, sizeof err), 0);
    }
    states[0] = saved;
    assert_int_equal(render_sequence_flush(seq, err, sizeof err), 0);
    for (int i = 0; i < 5; i++) {
        render_image back;
        snprintf(path, sizeof path, "%s/seq_%d.png", tmpdir, i);
        assert_int_equal(render_png_read(path, &back, err, sizeof err), 0);
        assert_memory_equal(back.px, im[i].px, 160 * 120 * 4);
        if (i > 0)
            assert_memory_not_equal(im[i].px, im[i - 1].px, 160 * 120 * 4);
        render_image_free(&back);
    }
    snprintf(path, sizeof path, "%s/no_such_dir/frame.png", tmpdir);
    assert_int_equal(render_sequence_submit(seq, &im[0], path, err, sizeof err), 0);
    assert_int_equal(render_sequence_flush(seq, err, sizeof err), -1);
    assert_non_null(strstr(err, "cannot create"));
    /* The error is reported once; the writer carries on. */
    assert_int_equal(render_sequence_flush(seq, err, sizeof err), 0);
    for (int i = 0; i < 5; i++)
        render_image_free(&im[i]);
    render_sequence_destroy(seq);
    render_destroy(rc);
}

/*
 * Frames drawn through the sequence (GL on its drawing thread) are the files
 * render_draw and render_png_write give, in order, whatever else is queued
 * between them; afterwards the context is the caller's again.
 */
static void test_sequence_draw(void **state)
{
    (void)state;
    char err[512], path[256], ref[256];
    /* The references come from a context of their own: rc is the sequence's while it draws. */
    render_context *rc = context(&world, first_backend(), 160, 120);
    render_context *rc_ref = context(&world, first_backend(), 160, 120);
    render_sequence_def sd = render_sequence_default_def();
    sd.queue = 2;
    render_sequence *seq = render_sequence_create(&sd, err, sizeof err);
    assert_non_null(seq);
    render_frame f = frame();
    render_robot_state saved = states[0];
    render_image im[6];
    render_png_def pd = render_png_default_def();
    for (int i = 0; i < 6; i++) {
        /* Every view, and an image submitted between drawn frames. */
        render_view v = render_default_view(&world, (render_view_kind)(i % RENDER_VIEWS));
        states[0].x = saved.x + 0.3 * i;
        f.t = 0.1 * i;
        im[i] = draw(rc_ref, &v, &f, 160, 120);
        snprintf(path, sizeof path, "%s/drawn_%d.png", tmpdir, i);
        if (i == 4)
            assert_int_equal(render_sequence_submit(seq, &im[i], path, err, sizeof err), 0);
        else if (render_sequence_draw(seq, rc, &v, &f, path, err, sizeof err))
            fail_msg("render_sequence_draw: %s", err);
        /* What the frame pointed to may change at once. */
        states[0].x = -100.0;
        f.t = -1.0;
    }
    states[0] = saved;
    assert_int_equal(render_sequence_flush(seq, err, sizeof err), 0);
    for (int i = 0; i < 6; i++) {
        snprintf(path, sizeof path, "%s/drawn_%d.png", tmpdir, i);
        snprintf(ref, sizeof ref, "%s/drawn_ref_%d.png", tmpdir, i);
        assert_int_equal(render_png_write(ref, &im[i], &pd, err, sizeof err), 0);
        if (!same_file(path, ref))
            fail_msg("frame %d through the sequence differs from render_draw's", i);
        render_image_free(&im[i]);
    }
    /* While it draws, the sequence has the context; after a flush it is back. */
    render_view v = render_default_view(&world, RENDER_VIEW_CHASE);
    render_image again = draw(rc, &v, &f, 160, 120), tmp;
    snprintf(path, sizeof path, "%s/drawn_busy.png", tmpdir);
    assert_int_equal(render_sequence_draw(seq, rc, &v, &f, path, err, sizeof err), 0);
    assert_int_equal(render_image_alloc(&tmp, 160, 120, err, sizeof err), 0);
    assert_int_equal(render_draw(rc, &v, &f, &tmp, err, sizeof err), -1);
    assert_non_null(strstr(err, "frame sequence"));
    render_image_free(&tmp);
    assert_int_equal(render_sequence_flush(seq, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/drawn_again.png", tmpdir);
    assert_int_equal(render_sequence_draw(seq, rc, &v, &f, path, err, sizeof err), 0);
    /* A frame that cannot be written reports on the next call. */
    snprintf(path, sizeof path, "%s/no_such_dir/frame.png", tmpdir);
    assert_int_equal(render_sequence_draw(seq, rc, &v, &f, path, err, sizeof err), 0);
    assert_int_equal(render_sequence_flush(seq, err, sizeof err), -1);
    assert_non_null(strstr(err, "cannot create"));
    snprintf(path, sizeof path, "%s/drawn_again.png", tmpdir);
    render_image back;
    assert_int_equal(render_png_read(path, &back, err, sizeof err), 0);
    assert_memory_equal(back.px, again.px, 160 * 120 * 4);
    render_image_free(&back);
    /* A bad frame is refused at once. */
    render_frame bad = f;
    bad.t = NAN;
    assert_int_equal(render_sequence_draw(seq, rc, &v, &bad, path, err, sizeof err), -1);
    assert_non_null(strstr(err, "not finite"));
    /* About 32 MiB of frames in flight, 3 to 8. */
    assert_int_equal(render_sequence_queue_for(640, 480), 8);
    assert_int_equal(render_sequence_queue_for(1280, 720), 8);
    assert_int_equal(render_sequence_queue_for(1920, 1080), 4);
    assert_int_equal(render_sequence_queue_for(4096, 2160), 3);
    assert_int_equal(render_sequence_queue_for(8192, 8192), 3);
    /* Destroying with frames still queued writes them. */
    snprintf(path, sizeof path, "%s/drawn_last.png", tmpdir);
    assert_int_equal(render_sequence_draw(seq, rc, &v, &f, path, err, sizeof err), 0);
    render_sequence_destroy(seq);
    assert_int_equal(render_png_read(path, &back, err, sizeof err), 0);
    assert_memory_equal(back.px, again.px, 160 * 120 * 4);
    render_image_free(&back);
    render_image_free(&again);
    render_destroy(rc_ref);
    render_destroy(rc);
}

/* --- the commands --------------------------------------------------------------- */

/* `marie diff`: what it prints and its exit status in every case. */
static void test_diff_command(void **state)
{
    (void)state;
    char err[512], a[256], b[256], small[256], cut[256], text[256], d[256], args[2048], out[8192];
    render_image im = pattern(64, 48);
    for (int k = 0; k < 64 * 48; k++)
        im.px[k] |= 0xff000000u;
    render_png_def pd = render_png_default_def();
    path_in_tmp(a, sizeof a, "a.png");
    path_in_tmp(b, sizeof b, "b.png");
    path_in_tmp(small, sizeof small, "small.png");
    path_in_tmp(cut, sizeof cut, "cut_a.png");
    path_in_tmp(text, sizeof text, "notes.png");
    path_in_tmp(d, sizeof d, "d.png");
    assert_int_equal(render_png_write(a, &im, &pd, err, sizeof err), 0);
    im.px[10 * 64 + 20] = (im.px[10 * 64 + 20] & 0xff00ffffu) | 180u << 16; /* R 140 -> 180 */
    im.px[30 * 64 + 50] ^= 0x00000003u; /* B 220 -> 223 */
    assert_int_equal(render_png_write(b, &im, &pd, err, sizeof err), 0);
    render_image s = pattern(32, 48);
    assert_int_equal(render_png_write(small, &s, &pd, err, sizeof err), 0);
    unsigned char *data;
    size_t size;
    assert_int_equal(render_png_encode(&im, &pd, &data, &size, err, sizeof err), 0);
    write_bytes(cut, data, size - 30);
    free(data);
    write_bytes(text, "just some text\n", 15);

    snprintf(args, sizeof args, "'%s' diff '%s' '%s'", MARIE_EXE, a, a);
    assert_int_equal(run(args, out, sizeof out), 0);
    assert_non_null(strstr(out, "differing pixels: 0 of 3072"));
    assert_non_null(strstr(out, "PSNR: inf dB"));

    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --out '%s' --force", MARIE_EXE, a, b, d);
    assert_int_equal(run(args, out, sizeof out), 1);
    assert_non_null(strstr(out, "differing pixels: 2 of 3072"));
    assert_non_null(strstr(out, "largest channel difference: 40"));
    /* PSNR over R, G, B: MSE = (40^2 + 3^2) / (3 x 3072). */
    char want[64];
    snprintf(want, sizeof want, "PSNR: %.2f dB", 10.0 * log10(255.0 * 255.0 * 9216.0 / 1609.0));
    assert_non_null(strstr(out, want));
    assert_non_null(strstr(out, "FAIL"));
    render_image di;
    assert_int_equal(render_png_read(d, &di, err, sizeof err), 0);
    assert_int_equal(render_image_pixel(&di, 20, 10), 0xff000000u | (uint32_t)(128 + 20) << 16);
    assert_int_equal(render_image_pixel(&di, 50, 30), 0xff000000u | (uint32_t)(128 + 1) << 16);
    render_image_free(&di);

    /* The diff image now exists: without --force it is kept, byte for byte. */
    size_t before_len;
    unsigned char *before = read_bytes(d, &before_len);
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --out '%s'", MARIE_EXE, a, a, d);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "exists; it is kept"));
    size_t after_len;
    unsigned char *after = read_bytes(d, &after_len);
    assert_int_equal(before_len, after_len);
    assert_memory_equal(before, after, before_len);
    free(before);
    free(after);

    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --tolerance 3", MARIE_EXE, a, b);
    assert_int_equal(run(args, out, sizeof out), 1);
    assert_non_null(strstr(out, "differing pixels: 1 of 3072"));
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --tolerance 40", MARIE_EXE, a, b);
    assert_int_equal(run(args, out, sizeof out), 0);
    assert_non_null(strstr(out, "pass"));
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --max-fraction 0.001", MARIE_EXE, a, b);
    assert_int_equal(run(args, out, sizeof out), 0);
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --max-fraction 0.0005", MARIE_EXE, a, b);
    assert_int_equal(run(args, out, sizeof out), 1);

    snprintf(args, sizeof args, "'%s' diff '%s' '%s'", MARIE_EXE, a, small);
    assert_int_equal(run(args, out, sizeof out), 1);
    assert_non_null(strstr(out, "sizes differ"));
    assert_non_null(strstr(out, "64x48"));
    assert_non_null(strstr(out, "32x48"));

    snprintf(args, sizeof args, "'%s' diff '%s' '%s/none.png'", MARIE_EXE, a, tmpdir);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "cannot open"));
    snprintf(args, sizeof args, "'%s' diff '%s' '%s'", MARIE_EXE, cut, a);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "truncated"));
    snprintf(args, sizeof args, "'%s' diff '%s' '%s'", MARIE_EXE, a, text);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "not a PNG"));
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --tolerance 300", MARIE_EXE, a, b);
    assert_int_equal(run(args, out, sizeof out), 2);
    snprintf(args, sizeof args, "'%s' diff '%s'", MARIE_EXE, a);
    assert_int_equal(run(args, out, sizeof out), 2);
    render_image_free(&s);
    render_image_free(&im);
}

/* Pixels that differ between two images of one size, within the box x0..x1, y0..y1. */
static long differing_in(const render_image *a, const render_image *b, int x0, int y0, int x1,
                         int y1)
{
    long n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            n += render_image_pixel(a, x, y) != render_image_pixel(b, x, y);
    return n;
}

/*
 * What a view draws: the sensor switch and patterns choose the readings
 * (laser alone, sonars alone, none), in the plan view and in the panels of
 * the sensors view; the overlay goes in the corner asked for, and nowhere
 * else, the scale bar moving right when the overlay takes the bottom left.
 */
static void test_view_switches(void **state)
{
    (void)state;
    render_context *rc = context(&world, first_backend(), 320, 240);
    render_frame f = frame();
    render_view v = render_default_view(&world, RENDER_VIEW_TOP);
    v.overlay = false;
    render_image all = draw(rc, &v, &f, 320, 240);
    render_view none_v = v;
    none_v.sensors = false;
    render_image none = draw(rc, &none_v, &f, 320, 240);
    render_view laser_v = v, sonar_v = v, both_v = v;
    assert_int_equal(render_view_add_sensor_pattern(&laser_v, "laser"), 0);
    assert_int_equal(render_view_add_sensor_pattern(&sonar_v, "sonar*"), 0);
    assert_int_equal(render_view_add_sensor_pattern(&both_v, "*"), 0);
    assert_true(render_view_shows_sensor(&sonar_v, "sonar_left"));
    assert_false(render_view_shows_sensor(&sonar_v, "laser"));
    assert_false(render_view_shows_sensor(&none_v, "laser"));
    render_image laser = draw(rc, &laser_v, &f, 320, 240);
    render_image sonar = draw(rc, &sonar_v, &f, 320, 240);
    render_image both = draw(rc, &both_v, &f, 320, 240);
    long d_laser = differing_in(&laser, &none, 0, 0, 320, 240);
    long d_sonar = differing_in(&sonar, &none, 0, 0, 320, 240);
    assert_true(d_laser > 50);
    assert_true(d_sonar > 50);
    assert_true(differing_in(&laser, &sonar, 0, 0, 320, 240) > 50);
    assert_true(differing_in(&laser, &all, 0, 0, 320, 240) > 0);
    /* "*" is every sensor: the default's image, pixel for pixel. */
    assert_int_equal(differing_in(&both, &all, 0, 0, 320, 240), 0);
    /* A pattern table that is full refuses one more. */
    for (int i = 1; i < RENDER_SENSOR_PATTERNS; i++)
        assert_int_equal(render_view_add_sensor_pattern(&both_v, "x"), 0);
    assert_int_equal(render_view_add_sensor_pattern(&both_v, "x"), -1);
    assert_int_equal(render_view_add_sensor_pattern(&laser_v, ""), -1);

    /* The overlay in each corner of the fixed view (no names or scale bar
       there): the other corners are untouched. */
    render_view cv = render_default_view(&world, RENDER_VIEW_FIXED);
    cv.sensors = false;
    cv.overlay = false;
    render_image plain = draw(rc, &cv, &f, 320, 240);
    cv.overlay = true;
    int hw = 160, hh = 120;
    for (int c = 0; c < RENDER_CORNERS; c++) {
        cv.overlay_corner = (render_corner)c;
        render_image im = draw(rc, &cv, &f, 320, 240);
        int right = c == RENDER_CORNER_TOP_RIGHT || c == RENDER_CORNER_BOTTOM_RIGHT;
        int bottom = c == RENDER_CORNER_BOTTOM_LEFT || c == RENDER_CORNER_BOTTOM_RIGHT;
        /* The text box starts at its corner, 4 px in. */
        int x = right ? 320 - 10 : 10, y = bottom ? 240 - 10 : 10;
        assert_true(render_image_pixel(&im, x, y) != render_image_pixel(&plain, x, y));
        /* The quadrant across the image from the overlay is the plain image's. */
        int qx = right ? 0 : hw, qy = bottom ? 0 : hh;
        assert_int_equal(differing_in(&im, &plain, qx, qy, qx + hw, qy + hh), 0);
        assert_true(differing_in(&im, &plain, right ? hw : 0, bottom ? hh : 0,
                                 (right ? hw : 0) + hw, (bottom ? hh : 0) + hh) > 100);
        render_image_free(&im);
    }
    char name[32];
    snprintf(name, sizeof name, "%s", render_corner_name(RENDER_CORNER_BOTTOM_RIGHT));
    render_corner back;
    assert_int_equal(render_corner_parse(name, &back), 0);
    assert_int_equal(back, RENDER_CORNER_BOTTOM_RIGHT);
    assert_int_equal(render_corner_parse("middle", &back), -1);

    /* The sensors view: a pattern leaves only its panels. */
    render_view pv = render_default_view(&world, RENDER_VIEW_SENSORS);
    pv.overlay = false;
    render_image panels_all = draw(rc, &pv, &f, 320, 240);
    assert_int_equal(render_view_add_sensor_pattern(&pv, "laser"), 0);
    render_image panels_laser = draw(rc, &pv, &f, 320, 240);
    assert_true(differing_in(&panels_all, &panels_laser, 0, 0, 320, 240) > 1000);
    render_image_free(&panels_all);
    render_image_free(&panels_laser);
    render_image_free(&plain);
    render_image_free(&all);
    render_image_free(&none);
    render_image_free(&laser);
    render_image_free(&sonar);
    render_image_free(&both);
    render_destroy(rc);
}

/* Writes im as DIR/NAME. */
static void put_png(const char *dir, const char *name, const render_image *im)
{
    char path[512], err[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    render_png_def pd = render_png_default_def();
    assert_int_equal(render_png_write(path, im, &pd, err, sizeof err), 0);
}

/*
 * `marie diff` over two folders: images matched by name, one changed, one
 * missing, one extra, one of another size; the text, the JSON and the JUnit
 * report agree on each; the contact sheet shows the failing ones; --update
 * makes the reference folder match, after which the same diff passes.
 */
static void test_diff_folders(void **state)
{
    (void)state;
    char ga[256], gb[256], sheet[256], xml[256], args[2048], out[16384], err[512];
    path_in_tmp(ga, sizeof ga, "gold");
    path_in_tmp(gb, sizeof gb, "new");
    path_in_tmp(sheet, sizeof sheet, "sheet.png");
    path_in_tmp(xml, sizeof xml, "report.xml");
    assert_int_equal(mkdir(ga, 0755), 0);
    assert_int_equal(mkdir(gb, 0755), 0);
    render_image im = pattern(40, 30), changed = pattern(40, 30), other = pattern(20, 30);
    for (int k = 0; k < 40 * 30; k++)
        im.px[k] |= 0xff000000u, changed.px[k] |= 0xff000000u;
    for (int k = 0; k < 20 * 30; k++)
        other.px[k] |= 0xff000000u;
    /* Three pixels of changed differ: R by 10, 20, 30. */
    for (int k = 0; k < 3; k++)
        changed.px[5 * 40 + k] = (changed.px[5 * 40 + k] & 0xff00ffffu) |
                                 (uint32_t)((((changed.px[5 * 40 + k] >> 16) & 255u) + 10u * (k + 1)) & 255u) << 16;
    put_png(ga, "000000.png", &im);
    put_png(gb, "000000.png", &im);
    put_png(ga, "000001.png", &im);
    put_png(gb, "000001.png", &changed);
    put_png(ga, "000002.png", &im);     /* missing in B */
    put_png(gb, "000003.png", &im);     /* only in B */
    put_png(ga, "000004.png", &im);
    put_png(gb, "000004.png", &other);  /* sizes differ */
    char path[512];
    snprintf(path, sizeof path, "%s/notes.txt", gb);
    write_bytes(path, "not an image\n", 13); /* not compared */

    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --out '%s' --junit '%s'", MARIE_EXE, ga, gb,
             sheet, xml);
    assert_int_equal(run(args, out, sizeof out), 1);
    assert_non_null(strstr(out, "000001.png: FAIL 3 of 1200 pixels differ"));
    assert_non_null(strstr(out, "largest channel difference 30"));
    assert_non_null(strstr(out, "000002.png: missing in B"));
    assert_non_null(strstr(out, "000003.png: only in B"));
    assert_non_null(strstr(out, "000004.png: sizes differ: A is 40x30, B is 20x30"));
    assert_null(strstr(out, "000000.png:"));
    assert_null(strstr(out, "notes"));
    assert_non_null(strstr(out, "5 images: 1 pass, 2 fail, 1 missing in B, 1 only in B, 0 unreadable"));
    /* The sheet: four failing names, three cells each, in rows of three. */
    render_image sh;
    assert_int_equal(render_png_read(sheet, &sh, err, sizeof err), 0);
    assert_int_equal(sh.width, 3 * (240 + 6) + 6);
    assert_true(sh.height > 4 * 180);
    render_image_free(&sh);
    size_t n;
    char *x = (char *)read_bytes(xml, &n);
    x[n] = '\0';
    assert_non_null(strstr(x, "<testsuites name=\"marie diff\" tests=\"5\" failures=\"4\" errors=\"0\">"));
    assert_non_null(strstr(x, "name=\"000001.png\">\n      <failure type=\"fail\" message=\"3 of 1200"));
    assert_non_null(strstr(x, "name=\"000002.png\">\n      <failure type=\"missing\""));
    assert_non_null(strstr(x, "name=\"000000.png\">\n      <system-out>0 of 1200"));
    free(x);

    /* JSON, one result per name in name order; outputs that exist are kept. */
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --json --junit '%s'", MARIE_EXE,
             ga, gb, xml);
    assert_int_equal(run(args, out, sizeof out), 2);
    json_error_t je;
    /* stdout first, then the message on stderr */
    json_t *o = json_loads(out, JSON_DISABLE_EOF_CHECK, &je);
    assert_non_null(o);
    assert_false(json_is_true(json_object_get(o, "pass")));
    assert_int_equal(json_integer_value(json_object_get(o, "failed")), 2);
    json_t *res = json_object_get(o, "results");
    assert_int_equal(json_array_size(res), 5);
    const char *want[] = {"pass", "fail", "missing", "extra", "size"};
    for (size_t k = 0; k < 5; k++)
        assert_string_equal(json_string_value(json_object_get(json_array_get(res, k), "status")),
                            want[k]);
    assert_int_equal(json_integer_value(json_object_get(json_array_get(res, 1), "differing")), 3);
    assert_true(json_is_null(json_object_get(json_array_get(res, 0), "psnr_db")));
    json_decref(o);

    /* --update: B's images over A's where they fail or A lacks one; A's own one stays. */
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --update", MARIE_EXE, ga, gb);
    assert_int_equal(run(args, out, sizeof out), 0);
    assert_non_null(strstr(out, "updated"));
    snprintf(args, sizeof args, "'%s' diff '%s' '%s'", MARIE_EXE, ga, gb);
    assert_int_equal(run(args, out, sizeof out), 1);
    assert_non_null(strstr(out, "5 images: 4 pass, 0 fail, 1 missing in B, 0 only in B"));
    snprintf(args, sizeof args, "rm '%s/000002.png' && '%s' diff '%s' '%s'", ga, MARIE_EXE, ga, gb);
    assert_int_equal(run(args, out, sizeof out), 0);
    assert_non_null(strstr(out, "4 images: 4 pass"));

    /* A damaged image is an error of its own, and a file against a folder is refused. */
    snprintf(path, sizeof path, "%s/000000.png", gb);
    write_bytes(path, "\x89PNG\r\n\x1a\n", 8);
    snprintf(args, sizeof args, "'%s' diff '%s' '%s'", MARIE_EXE, ga, gb);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "000000.png: "));
    assert_non_null(strstr(out, "1 unreadable"));
    snprintf(args, sizeof args, "'%s' diff '%s' '%s/000001.png'", MARIE_EXE, ga, ga);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "compare two images or two folders"));
    render_image_free(&im);
    render_image_free(&changed);
    render_image_free(&other);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/*
 * `marie diff --max-pixels`: files declaring 20000 x 20000 and 50000 x 50000
 * pixels (1.5 GiB and 9.3 GiB as RGBA) are refused within a second, exit 2,
 * naming the file, its size and the limit; the option raises the limit.
 */
static void test_diff_pixel_limit(void **state)
{
    (void)state;
    char err[512], a[256], big[256], huge[256], args[2048], out[8192];
    path_in_tmp(a, sizeof a, "limit_a.png");
    path_in_tmp(big, sizeof big, "limit_big.png");
    path_in_tmp(huge, sizeof huge, "limit_huge.png");
    render_image im = pattern(64, 48);
    render_png_def pd = render_png_default_def();
    assert_int_equal(render_png_write(a, &im, &pd, err, sizeof err), 0);
    render_image_free(&im);
    huge_png(big, 20000, 20000);
    huge_png(huge, 50000, 50000);
    const char *files[2] = {big, huge};
    const char *sizes[2] = {"20000x20000 pixels (400000000)", "50000x50000 pixels (2500000000)"};
    for (int k = 0; k < 2; k++) {
        snprintf(args, sizeof args, "'%s' diff '%s' '%s'", MARIE_EXE, a, files[k]);
        double t0 = now_s();
        assert_int_equal(run(args, out, sizeof out), 2);
        double dt = now_s() - t0;
        if (dt >= 1.0)
            fail_msg("marie diff took %.2f s to refuse %s", dt, files[k]);
        assert_non_null(strstr(out, files[k]));
        assert_non_null(strstr(out, sizes[k]));
        assert_non_null(strstr(out, "limit of 67108864 pixels"));
        assert_non_null(strstr(out, "--max-pixels"));
    }
    /* Raised: the 64 x 48 image passes at 3072 and is refused at 3071. */
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --max-pixels 3072", MARIE_EXE, a, a);
    assert_int_equal(run(args, out, sizeof out), 0);
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --max-pixels 3071", MARIE_EXE, a, a);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "64x48 pixels (3072) is more than the limit of 3071 pixels"));
    /* Raised past the big file's size, it is read and found truncated instead. */
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --max-pixels 400000000", MARIE_EXE, a, big);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_null(strstr(out, "more than the limit"));
    const char *bad[] = {"0", "-5", "4294967297", "1e6", "lots", ""};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        snprintf(args, sizeof args, "'%s' diff '%s' '%s' --max-pixels '%s'", MARIE_EXE, a, a,
                 bad[k]);
        assert_int_equal(run(args, out, sizeof out), 2);
        assert_non_null(strstr(out, "--max-pixels"));
        assert_non_null(strstr(out, "an integer 1..4294967296"));
    }
    snprintf(args, sizeof args, "'%s' diff '%s' '%s' --max-pixels", MARIE_EXE, a, a);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "needs a value"));
}

/* `marie render`: the goldens come out of it, whatever the thread count or backend. */
static void test_render_command(void **state)
{
    (void)state;
    char gold[512], o[256], args[2048], out[8192];
    path_in_tmp(o, sizeof o, "cli_top.png");
    golden_path(gold, sizeof gold, RENDER_VIEW_TOP);
    snprintf(args, sizeof args, "'%s' render '%s' --out '%s'", MARIE_EXE, FIXTURE, o);
    assert_int_equal(run(args, out, sizeof out), 0);
    if (!regen)
        assert_true(same_file(o, gold));
    /* An existing file is kept unless --force. */
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "--force"));
    const char *threads[] = {"1", "3"};
    for (int i = 0; i < 2; i++) {
        char tagged[300];
        snprintf(tagged, sizeof tagged, "%s/cli_top_%s.png", tmpdir, threads[i]);
        snprintf(args, sizeof args, "LP_NUM_THREADS=%s '%s' render '%s' --out '%s'", threads[i],
                 MARIE_EXE, FIXTURE, tagged);
        assert_int_equal(run(args, out, sizeof out), 0);
        assert_true(same_file(tagged, o));
    }
    for (int g = 0; g < RENDER_GL_BACKENDS; g++) {
        if (!backend_ok((render_gl)g))
            continue;
        golden_path(gold, sizeof gold, RENDER_VIEW_SENSORS);
        snprintf(args, sizeof args, "'%s' render '%s' --view sensors --gl %s --force --out '%s'",
                 MARIE_EXE, FIXTURE, render_gl_name((render_gl)g), o);
        assert_int_equal(run(args, out, sizeof out), 0);
        if (!regen)
            assert_true(same_file(o, gold));
    }
    snprintf(args, sizeof args, "'%s' render '%s' --place cart1=5,4,90 --view chase --force --out '%s'",
             MARIE_EXE, FIXTURE, o);
    assert_int_equal(run(args, out, sizeof out), 0);
    golden_path(gold, sizeof gold, RENDER_VIEW_CHASE);
    assert_false(same_file(o, gold));
    snprintf(args, sizeof args, "'%s' render '%s' --place nobody=1,1,0 --force --out '%s'",
             MARIE_EXE, FIXTURE, o);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "no robot 'nobody'"));
    snprintf(args, sizeof args, "'%s' render '%s' --size 10x10 --force --out '%s'", MARIE_EXE,
             FIXTURE, o);
    assert_int_equal(run(args, out, sizeof out), 2);
    snprintf(args, sizeof args, "'%s' render '%s' --view side --force --out '%s'", MARIE_EXE,
             FIXTURE, o);
    assert_int_equal(run(args, out, sizeof out), 2);
    /* --sensors and --overlay: --sensors none is --no-sensors, --overlay off --no-overlay. */
    char o2[256];
    path_in_tmp(o2, sizeof o2, "cli_switch.png");
    snprintf(args, sizeof args, "'%s' render '%s' --sensors none --overlay off --force --out '%s'",
             MARIE_EXE, FIXTURE, o);
    assert_int_equal(run(args, out, sizeof out), 0);
    snprintf(args, sizeof args, "'%s' render '%s' --no-sensors --no-overlay --force --out '%s'",
             MARIE_EXE, FIXTURE, o2);
    assert_int_equal(run(args, out, sizeof out), 0);
    assert_true(same_file(o, o2));
    snprintf(args, sizeof args,
             "'%s' render '%s' --sensors 'laser,sonar*' --overlay bottom_right --force --out '%s'",
             MARIE_EXE, FIXTURE, o2);
    assert_int_equal(run(args, out, sizeof out), 0);
    assert_false(same_file(o, o2));
    snprintf(args, sizeof args, "'%s' render '%s' --sensors lazer --force --out '%s'", MARIE_EXE,
             FIXTURE, o2);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "'lazer' matches no sensor of any robot"));
    snprintf(args, sizeof args, "'%s' render '%s' --overlay middle --force --out '%s'", MARIE_EXE,
             FIXTURE, o2);
    assert_int_equal(run(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "top_left, top_right, bottom_left, bottom_right or off"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_views_match_goldens),
        cmocka_unit_test(test_moved_obstacle_fails),
        cmocka_unit_test(test_renders_byte_identical),
        cmocka_unit_test(test_plan_view_pixels),
        cmocka_unit_test(test_chase_projection),
        cmocka_unit_test(test_chase_clears_walls),
        cmocka_unit_test(test_wheels_follow_state),
        cmocka_unit_test(test_sensor_marks),
        cmocka_unit_test(test_overlay_exception),
        cmocka_unit_test(test_refuses_bad_input),
        cmocka_unit_test(test_png_round_trip),
        cmocka_unit_test(test_png_frame_encoder),
        cmocka_unit_test(test_png_frame_size),
        cmocka_unit_test(test_png_read_errors),
        cmocka_unit_test(test_png_pixel_limit),
        cmocka_unit_test(test_diff_numbers),
        cmocka_unit_test(test_sequence),
        cmocka_unit_test(test_sequence_draw),
        cmocka_unit_test(test_diff_command),
        cmocka_unit_test(test_diff_folders),
        cmocka_unit_test(test_view_switches),
        cmocka_unit_test(test_diff_pixel_limit),
        cmocka_unit_test(test_render_command),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
