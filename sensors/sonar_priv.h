/*
 * sonar_priv.h - inside the ultrasonic model: the transducers of one ping
 * resolved into physical constants, the ray bundle, the surfaces met and the
 * arrivals at each receiver. Shared by sonar_physics.c (air, directivity,
 * the bundle), sonar_pool.c (the call's memory and the arrivals at each
 * receiver), sonar_trace.c (the bundle's rays), sonar_image.c (image
 * sources) and sonar.c (the ping and the receiver). Calls go one way only:
 * sonar.c uses the tracers, the tracers use sonar_pool.c and
 * sonar_physics.c, and those two call none of the others.
 */
#ifndef MARIE_SENSORS_SONAR_MODEL_H
#define MARIE_SENSORS_SONAR_MODEL_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "scene_priv.h"
#include "sensors.h"

/* Cycles in a transmitted burst (Polaroid 6500): sets the echo resolution. */
#define SONAR_BURST_CYCLES 16
/* Arrivals this far below the threshold (dB) are not followed up nor listed. */
#define SONAR_FLOOR_DB 20.0
/* First zero of J1: the edge of the main lobe is where ka sin(theta) equals it. */
#define SONAR_J1_ZERO1 3.8317059702075125
/* ka sin(theta) at the edge of the bundle: 40 degrees for the Polaroid, three lobes. */
#define SONAR_BUNDLE_X 11.2
/* Diffuse returns are gathered in time bins this fraction of a burst wide. */
#define SONAR_BIN_FRACTION 0.5
/* Longest spread of one diffuse return over its footprint, in bursts. */
#define SONAR_SPREAD_MAX 8.0
/* Offset of a ray leaving a surface, m: clears Embree's float self-hits. */
#define SONAR_EPS 1e-4
/* Margin, m, kept from every box around the geometry by a ray resolved
   without Embree (far beyond the float error of its mesh and of the ray). */
#define SONAR_FREE_MARGIN 1e-3

/* One transducer of the ping, resolved from its def and pose. */
typedef struct sonar_xdcr {
    const sensors_sonar_tx *tx;
    double axis[3], right[3], up[3]; /* unit vectors of its frame, world */
    double c;          /* m/s, speed of sound */
    double inv_c;      /* s/m, its inverse */
    double alpha;      /* dB/m, air absorption (pressure) */
    double alpha_np;   /* Np/m, the same as a natural exponent: alpha ln(10) / 20 */
    double ka;         /* wave number times piston radius */
    double listen0;    /* s, end of blanking */
    double listen1;    /* s, end of listening (max range) */
    double resolution; /* s, burst duration: echoes closer merge */
    double thr_db;     /* dB, threshold without noise */
    double floor_amp;  /* amplitude SONAR_FLOOR_DB under the threshold (less 3 sigma
                          of its noise): this receiver ignores what is weaker */
    double cull_budget;/* amplitude^2 of weak returns one of its bins may drop */
} sonar_xdcr;

/* The rays of a bundle in the transducer's frame (axis, right, up). */
typedef struct sonar_bundle {
    int n;
    double ka;
    double (*loc)[3]; /* unit directions */
    double *energy;   /* on-axis intensity x sr: D^2 times the ray's solid angle */
    double *width;    /* rad, square root of the ray's solid angle */
} sonar_bundle;

/* A plane met by the bundle: dot(n, x) = d with n facing the incoming side. */
typedef struct sonar_plane {
    double n[3], d;
    int obstacle, robot, material;
    int next; /* next plane of the same surface bucket, -1 at the end */
} sonar_plane;

/* A sequence of planes met by one bundle ray: a candidate specular path. */
typedef struct sonar_seq {
    int k;                        /* reflections, 1..SENSORS_MAX_PATH */
    int plane[SENSORS_MAX_PATH];  /* indices into the plane table */
} sonar_seq;

