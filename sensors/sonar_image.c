/*
 * sonar_image.c - exact specular paths by the image-source construction.
 *
 * A mirror-smooth surface returns sound to a receiver only along the one
 * path the law of reflection allows: a ray of the bundle meets that path
 * with probability zero. So every sequence of planes a bundle ray met is
 * solved exactly instead: mirror the transmitter through the planes in
 * order, aim from the receiver at the last image, and walk back through the
 * planes to find the reflection points; then check the path leg by leg with
 * rays (each leg must reach its plane at its point and meet nothing before).
 * A smooth wall thus gives exactly its perpendicular range, a two-wall path
 * exactly its image distance, and a corner its retro-reflection.
 */
#include <math.h>
#include <string.h>

#include "sonar_priv.h"

static void mirror(const sonar_plane *p, const double a[3], double out[3])
{
    double s = sonar_dot(p->n, a) - p->d;
    for (int i = 0; i < 3; i++)
        out[i] = a[i] - 2.0 * s * p->n[i];
}

/*
 * A ray from a toward b meets nothing before b, and what it meets at b lies
 * on plane p. The surface may be another one that touches p there: at the
 * edge of a corner the reflection point sits on both walls.
 */
static bool leg_ok(sonar_work *w, int itx, const double a[3], const double b[3],
                   const sonar_plane *p)
{
    double u[3];
    double l = sonar_toward(a, b, u);
    sensors_hit h;
    if (!sensors_sonar_cast(w, a, u, l + 1e-3, w->x[itx].tx->robot, SENSORS_SONAR_RAY_PATH,
                            itx, &h))
        return false;
    return fabs(h.t - l) < 1e-3 && fabs(sonar_dot(p->n, h.p) - p->d) < 1e-4;
}

/* Nothing lies between the receiver and point p. */
static bool clear(sonar_work *w, int itx, int irx, const double p[3])
{
    const sensors_sonar_tx *rx = w->x[irx].tx;
    double u[3];
    double l = sonar_toward(rx->pos, p, u);
    return l <= 1e-3 || !sensors_sonar_blocked(w, rx->pos, u, l - 1e-3, rx->robot, itx);
}

/* Images of the paths already heard by this receiver from this transmitter. */
typedef struct heard {
    double (*img)[3];
    int *k;
    int n, cap, capk;
} heard;

/* True if an image at the same place was heard already (a 90-degree corner
   gives one image by two orders of reflection: one wave, counted once). */
static bool heard_before(sonar_work *w, heard *hd, const double img[3], int k)
{
    for (int i = 0; i < hd->n; i++)
        if (hd->k[i] == k && sonar_dist(hd->img[i], img) < 1e-6)
            return true;
    if (!sensors_sonar_grow(w, &hd->img, &hd->cap, hd->n, sizeof *hd->img, 16) ||
        !sensors_sonar_grow(w, &hd->k, &hd->capk, hd->n, sizeof *hd->k, 16))
        return false;
    memcpy(hd->img[hd->n], img, sizeof hd->img[0]);
    hd->k[hd->n++] = k;
    return false;
}

/* The transmitter mirrored through a sequence's planes, one image per plane. */
typedef struct images {
    double img[SENSORS_MAX_PATH + 1][3]; /* img[0] is the transmitter */
    double gain;                         /* energy the specular reflections keep */
    double root;                         /* its square root: the pressure kept */
} images;

static void make_images(const sonar_work *w, int itx, const sonar_seq *q, images *im)
{
    memcpy(im->img[0], w->x[itx].tx->pos, sizeof im->img[0]);
    im->gain = 1.0;
    for (int i = 1; i <= q->k; i++) {
        const sonar_plane *p = &w->planes[q->plane[i - 1]];
        mirror(p, im->img[i - 1], im->img[i]);
        double refl, rough;
        sonar_surface(w->scene, p->material, &refl, &rough);
        im->gain *= refl * (1.0 - rough);
    }
    im->root = sqrt(im->gain);
}

