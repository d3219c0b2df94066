/*
 * plant_watch.c - the sanity watch: after every step, whether each cart is
 * still one the plant models, a cart standing on its four tyres on the flat
 * floor. A blow-up (plant.c) is a state that is not finite or far too fast;
 * these are the quieter ways a run goes wrong while every number stays
 * plausible:
 *
 *   tilt     the chassis leans more than WATCH_TILT: it has tipped over or
 *            sunk into the floor (only the tyres touch the floor);
 *   tyre     a tyre pressed deeper than WATCH_DEPTH of its radius: the load
 *            is more than the tyre model carries, the axle nears the floor;
 *   heading  the heading moved in one step by more than the chassis' turning
 *            allows: it has flipped (the heading of a chassis past the
 *            vertical jumps by pi while the yaw rate stays small);
 *   speed    a cart that stands still on the floor (its origin does not
 *            move in the floor plane) while the forward speed the log shows
 *            is not zero, as a pitched chassis sinking through the floor
 *            does;
 *   energy   with no motor input and no chassis contact over a stretch of
 *            steps, the cart's energy (motion, height, tyre springs, wheel
 *            and knuckle spins, motor inductances) grew: nothing can give it
 *            energy then, so the solver did.
 *
 * Each costs a few dozen flops per cart and step. What the last step left
 * (plant_watch) is state: kept in snapshots, forgotten when a robot is
 * placed.
 */
#include <math.h>
#include <stdio.h>

#include "plant_priv.h"

/* rad, the most the chassis may lean. */
#define WATCH_TILT (15.0 * M_PI / 180.0)
/* Fraction of a tyre's radius it may be pressed into the floor. */
#define WATCH_DEPTH 0.5
/* rad, what a heading may move in a step beyond the chassis' turning. */
#define WATCH_HEADING 0.01
/* m/s: a cart moving slower than WATCH_STILL in the floor plane stands
   still; its forward speed must then stay below WATCH_SPEED. */
#define WATCH_STILL 1e-3
#define WATCH_SPEED 0.05
/* The energy's growth allowed over an unforced stretch: a share of the
   kinetic energy at its start, plus the weight lifted by WATCH_LIFT m. */
#define WATCH_ENERGY_SHARE 0.05
#define WATCH_LIFT 1e-3

static const char *const wheel_names[PLANT_WHEELS] = {"rear left", "rear right", "front left",
                                                      "front right"};

void plant_watch_reset(plant_robot *r)
{
    r->watch = (plant_watch){.valid = false};
}

