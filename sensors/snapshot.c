/*
 * snapshot.c - deep copies of readings, and the state of the sensors of a
 * simulation saved and put back, so that a run can be branched: every
 * sensor slot (mounted or not, on or off, its def when mounted at run time),
 * its noise stream, schedule, latest reading and grid-line memory, the
 * bumpers the plant reported, the present time and the committed robot poses
 * of the scene.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sensors_priv.h"

/* --- readings ----------------------------------------------------------------- */

/* Makes *p hold n items of size sz when it holds have: 0, or -1 (then *p unchanged). */
static int fit(void **p, int have, int n, size_t sz)
{
    if (n <= have && *p)
        return 0;
    void *q = realloc(*p, sz * (size_t)n);
    if (!q)
        return -1;
    *p = q;
    return 0;
}

int sensors_reading_copy(sensors_reading *dst, const sensors_reading *src)
{
    if (!dst || !src)
        return -1;
    if (dst == src)
        return 0;
    int nb = src->nbeams > 0 ? src->nbeams : 0;
    int ne = src->nechoes > 0 ? src->nechoes : 0;
    /* Room first: when it fails, dst is as it was (realloc keeps the values). */
    int have_b = dst->nbeams > 0 ? dst->nbeams : 0;
    int have_e = dst->nechoes > 0 ? dst->nechoes : 0;
    if ((src->ranges && nb && fit((void **)&dst->ranges, have_b, nb, sizeof(double))) ||
        (src->intensities && nb &&
         fit((void **)&dst->intensities, have_b, nb, sizeof(double))) ||
        (src->angles && nb && fit((void **)&dst->angles, have_b, nb, sizeof(double))) ||
        (src->echoes && ne && fit((void **)&dst->echoes, have_e, ne, sizeof(sensors_echo))))
        return -1;
    double *ranges = dst->ranges, *intensities = dst->intensities, *angles = dst->angles;
    sensors_echo *echoes = dst->echoes;
    *dst = *src;
    dst->ranges = ranges;
    dst->intensities = intensities;
    dst->angles = angles;
    dst->echoes = echoes;
    dst->nbeams = nb;
    dst->nechoes = ne;
    if (src->ranges && nb)
        memcpy(ranges, src->ranges, sizeof(double) * (size_t)nb);
    if (src->intensities && nb)
        memcpy(intensities, src->intensities, sizeof(double) * (size_t)nb);
    if (src->angles && nb)
        memcpy(angles, src->angles, sizeof(double) * (size_t)nb);
    if (src->echoes && ne)
        memcpy(echoes, src->echoes, sizeof(sensors_echo) * (size_t)ne);
    return 0;
}

void sensors_reading_free(sensors_reading *r)
{
    if (!r)
        return;
    free(r->ranges);
    free(r->intensities);
    free(r->angles);
    free(r->echoes);
    r->ranges = r->intensities = r->angles = NULL;
    r->echoes = NULL;
    r->nbeams = r->nechoes = 0;
}

/*
 * Puts a saved reading into a sensor's own, whose arrays were sized by the
 * same def (beams, SENSORS_SONAR_MAX_ECHOES): no allocation.
 */
static void reading_assign(sensors_reading *dst, const sensors_reading *src)
{
    double *ranges = dst->ranges, *intensities = dst->intensities, *angles = dst->angles;
    sensors_echo *echoes = dst->echoes;
    int nb = dst->nbeams;
    *dst = *src;
    dst->ranges = ranges;
    dst->intensities = intensities;
    dst->angles = angles;
    dst->echoes = echoes;
    dst->nbeams = nb;
    int n = src->nbeams < nb ? src->nbeams : nb;
    if (ranges && src->ranges && n > 0)
        memcpy(ranges, src->ranges, sizeof(double) * (size_t)n);
    if (intensities && src->intensities && n > 0)
        memcpy(intensities, src->intensities, sizeof(double) * (size_t)n);
    if (angles && src->angles && n > 0)
        memcpy(angles, src->angles, sizeof(double) * (size_t)n);
    int ne = echoes && src->echoes ? src->nechoes : 0;
    ne = ne < SENSORS_SONAR_MAX_ECHOES ? ne : SENSORS_SONAR_MAX_ECHOES;
    ne = ne > 0 ? ne : 0;
    if (ne > 0)
        memcpy(echoes, src->echoes, sizeof(sensors_echo) * (size_t)ne);
    dst->nechoes = ne;
}

/* --- snapshots ---------------------------------------------------------------- */

/* One slot as saved. */
typedef struct snap_slot {
    world_sensor_def def;  /* the def of the slot (the type's or a mounted copy) */
    bool mounted, enabled;
    uint64_t rng;
    double slot;
    int64_t k;
    double next;
    bool has_prev;
    double prev[2];
    sensors_reading r;     /* a copy owning its arrays, when mounted */
} snap_slot;

