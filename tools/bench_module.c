/*
 * bench_module.c - marie-bench-module, the module `marie bench` serves for
 * serve_roundtrip_us (bench_serve.c): over the C client, it answers every
 * tick at once with an empty reply.
 */
#include <stdio.h>

#include "marie_client.h"

int main(void)
{
    char err[512];
    mc_client *c;
    if (mc_connect(NULL, &c, err, sizeof err)) {
        fprintf(stderr, "marie-bench-module: %s\n", err);
        return 1;
    }
    int rc;
    while ((rc = mc_wait_tick(c, err, sizeof err)) == 1)
        if (mc_reply(c, NULL, err, sizeof err))
            break;
    if (rc < 0)
        fprintf(stderr, "marie-bench-module: %s\n", err);
    mc_close(c);
    return rc < 0 ? 1 : 0;
}
