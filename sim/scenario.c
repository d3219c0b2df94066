/*
 * scenario.c - loading scenario files (see docs/scenario.md for every field).
 */
#include <errno.h>
#include <fnmatch.h>
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "modules_priv.h"
#include "scenario_priv.h"
#include "fault_priv.h"
#include "sim.h"
#include "yaml_doc.h"

/* Resolves rel against the directory of base ("" dir when base has none). */
static int resolve_path(const char *base, const char *rel, char *out, size_t len)
{
    if (rel[0] == '/')
        return snprintf(out, len, "%s", rel) >= (int)len ? -1 : 0;
    char tmp[WORLD_PATH_MAX];
    snprintf(tmp, sizeof tmp, "%s", base);
    const char *dir = dirname(tmp);
    return snprintf(out, len, "%s/%s", dir, rel) >= (int)len ? -1 : 0;
}

int sim_number_in(yaml_doc *c, const yaml_node *n, const char *field, double lo, double hi,
                  double *out)
{
    double v;
    if (yaml_number(c, n, field, &v))
        return -1;
    if (v < lo || v > hi)
        return yaml_error(c, n, "'%s' is %g, outside %g..%g", field, v, lo, hi);
    *out = v;
    return 0;
}

typedef struct override_field {
    const char *key;
    size_t offset;
    double lo, hi;   /* accepted range, in the file's units */
    double scale;    /* file unit -> SI */
} override_field;

#define OV(name, lo, hi, scale) {#name, offsetof(plant_override, name), lo, hi, scale}
static const override_field override_fields[] = {
    OV(rear_left_wheel_radius, 0.01, 1.0, 1), OV(rear_right_wheel_radius, 0.01, 1.0, 1),
    OV(front_wheel_radius, 0.01, 1.0, 1), OV(wheelbase, 0.05, 10, 1),
    OV(rear_track, 0.05, 10, 1), OV(kingpin_track, 0.05, 10, 1),
    OV(steer_arm_length, 0.005, 1, 1), OV(steer_arm_angle, -60, 60, WORLD_DEG),
    OV(mass, 0.1, 1000, 1), OV(torque_constant, 1e-4, 10, 1),
    OV(emf_constant, 1e-4, 10, 1), OV(resistance, 1e-3, 1000, 1),
    OV(drive_static_friction, 0, 1000, 1), OV(drive_kinetic_friction, 0, 1000, 1),
    OV(steer_static_friction, 0, 1000, 1), OV(steer_kinetic_friction, 0, 1000, 1),
    OV(tyre_friction_scale, 0, 10, 1),
    OV(drive_encoder_ticks, 1, 1e7, 1), OV(steer_encoder_ticks, 1, 1e7, 1),
    OV(steer_offset, -10, 10, WORLD_DEG),
};
#define NOVERRIDES (sizeof override_fields / sizeof override_fields[0])

static int parse_plant(yaml_doc *c, yaml_node *m, sim_robot_script *r)
{
    plant_override *ov = &r->plant;
    if (yaml_expect_map(c, m, "plant"))
        return -1;
    for (int k = 0; k < m->n; k++) {
        const char *key = m->key[k]->text;
        /* The board's clock is no plant parameter, but a discrepancy of the
           same hardware. */
        if (key && !strcmp(key, "pmc_clock_scale")) {
            if (sim_number_in(c, m->item[k], "pmc_clock_scale", 0.9, 1.1, &r->pmc_clock_scale))
                return -1;
            continue;
        }
        const override_field *f = NULL;
        for (size_t i = 0; key && i < NOVERRIDES; i++)
            if (!strcmp(key, override_fields[i].key))
                f = &override_fields[i];
        if (!f) {
            char list[1024] = "";
            size_t used = 0;
            for (size_t i = 0; i < NOVERRIDES; i++)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%s",
                                         i ? ", " : "", override_fields[i].key);
            return yaml_error(c, m->key[k],
                              "unknown plant parameter '%s' (expected one of: %s, pmc_clock_scale)",
                              key ? key : "?", list);
        }
        double v = 0;
        if (sim_number_in(c, m->item[k], f->key, f->lo, f->hi, &v))
            return -1;
        *(double *)((char *)ov + f->offset) = v * f->scale;
    }
    return 0;
}

static const char *const trigger_names[SIM_TRIGGERS] = {
    "time", "bumper", "following_error", "segment_complete", "limit", "invalid_command",
    "after", "sensor",
};

/* The event names `on:` takes: those of the cart's events. */
enum { EVENT_TRIGGERS_END = SIM_ON_INVALID + 1 };

