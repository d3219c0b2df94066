/*
 * plant_collide.c - chassis contacts: each robot's outline prism against the
 * obstacles (extruded polygons) and against the other robots.
 *
 * Both shapes are vertical prisms and the carts stay upright, so contacts
 * are found in the plane, between convex pieces, by separating axes: the
 * edge of either piece that the other penetrates least is the reference
 * face, the other piece's edge most facing it is clipped to the reference
 * face's extent, and each clipped end below the face is a contact (at most
 * two per pair of pieces), at the middle of the prisms' common height. A
 * contact belongs to the bumper zone of the side of the robot it presses on,
 * judged by the robot's outward normal there.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_priv.h"

/* Contacts are kept up to this far apart (m): a speculative margin. */
#define CONTACT_SLOP 5e-4

/* A contact in the plane; normal points into the first shape (the robot). */
typedef struct flat_contact {
    double x, y, nx, ny, depth;
} flat_contact;

int plant_zone_of(double nx, double ny)
{
    double a = atan2(ny, nx), q = M_PI / 4;
    if (fabs(a) <= q)
        return WORLD_ZONE_FRONT;
    if (a > q && a < 3 * q)
        return WORLD_ZONE_LEFT;
    if (a < -q && a > -3 * q)
        return WORLD_ZONE_RIGHT;
    return WORLD_ZONE_REAR;
}

typedef struct piece {
    const world_vec2 *v;
    int n;
} piece;

static void normal_of(piece p, int i, double *nx, double *ny)
{
    world_vec2 a = p.v[i], b = p.v[(i + 1) % p.n];
    double dx = b.x - a.x, dy = b.y - a.y, len = hypot(dx, dy);
    *nx = len > 0 ? dy / len : 0;
    *ny = len > 0 ? -dx / len : 0;
}

/* The edge of a that b's vertices come least far behind, and that distance. */
static double separation(piece a, piece b, int *edge)
{
    double best = -INFINITY;
    *edge = 0;
    for (int i = 0; i < a.n; i++) {
        double nx, ny, low = INFINITY;
        normal_of(a, i, &nx, &ny);
        for (int j = 0; j < b.n; j++)
            low = fmin(low, nx * (b.v[j].x - a.v[i].x) + ny * (b.v[j].y - a.v[i].y));
        if (low > best) {
            best = low;
            *edge = i;
        }
    }
    return best;
}

/* Keeps the part of segment s[0..1] where t . (p - o) >= 0; returns points left. */
static int clip(world_vec2 s[2], double tx, double ty, world_vec2 o)
{
    double d0 = tx * (s[0].x - o.x) + ty * (s[0].y - o.y);
    double d1 = tx * (s[1].x - o.x) + ty * (s[1].y - o.y);
    if (d0 < 0 && d1 < 0)
        return 0;
    if (d0 < 0 || d1 < 0) {
        double f = d0 / (d0 - d1);
        world_vec2 cut = {s[0].x + f * (s[1].x - s[0].x), s[0].y + f * (s[1].y - s[0].y)};
        s[d0 < 0 ? 0 : 1] = cut;
    }
    return 2;
}

/* Contacts between convex pieces a (robot) and b; normal into a. */
static int manifold(piece a, piece b, flat_contact out[2])
{
    int ea, eb;
    double sa = separation(a, b, &ea);
    if (sa > CONTACT_SLOP)
        return 0;
    double sb = separation(b, a, &eb);
    if (sb > CONTACT_SLOP)
        return 0;
    /* Reference face on the piece penetrated least (a on a tie). */
    bool on_b = sb > sa + 1e-9;
    piece ref = on_b ? b : a, inc = on_b ? a : b;
    int e = on_b ? eb : ea;
    double nx, ny;
    normal_of(ref, e, &nx, &ny);
    world_vec2 r0 = ref.v[e], r1 = ref.v[(e + 1) % ref.n];
    double tx = r1.x - r0.x, ty = r1.y - r0.y;
    /* The incident edge: the one facing the reference face most. */
    int k = 0;
    double most = INFINITY;
    for (int i = 0; i < inc.n; i++) {
        double mx, my;
        normal_of(inc, i, &mx, &my);
        if (mx * nx + my * ny < most) {
            most = mx * nx + my * ny;
            k = i;
        }
    }
    world_vec2 seg[2] = {inc.v[k], inc.v[(k + 1) % inc.n]};
    if (!clip(seg, tx, ty, r0) || !clip(seg, -tx, -ty, r1))
        return 0;
    int n = 0;
    for (int i = 0; i < 2; i++) {
        double sep = nx * (seg[i].x - r0.x) + ny * (seg[i].y - r0.y);
        if (sep > CONTACT_SLOP)
            continue;
        /* Midway between the incident point and the reference face. */
        out[n++] = (flat_contact){seg[i].x - 0.5 * sep * nx, seg[i].y - 0.5 * sep * ny,
                                  on_b ? nx : -nx, on_b ? ny : -ny, -sep};
    }
    return n;
}

