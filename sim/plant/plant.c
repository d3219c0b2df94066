/*
 * plant.c - the plant's life cycle and its step.
 *
 * One ODE world holds every robot, one body each. A step: motor torque-speed
 * lines for the step, tyre contacts (made directly on the flat floor),
 * chassis contacts, one exact dWorldStep (ODE's LCP, not the iterative
 * QuickStep: the light wheel spin between the heavy chassis and the floor
 * converges badly iteratively), then wheel spins, the steering, currents,
 * bumpers and the blow-up check.
 */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_priv.h"

/* ODE's random stream (used by its iterative solver) starts here in every plant. */
#define PLANT_SEED 0x4d415249ul
/* Steps (with the motors off) in which new carts settle onto their tyres at
   least; then on, up to SETTLE_MAX_STEPS, until every point of every chassis
   moves slower than SETTLE_SPEED: a heavy cart on the same tyres rings
   longer (its damping ratio falls with the square root of its mass). */
#define SETTLE_STEPS 300
#define SETTLE_MAX_STEPS 60000
#define SETTLE_SPEED 1e-6

plant_override plant_override_none(void)
{
    return (plant_override){
        .rear_left_wheel_radius = NAN, .rear_right_wheel_radius = NAN,
        .front_wheel_radius = NAN, .wheelbase = NAN, .rear_track = NAN,
        .kingpin_track = NAN, .steer_arm_length = NAN, .steer_arm_angle = NAN,
        .mass = NAN, .torque_constant = NAN, .emf_constant = NAN, .resistance = NAN,
        .drive_static_friction = NAN, .drive_kinetic_friction = NAN,
        .steer_static_friction = NAN, .steer_kinetic_friction = NAN,
        .tyre_friction_scale = NAN, .drive_encoder_ticks = NAN, .steer_encoder_ticks = NAN,
        .steer_offset = NAN,
    };
}

plant_def plant_default_def(void)
{
    return (plant_def){
        .dt = 0.001, .gravity = 9.81, .max_speed = 20.0, .overrides = NULL,
        .tyre_stiffness = 2e5, .tyre_damping = 2000, .tyre_slip_stiffness = 50,
        .tyre_cornering_stiffness = 20, .tyre_slip_speed = 0.05,
        .bumper_stiffness = 2e6, .bumper_damping = 1e4, .robot_friction = 0.5,
        .knuckle_mass = 0.4,
    };
}

static int check_def(const plant_def *d, char *err, size_t errlen)
{
    const plant_rule rules[] = {
        {d->dt > 0 && d->dt <= 0.01, "dt", d->dt, "in (0, 0.01] s"},
        {d->gravity >= 0, "gravity", d->gravity, "zero or positive (m/s^2)"},
        {d->max_speed > 0, "max_speed", d->max_speed, "positive (m/s)"},
        {d->tyre_stiffness > 0, "tyre_stiffness", d->tyre_stiffness, "positive (N/m)"},
        {d->tyre_damping >= 0, "tyre_damping", d->tyre_damping, "zero or positive (N s/m)"},
        {d->tyre_slip_stiffness > 0, "tyre_slip_stiffness", d->tyre_slip_stiffness, "positive"},
        {d->tyre_cornering_stiffness > 0, "tyre_cornering_stiffness", d->tyre_cornering_stiffness, "positive (1/rad)"},
        {d->tyre_slip_speed > 0, "tyre_slip_speed", d->tyre_slip_speed, "positive (m/s)"},
        {d->bumper_stiffness > 0, "bumper_stiffness", d->bumper_stiffness, "positive (N/m)"},
        {d->bumper_damping >= 0, "bumper_damping", d->bumper_damping, "zero or positive (N s/m)"},
        {d->robot_friction >= 0, "robot_friction", d->robot_friction, "zero or positive"},
        {d->knuckle_mass > 0, "knuckle_mass", d->knuckle_mass, "positive (kg)"},
    };
    return plant_check_rules(rules, sizeof rules / sizeof rules[0], NULL, err, errlen);
}

