/*
 * mesh.c - the one mesh builder: extruded polygons as triangles with outward
 * normals, for Embree, ODE and OpenGL alike.
 *
 * Each prism has a bottom ring of vertices (indices base .. base+n-1) and a
 * top ring (base+n .. base+2n-1). Walls are quads split in two triangles;
 * caps come from GLU's tessellator, which needs no GL context and handles
 * concave outlines. Walls and caps share the ring vertices, so the mesh of
 * one prism is closed: every edge belongs to exactly two triangles.
 */
#include <GL/glu.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "world.h"

/* A vertex as handed to the tessellator: coordinates and its ring index. */
typedef struct tess_vertex {
    GLdouble xyz[3];
    int index;
} tess_vertex;

/* What the tessellator callbacks collect: triangles as ring indices. */
typedef struct tess_ctx {
    int *tri;      /* 3 * ntri ring indices */
    int ntri, cap; /* triangles stored, room for */
    int count;     /* vertices seen in the current GL_TRIANGLES run */
    GLenum error;  /* first tessellator error, 0 if none */
    bool combined; /* the tessellator wanted a new vertex: not simple */
} tess_ctx;

static void GLAPIENTRY cb_begin(GLenum type, void *data)
{
    tess_ctx *c = data;
    /* With an edge-flag callback set, GLU emits only GL_TRIANGLES. */
    if (type != GL_TRIANGLES && !c->error)
        c->error = GLU_TESS_ERROR1;
    c->count = 0;
}

static void GLAPIENTRY cb_vertex(void *vertex, void *data)
{
    tess_ctx *c = data;
    const tess_vertex *tv = vertex;
    if (c->ntri * 3 + c->count >= c->cap * 3) {
        if (!c->error)
            c->error = GLU_OUT_OF_MEMORY;
        return;
    }
    c->tri[c->ntri * 3 + c->count] = tv->index;
    if (++c->count == 3) {
        c->ntri++;
        c->count = 0;
    }
}

static void GLAPIENTRY cb_end(void *data)
{
    (void)data;
}

/* Present only so that GLU gives separate triangles (no fans or strips). */
static void GLAPIENTRY cb_edge_flag(GLboolean flag, void *data)
{
    (void)flag;
    (void)data;
}

static void GLAPIENTRY cb_combine(GLdouble coords[3], void *vertex_data[4],
                                  GLfloat weight[4], void **out, void *data)
{
    tess_ctx *c = data;
    (void)coords;
    (void)weight;
    /* A simple polygon never needs one; refuse rather than break the walls. */
    c->combined = true;
    *out = vertex_data[0];
}

static void GLAPIENTRY cb_error(GLenum code, void *data)
{
    tess_ctx *c = data;
    if (!c->error)
        c->error = code;
}