/* Keeps the deepest contacts when there are more than fit. */
static void keep(flat_contact *out, int *n, flat_contact c)
{
    if (*n < PLANT_PAIR_CONTACTS) {
        out[(*n)++] = c;
        return;
    }
    int low = 0;
    for (int i = 1; i < *n; i++)
        if (out[i].depth < out[low].depth)
            low = i;
    if (c.depth > out[low].depth)
        out[low] = c;
}

static bool boxes_meet(const double a[4], const double b[4])
{
    return a[0] <= b[2] + CONTACT_SLOP && b[0] <= a[2] + CONTACT_SLOP &&
           a[1] <= b[3] + CONTACT_SLOP && b[1] <= a[3] + CONTACT_SLOP;
}

static int shape_contacts(const plant_shape *a, const plant_shape *b, flat_contact *out)
{
    int n = 0;
    if (!boxes_meet(a->all, b->all))
        return 0;
    for (int i = 0; i < a->npieces; i++)
        for (int j = 0; j < b->npieces; j++) {
            if (!boxes_meet(a->box[i], b->box[j]))
                continue;
            piece pa = {a->v + a->start[i], a->start[i + 1] - a->start[i]};
            piece pb = {b->v + b->start[j], b->start[j + 1] - b->start[j]};
            flat_contact fc[2];
            int k = manifold(pa, pb, fc);
            for (int c = 0; c < k; c++)
                keep(out, &n, fc[c]);
        }
    return n;
}

static int grow(plant_world *p, int more)
{
    if (p->ncontacts + more <= p->cap)
        return 0;
    int cap = p->cap ? p->cap : 16;
    while (cap < p->ncontacts + more)
        cap *= 2;
    plant_contact *c = realloc(p->contacts, sizeof *c * (size_t)cap);
    if (!c)
        return -1;
    p->contacts = c;
    p->cap = cap;
    return 0;
}

/* Zone of a world-frame outward normal on robot r. */
static int zone_on(const plant_robot *r, double nx, double ny)
{
    const dReal *rot = dBodyGetRotation(r->chassis);
    double yaw = atan2(rot[4], rot[0]), c = cos(yaw), s = sin(yaw);
    return plant_zone_of(c * nx + s * ny, -s * nx + c * ny);
}

/*
 * Whether a contact still apart (depth < 0) can close in the coming step:
 * at its normal approach speed it would cover the gap within two steps (a
 * margin for the step's acceleration). One that cannot carries no force
 * this step, and its rows would only make ODE's LCP degenerate (two idle
 * contacts side by side on a wall).
 */
static bool closing(const plant_world *p, int a, int b, const flat_contact *fc, double z)
{
    dVector3 va, vb = {0, 0, 0, 0};
    dBodyGetPointVel(p->robots[a].chassis, fc->x, fc->y, z, va);
    if (b >= 0)
        dBodyGetPointVel(p->robots[b].chassis, fc->x, fc->y, z, vb);
    /* The normal points into robot a: it approaches when it moves against it. */
    double approach = -((va[0] - vb[0]) * fc->nx + (va[1] - vb[1]) * fc->ny);
    return 2.0 * approach * p->def.dt >= -fc->depth;
}

static int add_pair(plant_world *p, int a, int b, const plant_shape *other, double z, double mu)
{
    plant_robot *ra = &p->robots[a];
    flat_contact fc[PLANT_PAIR_CONTACTS];
    int k = shape_contacts(&ra->wshape, other, fc);
    if (!k)
        return 0;
    if (grow(p, k))
        return -1;
    for (int i = 0; i < k; i++) {
        if (fc[i].depth < 0 && !closing(p, a, b, &fc[i], z))
            continue;
        plant_contact *c = &p->contacts[p->ncontacts++];
        memset(c, 0, sizeof *c);
        c->a = a;
        c->b = b;
        c->pos[0] = fc[i].x;
        c->pos[1] = fc[i].y;
        c->pos[2] = z;
        c->normal[0] = fc[i].nx;
        c->normal[1] = fc[i].ny;
        c->depth = fc[i].depth;
        c->mu = mu;
        c->zone_a = zone_on(ra, -fc[i].nx, -fc[i].ny);
        c->zone_b = b >= 0 ? zone_on(&p->robots[b], fc[i].nx, fc[i].ny) : 0;
    }
    return 0;
}

