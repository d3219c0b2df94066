/*
 * test_sonar.c - the ultrasonic model against acoustics worked out by hand:
 * perpendicular ranges, piston directivity, image sources, spreading and
 * absorption, crosstalk, blanking and noise. Worlds are built in code and
 * traced by the real Embree scene.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <jansson.h>

#include "sensors.h"

#define C_AIR 343.0        /* m/s, set on every test transducer */
#define ALPHA 1.6          /* dB/m, set on every test transducer */
#define FREQ 49.4e3        /* Hz, Polaroid */
#define RADIUS 0.0192      /* m, Polaroid */
#define MAX_ECHOES 64

enum { SMOOTH = 0, ROUGH = 1, ANECHOIC = 2, ROBOT = 3 };

/* ka of the Polaroid transducer in the test air. */
static double ka(void)
{
    return 2.0 * M_PI * FREQ / C_AIR * RADIUS;
}

/* One-way piston directivity, written out from the textbook formula. */
static double piston(double theta)
{
    double x = ka() * sin(theta);
    return fabs(x) < 1e-12 ? 1.0 : 2.0 * j1(x) / x;
}

/* Pressure factor of the air over a path of l metres. */
static double air(double l)
{
    return pow(10.0, -ALPHA * l / 20.0);
}

static double db(double a)
{
    return 20.0 * log10(a);
}

/* --- worlds built in code ------------------------------------------------ */

static void add_material(world_db *w, const char *name, double refl, double rough)
{
    w->materials = realloc(w->materials, sizeof *w->materials * (size_t)(w->nmaterials + 1));
    assert_non_null(w->materials);
    world_material *m = &w->materials[w->nmaterials++];
    memset(m, 0, sizeof *m);
    snprintf(m->name, sizeof m->name, "%s", name);
    m->sound_reflectivity = refl;
    m->sound_roughness = rough;
    m->light_reflectivity = 0.5;
    m->friction = 0.8;
}

/* An empty world: the floor absorbs all sound unless told otherwise. */
static void world_init(world_db *w, int floor_material)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "sonar test");
    add_material(w, "smooth", 1.0, 0.0);
    add_material(w, "rough", 1.0, 1.0);
    add_material(w, "anechoic", 0.0, 0.0);
    add_material(w, "robot", 1.0, 0.0);
    w->floor.min = (world_vec2){-30.0, -30.0};
    w->floor.max = (world_vec2){30.0, 30.0};
    w->floor.material = floor_material;
}

/*
 * A wall whose front face runs from a to b (z 0..2 m), 0.2 m thick on the
 * side away from the origin: seen from the origin, the face is exactly a-b.
 */
static void add_wall(world_db *w, const char *name, double ax, double ay, double bx,
                     double by, int material)
{
    double dx = bx - ax, dy = by - ay, l = sqrt(dx * dx + dy * dy);
    double mx = dy / l * 0.2, my = -dx / l * 0.2;
    if (mx * (ax + bx) + my * (ay + by) < 0.0) {
        mx = -mx;
        my = -my;
    }
    w->obstacles = realloc(w->obstacles, sizeof *w->obstacles * (size_t)(w->nobstacles + 1));
    assert_non_null(w->obstacles);
    world_obstacle *o = &w->obstacles[w->nobstacles++];
    memset(o, 0, sizeof *o);
    snprintf(o->name, sizeof o->name, "%s", name);
    o->shape.n = 4;
    o->shape.v = malloc(sizeof *o->shape.v * 4);
    assert_non_null(o->shape.v);
    world_vec2 v[4] = {{ax, ay}, {ax + mx, ay + my}, {bx + mx, by + my}, {bx, by}};
    /* Counter-clockwise, as the loader leaves every polygon. */
    if (world_polygon_area(v, 4) < 0.0) {
        world_vec2 t = v[1];
        v[1] = v[3];
        v[3] = t;
    }
    memcpy(o->shape.v, v, sizeof v);
    o->z_bottom = 0.0;
    o->z_top = 2.0;
    o->material = material;
}

/* The Polaroid with the test air, no noise, at a chosen threshold. */
static world_sonar_def sonar_def(double threshold_db)
{
    world_sensor_def sd;
    world_sensor_default(&sd, WORLD_SENSOR_SONAR);
    world_sonar_def d = sd.u.sonar;
    d.frequency = FREQ;
    d.radius = RADIUS;
    d.speed_of_sound = C_AIR;
    d.absorption = ALPHA;
    d.threshold = threshold_db;
    d.tof_noise = 0.0;
    d.threshold_noise = 0.0;
    return d;
}

static sensors_sonar_tx tx_at(const world_sonar_def *d, double x, double y, double z,
                              double yaw)
{
    return (sensors_sonar_tx){.def = d, .pos = {x, y, z}, .yaw = yaw, .pitch = 0.0,
                              .robot = -1, .sensor = 0};
}

typedef struct reading_buf {
    sensors_reading r;
    sensors_echo e[MAX_ECHOES];
} reading_buf;

static void reading_init(reading_buf *b)
{
    memset(b, 0, sizeof *b);
    b->r.kind = WORLD_SENSOR_SONAR;
    b->r.echoes = b->e;
}

static sensors_scene *scene_of(const world_db *w)
{
    char err[256] = "";
    sensors_scene *s = sensors_scene_create(w, err, sizeof err);
    if (!s)
        fail_msg("scene: %s", err);
    return s;
}

/* One transducer pinging alone. */
static const sensors_reading *ping1(const sensors_scene *s, const sensors_sonar_tx *tx,
                                    reading_buf *b)
{
    uint64_t rng = 12345;
    reading_init(b);
    sensors_sonar_ping(s, tx, 1, 0, &rng, &b->r, MAX_ECHOES);
    return &b->r;
}

/* The echo that gave the reading: the first one detected. */
static const sensors_echo *detected(const sensors_reading *r)
{
    for (int i = 0; i < r->nechoes; i++)
        if (r->echoes[i].range == r->range)
            return &r->echoes[i];
    fail_msg("no echo in the train gives the range %.4f", r->range);
    return NULL;
}

static void assert_near(double got, double want, double rel, const char *what)
{
    if (!(fabs(got - want) <= rel * fabs(want)))
        fail_msg("%s: got %.6f, expected %.6f within %.2f %%", what, got, want, 100.0 * rel);
}

/* --- the tests ------------------------------------------------------------- */

