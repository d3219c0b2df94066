/*
 * test_pmc.c - the simulated PMC board (LM628 semantics) driving the real
 * ODE plant of one MARIE cart: unit conversions, the PID arithmetic, the
 * trapezoidal profile, velocity mode, a blocked axis, refused commands,
 * stops, breakpoints, define home, reset, and a move branched from a
 * snapshot.
 *
 * The loop is the scheduler's: servo samples every 2048 / f_clk on the
 * simulation clock, a 1 ms physics step whenever one falls due.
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

#include "pmc.h"
#include "sim.h"
#include "plant.h"
#include "support.h"
#include "world.h"

/* --- a world with one cart, and the scheduler's loop ----------------------- */

typedef struct rig {
    world_db world;
    plant_world *plant;
    sim_pmc_link link;
    pmc_board *board;
    int64_t samples;   /* servo samples taken */
    int64_t steps;     /* physics steps taken */
    int64_t period_ns; /* servo sample period */
    int64_t dt_ns;     /* physics step */
} rig;

/* A flat concrete floor, the default cart at the origin facing +x, and
   optionally a wall whose face is 0.2 m ahead of the cart's front. */
static void rig_init_def(rig *r, bool wall, const pmc_sim_def *bdef)
{
    memset(r, 0, sizeof *r);
    test_flat_world(&r->world, "pmc-test", 1.0, (world_vec2){-5.0, -5.0}, (world_vec2){20.0, 5.0},
                    wall);
    char err[256] = "";
    plant_def pdef = plant_default_def();
    r->plant = plant_create(&r->world, &pdef, err, sizeof err);
    if (!r->plant)
        fail_msg("plant: %s", err);
    r->link = (sim_pmc_link){.plant = r->plant, .robot = 0};
    pmc_sim_io io = sim_pmc_plant_io(&r->link);
    r->board = pmc_sim_create(bdef, &io);
    assert_non_null(r->board);
    r->period_ns = llround(pmc_sample_period(r->board) * 1e9);
    r->dt_ns = llround(pdef.dt * 1e9);
}

static void rig_init(rig *r, bool wall)
{
    pmc_sim_def bdef = sim_pmc_def_from_robot(&(world_pmc_def){.clock_hz = 8e6, .dac_bits = 12});
    rig_init_def(r, wall, &bdef);
}

static void rig_free(rig *r)
{
    pmc_sim_destroy(r->board);
    plant_destroy(r->plant);
    world_free(&r->world);
}

/* One servo sample at time samples x T, after the physics steps due by then,
   telling the glue the sample's instant as the scheduler does. */
static void rig_sample(rig *r)
{
    char err[256] = "";
    while ((r->steps + 1) * r->dt_ns <= r->samples * r->period_ns) {
        if (plant_step(r->plant, err, sizeof err))
            fail_msg("plant: %s", err);
        r->steps++;
    }
    r->link.time = (double)(r->samples * r->period_ns) * 1e-9;
    pmc_sim_sample(r->board);
    r->samples++;
}

static void rig_run(rig *r, double seconds)
{
    int64_t n = llround(seconds / pmc_sample_period(r->board));
    for (int64_t i = 0; i < n; i++)
        rig_sample(r);
}

static const world_robot_type *cart_type(const rig *r)
{
    return &r->world.types[0];
}

/* Encoder ticks per metre travelled by a rear wheel, from the robot type. */
static double ticks_per_m(const rig *r)
{
    const world_robot_type *t = cart_type(r);
    return t->drive_motor.encoder_ticks * t->drive_motor.gear_ratio /
           (2.0 * M_PI * t->chassis.rear_left_wheel_radius);
}

static pmc_sim_registers regs(const rig *r, int axis)
{
    pmc_sim_registers g;
    assert_int_equal(pmc_sim_read_registers(r->board, axis, &g), PMC_OK);
    return g;
}

static uint8_t status(const rig *r, int axis)
{
    uint8_t s = 0;
    assert_int_equal(pmc_read_status(r->board, axis, &s), PMC_OK);
    return s;
}

/* The robot type's filters and error limit, and the steering held straight. */
static void rig_configure(rig *r, bool stop_on_error)
{
    assert_int_equal(sim_pmc_configure(r->board, &cart_type(r)->pmc, stop_on_error), PMC_OK);
    pmc_trajectory hold = {.mode = PMC_MODE_POSITION, .acceleration = 1e5,
                           .velocity = 1e4, .position = 0};
    assert_int_equal(pmc_load_trajectory(r->board, WORLD_AXIS_STEER, &hold), PMC_OK);
    assert_int_equal(pmc_start(r->board, 1u << WORLD_AXIS_STEER), PMC_OK);
}


/* Rises of one status bit (0 -> 1) seen over the samples of a run. */
typedef struct rise {
    uint8_t bit;
    bool last;
    int count;
    int64_t at; /* sample index of the last rise */
} rise;

static void rise_track(rise *t, uint8_t st, int64_t k)
{
    bool now = (st & t->bit) != 0;
    if (now && !t->last) {
        t->count++;
        t->at = k;
    }
    t->last = now;
}

/* --- unit conversions ------------------------------------------------------ */