static int parse_segment(yaml_doc *c, yaml_node *m, sim_command *cmd)
{
    bool bicycle = cmd->kind == SIM_CMD_BICYCLE;
    const char *what = bicycle ? "bicycle" : "wheelchair";
    static const char *const bkeys[] = {"length", "velocity", "acceleration", "curvature",
                                        "curvature_rate", NULL};
    static const char *const wkeys[] = {"length", "angle", "velocity", "acceleration",
                                        "turn_rate", "turn_accel", NULL};
    if (yaml_expect_map(c, m, what) || yaml_check_keys(c, m, what, bicycle ? bkeys : wkeys))
        return -1;
    yaml_node *n;
    cmd->acceleration = NAN;
    if (!(n = yaml_get(m, "acceleration")))
        return yaml_error(c, m, "%s needs 'acceleration' (m/s^2)", what);
    if (yaml_number(c, n, "acceleration", &cmd->acceleration))
        return -1;
    if ((n = yaml_get(m, "velocity")) && yaml_number(c, n, "velocity", &cmd->velocity))
        return -1;
    if (!n && bicycle)
        return yaml_error(c, m, "bicycle needs 'velocity' (m/s)");
    yaml_node *len = yaml_get(m, "length"), *ang = yaml_get(m, "angle");
    if (len && yaml_number(c, len, "length", &cmd->length))
        return -1;
    if (ang) {
        if (yaml_number(c, ang, "angle", &cmd->angle))
            return -1;
        cmd->angle *= WORLD_DEG;
    }
    if (!len && !ang)
        return yaml_error(c, m, "%s needs 'length' (m)%s: every command carries a path length",
                          what, bicycle ? "" : " or 'angle' (degrees)");
    if (bicycle) {
        if ((n = yaml_get(m, "curvature")) && yaml_number(c, n, "curvature", &cmd->curvature))
            return -1;
        if ((n = yaml_get(m, "curvature_rate")) &&
            yaml_number(c, n, "curvature_rate", &cmd->curvature_rate))
            return -1;
    } else {
        if ((n = yaml_get(m, "turn_rate")) && yaml_number(c, n, "turn_rate", &cmd->turn_rate))
            return -1;
        if ((n = yaml_get(m, "turn_accel")) && yaml_number(c, n, "turn_accel", &cmd->turn_accel))
            return -1;
        cmd->turn_rate *= WORLD_DEG;
        cmd->turn_accel *= WORLD_DEG;
    }
    return 0;
}

/* `on: {sensor: NAME, below: M}` or `{sensor: NAME, above: M}`. */
static int parse_condition(yaml_doc *c, yaml_node *m, sim_command *cmd)
{
    static const char *const keys[] = {"sensor", "below", "above", NULL};
    if (yaml_check_keys(c, m, "a sensor condition", keys))
        return -1;
    yaml_node *name = yaml_get(m, "sensor"), *below = yaml_get(m, "below"),
              *above = yaml_get(m, "above");
    if (!name)
        return yaml_error(c, m, "a sensor condition needs 'sensor' (the name of one of the "
                          "robot's range sensors or lasers)");
    if (yaml_string(c, name, "sensor", cmd->sensor, sizeof cmd->sensor))
        return -1;
    cmd->sensor_at[0] = name->line;
    cmd->sensor_at[1] = name->col;
    if (!!below == !!above)
        return yaml_error(c, m, "a sensor condition needs exactly one of 'below' or 'above' "
                          "(m)");
    cmd->above = above != NULL;
    cmd->on = SIM_ON_SENSOR;
    return sim_number_in(c, above ? above : below, above ? "above" : "below", 0, 1e6,
                     &cmd->threshold);
}

static int parse_command(yaml_doc *c, yaml_node *m, sim_command *cmd, int index)
{
    static const char *const keys[] = {"at", "on", "after", "reset", "bicycle", "wheelchair",
                                       "stop", NULL};
    if (yaml_expect_map(c, m, "script step") || yaml_check_keys(c, m, "a script step", keys))
        return -1;
    memset(cmd, 0, sizeof *cmd);
    cmd->line = m->line;
    cmd->col = m->col;
    cmd->sensor_index = -1;
    yaml_node *at = yaml_get(m, "at"), *on = yaml_get(m, "on"), *after = yaml_get(m, "after"),
              *n;
    if (!!at + !!on + !!after != 1)
        return yaml_error(c, m, "a script step needs exactly one of 'at' (s), 'on' (an event "
                          "or a sensor condition) or 'after: previous'");
    if (at) {
        if (sim_number_in(c, at, "at", 0, 1e9, &cmd->at))
            return -1;
        cmd->on = SIM_ON_TIME;
    } else if (after) {
        char what[32];
        if (yaml_string(c, after, "after", what, sizeof what) || strcmp(what, "previous"))
            return yaml_error(c, after, "'after' takes 'previous' (the step before this one "
                              "in the robot's script)");
        if (index == 0)
            return yaml_error(c, after, "'after: previous' needs a step before it: this is the "
                              "robot's first step");
        cmd->on = SIM_ON_AFTER;
        cmd->at = NAN;
    } else if (on->kind == YAML_MAP) {
        if (parse_condition(c, on, cmd))
            return -1;
        cmd->at = NAN;
    } else {
        char name[32];
        if (yaml_string(c, on, "on", name, sizeof name))
            return -1;
        cmd->on = SIM_TRIGGERS;
        for (int i = 1; i < EVENT_TRIGGERS_END; i++)
            if (!strcmp(name, trigger_names[i]))
                cmd->on = (sim_trigger)i;
        if (cmd->on == SIM_TRIGGERS)
            return yaml_error(c, on, "unknown event '%s' for 'on' (expected bumper, following_error, "
                              "segment_complete, limit, invalid_command or a sensor condition "
                              "{sensor: NAME, below: M})", name);
        cmd->at = NAN;
    }
    if ((n = yaml_get(m, "reset")) && yaml_bool(c, n, "reset", &cmd->reset))
        return -1;
    int kinds = !!yaml_get(m, "bicycle") + !!yaml_get(m, "wheelchair") + !!yaml_get(m, "stop");
    if (kinds > 1)
        return yaml_error(c, m, "a script step takes one command: bicycle, wheelchair or stop");
    if ((n = yaml_get(m, "bicycle"))) {
        cmd->kind = SIM_CMD_BICYCLE;
        return parse_segment(c, n, cmd);
    }
    if ((n = yaml_get(m, "wheelchair"))) {
        cmd->kind = SIM_CMD_WHEELCHAIR;
        return parse_segment(c, n, cmd);
    }
    if ((n = yaml_get(m, "stop"))) {
        bool b;
        if (yaml_bool(c, n, "stop", &b))
            return -1;
        cmd->kind = b ? SIM_CMD_STOP : SIM_CMD_NONE;
    }
    if (cmd->kind == SIM_CMD_NONE && !cmd->reset)
        return yaml_error(c, m, "a script step needs a command (bicycle, wheelchair, stop) or reset: true");
    return 0;
}

