/*
 * test_fault.c - faults on purpose (docs/faults.md) through the public API
 * and scenario files: each kind's effect where the layers above it see it,
 * with a number worked out by hand, the events and log column of a run,
 * the same bytes for the same seed, and the located refusals of bad faults.
 *
 * The room (tests/fixtures/api_world.yaml): a wall whose face is x = 6 m,
 * the cart at the origin heading +x with a transducer and an exact range
 * finder on its nose at x = 0.8 m (both read 5.2 m at the start, 10 Hz).
 */
#include <dirent.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "sim.h"

#define FIX MARIE_SOURCE_DIR "/tests/fixtures/"

static world_db load_world(void)
{
    world_db w;
    char err[1024];
    if (world_load(FIX "api_world.yaml", &w, err, sizeof err))
        fail_msg("%s", err);
    return w;
}

static sim_instance *make(const world_db *w)
{
    sim_instance *s = NULL;
    char err[1024];
    sim_def d = sim_default_def();
    if (sim_create(w, NULL, &d, &s, err, sizeof err))
        fail_msg("%s", err);
    return s;
}

static sim_fault_def fault(sim_fault_kind kind, const char *target, double at, double until)
{
    sim_fault_def f = sim_fault_default_def();
    f.kind = kind;
    f.robot = 0;
    snprintf(f.target, sizeof f.target, "%s", target);
    f.at = at;
    f.until = until;
    return f;
}

static int add(sim_instance *s, const sim_fault_def *f)
{
    char err[1024];
    int id = -1;
    if (sim_add_fault(s, f, &id, err, sizeof err))
        fail_msg("%s", err);
    return id;
}

/* The cart drives straight at v (m/s), accelerating at a, for length m. */
static void drive(sim_instance *s, double length, double v, double a)
{
    vcart_bicycle_segment seg = {.length = length, .velocity = v, .acceleration = a};
    char err[512];
    if (vcart_bicycle(sim_robot_vcart(s, 0), &seg, err, sizeof err))
        fail_msg("%s", err);
}

static void advance(sim_instance *s, double t)
{
    sim_status st = sim_advance_to(s, t);
    if (st)
        fail_msg("at %g s: %s", t, sim_error(s));
}

static sim_truth truth(const sim_instance *s)
{
    sim_truth tr;
    assert_int_equal(sim_robot_truth(s, 0, &tr), SIM_OK);
    return tr;
}

static double range_of(const sim_instance *s, const char *sensor)
{
    const sensors_reading *r = sim_sensor_reading(s, 0, sim_sensor_find(s, 0, sensor));
    assert_non_null(r);
    return r->range;
}

/* The first time (s) an event of kind is counted, stepping by dt up to t1; -1 if none. */
static double first_event(sim_instance *s, const char *kind, double t1, double dt)
{
    long before = sim_event_count(s, kind);
    for (double t = sim_time(s) + dt; t <= t1 + 1e-9; t += dt) {
        advance(s, t);
        if (sim_event_count(s, kind) > before)
            return sim_time(s);
    }
    return -1;
}

/* Encoder ticks per metre of wheel travel of the world's cart. */
static double ticks_per_m(const world_db *w)
{
    const world_robot_type *t = &w->types[w->robots[0].type];
    return t->drive_motor.encoder_ticks * t->drive_motor.gear_ratio /
           (2 * M_PI * t->chassis.rear_left_wheel_radius);
}

/* --- sensors ------------------------------------------------------------------ */

/* A dropped range finder returns nothing from 0.25 s to 0.55 s, and 5.2 m
   before and after; both ends are events. */
static void test_dropout(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_DROPOUT, "front_range", 0.25, 0.55);
    add(s, &f);
    advance(s, 0.2);
    assert_float_equal(range_of(s, "front_range"), 5.2, 1e-6);
    assert_int_equal(sim_event_count(s, "fault"), 0);
    advance(s, 0.3);
    assert_true(isnan(range_of(s, "front_range")));
    char names[64];
    assert_int_equal(sim_faults_active(s, 0, names, sizeof names), 1);
    assert_string_equal(names, "front_range.dropout");
    advance(s, 0.6);
    assert_float_equal(range_of(s, "front_range"), 5.2, 1e-6);
    assert_int_equal(sim_event_count(s, "fault"), 2);
    assert_int_equal(sim_faults_active(s, 0, names, sizeof names), 0);
    sim_destroy(s);
    world_free(&w);
}

/* A stuck range finder repeats 5.2 m while the cart stands 1 m further
   back (6.2 m), and reads 6.2 m once the fault is over. */
static void test_stuck(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_STUCK, "front_range", 0.25, 0.85);
    add(s, &f);
    advance(s, 0.26);
    char err[512];
    assert_int_equal(sim_robot_place(s, 0, -1, 0, 0, err, sizeof err), SIM_OK);
    advance(s, 0.5);
    const sensors_reading *r = sim_sensor_reading(s, 0, sim_sensor_find(s, 0, "front_range"));
    assert_float_equal(r->t, 0.5, 1e-9);
    assert_float_equal(r->range, 5.2, 1e-6);
    advance(s, 0.9);
    assert_float_equal(range_of(s, "front_range"), 6.2, 1e-3);
    sim_destroy(s);
    world_free(&w);
}

