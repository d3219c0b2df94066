/*
 * sim.c - the simulation instance and its clock: every robot's plant, PMC
 * board, virtual cart and sensors, the controllers and the writers, each
 * run at its own period on one integer clock (nanoseconds), in a fixed
 * order at each instant:
 *
 *   1. physics step ending at t        5. sensors (scene poses at t), faults
 *   2. faults starting or ending at t,    on their readings, then the script's
 *      then script steps due at t         sensor conditions
 *   3. PMC servo samples               6. controllers (ticks, then runs)
 *   4. virtual-cart control cycles     7. writers' samples (log row, frame)
 *
 * Ties are broken by that order and then by robot, controller or writer
 * index, so a scenario and seed give the same outputs whatever the machine
 * does meanwhile.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fault_priv.h"
#include "sim_priv.h"

const char *const sim_event_names[SIM_EVENT_NAMES] = {
    "script", "bumper", "following_error", "segment_complete", "limit", "invalid_command",
};

int64_t sim_ns(double seconds)
{
    return llround(seconds * 1e9);
}

const char *sim_status_name(sim_status st)
{
    switch (st) {
    case SIM_OK: return "ok";
    case SIM_E_ARG: return "bad argument";
    case SIM_E_INPUT: return "bad input";
    case SIM_E_STATE: return "not allowed now";
    case SIM_E_RUNTIME: return "runtime failure";
    case SIM_E_STOPPED: return "stopped";
    case SIM_E_PLUGIN: return "plugin failure";
    case SIM_E_NOMEM: return "out of memory";
    }
    return "unknown status";
}

sim_def sim_default_def(void)
{
    return (sim_def){.physics_rate = 0, .has_seed = false, .seed = 1, .script = true,
                     .plugins = true, .stop = NULL};
}

void sim_fail(sim_instance *s, sim_status st, const char *fmt, ...)
{
    if (!s || s->status || st == SIM_OK)
        return;
    s->status = st;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->error, sizeof s->error, fmt, ap);
    va_end(ap);
}

static void vsay(char *err, size_t errlen, const char *fmt, va_list ap)
{
    if (err && errlen)
        vsnprintf(err, errlen, fmt, ap);
}

void sim_say(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsay(err, errlen, fmt, ap);
    va_end(ap);
}

/* A message for the caller and the status that goes with it. */
static sim_status failv(char *err, size_t errlen, sim_status st, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static sim_status failv(char *err, size_t errlen, sim_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsay(err, errlen, fmt, ap);
    va_end(ap);
    return st;
}

/* --- events ------------------------------------------------------------------- */

void sim_log_event(sim_instance *s, int robot, const char *kind, const char *detail)
{
    if (!s || !kind)
        return;
    s->events_total++;
    bool named = false;
    for (int i = 0; i < SIM_EVENT_NAMES && !named; i++)
        if (!strcmp(sim_event_names[i], kind)) {
            s->event_kind_count[i]++;
            named = true;
        }
    /* Other kinds (the caller's own, "video", ...) counted by name too. */
    for (int i = 0; i < s->nother && !named; i++)
        if (!strcmp(s->other[i].kind, kind)) {
            s->other[i].count++;
            named = true;
        }
    if (!named && s->nother < SIM_OTHER_KINDS && strlen(kind) < sizeof s->other[0].kind) {
        snprintf(s->other[s->nother].kind, sizeof s->other[0].kind, "%s", kind);
        s->other[s->nother++].count = 1;
    }
    sim_event ev = {.t = (double)s->t / SIM_NS, .robot = robot < s->nrobots ? robot : -1,
                    .kind = kind, .detail = detail ? detail : ""};
    if (ev.t < 0)
        ev.t = 0;
    sim_writers_event(s, &ev);
}

long sim_event_count(const sim_instance *s, const char *kind)
{
    if (!s)
        return 0;
    if (!kind)
        return s->events_total;
    for (int i = 0; i < SIM_EVENT_NAMES; i++)
        if (!strcmp(sim_event_names[i], kind))
            return s->event_kind_count[i];
    for (int i = 0; i < s->nother; i++)
        if (!strcmp(s->other[i].kind, kind))
            return s->other[i].count;
    return 0;
}

void sim_drain_events(sim_instance *s, sim_robot_rt *r)
{
    vcart_event ev;
    /* Reactions may raise events of their own; the queue bounds the loop. */
    for (int guard = 0; guard < 256 && r->vc && vcart_poll_event(r->vc, &ev); guard++) {
        sim_log_event(s, r->index, vcart_event_name(ev.kind), ev.detail);
        sim_controllers_event(s, r->index, &ev);
        sim_script_event(s, r, &ev);
    }
}

/* --- creation ----------------------------------------------------------------- */

static int create_robot(sim_instance *s, int i, char *err, size_t errlen)
{
    sim_robot_rt *r = &s->robots[i];
    const world_robot *rb = &s->w->robots[i];
    const world_robot_type *t = &s->w->types[rb->type];
    r->index = i;
    for (int k = 0; s->sc && s->script && k < s->sc->nrobots; k++)
        if (s->sc->robots[k].robot == i)
            r->script = &s->sc->robots[k];

    pmc_sim_def pd = sim_pmc_def_from_type(t);
    /* A crystal off its nominal frequency: the chip samples at the scenario's
       clock, the driver reckons with the type's. */
    for (int k = 0; s->sc && k < s->sc->nrobots; k++)
        if (s->sc->robots[k].robot == i && s->sc->robots[k].pmc_clock_scale > 0) {
            pd.nominal_clock_hz = pd.clock_hz;
            pd.clock_hz *= s->sc->robots[k].pmc_clock_scale;
        }
    r->link = (sim_pmc_link){.plant = s->plant, .robot = i};
    pmc_sim_io io = sim_faults_wire(s, i, sim_pmc_plant_io(&r->link));
    if (pmc_sim_check_def(&pd, err, errlen))
        return -1;
    if (!(r->pmc = pmc_sim_create(&pd, &io))) {
        snprintf(err, errlen, "robot %s: cannot create its PMC board", rb->name);
        return -1;
    }
    vcart_def vd;
    sim_vcart_def_from_type(&vd, t);
    if (!(r->vc = vcart_create(&vd, r->pmc, err, errlen)))
        return -1;
    vcart_set_pose(r->vc, rb->x, rb->y, rb->yaw);
    r->pmc_period = sim_ns(pmc_sim_sample_period(r->pmc));
    r->vc_period = sim_ns(vcart_period(r->vc));
    r->next_pmc = 0;
    r->next_vc = 0;
    return 0;
}

static sim_status build(sim_instance *s, char *err, size_t errlen)
{
    const world_db *w = s->w;
    const sim_scenario *sc = s->sc;
    plant_override *ov = calloc((size_t)(w->nrobots ? w->nrobots : 1), sizeof *ov);
    if (!ov)
        return failv(err, errlen, SIM_E_NOMEM, "out of memory");
    for (int i = 0; i < w->nrobots; i++)
        ov[i] = plant_override_none();
    for (int k = 0; sc && k < sc->nrobots; k++)
        ov[sc->robots[k].robot] = sc->robots[k].plant;
    plant_def pdef = plant_default_def();
    pdef.dt = (double)s->dt / SIM_NS;
    pdef.overrides = ov;
    s->plant = plant_create(w, &pdef, err, errlen);
    free(ov);
    if (!s->plant)
        return SIM_E_INPUT;

    s->robots = calloc((size_t)(w->nrobots ? w->nrobots : 1), sizeof *s->robots);
    if (!s->robots)
        return failv(err, errlen, SIM_E_NOMEM, "out of memory");
    s->nrobots = w->nrobots;
    for (int i = 0; i < w->nrobots; i++)
        if (create_robot(s, i, err, errlen))
            return SIM_E_INPUT;

    if (!(s->scene = sensors_scene_create(w, err, errlen)))
        return SIM_E_INPUT;
    if (!(s->sensors = sensors_sim_create(w, s->scene, s->seed, err, errlen)))
        return SIM_E_INPUT;
    return SIM_OK;
}

sim_status sim_create(const world_db *w, const sim_scenario *sc, const sim_def *def,
                      sim_instance **out, char *err, size_t errlen)
{
    if (!out)
        return failv(err, errlen, SIM_E_ARG, "sim_create: no place for the instance");
    *out = NULL;
    if (!w)
        return failv(err, errlen, SIM_E_ARG, "sim_create: no world");
    sim_def d = def ? *def : sim_default_def();
    double rate = d.physics_rate > 0 ? d.physics_rate : sc ? sc->physics_rate : 1000.0;
    if (!isfinite(d.physics_rate) || d.physics_rate < 0 || !(rate >= 50 && rate <= 1e5))
        return failv(err, errlen, SIM_E_ARG,
                     "physics_rate %g Hz is outside 50..100000 Hz (0 takes the scenario's, "
                     "else 1000 Hz)", isfinite(d.physics_rate) && d.physics_rate > 0 ? d.physics_rate : rate);
    for (int k = 0; sc && k < sc->nrobots; k++)
        if (sc->robots[k].robot < 0 || sc->robots[k].robot >= w->nrobots)
            return failv(err, errlen, SIM_E_INPUT,
                         "%s: robot '%s' is not bound to this world (sim_scenario_bind)",
                         sc->path, sc->robots[k].name);
    sim_instance *s = calloc(1, sizeof *s);
    if (!s)
        return failv(err, errlen, SIM_E_NOMEM, "out of memory");
    s->sc = sc;
    s->w = w;
    s->def = d;
    s->running_ctl = -1;
    s->script = d.script && sc;
    s->seed = d.has_seed ? d.seed : sc ? sc->seed : 1;
    s->dt = sim_ns(1.0 / rate);
    s->end = sc ? sim_ns(sc->duration) : INT64_MAX;
    sim_status st = sim_faults_create(s, err, errlen);
    if (!st)
        st = build(s, err, errlen);
    if (!st)
        st = sim_faults_add_scenario(s, err, errlen);
    if (!st)
        st = sim_script_init(s, err, errlen);
    if (!st)
        st = sim_plugins_load(s, err, errlen);
    if (st) {
        sim_destroy(s);
        return st;
    }
    *out = s;
    return SIM_OK;
}

void sim_destroy(sim_instance *s)
{
    if (!s)
        return;
    sim_controllers_free(s);
    sim_script_free(s);
    sim_writers_detach_all(s);
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        vcart_destroy(r->vc);
        pmc_sim_destroy(r->pmc);
    }
    sim_faults_destroy(s);
    free(s->robots);
    free(s->cb);
    free(s->writers);
    if (s->sensors)
        sensors_sim_destroy(s->sensors);
    if (s->scene)
        sensors_scene_destroy(s->scene);
    if (s->plant)
        plant_destroy(s->plant);
    /* Last: no plugin code may run after its object is closed. */
    sim_plugins_unload(s);
    free(s);
}

