/*
 * sequence.c - frames drawn and written while the caller goes on.
 *
 * A ring of `queue` frames passes through up to two threads, in order:
 *
 *   caller   render_sequence_draw: takes what the frame needs from the
 *            simulation (render_prepare: robot states, sensor geometry,
 *            overlay text) and returns; render_sequence_submit: copies an
 *            image in.
 *   drawer   (started by the first render_sequence_draw) makes the render
 *            context current on itself, draws with GL and reads the pixels
 *            back straight into the frame's image, then draws the overlay.
 *   writer   encodes the PNG and writes the file.
 *
 * llvmpipe rasterizes synchronously (glFlush waits for the scene), so GL
 * work on the caller's thread stops the simulation; on the drawer it runs
 * beside it. Frames are drawn and written in the order they came in, so the
 * files do not depend on timing. Counters that only grow say where each
 * frame is: queued - written frames are in the ring, drawn - written of
 * them have their pixels.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "context_priv.h"

typedef struct frame {
    bool gl;            /* job is to be drawn; otherwise im already holds the pixels */
    bool failed;        /* drawing failed: nothing to write */
    render_job job;
    render_image im;
    char *path;
} frame;

struct render_sequence {
    render_sequence_def def;
    pthread_t writer, drawer;
    bool have_drawer;
    pthread_mutex_t lock;
    pthread_cond_t changed;    /* any counter or flag below changed */
    frame *frames;
    long queued, drawn, written;
    render_context *rc;        /* the context of the frames being drawn, current on the drawer */
    bool release;              /* the drawer is asked to release rc */
    bool stop;
    char error[512];           /* first failure since the last flush, "" if none */
};

render_sequence_def render_sequence_default_def(void)
{
    return (render_sequence_def){.queue = 3, .png = render_png_default_def()};
}

int render_sequence_queue_for(int w, int h)
{
    double mib = 4.0 * w * h / (1 << 20);
    return mib * 8 <= 32 ? 8 : mib * 3 >= 32 ? 3 : (int)(32 / mib);
}

/* Keeps the first error. Holding the lock. */
static void note_error(render_sequence *s, const char *msg)
{
    if (!s->error[0])
        snprintf(s->error, sizeof s->error, "%s", msg);
}

static void *writer(void *arg)
{
    render_sequence *s = arg;
    pthread_mutex_lock(&s->lock);
    for (;;) {
        while (s->written == s->drawn && !(s->stop && s->written == s->queued))
            pthread_cond_wait(&s->changed, &s->lock);
        if (s->written == s->queued && s->stop)
            break;
        frame *fr = &s->frames[s->written % s->def.queue];
        pthread_mutex_unlock(&s->lock);
        char err[512];
        int rc = fr->failed ? 0 : render_png_write(fr->path, &fr->im, &s->def.png, err, sizeof err);
        pthread_mutex_lock(&s->lock);
        if (rc)
            note_error(s, err);
        s->written++;
        pthread_cond_broadcast(&s->changed);
    }
    pthread_mutex_unlock(&s->lock);
    return NULL;
}

static void *drawer(void *arg)
{
    render_sequence *s = arg;
    pthread_mutex_lock(&s->lock);
    for (;;) {
        while (s->drawn == s->queued && !s->release && !s->stop)
            pthread_cond_wait(&s->changed, &s->lock);
        if (s->drawn == s->queued) {
            /* Idle and asked to let go: the caller may use the context again. */
            if (s->rc)
                render_glctx_release(s->rc->gl);
            s->rc = NULL;
            s->release = false;
            pthread_cond_broadcast(&s->changed);
            if (s->stop)
                break;
            continue;
        }
        frame *fr = &s->frames[s->drawn % s->def.queue];
        render_context *rc = s->rc;
        pthread_mutex_unlock(&s->lock);
        char err[512];
        int st = fr->gl ? render_job_draw(rc, &fr->job, &fr->im, err, sizeof err) : 0;
        pthread_mutex_lock(&s->lock);
        if (st) {
            fr->failed = true;
            note_error(s, err);
        }
        s->drawn++;
        pthread_cond_broadcast(&s->changed);
    }
    pthread_mutex_unlock(&s->lock);
    return NULL;
}

render_sequence *render_sequence_create(const render_sequence_def *d, char *err, size_t errlen)
{
    if (d->queue < 1 || d->queue > 64) {
        snprintf(err, errlen, "frame queue of %d: must be 1..64", d->queue);
        return NULL;
    }
    render_sequence *s = calloc(1, sizeof *s);
    if (!s || !(s->frames = calloc((size_t)d->queue, sizeof *s->frames))) {
        free(s);
        snprintf(err, errlen, "out of memory for the frame queue");
        return NULL;
    }
    s->def = *d;
    pthread_mutex_init(&s->lock, NULL);
    pthread_cond_init(&s->changed, NULL);
    if (pthread_create(&s->writer, NULL, writer, s)) {
        snprintf(err, errlen, "cannot start the PNG writer thread");
        pthread_cond_destroy(&s->changed);
        pthread_mutex_destroy(&s->lock);
        free(s->frames);
        free(s);
        return NULL;
    }
    return s;
}

/* Takes the pending error, if any, into err. Holding the lock. */
static int take_error(render_sequence *s, char *err, size_t errlen)
{
    if (!s->error[0])
        return 0;
    snprintf(err, errlen, "%s", s->error);
    s->error[0] = '\0';
    return -1;
}

/*
 * Waits until every frame is written and the drawer has let go of its
 * context, which is then the caller's again. Holding the lock, on the
 * caller's thread (the only one that touches in_sequence).
 */
