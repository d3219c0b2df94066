/*
 * chart.c - the axes of the charts of `marie sweep` and `marie study`.
 */
#include <math.h>
#include <stdio.h>

#include "chart_priv.h"

double chart_px(const chart *ch, double x)
{
    return ch->L + (x - ch->x0) / (ch->x1 - ch->x0) * ch->pw;
}

double chart_py(const chart *ch, double y)
{
    return ch->T + ch->ph - (y - ch->y0) / (ch->y1 - ch->y0) * ch->ph;
}

double chart_step(double span)
{
    double raw = span / 5, mag = pow(10, floor(log10(raw))), r = raw / mag;
    return (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag;
}

void chart_axes(const chart *ch, double left)
{
    cairo_t *c = ch->c;
    char lab[64];
    cairo_set_line_width(c, 1);
    double st = chart_step(ch->x1 - ch->x0);
    for (double v = ceil(ch->x0 / st) * st; v <= ch->x1; v += st) {
        cairo_set_source_rgb(c, 0.9, 0.9, 0.9);
        cairo_move_to(c, chart_px(ch, v), ch->T);
        cairo_line_to(c, chart_px(ch, v), ch->T + ch->ph);
        cairo_stroke(c);
        cairo_set_source_rgb(c, 0, 0, 0);
        snprintf(lab, sizeof lab, "%.4g", fabs(v) < st * 1e-9 ? 0 : v);
        cairo_move_to(c, chart_px(ch, v) - 12, ch->T + ch->ph + 16);
        cairo_show_text(c, lab);
    }
    st = chart_step(ch->y1 - ch->y0);
    for (double v = ceil(ch->y0 / st) * st; v <= ch->y1; v += st) {
        cairo_set_source_rgb(c, 0.9, 0.9, 0.9);
        cairo_move_to(c, ch->L, chart_py(ch, v));
        cairo_line_to(c, ch->L + ch->pw, chart_py(ch, v));
        cairo_stroke(c);
        cairo_set_source_rgb(c, 0, 0, 0);
        snprintf(lab, sizeof lab, "%.4g", fabs(v) < st * 1e-9 ? 0 : v);
        cairo_move_to(c, left, chart_py(ch, v) + 4);
        cairo_show_text(c, lab);
    }
    cairo_set_source_rgb(c, 0, 0, 0);
    cairo_rectangle(c, ch->L, ch->T, ch->pw, ch->ph);
    cairo_stroke(c);
}
