/*
 * plant_build.c - one robot's ODE body, wheels and steering from its robot
 * type and the scenario's overrides.
 *
 * The body is the chassis with everything it carries (outline prism, rear
 * wheels, knuckles and front wheels), its frame aligned with the robot frame.
 * The wheels and the steering are coordinates of the plant's own (see
 * plant_wheel.c and plant_linkage.c): no joints.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_priv.h"

/* Mass of a uniform prism of the outline, with its inertia about its centroid. */
static void prism_mass(dMass *m, const world_vec2 *v, int n, double mass, double height)
{
    double a = 0, ixx = 0, iyy = 0, ixy = 0, cx = 0, cy = 0;
    for (int i = 0; i < n; i++) {
        world_vec2 p = v[i], q = v[(i + 1) % n];
        double c = p.x * q.y - q.x * p.y;
        a += c;
        cx += (p.x + q.x) * c;
        cy += (p.y + q.y) * c;
        ixx += c * (p.y * p.y + p.y * q.y + q.y * q.y);
        iyy += c * (p.x * p.x + p.x * q.x + q.x * q.x);
        ixy += c * (p.x * q.y + 2 * p.x * p.y + 2 * q.x * q.y + q.x * p.y);
    }
    a *= 0.5;
    cx /= 6 * a;
    cy /= 6 * a;
    /* Second moments per unit area about the centroid. */
    double jxx = ixx / 12 / a - cy * cy, jyy = iyy / 12 / a - cx * cx;
    double jxy = ixy / 24 / a - cx * cy;
    double h2 = height * height / 12;
    dMassSetParameters(m, mass, 0, 0, 0, mass * (jxx + h2), mass * (jyy + h2),
                       mass * (jxx + jyy), -mass * jxy, 0, 0);
}

static void add_part(dMass *total, dMass *part, double x, double y, double z)
{
    dMassTranslate(part, x, y, z);
    dMassAdd(total, part);
}

/* Moves the mass's reference to its centre; returns that centre. */
static void centre(dMass *m, double c[3])
{
    for (int k = 0; k < 3; k++)
        c[k] = m->c[k];
    dMassTranslate(m, -c[0], -c[1], -c[2]);
}

static dBodyID new_body(plant_world *p, const dMass *m)
{
    dBodyID b = dBodyCreate(p->ode);
    dBodySetMass(b, m);
    dBodySetAutoDisableFlag(b, 0);
    return b;
}

static void init_motor(plant_motor *m, const world_motor_def *d)
{
    *m = (plant_motor){.resistance = d->resistance, .inductance = d->inductance,
                       .torque_constant = d->torque_constant, .emf_constant = d->emf_constant,
                       .gear_ratio = d->gear_ratio, .efficiency = d->gear_efficiency,
                       .supply = d->supply_voltage, .ticks = d->encoder_ticks};
}

/*
 * The chassis body: the outline prism at its centre of mass, the rear
 * wheels, and each knuckle (a small sphere on its kingpin) with its front
 * wheel at zero steering. The knuckles' inertia about their kingpins goes to
 * the steering coordinate as well (the left one's with the steering motor's
 * rotor seen through its gear).
 */
static void build_chassis(plant_world *p, plant_robot *r, const world_robot_type *t)
{
    const world_chassis_def *c = &r->par.ch;
    dMass total, part;
    dMassSetZero(&total);
    prism_mass(&part, t->shape.v, t->shape.n, c->mass, t->shape_top - t->shape_bottom);
    add_part(&total, &part, c->com.x, c->com.y, c->com_height);
    double rr[2] = {c->rear_left_wheel_radius, c->rear_right_wheel_radius};
    for (int s = 0; s < 2; s++) {
        dMassSetCylinderTotal(&part, c->rear_wheel_mass, 2, rr[s], c->wheel_width);
        add_part(&total, &part, 0, s ? -c->rear_track / 2 : c->rear_track / 2, rr[s]);
    }
    double rf = c->front_wheel_radius, pin[2][3], wc[2][3];
    for (int s = 0; s < 2; s++) {
        double side = s ? -1.0 : 1.0;
        double pn[3] = {c->wheelbase, side * c->kingpin_track / 2, rf};
        double cw[3] = {c->wheelbase, side * (c->kingpin_track / 2 + c->knuckle_offset), rf};
        memcpy(pin[s], pn, sizeof pn);
        memcpy(wc[s], cw, sizeof cw);
        /* About the kingpin: each part's own inertia about the vertical through
           its centre, plus the wheel's mass at knuckle_offset. */
        dMassSetSphereTotal(&part, p->def.knuckle_mass, 0.02);
        r->steer_inertia[s] = part.I[2 * 4 + 2];
        add_part(&total, &part, pn[0], pn[1], pn[2]);
        dMassSetCylinderTotal(&part, c->front_wheel_mass, 2, rf, c->wheel_width);
        r->steer_inertia[s] +=
            part.I[2 * 4 + 2] + part.mass * c->knuckle_offset * c->knuckle_offset;
        add_part(&total, &part, cw[0], cw[1], cw[2]);
    }
    r->steer_inertia[0] +=
        r->par.steer.rotor_inertia * r->par.steer.gear_ratio * r->par.steer.gear_ratio;
    centre(&total, r->com_chassis);
    r->chassis = new_body(p, &total);
    r->body_mass = total;
    for (int k = 0; k < 3; k++)
        r->origin[k] = -r->com_chassis[k];
    for (int s = 0; s < 2; s++) {
        plant_wheel *w = &r->wheel[s ? PLANT_WHEEL_RR : PLANT_WHEEL_RL];
        w->knuckle = -1;
        w->radius = rr[s];
        double rc[3] = {0, s ? -c->rear_track / 2 : c->rear_track / 2, rr[s]};
        for (int k = 0; k < 3; k++)
            w->centre[k] = rc[k] - r->com_chassis[k];
        const world_motor_def *m = &r->par.drive;
        w->axis = s ? WORLD_AXIS_RIGHT : WORLD_AXIS_LEFT;
        w->spin_inertia = 0.5 * c->rear_wheel_mass * rr[s] * rr[s] +
                          m->rotor_inertia * m->gear_ratio * m->gear_ratio;
        w->static_friction = m->static_friction;
        w->kinetic_friction = m->kinetic_friction;
        w->viscous_friction = m->viscous_friction;
    }
    for (int s = 0; s < 2; s++) {
        plant_wheel *w = &r->wheel[s ? PLANT_WHEEL_FR : PLANT_WHEEL_FL];
        w->knuckle = s;
        w->radius = rf;
        for (int k = 0; k < 3; k++) {
            w->centre[k] = wc[s][k] - r->com_chassis[k];
            w->pin[k] = pin[s][k] - r->com_chassis[k];
        }
        w->axis = -1;
        w->spin_inertia = 0.5 * c->front_wheel_mass * rf * rf;
    }
}

