/*
 * plant_pose.c - putting a robot at a pose: in its rest state (as settled on
 * its tyres at creation), the steering at a given angle, at rest.
 */
#include <math.h>

#include "plant_priv.h"

/* c = a b for ODE's 3x4 row-major rotation matrices. */
static void mat_mul(const dReal *a, const dReal *b, dMatrix3 c)
{
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            c[4 * i + j] = a[4 * i] * b[j] + a[4 * i + 1] * b[4 + j] + a[4 * i + 2] * b[8 + j];
        c[4 * i + 3] = 0;
    }
}

static void mat_apply(const dReal *a, const double v[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = a[4 * i] * v[0] + a[4 * i + 1] * v[1] + a[4 * i + 2] * v[2];
}

static void still(dBodyID b)
{
    dBodySetLinearVel(b, 0, 0, 0);
    dBodySetAngularVel(b, 0, 0, 0);
    dBodySetForce(b, 0, 0, 0);
    dBodySetTorque(b, 0, 0, 0);
}

void plant_pose_robot(plant_robot *r, double x, double y, double yaw, double steer_left)
{
    dMatrix3 rz, rc;
    dRFromAxisAndAngle(rz, 0, 0, 1, yaw);
    mat_mul(rz, r->rest_tilt, rc);
    /* The origin at its rest height, the chassis centre from it. */
    double o[3] = {x, y, r->rest_z}, c[3];
    mat_apply(rc, r->com_chassis, c);
    for (int k = 0; k < 3; k++)
        c[k] += o[k];
    dBodySetPosition(r->chassis, c[0], c[1], c[2]);
    dBodySetRotation(r->chassis, rc);
    still(r->chassis);
    plant_steer_set(r, steer_left);
    for (int k = 0; k < PLANT_WHEELS; k++) {
        r->wheel[k].spin = 0;
        r->wheel[k].stuck = r->wheel[k].static_friction > 0 || r->wheel[k].kinetic_friction > 0;
        r->wheel[k].dir = 0;
    }
    plant_update_encoders(r);
    plant_watch_reset(r);
}

void plant_rest_robot(plant_robot *r)
{
    double o[3], yaw;
    plant_robot_origin(r, o, &yaw);
    dMatrix3 unyaw;
    dRFromAxisAndAngle(unyaw, 0, 0, 1, -yaw);
    r->rest_z = o[2];
    mat_mul(unyaw, dBodyGetRotation(r->chassis), r->rest_tilt);
}
