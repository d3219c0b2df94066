/*
 * sweep_plan.c - a sweep file read into its runs: a grid of axes, a list
 * of runs, or a seeded random design (independent draws or a Latin
 * hypercube, uniform or normal per axis); every run checked before any
 * starts (docs/sweep.md).
 */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"
#include "sweep_priv.h"
#include "yaml_doc.h"

/* Values of one grid axis at most. */
#define AXIS_MAX_VALUES 100000

int sweep_plan_add(sweep_plan *p, const char *const *values, char *err, size_t errlen)
{
    if (p->nruns >= SWEEP_MAX_RUNS) {
        snprintf(err, errlen, "%s: more than %d runs", p->source, SWEEP_MAX_RUNS);
        return -1;
    }
    size_t per = (size_t)(p->naxes ? p->naxes : 1);
    void *v = realloc(p->value, sizeof *p->value * per * (size_t)(p->nruns + 1));
    if (!v) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    p->value = v;
    for (int a = 0; a < p->naxes; a++)
        snprintf(p->value[(size_t)p->nruns * per + (size_t)a], SWEEP_TEXT, "%s", values[a]);
    p->nruns++;
    return 0;
}

void sweep_plan_free(sweep_plan *p)
{
    free(p->value);
    p->value = NULL;
    p->nruns = 0;
}

int sweep_run_sets(const sweep_plan *p, int i, char (*set)[2 * SWEEP_TEXT])
{
    int n = 0;
    for (int k = 0; k < p->nextra; k++)
        snprintf(set[n++], 2 * SWEEP_TEXT, "%s", p->extra[k]);
    /* An empty value leaves the field as the scenario has it. */
    for (int a = 0; a < p->naxes; a++)
        if (p->value[(size_t)i * (size_t)p->naxes + (size_t)a][0])
            snprintf(set[n++], 2 * SWEEP_TEXT, "%s=%s", p->axis[a],
                     p->value[(size_t)i * (size_t)p->naxes + (size_t)a]);
    return n;
}

/* --- reading ------------------------------------------------------------------ */

/* A scalar's text as an axis value: no tab or line end (the plan is a TSV). */
static int value_text(yaml_doc *d, const yaml_node *n, const char *what, char *out)
{
    if (n->kind != YAML_SCALAR)
        return yaml_error(d, n, "%s: a value of an axis is a number or a word, not a %s", what,
                          n->kind == YAML_SEQ ? "list" : "mapping");
    if (strlen(n->text) >= SWEEP_TEXT || strpbrk(n->text, "\t\r\n"))
        return yaml_error(d, n,
                          "%s: a value is at most %d characters, without tabs or line "
                          "ends",
                          what, SWEEP_TEXT - 1);
    snprintf(out, SWEEP_TEXT, "%s", n->text);
    return 0;
}

static int add_axis(yaml_doc *d, sweep_plan *p, const yaml_node *key)
{
    if (p->naxes >= SWEEP_MAX_AXES)
        return yaml_error(d, key, "more than %d axes", SWEEP_MAX_AXES);
    if (strlen(key->text) >= SWEEP_TEXT || strpbrk(key->text, "\t\r\n ="))
        return yaml_error(d, key, "'%s' is no dotted path of the scenario's fields", key->text);
    for (int a = 0; a < p->naxes; a++)
        if (!strcmp(p->axis[a], key->text))
            return yaml_error(d, key, "axis '%s' is given twice", key->text);
    snprintf(p->axis[p->naxes], SWEEP_TEXT, "%s", key->text);
    p->axis_at[p->naxes][0] = key->line;
    p->axis_at[p->naxes][1] = key->col;
    p->naxes++;
    return 0;
}

/* The values of one grid axis: a list, {range: [a, b]} (whole numbers,
   or with step), or {linspace: [a, b, n]}. */
