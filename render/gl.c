/* gl.c - the backend-independent half of the GL seam. */
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl_priv.h"

/* The context current on this thread, so that switching backends releases the other one. */
static _Thread_local render_glctx *current;

int render_glfn_load(render_glfn *fn, render_glproc (*get)(const char *name), char *err,
                     size_t errlen)
{
#define RENDER_GL_LOAD(ret, name, args)                                                  \
    fn->name = (ret(APIENTRY *) args)get("gl" #name);                                    \
    if (!fn->name) {                                                                     \
        snprintf(err, errlen, "the GL library lacks gl" #name " (OpenGL 3.0 needed)");   \
        return -1;                                                                       \
    }
    RENDER_GL_FUNCTIONS(RENDER_GL_LOAD)
#undef RENDER_GL_LOAD
    return 0;
}

static const render_glbackend *backend_of(render_gl g)
{
    assert(g >= 0 && g < RENDER_GL_BACKENDS);
    return g == RENDER_GL_OSMESA ? &render_gl_osmesa : &render_gl_egl;
}

render_glctx *render_glctx_create(render_gl g, int w, int h, char *err, size_t errlen)
{
    const render_glbackend *b = backend_of(g);
    /* Creating makes the new context current: release the old one first. */
    if (current) {
        current->backend->make_current(NULL, err, errlen);
        current = NULL;
    }
    render_glctx *c = b->create(w, h, err, errlen);
    if (c)
        current = c;
    return c;
}

int render_glctx_make_current(render_glctx *c, char *err, size_t errlen)
{
    if (current == c)
        return 0;
    if (current && current->backend != c->backend)
        current->backend->make_current(NULL, err, errlen);
    current = NULL;
    if (c->backend->make_current(c, err, errlen))
        return -1;
    current = c;
    return 0;
}

void render_glctx_release(render_glctx *c)
{
    if (c && current == c) {
        char err[8];
        c->backend->make_current(NULL, err, sizeof err);
        current = NULL;
    }
}

void render_glctx_destroy(render_glctx *c)
{
    if (!c)
        return;
    if (current == c) {
        char err[8];
        c->backend->make_current(NULL, err, sizeof err);
        current = NULL;
    }
    c->backend->destroy(c);
}

const char *render_gl_name(render_gl g)
{
    return backend_of(g)->name;
}

bool render_gl_available(render_gl g, char *err, size_t errlen)
{
    if (g < 0 || g >= RENDER_GL_BACKENDS) {
        snprintf(err, errlen, "unknown GL backend %d", (int)g);
        return false;
    }
    return backend_of(g)->available(err, errlen);
}

/* True if the context's extension string lists name. */
static bool has_extension(const render_glfn *gl, const char *name)
{
    const char *all = (const char *)gl->GetString(GL_EXTENSIONS);
    size_t n = strlen(name);
    for (const char *p = all; p && (p = strstr(p, name)); p += n)
        if ((p == all || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return true;
    return false;
}

int render_glctx_fbo_init(render_glctx *c, char *err, size_t errlen)
{
    const render_glfn *gl = &c->gl;
    /* Mesa can hand the rows over top first: no bottom-up copy to flip (0.15 ms at 640x480). */
    c->pack_invert = has_extension(gl, "GL_MESA_pack_invert");
    if (!c->pack_invert && !(c->scratch = malloc((size_t)c->width * (size_t)c->height * 4))) {
        snprintf(err, errlen, "out of memory for a %dx%d read-back buffer", c->width, c->height);
        return -1;
    }
    gl->GenFramebuffers(1, &c->fbo);
    gl->BindFramebuffer(GL_FRAMEBUFFER, c->fbo);
    gl->GenRenderbuffers(1, &c->color);
    gl->BindRenderbuffer(GL_RENDERBUFFER, c->color);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, c->width, c->height);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c->color);
    gl->GenRenderbuffers(1, &c->depth);
    gl->BindRenderbuffer(GL_RENDERBUFFER, c->depth);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, c->width, c->height);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, c->depth);
    gl->DrawBuffer(GL_COLOR_ATTACHMENT0);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
    GLenum st = gl->CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        snprintf(err, errlen, "the %dx%d framebuffer object is incomplete (status 0x%04x)",
                 c->width, c->height, (unsigned)st);
        return -1;
    }
    return 0;
}

void render_glctx_fbo_free(render_glctx *c)
{
    free(c->scratch);
    c->scratch = NULL;
}

void render_gl_color(const render_glfn *gl, float r, float g, float b, float a)
{
    if (RENDER_GL_SWAP_RB)
        gl->Color4f(b, g, r, a);
    else
        gl->Color4f(r, g, b, a);
}

void render_gl_clear_color(const render_glfn *gl, float r, float g, float b, float a)
{
    if (RENDER_GL_SWAP_RB)
        gl->ClearColor(b, g, r, a);
    else
        gl->ClearColor(r, g, b, a);
}

int render_glctx_read(render_glctx *c, render_image *out, char *err, size_t errlen)
{
    const render_glfn *gl = &c->gl;
    gl->PixelStorei(GL_PACK_ALIGNMENT, 4);
    bool direct = c->pack_invert && out->stride % 4 == 0;
    if (direct) {
        gl->PixelStorei(GL_PACK_ROW_LENGTH, out->stride / 4);
        gl->PixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
    } else if (!c->scratch &&
               !(c->scratch = malloc((size_t)c->width * (size_t)c->height * 4))) {
        snprintf(err, errlen, "out of memory for a %dx%d read-back buffer", c->width, c->height);
        return -1;
    }
    /* With red and blue swapped in the framebuffer, RGBA bytes are 0xAARRGGBB words on
       little-endian machines; elsewhere BGRA with the reversed packed type gives them. */
    gl->ReadPixels(0, 0, c->width, c->height, RENDER_GL_SWAP_RB ? GL_RGBA : GL_BGRA,
                   RENDER_GL_SWAP_RB ? GL_UNSIGNED_BYTE : GL_UNSIGNED_INT_8_8_8_8_REV,
                   direct ? out->px : c->scratch);
    if (direct) {
        gl->PixelStorei(GL_PACK_INVERT_MESA, GL_FALSE);
        gl->PixelStorei(GL_PACK_ROW_LENGTH, 0);
    }
    GLenum e = gl->GetError();
    if (e != GL_NO_ERROR) {
        snprintf(err, errlen, "GL error 0x%04x while rendering (%s)", (unsigned)e, c->backend->name);
        return -1;
    }
    if (direct)
        return 0;
    size_t row = (size_t)c->width * 4;
    for (int y = 0; y < c->height; y++)
        memcpy((unsigned char *)out->px + (size_t)y * (size_t)out->stride,
               c->scratch + (size_t)(c->height - 1 - y) * (size_t)c->width, row);
    return 0;
}
