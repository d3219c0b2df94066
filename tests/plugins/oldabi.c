/*
 * oldabi.c - a controller plugin built for another plugin ABI than this
 * sim.h's: test_run expects it refused before its init runs (init fails
 * loudly if it is called).
 */
#include <stdio.h>

#include "sim.h"

int marie_controller_abi = SIM_PLUGIN_ABI + 1;

int marie_controller_init(const sim_plugin_info *info, void **ctx, char *err, size_t errlen)
{
    (void)info;
    (void)ctx;
    snprintf(err, errlen, "init of a plugin of the wrong ABI was called");
    return -1;
}

int marie_controller_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                          size_t errlen)
{
    (void)ctx;
    (void)s;
    (void)in;
    (void)err;
    (void)errlen;
    return 0;
}
