/*
 * vcart.h - the virtual cart: drive any cart in SI path segments.
 *
 * Higher-level software (trajectory control, collision avoidance, task
 * execution) commands path segments in one of two paradigms:
 *
 *   bicycle     length, velocity, acceleration, curvature, curvature rate
 *   wheelchair  length (or, at zero speed, an angle), velocity,
 *               acceleration, turning speed, turning acceleration
 *
 * The virtual cart turns them into set-points of the PMC board's three axes
 * (two rear drives, one steering motor) through its own control model of the
 * cart (nominal wheelbase, track, wheel radius, gears, encoders), dead-reckons
 * the pose from the rear encoders and guards the motion: bumper contacts and
 * following errors stop the cart and raise exceptions, every command carries
 * a path length at whose end the cart stops by itself.
 *
 * It talks to the pmc API and to bumper inputs only; it does not know whether
 * the board drives a real cart or a simulated one.
 *
 * Units are SI; angles in radians; curvature and turning are positive to the
 * left (counter-clockwise seen from above); the robot frame has its origin at
 * the midpoint of the rear axle, x forward, y left.
 *
 * Calls return VCART_OK (0), VCART_LIMITED (1: accepted, but a limit of the
 * cart was applied, told in err and as a VCART_EV_LIMIT event) or a negative
 * vcart_status with a message in the caller's err buffer.
 */
#ifndef MARIE_VCART_H
#define MARIE_VCART_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pmc.h"

/* The cart's three controlled axes, in the order of vcart_def.axis[]. */
enum { VCART_AXIS_LEFT = 0, VCART_AXIS_RIGHT = 1, VCART_AXIS_STEER = 2, VCART_AXES = 3 };

/* Bumper zones, in the order (and bit positions) of WORLD_ZONE_*. */
enum { VCART_ZONE_FRONT = 0, VCART_ZONE_REAR, VCART_ZONE_LEFT, VCART_ZONE_RIGHT, VCART_ZONES };

/* Latched exceptions: one bit per bumper zone, one for the following error. */
enum {
    VCART_EXC_FRONT = 1u << VCART_ZONE_FRONT,
    VCART_EXC_REAR = 1u << VCART_ZONE_REAR,
    VCART_EXC_LEFT = 1u << VCART_ZONE_LEFT,
    VCART_EXC_RIGHT = 1u << VCART_ZONE_RIGHT,
    VCART_EXC_BUMPERS = 0x0Fu,
    VCART_EXC_FOLLOWING = 1u << 4,
    VCART_EXC_ALL = 0x1Fu,
};

/* Return codes. */
typedef enum vcart_status_code {
    VCART_OK = 0,
    VCART_LIMITED = 1,      /* accepted with a limit applied (see err) */
    VCART_E_INVALID = -1,   /* refused: a field is NaN, infinite or out of range */
    VCART_E_BLOCKED = -2,   /* refused: that motion is blocked by an exception */
    VCART_E_DRIVER = -3,    /* the PMC board refused a command */
    VCART_E_STILL = -4,     /* reset refused: the bumper is still pressed */
} vcart_status_code;

/* Which front knuckle the steering motor drives. */
typedef enum vcart_knuckle { VCART_KNUCKLE_LEFT = 0, VCART_KNUCKLE_RIGHT = 1 } vcart_knuckle;

/*
 * Where the driven knuckle is put for a curvature. A trapezoid linkage is only
 * approximately Ackermann, so the two front wheels cannot both point at the
 * turning centre; the law chooses which error to make.
 */
typedef enum vcart_steer_law {
    /* Both front wheels off their Ackermann angles (through the linkage) so
       that their side forces, for equal loads, exert no yaw moment about the
       rear axle: the cart turns as its rear wheels (and the dead reckoning)
       say, the front tyres scrubbing against each other. */
    VCART_STEER_BALANCED = 0,
    /* The driven knuckle at its own Ackermann angle, the other where the
       linkage puts it: the front axle asks for more (or less) curvature than
       the rear wheels drive, and the tyres slip. */
    VCART_STEER_ACKERMANN = 1,
} vcart_steer_law;

/*
 * The control model and limits of one cart. The cart's numbers are not the
 * virtual cart's to choose: they come from the cart's description, for the
 * simulator a robot type (sim_vcart_def_from_type(); sim_vcart_default_def()
 * for the MARIE cart). Values in parentheses are the MARIE cart's; those
 * marked "own" are the software's settings that vcart_base_def() gives.
 */
