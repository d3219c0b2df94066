/*
 * sim.h - scenarios and the simulation instance: one world, the plant of
 * every robot, one PMC board and one virtual cart per robot, and every
 * sensor, all on one deterministic clock; `marie run` writes what it saw.
 *
 * Scenario files are YAML; paths in them are resolved from the file's
 * directory; angles are degrees in the file, radians here.
 */
#ifndef MARIE_SIM_H
#define MARIE_SIM_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "plant.h"
#include "pmc_sim.h"
#include "vcart.h"
#include "world.h"

/* --- robot-type adapters: a robot type and a plant wired to a simulated
       board and a virtual cart ------------------------------------------- */

/* The encoder history the glue keeps for one axis (start zeroed). */
typedef struct sim_encoder_track {
    int steps;          /* physics steps seen, up to 2 */
    double time[2];     /* s, plant time of the last two steps seen, newest first */
    int32_t count[2];   /* ticks at those steps */
} sim_encoder_track;

/* One robot of a plant as seen by a board: axis i is the plant's axis i. */
typedef struct sim_pmc_link {
    plant_world *plant;
    int robot;          /* index of the robot in the plant */
    double time;        /* s, instant of the servo sample being taken, set by
                           the scheduler before pmc_sim_sample(); 0 (default)
                           reads the encoders as of the last physics step */
    sim_encoder_track track[PMC_AXES]; /* kept by the glue */
} sim_pmc_link;

/*
 * The io of a board wired to one robot: read_encoder is plant_encoder()
 * and write_output plant_set_output(); a board axis the plant lacks
 * reads 0 and drives nothing. The link must outlive the board.
 * A real shaft keeps turning between the plant's physics steps: when
 * link->time is later than the plant's time, each count is carried on at the
 * speed of the last step (counts between the last two steps over their
 * interval), rounded to a whole tick, so the chip's encoder moves every
 * sample instead of once per physics step.
 */
pmc_sim_io sim_pmc_plant_io(sim_pmc_link *link);

/* The board of a robot type: its clock and DAC, three axes. */
pmc_sim_def sim_pmc_def_from_robot(const world_pmc_def *d);

/* The same, with each axis's index pulse once per motor turn (the motor's
   encoder_ticks). */
pmc_sim_def sim_pmc_def_from_type(const world_robot_type *t);

/*
 * What the driver's initialisation does with a robot type: loads each of the
 * three axes' PID filter and the excessive position error limit (stop sets
 * LPES instead of LPEI). Stops at the first refused command and returns its
 * code; the commands before it stay done.
 */
int sim_pmc_configure(pmc_board *b, const world_pmc_def *d, bool stop_on_error);

/*
 * Fills *d from a robot type's control model, PMC filters and steering stop:
 * the virtual cart's definition as the cart's own software would hold it.
 */
void sim_vcart_def_from_type(vcart_def *d, const world_robot_type *t);

/* What a script step commands. */
typedef enum sim_cmd_kind {
    SIM_CMD_NONE = 0,   /* only a reset */
    SIM_CMD_BICYCLE,    /* speed and curvature */
    SIM_CMD_WHEELCHAIR, /* speed and turn rate */
    SIM_CMD_STOP,       /* smooth stop where the cart is */
} sim_cmd_kind;

/* Virtual-cart events a script step can react to (`on:`). */
typedef enum sim_trigger {
    SIM_ON_TIME = 0,         /* `at:` a time */
    SIM_ON_BUMPER,
    SIM_ON_FOLLOWING_ERROR,
    SIM_ON_SEGMENT_COMPLETE,
    SIM_ON_LIMIT,
    SIM_ON_INVALID,
    SIM_TRIGGERS
} sim_trigger;

/* One step of a robot's script. */
typedef struct sim_command {
    int line;              /* line in the scenario file */
    sim_trigger on;        /* what fires it */
    double at;             /* s, with SIM_ON_TIME */
    bool reset;            /* clear the virtual cart's exceptions first */
    sim_cmd_kind kind;
    double length;         /* m, path length (bicycle, wheelchair) */
    double angle;          /* rad, wheelchair turn at zero speed */
    double velocity;       /* m/s, signed */
    double acceleration;   /* m/s^2, > 0 */
    double curvature;      /* 1/m (bicycle) */
    double curvature_rate; /* 1/(m s) (bicycle), 0 = the cart's limit */
    double turn_rate;      /* rad/s (wheelchair) */
    double turn_accel;     /* rad/s^2 (wheelchair), 0 = the cart's limit */
} sim_command;

