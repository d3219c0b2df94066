/*
 * baseline.c - rays replayed through bare Embree calls: what the sensor
 * layer is measured against (`marie bench`). Each ray goes to Embree as the
 * layer hands over its own, and is cast by one rtcIntersect1() over the
 * scene's top level, with nothing before or after it.
 */
#include <stdlib.h>
#include <string.h>

#include "scene_priv.h"

struct sensors_baseline {
    const sensors_scene *scene;
    struct RTCRayHit *rays;
    long n, cap;
};

sensors_baseline *sensors_baseline_create(const sensors_scene *s)
{
    if (!s)
        return NULL;
    sensors_baseline *b = calloc(1, sizeof *b);
    if (b)
        b->scene = s;
    return b;
}

void sensors_baseline_destroy(sensors_baseline *b)
{
    if (!b)
        return;
    free(b->rays);
    free(b);
}

int sensors_baseline_add(sensors_baseline *b, const double org[3], const double dir[3],
                         double tmax, int ignore)
{
    if (!b || !org || !dir)
        return -1;
    if (b->n == b->cap) {
        long cap = b->cap ? 2 * b->cap : 1024;
        struct RTCRayHit *v = realloc(b->rays, sizeof *v * (size_t)cap);
        if (!v)
            return -1;
        b->rays = v;
        b->cap = cap;
    }
    struct RTCRayHit *rh = &b->rays[b->n++];
    memset(rh, 0, sizeof *rh);
    rh->ray.org_x = (float)org[0];
    rh->ray.org_y = (float)org[1];
    rh->ray.org_z = (float)org[2];
    rh->ray.dir_x = (float)dir[0];
    rh->ray.dir_y = (float)dir[1];
    rh->ray.dir_z = (float)dir[2];
    rh->ray.tnear = 0.0f;
    rh->ray.tfar = sensors_ray_far(org, dir, tmax);
    rh->ray.mask = sensors_scene_ray_mask(b->scene, ignore);
    rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return 0;
}

long sensors_baseline_count(const sensors_baseline *b)
{
    return b ? b->n : 0;
}

double sensors_baseline_cast(const sensors_baseline *b, long first, long n)
{
    if (!b || first < 0 || n <= 0 || first > b->n || n > b->n - first)
        return 0.0;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    double sum = 0.0;
    for (long i = first; i < first + n; i++) {
        struct RTCRayHit rh = b->rays[i];
        rtcIntersect1(b->scene->top, &ctx, &rh);
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
            sum += rh.ray.tfar;
    }
    return sum;
}
