/*
 * test_sensors.c - ASSIM through its public API, with the real Embree scene:
 * every expected number comes from the geometry of the test world, worked
 * out by hand in the comments (ranges of a wall, a table, a second robot,
 * grid lines and transponders), sensors mounted, switched and unmounted at
 * run time, copies and snapshots of readings, plus `marie sense` on
 * worlds/hall.yaml.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include <cmocka.h>
#include <jansson.h>

#include "sensors.h"

#define DEG (M_PI / 180.0)

/* --- worlds built in code ------------------------------------------------- */

static world_db *world_new(void)
{
    world_db *w = calloc(1, sizeof *w);
    assert_non_null(w);
    snprintf(w->path, sizeof w->path, "test-world");
    snprintf(w->name, sizeof w->name, "test");
    w->floor.min = (world_vec2){-50, -50};
    w->floor.max = (world_vec2){50, 50};
    return w;
}

static int add_material(world_db *w, const char *name, double light)
{
    w->materials = realloc(w->materials, sizeof *w->materials * (size_t)(w->nmaterials + 1));
    assert_non_null(w->materials);
    world_material *m = &w->materials[w->nmaterials];
    memset(m, 0, sizeof *m);
    snprintf(m->name, sizeof m->name, "%s", name);
    m->light_reflectivity = light;
    m->sound_reflectivity = 0.9;
    m->friction = 0.8;
    return w->nmaterials++;
}

/* An axis-aligned box obstacle [x0, x1] x [y0, y1] x [zb, zt]. */
static int add_box(world_db *w, const char *name, double x0, double y0, double x1,
                   double y1, double zb, double zt, int material)
{
    w->obstacles = realloc(w->obstacles, sizeof *w->obstacles * (size_t)(w->nobstacles + 1));
    assert_non_null(w->obstacles);
    world_obstacle *o = &w->obstacles[w->nobstacles];
    memset(o, 0, sizeof *o);
    snprintf(o->name, sizeof o->name, "%s", name);
    o->shape.n = 4;
    o->shape.v = malloc(4 * sizeof *o->shape.v);
    assert_non_null(o->shape.v);
    o->shape.v[0] = (world_vec2){x0, y0};
    o->shape.v[1] = (world_vec2){x1, y0};
    o->shape.v[2] = (world_vec2){x1, y1};
    o->shape.v[3] = (world_vec2){x0, y1};
    o->z_bottom = zb;
    o->z_top = zt;
    o->material = material;
    return w->nobstacles++;
}

/* The MARIE cart (outline x -0.2..0.8, y -0.3..0.3, z 0.08..0.5), no sensors. */
static int add_type(world_db *w, const char *name)
{
    w->types = realloc(w->types, sizeof *w->types * (size_t)(w->ntypes + 1));
    assert_non_null(w->types);
    world_robot_type_default(&w->types[w->ntypes]);
    snprintf(w->types[w->ntypes].name, WORLD_NAME_MAX, "%s", name);
    return w->ntypes++;
}

/* Adds a sensor of kind k (defaults) at (x, y, z, yaw) on type t; returns it. */
static world_sensor_def *add_sensor(world_db *w, int t, world_sensor_kind k, const char *name,
                                  double x, double y, double z, double yaw)
{
    world_robot_type *ty = &w->types[t];
    ty->sensors = realloc(ty->sensors, sizeof *ty->sensors * (size_t)(ty->nsensors + 1));
    assert_non_null(ty->sensors);
    world_sensor_def *d = &ty->sensors[ty->nsensors++];
    world_sensor_default(d, k);
    snprintf(d->name, sizeof d->name, "%s", name);
    d->x = x;
    d->y = y;
    d->z = z;
    d->yaw = yaw;
    return d;
}

static int add_robot(world_db *w, const char *name, int type, double x, double y, double yaw)
{
    w->robots = realloc(w->robots, sizeof *w->robots * (size_t)(w->nrobots + 1));
    assert_non_null(w->robots);
    world_robot *r = &w->robots[w->nrobots];
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    r->type = type;
    r->x = x;
    r->y = y;
    r->yaw = yaw;
    return w->nrobots++;
}

/* A world with its scene and sensors. */
typedef struct rig {
    world_db *w;
    sensors_scene *scene;
    sensors_sim *ss;
} rig;

static rig rig_start(world_db *w, uint64_t seed)
{
    char err[512] = "";
    rig r = {.w = w};
    r.scene = sensors_scene_create(w, err, sizeof err);
    if (!r.scene)
        fail_msg("scene: %s", err);
    r.ss = sensors_sim_create(w, r.scene, seed, err, sizeof err);
    if (!r.ss)
        fail_msg("sensors: %s", err);
    return r;
}

static void rig_end(rig *r)
{
    sensors_sim_destroy(r->ss);
    sensors_scene_destroy(r->scene);
    world_free(r->w);
    free(r->w);
}

static void place(rig *r, int robot, double x, double y, double yaw)
{
    sensors_scene_set_pose(r->scene, robot, x, y, yaw);
    sensors_scene_commit(r->scene);
}

/* A laser of fov, beams and noise at the cart's (0.5, 0, z), looking ahead. */
static world_sensor_def *add_laser(world_db *w, int t, const char *name, double z, double fov,
                                 int beams, double noise)
{
    world_sensor_def *d = add_sensor(w, t, WORLD_SENSOR_LASER, name, 0.5, 0.0, z, 0.0);
    d->u.laser.fov = fov;
    d->u.laser.beams = beams;
    d->u.laser.range_noise = noise;
    return d;
}

/* --- the scene ------------------------------------------------------------ */

/* Rays against a wall, the floor and a robot; names, normals and materials. */
static void test_scene_cast(void **state)
{
    (void)state;
    world_db *w = world_new();
    int floor = add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    int oil = add_material(w, "oil", 0.3);
    w->floor.material = floor;
    w->floor.nregions = 1;
    w->floor.regions = calloc(1, sizeof *w->floor.regions);
    w->floor.regions[0].material = oil;
    w->floor.regions[0].shape.n = 4;
    w->floor.regions[0].shape.v = malloc(4 * sizeof(world_vec2));
    memcpy(w->floor.regions[0].shape.v,
           (world_vec2[]){{0, -1}, {1, -1}, {1, 1}, {0, 1}}, 4 * sizeof(world_vec2));
    add_box(w, "wall", 2.0, -5.0, 2.5, 5.0, 0.0, 2.0, concrete);
    int t = add_type(w, "cart");
    add_robot(w, "a", t, -3.0, 0.0, 0.0);
    rig r = rig_start(w, 1);

    sensors_hit h;
    /* Straight at the wall face x = 2 from x = 0.25: 1.75 m, normal -x. */
    double org[3] = {0.25, 0.5, 1.0}, east[3] = {1, 0, 0};
    assert_true(sensors_cast(r.scene, org, east, 100.0, -1, &h));
    assert_float_equal(h.t, 1.75, 1e-9);
    assert_float_equal(h.p[0], 2.0, 1e-9);
    assert_float_equal(h.n[0], -1.0, 1e-12);
    assert_int_equal(h.obstacle, 0);
    assert_int_equal(h.robot, -1);
    assert_int_equal(h.material, concrete);
    assert_string_equal(sensors_surface_name(r.scene, h.obstacle, h.robot), "wall");
    /* Out of reach: nothing. */
    assert_false(sensors_cast(r.scene, org, east, 1.7, -1, &h));

    /* Down at 30 degrees from z = 0.5: the floor at 0.5 / sin 30 = 1 m, on the oil patch. */
    double down[3] = {cos(30 * DEG), 0, -sin(30 * DEG)};
    double o2[3] = {0.0, 0.0, 0.5};
    assert_true(sensors_cast(r.scene, o2, down, 100.0, -1, &h));
    assert_float_equal(h.t, 1.0, 1e-12);
    assert_float_equal(h.p[0], cos(30 * DEG), 1e-12);
    assert_float_equal(h.p[2], 0.0, 0.0);
    assert_float_equal(h.n[2], 1.0, 0.0);
    assert_int_equal(h.obstacle, -1);
    assert_int_equal(h.robot, -1);
    assert_int_equal(h.material, oil);
    assert_string_equal(sensors_surface_name(r.scene, -1, -1), "floor");
    /* Beyond the patch (x > 1) the floor's own material. */
    double down2[3] = {cos(20 * DEG), 0, -sin(20 * DEG)};
    assert_true(sensors_cast(r.scene, o2, down2, 100.0, -1, &h));
    assert_float_equal(h.t, 0.5 / sin(20 * DEG), 1e-12);
    assert_int_equal(h.material, floor);

    /* West from x = 0: the cart's front face at -3 + 0.8 = -2.2, normal +x. */
    double west[3] = {-1, 0, 0}, o3[3] = {0.0, 0.1, 0.3};
    assert_true(sensors_cast(r.scene, o3, west, 100.0, -1, &h));
    assert_float_equal(h.t, 2.2, 1e-6);
    assert_float_equal(h.n[0], 1.0, 1e-12);
    assert_int_equal(h.robot, 0);
    assert_string_equal(sensors_surface_name(r.scene, -1, 0), "a");
    /* Ignoring the cart: nothing behind it (no floor on a level ray). */
    assert_false(sensors_cast(r.scene, o3, west, 100.0, 0, &h));

    /* Turned by 90 degrees the cart spans x -3.3..-2.7: its left side at -2.7. */
    place(&r, 0, -3.0, 0.0, 90 * DEG);
    assert_true(sensors_cast(r.scene, o3, west, 100.0, -1, &h));
    assert_float_equal(h.t, 2.7, 1e-6);
    assert_float_equal(h.n[0], 1.0, 1e-6);
    /* A non-finite pose is refused: the cart stays. */
    place(&r, 0, NAN, 0.0, 0.0);
    assert_true(sensors_cast(r.scene, o3, west, 100.0, -1, &h));
    assert_float_equal(h.t, 2.7, 1e-6);
    /* Non-finite rays meet nothing. */
    double bad[3] = {NAN, 0, 0};
    assert_false(sensors_cast(r.scene, o3, bad, 100.0, -1, &h));
    rig_end(&r);
}

/* --- laser and ideal range ------------------------------------------------ */

/*
 * The mount sits at the world origin, 2 m from the wall face x = 2: beam a
 * meets the wall at 2 / cos(a), with intensity 0.6 cos(a) / (2 / cos a)^2.
 * The mount is inside its own cart's outline: the cart is never seen.
 */
static void test_laser_wall(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    add_box(w, "wall", 2.0, -40.0, 2.5, 40.0, 0.0, 2.5, concrete);
    int t = add_type(w, "cart");
    world_sensor_def *d = add_laser(w, t, "laser", 0.3, 120 * DEG, 121, 0.0);
    const double thr = d->u.laser.intensity_threshold, max_range = d->u.laser.max_range;
    add_robot(w, "a", t, -0.5, 0.0, 0.0);
    rig r = rig_start(w, 7);

    sensors_sample_all(r.ss, 0.0);
    const sensors_reading *rd = sensors_get(r.ss, 0, 0);
    assert_non_null(rd);
    assert_int_equal(rd->kind, WORLD_SENSOR_LASER);
    assert_int_equal(rd->nbeams, 121);
    assert_float_equal(rd->t, 0.0, 0.0);
    assert_float_equal(rd->mount[0], 0.0, 1e-15);
    assert_float_equal(rd->mount[2], 0.3, 0.0);
    for (int i = 0; i < 121; i++) {
        double a = (-60.0 + i) * DEG;
        assert_float_equal(rd->angles[i], a, 1e-12);
        double expect = 2.0 / cos(a);
        assert_float_equal(rd->ranges[i], expect, 1e-3);
        assert_float_equal(rd->intensities[i], 0.6 * cos(a) / (expect * expect), 1e-9);
    }

    /*
     * Turned by 30 degrees about the mount, beam a meets the wall at
     * 2 / cos(a + 30 deg) when its return 0.6 cos^3(a + 30) / 4 passes the
     * threshold (and the range is within 30 m); the beam at +90 never meets it.
     */
    place(&r, 0, -0.5 * cos(30 * DEG), -0.5 * sin(30 * DEG), 30 * DEG);
    sensors_sample_all(r.ss, 0.1);
    int returned = 0;
    for (int i = 0; i < 121; i++) {
        double th = (-30.0 + i) * DEG, c = cos(th);
        double expect = i == 120 ? INFINITY : 2.0 / c;
        bool seen = expect <= max_range && 0.6 * c * c * c / 4.0 >= thr;
        if (seen) {
            assert_float_equal(rd->ranges[i], expect, 1e-3);
            returned++;
        } else {
            assert_true(isnan(rd->ranges[i]));
            assert_float_equal(rd->intensities[i], 0.0, 0.0);
        }
    }
    assert_true(returned > 100 && returned < 120);
    rig_end(&r);
}