static int check_world(const world_db *w, char *err, size_t errlen)
{
    if (w->nmaterials <= 0 || w->floor.material < 0 || w->floor.material >= w->nmaterials) {
        snprintf(err, errlen, "plant: world '%s' has no valid floor material", w->name);
        return -1;
    }
    for (int i = 0; i < w->floor.nregions; i++) {
        int m = w->floor.regions[i].material;
        if (m < 0 || m >= w->nmaterials) {
            snprintf(err, errlen, "plant: floor region '%s' has no valid material",
                     w->floor.regions[i].name);
            return -1;
        }
    }
    for (int i = 0; i < w->nobstacles; i++) {
        const world_obstacle *o = &w->obstacles[i];
        if (o->material < 0 || o->material >= w->nmaterials || o->shape.n < 3) {
            snprintf(err, errlen, "plant: obstacle '%s' needs a material and 3 or more vertices",
                     o->name);
            return -1;
        }
    }
    for (int i = 0; i < w->nrobots; i++) {
        const world_robot *r = &w->robots[i];
        if (r->type < 0 || r->type >= w->ntypes) {
            snprintf(err, errlen, "plant: robot '%s' has no robot type", r->name);
            return -1;
        }
        if (!isfinite(r->x) || !isfinite(r->y) || !isfinite(r->yaw)) {
            snprintf(err, errlen, "plant: robot '%s' has a non-finite pose", r->name);
            return -1;
        }
    }
    return 0;
}

/* ERP and CFM of a spring-damper contact over one step. */
static void spring(double k, double c, double dt, double *erp, double *cfm)
{
    *erp = dt * k / (dt * k + c);
    *cfm = 1.0 / (dt * k + c);
}

static int obstacles_of(plant_world *p, char *err, size_t errlen)
{
    for (int i = 0; i < p->world->nobstacles; i++) {
        const world_obstacle *o = &p->world->obstacles[i];
        char why[PLANT_MSG_MAX];
        if (plant_shape_make(&p->obstacles[i], o->shape.v, o->shape.n, why, sizeof why)) {
            snprintf(err, errlen, "plant: obstacle '%s': %s", o->name, why);
            return -1;
        }
    }
    return 0;
}

/* The robot still moving fastest at a point of its chassis, or -1 if all
   are at rest (SETTLE_SPEED), with that speed. */
static int still_moving(const plant_world *p, double *speed)
{
    int worst = -1;
    *speed = 0;
    for (int i = 0; i < p->nrobots; i++) {
        const plant_robot *r = &p->robots[i];
        const dReal *v = dBodyGetLinearVel(r->chassis), *w = dBodyGetAngularVel(r->chassis);
        double s = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
                   sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * r->reach;
        if (s >= SETTLE_SPEED && s > *speed) {
            *speed = s;
            worst = i;
        }
    }
    return worst;
}

/*
 * Lets the carts sink onto their tyres until they are at rest, then puts
 * them back at their world poses in that rest state, clock and counters at
 * zero: a cart built level on undeflected tyres would otherwise start with a
 * settling transient that can nudge a drive train held just below
 * breakaway. A cart whose tyres do not carry it is refused.
 */
static int settle(plant_world *p, char *err, size_t errlen)
{
    char why[PLANT_MSG_MAX];
    double speed = 0;
    int moving = -1;
    /* The sanity watch judges only the tilt meanwhile (plant_watch.c). */
    p->settling = true;
    for (int i = 0; i < SETTLE_MAX_STEPS; i++) {
        if (i >= SETTLE_STEPS && (moving = still_moving(p, &speed)) < 0)
            break;
        if (plant_step(p, why, sizeof why)) {
            snprintf(err, errlen, "plant: while the carts settled at creation: %s", why);
            return -1;
        }
    }
    p->settling = false;
    if (moving >= 0 && (moving = still_moving(p, &speed)) >= 0) {
        snprintf(err, errlen, "plant: robot '%s' does not come to rest on its tyres: after "
                 "%.3g s it still moves at %.3g m/s", p->robots[moving].name,
                 plant_time(p), speed);
        return -1;
    }
    for (int i = 0; i < p->nrobots; i++) {
        plant_robot *r = &p->robots[i];
        const world_robot *where = &p->world->robots[i];
        plant_rest_robot(r);
        /* The steering stands where its encoder reads 0: steer_offset. */
        plant_pose_robot(r, where->x, where->y, where->yaw, r->par.steer_offset);
        for (int k = 0; k < PLANT_WHEELS; k++)
            r->wheel[k].angle = 0;
        for (int a = 0; a < WORLD_AXES; a++) {
            r->motor[a].current = 0;
            r->motor[a].u_sum = r->motor[a].u_since = 0;
        }
        plant_update_encoders(r);
        memset(r->bumper, 0, sizeof r->bumper);
        memset(r->bumper_force, 0, sizeof r->bumper_force);
        if (plant_watch_rest(p, r, why, sizeof why)) {
            snprintf(err, errlen, "plant: robot '%s' at rest: %s", r->name, why);
            return -1;
        }
    }
    p->steps = 0;
    p->seed = PLANT_SEED;
    return 0;
}

