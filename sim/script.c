/*
 * script.c - the scenario's script, one controller among the others: each
 * robot's timed steps given to its virtual cart at their instants, and its
 * reactions to the cart's events given at once, from inside the cycle that
 * raised them.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim_priv.h"

static void describe_command(const sim_command *c, char *buf, size_t len)
{
    switch (c->kind) {
    case SIM_CMD_BICYCLE:
        snprintf(buf, len, "%sbicycle length=%g velocity=%g acceleration=%g curvature=%g "
                 "curvature_rate=%g (line %d)", c->reset ? "reset; " : "", c->length, c->velocity,
                 c->acceleration, c->curvature, c->curvature_rate, c->line);
        break;
    case SIM_CMD_WHEELCHAIR:
        snprintf(buf, len, "%swheelchair length=%g angle=%g velocity=%g acceleration=%g "
                 "turn_rate=%g turn_accel=%g (line %d)", c->reset ? "reset; " : "", c->length,
                 c->angle, c->velocity, c->acceleration, c->turn_rate, c->turn_accel, c->line);
        break;
    case SIM_CMD_STOP:
        snprintf(buf, len, "%sstop (line %d)", c->reset ? "reset; " : "", c->line);
        break;
    default:
        snprintf(buf, len, "reset (line %d)", c->line);
    }
}

/* Gives one script step to the robot's virtual cart. */
static void apply_command(sim_instance *s, sim_robot_rt *r, const sim_command *c)
{
    char detail[512], err[256] = "";
    describe_command(c, detail, sizeof detail);
    sim_log_event(s, r->index, "script", detail);
    vcart *vc = sim_robot_vcart(s, r->index);
    if (!vc) {
        sim_log_event(s, r->index, "invalid_command",
                      "the virtual cart is detached: script step ignored");
        return;
    }
    if (c->reset)
        vcart_reset(vc, VCART_EXC_ALL, err, sizeof err);
    int rc = VCART_OK;
    if (c->kind == SIM_CMD_BICYCLE) {
        vcart_bicycle_segment seg = {.length = c->length, .velocity = c->velocity,
                                     .acceleration = c->acceleration, .curvature = c->curvature,
                                     .curvature_rate = c->curvature_rate};
        rc = vcart_bicycle(vc, &seg, err, sizeof err);
    } else if (c->kind == SIM_CMD_WHEELCHAIR) {
        vcart_wheelchair_segment seg = {.length = c->length, .angle = c->angle,
                                        .velocity = c->velocity, .acceleration = c->acceleration,
                                        .turn_rate = c->turn_rate,
                                        .turn_acceleration = c->turn_accel};
        rc = vcart_wheelchair(vc, &seg, err, sizeof err);
    } else if (c->kind == SIM_CMD_STOP) {
        rc = vcart_stop(vc, 0, err, sizeof err);
    }
    if (rc == VCART_E_DRIVER)
        sim_fail(s, SIM_E_RUNTIME, "robot %s: %s", s->w->robots[r->index].name, err);
}

static sim_trigger trigger_of(vcart_event_kind k)
{
    switch (k) {
    case VCART_EV_BUMPER: return SIM_ON_BUMPER;
    case VCART_EV_FOLLOWING_ERROR: return SIM_ON_FOLLOWING_ERROR;
    case VCART_EV_SEGMENT_COMPLETE: return SIM_ON_SEGMENT_COMPLETE;
    case VCART_EV_LIMIT: return SIM_ON_LIMIT;
    default: return SIM_ON_INVALID;
    }
}

void sim_script_timed(sim_instance *s)
{
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        if (!r->script)
            continue;
        while (r->next_timed < r->script->ncommands) {
            const sim_command *c = &r->script->commands[r->next_timed];
            if (c->on != SIM_ON_TIME) {
                r->next_timed++;
                continue;
            }
            if (sim_ns(c->at) > s->t)
                break;
            apply_command(s, r, c);
            r->next_timed++;
            sim_drain_events(s, r);
        }
    }
}

void sim_script_event(sim_instance *s, sim_robot_rt *r, const vcart_event *ev)
{
    if (!s->script || !r->script)
        return;
    sim_trigger on = trigger_of(ev->kind);
    for (int i = 0; i < r->script->ncommands; i++)
        if (r->script->commands[i].on == on)
            apply_command(s, r, &r->script->commands[i]);
}
