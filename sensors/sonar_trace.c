/*
 * sonar_trace.c - where the sound of a ping goes: the bundle of rays.
 *
 * Each transmitter's bundle is followed through specular bounces, and
 * serves two ends. At every surface a ray meets, the rough part of the
 * surface scatters the ray's share of the transmitted energy (Lambert) back
 * to each receiver that sees the point: that return goes straight into the
 * receiver's time bins. And the sequence of planes the ray met is kept as a
 * candidate specular path, which sonar_image.c then solves exactly.
 */
#include <math.h>
#include <string.h>

#include "sonar_priv.h"

void sensors_sonar_record(sonar_work *w, const double org[3], const double dir[3],
                          double tmax, int ignore, int kind, int itx, bool found, double len)
{
    sensors_sonar_trace *tr = w->trace;
    if (!tr)
        return;
    tr->cast++;
    if (!tr->rays || tr->n >= tr->cap)
        return;
    sensors_sonar_ray *r = &tr->rays[tr->n++];
    memcpy(r->org, org, sizeof r->org);
    memcpy(r->dir, dir, sizeof r->dir);
    r->tmax = tmax;
    r->len = found ? len : tmax;
    r->hit = found;
    r->ignore = ignore;
    r->kind = kind;
    r->tx = itx;
}

bool sensors_sonar_cast(sonar_work *w, const double org[3], const double dir[3],
                        double tmax, int ignore, int kind, int itx, sensors_hit *hit)
{
    bool found = sensors_cast(w->scene, org, dir, tmax, ignore, hit);
    sensors_sonar_record(w, org, dir, tmax, ignore, kind, itx, found, found ? hit->t : tmax);
    return found;
}

bool sensors_sonar_blocked(sonar_work *w, const double org[3], const double dir[3],
                           double tmax, int ignore, int itx)
{
    const sensors_scene *sc = w->scene;
    sensors_ctx ctx;
    sensors_scene_ctx(sc, ignore, false, &ctx);
    struct RTCRay ray = {
        .org_x = (float)org[0], .org_y = (float)org[1], .org_z = (float)org[2],
        .tnear = 0.0f,
        .dir_x = (float)dir[0], .dir_y = (float)dir[1], .dir_z = (float)dir[2],
        .time = 0.0f,
        .tfar = (float)tmax,
        .mask = sensors_scene_ray_mask(sc, ignore),
        .id = 0,
        .flags = 0,
    };
    rtcOccluded1(sc->top, &ctx.rtc, &ray);
    /* Embree sets tfar to -inf when something is in the way; the floor counts too. */
    bool blocked = ray.tfar < 0.0f || sensors_floor_t(org, dir) <= tmax;
    sensors_sonar_record(w, org, dir, tmax, ignore, SENSORS_SONAR_RAY_SHADOW, itx, blocked,
                         tmax);
    return blocked;
}

/* A bundle ray on its way. */
typedef struct ray_state {
    double org[3], dir[3];
    double len;    /* m travelled so far */
    double energy; /* share of the transmitted energy (on-axis intensity x sr) */
    double chain;  /* energy kept by the specular bounces so far */
    double width;  /* rad, angular width of the ray's tube: sqrt of its solid angle */
    int k;         /* surfaces met */
    int plane[SENSORS_MAX_PATH];
    bool alive;
} ray_state;

/* A surface met whose rough part scatters: what the receivers need of it. */
typedef struct scatter {
    double p[3], n[3]; /* the hit point and the normal facing the ray */
    double k2;         /* 4 E R rho / pi times the air over the way there, squared */
    double len;        /* m, the ray's way there */
    const ray_state *r;
} scatter;

/* The scratch of a bundle, made for the largest bundle of the call. */
struct sonar_legs {
    int cap;
    int *idx;            /* the ray of each leg being cast */
    int *todo;           /* the first legs that go to Embree */
    float *far;          /* and their reach as Embree takes it */
    sensors_hit *hits;
    bool *found;
    ray_state *rs;
    scatter *sc;
};

/* --- free space around a transmitter ----------------------------------- */

static double lo_hi(double v, double lo, double hi)
{
    return v < lo ? lo - v : v > hi ? v - hi : 0.0;
}

