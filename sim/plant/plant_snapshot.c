/*
 * plant_snapshot.c - the state of a plant between two steps, saved and put
 * back, so that a study can branch a run.
 *
 * What a step reads of the past: each chassis body as ODE holds it; the
 * motors' currents and the inputs set for the coming step; each wheel's
 * spin, angle, friction state and last loads (the tyre's compliance uses the
 * load of the previous step); the steering coordinate and its friction
 * state; ODE's random stream of the plant; the step count; a blow-up. What
 * the bumpers and encoders show is kept as well, as the plant shows it
 * between steps. Everything else a step uses (the chassis outlines in the
 * world, the contacts and their joints, each robot's height, the wheels'
 * contact points and spin momenta, the motors' torque-speed lines) it works
 * out again before using it, and the parameters are the plant's own.
 */
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_priv.h"

/* What changes of one motor. */
typedef struct snap_motor {
    double u, u_since, u_sum; /* the input of the coming step, as set so far */
    double applied, current;  /* the last step's mean input, the current after it */
    double t0, b;             /* the last step's torque-speed line */
} snap_motor;

/* What changes of one wheel. */
typedef struct snap_wheel {
    double spin, angle;
    bool stuck;
    int dir;
    double load, traction, side;
    int material;
} snap_wheel;

/* What changes of one robot. */
typedef struct snap_robot {
    char name[WORLD_NAME_MAX];
    /* The chassis body, bit for bit: the rotation matrix as well as the
       quaternion it was made from, and the force accumulators (zero between
       steps as plant_step() leaves them, kept all the same). */
    dReal pos[3], quat[4], rot[12], lvel[3], avel[3], force[3], torque[3];
    snap_motor motor[WORLD_AXES];
    snap_wheel wheel[PLANT_WHEELS];
    double steer[2], steer_rate[2];
    bool steer_stuck;
    int steer_dir;
    bool bumper[WORLD_ZONES];
    double bumper_force[WORLD_ZONES];
    int32_t encoder[WORLD_AXES];
    plant_watch watch;
} snap_robot;

struct plant_snapshot {
    /* What the plant must be for the state to fit. */
    char world[WORLD_NAME_MAX];
    int nobstacles;
    double dt;
    /* The plant's own state. */
    long steps;
    unsigned long seed;
    bool failed;
    char failure[PLANT_MSG_MAX];
    int nrobots;
    snap_robot robot[];
};

static void copy3(dReal *dst, const dReal *src)
{
    memcpy(dst, src, sizeof(dReal) * 3);
}

static void save_robot(const plant_robot *r, snap_robot *s)
{
    snprintf(s->name, sizeof s->name, "%s", r->name);
    dBodyID b = r->chassis;
    copy3(s->pos, dBodyGetPosition(b));
    memcpy(s->quat, dBodyGetQuaternion(b), sizeof s->quat);
    memcpy(s->rot, dBodyGetRotation(b), sizeof s->rot);
    copy3(s->lvel, dBodyGetLinearVel(b));
    copy3(s->avel, dBodyGetAngularVel(b));
    copy3(s->force, dBodyGetForce(b));
    copy3(s->torque, dBodyGetTorque(b));
    for (int a = 0; a < WORLD_AXES; a++) {
        const plant_motor *m = &r->motor[a];
        s->motor[a] = (snap_motor){.u = m->u, .u_since = m->u_since, .u_sum = m->u_sum,
                                   .applied = m->applied, .current = m->current,
                                   .t0 = m->t0, .b = m->b};
    }
    for (int k = 0; k < PLANT_WHEELS; k++) {
        const plant_wheel *w = &r->wheel[k];
        s->wheel[k] = (snap_wheel){.spin = w->spin, .angle = w->angle, .stuck = w->stuck,
                                   .dir = w->dir, .load = w->load, .traction = w->traction,
                                   .side = w->side, .material = w->material};
    }
    memcpy(s->steer, r->steer, sizeof s->steer);
    memcpy(s->steer_rate, r->steer_rate, sizeof s->steer_rate);
    s->steer_stuck = r->steer_stuck;
    s->steer_dir = r->steer_dir;
    memcpy(s->bumper, r->bumper, sizeof s->bumper);
    memcpy(s->bumper_force, r->bumper_force, sizeof s->bumper_force);
    memcpy(s->encoder, r->encoder, sizeof s->encoder);
    s->watch = r->watch;
}

