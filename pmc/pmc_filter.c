/*
 * pmc_filter.c - the LM628's PID filter and its DAC output.
 *
 *   u(n) = kp e(n) + clamp(sum ki e(N), +-il) + kd (e(n') - e(n' - 1))
 *
 * e is the position error saturated to 16 bits, n' counts derivative samples
 * (one every ds servo samples; the derivative term is held in between). The
 * result saturates to a 16-bit word whose most significant 12 (or 8) bits
 * drive the DAC, clamped symmetric to +-2047 (+-127) so that the amplifier
 * sees -1..1.
 */
#include "pmc_chip_priv.h"

static int64_t clamp(int64_t x, int64_t lo, int64_t hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

/* Floor division by a positive divisor: taking the top bits of a word. */
static int64_t floor_div(int64_t x, int64_t d)
{
    int64_t q = x / d;
    if (x % d != 0 && x < 0)
        q--;
    return q;
}

void pmc_filter_clear(pmc_axis *a, int32_t error)
{
    a->integration_sum = 0;
    a->derivative_term = 0;
    a->derivative_error = (int32_t)clamp(error, -PMC_COEF_MAX, PMC_COEF_MAX);
    a->derivative_count = 0;
}

int16_t pmc_filter_step(pmc_axis *a, int32_t error, int dac_bits)
{
    const int64_t e = clamp(error, -PMC_COEF_MAX, PMC_COEF_MAX);

    /* The integral term is limited, not only the sum: no wind-up beyond il. */
    a->integration_sum =
        (int32_t)clamp((int64_t)a->integration_sum + (int64_t)a->ki * e, -a->il, a->il);

    /* The derivative is sampled every ds samples and held in between. */
    if (++a->derivative_count >= a->ds) {
        int64_t de = clamp(e - a->derivative_error, -PMC_COEF_MAX, PMC_COEF_MAX);
        a->derivative_term = (int32_t)((int64_t)a->kd * de);
        a->derivative_error = (int32_t)e;
        a->derivative_count = 0;
    }

    int64_t u = (int64_t)a->kp * e + a->integration_sum + a->derivative_term;
    u = clamp(u, INT16_MIN, INT16_MAX);
    int64_t w = dac_bits == 8 ? clamp(floor_div(u, 256), -127, 127)
                              : clamp(floor_div(u, 16), -2047, 2047);
    return (int16_t)w;
}