/* Boxes around every obstacle, and every robot's shape at its pose. */
static bool make_boxes(sonar_work *w)
{
    const sensors_scene *sc = w->scene;
    const world_db *wd = sc->w;
    size_t cap = (size_t)(wd->nobstacles + sc->nrobots) + 1;
    w->box = sensors_sonar_alloc(w, sizeof *w->box * cap);
    w->box_robot = sensors_sonar_alloc(w, sizeof *w->box_robot * cap);
    if (!w->box || !w->box_robot)
        return false;
    int k = 0;
    for (int i = 0; i < wd->nobstacles; i++) {
        const world_obstacle *o = &wd->obstacles[i];
        double *b = w->box[k];
        b[0] = b[1] = INFINITY;
        b[3] = b[4] = -INFINITY;
        for (int j = 0; j < o->shape.n; j++) {
            double x = o->shape.v[j].x, y = o->shape.v[j].y;
            b[0] = x < b[0] ? x : b[0];
            b[1] = y < b[1] ? y : b[1];
            b[3] = x > b[3] ? x : b[3];
            b[4] = y > b[4] ? y : b[4];
        }
        b[2] = o->z_bottom;
        b[5] = o->z_top;
        w->box_robot[k++] = -1;
    }
    for (int r = 0; r < sc->nrobots; r++) {
        if (!sc->inst[r])
            continue;
        const world_robot_type *t = &wd->types[wd->robots[r].type];
        double rho2 = 0.0;
        for (int j = 0; j < t->shape.n; j++) {
            double q = t->shape.v[j].x * t->shape.v[j].x + t->shape.v[j].y * t->shape.v[j].y;
            rho2 = q > rho2 ? q : rho2;
        }
        /* A square around the outline whatever its heading. */
        double rho = sqrt(rho2), *b = w->box[k];
        const double *ps = sc->pose[r];
        b[0] = ps[0] - rho;
        b[1] = ps[1] - rho;
        b[2] = t->shape_bottom;
        b[3] = ps[0] + rho;
        b[4] = ps[1] + rho;
        b[5] = t->shape_top;
        w->box_robot[k++] = r;
    }
    w->nbox = k;
    return true;
}

/*
 * How far from p, m, nothing can be met by a ray that skips robot `robot`:
 * the distance to the nearest box, less a margin. 0 when unknown (a robot
 * whose pose Embree has not been given yet could be anywhere).
 */
static double free_reach(sonar_work *w, const double p[3], int robot)
{
    if (w->nbox < 0 && !make_boxes(w)) {
        w->oom = true;
        return 0.0;
    }
    double d2 = INFINITY;
    for (int k = 0; k < w->nbox; k++) {
        int r = w->box_robot[k];
        if (r >= 0 && r == robot)
            continue;
        if (r >= 0 && w->scene->stale[r])
            return 0.0;
        const double *b = w->box[k];
        double dx = lo_hi(p[0], b[0], b[3]), dy = lo_hi(p[1], b[1], b[4]);
        double dz = lo_hi(p[2], b[2], b[5]);
        double q = dx * dx + dy * dy + dz * dz;
        d2 = q < d2 ? q : d2;
    }
    return sqrt(d2) - SONAR_FREE_MARGIN;
}

/*
 * Casts the next legs of the m rays rs[idx[0..m)] (from org along dir, as
 * far as lmax - len), skipping robot `ignore`, sixteen at a time. found[j]
 * tells whether hits[j] was filled. Same answers as sensors_cast. When the
 * rays all start from one point with nothing within `clear` of it (else
 * clear is 0), a ray whose whole reach, down to the floor, lies within that
 * meets nothing but the floor: no Embree for it.
 */