/* One arrival at a receiver: a specular or direct path, or a diffuse bin. */
typedef struct sonar_contrib {
    double t;     /* s, time of arrival */
    double a;     /* pressure amplitude, relative (see sensors_echo) */
    int tx;       /* index into the ping's transducers */
    int npath;
    int path_obstacle[SENSORS_MAX_PATH];
    int path_robot[SENSORS_MAX_PATH];
    int order;    /* insertion order: ties in time sort by it */
} sonar_contrib;

/* Growing array of arrivals. */
typedef struct sonar_contribs {
    sonar_contrib *v;
    int n, cap;
} sonar_contribs;

/* One time bin of diffuse energy. */
typedef struct sonar_bin {
    double energy; /* sum of amplitude^2 put in this bin alone */
    double tsum;   /* sum of amplitude^2 x time of those: gives the mean time */
    double rate;   /* change, from the bin before, of the amplitude^2 per bin of
                      returns spread over whole bins (a difference array) */
    double best;   /* amplitude^2 of the strongest return centred here */
    double culled; /* amplitude^2 of the weak returns dropped here unheard */
    int who;       /* 1 + its index in sonar_bins.paths, 0 for none */
} sonar_bin;

/* Bins are cleared a block at a time, when first touched: most of a
   receiver's window never is, and clearing it all was a tenth of a ping. */
#define SONAR_BIN_BLOCK 16

/* The diffuse energy reaching one receiver, gathered on a time grid. */
typedef struct sonar_bins {
    int n;             /* bins from the end of blanking to the end of listening */
    double width;      /* s */
    double inv_width;  /* 1 / s */
    sonar_bin *bin;    /* n + 1; read only through sonar_bin_at() or a clean block */
    uint64_t *clean;   /* one bit per block of SONAR_BIN_BLOCK bins: cleared already */
    int lo, hi;        /* the bins touched so far lie in lo..hi */
    sonar_contribs paths;
} sonar_bins;

/* A listening receiver as the diffuse returns see it: what the loop over
   the hits of a bundle reads, packed together. */
typedef struct sonar_ear {
    double pos[3], axis[3];
    double ka;
    double listen0, listen1; /* s */
    double budget;           /* amplitude^2 one bin may drop (sonar_xdcr.cull_budget) */
    double floor2;           /* amplitude^2 of its floor (sonar_xdcr.floor_amp) */
    double inv_width;        /* 1 / s, of its bins */
    int nbins;
    int irx;                 /* index into the ping's transducers */
    int robot;
    sonar_bins *bins;
} sonar_ear;

/* A block of the scratch memory of one call (sonar_pool.c). */
typedef struct sonar_chunk sonar_chunk;

/* The rays of a bundle on their way (sonar_trace.c), kept for the next transmitter. */
typedef struct sonar_legs sonar_legs;

#define SONAR_BUCKETS 256

/* Everything one call to the model allocates, from one pool freed at once. */
typedef struct sonar_work {
    const sensors_scene *scene;
    int ntx;
    sonar_xdcr *x;              /* ntx */
    const bool *listen;         /* ntx: which receivers to compute */
    sonar_ear *ears;            /* the listening receivers, in index order */
    int nears;
    double ears_c[3], ears_r;   /* a ball holding them all: centre, radius (m) */
    double ears_late;           /* s, the latest any of them listens to */
    double floor_amp;           /* the lowest floor of all the ping's transducers:
                                   bundle rays fainter than it are not followed */
    double lmax;                /* m, longest path any transducer listens to */
    sonar_bundle *bundles;      /* one per distinct (rays, ka) */
    int nbundles, capbundles;
    sonar_legs *legs;           /* scratch of the bundle being traced */
    double (*box)[6];           /* boxes around each obstacle and robot: x, y, z
                                   lowest then highest, m; made on first use */
    int *box_robot;             /* the robot each box holds, -1 for an obstacle */
    int nbox;                   /* -1 until made */
    sonar_plane *planes;
    int nplanes, capplanes;
    int bucket[SONAR_BUCKETS];  /* first plane of each surface bucket */
    sonar_seq **seq;            /* per transmitter */
    int *nseq, *capseq;
    int **seqhash;              /* per transmitter, open addressing, -1 empty */
    int *hashcap;
    sonar_contribs *rx;         /* per receiver: specular and direct arrivals */
    sonar_bins *bins;           /* per receiver: diffuse arrivals */
    sensors_sonar_trace *trace; /* optional record of the rays cast */
    sonar_chunk *mem;           /* the pool: every allocation of the call */
    bool oom;                   /* an allocation failed: results are partial */
} sonar_work;

