/*
 * test_vcart.c - the virtual cart driving the real ODE plant of one MARIE
 * cart through the simulated PMC board: circles, straight stops, replaced
 * segments, wheelchair against bicycle, the singularity, bumpers, following
 * errors, refused commands, and dead reckoning against a plant whose wheels
 * are not what the control model believes, and runs branched from a
 * snapshot of plant, board and cart.
 *
 * The loop is the scheduler's: at each instant the physics step due, the
 * bumper inputs, the servo sample every 2048 / f_clk, and the control cycle
 * every 1 / control_rate, on one integer clock.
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
#include "vcart.h"

/* --- assertions on numbers, saying what they saw ---------------------------- */

#define assert_near(a, b, eps) near_((a), (b), (eps), #a, __FILE__, __LINE__)
#define assert_below(a, b) below_((a), (b), #a, __FILE__, __LINE__)

static void near_(double a, double b, double eps, const char *what, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%s = %.9g, expected %.9g within %g\n", what, a, b, eps);
        _fail(file, line);
    }
}

static void below_(double a, double b, const char *what, const char *file, int line)
{
    if (!(a < b)) {
        print_error("%s = %.9g, expected below %.9g\n", what, a, b);
        _fail(file, line);
    }
}

/* --- a world with one cart, and the scheduler's loop ----------------------- */

typedef struct rig rig;
typedef void (*cycle_hook)(rig *r, void *ctx);

struct rig {
    world_db world;
    plant_world *plant;
    sim_pmc_link link;
    pmc_board *board;
    vcart *vc;
    vcart_def def;
    int64_t t;                 /* ns, the present instant */
    int64_t dt_ns, pmc_ns, vc_ns;
    int64_t next_phys, next_pmc, next_vc;
    bool bumpers_wired;        /* feed the plant's bumpers to the cart */
    cycle_hook hook;           /* called after every control cycle */
    void *hook_ctx;
};

/* Options of a rig. */
typedef struct rig_opts {
    bool wall;                 /* a wall whose face is 0.2 m ahead of the bumper */
    double friction;           /* floor friction (0 = 1.0, high) */
    plant_override ov;     /* the plant's deliberate discrepancies */
    bool use_ov;
    bool no_board_limit;       /* leave the LM628's own error limit at power-on */
    bool ackermann;            /* the driven knuckle at its own Ackermann angle */
} rig_opts;

static void rig_init(rig *r, const rig_opts *o)
{
    memset(r, 0, sizeof *r);
    /* The wall face is 0.2 m ahead of the bumper (front of the outline at x = 0.8 m). */
    test_flat_world(&r->world, "vcart-test", o->friction > 0.0 ? o->friction : 1.0,
                    (world_vec2){-10.0, -10.0}, (world_vec2){20.0, 10.0}, o->wall);
    char err[256] = "";
    plant_def pdef = plant_default_def();
    if (o->use_ov)
        pdef.overrides = &o->ov;
    r->plant = plant_create(&r->world, &pdef, err, sizeof err);
    if (!r->plant)
        fail_msg("plant: %s", err);
    r->link = (sim_pmc_link){.plant = r->plant, .robot = 0};
    pmc_sim_io io = sim_pmc_plant_io(&r->link);
    pmc_sim_def bdef = sim_pmc_def_from_type(&r->world.types[0]);
    r->board = pmc_sim_create(&bdef, &io);
    assert_non_null(r->board);
    sim_vcart_def_from_type(&r->def, &r->world.types[0]);
    if (o->no_board_limit)
        r->def.board_error_limit = 0;
    if (o->ackermann)
        r->def.steer_law = VCART_STEER_ACKERMANN;
    r->vc = vcart_create(&r->def, r->board, err, sizeof err);
    if (!r->vc)
        fail_msg("vcart: %s", err);
    r->dt_ns = llround(pdef.dt * 1e9);
    r->pmc_ns = llround(pmc_sample_period(r->board) * 1e9);
    r->vc_ns = llround(vcart_period(r->vc) * 1e9);
    r->bumpers_wired = true;
}

static void rig_free(rig *r)
{
    vcart_destroy(r->vc);
    pmc_sim_destroy(r->board);
    plant_destroy(r->plant);
    world_free(&r->world);
}

static int64_t min3(int64_t a, int64_t b, int64_t c)
{
    int64_t m = a < b ? a : b;
    return m < c ? m : c;
}

static plant_robot_state truth(const rig *r)
{
    plant_robot_state s;
    plant_state(r->plant, 0, &s);
    return s;
}

/* Runs the instants up to t + seconds. */
static void rig_run(rig *r, double seconds)
{
    char err[256] = "";
    const int64_t end = r->t + llround(seconds * 1e9);
    for (;;) {
        const int64_t t = min3(r->next_phys + r->dt_ns, r->next_pmc, r->next_vc);
        if (t > end)
            break;
        r->t = t;
        if (t == r->next_phys + r->dt_ns) {
            if (plant_step(r->plant, err, sizeof err))
                fail_msg("plant: %s", err);
            r->next_phys = t;
            if (r->bumpers_wired) {
                plant_robot_state s = truth(r);
                unsigned mask = 0;
                for (int z = 0; z < WORLD_ZONES; z++)
                    mask |= s.bumper[z] ? 1u << z : 0u;
                int rc = vcart_set_bumpers(r->vc, t * 1e-9, mask, err, sizeof err);
                if (rc < 0)
                    fail_msg("bumpers: %s", err);
            }
        }
        if (t == r->next_pmc) {
            pmc_sim_sample(r->board);
            r->next_pmc += r->pmc_ns;
        }
        if (t == r->next_vc) {
            int rc = vcart_cycle(r->vc, t * 1e-9, err, sizeof err);
            if (rc < 0)
                fail_msg("cycle: %s", err);
            r->next_vc += r->vc_ns;
            if (r->hook)
                r->hook(r, r->hook_ctx);
        }
    }
}

/* Runs until the segment is over (or the time is up). */
static void rig_run_segment(rig *r, double max_seconds)
{
    const int64_t end = r->t + llround(max_seconds * 1e9);
    vcart_state st;
    do {
        rig_run(r, 0.1);
        vcart_get_state(r->vc, &st);
    } while (st.segment_active && r->t < end);
    assert_false(st.segment_active);
}

/* The first queued event of a kind (others are dropped); false if none. */
static bool find_event(rig *r, vcart_event_kind kind, vcart_event *out)
{
    vcart_event ev = {0};
    bool found = false;
    while (vcart_poll_event(r->vc, &ev))
        if (ev.kind == kind && !found) {
            *out = ev;
            found = true;
        }
    return found;
}

static bool contains(const char *s, const char *word)
{
    return strstr(s, word) != NULL;
}

static double wrap(double a)
{
    return remainder(a, 2.0 * M_PI);
}

/* --- the control model's steering geometry -------------------------------- */

/* Length between the two tie-rod joints for given knuckle angles. */
static double rod_length(const vcart_def *d, double left, double right)
{
    const double b = d->steer_arm_angle, arm = d->steer_arm_length, h = d->kingpin_track / 2;
    const double ax = arm * cos(M_PI + b + left), ay = h + arm * sin(M_PI + b + left);
    const double bx = arm * cos(M_PI - b + right), by = -h + arm * sin(M_PI - b + right);
    return hypot(ax - bx, ay - by);
}