static void restore_robot(plant_robot *r, const snap_robot *s)
{
    dBodyID b = r->chassis;
    dBodySetPosition(b, s->pos[0], s->pos[1], s->pos[2]);
    /* dBodySetQuaternion() normalises the quaternion once more, which can
       move its last bits, and makes the matrix from that: the saved values
       go back over both through the pointers to its own storage that ODE
       documents dBodyGetQuaternion() and dBodyGetRotation() to return. */
    dBodySetQuaternion(b, s->quat);
    memcpy((dReal *)dBodyGetQuaternion(b), s->quat, sizeof s->quat);
    memcpy((dReal *)dBodyGetRotation(b), s->rot, sizeof s->rot);
    dBodySetLinearVel(b, s->lvel[0], s->lvel[1], s->lvel[2]);
    dBodySetAngularVel(b, s->avel[0], s->avel[1], s->avel[2]);
    dBodySetForce(b, s->force[0], s->force[1], s->force[2]);
    dBodySetTorque(b, s->torque[0], s->torque[1], s->torque[2]);
    for (int a = 0; a < WORLD_AXES; a++) {
        plant_motor *m = &r->motor[a];
        const snap_motor *sm = &s->motor[a];
        m->u = sm->u;
        m->u_since = sm->u_since;
        m->u_sum = sm->u_sum;
        m->applied = sm->applied;
        m->current = sm->current;
        m->t0 = sm->t0;
        m->b = sm->b;
    }
    for (int k = 0; k < PLANT_WHEELS; k++) {
        plant_wheel *w = &r->wheel[k];
        const snap_wheel *sw = &s->wheel[k];
        w->spin = sw->spin;
        w->angle = sw->angle;
        w->stuck = sw->stuck;
        w->dir = sw->dir;
        w->load = sw->load;
        w->traction = sw->traction;
        w->side = sw->side;
        w->material = sw->material;
    }
    memcpy(r->steer, s->steer, sizeof r->steer);
    memcpy(r->steer_rate, s->steer_rate, sizeof r->steer_rate);
    r->steer_stuck = s->steer_stuck;
    r->steer_dir = s->steer_dir;
    memcpy(r->bumper, s->bumper, sizeof r->bumper);
    memcpy(r->bumper_force, s->bumper_force, sizeof r->bumper_force);
    memcpy(r->encoder, s->encoder, sizeof r->encoder);
    r->watch = s->watch;
}

plant_snapshot *plant_save(const plant_world *p)
{
    assert(p);
    size_t n = (size_t)p->nrobots;
    plant_snapshot *s = calloc(1, sizeof *s + n * sizeof s->robot[0]);
    if (!s)
        return NULL;
    snprintf(s->world, sizeof s->world, "%s", p->world->name);
    s->nobstacles = p->world->nobstacles;
    s->dt = p->def.dt;
    s->steps = p->steps;
    s->seed = p->seed;
    s->failed = p->failed;
    memcpy(s->failure, p->failure, sizeof s->failure);
    s->nrobots = p->nrobots;
    for (int i = 0; i < p->nrobots; i++)
        save_robot(&p->robots[i], &s->robot[i]);
    return s;
}

/* 0 if the snapshot's state fits p; else -1 with the mismatch in err. */
static int fits(const plant_world *p, const plant_snapshot *s, char *err, size_t errlen)
{
    if (strcmp(s->world, p->world->name)) {
        snprintf(err, errlen, "plant snapshot: taken in world '%s', this plant is of "
                 "world '%s'", s->world, p->world->name);
        return -1;
    }
    if (s->nrobots != p->nrobots || s->nobstacles != p->world->nobstacles) {
        snprintf(err, errlen, "plant snapshot: robot count %d and obstacle count %d, this "
                 "plant's are %d and %d (world '%s')", s->nrobots, s->nobstacles, p->nrobots,
                 p->world->nobstacles, p->world->name);
        return -1;
    }
    for (int i = 0; i < p->nrobots; i++)
        if (strcmp(s->robot[i].name, p->robots[i].name)) {
            snprintf(err, errlen, "plant snapshot: robot %d is '%s', in this plant '%s'", i,
                     s->robot[i].name, p->robots[i].name);
            return -1;
        }
    if (s->dt != p->def.dt) {
        snprintf(err, errlen, "plant snapshot: steps of %g s, this plant steps %g s", s->dt,
                 p->def.dt);
        return -1;
    }
    return 0;
}

int plant_restore(plant_world *p, const plant_snapshot *snap, char *err, size_t errlen)
{
    assert(p && snap);
    if (fits(p, snap, err, errlen))
        return -1;
    p->steps = snap->steps;
    p->seed = snap->seed;
    p->failed = snap->failed;
    memcpy(p->failure, snap->failure, sizeof p->failure);
    for (int i = 0; i < p->nrobots; i++)
        restore_robot(&p->robots[i], &snap->robot[i]);
    return 0;
}

void plant_snapshot_free(plant_snapshot *snap)
{
    free(snap);
}
