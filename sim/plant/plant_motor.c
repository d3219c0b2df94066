/*
 * plant_motor.c - the DC motor and its gearbox over one physics step.
 *
 * Armature: L di/dt = V - R i - Ke G w, with w the output (wheel or knuckle)
 * speed and G the gear ratio. The electrical time constant L/R (about 0.4 ms)
 * is shorter than the step, so the current is integrated exactly over the
 * step (an exponential) with the output speed at the end of the step: the
 * back-EMF is implicit and stays stable for any step. The output torque is
 * Kt G eff i, its mean over the step. The voltage over the step is the mean
 * of the amplifier inputs the servo samples set during it, each weighted by
 * the time it was held (the chip samples four times per 1 ms step).
 */
#include <math.h>

#include "plant_priv.h"

double plant_motor_voltage(const plant_motor *m)
{
    return m->applied * m->supply;
}

/* Fraction of the step's mean current still carried by the initial current:
   (tau/dt)(1 - exp(-dt/tau)), 0 for a motor without inductance. */
static double carry(const plant_motor *m, double dt)
{
    if (m->inductance <= 0.0)
        return 0.0;
    double tau = m->inductance / m->resistance;
    return tau / dt * -expm1(-dt / tau);
}

/* carry() and the current's decay over a step of dt, kept for that dt. */
static void step_constants(plant_motor *m, double dt)
{
    if (m->step_dt == dt)
        return;
    m->step_dt = dt;
    m->step_carry = carry(m, dt);
    m->step_decay = m->inductance > 0.0 ? exp(-dt * m->resistance / m->inductance) : 0.0;
}

void plant_motor_begin(plant_motor *m, double dt, double end)
{
    /* The amplifier's input as the servo samples set it during the step: its
       mean over the step, the last value held from its instant to the end. */
    double held = end - m->u_since;
    m->applied = held > 0 ? (m->u_sum + m->u * held) / dt : m->u;
    /* The weights add up to dt only to rounding: keep the mean within -1..1. */
    m->applied = m->applied < -1.0 ? -1.0 : m->applied > 1.0 ? 1.0 : m->applied;
    m->u_sum = 0;
    m->u_since = end;
    /* Mean current = (1 - c) (V - Ke G w) / R + c i0: linear in w. */
    step_constants(m, dt);
    double c = m->step_carry;
    double k = m->torque_constant * m->gear_ratio * m->efficiency;
    m->t0 = k * ((1.0 - c) * plant_motor_voltage(m) / m->resistance + c * m->current);
    m->b = k * (1.0 - c) * m->emf_constant * m->gear_ratio / m->resistance;
}

void plant_motor_end(plant_motor *m, double w_out, double dt)
{
    double steady = (plant_motor_voltage(m) - m->emf_constant * m->gear_ratio * w_out) /
                    m->resistance;
    if (m->inductance <= 0.0) {
        m->current = steady;
        return;
    }
    step_constants(m, dt);
    m->current = steady + (m->current - steady) * m->step_decay;
}
