/*
 * test_sim.c - the simulation instance through its public API: the clock,
 * robots, ground truth, sensors (readings, callbacks, run-time mounting),
 * controllers with their rate and latency, writers, and bad input.
 *
 * The room (tests/fixtures/api_world.yaml): a wall whose face is x = 6 m,
 * the cart at the origin heading +x with a transducer and an exact range
 * finder on its nose at x = 0.8 m, so both read 5.2 m at the start.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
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

static void test_clock(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    assert_int_equal(sim_robot_count(s), 1);
    assert_int_equal(sim_robot_find(s, "cart"), 0);
    assert_int_equal(sim_robot_find(s, "ghost"), -1);
    assert_true(isinf(sim_duration(s)));
    assert_float_equal(sim_physics_dt(s), 0.001, 1e-15);
    assert_int_equal(sim_step(s), SIM_OK);
    assert_float_equal(sim_time(s), 0.001, 1e-12);
    assert_int_equal(sim_advance_to(s, 0.5), SIM_OK);
    assert_float_equal(sim_time(s), 0.5, 1e-12);
    /* The past is no target. */
    assert_int_equal(sim_advance_to(s, 0.2), SIM_OK);
    assert_float_equal(sim_time(s), 0.5, 1e-12);
    assert_int_equal(sim_advance_to(s, NAN), SIM_E_ARG);
    /* An idle cart stays where it was put. */
    sim_truth tr;
    assert_int_equal(sim_robot_truth(s, 0, &tr), SIM_OK);
    assert_float_equal(tr.state.x, 0.0, 1e-3);
    assert_float_equal(tr.state.y, 0.0, 1e-3);
    assert_int_equal(sim_robot_truth(s, 1, &tr), SIM_E_ARG);
    sim_destroy(s);
    world_free(&w);
}

/* The ideal range finder reads the wall's distance; the callback sees each
   of its readings: 10 Hz from t = 0 gives 11 in 1 s. */
typedef struct counter {
    int robot, sensor, n;
    double last;
} counter;

static void count_reading(void *ctx, sim_instance *s, const sensors_reading *r)
{
    (void)s;
    counter *c = ctx;
    if (r->robot == c->robot && r->sensor == c->sensor) {
        c->n++;
        c->last = r->range;
    }
}

static void test_sensors(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    int k = sim_sensor_find(s, 0, "front_range");
    assert_true(k >= 0);
    assert_int_equal(sim_sensor_find(s, 0, "radar"), -1);
    assert_null(sim_sensor_reading(s, 0, 99));
    counter c = {.robot = 0, .sensor = k};
    assert_true(sim_add_sensor_callback(s, count_reading, &c) >= 0);
    assert_int_equal(sim_advance_to(s, 1.0), SIM_OK);
    assert_int_equal(c.n, 11);
    const sensors_reading *r = sim_sensor_reading(s, 0, k);
    assert_non_null(r);
    assert_float_equal(r->range, 6.0 - 0.8, 2e-3);
    assert_float_equal(c.last, r->range, 0);

    /* Off: no more readings, the last one keeps its time stamp. */
    assert_int_equal(sim_sensor_enable(s, 0, k, false), SIM_OK);
    assert_int_equal(sim_advance_to(s, 1.5), SIM_OK);
    assert_int_equal(c.n, 11);
    assert_float_equal(sim_sensor_reading(s, 0, k)->t, 1.0, 1e-9);
    assert_int_equal(sim_sensor_enable(s, 0, k, true), SIM_OK);
    assert_int_equal(sim_advance_to(s, 2.0), SIM_OK);
    assert_int_equal(c.n, 16);

    /* A range finder mounted at run time, looking left from the origin:
       nothing within 10 m there. One looking ahead from x = 0.3 m reads
       5.7 m. */
    const world_robot_type *t = &w.types[w.robots[0].type];
    world_sensor_def d = t->sensors[k];
    snprintf(d.name, sizeof d.name, "mounted");
    d.x = 0.3;
    int m = -1;
    char err[512];
    assert_int_equal(sim_sensor_mount(s, 0, &d, &m, err, sizeof err), SIM_OK);
    assert_int_equal(m, sim_sensor_count(s, 0) - 1);
    assert_int_equal(sim_sensor_find(s, 0, "mounted"), m);
    assert_int_equal(sim_advance_to(s, 2.5), SIM_OK);
    assert_float_equal(sim_sensor_reading(s, 0, m)->range, 5.7, 2e-3);
    assert_int_equal(sim_sensor_unmount(s, 0, m), SIM_OK);
    assert_null(sim_sensor_reading(s, 0, m));
    d.u.laser.max_range = NAN;
    assert_int_equal(sim_sensor_mount(s, 0, &d, &m, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "max_range"));
    sim_destroy(s);
    world_free(&w);
}