static void cast_legs(sonar_work *w, int m, const ray_state *rs, const int *idx, double lmax,
                      double clear, int ignore, int itx, sensors_hit *hits, bool *found)
{
    const sensors_scene *sc = w->scene;
    sonar_legs *l = w->legs;
    int nt = m;
    if (clear > 0.0) {
        nt = 0;
        for (int j = 0; j < m; j++) {
            const ray_state *r = &rs[idx[j]];
            double tmax = lmax - r->len;
            float far = sensors_ray_far(r->org, r->dir, tmax);
            if ((double)far < clear) {
                found[j] = sensors_scene_finish(sc, r->org, r->dir, tmax, RTC_INVALID_GEOMETRY_ID,
                                                RTC_INVALID_GEOMETRY_ID, 0, far, &hits[j]);
                if (w->trace)
                    sensors_sonar_record(w, r->org, r->dir, tmax, ignore,
                                         SENSORS_SONAR_RAY_BUNDLE, itx, found[j],
                                         found[j] ? hits[j].t : tmax);
                continue;
            }
            l->todo[nt] = j;
            l->far[nt++] = far;
        }
    }
    const int *todo = clear > 0.0 ? l->todo : NULL;
    sensors_ctx ctx;
    sensors_scene_ctx(sc, ignore, false, &ctx);
    unsigned mask = sensors_scene_ray_mask(sc, ignore);
    for (int b = 0; b < nt; b += 16) {
        int np = nt - b < 16 ? nt - b : 16;
        _Alignas(64) int valid[16];
        _Alignas(64) struct RTCRayHit16 rh;
        for (int i = 0; i < 16; i++) {
            valid[i] = i < np ? -1 : 0;
            /* Lanes past the end repeat the first ray, with no reach: some of
               Embree's kernels trace every lane of a packet, valid or not. */
            int k = i < np ? i : 0;
            const ray_state *r = &rs[idx[todo ? todo[b + k] : b + k]];
            float far = i >= np ? -INFINITY
                        : todo  ? l->far[b + i]
                                : sensors_ray_far(r->org, r->dir, lmax - r->len);
            sensors_packet_lane(&rh, i, r->org, r->dir, far, mask);
        }
        rtcIntersect16(valid, sc->top, &ctx.rtc, &rh);
        for (int i = 0; i < np; i++) {
            int j = todo ? todo[b + i] : b + i;
            const ray_state *r = &rs[idx[j]];
            double tmax = lmax - r->len;
            found[j] = sensors_scene_finish(sc, r->org, r->dir, tmax, rh.hit.geomID[i],
                                            rh.hit.instID[0][i], rh.hit.primID[i],
                                            rh.ray.tfar[i], &hits[j]);
            if (w->trace)
                sensors_sonar_record(w, r->org, r->dir, tmax, ignore, SENSORS_SONAR_RAY_BUNDLE,
                                     itx, found[j], found[j] ? hits[j].t : tmax);
        }
    }
}

/* --- the planes met ------------------------------------------------------- */

static unsigned bucket_of(int obstacle, int robot)
{
    return ((unsigned)(obstacle + 1) * 2654435761u ^ (unsigned)(robot + 1) * 40503u) %
           SONAR_BUCKETS;
}

/* Same surface, same plane, same facing: two triangles of one face agree to float rounding. */
static bool plane_is(const sonar_plane *p, const sensors_hit *h)
{
    return p->obstacle == h->obstacle && p->robot == h->robot &&
           sonar_dot(p->n, h->n) > 1.0 - 1e-10 && fabs(p->d - sonar_dot(p->n, h->p)) < 1e-5;
}

/* Index of the plane of a hit in the table, adding it if new; -1 if out of memory. */
static int plane_id(sonar_work *w, const sensors_hit *h)
{
    unsigned b = bucket_of(h->obstacle, h->robot);
    for (int i = w->bucket[b]; i >= 0; i = w->planes[i].next)
        if (plane_is(&w->planes[i], h))
            return i;
    if (!sensors_sonar_grow(w, &w->planes, &w->capplanes, w->nplanes, sizeof *w->planes, 64))
        return -1;
    sonar_plane *p = &w->planes[w->nplanes];
    memcpy(p->n, h->n, sizeof p->n);
    p->d = sonar_dot(h->n, h->p);
    p->obstacle = h->obstacle;
    p->robot = h->robot;
    p->material = h->material;
    p->next = w->bucket[b];
    w->bucket[b] = w->nplanes;
    return w->nplanes++;
}

/* --- candidate sequences -------------------------------------------------- */

static unsigned seq_hash(const int *plane, int k)
{
    unsigned h = 2166136261u;
    for (int i = 0; i < k; i++)
        h = (h ^ (unsigned)plane[i]) * 16777619u;
    return h;
}

static bool seq_grow_hash(sonar_work *w, int itx)
{
    int cap = w->hashcap[itx] ? 2 * w->hashcap[itx] : 256;
    int *h = sensors_sonar_alloc(w, sizeof *h * (size_t)cap);
    if (!h)
        return false;
    for (int i = 0; i < cap; i++)
        h[i] = -1;
    for (int j = 0; j < w->nseq[itx]; j++) {
        const sonar_seq *q = &w->seq[itx][j];
        unsigned p = seq_hash(q->plane, q->k) & (unsigned)(cap - 1);
        while (h[p] >= 0)
            p = (p + 1) & (unsigned)(cap - 1);
        h[p] = j;
    }
    w->seqhash[itx] = h;
    w->hashcap[itx] = cap;
    return true;
}

