/*
 * sensors.h - ASSIM: what the sensors mounted on the robots report.
 *
 * One Embree 3 scene per simulation holds the world's extruded polygons as one
 * static mesh and each robot's shape as an instance that follows the robot.
 * A sensor never sees its own robot; it sees every other one. Every sensor
 * samples at its own rate on the simulation clock and keeps its latest
 * reading with its time stamp. Units: SI, angles in radians.
 */
#ifndef MARIE_SENSORS_H
#define MARIE_SENSORS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "world.h"

#define SENSORS_MAX_PATH 8 /* surfaces remembered on one echo's path */

/* --- the scene ------------------------------------------------------------ */

typedef struct sensors_scene sensors_scene;

/* The version of Embree the sensors were built with, e.g. "3.13.5". */
const char *sensors_embree_version(void);

/* Builds the scene of a world, robots at their world poses. NULL + err on failure. */
sensors_scene *sensors_scene_create(const world_db *w, char *err, size_t errlen);
void sensors_scene_destroy(sensors_scene *s);

/* Moves a robot's shape; takes effect at the next sensors_scene_commit(). */
void sensors_scene_set_pose(sensors_scene *s, int robot, double x, double y,
                            double yaw);
void sensors_scene_commit(sensors_scene *s);
/*
 * The same for the sensor layer only: the poses become current for every
 * sensor at once, and Embree's tree is rebuilt by the next sensors_step() or
 * sensors_sample_all() that casts rays (or the next sensors_scene_commit()).
 * Most samples on the clock (collision zones, floor detectors) cast none.
 * Rays cast with sensors_cast() need sensors_scene_commit().
 */
void sensors_scene_commit_poses(sensors_scene *s);

/* What a ray met. A surface is an obstacle (robot = -1) or a robot's shape
   (obstacle = -1) or the floor (both -1, material = floor material there). */
typedef struct sensors_hit {
    double t;            /* m along the (unit) ray direction */
    double p[3];         /* m, world hit point */
    double n[3];         /* unit surface normal, facing the ray's origin side */
    int obstacle;        /* obstacle index, or -1 */
    int robot;           /* robot index, or -1 */
    int material;        /* material index */
} sensors_hit;

/*
 * Casts one ray from org along the unit vector dir up to tmax, ignoring the
 * shape of robot `ignore` (-1 ignores none). The floor (z = 0) counts as a
 * surface. Returns true and fills *hit when something is met.
 */
bool sensors_cast(const sensors_scene *s, const double org[3],
                  const double dir[3], double tmax, int ignore,
                  sensors_hit *hit);

/* Name of a surface for echo paths and logs: the obstacle's or robot's name, or "floor". */
const char *sensors_surface_name(const sensors_scene *s, int obstacle, int robot);

/* --- readings ------------------------------------------------------------- */

typedef struct sensors_echo {
    double t;          /* s, time of flight from transmission */
    double range;      /* m, c t / 2 */
    double amplitude;  /* pressure amplitude relative to the echo of a perfect
                          reflector normal at 1 m (1.0 = 0 dB) */
    int transmitter;   /* sensor index of the transmitter on robot tx_robot */
    int tx_robot;      /* robot whose transducer sent it (crosstalk if not ours) */
    int npath;         /* surfaces met, <= SENSORS_MAX_PATH */
    int path_obstacle[SENSORS_MAX_PATH]; /* obstacle index or -1 */
    int path_robot[SENSORS_MAX_PATH];    /* robot index or -1 */
} sensors_echo;

/* The latest reading of one sensor. Arrays are owned by the sensor state. */
typedef struct sensors_reading {
    world_sensor_kind kind;
    int robot, sensor;   /* indices into the world's robots and the type's sensors */
    double t;            /* s, simulation time of the sample; < 0 before the first */
    double mount[4];     /* world pose of the sensor: x, y, z (m), yaw (rad) */

    /* ideal and sonar: range in m, NAN when nothing was returned */
    double range;

    /* laser: per beam; ranges[i] is NAN for no return */
    int nbeams;
    double *ranges;      /* m */
    double *intensities; /* relative (see world_laser_def), 0 for no return */
    double *angles;      /* rad, relative to the mount yaw */

    /* sonar: the whole echo train, in order of arrival */
    int nechoes;
    sensors_echo *echoes;
    double threshold;    /* the detection threshold used for this ping, as amplitude */

    /* collision */
    bool contact;
    int contact_obstacle; /* -1 if none */
    int contact_robot;    /* -1 if none */

    /* grid line */
    bool on_line;
    int line;            /* index of the line under the detector (signed), family 0 or 1 */
    int line_family;     /* 0: lines along the grid orientation, 1: across */
    double offset;       /* m, lateral offset of the line from the detector centre */
    int crossings;       /* lines entered since the start */

    /* transponder */
    bool found;
    int id;
    double rel_x, rel_y; /* m, transponder position in the robot frame */
} sensors_reading;

/* --- the sensors of a simulation ------------------------------------------ */

typedef struct sensors_sim sensors_sim;

/*
 * Creates the state of every sensor of every robot in the world, with noise
 * streams seeded from seed (each sensor its own stream). The scene is used,
 * not owned.
 */