/* A smooth wall 2 m ahead: range 2 m, amplitude 1/2 of the 1 m mirror times 4 m of air. */
static void wall_at_2m(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ANECHOIC);
    add_wall(&w, "wall", 2.0, 5.0, 2.0, -5.0, SMOOTH);
    sensors_scene *s = scene_of(&w);
    world_sonar_def d = sonar_def(-60.0);
    sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, 0.0);
    reading_buf b;
    const sensors_reading *r = ping1(s, &tx, &b);
    assert_near(r->range, 2.0, 0.01, "range of a wall at 2 m");
    assert_true(r->nechoes >= 1);
    assert_near(detected(r)->range, 2.0, 0.01, "first echo");
    assert_near(detected(r)->t, 4.0 / C_AIR, 0.01, "time of flight");
    /* Image source 4 m away: 2 m / 4 m of the reference, times 4 m of air. */
    assert_near(detected(r)->amplitude, 0.5 * air(4.0), 0.01, "amplitude");
    assert_int_equal(detected(r)->npath, 1);
    assert_int_equal(detected(r)->path_obstacle[0], 0);
    assert_int_equal(detected(r)->path_robot[0], -1);
    assert_string_equal(sensors_surface_name(s, detected(r)->path_obstacle[0], -1), "wall");
    assert_near(r->threshold, pow(10.0, -60.0 / 20.0), 1e-9, "threshold as amplitude");
    sensors_scene_destroy(s);
    world_free(&w);
}

/*
 * Turning in front of a smooth wall: the echo comes back along the normal,
 * with amplitude D(theta)^2 / 2 times the air. It is heard at the
 * perpendicular range exactly when that beats the threshold (main lobe, and
 * side lobes at a low threshold), and not otherwise.
 */
static void rotate_smooth_wall(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ANECHOIC);
    add_wall(&w, "wall", 2.0, 8.0, 2.0, -8.0, SMOOTH);
    sensors_scene *s = scene_of(&w);
    const double thresholds[2] = {-45.0, -60.0};
    int seen[2] = {0, 0}, lost[2] = {0, 0}, widest[2] = {-1, -1};
    for (int k = 0; k < 2; k++) {
        world_sonar_def d = sonar_def(thresholds[k]);
        for (int deg = 0; deg <= 60; deg++) {
            double th = deg * M_PI / 180.0;
            double want = 0.5 * piston(th) * piston(th) * air(4.0);
            double margin = db(want) - thresholds[k];
            if (fabs(margin) < 1.0)
                continue; /* too close to the threshold to call */
            sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, th);
            reading_buf b;
            const sensors_reading *r = ping1(s, &tx, &b);
            if (margin > 0.0) {
                if (isnan(r->range))
                    fail_msg("threshold %g dB, %d deg: wall lost, expected %.1f dB",
                             thresholds[k], deg, db(want));
                assert_near(r->range, 2.0, 0.01, "range while the normal is in the beam");
                assert_near(detected(r)->amplitude, want, 0.01, "echo amplitude");
                seen[k]++;
                widest[k] = deg;
            } else {
                if (!isnan(r->range))
                    fail_msg("threshold %g dB, %d deg: range %.3f, expected none (%.1f dB)",
                             thresholds[k], deg, r->range, db(want));
                lost[k]++;
            }
        }
    }
    /* -45 dB: the main lobe only (to about 10.6 deg); -60 dB: the side lobes too. */
    assert_int_equal(seen[0], 11);
    assert_int_equal(widest[0], 10);
    assert_true(widest[1] > 20); /* past the first null at 12.7 deg */
    assert_true(seen[1] > seen[0] + 5);
    assert_true(lost[0] > 40 && lost[1] > 30);
    sensors_scene_destroy(s);
    world_free(&w);
}

/*
 * A rough wall scatters back from every point of the footprint: it answers
 * at every angle, between the perpendicular distance and the distance along
 * the axis (where the beam's energy is).
 */
static void rotate_rough_wall(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ANECHOIC);
    add_wall(&w, "rough wall", 2.0, 8.0, 2.0, -8.0, ROUGH);
    sensors_scene *s = scene_of(&w);
    world_sonar_def d = sonar_def(-45.0);
    for (int deg = 0; deg <= 45; deg += 3) {
        double th = deg * M_PI / 180.0;
        sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, th);
        reading_buf b;
        const sensors_reading *r = ping1(s, &tx, &b);
        if (isnan(r->range))
            fail_msg("rough wall lost at %d deg", deg);
        if (!(r->range >= 2.0 * 0.99 && r->range <= 2.0 / cos(th) * 1.01))
            fail_msg("rough wall at %d deg: range %.3f outside [2, %.3f]", deg, r->range,
                     2.0 / cos(th));
    }
    sensors_scene_destroy(s);
    world_free(&w);
}

/*
 * A fully rough wall (Lambert, reflectivity 1) at normal incidence: the
 * echo is the back-scatter integral over the beam, each solid angle dW at
 * psi off the normal lit by D^2 and heard through D^2, scattered by
 * cos(psi) / pi and spread over s^2 = (d / cos psi)^2:
 *   A = 2 sqrt( int D(psi)^4 cos^3(psi) dW / (pi d^2) ) air(2 d).
 * Worked out here by quadrature over the whole front half-space.
 */
static void rough_wall_amplitude(void **state)
{
    (void)state;
    const double d = 2.0;
    double sum = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; i++) {
        double psi = (i + 0.5) / n * (M_PI / 2.0);
        double dd = piston(psi);
        sum += dd * dd * dd * dd * pow(cos(psi), 3.0) * 2.0 * M_PI * sin(psi) * (M_PI / 2.0) / n;
    }
    double want = 2.0 * sqrt(sum / (M_PI * d * d)) * air(2.0 * d);
    world_db w;
    world_init(&w, ANECHOIC);
    add_wall(&w, "rough wall", d, 8.0, d, -8.0, ROUGH);
    sensors_scene *s = scene_of(&w);
    world_sonar_def def = sonar_def(-45.0);
    sensors_sonar_tx tx = tx_at(&def, 0.0, 0.0, 1.0, 0.0);
    reading_buf b;
    const sensors_reading *r = ping1(s, &tx, &b);
    if (isnan(r->range))
        fail_msg("rough wall not heard");
    assert_near(detected(r)->amplitude, want, 0.05, "Lambert back-scatter");
    /* The smooth wall's echo is much louder: about 14 dB. */
    assert_true(db(0.5 * air(2.0 * d)) - db(want) > 12.0);
    sensors_scene_destroy(s);
    world_free(&w);
}