static void test_conversions(void **state)
{
    (void)state;
    pmc_sim_def d = pmc_sim_default_def();
    pmc_board *b = pmc_sim_create(&d, NULL);
    assert_non_null(b);
    /* 8 MHz: 2048 / 8e6 = 256 us. */
    const double T = pmc_sample_period(b);
    assert_true(T == 256e-6);

    /* 1000 ticks/s = 0.256 count/sample = 16777.216 LSB: 16777. */
    int32_t reg = 0;
    assert_int_equal(pmc_velocity_to_register(b, 1000.0, &reg), PMC_OK);
    assert_int_equal(reg, 16777);
    assert_int_equal(pmc_velocity_to_register(b, -1000.0, &reg), PMC_OK);
    assert_int_equal(reg, -16777);
    /* 1e5 ticks/s^2 = 1e5 x (256e-6)^2 x 65536 = 429.4967 LSB: 429. */
    assert_int_equal(pmc_acceleration_to_register(b, 1e5, &reg), PMC_OK);
    assert_int_equal(reg, 429);
    /* 0.5 m/s of a rear wheel, 50929.58 ticks/s: 854456.56 LSB -> 854457. */
    assert_int_equal(pmc_velocity_to_register(b, 50929.58, &reg), PMC_OK);
    assert_int_equal(reg, 854457);

    /* What a register holds converts out and back bit for bit. */
    const int32_t exact[] = {1, 2, 3, 429, 16777, 65536, 123456789, 0x3FFFFFFF,
                             -1, -16777, -0x3FFFFFFF};
    for (size_t i = 0; i < sizeof exact / sizeof exact[0]; i++) {
        double v = pmc_velocity_from_register(b, exact[i]);
        assert_int_equal(pmc_velocity_to_register(b, v, &reg), PMC_OK);
        assert_int_equal(reg, exact[i]);
        assert_true(pmc_velocity_from_register(b, reg) == v);
        double a = pmc_acceleration_from_register(b, exact[i]);
        assert_int_equal(pmc_acceleration_to_register(b, a, &reg), PMC_OK);
        assert_int_equal(reg, exact[i]);
        assert_true(pmc_acceleration_from_register(b, reg) == a);
    }

    /* Other values come back within half an LSB, and that bound is reached. */
    const double lsb_v = 1.0 / (65536.0 * T), lsb_a = 1.0 / (65536.0 * T * T);
    double worst_v = 0.0, worst_a = 0.0;
    for (int i = 0; i < 20000; i++) {
        double v = 0.37 + i * 12.3456789;
        assert_int_equal(pmc_velocity_to_register(b, v, &reg), PMC_OK);
        double ev = fabs(pmc_velocity_from_register(b, reg) - v) / lsb_v;
        assert_true(ev <= 0.5 + 1e-6);
        worst_v = fmax(worst_v, ev);
        double a = 1.0 + i * 987.654321;
        assert_int_equal(pmc_acceleration_to_register(b, a, &reg), PMC_OK);
        double ea = fabs(pmc_acceleration_from_register(b, reg) - a) / lsb_a;
        assert_true(ea <= 0.5 + 1e-6);
        worst_a = fmax(worst_a, ea);
    }
    assert_true(worst_v > 0.49);
    assert_true(worst_a > 0.49);

    /* Beyond 0x3FFFFFFF (16384 counts/sample = 64e6 ticks/s) is refused. */
    reg = 77;
    double vmax = pmc_velocity_from_register(b, 0x3FFFFFFF);
    assert_int_equal(pmc_velocity_to_register(b, vmax + lsb_v, &reg), PMC_E_RANGE);
    assert_int_equal(pmc_velocity_to_register(b, 64e6, &reg), PMC_E_RANGE);
    assert_int_equal(pmc_velocity_to_register(b, -64e6, &reg), PMC_E_RANGE);
    assert_int_equal(pmc_velocity_to_register(b, NAN, &reg), PMC_E_NAN);
    assert_int_equal(pmc_velocity_to_register(b, INFINITY, &reg), PMC_E_NAN);
    assert_int_equal(pmc_acceleration_to_register(b, -INFINITY, &reg), PMC_E_NAN);
    assert_int_equal(reg, 77);

    /* The derivative sampling interval in whole samples, 1..256. */
    int n = 0;
    assert_int_equal(pmc_interval_to_samples(b, 4 * T, &n), PMC_OK);
    assert_int_equal(n, 4);
    assert_int_equal(pmc_interval_to_samples(b, 1e-3, &n), PMC_OK); /* 3.906 */
    assert_int_equal(n, 4);
    assert_int_equal(pmc_interval_to_samples(b, 256 * T, &n), PMC_OK);
    assert_int_equal(n, 256);
    assert_int_equal(pmc_interval_to_samples(b, 257 * T, &n), PMC_E_RANGE);
    assert_int_equal(pmc_interval_to_samples(b, 0.4 * T, &n), PMC_E_RANGE);
    assert_int_equal(pmc_interval_to_samples(b, NAN, &n), PMC_E_NAN);
    assert_int_equal(n, 256);
    pmc_sim_destroy(b);

    /* 6 MHz: T = 341.33 us, so 1000 ticks/s is 22369.62 LSB: 22370. */
    d.clock_hz = 6e6;
    b = pmc_sim_create(&d, NULL);
    assert_non_null(b);
    assert_true(pmc_sample_period(b) == 2048.0 / 6e6);
    assert_int_equal(pmc_velocity_to_register(b, 1000.0, &reg), PMC_OK);
    assert_int_equal(reg, 22370);
    pmc_sim_destroy(b);

    /* A board the LM628 cannot be. */
    char err[160] = "";
    pmc_sim_def bad = pmc_sim_default_def();
    bad.clock_hz = 10e6;
    assert_int_equal(pmc_sim_check_def(&bad, err, sizeof err), -1);
    assert_non_null(strstr(err, "8e6"));
    assert_null(pmc_sim_create(&bad, NULL));
    bad = pmc_sim_default_def();
    bad.dac_bits = 10;
    assert_int_equal(pmc_sim_check_def(&bad, err, sizeof err), -1);
    assert_null(pmc_sim_create(&bad, NULL));
    bad = pmc_sim_default_def();
    bad.axes = 5;
    assert_int_equal(pmc_sim_check_def(&bad, err, sizeof err), -1);
    bad.clock_hz = NAN;
    assert_null(pmc_sim_create(&bad, NULL));
}

/* --- the PID arithmetic ---------------------------------------------------- */

/* A set-point that jumps to its target in one sample. */
static pmc_trajectory jump_to(const pmc_board *b, int32_t target)
{
    return (pmc_trajectory){.mode = PMC_MODE_POSITION,
                            .acceleration = pmc_acceleration_from_register(b, 0x3FFFFFFF),
                            .velocity = pmc_velocity_from_register(b, 0x3FFFFFFF),
                            .position = target};
}

/*
 * The first four samples come before the first 1 ms physics step, so the
 * encoder stands still and every DAC word can be worked out by hand.
 */
static void test_filter_arithmetic(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    const double T = pmc_sample_period(r.board);
    pmc_filter f = {.kp = 100, .ki = 300, .kd = 20, .il = 1000, .derivative_interval = 2 * T};
    assert_int_equal(pmc_set_filter(r.board, 0, &f), PMC_OK);
    pmc_filter g;
    assert_int_equal(pmc_get_filter(r.board, 0, &g), PMC_OK);
    assert_int_equal(g.kp, 100);
    assert_int_equal(g.ki, 300);
    assert_int_equal(g.kd, 20);
    assert_int_equal(g.il, 1000);
    assert_true(g.derivative_interval == 2 * T);

    pmc_trajectory t = jump_to(r.board, 51);
    assert_int_equal(pmc_load_trajectory(r.board, 0, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 1u), PMC_OK);
    /*
     * e = 51 throughout. kp e = 5100; the sum ki e = 15300 is held at il = 1000;
     * the derivative (every 2nd sample) is 20 x (51 - 0) = 1020 at sample 1
     * and 20 x (51 - 51) = 0 at sample 3. DAC = floor(u / 16):
     * 6100 -> 381, 7120 -> 445, 7120 -> 445, 6100 -> 381.
     */
    const int dac[4] = {381, 445, 445, 381};
    const int dterm[4] = {0, 1020, 1020, 0};
    for (int k = 0; k < 4; k++) {
        rig_sample(&r);
        assert_int_equal(r.steps, 0);
        pmc_sim_registers g2 = regs(&r, 0);
        assert_int_equal(g2.actual_position, 0);
        assert_int_equal(g2.desired_position, 51);
        assert_int_equal(g2.position_error, 51);
        assert_int_equal(g2.integration_sum, 1000);
        assert_int_equal(g2.derivative_term, dterm[k]);
        assert_int_equal(g2.dac, dac[k]);
        double u;
        assert_int_equal(pmc_read_output(r.board, 0, &u), PMC_OK);
        assert_true(u == dac[k] / 2047.0);
        int32_t sum;
        assert_int_equal(pmc_read_integration_sum(r.board, 0, &sum), PMC_OK);
        assert_int_equal(sum, 1000);
        /* The set-point landed at sample 0; the profile ends at sample 1. */
        assert_int_equal((status(&r, 0) & PMC_ST_TRAJECTORY_COMPLETE) != 0, k >= 1);
    }
    rig_free(&r);

    /* Below zero the DAC takes the top bits: -6100 / 16 = -381.25 -> -382. */
    rig_init(&r, false);
    assert_int_equal(pmc_set_filter(r.board, 0, &f), PMC_OK);
    t = jump_to(r.board, -51);
    assert_int_equal(pmc_load_trajectory(r.board, 0, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 1u), PMC_OK);
    rig_sample(&r);
    assert_int_equal(regs(&r, 0).dac, -382);
    rig_free(&r);

    /* An 8-bit DAC: 5100 / 256 = 19.9 -> 19; kp = 1000 saturates at 127 = 1.0. */
    pmc_sim_def d8 = pmc_sim_default_def();
    d8.dac_bits = 8;
    rig_init_def(&r, false, &d8);
    f = (pmc_filter){.kp = 100, .derivative_interval = T};
    assert_int_equal(pmc_set_filter(r.board, 0, &f), PMC_OK);
    t = jump_to(r.board, 51);
    assert_int_equal(pmc_load_trajectory(r.board, 0, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 1u), PMC_OK);
    rig_sample(&r);
    double u;
    assert_int_equal(pmc_read_output(r.board, 0, &u), PMC_OK);
    assert_true(u == 19.0 / 127.0);
    f.kp = 1000;
    assert_int_equal(pmc_set_filter(r.board, 0, &f), PMC_OK);
    rig_sample(&r);
    assert_int_equal(regs(&r, 0).dac, 127);
    assert_int_equal(pmc_read_output(r.board, 0, &u), PMC_OK);
    assert_true(u == 1.0);
    rig_free(&r);
}

