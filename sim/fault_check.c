/*
 * fault_check.c - what a fault may be: its kind's word, the targets each
 * kind acts on, the ranges of its parameters, which faults contradict each
 * other on one target, and a fault's own random stream. The scenario's
 * `faults:` and sim_add_fault() both check through here.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fault_priv.h"

/* What a kind acts on. */
typedef enum target_class {
    ON_SENSOR, /* any sensor */
    ON_RANGE,  /* an ideal range sensor, a sonar or a laser */
    ON_SONAR,
    ON_LASER,
    ON_AXIS, /* drive_left, drive_right, steering */
    ON_STEERING,
    ON_ZONE, /* front, rear, left, right */
    ON_PMC,
    ON_PMC_AXIS, /* pmc or an axis */
    ON_VCART,
} target_class;

static const struct {
    const char *name;
    target_class on;
} kinds[SIM_FAULT_KINDS] = {
    [SIM_FAULT_DROPOUT] = {"dropout", ON_SENSOR},
    [SIM_FAULT_STUCK] = {"stuck", ON_SENSOR},
    [SIM_FAULT_BIAS] = {"bias", ON_RANGE},
    [SIM_FAULT_NOISE] = {"noise", ON_RANGE},
    [SIM_FAULT_PHANTOM] = {"phantom", ON_SONAR},
    [SIM_FAULT_BLIND] = {"blind", ON_LASER},
    [SIM_FAULT_LOST_COUNTS] = {"lost_counts", ON_AXIS},
    [SIM_FAULT_FROZEN] = {"frozen", ON_AXIS},
    [SIM_FAULT_SIGN_FLIP] = {"sign_flip", ON_AXIS},
    [SIM_FAULT_STALL] = {"stall", ON_AXIS},
    [SIM_FAULT_SATURATION] = {"saturation", ON_AXIS},
    [SIM_FAULT_DEAD] = {"dead", ON_AXIS},
    [SIM_FAULT_STEERING_STUCK] = {"steering_stuck", ON_STEERING},
    [SIM_FAULT_BUMPER_PRESSED] = {"bumper_pressed", ON_ZONE},
    [SIM_FAULT_BUMPER_RELEASED] = {"bumper_released", ON_ZONE},
    [SIM_FAULT_RESET] = {"reset", ON_PMC},
    [SIM_FAULT_REFUSE] = {"refuse", ON_PMC_AXIS},
    [SIM_FAULT_LATE] = {"late", ON_VCART},
    [SIM_FAULT_JITTER] = {"jitter", ON_VCART},
    [SIM_FAULT_SKIP] = {"skip", ON_VCART},
};

static const char *const axis_names[WORLD_AXES] = {"drive_left", "drive_right", "steering"};
static const char *const zone_names[WORLD_ZONES] = {"front", "rear", "left", "right"};

const char *sim_fault_kind_name(sim_fault_kind k)
{
    return (unsigned)k < SIM_FAULT_KINDS ? kinds[k].name : NULL;
}

sim_fault_def sim_fault_default_def(void)
{
    return (sim_fault_def){.kind = SIM_FAULT_DROPOUT,
                           .at = 0,
                           .until = INFINITY,
                           .probability = 1,
                           .offset = 0,
                           .scale = 1,
                           .sigma = NAN,
                           .rate = NAN,
                           .from = NAN,
                           .to = NAN,
                           .torque = NAN,
                           .u_max = NAN,
                           .delay = NAN,
                           .jitter = NAN};
}

void sim_fault_default_name(const sim_fault_def *d, char *out, size_t len)
{
    const char *k = sim_fault_kind_name(d->kind);
    int n = snprintf(out, len, "%s.%s", d->target, k ? k : "?");
    /* Too long for a name: the kind alone. */
    if (n < 0 || (size_t)n >= len)
        snprintf(out, len, "%s", k ? k : "?");
}

static int name_index(const char *const *names, int n, const char *s)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(names[i], s))
            return i;
    return -1;
}

static bool range_kind(world_sensor_kind k)
{
    return k == WORLD_SENSOR_IDEAL || k == WORLD_SENSOR_SONAR || k == WORLD_SENSOR_LASER;
}

