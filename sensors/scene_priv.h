/*
 * scene_priv.h - inside the sensor scene: the Embree handles, the meshes in
 * double precision and the committed robot poses, shared by the sensor
 * models of this folder and by the bare Embree baseline (baseline.c) they
 * are measured against.
 */
#ifndef MARIE_SENSORS_SCENE_PRIV_H
#define MARIE_SENSORS_SCENE_PRIV_H

#include <embree3/rtcore.h>

#include "sensors.h"

/* Robots beyond this count share no mask bit: an intersection filter skips them. */
#define SENSORS_MASK_ROBOTS 31

/* A triangle's plane in double precision: dot(n, p) = d, n unit and outward. */
typedef struct sensors_plane {
    double n[3];
    double d;
} sensors_plane;

/* The geometry of one mesh as Embree and the hit refinement see it. */
typedef struct sensors_shape {
    world_mesh mesh;         /* triangles, owner = obstacle index (world) */
    sensors_plane *plane;  /* mesh.ntris planes */
    RTCScene scene;        /* child scene holding the mesh, NULL when empty */
} sensors_shape;

struct sensors_scene {
    const world_db *w;
    RTCDevice device;
    RTCScene top;              /* instances only: the world once, every robot */
    sensors_shape world;       /* every obstacle */
    sensors_shape *types;      /* one per robot type */
    int nrobots;
    double (*pose)[3];         /* committed robot poses x, y (m), yaw (rad) */
    double (*pending)[3];      /* poses set since the last commit */
    bool *dirty;               /* pending differs from pose */
    bool *stale;               /* pose not yet in Embree's tree (see sensors_scene_sync) */
    bool tree_stale;           /* some robot is stale */
    RTCGeometry *inst;         /* robot instances, NULL for a robot without shape */
    unsigned world_geom;       /* geometry id of the world instance, or RTC_INVALID_GEOMETRY_ID */
    int *geom_robot;           /* geometry id -> robot index (-1 for the world) */
    int ngeoms;
    bool filter_mode;          /* more robots than mask bits: skip by filter */
    int *robot_material;       /* material index of each robot's surface */
    double (*region_box)[4];   /* floor regions' boxes, for the material of floor hits */
    char error[256];           /* the last Embree error, for messages */
};

/* The intersection context of one query: Embree's, and the robot to skip. */
typedef struct sensors_ctx {
    struct RTCIntersectContext rtc; /* first, so Embree's pointer is ours */
    unsigned ignore_geom;            /* instance geometry to skip, or invalid */
} sensors_ctx;

/* Ray mask that hides robot `ignore` (-1: hides nothing). */
unsigned sensors_scene_ray_mask(const sensors_scene *s, int ignore);

/* Prepares a context that skips robot `ignore`; coherent for fans of rays. */
void sensors_scene_ctx(const sensors_scene *s, int ignore, bool coherent,
                       sensors_ctx *ctx);

/*
 * Turns what Embree reported for a ray into a hit: refines t in double on the
 * triangle's plane, compares with the floor and fills *hit. tfloor is where
 * the ray meets z = 0 (INFINITY if never) and tmax the ray's reach.
 */
bool sensors_scene_finish(const sensors_scene *s, const double org[3],
                          const double dir[3], double tmax, unsigned geom,
                          unsigned inst, unsigned prim, float t_embree,
                          sensors_hit *hit);

/*
 * Casts n rays from the common origin org along dirs[i] (unit) up to tmax,
 * skipping robot `ignore`, in packets of 16. found[i] tells whether hits[i]
 * was filled. The fast path of the laser fan.
 */
void sensors_scene_cast_fan(const sensors_scene *s, const double org[3],
                            const double (*dirs)[3], int n, double tmax,
                            int ignore, sensors_hit *hits, bool *found);

/*
 * Puts the committed poses into Embree's tree if rays about to be cast could
 * see a difference. viewer is the one robot all of them skip (its own
 * sensors' rays), or -1: a stale viewer alone is left for later, since no
 * ray of its own sensors meets it.
 */
void sensors_scene_sync(sensors_scene *s, int viewer);

/* Robot pose as last committed: x, y (m), yaw (rad). */
const double *sensors_scene_pose(const sensors_scene *s, int robot);

/* Makes pose[r] every robot's committed pose, as sensors_scene_commit_poses()
   would, and drops the poses set since the last commit (sensors_restore). */
void sensors_scene_restore_poses(sensors_scene *s, const double (*pose)[3]);

/* Where a ray from org along dir meets the floor z = 0, INFINITY if never. */
double sensors_floor_t(const double org[3], const double dir[3]);

/* Embree's float reach for a ray: tmax, cut just beyond the floor (every
   caster uses it, so a ray stops where sensors_cast's would). */
float sensors_ray_far(const double org[3], const double dir[3], double tmax);

/* Lane i of a packet: a ray from org along dir, as far as tfar (Embree's
   float reach), with that mask and no hit yet. */
static inline void sensors_packet_lane(struct RTCRayHit16 *rh, int i, const double org[3],
                                       const double dir[3], float tfar, unsigned mask)
{
    rh->ray.org_x[i] = (float)org[0];
    rh->ray.org_y[i] = (float)org[1];
    rh->ray.org_z[i] = (float)org[2];
    rh->ray.dir_x[i] = (float)dir[0];
    rh->ray.dir_y[i] = (float)dir[1];
    rh->ray.dir_z[i] = (float)dir[2];
    rh->ray.tnear[i] = 0.0f;
    rh->ray.tfar[i] = tfar;
    rh->ray.time[i] = 0.0f;
    rh->ray.mask[i] = mask;
    rh->ray.id[i] = (unsigned)i;
    rh->ray.flags[i] = 0;
    rh->hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
}

#endif
