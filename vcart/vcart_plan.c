/*
 * vcart_plan.c - the motion of one segment in closed form.
 *
 * Speed follows phases of constant acceleration along the segment's direction
 * (ramp from the present speed, cruise, stop at the end of the length);
 * curvature follows a linear ramp in time. Because everything is a known
 * piecewise polynomial, the stop lands on the segment's end exactly and the
 * heading change over a control cycle is integrated exactly.
 */
#include <assert.h>
#include <math.h>
#include <string.h>

#include "vcart_priv.h"

static void add_phase(vcart_plan *p, double dur, double acc)
{
    if (!(dur > 0.0))
        return; /* an empty phase changes nothing */
    assert(p->nphase < VCART_PHASES);
    p->dur[p->nphase] = dur;
    p->acc[p->nphase] = acc;
    p->nphase++;
}

/* Phases that bring speed u >= 0 at x = 0 to rest at x = d >= u^2 / (2 a). */
static void plan_ahead(vcart_plan *p, double u, double U, double a, double d)
{
    const double brake = u * u / (2.0 * a);
    if (u <= U) {
        /* Distance to reach U and to stop from it. */
        const double need = (2.0 * U * U - u * u) / (2.0 * a);
        if (need <= d) {
            add_phase(p, (U - u) / a, a);
            add_phase(p, (d - need) / U, 0.0);
            add_phase(p, U / a, -a);
        } else {
            /* Not enough room to reach U: a triangle peaking where both ramps meet. */
            const double peak = sqrt(a * d + 0.5 * u * u);
            add_phase(p, (peak - u) / a, a);
            add_phase(p, peak / a, -a);
        }
    } else {
        add_phase(p, (u - U) / a, -a);
        add_phase(p, (d - brake) / U, 0.0);
        add_phase(p, U / a, -a);
    }
}

void vcart_plan_build(vcart_plan *p, double v0, double vc, double acceleration,
                      double length, double a_max, double k0, double k1,
                      double krate, vcart_plan_note *note)
{
    assert(p && note && acceleration > 0.0 && length >= 0.0 && a_max >= acceleration);
    memset(p, 0, sizeof *p);
    memset(note, 0, sizeof *note);
    const double a = acceleration;

    p->sigma = vc > 0.0 ? 1.0 : vc < 0.0 ? -1.0 : (v0 < 0.0 ? -1.0 : 1.0);
    p->u0 = p->sigma * v0;
    p->length = length;
    const double U = fabs(vc);
    double u = p->u0;

    if (U == 0.0) {
        /* A stop: brake at the commanded rate, the length is not used. */
        if (u > 0.0)
            add_phase(p, u / a, -a);
    } else {
        double x = 0.0;
        if (u < 0.0) {
            /* Moving the other way: brake to rest first, then go. */
            add_phase(p, -u / a, a);
            x = -u * u / (2.0 * a);
            u = 0.0;
        }
        const double d = length - x;
        const double brake = u * u / (2.0 * a);
        if (brake > d) {
            /* Too short to stop at acceleration: brake harder, up to a_max. */
            const double need = d > 0.0 ? u * u / (2.0 * d) : INFINITY;
            if (need <= a_max) {
                note->braking = need;
                add_phase(p, u / need, -need);
            } else {
                note->braking = a_max;
                note->overshoot = u * u / (2.0 * a_max) - d;
                add_phase(p, u / a_max, -a_max);
            }
        } else {
            plan_ahead(p, u, U, a, d);
        }
    }

    /* Boundaries; every plan ends at rest. */
    double t = 0.0, x = 0.0;
    u = p->u0;
    for (int i = 0; i < p->nphase; i++) {
        p->t_start[i] = t;
        p->x_start[i] = x;
        p->u_start[i] = u;
        x += u * p->dur[i] + 0.5 * p->acc[i] * p->dur[i] * p->dur[i];
        u += p->acc[i] * p->dur[i];
        t += p->dur[i];
    }
    p->t_start[p->nphase] = t;
    p->x_start[p->nphase] = x;
    p->u_start[p->nphase] = 0.0;

    p->k0 = k0;
    p->k1 = k1;
    p->krate = krate;
    p->t_curv = k1 == k0 ? 0.0 : fabs(k1 - k0) / krate;
}

