/*
 * plant_params.c - a robot type's mechanical values with the scenario's
 * overrides applied (NaN keeps the type's value), checked, and the driven
 * knuckle's stops: max_steer_angle, or short of the trapezoid's dead point.
 */
#include <math.h>
#include <stdio.h>

#include "plant_linkage_priv.h"
#include "plant_priv.h"

/* The driven knuckle stops this far (rad) before the linkage's dead point. */
#define DEAD_POINT_MARGIN (3.0 * M_PI / 180)
/* Less steering range than this (rad) is refused. */
#define MIN_STEER_RANGE (5.0 * M_PI / 180)

/* Applies one override: NaN keeps, anything else must be finite. */
static int apply(double *field, double ov, const char *robot, const char *what,
                 char *err, size_t errlen)
{
    if (isnan(ov))
        return 0;
    if (!isfinite(ov)) {
        snprintf(err, errlen, "robot '%s': plant override %s is infinite", robot, what);
        return -1;
    }
    *field = ov;
    return 0;
}

int plant_check_rules(const plant_rule *rules, size_t n, const char *robot, char *err,
                      size_t errlen)
{
    for (size_t i = 0; i < n; i++) {
        const plant_rule *r = &rules[i];
        if (r->ok && isfinite(r->v))
            continue;
        if (robot)
            snprintf(err, errlen, "robot '%s': %s is %g, it must be %s", robot, r->what, r->v,
                     r->rule);
        else
            snprintf(err, errlen, "plant: %s is %g, it must be %s", r->what, r->v, r->rule);
        return -1;
    }
    return 0;
}

static int check(bool ok, const char *robot, const char *what, double v, const char *rule,
                 char *err, size_t errlen)
{
    return plant_check_rules(&(plant_rule){ok, what, v, rule}, 1, robot, err, errlen);
}

