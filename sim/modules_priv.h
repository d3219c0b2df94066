/*
 * modules_priv.h - the scenario's `modules:` (scenario_modules.c), private
 * to sim/: what the scenario loader (scenario.c) calls.
 */
#ifndef MARIE_SIM_MODULES_PRIV_H
#define MARIE_SIM_MODULES_PRIV_H

#include "sim.h"
#include "yaml_doc.h"

/* Reads `modules:` (node n) into sc->modules. 0, or -1 with the error in c. */
int sim_scenario_parse_modules(yaml_doc *c, const yaml_node *n, sim_scenario *sc);

/* Frees what it allocated. */
void sim_scenario_free_modules(sim_scenario *sc);

#endif
