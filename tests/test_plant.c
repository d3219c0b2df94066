/*
 * test_plant.c - the ODE plant of the MARIE cart through its public API, with
 * the real ODE: the steady speed the motor model predicts, breakaway, the
 * steering trapezoid against the closed-form four-bar, the turning radius,
 * tyre slip on an oily patch, pushing into a wall, carts colliding,
 * overrides, bit-identical runs, blow-up reports, refused inputs, and runs
 * branched from a snapshot.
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

#define DEG (M_PI / 180.0)
#define FIXTURE(name) MARIE_SOURCE_DIR "/tests/fixtures/" name

/* --- worlds and plants ------------------------------------------------------ */

/* A flat floor of one material, n default carts at (0, 4 i) facing +x. */
static void world_flat(world_db *w, int n, double friction)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "plant-test");
    w->nmaterials = 1;
    w->materials = calloc(1, sizeof *w->materials);
    assert_non_null(w->materials);
    w->materials[0] = (world_material){.name = "floor", .sound_reflectivity = 0.8,
                                     .light_reflectivity = 0.4, .friction = friction};
    w->floor.min = (world_vec2){-50, -50};
    w->floor.max = (world_vec2){50, 50};
    w->ntypes = 1;
    w->types = calloc(1, sizeof *w->types);
    assert_non_null(w->types);
    world_robot_type_default(&w->types[0]);
    w->nrobots = n;
    w->robots = calloc((size_t)n, sizeof *w->robots);
    assert_non_null(w->robots);
    for (int i = 0; i < n; i++) {
        snprintf(w->robots[i].name, sizeof w->robots[i].name, "cart%d", i);
        w->robots[i].y = 4.0 * i;
    }
}

static void world_file(world_db *w, const char *path)
{
    char err[512] = "";
    if (world_load(path, w, err, sizeof err))
        fail_msg("%s", err);
}

static plant_world *plant_new(const world_db *w, const plant_def *def)
{
    char err[512] = "";
    plant_world *p = plant_create(w, def, err, sizeof err);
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

static void run(plant_world *p, double seconds)
{
    long n = lround(seconds / 0.001);
    for (long i = 0; i < n; i++)
        step(p);
}

static void drive(plant_world *p, int robot, double u)
{
    assert_int_equal(plant_set_output(p, robot, WORLD_AXIS_LEFT, u), 0);
    assert_int_equal(plant_set_output(p, robot, WORLD_AXIS_RIGHT, u), 0);
}

static plant_robot_state state_of(const plant_world *p, int robot)
{
    plant_robot_state s;
    plant_state(p, robot, &s);
    return s;
}

/* --- the physics the test expects --------------------------------------- */

/* Steady wheel speed (rad/s) at output u: motor torque Kt G eff (V - Ke G w) / R
   equals the drive train's kinetic plus viscous friction. */
static double steady_wheel_speed(const world_motor_def *m, double u)
{
    double k = m->torque_constant * m->gear_ratio * m->gear_efficiency / m->resistance;
    return (k * u * m->supply_voltage - m->kinetic_friction) /
           (k * m->emf_constant * m->gear_ratio + m->viscous_friction);
}

/*
 * Right knuckle angle of the trapezoid for a left knuckle angle: the tie rod
 * |A - B| = rod with A on the left arm's circle and B = K_R + R(d) b on the
 * right's gives P cos d + Q sin d = k (the four-bar's angle equation).
 */
static double fourbar_right(const world_chassis_def *c, double left)
{
    double l = c->steer_arm_length, b = c->steer_arm_angle, h = c->kingpin_track / 2;
    double rod = c->kingpin_track - 2 * l * sin(b);
    double ax = -l * cos(b), ay = -l * sin(b); /* left arm at zero */
    double bx = -l * cos(b), by = l * sin(b);  /* right arm at zero */
    /* Left ball joint relative to the right kingpin. */
    double dx = cos(left) * ax - sin(left) * ay;
    double dy = 2 * h + sin(left) * ax + cos(left) * ay;
    double k = (dx * dx + dy * dy + l * l - rod * rod) / 2;
    double pp = dx * bx + dy * by, qq = dy * bx - dx * by;
    /* NaN where the linkage cannot close. */
    double base = atan2(qq, pp), spread = acos(k / hypot(pp, qq));
    double r1 = base + spread, r2 = base - spread;
    return fabs(r1 - left) < fabs(r2 - left) ? r1 : r2;
}

/* Holds the steering motor at a knuckle angle with a PD loop on its encoder. */
static void steer_hold(plant_world *p, int robot, const world_motor_def *m, double angle)
{
    double per_rad = m->gear_ratio * m->encoder_ticks / (2 * M_PI);
    plant_robot_state s = state_of(p, robot);
    double e = angle * per_rad - s.encoder[WORLD_AXIS_STEER];
    double u = 0.004 * e - 0.004 * s.motor_speed[WORLD_AXIS_STEER];
    assert_int_equal(plant_set_output(p, robot, WORLD_AXIS_STEER, fmax(fmin(u, 1), -1)), 0);
}

/* --- tests ---------------------------------------------------------------- */

/* Straight drive at constant voltage settles where the motor model says. */
static void test_steady_speed(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 1.0);
    const world_robot_type *t = &w.types[0];
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    const double u = 0.5;
    drive(p, 0, u);
    run(p, 6.0);
    plant_robot_state s = state_of(p, 0);
    double wss = steady_wheel_speed(&t->drive_motor, u);
    double vss = wss * t->chassis.rear_left_wheel_radius;
    print_message("steady speed %.5f m/s, motor model %.5f m/s\n", s.v, vss);
    assert_true(fabs(s.v - vss) < 0.03 * vss);
    assert_true(fabs(s.wheel_speed[PLANT_WHEEL_RL] - wss) < 0.03 * wss);
    assert_true(fabs(s.wheel_speed[PLANT_WHEEL_RR] - wss) < 0.03 * wss);
    /* The front wheels roll freely at v / r. */
    double wf = s.v / t->chassis.front_wheel_radius;
    assert_true(fabs(s.wheel_speed[PLANT_WHEEL_FL] - wf) < 0.01 * wf);
    /* Armature current (V - Ke G w) / R, motor shaft at G w. */
    const world_motor_def *m = &t->drive_motor;
    double i = (u * m->supply_voltage - m->emf_constant * m->gear_ratio * wss) / m->resistance;
    assert_true(fabs(s.motor_current[WORLD_AXIS_LEFT] - i) < 0.03 * i);
    assert_true(fabs(s.motor_speed[WORLD_AXIS_LEFT] - m->gear_ratio * wss) < 0.03 * m->gear_ratio * wss);
    assert_true(fabs(s.motor_output[WORLD_AXIS_LEFT] - u) < 1e-12);
    /* Straight on: no drift sideways, no turn. */
    assert_true(fabs(s.y) < 1e-3 && fabs(s.yaw) < 1e-3);
    assert_true(s.x > 0.8 * vss * 5.0);
    /* Encoder: G angle / 2 pi x ticks of the wheel's turned angle, to the nearest count. */
    double ticks = m->gear_ratio * s.wheel_angle[PLANT_WHEEL_RL] / (2 * M_PI) * m->encoder_ticks;
    assert_true(fabs(s.encoder[WORLD_AXIS_LEFT] - floor(ticks + 0.5)) < 0.5);
    plant_destroy(p);
    world_free(&w);
}