static void test_knuckle_angles(void **state)
{
    (void)state;
    vcart_def d = sim_vcart_default_def();
    const double rod = d.kingpin_track - 2 * d.steer_arm_length * sin(d.steer_arm_angle);
    double l, rt;
    /* Straight: both knuckles straight. */
    assert_int_equal(vcart_knuckle_angles(&d, 0.0, &l, &rt), 0);
    assert_below(fabs(l), 1e-12);
    assert_below(fabs(rt), 1e-12);

    /* Left turn of radius 2 m. Ackermann: the inner (left) wheel at
       atan(0.65 / (2 - 0.22)) = 0.350284 rad, the outer at atan(0.65 / 2.22)
       = 0.284855 rad. */
    const double ack_l = atan(0.65 / 1.78), ack_r = atan(0.65 / 2.22);
    d.steer_law = VCART_STEER_ACKERMANN;
    assert_int_equal(vcart_knuckle_angles(&d, 0.5, &l, &rt), 0);
    assert_near(l, ack_l, 1e-12);
    /* The right knuckle is where the tie rod puts it: the rod keeps its
       length, and this trapezoid turns the outer wheel too far. */
    assert_near(rod_length(&d, l, rt), rod, 1e-12);
    assert_true(rt - ack_r > 0.01);
    /* Right turn: the left knuckle is the outer wheel. */
    assert_int_equal(vcart_knuckle_angles(&d, -0.5, &l, &rt), 0);
    assert_near(l, -ack_r, 1e-12);

    /* Balanced law: the side forces of both wheels, proportional to their
       slip angles (angle minus Ackermann) along each axle at the kingpins
       (0.65, +-0.22), have no moment about the rear axle midpoint. */
    d.steer_law = VCART_STEER_BALANCED;
    assert_int_equal(vcart_knuckle_angles(&d, 0.5, &l, &rt), 0);
    assert_near(rod_length(&d, l, rt), rod, 1e-12);
    const double arm_l = 0.65 * cos(l) + 0.22 * sin(l), arm_r = 0.65 * cos(rt) - 0.22 * sin(rt);
    assert_near((l - ack_l) * arm_l + (rt - ack_r) * arm_r, 0.0, 1e-12);
    assert_true(l < ack_l && rt > ack_r);

    /* A parallelogram (arms straight back) turns both wheels alike: the
       common angle splits the Ackermann pair by the same moment rule. */
    d.steer_arm_angle = 0.0;
    assert_int_equal(vcart_knuckle_angles(&d, 0.5, &l, &rt), 0);
    assert_near(l, rt, 1e-9);
    assert_near((l - ack_l) * (0.65 * cos(l) + 0.22 * sin(l)) +
                    (l - ack_r) * (0.65 * cos(l) - 0.22 * sin(l)), 0.0, 1e-12);
    assert_true(l > ack_r && l < ack_l);

    /* Driving the right knuckle instead mirrors everything. */
    vcart_def dl = sim_vcart_default_def(), dr = sim_vcart_default_def();
    dr.steer_knuckle = VCART_KNUCKLE_RIGHT;
    double l2, r2;
    assert_int_equal(vcart_knuckle_angles(&dl, 0.7, &l, &rt), 0);
    assert_int_equal(vcart_knuckle_angles(&dr, -0.7, &l2, &r2), 0);
    assert_near(l, -r2, 1e-10);
    assert_near(rt, -l2, 1e-10);
    assert_int_equal(vcart_knuckle_angles(&dl, NAN, &l2, &r2), -1);
}

static void test_def_checks(void **state)
{
    (void)state;
    char err[256] = "";
    vcart_def d = vcart_base_def();
    /* The software's own settings alone describe no cart. */
    assert_int_equal(vcart_check_def(&d, err, sizeof err), -1);
    assert_true(contains(err, "wheelbase"));
    d = sim_vcart_default_def();
    assert_int_equal(vcart_check_def(&d, err, sizeof err), 0);
    d.wheelbase = NAN;
    assert_int_equal(vcart_check_def(&d, err, sizeof err), -1);
    assert_true(contains(err, "wheelbase"));
    d = sim_vcart_default_def();
    d.axis[2] = 1;
    assert_int_equal(vcart_check_def(&d, err, sizeof err), -1);
    assert_true(contains(err, "axis"));
    d = sim_vcart_default_def();
    d.max_curvature = 5.0; /* centre inside the kingpin track (1 / 0.22) */
    assert_int_equal(vcart_check_def(&d, err, sizeof err), -1);
    assert_true(contains(err, "max_curvature"));

    /* The robot type's control model carries over, and the knuckle stop with it. */
    world_robot_type t;
    world_robot_type_default(&t);
    sim_vcart_def_from_type(&d, &t);
    assert_near(d.wheelbase, t.model.wheelbase, 0.0);
    assert_near(d.max_knuckle_angle, t.chassis.max_steer_angle, 0.0);
    assert_int_equal(d.filter[2].kp, t.pmc.pid[2].kp);
    world_robot_type_free(&t);

    /* A knuckle stop of 30 deg binds before max_curvature: commands beyond the
       curvature that puts the driven (inner) knuckle on it are refused, and
       the limit the message gives is that curvature. */
    pmc_sim_def bd = pmc_sim_default_def();
    pmc_board *b = pmc_sim_create(&bd, NULL);
    assert_non_null(b);
    d = sim_vcart_default_def();
    d.max_knuckle_angle = M_PI / 6;
    vcart *vc = vcart_create(&d, b, err, sizeof err);
    assert_non_null(vc);
    vcart_bicycle_segment seg = {.length = 1.0, .velocity = 0.5, .acceleration = 0.5,
                                 .curvature = 0.9};
    assert_int_equal(vcart_bicycle(vc, &seg, err, sizeof err), VCART_E_INVALID);
    assert_true(contains(err, "knuckle"));
    const char *at = strstr(err, "limit ");
    assert_non_null(at);
    double limit = 0.0;
    assert_int_equal(sscanf(at, "limit %lf", &limit), 1);
    double l, rt;
    assert_int_equal(vcart_knuckle_angles(&d, limit, &l, &rt), 0);
    assert_near(l, M_PI / 6, 1e-5);
    assert_true(limit < d.max_curvature);
    seg.curvature = -limit; /* the other way the driven knuckle is the outer wheel */
    assert_int_equal(vcart_bicycle(vc, &seg, err, sizeof err), VCART_OK);
    vcart_destroy(vc);

    /* A control rate above half the servo rate cannot be honoured. */
    d = sim_vcart_default_def();
    d.control_rate = 3000.0;
    assert_null(vcart_create(&d, b, err, sizeof err));
    assert_true(contains(err, "control_rate"));
    pmc_sim_destroy(b);
}

/* --- driving -------------------------------------------------------------- */

