/*
 * fault.c - an instance's faults: the list (the scenario's and those added
 * through sim.h), their starts and ends on the clock with their events, and
 * the seams where they act: the board's io (encoders, amplifiers) wrapped
 * around the plant's, the plant's brakes, the board's reset and refusals,
 * the bumper inputs and the virtual cart's control cycle. The readings are
 * falsified in fault_sensors.c.
 *
 * Without an active fault every seam passes what it is given unchanged, so
 * that a run without faults is the run it was; each fault draws from a
 * stream of its own, seeded from the instance's seed, its robot and its
 * name, so that adding one changes no other stream.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fault_priv.h"
#include "sim_priv.h"

/* --- the board's io -------------------------------------------------------------- */

/* Counts the wire passes on: with a fault on the axis, d falsified. */
static int32_t encoder_fault(sim_fault_rt *f, int32_t d)
{
    switch (f->def.kind) {
    case SIM_FAULT_FROZEN:
        return 0;
    case SIM_FAULT_SIGN_FLIP:
        return -d;
    case SIM_FAULT_LOST_COUNTS: {
        int64_t n = d < 0 ? -(int64_t)d : d, lost = 0;
        /* Each count is lost on its own draw; a jump too long to draw one by
           one (a robot placed by hand) loses its expected share. */
        if (n > 100000)
            lost = llround((double)n * f->def.rate);
        else
            for (int64_t i = 0; i < n; i++)
                lost += sim_fault_uniform(&f->rng) < f->def.rate;
        return (int32_t)(d < 0 ? d + lost : d - lost);
    }
    default:
        return d;
    }
}

static int32_t wire_read(void *ctx, int axis)
{
    sim_fault_wire *w = ctx;
    int32_t c = w->inner.read_encoder ? w->inner.read_encoder(w->inner.ctx, axis) : 0;
    if (axis < 0 || axis >= WORLD_AXES)
        return c;
    /* The chip's count moves by what the encoder moved, on 32 bits. */
    uint32_t raw = (uint32_t)c;
    if (!w->seen[axis]) {
        w->seen[axis] = true;
        w->raw[axis] = w->reported[axis] = raw;
        return c;
    }
    int32_t d = (int32_t)(raw - w->raw[axis]);
    w->raw[axis] = raw;
    if (w->enc[axis] >= 0)
        d = encoder_fault(&w->owner->f[w->enc[axis]], d);
    w->reported[axis] += (uint32_t)d;
    return (int32_t)w->reported[axis];
}

static void wire_write(void *ctx, int axis, double u)
{
    sim_fault_wire *w = ctx;
    if (axis >= 0 && axis < WORLD_AXES && w->amp[axis] >= 0) {
        const sim_fault_def *d = &w->owner->f[w->amp[axis]].def;
        if (d->kind == SIM_FAULT_DEAD)
            u = 0;
        else
            u = u > d->u_max ? d->u_max : u < -d->u_max ? -d->u_max : u;
    }
    if (w->inner.write_output)
        w->inner.write_output(w->inner.ctx, axis, u);
}

pmc_sim_io sim_faults_wire(sim_instance *s, int robot, pmc_sim_io inner)
{
    sim_fault_wire *w = &s->faults->wire[robot];
    w->owner = s->faults;
    w->inner = inner;
    return (pmc_sim_io){.ctx = w, .read_encoder = wire_read, .write_output = wire_write};
}

/* --- life cycle ---------------------------------------------------------------------- */

sim_status sim_faults_create(sim_instance *s, char *err, size_t errlen)
{
    int n = s->w->nrobots ? s->w->nrobots : 1;
    sim_faults *F = calloc(1, sizeof *F);
    if (F) {
        F->wire = calloc((size_t)n, sizeof *F->wire);
        F->nominal = calloc((size_t)n, sizeof *F->nominal);
    }
    if (!F || !F->wire || !F->nominal) {
        if (F) {
            free(F->wire);
            free(F->nominal);
        }
        free(F);
        sim_say(err, errlen, "out of memory");
        return SIM_E_NOMEM;
    }
    for (int i = 0; i < n; i++)
        for (int a = 0; a < WORLD_AXES; a++)
            F->wire[i].enc[a] = F->wire[i].amp[a] = -1;
    s->faults = F;
    return SIM_OK;
}