static void test_place(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    char err[512];
    assert_int_equal(sim_robot_place(s, 0, -3.5, 4.5, 0, err, sizeof err), SIM_E_STATE);
    assert_non_null(strstr(err, "box"));
    assert_int_equal(sim_robot_place(s, 0, 19.9, 0, 0, err, sizeof err), SIM_E_STATE);
    assert_non_null(strstr(err, "floor"));
    assert_int_equal(sim_robot_place(s, 0, NAN, 0, 0, err, sizeof err), SIM_E_ARG);
    assert_int_equal(sim_robot_place(s, 3, 0, 0, 0, err, sizeof err), SIM_E_ARG);
    assert_int_equal(sim_robot_place(s, 0, 2.0, -1.0, M_PI / 2, err, sizeof err), SIM_OK);
    assert_int_equal(sim_advance_to(s, 0.3), SIM_OK);
    sim_truth tr;
    sim_robot_truth(s, 0, &tr);
    assert_float_equal(tr.state.x, 2.0, 2e-3);
    assert_float_equal(tr.state.y, -1.0, 2e-3);
    assert_float_equal(tr.state.yaw, M_PI / 2, 2e-3);
    /* Heading +y from (2, -1): the range finder sees nothing within 10 m. */
    int k = sim_sensor_find(s, 0, "front_range");
    assert_true(isnan(sim_sensor_reading(s, 0, k)->range));
    sim_destroy(s);
    world_free(&w);
}

/* --- controllers ------------------------------------------------------------ */

/* Drives ahead at speed and stops smoothly once the transducer reads less
   than `stop_at`: the MARIE paper's sensor-based stop, in miniature. */
typedef struct stopper {
    double speed, stop_at;
    int sonar;
    bool started, stopped;
    int ticks;
    double first_tick, last_now;
} stopper;

static int stopper_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                        size_t errlen)
{
    stopper *c = ctx;
    vcart *vc = sim_robot_vcart(s, in->robot);
    if (!c->ticks++)
        c->first_tick = in->tick;
    c->last_now = in->now;
    if (!c->started) {
        vcart_bicycle_segment seg = {.length = 20, .velocity = c->speed, .acceleration = 0.5};
        c->started = true;
        return vcart_bicycle(vc, &seg, err, errlen) == VCART_OK ? 0 : -1;
    }
    const sensors_reading *r = in->readings[c->sonar];
    if (!c->stopped && r && r->t >= 0 && r->range < c->stop_at) {
        c->stopped = true;
        return vcart_stop(vc, 0.5, err, errlen) == VCART_OK ? 0 : -1;
    }
    return 0;
}

/* Where the cart comes to rest with a controller of the given latency. */
static double rest_x(const world_db *w, double latency, stopper *c)
{
    sim_instance *s = make(w);
    *c = (stopper){.speed = 0.5, .stop_at = 2.0, .sonar = sim_sensor_find(s, 0, "sonar")};
    assert_true(c->sonar >= 0);
    sim_controller_def d = sim_controller_default_def();
    d.name = "stopper";
    d.robot = 0;
    d.rate = 20;
    d.latency = latency;
    d.step = stopper_step;
    d.ctx = c;
    char err[512];
    assert_int_equal(sim_add_controller(s, &d, NULL, err, sizeof err), SIM_OK);
    assert_int_equal(sim_advance_to(s, 14.0), SIM_OK);
    sim_truth tr;
    sim_robot_truth(s, 0, &tr);
    assert_true(c->stopped);
    assert_float_equal(tr.state.v, 0.0, 1e-3);
    sim_destroy(s);
    return tr.state.x;
}

/*
 * The stop comes from the same sonar reading in both runs; 100 ms more
 * latency lets the cart run on at 0.5 m/s for 0.1 s before it brakes the
 * same way: it rests 0.05 m further on, 0.05 m closer to the wall.
 */
