/*
 * cmd_check.c - `marie check FILE`: a world file (loaded and validated with
 * every robot type it names, its obstacle mesh built, a summary printed) or
 * a scenario, told apart by its top-level `world:` key (checked against its
 * world, and every controller plugin it would load listed, none loaded).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim.h"
#include "world.h"
#include "cmd_priv.h"

static void check_usage(FILE *f)
{
    fprintf(f, "usage: marie check [--quiet] WORLD|SCENARIO\n\n"
               "Loads the world file WORLD and every robot type it names, validates them\n"
               "and builds the obstacle mesh. Prints a summary: materials, obstacles,\n"
               "triangles, robot types with their sensors, and robots.\n\n"
               "A file with a top-level 'world:' key is a scenario: it is loaded and\n"
               "checked against its world (which is checked as above), every controller\n"
               "plugin it names must be a readable file (none is loaded), and the summary\n"
               "lists each plugin that `marie run` would load, with its robot, rate,\n"
               "latency and resolved path: their code runs with your rights.\n\n"
               "  --quiet   print nothing on success\n"
               "  --help    show this help\n\n"
               "Exit status: 0 valid, 2 invalid world or scenario, a missing plugin, or bad\n"
               "usage (the message on stderr reads FILE:LINE:COL: what is wrong).\n");
}

/* One line per robot type: its file and how many sensors of each kind. */
static void print_type(const world_robot_type *t)
{
    int count[WORLD_SENSOR_KINDS] = {0};
    for (int i = 0; i < t->nsensors; i++)
        if ((int)t->sensors[i].kind >= 0 && t->sensors[i].kind < WORLD_SENSOR_KINDS)
            count[t->sensors[i].kind]++;
    printf("  %s (%s): %d sensor%s", t->name, t->path[0] ? t->path : "built-in", t->nsensors,
           t->nsensors == 1 ? "" : "s");
    const char *sep = ": ";
    for (int k = 0; k < WORLD_SENSOR_KINDS; k++)
        if (count[k]) {
            printf("%s%d %s", sep, count[k], world_sensor_kind_name((world_sensor_kind)k));
            sep = ", ";
        }
    printf("\n");
}

/*
 * Where a type's control model (what its virtual cart believes) differs
 * from its plant: each field on a line of its own, or one line saying they
 * agree. A deliberate mismatch is a study; one left over from an edited
 * copy of a type file is a mistake that nothing else would point out.
 */
static void print_model_vs_plant(const world_robot_type *t, double steer_offset,
                                 double clock_scale)
{
    const world_control_model_def *c = &t->model;
    const world_chassis_def *p = &t->chassis;
    const struct {
        const char *name, *unit;
        double model, plant, scale;
    } f[] = {
        {"wheelbase", "m", c->wheelbase, p->wheelbase, 1},
        {"rear_track", "m", c->rear_track, p->rear_track, 1},
        {"kingpin_track", "m", c->kingpin_track, p->kingpin_track, 1},
        {"wheel_radius (left rear)", "m", c->wheel_radius, p->rear_left_wheel_radius, 1},
        {"wheel_radius (right rear)", "m", c->wheel_radius, p->rear_right_wheel_radius, 1},
        {"steer_arm_length", "m", c->steer_arm_length, p->steer_arm_length, 1},
        {"steer_arm_angle", "deg", c->steer_arm_angle, p->steer_arm_angle, 1 / WORLD_DEG},
        {"drive_gear_ratio", "", c->drive_gear_ratio, t->drive_motor.gear_ratio, 1},
        {"steer_gear_ratio", "", c->steer_gear_ratio, t->steer_motor.gear_ratio, 1},
        {"drive_encoder_ticks", "counts/turn", c->drive_encoder_ticks,
         t->drive_motor.encoder_ticks, 1},
        {"steer_encoder_ticks", "counts/turn", c->steer_encoder_ticks,
         t->steer_motor.encoder_ticks, 1},
    };
    int n = 0;
    for (size_t i = 0; i < sizeof f / sizeof f[0] + 2; i++) {
        /* Then what a scenario's plant adds: a steering zeroed off straight,
           the board's crystal off its clock. */
        if (i == sizeof f / sizeof f[0]) {
            if (!(steer_offset != 0 && isfinite(steer_offset)))
                continue;
            if (!n++)
                printf("    control model differs from the plant:\n");
            printf("      steer_offset: model 0 deg, plant %.6g deg\n", steer_offset / WORLD_DEG);
            continue;
        }
        if (i == sizeof f / sizeof f[0] + 1) {
            if (!(clock_scale > 0 && clock_scale != 1))
                continue;
            if (!n++)
                printf("    control model differs from the plant:\n");
            printf("      pmc clock: model %.6g Hz, plant %.6g Hz\n", t->pmc.clock_hz,
                   t->pmc.clock_hz * clock_scale);
            continue;
        }
        if (f[i].model == f[i].plant)
            continue;
        if (!n++)
            printf("    control model differs from the plant:\n");
        printf("      %s: model %.6g%s%s, plant %.6g%s%s\n", f[i].name, f[i].model * f[i].scale,
               f[i].unit[0] ? " " : "", f[i].unit, f[i].plant * f[i].scale,
               f[i].unit[0] ? " " : "", f[i].unit);
    }
    if (!n)
        printf("    control model: as the plant\n");
}