/* --- position mode: the trapezoid ------------------------------------------ */

static void test_position_trapezoid(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    rig_configure(&r, true);
    const double T = pmc_sample_period(r.board), tpm = ticks_per_m(&r);
    const int32_t target = (int32_t)lround(1.0 * tpm); /* 1 m of travel */
    pmc_trajectory t = {.mode = PMC_MODE_POSITION, .acceleration = 0.5 * tpm,
                        .velocity = 0.5 * tpm, .position = target};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r.board, ax, &t), PMC_OK);
    /* Breakpoints at half way (absolute) and a quarter before the end (relative). */
    assert_int_equal(pmc_set_breakpoint(r.board, 0, target / 2, false), PMC_OK);
    assert_int_equal(pmc_set_breakpoint(r.board, 1, -target / 4, true), PMC_OK);
    assert_int_equal(regs(&r, 1).breakpoint, target - target / 4);
    assert_int_equal(pmc_start(r.board, 3u), PMC_OK);
    assert_int_equal(status(&r, 0) & PMC_ST_TRAJECTORY_COMPLETE, 0);

    /* The discrete trapezoid: A per sample up to V, cruise, and down to rest. */
    const pmc_sim_registers g0 = regs(&r, 0);
    const int64_t A = g0.acceleration, V = g0.target_velocity;
    const int64_t ramp = (V + A - 1) / A;                      /* samples to V */
    const double total = (double)target * 65536.0 / V + (double)V / A; /* samples */
    assert_true(total * T > 2.9 && total * T < 3.1); /* 1 s + 1 s + 1 s */

    rise tc[2] = {{.bit = PMC_ST_TRAJECTORY_COMPLETE}, {.bit = PMC_ST_TRAJECTORY_COMPLETE}};
    rise bp[2] = {{.bit = PMC_ST_BREAKPOINT}, {.bit = PMC_ST_BREAKPOINT}};
    int32_t prev[2] = {0, 0}, bp_before[2] = {0, 0}, bp_at[2] = {0, 0};
    int32_t max_err = 0, cruise_from = 0, cruise_to = 0;
    const int64_t c0 = ramp + (int64_t)(0.2 / T), c1 = (int64_t)total - ramp - (int64_t)(0.2 / T);
    const int64_t end = (int64_t)total + (int64_t)(1.0 / T);
    bool seen_decel = false;
    /* 0.2 s windows in the middle of the ramps up and down. */
    const int64_t hw = (int64_t)(0.1 / T), mid_up = ramp / 2, mid_down = (int64_t)total - ramp / 2;
    const int64_t win[4] = {mid_up - hw, mid_up + hw, mid_down - hw, mid_down + hw};
    int32_t win_actual[4] = {0}, win_desired[4] = {0};
    for (int64_t k = 1; k <= end; k++) {
        rig_sample(&r);
        const pmc_sim_registers g = regs(&r, 0);
        if (k < ramp) {
            assert_int_equal(g.desired_velocity, k * A);
            assert_int_equal(g.profile_phase, 1);
        } else if (k >= c0 && k <= c1) {
            assert_int_equal(g.desired_velocity, V);
            assert_int_equal(g.profile_phase, 2);
        } else if (k > c1 + (int64_t)(0.2 / T) && k < (int64_t)total - 2) {
            /* Braking: the speed left is A per sample still to go. */
            assert_int_equal(g.profile_phase, 3);
            assert_true(llabs(g.desired_velocity - ((int64_t)total - k) * A) <= 2 * A);
            seen_decel = true;
        }
        if (k == c0)
            cruise_from = g.actual_position;
        if (k == c1)
            cruise_to = g.actual_position;
        for (int w = 0; w < 4; w++)
            if (k == win[w]) {
                win_actual[w] = g.actual_position;
                win_desired[w] = g.desired_position;
            }
        for (int ax = 0; ax < 2; ax++) {
            const pmc_sim_registers ga = regs(&r, ax);
            uint8_t st = status(&r, ax);
            rise_track(&tc[ax], st, k);
            int before = bp[ax].count;
            rise_track(&bp[ax], st, k);
            if (bp[ax].count != before) {
                bp_before[ax] = prev[ax];
                bp_at[ax] = ga.actual_position;
            }
            prev[ax] = ga.actual_position;
            if (tc[ax].count && tc[ax].at == k)
                assert_int_equal(ga.desired_position, target);
            max_err = abs(ga.position_error) > max_err ? abs(ga.position_error) : max_err;
            assert_int_equal(st & (PMC_ST_POSITION_ERROR | PMC_ST_COMMAND_ERROR), 0);
        }
    }
    assert_true(seen_decel);
    /* Trajectory complete rose once per axis, at the end of the profile. */
    for (int ax = 0; ax < 2; ax++) {
        assert_int_equal(tc[ax].count, 1);
        assert_true(fabs((double)tc[ax].at - total) <= 3.0);
    }
    /* The wheels followed: cruise speed within 1 %, following error bounded. */
    double cruise = (double)(cruise_to - cruise_from) / (double)(c1 - c0);
    assert_true(fabs(cruise / (V / 65536.0) - 1.0) < 0.01);
    assert_true(max_err < cart_type(&r)->pmc.position_error_limit);
    /* Accelerating and braking, the wheel covered what the set-point did, within 6 %. */
    for (int w = 0; w < 4; w += 2) {
        double moved = win_actual[w + 1] - win_actual[w];
        double asked = win_desired[w + 1] - win_desired[w];
        assert_true(asked > 0.1 * 0.25 * tpm); /* a quarter of cruise speed at least */
        assert_true(fabs(moved / asked - 1.0) < 0.06);
    }
    /* Each breakpoint rose once, where the motor passed it. */
    const int32_t bps[2] = {target / 2, target - target / 4};
    for (int ax = 0; ax < 2; ax++) {
        assert_int_equal(bp[ax].count, 1);
        assert_true(bp_before[ax] < bps[ax] && bp_at[ax] >= bps[ax]);
    }
    /* At rest within the position tolerance, 1 mm of travel (51 ticks). */
    const int32_t tol = (int32_t)lround(0.001 * tpm);
    for (int ax = 0; ax < 2; ax++) {
        int32_t p;
        assert_int_equal(pmc_read_position(r.board, ax, &p), PMC_OK);
        assert_true(abs(p - target) <= tol);
        double v;
        assert_int_equal(pmc_read_desired_velocity(r.board, ax, &v), PMC_OK);
        assert_true(v == 0.0);
    }
    /* Ground truth: the cart went 1 m straight ahead. */
    plant_robot_state s;
    plant_state(r.plant, 0, &s);
    assert_true(fabs(s.x - 1.0) < 0.02);
    assert_true(fabs(s.y) < 0.02);
    rig_free(&r);
}

/* --- velocity mode ---------------------------------------------------------- */

