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

#define D(type, field) offsetof(type, field), 'd'
#define I(type, field) offsetof(type, field), 'i'
#define DEG WORLD_DEG

/*
 * The ranges of docs/worlds.md: what the plant (ODE), the PMC board and the
 * virtual cart handle. A scenario's plant overrides have the same ranges.
 */
static const yaml_field chassis_fields[] = {
    {"wheelbase", D(world_chassis_def, wheelbase), 0.05, 10, false, 1},
    {"rear_track", D(world_chassis_def, rear_track), 0.05, 10, false, 1},
    {"kingpin_track", D(world_chassis_def, kingpin_track), 0.05, 10, false, 1},
    {"rear_left_wheel_radius", D(world_chassis_def, rear_left_wheel_radius), 0.01, 1, false, 1},
    {"rear_right_wheel_radius", D(world_chassis_def, rear_right_wheel_radius), 0.01, 1, false, 1},
    {"front_wheel_radius", D(world_chassis_def, front_wheel_radius), 0.01, 1, false, 1},
    {"wheel_width", D(world_chassis_def, wheel_width), 0.005, 1, false, 1},
    {"rear_wheel_mass", D(world_chassis_def, rear_wheel_mass), 0.01, 100, false, 1},
    {"front_wheel_mass", D(world_chassis_def, front_wheel_mass), 0.01, 100, false, 1},
    {"knuckle_offset", D(world_chassis_def, knuckle_offset), 0, 1, false, 1},
    {"steer_arm_length", D(world_chassis_def, steer_arm_length), 0.005, 1, false, 1},
    {"steer_arm_angle", D(world_chassis_def, steer_arm_angle), -89, 89, false, DEG},
    {"max_steer_angle", D(world_chassis_def, max_steer_angle), 0, 85, true, DEG},
    {"mass", D(world_chassis_def, mass), 0.1, 1000, false, 1},
    {"com_height", D(world_chassis_def, com_height), 0, 10, true, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static const yaml_field motor_fields[] = {
    {"resistance", D(world_motor_def, resistance), 1e-3, 1000, false, 1},
    {"inductance", D(world_motor_def, inductance), 1e-6, 1, false, 1},
    {"torque_constant", D(world_motor_def, torque_constant), 1e-4, 10, false, 1},
    {"emf_constant", D(world_motor_def, emf_constant), 1e-4, 10, false, 1},
    {"rotor_inertia", D(world_motor_def, rotor_inertia), 0, 1, false, 1},
    {"gear_ratio", D(world_motor_def, gear_ratio), 1, 10000, false, 1},
    {"gear_efficiency", D(world_motor_def, gear_efficiency), 0, 1, true, 1},
    {"supply_voltage", D(world_motor_def, supply_voltage), 0, 1000, true, 1},
    {"static_friction", D(world_motor_def, static_friction), 0, 1000, false, 1},
    {"kinetic_friction", D(world_motor_def, kinetic_friction), 0, 1000, false, 1},
    {"viscous_friction", D(world_motor_def, viscous_friction), 0, 1000, false, 1},
    {"encoder_ticks", I(world_motor_def, encoder_ticks), 1, 10000000, false, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static const yaml_field bumper_fields[] = {
    {"travel", D(world_bumper_def, travel), 0, 1, false, 1},
    {"stiffness", D(world_bumper_def, stiffness), 10, 1e8, false, 1},
    {"damping", D(world_bumper_def, damping), 0, 1e6, false, 1},
    {"switch_travel", D(world_bumper_def, switch_travel), 0, 1, false, 1},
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
    {"wheelbase", D(world_control_model_def, wheelbase), 0.05, 10, false, 1},
    {"rear_track", D(world_control_model_def, rear_track), 0.05, 10, false, 1},
    {"kingpin_track", D(world_control_model_def, kingpin_track), 0.05, 10, false, 1},
    {"wheel_radius", D(world_control_model_def, wheel_radius), 0.01, 1, false, 1},
    {"steer_arm_length", D(world_control_model_def, steer_arm_length), 0.005, 1, false, 1},
    {"steer_arm_angle", D(world_control_model_def, steer_arm_angle), -89, 89, false, DEG},
    {"drive_gear_ratio", D(world_control_model_def, drive_gear_ratio), 1, 10000, false, 1},
    {"steer_gear_ratio", D(world_control_model_def, steer_gear_ratio), 1, 10000, false, 1},
    {"drive_encoder_ticks", I(world_control_model_def, drive_encoder_ticks), 1, 10000000, false, 1},
    {"steer_encoder_ticks", I(world_control_model_def, steer_encoder_ticks), 1, 10000000, false, 1},
    {"control_rate", D(world_control_model_def, control_rate), 1, 10000, false, 1},
    {"max_speed", D(world_control_model_def, max_speed), 0, 20, true, 1},
    {"max_acceleration", D(world_control_model_def, max_acceleration), 0, 100, true, 1},
    {"max_curvature", D(world_control_model_def, max_curvature), 0, 100, true, 1},
    {"max_curvature_rate", D(world_control_model_def, max_curvature_rate), 0, 1000, true, 1},
    {"max_steer_rate", D(world_control_model_def, max_steer_rate), 0, 5000, true, DEG},
    {"following_error", D(world_control_model_def, following_error), 0, 10, true, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

/* The first of the nodes that exists (where a message about derived values points). */
static const yaml_node *first_of(const yaml_node *a, const yaml_node *b, const yaml_node *c)
{
    return a ? a : b ? b : c;
}

/* The first of n nodes that exists, else fallback. */
static const yaml_node *first_in(const yaml_node *const *nodes, int n, const yaml_node *fallback)
{
    for (int i = 0; i < n; i++)
        if (nodes[i])
            return nodes[i];
    return fallback;
}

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

static int read_bumper(yaml_doc *doc, const yaml_node *m, world_bumper_def *b)
{
    if (yaml_expect_map(doc, m, "bumper") ||
        yaml_read_fields(doc, m, "bumper", bumper_fields, b, NULL))
        return -1;
    /* The switch closes within the travel, or at first touch of a rigid chassis. */
    if (b->switch_travel > b->travel)
        return yaml_error(doc, m, "bumper: switch_travel (%g m) exceeds travel (%g m)",
                          b->switch_travel, b->travel);
    return 0;
}

static int read_chassis(yaml_doc *doc, const yaml_node *m, world_chassis_def *c)
{
    static const char *const extra[] = {"rear_wheel_radius", "com", NULL};
    /* rear_wheel_radius sets both rear wheels; the per-side keys refine it. */
    double r = NAN;
    if (yaml_expect_map(doc, m, "chassis") ||
        yaml_opt_number(doc, m, "rear_wheel_radius", 0.01, 1, false, 1, &r))
        return -1;
    if (!isnan(r))
        c->rear_left_wheel_radius = c->rear_right_wheel_radius = r;
    if (yaml_read_fields(doc, m, "chassis", chassis_fields, c, extra))
        return -1;
    const yaml_node *com = yaml_get(m, "com");
    double xy[2];
    if (com) {
        static const double lo[2] = {-WORLD_FRAME_MAX, -WORLD_FRAME_MAX},
                            hi[2] = {WORLD_FRAME_MAX, WORLD_FRAME_MAX};
        static const char *const names[2] = {"x", "y"};
        if (yaml_numbers_within(doc, com, "com", 2, lo, hi, names, xy))
            return -1;
        c->com = (world_vec2){xy[0], xy[1]};
    }
    return 0;
}

/*
 * What the ranges alone do not say: the centre of mass over the wheels
 * (else the cart tips over when it is put down), and room for the steering
 * linkage's tie rod between the arms.
 */
static int check_chassis(yaml_doc *doc, const yaml_node *m, const world_chassis_def *c)
{
    const yaml_node *com = yaml_get(m, "com");
    double half = 0.5 * fmin(c->rear_track, c->kingpin_track);
    if (!(c->com.x > 0.0 && c->com.x < c->wheelbase && fabs(c->com.y) < half))
        return yaml_error(doc, first_of(com, yaml_get(m, "wheelbase"), m),
                          "chassis: 'com' [%g, %g] m must lie over the wheels: x between the "
                          "axles (0 and wheelbase %g m, both excluded), |y| below half the "
                          "narrower track (%g m)", c->com.x, c->com.y, c->wheelbase, half);
    if (!(c->kingpin_track - 2.0 * c->steer_arm_length * sin(c->steer_arm_angle) > 0.0))
        return yaml_error(doc, first_of(yaml_get(m, "steer_arm_length"),
                                        yaml_get(m, "steer_arm_angle"), m),
                          "chassis: steering arms of %g m at %g deg meet before the kingpin "
                          "track of %g m: no room for a tie rod", c->steer_arm_length,
                          c->steer_arm_angle / DEG, c->kingpin_track);
    return 0;
}

static int read_pmc(yaml_doc *doc, const yaml_node *m, world_pmc_def *p)
{
    static const char *const keys[] = {"clock", "dac_bits", "position_error_limit", "pid", NULL};
    if (yaml_expect_map(doc, m, "pmc") || yaml_check_keys(doc, m, "pmc", keys) ||
        yaml_opt_number(doc, m, "clock", 1e6, 8e6, false, 1, &p->clock_hz))
        return -1;
    int bits = p->dac_bits, limit = p->position_error_limit;
    if (yaml_opt_int(doc, m, "dac_bits", 8, 12, &bits) ||
        yaml_opt_int(doc, m, "position_error_limit", 1, 32767, &limit))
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

/*
 * The control model against the board and itself: a control cycle at most
 * half the PMC's servo rate (clock / 2048), a tie rod between the model's
 * arms, the turning centre outside the kingpin track, and set-point speeds
 * the LM628's velocity register holds (at most 2^14 counts per servo
 * sample) with a margin: the outer rear wheel at max_speed on the tightest
 * turn, the driven knuckle at twice max_steer_rate.
 */
static int check_model(yaml_doc *doc, const yaml_node *root, const world_robot_type *t)
{
    const yaml_node *model = yaml_get(root, "model"), *pmc = yaml_get(root, "pmc"),
                    *chassis = yaml_get(root, "chassis");
    const world_control_model_def *c = &t->model;
    const double max_rate = t->pmc.clock_hz / 2048.0 / 2.0;
    if (c->control_rate > max_rate)
        return yaml_error(doc, first_of(yaml_get(model, "control_rate"), yaml_get(pmc, "clock"),
                                        model ? model : root),
                          "model: 'control_rate' %g Hz must be at most half the PMC's servo "
                          "rate, clock / 4096 = %g Hz", c->control_rate, max_rate);
    if (!(c->kingpin_track - 2.0 * c->steer_arm_length * sin(c->steer_arm_angle) > 0.0))
        return yaml_error(doc, first_of(yaml_get(model, "steer_arm_length"),
                                        yaml_get(model, "steer_arm_angle"),
                                        model ? model : chassis ? chassis : root),
                          "model: steering arms of %g m at %g deg meet before the kingpin "
                          "track of %g m: no room for a tie rod", c->steer_arm_length,
                          c->steer_arm_angle / DEG, c->kingpin_track);
    if (!(c->max_curvature * c->kingpin_track / 2.0 < 1.0))
        return yaml_error(doc, first_of(yaml_get(model, "max_curvature"),
                                        yaml_get(model, "kingpin_track"),
                                        model ? model : chassis ? chassis : root),
                          "model: 'max_curvature' %g 1/m puts the turning centre inside the "
                          "kingpin track of %g m: it must be below 2 / kingpin_track = %g 1/m",
                          c->max_curvature, c->kingpin_track, 2.0 / c->kingpin_track);
    const double reg = 16384.0 * t->pmc.clock_hz / 2048.0 / 2.0; /* counts/s, halved */
    const double drive = c->max_speed * (1.0 + c->max_curvature * c->rear_track / 2.0) *
                         c->drive_encoder_ticks * c->drive_gear_ratio /
                         (2.0 * M_PI * c->wheel_radius);
    const yaml_node *dm = yaml_get(root, "drive_motor"), *sm = yaml_get(root, "steer_motor");
    const yaml_node *drive_at[] = {yaml_get(model, "drive_encoder_ticks"),
                                   yaml_get(model, "drive_gear_ratio"),
                                   yaml_get(dm, "encoder_ticks"), yaml_get(dm, "gear_ratio"),
                                   yaml_get(model, "max_speed"), yaml_get(model, "wheel_radius")};
    const yaml_node *steer_at[] = {yaml_get(model, "steer_encoder_ticks"),
                                   yaml_get(model, "steer_gear_ratio"),
                                   yaml_get(sm, "encoder_ticks"), yaml_get(sm, "gear_ratio"),
                                   yaml_get(model, "max_steer_rate")};
    if (drive > reg)
        return yaml_error(doc, first_in(drive_at, 6, model ? model : root),
                          "model: the rear wheels' encoders would count %g ticks/s at "
                          "max_speed %g m/s (drive_encoder_ticks %d x drive_gear_ratio %g over "
                          "a %g m wheel): more than the PMC's velocity register holds with a "
                          "margin, %g ticks/s", drive, c->max_speed, c->drive_encoder_ticks,
                          c->drive_gear_ratio, c->wheel_radius, reg);
    const double steer = 2.0 * c->max_steer_rate * c->steer_encoder_ticks *
                         c->steer_gear_ratio / (2.0 * M_PI);
    if (steer > reg)
        return yaml_error(doc, first_in(steer_at, 5, model ? model : root),
                          "model: the steering encoder would count %g ticks/s at twice "
                          "max_steer_rate %g deg/s (steer_encoder_ticks %d x steer_gear_ratio "
                          "%g): more than the PMC's velocity register holds with a margin, "
                          "%g ticks/s", steer, c->max_steer_rate / DEG, c->steer_encoder_ticks,
                          c->steer_gear_ratio, reg);
    return 0;
}

/* Reads a whole robot-type document into t (already holding the defaults). */
static int read_type(yaml_doc *doc, const yaml_node *root, world_robot_type *t)
{
    static const char *const keys[] = {"name", "description", "shape", "shape_bottom",
                                       "shape_top", "chassis", "bumper", "drive_motor",
                                       "steer_motor", "pmc", "model", "sensors", "sonar_ring",
                                       NULL};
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
        if (world_yaml_polygon(doc, n, "shape", WORLD_FRAME_MAX, &shape))
            return -1;
        free(t->shape.v);
        t->shape = shape;
    }
    if (yaml_opt_number(doc, root, "shape_bottom", 0, WORLD_FRAME_MAX, false, 1,
                        &t->shape_bottom) ||
        yaml_opt_number(doc, root, "shape_top", 0, WORLD_FRAME_MAX, true, 1, &t->shape_top))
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
    if (check_chassis(doc, n ? n : root, &t->chassis))
        return -1;
    if (n) {
        t->chassis_at[0] = n->line;
        t->chassis_at[1] = n->col;
    }
    if ((n = yaml_get(root, "bumper")) && read_bumper(doc, n, &t->bumper))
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
    if (check_model(doc, root, t))
        return -1;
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
