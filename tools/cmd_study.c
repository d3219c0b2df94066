/*
 * cmd_study.c - `marie study STUDY --out DIR [--jobs N] [--quiet]`: the
 * control model against the plant (docs/study.md). A scenario and a list of
 * discrepancies between what the virtual cart believes and what the plant
 * is, each run alone (and combined, if asked) over seeds beside the nominal
 * plant, as a sweep; then how far the plant departs from the control
 * model's prediction (the nominal run: a plant that is what the model
 * believes) and from its own dead reckoning, against distance driven.
 */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmd_priv.h"
#include "study_priv.h"
#include "yaml_doc.h"

static void help(FILE *f)
{
    fprintf(f, "usage: marie study STUDY --out DIR [--jobs N] [--quiet]\n\n"
               "Runs a scenario with each discrepancy between the control model and the\n"
               "plant (STUDY, YAML: docs/study.md) alone, and all of them combined when\n"
               "asked, over seeds, beside the nominal plant, and reports how the plant\n"
               "departs from the control model's prediction and from its dead reckoning:\n"
               "position and heading error against distance driven, at the end and at\n"
               "the worst. DIR gets report.md, study.csv, error_vs_distance.csv, plots/\n"
               "(error against distance, path overlays) and the sweep it ran (runs/,\n"
               "results.csv); run it again to resume.\n\n"
               "  --out DIR   the study's folder\n"
               "  --jobs N    runs at once (default: the processors)\n"
               "  --quiet     no progress bar and no closing line\n\n"
               "Exit status: 0 done, 1 some runs failed, 2 bad input (before any run),\n"
               "3 a failure of the study itself, 4 interrupted.\n");
}

/* A discrepancy's key: a plant parameter of the robot alone, or a dotted path. */
static int case_path(yaml_doc *d, const yaml_node *key, const char *robot, char *out)
{
    int n = strchr(key->text, '.')
                ? snprintf(out, SWEEP_TEXT, "%s", key->text)
                : snprintf(out, SWEEP_TEXT, "robots.%s.plant.%s", robot, key->text);
    return n >= SWEEP_TEXT ? yaml_error(d, key, "'%s' is too long", key->text) : 0;
}

/* The axis of path, added if new. */
static int axis_of(yaml_doc *d, const yaml_node *at, sweep_plan *p, const char *path)
{
    for (int a = 0; a < p->naxes; a++)
        if (!strcmp(p->axis[a], path))
            return a;
    if (p->naxes >= SWEEP_MAX_AXES - 1)
        return yaml_error(d, at, "more than %d fields changed in all", SWEEP_MAX_AXES - 1);
    snprintf(p->axis[p->naxes], SWEEP_TEXT, "%s", path);
    p->axis_at[p->naxes][0] = at->line;
    p->axis_at[p->naxes][1] = at->col;
    return p->naxes++;
}

static int parse_case(yaml_doc *d, const yaml_node *m, study *s, int c)
{
    static const char *const keys[] = {"name", "set", NULL};
    if (yaml_expect_map(d, m, "a discrepancy") || yaml_check_keys(d, m, "a discrepancy", keys))
        return -1;
    const yaml_node *n = yaml_get(m, "name"), *set = yaml_get(m, "set");
    if (!n || !set)
        return yaml_error(d, m,
                          "a discrepancy needs 'name' and 'set' ({FIELD: VALUE}, a "
                          "plant parameter of the robot or a dotted path of the scenario)");
    if (yaml_string(d, n, "name", s->name[c], sizeof s->name[c]))
        return -1;
    if (strpbrk(s->name[c], ",\"\t\r\n|"))
        return yaml_error(d, n, "a discrepancy's name holds no comma, quote, bar or tab");
    if (yaml_expect_map(d, set, "set"))
        return -1;
    if (!set->n)
        return yaml_error(d, set, "'set' changes nothing");
    for (int k = 0; k < set->n; k++) {
        char path[SWEEP_TEXT];
        const yaml_node *v = set->item[k];
        if (case_path(d, set->key[k], s->robot, path))
            return -1;
        int a = axis_of(d, set->key[k], &s->plan, path);
        if (a < 0)
            return -1;
        if (v->kind != YAML_SCALAR || strlen(v->text) >= SWEEP_TEXT || !v->text[0] ||
            strpbrk(v->text, "\t\r\n"))
            return yaml_error(d, v, "a discrepancy's value is one number or word");
        snprintf(s->value[c][a], SWEEP_TEXT, "%s", v->text);
    }
    return 0;
}

