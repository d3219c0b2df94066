/*
 * schedule.c - the sensors of a simulation: one state per sensor slot of
 * each robot (its type's sensors, then those mounted at run time), the
 * sampling schedule on the simulation clock and the sonar firing groups.
 *
 * Sensor j samples at times (k + slot) / rate, k = 0, 1, ... Every sensor
 * but the sonar has slot 0; sonar group g of G fires at slot g / G, and
 * every robot's group g on the same instants, so that pings fired together
 * on different robots hear each other. A sensor mounted or switched on at
 * run time starts at the first of its instants after the present time.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rng_priv.h"
#include "sensors_priv.h"

/* Slots one robot may have, mounted or once mounted (an int stays an int). */
#define SENSORS_MAX_SLOTS (1 << 20)

void sensors_mount_pose(const sensors_sim *ss, const sensors_state *st, double m[4])
{
    const double *p = sensors_scene_pose(ss->scene, st->robot);
    const world_sensor_def *d = st->def;
    double c = cos(p[2]), s = sin(p[2]);
    m[0] = p[0] + c * d->x - s * d->y;
    m[1] = p[1] + s * d->x + c * d->y;
    m[2] = d->z;
    double yaw = p[2] + d->yaw;
    m[3] = atan2(sin(yaw), cos(yaw));
}

/* Largest vertex count among obstacles and robot shapes (scratch size). */
static int max_vertices(const world_db *w)
{
    int m = 3;
    for (int i = 0; i < w->nobstacles; i++)
        m = w->obstacles[i].shape.n > m ? w->obstacles[i].shape.n : m;
    for (int i = 0; i < w->ntypes; i++)
        m = w->types[i].shape.n > m ? w->types[i].shape.n : m;
    return m;
}

/* --- checking a def ---------------------------------------------------------- */

static int bad_def(const world_db *w, int robot, const world_sensor_def *d, char *err,
                   size_t errlen, const char *fmt, ...) __attribute__((format(printf, 6, 7)));

