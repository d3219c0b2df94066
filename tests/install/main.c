/*
 * main.c - a program built outside the source tree against the installed
 * package (tests/install/run.sh): loads a world through world.h, builds a
 * simulated PMC board for its first robot through pmc_sim.h, and prints
 * what they give.
 *
 *   consumer [WORLD]   (default: hall.yaml from MARIE_PATH or the data folder)
 */
#include <stdio.h>

#include "pmc_sim.h"
#include "world.h"

int main(int argc, char **argv)
{
    char path[WORLD_PATH_MAX], err[8192];
    if (argc > 2) {
        fprintf(stderr, "usage: consumer [WORLD]\n");
        return 2;
    }
    if (argc == 2)
        snprintf(path, sizeof path, "%s", argv[1]);
    else if (world_find_data("hall.yaml", path, sizeof path, err, sizeof err)) {
        fprintf(stderr, "consumer: %s\n", err);
        return 2;
    }
    world_db w;
    if (world_load(path, &w, err, sizeof err)) {
        fprintf(stderr, "consumer: %s\n", err);
        return 2;
    }
    printf("world %s: %d robots, %d robot types, %d obstacles\n", w.name, w.nrobots, w.ntypes,
           w.nobstacles);
    if (w.nrobots < 1) {
        fprintf(stderr, "consumer: %s has no robot\n", path);
        world_free(&w);
        return 2;
    }

    /* The board of the first robot, with its type's clock and DAC. */
    const world_robot_type *t = &w.types[w.robots[0].type];
    pmc_sim_def def = pmc_sim_default_def();
    def.clock_hz = t->pmc.clock_hz;
    def.dac_bits = t->pmc.dac_bits;
    if (pmc_sim_check_def(&def, err, sizeof err)) {
        fprintf(stderr, "consumer: robot type %s: %s\n", t->name, err);
        world_free(&w);
        return 2;
    }
    pmc_board *b = pmc_sim_create(&def, NULL);
    if (!b) {
        fprintf(stderr, "consumer: no board\n");
        world_free(&w);
        return 3;
    }
    printf("robot %s: type %s, pmc sample period %.0f us\n", w.robots[0].name, t->name,
           pmc_sample_period(b) * 1e6);
    pmc_sim_destroy(b);
    world_free(&w);

    /* Not having one is no error here: a program linked statically and
       kept outside a prefix has none (then MARIE_PATH finds the world). */
    char dir[WORLD_PATH_MAX];
    if (world_data_dir(dir, sizeof dir, err, sizeof err))
        printf("%s\n", err);
    else
        printf("data folder %s\n", dir);
    return 0;
}