/* --- scratch memory (sonar_pool.c) ----------------------------------------- */

/* Puts a new block of at least n bytes (twice the last, if that is more) in
   front of the pool; false (and w->oom) if out of memory. */
bool sensors_sonar_reserve(sonar_work *w, size_t n);

/* n bytes from the call's pool, aligned for any type; NULL (and w->oom) if
   out of memory. Nothing is freed before the call ends. */
void *sensors_sonar_alloc(sonar_work *w, size_t n);

/* The same, zeroed. */
void *sensors_sonar_zalloc(sonar_work *w, size_t n);

/* Makes room for element `need` of the array *v (capacity *cap, elements of
   `size` bytes): doubles it, from `first`, keeping the contents. False (and
   w->oom) if out of memory. */
bool sensors_sonar_grow(sonar_work *w, void *v, int *cap, int need, size_t size, int first);

/* Frees every block of the pool: the end of the call. */
void sensors_sonar_release(sonar_work *w);

/* --- small helpers ---------------------------------------------------------- */

/* Bin i of b, its block cleared on first use. */
static inline sonar_bin *sonar_bin_at(sonar_bins *b, int i)
{
    int k = i / SONAR_BIN_BLOCK;
    uint64_t bit = (uint64_t)1 << (k & 63);
    if (!(b->clean[k >> 6] & bit)) {
        int first = k * SONAR_BIN_BLOCK;
        int n = b->n + 1 - first < SONAR_BIN_BLOCK ? b->n + 1 - first : SONAR_BIN_BLOCK;
        memset(&b->bin[first], 0, sizeof *b->bin * (size_t)n);
        b->clean[k >> 6] |= bit;
    }
    return &b->bin[i];
}

/*
 * True if a diffuse return of at most amplitude^2 e2 at time t may be
 * dropped without being worked out: it is below the floor, and the returns
 * dropped in its bin stay below a third of the floor's energy (so that no
 * burst-long window loses more than the floor) or below a hundredth of what
 * the bin holds already (half a percent of its amplitude). Counts it.
 */
static inline bool sonar_cull(const sonar_ear *e, double t, double e2)
{
    if (e2 >= 3.0 * e->budget)
        return false;
    int i = (int)((t - e->listen0) * e->inv_width);
    i = i < 0 ? 0 : i >= e->nbins ? e->nbins - 1 : i;
    sonar_bin *bn = sonar_bin_at(e->bins, i);
    double sum = bn->culled + e2;
    if (sum > e->budget && sum > 0.01 * bn->energy)
        return false;
    bn->culled = sum;
    return true;
}

static inline double sonar_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double sonar_dist(const double a[3], const double b[3])
{
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    return sqrt(sonar_dot(d, d));
}

/* Unit vector u from a to b; returns the distance. */
static inline double sonar_toward(const double a[3], const double b[3], double u[3])
{
    double l = sonar_dist(a, b);
    for (int i = 0; i < 3; i++)
        u[i] = l > 0.0 ? (b[i] - a[i]) / l : 0.0;
    return l;
}

/* Pressure factor of the air over a path of length l (m). */
static inline double sonar_air(const sonar_xdcr *x, double l)
{
    return exp(-x->alpha_np * l);
}

/* The sound properties of a material; a missing one reflects like a mirror. */
static inline void sonar_surface(const sensors_scene *s, int material, double *refl,
                                 double *rough)
{
    if (material < 0 || material >= s->w->nmaterials) {
        *refl = 1.0;
        *rough = 0.0;
        return;
    }
    *refl = s->w->materials[material].sound_reflectivity;
    *rough = s->w->materials[material].sound_roughness;
}