/* --- controller plugins' args ----------------------------------------------------- */

/* Nodes of one entry's args at most (aliases can repeat a subtree), and depth. */
enum { ARG_BUDGET = 100000, ARG_DEPTH = 64 };

static void free_arg(sim_arg *a)
{
    free((char *)a->key);
    free((char *)a->string);
    for (int i = 0; a->items && i < a->n; i++)
        free_arg((sim_arg *)&a->items[i]);
    free((sim_arg *)a->items);
    memset(a, 0, sizeof *a);
}

static int dup_text(yaml_doc *c, const yaml_node *n, const char *text, const char **out)
{
    char *t = strdup(text);
    if (!t)
        return yaml_error(c, n, "out of memory");
    *out = t;
    return 0;
}

/* True for a plain scalar that YAML reads as a float: what strtod reads
   whole, and the core schema's .nan, .inf. */
static bool looks_numeric(const char *s)
{
    const char *p = s + (*s == '+' || *s == '-');
    if (p[0] == '.' && strchr("nNiI", p[1]))
        return true;
    char *end;
    errno = 0;
    (void)strtod(s, &end);
    return end != s && *end == '\0';
}

/* Builds the sim_arg of YAML node n; where names it in messages (args.gain). */
static int build_arg(yaml_doc *c, const yaml_node *n, const char *where, int depth,
                     long *budget, sim_arg *out)
{
    out->line = n->line;
    out->col = n->col;
    if (--*budget < 0)
        return yaml_error(c, n, "'%s' holds more than %d values", where, ARG_BUDGET);
    if (depth > ARG_DEPTH)
        return yaml_error(c, n, "'%s' nests deeper than %d levels", where, ARG_DEPTH);
    char sub[256];
    if (n->kind == YAML_SCALAR) {
        const char *t = n->text;
        if (!n->plain) {
            out->kind = SIM_ARG_STRING;
        } else if (yaml_is_null(n)) {
            out->kind = SIM_ARG_NULL;
            return 0;
        } else if (!strcmp(t, "true") || !strcmp(t, "True") || !strcmp(t, "TRUE") ||
                   !strcmp(t, "false") || !strcmp(t, "False") || !strcmp(t, "FALSE")) {
            out->kind = SIM_ARG_BOOL;
            out->boolean = t[0] == 't' || t[0] == 'T';
        } else if (looks_numeric(t)) {
            if (yaml_number(c, n, where, &out->number))
                return -1;
            out->kind = SIM_ARG_NUMBER;
        } else {
            out->kind = SIM_ARG_STRING;
        }
        return dup_text(c, n, t, &out->string);
    }
    out->kind = n->kind == YAML_SEQ ? SIM_ARG_LIST : SIM_ARG_MAP;
    if (!n->n)
        return 0;
    sim_arg *items = calloc((size_t)n->n, sizeof *items);
    if (!items)
        return yaml_error(c, n, "out of memory");
    out->items = items;
    out->n = n->n;
    for (int i = 0; i < n->n; i++) {
        if (n->kind == YAML_SEQ) {
            snprintf(sub, sizeof sub, "%s[%d]", where, i);
        } else {
            snprintf(sub, sizeof sub, "%s.%s", where, n->key[i]->text);
            if (dup_text(c, n->key[i], n->key[i]->text, &items[i].key))
                return -1;
        }
        if (build_arg(c, n->item[i], sub, depth + 1, budget, &items[i]))
            return -1;
    }
    return 0;
}

const sim_arg *sim_arg_get(const sim_arg *map, const char *key)
{
    if (!map || !key || map->kind != SIM_ARG_MAP)
        return NULL;
    for (int i = 0; i < map->n; i++)
        if (map->items[i].key && !strcmp(map->items[i].key, key))
            return &map->items[i];
    return NULL;
}

static const char *arg_kind_word(sim_arg_kind k)
{
    switch (k) {
    case SIM_ARG_NULL: return "nothing (null)";
    case SIM_ARG_BOOL: return "a boolean";
    case SIM_ARG_NUMBER: return "a number";
    case SIM_ARG_STRING: return "a string";
    case SIM_ARG_LIST: return "a list";
    case SIM_ARG_MAP: return "a mapping";
    }
    return "?";
}

int sim_arg_number(const sim_arg *map, const char *key, double fallback, double lo,
                   double hi, double *out, char *err, size_t errlen)
{
    const sim_arg *a = sim_arg_get(map, key);
    double v = fallback;
    if (a && a->kind != SIM_ARG_NUMBER) {
        if (err && errlen)
            snprintf(err, errlen, "args: '%s' (line %d, column %d) must be a number, got %s%s%s%s",
                     key, a->line, a->col, arg_kind_word(a->kind), a->string ? " '" : "",
                     a->string ? a->string : "", a->string ? "'" : "");
        return -1;
    }
    if (a) {
        v = a->number;
        if (!(v >= lo && v <= hi)) {
            if (err && errlen)
                snprintf(err, errlen, "args: '%s' (line %d, column %d) is %g, outside %g..%g",
                         key, a->line, a->col, v, lo, hi);
            return -1;
        }
    }
    if (out)
        *out = v;
    return 0;
}

