/*
 * scene.c - the sensor scene: one Embree device and scene per simulation.
 *
 * The top scene holds only instances: the world's obstacles once (identity
 * transform) and each robot's shape, so that moving robots rebuilds only
 * the small top-level tree. A robot is hidden from its own sensors by a ray
 * mask bit (or, past SENSORS_MASK_ROBOTS robots, by an intersection filter).
 * Embree's float distance is refined in double on the hit triangle's plane.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_priv.h"

/* The world instance answers to mask bit 0; robot i (i < 31) to bit i + 1. */
#define WORLD_MASK 1u

static void on_embree_error(void *user, enum RTCError code, const char *str)
{
    sensors_scene *s = user;
    snprintf(s->error, sizeof s->error, "Embree error %d: %s", (int)code,
             str ? str : "(no message)");
}

static unsigned robot_mask(const sensors_scene *s, int robot)
{
    return s->filter_mode ? ~WORLD_MASK : 1u << (1 + robot);
}

unsigned sensors_scene_ray_mask(const sensors_scene *s, int ignore)
{
    if (ignore < 0 || ignore >= s->nrobots || s->filter_mode)
        return 0xffffffffu;
    return ~robot_mask(s, ignore);
}

void sensors_scene_ctx(const sensors_scene *s, int ignore, bool coherent,
                       sensors_ctx *ctx)
{
    rtcInitIntersectContext(&ctx->rtc);
    if (coherent)
        ctx->rtc.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    ctx->ignore_geom = RTC_INVALID_GEOMETRY_ID;
    if (s->filter_mode && ignore >= 0 && ignore < s->nrobots && s->inst[ignore])
        ctx->ignore_geom = (unsigned)(ignore + 1);
}

/* Past the mask bits: drop hits inside the instance the context says to skip. */
static void skip_own_robot(const struct RTCFilterFunctionNArguments *args)
{
    const sensors_ctx *ctx = (const sensors_ctx *)args->context;
    /* While Embree is inside an instance, the context names it. */
    if (ctx->ignore_geom == RTC_INVALID_GEOMETRY_ID || ctx->rtc.instID[0] != ctx->ignore_geom)
        return;
    for (unsigned i = 0; i < args->N; i++)
        args->valid[i] = 0;
}

/* Double-precision planes of every triangle of m. */
static sensors_plane *mesh_planes(const world_mesh *m)
{
    sensors_plane *pl = malloc(sizeof *pl * (size_t)(m->ntris > 0 ? m->ntris : 1));
    if (!pl)
        return NULL;
    for (int k = 0; k < m->ntris; k++) {
        const float *a = &m->xyz[3 * m->tri[3 * k]], *b = &m->xyz[3 * m->tri[3 * k + 1]],
                    *c = &m->xyz[3 * m->tri[3 * k + 2]];
        double u[3] = {(double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2]};
        double v[3] = {(double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2]};
        double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0.0) {
            for (int i = 0; i < 3; i++)
                pl[k].n[i] = n[i] / len;
        } else {
            /* A degenerate triangle cannot be hit; keep the builder's normal. */
            for (int i = 0; i < 3; i++)
                pl[k].n[i] = m->normal[3 * k + i];
        }
        pl[k].d = pl[k].n[0] * a[0] + pl[k].n[1] * a[1] + pl[k].n[2] * a[2];
    }
    return pl;
}

/* Puts mesh m into a new committed child scene of its own. */
static int shape_build(sensors_scene *s, sensors_shape *sh, char *err, size_t errlen)
{
    sh->plane = mesh_planes(&sh->mesh);
    if (!sh->plane) {
        snprintf(err, errlen, "out of memory building the sensor scene");
        return -1;
    }
    if (sh->mesh.ntris == 0)
        return 0;
    sh->scene = rtcNewScene(s->device);
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *vb = g ? rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                            3 * sizeof(float), (size_t)sh->mesh.nverts)
                  : NULL;
    unsigned *ib = g ? rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                               3 * sizeof(unsigned), (size_t)sh->mesh.ntris)
                     : NULL;
    if (!sh->scene || !vb || !ib) {
        if (g)
            rtcReleaseGeometry(g);
        snprintf(err, errlen, "cannot create the Embree mesh: %s",
                 s->error[0] ? s->error : "out of memory");
        return -1;
    }
    memcpy(vb, sh->mesh.xyz, sizeof(float) * 3 * (size_t)sh->mesh.nverts);
    memcpy(ib, sh->mesh.tri, sizeof(unsigned) * 3 * (size_t)sh->mesh.ntris);
    if (s->filter_mode && sh != &s->world) {
        rtcSetGeometryIntersectFilterFunction(g, skip_own_robot);
        rtcSetGeometryOccludedFilterFunction(g, skip_own_robot);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(sh->scene, g);
    rtcReleaseGeometry(g);
    rtcSetSceneFlags(sh->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(sh->scene, RTC_BUILD_QUALITY_HIGH);
    rtcCommitScene(sh->scene);
    if (s->error[0]) {
        snprintf(err, errlen, "cannot build the Embree mesh: %s", s->error);
        return -1;
    }
    return 0;
}

/* Rotation about z by yaw, then translation: Embree's column-major 3x4. */
static void set_transform(RTCGeometry g, double x, double y, double yaw)
{
    float c = (float)cos(yaw), sn = (float)sin(yaw);
    const float m[12] = {c, sn, 0.0f, -sn, c, 0.0f, 0.0f, 0.0f, 1.0f,
                         (float)x, (float)y, 0.0f};
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m);
}