static void print_summary(const world_db *w, const world_mesh *m)
{
    const world_floor *f = &w->floor;
    printf("world: %s (%s)\n", w->name, w->path);
    printf("floor: %g m x %g m, material %s, %d region%s, grid %s, %d transponder%s\n",
           f->max.x - f->min.x, f->max.y - f->min.y, w->materials[f->material].name,
           f->nregions, f->nregions == 1 ? "" : "s", f->grid.enabled ? "on" : "off",
           f->ntransponders, f->ntransponders == 1 ? "" : "s");
    printf("materials: %d (", w->nmaterials);
    for (int i = 0; i < w->nmaterials; i++)
        printf("%s%s", i ? ", " : "", w->materials[i].name);
    printf(")\n");
    printf("obstacles: %d\n", w->nobstacles);
    printf("triangles: %d\n", m->ntris);
    printf("robot types: %d\n", w->ntypes);
    int nsensors = 0;
    for (int i = 0; i < w->ntypes; i++) {
        print_type(&w->types[i]);
        print_model_vs_plant(&w->types[i], 0, 1);
    }
    printf("robots: %d\n", w->nrobots);
    for (int i = 0; i < w->nrobots; i++) {
        const world_robot *r = &w->robots[i];
        nsensors += w->types[r->type].nsensors;
        printf("  %s: type %s at x %g m, y %g m, yaw %.6g rad\n", r->name,
               w->types[r->type].name, r->x, r->y, r->yaw);
    }
    printf("sensors: %d on all robots\n", nsensors);
}

static const char *trigger_word(sim_trigger on)
{
    return on == SIM_ON_TIME ? "at" : on == SIM_ON_AFTER ? "after" : "on";
}