/* --- the clock ---------------------------------------------------------------- */

static int64_t sensors_due(const sim_instance *s)
{
    if (!s->sensors)
        return INT64_MAX;
    double next = sensors_next_time(s->sensors);
    return isfinite(next) ? (int64_t)ceil(next * 1e9 - 0.5) : INT64_MAX;
}

/* The earliest instant any module is due. */
static int64_t next_instant(const sim_instance *s)
{
    int64_t t = s->physics_t + s->dt;
    for (int i = 0; i < s->nrobots; i++) {
        if (s->robots[i].next_pmc < t)
            t = s->robots[i].next_pmc;
        if (!s->robots[i].detached && s->robots[i].next_vc < t)
            t = s->robots[i].next_vc;
    }
    int64_t c = sim_controllers_due(s);
    if (c < t)
        t = c;
    int64_t wr = sim_writers_due(s);
    if (wr < t)
        t = wr;
    int64_t f = sim_faults_due(s);
    if (f < t)
        t = f;
    int64_t st = sensors_due(s);
    /* A sensor overdue by rounding runs at the next nanosecond, never twice at one. */
    if (st <= s->t)
        st = s->t + 1;
    return st < t ? st : t;
}

static void update_scene(sim_instance *s)
{
    for (int i = 0; i < s->nrobots; i++) {
        double x, y, yaw;
        bool bumper[WORLD_ZONES];
        plant_pose(s->plant, i, &x, &y, &yaw);
        plant_bumpers(s->plant, i, bumper);
        sim_faults_bumpers(s, i, bumper);
        sensors_scene_set_pose(s->scene, i, x, y, yaw);
        for (int z = 0; z < WORLD_ZONES; z++)
            sensors_set_contact(s->sensors, i, z, bumper[z]);
    }
    /* Embree's tree follows only when a sensor due now casts rays. */
    sensors_scene_commit_poses(s->scene);
}

