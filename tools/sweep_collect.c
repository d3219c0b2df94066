/*
 * sweep_collect.c - what a sweep gathers from its runs' outputs, in index
 * order whatever engine ran them: the metrics (docs/sweep.md), results.csv,
 * a plot of each metric against each axis, and the contact sheet of the
 * runs' frames.
 */
#include <cairo.h>
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "chart_priv.h"
#include "sweep_priv.h"

/* --- metrics --------------------------------------------------------------------- */

/* Summary values of a robot; then those computed from log.csv. */
static const char *const robot_summary[] = {"true_pose.x",
                                            "true_pose.y",
                                            "true_pose.theta",
                                            "estimated_pose.x",
                                            "estimated_pose.y",
                                            "estimated_pose.theta",
                                            "dead_reckoning_error.position",
                                            "dead_reckoning_error.heading",
                                            NULL};
static const char *const robot_log[] = {"distance", "worst_dead_reckoning_error.position",
                                        "worst_dead_reckoning_error.heading", NULL};
static const char *const run_summary[] = {"sim_time",
                                          "wall_time",
                                          "real_time_factor",
                                          "frames",
                                          "peak_rss_mb",
                                          "events.total",
                                          "events.bumper",
                                          "events.following_error",
                                          "events.segment_complete",
                                          "events.limit",
                                          "events.invalid_command",
                                          "events.script",
                                          NULL};

static bool in_list(const char *const *l, const char *s)
{
    for (; *l; l++)
        if (!strcmp(*l, s))
            return true;
    return false;
}

bool sweep_metric_known(const char *metric, const char *const *robots, int nrobots, char *why,
                        size_t len)
{
    if (in_list(run_summary, metric))
        return true;
    const char *dot = strchr(metric, '.');
    for (int r = 0; dot && r < nrobots; r++) {
        size_t n = strlen(robots[r]);
        if (n == (size_t)(dot - metric) && !strncmp(metric, robots[r], n)) {
            if (in_list(robot_summary, dot + 1) || in_list(robot_log, dot + 1))
                return true;
            snprintf(why, len,
                     "unknown metric '%s' of robot '%s' (expected one of its "
                     "true_pose.x|y|theta, estimated_pose.x|y|theta, "
                     "dead_reckoning_error.position|heading, distance, "
                     "worst_dead_reckoning_error.position|heading)",
                     dot + 1, robots[r]);
            return false;
        }
    }
    snprintf(why, len,
             "unknown metric '%s' (expected ROBOT.QUANTITY for a robot of the world, "
             "or sim_time, wall_time, real_time_factor, frames, peak_rss_mb, events.KIND; "
             "docs/sweep.md)",
             metric);
    return false;
}

/* A number at a dotted path under j, or NAN. */
static double json_path(json_t *j, const char *path)
{
    char key[SWEEP_TEXT];
    while (j && *path) {
        size_t n = strcspn(path, ".");
        snprintf(key, sizeof key, "%.*s", (int)n, path);
        j = json_object_get(j, key);
        path += n + (path[n] == '.');
    }
    return j && json_is_number(j) ? json_number_value(j) : NAN;
}

/* Distance driven and the worst dead-reckoning errors of robot, from log.csv. */
static int log_metric(const char *rundir, const char *robot, const char *what, double *v)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/log.csv", rundir);
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    char line[4096];
    double dist = 0, worst_p = 0, worst_h = 0, px = NAN, py = NAN;
    bool any = false;
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return -1;
    }
    size_t rlen = strlen(robot);
    while (fgets(line, sizeof line, f)) {
        /* t,robot,x,y,theta,est_x,est_y,est_theta,... */
        char *c = strchr(line, ',');
        if (!c || strncmp(c + 1, robot, rlen) || c[1 + rlen] != ',')
            continue;
        char *p = c + 2 + rlen, *end;
        double x[6];
        int k = 0;
        for (; k < 6; k++) {
            x[k] = strtod(p, &end);
            if (end == p || (*end != ',' && *end != '\n'))
                break;
            p = end + 1;
        }
        if (k < 6)
            continue;
        if (any)
            dist += hypot(x[0] - px, x[1] - py);
        px = x[0];
        py = x[1];
        any = true;
        worst_p = fmax(worst_p, hypot(x[3] - x[0], x[4] - x[1]));
        worst_h = fmax(worst_h, fabs(remainder(x[5] - x[2], 2 * M_PI)));
    }
    fclose(f);
    if (!any)
        return -1;
    *v = !strcmp(what, "distance") ? dist : strstr(what, "position") ? worst_p : worst_h;
    return 0;
}

