/*
 * panels.c - the sensors view, as the seed's interface showed one window per
 * sensor: a laser's polar scan, a sonar's echo train against time with its
 * threshold, and the state of each detector. Drawn with cairo only.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "context_priv.h"

typedef struct box {
    double x, y, w, h;
} box;

static double to_db(double a)
{
    return a > 0.0 ? 20.0 * log10(a) : -INFINITY;
}

static void label(cairo_t *cr, double x, double y, double size, const char *s)
{
    cairo_set_font_size(cr, size);
    cairo_move_to(cr, x, y);
    cairo_show_text(cr, s);
}

/* Forward is up, left is left: the scan as seen from above the robot. */
static void laser_panel(cairo_t *cr, box b, const world_sensor_def *d, const sensors_reading *r,
                        double fs)
{
    double maxr = d->u.laser.max_range, half = 0.5 * d->u.laser.fov;
    /* A field of view up to 180 degrees needs only the upper half disc. */
    bool halfdisc = half <= 0.5 * M_PI + 1e-9;
    double m = 0.8 * fs, cx = b.x + 0.5 * b.w;
    double R = halfdisc ? fmin(0.5 * b.w, b.h - 1.5 * fs) - m : 0.5 * fmin(b.w, b.h) - m;
    double cy = halfdisc ? b.y + b.h - 1.5 * fs : b.y + 0.5 * b.h;
    R = fmax(R, 1.0);
    cairo_set_line_width(cr, 1.0);
    /* Cairo angles run clockwise from +x on screen; forward (up) is -pi/2. */
    double a0 = -0.5 * M_PI - half, a1 = -0.5 * M_PI + half;
    for (int k = 1; k <= 4; k++) {
        cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, k == 4 ? 0.45 : 0.18);
        cairo_new_sub_path(cr);
        cairo_arc(cr, cx, cy, R * k / 4.0, a0, a1);
        cairo_stroke(cr);
    }
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.35);
    for (int s = -1; s <= 1; s += 2) {
        cairo_move_to(cr, cx, cy);
        cairo_line_to(cr, cx - R * sin(s * half), cy - R * cos(s * half));
    }
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 1.0, 0.25, 0.2);
    double dot = fmax(1.0, fmin(2.5, R / 120.0));
    for (int k = 0; k < r->nbeams; k++) {
        if (!isfinite(r->ranges[k]))
            continue;
        double q = fmin(r->ranges[k], maxr) / maxr * R, a = r->angles[k];
        cairo_rectangle(cr, cx - q * sin(a) - dot, cy - q * cos(a) - dot, 2 * dot, 2 * dot);
    }
    cairo_fill(cr);
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.7);
    char s[64];
    snprintf(s, sizeof s, "rings every %.3g m", maxr / 4.0);
    label(cr, b.x + 0.3 * fs, b.y + b.h - 0.3 * fs, 0.75 * fs, s);
}

/* Amplitude (dB) against time of flight, with the threshold; labels where there is room. */
static void sonar_panel(cairo_t *cr, box b, const world_sensor_def *d, const sensors_reading *r,
                        int robot, double fs)
{
    const world_sonar_def *sd = &d->u.sonar;
    double c = sd->speed_of_sound > 0.0 ? sd->speed_of_sound
                                        : 331.3 * sqrt(1.0 + sd->temperature / 273.15);
    double tmax = 2.0 * sd->max_range / c, thr = to_db(r->threshold);
    if (!isfinite(thr))
        thr = -40.0;
    /* From 30 dB under the threshold to just above the loudest echo. */
    double loud = thr + 15.0;
    for (int k = 0; k < r->nechoes; k++)
        loud = fmax(loud, to_db(r->echoes[k].amplitude) + 5.0);
    double top = 10.0 * ceil(loud / 10.0), bottom = thr - 30.0;
    bool big = b.w >= 16.0 * fs && b.h >= 6.0 * fs;
    double lfs = big ? 0.7 * fs : fmax(7.0, fmin(0.7 * fs, b.h / 5.0));
    box p = big ? (box){b.x + 3.0 * fs, b.y + 0.3 * fs, b.w - 3.4 * fs, b.h - 1.6 * fs}
                : (box){b.x + 0.3 * fs, b.y + 0.2 * fs, b.w - 0.6 * fs, b.h - 0.5 * fs};
    cairo_set_line_width(cr, 1.0);
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.4);
    cairo_rectangle(cr, p.x, p.y, p.w, p.h);
    cairo_stroke(cr);