/*
 * An upper bound of the piston's D^2 at cos(theta) = cth, without a cosine:
 * 1 in the main lobe, then the envelope of the side lobes, |2 J1(x) / x| <=
 * 1.65 x^-1.5 for x = ka sin(theta) >= 2.5 (the asymptote is 1.596 x^-1.5).
 */
static inline double sonar_piston_bound2_ka2(double ka2, double cth)
{
    if (!(cth > 0.0))
        return 0.0;
    double x2 = ka2 * (1.0 - cth * cth);
    return x2 < 6.25 ? 1.0 : 2.7225 / (x2 * sqrt(x2));
}

/* The same from ka (sonar_piston_bound2_ka2 takes ka^2, for loops that make it once). */
static inline double sonar_piston_bound2(double ka, double cth)
{
    return sonar_piston_bound2_ka2(ka * ka, cth);
}

/* True if e2 times the piston's D^2 at cos(theta) = cth is surely under lim
   (by the bound above, trying first without its square root). */
static inline bool sonar_piston_under(double ka, double cth, double e2, double lim)
{
    if (!(cth > 0.0))
        return true;
    double x2 = ka * ka * (1.0 - cth * cth);
    if (x2 < 6.25)
        return e2 < lim;
    /* x^3 >= 2.5 x^2 here: a sufficient test first, then the exact bound. */
    double l = lim * x2;
    return 2.7225 * e2 < 2.5 * l || 2.7225 * e2 < l * sqrt(x2);
}

/* --- sonar_physics.c ------------------------------------------------------ */

/* Fills x from tx (pose and def); false if the def or the pose is unusable.
   like (may be NULL) is a transducer resolved already: its air is reused if
   tx's def has the same values. */
bool sensors_sonar_resolve(const sensors_sonar_tx *tx, const sonar_xdcr *like, sonar_xdcr *x);

/* One-way pressure directivity of a piston with this ka at cos(theta) = cth. */
double sensors_sonar_piston(double ka, double cth);

/* Fills b (its arrays made for n rays) with the n rays of a bundle for this ka. */
void sensors_sonar_bundle(double ka, int n, sonar_bundle *b);

/* --- sonar_trace.c -------------------------------------------------------- */

/* Traces transmitter itx's bundle: records plane sequences, adds diffuse returns. */
void sensors_sonar_trace_bundle(sonar_work *w, int itx);

/* sensors_cast that also counts and records the ray in w->trace. */
bool sensors_sonar_cast(sonar_work *w, const double org[3], const double dir[3],
                        double tmax, int ignore, int kind, int itx, sensors_hit *hit);

/* True if something lies on the segment from org along dir up to tmax (an
   occlusion query, robot `ignore` skipped); recorded as a shadow ray. */
bool sensors_sonar_blocked(sonar_work *w, const double org[3], const double dir[3],
                           double tmax, int ignore, int itx);

/* Records a ray cast some other way (the packets of a bundle's first legs). */
void sensors_sonar_record(sonar_work *w, const double org[3], const double dir[3],
                          double tmax, int ignore, int kind, int itx, bool found,
                          double len);

/* --- sonar_image.c -------------------------------------------------------- */

/* Adds to every receiver the specular paths of transmitter itx and its direct path. */
void sensors_sonar_trace_specular(sonar_work *w, int itx);

/* --- arrivals at the receivers (sonar_pool.c) ------------------------------ */

/* Appends a specular or direct arrival to receiver irx. */
void sensors_sonar_add(sonar_work *w, int irx, const sonar_contrib *c);

/* Makes the bins of receiver irx; false if out of memory. */
bool sensors_sonar_bins(sonar_work *w, int irx);

/* Adds a diffuse return of amplitude c->a spread evenly over
   [c->t - spread / 2, c->t + spread / 2] to receiver irx's bins. */
void sensors_sonar_add_diffuse(sonar_work *w, int irx, const sonar_contrib *c,
                               double spread);

#endif