static void test_velocity_mode(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    rig_configure(&r, true);
    const double T = pmc_sample_period(r.board), tpm = ticks_per_m(&r);
    const double v = 1.0 * tpm; /* 1 m/s of wheel rim */
    pmc_trajectory t = {.mode = PMC_MODE_VELOCITY, .acceleration = 0.5 * tpm, .velocity = v};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r.board, ax, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 3u), PMC_OK);
    rig_run(&r, 4.0); /* 2 s of ramp, 2 s to settle */

    int32_t reg;
    assert_int_equal(pmc_velocity_to_register(r.board, v, &reg), PMC_OK);
    const world_motor_def *m = &cart_type(&r)->drive_motor;
    const double wheel_rad_s_to_ticks = m->gear_ratio * m->encoder_ticks / (2.0 * M_PI);
    for (int w = 0; w < 20; w++) {
        int32_t p0[2], p1[2];
        for (int ax = 0; ax < 2; ax++)
            assert_int_equal(pmc_read_position(r.board, ax, &p0[ax]), PMC_OK);
        const int64_t n = (int64_t)(0.1 / T);
        for (int64_t k = 0; k < n; k++)
            rig_sample(&r);
        plant_robot_state s;
        plant_state(r.plant, 0, &s);
        for (int ax = 0; ax < 2; ax++) {
            assert_int_equal(pmc_read_position(r.board, ax, &p1[ax]), PMC_OK);
            assert_int_equal(regs(&r, ax).desired_velocity, reg);
            /* Encoder rate over 0.1 s and the true wheel speed now, within 1 %. */
            double rate = (p1[ax] - p0[ax]) / (n * T);
            assert_true(fabs(rate / v - 1.0) < 0.01);
            double truth = s.wheel_speed[ax == 0 ? PLANT_WHEEL_RL : PLANT_WHEEL_RR] * wheel_rad_s_to_ticks;
            assert_true(fabs(truth / v - 1.0) < 0.01);
            /* RDRV is one sample's count: whole counts per 256 us, 13 or 14
               around the 13.04 commanded. */
            double rdrv;
            assert_int_equal(pmc_read_velocity(r.board, ax, &rdrv), PMC_OK);
            double counts = rdrv * T;
            assert_true(counts == floor(counts));
            assert_true(fabs(counts - v * T) < 1.5);
        }
        assert_true(fabs(s.v - 1.0) < 0.02);
    }
    rig_free(&r);
}

/* --- a blocked axis ---------------------------------------------------------- */

/* Drives the cart at the wall until the motor turns off or 10 s pass. */
static int64_t drive_into_wall(rig *r, uint8_t until)
{
    const double tpm = ticks_per_m(r);
    pmc_trajectory t = {.mode = PMC_MODE_POSITION, .acceleration = 0.5 * tpm,
                        .velocity = 0.2 * tpm, .position = (int32_t)lround(1.0 * tpm)};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r->board, ax, &t), PMC_OK);
    assert_int_equal(pmc_start(r->board, 3u), PMC_OK);
    const int64_t n = (int64_t)(10.0 / pmc_sample_period(r->board));
    for (int64_t k = 1; k <= n; k++) {
        rig_sample(r);
        if (status(r, 0) & until)
            return k;
    }
    return -1;
}

static void test_blocked_axis(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, true);
    rig_configure(&r, true);
    const double T = pmc_sample_period(r.board);
    const int32_t limit = cart_type(&r)->pmc.position_error_limit;
    int64_t k = drive_into_wall(&r, PMC_ST_MOTOR_OFF);
    assert_true(k > 0);
    /* 0.2 m to the wall at 0.2 m/s: not before a second has passed. */
    assert_true(k * T > 1.0);
    plant_robot_state s;
    plant_state(r.plant, 0, &s);
    assert_true(s.x < 0.2 + 0.01);
    assert_true(s.bumper[WORLD_ZONE_FRONT]);
    pmc_sim_registers g = regs(&r, 0);
    assert_true(abs(g.position_error) > limit);
    assert_false(g.servo_on);
    assert_int_equal(g.dac, 0);
    uint8_t st = status(&r, 0);
    assert_int_equal(st & (PMC_ST_POSITION_ERROR | PMC_ST_MOTOR_OFF),
                     PMC_ST_POSITION_ERROR | PMC_ST_MOTOR_OFF);
    /* Not a completed trajectory: the profile was abandoned. */
    assert_int_equal(st & PMC_ST_TRAJECTORY_COMPLETE, 0);
    double u = 1.0;
    assert_int_equal(pmc_read_output(r.board, 0, &u), PMC_OK);
    assert_true(u == 0.0);
    /* Off it stays: the amplifier gets 0 and the set-point follows the motor. */
    rig_run(&r, 0.2);
    plant_state(r.plant, 0, &s);
    assert_true(s.motor_output[WORLD_AXIS_LEFT] == 0.0);
    g = regs(&r, 0);
    assert_int_equal(g.position_error, 0);
    assert_int_equal(g.desired_position, g.actual_position);
    rig_free(&r);

    /* With LPEI only, the error is reported and the motor keeps pushing. */
    rig_init(&r, true);
    rig_configure(&r, false);
    k = drive_into_wall(&r, PMC_ST_POSITION_ERROR);
    assert_true(k > 0 && k * T > 1.0);
    rig_run(&r, 0.2);
    g = regs(&r, 0);
    assert_true(g.servo_on);
    assert_int_equal(status(&r, 0) & PMC_ST_MOTOR_OFF, 0);
    assert_true(g.dac > 0);
    rig_free(&r);
}

/* --- refused commands -------------------------------------------------------- */

/* Registers read into zeroed memory, so that whole structs compare. */
static void regs_into(const rig *r, int axis, pmc_sim_registers *g)
{
    memset(g, 0, sizeof *g);
    assert_int_equal(pmc_sim_read_registers(r->board, axis, g), PMC_OK);
}

/* Every register equal but the status byte, which gained command error only. */
static void assert_same_but_error(pmc_sim_registers *before, pmc_sim_registers *after)
{
    assert_int_equal(after->status & PMC_ST_COMMAND_ERROR, PMC_ST_COMMAND_ERROR);
    assert_int_equal(before->status & ~PMC_ST_COMMAND_ERROR, after->status & ~PMC_ST_COMMAND_ERROR);
    before->status = after->status = 0;
    assert_memory_equal(before, after, sizeof *after);
}

/* Runs one refused command on axis 0 and checks the code and the registers. */
#define REFUSED(r, expected, call)                                             \
    do {                                                                       \
        pmc_sim_registers before_, after_;                                     \
        assert_int_equal(pmc_reset_status((r)->board, 0, PMC_ST_COMMAND_ERROR), PMC_OK); \
        regs_into((r), 0, &before_);                                           \
        assert_int_equal(before_.status & PMC_ST_COMMAND_ERROR, 0);            \
        assert_int_equal((call), (expected));                                  \
        regs_into((r), 0, &after_);                                            \
        assert_same_but_error(&before_, &after_);                              \
    } while (0)

