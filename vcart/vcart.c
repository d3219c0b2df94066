/*
 * vcart.c - the virtual cart's definition, creation, events and getters.
 */
#include <assert.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vcart_priv.h"

vcart_def vcart_base_def(void)
{
    /* The software's own settings; the cart's description stays zero. */
    return (vcart_def){
        .steer_knuckle = VCART_KNUCKLE_LEFT,
        .steer_law = VCART_STEER_BALANCED,
        .steer_zero = 0,
        .axis = {0, 1, 2},
        .polarity = {1, 1, 1},
        .steer_following_error = 0.10,
        .configure_board = true,
    };
}

/* Checks lo < x <= hi (lo <= x with strict false), x finite. */
static int check_range(const char *field, double x, double lo, double hi, bool strict,
                       const char *unit, char *err, size_t errlen)
{
    if (isfinite(x) && (strict ? x > lo : x >= lo) && x <= hi)
        return 0;
    if (isinf(hi))
        snprintf(err, errlen, "vcart_def.%s = %g %s: must be finite and %s %g %s", field,
                 x, unit, strict ? "above" : "at least", lo, unit);
    else
        snprintf(err, errlen, "vcart_def.%s = %g %s: must be %s %g and at most %g %s",
                 field, x, unit, strict ? "above" : "at least", lo, hi, unit);
    return -1;
}

int vcart_check_def(const vcart_def *d, char *err, size_t errlen)
{
    assert(d);
    const struct {
        const char *name;
        double x, lo, hi;
        bool strict;
        const char *unit;
    } f[] = {
        {"wheelbase", d->wheelbase, 0.0, 100.0, true, "m"},
        {"rear_track", d->rear_track, 0.0, 100.0, true, "m"},
        {"kingpin_track", d->kingpin_track, 0.0, 100.0, true, "m"},
        {"wheel_radius", d->wheel_radius, 0.0, 10.0, true, "m"},
        {"steer_arm_length", d->steer_arm_length, 0.0, 10.0, true, "m"},
        {"steer_arm_angle", d->steer_arm_angle, -M_PI / 2, M_PI / 2, false, "rad"},
        {"max_knuckle_angle", d->max_knuckle_angle, 0.0, 85.0 * VCART_DEG, true, "rad"},
        {"drive_gear_ratio", d->drive_gear_ratio, 0.0, 1e6, true, ""},
        {"steer_gear_ratio", d->steer_gear_ratio, 0.0, 1e6, true, ""},
        {"drive_encoder_ticks", d->drive_encoder_ticks, 1.0, 1e7, false, "ticks"},
        {"steer_encoder_ticks", d->steer_encoder_ticks, 1.0, 1e7, false, "ticks"},
        {"control_rate", d->control_rate, 0.0, 10000.0, true, "Hz"},
        {"max_speed", d->max_speed, 0.0, 100.0, true, "m/s"},
        {"max_acceleration", d->max_acceleration, 0.0, 100.0, true, "m/s^2"},
        {"max_curvature", d->max_curvature, 0.0, INFINITY, true, "1/m"},
        {"max_curvature_rate", d->max_curvature_rate, 0.0, INFINITY, true, "1/(m s)"},
        {"max_steer_rate", d->max_steer_rate, 0.0, 100.0, true, "rad/s"},
        {"following_error", d->following_error, 0.0, 100.0, true, "m"},
        {"steer_following_error", d->steer_following_error, 0.0, M_PI, true, "rad"},
    };
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
        if (check_range(f[i].name, f[i].x, f[i].lo, f[i].hi, f[i].strict, f[i].unit, err,
                        errlen))
            return -1;
    if (d->steer_knuckle != VCART_KNUCKLE_LEFT && d->steer_knuckle != VCART_KNUCKLE_RIGHT) {
        snprintf(err, errlen, "vcart_def.steer_knuckle = %d: must be VCART_KNUCKLE_LEFT "
                 "or VCART_KNUCKLE_RIGHT", (int)d->steer_knuckle);
        return -1;
    }
    if (d->steer_law != VCART_STEER_BALANCED && d->steer_law != VCART_STEER_ACKERMANN) {
        snprintf(err, errlen, "vcart_def.steer_law = %d: must be VCART_STEER_BALANCED "
                 "or VCART_STEER_ACKERMANN", (int)d->steer_law);
        return -1;
    }
    for (int i = 0; i < VCART_AXES; i++) {
        if (d->axis[i] < 0 || d->axis[i] >= PMC_AXES) {
            snprintf(err, errlen, "vcart_def.axis[%d] = %d: the board has axes 0 to %d", i,
                     d->axis[i], PMC_AXES - 1);
            return -1;
        }
        for (int j = 0; j < i; j++)
            if (d->axis[j] == d->axis[i]) {
                snprintf(err, errlen, "vcart_def.axis[%d] and axis[%d] are both PMC axis "
                         "%d: each motor needs its own", j, i, d->axis[i]);
                return -1;
            }
        if (d->polarity[i] != 1 && d->polarity[i] != -1) {
            snprintf(err, errlen, "vcart_def.polarity[%d] = %d: must be +1 or -1", i,
                     d->polarity[i]);
            return -1;
        }
    }
    if (d->kingpin_track - 2.0 * d->steer_arm_length * sin(d->steer_arm_angle) <= 0.0) {
        snprintf(err, errlen, "vcart_def: steering arms of %g m at %g rad meet before "
                 "the kingpin track of %g m: no room for a tie rod",
                 d->steer_arm_length, d->steer_arm_angle, d->kingpin_track);
        return -1;
    }
    /* The inner knuckle must stay short of 90 degrees at the largest curvature. */
    if (d->max_curvature * d->kingpin_track / 2.0 >= 1.0) {
        snprintf(err, errlen, "vcart_def.max_curvature = %g 1/m: the turning centre would "
                 "fall inside the kingpin track (max %g 1/m)", d->max_curvature,
                 2.0 / d->kingpin_track);
        return -1;
    }
    if (d->board_error_limit < 0 || d->board_error_limit > 32767) {
        snprintf(err, errlen, "vcart_def.board_error_limit = %d ticks: the LM628 holds "
                 "0 to 32767", (int)d->board_error_limit);
        return -1;
    }
    return 0;
}