int sim_arg_check_keys(const sim_arg *map, const char *const *keys, const char *what, char *err,
                       size_t errlen)
{
    for (int i = 0; map && map->kind == SIM_ARG_MAP && i < map->n; i++) {
        const sim_arg *e = &map->items[i];
        int k = 0;
        while (keys[k] && strcmp(keys[k], e->key))
            k++;
        if (keys[k])
            continue;
        if (err && errlen) {
            size_t len = (size_t)snprintf(err, errlen,
                                          "args: unknown key '%s'%s (line %d, column %d); "
                                          "expected one of:",
                                          e->key, what ? what : "", e->line, e->col);
            for (k = 0; keys[k] && len < errlen; k++)
                len += (size_t)snprintf(err + len, errlen - len, "%s %s", k ? "," : "", keys[k]);
        }
        return -1;
    }
    return 0;
}

/* One entry of `controllers:`. */
static int parse_controller(yaml_doc *c, const char *scenario, yaml_node *m,
                            sim_plugin_entry *e)
{
    static const char *const keys[] = {"plugin", "rate", "latency", "phase", "truth", "args",
                                       NULL};
    e->line = m->line;
    e->col = m->col;
    e->rate = 10;
    e->args.kind = SIM_ARG_MAP;
    e->args.line = m->line;
    e->args.col = m->col;
    if (yaml_expect_map(c, m, "controllers entry") ||
        yaml_check_keys(c, m, "a controller", keys))
        return -1;
    yaml_node *n;
    char rel[WORLD_PATH_MAX];
    if (!(n = yaml_get(m, "plugin")))
        return yaml_error(c, m, "a controller needs 'plugin' (the path of its shared object)");
    if (yaml_string(c, n, "plugin", rel, sizeof rel))
        return -1;
    const char *r = rel;
    while (r[0] == '.' && r[1] == '/')
        r += 2; /* "./x.so" is x.so beside the scenario: no "././x.so" in messages */
    if (resolve_path(scenario, r, e->path, sizeof e->path))
        return yaml_error(c, n, "'plugin' path is too long");
    if ((n = yaml_get(m, "rate")) && sim_number_in(c, n, "rate", 1e-3, 1e5, &e->rate))
        return -1;
    if ((n = yaml_get(m, "latency"))) {
        if (yaml_number(c, n, "latency", &e->latency))
            return -1;
        if (e->latency < 0 || e->latency >= 10)
            return yaml_error(c, n, "'latency' is %g s, outside 0..10 s (10 excluded)",
                              e->latency);
    }
    if ((n = yaml_get(m, "phase")) && sim_number_in(c, n, "phase", 0, 1e7, &e->phase))
        return -1;
    if ((n = yaml_get(m, "truth")) && yaml_bool(c, n, "truth", &e->truth))
        return -1;
    if ((n = yaml_get(m, "args")) && !yaml_is_null(n)) {
        if (yaml_expect_map(c, n, "args"))
            return -1;
        long budget = ARG_BUDGET;
        if (build_arg(c, n, "args", 0, &budget, &e->args))
            return -1;
    }
    return 0;
}

static int parse_robot(yaml_doc *c, const char *scenario, yaml_node *key, yaml_node *m,
                       sim_robot_script *r)
{
    static const char *const keys[] = {"plant", "script", "controllers", NULL};
    if (yaml_string(c, key, "robot name", r->name, sizeof r->name))
        return -1;
    r->line = key->line;
    r->col = key->col;
    r->robot = -1;
    r->plant = plant_override_none();
    r->pmc_clock_scale = NAN;
    if (yaml_expect_map(c, m, r->name) || yaml_check_keys(c, m, "a robot's scenario", keys))
        return -1;
    yaml_node *n;
    if ((n = yaml_get(m, "plant")) && parse_plant(c, n, r))
        return -1;
    if (n) {
        r->plant_at[0] = n->line;
        r->plant_at[1] = n->col;
    }
    if ((n = yaml_get(m, "script"))) {
        if (yaml_expect_seq(c, n, "script"))
            return -1;
        int count = n->n;
        r->commands = calloc((size_t)(count ? count : 1), sizeof *r->commands);
        if (!r->commands)
            return yaml_error(c, n, "out of memory");
        for (int i = 0; i < count; i++, r->ncommands++)
            if (parse_command(c, n->item[i], &r->commands[i], i))
                return -1;
    }
    if ((n = yaml_get(m, "controllers")) && !yaml_is_null(n)) {
        if (yaml_expect_seq(c, n, "controllers"))
            return -1;
        /* Every entry counted from the start: a half-built one is freed too. */
        r->plugins = calloc((size_t)(n->n ? n->n : 1), sizeof *r->plugins);
        if (!r->plugins)
            return yaml_error(c, n, "out of memory");
        r->nplugins = n->n;
        for (int i = 0; i < n->n; i++)
            if (parse_controller(c, scenario, n->item[i], &r->plugins[i]))
                return -1;
    }
    return 0;
}

/*
 * What frames draw: `overlay: true | false | CORNER`, `sensors: true | false
 * | [NAME or PATTERN, ...]` (the patterns are checked against the world's
 * sensors at bind time).
 */
