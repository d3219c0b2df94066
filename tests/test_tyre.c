/*
 * test_tyre.c - the plant's tyres through its public API, with the real ODE:
 * the friction cone in combined braking and cornering, the combined-slip law
 * against the brush model's curve for two floor stiffnesses, the bore torque
 * the steering must overcome at a standstill, the deceleration rolling
 * resistance gives a coasting cart, and the tyre fields of a world file's
 * materials.
 *
 * Expected values are computed here from the robot type's and the floor's
 * constants.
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

#define DEG (M_PI / 180.0)

/* A flat floor of one material with the given friction, one default cart at
   the origin facing +x; the tyre fields of the material left at 0. */
static void world_flat(world_db *w, double friction)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "tyre-test");
    w->nmaterials = 1;
    w->materials = calloc(1, sizeof *w->materials);
    assert_non_null(w->materials);
    w->materials[0] = (world_material){.name = "floor", .friction = friction};
    w->floor.min = (world_vec2){-100, -100};
    w->floor.max = (world_vec2){100, 100};
    w->ntypes = 1;
    w->types = calloc(1, sizeof *w->types);
    assert_non_null(w->types);
    world_robot_type_default(&w->types[0]);
    w->nrobots = 1;
    w->robots = calloc(1, sizeof *w->robots);
    assert_non_null(w->robots);
    snprintf(w->robots[0].name, sizeof w->robots[0].name, "cart");
}

static plant_world *plant_new(const world_db *w)
{
    char err[512] = "";
    plant_def def = plant_default_def();
    plant_world *p = plant_create(w, &def, err, sizeof err);
    if (!p)
        fail_msg("plant: %s", err);
    return p;
}

static void step(plant_world *p)
{
    char err[512] = "";
    if (plant_step(p, err, sizeof err))
        fail_msg("plant: %s", err);
}

static void drive(plant_world *p, double u)
{
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_LEFT, u), 0);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_RIGHT, u), 0);
}

static plant_robot_state state_of(const plant_world *p)
{
    plant_robot_state s;
    plant_state(p, 0, &s);
    return s;
}

/* Holds the steering at a left knuckle angle with a PD loop on its encoder. */
static void steer_hold(plant_world *p, const world_motor_def *m, double angle)
{
    double per_rad = m->gear_ratio * m->encoder_ticks / (2 * M_PI);
    plant_robot_state s = state_of(p);
    double e = angle * per_rad - s.encoder[WORLD_AXIS_STEER];
    double u = 0.004 * e - 0.004 * s.motor_speed[WORLD_AXIS_STEER];
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, fmax(fmin(u, 1), -1)), 0);
}

/*
 * Braking in a turn on oil (mu 0.1): the cart drives at full power with the
 * steering at 20 degrees, then reverses its motors at full power. Every
 * tyre's resultant floor force stays within mu N (1 %) at every step, while
 * the rear tyres reach the limit with a large lateral part: under ODE's
 * friction pyramid they carried up to 1.27 mu N.
 */
static void test_friction_cone(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 0.1);
    const world_motor_def *sm = &w.types[0].steer_motor;
    plant_world *p = plant_new(&w);
    double worst = 0, combined = 0;
    drive(p, 1.0);
    for (int i = 0; i < 4000; i++) {
        if (i == 2500)
            drive(p, -1.0);
        steer_hold(p, sm, 20 * DEG);
        step(p);
        plant_robot_state s = state_of(p);
        for (int k = 0; k < PLANT_WHEELS; k++) {
            double f = hypot(s.wheel_traction[k], s.wheel_side_force[k]);
            double limit = 0.1 * s.wheel_load[k];
            worst = fmax(worst, f / limit);
            /* At the limit, with a third or more of it sideways. */
            if (i > 2500 && k < PLANT_WHEEL_FL && f > 0.97 * limit &&
                fabs(s.wheel_side_force[k]) > 0.33 * f && fabs(s.wheel_traction[k]) > 0.33 * f)
                combined = fmax(combined, f / limit);
        }
    }
    print_message("resultant at most %.4f mu N; combined at the limit %.4f mu N\n", worst,
                  combined);
    assert_true(worst <= 1.01);
    assert_true(combined > 0.97);
    plant_destroy(p);
    world_free(&w);
}