/* The noisy laser: over 1000 scans, mean and spread match range_noise. */
static void test_laser_noise(void **state)
{
    (void)state;
    const double sigma = 0.01;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    add_box(w, "wall", 2.0, -40.0, 2.5, 40.0, 0.0, 2.5, concrete);
    int t = add_type(w, "cart");
    add_laser(w, t, "laser", 0.3, 120 * DEG, 121, sigma);
    add_robot(w, "a", t, -0.5, 0.0, 0.0);
    rig r = rig_start(w, 12345);

    const int scans = 1000;
    double s1 = 0, s2 = 0, p1 = 0, p2 = 0;
    long pooled = 0;
    for (int k = 0; k < scans; k++) {
        sensors_sample_all(r.ss, 0.1 * k);
        const sensors_reading *rd = sensors_get(r.ss, 0, 0);
        double e = rd->ranges[60] - 2.0; /* the beam straight ahead */
        s1 += e;
        s2 += e * e;
        for (int i = 0; i < rd->nbeams; i++) {
            double ei = rd->ranges[i] - 2.0 / cos(rd->angles[i]);
            p1 += ei;
            p2 += ei * ei;
            pooled++;
        }
    }
    double mean = s1 / scans, sd = sqrt(s2 / scans - mean * mean);
    /* The mean of 1000 draws is within 4 sigma / sqrt(1000) = 1.3 mm of the truth. */
    assert_float_equal(mean, 0.0, 4.0 * sigma / sqrt(scans));
    /* The spread of a sample standard deviation is sigma / sqrt(2 n): 2.2 %. */
    assert_float_equal(sd, sigma, 4.0 * sigma / sqrt(2.0 * scans));
    double pm = p1 / (double)pooled, psd = sqrt(p2 / (double)pooled - pm * pm);
    assert_float_equal(pm, 0.0, 4.0 * sigma / sqrt((double)pooled));
    assert_float_equal(psd, sigma, 4.0 * sigma / sqrt(2.0 * (double)pooled));
    rig_end(&r);
}

/*
 * A table top 0.70..0.75 m over x 1.5..2.5, a wall at x = 4 behind it
 * (distances from the mount at the origin): the laser at 0.3 m passes under
 * the top and meets the wall at 4 m, the one at 0.72 m meets the table's
 * edge at 1.5 m.
 */
static void test_laser_table(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    int wood = add_material(w, "wood", 0.5);
    add_box(w, "table_top", 1.5, -1.0, 2.5, 1.0, 0.70, 0.75, wood);
    add_box(w, "wall", 4.0, -40.0, 4.5, 40.0, 0.0, 2.5, concrete);
    int t = add_type(w, "cart");
    add_laser(w, t, "low", 0.3, 20 * DEG, 21, 0.0);
    add_laser(w, t, "high", 0.72, 20 * DEG, 21, 0.0);
    add_robot(w, "a", t, -0.5, 0.0, 0.0);
    rig r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.0);
    const sensors_reading *low = sensors_get(r.ss, 0, 0), *high = sensors_get(r.ss, 0, 1);
    for (int i = 0; i < 21; i++) {
        double a = low->angles[i];
        /* Every beam of +-10 deg meets the table's edge within |y| < 1 m. */
        assert_float_equal(low->ranges[i], 4.0 / cos(a), 1e-3);
        assert_float_equal(high->ranges[i], 1.5 / cos(a), 1e-3);
    }
    /* The ideal sensor at the same heights says the same, exactly. */
    rig_end(&r);

    w = world_new();
    add_material(w, "floor", 0.4);
    concrete = add_material(w, "concrete", 0.6);
    wood = add_material(w, "wood", 0.5);
    add_box(w, "table_top", 1.5, -1.0, 2.5, 1.0, 0.70, 0.75, wood);
    add_box(w, "wall", 4.0, -40.0, 4.5, 40.0, 0.0, 2.5, concrete);
    t = add_type(w, "cart");
    add_sensor(w, t, WORLD_SENSOR_IDEAL, "low", 0.5, 0.0, 0.3, 0.0);
    add_sensor(w, t, WORLD_SENSOR_IDEAL, "high", 0.5, 0.0, 0.72, 0.0);
    world_sensor_def *down = add_sensor(w, t, WORLD_SENSOR_IDEAL, "down", 0.5, 0.0, 0.3, 0.0);
    down->pitch = -10 * DEG; /* meets the floor at 0.3 / sin(10 deg) = 1.728 m */
    world_sensor_def *shortr = add_sensor(w, t, WORLD_SENSOR_IDEAL, "short", 0.5, 0.0, 0.3, 0.0);
    shortr->u.laser.max_range = 3.0; /* the wall at 4 m is out of reach */
    add_robot(w, "a", t, -0.5, 0.0, 0.0);
    r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.0);
    assert_float_equal(sensors_get(r.ss, 0, 0)->range, 4.0, 1e-9);
    assert_float_equal(sensors_get(r.ss, 0, 1)->range, 1.5, 1e-9);
    assert_float_equal(sensors_get(r.ss, 0, 2)->range, 0.3 / sin(10 * DEG), 1e-9);
    assert_true(isnan(sensors_get(r.ss, 0, 3)->range));
    rig_end(&r);
}

/*
 * Glass (light reflectivity 0.05) with the laser's default threshold: at
 * 8 m its return 0.05 / 64 = 7.8e-4 is too weak, at 1 m (0.05) it is seen;
 * concrete (0.6) is seen just inside the default maximum range.
 */
static void test_laser_glass(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int glass = add_material(w, "glass", 0.05);
    int concrete = add_material(w, "concrete", 0.6);
    add_box(w, "glass_wall", 8.0, -40.0, 8.05, 40.0, 0.0, 3.0, glass);
    int t = add_type(w, "cart");
    world_sensor_def *d = add_sensor(w, t, WORLD_SENSOR_LASER, "laser", 0.5, 0.0, 0.3, 0.0);
    const double max_range = d->u.laser.max_range;
    /* Its face 5 cm inside the maximum range of b's laser (mount at x = -1). */
    const double face = -1.0 - (max_range - 0.05);
    add_box(w, "far_wall", face - 1.0, -40.0, face, 40.0, 0.0, 3.0, concrete);
    add_robot(w, "a", t, -0.5, 0.0, 0.0);        /* mount at x = 0, looking east */
    add_robot(w, "b", t, -0.5, 20.0, 180 * DEG); /* mount at (-1, 20), looking west */
    rig r = rig_start(w, 3);
    sensors_sample_all(r.ss, 0.0);
    const sensors_reading *rd = sensors_get(r.ss, 0, 0);
    int mid = rd->nbeams / 2;
    assert_float_equal(rd->angles[mid], 0.0, 1e-12);
    assert_true(isnan(rd->ranges[mid]));
    /* Robot b sees the concrete wall near its maximum range. */
    const sensors_reading *rb = sensors_get(r.ss, 1, 0);
    assert_false(isnan(rb->ranges[mid]));
    assert_float_equal(rb->ranges[mid], max_range - 0.05, 5.0 * d->u.laser.range_noise);

    /* 1 m from the glass. */
    place(&r, 0, 6.5, 0.0, 0.0);
    sensors_sample_all(r.ss, 0.1);
    assert_false(isnan(rd->ranges[mid]));
    assert_float_equal(rd->ranges[mid], 1.0, 5.0 * d->u.laser.range_noise + 1e-6);
    assert_float_equal(rd->intensities[mid], 0.05, 1e-9);
    rig_end(&r);
}

/*
 * Two carts face each other: a at (-0.5, 0, 0) with its laser at the
 * origin, b at (2.5, 0, 180 deg) with its laser at (2, 0) looking west.
 * b's rear face is at x = 2.5 - 0.8 = 1.7; a's front face at -0.5 + 0.8 = 0.3:
 * each sees the other at 1.7 m straight ahead, at 1.7 / cos(a) for the beams
 * that meet the 0.6 m wide face, and never its own outline around the mount.
 */
static void check_face_to_face(const rig *r, int ra, int rb)
{
    const int ids[2] = {ra, rb};
    for (int k = 0; k < 2; k++) {
        const sensors_reading *rd = sensors_get(r->ss, ids[k], 0);
        for (int i = 0; i < rd->nbeams; i++) {
            double a = rd->angles[i];
            if (fabs(1.7 * tan(a)) < 0.29)
                assert_float_equal(rd->ranges[i], 1.7 / cos(a), 1e-3);
            else
                assert_true(isnan(rd->ranges[i]) || rd->ranges[i] > 1.7);
        }
    }
    /* The ray from a's mount hits b, skipping a; without skipping, a's own face. */
    const double *m = sensors_get(r->ss, ra, 0)->mount;
    double org[3] = {m[0], m[1], m[2]}, dir[3] = {1, 0, 0};
    sensors_hit h;
    assert_true(sensors_cast(r->scene, org, dir, 10.0, ra, &h));
    assert_int_equal(h.robot, rb);
    assert_float_equal(h.t, 1.7, 1e-6);
    assert_true(sensors_cast(r->scene, org, dir, 10.0, -1, &h));
    assert_int_equal(h.robot, ra);
    assert_float_equal(h.t, 0.3, 1e-6);
}

static void test_laser_other_robot(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int t = add_type(w, "cart");
    add_laser(w, t, "laser", 0.3, 90 * DEG, 91, 0.0);
    add_robot(w, "a", t, -0.5, 0.0, 0.0);
    add_robot(w, "b", t, 2.5, 0.0, 180 * DEG);
    rig r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.0);
    check_face_to_face(&r, 0, 1);
    /* Moved 1 m back, b is seen at 2.7 m. */
    place(&r, 1, 3.5, 0.0, 180 * DEG);
    sensors_sample_all(r.ss, 0.1);
    assert_float_equal(sensors_get(r.ss, 0, 0)->ranges[45], 2.7, 1e-3);
    rig_end(&r);
}

/*
 * Poses made current with sensors_scene_commit_poses(): the sensor layer
 * brings Embree's tree up to date itself before a ray could meet a moved
 * robot, and the geometric sensors see the pose at once.
 */
