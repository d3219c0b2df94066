/*
 * world.c - defaults of robot types and sensors, finders, and freeing.
 *
 * world_robot_type_default() is the MARIE cart of worlds/robots/marie.yaml
 * (without its sensors); every field a robot-type file leaves out keeps the
 * value given here. Every number of the MARIE cart lives only here: the
 * plant's, the PID tuning of the PMC, and the control model and limits the
 * virtual cart is given (sim_vcart_def_from_type(), docs/vcart.md).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "world.h"

/* Names of the sensor kinds as written in robot-type files. */
static const char *const kind_names[WORLD_SENSOR_KINDS] = {
    [WORLD_SENSOR_IDEAL] = "ideal",         [WORLD_SENSOR_LASER] = "laser",
    [WORLD_SENSOR_SONAR] = "sonar",         [WORLD_SENSOR_COLLISION] = "collision",
    [WORLD_SENSOR_GRIDLINE] = "gridline",   [WORLD_SENSOR_TRANSPONDER] = "transponder",
};

const char *world_sensor_kind_name(world_sensor_kind k)
{
    if ((int)k < 0 || k >= WORLD_SENSOR_KINDS)
        return "unknown";
    return kind_names[k];
}

/* Drive motor of each rear wheel: frictions are at the wheel (output shaft). */
static world_motor_def drive_motor_default(void)
{
    return (world_motor_def){
        .resistance = 1.2,
        .inductance = 0.5e-3,
        .torque_constant = 0.06,
        .emf_constant = 0.06,
        .rotor_inertia = 1e-5,
        .gear_ratio = 16.0,
        .gear_efficiency = 0.85,
        .supply_voltage = 24.0,
        .static_friction = 0.8,
        .kinetic_friction = 0.5,
        .viscous_friction = 0.01,
        .encoder_ticks = 2000,
    };
}

/* Steering motor: frictions are at the driven knuckle. */
static world_motor_def steer_motor_default(void)
{
    return (world_motor_def){
        .resistance = 2.0,
        .inductance = 1e-3,
        .torque_constant = 0.04,
        .emf_constant = 0.04,
        .rotor_inertia = 5e-6,
        .gear_ratio = 60.0,
        .gear_efficiency = 0.7,
        .supply_voltage = 24.0,
        .static_friction = 1.0,
        .kinetic_friction = 0.6,
        .viscous_friction = 0.05,
        .encoder_ticks = 2000,
    };
}