/* "robot 'R' sensor 'S': " and the reason; returns -1. */
static int bad_def(const world_db *w, int robot, const world_sensor_def *d, char *err,
                   size_t errlen, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return -1;
    int n = snprintf(err, errlen, "robot '%s' sensor '%.*s': ", w->robots[robot].name,
                     WORLD_NAME_MAX - 1, d->name);
    if (n >= 0 && (size_t)n < errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* A range pair (ideal, laser, sonar share the rule): 0 <= min < max, finite. */
static int check_ranges(const world_db *w, int robot, const world_sensor_def *d, double lo,
                        double hi, char *err, size_t errlen)
{
    if (!isfinite(lo) || !(lo >= 0.0))
        return bad_def(w, robot, d, err, errlen,
                       "min_range must be a finite number of metres, 0 or more, got %g", lo);
    if (!isfinite(hi) || !(hi > lo))
        return bad_def(w, robot, d, err, errlen,
                       "max_range must be a finite number of metres above min_range (%g m), "
                       "got %g",
                       lo, hi);
    return 0;
}

int sensors_check_def(const world_db *w, int robot, const world_sensor_def *d, char *err,
                      size_t errlen)
{
    const world_robot_type *t = &w->types[w->robots[robot].type];
    if (!memchr(d->name, '\0', sizeof d->name) || d->name[0] == '\0') {
        snprintf(err, errlen, "robot '%s': a sensor's name must be 1 to %d characters",
                 w->robots[robot].name, WORLD_NAME_MAX - 1);
        return -1;
    }
    if ((int)d->kind < 0 || d->kind >= WORLD_SENSOR_KINDS)
        return bad_def(w, robot, d, err, errlen,
                       "kind must be ideal, laser, sonar, collision, gridline or transponder "
                       "(0..%d), got %d",
                       WORLD_SENSOR_KINDS - 1, (int)d->kind);
    const struct {
        const char *name;
        double v;
    } frame[] = {{"x", d->x}, {"y", d->y}, {"yaw", d->yaw}};
    for (size_t i = 0; i < sizeof frame / sizeof frame[0]; i++)
        if (!isfinite(frame[i].v))
            return bad_def(w, robot, d, err, errlen, "%s must be a finite number of %s, got %g",
                           frame[i].name, i < 2 ? "metres" : "radians", frame[i].v);
    if (!isfinite(d->z) || !(d->z >= 0.0))
        return bad_def(w, robot, d, err, errlen,
                       "z must be a finite height of 0 m or more, got %g", d->z);
    /* The loader's -90..90 degrees, with room for its rounding of 90 * pi / 180. */
    if (!isfinite(d->pitch) || !(fabs(d->pitch) <= 0.5 * M_PI * (1.0 + 1e-12)))
        return bad_def(w, robot, d, err, errlen,
                       "pitch must be between -pi/2 and pi/2 rad (-90..90 deg), got %g",
                       d->pitch);
    if (!isfinite(d->rate) || !(d->rate > 0.0))
        return bad_def(w, robot, d, err, errlen,
                       "rate must be a finite number of Hz above 0, got %g", d->rate);
    switch (d->kind) {
    case WORLD_SENSOR_IDEAL:
        return check_ranges(w, robot, d, d->u.laser.min_range, d->u.laser.max_range, err,
                            errlen);
    case WORLD_SENSOR_LASER: {
        const world_laser_def *l = &d->u.laser;
        if (!isfinite(l->fov) || !(l->fov >= 0.0) || !(l->fov <= 2.0 * M_PI))
            return bad_def(w, robot, d, err, errlen,
                           "fov must be between 0 and 2 pi rad (0..360 deg), got %g", l->fov);
        if (l->beams < 1 || l->beams > 100000)
            return bad_def(w, robot, d, err, errlen,
                           "beams must be between 1 and 100000, got %d", l->beams);
        if (check_ranges(w, robot, d, l->min_range, l->max_range, err, errlen))
            return -1;
        if (!isfinite(l->range_noise) || !(l->range_noise >= 0.0))
            return bad_def(w, robot, d, err, errlen,
                           "range_noise must be a finite number of metres, 0 or more, got %g",
                           l->range_noise);
        if (!isfinite(l->intensity_threshold) || !(l->intensity_threshold >= 0.0))
            return bad_def(w, robot, d, err, errlen,
                           "intensity_threshold must be finite, 0 or more, got %g",
                           l->intensity_threshold);
        return 0;
    }
    case WORLD_SENSOR_SONAR: {
        if (d->u.sonar.group < 0 || d->u.sonar.group > 1000)
            return bad_def(w, robot, d, err, errlen,
                           "group must be between 0 and 1000, got %d", d->u.sonar.group);
        char why[256];
        if (sensors_sonar_check(&d->u.sonar, why, sizeof why))
            return bad_def(w, robot, d, err, errlen, "%s", why);
        return 0;
    }
    case WORLD_SENSOR_COLLISION:
        if ((int)d->u.collision.zone < 0 || d->u.collision.zone >= WORLD_ZONES)
            return bad_def(w, robot, d, err, errlen,
                           "zone must be front, rear, left or right (0..%d), got %d",
                           WORLD_ZONES - 1, (int)d->u.collision.zone);
        if (!isfinite(d->u.collision.margin) || !(d->u.collision.margin >= 0.0))
            return bad_def(w, robot, d, err, errlen,
                           "margin must be a finite number of metres, 0 or more, got %g",
                           d->u.collision.margin);
        if (t->shape.n < 3)
            return bad_def(w, robot, d, err, errlen,
                           "a collision zone needs the robot type's shape (3 vertices or "
                           "more); type '%s' has %d",
                           t->name, t->shape.n);
        return 0;
    case WORLD_SENSOR_GRIDLINE:
        if (!isfinite(d->u.gridline.width) || !(d->u.gridline.width > 0.0))
            return bad_def(w, robot, d, err, errlen,
                           "width must be a finite number of metres above 0, got %g",
                           d->u.gridline.width);
        return 0;
    case WORLD_SENSOR_TRANSPONDER:
        if (!isfinite(d->u.transponder.radius) || !(d->u.transponder.radius > 0.0))
            return bad_def(w, robot, d, err, errlen,
                           "radius must be a finite number of metres above 0, got %g",
                           d->u.transponder.radius);
        return 0;
    default:
        return 0;
    }
}

bool sensors_def_equal(const world_sensor_def *a, const world_sensor_def *b)
{
    if (a == b)
        return true;
    if (strncmp(a->name, b->name, sizeof a->name) || a->kind != b->kind || a->x != b->x ||
        a->y != b->y || a->z != b->z || a->yaw != b->yaw || a->pitch != b->pitch ||
        a->rate != b->rate)
        return false;
    switch (a->kind) {
    case WORLD_SENSOR_IDEAL:
    case WORLD_SENSOR_LASER: {
        const world_laser_def *p = &a->u.laser, *q = &b->u.laser;
        return p->fov == q->fov && p->beams == q->beams && p->min_range == q->min_range &&
               p->max_range == q->max_range && p->range_noise == q->range_noise &&
               p->intensity_threshold == q->intensity_threshold;
    }
    case WORLD_SENSOR_SONAR: {
        const world_sonar_def *p = &a->u.sonar, *q = &b->u.sonar;
        return p->frequency == q->frequency && p->radius == q->radius &&
               p->min_range == q->min_range && p->max_range == q->max_range &&
               p->threshold == q->threshold && p->rays == q->rays &&
               p->max_reflections == q->max_reflections && p->temperature == q->temperature &&
               p->humidity == q->humidity && p->absorption == q->absorption &&
               p->speed_of_sound == q->speed_of_sound && p->tof_noise == q->tof_noise &&
               p->threshold_noise == q->threshold_noise && p->group == q->group;
    }
    case WORLD_SENSOR_COLLISION:
        return a->u.collision.zone == b->u.collision.zone &&
               a->u.collision.margin == b->u.collision.margin;
    case WORLD_SENSOR_GRIDLINE:
        return a->u.gridline.width == b->u.gridline.width;
    case WORLD_SENSOR_TRANSPONDER:
        return a->u.transponder.radius == b->u.transponder.radius;
    default:
        return true;
    }
}

/* --- states ------------------------------------------------------------------ */

void sensors_state_clean(sensors_state *st)
{
    free(st->r.ranges);
    free(st->r.intensities);
    free(st->r.angles);
    free(st->r.echoes);
    free(st->beam_cos);
    free(st->beam_sin);
    free(st->angles_json);
    free(st->seg);
    st->r.ranges = st->r.intensities = st->r.angles = NULL;
    st->r.echoes = NULL;
    st->r.nbeams = st->r.nechoes = 0;
    st->beam_cos = st->beam_sin = NULL;
    st->angles_json = NULL;
    st->angles_json_len = 0;
    st->seg = NULL;
    st->nseg = 0;
    st->mounted = st->enabled = false;
}

void sensors_state_free(sensors_state *st)
{
    if (!st)
        return;
    sensors_state_clean(st);
    free(st);
}

sensors_state *sensors_state_new(sensors_sim *ss, int robot, int sensor,
                                 const world_sensor_def *def, bool own, bool mounted,
                                 char *err, size_t errlen)
{
    sensors_state *st = calloc(1, sizeof *st);
    if (!st) {
        snprintf(err, errlen, "out of memory for sensor '%.*s'", WORLD_NAME_MAX - 1, def->name);
        return NULL;
    }
    if (own) {
        memcpy(&st->own_def, def, sizeof st->own_def);
        st->def = &st->own_def;
    } else {
        st->def = def;
    }
    st->type = &ss->w->types[ss->w->robots[robot].type];
    st->robot = robot;
    st->sensor = sensor;
    st->mounted = mounted;
    st->enabled = mounted;
    st->rng = sensors_rng_seed(ss->seed, robot, sensor);
    st->r.kind = st->def->kind;
    st->r.robot = robot;
    st->r.sensor = sensor;
    st->r.t = -1.0;
    st->r.range = NAN;
    st->r.offset = NAN;
    st->r.rel_x = st->r.rel_y = NAN;
    st->r.contact_obstacle = st->r.contact_robot = -1;
    st->r.line_family = -1;
    if (!mounted)
        return st;
    int rc = 0;
    switch (st->def->kind) {
    case WORLD_SENSOR_IDEAL:
    case WORLD_SENSOR_LASER:
        rc = sensors_range_init(ss, st, err, errlen);
        break;
    case WORLD_SENSOR_COLLISION:
        rc = sensors_contact_init(ss, st, err, errlen);
        break;
    case WORLD_SENSOR_SONAR:
        st->r.echoes = calloc(SENSORS_SONAR_MAX_ECHOES, sizeof *st->r.echoes);
        if (!st->r.echoes) {
            snprintf(err, errlen, "out of memory for the echoes of sonar '%s'", st->def->name);
            rc = -1;
        }
        break;
    default:
        break;
    }
    if (rc) {
        sensors_state_free(st);
        return NULL;
    }
    sensors_mount_pose(ss, st, st->r.mount);
    return st;
}

/* Grows the scratch of one laser scan to n beams: 0, or -1 out of memory. */
int sensors_grow_beams(sensors_sim *ss, int n)
{
    if (n <= ss->scratch_beams)
        return 0;
    double(*dirs)[3] = realloc(ss->dirs, sizeof *ss->dirs * (size_t)n);
    if (dirs)
        ss->dirs = dirs;
    sensors_hit *hits = realloc(ss->hits, sizeof *ss->hits * (size_t)n);
    if (hits)
        ss->hits = hits;
    bool *found = realloc(ss->found, sizeof *ss->found * (size_t)n);
    if (found)
        ss->found = found;
    if (!dirs || !hits || !found)
        return -1;
    ss->scratch_beams = n;
    return 0;
}

/* Grows the sampling lists and the sonar scratch to n sensors: 0, or -1. */
int sensors_grow_lists(sensors_sim *ss, int n)
{
    if (n <= ss->list_cap)
        return 0;
    int cap = ss->list_cap * 2 > n ? ss->list_cap * 2 : n;
    cap = cap < 16 ? 16 : cap;
    bool ok = true;
#define GROW(field)                                                                        \
    do {                                                                                   \
        void *p = realloc(ss->field, sizeof *ss->field * (size_t)cap);                    \
        if (p)                                                                             \
            ss->field = p;                                                                 \
        else                                                                               \
            ok = false;                                                                    \
    } while (0)
    GROW(sample);
    GROW(sonar);
    GROW(members);
    GROW(tx);
    GROW(sonar_rng);
    GROW(sonar_out);
#undef GROW
    if (!ok)
        return -1;
    ss->list_cap = cap;
    return 0;
}

/* Room for n slots in one robot's list: 0, or -1. */
int sensors_grow_robot(sensors_robot *rb, int n)
{
    if (n <= rb->cap)
        return 0;
    int cap = rb->cap * 2 > n ? rb->cap * 2 : n;
    cap = cap < 4 ? 4 : cap;
    sensors_state **p = realloc(rb->st, sizeof *rb->st * (size_t)cap);
    if (!p)
        return -1;
    rb->st = p;
    rb->cap = cap;
    return 0;
}

/* The earliest due time over what samples, after their schedules moved. */
static void update_next_time(sensors_sim *ss)
{
    double t = INFINITY;
    for (int i = 0; i < ss->nsample; i++)
        if (ss->sample[i]->next < t)
            t = ss->sample[i]->next;
    for (int i = 0; i < ss->nsonar; i++)
        if (ss->sonar[i]->next < t)
            t = ss->sonar[i]->next;
    ss->next_time = t;
}

void sensors_rebuild_lists(sensors_sim *ss)
{
    int ns = 0, nq = 0;
    for (int r = 0; r < ss->w->nrobots; r++) {
        const sensors_robot *rb = &ss->robots[r];
        for (int j = 0; j < rb->n; j++) {
            sensors_state *st = rb->st[j];
            if (!st->mounted || !st->enabled)
                continue;
            if (st->def->kind == WORLD_SENSOR_SONAR)
                ss->sonar[nq++] = st;
            else
                ss->sample[ns++] = st;
        }
    }
    ss->nsample = ns;
    ss->nsonar = nq;
    update_next_time(ss);
}

/*
 * Puts a sensor on the first of its instants (k + slot) / rate after the
 * present `now` (all of them when now is -INFINITY), k >= kmin.
 */
static void schedule_after(sensors_state *st, double now, int64_t kmin)
{
    double rate = st->def->rate;
    double k = isfinite(now) ? floor(now * rate - st->slot) + 1.0 : 0.0;
    if (!(k >= (double)kmin))
        k = (double)kmin;
    while ((k + st->slot) / rate <= now + SENSORS_TIME_TOL)
        k += 1.0;
    st->k = (int64_t)k;
    st->next = (k + st->slot) / rate;
}

/* The slot of a sonar's group among G groups. */
static double sonar_slot(const sensors_state *st, int groups)
{
    return groups > 0 ? (double)st->def->u.sonar.group / groups : 0.0;
}

/* --- the sensors of a simulation --------------------------------------------- */

sensors_sim *sensors_sim_create(const world_db *w, sensors_scene *scene, uint64_t seed,
                                char *err, size_t errlen)
{
    sensors_sim *ss = calloc(1, sizeof *ss);
    if (!ss)
        goto oom;
    ss->w = w;
    ss->scene = scene;
    ss->seed = seed;
    ss->now = -INFINITY;
    size_t nr = (size_t)(w->nrobots > 0 ? w->nrobots : 1);
    ss->robots = calloc(nr, sizeof *ss->robots);
    ss->plant_contact = calloc(nr, sizeof *ss->plant_contact);
    ss->poly = calloc((size_t)max_vertices(w), sizeof *ss->poly);
    ss->obstacle_box = calloc((size_t)(w->nobstacles > 0 ? w->nobstacles : 1),
                              sizeof *ss->obstacle_box);
    if (!ss->robots || !ss->plant_contact || !ss->poly || !ss->obstacle_box)
        goto oom;
    int nslots = 0;
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        nslots += t->nsensors;
        for (int j = 0; j < t->nsensors; j++) {
            const world_sensor_def *d = &t->sensors[j];
            if (sensors_check_def(w, r, d, err, errlen)) {
                sensors_sim_destroy(ss);
                return NULL;
            }
            if (d->kind == WORLD_SENSOR_SONAR && d->u.sonar.group + 1 > ss->sonar_groups)
                ss->sonar_groups = d->u.sonar.group + 1;
        }
    }
    if (sensors_grow_lists(ss, nslots))
        goto oom;
    for (int i = 0; i < w->nobstacles; i++) {
        double *b = ss->obstacle_box[i];
        b[0] = b[1] = INFINITY;
        b[2] = b[3] = -INFINITY;
        for (int k = 0; k < w->obstacles[i].shape.n; k++) {
            world_vec2 v = w->obstacles[i].shape.v[k];
            b[0] = fmin(b[0], v.x);
            b[1] = fmin(b[1], v.y);
            b[2] = fmax(b[2], v.x);
            b[3] = fmax(b[3], v.y);
        }
    }

    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        sensors_robot *rb = &ss->robots[r];
        if (sensors_grow_robot(rb, t->nsensors))
            goto oom;
        rb->base = t->nsensors;
        for (int j = 0; j < t->nsensors; j++) {
            sensors_state *st =
                sensors_state_new(ss, r, j, &t->sensors[j], false, true, err, errlen);
            if (!st) {
                sensors_sim_destroy(ss);
                return NULL;
            }
            rb->st[rb->n++] = st;
            ss->nslots++;
            if (st->def->kind == WORLD_SENSOR_SONAR)
                st->slot = sonar_slot(st, ss->sonar_groups);
            schedule_after(st, ss->now, 0);
        }
    }
    if (sensors_grow_beams(ss, ss->max_beams))
        goto oom;
    sensors_rebuild_lists(ss);
    return ss;
oom:
    snprintf(err, errlen, "out of memory creating the sensors");
    sensors_sim_destroy(ss);
    return NULL;
}

