/*
 * world_load_sensors.c - the sensors of a robot type: the "sensors" list and
 * the "sonar_ring" shorthand that expands into evenly spaced transducers.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "world_load_priv.h"

#define D(field) offsetof(world_sensor_def, field), 'd'
#define I(field) offsetof(world_sensor_def, field), 'i'
#define END {NULL, 0, 0, 0, 0, false, 0}
#define FRAME WORLD_FRAME_MAX
#define RANGE_MAX WORLD_COORD_MAX /* m, the farthest a ray is followed */

/* The ranges of docs/worlds.md: what the sensors and Embree handle. */
static const yaml_field ideal_fields[] = {
    {"min_range", D(u.laser.min_range), 0, RANGE_MAX, false, 1},
    {"max_range", D(u.laser.max_range), 0, RANGE_MAX, true, 1},
    END,
};

static const yaml_field laser_fields[] = {
    {"fov", D(u.laser.fov), 0, 360, true, WORLD_DEG},
    {"beams", I(u.laser.beams), 1, 100000, false, 1},
    {"min_range", D(u.laser.min_range), 0, RANGE_MAX, false, 1},
    {"max_range", D(u.laser.max_range), 0, RANGE_MAX, true, 1},
    {"range_noise", D(u.laser.range_noise), 0, 100, false, 1},
    {"intensity_threshold", D(u.laser.intensity_threshold), 0, 1e6, false, 1},
    END,
};

/* Sonar parameters, also accepted in a ring's "params" (group excepted). */
static const yaml_field sonar_fields[] = {
    {"frequency", D(u.sonar.frequency), 1000, 1e6, false, 1},
    {"radius", D(u.sonar.radius), 1e-4, 1, false, 1},
    {"min_range", D(u.sonar.min_range), 0, 1000, false, 1},
    {"max_range", D(u.sonar.max_range), 0, 1000, true, 1},
    {"threshold", D(u.sonar.threshold), -300, 300, false, 1},
    {"rays", I(u.sonar.rays), 1, 100000, false, 1},
    {"max_reflections", I(u.sonar.max_reflections), 1, 8, false, 1},
    {"temperature", D(u.sonar.temperature), -50, 60, false, 1},
    {"humidity", D(u.sonar.humidity), 0, 1, false, 1},
    {"absorption", D(u.sonar.absorption), -1000, 1000, false, 1},
    {"speed_of_sound", D(u.sonar.speed_of_sound), -10000, 10000, false, 1},
    {"tof_noise", D(u.sonar.tof_noise), 0, 1, false, 1},
    {"threshold_noise", D(u.sonar.threshold_noise), 0, 100, false, 1},
    {"group", I(u.sonar.group), 0, 1000, false, 1},
    END,
};

static const yaml_field collision_fields[] = {
    {"margin", D(u.collision.margin), 0, 10, false, 1},
    END,
};

static const yaml_field gridline_fields[] = {
    {"width", D(u.gridline.width), 1e-4, 10, false, 1},
    END,
};

static const yaml_field transponder_fields[] = {
    {"radius", D(u.transponder.radius), 1e-4, 100, false, 1},
    END,
};

static const yaml_field *const kind_fields[WORLD_SENSOR_KINDS] = {
    [WORLD_SENSOR_IDEAL] = ideal_fields,         [WORLD_SENSOR_LASER] = laser_fields,
    [WORLD_SENSOR_SONAR] = sonar_fields,         [WORLD_SENSOR_COLLISION] = collision_fields,
    [WORLD_SENSOR_GRIDLINE] = gridline_fields,   [WORLD_SENSOR_TRANSPONDER] = transponder_fields,
};

/* Keys every sensor takes besides its kind's own. */
static const char *const common_keys[] = {"name", "type", "pose", "pitch", "rate", NULL};
static const char *const collision_keys[] = {"name", "type", "pose", "pitch", "rate",
                                             "zone", NULL};

/* The sensors read so far: their names, and room in t->sensors. */
typedef struct sensor_list {
    yaml_names names; /* name -> line where it was given */
    int cap;
} sensor_list;