/*
 * Solves and checks one candidate for receiver e, which hears its last
 * image from the unit direction ui, len away (time t, cos(theta) cr on its
 * axis, amplitude at most reach); adds it if it holds.
 */
static void image_path(sonar_work *w, int itx, const sonar_ear *e, const sonar_seq *q,
                       const images *im, heard *hd, double len, double t, double reach,
                       double cr)
{
    int irx = e->irx;
    const sonar_xdcr *xt = &w->x[itx], *xr = &w->x[irx];
    const double *tp = xt->tx->pos, *rp = e->pos;
    const double(*img)[3] = im->img;
    double pt[SENSORS_MAX_PATH + 1][3];
    double floor2 = e->floor2;
    /* From the receiver back towards each image: the reflection points. */
    const double *from = rp;
    for (int i = q->k; i >= 1; i--) {
        const sonar_plane *p = &w->planes[q->plane[i - 1]];
        double sa = sonar_dot(p->n, from) - p->d, sb = sonar_dot(p->n, img[i]) - p->d;
        /* A point on the plane (a corner's edge) is its own reflection point. */
        if (sb >= 0.0 || sa < -1e-6)
            return;
        double lam = sa > 0.0 ? sa / (sa - sb) : 0.0;
        for (int j = 0; j < 3; j++)
            pt[i][j] = from[j] + lam * (img[i][j] - from[j]);
        from = pt[i];
    }
    memcpy(pt[0], tp, sizeof pt[0]);
    /* Every leg arrives on the side each plane faces. */
    for (int i = 1; i <= q->k; i++) {
        const sonar_plane *p = &w->planes[q->plane[i - 1]];
        if (sonar_dot(p->n, pt[i - 1]) - p->d < -1e-6)
            return;
    }
    double uo[3];
    sonar_toward(tp, pt[1], uo);
    double ct = sonar_dot(xt->axis, uo);
    double rx2 = reach * reach * sonar_piston_bound2(xr->ka, cr);
    if (sonar_piston_under(xt->ka, ct, rx2, floor2))
        return;
    /* The air too, before the two directivities: a bound still (kept a hair
       above the floor, clear of rounding), and most paths end here. */
    double air = sonar_air(xt, len);
    if (sonar_piston_under(xt->ka, ct, rx2 * air * air, floor2 * (1.0 - 1e-9)))
        return;
    double a = reach * sensors_sonar_piston(xt->ka, ct) * sensors_sonar_piston(xr->ka, cr) * air;
    if (fabs(a) < xr->floor_amp)
        return;
    /* Each leg must reach its plane at its reflection point, meeting nothing before. */
    for (int i = 1; i <= q->k; i++) {
        if (sonar_dist(pt[i - 1], pt[i]) < 2.0 * SONAR_EPS)
            continue; /* both points on one edge: no leg to check */
        double o[3];
        const double *prev = pt[i - 1];
        if (i > 1) {
            const sonar_plane *pp = &w->planes[q->plane[i - 2]];
            for (int j = 0; j < 3; j++)
                o[j] = prev[j] + SONAR_EPS * pp->n[j];
            prev = o;
        }
        if (!leg_ok(w, itx, prev, pt[i], &w->planes[q->plane[i - 1]]))
            return;
    }
    /* The last leg of a single bounce back into its own transmitter was the first. */
    if (!(irx == itx && q->k == 1)) {
        const sonar_plane *pl = &w->planes[q->plane[q->k - 1]];
        double o[3];
        for (int j = 0; j < 3; j++)
            o[j] = pt[q->k][j] + SONAR_EPS * pl->n[j];
        if (!clear(w, itx, irx, o))
            return;
    }
    if (heard_before(w, hd, img[q->k], q->k))
        return;
    sonar_contrib c = {.t = t, .a = fabs(a), .tx = itx, .npath = q->k};
    for (int i = 0; i < q->k; i++) {
        c.path_obstacle[i] = w->planes[q->plane[i]].obstacle;
        c.path_robot[i] = w->planes[q->plane[i]].robot;
    }
    sensors_sonar_add(w, irx, &c);
}

