/*
 * render.h - headless frames of the world, its robots and what their sensors
 * see, written as PNG; and the image diff users put in their CI.
 *
 * A render context owns one off-screen GL context (OSMesa or EGL
 * surfaceless, both Mesa's llvmpipe, chosen at run time) and the GL scene of
 * one world, built once. Each call to render_draw() draws one view of one
 * frame state (robot poses, steering, sensor readings, time) into an image;
 * the overlay text is drawn with cairo and FreeType (DejaVu Sans).
 *
 * Images are 32-bit pixels 0xAARRGGBB in native byte order (cairo's
 * CAIRO_FORMAT_ARGB32 layout), top row first, straight (not premultiplied)
 * alpha; rendered frames are opaque. Units: SI, angles in radians.
 * Same inputs, same build: bit-identical pixels and byte-identical PNG files.
 */
#ifndef MARIE_RENDER_H
#define MARIE_RENDER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "sensors.h"
#include "world.h"

/* --- images ---------------------------------------------------------------- */

/* An image in memory: 0xAARRGGBB words, top row first. */
typedef struct render_image {
    int width, height; /* px */
    int stride;        /* bytes per row, >= 4 * width */
    uint32_t *px;      /* height rows of 0xAARRGGBB words; owned by whoever allocated it */
} render_image;

/* Allocates a w x h image (zeroed: transparent black). 0, or -1 with a message. */
int render_image_alloc(render_image *im, int w, int h, char *err, size_t errlen);

/* Frees the pixels of an image from render_image_alloc() or render_png_read(); safe on a zeroed image. */
void render_image_free(render_image *im);

/* Pixel (x, y) of an image (x from the left, y from the top), asserted in range. */
uint32_t render_image_pixel(const render_image *im, int x, int y);

/* --- PNG ------------------------------------------------------------------- */

/* Row filters; RENDER_PNG_FILTER_ADAPTIVE lets libpng try all five per row. */
typedef enum render_png_filter {
    RENDER_PNG_FILTER_NONE = 0,
    RENDER_PNG_FILTER_SUB,
    RENDER_PNG_FILTER_UP,
    RENDER_PNG_FILTER_AVG,
    RENDER_PNG_FILTER_PAETH,
    RENDER_PNG_FILTER_ADAPTIVE
} render_png_filter;

/* zlib strategies (the values of zlib's Z_DEFAULT_STRATEGY, Z_FILTERED, Z_RLE). */
typedef enum render_png_strategy {
    RENDER_PNG_STRATEGY_DEFAULT = 0,
    RENDER_PNG_STRATEGY_FILTERED = 1,
    RENDER_PNG_STRATEGY_RLE = 3
} render_png_strategy;

/* Who compresses the pixels. */
typedef enum render_png_encoder {
    RENDER_PNG_ENCODER_FRAMES = 0, /* frames: unfiltered rows through libdeflate at
                                      level 1 (docs/render.md) */
    RENDER_PNG_ENCODER_LIBPNG      /* libpng and zlib with filter, level and strategy */
} render_png_encoder;

/* How images are encoded. */
typedef struct render_png_def {
    bool libpng_defaults; /* true: libpng with its own filter, level and strategy
                             (the baseline), whatever the fields below say; default false */
    render_png_encoder encoder;   /* default RENDER_PNG_ENCODER_FRAMES */
    render_png_filter filter;     /* libpng encoder: default RENDER_PNG_FILTER_NONE */
    int level;                    /* libpng encoder: zlib level 0..9, default 2 */
    render_png_strategy strategy; /* libpng encoder: default RENDER_PNG_STRATEGY_DEFAULT */
    bool alpha;           /* write RGBA instead of RGB, default false (frames are opaque) */
} render_png_def;

/* The tuned encoding used for frames (measured: docs/render.md). */
render_png_def render_png_default_def(void);

/*
 * Encodes an image as PNG in memory. *data is malloc'ed (free() it), *size
 * its length. No time stamp or other varying chunk: same pixels, same bytes.
 * 0, or -1 with a message.
 */
int render_png_encode(const render_image *im, const render_png_def *d,
                      unsigned char **data, size_t *size, char *err, size_t errlen);

/* Encodes and writes an image to path (replacing it). 0, or -1 with a message. */
int render_png_write(const char *path, const render_image *im, const render_png_def *d,
                     char *err, size_t errlen);

/*
 * The pixel limit of render_png_read(): 2^26 = 67108864 pixels (8192 x 8192,
 * 256 MiB as RGBA words), so that a small file declaring a huge image is
 * refused before its memory is asked for.
 */
