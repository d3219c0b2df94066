/*
 * serve_tick.c - what a module is sent at its tick and what its reply
 * does: the tick message written from a controller's inputs (pose, the
 * cart's state and events, sensor readings, board registers, ground truth,
 * as subscribed), and a reply's calls run on the robot's virtual cart and
 * PMC board, the refused ones kept for the next tick. Numbers are written
 * in their shortest exact form, so the same run gives the same bytes.
 */
#include <fnmatch.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "serve_priv.h"

void sv_read_pmc(const pmc_board *b, sv_pmc_axis out[PMC_AXES])
{
    memset(out, 0, sizeof *out * PMC_AXES);
    for (int a = 0; b && a < PMC_AXES; a++) {
        sv_pmc_axis *x = &out[a];
        pmc_read_position(b, a, &x->position);
        pmc_read_desired_position(b, a, &x->desired_position);
        pmc_read_velocity(b, a, &x->velocity);
        pmc_read_desired_velocity(b, a, &x->desired_velocity);
        pmc_read_integration_sum(b, a, &x->integration_sum);
        pmc_read_output(b, a, &x->output);
        pmc_read_status(b, a, &x->status);
        pmc_read_index_position(b, a, &x->index_position);
        pmc_get_filter(b, a, &x->filter);
    }
}

/* "sep"KEY":NUMBER */
static void key(sv_buf *b, const char *sep, const char *k, double v)
{
    sv_printf(b, "%s\"%s\":", sep, k);
    sv_num(b, v);
}

/* ,"KEY":["front",...] of a mask's bits among the first n names. */
static void names(sv_buf *b, const char *k, unsigned mask, int n)
{
    sv_printf(b, ",\"%s\":[", k);
    for (int i = 0, first = 1; i < n; i++)
        if (mask & (1u << i)) {
            if (!first)
                sv_puts(b, ",");
            sv_str(b, sv_exception_names[i]);
            first = 0;
        }
    sv_puts(b, "]");
}

static void write_pose(sv_buf *b, const vcart_pose *p)
{
    key(b, ",\"pose\":{", "x", p->x);
    key(b, ",", "y", p->y);
    key(b, ",", "theta", p->theta);
    key(b, ",", "v", p->v);
    key(b, ",", "omega", p->omega);
    key(b, ",", "time", p->time);
    sv_puts(b, "}");
}

static void write_status(sv_buf *b, const vcart_state *st)
{
    key(b, ",\"status\":{", "time", st->time);
    key(b, ",", "speed", st->speed);
    key(b, ",", "acceleration", st->acceleration);
    key(b, ",", "curvature", st->curvature);
    key(b, ",", "turn_rate", st->turn_rate);
    key(b, ",", "remaining", st->remaining);
    key(b, ",", "knuckle_angle", st->knuckle_angle);
    sv_printf(b, ",\"segment_active\":%s", st->segment_active ? "true" : "false");
    names(b, "exceptions", st->exceptions, 5);
    names(b, "bumpers", st->bumpers, 4);
    sv_puts(b, "}");
}

static void write_events(sv_buf *b, const sim_controller_input *in)
{
    sv_puts(b, ",\"events\":[");
    for (int i = 0; i < in->nevents; i++) {
        const vcart_event *e = &in->events[i];
        key(b, i ? ",{" : "{", "t", e->time);
        sv_puts(b, ",\"kind\":");
        sv_str(b, vcart_event_name(e->kind));
        sv_printf(b, ",\"zone\":%d,\"axis\":%d,\"detail\":", e->zone, e->axis);
        sv_str(b, e->detail);
        sv_puts(b, "}");
    }
    sv_printf(b, "],\"events_lost\":%ld", in->events_lost);
}

static bool wanted(const sv_tick_def *d, const char *name)
{
    if (d->npatterns == 0)
        return true;
    for (int i = 0; i < d->npatterns; i++)
        if (!fnmatch(d->patterns[i], name, 0))
            return true;
    return false;
}

/*
 * A reading as sensors.jsonl has it, but for its "mount": the logs give
 * the sensor's pose in the world, which is ground truth; a module is given
 * the mount in the robot frame, as the cart's software knows it, unless it
 * reads the truth. The mount object holds numbers only (no brace inside).
 */
