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
 * judged by the robot's outward normal there. A wheel's disc meets the
 * obstacles the same way (wheel_pair).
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
/* Speed (m/s) at which robot a at a world point approaches robot b (b < 0:
   an obstacle) along the normal n pointing into a. */
static double closing_speed(const plant_world *p, int a, int b, const double pos[3],
                            const double n[3])
{
    dVector3 va, vb = {0, 0, 0, 0};
    dBodyGetPointVel(p->robots[a].chassis, pos[0], pos[1], pos[2], va);
    if (b >= 0)
        dBodyGetPointVel(p->robots[b].chassis, pos[0], pos[1], pos[2], vb);
    return -((va[0] - vb[0]) * n[0] + (va[1] - vb[1]) * n[1] + (va[2] - vb[2]) * n[2]);
}

static bool closing(const plant_world *p, int a, int b, const flat_contact *fc, double z)
{
    double pos[3] = {fc->x, fc->y, z}, n[3] = {fc->nx, fc->ny, 0};
    /* The normal points into robot a: it approaches when it moves against it. */
    return 2.0 * closing_speed(p, a, b, pos, n) * p->def.dt >= -fc->depth;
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
    int first = p->ncontacts;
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
    for (int i = first; i < p->ncontacts; i++)
        p->contacts[i].pair = p->ncontacts - first;
    return 0;
}

/* A bumper's spring, or none (travel 0: the rigid chassis). */
typedef struct bumper_spring {
    double k, c, travel; /* N/m, N s/m, m */
} bumper_spring;

static bumper_spring bumper_of(const plant_robot *r)
{
    const world_bumper_def *b = &r->par.bumper;
    return b->travel > 0 ? (bumper_spring){b->stiffness, b->damping, b->travel}
                         : (bumper_spring){0, 0, 0};
}

/*
 * The spring and damper of one chassis contact, as ODE's ERP and CFM, with
 * its depth. Over a bumper's travel, the bumper's spring and damper (two
 * robots' bumpers in series, each closing its switch at its own share of
 * the compression); beyond it, the end stop: the rigid chassis' contact
 * (plant_def's bumper_stiffness and damping) on top of the bumper's force
 * at full travel. The part beyond the travel (all of it for a rigid chassis)
 * is corrected at PLANT_PUSH_OUT m/s at most (k depth, k = erp / dt as ODE
 * works it out), as ODE's own cap would do it (the world's cap is off: it
 * would hold the tyres too).
 */
static void contact_spring(const plant_world *p, plant_contact *pc, dContact *c)
{
    double dt = p->def.dt;
    bumper_spring a = pc->zone_a < 0 ? (bumper_spring){0, 0, 0} : bumper_of(&p->robots[pc->a]);
    bumper_spring b = pc->b >= 0 ? bumper_of(&p->robots[pc->b]) : (bumper_spring){0, 0, 0};
    bumper_spring s = a.travel > 0 ? a : b;
    /* The pair's contacts share the bumper (a face pressed flat: two). */
    s.k /= pc->pair;
    s.c /= pc->pair;
    /* The share of the compression each bumper takes. */
    double share_a = a.travel > 0 ? 1 : 0, share_b = 1 - share_a;
    if (a.travel > 0 && b.travel > 0) {
        s = (bumper_spring){a.k * b.k / (a.k + b.k) / pc->pair, 0, a.travel + b.travel};
        if (a.c > 0 && b.c > 0)
            s.c = a.c * b.c / (a.c + b.c) / pc->pair;
        share_a = b.k / (a.k + b.k);
        share_b = 1 - share_a;
    }
    double d = pc->depth;
    pc->share_a = a.travel > 0 ? share_a : 0;
    pc->share_b = b.travel > 0 ? share_b : 0;
    if (s.travel > 0 && d <= s.travel) {
        /* ODE's step is implicit Euler, which damps a spring by k dt / 2
           more than its damper: taken off, the rebound does not depend on
           the step (to 0.2 mm after a 1 m/s hit, 1 against 2 kHz). */
        double damp = fmax(s.c - 0.5 * dt * s.k, 0.0);
        c->surface.soft_erp = dt * s.k / (dt * s.k + damp);
        c->surface.soft_cfm = 1.0 / (dt * s.k + damp);
        c->geom.depth = d;
        /* The foam gives along its face as across it: the friction rows
           have the same compliance (two contacts side by side on a wall
           otherwise make ODE's LCP degenerate while their force is small). */
        c->surface.mode |= dContactSlip1 | dContactSlip2;
        c->surface.slip1 = c->surface.slip2 = c->surface.soft_cfm;
        return;
    }
    double k = (1.0 / dt) * p->bumper_erp, k_stop = p->def.bumper_stiffness;
    double excess = d - s.travel;
    c->surface.soft_erp = p->bumper_erp;
    c->surface.soft_cfm = p->bumper_cfm;
    c->geom.depth = fmin(excess, PLANT_PUSH_OUT / k) + s.k * s.travel / k_stop;
}

/*
 * A wheel's disc against an obstacle: seen from above, a rectangle along
 * the rolling direction, as long as the disc's chord at the height where it
 * meets the obstacle (its centre's height when the obstacle spans it, else
 * the obstacle's edge nearest to it: a kerb below the axle meets the disc at
 * its top edge) and as wide as the wheel. Its contacts are rigid (the
 * chassis' contact, no bumper's) and press no bumper switch; a wheel does
 * not climb what it meets.
 */