int sweep_metric(const char *rundir, const char *metric, double *v)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/summary.json", rundir);
    json_t *j = json_load_file(path, 0, NULL);
    if (!j)
        return -1;
    double x = NAN;
    if (in_list(run_summary, metric)) {
        x = json_path(j, metric);
    } else {
        const char *dot = strchr(metric, '.');
        size_t i;
        json_t *r;
        json_array_foreach(json_object_get(j, "robots"), i, r)
        {
            const char *name = json_string_value(json_object_get(r, "name"));
            if (!dot || !name || strlen(name) != (size_t)(dot - metric) ||
                strncmp(name, metric, (size_t)(dot - metric)))
                continue;
            if (in_list(robot_log, dot + 1)) {
                if (log_metric(rundir, name, dot + 1, &x))
                    x = NAN;
            } else {
                x = json_path(r, dot + 1);
            }
        }
    }
    json_decref(j);
    if (!isfinite(x))
        return -1;
    *v = x;
    return 0;
}

/* --- results.csv --------------------------------------------------------------------- */

/* A CSV field, quoted when it holds a comma, a quote or a line end. */
static void csv_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
    }
    fputc('"', f);
}

/* The error summary.json gives, or "". */
static void run_error(const char *rundir, char *out, size_t len)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/summary.json", rundir);
    json_t *j = json_load_file(path, 0, NULL);
    const char *e = json_string_value(json_object_get(j, "error"));
    snprintf(out, len, "%s", e ? e : "");
    json_decref(j);
}

/* A run that left no summary but a log (refused before it started, say):
   failed, with the log's last line as its error. */
static bool log_failure(const char *dir, int i, char *out, size_t len)
{
    char path[4300], line[2048];
    snprintf(path, sizeof path, "%s/logs/%04d.txt", dir, i);
    FILE *f = fopen(path, "r");
    bool any = false;
    while (f && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (line[0]) {
            snprintf(out, len, "%s", line);
            any = true;
        }
    }
    if (f)
        fclose(f);
    return any;
}

static int write_results(const sweep_plan *p, const char *dir, double *vals, bool *ok,
                         int *complete, char *err, size_t errlen)
{
    char path[4300], tmp[4300];
    snprintf(path, sizeof path, "%s/results.csv", dir);
    snprintf(tmp, sizeof tmp, "%s/.results.csv.tmp", dir);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
        return -1;
    }
    fputs("index", f);
    for (int a = 0; a < p->naxes; a++) {
        fputc(',', f);
        csv_field(f, p->axis[a]);
    }
    for (int m = 0; m < p->nmetrics; m++) {
        fputc(',', f);
        csv_field(f, p->metric[m]);
    }
    fputs(",status,error\n", f);
    *complete = 0;
    for (int i = 0; i < p->nruns; i++) {
        char rundir[4200], error[2048] = "";
        sweep_run_dir(dir, i, rundir, sizeof rundir);
        sweep_status st = sweep_run_status(dir, i);
        *complete += st == SWEEP_COMPLETED;
        if (st == SWEEP_FAILED || st == SWEEP_INTERRUPTED)
            run_error(rundir, error, sizeof error);
        else if (st == SWEEP_MISSING && log_failure(dir, i, error, sizeof error))
            st = SWEEP_FAILED;
        fprintf(f, "%d", i);
        for (int a = 0; a < p->naxes; a++) {
            fputc(',', f);
            csv_field(f, p->value[(size_t)i * (size_t)p->naxes + (size_t)a]);
        }
        for (int m = 0; m < p->nmetrics; m++) {
            size_t k = (size_t)i * (size_t)p->nmetrics + (size_t)m;
            ok[k] = st == SWEEP_COMPLETED && !sweep_metric(rundir, p->metric[m], &vals[k]);
            if (ok[k])
                fprintf(f, ",%.9g", vals[k]);
            else
                fputc(',', f);
        }
        fprintf(f, ",%s,", sweep_status_name(st));
        csv_field(f, error);
        fputc('\n', f);
    }
    if (fclose(f) || rename(tmp, path)) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

