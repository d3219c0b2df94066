/* run_out.c - the output directory of a run and its plain files. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "run_priv.h"

int sim_path_push(sim_path_series *s, double x, double y)
{
    if (s->n == s->cap) {
        int cap = s->cap ? 2 * s->cap : 1024;
        double *nx = realloc(s->x, (size_t)cap * sizeof *nx);
        if (!nx)
            return -1;
        s->x = nx;
        double *ny = realloc(s->y, (size_t)cap * sizeof *ny);
        if (!ny)
            return -1;
        s->y = ny;
        s->cap = cap;
    }
    s->x[s->n] = x;
    s->y[s->n++] = y;
    return 0;
}

void sim_path_free(sim_path_series *s)
{
    free(s->x);
    free(s->y);
    *s = (sim_path_series){0};
}

static bool dir_is_empty(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return false;
    struct dirent *e;
    bool empty = true;
    while (empty && (e = readdir(d)))
        empty = !strcmp(e->d_name, ".") || !strcmp(e->d_name, "..");
    closedir(d);
    return empty;
}

/* mkdir -p */
static int make_dirs(const char *dir)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s", dir) >= (int)sizeof tmp)
        return -1;
    for (char *p = tmp + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(tmp, 0777) && errno != EEXIST)
                return -1;
            *p = '/';
        }
    return mkdir(tmp, 0777) && errno != EEXIST ? -1 : 0;
}

int sim_out_prepare(const char *dir, bool force, bool frames, char *err, size_t errlen)
{
    struct stat st;
    if (!stat(dir, &st)) {
        if (!S_ISDIR(st.st_mode)) {
            snprintf(err, errlen, "%s: exists and is not a directory", dir);
            return -1;
        }
        if (!force && !dir_is_empty(dir)) {
            snprintf(err, errlen, "%s: directory is not empty; results there are kept "
                     "(use --force to replace them, or another --out)", dir);
            return -1;
        }
    } else if (make_dirs(dir)) {
        snprintf(err, errlen, "%s: cannot create: %s", dir, strerror(errno));
        return -1;
    }
    if (frames) {
        char sub[4096];
        snprintf(sub, sizeof sub, "%s/frames", dir);
        if (mkdir(sub, 0777) && errno != EEXIST) {
            snprintf(err, errlen, "%s: cannot create: %s", sub, strerror(errno));
            return -1;
        }
    }
    return 0;
}

FILE *sim_out_open(const char *dir, const char *name, char *err, size_t errlen)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f)
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
    return f;
}

char *sim_out_buffer(FILE *f, size_t size)
{
    char *buf = malloc(size);
    if (buf && setvbuf(f, buf, _IOFBF, size)) {
        free(buf);
        buf = NULL;
    }
    return buf;
}

void sim_csv_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

/*
 * log.csv prints some thirty numbers per robot and row; printf's exact
 * conversion was a few percent of a whole run. The value times 10^d is
 * formed exactly as hi + lo (10^d is exact in double and fma gives the
 * product's rounding error), then rounded half to even as printf does in
 * the default rounding mode, and printed with integer arithmetic.
 */
int sim_format_fixed(char *buf, size_t len, double v, int decimals)
{
    static const double scale_of[] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6};
    static const uint64_t ten_to[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
    double a = fabs(v);
    if (!(a < 2147483648.0) || decimals < 0 || decimals > 6 || len < 32)
        return snprintf(buf, len, "%.*f", decimals, v);
    double hi = a * scale_of[decimals];
    double lo = fma(a, scale_of[decimals], -hi);
    double whole_part = floor(hi), frac = hi - whole_part;
    uint64_t q = (uint64_t)whole_part;
    /* frac is exact and lo below half an ulp of hi: only frac == 0.5 needs lo. */
    if (frac > 0.5 || (frac == 0.5 && (lo > 0.0 || (lo == 0.0 && (q & 1)))))
        q++;
    char tmp[32], *e = tmp + sizeof tmp, *p = e;
    uint64_t whole = q / ten_to[decimals], digits = q % ten_to[decimals];
    for (int i = 0; i < decimals; i++, digits /= 10)
        *--p = (char)('0' + digits % 10);
    if (decimals)
        *--p = '.';
    do {
        *--p = (char)('0' + whole % 10);
        whole /= 10;
    } while (whole);
    if (signbit(v))
        *--p = '-';
    size_t n = (size_t)(e - p);
    memcpy(buf, p, n);
    buf[n] = '\0';
    return (int)n;
}
