/*
 * vcart_io.c - the virtual cart's side of the board: encoder readings into
 * wheel travel and knuckle angle, dead reckoning, holding, and streaming the
 * commanded state into the three axes.
 *
 * Each cycle loads every axis with a position-mode trajectory whose cruise
 * velocity makes the board's set-point arrive, one period later, exactly where
 * the segment wants that wheel (or the steering) to be, and whose target lies
 * just one braking distance beyond: the board's profile generator never brakes
 * while the cycles keep coming, and stops the motor by itself, a few
 * centimetres on, if they ever stop. The board's servo closes the loop every
 * sample; the virtual cart keeps the set-point on the segment's path, so the
 * chip's ramps and the sample timing leave no error that accumulates.
 */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vcart_priv.h"

const char *const vcart_axis_names[VCART_AXES] = {"left drive", "right drive", "steering"};
const char *const vcart_zone_names[VCART_ZONES] = {"front", "rear", "left", "right"};

int vcart_driver_error(const vcart *vc, int i, const char *what, int rc, char *err,
                       size_t errlen)
{
    snprintf(err, errlen, "PMC axis %d (%s): %s refused: %s", vc->def.axis[i],
             vcart_axis_names[i], what, pmc_strerror(rc));
    return VCART_E_DRIVER;
}

int vcart_read_encoders(const vcart *vc, int32_t enc[VCART_AXES], char *err,
                        size_t errlen)
{
    for (int i = 0; i < VCART_AXES; i++) {
        int rc = pmc_read_position(vc->board, vc->def.axis[i], &enc[i]);
        if (rc)
            return vcart_driver_error(vc, i, "reading the position", rc, err, errlen);
    }
    return 0;
}

/* Wheel travel of drive i since creation, m. */
double vcart_wheel_travel(const vcart *vc, int i, int32_t enc)
{
    return vc->def.polarity[i] * ((double)enc - vc->wheel_origin[i]) / vc->drive_ticks_per_m;
}

static double wheel_ticks(const vcart *vc, int i, double travel)
{
    return vc->wheel_origin[i] + vc->def.polarity[i] * travel * vc->drive_ticks_per_m;
}

/* Angle of the driven knuckle for a steering encoder reading, rad. */
double vcart_knuckle_of(const vcart *vc, double ticks)
{
    return vc->def.polarity[VCART_AXIS_STEER] * (ticks - vc->def.steer_zero) /
           vc->steer_ticks_per_rad;
}

double vcart_steer_ticks(const vcart *vc, double k)
{
    const double delta = vcart_model_knuckle(&vc->def, k);
    return vc->def.steer_zero +
           vc->def.polarity[VCART_AXIS_STEER] * delta * vc->steer_ticks_per_rad;
}

/* Encoder difference on the chip's circle of 2^31 counts. */
static int64_t tick_delta(int32_t now, int32_t before)
{
    int64_t d = (int64_t)now - before;
    const int64_t half = (int64_t)1 << 30;
    if (d >= half)
        d -= 2 * half;
    else if (d < -half)
        d += 2 * half;
    return d;
}

/* Advances the dead-reckoned pose by the rear wheels' travel since the last reading. */
void vcart_dead_reckon(vcart *vc, double t, const int32_t enc[VCART_AXES])
{
    double d[2];
    for (int i = 0; i < 2; i++)
        d[i] = vc->def.polarity[i] * (double)tick_delta(enc[i], vc->enc[i]) /
               vc->drive_ticks_per_m;
    const double ds = 0.5 * (d[0] + d[1]);
    const double dth = (d[1] - d[0]) / vc->def.rear_track;
    /* Exact arc: the chord at the mean heading. */
    const double chord = vcart_model_chord(ds, dth), mid = vc->est.theta + 0.5 * dth;
    vc->est.x += chord * cos(mid);
    vc->est.y += chord * sin(mid);
    vc->est.theta += dth;
    const double dt = t - vc->est.time;
    if (dt > 0.0) {
        vc->est.v = ds / dt;
        vc->est.omega = dth / dt;
        vc->est.time = t;
    }
    memcpy(vc->enc, enc, sizeof vc->enc);
}