static void drain(render_sequence *s)
{
    while (s->written < s->queued)
        pthread_cond_wait(&s->changed, &s->lock);
    render_context *held = s->rc;
    if (held) {
        s->release = true;
        pthread_cond_broadcast(&s->changed);
        while (s->rc)
            pthread_cond_wait(&s->changed, &s->lock);
        held->in_sequence = false;
    }
}

/*
 * Waits for a free frame, reports a pending error, and returns the frame
 * (which no thread touches until it is queued), or NULL with the message.
 * rc: the context the frame will be drawn with, or NULL.
 */
static frame *free_frame(render_sequence *s, render_context *rc, char *err, size_t errlen)
{
    pthread_mutex_lock(&s->lock);
    /* One context at a time on the drawer: a new one waits for the old one's frames. */
    if (rc && s->rc && s->rc != rc)
        drain(s);
    while (s->queued - s->written == s->def.queue)
        pthread_cond_wait(&s->changed, &s->lock);
    int st = take_error(s, err, errlen);
    frame *fr = &s->frames[s->queued % s->def.queue];
    pthread_mutex_unlock(&s->lock);
    return st ? NULL : fr;
}

/* Sizes the frame's image and sets its path. 0, or -1 with a message. */
static int fill_frame(frame *fr, int w, int h, const char *path, char *err, size_t errlen)
{
    if (fr->im.width != w || fr->im.height != h) {
        render_image_free(&fr->im);
        if (render_image_alloc(&fr->im, w, h, err, errlen))
            return -1;
    }
    char *p = strdup(path);
    if (!p) {
        snprintf(err, errlen, "out of memory for the frame path");
        return -1;
    }
    free(fr->path);
    fr->path = p;
    fr->failed = false;
    return 0;
}

/* Hands a filled frame on. */
static void queue_frame(render_sequence *s, frame *fr, bool gl, render_context *rc)
{
    pthread_mutex_lock(&s->lock);
    fr->gl = gl;
    if (gl)
        s->rc = rc;
    /* An image with nothing before it to draw goes straight to the writer. */
    if (!gl && s->drawn == s->queued)
        s->drawn++;
    s->queued++;
    pthread_cond_broadcast(&s->changed);
    pthread_mutex_unlock(&s->lock);
}

int render_sequence_submit(render_sequence *s, const render_image *im, const char *path,
                           char *err, size_t errlen)
{
    if (!im || !im->px || im->width < 1 || im->height < 1 || !path || !path[0]) {
        snprintf(err, errlen, "frame to write: empty image or path");
        return -1;
    }
    frame *fr = free_frame(s, NULL, err, errlen);
    if (!fr || fill_frame(fr, im->width, im->height, path, err, errlen))
        return -1;
    size_t row = (size_t)im->width * 4;
    for (int y = 0; y < im->height; y++)
        memcpy((unsigned char *)fr->im.px + (size_t)y * (size_t)fr->im.stride,
               (const unsigned char *)im->px + (size_t)y * (size_t)im->stride, row);
    queue_frame(s, fr, false, NULL);
    return 0;
}

int render_sequence_draw(render_sequence *s, render_context *rc, const render_view *v,
                         const render_frame *f, const char *path, char *err, size_t errlen)
{
    if (!path || !path[0]) {
        snprintf(err, errlen, "frame to write: empty path");
        return -1;
    }
    bool gl = v->kind != RENDER_VIEW_SENSORS;
    frame *fr = free_frame(s, gl ? rc : NULL, err, errlen);
    if (!fr || fill_frame(fr, rc->def.width, rc->def.height, path, err, errlen))
        return -1;
    /* The sensors view is cairo only, and reads the sensors: drawn here and now. */
    if (!gl) {
        if (render_draw_now(rc, v, f, &fr->im, err, errlen))
            return -1;
        queue_frame(s, fr, false, NULL);
        return 0;
    }
    if (render_prepare(rc, v, f, &fr->job, err, errlen))
        return -1;
    if (!s->have_drawer) {
        if (pthread_create(&s->drawer, NULL, drawer, s)) {
            snprintf(err, errlen, "cannot start the frame drawing thread");
            return -1;
        }
        s->have_drawer = true;
    }
    /* The drawer makes the context current on itself; it may be current here. */
    render_glctx_release(rc->gl);
    rc->in_sequence = true;
    queue_frame(s, fr, true, rc);
    return 0;
}

int render_sequence_flush(render_sequence *s, char *err, size_t errlen)
{
    pthread_mutex_lock(&s->lock);
    drain(s);
    int rc = take_error(s, err, errlen);
    pthread_mutex_unlock(&s->lock);
    return rc;
}

void render_sequence_destroy(render_sequence *s)
{
    if (!s)
        return;
    pthread_mutex_lock(&s->lock);
    s->stop = true;
    render_context *held = s->rc;
    pthread_cond_broadcast(&s->changed);
    pthread_mutex_unlock(&s->lock);
    /* Both threads finish the frames they were given before they stop. */
    if (s->have_drawer)
        pthread_join(s->drawer, NULL);
    pthread_join(s->writer, NULL);
    if (held)
        held->in_sequence = false;
    for (int i = 0; i < s->def.queue; i++) {
        render_job_free(&s->frames[i].job);
        render_image_free(&s->frames[i].im);
        free(s->frames[i].path);
    }
    free(s->frames);
    pthread_cond_destroy(&s->changed);
    pthread_mutex_destroy(&s->lock);
    free(s);
}
