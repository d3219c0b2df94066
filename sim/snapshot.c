/*
 * snapshot.c - the whole state of an instance saved and put back, so that
 * a study can branch a run: every layer's own snapshot (plant, boards,
 * virtual carts, sensors) and the instance's clock, script positions,
 * controllers' schedules with their pending runs, and event counts.
 *
 * A restore first builds everything it will put back, so that a refusal
 * (another world, other controllers) leaves the instance as it was.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_priv.h"

typedef struct saved_ctl {
    bool live;
    int64_t next_tick;
    vcart_event events[SIM_CONTROLLER_EVENTS];
    int nevents;
    long events_lost;
    int count;
    sim_ctl_run *runs; /* count of them, oldest first */
} saved_ctl;

struct sim_snapshot {
    const world_db *w;
    char w_path[WORLD_PATH_MAX];  /* the world's file */
    int nrobots, nctl;
    int64_t t, physics_t;
    bool started;
    long events_total;
    long event_kind_count[SIM_EVENT_NAMES];
    int nother;
    struct {
        char kind[32];
        long count;
    } other[SIM_OTHER_KINDS];
    sim_robot_rt *robots;         /* copies; their pointers are not used */
    bool **cond_met;              /* per robot: copies of its script's condition states */
    plant_snapshot *plant;
    pmc_sim_snapshot **pmc;
    vcart_snapshot **vc;
    sensors_snapshot *sensors;
    saved_ctl *ctl;
};

void sim_snapshot_free(sim_snapshot *snap)
{
    if (!snap)
        return;
    plant_snapshot_free(snap->plant);
    for (int i = 0; i < snap->nrobots; i++) {
        if (snap->pmc)
            pmc_sim_snapshot_free(snap->pmc[i]);
        if (snap->vc)
            vcart_snapshot_free(snap->vc[i]);
    }
    free(snap->pmc);
    free(snap->vc);
    sensors_snapshot_free(snap->sensors);
    for (int i = 0; snap->ctl && i < snap->nctl; i++) {
        for (int k = 0; k < snap->ctl[i].count; k++)
            sim_ctl_run_free(&snap->ctl[i].runs[k]);
        free(snap->ctl[i].runs);
    }
    free(snap->ctl);
    for (int i = 0; snap->cond_met && i < snap->nrobots; i++)
        free(snap->cond_met[i]);
    free(snap->cond_met);
    free(snap->robots);
    free(snap);
}

sim_status sim_save(const sim_instance *s, sim_snapshot **out, char *err, size_t errlen)
{
    if (!s || !out) {
        sim_say(err, errlen, "sim_save: no instance or no place for the snapshot");
        return SIM_E_ARG;
    }
    *out = NULL;
    if (s->status) {
        sim_say(err, errlen, "sim_save: the instance has failed: %s", s->error);
        return SIM_E_STATE;
    }
    sim_snapshot *snap = calloc(1, sizeof *snap);
    if (!snap)
        goto nomem;
    snap->w = s->w;
    snprintf(snap->w_path, sizeof snap->w_path, "%s", s->w->path);
    snap->nrobots = s->nrobots;
    snap->nctl = s->nctl;
    snap->t = s->t;
    snap->physics_t = s->physics_t;
    snap->started = s->started;
    snap->events_total = s->events_total;
    memcpy(snap->event_kind_count, s->event_kind_count, sizeof snap->event_kind_count);
    snap->nother = s->nother;
    memcpy(snap->other, s->other, sizeof snap->other);
    size_t nr = (size_t)(s->nrobots ? s->nrobots : 1);
    snap->robots = malloc(sizeof *snap->robots * nr);
    snap->pmc = calloc(nr, sizeof *snap->pmc);
    snap->vc = calloc(nr, sizeof *snap->vc);
    snap->ctl = calloc((size_t)(s->nctl ? s->nctl : 1), sizeof *snap->ctl);
    if (!snap->robots || !snap->pmc || !snap->vc || !snap->ctl)
        goto nomem;
    memcpy(snap->robots, s->robots, sizeof *snap->robots * (size_t)s->nrobots);
    if (!(snap->cond_met = calloc(nr, sizeof *snap->cond_met)))
        goto nomem;
    for (int i = 0; i < s->nrobots; i++) {
        const sim_robot_rt *r = &s->robots[i];
        if (!r->cond_met || !r->script || r->script->ncommands <= 0)
            continue;
        size_t n = (size_t)r->script->ncommands;
        if (!(snap->cond_met[i] = malloc(sizeof(bool) * n)))
            goto nomem;
        memcpy(snap->cond_met[i], r->cond_met, sizeof(bool) * n);
    }
    if (!(snap->plant = plant_save(s->plant)) || !(snap->sensors = sensors_save(s->sensors)))
        goto nomem;
    for (int i = 0; i < s->nrobots; i++)
        if (!(snap->pmc[i] = pmc_sim_save(s->robots[i].pmc)) ||
            !(snap->vc[i] = vcart_save(s->robots[i].vc)))
            goto nomem;
    for (int i = 0; i < s->nctl; i++) {
        const sim_ctl *c = &s->ctl[i];
        saved_ctl *d = &snap->ctl[i];
        d->live = c->live;
        d->next_tick = c->next_tick;
        memcpy(d->events, c->events, sizeof d->events);
        d->nevents = c->nevents;
        d->events_lost = c->events_lost;
        if (c->count) {
            d->runs = calloc((size_t)c->count, sizeof *d->runs);
            if (!d->runs)
                goto nomem;
            for (int k = 0; k < c->count; k++) {
                d->count = k + 1;
                if (sim_ctl_run_copy(&d->runs[k], &c->ring[(c->head + k) % c->cap]))
                    goto nomem;
            }
        }
    }
    *out = snap;
    return SIM_OK;
nomem:
    sim_snapshot_free(snap);
    sim_say(err, errlen, "sim_save: out of memory");
    return SIM_E_NOMEM;
}