static int wheel_pair(plant_world *p, int a, const plant_wheel *w, const double pos[3],
                      const double fdir[3], int j)
{
    const world_obstacle *o = &p->world->obstacles[j];
    const plant_robot *r = &p->robots[a];
    double cz = pos[2] + w->radius;
    double dz = o->z_top < cz ? cz - o->z_top : o->z_bottom > cz ? o->z_bottom - cz : 0;
    if (o->z_top <= pos[2] || dz >= w->radius)
        return 0;
    double half = sqrt(w->radius * w->radius - dz * dz), hw = 0.5 * r->par.ch.wheel_width;
    double lx = -fdir[1], ly = fdir[0];
    world_vec2 v[4];
    int start[2] = {0, 4};
    for (int k = 0; k < 4; k++) {
        double s = k == 1 || k == 2 ? 1 : -1, t = k >= 2 ? 1 : -1;
        v[k] = (world_vec2){pos[0] + s * half * fdir[0] + t * hw * lx,
                            pos[1] + s * half * fdir[1] + t * hw * ly};
    }
    plant_shape disc = {.npieces = 1, .start = start, .v = v};
    disc.all[0] = disc.all[2] = v[0].x;
    disc.all[1] = disc.all[3] = v[0].y;
    for (int k = 1; k < 4; k++) {
        disc.all[0] = fmin(disc.all[0], v[k].x);
        disc.all[1] = fmin(disc.all[1], v[k].y);
        disc.all[2] = fmax(disc.all[2], v[k].x);
        disc.all[3] = fmax(disc.all[3], v[k].y);
    }
    disc.box = &disc.all;
    flat_contact fc[PLANT_PAIR_CONTACTS];
    int n = shape_contacts(&disc, &p->obstacles[j], fc);
    if (n && grow(p, n))
        return -1;
    for (int i = 0; i < n; i++) {
        if (fc[i].depth < 0 && !closing(p, a, -1, &fc[i], cz - dz))
            continue;
        plant_contact *c = &p->contacts[p->ncontacts++];
        *c = (plant_contact){.a = a,
                             .b = -1,
                             .pos = {fc[i].x, fc[i].y, cz - dz},
                             .normal = {fc[i].nx, fc[i].ny, 0},
                             .depth = fc[i].depth,
                             .mu = p->world->materials[o->material].friction,
                             .zone_a = -1,
                             .pair = 1};
    }
    return 0;
}

/* The wheels' discs of robot a against the obstacles near them (the box of
   all four first). */
static int wheel_pairs(plant_world *p, int a)
{
    const plant_robot *r = &p->robots[a];
    /* Most robots are far from every obstacle: a box round the chassis'
       centre tells before the wheels are placed. */
    const dReal *c = dBodyGetPosition(r->chassis);
    double near[4] = {c[0] - r->wheel_reach, c[1] - r->wheel_reach, c[0] + r->wheel_reach,
                      c[1] + r->wheel_reach};
    int j = 0;
    while (j < p->world->nobstacles && !boxes_meet(near, p->obstacles[j].all))
        j++;
    if (j == p->world->nobstacles)
        return 0;
    double pos[PLANT_WHEELS][3], fdir[PLANT_WHEELS][3], depth;
    double box[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
    for (int k = 0; k < PLANT_WHEELS; k++) {
        const plant_wheel *w = &r->wheel[k];
        plant_wheel_contact_point(r, w, pos[k], fdir[k], &depth);
        double reach = w->radius + r->par.ch.wheel_width;
        box[0] = fmin(box[0], pos[k][0] - reach);
        box[1] = fmin(box[1], pos[k][1] - reach);
        box[2] = fmax(box[2], pos[k][0] + reach);
        box[3] = fmax(box[3], pos[k][1] + reach);
    }
    for (; j < p->world->nobstacles; j++) {
        if (!boxes_meet(box, p->obstacles[j].all))
            continue;
        for (int k = 0; k < PLANT_WHEELS; k++)
            if (wheel_pair(p, a, &r->wheel[k], pos[k], fdir[k], j))
                return -1;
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
        if (!status)
            status = wheel_pairs(p, i);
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
    /* Joints only now: the array no longer moves under their feedback pointers. */
    for (int i = 0; i < p->ncontacts; i++) {
        plant_contact *pc = &p->contacts[i];
        dContact c;
        memset(&c, 0, sizeof c);
        c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        c.surface.mu = pc->mu;
        memcpy(c.geom.pos, pc->pos, sizeof pc->pos);
        memcpy(c.geom.normal, pc->normal, sizeof pc->normal);
        contact_spring(p, pc, &c);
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
        /* A bumper's switch closes at its switch_travel, judged at the end
           of the step (the depth of its start, moved at the closing speed). */
        double d = 0;
        if (c->share_a > 0 || c->share_b > 0)
            d = c->depth + p->def.dt * closing_speed(p, c->a, c->b, c->pos, c->normal);
        plant_robot *a = &p->robots[c->a];
        if (c->zone_a < 0)
            continue;
        a->bumper[c->zone_a] |=
            c->share_a > 0 ? c->share_a * d >= a->par.bumper.switch_travel && touching : touching;
        a->bumper_force[c->zone_a] += fn;
        if (c->b >= 0) {
            plant_robot *b = &p->robots[c->b];
            b->bumper[c->zone_b] |= c->share_b > 0
                                        ? c->share_b * d >= b->par.bumper.switch_travel && touching
                                        : touching;
            b->bumper_force[c->zone_b] += fn;
        }
    }
}