/* Position and speed along sigma at tau. */
static void along(const vcart_plan *p, double tau, double *x, double *u, double *acc)
{
    if (tau <= 0.0 || p->nphase == 0) {
        *x = 0.0;
        *u = p->nphase ? p->u0 : 0.0;
        *acc = p->nphase ? p->acc[0] : 0.0;
        return;
    }
    for (int i = 0; i < p->nphase; i++) {
        if (tau < p->t_start[i + 1]) {
            const double dt = tau - p->t_start[i];
            *x = p->x_start[i] + p->u_start[i] * dt + 0.5 * p->acc[i] * dt * dt;
            *u = p->u_start[i] + p->acc[i] * dt;
            *acc = p->acc[i];
            return;
        }
    }
    *x = p->x_start[p->nphase];
    *u = 0.0;
    *acc = 0.0;
}

static double curvature_at(const vcart_plan *p, double tau)
{
    if (tau >= p->t_curv)
        return p->k1;
    if (tau <= 0.0)
        return p->k0;
    const double dk = p->krate * tau;
    return p->k1 > p->k0 ? p->k0 + dk : p->k0 - dk;
}

void vcart_plan_eval(const vcart_plan *p, double tau, double *s, double *v, double *a,
                     double *k)
{
    double x, u, acc;
    along(p, tau, &x, &u, &acc);
    *s = p->sigma * x;
    *v = p->sigma * u;
    *a = p->sigma * acc;
    *k = curvature_at(p, tau);
}

/* Curvature times signed speed at tau. */
static double yaw_rate(const vcart_plan *p, double tau)
{
    double x, u, acc;
    along(p, tau, &x, &u, &acc);
    return curvature_at(p, tau) * p->sigma * u;
}

double vcart_plan_heading(const vcart_plan *p, double t0, double t1)
{
    /* Between breakpoints k v is a quadratic, which Simpson's rule integrates exactly. */
    double cut[VCART_PHASES + 4];
    int n = 0;
    cut[n++] = t0;
    for (int i = 1; i <= p->nphase; i++)
        if (p->t_start[i] > t0 && p->t_start[i] < t1)
            cut[n++] = p->t_start[i];
    if (p->t_curv > t0 && p->t_curv < t1)
        cut[n++] = p->t_curv;
    cut[n++] = t1;
    /* Insertion sort: at most a handful of points. */
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && cut[j] < cut[j - 1]; j--) {
            double tmp = cut[j];
            cut[j] = cut[j - 1];
            cut[j - 1] = tmp;
        }
    double sum = 0.0;
    for (int i = 0; i + 1 < n; i++) {
        const double a = cut[i], b = cut[i + 1], h = b - a;
        if (h <= 0.0)
            continue;
        sum += h / 6.0 * (yaw_rate(p, a) + 4.0 * yaw_rate(p, 0.5 * (a + b)) + yaw_rate(p, b));
    }
    return sum;
}

double vcart_plan_remaining(const vcart_plan *p, double tau)
{
    double x, u, acc;
    along(p, tau, &x, &u, &acc);
    /* The speed keeps its sign within a phase, so path length is |dx| per phase. */
    double left = 0.0;
    for (int i = 0; i < p->nphase; i++) {
        if (tau >= p->t_start[i + 1])
            continue;
        const double from = tau > p->t_start[i] ? x : p->x_start[i];
        left += fabs(p->x_start[i + 1] - from);
    }
    return left;
}

double vcart_plan_duration(const vcart_plan *p)
{
    const double t = p->t_start[p->nphase];
    return t > p->t_curv ? t : p->t_curv;
}
