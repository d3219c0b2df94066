/*
 * drive_module.c - a module for tests/test_serve.c, over the C client:
 * at its first tick it commands a straight bicycle segment; once its
 * dead-reckoned x reaches --stop-at it commands a smooth stop; at tick
 * --die-at it kills itself (SIGKILL, as `kill -9` does); at tick --hang-at
 * it stops answering (and sleeps); at tick --bye-at it closes (bye); at
 * tick --log-pmc it subscribes to the board's registers and logs the left
 * drive's position (pmc_read_position()) with its dead-reckoned x.
 *
 * usage: drive_module [--speed M/S] [--length M] [--stop-at M]
 *                     [--stop-accel M/S2] [--die-at SEQ] [--hang-at SEQ]
 *                     [--bye-at SEQ] [--log-pmc SEQ]
 */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "marie_client.h"

int main(int argc, char **argv)
{
    double speed = 0.5, length = 10, stop_at = INFINITY, stop_accel = 0.5;
    long long die_at = -1, hang_at = -1, bye_at = -1, log_pmc = -1;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--speed"))
            speed = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--length"))
            length = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--stop-at"))
            stop_at = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--stop-accel"))
            stop_accel = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--die-at"))
            die_at = atoll(argv[i + 1]);
        else if (!strcmp(argv[i], "--hang-at"))
            hang_at = atoll(argv[i + 1]);
        else if (!strcmp(argv[i], "--bye-at"))
            bye_at = atoll(argv[i + 1]);
        else if (!strcmp(argv[i], "--log-pmc"))
            log_pmc = atoll(argv[i + 1]);
        else {
            fprintf(stderr, "drive_module: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    char err[512];
    mc_client *c;
    mc_options o = mc_default_options();
    if (log_pmc >= 0)
        o.subscribe |= MC_SUB_PMC;
    if (mc_connect(&o, &c, err, sizeof err)) {
        fprintf(stderr, "drive_module: %s\n", err);
        return 1;
    }
    vcart *vc = mc_vcart(c);
    int rc, stopped = 0;
    while ((rc = mc_wait_tick(c, err, sizeof err)) == 1) {
        if (mc_seq(c) == die_at)
            raise(SIGKILL);
        if (mc_seq(c) == hang_at)
            for (;;)
                pause();
        if (mc_seq(c) == bye_at) {
            mc_close(c);
            return 0;
        }
        vcart_pose p;
        vcart_estimate(vc, &p);
        if (mc_seq(c) == 0) {
            vcart_bicycle_segment seg = {.length = length, .velocity = speed, .acceleration = 0.5};
            if (vcart_bicycle(vc, &seg, err, sizeof err) < 0)
                fprintf(stderr, "drive_module: %s\n", err);
        } else if (!stopped && p.x >= stop_at) {
            stopped = 1;
            if (vcart_stop(vc, stop_accel, err, sizeof err) < 0)
                fprintf(stderr, "drive_module: %s\n", err);
        }
        char line[160] = "";
        if (mc_seq(c) == log_pmc) {
            int32_t ticks = 0;
            int rc = pmc_read_position(mc_pmc(c), 0, &ticks);
            snprintf(line, sizeof line, "pmc %d: axis 0 at %ld ticks, x %.6f m", rc, (long)ticks,
                     p.x);
        }
        if (mc_reply(c, line[0] ? line : NULL, err, sizeof err)) {
            fprintf(stderr, "drive_module: %s\n", err);
            break;
        }
    }
    if (rc < 0)
        fprintf(stderr, "drive_module: %s\n", err);
    else
        fprintf(stderr, "drive_module: end %s at %.3f s\n", mc_end_reason(c), mc_end_time(c));
    mc_close(c);
    return rc < 0 ? 1 : 0;
}