/* Weight on each tyre at rest, from the chassis' centre of mass. */
static void static_loads(const plant_world *p, plant_robot *r)
{
    dMass bm;
    dBodyGetMass(r->chassis, &bm);
    double wb = r->par.ch.wheelbase, weight = bm.mass * p->def.gravity;
    double front = fmin(fmax(r->com_chassis[0] / wb, 0.05), 0.95);
    for (int k = 0; k < PLANT_WHEELS; k++) {
        double share = k < PLANT_WHEEL_FL ? 1.0 - front : front;
        r->wheel[k].static_load = 0.5 * weight * share;
        r->wheel[k].load = r->wheel[k].static_load;
    }
}

int plant_build_robot(plant_world *p, plant_robot *r, const world_robot_type *t,
                      const plant_override *ov, const world_robot *where, char *err,
                      size_t errlen)
{
    snprintf(r->name, sizeof r->name, "%s", where->name);
    if (plant_params_resolve(t, ov, &r->par, r->name, err, errlen))
        return -1;
    if (t->shape.n < 3 || !t->shape.v || !(t->shape_top > t->shape_bottom) ||
        !(t->shape_bottom >= 0)) {
        snprintf(err, errlen, "robot '%s' (type '%s'): the chassis outline needs 3 or more "
                 "vertices and shape_top above shape_bottom >= 0", r->name, t->name);
        return -1;
    }
    if (plant_shape_make(&r->shape, t->shape.v, t->shape.n, err, errlen) ||
        plant_shape_copy(&r->wshape, &r->shape)) {
        snprintf(err, errlen, "robot '%s' (type '%s'): cannot cut its outline into convex "
                 "pieces (out of memory, or not a simple polygon)", r->name, t->name);
        return -1;
    }
    for (int i = 0; i < t->shape.n; i++)
        r->reach = fmax(r->reach, hypot(t->shape.v[i].x, t->shape.v[i].y));
    r->bottom = t->shape_bottom;
    r->top = t->shape_top;

    init_motor(&r->motor[WORLD_AXIS_LEFT], &r->par.drive);
    init_motor(&r->motor[WORLD_AXIS_RIGHT], &r->par.drive);
    init_motor(&r->motor[WORLD_AXIS_STEER], &r->par.steer);
    r->steer_static = r->par.steer.static_friction;
    r->steer_kinetic = r->par.steer.kinetic_friction;
    r->steer_viscous = r->par.steer.viscous_friction;

    r->linkage = plant_linkage_of(&r->par.ch);
    build_chassis(p, r, t);
    for (int k = 0; k < PLANT_WHEELS; k++) {
        const plant_wheel *w = &r->wheel[k];
        double at = hypot(w->centre[0], w->centre[1]);
        if (w->knuckle >= 0)
            at = hypot(w->pin[0], w->pin[1]) +
                 hypot(w->centre[0] - w->pin[0], w->centre[1] - w->pin[1]);
        r->wheel_reach = fmax(r->wheel_reach, at + w->radius + r->par.ch.wheel_width);
    }
    /* Until the plant has settled: level, tyres undeflected. */
    dRSetIdentity(r->rest_tilt);
    plant_pose_robot(r, where->x, where->y, where->yaw, 0);
    static_loads(p, r);
    return 0;
}

void plant_free_robot(plant_robot *r)
{
    plant_shape_free(&r->shape);
    plant_shape_free(&r->wshape);
}