void sim_faults_destroy(sim_instance *s)
{
    sim_faults *F = s->faults;
    if (!F)
        return;
    for (int k = 0; k < F->n; k++)
        if (F->f[k].has_held)
            sensors_reading_free(&F->f[k].held);
    free(F->f);
    free(F->wire);
    free(F->nominal);
    free(F);
    s->faults = NULL;
}

/* --- adding ---------------------------------------------------------------------------- */

static const world_sensor_def *slot_sensor(const void *ctx, int k)
{
    const sim_fault_wire *w = ctx;
    return sensors_def(w->sensors, w->robot, k);
}

static uint64_t fnv1a(const char *s)
{
    uint64_t h = 0xcbf29ce484222325u;
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 0x100000001b3u;
    return h;
}

static int64_t window_ns(double t)
{
    return isinf(t) || t > 9.2e9 ? INT64_MAX : sim_ns(t);
}

sim_status sim_add_fault(sim_instance *s, const sim_fault_def *def, int *id, char *err,
                         size_t errlen)
{
    if (!s || !def) {
        sim_say(err, errlen, "sim_add_fault: no instance or no fault");
        return SIM_E_ARG;
    }
    if (def->robot < 0 || def->robot >= s->nrobots) {
        sim_say(err, errlen, "fault '%s': no robot %d (the world has %d)", def->name, def->robot,
                s->nrobots);
        return SIM_E_ARG;
    }
    sim_faults *F = s->faults;
    sim_fault_def d = *def;
    d.name[sizeof d.name - 1] = '\0';
    d.target[sizeof d.target - 1] = '\0';
    snprintf(d.robot_name, sizeof d.robot_name, "%s", s->w->robots[d.robot].name);
    if (!d.name[0])
        sim_fault_default_name(&d, d.name, sizeof d.name);
    /* The robot's sensor slots as they are now, mounted ones included. */
    sim_fault_wire *w = &F->wire[d.robot];
    w->sensors = s->sensors;
    w->robot = d.robot;
    sim_fault_sensors sl = {.n = sensors_count(s->sensors, d.robot), .get = slot_sensor, .ctx = w};
    int target;
    char why[1024];
    if (sim_fault_check(&d, &sl, vcart_period(s->robots[d.robot].vc), &target, why, sizeof why)) {
        sim_say(err, errlen, "fault '%s' of robot '%s': %s", d.name, d.robot_name, why);
        return SIM_E_ARG;
    }
    for (int k = 0; k < F->n; k++) {
        const sim_fault_rt *o = &F->f[k];
        if (!strcmp(o->def.name, d.name)) {
            sim_say(err, errlen, "fault '%s': a fault of that name exists already", d.name);
            return SIM_E_ARG;
        }
        if (o->phase != SIM_FAULT_OVER && sim_fault_conflict(&o->def, &d)) {
            sim_say(err, errlen,
                    "fault '%s' (%s) contradicts fault '%s' (%s) on %s of robot "
                    "'%s' at overlapping times",
                    d.name, sim_fault_kind_name(d.kind), o->def.name,
                    sim_fault_kind_name(o->def.kind), d.target, d.robot_name);
            return SIM_E_ARG;
        }
    }
    if (F->n == F->cap) {
        int cap = F->cap ? 2 * F->cap : 8;
        sim_fault_rt *a = realloc(F->f, sizeof *a * (size_t)cap);
        if (!a) {
            sim_say(err, errlen, "out of memory");
            return SIM_E_NOMEM;
        }
        F->f = a;
        F->cap = cap;
    }
    sim_fault_rt *f = &F->f[F->n];
    *f = (sim_fault_rt){.def = d,
                        .target = target,
                        .at = window_ns(d.at),
                        .until = window_ns(d.until),
                        .phase = SIM_FAULT_PENDING,
                        .last_t = -1};
    /* Its own stream: the seed, then its robot and its name. */
    f->rng = s->seed ^ fnv1a(d.robot_name);
    sim_fault_next(&f->rng);
    f->rng ^= fnv1a(d.name);
    if (id)
        *id = F->n;
    F->n++;
    return SIM_OK;
}

