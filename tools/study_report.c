/*
 * study_report.c - what `marie study` reports from its runs' log.csv: per
 * case and seed, the robot's true path against its dead reckoning (what the
 * cart believes it did) and against the nominal run's (what the control
 * model predicts: a plant that is what the model believes), as position and
 * heading errors against distance driven; tables, plots and report.md.
 */
#include <cairo.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "chart_priv.h"
#include "study_priv.h"

/* One robot's rows of a run's log.csv. */
typedef struct track {
    int n, cap;
    double *t, *x, *y, *th, *ex, *ey, *eth, *d; /* d: distance driven so far, m */
} track;

static void track_free(track *k)
{
    double **f[] = {&k->t, &k->x, &k->y, &k->th, &k->ex, &k->ey, &k->eth, &k->d};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        free(*f[i]);
        *f[i] = NULL;
    }
    k->n = k->cap = 0;
}

static int track_push(track *k, const double *v)
{
    if (k->n == k->cap) {
        int cap = k->cap ? 2 * k->cap : 1024;
        double **f[] = {&k->t, &k->x, &k->y, &k->th, &k->ex, &k->ey, &k->eth, &k->d};
        for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
            double *g = realloc(*f[i], sizeof *g * (size_t)cap);
            if (!g)
                return -1;
            *f[i] = g;
        }
        k->cap = cap;
    }
    int j = k->n++;
    k->t[j] = v[0];
    k->x[j] = v[1];
    k->y[j] = v[2];
    k->th[j] = v[3];
    k->ex[j] = v[4];
    k->ey[j] = v[5];
    k->eth[j] = v[6];
    k->d[j] = j ? k->d[j - 1] + hypot(v[1] - k->x[j - 1], v[2] - k->y[j - 1]) : 0;
    return 0;
}

/* t, x, y, theta, est_x, est_y, est_theta of robot from rundir/log.csv. */
static int read_track(const char *rundir, const char *robot, track *k)
{
    char path[4300], line[4096];
    snprintf(path, sizeof path, "%s/log.csv", rundir);
    FILE *f = fopen(path, "r");
    memset(k, 0, sizeof *k);
    if (!f)
        return -1;
    size_t rlen = strlen(robot);
    int rc = fgets(line, sizeof line, f) ? 0 : -1;
    while (!rc && fgets(line, sizeof line, f)) {
        char *c = strchr(line, ',');
        if (!c || strncmp(c + 1, robot, rlen) || c[1 + rlen] != ',')
            continue;
        double v[7];
        v[0] = strtod(line, NULL);
        char *p = c + 2 + rlen, *end;
        int i = 1;
        for (; i < 7; i++, p = end + 1) {
            v[i] = strtod(p, &end);
            if (end == p || (*end != ',' && *end != '\n'))
                break;
        }
        if (i == 7)
            rc = track_push(k, v);
    }
    fclose(f);
    if (rc || !k->n) {
        track_free(k);
        return -1;
    }
    return 0;
}

/* The four errors of a run at row j, against its nominal run nom. */
typedef struct errors {
    double dr_p, dr_h, m_p, m_h;
} errors;

static errors errors_at(const track *k, const track *nom, int j)
{
    int q = j < nom->n ? j : nom->n - 1;
    return (errors){
        .dr_p = hypot(k->ex[j] - k->x[j], k->ey[j] - k->y[j]),
        .dr_h = fabs(remainder(k->eth[j] - k->th[j], 2 * M_PI)),
        .m_p = hypot(k->x[j] - nom->x[q], k->y[j] - nom->y[q]),
        .m_h = fabs(remainder(k->th[j] - nom->th[q], 2 * M_PI)),
    };
}

/* --- plots ------------------------------------------------------------------------- */

static const double palette[][3] = {{0, 0, 0},       {0.85, 0.2, 0.1}, {0.1, 0.4, 0.85},
                                    {0.1, 0.6, 0.2}, {0.6, 0.2, 0.7},  {0.9, 0.55, 0},
                                    {0.3, 0.7, 0.8}, {0.5, 0.4, 0.2}};

typedef struct series {
    int n;
    const double *x, *y;
    const char *label;
    int color;
    bool dashed;
} series;