/* The sensor a sensor fault names, of the kind it needs. */
static int sensor_target(const sim_fault_def *d, target_class on, const sim_fault_sensors *sl,
                         int *target, char *why, size_t len)
{
    for (int k = 0; k < sl->n; k++) {
        const world_sensor_def *sd = sl->get(sl->ctx, k);
        if (!sd || strcmp(sd->name, d->target))
            continue;
        bool fits = on == ON_SENSOR || (on == ON_RANGE && range_kind(sd->kind)) ||
                    (on == ON_SONAR && sd->kind == WORLD_SENSOR_SONAR) ||
                    (on == ON_LASER && sd->kind == WORLD_SENSOR_LASER);
        if (!fits) {
            static const char *const need[] = {"", "a range sensor, a sonar or a laser", "a sonar",
                                               "a laser"};
            snprintf(why, len, "kind '%s' acts on %s: sensor '%s' is not one", kinds[d->kind].name,
                     need[on], d->target);
            return -1;
        }
        *target = k;
        return 0;
    }
    char names[768] = "";
    size_t used = 0;
    for (int k = 0; k < sl->n && used < sizeof names; k++) {
        const world_sensor_def *sd = sl->get(sl->ctx, k);
        if (sd)
            used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "",
                                     sd->name);
    }
    snprintf(why, len, "no sensor '%s' on the robot for kind '%s' (its sensors: %s)", d->target,
             kinds[d->kind].name, names[0] ? names : "none");
    return -1;
}

static int resolve_target(const sim_fault_def *d, const sim_fault_sensors *sl, int *target,
                          char *why, size_t len)
{
    target_class on = kinds[d->kind].on;
    const char *k = kinds[d->kind].name;
    *target = -1;
    switch (on) {
    case ON_SENSOR:
    case ON_RANGE:
    case ON_SONAR:
    case ON_LASER:
        return sensor_target(d, on, sl, target, why, len);
    case ON_AXIS:
    case ON_PMC_AXIS:
        *target = name_index(axis_names, WORLD_AXES, d->target);
        if (*target >= 0 || (on == ON_PMC_AXIS && !strcmp(d->target, "pmc")))
            return 0;
        snprintf(why, len,
                 "kind '%s' acts on %san axis (drive_left, drive_right, steering), "
                 "not '%s'",
                 k, on == ON_PMC_AXIS ? "the board (pmc) or " : "", d->target);
        return -1;
    case ON_STEERING:
        *target = WORLD_AXIS_STEER;
        if (!strcmp(d->target, "steering"))
            return 0;
        snprintf(why, len, "kind '%s' acts on the steering (target steering), not '%s'", k,
                 d->target);
        return -1;
    case ON_ZONE:
        if ((*target = name_index(zone_names, WORLD_ZONES, d->target)) >= 0)
            return 0;
        snprintf(why, len,
                 "kind '%s' acts on a bumper zone (front, rear, left, right), not "
                 "'%s'",
                 k, d->target);
        return -1;
    case ON_PMC:
    case ON_VCART: {
        const char *want = on == ON_PMC ? "pmc" : "vcart";
        if (!strcmp(d->target, want))
            return 0;
        snprintf(why, len, "kind '%s' acts on %s (target %s), not '%s'", k,
                 on == ON_PMC ? "the PMC board" : "the virtual cart's control cycle", want,
                 d->target);
        return -1;
    }
    }
    return -1;
}

/* A parameter within lo..hi (open at lo when open_lo, at hi when open_hi). */
static int param(double v, const char *name, double lo, double hi, bool open_lo, bool open_hi,
                 const char *unit, char *why, size_t len)
{
    bool ok = isfinite(v) && (open_lo ? v > lo : v >= lo) && (open_hi ? v < hi : v <= hi);
    if (ok)
        return 0;
    if (isnan(v)) {
        snprintf(why, len, "missing '%s' (%s)", name, unit[0] ? unit : "a number");
        return -1;
    }
    snprintf(why, len, "'%s' is %g %s: it must be a finite number %s %g and %s %g %s", name, v,
             unit, open_lo ? "above" : "from", lo, open_hi ? "below" : "up to", hi, unit);
    return -1;
}

