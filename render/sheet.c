/*
 * sheet.c - contact sheets: images scaled into the cells of a grid, each
 * with its caption beneath, drawn with cairo. `marie diff` lays out the
 * failing frames of a sequence with their diff images this way, and sweeps
 * the frames of their runs.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "context_priv.h"

enum { MAX_COLUMNS = 64, MIN_CELL = 16, MAX_CELL = 4096 };

/* Height of a scaled image in a cell cell_width wide, at least 1 px. */
static int scaled_height(const render_image *im, int cell_width)
{
    double h = (double)im->height * cell_width / im->width;
    return h < 1.0 ? 1 : (int)lround(h);
}

/* Draws one item into its cell, whose top left is x, y. */
static void draw_item(cairo_t *cr, const render_sheet_item *it, double x, double y, int cw, int ch,
                      double font)
{
    if (it->image && it->image->px) {
        render_image *im = (render_image *)it->image;
        /* RGB24: the alpha byte is ignored, so a frame with straight alpha is not
           taken for premultiplied. */
        cairo_surface_t *src = cairo_image_surface_create_for_data(
            (unsigned char *)im->px, CAIRO_FORMAT_RGB24, im->width, im->height, im->stride);
        double s = (double)cw / im->width;
        cairo_save(cr);
        cairo_rectangle(cr, x, y, cw, scaled_height(im, cw));
        cairo_clip(cr);
        cairo_translate(cr, x, y);
        cairo_scale(cr, s, s);
        cairo_set_source_surface(cr, src, 0.0, 0.0);
        cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_GOOD);
        cairo_paint(cr);
        cairo_restore(cr);
        cairo_surface_destroy(src);
    } else {
        /* No image (a frame missing on one side): a hatched cell. */
        cairo_save(cr);
        cairo_rectangle(cr, x, y, cw, ch);
        cairo_clip(cr);
        cairo_set_source_rgb(cr, 0.35, 0.1, 0.1);
        cairo_set_line_width(cr, 2.0);
        for (double d = -ch; d < cw; d += 12.0) {
            cairo_move_to(cr, x + d, y + ch);
            cairo_line_to(cr, x + d + ch, y);
        }
        cairo_stroke(cr);
        cairo_restore(cr);
    }
    if (it->label) {
        cairo_save(cr);
        cairo_rectangle(cr, x, y + ch, cw, 1.6 * font);
        cairo_clip(cr);
        cairo_set_source_rgb(cr, 0.95, 0.95, 0.95);
        cairo_move_to(cr, x + 2.0, y + ch + 1.2 * font);
        cairo_show_text(cr, it->label);
        cairo_restore(cr);
    }
}

int render_sheet(const render_sheet_item *items, int n, int columns, int cell_width,
                 render_image *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (!items || n < 1 || columns < 1 || columns > MAX_COLUMNS || cell_width < MIN_CELL ||
        cell_width > MAX_CELL) {
        snprintf(err, errlen,
                 "contact sheet: %d images in %d columns of %d px: needs 1 image or more, "
                 "1..%d columns, cells %d..%d px wide",
                 n, columns, cell_width, MAX_COLUMNS, MIN_CELL, MAX_CELL);
        return -1;
    }
    /* Cells are as tall as the tallest scaled image (a missing one: 3:4). */
    int ch = 1;
    for (int i = 0; i < n; i++) {
        const render_image *im = items[i].image;
        int h = im && im->px && im->width > 0 ? scaled_height(im, cell_width)
                                              : (int)lround(0.75 * cell_width);
        ch = h > ch ? h : ch;
    }
    double font = fmax(9.0, fmin(16.0, cell_width / 24.0));
    int pad = 6, label = (int)ceil(1.6 * font), cols = n < columns ? n : columns;
    int rows = (n + cols - 1) / cols;
    long long w = (long long)cols * (cell_width + pad) + pad;
    long long h = (long long)rows * (ch + label + pad) + pad;
    if (w * h > RENDER_PNG_MAX_PIXELS_DEFAULT || w > 65536 || h > 65536) {
        snprintf(err, errlen, "contact sheet: %lldx%lld pixels is more than the limit of %lld", w,
                 h, RENDER_PNG_MAX_PIXELS_DEFAULT);
        return -1;
    }
    cairo_font_face_t *face = render_font(err, errlen);
    if (!face || render_image_alloc(out, (int)w, (int)h, err, errlen))
        return -1;
    cairo_surface_t *surf = render_cairo_surface(out);
    cairo_t *cr = cairo_create(surf);
    cairo_set_source_rgb(cr, 0.16, 0.16, 0.18);
    cairo_paint(cr);
    render_text_setup(cr, face, font);
    for (int i = 0; i < n; i++) {
        double x = pad + (double)(i % cols) * (cell_width + pad);
        double y = pad + (double)(i / cols) * (ch + label + pad);
        draw_item(cr, &items[i], x, y, cell_width, ch, font);
    }
    cairo_status_t st = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_flush(surf);
    cairo_surface_destroy(surf);
    if (st != CAIRO_STATUS_SUCCESS) {
        render_image_free(out);
        snprintf(err, errlen, "drawing the contact sheet: %s", cairo_status_to_string(st));
        return -1;
    }
    /* cairo leaves the alpha byte of what it painted at 0xff: the sheet is opaque. */
    return 0;
}
