/*
 * pmc.h - driver API of the Philips Motion Controller board.
 *
 * The board carries four National Semiconductor LM628 PID motion controllers
 * (axes 0..3; the cart uses 0 = left drive, 1 = right drive, 2 = steering).
 * This API hides the chips' registers behind encoder ticks, seconds and an
 * amplifier output normalized to -1..1. The real driver and the simulated one
 * (pmc_sim.h) implement the same functions, so the layers above cannot tell
 * them apart. Nothing here knows of a simulation: the simulated board's own
 * calls (creation, the servo sample, its registers) are in pmc_sim.h.
 *
 * Every call returns PMC_OK or a negative pmc_error. A rejected call changes
 * nothing on the axis and sets its command-error status bit, as the chip does.
 */
#ifndef MARIE_PMC_H
#define MARIE_PMC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define PMC_AXES 4

/* Status byte, bit for bit as the LM628's. */
enum {
    PMC_ST_BUSY = 0x01,
    PMC_ST_COMMAND_ERROR = 0x02,
    PMC_ST_TRAJECTORY_COMPLETE = 0x04,
    PMC_ST_INDEX = 0x08,
    PMC_ST_WRAPAROUND = 0x10,
    PMC_ST_POSITION_ERROR = 0x20, /* excessive position error */
    PMC_ST_BREAKPOINT = 0x40,
    PMC_ST_MOTOR_OFF = 0x80,
};

typedef enum pmc_error {
    PMC_OK = 0,
    PMC_E_AXIS = -1,   /* no such axis */
    PMC_E_RANGE = -2,  /* value outside what the chip's registers hold */
    PMC_E_NAN = -3,    /* NaN or infinity */
    PMC_E_STATE = -4,  /* not allowed in the present mode */
} pmc_error;

/* Short text for an error code. */
const char *pmc_strerror(int code);

/*
 * PID filter of one axis. The chip holds integers; the driver converts and
 * rounds, and pmc_get_filter() returns what the chip actually holds.
 */
typedef struct pmc_filter {
    int kp;   /* proportional gain, 0..32767 */
    int ki;   /* integral gain, 0..32767 */
    int kd;   /* derivative gain, 0..32767 */
    int il;   /* integration limit, 0..32767 */
    double derivative_interval; /* s, derivative sampling interval; rounded to
                                   a whole number (1..256) of sample periods */
} pmc_filter;

typedef enum pmc_mode {
    PMC_MODE_POSITION = 0, /* trapezoidal profile to a target position */
    PMC_MODE_VELOCITY = 1, /* ramp to a target velocity and hold it */
} pmc_mode;

/* A trajectory, loaded with pmc_load_trajectory() and begun by pmc_start(). */
typedef struct pmc_trajectory {
    pmc_mode mode;
    double acceleration; /* ticks/s^2, > 0 */
    double velocity;     /* ticks/s; position mode: cruise speed (> 0);
                            velocity mode: signed target velocity */
    int32_t position;    /* ticks, position mode only */
    bool relative;       /* position relative to the present desired position */
} pmc_trajectory;

typedef enum pmc_stop_kind {
    PMC_STOP_SMOOTH = 0,  /* decelerate at the loaded acceleration */
    PMC_STOP_ABRUPT = 1,  /* desired position frozen at once, full servo */
    PMC_STOP_MOTOR_OFF = 2, /* output 0, servo off */
} pmc_stop_kind;

typedef struct pmc_board pmc_board;

/* Sets the filter of one axis (LFIL + UDF), in force from the next sample. */
int pmc_set_filter(pmc_board *b, int axis, const pmc_filter *f);
/* The filter the chip holds (derivative interval as a whole number of samples). */
int pmc_get_filter(const pmc_board *b, int axis, pmc_filter *f);

/* Loads a trajectory (LTRJ); it takes effect at the next pmc_start(). A
   relative position is resolved now. While a position-mode move runs, its
   acceleration cannot change (PMC_E_STATE), as on the chip. */