/* Below the breakaway voltage nothing moves; above it, the cart drives off. */
static void test_breakaway(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 2, 1.0);
    const world_motor_def *m = &w.types[0].drive_motor;
    /* Stall torque Kt G eff V / R equals the static friction at V_break. */
    double v_break = m->static_friction * m->resistance /
                     (m->torque_constant * m->gear_ratio * m->gear_efficiency);
    double u_break = v_break / m->supply_voltage;
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    plant_robot_state a0 = state_of(p, 0), b0 = state_of(p, 1);
    drive(p, 0, 0.9 * u_break);
    drive(p, 1, 1.2 * u_break);
    run(p, 2.0);
    plant_robot_state a = state_of(p, 0), b = state_of(p, 1);
    assert_true(hypot(a.x - a0.x, a.y - a0.y) < 1e-3);
    assert_int_equal(a.encoder[WORLD_AXIS_LEFT], a0.encoder[WORLD_AXIS_LEFT]);
    assert_true(fabs(a.wheel_speed[PLANT_WHEEL_RL]) < 1e-9);
    /* Above: it moves, at roughly the motor model's speed for that voltage. */
    double vss = steady_wheel_speed(m, 1.2 * u_break) * w.types[0].chassis.rear_left_wheel_radius;
    assert_true(b.x - b0.x > 0.5 * vss * 2.0);
    assert_true(b.encoder[WORLD_AXIS_LEFT] > 1000);
    plant_destroy(p);
    world_free(&w);
}

/*
 * A jam (plant_set_brake): both drives at full output, whose stall torque at
 * the wheel is Kt G eff V / R. A jam of 1.1 times it holds the cart still,
 * encoders and all; one of half of it lets the other cart go; released, the
 * held cart goes too. The steering jammed does not turn at full output.
 */
static void test_brake(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 2, 1.0);
    const world_motor_def *m = &w.types[0].drive_motor;
    double stall = m->torque_constant * m->gear_ratio * m->gear_efficiency * m->supply_voltage /
                   m->resistance;
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    assert_int_equal(plant_set_brake(p, 0, WORLD_AXIS_LEFT, NAN), -1);
    assert_int_equal(plant_set_brake(p, 0, WORLD_AXIS_LEFT, -1), -1);
    for (int a = 0; a < 2; a++) {
        assert_int_equal(plant_set_brake(p, 0, a, 1.1 * stall), 0);
        assert_int_equal(plant_set_brake(p, 1, a, 0.5 * stall), 0);
    }
    assert_int_equal(plant_set_brake(p, 0, WORLD_AXIS_STEER, 1e6), 0);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, 1.0), 0);
    plant_robot_state a0 = state_of(p, 0), b0 = state_of(p, 1);
    drive(p, 0, 1.0);
    drive(p, 1, 1.0);
    run(p, 1.0);
    plant_robot_state a = state_of(p, 0), b = state_of(p, 1);
    assert_true(hypot(a.x - a0.x, a.y - a0.y) < 1e-3);
    for (int k = 0; k < WORLD_AXES; k++)
        assert_int_equal(a.encoder[k], a0.encoder[k]);
    assert_true(fabs(a.wheel_speed[PLANT_WHEEL_RL]) < 1e-9);
    assert_true(fabs(a.steer_left - a0.steer_left) < 1e-9);
    assert_true(b.x - b0.x > 0.1);
    for (int k = 0; k < WORLD_AXES; k++)
        assert_int_equal(plant_set_brake(p, 0, k, 0), 0);
    run(p, 1.0);
    plant_robot_state c = state_of(p, 0);
    assert_true(c.x - a.x > 0.1);
    assert_true(fabs(c.steer_left - a0.steer_left) > 0.05);
    plant_destroy(p);
    world_free(&w);
}

/* The inner and outer front wheel angles follow the closed-form four-bar. */
static void test_steering_linkage(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 0.8);
    const world_robot_type *t = &w.types[0];
    const double angles[] = {5 * DEG, 15 * DEG, 30 * DEG, -5 * DEG, -15 * DEG, -30 * DEG};
    for (size_t k = 0; k < sizeof angles / sizeof angles[0]; k++) {
        plant_def def = plant_default_def();
        plant_world *p = plant_new(&w, &def);
        drive(p, 0, 0.1);
        for (int i = 0; i < 3000; i++) {
            steer_hold(p, 0, &t->steer_motor, angles[k]);
            step(p);
        }
        plant_robot_state s = state_of(p, 0);
        /* Held near the target, and the encoder reads the left knuckle. */
        assert_true(fabs(s.steer_left - angles[k]) < 0.5 * DEG);
        double ticks = t->steer_motor.gear_ratio * s.steer_left / (2 * M_PI) *
                       t->steer_motor.encoder_ticks;
        assert_true(fabs(s.encoder[WORLD_AXIS_STEER] - floor(ticks + 0.5)) < 0.5);
        double right = fourbar_right(&t->chassis, s.steer_left);
        print_message("left %.3f deg: right %.3f deg, four-bar %.3f deg\n", s.steer_left / DEG,
                      s.steer_right / DEG, right / DEG);
        /* The plant's trapezoid (circle meets circle) against the angle
           equation above: two derivations of one closed form. */
        assert_true(fabs(s.steer_right - right) < 1e-9);
        /* Trapezoid: the inner wheel turns more than the outer one. */
        if (angles[k] > 0)
            assert_true(s.steer_left > s.steer_right);
        else
            assert_true(s.steer_right < s.steer_left);
        plant_destroy(p);
    }
    world_free(&w);
}

