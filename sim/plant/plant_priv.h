/*
 * plant_priv.h - the plant's internals, shared by sim/plant*.c only.
 *
 * Every robot is one ODE body, the chassis, carrying the wheels' and the
 * knuckles' mass. The steering is one coordinate of the plant's own: the
 * driven (left) knuckle's angle about its kingpin, the right knuckle
 * following through the closed-form trapezoid (see plant_linkage.c). Each
 * wheel's spin is the one coordinate its axle leaves free; the plant
 * integrates it itself, solved together with the tyre contact inside ODE's
 * LCP (see plant_wheel.c).
 */
#ifndef MARIE_PLANT_PRIV_H
#define MARIE_PLANT_PRIV_H

#include <ode/ode.h>

#include "plant.h"
#include "plant_linkage_priv.h"

/* Longest failure message kept for repeated calls after a blow-up. */
#define PLANT_MSG_MAX 512
/* Most contact points made between one robot and one other shape. */
#define PLANT_PAIR_CONTACTS 8
/* m/s, the fastest a chassis contact corrects its depth: a robot placed into
   an obstacle is pushed out, not shot out. */
#define PLANT_PUSH_OUT 1.0

/* A robot type's mechanical values after the scenario's overrides. */
typedef struct plant_params {
    world_chassis_def ch;       /* wheelbase, tracks, radii, masses, linkage */
    world_motor_def drive;      /* each rear wheel's motor */
    world_motor_def steer;      /* the steering motor */
    world_bumper_def bumper;    /* the bumper round the outline */
    double tyre_scale;        /* multiplies every floor friction */
    double steer_offset;      /* rad, the driven knuckle's angle at steering encoder 0 */
    double stop_left, stop_right; /* rad, the driven knuckle's stops (magnitudes):
                                     max_steer_angle, or short of the linkage's
                                     dead point when that comes first */
} plant_params;

/* A DC motor with its gearbox: parameters and electrical state. */
typedef struct plant_motor {
    double resistance, inductance;     /* ohm, H */
    double torque_constant;            /* N m / A */
    double emf_constant;               /* V s / rad */
    double gear_ratio, efficiency;     /* motor turns per output turn, 0..1 */
    double supply;                     /* V at output 1 */
    int ticks;                         /* encoder counts per motor turn */
    double u;                          /* -1..1, amplifier input (as last set) */
    double u_since;                    /* s, plant time from which u holds */
    double u_sum;                      /* s, integral of the input over the
                                          coming step up to u_since */
    double applied;                    /* -1..1, the input's mean over the last step */
    double current;                    /* A, at the end of the last step */
    /* Output torque over the coming step, implicit in the output speed w:
       torque = t0 - b w (N m, N m s / rad), from plant_motor_begin(). */
    double t0, b;
    /* The step's exponentials depend on dt and the motor only: worked out
       once for step_dt (0 until the first step). */
    double step_dt, step_carry, step_decay;
} plant_motor;

/* One wheel: its place on the chassis and its spin state. */
typedef struct plant_wheel {
    int knuckle;              /* -1 (rear wheel), or the knuckle it turns with:
                                 0 left, 1 right */
    double centre[3];         /* m, wheel centre in the chassis body frame (at
                                 zero steering for a front wheel) */
    double pin[3];            /* m, a front wheel's kingpin point at the wheel
                                 centre's height, chassis body frame */
    double radius;            /* m */
    double spin_inertia;      /* kg m^2 about the axle, with the motor rotor */
    int axis;                 /* motor axis driving it, or -1 */
    double static_friction;   /* N m, breakaway of the drive train */
    double kinetic_friction;  /* N m */
    double viscous_friction;  /* N m s / rad */
    double brake;             /* N m of a jam, within the frictions above (plant_set_brake) */
    double static_load;       /* N, share of the weight at rest */
    /* State. */
    double spin;              /* rad/s, relative to the carrier, + rolls forward */
    double angle;             /* rad, accumulated spin */
    bool stuck;               /* held by static friction */
    int dir;                  /* sign of the kinetic friction while sliding */
    double load, traction, side; /* N, floor forces of the last step */
    int material;             /* floor material under it, -1 if airborne */
    /* This step's contact. */
    dJointID joint;           /* NULL when off the floor */
    dJointFeedback fb;
    double fdir[3];           /* rolling direction, world */
    double inertia_eff;       /* kg m^2, spin inertia with the implicit damping */
    double drive;             /* N m s, I w + dt (t0 - friction): spin momentum */
    double rolling_force;     /* N, a free wheel's explicit rolling force */
    double contact[3];        /* m, world, the contact point of this step */
    double depth;             /* m, how deep that point is below the floor */
    /* This step's tyre (plant_tyre.c), from the state the last step left. */
    double rolling;           /* N m, rolling resistance moment on the spin */
    double patch;             /* m, half length of the contact patch */
    double sigma;             /* combined slip over the sliding limit (brush) */
    double bore_max;          /* N m, bore torque of the patch turning on the spot */
    double slide;             /* slip ratio at which the rolling tyre slides */
    double trail;             /* m, pneumatic trail of the lateral force */
} plant_wheel;

