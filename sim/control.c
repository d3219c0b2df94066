/*
 * control.c - controllers on the one clock: a function per robot at a rate,
 * whose inputs are read at its tick and which runs `latency` later.
 *
 * A tick with no latency runs at once on the live state. With a latency,
 * the tick copies what the controller may read (the cart's pose, state and
 * events, every sensor's latest reading, the truth if asked) into a run
 * held in a ring until its instant: the ring holds latency x rate + 1 runs
 * and its copies are reused, so a run costs no allocation once warm.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_priv.h"

sim_controller_def sim_controller_default_def(void)
{
    return (sim_controller_def){.name = "controller", .robot = -1, .rate = 10, .phase = 0,
                                .latency = 0, .truth = false, .step = NULL, .ctx = NULL,
                                .fini = NULL};
}

static sim_status refuse(char *err, size_t errlen, const char *name, const char *what)
{
    sim_say(err, errlen, "controller '%s': %s", name, what);
    return SIM_E_ARG;
}

sim_status sim_add_controller(sim_instance *s, const sim_controller_def *def, int *id,
                              char *err, size_t errlen)
{
    if (!s || !def)
        return refuse(err, errlen, "?", "no instance or no definition");
    const char *name = def->name ? def->name : "controller";
    char msg[160];
    if (def->robot < 0 || def->robot >= s->nrobots) {
        snprintf(msg, sizeof msg, "robot %d does not exist (the world has %d)", def->robot,
                 s->nrobots);
        return refuse(err, errlen, name, msg);
    }
    if (!def->step)
        return refuse(err, errlen, name, "no step function");
    double max_rate = 1e9 / (double)s->dt;
    if (!isfinite(def->rate) || !(def->rate > 0) || def->rate > max_rate) {
        snprintf(msg, sizeof msg, "rate %g Hz must be > 0 and at most the physics rate %g Hz",
                 def->rate, max_rate);
        return refuse(err, errlen, name, msg);
    }
    if (!isfinite(def->latency) || def->latency < 0 || def->latency >= 10) {
        snprintf(msg, sizeof msg, "latency %g s must be in 0..10 s", def->latency);
        return refuse(err, errlen, name, msg);
    }
    if (!isfinite(def->phase) || def->phase < 0) {
        snprintf(msg, sizeof msg, "phase %g s must be >= 0", def->phase);
        return refuse(err, errlen, name, msg);
    }
    if (s->nctl == s->capctl) {
        int cap = s->capctl ? 2 * s->capctl : 4;
        sim_ctl *c = realloc(s->ctl, sizeof *c * (size_t)cap);
        if (!c)
            return SIM_E_NOMEM;
        s->ctl = c;
        s->capctl = cap;
    }
    sim_ctl *c = &s->ctl[s->nctl];
    memset(c, 0, sizeof *c);
    c->id = s->nctl;
    c->live = true;
    snprintf(c->name, sizeof c->name, "%s", name);
    c->def = *def;
    c->def.name = c->name;
    c->period = sim_ns(1.0 / def->rate);
    c->latency = sim_ns(def->latency);
    /* The first tick not before the present instant. */
    int64_t phase = sim_ns(def->phase), now = s->started ? s->t + 1 : 0;
    c->next_tick = phase;
    if (c->next_tick < now)
        c->next_tick = phase + (now - phase + c->period - 1) / c->period * c->period;
    if (c->latency > 0) {
        c->cap = (int)(c->latency / c->period) + 2;
        c->ring = calloc((size_t)c->cap, sizeof *c->ring);
        if (!c->ring)
            return SIM_E_NOMEM;
    }
    if (id)
        *id = c->id;
    s->nctl++;
    return SIM_OK;
}