static bool same_planes(const int *a, const int *b, int k)
{
    for (int i = 0; i < k; i++)
        if (a[i] != b[i])
            return false;
    return true;
}

/* Keeps the sequence plane[0..k) of transmitter itx once. */
static void seq_add(sonar_work *w, int itx, const int *plane, int k)
{
    if (2 * (w->nseq[itx] + 1) > w->hashcap[itx] && !seq_grow_hash(w, itx))
        return;
    unsigned mask = (unsigned)(w->hashcap[itx] - 1);
    unsigned p = seq_hash(plane, k) & mask;
    for (int j; (j = w->seqhash[itx][p]) >= 0; p = (p + 1) & mask) {
        const sonar_seq *q = &w->seq[itx][j];
        if (q->k == k && same_planes(q->plane, plane, k))
            return;
    }
    if (!sensors_sonar_grow(w, &w->seq[itx], &w->capseq[itx], w->nseq[itx], sizeof *w->seq[itx],
                            64))
        return;
    sonar_seq *q = &w->seq[itx][w->nseq[itx]];
    q->k = k;
    memcpy(q->plane, plane, sizeof *plane * (size_t)k);
    w->seqhash[itx][p] = w->nseq[itx]++;
}

/* --- the bundle ----------------------------------------------------------- */

static sonar_legs *legs_of(sonar_work *w, int n)
{
    if (w->legs && w->legs->cap >= n)
        return w->legs;
    sonar_legs *l = sensors_sonar_alloc(w, sizeof *l);
    if (!l)
        return NULL;
    size_t m = (size_t)n;
    l->cap = n;
    l->idx = sensors_sonar_alloc(w, sizeof *l->idx * m);
    l->todo = sensors_sonar_alloc(w, sizeof *l->todo * m);
    l->far = sensors_sonar_alloc(w, sizeof *l->far * m);
    l->hits = sensors_sonar_alloc(w, sizeof *l->hits * m);
    l->found = sensors_sonar_alloc(w, sizeof *l->found * m);
    l->rs = sensors_sonar_alloc(w, sizeof *l->rs * m);
    l->sc = sensors_sonar_alloc(w, sizeof *l->sc * m);
    if (!l->idx || !l->todo || !l->far || !l->hits || !l->found || !l->rs || !l->sc)
        return NULL;
    w->legs = l;
    return l;
}

/* The bundle for (n, ka), made once per call and shared by like transducers. */
static const sonar_bundle *bundle_of(sonar_work *w, int n, double ka)
{
    for (int i = 0; i < w->nbundles; i++)
        if (w->bundles[i].n == n && w->bundles[i].ka == ka)
            return &w->bundles[i];
    if (!sensors_sonar_grow(w, &w->bundles, &w->capbundles, w->nbundles, sizeof *w->bundles, 4))
        return NULL;
    sonar_bundle *b = &w->bundles[w->nbundles];
    b->loc = sensors_sonar_alloc(w, sizeof *b->loc * (size_t)n);
    b->energy = sensors_sonar_alloc(w, sizeof *b->energy * (size_t)n);
    b->width = sensors_sonar_alloc(w, sizeof *b->width * (size_t)n);
    if (!b->loc || !b->energy || !b->width)
        return NULL;
    sensors_sonar_bundle(ka, n, b);
    w->nbundles++;
    return b;
}

/*
 * Adds to receiver e the diffuse (Lambert) return of amplitude^2 at most e2
 * (no directivity, no air on the way back) at time t, of scattering hit sc
 * of transmitter itx, heard from its way back v (s long, the receiver's
 * axis at cos(theta) = cth), if it is not dropped.
 */