static void print_scenario(const sim_scenario *sc, const world_db *w)
{
    printf("scenario: %s\n", sc->path);
    printf("world: %s (%s)\n", w->name, w->path);
    printf("duration: %g s, seed %llu, physics %g Hz, log %g Hz, frames %s\n", sc->duration,
           (unsigned long long)sc->seed, sc->physics_rate, sc->log_rate,
           sc->frames.enabled ? sc->frames.view : "none");
    printf("robots: %d in the scenario, %d in the world\n", sc->nrobots, w->nrobots);
    int nplugins = 0;
    for (int i = 0; i < sc->nrobots; i++) {
        const sim_robot_script *r = &sc->robots[i];
        int count[3] = {0};
        for (int k = 0; k < r->ncommands; k++)
            count[r->commands[k].on == SIM_ON_TIME ? 0 : r->commands[k].on == SIM_ON_AFTER ? 2
                                                                                          : 1]++;
        printf("  %s: %d script step%s (%d %s, %d %s, %d %s), %d controller plugin%s\n",
               r->name, r->ncommands, r->ncommands == 1 ? "" : "s", count[0],
               trigger_word(SIM_ON_TIME), count[1], trigger_word(SIM_ON_BUMPER), count[2],
               trigger_word(SIM_ON_AFTER), r->nplugins, r->nplugins == 1 ? "" : "s");
        nplugins += r->nplugins;
        /* Its type's plant with the scenario's overrides, against the model. */
        world_robot_type t = w->types[w->robots[r->robot].type];
        const plant_override *o = &r->plant;
        const struct {
            double *field, value;
        } ov[] = {
            {&t.chassis.rear_left_wheel_radius, o->rear_left_wheel_radius},
            {&t.chassis.rear_right_wheel_radius, o->rear_right_wheel_radius},
            {&t.chassis.front_wheel_radius, o->front_wheel_radius},
            {&t.chassis.wheelbase, o->wheelbase},
            {&t.chassis.rear_track, o->rear_track},
            {&t.chassis.kingpin_track, o->kingpin_track},
            {&t.chassis.steer_arm_length, o->steer_arm_length},
            {&t.chassis.steer_arm_angle, o->steer_arm_angle},
        };
        for (size_t k = 0; k < sizeof ov / sizeof ov[0]; k++)
            if (!isnan(ov[k].value))
                *ov[k].field = ov[k].value;
        if (!isnan(o->drive_encoder_ticks))
            t.drive_motor.encoder_ticks = (int)o->drive_encoder_ticks;
        if (!isnan(o->steer_encoder_ticks))
            t.steer_motor.encoder_ticks = (int)o->steer_encoder_ticks;
        print_model_vs_plant(&t, o->steer_offset, r->pmc_clock_scale);
    }
    if (!sc->nfaults)
        printf("faults: none\n");
    else
        printf("faults: %d (docs/faults.md)\n", sc->nfaults);
    for (int k = 0; k < sc->nfaults; k++) {
        const sim_fault_def *f = &sc->faults[k];
        char until[64] = "for ever";
        if (f->until < 1e300)
            snprintf(until, sizeof until, "until %g s", f->until);
        printf("  %s: %s on %s of robot %s, from %g s %s\n", f->name,
               sim_fault_kind_name(f->kind), f->target, f->robot_name, f->at, until);
    }
    if (!nplugins) {
        printf("plugins: none\n");
        return;
    }
    printf("plugins: %d, loaded by marie run, their code running with your rights "
           "(marie run --no-plugins refuses them)\n", nplugins);
    for (int i = 0; i < sc->nrobots; i++)
        for (int k = 0; k < sc->robots[i].nplugins; k++) {
            const sim_plugin_entry *e = &sc->robots[i].plugins[k];
            printf("  robot %s: rate %g Hz, latency %g s, phase %g s%s, %d arg%s: %s\n",
                   sc->robots[i].name, e->rate, e->latency, e->phase,
                   e->truth ? ", reads the truth" : "", e->args.n, e->args.n == 1 ? "" : "s",
                   e->path);
        }
}

/* `marie check SCENARIO`: load, the world, bind, the plugins' files. */
static int check_scenario(const char *path, int quiet)
{
    char err[2048];
    sim_scenario sc;
    if (sim_scenario_load(path, &sc, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    world_db w = {0};
    world_mesh m = {0};
    int rc = 2;
    if (sim_scenario_load_world(&sc, &w, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        sim_scenario_free(&sc);
        return 2;
    }
    if (world_mesh_world(&w, &m, err, sizeof err) || sim_scenario_bind(&sc, &w, err, sizeof err) ||
        sim_scenario_check_plugins(&sc, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
    } else {
        if (!quiet) {
            print_scenario(&sc, &w);
            cmd_print_modules(&sc, &w);
        }
        rc = 0;
    }
    world_mesh_free(&m);
    world_free(&w);
    sim_scenario_free(&sc);
    return rc;
}

int cmd_check(int argc, char **argv)
{
    const char *path = NULL;
    int quiet = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            check_usage(stdout);
            return 0;
        }
        if (!strcmp(argv[i], "--quiet") || !strcmp(argv[i], "-q")) {
            quiet = 1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "marie check: unknown option '%s'\n", argv[i]);
            check_usage(stderr);
            return 2;
        } else if (path) {
            fprintf(stderr, "marie check: one file only ('%s' and '%s')\n", path, argv[i]);
            return 2;
        } else {
            path = argv[i];
        }
    }
    if (!path) {
        check_usage(stderr);
        return 2;
    }
    if (cmd_is_scenario(path))
        return check_scenario(path, quiet);
    char err[2048];
    world_db w;
    if (world_load(path, &w, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    world_mesh m;
    if (world_mesh_world(&w, &m, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        world_free(&w);
        return 2;
    }
    /* Each robot as the plant and its virtual cart will take it. */
    if (sim_world_check(&w, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        world_mesh_free(&m);
        world_free(&w);
        return 2;
    }
    if (!quiet)
        print_summary(&w, &m);
    world_mesh_free(&m);
    world_free(&w);
    return 0;
}