static int check_motor(const world_motor_def *m, const char *robot, const char *which,
                       char *err, size_t errlen)
{
    char what[96];
#define M_CHECK(field, cond, rule)                                                    \
    do {                                                                              \
        snprintf(what, sizeof what, "%s motor " #field, which);                       \
        if (check((cond), robot, what, (double)m->field, rule, err, errlen))          \
            return -1;                                                                \
    } while (0)
    M_CHECK(resistance, m->resistance > 0, "positive (ohm)");
    M_CHECK(inductance, m->inductance >= 0, "zero or positive (H)");
    M_CHECK(torque_constant, m->torque_constant >= 0, "zero or positive (N m/A)");
    M_CHECK(emf_constant, m->emf_constant >= 0, "zero or positive (V s/rad)");
    M_CHECK(rotor_inertia, m->rotor_inertia >= 0, "zero or positive (kg m^2)");
    M_CHECK(gear_ratio, m->gear_ratio > 0, "positive");
    M_CHECK(gear_efficiency, m->gear_efficiency > 0 && m->gear_efficiency <= 1, "in (0, 1]");
    M_CHECK(supply_voltage, m->supply_voltage >= 0, "zero or positive (V)");
    M_CHECK(kinetic_friction, m->kinetic_friction >= 0, "zero or positive (N m)");
    M_CHECK(static_friction, m->static_friction >= m->kinetic_friction,
            "at least the kinetic friction (N m)");
    M_CHECK(viscous_friction, m->viscous_friction >= 0, "zero or positive (N m s/rad)");
    M_CHECK(encoder_ticks, m->encoder_ticks > 0, "positive (counts per motor turn)");
#undef M_CHECK
    return 0;
}

int plant_params_resolve(const world_robot_type *t, const plant_override *ov,
                         plant_params *out, const char *robot, char *err, size_t errlen)
{
    plant_params q = {.ch = t->chassis, .drive = t->drive_motor, .steer = t->steer_motor,
                      .bumper = t->bumper, .tyre_scale = 1.0};
    if (ov) {
        const struct {
            double *field;
            double value;
            const char *name;
        } map[] = {
            {&q.ch.rear_left_wheel_radius, ov->rear_left_wheel_radius, "rear_left_wheel_radius"},
            {&q.ch.rear_right_wheel_radius, ov->rear_right_wheel_radius, "rear_right_wheel_radius"},
            {&q.ch.front_wheel_radius, ov->front_wheel_radius, "front_wheel_radius"},
            {&q.ch.wheelbase, ov->wheelbase, "wheelbase"},
            {&q.ch.rear_track, ov->rear_track, "rear_track"},
            {&q.ch.kingpin_track, ov->kingpin_track, "kingpin_track"},
            {&q.ch.steer_arm_length, ov->steer_arm_length, "steer_arm_length"},
            {&q.ch.steer_arm_angle, ov->steer_arm_angle, "steer_arm_angle"},
            {&q.ch.mass, ov->mass, "mass"},
            {&q.drive.torque_constant, ov->torque_constant, "torque_constant"},
            {&q.drive.emf_constant, ov->emf_constant, "emf_constant"},
            {&q.drive.resistance, ov->resistance, "resistance"},
            {&q.drive.static_friction, ov->drive_static_friction, "drive_static_friction"},
            {&q.drive.kinetic_friction, ov->drive_kinetic_friction, "drive_kinetic_friction"},
            {&q.steer.static_friction, ov->steer_static_friction, "steer_static_friction"},
            {&q.steer.kinetic_friction, ov->steer_kinetic_friction, "steer_kinetic_friction"},
            {&q.tyre_scale, ov->tyre_friction_scale, "tyre_friction_scale"},
            {&q.steer_offset, ov->steer_offset, "steer_offset"},
        };
        for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
            if (apply(map[i].field, map[i].value, robot, map[i].name, err, errlen))
                return -1;
        /* Encoder resolutions: whole counts per motor turn. */
        const struct {
            int *field;
            double value;
            const char *name;
        } ticks[] = {
            {&q.drive.encoder_ticks, ov->drive_encoder_ticks, "drive_encoder_ticks"},
            {&q.steer.encoder_ticks, ov->steer_encoder_ticks, "steer_encoder_ticks"},
        };
        for (size_t i = 0; i < sizeof ticks / sizeof ticks[0]; i++) {
            double v = ticks[i].value;
            if (isnan(v))
                continue;
            if (!(v >= 1 && v <= 1e7 && v == floor(v))) {
                snprintf(err, errlen, "robot '%s': plant override %s is %g, not a whole number "
                         "of counts per motor turn 1..10000000", robot, ticks[i].name, v);
                return -1;
            }
            *ticks[i].field = (int)v;
        }
    }
    const world_chassis_def *c = &q.ch;
    const plant_rule rules[] = {
        {c->wheelbase > 0, "wheelbase", c->wheelbase, "positive (m)"},
        {c->rear_track > 0, "rear_track", c->rear_track, "positive (m)"},
        {c->kingpin_track > 0, "kingpin_track", c->kingpin_track, "positive (m)"},
        {c->rear_left_wheel_radius > 0, "rear_left_wheel_radius", c->rear_left_wheel_radius, "positive (m)"},
        {c->rear_right_wheel_radius > 0, "rear_right_wheel_radius", c->rear_right_wheel_radius, "positive (m)"},
        {c->front_wheel_radius > 0, "front_wheel_radius", c->front_wheel_radius, "positive (m)"},
        {c->wheel_width > 0, "wheel_width", c->wheel_width, "positive (m)"},
        {c->rear_wheel_mass > 0, "rear_wheel_mass", c->rear_wheel_mass, "positive (kg)"},
        {c->front_wheel_mass > 0, "front_wheel_mass", c->front_wheel_mass, "positive (kg)"},
        {c->knuckle_offset >= 0, "knuckle_offset", c->knuckle_offset, "zero or positive (m)"},
        {c->steer_arm_length > 0, "steer_arm_length", c->steer_arm_length, "positive (m)"},
        {fabs(c->steer_arm_angle) < M_PI / 2, "steer_arm_angle", c->steer_arm_angle, "within +-pi/2 (rad)"},
        {c->max_steer_angle > 0 && c->max_steer_angle < M_PI / 2, "max_steer_angle", c->max_steer_angle, "in (0, pi/2) (rad)"},
        {c->mass > 0, "mass", c->mass, "positive (kg)"},
        {isfinite(c->com.x) && isfinite(c->com.y), "com", c->com.x + c->com.y, "finite (m)"},
        {c->com_height > 0, "com_height", c->com_height, "positive (m)"},
        {q.tyre_scale >= 0, "tyre_friction_scale", q.tyre_scale, "zero or positive"},
        {q.bumper.travel >= 0, "bumper travel", q.bumper.travel, "zero or positive (m)"},
        {q.bumper.travel == 0 || q.bumper.stiffness > 0, "bumper stiffness",
         q.bumper.stiffness, "positive with a travel (N/m)"},
        {q.bumper.damping >= 0, "bumper damping", q.bumper.damping, "zero or positive (N s/m)"},
        {q.bumper.switch_travel >= 0 && q.bumper.switch_travel <= q.bumper.travel,
         "bumper switch_travel", q.bumper.switch_travel, "within 0 .. the travel (m)"},
    };
    if (plant_check_rules(rules, sizeof rules / sizeof rules[0], robot, err, errlen))
        return -1;
    if (check_motor(&q.drive, robot, "drive", err, errlen) ||
        check_motor(&q.steer, robot, "steer", err, errlen))
        return -1;
    /* The stops, or short of the dead point where the linkage would lock. */
    plant_linkage lk = plant_linkage_of(c);
    if (lk.rod <= 0) {
        snprintf(err, errlen, "robot '%s': steering arms %.3f m at %.1f deg leave no room "
                 "for a tie rod on a %.3f m kingpin track", robot, c->steer_arm_length,
                 c->steer_arm_angle * 180 / M_PI, c->kingpin_track);
        return -1;
    }
    double stop[2];
    for (int s = 0; s < 2; s++) {
        double reach = plant_linkage_reach(&lk, s ? -1 : 1) - DEAD_POINT_MARGIN;
        if (reach < MIN_STEER_RANGE) {
            snprintf(err, errlen, "robot '%s': the steering linkage locks %.1f deg %s of "
                     "straight (arm %.3f m, arm angle %.1f deg, kingpin track %.3f m)",
                     robot, (reach + DEAD_POINT_MARGIN) * 180 / M_PI, s ? "right" : "left",
                     c->steer_arm_length, c->steer_arm_angle * 180 / M_PI, c->kingpin_track);
            return -1;
        }
        stop[s] = fmin(c->max_steer_angle, reach);
    }
    q.stop_left = stop[0];
    q.stop_right = stop[1];
    *out = q;
    return 0;
}

int plant_check_type(const world_robot_type *t, const plant_override *ov, const char *robot,
                     char *err, size_t errlen)
{
    plant_params q;
    return plant_params_resolve(t, ov, &q, robot ? robot : t->name, err, errlen);
}
