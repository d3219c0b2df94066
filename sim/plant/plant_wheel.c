/*
 * plant_wheel.c - wheels and tyres.
 *
 * A wheel is not an ODE body: its axle (rigid in five directions) is part of
 * the chassis (a front wheel's turned with its knuckle, see plant_linkage.c),
 * and its spin w about the axle, the one free coordinate, is integrated
 * here, implicitly and together with the tyre. Over one step,
 *
 *     I (w' - w) / dt = T0 - b w' - F - Fx r
 *
 * (T0 - b w': motor torque, b with the back-EMF and viscous friction;
 * F: Coulomb friction of the drive train and the rolling resistance; Fx:
 * floor force along the rolling direction). The tyre's slip velocity
 * v - w' r must equal -c Fx (c: the tyre's compliance, from the tyre law of
 * plant_tyre.c, which also gives both rows' Coulomb limits), which is the
 * friction row of an ODE contact with
 *
 *     motion1 = r (I w + dt (T0 - F)) / I',  slip1 = c + dt r^2 / I',
 *     I' = I + b dt:
 *
 * ODE's LCP then solves the wheel's spin with the chassis and the Coulomb
 * limit mu N exactly as it would for a hinged wheel body, with five
 * constraint rows and one body fewer per wheel. Static friction holds
 * the wheel (w' = 0) while the torque it must resist stays below breakaway.
 *
 * A free wheel (no motor, no drive-train friction: the front wheels) is
 * lighter still: its spin compliance dt r^2 / I is a hundred times the
 * cart's own mobility at the contact, so its rolling force, explicit from the
 * step's start with the same formula, differs from the LCP's by about 1 %
 * of a force that is itself nearly nil; it costs no LCP row and still lets
 * the wheel spin up, coast and slip.
 *
 * The floor is the plane z = 0: the contact point is the wheel's lowest rim
 * point, found directly, without general collision detection.
 */
#include <math.h>
#include <string.h>

#include "plant_priv.h"

/* A wheel this close above the floor already gets its contact (m). */
#define CONTACT_MARGIN 0.002
/* Lowest load used for the tyre's compliance, as a fraction of the static load. */
#define MIN_LOAD_FRACTION 0.05
/* m/s, the rim speed below which a free wheel's rolling resistance fades (a
   damper there, so that the wheel is never held and never reversed). */
#define RR_SPEED 0.01

/* The wheel's centre and axle in the chassis body frame, its knuckle turned. */
static void wheel_frame(const plant_robot *r, const plant_wheel *w, double c[3], double a[3])
{
    if (w->knuckle < 0) {
        memcpy(c, w->centre, sizeof(double) * 3);
        a[0] = 0, a[1] = 1, a[2] = 0;
        return;
    }
    double t = r->steer[w->knuckle], ct = cos(t), st = sin(t);
    double dx = w->centre[0] - w->pin[0], dy = w->centre[1] - w->pin[1];
    c[0] = w->pin[0] + ct * dx - st * dy;
    c[1] = w->pin[1] + st * dx + ct * dy;
    c[2] = w->centre[2];
    a[0] = -st, a[1] = ct, a[2] = 0;
}

void plant_wheel_contact_point(const plant_robot *r, const plant_wheel *w, double p[3],
                               double fdir[3], double *depth)
{
    double cb[3], ab[3];
    wheel_frame(r, w, cb, ab);
    dVector3 c, a;
    dBodyGetRelPointPos(r->chassis, cb[0], cb[1], cb[2], c);
    dBodyVectorToWorld(r->chassis, ab[0], ab[1], ab[2], a);
    /* Straight down, within the wheel's plane. */
    double down[3] = {a[2] * a[0], a[2] * a[1], a[2] * a[2] - 1.0};
    double n = sqrt(fmax(1.0 - a[2] * a[2], 0.0));
    double h = hypot(a[0], a[1]);
    if (n < 1e-6 || h < 1e-6) {
        /* The wheel lies flat: no rolling contact. */
        memcpy(p, c, sizeof(double) * 3);
        fdir[0] = 1, fdir[1] = 0, fdir[2] = 0;
        *depth = -INFINITY;
        return;
    }
    for (int k = 0; k < 3; k++)
        p[k] = c[k] + w->radius * down[k] / n;
    fdir[0] = a[1] / h;
    fdir[1] = -a[0] / h;
    fdir[2] = 0;
    *depth = -p[2];
}