static int axis_values(yaml_doc *d, const yaml_node *n, const char *what, char (**vals)[SWEEP_TEXT],
                       int *count)
{
    *vals = NULL;
    *count = 0;
    if (n->kind == YAML_SEQ) {
        if (!n->n)
            return yaml_error(d, n, "axis '%s' has no values", what);
        if (!(*vals = calloc((size_t)n->n, sizeof **vals)))
            return yaml_error(d, n, "out of memory");
        for (int i = 0; i < n->n; i++, (*count)++)
            if (value_text(d, n->item[i], what, (*vals)[i]))
                return -1;
        return 0;
    }
    static const char *const keys[] = {"range", "step", "linspace", NULL};
    if (yaml_expect_map(d, n, what) || yaml_check_keys(d, n, "an axis", keys))
        return -1;
    const yaml_node *r = yaml_get(n, "range"), *l = yaml_get(n, "linspace"),
                    *s = yaml_get(n, "step");
    if (!!r == !!l)
        return yaml_error(d, n,
                          "axis '%s' takes a list, {range: [FIRST, LAST]} or "
                          "{linspace: [FIRST, LAST, COUNT]}",
                          what);
    double ab[3], step = 1;
    long cnt;
    bool whole = true;
    if (r) {
        if (yaml_numbers(d, r, "range", 2, ab))
            return -1;
        if (s && yaml_number(d, s, "step", &step))
            return -1;
        if (!(step > 0))
            return yaml_error(d, s, "'step' must be more than 0");
        whole = !s && ab[0] == floor(ab[0]) && ab[1] == floor(ab[1]);
        if (ab[1] < ab[0])
            return yaml_error(d, r, "'range' goes from FIRST up to LAST: %g > %g", ab[0], ab[1]);
        double c = floor((ab[1] - ab[0]) / step * (1 + 1e-12)) + 1;
        if (c > AXIS_MAX_VALUES)
            return yaml_error(d, r, "'range' gives more than %d values", AXIS_MAX_VALUES);
        cnt = (long)c;
    } else {
        if (s)
            return yaml_error(d, s, "'step' goes with 'range', not 'linspace'");
        if (yaml_numbers(d, l, "linspace", 3, ab))
            return -1;
        if (ab[2] < 1 || ab[2] > AXIS_MAX_VALUES || ab[2] != floor(ab[2]))
            return yaml_error(d, l, "'linspace' COUNT must be a whole number 1..%d",
                              AXIS_MAX_VALUES);
        cnt = (long)ab[2];
        step = cnt > 1 ? (ab[1] - ab[0]) / (double)(cnt - 1) : 0;
        whole = false;
    }
    if (!(*vals = calloc((size_t)cnt, sizeof **vals)))
        return yaml_error(d, n, "out of memory");
    for (long i = 0; i < cnt; i++) {
        double v = l && i == cnt - 1 && cnt > 1 ? ab[1] : ab[0] + (double)i * step;
        if (whole)
            snprintf((*vals)[i], SWEEP_TEXT, "%.0f", v);
        else
            snprintf((*vals)[i], SWEEP_TEXT, "%.10g", v);
    }
    *count = (int)cnt;
    return 0;
}

/* axes: the grid, every combination, the first axis slowest. */
static int parse_grid(yaml_doc *d, const yaml_node *m, sweep_plan *p, char *err, size_t errlen)
{
    if (yaml_expect_map(d, m, "axes"))
        return -1;
    if (!m->n)
        return yaml_error(d, m, "'axes' names no axis");
    char(*vals[SWEEP_MAX_AXES])[SWEEP_TEXT] = {0};
    int count[SWEEP_MAX_AXES] = {0}, rc = 0;
    double total = 1;
    for (int a = 0; a < m->n && !rc; a++) {
        rc = add_axis(d, p, m->key[a]) ||
             axis_values(d, m->item[a], m->key[a]->text, &vals[a], &count[a]);
        total *= count[a];
    }
    if (!rc && total > SWEEP_MAX_RUNS)
        rc = yaml_error(d, m, "the grid has %.0f runs, more than %d", total, SWEEP_MAX_RUNS);
    int idx[SWEEP_MAX_AXES] = {0};
    for (long r = 0; !rc && r < (long)total; r++) {
        const char *row[SWEEP_MAX_AXES];
        for (int a = 0; a < p->naxes; a++)
            row[a] = vals[a][idx[a]];
        rc = sweep_plan_add(p, row, err, errlen);
        for (int a = p->naxes - 1; a >= 0 && ++idx[a] == count[a]; a--)
            idx[a] = 0;
    }
    for (int a = 0; a < SWEEP_MAX_AXES; a++)
        free(vals[a]);
    return rc ? -1 : 0;
}