static int parse_frames_drawing(yaml_doc *c, yaml_node *m, sim_scenario *sc)
{
    static const char *const corners[] = {"top_left", "top_right", "bottom_left", "bottom_right"};
    yaml_node *n;
    if ((n = yaml_get(m, "overlay"))) {
        const char *t = n->kind == YAML_SCALAR ? n->text : "";
        if (!strcmp(t, "true") || !strcmp(t, "false"))
            sc->frames.no_overlay = !strcmp(t, "false");
        else {
            bool known = false;
            for (size_t i = 0; i < sizeof corners / sizeof *corners && !known; i++)
                known = !strcmp(t, corners[i]);
            if (!known)
                return yaml_error(c, n, "'overlay' is true, false or a corner: top_left, "
                                        "top_right, bottom_left or bottom_right");
            snprintf(sc->frames.overlay_at, sizeof sc->frames.overlay_at, "%s", t);
        }
    }
    if (!(n = yaml_get(m, "sensors")))
        return 0;
    if (n->kind == YAML_SCALAR) {
        bool on = true;
        if (yaml_bool(c, n, "sensors", &on))
            return -1;
        sc->frames.no_sensors = !on;
        return 0;
    }
    if (yaml_expect_seq(c, n, "sensors"))
        return -1;
    if (n->n == 0 || n->n > SIM_FRAMES_SENSOR_PATTERNS)
        return yaml_error(c, n, "'sensors' lists %d names: 1..%d (false draws none)", n->n,
                          SIM_FRAMES_SENSOR_PATTERNS);
    for (int i = 0; i < n->n; i++) {
        char *p = sc->frames.sensor_patterns[i];
        if (yaml_string(c, n->item[i], "sensors", p, WORLD_NAME_MAX))
            return -1;
        if (!p[0])
            return yaml_error(c, n->item[i], "'sensors': an empty name");
        sc->frames.sensor_patterns_at[i][0] = n->item[i]->line;
        sc->frames.sensor_patterns_at[i][1] = n->item[i]->col;
    }
    sc->frames.nsensor_patterns = n->n;
    return 0;
}

static int parse_frames(yaml_doc *c, yaml_node *m, sim_scenario *sc)
{
    static const char *const keys[] = {"rate", "size", "view", "robot", "gl", "eye", "target",
                                       "video", "enabled", "overlay", "sensors", NULL};
    if (yaml_expect_map(c, m, "frames") || yaml_check_keys(c, m, "frames", keys))
        return -1;
    yaml_node *n;
    sc->frames.enabled = true;
    if ((n = yaml_get(m, "enabled")) && yaml_bool(c, n, "enabled", &sc->frames.enabled))
        return -1;
    if ((n = yaml_get(m, "rate")) && sim_number_in(c, n, "rate", 1e-3, 1000, &sc->frames.rate))
        return -1;
    if ((n = yaml_get(m, "size"))) {
        double wh[2];
        if (yaml_numbers(c, n, "size", 2, wh))
            return -1;
        if (wh[0] < 16 || wh[1] < 16 || wh[0] > 8192 || wh[1] > 8192 || wh[0] != floor(wh[0]) ||
            wh[1] != floor(wh[1]))
            return yaml_error(c, n, "'size' must be two whole numbers of pixels, 16..8192");
        sc->frames.width = (int)wh[0];
        sc->frames.height = (int)wh[1];
    }
    if ((n = yaml_get(m, "view"))) {
        if (yaml_string(c, n, "view", sc->frames.view, sizeof sc->frames.view))
            return -1;
        const char *v = sc->frames.view;
        if (strcmp(v, "top") && strcmp(v, "chase") && strcmp(v, "fixed") && strcmp(v, "sensors"))
            return yaml_error(c, n, "unknown view '%s' (expected top, chase, fixed or sensors)", v);
    }
    if ((n = yaml_get(m, "robot"))) {
        if (yaml_string(c, n, "robot", sc->frames.robot, sizeof sc->frames.robot))
            return -1;
        sc->frames.robot_at[0] = n->line;
        sc->frames.robot_at[1] = n->col;
    }
    if ((n = yaml_get(m, "gl"))) {
        if (yaml_string(c, n, "gl", sc->frames.gl, sizeof sc->frames.gl))
            return -1;
        if (strcmp(sc->frames.gl, "osmesa") && strcmp(sc->frames.gl, "egl"))
            return yaml_error(c, n, "unknown GL backend '%s' (expected osmesa or egl)", sc->frames.gl);
    }
    /* Cameras within ten times the world's coordinate limit. */
    static const double lo[3] = {-10 * WORLD_COORD_MAX, -10 * WORLD_COORD_MAX,
                                 -10 * WORLD_COORD_MAX},
                        hi[3] = {10 * WORLD_COORD_MAX, 10 * WORLD_COORD_MAX,
                                 10 * WORLD_COORD_MAX};
    static const char *const xyz[3] = {"x", "y", "z"};
    if ((n = yaml_get(m, "eye")) &&
        yaml_numbers_within(c, n, "eye", 3, lo, hi, xyz, sc->frames.eye))
        return -1;
    if ((n = yaml_get(m, "target")) &&
        yaml_numbers_within(c, n, "target", 3, lo, hi, xyz, sc->frames.target))
        return -1;
    if ((n = yaml_get(m, "video")) && yaml_bool(c, n, "video", &sc->frames.video))
        return -1;
    return parse_frames_drawing(c, m, sc);
}

