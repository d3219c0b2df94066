/*
 * pmc_snapshot.c - the simulated board's state saved and put back: every
 * register of every chip and the sample count. A board is plain data, so a
 * snapshot is a copy of it without the io seam, which belongs to the board
 * it is restored into.
 */
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pmc_chip_priv.h"

struct pmc_sim_snapshot {
    pmc_sim_def def;          /* what the board must be for the state to fit */
    uint64_t samples;
    pmc_axis axis[PMC_AXES];
};

pmc_sim_snapshot *pmc_sim_save(const pmc_board *b)
{
    assert(b);
    pmc_sim_snapshot *s = malloc(sizeof *s);
    if (!s)
        return NULL;
    s->def = b->def;
    s->samples = b->samples;
    memcpy(s->axis, b->axis, sizeof s->axis);
    return s;
}

static bool same_def(const pmc_sim_def *a, const pmc_sim_def *b)
{
    if (a->clock_hz != b->clock_hz || a->nominal_clock_hz != b->nominal_clock_hz ||
        a->dac_bits != b->dac_bits || a->axes != b->axes)
        return false;
    for (int i = 0; i < PMC_AXES; i++)
        if (a->index_period[i] != b->index_period[i])
            return false;
    return true;
}

/* "3 axes, clock 8e+06 Hz, 12-bit DAC, index periods 32000 32000 120000 0". */
static void describe(const pmc_sim_def *d, char *out, size_t n)
{
    snprintf(out, n, "%d axes, clock %g Hz, %d-bit DAC, index periods %ld %ld %ld %ld",
             d->axes, d->clock_hz, d->dac_bits, (long)d->index_period[0],
             (long)d->index_period[1], (long)d->index_period[2], (long)d->index_period[3]);
}

int pmc_sim_restore(pmc_board *b, const pmc_sim_snapshot *snap, char *err, size_t errlen)
{
    assert(b && snap);
    if (!same_def(&b->def, &snap->def)) {
        char saved[128], here[128];
        describe(&snap->def, saved, sizeof saved);
        describe(&b->def, here, sizeof here);
        snprintf(err, errlen, "PMC snapshot: of a board of %s, this board has %s", saved,
                 here);
        return -1;
    }
    b->samples = snap->samples;
    memcpy(b->axis, snap->axis, sizeof b->axis);
    return 0;
}

void pmc_sim_snapshot_free(pmc_sim_snapshot *snap)
{
    free(snap);
}
