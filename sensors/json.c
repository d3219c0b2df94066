/*
 * json.c - one reading as one line of JSON.
 *
 * Numbers within 1e-3..1e6 in magnitude (every range, angle, intensity and
 * time a sensor reports) are printed in fixed point with nine decimals,
 * trailing zeros dropped: nanometres and nanoradians, formatted with integer
 * arithmetic, several times faster than printf's exact conversion, which a
 * 361-beam scan at 10 Hz would otherwise spend most of a run's time on.
 * Other magnitudes use %.9g. JSON has no NaN or infinity: those are null
 * (no return). The rest of a line (keys, names, punctuation) is copied as it
 * is rather than formatted, and a laser's angles, the same in every scan,
 * are printed once when the sensor is made (sensors_json_array_text).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sensors_priv.h"

/* An output buffer that remembers when it overflowed. */
typedef struct jbuf {
    char *p;
    size_t len, cap;
    bool full;
} jbuf;

static void put(jbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void put(jbuf *b, const char *fmt, ...)
{
    if (b->full)
        return;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(b->p + b->len, b->cap - b->len, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= b->cap - b->len)
        b->full = true;
    else
        b->len += (size_t)n;
}

/* n bytes as they are: keys, punctuation and names, most of a line, without
   the cost of a format string. */
static void put_raw(jbuf *b, const char *s, size_t n)
{
    if (b->full || n >= b->cap - b->len) {
        b->full = true;
        return;
    }
    memcpy(b->p + b->len, s, n);
    b->len += n;
    b->p[b->len] = '\0';
}

/* A string literal (its length known when compiled). */
#define put_lit(b, s) put_raw((b), (s), sizeof(s) - 1)

/* One character (the separators between array items are most of a line). */
static void put_char(jbuf *b, char c)
{
    if (b->full || b->cap - b->len < 2) {
        b->full = true;
        return;
    }
    b->p[b->len++] = c;
    b->p[b->len] = '\0';
}

/* A decimal integer, as %d prints it. */
static void put_int(jbuf *b, int v)
{
    char tmp[16], *e = tmp + sizeof tmp, *q = e;
    long long m = v < 0 ? -(long long)v : v;
    do {
        *--q = (char)('0' + m % 10);
        m /= 10;
    } while (m);
    if (v < 0)
        *--q = '-';
    put_raw(b, q, (size_t)(e - q));
}

/* "00" to "99": decimal digits are written two at a time. */
static const char digit_pairs[] = "00010203040506070809101112131415161718192021222324"
                                  "25262728293031323334353637383940414243444546474849"
                                  "50515253545556575859606162636465666768697071727374"
                                  "75767778798081828384858687888990919293949596979899";

/* Fixed point, nine decimals, from the integer v * 1e9 (|v| < 1e6). */
static void put_fixed(jbuf *b, double v)
{
    char tmp[32], *e = tmp + sizeof tmp, *q = e;
    /* llround(x) for 0 <= x < 1e15: x minus its integer part is exact there,
       so this rounds halves away from zero as llround does, without the call. */
    double x = fabs(v) * 1e9;
    long long n = (long long)x;
    if (x - (double)n >= 0.5)
        n++;
    unsigned frac = (unsigned)(n % 1000000000LL);
    unsigned whole = (unsigned)(n / 1000000000LL);
    if (frac) {
        int digits = 9;
        while (frac % 10 == 0) {
            frac /= 10;
            digits--;
        }
        for (; digits >= 2; digits -= 2, frac /= 100) {
            q -= 2;
            memcpy(q, &digit_pairs[2 * (frac % 100)], 2);
        }
        if (digits)
            *--q = (char)('0' + frac);
        *--q = '.';
    }
    do {
        if (whole >= 10) {
            q -= 2;
            memcpy(q, &digit_pairs[2 * (whole % 100)], 2);
            whole /= 100;
        } else {
            *--q = (char)('0' + whole);
            whole = 0;
        }
    } while (whole);
    if (v < 0 && n != 0)
        *--q = '-';
    size_t len = (size_t)(e - q);
    if (b->full || len >= b->cap - b->len) {
        b->full = true;
        return;
    }
    memcpy(b->p + b->len, q, len);
    b->len += len;
    b->p[b->len] = '\0';
}

static void put_num(jbuf *b, double v)
{
    double a = fabs(v);
    if (!isfinite(v))
        put_lit(b, "null");
    else if (a == 0.0 || (a >= 1e-3 && a < 1e6))
        put_fixed(b, v);
    else
        put(b, "%.9g", v);
}

/* A JSON string: quotes, backslashes and control characters escaped. */
static void put_str(jbuf *b, const char *s)
{
    put_char(b, '"');
    const unsigned char *c = (const unsigned char *)s, *run = c;
    for (; *c; c++) {
        if (*c != '"' && *c != '\\' && *c >= 0x20)
            continue;
        /* The plain characters so far in one piece, then the escape. */
        put_raw(b, (const char *)run, (size_t)(c - run));
        if (*c == '"' || *c == '\\')
            put(b, "\\%c", *c);
        else
            put(b, "\\u%04x", *c);
        run = c + 1;
    }
    put_raw(b, (const char *)run, (size_t)(c - run));
    put_char(b, '"');
}

static void put_array(jbuf *b, const char *key, const double *v, int n)
{
    put_lit(b, ",\"");
    put_raw(b, key, strlen(key));
    put_lit(b, "\":[");
    for (int i = 0; i < n; i++) {
        if (i)
            put_char(b, ',');
        put_num(b, v[i]);
    }
    put_char(b, ']');
}

char *sensors_json_array_text(const char *key, const double *v, int n, size_t *len)
{
    for (size_t cap = 64 + 16 * (size_t)(n > 0 ? n : 1);; cap *= 2) {
        char *text = malloc(cap);
        if (!text)
            return NULL;
        jbuf b = {text, 0, cap, false};
        put_array(&b, key, v, n);
        if (!b.full) {
            *len = b.len;
            return text;
        }
        free(text);
    }
}

/* The cached text of a laser's angles if r is that laser's own reading. */
static const char *laser_angles(const sensors_sim *ss, const sensors_reading *r, size_t *len)
{
    const sensors_state *st = sensors_slot(ss, r->robot, r->sensor);
    if (!st || !st->angles_json || st->r.angles != r->angles || st->r.nbeams != r->nbeams)
        return NULL;
    *len = st->angles_json_len;
    return st->angles_json;
}

static const char *const zone_names[WORLD_ZONES] = {"front", "rear", "left", "right"};

static void put_echoes(jbuf *b, const sensors_sim *ss, const sensors_reading *r)
{
    const world_db *w = ss->w;
    put_lit(b, ",\"echoes\":[");
    for (int i = 0; i < r->nechoes; i++) {
        const sensors_echo *e = &r->echoes[i];
        if (i)
            put_char(b, ',');
        put_lit(b, "{\"t\":");
        put_num(b, e->t);
        put_lit(b, ",\"range\":");
        put_num(b, e->range);
        put_lit(b, ",\"amplitude\":");
        put_num(b, e->amplitude);
        bool tx_ok = e->tx_robot >= 0 && e->tx_robot < w->nrobots;
        /* A slot keeps its name after its sensor is unmounted. */
        const sensors_state *tx = sensors_slot(ss, e->tx_robot, e->transmitter);
        put_lit(b, ",\"tx_robot\":");
        if (tx_ok)
            put_str(b, w->robots[e->tx_robot].name);
        else
            put_lit(b, "null");
        put_lit(b, ",\"transmitter\":");
        if (tx)
            put_str(b, tx->def->name);
        else
            put_lit(b, "null");
        put_lit(b, ",\"path\":[");
        for (int k = 0; k < e->npath && k < SENSORS_MAX_PATH; k++) {
            if (k)
                put_char(b, ',');
            put_str(b, sensors_surface_name(ss->scene, e->path_obstacle[k], e->path_robot[k]));
        }
        put_lit(b, "]}");
    }
    put_char(b, ']');
}

int sensors_reading_json(const sensors_sim *ss, const sensors_reading *r, bool echoes,
                         char *buf, size_t len)
{
    if (!buf || len == 0)
        return -1;
    buf[0] = '\0';
    /* A copy may outlive its sensor: the slot (kept when unmounted) names it. */
    const sensors_state *st = ss && r ? sensors_slot(ss, r->robot, r->sensor) : NULL;
    if (!st)
        return -1;
    const world_db *w = ss->w;
    const world_sensor_def *d = st->def;
    jbuf b = {buf, 0, len, false};
    put_lit(&b, "{\"robot\":");
    put_str(&b, w->robots[r->robot].name);
    put_lit(&b, ",\"sensor\":");
    put_str(&b, d->name);
    put_lit(&b, ",\"type\":");
    put_str(&b, world_sensor_kind_name(r->kind));
    put_lit(&b, ",\"t\":");
    put_num(&b, r->t);
    put_lit(&b, ",\"mount\":{\"x\":");
    put_num(&b, r->mount[0]);
    put_lit(&b, ",\"y\":");
    put_num(&b, r->mount[1]);
    put_lit(&b, ",\"z\":");
    put_num(&b, r->mount[2]);
    put_lit(&b, ",\"yaw\":");
    put_num(&b, r->mount[3]);
    put_lit(&b, "}");
    switch (r->kind) {
    case WORLD_SENSOR_IDEAL:
        put_lit(&b, ",\"range\":");
        put_num(&b, r->range);
        break;
    case WORLD_SENSOR_LASER: {
        put_array(&b, "ranges", r->ranges, r->nbeams);
        put_array(&b, "intensities", r->intensities, r->nbeams);
        size_t alen;
        const char *angles = laser_angles(ss, r, &alen);
        if (angles)
            put_raw(&b, angles, alen);
        else
            put_array(&b, "angles", r->angles, r->nbeams);
        break;
    }
    case WORLD_SENSOR_SONAR:
        put_lit(&b, ",\"range\":");
        put_num(&b, r->range);
        put_lit(&b, ",\"threshold\":");
        put_num(&b, r->threshold);
        put_lit(&b, ",\"nechoes\":");
        put_int(&b, r->nechoes);
        if (echoes)
            put_echoes(&b, ss, r);
        break;
    case WORLD_SENSOR_COLLISION: {
        int z = d->kind == WORLD_SENSOR_COLLISION ? (int)d->u.collision.zone : -1;
        const char *zone = z >= 0 && z < WORLD_ZONES ? zone_names[z] : "unknown";
        put_lit(&b, ",\"zone\":\"");
        put_raw(&b, zone, strlen(zone));
        if (r->contact)
            put_lit(&b, "\",\"contact\":true,\"obstacle\":");
        else
            put_lit(&b, "\",\"contact\":false,\"obstacle\":");
        if (r->contact_obstacle >= 0)
            put_str(&b, sensors_surface_name(ss->scene, r->contact_obstacle, -1));
        else
            put_lit(&b, "null");
        put_lit(&b, ",\"other_robot\":");
        if (r->contact_robot >= 0)
            put_str(&b, sensors_surface_name(ss->scene, -1, r->contact_robot));
        else
            put_lit(&b, "null");
        break;
    }
    case WORLD_SENSOR_GRIDLINE:
        if (r->on_line) {
            put_lit(&b, ",\"on_line\":true,\"line\":");
            put_int(&b, r->line);
            put_lit(&b, ",\"family\":");
            put_int(&b, r->line_family);
            put_lit(&b, ",\"offset\":");
        } else {
            put_lit(&b, ",\"on_line\":false,\"line\":null,\"family\":null,\"offset\":");
        }
        put_num(&b, r->on_line ? r->offset : NAN);
        put_lit(&b, ",\"crossings\":");
        put_int(&b, r->crossings);
        break;
    case WORLD_SENSOR_TRANSPONDER:
        if (r->found) {
            put_lit(&b, ",\"found\":true,\"id\":");
            put_int(&b, r->id);
            put_lit(&b, ",\"x\":");
        } else {
            put_lit(&b, ",\"found\":false,\"id\":null,\"x\":");
        }
        put_num(&b, r->found ? r->rel_x : NAN);
        put_lit(&b, ",\"y\":");
        put_num(&b, r->found ? r->rel_y : NAN);
        break;
    default:
        break;
    }
    put_lit(&b, "}");
    return b.full ? -1 : (int)b.len;
}

/* The largest buffer sensors_reading_json_grow() makes, bytes. */
#define JSON_GROW_MAX ((size_t)1 << 30)

int sensors_reading_json_grow(const sensors_sim *ss, const sensors_reading *r, bool echoes,
                              char **buf, size_t *cap)
{
    if (!buf || !cap || !ss || !r || !sensors_slot(ss, r->robot, r->sensor))
        return -1; /* no sensor to write: growing would not help */
    int n;
    /* Grow until the reading fits (a sonar's echo train, a long laser). */
    while ((n = sensors_reading_json(ss, r, echoes, *buf, *buf ? *cap : 0)) < 0) {
        size_t bigger = *buf && *cap > 0 ? 2 * *cap : 4096;
        char *p = bigger <= JSON_GROW_MAX ? realloc(*buf, bigger) : NULL;
        if (!p)
            return -1;
        *buf = p;
        *cap = bigger;
    }
    return n;
}
