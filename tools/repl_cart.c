/*
 * repl_cart.c - the commands of `marie repl` on a robot's own software: the
 * virtual cart (bicycle, wheelchair, stop, reset, status) through vcart.h,
 * the PMC board one driver call at a time through pmc.h (pmc), and the
 * simulated chips' registers (regs) through pmc_sim.h.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "repl_priv.h"

/* The robot's virtual cart, or a failure when there is none. */
static int cart_of(repl_session *rs, const char *name, int *robot, vcart **vc)
{
    int rc = repl_robot(rs, name, robot);
    if (rc)
        return rc;
    *vc = sim_robot_vcart(rs->s, *robot);
    if (!*vc)
        return repl_fail(rs, REPL_E_USAGE, "%s: its virtual cart is detached (drive it by 'pmc')",
                         name);
    return REPL_OK;
}

/* Numbers by position or name; absent optional ones keep *v. */
static int numbers(repl_session *rs, int argc, char **argv, const char *const *names,
                   const char *const *what, int required, double *const *v)
{
    const char *vals[8];
    int rc = repl_named(rs, argc - 1, argv + 1, names, vals);
    for (int i = 0; !rc && names[i]; i++) {
        if (!vals[i] && i < required)
            rc = repl_usage(rs, "%s missing", what[i]);
        else if (vals[i])
            rc = repl_number(rs, what[i], vals[i], v[i]);
    }
    return rc;
}

/* What the cart said to a segment: a note when limited, a failure when refused. */
static int cart_answer(repl_session *rs, int code, const char *err, FILE *out)
{
    if (code == VCART_LIMITED) {
        if (!rs->replaying)
            fprintf(out, "limited: %s\n", err);
        return REPL_OK;
    }
    if (code < 0)
        return repl_fail(rs, code == VCART_E_DRIVER ? REPL_E_RUNTIME : REPL_E_USAGE, "%s", err);
    return REPL_OK;
}

int repl_cmd_bicycle(repl_session *rs, int argc, char **argv, FILE *out)
{
    static const char *const names[] = {"length",    "velocity",       "acceleration",
                                        "curvature", "curvature_rate", NULL};
    static const char *const what[] = {"LENGTH", "VELOCITY", "ACCELERATION", "CURVATURE",
                                       "CURVATURE_RATE"};
    int robot;
    vcart *vc;
    vcart_bicycle_segment seg = {0};
    int rc = repl_nargs(rs, argc, 5, 6);
    if (rc || (rc = cart_of(rs, argv[1], &robot, &vc)) ||
        (rc = numbers(rs, argc, argv, names, what, 4,
                      (double *const[]){&seg.length, &seg.velocity, &seg.acceleration,
                                        &seg.curvature, &seg.curvature_rate})))
        return rc;
    char err[512] = "";
    return cart_answer(rs, vcart_bicycle(vc, &seg, err, sizeof err), err, out);
}

int repl_cmd_wheelchair(repl_session *rs, int argc, char **argv, FILE *out)
{
    static const char *const names[] = {
        "length", "velocity", "acceleration", "turn_rate", "turn_accel", "angle", NULL};
    static const char *const what[] = {"LENGTH",    "VELOCITY",   "ACCELERATION",
                                       "TURN_RATE", "TURN_ACCEL", "ANGLE"};
    int robot;
    vcart *vc;
    vcart_wheelchair_segment seg = {0};
    int rc = repl_nargs(rs, argc, 5, 7);
    if (rc || (rc = cart_of(rs, argv[1], &robot, &vc)) ||
        (rc = numbers(rs, argc, argv, names, what, 4,
                      (double *const[]){&seg.length, &seg.velocity, &seg.acceleration,
                                        &seg.turn_rate, &seg.turn_acceleration, &seg.angle})))
        return rc;
    seg.turn_rate *= WORLD_DEG;
    seg.turn_acceleration *= WORLD_DEG;
    seg.angle *= WORLD_DEG;
    char err[512] = "";
    return cart_answer(rs, vcart_wheelchair(vc, &seg, err, sizeof err), err, out);
}

int repl_cmd_stop(repl_session *rs, int argc, char **argv, FILE *out)
{
    int robot;
    vcart *vc;
    double acc = 0;
    int rc = repl_nargs(rs, argc, 1, 2);
    if (rc || (rc = cart_of(rs, argv[1], &robot, &vc)) ||
        (argc > 2 && (rc = repl_number(rs, "ACCELERATION", argv[2], &acc))))
        return rc;
    char err[512] = "";
    return cart_answer(rs, vcart_stop(vc, acc, err, sizeof err), err, out);
}