/* Commands the cart to stay where the encoders say it is. */
void vcart_hold_here(vcart *vc, const int32_t enc[VCART_AXES])
{
    vcart_ref r = {0};
    for (int i = 0; i < 2; i++)
        r.wheel[i] = vcart_wheel_travel(vc, i, enc[i]);
    r.steer = enc[VCART_AXIS_STEER];
    double k = vcart_model_curvature(&vc->def, vcart_knuckle_of(vc, r.steer));
    r.k = fmax(-vc->k_max, fmin(vc->k_max, k));
    r.x = vc->est.x;
    r.y = vc->est.y;
    r.th = vc->est.theta;
    vc->cur = vc->next = r;
    vc->active = vc->pending = false;
    vc->ncycle = 0;
}

int vcart_halt(vcart *vc, const int32_t enc[VCART_AXES], char *err, size_t errlen)
{
    for (int i = 0; i < VCART_AXES; i++) {
        int rc = pmc_stop(vc->board, vc->def.axis[i], PMC_STOP_ABRUPT);
        if (rc)
            return vcart_driver_error(vc, i, "the abrupt stop", rc, err, errlen);
    }
    vcart_hold_here(vc, enc);
    return 0;
}

/*
 * Velocity to load so that the set-point, now at speed v0 and ramping at A,
 * moves by D in T: ramp then hold, u^2/(2A) - (u + v0) T + D = 0 for the ramp u.
 */
static double stream_velocity(double D, double v0, double T, double A)
{
    const double w = D / T;
    if (w == v0)
        return v0;
    const double sg = w > v0 ? 1.0 : -1.0;
    const double excess = sg * (D - v0 * T);
    const double disc = A * A * T * T - 2.0 * A * excess;
    /* Out of reach in one period: ramp all the way, the next cycle goes on. */
    const double q = disc > 0.0 ? A * T - sqrt(disc) : A * T;
    return v0 + sg * q;
}

/* Loads the set-points of `next` into the board and starts all axes together. */
int vcart_stream(vcart *vc, char *err, size_t errlen)
{
    const double target[VCART_AXES] = {wheel_ticks(vc, 0, vc->next.wheel[0]),
                                       wheel_ticks(vc, 1, vc->next.wheel[1]),
                                       vc->next.steer};
    unsigned mask = 0;
    for (int i = 0; i < VCART_AXES; i++) {
        const int ax = vc->def.axis[i];
        int32_t pd;
        double vd;
        int rc = pmc_read_desired_position(vc->board, ax, &pd);
        if (!rc)
            rc = pmc_read_desired_velocity(vc->board, ax, &vd);
        if (rc)
            return vcart_driver_error(vc, i, "reading the set-point", rc, err, errlen);
        const double A = vc->stream_acc[i], D = target[i] - pd;
        /* At rest within a tick of the set-point: hold it, do not dither. */
        const double v = vd == 0.0 && fabs(D) < 1.0 ? 0.0
                                                     : stream_velocity(D, vd, vc->period, A);
        /* The target a braking distance on (and two samples' travel for the
           chip's whole-sample steps), so that the profile only cruises. */
        const double brake = v * v / (2.0 * A) + 2.0 * fabs(v) * vc->sample + 1.0;
        const double goal = nearbyint(target[i] + (v > 0.0 ? brake : v < 0.0 ? -brake : 0.0));
        const pmc_trajectory tr = {.mode = PMC_MODE_POSITION, .acceleration = A,
                                   .velocity = fmax(fabs(v), vc->stream_vmin),
                                   .position = (int32_t)goal, .relative = false};
        rc = pmc_load_trajectory(vc->board, ax, &tr);
        if (rc)
            return vcart_driver_error(vc, i, "loading a trajectory", rc, err, errlen);
        mask |= 1u << ax;
    }
    int rc = pmc_start(vc->board, mask);
    if (rc)
        return vcart_driver_error(vc, 0, "starting the trajectories", rc, err, errlen);
    return 0;
}

