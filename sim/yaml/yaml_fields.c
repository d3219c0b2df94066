/*
 * yaml_fields.c - typed readers of YAML nodes for the loaders: numbers
 * (finite only), integers, booleans, names, fixed-length lists.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "yaml_doc.h"

static const char *kind_word(const yaml_node *n)
{
    return n->kind == YAML_MAP ? "a mapping" : n->kind == YAML_SEQ ? "a list" : "a scalar";
}

int yaml_expect_map(yaml_doc *doc, const yaml_node *n, const char *field)
{
    if (n->kind != YAML_MAP)
        return yaml_error(doc, n, "'%s' must be a mapping of keys to values, got %s",
                          field, kind_word(n));
    return 0;
}

int yaml_expect_seq(yaml_doc *doc, const yaml_node *n, const char *field)
{
    if (n->kind != YAML_SEQ)
        return yaml_error(doc, n, "'%s' must be a list, got %s", field, kind_word(n));
    return 0;
}

int yaml_check_keys(yaml_doc *doc, const yaml_node *m, const char *what,
                    const char *const *allowed)
{
    for (int i = 0; i < m->n; i++) {
        bool ok = false;
        for (const char *const *a = allowed; *a && !ok; a++)
            ok = !strcmp(m->key[i]->text, *a);
        if (ok)
            continue;
        char list[512] = "";
        size_t used = 0;
        for (const char *const *a = allowed; *a && used < sizeof list; a++)
            used += (size_t)snprintf(list + used, sizeof list - used, "%s%s",
                                     a == allowed ? "" : ", ", *a);
        return yaml_error(doc, m->key[i], "unknown key '%s' in %s (expected one of: %s)",
                          m->key[i]->text, what, list);
    }
    return 0;
}

/* True for YAML 1.2 core-schema spellings of NaN and infinity. */
static bool is_special_float(const char *s)
{
    if (*s == '+' || *s == '-')
        s++;
    static const char *const words[] = {".nan", ".NaN", ".NAN", ".inf", ".Inf", ".INF",
                                        "nan", "NaN", "NAN", "inf", "Inf", "INF",
                                        "infinity", "Infinity", "INFINITY"};
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (!strcmp(s, words[i]))
            return true;
    return false;
}

int yaml_number(yaml_doc *doc, const yaml_node *n, const char *field, double *out)
{
    if (n->kind != YAML_SCALAR)
        return yaml_error(doc, n, "'%s' must be a number, got %s", field, kind_word(n));
    if (!n->plain)
        return yaml_error(doc, n, "'%s' must be a number, got the quoted string \"%s\"",
                          field, n->text);
    if (is_special_float(n->text))
        return yaml_error(doc, n, "'%s' must be a finite number, got %s", field, n->text);
    errno = 0;
    char *end;
    double v = strtod(n->text, &end);
    if (end == n->text || *end != '\0')
        return yaml_error(doc, n, "'%s' must be a number, got '%s'", field, n->text);
    /* Overflow (1e999) comes back as infinity with ERANGE; underflow is harmless. */
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
        return yaml_error(doc, n, "'%s' must be a finite number, got %s (out of range)",
                          field, n->text);
    *out = v;
    return 0;
}

int yaml_int(yaml_doc *doc, const yaml_node *n, const char *field, long lo, long hi,
             long *out)
{
    if (n->kind != YAML_SCALAR || !n->plain)
        return yaml_error(doc, n, "'%s' must be an integer, got %s", field,
                          n->kind == YAML_SCALAR ? "a quoted string" : kind_word(n));
    errno = 0;
    char *end;
    long v = strtol(n->text, &end, 10);
    if (end == n->text || *end != '\0')
        return yaml_error(doc, n, "'%s' must be an integer, got '%s'", field, n->text);
    if (errno == ERANGE || v < lo || v > hi)
        return yaml_error(doc, n, "'%s' must be an integer from %ld to %ld, got %s", field,
                          lo, hi, n->text);
    *out = v;
    return 0;
}

int yaml_bool(yaml_doc *doc, const yaml_node *n, const char *field, bool *out)
{
    if (n->kind == YAML_SCALAR && n->plain) {
        const char *s = n->text;
        if (!strcmp(s, "true") || !strcmp(s, "True") || !strcmp(s, "TRUE")) {
            *out = true;
            return 0;
        }
        if (!strcmp(s, "false") || !strcmp(s, "False") || !strcmp(s, "FALSE")) {
            *out = false;
            return 0;
        }
    }
    return yaml_error(doc, n, "'%s' must be true or false, got %s", field,
                      n->kind == YAML_SCALAR ? n->text : kind_word(n));
}

