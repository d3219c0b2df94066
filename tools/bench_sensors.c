/*
 * bench_sensors.c - the laser through the sensor layer against a bare
 * rtcIntersect1 loop over the same rays, in the same scene, in one run.
 *
 * Every laser of the world is set to 361 beams. Robot 0 visits a fixed
 * list of poses on free floor; at each pose (committed outside the timing)
 * both sides trace the same beams of every laser: the sensor layer by
 * sensors_sample_all() (directions, packets, hit refinement, return model,
 * noise), the bare loop by one rtcIntersect1() per beam with the same
 * origin, direction, reach and mask (sensors_baseline_cast()), the rays
 * built before its timing.
 */
#include <math.h>
#include <stdio.h>

#include "sensors.h"
#include "bench_priv.h"

#define POSES 16
#define BEAMS 361

/* Keeps only the lasers of every robot type, each with BEAMS beams. */
static int lasers_only(world_db *w)
{
    int kept = 0;
    for (int i = 0; i < w->ntypes; i++) {
        world_robot_type *t = &w->types[i];
        int n = 0;
        for (int j = 0; j < t->nsensors; j++)
            if (t->sensors[j].kind == WORLD_SENSOR_LASER) {
                t->sensors[n] = t->sensors[j];
                t->sensors[n++].u.laser.beams = BEAMS;
            }
        t->nsensors = n;
    }
    for (int r = 0; r < w->nrobots; r++)
        kept += w->types[w->robots[r].type].nsensors;
    return kept;
}

/* Appends the beams of every laser reading to the baseline, as the sensor
   layer casts them: from the mount, at each beam's angle and the laser's
   pitch, up to its maximum range, skipping the robot carrying it. */
static int add_rays(sensors_baseline *bare, const sensors_sim *ss, const world_db *w)
{
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        for (int j = 0; j < t->nsensors; j++) {
            const sensors_reading *rd = sensors_get(ss, r, j);
            const world_sensor_def *d = &t->sensors[j];
            double cp = cos(d->pitch), sp = sin(d->pitch);
            double cy = cos(rd->mount[3]), sy = sin(rd->mount[3]);
            for (int i = 0; i < rd->nbeams; i++) {
                double ca = cos(rd->angles[i]), sa = sin(rd->angles[i]);
                const double dir[3] = {cp * (cy * ca - sy * sa), cp * (sy * ca + cy * sa), sp};
                if (sensors_baseline_add(bare, rd->mount, dir, d->u.laser.max_range, r))
                    return -1;
            }
        }
    }
    return 0;
}

int bench_sensors(bench_report *rep)
{
    world_db w;
    char err[1024];
    if (world_load(rep->world, &w, err, sizeof err)) {
        fprintf(stderr, "bench sensors: %s\n", err);
        return -1;
    }
    int nlasers = lasers_only(&w);
    if (w.nrobots < 1 || nlasers < 1) {
        fprintf(stderr, "bench sensors: %s has no robot with a laser\n", rep->world);
        world_free(&w);
        return -1;
    }
    sensors_scene *scene = sensors_scene_create(&w, err, sizeof err);
    sensors_sim *ss = scene ? sensors_sim_create(&w, scene, 1, err, sizeof err) : NULL;
    if (!ss) {
        fprintf(stderr, "bench sensors: %s\n", err);
        sensors_scene_destroy(scene);
        world_free(&w);
        return -1;
    }
    /* Poses around the world's robot 0, turning a full circle. */
    double px[POSES], py[POSES], pyaw[POSES];
    bench_ray_poses(&w, POSES, px, py, pyaw);
    /* Calibrate: how many scans fill the budget, split over poses and sides. */
    double t0 = bench_now();
    int cal = 0;
    do {
        sensors_sample_all(ss, 0.0);
        cal++;
    } while (bench_now() - t0 < 0.05);
    double per = (bench_now() - t0) / cal;
    int reps = (int)(0.5 * rep->seconds / POSES / per);
    if (reps < 1)
        reps = 1;

    sensors_baseline *bare = sensors_baseline_create(scene);
    if (!bare) {
        fprintf(stderr, "bench sensors: out of memory\n");
        sensors_sim_destroy(ss);
        sensors_scene_destroy(scene);
        world_free(&w);
        return -1;
    }
    double layer_s = 0.0, bare_s = 0.0, sink = 0.0;
    long layer_rays = 0, bare_rays = 0, scans = 0;
    int rc = 0;
    for (int k = 0; k < POSES; k++) {
        sensors_scene_set_pose(scene, 0, px[k], py[k], pyaw[k]);
        sensors_scene_commit(scene);
        t0 = bench_now();
        for (int i = 0; i < reps; i++)
            sensors_sample_all(ss, 0.0);
        layer_s += bench_now() - t0;
        layer_rays += (long)reps * nlasers * BEAMS;
        scans += (long)reps * nlasers;
        /* The same rays, built from the readings outside the timing. */
        long first = sensors_baseline_count(bare);
        if (add_rays(bare, ss, &w)) {
            fprintf(stderr, "bench sensors: out of memory\n");
            rc = -1;
            break;
        }
        long n = sensors_baseline_count(bare) - first;
        t0 = bench_now();
        for (int i = 0; i < reps; i++)
            sink += sensors_baseline_cast(bare, first, n);
        bare_s += bench_now() - t0;
        bare_rays += (long)reps * n;
    }
    sensors_baseline_destroy(bare);
    if (rc) {
        sensors_sim_destroy(ss);
        sensors_scene_destroy(scene);
        world_free(&w);
        return -1;
    }
    rep->laser_rays_per_s = (double)layer_rays / layer_s;
    rep->laser_bare_rays_per_s = (double)bare_rays / bare_s;
    rep->laser_scan_us = 1e6 * layer_s / (double)scans;
    /* Keep the bare loop's work observable. */
    if (!(sink >= 0.0))
        fprintf(stderr, "bench sensors: unexpected negative distance sum\n");
    sensors_sim_destroy(ss);
    sensors_scene_destroy(scene);
    world_free(&w);
    return 0;
}
