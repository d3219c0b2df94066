/*
 * client_pmc.c - pmc.h's driver calls on the client's proxy board:
 * commands checked as the driver checks its arguments (axis, NaN, register
 * ranges) and queued into the tick's reply; data reports answered from the
 * tick's `pmc` registers; unit conversions from the board's sample period.
 */
#include <math.h>
#include <stdio.h>

#include "client_priv.h"

#define REG_MAX 0x3FFFFFFF

static bool axis_ok(int axis)
{
    return axis >= 0 && axis < PMC_AXES;
}

static int queue(pmc_board *b, const char *text)
{
    return mc_queue(b->c, text) ? PMC_E_STATE : PMC_OK;
}

int pmc_set_filter(pmc_board *b, int axis, const pmc_filter *f)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    if (!isfinite(f->derivative_interval))
        return PMC_E_NAN;
    if (f->kp < 0 || f->kp > 32767 || f->ki < 0 || f->ki > 32767 || f->kd < 0 || f->kd > 32767 ||
        f->il < 0 || f->il > 32767 || f->derivative_interval < 0 || f->derivative_interval > 1)
        return PMC_E_RANGE;
    char text[256], di[40];
    mc_num(di, sizeof di, f->derivative_interval);
    snprintf(text, sizeof text,
             "{\"call\":\"pmc\",\"fn\":\"set_filter\",\"axis\":%d,\"kp\":%d,"
             "\"ki\":%d,\"kd\":%d,\"il\":%d,\"derivative_interval\":%s}",
             axis, f->kp, f->ki, f->kd, f->il, di);
    return queue(b, text);
}

int pmc_get_filter(const pmc_board *b, int axis, pmc_filter *f)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    *f = b->c->axis[axis].filter;
    return PMC_OK;
}

int pmc_load_trajectory(pmc_board *b, int axis, const pmc_trajectory *t)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    if (!isfinite(t->acceleration) || !isfinite(t->velocity))
        return PMC_E_NAN;
    if (fabs(t->acceleration) > 1e12 || fabs(t->velocity) > 1e12 || t->position > REG_MAX ||
        t->position < -REG_MAX)
        return PMC_E_RANGE;
    char text[320], a[40], v[40];
    mc_num(a, sizeof a, t->acceleration);
    mc_num(v, sizeof v, t->velocity);
    snprintf(text, sizeof text,
             "{\"call\":\"pmc\",\"fn\":\"load_trajectory\",\"axis\":%d,"
             "\"mode\":\"%s\",\"acceleration\":%s,\"velocity\":%s,\"position\":%d,"
             "\"relative\":%s}",
             axis, t->mode == PMC_MODE_VELOCITY ? "velocity" : "position", a, v, (int)t->position,
             t->relative ? "true" : "false");
    return queue(b, text);
}

int pmc_start(pmc_board *b, unsigned axis_mask)
{
    if (axis_mask >= 1u << PMC_AXES)
        return PMC_E_AXIS;
    char text[96];
    snprintf(text, sizeof text, "{\"call\":\"pmc\",\"fn\":\"start\",\"axis_mask\":%u}", axis_mask);
    return queue(b, text);
}

int pmc_stop(pmc_board *b, int axis, pmc_stop_kind kind)
{
    static const char *const kinds[] = {"smooth", "abrupt", "motor_off"};
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    if (kind < PMC_STOP_SMOOTH || kind > PMC_STOP_MOTOR_OFF)
        return PMC_E_RANGE;
    char text[128];
    snprintf(text, sizeof text, "{\"call\":\"pmc\",\"fn\":\"stop\",\"axis\":%d,\"kind\":\"%s\"}",
             axis, kinds[kind]);
    return queue(b, text);
}

/* A call with the axis alone. */
static int axis_call(pmc_board *b, const char *fn, int axis)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    char text[128];
    snprintf(text, sizeof text, "{\"call\":\"pmc\",\"fn\":\"%s\",\"axis\":%d}", fn, axis);
    return queue(b, text);
}

int pmc_define_home(pmc_board *b, int axis)
{
    return axis_call(b, "define_home", axis);
}

