/*
 * plant_shape.c - outlines as convex pieces, for the chassis contacts.
 *
 * A convex outline is one piece. A concave one is cut into the triangles of
 * its cap, as the mesh builder triangulates it (the one triangulation every
 * user shares), with the triangles' corners taken back from the outline's
 * own vertices in double precision.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_priv.h"

static bool convex_ccw(const world_vec2 *v, int n)
{
    for (int i = 0; i < n; i++) {
        world_vec2 a = v[i], b = v[(i + 1) % n], c = v[(i + 2) % n];
        if ((b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x) < 0)
            return false;
    }
    return true;
}

static void boxes(plant_shape *s)
{
    s->all[0] = s->all[1] = INFINITY;
    s->all[2] = s->all[3] = -INFINITY;
    for (int k = 0; k < s->npieces; k++) {
        double *b = s->box[k];
        b[0] = b[1] = INFINITY;
        b[2] = b[3] = -INFINITY;
        for (int i = s->start[k]; i < s->start[k + 1]; i++) {
            b[0] = fmin(b[0], s->v[i].x);
            b[1] = fmin(b[1], s->v[i].y);
            b[2] = fmax(b[2], s->v[i].x);
            b[3] = fmax(b[3], s->v[i].y);
        }
        s->all[0] = fmin(s->all[0], b[0]);
        s->all[1] = fmin(s->all[1], b[1]);
        s->all[2] = fmax(s->all[2], b[2]);
        s->all[3] = fmax(s->all[3], b[3]);
    }
}

static int alloc(plant_shape *s, int npieces, int nverts)
{
    memset(s, 0, sizeof *s);
    s->npieces = npieces;
    s->start = malloc(sizeof *s->start * (size_t)(npieces + 1));
    s->v = malloc(sizeof *s->v * (size_t)nverts);
    s->box = malloc(sizeof *s->box * (size_t)npieces);
    return s->start && s->v && s->box ? 0 : -1;
}

int plant_shape_make(plant_shape *s, const world_vec2 *v, int n, char *err, size_t errlen)
{
    bool ccw = world_polygon_area(v, n) > 0;
    world_vec2 *p = malloc(sizeof *p * (size_t)n);
    if (!p)
        goto oom;
    for (int i = 0; i < n; i++)
        p[i] = ccw ? v[i] : v[n - 1 - i];
    if (convex_ccw(p, n)) {
        if (alloc(s, 1, n)) {
            free(p);
            goto oom;
        }
        memcpy(s->v, p, sizeof *p * (size_t)n);
        s->start[0] = 0;
        s->start[1] = n;
        free(p);
        boxes(s);
        return 0;
    }
    /* The mesh's top cap: triangles 2n + 2k over the top ring n .. 2n-1. */
    world_mesh m;
    memset(&m, 0, sizeof m);
    if (world_mesh_add_prism(&m, p, n, 0.0, 1.0, 0, err, errlen)) {
        free(p);
        return -1;
    }
    int ntri = n - 2;
    if (alloc(s, ntri, 3 * ntri)) {
        world_mesh_free(&m);
        free(p);
        goto oom;
    }
    for (int k = 0; k < ntri; k++) {
        const uint32_t *t = &m.tri[3 * (2 * n + 2 * k)];
        s->start[k] = 3 * k;
        for (int j = 0; j < 3; j++)
            s->v[3 * k + j] = p[t[j] - (uint32_t)n];
    }
    s->start[ntri] = 3 * ntri;
    world_mesh_free(&m);
    free(p);
    boxes(s);
    return 0;
oom:
    snprintf(err, errlen, "plant: out of memory cutting a %d-vertex outline", n);
    return -1;
}

int plant_shape_copy(plant_shape *dst, const plant_shape *src)
{
    int nv = src->start[src->npieces];
    if (alloc(dst, src->npieces, nv))
        return -1;
    memcpy(dst->start, src->start, sizeof *src->start * (size_t)(src->npieces + 1));
    memcpy(dst->v, src->v, sizeof *src->v * (size_t)nv);
    memcpy(dst->box, src->box, sizeof *src->box * (size_t)src->npieces);
    memcpy(dst->all, src->all, sizeof src->all);
    return 0;
}

void plant_shape_place(plant_shape *dst, const plant_shape *src, double x, double y,
                       double yaw)
{
    double c = cos(yaw), s = sin(yaw);
    for (int i = 0; i < src->start[src->npieces]; i++) {
        world_vec2 v = src->v[i];
        dst->v[i] = (world_vec2){x + c * v.x - s * v.y, y + s * v.x + c * v.y};
    }
    boxes(dst);
}

void plant_shape_free(plant_shape *s)
{
    free(s->start);
    free(s->v);
    free(s->box);
    memset(s, 0, sizeof *s);
}
