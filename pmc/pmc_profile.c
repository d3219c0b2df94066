/*
 * pmc_profile.c - the LM628's trajectory generator, one servo sample at a time.
 *
 * Position mode: a trapezoid. Each sample the generator takes the largest
 * velocity step (accelerate, hold, or decelerate by the loaded acceleration)
 * after which it can still stop at the target decelerating at that same
 * acceleration; the last step lands exactly on the target. Velocity mode: a
 * ramp to the target velocity, then the set-point advances at that velocity.
 * All in 16.16 fixed point, as the chip computes.
 */
#include "pmc_chip_priv.h"

#define ONE ((int64_t)1 << 16)               /* one count, 16.16 */
#define CIRCLE ((int64_t)1 << 47)            /* 2^31 counts, 16.16 */

int32_t pmc_profile_counts(int64_t p)
{
    /* Floor division: the integer part the chip's position register holds. */
    int64_t q = p / ONE;
    if (p % ONE != 0 && p < 0)
        q--;
    return (int32_t)q;
}

int32_t pmc_wrap_position(int64_t c)
{
    const int64_t span = (int64_t)1 << 31;
    c = (c - PMC_POS_MIN) % span;
    if (c < 0)
        c += span;
    return (int32_t)(c + PMC_POS_MIN);
}

int64_t pmc_wrap_profile(int64_t p)
{
    const int64_t lo = (int64_t)PMC_POS_MIN * ONE;
    if (p >= -lo || p < lo) {
        p = (p - lo) % CIRCLE;
        if (p < 0)
            p += CIRCLE;
        p += lo;
    }
    return p;
}

/*
 * Distance still covered after this sample when braking from speed v at a per
 * sample: the positive terms of (v - a) + (v - 2a) + ...
 */
static int64_t stop_distance(int64_t v, int64_t a)
{
    if (v <= a)
        return 0;
    int64_t n = (v - 1) / a;
    return n * v - a * (n * (n + 1) / 2);
}

/*
 * The speed magnitude for this sample of a position-mode approach, d ahead at
 * speed v: the largest c within a of v (and not above the cruise speed, unless
 * braking down to it) after which braking at a still stops at the target,
 * c + stop(c) <= d. That sum grows with c, so a bisection finds it; the first
 * braking step is a partial one, so that braking ends on the target.
 */
static int64_t approach_speed(int64_t d, int64_t v, int64_t a, int64_t vmax)
{
    int64_t lo = v > a ? v - a : 0;
    int64_t hi = v + a < vmax ? v + a : (v - a > vmax ? v - a : vmax);
    if (hi < lo)
        hi = lo;
    if (hi + stop_distance(hi, a) <= d)
        return hi;
    if (lo + stop_distance(lo, a) > d)
        return lo; /* the target moved inside the braking distance: overshoot */
    while (hi - lo > 1) {
        int64_t mid = lo + (hi - lo) / 2;
        if (mid + stop_distance(mid, a) <= d)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* Brings a signed velocity a step of a nearer to zero. */
static int64_t brake(int64_t v, int64_t a)
{
    if (v > 0)
        return v > a ? v - a : 0;
    return v < -a ? v + a : 0;
}

static void finish(pmc_axis *a)
{
    a->running = false;
    a->stopping = false;
    a->profile_velocity = 0;
    a->phase = PMC_PHASE_IDLE;
    a->status |= PMC_ST_TRAJECTORY_COMPLETE;
}

/* Phase from the change of speed over this sample. */
static int phase_of(int64_t before, int64_t after)
{
    int64_t s0 = before < 0 ? -before : before, s1 = after < 0 ? -after : after;
    if (s1 > s0)
        return PMC_PHASE_ACCEL;
    if (s1 < s0)
        return PMC_PHASE_DECEL;
    return s1 ? PMC_PHASE_CRUISE : PMC_PHASE_IDLE;
}

void pmc_profile_step(pmc_axis *a)
{
    if (!a->running)
        return;
    const int64_t acc = a->acceleration;
    int64_t v = a->profile_velocity;
    const int64_t v0 = v;

    if (a->stopping) {
        v = brake(v, acc);
    } else if (a->mode == PMC_MODE_VELOCITY) {
        int64_t vt = a->target_velocity;
        if (v < vt)
            v = v + acc < vt ? v + acc : vt;
        else if (v > vt)
            v = v - acc > vt ? v - acc : vt;
    } else {
        int64_t d = (int64_t)a->target_position * ONE - a->profile_position;
        /* On the target with a speed the chip can shed in one sample: done. */
        if (d == 0 && (v <= acc && v >= -acc)) {
            finish(a);
            return;
        }
        if (v != 0 && (d == 0 || (v > 0) != (d > 0))) {
            v = brake(v, acc); /* moving away from the target: turn round first */
        } else {
            int64_t sgn = d > 0 ? 1 : -1;
            v = sgn * approach_speed(sgn * d, sgn * v, acc, a->target_velocity);
        }
    }

    a->profile_position += v;
    if (a->mode == PMC_MODE_VELOCITY)
        a->profile_position = pmc_wrap_profile(a->profile_position);
    a->profile_velocity = v;
    int phase = phase_of(v0, v);
    /* Braking to the target stays braking, through the odd held sample. */
    if (a->phase == PMC_PHASE_DECEL && phase == PMC_PHASE_CRUISE &&
        (a->stopping || a->mode == PMC_MODE_POSITION))
        phase = PMC_PHASE_DECEL;
    a->phase = phase;
    if (a->stopping && v == 0)
        finish(a);
}
