/*
 * vcart_drive.c - creation and the control cycle: read the encoders, dead-
 * reckon, check the following error, advance the segment one period and load
 * the set-points.
 */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vcart_priv.h"

/* The commanded state one period after `cur`. */
static void advance(vcart *vc)
{
    vcart_ref n = vc->cur;
    n.v = n.a = 0.0;
    if (vc->active) {
        const double t0 = vc->ncycle * vc->period, t1 = (vc->ncycle + 1) * vc->period;
        double s0, s1, v, a, k;
        vcart_plan_eval(&vc->plan, t0, &s0, &v, &a, &k);
        vcart_plan_eval(&vc->plan, t1, &s1, &n.v, &n.a, &n.k);
        const double ds = s1 - s0, dth = vcart_plan_heading(&vc->plan, t0, t1);
        const double half = 0.5 * vc->def.rear_track;
        n.wheel[0] += ds - half * dth;
        n.wheel[1] += ds + half * dth;
        const double chord = vcart_model_chord(ds, dth), mid = n.th + 0.5 * dth;
        n.x += chord * cos(mid);
        n.y += chord * sin(mid);
        n.th += dth;
        n.steer = vcart_steer_ticks(vc, n.k);
    }
    vc->next = n;
}

int vcart_cycle(vcart *vc, double t, char *err, size_t errlen)
{
    assert(vc);
    if (!isfinite(t) || (vc->started && !(t > vc->t_last))) {
        snprintf(err, errlen, "control cycle at t = %g s: the time must be finite and later "
                 "than the last cycle's (%g s)", t, vc->t_last);
        return VCART_E_INVALID;
    }
    int32_t enc[VCART_AXES];
    int rc = vcart_read_encoders(vc, enc, err, errlen);
    if (rc)
        return rc;
    vcart_dead_reckon(vc, t, enc);
    vc->t_last = t;
    vc->started = true;

    /* What was loaded last cycle is what the cart should be doing now. */
    vc->cur = vc->next;
    if (vc->active && !vc->pending)
        vc->ncycle++;
    rc = vcart_check_following(vc, t, enc, err, errlen);
    if (rc)
        return rc;
    if (vc->active && !vc->pending &&
        vc->ncycle * vc->period >= vcart_plan_duration(&vc->plan)) {
        vc->active = false;
        vcart_emit(vc, VCART_EV_SEGMENT_COMPLETE, t, -1, -1,
                   "segment complete: %.4f m of path; commanded pose x %.4f m, y %.4f m, "
                   "theta %.4f rad", vcart_plan_remaining(&vc->plan, 0.0), vc->cur.x,
                   vc->cur.y, vc->cur.th);
    }
    /* A segment given since the last cycle (or by a callback just now) starts
       from the state commanded for this instant. */
    if (vc->pending) {
        vc->pending = false;
        vc->ncycle = 0;
    }
    advance(vc);
    return vcart_stream(vc, err, errlen);
}

/* Largest rate of the driven knuckle per unit curvature rate, over the curvature range. */
static double knuckle_gain(const vcart *vc)
{
    double best = 0.0;
    const int n = 64;
    for (int i = 0; i < n; i++) {
        const double k0 = -vc->k_max + 2.0 * vc->k_max * i / n, h = 2.0 * vc->k_max / n;
        const double g = fabs(vcart_model_knuckle(&vc->def, k0 + h) -
                              vcart_model_knuckle(&vc->def, k0)) / h;
        best = fmax(best, g);
    }
    return best;
}

vcart *vcart_create(const vcart_def *def, pmc_board *board, char *err, size_t errlen)
{
    if (!def || !board) {
        snprintf(err, errlen, "vcart_create: %s missing",
                 def ? "the PMC board" : "the definition");
        return NULL;
    }
    if (vcart_check_def(def, err, errlen))
        return NULL;
    const double sample = pmc_sample_period(board);
    if (!(1.0 / def->control_rate >= 2.0 * sample)) {
        snprintf(err, errlen, "vcart_def.control_rate = %g Hz: at most %g Hz, half the "
                 "PMC's servo rate", def->control_rate, 0.5 / sample);
        return NULL;
    }
    vcart *vc = calloc(1, sizeof *vc);
    if (!vc) {
        snprintf(err, errlen, "vcart_create: out of memory");
        return NULL;
    }
    vc->def = *def;
    vc->board = board;
    vc->period = 1.0 / def->control_rate;
    vc->drive_ticks_per_m =
        def->drive_encoder_ticks * def->drive_gear_ratio / (2.0 * M_PI * def->wheel_radius);
    vc->steer_ticks_per_rad = def->steer_encoder_ticks * def->steer_gear_ratio / (2.0 * M_PI);
    vc->k_max = vcart_model_max_curvature(def);
    vc->krate_max = fmin(def->max_curvature_rate, def->max_steer_rate / def->wheelbase);

    /* Ramps of the board twice as steep as the steepest the segments ask for. */
    const double half = 0.5 * def->rear_track;
    const double wheel_acc = def->max_acceleration * (1.0 + vc->k_max * half) +
                             def->max_speed * vc->krate_max * half;
    const double floor_acc = pmc_acceleration_from_register(board, 16);
    vc->stream_acc[0] = vc->stream_acc[1] =
        fmax(floor_acc, 2.0 * wheel_acc * vc->drive_ticks_per_m);
    vc->stream_acc[2] = fmax(floor_acc, 2.0 * knuckle_gain(vc) * vc->krate_max *
                                            vc->steer_ticks_per_rad / vc->period);
    vc->stream_vmin = pmc_velocity_from_register(board, 1);
    vc->sample = sample;

    int rc = 0;
    for (int i = 0; i < VCART_AXES && def->configure_board && !rc; i++) {
        rc = pmc_set_filter(board, def->axis[i], &def->filter[i]);
        if (rc)
            vcart_driver_error(vc, i, "loading the PID filter", rc, err, errlen);
        else if (def->board_error_limit > 0 &&
                 (rc = pmc_set_position_error_limit(board, def->axis[i],
                                                    def->board_error_limit, true)))
            vcart_driver_error(vc, i, "setting the position error limit", rc, err, errlen);
    }
    /* Take the axes over where they stand, whatever ran on them before. */
    for (int i = 0; i < VCART_AXES && !rc; i++)
        if ((rc = pmc_stop(board, def->axis[i], PMC_STOP_ABRUPT)))
            vcart_driver_error(vc, i, "the abrupt stop", rc, err, errlen);
    int32_t enc[VCART_AXES];
    if (!rc)
        rc = vcart_read_encoders(vc, enc, err, errlen);
    if (!rc) {
        memcpy(vc->enc, enc, sizeof vc->enc);
        vc->wheel_origin[0] = enc[0];
        vc->wheel_origin[1] = enc[1];
        vcart_hold_here(vc, enc);
        rc = vcart_stream(vc, err, errlen);
    }
    if (rc) {
        free(vc);
        return NULL;
    }
    return vc;
}
