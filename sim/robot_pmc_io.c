/*
 * robot_pmc_io.c - wiring a simulated board to one robot of the plant: each
 * servo sample reads the axis's encoder and sets its amplifier input.
 *
 * The plant moves in physics steps (1 ms) while the chip samples every
 * 256 us. Between steps the count is carried on at the speed of the last
 * step, so that the chip sees a shaft that turns during the step, as the
 * real encoder does, rather than a count that jumps once per step.
 */
#include <assert.h>
#include <math.h>

#include "sim.h"

/* Longest gap, s, over which a count is carried on: beyond it the plant has
   stopped being stepped and the last count is the truth. */
#define CARRY_MAX 0.1

static int32_t plant_read_encoder(void *ctx, int axis)
{
    sim_pmc_link *l = ctx;
    if (axis >= WORLD_AXES)
        return 0;
    int32_t count = plant_encoder(l->plant, l->robot, axis);
    double now = plant_time(l->plant);
    sim_encoder_track *t = &l->track[axis];
    if (t->steps == 0 || now != t->time[0]) {
        /* A new physics step: remember it and the one before. */
        t->time[1] = t->time[0];
        t->count[1] = t->count[0];
        t->time[0] = now;
        t->count[0] = count;
        t->steps = t->steps < 2 ? t->steps + 1 : 2;
    }
    double ahead = l->time - now, span = t->time[0] - t->time[1];
    if (t->steps < 2 || !(ahead > 0.0 && ahead <= CARRY_MAX) || !(span > 0.0))
        return count;
    /* Counts of the last step, on 32 bits so that a wrapping counter works. */
    int32_t moved = (int32_t)((uint32_t)t->count[0] - (uint32_t)t->count[1]);
    double x = moved * (ahead / span);
    /* llround(x), inline: this runs three times per servo sample. For |x| < 2^52
       x minus its truncation is exact, so halves round away from zero as there. */
    long long extra;
    if (fabs(x) < 4503599627370496.0) {
        extra = (long long)x;
        double frac = x - (double)extra;
        extra += frac >= 0.5 ? 1 : frac <= -0.5 ? -1 : 0;
    } else {
        extra = llround(x);
    }
    return (int32_t)((uint32_t)count + (uint32_t)extra);
}

static void plant_write_output(void *ctx, int axis, double u)
{
    const sim_pmc_link *l = ctx;
    /* From the sample's instant: the plant averages the samples of a step. */
    if (axis < WORLD_AXES)
        plant_set_output_at(l->plant, l->robot, axis, u, l->time);
}

pmc_sim_io sim_pmc_plant_io(sim_pmc_link *link)
{
    assert(link && link->plant);
    return (pmc_sim_io){.ctx = link,
                        .read_encoder = plant_read_encoder,
                        .write_output = plant_write_output};
}
