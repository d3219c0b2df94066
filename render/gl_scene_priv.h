/*
 * gl_scene_priv.h - the GL geometry of one world, built once into vertex buffers:
 * floor, regions, grid lines, transponders, obstacles (lit, and shaded by
 * height for the plan view), and per robot type its chassis and outline;
 * one wheel cylinder shared by all.
 */
#ifndef MARIE_RENDER_GL_SCENE_PRIV_H
#define MARIE_RENDER_GL_SCENE_PRIV_H

#include "gl_priv.h"

/* One vertex: position (m), normal, colour (sRGB bytes, alpha). */
typedef struct render_vtx {
    float p[3];
    float n[3];
    unsigned char c[4];
} render_vtx;

/* A growing array of vertices on the CPU side. */
typedef struct render_vbuf {
    render_vtx *v;
    int n, cap;
    bool failed; /* an allocation failed: the buffer is incomplete */
} render_vbuf;

void render_vbuf_push(render_vbuf *b, float x, float y, float z, const float n[3],
                      const unsigned char c[4]);
void render_vbuf_free(render_vbuf *b);

/* A vertex buffer object and how to draw it. */
typedef struct render_batch {
    GLuint vbo;
    int count;     /* vertices */
    GLenum mode;   /* GL_TRIANGLES, GL_LINES, ... */
    bool colors;   /* use the vertex colours (else the current colour) */
} render_batch;

/* Draws a batch (lighting as currently set). */
void render_batch_draw(const render_glfn *gl, const render_batch *b);

/* Draws vertices straight from memory (per-frame geometry). */
void render_vbuf_draw(const render_glfn *gl, const render_vbuf *b, GLenum mode);

/* What one robot type looks like. */
typedef struct render_type_geom {
    render_batch chassis;  /* triangles, lit, coloured per robot */
    render_batch outline;  /* lines of the shape at its top */
    render_batch arrow;    /* heading mark on the top */
} render_type_geom;

typedef struct render_scene {
    render_batch floor;        /* the base rectangle */
    render_batch regions;      /* friction regions, in file order */
    render_batch grid;         /* grid lines, to be clipped to the floor */
    render_batch transponders; /* discs */
    render_batch obstacles;    /* every triangle, material colour, lit */
    render_batch caps;         /* top caps shaded by height, for the plan view */
    render_batch outlines;     /* obstacle edges at their tops, for the plan view */
    render_batch wheel;        /* unit cylinder: radius 1, width 1 along y, centred */
    int ntypes;
    render_type_geom *types;
    double ztop;               /* m, highest obstacle or robot top (at least 0.1) */
} render_scene;

/* Builds the scene (the context current). 0, or -1 with a message. */
int render_scene_build(render_scene *s, const render_glfn *gl, const world_db *w, char *err,
                       size_t errlen);
void render_scene_free(render_scene *s, const render_glfn *gl);

/* sRGB byte of a linear 0..1 value. */
unsigned char render_srgb(double linear);

/* The display colour of a material, shaded by factor (1 = as is), as sRGB bytes. */
void render_material_rgba(const world_db *w, int material, double factor, unsigned char c[4]);

#endif