/* A 90-degree corner 2.5 m away along heading h, opening towards the origin. */
static void corner_world(world_db *w, double h)
{
    world_init(w, ANECHOIC);
    const double r = 2.5, arm = 3.0;
    double cx = r * cos(h), cy = r * sin(h);
    double la = h + M_PI - M_PI / 4.0, ra = h + M_PI + M_PI / 4.0;
    add_wall(w, "left wall", cx + arm * cos(ra), cy + arm * sin(ra), cx, cy, SMOOTH);
    add_wall(w, "right wall", cx, cy, cx + arm * cos(la), cy + arm * sin(la), SMOOTH);
}

/*
 * Retro-reflection: two bounces send the ping back the way it came, so the
 * corner answers at its own distance from every orientation that keeps it
 * in the beam, with amplitude D(theta)^2 2 / (2 r) times 2 r of air.
 */
static void corner_retro(void **state)
{
    (void)state;
    world_db w;
    corner_world(&w, 0.0);
    sensors_scene *s = scene_of(&w);
    world_sonar_def d = sonar_def(-45.0);
    int seen = 0;
    for (int deg = -20; deg <= 20; deg++) {
        double th = deg * M_PI / 180.0;
        double want = 2.0 / 5.0 * piston(th) * piston(th) * air(5.0);
        double margin = db(want) - d.threshold;
        if (fabs(margin) < 1.0)
            continue;
        sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, th);
        reading_buf b;
        const sensors_reading *r = ping1(s, &tx, &b);
        if (margin > 0.0) {
            if (isnan(r->range))
                fail_msg("corner lost at %d deg", deg);
            assert_near(r->range, 2.5, 0.01, "corner range");
            assert_near(detected(r)->amplitude, want, 0.01, "corner amplitude");
            assert_int_equal(detected(r)->npath, 2);
            assert_true(detected(r)->path_obstacle[0] != detected(r)->path_obstacle[1]);
            seen++;
        } else if (!isnan(r->range)) {
            fail_msg("corner at %d deg: range %.3f, expected none", deg, r->range);
        }
    }
    assert_true(seen >= 15);
    /* From other places around it, facing it: always its distance. */
    for (int deg = -25; deg <= 25; deg += 5) {
        double b = deg * M_PI / 180.0;
        double x = 2.5 - 2.5 * cos(b), y = 2.5 * sin(b);
        sensors_sonar_tx tx = tx_at(&d, x, y, 1.0, atan2(-y, 2.5 - x));
        reading_buf rb;
        const sensors_reading *r = ping1(s, &tx, &rb);
        if (isnan(r->range))
            fail_msg("corner lost from %d deg around it", deg);
        assert_near(r->range, 2.5, 0.01, "corner range from around it");
        assert_near(detected(r)->amplitude, 0.4 * air(5.0), 0.01, "corner amplitude on axis");
    }
    sensors_scene_destroy(s);
    world_free(&w);
    /* Corners turned every way: the walls' float vertices leave them a hair
       apart or overlapping, and the edge still answers, once. */
    for (int k = 0; k < 24; k++) {
        double h = k * (2.0 * M_PI / 24.0) + 0.1;
        corner_world(&w, h);
        s = scene_of(&w);
        sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, h);
        reading_buf rb;
        const sensors_reading *r = ping1(s, &tx, &rb);
        if (isnan(r->range))
            fail_msg("corner at heading %.2f rad lost", h);
        assert_near(r->range, 2.5, 0.01, "turned corner range");
        assert_near(detected(r)->amplitude, 0.4 * air(5.0), 0.01, "turned corner amplitude");
        sensors_scene_destroy(s);
        world_free(&w);
    }
}

/* Mirror image of point p in the vertical plane through q with unit normal n. */
static void mirror2(const double p[2], const double q[2], const double n[2], double out[2])
{
    double s = (p[0] - q[0]) * n[0] + (p[1] - q[1]) * n[1];
    out[0] = p[0] - 2.0 * s * n[0];
    out[1] = p[1] - 2.0 * s * n[1];
}

/*
 * Multipath: a short mirror at 45 degrees 3 m ahead sends the ping sideways
 * onto a second, tilted mirror that returns it to the transducer. Neither
 * mirror has its foot of perpendicular on it, so the only echo is the
 * two-wall path, and the range is too long: half the distance from the
 * transducer to its image through both mirrors.
 */
static void two_wall_path(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ANECHOIC);
    const double h = 0.4;
    /* Mirror A: the line x - y = 3, 0.6 m long around (3, 0). */
    add_wall(&w, "mirror A", 3.0 - 0.3, -0.3, 3.0 + 0.3, 0.3, SMOOTH);
    /* Mirror B at (3, h): its normal halves the turn from +y back to the origin. */
    double back = sqrt(9.0 + h * h);
    double nb[2] = {-3.0 / back, -h / back - 1.0};
    double nl = sqrt(nb[0] * nb[0] + nb[1] * nb[1]);
    nb[0] /= nl;
    nb[1] /= nl;
    double tb[2] = {-nb[1], nb[0]};
    add_wall(&w, "mirror B", 3.0 - 0.3 * tb[0], h - 0.3 * tb[1], 3.0 + 0.3 * tb[0],
             h + 0.3 * tb[1], SMOOTH);
    sensors_scene *s = scene_of(&w);
    /* By hand: the image of the origin through A, then through B. */
    const double o[2] = {0.0, 0.0}, qa[2] = {3.0, 0.0}, qb[2] = {3.0, h};
    const double na[2] = {-1.0 / sqrt(2.0), 1.0 / sqrt(2.0)};
    double i1[2], i2[2];
    mirror2(o, qa, na, i1);
    mirror2(i1, qb, nb, i2);
    double image_len = sqrt(i2[0] * i2[0] + i2[1] * i2[1]);
    assert_near(image_len, 3.0 + h + back, 1e-9, "image construction against the legs");
    world_sonar_def d = sonar_def(-45.0);
    sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, 0.0);
    reading_buf b;
    const sensors_reading *r = ping1(s, &tx, &b);
    if (isnan(r->range))
        fail_msg("the two-wall path was not heard");
    assert_near(r->range, image_len / 2.0, 0.01, "multipath range");
    assert_true(r->range > 3.0 * 1.05); /* too long: the wall is 3 m away */
    assert_int_equal(detected(r)->npath, 2);
    /* Out on the axis, back at atan(h / 3): and the reverse way round, as loud. */
    double one = 2.0 / image_len * piston(0.0) * piston(atan(h / 3.0)) * air(image_len);
    assert_near(detected(r)->amplitude, sqrt(2.0) * one, 0.02, "multipath amplitude");
    sensors_scene_destroy(s);
    world_free(&w);
}