/* --- plots --------------------------------------------------------------------------- */

static void widen(double *lo, double *hi)
{
    if (!(*hi > *lo)) {
        double d = fabs(*lo) > 0 ? fabs(*lo) * 0.01 : 1;
        *lo -= d;
        *hi += d;
    }
    double pad = 0.05 * (*hi - *lo);
    *lo -= pad;
    *hi += pad;
}

int sweep_plot(const char *png, const char *xlabel, const char *ylabel, int n, const double *x,
               const double *y, const bool *ok, char *err, size_t errlen)
{
    const int W = 640, H = 480, L = 90, R = 20, T = 40, B = 60;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int i = 0; i < n; i++)
        if (ok[i]) {
            x0 = fmin(x0, x[i]);
            x1 = fmax(x1, x[i]);
            y0 = fmin(y0, y[i]);
            y1 = fmax(y1, y[i]);
        }
    if (!isfinite(x0))
        x0 = x1 = y0 = y1 = 0;
    widen(&x0, &x1);
    widen(&y0, &y1);
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    cairo_t *c = cairo_create(s);
    cairo_set_source_rgb(c, 1, 1, 1);
    cairo_paint(c);
    cairo_select_font_face(c, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(c, 12);
    double pw = W - L - R, ph = H - T - B;
    chart ch = {.c = c, .L = L, .T = T, .pw = pw, .ph = ph, .x0 = x0, .x1 = x1, .y0 = y0, .y1 = y1};
#define PX(v) chart_px(&ch, (v))
#define PY(v) chart_py(&ch, (v))
    chart_axes(&ch, 8);
    cairo_set_source_rgb(c, 0.1, 0.3, 0.8);
    for (int i = 0; i < n; i++)
        if (ok[i]) {
            cairo_arc(c, PX(x[i]), PY(y[i]), 4, 0, 2 * M_PI);
            cairo_fill(c);
        }
#undef PX
#undef PY
    cairo_set_source_rgb(c, 0, 0, 0);
    cairo_move_to(c, L + pw / 2 - 60, H - 18);
    cairo_show_text(c, xlabel);
    cairo_set_font_size(c, 14);
    char title[2 * SWEEP_TEXT + 16];
    snprintf(title, sizeof title, "%s against %s", ylabel, xlabel);
    cairo_move_to(c, L, 24);
    cairo_show_text(c, title);
    cairo_destroy(c);
    cairo_status_t cs = cairo_surface_write_to_png(s, png);
    cairo_surface_destroy(s);
    if (cs != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "%s: %s", png, cairo_status_to_string(cs));
        return -1;
    }
    return 0;
}

/* Characters of a name fit for a file name. */
static void file_part(char *out, size_t len, const char *s)
{
    size_t n = 0;
    for (; *s && n + 1 < len; s++)
        out[n++] = (strchr("/ \\:", *s) ? '_' : *s);
    out[n] = '\0';
}