/* Hands every reading sampled at this instant to the callbacks and writers. */
static void dispatch_readings(sim_instance *s)
{
    double t = (double)s->t / SIM_NS;
    bool any = s->ncb > 0;
    for (int k = 0; k < s->nwriters && !any; k++)
        any = s->writers[k]->def.on_sensor != NULL;
    if (!any)
        return;
    for (int i = 0; i < s->nrobots; i++) {
        int n = sensors_count(s->sensors, i);
        for (int k = 0; k < n; k++) {
            const sensors_reading *rd = sensors_get(s->sensors, i, k);
            if (!rd || rd->t != t)
                continue;
            for (int c = 0; c < s->ncb; c++)
                if (s->cb[c].live)
                    s->cb[c].fn(s->cb[c].ctx, s, rd);
            sim_writers_sensor(s, rd);
        }
    }
}

/* Runs every module due at instant t (see the order at the top). */
static void run_instant(sim_instance *s, int64_t t)
{
    char err[512];
    s->t = t;
    if (t == s->physics_t + s->dt) {
        if (plant_step(s->plant, err, sizeof err)) {
            sim_fail(s, SIM_E_RUNTIME, "%s", err);
            return;
        }
        s->physics_t = t;
    }
    sim_faults_run(s);
    if (s->script)
        sim_script_timed(s);
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        if (r->next_pmc == t) {
            /* The glue extrapolates the encoders from the last physics step to t. */
            r->link.time = (double)t / SIM_NS;
            pmc_sim_sample(r->pmc);
            r->next_pmc += r->pmc_period;
        }
    }
    for (int i = 0; i < s->nrobots; i++) {
        sim_robot_rt *r = &s->robots[i];
        /* A fault may skip the cycle or make it late: own is its own time. */
        int64_t own;
        if (r->detached || r->next_vc != t || !sim_faults_cycle(s, i, &own))
            continue;
        bool bumper[WORLD_ZONES];
        plant_bumpers(s->plant, i, bumper);
        sim_faults_bumpers(s, i, bumper);
        unsigned mask = 0;
        for (int z = 0; z < WORLD_ZONES; z++)
            mask |= bumper[z] ? 1u << z : 0u;
        double ts = (double)own / SIM_NS;
        if (vcart_set_bumpers(r->vc, ts, mask, err, sizeof err) == VCART_E_DRIVER ||
            vcart_cycle(r->vc, ts, err, sizeof err) == VCART_E_DRIVER)
            sim_fail(s, SIM_E_RUNTIME, "robot %s: %s", s->w->robots[i].name, err);
        sim_drain_events(s, r);
    }
    if (s->sensors && sensors_due(s) <= t) {
        update_scene(s);
        sensors_step(s->sensors, (double)t / SIM_NS);
        sim_faults_sensors(s);
        dispatch_readings(s);
        if (s->script)
            sim_script_sensors(s);
    }
    sim_controllers_run(s);
    sim_writers_sample(s);
}

