/*
 * sim_priv.h - the simulation instance, private to sim/: what `marie
 * run` and `marie bench` step, and what the output writers read.
 */
#ifndef MARIE_SIM_PRIV_H
#define MARIE_SIM_PRIV_H

#include <stdbool.h>
#include <stdint.h>

#include "pmc.h"
#include "sensors.h"
#include "plant.h"
#include "run_priv.h"
#include "sim.h"
#include "vcart.h"

/* Events counted in summary.json, by name. */
#define SIM_EVENT_NAMES 6
extern const char *const sim_event_names[SIM_EVENT_NAMES];

typedef struct sim_robot_rt {
    int index;                      /* robot in the world */
    const sim_robot_script *script; /* NULL when the scenario leaves it idle */
    sim_pmc_link link;            /* the board's wires onto the plant */
    pmc_board *pmc;
    vcart *vc;
    int64_t pmc_period, next_pmc;   /* ns */
    int64_t vc_period, next_vc;     /* ns */
    int next_timed;                 /* next script step to check for `at` */
    char exception[32];             /* active exception, for frames */
    sim_path_series truth, est, cmd;
} sim_robot_rt;

typedef struct sim_instance sim_instance;

/* What the run attaches to the clock. */
typedef struct sim_hooks {
    void *ctx;
    int64_t log_period, next_log;     /* ns; INT64_MAX when off */
    int64_t frame_period, next_frame; /* ns; INT64_MAX when off */
    void (*on_log)(sim_instance *s, void *ctx);
    void (*on_frame)(sim_instance *s, void *ctx);
    void (*on_sensors)(sim_instance *s, void *ctx);
} sim_hooks;

struct sim_instance {
    const sim_scenario *sc;
    const world_db *w;
    plant_world *plant;
    sensors_scene *scene;           /* NULL without sensors */
    sensors_sim *sensors;
    int nrobots;
    sim_robot_rt *robots;
    int64_t t, end, dt, physics_t;  /* ns */
    bool started;
    sim_hooks hooks;
    FILE *events;                   /* events.csv, or NULL */
    long events_total;
    long event_kind_count[SIM_EVENT_NAMES];
    const volatile sig_atomic_t *stop;
    int status;                     /* 0 running fine, 3 failed, 4 stopped */
    char error[2048];
};

/* Builds the plant, every robot's board and cart, and every sensor. */
int sim_instance_create(sim_instance *s, const sim_scenario *sc, const world_db *w,
                        char *err, size_t errlen);
void sim_instance_destroy(sim_instance *s);

/* Writes one row of events.csv (robot -1: the run itself) and counts it. */
void sim_log_event(sim_instance *s, int robot, const char *event, const char *detail);

/* Runs every instant up to and including `until` (ns). Returns s->status. */
int sim_instance_advance(sim_instance *s, int64_t until);

#endif