/* runs: a list of runs, each a mapping of the same axes. */
static int parse_list(yaml_doc *d, const yaml_node *s, sweep_plan *p, char *err, size_t errlen)
{
    if (yaml_expect_seq(d, s, "runs"))
        return -1;
    if (!s->n)
        return yaml_error(d, s, "'runs' lists no run");
    for (int r = 0; r < s->n; r++) {
        const yaml_node *m = s->item[r];
        if (yaml_expect_map(d, m, "a run"))
            return -1;
        if (r == 0)
            for (int k = 0; k < m->n; k++)
                if (add_axis(d, p, m->key[k]))
                    return -1;
        char row[SWEEP_MAX_AXES][SWEEP_TEXT];
        const char *rowp[SWEEP_MAX_AXES];
        if (m->n != p->naxes)
            return yaml_error(d, m,
                              "run %d sets %d axes, the first run %d: every run sets "
                              "the same axes",
                              r, m->n, p->naxes);
        for (int a = 0; a < p->naxes; a++) {
            const yaml_node *v = yaml_get(m, p->axis[a]);
            if (!v)
                return yaml_error(d, m, "run %d does not set '%s' (the first run does)", r,
                                  p->axis[a]);
            if (value_text(d, v, p->axis[a], row[a]))
                return -1;
            rowp[a] = row[a];
        }
        if (sweep_plan_add(p, rowp, err, errlen))
            return -1;
    }
    return 0;
}

/* --- random designs ------------------------------------------------------------ */

