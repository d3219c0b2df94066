/*
 * sonar.c - the ultrasonic receiver: what a transducer reports of a ping.
 *
 * The tracers leave, for each receiver, the exact specular and direct
 * arrivals (sonar_image.c) and the diffuse energy on a grid of time bins
 * half a burst wide (sonar_trace.c), both kept in the call's pool
 * (sonar_pool.c). Merged in order of time,
 * arrivals closer than one burst (16 cycles) overlap and form one echo;
 * their energies add (the phases of different paths are unrelated at this
 * scale). The receiver's envelope is the energy of the arrivals within the
 * last burst length; an echo is detected when the envelope crosses the
 * threshold, and the first echo detected gives the range c t / 2.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "rng_priv.h"
#include "sonar_priv.h"

static int by_time(const void *pa, const void *pb)
{
    const sonar_contrib *a = pa, *b = pb;
    if (a->t != b->t)
        return a->t < b->t ? -1 : 1;
    return (a->order > b->order) - (a->order < b->order);
}

/* No reading: what a transducer reports when it could not ping at all. */
static void silent(sensors_reading *out)
{
    out->range = NAN;
    out->nechoes = 0;
    out->threshold = NAN;
}

/* One arrival of the merged list: time, amplitude (and its square) and where
   its path is kept. */
typedef struct arrival {
    double t, a, a2;
    const sonar_contrib *path;
} arrival;

static bool block_clean(const sonar_bins *b, int blk)
{
    return b->clean[blk >> 6] >> (blk & 63) & 1;
}

/* Specular arrivals (sorted) and diffuse bins, merged in order of time. */
static arrival *merge(sonar_work *w, int irx, int *count)
{
    sonar_contribs *cs = &w->rx[irx];
    const sonar_bins *b = &w->bins[irx];
    if (cs->n > 1)
        qsort(cs->v, (size_t)cs->n, sizeof *cs->v, by_time);
    int nb = b->bin && b->hi >= b->lo ? b->hi - b->lo + 1 : 0;
    arrival *v = sensors_sonar_alloc(w, sizeof *v * (size_t)(cs->n + nb + 1));
    if (!v) {
        *count = 0;
        return NULL;
    }
    /* A bin never touched holds nothing: its block was never cleared. */
    static const sonar_bin empty[SONAR_BIN_BLOCK];
    const int blo = nb > 0 ? b->lo / SONAR_BIN_BLOCK : 0;
    const int bhi = nb > 0 ? b->hi / SONAR_BIN_BLOCK : -1;
    /* A bin without a return centred in it takes the path of the one before. */
    const sonar_contrib *path = NULL;
    for (int blk = blo; blk <= bhi && !path; blk++) {
        if (!block_clean(b, blk))
            continue;
        int k0 = blk * SONAR_BIN_BLOCK, k1 = k0 + SONAR_BIN_BLOCK - 1;
        k0 = k0 > b->lo ? k0 : b->lo;
        k1 = k1 < b->hi ? k1 : b->hi;
        for (int k = k0; k <= k1 && !path; k++)
            if (b->bin[k].who > 0)
                path = &b->paths.v[b->bin[k].who - 1];
    }
    int n = 0, i = 0;
    double rate = 0.0;
    const double xr0 = w->x[irx].listen0, width = b->width;
    for (int blk = blo; blk <= bhi; blk++) {
        const int base = blk * SONAR_BIN_BLOCK;
        const sonar_bin *bins = &b->bin[base];
        if (!block_clean(b, blk)) {
            /* Nothing spread over it either: the whole block is silent. */
            if (!(rate > 0.0))
                continue;
            bins = empty;
        }
        int k0 = base > b->lo ? base : b->lo;
        int k1 = base + SONAR_BIN_BLOCK - 1 < b->hi ? base + SONAR_BIN_BLOCK - 1 : b->hi;
        for (int k = k0; k <= k1; k++) {
            const sonar_bin *bn = &bins[k - base];
            rate += bn->rate;
            if (bn->who > 0)
                path = &b->paths.v[bn->who - 1];
            /* Whole-bin shares of spread returns sit at the bin's middle. */
            double whole = rate > 0.0 ? rate : 0.0;
            double e = bn->energy + whole;
            if (!(e > 0.0))
                continue;
            double t = (bn->tsum + whole * (xr0 + (k + 0.5) * width)) / e;
            for (; i < cs->n && cs->v[i].t <= t; i++)
                v[n++] = (arrival){cs->v[i].t, cs->v[i].a, cs->v[i].a * cs->v[i].a, &cs->v[i]};
            double a = sqrt(e);
            v[n++] = (arrival){t, a, a * a, path};
        }
    }
    for (; i < cs->n; i++)
        v[n++] = (arrival){cs->v[i].t, cs->v[i].a, cs->v[i].a * cs->v[i].a, &cs->v[i]};
    *count = n;
    return v;
}

