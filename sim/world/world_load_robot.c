/*
 * world_load_robot.c - robot-type files: the cart's dimensions, motors, PMC
 * tuning, control model and sensors. A file starts from
 * world_robot_type_default() and overrides what it gives.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "world_load_priv.h"
#include "yaml_doc.h"

#define BIG HUGE_VAL
#define D(type, field) offsetof(type, field), 'd'
#define I(type, field) offsetof(type, field), 'i'

static const yaml_field chassis_fields[] = {
    {"wheelbase", D(world_chassis_def, wheelbase), 0, BIG, true, 1},
    {"rear_track", D(world_chassis_def, rear_track), 0, BIG, true, 1},
    {"kingpin_track", D(world_chassis_def, kingpin_track), 0, BIG, true, 1},
    {"rear_left_wheel_radius", D(world_chassis_def, rear_left_wheel_radius), 0, BIG, true, 1},
    {"rear_right_wheel_radius", D(world_chassis_def, rear_right_wheel_radius), 0, BIG, true, 1},
    {"front_wheel_radius", D(world_chassis_def, front_wheel_radius), 0, BIG, true, 1},
    {"wheel_width", D(world_chassis_def, wheel_width), 0, BIG, true, 1},
    {"rear_wheel_mass", D(world_chassis_def, rear_wheel_mass), 0, BIG, true, 1},
    {"front_wheel_mass", D(world_chassis_def, front_wheel_mass), 0, BIG, true, 1},
    {"knuckle_offset", D(world_chassis_def, knuckle_offset), 0, BIG, false, 1},
    {"steer_arm_length", D(world_chassis_def, steer_arm_length), 0, BIG, true, 1},
    {"steer_arm_angle", D(world_chassis_def, steer_arm_angle), -89, 89, false, WORLD_DEG},
    {"max_steer_angle", D(world_chassis_def, max_steer_angle), 0, 89, true, WORLD_DEG},
    {"mass", D(world_chassis_def, mass), 0, BIG, true, 1},
    {"com_height", D(world_chassis_def, com_height), 0, BIG, false, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static const yaml_field motor_fields[] = {
    {"resistance", D(world_motor_def, resistance), 0, BIG, true, 1},
    {"inductance", D(world_motor_def, inductance), 0, BIG, true, 1},
    {"torque_constant", D(world_motor_def, torque_constant), 0, BIG, true, 1},
    {"emf_constant", D(world_motor_def, emf_constant), 0, BIG, true, 1},
    {"rotor_inertia", D(world_motor_def, rotor_inertia), 0, BIG, false, 1},
    {"gear_ratio", D(world_motor_def, gear_ratio), 1, BIG, false, 1},
    {"gear_efficiency", D(world_motor_def, gear_efficiency), 0, 1, true, 1},
    {"supply_voltage", D(world_motor_def, supply_voltage), 0, BIG, true, 1},
    {"static_friction", D(world_motor_def, static_friction), 0, BIG, false, 1},
    {"kinetic_friction", D(world_motor_def, kinetic_friction), 0, BIG, false, 1},
    {"viscous_friction", D(world_motor_def, viscous_friction), 0, BIG, false, 1},
    {"encoder_ticks", I(world_motor_def, encoder_ticks), 1, 1 << 24, false, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static const yaml_field pid_fields[] = {
    {"kp", I(world_pid_def, kp), 0, 32767, false, 1},
    {"ki", I(world_pid_def, ki), 0, 32767, false, 1},
    {"kd", I(world_pid_def, kd), 0, 32767, false, 1},
    {"il", I(world_pid_def, il), 0, 32767, false, 1},
    {"ds", I(world_pid_def, ds), 1, 256, false, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static const yaml_field model_fields[] = {
    {"wheelbase", D(world_control_model_def, wheelbase), 0, BIG, true, 1},
    {"rear_track", D(world_control_model_def, rear_track), 0, BIG, true, 1},
    {"kingpin_track", D(world_control_model_def, kingpin_track), 0, BIG, true, 1},
    {"wheel_radius", D(world_control_model_def, wheel_radius), 0, BIG, true, 1},
    {"steer_arm_length", D(world_control_model_def, steer_arm_length), 0, BIG, true, 1},
    {"steer_arm_angle", D(world_control_model_def, steer_arm_angle), -89, 89, false, WORLD_DEG},
    {"drive_gear_ratio", D(world_control_model_def, drive_gear_ratio), 1, BIG, false, 1},
    {"steer_gear_ratio", D(world_control_model_def, steer_gear_ratio), 1, BIG, false, 1},
    {"drive_encoder_ticks", I(world_control_model_def, drive_encoder_ticks), 1, 1 << 24, false, 1},
    {"steer_encoder_ticks", I(world_control_model_def, steer_encoder_ticks), 1, 1 << 24, false, 1},
    {"control_rate", D(world_control_model_def, control_rate), 0, BIG, true, 1},
    {"max_speed", D(world_control_model_def, max_speed), 0, BIG, true, 1},
    {"max_acceleration", D(world_control_model_def, max_acceleration), 0, BIG, true, 1},
    {"max_curvature", D(world_control_model_def, max_curvature), 0, BIG, true, 1},
    {"max_curvature_rate", D(world_control_model_def, max_curvature_rate), 0, BIG, true, 1},
    {"max_steer_rate", D(world_control_model_def, max_steer_rate), 0, BIG, true, WORLD_DEG},
    {"following_error", D(world_control_model_def, following_error), 0, BIG, true, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static int read_motor(yaml_doc *doc, const yaml_node *m, const char *what, world_motor_def *d)
{
    if (yaml_read_fields(doc, m, what, motor_fields, d, NULL))
        return -1;
    /* Breakaway friction is never below the running friction. */
    if (d->kinetic_friction > d->static_friction)
        return yaml_error(doc, m,
                          "%s: kinetic_friction (%g N m) exceeds static_friction (%g N m)",
                          what, d->kinetic_friction, d->static_friction);
    return 0;
}

