/*
 * fuzz_scenario.c - scenario files: sim_scenario_load(), then what `marie
 * run` checks next without running anything: the plugins' files, and the
 * scenario bound to two worlds loaded once (the hall of worlds/demo.yaml,
 * with two MARIE carts, and the one-cart world of the run fixtures). The
 * world a scenario names is not loaded: fuzz_world covers world files.
 */
#include <stdio.h>

#include "fuzz_priv.h"
#include "sim.h"

static world_db worlds[2];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    static const char *const paths[2] = {MARIE_SOURCE_DIR "/worlds/hall.yaml",
                                         MARIE_SOURCE_DIR "/tests/fixtures/run_world.yaml"};
    char err[2048];
    for (int i = 0; i < 2; i++)
        if (world_load(paths[i], &worlds[i], err, sizeof err))
            fuzz_fail("the worlds to bind to", err);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[2048] = "";
    sim_scenario sc;
    int rc = sim_scenario_load(fuzz_file(data, size), &sc, err, sizeof err);
    fuzz_check(rc, err, "sim_scenario_load");
    if (rc)
        return 0;
    err[0] = '\0';
    fuzz_check(sim_scenario_check_plugins(&sc, err, sizeof err), err,
               "sim_scenario_check_plugins");
    for (int i = 0; i < 2; i++) {
        err[0] = '\0';
        fuzz_check(sim_scenario_bind(&sc, &worlds[i], err, sizeof err), err, "sim_scenario_bind");
    }
    sim_scenario_free(&sc);
    return 0;
}