static void test_latency(void **state)
{
    (void)state;
    world_db w = load_world();
    stopper c0, c1;
    double x0 = rest_x(&w, 0.0, &c0), x1 = rest_x(&w, 0.1, &c1);
    print_message("rest at x = %.4f m (no latency), %.4f m (100 ms): %.4f m closer\n", x0, x1,
                  x1 - x0);
    assert_float_equal(x1 - x0, 0.05, 0.01);
    /* Ticks at 20 Hz from 0; runs 100 ms after them. */
    assert_float_equal(c0.first_tick, 0.0, 0);
    assert_float_equal(c1.last_now - 0.1, floor((c1.last_now - 0.1) * 20 + 0.5) / 20, 1e-9);
    /* The wall is 6 m away and the nose 0.8 m ahead of the origin. */
    assert_true(x1 + 0.8 < 6.0);
    world_free(&w);
}

static int nop_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                    size_t errlen)
{
    (void)ctx;
    (void)s;
    (void)in;
    (void)err;
    (void)errlen;
    return 0;
}

static int failing_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                        size_t errlen)
{
    (void)ctx;
    (void)s;
    if (in->tick >= 0.25) {
        snprintf(err, errlen, "gave up");
        return -1;
    }
    return 0;
}

static void test_bad_input(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = NULL;
    char err[512];
    sim_def d = sim_default_def();
    d.physics_rate = NAN;
    assert_int_equal(sim_create(&w, NULL, &d, &s, err, sizeof err), SIM_E_ARG);
    assert_null(s);
    assert_non_null(strstr(err, "physics_rate"));
    assert_int_equal(sim_create(NULL, NULL, NULL, &s, err, sizeof err), SIM_E_ARG);
    s = make(&w);

    sim_controller_def c = sim_controller_default_def();
    c.step = nop_step;
    c.robot = 4;
    assert_int_equal(sim_add_controller(s, &c, NULL, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "robot 4"));
    c.robot = 0;
    c.rate = 0;
    assert_int_equal(sim_add_controller(s, &c, NULL, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "rate"));
    c.rate = NAN;
    assert_int_equal(sim_add_controller(s, &c, NULL, err, sizeof err), SIM_E_ARG);
    c.rate = 10;
    c.latency = -1;
    assert_int_equal(sim_add_controller(s, &c, NULL, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "latency"));
    c.latency = 0;
    c.step = NULL;
    assert_int_equal(sim_add_controller(s, &c, NULL, err, sizeof err), SIM_E_ARG);
    assert_int_equal(sim_sensor_enable(s, 0, 77, false), SIM_E_ARG);
    assert_int_equal(sim_sensor_enable(s, -1, 0, false), SIM_E_ARG);
    assert_int_equal(sim_robot_detach_vcart(s, 9), SIM_E_ARG);
    assert_null(sim_robot_vcart(s, 9));
    assert_null(sim_robot_pmc(s, -1));

    /* A controller that fails stops the instance, with its words. */
    c.step = failing_step;
    c.name = "quitter";
    int id = -1;
    assert_int_equal(sim_add_controller(s, &c, &id, err, sizeof err), SIM_OK);
    assert_int_equal(sim_advance_to(s, 1.0), SIM_E_RUNTIME);
    assert_non_null(strstr(sim_error(s), "quitter"));
    assert_non_null(strstr(sim_error(s), "gave up"));
    assert_float_equal(sim_time(s), 0.3, 1e-9);
    /* And stays stopped. */
    assert_int_equal(sim_step(s), SIM_E_RUNTIME);
    sim_destroy(s);
    world_free(&w);
}

/* With the virtual cart detached, the board alone drives: both rear axes
   in velocity mode at 4000 ticks/s for 1 s. */
static void test_detached(void **state)
{
    (void)state;
    world_db w = load_world();
    sim_instance *s = make(&w);
    assert_non_null(sim_robot_vcart(s, 0));
    assert_int_equal(sim_robot_detach_vcart(s, 0), SIM_OK);
    assert_null(sim_robot_vcart(s, 0));
    pmc_board *b = sim_robot_pmc(s, 0);
    assert_non_null(b);
    pmc_trajectory tj = {.mode = PMC_MODE_VELOCITY, .acceleration = 40000, .velocity = 4000};
    assert_int_equal(pmc_load_trajectory(b, 0, &tj), PMC_OK);
    assert_int_equal(pmc_load_trajectory(b, 1, &tj), PMC_OK);
    assert_int_equal(pmc_start(b, 0x3), PMC_OK);
    assert_int_equal(sim_advance_to(s, 0.5), SIM_OK);
    sim_truth t0, t1;
    sim_robot_truth(s, 0, &t0);
    assert_int_equal(sim_advance_to(s, 1.0), SIM_OK);
    sim_robot_truth(s, 0, &t1);
    /* The profile ramps to 4000 ticks/s in 0.1 s: 4000 (1 - 0.05) counts by
       t = 1 s. 4000 ticks/s of 2000 per motor turn through 16:1 on 0.1 m
       wheels is 2/16 turn/s, 0.0785 m/s, on average over half a second (at
       a count a sample the speed of one step hunts about it). */
    int32_t count[2];
    pmc_read_position(b, 0, &count[0]);
    pmc_read_position(b, 1, &count[1]);
    assert_int_equal(count[0], count[1]);
    assert_true(abs(count[0] - 3800) <= 20);
    double v = 4000.0 / 2000.0 / 16.0 * 2 * M_PI * 0.1;
    assert_float_equal((t1.state.x - t0.state.x) / 0.5, v, 0.03 * v);
    assert_float_equal(t1.state.y, 0.0, 1e-3);
    sim_destroy(s);
    world_free(&w);
}