typedef struct sim_robot_script {
    char name[WORLD_NAME_MAX];
    int robot;                  /* index in the world */
    int line, col;              /* of its name in the scenario file */
    plant_override plant;   /* the plant's deliberate discrepancies */
    int ncommands;
    sim_command *commands;
} sim_robot_script;

typedef struct sim_scenario {
    char path[WORLD_PATH_MAX];
    char world[WORLD_PATH_MAX];   /* resolved path of the world file */
    double duration;            /* s, > 0 */
    uint64_t seed;              /* noise streams (default 1) */
    double physics_rate;        /* Hz (default 1000) */
    double log_rate;            /* Hz (default 50) */
    bool sensors_log;           /* write sensors.jsonl (default true) */
    bool sensors_echoes;        /* include sonar echo trains (default false) */
    int nsensor_filter;         /* 0 = every sensor, else only those named */
    char (*sensor_filter)[2 * WORLD_NAME_MAX]; /* "robot/sensor" */
    int (*sensor_filter_at)[2]; /* line and column of each, for messages */
    struct {
        bool enabled;
        double rate;            /* Hz (default 10) */
        int width, height;      /* px (default 640 x 480) */
        char view[16];          /* top | chase | fixed | sensors (default top) */
        char robot[WORLD_NAME_MAX]; /* followed robot (default the first) */
        int robot_at[2];        /* line and column of `robot`, for messages */
        char gl[16];            /* osmesa | egl (default osmesa) */
        double eye[3], target[3]; /* m, camera of the fixed view */
        bool video;             /* also encode video.mp4 with ffmpeg */
    } frames;
    int nrobots;
    sim_robot_script *robots;
} sim_scenario;

/* Loads a scenario. On error: -1 and "FILE:LINE:COL: message" in err. */
int sim_scenario_load(const char *path, sim_scenario *out, char *err, size_t errlen);

/* Checks a loaded scenario against its world (robot names, followed robot). */
int sim_scenario_bind(sim_scenario *sc, const world_db *w, char *err, size_t errlen);

void sim_scenario_free(sim_scenario *sc);

/* How a run is carried out. */
typedef struct sim_run_def {
    const char *out_dir;    /* where outputs go (required) */
    bool force;             /* allow a non-empty out_dir (files are replaced) */
    bool progress;          /* progress bar on stderr */
    bool no_frames;         /* skip frames whatever the scenario says */
    const volatile sig_atomic_t *stop; /* set non-zero to stop (SIGINT) */
} sim_run_def;

sim_run_def sim_run_default_def(void);

/* What a run measured. */
typedef struct sim_run_result {
    double sim_time;        /* s simulated */
    double wall_time;       /* s of wall clock */
    double real_time_factor;
    long frames;            /* frames written */
    long events;            /* events logged */
    bool interrupted;
} sim_run_result;

/*
 * Runs a bound scenario over its world and writes log.csv, events.csv,
 * sensors.jsonl, frames/, path.png and summary.json into def->out_dir.
 * Returns 0; 2 for bad input found before anything ran; 3 for a runtime
 * failure (written into summary.json as well); 4 when stopped by def->stop.
 */
int sim_run(const sim_scenario *sc, const world_db *w, const sim_run_def *def,
            sim_run_result *res, char *err, size_t errlen);

/*
 * Writes v as printf's "%.*f" does with 0..6 decimals, into buf (32 bytes or
 * more): the same characters, several times faster for |v| < 2^31 (the rest
 * goes to snprintf). Returns the length written. The numbers of log.csv and
 * sensors.jsonl are written with it, so that a writer of the same columns
 * gives the same bytes.
 */
int sim_format_fixed(char *buf, size_t len, double v, int decimals);

#endif
