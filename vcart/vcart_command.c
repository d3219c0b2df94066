/*
 * vcart_command.c - bicycle and wheelchair segments: checked field by field
 * against the cart's limits, turned into a motion plan from the present
 * commanded state, and reported when a limit of the cart had to be applied.
 */
#include <assert.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vcart_priv.h"

/* Refuses a command: message in err, an invalid-command event, nothing else changes. */
static int refuse(vcart *vc, int code, char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

static int refuse(vcart *vc, int code, char *err, size_t errlen, const char *fmt, ...)
{
    char msg[VCART_DETAIL_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(err, errlen, "%s", msg);
    vcart_emit(vc, VCART_EV_INVALID_COMMAND, vc->t_last, -1, -1, "%s", msg);
    return code;
}

/* Limits applied to an accepted command, told to the caller and as events. */
typedef struct notes {
    char msg[3][VCART_DETAIL_MAX];
    int n;
} notes;

static void note(notes *nt, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void note(notes *nt, const char *fmt, ...)
{
    assert(nt->n < 3);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(nt->msg[nt->n], sizeof nt->msg[0], fmt, ap);
    va_end(ap);
    nt->n++;
}

void vcart_begin(vcart *vc, const vcart_plan *p)
{
    vc->plan = *p;
    vc->active = true;
    vc->pending = true;
}

/* Where the curvature limit comes from, for messages. */
static const char *curvature_source(const vcart *vc)
{
    return vc->k_max < vc->def.max_curvature ? "the driven knuckle's stop (max_knuckle_angle)"
                                             : "max_curvature";
}

static const char *rate_source(const vcart *vc)
{
    return vc->krate_max < vc->def.max_curvature_rate ? "max_steer_rate / wheelbase"
                                                      : "max_curvature_rate";
}

/* Refuses motion into the side of a latched exception. */
static int check_blocked(vcart *vc, const char *what, double v, double k, char *err,
                         size_t errlen)
{
    const unsigned x = vc->exceptions;
    if (x & VCART_EXC_FOLLOWING)
        return refuse(vc, VCART_E_BLOCKED, err, errlen, "%s refused: the following-error "
                      "exception is latched; reset first (scenario: `reset: true`; repl: "
                      "`reset`; C: vcart_reset(VCART_EXC_FOLLOWING))", what);
    static const struct {
        unsigned bit;
        const char *motion, *zone, *away;
    } side[VCART_ZONES] = {
        {VCART_EXC_FRONT, "forward motion", "front", "reverse away"},
        {VCART_EXC_REAR, "reverse motion", "rear", "drive forward away"},
        {VCART_EXC_LEFT, "turning left", "left", "turn right away"},
        {VCART_EXC_RIGHT, "turning right", "right", "turn left away"},
    };
    const bool into[VCART_ZONES] = {v > 0.0, v < 0.0, v * k > 0.0, v * k < 0.0};
    for (int z = 0; z < VCART_ZONES; z++)
        if ((x & side[z].bit) && into[z])
            return refuse(vc, VCART_E_BLOCKED, err, errlen, "%s refused: %s is blocked by "
                          "the %s bumper exception; %s, then reset (scenario: `reset: true`; "
                          "repl: `reset`; C: vcart_reset(VCART_EXC_%s))", what,
                          side[z].motion, side[z].zone, side[z].away,
                          z == 0 ? "FRONT" : z == 1 ? "REAR" : z == 2 ? "LEFT" : "RIGHT");
    return 0;
}

/* Builds and starts the plan, reporting the braking it had to raise. */
static int start(vcart *vc, double v, double a, double length, double k, double krate,
                 notes *nt, char *err, size_t errlen)
{
    vcart_plan p;
    vcart_plan_note pn;
    vcart_plan_build(&p, vc->next.v, v, a, length, vc->def.max_acceleration, vc->next.k, k,
                     krate, &pn);
    if (pn.overshoot > 0.0)
        note(nt, "length %g m is shorter than the braking distance even at "
             "max_acceleration %g m/s^2: the cart stops %.4f m beyond the end", length,
             vc->def.max_acceleration, pn.overshoot);
    else if (pn.braking > 0.0)
        note(nt, "length %g m is shorter than the braking distance at acceleration "
             "%g m/s^2: braking at %.4f m/s^2", length, a, pn.braking);
    vcart_begin(vc, &p);
    if (!nt->n)
        return VCART_OK;
    size_t len = 0;
    for (int i = 0; i < nt->n; i++) {
        vcart_emit(vc, VCART_EV_LIMIT, vc->t_last, -1, -1, "%s", nt->msg[i]);
        if (err && len < errlen)
            len += (size_t)snprintf(err + len, errlen - len, "%s%s", i ? "; " : "", nt->msg[i]);
    }
    return VCART_LIMITED;
}

/* Refuses a non-finite field. */
static int check_finite(vcart *vc, const char *what, const char *const *names,
                        const double *x, int n, char *err, size_t errlen)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return refuse(vc, VCART_E_INVALID, err, errlen, "%s: %s is %g: must be a finite "
                          "number", what, names[i], x[i]);
    return 0;
}

/* Length, velocity and acceleration, common to both paradigms. */
static int check_motion(vcart *vc, const char *what, double length, double v, double a,
                        char *err, size_t errlen)
{
    if (length < 0.0)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: length %g m is below zero: a "
                      "path length from the present position must be >= 0", what, length);
    if (fabs(v) > vc->def.max_speed)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: velocity %g m/s exceeds the "
                      "cart's limit max_speed %g m/s", what, v, vc->def.max_speed);
    if (!(a > 0.0))
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: acceleration %g m/s^2 must be "
                      "above 0", what, a);
    if (a > vc->def.max_acceleration)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: acceleration %g m/s^2 exceeds "
                      "the cart's limit max_acceleration %g m/s^2", what, a,
                      vc->def.max_acceleration);
    return 0;
}