static int read_chassis(yaml_doc *doc, const yaml_node *m, world_chassis_def *c)
{
    static const char *const extra[] = {"rear_wheel_radius", "com", NULL};
    /* rear_wheel_radius sets both rear wheels; the per-side keys refine it. */
    double r = NAN;
    if (yaml_expect_map(doc, m, "chassis") ||
        yaml_opt_number(doc, m, "rear_wheel_radius", 0, BIG, true, 1, &r))
        return -1;
    if (!isnan(r))
        c->rear_left_wheel_radius = c->rear_right_wheel_radius = r;
    if (yaml_read_fields(doc, m, "chassis", chassis_fields, c, extra))
        return -1;
    const yaml_node *com = yaml_get(m, "com");
    double xy[2];
    if (com) {
        if (yaml_numbers(doc, com, "com", 2, xy))
            return -1;
        c->com = (world_vec2){xy[0], xy[1]};
    }
    return 0;
}

static int read_pmc(yaml_doc *doc, const yaml_node *m, world_pmc_def *p)
{
    static const char *const keys[] = {"clock", "dac_bits", "position_error_limit", "pid", NULL};
    if (yaml_expect_map(doc, m, "pmc") || yaml_check_keys(doc, m, "pmc", keys) ||
        yaml_opt_number(doc, m, "clock", 0, BIG, true, 1, &p->clock_hz))
        return -1;
    int bits = p->dac_bits, limit = p->position_error_limit;
    if (yaml_opt_int(doc, m, "dac_bits", 8, 12, &bits) ||
        yaml_opt_int(doc, m, "position_error_limit", 1, 0x7fffffff, &limit))
        return -1;
    if (bits != 8 && bits != 12)
        return yaml_error(doc, yaml_get(m, "dac_bits"),
                          "'dac_bits' must be 8 (LM628) or 12 (LM629), got %d", bits);
    p->dac_bits = bits;
    p->position_error_limit = limit;
    const yaml_node *pid = yaml_get(m, "pid");
    if (!pid)
        return 0;
    static const char *const axes[] = {"drive", "left", "right", "steer", NULL};
    if (yaml_expect_map(doc, pid, "pid") || yaml_check_keys(doc, pid, "pmc pid", axes))
        return -1;
    /* "drive" sets both wheels first; "left"/"right" then refine one side. */
    const yaml_node *n;
    if ((n = yaml_get(pid, "drive"))) {
        if (yaml_read_fields(doc, n, "pid drive", pid_fields, &p->pid[WORLD_AXIS_LEFT], NULL))
            return -1;
        p->pid[WORLD_AXIS_RIGHT] = p->pid[WORLD_AXIS_LEFT];
    }
    if ((n = yaml_get(pid, "left")) &&
        yaml_read_fields(doc, n, "pid left", pid_fields, &p->pid[WORLD_AXIS_LEFT], NULL))
        return -1;
    if ((n = yaml_get(pid, "right")) &&
        yaml_read_fields(doc, n, "pid right", pid_fields, &p->pid[WORLD_AXIS_RIGHT], NULL))
        return -1;
    if ((n = yaml_get(pid, "steer")) &&
        yaml_read_fields(doc, n, "pid steer", pid_fields, &p->pid[WORLD_AXIS_STEER], NULL))
        return -1;
    return 0;
}

