/*
 * fuzz_world.c - world files: world_load() (materials, floor, obstacles,
 * robots and the robot types they name, placement checks), then the mesh
 * builder of physics, sensors and rendering over what it accepted.
 */
#include <stdio.h>

#include "fuzz_priv.h"
#include "world.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[2048] = "";
    world_db w;
    int rc = world_load(fuzz_file(data, size), &w, err, sizeof err);
    fuzz_check(rc, err, "world_load");
    if (rc)
        return 0;
    world_mesh m;
    err[0] = '\0';
    rc = world_mesh_world(&w, &m, err, sizeof err);
    fuzz_check(rc, err, "world_mesh_world");
    if (!rc)
        world_mesh_free(&m);
    world_free(&w);
    return 0;
}
