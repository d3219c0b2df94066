/*
 * world.h - the world description: materials, floor, obstacles, robot types
 * and robot instances, as loaded from the YAML world database (worlds/).
 *
 * A loaded world is immutable: it can back many simulation instances. All
 * quantities are SI (metres, kilograms, seconds, radians, volts, amperes).
 * World files give angles in degrees; the loader converts them to radians.
 *
 * Frames follow REP 103: world x east, y north, z up; a robot's frame has its
 * origin on the floor at the midpoint of the rear axle, x forward, y left.
 */
#ifndef MARIE_WORLD_H
#define MARIE_WORLD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define WORLD_NAME_MAX 64   /* longest name, including the terminating NUL */
#define WORLD_PATH_MAX 1024 /* longest file path kept in a description */

/* Radians per degree, for the angles world, robot-type and scenario files
   give in degrees (M_PI / 180, spelled out: this header needs no M_PI). */
#define WORLD_DEG (3.14159265358979323846 / 180.0)

/*
 * Limits of a description (docs/worlds.md, "Limits"): the loaders refuse
 * anything beyond them with its line and column, so that what `marie
 * check` accepts keeps ODE and Embree within what they handle. Every other
 * numeric field has its own range in the tables of docs/worlds.md.
 */
#define WORLD_COORD_MAX 1e4   /* m: |x| and |y| in the world frame, and heights */
#define WORLD_FRAME_MAX 100.0 /* m: |x|, |y| and z in a robot's frame */
#define WORLD_RATE_MIN 1e-3   /* Hz: the lowest sensor rate */
#define WORLD_RATE_MAX 1e5    /* Hz: the highest */

/* A point or vector in the plane, metres. */
typedef struct world_vec2 {
    double x, y;
} world_vec2;

/* A simple polygon (no self-intersection), counter-clockwise after loading. */
typedef struct world_polygon {
    int n;        /* vertex count, >= 3 */
    world_vec2 *v;  /* n vertices, metres, owned by the world */
} world_polygon;

/* Surface properties of one material. */
typedef struct world_material {
    char name[WORLD_NAME_MAX];
    double sound_reflectivity; /* 0..1, fraction of acoustic energy returned */
    double sound_roughness;    /* 0 = mirror-smooth (specular) .. 1 = diffuse */
    double light_reflectivity; /* 0..1, diffuse albedo at the laser wavelength */
    double friction;           /* Coulomb coefficient against rubber, >= 0 */
    /* The cart's tyres on it (docs/plant.md, Tyres); 0 in a stiffness: the
       plant's default (plant_def). */
    double tyre_slip_stiffness;      /* rolling force / load per unit slip ratio */
    double tyre_cornering_stiffness; /* lateral force / load per rad of slip angle */
    double rolling_resistance;       /* rolling resistance force / load, >= 0 */
    double bore_friction;            /* Coulomb coefficient of a tyre's contact
                                        patch turning on the spot, >= 0 */
    double aligning_trail;           /* pneumatic trail at small slip over the
                                        patch's half length (brush: 1/3), >= 0 */
    float color[3];            /* display colour, linear RGB 0..1 */
} world_material;

/* A polygon of the floor with its own material (an oily patch, a mat). */
typedef struct world_region {
    char name[WORLD_NAME_MAX];
    world_polygon shape;
    int material; /* index into world_db.materials */
} world_region;

/* A line grid painted on the floor (for grid-line detectors). */
typedef struct world_grid {
    bool enabled;
    double spacing;     /* m between parallel lines, > 0 */
    double line_width;  /* m, > 0 and < spacing */
    double orientation; /* rad, direction of the first family of lines */
    world_vec2 origin;    /* m, a point where two lines cross */
} world_grid;

/* A transponder buried in the floor. */
typedef struct world_transponder {
    int id;
    world_vec2 p; /* m, world frame */
} world_transponder;