/* Control-model fields a file leaves out follow the plant's nominal values. */
static void model_follow_plant(world_robot_type *t, const yaml_node *model)
{
    world_control_model_def *c = &t->model;
    const world_chassis_def *p = &t->chassis;
#define FOLLOW(key, value) if (!yaml_get(model, #key)) c->key = (value)
    FOLLOW(wheelbase, p->wheelbase);
    FOLLOW(rear_track, p->rear_track);
    FOLLOW(kingpin_track, p->kingpin_track);
    FOLLOW(wheel_radius, 0.5 * (p->rear_left_wheel_radius + p->rear_right_wheel_radius));
    FOLLOW(steer_arm_length, p->steer_arm_length);
    FOLLOW(steer_arm_angle, p->steer_arm_angle);
    FOLLOW(drive_gear_ratio, t->drive_motor.gear_ratio);
    FOLLOW(steer_gear_ratio, t->steer_motor.gear_ratio);
    FOLLOW(drive_encoder_ticks, t->drive_motor.encoder_ticks);
    FOLLOW(steer_encoder_ticks, t->steer_motor.encoder_ticks);
    /* 40 degrees of bicycle steering: inside the 45-degree knuckle stop. */
    FOLLOW(max_curvature, tan(35.0 * WORLD_DEG) / c->wheelbase);
#undef FOLLOW
}

/* Reads a whole robot-type document into t (already holding the defaults). */
static int read_type(yaml_doc *doc, const yaml_node *root, world_robot_type *t)
{
    static const char *const keys[] = {"name", "description", "shape", "shape_bottom",
                                       "shape_top", "chassis", "drive_motor", "steer_motor",
                                       "pmc", "model", "sensors", "sonar_ring", NULL};
    if (!root)
        return yaml_error(doc, NULL, "the robot-type file is empty");
    if (yaml_expect_map(doc, root, "robot type") ||
        yaml_check_keys(doc, root, "a robot type", keys))
        return -1;
    const yaml_node *n;
    if ((n = yaml_get(root, "name")) && yaml_string(doc, n, "name", t->name, sizeof t->name))
        return -1;
    if ((n = yaml_get(root, "description")) && n->kind != YAML_SCALAR)
        return yaml_error(doc, n, "'description' must be text");
    if ((n = yaml_get(root, "shape"))) {
        world_polygon shape;
        if (world_yaml_polygon(doc, n, "shape", &shape))
            return -1;
        free(t->shape.v);
        t->shape = shape;
    }
    if (yaml_opt_number(doc, root, "shape_bottom", 0, BIG, false, 1, &t->shape_bottom) ||
        yaml_opt_number(doc, root, "shape_top", 0, BIG, true, 1, &t->shape_top))
        return -1;
    if (!(t->shape_bottom < t->shape_top)) {
        n = yaml_get(root, "shape_top");
        if (!n)
            n = yaml_get(root, "shape_bottom");
        return yaml_error(doc, n, "'shape_bottom' (%g m) must be below 'shape_top' (%g m)",
                          t->shape_bottom, t->shape_top);
    }
    if ((n = yaml_get(root, "chassis")) && read_chassis(doc, n, &t->chassis))
        return -1;
    if ((n = yaml_get(root, "drive_motor")) && read_motor(doc, n, "drive_motor", &t->drive_motor))
        return -1;
    if ((n = yaml_get(root, "steer_motor")) && read_motor(doc, n, "steer_motor", &t->steer_motor))
        return -1;
    if ((n = yaml_get(root, "pmc")) && read_pmc(doc, n, &t->pmc))
        return -1;
    n = yaml_get(root, "model");
    if (n && yaml_read_fields(doc, n, "model", model_fields, &t->model, NULL))
        return -1;
    model_follow_plant(t, n);
    return world_load_sensors(doc, root, t);
}

/* The file name without directory and ".yaml", as a default type name. */
static void base_name(const char *path, char *out, size_t len)
{
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t n = strlen(b);
    if (n > 5 && !strcmp(b + n - 5, ".yaml"))
        n -= 5;
    if (n >= len)
        n = len - 1;
    memcpy(out, b, n);
    out[n] = '\0';
}

int world_robot_type_load(const char *path, world_robot_type *out, char *err, size_t errlen)
{
    yaml_doc doc;
    if (yaml_load_file(&doc, path, err, errlen))
        return -1;
    world_robot_type t;
    world_robot_type_default(&t);
    base_name(path, t.name, sizeof t.name);
    if (strlen(path) >= sizeof t.path) {
        yaml_error(&doc, NULL, "path too long");
        world_robot_type_free(&t);
        yaml_doc_free(&doc);
        return -1;
    }
    snprintf(t.path, sizeof t.path, "%s", path);
    int rc = read_type(&doc, doc.root, &t);
    yaml_doc_free(&doc);
    if (rc) {
        world_robot_type_free(&t);
        return -1;
    }
    *out = t;
    return 0;
}