static void test_commit_poses(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int t = add_type(w, "cart");
    add_laser(w, t, "laser", 0.3, 90 * DEG, 91, 0.0);
    add_sensor(w, t, WORLD_SENSOR_COLLISION, "bumper", 0, 0, 0, 0);
    add_robot(w, "a", t, -0.5, 0.0, 0.0);
    add_robot(w, "b", t, 2.5, 0.0, 180 * DEG);
    rig r = rig_start(w, 1);
    /* a alone moves: its own laser does not see it; b's laser sees it moved. */
    sensors_scene_set_pose(r.scene, 0, -1.5, 0.0, 0.0);
    sensors_scene_commit_poses(r.scene);
    assert_int_equal(sensors_step(r.ss, 0.0), 4);
    /* b's front (outline x up to 0.8 from its origin) faces a's front at -0.7. */
    assert_float_equal(sensors_get(r.ss, 1, 0)->ranges[45], 2.5 - 0.5 - (-1.5 + 0.8), 1e-3);
    assert_float_equal(sensors_get(r.ss, 0, 0)->ranges[45], 2.5 - 0.8 - (-1.5 + 0.5), 1e-3);
    /* b moved onto a's front: a's bumper touches at its next sample. */
    sensors_scene_set_pose(r.scene, 1, -1.5 + 0.8 + 0.8, 0.0, 180 * DEG);
    sensors_scene_commit_poses(r.scene);
    double next = sensors_next_time(r.ss);
    assert_float_equal(next, 0.01, 1e-12);
    sensors_step(r.ss, next);
    assert_true(sensors_get(r.ss, 0, 1)->contact);
    assert_int_equal(sensors_get(r.ss, 0, 1)->contact_robot, 1);
    rig_end(&r);
}

/* More robots than mask bits: the filter keeps each laser off its own cart. */
static void test_laser_many_robots(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int t = add_type(w, "cart");
    add_laser(w, t, "laser", 0.3, 90 * DEG, 91, 0.0);
    char name[16];
    for (int i = 0; i < 33; i++) {
        snprintf(name, sizeof name, "r%d", i);
        /* Rows far apart along y; the last two face each other at y = 0. */
        double y = i < 31 ? 10.0 + 2.0 * i : 0.0;
        double x = i == 32 ? 2.5 : -0.5;
        add_robot(w, name, t, x, y, i == 32 ? 180 * DEG : 0.0);
    }
    rig r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.0);
    check_face_to_face(&r, 31, 32);
    /* A cart of the rows sees nothing straight ahead, and never itself. */
    const sensors_reading *r0 = sensors_get(r.ss, 0, 0);
    assert_true(isnan(r0->ranges[45]));
    rig_end(&r);
}

/* Same seed: bit-identical scans; another seed: other noise. */
static void test_laser_seed(void **state)
{
    (void)state;
    double first[3][121];
    const uint64_t seeds[3] = {42, 42, 43};
    for (int k = 0; k < 3; k++) {
        world_db *w = world_new();
        add_material(w, "floor", 0.4);
        int concrete = add_material(w, "concrete", 0.6);
        add_box(w, "wall", 2.0, -40.0, 2.5, 40.0, 0.0, 2.5, concrete);
        int t = add_type(w, "cart");
        add_laser(w, t, "laser", 0.3, 120 * DEG, 121, 0.02);
        add_laser(w, t, "laser2", 0.3, 120 * DEG, 121, 0.02);
        add_robot(w, "a", t, -0.5, 0.0, 0.0);
        rig r = rig_start(w, seeds[k]);
        for (int s = 0; s < 5; s++)
            sensors_sample_all(r.ss, 0.1 * s);
        memcpy(first[k], sensors_get(r.ss, 0, 0)->ranges, sizeof first[k]);
        /* Two sensors of one robot draw from different streams. */
        assert_memory_not_equal(first[k], sensors_get(r.ss, 0, 1)->ranges, sizeof first[k]);
        rig_end(&r);
    }
    assert_memory_equal(first[0], first[1], sizeof first[0]);
    assert_memory_not_equal(first[0], first[2], sizeof first[0]);
}

/* --- collision zones ------------------------------------------------------- */

static void test_collision(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    add_box(w, "wall", 2.0, -40.0, 3.0, 40.0, 0.0, 2.0, concrete);
    add_box(w, "shelf", -10.0, -10.0, -5.0, 10.0, 0.7, 0.75, concrete); /* above the carts */
    int t = add_type(w, "cart");
    add_sensor(w, t, WORLD_SENSOR_COLLISION, "front", 0, 0, 0, 0)->u.collision.zone = WORLD_ZONE_FRONT;
    add_sensor(w, t, WORLD_SENSOR_COLLISION, "rear", 0, 0, 0, 0)->u.collision.zone = WORLD_ZONE_REAR;
    add_sensor(w, t, WORLD_SENSOR_COLLISION, "left", 0, 0, 0, 0)->u.collision.zone = WORLD_ZONE_LEFT;
    add_sensor(w, t, WORLD_SENSOR_COLLISION, "right", 0, 0, 0, 0)->u.collision.zone = WORLD_ZONE_RIGHT;
    world_sensor_def *wh = add_sensor(w, t, WORLD_SENSOR_COLLISION, "whisker", 0, 0, 0, 0);
    wh->u.collision.zone = WORLD_ZONE_FRONT;
    wh->u.collision.margin = 0.1;
    /* Front face at 1.2 + 0.8 = 2.0: touching the wall. */
    int a = add_robot(w, "a", t, 1.2, 0.0, 0.0);
    int b = add_robot(w, "b", t, -20.0, 0.0, 0.0);
    rig r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.0);
#define CONTACT(robot, zone) (sensors_get(r.ss, robot, zone)->contact)
    assert_true(CONTACT(a, 0));
    assert_int_equal(sensors_get(r.ss, a, 0)->contact_obstacle, 0);
    assert_int_equal(sensors_get(r.ss, a, 0)->contact_robot, -1);
    assert_false(CONTACT(a, 1));
    assert_false(CONTACT(a, 2));
    assert_false(CONTACT(a, 3));
    assert_true(CONTACT(a, 4));

    /* 5 cm off the wall: only the whisker (margin 0.1 m) feels it. */
    place(&r, a, 1.15, 0.0, 0.0);
    sensors_sample_all(r.ss, 0.01);
    assert_false(CONTACT(a, 0));
    assert_true(CONTACT(a, 4));
    /* 15 cm off: nothing. */
    place(&r, a, 1.05, 0.0, 0.0);
    sensors_sample_all(r.ss, 0.02);
    assert_false(CONTACT(a, 4));

    /* Turned left by 90 deg, its right side (x = 1.7 + 0.3) flush with the wall. */
    place(&r, a, 1.7, 0.0, 90 * DEG);
    sensors_sample_all(r.ss, 0.03);
    assert_true(CONTACT(a, 3));
    assert_false(CONTACT(a, 0));
    assert_false(CONTACT(a, 1));
    assert_false(CONTACT(a, 2));
    /* 5 cm into the wall: the front's right end is in it as well. */
    place(&r, a, 1.75, 0.0, 90 * DEG);
    sensors_sample_all(r.ss, 0.035);
    assert_true(CONTACT(a, 3));
    assert_true(CONTACT(a, 0));
    assert_true(CONTACT(a, 1));
    assert_false(CONTACT(a, 2));

    /* Under the shelf (z 0.7..0.75 above the cart's 0.5 m top): no contact. */
    place(&r, a, -7.0, 0.0, 0.0);
    sensors_sample_all(r.ss, 0.04);
    for (int z = 0; z < 5; z++)
        assert_false(CONTACT(a, z));

    /* b side by side on a's left: b's right face y = 0.6 - 0.3 touches a's left face 0.3. */
    place(&r, a, 0.0, 0.0, 0.0);
    place(&r, b, 0.0, 0.6, 0.0);
    sensors_sample_all(r.ss, 0.05);
    assert_true(CONTACT(a, 2));
    assert_int_equal(sensors_get(r.ss, a, 2)->contact_robot, b);
    assert_int_equal(sensors_get(r.ss, a, 2)->contact_obstacle, -1);
    assert_true(CONTACT(b, 3));
    assert_false(CONTACT(a, 3));
    assert_false(CONTACT(a, 0));

    /* The plant's bumper is or'ed in. */
    place(&r, b, -20.0, 0.0, 0.0);
    sensors_set_contact(r.ss, a, WORLD_ZONE_REAR, true);
    sensors_sample_all(r.ss, 0.06);
    assert_true(CONTACT(a, 1));
    assert_int_equal(sensors_get(r.ss, a, 1)->contact_obstacle, -1);
    assert_false(CONTACT(a, 2));
    sensors_set_contact(r.ss, a, WORLD_ZONE_REAR, false);
    sensors_sample_all(r.ss, 0.07);
    assert_false(CONTACT(a, 1));
#undef CONTACT
    rig_end(&r);
}

/* --- grid lines and transponders ------------------------------------------ */

static world_db *grid_world(double spacing, double orientation, world_vec2 origin)
{
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    w->floor.grid = (world_grid){.enabled = true, .spacing = spacing, .line_width = 0.02,
                               .orientation = orientation, .origin = origin};
    int t = add_type(w, "cart");
    add_sensor(w, t, WORLD_SENSOR_GRIDLINE, "grid", 0.3, 0.0, 0.02, 0.0)->u.gridline.width = 0.1;
    return w;
}

/*
 * Driving the detector over d = 3.3 m from a line of a grid of s = 0.5 m
 * crosses floor(d / s) = 6 lines, sampled at 100 Hz at 1 m/s.
 */
static void drive(rig *r, double x0, double y0, double heading, double d, double dt)
{
    int n = (int)llround(d / 0.01);
    for (int i = 0; i <= n; i++) {
        double s = d * i / n;
        place(r, 0, x0 + s * cos(heading), y0 + s * sin(heading), heading);
        sensors_step(r->ss, dt * i);
    }
}

static void test_gridline_crossings(void **state)
{
    (void)state;
    world_db *w = grid_world(0.5, 0.0, (world_vec2){0, 0});
    /* Detector at (0, 0.25): on line 0 of the lines x = k s, between the lines y = k s. */
    add_robot(w, "a", 0, -0.3, 0.25, 0.0);
    rig r = rig_start(w, 1);
    drive(&r, -0.3, 0.25, 0.0, 3.3, 0.01);
    const sensors_reading *g = sensors_get(r.ss, 0, 0);
    assert_int_equal(g->crossings, (int)floor(3.3 / 0.5));
    assert_float_equal(g->t, 3.3, 1e-9);
    rig_end(&r);

    /* A grid turned by 30 deg about (1, 2), driven across its first family at 120 deg. */
    const double th = 30 * DEG, s = 0.4, d = 2.9;
    w = grid_world(s, th, (world_vec2){1, 2});
    /* Start the detector on line 0 of family 0, a quarter spacing along it from family 1. */
    double dx = 1 + 0.25 * s * cos(th), dy = 2 + 0.25 * s * sin(th);
    double hd = th + 90 * DEG;
    double x0 = dx - 0.3 * cos(hd), y0 = dy - 0.3 * sin(hd);
    add_robot(w, "a", 0, x0, y0, hd);
    r = rig_start(w, 1);
    drive(&r, x0, y0, hd, d, 0.01);
    assert_int_equal(sensors_get(r.ss, 0, 0)->crossings, (int)floor(d / s));
    /* On line 3 of family 0 (after 3 spacings): the line runs along the detector. */
    place(&r, 0, x0 + 3 * s * cos(hd), y0 + 3 * s * sin(hd), hd);
    sensors_sample_all(r.ss, 10.0);
    g = sensors_get(r.ss, 0, 0);
    assert_true(g->on_line);
    assert_int_equal(g->line_family, 0);
    assert_int_equal(g->line, 3);
    assert_float_equal(g->offset, 0.0, 0.0);
    rig_end(&r);
}

