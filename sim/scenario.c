/*
 * scenario.c - loading scenario files (see docs/scenario.md for every field).
 */
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* A finite number within [lo, hi]. */
static int number_in(yaml_doc *c, const yaml_node *n, const char *field, double lo, double hi,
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
    OV(mass, 0.1, 10000, 1), OV(torque_constant, 1e-4, 10, 1),
    OV(emf_constant, 1e-4, 10, 1), OV(resistance, 1e-3, 1000, 1),
    OV(drive_static_friction, 0, 1000, 1), OV(drive_kinetic_friction, 0, 1000, 1),
    OV(steer_static_friction, 0, 1000, 1), OV(steer_kinetic_friction, 0, 1000, 1),
    OV(tyre_friction_scale, 0, 10, 1),
};
#define NOVERRIDES (sizeof override_fields / sizeof override_fields[0])

static int parse_plant(yaml_doc *c, yaml_node *m, plant_override *ov)
{
    if (yaml_expect_map(c, m, "plant"))
        return -1;
    for (int k = 0; k < m->n; k++) {
        const char *key = m->key[k]->text;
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
            return yaml_error(c, m->key[k], "unknown plant parameter '%s' (expected one of: %s)",
                              key ? key : "?", list);
        }
        double v = 0;
        if (number_in(c, m->item[k], f->key, f->lo, f->hi, &v))
            return -1;
        *(double *)((char *)ov + f->offset) = v * f->scale;
    }
    return 0;
}

static const char *const trigger_names[SIM_TRIGGERS] = {
    "time", "bumper", "following_error", "segment_complete", "limit", "invalid_command",
};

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