/* --- writers and determinism ------------------------------------------------ */

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    if (b) {
        b[n] = '\0';
        *len = (size_t)n;
    }
    return b;
}

/* Runs the stopper with a log and events into dir; returns sim's status. */
static void run_logged(const world_db *w, const char *dir)
{
    sim_instance *s = make(w);
    stopper c = {.speed = 0.5, .stop_at = 2.0, .sonar = sim_sensor_find(s, 0, "sonar")};
    sim_controller_def d = sim_controller_default_def();
    d.robot = 0;
    d.rate = 20;
    d.latency = 0.05;
    d.step = stopper_step;
    d.ctx = &c;
    char err[512], path[512];
    assert_int_equal(sim_add_controller(s, &d, NULL, err, sizeof err), SIM_OK);
    snprintf(path, sizeof path, "%s/log.csv", dir);
    sim_writer *log = sim_writer_log(path, 50, err, sizeof err);
    snprintf(path, sizeof path, "%s/events.csv", dir);
    sim_writer *ev = sim_writer_events(path, err, sizeof err);
    assert_non_null(log);
    assert_non_null(ev);
    assert_int_equal(sim_attach_writer(s, ev, err, sizeof err), SIM_OK);
    assert_int_equal(sim_attach_writer(s, log, err, sizeof err), SIM_OK);
    assert_int_equal(sim_attach_writer(s, log, err, sizeof err), SIM_E_STATE);
    assert_int_equal(sim_advance_to(s, 6.0), SIM_OK);
    sim_log_event(s, 0, "note", "a line of the caller's own");
    assert_int_equal(sim_writer_close(log, err, sizeof err), SIM_OK);
    assert_int_equal(sim_writer_close(ev, err, sizeof err), SIM_OK);
    sim_writer_destroy(log);
    sim_writer_destroy(ev);
    sim_destroy(s);
}

static void test_deterministic(void **state)
{
    (void)state;
    world_db w = load_world();
    char a[] = "/tmp/marie_sim_aXXXXXX", b[] = "/tmp/marie_sim_bXXXXXX";
    assert_non_null(mkdtemp(a));
    assert_non_null(mkdtemp(b));
    run_logged(&w, a);
    run_logged(&w, b);
    const char *files[] = {"log.csv", "events.csv"};
    for (int i = 0; i < 2; i++) {
        char pa[512], pb[512];
        snprintf(pa, sizeof pa, "%s/%s", a, files[i]);
        snprintf(pb, sizeof pb, "%s/%s", b, files[i]);
        size_t na = 0, nb = 0;
        char *x = slurp(pa, &na), *y = slurp(pb, &nb);
        assert_non_null(x);
        assert_non_null(y);
        assert_int_equal(na, nb);
        assert_memory_equal(x, y, na);
        int lines = 0;
        for (size_t k = 0; k < na; k++)
            lines += x[k] == '\n';
        if (i == 0) {
            /* A row every 20 ms from 0 to 6 s, and the header. */
            assert_int_equal(lines, 301 + 1);
        } else {
            assert_int_equal(lines, 2);
            assert_non_null(strstr(x, "6.000000,cart,note,a line of the caller's own\n"));
        }
        free(x);
        free(y);
        unlink(pa);
        unlink(pb);
    }
    rmdir(a);
    rmdir(b);
    world_free(&w);
}