/* Which line is under the detector, and its offset along the sensing axis. */
static void test_gridline_offset(void **state)
{
    (void)state;
    world_db *w = grid_world(1.0, 0.0, (world_vec2){0, 0});
    add_robot(w, "a", 0, 0.0, 0.0, 0.0);
    rig r = rig_start(w, 1);
    /* Detector at (2.5, 1.03), heading east: line y = 1 is 3 cm to its right. */
    place(&r, 0, 2.2, 1.03, 0.0);
    sensors_sample_all(r.ss, 0.0);
    const sensors_reading *g = sensors_get(r.ss, 0, 0);
    assert_true(g->on_line);
    assert_int_equal(g->line_family, 0);
    assert_int_equal(g->line, 1);
    assert_float_equal(g->offset, -0.03, 1e-12);
    /* Heading 45 deg, detector at (2.5, -1.98): line y = -2 meets its axis
       (-sin 45, cos 45) at tau = -0.02 / cos 45 = -0.0283 m. */
    place(&r, 0, 2.5 - 0.3 * cos(45 * DEG), -1.98 - 0.3 * sin(45 * DEG), 45 * DEG);
    sensors_sample_all(r.ss, 0.01);
    assert_true(g->on_line);
    assert_int_equal(g->line_family, 0);
    assert_int_equal(g->line, -2);
    assert_float_equal(g->offset, -0.02 / cos(45 * DEG), 1e-12);
    /* Width 0.1 and line width 0.02: 7 cm off the line is off it. */
    place(&r, 0, 2.2, 1.07, 0.0);
    sensors_sample_all(r.ss, 0.02);
    assert_false(g->on_line);
    assert_true(isnan(g->offset));
    /* Heading north across x = 3 from (3, 0.5): family 1, line 3, 4 cm to the left
       along the axis (-1, 0), i.e. the line centre at x = 3 is at tau = 0.04. */
    place(&r, 0, 3.04, 0.5 - 0.3, 90 * DEG);
    sensors_sample_all(r.ss, 0.03);
    assert_true(g->on_line);
    assert_int_equal(g->line_family, 1);
    assert_int_equal(g->line, 3);
    assert_float_equal(g->offset, 0.04, 1e-12);
    rig_end(&r);
}

/*
 * Transponders 7 at (1.5, 0.8), 9 at (1.6, 0.6), 11 at (1.9, 0.75); a cart at
 * (1, 0.5, 30 deg) has its reader (0.5 m ahead) at (1.433, 0.75): 7 is the
 * nearest (8.4 cm), 9 is within 0.3 m too (22 cm), 11 is not (47 cm). In
 * the cart's frame 7 is at R(-30 deg) (0.5, 0.3).
 */
static void test_transponder(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    w->floor.ntransponders = 3;
    w->floor.transponders = calloc(3, sizeof *w->floor.transponders);
    w->floor.transponders[0] = (world_transponder){11, {1.9, 0.75}};
    w->floor.transponders[1] = (world_transponder){7, {1.5, 0.8}};
    w->floor.transponders[2] = (world_transponder){9, {1.6, 0.6}};
    int t = add_type(w, "cart");
    add_sensor(w, t, WORLD_SENSOR_TRANSPONDER, "tag", 0.5, 0.0, 0.05, 0.0)->u.transponder.radius = 0.3;
    const double yaw = 30 * DEG;
    add_robot(w, "a", t, 1.0, 0.5, yaw);
    rig r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.0);
    const sensors_reading *tr = sensors_get(r.ss, 0, 0);
    assert_true(tr->found);
    assert_int_equal(tr->id, 7);
    assert_float_equal(tr->rel_x, cos(yaw) * 0.5 + sin(yaw) * 0.3, 1e-12);
    assert_float_equal(tr->rel_y, -sin(yaw) * 0.5 + cos(yaw) * 0.3, 1e-12);

    /* Heading east from (1.1, 0.6): the reader at (1.6, 0.6) sits on 9. */
    place(&r, 0, 1.1, 0.6, 0.0);
    sensors_sample_all(r.ss, 0.01);
    assert_true(tr->found);
    assert_int_equal(tr->id, 9);
    assert_float_equal(tr->rel_x, 0.5, 1e-12);
    assert_float_equal(tr->rel_y, 0.0, 1e-12);

    /* Far away: nothing. */
    place(&r, 0, -5.0, 0.0, 0.0);
    sensors_sample_all(r.ss, 0.02);
    assert_false(tr->found);
    assert_true(isnan(tr->rel_x));
    rig_end(&r);
}

/* --- the clock ------------------------------------------------------------- */

/*
 * A laser at 10 Hz, a grid detector at 100 Hz: each samples when its period
 * is due, and keeps the time of its latest reading.
 */
static void test_schedule(void **state)
{
    (void)state;
    world_db *w = grid_world(1.0, 0.0, (world_vec2){0, 0});
    add_laser(w, 0, "laser", 0.3, 10 * DEG, 11, 0.0); /* sensor 1 */
    w->types[0].sensors[1].rate = 10.0;
    add_robot(w, "a", 0, 0.0, 0.5, 0.0);
    rig r = rig_start(w, 1);
    assert_float_equal(sensors_next_time(r.ss), 0.0, 0.0);
    assert_true(sensors_get(r.ss, 0, 0)->t < 0.0);
    assert_int_equal(sensors_step(r.ss, 0.0), 2);
    assert_float_equal(sensors_next_time(r.ss), 0.01, 1e-12);
    int samples = 0;
    for (int i = 1; i <= 100; i++)
        samples += sensors_step(r.ss, 0.001 * i);
    /* Steps at 1 ms..0.1 s: the detector at 10 ms..100 ms (10), the laser at 100 ms. */
    assert_int_equal(samples, 11);
    assert_float_equal(sensors_get(r.ss, 0, 0)->t, 0.1, 1e-12);
    assert_float_equal(sensors_get(r.ss, 0, 1)->t, 0.1, 1e-12);
    /* Not due: nothing samples. */
    assert_int_equal(sensors_step(r.ss, 0.1005), 0);
    /* A late step samples once and moves past it. */
    assert_int_equal(sensors_step(r.ss, 0.35), 2);
    assert_float_equal(sensors_next_time(r.ss), 0.36, 1e-12);
    assert_int_equal(sensors_step(r.ss, NAN), 0);
    rig_end(&r);
}

/*
 * Sonar firing groups: group g of G fires at (k + g / G) / rate, on every
 * robot at once. Two carts 3 m apart face each other with a front sonar
 * each: in the same group each hears the other's ping (crosstalk), in
 * different groups neither does.
 */
static void sonar_pair(int group_b, bool *a_hears_b, bool *b_hears_a)
{
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int ta = add_type(w, "cart_a"), tb = add_type(w, "cart_b");
    add_sensor(w, ta, WORLD_SENSOR_SONAR, "sonar", 0.8, 0.0, 0.3, 0.0);
    add_sensor(w, tb, WORLD_SENSOR_SONAR, "sonar", 0.8, 0.0, 0.3, 0.0)->u.sonar.group = group_b;
    add_robot(w, "a", ta, 0.0, 0.0, 0.0);
    add_robot(w, "b", tb, 4.6, 0.0, 180 * DEG);
    rig r = rig_start(w, 5);
    const sensors_reading *ra = sensors_get(r.ss, 0, 0), *rb = sensors_get(r.ss, 1, 0);
    double rate = w->types[ta].sensors[0].rate;
    int groups = 1 + (group_b > 0 ? group_b : 0);
    /* t = 0: group 0 fires; group g of G fires g / G of a period later. */
    assert_int_equal(sensors_step(r.ss, 0.0), groups == 1 ? 2 : 1);
    assert_float_equal(ra->t, 0.0, 0.0);
    if (groups > 1) {
        assert_true(rb->t < 0.0);
        assert_float_equal(sensors_next_time(r.ss), (double)group_b / groups / rate, 1e-12);
        assert_int_equal(sensors_step(r.ss, sensors_next_time(r.ss)), 1);
        assert_float_equal(rb->t, (double)group_b / groups / rate, 1e-12);
    }
    *a_hears_b = *b_hears_a = false;
    for (int i = 0; i < ra->nechoes; i++)
        *a_hears_b |= ra->echoes[i].tx_robot == 1;
    for (int i = 0; i < rb->nechoes; i++)
        *b_hears_a |= rb->echoes[i].tx_robot == 0;
    rig_end(&r);
}

static void test_sonar_groups(void **state)
{
    (void)state;
    bool ab, ba;
    sonar_pair(0, &ab, &ba);
    assert_true(ab);
    assert_true(ba);
    sonar_pair(1, &ab, &ba);
    assert_false(ab);
    assert_false(ba);
}

/* --- mounting at run time ---------------------------------------------------- */

/*
 * A wall whose face is at x = 2 m (2..2.5 x -5..5 m, 0..2 m high) and one
 * cart at the origin heading +x with a front bumper (sensor 0, 100 Hz),
 * which touches nothing: its front is at x = 0.8 m.
 */
static rig mount_rig_with(world_zone zone, bool ray)
{
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    add_box(w, "wall", 2.0, -5.0, 2.5, 5.0, 0.0, 2.0, concrete);
    int t = add_type(w, "cart");
    add_sensor(w, t, WORLD_SENSOR_COLLISION, "bumper", 0, 0, 0, 0)->u.collision.zone = zone;
    if (ray) /* sensor 1 of the type: an ideal ray at (0.5, 0, 0.3) */
        add_sensor(w, t, WORLD_SENSOR_IDEAL, "ray", 0.5, 0.0, 0.3, 0.0);
    add_robot(w, "a", t, 0.0, 0.0, 0.0);
    return rig_start(w, 1);
}

static rig mount_rig(void)
{
    return mount_rig_with(WORLD_ZONE_FRONT, false);
}

/* An ideal range sensor called name at (x, y, 0.3) looking along +x, rate Hz. */
static world_sensor_def ideal_def(const char *name, double x, double y, double rate)
{
    world_sensor_def d;
    world_sensor_default(&d, WORLD_SENSOR_IDEAL);
    snprintf(d.name, sizeof d.name, "%s", name);
    d.x = x;
    d.y = y;
    d.z = 0.3;
    d.rate = rate;
    return d;
}

/*
 * An ideal sensor mounted at (0.5, 0) of the cart facing the wall at
 * x = 2 reads 2 - 0.5 = 1.5 m. Mounted after the step at t = 0, its first
 * instant at 10 Hz is 0.1 s; unmounted, it no longer samples, its slot
 * stays and the sensors after it keep their indices.
 */
