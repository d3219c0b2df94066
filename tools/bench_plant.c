/*
 * bench_plant.c - the plant's cost per cart and step at 1 kHz: one MARIE
 * cart on a flat floor, then ten, each driving at half voltage with its
 * steering servoed to a slow sweep, so that motors, tyres, linkage and
 * steering friction all work. The carts are 4 m apart: no collisions.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant.h"
#include "bench_priv.h"

/* A flat concrete floor with n default carts in a row. */
static int flat_world(world_db *w, int n)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "bench-flat");
    w->nmaterials = 1;
    w->materials = calloc(1, sizeof *w->materials);
    w->ntypes = 1;
    w->types = calloc(1, sizeof *w->types);
    w->nrobots = n;
    w->robots = calloc((size_t)n, sizeof *w->robots);
    if (!w->materials || !w->types || !w->robots)
        return -1;
    w->materials[0] = (world_material){.name = "concrete", .friction = 0.8};
    w->floor.min = (world_vec2){-100, -100};
    w->floor.max = (world_vec2){100, 100};
    world_robot_type_default(&w->types[0]);
    for (int i = 0; i < n; i++) {
        snprintf(w->robots[i].name, sizeof w->robots[i].name, "cart%d", i);
        w->robots[i].y = 4.0 * i;
    }
    return 0;
}

/* Inputs of one step: half voltage, steering proportional to a sweep error. */
static void inputs(plant_world *p, int n, long k)
{
    for (int i = 0; i < n; i++) {
        plant_robot_state s;
        plant_state(p, i, &s);
        double target = 0.2 * sin(1e-3 * (double)k); /* rad */
        double u = 3.0 * (target - s.steer_left);
        plant_set_output(p, i, WORLD_AXIS_LEFT, 0.5);
        plant_set_output(p, i, WORLD_AXIS_RIGHT, 0.5);
        plant_set_output(p, i, WORLD_AXIS_STEER, fmax(fmin(u, 1.0), -1.0));
    }
}

/* Microseconds per cart and step over about `seconds`, or NAN on failure. */
static double measure(int n, double seconds)
{
    world_db w;
    char err[512] = "";
    if (flat_world(&w, n)) {
        world_free(&w);
        fprintf(stderr, "bench plant: out of memory\n");
        return NAN;
    }
    plant_def def = plant_default_def();
    plant_world *p = plant_create(&w, &def, err, sizeof err);
    if (!p) {
        fprintf(stderr, "bench plant: %s\n", err);
        world_free(&w);
        return NAN;
    }
    long k = 0;
    /* Warm up: the carts under way, ODE's work memory grown. */
    for (; k < 200; k++) {
        inputs(p, n, k);
        if (plant_step(p, err, sizeof err))
            goto failed;
    }
    /* Only the steps are timed; reading the state and setting inputs is not. */
    double spent = 0, start = bench_now();
    long steps = 0;
    while (bench_now() - start < seconds) {
        for (int j = 0; j < 100; j++, k++, steps++) {
            inputs(p, n, k);
            double t0 = bench_now();
            int rc = plant_step(p, err, sizeof err);
            spent += bench_now() - t0;
            if (rc)
                goto failed;
        }
    }
    plant_destroy(p);
    world_free(&w);
    return spent / (double)steps / n * 1e6;
failed:
    fprintf(stderr, "bench plant: %s\n", err);
    plant_destroy(p);
    world_free(&w);
    return NAN;
}

int bench_plant(bench_report *r)
{
    r->plant_step_us = measure(1, r->seconds);
    r->plant_step_us_10 = measure(10, r->seconds);
    return isfinite(r->plant_step_us) && isfinite(r->plant_step_us_10) ? 0 : -1;
}