void plant_wheel_point_vel(const plant_robot *r, const plant_wheel *w, const double pos[3],
                           double v[3])
{
    dVector3 vc;
    dBodyGetPointVel(r->chassis, pos[0], pos[1], pos[2], vc);
    memcpy(v, vc, sizeof(double) * 3);
    if (w->knuckle < 0)
        return;
    /* The knuckle turns about the kingpin, the chassis' z axis through pin. */
    dVector3 pin, k;
    dBodyGetRelPointPos(r->chassis, w->pin[0], w->pin[1], w->pin[2], pin);
    dBodyVectorToWorld(r->chassis, 0, 0, 1, k);
    double d[3] = {pos[0] - pin[0], pos[1] - pin[1], pos[2] - pin[2]};
    double rate = r->steer_rate[w->knuckle];
    v[0] += rate * (k[1] * d[2] - k[2] * d[1]);
    v[1] += rate * (k[2] * d[0] - k[0] * d[2]);
    v[2] += rate * (k[0] * d[1] - k[1] * d[0]);
}

static bool free_wheel(const plant_wheel *w)
{
    return w->axis < 0 && w->static_friction == 0 && w->kinetic_friction == 0;
}

/* Motor torque t0 and damping b (N m, N m s/rad) acting on the wheel's spin. */
static void drive_of(const plant_robot *r, const plant_wheel *w, double *t0, double *b)
{
    *t0 = 0;
    *b = w->viscous_friction;
    if (w->axis >= 0) {
        *t0 = r->motor[w->axis].t0;
        *b += r->motor[w->axis].b;
    }
}