static const struct {
    const char *name;
    unsigned bits;
} exc_names[] = {
    {"front", VCART_EXC_FRONT}, {"rear", VCART_EXC_REAR},           {"left", VCART_EXC_LEFT},
    {"right", VCART_EXC_RIGHT}, {"following", VCART_EXC_FOLLOWING}, {"bumpers", VCART_EXC_BUMPERS},
    {"all", VCART_EXC_ALL},
};

int repl_cmd_reset(repl_session *rs, int argc, char **argv, FILE *out)
{
    int robot;
    vcart *vc;
    unsigned bits = argc > 2 ? 0 : VCART_EXC_ALL;
    int rc = repl_nargs(rs, argc, 1, 2);
    if (rc || (rc = cart_of(rs, argv[1], &robot, &vc)))
        return rc;
    for (size_t i = 0; argc > 2 && i < sizeof exc_names / sizeof exc_names[0]; i++)
        if (!strcmp(argv[2], exc_names[i].name))
            bits = exc_names[i].bits;
    if (!bits)
        return repl_usage(rs, "'%s' is no exception", argv[2]);
    char err[512] = "";
    int code = vcart_reset(vc, bits, err, sizeof err);
    if (code == VCART_E_STILL) {
        if (!rs->replaying)
            fprintf(out, "still latched: %s\n", err);
        return REPL_OK;
    }
    return cart_answer(rs, code, err, out);
}

/* The latched exceptions in words ("none" for none). */
static void exceptions_text(FILE *out, unsigned bits)
{
    if (!bits)
        fprintf(out, "none");
    for (int i = 0, n = 0; i < 5; i++)
        if (bits & exc_names[i].bits)
            fprintf(out, "%s%s", n++ ? " " : "", exc_names[i].name);
}

static void status_json(FILE *out, const char *name, const vcart_state *st, const vcart_pose *e)
{
    fprintf(out,
            "{\"robot\":\"%s\",\"mode\":\"%s\",\"time\":%.17g,\"speed\":%.17g,"
            "\"acceleration\":%.17g,\"curvature\":%.17g,\"turn_rate\":%.17g,"
            "\"remaining\":%.17g,\"knuckle_angle\":%.17g,\"exceptions\":%u,\"bumpers\":%u,"
            "\"estimate\":{\"x\":%.17g,\"y\":%.17g,\"theta\":%.17g,\"v\":%.17g,"
            "\"omega\":%.17g,\"time\":%.17g}}\n",
            name, st->segment_active ? "moving" : "idle", st->time, st->speed, st->acceleration,
            st->curvature, st->turn_rate, st->remaining, st->knuckle_angle, st->exceptions,
            st->bumpers, e->x, e->y, e->theta, e->v, e->omega, e->time);
}

int repl_cmd_status(repl_session *rs, int argc, char **argv, FILE *out)
{
    bool json = argc > 1 && !strcmp(argv[argc - 1], "--json");
    int robot, rc = repl_nargs(rs, argc - json, 1, 1);
    if (rc || (rc = repl_robot(rs, argv[1], &robot)))
        return rc;
    vcart *vc = sim_robot_vcart(rs->s, robot);
    if (!vc) {
        fprintf(out,
                json ? "{\"robot\":\"%s\",\"mode\":\"detached\"}\n"
                     : "%s: detached (the board is driven by 'pmc')\n",
                argv[1]);
        return REPL_OK;
    }
    vcart_state st;
    vcart_pose e;
    vcart_get_state(vc, &st);
    vcart_estimate(vc, &e);
    if (json) {
        status_json(out, argv[1], &st, &e);
        return REPL_OK;
    }
    fprintf(out, "%s: %s at t %.6f s\n", argv[1], st.segment_active ? "moving" : "idle", st.time);
    fprintf(out,
            "  segment: speed %.6f m/s, acceleration %.6f m/s^2, curvature %.6f 1/m, "
            "%.6f m left, knuckle %.4f deg\n",
            st.speed, st.acceleration, st.curvature, st.remaining, st.knuckle_angle / WORLD_DEG);
    fprintf(out, "  exceptions: ");
    exceptions_text(out, st.exceptions);
    fprintf(out, "; bumpers in contact: ");
    exceptions_text(out, st.bumpers);
    /* To the millimetre and the hundredth of a degree, no negative zero. */
    double q[5] = {e.x, e.y, e.theta / WORLD_DEG, e.v, e.omega / WORLD_DEG};
    for (int i = 0; i < 5; i++) {
        double unit = i == 2 || i == 4 ? 1e-2 : 1e-3;
        q[i] = round(q[i] / unit) * unit;
        q[i] = q[i] == 0 ? 0.0 : q[i];
    }
    fprintf(out,
            "\n  dead reckoning: x %.3f m, y %.3f m, heading %.2f deg, v %.3f m/s, "
            "yaw rate %.2f deg/s\n",
            q[0], q[1], q[2], q[3], q[4]);
    return REPL_OK;
}

