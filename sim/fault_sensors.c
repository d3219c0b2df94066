/*
 * fault_sensors.c - the sensor faults, acting on a reading between its
 * sample and its readers (controllers, the script's conditions, callbacks,
 * writers): a dropout empties it, a stuck sensor repeats the reading of its
 * start, a bias scales and shifts its ranges, extra noise adds a normal
 * deviate to them, a sonar's phantom returns come at a rate, a laser's
 * blinded sector returns nothing. The sensor's own state (noise streams,
 * echo memory, line crossings) is untouched: the next sample is the
 * sensor's own again.
 */
#include <math.h>
#include <string.h>

#include "fault_priv.h"
#include "sim_priv.h"

/* What a sample that returned nothing reports. */
static void blank(sensors_reading *r)
{
    r->range = NAN;
    for (int i = 0; i < r->nbeams; i++) {
        r->ranges[i] = NAN;
        r->intensities[i] = 0;
    }
    r->nechoes = 0;
    r->contact = false;
    r->contact_obstacle = r->contact_robot = -1;
    r->on_line = false;
    r->found = false;
}

/* The values of held, at the time and mount of the new sample r. */
static void repeat(sensors_reading *r, const sensors_reading *held)
{
    r->range = held->range;
    int nb = r->nbeams < held->nbeams ? r->nbeams : held->nbeams;
    for (int i = 0; i < nb; i++) {
        r->ranges[i] = held->ranges[i];
        r->intensities[i] = held->intensities[i];
    }
    /* A sonar's train, within the room the sensor gave it. */
    if (r->echoes) {
        r->nechoes = held->nechoes < SENSORS_ECHO_ROOM ? held->nechoes : SENSORS_ECHO_ROOM;
        for (int i = 0; i < r->nechoes; i++)
            r->echoes[i] = held->echoes[i];
    }
    r->threshold = held->threshold;
    r->contact = held->contact;
    r->contact_obstacle = held->contact_obstacle;
    r->contact_robot = held->contact_robot;
    r->on_line = held->on_line;
    r->line = held->line;
    r->line_family = held->line_family;
    r->offset = held->offset;
    r->crossings = held->crossings;
    r->found = held->found;
    r->id = held->id;
    r->rel_x = held->rel_x;
    r->rel_y = held->rel_y;
}

/* A range as a falsified sensor reports it (never below 0). */
static double falsify(sim_fault_rt *f, double v)
{
    if (!isfinite(v))
        return v;
    v = f->def.kind == SIM_FAULT_BIAS ? v * f->def.scale + f->def.offset
                                      : v + f->def.sigma * sim_fault_normal(&f->rng);
    return v > 0 ? v : 0;
}

static void shift_ranges(sim_fault_rt *f, sensors_reading *r)
{
    r->range = falsify(f, r->range);
    for (int i = 0; i < r->nbeams; i++)
        r->ranges[i] = falsify(f, r->ranges[i]);
    for (int i = 0; i < r->nechoes; i++)
        r->echoes[i].range = falsify(f, r->echoes[i].range);
}

/*
 * A phantom return: in the interval since the sonar's last ping, one with
 * probability 1 - exp(-rate dt), at a range uniform over the sonar's
 * min_range..max_range. It joins the echo train in its order of arrival, as
 * an echo of this transducer off no surface, twice the ping's threshold (the
 * last echo makes room for it when the train is full), and it is the
 * reading when it comes before the true echo.
 */
static void phantom(sim_instance *s, sim_fault_rt *f, sensors_reading *r)
{
    const world_sensor_def *sd = sensors_def(s->sensors, f->def.robot, f->target);
    double dt = f->last_t >= 0 ? r->t - f->last_t : 1.0 / sd->rate;
    f->last_t = r->t;
    if (!(sim_fault_uniform(&f->rng) < -expm1(-f->def.rate * dt)))
        return;
    const world_sonar_def *so = &sd->u.sonar;
    double at = so->min_range + sim_fault_uniform(&f->rng) * (so->max_range - so->min_range);
    if (!(r->range <= at))
        r->range = at;
    int k = 0;
    while (k < r->nechoes && r->echoes[k].range <= at)
        k++;
    if (k >= SENSORS_ECHO_ROOM)
        return;
    int n = r->nechoes < SENSORS_ECHO_ROOM ? r->nechoes + 1 : SENSORS_ECHO_ROOM;
    memmove(&r->echoes[k + 1], &r->echoes[k], sizeof *r->echoes * (size_t)(n - 1 - k));
    r->echoes[k] = (sensors_echo){.t = 2 * at / sensors_sonar_speed(so),
                                  .range = at,
                                  .amplitude = 2 * r->threshold,
                                  .transmitter = f->target,
                                  .tx_robot = f->def.robot};
    r->nechoes = n;
}

static void blind(const sim_fault_rt *f, sensors_reading *r)
{
    for (int i = 0; i < r->nbeams; i++)
        if (r->angles[i] >= f->def.from && r->angles[i] <= f->def.to) {
            r->ranges[i] = NAN;
            r->intensities[i] = 0;
        }
}

static void apply(sim_instance *s, sim_fault_rt *f, sensors_reading *r)
{
    switch (f->def.kind) {
    case SIM_FAULT_DROPOUT:
        if (f->def.probability >= 1 || sim_fault_uniform(&f->rng) < f->def.probability)
            blank(r);
        break;
    case SIM_FAULT_STUCK:
        if (f->has_held)
            repeat(r, &f->held);
        else
            f->has_held = sensors_reading_copy(&f->held, r) == 0;
        break;
    case SIM_FAULT_BIAS:
    case SIM_FAULT_NOISE:
        shift_ranges(f, r);
        break;
    case SIM_FAULT_PHANTOM:
        phantom(s, f, r);
        break;
    case SIM_FAULT_BLIND:
        blind(f, r);
        break;
    default:
        break;
    }
}

static bool on_sensor(sim_fault_kind k)
{
    return k <= SIM_FAULT_BLIND;
}

void sim_faults_sensors(sim_instance *s)
{
    sim_faults *F = s->faults;
    double t = (double)s->t / SIM_NS;
    for (int k = 0; k < F->n; k++) {
        sim_fault_rt *f = &F->f[k];
        if (f->phase != SIM_FAULT_ACTIVE || !on_sensor(f->def.kind))
            continue;
        sensors_reading *r = sensors_edit(s->sensors, f->def.robot, f->target);
        if (r && r->t == t)
            apply(s, f, r);
    }
}