void world_robot_type_default(world_robot_type *t)
{
    memset(t, 0, sizeof *t);
    snprintf(t->name, sizeof t->name, "marie");

    /* Chassis outline: 1.0 m x 0.6 m, from 0.2 m behind the rear axle. */
    static const world_vec2 outline[4] = {
        {-0.2, -0.3}, {0.8, -0.3}, {0.8, 0.3}, {-0.2, 0.3}};
    t->shape.n = 4;
    t->shape.v = malloc(sizeof outline);
    if (!t->shape.v)
        abort(); /* out of memory on a 64-byte allocation: nothing to recover */
    memcpy(t->shape.v, outline, sizeof outline);
    t->shape_bottom = 0.08;
    t->shape_top = 0.5;

    const double wheelbase = 0.65, kingpin_track = 0.44;
    /* The ideal trapezoid: arms pointing at the rear axle centre. */
    const double arm_angle = atan((kingpin_track / 2.0) / wheelbase);
    t->chassis = (world_chassis_def){
        .wheelbase = wheelbase,
        .rear_track = 0.50,
        .kingpin_track = kingpin_track,
        .rear_left_wheel_radius = 0.10,
        .rear_right_wheel_radius = 0.10,
        .front_wheel_radius = 0.075,
        .wheel_width = 0.04,
        .rear_wheel_mass = 1.5,
        .front_wheel_mass = 0.6,
        .knuckle_offset = 0.03,
        .steer_arm_length = 0.07,
        .steer_arm_angle = arm_angle,
        .max_steer_angle = 45.0 * WORLD_DEG,
        .mass = 60.0,
        .com = {0.25, 0.0},
        .com_height = 0.25,
    };
    /* A rigid chassis (no travel) unless the type gives its bumper; the
       spring and damper of a foam band of 40 mm for a 66 kg cart, which
       stops a 1 m/s hit within 36 mm at under 3 g (docs/worlds.md). */
    t->bumper = (world_bumper_def){.travel = 0, .stiffness = 5e4, .damping = 700};
    t->drive_motor = drive_motor_default();
    t->steer_motor = steer_motor_default();

    /* PMC board: the one place where the default PID tuning is kept. */
    t->pmc.clock_hz = 8e6;
    t->pmc.dac_bits = 12;
    t->pmc.position_error_limit = 2000;
    t->pmc.pid[WORLD_AXIS_LEFT] = (world_pid_def){.kp = 160, .ki = 2, .kd = 200, .il = 1000, .ds = 4};
    t->pmc.pid[WORLD_AXIS_RIGHT] = t->pmc.pid[WORLD_AXIS_LEFT];
    t->pmc.pid[WORLD_AXIS_STEER] = (world_pid_def){.kp = 200, .ki = 1, .kd = 600, .il = 1000, .ds = 1};

    /* The control model starts as the nominal values of the plant. */
    t->model = (world_control_model_def){
        .wheelbase = wheelbase,
        .rear_track = t->chassis.rear_track,
        .kingpin_track = kingpin_track,
        .wheel_radius = 0.10,
        .steer_arm_length = t->chassis.steer_arm_length,
        .steer_arm_angle = arm_angle,
        .drive_gear_ratio = t->drive_motor.gear_ratio,
        .steer_gear_ratio = t->steer_motor.gear_ratio,
        .drive_encoder_ticks = t->drive_motor.encoder_ticks,
        .steer_encoder_ticks = t->steer_motor.encoder_ticks,
        .control_rate = 100.0,
        .max_speed = 1.5,
        .max_acceleration = 1.0,
        .max_curvature = tan(35.0 * WORLD_DEG) / wheelbase,
        .max_curvature_rate = 2.0,
        .max_steer_rate = 1.0,
        .following_error = 0.10,
    };
    t->nsensors = 0;
    t->sensors = NULL;
}

void world_sensor_default(world_sensor_def *d, world_sensor_kind kind)
{
    memset(d, 0, sizeof *d);
    d->kind = kind;
    snprintf(d->name, sizeof d->name, "%s", world_sensor_kind_name(kind));
    switch (kind) {
    case WORLD_SENSOR_IDEAL:
        /* One exact ray: the laser parameters with one beam and no noise. */
        d->rate = 10.0;
        d->u.laser = (world_laser_def){.fov = 0.0, .beams = 1, .min_range = 0.0,
                                     .max_range = 30.0, .range_noise = 0.0,
                                     .intensity_threshold = 0.0};
        break;
    case WORLD_SENSOR_LASER:
        d->rate = 10.0;
        d->u.laser = (world_laser_def){.fov = 180.0 * WORLD_DEG, .beams = 361,
                                     .min_range = 0.05, .max_range = 20.0,
                                     .range_noise = 0.01,
                                     .intensity_threshold = 1e-3};
        break;
    case WORLD_SENSOR_SONAR:
        /* Polaroid 6500 ranging module with its electrostatic transducer. */
        d->rate = 10.0;
        d->u.sonar = (world_sonar_def){.frequency = 49.4e3, .radius = 0.0192,
                                     .min_range = 0.15, .max_range = 10.7,
                                     .threshold = -60.0, .rays = 64,
                                     .max_reflections = 3, .temperature = 20.0,
                                     .humidity = 0.5, .absorption = -1.0,
                                     .speed_of_sound = -1.0, .tof_noise = 2e-5,
                                     .threshold_noise = 1.0, .group = 0};
        break;
    case WORLD_SENSOR_COLLISION:
        d->rate = 100.0;
        d->u.collision = (world_collision_def){.zone = WORLD_ZONE_FRONT, .margin = 0.0};
        break;
    case WORLD_SENSOR_GRIDLINE:
        d->rate = 100.0;
        d->u.gridline = (world_gridline_def){.width = 0.1};
        break;
    case WORLD_SENSOR_TRANSPONDER:
        d->rate = 100.0;
        d->u.transponder = (world_transponder_def){.radius = 0.3};
        break;
    default:
        break;
    }
}