/* The brush model's force per unit load at slip ratio s (stiffness k). */
static double brush(double k, double mu, double s)
{
    double sigma = k * fabs(s) / (3 * mu);
    return sigma >= 1 ? mu : mu * (1 - pow(1 - sigma, 3));
}

/*
 * The combined-slip law along the rolling direction: accelerating at full
 * power on a floor of mu 0.8, the rear tyres' traction over their load
 * follows the brush model's curve at their slip ratio, for the floor's own
 * slip stiffness (25) and for the plant's default (50, the field left 0).
 */
static void test_slip_law(void **state)
{
    (void)state;
    const double mu = 0.8, stiff[] = {25, 0};
    for (size_t n = 0; n < sizeof stiff / sizeof stiff[0]; n++) {
        world_db w;
        world_flat(&w, mu);
        w.materials[0].tyre_slip_stiffness = stiff[n];
        double k = stiff[n] > 0 ? stiff[n] : plant_default_def().tyre_slip_stiffness;
        plant_world *p = plant_new(&w);
        drive(p, 1.0);
        int checked = 0;
        for (int i = 0; i < 1500; i++) {
            step(p);
            plant_robot_state s = state_of(p);
            if (s.v < 0.3)
                continue;
            for (int j = PLANT_WHEEL_RL; j <= PLANT_WHEEL_RR; j++) {
                double got = s.wheel_traction[j] / s.wheel_load[j];
                double want = brush(k, mu, s.slip[j]);
                if (i % 250 == 0)
                    print_message("k %.0f: slip %.4f, F/N %.4f, brush %.4f\n", k, s.slip[j], got,
                                  want);
                assert_true(fabs(got - want) < 0.03 * want + 1e-3);
                checked++;
            }
        }
        assert_true(checked > 1000);
        plant_destroy(p);
        world_free(&w);
    }
}

/* Output at which the standing cart's steering starts to turn, ramping it up. */
static double steer_breakaway(plant_world *p)
{
    for (int i = 1; i < 40000; i++) {
        double u = 2e-5 * i;
        assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, u), 0);
        step(p);
        if (fabs(state_of(p).steer_left) > 0)
            return u;
    }
    fail_msg("the steering never broke away");
    return 0;
}

/*
 * The bore torque: at a standstill the steering breaks away when the motor's
 * stall torque Kt G eff u V / R overcomes its static friction plus each front
 * tyre's bore torque mu_b N 2a/3 (a disc of radius a = sqrt(2 r N / k) under
 * uniform pressure, N the tyre's load, k its radial stiffness; the trapezoid
 * passes the right one's on at a ratio 1 at zero steering).
 */
static void test_bore_torque(void **state)
{
    (void)state;
    const double bore[] = {0, 0.8};
    double torque[2], expect = 0;
    for (int n = 0; n < 2; n++) {
        world_db w;
        world_flat(&w, 0.8);
        w.materials[0].bore_friction = bore[n];
        const world_motor_def *m = &w.types[0].steer_motor;
        double r = w.types[0].chassis.front_wheel_radius;
        plant_world *p = plant_new(&w);
        plant_robot_state s = state_of(p);
        double k = plant_default_def().tyre_stiffness;
        if (n == 1)
            for (int j = PLANT_WHEEL_FL; j <= PLANT_WHEEL_FR; j++)
                expect += bore[n] * s.wheel_load[j] * 2 * sqrt(2 * r * s.wheel_load[j] / k) / 3;
        double u = steer_breakaway(p);
        torque[n] = m->torque_constant * m->gear_ratio * m->gear_efficiency * u *
                    m->supply_voltage / m->resistance;
        if (n == 0)
            assert_true(fabs(torque[n] - m->static_friction) < 0.01 * m->static_friction);
        plant_destroy(p);
        world_free(&w);
    }
    print_message("breakaway %.4f N m, with the bore torque %.4f N m: %.4f more, expected "
                  "%.4f\n",
                  torque[0], torque[1], torque[1] - torque[0], expect);
    assert_true(expect > 0.5);
    assert_true(fabs(torque[1] - torque[0] - expect) < 0.02 * expect);
}

