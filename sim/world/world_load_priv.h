/*
 * world_load_priv.h - the parts of the world loader split across files.
 */
#ifndef MARIE_WORLD_LOAD_PRIV_H
#define MARIE_WORLD_LOAD_PRIV_H

#include "world.h"
#include "yaml_doc.h"

/*
 * Reads the "sensors" list and the "sonar_ring" shorthand of a robot-type
 * document into t (appending to its sensors). 0, or -1 with the error in doc.
 */
int world_load_sensors(yaml_doc *doc, const yaml_node *root, world_robot_type *t);

/* Reads a polygon: at least 3 [x, y] pairs, each coordinate within
   +-max_abs m, simple; returns it counter-clockwise. */
int world_yaml_polygon(yaml_doc *doc, const yaml_node *n, const char *field, double max_abs,
                       world_polygon *out);

/*
 * world_find_data() for the loader: on failure, looked holds the places
 * tried, "MARIE_PATH (A, B) or the data folder (C)", for a longer message.
 */
int world_search_data(const char *name, char *out, size_t outlen, char *looked, size_t lookedlen);

#endif