struct sensors_snapshot {
    uint64_t seed;
    double now;
    int sonar_groups;
    int nrobots;
    int *first;            /* nrobots + 1: robot r's slots are slot[first[r] .. first[r + 1]) */
    int *base;             /* per robot: its type's sensors, the first slots */
    snap_slot *slot;
    bool (*plant_contact)[WORLD_ZONES];
    double (*pose)[3];     /* committed robot poses of the scene */
};

void sensors_snapshot_free(sensors_snapshot *snap)
{
    if (!snap)
        return;
    for (int i = 0; snap->slot && snap->first && i < snap->first[snap->nrobots]; i++)
        sensors_reading_free(&snap->slot[i].r);
    free(snap->first);
    free(snap->base);
    free(snap->slot);
    free(snap->plant_contact);
    free(snap->pose);
    free(snap);
}

sensors_snapshot *sensors_save(const sensors_sim *ss)
{
    if (!ss)
        return NULL;
    const world_db *w = ss->w;
    sensors_snapshot *snap = calloc(1, sizeof *snap);
    if (!snap)
        return NULL;
    size_t nr = (size_t)(w->nrobots > 0 ? w->nrobots : 1);
    snap->seed = ss->seed;
    snap->now = ss->now;
    snap->sonar_groups = ss->sonar_groups;
    snap->nrobots = w->nrobots;
    snap->first = calloc(nr + 1, sizeof *snap->first);
    snap->base = calloc(nr, sizeof *snap->base);
    snap->slot = calloc((size_t)(ss->nslots > 0 ? ss->nslots : 1), sizeof *snap->slot);
    snap->plant_contact = calloc(nr, sizeof *snap->plant_contact);
    snap->pose = calloc(nr, sizeof *snap->pose);
    if (!snap->first || !snap->base || !snap->slot || !snap->plant_contact || !snap->pose) {
        sensors_snapshot_free(snap);
        return NULL;
    }
    /* Until it is filled in, sensors_snapshot_free() sees every (zeroed) slot. */
    snap->first[w->nrobots] = ss->nslots;
    int i = 0;
    for (int r = 0; r < w->nrobots; r++) {
        const sensors_robot *rb = &ss->robots[r];
        snap->first[r] = i;
        snap->base[r] = rb->base;
        for (int j = 0; j < rb->n; j++, i++) {
            const sensors_state *st = rb->st[j];
            snap_slot *s = &snap->slot[i];
            memcpy(&s->def, st->def, sizeof s->def);
            s->mounted = st->mounted;
            s->enabled = st->enabled;
            s->rng = st->rng;
            s->slot = st->slot;
            s->k = st->k;
            s->next = st->next;
            s->has_prev = st->has_prev;
            memcpy(s->prev, st->prev, sizeof s->prev);
            if (st->mounted && sensors_reading_copy(&s->r, &st->r)) {
                sensors_snapshot_free(snap);
                return NULL;
            }
        }
        memcpy(snap->plant_contact[r], ss->plant_contact[r], sizeof snap->plant_contact[r]);
        memcpy(snap->pose[r], sensors_scene_pose(ss->scene, r), sizeof snap->pose[r]);
    }
    snap->first[w->nrobots] = i;
    return snap;
}

/* Checks that snap is of this world and whole: 0, or -1 with why. */
static int check_snapshot(const sensors_sim *ss, const sensors_snapshot *snap, char *err,
                          size_t errlen)
{
    const world_db *w = ss->w;
    if (snap->nrobots != w->nrobots) {
        snprintf(err, errlen, "snapshot of %d robot%s, the simulation has %d: another world",
                 snap->nrobots, snap->nrobots == 1 ? "" : "s", w->nrobots);
        return -1;
    }
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        int n = snap->first[r + 1] - snap->first[r];
        if (snap->base[r] != t->nsensors || n < snap->base[r]) {
            snprintf(err, errlen,
                     "robot '%s': the snapshot has %d sensors of the robot's type, the "
                     "simulation's world %d: another world",
                     w->robots[r].name, snap->base[r], t->nsensors);
            return -1;
        }
        for (int j = 0; j < n; j++) {
            const snap_slot *s = &snap->slot[snap->first[r] + j];
            if (j < t->nsensors && !sensors_def_equal(&s->def, &t->sensors[j])) {
                snprintf(err, errlen,
                         "robot '%s' sensor %d: '%.*s' (%s) in the snapshot is not '%s' "
                         "(%s) of the simulation's world",
                         w->robots[r].name, j, WORLD_NAME_MAX - 1, s->def.name,
                         world_sensor_kind_name(s->def.kind), t->sensors[j].name,
                         world_sensor_kind_name(t->sensors[j].kind));
                return -1;
            }
            char why[384];
            if (j >= t->nsensors && s->mounted &&
                sensors_check_def(w, r, &s->def, why, sizeof why)) {
                snprintf(err, errlen, "snapshot: %s", why);
                return -1;
            }
            if (s->mounted &&
                ((s->def.kind == WORLD_SENSOR_LASER && s->r.nbeams != s->def.u.laser.beams) ||
                 s->r.nechoes > SENSORS_SONAR_MAX_ECHOES || s->r.kind != s->def.kind)) {
                snprintf(err, errlen, "snapshot: robot '%s' sensor '%.*s': the reading does "
                         "not fit its sensor", w->robots[r].name, WORLD_NAME_MAX - 1,
                         s->def.name);
                return -1;
            }
        }
    }
    return 0;
}