void world_robot_type_free(world_robot_type *t)
{
    if (!t)
        return;
    free(t->shape.v);
    free(t->sensors);
    t->shape.v = NULL;
    t->shape.n = 0;
    t->sensors = NULL;
    t->nsensors = 0;
}

void world_free(world_db *w)
{
    if (!w)
        return;
    free(w->materials);
    for (int i = 0; i < w->floor.nregions; i++)
        free(w->floor.regions[i].shape.v);
    free(w->floor.regions);
    free(w->floor.transponders);
    for (int i = 0; i < w->nobstacles; i++)
        free(w->obstacles[i].shape.v);
    free(w->obstacles);
    for (int i = 0; i < w->ntypes; i++)
        world_robot_type_free(&w->types[i]);
    free(w->types);
    free(w->robots);
    memset(w, 0, sizeof *w);
}

int world_find_material(const world_db *w, const char *name)
{
    for (int i = 0; i < w->nmaterials; i++)
        if (!strcmp(w->materials[i].name, name))
            return i;
    return -1;
}

int world_find_robot(const world_db *w, const char *name)
{
    for (int i = 0; i < w->nrobots; i++)
        if (!strcmp(w->robots[i].name, name))
            return i;
    return -1;
}

int world_find_type(const world_db *w, const char *name)
{
    for (int i = 0; i < w->ntypes; i++)
        if (!strcmp(w->types[i].name, name))
            return i;
    return -1;
}

void world_floor_region_boxes(const world_db *w, double (*box)[4])
{
    for (int i = 0; i < w->floor.nregions; i++) {
        const world_polygon *sh = &w->floor.regions[i].shape;
        box[i][0] = box[i][1] = INFINITY;
        box[i][2] = box[i][3] = -INFINITY;
        for (int k = 0; k < sh->n; k++) {
            box[i][0] = fmin(box[i][0], sh->v[k].x);
            box[i][1] = fmin(box[i][1], sh->v[k].y);
            box[i][2] = fmax(box[i][2], sh->v[k].x);
            box[i][3] = fmax(box[i][3], sh->v[k].y);
        }
    }
}

/* Beyond this (m, plus the same relative to the coordinate) outside a box the
   crossing test cannot answer true, whatever its rounding: nothing to test. */
#define BOX_MARGIN 1e-9

int world_floor_material_boxed(const world_db *w, const double (*box)[4], double x, double y)
{
    double mx = BOX_MARGIN * (1.0 + fabs(x)), my = BOX_MARGIN * (1.0 + fabs(y));
    for (int i = w->floor.nregions - 1; i >= 0; i--) {
        const double *b = box[i];
        if (x < b[0] - mx || x > b[2] + mx || y < b[1] - my || y > b[3] + my)
            continue;
        const world_region *r = &w->floor.regions[i];
        if (world_polygon_contains(r->shape.v, r->shape.n, x, y))
            return r->material;
    }
    return w->floor.material;
}

int world_floor_material_at(const world_db *w, double x, double y)
{
    for (int i = w->floor.nregions - 1; i >= 0; i--) {
        const world_region *r = &w->floor.regions[i];
        if (world_polygon_contains(r->shape.v, r->shape.n, x, y))
            return r->material;
    }
    return w->floor.material;
}