/* Bias: 5.2 m x 1.1 + 0.05 m = 5.77 m. */
static void test_bias(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_BIAS, "front_range", 0, INFINITY);
    f.offset = 0.05;
    f.scale = 1.1;
    add(s, &f);
    advance(s, 0.3);
    assert_float_equal(range_of(s, "front_range"), 5.77, 1e-6);
    sim_destroy(s);
    world_free(&w);
}

/* Extra noise of 0.02 m on an exact sensor: over 400 readings the mean is
   5.2 m within 3 sigma / sqrt(400) and the deviation 0.02 m within 15 %. */
typedef struct moments {
    int sensor;
    int n;
    double sum, sum2;
} moments;

static void collect(void *ctx, sim_instance *s, const sensors_reading *r)
{
    (void)s;
    moments *m = ctx;
    if (r->robot != 0 || r->sensor != m->sensor)
        return;
    m->n++;
    m->sum += r->range;
    m->sum2 += r->range * r->range;
}

static void test_noise(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_NOISE, "front_range", 0, INFINITY);
    f.sigma = 0.02;
    add(s, &f);
    moments m = {.sensor = sim_sensor_find(s, 0, "front_range")};
    assert_true(sim_add_sensor_callback(s, collect, &m) >= 0);
    advance(s, 39.95);
    assert_int_equal(m.n, 400);
    double mean = m.sum / m.n, sd = sqrt(m.sum2 / m.n - mean * mean);
    print_message("noise: mean %.5f m, deviation %.5f m of 400 readings\n", mean, sd);
    assert_float_equal(mean, 5.2, 3 * 0.02 / 20);
    assert_float_equal(sd, 0.02, 0.003);
    sim_destroy(s);
    world_free(&w);
}

/* Phantom echoes at 4 Hz on a 10 Hz sonar: a ping has one with probability
   p = 1 - exp(-0.4), uniform over min_range..max_range, and it shows when it
   comes before the wall: q = (5.2 - min) / (max - min). Over 500 pings the
   short readings number 500 p q within 4 standard deviations. */
typedef struct shorts {
    int sensor, n, short_n;
    double wall;
} shorts;

/* A short reading is the phantom's, and the phantom is an echo of the
   train: at that range, off no surface, above the ping's threshold. */
static void count_short(void *ctx, sim_instance *s, const sensors_reading *r)
{
    (void)s;
    shorts *c = ctx;
    if (r->robot != 0 || r->sensor != c->sensor)
        return;
    c->n++;
    if (!(r->range < c->wall - 0.05))
        return;
    c->short_n++;
    int found = 0;
    for (int i = 0; i < r->nechoes; i++)
        found += r->echoes[i].range == r->range && r->echoes[i].npath == 0 &&
                 r->echoes[i].amplitude > r->threshold && r->echoes[i].transmitter == c->sensor;
    assert_int_equal(found, 1);
}

static void test_phantom(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    shorts c = {.sensor = sim_sensor_find(s, 0, "sonar")};
    advance(s, 0.05);
    c.wall = range_of(s, "sonar");
    assert_float_equal(c.wall, 5.2, 0.05);
    sim_fault_def f = fault(SIM_FAULT_PHANTOM, "sonar", 0.06, INFINITY);
    f.rate = 4;
    add(s, &f);
    assert_true(sim_add_sensor_callback(s, count_short, &c) >= 0);
    advance(s, 50.05);
    const world_sonar_def *so = &w.types[w.robots[0].type].sensors[c.sensor].u.sonar;
    double p = -expm1(-0.4), q = (c.wall - so->min_range) / (so->max_range - so->min_range);
    double mean = c.n * p * q, sd = sqrt(c.n * p * q * (1 - p * q));
    print_message("phantom: %d short of %d pings, expected %.1f +- %.1f\n", c.short_n, c.n, mean,
                  sd);
    assert_int_equal(c.n, 500);
    assert_true(fabs(c.short_n - mean) < 4 * sd);
    sim_destroy(s);
    world_free(&w);
}

/* A laser of 61 beams over 60 degrees (one a degree) blinded from -10.5 to
   10.5 degrees: the 21 beams within return nothing, the 40 others see the
   wall 5.2 m ahead at 5.2 / cos(angle). */
static void test_blind(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    world_sensor_def d = {.kind = WORLD_SENSOR_LASER, .x = 0.8, .z = 0.25, .rate = 10};
    snprintf(d.name, sizeof d.name, "scanner");
    d.u.laser =
        (world_laser_def){.fov = 60 * WORLD_DEG, .beams = 61, .min_range = 0.05, .max_range = 20};
    int k;
    char err[512];
    assert_int_equal(sim_sensor_mount(s, 0, &d, &k, err, sizeof err), SIM_OK);
    sim_fault_def f = fault(SIM_FAULT_BLIND, "scanner", 0, INFINITY);
    f.from = -10.5 * WORLD_DEG;
    f.to = 10.5 * WORLD_DEG;
    add(s, &f);
    advance(s, 0.35);
    const sensors_reading *r = sim_sensor_reading(s, 0, k);
    assert_true(r->t > 0);
    int blind = 0, seen = 0;
    for (int i = 0; i < r->nbeams; i++) {
        bool within = fabs(r->angles[i]) < 10.5 * WORLD_DEG;
        if (within) {
            blind += isnan(r->ranges[i]);
        } else {
            assert_float_equal(r->ranges[i], 5.2 / cos(r->angles[i]), 0.01);
            seen++;
        }
    }
    assert_int_equal(blind, 21);
    assert_int_equal(seen, 40);
    sim_destroy(s);
    world_free(&w);
}

