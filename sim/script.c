/*
 * script.c - the scenario's script, one controller among the others: each
 * robot's timed steps given to its virtual cart at their instants, its
 * reactions to the cart's events given at once, from inside the cycle that
 * raised them, the steps that wait for the end of the one before them
 * (`after: previous`), and those that wait for a sensor's reading to cross
 * a threshold, checked in the sensor phase of every instant.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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

/*
 * Gives one script step to the robot's virtual cart; why, when not NULL, is
 * appended to the event's words. Returns what the cart said of the command
 * (VCART_OK for a reset alone), or DETACHED.
 */
enum { DETACHED = -100 };
static int apply_command(sim_instance *s, sim_robot_rt *r, const sim_command *c,
                         const char *why)
{
    char detail[640], err[256] = "";
    describe_command(c, detail, sizeof detail);
    if (why) {
        size_t n = strlen(detail);
        snprintf(detail + n, sizeof detail - n, "%s", why);
    }
    sim_log_event(s, r->index, "script", detail);
    vcart *vc = sim_robot_vcart(s, r->index);
    if (!vc) {
        sim_log_event(s, r->index, "invalid_command",
                      "the virtual cart is detached: script step ignored");
        return DETACHED;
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
    return rc;
}

/*
 * Gives step i and arms what follows it: a step `after: previous` runs when
 * this one's segment completes (at once after a reset alone), or never when
 * the cart refused it. A motion the cart accepts replaces the segment being
 * waited for, so it ends any earlier wait.
 */
static void give(sim_instance *s, sim_robot_rt *r, int i, const char *why)
{
    const sim_command *c = &r->script->commands[i];
    int rc = apply_command(s, r, c, why);
    bool moves = c->kind != SIM_CMD_NONE && rc >= 0;
    if (moves)
        r->awaited = 0;
    if (i + 1 >= r->script->ncommands || r->script->commands[i + 1].on != SIM_ON_AFTER ||
        s->status)
        return;
    const sim_command *next = &r->script->commands[i + 1];
    char note[160];
    if (rc < 0) {
        snprintf(note, sizeof note, "step of line %d (after: previous) will not run: the "
                 "step of line %d was refused", next->line, c->line);
        sim_log_event(s, r->index, "script", note);
    } else if (c->kind == SIM_CMD_NONE) {
        snprintf(note, sizeof note, "; after line %d", c->line);
        give(s, r, i + 1, note);
    } else {
        r->awaited = i + 2;
        r->awaited_since = s->t;
    }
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
            give(s, r, r->next_timed++, NULL);
            sim_drain_events(s, r);
        }
    }
}

void sim_script_event(sim_instance *s, sim_robot_rt *r, const vcart_event *ev)
{
    if (!s->script || !r->script)
        return;
    /* The end of a segment given before this instant (a segment starts at the
       cycle after the command, so one ending now is the awaited one). */
    if (ev->kind == VCART_EV_SEGMENT_COMPLETE && r->awaited &&
        sim_ns(ev->time) > r->awaited_since) {
        int next = r->awaited - 1;
        char note[64];
        snprintf(note, sizeof note, "; after line %d", r->script->commands[next - 1].line);
        r->awaited = 0;
        give(s, r, next, note);
    }
    sim_trigger on = trigger_of(ev->kind);
    for (int i = 0; i < r->script->ncommands; i++)
        if (r->script->commands[i].on == on)
            give(s, r, i, NULL);
}

/* What a condition compares: a range, a laser's shortest beam; no return
   is farther than any threshold. */
static double condition_value(const sensors_reading *rd)
{
    if (rd->kind == WORLD_SENSOR_LASER) {
        double v = INFINITY;
        for (int k = 0; k < rd->nbeams; k++)
            if (isfinite(rd->ranges[k]) && rd->ranges[k] < v)
                v = rd->ranges[k];
        return v;
    }
    return isfinite(rd->range) ? rd->range : INFINITY;
}

void sim_script_sensors(sim_instance *s)
{
    double t = (double)s->t / SIM_NS;
    for (int i = 0; i < s->nrobots && !s->status; i++) {
        sim_robot_rt *r = &s->robots[i];
        if (!r->script || !r->cond_met)
            continue;
        for (int k = 0; k < r->script->ncommands && !s->status; k++) {
            const sim_command *c = &r->script->commands[k];
            if (c->on != SIM_ON_SENSOR)
                continue;
            const sensors_reading *rd = sensors_get(s->sensors, i, c->sensor_index);
            if (!rd || rd->t != t)
                continue;
            double v = condition_value(rd);
            bool met = c->above ? v > c->threshold : v < c->threshold;
            bool crossed = met && !r->cond_met[k];
            r->cond_met[k] = met;
            if (!crossed)
                continue;
            char note[160];
            if (isfinite(v))
                snprintf(note, sizeof note, "; %s %.4f m %s %g m", c->sensor, v,
                         c->above ? "above" : "below", c->threshold);
            else
                snprintf(note, sizeof note, "; %s no return, above %g m", c->sensor,
                         c->threshold);
            give(s, r, k, note);
            sim_drain_events(s, r);
        }
    }
}

sim_status sim_script_init(sim_instance *s, char *err, size_t errlen)
{
    for (int i = 0; s->script && i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        if (!r->script)
            continue;
        bool any = false;
        for (int k = 0; k < r->script->ncommands; k++) {
            const sim_command *c = &r->script->commands[k];
            if (c->on != SIM_ON_SENSOR)
                continue;
            any = true;
            const sensors_reading *rd = sensors_get(s->sensors, i, c->sensor_index);
            if (c->sensor_index < 0 || c->sensor_index >= sensors_count(s->sensors, i) || !rd) {
                snprintf(err, errlen, "%s:%d:%d: robot '%s' has no sensor '%s' (is the "
                         "scenario bound to this world? sim_scenario_bind)", s->sc->path,
                         c->sensor_at[0], c->sensor_at[1], r->script->name, c->sensor);
                return SIM_E_INPUT;
            }
        }
        if (any && !(r->cond_met = calloc((size_t)r->script->ncommands, sizeof *r->cond_met))) {
            snprintf(err, errlen, "out of memory");
            return SIM_E_NOMEM;
        }
    }
    return SIM_OK;
}

void sim_script_free(sim_instance *s)
{
    for (int i = 0; i < s->nrobots; i++) {
        free(s->robots[i].cond_met);
        s->robots[i].cond_met = NULL;
    }
}
