/*
 * scenario_faults.c - a scenario's `faults:` (docs/faults.md): a list of
 * entries, each a robot, a target, a kind, its window (`at`, `until`) and
 * the parameters of its kind, read here and checked against the world at
 * bind time, every refusal at its entry's line and column.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fault_priv.h"

/* Parameters in the file's units: angles in degrees. */
static const yaml_field fault_fields[] = {
    {"at", offsetof(sim_fault_def, at), 'd', 0, 1e7, false, 1},
    {"until", offsetof(sim_fault_def, until), 'd', 0, 1e7, false, 1},
    {"probability", offsetof(sim_fault_def, probability), 'd', -1e9, 1e9, false, 1},
    {"offset", offsetof(sim_fault_def, offset), 'd', -1e9, 1e9, false, 1},
    {"scale", offsetof(sim_fault_def, scale), 'd', -1e9, 1e9, false, 1},
    {"sigma", offsetof(sim_fault_def, sigma), 'd', -1e9, 1e9, false, 1},
    {"rate", offsetof(sim_fault_def, rate), 'd', -1e9, 1e9, false, 1},
    {"from", offsetof(sim_fault_def, from), 'd', -1e9, 1e9, false, WORLD_DEG},
    {"to", offsetof(sim_fault_def, to), 'd', -1e9, 1e9, false, WORLD_DEG},
    {"torque", offsetof(sim_fault_def, torque), 'd', -1e9, 1e9, false, 1},
    {"u_max", offsetof(sim_fault_def, u_max), 'd', -1e9, 1e9, false, 1},
    {"delay", offsetof(sim_fault_def, delay), 'd', -1e9, 1e9, false, 1},
    {"jitter", offsetof(sim_fault_def, jitter), 'd', -1e9, 1e9, false, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static int parse_kind(yaml_doc *c, const yaml_node *n, sim_fault_kind *out)
{
    char word[32];
    if (yaml_string(c, n, "kind", word, sizeof word))
        return -1;
    for (int k = 0; k < SIM_FAULT_KINDS; k++)
        if (!strcmp(word, sim_fault_kind_name((sim_fault_kind)k))) {
            *out = (sim_fault_kind)k;
            return 0;
        }
    char all[512] = "";
    size_t used = 0;
    for (int k = 0; k < SIM_FAULT_KINDS; k++)
        used += (size_t)snprintf(all + used, sizeof all - used, "%s%s", k ? ", " : "",
                                 sim_fault_kind_name((sim_fault_kind)k));
    return yaml_error(c, n, "unknown fault kind '%s' (the kinds: %s)", word, all);
}

static int parse_fault(yaml_doc *c, const yaml_node *m, sim_fault_def *f)
{
    static const char *const extra[] = {"name", "robot", "target", "kind", NULL};
    *f = sim_fault_default_def();
    f->line = m->line;
    f->col = m->col;
    f->robot = -1;
    if (yaml_expect_map(c, m, "a fault") ||
        yaml_read_fields(c, m, "a fault", fault_fields, f, extra))
        return -1;
    yaml_node *n;
    if ((n = yaml_get(m, "name")) && yaml_string(c, n, "name", f->name, sizeof f->name))
        return -1;
    static const char *const need[] = {"robot", "target", "kind"};
    for (int i = 0; i < 3; i++)
        if (!yaml_get(m, need[i]))
            return yaml_error(c, m, "a fault needs '%s'", need[i]);
    if (yaml_string(c, yaml_get(m, "robot"), "robot", f->robot_name, sizeof f->robot_name) ||
        yaml_string(c, yaml_get(m, "target"), "target", f->target, sizeof f->target) ||
        parse_kind(c, yaml_get(m, "kind"), &f->kind))
        return -1;
    if (!f->name[0])
        sim_fault_default_name(f, f->name, sizeof f->name);
    return 0;
}

int sim_scenario_parse_faults(yaml_doc *c, const yaml_node *n, sim_scenario *sc)
{
    if (yaml_is_null(n))
        return 0;
    if (yaml_expect_seq(c, n, "faults"))
        return -1;
    sc->faults = calloc((size_t)(n->n ? n->n : 1), sizeof *sc->faults);
    if (!sc->faults)
        return yaml_error(c, n, "out of memory");
    for (int i = 0; i < n->n; i++) {
        if (parse_fault(c, n->item[i], &sc->faults[i]))
            return -1;
        sc->nfaults = i + 1;
        for (int k = 0; k < i; k++)
            if (!strcmp(sc->faults[k].name, sc->faults[i].name))
                return yaml_error(c, n->item[i],
                                  "a second fault named '%s' (the first is at "
                                  "line %d): give each its own 'name'",
                                  sc->faults[i].name, sc->faults[k].line);
    }
    return 0;
}

static const world_sensor_def *type_sensor(const void *ctx, int k)
{
    return &((const world_robot_type *)ctx)->sensors[k];
}

int sim_scenario_bind_faults(sim_scenario *sc, const world_db *w, char *err, size_t errlen)
{
    char why[1024];
    for (int i = 0; i < sc->nfaults; i++) {
        sim_fault_def *f = &sc->faults[i];
        f->robot = world_find_robot(w, f->robot_name);
        if (f->robot < 0) {
            snprintf(err, errlen, "%s:%d:%d: fault '%s': robot '%s' is not in the world %s",
                     sc->path, f->line, f->col, f->name, f->robot_name, sc->world);
            return -1;
        }
        const world_robot_type *t = &w->types[w->robots[f->robot].type];
        sim_fault_sensors sl = {.n = t->nsensors, .get = type_sensor, .ctx = t};
        vcart_def vd;
        sim_vcart_def_from_type(&vd, t);
        int target;
        if (sim_fault_check(f, &sl, 1.0 / vd.control_rate, &target, why, sizeof why)) {
            snprintf(err, errlen, "%s:%d:%d: fault '%s' of robot '%s': %s", sc->path, f->line,
                     f->col, f->name, f->robot_name, why);
            return -1;
        }
        for (int k = 0; k < i; k++)
            if (sim_fault_conflict(&sc->faults[k], f)) {
                snprintf(err, errlen,
                         "%s:%d:%d: fault '%s' (%s) contradicts fault '%s' (%s, "
                         "line %d) on %s of robot '%s' at overlapping times",
                         sc->path, f->line, f->col, f->name, sim_fault_kind_name(f->kind),
                         sc->faults[k].name, sim_fault_kind_name(sc->faults[k].kind),
                         sc->faults[k].line, f->target, f->robot_name);
                return -1;
            }
    }
    return 0;
}