/* The tyre law of one step: the compliance of the rolling and lateral rows
   (m/(N s) per m/s of reference speed) and their Coulomb limits, which
   together never exceed the material's mu (the friction cone). */
typedef struct plant_tyre {
    double comp[2];
    double cap[2];            /* coefficients of the normal force */
} plant_tyre;

/* A polygon cut into convex pieces (itself when convex, else triangles). */
typedef struct plant_shape {
    int npieces;
    int *start;               /* npieces + 1 offsets into v */
    world_vec2 *v;              /* m, every piece's vertices, counter-clockwise */
    double (*box)[4];         /* per piece: xmin, ymin, xmax, ymax (m) */
    double all[4];            /* the whole shape's box */
} plant_shape;

/* What the sanity watch (plant_watch.c) keeps of the last step. */
typedef struct plant_watch {
    bool valid;               /* false after a placement: nothing to compare yet */
    bool forced;              /* the step being taken has a motor input */
    double heading[2];        /* the chassis' x axis in the floor plane, unit */
    double spin;              /* rad/s, the chassis' angular speed */
    double origin[3];         /* m, world, the robot frame's origin */
    double energy_ref;        /* J, at the start of the stretch without input */
    double kinetic_ref;       /* J, its part of motion */
} plant_watch;

/* One robot of the plant. */
typedef struct plant_robot {
    char name[WORLD_NAME_MAX];
    plant_params par;
    dBodyID chassis;
    dMass body_mass;          /* the chassis body's mass, about its centre */
    double origin[3];         /* m, robot origin in the chassis body frame */
    double com_chassis[3];    /* m, chassis body centre in the robot frame */
    /* At rest on loaded tyres, found by settling at creation. */
    double rest_z;            /* m, height of the origin (below 0: tyre deflection) */
    dMatrix3 rest_tilt;       /* chassis rotation without its yaw */
    plant_motor motor[WORLD_AXES];
    plant_wheel wheel[PLANT_WHEELS];
    /* The steering: knuckle 0 (left, driven by the motor), knuckle 1 (right,
       carried by the tie rod). */
    plant_linkage linkage;
    double steer[2];          /* rad, knuckle angles about the kingpins, + left */
    double steer_rate[2];     /* rad/s, relative to the chassis */
    double steer_inertia[2];  /* kg m^2 about each kingpin (the left one with
                                 the motor rotor's J G^2) */
    bool steer_stuck;         /* held by the steering's static friction */
    int steer_dir;            /* sign of the kinetic friction while turning */
    double steer_static, steer_kinetic, steer_viscous; /* N m, N m s/rad */
    plant_shape shape;        /* outline in the robot frame */
    plant_shape wshape;       /* the same in the world at this step */
    double bottom, top;       /* m, chassis extent above the floor */
    double reach;             /* m, farthest outline vertex from the origin */
    double wheel_reach;       /* m, farthest a wheel's disc reaches from the
                                 chassis body's centre, at any steering */
    bool bumper[WORLD_ZONES];
    double bumper_force[WORLD_ZONES];
    /* Encoder counts of the present state: the PMC reads them at every servo
       sample (four times per physics step), so they are worked out once. */
    int32_t encoder[WORLD_AXES];
    plant_watch watch;
} plant_robot;

/* A chassis contact: robot a against obstacle (b < 0) or robot b. */
typedef struct plant_contact {
    int a, b;
    double pos[3];            /* m, world */
    double normal[3];         /* unit, world, pointing into robot a */
    double depth;             /* m */
    double mu;
    int zone_a, zone_b;       /* world_zone on each robot (zone_b unused for obstacles);
                                 zone_a -1: a wheel's disc, no bumper's */
    double share_a, share_b;  /* each robot's bumper's share of the depth (0: rigid) */
    int pair;                 /* contacts of its robot-shape pair (that share a bumper) */
    dJointFeedback fb;
} plant_contact;

struct plant_world {
    const world_db *world;
    plant_def def;
    dWorldID ode;
    dJointGroupID group;      /* this step's contact joints */
    unsigned long seed;       /* ODE's random stream, kept per plant */
    long steps;
    int nrobots;
    plant_robot *robots;
    plant_shape *obstacles;   /* one per world obstacle */
    plant_contact *contacts;
    int ncontacts, cap;
    double *robot_z;          /* scratch: each robot's origin height this step */
    double (*region_box)[4];  /* floor regions' boxes, for the tyres' material lookups */
    double tyre_erp, tyre_cfm, bumper_erp, bumper_cfm;
    bool settling;            /* the carts settle at creation (plant.c) */
    bool failed;
    char failure[PLANT_MSG_MAX];
};

/* A rule a parameter must keep: whether it does, its name, value and the
   rule in words (with the unit). */
typedef struct plant_rule {
    bool ok;
    const char *what;
    double v;
    const char *rule;
} plant_rule;

/* 0 if every rule holds with a finite value; else -1 and "robot 'ROBOT':
   WHAT is V, it must be RULE" in err ("plant: ..." when robot is NULL). */
