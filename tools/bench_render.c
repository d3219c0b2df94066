/*
 * bench_render.c - frames per second written to PNG (through a frame
 * sequence: drawn and read back on its drawing thread, encoded on its
 * writer thread) for the benchmark world at 640x480 and 1280x720, beside a
 * bare baseline (clear, read back, libpng's defaults); and the tuned PNG
 * encoding against libpng's defaults on the same frames.
 *
 * Everything runs in a child process: llvmpipe's rasterizer threads do not
 * survive a fork, so a process that has drawn cannot fork a child that
 * draws (the scenario benchmark does) without that child hanging in its
 * first read-back.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "render.h"
#include "sensors.h"
#include "world.h"
#include "bench_priv.h"

typedef struct bench_scene {
    world_db w;
    sensors_scene *scene;
    sensors_sim *ss;
    render_robot_state *st;
    render_gl gl;
    char dir[256]; /* scratch directory for the frames */
} bench_scene;

/* Frame i: the first robot 5 cm further along its heading, its wheels turned, 0.1 s later. */
static render_frame frame_at(bench_scene *b, int i)
{
    if (b->w.nrobots > 0) {
        const world_robot *r = &b->w.robots[0];
        double d = 0.05 * i;
        b->st[0].x = r->x + d * cos(r->yaw);
        b->st[0].y = r->y + d * sin(r->yaw);
        b->st[0].speed = 0.5;
        for (int k = 0; k < RENDER_WHEELS; k++)
            b->st[0].wheel_angle[k] = d / 0.1;
    }
    return (render_frame){.t = 0.1 * i, .nrobots = b->w.nrobots, .robots = b->st, .sensors = b->ss};
}

/* Frames per second through a frame sequence (as `marie run` draws them), plan view with sensors. */
static double frames_to_png(bench_scene *b, int width, int height, double seconds)
{
    char err[1024], path[320];
    render_def def = render_default_def();
    def.width = width;
    def.height = height;
    def.gl = b->gl;
    render_context *rc = render_create(&b->w, &def, err, sizeof err);
    render_sequence_def sd = render_sequence_default_def();
    sd.queue = render_sequence_queue_for(width, height);
    render_sequence *seq = rc ? render_sequence_create(&sd, err, sizeof err) : NULL;
    double fps = NAN;
    if (!seq) {
        fprintf(stderr, "bench render: %s\n", err);
        goto done;
    }
    render_view v = render_default_view(&b->w, RENDER_VIEW_TOP);
    int n = 0;
    double t0 = 0.0;
    /* Two frames of warm-up (shader compilation), then as many as fit in the budget. */
    for (int i = 0;; i++) {
        if (i == 2) {
            if (render_sequence_flush(seq, err, sizeof err)) {
                fprintf(stderr, "bench render: %s\n", err);
                goto done;
            }
            t0 = bench_now();
        }
        render_frame f = frame_at(b, i);
        snprintf(path, sizeof path, "%s/frame_%d.png", b->dir, i % 4);
        if (render_sequence_draw(seq, rc, &v, &f, path, err, sizeof err)) {
            fprintf(stderr, "bench render: %s\n", err);
            goto done;
        }
        if (i >= 2 && ++n >= 5 && bench_now() - t0 >= seconds)
            break;
    }
    if (render_sequence_flush(seq, err, sizeof err)) {
        fprintf(stderr, "bench render: %s\n", err);
        goto done;
    }
    fps = n / (bench_now() - t0);
done:
    render_sequence_destroy(seq);
    render_destroy(rc);
    return fps;
}

/* The bare baseline: an OSMesa context that clears, reads back, and libpng with its defaults. */
static double bare_fps(bench_scene *b, int width, int height, double seconds)
{
    char err[1024], path[320];
    if (!render_gl_available(RENDER_GL_OSMESA, err, sizeof err))
        return NAN;
    render_def def = render_default_def();
    def.width = width;
    def.height = height;
    def.gl = RENDER_GL_OSMESA;
    render_context *rc = render_create(&b->w, &def, err, sizeof err);
    render_image im = {0};
    render_png_def png = render_png_default_def();
    png.libpng_defaults = true;
    double fps = NAN, t0 = bench_now();
    int n = 0;
    if (!rc || render_image_alloc(&im, width, height, err, sizeof err)) {
        fprintf(stderr, "bench render: %s\n", err);
        goto done;
    }
    do {
        snprintf(path, sizeof path, "%s/bare_%d.png", b->dir, n % 4);
        if (render_clear(rc, &im, err, sizeof err) || render_png_write(path, &im, &png, err, sizeof err)) {
            fprintf(stderr, "bench render: %s\n", err);
            goto done;
        }
        n++;
    } while (n < 5 || bench_now() - t0 < seconds);
    fps = n / (bench_now() - t0);
done:
    render_image_free(&im);
    render_destroy(rc);
    return fps;
}

