/*
 * robot_pmc.c - a board as a robot type describes it: clock, DAC, and the
 * PID tuning and error limit the driver loads at initialisation.
 */
#include <assert.h>

#include "sim.h"

pmc_sim_def sim_pmc_def_from_robot(const struct world_pmc_def *d)
{
    assert(d);
    return (pmc_sim_def){.clock_hz = d->clock_hz, .dac_bits = d->dac_bits, .axes = WORLD_AXES};
}

pmc_sim_def sim_pmc_def_from_type(const struct world_robot_type *t)
{
    assert(t);
    pmc_sim_def d = sim_pmc_def_from_robot(&t->pmc);
    d.index_period[WORLD_AXIS_LEFT] = t->drive_motor.encoder_ticks;
    d.index_period[WORLD_AXIS_RIGHT] = t->drive_motor.encoder_ticks;
    d.index_period[WORLD_AXIS_STEER] = t->steer_motor.encoder_ticks;
    return d;
}

int sim_pmc_configure(pmc_board *b, const struct world_pmc_def *d, bool stop_on_error)
{
    assert(b && d);
    const double period = pmc_sample_period(b);
    for (int i = 0; i < WORLD_AXES; i++) {
        const world_pid_def *p = &d->pid[i];
        pmc_filter f = {.kp = p->kp, .ki = p->ki, .kd = p->kd, .il = p->il,
                        .derivative_interval = p->ds * period};
        int rc = pmc_set_filter(b, i, &f);
        if (!rc)
            rc = pmc_set_position_error_limit(b, i, d->position_error_limit, stop_on_error);
        if (rc)
            return rc;
    }
    return PMC_OK;
}
