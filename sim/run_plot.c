/*
 * run_plot.c - path.png: the true, dead-reckoned and commanded paths of every
 * robot over the world's outline, the starts and ends of its faults, with
 * axes in metres, a scale bar and a legend, drawn with cairo.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cairo.h>

#include "run_priv.h"

/* Pixels: the image, the plot's margins, and the legend's column at the right
   (outside the plot, so that it never hides a path or an obstacle). */
enum { PLOT_W = 1230, PLOT_H = 760, MARGIN_L = 70, MARGIN_R = 260, MARGIN_T = 40, MARGIN_B = 60,
       LEGEND_W = 220 };

/* One colour per robot, cycled. */
static const double robot_rgb[][3] = {
    {0.85, 0.15, 0.10}, {0.10, 0.35, 0.85}, {0.10, 0.60, 0.20},
    {0.65, 0.20, 0.70}, {0.90, 0.55, 0.00}, {0.00, 0.60, 0.65},
};

static void plot_style(cairo_t *cr, int kind);

typedef struct plot_frame {
    double x0, y0; /* world coordinates at the plot's lower left, m */
    double scale;  /* px per m */
    double px0, py0;
} plot_frame;

static void to_px(const plot_frame *f, double x, double y, double *px, double *py)
{
    *px = f->px0 + (x - f->x0) * f->scale;
    *py = f->py0 - (y - f->y0) * f->scale;
}

/* A "nice" tick step (1, 2 or 5 times a power of ten) giving about n ticks. */
static double nice_step(double span, int n)
{
    double raw = span / n, p = pow(10.0, floor(log10(raw)));
    double m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

static void draw_series(cairo_t *cr, const plot_frame *f, const sim_path_series *s)
{
    if (s->n < 1)
        return;
    double px, py;
    to_px(f, s->x[0], s->y[0], &px, &py);
    cairo_move_to(cr, px, py);
    for (int i = 1; i < s->n; i++) {
        to_px(f, s->x[i], s->y[i], &px, &py);
        cairo_line_to(cr, px, py);
    }
    cairo_stroke(cr);
}

static void draw_world(cairo_t *cr, const plot_frame *f, const world_db *w)
{
    double px, py;
    for (int r = 0; r < w->floor.nregions; r++) {
        const world_polygon *p = &w->floor.regions[r].shape;
        const float *c = w->materials[w->floor.regions[r].material].color;
        for (int i = 0; i < p->n; i++) {
            to_px(f, p->v[i].x, p->v[i].y, &px, &py);
            (i ? cairo_line_to : cairo_move_to)(cr, px, py);
        }
        cairo_close_path(cr);
        cairo_set_source_rgba(cr, c[0], c[1], c[2], 0.35);
        cairo_fill(cr);
    }
    for (int o = 0; o < w->nobstacles; o++) {
        const world_polygon *p = &w->obstacles[o].shape;
        for (int i = 0; i < p->n; i++) {
            to_px(f, p->v[i].x, p->v[i].y, &px, &py);
            (i ? cairo_line_to : cairo_move_to)(cr, px, py);
        }
        cairo_close_path(cr);
        cairo_set_source_rgb(cr, 0.78, 0.78, 0.80);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.35, 0.35, 0.38);
        cairo_set_line_width(cr, 1.0);
        cairo_stroke(cr);
    }
}