/* --- encoders ---------------------------------------------------------------- */

/*
 * Both drive encoders lose 5 % of their counts: the cart believes it drove
 * the 2 m it was told when its wheels have turned 2 / 0.95 m, a
 * dead-reckoning error of 2 x 0.05 / 0.95 = 0.105 m.
 */
static void test_lost_counts(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_LOST_COUNTS, "drive_left", 0, INFINITY);
    f.rate = 0.05;
    add(s, &f);
    snprintf(f.target, sizeof f.target, "drive_right");
    f.name[0] = '\0';
    add(s, &f);
    drive(s, 2, 0.5, 0.5);
    advance(s, 7);
    vcart_pose est;
    vcart_estimate(sim_robot_vcart(s, 0), &est);
    sim_truth tr = truth(s);
    print_message("lost counts: estimate %.4f m, truth %.4f m\n", est.x, tr.state.x);
    assert_float_equal(est.x, 2.0, 0.01);
    assert_float_equal(tr.state.x - est.x, 2 * 0.05 / 0.95, 0.01);
    sim_destroy(s);
    world_free(&w);
}

/*
 * The following error the cart sees once an encoder stops counting (frozen)
 * or counts backwards (sign flip) at 1 s, at 0.5 m/s: the board's own limit
 * (ticks) or the cart's (0.10 m), whichever is nearer, reached at the rate
 * the error grows, v or 2 v; within a control cycle and a sample.
 */
static void encoder_trips(sim_fault_kind kind, double growth)
{
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(kind, "drive_left", 1.0, INFINITY);
    add(s, &f);
    drive(s, 5, 0.5, 0.5);
    advance(s, 1.0);
    vcart_def vd;
    sim_vcart_def_from_type(&vd, &w.types[w.robots[0].type]);
    double limit = fmin(vd.following_error, vd.board_error_limit / ticks_per_m(&w));
    double want = 1.0 + limit / growth;
    double t = first_event(s, "following_error", 2.0, 0.001);
    print_message("%s: following error at %.3f s, expected %.3f s\n", sim_fault_kind_name(kind), t,
                  want);
    assert_true(t > 1.0);
    assert_float_equal(t, want, 0.02);
    sim_destroy(s);
    world_free(&w);
}

static void test_frozen(void **state)
{
    (void)state;
    encoder_trips(SIM_FAULT_FROZEN, 0.5);
}

static void test_sign_flip(void **state)
{
    (void)state;
    encoder_trips(SIM_FAULT_SIGN_FLIP, 1.0);
}

/* --- motors and amplifiers ------------------------------------------------------ */

/* The board detached, the left drive asked for far more speed than it can
   give (the chip's output saturates at 1). */
static sim_instance *flat_out(const world_db *w, unsigned axes)
{
    sim_instance *s = make(w);
    advance(s, 0.01);
    assert_int_equal(sim_robot_detach_vcart(s, 0), SIM_OK);
    pmc_board *b = sim_robot_pmc(s, 0);
    for (int a = 0; a < 2; a++) {
        if (!(axes >> a & 1u))
            continue;
        assert_int_equal(pmc_set_position_error_limit(b, a, 32767, false), PMC_OK);
        pmc_trajectory tj = {.mode = PMC_MODE_VELOCITY, .velocity = 1e6, .acceleration = 1e6};
        assert_int_equal(pmc_load_trajectory(b, a, &tj), PMC_OK);
    }
    assert_int_equal(pmc_start(b, axes), PMC_OK);
    return s;
}

/* The motor's stall torque at the output, N m: Kt G eff V / R. */
static double stall_torque(const world_db *w)
{
    const world_motor_def *m = &w->types[w->robots[0].type].drive_motor;
    return m->torque_constant * m->gear_ratio * m->gear_efficiency * m->supply_voltage /
           m->resistance;
}

/* A jam of 1.5 times the motor's stall torque holds the left wheel still
   against the motor at full output; one of half of it does not. */
static void test_stall(void **state)
{
    (void)state;
    world_db w = load_world();
    for (int k = 0; k < 2; k++) {
        sim_instance *s = flat_out(&w, 1);
        sim_fault_def f = fault(SIM_FAULT_STALL, "drive_left", 0, INFINITY);
        f.torque = (k ? 0.5 : 1.5) * stall_torque(&w);
        add(s, &f);
        double most = 0;
        for (double t = 0.05; t < 1.0; t += 0.05) {
            advance(s, t);
            sim_truth tr = truth(s);
            assert_float_equal(tr.state.motor_output[0], 1.0, 1e-9);
            most = fmax(most, fabs(tr.state.wheel_speed[PLANT_WHEEL_RL]));
        }
        print_message("stall of %.1f N m (stall torque %.1f N m): wheel at most %.3f rad/s\n",
                      f.torque, stall_torque(&w), most);
        if (k)
            assert_true(most > 0.1);
        else
            assert_float_equal(most, 0.0, 0.0);
        sim_destroy(s);
    }
    world_free(&w);
}

/*
 * Both drives flat out through amplifiers saturated at 0.3: each settles at
 * the speed the motor's equations give at 0.3 of the supply for the current
 * it carries, w = (0.3 V - R i) / (Ke G), below its free-running speed
 * (k 0.3 V / R - T_kinetic) / (k Ke G / R + b), k = Kt G eff; at 1 it would
 * run far faster.
 */
