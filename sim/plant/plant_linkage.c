/*
 * plant_linkage.c - the steering: the closed-form trapezoid and the
 * steering's one coordinate.
 *
 * The steering motor drives the LEFT knuckle about its kingpin; the tie rod
 * carries the right one, whose angle the trapezoid gives in closed form. The
 * knuckles are part of the chassis body for ODE (their mass at zero
 * steering); the plant integrates the left knuckle's angle itself, over one
 * step,
 *
 *     J (w' - w) / dt = T0 - b w' - F + M_left + g M_right,
 *     J = J_left + g^2 J_right,  g = d(right)/d(left),
 *
 * with T0 - b w' the motor torque (b holding its back-EMF and the viscous
 * friction), F the steering's Coulomb friction (static while held), M the
 * tyres' moments about the kingpins from the step's floor forces, and the
 * mechanical stops on the left knuckle. The encoder counts the left
 * knuckle's angle times the gear ratio.
 */
#include <math.h>

#include "plant_linkage_priv.h"
#include "plant_priv.h"

plant_linkage plant_linkage_of(const world_chassis_def *c)
{
    double l = c->steer_arm_length, b = c->steer_arm_angle, h = c->kingpin_track / 2;
    plant_linkage k = {
        .pin = {{c->wheelbase, h}, {c->wheelbase, -h}},
        .arm = {{-l * cos(b), -l * sin(b)}, {-l * cos(b), l * sin(b)}},
        .rod = c->kingpin_track - 2 * l * sin(b),
    };
    return k;
}

int plant_linkage_right(const plant_linkage *k, double left, double *right)
{
    /* The left ball joint, then the circle of the right one (about its kingpin)
       met by the circle of the tie rod (about the left ball joint). */
    double c = cos(left), s = sin(left);
    world_vec2 a = {k->pin[0].x + c * k->arm[0].x - s * k->arm[0].y,
                  k->pin[0].y + s * k->arm[0].x + c * k->arm[0].y};
    double l = hypot(k->arm[1].x, k->arm[1].y);
    double dx = a.x - k->pin[1].x, dy = a.y - k->pin[1].y, d = hypot(dx, dy);
    if (!(d > 0) || d > l + k->rod || d < fabs(l - k->rod))
        return -1;
    double along = (l * l - k->rod * k->rod + d * d) / (2 * d);
    double across = sqrt(fmax(l * l - along * along, 0.0));
    double best = NAN;
    for (int sign = -1; sign <= 1; sign += 2) {
        double bx = along * dx / d - sign * across * dy / d;
        double by = along * dy / d + sign * across * dx / d;
        double ang = atan2(k->arm[1].x * by - k->arm[1].y * bx,
                           k->arm[1].x * bx + k->arm[1].y * by);
        /* The branch through zero turns both knuckles the same way. */
        if (isnan(best) || fabs(ang - left) < fabs(best - left))
            best = ang;
    }
    *right = best;
    return 0;
}

/* The arm of one side turned by an angle. */
static world_vec2 arm_at(const plant_linkage *k, int side, double angle)
{
    double c = cos(angle), s = sin(angle);
    return (world_vec2){c * k->arm[side].x - s * k->arm[side].y,
                      s * k->arm[side].x + c * k->arm[side].y};
}

double plant_linkage_ratio(const plant_linkage *k, double left, double right)
{
    world_vec2 a = arm_at(k, 0, left), b = arm_at(k, 1, right);
    /* The rod, from the left ball joint to the right one. */
    double ux = k->pin[1].x + b.x - k->pin[0].x - a.x, uy = k->pin[1].y + b.y - k->pin[0].y - a.y;
    double den = b.x * uy - b.y * ux;
    return den != 0 ? (a.x * uy - a.y * ux) / den : 0;
}

double plant_linkage_reach(const plant_linkage *k, int sign)
{
    double lo = 0, hi = M_PI / 2, dummy;
    if (!plant_linkage_right(k, sign * hi, &dummy))
        return hi;
    for (int i = 0; i < 60; i++) {
        double mid = 0.5 * (lo + hi);
        if (plant_linkage_right(k, sign * mid, &dummy))
            hi = mid;
        else
            lo = mid;
    }
    return lo;
}

double plant_knuckle_angle(const plant_robot *r, int side)
{
    return r->steer[side];
}

double plant_knuckle_rate(const plant_robot *r, int side)
{
    return r->steer_rate[side];
}

/* The right knuckle's angle for the left one's; the last one where the
   linkage cannot close (never within the stops). */