/* The ping of another transducer heard straight, not via any surface. */
static void direct(sonar_work *w, int itx, int irx)
{
    const sonar_xdcr *xt = &w->x[itx], *xr = &w->x[irx];
    const sensors_sonar_tx *tx = xt->tx, *rx = xr->tx;
    double u[3];
    double len = sonar_toward(tx->pos, rx->pos, u);
    double t = len / xt->c;
    if (len < 1e-9 || t < xr->listen0 || t > xr->listen1)
        return;
    double ct = sonar_dot(xt->axis, u), cr = -sonar_dot(xr->axis, u);
    double reach = 2.0 / len, air = sonar_air(xt, len);
    /* Surely under the floor on the bounds of both beams: no directivity needed. */
    double floor2 = xr->floor_amp * xr->floor_amp * (1.0 - 1e-9);
    if (sonar_piston_under(xt->ka, ct, reach * reach * air * air * sonar_piston_bound2(xr->ka, cr),
                           floor2))
        return;
    double dt = sensors_sonar_piston(xt->ka, ct);
    double dr = sensors_sonar_piston(xr->ka, cr);
    double a = fabs(2.0 / len * dt * dr * air);
    if (a < xr->floor_amp)
        return;
    /* Each side skips its own robot; a hit on the other end's robot is its housing. */
    sensors_hit h;
    if (sensors_sonar_cast(w, tx->pos, u, len - 1e-3, tx->robot, SENSORS_SONAR_RAY_SHADOW,
                           itx, &h)) {
        if (h.robot < 0 || h.robot != rx->robot)
            return;
        double b[3] = {-u[0], -u[1], -u[2]};
        if (sensors_sonar_cast(w, rx->pos, b, len - 1e-3, rx->robot,
                               SENSORS_SONAR_RAY_SHADOW, itx, &h) &&
            (h.robot < 0 || h.robot != tx->robot))
            return;
    }
    sonar_contrib c = {.t = t, .a = a, .tx = itx, .npath = 0};
    sensors_sonar_add(w, irx, &c);
}

void sensors_sonar_trace_specular(sonar_work *w, int itx)
{
    heard *hd = sensors_sonar_alloc(w, sizeof *hd * (size_t)w->ntx);
    if (!hd)
        return;
    memset(hd, 0, sizeof *hd * (size_t)w->ntx);
    /* Each candidate's images once, then every receiver's own path from them. */
    for (int j = 0; j < w->nseq[itx]; j++) {
        const sonar_seq *q = &w->seq[itx][j];
        images im;
        make_images(w, itx, q, &im);
        if (!(im.gain > 0.0))
            continue;
        const double *last = im.img[q->k];
        for (int k = 0; k < w->nears; k++) {
            const sonar_ear *e = &w->ears[k];
            double ui[3] = {last[0] - e->pos[0], last[1] - e->pos[1], last[2] - e->pos[2]};
            double len = sqrt(sonar_dot(ui, ui));
            double t = len * w->x[itx].inv_c;
            if (len < 1e-9 || t < e->listen0 || t > e->listen1)
                continue;
            double inv_len = 1.0 / len;
            double reach = 2.0 * inv_len * im.root; /* the amplitude, were both on axis in no air */
            /* The sound arrives from the direction of the last image: hearable at all? */
            for (int j = 0; j < 3; j++)
                ui[j] *= inv_len;
            double cr = sonar_dot(e->axis, ui);
            if (sonar_piston_under(e->ka, cr, reach * reach, e->floor2))
                continue;
            image_path(w, itx, e, q, &im, &hd[e->irx], len, t, reach, cr);
        }
    }
    for (int irx = 0; irx < w->ntx; irx++)
        if (w->listen[irx] && irx != itx)
            direct(w, itx, irx);
}
