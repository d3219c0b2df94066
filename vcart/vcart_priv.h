/*
 * vcart_priv.h - inside the virtual cart: the motion plan of a segment, the
 * control model's kinematics, and the cart's state. Private to vcart/.
 */
#ifndef MARIE_VCART_PRIV_H
#define MARIE_VCART_PRIV_H

#include "vcart.h"

/* Radians per degree. */
#define VCART_DEG (M_PI / 180.0)

#define VCART_QUEUE 64
#define VCART_PHASES 4

/*
 * The motion of one segment as a function of the time tau since it began:
 * speed in up to four phases of constant acceleration along the direction
 * sigma, curvature in one linear ramp. Closed form, so the stop lands on the
 * segment's end exactly.
 */
typedef struct vcart_plan {
    double sigma;              /* +1 forward, -1 reverse */
    double u0;                 /* m/s, initial speed along sigma (may be < 0) */
    int nphase;
    double dur[VCART_PHASES];  /* s */
    double acc[VCART_PHASES];  /* m/s^2 along sigma */
    double t_start[VCART_PHASES + 1]; /* s, phase boundaries */
    double x_start[VCART_PHASES + 1]; /* m along sigma at the boundaries */
    double u_start[VCART_PHASES + 1]; /* m/s along sigma at the boundaries */
    double k0, k1, krate;      /* 1/m, 1/m, 1/(m s) >= 0 */
    double t_curv;             /* s, end of the curvature ramp */
    double length;             /* m, as commanded */
} vcart_plan;

/* What building a plan had to do beyond the command. */
typedef struct vcart_plan_note {
    double braking;   /* m/s^2, raised braking to stop within length (0 = none) */
    double overshoot; /* m, past the end because even max braking is too weak */
} vcart_plan_note;

/* A speed profile from v0 (signed) to cruise vc (signed) over length, braking at
   up to a_max where acceleration cannot stop in time; curvature k0 -> k1. */
void vcart_plan_build(vcart_plan *p, double v0, double vc, double acceleration,
                      double length, double a_max, double k0, double k1,
                      double krate, vcart_plan_note *note);

/* Signed path coordinate, speed, acceleration and curvature at tau. */
void vcart_plan_eval(const vcart_plan *p, double tau, double *s, double *v,
                     double *a, double *k);

/* Integral of curvature times speed (heading change, rad) over [t0, t1]. */
double vcart_plan_heading(const vcart_plan *p, double t0, double t1);

/* Path length still to travel after tau, m >= 0. */
double vcart_plan_remaining(const vcart_plan *p, double tau);

/* Time at which both speed and curvature have settled, s. */
double vcart_plan_duration(const vcart_plan *p);

/* --- control model -------------------------------------------------------- */

/* Angle of the driven knuckle for curvature k, by the steering law. */
double vcart_model_knuckle(const vcart_def *d, double k);

/* Curvature for which the steering law puts the driven knuckle at delta. */
double vcart_model_curvature(const vcart_def *d, double delta);

/* Largest curvature magnitude the steering allows (max_curvature and the stop). */
double vcart_model_max_curvature(const vcart_def *d);

/* Chord of an arc of length ds turning by dth: sin(dth/2)/(dth/2) * ds. */
double vcart_model_chord(double ds, double dth);

/* --- the cart -------------------------------------------------------------- */

/* The commanded state at one instant. */
typedef struct vcart_ref {
    double v, a, k;        /* m/s, m/s^2, 1/m */
    double wheel[2];       /* m, commanded travel of the left and right wheel */
    double steer;          /* ticks, commanded steering encoder */
    double x, y, th;       /* commanded pose */
} vcart_ref;

struct vcart {
    vcart_def def;
    pmc_board *board;
    double period;           /* s */
    double drive_ticks_per_m;/* encoder ticks per metre of wheel travel */
    double steer_ticks_per_rad; /* encoder ticks per radian of the knuckle */
    double k_max;            /* 1/m, effective curvature limit */
    double krate_max;        /* 1/(m s), effective curvature-rate limit */
    double stream_acc[VCART_AXES]; /* ticks/s^2, the board's ramps */
    double stream_vmin;      /* ticks/s, the smallest cruise velocity the board holds */
    double sample;           /* s, the board's servo sample period */

    /* Time: the last control cycle. */
    bool started;
    double t_last;

    /* Commanded state: at the last cycle, and one period ahead (loaded). */
    vcart_ref cur, next;
    double wheel_origin[2];  /* ticks of each drive at wheel travel 0 */

    /* The running segment. */
    bool active;
    bool pending;            /* starts at the next cycle */
    vcart_plan plan;
    long ncycle;             /* cycles since the plan began: `cur` is at
                                plan time ncycle * period */

    /* Dead reckoning from the rear encoders. */
    int32_t enc[VCART_AXES]; /* last reading, ticks */
    vcart_pose est;

    /* Safety. */
    unsigned exceptions;
    unsigned bumpers;

    /* Events. */
    vcart_event queue[VCART_QUEUE];
    int qhead, qcount;
    unsigned long lost;
    vcart_callback cb;
    void *cb_ctx;
};

/* Queues an event and calls the callback. */
void vcart_emit(vcart *vc, vcart_event_kind kind, double time, int zone, int axis,
                const char *fmt, ...) __attribute__((format(printf, 6, 7)));

/* --- the board (vcart_io.c) ------------------------------------------------ */

extern const char *const vcart_axis_names[VCART_AXES];
extern const char *const vcart_zone_names[VCART_ZONES];

/* Says which axis refused what; returns VCART_E_DRIVER. */
int vcart_driver_error(const vcart *vc, int i, const char *what, int rc, char *err,
                       size_t errlen);

/* The actual positions of the three axes, ticks. */
int vcart_read_encoders(const vcart *vc, int32_t enc[VCART_AXES], char *err, size_t errlen);

/* Wheel travel of drive i (0 left, 1 right) since creation, m. */
double vcart_wheel_travel(const vcart *vc, int i, int32_t enc);

/* Driven knuckle angle for a steering encoder reading, rad. */
double vcart_knuckle_of(const vcart *vc, double ticks);

/* Steering encoder ticks for curvature k. */
double vcart_steer_ticks(const vcart *vc, double k);

/* Advances the dead-reckoned pose to the readings enc at time t. */
void vcart_dead_reckon(vcart *vc, double t, const int32_t enc[VCART_AXES]);

/* Commands the cart to stay where the readings enc put it (no segment). */
void vcart_hold_here(vcart *vc, const int32_t enc[VCART_AXES]);

/* Stops every axis at once and holds the cart where the readings enc put it. */
int vcart_halt(vcart *vc, const int32_t enc[VCART_AXES], char *err, size_t errlen);

/* Loads the set-points of `next` into the board and starts the three axes. */
int vcart_stream(vcart *vc, char *err, size_t errlen);

/* --- guards (vcart_safety.c) ------------------------------------------------ */

/* Latches the following-error exception (and stops) if an axis strayed. */
int vcart_check_following(vcart *vc, double t, const int32_t enc[VCART_AXES], char *err,
                          size_t errlen);

/* Replaces the segment by a plan from the present commanded state. */
void vcart_begin(vcart *vc, const vcart_plan *p);

#endif
