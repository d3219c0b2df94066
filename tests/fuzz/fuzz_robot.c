/* fuzz_robot.c - robot-type files: world_robot_type_load() (chassis, motors, board, sensors). */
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
    world_robot_type t;
    int rc = world_robot_type_load(fuzz_file(data, size), &t, err, sizeof err);
    fuzz_check(rc, err, "world_robot_type_load");
    if (!rc)
        world_robot_type_free(&t);
    return 0;
}