typedef struct vcart_def {
    /* Geometry the control model believes. */
    double wheelbase;        /* m, rear axle to front axle (0.65) */
    double rear_track;       /* m, between the rear wheel contact points (0.50) */
    double kingpin_track;    /* m, between the two kingpin axes (0.44) */
    double wheel_radius;     /* m, both rear wheels (0.10) */
    double steer_arm_length; /* m, kingpin to tie-rod joint (0.07) */
    double steer_arm_angle;  /* rad, arm inclination inward from straight back
                                (atan(kingpin_track / 2 / wheelbase) = 18.7 deg) */
    vcart_knuckle steer_knuckle; /* knuckle the steering motor turns (own: left) */
    vcart_steer_law steer_law;   /* driven knuckle angle for a curvature (own:
                                    balanced) */
    double max_knuckle_angle;/* rad, mechanical stop of the driven knuckle (45 deg) */

    /* Drive train and encoders. */
    double drive_gear_ratio; /* motor revolutions per wheel revolution (16) */
    double steer_gear_ratio; /* motor revolutions per knuckle revolution (60) */
    int drive_encoder_ticks; /* counts per drive motor revolution (2000) */
    int steer_encoder_ticks; /* counts per steering motor revolution (2000) */
    int32_t steer_zero;      /* ticks of the steering encoder with the wheels
                                straight (own: 0) */
    int axis[VCART_AXES];    /* PMC axis of the left drive, right drive and
                                steering motor (own: 0, 1, 2) */
    int polarity[VCART_AXES];/* +1, or -1 where positive ticks move the wheel
                                backward / turn the knuckle right (own: +1, +1, +1) */

    /* Control cycle and limits. */
    double control_rate;       /* Hz, control cycle rate (100) */
    double max_speed;          /* m/s, at the rear axle midpoint (1.5) */
    double max_acceleration;   /* m/s^2 (1.0) */
    double max_curvature;      /* 1/m, what the steering allows
                                  (tan(35 deg) / wheelbase = 1.077) */
    double max_curvature_rate; /* 1/(m s) (2.0) */
    double max_steer_rate;     /* rad/s of the bicycle steering angle (1.0); the
                                  curvature rate is also held below
                                  max_steer_rate / wheelbase */
    double following_error;    /* m, desired-versus-actual wheel travel that
                                  stops the cart (0.10) */
    double steer_following_error; /* rad, the same for the driven knuckle (own: 0.10) */

    /* What vcart_create() loads into the board. */
    bool configure_board;      /* load the filters and error limit below (own: true) */
    pmc_filter filter[VCART_AXES]; /* PID of each axis ({160, 2, 200, 1000, 1024 us}
                                      drives, {200, 1, 600, 1000, 256 us} steering) */
    int32_t board_error_limit; /* ticks, the LM628's own excessive-error limit,
                                  with motor off, a backstop; 0 leaves the
                                  board's setting (2000) */
} vcart_def;

/*
 * The software's own settings (those marked "own" above), every field that
 * describes the cart zero: fill those from the cart's description before
 * vcart_create(), which refuses a zero wheelbase.
 */
vcart_def vcart_base_def(void);

/* 0 if d describes a usable cart; else -1 naming the field and its range in err. */
int vcart_check_def(const vcart_def *d, char *err, size_t errlen);

/*
 * One bicycle segment. The cart leaves its present state (speed, curvature)
 * at once and continues smoothly: speed ramps to velocity at acceleration,
 * curvature ramps to curvature at curvature_rate, and the cart stops after
 * length metres of path, decelerating at acceleration.
 */
typedef struct vcart_bicycle_segment {
    double length;         /* m, path length from the present position, >= 0 */
    double velocity;       /* m/s, signed cruise speed (< 0 reverses), |v| <=
                              max_speed; 0 stops (length is then unused) */
    double acceleration;   /* m/s^2, > 0 and <= max_acceleration */
    double curvature;      /* 1/m, target curvature, |k| <= max_curvature */
    double curvature_rate; /* 1/(m s), how fast curvature moves to its target,
                              >= 0 and <= the curvature-rate limit; 0 = the limit */
} vcart_bicycle_segment;