/* Twice the signed area of triangle t of the cap. */
static double tri_area2(const world_vec2 *v, const int *t)
{
    world_vec2 a = v[t[0]], b = v[t[1]], c = v[t[2]];
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/* Makes triangle t counter-clockwise seen from +z. */
static void orient_ccw(const world_vec2 *v, int *t)
{
    if (tri_area2(v, t) < 0.0) {
        int s = t[1];
        t[1] = t[2];
        t[2] = s;
    }
}

/*
 * The tessellator may emit a zero-area triangle (a, c, b) when vertex c lies
 * on the diagonal ab. Flipping ab in the quad it forms with the neighbour
 * (a, b, d) gives (a, c, d) and (c, b, d), which cover the same area without
 * slivers. Repeated a bounded number of times, in a fixed order.
 */
static void remove_slivers(const world_vec2 *v, int *tri, int ntri)
{
    for (int pass = 0; pass < 2 * ntri; pass++) {
        int k = 0;
        while (k < ntri && tri_area2(v, &tri[3 * k]) != 0.0)
            k++;
        if (k == ntri)
            return;
        int *t = &tri[3 * k];
        /* c is the vertex between the other two along their line. */
        int ci = 0;
        for (int i = 0; i < 3; i++) {
            world_vec2 p = v[t[i]], q = v[t[(i + 1) % 3]], r = v[t[(i + 2) % 3]];
            if ((p.x - q.x) * (p.x - r.x) + (p.y - q.y) * (p.y - r.y) < 0.0)
                ci = i;
        }
        int c = t[ci], a = t[(ci + 1) % 3], b = t[(ci + 2) % 3];
        int nk = -1, d = -1;
        for (int j = 0; j < ntri && nk < 0; j++) {
            int *u = &tri[3 * j];
            if (j == k)
                continue;
            bool ha = u[0] == a || u[1] == a || u[2] == a;
            bool hb = u[0] == b || u[1] == b || u[2] == b;
            if (ha && hb) {
                nk = j;
                d = u[0] != a && u[0] != b ? u[0] : u[1] != a && u[1] != b ? u[1] : u[2];
            }
        }
        if (nk < 0)
            return; /* ab is on the outline: nothing to flip against */
        int *u = &tri[3 * nk];
        t[0] = a, t[1] = c, t[2] = d;
        u[0] = c, u[1] = b, u[2] = d;
        orient_ccw(v, t);
        orient_ccw(v, u);
    }
}

/*
 * Triangulates the counter-clockwise polygon v[0..n) into n-2 triangles of
 * indices 0..n-1, each counter-clockwise seen from +z. 0 or -1 with err.
 */
static int triangulate(const world_vec2 *v, int n, int *tri, char *err, size_t errlen)
{
    tess_vertex *tv = malloc(sizeof *tv * (size_t)n);
    GLUtesselator *tess = gluNewTess();
    if (!tv || !tess) {
        free(tv);
        if (tess)
            gluDeleteTess(tess);
        snprintf(err, errlen, "out of memory tessellating a %d-vertex polygon", n);
        return -1;
    }
    tess_ctx c = {.tri = tri, .cap = n - 2};
    gluTessCallback(tess, GLU_TESS_BEGIN_DATA, (_GLUfuncptr)cb_begin);
    gluTessCallback(tess, GLU_TESS_VERTEX_DATA, (_GLUfuncptr)cb_vertex);
    gluTessCallback(tess, GLU_TESS_END_DATA, (_GLUfuncptr)cb_end);
    gluTessCallback(tess, GLU_TESS_EDGE_FLAG_DATA, (_GLUfuncptr)cb_edge_flag);
    gluTessCallback(tess, GLU_TESS_COMBINE_DATA, (_GLUfuncptr)cb_combine);
    gluTessCallback(tess, GLU_TESS_ERROR_DATA, (_GLUfuncptr)cb_error);
    gluTessProperty(tess, GLU_TESS_WINDING_RULE, GLU_TESS_WINDING_ODD);
    gluTessNormal(tess, 0.0, 0.0, 1.0);
    gluTessBeginPolygon(tess, &c);
    gluTessBeginContour(tess);
    for (int i = 0; i < n; i++) {
        tv[i] = (tess_vertex){{v[i].x, v[i].y, 0.0}, i};
        gluTessVertex(tess, tv[i].xyz, &tv[i]);
    }
    gluTessEndContour(tess);
    gluTessEndPolygon(tess);
    gluDeleteTess(tess);
    free(tv);

    if (c.error || c.combined || c.ntri != n - 2) {
        snprintf(err, errlen,
                 "cannot triangulate the %d-vertex polygon (%s); is it simple, "
                 "with no repeated or touching vertices?",
                 n, c.error ? (const char *)gluErrorString(c.error)
                            : c.combined ? "it touches itself" : "wrong triangle count");
        return -1;
    }
    /* Orient every triangle counter-clockwise seen from above. */
    for (int k = 0; k < c.ntri; k++)
        orient_ccw(v, &tri[3 * k]);
    remove_slivers(v, tri, c.ntri);
    return 0;
}

/* Grows every array of m to hold add_v more vertices and add_t more triangles. */
static int mesh_reserve(world_mesh *m, int add_v, int add_t)
{
    size_t nv = (size_t)(m->nverts + add_v), nt = (size_t)(m->ntris + add_t);
    float *xyz = realloc(m->xyz, sizeof *xyz * 3 * nv);
    if (xyz)
        m->xyz = xyz;
    uint32_t *tri = realloc(m->tri, sizeof *tri * 3 * nt);
    if (tri)
        m->tri = tri;
    float *normal = realloc(m->normal, sizeof *normal * 3 * nt);
    if (normal)
        m->normal = normal;
    int32_t *owner = realloc(m->owner, sizeof *owner * nt);
    if (owner)
        m->owner = owner;
    return xyz && tri && normal && owner ? 0 : -1;
}

static void put_tri(world_mesh *m, uint32_t a, uint32_t b, uint32_t c, float nx,
                    float ny, float nz, int32_t owner)
{
    int k = m->ntris++;
    m->tri[3 * k] = a;
    m->tri[3 * k + 1] = b;
    m->tri[3 * k + 2] = c;
    m->normal[3 * k] = nx;
    m->normal[3 * k + 1] = ny;
    m->normal[3 * k + 2] = nz;
    m->owner[k] = owner;
}

int world_mesh_add_prism(world_mesh *m, const world_vec2 *v, int n, double zb,
                       double zt, int32_t owner, char *err, size_t errlen)
{
    if (!v || n < 3) {
        snprintf(err, errlen, "a prism needs a polygon of at least 3 vertices, got %d", n);
        return -1;
    }
    if (!isfinite(zb) || !isfinite(zt) || !(zb < zt)) {
        snprintf(err, errlen, "prism heights must be finite with bottom < top, got [%g, %g] m",
                 zb, zt);
        return -1;
    }
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i].x) || !isfinite(v[i].y)) {
            snprintf(err, errlen, "polygon vertex %d is not a finite number", i);
            return -1;
        }
    double area = world_polygon_area(v, n);
    bool crossed = world_polygon_self_intersects(v, n);
    if (crossed || area == 0.0) {
        snprintf(err, errlen, "polygon of %d vertices is %s", n,
                 crossed ? "self-intersecting" : "degenerate (zero area)");
        return -1;
    }
    /* Work on a counter-clockwise copy so walls face outwards. */
    world_vec2 *p = malloc(sizeof *p * (size_t)n);
    int *tri = malloc(sizeof *tri * 3 * (size_t)(n - 2));
    if (!p || !tri) {
        free(p);
        free(tri);
        snprintf(err, errlen, "out of memory building a %d-vertex prism", n);
        return -1;
    }
    for (int i = 0; i < n; i++)
        p[i] = area > 0.0 ? v[i] : v[n - 1 - i];
    if (triangulate(p, n, tri, err, errlen)) {
        free(p);
        free(tri);
        return -1;
    }
    if (mesh_reserve(m, 2 * n, 2 * n + 2 * (n - 2))) {
        snprintf(err, errlen, "out of memory building a %d-vertex prism", n);
        free(p);
        free(tri);
        return -1;
    }

    uint32_t base = (uint32_t)m->nverts;
    for (int i = 0; i < n; i++) {
        float *b = &m->xyz[3 * (base + (uint32_t)i)];
        float *t = &m->xyz[3 * (base + (uint32_t)(n + i))];
        b[0] = t[0] = (float)p[i].x;
        b[1] = t[1] = (float)p[i].y;
        b[2] = (float)zb;
        t[2] = (float)zt;
    }
    m->nverts += 2 * n;

    /* Walls: edge i -> i+1 of a CCW outline faces (dy, -dx). */
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double dx = p[j].x - p[i].x, dy = p[j].y - p[i].y, len = hypot(dx, dy);
        float nx = (float)(dy / len), ny = (float)(-dx / len);
        uint32_t bi = base + (uint32_t)i, bj = base + (uint32_t)j;
        uint32_t ti = bi + (uint32_t)n, tj = bj + (uint32_t)n;
        put_tri(m, bi, bj, tj, nx, ny, 0.0f, owner);
        put_tri(m, bi, tj, ti, nx, ny, 0.0f, owner);
    }
    /* Caps: the top as triangulated (CCW from above), the bottom reversed. */
    for (int k = 0; k < n - 2; k++) {
        uint32_t a = (uint32_t)tri[3 * k], b = (uint32_t)tri[3 * k + 1],
                 c = (uint32_t)tri[3 * k + 2];
        put_tri(m, base + (uint32_t)n + a, base + (uint32_t)n + b, base + (uint32_t)n + c,
                0.0f, 0.0f, 1.0f, owner);
        put_tri(m, base + a, base + c, base + b, 0.0f, 0.0f, -1.0f, owner);
    }
    free(p);
    free(tri);
    return 0;
}

int world_mesh_world(const world_db *w, world_mesh *m, char *err, size_t errlen)
{
    memset(m, 0, sizeof *m);
    for (int i = 0; i < w->nobstacles; i++) {
        const world_obstacle *o = &w->obstacles[i];
        char why[256] = "";
        if (world_mesh_add_prism(m, o->shape.v, o->shape.n, o->z_bottom, o->z_top,
                               (int32_t)i, why, sizeof why)) {
            snprintf(err, errlen, "%s:%d:%d: obstacle '%s': %s", w->path, o->line,
                     o->col > 0 ? o->col : 1, o->name, why);
            world_mesh_free(m);
            return -1;
        }
    }
    return 0;
}

void world_mesh_free(world_mesh *m)
{
    if (!m)
        return;
    free(m->xyz);
    free(m->tri);
    free(m->normal);
    free(m->owner);
    memset(m, 0, sizeof *m);
}