static void test_circle(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    char err[256] = "";
    /* Radius 2 m, one full turn of path 4 pi m. */
    vcart_bicycle_segment seg = {.length = 4.0 * M_PI, .velocity = 0.5, .acceleration = 0.5,
                                 .curvature = 0.5, .curvature_rate = 0.0};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run_segment(&r, 40.0);
    rig_run(&r, 1.0);

    plant_robot_state s = truth(&r);
    vcart_pose est, ref;
    vcart_estimate(r.vc, &est);
    vcart_reference(r.vc, &ref);
    /* Back at the start, heading a full turn on. */
    assert_below(hypot(s.x, s.y), 0.05);
    assert_below(fabs(wrap(s.yaw)), 0.05);
    assert_below(hypot(est.x - s.x, est.y - s.y), 0.03);
    /* The commanded path itself: a full turn less what the curvature ramp
       from 0 cost at the start (under 0.01 rad at 1.54 1/(m s)). */
    assert_below(fabs(ref.theta - 2.0 * M_PI), 0.01);
    assert_below(hypot(ref.x, ref.y), 0.02);
    vcart_event ev = {0};
    assert_true(find_event(&r, VCART_EV_SEGMENT_COMPLETE, &ev));
    rig_free(&r);

    /* With the driven knuckle at its own Ackermann angle, the linkage turns
       the outer wheel 0.02 rad too far: the front axle asks for a tighter
       turn than the rear wheels drive, the cart turns further than its
       encoders say, and the dead reckoning falls behind the truth. */
    rig_init(&r, &(rig_opts){.ackermann = true});
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run_segment(&r, 40.0);
    s = truth(&r);
    vcart_estimate(r.vc, &est);
    assert_true(wrap(s.yaw - est.theta) > 0.05);
    assert_true(hypot(est.x - s.x, est.y - s.y) > 0.10);
    rig_free(&r);
}

/* Truth and reference sampled every control cycle. */
typedef struct trace {
    int n;
    double t[4096], v[4096], w[4096];      /* truth: speed, yaw rate */
    double rv[4096], rk[4096], ra[4096];   /* reference: speed, curvature, accel */
    double path, ref_path;                  /* signed travel: dead-reckoned, commanded */
    vcart_pose last, last_ref;
} trace;

static void record(rig *r, void *ctx)
{
    trace *tr = ctx;
    if (tr->n >= 4096)
        return;
    plant_robot_state s = truth(r);
    vcart_state st;
    vcart_get_state(r->vc, &st);
    vcart_pose est, ref;
    vcart_estimate(r->vc, &est);
    vcart_reference(r->vc, &ref);
    /* Signed travel along the heading: the servo's hunting at rest cancels. */
    if (tr->n) {
        double mid = 0.5 * (est.theta + tr->last.theta);
        tr->path += (est.x - tr->last.x) * cos(mid) + (est.y - tr->last.y) * sin(mid);
        mid = 0.5 * (ref.theta + tr->last_ref.theta);
        tr->ref_path +=
            (ref.x - tr->last_ref.x) * cos(mid) + (ref.y - tr->last_ref.y) * sin(mid);
    }
    tr->last = est;
    tr->last_ref = ref;
    int i = tr->n++;
    tr->t[i] = r->t * 1e-9;
    tr->v[i] = s.v;
    tr->w[i] = s.omega;
    tr->rv[i] = st.speed;
    tr->rk[i] = st.curvature;
    tr->ra[i] = st.acceleration;
}

static void test_straight_stop(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    trace *tr = calloc(1, sizeof *tr);
    assert_non_null(tr);
    r.hook = record;
    r.hook_ctx = tr;
    char err[256] = "";
    const double a = 0.5, v = 0.8;
    vcart_bicycle_segment seg = {.length = 3.0, .velocity = v, .acceleration = a,
                                 .curvature = 0.0};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run_segment(&r, 20.0);
    rig_run(&r, 1.0);

    plant_robot_state s = truth(&r);
    assert_below(fabs(hypot(s.x, s.y) - 3.0), 0.01);
    assert_below(fabs(s.y), 0.01);
    assert_below(fabs(s.v), 1e-3);

    /* The commanded profile: every step within a T (exact ramps). */
    const double T = vcart_period(r.vc);
    double top = 0.0;
    for (int i = 1; i < tr->n; i++) {
        assert_true(fabs(tr->rv[i] - tr->rv[i - 1]) <= a * T * (1.0 + 1e-9));
        assert_true(fabs(tr->ra[i]) <= a * (1.0 + 1e-12));
        top = fmax(top, tr->rv[i]);
    }
    assert_near(top, v, 1e-9);
    /* The cart follows that profile within the servo's ripple (the drive
       PID against the drive train's friction: 2 cm/s), and its mean
       acceleration from 10 % to 90 % of v is a. */
    double t10 = -1.0, t90 = -1.0;
    for (int i = 0; i < tr->n; i++) {
        assert_below(fabs(tr->v[i] - tr->rv[i]), 0.04);
        if (t10 < 0.0 && tr->v[i] > 0.1 * v)
            t10 = tr->t[i];
        if (t90 < 0.0 && tr->v[i] > 0.9 * v)
            t90 = tr->t[i];
    }
    assert_true(t10 > 0.0 && t90 > t10);
    assert_near(0.8 * v / (t90 - t10), a, 0.05 * a);
    /* 3 m in v/a + (3 - v^2/a)/v + v/a = 5.35 s of commanded motion. */
    vcart_event ev = {0};
    assert_true(find_event(&r, VCART_EV_SEGMENT_COMPLETE, &ev));
    assert_near(ev.time, 2 * v / a + (3.0 - v * v / a) / v, 2 * T);
    free(tr);
    rig_free(&r);
}

static void test_replace_midway(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    trace *tr = calloc(1, sizeof *tr);
    assert_non_null(tr);
    r.hook = record;
    r.hook_ctx = tr;
    char err[256] = "";
    const double a1 = 0.4, a2 = 0.3, kr = 0.5;
    vcart_bicycle_segment s1 = {.length = 5.0, .velocity = 0.6, .acceleration = a1,
                                .curvature = -0.2, .curvature_rate = 1.0};
    assert_int_equal(vcart_bicycle(r.vc, &s1, err, sizeof err), VCART_OK);
    rig_run(&r, 3.5);
    vcart_state before;
    vcart_get_state(r.vc, &before);
    assert_true(before.segment_active && before.speed > 0.59);
    const int switch_at = tr->n;
    const double path_at = tr->path, ref_at = tr->ref_path;
    /* Mid-way: slower, turning the other way, a 2 m path from here. */
    vcart_bicycle_segment s2 = {.length = 2.0, .velocity = 0.25, .acceleration = a2,
                                .curvature = 0.4, .curvature_rate = kr};
    assert_int_equal(vcart_bicycle(r.vc, &s2, err, sizeof err), VCART_OK);
    vcart_state now;
    vcart_get_state(r.vc, &now);
    assert_near(now.remaining, 2.0, 1e-12);
    rig_run_segment(&r, 20.0);
    rig_run(&r, 1.0);

    const double T = vcart_period(r.vc);
    for (int i = 1; i < tr->n; i++) {
        const double amax = i <= switch_at ? a1 : a2, kmax = i <= switch_at ? 1.0 : kr;
        assert_true(fabs(tr->rv[i] - tr->rv[i - 1]) <= amax * T * (1 + 1e-9));
        assert_true(fabs(tr->rk[i] - tr->rk[i - 1]) <= kmax * T * (1 + 1e-9));
    }
    /* Right after the switch the command continues from where it was. */
    assert_true(fabs(tr->rv[switch_at] - before.speed) <= a1 * T * 1.01);
    /* The cart follows the commanded speed and yaw rate across the switch
       within the servo's ripple: no jump the command does not have. */
    for (int i = switch_at - 20; i < tr->n; i++) {
        assert_below(fabs(tr->v[i] - tr->rv[i]), 0.04);
        assert_below(fabs(tr->w[i] - tr->rv[i] * tr->rk[i]), 0.02);
    }
    /* The new segment ran its 2 m from where the command stood one cycle
       after the call (0.6 m/s x 10 ms = 6 mm on), and the cart with it. */
    assert_near(tr->ref_path - ref_at, 2.0 + before.speed * T, 1e-6);
    assert_near(tr->path - path_at, tr->ref_path - ref_at, 0.005);
    assert_near(tr->rk[tr->n - 1], 0.4, 1e-12);
    free(tr);
    rig_free(&r);
}

