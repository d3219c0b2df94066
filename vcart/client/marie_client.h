/*
 * marie_client.h - the C client of marie's module protocol
 * (docs/protocol.md): a module, a program of its own, drives a simulated
 * robot through the very calls of vcart.h and pmc.h that it makes on the
 * real cart.
 *
 * The client hands out proxy handles (mc_vcart(), mc_pmc()) on which it
 * implements the calls a module makes: commands (vcart_bicycle(),
 * vcart_wheelchair(), vcart_stop(), vcart_reset(), vcart_set_pose(), the
 * pmc driver's commands) are checked as far as the client can (NaN, axis,
 * ranges) and queued into the tick's reply, taking effect at the tick's
 * `now`; what the cart or board refuses comes back with the next tick
 * (mc_refused()). Reads (vcart_estimate(), vcart_get_state(),
 * vcart_exceptions(), vcart_poll_event(), vcart_events_lost(),
 * vcart_period(), pmc_read_*(), pmc_get_filter(), pmc_sample_period(),
 * the unit conversions) answer from the tick's inputs, as the cart held
 * them at the tick. A module links this library against the simulator, or
 * libmarie_vcart and the board's driver on the real cart: never both.
 *
 * Units are SI, angles radians, times seconds of simulated time. Calls
 * returning int give 0 (or what is said) and -1 with a message in err.
 */
#ifndef MARIE_CLIENT_H
#define MARIE_CLIENT_H

#include <stdbool.h>
#include <stddef.h>

#include "pmc.h"
#include "vcart.h"

/* What each tick carries (hello's `subscribe`). */
enum {
    MC_SUB_POSE = 1u << 0,    /* dead-reckoned pose */
    MC_SUB_STATUS = 1u << 1,  /* the virtual cart's state */
    MC_SUB_EVENTS = 1u << 2,  /* the cart's events since the previous tick */
    MC_SUB_SENSORS = 1u << 3, /* the robot's sensor readings */
    MC_SUB_PMC = 1u << 4,     /* the board's registers */
    MC_SUB_TRUTH = 1u << 5,   /* ground truth: test harnesses only */
    MC_SUB_DEFAULT = MC_SUB_POSE | MC_SUB_STATUS | MC_SUB_EVENTS,
};

typedef struct mc_client mc_client;

/* How to connect. Start from mc_default_options(). */
typedef struct mc_options {
    const char *endpoint; /* NULL: $MARIE_ENDPOINT */
    const char *name;     /* the module's name in the scenario; NULL: $MARIE_MODULE */
    const char *robot;    /* NULL: the scenario's (else it must agree) */
    double rate;          /* Hz; < 0 (default): the scenario's */
    double latency;       /* s; < 0 (default): the scenario's */
    unsigned subscribe;   /* MC_SUB_* (default MC_SUB_DEFAULT) */
    int nsensors;         /* with MC_SUB_SENSORS: names or wildcards; 0: every sensor */
    const char *const *sensors;
    double timeout; /* s of wall clock to wait for the server (default 3600) */
} mc_options;

mc_options mc_default_options(void);

/* Connects, says hello and waits for the welcome. */
int mc_connect(const mc_options *o, mc_client **out, char *err, size_t errlen);

/*
 * Waits for the next tick: 1 when one came (its inputs are then what the
 * reads answer), 0 when the run ended (mc_end_reason()), -1 on an error
 * (the server's error message for the last reply among them: reply again).
 */
int mc_wait_tick(mc_client *c, char *err, size_t errlen);

/* Sends the tick's reply: the calls queued since the last reply, and
   optionally a line for events.csv (NULL: none). */
int mc_reply(mc_client *c, const char *log, char *err, size_t errlen);

/* Says bye (after the end) and frees the client; safe on NULL. */
void mc_close(mc_client *c);

/* The proxies for the vcart.h and pmc.h calls. */
vcart *mc_vcart(mc_client *c);
pmc_board *mc_pmc(mc_client *c);

/* The tick's number (from 0), when its inputs were read and when its reply
   takes effect (tick + latency), s. */
long long mc_seq(const mc_client *c);
double mc_tick_time(const mc_client *c);
double mc_now(const mc_client *c);

/* What the welcome said: the robot's name, rate (Hz), latency (s),
   duration (s) and the run's seed. */
const char *mc_robot(const mc_client *c);
double mc_rate(const mc_client *c);
double mc_latency(const mc_client *c);
double mc_duration(const mc_client *c);
unsigned long long mc_seed(const mc_client *c);

/* A sensor's reading at the tick, as sensors.jsonl writes it (JSON text,
   valid until the next tick), or NULL when the tick has none. */
const char *mc_sensor_json(mc_client *c, const char *name);
/* One number of it (a top-level key: "range", "t", ...): 0, or -1. */
int mc_sensor_number(const mc_client *c, const char *name, const char *key, double *out);

/* Ground truth at the tick (MC_SUB_TRUTH): 0, or -1 when the tick has none. */
int mc_truth(const mc_client *c, double *x, double *y, double *theta);

/* The calls of the previous reply that the cart or board refused: how
   many, and the i-th one's index in its reply, code and message. */
int mc_refused_count(const mc_client *c);
const char *mc_refused(const mc_client *c, int i, int *index, int *code);

/* Why the run ended (completed, stopped, failed, fault; "" before the end)
   and the simulated time it reached. */
const char *mc_end_reason(const mc_client *c);
double mc_end_time(const mc_client *c);

#endif