/* Lines over axes; equal scales on both when equal (a map of paths). */
static int plot_lines(const char *png, const char *title, const char *xl, const char *yl, int ns,
                      const series *s, bool equal, char *err, size_t errlen)
{
    const int W = 940, H = 560, L = 80, R = 340, T = 40, B = 50;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < s[i].n; j++) {
            x0 = fmin(x0, s[i].x[j]);
            x1 = fmax(x1, s[i].x[j]);
            y0 = fmin(y0, s[i].y[j]);
            y1 = fmax(y1, s[i].y[j]);
        }
    if (!isfinite(x0))
        x0 = x1 = y0 = y1 = 0;
    if (!(x1 > x0))
        x1 = x0 + 1;
    if (!(y1 > y0))
        y1 = y0 + (equal ? 1 : fmax(1e-6, fabs(y0)));
    double pw = W - L - R, ph = H - T - B;
    if (equal) {
        double sx = (x1 - x0) / pw, sy = (y1 - y0) / ph, sc = fmax(sx, sy) * 1.1;
        double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
        x0 = cx - sc * pw / 2, x1 = cx + sc * pw / 2, y0 = cy - sc * ph / 2, y1 = cy + sc * ph / 2;
    } else {
        y1 += 0.05 * (y1 - y0);
    }
    cairo_surface_t *su = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    cairo_t *c = cairo_create(su);
    cairo_set_source_rgb(c, 1, 1, 1);
    cairo_paint(c);
    cairo_select_font_face(c, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(c, 12);
    chart ch = {.c = c, .L = L, .T = T, .pw = pw, .ph = ph, .x0 = x0, .x1 = x1, .y0 = y0, .y1 = y1};
#define PX(v) chart_px(&ch, (v))
#define PY(v) chart_py(&ch, (v))
    chart_axes(&ch, 6);
    cairo_set_line_width(c, 1.5);
    for (int i = 0; i < ns; i++) {
        const double *col = palette[s[i].color % 8];
        cairo_set_source_rgb(c, col[0], col[1], col[2]);
        double dash[] = {6, 4};
        cairo_set_dash(c, dash, s[i].dashed ? 2 : 0, 0);
        for (int j = 0; j < s[i].n; j++)
            (j ? cairo_line_to : cairo_move_to)(c, PX(s[i].x[j]), PY(s[i].y[j]));
        cairo_stroke(c);
        cairo_move_to(c, W - R + 10, T + 10 + 18 * i);
        cairo_line_to(c, W - R + 34, T + 10 + 18 * i);
        cairo_stroke(c);
        cairo_set_dash(c, dash, 0, 0);
        cairo_move_to(c, W - R + 40, T + 14 + 18 * i);
        cairo_show_text(c, s[i].label);
    }
#undef PX
#undef PY
    cairo_set_source_rgb(c, 0, 0, 0);
    cairo_move_to(c, L + pw / 2 - 40, H - 14);
    cairo_show_text(c, xl);
    cairo_move_to(c, L, T - 8);
    cairo_show_text(c, yl);
    cairo_set_font_size(c, 14);
    cairo_move_to(c, L + 120, 20);
    cairo_show_text(c, title);
    cairo_destroy(c);
    cairo_status_t cs = cairo_surface_write_to_png(su, png);
    cairo_surface_destroy(su);
    if (cs != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "%s: %s", png, cairo_status_to_string(cs));
        return -1;
    }
    return 0;
}

/* --- the report ------------------------------------------------------------------------ */

typedef struct summary {
    bool ok;
    double dist, dr_p_end, dr_p_max, dr_h_end, dr_h_max, m_p_end, m_p_max, m_h_end, m_h_max;
} summary;

static summary summarize(const track *k, const track *nom)
{
    summary s = {.ok = true, .dist = k->d[k->n - 1]};
    for (int j = 0; j < k->n; j++) {
        errors e = errors_at(k, nom, j);
        s.dr_p_max = fmax(s.dr_p_max, e.dr_p);
        s.dr_h_max = fmax(s.dr_h_max, e.dr_h);
        s.m_p_max = fmax(s.m_p_max, e.m_p);
        s.m_h_max = fmax(s.m_h_max, e.m_h);
        s.dr_p_end = e.dr_p;
        s.dr_h_end = e.dr_h;
        s.m_p_end = e.m_p;
        s.m_h_end = e.m_h;
    }
    return s;
}

