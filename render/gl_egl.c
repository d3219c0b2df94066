/*
 * gl_egl.c - EGL backend: Mesa's surfaceless platform (llvmpipe, no display,
 * no window system), rendering into a framebuffer object.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include "gl_priv.h"

/*
 * The display is opened once and shared by every context of the process. It
 * is never terminated: eglTerminate unloads Mesa's driver, which leaves some
 * of its allocations unreachable (LeakSanitizer reports them), and a later
 * context would pay for loading the driver again.
 */
static pthread_mutex_t display_lock = PTHREAD_MUTEX_INITIALIZER;
static EGLDisplay display = EGL_NO_DISPLAY;

typedef struct egl_ctx {
    render_glctx base;
    EGLContext ctx;
} egl_ctx;

/* Opens the surfaceless display if it is not open yet. */
static int display_open(char *err, size_t errlen)
{
    pthread_mutex_lock(&display_lock);
    int rc = 0;
    if (display == EGL_NO_DISPLAY) {
        const char *ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
        EGLDisplay d = EGL_NO_DISPLAY;
        EGLint major, minor;
        if (!ext || !strstr(ext, "EGL_MESA_platform_surfaceless")) {
            snprintf(err, errlen, "EGL has no EGL_MESA_platform_surfaceless (Mesa's EGL is needed)");
            rc = -1;
        } else if ((d = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY,
                                              NULL)) == EGL_NO_DISPLAY ||
                   !eglInitialize(d, &major, &minor)) {
            snprintf(err, errlen, "cannot open the EGL surfaceless display (EGL error 0x%04x)",
                     (unsigned)eglGetError());
            rc = -1;
        } else {
            display = d;
        }
    }
    pthread_mutex_unlock(&display_lock);
    return rc;
}

static render_glproc egl_get(const char *name)
{
    return (render_glproc)eglGetProcAddress(name);
}

static int egl_make_current(render_glctx *c, char *err, size_t errlen)
{
    /* The bound API is per thread: bind it wherever the context is used. */
    eglBindAPI(EGL_OPENGL_API);
    EGLContext ctx = c ? ((egl_ctx *)c)->ctx : EGL_NO_CONTEXT;
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        snprintf(err, errlen, "eglMakeCurrent failed (EGL error 0x%04x)", (unsigned)eglGetError());
        return -1;
    }
    if (c && c->fbo)
        c->gl.BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    return 0;
}

static void egl_destroy(render_glctx *c)
{
    egl_ctx *e = (egl_ctx *)c;
    /* Not current here (the seam released it), so it is freed at once, FBO included. */
    if (e->ctx != EGL_NO_CONTEXT)
        eglDestroyContext(display, e->ctx);
    render_glctx_fbo_free(c);
    free(e);
}

static render_glctx *egl_create(int w, int h, char *err, size_t errlen)
{
    egl_ctx *e = calloc(1, sizeof *e);
    if (!e) {
        snprintf(err, errlen, "out of memory for an EGL context");
        return NULL;
    }
    e->base.backend = &render_gl_egl;
    e->base.width = w;
    e->base.height = h;
    e->ctx = EGL_NO_CONTEXT;
    if (display_open(err, errlen)) {
        free(e);
        return NULL;
    }
    eglBindAPI(EGL_OPENGL_API);
    /* A context without a config renders only into FBOs, which is all we need. */
    e->ctx = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, NULL);
    if (e->ctx == EGL_NO_CONTEXT) {
        snprintf(err, errlen, "eglCreateContext failed (EGL error 0x%04x)", (unsigned)eglGetError());
        free(e);
        return NULL;
    }
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx)) {
        snprintf(err, errlen, "eglMakeCurrent failed (EGL error 0x%04x)", (unsigned)eglGetError());
        egl_destroy(&e->base);
        return NULL;
    }
    if (render_glfn_load(&e->base.gl, egl_get, err, errlen) ||
        render_glctx_fbo_init(&e->base, err, errlen)) {
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        egl_destroy(&e->base);
        return NULL;
    }
    return &e->base;
}

static bool egl_available(char *err, size_t errlen)
{
    return display_open(err, errlen) == 0;
}

const render_glbackend render_gl_egl = {
    .name = "egl",
    .create = egl_create,
    .make_current = egl_make_current,
    .destroy = egl_destroy,
    .available = egl_available,
};
