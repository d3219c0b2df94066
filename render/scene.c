/* scene.c - builds the world's vertex buffers once per render context. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl_scene_priv.h"

void render_vbuf_push(render_vbuf *b, float x, float y, float z, const float n[3],
                      const unsigned char c[4])
{
    if (b->failed)
        return;
    if (b->n == b->cap) {
        int cap = b->cap ? 2 * b->cap : 256;
        render_vtx *v = realloc(b->v, sizeof *v * (size_t)cap);
        if (!v) {
            b->failed = true;
            return;
        }
        b->v = v;
        b->cap = cap;
    }
    render_vtx *t = &b->v[b->n++];
    t->p[0] = x;
    t->p[1] = y;
    t->p[2] = z;
    memcpy(t->n, n, sizeof t->n);
    /* In the framebuffer's channel order (RENDER_GL_SWAP_RB). */
    t->c[0] = c[RENDER_GL_SWAP_RB ? 2 : 0];
    t->c[1] = c[1];
    t->c[2] = c[RENDER_GL_SWAP_RB ? 0 : 2];
    t->c[3] = c[3];
}

void render_vbuf_free(render_vbuf *b)
{
    free(b->v);
    memset(b, 0, sizeof *b);
}

/* Points the fixed-function arrays at interleaved vertices (in a VBO when base is an offset). */
static void set_arrays(const render_glfn *gl, const char *base, bool colors)
{
    gl->EnableClientState(GL_VERTEX_ARRAY);
    gl->EnableClientState(GL_NORMAL_ARRAY);
    gl->VertexPointer(3, GL_FLOAT, sizeof(render_vtx), base + offsetof(render_vtx, p));
    gl->NormalPointer(GL_FLOAT, sizeof(render_vtx), base + offsetof(render_vtx, n));
    if (colors) {
        gl->EnableClientState(GL_COLOR_ARRAY);
        gl->ColorPointer(4, GL_UNSIGNED_BYTE, sizeof(render_vtx), base + offsetof(render_vtx, c));
    } else {
        gl->DisableClientState(GL_COLOR_ARRAY);
    }
}

void render_batch_draw(const render_glfn *gl, const render_batch *b)
{
    if (!b->count)
        return;
    gl->BindBuffer(GL_ARRAY_BUFFER, b->vbo);
    set_arrays(gl, NULL, b->colors);
    gl->DrawArrays(b->mode, 0, b->count);
    gl->BindBuffer(GL_ARRAY_BUFFER, 0);
}

void render_vbuf_draw(const render_glfn *gl, const render_vbuf *b, GLenum mode)
{
    if (!b->n)
        return;
    gl->BindBuffer(GL_ARRAY_BUFFER, 0);
    set_arrays(gl, (const char *)b->v, true);
    gl->DrawArrays(mode, 0, b->n);
}

/* Moves a CPU buffer into a VBO (and frees it). */
static int upload(const render_glfn *gl, render_vbuf *vb, GLenum mode, bool colors,
                  render_batch *out, char *err, size_t errlen)
{
    if (vb->failed) {
        render_vbuf_free(vb);
        snprintf(err, errlen, "out of memory building the GL scene");
        return -1;
    }
    out->mode = mode;
    out->colors = colors;
    out->count = vb->n;
    if (vb->n) {
        gl->GenBuffers(1, &out->vbo);
        gl->BindBuffer(GL_ARRAY_BUFFER, out->vbo);
        gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(render_vtx) * (size_t)vb->n), vb->v,
                       GL_STATIC_DRAW);
        gl->BindBuffer(GL_ARRAY_BUFFER, 0);
    }
    render_vbuf_free(vb);
    return 0;
}

unsigned char render_srgb(double c)
{
    c = c < 0.0 ? 0.0 : c > 1.0 ? 1.0 : c;
    double s = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
    return (unsigned char)lrint(255.0 * s);
}

void render_material_rgba(const world_db *w, int material, double factor, unsigned char c[4])
{
    static const float grey[3] = {0.5f, 0.5f, 0.5f};
    const float *col = material >= 0 && material < w->nmaterials ? w->materials[material].color
                                                                 : grey;
    for (int i = 0; i < 3; i++)
        c[i] = render_srgb(factor * col[i]);
    c[3] = 255;
}

static const float up[3] = {0.0f, 0.0f, 1.0f};

/* Two triangles of the quad a, b, c, d (counter-clockwise seen from above). */
static void push_quad(render_vbuf *b, const double q[4][2], double z, const unsigned char c[4])
{
    static const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++)
        render_vbuf_push(b, (float)q[order[i]][0], (float)q[order[i]][1], (float)z, up, c);
}