typedef struct world_floor {
    world_vec2 min, max; /* m, extent (axis-aligned rectangle) */
    int material;      /* base material index */
    int nregions;
    world_region *regions; /* later regions win where they overlap */
    world_grid grid;
    int ntransponders;
    world_transponder *transponders;
} world_floor;

/* A 2D polygon extruded between two heights. */
typedef struct world_obstacle {
    char name[WORLD_NAME_MAX];
    world_polygon shape;
    double z_bottom, z_top; /* m, bottom < top */
    int material;           /* index into world_db.materials */
    int line;               /* line in the world file, for messages */
    int col;                /* and column */
} world_obstacle;

/* --- robot types ---------------------------------------------------------- */

/* The three controlled axes of the cart, also the PMC axis numbers. */
enum { WORLD_AXIS_LEFT = 0, WORLD_AXIS_RIGHT = 1, WORLD_AXIS_STEER = 2, WORLD_AXES = 3 };

/* A permanent-magnet DC motor with its gearbox and encoder. */
typedef struct world_motor_def {
    double resistance;      /* ohm, armature */
    double inductance;      /* H, armature */
    double torque_constant; /* N m / A */
    double emf_constant;    /* V s / rad (equal to torque_constant in SI) */
    double rotor_inertia;   /* kg m^2, at the motor shaft */
    double gear_ratio;      /* motor revolutions per output revolution, >= 1 */
    double gear_efficiency; /* 0..1 */
    double supply_voltage;  /* V, at output 1.0 */
    double static_friction; /* N m at the output shaft, breakaway */
    double kinetic_friction;/* N m at the output shaft, while turning */
    double viscous_friction;/* N m s / rad at the output shaft */
    int encoder_ticks;      /* counts per motor revolution (after quadrature) */
} world_motor_def;

/* The bumper round the chassis outline: a spring and damper with an end
   stop, and the switch of each zone. */
typedef struct world_bumper_def {
    double travel;        /* m, compression to the end stop; 0: a rigid chassis */
    double stiffness;     /* N/m, over the travel */
    double damping;       /* N s/m */
    double switch_travel; /* m, compression at which the switch closes, <= travel */
} world_bumper_def;

/* The mechanical cart: the plant's dimensions and masses. */
typedef struct world_chassis_def {
    double wheelbase;          /* m, rear axle to front axle */
    double rear_track;         /* m, between rear wheel centres */
    double kingpin_track;      /* m, between the two kingpin axes */
    double rear_left_wheel_radius;  /* m */
    double rear_right_wheel_radius; /* m */
    double front_wheel_radius; /* m */
    double wheel_width;        /* m */
    double rear_wheel_mass;    /* kg each */
    double front_wheel_mass;   /* kg each */
    double knuckle_offset;     /* m, kingpin axis to front wheel centre (scrub) */
    double steer_arm_length;   /* m, kingpin to tie-rod ball joint */
    double steer_arm_angle;    /* rad, arm inclination inward from straight back
                                  (the trapezoid angle; atan(kp/2/wb) is ideal) */
    double max_steer_angle;    /* rad, mechanical stop of the driven knuckle */
    double mass;               /* kg, chassis body without wheels */
    world_vec2 com;              /* m, centre of mass in the robot frame */
    double com_height;         /* m above the floor */
} world_chassis_def;

/* PID filter defaults of one LM628 axis (chip units). */
typedef struct world_pid_def {
    int kp, ki, kd;      /* 0..32767 */
    int il;              /* integration limit, 0..32767 */
    int ds;              /* derivative sampling interval, samples 1..256 */
} world_pid_def;

/* The PMC board. */
typedef struct world_pmc_def {
    double clock_hz;        /* LM628 clock, Hz; sample period = 2048 / clock */
    int dac_bits;           /* 8 or 12 (LM628 / LM629 output) */
    world_pid_def pid[WORLD_AXES];
    int32_t position_error_limit; /* ticks; excessive-error threshold */
} world_pmc_def;