/*
 * The steering motor at a constant output, the cart standing: the knuckle
 * turns at the speed where the motor torque Kt G eff (V - Ke G w) / R meets
 * the steering's kinetic and viscous friction (the free front wheels roll
 * round their kingpins against next to nothing), and below the static
 * friction it does not turn at all.
 */
static void test_steering_motor_speed(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 0.8);
    const world_motor_def *m = &w.types[0].steer_motor;
    double k = m->torque_constant * m->gear_ratio * m->gear_efficiency / m->resistance;
    const double us[] = {0.1, -0.1};
    for (size_t n = 0; n < sizeof us / sizeof us[0]; n++) {
        plant_def def = plant_default_def();
        plant_world *p = plant_new(&w, &def);
        assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, us[n]), 0);
        run(p, 0.2);
        plant_robot_state a = state_of(p, 0);
        run(p, 0.1);
        plant_robot_state b = state_of(p, 0);
        double rate = (b.steer_left - a.steer_left) / 0.1;
        double sign = us[n] > 0 ? 1 : -1;
        double expect = sign * (k * fabs(us[n]) * m->supply_voltage - m->kinetic_friction) /
                        (k * m->emf_constant * m->gear_ratio + m->viscous_friction);
        print_message("steering at u = %+.1f: %.4f rad/s, motor model %.4f rad/s\n", us[n],
                      rate, expect);
        assert_true(fabs(rate - expect) < 0.01 * fabs(expect));
        assert_true(fabs(b.motor_speed[WORLD_AXIS_STEER] - m->gear_ratio * expect) <
                    0.01 * m->gear_ratio * fabs(expect));
        plant_destroy(p);
    }
    /* Below breakaway: stall torque k u V under the static friction. */
    double u_hold = 0.9 * m->static_friction / (k * m->supply_voltage);
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, u_hold), 0);
    run(p, 0.5);
    plant_robot_state s = state_of(p, 0);
    assert_true(fabs(s.steer_left) < 1e-12);
    assert_int_equal(s.encoder[WORLD_AXIS_STEER], 0);
    plant_destroy(p);
    world_free(&w);
}

/* How far the left knuckle turns before the trapezoid's dead point (where the
   four-bar angle equation has no solution), by bisection. */
static double dead_point(const world_chassis_def *c, int sign)
{
    double lo = 0, hi = M_PI / 2;
    for (int i = 0; i < 60; i++) {
        double mid = 0.5 * (lo + hi);
        if (isnan(fourbar_right(c, sign * mid)))
            hi = mid;
        else
            lo = mid;
    }
    return lo;
}

/*
 * Full steering output either way runs the left knuckle onto its stop: the
 * type's max_steer_angle, or 3 degrees short of the linkage's dead point when
 * that comes first. Both with the default rotor and with one so light that
 * only the implicit back-EMF keeps the steering's step stable.
 */
static void test_steering_stops(void **state)
{
    (void)state;
    const double rotors[] = {-1, 1e-8};
    for (size_t k = 0; k < 2; k++) {
        world_db w;
        world_flat(&w, 1, 0.8);
        world_robot_type *t = &w.types[0];
        if (rotors[k] > 0)
            t->steer_motor.rotor_inertia = rotors[k];
        const world_chassis_def *c = &t->chassis;
        double left_stop = fmin(c->max_steer_angle, dead_point(c, 1) - 3 * DEG);
        double right_stop = fmin(c->max_steer_angle, dead_point(c, -1) - 3 * DEG);
        assert_true(right_stop < c->max_steer_angle); /* the default linkage locks first */
        plant_def def = plant_default_def();
        plant_world *p = plant_new(&w, &def);
        drive(p, 0, 0.1);
        assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, 0.5), 0);
        run(p, 1.5);
        plant_robot_state s = state_of(p, 0);
        print_message("stops: left %.3f deg (expected %.3f)", s.steer_left / DEG, left_stop / DEG);
        assert_true(fabs(s.steer_left - left_stop) < 0.3 * DEG);
        assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, -0.5), 0);
        run(p, 1.5);
        s = state_of(p, 0);
        print_message(", right %.3f deg (expected %.3f)\n", s.steer_left / DEG, -right_stop / DEG);
        assert_true(fabs(s.steer_left + right_stop) < 0.3 * DEG);
        double ticks = t->steer_motor.gear_ratio * s.steer_left / (2 * M_PI) *
                       t->steer_motor.encoder_ticks;
        assert_true(fabs(s.encoder[WORLD_AXIS_STEER] - floor(ticks + 0.5)) < 0.5);
        plant_destroy(p);
        world_free(&w);
    }
}

