/*
 * geom.c - plane polygon predicates used by the loader and the sensors:
 * signed area, point containment, self-intersection and overlap.
 */
#include <math.h>
#include <stdint.h>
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

/* Polygons up to this many vertices are checked pair by pair, larger ones by a sweep. */
#define PAIRWISE_MAX 64

/* The pairwise check: every edge against every non-adjacent one, O(n^2). */
static bool pairs_intersect(const world_vec2 *v, int n)
{
    for (int i = 0; i < n; i++) {
        world_vec2 a = v[i], b = v[(i + 1) % n];
        for (int j = i + 2; j < n; j++) {
            if (i == 0 && j == n - 1)
                continue; /* the closing edge is adjacent to the first */
            if (segments_meet(a, b, v[j], v[(j + 1) % n]))
                return true;
        }
    }
    return false;
}

/*
 * The sweep (Shamos and Hoey): a vertical line moves across the plane from
 * left to right; the edges it crosses are kept ordered from bottom to top in
 * a treap, and an edge is tested only against its neighbours in that order,
 * when it comes in and when an edge between two others leaves. If two edges
 * meet, two of them meet as neighbours before the line passes the leftmost
 * meeting point, so the first meeting found answers; O(n log n).
 */
typedef struct sweep {
    const world_vec2 *v;
    int n;
    world_vec2 *l, *r;            /* each edge's left and right end (x, then y) */
    int *left, *right, *parent;   /* the treap, by edge */
    int *prev, *next;             /* its in-order neighbours */
    unsigned *prio;
    int root;
} sweep;