/* What the virtual cart believes the cart to be (its control model). */
typedef struct world_control_model_def {
    double wheelbase;        /* m */
    double rear_track;       /* m */
    double kingpin_track;    /* m */
    double wheel_radius;     /* m, both rear wheels */
    double steer_arm_length; /* m */
    double steer_arm_angle;  /* rad */
    double drive_gear_ratio; /* motor revolutions per wheel revolution */
    double steer_gear_ratio; /* motor revolutions per knuckle revolution */
    int drive_encoder_ticks; /* counts per motor revolution */
    int steer_encoder_ticks; /* counts per motor revolution */
    double control_rate;     /* Hz, vcart control cycle */
    double max_speed;        /* m/s */
    double max_acceleration; /* m/s^2 */
    double max_curvature;    /* 1/m, what the steering allows */
    double max_curvature_rate; /* 1/(m s) */
    double max_steer_rate;   /* rad/s of the bicycle steering angle */
    double following_error;  /* m, desired-versus-actual limit */
} world_control_model_def;

typedef enum world_sensor_kind {
    WORLD_SENSOR_IDEAL = 0,  /* one ray, exact range (parameters in u.laser:
                              min_range, max_range; fov 0, beams 1) */
    WORLD_SENSOR_LASER,      /* scanning laser range finder */
    WORLD_SENSOR_SONAR,      /* ultrasonic transducer */
    WORLD_SENSOR_COLLISION,  /* bumper or whisker zone */
    WORLD_SENSOR_GRIDLINE,   /* floor line detector */
    WORLD_SENSOR_TRANSPONDER,/* floor transponder reader */
    WORLD_SENSOR_KINDS
} world_sensor_kind;

/* Which side of the robot a collision zone or bumper covers. */
typedef enum world_zone {
    WORLD_ZONE_FRONT = 0, WORLD_ZONE_REAR, WORLD_ZONE_LEFT, WORLD_ZONE_RIGHT, WORLD_ZONES
} world_zone;

typedef struct world_laser_def {
    double fov;            /* rad, total field of view, centred on the mount yaw */
    int beams;             /* >= 1; first beam at -fov/2, last at +fov/2 */
    double min_range;      /* m */
    double max_range;      /* m */
    double range_noise;    /* m, standard deviation of Gaussian range noise */
    double intensity_threshold; /* returns with intensity below are dropped;
                                   intensity = reflectivity cos(i) / r^2 * 1 m^2 */
} world_laser_def;

typedef struct world_sonar_def {
    double frequency;      /* Hz */
    double radius;         /* m, piston transducer radius */
    double min_range;      /* m, blanking after transmit */
    double max_range;      /* m */
    double threshold;      /* detection threshold, dB relative to the echo of a
                              perfect reflector normal at 1 m */
    int rays;              /* rays per ping */
    int max_reflections;   /* specular bounces followed, >= 1 */
    double temperature;    /* deg C (the one non-SI field: as meteorology) */
    double humidity;       /* relative humidity, 0..1 */
    double absorption;     /* dB/m; <0 = from frequency, temperature, humidity */
    double speed_of_sound; /* m/s; <=0 = from temperature */
    double tof_noise;      /* s, standard deviation on the time of flight */
    double threshold_noise;/* dB, standard deviation of the threshold */
    int group;             /* firing group: transducers of one group ping together */
} world_sonar_def;

typedef struct world_collision_def {
    world_zone zone;   /* the side of the shape this zone covers */
    double margin;   /* m, reach beyond the shape (0 = a bumper, >0 = whisker) */
} world_collision_def;

typedef struct world_gridline_def {
    double width; /* m, sensing width across the detector's x axis */
} world_gridline_def;

typedef struct world_transponder_def {
    double radius; /* m, detection radius */
} world_transponder_def;

