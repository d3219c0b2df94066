/*
 * vcart_snapshot.c - the virtual cart's state saved and put back, for
 * branching a simulated run. The cart is plain data but for its board and
 * its callback, so a snapshot is the whole struct vcart, and a restore copies
 * it over the cart but for those, which stay the cart's own. (A member that
 * points at something else would need the same care here.)
 */
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>

#include "vcart_priv.h"

struct vcart_snapshot {
    vcart cart; /* its board and callback cleared */
};

vcart_snapshot *vcart_save(const vcart *vc)
{
    assert(vc);
    vcart_snapshot *s = malloc(sizeof *s);
    if (!s)
        return NULL;
    s->cart = *vc;
    s->cart.board = NULL;
    s->cart.cb = NULL;
    s->cart.cb_ctx = NULL;
    return s;
}

int vcart_restore(vcart *vc, const vcart_snapshot *snap, char *err, size_t errlen)
{
    assert(vc && snap);
    const vcart *c = &snap->cart;
    /* The board's ramps and the streaming were worked out for its sample. */
    const double sample = pmc_sample_period(vc->board);
    if (sample != c->sample) {
        snprintf(err, errlen, "vcart snapshot: of a cart on a board sampling every %g s, "
                 "this cart's board samples every %g s", c->sample, sample);
        return VCART_E_INVALID;
    }
    for (int i = 0; i < VCART_AXES; i++) {
        int32_t ticks;
        if (pmc_read_position(vc->board, c->def.axis[i], &ticks) != PMC_OK) {
            snprintf(err, errlen, "vcart snapshot: its %s is PMC axis %d, which this "
                     "cart's board does not have", vcart_axis_names[i], c->def.axis[i]);
            return VCART_E_INVALID;
        }
    }
    pmc_board *board = vc->board;
    vcart_callback cb = vc->cb;
    void *cb_ctx = vc->cb_ctx;
    *vc = *c;
    vc->board = board;
    vc->cb = cb;
    vc->cb_ctx = cb_ctx;
    return VCART_OK;
}

void vcart_snapshot_free(vcart_snapshot *snap)
{
    free(snap);
}
