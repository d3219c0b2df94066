/*
 * cmd_check.c - `marie check WORLD`: loads and validates a world file and
 * every robot type it names, builds its obstacle mesh, prints a summary.
 */
#include <stdio.h>
#include <string.h>

#include "world.h"
#include "cmd_priv.h"

static void check_usage(FILE *f)
{
    fprintf(f, "usage: marie check [--quiet] WORLD\n\n"
               "Loads the world file WORLD and every robot type it names, validates them\n"
               "and builds the obstacle mesh. Prints a summary: materials, obstacles,\n"
               "triangles, robot types with their sensors, and robots.\n\n"
               "  --quiet   print nothing on success\n"
               "  --help    show this help\n\n"
               "Exit status: 0 valid, 2 invalid world or bad usage (the message on stderr\n"
               "reads FILE:LINE:COL: what is wrong).\n");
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
    for (int i = 0; i < w->ntypes; i++)
        print_type(&w->types[i]);
    printf("robots: %d\n", w->nrobots);
    for (int i = 0; i < w->nrobots; i++) {
        const world_robot *r = &w->robots[i];
        nsensors += w->types[r->type].nsensors;
        printf("  %s: type %s at x %g m, y %g m, yaw %.6g rad\n", r->name,
               w->types[r->type].name, r->x, r->y, r->yaw);
    }
    printf("sensors: %d on all robots\n", nsensors);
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
            fprintf(stderr, "marie check: one world file only ('%s' and '%s')\n", path, argv[i]);
            return 2;
        } else {
            path = argv[i];
        }
    }
    if (!path) {
        check_usage(stderr);
        return 2;
    }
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
    if (!quiet)
        print_summary(&w, &m);
    world_mesh_free(&m);
    world_free(&w);
    return 0;
}