/* splitmix64: the design's own stream, the same on every machine. */
static uint64_t next_u64(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* In (0, 1): never 0, so that the normal's quantile is finite. */
static double next_unit(uint64_t *s)
{
    return ((double)(next_u64(s) >> 11) + 0.5) * 0x1p-53;
}

/* The standard normal's quantile of u in (0, 1), by bisection on erfc. */
static double normal_quantile(double u)
{
    double lo = -40, hi = 40;
    for (int i = 0; i < 200 && hi - lo > 1e-15; i++) {
        double mid = 0.5 * (lo + hi);
        if (0.5 * erfc(-mid / sqrt(2.0)) < u)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

typedef struct distribution {
    bool normal;
    double a, b; /* uniform: [a, b]; normal: mean a, standard deviation b */
} distribution;

static int parse_distribution(yaml_doc *d, const yaml_node *n, const char *what, distribution *out)
{
    static const char *const keys[] = {"uniform", "normal", NULL};
    if (yaml_expect_map(d, n, what) || yaml_check_keys(d, n, "a distribution", keys))
        return -1;
    const yaml_node *u = yaml_get(n, "uniform"), *g = yaml_get(n, "normal");
    if (!!u == !!g)
        return yaml_error(d, n,
                          "axis '%s' takes {uniform: [LOW, HIGH]} or {normal: [MEAN, "
                          "SD]}",
                          what);
    double ab[2];
    if (yaml_numbers(d, u ? u : g, u ? "uniform" : "normal", 2, ab))
        return -1;
    if (u && !(ab[1] > ab[0]))
        return yaml_error(d, u, "'uniform' needs LOW < HIGH, not %g, %g", ab[0], ab[1]);
    if (g && !(ab[1] > 0))
        return yaml_error(d, g, "'normal' needs SD > 0, not %g", ab[1]);
    *out = (distribution){.normal = g != NULL, .a = ab[0], .b = ab[1]};
    return 0;
}

static double draw(const distribution *dist, double u)
{
    return dist->normal ? dist->a + dist->b * normal_quantile(u)
                        : dist->a + (dist->b - dist->a) * u;
}

/* random: {n, seed, design: independent | latin, axes: {PATH: DISTRIBUTION}}. */
static int parse_random(yaml_doc *d, const yaml_node *m, sweep_plan *p, char *err, size_t errlen)
{
    static const char *const keys[] = {"n", "seed", "design", "axes", NULL};
    if (yaml_expect_map(d, m, "random") || yaml_check_keys(d, m, "random", keys))
        return -1;
    const yaml_node *n, *ax = yaml_get(m, "axes");
    long count = 0, seed = 1;
    char design[32] = "independent";
    if (!(n = yaml_get(m, "n")))
        return yaml_error(d, m, "random needs 'n' (the number of runs)");
    if (yaml_int(d, n, "n", 1, SWEEP_MAX_RUNS, &count))
        return -1;
    if ((n = yaml_get(m, "seed")) && yaml_int(d, n, "seed", 0, LONG_MAX, &seed))
        return -1;
    if ((n = yaml_get(m, "design")) && yaml_string(d, n, "design", design, sizeof design))
        return -1;
    bool latin = !strcmp(design, "latin");
    if (!latin && strcmp(design, "independent"))
        return yaml_error(d, n, "unknown design '%s' (expected independent or latin)", design);
    if (!ax)
        return yaml_error(d, m, "random needs 'axes' ({PATH: {uniform: [LOW, HIGH]}})");
    if (yaml_expect_map(d, ax, "axes"))
        return -1;
    if (!ax->n)
        return yaml_error(d, ax, "'axes' names no axis");
    distribution dist[SWEEP_MAX_AXES];
    for (int a = 0; a < ax->n; a++)
        if (add_axis(d, p, ax->key[a]) ||
            parse_distribution(d, ax->item[a], ax->key[a]->text, &dist[a]))
            return -1;
    /* Latin hypercube: each axis's n strata in an order of its own. */
    long *perm = latin ? malloc(sizeof *perm * (size_t)count * (size_t)p->naxes) : NULL;
    if (latin && !perm)
        return yaml_error(d, m, "out of memory");
    uint64_t state = (uint64_t)seed;
    for (int a = 0; latin && a < p->naxes; a++) {
        long *q = perm + (size_t)a * (size_t)count;
        for (long i = 0; i < count; i++)
            q[i] = i;
        for (long i = count - 1; i > 0; i--) {
            long j = (long)(next_u64(&state) % (uint64_t)(i + 1));
            long t = q[i];
            q[i] = q[j];
            q[j] = t;
        }
    }
    int rc = 0;
    for (long r = 0; r < count && !rc; r++) {
        char row[SWEEP_MAX_AXES][SWEEP_TEXT];
        const char *rowp[SWEEP_MAX_AXES];
        for (int a = 0; a < p->naxes; a++) {
            double u = next_unit(&state);
            if (latin)
                u = ((double)perm[(size_t)a * (size_t)count + (size_t)r] + u) / (double)count;
            snprintf(row[a], SWEEP_TEXT, "%.9g", draw(&dist[a], u));
            rowp[a] = row[a];
        }
        rc = sweep_plan_add(p, rowp, err, errlen);
    }
    free(perm);
    return rc;
}

/* set: overrides of every run, {PATH: VALUE}. */
static int parse_set(yaml_doc *d, const yaml_node *m, sweep_plan *p)
{
    if (yaml_expect_map(d, m, "set"))
        return -1;
    for (int k = 0; k < m->n; k++) {
        char v[SWEEP_TEXT];
        if (p->nextra >= SWEEP_MAX_AXES)
            return yaml_error(d, m->key[k], "more than %d entries in 'set'", SWEEP_MAX_AXES);
        if (value_text(d, m->item[k], m->key[k]->text, v))
            return -1;
        if (snprintf(p->extra[p->nextra++], SWEEP_TEXT, "%s=%s", m->key[k]->text, v) >= SWEEP_TEXT)
            return yaml_error(d, m->key[k], "'%s' is too long", m->key[k]->text);
    }
    return 0;
}

static int parse_metrics(yaml_doc *d, const yaml_node *s, sweep_plan *p)
{
    if (yaml_expect_seq(d, s, "metrics"))
        return -1;
    for (int i = 0; i < s->n; i++) {
        if (p->nmetrics >= SWEEP_MAX_METRICS)
            return yaml_error(d, s->item[i], "more than %d metrics", SWEEP_MAX_METRICS);
        char *m = p->metric[p->nmetrics];
        if (yaml_string(d, s->item[i], "metrics", m, SWEEP_TEXT))
            return -1;
        if (strpbrk(m, "\t\r\n ,\""))
            return yaml_error(d, s->item[i], "'%s' is no metric name", m);
        p->metric_at[p->nmetrics][0] = s->item[i]->line;
        p->metric_at[p->nmetrics][1] = s->item[i]->col;
        p->nmetrics++;
    }
    return 0;
}

static int parse_sheet(yaml_doc *d, const yaml_node *m, sweep_plan *p)
{
    static const char *const keys[] = {"times", NULL};
    if (yaml_expect_map(d, m, "contact_sheet") || yaml_check_keys(d, m, "contact_sheet", keys))
        return -1;
    const yaml_node *t = yaml_get(m, "times");
    if (!t)
        return yaml_error(d, m, "contact_sheet needs 'times' (s: the frames shown)");
    if (yaml_expect_seq(d, t, "times"))
        return -1;
    if (t->n < 1 || t->n > SWEEP_MAX_TIMES)
        return yaml_error(d, t, "'times' lists 1..%d times", SWEEP_MAX_TIMES);
    for (int i = 0; i < t->n; i++) {
        if (yaml_number(d, t->item[i], "times", &p->times[i]))
            return -1;
        if (p->times[i] < 0 || p->times[i] > 1e7)
            return yaml_error(d, t->item[i], "a time is %g s, outside 0..1e7", p->times[i]);
    }
    p->ntimes = t->n;
    return 0;
}

static int parse_sweep(yaml_doc *d, const char *path, sweep_plan *p, char *err, size_t errlen)
{
    static const char *const keys[] = {"scenario", "axes",    "runs",          "random",
                                       "set",      "metrics", "contact_sheet", NULL};
    const yaml_node *root = d->root, *n;
    if (!root)
        return yaml_error(d, NULL, "the sweep file is empty");
    if (yaml_expect_map(d, root, "the sweep") || yaml_check_keys(d, root, "the sweep", keys))
        return -1;
    char rel[4096];
    if (!(n = yaml_get(root, "scenario")))
        return yaml_error(d, root, "missing 'scenario' (the path of the base scenario)");
    if (yaml_string(d, n, "scenario", rel, sizeof rel))
        return -1;
    char joined[8300], tmp[4096];
    snprintf(tmp, sizeof tmp, "%s", path);
    char *slash = strrchr(tmp, '/');
    if (rel[0] == '/' || !slash)
        snprintf(joined, sizeof joined, "%s", rel);
    else
        snprintf(joined, sizeof joined, "%.*s/%s", (int)(slash - tmp), tmp, rel);
    if (!realpath(joined, p->scenario))
        return yaml_error(d, n, "cannot find the scenario %s", joined);
    int designs = !!yaml_get(root, "axes") + !!yaml_get(root, "runs") + !!yaml_get(root, "random");
    if (designs != 1)
        return yaml_error(d, root,
                          "a sweep takes one design: 'axes' (a grid), 'runs' (a list) "
                          "or 'random'");
    if ((n = yaml_get(root, "set")) && parse_set(d, n, p))
        return -1;
    if ((n = yaml_get(root, "metrics")) && parse_metrics(d, n, p))
        return -1;
    if ((n = yaml_get(root, "contact_sheet")) && parse_sheet(d, n, p))
        return -1;
    if ((n = yaml_get(root, "axes")))
        return parse_grid(d, n, p, err, errlen);
    if ((n = yaml_get(root, "runs")))
        return parse_list(d, n, p, err, errlen);
    return parse_random(d, yaml_get(root, "random"), p, err, errlen);
}

int sweep_plan_load(const char *path, sweep_plan *p, char *err, size_t errlen)
{
    memset(p, 0, sizeof *p);
    snprintf(p->source, sizeof p->source, "%s", path);
    yaml_doc d;
    if (yaml_load_file(&d, path, err, errlen))
        return -1;
    int rc = parse_sweep(&d, path, p, err, errlen);
    yaml_doc_free(&d);
    if (rc)
        sweep_plan_free(p);
    return rc;
}

/* --- checks before any run --------------------------------------------------------- */

/* The world of the runs checked last, kept while the next runs name the same file. */
typedef struct world_cache {
    char path[WORLD_PATH_MAX];
    world_db w;
    bool loaded;
} world_cache;

static int cached_world(world_cache *wc, const sim_scenario *sc, char *why, size_t len)
{
    if (wc->loaded && !strcmp(wc->path, sc->world))
        return 0;
    if (wc->loaded)
        world_free(&wc->w);
    memset(&wc->w, 0, sizeof wc->w);
    wc->loaded = false;
    if (sim_scenario_load_world(sc, &wc->w, why, len))
        return -1;
    snprintf(wc->path, sizeof wc->path, "%s", sc->world);
    wc->loaded = true;
    return 0;
}

/* Run i loaded and bound as `marie run --dry-run` would; robots' names kept. */
static int check_run(const sweep_plan *p, int i, world_cache *wc, char ***robots, int *nrobots,
                     char *err, size_t errlen)
{
    char set[2 * SWEEP_MAX_AXES][2 * SWEEP_TEXT];
    const char *sets[2 * SWEEP_MAX_AXES];
    int n = sweep_run_sets(p, i, set);
    for (int k = 0; k < n; k++)
        sets[k] = set[k];
    sim_scenario sc;
    char why[2048];
    if (sim_scenario_load_with(p->scenario, sets, n, &sc, NULL, why, sizeof why)) {
        /* At the axis whose value the scenario refuses. */
        for (int a = 0; a < p->naxes; a++) {
            size_t len = strlen(p->axis[a]);
            if (!strncmp(why, "--set ", 6) && !strncmp(why + 6, p->axis[a], len) &&
                why[6 + len] == '=') {
                snprintf(err, errlen, "%s:%d:%d: run %04d: %s", p->source, p->axis_at[a][0],
                         p->axis_at[a][1], i, why);
                return -1;
            }
        }
        snprintf(err, errlen, "%s: run %04d: %s", p->source, i, why);
        return -1;
    }
    int rc =
        cached_world(wc, &sc, why, sizeof why) || sim_scenario_bind(&sc, &wc->w, why, sizeof why);
    if (rc)
        snprintf(err, errlen, "%s: run %04d: %s", p->source, i, why);
    const world_db *w = &wc->w;
    if (!rc && robots && !*robots && (*robots = calloc((size_t)w->nrobots + 1, sizeof **robots))) {
        for (int r = 0; r < w->nrobots; r++)
            (*robots)[r] = strdup(w->robots[r].name);
        *nrobots = w->nrobots;
    }
    sim_scenario_free(&sc);
    return rc ? -1 : 0;
}

int sweep_plan_check(const sweep_plan *p, char *err, size_t errlen)
{
    char **robots = NULL;
    int nrobots = 0, rc = 0;
    world_cache wc = {.loaded = false};
    for (int i = 0; i < p->nruns && !rc; i++)
        rc = check_run(p, i, &wc, &robots, &nrobots, err, errlen);
    if (wc.loaded)
        world_free(&wc.w);
    for (int m = 0; m < p->nmetrics && !rc; m++) {
        char why[512];
        if (!sweep_metric_known(p->metric[m], (const char *const *)robots, nrobots, why,
                                sizeof why)) {
            snprintf(err, errlen, "%s:%d:%d: %s", p->source, p->metric_at[m][0], p->metric_at[m][1],
                     why);
            rc = -1;
        }
    }
    for (int r = 0; robots && r < nrobots; r++)
        free(robots[r]);
    free(robots);
    return rc;
}