int sim_ctl_run_copy(sim_ctl_run *dst, const sim_ctl_run *src)
{
    int n = src->in.nsensors;
    if (n > dst->nslots) {
        sensors_reading *cp = realloc(dst->copies, sizeof *cp * (size_t)n);
        if (!cp)
            return -1;
        memset(cp + dst->nslots, 0, sizeof *cp * (size_t)(n - dst->nslots));
        dst->copies = cp;
        const sensors_reading **rd = realloc(dst->readings, sizeof *rd * (size_t)n);
        if (!rd)
            return -1;
        dst->readings = rd;
        dst->nslots = n;
    }
    dst->at = src->at;
    dst->in = src->in;
    memcpy(dst->events, src->events, sizeof dst->events);
    dst->in.events = dst->events;
    for (int k = 0; k < n; k++) {
        if (!src->in.readings[k]) {
            dst->readings[k] = NULL;
            continue;
        }
        if (sensors_reading_copy(&dst->copies[k], src->in.readings[k]))
            return -1;
        dst->readings[k] = &dst->copies[k];
    }
    dst->in.readings = dst->readings;
    return 0;
}

void sim_ctl_run_free(sim_ctl_run *run)
{
    for (int k = 0; k < run->nslots; k++)
        sensors_reading_free(&run->copies[k]);
    free(run->copies);
    free(run->readings);
    memset(run, 0, sizeof *run);
}

static void free_ctl(sim_ctl *c)
{
    c->removing = false;
    if (c->live && c->def.fini)
        c->def.fini(c->def.ctx);
    for (int i = 0; i < c->cap; i++)
        sim_ctl_run_free(&c->ring[i]);
    free(c->ring);
    c->ring = NULL;
    c->cap = c->count = 0;
    c->live = false;
}

sim_status sim_remove_controller(sim_instance *s, int id)
{
    if (!s || id < 0 || id >= s->nctl || !s->ctl[id].live || s->ctl[id].removing)
        return SIM_E_ARG;
    /* A controller removing itself from inside its own step is freed when
       the step returns: its inputs live in its ring. */
    if (s->running_ctl == id) {
        s->ctl[id].removing = true;
        return SIM_OK;
    }
    free_ctl(&s->ctl[id]);
    return SIM_OK;
}

void sim_controllers_free(sim_instance *s)
{
    for (int i = 0; i < s->nctl; i++)
        free_ctl(&s->ctl[i]);
    free(s->ctl);
    s->ctl = NULL;
    s->nctl = s->capctl = 0;
}

void sim_controllers_event(sim_instance *s, int robot, const vcart_event *ev)
{
    for (int i = 0; i < s->nctl; i++) {
        sim_ctl *c = &s->ctl[i];
        if (!c->live || c->def.robot != robot)
            continue;
        if (c->nevents < SIM_CONTROLLER_EVENTS)
            c->events[c->nevents++] = *ev;
        else
            c->events_lost++;
    }
}

int64_t sim_controllers_due(const sim_instance *s)
{
    int64_t t = INT64_MAX;
    for (int i = 0; i < s->nctl; i++) {
        const sim_ctl *c = &s->ctl[i];
        if (!c->live)
            continue;
        if (c->next_tick < t)
            t = c->next_tick;
        if (c->count && c->ring[c->head].at < t)
            t = c->ring[c->head].at;
    }
    return t;
}

/* What every input holds but the readings. */
static void fill_input(sim_instance *s, sim_ctl *c, sim_controller_input *in)
{
    int robot = c->def.robot;
    memset(in, 0, sizeof *in);
    in->tick = (double)s->t / SIM_NS;
    in->now = (double)(s->t + c->latency) / SIM_NS;
    in->robot = robot;
    vcart *vc = sim_robot_vcart(s, robot);
    in->has_vcart = vc != NULL;
    if (vc) {
        vcart_estimate(vc, &in->estimate);
        vcart_get_state(vc, &in->state);
    }
    in->nevents = c->nevents;
    in->events_lost = c->events_lost;
    in->nsensors = sensors_count(s->sensors, robot);
    if (c->def.truth) {
        in->has_truth = true;
        sim_robot_truth(s, robot, &in->truth);
    }
}

/* Runs controller i's step. The step may add controllers (the list may
   move) or remove itself: the caller looks the controller up again. */
