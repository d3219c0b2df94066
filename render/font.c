/*
 * font.c - DejaVu Sans through FreeType for cairo. The face is opened from a
 * fixed list of the places distributions install fonts-dejavu-core (or the
 * file named by MARIE_FONT), so the same font draws the same pixels on every
 * machine; it is loaded once per process and kept.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>

#include <cairo-ft.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include "context_priv.h"

static pthread_once_t font_once = PTHREAD_ONCE_INIT;
static FT_Library library;
static FT_Face face;
static cairo_font_face_t *cairo_face;
static char font_error[512];

static void font_load(void)
{
    static const char *const paths[] = {
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", /* Debian, Ubuntu */
        "/usr/share/fonts/TTF/DejaVuSans.ttf",             /* Arch */
        "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf", /* Fedora */
        "/usr/share/fonts/dejavu/DejaVuSans.ttf",          /* older Fedora, openSUSE */
        "/usr/local/share/fonts/DejaVuSans.ttf",
    };
    if (FT_Init_FreeType(&library)) {
        snprintf(font_error, sizeof font_error, "cannot initialise FreeType");
        return;
    }
    const char *env = getenv("MARIE_FONT");
    if (env && env[0]) {
        if (FT_New_Face(library, env, 0, &face)) {
            snprintf(font_error, sizeof font_error,
                     "MARIE_FONT=%s: not a font file FreeType can open", env);
            return;
        }
    } else {
        for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++)
            if (!FT_New_Face(library, paths[i], 0, &face))
                break;
        if (!face) {
            snprintf(font_error, sizeof font_error,
                     "DejaVu Sans not found (install fonts-dejavu-core, or set MARIE_FONT "
                     "to a .ttf file)");
            return;
        }
    }
    cairo_face = cairo_ft_font_face_create_for_ft_face(face, 0);
    if (cairo_font_face_status(cairo_face) != CAIRO_STATUS_SUCCESS) {
        snprintf(font_error, sizeof font_error, "cairo cannot use the font: %s",
                 cairo_status_to_string(cairo_font_face_status(cairo_face)));
        cairo_face = NULL;
    }
}

cairo_font_face_t *render_font(char *err, size_t errlen)
{
    pthread_once(&font_once, font_load);
    if (!cairo_face)
        snprintf(err, errlen, "%s", font_error);
    return cairo_face;
}

void render_text_setup(cairo_t *cr, cairo_font_face_t *f, double size)
{
    /* Grey antialiasing, no hinting: the same glyph pixels whatever the local font settings. */
    cairo_font_options_t *o = cairo_font_options_create();
    cairo_font_options_set_antialias(o, CAIRO_ANTIALIAS_GRAY);
    cairo_font_options_set_hint_style(o, CAIRO_HINT_STYLE_NONE);
    cairo_font_options_set_hint_metrics(o, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_subpixel_order(o, CAIRO_SUBPIXEL_ORDER_DEFAULT);
    cairo_set_font_options(cr, o);
    cairo_font_options_destroy(o);
    cairo_set_font_face(cr, f);
    cairo_set_font_size(cr, size);
}

cairo_surface_t *render_cairo_surface(render_image *out)
{
    return cairo_image_surface_create_for_data((unsigned char *)out->px, CAIRO_FORMAT_ARGB32,
                                               out->width, out->height, out->stride);
}
