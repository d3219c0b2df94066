/*
 * serve_priv.h - inside the module server, private to sim/serve/: the
 * messages a module sends, parsed and checked (serve_msg.c, the fuzz
 * target's entry), the tick written (serve_tick.c), the calls applied
 * (serve_apply.c), the processes (serve_proc.c).
 */
#ifndef MARIE_SERVE_PRIV_H
#define MARIE_SERVE_PRIV_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "serve.h"

/* What a tick carries (hello's `subscribe`), one bit each. */
enum {
    SV_SUB_POSE = 1u << 0,
    SV_SUB_STATUS = 1u << 1,
    SV_SUB_EVENTS = 1u << 2,
    SV_SUB_SENSORS = 1u << 3,
    SV_SUB_PMC = 1u << 4,
    SV_SUB_TRUTH = 1u << 5,
    SV_SUB_DEFAULT = SV_SUB_POSE | SV_SUB_STATUS | SV_SUB_EVENTS,
};

#define SV_MAX_CALLS 64
#define SV_MAX_PATTERNS 32
#define SV_LOG_MAX 1000

typedef enum sv_call_kind {
    SV_BICYCLE,
    SV_WHEELCHAIR,
    SV_STOP,
    SV_RESET,
    SV_SET_POSE,
    SV_PMC,
} sv_call_kind;

typedef enum sv_pmc_fn {
    SV_PMC_SET_FILTER,
    SV_PMC_LOAD_TRAJECTORY,
    SV_PMC_START,
    SV_PMC_STOP,
    SV_PMC_DEFINE_HOME,
    SV_PMC_SET_INDEX_POSITION,
    SV_PMC_SET_BREAKPOINT,
    SV_PMC_SET_POSITION_ERROR_LIMIT,
    SV_PMC_RESET_STATUS,
} sv_pmc_fn;

/* One call of a reply, its fields in SI units (docs/protocol.md). */
typedef struct sv_call {
    sv_call_kind kind;
    sv_pmc_fn fn;                        /* SV_PMC */
    vcart_bicycle_segment bicycle;       /* SV_BICYCLE */
    vcart_wheelchair_segment wheelchair; /* SV_WHEELCHAIR */
    double acceleration;                 /* m/s^2, SV_STOP */
    unsigned exceptions;                 /* VCART_EXC_*, SV_RESET */
    double x, y, theta;                  /* m, m, rad, SV_SET_POSE */
    int axis;                            /* the pmc calls' */
    unsigned axis_mask;
    pmc_filter filter;
    pmc_trajectory trajectory;
    pmc_stop_kind stop_kind;
    int32_t position; /* ticks, set_breakpoint */
    bool relative;
    int32_t ticks; /* set_position_error_limit */
    bool stop;
    uint8_t bits; /* reset_status */
} sv_call;

/* The longest line a console's command carries, with its NUL. */
#define SV_LINE_MAX 4096

typedef enum sv_msg_type { SV_HELLO, SV_REPLY, SV_BYE, SV_CONSOLE, SV_COMMAND } sv_msg_type;

/* A module's message, checked. */
typedef struct sv_msg {
    sv_msg_type type;
    /* hello */
    char name[WORLD_NAME_MAX];
    char robot[WORLD_NAME_MAX]; /* "" when not given */
    bool has_rate, has_latency, has_phase;
    double rate, latency, phase; /* Hz, s, s */
    unsigned subscribe;          /* SV_SUB_* */
    int npatterns;               /* 0: every sensor */
    char patterns[SV_MAX_PATTERNS][WORLD_NAME_MAX];
    /* reply */
    long long seq;
    int ncalls;
    sv_call calls[SV_MAX_CALLS];
    bool has_log;
    char log[SV_LOG_MAX + 1];
    /* command: one line of text, no newline */
    char line[SV_LINE_MAX];
} sv_msg;

/*
 * Parses and checks one message of len bytes (no NUL needed). 0; or -1
 * with the protocol's error code ("oversized", "malformed", "invalid") in
 * *code and what is wrong, naming the field and the limit, in err.
 */
int sv_parse(const char *buf, size_t len, sv_msg *out, const char **code, char *err, size_t errlen);

/* A text buffer that grows (from malloc), up to a limit; once over it, or
   out of memory, it stays failed. */
typedef struct sv_buf {
    char *p;
    size_t len, cap, limit;
    bool failed;
} sv_buf;

void sv_put(sv_buf *b, const char *s, size_t n);
void sv_puts(sv_buf *b, const char *s);
void sv_printf(sv_buf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A number as JSON: shortest exact form (%.17g), null for NaN or infinity. */
void sv_num(sv_buf *b, double v);
/* A string as JSON, quoted and escaped. */
void sv_str(sv_buf *b, const char *s);

/* One board axis's registers at a tick (what pmc_read_*() return). */
typedef struct sv_pmc_axis {
    int32_t position, desired_position, integration_sum, index_position; /* ticks */
    double velocity, desired_velocity;                                   /* ticks/s */
    double output;                                                       /* -1..1 */
    uint8_t status;
    pmc_filter filter;
} sv_pmc_axis;

/* Reads every axis of a board. */
void sv_read_pmc(const pmc_board *b, sv_pmc_axis out[PMC_AXES]);

/* What a tick carries for one module, besides its controller input. */
typedef struct sv_tick_def {
    long long seq;
    unsigned subscribe; /* SV_SUB_* */
    int npatterns;
    const char (*patterns)[WORLD_NAME_MAX];
    const sv_pmc_axis *pmc; /* PMC_AXES of them, or NULL */
    const char *refused;    /* JSON items of the previous reply's refusals, or "" */
} sv_tick_def;

/* Writes the tick message (docs/protocol.md) into b. */
void sv_write_tick(sv_buf *b, sim_instance *s, const sim_controller_input *in,
                   const sv_tick_def *def);

/* Runs a reply's calls on the robot's cart and board, in order; each one
   refused is appended to refused as a JSON object (comma-separated). */
void sv_apply(sim_instance *s, int robot, const sv_msg *m, sv_buf *refused);

/* --- processes (serve_proc.c) --- */

/*
 * Starts a module's command (argv[0] found as execvp does) with
 * MARIE_ENDPOINT, MARIE_MODULE and MARIE_ROBOT added to the environment,
 * stdin from /dev/null, stdout and stderr into outfd. Its pid, or -1 with
 * the reason in err.
 */
pid_t sv_spawn(char *const *argv, const char *endpoint, const char *module, const char *robot,
               int outfd, char *err, size_t errlen);

/* 1 once pid has ended (reaped), with "exited with status N" or "killed by
   signal N" in why; 0 while it runs. */
int sv_reaped(pid_t pid, char *why, size_t len);

/* Ends pid if it has not: waits grace seconds, then SIGTERM, grace more,
   then SIGKILL; reaps it. */
void sv_end_process(pid_t pid, double grace);

/* Wall clock, s (CLOCK_MONOTONIC). */
double sv_wall(void);

/* Names of the bumper zones and exceptions, in bit order (VCART_EXC_*). */
extern const char *const sv_exception_names[5];

#endif