/* Drives one segment on a fresh rig, returning the final truth. */
static plant_robot_state drive_one(bool wheelchair, const void *seg, int expect)
{
    rig r;
    rig_init(&r, &(rig_opts){0});
    char err[256] = "";
    int rc = wheelchair ? vcart_wheelchair(r.vc, seg, err, sizeof err)
                        : vcart_bicycle(r.vc, seg, err, sizeof err);
    assert_int_equal(rc, expect);
    rig_run_segment(&r, 30.0);
    rig_run(&r, 0.5);
    plant_robot_state s = truth(&r);
    rig_free(&r);
    return s;
}

static void test_wheelchair_equals_bicycle(void **state)
{
    (void)state;
    /* Radius 2.5 m at 0.4 m/s: turn rate 0.16 rad/s; a curvature rate of
       0.8 1/(m s) is a turning acceleration of 0.32 rad/s^2 at 0.4 m/s. */
    const vcart_bicycle_segment b = {.length = 3.0, .velocity = 0.4, .acceleration = 0.4,
                                     .curvature = 0.4, .curvature_rate = 0.8};
    const vcart_wheelchair_segment w = {.length = 3.0, .velocity = 0.4, .acceleration = 0.4,
                                        .turn_rate = 0.16, .turn_acceleration = 0.32};
    plant_robot_state sb = drive_one(false, &b, VCART_OK);
    plant_robot_state sw = drive_one(true, &w, VCART_OK);
    assert_below(hypot(sb.x - sw.x, sb.y - sw.y), 1e-3);
    assert_below(fabs(sb.yaw - sw.yaw), 1e-3);
    /* And the path is the arc: 3 m on radius 2.5 m turns by 1.2 rad. */
    assert_below(fabs(sb.yaw - 1.2), 0.03);

    /* Reverse, turning right: the same equivalence with signs. */
    const vcart_bicycle_segment b2 = {.length = 1.5, .velocity = -0.3, .acceleration = 0.3,
                                      .curvature = -0.6, .curvature_rate = 0.0};
    const vcart_wheelchair_segment w2 = {.length = 1.5, .velocity = -0.3,
                                         .acceleration = 0.3, .turn_rate = 0.18,
                                         .turn_acceleration = 0.0};
    sb = drive_one(false, &b2, VCART_OK);
    sw = drive_one(true, &w2, VCART_OK);
    assert_below(hypot(sb.x - sw.x, sb.y - sw.y), 1e-3);
    /* Backing 1.5 m with curvature -0.6: heading changes by +0.9 rad. */
    assert_below(fabs(sb.yaw - 0.9), 0.03);
}

static void test_singularity(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    char err[256] = "";
    vcart_state st;

    /* A slow fast turn: 0.5 rad/s at 0.1 m/s needs curvature 5 1/m. */
    vcart_wheelchair_segment w = {.length = 0.2, .velocity = 0.1, .acceleration = 0.5,
                                  .turn_rate = 0.5};
    assert_int_equal(vcart_wheelchair(r.vc, &w, err, sizeof err), VCART_LIMITED);
    assert_true(contains(err, "singularity"));
    vcart_event ev = {0};
    assert_true(find_event(&r, VCART_EV_LIMIT, &ev));
    assert_true(contains(ev.detail, "singularity"));
    /* The steering limit: max_curvature, unless the driven (left, inner)
       knuckle meets its stop first, then the curvature that puts it there. */
    rig_run_segment(&r, 10.0);
    vcart_get_state(r.vc, &st);
    const double kmax = st.curvature;
    double l, rt;
    assert_int_equal(vcart_knuckle_angles(&r.def, r.def.max_curvature, &l, &rt), 0);
    if (l <= r.def.max_knuckle_angle) {
        assert_near(kmax, r.def.max_curvature, 1e-12);
    } else {
        assert_int_equal(vcart_knuckle_angles(&r.def, kmax, &l, &rt), 0);
        assert_near(l, r.def.max_knuckle_angle, 1e-9);
    }
    assert_int_equal(vcart_knuckle_angles(&r.def, kmax, &l, &rt), 0);
    assert_near(st.knuckle_angle, l, 1e-4);

    /* A turn on the spot by 90 deg: the cart turns on its tightest circle. */
    plant_robot_state s0 = truth(&r);
    vcart_pose ref0;
    vcart_reference(r.vc, &ref0);
    w = (vcart_wheelchair_segment){.angle = M_PI / 2, .velocity = 0.0, .acceleration = 0.3,
                                   .turn_rate = 0.3};
    assert_int_equal(vcart_wheelchair(r.vc, &w, err, sizeof err), VCART_LIMITED);
    assert_true(contains(err, "on the spot"));
    rig_run_segment(&r, 20.0);
    rig_run(&r, 0.5);
    vcart_pose ref;
    vcart_reference(r.vc, &ref);
    /* The commanded heading turns by exactly the angle... */
    assert_near(ref.theta - ref0.theta, M_PI / 2, 1e-6);
    /* ...and the cart with it, on its tightest circle: the chord of a
       quarter turn is R sqrt(2), R = 1 / kmax. */
    plant_robot_state s = truth(&r);
    assert_below(fabs(wrap(s.yaw - s0.yaw) - M_PI / 2), 0.03);
    assert_below(fabs(hypot(s.x - s0.x, s.y - s0.y) - sqrt(2.0) / kmax), 0.03);
    rig_free(&r);
}