#define PX(t) (p.x + fmin((t), tmax) / tmax * p.w)
#define PY(db) (p.y + (top - (db)) / (top - bottom) * p.h)
    char s[64];
    if (big) {
        cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.7);
        snprintf(s, sizeof s, "%.0f dB", top);
        label(cr, b.x + 0.2 * fs, p.y + lfs, lfs, s);
        snprintf(s, sizeof s, "%.0f dB", bottom);
        label(cr, b.x + 0.2 * fs, p.y + p.h, lfs, s);
        snprintf(s, sizeof s, "time of flight 0 .. %.1f ms (%.1f m)", 1e3 * tmax, sd->max_range);
        label(cr, p.x, p.y + p.h + 1.2 * lfs, lfs, s);
    }
    /* The detection threshold, dashed. */
    double dash[2] = {4.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_set_source_rgb(cr, 1.0, 0.85, 0.2);
    cairo_move_to(cr, p.x, PY(thr));
    cairo_line_to(cr, p.x + p.w, PY(thr));
    cairo_stroke(cr);
    cairo_set_dash(cr, NULL, 0, 0.0);
    if (big) {
        snprintf(s, sizeof s, "threshold %.1f dB", thr);
        label(cr, p.x + 0.3 * fs, PY(thr) + 1.2 * lfs, lfs, s);
    }
    /* One stem per echo: blue heard, faint below threshold, magenta from another transducer. */
    cairo_set_line_width(cr, fmax(1.0, fmin(2.0, p.w / 80.0)));
    for (int k = 0; k < r->nechoes; k++) {
        const sensors_echo *e = &r->echoes[k];
        double db = fmax(to_db(e->amplitude), bottom);
        bool own = e->tx_robot == robot && e->transmitter == r->sensor;
        if (!own)
            cairo_set_source_rgb(cr, 0.9, 0.3, 0.9);
        else if (e->amplitude >= r->threshold)
            cairo_set_source_rgb(cr, 0.45, 0.78, 1.0);
        else
            cairo_set_source_rgba(cr, 0.45, 0.78, 1.0, 0.4);
        cairo_move_to(cr, PX(e->t), PY(bottom));
        cairo_line_to(cr, PX(e->t), PY(db));
        cairo_stroke(cr);
    }
    /* The detected echo: a yellow mark at its time, and its range. */
    cairo_set_source_rgb(cr, 1.0, 0.9, 0.25);
    if (isfinite(r->range)) {
        double x = PX(2.0 * r->range / c);
        cairo_move_to(cr, x - 3.0, p.y);
        cairo_line_to(cr, x + 3.0, p.y);
        cairo_line_to(cr, x, p.y + 5.0);
        cairo_close_path(cr);
        cairo_fill(cr);
        snprintf(s, sizeof s, big ? "range %.3f m, %d echoes" : "%.2f m", r->range, r->nechoes);
    } else {
        snprintf(s, sizeof s, big ? "no echo above the threshold, %d echoes" : "none", r->nechoes);
    }
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_text_extents_t ext;
    cairo_set_font_size(cr, lfs);
    cairo_text_extents(cr, s, &ext);
    label(cr, p.x + p.w - ext.x_advance - 0.2 * lfs, p.y + 1.3 * lfs, lfs, s);
#undef PX
#undef PY
}

/* A round lamp and a line of text. */
static void lamp(cairo_t *cr, box b, bool on, const double rgb[3], const char *text, double fs)
{
    double R = fmin(0.6 * fs, 0.3 * b.h), cx = b.x + 0.6 * fs + R, cy = b.y + 0.5 * b.h;
    cairo_new_path(cr);
    cairo_arc(cr, cx, cy, R, 0.0, 2.0 * M_PI);
    if (on)
        cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
    else
        cairo_set_source_rgb(cr, 0.22, 0.22, 0.24);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.5);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    label(cr, cx + R + 0.5 * fs, cy + 0.3 * fs, 0.8 * fs, text);
}

static const char *surface_name(const world_db *w, int obstacle, int robot)
{
    if (obstacle >= 0 && obstacle < w->nobstacles)
        return w->obstacles[obstacle].name;
    if (robot >= 0 && robot < w->nrobots)
        return w->robots[robot].name;
    return "nothing";
}

