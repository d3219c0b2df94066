/*
 * hold.c - the controller plugin of test_run: at its first step it gives its
 * robot's virtual cart one straight bicycle segment, args.length m at
 * args.velocity m/s, and logs a `controller` event telling what it read of
 * its args: the two numbers and the list args.tags, item by item with its
 * kind. Every later step logs each segment_complete its input carries.
 * args.fail makes init fail with that text; args.step_fail makes the first
 * step fail.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

int marie_controller_abi = SIM_PLUGIN_ABI;

typedef struct hold {
    double length, velocity;   /* m, m/s */
    bool step_fail;
    bool sent;                 /* the segment was given */
    char tags[256];            /* what args.tags held, in words */
} hold;

static const char *kind_word(sim_arg_kind k)
{
    static const char *const words[] = {"null", "bool", "number", "string", "list", "map"};
    return (int)k >= 0 && k <= SIM_ARG_MAP ? words[k] : "?";
}

int marie_controller_init(const sim_plugin_info *info, void **ctx, char *err, size_t errlen)
{
    const sim_arg *fail = sim_arg_get(info->args, "fail");
    if (fail) {
        snprintf(err, errlen, "%s", fail->string ? fail->string : "asked to fail");
        return -1;
    }
    if (info->abi != SIM_PLUGIN_ABI || !info->instance || !info->args ||
        info->args->kind != SIM_ARG_MAP) {
        snprintf(err, errlen, "the plugin info is not what sim.h says");
        return -1;
    }
    hold *h = calloc(1, sizeof *h);
    if (!h) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    if (sim_arg_number(info->args, "length", 1.0, 0.01, 100, &h->length, err, errlen) ||
        sim_arg_number(info->args, "velocity", 0.3, -1, 1, &h->velocity, err, errlen)) {
        free(h);
        return -1;
    }
    const sim_arg *tags = sim_arg_get(info->args, "tags");
    if (!tags || tags->kind != SIM_ARG_LIST) {
        snprintf(err, errlen, "args: 'tags' must be a list");
        free(h);
        return -1;
    }
    size_t used = 0;
    for (int i = 0; i < tags->n && used < sizeof h->tags; i++)
        used += (size_t)snprintf(h->tags + used, sizeof h->tags - used, "%s%s:%s",
                                 i ? " " : "", tags->items[i].string ? tags->items[i].string : "-",
                                 kind_word(tags->items[i].kind));
    const sim_arg *sf = sim_arg_get(info->args, "step_fail");
    h->step_fail = sf && sf->kind == SIM_ARG_BOOL && sf->boolean;
    *ctx = h;
    return 0;
}

int marie_controller_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                          size_t errlen)
{
    hold *h = ctx;
    if (h->step_fail) {
        snprintf(err, errlen, "asked to fail at its step");
        return -1;
    }
    if (h->sent) {
        for (int i = 0; i < in->nevents; i++)
            if (in->events[i].kind == VCART_EV_SEGMENT_COMPLETE)
                sim_log_event(s, in->robot, "controller", "hold: segment complete seen");
        return 0;
    }
    vcart *vc = sim_robot_vcart(s, in->robot);
    if (!vc) {
        snprintf(err, errlen, "robot %d has no virtual cart", in->robot);
        return -1;
    }
    vcart_bicycle_segment seg = {.length = h->length, .velocity = h->velocity,
                                 .acceleration = 0.25, .curvature = 0};
    char msg[256] = "";
    if (vcart_bicycle(vc, &seg, msg, sizeof msg) < 0) {
        snprintf(err, errlen, "the bicycle segment was refused: %s", msg);
        return -1;
    }
    char detail[512];
    snprintf(detail, sizeof detail, "hold: bicycle length=%g velocity=%g at tick %.3f now %.3f; "
             "tags %s", h->length, h->velocity, in->tick, in->now, h->tags);
    sim_log_event(s, in->robot, "controller", detail);
    h->sent = true;
    return 0;
}

void marie_controller_fini(void *ctx)
{
    free(ctx);
}
