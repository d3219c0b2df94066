/*
 * robot_vcart.c - a virtual cart's definition from a robot type of the world
 * database: its control model, its PMC filters and the steering stop, on
 * top of the software's own settings (vcart_base_def()). It lives in the
 * composition layer so that the virtual cart knows nothing of the world
 * database; the numbers of the MARIE cart are the world's alone
 * (world_robot_type_default()).
 */
#include <assert.h>

#include "sim.h"

void sim_vcart_def_from_type(vcart_def *d, const struct world_robot_type *t)
{
    assert(d && t);
    *d = vcart_base_def();
    const world_control_model_def *m = &t->model;
    d->wheelbase = m->wheelbase;
    d->rear_track = m->rear_track;
    d->kingpin_track = m->kingpin_track;
    d->wheel_radius = m->wheel_radius;
    d->steer_arm_length = m->steer_arm_length;
    d->steer_arm_angle = m->steer_arm_angle;
    d->drive_gear_ratio = m->drive_gear_ratio;
    d->steer_gear_ratio = m->steer_gear_ratio;
    d->drive_encoder_ticks = m->drive_encoder_ticks;
    d->steer_encoder_ticks = m->steer_encoder_ticks;
    d->control_rate = m->control_rate;
    d->max_speed = m->max_speed;
    d->max_acceleration = m->max_acceleration;
    d->max_curvature = m->max_curvature;
    d->max_curvature_rate = m->max_curvature_rate;
    d->max_steer_rate = m->max_steer_rate;
    d->following_error = m->following_error;
    /* The stop is the cart's nominal design, known to its software as well. */
    d->max_knuckle_angle = t->chassis.max_steer_angle;
    /* The plant's axes are the board's: 0 left, 1 right, 2 steering. */
    d->axis[VCART_AXIS_LEFT] = WORLD_AXIS_LEFT;
    d->axis[VCART_AXIS_RIGHT] = WORLD_AXIS_RIGHT;
    d->axis[VCART_AXIS_STEER] = WORLD_AXIS_STEER;
    const double sample = PMC_SIM_CLOCK_DIVIDER / t->pmc.clock_hz;
    for (int i = 0; i < VCART_AXES; i++) {
        const world_pid_def *p = &t->pmc.pid[i];
        d->filter[i] = (pmc_filter){.kp = p->kp, .ki = p->ki, .kd = p->kd, .il = p->il,
                                    .derivative_interval = p->ds * sample};
    }
    d->board_error_limit = t->pmc.position_error_limit;
}

vcart_def sim_vcart_default_def(void)
{
    world_robot_type t;
    world_robot_type_default(&t);
    vcart_def d;
    sim_vcart_def_from_type(&d, &t);
    world_robot_type_free(&t);
    return d;
}
