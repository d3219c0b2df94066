/*
 * reading_priv.h - one sensor reading in words or as JSON, as `marie sense`
 * prints it; `marie repl`'s `read` prints with the same functions, so that
 * the two give the same characters for the same reading.
 */
#ifndef MARIE_TOOLS_READING_H
#define MARIE_TOOLS_READING_H

#include <stdbool.h>
#include <stdio.h>

#include "sensors.h"
#include "world.h"

/*
 * One reading in words, on one line (the laser's beams on a second):
 * ROBOT/SENSOR (KIND) at x, y, z, yaw: what it reports. sensor is the
 * sensor's name (a type's or one mounted at run time); a surface touched is
 * named from w (an obstacle, a robot, or "floor").
 */
void reading_print_text(FILE *f, const world_db *w, const char *sensor, const sensors_reading *r);

/*
 * Readings as one JSON array, an object per line (sensors_reading_json(),
 * echo trains included): "[", then each object on a line of its own, the
 * lines joined with ",", then "]". 0, or -1 when out of memory.
 */
int reading_print_json(FILE *f, const sensors_sim *ss, int n, const sensors_reading *const *r);

#endif