#define RENDER_PNG_MAX_PIXELS_DEFAULT 67108864LL

/*
 * Reads any PNG (palette, grey, 16-bit, with or without alpha) into *out as
 * 8-bit RGBA, if it has at most RENDER_PNG_MAX_PIXELS_DEFAULT pixels (see
 * render_png_read_max). Returns 0, or -1 with a message for a missing file,
 * a file that is not a PNG, or a damaged or truncated one, -2 for one over
 * the limit; *out is then zeroed.
 */
int render_png_read(const char *path, render_image *out, char *err, size_t errlen);

/*
 * render_png_read with a limit on the image's width x height, max_pixels
 * >= 1 (each side is at most 65536 whatever the limit). The size is checked
 * from the image header, before the pixels are allocated or decoded: -2,
 * with "PATH: WxH pixels (N) is more than the limit of M pixels" in err,
 * for an image over the limit; otherwise as render_png_read.
 */
int render_png_read_max(const char *path, long long max_pixels, render_image *out, char *err,
                        size_t errlen);

/* --- image diff ------------------------------------------------------------ */

/* When two images count as the same. */
typedef struct render_diff_def {
    int tolerance;       /* a pixel differs when a channel (R, G, B or A) differs
                            by more than this, 0..255; default 0 */
    double max_fraction; /* pass when differing pixels / all pixels <= this, 0..1;
                            default 0 */
} render_diff_def;

/* Tolerance 0, fraction 0: every pixel must match. */
render_diff_def render_diff_default_def(void);

/* What a comparison found. */
typedef struct render_diff_result {
    bool same_size;      /* false: nothing else was compared, pass is false */
    long pixels;         /* pixels compared */
    long differing;      /* pixels with a channel difference above the tolerance */
    double fraction;     /* differing / pixels */
    int max_diff;        /* largest channel difference (R, G, B, A), 0..255 */
    double psnr;         /* dB over R, G, B (peak 255); INFINITY when equal */
    bool pass;           /* same size and fraction <= max_fraction */
} render_diff_result;

/*
 * Compares two images. If diff is not NULL and the sizes match, *diff
 * (allocated here, free with render_image_free) shows a dimmed grey copy of
 * a with the pixels beyond the tolerance in red and those that differ within
 * it in yellow. Returns 0, or -1 with a message for bad arguments.
 */
int render_diff(const render_image *a, const render_image *b, const render_diff_def *d,
                render_diff_result *res, render_image *diff, char *err, size_t errlen);

/* --- contact sheets --------------------------------------------------------- */

/* One cell of a contact sheet: an image (NULL: none, a hatched cell) and
   its caption (NULL: none; one line, cut at the cell's width). */
typedef struct render_sheet_item {
    const render_image *image;
    const char *label;
} render_sheet_item;

/*
 * Lays n images out in rows of `columns` cells, each image scaled to the
 * cell's width cell_width (px) keeping its aspect, its caption beneath, on a
 * dark ground. Cells are as tall as the tallest scaled image. *out is
 * allocated here (render_image_free). 0, or -1 with a message: n < 1,
 * columns outside 1..64, cell_width outside 16..4096, or a sheet over
 * RENDER_PNG_MAX_PIXELS_DEFAULT pixels.
 */
int render_sheet(const render_sheet_item *items, int n, int columns, int cell_width,
                 render_image *out, char *err, size_t errlen);

/* --- the GL backends ------------------------------------------------------- */

typedef enum render_gl {
    RENDER_GL_OSMESA = 0, /* libOSMesa (Mesa <= 25.0), loaded at run time */
    RENDER_GL_EGL,        /* EGL_MESA_platform_surfaceless, rendering into an FBO */
    RENDER_GL_BACKENDS
} render_gl;

/* "osmesa" or "egl". */
const char *render_gl_name(render_gl g);

/* Parses a backend name. 0, or -1 if unknown. */
int render_gl_parse(const char *s, render_gl *out);

/* True if the backend can create a context on this machine; else false and why in err. */
bool render_gl_available(render_gl g, char *err, size_t errlen);

/* --- render contexts ------------------------------------------------------- */

/* What a render context is created with. */
typedef struct render_def {
    int width, height;   /* px, 16..8192 each, default 640 x 480 */
    render_gl gl;        /* default RENDER_GL_OSMESA */
    double font_size;    /* px of the overlay text; <= 0 = height / 40, at least 11 (default 0) */
} render_def;