sim_status sim_faults_add_scenario(sim_instance *s, char *err, size_t errlen)
{
    for (int k = 0; s->sc && k < s->sc->nfaults; k++) {
        const sim_fault_def *d = &s->sc->faults[k];
        char why[1024];
        sim_status st = sim_add_fault(s, d, NULL, why, sizeof why);
        if (st) {
            sim_say(err, errlen, "%s:%d:%d: %s", s->sc->path, d->line, d->col, why);
            return st == SIM_E_ARG ? SIM_E_INPUT : st;
        }
    }
    return SIM_OK;
}

/* --- the clock ------------------------------------------------------------------------- */

int64_t sim_faults_due(const sim_instance *s)
{
    const sim_faults *F = s->faults;
    int64_t due = INT64_MAX;
    for (int k = 0; k < F->n; k++) {
        const sim_fault_rt *f = &F->f[k];
        int64_t t = f->phase == SIM_FAULT_PENDING  ? f->at
                    : f->phase == SIM_FAULT_ACTIVE ? f->until
                                                   : INT64_MAX;
        /* Added after its time: at the next instant. */
        if (t <= s->t)
            t = s->t + 1;
        if (t < due)
            due = t;
    }
    return due;
}

/* How late the next control cycle of a robot runs, ns. */
static int64_t lateness(sim_faults *F, int robot)
{
    for (int k = 0; k < F->n; k++) {
        sim_fault_rt *f = &F->f[k];
        if (f->phase != SIM_FAULT_ACTIVE || f->def.robot != robot)
            continue;
        if (f->def.kind == SIM_FAULT_LATE)
            return sim_ns(f->def.delay);
        if (f->def.kind == SIM_FAULT_JITTER)
            return sim_ns(sim_fault_uniform(&f->rng) * f->def.jitter);
    }
    return 0;
}

static void schedule_cycle(sim_instance *s, int robot)
{
    int64_t next = s->faults->nominal[robot] + lateness(s->faults, robot);
    s->robots[robot].next_vc = next > s->t ? next : s->t + 1;
}

bool sim_faults_cycle(sim_instance *s, int robot, int64_t *own)
{
    sim_faults *F = s->faults;
    bool run = true;
    for (int k = 0; k < F->n; k++) {
        sim_fault_rt *f = &F->f[k];
        if (f->phase == SIM_FAULT_ACTIVE && f->def.robot == robot && f->def.kind == SIM_FAULT_SKIP)
            run = !(f->def.probability >= 1 || sim_fault_uniform(&f->rng) < f->def.probability);
    }
    /* A cycle runs at its own time or less than a period after it; any other
       own time (an instance restored from a snapshot) is the present one. */
    int64_t period = s->robots[robot].vc_period;
    if (F->nominal[robot] > s->t || F->nominal[robot] <= s->t - period)
        F->nominal[robot] = s->t;
    *own = F->nominal[robot];
    F->nominal[robot] += period;
    schedule_cycle(s, robot);
    return run;
}

