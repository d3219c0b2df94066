/*
 * cmd_sense.c - `marie sense WORLD [--place NAME=x,y,yaw_deg]... [--seed N]
 * [--json]`: ASSIM's stand-alone mode. Places robots by hand, samples every
 * sensor of every robot once at t = 0 and prints the readings.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sensors.h"
#include "cmd_priv.h"
#include "reading_priv.h"

static void sense_usage(FILE *f)
{
    fprintf(f,
            "usage: marie sense WORLD [--place NAME=x,y,yaw_deg]... [--seed N] [--json]\n\n"
            "Places the robots of WORLD (at their world poses, or where --place puts\n"
            "them: x and y in m, yaw in degrees), samples every sensor of every robot\n"
            "once at t = 0 and prints what each reports. Output is in SI units with\n"
            "angles in radians.\n\n"
            "  --place NAME=x,y,yaw_deg  put robot NAME there (repeatable)\n"
            "  --seed N                  seed of the sensor noise (default 1)\n"
            "  --json                    one JSON array, an object per sensor\n"
            "  --help                    show this help\n\n"
            "Exit status: 0 success, 2 bad world, bad usage or a robot placed off the\n"
            "floor, inside an obstacle or on another robot, 3 runtime failure.\n");
}

/* Prints every reading, in words or as one JSON array. 0, or 3 when out of memory. */
static int print_readings(const world_db *w, const sensors_sim *ss, bool json)
{
    int n = 0;
    for (int r = 0; r < w->nrobots; r++)
        n += w->types[w->robots[r].type].nsensors;
    const sensors_reading **all = malloc(sizeof *all * (size_t)(n > 0 ? n : 1));
    if (!all)
        return 3;
    n = 0;
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        for (int j = 0; j < t->nsensors; j++) {
            all[n] = sensors_get(ss, r, j);
            if (!json)
                reading_print_text(stdout, w, t->sensors[j].name, all[n]);
            n++;
        }
    }
    int rc = json && reading_print_json(stdout, ss, n, all) ? 3 : 0;
    free(all);
    return rc;
}

int cmd_sense(int argc, char **argv)
{
    const char *path = NULL;
    bool json = false;
    uint64_t seed = 1;
    int nplace = 0;
    const char **places = calloc((size_t)argc, sizeof *places);
    if (!places) {
        fprintf(stderr, "marie sense: out of memory\n");
        return 3;
    }
    int rc = 0;
    for (int i = 1; i < argc && !rc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            sense_usage(stdout);
            free(places);
            return 0;
        } else if (!strcmp(argv[i], "--json")) {
            json = true;
        } else if (!strcmp(argv[i], "--place") && i + 1 < argc) {
            places[nplace++] = argv[++i];
        } else if (!strncmp(argv[i], "--place=", 8)) {
            places[nplace++] = argv[i] + 8;
        } else if (!strcmp(argv[i], "--seed") && i + 1 < argc) {
            char *end;
            errno = 0;
            seed = strtoull(argv[++i], &end, 0);
            if (*end || errno || argv[i][0] == '-') {
                fprintf(stderr, "marie sense: --seed takes a whole number >= 0, got '%s'\n",
                        argv[i]);
                rc = 2;
            }
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "marie sense: unknown or incomplete option '%s'\n", argv[i]);
            rc = 2;
        } else if (!path) {
            path = argv[i];
        } else {
            fprintf(stderr, "marie sense: one world only ('%s' and '%s')\n", path, argv[i]);
            rc = 2;
        }
    }
    if (!rc && !path) {
        sense_usage(stderr);
        rc = 2;
    }
    if (rc) {
        free(places);
        return rc;
    }

    world_db w;
    char err[1024];
    if (world_load(path, &w, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        free(places);
        return 2;
    }
    for (int i = 0; i < nplace && !rc; i++)
        rc = cmd_place("sense", &w, places[i]);
    free(places);
    if (!rc)
        rc = cmd_check_placement("sense", &w);
    if (rc) {
        world_free(&w);
        return rc;
    }

    sensors_scene *scene = sensors_scene_create(&w, err, sizeof err);
    sensors_sim *ss = scene ? sensors_sim_create(&w, scene, seed, err, sizeof err) : NULL;
    if (!ss) {
        fprintf(stderr, "marie sense: %s\n", err);
        sensors_scene_destroy(scene);
        world_free(&w);
        return 3;
    }
    sensors_sample_all(ss, 0.0);
    rc = print_readings(&w, ss, json);
    if (rc)
        fprintf(stderr, "marie sense: out of memory\n");
    sensors_sim_destroy(ss);
    sensors_scene_destroy(scene);
    world_free(&w);
    return rc;
}