/* Attaches an instance of child as geometry id `id` of the top scene. */
static RTCGeometry add_instance(sensors_scene *s, RTCScene child, unsigned id,
                                unsigned mask, double x, double y, double yaw)
{
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_INSTANCE);
    if (!g)
        return NULL;
    rtcSetGeometryInstancedScene(g, child);
    rtcSetGeometryTimeStepCount(g, 1);
    set_transform(g, x, y, yaw);
    rtcSetGeometryMask(g, mask);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(s->top, g, id);
    return g; /* kept (not released) so that poses can be updated */
}

/* The surface of robots: the world's material "robot", else the first one. */
static int find_robot_material(const world_db *w)
{
    int m = world_find_material(w, "robot");
    return m >= 0 ? m : (w->nmaterials > 0 ? 0 : -1);
}

static bool pose_ok(double x, double y, double yaw)
{
    return isfinite(x) && isfinite(y) && isfinite(yaw);
}

const char *sensors_embree_version(void)
{
    return RTC_VERSION_STRING;
}

sensors_scene *sensors_scene_create(const world_db *w, char *err, size_t errlen)
{
    sensors_scene *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(err, errlen, "out of memory creating the sensor scene");
        return NULL;
    }
    s->w = w;
    s->nrobots = w->nrobots;
    s->filter_mode = w->nrobots > SENSORS_MASK_ROBOTS;
    s->world_geom = RTC_INVALID_GEOMETRY_ID;
    s->ngeoms = w->nrobots + 1;
    size_t nr = (size_t)(w->nrobots > 0 ? w->nrobots : 1);
    s->types = calloc((size_t)(w->ntypes > 0 ? w->ntypes : 1), sizeof *s->types);
    s->pose = calloc(nr, sizeof *s->pose);
    s->pending = calloc(nr, sizeof *s->pending);
    s->dirty = calloc(nr, sizeof *s->dirty);
    s->stale = calloc(nr, sizeof *s->stale);
    s->inst = calloc(nr, sizeof *s->inst);
    s->robot_material = calloc(nr, sizeof *s->robot_material);
    s->geom_robot = calloc((size_t)s->ngeoms, sizeof *s->geom_robot);
    s->region_box = calloc((size_t)(w->floor.nregions > 0 ? w->floor.nregions : 1),
                           sizeof *s->region_box);
    if (!s->types || !s->pose || !s->pending || !s->dirty || !s->stale || !s->inst ||
        !s->robot_material || !s->geom_robot || !s->region_box) {
        snprintf(err, errlen, "out of memory creating the sensor scene");
        sensors_scene_destroy(s);
        return NULL;
    }
    world_floor_region_boxes(w, s->region_box);
    /* One thread: builds and hits then never depend on the machine. */
    s->device = rtcNewDevice("threads=1");
    if (!s->device) {
        snprintf(err, errlen, "cannot create the Embree device (error %d)",
                 (int)rtcGetDeviceError(NULL));
        sensors_scene_destroy(s);
        return NULL;
    }
    rtcSetDeviceErrorFunction(s->device, on_embree_error, s);
    s->top = rtcNewScene(s->device);
    if (!s->top) {
        snprintf(err, errlen, "cannot create the Embree scene: %s", s->error);
        sensors_scene_destroy(s);
        return NULL;
    }
    rtcSetSceneFlags(s->top, RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(s->top, RTC_BUILD_QUALITY_LOW);

    char why[512] = "";
    if (world_mesh_world(w, &s->world.mesh, why, sizeof why) ||
        shape_build(s, &s->world, why, sizeof why)) {
        snprintf(err, errlen, "sensor scene: %s", why);
        sensors_scene_destroy(s);
        return NULL;
    }
    s->geom_robot[0] = -1;
    if (s->world.scene) {
        RTCGeometry g = add_instance(s, s->world.scene, 0, WORLD_MASK, 0.0, 0.0, 0.0);
        if (!g) {
            snprintf(err, errlen, "cannot instance the world mesh: %s", s->error);
            sensors_scene_destroy(s);
            return NULL;
        }
        /* The world instance never moves: the scene keeps the only reference. */
        rtcReleaseGeometry(g);
        s->world_geom = 0;
    }
    for (int i = 0; i < w->ntypes; i++) {
        const world_robot_type *t = &w->types[i];
        if (world_mesh_add_prism(&s->types[i].mesh, t->shape.v, t->shape.n, t->shape_bottom,
                               t->shape_top, i, why, sizeof why) ||
            shape_build(s, &s->types[i], why, sizeof why)) {
            snprintf(err, errlen, "sensor scene: robot type '%s' shape: %s", t->name, why);
            sensors_scene_destroy(s);
            return NULL;
        }
    }
    int material = find_robot_material(w);
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot *rb = &w->robots[r];
        if (rb->type < 0 || rb->type >= w->ntypes || !pose_ok(rb->x, rb->y, rb->yaw)) {
            snprintf(err, errlen, "sensor scene: robot '%s' has %s", rb->name,
                     pose_ok(rb->x, rb->y, rb->yaw) ? "no valid type" : "a non-finite pose");
            sensors_scene_destroy(s);
            return NULL;
        }
        s->pose[r][0] = s->pending[r][0] = rb->x;
        s->pose[r][1] = s->pending[r][1] = rb->y;
        s->pose[r][2] = s->pending[r][2] = rb->yaw;
        s->robot_material[r] = material;
        s->geom_robot[r + 1] = r;
        RTCScene child = s->types[rb->type].scene;
        if (!child)
            continue;
        s->inst[r] = add_instance(s, child, (unsigned)(r + 1), robot_mask(s, r), rb->x,
                                  rb->y, rb->yaw);
        if (!s->inst[r]) {
            snprintf(err, errlen, "cannot instance robot '%s': %s", rb->name, s->error);
            sensors_scene_destroy(s);
            return NULL;
        }
    }
    rtcCommitScene(s->top);
    if (s->error[0]) {
        snprintf(err, errlen, "cannot build the sensor scene: %s", s->error);
        sensors_scene_destroy(s);
        return NULL;
    }
    return s;
}