void sim_faults_bumpers(const sim_instance *s, int robot, bool bumper[WORLD_ZONES])
{
    const sim_faults *F = s->faults;
    for (int k = 0; k < F->n; k++) {
        const sim_fault_rt *f = &F->f[k];
        if (f->phase == SIM_FAULT_ACTIVE && f->def.robot == robot &&
            (f->def.kind == SIM_FAULT_BUMPER_PRESSED || f->def.kind == SIM_FAULT_BUMPER_RELEASED))
            bumper[f->target] = f->def.kind == SIM_FAULT_BUMPER_PRESSED;
    }
}

/* The board refuses the commands of every axis an active refusal names. */
static void update_refusal(sim_instance *s, int robot)
{
    unsigned mask = 0;
    for (int k = 0; k < s->faults->n; k++) {
        const sim_fault_rt *f = &s->faults->f[k];
        if (f->phase == SIM_FAULT_ACTIVE && f->def.robot == robot &&
            f->def.kind == SIM_FAULT_REFUSE)
            mask |= f->target < 0 ? (1u << PMC_AXES) - 1u : 1u << f->target;
    }
    pmc_sim_refuse_commands(s->robots[robot].pmc, mask);
}

/* The parameters of a fault's start event, SI units, as key=value words. */
static void describe(const sim_fault_def *d, char *out, size_t len)
{
    switch (d->kind) {
    case SIM_FAULT_DROPOUT:
    case SIM_FAULT_SKIP:
        snprintf(out, len, " probability=%g", d->probability);
        break;
    case SIM_FAULT_BIAS:
        snprintf(out, len, " offset=%g scale=%g", d->offset, d->scale);
        break;
    case SIM_FAULT_NOISE:
        snprintf(out, len, " sigma=%g", d->sigma);
        break;
    case SIM_FAULT_PHANTOM:
    case SIM_FAULT_LOST_COUNTS:
        snprintf(out, len, " rate=%g", d->rate);
        break;
    case SIM_FAULT_BLIND:
        snprintf(out, len, " from=%g to=%g", d->from, d->to);
        break;
    case SIM_FAULT_STALL:
        snprintf(out, len, " torque=%g", d->torque);
        break;
    case SIM_FAULT_SATURATION:
        snprintf(out, len, " u_max=%g", d->u_max);
        break;
    case SIM_FAULT_LATE:
        snprintf(out, len, " delay=%g", d->delay);
        break;
    case SIM_FAULT_JITTER:
        snprintf(out, len, " jitter=%g", d->jitter);
        break;
    default:
        out[0] = '\0';
        break;
    }
}

static void log_fault(sim_instance *s, const sim_fault_rt *f, bool start)
{
    const sim_fault_def *d = &f->def;
    char params[128], until[64], detail[512];
    describe(d, params, sizeof params);
    if (isinf(d->until))
        snprintf(until, sizeof until, "for ever");
    else
        snprintf(until, sizeof until, "until=%g", d->until);
    if (start)
        snprintf(detail, sizeof detail, "start %s: %s on %s%s %s", d->name,
                 sim_fault_kind_name(d->kind), d->target, params, until);
    else
        snprintf(detail, sizeof detail, "end %s: %s on %s", d->name, sim_fault_kind_name(d->kind),
                 d->target);
    sim_log_event(s, d->robot, "fault", detail);
}

static void fault_end(sim_instance *s, int k)
{
    sim_fault_rt *f = &s->faults->f[k];
    const sim_fault_def *d = &f->def;
    sim_fault_wire *w = &s->faults->wire[d->robot];
    f->phase = SIM_FAULT_OVER;
    switch (d->kind) {
    case SIM_FAULT_STUCK:
        if (f->has_held)
            sensors_reading_free(&f->held);
        f->has_held = false;
        break;
    case SIM_FAULT_LOST_COUNTS:
    case SIM_FAULT_FROZEN:
    case SIM_FAULT_SIGN_FLIP:
        w->enc[f->target] = -1;
        break;
    case SIM_FAULT_SATURATION:
    case SIM_FAULT_DEAD:
        w->amp[f->target] = -1;
        break;
    case SIM_FAULT_STALL:
    case SIM_FAULT_STEERING_STUCK:
        plant_set_brake(s->plant, d->robot, f->target, 0);
        break;
    case SIM_FAULT_REFUSE:
        update_refusal(s, d->robot);
        break;
    case SIM_FAULT_LATE:
    case SIM_FAULT_JITTER:
        if (!s->robots[d->robot].detached)
            schedule_cycle(s, d->robot);
        break;
    default:
        break;
    }
    log_fault(s, f, false);
}

