/*
 * bench_sonar.c - the ultrasonic model: one ping, a full ring scan, and the
 * rays it traces per second against a bare rtcIntersect1 loop over the very
 * same rays, in the same scene, in one run.
 *
 * The ring is robot 0's sonars (the MARIE type carries 24, fired in 4
 * groups), at the robot type's default rays and reflections. Robot 0 visits
 * a fixed list of poses on free floor. A ping is one transducer fired
 * alone; a ring scan fires every firing group once, each group's
 * transducers together (crosstalk and all). The rays of the ring scans are
 * recorded once, then replayed by the bare loop (sensors_baseline_cast())
 * with the same origin, direction, reach (cut at the floor as the sensor
 * layer cuts it) and mask.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sensors.h"
#include "bench_priv.h"

#define POSES 8
#define MAX_TX 64
#define ECHOES 32

typedef struct ring {
    int n;
    int sensor[MAX_TX];          /* index in the type's sensors */
    const world_sensor_def *def[MAX_TX];
    int groups;                  /* 1 + highest group */
    sensors_sonar_tx tx[MAX_TX]; /* at the current pose */
    uint64_t rng[MAX_TX];
    sensors_echo echoes[MAX_TX][ECHOES];
    sensors_reading out[MAX_TX];
} ring;

/* The sonars of robot 0's type. */
static int ring_init(ring *rg, const world_db *w)
{
    memset(rg, 0, sizeof *rg);
    const world_robot_type *t = &w->types[w->robots[0].type];
    for (int j = 0; j < t->nsensors && rg->n < MAX_TX; j++) {
        if (t->sensors[j].kind != WORLD_SENSOR_SONAR)
            continue;
        rg->sensor[rg->n] = j;
        rg->def[rg->n] = &t->sensors[j];
        int g = t->sensors[j].u.sonar.group;
        if (g + 1 > rg->groups)
            rg->groups = g + 1;
        rg->rng[rg->n] = 1000u + (uint64_t)j;
        rg->out[rg->n].kind = WORLD_SENSOR_SONAR;
        rg->out[rg->n].echoes = rg->echoes[rg->n];
        rg->n++;
    }
    return rg->n;
}

/* World poses of the ring for the robot at (x, y, yaw). */
static void ring_place(ring *rg, double x, double y, double yaw)
{
    double c = cos(yaw), s = sin(yaw);
    for (int i = 0; i < rg->n; i++) {
        const world_sensor_def *d = rg->def[i];
        rg->tx[i] = (sensors_sonar_tx){
            .def = &d->u.sonar,
            .pos = {x + c * d->x - s * d->y, y + s * d->x + c * d->y, d->z},
            .yaw = yaw + d->yaw,
            .pitch = d->pitch,
            .robot = 0,
            .sensor = rg->sensor[i],
        };
    }
}

/* One full scan: every group fired once, its members together. */
static void ring_scan(ring *rg, const sensors_scene *s, sensors_sonar_trace *tr)
{
    for (int g = 0; g < rg->groups; g++) {
        sensors_sonar_tx tx[MAX_TX];
        uint64_t *rng[MAX_TX];
        sensors_reading *out[MAX_TX];
        int n = 0;
        for (int i = 0; i < rg->n; i++) {
            if (rg->tx[i].def->group != g)
                continue;
            tx[n] = rg->tx[i];
            rng[n] = &rg->rng[i];
            out[n] = &rg->out[i];
            n++;
        }
        if (n > 0)
            sensors_sonar_fire(s, tx, n, rng, out, ECHOES, tr);
    }
}

/* Every transducer fired alone once: rg->n pings. */
static void ring_singles(ring *rg, const sensors_scene *s)
{
    for (int i = 0; i < rg->n; i++) {
        uint64_t *rng[1] = {&rg->rng[i]};
        sensors_reading *out[1] = {&rg->out[i]};
        sensors_sonar_fire(s, &rg->tx[i], 1, rng, out, ECHOES, NULL);
    }
}

