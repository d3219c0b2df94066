/*
 * sim.h - the composition layer: the robot-type adapters that wire a
 * world's robot to its plant, board and virtual cart; scenarios; the
 * simulation instance (one world, the plant of every robot, one PMC board
 * and one virtual cart per robot, every sensor, the controllers, all on one
 * deterministic clock) and the writers of what it does; `marie run`.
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
#include "sensors.h"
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

/*
 * The MARIE cart's virtual-cart definition: sim_vcart_def_from_type() of
 * world_robot_type_default(), where its numbers are kept (docs/vcart.md).
 */
vcart_def sim_vcart_default_def(void);

/* What a script step commands. */
typedef enum sim_cmd_kind {
    SIM_CMD_NONE = 0,   /* only a reset */
    SIM_CMD_BICYCLE,    /* speed and curvature */
    SIM_CMD_WHEELCHAIR, /* speed and turn rate */
    SIM_CMD_STOP,       /* smooth stop where the cart is */
} sim_cmd_kind;

/* What fires a script step: a time, a virtual-cart event (`on:`), the end
   of the step before it, or a sensor condition. */
typedef enum sim_trigger {
    SIM_ON_TIME = 0,         /* `at:` a time */
    SIM_ON_BUMPER,
    SIM_ON_FOLLOWING_ERROR,
    SIM_ON_SEGMENT_COMPLETE,
    SIM_ON_LIMIT,
    SIM_ON_INVALID,
    SIM_ON_AFTER,            /* `after: previous`: the step before it has completed */
    SIM_ON_SENSOR,           /* `on: {sensor: NAME, below|above: M}` */
    SIM_TRIGGERS
} sim_trigger;