void sensors_sim_destroy(sensors_sim *ss)
{
    if (!ss)
        return;
    for (int r = 0; ss->robots && r < ss->w->nrobots; r++) {
        for (int j = 0; j < ss->robots[r].n; j++)
            sensors_state_free(ss->robots[r].st[j]);
        free(ss->robots[r].st);
    }
    free(ss->robots);
    free(ss->sample);
    free(ss->sonar);
    free(ss->plant_contact);
    free(ss->members);
    free(ss->tx);
    free(ss->sonar_rng);
    free(ss->sonar_out);
    free(ss->poly);
    free(ss->obstacle_box);
    free(ss->dirs);
    free(ss->hits);
    free(ss->found);
    free(ss);
}

double sensors_next_time(const sensors_sim *ss)
{
    return ss->next_time;
}

int sensors_set_time(sensors_sim *ss, double t)
{
    if (!ss || !isfinite(t))
        return -1;
    ss->now = t;
    return 0;
}

/* Samples one sensor that is not a sonar. */
static void sample_one(sensors_sim *ss, sensors_state *st, double t)
{
    sensors_mount_pose(ss, st, st->r.mount);
    st->r.t = t;
    switch (st->def->kind) {
    case WORLD_SENSOR_IDEAL:
    case WORLD_SENSOR_LASER:
        sensors_scene_sync(ss->scene, st->robot);
        sensors_range_sample(ss, st);
        break;
    case WORLD_SENSOR_COLLISION:
        sensors_contact_sample(ss, st);
        break;
    case WORLD_SENSOR_GRIDLINE:
        sensors_gridline_sample(ss, st);
        break;
    case WORLD_SENSOR_TRANSPONDER:
        sensors_transponder_sample(ss, st);
        break;
    default:
        break;
    }
}