/* The four error curves of case c, seed 0, against distance driven. */
static int error_plots(const study *s, const char *dir, const track *tr, char *err, size_t errlen)
{
    static const char *const what[4][2] = {
        {"dr_position", "dead reckoning position error (m)"},
        {"dr_heading", "dead reckoning heading error (rad)"},
        {"model_position", "departure from the control model's path (m)"},
        {"model_heading", "departure from the control model's heading (rad)"}};
    int rc = 0;
    for (int w = 0; w < 4 && !rc; w++) {
        series ser[STUDY_MAX_CASES];
        double *ys[STUDY_MAX_CASES] = {0};
        int ns = 0;
        for (int c = 0; c < s->ncases; c++) {
            const track *k = &tr[c * s->nseeds], *nom = &tr[0];
            if (!k->n || !nom->n || !(ys[c] = malloc(sizeof *ys[c] * (size_t)k->n)))
                continue;
            for (int j = 0; j < k->n; j++) {
                errors e = errors_at(k, nom, j);
                ys[c][j] = w == 0 ? e.dr_p : w == 1 ? e.dr_h : w == 2 ? e.m_p : e.m_h;
            }
            ser[ns++] = (series){.n = k->n, .x = k->d, .y = ys[c], .label = s->name[c], .color = c};
        }
        char png[4400];
        snprintf(png, sizeof png, "%s/plots/%s_vs_distance.png", dir, what[w][0]);
        rc = plot_lines(png, what[w][1], "distance driven (m)", what[w][1], ns, ser, false, err,
                        errlen);
        for (int c = 0; c < s->ncases; c++)
            free(ys[c]);
    }
    return rc;
}

/* True paths (solid) and dead-reckoned paths (dashed) of every case, seed 0. */
static int path_plot(const study *s, const char *dir, const track *tr, char *err, size_t errlen)
{
    series ser[2 * STUDY_MAX_CASES];
    char labels[2 * STUDY_MAX_CASES][128];
    int ns = 0;
    for (int c = 0; c < s->ncases; c++) {
        const track *k = &tr[c * s->nseeds];
        if (!k->n)
            continue;
        snprintf(labels[ns], sizeof labels[ns], "%s", s->name[c]);
        ser[ns] = (series){.n = k->n, .x = k->x, .y = k->y, .label = labels[ns], .color = c};
        ns++;
        if (c == 0)
            continue; /* the nominal plant's dead reckoning is its path */
        snprintf(labels[ns], sizeof labels[ns], "%.90s (believed)", s->name[c]);
        ser[ns] = (series){
            .n = k->n, .x = k->ex, .y = k->ey, .label = labels[ns], .color = c, .dashed = true};
        ns++;
    }
    char png[4400];
    snprintf(png, sizeof png, "%s/plots/paths.png", dir);
    return plot_lines(png, "true paths (solid) and dead reckoning (dashed)", "x (m)", "y (m)", ns,
                      ser, true, err, errlen);
}

static void seed_text(const study *s, int k, char *out, size_t len)
{
    if (s->seed[k] >= 0)
        snprintf(out, len, "%ld", s->seed[k]);
    else
        snprintf(out, len, "scenario");
}