/* The up-facing caps of a polygon, laid on the floor (regions). */
static int push_polygon(render_vbuf *b, const world_polygon *poly, const unsigned char c[4],
                        char *err, size_t errlen)
{
    world_mesh m = {0};
    if (world_mesh_add_prism(&m, poly->v, poly->n, 0.0, 1.0, 0, err, errlen)) {
        world_mesh_free(&m);
        return -1;
    }
    for (int t = 0; t < m.ntris; t++) {
        if (m.normal[3 * t + 2] < 0.5f)
            continue;
        for (int k = 0; k < 3; k++) {
            const float *p = &m.xyz[3 * m.tri[3 * t + k]];
            render_vbuf_push(b, p[0], p[1], 0.0f, up, c);
        }
    }
    world_mesh_free(&m);
    return 0;
}

/* Floor, regions, grid and transponders. */
static int build_floor(render_scene *s, const render_glfn *gl, const world_db *w, char *err,
                       size_t errlen)
{
    const world_floor *f = &w->floor;
    unsigned char c[4];
    render_vbuf b = {0};
    render_material_rgba(w, f->material, 1.0, c);
    double q[4][2] = {{f->min.x, f->min.y}, {f->max.x, f->min.y}, {f->max.x, f->max.y},
                      {f->min.x, f->max.y}};
    push_quad(&b, q, 0.0, c);
    if (upload(gl, &b, GL_TRIANGLES, true, &s->floor, err, errlen))
        return -1;

    for (int i = 0; i < f->nregions; i++) {
        render_material_rgba(w, f->regions[i].material, 1.0, c);
        if (push_polygon(&b, &f->regions[i].shape, c, err, errlen)) {
            render_vbuf_free(&b);
            return -1;
        }
    }
    if (upload(gl, &b, GL_TRIANGLES, true, &s->regions, err, errlen))
        return -1;

    const world_grid *g = &f->grid;
    static const unsigned char paint[4] = {235, 235, 220, 255};
    if (g->enabled && g->spacing > 0.0) {
        for (int fam = 0; fam < 2; fam++) {
            double a = g->orientation + fam * (M_PI / 2.0);
            double ux = cos(a), uy = sin(a), nx = -uy, ny = ux;
            /* Offsets (across) and extents (along) of the floor corners. */
            double smin = INFINITY, smax = -INFINITY, tmin = INFINITY, tmax = -INFINITY;
            for (int k = 0; k < 4; k++) {
                double dx = q[k][0] - g->origin.x, dy = q[k][1] - g->origin.y;
                double sv = dx * nx + dy * ny, tv = dx * ux + dy * uy;
                smin = fmin(smin, sv);
                smax = fmax(smax, sv);
                tmin = fmin(tmin, tv);
                tmax = fmax(tmax, tv);
            }
            double hw = 0.5 * g->line_width;
            long j0 = lround(ceil((smin - hw) / g->spacing)), j1 = lround(floor((smax + hw) / g->spacing));
            for (long j = j0; j <= j1; j++) {
                double ox = g->origin.x + (double)j * g->spacing * nx;
                double oy = g->origin.y + (double)j * g->spacing * ny;
                double l[4][2] = {
                    {ox + tmin * ux - hw * nx, oy + tmin * uy - hw * ny},
                    {ox + tmax * ux - hw * nx, oy + tmax * uy - hw * ny},
                    {ox + tmax * ux + hw * nx, oy + tmax * uy + hw * ny},
                    {ox + tmin * ux + hw * nx, oy + tmin * uy + hw * ny},
                };
                push_quad(&b, l, 0.0, paint);
            }
        }
    }
    if (upload(gl, &b, GL_TRIANGLES, true, &s->grid, err, errlen))
        return -1;

    /* Transponders: amber discs of 0.1 m radius around a dark centre. */
    static const unsigned char amber[4] = {240, 170, 30, 255}, dark[4] = {90, 60, 10, 255};
    enum { SEG = 20 };
    for (int i = 0; i < f->ntransponders; i++) {
        const world_transponder *t = &f->transponders[i];
        for (int ring = 0; ring < 2; ring++) {
            double r = ring ? 0.03 : 0.1;
            for (int k = 0; k < SEG; k++) {
                double a0 = 2.0 * M_PI * k / SEG, a1 = 2.0 * M_PI * (k + 1) / SEG;
                const unsigned char *col = ring ? dark : amber;
                render_vbuf_push(&b, (float)t->p.x, (float)t->p.y, 0.0f, up, col);
                render_vbuf_push(&b, (float)(t->p.x + r * cos(a0)), (float)(t->p.y + r * sin(a0)), 0.0f, up, col);
                render_vbuf_push(&b, (float)(t->p.x + r * cos(a1)), (float)(t->p.y + r * sin(a1)), 0.0f, up, col);
            }
        }
    }
    return upload(gl, &b, GL_TRIANGLES, true, &s->transponders, err, errlen);
}

