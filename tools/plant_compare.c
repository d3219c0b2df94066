/*
 * plant_compare.c - `plant-compare`: the plant on the manoeuvres of
 * docs/plant.md's comparison, printed as that Markdown table.
 *
 * Each manoeuvre runs the default MARIE cart at 1 kHz from rest: a steady
 * circle (output 0.5, the left knuckle held at 15 degrees), a step in
 * steering (straight at output 0.5, then 15 degrees), braking in a turn on
 * oil (mu 0.1: full power at 20 degrees, then full reverse) and a 1 m/s hit
 * into a wall, with the rigid chassis and with a 40 mm bumper. The figures:
 * the circle's radius against the bicycle's of the mean-cotangent angle,
 * the rear tyres' slip ratio and the slip angle, the time to 90 % of the
 * step's yaw rate, the stopping distance and the highest tyre force over mu
 * N, the hit's peak deceleration, and the cost of a step. There is one
 * plant model, the rigid one: a column per model is where another goes.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "plant.h"
#include "world.h"

#define DEG (M_PI / 180.0)

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One cart on a floor of friction mu, with a wall at x = wall when wall > 0. */
static int world_of(world_db *w, double mu, double wall)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "plant-compare");
    w->nmaterials = 1;
    w->materials = calloc(1, sizeof *w->materials);
    w->ntypes = 1;
    w->types = calloc(1, sizeof *w->types);
    w->nrobots = 1;
    w->robots = calloc(1, sizeof *w->robots);
    if (!w->materials || !w->types || !w->robots)
        return -1;
    w->materials[0] = (world_material){.name = "floor", .friction = mu};
    w->floor.min = (world_vec2){-50, -50};
    w->floor.max = (world_vec2){50, 50};
    world_robot_type_default(&w->types[0]);
    snprintf(w->robots[0].name, sizeof w->robots[0].name, "cart");
    if (wall > 0) {
        w->nobstacles = 1;
        w->obstacles = calloc(1, sizeof *w->obstacles);
        if (!w->obstacles || !(w->obstacles[0].shape.v = calloc(4, sizeof(world_vec2))))
            return -1;
        world_obstacle *o = &w->obstacles[0];
        snprintf(o->name, sizeof o->name, "wall");
        const world_vec2 v[4] = {{wall, -5}, {wall + 0.3, -5}, {wall + 0.3, 5}, {wall, 5}};
        memcpy(o->shape.v, v, sizeof v);
        o->shape.n = 4;
        o->z_top = 1;
    }
    return 0;
}

/* A manoeuvre's cart: its plant, the time spent in its steps and their count. */
typedef struct cart {
    world_db w;
    plant_world *p;
    double spent;
    long steps;
    char err[512];
} cart;

static int cart_new(cart *c, double mu, double wall, double travel)
{
    memset(c, 0, sizeof *c);
    if (world_of(&c->w, mu, wall)) {
        snprintf(c->err, sizeof c->err, "out of memory");
        return -1;
    }
    c->w.types[0].bumper.travel = travel;
    c->w.types[0].bumper.switch_travel = 0.5 * travel;
    plant_def def = plant_default_def();
    c->p = plant_create(&c->w, &def, c->err, sizeof c->err);
    return c->p ? 0 : -1;
}

static void cart_free(cart *c)
{
    plant_destroy(c->p);
    world_free(&c->w);
}

static plant_robot_state state_of(const cart *c)
{
    plant_robot_state s;
    plant_state(c->p, 0, &s);
    return s;
}

/* One step with the drive output u and the left knuckle servoed to steer. */
static int step(cart *c, double u, double steer)
{
    plant_robot_state s = state_of(c);
    double e = steer - s.steer_left;
    plant_set_output(c->p, 0, WORLD_AXIS_LEFT, u);
    plant_set_output(c->p, 0, WORLD_AXIS_RIGHT, u);
    plant_set_output(c->p, 0, WORLD_AXIS_STEER,
                     fmax(fmin(8.0 * e - 0.05 * s.motor_speed[2], 1), -1));
    double t0 = now();
    int rc = plant_step(c->p, c->err, sizeof c->err);
    c->spent += now() - t0;
    c->steps++;
    return rc;
}

/* The bicycle's radius of the front wheels' mean cotangent. */
static double bicycle_radius(const world_chassis_def *ch, const plant_robot_state *s)
{
    double cot = 0.5 * (1 / tan(s->steer_left) + 1 / tan(s->steer_right));
    return fabs(ch->wheelbase * cot);
}

