/*
 * sim.c - the simulation instance and its clock: every robot's plant, PMC
 * board, virtual cart and sensors stepped at their own periods on one
 * integer clock (nanoseconds), in a fixed order at each instant:
 *
 *   1. physics step ending at t        4. virtual-cart control cycles
 *   2. script steps due at t           5. sensors (scene poses at t)
 *   3. PMC servo samples               6. log row, 7. frame
 *
 * Ties are broken by that order and then by robot index, so a scenario and
 * seed give the same logs and frames whatever the machine does meanwhile.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pmc.h"
#include "render.h"
#include "sensors.h"
#include "run_priv.h"
#include "sim_priv.h"
#include "vcart.h"

#define NS 1000000000LL

sim_run_def sim_run_default_def(void)
{
    return (sim_run_def){.out_dir = NULL, .force = false, .progress = false};
}

static int64_t period_ns(double rate)
{
    return llround(1e9 / rate);
}

/* Sets the error of the run once: the first failure is the one reported. */
static void fail(sim_instance *s, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void fail(sim_instance *s, int code, const char *fmt, ...)
{
    if (s->status)
        return;
    s->status = code;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->error, sizeof s->error, fmt, ap);
    va_end(ap);
}

/* --- events and script ------------------------------------------------------ */

void sim_log_event(sim_instance *s, int robot, const char *event, const char *detail)
{
    s->events_total++;
    for (int i = 0; i < SIM_EVENT_NAMES; i++)
        if (!strcmp(sim_event_names[i], event))
            s->event_kind_count[i]++;
    if (!s->events)
        return;
    fprintf(s->events, "%.6f,", (double)s->t / NS);
    sim_csv_field(s->events, robot < 0 ? "" : s->w->robots[robot].name);
    fputc(',', s->events);
    sim_csv_field(s->events, event);
    fputc(',', s->events);
    sim_csv_field(s->events, detail);
    fputc('\n', s->events);
}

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
    if (c->reset)
        vcart_reset(r->vc, VCART_EXC_ALL, err, sizeof err);
    int rc = VCART_OK;
    if (c->kind == SIM_CMD_BICYCLE) {
        vcart_bicycle_segment seg = {.length = c->length, .velocity = c->velocity,
                                     .acceleration = c->acceleration, .curvature = c->curvature,
                                     .curvature_rate = c->curvature_rate};
        rc = vcart_bicycle(r->vc, &seg, err, sizeof err);
    } else if (c->kind == SIM_CMD_WHEELCHAIR) {
        vcart_wheelchair_segment seg = {.length = c->length, .angle = c->angle,
                                        .velocity = c->velocity, .acceleration = c->acceleration,
                                        .turn_rate = c->turn_rate,
                                        .turn_acceleration = c->turn_accel};
        rc = vcart_wheelchair(r->vc, &seg, err, sizeof err);
    } else if (c->kind == SIM_CMD_STOP) {
        rc = vcart_stop(r->vc, 0, err, sizeof err);
    }
    if (rc == VCART_E_DRIVER)
        fail(s, 3, "robot %s: %s", s->w->robots[r->index].name, err);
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

/* Logs the cart's queued events and runs the script's reactions to them. */
static void drain_events(sim_instance *s, sim_robot_rt *r)
{
    vcart_event ev;
    /* Reactions may raise events of their own; the queue bounds the loop. */
    for (int guard = 0; guard < 256 && vcart_poll_event(r->vc, &ev); guard++) {
        sim_log_event(s, r->index, vcart_event_name(ev.kind), ev.detail);
        if (ev.kind == VCART_EV_BUMPER || ev.kind == VCART_EV_FOLLOWING_ERROR)
            snprintf(r->exception, sizeof r->exception, "%s", vcart_event_name(ev.kind));
        if (!r->script)
            continue;
        sim_trigger on = trigger_of(ev.kind);
        for (int i = 0; i < r->script->ncommands; i++)
            if (r->script->commands[i].on == on)
                apply_command(s, r, &r->script->commands[i]);
    }
}