static void test_mount_ideal(void **state)
{
    (void)state;
    rig r = mount_rig();
    char err[512];
    assert_int_equal(sensors_count(r.ss, 0), 1);
    assert_int_equal(sensors_step(r.ss, 0.0), 1);
    world_sensor_def d = ideal_def("ray", 0.5, 0.0, 10.0);
    assert_int_equal(sensors_mount(r.ss, 0, &d, err, sizeof err), 1);
    d.x = 99.0; /* the def was copied */
    assert_int_equal(sensors_count(r.ss, 0), 2);
    const world_sensor_def *in = sensors_def(r.ss, 0, 1);
    assert_non_null(in);
    assert_string_equal(in->name, "ray");
    assert_float_equal(in->x, 0.5, 0.0);
    assert_int_equal(sensors_find(r.ss, 0, "ray"), 1);
    assert_int_equal(sensors_find(r.ss, 0, "bumper"), 0);
    assert_int_equal(sensors_find(r.ss, 0, "nothing"), -1);
    const sensors_reading *ray = sensors_get(r.ss, 0, 1);
    assert_non_null(ray);
    assert_int_equal(ray->kind, WORLD_SENSOR_IDEAL);
    assert_int_equal(ray->sensor, 1);
    assert_true(ray->t < 0.0);
    /* The bumper alone at 0.01 .. 0.09 s, both at 0.1 s. */
    for (int i = 1; i < 10; i++)
        assert_int_equal(sensors_step(r.ss, 0.01 * i), 1);
    assert_true(ray->t < 0.0);
    assert_float_equal(sensors_next_time(r.ss), 0.1, 1e-12);
    assert_int_equal(sensors_step(r.ss, 0.1), 2);
    assert_float_equal(ray->t, 0.1, 0.0);
    assert_float_equal(ray->range, 1.5, 1e-12);
    assert_float_equal(ray->mount[0], 0.5, 0.0);

    /* A second one 0.2 m to the left at 20 Hz: first at 0.15 s, also 1.5 m. */
    world_sensor_def d2 = ideal_def("ray2", 0.5, 0.2, 20.0);
    assert_int_equal(sensors_mount(r.ss, 0, &d2, err, sizeof err), 2);
    assert_float_equal(sensors_next_time(r.ss), 0.11, 1e-12);
    for (int i = 11; i < 15; i++)
        assert_int_equal(sensors_step(r.ss, 0.01 * i), 1);
    assert_int_equal(sensors_step(r.ss, 0.15), 2);
    const sensors_reading *ray2 = sensors_get(r.ss, 0, 2);
    assert_float_equal(ray2->t, 0.15, 0.0);
    assert_float_equal(ray2->range, 1.5, 1e-12);

    /* A copy of the first one's reading outlives it. */
    sensors_reading copy = {0};
    assert_int_equal(sensors_reading_copy(&copy, ray), 0);
    assert_int_equal(sensors_unmount(r.ss, 0, 1), 0);
    assert_int_equal(sensors_unmount(r.ss, 0, 1), -1);
    assert_null(sensors_get(r.ss, 0, 1));
    assert_null(sensors_def(r.ss, 0, 1));
    assert_int_equal(sensors_find(r.ss, 0, "ray"), -1);
    assert_int_equal(sensors_count(r.ss, 0), 3);
    assert_ptr_equal(sensors_get(r.ss, 0, 2), ray2);
    assert_int_equal(ray2->sensor, 2);
    char buf[1024];
    assert_true(sensors_reading_json(r.ss, &copy, false, buf, sizeof buf) > 0);
    assert_non_null(strstr(buf, "\"sensor\":\"ray\""));
    assert_non_null(strstr(buf, "\"range\":1.5"));
    sensors_reading_free(&copy);
    /* At 0.2 s the bumper and ray2 sample; the unmounted ray would have too. */
    for (int i = 16; i < 20; i++)
        assert_int_equal(sensors_step(r.ss, 0.01 * i), 1);
    assert_int_equal(sensors_step(r.ss, 0.2), 2);
    /* Its name is free again, in a new slot. */
    assert_int_equal(sensors_mount(r.ss, 0, &(world_sensor_def){0}, err, sizeof err), -1);
    d = ideal_def("ray", 0.5, 0.0, 10.0);
    assert_int_equal(sensors_mount(r.ss, 0, &d, err, sizeof err), 3);
    assert_int_equal(sensors_find(r.ss, 0, "ray"), 3);
    assert_int_equal(sensors_step(r.ss, 0.3), 3);
    assert_float_equal(sensors_get(r.ss, 0, 3)->range, 1.5, 1e-12);
    rig_end(&r);
}

/*
 * A sensor switched off keeps its latest reading and its time stamp, in
 * steps and in sensors_sample_all(); switched on at 0.25 s, its next
 * instant at 10 Hz is 0.3 s.
 */
static void test_mount_enable(void **state)
{
    (void)state;
    rig r = mount_rig();
    char err[512];
    world_sensor_def d = ideal_def("ray", 0.5, 0.0, 10.0);
    /* Before any step: from its first instant, t = 0. */
    assert_int_equal(sensors_mount(r.ss, 0, &d, err, sizeof err), 1);
    assert_float_equal(sensors_next_time(r.ss), 0.0, 0.0);
    assert_int_equal(sensors_step(r.ss, 0.0), 2);
    const sensors_reading *ray = sensors_get(r.ss, 0, 1);
    assert_float_equal(ray->t, 0.0, 0.0);
    assert_int_equal(sensors_enable(r.ss, 0, 1, false), 0);
    assert_int_equal(sensors_enable(r.ss, 0, 1, false), 0);
    assert_int_equal(sensors_step(r.ss, 0.1), 1);
    assert_int_equal(sensors_step(r.ss, 0.2), 1);
    sensors_sample_all(r.ss, 0.22);
    assert_float_equal(ray->t, 0.0, 0.0);
    assert_float_equal(ray->range, 1.5, 1e-12);
    assert_float_equal(sensors_get(r.ss, 0, 0)->t, 0.22, 0.0);
    assert_non_null(sensors_def(r.ss, 0, 1)); /* off is still mounted */
    assert_int_equal(sensors_set_time(r.ss, NAN), -1);
    assert_int_equal(sensors_set_time(r.ss, 0.25), 0);
    assert_int_equal(sensors_enable(r.ss, 0, 1, true), 0);
    assert_int_equal(sensors_step(r.ss, 0.29), 1);
    assert_float_equal(ray->t, 0.0, 0.0);
    assert_int_equal(sensors_step(r.ss, 0.3), 2);
    assert_float_equal(ray->t, 0.3, 0.0);
    /* No such sensor, or an unmounted one. */
    assert_int_equal(sensors_enable(r.ss, 0, 2, true), -1);
    assert_int_equal(sensors_enable(r.ss, 0, -1, true), -1);
    assert_int_equal(sensors_enable(r.ss, 1, 0, true), -1);
    assert_int_equal(sensors_unmount(r.ss, 0, 1), 0);
    assert_int_equal(sensors_enable(r.ss, 0, 1, true), -1);
    rig_end(&r);
}

/* A bad def, a bad robot or sensor index: refused with a message naming
   the field and its range; nothing is mounted. */
static void test_mount_refused(void **state)
{
    (void)state;
    rig r = mount_rig();
    char err[512];
    world_sensor_def ok = ideal_def("ray", 0.5, 0.0, 10.0), d;
    assert_int_equal(sensors_mount(r.ss, -1, &ok, err, sizeof err), -1);
    assert_non_null(strstr(err, "robot -1"));
    assert_non_null(strstr(err, "0..0"));
    assert_int_equal(sensors_mount(r.ss, 1, &ok, err, sizeof err), -1);
    assert_non_null(strstr(err, "robot 1"));
    assert_int_equal(sensors_mount(r.ss, 0, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "no sensor definition"));

    /* One field at a time, each on a good def of its kind. */
#define REFUSED(kind, stmt, field, range)                                                   \
    do {                                                                                   \
        world_sensor_default(&d, kind);                                                    \
        snprintf(d.name, sizeof d.name, "new");                                            \
        stmt;                                                                              \
        err[0] = '\0';                                                                     \
        assert_int_equal(sensors_mount(r.ss, 0, &d, err, sizeof err), -1);                 \
        if (!strstr(err, field) || !strstr(err, range))                                    \
            fail_msg("'%s' does not name %s and %s", err, field, range);                   \
        assert_int_equal(sensors_count(r.ss, 0), 1);                                       \
    } while (0)
    REFUSED(WORLD_SENSOR_IDEAL, d.x = NAN, "x must be a finite", "nan");
    REFUSED(WORLD_SENSOR_IDEAL, d.yaw = INFINITY, "yaw", "finite");
    REFUSED(WORLD_SENSOR_IDEAL, d.z = -0.1, "z must be", "0 m or more");
    REFUSED(WORLD_SENSOR_IDEAL, d.pitch = 2.0, "pitch", "-pi/2 and pi/2");
    REFUSED(WORLD_SENSOR_IDEAL, d.rate = 0.0, "rate", "above 0");
    REFUSED(WORLD_SENSOR_IDEAL, d.rate = NAN, "rate", "above 0");
    REFUSED(WORLD_SENSOR_IDEAL, d.u.laser.max_range = 0.0, "max_range", "above min_range");
    REFUSED(WORLD_SENSOR_IDEAL, d.u.laser.min_range = -1.0, "min_range", "0 or more");
    REFUSED(WORLD_SENSOR_LASER, d.u.laser.beams = 0, "beams", "between 1 and 100000");
    REFUSED(WORLD_SENSOR_LASER, d.u.laser.fov = 7.0, "fov", "0 and 2 pi");
    REFUSED(WORLD_SENSOR_LASER, d.u.laser.range_noise = NAN, "range_noise", "0 or more");
    REFUSED(WORLD_SENSOR_SONAR, d.u.sonar.radius = NAN, "radius", "positive");
    REFUSED(WORLD_SENSOR_SONAR, d.u.sonar.group = 1001, "group", "between 0 and 1000");
    REFUSED(WORLD_SENSOR_SONAR, d.u.sonar.humidity = 2.0, "humidity", "between 0 and 1");
    REFUSED(WORLD_SENSOR_COLLISION, d.u.collision.zone = (world_zone)7, "zone", "0..3");
    REFUSED(WORLD_SENSOR_COLLISION, d.u.collision.margin = -1.0, "margin", "0 or more");
    REFUSED(WORLD_SENSOR_GRIDLINE, d.u.gridline.width = 0.0, "width", "above 0");
    REFUSED(WORLD_SENSOR_TRANSPONDER, d.u.transponder.radius = INFINITY, "radius", "above 0");
    REFUSED(WORLD_SENSOR_IDEAL, d.kind = (world_sensor_kind)99, "kind", "0..5");
    REFUSED(WORLD_SENSOR_IDEAL, snprintf(d.name, sizeof d.name, "bumper"), "bumper",
            "already used by sensor 0");
    REFUSED(WORLD_SENSOR_IDEAL, d.name[0] = '\0', "name", "1 to 63 characters");
#undef REFUSED
    /* Indices out of range. */
    assert_null(sensors_get(r.ss, 0, 1));
    assert_null(sensors_get(r.ss, 0, -1));
    assert_null(sensors_get(r.ss, 1, 0));
    assert_null(sensors_def(r.ss, 0, 1));
    assert_int_equal(sensors_count(r.ss, 1), -1);
    assert_int_equal(sensors_count(r.ss, -1), -1);
    assert_int_equal(sensors_find(r.ss, 0, NULL), -1);
    assert_int_equal(sensors_find(r.ss, 3, "bumper"), -1);
    assert_int_equal(sensors_unmount(r.ss, 0, 1), -1);
    assert_int_equal(sensors_unmount(r.ss, -1, 0), -1);
    char buf[256];
    assert_int_equal(sensors_reading_json(r.ss, NULL, false, buf, sizeof buf), -1);
    sensors_reading stray = *sensors_get(r.ss, 0, 0);
    stray.sensor = 5;
    assert_int_equal(sensors_reading_json(r.ss, &stray, false, buf, sizeof buf), -1);
    /* The good one still goes on. */
    assert_int_equal(sensors_mount(r.ss, 0, &ok, err, sizeof err), 1);
    rig_end(&r);
}

/*
 * Cart a's front sonar (group 0, 10 Hz) and one mounted on cart b, 3 m
 * apart and facing each other (as in sonar_pair). Mounted in a's group, it
 * fires with a's at the same instant, at once (before any step) or after a
 * step (the next instant of both, 0.1 s) and each hears the other; mounted
 * in group 1, the two groups fire half a period apart and neither does.
 */