static int parse_command(yaml_doc *c, yaml_node *m, sim_command *cmd)
{
    static const char *const keys[] = {"at", "on", "reset", "bicycle", "wheelchair", "stop", NULL};
    if (yaml_expect_map(c, m, "script step") || yaml_check_keys(c, m, "a script step", keys))
        return -1;
    memset(cmd, 0, sizeof *cmd);
    cmd->line = m->line;
    yaml_node *at = yaml_get(m, "at"), *on = yaml_get(m, "on"), *n;
    if (!!at == !!on)
        return yaml_error(c, m, "a script step needs exactly one of 'at' (s) or 'on' (an event)");
    if (at) {
        if (number_in(c, at, "at", 0, 1e9, &cmd->at))
            return -1;
        cmd->on = SIM_ON_TIME;
    } else {
        char name[32];
        if (yaml_string(c, on, "on", name, sizeof name))
            return -1;
        cmd->on = SIM_TRIGGERS;
        for (int i = 1; i < SIM_TRIGGERS; i++)
            if (!strcmp(name, trigger_names[i]))
                cmd->on = (sim_trigger)i;
        if (cmd->on == SIM_TRIGGERS)
            return yaml_error(c, on, "unknown event '%s' for 'on' (expected bumper, following_error, "
                              "segment_complete, limit or invalid_command)", name);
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

static int parse_robot(yaml_doc *c, yaml_node *key, yaml_node *m, sim_robot_script *r)
{
    static const char *const keys[] = {"plant", "script", NULL};
    if (yaml_string(c, key, "robot name", r->name, sizeof r->name))
        return -1;
    r->line = key->line;
    r->col = key->col;
    r->robot = -1;
    r->plant = plant_override_none();
    if (yaml_expect_map(c, m, r->name) || yaml_check_keys(c, m, "a robot's scenario", keys))
        return -1;
    yaml_node *n;
    if ((n = yaml_get(m, "plant")) && parse_plant(c, n, &r->plant))
        return -1;
    if ((n = yaml_get(m, "script"))) {
        if (yaml_expect_seq(c, n, "script"))
            return -1;
        int count = n->n;
        r->commands = calloc((size_t)(count ? count : 1), sizeof *r->commands);
        if (!r->commands)
            return yaml_error(c, n, "out of memory");
        for (int i = 0; i < count; i++, r->ncommands++)
            if (parse_command(c, n->item[i], &r->commands[i]))
                return -1;
    }
    return 0;
}

static int parse_frames(yaml_doc *c, yaml_node *m, sim_scenario *sc)
{
    static const char *const keys[] = {"rate", "size", "view", "robot", "gl", "eye", "target",
                                       "video", "enabled", NULL};
    if (yaml_expect_map(c, m, "frames") || yaml_check_keys(c, m, "frames", keys))
        return -1;
    yaml_node *n;
    sc->frames.enabled = true;
    if ((n = yaml_get(m, "enabled")) && yaml_bool(c, n, "enabled", &sc->frames.enabled))
        return -1;
    if ((n = yaml_get(m, "rate")) && number_in(c, n, "rate", 1e-3, 1000, &sc->frames.rate))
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
    if ((n = yaml_get(m, "eye")) && yaml_numbers(c, n, "eye", 3, sc->frames.eye))
        return -1;
    if ((n = yaml_get(m, "target")) && yaml_numbers(c, n, "target", 3, sc->frames.target))
        return -1;
    if ((n = yaml_get(m, "video")) && yaml_bool(c, n, "video", &sc->frames.video))
        return -1;
    return 0;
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
    return n ? number_in(c, n, "rate", 1e-3, 1e5, rate) : 0;
}

static int parse_root(yaml_doc *c, yaml_node *root, sim_scenario *sc)
{
    static const char *const keys[] = {"world", "duration", "seed", "physics", "log", "frames",
                                       "sensors", "robots", NULL};
    if (yaml_expect_map(c, root, "the scenario") || yaml_check_keys(c, root, "the scenario", keys))
        return -1;
    yaml_node *n;
    char rel[WORLD_PATH_MAX];
    if (!(n = yaml_get(root, "world")))
        return yaml_error(c, root, "missing 'world' (path of the world file)");
    if (yaml_string(c, n, "world", rel, sizeof rel))
        return -1;
    if (resolve_path(sc->path, rel, sc->world, sizeof sc->world))
        return yaml_error(c, n, "'world' path is too long");
    if (!(n = yaml_get(root, "duration")))
        return yaml_error(c, root, "missing 'duration' (s)");
    if (number_in(c, n, "duration", 1e-6, 1e7, &sc->duration))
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
    if ((n = yaml_get(root, "robots"))) {
        if (yaml_expect_map(c, n, "robots"))
            return -1;
        sc->robots = calloc((size_t)(n->n ? n->n : 1), sizeof *sc->robots);
        if (!sc->robots)
            return yaml_error(c, n, "out of memory");
        for (int k = 0; k < n->n; k++) {
            sim_robot_script *r = &sc->robots[sc->nrobots++];
            if (parse_robot(c, n->key[k], n->item[k], r))
                return -1;
            for (int i = 0; i < sc->nrobots - 1; i++)
                if (!strcmp(sc->robots[i].name, r->name))
                    return yaml_error(c, n->key[k], "robot '%s' appears twice", r->name);
        }
    }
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

int sim_scenario_load(const char *path, sim_scenario *out, char *err, size_t errlen)
{
    sim_scenario sc;
    scenario_defaults(&sc);
    if (snprintf(sc.path, sizeof sc.path, "%s", path) >= (int)sizeof sc.path) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    yaml_doc doc;
    if (yaml_load_file(&doc, path, err, errlen))
        return -1;
    int rc = doc.root ? parse_root(&doc, doc.root, &sc)
                      : yaml_error(&doc, NULL, "the scenario file is empty");
    yaml_doc_free(&doc);
    if (rc) {
        sim_scenario_free(&sc);
        return -1;
    }
    *out = sc;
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
    if (sc->frames.robot[0] && world_find_robot(w, sc->frames.robot) < 0) {
        snprintf(err, errlen, "%s:%d:%d: frames: robot '%s' is not in the world %s", sc->path,
                 sc->frames.robot_at[0], sc->frames.robot_at[1], sc->frames.robot, sc->world);
        return -1;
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
    for (int i = 0; i < sc->nrobots; i++)
        free(sc->robots[i].commands);
    free(sc->robots);
    free(sc->sensor_filter);
    free(sc->sensor_filter_at);
    sc->sensor_filter_at = NULL;
    sc->robots = NULL;
    sc->nrobots = 0;
    sc->sensor_filter = NULL;
    sc->nsensor_filter = 0;
}
