/*
 * yaml_doc.c - a YAML file as a tree of yaml_node with the position
 * of every node, built from libfyaml's events (its document API keeps no
 * marks for mappings and sequences, and messages must point at them).
 */
#include <errno.h>
#include <libfyaml.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "yaml_doc.h"

#define YAML_MAX_DEPTH 64 /* nesting deeper than any world file needs */

int yaml_error(yaml_doc *doc, const yaml_node *n, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (n)
        snprintf(doc->err, doc->errlen, "%s:%d:%d: %s", doc->path, n->line, n->col, msg);
    else
        snprintf(doc->err, doc->errlen, "%s: %s", doc->path, msg);
    return -1;
}

/* Error at a raw position (parse errors, before a node exists). */
static int error_at(yaml_doc *doc, int line, int col, const char *msg)
{
    snprintf(doc->err, doc->errlen, "%s:%d:%d: %s", doc->path, line, col, msg);
    return -1;
}

static yaml_node *node_new(yaml_doc *doc, yaml_kind kind, const struct fy_mark *m)
{
    if (doc->nall == doc->capall) {
        int cap = doc->capall ? 2 * doc->capall : 64;
        yaml_node **all = realloc(doc->all, sizeof *all * (size_t)cap);
        if (!all)
            return NULL;
        doc->all = all;
        doc->capall = cap;
    }
    yaml_node *n = calloc(1, sizeof *n);
    if (!n)
        return NULL;
    n->kind = kind;
    /* libfyaml counts from 0; editors and messages count from 1. */
    n->line = m ? m->line + 1 : 0;
    n->col = m ? m->column + 1 : 0;
    doc->all[doc->nall++] = n;
    return n;
}

static int node_append(yaml_node *c, yaml_node *key, yaml_node *value)
{
    if (c->n == c->cap) {
        int cap = c->cap ? 2 * c->cap : 8;
        yaml_node **item = realloc(c->item, sizeof *item * (size_t)cap);
        if (!item)
            return -1;
        c->item = item;
        if (c->kind == YAML_MAP) {
            yaml_node **k = realloc(c->key, sizeof *k * (size_t)cap);
            if (!k)
                return -1;
            c->key = k;
        }
        c->cap = cap;
    }
    if (c->kind == YAML_MAP)
        c->key[c->n] = key;
    c->item[c->n++] = value;
    return 0;
}

/* An anchor and the node it names, for aliases. */
typedef struct anchor {
    char *name;
    yaml_node *node;
} anchor;

/* The parser's state while it turns events into a tree. */
typedef struct builder {
    yaml_doc *doc;
    yaml_node *stack[YAML_MAX_DEPTH]; /* open collections */
    char *stack_anchor[YAML_MAX_DEPTH];
    yaml_node *pending_key[YAML_MAX_DEPTH]; /* mapping key awaiting its value */
    bool flow[YAML_MAX_DEPTH]; /* open collection written [..] or {..} */
    int depth;
    anchor *anchors;
    int nanchors;
    bool done; /* first document complete: later ones are refused */
} builder;

static char *token_text(struct fy_token *t)
{
    size_t len = 0;
    const char *s = t ? fy_token_get_text(t, &len) : "";
    char *out = malloc(len + 1);
    if (out) {
        memcpy(out, s ? s : "", s ? len : 0);
        out[s ? len : 0] = '\0';
    }
    return out;
}

static int add_anchor(builder *b, char *name, yaml_node *n)
{
    anchor *a = realloc(b->anchors, sizeof *a * (size_t)(b->nanchors + 1));
    if (!a) {
        free(name);
        return -1;
    }
    b->anchors = a;
    /* A later anchor of the same name wins, as in YAML. */
    a[b->nanchors++] = (anchor){name, n};
    return 0;
}

