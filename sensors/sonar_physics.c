/*
 * sonar_physics.c - the physics of one ultrasonic transducer and its air:
 * speed of sound, absorption (ISO 9613-1), the baffled-piston directivity
 * and the deterministic bundle of rays that samples its beam.
 */
#include <math.h>
#include <stdio.h>

#include "sonar_priv.h"

double sensors_sonar_speed(const world_sonar_def *d)
{
    if (d->speed_of_sound > 0.0)
        return d->speed_of_sound;
    /* Ideal gas, dry air: c grows as the square root of absolute temperature. */
    return 331.3 * sqrt(1.0 + d->temperature / 273.15);
}

double sensors_sonar_absorption(const world_sonar_def *d)
{
    if (d->absorption >= 0.0)
        return d->absorption;
    /* ISO 9613-1:1993, equations (3) to (5) and annex B, at sea-level pressure. */
    const double pr = 101.325, pa = 101.325; /* kPa */
    const double t0 = 293.15, t01 = 273.16;  /* K */
    double T = d->temperature + 273.15;
    double f = d->frequency;
    double csat = -6.8346 * pow(t01 / T, 1.261) + 4.6151;
    double h = 100.0 * d->humidity * pow(10.0, csat) * (pr / pa); /* % molar water vapour */
    double fro = (pa / pr) * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h));
    double frn = (pa / pr) * pow(T / t0, -0.5) *
                 (9.0 + 280.0 * h * exp(-4.170 * (pow(T / t0, -1.0 / 3.0) - 1.0)));
    double relax = 0.01275 * exp(-2239.1 / T) / (fro + f * f / fro) +
                   0.1068 * exp(-3352.0 / T) / (frn + f * f / frn);
    return 8.686 * f * f *
           (1.84e-11 * (pr / pa) * sqrt(T / t0) + pow(T / t0, -2.5) * relax);
}

/*
 * 2 J1(x) / x, from the polynomial approximations of Abramowitz and Stegun
 * (9.4.4 below x = 3, 9.4.6 above): absolute error under 1e-7, several
 * times cheaper than the C library's j1(), which matters at one call per
 * ray and receiver.
 */
static double jinc(double x)
{
    if (x <= 3.0) {
        double y = (x / 3.0) * (x / 3.0);
        return 2.0 * (0.5 + y * (-0.56249985 + y * (0.21093573 + y * (-0.03954289 +
                      y * (0.00443319 + y * (-0.00031761 + y * 0.00001109))))));
    }
    double y = 3.0 / x;
    double f1 = 0.79788456 + y * (0.00000156 + y * (0.01659667 + y * (0.00017105 +
                y * (-0.00249511 + y * (0.00113653 + y * -0.00020033)))));
    double th = x - 2.35619449 + y * (0.12499612 + y * (0.00005650 + y * (-0.00637879 +
                y * (0.00074348 + y * (0.00079824 + y * -0.00029166)))));
    return 2.0 * f1 * cos(th) / (x * sqrt(x));
}

double sensors_sonar_piston(double ka, double cth)
{
    /* A baffled piston radiates into the half-space in front of it only. */
    if (!(cth > 0.0))
        return 0.0;
    double sth = sqrt(fmax(0.0, 1.0 - cth * cth));
    return jinc(ka * sth);
}

double sensors_sonar_directivity(const world_sonar_def *d, double theta)
{
    double k = 2.0 * M_PI * d->frequency / sensors_sonar_speed(d);
    return sensors_sonar_piston(k * d->radius, cos(theta));
}

/* Puts "field must be ..." into err and returns -1. */
static int bad(char *err, size_t errlen, const char *what)
{
    snprintf(err, errlen, "sonar: %s", what);
    return -1;
}

int sensors_sonar_check(const world_sonar_def *d, char *err, size_t errlen)
{
    if (!(isfinite(d->frequency) && d->frequency > 0.0))
        return bad(err, errlen, "frequency must be a positive number of Hz");
    if (!(isfinite(d->radius) && d->radius > 0.0))
        return bad(err, errlen, "radius must be a positive number of metres");
    if (!(isfinite(d->min_range) && d->min_range >= 0.0))
        return bad(err, errlen, "min_range must be >= 0 m");
    if (!(isfinite(d->max_range) && d->max_range > d->min_range))
        return bad(err, errlen, "max_range must be a finite number of metres above min_range");
    if (!isfinite(d->threshold))
        return bad(err, errlen, "threshold must be a finite number of dB");
    if (d->rays < 1 || d->rays > 100000)
        return bad(err, errlen, "rays must be between 1 and 100000");
    if (d->max_reflections < 1 || d->max_reflections > SENSORS_MAX_PATH)
        return bad(err, errlen, "max_reflections must be between 1 and 8");
    if (!(isfinite(d->temperature) && d->temperature > -100.0 && d->temperature < 100.0))
        return bad(err, errlen, "temperature must be between -100 and 100 degrees C");
    if (!(isfinite(d->humidity) && d->humidity >= 0.0 && d->humidity <= 1.0))
        return bad(err, errlen, "humidity must be a fraction between 0 and 1");
    if (!isfinite(d->absorption))
        return bad(err, errlen, "absorption must be a finite number of dB/m (< 0 for ISO 9613-1)");
    if (!isfinite(d->speed_of_sound))
        return bad(err, errlen, "speed_of_sound must be a finite number of m/s (<= 0 for the temperature's)");
    if (!(isfinite(d->tof_noise) && d->tof_noise >= 0.0))
        return bad(err, errlen, "tof_noise must be >= 0 s");
    if (!(isfinite(d->threshold_noise) && d->threshold_noise >= 0.0))
        return bad(err, errlen, "threshold_noise must be >= 0 dB");
    return 0;
}

