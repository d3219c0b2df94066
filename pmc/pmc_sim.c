/*
 * pmc_sim.c - the simulated PMC board: power-on, reset, and the servo sample
 * that reads each axis's encoder, runs its trajectory generator and PID
 * filter, and writes its amplifier output.
 */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pmc_chip_priv.h"

#define ONE ((int64_t)1 << 16)

pmc_sim_def pmc_sim_default_def(void)
{
    return (pmc_sim_def){.clock_hz = 8e6, .dac_bits = 12, .axes = 3};
}

int pmc_sim_check_def(const pmc_sim_def *def, char *err, size_t errlen)
{
    assert(def);
    double nominal = def->nominal_clock_hz;
    if (nominal != 0 && (!isfinite(nominal) || nominal < 1e6 || nominal > 8e6)) {
        snprintf(err, errlen, "PMC nominal clock %g Hz: the LM628 runs from 1e6 to 8e6 Hz",
                 nominal);
        return -1;
    }
    if (nominal != 0 && !(def->clock_hz >= 0.9 * nominal && def->clock_hz <= 1.1 * nominal)) {
        snprintf(err, errlen, "PMC clock %g Hz: a crystal within 10 %% of its nominal %g Hz",
                 def->clock_hz, nominal);
        return -1;
    }
    if (nominal == 0 && (!isfinite(def->clock_hz) || def->clock_hz < 1e6 || def->clock_hz > 8e6)) {
        snprintf(err, errlen, "PMC clock %g Hz: the LM628 runs from 1e6 to 8e6 Hz",
                 def->clock_hz);
        return -1;
    }
    if (def->dac_bits != 8 && def->dac_bits != 12) {
        snprintf(err, errlen, "PMC DAC of %d bits: the LM628 drives 8 or 12 bits",
                 def->dac_bits);
        return -1;
    }
    if (def->axes < 1 || def->axes > PMC_AXES) {
        snprintf(err, errlen, "PMC with %d axes: the board has 1 to %d", def->axes,
                 PMC_AXES);
        return -1;
    }
    for (int i = 0; i < PMC_AXES; i++)
        if (def->index_period[i] < 0) {
            snprintf(err, errlen, "PMC axis %d: index period of %d counts, it must be 0 "
                     "(no index) or positive", i, (int)def->index_period[i]);
            return -1;
        }
    return 0;
}

static int32_t read_encoder(const pmc_board *b, int axis)
{
    return b->io.read_encoder ? b->io.read_encoder(b->io.ctx, axis) : 0;
}

static void write_output(const pmc_board *b, int axis, int16_t dac)
{
    if (!b->io.write_output)
        return;
    double full = b->def.dac_bits == 8 ? 127.0 : 2047.0;
    b->io.write_output(b->io.ctx, axis, (double)dac / full);
}

void pmc_axis_power_on(pmc_axis *a, int32_t encoder)
{
    memset(a, 0, sizeof *a);
    a->ds = 1;
    a->mode = PMC_MODE_POSITION;
    a->phase = PMC_PHASE_IDLE;
    a->error_limit = PMC_COEF_MAX;
    a->status = PMC_ST_POWER_ON;
    a->last_encoder = encoder;
}

pmc_board *pmc_sim_create(const pmc_sim_def *def, const pmc_sim_io *io)
{
    char err[160];
    if (!def || pmc_sim_check_def(def, err, sizeof err))
        return NULL;
    pmc_board *b = calloc(1, sizeof *b);
    if (!b)
        return NULL;
    b->def = *def;
    if (io)
        b->io = *io;
    /* The driver's conversions use the clock it believes; the chip counts samples. */
    b->period = PMC_SIM_CLOCK_DIVIDER /
                (def->nominal_clock_hz > 0 ? def->nominal_clock_hz : def->clock_hz);
    b->velocity_scale = 65536.0 * b->period;
    b->acceleration_scale = 65536.0 * b->period * b->period;
    pmc_sim_reset(b);
    return b;
}

double pmc_sim_sample_period(const pmc_board *b)
{
    return PMC_SIM_CLOCK_DIVIDER / b->def.clock_hz;
}

void pmc_sim_destroy(pmc_board *b)
{
    free(b);
}

void pmc_sim_reset(pmc_board *b)
{
    assert(b);
    b->samples = 0;
    for (int i = 0; i < PMC_AXES; i++) {
        /* Only wired axes have an encoder to count from. */
        pmc_axis_power_on(&b->axis[i], i < b->def.axes ? read_encoder(b, i) : 0);
        if (i < b->def.axes)
            write_output(b, i, 0);
    }
}

void pmc_sim_refuse_commands(pmc_board *b, unsigned axis_mask)
{
    assert(b);
    b->refused = axis_mask & ((1u << PMC_AXES) - 1u);
}

/* floor(x / n) for n > 0. */
static int64_t floor_div(int64_t x, int64_t n)
{
    int64_t q = x / n;
    return q * n > x ? q - 1 : q;
}

/*
 * The index channel: a pulse where the raw count is a multiple of the
 * period, seen when the count arrives on one (from either side) between two
 * samples. The first such count after SIP latches the actual position it
 * stood for.
 */
