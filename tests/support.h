/*
 * support.h - worlds the test suites build in code.
 */
#ifndef MARIE_TESTS_SUPPORT_H
#define MARIE_TESTS_SUPPORT_H

#include <stdbool.h>

#include "world.h"

/*
 * A flat floor from min to max of one material with the given tyre friction,
 * one MARIE cart (the built-in robot type, no sensors) named "cart" at the
 * origin heading +x, and, if wall, a wall 0.3 m thick and 1 m high whose face
 * is at x = 1.0 m (0.2 m ahead of the cart's front bumper), y -2..2 m.
 */
void test_flat_world(world_db *w, const char *name, double friction, world_vec2 min,
                     world_vec2 max, bool wall);

#endif