static void diffuse(sonar_work *w, int itx, const sonar_ear *e, const scatter *sc, double v[3],
                    double s, double inv_s, double t, double cth, double e2)
{
    const sonar_xdcr *xt = &w->x[itx];
    double dr = sensors_sonar_piston(e->ka, cth);
    double a = sqrt(e2) * fabs(dr) * sonar_air(xt, s);
    if (!(a > 0.0) || sonar_cull(e, t, a * a))
        return;
    for (int i = 0; i < 3; i++)
        v[i] *= inv_s;
    /* The first leg of a transducer's own ray is the way back: already clear. */
    const ray_state *r = sc->r;
    if (!(e->irx == itx && r->k == 1)) {
        double back[3] = {-v[0], -v[1], -v[2]};
        if (s > 1e-3 && sensors_sonar_blocked(w, e->pos, back, s - 1e-3, e->robot, itx))
            return;
    }
    /*
     * The tube lights a patch, not a point: across it the path changes by the
     * patch's extent times the slope of (way in + way out) along the surface.
     * Spread over that time, the returns of a rough wall join into one echo.
     */
    double cin = fabs(sonar_dot(r->dir, sc->n));
    double g[3], gn = 0.0;
    for (int i = 0; i < 3; i++)
        g[i] = r->dir[i] - v[i];
    double gdn = sonar_dot(g, sc->n);
    for (int i = 0; i < 3; i++) {
        g[i] -= gdn * sc->n[i];
        gn += g[i] * g[i];
    }
    double spread = r->len * r->width / fmax(cin, 0.1) * sqrt(gn) / xt->c;
    sonar_contrib c = {.t = t, .a = a, .tx = itx, .npath = r->k};
    for (int i = 0; i < r->k; i++) {
        c.path_obstacle[i] = w->planes[r->plane[i]].obstacle;
        c.path_robot[i] = w->planes[r->plane[i]].robot;
    }
    sensors_sonar_add_diffuse(w, e->irx, &c, spread);
}

/*
 * Receiver e hears the ns scattering hits sc of transmitter itx, in order:
 * amplitude^2 k2 cos(phi) / s^2 D_rx^2 air(s)^2 each. Most are behind its
 * face, or show it their back, or are heard too late, or are dropped on a
 * cheap bound (no air on the way back, the envelope of the lobes) within
 * the budget of their bin: those tests come first, on what stays in
 * registers over the loop.
 */
static void hear_scatter(sonar_work *w, int itx, const sonar_ear *e, const scatter *sc, int ns)
{
    const double px = e->pos[0], py = e->pos[1], pz = e->pos[2];
    const double a0 = e->axis[0], a1 = e->axis[1], a2 = e->axis[2];
    const double l0 = e->listen0, l1 = e->listen1, ka2 = e->ka * e->ka;
    const double inv_c = w->x[itx].inv_c;
    for (int j = 0; j < ns; j++) {
        const scatter *q = &sc[j];
        double v[3] = {px - q->p[0], py - q->p[1], pz - q->p[2]};
        double ax = a0 * v[0] + a1 * v[1] + a2 * v[2];
        if (ax >= 0.0)
            continue;
        double nv = q->n[0] * v[0] + q->n[1] * v[1] + q->n[2] * v[2];
        if (nv <= 0.0)
            continue;
        double s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2], s = sqrt(s2), inv_s = 1.0 / s;
        double t = (q->len + s) * inv_c;
        if (t < l0 || t > l1)
            continue;
        double cth = -ax * inv_s;
        double e2 = q->k2 * nv * inv_s * inv_s * inv_s;
        if (sonar_cull(e, t, e2 * sonar_piston_bound2_ka2(ka2, cth)))
            continue;
        diffuse(w, itx, e, q, v, s, inv_s, t, cth, e2);
    }
}

/*
 * What happens to a bundle ray at a surface: the plane is noted, the rough
 * part of the surface scatters (*sc filled, true returned) and r->alive
 * tells whether the ray goes on (the reflection itself waits for reflect(),
 * the receivers hearing the scattering first need the way in).
 */