int vcart_bicycle(vcart *vc, const vcart_bicycle_segment *seg, char *err, size_t errlen)
{
    assert(vc && seg);
    const char *what = "bicycle segment";
    static const char *const names[] = {"length", "velocity", "acceleration", "curvature",
                                        "curvature_rate"};
    const double x[] = {seg->length, seg->velocity, seg->acceleration, seg->curvature,
                        seg->curvature_rate};
    int rc = check_finite(vc, what, names, x, 5, err, errlen);
    if (!rc)
        rc = check_motion(vc, what, seg->length, seg->velocity, seg->acceleration, err, errlen);
    if (rc)
        return rc;
    if (fabs(seg->curvature) > vc->k_max)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: curvature %g 1/m exceeds the "
                      "cart's limit %g 1/m (%s)", what, seg->curvature, vc->k_max,
                      curvature_source(vc));
    if (seg->curvature_rate < 0.0)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: curvature_rate %g 1/(m s) is "
                      "below zero: it is a magnitude (0 = the cart's limit)", what,
                      seg->curvature_rate);
    if (seg->curvature_rate > vc->krate_max)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: curvature_rate %g 1/(m s) "
                      "exceeds the cart's limit %g 1/(m s) (%s)", what, seg->curvature_rate,
                      vc->krate_max, rate_source(vc));
    rc = check_blocked(vc, what, seg->velocity, seg->curvature, err, errlen);
    if (rc)
        return rc;
    notes nt = {.n = 0};
    const double krate = seg->curvature_rate > 0.0 ? seg->curvature_rate : vc->krate_max;
    return start(vc, seg->velocity, seg->acceleration, seg->length, seg->curvature, krate,
                 &nt, err, errlen);
}

/* Total heading change of a turn on the tightest circle over a path length. */
static double turn_heading(const vcart *vc, double v, double a, double length, double k,
                           double krate)
{
    vcart_plan p;
    vcart_plan_note pn;
    vcart_plan_build(&p, vc->next.v, v, a, length, vc->def.max_acceleration, vc->next.k, k,
                     krate, &pn);
    return fabs(vcart_plan_heading(&p, 0.0, vcart_plan_duration(&p)));
}

/* The path length after which the heading has changed by angle (bisection). */
static double turn_length(const vcart *vc, double v, double a, double k, double krate,
                          double angle)
{
    double lo = 0.0, hi = angle / fabs(k);
    for (int i = 0; i < 40 && turn_heading(vc, v, a, hi, k, krate) < angle; i++) {
        lo = hi;
        hi *= 2.0;
    }
    for (int i = 0; i < 60; i++) {
        const double mid = 0.5 * (lo + hi);
        if (turn_heading(vc, v, a, mid, k, krate) < angle)
            lo = mid;
        else
            hi = mid;
    }
    return hi;
}

