/*
 * bench_embree_priv.h - what the laser and sonar figures of `marie bench` share:
 * the poses they are measured at, and the bare Embree baseline.
 */
#ifndef MARIE_TOOLS_BENCH_EMBREE_H
#define MARIE_TOOLS_BENCH_EMBREE_H

#include <embree3/rtcore.h>

#include "scene_priv.h"

/* n poses (m, m, rad) from robot 0's start: 0.5 m apart along x, turning a
   full circle over them. */
void bench_ray_poses(const world_db *w, int n, double *x, double *y, double *yaw);

/* One rtcIntersect1 per ray over the scene's top level; returns the sum of hit
   distances (so the work cannot be optimised away). */
double bench_bare_loop(const sensors_scene *scene, const struct RTCRayHit *rays, long n);

#endif