/*
 * Elevation matters. Looking straight down from 1.5 m, a smooth floor
 * answers at 1.5 m. A smooth box 0.2 m high, 2 m ahead of a transducer
 * 0.3 m up: its face is below the axis's foot of perpendicular, so it
 * answers only through the floor-face corner at its foot (a retro-reflector
 * along the edge): image 4 m ahead and 0.3 m under the floor, heard 8.5
 * degrees down.
 */
static void floor_and_low_box(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, SMOOTH);
    sensors_scene *s = scene_of(&w);
    world_sonar_def d = sonar_def(-45.0);
    sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.5, 0.0);
    tx.pitch = -M_PI / 2.0;
    reading_buf b;
    const sensors_reading *r = ping1(s, &tx, &b);
    assert_near(r->range, 1.5, 0.01, "floor below");
    assert_int_equal(detected(r)->npath, 1);
    assert_int_equal(detected(r)->path_obstacle[0], -1);
    assert_int_equal(detected(r)->path_robot[0], -1);
    assert_string_equal(sensors_surface_name(s, -1, -1), "floor");
    /* Tilted 30 degrees, the floor's normal leaves the main lobe: lost. */
    tx.pitch = -M_PI / 3.0;
    assert_true(isnan(ping1(s, &tx, &b)->range));
    sensors_scene_destroy(s);

    add_wall(&w, "box", 2.0, 1.0, 2.0, -1.0, SMOOTH);
    w.obstacles[0].z_top = 0.2;
    s = scene_of(&w);
    tx = tx_at(&d, 0.0, 0.0, 0.3, 0.0);
    r = ping1(s, &tx, &b);
    /* The image: mirrored in x = 2 and in the floor, (4, 0, -0.3): 0.6 m below. */
    double len = sqrt(4.0 * 4.0 + 0.6 * 0.6), th = atan(0.3 / 2.0);
    if (isnan(r->range))
        fail_msg("low box not heard");
    assert_near(r->range, len / 2.0, 0.002, "floor-box corner");
    assert_int_equal(detected(r)->npath, 2);
    assert_near(detected(r)->amplitude, 2.0 / len * piston(th) * piston(th) * air(len), 0.01,
                "floor-box corner amplitude");
    sensors_scene_destroy(s);
    world_free(&w);
}

/* Echo at 4 m against 2 m: spherical spreading 2/(2 d) and 2 d of air. */
static void spreading_and_absorption(void **state)
{
    (void)state;
    double amp[2];
    const double dist[2] = {2.0, 4.0};
    for (int i = 0; i < 2; i++) {
        world_db w;
        world_init(&w, ANECHOIC);
        add_wall(&w, "wall", dist[i], 10.0, dist[i], -10.0, SMOOTH);
        sensors_scene *s = scene_of(&w);
        world_sonar_def d = sonar_def(-60.0);
        sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, 0.0);
        reading_buf b;
        const sensors_reading *r = ping1(s, &tx, &b);
        assert_near(r->range, dist[i], 0.01, "range");
        amp[i] = detected(r)->amplitude;
        sensors_scene_destroy(s);
        world_free(&w);
    }
    double want = (2.0 * 2.0) / (2.0 * 4.0) * pow(10.0, -ALPHA * 2.0 * (4.0 - 2.0) / 20.0);
    assert_near(amp[1] / amp[0], want, 0.05, "amplitude ratio 4 m / 2 m");
}

/*
 * Two transducers facing one wall: T0 2 m from it, T1 1 m from it and 0.3 m
 * aside. Alone, each reads its own distance. Fired together, T0 hears T1's
 * ping off the wall first: half the distance from T0 to T1's image.
 */
static void crosstalk_same_wall(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ANECHOIC);
    add_wall(&w, "wall", 2.0, 10.0, 2.0, -10.0, SMOOTH);
    sensors_scene *s = scene_of(&w);
    world_sonar_def d = sonar_def(-45.0);
    sensors_sonar_tx tx[2] = {tx_at(&d, 0.0, 0.0, 1.0, 0.0), tx_at(&d, 1.0, 0.3, 1.0, 0.0)};
    tx[1].sensor = 1;
    reading_buf b0, b1;
    /* In sequence. */
    assert_near(ping1(s, &tx[0], &b0)->range, 2.0, 0.01, "T0 alone");
    assert_near(ping1(s, &tx[1], &b1)->range, 1.0, 0.01, "T1 alone");
    /* Together. */
    reading_init(&b0);
    reading_init(&b1);
    uint64_t r0 = 1, r1 = 2;
    uint64_t *rngs[2] = {&r0, &r1};
    sensors_reading *outs[2] = {&b0.r, &b1.r};
    sensors_sonar_fire(s, tx, 2, rngs, outs, MAX_ECHOES, NULL);
    double image[2] = {3.0, 0.3}; /* T1 mirrored in x = 2 */
    double cross = sqrt(image[0] * image[0] + image[1] * image[1]) / 2.0;
    assert_near(b0.r.range, cross, 0.01, "T0 hears T1");
    assert_int_equal(detected(&b0.r)->transmitter, 1);
    assert_near(b1.r.range, 1.0, 0.01, "T1 still hears itself first");
    /* T0's own echo is still in its train, after the crosstalk. */
    bool own = false;
    for (int i = 0; i < b0.r.nechoes; i++)
        own |= b0.r.echoes[i].transmitter == 0 && fabs(b0.r.echoes[i].range - 2.0) < 0.02;
    assert_true(own);
    /* The crosstalk amplitude: out and in at atan(0.1) off axis, 3.015 m of path. */
    double l = 2.0 * cross, th = atan(0.1);
    assert_near(detected(&b0.r)->amplitude, 2.0 / l * piston(th) * piston(th) * air(l), 0.01,
                "crosstalk amplitude");
    /* sensors_sonar_ping of receiver 0 is the same as its part of the fire. */
    reading_buf p0;
    reading_init(&p0);
    r0 = 1;
    sensors_sonar_ping(s, tx, 2, 0, &r0, &p0.r, MAX_ECHOES);
    assert_int_equal(p0.r.nechoes, b0.r.nechoes);
    assert_memory_equal(p0.e, b0.e, sizeof p0.e[0] * (size_t)p0.r.nechoes);
    assert_true(p0.r.range == b0.r.range);
    sensors_scene_destroy(s);
    world_free(&w);
}

