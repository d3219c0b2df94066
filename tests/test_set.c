/*
 * test_set.c - scenarios with overrides (sim_scenario_load_with(), `marie
 * run --set`): values replaced and mappings created before the file is read,
 * every check of the file applied to them with the override as the place
 * in messages, and the resolved scenario as JSON.
 */
#include <jansson.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "sim.h"

static char dir[] = "/tmp/marie-test-set-XXXXXX";

/* A scenario file in the hall, cart1 with or without a plant block. */
static const char *scenario(const char *name, bool plant)
{
    static char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f,
            "world: %s/worlds/hall.yaml\n"
            "duration: 5\n"
            "robots:\n"
            "  cart1:\n"
            "%s"
            "    script:\n"
            "      - {at: 0, bicycle: {length: 1, velocity: 0.5, acceleration: 0.25}}\n",
            MARIE_SOURCE_DIR, plant ? "    plant: {rear_left_wheel_radius: 0.101}\n" : "");
    assert_int_equal(fclose(f), 0);
    return path;
}

static int load(const char *path, const char *const *sets, int n, sim_scenario *sc, char **resolved,
                char *err, size_t errlen)
{
    return sim_scenario_load_with(path, sets, n, sc, resolved, err, errlen);
}

static void replaces_a_value(void **state)
{
    (void)state;
    const char *sets[] = {"robots.cart1.plant.rear_left_wheel_radius=0.099"};
    sim_scenario sc;
    char err[1024] = "";
    assert_int_equal(load(scenario("a.yaml", true), sets, 1, &sc, NULL, err, sizeof err), 0);
    assert_int_equal(sc.nrobots, 1);
    assert_true(sc.robots[0].plant.rear_left_wheel_radius == 0.099);
    sim_scenario_free(&sc);
}

static void creates_mappings(void **state)
{
    (void)state;
    /* No plant: in the file: made, the other overrides left as they are. */
    const char *sets[] = {"robots.cart1.plant.wheelbase=0.6", "seed=7", "duration=2.5",
                          "robots.cart1.script.0.at=1.5", "seed=9"};
    sim_scenario sc;
    char err[1024] = "", *resolved = NULL;
    assert_int_equal(load(scenario("b.yaml", false), sets, 5, &sc, &resolved, err, sizeof err), 0);
    assert_true(sc.robots[0].plant.wheelbase == 0.6);
    assert_true(isnan(sc.robots[0].plant.rear_left_wheel_radius));
    assert_int_equal(sc.seed, 9); /* the later of two wins */
    assert_true(sc.duration == 2.5);
    assert_true(sc.robots[0].commands[0].at == 1.5);
    json_t *j = json_loads(resolved, 0, NULL);
    assert_non_null(j);
    json_t *wb = json_object_get(
        json_object_get(json_object_get(json_object_get(j, "robots"), "cart1"), "plant"),
        "wheelbase");
    assert_true(json_is_real(wb) && json_real_value(wb) == 0.6);
    assert_int_equal(json_integer_value(json_object_get(j, "seed")), 9);
    json_decref(j);
    free(resolved);
    sim_scenario_free(&sc);
}

/* The message of loading path with one override. */
static const char *refusal(const char *path, const char *set)
{
    static char err[2048];
    sim_scenario sc;
    err[0] = '\0';
    assert_int_equal(load(path, &set, 1, &sc, NULL, err, sizeof err), -1);
    return err;
}