static void test_bad_parameters(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    rig_configure(&r, true);
    const double T = pmc_sample_period(r.board), tpm = ticks_per_m(&r);
    pmc_board *b = r.board;
    /* A move in progress, so that there is state to disturb. */
    pmc_trajectory ok = {.mode = PMC_MODE_POSITION, .acceleration = 0.5 * tpm,
                         .velocity = 0.5 * tpm, .position = (int32_t)lround(0.5 * tpm)};
    assert_int_equal(pmc_load_trajectory(b, 0, &ok), PMC_OK);
    assert_int_equal(pmc_start(b, 1u), PMC_OK);
    rig_run(&r, 0.3);
    pmc_filter f0;
    assert_int_equal(pmc_get_filter(b, 0, &f0), PMC_OK);

    pmc_filter f = f0;
    f.kp = -1;
    REFUSED(&r, PMC_E_RANGE, pmc_set_filter(b, 0, &f));
    f = f0;
    f.kd = 32768;
    REFUSED(&r, PMC_E_RANGE, pmc_set_filter(b, 0, &f));
    f = f0;
    f.il = 40000;
    REFUSED(&r, PMC_E_RANGE, pmc_set_filter(b, 0, &f));
    f = f0;
    f.derivative_interval = NAN;
    REFUSED(&r, PMC_E_NAN, pmc_set_filter(b, 0, &f));
    f.derivative_interval = INFINITY;
    REFUSED(&r, PMC_E_NAN, pmc_set_filter(b, 0, &f));
    f.derivative_interval = 0.0;
    REFUSED(&r, PMC_E_RANGE, pmc_set_filter(b, 0, &f));
    f.derivative_interval = 300 * T;
    REFUSED(&r, PMC_E_RANGE, pmc_set_filter(b, 0, &f));
    pmc_filter f1;
    assert_int_equal(pmc_get_filter(b, 0, &f1), PMC_OK);
    assert_memory_equal(&f0, &f1, sizeof f0);

    pmc_trajectory t = ok;
    t.acceleration = NAN;
    REFUSED(&r, PMC_E_NAN, pmc_load_trajectory(b, 0, &t));
    t = ok;
    t.velocity = INFINITY;
    REFUSED(&r, PMC_E_NAN, pmc_load_trajectory(b, 0, &t));
    t = ok;
    t.acceleration = 0.0;
    REFUSED(&r, PMC_E_RANGE, pmc_load_trajectory(b, 0, &t));
    t.acceleration = -1e5;
    REFUSED(&r, PMC_E_RANGE, pmc_load_trajectory(b, 0, &t));
    t = ok;
    t.velocity = 0.0; /* position mode needs a cruise speed */
    REFUSED(&r, PMC_E_RANGE, pmc_load_trajectory(b, 0, &t));
    t.velocity = 1e9; /* 256000 counts/sample */
    REFUSED(&r, PMC_E_RANGE, pmc_load_trajectory(b, 0, &t));
    t = ok;
    t.position = INT32_C(1) << 30;
    REFUSED(&r, PMC_E_RANGE, pmc_load_trajectory(b, 0, &t));
    t.position = (INT32_C(1) << 30) - 10;
    t.relative = true; /* beyond the end once added to where it is */
    REFUSED(&r, PMC_E_RANGE, pmc_load_trajectory(b, 0, &t));
    t = ok;
    t.mode = (pmc_mode)7;
    REFUSED(&r, PMC_E_RANGE, pmc_load_trajectory(b, 0, &t));
    t = ok;
    t.acceleration = 0.25 * tpm; /* the chip keeps its acceleration while moving */
    REFUSED(&r, PMC_E_STATE, pmc_load_trajectory(b, 0, &t));

    REFUSED(&r, PMC_E_RANGE, pmc_stop(b, 0, (pmc_stop_kind)9));
    REFUSED(&r, PMC_E_RANGE, pmc_set_breakpoint(b, 0, INT32_C(1) << 30, false));
    REFUSED(&r, PMC_E_RANGE, pmc_set_breakpoint(b, 0, INT32_MAX, true));
    REFUSED(&r, PMC_E_RANGE, pmc_set_position_error_limit(b, 0, -1, true));
    REFUSED(&r, PMC_E_RANGE, pmc_set_position_error_limit(b, 0, 40000, false));
    /* An empty mask names no axis: refused, and no status bit to set. */
    pmc_sim_registers g0, g1;
    regs_into(&r, 0, &g0);
    assert_int_equal(pmc_start(b, 0u), PMC_E_AXIS);
    regs_into(&r, 0, &g1);
    assert_memory_equal(&g0, &g1, sizeof g0);
    REFUSED(&r, PMC_E_AXIS, pmc_start(b, 1u | 1u << 3)); /* axis 3 is not wired */
    /* Axis 1 has no trajectory loaded: the whole start is refused. */
    REFUSED(&r, PMC_E_STATE, pmc_start(b, 3u));
    assert_true(status(&r, 1) & PMC_ST_COMMAND_ERROR);
    assert_false(regs(&r, 1).running);

    /* No such axis: nothing changes anywhere. */
    pmc_sim_registers before[3], after;
    for (int ax = 0; ax < 3; ax++)
        regs_into(&r, ax, &before[ax]);
    int32_t i32;
    double d;
    uint8_t u8;
    const int axes[] = {-1, 3, 4, 1000};
    for (size_t i = 0; i < sizeof axes / sizeof axes[0]; i++) {
        int ax = axes[i];
        assert_int_equal(pmc_set_filter(b, ax, &f0), PMC_E_AXIS);
        assert_int_equal(pmc_get_filter(b, ax, &f), PMC_E_AXIS);
        assert_int_equal(pmc_load_trajectory(b, ax, &ok), PMC_E_AXIS);
        assert_int_equal(pmc_stop(b, ax, PMC_STOP_ABRUPT), PMC_E_AXIS);
        assert_int_equal(pmc_define_home(b, ax), PMC_E_AXIS);
        assert_int_equal(pmc_set_breakpoint(b, ax, 0, false), PMC_E_AXIS);
        assert_int_equal(pmc_set_position_error_limit(b, ax, 10, true), PMC_E_AXIS);
        assert_int_equal(pmc_read_position(b, ax, &i32), PMC_E_AXIS);
        assert_int_equal(pmc_read_desired_position(b, ax, &i32), PMC_E_AXIS);
        assert_int_equal(pmc_read_velocity(b, ax, &d), PMC_E_AXIS);
        assert_int_equal(pmc_read_desired_velocity(b, ax, &d), PMC_E_AXIS);
        assert_int_equal(pmc_read_integration_sum(b, ax, &i32), PMC_E_AXIS);
        assert_int_equal(pmc_read_output(b, ax, &d), PMC_E_AXIS);
        assert_int_equal(pmc_read_status(b, ax, &u8), PMC_E_AXIS);
        assert_int_equal(pmc_reset_status(b, ax, 0xFF), PMC_E_AXIS);
        pmc_sim_registers g;
        assert_int_equal(pmc_sim_read_registers(b, ax, &g), PMC_E_AXIS);
    }
    for (int ax = 0; ax < 3; ax++) {
        regs_into(&r, ax, &after);
        assert_memory_equal(&before[ax], &after, sizeof after);
    }
    assert_string_equal(pmc_strerror(PMC_E_AXIS), "no such axis on the PMC board");
    assert_non_null(strstr(pmc_strerror(PMC_E_NAN), "NaN"));

    /* The move goes on undisturbed and ends where it was sent. */
    rig_run(&r, 2.5);
    assert_true(status(&r, 0) & PMC_ST_TRAJECTORY_COMPLETE);
    assert_int_equal(regs(&r, 0).desired_position, ok.position);
    rig_free(&r);
}

/* --- reset --------------------------------------------------------------------- */

static void assert_power_on(const pmc_sim_registers *g)
{
    assert_int_equal(g->actual_position, 0);
    assert_int_equal(g->desired_position, 0);
    assert_int_equal(g->profile_position, 0);
    assert_int_equal(g->desired_velocity, 0);
    assert_int_equal(g->actual_velocity, 0);
    assert_int_equal(g->target_velocity, 0);
    assert_int_equal(g->acceleration, 0);
    assert_int_equal(g->target_position, 0);
    assert_int_equal(g->position_error, 0);
    assert_int_equal(g->integration_sum, 0);
    assert_int_equal(g->breakpoint, 0);
    assert_int_equal(g->error_limit, 32767);
    assert_false(g->stop_on_error);
    assert_int_equal(g->kp, 0);
    assert_int_equal(g->ki, 0);
    assert_int_equal(g->kd, 0);
    assert_int_equal(g->il, 0);
    assert_int_equal(g->ds, 1);
    assert_int_equal(g->dac, 0);
    /* As the LM628 reads after RESET: motor off, trajectory complete. */
    assert_int_equal(g->status, 0x84);
    assert_int_equal(g->interrupt_mask, 0);
    assert_int_equal(g->mode, PMC_MODE_POSITION);
    assert_int_equal(g->profile_phase, 0);
    assert_false(g->servo_on);
    assert_int_equal(g->samples, 0);
    assert_int_equal(g->derivative_term, 0);
    assert_int_equal(g->derivative_error, 0);
    assert_false(g->running);
    assert_false(g->stopping);
    assert_false(g->breakpoint_armed);
    assert_false(g->trajectory_loaded);
    assert_int_equal(g->loaded_acceleration, 0);
    assert_int_equal(g->loaded_velocity, 0);
    assert_int_equal(g->loaded_position, 0);
}