/*
 * Two carts face each other, their sonars 2.4 m apart. Alone, each sees the
 * other's front at 2.4 m. Pinging at the same time, each hears the other's
 * ping straight away: at half the distance, 1.2 m.
 */
static void crosstalk_between_robots(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ANECHOIC);
    w.ntypes = 1;
    w.types = calloc(1, sizeof *w.types);
    assert_non_null(w.types);
    world_robot_type_default(&w.types[0]);
    w.types[0].nsensors = 1;
    w.types[0].sensors = calloc(1, sizeof *w.types[0].sensors);
    assert_non_null(w.types[0].sensors);
    world_sensor_default(&w.types[0].sensors[0], WORLD_SENSOR_SONAR);
    w.types[0].sensors[0].u.sonar = sonar_def(-45.0);
    w.nrobots = 2;
    w.robots = calloc(2, sizeof *w.robots);
    assert_non_null(w.robots);
    snprintf(w.robots[0].name, sizeof w.robots[0].name, "cart0");
    snprintf(w.robots[1].name, sizeof w.robots[1].name, "cart1");
    w.robots[1].x = 4.0;
    w.robots[1].yaw = M_PI;
    sensors_scene *s = scene_of(&w);
    const world_sonar_def *d = &w.types[0].sensors[0].u.sonar;
    /* Mounted on the front face of the 0.8 m nose, 0.3 m up. */
    sensors_sonar_tx tx[2] = {
        {.def = d, .pos = {0.8, 0.0, 0.3}, .yaw = 0.0, .robot = 0, .sensor = 0},
        {.def = d, .pos = {3.2, 0.0, 0.3}, .yaw = M_PI, .robot = 1, .sensor = 0}};
    reading_buf b0, b1;
    const sensors_reading *r = ping1(s, &tx[0], &b0);
    assert_near(r->range, 2.4, 0.01, "cart0 alone sees cart1's front");
    assert_int_equal(detected(r)->path_robot[0], 1);
    assert_string_equal(sensors_surface_name(s, -1, 1), "cart1");
    reading_init(&b0);
    reading_init(&b1);
    uint64_t r0 = 7, r1 = 8;
    uint64_t *rngs[2] = {&r0, &r1};
    sensors_reading *outs[2] = {&b0.r, &b1.r};
    sensors_sonar_fire(s, tx, 2, rngs, outs, MAX_ECHOES, NULL);
    for (int i = 0; i < 2; i++) {
        const sensors_reading *ri = outs[i];
        assert_near(ri->range, 1.2, 0.01, "the other cart's ping, straight");
        assert_int_equal(detected(ri)->tx_robot, 1 - i);
        assert_int_equal(detected(ri)->npath, 0);
        /* Straight along both axes over 2.4 m: 2 / 2.4 of the reference. */
        assert_near(detected(ri)->amplitude, 2.0 / 2.4 * air(2.4), 0.01, "direct amplitude");
    }
    sensors_scene_destroy(s);
    world_free(&w);
}

/* Blanking hides a wall at 0.10 m, the listening window one at 11 m. */
static void blanking_and_max_range(void **state)
{
    (void)state;
    const double dist[4] = {0.10, 0.20, 10.0, 11.0};
    for (int i = 0; i < 4; i++) {
        world_db w;
        world_init(&w, ANECHOIC);
        add_wall(&w, "wall", dist[i], 20.0, dist[i], -20.0, SMOOTH);
        sensors_scene *s = scene_of(&w);
        /* The Polaroid's own defaults: 0.15 .. 10.7 m, ISO 9613-1 air, -60 dB. */
        world_sensor_def sd;
        world_sensor_default(&sd, WORLD_SENSOR_SONAR);
        world_sonar_def d = sd.u.sonar;
        d.tof_noise = 0.0;
        d.threshold_noise = 0.0;
        sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, 0.0);
        reading_buf b;
        const sensors_reading *r = ping1(s, &tx, &b);
        if (dist[i] < d.min_range || dist[i] > d.max_range) {
            if (!isnan(r->range))
                fail_msg("wall at %.2f m read %.3f m, expected nothing", dist[i], r->range);
            assert_int_equal(r->nechoes, 0);
        } else {
            assert_near(r->range, dist[i], 0.01, "wall within the window");
        }
        sensors_scene_destroy(s);
        world_free(&w);
    }
}

/* Time-of-flight noise: range spread c sigma / 2; threshold noise: sigma in dB. */
static void noise_is_seeded(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ANECHOIC);
    add_wall(&w, "wall", 2.0, 10.0, 2.0, -10.0, SMOOTH);
    sensors_scene *s = scene_of(&w);
    world_sonar_def d = sonar_def(-45.0);
    d.tof_noise = 1e-4;
    d.threshold_noise = 2.0;
    sensors_sonar_tx tx = tx_at(&d, 0.0, 0.0, 1.0, 0.0);
    const int n = 400;
    uint64_t rng = 99;
    double sum = 0.0, sum2 = 0.0, tsum = 0.0, tsum2 = 0.0;
    reading_buf b;
    for (int i = 0; i < n; i++) {
        reading_init(&b);
        sensors_sonar_ping(s, &tx, 1, 0, &rng, &b.r, MAX_ECHOES);
        assert_false(isnan(b.r.range));
        sum += b.r.range;
        sum2 += b.r.range * b.r.range;
        double t = db(b.r.threshold);
        tsum += t;
        tsum2 += t * t;
    }
    double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
    assert_near(mean, 2.0, 0.002, "mean range");
    assert_near(sd, C_AIR * 1e-4 / 2.0, 0.12, "range spread");
    double tmean = tsum / n, tsd = sqrt(tsum2 / n - tmean * tmean);
    assert_near(tmean, -45.0, 0.01, "mean threshold");
    assert_near(tsd, 2.0, 0.12, "threshold spread");
    /* Same seed, same readings; another seed, others. */
    uint64_t a = 5, c = 5, e = 6;
    reading_buf ba, bc, be;
    reading_init(&ba);
    reading_init(&bc);
    reading_init(&be);
    sensors_sonar_ping(s, &tx, 1, 0, &a, &ba.r, MAX_ECHOES);
    sensors_sonar_ping(s, &tx, 1, 0, &c, &bc.r, MAX_ECHOES);
    sensors_sonar_ping(s, &tx, 1, 0, &e, &be.r, MAX_ECHOES);
    assert_true(ba.r.range == bc.r.range && a == c);
    assert_true(ba.r.range != be.r.range);
    sensors_scene_destroy(s);
    world_free(&w);
}