/* Deceleration (m/s^2) of a cart coasting (outputs 0) from a steady drive,
   where its forward speed passes v (over +-10 ms). */
static double coast_deceleration(const world_db *w, double v)
{
    plant_world *p = plant_new(w);
    drive(p, 0.6);
    for (int i = 0; i < 3000; i++)
        step(p);
    drive(p, 0.0);
    double speed[4000];
    int n = 0, at = -1;
    for (; n < 4000; n++) {
        step(p);
        speed[n] = state_of(p).v;
        if (at < 0 && n > 10 && speed[n] < v)
            at = n;
        if (at >= 0 && n >= at + 10)
            break;
    }
    assert_true(at > 10 && n < 4000);
    plant_destroy(p);
    return (speed[at - 10] - speed[at + 10]) / 0.020;
}

/*
 * Rolling resistance: coasting through the same speed, a cart on a floor of
 * rolling resistance f decelerates by f g M / M' more than on one without,
 * M its whole mass, M' = M + sum I / r^2 with the wheels' spin inertias (the
 * drive motors' rotors J G^2 with the rear ones).
 */
static void test_rolling_resistance(void **state)
{
    (void)state;
    const double f = 0.02, v = 0.5;
    world_db w;
    world_flat(&w, 0.8);
    double a0 = coast_deceleration(&w, v);
    w.materials[0].rolling_resistance = f;
    double a1 = coast_deceleration(&w, v);
    const world_chassis_def *c = &w.types[0].chassis;
    const world_motor_def *m = &w.types[0].drive_motor;
    double mass = c->mass + 2 * c->rear_wheel_mass + 2 * c->front_wheel_mass +
                  2 * plant_default_def().knuckle_mass;
    double rr = c->rear_left_wheel_radius, rf = c->front_wheel_radius;
    double rear =
        0.5 * c->rear_wheel_mass * rr * rr + m->rotor_inertia * m->gear_ratio * m->gear_ratio;
    double front = 0.5 * c->front_wheel_mass * rf * rf;
    double eff = mass + 2 * rear / (rr * rr) + 2 * front / (rf * rf);
    double expect = f * plant_default_def().gravity * mass / eff;
    print_message("coasting at %.2f m/s: %.4f m/s^2, with rolling resistance %.4f: %.4f more, "
                  "expected %.4f\n",
                  v, a0, a1, a1 - a0, expect);
    assert_true(fabs(a1 - a0 - expect) < 0.03 * expect);
    world_free(&w);
}

#define FIXTURE(name) MARIE_SOURCE_DIR "/tests/fixtures/" name

/* The tyre fields of a world file's materials, and their defaults. */
static void test_material_fields(void **state)
{
    (void)state;
    world_db w;
    char err[512] = "";
    if (world_load(FIXTURE("tyre_floor.yaml"), &w, err, sizeof err))
        fail_msg("%s", err);
    const world_material *oil = &w.materials[world_find_material(&w, "oil")];
    const world_material *dry = &w.materials[world_find_material(&w, "concrete")];
    assert_true(oil->tyre_slip_stiffness == 30 && oil->tyre_cornering_stiffness == 12 &&
                oil->rolling_resistance == 0.02 && oil->bore_friction == 0.1 &&
                oil->aligning_trail == 0.25);
    assert_true(dry->tyre_slip_stiffness == 0 && dry->tyre_cornering_stiffness == 0 &&
                dry->rolling_resistance == 0.01 && dry->bore_friction == 0 &&
                fabs(dry->aligning_trail - 1.0 / 3) < 1e-15);
    world_free(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_friction_cone),
        cmocka_unit_test(test_slip_law),
        cmocka_unit_test(test_bore_torque),
        cmocka_unit_test(test_rolling_resistance),
        cmocka_unit_test(test_material_fields),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
