/*
 * sonar_pool.c - the memory of one call to the ultrasonic model and what the
 * tracers leave at each receiver: its specular and direct arrivals, and the
 * diffuse energy on its grid of time bins.
 *
 * The bottom of the model: sonar_trace.c and sonar_image.c put arrivals
 * here, sonar.c makes the pool and the bins and reads them back; nothing
 * here calls any of them.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "sonar_priv.h"

/* --- the pool -------------------------------------------------------------- */

struct sonar_chunk {
    sonar_chunk *next;
    size_t cap, used; /* bytes of data */
    max_align_t data[];
};

bool sensors_sonar_reserve(sonar_work *w, size_t n)
{
    size_t cap = w->mem ? 2 * w->mem->cap : 0;
    cap = cap > n ? cap : n;
    sonar_chunk *c = malloc(sizeof *c + cap);
    if (!c) {
        w->oom = true;
        return false;
    }
    c->next = w->mem;
    c->cap = cap;
    c->used = 0;
    w->mem = c;
    return true;
}

void *sensors_sonar_alloc(sonar_work *w, size_t n)
{
    const size_t a = sizeof(max_align_t);
    n = (n + a - 1) / a * a;
    if ((!w->mem || w->mem->cap - w->mem->used < n) && !sensors_sonar_reserve(w, n))
        return NULL;
    void *p = (char *)w->mem->data + w->mem->used;
    w->mem->used += n;
    return p;
}

void *sensors_sonar_zalloc(sonar_work *w, size_t n)
{
    void *p = sensors_sonar_alloc(w, n);
    if (p)
        memset(p, 0, n);
    return p;
}

bool sensors_sonar_grow(sonar_work *w, void *v, int *cap, int need, size_t size, int first)
{
    if (need < *cap)
        return true;
    int c = *cap ? 2 * *cap : first;
    while (c <= need)
        c *= 2;
    void *old, *nv = sensors_sonar_alloc(w, size * (size_t)c);
    if (!nv)
        return false;
    /* v points at the array's pointer, of whatever type: copied as bytes. */
    memcpy(&old, v, sizeof old);
    if (*cap > 0)
        memcpy(nv, old, size * (size_t)*cap);
    memcpy(v, &nv, sizeof nv);
    *cap = c;
    return true;
}

void sensors_sonar_release(sonar_work *w)
{
    while (w->mem) {
        sonar_chunk *next = w->mem->next;
        free(w->mem);
        w->mem = next;
    }
}

/* --- arrivals at the receivers ---------------------------------------------------------------- */

void sensors_sonar_add(sonar_work *w, int irx, const sonar_contrib *c)
{
    sonar_contribs *cs = &w->rx[irx];
    if (!sensors_sonar_grow(w, &cs->v, &cs->cap, cs->n, sizeof *cs->v, 32))
        return;
    cs->v[cs->n] = *c;
    cs->v[cs->n].order = cs->n;
    cs->n++;
}

bool sensors_sonar_bins(sonar_work *w, int irx)
{
    sonar_bins *b = &w->bins[irx];
    if (b->bin)
        return true;
    const sonar_xdcr *xr = &w->x[irx];
    b->width = SONAR_BIN_FRACTION * xr->resolution;
    b->inv_width = 1.0 / b->width;
    b->n = (int)ceil((xr->listen1 - xr->listen0) / b->width) + 1;
    int blocks = b->n / SONAR_BIN_BLOCK + 1; /* over the n + 1 bins */
    b->bin = sensors_sonar_alloc(w, sizeof *b->bin * ((size_t)b->n + 1));
    b->clean = sensors_sonar_zalloc(w, sizeof *b->clean * (size_t)(blocks / 64 + 1));
    if (!b->bin || !b->clean)
        return false;
    b->lo = b->n;
    b->hi = -1;
    return true;
}

/* Keeps a copy of c's path for the bin it is the strongest in; -1 if out of memory. */
static int keep_path(sonar_work *w, sonar_bins *b, const sonar_contrib *c)
{
    sonar_contribs *ps = &b->paths;
    if (!sensors_sonar_grow(w, &ps->v, &ps->cap, ps->n, sizeof *ps->v, 64))
        return -1;
    ps->v[ps->n] = *c;
    return ps->n++;
}

/* Energy e at mean time tm into bin bn. */
static void bin_put(sonar_bin *bn, double e, double tm)
{
    bn->energy += e;
    bn->tsum += e * tm;
}

void sensors_sonar_add_diffuse(sonar_work *w, int irx, const sonar_contrib *c, double spread)
{
    sonar_bins *b = &w->bins[irx];
    if (!b->bin)
        return;
    const sonar_xdcr *xr = &w->x[irx];
    /* A grazing footprint is cut at a few bursts: its estimate fails there. */
    double cap = SONAR_SPREAD_MAX * xr->resolution;
    double span = spread < cap ? spread : cap;
    double t0 = c->t - span / 2.0, t1 = c->t + span / 2.0;
    double x0 = (t0 - xr->listen0) / b->width, x1 = (t1 - xr->listen0) / b->width;
    double last = (double)(b->n - 1);
    x0 = x0 < 0.0 ? 0.0 : x0 > last ? last : x0;
    x1 = x1 < x0 ? x0 : x1 > last ? last : x1;
    int i0 = (int)x0, i1 = (int)x1;
    b->lo = i0 < b->lo ? i0 : b->lo;
    b->hi = i1 > b->hi ? i1 : b->hi;
    double e = c->a * c->a;
    /* The strongest return centred in a bin names the bin's path. */
    sonar_bin *bc = sonar_bin_at(b, (int)(0.5 * (x0 + x1)));
    if (e > bc->best) {
        int who = keep_path(w, b, c);
        if (who < 0)
            return;
        bc->best = e;
        bc->who = who + 1;
    }
    if (i0 == i1) {
        bin_put(sonar_bin_at(b, i0), e, c->t);
        return;
    }
    /* Spread evenly: the two end bins in part, whole bins between as a rate. */
    double per_bin = e / (x1 - x0);
    bin_put(sonar_bin_at(b, i0), per_bin * (i0 + 1 - x0),
            xr->listen0 + b->width * 0.5 * (x0 + i0 + 1));
    bin_put(sonar_bin_at(b, i1), per_bin * (x1 - i1), xr->listen0 + b->width * 0.5 * (i1 + x1));
    sonar_bin_at(b, i0 + 1)->rate += per_bin;
    sonar_bin_at(b, i1)->rate -= per_bin;
}