static void test_saturation(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = flat_out(&w, 3);
    for (int a = 0; a < 2; a++) {
        sim_fault_def f =
            fault(SIM_FAULT_SATURATION, a ? "drive_right" : "drive_left", 0, INFINITY);
        f.u_max = 0.3;
        add(s, &f);
    }
    advance(s, 6);
    sim_truth a = truth(s);
    advance(s, 6.5);
    sim_truth z = truth(s);
    const world_motor_def *m = &w.types[w.robots[0].type].drive_motor;
    double k = m->torque_constant * m->gear_ratio * m->gear_efficiency;
    double free_run = (k * 0.3 * m->supply_voltage / m->resistance - m->kinetic_friction) /
                      (k * m->emf_constant * m->gear_ratio / m->resistance + m->viscous_friction);
    for (int i = 0; i < 2; i++) {
        double wheel = z.state.wheel_speed[i], cur = z.state.motor_current[i];
        double want =
            (0.3 * m->supply_voltage - m->resistance * cur) / (m->emf_constant * m->gear_ratio);
        print_message("saturation: wheel %d at %.4f rad/s (%.4f at 6 s), %.3f A: expected "
                      "%.4f rad/s, free running %.4f rad/s\n",
                      i, wheel, a.state.wheel_speed[i], cur, want, free_run);
        assert_float_equal(z.state.motor_output[i], 0.3, 1e-12);
        assert_float_equal(wheel, a.state.wheel_speed[i], 1e-3 * wheel);
        assert_float_equal(wheel, want, 1e-3 * want);
        assert_true(wheel < free_run && wheel > 0.8 * free_run);
    }
    sim_destroy(s);
    world_free(&w);
}

/* A dead amplifier gives the motor nothing from 1 s on, whatever the chip
   asks: the wheel, dragged along by the other, turns the motor, whose
   shorted winding carries the current of its back-EMF alone,
   i = -Ke G w / R. */
static void test_dead(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_DEAD, "drive_left", 1.0, INFINITY);
    add(s, &f);
    drive(s, 5, 0.5, 0.5);
    advance(s, 0.99);
    assert_true(fabs(truth(s).state.motor_output[0]) > 0.01);
    for (double t = 1.002; t < 1.05; t += 0.005) {
        advance(s, t);
        assert_float_equal(truth(s).state.motor_output[0], 0.0, 0.0);
    }
    advance(s, 1.5);
    sim_truth tr = truth(s);
    const world_motor_def *m = &w.types[w.robots[0].type].drive_motor;
    double wheel = tr.state.wheel_speed[PLANT_WHEEL_RL];
    double want = -m->emf_constant * m->gear_ratio * wheel / m->resistance;
    print_message("dead: wheel %.3f rad/s, current %.4f A, expected %.4f A\n", wheel,
                  tr.state.motor_current[0], want);
    assert_true(wheel > 1);
    assert_float_equal(tr.state.motor_output[0], 0.0, 0.0);
    assert_float_equal(tr.state.motor_current[0], want, 0.01 * fabs(want));
    sim_destroy(s);
    world_free(&w);
}

/* The steering stuck straight ahead: a curve asked for leaves the knuckles
   at 0 and the steering's following error (0.10 rad) stops the cart. */
static void test_steering_stuck(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    advance(s, 0.2);
    double before = truth(s).state.steer_left;
    sim_fault_def f = fault(SIM_FAULT_STEERING_STUCK, "steering", 0.2, INFINITY);
    add(s, &f);
    vcart_bicycle_segment seg = {
        .length = 3, .velocity = 0.3, .acceleration = 0.5, .curvature = 0.8};
    char err[512];
    assert_int_equal(vcart_bicycle(sim_robot_vcart(s, 0), &seg, err, sizeof err), VCART_OK);
    double t = first_event(s, "following_error", 3.0, 0.01);
    assert_true(t > 0.2);
    assert_float_equal(truth(s).state.steer_left, before, 1e-6);
    sim_destroy(s);
    world_free(&w);
}

/* --- bumpers ------------------------------------------------------------------- */

/* The front bumper stuck pressed from 1 s to 3 s: the cart stops at once,
   and its reset is refused until the fault is over. */
static void test_bumper_pressed(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_BUMPER_PRESSED, "front", 1.0, 3.0);
    add(s, &f);
    drive(s, 5, 0.3, 0.5);
    double t = first_event(s, "bumper", 2.0, 0.001);
    assert_float_equal(t, 1.0, 1e-9);
    vcart *vc = sim_robot_vcart(s, 0);
    assert_int_equal(vcart_exceptions(vc), VCART_EXC_FRONT);
    advance(s, 2.0);
    assert_float_equal(truth(s).state.v, 0.0, 0.01);
    assert_false(truth(s).state.bumper[0]);
    char err[512];
    assert_int_equal(vcart_reset(vc, VCART_EXC_FRONT, err, sizeof err), VCART_E_STILL);
    advance(s, 3.05);
    assert_int_equal(vcart_reset(vc, VCART_EXC_FRONT, err, sizeof err), VCART_OK);
    assert_int_equal(vcart_exceptions(vc), 0);
    sim_destroy(s);
    world_free(&w);
}

/* The front bumper stuck released: the cart drives into the wall 5.2 m on
   and presses against it without a bumper event. */