/* Hangs a complete node on its parent (or makes it the root). */
static int attach(builder *b, yaml_node *n)
{
    yaml_doc *doc = b->doc;
    if (b->depth == 0) {
        doc->root = n;
        return 0;
    }
    int d = b->depth - 1;
    yaml_node *parent = b->stack[d];
    if (parent->kind == YAML_SEQ)
        return node_append(parent, NULL, n) ? yaml_error(doc, n, "out of memory") : 0;
    if (!b->pending_key[d]) {
        if (n->kind != YAML_SCALAR || !n->text)
            return yaml_error(doc, n, "mapping keys must be plain names, not %s",
                              n->kind == YAML_MAP ? "mappings" : "sequences");
        for (int i = 0; i < parent->n; i++)
            if (!strcmp(parent->key[i]->text, n->text))
                return yaml_error(doc, n, "duplicate key '%s' (first given at line %d)",
                                  n->text, parent->key[i]->line);
        b->pending_key[d] = n;
        return 0;
    }
    yaml_node *key = b->pending_key[d];
    b->pending_key[d] = NULL;
    return node_append(parent, key, n) ? yaml_error(doc, n, "out of memory") : 0;
}

static int on_event(builder *b, struct fy_event *e)
{
    yaml_doc *doc = b->doc;
    const struct fy_mark *m = fy_event_start_mark(e);
    switch (e->type) {
    case FYET_DOCUMENT_START:
        if (b->done)
            return error_at(doc, m ? m->line + 1 : 0, m ? m->column + 1 : 0,
                            "only one YAML document per file is allowed");
        return 0;
    case FYET_DOCUMENT_END:
        b->done = true;
        return 0;
    case FYET_SCALAR: {
        yaml_node *n = node_new(doc, YAML_SCALAR, m);
        if (!n || !(n->text = token_text(e->scalar.value)))
            return yaml_error(doc, NULL, "out of memory");
        n->plain = !e->scalar.tag && fy_token_scalar_style(e->scalar.value) == FYSS_PLAIN;
        /* An implicit empty scalar has no mark: point at its collection. */
        if (!m && b->depth > 0) {
            n->line = b->stack[b->depth - 1]->line;
            n->col = b->stack[b->depth - 1]->col;
        }
        if (e->scalar.anchor) {
            char *name = token_text(e->scalar.anchor);
            if (!name || add_anchor(b, name, n))
                return yaml_error(doc, NULL, "out of memory");
        }
        return attach(b, n);
    }
    case FYET_ALIAS: {
        char *name = token_text(e->alias.anchor);
        if (!name)
            return yaml_error(doc, NULL, "out of memory");
        yaml_node *target = NULL;
        for (int i = b->nanchors - 1; i >= 0 && !target; i--)
            if (!strcmp(b->anchors[i].name, name))
                target = b->anchors[i].node;
        if (!target) {
            char msg[128];
            snprintf(msg, sizeof msg, "alias '*%.64s' names no complete anchor before it", name);
            free(name);
            return error_at(doc, m ? m->line + 1 : 0, m ? m->column + 1 : 0, msg);
        }
        free(name);
        return attach(b, target);
    }
    case FYET_SEQUENCE_START:
    case FYET_MAPPING_START: {
        if (b->depth == YAML_MAX_DEPTH)
            return error_at(doc, m ? m->line + 1 : 0, m ? m->column + 1 : 0,
                            "nesting too deep");
        bool map = e->type == FYET_MAPPING_START;
        yaml_node *n = node_new(doc, map ? YAML_MAP : YAML_SEQ, m);
        if (!n)
            return yaml_error(doc, NULL, "out of memory");
        struct fy_token *at = map ? e->mapping_start.anchor : e->sequence_start.anchor;
        b->stack_anchor[b->depth] = at ? token_text(at) : NULL;
        b->pending_key[b->depth] = NULL;
        b->flow[b->depth] = fy_event_get_node_style(e) == FYNS_FLOW;
        b->stack[b->depth++] = n;
        return 0;
    }
    case FYET_SEQUENCE_END:
    case FYET_MAPPING_END: {
        yaml_node *n = b->stack[--b->depth];
        /* Anchored collections become aliasable once complete (no cycles). */
        char *name = b->stack_anchor[b->depth];
        b->stack_anchor[b->depth] = NULL;
        if (name && add_anchor(b, name, n))
            return yaml_error(doc, NULL, "out of memory");
        return attach(b, n);
    }
    default:
        return 0;
    }
}