sensors_sim *sensors_sim_create(const world_db *w, sensors_scene *scene,
                                uint64_t seed, char *err, size_t errlen);
void sensors_sim_destroy(sensors_sim *ss);

/* The earliest time at which some sensor is due, s. */
double sensors_next_time(const sensors_sim *ss);

/*
 * Samples every sensor due at time t (its period elapsed), after the scene's
 * robot poses have been set and committed for t. Returns how many sampled.
 */
int sensors_step(sensors_sim *ss, double t);

/* Samples every sensor now, whatever its rate (ASSIM stand-alone mode). */
void sensors_sample_all(sensors_sim *ss, double t);

/* The latest reading of one sensor. */
const sensors_reading *sensors_get(const sensors_sim *ss, int robot, int sensor);

/* Bumper or contact state from the plant, for collision zones in physical runs. */
void sensors_set_contact(sensors_sim *ss, int robot, int zone, bool contact);

/*
 * Writes one reading as a JSON object (one line, no trailing newline) into
 * buf. Returns the length, or -1 if it does not fit.
 */
int sensors_reading_json(const sensors_sim *ss, const sensors_reading *r,
                         bool echoes, char *buf, size_t len);

/* --- the ultrasonic model (sonar.c) ---------------------------------------- */

/* One transducer taking part in a ping. */
typedef struct sensors_sonar_tx {
    const world_sonar_def *def;
    double pos[3];   /* m, world */
    double yaw;      /* rad, world heading of the axis */
    double pitch;    /* rad */
    int robot;       /* robot carrying it */
    int sensor;      /* sensor index on that robot's type */
} sensors_sonar_tx;

/*
 * Fires the transducers tx[0..ntx) together and computes what receiver
 * tx[rx] hears: every echo of every transmitter's ping (crosstalk included),
 * the first echo above threshold giving out->range. Noise draws come from
 * *rng (a per-sensor stream). Fills out->echoes (at most max_echoes kept,
 * in order of arrival), out->nechoes, out->range and out->threshold.
 */
void sensors_sonar_ping(const sensors_scene *s, const sensors_sonar_tx *tx,
                        int ntx, int rx, uint64_t *rng, sensors_reading *out,
                        int max_echoes);

/* What a ray cast by the sonar model was for (sensors_sonar_ray.kind). */
typedef enum sensors_sonar_ray_kind {
    SENSORS_SONAR_RAY_BUNDLE = 0, /* a leg of a bundle ray (first or after a bounce) */
    SENSORS_SONAR_RAY_PATH,       /* checks a leg of an image-source path */
    SENSORS_SONAR_RAY_SHADOW      /* checks that a receiver sees a point */
} sensors_sonar_ray_kind;

/* One ray cast by the model, for drawing a ping or replaying it. */
typedef struct sensors_sonar_ray {
    double org[3];  /* m, world */
    double dir[3];  /* unit */
    double tmax;    /* m, reach asked for */
    double len;     /* m, to the hit, or tmax when nothing was met */
    bool hit;
    int ignore;     /* robot skipped by the cast, -1 for none */
    int kind;       /* sensors_sonar_ray_kind */
    int tx;         /* index of the transmitter in the ping's tx[] */
} sensors_sonar_ray;

/* Caller-owned record of the rays of pings: the first cap are kept. */
typedef struct sensors_sonar_trace {
    sensors_sonar_ray *rays; /* cap entries, or NULL to count only */
    int cap;
    int n;                   /* kept so far, <= cap */
    long long cast;          /* rays cast so far, kept or not */
} sensors_sonar_trace;

/*
 * Fires tx[0..ntx) together, as sensors_sonar_ping(), and fills what every
 * transducer hears at once, tracing each bundle only once: out[i] and rng[i]
 * belong to receiver tx[i]; a NULL out[i] skips that receiver. Each out[i]
 * equals what sensors_sonar_ping(..., i, rng[i], out[i], ...) gives. trace
 * (optional, may be NULL) records the rays cast.
 */
void sensors_sonar_fire(const sensors_scene *s, const sensors_sonar_tx *tx,
                        int ntx, uint64_t *const *rng, sensors_reading *const *out,
                        int max_echoes, sensors_sonar_trace *trace);

/* Speed of sound of a transducer's air, m/s: speed_of_sound if > 0, else
   331.3 sqrt(1 + T / 273.15) from the temperature T in degrees C. */
double sensors_sonar_speed(const world_sonar_def *d);

/* Air absorption, dB/m: absorption if >= 0, else ISO 9613-1 at the
   transducer's frequency, temperature and humidity, at 101.325 kPa. */
double sensors_sonar_absorption(const world_sonar_def *d);

/* One-way pressure directivity of the piston transducer at theta (rad) off
   its axis: 2 J1(ka sin theta) / (ka sin theta), signed, 1 on the axis,
   0 behind the face (theta > pi / 2). */
double sensors_sonar_directivity(const world_sonar_def *d, double theta);

/* Checks a sonar def; 0, or -1 with what is wrong in err. */
int sensors_sonar_check(const world_sonar_def *d, char *err, size_t errlen);

#endif