/* One line: the detector's state, short enough for a narrow cell. */
static void detector_panel(cairo_t *cr, box b, const world_db *w, const world_sensor_def *d,
                           const sensors_reading *r, double fs)
{
    static const double red[3] = {1.0, 0.2, 0.15}, yellow[3] = {1.0, 0.85, 0.0},
                        cyan[3] = {0.0, 0.9, 0.9}, green[3] = {0.2, 0.85, 0.35};
    char s[160];
    switch (d->kind) {
    case WORLD_SENSOR_COLLISION:
        if (r->contact)
            snprintf(s, sizeof s, "touching %s", surface_name(w, r->contact_obstacle, r->contact_robot));
        else
            snprintf(s, sizeof s, "clear");
        lamp(cr, b, r->contact, red, s, fs);
        break;
    case WORLD_SENSOR_GRIDLINE:
        if (r->on_line)
            snprintf(s, sizeof s, "line %d/%d at %+.3f m", r->line, r->line_family, r->offset);
        else
            snprintf(s, sizeof s, "no line (%d crossed)", r->crossings);
        lamp(cr, b, r->on_line, yellow, s, fs);
        break;
    case WORLD_SENSOR_TRANSPONDER:
        if (r->found)
            snprintf(s, sizeof s, "id %d at %.2f, %.2f m", r->id, r->rel_x, r->rel_y);
        else
            snprintf(s, sizeof s, "none");
        lamp(cr, b, r->found, cyan, s, fs);
        break;
    default: /* ideal range */
        if (isfinite(r->range))
            snprintf(s, sizeof s, "%.3f m", r->range);
        else
            snprintf(s, sizeof s, "no return");
        lamp(cr, b, isfinite(r->range), green, s, fs);
        break;
    }
}

/* Columns that give n panels in w x h the largest size, a little wider than tall. */
static int best_columns(int n, double w, double h)
{
    int best = 1;
    double score = 0.0;
    for (int c = 1; c <= n; c++) {
        int rows = (n + c - 1) / c;
        double s = fmin(w / c, 1.4 * h / rows);
        if (s > score + 1e-9) {
            score = s;
            best = c;
        }
    }
    return best;
}

typedef enum group { GROUP_LASER, GROUP_SONAR, GROUP_DETECTOR } group;

static group group_of(world_sensor_kind k)
{
    return k == WORLD_SENSOR_LASER ? GROUP_LASER : k == WORLD_SENSOR_SONAR ? GROUP_SONAR : GROUP_DETECTOR;
}

/* Lays n panels out in a grid over area, the k-th in *b. */
static box grid_cell(box area, int n, int k, double gap)
{
    int cols = best_columns(n, area.w, area.h), rows = (n + cols - 1) / cols;
    double pw = area.w / cols, ph = area.h / rows;
    return (box){area.x + (k % cols) * pw, area.y + (k / cols) * ph, pw - gap, ph - gap};
}

/*
 * Where each panel goes: lasers in a square column on the left, sonars in a
 * grid beside them, detectors (one line each) in a strip along the bottom.
 */
static void layout(const world_robot_type *t, const bool *shown, box area, double fs, double gap,
                   box *cells)
{
    int n[3] = {0, 0, 0};
    for (int i = 0; i < t->nsensors; i++)
        if (shown[i])
            n[group_of(t->sensors[i].kind)]++;
    double cw = 15.0 * fs, ch = 2.0 * fs;
    int dcols = n[GROUP_DETECTOR] ? (int)fmax(1.0, floor(area.w / cw)) : 1;
    if (dcols > n[GROUP_DETECTOR] && n[GROUP_DETECTOR] > 0)
        dcols = n[GROUP_DETECTOR];
    int drows = n[GROUP_DETECTOR] ? (n[GROUP_DETECTOR] + dcols - 1) / dcols : 0;
    double strip = fmin(drows * ch, n[GROUP_LASER] + n[GROUP_SONAR] ? 0.45 * area.h : area.h);
    box upper = {area.x, area.y, area.w, area.h - strip};
    box lasers = upper, sonars = upper;
    if (n[GROUP_LASER] && n[GROUP_SONAR]) {
        lasers.w = fmin(0.45 * upper.w, upper.h);
        sonars.x += lasers.w;
        sonars.w -= lasers.w;
    }
    int k[3] = {0, 0, 0};
    for (int i = 0; i < t->nsensors; i++) {
        if (!shown[i])
            continue;
        group g = group_of(t->sensors[i].kind);
        int j = k[g]++;
        if (g == GROUP_LASER) {
            cells[i] = n[GROUP_SONAR] ? (box){lasers.x, lasers.y + j * lasers.h / n[g], lasers.w - gap,
                                              lasers.h / n[g] - gap}
                                      : grid_cell(lasers, n[g], j, gap);
        } else if (g == GROUP_SONAR) {
            cells[i] = grid_cell(sonars, n[g], j, gap);
        } else {
            double dw = area.w / dcols, dh = strip / drows;
            cells[i] = (box){area.x + (j % dcols) * dw, area.y + upper.h + (j / dcols) * dh, dw - gap,
                             dh - gap};
        }
    }
}