sim_status sim_restore(sim_instance *s, const sim_snapshot *snap, char *err, size_t errlen)
{
    if (!s || !snap) {
        sim_say(err, errlen, "sim_restore: no instance or no snapshot");
        return SIM_E_ARG;
    }
    /* The same world, or another copy of the same file (the plant and the
       sensors check their own parts further). */
    bool same = snap->w == s->w;
    if (!same && snap->nrobots == s->nrobots && !strcmp(snap->w_path, s->w->path))
        same = true;
    if (!same || snap->nrobots != s->nrobots) {
        sim_say(err, errlen, "sim_restore: the snapshot is of another world");
        return SIM_E_ARG;
    }
    if (snap->nctl != s->nctl) {
        sim_say(err, errlen,
                 "sim_restore: the snapshot has %d controllers, the instance %d: add the same "
                 "controllers in the same order first", snap->nctl, s->nctl);
        return SIM_E_ARG;
    }
    for (int i = 0; i < s->nctl; i++)
        if (snap->ctl[i].live != s->ctl[i].live || snap->ctl[i].count > s->ctl[i].cap) {
            sim_say(err, errlen, "sim_restore: controller %d ('%s') differs from the saved one",
                     i, s->ctl[i].name);
            return SIM_E_ARG;
        }
    /* The layers refuse a snapshot of another make before changing anything;
       the sensors go first, as the one most likely to differ (run-time mounts). */
    char msg[512];
    if (sensors_restore(s->sensors, snap->sensors, msg, sizeof msg) ||
        plant_restore(s->plant, snap->plant, msg, sizeof msg)) {
        sim_say(err, errlen, "sim_restore: %s", msg);
        return SIM_E_ARG;
    }
    for (int i = 0; i < s->nrobots; i++)
        if (pmc_sim_restore(s->robots[i].pmc, snap->pmc[i], msg, sizeof msg) ||
            vcart_restore(s->robots[i].vc, snap->vc[i], msg, sizeof msg)) {
            sim_say(err, errlen, "sim_restore: robot %s: %s", s->w->robots[i].name, msg);
            sim_fail(s, SIM_E_RUNTIME, "%s", err);
            return SIM_E_RUNTIME;
        }
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        pmc_board *pmc = r->pmc;
        vcart *vc = r->vc;
        const sim_robot_script *script = r->script;
        bool *cond_met = r->cond_met;
        *r = snap->robots[i];
        r->pmc = pmc;
        r->vc = vc;
        r->script = script;
        r->cond_met = cond_met;
        if (cond_met && snap->cond_met[i])
            memcpy(cond_met, snap->cond_met[i], sizeof(bool) * (size_t)script->ncommands);
        r->link.plant = s->plant;
    }
    for (int i = 0; i < s->nctl; i++) {
        sim_ctl *c = &s->ctl[i];
        const saved_ctl *d = &snap->ctl[i];
        c->next_tick = d->next_tick;
        memcpy(c->events, d->events, sizeof c->events);
        c->nevents = d->nevents;
        c->events_lost = d->events_lost;
        c->head = 0;
        c->count = 0;
        for (int k = 0; k < d->count; k++) {
            if (sim_ctl_run_copy(&c->ring[k], &d->runs[k])) {
                sim_fail(s, SIM_E_NOMEM, "sim_restore: out of memory");
                sim_say(err, errlen, "sim_restore: out of memory");
                return SIM_E_NOMEM;
            }
            c->count++;
        }
    }
    s->t = snap->t;
    s->physics_t = snap->physics_t;
    s->started = snap->started;
    s->events_total = snap->events_total;
    memcpy(s->event_kind_count, snap->event_kind_count, sizeof s->event_kind_count);
    s->nother = snap->nother;
    memcpy(s->other, snap->other, sizeof s->other);
    /* A snapshot is taken of a healthy instance: a branch that failed is
       healthy again. */
    s->status = SIM_OK;
    s->error[0] = '\0';
    /* Writers sample from the first of their instants after the restored one. */
    for (int i = 0; i < s->nwriters; i++) {
        sim_writer *wr = s->writers[i];
        if (wr->period == INT64_MAX)
            continue;
        wr->next = s->started ? (s->t / wr->period + 1) * wr->period : 0;
    }
    return SIM_OK;
}