void sensors_scene_destroy(sensors_scene *s)
{
    if (!s)
        return;
    for (int r = 0; s->inst && r < s->nrobots; r++)
        if (s->inst[r])
            rtcReleaseGeometry(s->inst[r]);
    if (s->top)
        rtcReleaseScene(s->top);
    if (s->world.scene)
        rtcReleaseScene(s->world.scene);
    world_mesh_free(&s->world.mesh);
    free(s->world.plane);
    for (int i = 0; s->types && i < s->w->ntypes; i++) {
        if (s->types[i].scene)
            rtcReleaseScene(s->types[i].scene);
        world_mesh_free(&s->types[i].mesh);
        free(s->types[i].plane);
    }
    if (s->device)
        rtcReleaseDevice(s->device);
    free(s->types);
    free(s->pose);
    free(s->pending);
    free(s->dirty);
    free(s->stale);
    free(s->inst);
    free(s->robot_material);
    free(s->geom_robot);
    free(s->region_box);
    free(s);
}

void sensors_scene_set_pose(sensors_scene *s, int robot, double x, double y, double yaw)
{
    if (!s || robot < 0 || robot >= s->nrobots || !pose_ok(x, y, yaw))
        return; /* a non-finite pose is refused: the robot stays where it was */
    s->pending[robot][0] = x;
    s->pending[robot][1] = y;
    s->pending[robot][2] = yaw;
    s->dirty[robot] = true;
}

void sensors_scene_commit_poses(sensors_scene *s)
{
    for (int r = 0; r < s->nrobots; r++) {
        if (!s->dirty[r])
            continue;
        s->dirty[r] = false;
        if (!memcmp(s->pose[r], s->pending[r], sizeof s->pose[r]))
            continue;
        memcpy(s->pose[r], s->pending[r], sizeof s->pose[r]);
        if (s->inst[r]) {
            s->stale[r] = true;
            s->tree_stale = true;
        }
    }
}