static void mounted_sonar_pair(int group_b, bool late, bool *a_hears_b, bool *b_hears_a)
{
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int ta = add_type(w, "cart_a"), tb = add_type(w, "cart_b");
    add_sensor(w, ta, WORLD_SENSOR_SONAR, "sonar", 0.8, 0.0, 0.3, 0.0);
    add_robot(w, "a", ta, 0.0, 0.0, 0.0);
    add_robot(w, "b", tb, 4.6, 0.0, 180 * DEG);
    rig r = rig_start(w, 5);
    char err[512];
    const sensors_reading *ra = sensors_get(r.ss, 0, 0);
    if (late) {
        assert_int_equal(sensors_step(r.ss, 0.0), 1);
        for (int i = 0; i < ra->nechoes; i++)
            assert_int_not_equal(ra->echoes[i].tx_robot, 1);
    }
    double ta0 = ra->t;
    world_sensor_def d;
    world_sensor_default(&d, WORLD_SENSOR_SONAR);
    snprintf(d.name, sizeof d.name, "sonar_b");
    d.x = 0.8;
    d.z = 0.3;
    d.u.sonar.group = group_b;
    assert_int_equal(sensors_mount(r.ss, 1, &d, err, sizeof err), 0);
    const sensors_reading *rb = sensors_get(r.ss, 1, 0);
    assert_true(rb->t < 0.0);
    /* Together: one step fires both; apart: two steps, one each. */
    for (int steps = 0; !(rb->t >= 0.0 && ra->t > ta0); steps++) {
        assert_true(steps < 2);
        double t = sensors_next_time(r.ss);
        if (group_b == 0)
            assert_float_equal(t, late ? 0.1 : 0.0, 1e-12);
        assert_int_equal(sensors_step(r.ss, t), group_b == 0 ? 2 : 1);
    }
    *a_hears_b = *b_hears_a = false;
    for (int i = 0; i < ra->nechoes; i++)
        *a_hears_b |= ra->echoes[i].tx_robot == 1 && ra->echoes[i].transmitter == 0;
    for (int i = 0; i < rb->nechoes; i++)
        *b_hears_a |= rb->echoes[i].tx_robot == 0 && rb->echoes[i].transmitter == 0;
    if (*a_hears_b) {
        /* The mounted transmitter is named in a's echo train. */
        char buf[16384];
        assert_true(sensors_reading_json(r.ss, ra, true, buf, sizeof buf) > 0);
        assert_non_null(strstr(buf, "\"tx_robot\":\"b\",\"transmitter\":\"sonar_b\""));
    }
    rig_end(&r);
}

static void test_mount_sonar_group(void **state)
{
    (void)state;
    bool ab, ba;
    mounted_sonar_pair(0, false, &ab, &ba);
    assert_true(ab);
    assert_true(ba);
    mounted_sonar_pair(0, true, &ab, &ba);
    assert_true(ab);
    assert_true(ba);
    mounted_sonar_pair(1, true, &ab, &ba);
    assert_false(ab);
    assert_false(ba);

    /*
     * Groups 0 and 1 at 10 Hz fire at 0 and 0.05 s. A sonar of group 2
     * mounted after the step at t = 0 makes three groups: from then on
     * group g fires at (k + g / 3) / 10 s: group 1 at 1/30 s, the new one
     * at 2/30 s, group 0 at 0.1 s.
     */
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int t = add_type(w, "cart");
    add_sensor(w, t, WORLD_SENSOR_SONAR, "s0", 0.8, 0.0, 0.3, 0.0);
    add_sensor(w, t, WORLD_SENSOR_SONAR, "s1", 0.8, 0.0, 0.3, 90 * DEG)->u.sonar.group = 1;
    add_robot(w, "a", t, 0.0, 0.0, 0.0);
    rig r = rig_start(w, 5);
    assert_int_equal(sensors_step(r.ss, 0.0), 1);
    assert_float_equal(sensors_next_time(r.ss), 0.05, 1e-12);
    world_sensor_def d;
    world_sensor_default(&d, WORLD_SENSOR_SONAR);
    snprintf(d.name, sizeof d.name, "s2");
    d.u.sonar.group = 2;
    char err[512];
    assert_int_equal(sensors_mount(r.ss, 0, &d, err, sizeof err), 2);
    const double expect[3] = {1.0 / 30.0, 2.0 / 30.0, 0.1};
    const int who[3] = {1, 2, 0};
    for (int i = 0; i < 3; i++) {
        double at = sensors_next_time(r.ss);
        assert_float_equal(at, expect[i], 1e-12);
        assert_int_equal(sensors_step(r.ss, at), 1);
        assert_float_equal(sensors_get(r.ss, 0, who[i])->t, at, 0.0);
    }
    rig_end(&r);
}

/* --- copies and snapshots ----------------------------------------------------- */

/*
 * A copy owns its arrays, keeps the values of its time while the sensor
 * samples on, writes the same JSON as the original, and reuses its arrays
 * for the next copy.
 */
static void test_reading_copy(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    add_box(w, "wall", 2.0, -5.0, 2.5, 5.0, 0.0, 2.0, concrete);
    int t = add_type(w, "cart");
    add_laser(w, t, "laser", 0.3, 90 * DEG, 5, 0.01);
    add_sensor(w, t, WORLD_SENSOR_SONAR, "sonar", 0.8, 0.0, 0.3, 0.0);
    add_robot(w, "a", t, 0.0, 0.0, 0.0);
    rig r = rig_start(w, 3);
    sensors_sample_all(r.ss, 0.1);
    const sensors_reading *laser = sensors_get(r.ss, 0, 0), *sonar = sensors_get(r.ss, 0, 1);
    static char before[16384], now[16384], copied[16384];
    assert_true(sensors_reading_json(r.ss, laser, true, before, sizeof before) > 0);

    sensors_reading c = {0};
    assert_int_equal(sensors_reading_copy(&c, laser), 0);
    assert_int_equal(c.nbeams, 5);
    assert_ptr_not_equal(c.ranges, laser->ranges);
    assert_memory_equal(c.ranges, laser->ranges, 5 * sizeof(double));
    assert_memory_equal(c.angles, laser->angles, 5 * sizeof(double));
    assert_true(sensors_reading_json(r.ss, &c, true, copied, sizeof copied) > 0);
    assert_string_equal(copied, before);
    /* The straight-ahead beam: the wall 2 - 0.5 = 1.5 m away, give or take the noise. */
    assert_float_equal(c.ranges[2], 1.5, 0.1);

    double *kept = c.ranges;
    place(&r, 0, 0.3, 0.0, 0.0);
    sensors_sample_all(r.ss, 0.2);
    assert_true(sensors_reading_json(r.ss, laser, true, now, sizeof now) > 0);
    assert_string_not_equal(now, before);
    assert_true(sensors_reading_json(r.ss, &c, true, copied, sizeof copied) > 0);
    assert_string_equal(copied, before);
    assert_int_equal(sensors_reading_copy(&c, laser), 0);
    assert_ptr_equal(c.ranges, kept);
    assert_true(sensors_reading_json(r.ss, &c, true, copied, sizeof copied) > 0);
    assert_string_equal(copied, now);

    /* A sonar's echo train into the same copy: the wall 1.2 - 0.3 = 0.9 m ahead. */
    assert_true(sonar->nechoes > 0);
    assert_int_equal(sensors_reading_copy(&c, sonar), 0);
    assert_int_equal(c.kind, WORLD_SENSOR_SONAR);
    assert_int_equal(c.nbeams, 0);
    assert_int_equal(c.nechoes, sonar->nechoes);
    assert_ptr_not_equal(c.echoes, sonar->echoes);
    assert_memory_equal(c.echoes, sonar->echoes, (size_t)c.nechoes * sizeof *c.echoes);
    assert_float_equal(c.range, 0.9, 0.02);
    assert_true(sensors_reading_json(r.ss, sonar, true, now, sizeof now) > 0);
    assert_true(sensors_reading_json(r.ss, &c, true, copied, sizeof copied) > 0);
    assert_string_equal(copied, now);

    assert_int_equal(sensors_reading_copy(NULL, sonar), -1);
    assert_int_equal(sensors_reading_copy(&c, NULL), -1);
    sensors_reading_free(&c);
    assert_null(c.ranges);
    assert_null(c.echoes);
    assert_int_equal(c.nbeams, 0);
    assert_int_equal(c.nechoes, 0);
    sensors_reading_free(&c);
    sensors_reading_free(NULL);
    rig_end(&r);
}

/* A growing text of JSON lines. */
typedef struct lines {
    char *p;
    size_t n, cap;
} lines;

static void lines_add(lines *l, const char *s, size_t n)
{
    if (l->n + n + 1 > l->cap) {
        l->cap = 2 * (l->n + n + 1);
        l->p = realloc(l->p, l->cap);
        assert_non_null(l->p);
    }
    memcpy(l->p + l->n, s, n);
    l->n += n;
    l->p[l->n++] = '\n';
}

/* Every reading of every sensor slot as a JSON line, echoes included. */
static void record(const sensors_sim *ss, int nrobots, lines *l)
{
    static char buf[65536];
    for (int r = 0; r < nrobots; r++)
        for (int j = 0; j < sensors_count(ss, r); j++) {
            const sensors_reading *rd = sensors_get(ss, r, j);
            if (!rd) {
                int n = snprintf(buf, sizeof buf, "unmounted %d %d", r, j);
                lines_add(l, buf, (size_t)n);
                continue;
            }
            int n = sensors_reading_json(ss, rd, true, buf, sizeof buf);
            assert_true(n > 0);
            lines_add(l, buf, (size_t)n);
        }
}

/* The two carts of the hall at time t, each on its own curve. */
static void hall_move(sensors_scene *s, double t)
{
    sensors_scene_set_pose(s, 0, -10.0 + 0.5 * t, -2.0 + 0.2 * sin(t), 0.3 * t);
    sensors_scene_set_pose(s, 1, -6.0 + 0.1 * t, 2.0 + 0.4 * t, 0.5 * M_PI - 0.2 * t);
    sensors_scene_commit_poses(s);
}

static void hall_mount(sensors_sim *ss, int robot, world_sensor_def *d)
{
    char err[512];
    if (sensors_mount(ss, robot, d, err, sizeof err) < 0)
        fail_msg("%s", err);
}

/* Before the save: a transponder reader mounted on cart2, a bumper of
   cart1 unmounted, cart2's grid-line detector off, cart1's rear bumper
   pressed now and then by the plant. */
static void before_save(sensors_sim *ss, int i)
{
    world_sensor_def d;
    if (i == 3) {
        world_sensor_default(&d, WORLD_SENSOR_TRANSPONDER);
        snprintf(d.name, sizeof d.name, "tag2");
        d.x = 0.5;
        d.z = 0.05;
        d.u.transponder.radius = 0.5;
        hall_mount(ss, 1, &d);
    }
    if (i == 8)
        assert_int_equal(sensors_unmount(ss, 0, sensors_find(ss, 0, "bumper_left")), 0);
    if (i == 12)
        assert_int_equal(sensors_enable(ss, 1, sensors_find(ss, 1, "gridline"), false), 0);
    sensors_set_contact(ss, 0, WORLD_ZONE_REAR, i % 5 == 4); /* pressed at the save */
}

/* After it: cart2's grid-line detector on again, an ideal probe on cart2,
   cart1's laser off then on, its rear bumper released, cart2's front_range
   and the probe unmounted, a fifth sonar group on cart1 (every sonar moves
   slot), cart2's front bumper pressed now and then. */
static void after_save(sensors_sim *ss, int i)
{
    world_sensor_def d;
    if (i == 0) /* at once: its first instant after the save's present, 0.3 s */
        assert_int_equal(sensors_enable(ss, 1, sensors_find(ss, 1, "gridline"), true), 0);
    if (i == 5) {
        d = ideal_def("probe", 0.8, 0.1, 50.0);
        d.yaw = 0.3;
        hall_mount(ss, 1, &d);
    }
    if (i == 40) {
        world_sensor_default(&d, WORLD_SENSOR_SONAR);
        snprintf(d.name, sizeof d.name, "extra");
        d.x = 0.7;
        d.y = 0.2;
        d.z = 0.4;
        d.yaw = 0.4;
        d.rate = 4.0;
        d.u.sonar.group = 4;
        hall_mount(ss, 0, &d);
    }
    if (i == 15)
        assert_int_equal(sensors_enable(ss, 0, sensors_find(ss, 0, "laser"), false), 0);
    if (i == 25) {
        assert_int_equal(sensors_unmount(ss, 1, sensors_find(ss, 1, "front_range")), 0);
        assert_int_equal(sensors_enable(ss, 0, sensors_find(ss, 0, "laser"), true), 0);
    }
    if (i == 35)
        assert_int_equal(sensors_unmount(ss, 1, sensors_find(ss, 1, "probe")), 0);
    if (i == 20)
        sensors_set_contact(ss, 0, WORLD_ZONE_REAR, false);
    sensors_set_contact(ss, 1, WORLD_ZONE_FRONT, i % 7 == 3);
}

