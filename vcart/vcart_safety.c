/*
 * vcart_safety.c - the guards: following error, bumpers, and the reset of the
 * exceptions they latch.
 */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vcart_priv.h"

/* Latches the following-error exception if any axis strayed from its set-point. */
int vcart_check_following(vcart *vc, double t, const int32_t enc[VCART_AXES], char *err,
                          size_t errlen)
{
    if (vc->exceptions & VCART_EXC_FOLLOWING)
        return 0;
    char what[VCART_DETAIL_MAX] = "";
    int axis = -1;
    for (int i = 0; i < 2 && axis < 0; i++) {
        const double actual = vcart_wheel_travel(vc, i, enc[i]), e = vc->cur.wheel[i] - actual;
        if (fabs(e) > vc->def.following_error) {
            axis = i;
            snprintf(what, sizeof what, "%s: commanded %.4f m of wheel travel, actual "
                     "%.4f m: following error %.4f m exceeds the limit %.4f m",
                     vcart_axis_names[i], vc->cur.wheel[i], actual, e, vc->def.following_error);
        }
    }
    if (axis < 0) {
        const double want = vcart_knuckle_of(vc, vc->cur.steer);
        const double actual = vcart_knuckle_of(vc, enc[VCART_AXIS_STEER]);
        if (fabs(want - actual) > vc->def.steer_following_error) {
            axis = VCART_AXIS_STEER;
            snprintf(what, sizeof what, "steering: commanded knuckle angle %.4f rad, "
                     "actual %.4f rad: following error %.4f rad exceeds the limit %.4f rad",
                     want, actual, want - actual, vc->def.steer_following_error);
        }
    }
    for (int i = 0; i < VCART_AXES && axis < 0; i++) {
        uint8_t st;
        int rc = pmc_read_status(vc->board, vc->def.axis[i], &st);
        if (rc)
            return vcart_driver_error(vc, i, "reading the status", rc, err, errlen);
        if (st & PMC_ST_POSITION_ERROR) {
            axis = i;
            snprintf(what, sizeof what, "%s: the PMC reports an excessive position error "
                     "(its limit is %d ticks)", vcart_axis_names[i],
                     (int)vc->def.board_error_limit);
        }
    }
    if (axis < 0)
        return 0;
    vc->exceptions |= VCART_EXC_FOLLOWING;
    int rc = vcart_halt(vc, enc, err, errlen);
    vcart_emit(vc, VCART_EV_FOLLOWING_ERROR, t, -1, axis, "%s; stopped, motion blocked "
               "until reset", what);
    return rc;
}

int vcart_set_bumpers(vcart *vc, double t, unsigned mask, char *err, size_t errlen)
{
    assert(vc);
    if (mask & ~(unsigned)VCART_EXC_BUMPERS || !isfinite(t)) {
        snprintf(err, errlen, "bumper input 0x%x at t = %g s: only bits 0-3 (front, rear, "
                 "left, right) exist and the time must be finite", mask, t);
        return VCART_E_INVALID;
    }
    /* A zone already latched holds the cart from that side: its flicker
       against the obstacle is no news. */
    const unsigned rising = mask & ~vc->bumpers & ~vc->exceptions;
    vc->bumpers = mask;
    if (!rising)
        return VCART_OK;
    int32_t enc[VCART_AXES];
    int rc = vcart_read_encoders(vc, enc, err, errlen);
    if (rc)
        return rc;
    vcart_dead_reckon(vc, t, enc);
    rc = vcart_halt(vc, enc, err, errlen);
    static const char *const blocked[VCART_ZONES] = {
        "forward motion", "reverse motion", "turning left", "turning right"};
    for (int z = 0; z < VCART_ZONES; z++)
        if (rising >> z & 1u) {
            vc->exceptions |= 1u << z;
            vcart_emit(vc, VCART_EV_BUMPER, t, z, -1, "%s bumper contact at x %.4f m, "
                       "y %.4f m (dead-reckoned): stopped; %s blocked until reset",
                       vcart_zone_names[z], vc->est.x, vc->est.y, blocked[z]);
        }
    return rc;
}

int vcart_reset(vcart *vc, unsigned which, char *err, size_t errlen)
{
    assert(vc);
    if (which & ~(unsigned)VCART_EXC_ALL) {
        snprintf(err, errlen, "reset of exceptions 0x%x: only VCART_EXC_* bits (0x%x) exist",
                 which, (unsigned)VCART_EXC_ALL);
        return VCART_E_INVALID;
    }
    if (which & vc->exceptions & VCART_EXC_FOLLOWING)
        for (int i = 0; i < VCART_AXES; i++) {
            int rc = pmc_reset_status(vc->board, vc->def.axis[i], PMC_ST_POSITION_ERROR);
            if (rc)
                return vcart_driver_error(vc, i, "clearing the status", rc, err, errlen);
        }
    const unsigned still = which & vc->bumpers & VCART_EXC_BUMPERS;
    vc->exceptions &= ~(which & ~still);
    if (still) {
        char names[64] = "";
        for (int z = 0; z < VCART_ZONES; z++)
            if (still >> z & 1u) {
                size_t n = strlen(names);
                snprintf(names + n, sizeof names - n, "%s%s", n ? " and " : "",
                         vcart_zone_names[z]);
            }
        snprintf(err, errlen, "%s bumper still in contact: its exception stays latched "
                 "until the cart has moved away; move it away (motion away from a pressed "
                 "bumper is allowed), then reset again", names);
        return VCART_E_STILL;
    }
    return VCART_OK;
}

