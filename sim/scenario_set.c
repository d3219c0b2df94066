/*
 * scenario_set.c - a scenario with overrides (`marie run --set PATH=VALUE`,
 * the runs of `marie sweep`): each is applied to the file's YAML tree
 * before the scenario is read, so that every check of the file applies to
 * it, and a message about what an override put there names the override.
 * Also the scenario as resolved, as JSON, for summary.json.
 */
#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario_priv.h"

/* Overrides at most, and the length of one. */
#define SET_MAX 1024
#define SET_MAX_LEN 4096

/* True when the robots mapping of the tree names robot (len bytes). */
static bool file_has_robot(const yaml_node *root, const char *robot, size_t len)
{
    const yaml_node *r = yaml_get(root, "robots");
    for (int i = 0; r && r->kind == YAML_MAP && i < r->n; i++)
        if (strlen(r->key[i]->text) == len && !memcmp(r->key[i]->text, robot, len))
            return true;
    return false;
}

/*
 * A robot that only an override names must be one of the world's: said
 * here, naming the override, rather than at a line of the file it is not
 * on. A world that does not load is left to sim_scenario_load_world().
 */
static int check_new_robots(const sim_scenario *sc, char *const *origin, char **robot, int n,
                            char *err, size_t errlen)
{
    int first = -1;
    for (int i = 0; i < n && first < 0; i++)
        if (robot[i])
            first = i;
    if (first < 0)
        return 0;
    world_db w = {0};
    char why[1024];
    if (world_load(sc->world, &w, why, sizeof why))
        return 0;
    int rc = 0;
    for (int i = first; i < n && !rc; i++) {
        if (!robot[i] || world_find_robot(&w, robot[i]) >= 0)
            continue;
        char names[512] = "";
        size_t used = 0;
        for (int k = 0; k < w.nrobots && used < sizeof names; k++)
            used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", k ? ", " : "",
                                     w.robots[k].name);
        snprintf(err, errlen, "%s: robot '%s' is not in the world %s (its robots: %s)", origin[i],
                 robot[i], sc->world, names[0] ? names : "none");
        rc = -1;
    }
    world_free(&w);
    return rc;
}

/* --- the resolved scenario as JSON ------------------------------------------- */

static json_t *scalar_json(const yaml_node *n)
{
    const char *t = n->text;
    if (!n->plain)
        return json_string(t);
    if (yaml_is_null(n))
        return json_null();
    if (!strcmp(t, "true") || !strcmp(t, "True") || !strcmp(t, "TRUE"))
        return json_true();
    if (!strcmp(t, "false") || !strcmp(t, "False") || !strcmp(t, "FALSE"))
        return json_false();
    char *end;
    errno = 0;
    long long i = strtoll(t, &end, 10);
    if (end != t && !*end && !errno)
        return json_integer((json_int_t)i);
    double d = strtod(t, &end);
    if (end != t && !*end && d == d && d - d == 0)
        return json_real(d);
    return json_string(t);
}

static json_t *tree_json(const yaml_node *n, int depth)
{
    if (!n || depth > YAML_MAX_OPEN_BRACKETS)
        return json_null();
    if (n->kind == YAML_SCALAR)
        return scalar_json(n);
    json_t *j = n->kind == YAML_SEQ ? json_array() : json_object();
    for (int i = 0; j && i < n->n; i++) {
        json_t *v = tree_json(n->item[i], depth + 1);
        if (n->kind == YAML_SEQ)
            json_array_append_new(j, v);
        else
            json_object_set_new(j, n->key[i]->text, v);
    }
    return j;
}

/* --- loading ------------------------------------------------------------------- */

/* Splits "PATH=VALUE" into its two halves (path: a copy, NUL-ended). */
static int split(const char *arg, char *path, size_t len, const char **value)
{
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || (size_t)(eq - arg) >= len)
        return -1;
    memcpy(path, arg, (size_t)(eq - arg));
    path[eq - arg] = '\0';
    *value = eq + 1;
    return 0;
}

static void free_strings(char **s, int n)
{
    for (int i = 0; s && i < n; i++)
        free(s[i]);
    free(s);
}

/* Applies the overrides to doc; origin[i] and robot[i] (a robot that only
   override i names, or NULL) are filled in. */
static int apply(yaml_doc *doc, const char *const *overrides, int n, char **origin, char **robot,
                 char *err, size_t errlen)
{
    for (int i = 0; i < n; i++) {
        const char *arg = overrides[i], *value;
        char path[SET_MAX_LEN];
        if (!arg || strlen(arg) >= SET_MAX_LEN) {
            snprintf(err, errlen, "--set: an override is %s (at most %d characters)",
                     arg ? "too long" : "missing", SET_MAX_LEN - 1);
            return -1;
        }
        size_t olen = strlen(arg) + 7;
        if (!(origin[i] = malloc(olen))) {
            snprintf(err, errlen, "out of memory");
            return -1;
        }
        snprintf(origin[i], olen, "--set %s", arg);
        if (split(arg, path, sizeof path, &value)) {
            snprintf(err, errlen,
                     "%s: expected PATH=VALUE (a dotted path of the scenario's "
                     "fields, such as robots.cart1.plant.wheelbase=0.5)",
                     origin[i]);
            return -1;
        }
        if (!strncmp(path, "robots.", 7)) {
            const char *name = path + 7;
            size_t len = strcspn(name, ".");
            if (len && !file_has_robot(doc->root, name, len) && !(robot[i] = strndup(name, len))) {
                snprintf(err, errlen, "out of memory");
                return -1;
            }
        }
        if (yaml_set_path(doc, path, value, origin[i]))
            return -1;
    }
    return 0;
}

int sim_scenario_load_with(const char *path, const char *const *overrides, int n, sim_scenario *out,
                           char **resolved, char *err, size_t errlen)
{
    if (resolved)
        *resolved = NULL;
    if (n < 0 || n > SET_MAX || (n && !overrides)) {
        snprintf(err, errlen, "--set: %d overrides (at most %d)", n, SET_MAX);
        return -1;
    }
    yaml_doc doc;
    if (yaml_load_file(&doc, path, err, errlen))
        return -1;
    char **origin = calloc((size_t)n + 1, sizeof *origin);
    char **robot = calloc((size_t)n + 1, sizeof *robot);
    int rc = -1;
    if (!origin || !robot)
        snprintf(err, errlen, "out of memory");
    else if (!apply(&doc, overrides, n, origin, robot, err, errlen) &&
             !sim_scenario_from_doc(&doc, path, out)) {
        rc = check_new_robots(out, origin, robot, n, err, errlen);
        if (!rc && resolved) {
            json_t *j = tree_json(doc.root, 0);
            *resolved = j ? json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
            json_decref(j);
            if (!*resolved) {
                snprintf(err, errlen, "out of memory");
                rc = -1;
            }
        }
        if (rc)
            sim_scenario_free(out);
    }
    yaml_doc_free(&doc);
    free_strings(origin, n);
    free_strings(robot, n);
    return rc;
}