plant_world *plant_create(const world_db *w, const plant_def *def, char *err,
                            size_t errlen)
{
    assert(w && def);
    if (check_def(def, err, errlen) || check_world(w, err, errlen))
        return NULL;
    plant_world *p = calloc(1, sizeof *p);
    if (!p || !dInitODE2(0)) {
        snprintf(err, errlen, "plant: cannot initialise ODE (out of memory?)");
        free(p);
        return NULL;
    }
    p->world = w;
    p->def = *def;
    p->def.overrides = NULL;
    p->seed = PLANT_SEED;
    p->ode = dWorldCreate();
    p->group = dJointGroupCreate(0);
    dWorldSetGravity(p->ode, 0, 0, -def->gravity);
    dWorldSetERP(p->ode, 0.2);
    dWorldSetCFM(p->ode, 1e-9);
    dWorldSetAutoDisableFlag(p->ode, 0);
    /* ODE's cap on the speed at which a contact corrects its depth is one
       for every contact; it would cap the tyres' spring as well, at
       PLANT_PUSH_OUT (dt k + c) = 2.2 kN with the default tyre, so that a
       heavy cart sank through the floor. The chassis contacts keep their cap
       by their depth (plant_collide.c); the tyres have none. */
    dWorldSetContactMaxCorrectingVel(p->ode, dInfinity);
    spring(def->tyre_stiffness, def->tyre_damping, def->dt, &p->tyre_erp, &p->tyre_cfm);
    spring(def->bumper_stiffness, def->bumper_damping, def->dt, &p->bumper_erp, &p->bumper_cfm);

    p->nrobots = w->nrobots;
    size_t nr = (size_t)(w->nrobots > 0 ? w->nrobots : 1);
    size_t no = (size_t)(w->nobstacles > 0 ? w->nobstacles : 1);
    p->robots = calloc(nr, sizeof *p->robots);
    p->obstacles = calloc(no, sizeof *p->obstacles);
    p->robot_z = calloc(nr, sizeof *p->robot_z);
    p->region_box = calloc((size_t)(w->floor.nregions > 0 ? w->floor.nregions : 1),
                           sizeof *p->region_box);
    if (!p->robots || !p->obstacles || !p->robot_z || !p->region_box) {
        snprintf(err, errlen, "plant: out of memory");
        plant_destroy(p);
        return NULL;
    }
    world_floor_region_boxes(w, p->region_box);
    if (obstacles_of(p, err, errlen)) {
        plant_destroy(p);
        return NULL;
    }
    for (int i = 0; i < w->nrobots; i++) {
        const world_robot *rb = &w->robots[i];
        const plant_override *ov = def->overrides ? &def->overrides[i] : NULL;
        if (plant_build_robot(p, &p->robots[i], &w->types[rb->type], ov, rb, err, errlen)) {
            plant_destroy(p);
            return NULL;
        }
    }
    if (settle(p, err, errlen)) {
        plant_destroy(p);
        return NULL;
    }
    return p;
}

void plant_destroy(plant_world *p)
{
    if (!p)
        return;
    if (p->robots)
        for (int i = 0; i < p->nrobots; i++)
            plant_free_robot(&p->robots[i]);
    if (p->group)
        dJointGroupDestroy(p->group);
    if (p->ode) {
        dWorldDestroy(p->ode);
        dCloseODE();
    }
    if (p->obstacles)
        for (int i = 0; i < p->world->nobstacles; i++)
            plant_shape_free(&p->obstacles[i]);
    free(p->robots);
    free(p->obstacles);
    free(p->robot_z);
    free(p->region_box);
    free(p->contacts);
    free(p);
}

