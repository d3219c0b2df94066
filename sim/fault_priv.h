/*
 * fault_priv.h - faults on purpose, inside sim/: the checks a fault passes
 * (shared by the scenario's `faults:` and sim_add_fault()), the faults of an
 * instance and the seams where they act: the board's io (encoders,
 * amplifiers), the plant's brakes, the readings after each sample, the
 * bumper inputs and the virtual cart's control cycle.
 */
#ifndef MARIE_FAULT_PRIV_H
#define MARIE_FAULT_PRIV_H

#include <stdbool.h>
#include <stdint.h>

#include "sim.h"
#include "yaml_doc.h"

/* The friction torque, N m, of a steering stuck: beyond any the motor or the
   tyres can give, so that the knuckle stays where it is. */
#define SIM_FAULT_JAM_TORQUE 1e6

/* The target a fault resolves to: a sensor slot, an axis, a zone, or -1 (pmc, vcart). */
typedef struct sim_fault_sensors {
    int n;                                                  /* sensor slots of the robot */
    const world_sensor_def *(*get)(const void *ctx, int k); /* NULL for an empty slot */
    const void *ctx;
} sim_fault_sensors;

/*
 * Checks a fault's kind, target and parameters against the robot's sensors
 * and its control cycle (period, s) and resolves its target; 0, or -1 with
 * the reason (without a location) in why.
 */
int sim_fault_check(const sim_fault_def *d, const sim_fault_sensors *sl, double cycle_period,
                    int *target, char *why, size_t len);

/* True when a and b (of one robot) act on one target at overlapping times in
   ways that contradict each other (docs/faults.md). */
bool sim_fault_conflict(const sim_fault_def *a, const sim_fault_def *b);

/* The default name of a fault: TARGET.KIND. */
void sim_fault_default_name(const sim_fault_def *d, char *out, size_t len);

/* --- scenario_faults.c ---------------------------------------------------------- */

/* Reads `faults:` into sc (docs/faults.md); -1 with a located message. */
int sim_scenario_parse_faults(yaml_doc *c, const yaml_node *n, sim_scenario *sc);
/* Checks the faults of a scenario against its world: robots, targets,
   parameters, conflicts. -1 with "FILE:LINE:COL: message". */
int sim_scenario_bind_faults(sim_scenario *sc, const world_db *w, char *err, size_t errlen);

/* --- fault.c: an instance's faults ------------------------------------------------ */

enum { SIM_FAULT_PENDING, SIM_FAULT_ACTIVE, SIM_FAULT_OVER };

/* One fault of an instance and what it keeps. */
typedef struct sim_fault_rt {
    sim_fault_def def;
    int target;           /* sensor slot, axis, zone, or -1 */
    int64_t at, until;    /* ns; until INT64_MAX for ever */
    int phase;            /* SIM_FAULT_PENDING, _ACTIVE, _OVER */
    uint64_t rng;         /* its own stream */
    sensors_reading held; /* stuck: the reading repeated (an owned copy) */
    bool has_held;
    double last_t; /* phantom: s of the last reading it saw, < 0 before */
} sim_fault_rt;

/* A robot's board io through its faults. */
typedef struct sim_fault_wire {
    struct sim_faults *owner;
    pmc_sim_io inner; /* the plant's */
    bool seen[WORLD_AXES];
    uint32_t raw[WORLD_AXES];             /* ticks, the encoder's last count */
    uint32_t reported[WORLD_AXES];        /* ticks, what the chip was given */
    int enc[WORLD_AXES], amp[WORLD_AXES]; /* the active encoder / amplifier fault, or -1 */
    const sensors_sim *sensors;           /* for the checks of sim_add_fault() */
    int robot;
} sim_fault_wire;

typedef struct sim_faults {
    int n, cap;
    sim_fault_rt *f;
    sim_fault_wire *wire; /* per robot */
    int64_t *nominal;     /* per robot: the own time of its next control cycle, ns */
} sim_faults;

/* The faults' state, before the robots are built (sim_create). */
sim_status sim_faults_create(sim_instance *s, char *err, size_t errlen);
/* Adds the scenario's faults, once the instance is built. */
sim_status sim_faults_add_scenario(sim_instance *s, char *err, size_t errlen);
void sim_faults_destroy(sim_instance *s);

/* The board's io of robot i through its encoder and amplifier faults. */
pmc_sim_io sim_faults_wire(sim_instance *s, int robot, pmc_sim_io inner);

/* The earliest start or end of a fault after s->t (INT64_MAX if none). */
int64_t sim_faults_due(const sim_instance *s);
/* Starts and ends the faults due at s->t, logging their events. */
void sim_faults_run(sim_instance *s);
/* Falsifies the readings sampled at s->t, after the sensor phase's samples. */
void sim_faults_sensors(sim_instance *s);
/* The bumpers of robot i as its inputs see them. */
void sim_faults_bumpers(const sim_instance *s, int robot, bool bumper[WORLD_ZONES]);
/*
 * Robot i's control cycle is due now: schedules the next one (late, jittered)
 * and returns whether this one runs (false: skipped), with its own time in
 * *own (ns: the time the cart's software believes it runs at).
 */
bool sim_faults_cycle(sim_instance *s, int robot, int64_t *own);

/* A fault's random stream: splitmix64 of its own state. */
uint64_t sim_fault_next(uint64_t *state);
/* Uniform in [0, 1). */
double sim_fault_uniform(uint64_t *state);
/* A standard normal deviate (Box-Muller, one per call). */
double sim_fault_normal(uint64_t *state);

#endif
