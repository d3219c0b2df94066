/*
 * pmc_direct.c - a controller plugin that drives the cart's three axes
 * through the PMC driver API alone (pmc.h), as the MARIE cart's low-level
 * software did: the virtual cart is detached, and the plugin loads
 * position-mode trapezoid profiles into the LM628s itself.
 *
 * At init it detaches the robot's virtual cart (sim_robot_detach_vcart),
 * stops every axis where it stands, declares that place home (0 ticks),
 * loads its own PID filters (the robot type's tuning, unless `args` say
 * otherwise) and clears the status bits. Then it runs a list of moves, one
 * after the other. A move gives absolute targets (ticks from home) to some
 * of the axes; they are loaded (pmc_load_trajectory), given a breakpoint
 * halfway (pmc_set_breakpoint) and started together (pmc_start), in step:
 * the axis whose profile takes longest leads, the others' speed and
 * acceleration are scaled by their distances, so that the drives keep the
 * ratio of their travels that the steering's arc asks. Each tick it polls
 * every moving axis's status (pmc_read_status): the breakpoint bit, then
 * trajectory complete (the profile generator has landed its set-point on
 * the target); then the axis is watched until its encoder reads the target
 * exactly, or `settle` seconds have passed. When every axis of the move has
 * landed (or given up), the next move starts. Every breakpoint, completion
 * and landing is an event with the board's actual position
 * (pmc_read_position), and the last tick of the run reports the final
 * position of every axis. An excessive position error, motor off or a
 * command error on an axis stops the run.
 *
 * Arguments (`args` of the scenario's controller entry):
 *   moves               [{left, right, steer}, ...]  ticks from home; an
 *                       axis left out stays where it is; required
 *   drive_speed         ticks/s       cruise speed of the drives (default 20000)
 *   drive_acceleration  ticks/s^2     (default 20000)
 *   steer_speed         ticks/s       of the steering motor (default 10000)
 *   steer_acceleration  ticks/s^2     (default 40000)
 *   settle              s             longest wait for an exact landing (default 3)
 *   drive_filter, steer_filter  {kp, ki, kd, il, ds}  LM628 filter units,
 *                       ds in servo samples; absent keys: the robot type's
 * (For the MARIE cart 32 000 drive ticks are one wheel turn, 0.628 m;
 * 120 000 steering ticks one turn of the left knuckle.)
 *
 * Events (events.csv, kind "pmc_direct"): the set-up, each move started,
 * each breakpoint, trajectory complete and landing (or giving up), the
 * final positions.
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

#define KIND "pmc_direct"
#define AXES 3
#define MAX_MOVES 1000

static const char *const axis_name[AXES] = {"left drive", "right drive", "steering"};
static const char *const axis_key[AXES] = {"left", "right", "steer"};

typedef struct move {
    bool has[AXES];
    int32_t target[AXES]; /* ticks from home */
} move;

/* What an axis of the present move is doing. */
typedef enum phase { IDLE = 0, RUNNING, SETTLING, LANDED } phase;

typedef struct direct {
    int robot;
    pmc_board *board;
    int axis[AXES]; /* PMC axis of left drive, right drive, steering */
    int nmoves;
    move *moves;
    double speed[AXES], acceleration[AXES]; /* ticks/s, ticks/s^2 */
    pmc_filter filter[AXES];
    double settle; /* s */
    double period; /* s, between ticks */
    /* state */
    bool started, reported;
    int current; /* the move running, nmoves when done */
    phase ph[AXES];
    double complete_at[AXES]; /* s, trajectory complete */
} direct;

int marie_controller_abi = SIM_PLUGIN_ABI;

