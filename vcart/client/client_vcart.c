/*
 * client_vcart.c - vcart.h's calls on the client's proxy cart: commands
 * queued into the tick's reply (docs/protocol.md, reply), reads answered
 * from the tick's inputs.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "client_priv.h"

const char *vcart_event_name(vcart_event_kind k)
{
    static const char *const names[VCART_EV_KINDS] = {
        "bumper", "following_error", "segment_complete", "limit", "invalid_command"};
    return k >= 0 && k < VCART_EV_KINDS ? names[k] : "unknown";
}

/* Refuses a non-finite field: VCART_E_INVALID with its name. */
static int finite_fields(const char *call, const char *const *names, const double *v, int n,
                         char *err, size_t errlen)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) {
            snprintf(err, errlen, "%s: %s is not a finite number", call, names[i]);
            return VCART_E_INVALID;
        }
    return VCART_OK;
}

/* Queues the call text, or says the reply is full. */
static int queue(vcart *vc, const char *text, char *err, size_t errlen)
{
    if (mc_queue(vc->c, text)) {
        snprintf(err, errlen, "the reply holds at most 64 calls");
        return VCART_E_INVALID;
    }
    return VCART_OK;
}

/* {"call":NAME,"k0":v0,...} */
static int queue_fields(vcart *vc, const char *call, const char *const *names, const double *v,
                        int n, char *err, size_t errlen)
{
    int rc = finite_fields(call, names, v, n, err, errlen);
    if (rc)
        return rc;
    char text[1024], num[40];
    int len = snprintf(text, sizeof text, "{\"call\":\"%s\"", call);
    for (int i = 0; i < n; i++) {
        mc_num(num, sizeof num, v[i]);
        len += snprintf(text + len, sizeof text - (size_t)len, ",\"%s\":%s", names[i], num);
    }
    snprintf(text + len, sizeof text - (size_t)len, "}");
    return queue(vc, text, err, errlen);
}

int vcart_bicycle(vcart *vc, const vcart_bicycle_segment *seg, char *err, size_t errlen)
{
    static const char *const names[] = {"length", "velocity", "acceleration", "curvature",
                                        "curvature_rate"};
    double v[] = {seg->length, seg->velocity, seg->acceleration, seg->curvature,
                  seg->curvature_rate};
    return queue_fields(vc, "bicycle", names, v, 5, err, errlen);
}

int vcart_wheelchair(vcart *vc, const vcart_wheelchair_segment *seg, char *err, size_t errlen)
{
    static const char *const names[] = {"length",       "angle",     "velocity",
                                        "acceleration", "turn_rate", "turn_acceleration"};
    double v[] = {seg->length,       seg->angle,     seg->velocity,
                  seg->acceleration, seg->turn_rate, seg->turn_acceleration};
    return queue_fields(vc, "wheelchair", names, v, 6, err, errlen);
}

int vcart_stop(vcart *vc, double acceleration, char *err, size_t errlen)
{
    static const char *const names[] = {"acceleration"};
    return queue_fields(vc, "stop", names, &acceleration, 1, err, errlen);
}

int vcart_reset(vcart *vc, unsigned exceptions, char *err, size_t errlen)
{
    char text[96];
    snprintf(text, sizeof text, "{\"call\":\"reset\",\"exceptions\":%u}",
             exceptions & VCART_EXC_ALL);
    return queue(vc, text, err, errlen);
}

void vcart_set_pose(vcart *vc, double x, double y, double theta)
{
    static const char *const names[] = {"x", "y", "theta"};
    double v[] = {x, y, theta};
    char err[128];
    queue_fields(vc, "set_pose", names, v, 3, err, sizeof err);
}

unsigned vcart_exceptions(const vcart *vc)
{
    return vc->c->state.exceptions;
}

void vcart_estimate(const vcart *vc, vcart_pose *pose)
{
    *pose = vc->c->pose;
}

void vcart_get_state(const vcart *vc, vcart_state *st)
{
    *st = vc->c->state;
}

bool vcart_poll_event(vcart *vc, vcart_event *ev)
{
    mc_client *c = vc->c;
    if (!c->qcount)
        return false;
    *ev = c->queue[c->qhead];
    c->qhead = (c->qhead + 1) % MC_EVENTS;
    c->qcount--;
    return true;
}

unsigned long vcart_events_lost(const vcart *vc)
{
    return vc->c->lost;
}

void vcart_set_callback(vcart *vc, vcart_callback fn, void *ctx)
{
    vc->c->cb = fn;
    vc->c->cbctx = ctx;
}

double vcart_period(const vcart *vc)
{
    return vc->c->vcart_period;
}