/* One step of a robot's script. */
typedef struct sim_command {
    int line;              /* line in the scenario file */
    int col;               /* column of the step in the scenario file */
    sim_trigger on;        /* what fires it */
    double at;             /* s, with SIM_ON_TIME */
    /* With SIM_ON_SENSOR: the robot's sensor, and the threshold whose
       crossing fires the step (edge-triggered, docs/scenario.md). */
    char sensor[WORLD_NAME_MAX];
    int sensor_index;      /* its slot on the robot, set by sim_scenario_bind() */
    int sensor_at[2];      /* line and column of the name, for messages */
    bool above;            /* fires on rising above threshold; false: on falling below */
    double threshold;      /* m: a range, or a laser's shortest beam */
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

/* A value of a controller plugin's `args`, as parsed from the scenario: a
   tree that lives as long as the scenario (sim_scenario_free() frees it). */
typedef enum sim_arg_kind {
    SIM_ARG_NULL = 0,
    SIM_ARG_BOOL,
    SIM_ARG_NUMBER,   /* finite; angles as written (degrees in files) */
    SIM_ARG_STRING,
    SIM_ARG_LIST,
    SIM_ARG_MAP,
} sim_arg_kind;

/* One node of an `args` tree. */
typedef struct sim_arg {
    sim_arg_kind kind;
    const char *key;          /* within a map: the key, else NULL */
    bool boolean;
    double number;
    const char *string;       /* also the text of a number or boolean */
    int n;                    /* list items or map entries */
    const struct sim_arg *items;
    int line, col;            /* where it is in the scenario file */
} sim_arg;

/* The entry of a map called key, or NULL (also for a non-map). */
const sim_arg *sim_arg_get(const sim_arg *map, const char *key);

/*
 * A number of a map, or fallback when absent; -1 (with err naming the key and
 * line) when present but not a number or outside lo..hi.
 */
int sim_arg_number(const sim_arg *map, const char *key, double fallback, double lo,
                   double hi, double *out, char *err, size_t errlen);

/*
 * Every key of map (a map of an `args` tree; anything else has none) must be
 * one of keys (NULL-terminated): a misspelt argument is an error rather than
 * a default silently used. 0, or -1 with "args: unknown key 'K'WHAT (line L,
 * column C); expected one of: ..." in err (what may be NULL or "").
 */
int sim_arg_check_keys(const sim_arg *map, const char *const *keys, const char *what, char *err,
                       size_t errlen);

/* A controller plugin a scenario names for a robot (`controllers:`). */
typedef struct sim_plugin_entry {
    char path[WORLD_PATH_MAX]; /* the shared object, resolved from the scenario file's folder */
    double rate;               /* Hz (default 10) */
    double latency;            /* s (default 0) */
    double phase;              /* s, first tick (default 0) */
    bool truth;                /* also read the ground truth (default false) */
    sim_arg args;              /* `args`: a map (SIM_ARG_MAP; no entries when absent) */
    int line, col;             /* of the entry in the scenario file */
} sim_plugin_entry;

/* What a scenario says about one robot (`robots.NAME`). */
typedef struct sim_robot_script {
    char name[WORLD_NAME_MAX];
    int robot;                  /* index in the world */
    int line, col;              /* of its name in the scenario file */
    plant_override plant;   /* the plant's deliberate discrepancies */
    double pmc_clock_scale;     /* `plant: {pmc_clock_scale}`: the board's crystal runs at
                                   this times the type's clock, which the software
                                   believes, 0.9..1.1 (0 or NAN: 1) */
    int plant_at[2];            /* line and column of `plant:`, 0 0 if absent */
    int ncommands;
    sim_command *commands;      /* `script:`, in the file's order */
    int nplugins;
    sim_plugin_entry *plugins;  /* `controllers:`, in the file's order */
} sim_robot_script;

/* A module the scenario names (`modules:`): a process of its own that
   drives a robot over the module protocol (docs/protocol.md). */
typedef struct sim_module_entry {
    char name[WORLD_NAME_MAX];
    int argc;                  /* words of `command`; 0: started by hand and waited for */
    char **argv;               /* NULL-terminated; a first word starting with ./ or ../
                                  resolved from the scenario file's folder */
    char robot[WORLD_NAME_MAX];/* "" when the world's only robot is meant */
    int robot_index;           /* set by sim_scenario_bind() */
    double rate;               /* Hz (default 10) */
    double latency;            /* s, 0..10 (default 0) */
    double phase;              /* s (default 0) */
    double timeout;            /* s of wall clock a tick waits for its reply (default 10) */
    bool on_fault_continue;    /* `on_fault: continue`; false: `end` (default) */
    int line, col;             /* of the entry in the scenario file */
} sim_module_entry;

/* What a fault does (docs/faults.md has each kind, its target and parameters). */
typedef enum sim_fault_kind {
    /* a sensor of the robot */
    SIM_FAULT_DROPOUT = 0,   /* samples return nothing, each with `probability` */
    SIM_FAULT_STUCK,         /* the reading at the start, repeated */
    SIM_FAULT_BIAS,          /* ranges: r scale + offset */
    SIM_FAULT_NOISE,         /* ranges: + a normal deviate of `sigma` */
    SIM_FAULT_PHANTOM,       /* sonar: phantom returns at `rate` */
    SIM_FAULT_BLIND,         /* laser: beams within `from`..`to` return nothing */
    /* an encoder (axis drive_left, drive_right, steering) */
    SIM_FAULT_LOST_COUNTS,   /* each count lost with probability `rate` */
    SIM_FAULT_FROZEN,        /* the count at the start, held */
    SIM_FAULT_SIGN_FLIP,     /* counts from the start run backwards */
    /* a motor and its amplifier (an axis) */
    SIM_FAULT_STALL,         /* a jam of `torque` at the output */
    SIM_FAULT_SATURATION,    /* the amplifier's output within +-`u_max` */
    SIM_FAULT_DEAD,          /* the amplifier's output 0 */
    SIM_FAULT_STEERING_STUCK,/* the steering jammed where it stands */
    /* a bumper zone (front, rear, left, right) */
    SIM_FAULT_BUMPER_PRESSED,
    SIM_FAULT_BUMPER_RELEASED,
    /* the PMC board (target pmc, or an axis for refuse) */
    SIM_FAULT_RESET,         /* power-loss reset of every chip at `at` */
    SIM_FAULT_REFUSE,        /* host commands refused */
    /* the virtual cart's control cycle (target vcart) */
    SIM_FAULT_LATE,          /* each cycle runs `delay` late */
    SIM_FAULT_JITTER,        /* each cycle runs late by U(0, `jitter`) */
    SIM_FAULT_SKIP,          /* cycles skipped, each with `probability` */
    SIM_FAULT_KINDS
} sim_fault_kind;

/* A kind's word in files and events ("dropout", ...), NULL for none. */
const char *sim_fault_kind_name(sim_fault_kind k);

/*
 * One fault: on a robot's target, from `at` until `until` (INFINITY: for
 * ever), with the parameters its kind reads (the others are ignored). Its
 * random draws come from a stream of its own, seeded from the instance's
 * seed and its name: adding a fault changes no other stream.
 */
typedef struct sim_fault_def {
    char name[WORLD_NAME_MAX];  /* unique; "" in the API: TARGET.KIND */
    int robot;                  /* index in the world (set by sim_scenario_bind()) */
    char robot_name[WORLD_NAME_MAX];
    char target[WORLD_NAME_MAX];/* a sensor, an axis, a bumper zone, pmc, vcart */
    sim_fault_kind kind;
    double at;                  /* s, >= 0 */
    double until;               /* s, > at, or INFINITY */
    double probability;         /* dropout, skip: per sample or cycle, 0..1 (default 1) */
    double offset;              /* bias: m (default 0) */
    double scale;               /* bias: factor, > 0 (default 1) */
    double sigma;               /* noise: m, > 0 */
    double rate;                /* phantom: Hz, > 0; lost_counts: fraction 0..1 */
    double from, to;            /* blind: rad relative to the mount yaw, from < to */
    double torque;              /* stall: N m at the output, > 0 */
    double u_max;               /* saturation: 0..1 */
    double delay;               /* late: s, > 0, below the cycle period */
    double jitter;              /* jitter: s, > 0, below the cycle period */
    int line, col;              /* of the entry in the scenario file (0 0 in the API) */
} sim_fault_def;

/* A fault with every parameter at its default (kind dropout, at 0, for ever). */
sim_fault_def sim_fault_default_def(void);

/* Sensor name patterns a scenario's `frames.sensors` holds at most (the render
   layer's RENDER_SENSOR_PATTERNS). */
#define SIM_FRAMES_SENSOR_PATTERNS 16

/* A scenario as loaded from its file (docs/scenario.md has every field). */
typedef struct sim_scenario {
    char path[WORLD_PATH_MAX];
    char world[WORLD_PATH_MAX];   /* resolved path of the world file */
    int world_at[2];            /* line and column of `world:`, for messages */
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
        bool no_overlay;        /* `overlay: false`: no text overlay (default false) */
        char overlay_at[16];    /* its corner: top_left ("" too, the default), top_right,
                                   bottom_left, bottom_right */
        bool no_sensors;        /* `sensors: false`: draw no reading (default false) */
        int nsensor_patterns;   /* with sensors: only those whose names match (0: all) */
        char sensor_patterns[SIM_FRAMES_SENSOR_PATTERNS][WORLD_NAME_MAX];
        int sensor_patterns_at[SIM_FRAMES_SENSOR_PATTERNS][2]; /* line, column of each */
    } frames;
    int nrobots;
    sim_robot_script *robots;
    int nmodules;
    sim_module_entry *modules;  /* `modules:`, in the file's order (docs/protocol.md) */
    int nfaults;
    sim_fault_def *faults;      /* `faults:`, in the file's order (docs/faults.md) */
} sim_scenario;

