/*
 * cmd_sense.c - `marie sense WORLD [--place NAME=x,y,yaw_deg]... [--seed N]
 * [--json]`: ASSIM's stand-alone mode. Places robots by hand, samples every
 * sensor of every robot once at t = 0 and prints the readings.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sensors.h"
#include "cmd_priv.h"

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

static void print_num(double v, const char *unit)
{
    if (isfinite(v))
        printf("%.6g %s", v, unit);
    else
        printf("none");
}

/* One reading in words, on one line (the laser's beams on a second). */
static void print_text(const world_db *w, const sensors_scene *scene, const sensors_reading *r)
{
    const world_robot_type *t = &w->types[w->robots[r->robot].type];
    printf("%s/%s (%s) at x %.6g m, y %.6g m, z %.6g m, yaw %.6g rad: ",
           w->robots[r->robot].name, t->sensors[r->sensor].name, world_sensor_kind_name(r->kind),
           r->mount[0], r->mount[1], r->mount[2], r->mount[3]);
    switch (r->kind) {
    case WORLD_SENSOR_IDEAL:
        printf("range ");
        print_num(r->range, "m");
        printf("\n");
        break;
    case WORLD_SENSOR_SONAR:
        printf("range ");
        print_num(r->range, "m");
        printf(", %d echo%s\n", r->nechoes, r->nechoes == 1 ? "" : "es");
        break;
    case WORLD_SENSOR_LASER: {
        int nret = 0, nearest = -1;
        for (int i = 0; i < r->nbeams; i++)
            if (isfinite(r->ranges[i])) {
                nret++;
                if (nearest < 0 || r->ranges[i] < r->ranges[nearest])
                    nearest = i;
            }
        printf("%d beams, %d returns", r->nbeams, nret);
        if (nearest >= 0)
            printf(", nearest %.6g m at %.6g rad", r->ranges[nearest], r->angles[nearest]);
        printf("\n  ranges (m, - for no return):");
        for (int i = 0; i < r->nbeams; i++)
            isfinite(r->ranges[i]) ? printf(" %.4g", r->ranges[i]) : printf(" -");
        printf("\n");
        break;
    }
    case WORLD_SENSOR_COLLISION:
        if (!r->contact)
            printf("no contact\n");
        else if (r->contact_obstacle >= 0 || r->contact_robot >= 0)
            printf("contact with %s\n",
                   sensors_surface_name(scene, r->contact_obstacle, r->contact_robot));
        else
            printf("contact\n");
        break;
    case WORLD_SENSOR_GRIDLINE:
        if (r->on_line)
            printf("on line %d of family %d, offset %.6g m", r->line, r->line_family, r->offset);
        else
            printf("no line");
        printf(", %d crossing%s\n", r->crossings, r->crossings == 1 ? "" : "s");
        break;
    case WORLD_SENSOR_TRANSPONDER:
        if (r->found)
            printf("transponder %d at x %.6g m, y %.6g m (robot frame)\n", r->id, r->rel_x,
                   r->rel_y);
        else
            printf("no transponder in range\n");
        break;
    default:
        printf("\n");
        break;
    }
}

/* Prints every reading as one JSON array. 0, or 3 when out of memory. */
static int print_json(const world_db *w, const sensors_sim *ss)
{
    size_t cap = 0;
    char *buf = NULL;
    printf("[");
    bool first = true;
    for (int r = 0; r < w->nrobots; r++) {
        for (int j = 0; j < w->types[w->robots[r].type].nsensors; j++) {
            const sensors_reading *rd = sensors_get(ss, r, j);
            if (sensors_reading_json_grow(ss, rd, true, &buf, &cap) < 0) {
                free(buf);
                return 3;
            }
            printf("%s\n%s", first ? "" : ",", buf);
            first = false;
        }
    }
    printf("\n]\n");
    free(buf);
    return 0;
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
    if (json) {
        rc = print_json(&w, ss);
        if (rc)
            fprintf(stderr, "marie sense: out of memory writing JSON\n");
    } else {
        for (int r = 0; r < w.nrobots; r++)
            for (int j = 0; j < w.types[w.robots[r].type].nsensors; j++)
                print_text(&w, scene, sensors_get(ss, r, j));
    }
    sensors_sim_destroy(ss);
    sensors_scene_destroy(scene);
    world_free(&w);
    return rc;
}