/*
 * One wheelchair segment: the same motion given as a yaw rate. The cart keeps
 * the path curvature turn_rate / velocity through every speed ramp, so the
 * path is the same whatever the speed profile. With velocity 0 and angle not 0
 * a turn on the spot is asked; a steered cart cannot, so it turns by angle on
 * its tightest circle instead (VCART_LIMITED).
 */
typedef struct vcart_wheelchair_segment {
    double length;       /* m, path length, >= 0 (velocity != 0) */
    double angle;        /* rad, heading change wanted with velocity 0 */
    double velocity;     /* m/s, signed, |v| <= max_speed */
    double acceleration; /* m/s^2, > 0 and <= max_acceleration */
    double turn_rate;    /* rad/s, yaw rate at velocity; |w| <= max_speed *
                            max_curvature; with velocity 0 only its size counts */
    double turn_acceleration; /* rad/s^2, >= 0, how fast the yaw rate moves to
                                 turn_rate at velocity; 0 = the cart's limit */
} vcart_wheelchair_segment;

/* A pose with its velocity, world frame. */
typedef struct vcart_pose {
    double x, y;   /* m, rear axle midpoint */
    double theta;  /* rad, heading (not wrapped: it counts whole turns) */
    double v;      /* m/s, forward speed */
    double omega;  /* rad/s, yaw rate */
    double time;   /* s, when it held */
} vcart_pose;

/* What the cart is doing, at the last control cycle. */
typedef struct vcart_state {
    double time;         /* s, last control cycle */
    double speed;        /* m/s, commanded speed now (signed) */
    double acceleration; /* m/s^2, commanded acceleration now (signed) */
    double curvature;    /* 1/m, commanded curvature now */
    double turn_rate;    /* rad/s, speed * curvature */
    double remaining;    /* m, path length left before the cart stops */
    double knuckle_angle;/* rad, set-point of the driven knuckle */
    bool segment_active; /* a segment is still running */
    unsigned exceptions; /* VCART_EXC_* latched */
    unsigned bumpers;    /* zones in contact (bit = zone) */
} vcart_state;

typedef enum vcart_event_kind {
    VCART_EV_BUMPER = 0,        /* a bumper zone touched: stopped, exception */
    VCART_EV_FOLLOWING_ERROR,   /* desired and actual drifted apart: stopped */
    VCART_EV_SEGMENT_COMPLETE,  /* the segment's end was reached */
    VCART_EV_LIMIT,             /* a command was limited to what the cart can do */
    VCART_EV_INVALID_COMMAND,   /* a command was refused */
    VCART_EV_KINDS
} vcart_event_kind;

#define VCART_DETAIL_MAX 200

/* One event. */
typedef struct vcart_event {
    vcart_event_kind kind;
    double time;   /* s: the control cycle or bumper input where it happened; a
                      command's event carries the time of the last cycle */
    int zone;      /* VCART_ZONE_* for a bumper event, else -1 */
    int axis;      /* VCART_AXIS_* for a following error, else -1 */
    char detail[VCART_DETAIL_MAX]; /* what happened, in words and SI numbers */
} vcart_event;

/*
 * Called at once for every event, from the call that raised it. It may call
 * the cart's functions: a segment it gives starts at the next control cycle.
 */
typedef void (*vcart_callback)(void *ctx, const vcart_event *ev);

/* Name of an event kind ("bumper", "following_error", ...). */
const char *vcart_event_name(vcart_event_kind k);

typedef struct vcart vcart;

/*
 * Creates a virtual cart on a board: checks def, loads the filters (if asked),
 * stops whatever ran on the axes and holds them where they stand. The board
 * must outlive the cart. NULL with a message in err on failure.
 */
vcart *vcart_create(const vcart_def *def, pmc_board *board, char *err, size_t errlen);

/* Frees the cart (the board stays as it is); safe on NULL. */
void vcart_destroy(vcart *vc);

/* The control cycle period, s (1 / control_rate). */
double vcart_period(const vcart *vc);

/*
 * Replaces the current segment by a bicycle segment, from the next control
 * cycle on. A refused command leaves the cart doing what it was doing.
 */
int vcart_bicycle(vcart *vc, const vcart_bicycle_segment *seg, char *err, size_t errlen);

/* The same with a wheelchair segment. */
int vcart_wheelchair(vcart *vc, const vcart_wheelchair_segment *seg, char *err,
                     size_t errlen);