int yaml_string(yaml_doc *doc, const yaml_node *n, const char *field, char *out,
                size_t len)
{
    if (n->kind != YAML_SCALAR)
        return yaml_error(doc, n, "'%s' must be a name, got %s", field, kind_word(n));
    const char *s = n->text;
    if (!s[0] || (n->plain && (!strcmp(s, "~") || !strcmp(s, "null") || !strcmp(s, "Null") ||
                               !strcmp(s, "NULL"))))
        return yaml_error(doc, n, "'%s' must be a non-empty name", field);
    if (strlen(s) >= len)
        return yaml_error(doc, n, "'%s' is too long (at most %zu characters)", field, len - 1);
    memcpy(out, s, strlen(s) + 1);
    return 0;
}

int yaml_opt_number(yaml_doc *doc, const yaml_node *m, const char *key, double lo,
                    double hi, bool open_lo, double scale, double *out)
{
    const yaml_node *n = yaml_get(m, key);
    if (!n)
        return 0;
    double v;
    if (yaml_number(doc, n, key, &v))
        return -1;
    /* The message gives the whole range, whichever end is passed. */
    if ((open_lo ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
        if (hi < HUGE_VAL)
            return yaml_error(doc, n, "'%s' must be %s %g and at most %g, got %s", key,
                              open_lo ? "above" : "at least", lo, hi, n->text);
        return yaml_error(doc, n, "'%s' must be %s %g, got %s", key,
                          open_lo ? "above" : "at least", lo, n->text);
    }
    *out = v * scale;
    return 0;
}

int yaml_opt_int(yaml_doc *doc, const yaml_node *m, const char *key, long lo, long hi,
                 int *out)
{
    const yaml_node *n = yaml_get(m, key);
    if (!n)
        return 0;
    long v = 0;
    if (yaml_int(doc, n, key, lo, hi, &v))
        return -1;
    *out = (int)v;
    return 0;
}

int yaml_numbers(yaml_doc *doc, const yaml_node *n, const char *field, int count,
                 double *out)
{
    if (n->kind != YAML_SEQ)
        return yaml_error(doc, n, "'%s' must be a list of %d numbers, got %s", field, count,
                          kind_word(n));
    if (n->n != count)
        return yaml_error(doc, n, "'%s' must be a list of %d numbers, got %d", field, count,
                          n->n);
    for (int i = 0; i < count; i++)
        if (yaml_number(doc, n->item[i], field, &out[i]))
            return -1;
    return 0;
}

int yaml_numbers_within(yaml_doc *doc, const yaml_node *n, const char *field, int count,
                        const double *lo, const double *hi, const char *const *names,
                        double *out)
{
    if (yaml_numbers(doc, n, field, count, out))
        return -1;
    for (int i = 0; i < count; i++)
        if (!(out[i] >= lo[i] && out[i] <= hi[i])) {
            char which[32];
            if (names)
                snprintf(which, sizeof which, "%s", names[i]);
            else
                snprintf(which, sizeof which, "element %d", i + 1);
            return yaml_error(doc, n->item[i], "'%s' %s must be from %g to %g, got %s", field,
                              which, lo[i], hi[i], n->item[i]->text);
        }
    return 0;
}

int yaml_read_fields(yaml_doc *doc, const yaml_node *m, const char *what,
                     const yaml_field *f, void *base, const char *const *extra)
{
    if (yaml_expect_map(doc, m, what))
        return -1;
    int nf = 0, nx = 0;
    while (f[nf].key)
        nf++;
    while (extra && extra[nx])
        nx++;
    const char **allowed = malloc(sizeof *allowed * (size_t)(nf + nx + 1));
    if (!allowed)
        return yaml_error(doc, m, "out of memory");
    for (int i = 0; i < nf; i++)
        allowed[i] = f[i].key;
    for (int i = 0; i < nx; i++)
        allowed[nf + i] = extra[i];
    allowed[nf + nx] = NULL;
    int rc = yaml_check_keys(doc, m, what, allowed);
    free(allowed);
    /* In the file's order, so that the first error reported is the first in the file. */
    for (int k = 0; rc == 0 && k < m->n; k++) {
        int i = 0;
        while (i < nf && strcmp(f[i].key, m->key[k]->text))
            i++;
        if (i == nf)
            continue; /* one of extra, the caller's to read */
        char *dst = (char *)base + f[i].off;
        if (f[i].type == 'i') {
            int v;
            memcpy(&v, dst, sizeof v);
            rc = yaml_opt_int(doc, m, f[i].key, (long)f[i].lo, (long)f[i].hi, &v);
            memcpy(dst, &v, sizeof v);
        } else {
            double v;
            memcpy(&v, dst, sizeof v);
            rc = yaml_opt_number(doc, m, f[i].key, f[i].lo, f[i].hi, f[i].open_lo, f[i].scale,
                                 &v);
            memcpy(dst, &v, sizeof v);
        }
    }
    return rc;
}
