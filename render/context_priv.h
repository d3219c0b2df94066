/* context.h - the render context and what its source files share. */
#ifndef MARIE_RENDER_CONTEXT_H
#define MARIE_RENDER_CONTEXT_H

#include <cairo.h>

#include "gl_scene_priv.h"

struct render_context {
    const world_db *w;
    render_def def;
    render_glctx *gl;
    render_scene scene;
    double font_size;    /* px, resolved from def.font_size */
    bool in_sequence;    /* a frame sequence draws with it (set and cleared on the caller's thread) */
};

/* A view's matrices (column-major, as GL takes them). */
typedef struct render_camera {
    double proj[16], mv[16];
    bool ortho;          /* the plan view */
    double px_per_m;     /* plan view scale */
    double eye[3];       /* m, world (perspective views) */
    double fov;          /* rad, vertical (perspective views) */
    int height;          /* px of the image */
} render_camera;

/* Checks a view and a frame against the world. 0, or -1 with a message. */
int render_check(const render_context *rc, const render_view *v, const render_frame *f,
                 char *err, size_t errlen);

/* The matrices of a 3D view (top, chase, fixed). */
void render_camera_of(const render_context *rc, const render_view *v, const render_frame *f,
                      render_camera *cam);

/* Projects a world point: pixel coordinates, false if behind the camera. */
bool render_camera_project(const render_camera *cam, int w, int h, const double p[3],
                           double *px, double *py);

/* 4x4 column-major products and transforms (camera.c). */
void render_mat_mul(double out[16], const double a[16], const double b[16]);
void render_mat_pose(double m[16], double x, double y, double z, double yaw);

/* The sensor readings of a frame as geometry, built on the CPU (draw_sensors.c). */
typedef struct render_sensor_geom {
    render_vbuf tris;  /* translucent fills (sonar cones), drawn first */
    render_vbuf lines; /* one-pixel lines */
    render_vbuf marks; /* hit points and thick lines, drawn last */
} render_sensor_geom;

/* One line of the overlay text. */
typedef struct render_text_line {
    char main[160];
    char exception[96]; /* drawn after main, in a warning colour; "" for none */
} render_text_line;

enum { RENDER_OVERLAY_LINES = 9 };

/*
 * Everything needed to draw one frame of a GL view, taken from the frame
 * (render_prepare): the frame itself, its sensors and the strings it points
 * to may change once it is made. Its buffers are kept from one use to the
 * next; render_job_free releases them.
 */
typedef struct render_job {
    render_view view;
    render_camera cam;
    int nrobots;
    render_robot_state *robots; /* copies; exception is NULL (the text has it) */
    int robots_cap;
    bool sensors;               /* draw geom */
    render_sensor_geom geom;
    int nlines;
    render_text_line lines[RENDER_OVERLAY_LINES];
} render_job;

/* render_draw, also while a frame sequence has the context (its threads use this). */
int render_draw_now(render_context *rc, const render_view *v, const render_frame *f,
                    render_image *out, char *err, size_t errlen);

/* Checks the view and frame and fills job from them (no GL call). 0, or -1 with a message. */
int render_prepare(render_context *rc, const render_view *v, const render_frame *f,
                   render_job *job, char *err, size_t errlen);

/* Draws a prepared job into out (the context's size) on this thread. 0, or -1 with a message. */
int render_job_draw(render_context *rc, const render_job *job, render_image *out, char *err,
                    size_t errlen);

void render_job_free(render_job *job);

/* Draws the world, the robots and (if asked) the sensors of a job with GL (draw.c). */
void render_draw_scene(render_context *rc, const render_job *job);

/* Builds the geometry of the sensor readings of f that view v shows, seen by
   cam (draw_sensors.c). */
void render_sensor_geometry(const render_context *rc, const render_view *v,
                            const render_frame *f, const render_camera *cam,
                            render_sensor_geom *g);

/* Draws that geometry with GL. */
void render_sensor_draw(const render_glfn *gl, const render_sensor_geom *g, bool ortho);

/* Empties the geometry, keeping its memory; render_sensor_geom_free releases it. */
void render_sensor_geom_clear(render_sensor_geom *g);
void render_sensor_geom_free(render_sensor_geom *g);

/* The colour of robot i (sRGB 0..1). */
void render_robot_color(int i, float c[3]);

/* The overlay's lines for a view of a frame: the time, then the robots it is about (overlay.c). */
int render_overlay_lines(const render_context *rc, const render_view *v, const render_frame *f,
                         render_text_line *lines);

/*
 * The overlay text and, in the plan view (cam not NULL and orthographic),
 * the robots' names beside them and a scale bar, with cairo onto out.
 */
int render_overlay(render_context *rc, const render_text_line *lines, int nlines,
                   render_corner corner, const render_camera *cam, int nrobots,
                   const render_robot_state *robots, render_image *out, char *err,
                   size_t errlen);

/* The sensors view: a panel per sensor of the view's robot (panels.c). */
int render_panels(render_context *rc, const render_view *v, const render_frame *f,
                  render_image *out, char *err, size_t errlen);

/* DejaVu Sans for cairo, loaded once per process (font.c). NULL with a message. */
cairo_font_face_t *render_font(char *err, size_t errlen);

/* Sets the deterministic text options and the font on a cairo context. */
void render_text_setup(cairo_t *cr, cairo_font_face_t *face, double size);

/* A cairo surface over an image's pixels (which are opaque, so straight = premultiplied). */
cairo_surface_t *render_cairo_surface(render_image *out);

#endif
