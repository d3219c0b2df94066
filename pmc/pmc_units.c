/*
 * pmc_units.c - ticks and seconds against the chip's fixed-point registers.
 * A register LSB is 2^-16 count per sample (velocity) or per sample squared
 * (acceleration), the sample period being 2048 / f_clk.
 */
#include <math.h>

#include "pmc_chip_priv.h"

/* Rounds x to a register, refusing NaN and what 0x3FFFFFFF cannot hold. */
static int to_register(double x, int32_t *reg)
{
    if (!isfinite(x))
        return PMC_E_NAN;
    if (fabs(x) >= (double)PMC_REG_MAX + 0.5)
        return PMC_E_RANGE;
    *reg = (int32_t)llround(x);
    return PMC_OK;
}

int pmc_velocity_to_register(const pmc_board *b, double ticks_per_s, int32_t *reg)
{
    if (!isfinite(ticks_per_s))
        return PMC_E_NAN;
    return to_register(ticks_per_s * b->velocity_scale, reg);
}

double pmc_velocity_from_register(const pmc_board *b, int32_t reg)
{
    return (double)reg / b->velocity_scale;
}

int pmc_acceleration_to_register(const pmc_board *b, double ticks_per_s2, int32_t *reg)
{
    if (!isfinite(ticks_per_s2))
        return PMC_E_NAN;
    return to_register(ticks_per_s2 * b->acceleration_scale, reg);
}

double pmc_acceleration_from_register(const pmc_board *b, int32_t reg)
{
    return (double)reg / b->acceleration_scale;
}

int pmc_interval_to_samples(const pmc_board *b, double seconds, int *samples)
{
    if (!isfinite(seconds))
        return PMC_E_NAN;
    double n = seconds / b->period;
    if (!(n >= 0.5 && n < 256.5))
        return PMC_E_RANGE;
    *samples = (int)lround(n);
    return PMC_OK;
}

double pmc_sample_period(const pmc_board *b)
{
    return b->period;
}
