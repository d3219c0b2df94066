/*
 * gl_osmesa.c - OSMesa backend: llvmpipe behind libOSMesa.
 *
 * Frames are drawn into the framebuffer object of gl.c, as with EGL, not
 * into OSMesa's own buffer: a window-system buffer is stored top row first,
 * an FBO bottom row first, and llvmpipe rasterizes the two orientations
 * with different rounding. Through the same FBO both backends give the
 * same pixels, bit for bit. OSMesa's buffer is a 16 x 16 placeholder.
 *
 * libOSMesa is opened at run time (dlopen), so that marie still starts on
 * systems whose Mesa (25.1 and later) no longer ships it; the backend then
 * reports itself unavailable and EGL remains.
 */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GL/osmesa.h>

#include "gl_priv.h"

/* The OSMesa calls we make, looked up once per process. */
typedef struct osmesa_api {
    bool loaded;
    char why[256]; /* reason it could not be loaded */
    OSMesaContext (*CreateContextExt)(GLenum, GLint, GLint, GLint, OSMesaContext);
    GLboolean (*MakeCurrent)(OSMesaContext, void *, GLenum, GLsizei, GLsizei);
    void (*DestroyContext)(OSMesaContext);
    OSMESAproc (*GetProcAddress)(const char *);
} osmesa_api;

static osmesa_api api;
static pthread_once_t api_once = PTHREAD_ONCE_INIT;

static void api_load(void)
{
    /* The library is never closed: Mesa does not support being unloaded. */
    static const char *const names[] = {"libOSMesa.so.8", "libOSMesa.so"};
    void *h = NULL;
    for (size_t i = 0; i < sizeof names / sizeof names[0] && !h; i++)
        h = dlopen(names[i], RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        snprintf(api.why, sizeof api.why,
                 "OSMesa is not available (%s); install libosmesa6 or use --gl egl", dlerror());
        return;
    }
    api.CreateContextExt = (OSMesaContext(*)(GLenum, GLint, GLint, GLint, OSMesaContext))
        dlsym(h, "OSMesaCreateContextExt");
    api.MakeCurrent = (GLboolean(*)(OSMesaContext, void *, GLenum, GLsizei, GLsizei))
        dlsym(h, "OSMesaMakeCurrent");
    api.DestroyContext = (void (*)(OSMesaContext))dlsym(h, "OSMesaDestroyContext");
    api.GetProcAddress = (OSMESAproc(*)(const char *))dlsym(h, "OSMesaGetProcAddress");
    if (!api.CreateContextExt || !api.MakeCurrent || !api.DestroyContext ||
        !api.GetProcAddress) {
        snprintf(api.why, sizeof api.why, "libOSMesa lacks the OSMesa 8 entry points");
        return;
    }
    api.loaded = true;
}

static bool osmesa_loaded(char *err, size_t errlen)
{
    pthread_once(&api_once, api_load);
    if (!api.loaded)
        snprintf(err, errlen, "%s", api.why);
    return api.loaded;
}

typedef struct osmesa_ctx {
    render_glctx base;
    OSMesaContext ctx;
    unsigned char buffer[4 * 16 * 16]; /* the default framebuffer, never drawn into */
} osmesa_ctx;

static render_glproc osmesa_get(const char *name)
{
    return (render_glproc)api.GetProcAddress(name);
}

static int osmesa_make_current(render_glctx *c, char *err, size_t errlen)
{
    if (!c) {
        api.MakeCurrent(NULL, NULL, 0, 0, 0);
        return 0;
    }
    osmesa_ctx *o = (osmesa_ctx *)c;
    if (!api.MakeCurrent(o->ctx, o->buffer, GL_UNSIGNED_BYTE, 16, 16)) {
        snprintf(err, errlen, "OSMesaMakeCurrent failed");
        return -1;
    }
    if (c->fbo)
        c->gl.BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    return 0;
}

static void osmesa_destroy(render_glctx *c)
{
    osmesa_ctx *o = (osmesa_ctx *)c;
    if (o->ctx)
        api.DestroyContext(o->ctx);
    render_glctx_fbo_free(c);
    free(o);
}

static render_glctx *osmesa_create(int w, int h, char *err, size_t errlen)
{
    if (!osmesa_loaded(err, errlen))
        return NULL;
    osmesa_ctx *o = calloc(1, sizeof *o);
    if (!o) {
        snprintf(err, errlen, "out of memory for an OSMesa context");
        return NULL;
    }
    o->base.backend = &render_gl_osmesa;
    o->base.width = w;
    o->base.height = h;
    /* RGBA, as the EGL backend's renderbuffer: llvmpipe then blends both alike, bit for bit. */
    o->ctx = api.CreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!o->ctx) {
        snprintf(err, errlen, "OSMesaCreateContextExt failed (24-bit depth, RGBA)");
        osmesa_destroy(&o->base);
        return NULL;
    }
    if (osmesa_make_current(&o->base, err, errlen) ||
        render_glfn_load(&o->base.gl, osmesa_get, err, errlen) ||
        render_glctx_fbo_init(&o->base, err, errlen)) {
        api.MakeCurrent(NULL, NULL, 0, 0, 0);
        osmesa_destroy(&o->base);
        return NULL;
    }
    return &o->base;
}

static bool osmesa_available(char *err, size_t errlen)
{
    return osmesa_loaded(err, errlen);
}

const render_glbackend render_gl_osmesa = {
    .name = "osmesa",
    .create = osmesa_create,
    .make_current = osmesa_make_current,
    .destroy = osmesa_destroy,
    .available = osmesa_available,
};
