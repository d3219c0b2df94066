/*
 * pmc_cmd.c - the driver API on the simulated board: host commands (LFIL,
 * LTRJ, STT, DFH, SBPA/SBPR, LPEI/LPES, RSTI) and data reports (RDRP, RDDP,
 * RDRV, RDDV, RDSUM, RDSTAT). A refused command changes nothing but the
 * axis's command-error bit; while an axis's commands are refused
 * (pmc_sim_refuse_commands()) every host command to it is refused so.
 */
#include <assert.h>
#include <math.h>

#include "pmc_chip_priv.h"

#define ONE ((int64_t)1 << 16)

static pmc_axis *axis_of(pmc_board *b, int axis)
{
    assert(b);
    return axis >= 0 && axis < b->def.axes ? &b->axis[axis] : NULL;
}

static const pmc_axis *caxis_of(const pmc_board *b, int axis)
{
    assert(b);
    return axis >= 0 && axis < b->def.axes ? &b->axis[axis] : NULL;
}

static int refuse(pmc_axis *a, int code)
{
    a->status |= PMC_ST_COMMAND_ERROR;
    return code;
}

static int32_t desired_counts(const pmc_axis *a)
{
    return pmc_wrap_position(pmc_profile_counts(a->profile_position));
}

int pmc_set_filter(pmc_board *b, int axis, const pmc_filter *f)
{
    assert(f);
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    const int c[4] = {f->kp, f->ki, f->kd, f->il};
    for (int i = 0; i < 4; i++)
        if (c[i] < 0 || c[i] > PMC_COEF_MAX)
            return refuse(a, PMC_E_RANGE);
    int ds;
    int rc = pmc_interval_to_samples(b, f->derivative_interval, &ds);
    if (rc)
        return refuse(a, rc);
    a->kp = (uint16_t)f->kp;
    a->ki = (uint16_t)f->ki;
    a->kd = (uint16_t)f->kd;
    a->il = (uint16_t)f->il;
    if (a->ds != ds)
        a->derivative_count = 0; /* the new interval counts from this sample */
    a->ds = (uint16_t)ds;
    /* A lower limit takes hold at once. */
    if (a->integration_sum > a->il)
        a->integration_sum = a->il;
    if (a->integration_sum < -(int32_t)a->il)
        a->integration_sum = -(int32_t)a->il;
    return PMC_OK;
}

int pmc_get_filter(const pmc_board *b, int axis, pmc_filter *f)
{
    assert(f);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *f = (pmc_filter){.kp = a->kp, .ki = a->ki, .kd = a->kd, .il = a->il,
                      .derivative_interval = a->ds * b->period};
    return PMC_OK;
}

int pmc_load_trajectory(pmc_board *b, int axis, const pmc_trajectory *t)
{
    assert(t);
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    if (t->mode != PMC_MODE_POSITION && t->mode != PMC_MODE_VELOCITY)
        return refuse(a, PMC_E_RANGE);
    pmc_pending p = {.loaded = true, .mode = t->mode};
    int rc = pmc_acceleration_to_register(b, t->acceleration, &p.acceleration);
    if (!rc)
        rc = pmc_velocity_to_register(b, t->velocity, &p.velocity);
    if (rc)
        return refuse(a, rc);
    if (p.acceleration <= 0)
        return refuse(a, PMC_E_RANGE);
    if (t->mode == PMC_MODE_POSITION) {
        if (p.velocity <= 0)
            return refuse(a, PMC_E_RANGE);
        int64_t target = t->relative ? (int64_t)desired_counts(a) + t->position : t->position;
        if (target < PMC_POS_MIN || target > PMC_POS_MAX)
            return refuse(a, PMC_E_RANGE);
        p.target = (int32_t)target;
        /* The chip cannot change acceleration in the middle of a position move. */
        if (a->running && !a->stopping && a->mode == PMC_MODE_POSITION &&
            p.acceleration != a->acceleration)
            return refuse(a, PMC_E_STATE);
        a->last_target = p.target;
    }
    a->pending = p;
    return PMC_OK;
}

int pmc_start(pmc_board *b, unsigned axis_mask)
{
    assert(b);
    unsigned valid = (1u << b->def.axes) - 1u;
    int rc = PMC_OK;
    if (axis_mask == 0 || (axis_mask & ~valid))
        rc = PMC_E_AXIS;
    for (int i = 0; i < b->def.axes && !rc; i++)
        if ((axis_mask >> i & 1u) && (!b->axis[i].pending.loaded || (b->refused >> i & 1u)))
            rc = PMC_E_STATE;
    if (rc) {
        for (int i = 0; i < b->def.axes; i++)
            if (axis_mask >> i & 1u)
                b->axis[i].status |= PMC_ST_COMMAND_ERROR;
        return rc;
    }
    for (int i = 0; i < b->def.axes; i++) {
        if (!(axis_mask >> i & 1u))
            continue;
        pmc_axis *a = &b->axis[i];
        if (!a->servo_on) {
            /* Servo on where the motor stands, without a kick from old state. */
            a->servo_on = true;
            a->status &= (uint8_t)~PMC_ST_MOTOR_OFF;
            a->profile_position = (int64_t)a->actual_position * ONE;
            a->profile_velocity = 0;
            pmc_filter_clear(a, 0);
        }
        a->mode = a->pending.mode;
        a->acceleration = a->pending.acceleration;
        if (a->mode == PMC_MODE_POSITION) {
            a->target_velocity = a->pending.velocity;
            a->target_position = a->pending.target;
        } else {
            a->target_velocity = a->pending.velocity;
        }
        a->running = true;
        a->stopping = false;
        /* The driver clears trajectory complete (RSTI) before STT. */
        a->status &= (uint8_t)~PMC_ST_TRAJECTORY_COMPLETE;
    }
    return PMC_OK;
}