static bool before(world_vec2 a, world_vec2 b)
{
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

static bool same_point(world_vec2 a, world_vec2 b)
{
    return a.x == b.x && a.y == b.y;
}

static bool adjacent(const sweep *s, int i, int j)
{
    return j == (i + 1) % s->n || i == (j + 1) % s->n;
}

static int sign_of(double x)
{
    return (x > 0) - (x < 0);
}

/*
 * Where edge e, coming in at its left end, goes relative to edge t already
 * crossed by the line: 1 above, -1 below, 0 when they meet there (an
 * intersection, unless they are adjacent edges meeting at their shared vertex).
 */
static int compare(const sweep *s, int e, int t)
{
    int c = sign_of(orient(s->l[t], s->r[t], s->l[e]));
    if (c || !adjacent(s, e, t))
        return c;
    world_vec2 shared = s->v[t == (e + 1) % s->n ? t : e];
    if (!same_point(s->l[e], shared))
        return 0; /* folds back over its neighbour */
    c = sign_of(orient(s->l[t], s->r[t], s->r[e]));
    if (c)
        return c;
    /* Collinear neighbours: one going on from the other's right end is fine,
       both leaving the shared vertex to the right overlap. */
    return same_point(s->l[t], shared) ? 0 : 1;
}

static bool edges_meet(const sweep *s, int a, int b)
{
    return a >= 0 && b >= 0 && !adjacent(s, a, b) && segments_meet(s->l[a], s->r[a], s->l[b], s->r[b]);
}

/* Turns x above its parent (a treap rotation). */
static void rotate_up(sweep *s, int x)
{
    int p = s->parent[x], g = s->parent[p];
    if (s->left[p] == x) {
        s->left[p] = s->right[x];
        if (s->right[x] >= 0)
            s->parent[s->right[x]] = p;
        s->right[x] = p;
    } else {
        s->right[p] = s->left[x];
        if (s->left[x] >= 0)
            s->parent[s->left[x]] = p;
        s->left[x] = p;
    }
    s->parent[p] = x;
    s->parent[x] = g;
    if (g < 0)
        s->root = x;
    else if (s->left[g] == p)
        s->left[g] = x;
    else
        s->right[g] = x;
}

/* Puts edge e in the order; false when it meets an edge on the way in. */
static bool sweep_insert(sweep *s, int e)
{
    int cur = s->root, parent = -1, pred = -1, succ = -1;
    bool right = false;
    while (cur >= 0) {
        int c = compare(s, e, cur);
        if (c == 0)
            return false;
        parent = cur;
        right = c > 0;
        if (right) {
            pred = cur;
            cur = s->right[cur];
        } else {
            succ = cur;
            cur = s->left[cur];
        }
    }
    s->left[e] = s->right[e] = -1;
    s->parent[e] = parent;
    if (parent < 0)
        s->root = e;
    else if (right)
        s->right[parent] = e;
    else
        s->left[parent] = e;
    s->prev[e] = pred;
    s->next[e] = succ;
    if (pred >= 0)
        s->next[pred] = e;
    if (succ >= 0)
        s->prev[succ] = e;
    while (s->parent[e] >= 0 && s->prio[e] > s->prio[s->parent[e]])
        rotate_up(s, e);
    return !edges_meet(s, e, pred) && !edges_meet(s, e, succ);
}

/* Takes edge e out of the order; false when the two it separated meet. */
static bool sweep_remove(sweep *s, int e)
{
    while (s->left[e] >= 0 && s->right[e] >= 0)
        rotate_up(s, s->prio[s->left[e]] > s->prio[s->right[e]] ? s->left[e] : s->right[e]);
    int child = s->left[e] >= 0 ? s->left[e] : s->right[e], p = s->parent[e];
    if (child >= 0)
        s->parent[child] = p;
    if (p < 0)
        s->root = child;
    else if (s->left[p] == e)
        s->left[p] = child;
    else
        s->right[p] = child;
    int a = s->prev[e], b = s->next[e];
    if (a >= 0)
        s->next[a] = b;
    if (b >= 0)
        s->prev[b] = a;
    return !edges_meet(s, a, b);
}

/* An edge's arrival or departure: at its point, arrivals first. */
typedef struct sweep_event {
    world_vec2 p;
    int edge;
    int leave; /* 0 arrives, 1 leaves */
} sweep_event;

static int cmp_event(const void *pa, const void *pb)
{
    const sweep_event *a = pa, *b = pb;
    if (before(a->p, b->p))
        return -1;
    if (before(b->p, a->p))
        return 1;
    if (a->leave != b->leave)
        return a->leave - b->leave;
    return (a->edge > b->edge) - (a->edge < b->edge);
}

static bool sweep_intersects(const world_vec2 *v, int n)
{
    size_t un = (size_t)n;
    sweep s = {.v = v, .n = n, .root = -1};
    s.l = malloc(sizeof *s.l * un);
    s.r = malloc(sizeof *s.r * un);
    int *ints = malloc(sizeof *ints * 5 * un);
    s.prio = malloc(sizeof *s.prio * un);
    sweep_event *ev = malloc(sizeof *ev * 2 * un);
    if (!s.l || !s.r || !ints || !s.prio || !ev)
        abort(); /* a few words per vertex: nothing sensible to do without them */
    s.left = ints;
    s.right = ints + un;
    s.parent = ints + 2 * un;
    s.prev = ints + 3 * un;
    s.next = ints + 4 * un;
    uint32_t x = 0x9e3779b9u;
    for (int i = 0; i < n; i++) {
        world_vec2 a = v[i], b = v[(i + 1) % n];
        s.l[i] = before(a, b) ? a : b;
        s.r[i] = before(a, b) ? b : a;
        /* Priorities from a fixed xorshift: the same answer every time. */
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        s.prio[i] = x;
        ev[2 * i] = (sweep_event){s.l[i], i, 0};
        ev[2 * i + 1] = (sweep_event){s.r[i], i, 1};
    }
    qsort(ev, 2 * un, sizeof *ev, cmp_event);
    bool met = false;
    for (size_t k = 0; k < 2 * un && !met; k++)
        met = ev[k].leave ? !sweep_remove(&s, ev[k].edge) : !sweep_insert(&s, ev[k].edge);
    free(s.l);
    free(s.r);
    free(ints);
    free(s.prio);
    free(ev);
    return met;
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
    }
    return n <= PAIRWISE_MAX ? pairs_intersect(v, n) : sweep_intersects(v, n);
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
