/*
 * sensors_priv.h - the state of the sensors of a simulation, shared by the
 * sensor models of this folder (one file per family of sensors).
 */
#ifndef MARIE_SENSORS_PRIV_H
#define MARIE_SENSORS_PRIV_H

#include <stdint.h>

#include "scene_priv.h"
#include "sensors.h"

#define SENSORS_SONAR_MAX_ECHOES 32 /* echoes kept per sonar reading */
#define SENSORS_CONTACT_TOL 1e-6    /* m: a bumper closes at this distance */
#define SENSORS_TIME_TOL 1e-9       /* s: a sensor due this close to now samples now */

/* One sensor of one robot. */
typedef struct sensors_state {
    const world_sensor_def *def;
    const world_robot_type *type;
    int robot, sensor;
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
} sensors_state;

struct sensors_sim {
    const world_db *w;
    sensors_scene *scene;
    int n;                  /* sensors in all */
    sensors_state *st;      /* robot-major, in the order of each type's sensors */
    int *first;             /* per robot: index of its first sensor in st */
    bool (*plant_contact)[WORLD_ZONES]; /* per robot: bumpers the plant reports */
    int sonar_groups;       /* firing groups: 1 + the highest group number */
    /* The earliest st[].next, kept up to date whenever a schedule moves: the
       clock asks for it at every instant, far more often than sensors sample. */
    double next_time;

    /* scratch, sized for the largest laser and the sonar count */
    int max_beams;          /* beams of the largest laser */
    double (*dirs)[3];      /* unit beam directions of one scan, world */
    sensors_hit *hits;      /* what each beam met ... */
    bool *found;            /* ... if it met anything */
    int *members;           /* indices into st of the sonars firing together */
    sensors_sonar_tx *tx;   /* the sonars of one firing, with ... */
    uint64_t **sonar_rng;   /* ... their noise streams ... */
    sensors_reading **sonar_out; /* ... and their readings */
    world_vec2 *poly;         /* room for the largest obstacle or robot outline */
    double (*obstacle_box)[4]; /* per obstacle: xmin, ymin, xmax, ymax of its outline (m) */
};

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

/* Fires the sonars members[0..n) together at the current poses (sim.c). */
void sensors_fire_sonars(sensors_sim *ss, const int *members, int n);

#endif