static double right_of(const plant_robot *r, double left)
{
    double right;
    return plant_linkage_right(&r->linkage, left, &right) ? r->steer[1] : right;
}

void plant_steer_set(plant_robot *r, double left)
{
    left = fmin(fmax(left, -r->par.stop_right), r->par.stop_left);
    r->steer[0] = left;
    r->steer[1] = right_of(r, left);
    r->steer_rate[0] = r->steer_rate[1] = 0;
    r->steer_stuck = r->steer_static > 0 || r->steer_kinetic > 0;
    r->steer_dir = 0;
}

/* Moment (N m, + turns left) of a front tyre's floor force about its kingpin. */
static double kingpin_moment(const plant_robot *r, const plant_wheel *w)
{
    if (!w->joint)
        return 0;
    dVector3 pin, k;
    dBodyGetRelPointPos(r->chassis, w->pin[0], w->pin[1], w->pin[2], pin);
    dBodyVectorToWorld(r->chassis, 0, 0, 1, k);
    /* Rolling and lateral (normal x rolling) parts; the load is along the
       kingpin, or nearly, and has no arm about it. */
    double f[3] = {w->traction * w->fdir[0] - w->side * w->fdir[1],
                   w->traction * w->fdir[1] + w->side * w->fdir[0], w->load};
    double d[3] = {w->contact[0] - pin[0], w->contact[1] - pin[1], w->contact[2] - pin[2]};
    /* The lateral force acts the pneumatic trail behind the patch's centre:
       the self-aligning torque, about the floor's normal. */
    return k[0] * (d[1] * f[2] - d[2] * f[1]) + k[1] * (d[2] * f[0] - d[0] * f[2]) +
           k[2] * (d[0] * f[1] - d[1] * f[0] - w->trail * w->side);
}

void plant_steer_step(plant_robot *r, double dt)
{
    const plant_motor *m = &r->motor[WORLD_AXIS_STEER];
    double g = plant_linkage_ratio(&r->linkage, r->steer[0], r->steer[1]);
    /* The left knuckle's angle is the coordinate: the right knuckle's inertia
       and tyre moment reach it through the trapezoid's ratio g. */
    double inertia = r->steer_inertia[0] + g * g * r->steer_inertia[1];
    double tq = m->t0 + kingpin_moment(r, &r->wheel[PLANT_WHEEL_FL]) +
                g * kingpin_moment(r, &r->wheel[PLANT_WHEEL_FR]);
    double b = m->b + r->steer_viscous;
    /* The front tyres' bore torque (plant_tyre.c) adds to the steering's
       Coulomb friction, the right one's through the trapezoid. */
    double bore = plant_tyre_bore(&r->wheel[PLANT_WHEEL_FL], r->steer_rate[0]) +
                  fabs(g) * plant_tyre_bore(&r->wheel[PLANT_WHEEL_FR], r->steer_rate[1]);
    double rate = 0;
    if (r->steer_stuck) {
        /* Held: the static friction must supply the motor's and the tyres' torque. */
        if (fabs(tq) > r->steer_static + bore) {
            r->steer_stuck = false;
            r->steer_dir = tq > 0 ? 1 : -1;
        }
    } else {
        if (r->steer_rate[0] != 0)
            r->steer_dir = r->steer_rate[0] > 0 ? 1 : -1;
        /* Implicit in the motor's back-EMF and the viscous friction, as a wheel's spin. */
        rate = (inertia * r->steer_rate[0] + dt * (tq - (r->steer_kinetic + bore) * r->steer_dir)) /
               (inertia + b * dt);
        bool rubs = r->steer_static > 0 || r->steer_kinetic > 0 || bore > 0;
        if (rubs && r->steer_dir != 0 && rate * r->steer_dir < 0) {
            rate = 0;
            r->steer_stuck = true;
        }
    }
    double left = r->steer[0] + rate * dt;
    /* The mechanical stops take the knuckle's momentum. */
    if (left > r->par.stop_left || left < -r->par.stop_right) {
        left = fmin(fmax(left, -r->par.stop_right), r->par.stop_left);
        rate = 0;
    }
    /* A knuckle held by its friction leaves the trapezoid where it was. */
    double right = left == r->steer[0] ? r->steer[1] : right_of(r, left);
    r->steer_rate[1] = (right - r->steer[1]) / dt;
    r->steer_rate[0] = rate;
    r->steer[0] = left;
    r->steer[1] = right;
}
