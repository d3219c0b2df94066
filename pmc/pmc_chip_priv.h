/*
 * pmc_chip_priv.h - the simulated LM628: registers of one axis and the board.
 * Private to pmc/. Everything here is in the chip's own integer units:
 * positions in counts, profile position in counts x 2^16, velocity in
 * counts/sample x 2^16, acceleration in counts/sample^2 x 2^16.
 */
#ifndef MARIE_PMC_CHIP_H
#define MARIE_PMC_CHIP_H

#include <stdbool.h>
#include <stdint.h>

#include "pmc_sim.h"

/* Positions live on a circle of 2^31 counts: -2^30 .. 2^30 - 1. */
#define PMC_POS_MIN (-(INT32_C(1) << 30))
#define PMC_POS_MAX ((INT32_C(1) << 30) - 1)
/* Largest velocity and acceleration register (16.16 fixed point, >= 0). */
#define PMC_REG_MAX INT32_C(0x3FFFFFFF)
/* Largest filter coefficient, integration limit and error threshold. */
#define PMC_COEF_MAX 32767
/* Status bits the host can clear (RSTI): all but busy and motor off. */
#define PMC_ST_CLEARABLE 0x7E
/* Status byte after RESET: motor off, trajectory complete. */
#define PMC_ST_POWER_ON (PMC_ST_MOTOR_OFF | PMC_ST_TRAJECTORY_COMPLETE)

/* Profile generator phase, as reported in pmc_sim_registers.profile_phase. */
enum { PMC_PHASE_IDLE = 0, PMC_PHASE_ACCEL = 1, PMC_PHASE_CRUISE = 2, PMC_PHASE_DECEL = 3 };

/* A trajectory as LTRJ leaves it in the chip's buffer, waiting for STT. */
typedef struct pmc_pending {
    bool loaded;          /* a trajectory was loaded since reset */
    pmc_mode mode;
    int32_t acceleration; /* > 0 */
    int32_t velocity;     /* position mode: cruise speed > 0; velocity mode: signed */
    int32_t target;       /* counts, absolute (relative loads resolved at load) */
} pmc_pending;

/* One LM628. */
typedef struct pmc_axis {
    /* Filter (LFIL + UDF). */
    uint16_t kp, ki, kd, il;
    uint16_t ds;              /* derivative sampling interval, samples 1..256 */

    pmc_pending pending;
    int32_t last_target;      /* target of the last position-mode load (SBPR) */

    /* Trajectory in force since the last STT. */
    pmc_mode mode;
    int32_t acceleration;     /* counts/sample^2 x 2^16 */
    int32_t target_velocity;  /* x 2^16; position mode: cruise, >= 0 */
    int32_t target_position;  /* counts */
    bool running;             /* the profile generator is moving the set-point */
    bool stopping;            /* a smooth stop is in progress */
    int phase;

    /* Profile generator state. */
    int64_t profile_position; /* counts x 2^16 */
    int64_t profile_velocity; /* counts/sample x 2^16, signed */

    /* Position decoder. */
    int32_t actual_position;  /* counts */
    int32_t actual_velocity;  /* counts/sample, last difference */
    int32_t last_encoder;     /* raw encoder count at the previous sample */

    /* Filter state. */
    int32_t position_error;   /* counts, desired - actual at the last sample */
    int32_t integration_sum;  /* sum of ki e, clamped to +-il */
    int32_t derivative_term;  /* kd (e(n') - e(n' - 1)), held between updates */
    int32_t derivative_error; /* e at the last derivative sample */
    uint16_t derivative_count;/* samples since the last derivative update */
    int16_t dac;              /* signed DAC word */

    /* Interrupts and limits. */
    int32_t breakpoint;       /* counts */
    bool breakpoint_armed;
    int32_t index_position;   /* counts, the position latched at an index pulse */
    bool index_armed;         /* SIP given, no index pulse seen since */
    int32_t error_limit;      /* counts, 0..32767 */
    bool stop_on_error;
    uint8_t status;
    uint8_t interrupt_mask;
    bool servo_on;
} pmc_axis;

struct pmc_board {
    pmc_sim_def def;
    pmc_sim_io io;
    double period;            /* s, 2048 / the nominal clock: what the driver reckons with */
    double velocity_scale;    /* velocity register LSB per tick/s: 2^16 T */
    double acceleration_scale;/* acceleration register LSB per tick/s^2: 2^16 T^2 */
    uint64_t samples;         /* servo samples since reset */
    pmc_axis axis[PMC_AXES];
    unsigned refused;         /* axes whose host commands are refused (a fault) */
};

/* Power-on registers of one axis (encoder baseline given). */
void pmc_axis_power_on(pmc_axis *a, int32_t encoder);

/* One step of the trajectory generator: advances the profile position. */
void pmc_profile_step(pmc_axis *a);

/* The PID filter of one sample on the present error; returns the DAC word. */
int16_t pmc_filter_step(pmc_axis *a, int32_t error, int dac_bits);

/* Clears the filter's memory (integration sum, derivative history). */
void pmc_filter_clear(pmc_axis *a, int32_t error);

/* Integer part (floor) of a profile position, counts. */
int32_t pmc_profile_counts(int64_t profile_position);

/* Wraps a count onto the chip's position circle. */
int32_t pmc_wrap_position(int64_t counts);

/* Wraps a profile position (counts x 2^16) onto the same circle. */
int64_t pmc_wrap_profile(int64_t profile_position);

#endif