/* Held steering at slow speed: the radius the linkage's angles give. */
static void test_turning_radius(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 0.8);
    const world_robot_type *t = &w.types[0];
    const double angles[] = {12 * DEG, -12 * DEG, 25 * DEG};
    for (size_t k = 0; k < sizeof angles / sizeof angles[0]; k++) {
        plant_def def = plant_default_def();
        plant_world *p = plant_new(&w, &def);
        drive(p, 0, 0.1);
        for (int i = 0; i < 2000; i++) {
            steer_hold(p, 0, &t->steer_motor, angles[k]);
            step(p);
        }
        /* Arc length over heading change while the motor angle is held. */
        plant_robot_state s0 = state_of(p, 0), prev = s0;
        double arc = 0;
        for (int i = 0; i < 4000; i++) {
            steer_hold(p, 0, &t->steer_motor, angles[k]);
            step(p);
            plant_robot_state s = state_of(p, 0);
            arc += hypot(s.x - prev.x, s.y - prev.y);
            prev = s;
        }
        double turn = prev.yaw - s0.yaw;
        double measured = arc / fabs(turn);
        /* Bicycle equivalent of the two front wheels: mean of their cotangents. */
        double dl = prev.steer_left, dr = fourbar_right(&t->chassis, dl);
        double geometric = t->chassis.wheelbase * 0.5 * fabs(1 / tan(dl) + 1 / tan(dr));
        print_message("steer %.2f deg: radius %.4f m, linkage %.4f m\n", dl / DEG, measured,
                      geometric);
        assert_true(fabs(measured - geometric) < 0.03 * geometric);
        assert_true(turn * angles[k] > 0); /* turns the way it steers */
        plant_destroy(p);
    }
    world_free(&w);
}

/* Full torque spins the wheels on oil, barely slips on concrete. */
static void test_slip(void **state)
{
    (void)state;
    world_db w;
    world_file(&w, FIXTURE("plant_oil.yaml"));
    int dry = world_find_robot(&w, "dry"), oily = world_find_robot(&w, "oily");
    int oil = world_find_material(&w, "oil"), concrete = world_find_material(&w, "concrete");
    assert_true(dry >= 0 && oily >= 0 && oil >= 0 && concrete >= 0);
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    drive(p, dry, 1.0);
    drive(p, oily, 1.0);
    double oily_min = 1, dry_max = 0;
    int dry_samples = 0;
    for (int i = 0; i < 1000; i++) {
        step(p);
        plant_robot_state so = state_of(p, oily), sd = state_of(p, dry);
        assert_int_equal(so.wheel_material[PLANT_WHEEL_RL], oil);
        assert_int_equal(sd.wheel_material[PLANT_WHEEL_RL], concrete);
        if (i >= 100)
            for (int k = PLANT_WHEEL_RL; k <= PLANT_WHEEL_RR; k++)
                oily_min = fmin(oily_min, so.slip[k]);
        if (sd.v > 0.2) {
            dry_samples++;
            for (int k = PLANT_WHEEL_RL; k <= PLANT_WHEEL_RR; k++)
                dry_max = fmax(dry_max, fabs(sd.slip[k]));
        }
    }
    print_message("slip on oil >= %.3f, on concrete <= %.4f\n", oily_min, dry_max);
    assert_true(oily_min > 0.20);
    assert_true(dry_samples > 800);
    assert_true(dry_max < 0.02);
    /* Traction on oil is capped by Coulomb: mu N per wheel. */
    plant_robot_state so = state_of(p, oily);
    double mu = w.materials[oil].friction;
    for (int k = PLANT_WHEEL_RL; k <= PLANT_WHEEL_RR; k++)
        assert_true(fabs(so.wheel_traction[k] - mu * so.wheel_load[k]) < 0.02 * mu * so.wheel_load[k]);
    plant_destroy(p);
    world_free(&w);
}

/* Front corners' penetration into the wall whose face is at x = face. */
static double penetration(const plant_robot_state *s, const world_robot_type *t, double face)
{
    double worst = -INFINITY;
    for (int i = 0; i < t->shape.n; i++) {
        world_vec2 v = t->shape.v[i];
        double x = s->x + cos(s->yaw) * v.x - sin(s->yaw) * v.y;
        worst = fmax(worst, x - face);
    }
    return worst;
}

/* Ten seconds of full torque into a wall: front bumper, shallow, finite. */
static void wall_push(const char *fixture)
{
    world_db w;
    world_file(&w, fixture);
    const world_robot_type *t = &w.types[w.robots[0].type];
    double face = w.obstacles[0].shape.v[0].x;
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    drive(p, 0, 1.0);
    double deepest = -INFINITY;
    int pushing = 0;
    for (int i = 0; i < 11000; i++) {
        step(p);
        plant_robot_state s = state_of(p, 0);
        assert_true(isfinite(s.x) && isfinite(s.v) && isfinite(s.bumper_force[WORLD_ZONE_FRONT]));
        deepest = fmax(deepest, penetration(&s, t, face));
        if (i >= 1000) {
            assert_true(s.bumper[WORLD_ZONE_FRONT]);
            assert_false(s.bumper[WORLD_ZONE_REAR] || s.bumper[WORLD_ZONE_LEFT] || s.bumper[WORLD_ZONE_RIGHT]);
            pushing++;
        }
    }
    assert_int_equal(pushing, 10000);
    print_message("deepest penetration %.2f mm\n", deepest * 1e3);
    assert_true(deepest > 0 && deepest < 0.01);
    /* At rest against the wall, the wall's push balances the floor's. */
    plant_robot_state s = state_of(p, 0);
    double traction = 0;
    for (int k = 0; k < PLANT_WHEELS; k++)
        traction += s.wheel_traction[k];
    assert_true(traction > 100);
    assert_true(fabs(s.bumper_force[WORLD_ZONE_FRONT] - traction) < 0.02 * traction);
    assert_true(fabs(s.v) < 1e-3);
    plant_destroy(p);
    world_free(&w);
}

static void test_wall_push(void **state)
{
    (void)state;
    wall_push(FIXTURE("plant_wall.yaml"));
}

/* The same against the inside face of an L-shaped obstacle (cut in triangles). */
static void test_wall_push_concave(void **state)
{
    (void)state;
    wall_push(FIXTURE("plant_wall_concave.yaml"));
}