int pmc_stop(pmc_board *b, int axis, pmc_stop_kind kind)
{
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    switch (kind) {
    case PMC_STOP_SMOOTH:
        if (a->running)
            a->stopping = true;
        else
            a->status |= PMC_ST_TRAJECTORY_COMPLETE;
        return PMC_OK;
    case PMC_STOP_ABRUPT:
        a->running = a->stopping = false;
        a->profile_velocity = 0;
        a->phase = PMC_PHASE_IDLE;
        a->status |= PMC_ST_TRAJECTORY_COMPLETE;
        return PMC_OK;
    case PMC_STOP_MOTOR_OFF:
        a->running = a->stopping = false;
        a->profile_velocity = 0;
        a->phase = PMC_PHASE_IDLE;
        a->servo_on = false;
        a->dac = 0;
        a->status |= PMC_ST_MOTOR_OFF | PMC_ST_TRAJECTORY_COMPLETE;
        if (b->io.write_output)
            b->io.write_output(b->io.ctx, axis, 0.0);
        return PMC_OK;
    }
    return refuse(a, PMC_E_RANGE);
}

int pmc_define_home(pmc_board *b, int axis)
{
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    /* Every position moves with the origin, so the motion does not change. */
    int64_t home = a->actual_position;
    a->actual_position = 0;
    a->profile_position = pmc_wrap_profile(a->profile_position - home * ONE);
    a->target_position = pmc_wrap_position(a->target_position - home);
    a->pending.target = pmc_wrap_position(a->pending.target - home);
    a->last_target = pmc_wrap_position(a->last_target - home);
    a->breakpoint = pmc_wrap_position(a->breakpoint - home);
    return PMC_OK;
}

int pmc_set_index_position(pmc_board *b, int axis)
{
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    a->index_armed = true;
    return PMC_OK;
}

int pmc_read_index_position(const pmc_board *b, int axis, int32_t *ticks)
{
    assert(ticks);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *ticks = a->index_position;
    return PMC_OK;
}

int pmc_set_breakpoint(pmc_board *b, int axis, int32_t position, bool relative)
{
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    int64_t bp = relative ? (int64_t)a->last_target + position : position;
    if (bp < PMC_POS_MIN || bp > PMC_POS_MAX)
        return refuse(a, PMC_E_RANGE);
    a->breakpoint = (int32_t)bp;
    a->breakpoint_armed = true;
    return PMC_OK;
}

int pmc_set_position_error_limit(pmc_board *b, int axis, int32_t ticks, bool stop)
{
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    if (ticks < 0 || ticks > PMC_COEF_MAX)
        return refuse(a, PMC_E_RANGE);
    a->error_limit = ticks;
    a->stop_on_error = stop;
    return PMC_OK;
}

int pmc_read_position(const pmc_board *b, int axis, int32_t *ticks)
{
    assert(ticks);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *ticks = a->actual_position;
    return PMC_OK;
}

int pmc_read_desired_position(const pmc_board *b, int axis, int32_t *ticks)
{
    assert(ticks);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *ticks = desired_counts(a);
    return PMC_OK;
}

int pmc_read_velocity(const pmc_board *b, int axis, double *ticks_per_s)
{
    assert(ticks_per_s);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *ticks_per_s = a->actual_velocity / b->period;
    return PMC_OK;
}

int pmc_read_desired_velocity(const pmc_board *b, int axis, double *ticks_per_s)
{
    assert(ticks_per_s);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *ticks_per_s = pmc_velocity_from_register(b, (int32_t)a->profile_velocity);
    return PMC_OK;
}

int pmc_read_integration_sum(const pmc_board *b, int axis, int32_t *sum)
{
    assert(sum);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *sum = a->integration_sum;
    return PMC_OK;
}

int pmc_read_output(const pmc_board *b, int axis, double *u)
{
    assert(u);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *u = a->dac / (b->def.dac_bits == 8 ? 127.0 : 2047.0);
    return PMC_OK;
}

int pmc_read_status(const pmc_board *b, int axis, uint8_t *status)
{
    assert(status);
    const pmc_axis *a = caxis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    *status = a->status;
    return PMC_OK;
}

int pmc_reset_status(pmc_board *b, int axis, uint8_t bits)
{
    pmc_axis *a = axis_of(b, axis);
    if (!a)
        return PMC_E_AXIS;
    if (b->refused >> axis & 1u)
        return refuse(a, PMC_E_STATE);
    a->status &= (uint8_t)~(bits & PMC_ST_CLEARABLE);
    return PMC_OK;
}