static int check_params(const sim_fault_def *d, double period, char *why, size_t len)
{
    switch (d->kind) {
    case SIM_FAULT_DROPOUT:
    case SIM_FAULT_SKIP:
        return param(d->probability, "probability", 0, 1, true, false, "", why, len);
    case SIM_FAULT_BIAS:
        return param(d->offset, "offset", -1e3, 1e3, false, false, "m", why, len) ||
               param(d->scale, "scale", 0, 1e3, true, false, "", why, len);
    case SIM_FAULT_NOISE:
        return param(d->sigma, "sigma", 0, 1e3, true, false, "m", why, len);
    case SIM_FAULT_PHANTOM:
        return param(d->rate, "rate", 0, 1e6, true, false, "Hz", why, len);
    case SIM_FAULT_LOST_COUNTS:
        return param(d->rate, "rate", 0, 1, true, false, "(a fraction of the counts)", why, len);
    case SIM_FAULT_BLIND:
        if (param(d->from, "from", -M_PI, M_PI, false, false, "rad", why, len) ||
            param(d->to, "to", -M_PI, M_PI, false, false, "rad", why, len))
            return -1;
        if (!(d->from < d->to)) {
            snprintf(why, len, "'from' (%g rad) must be below 'to' (%g rad)", d->from, d->to);
            return -1;
        }
        return 0;
    case SIM_FAULT_STALL:
        return param(d->torque, "torque", 0, 1e5, true, false, "N m", why, len);
    case SIM_FAULT_SATURATION:
        return param(d->u_max, "u_max", 0, 1, false, true, "", why, len);
    case SIM_FAULT_LATE:
        return param(d->delay, "delay", 0, period, true, true, "s", why, len);
    case SIM_FAULT_JITTER:
        return param(d->jitter, "jitter", 0, period, true, true, "s", why, len);
    default:
        return 0;
    }
}

int sim_fault_check(const sim_fault_def *d, const sim_fault_sensors *sl, double cycle_period,
                    int *target, char *why, size_t len)
{
    if ((unsigned)d->kind >= SIM_FAULT_KINDS) {
        snprintf(why, len, "unknown kind %d", (int)d->kind);
        return -1;
    }
    if (!isfinite(d->at) || d->at < 0 || d->at > 1e7) {
        snprintf(why, len, "'at' is %g s: it must be a finite time from 0 to 1e7 s", d->at);
        return -1;
    }
    if (isnan(d->until) || d->until == -INFINITY || !(d->until > d->at)) {
        snprintf(why, len,
                 "'until' (%g s) must come after 'at' (%g s), or be left out (for "
                 "ever)",
                 d->until, d->at);
        return -1;
    }
    return resolve_target(d, sl, target, why, len) || check_params(d, cycle_period, why, len) ? -1
                                                                                              : 0;
}

/* Kinds that add to one another on a target: the value faults of a range. */
static bool combines(sim_fault_kind k)
{
    return k == SIM_FAULT_BIAS || k == SIM_FAULT_NOISE || k == SIM_FAULT_PHANTOM ||
           k == SIM_FAULT_BLIND || k == SIM_FAULT_RESET;
}

bool sim_fault_conflict(const sim_fault_def *a, const sim_fault_def *b)
{
    if (a->robot != b->robot || strcmp(a->target, b->target))
        return false;
    if (combines(a->kind) && combines(b->kind) && a->kind != b->kind)
        return false;
    /* A reset is an instant: it contradicts nothing, not even another. */
    if (a->kind == SIM_FAULT_RESET || b->kind == SIM_FAULT_RESET)
        return false;
    return a->at < b->until && b->at < a->until;
}

uint64_t sim_fault_next(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

double sim_fault_uniform(uint64_t *state)
{
    return (double)(sim_fault_next(state) >> 11) * 0x1.0p-53;
}

double sim_fault_normal(uint64_t *state)
{
    double u = 1.0 - sim_fault_uniform(state), v = sim_fault_uniform(state);
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}