static void test_bumper_released(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_BUMPER_RELEASED, "front", 0, INFINITY);
    add(s, &f);
    drive(s, 6, 0.5, 0.5);
    bool touched = false;
    for (double t = 0.1; t < 16 && !touched; t += 0.05) {
        advance(s, t);
        touched = truth(s).state.bumper[0];
    }
    assert_true(touched);
    assert_true(truth(s).state.x > 5.1 - 0.8 - 0.05);
    assert_int_equal(sim_event_count(s, "bumper"), 0);
    sim_destroy(s);
    world_free(&w);
}

/* --- the board ------------------------------------------------------------------ */

/* A power-loss reset at 1.5 s, the cart at 0.5 m/s: the chips forget their
   filters and positions, and the cart's next cycle raises its following
   error (the counts jump back by its 0.5 m of travel). */
static void test_reset(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_RESET, "pmc", 1.5, INFINITY);
    add(s, &f);
    drive(s, 5, 0.5, 0.5);
    advance(s, 1.49);
    pmc_filter flt;
    assert_int_equal(pmc_get_filter(sim_robot_pmc(s, 0), 0, &flt), PMC_OK);
    assert_true(flt.kp > 0);
    double t = first_event(s, "following_error", 2.0, 0.001);
    print_message("reset: following error at %.3f s\n", t);
    assert_true(t >= 1.5 && t <= 1.5 + 0.0105);
    assert_int_equal(pmc_get_filter(sim_robot_pmc(s, 0), 0, &flt), PMC_OK);
    assert_int_equal(flt.kp, 0);
    assert_int_equal(sim_event_count(s, "fault"), 2);
    sim_destroy(s);
    world_free(&w);
}

/* The board refusing its commands from 1 s: the cart's next cycle fails,
   and with it the instance, naming the refusal. */
static void test_refuse(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_REFUSE, "drive_right", 1.0, INFINITY);
    add(s, &f);
    drive(s, 5, 0.5, 0.5);
    assert_int_equal(sim_advance_to(s, 2.0), SIM_E_RUNTIME);
    print_message("refuse: %s at %.4f s\n", sim_error(s), sim_time(s));
    assert_non_null(strstr(sim_error(s), "refused"));
    assert_non_null(strstr(sim_error(s), "right drive"));
    assert_float_equal(sim_time(s), 1.0, 0.0101);
    uint8_t st;
    assert_int_equal(pmc_read_status(sim_robot_pmc(s, 0), 1, &st), PMC_OK);
    assert_true(st & PMC_ST_COMMAND_ERROR);
    sim_destroy(s);
    world_free(&w);
}

/* --- timing -------------------------------------------------------------------- */

/* How far (s of travel at v) the board's set-point of the left drive in b
   lags that in a, at time t. */
static double lag(sim_instance *a, sim_instance *b, double t, double v, double tpm)
{
    advance(a, t);
    advance(b, t);
    int32_t pa, pb;
    assert_int_equal(pmc_read_desired_position(sim_robot_pmc(a, 0), 0, &pa), PMC_OK);
    assert_int_equal(pmc_read_desired_position(sim_robot_pmc(b, 0), 0, &pb), PMC_OK);
    return (double)((int64_t)pa - pb) / (v * tpm);
}

/* Control cycles 4 ms late: the set-point cruising at 0.5 m/s lags the
   punctual cart's by 4 ms of travel (2 mm). */
static void test_late(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *a = make(&w), *b = make(&w);
    sim_fault_def f = fault(SIM_FAULT_LATE, "vcart", 0.5, INFINITY);
    f.delay = 0.004;
    add(b, &f);
    drive(a, 4, 0.5, 0.5);
    drive(b, 4, 0.5, 0.5);
    double tpm = fabs(ticks_per_m(&w));
    for (double t = 2.0; t < 4.0; t += 0.137) {
        double d = lag(a, b, t, 0.5, tpm);
        assert_float_equal(fabs(d), 0.004, 0.0006);
    }
    sim_destroy(a);
    sim_destroy(b);
    world_free(&w);
}

/* Cycles late by U(0, 6 ms): the set-point lags by 3 ms of travel on
   average, and never by more than two draws (a late cycle followed by a
   punctual one leaves it short until the next). */
static void test_jitter(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *a = make(&w), *b = make(&w);
    sim_fault_def f = fault(SIM_FAULT_JITTER, "vcart", 0.5, INFINITY);
    f.jitter = 0.006;
    add(b, &f);
    drive(a, 4, 0.5, 0.5);
    drive(b, 4, 0.5, 0.5);
    double tpm = fabs(ticks_per_m(&w));
    double sum = 0;
    int n = 0;
    for (double t = 2.0; t < 6.5; t += 0.0371, n++) {
        double d = fabs(lag(a, b, t, 0.5, tpm));
        assert_true(d < 0.012);
        sum += d;
    }
    print_message("jitter: mean lag %.5f s over %d samples\n", sum / n, n);
    assert_float_equal(sum / n, 0.003, 0.0008);
    sim_destroy(a);
    sim_destroy(b);
    world_free(&w);
}

/*
 * Every cycle skipped from 1.5 s: the board runs on to the goal the last
 * cycle (1.49 s) gave it, a period's travel v T and one braking distance
 * v^2 / 2A on, and stops there by itself. The board's ramps A are at least
 * twice the cart's max_acceleration, so that the cart, cruising at 0.5 m/s,
 * comes to rest between 5 mm and 5 mm + v^2 / (4 max_acceleration) after
 * its last cycle (and the few millimetres it lagged its set-point).
 */