/*
 * Whether a cart of definition d refuses the segment whatever it is doing:
 * vcart_bicycle() and vcart_wheelchair() on a cart at rest without latched
 * exceptions, no board touched. VCART_E_INVALID with the very message the
 * cart would give (or vcart_check_def()'s, for a bad d); VCART_OK or
 * VCART_LIMITED (what the cart at rest would apply, in err) when accepted.
 */
int vcart_check_bicycle(const vcart_def *d, const vcart_bicycle_segment *seg, char *err,
                        size_t errlen);
int vcart_check_wheelchair(const vcart_def *d, const vcart_wheelchair_segment *seg, char *err,
                           size_t errlen);

/*
 * Smooth stop where the cart is, decelerating at acceleration (m/s^2, > 0 and
 * <= max_acceleration; 0 = max_acceleration), curvature held.
 */
int vcart_stop(vcart *vc, double acceleration, char *err, size_t errlen);

/*
 * One control cycle at time t (s, increasing), every vcart_period() seconds:
 * reads the encoders, dead-reckons, checks the following error, advances the
 * segment and loads the next set-points into the board.
 */
int vcart_cycle(vcart *vc, double t, char *err, size_t errlen);

/*
 * The bumper inputs at time t: bit z set while zone z (VCART_ZONE_*) is in
 * contact. A new contact stops the cart at once, latches the zone's exception
 * and raises a VCART_EV_BUMPER event; contacts of a zone already latched
 * change nothing more.
 */
int vcart_set_bumpers(vcart *vc, double t, unsigned mask, char *err, size_t errlen);

/*
 * Clears the given latched exceptions (VCART_EXC_*). A bumper still in
 * contact stays latched (VCART_E_STILL); the others are cleared anyway.
 */
int vcart_reset(vcart *vc, unsigned exceptions, char *err, size_t errlen);

/* The latched exceptions (VCART_EXC_*). */
unsigned vcart_exceptions(const vcart *vc);

/* The dead-reckoned pose and velocity, as of the last cycle or bumper input. */
void vcart_estimate(const vcart *vc, vcart_pose *pose);

/* The pose the cart is commanded to have now (integrated from the segments). */
void vcart_reference(const vcart *vc, vcart_pose *pose);

/* Sets the dead-reckoned and the commanded pose (the cart's place in the world). */
void vcart_set_pose(vcart *vc, double x, double y, double theta);

/* What the cart is doing. */
void vcart_get_state(const vcart *vc, vcart_state *st);

/* Takes the oldest queued event; false if there is none. */
bool vcart_poll_event(vcart *vc, vcart_event *ev);

/* Events dropped because the queue was full (it keeps the newest 64). */
unsigned long vcart_events_lost(const vcart *vc);

/* Sets (or with fn NULL removes) the event callback. */
void vcart_set_callback(vcart *vc, vcart_callback fn, void *ctx);

/*
 * The knuckle angles of the control model for a curvature (rad, + left):
 * the driven knuckle where the steering law puts it, the other where the
 * four-bar linkage (arms and tie rod) follows. -1 if the linkage cannot reach.
 */
int vcart_knuckle_angles(const vcart_def *d, double curvature, double *left, double *right);

/*
 * Snapshots: the whole state of a cart saved and put back, for branching a
 * simulated run (the simulation saves its plant, its boards and its carts
 * together, and restores them together). A real cart has no use for them.
 * Saved: the control model and the limits worked out from it, the last
 * cycle's time, the segment and its plan, the commanded state now and one
 * period ahead, the dead reckoning and the last encoder readings, latched
 * exceptions and bumper inputs, the event queue and its count of lost
 * events. Not saved: the board and the callback, which stay the restored
 * cart's own; restoring commands nothing to the board (restore it too).
 */
typedef struct vcart_snapshot vcart_snapshot;

/* Saves the state of vc (about 15 kB, most of it the event queue); NULL
   when out of memory. Free it with vcart_snapshot_free(). */
vcart_snapshot *vcart_save(const vcart *vc);

/*
 * Puts vc in the state of snap, control model included. Returns VCART_OK,
 * or VCART_E_INVALID with a message in err and vc unchanged when vc's board
 * samples at another period than the saved cart's did or lacks one of its
 * axes.
 */
int vcart_restore(vcart *vc, const vcart_snapshot *snap, char *err, size_t errlen);

/* Frees a snapshot; safe on NULL. */
void vcart_snapshot_free(vcart_snapshot *snap);

#endif