static void refuses_with_the_override_as_place(void **state)
{
    (void)state;
    const char *p = scenario("c.yaml", true);
    assert_string_equal(refusal(p, "robots.cart1.plant.rear_left_wheel_radius=5"),
                        "--set robots.cart1.plant.rear_left_wheel_radius=5: "
                        "'rear_left_wheel_radius' is 5, outside 0.01..1");
    assert_string_equal(refusal(p, "duration.x=5"),
                        "--set duration.x=5: 'duration' is a value ('5'), not a mapping: it "
                        "has no 'x'");
    assert_string_equal(refusal(p, "robots.cart1.script.3.at=1"),
                        "--set robots.cart1.script.3.at=1: 'robots.cart1.script' is a list of "
                        "1 item: '3' is not the number of one (from 0)");
    assert_string_equal(refusal(p, "seed=.nan"),
                        "--set seed=.nan: 'seed' must be an integer, got '.nan'");
    assert_string_equal(refusal(p, "duration=.inf"),
                        "--set duration=.inf: 'duration' must be a finite number, got .inf");
    assert_string_equal(
        refusal(p, "robots.cart9.plant.mass=20"),
        "--set robots.cart9.plant.mass=20: robot 'cart9' is not in the world " MARIE_SOURCE_DIR
        "/worlds/hall.yaml (its robots: cart1, cart2)");
    assert_string_equal(refusal(p, "wheelbase"),
                        "--set wheelbase: expected PATH=VALUE (a dotted path of the scenario's "
                        "fields, such as robots.cart1.plant.wheelbase=0.5)");
    assert_string_equal(refusal(p, "robots..plant=1"),
                        "--set robots..plant=1: 'robots..plant' is not a dotted path of the "
                        "scenario's fields (an empty component)");
    /* An unknown key: the scenario's own message, naming the override. */
    const char *e = refusal(p, "robots.cart1.plant.foo=1");
    assert_non_null(strstr(e, "--set robots.cart1.plant.foo=1: unknown plant parameter 'foo'"));
    assert_ptr_equal(strstr(e, "--set"), e);
}

/*
 * The plant's drive encoders at twice the control model's resolution: the
 * virtual cart counts two of its ticks per tick it believes in, so a 1 m
 * command drives the cart 0.5 m while its dead reckoning says 1 m; the
 * same scenario without the override drives 1 m.
 */
static void driven(const char *const *sets, int n, double *truth, double *believed)
{
    const char *p = scenario("d.yaml", false);
    sim_scenario sc;
    world_db w = {0};
    char err[2048] = "";
    assert_int_equal(load(p, sets, n, &sc, NULL, err, sizeof err), 0);
    assert_int_equal(sim_scenario_load_world(&sc, &w, err, sizeof err), 0);
    assert_int_equal(sim_scenario_bind(&sc, &w, err, sizeof err), 0);
    sim_def def = sim_default_def();
    sim_instance *s = NULL;
    assert_int_equal(sim_create(&w, &sc, &def, &s, err, sizeof err), SIM_OK);
    int r = sim_robot_find(s, "cart1");
    sim_truth t0, t1;
    assert_int_equal(sim_robot_truth(s, r, &t0), SIM_OK);
    assert_int_equal(sim_advance_to(s, 5.0), SIM_OK);
    assert_int_equal(sim_robot_truth(s, r, &t1), SIM_OK);
    vcart_pose est;
    vcart_estimate(sim_robot_vcart(s, r), &est);
    *truth = hypot(t1.state.x - t0.state.x, t1.state.y - t0.state.y);
    *believed = hypot(est.x - t0.state.x, est.y - t0.state.y);
    sim_destroy(s);
    world_free(&w);
    sim_scenario_free(&sc);
}

static void encoder_resolution_of_the_plant(void **state)
{
    (void)state;
    world_db w = {0};
    char err[2048], set[128];
    assert_int_equal(world_load(MARIE_SOURCE_DIR "/worlds/hall.yaml", &w, err, sizeof err), 0);
    const world_robot_type *t = &w.types[w.robots[0].type];
    assert_int_equal(t->drive_motor.encoder_ticks, t->model.drive_encoder_ticks);
    snprintf(set, sizeof set, "robots.cart1.plant.drive_encoder_ticks=%d",
             2 * t->drive_motor.encoder_ticks);
    world_free(&w);
    double truth, believed;
    driven(NULL, 0, &truth, &believed);
    assert_true(fabs(truth - 1.0) < 0.01 && fabs(believed - 1.0) < 0.01);
    const char *sets[] = {set};
    driven(sets, 1, &truth, &believed);
    assert_true(fabs(truth - 0.5) < 0.01);
    assert_true(fabs(believed - 1.0) < 0.01);
    assert_string_equal(
        refusal(scenario("e.yaml", false), "robots.cart1.plant.steer_encoder_ticks=0"),
        "--set robots.cart1.plant.steer_encoder_ticks=0: "
        "'steer_encoder_ticks' is 0, outside 1..1e+07");
}

