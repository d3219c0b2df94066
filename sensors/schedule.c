/*
 * schedule.c - the sensors of a simulation: one state per mounted sensor, the
 * sampling schedule on the simulation clock and the sonar firing groups.
 *
 * Sensor j samples at times (k + slot) / rate, k = 0, 1, ... Every sensor
 * but the sonar has slot 0; sonar group g of G fires at slot g / G, and
 * every robot's group g on the same instants, so that pings fired together
 * on different robots hear each other.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rng_priv.h"
#include "sensors_priv.h"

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

/* Checks what every sensor needs before anything is allocated for it. */
static int check_sensor(const world_db *w, int robot, const world_sensor_def *d,
                        char *err, size_t errlen)
{
    const char *why = NULL;
    if (!isfinite(d->x) || !isfinite(d->y) || !isfinite(d->z) || !isfinite(d->yaw) ||
        !isfinite(d->pitch))
        why = "its mount pose is not finite";
    else if (!isfinite(d->rate) || !(d->rate > 0.0))
        why = "its rate must be a finite number of Hz above 0";
    else if ((int)d->kind < 0 || d->kind >= WORLD_SENSOR_KINDS)
        why = "its kind is unknown";
    else if (d->kind == WORLD_SENSOR_SONAR && d->u.sonar.group < 0)
        why = "its firing group must be 0 or more";
    else if (d->kind == WORLD_SENSOR_GRIDLINE &&
             (!isfinite(d->u.gridline.width) || !(d->u.gridline.width > 0.0)))
        why = "its sensing width must be above 0 m";
    else if (d->kind == WORLD_SENSOR_TRANSPONDER &&
             (!isfinite(d->u.transponder.radius) || !(d->u.transponder.radius >= 0.0)))
        why = "its detection radius must be 0 m or more";
    char sonar_why[256];
    if (!why && d->kind == WORLD_SENSOR_SONAR &&
        sensors_sonar_check(&d->u.sonar, sonar_why, sizeof sonar_why))
        why = sonar_why;
    if (why) {
        snprintf(err, errlen, "robot '%s' sensor '%s': %s", w->robots[robot].name, d->name,
                 why);
        return -1;
    }
    return 0;
}

/* The earliest due time over all sensors, after their schedules moved. */
static void update_next_time(sensors_sim *ss)
{
    double t = INFINITY;
    for (int i = 0; i < ss->n; i++)
        if (ss->st[i].next < t)
            t = ss->st[i].next;
    ss->next_time = t;
}

sensors_sim *sensors_sim_create(const world_db *w, sensors_scene *scene, uint64_t seed,
                                char *err, size_t errlen)
{
    sensors_sim *ss = calloc(1, sizeof *ss);
    if (!ss)
        goto oom;
    ss->w = w;
    ss->scene = scene;
    ss->first = calloc((size_t)(w->nrobots + 1), sizeof *ss->first);
    ss->plant_contact = calloc((size_t)(w->nrobots > 0 ? w->nrobots : 1),
                               sizeof *ss->plant_contact);
    if (!ss->first || !ss->plant_contact)
        goto oom;
    int nsonar = 0;
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot_type *t = &w->types[w->robots[r].type];
        ss->first[r] = ss->n;
        ss->n += t->nsensors;
        for (int j = 0; j < t->nsensors; j++) {
            const world_sensor_def *d = &t->sensors[j];
            if (check_sensor(w, r, d, err, errlen)) {
                sensors_sim_destroy(ss);
                return NULL;
            }
            if (d->kind == WORLD_SENSOR_SONAR) {
                nsonar++;
                if (d->u.sonar.group + 1 > ss->sonar_groups)
                    ss->sonar_groups = d->u.sonar.group + 1;
            }
        }
    }
    ss->first[w->nrobots] = ss->n;
    ss->st = calloc((size_t)(ss->n > 0 ? ss->n : 1), sizeof *ss->st);
    ss->members = calloc((size_t)(ss->n > 0 ? ss->n : 1), sizeof *ss->members);
    ss->tx = calloc((size_t)(nsonar > 0 ? nsonar : 1), sizeof *ss->tx);
    ss->sonar_rng = calloc((size_t)(nsonar > 0 ? nsonar : 1), sizeof *ss->sonar_rng);
    ss->sonar_out = calloc((size_t)(nsonar > 0 ? nsonar : 1), sizeof *ss->sonar_out);
    ss->poly = calloc((size_t)max_vertices(w), sizeof *ss->poly);
    ss->obstacle_box = calloc((size_t)(w->nobstacles > 0 ? w->nobstacles : 1),
                              sizeof *ss->obstacle_box);
    if (!ss->st || !ss->members || !ss->tx || !ss->sonar_rng || !ss->sonar_out || !ss->poly ||
        !ss->obstacle_box)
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
        for (int j = 0; j < t->nsensors; j++) {
            sensors_state *st = &ss->st[ss->first[r] + j];
            st->def = &t->sensors[j];
            st->type = t;
            st->robot = r;
            st->sensor = j;
            st->rng = sensors_rng_seed(seed, r, j);
            st->slot = st->def->kind == WORLD_SENSOR_SONAR
                           ? (double)st->def->u.sonar.group / ss->sonar_groups
                           : 0.0;
            st->next = st->slot / st->def->rate;
            st->r.kind = st->def->kind;
            st->r.robot = r;
            st->r.sensor = j;
            st->r.t = -1.0;
            st->r.range = NAN;
            st->r.offset = NAN;
            st->r.rel_x = st->r.rel_y = NAN;
            st->r.contact_obstacle = st->r.contact_robot = -1;
            st->r.line_family = -1;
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
                if (!st->r.echoes)
                    goto oom;
                break;
            default:
                break;
            }
            if (rc) {
                sensors_sim_destroy(ss);
                return NULL;
            }
            sensors_mount_pose(ss, st, st->r.mount);
        }
    }
    update_next_time(ss);
    if (ss->max_beams > 0) {
        ss->dirs = calloc((size_t)ss->max_beams, sizeof *ss->dirs);
        ss->hits = calloc((size_t)ss->max_beams, sizeof *ss->hits);
        ss->found = calloc((size_t)ss->max_beams, sizeof *ss->found);
        if (!ss->dirs || !ss->hits || !ss->found)
            goto oom;
    }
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
    for (int i = 0; ss->st && i < ss->n; i++) {
        sensors_state *st = &ss->st[i];
        free(st->r.ranges);
        free(st->r.intensities);
        free(st->r.angles);
        free(st->r.echoes);
        free(st->beam_cos);
        free(st->beam_sin);
        free(st->angles_json);
        free(st->seg);
    }
    free(ss->st);
    free(ss->first);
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