/* Steps from..from + n - 1 at 100 Hz, the carts moved before each. */
static void hall_run(sensors_scene *scene, sensors_sim *ss, int nrobots, int from, int n,
                     void (*event)(sensors_sim *, int), lines *out)
{
    for (int i = 0; i < n; i++) {
        double t = 0.01 * (from + i);
        hall_move(scene, t);
        event(ss, i);
        sensors_step(ss, t);
        if (out)
            record(ss, nrobots, out);
    }
}

/*
 * The hall's two carts (laser with noise, sonar ring, bumpers, floor
 * detectors) run 0.3 s, are saved, run 0.5 s more while sensors are
 * mounted, unmounted and switched; restored, the same 0.5 s give the same
 * JSON lines byte for byte, and so does another instance of the world (with
 * another seed) restored from the same snapshot. A snapshot of another
 * world is refused.
 */
static void test_snapshot_branch(void **state)
{
    (void)state;
    world_db *w = calloc(1, sizeof *w);
    assert_non_null(w);
    char err[512];
    if (world_load(MARIE_SOURCE_DIR "/worlds/hall.yaml", w, err, sizeof err))
        fail_msg("%s", err);
    assert_int_equal(w->nrobots, 2);
    rig r = rig_start(w, 7);
    hall_run(r.scene, r.ss, 2, 0, 30, before_save, NULL);
    int n0 = sensors_count(r.ss, 0), n1 = sensors_count(r.ss, 1);
    double pose[3];
    assert_int_equal(sensors_scene_get_pose(r.scene, 0, pose), 0);
    assert_int_equal(sensors_scene_get_pose(r.scene, 2, pose), -1);
    sensors_snapshot *snap = sensors_save(r.ss);
    assert_non_null(snap);

    lines a = {0}, b = {0}, c = {0};
    hall_run(r.scene, r.ss, 2, 30, 50, after_save, &a);
    assert_int_equal(sensors_count(r.ss, 0), n0 + 1);
    assert_int_equal(sensors_count(r.ss, 1), n1 + 1);
    assert_int_equal(sensors_restore(r.ss, snap, err, sizeof err), 0);
    assert_int_equal(sensors_count(r.ss, 0), n0);
    assert_int_equal(sensors_count(r.ss, 1), n1);
    double back[3];
    assert_int_equal(sensors_scene_get_pose(r.scene, 0, back), 0);
    assert_memory_equal(back, pose, sizeof pose);
    hall_run(r.scene, r.ss, 2, 30, 50, after_save, &b);
    assert_true(a.n > 0);
    assert_int_equal(a.n, b.n);
    assert_true(memcmp(a.p, b.p, a.n) == 0);

    /* Another instance of the world, from the snapshot alone. */
    sensors_scene *scene2 = sensors_scene_create(w, err, sizeof err);
    assert_non_null(scene2);
    sensors_sim *ss2 = sensors_sim_create(w, scene2, 99, err, sizeof err);
    assert_non_null(ss2);
    assert_int_equal(sensors_restore(ss2, snap, err, sizeof err), 0);
    hall_run(scene2, ss2, 2, 30, 50, after_save, &c);
    assert_int_equal(a.n, c.n);
    assert_true(memcmp(a.p, c.p, a.n) == 0);
    sensors_sim_destroy(ss2);
    sensors_scene_destroy(scene2);

    /* Another world: refused with a message, nothing changed. */
    rig m = mount_rig();
    err[0] = '\0';
    assert_int_equal(sensors_restore(m.ss, snap, err, sizeof err), -1);
    assert_non_null(strstr(err, "2 robots"));
    assert_int_equal(sensors_count(m.ss, 0), 1);
    assert_int_equal(sensors_step(m.ss, 0.0), 1);
    assert_int_equal(sensors_restore(m.ss, NULL, err, sizeof err), -1);
    rig_end(&m);

    sensors_snapshot_free(snap);
    sensors_snapshot_free(NULL);
    free(a.p);
    free(b.p);
    free(c.p);
    rig_end(&r);
}

/*
 * Grid-line detectors 2 m/s across lines 0.5 m apart (x = 0, 0.5, ...),
 * starting on line x = 0. One, switched off at x = 0.2 m and on again at
 * x = 0.58 m, just before the save, does not count line 0.5; after the save
 * it passes 1.0 and 1.5 by x = 1.58 m: 2 crossings. The other, mounted
 * beside it and always on, counts 0.5, 1.0 and 1.5: 3. The same in both
 * branches, with the same JSON lines.
 */
static void test_snapshot_gridline(void **state)
{
    (void)state;
    world_db *w = grid_world(0.5, 0.0, (world_vec2){0, 0});
    add_robot(w, "a", 0, -0.3, 0.25, 0.0); /* detector at (0, 0.25) */
    rig r = rig_start(w, 1);
    char err[512];
    world_sensor_def d;
    world_sensor_default(&d, WORLD_SENSOR_GRIDLINE);
    snprintf(d.name, sizeof d.name, "grid2");
    d.x = 0.3;
    d.y = 0.1;
    d.z = 0.02;
    assert_int_equal(sensors_mount(r.ss, 0, &d, err, sizeof err), 1);
    const sensors_reading *g2 = sensors_get(r.ss, 0, 1);
    for (int i = 0; i < 30; i++) {
        if (i == 10)
            assert_int_equal(sensors_enable(r.ss, 0, 0, false), 0);
        place(&r, 0, -0.3 + 0.02 * i, 0.25, 0.0);
        sensors_step(r.ss, 0.01 * i);
    }
    const sensors_reading *g = sensors_get(r.ss, 0, 0);
    assert_int_equal(g->crossings, 0);
    assert_float_equal(g->t, 0.09, 1e-12);
    assert_int_equal(g2->crossings, 1);
    assert_int_equal(sensors_enable(r.ss, 0, 0, true), 0);
    sensors_snapshot *snap = sensors_save(r.ss);
    assert_non_null(snap);
    lines a = {0}, b = {0};
    for (int pass = 0; pass < 2; pass++) {
        for (int i = 30; i < 80; i++) {
            place(&r, 0, -0.3 + 0.02 * i, 0.25, 0.0);
            sensors_step(r.ss, 0.01 * i);
            record(r.ss, 1, pass ? &b : &a);
        }
        assert_int_equal(g->crossings, 2);
        assert_int_equal(g2->crossings, 3);
        if (!pass)
            assert_int_equal(sensors_restore(r.ss, snap, err, sizeof err), 0);
    }
    assert_int_equal(a.n, b.n);
    assert_true(memcmp(a.p, b.p, a.n) == 0);
    free(a.p);
    free(b.p);
    sensors_snapshot_free(snap);
    rig_end(&r);
}

/*
 * A snapshot of a world whose robot type has other sensors (one more, or
 * the same names with another laser) is refused with what differs.
 */
static void test_snapshot_other_sensors(void **state)
{
    (void)state;
    rig a = mount_rig(), b = mount_rig_with(WORLD_ZONE_FRONT, true);
    char err[512];
    world_sensor_def d = ideal_def("ray", 0.5, 0.0, 10.0);
    /* a: the bumper and a mounted ray; b: the bumper and a ray of its type. */
    assert_int_equal(sensors_mount(a.ss, 0, &d, err, sizeof err), 1);
    sensors_snapshot *sa = sensors_save(a.ss), *sb = sensors_save(b.ss);
    assert_int_equal(sensors_restore(b.ss, sa, err, sizeof err), -1);
    assert_non_null(strstr(err, "robot 'a'"));
    assert_non_null(strstr(err, "1 sensors of the robot's type"));
    assert_int_equal(sensors_restore(a.ss, sb, err, sizeof err), -1);
    assert_non_null(strstr(err, "2 sensors of the robot's type"));
    /* The same names, another zone. */
    rig c = mount_rig_with(WORLD_ZONE_REAR, false);
    assert_int_equal(sensors_restore(c.ss, sa, err, sizeof err), -1);
    assert_non_null(strstr(err, "sensor 0: 'bumper' (collision)"));
    /* Its own snapshot still goes back. */
    assert_int_equal(sensors_unmount(a.ss, 0, 1), 0);
    assert_int_equal(sensors_restore(a.ss, sa, err, sizeof err), 0);
    assert_int_equal(sensors_find(a.ss, 0, "ray"), 1);
    sensors_step(a.ss, 0.0);
    assert_float_equal(sensors_get(a.ss, 0, 1)->range, 1.5, 1e-12);
    sensors_snapshot_free(sa);
    sensors_snapshot_free(sb);
    rig_end(&a);
    rig_end(&b);
    rig_end(&c);
}

/* --- JSON and marie sense ---------------------------------------------------- */

static void test_reading_json(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int concrete = add_material(w, "concrete", 0.6);
    add_box(w, "wall \"A\"", 2.0, -40.0, 2.5, 40.0, 0.0, 2.5, concrete);
    int t = add_type(w, "cart");
    add_laser(w, t, "laser", 0.3, 180 * DEG, 5, 0.0);
    add_sensor(w, t, WORLD_SENSOR_COLLISION, "bumper", 0, 0, 0, 0);
    add_robot(w, "a", t, 1.2, 0.0, 0.0);
    rig r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.25);
    char buf[4096];
    int n = sensors_reading_json(r.ss, sensors_get(r.ss, 0, 0), false, buf, sizeof buf);
    assert_true(n > 0 && (size_t)n == strlen(buf));
    json_error_t je;
    json_t *o = json_loads(buf, 0, &je);
    assert_non_null(o);
    assert_string_equal(json_string_value(json_object_get(o, "robot")), "a");
    assert_string_equal(json_string_value(json_object_get(o, "type")), "laser");
    assert_float_equal(json_real_value(json_object_get(o, "t")), 0.25, 0.0);
    json_t *ranges = json_object_get(o, "ranges");
    assert_int_equal(json_array_size(ranges), 5);
    /* Beams at -90 and +90 deg run along the wall: no return, null. */
    assert_true(json_is_null(json_array_get(ranges, 0)));
    assert_true(json_is_null(json_array_get(ranges, 4)));
    /* Straight ahead from x = 1.7: the wall at 0.3 m, read back bit for bit. */
    assert_float_equal(json_number_value(json_array_get(ranges, 2)),
                       sensors_get(r.ss, 0, 0)->ranges[2], 0.0);
    assert_float_equal(json_number_value(json_array_get(ranges, 2)), 0.3, 1e-9);
    json_decref(o);
    /* The bumper names what it touches, quotes escaped. */
    n = sensors_reading_json(r.ss, sensors_get(r.ss, 0, 1), false, buf, sizeof buf);
    o = json_loads(buf, 0, &je);
    assert_non_null(o);
    assert_true(json_is_true(json_object_get(o, "contact")));
    assert_string_equal(json_string_value(json_object_get(o, "obstacle")), "wall \"A\"");
    json_decref(o);
    /* Too small a buffer: -1. */
    assert_int_equal(sensors_reading_json(r.ss, sensors_get(r.ss, 0, 0), false, buf, 20), -1);
    rig_end(&r);
}