static void test_skip(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    sim_fault_def f = fault(SIM_FAULT_SKIP, "vcart", 1.5, INFINITY);
    add(s, &f);
    drive(s, 5, 0.5, 0.5);
    advance(s, 1.49);
    double x0 = truth(s).state.x;
    advance(s, 2.5);
    sim_truth tr = truth(s);
    vcart_def vd;
    sim_vcart_def_from_type(&vd, &w.types[w.robots[0].type]);
    double lo = 0.5 * 0.01, hi = lo + 0.25 / (4 * vd.max_acceleration) + 0.01;
    print_message("skip: %.4f m on after the last cycle (%.4f..%.4f m)\n", tr.state.x - x0, lo, hi);
    assert_float_equal(tr.state.v, 0.0, 0.005);
    assert_true(tr.state.x - x0 > lo && tr.state.x - x0 < hi);
    /* A run without the fault is 0.5 m on by then. */
    sim_instance *p = make(&w);
    drive(p, 5, 0.5, 0.5);
    advance(p, 2.5);
    assert_float_equal(truth(p).state.x - x0, 0.5, 0.01);
    sim_destroy(p);
    sim_destroy(s);
    world_free(&w);
}

/* --- scenarios ------------------------------------------------------------------- */

static char tmp_dir[4096];

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("cannot open %s", path);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

/* A scenario of the room with the given faults (YAML lines, or ""). */
static void scenario_file(const char *path, const char *faults)
{
    char text[4096];
    snprintf(text, sizeof text,
             "world: %sapi_world.yaml\n"
             "duration: 3\n"
             "seed: 7\n"
             "robots:\n"
             "  cart:\n"
             "    script:\n"
             "      - {at: 0, bicycle: {length: 3, velocity: 0.5, acceleration: 0.5}}\n"
             "%s",
             FIX, faults);
    write_text(path, text);
}

static int load_bound(const char *path, sim_scenario *sc, world_db *w, char *err, size_t len)
{
    if (sim_scenario_load(path, sc, err, len))
        return -1;
    if (sim_scenario_load_world(sc, w, err, len)) {
        sim_scenario_free(sc);
        return -1;
    }
    if (sim_scenario_bind(sc, w, err, len)) {
        sim_scenario_free(sc);
        world_free(w);
        return -1;
    }
    return 0;
}

static void run_into(const char *scenario, const char *out)
{
    sim_scenario sc;
    world_db w;
    char err[2048];
    if (load_bound(scenario, &sc, &w, err, sizeof err))
        fail_msg("%s", err);
    sim_run_def d = sim_run_default_def();
    d.out_dir = out;
    sim_run_result res;
    if (sim_run(&sc, &w, &d, &res, err, sizeof err))
        fail_msg("%s", err);
    sim_scenario_free(&sc);
    world_free(&w);
}

static const char run_faults[] =
    "faults:\n"
    "  - {robot: cart, target: front_range, kind: noise, sigma: 0.01, at: 1, until: 2}\n"
    "  - {name: slip, robot: cart, target: drive_left, kind: lost_counts, rate: 0.02, at: 1.5}\n"
    "  - {robot: cart, target: vcart, kind: jitter, jitter: 0.004, at: 0.5, until: 2.5}\n"
    "  - {robot: cart, target: sonar, kind: dropout, probability: 0.5, at: 0.5, until: 2}\n";

/* The line of log.csv at time t. */
static const char *row_at(const char *log, const char *t)
{
    char key[64];
    snprintf(key, sizeof key, "\n%s,cart,", t);
    const char *p = strstr(log, key);
    assert_non_null(p);
    return p + 1;
}

static const char *last_field(const char *row, char *out, size_t len)
{
    const char *end = strchr(row, '\n'), *comma = end;
    while (comma > row && comma[-1] != ',')
        comma--;
    snprintf(out, len, "%.*s", (int)(end - comma), comma);
    return out;
}

/* The same scenario and seed with faults: the same bytes. Events mark each
   start and end; the log's last column names the faults active. */
static void test_scenario_run(void **state)
{
    (void)state;
    char path[4200], out1[4200], out2[4200], out0[4200], plain[4200];
    snprintf(path, sizeof path, "%s/faults.yaml", tmp_dir);
    snprintf(plain, sizeof plain, "%s/plain.yaml", tmp_dir);
    snprintf(out1, sizeof out1, "%s/run1", tmp_dir);
    snprintf(out2, sizeof out2, "%s/run2", tmp_dir);
    snprintf(out0, sizeof out0, "%s/run0", tmp_dir);
    scenario_file(path, run_faults);
    scenario_file(plain, "");
    run_into(path, out1);
    run_into(path, out2);
    run_into(plain, out0);
    static const char *const files[] = {"log.csv", "events.csv", "sensors.jsonl", "path.png"};
    for (int i = 0; i < 4; i++) {
        char a[4400], b[4400];
        snprintf(a, sizeof a, "%s/%s", out1, files[i]);
        snprintf(b, sizeof b, "%s/%s", out2, files[i]);
        char *x = slurp(a), *y = slurp(b);
        struct stat sa, sb;
        assert_int_equal(stat(a, &sa), 0);
        assert_int_equal(stat(b, &sb), 0);
        assert_int_equal(sa.st_size, sb.st_size);
        assert_memory_equal(x, y, (size_t)sa.st_size);
        free(x);
        free(y);
    }
    char p[4400];
    snprintf(p, sizeof p, "%s/events.csv", out1);
    char *ev = slurp(p);
    assert_non_null(strstr(ev, "1.000000,cart,fault,start front_range.noise: noise on "
                               "front_range sigma=0.01 until=2\n"));
    assert_non_null(strstr(ev, "2.000000,cart,fault,end front_range.noise: noise on "
                               "front_range\n"));
    assert_non_null(strstr(ev, "1.500000,cart,fault,start slip: lost_counts on drive_left "
                               "rate=0.02 for ever\n"));
    free(ev);
    snprintf(p, sizeof p, "%s/log.csv", out1);
    char *log = slurp(p);
    assert_non_null(strstr(log, ",exceptions,faults\n"));
    char f[256];
    assert_string_equal(last_field(row_at(log, "0.400000"), f, sizeof f), "");
    assert_string_equal(last_field(row_at(log, "1.600000"), f, sizeof f),
                        "front_range.noise+slip+vcart.jitter+sonar.dropout");
    assert_string_equal(last_field(row_at(log, "2.800000"), f, sizeof f), "slip");
    /* Before the first fault starts (0.5 s) the run is the run without faults. */
    snprintf(p, sizeof p, "%s/log.csv", out0);
    char *log0 = slurp(p);
    const char *cut = row_at(log, "0.500000"), *cut0 = row_at(log0, "0.500000");
    assert_int_equal(cut - log, cut0 - log0);
    assert_memory_equal(log, log0, (size_t)(cut - log));
    free(log);
    free(log0);
}