/* 640 x 480 on OSMesa, font size from the height. */
render_def render_default_def(void);

/* A GL context with the scene of one world, for one thread at a time. */
typedef struct render_context render_context;

/*
 * Creates the GL context and the world's scene (floor, regions, grid lines,
 * transponders, obstacles, robot shapes and wheels). The world must outlive
 * the context. NULL with a message on failure (backend missing, bad size).
 */
render_context *render_create(const world_db *w, const render_def *def, char *err,
                              size_t errlen);

/* Frees the context, its GL objects and its GL context. Safe on NULL. */
void render_destroy(render_context *rc);

/* --- what one frame shows -------------------------------------------------- */

/* Wheel order of render_robot_state.wheel_angle (the plant's PLANT_WHEEL_* order). */
enum { RENDER_WHEEL_RL = 0, RENDER_WHEEL_RR, RENDER_WHEEL_FL, RENDER_WHEEL_FR, RENDER_WHEELS };

/* The state of one robot in a frame (filled by the simulation layer). */
typedef struct render_robot_state {
    double x, y, yaw;              /* m, m, rad: robot frame origin in the world */
    double steer_left, steer_right;/* rad, front wheel angles, + turns left; default 0 */
    double wheel_angle[RENDER_WHEELS]; /* rad, spin of each wheel (RL, RR, FL, FR); default 0 */
    double speed;                  /* m/s, forward speed, for the overlay; default 0 */
    double curvature;              /* 1/m, path curvature, for the overlay; default 0 */
    const char *exception;         /* active vcart exception, NULL or "" for none */
} render_robot_state;

/* The state of robot i at its world placement, at rest. */
render_robot_state render_robot_state_at_rest(const world_db *w, int i);

/* Everything that changes from frame to frame. */
typedef struct render_frame {
    double t;                          /* s, simulation time */
    int nrobots;                       /* must equal the world's robot count */
    const render_robot_state *robots;  /* nrobots entries */
    const sensors_sim *sensors;        /* latest readings to draw, or NULL */
} render_frame;

/* The four views (see docs/render.md for their cameras). */
typedef enum render_view_kind {
    RENDER_VIEW_TOP = 0, /* orthographic plan of the whole floor */
    RENDER_VIEW_CHASE,   /* perspective, following a robot from behind */
    RENDER_VIEW_FIXED,   /* perspective from a given eye towards a given target */
    RENDER_VIEW_SENSORS, /* a panel per sensor of one robot */
    RENDER_VIEWS
} render_view_kind;

/* "top", "chase", "fixed", "sensors". */
const char *render_view_name(render_view_kind k);

/* Parses a view name. 0, or -1 if unknown. */
int render_view_parse(const char *s, render_view_kind *out);

/* A corner of the image. */
typedef enum render_corner {
    RENDER_CORNER_TOP_LEFT = 0,
    RENDER_CORNER_TOP_RIGHT,
    RENDER_CORNER_BOTTOM_LEFT,
    RENDER_CORNER_BOTTOM_RIGHT,
    RENDER_CORNERS
} render_corner;

/* "top_left", "top_right", "bottom_left", "bottom_right". */
const char *render_corner_name(render_corner c);

/* Parses a corner name. 0, or -1 if unknown. */
int render_corner_parse(const char *s, render_corner *out);

/* Sensor patterns a view holds at most. */
#define RENDER_SENSOR_PATTERNS 16

/* The camera and what to draw. */
typedef struct render_view {
    render_view_kind kind; /* default RENDER_VIEW_TOP */
    int robot;             /* robot followed (chase), shown (sensors) and named in
                              the overlay; default 0 */
    double margin;         /* top: m of border around the floor extent, >= 0; default 0.5 */
    double eye[3];         /* fixed: camera position, m, world frame; default: beyond the
                              floor's south-west corner, raised (see render_default_view) */
    double target[3];      /* fixed: the point at the image centre, m; default floor centre */
    double fov;            /* chase, fixed: vertical field of view, rad, (0, pi); default 50 deg */
    double chase_back;     /* chase: m behind the robot origin, default 3 */
    double chase_height;   /* chase: m eye height above the floor, default 2 */
    double chase_ahead;    /* chase: m ahead of the robot origin the camera looks at, default 1.5 */
    bool overlay;          /* draw the text overlay, default true */
    render_corner overlay_corner; /* where the overlay goes, default RENDER_CORNER_TOP_LEFT */
    bool sensors;          /* draw the sensor readings (every view), default true */
    /* With sensors: only the sensors whose names match one of these shell
       patterns (fnmatch: `laser`, `sonar*`), of every robot; none (default):
       every sensor. */
    int nsensor_patterns;
    char sensor_patterns[RENDER_SENSOR_PATTERNS][WORLD_NAME_MAX];
} render_view;