/* Loads a scenario. On error: -1 and "FILE:LINE:COL: message" in err. */
int sim_scenario_load(const char *path, sim_scenario *out, char *err, size_t errlen);

/*
 * Loads a scenario with overrides (`marie run --set`): each of
 * overrides[0..n) is "PATH=VALUE", a dotted path of the scenario's fields
 * (`seed`, `robots.cart1.plant.wheelbase`, `robots.cart1.script.0.at`) and a
 * YAML value, set in the file's tree before it is read (mappings absent from
 * the file are created), so that every check of the file applies; a
 * message about what an override put there reads "--set PATH=VALUE:
 * message", and so does a robot that only an override names and the world
 * lacks. resolved (may be NULL) receives the scenario after its overrides
 * as JSON text (malloc'd; the caller frees it). On error: -1 and the
 * message in err.
 */
int sim_scenario_load_with(const char *path, const char *const *overrides, int n,
                           sim_scenario *out, char **resolved, char *err, size_t errlen);

/*
 * Loads the scenario's world (world_load()). A world file that cannot be
 * read is reported at the scenario's `world:` line; a message located in the
 * world or a robot type ends with "(world of the scenario at FILE:LINE:COL)".
 */
int sim_scenario_load_world(const sim_scenario *sc, world_db *w, char *err, size_t errlen);

/*
 * Checks every robot of w as the plant and its virtual cart will take it
 * without a scenario's overrides (plant_check_type(), vcart_check_def()):
 * what `marie check WORLD` adds to world_load(). -1 with
 * "TYPE_FILE:LINE:COL: message" (the type's chassis) in err.
 */
int sim_world_check(const world_db *w, char *err, size_t errlen);

/*
 * Checks a loaded scenario against its world: robot names, followed robot,
 * the sensors of the script's conditions (whose slots it fills in), each
 * robot's plant with its overrides as the plant will build it (the steering
 * linkage included), and every script command against the limits of the
 * robot's virtual cart (what vcart_bicycle() and vcart_wheelchair() would
 * refuse whatever the cart is doing). -1 with "FILE:LINE:COL: message".
 */