static int write_plots(const sweep_plan *p, const char *dir, const double *vals, const bool *ok,
                       char *err, size_t errlen)
{
    if (!p->nmetrics || !p->naxes || !p->nruns)
        return 0;
    char pdir[4200];
    snprintf(pdir, sizeof pdir, "%s/plots", dir);
    if (mkdir(pdir, 0777) && errno != EEXIST) {
        snprintf(err, errlen, "%s: cannot create the folder: %s", pdir, strerror(errno));
        return -1;
    }
    double *x = malloc(sizeof *x * (size_t)p->nruns), *y = malloc(sizeof *y * (size_t)p->nruns);
    bool *use = malloc(sizeof *use * (size_t)p->nruns);
    int rc = !x || !y || !use ? -1 : 0;
    if (rc)
        snprintf(err, errlen, "out of memory");
    for (int a = 0; a < p->naxes && !rc; a++) {
        for (int m = 0; m < p->nmetrics && !rc; m++) {
            for (int i = 0; i < p->nruns; i++) {
                char *end;
                const char *t = p->value[(size_t)i * (size_t)p->naxes + (size_t)a];
                x[i] = strtod(t, &end);
                size_t k = (size_t)i * (size_t)p->nmetrics + (size_t)m;
                use[i] = end != t && !*end && isfinite(x[i]) && ok[k];
                y[i] = vals[k];
            }
            char fm[SWEEP_TEXT], fa[SWEEP_TEXT], png[4800];
            file_part(fm, sizeof fm, p->metric[m]);
            file_part(fa, sizeof fa, p->axis[a]);
            snprintf(png, sizeof png, "%s/%s__%s.png", pdir, fm, fa);
            rc = sweep_plot(png, p->axis[a], p->metric[m], p->nruns, x, y, use, err, errlen);
        }
    }
    free(x);
    free(y);
    free(use);
    return rc;
}

/* --- the contact sheet ------------------------------------------------------------------ */

/* The frame rate run i was made with (its resolved scenario; default 10 Hz). */
static double frame_rate(const char *rundir)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/summary.json", rundir);
    json_t *j = json_load_file(path, 0, NULL);
    double r = json_path(json_object_get(json_object_get(j, "provenance"), "resolved_scenario"),
                         "frames.rate");
    json_decref(j);
    return isfinite(r) && r > 0 ? r : 10;
}