static int parse_study(yaml_doc *d, const char *path, study *s, char *err, size_t errlen)
{
    static const char *const keys[] = {"scenario", "robot",         "seeds",
                                       "combined", "discrepancies", NULL};
    const yaml_node *root = d->root, *n;
    if (!root)
        return yaml_error(d, NULL, "the study file is empty");
    if (yaml_expect_map(d, root, "the study") || yaml_check_keys(d, root, "the study", keys))
        return -1;
    char rel[4096], joined[8300], tmp[4096];
    if (!(n = yaml_get(root, "scenario")))
        return yaml_error(d, root, "missing 'scenario' (the path of the scenario)");
    if (yaml_string(d, n, "scenario", rel, sizeof rel))
        return -1;
    snprintf(tmp, sizeof tmp, "%s", path);
    char *slash = strrchr(tmp, '/');
    if (rel[0] == '/' || !slash)
        snprintf(joined, sizeof joined, "%s", rel);
    else
        snprintf(joined, sizeof joined, "%.*s/%s", (int)(slash - tmp), tmp, rel);
    if (!realpath(joined, s->plan.scenario))
        return yaml_error(d, n, "cannot find the scenario %s", joined);
    if (!(n = yaml_get(root, "robot")))
        return yaml_error(d, root, "missing 'robot' (the robot of the scenario studied)");
    if (yaml_string(d, n, "robot", s->robot, sizeof s->robot))
        return -1;
    s->nseeds = 1;
    s->seed[0] = -1; /* the scenario's own */
    if ((n = yaml_get(root, "seeds"))) {
        if (yaml_expect_seq(d, n, "seeds"))
            return -1;
        if (n->n < 1 || n->n > STUDY_MAX_SEEDS)
            return yaml_error(d, n, "'seeds' lists 1..%d seeds", STUDY_MAX_SEEDS);
        s->nseeds = n->n;
        for (int i = 0; i < n->n; i++)
            if (yaml_int(d, n->item[i], "seeds", 0, LONG_MAX, &s->seed[i]))
                return -1;
    }
    bool combined = false;
    if ((n = yaml_get(root, "combined")) && yaml_bool(d, n, "combined", &combined))
        return -1;
    if (!(n = yaml_get(root, "discrepancies")))
        return yaml_error(d, root, "missing 'discrepancies' (a list of {name, set})");
    if (yaml_expect_seq(d, n, "discrepancies"))
        return -1;
    if (n->n < 1 || n->n > STUDY_MAX_CASES - 2)
        return yaml_error(d, n, "'discrepancies' lists 1..%d", STUDY_MAX_CASES - 2);
    snprintf(s->name[0], sizeof s->name[0], "nominal");
    s->ncases = 1;
    for (int i = 0; i < n->n; i++, s->ncases++)
        if (parse_case(d, n->item[i], s, s->ncases))
            return -1;
    if (combined && n->n > 1) {
        int c = s->ncases++;
        snprintf(s->name[c], sizeof s->name[c], "combined");
        for (int k = 1; k < c; k++)
            for (int a = 0; a < s->plan.naxes; a++)
                if (s->value[k][a][0])
                    snprintf(s->value[c][a], SWEEP_TEXT, "%s", s->value[k][a]);
    }
    /* The runs: case by case, each over the seeds. */
    int seed_axis = axis_of(d, root, &s->plan, "seed");
    if (seed_axis < 0)
        return -1;
    for (int c = 0; c < s->ncases; c++)
        for (int k = 0; k < s->nseeds; k++) {
            const char *row[SWEEP_MAX_AXES];
            char seed[32] = "";
            if (s->seed[k] >= 0)
                snprintf(seed, sizeof seed, "%ld", s->seed[k]);
            for (int a = 0; a < s->plan.naxes; a++)
                row[a] = a == seed_axis ? seed : s->value[c][a];
            if (sweep_plan_add(&s->plan, row, err, errlen))
                return -1;
        }
    snprintf(s->plan.metric[0], SWEEP_TEXT, "%s.distance", s->robot);
    snprintf(s->plan.metric[1], SWEEP_TEXT, "%s.dead_reckoning_error.position", s->robot);
    snprintf(s->plan.metric[2], SWEEP_TEXT, "%s.dead_reckoning_error.heading", s->robot);
    for (int m = 0; m < 3; m++) {
        s->plan.metric_at[m][0] = root->line;
        s->plan.metric_at[m][1] = root->col;
    }
    s->plan.nmetrics = 3;
    return 0;
}

