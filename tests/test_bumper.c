/*
 * test_bumper.c - the plant's compliant bumper through its public API, with
 * the real ODE: a 1 m/s hit into a wall peaks below 5 g, the front switch
 * closes at its travel, the outcome after the hit does not depend on the
 * physics step, and the end stop takes what the travel cannot; the wheels'
 * discs meet a kerb the chassis passes over.
 *
 * Expected values are computed here from the robot type's constants.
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

#include "plant.h"
#include "world.h"

/* x of the wall's face (m); the cart's front is at 0.8 m at the start. */
#define WALL 2.1
/* Output that drives the default cart at about 1 m/s. */
#define U_HIT 0.45
/* s: the motors are cut, the cart coasting back from the wall. */
#define T_OFF 2.0
#define T_END 4.0

/* A concrete floor with an obstacle across +x from x = face, height tall,
   one default cart with a bumper at the origin. */
static void world_across(world_db *w, double face, double tall)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "bumper-test");
    w->nmaterials = 1;
    w->materials = calloc(1, sizeof *w->materials);
    assert_non_null(w->materials);
    w->materials[0] = (world_material){.name = "concrete", .friction = 0.8};
    w->floor.min = (world_vec2){-20, -20};
    w->floor.max = (world_vec2){20, 20};
    w->nobstacles = 1;
    w->obstacles = calloc(1, sizeof *w->obstacles);
    assert_non_null(w->obstacles);
    world_obstacle *o = &w->obstacles[0];
    snprintf(o->name, sizeof o->name, "wall");
    o->shape.n = 4;
    o->shape.v = calloc(4, sizeof *o->shape.v);
    assert_non_null(o->shape.v);
    const world_vec2 v[4] = {{face, -5}, {face + 0.3, -5}, {face + 0.3, 5}, {face, 5}};
    memcpy(o->shape.v, v, sizeof v);
    o->z_bottom = 0;
    o->z_top = tall;
    w->ntypes = 1;
    w->types = calloc(1, sizeof *w->types);
    assert_non_null(w->types);
    world_robot_type_default(&w->types[0]);
    /* The default type's foam band, its switch closing at 5 mm. */
    w->types[0].bumper.travel = 0.04;
    w->types[0].bumper.switch_travel = 0.005;
    w->nrobots = 1;
    w->robots = calloc(1, sizeof *w->robots);
    assert_non_null(w->robots);
    snprintf(w->robots[0].name, sizeof w->robots[0].name, "cart");
}

static void world_wall(world_db *w)
{
    world_across(w, WALL, 1.0);
}

/* How far the outline's front reaches past the wall's face (m). */
static double compression(const plant_robot_state *s, const world_robot_type *t)
{
    double worst = -INFINITY;
    for (int i = 0; i < t->shape.n; i++) {
        world_vec2 v = t->shape.v[i];
        worst = fmax(worst, s->x + cos(s->yaw) * v.x - sin(s->yaw) * v.y - WALL);
    }
    return worst;
}

/* What one hit shows. */
typedef struct hit {
    double speed;      /* m/s at the first contact */
    double peak_force; /* N, front bumper */
    double peak_decel; /* m/s^2, over 2 ms */
    double deepest;    /* m, compression */
    double at_switch;  /* m, compression when the front switch closed */
    bool early_switch; /* closed before any contact */
    plant_robot_state end;
} hit;