static int bad(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int bad(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

static void say(sim_instance *s, const direct *d, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void say(sim_instance *s, const direct *d, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    sim_log_event(s, d->robot, KIND, msg);
}

/* A whole number of ticks in the chip's position range. */
static int ticks_arg(const sim_arg *a, int32_t *out, char *err, size_t errlen)
{
    if (a->kind != SIM_ARG_NUMBER || a->number != floor(a->number) ||
        fabs(a->number) > 1073741823.0)
        return bad(err, errlen,
                   "args: '%s' of a move (line %d, column %d) must be a whole number of ticks "
                   "within +-2^30",
                   a->key ? a->key : "?", a->line, a->col);
    *out = (int32_t)a->number;
    return 0;
}

static int read_moves(direct *d, const sim_arg *args, char *err, size_t errlen)
{
    const sim_arg *m = sim_arg_get(args, "moves");
    if (!m)
        return bad(err, errlen, "args: 'moves' is required: [{left, right, steer}, ...] in ticks");
    if (m->kind != SIM_ARG_LIST || m->n < 1 || m->n > MAX_MOVES)
        return bad(err, errlen,
                   "args: 'moves' (line %d, column %d) must be a list of 1 to %d moves", m->line,
                   m->col, MAX_MOVES);
    d->moves = calloc((size_t)m->n, sizeof *d->moves);
    if (!d->moves)
        return bad(err, errlen, "out of memory");
    d->nmoves = m->n;
    for (int i = 0; i < m->n; i++) {
        const sim_arg *mv = &m->items[i];
        if (mv->kind != SIM_ARG_MAP || mv->n < 1)
            return bad(err, errlen,
                       "args: move %d (line %d, column %d) must be a mapping of left, right, steer "
                       "(ticks)",
                       i + 1, mv->line, mv->col);
        for (int k = 0; k < mv->n; k++) {
            const sim_arg *e = &mv->items[k];
            int a = 0;
            while (a < AXES && strcmp(e->key, axis_key[a]))
                a++;
            if (a == AXES)
                return bad(err, errlen,
                           "args: unknown key '%s' in move %d (line %d, column %d): left, right "
                           "or steer",
                           e->key, i + 1, e->line, e->col);
            if (ticks_arg(e, &d->moves[i].target[a], err, errlen))
                return -1;
            d->moves[i].has[a] = true;
        }
    }
    return 0;
}

/* A filter: the robot type's, with the keys of args[key] instead. */
static int read_filter(const sim_arg *args, const char *key, const world_pid_def *pid,
                       double sample, pmc_filter *f, char *err, size_t errlen)
{
    const sim_arg *m = sim_arg_get(args, key);
    if (m && m->kind != SIM_ARG_MAP)
        return bad(err, errlen,
                   "args: '%s' (line %d, column %d) must be a mapping of kp, ki, kd, il, ds", key,
                   m->line, m->col);
    static const char *const keys[] = {"kp", "ki", "kd", "il", "ds", NULL};
    char in[64];
    snprintf(in, sizeof in, " in '%s'", key);
    double kp, ki, kd, il, ds;
    if (sim_arg_check_keys(m, keys, in, err, errlen) ||
        sim_arg_number(m, "kp", pid->kp, 0, 32767, &kp, err, errlen) ||
        sim_arg_number(m, "ki", pid->ki, 0, 32767, &ki, err, errlen) ||
        sim_arg_number(m, "kd", pid->kd, 0, 32767, &kd, err, errlen) ||
        sim_arg_number(m, "il", pid->il, 0, 32767, &il, err, errlen) ||
        sim_arg_number(m, "ds", pid->ds, 1, 256, &ds, err, errlen))
        return -1;
    if (kp != floor(kp) || ki != floor(ki) || kd != floor(kd) || il != floor(il) || ds != floor(ds))
        return bad(err, errlen,
                   "args: '%s' (line %d, column %d): kp, ki, kd, il and ds are "
                   "whole numbers",
                   key, m->line, m->col);
    *f = (pmc_filter){.kp = (int)kp,
                      .ki = (int)ki,
                      .kd = (int)kd,
                      .il = (int)il,
                      .derivative_interval = ds * sample};
    return 0;
}

int marie_controller_init(const sim_plugin_info *info, void **ctx, char *err, size_t errlen)
{
    direct *d = calloc(1, sizeof *d);
    if (!d)
        return bad(err, errlen, "out of memory");
    *ctx = d;
    sim_instance *s = info->instance;
    d->robot = info->robot;
    d->period = 1.0 / info->rate;
    d->board = sim_robot_pmc(s, info->robot);
    if (!d->board)
        return bad(err, errlen, "robot %s has no PMC board", info->robot_name);
    const world_db *w = sim_world(s);
    const world_robot_type *t = &w->types[w->robots[info->robot].type];
    for (int a = 0; a < AXES; a++)
        d->axis[a] = a; /* WORLD_AXIS_LEFT, _RIGHT, _STEER: the board's wiring */
    double sample = pmc_sample_period(d->board);
    const sim_arg *args = info->args;
    static const char *const keys[] = {"moves",        "drive_speed",        "drive_acceleration",
                                       "steer_speed",  "steer_acceleration", "settle",
                                       "drive_filter", "steer_filter",       NULL};
    if (sim_arg_check_keys(args, keys, "", err, errlen) || read_moves(d, args, err, errlen) ||
        sim_arg_number(args, "drive_speed", 20000, 1, 1e7, &d->speed[0], err, errlen) ||
        sim_arg_number(args, "drive_acceleration", 20000, 1, 1e9, &d->acceleration[0], err,
                       errlen) ||
        sim_arg_number(args, "steer_speed", 10000, 1, 1e7, &d->speed[2], err, errlen) ||
        sim_arg_number(args, "steer_acceleration", 40000, 1, 1e9, &d->acceleration[2], err,
                       errlen) ||
        sim_arg_number(args, "settle", 3, 0, 100, &d->settle, err, errlen) ||
        read_filter(args, "drive_filter", &t->pmc.pid[WORLD_AXIS_LEFT], sample, &d->filter[0], err,
                    errlen) ||
        read_filter(args, "steer_filter", &t->pmc.pid[WORLD_AXIS_STEER], sample, &d->filter[2], err,
                    errlen))
        return -1;
    d->speed[1] = d->speed[0];
    d->acceleration[1] = d->acceleration[0];
    d->filter[1] = d->filter[0];

    /* From here on the board is this plugin's alone. */
    sim_status st = sim_robot_detach_vcart(s, info->robot);
    if (st)
        return bad(err, errlen, "cannot detach the virtual cart: %s", sim_status_name(st));
    for (int a = 0; a < AXES; a++) {
        int b = d->axis[a], rc;
        if ((rc = pmc_stop(d->board, b, PMC_STOP_ABRUPT)) || (rc = pmc_define_home(d->board, b)) ||
            (rc = pmc_set_filter(d->board, b, &d->filter[a])) ||
            (rc = pmc_reset_status(d->board, b, 0x7E)))
            return bad(err, errlen, "axis %d (%s): %s", b, axis_name[a], pmc_strerror(rc));
    }
    d->current = -1;
    return 0;
}

void marie_controller_fini(void *ctx)
{
    direct *d = ctx;
    if (d)
        free(d->moves);
    free(d);
}

/* Time of a trapezoid of d ticks at cruise v, acceleration a (s). */
static double trapezoid_time(double d, double v, double a)
{
    return d * a < v * v ? 2 * sqrt(d / a) : d / v + v / a;
}

/*
 * Starts move i: loads every axis of the move, arms its breakpoint halfway
 * and starts them together. The axes move in step: the one whose profile
 * takes longest at its own speed and acceleration leads, and the others'
 * are scaled to its shape (speed and acceleration in proportion to their
 * distances), so that the drives keep the ratio of their travels all along,
 * as the steering's arc asks.
 */
static int start_move(direct *d, sim_instance *s, int i, char *err, size_t errlen)
{
    const move *m = &d->moves[i];
    int32_t from[AXES] = {0};
    double dist[AXES] = {0}, lead_t = 0, lead_v = 0, lead_a = 0, lead_d = 0;
    for (int a = 0; a < AXES; a++) {
        d->ph[a] = IDLE;
        if (!m->has[a])
            continue;
        int rc = pmc_read_desired_position(d->board, d->axis[a], &from[a]);
        if (rc)
            return bad(err, errlen, "move %d, axis %d (%s): %s", i + 1, d->axis[a], axis_name[a],
                       pmc_strerror(rc));
        dist[a] = fabs((double)m->target[a] - from[a]);
        double t = trapezoid_time(dist[a], d->speed[a], d->acceleration[a]);
        if (t > lead_t) {
            lead_t = t;
            lead_v = d->speed[a];
            lead_a = d->acceleration[a];
            lead_d = dist[a];
        }
    }
    unsigned mask = 0;
    char what[256];
    size_t len = 0;
    what[0] = 0;
    for (int a = 0; a < AXES; a++) {
        if (!m->has[a])
            continue;
        int b = d->axis[a], rc;
        double f = lead_d > 0 ? dist[a] / lead_d : 1;
        pmc_trajectory tr = {.mode = PMC_MODE_POSITION,
                             .acceleration = f > 0 ? lead_a * f : d->acceleration[a],
                             .velocity = f > 0 ? lead_v * f : d->speed[a],
                             .position = m->target[a],
                             .relative = false};
        if ((rc = pmc_load_trajectory(d->board, b, &tr)) ||
            (rc = pmc_set_breakpoint(d->board, b, from[a] + (m->target[a] - from[a]) / 2, false)) ||
            (rc = pmc_reset_status(d->board, b, PMC_ST_BREAKPOINT | PMC_ST_TRAJECTORY_COMPLETE)))
            return bad(err, errlen, "move %d, axis %d (%s): %s", i + 1, b, axis_name[a],
                       pmc_strerror(rc));
        mask |= 1u << b;
        d->ph[a] = RUNNING;
        if (len < sizeof what)
            len += (size_t)snprintf(what + len, sizeof what - len,
                                    "%s%s %ld -> %ld ticks at %.0f ticks/s", len ? "; " : "",
                                    axis_name[a], (long)from[a], (long)m->target[a], tr.velocity);
    }
    int rc = pmc_start(d->board, mask);
    if (rc)
        return bad(err, errlen, "move %d: start: %s", i + 1, pmc_strerror(rc));
    say(s, d, "move %d of %d started: %s", i + 1, d->nmoves, what);
    return 0;
}

/* Polls the axes of the present move; 1 when all have landed. */
static int poll_move(direct *d, sim_instance *s, double now, char *err, size_t errlen)
{
    const move *m = &d->moves[d->current];
    bool all = true;
    for (int a = 0; a < AXES; a++) {
        if (d->ph[a] == IDLE || d->ph[a] == LANDED)
            continue;
        int b = d->axis[a], rc;
        uint8_t st;
        int32_t pos;
        if ((rc = pmc_read_status(d->board, b, &st)) || (rc = pmc_read_position(d->board, b, &pos)))
            return bad(err, errlen, "axis %d (%s): %s", b, axis_name[a], pmc_strerror(rc));
        if (st & (PMC_ST_POSITION_ERROR | PMC_ST_MOTOR_OFF | PMC_ST_COMMAND_ERROR))
            return bad(err, errlen,
                       "axis %d (%s): status 0x%02x (position error, motor off or "
                       "command error) at %ld ticks",
                       b, axis_name[a], st, (long)pos);
        if (st & PMC_ST_BREAKPOINT) {
            say(s, d, "move %d: %s breakpoint at %ld ticks", d->current + 1, axis_name[a],
                (long)pos);
            pmc_reset_status(d->board, b, PMC_ST_BREAKPOINT);
        }
        if (d->ph[a] == RUNNING && (st & PMC_ST_TRAJECTORY_COMPLETE)) {
            d->ph[a] = SETTLING;
            d->complete_at[a] = now;
            say(s, d, "move %d: %s trajectory complete; actual %ld ticks, target %ld",
                d->current + 1, axis_name[a], (long)pos, (long)m->target[a]);
        }
        if (d->ph[a] == SETTLING && pos == m->target[a]) {
            d->ph[a] = LANDED;
            say(s, d,
                "move %d: %s landed at %ld ticks, target %ld, %.3f s after trajectory "
                "complete",
                d->current + 1, axis_name[a], (long)pos, (long)m->target[a],
                now - d->complete_at[a]);
        } else if (d->ph[a] == SETTLING && now - d->complete_at[a] >= d->settle) {
            d->ph[a] = LANDED; /* the move goes on without it */
            say(s, d,
                "move %d: %s gave up at %ld ticks, target %ld, error %ld ticks, %.3f s "
                "after trajectory complete",
                d->current + 1, axis_name[a], (long)pos, (long)m->target[a],
                (long)(pos - m->target[a]), now - d->complete_at[a]);
        }
        if (d->ph[a] != LANDED)
            all = false;
    }
    return all;
}

int marie_controller_step(void *ctx, sim_instance *s, const sim_controller_input *in, char *err,
                          size_t errlen)
{
    direct *d = ctx;
    double now = in->now;
    if (!d->started) {
        d->started = true;
        say(s, d,
            "virtual cart detached; %d moves; drives %.0f ticks/s, %.0f ticks/s^2; "
            "steering %.0f ticks/s, %.0f ticks/s^2",
            d->nmoves, d->speed[0], d->acceleration[0], d->speed[2], d->acceleration[2]);
        d->current = 0;
        if (start_move(d, s, 0, err, errlen))
            return -1;
    } else if (d->current < d->nmoves) {
        int rc = poll_move(d, s, now, err, errlen);
        if (rc < 0)
            return -1;
        if (rc == 1 && ++d->current < d->nmoves && start_move(d, s, d->current, err, errlen))
            return -1;
        if (d->current == d->nmoves)
            say(s, d, "all %d moves done", d->nmoves);
    }
    /* The last tick of the run: where every axis stands. */
    if (!d->reported && now + d->period > sim_duration(s) + 1e-9) {
        d->reported = true;
        char msg[256];
        size_t len = 0;
        for (int a = 0; a < AXES && len < sizeof msg; a++) {
            int32_t pos = 0, want = 0;
            pmc_read_position(d->board, d->axis[a], &pos);
            for (int i = 0; i < d->nmoves; i++) /* the last target given to the axis */
                if (d->moves[i].has[a] && i <= d->current)
                    want = d->moves[i].target[a];
            len += (size_t)snprintf(msg + len, sizeof msg - len, "%s%s %ld ticks (target %ld)",
                                    a ? "; " : "", axis_name[a], (long)pos, (long)want);
        }
        say(s, d, "final: %s", msg);
    }
    return 0;
}
