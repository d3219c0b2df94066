/*
 * vcart_model.c - the control model's kinematics: the four-bar steering
 * linkage, the steering law that maps curvature to the driven knuckle, and
 * the exact arc of a dead-reckoning step.
 *
 * Angles of the "driven" and "other" knuckle are signed + left like every
 * angle; the driven one is the knuckle the steering motor turns.
 */
#include <assert.h>
#include <math.h>

#include "vcart_priv.h"

/* Side of the driven knuckle: +1 left, -1 right. */
static int side(const vcart_def *d)
{
    return d->steer_knuckle == VCART_KNUCKLE_LEFT ? 1 : -1;
}

/*
 * Right knuckle angle for a left knuckle angle through the linkage: kingpins
 * at y = +-kp/2 on the front axle, arms of length l pointing back and inward
 * by beta, a tie rod of the length they span when straight.
 */
static int linkage_right(const vcart_def *d, double left, double *right)
{
    const double l = d->steer_arm_length, beta = d->steer_arm_angle;
    const double half = d->kingpin_track / 2.0;
    const double rod = d->kingpin_track - 2.0 * l * sin(beta);
    if (!(rod > 0.0) || !isfinite(left))
        return -1;
    /* Left arm end: the left arm at angle pi + beta turned by the knuckle. */
    const double al = M_PI + beta + left;
    const double ax = l * cos(al), ay = half + l * sin(al);
    /* Right arm end B = K_R + l e(phi) with |B - A| = rod: d . e(phi) = m. */
    const double dx = ax, dy = ay + half;
    const double dist = hypot(dx, dy);
    const double m = (l * l + dist * dist - rod * rod) / (2.0 * l);
    if (!(dist > 0.0) || fabs(m) > dist)
        return -1;
    const double psi = atan2(dy, dx), spread = acos(m / dist);
    /* Of the two assemblies, the one the straight linkage belongs to. */
    const double rest = M_PI - beta;
    double best = 0.0, best_gap = INFINITY;
    for (int s = -1; s <= 1; s += 2) {
        const double ang = remainder(psi + s * spread - rest, 2.0 * M_PI);
        const double gap = fabs(ang - left);
        if (gap < best_gap) {
            best_gap = gap;
            best = ang;
        }
    }
    *right = best;
    return 0;
}

/* The other knuckle's angle for the driven one's (a right-driven linkage is
   the left-driven one seen in a mirror). */
static int linkage_other(const vcart_def *d, double driven, double *other)
{
    if (side(d) > 0)
        return linkage_right(d, driven, other);
    double mirrored;
    if (linkage_right(d, -driven, &mirrored))
        return -1;
    *other = -mirrored;
    return 0;
}

/* Ackermann angles of both knuckles: each wheel points at the turning centre. */
static void ackermann(const vcart_def *d, double k, double *driven, double *other)
{
    const double half = d->kingpin_track / 2.0;
    *driven = atan2(d->wheelbase * k, 1.0 - side(d) * k * half);
    *other = atan2(d->wheelbase * k, 1.0 + side(d) * k * half);
}

/*
 * Yaw moment about the rear axle midpoint of the two front tyres' side forces,
 * for driven angle x, in units of cornering stiffness x load (equal on both
 * wheels): each side force is its slip angle (linkage minus Ackermann) along
 * the wheel's axle, at the kingpin.
 */
static int front_moment(const vcart_def *d, double k, double x, double *f)
{
    double other, ad, ao;
    if (linkage_other(d, x, &other))
        return -1;
    ackermann(d, k, &ad, &ao);
    const double wb = d->wheelbase, hy = side(d) * d->kingpin_track / 2.0;
    const double arm_d = wb * cos(x) + hy * sin(x), arm_o = wb * cos(other) - hy * sin(other);
    *f = (x - ad) * arm_d + (other - ao) * arm_o;
    return 0;
}

/*
 * Root of a function increasing in x by the secant method from x0, x1.
 * Returns -1 if the function cannot be evaluated on the way.
 */
static int solve(int (*fn)(const vcart_def *, double, double, double *), const vcart_def *d,
                 double param, double x0, double x1, double *root)
{
    double f0, f1;
    if (fn(d, param, x0, &f0) || fn(d, param, x1, &f1))
        return -1;
    for (int i = 0; i < 40 && f1 != 0.0 && f1 != f0; i++) {
        const double x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        x0 = x1;
        f0 = f1;
        x1 = x2;
        if (fn(d, param, x1, &f1))
            return -1;
        if (fabs(x1 - x0) < 1e-14)
            break;
    }
    *root = x1;
    return 0;
}

double vcart_model_knuckle(const vcart_def *d, double k)
{
    double ad, ao, x;
    ackermann(d, k, &ad, &ao);
    if (d->steer_law == VCART_STEER_ACKERMANN || k == 0.0)
        return ad;
    /* The front tyres' side forces exert no yaw moment on the cart; where the
       linkage cannot close, the driven wheel's Ackermann angle instead. */
    if (solve(front_moment, d, k, ad, ad + 1e-3, &x))
        return ad;
    return x;
}

/* The same moment as a function of curvature for a fixed driven angle. */
static int moment_of_curvature(const vcart_def *d, double delta, double k, double *f)
{
    double s;
    if (front_moment(d, k, delta, &s))
        return -1;
    *f = -s; /* more curvature, larger Ackermann angles: increasing in k */
    return 0;
}

double vcart_model_curvature(const vcart_def *d, double delta)
{
    /* The driven knuckle's own Ackermann relation, inverted. */
    const double t = tan(delta);
    const double k_ack = t / (d->wheelbase + side(d) * t * d->kingpin_track / 2.0);
    if (d->steer_law == VCART_STEER_ACKERMANN || delta == 0.0)
        return k_ack;
    double k;
    if (solve(moment_of_curvature, d, delta, k_ack, k_ack + 1e-3, &k))
        return k_ack;
    return k;
}

double vcart_model_max_curvature(const vcart_def *d)
{
    /* The driven knuckle's stop bounds the turn toward its own side (inner
       wheel); bisect for the curvature that just reaches it. */
    double kmax = d->max_curvature;
    for (int s = -1; s <= 1; s += 2) {
        if (fabs(vcart_model_knuckle(d, s * kmax)) <= d->max_knuckle_angle)
            continue;
        double lo = 0.0, hi = kmax;
        for (int i = 0; i < 60; i++) {
            const double mid = 0.5 * (lo + hi);
            if (fabs(vcart_model_knuckle(d, s * mid)) <= d->max_knuckle_angle)
                lo = mid;
            else
                hi = mid;
        }
        kmax = lo;
    }
    return kmax;
}

double vcart_model_chord(double ds, double dth)
{
    const double h = 0.5 * dth;
    /* sin(h)/h by its series where the quotient would lose digits. */
    const double sinc = fabs(h) < 1e-4 ? 1.0 - h * h / 6.0 : sin(h) / h;
    return ds * sinc;
}

int vcart_knuckle_angles(const vcart_def *d, double curvature, double *left, double *right)
{
    assert(d && left && right);
    if (!isfinite(curvature))
        return -1;
    const double driven = vcart_model_knuckle(d, curvature);
    double other;
    if (linkage_other(d, driven, &other))
        return -1;
    *left = side(d) > 0 ? driven : other;
    *right = side(d) > 0 ? other : driven;
    return 0;
}