/* Tuned encoding against libpng's defaults, alternating on the same rendered frames. */
static int png_figures(bench_scene *b, double seconds, double *speedup, double *ratio)
{
    enum { FRAMES = 6 };
    char err[1024];
    render_def def = render_default_def();
    def.gl = b->gl;
    render_context *rc = render_create(&b->w, &def, err, sizeof err);
    render_image im[FRAMES] = {{0}};
    int rc_status = -1;
    if (!rc) {
        fprintf(stderr, "bench render: %s\n", err);
        return -1;
    }
    render_view v = render_default_view(&b->w, RENDER_VIEW_TOP);
    for (int i = 0; i < FRAMES; i++) {
        render_frame f = frame_at(b, 8 * i);
        if (render_image_alloc(&im[i], def.width, def.height, err, sizeof err) ||
            render_draw(rc, &v, &f, &im[i], err, sizeof err)) {
            fprintf(stderr, "bench render: %s\n", err);
            goto done;
        }
    }
    render_png_def tuned = render_png_default_def(), plain = tuned;
    plain.libpng_defaults = true;
    double t_tuned = 0.0, t_plain = 0.0, size_tuned = 0.0, size_plain = 0.0;
    double start = bench_now();
    for (int rep = 0; rep < 2 || bench_now() - start < seconds; rep++) {
        for (int i = 0; i < FRAMES; i++) {
            for (int k = 0; k < 2; k++) {
                unsigned char *data;
                size_t size;
                double t = bench_now();
                if (render_png_encode(&im[i], k ? &plain : &tuned, &data, &size, err, sizeof err)) {
                    fprintf(stderr, "bench render: %s\n", err);
                    goto done;
                }
                *(k ? &t_plain : &t_tuned) += bench_now() - t;
                if (rep == 0)
                    *(k ? &size_plain : &size_tuned) += (double)size;
                free(data);
            }
        }
    }
    *speedup = t_plain / t_tuned;
    *ratio = size_tuned / size_plain;
    rc_status = 0;
done:
    for (int i = 0; i < FRAMES; i++)
        render_image_free(&im[i]);
    render_destroy(rc);
    return rc_status;
}

/* Removes the scratch frames and their directory. */
static void clean_dir(const bench_scene *b)
{
    char path[320];
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/frame_%d.png", b->dir, i);
        unlink(path);
        snprintf(path, sizeof path, "%s/bare_%d.png", b->dir, i);
        unlink(path);
    }
    rmdir(b->dir);
}

/* The measurements themselves, in the child. */
static int measure(bench_report *r)
{
    char err[2048];
    bench_scene b = {0};
    if (world_load(r->world, &b.w, err, sizeof err)) {
        fprintf(stderr, "bench render: %s\n", err);
        return -1;
    }
    int status = -1;
    const char *tmp = getenv("TMPDIR");
    snprintf(b.dir, sizeof b.dir, "%s/marie-bench-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    if (!mkdtemp(b.dir)) {
        fprintf(stderr, "bench render: cannot create a scratch directory in %s\n",
                tmp && tmp[0] ? tmp : "/tmp");
        world_free(&b.w);
        return -1;
    }
    b.gl = render_gl_available(RENDER_GL_OSMESA, err, sizeof err) ? RENDER_GL_OSMESA : RENDER_GL_EGL;
    b.st = calloc((size_t)(b.w.nrobots > 0 ? b.w.nrobots : 1), sizeof *b.st);
    if (!b.st || !(b.scene = sensors_scene_create(&b.w, err, sizeof err)) ||
        !(b.ss = sensors_sim_create(&b.w, b.scene, 1, err, sizeof err))) {
        fprintf(stderr, "bench render: %s\n", b.st ? err : "out of memory");
        goto done;
    }
    for (int i = 0; i < b.w.nrobots; i++)
        b.st[i] = render_robot_state_at_rest(&b.w, i);
    sensors_sample_all(b.ss, 0.0);
    r->render_fps_640 = frames_to_png(&b, 640, 480, r->seconds);
    r->render_fps_1280 = frames_to_png(&b, 1280, 720, r->seconds);
    r->render_bare_fps_640 = bare_fps(&b, 640, 480, r->seconds);
    if (png_figures(&b, r->seconds, &r->png_encode_speedup, &r->png_size_ratio))
        goto done;
    status = isfinite(r->render_fps_640) && isfinite(r->render_fps_1280) ? 0 : -1;
done:
    clean_dir(&b);
    sensors_sim_destroy(b.ss);
    sensors_scene_destroy(b.scene);
    free(b.st);
    world_free(&b.w);
    return status;
}

/* What the child sends back through the pipe. */
typedef struct child_result {
    double fps_640, fps_1280, bare_fps_640, speedup, ratio;
    int status;
} child_result;

int bench_render(bench_report *r)
{
    int fd[2];
    if (pipe(fd))
        return -1;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return -1;
    }
    if (pid == 0) {
        close(fd[0]);
        child_result cr = {.status = measure(r)};
        cr.fps_640 = r->render_fps_640;
        cr.fps_1280 = r->render_fps_1280;
        cr.bare_fps_640 = r->render_bare_fps_640;
        cr.speedup = r->png_encode_speedup;
        cr.ratio = r->png_size_ratio;
        ssize_t n = write(fd[1], &cr, sizeof cr);
        _exit(n == (ssize_t)sizeof cr && cr.status == 0 ? 0 : 3);
    }
    close(fd[1]);
    child_result cr = {.status = -1};
    ssize_t got = read(fd[0], &cr, sizeof cr);
    close(fd[0]);
    int status;
    if (waitpid(pid, &status, 0) < 0 || got != (ssize_t)sizeof cr)
        return -1;
    r->render_fps_640 = cr.fps_640;
    r->render_fps_1280 = cr.fps_1280;
    r->render_bare_fps_640 = cr.bare_fps_640;
    r->png_encode_speedup = cr.speedup;
    r->png_size_ratio = cr.ratio;
    return cr.status;
}