int sensors_restore(sensors_sim *ss, const sensors_snapshot *snap, char *err, size_t errlen)
{
    if (!ss || !snap) {
        snprintf(err, errlen, "no %s to restore", ss ? "snapshot" : "sensors");
        return -1;
    }
    if (check_snapshot(ss, snap, err, errlen))
        return -1;
    const world_db *w = ss->w;
    int total = snap->first[w->nrobots];

    /* Everything that can fail first: then the simulation is left as it was. */
    sensors_state **fresh = calloc((size_t)(total > 0 ? total : 1), sizeof *fresh);
    if (!fresh)
        goto oom;
    int beams = 0;
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        sensors_robot *rb = &ss->robots[r];
        int n = snap->first[r + 1] - snap->first[r];
        if (sensors_grow_robot(rb, n))
            goto oom;
        for (int j = 0; j < n; j++) {
            int i = snap->first[r] + j;
            const snap_slot *s = &snap->slot[i];
            const sensors_state *cur = j < rb->n ? rb->st[j] : NULL;
            bool base = j < rb->base;
            /* A sensor with the same def keeps its state object (and its address). */
            if (cur && (s->mounted ? cur->mounted && sensors_def_equal(cur->def, &s->def)
                                   : true))
                continue;
            const world_sensor_def *d = base ? &t->sensors[j] : &s->def;
            char why[384];
            fresh[i] = sensors_state_new(ss, r, j, d, !base, s->mounted, why, sizeof why);
            if (!fresh[i]) {
                snprintf(err, errlen, "restoring the sensors: %s", why);
                goto fail;
            }
            if (s->mounted && d->kind == WORLD_SENSOR_LASER && d->u.laser.beams > beams)
                beams = d->u.laser.beams;
        }
    }
    if (sensors_grow_lists(ss, total) || sensors_grow_beams(ss, beams))
        goto oom;

    /* Nothing fails from here on. */
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        sensors_robot *rb = &ss->robots[r];
        int n = snap->first[r + 1] - snap->first[r];
        for (int j = n; j < rb->n; j++)
            sensors_state_free(rb->st[j]);
        for (int j = 0; j < n; j++) {
            int i = snap->first[r] + j;
            const snap_slot *s = &snap->slot[i];
            if (fresh[i]) {
                if (j < rb->n)
                    sensors_state_free(rb->st[j]);
                rb->st[j] = fresh[i];
                fresh[i] = NULL;
            } else if (!s->mounted) {
                /* Unmounted in the snapshot: only the def (its name) stays. */
                sensors_state *st = rb->st[j];
                sensors_state_clean(st);
                if (j < rb->base) {
                    st->def = &t->sensors[j];
                } else {
                    memcpy(&st->own_def, &s->def, sizeof st->own_def);
                    st->def = &st->own_def;
                }
                st->r.kind = st->def->kind;
            }
            sensors_state *st = rb->st[j];
            st->mounted = s->mounted;
            st->enabled = s->mounted && s->enabled;
            st->rng = s->rng;
            st->slot = s->slot;
            st->k = s->k;
            st->next = s->next;
            st->has_prev = s->has_prev;
            memcpy(st->prev, s->prev, sizeof st->prev);
            if (s->mounted)
                reading_assign(&st->r, &s->r);
        }
        rb->n = n;
        memcpy(ss->plant_contact[r], snap->plant_contact[r], sizeof ss->plant_contact[r]);
    }
    ss->nslots = total;
    ss->seed = snap->seed;
    ss->now = snap->now;
    ss->sonar_groups = snap->sonar_groups;
    sensors_scene_restore_poses(ss->scene, (const double(*)[3])snap->pose);
    sensors_rebuild_lists(ss);
    free(fresh);
    return 0;
oom:
    snprintf(err, errlen, "out of memory restoring the sensors");
fail:
    for (int i = 0; fresh && i < total; i++)
        sensors_state_free(fresh[i]);
    free(fresh);
    return -1;
}