static sim_status advance(sim_instance *s, int64_t until)
{
    if (!s->started) {
        s->started = true;
        s->physics_t = 0;
        s->t = -1;
        run_instant(s, 0);
    }
    while (!s->status) {
        int64_t t = next_instant(s);
        if (t > until)
            break;
        run_instant(s, t);
        if (s->def.stop && *s->def.stop)
            sim_fail(s, SIM_E_STOPPED, "interrupted at t = %.3f s", (double)s->t / SIM_NS);
    }
    return s->status;
}

sim_status sim_advance_to(sim_instance *s, double t)
{
    if (!s)
        return SIM_E_ARG;
    if (s->status)
        return s->status;
    if (isnan(t))
        return SIM_E_ARG;
    if (t > 9.2e9)
        t = 9.2e9;
    return advance(s, t < 0 ? 0 : sim_ns(t));
}

sim_status sim_step(sim_instance *s)
{
    if (!s)
        return SIM_E_ARG;
    if (s->status)
        return s->status;
    return advance(s, (s->started ? s->physics_t : 0) + s->dt);
}

double sim_time(const sim_instance *s)
{
    return s && s->started && s->t > 0 ? (double)s->t / SIM_NS : 0.0;
}

double sim_physics_dt(const sim_instance *s)
{
    return s ? (double)s->dt / SIM_NS : 0.0;
}