static int parse_sensors(yaml_doc *c, yaml_node *m, sim_scenario *sc)
{
    static const char *const keys[] = {"log", "echoes", "only", NULL};
    if (yaml_expect_map(c, m, "sensors") || yaml_check_keys(c, m, "sensors", keys))
        return -1;
    yaml_node *n;
    if ((n = yaml_get(m, "log")) && yaml_bool(c, n, "log", &sc->sensors_log))
        return -1;
    if ((n = yaml_get(m, "echoes")) && yaml_bool(c, n, "echoes", &sc->sensors_echoes))
        return -1;
    if ((n = yaml_get(m, "only"))) {
        if (yaml_expect_seq(c, n, "only"))
            return -1;
        int count = n->n;
        sc->sensor_filter = calloc((size_t)(count ? count : 1), sizeof *sc->sensor_filter);
        sc->sensor_filter_at = calloc((size_t)(count ? count : 1), sizeof *sc->sensor_filter_at);
        if (!sc->sensor_filter || !sc->sensor_filter_at)
            return yaml_error(c, n, "out of memory");
        for (int i = 0; i < count; i++, sc->nsensor_filter++) {
            yaml_node *e = n->item[i];
            if (yaml_string(c, e, "only", sc->sensor_filter[i], sizeof sc->sensor_filter[i]))
                return -1;
            sc->sensor_filter_at[i][0] = e->line;
            sc->sensor_filter_at[i][1] = e->col;
            if (!strchr(sc->sensor_filter[i], '/'))
                return yaml_error(c, e, "'only' entries name a sensor as ROBOT/SENSOR, not '%s'",
                                  sc->sensor_filter[i]);
        }
    }
    return 0;
}

static int parse_rate(yaml_doc *c, yaml_node *m, const char *what, double *rate)
{
    static const char *const keys[] = {"rate", NULL};
    if (yaml_expect_map(c, m, what) || yaml_check_keys(c, m, what, keys))
        return -1;
    yaml_node *n = yaml_get(m, "rate");
    return n ? sim_number_in(c, n, "rate", 1e-3, 1e5, rate) : 0;
}

static int parse_root(yaml_doc *c, yaml_node *root, sim_scenario *sc)
{
    static const char *const keys[] = {"world", "duration", "seed", "physics", "log", "frames",
                                       "sensors", "robots", "modules", "faults", NULL};
    if (yaml_expect_map(c, root, "the scenario") || yaml_check_keys(c, root, "the scenario", keys))
        return -1;
    yaml_node *n;
    char rel[WORLD_PATH_MAX];
    if (!(n = yaml_get(root, "world")))
        return yaml_error(c, root, "missing 'world' (path of the world file)");
    if (yaml_string(c, n, "world", rel, sizeof rel))
        return -1;
    sc->world_at[0] = n->line;
    sc->world_at[1] = n->col;
    if (resolve_path(sc->path, rel, sc->world, sizeof sc->world))
        return yaml_error(c, n, "'world' path is too long");
    if (!(n = yaml_get(root, "duration")))
        return yaml_error(c, root, "missing 'duration' (s)");
    if (sim_number_in(c, n, "duration", 1e-6, 1e7, &sc->duration))
        return -1;
    if ((n = yaml_get(root, "seed"))) {
        long seed;
        if (yaml_int(c, n, "seed", 0, LONG_MAX, &seed))
            return -1;
        sc->seed = (uint64_t)seed;
    }
    if ((n = yaml_get(root, "physics")) && parse_rate(c, n, "physics", &sc->physics_rate))
        return -1;
    if (sc->physics_rate < 100 && yaml_get(root, "physics"))
        return yaml_error(c, yaml_get(root, "physics"), "physics 'rate' must be at least 100 Hz");
    if ((n = yaml_get(root, "log")) && parse_rate(c, n, "log", &sc->log_rate))
        return -1;
    if ((n = yaml_get(root, "frames")) && parse_frames(c, n, sc))
        return -1;
    if ((n = yaml_get(root, "sensors")) && parse_sensors(c, n, sc))
        return -1;
    if ((n = yaml_get(root, "modules")) && sim_scenario_parse_modules(c, n, sc))
        return -1;
    if ((n = yaml_get(root, "robots"))) {
        if (yaml_expect_map(c, n, "robots"))
            return -1;
        sc->robots = calloc((size_t)(n->n ? n->n : 1), sizeof *sc->robots);
        if (!sc->robots)
            return yaml_error(c, n, "out of memory");
        for (int k = 0; k < n->n; k++) {
            sim_robot_script *r = &sc->robots[sc->nrobots++];
            /* Keys are unique (yaml_doc): so are the robots. */
            if (parse_robot(c, sc->path, n->key[k], n->item[k], r))
                return -1;
        }
    }
    if ((n = yaml_get(root, "faults")) && sim_scenario_parse_faults(c, n, sc))
        return -1;
    return 0;
}

static void scenario_defaults(sim_scenario *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->seed = 1;
    sc->physics_rate = 1000;
    sc->log_rate = 50;
    sc->sensors_log = true;
    sc->frames.rate = 10;
    sc->frames.width = 640;
    sc->frames.height = 480;
    snprintf(sc->frames.view, sizeof sc->frames.view, "top");
    snprintf(sc->frames.gl, sizeof sc->frames.gl, "osmesa");
}