/* Moves a sensor's schedule to its first sample after t. */
static void advance(sensors_state *st, double t)
{
    double rate = st->def->rate;
    double k = floor(t * rate - st->slot) + 1.0;
    if (k < (double)st->k + 1.0)
        k = (double)st->k + 1.0;
    while ((k + st->slot) / rate <= t + SENSORS_TIME_TOL)
        k += 1.0;
    st->k = (int64_t)k;
    st->next = (k + st->slot) / rate;
}

void sensors_fire_sonars(sensors_sim *ss, sensors_state *const *members, int n)
{
    for (int i = 0; i < n; i++) {
        sensors_state *st = members[i];
        sensors_sonar_tx *tx = &ss->tx[i];
        double m[4];
        sensors_mount_pose(ss, st, m);
        tx->def = &st->def->u.sonar;
        tx->pos[0] = m[0];
        tx->pos[1] = m[1];
        tx->pos[2] = m[2];
        tx->yaw = m[3];
        tx->pitch = st->def->pitch;
        tx->robot = st->robot;
        tx->sensor = st->sensor;
    }
    /* Every ray of a firing skips its transmitter's or its receiver's robot:
       when they are all on one robot, that robot's own pose does not matter. */
    int viewer = n > 0 ? members[0]->robot : -1;
    for (int i = 1; i < n; i++)
        if (members[i]->robot != viewer)
            viewer = -1;
    sensors_scene_sync(ss->scene, viewer);
    /* The one place where the ultrasonic model is called: every receiver at once. */
    for (int i = 0; i < n; i++) {
        sensors_state *st = members[i];
        ss->sonar_rng[i] = &st->rng;
        ss->sonar_out[i] = &st->r;
    }
    sensors_sonar_fire(ss->scene, ss->tx, n, ss->sonar_rng, ss->sonar_out,
                       SENSORS_SONAR_MAX_ECHOES, NULL);
}