int plant_set_output_at(plant_world *p, int robot, int axis, double u, double t)
{
    assert(p && robot >= 0 && robot < p->nrobots && axis >= 0 && axis < WORLD_AXES);
    if (!isfinite(u) || !isfinite(t))
        return -1;
    plant_motor *m = &p->robots[robot].motor[axis];
    /* Within the coming step: before it is its start, after it its end. */
    double t0 = plant_time(p), t1 = t0 + p->def.dt;
    double at = t < t0 ? t0 : t > t1 ? t1 : t;
    if (at > m->u_since) {
        m->u_sum += m->u * (at - m->u_since);
        m->u_since = at;
    }
    /* fmin(fmax(u, -1), 1) for a finite u, without two calls per servo sample. */
    m->u = u < -1.0 ? -1.0 : u > 1.0 ? 1.0 : u;
    return 0;
}

int plant_set_brake(plant_world *p, int robot, int axis, double torque)
{
    assert(p && robot >= 0 && robot < p->nrobots && axis >= 0 && axis < WORLD_AXES);
    if (!isfinite(torque) || torque < 0)
        return -1;
    plant_robot *r = &p->robots[robot];
    if (axis == WORLD_AXIS_STEER) {
        r->steer_static = r->par.steer.static_friction + torque;
        r->steer_kinetic = r->par.steer.kinetic_friction + torque;
        return 0;
    }
    for (int k = 0; k < PLANT_WHEELS; k++) {
        plant_wheel *w = &r->wheel[k];
        if (w->axis != axis)
            continue;
        w->brake = torque;
        w->static_friction = r->par.drive.static_friction + torque;
        w->kinetic_friction = r->par.drive.kinetic_friction + torque;
    }
    return 0;
}

int plant_set_output(plant_world *p, int robot, int axis, double u)
{
    return plant_set_output_at(p, robot, axis, u, plant_time(p));
}

double plant_time(const plant_world *p)
{
    return (double)p->steps * p->def.dt;
}

int plant_robot_count(const plant_world *p)
{
    return p->nrobots;
}

int plant_place(plant_world *p, int robot, double x, double y, double yaw)
{
    assert(p && robot >= 0 && robot < p->nrobots);
    if (!isfinite(x) || !isfinite(y) || !isfinite(yaw))
        return -1;
    plant_robot *r = &p->robots[robot];
    plant_pose_robot(r, x, y, yaw, plant_knuckle_angle(r, 0));
    return 0;
}

/* Speed and finiteness of one body; 0 if sane, else a description in msg. */
static int check_body(const plant_world *p, const plant_robot *r, dBodyID b, const char *what,
                      char *msg, size_t n)
{
    const dReal *x = dBodyGetPosition(b), *v = dBodyGetLinearVel(b);
    const dReal *w = dBodyGetAngularVel(b), *q = dBodyGetQuaternion(b);
    for (int k = 0; k < 3; k++)
        if (!isfinite(x[k]) || !isfinite(v[k]) || !isfinite(w[k]) || !isfinite(q[k]) ||
            !isfinite(q[3])) {
            snprintf(msg, n, "NaN or infinity in the %s's state", what);
            return -1;
        }
    double speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double spin = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (speed > p->def.max_speed) {
        snprintf(msg, n, "%s speed %.3g m/s above max_speed %.3g m/s", what, speed,
                 p->def.max_speed);
        return -1;
    }
    if (spin * r->reach > p->def.max_speed) {
        snprintf(msg, n, "%s turning at %.3g rad/s, %.3g m/s at its outline, above "
                 "max_speed %.3g m/s", what, spin, spin * r->reach, p->def.max_speed);
        return -1;
    }
    return 0;
}