/* ISO 9613-1 against its published table, the speed of sound, the first null. */
static void air_and_transducer(void **state)
{
    (void)state;
    world_sensor_def sd;
    world_sensor_default(&sd, WORLD_SENSOR_SONAR);
    world_sonar_def d = sd.u.sonar;
    d.absorption = -1.0;
    d.speed_of_sound = -1.0;
    /* ISO 9613-2 table 2 (from part 1): 20 C, 70 % RH, 8 kHz band: 76.6 dB/km. */
    d.temperature = 20.0;
    d.humidity = 0.70;
    d.frequency = 1000.0 * pow(10.0, 0.9);
    assert_near(sensors_sonar_absorption(&d), 0.0766, 0.005, "20 C 70 % 8 kHz");
    d.frequency = 1000.0 * pow(10.0, 0.6);
    assert_near(sensors_sonar_absorption(&d), 0.0229, 0.01, "20 C 70 % 4 kHz");
    /* 15 C, 20 % RH, 8 kHz: 202 dB/km. */
    d.temperature = 15.0;
    d.humidity = 0.20;
    d.frequency = 1000.0 * pow(10.0, 0.9);
    assert_near(sensors_sonar_absorption(&d), 0.202, 0.005, "15 C 20 % 8 kHz");
    /* The Polaroid in room air: about 1.6 dB/m. */
    d.temperature = 20.0;
    d.humidity = 0.5;
    d.frequency = 49.4e3;
    assert_near(sensors_sonar_absorption(&d), 1.6, 0.05, "49.4 kHz in room air");
    d.absorption = 0.7;
    assert_near(sensors_sonar_absorption(&d), 0.7, 1e-12, "given absorption");
    /* 20 C: 343.2 m/s. */
    assert_near(sensors_sonar_speed(&d), 343.2, 0.001, "speed of sound at 20 C");
    d.speed_of_sound = 340.0;
    assert_near(sensors_sonar_speed(&d), 340.0, 1e-12, "given speed");
    /* The first null of the Polaroid near 12.7 degrees (ka = 17.4). */
    d.speed_of_sound = -1.0;
    double null = 12.7 * M_PI / 180.0;
    assert_true(fabs(sensors_sonar_directivity(&d, null)) < 0.01);
    assert_true(sensors_sonar_directivity(&d, null - 0.02) > 0.05);
    assert_true(sensors_sonar_directivity(&d, null + 0.02) < -0.03);
    assert_near(sensors_sonar_directivity(&d, 0.0), 1.0, 1e-12, "on axis");
    /* First side lobe: -17.6 dB. */
    double side = 1e9;
    for (double th = 0.23; th < 0.36; th += 1e-4)
        side = fmin(side, sensors_sonar_directivity(&d, th));
    assert_near(db(-side), -17.57, 0.01, "first side lobe");
}

/* Bad definitions and bad poses are refused, with a message or no reading. */
static void refuses_bad_input(void **state)
{
    (void)state;
    char err[200];
    world_sonar_def d = sonar_def(-45.0);
    assert_int_equal(sensors_sonar_check(&d, err, sizeof err), 0);
    world_sonar_def bad = d;
    bad.frequency = NAN;
    assert_int_equal(sensors_sonar_check(&bad, err, sizeof err), -1);
    assert_non_null(strstr(err, "frequency"));
    bad = d;
    bad.max_range = 0.1;
    assert_int_equal(sensors_sonar_check(&bad, err, sizeof err), -1);
    assert_non_null(strstr(err, "max_range"));
    bad = d;
    bad.rays = 0;
    assert_int_equal(sensors_sonar_check(&bad, err, sizeof err), -1);
    bad = d;
    bad.max_reflections = 9;
    assert_int_equal(sensors_sonar_check(&bad, err, sizeof err), -1);
    bad = d;
    bad.humidity = 1.5;
    assert_int_equal(sensors_sonar_check(&bad, err, sizeof err), -1);

    world_db w;
    world_init(&w, ANECHOIC);
    add_wall(&w, "wall", 2.0, 5.0, 2.0, -5.0, SMOOTH);
    sensors_scene *s = scene_of(&w);
    reading_buf b;
    sensors_sonar_tx tx = tx_at(&d, NAN, 0.0, 1.0, 0.0);
    assert_true(isnan(ping1(s, &tx, &b)->range));
    assert_int_equal(b.r.nechoes, 0);
    tx = tx_at(&d, 0.0, 0.0, 1.0, INFINITY);
    assert_true(isnan(ping1(s, &tx, &b)->range));
    tx = tx_at(&bad, 0.0, 0.0, 1.0, 0.0);
    assert_true(isnan(ping1(s, &tx, &b)->range));
    sensors_scene_destroy(s);
    world_free(&w);
}

/* A ping's reading against the same transducer's from a fire: bit for bit. */
static void assert_same_reading(const reading_buf *ping, const reading_buf *fire)
{
    assert_memory_equal(&ping->r.range, &fire->r.range, sizeof ping->r.range);
    assert_memory_equal(&ping->r.threshold, &fire->r.threshold, sizeof ping->r.threshold);
    assert_int_equal(ping->r.nechoes, fire->r.nechoes);
    assert_memory_equal(ping->e, fire->e, sizeof ping->e[0] * (size_t)ping->r.nechoes);
}

/*
 * A ring of four transducers in a room with reflecting floor and rough
 * walls: what each hears from a fire equals its own ping, bit for bit, and
 * the trace accounts for every ray.
 */