static void test_reset(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    pmc_sim_registers power_on[3], g, after;
    for (int ax = 0; ax < 3; ax++) {
        regs_into(&r, ax, &power_on[ax]);
        assert_power_on(&power_on[ax]);
    }
    /* Use every part of the chip. */
    const double tpm = ticks_per_m(&r);
    rig_configure(&r, true);
    pmc_trajectory t = {.mode = PMC_MODE_VELOCITY, .acceleration = 0.5 * tpm, .velocity = 0.3 * tpm};
    assert_int_equal(pmc_load_trajectory(r.board, 0, &t), PMC_OK);
    assert_int_equal(pmc_load_trajectory(r.board, 1, &t), PMC_OK);
    assert_int_equal(pmc_set_breakpoint(r.board, 0, 1000000, false), PMC_OK);
    assert_int_equal(pmc_start(r.board, 3u), PMC_OK);
    rig_run(&r, 1.0);
    assert_int_equal(pmc_define_home(r.board, 1), PMC_OK);
    assert_int_equal(pmc_stop(r.board, 1, (pmc_stop_kind)5), PMC_E_RANGE);
    rig_run(&r, 0.1);
    regs_into(&r, 0, &g);
    assert_true(g.servo_on && g.actual_position > 0 && g.kp > 0 && g.samples > 0);

    pmc_sim_reset(r.board);
    for (int ax = 0; ax < 3; ax++) {
        regs_into(&r, ax, &after);
        assert_power_on(&after);
        assert_memory_equal(&power_on[ax], &after, sizeof after);
        double u = 1.0;
        assert_int_equal(pmc_read_output(r.board, ax, &u), PMC_OK);
        assert_true(u == 0.0);
    }
    /* The amplifiers got 0 at once; the cart rolls out with the motors off. */
    rig_run(&r, 0.01);
    plant_robot_state s;
    plant_state(r.plant, 0, &s);
    for (int ax = 0; ax < 3; ax++)
        assert_true(s.motor_output[ax] == 0.0);
    assert_true(regs(&r, 0).actual_position != 0); /* counting from the reset */
    rig_free(&r);
}

/* A board that refuses the host's commands on one axis (a fault): every
   command to it fails with PMC_E_STATE and the command-error bit and changes
   nothing else, reports are answered, the other axes obey; released, it
   takes commands again. */
static void test_refuse_commands(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    rig_configure(&r, true);
    const double tpm = ticks_per_m(&r);
    pmc_trajectory t = {.mode = PMC_MODE_VELOCITY, .acceleration = 0.5 * tpm, .velocity = 0.3 * tpm};
    pmc_sim_refuse_commands(r.board, 1u << 1);
    pmc_sim_registers before;
    regs_into(&r, 1, &before);
    pmc_filter f = {.kp = 10, .derivative_interval = 256e-6};
    assert_int_equal(pmc_set_filter(r.board, 1, &f), PMC_E_STATE);
    assert_int_equal(pmc_load_trajectory(r.board, 1, &t), PMC_E_STATE);
    assert_int_equal(pmc_define_home(r.board, 1), PMC_E_STATE);
    assert_int_equal(pmc_stop(r.board, 1, PMC_STOP_ABRUPT), PMC_E_STATE);
    assert_int_equal(pmc_set_breakpoint(r.board, 1, 100, false), PMC_E_STATE);
    assert_int_equal(pmc_set_position_error_limit(r.board, 1, 100, false), PMC_E_STATE);
    assert_int_equal(pmc_set_index_position(r.board, 1), PMC_E_STATE);
    assert_int_equal(pmc_reset_status(r.board, 1, PMC_ST_COMMAND_ERROR), PMC_E_STATE);
    pmc_sim_registers g;
    regs_into(&r, 1, &g);
    assert_int_equal(g.status, before.status | PMC_ST_COMMAND_ERROR);
    assert_int_equal(g.kp, before.kp);
    int32_t pos;
    assert_int_equal(pmc_read_position(r.board, 1, &pos), PMC_OK);
    /* A start naming the refused axis is refused whole; the other axis alone runs. */
    assert_int_equal(pmc_load_trajectory(r.board, 0, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 3u), PMC_E_STATE);
    assert_false(regs(&r, 0).running);
    assert_int_equal(pmc_start(r.board, 1u), PMC_OK);
    rig_run(&r, 0.5);
    assert_true(regs(&r, 0).actual_position > 0);
    assert_false(regs(&r, 1).running);
    /* A reset keeps the wiring's fault; released, the axis takes commands. */
    pmc_sim_reset(r.board);
    assert_int_equal(pmc_set_filter(r.board, 1, &f), PMC_E_STATE);
    pmc_sim_refuse_commands(r.board, 0);
    assert_int_equal(pmc_set_filter(r.board, 1, &f), PMC_OK);
    assert_int_equal(regs(&r, 1).kp, 10);
    rig_free(&r);
}

/* --- stops, define home ------------------------------------------------------- */

/* Both drives at 0.3 m/s, straight ahead. */
static void cruise(rig *r)
{
    const double tpm = ticks_per_m(r);
    pmc_trajectory t = {.mode = PMC_MODE_VELOCITY, .acceleration = 0.5 * tpm, .velocity = 0.3 * tpm};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r->board, ax, &t), PMC_OK);
    assert_int_equal(pmc_start(r->board, 3u), PMC_OK);
    rig_run(r, 1.5);
}

static void test_stops(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    rig_configure(&r, true);
    cruise(&r);
    /* Velocity mode never completes by itself. */
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(status(&r, ax) & PMC_ST_TRAJECTORY_COMPLETE, 0);

    /* Smooth: down by A per sample; complete on the sample the speed is 0. */
    pmc_sim_registers g = regs(&r, 0);
    const int64_t V = g.desired_velocity, A = g.acceleration, n = (V + A - 1) / A;
    assert_int_equal(V, g.target_velocity);
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_stop(r.board, ax, PMC_STOP_SMOOTH), PMC_OK);
    for (int64_t k = 1; k <= n; k++) {
        for (int ax = 0; ax < 2; ax++)
            assert_int_equal(status(&r, ax) & PMC_ST_TRAJECTORY_COMPLETE, 0);
        rig_sample(&r);
        for (int ax = 0; ax < 2; ax++)
            assert_int_equal(regs(&r, ax).desired_velocity, k < n ? V - k * A : 0);
    }
    for (int ax = 0; ax < 2; ax++) {
        assert_true(status(&r, ax) & PMC_ST_TRAJECTORY_COMPLETE);
        assert_false(regs(&r, ax).running);
    }
    rig_run(&r, 0.5);

    /* Abrupt: the set-point freezes at once and the servo holds it. */
    cruise(&r);
    pmc_sim_registers g0[2];
    for (int ax = 0; ax < 2; ax++) {
        g0[ax] = regs(&r, ax);
        assert_true(g0[ax].desired_velocity > 0);
        assert_int_equal(pmc_stop(r.board, ax, PMC_STOP_ABRUPT), PMC_OK);
        assert_true(status(&r, ax) & PMC_ST_TRAJECTORY_COMPLETE);
        double v = 1.0;
        assert_int_equal(pmc_read_desired_velocity(r.board, ax, &v), PMC_OK);
        assert_true(v == 0.0);
    }
    rig_run(&r, 0.5);
    for (int ax = 0; ax < 2; ax++) {
        g = regs(&r, ax);
        assert_int_equal(g.desired_position, g0[ax].desired_position);
        assert_true(g.servo_on);
        /* The cart was stopped within a few centimetres (0.3 m/s, no ramp). */
        assert_true(abs(g.actual_position - g0[ax].actual_position) < (int32_t)(0.05 * ticks_per_m(&r)));
    }

    /* Motor off: output 0 at once, the set-point follows the motor. */
    cruise(&r);
    for (int ax = 0; ax < 2; ax++) {
        assert_int_equal(pmc_stop(r.board, ax, PMC_STOP_MOTOR_OFF), PMC_OK);
        double u = 1.0;
        assert_int_equal(pmc_read_output(r.board, ax, &u), PMC_OK);
        assert_true(u == 0.0);
        assert_true(status(&r, ax) & PMC_ST_MOTOR_OFF);
        assert_true(status(&r, ax) & PMC_ST_TRAJECTORY_COMPLETE);
    }
    rig_run(&r, 1.0); /* the shorted motors brake the cart to rest */
    for (int ax = 0; ax < 2; ax++) {
        g = regs(&r, ax);
        assert_false(g.servo_on);
        assert_int_equal(g.desired_position, g.actual_position);
        assert_int_equal(g.actual_velocity, 0);
    }

    /* Starting again takes the servo up where the motor stands, without a kick. */
    const double tpm = ticks_per_m(&r);
    pmc_trajectory hold = {.mode = PMC_MODE_POSITION, .acceleration = 0.5 * tpm,
                           .velocity = 0.3 * tpm, .position = 0, .relative = true};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r.board, ax, &hold), PMC_OK);
    assert_int_equal(pmc_start(r.board, 3u), PMC_OK);
    assert_int_equal(status(&r, 0) & PMC_ST_MOTOR_OFF, 0);
    rig_sample(&r);
    for (int ax = 0; ax < 2; ax++) {
        g = regs(&r, ax);
        assert_true(abs(g.position_error) <= 2);
        /* No more push than two ticks of error give through every term. */
        assert_true(abs(g.dac) <= 2 * (g.kp + g.ki + g.kd) / 16 + 1);
    }
    rig_free(&r);
}

