/*
 * plant_tyre.c - the tyre law: combined slip in a friction cone, and the
 * tyre's torques (rolling resistance, bore torque, self-aligning torque).
 *
 * Combined slip (a brush model with a parabolic pressure over the contact
 * patch, its stiffness taken apart per direction as TMeasy does): with the
 * slip ratio sx and the lateral slip sy (tan of the slip angle) of the
 * step's start, the linear forces per unit load are kx sx and ky sy (kx, ky:
 * the floor material's slip and cornering stiffness), and
 *
 *     sigma = |(kx sx, ky sy)| / (3 mu),
 *     |F| = mu N (1 - (1 - sigma)^3) for sigma < 1, mu N beyond,
 *
 * along (kx sx, ky sy): stiffness kx N, ky N at small slip, saturation at
 * mu N when the whole patch slides (sigma = 1). Inside ODE's LCP each row
 * stays a force-dependent slip (plant_wheel.c); the law enters as the
 * secant of that curve, g = F_linear / F = 3 / (3 - 3 sigma + sigma^2)
 * below sliding and 3 sigma beyond, multiplying both rows' compliance.
 *
 * The cone: ODE's friction (dContactApprox1) caps each row at its own mu N,
 * a pyramid that let a tyre braking in a turn carry 1.27 mu N. Here the
 * rows share mu by the direction u of the step's force: caps
 * mu sqrt((1 - b) ux^2 + b / 2) and mu sqrt((1 - b) uy^2 + b / 2) with
 * b = (1 - sigma)^3, the brush's reserve. Their squares add up to mu^2, so
 * the resultant never exceeds mu N; each cap still exceeds the law's force
 * in its direction, so a tyre within the cone is not held back, and one at
 * rest (b = 1) grips equally both ways.
 *
 * Tyre torques, all from the contact patch of half length
 * a = sqrt(2 r d) (d: the tyre's deflection, this step's contact depth):
 * - rolling resistance, the force rolling_resistance N against the rolling,
 *   as its moment r f N on the wheel's spin (plant_wheel.c);
 * - bore torque, bore_friction N 2a/3 of a patch turning on the spot (a disc
 *   of radius a under uniform pressure), on the steering (plant_linkage.c).
 *   A rolling tyre renews its patch and resists turning far less: the
 *   torque is that times (a |w| + BORE_SPEED) / (BORE_SPEED + slide |v|),
 *   at most 1, with w the knuckle's rate, v the rolling speed and slide =
 *   3 mu / kx the slip at which the brush slides (the patch's edge turning at
 *   a |w| slides once that exceeds the slip it can take while rolling);
 * - self-aligning torque, the lateral force acting the pneumatic trail
 *   t = aligning_trail a (1 - sigma)^3 g behind the patch's centre (the
 *   brush's a/3 at small slip, 0 once the patch slides).
 */
#include <math.h>

#include "plant_priv.h"

/* m/s: a standing tyre has its full bore torque; rolling, it keeps it while
   its edge's speed a |w| outruns slide |v|, this speed added to both (the
   regularisation of the Coulomb torque where both are nil). */
#define BORE_SPEED 1e-3
/* The least share of mu^2 a row keeps: a row with no room at all (both
   bounds 0) makes ODE's LCP degenerate. */
#define MIN_SHARE 1e-4
/* Fixed-point steps of the combined slip (see plant_tyre_law). */
#define SIGMA_STEPS 4

/* The brush's secant g = F_linear / F at sigma, and its reserve (1 - sigma)^3. */
static double slip_secant(double sigma, double *reserve)
{
    if (sigma >= 1) {
        *reserve = 0;
        return 3 * sigma;
    }
    double q = 1 - sigma;
    *reserve = q * q * q;
    return 3 / (3 - 3 * sigma + sigma * sigma);
}

static double stiffness(double material, double fallback)
{
    return material > 0 ? material : fallback;
}

double plant_tyre_rolling(const plant_world *p, const plant_wheel *w)
{
    if (w->material < 0)
        return 0;
    return p->world->materials[w->material].rolling_resistance * fmax(w->load, 0.0) * w->radius;
}

void plant_tyre_law(const plant_world *p, plant_wheel *w, int m, double mu, double load, double vx,
                    double ref, double extra, double sy, plant_tyre *t)
{
    const world_material *mat = &p->world->materials[m];
    double kx = stiffness(mat->tyre_slip_stiffness, p->def.tyre_slip_stiffness);
    double ky = stiffness(mat->tyre_cornering_stiffness, p->def.tyre_cornering_stiffness);
    /* The rolling row's force per unit load is vx / (g ref / kx + extra N):
       the tyre's slip and the wheel's spin share the slip velocity, so that
       the spin (a free wheel's, which follows the floor, or one a motor
       drives) can set the force rather than the slip. Its tyre slip, kx s =
       g fx, and the lateral one make sigma; sigma sets g: a few fixed-point
       steps from the linear tyre (g = 1), rising to the solution. */
    double fx = 0, fy = 0, g = 1, sigma = 0, reserve = 1;
    double sy3 = mu > 0 ? ky * fabs(sy) / (3 * mu) : 0;
    for (int i = 0; i < SIGMA_STEPS; i++) {
        fx = vx / (g * ref / kx + extra * load);
        fy = ky * sy / g;
        double sx3 = mu > 0 ? g * fx / (3 * mu) : 0, last = g;
        sigma = sqrt(sx3 * sx3 + sy3 * sy3);
        g = slip_secant(sigma, &reserve);
        if (fabs(g - last) < 1e-9 * g)
            break;
    }
    t->comp[0] = g / (kx * load);
    t->comp[1] = g / (ky * load);
    double f2 = fx * fx + fy * fy, ux2 = f2 > 0 ? fx * fx / f2 : 0.5;
    double share = (1 - reserve) * ux2 + 0.5 * reserve;
    share = fmin(fmax(share, MIN_SHARE), 1 - MIN_SHARE);
    t->cap[0] = mu * sqrt(share);
    t->cap[1] = mu * sqrt(1 - share);

    double d = fmin(fmax(w->depth, 0.0), w->radius);
    w->patch = sqrt(2 * w->radius * d);
    w->sigma = sigma;
    w->slide = kx > 0 ? 3 * mu / kx : 0;
    w->bore_max = mat->bore_friction * fmax(w->load, 0.0) * 2 * w->patch / 3;
    w->trail = mat->aligning_trail * w->patch * reserve * g;
}

double plant_tyre_bore(const plant_wheel *w, double rate)
{
    if (!w->joint || w->bore_max <= 0)
        return 0;
    double v = fabs(w->spin * w->radius);
    return w->bore_max *
           fmin((w->patch * fabs(rate) + BORE_SPEED) / (BORE_SPEED + w->slide * v), 1.0);
}