int bench_sonar(bench_report *rep)
{
    world_db w;
    char err[1024];
    if (world_load(rep->world, &w, err, sizeof err)) {
        fprintf(stderr, "bench sonar: %s\n", err);
        return -1;
    }
    ring *rg = malloc(sizeof *rg);
    if (!rg || w.nrobots < 1 || ring_init(rg, &w) < 1) {
        fprintf(stderr, "bench sonar: %s has no robot with sonars\n", rep->world);
        free(rg);
        world_free(&w);
        return -1;
    }
    sensors_scene *s = sensors_scene_create(&w, err, sizeof err);
    if (!s) {
        fprintf(stderr, "bench sonar: %s\n", err);
        free(rg);
        world_free(&w);
        return -1;
    }
    /* Poses along free floor from robot 0's start, turning a full circle. */
    double px[POSES], py[POSES], pyaw[POSES];
    bench_ray_poses(&w, POSES, px, py, pyaw);

    /* Record the rays of one ring scan at every pose (outside any timing). */
    sensors_sonar_trace count = {0};
    for (int k = 0; k < POSES; k++) {
        sensors_scene_set_pose(s, 0, px[k], py[k], pyaw[k]);
        sensors_scene_commit(s);
        ring_place(rg, px[k], py[k], pyaw[k]);
        ring_scan(rg, s, &count);
    }
    sensors_sonar_trace tr = {.cap = (int)count.cast};
    tr.rays = malloc(sizeof *tr.rays * (size_t)(tr.cap > 0 ? tr.cap : 1));
    sensors_baseline *bare = sensors_baseline_create(s);
    if (!tr.rays || !bare) {
        fprintf(stderr, "bench sonar: out of memory for %d rays\n", tr.cap);
        free(tr.rays);
        sensors_baseline_destroy(bare);
        sensors_scene_destroy(s);
        free(rg);
        world_free(&w);
        return -1;
    }
    /* The bare loop replays each pose's rays with that pose committed. */
    long first[POSES + 1];
    for (int k = 0; k < POSES; k++) {
        sensors_scene_set_pose(s, 0, px[k], py[k], pyaw[k]);
        sensors_scene_commit(s);
        ring_place(rg, px[k], py[k], pyaw[k]);
        first[k] = tr.n;
        ring_scan(rg, s, &tr);
    }
    first[POSES] = tr.n;
    for (long i = 0; i < tr.n; i++) {
        const sensors_sonar_ray *r = &tr.rays[i];
        if (sensors_baseline_add(bare, r->org, r->dir, r->tmax, r->ignore)) {
            fprintf(stderr, "bench sonar: out of memory for %d rays\n", tr.cap);
            free(tr.rays);
            sensors_baseline_destroy(bare);
            sensors_scene_destroy(s);
            free(rg);
            world_free(&w);
            return -1;
        }
    }

    /* A third of the budget each: pings, ring scans, bare loop. */
    double budget = rep->seconds / 3.0;
    double t_ping = 0.0, t_ring = 0.0, t_bare = 0.0, sink = 0.0;
    long pings = 0, scans = 0, bare_rays = 0;
    long long cast = 0;
    for (int round = 0; t_ping + t_ring + t_bare < 3.0 * budget || round < 1; round++) {
        for (int k = 0; k < POSES; k++) {
            sensors_scene_set_pose(s, 0, px[k], py[k], pyaw[k]);
            sensors_scene_commit(s);
            ring_place(rg, px[k], py[k], pyaw[k]);
            if (t_ping < budget || round < 1) {
                double t0 = bench_now();
                ring_singles(rg, s);
                t_ping += bench_now() - t0;
                pings += rg->n;
            }
            if (t_ring < budget || round < 1) {
                sensors_sonar_trace c = {0};
                double t0 = bench_now();
                ring_scan(rg, s, &c);
                t_ring += bench_now() - t0;
                scans++;
                cast += c.cast;
            }
            if (t_bare < budget || round < 1) {
                double t0 = bench_now();
                sink += sensors_baseline_cast(bare, first[k], first[k + 1] - first[k]);
                t_bare += bench_now() - t0;
                bare_rays += first[k + 1] - first[k];
            }
        }
    }
    rep->sonar_ping_us = 1e6 * t_ping / (double)pings;
    rep->sonar_ring_us = 1e6 * t_ring / (double)scans;
    rep->sonar_rays_per_s = (double)cast / t_ring;
    rep->sonar_bare_rays_per_s = (double)bare_rays / t_bare;
    if (!(sink >= 0.0))
        fprintf(stderr, "bench sonar: bare loop gave %g\n", sink);
    free(tr.rays);
    sensors_baseline_destroy(bare);
    sensors_scene_destroy(s);
    free(rg);
    world_free(&w);
    return 0;
}