static void test_define_home(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    rig_configure(&r, true);
    const double tpm = ticks_per_m(&r);
    pmc_trajectory t = {.mode = PMC_MODE_VELOCITY, .acceleration = 0.5 * tpm, .velocity = 0.2 * tpm};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r.board, ax, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 3u), PMC_OK);
    rig_run(&r, 1.0);
    pmc_sim_registers g0 = regs(&r, 0);
    assert_true(g0.actual_position > 1000);
    assert_int_equal(pmc_define_home(r.board, 0), PMC_OK);
    int32_t p = -1, dp = 0;
    assert_int_equal(pmc_read_position(r.board, 0, &p), PMC_OK);
    assert_int_equal(p, 0);
    /* The set-point moved with the origin: same error, same push. */
    assert_int_equal(pmc_read_desired_position(r.board, 0, &dp), PMC_OK);
    assert_int_equal(dp, g0.desired_position - g0.actual_position);
    rig_sample(&r);
    pmc_sim_registers g1 = regs(&r, 0);
    assert_true(abs(g1.position_error - g0.position_error) <= 3);
    assert_true(abs(g1.dac - g0.dac) <= 60);
    rig_free(&r);
}

/* The largest multiple of n at or below x. */
static int32_t floor_multiple(int32_t x, int32_t n)
{
    return (int32_t)(floor((double)x / n) * n);
}

/* Runs sample by sample until the axis's index bit rises; false after max_s. */
static bool run_to_index(rig *r, int axis, double max_s)
{
    int64_t n = llround(max_s / pmc_sample_period(r->board));
    for (int64_t k = 0; k < n; k++) {
        rig_sample(r);
        if (status(r, axis) & PMC_ST_INDEX)
            return true;
    }
    return false;
}

/*
 * The index pulse, once per motor turn (every encoder_ticks counts): after
 * SIP the next one latches the position it stands at, a multiple of the
 * turn here (no define-home), in either direction; without SIP nothing is
 * latched, and the register keeps its value until the next SIP.
 */
static void test_index_pulse(void **state)
{
    (void)state;
    pmc_sim_def bdef = sim_pmc_def_from_robot(&(world_pmc_def){.clock_hz = 8e6, .dac_bits = 12});
    bdef.index_period[0] = 2000; /* axis 1 has no index channel */
    rig r;
    rig_init_def(&r, false, &bdef);
    const int32_t turn = cart_type(&r)->drive_motor.encoder_ticks;
    assert_int_equal(turn, 2000); /* the period is one motor turn */
    rig_configure(&r, true);
    const double tpm = ticks_per_m(&r);
    pmc_trajectory t = {.mode = PMC_MODE_VELOCITY, .acceleration = 0.5 * tpm, .velocity = 0.2 * tpm};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r.board, ax, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 3u), PMC_OK);
    rig_run(&r, 1.0);
    /* Many turns went by, none latched. */
    assert_true(regs(&r, 0).actual_position > 3 * turn);
    assert_false(status(&r, 0) & PMC_ST_INDEX);
    int32_t idx = -1;
    assert_int_equal(pmc_read_index_position(r.board, 0, &idx), PMC_OK);
    assert_int_equal(idx, 0);

    /* Forward: the first multiple of the turn above the position at SIP. */
    int32_t at = 0, now = 0;
    assert_int_equal(pmc_read_position(r.board, 0, &at), PMC_OK);
    assert_int_equal(pmc_set_index_position(r.board, 0), PMC_OK);
    assert_true(regs(&r, 0).index_armed);
    assert_true(run_to_index(&r, 0, 0.5));
    assert_int_equal(pmc_read_position(r.board, 0, &now), PMC_OK);
    assert_int_equal(pmc_read_index_position(r.board, 0, &idx), PMC_OK);
    assert_int_equal(idx, floor_multiple(at, turn) + turn);
    assert_true(idx <= now && now - idx < 20); /* seen in the sample that got there */
    assert_false(regs(&r, 0).index_armed);
    /* Latched once: further pulses change nothing, the bit stays until reset. */
    rig_run(&r, 0.5);
    assert_int_equal(pmc_read_index_position(r.board, 0, &idx), PMC_OK);
    assert_int_equal(idx, floor_multiple(at, turn) + turn);
    assert_true(status(&r, 0) & PMC_ST_INDEX);
    assert_int_equal(pmc_reset_status(r.board, 0, PMC_ST_INDEX), PMC_OK);
    assert_false(status(&r, 0) & PMC_ST_INDEX);

    /* Backward: the first multiple below. */
    t.velocity = -0.2 * tpm;
    assert_int_equal(pmc_load_trajectory(r.board, 0, &t), PMC_OK);
    assert_int_equal(pmc_start(r.board, 1u), PMC_OK);
    rig_run(&r, 1.5);
    pmc_sim_registers g = regs(&r, 0);
    assert_true(g.actual_velocity < 0);
    assert_int_equal(pmc_read_position(r.board, 0, &at), PMC_OK);
    assert_int_equal(pmc_set_index_position(r.board, 0), PMC_OK);
    assert_true(run_to_index(&r, 0, 0.5));
    assert_int_equal(pmc_read_position(r.board, 0, &now), PMC_OK);
    assert_int_equal(pmc_read_index_position(r.board, 0, &idx), PMC_OK);
    assert_int_equal(idx, floor_multiple(at - 1, turn));
    assert_true(now <= idx && idx - now < 20);
    /* An axis without an index channel never latches. */
    assert_int_equal(pmc_set_index_position(r.board, 1), PMC_OK);
    rig_run(&r, 0.5);
    assert_false(status(&r, 1) & PMC_ST_INDEX);
    assert_int_equal(pmc_set_index_position(r.board, 7), PMC_E_AXIS);
    rig_free(&r);
}

/* --- determinism ----------------------------------------------------------------- */

static void script(rig *r, pmc_sim_registers out[3], plant_robot_state *s)
{
    const double tpm = ticks_per_m(r);
    rig_configure(r, true);
    pmc_trajectory a = {.mode = PMC_MODE_POSITION, .acceleration = 0.4 * tpm,
                        .velocity = 0.4 * tpm, .position = (int32_t)lround(0.5 * tpm)};
    pmc_trajectory b = {.mode = PMC_MODE_VELOCITY, .acceleration = 0.4 * tpm, .velocity = 0.2 * tpm};
    assert_int_equal(pmc_load_trajectory(r->board, 0, &a), PMC_OK);
    assert_int_equal(pmc_load_trajectory(r->board, 1, &b), PMC_OK);
    assert_int_equal(pmc_start(r->board, 3u), PMC_OK);
    rig_run(r, 1.5);
    for (int ax = 0; ax < 3; ax++)
        regs_into(r, ax, &out[ax]);
    plant_state(r->plant, 0, s);
}