int sim_scenario_from_doc(yaml_doc *doc, const char *path, sim_scenario *out)
{
    sim_scenario sc;
    scenario_defaults(&sc);
    if (snprintf(sc.path, sizeof sc.path, "%s", path) >= (int)sizeof sc.path)
        return yaml_error(doc, NULL, "path too long (at most %d characters)", WORLD_PATH_MAX - 1);
    int rc = doc->root ? parse_root(doc, doc->root, &sc)
                       : yaml_error(doc, NULL, "the scenario file is empty");
    if (rc) {
        sim_scenario_free(&sc);
        return -1;
    }
    *out = sc;
    return 0;
}

int sim_scenario_load(const char *path, sim_scenario *out, char *err, size_t errlen)
{
    yaml_doc doc;
    if (yaml_load_file(&doc, path, err, errlen))
        return -1;
    int rc = sim_scenario_from_doc(&doc, path, out);
    yaml_doc_free(&doc);
    return rc;
}

/* The sensors of a robot's script conditions: a range sensor or a laser of its type. */
static int bind_conditions(const sim_scenario *sc, sim_robot_script *r, const world_db *w,
                           char *err, size_t errlen)
{
    const world_robot_type *t = &w->types[w->robots[r->robot].type];
    for (int i = 0; i < r->ncommands; i++) {
        sim_command *cmd = &r->commands[i];
        if (cmd->on != SIM_ON_SENSOR)
            continue;
        cmd->sensor_index = -1;
        for (int k = 0; k < t->nsensors && cmd->sensor_index < 0; k++)
            if (!strcmp(t->sensors[k].name, cmd->sensor))
                cmd->sensor_index = k;
        if (cmd->sensor_index < 0) {
            char names[1024] = "";
            size_t used = 0;
            for (int k = 0; k < t->nsensors && used < sizeof names; k++) {
                world_sensor_kind kind = t->sensors[k].kind;
                if (kind == WORLD_SENSOR_IDEAL || kind == WORLD_SENSOR_SONAR ||
                    kind == WORLD_SENSOR_LASER)
                    used += (size_t)snprintf(names + used, sizeof names - used, "%s%s",
                                             used ? ", " : "", t->sensors[k].name);
            }
            snprintf(err, errlen, "%s:%d:%d: robot '%s' (type %s) has no sensor '%s' (its "
                     "range sensors and lasers: %s)", sc->path, cmd->sensor_at[0],
                     cmd->sensor_at[1], r->name, t->name, cmd->sensor, names[0] ? names : "none");
            return -1;
        }
        world_sensor_kind kind = t->sensors[cmd->sensor_index].kind;
        if (kind != WORLD_SENSOR_IDEAL && kind != WORLD_SENSOR_SONAR &&
            kind != WORLD_SENSOR_LASER) {
            snprintf(err, errlen, "%s:%d:%d: sensor '%s' of robot '%s' is a %s sensor: a "
                     "condition reads a range (ideal, sonar) or a laser's shortest beam",
                     sc->path, cmd->sensor_at[0], cmd->sensor_at[1], cmd->sensor, r->name,
                     world_sensor_kind_name(kind));
            return -1;
        }
    }
    return 0;
}

int sim_scenario_load_world(const sim_scenario *sc, world_db *w, char *err, size_t errlen)
{
    /* A world that is not there is the scenario's error, at its `world:` line. */
    struct stat st;
    if (stat(sc->world, &st) || access(sc->world, R_OK)) {
        snprintf(err, errlen, "%s:%d:%d: cannot read the world file %s: %s", sc->path,
                 sc->world_at[0], sc->world_at[1], sc->world, strerror(errno));
        return -1;
    }
    if (world_load(sc->world, w, err, errlen) == 0)
        return 0;
    size_t used = strlen(err);
    if (used + 1 < errlen)
        snprintf(err + used, errlen - used, " (world of the scenario at %s:%d:%d)", sc->path,
                 sc->world_at[0], sc->world_at[1]);
    return -1;
}

/*
 * Every robot of w as the plant and its virtual cart will take it, with the
 * scenario's overrides (sc may be NULL: none): the message at the robot's
 * `plant:` when it has overrides, else at its type's chassis.
 */
static int check_robots(const sim_scenario *sc, const world_db *w, char *err, size_t errlen)
{
    char why[1024];
    for (int i = 0; i < w->nrobots; i++) {
        const world_robot *rb = &w->robots[i];
        const world_robot_type *t = &w->types[rb->type];
        const sim_robot_script *r = NULL;
        for (int k = 0; sc && k < sc->nrobots && !r; k++)
            if (sc->robots[k].robot == i)
                r = &sc->robots[k];
        if (plant_check_type(t, r ? &r->plant : NULL, rb->name, why, sizeof why)) {
            if (r && r->plant_at[0])
                snprintf(err, errlen, "%s:%d:%d: plant: %s", sc->path, r->plant_at[0],
                         r->plant_at[1], why);
            else
                snprintf(err, errlen, "%s:%d:%d: %s (robot type '%s')",
                         t->path[0] ? t->path : w->path, t->chassis_at[0] ? t->chassis_at[0] : 1,
                         t->chassis_at[0] ? t->chassis_at[1] : 1, why, t->name);
            return -1;
        }
        vcart_def d;
        sim_vcart_def_from_type(&d, t);
        if (vcart_check_def(&d, why, sizeof why)) {
            snprintf(err, errlen, "%s:1:1: robot type '%s': its virtual cart refuses the "
                     "control model: %s", t->path[0] ? t->path : w->path, t->name, why);
            return -1;
        }
    }
    return 0;
}