/* Obstacles: the lit mesh, the height-shaded caps and the outlines. */
static int build_obstacles(render_scene *s, const render_glfn *gl, const world_db *w,
                           char *err, size_t errlen)
{
    world_mesh m = {0};
    if (world_mesh_world(w, &m, err, errlen)) {
        world_mesh_free(&m);
        return -1;
    }
    render_vbuf lit = {0}, caps = {0}, lines = {0};
    for (int t = 0; t < m.ntris; t++) {
        const world_obstacle *o = &w->obstacles[m.owner[t]];
        const float *n = &m.normal[3 * t];
        unsigned char c[4];
        render_material_rgba(w, o->material, 1.0, c);
        for (int k = 0; k < 3; k++) {
            const float *p = &m.xyz[3 * m.tri[3 * t + k]];
            render_vbuf_push(&lit, p[0], p[1], p[2], n, c);
        }
        if (n[2] < 0.5f)
            continue;
        /* Plan view: taller obstacles are lighter (55 % at the floor, 100 % at the top). */
        render_material_rgba(w, o->material, 0.55 + 0.45 * fmin(1.0, o->z_top / s->ztop), c);
        for (int k = 0; k < 3; k++) {
            const float *p = &m.xyz[3 * m.tri[3 * t + k]];
            render_vbuf_push(&caps, p[0], p[1], p[2], n, c);
        }
    }
    world_mesh_free(&m);
    static const unsigned char edge[4] = {30, 30, 30, 255};
    for (int i = 0; i < w->nobstacles; i++) {
        const world_obstacle *o = &w->obstacles[i];
        for (int k = 0; k < o->shape.n; k++) {
            const world_vec2 *a = &o->shape.v[k], *b = &o->shape.v[(k + 1) % o->shape.n];
            render_vbuf_push(&lines, (float)a->x, (float)a->y, (float)o->z_top, up, edge);
            render_vbuf_push(&lines, (float)b->x, (float)b->y, (float)o->z_top, up, edge);
        }
    }
    int rc = upload(gl, &lit, GL_TRIANGLES, true, &s->obstacles, err, errlen);
    rc = rc ? rc : upload(gl, &caps, GL_TRIANGLES, true, &s->caps, err, errlen);
    rc = rc ? rc : upload(gl, &lines, GL_LINES, true, &s->outlines, err, errlen);
    render_vbuf_free(&lit);
    render_vbuf_free(&caps);
    render_vbuf_free(&lines);
    return rc;
}

/* A robot type's chassis prism, outline and heading arrow, in the robot frame. */
static int build_type(render_type_geom *g, const render_glfn *gl, const world_robot_type *t,
                      char *err, size_t errlen)
{
    static const unsigned char white[4] = {255, 255, 255, 255};
    world_mesh m = {0};
    if (world_mesh_add_prism(&m, t->shape.v, t->shape.n, t->shape_bottom, t->shape_top, 0, err,
                           errlen)) {
        world_mesh_free(&m);
        return -1;
    }
    render_vbuf b = {0};
    for (int i = 0; i < m.ntris; i++)
        for (int k = 0; k < 3; k++) {
            const float *p = &m.xyz[3 * m.tri[3 * i + k]];
            render_vbuf_push(&b, p[0], p[1], p[2], &m.normal[3 * i], white);
        }
    world_mesh_free(&m);
    if (upload(gl, &b, GL_TRIANGLES, false, &g->chassis, err, errlen))
        return -1;
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    float top = (float)t->shape_top + 0.002f;
    for (int k = 0; k < t->shape.n; k++) {
        const world_vec2 *a = &t->shape.v[k], *c = &t->shape.v[(k + 1) % t->shape.n];
        render_vbuf_push(&b, (float)a->x, (float)a->y, top, up, white);
        render_vbuf_push(&b, (float)c->x, (float)c->y, top, up, white);
        xmin = fmin(xmin, a->x);
        xmax = fmax(xmax, a->x);
        ymin = fmin(ymin, a->y);
        ymax = fmax(ymax, a->y);
    }
    if (upload(gl, &b, GL_LINES, false, &g->outline, err, errlen))
        return -1;
    /* An arrow on the top, pointing forward, over the front half of the shape. */
    double len = xmax - xmin, half = 0.3 * (ymax - ymin);
    double tip = xmax - 0.08 * len, base = xmin + 0.55 * len;
    render_vbuf_push(&b, (float)tip, 0.0f, top, up, white);
    render_vbuf_push(&b, (float)base, (float)half, top, up, white);
    render_vbuf_push(&b, (float)base, (float)-half, top, up, white);
    return upload(gl, &b, GL_TRIANGLES, false, &g->arrow, err, errlen);
}