static bool bounce(sonar_work *w, int itx, ray_state *r, const sensors_hit *h, double lmax,
                   scatter *sc)
{
    const sonar_xdcr *xt = &w->x[itx];
    r->alive = false;
    r->len += h->t;
    if (r->len > lmax)
        return false;
    int pid = plane_id(w, h);
    if (pid < 0)
        return false;
    r->plane[r->k++] = pid;
    seq_add(w, itx, r->plane, r->k);
    double refl, rough;
    sonar_surface(w->scene, h->material, &refl, &rough);
    /* The air over the way there, for the diffuse returns and the cut-off below. */
    double fade = sonar_air(xt, r->len);
    bool scatters = refl * rough > 0.0;
    if (scatters) {
        sc->k2 = 4.0 / M_PI * r->energy * r->chain * refl * rough * fade * fade;
        memcpy(sc->p, h->p, sizeof sc->p);
        memcpy(sc->n, h->n, sizeof sc->n);
        sc->len = r->len;
        sc->r = r;
    }
    if (r->k >= xt->tx->def->max_reflections || rough >= 1.0 || refl <= 0.0)
        return scatters;
    r->chain *= refl * (1.0 - rough);
    /* Nothing further along can rise above the floor: stop following. */
    double spec = 2.0 / r->len * sqrt(r->chain) * fade;
    double diff = 2.0 * sqrt(r->energy * r->chain / (M_PI * 0.01)) * fade;
    r->alive = !(spec < w->floor_amp && diff < w->floor_amp);
    return scatters;
}

/* Turns a ray that goes on at its hit: the mirror direction, from just off the surface. */
static void reflect(ray_state *r, const sensors_hit *h)
{
    double dn = sonar_dot(r->dir, h->n);
    for (int i = 0; i < 3; i++) {
        r->dir[i] -= 2.0 * dn * h->n[i];
        r->org[i] = h->p[i] + SONAR_EPS * h->n[i];
    }
}

/*
 * The m legs just cast (leg j of ray l->idx[j]): every hit is a bounce, the
 * receivers hear what scatters, the rays that go on are turned. Returns the
 * number of rays still going, now first in l->idx.
 */
static int hear_legs(sonar_work *w, int itx, sonar_legs *l, int m, double lmax)
{
    int ns = 0;
    const double inv_c = w->x[itx].inv_c;
    for (int j = 0; j < m; j++) {
        ray_state *r = &l->rs[l->idx[j]];
        if (!l->found[j]) {
            r->alive = false;
            continue;
        }
        if (!bounce(w, itx, r, &l->hits[j], lmax, &l->sc[ns]))
            continue;
        /* Heard too late by every receiver, wherever in their ball (with a
           hair to spare for rounding): no need to ask them one by one. */
        const scatter *q = &l->sc[ns];
        double d = sonar_dist(q->p, w->ears_c);
        double soonest = q->len + d - w->ears_r; /* m, the shortest way to any */
        if ((soonest - 1e-9 * (q->len + d + w->ears_r)) * inv_c > w->ears_late)
            continue;
        ns++;
    }
    /* Receiver by receiver: each hears the hits in the same order as before. */
    for (int e = 0; e < w->nears && ns > 0; e++)
        hear_scatter(w, itx, &w->ears[e], l->sc, ns);
    int alive = 0;
    for (int j = 0; j < m; j++) {
        int i = l->idx[j];
        if (!l->rs[i].alive)
            continue;
        reflect(&l->rs[i], &l->hits[j]);
        l->idx[alive++] = i;
    }
    return alive;
}

void sensors_sonar_trace_bundle(sonar_work *w, int itx)
{
    const sonar_xdcr *xt = &w->x[itx];
    const sensors_sonar_tx *tx = xt->tx;
    int n = tx->def->rays;
    double lmax = w->lmax;
    const sonar_bundle *b = bundle_of(w, n, xt->ka);
    sonar_legs *l = b ? legs_of(w, n) : NULL;
    if (!l) {
        w->oom = true;
        return;
    }
    for (int i = 0; i < n; i++) {
        ray_state *r = &l->rs[i];
        for (int j = 0; j < 3; j++)
            r->dir[j] = b->loc[i][0] * xt->axis[j] + b->loc[i][1] * xt->right[j] +
                        b->loc[i][2] * xt->up[j];
        memcpy(r->org, tx->pos, sizeof r->org);
        r->len = 0.0;
        r->energy = b->energy[i];
        r->chain = 1.0;
        r->width = b->width[i];
        r->k = 0;
        l->idx[i] = i;
    }
    /* Leg by leg: every ray still going makes one more bounce. The first
       legs all leave the transmitter, around which space may be clear. */
    double clear = free_reach(w, tx->pos, tx->robot);
    for (int m = n; m > 0; clear = 0.0) {
        cast_legs(w, m, l->rs, l->idx, lmax, clear, tx->robot, itx, l->hits, l->found);
        m = hear_legs(w, itx, l, m, lmax);
    }
}