int sim_world_check(const world_db *w, char *err, size_t errlen)
{
    return check_robots(NULL, w, err, errlen);
}

/* Each script command against the limits of the robot's virtual cart. */
static int bind_commands(const sim_scenario *sc, const sim_robot_script *r, const world_db *w,
                         char *err, size_t errlen)
{
    const world_robot_type *t = &w->types[w->robots[r->robot].type];
    vcart_def d;
    sim_vcart_def_from_type(&d, t);
    char why[512];
    for (int i = 0; i < r->ncommands; i++) {
        const sim_command *c = &r->commands[i];
        int rc = VCART_OK;
        if (c->kind == SIM_CMD_BICYCLE) {
            vcart_bicycle_segment seg = {.length = c->length, .velocity = c->velocity,
                                         .acceleration = c->acceleration,
                                         .curvature = c->curvature,
                                         .curvature_rate = c->curvature_rate};
            rc = vcart_check_bicycle(&d, &seg, why, sizeof why);
        } else if (c->kind == SIM_CMD_WHEELCHAIR) {
            vcart_wheelchair_segment seg = {.length = c->length, .angle = c->angle,
                                            .velocity = c->velocity,
                                            .acceleration = c->acceleration,
                                            .turn_rate = c->turn_rate,
                                            .turn_acceleration = c->turn_accel};
            rc = vcart_check_wheelchair(&d, &seg, why, sizeof why);
        }
        if (rc == VCART_E_INVALID) {
            snprintf(err, errlen, "%s:%d:%d: robot '%s' (type %s): its virtual cart refuses "
                     "this step: %s", sc->path, c->line, c->col, r->name, t->name, why);
            return -1;
        }
    }
    return 0;
}

int sim_scenario_bind(sim_scenario *sc, const world_db *w, char *err, size_t errlen)
{
    for (int i = 0; i < sc->nrobots; i++) {
        sim_robot_script *r = &sc->robots[i];
        r->robot = world_find_robot(w, r->name);
        if (r->robot < 0) {
            snprintf(err, errlen, "%s:%d:%d: robot '%s' is not in the world %s", sc->path,
                     r->line, r->col, r->name, sc->world);
            return -1;
        }
    }
    for (int i = 0; i < sc->nrobots; i++)
        if (bind_conditions(sc, &sc->robots[i], w, err, errlen) ||
            bind_commands(sc, &sc->robots[i], w, err, errlen))
            return -1;
    if (check_robots(sc, w, err, errlen) || sim_scenario_bind_modules(sc, w, err, errlen) ||
        sim_scenario_bind_faults(sc, w, err, errlen))
        return -1;
    if (sc->frames.robot[0] && world_find_robot(w, sc->frames.robot) < 0) {
        snprintf(err, errlen, "%s:%d:%d: frames: robot '%s' is not in the world %s", sc->path,
                 sc->frames.robot_at[0], sc->frames.robot_at[1], sc->frames.robot, sc->world);
        return -1;
    }
    /* A name of frames.sensors that matches no sensor of any robot is a typo. */
    for (int i = 0; i < sc->frames.nsensor_patterns; i++) {
        const char *p = sc->frames.sensor_patterns[i];
        bool found = false;
        for (int t = 0; t < w->ntypes && !found; t++)
            for (int k = 0; k < w->types[t].nsensors && !found; k++)
                found = fnmatch(p, w->types[t].sensors[k].name, 0) == 0;
        if (!found) {
            snprintf(err, errlen, "%s:%d:%d: frames: sensors: '%s' matches no sensor of any robot "
                     "of the world %s", sc->path, sc->frames.sensor_patterns_at[i][0],
                     sc->frames.sensor_patterns_at[i][1], p, sc->world);
            return -1;
        }
    }
    for (int i = 0; i < sc->nsensor_filter; i++) {
        char robot[2 * WORLD_NAME_MAX];
        snprintf(robot, sizeof robot, "%s", sc->sensor_filter[i]);
        char *slash = strchr(robot, '/');
        *slash = '\0';
        int r = world_find_robot(w, robot);
        bool found = false;
        if (r >= 0) {
            const world_robot_type *t = &w->types[w->robots[r].type];
            for (int s = 0; s < t->nsensors; s++)
                found |= !strcmp(t->sensors[s].name, slash + 1);
        }
        if (!found) {
            snprintf(err, errlen, "%s:%d:%d: sensors: only: no sensor '%s' in the world %s",
                     sc->path, sc->sensor_filter_at[i][0], sc->sensor_filter_at[i][1],
                     sc->sensor_filter[i], sc->world);
            return -1;
        }
    }
    return 0;
}

void sim_scenario_free(sim_scenario *sc)
{
    for (int i = 0; i < sc->nrobots; i++) {
        sim_robot_script *r = &sc->robots[i];
        free(r->commands);
        for (int k = 0; r->plugins && k < r->nplugins; k++)
            free_arg(&r->plugins[k].args);
        free(r->plugins);
    }
    free(sc->robots);
    sim_scenario_free_modules(sc);
    free(sc->faults);
    sc->faults = NULL;
    sc->nfaults = 0;
    free(sc->sensor_filter);
    free(sc->sensor_filter_at);
    sc->sensor_filter_at = NULL;
    sc->robots = NULL;
    sc->nrobots = 0;
    sc->sensor_filter = NULL;
    sc->nsensor_filter = 0;
}