static int add_sensor(yaml_doc *doc, const yaml_node *at, world_robot_type *t,
                      sensor_list *list, const world_sensor_def *d)
{
    int first = yaml_names_add(&list->names, d->name, at->line);
    if (first == -2)
        return yaml_error(doc, at, "out of memory");
    if (first >= 0)
        return yaml_error(doc, at, "duplicate sensor name '%s' in robot type '%s' (first at "
                          "line %d)", d->name, t->name, first);
    if (t->nsensors == list->cap) {
        int cap = list->cap ? 2 * list->cap : 16;
        world_sensor_def *s = realloc(t->sensors, sizeof *s * (size_t)cap);
        if (!s)
            return yaml_error(doc, at, "out of memory");
        t->sensors = s;
        list->cap = cap;
    }
    t->sensors[t->nsensors++] = *d;
    return 0;
}

/* Range sensors must see something: min_range below max_range. */
static int check_ranges(yaml_doc *doc, const yaml_node *m, const world_sensor_def *d)
{
    double lo, hi;
    if (d->kind == WORLD_SENSOR_SONAR) {
        lo = d->u.sonar.min_range;
        hi = d->u.sonar.max_range;
    } else if (d->kind == WORLD_SENSOR_LASER || d->kind == WORLD_SENSOR_IDEAL) {
        lo = d->u.laser.min_range;
        hi = d->u.laser.max_range;
    } else {
        return 0;
    }
    if (!(lo < hi)) {
        const yaml_node *n = yaml_get(m, "max_range") ? yaml_get(m, "max_range") : m;
        return yaml_error(doc, n, "sensor '%s': min_range (%g m) must be below max_range "
                          "(%g m)", d->name, lo, hi);
    }
    /* A speed of sound of its own must be one air or water could have. */
    double c = d->u.sonar.speed_of_sound;
    if (d->kind == WORLD_SENSOR_SONAR && c > 0.0 && c < 100.0)
        return yaml_error(doc, yaml_get(m, "speed_of_sound") ? yaml_get(m, "speed_of_sound") : m,
                          "sensor '%s': 'speed_of_sound' %g m/s must be 0 or less (from the "
                          "temperature) or from 100 to 10000 m/s", d->name, c);
    return 0;
}

static int read_zone(yaml_doc *doc, const yaml_node *n, world_zone *out)
{
    static const char *const names[WORLD_ZONES] = {"front", "rear", "left", "right"};
    if (n->kind == YAML_SCALAR)
        for (int z = 0; z < WORLD_ZONES; z++)
            if (!strcmp(n->text, names[z])) {
                *out = (world_zone)z;
                return 0;
            }
    return yaml_error(doc, n, "'zone' must be front, rear, left or right, got %s",
                      n->kind == YAML_SCALAR ? n->text : "a collection");
}