int pmc_load_trajectory(pmc_board *b, int axis, const pmc_trajectory *t);

/* Starts the loaded trajectories of every axis in mask (bit i = axis i) at
   once (STT), turning the servo on where it was off, and clears those axes'
   trajectory-complete bit. Refused as a whole (PMC_E_STATE) if an axis in
   the mask has no trajectory loaded since reset. */
int pmc_start(pmc_board *b, unsigned axis_mask);

/* Stops one axis (LTRJ stop bits + STT). Every kind sets trajectory complete:
   abrupt and motor off at once, smooth when the speed reaches 0. */
int pmc_stop(pmc_board *b, int axis, pmc_stop_kind kind);

/* Declares the present actual position to be 0 (DFH). Desired, target and
   breakpoint positions move with the origin, so the motion is unchanged. */
int pmc_define_home(pmc_board *b, int axis);

/* Index position (SIP): the next index pulse of the axis's encoder latches
   the actual position into the index register (RDIP) and raises the index
   status bit, once per SIP. */
int pmc_set_index_position(pmc_board *b, int axis);
int pmc_read_index_position(const pmc_board *b, int axis, int32_t *ticks);   /* RDIP */

/* Breakpoint (SBPA / SBPR): the breakpoint status bit rises once when the
   actual position reaches or passes it. Relative: to the target position of
   the most recently loaded position-mode trajectory. */
int pmc_set_breakpoint(pmc_board *b, int axis, int32_t position, bool relative);

/* Excessive position error threshold, ticks (LPEI / LPES): with stop set the
   chip turns the motor off when the error exceeds it. */
int pmc_set_position_error_limit(pmc_board *b, int axis, int32_t ticks, bool stop);

/* Data reports. Velocities are signed; the actual one is the last sample's
   encoder difference, so it comes in steps of one tick per sample period. */
int pmc_read_position(const pmc_board *b, int axis, int32_t *ticks);         /* RDRP */
int pmc_read_desired_position(const pmc_board *b, int axis, int32_t *ticks); /* RDDP */
int pmc_read_velocity(const pmc_board *b, int axis, double *ticks_per_s);    /* RDRV */
int pmc_read_desired_velocity(const pmc_board *b, int axis, double *ticks_per_s); /* RDDV */
int pmc_read_integration_sum(const pmc_board *b, int axis, int32_t *sum);   /* RDSUM */
int pmc_read_output(const pmc_board *b, int axis, double *u);               /* -1..1 */
int pmc_read_status(const pmc_board *b, int axis, uint8_t *status);         /* RDSTAT */

/* Clears the given status bits (RSTI); busy and motor off are not
   interrupt bits and stay as they are. */
int pmc_reset_status(pmc_board *b, int axis, uint8_t bits);

/* Servo sample period, s (2048 / f_clk). */
double pmc_sample_period(const pmc_board *b);

/*
 * Conversions between the API's units and the chip's registers, rounded to
 * nearest. A register value converts to a unit value and back to itself
 * exactly; a unit value comes back within half a register LSB.
 * The *_to_register calls return PMC_E_NAN or PMC_E_RANGE (register outside
 * -0x3FFFFFFF..0x3FFFFFFF, or interval outside 1..256 samples) and leave
 * *reg untouched then; they change nothing on the board.
 */
/* ticks/s <-> counts/sample x 2^16. */
int pmc_velocity_to_register(const pmc_board *b, double ticks_per_s, int32_t *reg);
double pmc_velocity_from_register(const pmc_board *b, int32_t reg);
/* ticks/s^2 <-> counts/sample^2 x 2^16. */
int pmc_acceleration_to_register(const pmc_board *b, double ticks_per_s2, int32_t *reg);
double pmc_acceleration_from_register(const pmc_board *b, int32_t reg);
/* s <-> whole sample periods, 1..256 (the derivative sampling interval). */
int pmc_interval_to_samples(const pmc_board *b, double seconds, int *samples);

#endif