/* Turns receiver irx's arrivals into its echo train and reading. */
static void receive(sonar_work *w, int irx, uint64_t *rng, sensors_reading *out,
                    int max_echoes)
{
    const sonar_xdcr *xr = &w->x[irx];
    const world_sonar_def *d = xr->tx->def;
    /* The threshold of this ping: one draw, always, so that streams stay in step. */
    double thr_db = xr->thr_db + d->threshold_noise * sensors_rng_gauss(rng);
    double thr = pow(10.0, thr_db / 20.0);
    out->threshold = thr;
    out->range = NAN;
    out->nechoes = 0;
    int keep = out->echoes && max_echoes > 0 ? max_echoes : 0;
    const double floor_ratio = pow(10.0, -SONAR_FLOOR_DB / 20.0);
    int n;
    arrival *v = merge(w, irx, &n);
    const double res = xr->resolution, thr2 = thr * thr;
    int i = 0;
    while (i < n) {
        double energy = 0.0, peak = 0.0, cross = NAN;
        int lo = i, strongest = i, j = i;
        /* One echo: arrivals chained less than a burst apart. */
        do {
            energy += v[j].a2;
            while (v[j].t - v[lo].t >= res) {
                energy -= v[lo].a2;
                lo++;
            }
            peak = energy > peak ? energy : peak;
            if (isnan(cross) && energy >= thr2)
                cross = v[j].t;
            if (v[j].a > v[strongest].a)
                strongest = j;
            j++;
        } while (j < n && v[j].t - v[j - 1].t < res);
        double t = (isnan(cross) ? v[i].t : cross) + d->tof_noise * sensors_rng_gauss(rng);
        double range = xr->c * t / 2.0;
        if (!isnan(cross) && isnan(out->range))
            out->range = range;
        /* The train lists what stands out of the noise: down to the floor. */
        if (out->nechoes < keep && sqrt(peak) >= thr * floor_ratio) {
            const sonar_contrib *c = v[strongest].path;
            sensors_echo *e = &out->echoes[out->nechoes++];
            e->t = t;
            e->range = range;
            e->amplitude = sqrt(peak);
            e->transmitter = w->x[c->tx].tx->sensor;
            e->tx_robot = w->x[c->tx].tx->robot;
            e->npath = c->npath;
            memcpy(e->path_obstacle, c->path_obstacle, sizeof e->path_obstacle);
            memcpy(e->path_robot, c->path_robot, sizeof e->path_robot);
        }
        i = j;
    }
}

/* The receivers that listen, packed for the diffuse returns. */
static void make_ears(sonar_work *w, const bool *hear)
{
    w->nears = 0;
    for (int i = 0; i < w->ntx; i++) {
        if (!hear[i])
            continue;
        const sonar_xdcr *x = &w->x[i];
        sonar_ear *e = &w->ears[w->nears++];
        memcpy(e->pos, x->tx->pos, sizeof e->pos);
        memcpy(e->axis, x->axis, sizeof e->axis);
        e->ka = x->ka;
        e->listen0 = x->listen0;
        e->listen1 = x->listen1;
        e->budget = x->cull_budget;
        e->floor2 = x->floor_amp * x->floor_amp;
        e->inv_width = w->bins[i].inv_width;
        e->nbins = w->bins[i].n;
        e->irx = i;
        e->robot = x->tx->robot;
        e->bins = &w->bins[i];
    }
    /* A ball around them all, centred on the first: the hits every one of
       them would hear too late are dropped at once (sonar_trace.c). */
    memset(w->ears_c, 0, sizeof w->ears_c);
    w->ears_r = 0.0;
    w->ears_late = 0.0;
    if (w->nears > 0)
        memcpy(w->ears_c, w->ears[0].pos, sizeof w->ears_c);
    for (int k = 0; k < w->nears; k++) {
        double r = sonar_dist(w->ears_c, w->ears[k].pos);
        w->ears_r = r > w->ears_r ? r : w->ears_r;
        w->ears_late = w->ears[k].listen1 > w->ears_late ? w->ears[k].listen1 : w->ears_late;
    }
}

