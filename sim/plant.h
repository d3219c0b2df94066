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
#ifndef MARIE_SIM_PLANT_H
#define MARIE_SIM_PLANT_H

#include "world.h"

/*
 * Plant parameters that differ from the robot type (a fidelity study's
 * deliberate discrepancy). Start from sim_plant_override_none(); a field left
 * NaN keeps the robot type's value.
 */
typedef struct sim_plant_override {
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
} sim_plant_override;

/* An override with every field NaN (changes nothing). */
sim_plant_override sim_plant_override_none(void);

typedef struct sim_plant_def {
    double dt;            /* s, physics step (default 0.001) */
    double gravity;       /* m/s^2 (default 9.81) */
    double max_speed;     /* m/s; above it a robot has blown up (default 20) */
    const sim_plant_override *overrides; /* nrobots entries, or NULL */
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
} sim_plant_def;

/* The defaults above. */
sim_plant_def sim_plant_default_def(void);

/* Wheel indices for per-wheel state. */
enum { SIM_WHEEL_RL = 0, SIM_WHEEL_RR, SIM_WHEEL_FL, SIM_WHEEL_FR, SIM_WHEELS };

/* Everything the monitor can interrogate of one robot (simulation only). */
typedef struct sim_robot_state {
    double x, y, yaw;       /* m, m, rad: robot frame origin in the world */
    double z, roll, pitch;  /* m, rad, rad */
    double vx, vy;          /* m/s, world frame, at the robot origin */
    double v;               /* m/s, forward speed at the origin (robot x) */
    double omega;           /* rad/s, yaw rate */
    double wheel_speed[SIM_WHEELS];  /* rad/s, wheel spin about its axle */
    double wheel_angle[SIM_WHEELS];  /* rad, wheel spin angle (for drawing) */
    double slip[SIM_WHEELS];         /* longitudinal slip ratio, -1..1 */
    double lateral_slip[SIM_WHEELS]; /* rad, slip angle */
    double steer_left, steer_right;  /* rad, front wheel angles, + turns left */
    double motor_output[SIM_AXES];   /* -1..1, mean over the last step */
    double motor_current[SIM_AXES];  /* A */
    double motor_speed[SIM_AXES];    /* rad/s at the motor shaft */
    int32_t encoder[SIM_AXES];       /* ticks */
    bool bumper[SIM_ZONES];          /* contact in each zone */
    double bumper_force[SIM_ZONES];  /* N, normal contact force */
    double wheel_load[SIM_WHEELS];   /* N, floor normal force on each tyre */
    double wheel_traction[SIM_WHEELS]; /* N, floor force along the rolling
                                          direction (+ pushes forward) */
    double wheel_side_force[SIM_WHEELS]; /* N, floor force across it (+ left) */
    int wheel_material[SIM_WHEELS];  /* floor material under each tyre, -1 if
                                        the wheel is off the floor */
} sim_robot_state;

typedef struct sim_plant sim_plant;

/*
 * Builds the plant of every robot in the world at its world pose. The world
 * must outlive the plant (the floor and obstacles are read at every step).
 * Returns NULL with a message in err on failure.
 */
sim_plant *sim_plant_create(const sim_world *w, const sim_plant_def *def,
                            char *err, size_t errlen);
/* Frees the plant; safe on NULL. */
void sim_plant_destroy(sim_plant *p);

/*
 * Sets the amplifier input of one axis, -1..1 (clamped), held until changed,
 * from the start of the coming step. Returns 0, or -1 (output unchanged)
 * when u is NaN or infinite.
 */
int sim_plant_set_output(sim_plant *p, int robot, int axis, double u);

/*
 * The same from plant time t (s) on, within the coming step (an earlier t is
 * its start, a later one its end): each step drives the motor with the
 * mean of the inputs set during it, each weighted by the time it was held,
 * as a servo sampling faster than the physics step sees it. Returns 0, or
 * -1 (output unchanged) when u or t is NaN or infinite.
 */
int sim_plant_set_output_at(sim_plant *p, int robot, int axis, double u, double t);

/* Encoder count of one axis, ticks, quantised from the motor shaft angle. */
int32_t sim_plant_encoder(const sim_plant *p, int robot, int axis);

/*
 * Advances the physics by one step of def->dt. Returns 0, or -1 when a robot
 * blew up (NaN or runaway speed), naming the robot and the time in err.
 */
int sim_plant_step(sim_plant *p, char *err, size_t errlen);

/* Simulation time, s (steps taken x dt). */
double sim_plant_time(const sim_plant *p);

/* Fills the ground truth of one robot. */
void sim_plant_state(const sim_plant *p, int robot, sim_robot_state *s);

/* The part of sim_plant_state() asked for at every sensor sample and control
   cycle: the pose (x, y, yaw as there) and the bumpers. */
void sim_plant_pose(const sim_plant *p, int robot, double *x, double *y, double *yaw);
void sim_plant_bumpers(const sim_plant *p, int robot, bool bumper[SIM_ZONES]);

/*
 * Moves a robot (at rest) to a new pose, as a hand would: upright on the
 * floor, wheels still, steering angle and encoder counts kept. Returns 0, or
 * -1 (nothing moved) when a coordinate is NaN or infinite.
 */
int sim_plant_place(sim_plant *p, int robot, double x, double y, double yaw);

/* Number of robots in the plant (those of the world, in its order). */
int sim_plant_robot_count(const sim_plant *p);

#endif