/* Drives into the wall at U_HIT until T_OFF, then coasts until T_END. */
static hit run_hit(const world_db *w, double dt)
{
    char err[512] = "";
    plant_def def = plant_default_def();
    def.dt = dt;
    plant_world *p = plant_create(w, &def, err, sizeof err);
    if (!p)
        fail_msg("plant: %s", err);
    const world_robot_type *t = &w->types[0];
    hit h = {.speed = NAN, .at_switch = NAN, .deepest = -INFINITY};
    long steps = lround(T_END / dt), off = lround(T_OFF / dt), window = lround(0.002 / dt);
    double *v = calloc((size_t)steps, sizeof *v);
    assert_non_null(v);
    for (int a = WORLD_AXIS_LEFT; a <= WORLD_AXIS_RIGHT; a++)
        assert_int_equal(plant_set_output(p, 0, a, U_HIT), 0);
    for (long i = 0; i < steps; i++) {
        if (i == off)
            for (int a = WORLD_AXIS_LEFT; a <= WORLD_AXIS_RIGHT; a++)
                assert_int_equal(plant_set_output(p, 0, a, 0), 0);
        if (plant_step(p, err, sizeof err))
            fail_msg("plant: %s", err);
        plant_robot_state s;
        plant_state(p, 0, &s);
        v[i] = s.v;
        double f = s.bumper_force[WORLD_ZONE_FRONT], d = compression(&s, t);
        if (isnan(h.speed) && f > 0)
            h.speed = i > 0 ? v[i - 1] : s.v;
        if (isnan(h.at_switch) && s.bumper[WORLD_ZONE_FRONT]) {
            h.at_switch = d;
            h.early_switch = isnan(h.speed);
        }
        h.peak_force = fmax(h.peak_force, f);
        h.deepest = fmax(h.deepest, d);
        if (i >= window)
            h.peak_decel = fmax(h.peak_decel, (v[i - window] - v[i]) / (window * dt));
        h.end = s;
    }
    free(v);
    plant_destroy(p);
    return h;
}

/*
 * A 1 m/s hit: the bumper's spring k and damper c take the cart's kinetic
 * energy within the travel (undamped, v sqrt(M / k) deep, v sqrt(k M) at
 * most), so the peak stays below 5 g; the front switch closes as the
 * compression passes switch_travel (to one step's travel at that speed);
 * and where the cart ends up after bouncing back differs by less than 2 mm
 * between steps of 1 ms and 0.5 ms.
 */
static void test_bumper_hit(void **state)
{
    (void)state;
    world_db w;
    world_wall(&w);
    const world_bumper_def *b = &w.types[0].bumper;
    const world_chassis_def *c = &w.types[0].chassis;
    double mass = c->mass + 2 * c->rear_wheel_mass + 2 * c->front_wheel_mass +
                  2 * plant_default_def().knuckle_mass;
    double g = plant_default_def().gravity;
    hit h1 = run_hit(&w, 0.001), h2 = run_hit(&w, 0.0005);
    double undamped = h1.speed * sqrt(mass / b->stiffness);
    print_message("hit at %.3f m/s: peak %.0f N (%.2f g), deceleration %.2f g, %.1f mm deep "
                  "(undamped %.1f, travel %.1f), switch at %.2f mm (%.2f)\n",
                  h1.speed, h1.peak_force, h1.peak_force / (mass * g), h1.peak_decel / g,
                  h1.deepest * 1e3, undamped * 1e3, b->travel * 1e3, h1.at_switch * 1e3,
                  b->switch_travel * 1e3);
    print_message("after the hit: 1 kHz (%.5f, %.5f, %.5f), 2 kHz (%.5f, %.5f, %.5f)\n", h1.end.x,
                  h1.end.y, h1.end.yaw, h2.end.x, h2.end.y, h2.end.yaw);
    assert_true(fabs(h1.speed - 1.0) < 0.05);
    assert_true(h1.peak_force < 5 * mass * g);
    assert_true(h1.peak_decel < 5 * g);
    assert_true(h1.deepest > 0.5 * undamped && h1.deepest < b->travel);
    assert_false(h1.early_switch);
    assert_true(fabs(h1.at_switch - b->switch_travel) < 1.5 * h1.speed * 0.001);
    /* Bounced off: clear of the wall and at rest when the run ends. */
    assert_true(compression(&h1.end, &w.types[0]) < -0.01);
    assert_true(fabs(h1.end.v) < 1e-3);
    assert_true(hypot(h1.end.x - h2.end.x, h1.end.y - h2.end.y) < 0.002);
    world_free(&w);
}

/*
 * The end stop: a cart pushing at full power squeezes its bumper by its
 * push over the stiffness, or at most its travel plus the stiff stop's
 * share; a bumper of 5 mm travel ends on the stop, one of 40 mm does not.
 */
