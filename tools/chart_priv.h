/*
 * chart_priv.h - the axes of the charts `marie sweep` and `marie study`
 * draw with cairo (chart.c): a plot area, round tick steps, grid lines,
 * tick labels and the frame.
 */
#ifndef MARIE_TOOLS_CHART_PRIV_H
#define MARIE_TOOLS_CHART_PRIV_H

#include <cairo.h>

/* A plot area of pw x ph px whose top left is L, T, showing x0..x1, y0..y1. */
typedef struct chart {
    cairo_t *c;
    double L, T, pw, ph;
    double x0, x1, y0, y1;
} chart;

/* Where a value lands, px. */
double chart_px(const chart *ch, double x);
double chart_py(const chart *ch, double y);

/* A round step (1, 2 or 5 times a power of ten) for about five ticks over span. */
double chart_step(double span);

/* Grid lines, tick labels (y labels from left px) and the frame, in black on grey. */
void chart_axes(const chart *ch, double left);

#endif