static void test_refused_commands(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    char err[256] = "";
    vcart_bicycle_segment good = {.length = 2.0, .velocity = 0.5, .acceleration = 0.5,
                                  .curvature = 0.0};
    assert_int_equal(vcart_bicycle(r.vc, &good, err, sizeof err), VCART_OK);
    rig_run(&r, 1.5);
    vcart_state before;
    vcart_get_state(r.vc, &before);

    const struct {
        vcart_bicycle_segment s;
        const char *field, *limit;
    } bad[] = {
        {{2.0, NAN, 0.5, 0.0, 0.0}, "velocity", "finite"},
        {{INFINITY, 0.5, 0.5, 0.0, 0.0}, "length", "finite"},
        {{2.0, 0.5, 0.0, 0.0, 0.0}, "acceleration", "above 0"},
        {{2.0, 0.5, -1.0, 0.0, 0.0}, "acceleration", "above 0"},
        {{2.0, 0.5, 1.5, 0.0, 0.0}, "acceleration", "max_acceleration"},
        {{-0.1, 0.5, 0.5, 0.0, 0.0}, "length", "below zero"},
        {{2.0, 1.6, 0.5, 0.0, 0.0}, "velocity", "max_speed 1.5"},
        {{2.0, 0.5, 0.5, 1.2, 0.0}, "curvature", "exceeds the cart's limit"},
        {{2.0, 0.5, 0.5, 0.5, 1.6}, "curvature_rate", "max_steer_rate / wheelbase"},
        {{2.0, 0.5, 0.5, 0.5, -0.1}, "curvature_rate", "below zero"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = '\0';
        assert_int_equal(vcart_bicycle(r.vc, &bad[i].s, err, sizeof err), VCART_E_INVALID);
        if (!contains(err, bad[i].field) || !contains(err, bad[i].limit))
            fail_msg("case %zu: '%s' lacks '%s' or '%s'", i, err, bad[i].field, bad[i].limit);
        vcart_event ev = {0};
        assert_true(find_event(&r, VCART_EV_INVALID_COMMAND, &ev));
        assert_string_equal(ev.detail, err);
    }
    vcart_wheelchair_segment wbad = {.length = 1.0, .velocity = 0.5, .acceleration = 0.5,
                                     .turn_rate = 2.0};
    assert_int_equal(vcart_wheelchair(r.vc, &wbad, err, sizeof err), VCART_E_INVALID);
    assert_true(contains(err, "turn_rate"));
    wbad = (vcart_wheelchair_segment){.angle = 1.0, .acceleration = 0.5};
    assert_int_equal(vcart_wheelchair(r.vc, &wbad, err, sizeof err), VCART_E_INVALID);
    assert_int_equal(vcart_stop(r.vc, NAN, err, sizeof err), VCART_E_INVALID);

    /* The cart kept doing what it was doing: the first segment's 2 m. */
    vcart_state after;
    vcart_get_state(r.vc, &after);
    assert_true(after.segment_active);
    assert_near(after.speed, before.speed, 1e-12);
    rig_run_segment(&r, 10.0);
    rig_run(&r, 0.5);
    plant_robot_state s = truth(&r);
    assert_below(fabs(s.x - 2.0), 0.01);
    rig_free(&r);
}

/* --- safety ------------------------------------------------------------------ */

typedef struct counter {
    int n[VCART_EV_KINDS];
    double last_time[VCART_EV_KINDS];
    vcart *reset_on_bumper;  /* try a reset from inside the bumper event */
    int reset_rc;
    char reset_err[256];
} counter;

static void count_event(void *ctx, const vcart_event *ev)
{
    counter *c = ctx;
    c->n[ev->kind]++;
    c->last_time[ev->kind] = ev->time;
    if (ev->kind == VCART_EV_BUMPER && c->reset_on_bumper)
        c->reset_rc = vcart_reset(c->reset_on_bumper, VCART_EXC_ALL, c->reset_err,
                                  sizeof c->reset_err);
}

static void test_bumper_wall(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){.wall = true});
    counter c = {.reset_on_bumper = r.vc};
    vcart_set_callback(r.vc, count_event, &c);
    char err[256] = "";
    vcart_bicycle_segment fwd = {.length = 3.0, .velocity = 0.3, .acceleration = 0.5,
                                 .curvature = 0.0};
    assert_int_equal(vcart_bicycle(r.vc, &fwd, err, sizeof err), VCART_OK);
    rig_run(&r, 4.0);

    /* Stopped at the wall, the front bumper exception raised and polled. */
    plant_robot_state s = truth(&r);
    assert_below(fabs(s.v), 0.01);
    assert_true(s.x > 0.15 && s.x < 0.25); /* bumper at the face x = 1.0 */
    assert_int_equal(c.n[VCART_EV_BUMPER], 1);
    vcart_event ev = {0};
    assert_true(find_event(&r, VCART_EV_BUMPER, &ev));
    assert_int_equal(ev.zone, VCART_ZONE_FRONT);
    assert_near(ev.time, c.last_time[VCART_EV_BUMPER], 0.0);
    /* Contact after about 0.2 m: the ramp of 0.6 s covers 0.09 m, then 0.3 m/s. */
    assert_true(ev.time > 0.6 && ev.time < 1.2);
    assert_int_equal(vcart_exceptions(r.vc), VCART_EXC_FRONT);
    vcart_state st;
    vcart_get_state(r.vc, &st);
    assert_false(st.segment_active);

    /* A reset tried while the bumper was pressed (from the event) was refused. */
    assert_int_equal(c.reset_rc, VCART_E_STILL);
    assert_true(contains(c.reset_err, "front bumper still in contact"));
    /* Forward stays blocked, the cart stays put. */
    assert_int_equal(vcart_bicycle(r.vc, &fwd, err, sizeof err), VCART_E_BLOCKED);
    assert_true(contains(err, "front bumper"));
    assert_int_equal(vcart_exceptions(r.vc), VCART_EXC_FRONT);
    const double x_stop = truth(&r).x;
    rig_run(&r, 1.0);
    assert_below(fabs(truth(&r).x - x_stop), 0.005);

    /* Reversing away is allowed, and frees the bumper. */
    vcart_bicycle_segment back = {.length = 0.3, .velocity = -0.2, .acceleration = 0.5,
                                  .curvature = 0.0};
    assert_int_equal(vcart_bicycle(r.vc, &back, err, sizeof err), VCART_OK);
    rig_run_segment(&r, 5.0);
    rig_run(&r, 0.5);
    s = truth(&r);
    assert_false(s.bumper[WORLD_ZONE_FRONT]);
    assert_below(fabs(x_stop - s.x - 0.3), 0.01);
    assert_int_equal(vcart_exceptions(r.vc), VCART_EXC_FRONT);

    /* The reset clears it; forward is accepted again. */
    assert_int_equal(vcart_reset(r.vc, VCART_EXC_FRONT, err, sizeof err), VCART_OK);
    assert_int_equal(vcart_exceptions(r.vc), 0);
    fwd.length = 0.1;
    assert_int_equal(vcart_bicycle(r.vc, &fwd, err, sizeof err), VCART_OK);
    rig_run_segment(&r, 5.0);
    assert_below(fabs(truth(&r).x - (s.x + 0.1)), 0.01);
    assert_int_equal(c.n[VCART_EV_BUMPER], 1);
    rig_free(&r);
}

static void test_following_error_blocked(void **state)
{
    (void)state;
    /* Drive trains jammed: a brake on both rear wheels the motors cannot beat. */
    rig_opts o = {.use_ov = true};
    o.ov = plant_override_none();
    o.ov.drive_static_friction = 200.0;
    o.ov.drive_kinetic_friction = 200.0;
    rig r;
    rig_init(&r, &o);
    char err[256] = "";
    vcart_bicycle_segment seg = {.length = 2.0, .velocity = 0.5, .acceleration = 0.5};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&r, 3.0);
    vcart_event ev = {0};
    assert_true(find_event(&r, VCART_EV_FOLLOWING_ERROR, &ev));
    assert_true(ev.axis == VCART_AXIS_LEFT || ev.axis == VCART_AXIS_RIGHT);
    /* The error passed 0.039 m (the board's 2000 ticks) or the cart's 0.10 m
       within the time the set-point needs to get that far: sqrt(2 x 0.1 / 0.5). */
    assert_true(ev.time < 0.7);
    assert_int_equal(vcart_exceptions(r.vc), VCART_EXC_FOLLOWING);
    vcart_state st;
    vcart_get_state(r.vc, &st);
    assert_false(st.segment_active);
    assert_near(st.speed, 0.0, 0.0);
    /* Everything but a stop is refused until reset. */
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_E_BLOCKED);
    assert_true(contains(err, "following-error"));
    assert_int_equal(vcart_stop(r.vc, 0.0, err, sizeof err), VCART_OK);
    assert_int_equal(vcart_reset(r.vc, VCART_EXC_FOLLOWING, err, sizeof err), VCART_OK);
    assert_int_equal(vcart_exceptions(r.vc), 0);
    /* The servo holds the wheels where they are: no new error. */
    rig_run(&r, 1.0);
    assert_int_equal(vcart_exceptions(r.vc), 0);
    rig_free(&r);

    /* Without the board's backstop the cart's own 0.10 m limit trips, when
       the set-point is 0.10 m on: after sqrt(2 x 0.10 / 0.5) = 0.63 s. */
    o.no_board_limit = true;
    rig_init(&r, &o);
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&r, 2.0);
    assert_true(find_event(&r, VCART_EV_FOLLOWING_ERROR, &ev));
    assert_true(contains(ev.detail, "exceeds the limit 0.1000 m"));
    assert_near(ev.time, sqrt(2.0 * 0.10 / 0.5), 0.03);
    assert_int_equal(vcart_exceptions(r.vc), VCART_EXC_FOLLOWING);
    rig_free(&r);
}