/* One sensor mounted on a robot type. */
typedef struct world_sensor_def {
    char name[WORLD_NAME_MAX];
    world_sensor_kind kind;
    double x, y, z; /* m, mount position in the robot frame (z above floor) */
    double yaw;     /* rad, mount heading in the robot frame */
    double pitch;   /* rad, positive looks up (range sensors only) */
    double rate;    /* Hz, sampling rate on the simulation clock */
    union {
        world_laser_def laser;
        world_sonar_def sonar;
        world_collision_def collision;
        world_gridline_def gridline;
        world_transponder_def transponder;
    } u;
} world_sensor_def;

/* A robot type: what one robot-type file describes. */
typedef struct world_robot_type {
    char name[WORLD_NAME_MAX];
    char path[WORLD_PATH_MAX]; /* file it came from ("" for built-in defaults) */
    world_polygon shape;       /* m, chassis outline in the robot frame */
    double shape_bottom;     /* m, chassis underside above the floor */
    double shape_top;        /* m, chassis top above the floor */
    world_chassis_def chassis;
    world_bumper_def bumper;
    int chassis_at[2];       /* line and column of its chassis mapping in path, 0 0 if none */
    world_motor_def drive_motor; /* each rear wheel */
    world_motor_def steer_motor; /* the steering linkage */
    world_pmc_def pmc;
    world_control_model_def model;
    int nsensors;
    world_sensor_def *sensors;
} world_robot_type;

/* A robot placed in the world. */
typedef struct world_robot {
    char name[WORLD_NAME_MAX];
    int type;       /* index into world_db.types */
    double x, y;    /* m */
    double yaw;     /* rad */
    int line;       /* line in the world file, for messages */
} world_robot;

/* The whole description. */
typedef struct world_db {
    char path[WORLD_PATH_MAX]; /* file it came from */
    char name[WORLD_NAME_MAX];
    int nmaterials;
    world_material *materials;
    world_floor floor;
    int nobstacles;
    world_obstacle *obstacles;
    int ntypes;
    world_robot_type *types;
    int nrobots;
    world_robot *robots;
} world_db;

/*
 * Loads and validates a world file and every robot type it names.
 * On failure returns -1, leaves *out untouched and writes
 * "FILE:LINE:COL: message" into err (at most errlen bytes).
 */
int world_load(const char *path, world_db *out, char *err, size_t errlen);

/* Loads a single robot-type file into *out (same error convention). */
int world_robot_type_load(const char *path, world_robot_type *out, char *err,
                        size_t errlen);

/*
 * The installed data folder (the package's worlds and robots/,
 * PREFIX/share/marie/worlds), found at run time from where this library is:
 * beside its shared object (LIBDIR/../share/marie/worlds) or, linked into a
 * program, beside the program (BINDIR/../share/marie/worlds, through
 * /proc/self/exe); a build tree has the same layout. No path is compiled
 * in. Writes the canonical folder into out: 0; -1 with the folders tried in err.
 */
int world_data_dir(char *out, size_t outlen, char *err, size_t errlen);

/*
 * Finds a data file by its relative name ("hall.yaml", "robots/marie.yaml"):
 * in each folder of the environment variable MARIE_PATH (colon-separated,
 * in order), then in world_data_dir(). Writes the first readable file's
 * path into out: 0. Otherwise -1 with every place looked at in err.
 */
int world_find_data(const char *name, char *out, size_t outlen, char *err, size_t errlen);

/* Frees everything a loaded or built world owns; safe on a zeroed world. */
void world_free(world_db *w);

/* Frees what a robot type owns (shape, sensors). */
void world_robot_type_free(world_robot_type *t);

/*
 * Fills *t with the MARIE cart (worlds/robots/marie.yaml without sensors):
 * the defaults every robot-type field takes when a file leaves it out.
 * Allocates the shape; free with world_robot_type_free().
 */
void world_robot_type_default(world_robot_type *t);