int sim_scenario_bind(sim_scenario *sc, const world_db *w, char *err, size_t errlen);

/*
 * Checks, without loading them, that every controller plugin the scenario
 * names is a readable regular file. 0, or -1 with "FILE:LINE:COL: message"
 * (the scenario file and the plugin's entry) in err.
 */
int sim_scenario_check_plugins(const sim_scenario *sc, char *err, size_t errlen);

/*
 * Resolves each module's robot (`modules:`) against w (the world's only robot when it
 * names none); sim_scenario_bind() calls it. -1 with "FILE:LINE:COL: message".
 */
int sim_scenario_bind_modules(sim_scenario *sc, const world_db *w, char *err, size_t errlen);

/* Frees what sim_scenario_load() allocated: steps, plugin entries, their args. */
void sim_scenario_free(sim_scenario *sc);

/* --- the instance ------------------------------------------------------------
 *
 * One world (immutable, shared by any number of instances) and everything
 * that changes: the plant of every robot, one simulated PMC board and one
 * virtual cart per robot, every sensor, the controllers and the clock. An
 * instance is stepped by one thread at a time; callbacks run on that
 * thread, inside the call that steps it. Times are seconds of simulated
 * time, angles radians, lengths metres.
 */

/* What a call of this API returns; never a process exit code. */
typedef enum sim_status {
    SIM_OK = 0,
    SIM_E_ARG,      /* an argument is wrong: NULL, NaN, out of range, no such robot or sensor */
    SIM_E_INPUT,    /* the world or scenario cannot be simulated */
    SIM_E_STATE,    /* not allowed now: a place taken, a writer attached twice, a failed instance saved */
    SIM_E_RUNTIME,  /* the simulation failed: a blow-up, a driver or writer error */
    SIM_E_STOPPED,  /* stopped through sim_def.stop */
    SIM_E_PLUGIN,   /* a controller plugin could not be loaded or refused to start */
    SIM_E_NOMEM,    /* out of memory */
} sim_status;

/* A word for a status ("ok", "bad argument", ...). */
const char *sim_status_name(sim_status st);

/* How an instance is made. Start from sim_default_def(). */
typedef struct sim_def {
    double physics_rate;  /* Hz, 0 (default): the scenario's, else 1000 */
    bool has_seed;        /* use seed below rather than the scenario's (default false) */
    uint64_t seed;        /* noise streams; the scenario's, or 1, unless has_seed */
    bool script;          /* run the scenario's scripts and controllers (default true) */
    bool plugins;         /* allow controller plugins the scenario names (default true);
                             false makes a scenario that names one an SIM_E_PLUGIN error
                             (when script is true: otherwise none is loaded anyway) */
    const volatile sig_atomic_t *stop; /* when set non-zero, stepping stops with
                                          SIM_E_STOPPED (default NULL) */
} sim_def;

/* The defaults above. */
sim_def sim_default_def(void);

typedef struct sim_instance sim_instance;

/*
 * Creates an instance of world w, with scenario sc or NULL (robots idle at
 * their world poses, 1 kHz physics, seed 1). A scenario must have been bound
 * to w (sim_scenario_bind). w and sc must outlive the instance. On failure
 * *out is NULL and err names what is wrong.
 */
sim_status sim_create(const world_db *w, const sim_scenario *sc, const sim_def *def,
                      sim_instance **out, char *err, size_t errlen);

/* Frees an instance (controllers' fini is called, writers are not closed:
   they are the caller's); safe on NULL. */
void sim_destroy(sim_instance *s);

/* Runs every instant up to the end of the next physics step. */
sim_status sim_step(sim_instance *s);

/*
 * Runs every instant up to and including time t (s): physics steps, PMC
 * samples, virtual-cart cycles, controllers, sensors and writers, each at
 * its own period, in the order of docs/scenario.md. t at or before
 * sim_time() does nothing (but the first call runs instant 0); NaN is
 * SIM_E_ARG. After a failure every call
 * returns the same status: see sim_error().
 */
sim_status sim_advance_to(sim_instance *s, double t);

/* Simulated time of the last instant run, s (0 before the first). */
double sim_time(const sim_instance *s);

/* Length of a physics step, s. */
double sim_physics_dt(const sim_instance *s);

/* The scenario's duration (s), or INFINITY without a scenario. */
double sim_duration(const sim_instance *s);

/* The status of the instance: SIM_OK while it runs well. */
sim_status sim_state(const sim_instance *s);