static void test_following_error_slip(void **state)
{
    (void)state;
    /* The bumpers are not wired: the cart drives into the wall and its
       wheels slip on the floor while the wall holds it. */
    rig r;
    rig_init(&r, &(rig_opts){.wall = true});
    r.bumpers_wired = false;
    char err[256] = "";
    vcart_bicycle_segment seg = {.length = 3.0, .velocity = 0.3, .acceleration = 0.5};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&r, 4.0);
    vcart_event ev = {0};
    assert_true(find_event(&r, VCART_EV_FOLLOWING_ERROR, &ev));
    assert_int_equal(vcart_exceptions(r.vc), VCART_EXC_FOLLOWING);
    plant_robot_state s = truth(&r);
    assert_true(s.x < 0.25);
    assert_below(fabs(s.v), 0.01);
    rig_free(&r);
}

/* --- dead reckoning ------------------------------------------------------- */

static void test_wheels_larger(void **state)
{
    (void)state;
    /* The plant's rear wheels 2 % larger than the control model's 0.10 m. */
    rig_opts o = {.use_ov = true};
    o.ov = plant_override_none();
    o.ov.rear_left_wheel_radius = 0.102;
    o.ov.rear_right_wheel_radius = 0.102;
    rig r;
    rig_init(&r, &o);
    char err[256] = "";
    vcart_bicycle_segment seg = {.length = 10.0, .velocity = 1.0, .acceleration = 0.8};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run_segment(&r, 20.0);
    rig_run(&r, 1.0);
    plant_robot_state s = truth(&r);
    vcart_pose est;
    vcart_estimate(r.vc, &est);
    /* The cart believes it drove 10 m; the wheels took it 10.2 m. */
    assert_below(fabs(est.x - 10.0), 0.005);
    const double error = hypot(s.x - est.x, s.y - est.y);
    assert_below(fabs(error / 10.0 - 0.02), 0.002);
    assert_true(s.x > est.x);
    rig_free(&r);
}

static void test_side_bumpers_and_stop(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    r.bumpers_wired = false; /* the inputs are given by hand here */
    char err[256] = "";
    /* A left-side contact while creeping: stopped, turning left blocked. */
    vcart_bicycle_segment seg = {.length = 1.0, .velocity = 0.2, .acceleration = 0.5};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&r, 1.0);
    assert_int_equal(vcart_set_bumpers(r.vc, 1.0, 1u << VCART_ZONE_LEFT, err, sizeof err),
                     VCART_OK);
    assert_int_equal(vcart_exceptions(r.vc), VCART_EXC_LEFT);
    vcart_state st;
    vcart_get_state(r.vc, &st);
    assert_false(st.segment_active);
    const vcart_bicycle_segment left_fwd = {0.5, 0.2, 0.5, 0.5, 0.0};
    const vcart_bicycle_segment left_back = {0.5, -0.2, 0.5, -0.5, 0.0};
    const vcart_bicycle_segment right_fwd = {0.5, 0.2, 0.5, -0.5, 0.0};
    const vcart_bicycle_segment right_back = {0.5, -0.2, 0.5, 0.5, 0.0};
    assert_int_equal(vcart_bicycle(r.vc, &left_fwd, err, sizeof err), VCART_E_BLOCKED);
    assert_true(contains(err, "turning left"));
    assert_int_equal(vcart_bicycle(r.vc, &left_back, err, sizeof err), VCART_E_BLOCKED);
    assert_int_equal(vcart_bicycle(r.vc, &right_back, err, sizeof err), VCART_OK);
    assert_int_equal(vcart_bicycle(r.vc, &right_fwd, err, sizeof err), VCART_OK);
    /* Still pressed: the reset is refused; released: it clears. */
    assert_int_equal(vcart_reset(r.vc, VCART_EXC_ALL, err, sizeof err), VCART_E_STILL);
    assert_true(contains(err, "left bumper still in contact"));
    assert_int_equal(vcart_set_bumpers(r.vc, 1.01, 0, err, sizeof err), VCART_OK);
    assert_int_equal(vcart_reset(r.vc, VCART_EXC_ALL, err, sizeof err), VCART_OK);
    assert_int_equal(vcart_exceptions(r.vc), 0);
    assert_int_equal(vcart_reset(r.vc, 0x40, err, sizeof err), VCART_E_INVALID);
    assert_int_equal(vcart_set_bumpers(r.vc, 1.02, 0x10, err, sizeof err), VCART_E_INVALID);

    /* A smooth stop from 0.6 m/s at 0.4 m/s^2 takes 0.36 / 0.8 = 0.45 m. */
    seg = (vcart_bicycle_segment){.length = 20.0, .velocity = 0.6, .acceleration = 0.5};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&r, 3.0);
    vcart_get_state(r.vc, &st);
    assert_near(st.speed, 0.6, 1e-12);
    vcart_pose ref0, ref1;
    assert_int_equal(vcart_stop(r.vc, 0.4, err, sizeof err), VCART_OK);
    vcart_get_state(r.vc, &st);
    assert_near(st.remaining, 0.45, 1e-12);
    vcart_reference(r.vc, &ref0);
    rig_run_segment(&r, 5.0);
    vcart_reference(r.vc, &ref1);
    /* 0.45 m after the cycle that was under way (0.6 m/s x 10 ms on). */
    assert_near(hypot(ref1.x - ref0.x, ref1.y - ref0.y), 0.45 + 0.006, 1e-6);

    /* Too short to stop at the commanded rate: braking raised, reported. */
    seg = (vcart_bicycle_segment){.length = 20.0, .velocity = 0.8, .acceleration = 0.5};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&r, 2.5);
    seg.length = 0.4; /* 0.64 / (2 x 0.4) = 0.8 m/s^2 needed */
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_LIMITED);
    assert_true(contains(err, "braking at 0.8000 m/s^2"));
    vcart_event ev = {0};
    assert_true(find_event(&r, VCART_EV_LIMIT, &ev));

    /* Time must move on. */
    assert_int_equal(vcart_cycle(r.vc, 0.5, err, sizeof err), VCART_E_INVALID);
    rig_free(&r);
}