/* --- the PMC, one driver call at a time -------------------------------------- */

const char *const repl_pmc_calls[] = {"set_filter",
                                      "get_filter",
                                      "load_trajectory",
                                      "start",
                                      "stop",
                                      "define_home",
                                      "set_index_position",
                                      "read_index_position",
                                      "set_breakpoint",
                                      "set_position_error_limit",
                                      "read_position",
                                      "read_desired_position",
                                      "read_velocity",
                                      "read_desired_velocity",
                                      "read_integration_sum",
                                      "read_output",
                                      "read_status",
                                      "reset_status",
                                      "detach",
                                      NULL};

typedef struct pmc_call {
    repl_session *rs;
    pmc_board *b;
    int axis;
    FILE *out;
    const char *vals[8];
} pmc_call;

/* Argument i as a number within lo..hi (default when absent and not required). */
static int arg_num(pmc_call *c, int i, const char *what, bool required, double lo, double hi,
                   double dflt, double *v)
{
    *v = dflt;
    if (!c->vals[i])
        return required ? repl_usage(c->rs, "%s missing", what) : REPL_OK;
    int rc = repl_number(c->rs, what, c->vals[i], v);
    if (!rc && (*v < lo || *v > hi))
        rc = repl_usage(c->rs, "%s %g is outside %g..%g", what, *v, lo, hi);
    return rc;
}

static int arg_int(pmc_call *c, int i, const char *what, bool required, long lo, long hi, long dflt,
                   long *v)
{
    *v = dflt;
    if (!c->vals[i])
        return required ? repl_usage(c->rs, "%s missing", what) : REPL_OK;
    return repl_integer(c->rs, what, c->vals[i], lo, hi, v);
}

static int call_set_filter(pmc_call *c)
{
    long k[4];
    double ds;
    static const char *const what[] = {"kp", "ki", "kd", "il"};
    for (int i = 0; i < 4; i++) {
        int rc = arg_int(c, i, what[i], true, 0, 32767, 0, &k[i]);
        if (rc)
            return rc;
    }
    int rc = arg_num(c, 4, "derivative_interval", true, 0, 1, 0, &ds);
    if (rc)
        return rc;
    pmc_filter f = {(int)k[0], (int)k[1], (int)k[2], (int)k[3], ds};
    return pmc_set_filter(c->b, c->axis, &f);
}

static int call_get_filter(pmc_call *c)
{
    pmc_filter f;
    int rc = pmc_get_filter(c->b, c->axis, &f);
    if (!rc)
        fprintf(c->out, "kp %d ki %d kd %d il %d derivative_interval %g s\n", f.kp, f.ki, f.kd,
                f.il, f.derivative_interval);
    return rc;
}

static int call_load_trajectory(pmc_call *c)
{
    pmc_trajectory t = {0};
    if (!c->vals[0] || (strcmp(c->vals[0], "position") && strcmp(c->vals[0], "velocity")))
        return repl_usage(c->rs, "mode '%s' is neither position nor velocity",
                          c->vals[0] ? c->vals[0] : "");
    t.mode = strcmp(c->vals[0], "position") ? PMC_MODE_VELOCITY : PMC_MODE_POSITION;
    double pos;
    long rel;
    int rc;
    if ((rc = arg_num(c, 1, "acceleration", true, -INFINITY, INFINITY, 0, &t.acceleration)) ||
        (rc = arg_num(c, 2, "velocity", true, -INFINITY, INFINITY, 0, &t.velocity)) ||
        (rc = arg_num(c, 3, "position", t.mode == PMC_MODE_POSITION, INT32_MIN, INT32_MAX, 0,
                      &pos)) ||
        (rc = arg_int(c, 4, "relative", false, 0, 1, 0, &rel)))
        return rc;
    t.position = (int32_t)pos;
    if ((double)t.position != pos)
        return repl_usage(c->rs, "position %g is not a whole number of ticks", pos);
    t.relative = rel;
    return pmc_load_trajectory(c->b, c->axis, &t);
}