/* A unit wheel with four dark and four grey tread segments, so that spin shows. */
static int build_wheel(render_scene *s, const render_glfn *gl, char *err, size_t errlen)
{
    enum { SEG = 32 };
    static const unsigned char tyre[4] = {35, 35, 38, 255}, mark[4] = {110, 110, 115, 255},
                               hub[4] = {150, 150, 155, 255};
    render_vbuf b = {0};
    for (int k = 0; k < SEG; k++) {
        double a0 = 2.0 * M_PI * k / SEG, a1 = 2.0 * M_PI * (k + 1) / SEG, am = 0.5 * (a0 + a1);
        /* Around the y axis: x = cos a, z = sin a. */
        float x0 = (float)cos(a0), z0 = (float)sin(a0), x1 = (float)cos(a1), z1 = (float)sin(a1);
        float n[3] = {(float)cos(am), 0.0f, (float)sin(am)};
        const unsigned char *c = (k / (SEG / 8)) % 2 ? mark : tyre;
        render_vbuf_push(&b, x0, -0.5f, z0, n, c);
        render_vbuf_push(&b, x1, 0.5f, z1, n, c);
        render_vbuf_push(&b, x1, -0.5f, z1, n, c);
        render_vbuf_push(&b, x0, -0.5f, z0, n, c);
        render_vbuf_push(&b, x0, 0.5f, z0, n, c);
        render_vbuf_push(&b, x1, 0.5f, z1, n, c);
        for (int side = -1; side <= 1; side += 2) {
            float ns[3] = {0.0f, (float)side, 0.0f}, y = 0.5f * (float)side;
            const unsigned char *hc = k % 8 < 2 ? tyre : hub;
            render_vbuf_push(&b, 0.0f, y, 0.0f, ns, hc);
            render_vbuf_push(&b, side > 0 ? x0 : x1, y, side > 0 ? z0 : z1, ns, hc);
            render_vbuf_push(&b, side > 0 ? x1 : x0, y, side > 0 ? z1 : z0, ns, hc);
        }
    }
    return upload(gl, &b, GL_TRIANGLES, true, &s->wheel, err, errlen);
}

int render_scene_build(render_scene *s, const render_glfn *gl, const world_db *w, char *err,
                       size_t errlen)
{
    memset(s, 0, sizeof *s);
    s->ztop = 0.1;
    for (int i = 0; i < w->nobstacles; i++)
        s->ztop = fmax(s->ztop, w->obstacles[i].z_top);
    for (int i = 0; i < w->ntypes; i++)
        s->ztop = fmax(s->ztop, w->types[i].shape_top);
    if (w->ntypes > 0 && !(s->types = calloc((size_t)w->ntypes, sizeof *s->types))) {
        snprintf(err, errlen, "out of memory building the GL scene");
        return -1;
    }
    s->ntypes = w->ntypes;
    if (build_floor(s, gl, w, err, errlen) || build_obstacles(s, gl, w, err, errlen) ||
        build_wheel(s, gl, err, errlen))
        return -1;
    for (int i = 0; i < w->ntypes; i++)
        if (build_type(&s->types[i], gl, &w->types[i], err, errlen))
            return -1;
    return 0;
}

static void free_batch(const render_glfn *gl, render_batch *b)
{
    if (b->vbo)
        gl->DeleteBuffers(1, &b->vbo);
    memset(b, 0, sizeof *b);
}

void render_scene_free(render_scene *s, const render_glfn *gl)
{
    render_batch *all[] = {&s->floor, &s->regions, &s->grid, &s->transponders,
                           &s->obstacles, &s->caps, &s->outlines, &s->wheel};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        free_batch(gl, all[i]);
    for (int i = 0; i < s->ntypes; i++) {
        free_batch(gl, &s->types[i].chassis);
        free_batch(gl, &s->types[i].outline);
        free_batch(gl, &s->types[i].arrow);
    }
    free(s->types);
    memset(s, 0, sizeof *s);
}
