/*
 * sim_priv.h - inside the simulation instance, private to sim/: the state
 * behind sim.h's instance, its controllers and writers, shared by the clock
 * (sim.c), the controllers (control.c), the scenario script (script.c), the
 * controller plugins (plugin.c), the writers (writer.c, writers.c) and
 * snapshots (snapshot.c).
 */
#ifndef MARIE_SIM_PRIV_H
#define MARIE_SIM_PRIV_H

#include <stdbool.h>
#include <stdint.h>

#include "run_priv.h"
#include "sim.h"

#define SIM_NS 1000000000LL

/* Events counted in summary.json, by name. */
#define SIM_EVENT_NAMES 6
extern const char *const sim_event_names[SIM_EVENT_NAMES];
/* Other kinds of event counted by name; beyond these, only in the total. */
#define SIM_OTHER_KINDS 32

/* Seconds to the clock's nanoseconds, rounded to nearest. */
int64_t sim_ns(double seconds);

typedef struct sim_robot_rt {
    int index;                      /* robot in the world */
    const sim_robot_script *script; /* NULL when the scenario leaves it idle */
    sim_pmc_link link;              /* the board's wires onto the plant */
    pmc_board *pmc;
    vcart *vc;
    bool detached;                  /* the cart is no longer cycled */
    int64_t pmc_period, next_pmc;   /* ns */
    int64_t vc_period, next_vc;     /* ns */
    int next_timed;                 /* next script step to check for `at` */
    int awaited;                    /* 1 + the step `after: previous` that runs when the
                                       segment given at awaited_since ends; 0: none */
    int64_t awaited_since;          /* ns */
    bool *cond_met;                 /* per script step: its sensor condition held at the
                                       last reading (NULL without conditions) */
} sim_robot_rt;

/* Inputs read at a tick, held until the controller runs (tick + latency). */
typedef struct sim_ctl_run {
    int64_t at;                     /* ns, when it runs */
    sim_controller_input in;        /* pointers into the arrays below */
    vcart_event events[SIM_CONTROLLER_EVENTS];
    int nslots;                     /* room in copies and readings */
    sensors_reading *copies;        /* owned deep copies of the readings */
    const sensors_reading **readings;
} sim_ctl_run;

typedef struct sim_ctl {
    int id;                         /* index in the instance's list */
    bool live;                      /* not removed */
    bool removing;                  /* removed from inside its own step */
    char name[64];
    sim_controller_def def;
    int64_t period, next_tick, latency; /* ns */
    /* The robot's events since the previous tick. */
    vcart_event events[SIM_CONTROLLER_EVENTS];
    int nevents;
    long events_lost;
    /* Pending runs, a ring in order of their times (ticks come in order and
       the latency is fixed). */
    sim_ctl_run *ring;
    int cap, head, count;
} sim_ctl;

typedef struct sim_callback {
    sim_sensor_callback fn;
    void *ctx;
    bool live;
} sim_callback;

struct sim_writer {
    sim_writer_def def;
    char name[64];
    sim_instance *owner;            /* NULL while not attached */
    int64_t period, next;           /* ns; INT64_MAX without samples */
};

struct sim_instance {
    const sim_scenario *sc;         /* NULL without a scenario */
    const world_db *w;
    sim_def def;
    uint64_t seed;
    plant_world *plant;
    sensors_scene *scene;
    sensors_sim *sensors;
    int nrobots;
    sim_robot_rt *robots;
    int64_t t, end, dt, physics_t;  /* ns; end INT64_MAX without a scenario */
    bool started;
    bool script;                    /* the scenario's script runs */
    int nctl, capctl;
    sim_ctl *ctl;
    int running_ctl;                /* controller whose step runs now, or -1 */
    int ncb, capcb;
    sim_callback *cb;
    int nwriters, capwriters;
    sim_writer **writers;           /* attached, in order */
    int nplugins;                   /* controller plugins loaded (plugin.c) */
    void **plugins;                 /* their dlopen handles, closed by sim_destroy */
    struct sim_faults *faults;      /* faults on purpose (fault.c) */
    long events_total;
    long event_kind_count[SIM_EVENT_NAMES];
    int nother;                     /* other kinds of event seen, counted by name */
    struct {
        char kind[32];
        long count;
    } other[SIM_OTHER_KINDS];
    sim_status status;
    char error[2048];
};

/* --- control.c ---------------------------------------------------------------- */

/* Deep copy of a held run's inputs into dst (zeroed, or a run whose copies
   it reuses); -1 when out of memory. Frees what a run owns. */
int sim_ctl_run_copy(sim_ctl_run *dst, const sim_ctl_run *src);
void sim_ctl_run_free(sim_ctl_run *run);

/* The earliest instant a controller ticks or runs (INT64_MAX if none). */
int64_t sim_controllers_due(const sim_instance *s);
/* Ticks and runs every controller due at s->t. */
void sim_controllers_run(sim_instance *s);
/* Hands one of a robot's virtual-cart events to its controllers. */
void sim_controllers_event(sim_instance *s, int robot, const vcart_event *ev);
/* Calls every fini and frees the controllers. */
void sim_controllers_free(sim_instance *s);

/* --- script.c ----------------------------------------------------------------- */

/* Gives the script steps due at s->t to the virtual carts. */
void sim_script_timed(sim_instance *s);
/* The script's reactions to one of a robot's events. */
void sim_script_event(sim_instance *s, sim_robot_rt *r, const vcart_event *ev);
/* Gives the steps whose sensor condition the readings of s->t met (after the
   sensor phase). */
void sim_script_sensors(sim_instance *s);
/* The script's own state, once the robots and sensors exist; freed by
   sim_script_free(). */
sim_status sim_script_init(sim_instance *s, char *err, size_t errlen);
void sim_script_free(sim_instance *s);

/* --- plugin.c ----------------------------------------------------------------- */

/*
 * Loads the controller plugins of the scenario's robots (when its scripts
 * run) and adds them as controllers; SIM_E_PLUGIN with "FILE:LINE:COL:
 * message" naming the entry. Called once the instance is built.
 */
sim_status sim_plugins_load(sim_instance *s, char *err, size_t errlen);
/* Closes the plugins' shared objects: after every controller's fini. */
void sim_plugins_unload(sim_instance *s);

/* --- sim.c -------------------------------------------------------------------- */

/* Writes a message into the caller's buffer, if it gave one. */
void sim_say(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Logs the cart's queued events and passes them on (script, controllers). */
void sim_drain_events(sim_instance *s, sim_robot_rt *r);

/* --- writer.c ----------------------------------------------------------------- */

/* The earliest sample any attached writer is due (INT64_MAX if none). */
int64_t sim_writers_due(const sim_instance *s);
/* Samples every writer due at s->t, in the order they were attached. */
void sim_writers_sample(sim_instance *s);
/* Hands a reading or an event to every attached writer. */
void sim_writers_sensor(sim_instance *s, const sensors_reading *r);
void sim_writers_event(sim_instance *s, const sim_event *ev);
/* Detaches every writer (they stay the caller's). */
void sim_writers_detach_all(sim_instance *s);

#endif