/* Heading (rad) of cart1 after the 1 m drive of scenario(), true and dead-reckoned,
   and its left knuckle (rad) at the start and at the end. */
static void steered(const char *set, double *theta, double *believed, double knuckle[2])
{
    const char *p = scenario("d.yaml", false);
    const char *sets[] = {set};
    sim_scenario sc;
    world_db w = {0};
    char err[2048] = "";
    assert_int_equal(load(p, sets, set ? 1 : 0, &sc, NULL, err, sizeof err), 0);
    assert_int_equal(sim_scenario_load_world(&sc, &w, err, sizeof err), 0);
    assert_int_equal(sim_scenario_bind(&sc, &w, err, sizeof err), 0);
    sim_def def = sim_default_def();
    sim_instance *s = NULL;
    assert_int_equal(sim_create(&w, &sc, &def, &s, err, sizeof err), SIM_OK);
    int r = sim_robot_find(s, "cart1");
    sim_truth t0, t1;
    assert_int_equal(sim_advance_to(s, 0.0), SIM_OK);
    assert_int_equal(sim_robot_truth(s, r, &t0), SIM_OK);
    assert_int_equal(sim_advance_to(s, 5.0), SIM_OK);
    assert_int_equal(sim_robot_truth(s, r, &t1), SIM_OK);
    vcart_pose est;
    vcart_estimate(sim_robot_vcart(s, r), &est);
    *theta = remainder(t1.state.yaw - t0.state.yaw, 2 * M_PI);
    *believed = remainder(est.theta - t0.state.yaw, 2 * M_PI);
    knuckle[0] = t0.state.steer_left;
    knuckle[1] = t1.state.steer_left;
    sim_destroy(s);
    world_free(&w);
    sim_scenario_free(&sc);
}

/*
 * A steering zeroed off straight (`steer_offset`, degrees in the file): the
 * knuckles stand at the offset when the steering encoder reads 0, so the
 * board holds them there all along a drive the virtual cart believes
 * straight; the cart turns towards the offset's side, by the same amount
 * either way (measured: 0.0147 rad in 1 m, 55 % of the geometric 0.0269),
 * while its dead reckoning sees little of the turn (0.0017 rad).
 */
static void steering_offset_of_the_plant(void **state)
{
    (void)state;
    double th0, dr0, k0[2], thl, drl, kl[2], thr, drr, kr[2];
    steered(NULL, &th0, &dr0, k0);
    steered("robots.cart1.plant.steer_offset=1", &thl, &drl, kl);
    steered("robots.cart1.plant.steer_offset=-1", &thr, &drr, kr);
    double one = M_PI / 180;
    assert_true(fabs(k0[0]) < 1e-12 && fabs(th0) < 1e-3);
    assert_true(fabs(kl[0] - one) < 1e-12 && fabs(kr[0] + one) < 1e-12);
    /* Held at the encoder's zero: within a count of the 60:1 gear, 2000 a turn. */
    double count = 2 * M_PI / (60 * 2000);
    assert_true(fabs(kl[1] - one) < 2 * count && fabs(kr[1] + one) < 2 * count);
    /* At most the geometric heading of 1 m at curvature tan(1 deg) / wheelbase
       (the rear wheels, driven at one speed, resist the turn), and some of it. */
    double geometric = tan(one) / 0.65;
    assert_true(thl > 0.2 * geometric && thl < 1.01 * geometric);
    assert_true(fabs(thl + thr) < 0.02 * thl);
    /* Dead reckoning sees the rear wheels' small difference only: under a fifth. */
    assert_true(fabs(drl) < 0.2 * thl && fabs(drr) < 0.2 * thl);
    assert_string_equal(refusal(scenario("e.yaml", false), "robots.cart1.plant.steer_offset=20"),
                        "--set robots.cart1.plant.steer_offset=20: "
                        "'steer_offset' is 20, outside -10..10");
}