/* The robot's energy (J) of its present state; its kinetic part in *kinetic. */
static double energy(const plant_world *p, const plant_robot *r, double *kinetic)
{
    dBodyID b = r->chassis;
    const dReal *v = dBodyGetLinearVel(b), *w = dBodyGetAngularVel(b);
    const dReal *rot = dBodyGetRotation(b), *x = dBodyGetPosition(b);
    const dMass *m = &r->body_mass;
    double wb[3], ke = 0, pe = 0;
    for (int j = 0; j < 3; j++)
        wb[j] = rot[j] * w[0] + rot[4 + j] * w[1] + rot[8 + j] * w[2];
    for (int i = 0; i < 3; i++)
        ke += wb[i] * (m->I[4 * i] * wb[0] + m->I[4 * i + 1] * wb[1] + m->I[4 * i + 2] * wb[2]);
    ke = 0.5 * (ke + m->mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    for (int k = 0; k < PLANT_WHEELS; k++) {
        const plant_wheel *wh = &r->wheel[k];
        ke += 0.5 * wh->spin_inertia * wh->spin * wh->spin;
        if (wh->joint && wh->depth > 0)
            pe += 0.5 * p->def.tyre_stiffness * wh->depth * wh->depth;
    }
    for (int s = 0; s < 2; s++)
        ke += 0.5 * r->steer_inertia[s] * r->steer_rate[s] * r->steer_rate[s];
    for (int a = 0; a < WORLD_AXES; a++)
        pe += 0.5 * r->motor[a].inductance * r->motor[a].current * r->motor[a].current;
    pe += m->mass * p->def.gravity * x[2];
    *kinetic = ke;
    return ke + pe;
}

/* 0 if a tyre pressed depth m into the floor carrying load N is one the
   model holds, else -1 with the words. */
static int tyre_ok(const plant_wheel *w, int k, double depth, double load, char *msg, size_t n)
{
    if (!(depth > WATCH_DEPTH * w->radius))
        return 0;
    snprintf(msg, n, "the %s tyre is pressed %.3g m into the floor, more than %.0f %% of its "
             "radius of %.3g m: its load of %.3g N is more than the tyre carries",
             wheel_names[k], depth, 100 * WATCH_DEPTH, w->radius, load);
    return -1;
}

int plant_watch_rest(const plant_world *p, const plant_robot *r, char *msg, size_t n)
{
    (void)p;
    for (int k = 0; k < PLANT_WHEELS; k++) {
        double pos[3], fdir[3], depth;
        plant_wheel_contact_point(r, &r->wheel[k], pos, fdir, &depth);
        if (tyre_ok(&r->wheel[k], k, depth, r->wheel[k].load, msg, n))
            return -1;
    }
    return 0;
}

int plant_watch_before(const plant_world *p, plant_robot *r, char *msg, size_t n)
{
    plant_watch *wa = &r->watch;
    /* Dropped onto undeflected tyres at creation, a cart sinks up to twice as
       deep as it rests and moves up and down: its tyres are judged at rest,
       its energy once it runs. */
    if (p->settling)
        return 0;
    for (int k = 0; k < PLANT_WHEELS; k++)
        if (r->wheel[k].joint && tyre_ok(&r->wheel[k], k, r->wheel[k].depth, r->wheel[k].load,
                                         msg, n))
            return -1;
    bool touched = false, forced = false;
    for (int z = 0; z < WORLD_ZONES; z++)
        touched |= r->bumper[z] || r->bumper_force[z] != 0;
    for (int a = 0; a < WORLD_AXES; a++)
        forced |= r->motor[a].applied != 0;
    bool stretch = wa->valid && !wa->forced && !touched;
    /* The energy is only worked out within a stretch without input, or where
       one starts with the coming step: a driven cart costs nothing here. */
    if (stretch || !forced) {
        double kinetic, e = energy(p, r, &kinetic);
        double allowed = WATCH_ENERGY_SHARE * wa->kinetic_ref +
                         r->body_mass.mass * p->def.gravity * WATCH_LIFT;
        if (stretch && e - wa->energy_ref > allowed) {
            snprintf(msg, n, "its energy grew by %.3g J (from %.6g J, of which %.3g J of "
                     "motion) with no motor input and no contact, more than the %.3g J "
                     "allowed", e - wa->energy_ref, wa->energy_ref, wa->kinetic_ref, allowed);
            return -1;
        }
        if (!stretch) {
            wa->energy_ref = e;
            wa->kinetic_ref = kinetic;
        }
    }
    wa->forced = forced;
    return 0;
}

int plant_watch_after(const plant_world *p, plant_robot *r, char *msg, size_t n)
{
    plant_watch *wa = &r->watch;
    dBodyID b = r->chassis;
    const dReal *rot = dBodyGetRotation(b), *w = dBodyGetAngularVel(b);
    /* The chassis' up axis against the world's: rot[10] is the cosine of the tilt. */
    if (rot[10] < cos(WATCH_TILT)) {
        snprintf(msg, n, "the chassis is tilted %.1f degrees (pitch %.1f, roll %.1f), more "
                 "than %.0f on the flat floor: it has tipped over or sunk into the floor",
                 acos(fmin(fmax(rot[10], -1.0), 1.0)) * 180 / M_PI,
                 asin(fmin(fmax(-rot[8], -1.0), 1.0)) * 180 / M_PI,
                 atan2(rot[9], rot[10]) * 180 / M_PI, WATCH_TILT * 180 / M_PI);
        return -1;
    }
    if (p->settling)
        return 0;
    double hl = sqrt(rot[0] * rot[0] + rot[4] * rot[4]);
    double h[2] = {rot[0] / hl, rot[4] / hl};
    double spin = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    /* The origin and its velocity, as dBodyGetRelPointPos() and
       dBodyGetRelPointVel() give them. */
    const dReal *x = dBodyGetPosition(b), *v = dBodyGetLinearVel(b);
    double ro[3], o[3], vo[3];
    for (int k = 0; k < 3; k++)
        ro[k] = rot[4 * k] * r->origin[0] + rot[4 * k + 1] * r->origin[1] +
                rot[4 * k + 2] * r->origin[2];
    for (int k = 0; k < 3; k++)
        o[k] = x[k] + ro[k];
    vo[0] = v[0] + w[1] * ro[2] - w[2] * ro[1];
    vo[1] = v[1] + w[2] * ro[0] - w[0] * ro[2];
    vo[2] = v[2] + w[0] * ro[1] - w[1] * ro[0];
    if (wa->valid) {
        double dt = p->def.dt, turn = spin > wa->spin ? spin : wa->spin;
        double dot = h[0] * wa->heading[0] + h[1] * wa->heading[1];
        double cross = wa->heading[0] * h[1] - wa->heading[1] * h[0];
        double allowed = WATCH_HEADING + 1.5 * turn * dt;
        /* |atan2(cross, dot)| > allowed, without the atan2 while it holds. */
        if (dot <= 0 || fabs(cross) > allowed * dot) {
            snprintf(msg, n, "its heading jumped by %.3g rad in one step where its turning "
                     "at %.3g rad/s allows %.3g rad: the chassis has flipped",
                     fabs(atan2(cross, dot)), turn, allowed);
            return -1;
        }
        /* The forward speed of log.csv: the origin's velocity along the x axis. */
        double v = vo[0] * rot[0] + vo[1] * rot[4] + vo[2] * rot[8];
        double dx = o[0] - wa->origin[0], dy = o[1] - wa->origin[1];
        double moved = sqrt(dx * dx + dy * dy) / dt;
        if (moved < WATCH_STILL && fabs(v) > WATCH_SPEED) {
            snprintf(msg, n, "it stands still (%.3g m/s in the floor plane) while its forward "
                     "speed is %.3g m/s", moved, v);
            return -1;
        }
    }
    wa->valid = true;
    wa->heading[0] = h[0];
    wa->heading[1] = h[1];
    wa->spin = spin;
    for (int k = 0; k < 3; k++)
        wa->origin[k] = o[k];
    return 0;
}