static const char *const stop_kinds[] = {"smooth", "abrupt", "motor_off"};

static int call_stop(pmc_call *c)
{
    int kind = c->vals[0] ? -1 : PMC_STOP_SMOOTH;
    for (int k = 0; k < 3 && c->vals[0]; k++)
        if (!strcmp(c->vals[0], stop_kinds[k]))
            kind = k;
    if (kind < 0)
        return repl_usage(c->rs, "kind '%s' is none of smooth, abrupt, motor_off", c->vals[0]);
    return pmc_stop(c->b, c->axis, (pmc_stop_kind)kind);
}

static int call_breakpoint(pmc_call *c)
{
    long pos, rel;
    int rc;
    if ((rc = arg_int(c, 0, "position", true, INT32_MIN, INT32_MAX, 0, &pos)) ||
        (rc = arg_int(c, 1, "relative", false, 0, 1, 0, &rel)))
        return rc;
    return pmc_set_breakpoint(c->b, c->axis, (int32_t)pos, rel);
}

static int call_error_limit(pmc_call *c)
{
    long ticks, stop;
    int rc;
    if ((rc = arg_int(c, 0, "ticks", true, 0, INT32_MAX, 0, &ticks)) ||
        (rc = arg_int(c, 1, "stop", false, 0, 1, 0, &stop)))
        return rc;
    return pmc_set_position_error_limit(c->b, c->axis, (int32_t)ticks, stop);
}

static int call_reset_status(pmc_call *c)
{
    long bits;
    int rc = arg_int(c, 0, "bits", false, 0, 255, 0x7e, &bits);
    return rc ? rc : pmc_reset_status(c->b, c->axis, (uint8_t)bits);
}

/* The read_* reports that give one integer or one number. */
static int call_read(pmc_call *c, const char *name)
{
    int32_t i = 0;
    double d = 0;
    uint8_t st = 0;
    int rc;
    const char *unit = NULL;
    if (!strcmp(name, "read_index_position"))
        rc = pmc_read_index_position(c->b, c->axis, &i), unit = "ticks";
    else if (!strcmp(name, "read_position"))
        rc = pmc_read_position(c->b, c->axis, &i), unit = "ticks";
    else if (!strcmp(name, "read_desired_position"))
        rc = pmc_read_desired_position(c->b, c->axis, &i), unit = "ticks";
    else if (!strcmp(name, "read_integration_sum"))
        rc = pmc_read_integration_sum(c->b, c->axis, &i), unit = "";
    else if (!strcmp(name, "read_velocity"))
        rc = pmc_read_velocity(c->b, c->axis, &d);
    else if (!strcmp(name, "read_desired_velocity"))
        rc = pmc_read_desired_velocity(c->b, c->axis, &d);
    else if (!strcmp(name, "read_output"))
        rc = pmc_read_output(c->b, c->axis, &d);
    else
        rc = pmc_read_status(c->b, c->axis, &st);
    if (rc)
        return rc;
    if (unit)
        fprintf(c->out, "%" PRId32 "%s%s\n", i, *unit ? " " : "", unit);
    else if (!strcmp(name, "read_status"))
        fprintf(c->out, "0x%02x\n", st);
    else
        fprintf(c->out, "%.17g%s\n", d, strcmp(name, "read_output") ? " ticks/s" : "");
    return PMC_OK;
}

/* The names each call takes, by position. */
static const char *const *call_args(const char *call)
{
    static const char *const filter[] = {"kp", "ki", "kd", "il", "derivative_interval", NULL};
    static const char *const traj[] = {"mode",     "acceleration", "velocity",
                                       "position", "relative",     NULL};
    static const char *const stop[] = {"kind", NULL};
    static const char *const bp[] = {"position", "relative", NULL};
    static const char *const lim[] = {"ticks", "stop", NULL};
    static const char *const bits[] = {"bits", NULL};
    static const char *const none[] = {NULL};
    return !strcmp(call, "set_filter")                 ? filter
           : !strcmp(call, "load_trajectory")          ? traj
           : !strcmp(call, "stop")                     ? stop
           : !strcmp(call, "set_breakpoint")           ? bp
           : !strcmp(call, "set_position_error_limit") ? lim
           : !strcmp(call, "reset_status")             ? bits
                                                       : none;
}