static void ring_fire_matches_ping(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, SMOOTH);
    w.materials[ROUGH].sound_roughness = 0.3;
    add_wall(&w, "north", -3.0, 3.0, 4.0, 3.0, ROUGH);
    add_wall(&w, "east", 4.0, 3.0, 4.0, -2.0, ROUGH);
    add_wall(&w, "south", 4.0, -2.0, -3.0, -2.0, ROUGH);
    add_wall(&w, "west", -3.0, -2.0, -3.0, 3.0, ROUGH);
    sensors_scene *s = scene_of(&w);
    /* Each its own threshold and reach: what one hears must not depend on the others'. */
    world_sonar_def d[4];
    sensors_sonar_tx tx[4];
    for (int i = 0; i < 4; i++) {
        d[i] = sonar_def(-60.0 + 5.0 * i);
        d[i].max_range = 10.7 - i;
        d[i].tof_noise = 2e-5;
        d[i].threshold_noise = 1.0;
        double a = i * M_PI / 2.0 + 0.3;
        tx[i] = tx_at(&d[i], 0.2 * cos(a), 0.2 * sin(a), 0.4, a);
        tx[i].sensor = i;
    }
    reading_buf fb[4], pb;
    uint64_t seeds[4] = {11, 12, 13, 14};
    uint64_t *rngs[4] = {&seeds[0], &seeds[1], &seeds[2], &seeds[3]};
    sensors_reading *outs[4];
    for (int i = 0; i < 4; i++) {
        reading_init(&fb[i]);
        outs[i] = &fb[i].r;
    }
    sensors_sonar_ray rays[4096];
    sensors_sonar_trace tr = {.rays = rays, .cap = 4096};
    sensors_sonar_fire(s, tx, 4, rngs, outs, MAX_ECHOES, &tr);
    assert_true(tr.cast >= 4 * d[0].rays);
    assert_true(tr.n == (tr.cast < tr.cap ? tr.cast : tr.cap));
    for (int i = 0; i < tr.n; i++) {
        assert_true(rays[i].len <= rays[i].tmax + 1e-9);
        assert_near(rays[i].dir[0] * rays[i].dir[0] + rays[i].dir[1] * rays[i].dir[1] +
                        rays[i].dir[2] * rays[i].dir[2],
                    1.0, 1e-9, "unit ray");
    }
    for (int i = 0; i < 4; i++) {
        uint64_t seed = 11 + (uint64_t)i;
        reading_init(&pb);
        sensors_sonar_ping(s, tx, 4, i, &seed, &pb.r, MAX_ECHOES);
        assert_false(isnan(fb[i].r.range));
        assert_same_reading(&pb, &fb[i]);
        /* Echoes arrive in order and carry c t / 2. */
        for (int k = 1; k < pb.r.nechoes; k++)
            assert_true(pb.e[k].t >= pb.e[k - 1].t);
        for (int k = 0; k < pb.r.nechoes; k++)
            assert_near(pb.e[k].range, C_AIR * pb.e[k].t / 2.0, 1e-12, "range = c t / 2");
    }
    sensors_scene_destroy(s);
    world_free(&w);
}

/* A world of two carts (the default type's outline) at x0 and x1 on the x axis. */
static void two_carts(world_db *w, double x0, double x1)
{
    w->ntypes = 1;
    w->types = calloc(1, sizeof *w->types);
    assert_non_null(w->types);
    world_robot_type_default(&w->types[0]);
    w->nrobots = 2;
    w->robots = calloc(2, sizeof *w->robots);
    assert_non_null(w->robots);
    snprintf(w->robots[0].name, sizeof w->robots[0].name, "cart0");
    snprintf(w->robots[1].name, sizeof w->robots[1].name, "cart1");
    w->robots[0].x = x0;
    w->robots[1].x = x1;
}

/* A box obstacle x0..x1, y0..y1, z0..z1. */
static void add_box(world_db *w, const char *name, double x0, double y0, double x1, double y1,
                    double z0, double z1, int material)
{
    w->obstacles = realloc(w->obstacles, sizeof *w->obstacles * (size_t)(w->nobstacles + 1));
    assert_non_null(w->obstacles);
    world_obstacle *o = &w->obstacles[w->nobstacles++];
    memset(o, 0, sizeof *o);
    snprintf(o->name, sizeof o->name, "%s", name);
    o->shape.n = 4;
    o->shape.v = malloc(sizeof *o->shape.v * 4);
    assert_non_null(o->shape.v);
    world_vec2 v[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    memcpy(o->shape.v, v, sizeof v);
    o->z_bottom = z0;
    o->z_top = z1;
    o->material = material;
}

/* Every bundle ray of the trace met what a lone sensors_cast meets. */
static void assert_bundle_rays_cast(const sensors_scene *s, const sensors_sonar_ray *rays, int n)
{
    int bundle = 0;
    for (int i = 0; i < n; i++) {
        const sensors_sonar_ray *r = &rays[i];
        if (r->kind != SENSORS_SONAR_RAY_BUNDLE)
            continue;
        bundle++;
        sensors_hit h;
        bool found = sensors_cast(s, r->org, r->dir, r->tmax, r->ignore, &h);
        if (found != r->hit || (found && fabs(h.t - r->len) > 1e-9 * fmax(1.0, h.t)))
            fail_msg("bundle ray %d: the model met %s at %.9f, a cast %s at %.9f", i,
                     r->hit ? "something" : "nothing", r->len, found ? "something" : "nothing",
                     found ? h.t : r->tmax);
    }
    assert_true(bundle > 0);
}

/*
 * A ring of six on one cart, over a rough floor, a low box 0.5 m ahead of
 * it and the other cart 0.75 m behind: every leg of every bundle meets what
 * Embree says it meets, those that meet only the floor near the ring
 * included; and so after the other cart has gone when the scene's tree
 * does not know it yet (for every ray it still stands there).
 */
static void bundle_rays_match_casts(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ROUGH);
    w.materials[ROUGH].sound_roughness = 0.3;
    add_wall(&w, "north", -4.0, 3.0, 5.0, 3.0, ROUGH);
    add_box(&w, "crate", 1.15, -0.5, 1.5, 0.5, 0.0, 0.2, ROUGH);
    /* The default outline runs from -0.2 to 0.8 m: cart1's nose 0.75 m behind the ring. */
    two_carts(&w, 0.0, -1.6);
    sensors_scene *s = scene_of(&w);
    world_sonar_def d = sonar_def(-70.0);
    sensors_sonar_tx tx[6];
    for (int i = 0; i < 6; i++) {
        double a = i * M_PI / 3.0;
        tx[i] = tx_at(&d, 0.3 + 0.35 * cos(a), 0.35 * sin(a), 0.4, a);
        tx[i].robot = 0;
        tx[i].sensor = i;
    }
    static sensors_sonar_ray rays[20000];
    reading_buf b[6];
    uint64_t seeds[6] = {1, 2, 3, 4, 5, 6};
    uint64_t *rngs[6];
    sensors_reading *outs[6];
    for (int i = 0; i < 6; i++) {
        reading_init(&b[i]);
        rngs[i] = &seeds[i];
        outs[i] = &b[i].r;
    }
    sensors_sonar_trace tr = {.rays = rays, .cap = 20000};
    sensors_sonar_fire(s, tx, 6, rngs, outs, MAX_ECHOES, &tr);
    assert_true(tr.n == tr.cast);
    assert_bundle_rays_cast(s, rays, tr.n);
    sensors_scene_set_pose(s, 1, 20.0, 0.0, 0.0);
    sensors_scene_commit_poses(s);
    tr = (sensors_sonar_trace){.rays = rays, .cap = 20000};
    sensors_sonar_fire(s, tx, 6, rngs, outs, MAX_ECHOES, &tr);
    assert_true(tr.n == tr.cast);
    assert_bundle_rays_cast(s, rays, tr.n);
    sensors_scene_destroy(s);
    world_free(&w);
}