/* Two carts driving head on: both front bumpers, equal and opposite. */
static void test_carts_collide(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 2, 0.8);
    w.robots[1].x = 2.2;
    w.robots[1].y = 0;
    w.robots[1].yaw = M_PI;
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    drive(p, 0, 0.4);
    drive(p, 1, 0.4);
    run(p, 3.0);
    plant_robot_state a = state_of(p, 0), b = state_of(p, 1);
    assert_true(a.bumper[WORLD_ZONE_FRONT] && b.bumper[WORLD_ZONE_FRONT]);
    assert_false(a.bumper[WORLD_ZONE_REAR] || b.bumper[WORLD_ZONE_REAR]);
    assert_true(a.bumper_force[WORLD_ZONE_FRONT] > 50);
    assert_true(fabs(a.bumper_force[WORLD_ZONE_FRONT] - b.bumper_force[WORLD_ZONE_FRONT]) < 1e-9);
    /* Symmetric push: they meet in the middle, 1.6 m of outline between them. */
    assert_true(fabs(0.5 * (a.x + b.x) - 1.1) < 0.01);
    assert_true(b.x - a.x > 1.6 - 0.01 && b.x - a.x < 1.6 + 0.01);
    plant_destroy(p);
    world_free(&w);
}

/* A larger rear wheel radius in the plant drives faster at the same motor speed. */
static void test_override_radius(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 2, 1.0);
    plant_override ov[2] = {plant_override_none(), plant_override_none()};
    ov[1].rear_left_wheel_radius = 0.12;
    ov[1].rear_right_wheel_radius = 0.12;
    plant_def def = plant_default_def();
    def.overrides = ov;
    plant_world *p = plant_new(&w, &def);
    drive(p, 0, 0.5);
    drive(p, 1, 0.5);
    run(p, 5.0);
    plant_robot_state a = state_of(p, 0), b = state_of(p, 1);
    double g = w.types[0].drive_motor.gear_ratio;
    double ra = w.types[0].chassis.rear_left_wheel_radius, rb = 0.12;
    /* v = r w_motor / G for each, and the motors turn alike. */
    assert_true(fabs(a.v - ra * a.motor_speed[WORLD_AXIS_LEFT] / g) < 0.01 * a.v);
    assert_true(fabs(b.v - rb * b.motor_speed[WORLD_AXIS_LEFT] / g) < 0.01 * b.v);
    assert_true(fabs(a.motor_speed[WORLD_AXIS_LEFT] - b.motor_speed[WORLD_AXIS_LEFT]) <
                0.02 * a.motor_speed[WORLD_AXIS_LEFT]);
    assert_true(b.v > 1.15 * a.v);
    plant_destroy(p);
    world_free(&w);
}

/* The same inputs give bit-identical trajectories, even interleaved. */
static void test_deterministic(void **state)
{
    (void)state;
    world_db w;
    world_file(&w, FIXTURE("plant_wall.yaml"));
    plant_def def = plant_default_def();
    plant_world *p[2] = {plant_new(&w, &def), plant_new(&w, &def)};
    const world_motor_def *m = &w.types[0].steer_motor;
    for (int i = 0; i < 4000; i++) {
        double t = i * 0.001;
        for (int k = 0; k < 2; k++) {
            drive(p[k], 0, 0.6 + 0.4 * sin(2 * t));
            steer_hold(p[k], 0, m, 20 * DEG * sin(3 * t));
            step(p[k]);
        }
        plant_robot_state a = state_of(p[0], 0), b = state_of(p[1], 0);
        const double va[] = {a.x, a.y, a.yaw, a.z, a.v, a.omega, a.steer_left, a.steer_right,
                             a.wheel_speed[0], a.wheel_speed[1], a.wheel_speed[2], a.wheel_speed[3],
                             a.motor_current[0], a.motor_current[2], a.bumper_force[0]};
        const double vb[] = {b.x, b.y, b.yaw, b.z, b.v, b.omega, b.steer_left, b.steer_right,
                             b.wheel_speed[0], b.wheel_speed[1], b.wheel_speed[2], b.wheel_speed[3],
                             b.motor_current[0], b.motor_current[2], b.bumper_force[0]};
        assert_memory_equal(va, vb, sizeof va);
        assert_memory_equal(a.encoder, b.encoder, sizeof a.encoder);
    }
    /* It did steer, and reach the wall on the way. */
    plant_robot_state a = state_of(p[0], 0);
    assert_true(a.bumper[WORLD_ZONE_FRONT] && fabs(a.yaw) > 1 * DEG);
    plant_destroy(p[0]);
    plant_destroy(p[1]);
    world_free(&w);
}

/* A runaway is an error naming the robot and the time, and stays one. */
static void test_blow_up_reported(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 1.0);
    plant_def def = plant_default_def();
    def.max_speed = 0.3;
    plant_world *p = plant_new(&w, &def);
    drive(p, 0, 1.0);
    char err[512] = "";
    int i, rc = 0;
    for (i = 0; i < 2000 && !(rc = plant_step(p, err, sizeof err)); i++)
        ;
    assert_int_equal(rc, -1);
    assert_non_null(strstr(err, "robot 'cart0' blew up at t = "));
    assert_non_null(strstr(err, "max_speed"));
    double t = atof(strstr(err, "t = ") + 4);
    assert_true(fabs(t - (i + 1) * 0.001) < 1e-9 && t < 1.0);
    char again[512] = "";
    assert_int_equal(plant_step(p, again, sizeof again), -1);
    assert_string_equal(err, again);
    plant_destroy(p);
    world_free(&w);
}

/* --- the sanity watch ------------------------------------------------------- */

/*
 * A heavy cart (mass 1000 kg, inside the documented range) with no input
 * stands still on its tyres: it rests about 15 mm deep, and neither moves,
 * nor turns, nor sinks. ODE's cap on the speed of contact correction once
 * held each tyre's spring to 2.2 kN: such a cart sank through the floor at
 * 0.13 m/s, pitched over and logged its heading as pi.
 */