static int load_study(const char *path, study *s, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    snprintf(s->plan.source, sizeof s->plan.source, "%s", path);
    yaml_doc d;
    if (yaml_load_file(&d, path, err, errlen))
        return -1;
    int rc = parse_study(&d, path, s, err, errlen);
    yaml_doc_free(&d);
    return rc;
}

int cmd_study(int argc, char **argv)
{
    const char *file = NULL, *out = NULL;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    sweep_exec ex = {.jobs = cores > 0 ? (int)cores : 1,
                     .nshards = 1,
                     .frames = false,
                     .progress = isatty(STDERR_FILENO)};
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            out = argv[++i];
        } else if (!strcmp(argv[i], "--jobs") && i + 1 < argc) {
            char *end;
            long n = strtol(argv[++i], &end, 10);
            if (end == argv[i] || *end || n < 1 || n > 1024) {
                fprintf(stderr, "marie study: --jobs %s: expected a whole number 1..1024\n",
                        argv[i]);
                return 2;
            }
            ex.jobs = (int)n;
        } else if (!strcmp(argv[i], "--quiet")) {
            ex.quiet = true;
            ex.progress = false;
        } else if (argv[i][0] == '-' || file) {
            fprintf(stderr, "marie study: unexpected argument '%s'\n", argv[i]);
            help(stderr);
            return 2;
        } else {
            file = argv[i];
        }
    }
    if (!file || !out) {
        fprintf(stderr, "marie study: %s\n", !file ? "missing STUDY" : "missing --out DIR");
        help(stderr);
        return 2;
    }
    char err[8192] = "", dir[4096];
    study *s = calloc(1, sizeof *s);
    if (!s) {
        fprintf(stderr, "marie study: out of memory\n");
        return 3;
    }
    int rc = 2;
    if (load_study(file, s, err, sizeof err) || sweep_plan_check(&s->plan, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
    } else if (sweep_plan_save(&s->plan, out, err, sizeof err) || !realpath(out, dir)) {
        fprintf(stderr, "marie study: %s\n", err[0] ? err : strerror(errno));
    } else {
        bool stopped = false;
        int failed = sweep_execute(&s->plan, dir, &ex, &stopped, err, sizeof err);
        int complete = 0;
        if (failed < 0 || sweep_collect(&s->plan, dir, &complete, err, sizeof err) ||
            study_report(s, dir, err, sizeof err)) {
            fprintf(stderr, "marie study: %s\n", err);
            rc = 3;
        } else {
            if (!ex.quiet)
                fprintf(stderr, "marie study: %d of %d runs complete -> %s/report.md\n", complete,
                        s->plan.nruns, out);
            rc = stopped ? 4 : failed ? 1 : 0;
        }
    }
    sweep_plan_free(&s->plan);
    free(s);
    return rc;
}