/*
 * Twelve transducers of mixed kinds, on two carts 16 m apart, firing
 * together: each hears, bit for bit, what its own ping gives (what is
 * late for one cart's receivers may not be for the other's).
 */
static void mixed_fire_matches_ping(void **state)
{
    (void)state;
    world_db w;
    world_init(&w, ROUGH);
    w.materials[ROUGH].sound_roughness = 0.2;
    add_wall(&w, "north", -10.0, 4.0, 10.0, 4.0, ROUGH);
    add_wall(&w, "south", 10.0, -4.0, -10.0, -4.0, SMOOTH);
    add_wall(&w, "west", -10.0, -4.0, -10.0, 4.0, ROUGH);
    add_wall(&w, "east", 10.0, 4.0, 10.0, -4.0, ROUGH);
    two_carts(&w, -8.0, 8.0);
    sensors_scene *s = scene_of(&w);
    enum { N = 12 };
    world_sonar_def d[N];
    sensors_sonar_tx tx[N];
    for (int i = 0; i < N; i++) {
        /* Cart 1's hear much fainter echoes: late ones off the far walls too. */
        d[i] = sonar_def(i < N / 2 ? -65.0 + (i % 3) * 5.0 : -95.0);
        d[i].rays = i % 4 == 0 ? 100 : i % 4 == 1 ? 16 : 64;
        d[i].max_reflections = 1 + i % 4;
        d[i].max_range = i % 5 == 0 ? 6.0 : 10.7;
        d[i].humidity = i % 2 ? 0.3 : 0.5;
        d[i].absorption = i % 6 == 0 ? -1.0 : ALPHA;
        d[i].tof_noise = 2e-5;
        d[i].threshold_noise = 1.0;
        int robot = i < N / 2 ? 0 : 1;
        double a = (i % (N / 2)) * M_PI / 3.0, x0 = robot ? 8.0 : -8.0;
        tx[i] = tx_at(&d[i], x0 + 0.3 + 0.35 * cos(a), 0.35 * sin(a), 0.3 + 0.05 * (i % 3), a);
        tx[i].robot = robot;
        tx[i].sensor = i;
    }
    static reading_buf fb[N], pb;
    uint64_t seeds[N];
    uint64_t *rngs[N];
    sensors_reading *outs[N];
    for (int i = 0; i < N; i++) {
        reading_init(&fb[i]);
        seeds[i] = 100 + (uint64_t)i;
        rngs[i] = &seeds[i];
        outs[i] = i == 5 ? NULL : &fb[i].r;
    }
    sensors_sonar_fire(s, tx, N, rngs, outs, MAX_ECHOES, NULL);
    int heard = 0;
    for (int i = 0; i < N; i++) {
        if (!outs[i])
            continue;
        uint64_t seed = 100 + (uint64_t)i;
        reading_init(&pb);
        sensors_sonar_ping(s, tx, N, i, &seed, &pb.r, MAX_ECHOES);
        assert_same_reading(&pb, &fb[i]);
        heard += pb.r.nechoes > 0;
    }
    assert_true(heard > N / 2);
    sensors_scene_destroy(s);
    world_free(&w);
}

/*
 * `marie sense --json` on a fixture world: the probe's transducer 2 m from a
 * smooth wall reports range 2 m and one echo whose path names the wall.
 */
static void sense_reports_echoes(void **state)
{
    (void)state;
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' sense '%s/tests/fixtures/sonar_wall.yaml' --json", MARIE_EXE,
             MARIE_SOURCE_DIR);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    static char out[1 << 16];
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = '\0';
    assert_int_equal(pclose(p), 0);
    json_error_t jerr;
    json_t *all = json_loads(out, 0, &jerr);
    if (!all)
        fail_msg("marie sense printed no JSON (%s): %s", jerr.text, out);
    const json_t *sonar = NULL;
    size_t i;
    json_t *r;
    json_array_foreach(all, i, r) {
        const char *name = json_string_value(json_object_get(r, "sensor"));
        if (name && !strcmp(name, "front_sonar"))
            sonar = r;
    }
    assert_non_null(sonar);
    assert_near(json_number_value(json_object_get(sonar, "range")), 2.0, 0.01, "range");
    const json_t *echoes = json_object_get(sonar, "echoes");
    assert_true(json_is_array(echoes) && json_array_size(echoes) == 1);
    const json_t *e = json_array_get(echoes, 0);
    assert_near(json_number_value(json_object_get(e, "range")), 2.0, 0.01, "echo range");
    assert_near(json_number_value(json_object_get(e, "t")), 4.0 / C_AIR, 0.01, "echo time");
    assert_near(json_number_value(json_object_get(e, "amplitude")), 0.5 * air(4.0), 0.01,
                "echo amplitude");
    const json_t *path = json_object_get(e, "path");
    assert_true(json_is_array(path) && json_array_size(path) == 1);
    assert_string_equal(json_string_value(json_array_get(path, 0)), "wall");
    json_decref(all);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(wall_at_2m),
        cmocka_unit_test(rotate_smooth_wall),
        cmocka_unit_test(rotate_rough_wall),
        cmocka_unit_test(rough_wall_amplitude),
        cmocka_unit_test(corner_retro),
        cmocka_unit_test(two_wall_path),
        cmocka_unit_test(floor_and_low_box),
        cmocka_unit_test(spreading_and_absorption),
        cmocka_unit_test(crosstalk_same_wall),
        cmocka_unit_test(crosstalk_between_robots),
        cmocka_unit_test(blanking_and_max_range),
        cmocka_unit_test(noise_is_seeded),
        cmocka_unit_test(air_and_transducer),
        cmocka_unit_test(refuses_bad_input),
        cmocka_unit_test(ring_fire_matches_ping),
        cmocka_unit_test(bundle_rays_match_casts),
        cmocka_unit_test(mixed_fire_matches_ping),
        cmocka_unit_test(sense_reports_echoes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