static int circle(cart *c)
{
    for (int i = 0; i < 6000; i++)
        if (step(c, 0.5, 15 * DEG))
            return -1;
    plant_robot_state s = state_of(c);
    double slip = 0.5 * (s.slip[PLANT_WHEEL_RL] + s.slip[PLANT_WHEEL_RR]);
    double angle = 0.5 * (s.lateral_slip[PLANT_WHEEL_FL] + s.lateral_slip[PLANT_WHEEL_FR]);
    printf("| steady circle, 0.5 output, 15 deg | radius %.4f m (bicycle %.4f m), rear slip "
           "ratio %.4f, front slip angle %.3f deg |",
           s.v / s.omega, bicycle_radius(&c->w.types[0].chassis, &s), slip, angle / DEG);
    return 0;
}

static int steer_step(cart *c)
{
    double final = 0, t90 = NAN, rates[4000] = {0};
    for (int i = 0; i < 6000; i++) {
        if (step(c, 0.5, i < 2000 ? 0 : 15 * DEG))
            return -1;
        if (i >= 2000)
            rates[i - 2000] = state_of(c).omega;
    }
    final = rates[3999];
    for (int i = 0; i < 4000 && isnan(t90); i++)
        if (rates[i] >= 0.9 * final)
            t90 = 1e-3 * (i + 1);
    printf("| step to 15 deg at 0.5 output | 90 %% of the yaw rate %.3f rad/s after %.3f s |",
           final, t90);
    return 0;
}

static int oil_brake(cart *c)
{
    double from[2] = {0, 0}, worst = 0;
    plant_robot_state s;
    for (int i = 0; i < 2500; i++)
        if (step(c, 1.0, 20 * DEG))
            return -1;
    s = state_of(c);
    from[0] = s.x;
    from[1] = s.y;
    double v0 = s.v, path = 0;
    for (int i = 0; i < 20000; i++) {
        plant_robot_state a = state_of(c);
        if (step(c, -1.0, 20 * DEG))
            return -1;
        s = state_of(c);
        path += hypot(s.x - a.x, s.y - a.y);
        for (int k = 0; k < PLANT_WHEELS; k++)
            if (s.wheel_load[k] > 0)
                worst = fmax(worst, hypot(s.wheel_traction[k], s.wheel_side_force[k]) /
                                        (0.1 * s.wheel_load[k]));
        if (s.v <= 0)
            break;
    }
    printf("| braking in a 20 deg turn on oil (mu 0.1) | from %.3f m/s: %.3f m travelled "
           "(%.3f m as the crow flies), tyre force at most %.4f mu N |",
           v0, path, hypot(s.x - from[0], s.y - from[1]), worst);
    return 0;
}

static int wall_hit(cart *c, const char *what)
{
    double last = 0, peak = 0;
    for (int i = 0; i < 3000; i++) {
        if (step(c, 0.45, 0))
            return -1;
        plant_robot_state s = state_of(c);
        if (i > 0)
            peak = fmax(peak, (last - s.v) / 1e-3);
        last = s.v;
    }
    printf("| 1 m/s into a wall, %s | peak deceleration %.1f g |", what,
           peak / plant_default_def().gravity);
    return 0;
}

/* Runs one manoeuvre on a fresh cart and closes its row with the cost. */
static int row(double mu, double wall, double travel, int (*run)(cart *),
               int (*run2)(cart *, const char *), const char *what)
{
    cart c;
    if (cart_new(&c, mu, wall, travel)) {
        fprintf(stderr, "plant-compare: %s\n", c.err);
        cart_free(&c);
        return -1;
    }
    int rc = run ? run(&c) : run2(&c, what);
    if (rc)
        fprintf(stderr, "plant-compare: %s\n", c.err);
    else
        printf(" %.2f us |\n", c.spent / (double)c.steps * 1e6);
    cart_free(&c);
    return rc;
}

int main(int argc, char **argv)
{
    (void)argv;
    if (argc > 1) {
        fprintf(stderr, "usage: plant-compare (no arguments): prints the table of docs/plant.md\n");
        return 2;
    }
    printf("| manoeuvre | rigid plant | cost per step |\n|---|---|---|\n");
    int rc = row(0.8, 0, 0, circle, NULL, NULL) || row(0.8, 0, 0, steer_step, NULL, NULL) ||
             row(0.1, 0, 0, oil_brake, NULL, NULL) ||
             row(0.8, 2.1, 0, NULL, wall_hit, "rigid chassis") ||
             row(0.8, 2.1, 0.04, NULL, wall_hit, "40 mm bumper");
    return rc ? 1 : 0;
}