static int pmc_dispatch(pmc_call *c, const char *call)
{
    if (!strcmp(call, "set_filter"))
        return call_set_filter(c);
    if (!strcmp(call, "get_filter"))
        return call_get_filter(c);
    if (!strcmp(call, "load_trajectory"))
        return call_load_trajectory(c);
    if (!strcmp(call, "start"))
        return pmc_start(c->b, c->axis < 0 ? (1u << VCART_AXES) - 1 : 1u << c->axis);
    if (!strcmp(call, "stop"))
        return call_stop(c);
    if (!strcmp(call, "define_home"))
        return pmc_define_home(c->b, c->axis);
    if (!strcmp(call, "set_index_position"))
        return pmc_set_index_position(c->b, c->axis);
    if (!strcmp(call, "set_breakpoint"))
        return call_breakpoint(c);
    if (!strcmp(call, "set_position_error_limit"))
        return call_error_limit(c);
    if (!strcmp(call, "reset_status"))
        return call_reset_status(c);
    return call_read(c, call);
}

int repl_cmd_pmc(repl_session *rs, int argc, char **argv, FILE *out)
{
    int robot, rc = argc < 4 ? repl_usage(rs, "too few arguments: %d given", argc - 1) : 0;
    if (rc || (rc = repl_robot(rs, argv[1], &robot)))
        return rc;
    const char *call = argv[3];
    int k = 0;
    while (repl_pmc_calls[k] && strcmp(repl_pmc_calls[k], call))
        k++;
    if (!repl_pmc_calls[k])
        return repl_usage(rs, "CALL '%s' is no driver call ('help pmc' lists them)", call);
    bool all = !strcmp(argv[2], "all");
    long axis = -1;
    if (!all && (rc = repl_integer(rs, "AXIS", argv[2], 0, PMC_AXES - 1, &axis)))
        return rc;
    bool whole = !strcmp(call, "start") || !strcmp(call, "detach");
    if (all && !whole)
        return repl_usage(rs, "AXIS 'all' is for start and detach only");
    if (!strcmp(call, "detach")) {
        if (argc > 4)
            return repl_usage(rs, "detach takes no arguments");
        sim_status st = sim_robot_detach_vcart(rs->s, robot);
        return st ? repl_fail(rs, REPL_E_USAGE, "%s: the virtual cart is already detached", argv[1])
                  : REPL_OK;
    }
    pmc_call c = {.rs = rs, .b = sim_robot_pmc(rs->s, robot), .axis = (int)axis, .out = out};
    /* Reports change nothing: `save` need not keep them. */
    rs->unchanged = !strncmp(call, "read_", 5) || !strcmp(call, "get_filter");
    if ((rc = repl_named(rs, argc - 3, argv + 3, call_args(call), c.vals)))
        return rc;
    int code = pmc_dispatch(&c, call);
    if (code > 0)
        return code; /* an argument was refused: the message is set */
    if (code < 0)
        return repl_fail(rs, REPL_E_USAGE, "%s on axis %s refused: %s", call, argv[2],
                         pmc_strerror(code));
    return REPL_OK;
}

/* --- registers ---------------------------------------------------------------- */

/* What one count and one count per sample of an axis are in SI. */
typedef struct axis_units {
    double motor_rad; /* rad of the motor shaft per count */
    double out_si;    /* wheel m (drives) or knuckle rad (steering) per count */
    const char *out;  /* "m", "deg" */
    double out_scale; /* out_si to the printed unit */
} axis_units;

static axis_units units_of(const world_control_model_def *m, int axis)
{
    axis_units u;
    bool steer = axis == VCART_AXIS_STEER;
    int ticks = steer ? m->steer_encoder_ticks : m->drive_encoder_ticks;
    u.motor_rad = 2.0 * M_PI / ticks;
    if (steer) {
        u.out_si = u.motor_rad / m->steer_gear_ratio;
        u.out = "deg";
        u.out_scale = 1.0 / WORLD_DEG;
    } else {
        u.out_si = u.motor_rad / m->drive_gear_ratio * m->wheel_radius;
        u.out = "m";
        u.out_scale = 1.0;
    }
    return u;
}