static void fault_start(sim_instance *s, int k)
{
    sim_fault_rt *f = &s->faults->f[k];
    const sim_fault_def *d = &f->def;
    sim_fault_wire *w = &s->faults->wire[d->robot];
    f->phase = SIM_FAULT_ACTIVE;
    log_fault(s, f, true);
    switch (d->kind) {
    case SIM_FAULT_STUCK: {
        /* The reading of the start is the one repeated (the next one if none yet). */
        const sensors_reading *rd = sensors_get(s->sensors, d->robot, f->target);
        f->has_held = rd && rd->t >= 0 && sensors_reading_copy(&f->held, rd) == 0;
        break;
    }
    case SIM_FAULT_LOST_COUNTS:
    case SIM_FAULT_FROZEN:
    case SIM_FAULT_SIGN_FLIP:
        w->enc[f->target] = k;
        break;
    case SIM_FAULT_SATURATION:
    case SIM_FAULT_DEAD:
        w->amp[f->target] = k;
        break;
    case SIM_FAULT_STALL:
        plant_set_brake(s->plant, d->robot, f->target, d->torque);
        break;
    case SIM_FAULT_STEERING_STUCK:
        plant_set_brake(s->plant, d->robot, f->target, SIM_FAULT_JAM_TORQUE);
        break;
    case SIM_FAULT_RESET:
        /* Every chip as after a loss of power: an instant, over as it starts. */
        pmc_sim_reset(s->robots[d->robot].pmc);
        fault_end(s, k);
        break;
    case SIM_FAULT_REFUSE:
        update_refusal(s, d->robot);
        break;
    case SIM_FAULT_LATE:
    case SIM_FAULT_JITTER:
        if (!s->robots[d->robot].detached)
            schedule_cycle(s, d->robot);
        break;
    default:
        break;
    }
}

void sim_faults_run(sim_instance *s)
{
    sim_faults *F = s->faults;
    /* Ends first: a fault that follows another on its target starts clean. */
    for (int k = 0; k < F->n; k++)
        if (F->f[k].phase == SIM_FAULT_ACTIVE && F->f[k].until <= s->t)
            fault_end(s, k);
    for (int k = 0; k < F->n; k++)
        if (F->f[k].phase == SIM_FAULT_PENDING && F->f[k].at <= s->t)
            fault_start(s, k);
}

sim_status sim_remove_fault(sim_instance *s, int id)
{
    if (!s || id < 0 || id >= s->faults->n)
        return SIM_E_ARG;
    sim_fault_rt *f = &s->faults->f[id];
    if (f->phase == SIM_FAULT_ACTIVE)
        fault_end(s, id);
    f->phase = SIM_FAULT_OVER;
    return SIM_OK;
}

int sim_faults_active(const sim_instance *s, int robot, char *buf, size_t len)
{
    if (buf && len)
        buf[0] = '\0';
    if (!s || !s->faults)
        return 0;
    int n = 0;
    size_t used = 0;
    for (int k = 0; k < s->faults->n; k++) {
        const sim_fault_rt *f = &s->faults->f[k];
        if (f->phase != SIM_FAULT_ACTIVE || f->def.robot != robot)
            continue;
        if (buf && used < len)
            used += (size_t)snprintf(buf + used, len - used, "%s%s", n ? "+" : "", f->def.name);
        n++;
    }
    return n;
}