/* log.csv without its last column (the faults active). */
static char *strip_last_column(char *text)
{
    char *out = text, *w = text;
    for (char *line = text; *line;) {
        char *end = strchr(line, '\n'), *comma = end;
        while (comma > line && comma[-1] != ',')
            comma--;
        size_t keep = (size_t)(comma - line);
        memmove(w, line, keep);
        w += keep;
        *w++ = '\n';
        line = end + 1;
    }
    *w = '\0';
    return out;
}

static char *out_file(const char *dir, const char *name)
{
    char p[4400];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return slurp(p);
}

/*
 * A fault nobody reads (a bias on the range finder the script ignores)
 * changes the log in its last column only, and the plot by its marks; one
 * that never starts (after the run's end) changes nothing at all.
 */
static void test_plot_marks(void **state)
{
    (void)state;
    char plain[4200], seen[4200], never[4200], o0[4200], o1[4200], o2[4200];
    snprintf(plain, sizeof plain, "%s/m_plain.yaml", tmp_dir);
    snprintf(seen, sizeof seen, "%s/m_seen.yaml", tmp_dir);
    snprintf(never, sizeof never, "%s/m_never.yaml", tmp_dir);
    scenario_file(plain, "");
    scenario_file(seen, "faults:\n  - {robot: cart, target: front_range, kind: bias, offset: 0.1, "
                        "at: 1, until: 2}\n");
    scenario_file(never, "faults:\n  - {robot: cart, target: drive_left, kind: dead, at: 100}\n");
    snprintf(o0, sizeof o0, "%s/m0", tmp_dir);
    snprintf(o1, sizeof o1, "%s/m1", tmp_dir);
    snprintf(o2, sizeof o2, "%s/m2", tmp_dir);
    run_into(plain, o0);
    run_into(seen, o1);
    run_into(never, o2);
    char *l0 = out_file(o0, "log.csv"), *l1 = out_file(o1, "log.csv"),
         *l2 = out_file(o2, "log.csv");
    assert_string_equal(l0, l2);
    assert_string_not_equal(l0, l1);
    assert_string_equal(strip_last_column(l0), strip_last_column(l1));
    free(l0), free(l1), free(l2);
    struct stat s0, s1, s2;
    char p[4400];
    snprintf(p, sizeof p, "%s/path.png", o0);
    assert_int_equal(stat(p, &s0), 0);
    snprintf(p, sizeof p, "%s/path.png", o1);
    assert_int_equal(stat(p, &s1), 0);
    snprintf(p, sizeof p, "%s/path.png", o2);
    assert_int_equal(stat(p, &s2), 0);
    char *p0 = out_file(o0, "path.png"), *p1 = out_file(o1, "path.png"),
         *p2 = out_file(o2, "path.png");
    assert_int_equal(s0.st_size, s2.st_size);
    assert_memory_equal(p0, p2, (size_t)s0.st_size);
    assert_true(s0.st_size != s1.st_size || memcmp(p0, p1, (size_t)s0.st_size));
    free(p0), free(p1), free(p2);
}

/* What a scenario's bad fault is told, at its line and column. */
static void expect_bad(const char *faults, int line, int col, const char *words)
{
    char path[4200], err[2048];
    snprintf(path, sizeof path, "%s/bad.yaml", tmp_dir);
    scenario_file(path, faults);
    sim_scenario sc;
    world_db w;
    int rc = load_bound(path, &sc, &w, err, sizeof err);
    print_message("%s\n", err);
    if (rc == 0) {
        sim_scenario_free(&sc);
        world_free(&w);
        fail_msg("accepted: %s", faults);
    }
    char where[4400];
    snprintf(where, sizeof where, "%s:%d:%d:", path, line, col);
    assert_non_null(strstr(err, where));
    assert_non_null(strstr(err, words));
}