static bool finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* True if a and b make the same air and the same transducer (all that
   sensors_sonar_resolve works out besides the frame). */
static bool same_physics(const world_sonar_def *a, const world_sonar_def *b)
{
    return a == b ||
           (a->frequency == b->frequency && a->radius == b->radius &&
            a->min_range == b->min_range && a->max_range == b->max_range &&
            a->threshold == b->threshold && a->temperature == b->temperature &&
            a->humidity == b->humidity && a->absorption == b->absorption &&
            a->speed_of_sound == b->speed_of_sound);
}

bool sensors_sonar_resolve(const sensors_sonar_tx *tx, const sonar_xdcr *like, sonar_xdcr *x)
{
    char why[160];
    if (!tx->def || sensors_sonar_check(tx->def, why, sizeof why) || !finite3(tx->pos) ||
        !isfinite(tx->yaw) || !isfinite(tx->pitch))
        return false;
    const world_sonar_def *d = tx->def;
    x->tx = tx;
    double cy = cos(tx->yaw), sy = sin(tx->yaw), cp = cos(tx->pitch), sp = sin(tx->pitch);
    x->axis[0] = cp * cy;
    x->axis[1] = cp * sy;
    x->axis[2] = sp;
    x->right[0] = sy;
    x->right[1] = -cy;
    x->right[2] = 0.0;
    /* up = right x axis: completes a right-handed frame whatever the pitch. */
    x->up[0] = -cy * sp;
    x->up[1] = -sy * sp;
    x->up[2] = cp;
    /* A ring's transducers share one def's values: the air is worked out once. */
    if (like && same_physics(like->tx->def, d)) {
        x->c = like->c;
        x->inv_c = like->inv_c;
        x->alpha = like->alpha;
        x->alpha_np = like->alpha_np;
        x->ka = like->ka;
        x->listen0 = like->listen0;
        x->listen1 = like->listen1;
        x->resolution = like->resolution;
        x->thr_db = like->thr_db;
        return true;
    }
    x->c = sensors_sonar_speed(d);
    x->inv_c = 1.0 / x->c;
    x->alpha = sensors_sonar_absorption(d);
    x->alpha_np = x->alpha * M_LN10 / 20.0;
    x->ka = 2.0 * M_PI * d->frequency / x->c * d->radius;
    x->listen0 = 2.0 * d->min_range / x->c;
    x->listen1 = 2.0 * d->max_range / x->c;
    x->resolution = SONAR_BURST_CYCLES / d->frequency;
    x->thr_db = d->threshold;
    return isfinite(x->c) && x->c > 0.0 && isfinite(x->alpha) && x->alpha >= 0.0;
}

/* Polar angle whose ka sin(theta) is xx, or pi/2 if the beam is wider. */
static double lobe_angle(double ka, double xx)
{
    return xx >= ka ? M_PI / 2.0 : asin(xx / ka);
}

/*
 * Rays on a spherical zone between polar angles whose cosines are c0 > c1,
 * equal solid angle each: a Fibonacci spiral (cos theta stratified, azimuth
 * by the golden angle), so that the pattern is fixed and even.
 */
static void zone(sonar_bundle *b, int first, int n, double c0, double c1, double phase)
{
    const double golden = M_PI * (3.0 - sqrt(5.0));
    const double cg = cos(golden), sg = sin(golden);
    double domega = 2.0 * M_PI * (c0 - c1) / n;
    /* The azimuth turns by the golden angle each ray: a rotation, not a sine per ray. */
    double ca = cos(phase), sa = sin(phase);
    for (int i = 0; i < n; i++) {
        double ct = c0 - (c0 - c1) * (i + 0.5) / n;
        double st = sqrt(fmax(0.0, 1.0 - ct * ct));
        double *l = b->loc[first + i];
        l[0] = ct;
        l[1] = st * ca;
        l[2] = st * sa;
        double c2 = ca * cg - sa * sg;
        sa = sa * cg + ca * sg;
        ca = c2;
        double dd = sensors_sonar_piston(b->ka, ct);
        /* On-axis intensity 1 at 1 m: the ray carries D^2 per steradian. */
        b->energy[first + i] = dd * dd * domega;
        b->width[first + i] = sqrt(domega);
    }
}

void sensors_sonar_bundle(double ka, int n, sonar_bundle *b)
{
    b->n = n;
    b->ka = ka;
    double t1 = lobe_angle(ka, SONAR_J1_ZERO1);
    double t2 = lobe_angle(ka, SONAR_BUNDLE_X);
    /* Half the rays in the main lobe, where nearly all the energy is. */
    int nin = n > 1 && t2 > t1 ? n / 2 : n;
    zone(b, 0, nin, 1.0, cos(t1), 0.0);
    if (n > nin)
        zone(b, nin, n - nin, cos(t1), cos(t2), 0.5);
}