/* Fires every due sonar, those due at the same instant together. */
static int step_sonars(sensors_sim *ss, double t)
{
    int count = 0;
    for (;;) {
        /* The earliest instant among the sonars still due. */
        double slot_t = INFINITY;
        for (int i = 0; i < ss->nsonar; i++) {
            const sensors_state *st = ss->sonar[i];
            if (st->next <= t + SENSORS_TIME_TOL && st->next < slot_t)
                slot_t = st->next;
        }
        if (slot_t == INFINITY)
            return count;
        int n = 0;
        for (int i = 0; i < ss->nsonar; i++)
            if (fabs(ss->sonar[i]->next - slot_t) <= SENSORS_TIME_TOL)
                ss->members[n++] = ss->sonar[i];
        sensors_fire_sonars(ss, ss->members, n);
        for (int i = 0; i < n; i++) {
            sensors_state *st = ss->members[i];
            sensors_mount_pose(ss, st, st->r.mount);
            st->r.t = t;
            advance(st, t);
        }
        count += n;
    }
}

int sensors_step(sensors_sim *ss, double t)
{
    if (!isfinite(t))
        return 0;
    ss->now = t;
    int count = 0;
    for (int i = 0; i < ss->nsample; i++) {
        sensors_state *st = ss->sample[i];
        if (st->next > t + SENSORS_TIME_TOL)
            continue;
        sample_one(ss, st, t);
        advance(st, t);
        count++;
    }
    if (ss->nsonar > 0)
        count += step_sonars(ss, t);
    update_next_time(ss);
    return count;
}