static void test_deterministic(void **state)
{
    (void)state;
    rig r1, r2;
    pmc_sim_registers g1[3], g2[3];
    plant_robot_state s1, s2;
    rig_init(&r1, false);
    script(&r1, g1, &s1);
    rig_free(&r1);
    rig_init(&r2, false);
    script(&r2, g2, &s2);
    rig_free(&r2);
    assert_memory_equal(g1, g2, sizeof g1);
    assert_true(s1.x == s2.x && s1.y == s2.y && s1.yaw == s2.yaw);
    /* It turned: the right wheel ran slower than the left. */
    assert_true(g1[0].actual_position > g1[1].actual_position);
}

/* --- snapshots ------------------------------------------------------------ */

/* Registers of the three axes at one sample, with the status bytes. */
typedef struct sample_regs {
    pmc_sim_registers g[3];
} sample_regs;

/* n samples on, recording every register after each. */
static void record_samples(rig *r, int64_t n, sample_regs *out)
{
    for (int64_t k = 0; k < n; k++) {
        rig_sample(r);
        for (int ax = 0; ax < 3; ax++)
            regs_into(r, ax, &out[k].g[ax]);
    }
}

/*
 * A 1 m trapezoid saved in its ramp up, 0.8 s in: from the board's, the
 * plant's and the glue's state put back (into the same rig, and into a
 * fresh one whose board keeps its own io to its own plant), the rest of the
 * move gives the same registers at every sample, breakpoint and trajectory
 * complete included, and the same cart.
 */
static void test_snapshot_mid_move(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, false);
    rig_configure(&r, true);
    const double T = pmc_sample_period(r.board), tpm = ticks_per_m(&r);
    const int32_t target = (int32_t)lround(1.0 * tpm);
    pmc_trajectory t = {.mode = PMC_MODE_POSITION, .acceleration = 0.5 * tpm,
                        .velocity = 0.5 * tpm, .position = target};
    for (int ax = 0; ax < 2; ax++)
        assert_int_equal(pmc_load_trajectory(r.board, ax, &t), PMC_OK);
    assert_int_equal(pmc_set_breakpoint(r.board, 0, target / 2, false), PMC_OK);
    assert_int_equal(pmc_start(r.board, 3u), PMC_OK);
    rig_run(&r, 0.5);
    assert_int_equal(pmc_set_breakpoint(r.board, 1, -target / 4, true), PMC_OK);
    rig_run(&r, 0.3);
    const pmc_sim_registers g = regs(&r, 0);
    assert_int_equal(g.profile_phase, 1);
    assert_true(g.breakpoint_armed);

    /* The scheduler's part (the glue's encoder history, its counters) is
       the test's to keep. */
    pmc_sim_snapshot *bs = pmc_sim_save(r.board);
    plant_snapshot *ps = plant_save(r.plant);
    assert_non_null(bs);
    assert_non_null(ps);
    const sim_pmc_link link = r.link;
    const int64_t samples = r.samples, steps = r.steps;

    const int64_t n = (int64_t)(2.5 / T);
    sample_regs *rec[3];
    for (int b = 0; b < 3; b++) {
        rec[b] = calloc((size_t)n, sizeof *rec[b]);
        assert_non_null(rec[b]);
    }
    record_samples(&r, n, rec[0]);
    plant_robot_state end0;
    plant_state(r.plant, 0, &end0);

    char err[256] = "";
    assert_int_equal(pmc_sim_restore(r.board, bs, err, sizeof err), 0);
    assert_int_equal(plant_restore(r.plant, ps, err, sizeof err), 0);
    r.link.time = link.time;
    memcpy(r.link.track, link.track, sizeof r.link.track);
    r.samples = samples;
    r.steps = steps;
    pmc_sim_registers back;
    regs_into(&r, 0, &back);
    assert_true(back.samples == g.samples && back.actual_position == g.actual_position);
    record_samples(&r, n, rec[1]);

    rig r2;
    rig_init(&r2, false);
    assert_int_equal(pmc_sim_restore(r2.board, bs, err, sizeof err), 0);
    assert_int_equal(plant_restore(r2.plant, ps, err, sizeof err), 0);
    r2.link.time = link.time;
    memcpy(r2.link.track, link.track, sizeof r2.link.track);
    r2.samples = samples;
    r2.steps = steps;
    record_samples(&r2, n, rec[2]);
    plant_robot_state end1, end2;
    plant_state(r.plant, 0, &end1);
    plant_state(r2.plant, 0, &end2);

    bool bp_rose = false, tc_rose = false;
    for (int64_t k = 0; k < n; k++) {
        assert_memory_equal(&rec[0][k], &rec[1][k], sizeof rec[0][k]);
        assert_memory_equal(&rec[0][k], &rec[2][k], sizeof rec[0][k]);
        bp_rose |= (rec[0][k].g[1].status & PMC_ST_BREAKPOINT) != 0;
        tc_rose |= (rec[0][k].g[0].status & PMC_ST_TRAJECTORY_COMPLETE) != 0;
    }
    assert_memory_equal(&end0, &end1, sizeof end0);
    assert_memory_equal(&end0, &end2, sizeof end0);
    /* The branch held the rest of the move: both events, the cart at 1 m. */
    assert_true(bp_rose && tc_rose);
    assert_true(fabs(end0.x - 1.0) < 0.02);
    free(rec[0]);
    free(rec[1]);
    free(rec[2]);
    pmc_sim_snapshot_free(bs);
    plant_snapshot_free(ps);
    rig_free(&r2);
    rig_free(&r);
}

/* A snapshot fits a board of the same definition only; refused, the board
   is left as it was. */
static void test_snapshot_refused(void **state)
{
    (void)state;
    pmc_sim_def d12 = pmc_sim_default_def(), d8 = d12, two = d12, index = d12;
    d8.dac_bits = 8;
    two.axes = 2;
    index.index_period[2] = 120000;
    pmc_board *a = pmc_sim_create(&d12, NULL);
    assert_non_null(a);
    assert_int_equal(pmc_set_position_error_limit(a, 0, 1234, true), PMC_OK);
    pmc_sim_sample(a);
    pmc_sim_snapshot *snap = pmc_sim_save(a);
    assert_non_null(snap);
    const pmc_sim_def *others[] = {&d8, &two, &index};
    char err[256] = "";
    for (int i = 0; i < 3; i++) {
        pmc_board *b = pmc_sim_create(others[i], NULL);
        assert_non_null(b);
        pmc_sim_registers before, after;
        memset(&before, 0, sizeof before);
        memset(&after, 0, sizeof after);
        assert_int_equal(pmc_sim_read_registers(b, 0, &before), PMC_OK);
        assert_int_equal(pmc_sim_restore(b, snap, err, sizeof err), -1);
        print_message("%s\n", err);
        assert_non_null(strstr(err, "PMC snapshot: of a board of 3 axes, clock 8e+06 Hz, "
                                    "12-bit DAC, index periods 0 0 0 0, this board has "));
        assert_int_equal(pmc_sim_read_registers(b, 0, &after), PMC_OK);
        assert_memory_equal(&before, &after, sizeof before);
        pmc_sim_destroy(b);
    }
    /* The same definition takes it. */
    pmc_board *b = pmc_sim_create(&d12, NULL);
    assert_int_equal(pmc_sim_restore(b, snap, err, sizeof err), 0);
    pmc_sim_registers g;
    assert_int_equal(pmc_sim_read_registers(b, 0, &g), PMC_OK);
    assert_true(g.error_limit == 1234 && g.stop_on_error && g.samples == 1);
    pmc_sim_destroy(b);
    pmc_sim_destroy(a);
    pmc_sim_snapshot_free(snap);
    pmc_sim_snapshot_free(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_conversions),
        cmocka_unit_test(test_filter_arithmetic),
        cmocka_unit_test(test_position_trapezoid),
        cmocka_unit_test(test_velocity_mode),
        cmocka_unit_test(test_blocked_axis),
        cmocka_unit_test(test_bad_parameters),
        cmocka_unit_test(test_reset),
        cmocka_unit_test(test_stops),
        cmocka_unit_test(test_define_home),
        cmocka_unit_test(test_index_pulse),
        cmocka_unit_test(test_refuse_commands),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_snapshot_mid_move),
        cmocka_unit_test(test_snapshot_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