/* Fills *d with the defaults of a sensor of the given kind. */
void world_sensor_default(world_sensor_def *d, world_sensor_kind kind);

/* Index of the material, robot or robot type with that name, or -1. */
int world_find_material(const world_db *w, const char *name);
int world_find_robot(const world_db *w, const char *name);
int world_find_type(const world_db *w, const char *name);

/* Name of a sensor kind as in world files ("laser", "sonar", ...). */
const char *world_sensor_kind_name(world_sensor_kind k);

/* Material of the floor at (x, y): the last region containing it, else the base. */
int world_floor_material_at(const world_db *w, double x, double y);

/* Bounding box (xmin, ymin, xmax, ymax) of each floor region into box[0..nregions). */
void world_floor_region_boxes(const world_db *w, double (*box)[4]);

/*
 * world_floor_material_at() for callers that ask at every step (tyres, sensor
 * rays on the floor): a region whose box (from world_floor_region_boxes) is
 * clearly away from (x, y) is skipped without its polygon test. Same answer.
 */
int world_floor_material_boxed(const world_db *w, const double (*box)[4], double x, double y);

/* --- geometry helpers ----------------------------------------------------- */

/* Signed area, m^2 (positive for counter-clockwise). */
double world_polygon_area(const world_vec2 *v, int n);

/* True if (x, y) lies inside the polygon (even-odd rule). */
bool world_polygon_contains(const world_vec2 *v, int n, double x, double y);

/* True if any two non-adjacent edges of the polygon meet. */
bool world_polygon_self_intersects(const world_vec2 *v, int n);

/* True if the interiors of two polygons overlap (edges cross or one contains the other). */
bool world_polygons_overlap(const world_vec2 *a, int na, const world_vec2 *b, int nb);

/* Why a pose is no place for a robot (world_place_check). */
typedef struct world_place_conflict {
    int obstacle;   /* index of an obstacle the outline overlaps, or -1 */
    int robot;      /* index of a robot the outline overlaps, or -1 */
    bool off_floor; /* the outline reaches outside the floor's extent */
} world_place_conflict;

/*
 * Whether robot `robot` can stand at x, y (m) heading yaw (rad): its type's
 * outline inside the floor's extent, overlapping no obstacle and none of
 * robots 0..nothers-1 (itself excepted) whose heights meet its own. Those
 * robots stand at poses[j] = {x, y, yaw}, or at their world poses when
 * poses is NULL. Returns 0 when the place is free, 1 when it is not (*why,
 * if not NULL, says what is in the way: the first conflict found, floor,
 * then obstacles, then robots), -1 for a bad argument or out of memory.
 */
int world_place_check(const world_db *w, int robot, double x, double y, double yaw,
                      const double (*poses)[3], int nothers, world_place_conflict *why);

/* --- mesh builder ---------------------------------------------------------- */

/*
 * A triangle mesh with outward normals (counter-clockwise seen from outside).
 * Vertices are float for Embree and OpenGL; ODE and tests use them as well.
 */
typedef struct world_mesh {
    int nverts;
    float *xyz;      /* 3 * nverts, m */
    int ntris;
    uint32_t *tri;   /* 3 * ntris vertex indices */
    float *normal;   /* 3 * ntris, unit face normals */
    int32_t *owner;  /* ntris, the obstacle (or polygon) each triangle came from */
} world_mesh;

/*
 * Extrudes polygon v[0..n) between heights zb < zt into side walls and two
 * caps (concave caps triangulated) and appends the triangles to *m, tagging
 * them with owner. Returns 0, or -1 with a message in err.
 */
int world_mesh_add_prism(world_mesh *m, const world_vec2 *v, int n, double zb,
                       double zt, int32_t owner, char *err, size_t errlen);

/* The mesh of every obstacle of the world, owner = obstacle index. */
int world_mesh_world(const world_db *w, world_mesh *m, char *err, size_t errlen);

void world_mesh_free(world_mesh *m);

#endif
