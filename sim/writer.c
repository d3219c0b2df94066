/*
 * writer.c - writers attached to an instance: sampled at their own rates
 * after everything else of an instant, handed every reading and every
 * event as they come, closed by their owner.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_priv.h"

sim_writer *sim_writer_create(const sim_writer_def *def)
{
    if (!def || !isfinite(def->rate) || def->rate < 0)
        return NULL;
    sim_writer *wr = calloc(1, sizeof *wr);
    if (!wr)
        return NULL;
    wr->def = *def;
    snprintf(wr->name, sizeof wr->name, "%s", def->name ? def->name : "writer");
    wr->def.name = wr->name;
    wr->period = def->rate > 0 && def->on_sample ? sim_ns(1.0 / def->rate) : INT64_MAX;
    if (wr->period <= 0)
        wr->period = 1;
    return wr;
}

sim_status sim_attach_writer(sim_instance *s, sim_writer *wr, char *err, size_t errlen)
{
    if (!s || !wr) {
        sim_say(err, errlen, "no instance or no writer");
        return SIM_E_ARG;
    }
    if (wr->owner) {
        sim_say(err, errlen, "writer '%s' is attached already", wr->name);
        return SIM_E_STATE;
    }
    if (s->nwriters == s->capwriters) {
        int cap = s->capwriters ? 2 * s->capwriters : 8;
        sim_writer **w = realloc(s->writers, sizeof *w * (size_t)cap);
        if (!w) {
            sim_say(err, errlen, "out of memory");
            return SIM_E_NOMEM;
        }
        s->writers = w;
        s->capwriters = cap;
    }
    /* Its first sample: the next multiple of its period from now on. */
    int64_t now = s->started ? s->t + 1 : 0;
    wr->next = wr->period == INT64_MAX ? INT64_MAX
                                       : (now + wr->period - 1) / wr->period * wr->period;
    wr->owner = s;
    s->writers[s->nwriters++] = wr;
    return SIM_OK;
}

static void detach(sim_writer *wr)
{
    sim_instance *s = wr->owner;
    if (!s)
        return;
    for (int i = 0; i < s->nwriters; i++)
        if (s->writers[i] == wr) {
            memmove(s->writers + i, s->writers + i + 1,
                    sizeof *s->writers * (size_t)(s->nwriters - i - 1));
            s->nwriters--;
            break;
        }
    wr->owner = NULL;
}

void sim_writers_detach_all(sim_instance *s)
{
    for (int i = 0; i < s->nwriters; i++)
        s->writers[i]->owner = NULL;
    s->nwriters = 0;
}

sim_status sim_writer_close(sim_writer *wr, char *err, size_t errlen)
{
    if (!wr)
        return SIM_E_ARG;
    sim_instance *s = wr->owner;
    detach(wr);
    /* Closed once, whatever the outcome. */
    int (*close)(void *, sim_instance *, char *, size_t) = wr->def.on_close;
    wr->def.on_close = NULL;
    char msg[1024] = "";
    if (close && close(wr->def.ctx, s, msg, sizeof msg)) {
        sim_say(err, errlen, "%s", msg[0] ? msg : wr->name);
        return SIM_E_RUNTIME;
    }
    return SIM_OK;
}

void sim_writer_destroy(sim_writer *wr)
{
    if (!wr)
        return;
    detach(wr);
    if (wr->def.on_free)
        wr->def.on_free(wr->def.ctx);
    free(wr);
}

int64_t sim_writers_due(const sim_instance *s)
{
    int64_t t = INT64_MAX;
    for (int i = 0; i < s->nwriters; i++)
        if (s->writers[i]->next < t)
            t = s->writers[i]->next;
    return t;
}

static void writer_failed(sim_instance *s, const sim_writer *wr, const char *err)
{
    sim_fail(s, SIM_E_RUNTIME, "%s", err[0] ? err : wr->name);
}

void sim_writers_sample(sim_instance *s)
{
    char err[1024];
    for (int i = 0; i < s->nwriters; i++) {
        sim_writer *wr = s->writers[i];
        if (wr->next != s->t)
            continue;
        wr->next += wr->period;
        err[0] = '\0';
        if (!s->status && wr->def.on_sample(wr->def.ctx, s, err, sizeof err))
            writer_failed(s, wr, err);
    }
}

void sim_writers_sensor(sim_instance *s, const sensors_reading *r)
{
    char err[1024];
    for (int i = 0; i < s->nwriters; i++) {
        sim_writer *wr = s->writers[i];
        err[0] = '\0';
        if (wr->def.on_sensor && !s->status && wr->def.on_sensor(wr->def.ctx, s, r, err, sizeof err))
            writer_failed(s, wr, err);
    }
}

void sim_writers_event(sim_instance *s, const sim_event *ev)
{
    char err[1024];
    for (int i = 0; i < s->nwriters; i++) {
        sim_writer *wr = s->writers[i];
        err[0] = '\0';
        if (wr->def.on_event && wr->def.on_event(wr->def.ctx, s, ev, err, sizeof err))
            writer_failed(s, wr, err);
    }
}