/* Rebuilding the top-level tree is most of a commit's cost: it is done only
   when a ray is about to be cast that could meet a moved robot, not at every
   sample of the geometric sensors (nor ever for a world with one robot). */
void sensors_scene_sync(sensors_scene *s, int viewer)
{
    if (!s->tree_stale)
        return;
    bool seen = false;
    for (int r = 0; r < s->nrobots && !seen; r++)
        seen = s->stale[r] && r != viewer;
    if (!seen)
        return;
    for (int r = 0; r < s->nrobots; r++) {
        if (!s->stale[r])
            continue;
        s->stale[r] = false;
        set_transform(s->inst[r], s->pose[r][0], s->pose[r][1], s->pose[r][2]);
        rtcCommitGeometry(s->inst[r]);
    }
    s->tree_stale = false;
    rtcCommitScene(s->top);
}

void sensors_scene_commit(sensors_scene *s)
{
    sensors_scene_commit_poses(s);
    sensors_scene_sync(s, -1);
}

const double *sensors_scene_pose(const sensors_scene *s, int robot)
{
    return s->pose[robot];
}

int sensors_scene_get_pose(const sensors_scene *s, int robot, double pose[3])
{
    if (!s || !pose || robot < 0 || robot >= s->nrobots)
        return -1;
    memcpy(pose, s->pose[robot], sizeof s->pose[robot]);
    return 0;
}

void sensors_scene_restore_poses(sensors_scene *s, const double (*pose)[3])
{
    for (int r = 0; r < s->nrobots; r++) {
        s->dirty[r] = false;
        memcpy(s->pending[r], pose[r], sizeof s->pending[r]);
        if (!memcmp(s->pose[r], pose[r], sizeof s->pose[r]))
            continue;
        memcpy(s->pose[r], pose[r], sizeof s->pose[r]);
        if (s->inst[r]) {
            s->stale[r] = true;
            s->tree_stale = true;
        }
    }
}

double sensors_floor_t(const double org[3], const double dir[3])
{
    if (!(dir[2] < 0.0) || !(org[2] >= 0.0))
        return INFINITY;
    return org[2] / -dir[2];
}

/* Fills a floor hit at distance t. */
static void floor_hit(const sensors_scene *s, const double org[3], const double dir[3],
                      double t, sensors_hit *hit)
{
    hit->t = t;
    hit->p[0] = org[0] + t * dir[0];
    hit->p[1] = org[1] + t * dir[1];
    hit->p[2] = 0.0;
    hit->n[0] = hit->n[1] = 0.0;
    hit->n[2] = 1.0;
    hit->obstacle = hit->robot = -1;
    hit->material = world_floor_material_boxed(s->w, (const double(*)[4])s->region_box,
                                             hit->p[0], hit->p[1]);
}

/* Distance to the plane pl along the ray, or fallback if the plane disagrees. */
static double refine(const sensors_plane *pl, const double o[3], const double d[3],
                     double fallback)
{
    double den = pl->n[0] * d[0] + pl->n[1] * d[1] + pl->n[2] * d[2];
    if (fabs(den) < 1e-12)
        return fallback;
    double t = (pl->d - (pl->n[0] * o[0] + pl->n[1] * o[1] + pl->n[2] * o[2])) / den;
    /* Guard against a plane that is not where Embree hit (should not happen). */
    return fabs(t - fallback) <= 1e-4 * fmax(1.0, fallback) ? t : fallback;
}

