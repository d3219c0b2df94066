/*
 * gl_priv.h - the seam between the renderer and its off-screen GL contexts.
 *
 * A backend creates a context and makes it current on the calling thread;
 * every backend then draws into the same kind of framebuffer object of
 * w x h pixels (RGBA8, 24-bit depth), read back into a render_image. Every GL entry point the renderer calls goes through the
 * table of the context, filled from the backend's own GetProcAddress, so
 * that OSMesa and EGL contexts can live side by side in one process without
 * depending on which library the linker bound the gl* symbols to.
 */
#ifndef MARIE_RENDER_GL_H
#define MARIE_RENDER_GL_H

#include <GL/gl.h>
#include <GL/glext.h>

#include "render.h"

/*
 * On little-endian machines the framebuffer holds blue in its red channel
 * and red in its blue one, so that glReadPixels(GL_RGBA, GL_UNSIGNED_BYTE)
 * gives our 0xAARRGGBB words as a plain copy (Mesa's fast path, 0.1 ms at
 * 640x480) instead of a per-pixel swizzle (0.25 ms). Every colour handed to
 * GL goes through render_gl_color or render_vbuf_push, which swap; blending,
 * lighting (grey lights) and rounding work channel by channel, so the pixels
 * are the same.
 */
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define RENDER_GL_SWAP_RB 1
#else
#define RENDER_GL_SWAP_RB 0
#endif

/* The GL 1.x-3.0 entry points the renderer uses: X(return type, name, arguments). */
#define RENDER_GL_FUNCTIONS(X)                                                        \
    X(void, Clear, (GLbitfield))                                                      \
    X(void, ClearColor, (GLfloat, GLfloat, GLfloat, GLfloat))                         \
    X(void, ClearDepth, (GLdouble))                                                   \
    X(void, Enable, (GLenum))                                                         \
    X(void, Disable, (GLenum))                                                        \
    X(void, Viewport, (GLint, GLint, GLsizei, GLsizei))                               \
    X(void, MatrixMode, (GLenum))                                                     \
    X(void, LoadIdentity, (void))                                                     \
    X(void, LoadMatrixd, (const GLdouble *))                                          \
    X(void, MultMatrixd, (const GLdouble *))                                          \
    X(void, PushMatrix, (void))                                                       \
    X(void, PopMatrix, (void))                                                        \
    X(void, DepthFunc, (GLenum))                                                      \
    X(void, DepthMask, (GLboolean))                                                   \
    X(void, BlendFunc, (GLenum, GLenum))                                              \
    X(void, ColorMask, (GLboolean, GLboolean, GLboolean, GLboolean))                  \
    X(void, ShadeModel, (GLenum))                                                     \
    X(void, Lightfv, (GLenum, GLenum, const GLfloat *))                               \
    X(void, LightModelfv, (GLenum, const GLfloat *))                                  \
    X(void, ColorMaterial, (GLenum, GLenum))                                          \
    X(void, Color4f, (GLfloat, GLfloat, GLfloat, GLfloat))                            \
    X(void, Normal3f, (GLfloat, GLfloat, GLfloat))                                    \
    X(void, LineWidth, (GLfloat))                                                     \
    X(void, PointSize, (GLfloat))                                                     \
    X(void, PolygonOffset, (GLfloat, GLfloat))                                        \
    X(void, ClipPlane, (GLenum, const GLdouble *))                                    \
    X(void, EnableClientState, (GLenum))                                              \
    X(void, DisableClientState, (GLenum))                                             \
    X(void, VertexPointer, (GLint, GLenum, GLsizei, const void *))                    \
    X(void, NormalPointer, (GLenum, GLsizei, const void *))                           \
    X(void, ColorPointer, (GLint, GLenum, GLsizei, const void *))                     \
    X(void, DrawArrays, (GLenum, GLint, GLsizei))                                     \
    X(void, GenBuffers, (GLsizei, GLuint *))                                          \
    X(void, BindBuffer, (GLenum, GLuint))                                             \
    X(void, BufferData, (GLenum, GLsizeiptr, const void *, GLenum))                   \
    X(void, DeleteBuffers, (GLsizei, const GLuint *))                                 \
    X(void, Finish, (void))                                                           \
    X(void, ReadPixels, (GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void *))     \
    X(void, PixelStorei, (GLenum, GLint))                                             \
    X(GLenum, GetError, (void))                                                       \
    X(const GLubyte *, GetString, (GLenum))                                           \
    X(void, GenFramebuffers, (GLsizei, GLuint *))                                     \
    X(void, BindFramebuffer, (GLenum, GLuint))                                        \
    X(void, DeleteFramebuffers, (GLsizei, const GLuint *))                            \
    X(void, GenRenderbuffers, (GLsizei, GLuint *))                                    \
    X(void, BindRenderbuffer, (GLenum, GLuint))                                       \
    X(void, DeleteRenderbuffers, (GLsizei, const GLuint *))                           \
    X(void, RenderbufferStorage, (GLenum, GLenum, GLsizei, GLsizei))                  \
    X(void, FramebufferRenderbuffer, (GLenum, GLenum, GLenum, GLuint))                \
    X(GLenum, CheckFramebufferStatus, (GLenum))                                       \
    X(void, DrawBuffer, (GLenum))                                                     \
    X(void, ReadBuffer, (GLenum))