static int check_robot(const plant_world *p, const plant_robot *r, char *msg, size_t n)
{
    static const char *const wheel_names[PLANT_WHEELS] = {"rear left wheel", "rear right wheel",
                                                        "front left wheel", "front right wheel"};
    if (check_body(p, r, r->chassis, "chassis", msg, n))
        return -1;
    for (int s = 0; s < 2; s++)
        if (!isfinite(r->steer[s]) || !isfinite(r->steer_rate[s])) {
            snprintf(msg, n, "%s knuckle angle or rate not finite", s ? "right" : "left");
            return -1;
        }
    for (int k = 0; k < PLANT_WHEELS; k++) {
        const plant_wheel *w = &r->wheel[k];
        double rim = fabs(w->spin) * w->radius;
        if (!isfinite(w->spin) || !isfinite(w->angle) || rim > p->def.max_speed) {
            snprintf(msg, n, "%s spinning at %.3g rad/s (rim %.3g m/s, max_speed %.3g m/s)",
                     wheel_names[k], w->spin, rim, p->def.max_speed);
            return -1;
        }
    }
    for (int a = 0; a < WORLD_AXES; a++)
        if (!isfinite(r->motor[a].current)) {
            snprintf(msg, n, "motor %d current is not finite", a);
            return -1;
        }
    return 0;
}

static int fail(plant_world *p, char *err, size_t errlen)
{
    p->failed = true;
    snprintf(err, errlen, "%s", p->failure);
    return -1;
}

/* Keeps "robot 'NAME' went unphysical at t = T s: what" as the failure. */
static int unphysical(plant_world *p, const plant_robot *r, const char *why, char *err,
                      size_t errlen)
{
    snprintf(p->failure, sizeof p->failure, "robot '%s' went unphysical at t = %.6g s: %s",
             r->name, plant_time(p), why);
    return fail(p, err, errlen);
}

int plant_step(plant_world *p, char *err, size_t errlen)
{
    if (p->failed)
        return fail(p, err, errlen);
    double dt = p->def.dt;
    char why[PLANT_MSG_MAX - WORLD_NAME_MAX - 64];
    for (int i = 0; i < p->nrobots; i++) {
        plant_robot *r = &p->robots[i];
        for (int a = 0; a < WORLD_AXES; a++)
            plant_motor_begin(&r->motor[a], dt, plant_time(p) + dt);
        for (int k = 0; k < PLANT_WHEELS; k++)
            plant_wheel_contact(p, r, &r->wheel[k]);
        /* The state the last step left, its bumpers included. */
        if (plant_watch_before(p, r, why, sizeof why)) {
            dJointGroupEmpty(p->group);
            return unphysical(p, r, why, err, errlen);
        }
        memset(r->bumper, 0, sizeof r->bumper);
        memset(r->bumper_force, 0, sizeof r->bumper_force);
    }
    if (plant_collide(p, err, errlen)) {
        dJointGroupEmpty(p->group);
        return -1;
    }
    /* ODE's random stream is global: keep this plant's own. */
    unsigned long outer = dRandGetSeed();
    dRandSetSeed(p->seed);
    int ok = dWorldStep(p->ode, dt);
    p->seed = dRandGetSeed();
    dRandSetSeed(outer);
    if (!ok) {
        dJointGroupEmpty(p->group);
        for (int i = 0; i < p->nrobots; i++)
            plant_update_encoders(&p->robots[i]);
        snprintf(err, errlen, "plant: ODE ran out of memory at t = %.6g s", plant_time(p));
        return -1;
    }
    for (int i = 0; i < p->nrobots; i++) {
        plant_robot *r = &p->robots[i];
        for (int k = 0; k < PLANT_WHEELS; k++)
            plant_wheel_update(p, r, &r->wheel[k]);
        plant_steer_step(r, dt);
        plant_motor_end(&r->motor[WORLD_AXIS_LEFT], r->wheel[PLANT_WHEEL_RL].spin, dt);
        plant_motor_end(&r->motor[WORLD_AXIS_RIGHT], r->wheel[PLANT_WHEEL_RR].spin, dt);
        plant_motor_end(&r->motor[WORLD_AXIS_STEER], plant_knuckle_rate(r, 0), dt);
        plant_update_encoders(r);
    }
    plant_collide_feedback(p);
    dJointGroupEmpty(p->group);
    p->steps++;
    for (int i = 0; i < p->nrobots; i++) {
        if (check_robot(p, &p->robots[i], why, sizeof why)) {
            snprintf(p->failure, sizeof p->failure, "robot '%s' blew up at t = %.6g s: %s",
                     p->robots[i].name, plant_time(p), why);
            return fail(p, err, errlen);
        }
        if (plant_watch_after(p, &p->robots[i], why, sizeof why))
            return unphysical(p, &p->robots[i], why, err, errlen);
    }
    return 0;
}
