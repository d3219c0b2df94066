/*
 * geom.c - plane polygon predicates used by the loader and the sensors:
 * signed area, point containment, self-intersection and overlap.
 */
#include <math.h>
#include <stdlib.h>

#include "world.h"

double world_polygon_area(const world_vec2 *v, int n)
{
    double a = 0.0;
    for (int i = 0, j = n - 1; i < n; j = i++)
        a += v[j].x * v[i].y - v[i].x * v[j].y;
    return 0.5 * a;
}

bool world_polygon_contains(const world_vec2 *v, int n, double x, double y)
{
    bool in = false;
    for (int i = 0, j = n - 1; i < n; j = i++) {
        /* Half-open rule on y so that a vertex on the ray counts once. */
        if ((v[i].y > y) != (v[j].y > y)) {
            double xc = v[j].x + (y - v[j].y) * (v[i].x - v[j].x) / (v[i].y - v[j].y);
            if (x < xc)
                in = !in;
        }
    }
    return in;
}

/* Twice the signed area of the triangle (a, b, c): > 0 when c is left of ab. */
static double orient(world_vec2 a, world_vec2 b, world_vec2 c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/* True if c, known collinear with ab, lies within the closed segment ab. */
static bool on_segment(world_vec2 a, world_vec2 b, world_vec2 c)
{
    return fmin(a.x, b.x) <= c.x && c.x <= fmax(a.x, b.x) &&
           fmin(a.y, b.y) <= c.y && c.y <= fmax(a.y, b.y);
}

/* True if the closed segments ab and cd share at least one point. */
static bool segments_meet(world_vec2 a, world_vec2 b, world_vec2 c, world_vec2 d)
{
    double d1 = orient(c, d, a), d2 = orient(c, d, b);
    double d3 = orient(a, b, c), d4 = orient(a, b, d);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) &&
        ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
        return true;
    return (d1 == 0 && on_segment(c, d, a)) || (d2 == 0 && on_segment(c, d, b)) ||
           (d3 == 0 && on_segment(a, b, c)) || (d4 == 0 && on_segment(a, b, d));
}

bool world_polygon_self_intersects(const world_vec2 *v, int n)
{
    if (n < 3)
        return false;
    for (int i = 0; i < n; i++) {
        world_vec2 a = v[i], b = v[(i + 1) % n];
        /* A repeated vertex is a zero-length edge: degenerate. */
        if (a.x == b.x && a.y == b.y)
            return true;
        /* Adjacent edges meet at their shared vertex; they must not fold back. */
        world_vec2 c = v[(i + 2) % n];
        if (orient(a, b, c) == 0 && (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y) < 0)
            return true;
        for (int j = i + 2; j < n; j++) {
            if (i == 0 && j == n - 1)
                continue; /* the closing edge is adjacent to the first */
            if (segments_meet(a, b, v[j], v[(j + 1) % n]))
                return true;
        }
    }
    return false;
}

/* Parameter along pq of the proper or touching intersection with rs, appended to t. */
static void add_split_params(world_vec2 p, world_vec2 q, world_vec2 r, world_vec2 s,
                             double *t, int *nt)
{
    double dx = q.x - p.x, dy = q.y - p.y;
    double ex = s.x - r.x, ey = s.y - r.y;
    double den = dx * ey - dy * ex;
    double len2 = dx * dx + dy * dy;
    if (den != 0.0) {
        double u = ((r.x - p.x) * ey - (r.y - p.y) * ex) / den;
        double w = ((r.x - p.x) * dy - (r.y - p.y) * dx) / den;
        if (u > 0.0 && u < 1.0 && w >= 0.0 && w <= 1.0)
            t[(*nt)++] = u;
        return;
    }
    /* Parallel: split at the ends of rs that lie on pq (collinear overlap). */
    if (orient(p, q, r) != 0.0)
        return;
    double ur = ((r.x - p.x) * dx + (r.y - p.y) * dy) / len2;
    double us = ((s.x - p.x) * dx + (s.y - p.y) * dy) / len2;
    if (ur > 0.0 && ur < 1.0)
        t[(*nt)++] = ur;
    if (us > 0.0 && us < 1.0)
        t[(*nt)++] = us;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/*
 * True if a point just inside a, next to some piece of a's boundary, lies
 * inside b. Every edge of a is cut where b's edges meet it; the midpoint of
 * each piece, nudged by eps towards a's interior, is tested against b.
 */
static bool boundary_enters(const world_vec2 *a, int na, const world_vec2 *b, int nb,
                            double eps)
{
    double side = world_polygon_area(a, na) > 0.0 ? 1.0 : -1.0;
    double *t = malloc(sizeof *t * (size_t)(2 * nb + 2));
    if (!t)
        abort(); /* a few doubles per edge: nothing sensible to do without them */
    bool found = false;
    for (int i = 0; i < na && !found; i++) {
        world_vec2 p = a[i], q = a[(i + 1) % na];
        double dx = q.x - p.x, dy = q.y - p.y, len = hypot(dx, dy);
        if (len == 0.0)
            continue;
        int nt = 0;
        t[nt++] = 0.0;
        for (int j = 0; j < nb; j++)
            add_split_params(p, q, b[j], b[(j + 1) % nb], t, &nt);
        t[nt++] = 1.0;
        qsort(t, (size_t)nt, sizeof *t, cmp_double);
        /* Interior side: left of the edge for a counter-clockwise polygon. */
        double nx = -dy / len * side * eps, ny = dx / len * side * eps;
        for (int k = 0; k + 1 < nt && !found; k++) {
            if (t[k + 1] <= t[k])
                continue;
            double m = 0.5 * (t[k] + t[k + 1]);
            found = world_polygon_contains(b, nb, p.x + m * dx + nx, p.y + m * dy + ny);
        }
    }
    free(t);
    return found;
}

bool world_polygons_overlap(const world_vec2 *a, int na, const world_vec2 *b, int nb)
{
    if (na < 3 || nb < 3)
        return false;
    /* Nudge distance: far below any dimension that matters, above rounding. */
    double ext = 0.0;
    for (int i = 0; i < na; i++)
        ext = fmax(ext, fmax(fabs(a[i].x), fabs(a[i].y)));
    for (int i = 0; i < nb; i++)
        ext = fmax(ext, fmax(fabs(b[i].x), fabs(b[i].y)));
    double eps = 1e-9 * fmax(ext, 1.0);
    return boundary_enters(a, na, b, nb, eps) || boundary_enters(b, nb, a, na, eps);
}