static void put_reading(sv_buf *b, const char *text, size_t n, const world_sensor_def *def,
                        bool truth)
{
    const char *m = truth ? NULL : strstr(text, "\"mount\":{");
    const char *end = m ? memchr(m, '}', n - (size_t)(m - text)) : NULL;
    if (!end) {
        sv_put(b, text, n);
        return;
    }
    sv_put(b, text, (size_t)(m - text));
    sv_puts(b, "\"mount\":{");
    key(b, "", "x", def->x);
    key(b, ",", "y", def->y);
    key(b, ",", "z", def->z);
    key(b, ",", "yaw", def->yaw);
    sv_puts(b, ",\"frame\":\"robot\"");
    sv_put(b, end, n - (size_t)(end - text));
}

static void write_sensors(sv_buf *b, sim_instance *s, const sim_controller_input *in,
                          const sv_tick_def *d)
{
    const sensors_sim *ss = sim_sensors(s);
    sv_puts(b, ",\"sensors\":{");
    char *text = NULL;
    size_t cap = 0;
    bool first = true;
    for (int k = 0; ss && k < in->nsensors; k++) {
        const sensors_reading *r = in->readings[k];
        const world_sensor_def *def = sensors_def(ss, in->robot, k);
        if (!r || r->t < 0 || !def || !wanted(d, def->name))
            continue;
        int n = sensors_reading_json_grow(ss, r, false, &text, &cap);
        if (n < 0) {
            b->failed = true;
            break;
        }
        if (!first)
            sv_puts(b, ",");
        sv_str(b, def->name);
        sv_puts(b, ":");
        put_reading(b, text, (size_t)n, def, d->subscribe & SV_SUB_TRUTH);
        first = false;
    }
    free(text);
    sv_puts(b, "}");
}

static void write_pmc(sv_buf *b, const sv_pmc_axis *pmc)
{
    sv_puts(b, ",\"pmc\":[");
    for (int a = 0; a < PMC_AXES; a++) {
        const sv_pmc_axis *x = &pmc[a];
        sv_printf(b, "%s{\"axis\":%d,\"position\":%d,\"desired_position\":%d", a ? "," : "", a,
                  (int)x->position, (int)x->desired_position);
        key(b, ",", "velocity", x->velocity);
        key(b, ",", "desired_velocity", x->desired_velocity);
        sv_printf(b, ",\"integration_sum\":%d", (int)x->integration_sum);
        key(b, ",", "output", x->output);
        sv_printf(b, ",\"status\":%u,\"index_position\":%d", (unsigned)x->status,
                  (int)x->index_position);
        sv_printf(b, ",\"filter\":{\"kp\":%d,\"ki\":%d,\"kd\":%d,\"il\":%d", x->filter.kp,
                  x->filter.ki, x->filter.kd, x->filter.il);
        key(b, ",", "derivative_interval", x->filter.derivative_interval);
        sv_puts(b, "}}");
    }
    sv_puts(b, "]");
}

static void write_truth(sv_buf *b, const sim_truth *t)
{
    const plant_robot_state *st = &t->state;
    key(b, ",\"truth\":{", "x", st->x);
    key(b, ",", "y", st->y);
    key(b, ",", "theta", st->yaw);
    key(b, ",", "v", st->v);
    key(b, ",", "omega", st->omega);
    key(b, ",", "steer_left", st->steer_left);
    key(b, ",", "steer_right", st->steer_right);
    sv_printf(b, ",\"contact\":%s}", t->contact ? "true" : "false");
}