static int write_tables(const study *s, const char *dir, const track *tr, summary *sum, char *err,
                        size_t errlen)
{
    char path[4400], path2[4400];
    snprintf(path, sizeof path, "%s/study.csv", dir);
    snprintf(path2, sizeof path2, "%s/error_vs_distance.csv", dir);
    FILE *f = fopen(path, "w"), *g = fopen(path2, "w");
    if (!f || !g) {
        snprintf(err, errlen, "%s: cannot write: %s", !f ? path : path2, strerror(errno));
        if (f)
            fclose(f);
        if (g)
            fclose(g);
        return -1;
    }
    fputs("case,seed,distance,dr_position_end,dr_position_worst,dr_heading_end,"
          "dr_heading_worst,model_position_end,model_position_worst,model_heading_end,"
          "model_heading_worst,status\n",
          f);
    fputs("case,seed,t,distance,dr_position,dr_heading,model_position,model_heading\n", g);
    for (int c = 0; c < s->ncases; c++)
        for (int k = 0; k < s->nseeds; k++) {
            int i = c * s->nseeds + k;
            const track *t = &tr[i], *nom = &tr[k];
            char seed[32];
            seed_text(s, k, seed, sizeof seed);
            sweep_status st = sweep_run_status(dir, i);
            sum[i].ok = st == SWEEP_COMPLETED && t->n && nom->n;
            if (!sum[i].ok) {
                fprintf(f, "%s,%s,,,,,,,,,,%s\n", s->name[c], seed, sweep_status_name(st));
                continue;
            }
            sum[i] = summarize(t, nom);
            const summary *m = &sum[i];
            fprintf(f, "%s,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%s\n", s->name[c], seed,
                    m->dist, m->dr_p_end, m->dr_p_max, m->dr_h_end, m->dr_h_max, m->m_p_end,
                    m->m_p_max, m->m_h_end, m->m_h_max, sweep_status_name(st));
            for (int j = 0; j < t->n; j++) {
                errors e = errors_at(t, nom, j);
                fprintf(g, "%s,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", s->name[c], seed, t->t[j],
                        t->d[j], e.dr_p, e.dr_h, e.m_p, e.m_h);
            }
        }
    int bad = fclose(f) | fclose(g);
    if (bad) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

static int write_markdown(const study *s, const char *dir, const summary *sum, char *err,
                          size_t errlen)
{
    char path[4400];
    snprintf(path, sizeof path, "%s/report.md", dir);
    FILE *f = fopen(path, "w");
    if (!f) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    fprintf(f, "# Control model against plant: %s\n\n", s->robot);
    fprintf(f,
            "Scenario `%s`, robot `%s`, %d seed%s. The control model's prediction is the "
            "nominal run (a plant that is what the virtual cart believes); dead reckoning "
            "is what the cart itself estimates. Lengths in m, angles in rad.\n\n",
            s->plan.scenario, s->robot, s->nseeds, s->nseeds == 1 ? "" : "s");
    fprintf(f, "| case | changed | seed | distance | dead reckoning: position end / worst | "
               "heading end / worst | per metre | model: position end / worst | heading end "
               "/ worst |\n|---|---|---|---|---|---|---|---|---|\n");
    for (int c = 0; c < s->ncases; c++)
        for (int k = 0; k < s->nseeds; k++) {
            int i = c * s->nseeds + k;
            char seed[32], changed[1024] = "";
            size_t used = 0;
            for (int a = 0; a < s->plan.naxes && used < sizeof changed; a++)
                if (s->value[c][a][0])
                    used += (size_t)snprintf(changed + used, sizeof changed - used, "%s`%s=%s`",
                                             used ? ", " : "", s->plan.axis[a], s->value[c][a]);
            seed_text(s, k, seed, sizeof seed);
            const summary *m = &sum[i];
            if (!m->ok) {
                fprintf(f, "| %s | %s | %s | run %s | | | | | |\n", s->name[c],
                        changed[0] ? changed : "nothing", seed,
                        sweep_status_name(sweep_run_status(dir, i)));
                continue;
            }
            fprintf(f,
                    "| %s | %s | %s | %.3f | %.4f / %.4f | %.5f / %.5f | %.2f %% | %.4f / "
                    "%.4f | %.5f / %.5f |\n",
                    s->name[c], changed[0] ? changed : "nothing", seed, m->dist, m->dr_p_end,
                    m->dr_p_max, m->dr_h_end, m->dr_h_max,
                    m->dist > 0 ? 100 * m->dr_p_end / m->dist : 0, m->m_p_end, m->m_p_max,
                    m->m_h_end, m->m_h_max);
        }
    fprintf(f,
            "\nTables: `study.csv` (these figures), `error_vs_distance.csv` (every log "
            "row). Runs: `runs/NNNN/` (each a `marie run` folder), `results.csv`.\n\n"
            "![paths](plots/paths.png)\n\n"
            "![dead reckoning position error](plots/dr_position_vs_distance.png)\n\n"
            "![dead reckoning heading error](plots/dr_heading_vs_distance.png)\n\n"
            "![departure from the control model](plots/model_position_vs_distance.png)\n\n"
            "![heading departure from the control model](plots/model_heading_vs_distance.png)\n");
    if (fclose(f)) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

int study_report(const study *s, const char *dir, char *err, size_t errlen)
{
    int n = s->plan.nruns;
    track *tr = calloc((size_t)n, sizeof *tr);
    summary *sum = calloc((size_t)n, sizeof *sum);
    if (!tr || !sum) {
        free(tr);
        free(sum);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (int i = 0; i < n; i++) {
        char rundir[4200];
        sweep_run_dir(dir, i, rundir, sizeof rundir);
        if (sweep_run_status(dir, i) == SWEEP_COMPLETED)
            read_track(rundir, s->robot, &tr[i]);
    }
    char plots[4300];
    snprintf(plots, sizeof plots, "%s/plots", dir);
    int rc = mkdir(plots, 0777) && errno != EEXIST ? -1 : 0;
    if (rc)
        snprintf(err, errlen, "%s: cannot create the folder: %s", plots, strerror(errno));
    rc = rc || write_tables(s, dir, tr, sum, err, errlen) || error_plots(s, dir, tr, err, errlen) ||
                 path_plot(s, dir, tr, err, errlen) || write_markdown(s, dir, sum, err, errlen)
             ? -1
             : 0;
    for (int i = 0; i < n; i++)
        track_free(&tr[i]);
    free(tr);
    free(sum);
    return rc;
}