/* Reads a whole file; NULL with errno set on failure. */
static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        char *nb = realloc(buf, cap *= 2);
        if (!nb) {
            free(buf);
            buf = NULL;
        } else {
            buf = nb;
        }
    }
    int failed = ferror(f);
    fclose(f);
    if (failed) {
        free(buf);
        errno = EIO;
        return NULL;
    }
    *len = n;
    return buf;
}

int yaml_load_file(yaml_doc *doc, const char *path, char *err, size_t errlen)
{
    memset(doc, 0, sizeof *doc);
    doc->path = path;
    doc->err = err;
    doc->errlen = errlen;
    size_t len = 0;
    char *text = read_file(path, &len);
    if (!text)
        return yaml_error(doc, NULL, "cannot read the file: %s", strerror(errno));

    struct fy_diag_cfg dcfg;
    fy_diag_cfg_default(&dcfg);
    dcfg.fp = NULL;
    struct fy_diag *diag = fy_diag_create(&dcfg);
    if (diag)
        fy_diag_set_collect_errors(diag, true);
    struct fy_parse_cfg cfg = {.flags = FYPCF_QUIET | FYPCF_DEFAULT_VERSION_1_2, .diag = diag};
    struct fy_parser *fyp = fy_parser_create(&cfg);
    if (!diag || !fyp || fy_parser_set_string(fyp, text, len)) {
        if (fyp)
            fy_parser_destroy(fyp);
        if (diag)
            fy_diag_destroy(diag);
        free(text);
        return yaml_error(doc, NULL, "cannot start the YAML parser");
    }

    builder b = {.doc = doc};
    int rc = 0;
    struct fy_event *e;
    while (rc == 0 && (e = fy_parser_parse(fyp)) != NULL) {
        rc = on_event(&b, e);
        fy_parser_event_free(fyp, e);
    }
    if (rc == 0 && fy_parser_get_stream_error(fyp)) {
        /* Report libfyaml's own first error with its position. */
        void *it = NULL;
        struct fy_diag_error *de = fy_diag_errors_iterate(diag, &it);
        if (de)
            rc = error_at(doc, de->line + 1, de->column + 1, de->msg);
        else
            rc = yaml_error(doc, NULL, "invalid YAML");
        /* An unclosed bracket is often the cause: say where the last one opened. */
        for (int d = b.depth - 1; d >= 0; d--)
            if (b.flow[d]) {
                size_t used = strlen(err);
                if (used + 1 < errlen)
                    snprintf(err + used, errlen - used, " (inside the %s opened at line %d, "
                             "column %d)", b.stack[d]->kind == YAML_MAP ? "{...} mapping"
                             : "[...] list", b.stack[d]->line, b.stack[d]->col);
                break;
            }
    }
    for (int i = 0; i < b.depth; i++)
        free(b.stack_anchor[i]);
    for (int i = 0; i < b.nanchors; i++)
        free(b.anchors[i].name);
    free(b.anchors);
    fy_parser_destroy(fyp);
    fy_diag_destroy(diag);
    free(text);
    if (rc)
        yaml_doc_free(doc);
    return rc;
}

void yaml_doc_free(yaml_doc *doc)
{
    for (int i = 0; i < doc->nall; i++) {
        free(doc->all[i]->text);
        free(doc->all[i]->item);
        free(doc->all[i]->key);
        free(doc->all[i]);
    }
    free(doc->all);
    doc->all = NULL;
    doc->nall = doc->capall = 0;
    doc->root = NULL;
}

yaml_node *yaml_get(const yaml_node *m, const char *key)
{
    if (!m || m->kind != YAML_MAP)
        return NULL;
    for (int i = 0; i < m->n; i++)
        if (!strcmp(m->key[i]->text, key))
            return m->item[i];
    return NULL;
}

bool yaml_is_null(const yaml_node *n)
{
    return n && n->kind == YAML_SCALAR && n->plain &&
           (!n->text[0] || !strcmp(n->text, "~") || !strcmp(n->text, "null") ||
            !strcmp(n->text, "Null") || !strcmp(n->text, "NULL"));
}