/* The lines of a log after its header whose time is above t0. */
static char *rows_after(const char *text, double t0)
{
    const char *p = strchr(text, '\n');
    size_t cap = strlen(text) + 1, n = 0;
    char *out = malloc(cap);
    assert_non_null(out);
    out[0] = '\0';
    while (p && *++p) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) + 1 : strlen(p);
        if (atof(p) > t0 + 1e-9) {
            memcpy(out + n, p, len);
            n += len;
            out[n] = '\0';
        }
        p = e;
    }
    return out;
}

static sim_instance *stopper_instance(const world_db *w, stopper *c)
{
    sim_instance *s = make(w);
    *c = (stopper){.speed = 0.5, .stop_at = 2.0, .sonar = sim_sensor_find(s, 0, "sonar")};
    sim_controller_def d = sim_controller_default_def();
    d.robot = 0;
    d.rate = 20;
    d.latency = 0.075; /* two runs pending at any time */
    d.step = stopper_step;
    d.ctx = c;
    char err[512];
    assert_int_equal(sim_add_controller(s, &d, NULL, err, sizeof err), SIM_OK);
    return s;
}

static sim_writer *log_into(sim_instance *s, const char *path)
{
    char err[512];
    sim_writer *wr = sim_writer_log(path, 50, err, sizeof err);
    assert_non_null(wr);
    assert_int_equal(sim_attach_writer(s, wr, err, sizeof err), SIM_OK);
    return wr;
}

static void close_log(sim_writer *wr)
{
    char err[512];
    assert_int_equal(sim_writer_close(wr, err, sizeof err), SIM_OK);
    sim_writer_destroy(wr);
}

/*
 * A run saved at 3 s, taken on to 5 s, put back to 3 s and taken to 10 s
 * logs from 3 s on what a run that never stopped logs: the controller's
 * pending runs, the cart, the board, the plant and the sonar's noise all
 * come back. (The controller's own data is its own: the test keeps a copy.)
 */
static void test_snapshot(void **state)
{
    (void)state;
    world_db w = load_world();
    char dir[] = "/tmp/marie_snapXXXXXX", a[600], b[600], c[600], err[512];
    assert_non_null(mkdtemp(dir));
    snprintf(a, sizeof a, "%s/whole.csv", dir);
    snprintf(b, sizeof b, "%s/first.csv", dir);
    snprintf(c, sizeof c, "%s/branch.csv", dir);

    stopper ca;
    sim_instance *s = stopper_instance(&w, &ca);
    sim_writer *wa = log_into(s, a);
    assert_int_equal(sim_advance_to(s, 10.0), SIM_OK);
    assert_true(ca.stopped);
    close_log(wa);
    sim_destroy(s);

    stopper cb;
    s = stopper_instance(&w, &cb);
    sim_writer *wb = log_into(s, b);
    assert_int_equal(sim_advance_to(s, 3.0), SIM_OK);
    sim_snapshot *snap = NULL;
    assert_int_equal(sim_save(s, &snap, err, sizeof err), SIM_OK);
    stopper kept = cb;
    assert_int_equal(sim_advance_to(s, 5.0), SIM_OK);
    close_log(wb);
    assert_int_equal(sim_restore(s, snap, err, sizeof err), SIM_OK);
    assert_float_equal(sim_time(s), 3.0, 1e-12);
    cb = kept;
    sim_writer *wc = log_into(s, c);
    assert_int_equal(sim_advance_to(s, 10.0), SIM_OK);
    assert_true(cb.stopped);
    close_log(wc);

    size_t na, nc;
    char *whole = slurp(a, &na), *branch = slurp(c, &nc);
    assert_non_null(whole);
    assert_non_null(branch);
    char *tail = rows_after(whole, 3.0), *mine = rows_after(branch, 3.0);
    assert_true(strlen(tail) > 1000);
    assert_string_equal(mine, tail);
    free(tail);
    free(mine);
    free(whole);
    free(branch);

    /* Another instance with other controllers refuses it. */
    sim_instance *o = make(&w);
    assert_int_equal(sim_restore(o, snap, err, sizeof err), SIM_E_ARG);
    assert_non_null(strstr(err, "controllers"));
    sim_destroy(o);
    sim_snapshot_free(snap);
    sim_destroy(s);
    unlink(a);
    unlink(b);
    unlink(c);
    rmdir(dir);
    world_free(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clock),         cmocka_unit_test(test_sensors),
        cmocka_unit_test(test_place),         cmocka_unit_test(test_latency),
        cmocka_unit_test(test_bad_input),     cmocka_unit_test(test_detached),
        cmocka_unit_test(test_deterministic), cmocka_unit_test(test_snapshot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