static int read_sensor(yaml_doc *doc, const yaml_node *m, world_robot_type *t,
                       sensor_list *list)
{
    if (yaml_expect_map(doc, m, "sensor"))
        return -1;
    const yaml_node *type = yaml_get(m, "type"), *name = yaml_get(m, "name");
    if (!name)
        return yaml_error(doc, m, "sensor: missing required field 'name'");
    if (!type)
        return yaml_error(doc, m, "sensor: missing required field 'type' "
                                  "(ideal, laser, sonar, collision, gridline or transponder)");
    int kind = -1;
    if (type->kind == YAML_SCALAR)
        for (int k = 0; k < WORLD_SENSOR_KINDS; k++)
            if (!strcmp(type->text, world_sensor_kind_name((world_sensor_kind)k)))
                kind = k;
    if (kind < 0)
        return yaml_error(doc, type, "unknown sensor 'type' %s (expected ideal, laser, sonar, "
                                     "collision, gridline or transponder)",
                          type->kind == YAML_SCALAR ? type->text : "(not a name)");
    world_sensor_def d;
    world_sensor_default(&d, (world_sensor_kind)kind);
    if (yaml_string(doc, name, "name", d.name, sizeof d.name))
        return -1;
    char what[WORLD_NAME_MAX + 32];
    snprintf(what, sizeof what, "%s sensor '%s'", type->text, d.name);
    const char *const *extra = kind == WORLD_SENSOR_COLLISION ? collision_keys : common_keys;
    if (yaml_read_fields(doc, m, what, kind_fields[kind], &d, extra) ||
        yaml_opt_number(doc, m, "pitch", -90, 90, false, WORLD_DEG, &d.pitch) ||
        yaml_opt_number(doc, m, "rate", WORLD_RATE_MIN, WORLD_RATE_MAX, false, 1, &d.rate))
        return -1;
    const yaml_node *n;
    if ((n = yaml_get(m, "pose"))) {
        double pose[4];
        static const double lo[4] = {-FRAME, -FRAME, 0, -360}, hi[4] = {FRAME, FRAME, FRAME, 360};
        static const char *const names[4] = {"x", "y", "z (the mount's height)", "yaw"};
        if (yaml_numbers_within(doc, n, "pose", 4, lo, hi, names, pose))
            return -1;
        d.x = pose[0];
        d.y = pose[1];
        d.z = pose[2];
        d.yaw = pose[3] * WORLD_DEG;
    }
    if (kind == WORLD_SENSOR_COLLISION && (n = yaml_get(m, "zone")) &&
        read_zone(doc, n, &d.u.collision.zone))
        return -1;
    if (check_ranges(doc, m, &d))
        return -1;
    return add_sensor(doc, name, t, list, &d);
}

/* Distance along the ray c + s (cos a, sin a) to the outline, or -1 if none. */
static double ray_to_outline(const world_polygon *p, world_vec2 c, double a)
{
    double dx = cos(a), dy = sin(a), best = -1.0;
    for (int i = 0; i < p->n; i++) {
        world_vec2 u = p->v[i], w = p->v[(i + 1) % p->n];
        double ex = w.x - u.x, ey = w.y - u.y;
        double den = dx * ey - dy * ex;
        if (den == 0.0)
            continue;
        double s = ((u.x - c.x) * ey - (u.y - c.y) * ex) / den;
        double r = ((u.x - c.x) * dy - (u.y - c.y) * dx) / den;
        if (s > 0.0 && r >= 0.0 && r <= 1.0 && (best < 0.0 || s < best))
            best = s;
    }
    return best;
}

