/* bench_embree.c - the poses and the bare rtcIntersect1 loop of `marie bench`. */
#include <math.h>

#include "bench_embree_priv.h"

void bench_ray_poses(const world_db *w, int n, double *x, double *y, double *yaw)
{
    for (int k = 0; k < n; k++) {
        x[k] = w->robots[0].x + 0.5 * k;
        y[k] = w->robots[0].y;
        yaw[k] = w->robots[0].yaw + 2.0 * M_PI * k / n;
    }
}

double bench_bare_loop(const sensors_scene *scene, const struct RTCRayHit *rays, long n)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    double sum = 0.0;
    for (long i = 0; i < n; i++) {
        struct RTCRayHit rh = rays[i];
        rtcIntersect1(scene->top, &ctx, &rh);
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
            sum += rh.ray.tfar;
    }
    return sum;
}
