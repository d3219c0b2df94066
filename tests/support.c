/* support.c - worlds the test suites build in code (support.h). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "support.h"

void test_flat_world(world_db *w, const char *name, double friction, world_vec2 min,
                     world_vec2 max, bool wall)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "%s", name);
    w->nmaterials = 1;
    w->materials = calloc(1, sizeof *w->materials);
    assert_non_null(w->materials);
    w->materials[0] = (world_material){.name = "concrete", .sound_reflectivity = 0.9,
                                     .sound_roughness = 0.1, .light_reflectivity = 0.5,
                                     .friction = friction, .color = {0.5f, 0.5f, 0.5f}};
    w->floor.min = min;
    w->floor.max = max;
    w->floor.material = 0;
    if (wall) {
        w->nobstacles = 1;
        w->obstacles = calloc(1, sizeof *w->obstacles);
        assert_non_null(w->obstacles);
        world_obstacle *o = &w->obstacles[0];
        snprintf(o->name, sizeof o->name, "wall");
        o->shape.n = 4;
        o->shape.v = malloc(4 * sizeof *o->shape.v);
        assert_non_null(o->shape.v);
        const world_vec2 v[4] = {{1.0, -2.0}, {1.3, -2.0}, {1.3, 2.0}, {1.0, 2.0}};
        memcpy(o->shape.v, v, sizeof v);
        o->z_bottom = 0.0;
        o->z_top = 1.0;
        o->material = 0;
    }
    w->ntypes = 1;
    w->types = calloc(1, sizeof *w->types);
    assert_non_null(w->types);
    world_robot_type_default(&w->types[0]);
    w->nrobots = 1;
    w->robots = calloc(1, sizeof *w->robots);
    assert_non_null(w->robots);
    snprintf(w->robots[0].name, sizeof w->robots[0].name, "cart");
}