void sensors_sample_all(sensors_sim *ss, double t)
{
    if (!isfinite(t))
        return;
    ss->now = t;
    for (int i = 0; i < ss->nsample; i++)
        sample_one(ss, ss->sample[i], t);
    /* Sonars group by group, each group on every robot at once. */
    for (int g = 0; g < ss->sonar_groups && ss->nsonar > 0; g++) {
        int n = 0;
        for (int i = 0; i < ss->nsonar; i++)
            if (ss->sonar[i]->def->u.sonar.group == g)
                ss->members[n++] = ss->sonar[i];
        if (n == 0)
            continue;
        sensors_fire_sonars(ss, ss->members, n);
        for (int i = 0; i < n; i++) {
            sensors_state *st = ss->members[i];
            sensors_mount_pose(ss, st, st->r.mount);
            st->r.t = t;
        }
    }
}

const sensors_reading *sensors_get(const sensors_sim *ss, int robot, int sensor)
{
    const sensors_state *st = ss ? sensors_slot(ss, robot, sensor) : NULL;
    return st && st->mounted ? &st->r : NULL;
}

sensors_reading *sensors_edit(sensors_sim *ss, int robot, int sensor)
{
    sensors_state *st = ss ? sensors_slot(ss, robot, sensor) : NULL;
    return st && st->mounted ? &st->r : NULL;
}