/* --- creation ------------------------------------------------------------------ */

static int create_robot(sim_instance *s, int i, char *err, size_t errlen)
{
    sim_robot_rt *r = &s->robots[i];
    const world_robot *rb = &s->w->robots[i];
    const world_robot_type *t = &s->w->types[rb->type];
    r->index = i;
    for (int k = 0; k < s->sc->nrobots; k++)
        if (s->sc->robots[k].robot == i)
            r->script = &s->sc->robots[k];

    pmc_sim_def pd = sim_pmc_def_from_type(t);
    r->link = (sim_pmc_link){.plant = s->plant, .robot = i};
    pmc_sim_io io = sim_pmc_plant_io(&r->link);
    if (pmc_sim_check_def(&pd, err, errlen))
        return -1;
    if (!(r->pmc = pmc_sim_create(&pd, &io))) {
        snprintf(err, errlen, "robot %s: cannot create its PMC board", rb->name);
        return -1;
    }
    vcart_def vd;
    sim_vcart_def_from_type(&vd, t);
    if (!(r->vc = vcart_create(&vd, r->pmc, err, errlen)))
        return -1;
    vcart_set_pose(r->vc, rb->x, rb->y, rb->yaw);
    r->pmc_period = llround(pmc_sample_period(r->pmc) * 1e9);
    r->vc_period = llround(vcart_period(r->vc) * 1e9);
    r->next_pmc = 0;
    r->next_vc = 0;
    return 0;
}

int sim_instance_create(sim_instance *s, const sim_scenario *sc, const world_db *w,
                        char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    s->sc = sc;
    s->w = w;
    s->end = llround(sc->duration * 1e9);
    s->dt = period_ns(sc->physics_rate);

    plant_override *ov = calloc((size_t)(w->nrobots ? w->nrobots : 1), sizeof *ov);
    if (!ov) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (int i = 0; i < w->nrobots; i++)
        ov[i] = plant_override_none();
    for (int k = 0; k < sc->nrobots; k++)
        ov[sc->robots[k].robot] = sc->robots[k].plant;
    plant_def pdef = plant_default_def();
    pdef.dt = (double)s->dt / NS;
    pdef.overrides = ov;
    s->plant = plant_create(w, &pdef, err, errlen);
    free(ov);
    if (!s->plant)
        return -1;

    s->robots = calloc((size_t)(w->nrobots ? w->nrobots : 1), sizeof *s->robots);
    if (!s->robots) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    s->nrobots = w->nrobots;
    for (int i = 0; i < w->nrobots; i++)
        if (create_robot(s, i, err, errlen))
            return -1;

    if (!(s->scene = sensors_scene_create(w, err, errlen)))
        return -1;
    if (!(s->sensors = sensors_sim_create(w, s->scene, sc->seed, err, errlen)))
        return -1;
    return 0;
}

void sim_instance_destroy(sim_instance *s)
{
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        vcart_destroy(r->vc);
        pmc_sim_destroy(r->pmc);
        sim_path_free(&r->truth);
        sim_path_free(&r->est);
        sim_path_free(&r->cmd);
    }
    free(s->robots);
    if (s->sensors)
        sensors_sim_destroy(s->sensors);
    if (s->scene)
        sensors_scene_destroy(s->scene);
    if (s->plant)
        plant_destroy(s->plant);
    memset(s, 0, sizeof *s);
}

/* --- the clock ------------------------------------------------------------------ */

static int64_t sensors_due(const sim_instance *s)
{
    if (!s->sensors)
        return INT64_MAX;
    double next = sensors_next_time(s->sensors);
    return isfinite(next) ? (int64_t)ceil(next * 1e9 - 0.5) : INT64_MAX;
}

