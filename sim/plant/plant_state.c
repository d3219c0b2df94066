/*
 * plant_state.c - the ground truth and the encoders, read from the bodies.
 */
#include <assert.h>
#include <math.h>
#include <string.h>

#include "plant_priv.h"

/* Slip ratios are taken relative to at least this speed (m/s). */
#define SLIP_EPS 1e-3

void plant_robot_origin(const plant_robot *r, double pos[3], double *yaw)
{
    dVector3 o;
    dBodyGetRelPointPos(r->chassis, r->origin[0], r->origin[1], r->origin[2], o);
    const dReal *rot = dBodyGetRotation(r->chassis);
    for (int k = 0; k < 3; k++)
        pos[k] = o[k];
    *yaw = atan2(rot[4], rot[0]);
}

/*
 * Ticks of a motor shaft angle (rad), wrapping as a 32-bit counter does. The
 * zero lies in the middle of a count, so a shaft resting at its zero reads 0
 * whatever the last bit of the angle.
 */
static int32_t ticks_of(double shaft, int ticks)
{
    double t = floor(shaft / (2 * M_PI) * ticks + 0.5);
    if (!(fabs(t) < 9e18))
        t = 0;
    return (int32_t)(uint32_t)(uint64_t)(int64_t)t;
}

static const plant_robot *robot_of(const plant_world *p, int robot)
{
    assert(p && robot >= 0 && robot < p->nrobots);
    return &p->robots[robot];
}

void plant_update_encoders(plant_robot *r)
{
    for (int axis = 0; axis < WORLD_AXES; axis++) {
        const plant_motor *m = &r->motor[axis];
        double shaft;
        /* The steering's encoder is zeroed with the knuckle at steer_offset. */
        if (axis == WORLD_AXIS_STEER)
            shaft = m->gear_ratio * (plant_knuckle_angle(r, 0) - r->par.steer_offset);
        else
            shaft = m->gear_ratio *
                    r->wheel[axis == WORLD_AXIS_LEFT ? PLANT_WHEEL_RL : PLANT_WHEEL_RR].angle;
        r->encoder[axis] = ticks_of(shaft, m->ticks);
    }
}

int32_t plant_encoder(const plant_world *p, int robot, int axis)
{
    const plant_robot *r = robot_of(p, robot);
    assert(axis >= 0 && axis < WORLD_AXES);
    return r->encoder[axis];
}

static void wheel_state(const plant_robot *r, const plant_wheel *w, plant_robot_state *s, int k)
{
    double pos[3], fdir[3], depth;
    plant_wheel_contact_point(r, w, pos, fdir, &depth);
    double v[3];
    plant_wheel_point_vel(r, w, pos, v);
    double v_long = v[0] * fdir[0] + v[1] * fdir[1];
    double v_lat = -v[0] * fdir[1] + v[1] * fdir[0];
    double rim = w->spin * w->radius;
    double slip = (rim - v_long) / fmax(fmax(fabs(rim), fabs(v_long)), SLIP_EPS);
    s->wheel_speed[k] = w->spin;
    s->wheel_angle[k] = w->angle;
    s->slip[k] = fmin(fmax(slip, -1.0), 1.0);
    s->lateral_slip[k] = fabs(v_lat) + fabs(v_long) > 1e-9 ? atan2(v_lat, fabs(v_long)) : 0.0;
    s->wheel_load[k] = w->load;
    s->wheel_traction[k] = w->traction;
    s->wheel_side_force[k] = w->side;
    s->wheel_material[k] = w->material;
}

void plant_state(const plant_world *p, int robot, plant_robot_state *s)
{
    const plant_robot *r = robot_of(p, robot);
    assert(s);
    memset(s, 0, sizeof *s);
    double o[3];
    plant_robot_origin(r, o, &s->yaw);
    s->x = o[0];
    s->y = o[1];
    s->z = o[2];
    /* Z-Y-X angles: yaw about z, then pitch about y, then roll about x. */
    const dReal *rot = dBodyGetRotation(r->chassis);
    s->pitch = asin(fmin(fmax(-rot[8], -1.0), 1.0));
    s->roll = atan2(rot[9], rot[10]);
    dVector3 v;
    dBodyGetRelPointVel(r->chassis, r->origin[0], r->origin[1], r->origin[2], v);
    s->vx = v[0];
    s->vy = v[1];
    s->v = v[0] * rot[0] + v[1] * rot[4] + v[2] * rot[8];
    s->omega = dBodyGetAngularVel(r->chassis)[2];
    for (int k = 0; k < PLANT_WHEELS; k++)
        wheel_state(r, &r->wheel[k], s, k);
    s->steer_left = plant_knuckle_angle(r, 0);
    s->steer_right = plant_knuckle_angle(r, 1);
    for (int a = 0; a < WORLD_AXES; a++) {
        const plant_motor *m = &r->motor[a];
        s->motor_output[a] = m->applied;
        s->motor_current[a] = m->current;
        s->encoder[a] = plant_encoder(p, robot, a);
    }
    s->motor_speed[WORLD_AXIS_LEFT] = r->motor[WORLD_AXIS_LEFT].gear_ratio * r->wheel[PLANT_WHEEL_RL].spin;
    s->motor_speed[WORLD_AXIS_RIGHT] = r->motor[WORLD_AXIS_RIGHT].gear_ratio * r->wheel[PLANT_WHEEL_RR].spin;
    s->motor_speed[WORLD_AXIS_STEER] = r->motor[WORLD_AXIS_STEER].gear_ratio * plant_knuckle_rate(r, 0);
    for (int z = 0; z < WORLD_ZONES; z++) {
        s->bumper[z] = r->bumper[z];
        s->bumper_force[z] = r->bumper_force[z];
    }
}

void plant_pose(const plant_world *p, int robot, double *x, double *y, double *yaw)
{
    double o[3];
    plant_robot_origin(robot_of(p, robot), o, yaw);
    *x = o[0];
    *y = o[1];
}

void plant_bumpers(const plant_world *p, int robot, bool bumper[WORLD_ZONES])
{
    const plant_robot *r = robot_of(p, robot);
    for (int z = 0; z < WORLD_ZONES; z++)
        bumper[z] = r->bumper[z];
}