/*
 * Numbers are written as fixed point with nine decimals, trailing zeros
 * dropped, rounded half away from zero (llround of the value times 1e9), and
 * a laser's angles (printed once per sensor) read the same as a copy's.
 */
static void test_json_numbers(void **state)
{
    (void)state;
    world_db *w = world_new();
    add_material(w, "floor", 0.4);
    int t = add_type(w, "cart");
    add_laser(w, t, "laser", 0.3, 180 * DEG, 37, 0.0);
    add_robot(w, "a", t, 0.0, 0.0, 0.0);
    rig r = rig_start(w, 1);
    sensors_sample_all(r.ss, 0.25);
    const sensors_reading *own = sensors_get(r.ss, 0, 0);
    static const double v[] = {0.0, -0.0, 1e-3, -1e-3, 0.5, 1.0, 10.0, 100.0, 1000.0,
                               0.1, 0.05, 1.25e-7, 2.5e-9, 3.5e-9, 123456.789012345,
                               999999.9999999995, -7.0000000004, 42.999999999, 0.0625,
                               1.5707963267948966, NAN, 5e-4, 2e6};
    int n = (int)(sizeof v / sizeof v[0]);
    double angles[sizeof v / sizeof v[0]];
    memcpy(angles, v, sizeof v);
    sensors_reading copy = *own;
    copy.nbeams = n;
    copy.ranges = (double *)v;
    copy.intensities = (double *)v;
    copy.angles = angles;
    char buf[8192];
    assert_true(sensors_reading_json(r.ss, &copy, false, buf, sizeof buf) > 0);
    /* The reference: the integer round(|v| 1e9) split at its ninth digit. */
    char want[8192] = "", num[64];
    for (int i = 0; i < n; i++) {
        double a = fabs(v[i]);
        if (!isfinite(v[i])) {
            snprintf(num, sizeof num, "null");
        } else if (a == 0.0 || (a >= 1e-3 && a < 1e6)) {
            long long q = llround(a * 1e9);
            int frac = (int)(q % 1000000000LL), digits = 9;
            while (digits > 0 && frac % 10 == 0) {
                frac /= 10;
                digits--;
            }
            const char *sign = v[i] < 0 && q != 0 ? "-" : "";
            if (digits)
                snprintf(num, sizeof num, "%s%lld.%0*d", sign, q / 1000000000LL, digits, frac);
            else
                snprintf(num, sizeof num, "%s%lld", sign, q / 1000000000LL);
        } else {
            snprintf(num, sizeof num, "%.9g", v[i]);
        }
        strcat(want, i ? "," : "\"ranges\":[");
        strcat(want, num);
    }
    strcat(want, "]");
    assert_non_null(strstr(buf, want));
    /* The laser's own reading and a copy with its own angle array: same line. */
    char a[16384], b[16384];
    double *own_angles = malloc(sizeof(double) * (size_t)own->nbeams);
    assert_non_null(own_angles);
    memcpy(own_angles, own->angles, sizeof(double) * (size_t)own->nbeams);
    sensors_reading twin = *own;
    twin.angles = own_angles;
    assert_true(sensors_reading_json(r.ss, own, false, a, sizeof a) > 0);
    assert_true(sensors_reading_json(r.ss, &twin, false, b, sizeof b) > 0);
    assert_string_equal(a, b);
    /* Too small a buffer for the cached angles too: -1, never a cut line. */
    assert_int_equal(sensors_reading_json(r.ss, own, false, a, strlen(b) - 3), -1);
    free(own_angles);
    rig_end(&r);
}

/* Runs a command, returns its exit status and what it printed (malloc'd). */
static int run(const char *cmd, char **out)
{
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t len = 0, cap = 1 << 16;
    char *buf = malloc(cap);
    assert_non_null(buf);
    size_t n;
    while ((n = fread(buf + len, 1, cap - len - 1, p)) > 0) {
        len += n;
        if (cap - len < 4096) {
            cap *= 2;
            buf = realloc(buf, cap);
            assert_non_null(buf);
        }
    }
    buf[len] = '\0';
    int st = pclose(p);
    *out = buf;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_sense_hall_json(void **state)
{
    (void)state;
    const char *hall = MARIE_SOURCE_DIR "/worlds/hall.yaml";
    world_db w;
    char err[512];
    if (world_load(hall, &w, err, sizeof err))
        fail_msg("%s", err);
    int nsensors = 0;
    for (int i = 0; i < w.nrobots; i++)
        nsensors += w.types[w.robots[i].type].nsensors;

    char *out;
    int rc = run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR "/worlds/hall.yaml' --json", &out);
    assert_int_equal(rc, 0);
    json_error_t je;
    json_t *a = json_loads(out, 0, &je);
    if (!a)
        fail_msg("not JSON: %s at line %d", je.text, je.line);
    assert_true(json_is_array(a));
    assert_int_equal(json_array_size(a), nsensors);
    size_t i;
    json_t *o;
    json_array_foreach(a, i, o) {
        const char *robot = json_string_value(json_object_get(o, "robot"));
        const char *sensor = json_string_value(json_object_get(o, "sensor"));
        const char *type = json_string_value(json_object_get(o, "type"));
        assert_non_null(robot);
        assert_non_null(sensor);
        assert_non_null(type);
        assert_true(json_is_number(json_object_get(o, "t")));
        json_t *m = json_object_get(o, "mount");
        for (int k = 0; k < 4; k++)
            assert_true(json_is_number(json_object_get(m, (const char *[]){"x", "y", "z", "yaw"}[k])));
        /* The mount is where the robot type puts it, seen from the robot's pose. */
        int ri = world_find_robot(&w, robot);
        assert_true(ri >= 0);
        const world_robot *rb = &w.robots[ri];
        const world_robot_type *ty = &w.types[rb->type];
        const world_sensor_def *d = NULL;
        for (int k = 0; k < ty->nsensors; k++)
            if (!strcmp(ty->sensors[k].name, sensor))
                d = &ty->sensors[k];
        assert_non_null(d);
        assert_string_equal(type, world_sensor_kind_name(d->kind));
        assert_float_equal(json_number_value(json_object_get(m, "x")),
                           rb->x + cos(rb->yaw) * d->x - sin(rb->yaw) * d->y, 1e-12);
        assert_float_equal(json_number_value(json_object_get(m, "y")),
                           rb->y + sin(rb->yaw) * d->x + cos(rb->yaw) * d->y, 1e-12);
        switch (d->kind) {
        case WORLD_SENSOR_LASER: {
            json_t *rg = json_object_get(o, "ranges"), *in = json_object_get(o, "intensities"),
                   *an = json_object_get(o, "angles");
            assert_int_equal(json_array_size(rg), d->u.laser.beams);
            assert_int_equal(json_array_size(in), d->u.laser.beams);
            assert_int_equal(json_array_size(an), d->u.laser.beams);
            size_t k;
            json_t *v;
            json_array_foreach(rg, k, v) assert_true(json_is_null(v) || json_number_value(v) > 0);
            break;
        }
        case WORLD_SENSOR_IDEAL:
        case WORLD_SENSOR_SONAR: {
            json_t *v = json_object_get(o, "range");
            assert_true(json_is_null(v) || json_is_number(v));
            break;
        }
        case WORLD_SENSOR_COLLISION:
            assert_true(json_is_boolean(json_object_get(o, "contact")));
            break;
        case WORLD_SENSOR_GRIDLINE:
            assert_non_null(json_object_get(o, "line"));
            assert_non_null(json_object_get(o, "offset"));
            break;
        case WORLD_SENSOR_TRANSPONDER:
            assert_non_null(json_object_get(o, "id"));
            assert_non_null(json_object_get(o, "x"));
            assert_non_null(json_object_get(o, "y"));
            break;
        default:
            fail_msg("unexpected sensor type %s", type);
        }
    }
    json_decref(a);
    free(out);

    /* Twice the same: the output is deterministic. */
    char *again, *first;
    run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR "/worlds/hall.yaml' --json", &first);
    run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR "/worlds/hall.yaml' --json", &again);
    assert_string_equal(first, again);
    free(first);
    free(again);
    world_free(&w);
}

/* Placing robots by hand: moved where asked, refused inside an obstacle. */
static void test_sense_place(void **state)
{
    (void)state;
    char *out;
    /* cart1 at (12, 0) heading north (90 deg): its laser, 0.75 m ahead, is at
       (12, 0.75), 1.25 m from the glass wall's face y = 2, and sees it there
       (return 0.05 / 1.25^2 = 0.032). */
    int rc = run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR
                 "/worlds/hall.yaml' --place cart1=12,0,90 --json",
                 &out);
    assert_int_equal(rc, 0);
    json_t *a = json_loads(out, 0, NULL);
    assert_non_null(a);
    size_t i;
    json_t *o;
    bool seen = false;
    json_array_foreach(a, i, o) {
        if (strcmp(json_string_value(json_object_get(o, "robot")), "cart1") ||
            strcmp(json_string_value(json_object_get(o, "sensor")), "laser"))
            continue;
        json_t *m = json_object_get(o, "mount");
        assert_float_equal(json_number_value(json_object_get(m, "x")), 12.0, 1e-12);
        assert_float_equal(json_number_value(json_object_get(m, "y")), 0.75, 1e-12);
        assert_float_equal(json_number_value(json_object_get(m, "yaw")), M_PI / 2, 1e-12);
        json_t *rg = json_object_get(o, "ranges");
        double mid = json_number_value(json_array_get(rg, json_array_size(rg) / 2));
        assert_float_equal(mid, 1.25, 0.06);
        seen = true;
    }
    assert_true(seen);
    json_decref(a);
    free(out);

    /* Inside pillar2 (-0.25..0.25, -5.25..-4.75): refused, exit 2, named. */
    rc = run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR
             "/worlds/hall.yaml' --place cart1=0,-5,0 2>&1",
             &out);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "pillar2"));
    assert_non_null(strstr(out, "cart1"));
    free(out);
    rc = run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR
             "/worlds/hall.yaml' --place nobody=0,0,0 2>&1",
             &out);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "nobody"));
    free(out);
    rc = run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR
             "/worlds/hall.yaml' --place cart1=0,nan,0 2>&1",
             &out);
    assert_int_equal(rc, 2);
    free(out);
    /* Text output names every sensor. */
    rc = run("'" MARIE_EXE "' sense '" MARIE_SOURCE_DIR "/worlds/hall.yaml'", &out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "cart2"));
    assert_non_null(strstr(out, "transponder"));
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_cast),
        cmocka_unit_test(test_laser_wall),
        cmocka_unit_test(test_laser_noise),
        cmocka_unit_test(test_laser_table),
        cmocka_unit_test(test_laser_glass),
        cmocka_unit_test(test_laser_other_robot),
        cmocka_unit_test(test_commit_poses),
        cmocka_unit_test(test_laser_many_robots),
        cmocka_unit_test(test_laser_seed),
        cmocka_unit_test(test_collision),
        cmocka_unit_test(test_gridline_crossings),
        cmocka_unit_test(test_gridline_offset),
        cmocka_unit_test(test_transponder),
        cmocka_unit_test(test_schedule),
        cmocka_unit_test(test_sonar_groups),
        cmocka_unit_test(test_mount_ideal),
        cmocka_unit_test(test_mount_enable),
        cmocka_unit_test(test_mount_refused),
        cmocka_unit_test(test_mount_sonar_group),
        cmocka_unit_test(test_reading_copy),
        cmocka_unit_test(test_snapshot_branch),
        cmocka_unit_test(test_snapshot_gridline),
        cmocka_unit_test(test_snapshot_other_sensors),
        cmocka_unit_test(test_reading_json),
        cmocka_unit_test(test_json_numbers),
        cmocka_unit_test(test_sense_hall_json),
        cmocka_unit_test(test_sense_place),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