void plant_wheel_contact(plant_world *p, plant_robot *r, plant_wheel *w)
{
    double dt = p->def.dt, rad = w->radius, t0, b;
    drive_of(r, w, &t0, &b);
    /* Rolling resistance: on a drive train, with its Coulomb friction; on a
       free wheel, a damper up to RR_SPEED and a constant moment beyond (a
       free wheel is never held). */
    w->rolling = plant_tyre_rolling(p, w);
    double kinetic = w->kinetic_friction + w->rolling;
    if (free_wheel(w)) {
        b += w->rolling / fmax(fabs(w->spin), RR_SPEED / rad);
        kinetic = 0;
    }
    double motion = 0, extra = 0;
    if (!w->stuck) {
        if (w->spin != 0)
            w->dir = w->spin > 0 ? 1 : -1;
        w->inertia_eff = w->spin_inertia + b * dt;
        w->drive = w->spin_inertia * w->spin + dt * (t0 - kinetic * w->dir);
        /* A jam stops a turning wheel within the step: it never drives it back. */
        if (w->brake > 0 && w->drive * w->dir < 0)
            w->drive = 0;
        motion = rad * w->drive / w->inertia_eff;
        extra = dt * rad * rad / w->inertia_eff;
    }

    double pos[3], depth;
    plant_wheel_contact_point(r, w, pos, w->fdir, &depth);
    memcpy(w->contact, pos, sizeof pos);
    w->depth = depth;
    w->joint = NULL;
    w->rolling_force = 0;
    if (!(depth > -CONTACT_MARGIN)) {
        w->material = -1;
        return;
    }
    const world_db *world = p->world;
    w->material = world_floor_material_boxed(world, (const double(*)[4])p->region_box, pos[0],
                                           pos[1]);
    double mu = world->materials[w->material].friction * r->par.tyre_scale;

    /* The tyre law (plant_tyre.c) at the slip of the step's start. */
    double v[3];
    plant_wheel_point_vel(r, w, pos, v);
    double v_long = v[0] * w->fdir[0] + v[1] * w->fdir[1];
    double v_lat = -v[0] * w->fdir[1] + v[1] * w->fdir[0];
    double load = fmax(w->load, MIN_LOAD_FRACTION * w->static_load);
    double ref = fmax(fmax(fabs(v_long), fabs(w->spin * rad)), p->def.tyre_slip_speed);
    double ref_lat = fmax(fabs(v_long), p->def.tyre_slip_speed);
    plant_tyre t;
    plant_tyre_law(p, w, w->material, mu, load, motion - v_long, ref, extra, v_lat / ref_lat, &t);
    /* The self-aligning torque of the last step's lateral force. */
    dBodyAddTorque(r->chassis, 0, 0, -w->trail * w->side);

    dContact c;
    memset(&c, 0, sizeof c);
    c.surface.mode = dContactApprox1 | dContactFDir1 | dContactMu2 | dContactSlip1 | dContactSlip2 |
                     dContactMotion1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = t.cap[0];
    c.surface.mu2 = t.cap[1];
    c.surface.motion1 = motion;
    c.surface.slip1 = ref * t.comp[0] + extra;
    c.surface.slip2 = ref_lat * t.comp[1];
    c.surface.soft_erp = p->tyre_erp;
    c.surface.soft_cfm = p->tyre_cfm;
    for (int k = 0; k < 3; k++) {
        c.geom.pos[k] = pos[k];
        c.fdir1[k] = w->fdir[k];
    }
    c.geom.normal[2] = 1;
    c.geom.depth = depth;
    if (free_wheel(w)) {
        /* Only the lateral row in the LCP; the rolling force applied here. */
        double cap = t.cap[0] * fmax(w->load, 0.0);
        double fx = (motion - v_long) / c.surface.slip1;
        w->rolling_force = fmin(fmax(fx, -cap), cap);
        dBodyAddForceAtPos(r->chassis, w->rolling_force * w->fdir[0],
                           w->rolling_force * w->fdir[1], 0, pos[0], pos[1], pos[2]);
        c.surface.mode = dContactApprox1 | dContactFDir1 | dContactMu2 | dContactSlip2 |
                         dContactSoftERP | dContactSoftCFM;
        c.surface.mu = 0;
    }
    w->joint = dJointCreateContact(p->ode, p->group, &c);
    dJointAttach(w->joint, r->chassis, 0);
    dJointSetFeedback(w->joint, &w->fb);
}

void plant_wheel_update(plant_world *p, plant_robot *r, plant_wheel *w)
{
    double dt = p->def.dt, rad = w->radius, t0, b;
    drive_of(r, w, &t0, &b);
    double fx = 0;
    w->load = w->traction = w->side = 0;
    if (w->joint) {
        const dReal *f = w->fb.f1;
        /* The lateral direction is normal x fdir1, as ODE builds it. */
        w->load = f[2];
        fx = free_wheel(w) ? w->rolling_force : f[0] * w->fdir[0] + f[1] * w->fdir[1];
        w->traction = fx;
        w->side = -f[0] * w->fdir[1] + f[1] * w->fdir[0];
    }
    bool rubs =
        w->static_friction > 0 || w->kinetic_friction > 0 || (w->rolling > 0 && !free_wheel(w));
    if (w->stuck) {
        /* Held: the friction must supply what the motor and the floor ask. */
        double hold = t0 - fx * rad;
        w->spin = 0;
        if (fabs(hold) > w->static_friction + w->rolling) {
            w->stuck = false;
            w->dir = hold > 0 ? 1 : -1;
        }
    } else {
        double spin = (w->drive - dt * fx * rad) / w->inertia_eff;
        /* Kinetic friction never reverses a wheel: it stops it. */
        if (rubs && w->dir != 0 && spin * w->dir < 0) {
            spin = 0;
            w->stuck = true;
        }
        w->spin = spin;
    }
    w->angle += w->spin * dt;
}
