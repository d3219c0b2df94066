/*
 * overlay.c - the text over a frame (simulation time, and per robot its
 * name, speed, curvature and active exception), the robots' names and a
 * scale bar in the plan view. Drawn with cairo onto the read-back pixels.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "context_priv.h"

enum { MAX_LINES = RENDER_OVERLAY_LINES };

typedef render_text_line text_line;

static void robot_line(const render_context *rc, const render_frame *f, int i, text_line *l)
{
    const render_robot_state *r = &f->robots[i];
    snprintf(l->main, sizeof l->main, "%s   speed %.2f m/s   curvature %.3f 1/m",
             rc->w->robots[i].name, r->speed, r->curvature);
    if (r->exception && r->exception[0])
        snprintf(l->exception, sizeof l->exception, "   exception: %s", r->exception);
    else
        l->exception[0] = '\0';
}

/* Up to MAX_LINES lines: the time, then the robots the view is about. */
int render_overlay_lines(const render_context *rc, const render_view *v, const render_frame *f,
                         text_line *lines)
{
    int n = 0;
    snprintf(lines[n].main, sizeof lines[n].main, "t = %.3f s   %s", f->t, rc->w->name);
    lines[n++].exception[0] = '\0';
    bool all = v->kind == RENDER_VIEW_TOP || v->kind == RENDER_VIEW_FIXED;
    if (!all) {
        if (f->nrobots > 0)
            robot_line(rc, f, v->robot, &lines[n++]);
        return n;
    }
    for (int i = 0; i < f->nrobots && n < MAX_LINES; i++) {
        if (n == MAX_LINES - 1 && f->nrobots - i > 1) {
            snprintf(lines[n].main, sizeof lines[n].main, "... and %d more robots", f->nrobots - i);
            lines[n++].exception[0] = '\0';
            break;
        }
        robot_line(rc, f, i, &lines[n++]);
    }
    return n;
}

/* The lines in a dark box in one corner of a w x h image. */
static void text_box(cairo_t *cr, const text_line *lines, int n, double size, render_corner corner,
                     double w, double h)
{
    double pad = 0.5 * size, lh = 1.3 * size, wmax = 0.0;
    for (int i = 0; i < n; i++) {
        cairo_text_extents_t a, b;
        cairo_text_extents(cr, lines[i].main, &a);
        cairo_text_extents(cr, lines[i].exception, &b);
        wmax = fmax(wmax, a.x_advance + b.x_advance);
    }
    double bw = wmax + 2.0 * pad, bh = n * lh + pad;
    bool right = corner == RENDER_CORNER_TOP_RIGHT || corner == RENDER_CORNER_BOTTOM_RIGHT;
    bool bottom = corner == RENDER_CORNER_BOTTOM_LEFT || corner == RENDER_CORNER_BOTTOM_RIGHT;
    double x0 = right ? w - 4.0 - bw : 4.0, y0 = bottom ? h - 4.0 - bh : 4.0;
    cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, 0.6);
    cairo_rectangle(cr, x0, y0, bw, bh);
    cairo_fill(cr);
    for (int i = 0; i < n; i++) {
        cairo_move_to(cr, x0 + pad, y0 + pad + 0.95 * size + i * lh);
        cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
        cairo_show_text(cr, lines[i].main);
        if (lines[i].exception[0]) {
            cairo_set_source_rgb(cr, 1.0, 0.5, 0.3);
            cairo_show_text(cr, lines[i].exception);
        }
    }
}

/* Text with a dark halo, readable on any floor. */
static void halo_text(cairo_t *cr, double x, double y, const char *s)
{
    cairo_move_to(cr, x, y);
    cairo_text_path(cr, s);
    cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, 0.8);
    cairo_set_line_width(cr, 3.0);
    cairo_stroke_preserve(cr);
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_fill(cr);
}

/* Robot names beside the robots and a scale bar, in the plan view: bottom
   left, or bottom right when the overlay is there. */
static void plan_marks(render_context *rc, int nrobots, const render_robot_state *robots,
                       const render_camera *cam, cairo_t *cr, double size, bool bar_right)
{
    for (int i = 0; i < nrobots; i++) {
        double p[3] = {robots[i].x, robots[i].y, 0.0}, x, y;
        if (render_camera_project(cam, rc->def.width, rc->def.height, p, &x, &y))
            halo_text(cr, x + 0.8 * size, y - 0.8 * size, rc->w->robots[i].name);
    }
    /* The longest round length under a quarter of the width. */
    static const double steps[] = {0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
    double len = steps[0];
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++)
        if (steps[i] * cam->px_per_m <= 0.25 * rc->def.width)
            len = steps[i];
    double px = len * cam->px_per_m, y0 = rc->def.height - 0.8 * size;
    double x0 = bar_right ? rc->def.width - 0.5 * size - 4.0 - px : 0.5 * size + 4.0;
    cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, 0.8);
    cairo_rectangle(cr, x0 - 1.0, y0 - 4.0, px + 2.0, 6.0);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_rectangle(cr, x0, y0 - 3.0, px, 4.0);
    cairo_fill(cr);
    char label[32];
    snprintf(label, sizeof label, len < 1.0 ? "%.1f m" : "%.0f m", len);
    halo_text(cr, x0, y0 - 8.0, label);
}

int render_overlay(render_context *rc, const text_line *lines, int nlines,
                   render_corner corner, const render_camera *cam, int nrobots,
                   const render_robot_state *robots, render_image *out, char *err,
                   size_t errlen)
{
    cairo_font_face_t *face = render_font(err, errlen);
    if (!face)
        return -1;
    cairo_surface_t *surf = render_cairo_surface(out);
    cairo_t *cr = cairo_create(surf);
    render_text_setup(cr, face, rc->font_size);
    if (cam && cam->ortho)
        plan_marks(rc, nrobots, robots, cam, cr, rc->font_size,
                   corner == RENDER_CORNER_BOTTOM_LEFT);
    text_box(cr, lines, nlines, rc->font_size, corner, out->width, out->height);
    cairo_status_t st = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_flush(surf);
    cairo_surface_destroy(surf);
    if (st != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "drawing the overlay: %s", cairo_status_to_string(st));
        return -1;
    }
    return 0;
}
