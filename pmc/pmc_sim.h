/*
 * pmc_sim.h - the simulated Philips Motion Controller board: four LM628
 * chips computing in the chips' own integer units, behind the driver API of
 * pmc.h. What only a simulation has is here: creating a board, the I/O seam
 * to an encoder and an amplifier per axis, the servo sample, a power-on
 * reset and every register as the chip holds it.
 *
 * The control software (vcart/ and above) includes pmc.h alone; whoever
 * builds the simulated cart includes this header too.
 */
#ifndef MARIE_PMC_SIM_H
#define MARIE_PMC_SIM_H

#include "pmc.h"

/* Clock cycles of the LM628 per servo sample: the sample period is
   PMC_SIM_CLOCK_DIVIDER / clock_hz (256 us at 8 MHz). */
#define PMC_SIM_CLOCK_DIVIDER 2048.0

/* How the simulated board reaches the plant: one encoder and one amplifier per axis. */
typedef struct pmc_sim_io {
    void *ctx;                                     /* passed back to both */
    int32_t (*read_encoder)(void *ctx, int axis);  /* ticks, may wrap */
    void (*write_output)(void *ctx, int axis, double u); /* -1..1 */
} pmc_sim_io;

/* What a simulated board is. */
typedef struct pmc_sim_def {
    double clock_hz; /* LM628 clock, Hz (default 8e6: 256 us sample period) */
    /* The clock the driver believes (its unit conversions and
       pmc_sample_period()), Hz: a crystal off its nominal frequency has the
       chip sample at clock_hz while the software reckons with this one.
       0 (default): clock_hz. */
    double nominal_clock_hz;
    int dac_bits;    /* 8 or 12 (default 12) */
    int axes;        /* axes in use, 1..PMC_AXES (default 3) */
    /* Encoder counts from one index pulse to the next on each axis (one
       pulse per motor turn: the encoder's counts per turn), the pulse where
       the count is a multiple of it; 0 (default): no index channel. */
    int32_t index_period[PMC_AXES];
} pmc_sim_def;

/* The defaults above. */
pmc_sim_def pmc_sim_default_def(void);

/*
 * 0 if def describes a board that can be built; otherwise -1 with a message
 * naming the field and its allowed range in err (at most errlen bytes).
 * clock_hz: 1e6..8e6 (the LM628-8 is the fastest part); dac_bits 8 or 12;
 * axes 1..PMC_AXES.
 */
int pmc_sim_check_def(const pmc_sim_def *def, char *err, size_t errlen);

/* The chip's true servo sample period, s: PMC_SIM_CLOCK_DIVIDER / clock_hz
   (pmc_sample_period() is the nominal one the driver believes). */
double pmc_sim_sample_period(const pmc_board *b);

/* Creates a simulated board at power-on. NULL if def is out of range.
   io may be NULL (encoders read 0, outputs go nowhere); it is copied. */
pmc_board *pmc_sim_create(const pmc_sim_def *def, const pmc_sim_io *io);
/* Frees a board; NULL is fine. */
void pmc_sim_destroy(pmc_board *b);

/* One servo sample of every axis: read encoders, profile, PID, write outputs. */
void pmc_sim_sample(pmc_board *b);

/* Back to power-on state, every register as after the chip's RESET. */
void pmc_sim_reset(pmc_board *b);

/*
 * A fault of the board: from now on every host command to an axis of
 * axis_mask (bit i: axis i) is refused with PMC_E_STATE and sets that axis's
 * command-error bit, as a chip that no longer takes its host's commands;
 * data reports are still answered. 0 accepts every command again. Neither a
 * reset nor a snapshot changes it: it is the board's wiring, not a register.
 */
void pmc_sim_refuse_commands(pmc_board *b, unsigned axis_mask);

/* Every register and the profile generator's internal state, chip units. */
typedef struct pmc_sim_registers {
    int32_t actual_position;   /* counts */
    int32_t desired_position;  /* counts (integer part of the profile position) */
    int64_t profile_position;  /* counts x 2^16 */
    int32_t desired_velocity;  /* counts/sample x 2^16 */
    int32_t actual_velocity;   /* counts/sample (last difference) */
    int32_t target_velocity;   /* counts/sample x 2^16 */
    int32_t acceleration;      /* counts/sample^2 x 2^16 */
    int32_t target_position;   /* counts */
    int32_t position_error;    /* counts */
    int32_t integration_sum;   /* sum of ki e, clamped to +-il (filter units) */
    int32_t breakpoint;        /* counts */
    int32_t error_limit;       /* counts, excessive position error threshold */
    bool stop_on_error;        /* LPES (motor off) rather than LPEI */
    uint16_t kp, ki, kd, il;   /* filter coefficients, 0..32767 */
    uint16_t ds;               /* derivative sampling interval, samples 1..256 */
    int16_t dac;               /* signed DAC word */
    uint8_t status;
    uint8_t interrupt_mask;    /* MSKI (not driven: the API polls) */
    pmc_mode mode;
    int profile_phase;         /* 0 idle, 1 accelerate, 2 cruise, 3 decelerate */
    bool servo_on;
    uint64_t samples;          /* servo samples since reset */
    /* The rest of the internal state. */
    int32_t derivative_term;   /* kd (e(n') - e(n'-1)), held between updates */
    int32_t derivative_error;  /* counts, e at the last derivative sample */
    bool running;              /* the profile generator moves the set-point */
    bool stopping;             /* a smooth stop is in progress */
    bool breakpoint_armed;     /* set, not reached yet */
    int32_t index_position;    /* counts, latched at the last index pulse after SIP */
    bool index_armed;          /* SIP given, no index pulse seen since */
    bool trajectory_loaded;    /* the LTRJ buffer holds a trajectory */
    pmc_mode loaded_mode;      /* of the buffered trajectory */
    int32_t loaded_acceleration; /* counts/sample^2 x 2^16 */
    int32_t loaded_velocity;   /* counts/sample x 2^16, signed in velocity mode */
    int32_t loaded_position;   /* counts, absolute */
} pmc_sim_registers;

/* Fills *r with the registers of one axis (PMC_E_AXIS for no such axis). */
int pmc_sim_read_registers(const pmc_board *b, int axis, pmc_sim_registers *r);

/*
 * The state of a board between two samples, for branching a run: every
 * register of every chip (those pmc_sim_read_registers() shows, and the
 * position decoder's last encoder reading, the derivative's sample counter,
 * the last position-mode target) and the board's sample count. The io is
 * not in it: a board restored keeps its own, and restoring writes nothing to
 * it (the amplifiers hold what the plant holds; restore the plant as well).
 */
typedef struct pmc_sim_snapshot pmc_sim_snapshot;

/* Saves the state of b (about 600 bytes); NULL when out of memory. Free it
   with pmc_sim_snapshot_free(). */
pmc_sim_snapshot *pmc_sim_save(const pmc_board *b);

/*
 * Puts b in the state of snap. Returns 0, or -1 with a message in err and b
 * unchanged when snap is of a board of another definition (clock, DAC,
 * axes, index periods).
 */
int pmc_sim_restore(pmc_board *b, const pmc_sim_snapshot *snap, char *err, size_t errlen);

/* Frees a snapshot; safe on NULL. */
void pmc_sim_snapshot_free(pmc_sim_snapshot *snap);

#endif