static void test_event_queue(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    counter c = {.reset_on_bumper = NULL};
    vcart_set_callback(r.vc, count_event, &c);
    char err[256] = "";
    /* 70 refusals: the callback sees all, the queue keeps the newest 64. */
    for (int i = 0; i < 70; i++) {
        vcart_bicycle_segment bad = {.length = -1.0 - i, .velocity = 0.5, .acceleration = 0.5};
        assert_int_equal(vcart_bicycle(r.vc, &bad, err, sizeof err), VCART_E_INVALID);
    }
    assert_int_equal(c.n[VCART_EV_INVALID_COMMAND], 70);
    assert_int_equal(vcart_events_lost(r.vc), 6);
    vcart_event ev = {0};
    assert_true(vcart_poll_event(r.vc, &ev));
    assert_true(contains(ev.detail, "length -7 m"));
    int n = 1;
    while (vcart_poll_event(r.vc, &ev))
        n++;
    assert_int_equal(n, 64);
    assert_string_equal(vcart_event_name(ev.kind), "invalid_command");
    vcart_set_callback(r.vc, NULL, NULL);
    rig_free(&r);
}

static void test_cycle_stops(void **state)
{
    (void)state;
    /* The control cycle itself dies at full cruise: the board's profile
       brakes the cart on its own, just past the last set-point. */
    rig r;
    rig_init(&r, &(rig_opts){0});
    char err[256] = "";
    vcart_bicycle_segment seg = {.length = 20.0, .velocity = 0.5, .acceleration = 0.5};
    assert_int_equal(vcart_bicycle(r.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&r, 3.0);
    vcart_pose ref;
    vcart_reference(r.vc, &ref);
    r.next_vc = INT64_MAX; /* no more cycles */
    rig_run(&r, 2.0);
    plant_robot_state s = truth(&r);
    assert_below(fabs(s.v), 1e-3);
    /* The board's set-point stopped one period's travel (5 mm) and one
       braking distance at its ramp beyond the last command, plus two
       samples' travel and the catch-up of the last cycle (under a
       millimetre); the wheels stay within the servo's lag of it. The ramp is
       twice the steepest wheel acceleration a segment can ask:
       a_max (1 + k_max b/2) + v_max k_rate b/2, k_rate = 1 / 0.65 (the
       steering rate); with k_max = 1.0772: 1.846 m/s^2, braking 33.9 mm. */
    const double k_max = r.def.max_curvature, k_rate = r.def.max_steer_rate / 0.65;
    const double ramp = 2 * (1.0 * (1 + k_max * 0.25) + 1.5 * k_rate * 0.25);
    const double brake = 0.5 * 0.5 / (2 * ramp);
    const double ticks_per_m = 2000 * 16 / (2 * M_PI * 0.10);
    int32_t left, right;
    assert_int_equal(pmc_read_desired_position(r.board, 0, &left), PMC_OK);
    assert_int_equal(pmc_read_desired_position(r.board, 1, &right), PMC_OK);
    const double set = 0.5 * (left + right) / ticks_per_m;
    assert_true(set - ref.x > 0.005 + brake);
    assert_below(set - ref.x, 0.005 + brake + 0.001);
    assert_below(fabs(s.x - set), 0.01);
    rig_free(&r);
}

static void test_determinism(void **state)
{
    (void)state;
    const vcart_bicycle_segment b = {.length = 1.0, .velocity = 0.5, .acceleration = 0.5,
                                     .curvature = 0.7};
    plant_robot_state s1 = drive_one(false, &b, VCART_OK);
    plant_robot_state s2 = drive_one(false, &b, VCART_OK);
    assert_memory_equal(&s1.x, &s2.x, sizeof s1.x);
    assert_memory_equal(&s1.yaw, &s2.yaw, sizeof s1.yaw);
    assert_int_equal(s1.encoder[0], s2.encoder[0]);
}

/* --- snapshots ----------------------------------------------------------- */

/* What a branch shows at each control cycle, and its events. */
typedef struct branch_sample {
    vcart_state st;
    vcart_pose est, ref;
    plant_robot_state truth;
} branch_sample;

typedef struct branch_rec {
    int n, nev;
    branch_sample at[1024];
    vcart_event ev[64];
} branch_rec;

static void record_branch(rig *r, void *ctx)
{
    branch_rec *b = ctx;
    if (b->n >= 1024)
        return;
    branch_sample *s = &b->at[b->n++];
    vcart_get_state(r->vc, &s->st);
    vcart_estimate(r->vc, &s->est);
    vcart_reference(r->vc, &s->ref);
    s->truth = truth(r);
}

/* Bit for bit, field by field (a struct's padding is not compared). */
static void assert_same_state(const vcart_state *a, const vcart_state *b)
{
    const double da[] = {a->time, a->speed, a->acceleration, a->curvature, a->turn_rate,
                         a->remaining, a->knuckle_angle};
    const double db[] = {b->time, b->speed, b->acceleration, b->curvature, b->turn_rate,
                         b->remaining, b->knuckle_angle};
    assert_memory_equal(da, db, sizeof da);
    assert_int_equal(a->segment_active, b->segment_active);
    assert_int_equal(a->exceptions, b->exceptions);
    assert_int_equal(a->bumpers, b->bumpers);
}

static void assert_same_event(const vcart_event *a, const vcart_event *b)
{
    assert_int_equal(a->kind, b->kind);
    assert_memory_equal(&a->time, &b->time, sizeof a->time);
    assert_int_equal(a->zone, b->zone);
    assert_int_equal(a->axis, b->axis);
    assert_string_equal(a->detail, b->detail);
}

/* A rig at an instant: its three layers' snapshots and the scheduler's own
   state (its clock and the glue's encoder history). */
typedef struct rig_save {
    plant_snapshot *plant;
    pmc_sim_snapshot *board;
    vcart_snapshot *cart;
    sim_pmc_link link;
    int64_t t, next_phys, next_pmc, next_vc;
} rig_save;

static void rig_save_all(const rig *r, rig_save *s)
{
    s->plant = plant_save(r->plant);
    s->board = pmc_sim_save(r->board);
    s->cart = vcart_save(r->vc);
    assert_true(s->plant && s->board && s->cart);
    s->link = r->link;
    s->t = r->t;
    s->next_phys = r->next_phys;
    s->next_pmc = r->next_pmc;
    s->next_vc = r->next_vc;
}

static void rig_restore_all(rig *r, const rig_save *s)
{
    char err[256] = "";
    if (plant_restore(r->plant, s->plant, err, sizeof err) ||
        pmc_sim_restore(r->board, s->board, err, sizeof err) ||
        vcart_restore(r->vc, s->cart, err, sizeof err) != VCART_OK)
        fail_msg("restore: %s", err);
    r->link.time = s->link.time;
    memcpy(r->link.track, s->link.track, sizeof r->link.track);
    r->t = s->t;
    r->next_phys = s->next_phys;
    r->next_pmc = s->next_pmc;
    r->next_vc = s->next_vc;
}

/* Runs 5 s of a branch, recording every cycle, then takes its events. */
static void run_branch(rig *r, branch_rec *b)
{
    r->hook = record_branch;
    r->hook_ctx = b;
    rig_run(r, 5.0);
    r->hook = NULL;
    while (b->nev < 64 && vcart_poll_event(r->vc, &b->ev[b->nev]))
        b->nev++;
}

static int events_counted(const counter *c)
{
    int n = 0;
    for (int k = 0; k < VCART_EV_KINDS; k++)
        n += c->n[k];
    return n;
}

/*
 * A turning segment saved 1.5 s in, with a refused command's event still in
 * the queue: plant, board and cart restored into the same rig, and into a
 * fresh one, go on as the first run did: every cycle's state, estimate,
 * reference and ground truth bit for bit, the same events, each cart's own
 * callback called for them.
 */
static void test_snapshot_branch(void **state)
{
    (void)state;
    rig a, b;
    rig_init(&a, &(rig_opts){0});
    counter ca = {.reset_on_bumper = NULL}, cb = {.reset_on_bumper = NULL};
    vcart_set_callback(a.vc, count_event, &ca);
    char err[256] = "";
    vcart_bicycle_segment seg = {.length = 2.5, .velocity = 0.5, .acceleration = 0.5,
                                 .curvature = 0.4};
    assert_int_equal(vcart_bicycle(a.vc, &seg, err, sizeof err), VCART_OK);
    rig_run(&a, 1.5);
    vcart_bicycle_segment bad = {.length = -1.0, .velocity = 0.5, .acceleration = 0.5};
    assert_int_equal(vcart_bicycle(a.vc, &bad, err, sizeof err), VCART_E_INVALID);
    rig_save s;
    rig_save_all(&a, &s);
    const int counted = events_counted(&ca);

    branch_rec *rec[3];
    for (int k = 0; k < 3; k++) {
        rec[k] = calloc(1, sizeof *rec[k]);
        assert_non_null(rec[k]);
    }
    run_branch(&a, rec[0]);
    const int in_branch = events_counted(&ca) - counted;
    rig_restore_all(&a, &s);
    run_branch(&a, rec[1]);
    rig_init(&b, &(rig_opts){0});
    vcart_set_callback(b.vc, count_event, &cb);
    rig_restore_all(&b, &s);
    run_branch(&b, rec[2]);

    for (int k = 1; k < 3; k++) {
        assert_int_equal(rec[k]->n, rec[0]->n);
        assert_int_equal(rec[k]->nev, rec[0]->nev);
        for (int i = 0; i < rec[0]->n; i++) {
            const branch_sample *x = &rec[0]->at[i], *y = &rec[k]->at[i];
            assert_same_state(&x->st, &y->st);
            assert_memory_equal(&x->est, &y->est, sizeof x->est);
            assert_memory_equal(&x->ref, &y->ref, sizeof x->ref);
            assert_memory_equal(&x->truth, &y->truth, sizeof x->truth);
        }
        for (int i = 0; i < rec[0]->nev; i++)
            assert_same_event(&rec[0]->ev[i], &rec[k]->ev[i]);
    }
    /* Each cart's own callback: a's for its two branches, b's for its one. */
    assert_int_equal(events_counted(&ca), counted + 2 * in_branch);
    assert_int_equal(events_counted(&cb), in_branch);
    /* The branch ran the rest of the segment: 500 cycles, the refused
       command's event first (queued before the save), then the end. */
    const branch_sample *last = &rec[0]->at[rec[0]->n - 1];
    assert_int_equal(rec[0]->n, 500);
    assert_true(rec[0]->at[0].st.segment_active && !last->st.segment_active);
    assert_int_equal(rec[0]->nev, 2);
    assert_int_equal(rec[0]->ev[0].kind, VCART_EV_INVALID_COMMAND);
    assert_int_equal(rec[0]->ev[1].kind, VCART_EV_SEGMENT_COMPLETE);
    assert_int_equal(in_branch, 1);
    assert_below(hypot(last->est.x - last->truth.x, last->est.y - last->truth.y), 0.02);
    print_message("branch from 1.5 s: %d cycles, ends at x %.4f m, y %.4f m, "
                  "heading %.4f rad\n", rec[0]->n, last->truth.x, last->truth.y,
                  last->truth.yaw);
    for (int k = 0; k < 3; k++)
        free(rec[k]);
    plant_snapshot_free(s.plant);
    pmc_sim_snapshot_free(s.board);
    vcart_snapshot_free(s.cart);
    rig_free(&b);
    rig_free(&a);
}

/* A snapshot fits a cart whose board samples at the same period and has
   its axes; refused, the cart is left as it was. */
static void test_snapshot_refused(void **state)
{
    (void)state;
    rig r;
    rig_init(&r, &(rig_opts){0});
    char err[256] = "";
    vcart_snapshot *snap = vcart_save(r.vc);
    assert_non_null(snap);
    /* A board at 6 MHz samples every 341.3 us. */
    pmc_sim_def slow = pmc_sim_default_def();
    slow.clock_hz = 6e6;
    pmc_board *b6 = pmc_sim_create(&slow, NULL);
    assert_non_null(b6);
    vcart *on6 = vcart_create(&r.def, b6, err, sizeof err);
    assert_non_null(on6);
    vcart_state before, after;
    vcart_get_state(on6, &before);
    assert_int_equal(vcart_restore(on6, snap, err, sizeof err), VCART_E_INVALID);
    print_message("%s\n", err);
    assert_true(contains(err, "of a cart on a board sampling every 0.000256 s, this cart's "
                              "board samples every 0.000341333 s"));
    vcart_get_state(on6, &after);
    assert_same_state(&before, &after);
    /* A cart on axes 0, 1 and 3 of a four-axis board has no place on three. */
    pmc_sim_def four = pmc_sim_default_def();
    four.axes = 4;
    pmc_board *b4 = pmc_sim_create(&four, NULL);
    assert_non_null(b4);
    vcart_def d = r.def;
    d.axis[VCART_AXIS_STEER] = 3;
    vcart *on4 = vcart_create(&d, b4, err, sizeof err);
    assert_non_null(on4);
    vcart_snapshot *snap4 = vcart_save(on4);
    assert_non_null(snap4);
    assert_int_equal(vcart_restore(r.vc, snap4, err, sizeof err), VCART_E_INVALID);
    print_message("%s\n", err);
    assert_true(contains(err, "its steering is PMC axis 3, which this cart's board does "
                              "not have"));
    assert_int_equal(vcart_restore(r.vc, snap, err, sizeof err), VCART_OK);
    vcart_snapshot_free(snap4);
    vcart_snapshot_free(snap);
    vcart_snapshot_free(NULL);
    vcart_destroy(on4);
    vcart_destroy(on6);
    pmc_sim_destroy(b4);
    pmc_sim_destroy(b6);
    rig_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_knuckle_angles),
        cmocka_unit_test(test_def_checks),
        cmocka_unit_test(test_circle),
        cmocka_unit_test(test_straight_stop),
        cmocka_unit_test(test_replace_midway),
        cmocka_unit_test(test_wheelchair_equals_bicycle),
        cmocka_unit_test(test_singularity),
        cmocka_unit_test(test_refused_commands),
        cmocka_unit_test(test_bumper_wall),
        cmocka_unit_test(test_following_error_blocked),
        cmocka_unit_test(test_following_error_slip),
        cmocka_unit_test(test_wheels_larger),
        cmocka_unit_test(test_side_bumpers_and_stop),
        cmocka_unit_test(test_event_queue),
        cmocka_unit_test(test_cycle_stops),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_snapshot_branch),
        cmocka_unit_test(test_snapshot_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