bool sensors_scene_finish(const sensors_scene *s, const double org[3],
                          const double dir[3], double tmax, unsigned geom,
                          unsigned inst, unsigned prim, float t_embree,
                          sensors_hit *hit)
{
    double tfloor = sensors_floor_t(org, dir);
    if (geom == RTC_INVALID_GEOMETRY_ID || inst >= (unsigned)s->ngeoms) {
        if (tfloor <= tmax) {
            floor_hit(s, org, dir, tfloor, hit);
            return true;
        }
        return false;
    }
    double t, n[3];
    int robot = s->geom_robot[inst];
    if (robot < 0) {
        const sensors_plane *pl = &s->world.plane[prim];
        t = refine(pl, org, dir, (double)t_embree);
        memcpy(n, pl->n, sizeof n);
        hit->obstacle = s->world.mesh.owner[prim];
        hit->robot = -1;
        hit->material = s->w->obstacles[hit->obstacle].material;
    } else {
        /* Into the robot's frame: the planes are kept there. */
        const double *ps = s->pose[robot];
        double c = cos(ps[2]), sn = sin(ps[2]);
        double ox = org[0] - ps[0], oy = org[1] - ps[1];
        double o[3] = {c * ox + sn * oy, -sn * ox + c * oy, org[2]};
        double d[3] = {c * dir[0] + sn * dir[1], -sn * dir[0] + c * dir[1], dir[2]};
        const sensors_plane *pl = &s->types[s->w->robots[robot].type].plane[prim];
        t = refine(pl, o, d, (double)t_embree);
        n[0] = c * pl->n[0] - sn * pl->n[1];
        n[1] = sn * pl->n[0] + c * pl->n[1];
        n[2] = pl->n[2];
        hit->obstacle = -1;
        hit->robot = robot;
        hit->material = s->robot_material[robot];
    }
    if (tfloor < t) {
        if (tfloor > tmax)
            return false;
        floor_hit(s, org, dir, tfloor, hit);
        return true;
    }
    if (t > tmax)
        return false;
    hit->t = t;
    for (int i = 0; i < 3; i++)
        hit->p[i] = org[i] + t * dir[i];
    /* Face the side the ray came from. */
    double side = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0.0 ? -1.0 : 1.0;
    for (int i = 0; i < 3; i++)
        hit->n[i] = side * n[i];
    return true;
}

float sensors_ray_far(const double org[3], const double dir[3], double tmax)
{
    double f = fmin(tmax, sensors_floor_t(org, dir) * (1.0 + 1e-6));
    return f >= (double)FLT_MAX ? INFINITY : (float)f;
}

static bool finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

bool sensors_cast(const sensors_scene *s, const double org[3], const double dir[3],
                  double tmax, int ignore, sensors_hit *hit)
{
    if (!finite3(org) || !finite3(dir) || isnan(tmax) || !(tmax >= 0.0))
        return false;
    sensors_ctx ctx;
    sensors_scene_ctx(s, ignore, false, &ctx);
    struct RTCRayHit rh;
    rh.ray.org_x = (float)org[0];
    rh.ray.org_y = (float)org[1];
    rh.ray.org_z = (float)org[2];
    rh.ray.dir_x = (float)dir[0];
    rh.ray.dir_y = (float)dir[1];
    rh.ray.dir_z = (float)dir[2];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = sensors_ray_far(org, dir, tmax);
    rh.ray.time = 0.0f;
    rh.ray.mask = sensors_scene_ray_mask(s, ignore);
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s->top, &ctx.rtc, &rh);
    return sensors_scene_finish(s, org, dir, tmax, rh.hit.geomID, rh.hit.instID[0],
                                rh.hit.primID, rh.ray.tfar, hit);
}

void sensors_scene_cast_fan(const sensors_scene *s, const double org[3],
                            const double (*dirs)[3], int n, double tmax, int ignore,
                            sensors_hit *hits, bool *found)
{
    sensors_ctx ctx;
    sensors_scene_ctx(s, ignore, true, &ctx);
    unsigned mask = sensors_scene_ray_mask(s, ignore);
    bool org_ok = finite3(org);
    for (int b = 0; b < n; b += 16) {
        int m = n - b < 16 ? n - b : 16;
        _Alignas(64) int valid[16];
        _Alignas(64) struct RTCRayHit16 rh;
        for (int i = 0; i < 16; i++) {
            const double *d = dirs[b + (i < m ? i : 0)];
            valid[i] = i < m && org_ok && finite3(d) ? -1 : 0;
            sensors_packet_lane(&rh, i, org, d, valid[i] ? sensors_ray_far(org, d, tmax) : 0.0f,
                                mask);
        }
        rtcIntersect16(valid, s->top, &ctx.rtc, &rh);
        for (int i = 0; i < m; i++)
            found[b + i] = valid[i] &&
                           sensors_scene_finish(s, org, dirs[b + i], tmax, rh.hit.geomID[i],
                                                rh.hit.instID[0][i], rh.hit.primID[i],
                                                rh.ray.tfar[i], &hits[b + i]);
    }
}

const char *sensors_surface_name(const sensors_scene *s, int obstacle, int robot)
{
    if (obstacle >= 0 && obstacle < s->w->nobstacles)
        return s->w->obstacles[obstacle].name;
    if (robot >= 0 && robot < s->w->nrobots)
        return s->w->robots[robot].name;
    return "floor";
}