static void call(sim_instance *s, int i, const sim_controller_input *in)
{
    char err[512] = "";
    s->running_ctl = i;
    sim_ctl *c = &s->ctl[i];
    int rc = c->def.step(c->def.ctx, s, in, err, sizeof err);
    s->running_ctl = -1;
    c = &s->ctl[i];
    if (rc)
        sim_fail(s, SIM_E_RUNTIME, "controller '%s' of robot %s at t = %.6f s: %s", c->name,
                 s->w->robots[c->def.robot].name, in->now, err[0] ? err : "step failed");
}

/* A tick with no latency: the controller runs now on the live state. */
static void run_now(sim_instance *s, int i)
{
    sim_ctl *c = &s->ctl[i];
    sim_controller_input in;
    fill_input(s, c, &in);
    in.events = c->events;
    enum { STACK_SLOTS = 64 };
    const sensors_reading *stack[STACK_SLOTS];
    const sensors_reading **rd = stack;
    if (in.nsensors > STACK_SLOTS && !(rd = malloc(sizeof *rd * (size_t)in.nsensors))) {
        sim_fail(s, SIM_E_NOMEM, "controller '%s': out of memory", c->name);
        return;
    }
    for (int k = 0; k < in.nsensors; k++)
        rd[k] = sensors_get(s->sensors, c->def.robot, k);
    in.readings = rd;
    c->nevents = 0;
    c->events_lost = 0;
    call(s, i, &in);
    if (rd != stack)
        free(rd);
}

/* A tick with a latency: its inputs copied into the ring. */
static void hold(sim_instance *s, sim_ctl *c)
{
    if (c->count == c->cap) {
        sim_fail(s, SIM_E_RUNTIME, "controller '%s': more runs pending than its latency allows",
                 c->name);
        return;
    }
    sim_ctl_run *run = &c->ring[(c->head + c->count) % c->cap];
    fill_input(s, c, &run->in);
    memcpy(run->events, c->events, sizeof c->events[0] * (size_t)c->nevents);
    run->in.events = run->events;
    int n = run->in.nsensors;
    if (n > run->nslots) {
        sensors_reading *cp = realloc(run->copies, sizeof *cp * (size_t)n);
        if (cp) {
            memset(cp + run->nslots, 0, sizeof *cp * (size_t)(n - run->nslots));
            run->copies = cp;
        }
        const sensors_reading **rd = realloc(run->readings, sizeof *rd * (size_t)n);
        if (rd)
            run->readings = rd;
        if (!cp || !rd) {
            sim_fail(s, SIM_E_NOMEM, "controller '%s': out of memory", c->name);
            return;
        }
        run->nslots = n;
    }
    for (int k = 0; k < n; k++) {
        const sensors_reading *src = sensors_get(s->sensors, c->def.robot, k);
        if (!src) {
            run->readings[k] = NULL;
            continue;
        }
        if (sensors_reading_copy(&run->copies[k], src)) {
            sim_fail(s, SIM_E_NOMEM, "controller '%s': out of memory", c->name);
            return;
        }
        run->readings[k] = &run->copies[k];
    }
    run->in.readings = run->readings;
    run->at = s->t + c->latency;
    c->count++;
    c->nevents = 0;
    c->events_lost = 0;
}

void sim_controllers_run(sim_instance *s)
{
    for (int i = 0; i < s->nctl && !s->status; i++) {
        sim_ctl *c = &s->ctl[i];
        if (!c->live)
            continue;
        if (c->next_tick == s->t) {
            c->next_tick += c->period;
            if (c->latency == 0)
                run_now(s, i);
            else
                hold(s, c);
        }
        c = &s->ctl[i];
        while (c->live && !c->removing && c->count && c->ring[c->head].at == s->t &&
               !s->status) {
            sim_ctl_run *run = &c->ring[c->head];
            c->head = (c->head + 1) % c->cap;
            c->count--;
            call(s, i, &run->in);
            c = &s->ctl[i];
        }
        if (c->removing)
            free_ctl(c);
    }
}