const char *vcart_event_name(vcart_event_kind k)
{
    static const char *const names[VCART_EV_KINDS] = {
        [VCART_EV_BUMPER] = "bumper",
        [VCART_EV_FOLLOWING_ERROR] = "following_error",
        [VCART_EV_SEGMENT_COMPLETE] = "segment_complete",
        [VCART_EV_LIMIT] = "limit",
        [VCART_EV_INVALID_COMMAND] = "invalid_command",
    };
    if ((int)k < 0 || k >= VCART_EV_KINDS)
        return "unknown";
    return names[k];
}

void vcart_emit(vcart *vc, vcart_event_kind kind, double time, int zone, int axis,
                const char *fmt, ...)
{
    vcart_event ev = {.kind = kind, .time = time, .zone = zone, .axis = axis};
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ev.detail, sizeof ev.detail, fmt, ap);
    va_end(ap);
    if (vc->qcount == VCART_QUEUE) {
        /* Full: the oldest goes, so the latest news is never lost. */
        vc->qhead = (vc->qhead + 1) % VCART_QUEUE;
        vc->qcount--;
        vc->lost++;
    }
    vc->queue[(vc->qhead + vc->qcount) % VCART_QUEUE] = ev;
    vc->qcount++;
    if (vc->cb)
        vc->cb(vc->cb_ctx, &ev);
}

bool vcart_poll_event(vcart *vc, vcart_event *ev)
{
    assert(vc && ev);
    if (vc->qcount == 0)
        return false;
    *ev = vc->queue[vc->qhead];
    vc->qhead = (vc->qhead + 1) % VCART_QUEUE;
    vc->qcount--;
    return true;
}

unsigned long vcart_events_lost(const vcart *vc)
{
    assert(vc);
    return vc->lost;
}

void vcart_set_callback(vcart *vc, vcart_callback fn, void *ctx)
{
    assert(vc);
    vc->cb = fn;
    vc->cb_ctx = ctx;
}

double vcart_period(const vcart *vc)
{
    assert(vc);
    return vc->period;
}

unsigned vcart_exceptions(const vcart *vc)
{
    assert(vc);
    return vc->exceptions;
}

void vcart_estimate(const vcart *vc, vcart_pose *pose)
{
    assert(vc && pose);
    *pose = vc->est;
}

void vcart_reference(const vcart *vc, vcart_pose *pose)
{
    assert(vc && pose);
    *pose = (vcart_pose){.x = vc->cur.x, .y = vc->cur.y, .theta = vc->cur.th,
                         .v = vc->cur.v, .omega = vc->cur.v * vc->cur.k,
                         .time = vc->t_last};
}

void vcart_set_pose(vcart *vc, double x, double y, double theta)
{
    assert(vc && isfinite(x) && isfinite(y) && isfinite(theta));
    vc->est.x = x;
    vc->est.y = y;
    vc->est.theta = theta;
    /* Move the commanded poses rigidly, keeping the step already loaded. */
    const double turn = theta - vc->cur.th, c = cos(turn), s = sin(turn);
    const double dx = vc->next.x - vc->cur.x, dy = vc->next.y - vc->cur.y;
    vc->next.x = x + c * dx - s * dy;
    vc->next.y = y + s * dx + c * dy;
    vc->next.th = theta + (vc->next.th - vc->cur.th);
    vc->cur.x = x;
    vc->cur.y = y;
    vc->cur.th = theta;
}

void vcart_get_state(const vcart *vc, vcart_state *st)
{
    assert(vc && st);
    const double delta =
        vc->def.polarity[VCART_AXIS_STEER] * (vc->cur.steer - vc->def.steer_zero) /
        vc->steer_ticks_per_rad;
    const double tau = vc->pending ? 0.0 : vc->ncycle * vc->period;
    *st = (vcart_state){
        .time = vc->t_last,
        .speed = vc->cur.v,
        .acceleration = vc->cur.a,
        .curvature = vc->cur.k,
        .turn_rate = vc->cur.v * vc->cur.k,
        .remaining = vc->active ? vcart_plan_remaining(&vc->plan, tau) : 0.0,
        .knuckle_angle = delta,
        .segment_active = vc->active,
        .exceptions = vc->exceptions,
        .bumpers = vc->bumpers,
    };
}

void vcart_destroy(vcart *vc)
{
    free(vc);
}