void sensors_fire_sonars(sensors_sim *ss, const int *members, int n)
{
    for (int i = 0; i < n; i++) {
        sensors_state *st = &ss->st[members[i]];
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
    int viewer = n > 0 ? ss->st[members[0]].robot : -1;
    for (int i = 1; i < n; i++)
        if (ss->st[members[i]].robot != viewer)
            viewer = -1;
    sensors_scene_sync(ss->scene, viewer);
    /* The one place where the ultrasonic model is called: every receiver at once. */
    for (int i = 0; i < n; i++) {
        sensors_state *st = &ss->st[members[i]];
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
        for (int i = 0; i < ss->n; i++) {
            const sensors_state *st = &ss->st[i];
            if (st->def->kind == WORLD_SENSOR_SONAR && st->next <= t + SENSORS_TIME_TOL &&
                st->next < slot_t)
                slot_t = st->next;
        }
        if (slot_t == INFINITY)
            return count;
        int n = 0;
        for (int i = 0; i < ss->n; i++) {
            const sensors_state *st = &ss->st[i];
            if (st->def->kind == WORLD_SENSOR_SONAR && fabs(st->next - slot_t) <= SENSORS_TIME_TOL)
                ss->members[n++] = i;
        }
        sensors_fire_sonars(ss, ss->members, n);
        for (int i = 0; i < n; i++) {
            sensors_state *st = &ss->st[ss->members[i]];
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
    int count = 0;
    for (int i = 0; i < ss->n; i++) {
        sensors_state *st = &ss->st[i];
        if (st->def->kind == WORLD_SENSOR_SONAR || st->next > t + SENSORS_TIME_TOL)
            continue;
        sample_one(ss, st, t);
        advance(st, t);
        count++;
    }
    count += step_sonars(ss, t);
    update_next_time(ss);
    return count;
}

void sensors_sample_all(sensors_sim *ss, double t)
{
    if (!isfinite(t))
        return;
    for (int i = 0; i < ss->n; i++)
        if (ss->st[i].def->kind != WORLD_SENSOR_SONAR)
            sample_one(ss, &ss->st[i], t);
    /* Sonars group by group, each group on every robot at once. */
    for (int g = 0; g < ss->sonar_groups; g++) {
        int n = 0;
        for (int i = 0; i < ss->n; i++)
            if (ss->st[i].def->kind == WORLD_SENSOR_SONAR && ss->st[i].def->u.sonar.group == g)
                ss->members[n++] = i;
        if (n == 0)
            continue;
        sensors_fire_sonars(ss, ss->members, n);
        for (int i = 0; i < n; i++) {
            sensors_state *st = &ss->st[ss->members[i]];
            sensors_mount_pose(ss, st, st->r.mount);
            st->r.t = t;
        }
    }
}

const sensors_reading *sensors_get(const sensors_sim *ss, int robot, int sensor)
{
    if (robot < 0 || robot >= ss->w->nrobots || sensor < 0 ||
        sensor >= ss->first[robot + 1] - ss->first[robot])
        return NULL;
    return &ss->st[ss->first[robot] + sensor].r;
}

void sensors_set_contact(sensors_sim *ss, int robot, int zone, bool contact)
{
    if (robot < 0 || robot >= ss->w->nrobots || zone < 0 || zone >= WORLD_ZONES)
        return;
    ss->plant_contact[robot][zone] = contact;
}