static void test_heavy_cart_stands(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 0.9);
    plant_override ov = plant_override_none();
    ov.mass = 1000;
    plant_def def = plant_default_def();
    def.overrides = &ov;
    plant_world *p = plant_new(&w, &def);
    plant_robot_state s0 = state_of(p, 0);
    print_message("heavy cart at rest: z %.4f m, pitch %.4f rad, rear load %.0f N\n", s0.z,
                  s0.pitch, s0.wheel_load[PLANT_WHEEL_RL]);
    assert_true(s0.z < -0.01 && s0.z > -0.03);
    assert_true(fabs(s0.pitch) < 0.02);
    double worst_v = 0;
    for (int i = 0; i < 5000; i++) {
        step(p);
        plant_robot_state s = state_of(p, 0);
        worst_v = fmax(worst_v, fabs(s.v));
        assert_true(fabs(s.v) < 1e-3);
        assert_true(fabs(remainder(s.yaw - s0.yaw, 2 * M_PI)) < 1e-6);
        assert_true(hypot(s.x - s0.x, s.y - s0.y) < 1e-4);
        assert_true(fabs(s.z - s0.z) < 1e-4);
    }
    print_message("over 5 s: |v| at most %.3g m/s\n", worst_v);
    /* And it drives. */
    drive(p, 0, 0.6);
    run(p, 3.0);
    plant_robot_state s = state_of(p, 0);
    assert_true(s.v > 0.2 && s.x > s0.x + 0.3);
    assert_true(fabs(s.pitch) < 0.05);
    plant_destroy(p);
    world_free(&w);
}

/* A cart its tyres cannot carry is refused at creation, in words. */
static void test_overloaded_tyres_refused(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 0.9);
    plant_override ov = plant_override_none();
    ov.mass = 4000;
    plant_def def = plant_default_def();
    def.overrides = &ov;
    char err[512] = "";
    assert_null(plant_create(&w, &def, err, sizeof err));
    print_message("%s\n", err);
    assert_non_null(strstr(err, "robot 'cart0' at rest: the rear left tyre is pressed"));
    assert_non_null(strstr(err, "more than the tyre carries"));
    world_free(&w);
}

/*
 * A cart whose centre of mass is 1.5 m up tips over in a curve the default
 * cart takes at ease; the plant models a cart on its tyres only, so the run
 * stops there with the robot, the time and the tilt, and stays stopped.
 */
static void test_tipping_over_reported(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 0.9);
    w.types[0].chassis.com_height = 1.5;
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    const world_robot_type *t = &w.types[0];
    char err[512] = "";
    int i, rc = 0;
    for (i = 0; i < 10000 && !rc; i++) {
        drive(p, 0, 0.9);
        steer_hold(p, 0, &t->steer_motor, 30 * DEG);
        rc = plant_step(p, err, sizeof err);
    }
    print_message("%s\n", err);
    assert_int_equal(rc, -1);
    assert_non_null(strstr(err, "robot 'cart0' went unphysical at t = "));
    assert_non_null(strstr(err, "the chassis is tilted"));
    double t_fail = atof(strstr(err, "t = ") + 4);
    assert_true(fabs(t_fail - i * 0.001) < 1e-9);
    char again[512] = "";
    assert_int_equal(plant_step(p, again, sizeof again), -1);
    assert_string_equal(err, again);
    plant_destroy(p);
    world_free(&w);
}

/* NaN and infinity are refused at every entry. */
/*
 * Inputs set during a step drive it with their mean, each weighted by the
 * time it was held; a drive switched between full and no output every half
 * step runs at the steady speed of output 0.5.
 */
static void test_output_time_weighted(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 1.0);
    const world_robot_type *t = &w.types[0];
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    double t0 = plant_time(p);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_LEFT, 0.8), 0);
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_LEFT, 0.2, t0 + 0.25e-3), 0);
    /* A time before the step counts as its start. */
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_RIGHT, -0.4, t0 - 1.0), 0);
    step(p);
    plant_robot_state s = state_of(p, 0);
    assert_true(fabs(s.motor_output[WORLD_AXIS_LEFT] - (0.8 * 0.25 + 0.2 * 0.75)) < 1e-12);
    assert_true(fabs(s.motor_output[WORLD_AXIS_RIGHT] + 0.4) < 1e-12);
    /* The last input holds over the next step. */
    step(p);
    assert_true(fabs(state_of(p, 0).motor_output[WORLD_AXIS_LEFT] - 0.2) < 1e-12);
    for (int i = 0; i < 6000; i++) {
        double now = plant_time(p);
        for (int a = WORLD_AXIS_LEFT; a <= WORLD_AXIS_RIGHT; a++) {
            assert_int_equal(plant_set_output_at(p, 0, a, 1.0, now), 0);
            assert_int_equal(plant_set_output_at(p, 0, a, 0.0, now + 0.5e-3), 0);
        }
        step(p);
    }
    s = state_of(p, 0);
    double vss = steady_wheel_speed(&t->drive_motor, 0.5) * t->chassis.rear_left_wheel_radius;
    print_message("switched full/none: %.5f m/s, steady speed at 0.5 %.5f m/s\n", s.v, vss);
    assert_true(fabs(s.v - vss) < 0.03 * vss);
    assert_true(fabs(s.motor_output[WORLD_AXIS_LEFT] - 0.5) < 1e-12);
    plant_destroy(p);
    world_free(&w);
}

static void test_refuses_non_finite(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 1.0);
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_LEFT, 0.25), 0);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_LEFT, NAN), -1);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_LEFT, INFINITY), -1);
    assert_int_equal(plant_set_output(p, 0, WORLD_AXIS_STEER, 7.0), 0); /* clamped */
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_LEFT, 0.5, NAN), -1);
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_LEFT, NAN, 0), -1);
    /* The state shows the output held over the last step. */
    assert_true(state_of(p, 0).motor_output[WORLD_AXIS_LEFT] == 0.0);
    step(p);
    assert_true(state_of(p, 0).motor_output[WORLD_AXIS_LEFT] == 0.25);
    assert_true(state_of(p, 0).motor_output[WORLD_AXIS_STEER] == 1.0);
    assert_int_equal(plant_place(p, 0, NAN, 0, 0), -1);
    assert_int_equal(plant_place(p, 0, 0, 0, -INFINITY), -1);
    plant_destroy(p);

    char err[512] = "";
    def.dt = NAN;
    assert_null(plant_create(&w, &def, err, sizeof err));
    assert_non_null(strstr(err, "dt"));
    def = plant_default_def();
    plant_override ov = plant_override_none();
    ov.wheelbase = INFINITY;
    def.overrides = &ov;
    assert_null(plant_create(&w, &def, err, sizeof err));
    assert_non_null(strstr(err, "wheelbase"));
    ov = plant_override_none();
    ov.rear_left_wheel_radius = -0.1;
    assert_null(plant_create(&w, &def, err, sizeof err));
    assert_non_null(strstr(err, "rear_left_wheel_radius"));
    assert_non_null(strstr(err, "cart0"));
    world_free(&w);
}