static void draw_axes(cairo_t *cr, const plot_frame *f, const world_db *w)
{
    double xmin = w->floor.min.x, xmax = w->floor.max.x;
    double ymin = w->floor.min.y, ymax = w->floor.max.y;
    double step = nice_step(fmax(xmax - xmin, ymax - ymin), 10);
    char label[32];
    double px, py, qx, qy;

    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.0);
    to_px(f, xmin, ymin, &px, &py);
    to_px(f, xmax, ymax, &qx, &qy);
    cairo_rectangle(cr, px, qy, qx - px, py - qy);
    cairo_stroke(cr);

    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 12);
    for (double x = ceil(xmin / step) * step; x <= xmax + 1e-9; x += step) {
        to_px(f, x, ymin, &px, &py);
        cairo_move_to(cr, px, py);
        cairo_line_to(cr, px, py + 5);
        cairo_stroke(cr);
        snprintf(label, sizeof label, "%g", fabs(x) < 1e-9 ? 0.0 : x);
        cairo_text_extents_t te;
        cairo_text_extents(cr, label, &te);
        cairo_move_to(cr, px - te.width / 2, py + 18);
        cairo_show_text(cr, label);
    }
    for (double y = ceil(ymin / step) * step; y <= ymax + 1e-9; y += step) {
        to_px(f, xmin, y, &px, &py);
        cairo_move_to(cr, px, py);
        cairo_line_to(cr, px - 5, py);
        cairo_stroke(cr);
        snprintf(label, sizeof label, "%g", fabs(y) < 1e-9 ? 0.0 : y);
        cairo_text_extents_t te;
        cairo_text_extents(cr, label, &te);
        cairo_move_to(cr, px - 9 - te.width, py + te.height / 2);
        cairo_show_text(cr, label);
    }
    cairo_move_to(cr, MARGIN_L + (PLOT_W - MARGIN_L - MARGIN_R) / 2.0 - 20, PLOT_H - 15);
    cairo_show_text(cr, "x [m]");
    cairo_save(cr);
    cairo_move_to(cr, 18, PLOT_H / 2.0 + 15);
    cairo_rotate(cr, -M_PI / 2);
    cairo_show_text(cr, "y [m]");
    cairo_restore(cr);

    /* Scale bar of one tick step, lower right inside the plot. */
    to_px(f, xmax, ymin, &px, &py);
    double len = step * f->scale;
    cairo_set_line_width(cr, 3.0);
    cairo_move_to(cr, px - 20 - len, py - 20);
    cairo_line_to(cr, px - 20, py - 20);
    cairo_stroke(cr);
    snprintf(label, sizeof label, "%g m", step);
    cairo_move_to(cr, px - 20 - len, py - 27);
    cairo_show_text(cr, label);
}

/* A fault's start: a disc of the robot's colour; its end: a ring. */
static void draw_mark(cairo_t *cr, double px, double py, const double *c, bool start)
{
    cairo_new_sub_path(cr);
    cairo_arc(cr, px, py, 5.0, 0, 2 * M_PI);
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_set_line_width(cr, 2.0);
    if (start) {
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 1.0);
    }
    cairo_stroke(cr);
}

static void draw_marks(cairo_t *cr, const plot_frame *f, int nmarks, const sim_plot_mark *m)
{
    cairo_set_dash(cr, NULL, 0, 0);
    for (int i = 0; i < nmarks; i++) {
        double px, py;
        to_px(f, m[i].x, m[i].y, &px, &py);
        draw_mark(cr, px, py, robot_rgb[m[i].robot % 6], m[i].start);
    }
}

static void draw_legend(cairo_t *cr, int nrobots, const char *const *names, bool marks)
{
    static const char *kinds[3] = {"true", "dead reckoning", "commanded"};
    double x = PLOT_W - MARGIN_R + 30, y = MARGIN_T + 14;
    cairo_set_font_size(cr, 12);
    /* Long names are cut at the column's edge. */
    cairo_save(cr);
    cairo_rectangle(cr, x - 6, 0, LEGEND_W, PLOT_H);
    cairo_clip(cr);
    for (int r = 0; r < nrobots; r++) {
        const double *c = robot_rgb[r % 6];
        for (int k = 0; k < 3; k++, y += 16) {
            cairo_set_source_rgb(cr, c[0], c[1], c[2]);
            plot_style(cr, k);
            cairo_move_to(cr, x, y - 4);
            cairo_line_to(cr, x + 40, y - 4);
            cairo_stroke(cr);
            cairo_set_dash(cr, NULL, 0, 0);
            cairo_set_source_rgb(cr, 0, 0, 0);
            cairo_move_to(cr, x + 50, y);
            char label[96];
            snprintf(label, sizeof label, "%s %s", names[r], kinds[k]);
            cairo_show_text(cr, label);
        }
    }
    static const double grey[3] = {0.5, 0.5, 0.5};
    for (int k = 0; marks && k < 2; k++, y += 16) {
        draw_mark(cr, x + 20, y - 4, grey, k == 0);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, x + 50, y);
        cairo_show_text(cr, k == 0 ? "fault start" : "fault end");
    }
    cairo_restore(cr);
}

