/*
 * range.c - the ideal range sensor (one exact ray) and the laser range
 * finder (a fan of beams with Gaussian range noise and a return model).
 *
 * Laser return model: a diffuse (Lambertian) target of light reflectivity
 * rho, seen at incidence i and distance r, returns
 *     intensity = rho cos(i) / (r / 1 m)^2,
 * and below the sensor's intensity_threshold there is no return. The whole
 * fan goes to Embree as packets of 16 coherent rays.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "rng_priv.h"
#include "sensors_priv.h"

/* Distance below which the return model stops growing, m (a surface at the lens). */
#define NEAREST_RETURN 1e-3

int sensors_range_init(sensors_sim *ss, sensors_state *st, char *err, size_t errlen)
{
    const world_laser_def *l = &st->def->u.laser;
    const char *why = NULL;
    if (!isfinite(l->min_range) || !isfinite(l->max_range) || !(l->min_range >= 0.0) ||
        !(l->max_range > l->min_range))
        why = "its ranges must be finite with 0 <= min_range < max_range";
    else if (st->def->kind == WORLD_SENSOR_LASER &&
             (l->beams < 1 || !isfinite(l->fov) || !(l->fov >= 0.0) ||
              !(l->fov <= 2.0 * M_PI) || !isfinite(l->range_noise) ||
              !(l->range_noise >= 0.0) || !isfinite(l->intensity_threshold) ||
              !(l->intensity_threshold >= 0.0)))
        why = "its beams (>= 1), field of view (0..2 pi), noise and threshold (>= 0) "
              "must be valid";
    if (why) {
        snprintf(err, errlen, "robot '%s' sensor '%s': %s", ss->w->robots[st->robot].name,
                 st->def->name, why);
        return -1;
    }
    if (st->def->kind == WORLD_SENSOR_IDEAL)
        return 0;
    int n = l->beams;
    st->r.nbeams = n;
    st->r.ranges = malloc(sizeof(double) * (size_t)n);
    st->r.intensities = malloc(sizeof(double) * (size_t)n);
    st->r.angles = malloc(sizeof(double) * (size_t)n);
    st->beam_cos = malloc(sizeof(double) * (size_t)n);
    st->beam_sin = malloc(sizeof(double) * (size_t)n);
    if (!st->r.ranges || !st->r.intensities || !st->r.angles || !st->beam_cos ||
        !st->beam_sin) {
        snprintf(err, errlen, "out of memory for the %d beams of sensor '%s'", n,
                 st->def->name);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        /* First beam at -fov/2, last at +fov/2, evenly between. */
        double a = n == 1 ? 0.0 : -0.5 * l->fov + l->fov * (double)i / (double)(n - 1);
        st->r.angles[i] = a;
        st->beam_cos[i] = cos(a);
        st->beam_sin[i] = sin(a);
        st->r.ranges[i] = NAN;
        st->r.intensities[i] = 0.0;
    }
    /* Printed once here rather than in every scan's line of sensors.jsonl. */
    st->angles_json = sensors_json_array_text("angles", st->r.angles, n, &st->angles_json_len);
    if (n > ss->max_beams)
        ss->max_beams = n;
    return 0;
}

/* Light reflectivity of a material index (a surface without one reflects fully). */
static double reflectivity(const world_db *w, int material)
{
    return material >= 0 && material < w->nmaterials ? w->materials[material].light_reflectivity
                                                     : 1.0;
}

/* The ideal sensor: the exact distance along the mount's axis. */
static void sample_ideal(sensors_sim *ss, sensors_state *st)
{
    const world_laser_def *l = &st->def->u.laser;
    const double *m = st->r.mount;
    double cp = cos(st->def->pitch);
    double org[3] = {m[0], m[1], m[2]};
    double dir[3] = {cp * cos(m[3]), cp * sin(m[3]), sin(st->def->pitch)};
    sensors_hit hit;
    bool found = sensors_cast(ss->scene, org, dir, l->max_range, st->robot, &hit);
    st->r.range = found && hit.t >= l->min_range ? hit.t : NAN;
}

static void sample_laser(sensors_sim *ss, sensors_state *st)
{
    const world_laser_def *l = &st->def->u.laser;
    const double *m = st->r.mount;
    int n = l->beams;
    double cp = cos(st->def->pitch), sp = sin(st->def->pitch);
    double cy = cos(m[3]), sy = sin(m[3]);
    double org[3] = {m[0], m[1], m[2]};
    for (int i = 0; i < n; i++) {
        /* Beam angle added to the mount yaw, by rotation: no trigonometry per beam. */
        double c = cy * st->beam_cos[i] - sy * st->beam_sin[i];
        double s = sy * st->beam_cos[i] + cy * st->beam_sin[i];
        ss->dirs[i][0] = cp * c;
        ss->dirs[i][1] = cp * s;
        ss->dirs[i][2] = sp;
    }
    sensors_scene_cast_fan(ss->scene, org, (const double (*)[3])ss->dirs, n, l->max_range,
                           st->robot, ss->hits, ss->found);
    double noise[2] = {0.0, 0.0};
    for (int i = 0; i < n; i++) {
        /* Noise is drawn for every beam, returned or not: a fixed order of draws. */
        if (l->range_noise > 0.0) {
            if ((i & 1) == 0)
                sensors_rng_gauss2(&st->rng, &noise[0], &noise[1]);
        }
        const sensors_hit *h = &ss->hits[i];
        st->r.ranges[i] = NAN;
        st->r.intensities[i] = 0.0;
        if (!ss->found[i] || h->t < l->min_range)
            continue;
        const double *d = ss->dirs[i];
        double cosi = -(h->n[0] * d[0] + h->n[1] * d[1] + h->n[2] * d[2]);
        double r = fmax(h->t, NEAREST_RETURN);
        double intensity = reflectivity(ss->w, h->material) * cosi / (r * r);
        if (!(intensity >= l->intensity_threshold) || !(intensity > 0.0))
            continue;
        double range = h->t + l->range_noise * noise[i & 1];
        st->r.ranges[i] = range > 0.0 ? range : 0.0;
        st->r.intensities[i] = intensity;
    }
}

void sensors_range_sample(sensors_sim *ss, sensors_state *st)
{
    if (st->def->kind == WORLD_SENSOR_IDEAL)
        sample_ideal(ss, st);
    else
        sample_laser(ss, st);
}