/* What went wrong, once sim_state() is not SIM_OK ("" before). */
const char *sim_error(const sim_instance *s);

/* The world and scenario (NULL if none) the instance was made of. */
const world_db *sim_world(const sim_instance *s);
const sim_scenario *sim_scenario_of(const sim_instance *s);

/*
 * Stops the instance with a status and a message, as a controller or a
 * writer does when it cannot go on; the first failure is the one kept.
 */
void sim_fail(sim_instance *s, sim_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* --- robots ---------------------------------------------------------------- */

/* Number of robots (the world's, in its order). */
int sim_robot_count(const sim_instance *s);

/* Index of the robot called name, or -1. */
int sim_robot_find(const sim_instance *s, const char *name);

/* Name of a robot, or NULL for no such index. */
const char *sim_robot_name(const sim_instance *s, int robot);

/*
 * The robot's virtual cart, for the vcart.h API the real cart's software
 * uses; NULL for no such robot or once detached.
 */
vcart *sim_robot_vcart(sim_instance *s, int robot);

/* The robot's PMC board, for the pmc.h driver API; NULL for no such robot. */
pmc_board *sim_robot_pmc(sim_instance *s, int robot);

/*
 * Detaches the virtual cart from the board: the cart is no longer cycled
 * and sim_robot_vcart() returns NULL, so that software can drive the PMC
 * itself, as the MARIE cart's low-level software did. The axes keep what
 * the cart last loaded until the caller changes it. There is no re-attach.
 */
sim_status sim_robot_detach_vcart(sim_instance *s, int robot);

/* Ground truth, which the robot's own software must not see. */
typedef struct sim_truth {
    plant_robot_state state;    /* pose, speeds, steering, wheels, motors, slip, bumpers */
    bool contact;               /* the chassis touches an obstacle or a robot */
} sim_truth;

/* The robot's ground truth as of the last physics step (at or before sim_time()). */
sim_status sim_robot_truth(const sim_instance *s, int robot, sim_truth *out);

/*
 * Moves a robot to x, y (m) heading yaw (rad) at rest, as ASSIM's
 * interface allowed: refused (SIM_E_STATE, with the reason in err) when the
 * cart's outline would overlap an obstacle or another robot or leave the
 * floor. The virtual cart is not told: its dead reckoning goes on from
 * where it was (call vcart_set_pose() to tell it).
 */
sim_status sim_robot_place(sim_instance *s, int robot, double x, double y, double yaw,
                           char *err, size_t errlen);

/* --- sensors --------------------------------------------------------------- */

/* Number of sensor slots of a robot (its type's, then those mounted). */
int sim_sensor_count(const sim_instance *s, int robot);

/* Index of the robot's sensor called name, or -1. */
int sim_sensor_find(const sim_instance *s, int robot, const char *name);

/* The latest reading of a sensor (t < 0 before its first sample); NULL for
   no such robot or sensor. Valid until the instance is stepped again. */
const sensors_reading *sim_sensor_reading(const sim_instance *s, int robot, int sensor);

/* The sensors of the instance, read-only (for sensors_reading_json() and
   for drawing); NULL only without robots. */
const sensors_sim *sim_sensors(const sim_instance *s);

/*
 * Called once for every reading a sensor produces, in the sensor phase of
 * its instant, robots and sensors in index order. Several may be set;
 * remove one with sim_remove_sensor_callback(). Returns an id, or -1.
 */
typedef void (*sim_sensor_callback)(void *ctx, sim_instance *s, const sensors_reading *r);
int sim_add_sensor_callback(sim_instance *s, sim_sensor_callback fn, void *ctx);
sim_status sim_remove_sensor_callback(sim_instance *s, int id);

/* Switches a sensor off (it stops sampling; its latest reading stays) or on. */
sim_status sim_sensor_enable(sim_instance *s, int robot, int sensor, bool on);

/*
 * Mounts a sensor on a robot at run time (def is copied and checked as the
 * world loader checks one) and returns its index in *index; unmounts one.
 */
sim_status sim_sensor_mount(sim_instance *s, int robot, const world_sensor_def *def,
                            int *index, char *err, size_t errlen);
sim_status sim_sensor_unmount(sim_instance *s, int robot, int sensor);

/* --- faults -------------------------------------------------------------------
 *
 * Faults on purpose (docs/faults.md): the scenario's `faults:` and those
 * added here act at their times; each start and end is an event of kind
 * "fault". The robot is def->robot (robot_name is ignored here).
 */

/*
 * Checks a fault against the instance's robots (target, kind, parameters,
 * its window against the robot's other faults on the target) and adds it;
 * its id in *id (may be NULL). A fault whose `at` has passed starts at the
 * next instant. SIM_E_ARG with the reason in err.
 */
sim_status sim_add_fault(sim_instance *s, const sim_fault_def *def, int *id, char *err,
                         size_t errlen);

/* Ends a fault now (its end event is logged if it had started). */
sim_status sim_remove_fault(sim_instance *s, int id);

/*
 * The names of the robot's faults active now, joined by '+' ("" for none),
 * into buf (truncated to len); returns how many are active.
 */
int sim_faults_active(const sim_instance *s, int robot, char *buf, size_t len);

/* --- controllers ------------------------------------------------------------
 *
 * A controller is the robot's own software: a function called at its rate
 * on the one clock. Its inputs are read at the tick; it runs `latency`
 * later, which models the compute and bus delays of the real-time system:
 * what it commands through vcart.h or pmc.h takes effect then. Controllers
 * run after the sensors of their instant, in the order they were added.
 */

/* What a controller reads at its tick, valid during its call: copies taken at
   the tick when the latency is above 0; with none, the live readings. */
typedef struct sim_controller_input {
    double tick;                 /* s, when these were read */
    double now;                  /* s, when the controller runs (tick + latency) */
    int robot;
    bool has_vcart;              /* false once detached: the rest of the cart's part is zero */
    vcart_pose estimate;         /* dead-reckoned pose at the tick */
    vcart_state state;           /* the cart's state at the tick */
    int nevents;                 /* the cart's events since the previous tick ... */
    const vcart_event *events;   /* ... oldest first (at most SIM_CONTROLLER_EVENTS) */
    long events_lost;            /* events beyond those, since the previous tick */
    int nsensors;                /* the robot's sensor slots */
    const sensors_reading *const *readings; /* latest reading of each at the tick;
                                               NULL for an unmounted slot */
    bool has_truth;              /* asked for with sim_controller_def.truth */
    sim_truth truth;             /* ground truth at the tick (test harnesses only) */
} sim_controller_input;

#define SIM_CONTROLLER_EVENTS 64

/*
 * One step of a controller. Returns 0; non-zero stops the instance with
 * SIM_E_RUNTIME and the message the step left in err.
 */
typedef int (*sim_controller_fn)(void *ctx, sim_instance *s, const sim_controller_input *in,
                                 char *err, size_t errlen);

/* A controller. Start from sim_controller_default_def(). */
typedef struct sim_controller_def {
    const char *name;      /* for messages and events (copied; default "controller") */
    int robot;             /* index of its robot (required) */
    double rate;           /* Hz, > 0 and at most the physics rate (default 10) */
    double phase;          /* s, first tick (default 0); ticks at phase + k / rate */
    double latency;        /* s, >= 0 and below 10 s (default 0) */
    bool truth;            /* also read the ground truth (default false) */
    sim_controller_fn step;/* required */
    void *ctx;             /* passed back */
    void (*fini)(void *ctx); /* called by sim_destroy and sim_remove_controller (may be NULL) */
} sim_controller_def;

/* The defaults above. */
sim_controller_def sim_controller_default_def(void);

/* Adds a controller; its id in *id (may be NULL). */
sim_status sim_add_controller(sim_instance *s, const sim_controller_def *def, int *id,
                              char *err, size_t errlen);

/* Removes a controller: pending runs are dropped and its fini is called. */
sim_status sim_remove_controller(sim_instance *s, int id);

/* --- controller plugins ------------------------------------------------------
 *
 * A scenario names plugins per robot:
 *   robots: {cart1: {controllers: [{plugin: ./libmine.so, rate: 10, latency: 0.02,
 *                                   args: {gain: 2, waypoints: [[1, 0], [2, 1]]}}]}}
 * A plugin is a shared object built against this header that exports
 *   int  marie_controller_abi;                         (= SIM_PLUGIN_ABI)
 *   int  marie_controller_init(const sim_plugin_info *info, void **ctx,
 *                              char *err, size_t errlen);   0, or non-zero + err
 *   int  marie_controller_step(void *ctx, sim_instance *s,
 *                              const sim_controller_input *in, char *err, size_t errlen);
 *   void marie_controller_fini(void *ctx);             (optional)
 * Loading a scenario that names plugins runs their code with the user's
 * rights: `marie check` lists them and `--no-plugins` refuses them.
 *
 * sim_create() loads them (dlopen, RTLD_NOW | RTLD_LOCAL) when it runs the
 * scenario's scripts, calls each init with its sim_plugin_info and adds its
 * step as a controller at the entry's rate, phase and latency; fini is
 * called and the object closed by sim_destroy(). A plugin links none of
 * marie's libraries: the calls it makes into any layer (sim_, vcart_, pmc_,
 * sensors_, world_, ...) are resolved in the program that loads it, which
 * exports them (the `marie` program does; so does any program linked with
 * the shared libraries), so that there is one copy of each layer in the
 * process. An object named by several entries is loaded once: each entry
 * has its own init and ctx, the object's file-scope variables are shared.
 * SIM_PLUGIN_ABI changes whenever what a plugin sees of this header does.
 */
#define SIM_PLUGIN_ABI 1

/* What a plugin's init is told. The pointers stay valid as long as the
   instance: they point into its scenario and world. */
typedef struct sim_plugin_info {
    int abi;                  /* SIM_PLUGIN_ABI */
    const char *path;         /* the shared object as resolved */
    int robot;                /* index of its robot */
    const char *robot_name;
    double rate, latency;     /* Hz, s */
    const sim_arg *args;      /* a map (SIM_ARG_MAP, maybe empty) */
    sim_instance *instance;   /* for reading the world, robots and sensors */
} sim_plugin_info;

/* --- events ----------------------------------------------------------------- */

/* Something that happened, as written to events.csv. */
typedef struct sim_event {
    double t;            /* s */
    int robot;           /* index, or -1 for the run itself */
    const char *kind;    /* "script", "bumper", "following_error", "segment_complete",
                            "limit", "invalid_command", "controller", "video", ... */
    const char *detail;  /* words and SI numbers */
} sim_event;

/* Reports an event of the caller's own (a controller's, say) to the writers. */
void sim_log_event(sim_instance *s, int robot, const char *kind, const char *detail);

/* Events of one kind reported so far (every kind: NULL). */
long sim_event_count(const sim_instance *s, const char *kind);

/* --- writers -------------------------------------------------------------------
 *
 * Outputs are writers attached to an instance, not owned by it: log.csv,
 * events.csv, sensors.jsonl, frames and path.png are writers of this kind,
 * and so is anything a user attaches. Each callback returns 0, or -1 with a
 * message in err, which stops the instance with SIM_E_RUNTIME.
 */
typedef struct sim_writer_def {
    const char *name;     /* for messages */
    void *ctx;
    double rate;          /* Hz, on_sample's rate (ticks at k / rate); 0: no samples */
    int (*on_sample)(void *ctx, sim_instance *s, char *err, size_t errlen);
    int (*on_sensor)(void *ctx, sim_instance *s, const sensors_reading *r, char *err,
                     size_t errlen);
    int (*on_event)(void *ctx, sim_instance *s, const sim_event *ev, char *err, size_t errlen);
    /* Finishes the output (flush, close, draw): sim_writer_close(). */
    int (*on_close)(void *ctx, sim_instance *s, char *err, size_t errlen);
    void (*on_free)(void *ctx);
} sim_writer_def;

typedef struct sim_writer sim_writer;

/* A writer of the caller's own, from its callbacks (def is copied). */
sim_writer *sim_writer_create(const sim_writer_def *def);

/*
 * The writers of `marie run` (docs/scenario.md describes their files):
 * log.csv at rate Hz; events.csv, written line by line as events happen;
 * sensors.jsonl of the readings filter accepts ("robot/sensor" names, NULL:
 * every reading), with sonar echo trains when echoes; path.png, sampled at
 * rate Hz and drawn at close. NULL with a message on failure.
 */
sim_writer *sim_writer_log(const char *path, double rate, char *err, size_t errlen);
sim_writer *sim_writer_events(const char *path, char *err, size_t errlen);
sim_writer *sim_writer_sensors(const char *path, int nfilter, const char *const *filter,
                               bool echoes, char *err, size_t errlen);
sim_writer *sim_writer_plot(const char *path, double rate, char *err, size_t errlen);

/* Frames: PNG files DIR/000000.png, ... drawn at rate Hz from a view. */
typedef struct sim_frames_def {
    const char *dir;      /* folder of the frames (must exist) */
    double rate;          /* Hz (default 10) */
    int width, height;    /* px (default 640 x 480) */
    const char *view;     /* top | chase | fixed | sensors (default top) */
    int robot;            /* followed robot (default 0) */
    const char *gl;       /* osmesa | egl (default osmesa) */
    bool has_eye;         /* fixed view: eye and target below (default: the view's own) */
    double eye[3], target[3]; /* m */
    bool overlay;         /* draw the text overlay (default true) */
    const char *overlay_at; /* its corner: top_left (default), top_right, bottom_left,
                               bottom_right */
    bool sensors;         /* draw the sensors' readings (default true) */
    int nsensor_patterns; /* with sensors: only the sensors whose names match one of
                             these shell patterns (at most SIM_FRAMES_SENSOR_PATTERNS);
                             0 (default): every sensor */
    const char *const *sensor_patterns;
} sim_frames_def;
sim_frames_def sim_frames_default_def(void);
sim_writer *sim_writer_frames(const sim_frames_def *def, const world_db *w, char *err,
                              size_t errlen);
/* Frames written so far. */
long sim_writer_frames_count(const sim_writer *wr);

/* Attaches a writer (at most once, to one instance); it is called from then on. */
sim_status sim_attach_writer(sim_instance *s, sim_writer *wr, char *err, size_t errlen);

/* Detaches it and finishes its output (on_close); the first error is returned. */
sim_status sim_writer_close(sim_writer *wr, char *err, size_t errlen);

/* Frees a writer (closed or not: an open one is detached without on_close). */
void sim_writer_destroy(sim_writer *wr);

/* --- snapshots -------------------------------------------------------------- */

/*
 * The whole state of an instance: plant, boards, virtual carts, sensors,
 * controllers' schedules and pending runs, scripts, the clock. Restoring it
 * into the instance it came from (or one made of the same world, scenario
 * and controllers) and stepping on gives byte-identical outputs from that
 * point. A controller's own data (its ctx) is its own business.
 */
typedef struct sim_snapshot sim_snapshot;
sim_status sim_save(const sim_instance *s, sim_snapshot **out, char *err, size_t errlen);
sim_status sim_restore(sim_instance *s, const sim_snapshot *snap, char *err, size_t errlen);
void sim_snapshot_free(sim_snapshot *snap);

/* How a run is carried out. */
typedef struct sim_run_def {
    const char *out_dir;    /* where outputs go (required) */
    bool force;             /* allow a non-empty out_dir: an earlier run's files
                               are removed first (docs/scenario.md) */
    bool progress;          /* progress bar on stderr */
    bool no_frames;         /* skip frames whatever the scenario says */
    bool no_plugins;        /* refuse a scenario that names controller plugins
                               (SIM_E_PLUGIN) rather than run their code */
    const volatile sig_atomic_t *stop; /* set non-zero to stop (SIGINT) */
    /* Provenance in summary.json (docs/scenario.md): the overrides the
       scenario was loaded with ("PATH=VALUE") and the scenario they
       resolved to, JSON text (NULL: not recorded). */
    int noverrides;
    const char *const *overrides;
    const char *resolved;
    const struct sim_run_hook *hook; /* a part of the run from a layer above (NULL: none) */
} sim_run_def;

/*
 * A part of a run that a layer above this one brings (the module server,
 * serve.h): the files it writes into the output folder, listed in the
 * manifest with the run's own, and two calls. start is called once the
 * instance exists and the writers are attached, before time runs; its
 * failure fails the run (summary.json says so) with its status and
 * message. finish is called, whenever start was, once time has run and
 * before the writers close. drive, when set, advances time in place of
 * the run's own loop (a console drives the run: `marie serve --console`):
 * it is called once start has succeeded, with until the scenario's end
 * (s), and returns when it is done (its driver has quit, or until is
 * reached); a status other than SIM_OK fails the run with its message.
 */
typedef struct sim_run_hook {
    void *ctx;
    int nfiles;
    const char *const *files;   /* names relative to the folder, without '/' */
    sim_status (*start)(void *ctx, sim_instance *s, char *err, size_t errlen);
    void (*finish)(void *ctx, sim_instance *s);
    sim_status (*drive)(void *ctx, sim_instance *s, double until, char *err, size_t errlen);
} sim_run_hook;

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
 * Runs a bound scenario over its world: an instance, the scenario's script,
 * and the writers of log.csv, events.csv, sensors.jsonl, frames/, path.png,
 * then summary.json, into def->out_dir. SIM_E_INPUT for bad input found
 * before anything ran (an output folder that is not empty, say);
 * SIM_E_RUNTIME for a failure while running (written into summary.json as
 * well); SIM_E_STOPPED when stopped by def->stop. A scenario that names
 * modules is SIM_E_INPUT without def->hook: serve_run() (serve.h) runs it.
 */
sim_status sim_run(const sim_scenario *sc, const world_db *w, const sim_run_def *def,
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