/* The earliest instant any module is due. */
static int64_t next_instant(const sim_instance *s)
{
    int64_t t = s->physics_t + s->dt;
    for (int i = 0; i < s->nrobots; i++) {
        if (s->robots[i].next_pmc < t)
            t = s->robots[i].next_pmc;
        if (s->robots[i].next_vc < t)
            t = s->robots[i].next_vc;
    }
    if (s->hooks.next_log < t)
        t = s->hooks.next_log;
    if (s->hooks.next_frame < t)
        t = s->hooks.next_frame;
    int64_t st = sensors_due(s);
    /* A sensor overdue by rounding runs at the next nanosecond, never twice at one. */
    if (st <= s->t)
        st = s->t + 1;
    return st < t ? st : t;
}

static void update_scene(sim_instance *s)
{
    for (int i = 0; i < s->nrobots; i++) {
        double x, y, yaw;
        bool bumper[WORLD_ZONES];
        plant_pose(s->plant, i, &x, &y, &yaw);
        plant_bumpers(s->plant, i, bumper);
        sensors_scene_set_pose(s->scene, i, x, y, yaw);
        for (int z = 0; z < WORLD_ZONES; z++)
            sensors_set_contact(s->sensors, i, z, bumper[z]);
    }
    /* Embree's tree follows only when a sensor due now casts rays. */
    sensors_scene_commit_poses(s->scene);
}

/* Runs every module due at instant t (see the order at the top). */
static void run_instant(sim_instance *s, int64_t t)
{
    char err[512];
    s->t = t;
    if (t == s->physics_t + s->dt) {
        if (plant_step(s->plant, err, sizeof err)) {
            fail(s, 3, "%s", err);
            return;
        }
        s->physics_t = t;
    }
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
            if (llround(c->at * 1e9) > t)
                break;
            apply_command(s, r, c);
            r->next_timed++;
            drain_events(s, r);
        }
    }
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        if (r->next_pmc == t) {
            /* The glue extrapolates the encoders from the last physics step to t. */
            r->link.time = (double)t / NS;
            pmc_sim_sample(r->pmc);
            r->next_pmc += r->pmc_period;
        }
    }
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        if (r->next_vc != t)
            continue;
        bool bumper[WORLD_ZONES];
        plant_bumpers(s->plant, i, bumper);
        unsigned mask = 0;
        for (int z = 0; z < WORLD_ZONES; z++)
            mask |= bumper[z] ? 1u << z : 0u;
        double ts = (double)t / NS;
        if (vcart_set_bumpers(r->vc, ts, mask, err, sizeof err) == VCART_E_DRIVER ||
            vcart_cycle(r->vc, ts, err, sizeof err) == VCART_E_DRIVER)
            fail(s, 3, "robot %s: %s", s->w->robots[i].name, err);
        if (!vcart_exceptions(r->vc))
            r->exception[0] = '\0';
        drain_events(s, r);
        r->next_vc += r->vc_period;
    }
    if (s->sensors && sensors_due(s) <= t) {
        update_scene(s);
        sensors_step(s->sensors, (double)t / NS);
        if (s->hooks.on_sensors)
            s->hooks.on_sensors(s, s->hooks.ctx);
    }
    if (s->hooks.next_log == t) {
        if (s->hooks.on_log)
            s->hooks.on_log(s, s->hooks.ctx);
        s->hooks.next_log += s->hooks.log_period;
    }
    if (s->hooks.next_frame == t) {
        if (s->hooks.on_frame)
            s->hooks.on_frame(s, s->hooks.ctx);
        s->hooks.next_frame += s->hooks.frame_period;
    }
}

int sim_instance_advance(sim_instance *s, int64_t until)
{
    if (!s->started) {
        s->started = true;
        s->physics_t = 0;
        s->t = -1;
        run_instant(s, 0);
    }
    while (!s->status) {
        int64_t t = next_instant(s);
        if (t > until)
            break;
        run_instant(s, t);
        if (s->stop && *s->stop) {
            fail(s, 4, "interrupted at t = %.3f s", (double)s->t / NS);
            break;
        }
    }
    return s->status;
}