double sim_duration(const sim_instance *s)
{
    return s && s->sc ? s->sc->duration : INFINITY;
}

sim_status sim_state(const sim_instance *s)
{
    return s ? s->status : SIM_E_ARG;
}

const char *sim_error(const sim_instance *s)
{
    return s ? s->error : "no instance";
}

const world_db *sim_world(const sim_instance *s)
{
    return s ? s->w : NULL;
}

const sim_scenario *sim_scenario_of(const sim_instance *s)
{
    return s ? s->sc : NULL;
}

/* --- robots ------------------------------------------------------------------- */

static bool robot_ok(const sim_instance *s, int robot)
{
    return s && robot >= 0 && robot < s->nrobots;
}

int sim_robot_count(const sim_instance *s)
{
    return s ? s->nrobots : 0;
}

int sim_robot_find(const sim_instance *s, const char *name)
{
    return s && name ? world_find_robot(s->w, name) : -1;
}

const char *sim_robot_name(const sim_instance *s, int robot)
{
    return robot_ok(s, robot) ? s->w->robots[robot].name : NULL;
}

vcart *sim_robot_vcart(sim_instance *s, int robot)
{
    return robot_ok(s, robot) && !s->robots[robot].detached ? s->robots[robot].vc : NULL;
}

pmc_board *sim_robot_pmc(sim_instance *s, int robot)
{
    return robot_ok(s, robot) ? s->robots[robot].pmc : NULL;
}

sim_status sim_robot_detach_vcart(sim_instance *s, int robot)
{
    if (!robot_ok(s, robot))
        return SIM_E_ARG;
    s->robots[robot].detached = true;
    return SIM_OK;
}

sim_status sim_robot_truth(const sim_instance *s, int robot, sim_truth *out)
{
    if (!robot_ok(s, robot) || !out)
        return SIM_E_ARG;
    memset(out, 0, sizeof *out);
    plant_state(s->plant, robot, &out->state);
    for (int z = 0; z < WORLD_ZONES; z++)
        out->contact |= out->state.bumper[z];
    return SIM_OK;
}

