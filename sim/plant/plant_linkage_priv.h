/*
 * plant_linkage_priv.h - the steering trapezoid in the plane (robot frame): two
 * kingpins, a steering arm on each knuckle and the tie rod between the arms'
 * ball joints: the right knuckle's angle and rate from the left one's.
 */
#ifndef MARIE_PLANT_LINKAGE_PRIV_H
#define MARIE_PLANT_LINKAGE_PRIV_H

#include "world.h"

typedef struct plant_linkage {
    world_vec2 pin[2]; /* m, kingpin axes (0 left, 1 right), robot frame */
    world_vec2 arm[2]; /* m, kingpin to ball joint at zero steering */
    double rod;      /* m, tie-rod length between the ball joints */
} plant_linkage;

/* The linkage of a chassis: arms pointing back, inclined inward by the arm angle. */
plant_linkage plant_linkage_of(const world_chassis_def *c);

/*
 * The right knuckle's angle (rad, + turns left) for a left knuckle angle, on
 * the branch that passes through zero. Returns 0, or -1 where the linkage
 * cannot close.
 */
int plant_linkage_right(const plant_linkage *k, double left, double *right);

/*
 * The trapezoid's ratio d(right)/d(left) at a pair of angles on it. The tie
 * rod keeps its length, so both ball joints move alike along it:
 * w_left (arm_left x rod) = w_right (arm_right x rod), z components.
 */
double plant_linkage_ratio(const plant_linkage *k, double left, double right);

/*
 * How far the left knuckle can turn (rad, magnitude) in the direction of
 * sign (+1 left, -1 right) before the linkage reaches its dead point (tie
 * rod and right arm in line), searched up to pi/2.
 */
double plant_linkage_reach(const plant_linkage *k, int sign);

#endif