/* The table of a context. */
typedef struct render_glfn {
#define RENDER_GL_FIELD(ret, name, args) ret(APIENTRY *name) args;
    RENDER_GL_FUNCTIONS(RENDER_GL_FIELD)
#undef RENDER_GL_FIELD
} render_glfn;

typedef struct render_glctx render_glctx;

/* One backend: what each of gl_osmesa.c and gl_egl.c provides. */
typedef struct render_glbackend {
    const char *name;
    /* Creates the context; NULL with a message. */
    render_glctx *(*create)(int w, int h, char *err, size_t errlen);
    /* Makes it current on this thread (NULL releases); 0 or -1 with a message. */
    int (*make_current)(render_glctx *c, char *err, size_t errlen);
    void (*destroy)(render_glctx *c);
    /* Checks that the backend's library and display exist. */
    bool (*available)(char *err, size_t errlen);
} render_glbackend;

/* Common head of every backend's context. */
struct render_glctx {
    const render_glbackend *backend;
    int width, height; /* px */
    render_glfn gl;    /* entry points, valid while the context is current */
    GLuint fbo, color, depth; /* the framebuffer object frames are drawn into */
    bool pack_invert;  /* GL_MESA_pack_invert: read back top row first, straight into the image */
    uint32_t *scratch; /* width * height words, the bottom-up read-back without it */
};

extern const render_glbackend render_gl_osmesa;
extern const render_glbackend render_gl_egl;

/* A GL entry point as GetProcAddress returns it (cast to its real type). */
typedef void (*render_glproc)(void);

/* Fills the table from a GetProcAddress; -1 with the first missing name. */
int render_glfn_load(render_glfn *fn, render_glproc (*get)(const char *name), char *err,
                     size_t errlen);

/* Creates the FBO (RGBA8 colour, 24-bit depth) of a current context and binds it. */
int render_glctx_fbo_init(render_glctx *c, char *err, size_t errlen);

/* Frees the read-back buffer (the FBO dies with its context). */
void render_glctx_fbo_free(render_glctx *c);

/* glColor4f and glClearColor of an sRGB colour, in the framebuffer's channel order. */
void render_gl_color(const render_glfn *gl, float r, float g, float b, float a);
void render_gl_clear_color(const render_glfn *gl, float r, float g, float b, float a);

/* Waits for the frame and copies it, top row first, into out (w x h). The context is current. */
int render_glctx_read(render_glctx *c, render_image *out, char *err, size_t errlen);

/* Creates a context of the chosen backend (width, height already checked). */
render_glctx *render_glctx_create(render_gl g, int w, int h, char *err, size_t errlen);

/* Makes c current on this thread, first releasing a context of the other backend. */
int render_glctx_make_current(render_glctx *c, char *err, size_t errlen);

/* Releases c if it is current on this thread (so that another thread may make it current). */
void render_glctx_release(render_glctx *c);

/* Releases c if current on this thread, then destroys it. Safe on NULL. */
void render_glctx_destroy(render_glctx *c);

#endif