/*
 * The board's crystal 1 % fast (`pmc_clock_scale`): the chip samples every
 * 2048 / 8.08 MHz, so 1 s of simulated time holds 3945 of its samples
 * against 3906 at the type's 8 MHz, while the driver still reckons with the
 * type's 256 us (pmc_sample_period()).
 */
static void board_clock_of_the_plant(void **state)
{
    (void)state;
    const char *sets[2] = {NULL, "robots.cart1.plant.pmc_clock_scale=1.01"};
    const double clock[2] = {8e6, 8.08e6};
    for (int k = 0; k < 2; k++) {
        const char *p = scenario("d.yaml", false);
        sim_scenario sc;
        world_db w = {0};
        char err[2048] = "";
        assert_int_equal(load(p, sets + k, k, &sc, NULL, err, sizeof err), 0);
        assert_int_equal(sim_scenario_load_world(&sc, &w, err, sizeof err), 0);
        assert_int_equal(sim_scenario_bind(&sc, &w, err, sizeof err), 0);
        sim_def def = sim_default_def();
        sim_instance *s = NULL;
        assert_int_equal(sim_create(&w, &sc, &def, &s, err, sizeof err), SIM_OK);
        int r = sim_robot_find(s, "cart1");
        assert_int_equal(sim_advance_to(s, 1.0), SIM_OK);
        pmc_board *b = sim_robot_pmc(s, r);
        pmc_sim_registers regs;
        assert_int_equal(pmc_sim_read_registers(b, WORLD_AXIS_LEFT, &regs), PMC_OK);
        double want = 1.0 * clock[k] / 2048;
        assert_true(fabs((double)regs.samples - want) <= 2.0);
        assert_true(fabs(pmc_sample_period(b) - 2048 / 8e6) < 1e-15);
        assert_true(fabs(pmc_sim_sample_period(b) - 2048 / clock[k]) < 1e-15);
        sim_destroy(s);
        world_free(&w);
        sim_scenario_free(&sc);
    }
    assert_string_equal(
        refusal(scenario("e.yaml", false), "robots.cart1.plant.pmc_clock_scale=1.2"),
        "--set robots.cart1.plant.pmc_clock_scale=1.2: 'pmc_clock_scale' is 1.2, outside 0.9..1.1");
}

/* A plugin's args with a misspelt key: sim_arg_check_keys() names it and the place of
   its entry (the value, column 31 of "        args: {gain: 2, gian: 3}"). */
static void args_keys_checked(void **state)
{
    (void)state;
    char path[4200], err[512];
    snprintf(path, sizeof path, "%s/a.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "world: %s/worlds/hall.yaml\nduration: 1\nrobots:\n  cart1:\n"
               "    controllers:\n      - plugin: ./none.so\n"
               "        args: {gain: 2, gian: 3}\n", MARIE_SOURCE_DIR);
    assert_int_equal(fclose(f), 0);
    sim_scenario sc;
    assert_int_equal(load(path, NULL, 0, &sc, NULL, err, sizeof err), 0);
    const sim_arg *args = &sc.robots[0].plugins[0].args;
    static const char *const both[] = {"gain", "gian", NULL}, *const one[] = {"gain", "rate", NULL};
    assert_int_equal(sim_arg_check_keys(args, both, "", err, sizeof err), 0);
    assert_int_equal(sim_arg_check_keys(args, one, " of the controller", err, sizeof err), -1);
    assert_string_equal(err, "args: unknown key 'gian' of the controller (line 7, column 31); "
                             "expected one of: gain, rate");
    assert_int_equal(sim_arg_check_keys(NULL, one, NULL, err, sizeof err), 0);
    sim_scenario_free(&sc);
}

static int setup(void **state)
{
    (void)state;
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    const char *names[] = {"a.yaml", "b.yaml", "c.yaml", "d.yaml", "e.yaml"};
    char path[4200];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        unlink(path);
    }
    return rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(replaces_a_value),
        cmocka_unit_test(creates_mappings),
        cmocka_unit_test(refuses_with_the_override_as_place),
        cmocka_unit_test(encoder_resolution_of_the_plant),
        cmocka_unit_test(steering_offset_of_the_plant),
        cmocka_unit_test(board_clock_of_the_plant),
        cmocka_unit_test(args_keys_checked),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
