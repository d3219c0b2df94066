/*
 * plant.h - the carts as physics sees them (ODE behind this API).
 *
 * The plant knows nothing of control: it takes the normalized output -1..1
 * of each motor amplifier, and gives encoder counts, bumper contacts and,
 * for the simulation only, the ground truth. One plant holds every robot of
 * a world, so that robots collide with obstacles and with each other.
 *
 * No header above sim/ includes ODE; nothing here exposes it.
 */
#ifndef MARIE_PLANT_H
#define MARIE_PLANT_H

#include "world.h"

/*
 * Plant parameters that differ from the robot type (a fidelity study's
 * deliberate discrepancy). Start from plant_override_none(); a field left
 * NaN keeps the robot type's value.
 */
typedef struct plant_override {
    double rear_left_wheel_radius;  /* m */
    double rear_right_wheel_radius; /* m */
    double front_wheel_radius;      /* m */
    double wheelbase;               /* m */
    double rear_track;              /* m */
    double kingpin_track;           /* m */
    double steer_arm_length;        /* m */
    double steer_arm_angle;         /* rad */
    double mass;                    /* kg, chassis */
    double torque_constant;         /* N m / A, drive motors */
    double emf_constant;            /* V s / rad, drive motors */
    double resistance;              /* ohm, drive motors */
    double drive_static_friction;   /* N m at the wheel */
    double drive_kinetic_friction;  /* N m at the wheel */
    double steer_static_friction;   /* N m at the knuckle */
    double steer_kinetic_friction;  /* N m at the knuckle */
    double tyre_friction_scale;     /* multiplies every floor friction */
    double drive_encoder_ticks;     /* counts per drive motor turn, whole (the plant's
                                       encoders and what the board counts; the virtual
                                       cart keeps its control model's) */
    double steer_encoder_ticks;     /* counts per steering motor turn, whole */
    double steer_offset;            /* rad, + left: where the knuckles stand when the
                                       steering encoder reads 0 (a steering zeroed
                                       off straight); the control model believes 0 */
} plant_override;

/* An override with every field NaN (changes nothing). */
plant_override plant_override_none(void);

/*
 * Checks robot type t with the overrides ov (NULL: none) as plant_create()
 * does: every value in its range, and a steering linkage with room for its
 * tie rod that does not lock short of the steering stop. 0, or -1 with
 * "robot 'NAME': what is wrong" in err, NAME being robot.
 */
int plant_check_type(const world_robot_type *t, const plant_override *ov, const char *robot,
                     char *err, size_t errlen);

typedef struct plant_def {
    double dt;            /* s, physics step (default 0.001) */
    double gravity;       /* m/s^2 (default 9.81) */
    double max_speed;     /* m/s; above it a robot has blown up (default 20) */
    const plant_override *overrides; /* nrobots entries, or NULL */
    /* Tyres (the same for every wheel). */
    double tyre_stiffness;       /* N/m, radial (default 2e5) */
    double tyre_damping;         /* N s/m, radial (default 2000) */
    double tyre_slip_stiffness;  /* longitudinal force / load per unit slip
                                    ratio (default 50) */
    double tyre_cornering_stiffness; /* lateral force / load per rad of slip
                                        angle (default 20) */
    double tyre_slip_speed;      /* m/s, speed below which the slip
                                    compliance stops shrinking (default 0.05) */
    /* Chassis contacts (bumpers against obstacles and other robots). */
    double bumper_stiffness;     /* N/m (default 2e6) */
    double bumper_damping;       /* N s/m (default 1e4) */
    double robot_friction;       /* Coulomb coefficient robot on robot (default 0.5) */
    double knuckle_mass;         /* kg, each steering knuckle without its wheel
                                    (default 0.4) */
} plant_def;

/* The defaults above. */
plant_def plant_default_def(void);

/* Wheel indices for per-wheel state. */
enum { PLANT_WHEEL_RL = 0, PLANT_WHEEL_RR, PLANT_WHEEL_FL, PLANT_WHEEL_FR, PLANT_WHEELS };

/* Everything the monitor can interrogate of one robot (simulation only). */
typedef struct plant_robot_state {
    double x, y, yaw;       /* m, m, rad: robot frame origin in the world */
    double z, roll, pitch;  /* m, rad, rad */
    double vx, vy;          /* m/s, world frame, at the robot origin */
    double v;               /* m/s, forward speed at the origin (robot x) */
    double omega;           /* rad/s, yaw rate */
    double wheel_speed[PLANT_WHEELS];  /* rad/s, wheel spin about its axle */
    double wheel_angle[PLANT_WHEELS];  /* rad, wheel spin angle (for drawing) */
    double slip[PLANT_WHEELS];         /* longitudinal slip ratio, -1..1 */
    double lateral_slip[PLANT_WHEELS]; /* rad, slip angle */
    double steer_left, steer_right;  /* rad, front wheel angles, + turns left */
    double motor_output[WORLD_AXES];   /* -1..1, mean over the last step */
    double motor_current[WORLD_AXES];  /* A */
    double motor_speed[WORLD_AXES];    /* rad/s at the motor shaft */
    int32_t encoder[WORLD_AXES];       /* ticks */
    bool bumper[WORLD_ZONES];          /* contact in each zone */
    double bumper_force[WORLD_ZONES];  /* N, normal contact force */
    double wheel_load[PLANT_WHEELS];   /* N, floor normal force on each tyre */
    double wheel_traction[PLANT_WHEELS]; /* N, floor force along the rolling
                                          direction (+ pushes forward) */
    double wheel_side_force[PLANT_WHEELS]; /* N, floor force across it (+ left) */
    int wheel_material[PLANT_WHEELS];  /* floor material under each tyre, -1 if
                                        the wheel is off the floor */
} plant_robot_state;