void sv_write_tick(sv_buf *b, sim_instance *s, const sim_controller_input *in, const sv_tick_def *d)
{
    b->len = 0;
    b->failed = false;
    sv_printf(b, "{\"v\":%d,\"type\":\"tick\",\"seq\":%lld", MARIE_PROTO_VERSION, d->seq);
    key(b, ",", "tick", in->tick);
    key(b, ",", "now", in->now);
    if (in->has_vcart && (d->subscribe & SV_SUB_POSE))
        write_pose(b, &in->estimate);
    if (in->has_vcart && (d->subscribe & SV_SUB_STATUS))
        write_status(b, &in->state);
    if (d->subscribe & SV_SUB_EVENTS)
        write_events(b, in);
    if (d->subscribe & SV_SUB_SENSORS)
        write_sensors(b, s, in, d);
    if ((d->subscribe & SV_SUB_PMC) && d->pmc)
        write_pmc(b, d->pmc);
    if ((d->subscribe & SV_SUB_TRUTH) && in->has_truth)
        write_truth(b, &in->truth);
    if (d->refused && d->refused[0]) {
        sv_puts(b, ",\"refused\":[");
        sv_puts(b, d->refused);
        sv_puts(b, "]");
    }
    sv_puts(b, "}");
}

/* --- a reply's calls -------------------------------------------------------------- */

static const char *call_name(const sv_call *c)
{
    static const char *const calls[] = {"bicycle", "wheelchair", "stop", "reset", "set_pose"};
    static const char *const fns[] = {
        "set_filter",  "load_trajectory",    "start",          "stop",
        "define_home", "set_index_position", "set_breakpoint", "set_position_error_limit",
        "reset_status"};
    return c->kind == SV_PMC ? fns[c->fn] : calls[c->kind];
}

static int run_pmc(pmc_board *pb, const sv_call *c)
{
    switch (c->fn) {
    case SV_PMC_SET_FILTER:
        return pmc_set_filter(pb, c->axis, &c->filter);
    case SV_PMC_LOAD_TRAJECTORY:
        return pmc_load_trajectory(pb, c->axis, &c->trajectory);
    case SV_PMC_START:
        return pmc_start(pb, c->axis_mask);
    case SV_PMC_STOP:
        return pmc_stop(pb, c->axis, c->stop_kind);
    case SV_PMC_DEFINE_HOME:
        return pmc_define_home(pb, c->axis);
    case SV_PMC_SET_INDEX_POSITION:
        return pmc_set_index_position(pb, c->axis);
    case SV_PMC_SET_BREAKPOINT:
        return pmc_set_breakpoint(pb, c->axis, c->position, c->relative);
    case SV_PMC_SET_POSITION_ERROR_LIMIT:
        return pmc_set_position_error_limit(pb, c->axis, c->ticks, c->stop);
    case SV_PMC_RESET_STATUS:
        return pmc_reset_status(pb, c->axis, c->bits);
    }
    return PMC_E_STATE;
}

/* One call; its return code, the message in err. */
static int run_call(sim_instance *s, int robot, const sv_call *c, char *err, size_t errlen)
{
    if (c->kind == SV_PMC) {
        int rc = run_pmc(sim_robot_pmc(s, robot), c);
        if (rc < 0)
            snprintf(err, errlen, "pmc_%s: %s", call_name(c), pmc_strerror(rc));
        return rc;
    }
    vcart *vc = sim_robot_vcart(s, robot);
    if (!vc) {
        snprintf(err, errlen, "the robot's virtual cart is detached");
        return VCART_E_INVALID;
    }
    switch (c->kind) {
    case SV_BICYCLE:
        return vcart_bicycle(vc, &c->bicycle, err, errlen);
    case SV_WHEELCHAIR:
        return vcart_wheelchair(vc, &c->wheelchair, err, errlen);
    case SV_STOP:
        return vcart_stop(vc, c->acceleration, err, errlen);
    case SV_RESET:
        return vcart_reset(vc, c->exceptions, err, errlen);
    case SV_SET_POSE:
        vcart_set_pose(vc, c->x, c->y, c->theta);
        return VCART_OK;
    case SV_PMC:
        break;
    }
    return VCART_OK;
}

void sv_apply(sim_instance *s, int robot, const sv_msg *m, sv_buf *refused)
{
    for (int i = 0; i < m->ncalls; i++) {
        char err[512] = "";
        int rc = run_call(s, robot, &m->calls[i], err, sizeof err);
        if (rc >= 0)
            continue;
        sv_printf(refused, "%s{\"index\":%d,\"call\":", refused->len ? "," : "", i);
        sv_str(refused, call_name(&m->calls[i]));
        sv_printf(refused, ",\"code\":%d,\"error\":", rc);
        sv_str(refused, err);
        sv_puts(refused, "}");
    }
}