sim_status sim_robot_place(sim_instance *s, int robot, double x, double y, double yaw,
                           char *err, size_t errlen)
{
    if (!robot_ok(s, robot))
        return failv(err, errlen, SIM_E_ARG, "no robot %d (the world has %d)", robot,
                     s ? s->nrobots : 0);
    if (!isfinite(x) || !isfinite(y) || !isfinite(yaw))
        return failv(err, errlen, SIM_E_ARG, "robot %s: the pose must be finite numbers",
                     s->w->robots[robot].name);
    double (*poses)[3] = malloc(sizeof *poses * (size_t)s->nrobots);
    if (!poses)
        return failv(err, errlen, SIM_E_NOMEM, "out of memory");
    for (int i = 0; i < s->nrobots; i++)
        plant_pose(s->plant, i, &poses[i][0], &poses[i][1], &poses[i][2]);
    world_place_conflict why;
    int rc = world_place_check(s->w, robot, x, y, yaw, (const double (*)[3])poses,
                               s->nrobots, &why);
    free(poses);
    const char *name = s->w->robots[robot].name;
    if (rc < 0)
        return failv(err, errlen, SIM_E_NOMEM, "out of memory");
    if (rc > 0) {
        if (why.off_floor)
            return failv(err, errlen, SIM_E_STATE,
                         "robot %s at x %g m, y %g m reaches outside the floor", name, x, y);
        if (why.obstacle >= 0)
            return failv(err, errlen, SIM_E_STATE,
                         "robot %s at x %g m, y %g m would be inside obstacle '%s'", name, x,
                         y, s->w->obstacles[why.obstacle].name);
        return failv(err, errlen, SIM_E_STATE,
                     "robot %s at x %g m, y %g m would overlap robot '%s'", name, x, y,
                     s->w->robots[why.robot].name);
    }
    if (plant_place(s->plant, robot, x, y, yaw))
        return failv(err, errlen, SIM_E_ARG, "robot %s: cannot be placed there", name);
    sensors_scene_set_pose(s->scene, robot, x, y, yaw);
    sensors_scene_commit_poses(s->scene);
    return SIM_OK;
}

/* --- sensors ------------------------------------------------------------------ */

int sim_sensor_count(const sim_instance *s, int robot)
{
    return robot_ok(s, robot) ? sensors_count(s->sensors, robot) : 0;
}

int sim_sensor_find(const sim_instance *s, int robot, const char *name)
{
    return robot_ok(s, robot) && name ? sensors_find(s->sensors, robot, name) : -1;
}

const sensors_reading *sim_sensor_reading(const sim_instance *s, int robot, int sensor)
{
    if (!robot_ok(s, robot) || sensor < 0 || sensor >= sensors_count(s->sensors, robot))
        return NULL;
    return sensors_get(s->sensors, robot, sensor);
}

const sensors_sim *sim_sensors(const sim_instance *s)
{
    return s ? s->sensors : NULL;
}

int sim_add_sensor_callback(sim_instance *s, sim_sensor_callback fn, void *ctx)
{
    if (!s || !fn)
        return -1;
    if (s->ncb == s->capcb) {
        int cap = s->capcb ? 2 * s->capcb : 4;
        sim_callback *c = realloc(s->cb, sizeof *c * (size_t)cap);
        if (!c)
            return -1;
        s->cb = c;
        s->capcb = cap;
    }
    s->cb[s->ncb] = (sim_callback){.fn = fn, .ctx = ctx, .live = true};
    return s->ncb++;
}

sim_status sim_remove_sensor_callback(sim_instance *s, int id)
{
    if (!s || id < 0 || id >= s->ncb || !s->cb[id].live)
        return SIM_E_ARG;
    s->cb[id].live = false;
    return SIM_OK;
}

sim_status sim_sensor_enable(sim_instance *s, int robot, int sensor, bool on)
{
    if (!robot_ok(s, robot))
        return SIM_E_ARG;
    /* A sensor switched on resumes after the present instant. */
    sensors_set_time(s->sensors, sim_time(s));
    return sensors_enable(s->sensors, robot, sensor, on) ? SIM_E_ARG : SIM_OK;
}

sim_status sim_sensor_mount(sim_instance *s, int robot, const world_sensor_def *def,
                            int *index, char *err, size_t errlen)
{
    if (!robot_ok(s, robot))
        return failv(err, errlen, SIM_E_ARG, "no robot %d (the world has %d)", robot,
                     s ? s->nrobots : 0);
    if (!def)
        return failv(err, errlen, SIM_E_ARG, "no sensor definition");
    /* Its first sample comes after the present instant. */
    sensors_set_time(s->sensors, sim_time(s));
    int k = sensors_mount(s->sensors, robot, def, err, errlen);
    if (k < 0)
        return SIM_E_ARG;
    if (index)
        *index = k;
    return SIM_OK;
}

sim_status sim_sensor_unmount(sim_instance *s, int robot, int sensor)
{
    if (!robot_ok(s, robot))
        return SIM_E_ARG;
    return sensors_unmount(s->sensors, robot, sensor) ? SIM_E_ARG : SIM_OK;
}
