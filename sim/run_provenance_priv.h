/*
 * run_provenance_priv.h - what summary.json records of where a run came
 * from (run_provenance.c), for run.c.
 */
#ifndef MARIE_SIM_RUN_PROVENANCE_PRIV_H
#define MARIE_SIM_RUN_PROVENANCE_PRIV_H

#include <jansson.h>

#include "sim.h"

/*
 * The `provenance` object of summary.json: marie's version, the seed, the
 * overrides, the scenario they resolved to, the command that reruns the
 * run, and the SHA-256 of each input file (the scenario, the world, its
 * robot types, the controller plugins). NULL when out of memory.
 */
json_t *sim_run_provenance(const sim_scenario *sc, const world_db *w, const sim_run_def *def);

#endif