int render_panels(render_context *rc, const render_view *v, const render_frame *f,
                  render_image *out, char *err, size_t errlen)
{
    cairo_font_face_t *face = render_font(err, errlen);
    if (!face)
        return -1;
    const world_db *w = rc->w;
    const world_robot_type *t = &w->types[w->robots[v->robot].type];
    double fs = rc->font_size, W = rc->def.width, H = rc->def.height;
    box *cells = calloc((size_t)(t->nsensors ? t->nsensors : 1), sizeof *cells);
    bool *shown = calloc((size_t)(t->nsensors ? t->nsensors : 1), sizeof *shown);
    if (!cells || !shown) {
        free(cells);
        free(shown);
        snprintf(err, errlen, "out of memory for the sensor panels");
        return -1;
    }
    cairo_surface_t *surf = render_cairo_surface(out);
    cairo_t *cr = cairo_create(surf);
    render_text_setup(cr, face, fs);
    cairo_set_source_rgb(cr, 0.09, 0.10, 0.12);
    cairo_paint(cr);
    /* Room at the top for the overlay's two lines. */
    double top = 2.0 * 1.3 * fs + fs + 8.0, gap = 4.0;
    /* The view's switch and patterns choose the panels. */
    int nshown = 0;
    for (int i = 0; i < t->nsensors; i++)
        nshown += shown[i] = render_view_shows_sensor(v, t->sensors[i].name);
    if (nshown == 0) {
        cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
        char s[128];
        snprintf(s, sizeof s, t->nsensors ? "no sensor of robot %s is shown"
                                          : "robot %s has no sensors",
                 w->robots[v->robot].name);
        label(cr, 2.0 * fs, top + 2.0 * fs, fs, s);
    }
    layout(t, shown, (box){gap, top, W - gap, H - top}, fs, gap, cells);
    for (int i = 0; i < t->nsensors; i++) {
        if (!shown[i])
            continue;
        const world_sensor_def *d = &t->sensors[i];
        box b = cells[i];
        bool detector = group_of(d->kind) == GROUP_DETECTOR;
        cairo_set_source_rgb(cr, 0.15, 0.16, 0.19);
        cairo_rectangle(cr, b.x, b.y, b.w, b.h);
        cairo_fill(cr);
        const sensors_reading *r = f->sensors ? sensors_get(f->sensors, v->robot, i) : NULL;
        cairo_save(cr);
        cairo_rectangle(cr, b.x, b.y, b.w, b.h);
        cairo_clip(cr);
        char s[160];
        if (detector || b.w < 16.0 * fs)
            snprintf(s, sizeof s, "%s", d->name);
        else
            snprintf(s, sizeof s, "%s (%s)", d->name, world_sensor_kind_name(d->kind));
        cairo_set_source_rgb(cr, 0.85, 0.9, 1.0);
        /* A detector's name sits on its line, left of the lamp; the others get a title. */
        label(cr, b.x + 0.4 * fs, detector ? b.y + 0.5 * b.h + 0.3 * fs : b.y + 1.1 * fs,
              0.8 * fs, s);
        double name_end = b.x;
        cairo_get_current_point(cr, &name_end, &(double){0.0});
        box in = detector ? (box){name_end, b.y, b.x + b.w - name_end, b.h}
                          : (box){b.x, b.y + 1.5 * fs, b.w, b.h - 1.5 * fs};
        if (!r || r->t < 0.0) {
            cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.6);
            label(cr, in.x + 0.5 * fs, in.y + 0.5 * in.h, 0.8 * fs, "no reading");
        } else if (d->kind == WORLD_SENSOR_LASER) {
            laser_panel(cr, in, d, r, fs);
        } else if (d->kind == WORLD_SENSOR_SONAR) {
            sonar_panel(cr, in, d, r, v->robot, fs);
        } else {
            detector_panel(cr, in, w, d, r, fs);
        }
        cairo_restore(cr);
    }
    free(cells);
    free(shown);
    cairo_status_t st = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_flush(surf);
    cairo_surface_destroy(surf);
    if (st != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "drawing the sensors view: %s", cairo_status_to_string(st));
        return -1;
    }
    return 0;
}