/* Placing a cart by hand: at the pose, at rest, counts kept. */
static void test_place(void **state)
{
    (void)state;
    world_db w;
    world_flat(&w, 1, 1.0);
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&w, &def);
    drive(p, 0, 0.4);
    run(p, 1.0);
    drive(p, 0, 0.0);
    plant_robot_state before = state_of(p, 0);
    assert_int_equal(plant_place(p, 0, 3.0, -2.0, 90 * DEG), 0);
    plant_robot_state s = state_of(p, 0);
    assert_true(fabs(s.x - 3.0) < 1e-9 && fabs(s.y + 2.0) < 1e-9);
    assert_true(fabs(s.yaw - 90 * DEG) < 1e-9 && s.v == 0 && s.wheel_speed[0] == 0);
    assert_memory_equal(s.encoder, before.encoder, sizeof s.encoder);
    run(p, 0.5);
    s = state_of(p, 0);
    assert_true(hypot(s.x - 3.0, s.y + 2.0) < 2e-3);
    assert_int_equal(plant_robot_count(p), 1);
    plant_destroy(p);
    world_free(&w);
}

/* --- snapshots ----------------------------------------------------------- */

/* Steps after a save that each branch runs and records. */
#define BRANCH_STEPS 1000

/* The inputs of step i, set at its start: the drives apart, the steering to
   and fro (sticking where the sine turns). */
static void inputs_start(plant_world *p, long i, double drive_u)
{
    double t = plant_time(p);
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_LEFT, drive_u + 0.2 * sin(0.011 * i), t), 0);
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_RIGHT, drive_u, t), 0);
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_STEER, 0.25 * sin(0.007 * i), t), 0);
}

/* And the ones set 0.4 ms into it, as a servo sampling faster would. */
static void inputs_mid(plant_world *p, long i, double drive_u)
{
    double t = plant_time(p) + 0.4e-3;
    assert_int_equal(plant_set_output_at(p, 0, WORLD_AXIS_RIGHT, drive_u - 0.2 * cos(0.013 * i), t), 0);
}

/* Steps i0 .. i0 + BRANCH_STEPS - 1, the first one's inputs already set
   (before the save), recording the whole ground truth after each. */
static void branch(plant_world *p, long i0, double drive_u, plant_robot_state *rec)
{
    for (long k = 0; k < BRANCH_STEPS; k++) {
        if (k > 0) {
            inputs_start(p, i0 + k, drive_u);
            inputs_mid(p, i0 + k, drive_u);
        }
        step(p);
        plant_state(p, 0, &rec[k]);
    }
}

/*
 * Drives on for 1 s from a save, then again from the same snapshot restored
 * into the same plant and into a plant of another copy of the world: the
 * three branches are bit-identical at every step. The save falls between
 * the inputs of a step and the step, so what the inputs set during it add up
 * to is part of what is saved.
 */
static void snapshot_branches(world_db *w, world_db *copy, double drive_u, long before,
                              bool contact)
{
    plant_def def = plant_default_def();
    plant_world *p = plant_new(w, &def);
    for (long i = 0; i < before; i++) {
        inputs_start(p, i, drive_u);
        inputs_mid(p, i, drive_u);
        step(p);
    }
    inputs_start(p, before, drive_u);
    inputs_mid(p, before, drive_u);
    plant_robot_state at_save = state_of(p, 0);
    if (contact)
        assert_true(at_save.bumper[WORLD_ZONE_FRONT] && at_save.bumper_force[WORLD_ZONE_FRONT] > 50);
    double t_save = plant_time(p);
    plant_snapshot *snap = plant_save(p);
    assert_non_null(snap);

    plant_robot_state *rec[3];
    for (int b = 0; b < 3; b++) {
        rec[b] = calloc(BRANCH_STEPS, sizeof *rec[b]);
        assert_non_null(rec[b]);
    }
    branch(p, before, drive_u, rec[0]);
    char err[512] = "";
    assert_int_equal(plant_restore(p, snap, err, sizeof err), 0);
    assert_true(plant_time(p) == t_save);
    plant_robot_state s = state_of(p, 0);
    assert_memory_equal(&s, &at_save, sizeof s);
    branch(p, before, drive_u, rec[1]);

    plant_world *q = plant_new(copy, &def);
    assert_int_equal(plant_restore(q, snap, err, sizeof err), 0);
    branch(q, before, drive_u, rec[2]);
    for (long k = 0; k < BRANCH_STEPS; k++) {
        assert_memory_equal(&rec[0][k], &rec[1][k], sizeof rec[0][k]);
        assert_memory_equal(&rec[0][k], &rec[2][k], sizeof rec[0][k]);
        if (contact)
            assert_true(rec[0][k].bumper[WORLD_ZONE_FRONT]);
    }
    /* The branch did something: it steered, and turned on the floor or
       pushed harder and softer at the wall. */
    const plant_robot_state *last = &rec[0][BRANCH_STEPS - 1];
    print_message("from t = %.3f s: x %.4f -> %.4f m, yaw %.4f -> %.4f rad, steer %.4f -> "
                  "%.4f rad, front bumper %.1f N\n", t_save, at_save.x, last->x, at_save.yaw,
                  last->yaw, at_save.steer_left, last->steer_left,
                  last->bumper_force[WORLD_ZONE_FRONT]);
    assert_true(fabs(last->steer_left - at_save.steer_left) > 1 * DEG);
    if (contact) {
        /* Against the wall the push changes as the drives do. */
        double lo = INFINITY, hi = 0;
        for (long k = 0; k < BRANCH_STEPS; k++) {
            lo = fmin(lo, rec[0][k].bumper_force[WORLD_ZONE_FRONT]);
            hi = fmax(hi, rec[0][k].bumper_force[WORLD_ZONE_FRONT]);
        }
        print_message("front bumper force %.1f .. %.1f N\n", lo, hi);
        assert_true(lo > 50 && hi > lo + 20);
    } else {
        assert_true(fabs(last->yaw - at_save.yaw) > 1e-3);
    }
    plant_snapshot_free(snap);
    for (int b = 0; b < 3; b++)
        free(rec[b]);
    plant_destroy(q);
    plant_destroy(p);
}