/* Expands one ring into count sonar sensors (see docs/worlds.md). */
static int read_ring(yaml_doc *doc, const yaml_node *m, world_robot_type *t,
                     sensor_list *list)
{
    static const char *const keys[] = {"name", "count", "centre", "radius", "z", "yaw",
                                       "groups", "rate", "pitch", "params", NULL};
    if (yaml_expect_map(doc, m, "sonar_ring") || yaml_check_keys(doc, m, "sonar_ring", keys))
        return -1;
    char prefix[WORLD_NAME_MAX] = "sonar";
    const yaml_node *n;
    if ((n = yaml_get(m, "name")) && yaml_string(doc, n, "name", prefix, sizeof prefix - 4))
        return -1;
    if (!(n = yaml_get(m, "count")))
        return yaml_error(doc, m, "sonar_ring: missing required field 'count'");
    int count = 0, groups = 1;
    double z = 0.0, yaw0 = 0.0, radius = NAN;
    if (yaml_opt_int(doc, m, "count", 1, 999, &count) ||
        yaml_opt_int(doc, m, "groups", 1, count, &groups) ||
        yaml_opt_number(doc, m, "z", 0, FRAME, false, 1, &z) ||
        yaml_opt_number(doc, m, "yaw", -360, 360, false, WORLD_DEG, &yaw0) ||
        yaml_opt_number(doc, m, "radius", 0, FRAME, true, 1, &radius))
        return -1;
    /* Default centre: the middle of the shape's bounding box. */
    world_vec2 lo = t->shape.v[0], hi = t->shape.v[0];
    for (int i = 1; i < t->shape.n; i++) {
        lo.x = fmin(lo.x, t->shape.v[i].x);
        lo.y = fmin(lo.y, t->shape.v[i].y);
        hi.x = fmax(hi.x, t->shape.v[i].x);
        hi.y = fmax(hi.y, t->shape.v[i].y);
    }
    world_vec2 c = {0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y)};
    if ((n = yaml_get(m, "centre"))) {
        double xy[2];
        static const double lo[2] = {-FRAME, -FRAME}, hi[2] = {FRAME, FRAME};
        static const char *const names[2] = {"x", "y"};
        if (yaml_numbers_within(doc, n, "centre", 2, lo, hi, names, xy))
            return -1;
        c = (world_vec2){xy[0], xy[1]};
    }
    if (isnan(radius) && !world_polygon_contains(t->shape.v, t->shape.n, c.x, c.y))
        return yaml_error(doc, m, "sonar_ring: without 'radius' the transducers sit on the "
                                  "shape outline, so 'centre' (%g, %g) must lie inside the shape",
                          c.x, c.y);
    world_sensor_def base;
    world_sensor_default(&base, WORLD_SENSOR_SONAR);
    if (yaml_opt_number(doc, m, "rate", WORLD_RATE_MIN, WORLD_RATE_MAX, false, 1, &base.rate) ||
        yaml_opt_number(doc, m, "pitch", -90, 90, false, WORLD_DEG, &base.pitch))
        return -1;
    if ((n = yaml_get(m, "params"))) {
        if (yaml_read_fields(doc, n, "sonar_ring params", sonar_fields, &base, NULL))
            return -1;
        if (yaml_get(n, "group"))
            return yaml_error(doc, yaml_get(n, "group"),
                              "sonar_ring params: 'group' is set per transducer by 'groups'");
        if (check_ranges(doc, n, &base))
            return -1;
    }
    for (int i = 0; i < count; i++) {
        world_sensor_def d = base;
        double a = yaw0 + 2.0 * M_PI * i / count;
        double r = isnan(radius) ? ray_to_outline(&t->shape, c, a) : radius;
        char num[8];
        snprintf(num, sizeof num, "%d", i % 1000);
        size_t np = strlen(prefix), nn = strlen(num);
        memcpy(d.name, prefix, np);
        memcpy(d.name + np, num, nn + 1); /* prefix <= 59 chars, count <= 999 */
        d.x = c.x + r * cos(a);
        d.y = c.y + r * sin(a);
        d.z = z;
        d.yaw = a;
        d.u.sonar.group = i % groups;
        if (add_sensor(doc, m, t, list, &d))
            return -1;
    }
    return 0;
}

static int read_all(yaml_doc *doc, const yaml_node *root, world_robot_type *t,
                    sensor_list *sl)
{
    const yaml_node *list = yaml_get(root, "sensors"), *ring = yaml_get(root, "sonar_ring");
    for (int i = 0; i < t->nsensors; i++)
        if (yaml_names_add(&sl->names, t->sensors[i].name, 0) == -2)
            return yaml_error(doc, root, "out of memory");
    sl->cap = t->nsensors;
    if (list && !yaml_is_null(list)) {
        if (yaml_expect_seq(doc, list, "sensors"))
            return -1;
        for (int i = 0; i < list->n; i++)
            if (read_sensor(doc, list->item[i], t, sl))
                return -1;
    }
    if (!ring)
        return 0;
    /* One ring as a mapping, or several as a list of them. */
    if (ring->kind != YAML_SEQ)
        return read_ring(doc, ring, t, sl);
    for (int i = 0; i < ring->n; i++)
        if (read_ring(doc, ring->item[i], t, sl))
            return -1;
    return 0;
}

int world_load_sensors(yaml_doc *doc, const yaml_node *root, world_robot_type *t)
{
    sensor_list sl = {.cap = 0};
    int rc = read_all(doc, root, t, &sl);
    yaml_names_free(&sl.names);
    return rc;
}
