/*
 * pmc.h - driver API of the Philips Motion Controller board.
 *
 * The board carries four National Semiconductor LM628 PID motion controllers
 * (axes 0..3; the cart uses 0 = left drive, 1 = right drive, 2 = steering).
 * This API hides the chips' registers behind encoder ticks, seconds and an
 * amplifier output normalized to -1..1. The real driver and the simulated one
 * (pmc_sim.c) implement the same functions, so the layers above cannot tell
 * them apart; only the pmc_sim_* calls at the end exist in simulation alone.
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

/* --- simulation only ------------------------------------------------------ */

/* How the simulated board reaches the plant: one encoder and one amplifier per axis. */
typedef struct pmc_sim_io {
    void *ctx;                                     /* passed back to both */
    int32_t (*read_encoder)(void *ctx, int axis);  /* ticks, may wrap */
    void (*write_output)(void *ctx, int axis, double u); /* -1..1 */
} pmc_sim_io;

/* What a simulated board is. */
typedef struct pmc_sim_def {
    double clock_hz; /* LM628 clock, Hz (default 8e6: 256 us sample period) */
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

/* Creates a simulated board at power-on. NULL if def is out of range.
   io may be NULL (encoders read 0, outputs go nowhere); it is copied. */
pmc_board *pmc_sim_create(const pmc_sim_def *def, const pmc_sim_io *io);
/* Frees a board; NULL is fine. */
void pmc_sim_destroy(pmc_board *b);

/* One servo sample of every axis: read encoders, profile, PID, write outputs. */
void pmc_sim_sample(pmc_board *b);

/* Back to power-on state, every register as after the chip's RESET. */
void pmc_sim_reset(pmc_board *b);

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

/* --- glue to the plant and the robot type (simulation only) ---------------- */

struct sim_plant;
struct sim_pmc_def;

/* The encoder history the glue keeps for one axis (start zeroed). */
typedef struct pmc_encoder_track {
    int steps;          /* physics steps seen, up to 2 */
    double time[2];     /* s, plant time of the last two steps seen, newest first */
    int32_t count[2];   /* ticks at those steps */
} pmc_encoder_track;

/* One robot of a plant as seen by a board: axis i is the plant's axis i. */
typedef struct pmc_plant_link {
    struct sim_plant *plant;
    int robot;          /* index of the robot in the plant */
    double time;        /* s, instant of the servo sample being taken, set by
                           the scheduler before pmc_sim_sample(); 0 (default)
                           reads the encoders as of the last physics step */
    pmc_encoder_track track[PMC_AXES]; /* kept by the glue */
} pmc_plant_link;

/*
 * The io of a board wired to one robot: read_encoder is sim_plant_encoder()
 * and write_output sim_plant_set_output(); a board axis the plant lacks
 * reads 0 and drives nothing. The link must outlive the board.
 * A real shaft keeps turning between the plant's physics steps: when
 * link->time is later than the plant's time, each count is carried on at the
 * speed of the last step (counts between the last two steps over their
 * interval), rounded to a whole tick, so the chip's encoder moves every
 * sample instead of once per physics step.
 */
pmc_sim_io pmc_sim_plant_io(pmc_plant_link *link);

/* The board of a robot type: its clock and DAC, three axes. */
pmc_sim_def pmc_sim_def_from_robot(const struct sim_pmc_def *d);

struct sim_robot_type;
/* The same, with each axis's index pulse once per motor turn (the motor's
   encoder_ticks). */
pmc_sim_def pmc_sim_def_from_type(const struct sim_robot_type *t);

/*
 * What the driver's initialisation does with a robot type: loads each of the
 * three axes' PID filter and the excessive position error limit (stop sets
 * LPES instead of LPEI). Stops at the first refused command and returns its
 * code; the commands before it stay done.
 */
int pmc_sim_configure(pmc_board *b, const struct sim_pmc_def *d, bool stop_on_error);

#endif