/* The ping shared by sensors_sonar_ping and sensors_sonar_fire. */
static void fire(const sensors_scene *s, const sensors_sonar_tx *tx, int ntx,
                 const bool *listen, uint64_t *const *rng, sensors_reading *const *out,
                 int max_echoes, sensors_sonar_trace *trace)
{
    sonar_work w = {.scene = s, .ntx = ntx, .trace = trace, .nbox = -1};
    size_t n = (size_t)ntx;
    /* One block for the whole call, as a ping of the defaults needs it: some
       20 KB of time bins per receiver, 1 KB per transducer, the bundle's
       scratch; it grows if that is short. */
    size_t nlisten = 0;
    for (int i = 0; i < ntx; i++)
        nlisten += listen[i];
    sensors_sonar_reserve(&w, 32768 + n * 1024 + nlisten * 20480);
    bool *ok = sensors_sonar_zalloc(&w, n * sizeof *ok), *hear = sensors_sonar_zalloc(&w, n * sizeof *hear);
    w.x = sensors_sonar_zalloc(&w, n * sizeof *w.x);
    w.ears = sensors_sonar_zalloc(&w, n * sizeof *w.ears);
    w.seq = sensors_sonar_zalloc(&w, n * sizeof *w.seq);
    w.nseq = sensors_sonar_zalloc(&w, n * sizeof *w.nseq);
    w.capseq = sensors_sonar_zalloc(&w, n * sizeof *w.capseq);
    w.seqhash = sensors_sonar_zalloc(&w, n * sizeof *w.seqhash);
    w.hashcap = sensors_sonar_zalloc(&w, n * sizeof *w.hashcap);
    w.rx = sensors_sonar_zalloc(&w, n * sizeof *w.rx);
    w.bins = sensors_sonar_zalloc(&w, n * sizeof *w.bins);
    if (!ok || !hear || !w.x || !w.ears || !w.seq || !w.nseq || !w.capseq || !w.seqhash ||
        !w.hashcap || !w.rx || !w.bins) {
        for (int i = 0; i < ntx; i++)
            if (listen[i])
                silent(out[i]);
        goto done;
    }
    for (int i = 0; i < SONAR_BUCKETS; i++)
        w.bucket[i] = -1;
    /* What is followed depends on every transducer of the ping, listening or
       not, so that a receiver hears the same whoever else is computed. */
    w.floor_amp = INFINITY;
    w.lmax = 0.0;
    bool anyone = false;
    const sonar_xdcr *like = NULL;
    for (int i = 0; i < ntx; i++) {
        sonar_xdcr *x = &w.x[i];
        ok[i] = sensors_sonar_resolve(&tx[i], like, x);
        if (!ok[i])
            continue;
        if (like && like->thr_db == x->thr_db &&
            like->tx->def->threshold_noise == tx[i].def->threshold_noise) {
            x->floor_amp = like->floor_amp;
            x->cull_budget = like->cull_budget;
        } else {
            double db = x->thr_db - SONAR_FLOOR_DB - 3.0 * tx[i].def->threshold_noise;
            x->floor_amp = pow(10.0, db / 20.0);
            x->cull_budget = x->floor_amp * x->floor_amp / 3.0;
        }
        like = x;
        w.floor_amp = fmin(w.floor_amp, x->floor_amp);
        w.lmax = fmax(w.lmax, x->listen1 * x->c);
        hear[i] = listen[i] && sensors_sonar_bins(&w, i);
        anyone |= hear[i];
    }
    w.listen = hear;
    make_ears(&w, hear);
    for (int i = 0; i < ntx && anyone; i++)
        if (ok[i])
            sensors_sonar_trace_bundle(&w, i);
    for (int i = 0; i < ntx && anyone; i++)
        if (ok[i])
            sensors_sonar_trace_specular(&w, i);
    for (int r = 0; r < ntx; r++) {
        if (!listen[r])
            continue;
        if (hear[r] && !w.oom)
            receive(&w, r, rng[r], out[r], max_echoes);
        else
            silent(out[r]); /* no reading rather than a partial one */
    }
done:
    sensors_sonar_release(&w);
}

void sensors_sonar_ping(const sensors_scene *s, const sensors_sonar_tx *tx, int ntx, int rx,
                        uint64_t *rng, sensors_reading *out, int max_echoes)
{
    if (!s || !tx || ntx < 1 || rx < 0 || rx >= ntx || !rng || !out) {
        if (out)
            silent(out);
        return;
    }
    bool *listen = calloc((size_t)ntx, sizeof *listen);
    uint64_t **rngs = calloc((size_t)ntx, sizeof *rngs);
    sensors_reading **outs = calloc((size_t)ntx, sizeof *outs);
    if (listen && rngs && outs) {
        listen[rx] = true;
        rngs[rx] = rng;
        outs[rx] = out;
        fire(s, tx, ntx, listen, rngs, outs, max_echoes, NULL);
    } else {
        silent(out);
    }
    free(listen);
    free(rngs);
    free(outs);
}

void sensors_sonar_fire(const sensors_scene *s, const sensors_sonar_tx *tx, int ntx,
                        uint64_t *const *rng, sensors_reading *const *out, int max_echoes,
                        sensors_sonar_trace *trace)
{
    if (!s || !tx || ntx < 1 || !rng || !out)
        return;
    bool *listen = calloc((size_t)ntx, sizeof *listen);
    if (!listen) {
        for (int i = 0; i < ntx; i++)
            if (out[i])
                silent(out[i]);
        return;
    }
    for (int i = 0; i < ntx; i++)
        listen[i] = out[i] != NULL && rng[i] != NULL;
    fire(s, tx, ntx, listen, rng, out, max_echoes, trace);
    free(listen);
}