/* One position register: counts, then motor rad and wheel m or knuckle degrees. */
static void reg_pos(FILE *out, const char *name, double counts, const axis_units *u)
{
    fprintf(out, "    %-19s %12.0f %-20s = %.6f rad, %.6f %s\n", name, counts, "counts",
            counts * u->motor_rad, counts * u->out_si * u->out_scale, u->out);
}

/* One rate register: reg counts/sample^power (x 2^16 when scaled), in SI per s^power. */
static void reg_rate(FILE *out, const char *name, double reg, bool scaled, int power, double ts,
                     const axis_units *u)
{
    double per_s = reg / (scaled ? 65536.0 : 1.0) / (power == 2 ? ts * ts : ts);
    const char *unit = power == 2 ? "counts/sample^2*2^16"
                       : scaled   ? "counts/sample*2^16"
                                  : "counts/sample";
    const char *sfx = power == 2 ? "^2" : "";
    fprintf(out, "    %-19s %12.0f %-20s = %.6f rad/s%s, %.6f %s/s%s\n", name, reg, unit,
            per_s * u->motor_rad, sfx, per_s * u->out_si * u->out_scale, u->out, sfx);
}

static void status_bits(FILE *out, uint8_t st)
{
    static const char *const bit[8] = {"busy",       "command_error", "trajectory_complete",
                                       "index",      "wraparound",    "position_error",
                                       "breakpoint", "motor_off"};
    fprintf(out, "    status              0x%02x", st);
    for (int i = 0; i < 8; i++)
        if (st & (1u << i))
            fprintf(out, " %s", bit[i]);
    fprintf(out, "\n");
}

static void print_axis(FILE *out, const pmc_board *b, int axis, const axis_units *u, int dac_bits)
{
    pmc_sim_registers r;
    pmc_sim_read_registers(b, axis, &r);
    double ts = pmc_sample_period(b);
    static const char *const names[] = {"left drive", "right drive", "steering", "spare"};
    fprintf(out, "  axis %d (%s): %s, %s mode, servo %s, %" PRIu64 " samples\n", axis, names[axis],
            r.running ? "running" : "idle", r.mode == PMC_MODE_VELOCITY ? "velocity" : "position",
            r.servo_on ? "on" : "off", r.samples);
    status_bits(out, r.status);
    reg_pos(out, "actual_position", r.actual_position, u);
    reg_pos(out, "desired_position", r.desired_position, u);
    reg_pos(out, "target_position", r.target_position, u);
    reg_pos(out, "position_error", r.position_error, u);
    reg_pos(out, "breakpoint", r.breakpoint, u);
    reg_pos(out, "error_limit", r.error_limit, u);
    reg_pos(out, "index_position", r.index_position, u);
    reg_rate(out, "actual_velocity", r.actual_velocity, false, 1, ts, u);
    reg_rate(out, "desired_velocity", r.desired_velocity, true, 1, ts, u);
    reg_rate(out, "target_velocity", r.target_velocity, true, 1, ts, u);
    reg_rate(out, "acceleration", r.acceleration, true, 2, ts, u);
    fprintf(out, "    filter              kp %u ki %u kd %u il %u ds %u samples (%g s)%s\n", r.kp,
            r.ki, r.kd, r.il, r.ds, r.ds * ts, r.stop_on_error ? ", motor off on error" : "");
    fprintf(out, "    integration_sum     %" PRId32 "; dac %d (output %.6f)\n", r.integration_sum,
            r.dac, r.dac / (double)(1 << (dac_bits - 1)));
}

int repl_cmd_regs(repl_session *rs, int argc, char **argv, FILE *out)
{
    int robot, rc = repl_nargs(rs, argc, 1, 1);
    if (rc || (rc = repl_robot(rs, argv[1], &robot)))
        return rc;
    const pmc_board *b = sim_robot_pmc(rs->s, robot);
    const world_robot_type *t = &rs->w.types[rs->w.robots[robot].type];
    fprintf(out,
            "%s: PMC board, sample period %g s, at t %.6f s (registers in the chip's "
            "units = motor shaft, and wheel or knuckle by the control model)\n",
            argv[1], pmc_sample_period(b), sim_time(rs->s));
    for (int a = 0; a < VCART_AXES; a++) {
        axis_units u = units_of(&t->model, a);
        print_axis(out, b, a, &u, t->pmc.dac_bits);
    }
    return REPL_OK;
}