int plant_collide(plant_world *p, char *err, size_t errlen)
{
    const world_db *w = p->world;
    p->ncontacts = 0;
    for (int i = 0; i < p->nrobots; i++) {
        plant_robot *r = &p->robots[i];
        double o[3], yaw;
        plant_robot_origin(r, o, &yaw);
        plant_shape_place(&r->wshape, &r->shape, o[0], o[1], yaw);
        p->robot_z[i] = o[2];
    }
    int status = 0;
    for (int i = 0; !status && i < p->nrobots; i++) {
        const plant_robot *r = &p->robots[i];
        double lo = p->robot_z[i] + r->bottom, hi = p->robot_z[i] + r->top;
        for (int j = 0; !status && j < w->nobstacles; j++) {
            /* Most obstacles are far: their boxes tell before anything else. */
            if (!boxes_meet(r->wshape.all, p->obstacles[j].all))
                continue;
            const world_obstacle *o = &w->obstacles[j];
            double zl = fmax(lo, o->z_bottom), zh = fmin(hi, o->z_top);
            if (zl < zh)
                status = add_pair(p, i, -1, &p->obstacles[j], 0.5 * (zl + zh),
                                  w->materials[o->material].friction);
        }
        for (int j = i + 1; !status && j < p->nrobots; j++) {
            const plant_robot *q = &p->robots[j];
            double zl = fmax(lo, p->robot_z[j] + q->bottom);
            double zh = fmin(hi, p->robot_z[j] + q->top);
            if (zl < zh)
                status = add_pair(p, i, j, &q->wshape, 0.5 * (zl + zh), p->def.robot_friction);
        }
    }
    if (status) {
        snprintf(err, errlen, "plant: out of memory for chassis contacts");
        return -1;
    }
    /* The depth ODE corrects at PLANT_PUSH_OUT m/s (k depth, k = erp / dt as
       ODE works it out); a deeper contact is given that depth, as ODE's own
       cap would do it (the world's cap is off: it would hold the tyres too). */
    double k = (1.0 / p->def.dt) * p->bumper_erp;
    /* Joints only now: the array no longer moves under their feedback pointers. */
    for (int i = 0; i < p->ncontacts; i++) {
        plant_contact *pc = &p->contacts[i];
        dContact c;
        memset(&c, 0, sizeof c);
        c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        c.surface.mu = pc->mu;
        c.surface.soft_erp = p->bumper_erp;
        c.surface.soft_cfm = p->bumper_cfm;
        memcpy(c.geom.pos, pc->pos, sizeof pc->pos);
        memcpy(c.geom.normal, pc->normal, sizeof pc->normal);
        c.geom.depth = k * pc->depth > PLANT_PUSH_OUT ? PLANT_PUSH_OUT / k : pc->depth;
        dJointID j = dJointCreateContact(p->ode, p->group, &c);
        dJointAttach(j, p->robots[pc->a].chassis, pc->b >= 0 ? p->robots[pc->b].chassis : 0);
        dJointSetFeedback(j, &pc->fb);
    }
    return 0;
}

void plant_collide_feedback(plant_world *p)
{
    for (int i = 0; i < p->ncontacts; i++) {
        const plant_contact *c = &p->contacts[i];
        const dReal *f = c->fb.f1;
        double fn = fmax(f[0] * c->normal[0] + f[1] * c->normal[1] + f[2] * c->normal[2], 0.0);
        bool touching = c->depth > 0 || fn > 0;
        plant_robot *a = &p->robots[c->a];
        a->bumper[c->zone_a] |= touching;
        a->bumper_force[c->zone_a] += fn;
        if (c->b >= 0) {
            plant_robot *b = &p->robots[c->b];
            b->bumper[c->zone_b] |= touching;
            b->bumper_force[c->zone_b] += fn;
        }
    }
}
