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

/* Robot `robot`'s pose as last committed into pose: x, y (m), yaw (rad).
   0, or -1 for no such robot (pose untouched). */
int sensors_scene_get_pose(const sensors_scene *s, int robot, double pose[3]);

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

/*
 * The latest reading of one sensor. The arrays of a reading from
 * sensors_get() are owned by the sensor state; those of a copy made by
 * sensors_reading_copy() by the copy (sensors_reading_free()).
 */
typedef struct sensors_reading {
    world_sensor_kind kind;
    int robot, sensor;   /* indices of the robot (world) and of the sensor on it
                            (its type's sensors first, then those mounted) */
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
 * streams seeded from seed (each sensor its own stream). Every sensor def is
 * checked as sensors_mount() checks one. The scene is used, not owned.
 */
sensors_sim *sensors_sim_create(const world_db *w, sensors_scene *scene,
                                uint64_t seed, char *err, size_t errlen);
void sensors_sim_destroy(sensors_sim *ss);

/* The earliest time at which some sensor is due, s. */
double sensors_next_time(const sensors_sim *ss);

/*
 * Samples every sensor due at time t (its period elapsed), after the scene's
 * robot poses have been set and committed for t. Returns how many sampled.
 * t becomes the present time (sensors_set_time). A non-finite t does nothing.
 */
int sensors_step(sensors_sim *ss, double t);

/* Samples every sensor that is on now, whatever its rate (ASSIM stand-alone
   mode), leaving the schedules alone; t becomes the present time. */
void sensors_sample_all(sensors_sim *ss, double t);

/*
 * The latest reading of sensor `sensor` of robot `robot`; NULL for no such
 * robot or sensor, or an unmounted one. The pointer stays valid, while its
 * contents change with every sample, until that sensor is unmounted or
 * sensors_sim_destroy(), and through sensors_restore() when the restore
 * leaves the sensor mounted with the same def.
 */
const sensors_reading *sensors_get(const sensors_sim *ss, int robot, int sensor);

/* Room in the echo train of a sonar's reading from sensors_get(), echoes. */
#define SENSORS_ECHO_ROOM 32

/*
 * The same reading, writable, for whoever falsifies what a sensor reports
 * (the simulator's faults) between its sample and its readers: values may be
 * changed, and a sonar's nechoes set anywhere up to SENSORS_ECHO_ROOM, but
 * no array replaced. The next sample overwrites it all.
 */
sensors_reading *sensors_edit(sensors_sim *ss, int robot, int sensor);

/* Bumper or contact state from the plant, for collision zones in physical runs. */
void sensors_set_contact(sensors_sim *ss, int robot, int zone, bool contact);

/*
 * Writes one reading as a JSON object (one line, no trailing newline) into
 * buf. Returns the length, or -1 if it does not fit, or if r is NULL or
 * names no sensor slot of ss. A copy of the reading of a sensor unmounted
 * since is still written (its slot keeps the name).
 */
int sensors_reading_json(const sensors_sim *ss, const sensors_reading *r,
                         bool echoes, char *buf, size_t len);

/*
 * The same into a buffer that grows as needed: *buf (NULL, or from malloc,
 * of *cap bytes) is doubled with realloc (from 4096 bytes, up to 1 GiB)
 * until the reading fits, and *buf and *cap updated. Returns the length, or
 * -1 when out of memory; *buf stays the caller's to free either way.
 */
int sensors_reading_json_grow(const sensors_sim *ss, const sensors_reading *r,
                              bool echoes, char **buf, size_t *cap);

/* --- mounting sensors at run time (schedule.c) ------------------------------
 *
 * A robot's sensors are slots 0, 1, ...: its type's sensors first, in the
 * type's order, then those mounted, in the order mounted. Indices never
 * shift: an unmounted sensor leaves its slot behind, for which sensors_get()
 * and sensors_def() return NULL, and a later mount takes a new slot. The
 * present time is the latest t given to sensors_step(), sensors_sample_all()
 * or sensors_set_time() (none before the first).
 */

/*
 * Tells the sensors the present time t (s) without sampling, for a clock
 * that is ahead of the last sensor step: sensors mounted or switched on
 * afterwards start after t. 0, or -1 if t is NaN or infinite.
 */
int sensors_set_time(sensors_sim *ss, double t);

/*
 * Mounts a sensor on robot `robot` (0 .. nrobots - 1). def is checked as
 * the world loader checks one (every number finite and within the loader's
 * range, a name of 1 to WORLD_NAME_MAX - 1 characters that no mounted sensor
 * of the robot has, a collision zone only on a robot type with a shape) and
 * copied: the caller's may go away. Returns the new sensor's index on the
 * robot (after every slot it had, whose indices stay), or -1 with err naming
 * the field and its range (or the robot index and the valid ones).
 *
 * Its noise stream is seeded from the simulation's seed, the robot and the
 * new index, as a type's sensor at that index would be: the same calls give
 * the same readings. It samples at (k + slot) / rate for k = 0, 1, ...
 * (slot 0, but g / G for a sonar of group g among G groups), from the first
 * of those instants after the present time (k = 0 when there is none): one
 * mounted at the present instant t of a step samples first at the next
 * instant after t. Its reading has t < 0 until then. A sonar fires with the
 * sonars of its group on every robot, crosstalk included; a group number
 * beyond the world's makes G = group + 1, and every sonar then moves to its
 * new slot from its first instant after the present (G never shrinks).
 */
int sensors_mount(sensors_sim *ss, int robot, const world_sensor_def *def, char *err,
                  size_t errlen);

/*
 * Unmounts sensor `sensor` of robot `robot` (a type's or a mounted one): it
 * stops sampling, its reading and arrays are freed, its slot stays (its
 * index is not reused). 0, or -1 for no such robot or sensor or one already
 * unmounted.
 */
int sensors_unmount(sensors_sim *ss, int robot, int sensor);

/*
 * Switches a mounted sensor off (on = false) or on. An off sensor does not
 * sample, in sensors_step() or sensors_sample_all(): its latest reading stays,
 * with its old time stamp. Switched on, it resumes on its own instants, from
 * the first after the present time; a grid-line detector does not count the
 * lines passed while it was off. 0 (also when already so), or -1 for no
 * such robot or sensor or an unmounted one.
 */
int sensors_enable(sensors_sim *ss, int robot, int sensor, bool on);

/* Sensor slots of robot `robot` (mounted or not), or -1 for no such robot. */
int sensors_count(const sensors_sim *ss, int robot);

/* The def in force of a sensor (the type's, or the copy of a mounted one),
   or NULL for no such robot or sensor or an unmounted one. */
const world_sensor_def *sensors_def(const sensors_sim *ss, int robot, int sensor);

/* Index of robot `robot`'s mounted sensor called name, or -1 if none. */
int sensors_find(const sensors_sim *ss, int robot, const char *name);

/* --- copies and snapshots (snapshot.c) --------------------------------------- */

/*
 * Copies *src into *dst, arrays included: afterwards dst owns its own
 * arrays (free them with sensors_reading_free()), src is untouched. dst
 * must be zeroed (sensors_reading r = {0}) or an earlier copy, whose arrays
 * are reused when big enough (nbeams, nechoes) and grown otherwise. 0, or
 * -1 when out of memory or an argument is NULL (then dst is as it was).
 */
int sensors_reading_copy(sensors_reading *dst, const sensors_reading *src);

/* Frees the arrays a copy owns and leaves *r with none; safe on a zeroed
   reading and on NULL. Never on a reading from sensors_get(). */
void sensors_reading_free(sensors_reading *r);

typedef struct sensors_snapshot sensors_snapshot;

/*
 * Saves everything of ss that changes during a run: every slot (mounted or
 * unmounted, on or off, the def of a mounted one), every sensor's noise
 * stream, schedule and latest reading (a deep copy), a grid-line detector's
 * previous position and crossings, the bumpers set by sensors_set_contact(),
 * the present time, the number of sonar groups, the seed, and the scene's
 * committed robot poses. NULL when out of memory. The snapshot depends on
 * nothing of ss: it can outlive it.
 */
sensors_snapshot *sensors_save(const sensors_sim *ss);

/*
 * Puts ss back in the state saved in snap: the sensors go on as they would
 * have from the save. ss must be of the same world as the snapshot's (a copy
 * of it will do): the same robots, each with its type's sensors as saved;
 * sensors mounted or unmounted since the save are put back as they were
 * (mounted after it: removed; unmounted after it: mounted again). The
 * scene's committed poses become the saved ones and poses set but not yet
 * committed are dropped. Readings of sensors whose def is unchanged keep
 * their address. 0, or -1 with what differs in err, and then ss is
 * unchanged.
 */
int sensors_restore(sensors_sim *ss, const sensors_snapshot *snap, char *err, size_t errlen);

/* Frees a snapshot; safe on NULL. */
void sensors_snapshot_free(sensors_snapshot *snap);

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

/* --- a bare Embree baseline (baseline.c) ----------------------------------- */

/*
 * Rays replayed through bare Embree calls, to measure what the sensor layer
 * adds to them (`marie bench`). Each ray is handed to Embree as the layer
 * hands over its own: origin and direction in float, reach cut just beyond
 * the floor, the ray mask that hides the robot it skips; and is cast by one
 * rtcIntersect1() over the scene's top level, with no refinement, no floor
 * test and no sensor model around it.
 */
typedef struct sensors_baseline sensors_baseline;

/* An empty list of rays in scene s (used, not owned); NULL if out of memory. */
sensors_baseline *sensors_baseline_create(const sensors_scene *s);

/* Frees the list; safe on NULL. */
void sensors_baseline_destroy(sensors_baseline *b);

/*
 * Appends the ray from org (m, world) along the unit vector dir up to tmax
 * (m), skipping robot `ignore` (-1: none), as sensors_cast() would cast it.
 * 0, or -1 if out of memory.
 */
int sensors_baseline_add(sensors_baseline *b, const double org[3], const double dir[3],
                         double tmax, int ignore);

/* Rays appended so far. */
long sensors_baseline_count(const sensors_baseline *b);

/*
 * Casts rays first .. first + n - 1 (in the order appended), one
 * rtcIntersect1() each, into the scene as last committed
 * (sensors_scene_commit()). Returns the sum of the distances to their hits,
 * m, so that the work cannot be optimised away; 0 for an empty or bad range.
 */
double sensors_baseline_cast(const sensors_baseline *b, long first, long n);

#endif