int plant_check_rules(const plant_rule *rules, size_t n, const char *robot, char *err,
                      size_t errlen);

/* plant_params.c: the type's values with the overrides, checked (0, or -1). */
int plant_params_resolve(const world_robot_type *t, const plant_override *ov,
                         plant_params *out, const char *robot, char *err,
                         size_t errlen);

/* plant_build.c: bodies and joints of one robot (0, or -1 with err). */
int plant_build_robot(plant_world *p, plant_robot *r, const world_robot_type *t,
                      const plant_override *ov, const world_robot *where,
                      char *err, size_t errlen);
/* plant_pose.c: a robot at rest at a pose in its rest state, the left
   knuckle at that angle (the right one through the trapezoid); recording
   its present configuration as the rest state. */
void plant_pose_robot(plant_robot *r, double x, double y, double yaw, double steer_left);
void plant_rest_robot(plant_robot *r);
void plant_free_robot(plant_robot *r); /* plant_build.c */

/* plant_motor.c: t0 and b for the coming step, which ends at plant time
   end; the current after it. */
void plant_motor_begin(plant_motor *m, double dt, double end);
void plant_motor_end(plant_motor *m, double w_out, double dt);
double plant_motor_voltage(const plant_motor *m);

/* plant_wheel.c: the tyre contact before the step; the spin after it. */
void plant_wheel_contact(plant_world *p, plant_robot *r, plant_wheel *w);
void plant_wheel_update(plant_world *p, plant_robot *r, plant_wheel *w);
/* Lowest rim point (world), rolling direction and depth below the floor. */
void plant_wheel_contact_point(const plant_robot *r, const plant_wheel *w, double p[3],
                               double fdir[3], double *depth);
/* Velocity (world, m/s) of the wheel's carrier at a world point: the
   chassis', plus a front wheel's turning about its kingpin. */
void plant_wheel_point_vel(const plant_robot *r, const plant_wheel *w, const double pos[3],
                           double v[3]);

/* plant_tyre.c: the rolling resistance moment (N m) of a wheel from the load
   and floor of the last step; the tyre law of this step (also setting the
   wheel's patch, sigma, bore_max and trail) at load N on material m, for
   the rolling row's slip velocity vx (m/s) with the wheel held as it will
   be over the step (the row's motion1 less the rolling speed), its
   reference speed ref and the spin's compliance extra (m/(N s)), and the
   lateral slip sy (tan of the slip angle). */
double plant_tyre_rolling(const plant_world *p, const plant_wheel *w);
void plant_tyre_law(const plant_world *p, plant_wheel *w, int m, double mu, double load,
                    double vx, double ref, double extra, double sy, plant_tyre *t);
/* The bore torque limit (N m) of a front wheel turning about its kingpin at
   rate (rad/s), from this step's patch and load. */
double plant_tyre_bore(const plant_wheel *w, double rate);

/* plant_shape.c: outlines as convex pieces, moved to a pose. */
int plant_shape_make(plant_shape *s, const world_vec2 *v, int n, char *err, size_t errlen);
int plant_shape_copy(plant_shape *dst, const plant_shape *src);
void plant_shape_place(plant_shape *dst, const plant_shape *src, double x, double y,
                       double yaw);
void plant_shape_free(plant_shape *s);

/* plant_collide.c: chassis contact joints before the step; bumpers after it. */
int plant_collide(plant_world *p, char *err, size_t errlen);
void plant_collide_feedback(plant_world *p);
/* Bumper zone of an outward normal given in the robot frame. */
int plant_zone_of(double nx, double ny);

/* plant_watch.c: whether a robot is still a cart on its tyres (0, or -1 with
   what is wrong in msg): before a step, after the wheels' contacts are made,
   of the state the last step left (tyres, energy); after a step (tilt,
   heading, speed). plant_watch_reset() forgets the last step. */
int plant_watch_before(const plant_world *p, plant_robot *r, char *msg, size_t n);
int plant_watch_after(const plant_world *p, plant_robot *r, char *msg, size_t n);
void plant_watch_reset(plant_robot *r);
/* Whether the tyres carry a robot put in its rest state (0, or -1 with msg). */
int plant_watch_rest(const plant_world *p, const plant_robot *r, char *msg, size_t n);

/* plant_linkage.c (the closed-form trapezoid is in plant_linkage.h) */
double plant_knuckle_angle(const plant_robot *r, int side); /* rad, + left */
double plant_knuckle_rate(const plant_robot *r, int side);  /* rad/s */
/* Sets the left knuckle's angle (within its stops), the right one's from
   the trapezoid, both at rest. */
void plant_steer_set(plant_robot *r, double left);
/* The steering over one step, after the tyre forces are known. */
void plant_steer_step(plant_robot *r, double dt);

/* plant_state.c: the robot frame's origin (world, m) and yaw (rad). */
void plant_robot_origin(const plant_robot *r, double pos[3], double *yaw);
/* Works out r->encoder from the bodies and wheel angles, after they change. */
void plant_update_encoders(plant_robot *r);

#endif
