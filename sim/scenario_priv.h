/*
 * scenario_priv.h - what the scenario loader (scenario.c) shares with its
 * overrides (scenario_set.c) and its parts (scenario_modules.c): reading a
 * tree already loaded, a number within its range.
 */
#ifndef MARIE_SIM_SCENARIO_PRIV_H
#define MARIE_SIM_SCENARIO_PRIV_H

#include "sim.h"
#include "yaml_doc.h"

/*
 * Reads the scenario of doc's tree (loaded from path, overrides applied)
 * into out. 0, or -1 with the located message in doc's error buffer.
 */
int sim_scenario_from_doc(yaml_doc *doc, const char *path, sim_scenario *out);

/* A finite number within [lo, hi] at n, field naming it in the message. 0 or -1. */
int sim_number_in(yaml_doc *c, const yaml_node *n, const char *field, double lo, double hi,
                  double *out);

#endif