static void test_scenario_errors(void **state)
{
    (void)state;
    expect_bad("faults:\n  - {robot: cart, target: sonar, kind: melt}\n", 9, 40,
               "unknown fault kind 'melt'");
    expect_bad("faults:\n  - {robot: cart, target: radar, kind: dropout}\n", 9, 5,
               "no sensor 'radar'");
    expect_bad("faults:\n  - {robot: ghost, target: sonar, kind: dropout}\n", 9, 5,
               "robot 'ghost' is not in the world");
    expect_bad("faults:\n  - {robot: cart, target: drive_left, kind: lost_counts, rate: -0.1}\n", 9,
               5, "'rate' is -0.1");
    expect_bad("faults:\n  - {robot: cart, target: sonar, kind: phantom, rate: -2}\n", 9, 5,
               "'rate' is -2 Hz");
    expect_bad("faults:\n  - {robot: cart, target: front, kind: blind, from: -5, to: 5}\n", 9, 5,
               "acts on a laser");
    expect_bad("faults:\n  - {robot: cart, target: wheel, kind: stall, torque: 3}\n", 9, 5,
               "acts on an axis");
    expect_bad("faults:\n  - {robot: cart, target: vcart, kind: late, delay: 0.02}\n", 9, 5,
               "'delay' is 0.02 s");
    expect_bad("faults:\n  - {robot: cart, target: sonar, kind: dropout, at: 2, until: 1}\n", 9, 5,
               "'until' (1 s) must come after 'at' (2 s)");
    expect_bad("faults:\n  - {robot: cart, target: front, kind: bumper_pressed, at: 1, until: 3}\n"
               "  - {robot: cart, target: front, kind: bumper_released, at: 2}\n",
               10, 5, "contradicts fault 'front.bumper_pressed'");
    expect_bad("faults:\n  - {robot: cart, target: sonar, kind: dropout, at: 1, until: 3}\n"
               "  - {robot: cart, target: sonar, kind: dropout, at: 5}\n",
               10, 5, "a second fault named 'sonar.dropout'");
    expect_bad("faults:\n  - {robot: cart, target: sonar, kind: noise}\n", 9, 5,
               "missing 'sigma' (m)");
}

/* The API refuses what the scenario refuses, and contradictions with the
   faults already there. */
static void test_api_errors(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    char err[1024];
    sim_fault_def f = fault(SIM_FAULT_LOST_COUNTS, "drive_left", 0, INFINITY);
    f.rate = -1;
    assert_int_equal(sim_add_fault(s, &f, NULL, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "'rate' is -1"));
    f.rate = NAN;
    assert_int_equal(sim_add_fault(s, &f, NULL, err, sizeof err), SIM_E_ARG);
    f = fault(SIM_FAULT_DROPOUT, "nothing", 0, INFINITY);
    assert_int_equal(sim_add_fault(s, &f, NULL, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "no sensor 'nothing'"));
    f = fault(SIM_FAULT_DROPOUT, "sonar", 1, 2);
    f.robot = 3;
    assert_int_equal(sim_add_fault(s, &f, NULL, err, sizeof err), SIM_E_ARG);
    f.robot = 0;
    int id = add(s, &f);
    sim_fault_def g = fault(SIM_FAULT_STUCK, "sonar", 1.5, INFINITY);
    assert_int_equal(sim_add_fault(s, &g, NULL, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "contradicts"));
    /* Value faults add up on a range; a dropout stands alone. */
    g = fault(SIM_FAULT_BIAS, "sonar", 1.5, INFINITY);
    g.offset = 0.1;
    assert_int_equal(sim_add_fault(s, &g, NULL, err, sizeof err), SIM_E_ARG);
    g.at = 2;
    add(s, &g);
    g = fault(SIM_FAULT_NOISE, "sonar", 2, INFINITY);
    g.sigma = 0.01;
    add(s, &g);
    /* Removed before it starts, it never does. */
    assert_int_equal(sim_remove_fault(s, id), SIM_OK);
    advance(s, 1.2);
    assert_int_equal(sim_event_count(s, "fault"), 0);
    assert_float_equal(range_of(s, "sonar"), 5.2, 0.05);
    assert_int_equal(sim_remove_fault(s, 99), SIM_E_ARG);
    sim_destroy(s);
    world_free(&w);
}

static int setup(void **state)
{
    (void)state;
    snprintf(tmp_dir, sizeof tmp_dir, "%s/test_fault_XXXXXX",
             getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    return mkdtemp(tmp_dir) ? 0 : -1;
}

/* Removes a folder of the test's and all it holds. */
static int remove_tree(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return remove(path);
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
            char sub[4400];
            snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
            remove_tree(sub);
        }
    closedir(d);
    return rmdir(path);
}

static int teardown(void **state)
{
    (void)state;
    return remove_tree(tmp_dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dropout),
        cmocka_unit_test(test_stuck),
        cmocka_unit_test(test_bias),
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_phantom),
        cmocka_unit_test(test_blind),
        cmocka_unit_test(test_lost_counts),
        cmocka_unit_test(test_frozen),
        cmocka_unit_test(test_sign_flip),
        cmocka_unit_test(test_stall),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_dead),
        cmocka_unit_test(test_steering_stuck),
        cmocka_unit_test(test_bumper_pressed),
        cmocka_unit_test(test_bumper_released),
        cmocka_unit_test(test_reset),
        cmocka_unit_test(test_refuse),
        cmocka_unit_test(test_late),
        cmocka_unit_test(test_jitter),
        cmocka_unit_test(test_skip),
        cmocka_unit_test(test_scenario_run),
        cmocka_unit_test(test_plot_marks),
        cmocka_unit_test(test_scenario_errors),
        cmocka_unit_test(test_api_errors),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