static void watch_index(pmc_board *b, pmc_axis *a, int axis, int32_t c0, int32_t delta,
                        int64_t p0)
{
    int64_t n = b->def.index_period[axis];
    if (!a->index_armed || n <= 0 || delta == 0)
        return;
    /* Moving up: the first multiple in (c0, c0 + delta]; down: the first in
       [c0 + delta, c0). */
    int64_t from = c0, to = (int64_t)c0 + delta;
    int64_t m = delta > 0 ? (floor_div(from, n) + 1) * n : -floor_div(-from, n) * n - n;
    if (delta > 0 ? m > to : m < to)
        return;
    a->index_position = pmc_wrap_position(p0 + (m - from));
    a->index_armed = false;
    a->status |= PMC_ST_INDEX;
}

/* True if the motor position went from p0 to p1 through or onto bp. */
static bool reached(int64_t p0, int64_t p1, int64_t bp)
{
    return p1 == bp || (p0 < bp && p1 > bp) || (p0 > bp && p1 < bp);
}

static void sample_axis(pmc_board *b, int i)
{
    pmc_axis *a = &b->axis[i];

    /* Position decoder: the encoder difference, on the chip's circle. */
    int32_t enc = read_encoder(b, i);
    int32_t delta = (int32_t)((uint32_t)enc - (uint32_t)a->last_encoder);
    int64_t p0 = a->actual_position, p1 = p0 + delta;
    watch_index(b, a, i, a->last_encoder, delta, p0);
    a->last_encoder = enc;
    a->actual_position = pmc_wrap_position(p1);
    if (a->actual_position != p1)
        a->status |= PMC_ST_WRAPAROUND;
    a->actual_velocity = delta;

    /* A servo that is off lets the set-point follow the motor. */
    if (a->servo_on) {
        pmc_profile_step(a);
    } else {
        a->profile_position = (int64_t)a->actual_position * ONE;
        a->profile_velocity = 0;
    }
    int32_t desired = pmc_wrap_position(pmc_profile_counts(a->profile_position));
    int32_t e = pmc_wrap_position((int64_t)desired - a->actual_position);
    a->position_error = e;

    if (a->breakpoint_armed && reached(p0, p1, a->breakpoint)) {
        a->status |= PMC_ST_BREAKPOINT;
        a->breakpoint_armed = false;
    }
    if ((e < 0 ? -(int64_t)e : e) > a->error_limit) {
        a->status |= PMC_ST_POSITION_ERROR;
        if (a->stop_on_error && a->servo_on) {
            /* LPES: the chip turns the motor off; the profile is abandoned. */
            a->servo_on = false;
            a->running = a->stopping = false;
            a->profile_velocity = 0;
            a->phase = PMC_PHASE_IDLE;
            a->status |= PMC_ST_MOTOR_OFF;
        }
    }
    a->dac = a->servo_on ? pmc_filter_step(a, e, b->def.dac_bits) : 0;
    write_output(b, i, a->dac);
}

void pmc_sim_sample(pmc_board *b)
{
    assert(b);
    for (int i = 0; i < b->def.axes; i++)
        sample_axis(b, i);
    b->samples++;
}

int pmc_sim_read_registers(const pmc_board *b, int axis, pmc_sim_registers *r)
{
    assert(b && r);
    if (axis < 0 || axis >= b->def.axes)
        return PMC_E_AXIS;
    const pmc_axis *a = &b->axis[axis];
    memset(r, 0, sizeof *r);
    r->actual_position = a->actual_position;
    r->desired_position = pmc_wrap_position(pmc_profile_counts(a->profile_position));
    r->profile_position = a->profile_position;
    r->desired_velocity = (int32_t)a->profile_velocity;
    r->actual_velocity = a->actual_velocity;
    r->target_velocity = a->target_velocity;
    r->acceleration = a->acceleration;
    r->target_position = a->target_position;
    r->position_error = a->position_error;
    r->integration_sum = a->integration_sum;
    r->breakpoint = a->breakpoint;
    r->error_limit = a->error_limit;
    r->stop_on_error = a->stop_on_error;
    r->kp = a->kp;
    r->ki = a->ki;
    r->kd = a->kd;
    r->il = a->il;
    r->ds = a->ds;
    r->dac = a->dac;
    r->status = a->status;
    r->interrupt_mask = a->interrupt_mask;
    r->mode = a->mode;
    r->profile_phase = a->phase;
    r->servo_on = a->servo_on;
    r->samples = b->samples;
    r->derivative_term = a->derivative_term;
    r->derivative_error = a->derivative_error;
    r->running = a->running;
    r->stopping = a->stopping;
    r->breakpoint_armed = a->breakpoint_armed;
    r->index_position = a->index_position;
    r->index_armed = a->index_armed;
    r->trajectory_loaded = a->pending.loaded;
    r->loaded_mode = a->pending.mode;
    r->loaded_acceleration = a->pending.acceleration;
    r->loaded_velocity = a->pending.velocity;
    r->loaded_position = a->pending.target;
    return PMC_OK;
}