/* Line style of series kind 0 (true), 1 (dead reckoning), 2 (commanded). */
static void plot_style(cairo_t *cr, int kind)
{
    static const double dash[] = {8.0, 5.0}, dot[] = {2.0, 4.0};
    cairo_set_line_width(cr, kind == 0 ? 2.2 : 1.6);
    if (kind == 1)
        cairo_set_dash(cr, dash, 2, 0);
    else if (kind == 2)
        cairo_set_dash(cr, dot, 2, 0);
    else
        cairo_set_dash(cr, NULL, 0, 0);
}

/* The PNG as cairo encodes it, in memory. */
typedef struct png_bytes {
    char *data;
    size_t len, cap;
} png_bytes;

static cairo_status_t append_png(void *closure, const unsigned char *data, unsigned int n)
{
    png_bytes *b = closure;
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 1 << 16;
        while (cap < b->len + n)
            cap *= 2;
        char *d = realloc(b->data, cap);
        if (!d)
            return CAIRO_STATUS_NO_MEMORY;
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->len, data, n);
    b->len += n;
    return CAIRO_STATUS_SUCCESS;
}

int sim_plot_paths(const char *png_path, const world_db *w, int nrobots,
                   const char *const *names, const sim_path_series *truth,
                   const sim_path_series *est, const sim_path_series *cmd, int nmarks,
                   const sim_plot_mark *marks, char *err, size_t errlen)
{
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, PLOT_W, PLOT_H);
    cairo_t *cr = cairo_create(s);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    double wx = w->floor.max.x - w->floor.min.x, wy = w->floor.max.y - w->floor.min.y;
    double aw = PLOT_W - MARGIN_L - MARGIN_R, ah = PLOT_H - MARGIN_T - MARGIN_B;
    plot_frame f = {.x0 = w->floor.min.x, .y0 = w->floor.min.y,
                    .scale = fmin(aw / wx, ah / wy)};
    f.px0 = MARGIN_L + (aw - wx * f.scale) / 2;
    f.py0 = MARGIN_T + ah - (ah - wy * f.scale) / 2;

    draw_world(cr, &f, w);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (int r = 0; r < nrobots; r++) {
        const double *c = robot_rgb[r % 6];
        const sim_path_series *series[3] = {&cmd[r], &est[r], &truth[r]};
        for (int k = 2; k >= 0; k--) {
            cairo_set_source_rgb(cr, c[0], c[1], c[2]);
            plot_style(cr, 2 - k);
            draw_series(cr, &f, series[k]);
        }
        cairo_set_dash(cr, NULL, 0, 0);
    }
    draw_marks(cr, &f, nmarks, marks);
    draw_axes(cr, &f, w);
    draw_legend(cr, nrobots, names, nmarks > 0);

    cairo_destroy(cr);
    /* Encoded in memory and put in place whole: a full disk leaves no part
       of a plot, and its error is the system's. */
    png_bytes out = {0};
    cairo_status_t st = cairo_surface_write_to_png_stream(s, append_png, &out);
    cairo_surface_destroy(s);
    int rc = 0;
    if (st != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "%s: cannot encode the plot: %s", png_path,
                 cairo_status_to_string(st));
        rc = -1;
    } else {
        rc = sim_out_replace(png_path, out.data, out.len, err, errlen);
    }
    free(out.data);
    return rc;
}