int pmc_set_index_position(pmc_board *b, int axis)
{
    return axis_call(b, "set_index_position", axis);
}

int pmc_read_index_position(const pmc_board *b, int axis, int32_t *ticks)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    *ticks = b->c->axis[axis].index_position;
    return PMC_OK;
}

int pmc_set_breakpoint(pmc_board *b, int axis, int32_t position, bool relative)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    if (position > REG_MAX || position < -REG_MAX)
        return PMC_E_RANGE;
    char text[160];
    snprintf(text, sizeof text,
             "{\"call\":\"pmc\",\"fn\":\"set_breakpoint\",\"axis\":%d,"
             "\"position\":%d,\"relative\":%s}",
             axis, (int)position, relative ? "true" : "false");
    return queue(b, text);
}

int pmc_set_position_error_limit(pmc_board *b, int axis, int32_t ticks, bool stop)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    if (ticks < 0 || ticks > REG_MAX)
        return PMC_E_RANGE;
    char text[160];
    snprintf(text, sizeof text,
             "{\"call\":\"pmc\",\"fn\":\"set_position_error_limit\","
             "\"axis\":%d,\"ticks\":%d,\"stop\":%s}",
             axis, (int)ticks, stop ? "true" : "false");
    return queue(b, text);
}

int pmc_reset_status(pmc_board *b, int axis, uint8_t bits)
{
    if (!axis_ok(axis))
        return PMC_E_AXIS;
    char text[128];
    snprintf(text, sizeof text,
             "{\"call\":\"pmc\",\"fn\":\"reset_status\",\"axis\":%d,"
             "\"bits\":%u}",
             axis, (unsigned)bits);
    return queue(b, text);
}

/* The data reports: the tick's registers. */
#define REPORT(fn, type, field)                                                                    \
    int fn(const pmc_board *b, int axis, type *out)                                                \
    {                                                                                              \
        if (!axis_ok(axis))                                                                        \
            return PMC_E_AXIS;                                                                     \
        *out = b->c->axis[axis].field;                                                             \
        return PMC_OK;                                                                             \
    }
REPORT(pmc_read_position, int32_t, position)
REPORT(pmc_read_desired_position, int32_t, desired_position)
REPORT(pmc_read_velocity, double, velocity)
REPORT(pmc_read_desired_velocity, double, desired_velocity)
REPORT(pmc_read_integration_sum, int32_t, integration_sum)
REPORT(pmc_read_output, double, output)
REPORT(pmc_read_status, uint8_t, status)

double pmc_sample_period(const pmc_board *b)
{
    return b->c->pmc_period;
}

/* The conversions of pmc_units.c, from the welcome's sample period. */
static int to_register(double x, int32_t *reg)
{
    if (!isfinite(x))
        return PMC_E_NAN;
    if (fabs(x) >= (double)REG_MAX + 0.5)
        return PMC_E_RANGE;
    *reg = (int32_t)llround(x);
    return PMC_OK;
}

int pmc_velocity_to_register(const pmc_board *b, double ticks_per_s, int32_t *reg)
{
    if (!isfinite(ticks_per_s))
        return PMC_E_NAN;
    return to_register(ticks_per_s * (65536.0 * b->c->pmc_period), reg);
}

double pmc_velocity_from_register(const pmc_board *b, int32_t reg)
{
    return (double)reg / (65536.0 * b->c->pmc_period);
}

int pmc_acceleration_to_register(const pmc_board *b, double ticks_per_s2, int32_t *reg)
{
    if (!isfinite(ticks_per_s2))
        return PMC_E_NAN;
    double p = b->c->pmc_period;
    return to_register(ticks_per_s2 * (65536.0 * p * p), reg);
}

double pmc_acceleration_from_register(const pmc_board *b, int32_t reg)
{
    double p = b->c->pmc_period;
    return (double)reg / (65536.0 * p * p);
}

int pmc_interval_to_samples(const pmc_board *b, double seconds, int *samples)
{
    if (!isfinite(seconds))
        return PMC_E_NAN;
    double n = seconds / b->c->pmc_period;
    if (!(n >= 0.5 && n < 256.5))
        return PMC_E_RANGE;
    *samples = (int)lround(n);
    return PMC_OK;
}