static void test_bumper_end_stop(void **state)
{
    (void)state;
    const double travel[] = {0.04, 0.005};
    for (int n = 0; n < 2; n++) {
        world_db w;
        world_wall(&w);
        world_bumper_def *b = &w.types[0].bumper;
        b->travel = travel[n];
        b->switch_travel = fmin(b->switch_travel, b->travel);
        char err[512] = "";
        plant_def def = plant_default_def();
        plant_world *p = plant_create(&w, &def, err, sizeof err);
        if (!p)
            fail_msg("plant: %s", err);
        for (int a = WORLD_AXIS_LEFT; a <= WORLD_AXIS_RIGHT; a++)
            assert_int_equal(plant_set_output(p, 0, a, 1.0), 0);
        for (int i = 0; i < 6000; i++)
            if (plant_step(p, err, sizeof err))
                fail_msg("plant: %s", err);
        plant_robot_state s;
        plant_state(p, 0, &s);
        double f = s.bumper_force[WORLD_ZONE_FRONT], d = compression(&s, &w.types[0]);
        double spring = f / b->stiffness;
        double stop = b->travel + (f - b->stiffness * b->travel) / def.bumper_stiffness;
        double expect = spring <= b->travel ? spring : stop;
        print_message("travel %.0f mm: pushing %.0f N, %.3f mm deep, expected %.3f mm\n",
                      b->travel * 1e3, f, d * 1e3, expect * 1e3);
        assert_true(f > 100);
        assert_true(s.bumper[WORLD_ZONE_FRONT]);
        assert_true(fabs(d - expect) < 0.02 * expect + 2e-4);
        if (n == 1)
            assert_true(spring > b->travel);
        else
            assert_true(spring < b->travel);
        plant_destroy(p);
        world_free(&w);
    }
}

/*
 * The wheels' discs collide: a kerb 4 cm high passes under the chassis
 * (shape_bottom 8 cm) and stops the cart with its front wheels against it,
 * where the disc's chord at the kerb's top edge touches the kerb's face:
 * the front axle sqrt(r^2 - (r - h)^2) short of it. No bumper switch closes.
 */
static void test_wheels_meet_kerb(void **state)
{
    (void)state;
    const double face = 1.5, h = 0.04;
    world_db w;
    world_across(&w, face, h);
    const world_chassis_def *c = &w.types[0].chassis;
    char err[512] = "";
    plant_def def = plant_default_def();
    plant_world *p = plant_create(&w, &def, err, sizeof err);
    if (!p)
        fail_msg("plant: %s", err);
    for (int a = WORLD_AXIS_LEFT; a <= WORLD_AXIS_RIGHT; a++)
        assert_int_equal(plant_set_output(p, 0, a, 0.3), 0);
    plant_robot_state s;
    for (int i = 0; i < 4000; i++) {
        if (plant_step(p, err, sizeof err))
            fail_msg("plant: %s", err);
        plant_state(p, 0, &s);
        for (int z = 0; z < WORLD_ZONES; z++)
            assert_false(s.bumper[z]);
    }
    double r = c->front_wheel_radius;
    double expect = face - sqrt(r * r - (r - h) * (r - h)) - c->wheelbase;
    print_message("against the kerb: x %.4f m, expected %.4f m, v %.2g m/s\n", s.x, expect, s.v);
    assert_true(fabs(s.x - expect) < 0.002);
    assert_true(fabs(s.v) < 1e-3);
    plant_destroy(p);
    world_free(&w);
}

#define FIXTURE(name) MARIE_SOURCE_DIR "/tests/fixtures/" name

/* A robot type's bumper from its file; one whose switch would close beyond
   its travel is refused at its line and column. */
static void test_bumper_loaded(void **state)
{
    (void)state;
    world_db w;
    char err[512] = "";
    if (world_load(FIXTURE("tyre_floor.yaml"), &w, err, sizeof err))
        fail_msg("%s", err);
    const world_bumper_def *b = &w.types[w.robots[0].type].bumper;
    assert_true(b->travel == 0.04 && b->stiffness == 5e4 && b->damping == 700 &&
                b->switch_travel == 0.005);
    world_free(&w);
    assert_int_not_equal(world_load(FIXTURE("bad_bumper/world.yaml"), &w, err, sizeof err), 0);
    print_message("%s\n", err);
    assert_non_null(strstr(err, "bad_bumper_cart.yaml:3:9"));
    assert_non_null(strstr(err, "switch_travel (0.05 m) exceeds travel (0.04 m)"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bumper_hit),
        cmocka_unit_test(test_bumper_end_stop),
        cmocka_unit_test(test_wheels_meet_kerb),
        cmocka_unit_test(test_bumper_loaded),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