/* Frames at the plan's times of every run, a row per run, labelled. */
static int write_sheet(const sweep_plan *p, const char *dir, int ntimes, const double *times,
                       char *err, size_t errlen)
{
    if (!ntimes || !p->nruns)
        return 0;
    const int tw = 192, th = 144, lw = 220, top = 24;
    int W = lw + ntimes * (tw + 4), H = top + p->nruns * (th + 4);
    if ((double)W * H > 64e6) {
        snprintf(err, errlen, "%s/contact_sheet.png: %d x %d pixels is too large", dir, W, H);
        return -1;
    }
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    cairo_t *c = cairo_create(s);
    cairo_set_source_rgb(c, 1, 1, 1);
    cairo_paint(c);
    cairo_select_font_face(c, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(c, 11);
    char lab[2 * SWEEP_TEXT];
    for (int k = 0; k < ntimes; k++) {
        cairo_set_source_rgb(c, 0, 0, 0);
        snprintf(lab, sizeof lab, "t = %g s", times[k]);
        cairo_move_to(c, lw + k * (tw + 4) + 4, 16);
        cairo_show_text(c, lab);
    }
    int drawn = 0;
    for (int i = 0; i < p->nruns; i++) {
        char rundir[4200];
        sweep_run_dir(dir, i, rundir, sizeof rundir);
        double y = top + i * (th + 4), rate = frame_rate(rundir);
        cairo_set_source_rgb(c, 0, 0, 0);
        snprintf(lab, sizeof lab, "run %04d (%s)", i, sweep_status_name(sweep_run_status(dir, i)));
        cairo_move_to(c, 4, y + 14);
        cairo_show_text(c, lab);
        for (int a = 0; a < p->naxes && a < 8; a++) {
            /* The path's last part names the field well enough. */
            const char *dot = strrchr(p->axis[a], '.');
            snprintf(lab, sizeof lab, "%.24s=%.12s", dot ? dot + 1 : p->axis[a],
                     p->value[(size_t)i * (size_t)p->naxes + (size_t)a]);
            cairo_move_to(c, 4, y + 30 + 14 * a);
            cairo_show_text(c, lab);
        }
        for (int k = 0; k < ntimes; k++) {
            char png[4400];
            snprintf(png, sizeof png, "%s/frames/%06ld.png", rundir, lround(times[k] * rate));
            cairo_surface_t *f = cairo_image_surface_create_from_png(png);
            double x = lw + k * (tw + 4);
            if (cairo_surface_status(f) == CAIRO_STATUS_SUCCESS) {
                int fw = cairo_image_surface_get_width(f), fh = cairo_image_surface_get_height(f);
                double sc = fmin((double)tw / fw, (double)th / fh);
                cairo_save(c);
                cairo_translate(c, x, y);
                cairo_scale(c, sc, sc);
                cairo_set_source_surface(c, f, 0, 0);
                cairo_paint(c);
                cairo_restore(c);
                drawn++;
            } else {
                cairo_set_source_rgb(c, 0.85, 0.85, 0.85);
                cairo_rectangle(c, x, y, tw, th);
                cairo_fill(c);
                cairo_set_source_rgb(c, 0.3, 0.3, 0.3);
                cairo_move_to(c, x + 8, y + th / 2);
                cairo_show_text(c, "no frame");
            }
            cairo_surface_destroy(f);
        }
    }
    cairo_destroy(c);
    int rc = 0;
    char out[4300];
    snprintf(out, sizeof out, "%s/contact_sheet.png", dir);
    if (drawn) {
        cairo_status_t cs = cairo_surface_write_to_png(s, out);
        if (cs != CAIRO_STATUS_SUCCESS) {
            snprintf(err, errlen, "%s: %s", out, cairo_status_to_string(cs));
            rc = -1;
        }
    }
    cairo_surface_destroy(s);
    return rc;
}

/*
 * The times of the contact sheet: the plan's, or with none given and runs
 * that wrote frames, the first, middle and last frame of the first such run.
 */
static int sheet_times(const sweep_plan *p, const char *dir, double *times)
{
    if (p->ntimes) {
        memcpy(times, p->times, sizeof *times * (size_t)p->ntimes);
        return p->ntimes;
    }
    for (int i = 0; i < p->nruns; i++) {
        char rundir[4200], path[4300];
        sweep_run_dir(dir, i, rundir, sizeof rundir);
        snprintf(path, sizeof path, "%s/summary.json", rundir);
        json_t *j = json_load_file(path, 0, NULL);
        double frames = json_path(j, "frames");
        json_decref(j);
        if (!(frames >= 1))
            continue;
        double rate = frame_rate(rundir);
        times[0] = 0;
        times[1] = floor((frames - 1) / 2) / rate;
        times[2] = (frames - 1) / rate;
        return frames >= 3 ? 3 : (int)frames;
    }
    return 0;
}

int sweep_collect(const sweep_plan *p, const char *dir, int *complete, char *err, size_t errlen)
{
    double times[SWEEP_MAX_TIMES];
    size_t cells = (size_t)p->nruns * (size_t)(p->nmetrics ? p->nmetrics : 1);
    double *vals = calloc(cells ? cells : 1, sizeof *vals);
    bool *ok = calloc(cells ? cells : 1, sizeof *ok);
    int rc = -1;
    if (!vals || !ok)
        snprintf(err, errlen, "out of memory");
    else
        rc = write_results(p, dir, vals, ok, complete, err, errlen) ||
                     write_plots(p, dir, vals, ok, err, errlen) ||
                     write_sheet(p, dir, sheet_times(p, dir, times), times, err, errlen)
                 ? -1
                 : 0;
    free(vals);
    free(ok);
    return rc;
}