int vcart_wheelchair(vcart *vc, const vcart_wheelchair_segment *seg, char *err,
                     size_t errlen)
{
    assert(vc && seg);
    const char *what = "wheelchair segment";
    static const char *const names[] = {"length", "angle", "velocity", "acceleration",
                                        "turn_rate", "turn_acceleration"};
    const double x[] = {seg->length, seg->angle, seg->velocity, seg->acceleration,
                        seg->turn_rate, seg->turn_acceleration};
    int rc = check_finite(vc, what, names, x, 6, err, errlen);
    if (!rc)
        rc = check_motion(vc, what, seg->length, seg->velocity, seg->acceleration, err, errlen);
    if (rc)
        return rc;
    const double w_max = vc->def.max_speed * vc->k_max;
    if (fabs(seg->turn_rate) > w_max)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: turn_rate %g rad/s exceeds the "
                      "cart's limit %g rad/s (max_speed times the curvature limit)", what,
                      seg->turn_rate, w_max);
    if (seg->turn_acceleration < 0.0)
        return refuse(vc, VCART_E_INVALID, err, errlen, "%s: turn_acceleration %g rad/s^2 "
                      "is below zero: it is a magnitude (0 = the cart's limit)", what,
                      seg->turn_acceleration);

    const double v = seg->velocity;
    notes nt = {.n = 0};
    if (v == 0.0 && seg->angle == 0.0) {
        rc = check_blocked(vc, what, 0.0, vc->next.k, err, errlen);
        return rc ? rc : start(vc, 0.0, seg->acceleration, 0.0, vc->next.k, vc->krate_max,
                               &nt, err, errlen);
    }
    if (v == 0.0) {
        /* A turn on the spot: the singularity of a steered cart. */
        if (seg->turn_rate == 0.0)
            return refuse(vc, VCART_E_INVALID, err, errlen, "%s: a turn by angle %g rad at "
                          "velocity 0 needs a turn_rate", what, seg->angle);
        const double k = copysign(vc->k_max, seg->angle);
        const double vt = fmin(fabs(seg->turn_rate) / vc->k_max, vc->def.max_speed);
        const double krate = seg->turn_acceleration > 0.0
                                 ? fmin(seg->turn_acceleration / vt, vc->krate_max)
                                 : vc->krate_max;
        rc = check_blocked(vc, what, vt, k, err, errlen);
        if (rc)
            return rc;
        const double length =
            turn_length(vc, vt, seg->acceleration, k, krate, fabs(seg->angle));
        note(&nt, "singularity: a steered cart cannot turn on the spot; turning by %g rad "
             "forward on its tightest circle (radius %.4f m) at %.4f m/s over %.4f m of path",
             seg->angle, 1.0 / vc->k_max, vt, length);
        return start(vc, vt, seg->acceleration, length, k, krate, &nt, err, errlen);
    }
    double k = seg->turn_rate / v;
    if (fabs(k) > vc->k_max) {
        note(&nt, "singularity: turn_rate %g rad/s at velocity %g m/s needs curvature "
             "%g 1/m; the steering allows %g 1/m, so the cart turns at %.4f rad/s",
             seg->turn_rate, v, k, vc->k_max, fabs(v) * vc->k_max);
        k = copysign(vc->k_max, k);
    }
    double krate = vc->krate_max;
    if (seg->turn_acceleration > 0.0) {
        krate = seg->turn_acceleration / fabs(v);
        if (krate > vc->krate_max) {
            note(&nt, "turn_acceleration %g rad/s^2 at velocity %g m/s needs a curvature "
                 "rate of %g 1/(m s); limited to %g 1/(m s) (%s)", seg->turn_acceleration, v,
                 krate, vc->krate_max, rate_source(vc));
            krate = vc->krate_max;
        }
    }
    rc = check_blocked(vc, what, v, k, err, errlen);
    if (rc)
        return rc;
    return start(vc, v, seg->acceleration, seg->length, k, krate, &nt, err, errlen);
}

int vcart_stop(vcart *vc, double acceleration, char *err, size_t errlen)
{
    assert(vc);
    if (!isfinite(acceleration) || acceleration < 0.0 ||
        acceleration > vc->def.max_acceleration)
        return refuse(vc, VCART_E_INVALID, err, errlen, "stop: acceleration %g m/s^2 must be "
                      "finite, >= 0 and at most max_acceleration %g m/s^2 (0 = that limit)",
                      acceleration, vc->def.max_acceleration);
    const double a = acceleration > 0.0 ? acceleration : vc->def.max_acceleration;
    notes nt = {.n = 0};
    return start(vc, 0.0, a, 0.0, vc->next.k, vc->krate_max, &nt, err, errlen);
}

/* A cart at rest that only checks commands: no board, its events dropped. */
static vcart *probe_of(const vcart_def *d, char *err, size_t errlen)
{
    if (vcart_check_def(d, err, errlen))
        return NULL;
    vcart *vc = calloc(1, sizeof *vc);
    if (!vc) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    vc->def = *d;
    vc->period = 1.0 / d->control_rate;
    /* The limits as vcart_create() works them out. */
    vc->k_max = vcart_model_max_curvature(d);
    vc->krate_max = fmin(d->max_curvature_rate, d->max_steer_rate / d->wheelbase);
    return vc;
}

int vcart_check_bicycle(const vcart_def *d, const vcart_bicycle_segment *seg, char *err,
                        size_t errlen)
{
    assert(d && seg);
    vcart *vc = probe_of(d, err, errlen);
    if (!vc)
        return VCART_E_INVALID;
    int rc = vcart_bicycle(vc, seg, err, errlen);
    free(vc);
    return rc;
}

int vcart_check_wheelchair(const vcart_def *d, const vcart_wheelchair_segment *seg, char *err,
                           size_t errlen)
{
    assert(d && seg);
    vcart *vc = probe_of(d, err, errlen);
    if (!vc)
        return VCART_E_INVALID;
    int rc = vcart_wheelchair(vc, seg, err, errlen);
    free(vc);
    return rc;
}