/* Adds a sensor pattern to a view. 0, or -1 when the view holds
   RENDER_SENSOR_PATTERNS already or the pattern is empty or too long. */
int render_view_add_sensor_pattern(render_view *v, const char *pattern);

/* True when the view draws sensor `name` (its switch and its patterns). */
bool render_view_shows_sensor(const render_view *v, const char *name);

/* The defaults of a view; w (may be NULL) places the fixed camera over its floor. */
render_view render_default_view(const world_db *w, render_view_kind kind);

/*
 * Draws one view of a frame into out (an image of the context's size).
 * 0, or -1 with a message (bad view or frame, GL failure, or rc drawing for
 * a frame sequence that has not been flushed).
 */
int render_draw(render_context *rc, const render_view *v, const render_frame *f,
                render_image *out, char *err, size_t errlen);

/*
 * Clears the frame to the background colour and reads it back, drawing
 * nothing: the bare cost of the GL context, for benchmarks. 0 or -1.
 */
int render_clear(render_context *rc, render_image *out, char *err, size_t errlen);

/*
 * Where a world point (m) lands in the image of a view: pixel coordinates
 * (x right, y down, pixel centres at .5). Returns false if the point is
 * behind the camera or the view is not a 3D one.
 */
bool render_project(const render_context *rc, const render_view *v, const render_frame *f,
                    const double p[3], double *px, double *py);

/* --- frame sequences ------------------------------------------------------- */

/* What a frame sequence is created with. */
typedef struct render_sequence_def {
    int queue;          /* frames in flight (being drawn or waiting to be written),
                           1..64, default 3 */
    render_png_def png; /* default render_png_default_def() */
} render_sequence_def;

/* A queue of 3 frames, the tuned PNG encoding. */
render_sequence_def render_sequence_default_def(void);

/*
 * A queue depth for frames of w x h px drawn with render_sequence_draw:
 * about 32 MiB of them, 3 to 8. Deeper than 3 keeps both threads busy when
 * the drawing and the writing take turns being the slower (measured: 120
 * plan frames/s with 3, 180 with 8 at 640x480), and lets the caller run on
 * while the drawing thread compiles its shaders on the first frames.
 */
int render_sequence_queue_for(int w, int h);

/*
 * Frames drawn and written on threads of their own (a drawing thread and a
 * PNG writer thread), so that drawing and encoding overlap whatever the
 * caller does next, such as stepping the simulation.
 */
typedef struct render_sequence render_sequence;

/* Starts the writer thread. NULL with a message on failure. */
render_sequence *render_sequence_create(const render_sequence_def *d, char *err,
                                        size_t errlen);

/*
 * Queues a copy of im to be written to path (waits while the queue is full).
 * Files are written in submission order. Returns -1 with the message of the
 * first failure (drawing or writing), if any happened since the last flush;
 * 0 otherwise.
 */
int render_sequence_submit(render_sequence *s, const render_image *im, const char *path,
                           char *err, size_t errlen);

/*
 * Queues one view of a frame, drawn with rc, to be written to path: the
 * same file as render_draw then render_sequence_submit, but only what the
 * drawing needs is taken from f here (robot states, sensor geometry,
 * overlay text); the GL drawing and the read-back happen on the sequence's
 * drawing thread (the sensors view, which uses no GL, is drawn here). f,
 * its sensors and the strings it points to may change as soon as this
 * returns. Waits while the queue is full; files are written in order.
 * From the first call until render_sequence_flush or _destroy, rc belongs
 * to the sequence: do not draw with it, or destroy it, in between.
 * Returns -1 with a message for a bad view or frame, or for the first
 * failure (drawing or writing) since the last flush; 0 otherwise.
 */
int render_sequence_draw(render_sequence *s, render_context *rc, const render_view *v,
                         const render_frame *f, const char *path, char *err, size_t errlen);

/*
 * Waits until every queued frame is written, and gives the render context
 * back to the caller's use. 0, or -1 with the first error.
 */
int render_sequence_flush(render_sequence *s, char *err, size_t errlen);

/* Flushes (dropping any error) and stops the threads. Safe on NULL. */
void render_sequence_destroy(render_sequence *s);

#endif
