/*
 * client_priv.h - inside the C client, private to vcart/client/: the
 * client's state, shared by the connection (marie_client.c) and the
 * proxies of vcart.h and pmc.h (client_vcart.c, client_pmc.c).
 */
#ifndef MARIE_CLIENT_PRIV_H
#define MARIE_CLIENT_PRIV_H

#include <jansson.h>
#include <stdint.h>

#include "marie_client.h"

#define MC_EVENTS 64

struct vcart {
    struct mc_client *c;
};

struct pmc_board {
    struct mc_client *c;
};

/* One axis's registers at the tick. */
typedef struct mc_axis {
    int32_t position, desired_position, integration_sum, index_position;
    double velocity, desired_velocity, output;
    uint8_t status;
    pmc_filter filter;
} mc_axis;

struct mc_client {
    void *zctx, *sock;
    double timeout;
    char name[128], robot[128];
    double rate, latency, duration, vcart_period, pmc_period;
    unsigned long long seed;
    /* The tick held. */
    json_t *tick;
    bool has_tick, replied;
    long long seq;
    double tick_t, now;
    vcart_pose pose;
    vcart_state state;
    vcart_event queue[MC_EVENTS];
    int qhead, qcount;
    unsigned long lost;
    mc_axis axis[PMC_AXES];
    char *sensor_text;
    /* The reply being made: calls as JSON text, comma-separated. */
    char *calls;
    size_t len, cap;
    int ncalls;
    bool overflow;
    vcart_callback cb;
    void *cbctx;
    char end_reason[16];
    double end_time;
    struct vcart vc;
    struct pmc_board board;
};

/* Appends one call (a JSON object's text) to the reply; -1 when full. */
int mc_queue(struct mc_client *c, const char *call);

/* A number as JSON (shortest exact form) into buf (32 bytes or more). */
void mc_num(char *buf, size_t len, double v);

#endif
