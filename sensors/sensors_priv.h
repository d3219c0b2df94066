/*
 * sensors_priv.h - the state of the sensors of a simulation, shared by the
 * sensor models of this folder (one file per family of sensors).
 */
#ifndef MARIE_SENSORS_PRIV_H
#define MARIE_SENSORS_PRIV_H

#include <stdint.h>

#include "scene_priv.h"
#include "sensors.h"

#define SENSORS_SONAR_MAX_ECHOES SENSORS_ECHO_ROOM /* echoes kept per sonar reading */
#define SENSORS_CONTACT_TOL 1e-6    /* m: a bumper closes at this distance */
#define SENSORS_TIME_TOL 1e-9       /* s: a sensor due this close to now samples now */

/* One sensor of one robot: one slot of the robot's list, kept (def and
   name) after the sensor is unmounted, so that indices never shift. */
typedef struct sensors_state {
    const world_sensor_def *def; /* the robot type's, or own_def for one mounted at run time */
    const world_robot_type *type;
    int robot, sensor;
    bool mounted;          /* false once unmounted: no arrays, never samples */
    bool enabled;          /* an off sensor does not sample (sensors_enable) */
    uint64_t rng;          /* its own noise stream */
    double slot;           /* fraction of the period its samples are offset by */
    int64_t k;             /* index of the next sample */
    double next;           /* s, time of the next sample: (k + slot) / rate */
    sensors_reading r;     /* the latest reading */

    /* laser: cosine and sine of each beam angle relative to the mount */
    double *beam_cos, *beam_sin;
    /* laser: the "angles" member of its JSON lines, the same in every scan */
    char *angles_json;
    size_t angles_json_len;

    /* collision: the zone's part of the outline, robot frame (ax, ay, bx, by) */
    int nseg;
    double (*seg)[4];

    /* grid line: where the detector was at the previous sample */
    bool has_prev;
    double prev[2];

    world_sensor_def own_def; /* the copy a run-time mount keeps */
} sensors_state;

/* The sensor slots of one robot: its type's sensors, then those mounted. */
typedef struct sensors_robot {
    int n, cap;            /* slots in use, room */
    int base;              /* the first `base` are the robot type's sensors */
    sensors_state **st;    /* n states, each allocated alone: a reading's
                              address does not move when the list grows */
} sensors_robot;

struct sensors_sim {
    const world_db *w;
    sensors_scene *scene;
    uint64_t seed;          /* of the noise streams, also of sensors mounted later */
    double now;             /* s, the present: the latest t given to sensors_step,
                               sensors_sample_all or sensors_set_time; -INFINITY before */
    sensors_robot *robots;  /* per robot */
    int nslots;             /* slots of all robots */
    /* What samples, robot-major and in slot order (mounted and enabled only),
       rebuilt whenever the set changes: sensors but the sonars, and the sonars. */
    int nsample, nsonar;
    sensors_state **sample, **sonar;
    int list_cap;           /* room in sample, sonar, members, tx, sonar_rng, sonar_out */
    bool (*plant_contact)[WORLD_ZONES]; /* per robot: bumpers the plant reports */
    int sonar_groups;       /* firing groups: 1 + the highest group number (never shrinks) */
    /* The earliest next of what samples, kept up to date whenever a schedule
       moves: the clock asks for it at every instant, far more often than
       sensors sample. */
    double next_time;

    /* scratch, sized for the largest laser and the sonar count */
    int max_beams;          /* beams of the largest laser */
    int scratch_beams;      /* room in dirs, hits and found */
    double (*dirs)[3];      /* unit beam directions of one scan, world */
    sensors_hit *hits;      /* what each beam met ... */
    bool *found;            /* ... if it met anything */
    sensors_state **members; /* the sonars firing together */
    sensors_sonar_tx *tx;   /* the sonars of one firing, with ... */
    uint64_t **sonar_rng;   /* ... their noise streams ... */
    sensors_reading **sonar_out; /* ... and their readings */
    world_vec2 *poly;         /* room for the largest obstacle or robot outline */
    double (*obstacle_box)[4]; /* per obstacle: xmin, ymin, xmax, ymax of its outline (m) */
};

/* The state of sensor slot `sensor` of robot `robot`, or NULL if there is none. */
static inline sensors_state *sensors_slot(const sensors_sim *ss, int robot, int sensor)
{
    if (robot < 0 || robot >= ss->w->nrobots || sensor < 0 || sensor >= ss->robots[robot].n)
        return NULL;
    return ss->robots[robot].st[sensor];
}

/*
 * Checks a sensor def for robot `robot` as the world loader checks one
 * (every field finite and within the loader's range; a collision zone
 * needs the robot type's shape): 0, or -1 with the field and its range in err.
 */
int sensors_check_def(const world_db *w, int robot, const world_sensor_def *d, char *err,
                      size_t errlen);

/* True if two defs describe the same sensor (name and every field of its kind). */
bool sensors_def_equal(const world_sensor_def *a, const world_sensor_def *b);

/*
 * A new state for slot `sensor` of robot `robot` (noise stream seeded from
 * the sim's seed, the robot and the slot; schedule k = 0 at slot 0: the
 * caller places it). def is used as it is, or copied when own. An unmounted
 * slot (mounted false) keeps only its def. NULL + err on failure.
 */
sensors_state *sensors_state_new(sensors_sim *ss, int robot, int sensor,
                                 const world_sensor_def *def, bool own, bool mounted,
                                 char *err, size_t errlen);

/* Frees what a state owns and marks it unmounted (the def stays). */
void sensors_state_clean(sensors_state *st);

/* Cleans and frees a state; safe on NULL. */
void sensors_state_free(sensors_state *st);

/* Room for scans of n beams, for n sensors in the sampling lists, for n
   slots on one robot: 0, or -1 out of memory (what is there stays usable). */
int sensors_grow_beams(sensors_sim *ss, int n);
int sensors_grow_lists(sensors_sim *ss, int n);
int sensors_grow_robot(sensors_robot *rb, int n);

/* Rebuilds the sampling lists (and the next due time) from the slots. */
void sensors_rebuild_lists(sensors_sim *ss);

/* World pose of a sensor's mount now: x, y, z (m), yaw (rad, in -pi..pi]. */
void sensors_mount_pose(const sensors_sim *ss, const sensors_state *st, double m[4]);

/* ,"key":[v0,v1,...] as sensors_reading_json() writes an array, in a new
   string of *len bytes (json.c); NULL when out of memory. */
char *sensors_json_array_text(const char *key, const double *v, int n, size_t *len);

/* Range sensors (range.c): the ideal ray and the laser fan. */
int sensors_range_init(sensors_sim *ss, sensors_state *st, char *err, size_t errlen);
void sensors_range_sample(sensors_sim *ss, sensors_state *st);

/* Collision zones (contact.c). */
int sensors_contact_init(sensors_sim *ss, sensors_state *st, char *err, size_t errlen);
void sensors_contact_sample(sensors_sim *ss, sensors_state *st);

/* Floor detectors (floor.c): grid lines and transponders. */
void sensors_gridline_sample(sensors_sim *ss, sensors_state *st);
void sensors_transponder_sample(sensors_sim *ss, sensors_state *st);

/* Fires the sonars members[0..n) together at the current poses (schedule.c). */
void sensors_fire_sonars(sensors_sim *ss, sensors_state *const *members, int n);

#endif