void sensors_set_contact(sensors_sim *ss, int robot, int zone, bool contact)
{
    if (robot < 0 || robot >= ss->w->nrobots || zone < 0 || zone >= WORLD_ZONES)
        return;
    ss->plant_contact[robot][zone] = contact;
}

/* --- run-time mounting -------------------------------------------------------- */

int sensors_count(const sensors_sim *ss, int robot)
{
    if (!ss || robot < 0 || robot >= ss->w->nrobots)
        return -1;
    return ss->robots[robot].n;
}

const world_sensor_def *sensors_def(const sensors_sim *ss, int robot, int sensor)
{
    const sensors_state *st = ss ? sensors_slot(ss, robot, sensor) : NULL;
    return st && st->mounted ? st->def : NULL;
}

int sensors_find(const sensors_sim *ss, int robot, const char *name)
{
    if (!ss || !name || robot < 0 || robot >= ss->w->nrobots)
        return -1;
    const sensors_robot *rb = &ss->robots[robot];
    for (int j = 0; j < rb->n; j++)
        if (rb->st[j]->mounted && !strncmp(rb->st[j]->def->name, name, WORLD_NAME_MAX))
            return j;
    return -1;
}

int sensors_mount(sensors_sim *ss, int robot, const world_sensor_def *def, char *err,
                  size_t errlen)
{
    if (!ss) {
        snprintf(err, errlen, "no sensors to mount on");
        return -1;
    }
    const world_db *w = ss->w;
    if (robot < 0 || robot >= w->nrobots) {
        if (w->nrobots > 0)
            snprintf(err, errlen, "robot %d does not exist: robots are 0..%d", robot,
                     w->nrobots - 1);
        else
            snprintf(err, errlen, "robot %d does not exist: the world has no robots", robot);
        return -1;
    }
    if (!def) {
        snprintf(err, errlen, "robot '%s': no sensor definition to mount", w->robots[robot].name);
        return -1;
    }
    if (sensors_check_def(w, robot, def, err, errlen))
        return -1;
    int other = sensors_find(ss, robot, def->name);
    if (other >= 0)
        return bad_def(w, robot, def, err, errlen,
                       "name already used by sensor %d of the robot", other);
    sensors_robot *rb = &ss->robots[robot];
    if (rb->n >= SENSORS_MAX_SLOTS) {
        snprintf(err, errlen, "robot '%s': at most %d sensors can be mounted, unmounted ones "
                 "included", w->robots[robot].name, SENSORS_MAX_SLOTS);
        return -1;
    }
    if (sensors_grow_robot(rb, rb->n + 1) || sensors_grow_lists(ss, ss->nslots + 1)) {
        snprintf(err, errlen, "out of memory mounting sensor '%s'", def->name);
        return -1;
    }
    int index = rb->n;
    sensors_state *st = sensors_state_new(ss, robot, index, def, true, true, err, errlen);
    if (!st)
        return -1;
    if (def->kind == WORLD_SENSOR_LASER && sensors_grow_beams(ss, def->u.laser.beams)) {
        snprintf(err, errlen, "out of memory for the %d beams of sensor '%s'", def->u.laser.beams,
                 def->name);
        sensors_state_free(st);
        return -1;
    }
    rb->st[rb->n++] = st;
    ss->nslots++;
    if (def->kind == WORLD_SENSOR_SONAR) {
        if (def->u.sonar.group >= ss->sonar_groups) {
            /* More groups: every sonar's slot moves, each from its next instant on. */
            ss->sonar_groups = def->u.sonar.group + 1;
            for (int r = 0; r < w->nrobots; r++)
                for (int j = 0; j < ss->robots[r].n; j++) {
                    sensors_state *o = ss->robots[r].st[j];
                    if (o == st || !o->mounted || o->def->kind != WORLD_SENSOR_SONAR)
                        continue;
                    o->slot = sonar_slot(o, ss->sonar_groups);
                    schedule_after(o, ss->now, 0);
                }
        }
        st->slot = sonar_slot(st, ss->sonar_groups);
    }
    schedule_after(st, ss->now, 0);
    sensors_rebuild_lists(ss);
    return index;
}

int sensors_unmount(sensors_sim *ss, int robot, int sensor)
{
    sensors_state *st = ss ? sensors_slot(ss, robot, sensor) : NULL;
    if (!st || !st->mounted)
        return -1;
    sensors_state_clean(st);
    sensors_rebuild_lists(ss);
    return 0;
}

int sensors_enable(sensors_sim *ss, int robot, int sensor, bool on)
{
    sensors_state *st = ss ? sensors_slot(ss, robot, sensor) : NULL;
    if (!st || !st->mounted)
        return -1;
    if (st->enabled == on)
        return 0;
    st->enabled = on;
    if (on) {
        /* Back on its own instants, the first after now; lines passed while
           off are not counted. */
        schedule_after(st, ss->now, st->k);
        st->has_prev = false;
    }
    sensors_rebuild_lists(ss);
    return 0;
}