typedef struct plant_world plant_world;

/*
 * Builds the plant of every robot in the world at its world pose. The world
 * must outlive the plant (the floor and obstacles are read at every step).
 * Returns NULL with a message in err on failure.
 */
plant_world *plant_create(const world_db *w, const plant_def *def,
                            char *err, size_t errlen);
/* Frees the plant; safe on NULL. */
void plant_destroy(plant_world *p);

/*
 * Sets the amplifier input of one axis, -1..1 (clamped), held until changed,
 * from the start of the coming step. Returns 0, or -1 (output unchanged)
 * when u is NaN or infinite.
 */
int plant_set_output(plant_world *p, int robot, int axis, double u);

/*
 * The same from plant time t (s) on, within the coming step (an earlier t is
 * its start, a later one its end): each step drives the motor with the
 * mean of the inputs set during it, each weighted by the time it was held,
 * as a servo sampling faster than the physics step sees it. Returns 0, or
 * -1 (output unchanged) when u or t is NaN or infinite.
 */
int plant_set_output_at(plant_world *p, int robot, int axis, double u, double t);

/*
 * A jam of one axis (a fault) from the coming step on: a friction torque at
 * its output (the wheel's axle, or the driven knuckle's kingpin for the
 * steering), N m, static and kinetic, added to the drive train's own. The
 * axis stands still while what turns it stays within the sum and slides
 * against it beyond; 0 releases it. Returns 0, or -1 (nothing changed) for
 * a torque NaN, infinite or negative. Not in a snapshot, as the parameters
 * are not.
 */
int plant_set_brake(plant_world *p, int robot, int axis, double torque);

/* Encoder count of one axis, ticks, quantised from the motor shaft angle. */
int32_t plant_encoder(const plant_world *p, int robot, int axis);

/*
 * Advances the physics by one step of def->dt. Returns 0, or -1 when a robot
 * blew up (NaN or runaway speed), naming the robot and the time in err.
 */
int plant_step(plant_world *p, char *err, size_t errlen);

/* Simulation time, s (steps taken x dt). */
double plant_time(const plant_world *p);

/* Fills the ground truth of one robot. */
void plant_state(const plant_world *p, int robot, plant_robot_state *s);

/* The part of plant_state() asked for at every sensor sample and control
   cycle: the pose (x, y, yaw as there) and the bumpers. */
void plant_pose(const plant_world *p, int robot, double *x, double *y, double *yaw);
void plant_bumpers(const plant_world *p, int robot, bool bumper[WORLD_ZONES]);

/*
 * Moves a robot (at rest) to a new pose, as a hand would: upright on the
 * floor, wheels still, steering angle and encoder counts kept. Returns 0, or
 * -1 (nothing moved) when a coordinate is NaN or infinite.
 */
int plant_place(plant_world *p, int robot, double x, double y, double yaw);

/* Number of robots in the plant (those of the world, in its order). */
int plant_robot_count(const plant_world *p);

/*
 * The state of a plant between two steps, for branching a run: every
 * chassis body's position, orientation, velocities and force accumulators
 * bit for bit; the motors' currents and the inputs set so far for the
 * coming step; the wheels' spins, angles, friction state and last floor
 * forces; the steering's angles, rates and friction state; bumpers,
 * encoders, the step count (the time), the plant's own ODE random stream
 * and a blow-up. Restored into the plant it came from, or into another
 * plant of a world of the same name, robots and obstacles stepping the same
 * dt, the plant goes on as the saved one did: the same inputs give
 * bit-identical states. The parameters are not in it (plant_def, overrides,
 * the world itself): a plant built with others goes on with its own.
 */
typedef struct plant_snapshot plant_snapshot;

/* Saves the state of p (about 800 bytes per robot); NULL when out of
   memory. Free it with plant_snapshot_free(). */
plant_snapshot *plant_save(const plant_world *p);

/*
 * Puts p in the state of snap. Returns 0, or -1 with a message in err and p
 * unchanged when snap was taken in another world (name), with another number
 * of robots or obstacles, other robot names or another step length.
 */
int plant_restore(plant_world *p, const plant_snapshot *snap, char *err, size_t errlen);

/* Frees a snapshot; safe on NULL. */
void plant_snapshot_free(plant_snapshot *snap);

#endif