/* On an open floor, 1 s after the start. */
static void test_snapshot_floor(void **state)
{
    (void)state;
    world_db w, copy;
    world_flat(&w, 1, 1.0);
    world_flat(&copy, 1, 1.0);
    snapshot_branches(&w, &copy, 0.5, 1000, false);
    world_free(&w);
    world_free(&copy);
}

/* Pushing into a wall: the chassis contact is there before the save and
   all through the branches. */
static void test_snapshot_wall(void **state)
{
    (void)state;
    world_db w, copy;
    world_file(&w, FIXTURE("plant_wall.yaml"));
    world_file(&copy, FIXTURE("plant_wall.yaml"));
    /* The wall is 0.3 m ahead: pushing from t = 1 s on. */
    snapshot_branches(&w, &copy, 0.7, 1500, true);
    world_free(&w);
    world_free(&copy);
}

/* A snapshot fits a plant of the same world, robots and step only; a refused
   restore changes nothing. A blow-up is state too. */
static void test_snapshot_refused(void **state)
{
    (void)state;
    world_db one, two, other, renamed;
    world_flat(&one, 1, 1.0);
    world_flat(&two, 2, 1.0);
    world_flat(&other, 1, 1.0);
    snprintf(other.name, sizeof other.name, "elsewhere");
    world_flat(&renamed, 1, 1.0);
    snprintf(renamed.robots[0].name, sizeof renamed.robots[0].name, "mover");
    plant_def def = plant_default_def();
    plant_world *p = plant_new(&one, &def);
    drive(p, 0, 0.5);
    run(p, 0.2);
    plant_snapshot *snap = plant_save(p);
    assert_non_null(snap);

    char err[512] = "";
    plant_world *q = plant_new(&two, &def);
    plant_robot_state before = state_of(q, 0);
    assert_int_equal(plant_restore(q, snap, err, sizeof err), -1);
    print_message("%s\n", err);
    assert_non_null(strstr(err, "robot count 1 and obstacle count 0, this plant's are 2 and 0"));
    plant_robot_state after = state_of(q, 0);
    assert_memory_equal(&before, &after, sizeof before);
    plant_destroy(q);
    q = plant_new(&other, &def);
    assert_int_equal(plant_restore(q, snap, err, sizeof err), -1);
    print_message("%s\n", err);
    assert_non_null(strstr(err, "taken in world 'plant-test', this plant is of world 'elsewhere'"));
    plant_destroy(q);
    q = plant_new(&renamed, &def);
    assert_int_equal(plant_restore(q, snap, err, sizeof err), -1);
    assert_non_null(strstr(err, "robot 0 is 'cart0', in this plant 'mover'"));
    plant_destroy(q);
    plant_def slow = def;
    slow.dt = 0.002;
    q = plant_new(&one, &slow);
    assert_int_equal(plant_restore(q, snap, err, sizeof err), -1);
    print_message("%s\n", err);
    assert_non_null(strstr(err, "steps of 0.001 s, this plant steps 0.002 s"));
    assert_true(plant_time(q) == 0.0);
    plant_destroy(q);
    plant_destroy(p);
    plant_snapshot_free(snap);
    plant_snapshot_free(NULL);

    /* Blown up after the save: the restored plant steps again; the snapshot
       of the blown-up one carries the failure into a fresh plant. */
    def.max_speed = 0.3;
    p = plant_new(&one, &def);
    drive(p, 0, 1.0);
    snap = plant_save(p);
    assert_non_null(snap);
    char first[512] = "";
    int rc = 0;
    for (int i = 0; i < 2000 && !(rc = plant_step(p, first, sizeof first)); i++)
        ;
    assert_int_equal(rc, -1);
    plant_snapshot *broken = plant_save(p);
    assert_non_null(broken);
    assert_int_equal(plant_restore(p, snap, err, sizeof err), 0);
    assert_true(plant_time(p) == 0.0);
    assert_int_equal(plant_step(p, err, sizeof err), 0);
    q = plant_new(&one, &def);
    assert_int_equal(plant_restore(q, broken, err, sizeof err), 0);
    char again[512] = "";
    assert_int_equal(plant_step(q, again, sizeof again), -1);
    assert_string_equal(first, again);
    plant_destroy(q);
    plant_destroy(p);
    plant_snapshot_free(snap);
    plant_snapshot_free(broken);
    world_free(&one);
    world_free(&two);
    world_free(&other);
    world_free(&renamed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_steady_speed),
        cmocka_unit_test(test_breakaway),
        cmocka_unit_test(test_brake),
        cmocka_unit_test(test_steering_linkage),
        cmocka_unit_test(test_steering_motor_speed),
        cmocka_unit_test(test_turning_radius),
        cmocka_unit_test(test_slip),
        cmocka_unit_test(test_steering_stops),
        cmocka_unit_test(test_wall_push),
        cmocka_unit_test(test_wall_push_concave),
        cmocka_unit_test(test_carts_collide),
        cmocka_unit_test(test_override_radius),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_blow_up_reported),
        cmocka_unit_test(test_heavy_cart_stands),
        cmocka_unit_test(test_overloaded_tyres_refused),
        cmocka_unit_test(test_tipping_over_reported),
        cmocka_unit_test(test_output_time_weighted),
        cmocka_unit_test(test_refuses_non_finite),
        cmocka_unit_test(test_place),
        cmocka_unit_test(test_snapshot_floor),
        cmocka_unit_test(test_snapshot_wall),
        cmocka_unit_test(test_snapshot_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
