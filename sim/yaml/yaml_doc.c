/*
 * yaml_doc.c - a YAML file as a tree of yaml_node with the position
 * of every node, built from libfyaml's events (its document API keeps no
 * marks for mappings and sequences, and messages must point at them),
 * after the input gate of yaml_input.c.
 */
#include <libfyaml.h>
#include <limits.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "yaml_doc.h"
#include "yaml_priv.h"

#define YAML_MAX_DEPTH YAML_MAX_OPEN_BRACKETS /* deeper than any file needs */
/* A mapping with more keys than this checks duplicates in a hash set. */
#define YAML_KEYS_LINEAR 8

int yaml_error(yaml_doc *doc, const yaml_node *n, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (n && n->origin)
        snprintf(doc->err, doc->errlen, "%s: %s", n->origin, msg);
    else if (n)
        snprintf(doc->err, doc->errlen, "%s:%d:%d: %s", doc->path, n->line, n->col, msg);
    else
        snprintf(doc->err, doc->errlen, "%s:1:1: %s", doc->path, msg);
    return -1;
}

/* Error at a raw position (parse errors, before a node exists). */
static int error_at(yaml_doc *doc, int line, int col, const char *msg)
{
    if (line < 1 || col < 1)
        line = col = 1;
    snprintf(doc->err, doc->errlen, "%s:%d:%d: %s", doc->path, line, col, msg);
    return -1;
}

/*
 * The document's memory: nodes, texts and arrays carved from large blocks
 * and freed together (a file can hold millions of nodes: one allocation
 * each cost more than the parse).
 */
#define YAML_BLOCK ((size_t)256 << 10)

typedef struct yaml_block {
    struct yaml_block *next;
    size_t used, cap;
    max_align_t data[];
} yaml_block;

static void *arena_alloc(yaml_doc *doc, size_t size)
{
    const size_t align = sizeof(max_align_t);
    size = (size + align - 1) / align * align;
    yaml_block *b = doc->blocks;
    if (b && b->cap - b->used >= size) {
        void *p = (unsigned char *)b->data + b->used;
        b->used += size;
        return p;
    }
    bool big = size > YAML_BLOCK / 4;
    size_t cap = big ? size : YAML_BLOCK;
    yaml_block *nb = malloc(sizeof *nb + cap);
    if (!nb)
        return NULL;
    nb->used = size;
    nb->cap = cap;
    /* A large piece has a block of its own, behind the one being filled. */
    if (big && b) {
        nb->next = b->next;
        b->next = nb;
    } else {
        nb->next = b;
        doc->blocks = nb;
    }
    return nb->data;
}

void *yaml_alloc(yaml_doc *doc, size_t size)
{
    return arena_alloc(doc, size);
}

void yaml_adopt(yaml_doc *doc, yaml_doc *from)
{
    yaml_block **tail = &doc->blocks;
    while (*tail)
        tail = &(*tail)->next;
    *tail = from->blocks;
    from->blocks = NULL;
    from->root = NULL;
}

static yaml_node *node_new(yaml_doc *doc, yaml_kind kind, const struct fy_mark *m)
{
    yaml_node *n = arena_alloc(doc, sizeof *n);
    if (!n)
        return NULL;
    memset(n, 0, sizeof *n);
    n->kind = kind;
    n->size = 1;
    /* libfyaml's marks count from 0; editors and messages count from 1. */
    n->line = m ? m->line + 1 : 0;
    n->col = m ? m->column + 1 : 0;
    return n;
}

/* Room for cap pointers, the n of old copied (what it held stays in the arena). */
static yaml_node **grow_array(yaml_doc *doc, yaml_node **old, int n, int cap)
{
    yaml_node **a = arena_alloc(doc, sizeof *a * (size_t)cap);
    if (a && n)
        memcpy(a, old, sizeof *a * (size_t)n);
    return a;
}

static int node_append(yaml_doc *doc, yaml_node *c, yaml_node *key, yaml_node *value)
{
    if (c->n == c->cap) {
        if (c->cap > INT_MAX / 2)
            return -1;
        int cap = c->cap ? 2 * c->cap : 4;
        yaml_node **item = grow_array(doc, c->item, c->n, cap);
        if (!item)
            return -1;
        c->item = item;
        if (c->kind == YAML_MAP) {
            yaml_node **k = grow_array(doc, c->key, c->n, cap);
            if (!k)
                return -1;
            c->key = k;
        }
        c->cap = cap;
    }
    if (c->kind == YAML_MAP)
        c->key[c->n] = key;
    c->item[c->n++] = value;
    /* Sizes saturate: they only bound what aliases repeat. */
    long add = value->size + (key ? key->size : 0);
    c->size = c->size > LONG_MAX / 2 - add ? LONG_MAX / 2 : c->size + add;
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
    yaml_names keys[YAML_MAX_DEPTH]; /* keys of an open mapping, once it is large */
    int depth;
    anchor *anchors;
    int nanchors, capanchors;
    yaml_names anchor_index; /* name -> latest index into anchors */
    long aliased; /* nodes repeated by aliases so far */
    bool done; /* first document complete: later ones are refused */
    bool second; /* an implicit second document began: refused at its first mark */
    const char *text; /* the text parsed, len bytes */
    size_t len;
} builder;

/*
 * libfyaml 0.7 (Debian 12's) misreads a single-quoted scalar that holds two
 * escaped quotes in a row ('a''''b' is a''b): it makes extra quotes, and
 * from five on it loses the text and leaks memory (fixed in libfyaml 0.9.5).
 * True for such a scalar, whose mark is at text[pos]: its first character
 * after the opening quote (libfyaml's marks), or the quote itself.
 */
static bool quote_pairs_in_a_row(const char *text, size_t len, size_t pos)
{
    if (!text || pos >= len)
        return false;
    size_t start;
    if (pos > 0 && text[pos - 1] == '\'')
        start = pos;
    else if (text[pos] == '\'')
        start = pos + 1;
    else
        return false;
    int pairs = 0;
    for (size_t i = start; i < len; i++) {
        if (text[i] != '\'') {
            pairs = 0;
        } else if (i + 1 < len && text[i + 1] == '\'') {
            if (++pairs == 2)
                return true;
            i++;
        } else {
            return false; /* the closing quote */
        }
    }
    return false;
}

/*
 * Whether libfyaml gives a scalar's text whole. libfyaml 0.7 formats some
 * quoted strings longer than the length it computed for them (single-quoted
 * ones with carriage returns and tabs, found by fuzz_robot): its
 * fy_token_get_text() then returns NULL, and leaks the chunk table of its
 * iterator. The text is walked here first with the public iterator, which
 * frees what it allocates, and compared with that length.
 */
static bool token_formats(struct fy_token *t)
{
    size_t want = fy_token_get_text_length(t);
    struct fy_token_iter *it = want != (size_t)-1 ? fy_token_iter_create(t) : NULL;
    if (!it)
        return false;
    size_t got = 0;
    int err = 0;
    const struct fy_iter_chunk *c = NULL;
    while ((c = fy_token_iter_chunk_next(it, c, &err)) != NULL)
        got += c->len;
    fy_token_iter_destroy(it);
    return !err && got == want;
}

/* A token's text in the document's memory, NUL-terminated. */
static char *doc_text(yaml_doc *doc, struct fy_token *t)
{
    size_t len = 0;
    const char *s = t ? fy_token_get_text(t, &len) : NULL;
    if (!s)
        len = 0;
    char *out = arena_alloc(doc, len + 1);
    if (out) {
        memcpy(out, s ? s : "", len);
        out[len] = '\0';
    }
    return out;
}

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
    if (b->nanchors == b->capanchors) {
        int cap = b->capanchors ? 2 * b->capanchors : 16;
        anchor *a = realloc(b->anchors, sizeof *a * (size_t)cap);
        if (!a) {
            free(name);
            return -1;
        }
        b->anchors = a;
        b->capanchors = cap;
    }
    /* A later anchor of the same name wins, as in YAML. */
    if (yaml_names_set(&b->anchor_index, name, b->nanchors)) {
        free(name);
        return -1;
    }
    b->anchors[b->nanchors++] = (anchor){name, n};
    return 0;
}

/* Refuses a key already in the open mapping at depth d (a hash set once it is large). */
static int check_duplicate(builder *b, int d, const yaml_node *n)
{
    yaml_node *parent = b->stack[d];
    yaml_names *set = &b->keys[d];
    int first = -1;
    if (parent->n < YAML_KEYS_LINEAR) {
        for (int i = 0; i < parent->n && first < 0; i++)
            if (!strcmp(parent->key[i]->text, n->text))
                first = i;
    } else {
        /* The set is built from the keys so far when the mapping grows large. */
        for (int i = (int)set->n; i < parent->n; i++)
            if (yaml_names_add(set, parent->key[i]->text, i) == -2)
                return yaml_error(b->doc, n, "out of memory");
        first = yaml_names_find(set, n->text);
    }
    if (first >= 0)
        return yaml_error(b->doc, n, "duplicate key '%s' (first given at line %d)", n->text,
                          parent->key[first]->line);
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
        return node_append(doc, parent, NULL, n) ? yaml_error(doc, n, "out of memory") : 0;
    if (!b->pending_key[d]) {
        if (n->kind != YAML_SCALAR || !n->text)
            return yaml_error(doc, n, "mapping keys must be plain names, not %s",
                              n->kind == YAML_MAP ? "mappings" : "sequences");
        if (check_duplicate(b, d, n))
            return -1;
        b->pending_key[d] = n;
        return 0;
    }
    yaml_node *key = b->pending_key[d];
    b->pending_key[d] = NULL;
    return node_append(doc, parent, key, n) ? yaml_error(doc, n, "out of memory") : 0;
}

static int on_event(builder *b, struct fy_event *e)
{
    yaml_doc *doc = b->doc;
    const struct fy_mark *m = fy_event_start_mark(e);
    if (b->second && m)
        return error_at(doc, m->line + 1, m->column + 1,
                        "only one YAML document per file is allowed");
    switch (e->type) {
    case FYET_DOCUMENT_START:
        if (b->done && m)
            return error_at(doc, m->line + 1, m->column + 1,
                            "only one YAML document per file is allowed");
        b->second = b->done;
        return 0;
    case FYET_DOCUMENT_END:
        b->done = true;
        return 0;
    case FYET_SCALAR: {
        if (m && fy_token_scalar_style(e->scalar.value) == FYSS_SINGLE_QUOTED &&
            quote_pairs_in_a_row(b->text, b->len, m->input_pos))
            return error_at(doc, m->line + 1, m->column + 1,
                            "two escaped quotes ('') in a row in a single-quoted string: the "
                            "YAML library misreads them; write the string in double quotes");
        if (!token_formats(e->scalar.value))
            return error_at(doc, m ? m->line + 1 : 1, m ? m->column + 1 : 1,
                            "the YAML library cannot read this string (quoted, with line "
                            "breaks or control characters it misreads); write it in double "
                            "quotes on one line");
        yaml_node *n = node_new(doc, YAML_SCALAR, m);
        if (!n || !(n->text = doc_text(doc, e->scalar.value)))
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
        int at = yaml_names_find(&b->anchor_index, name);
        yaml_node *target = at >= 0 ? b->anchors[at].node : NULL;
        /* libfyaml marks an alias at its name: messages point at its '*'. */
        int line = m ? m->line + 1 : 0, col = m ? m->column + 1 : 0;
        if (m && col > 1 && m->input_pos > 0 && m->input_pos <= b->len &&
            b->text[m->input_pos - 1] == '*')
            col--;
        if (!target) {
            char msg[128];
            snprintf(msg, sizeof msg, "alias '*%.64s' names no complete anchor before it", name);
            free(name);
            return error_at(doc, line, col, msg);
        }
        free(name);
        /* Aliases share their target; what they repeat is bounded all the same. */
        b->aliased += target->size;
        if (b->aliased > YAML_MAX_ALIASED_NODES) {
            char msg[160];
            snprintf(msg, sizeof msg, "aliases repeat more than %ld nodes in all: the document "
                     "is too large once they are expanded", YAML_MAX_ALIASED_NODES);
            return error_at(doc, line, col, msg);
        }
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
        yaml_names_free(&b->keys[b->depth]);
        b->stack[b->depth++] = n;
        return 0;
    }
    case FYET_SEQUENCE_END:
    case FYET_MAPPING_END: {
        yaml_node *n = b->stack[--b->depth];
        yaml_names_free(&b->keys[b->depth]);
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

/* The first error libfyaml reports, as its diagnostics print it. */
typedef struct diag_text {
    char msg[256];
    bool got;
} diag_text;

static void diag_output(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
    (void)diag;
    diag_text *d = user;
    if (d->got)
        return;
    /* Keep the first line, without its trailing newline. */
    size_t n = 0;
    while (n < len && buf[n] != '\n' && n + 1 < sizeof d->msg)
        n++;
    memcpy(d->msg, buf, n);
    d->msg[n] = '\0';
    d->got = n > 0;
}

static struct fy_diag *quiet_diag(diag_text *d)
{
    struct fy_diag_cfg dcfg;
    fy_diag_cfg_default(&dcfg);
    dcfg.fp = NULL;
    dcfg.output_fn = diag_output;
    dcfg.user = d;
    dcfg.level = FYET_ERROR;
    dcfg.colorize = false;
    dcfg.show_source = dcfg.show_position = dcfg.show_type = dcfg.show_module = false;
    struct fy_diag *diag = fy_diag_create(&dcfg);
    if (diag)
        fy_diag_set_collect_errors(diag, true);
    return diag;
}

/*
 * Where the scanner stopped, for an error libfyaml reports without a
 * position: the first character after the last token it read whole.
 */
static void scan_position(const char *text, size_t len, int *line, int *col)
{
    diag_text dt = {.got = false};
    struct fy_diag *diag = quiet_diag(&dt);
    struct fy_parse_cfg cfg = {.flags = FYPCF_QUIET | FYPCF_DEFAULT_VERSION_1_2, .diag = diag};
    struct fy_parser *fyp = diag ? fy_parser_create(&cfg) : NULL;
    size_t end = 0;
    if (fyp && !fy_parser_set_string(fyp, text, len)) {
        struct fy_token *t;
        while ((t = fy_scan(fyp)) != NULL) {
            const struct fy_mark *m = fy_token_end_mark(t);
            if (m && m->input_pos > end && m->input_pos <= len)
                end = m->input_pos;
            fy_scan_token_free(fyp, t);
        }
    }
    if (fyp)
        fy_parser_destroy(fyp);
    if (diag)
        fy_diag_destroy(diag);
    while (end < len && (text[end] == ' ' || text[end] == '\t' || text[end] == '\n' ||
                         text[end] == '\r'))
        end++;
    yaml_text_position(text, len, end, line, col);
}

/* The parse, once the text has passed the gate. */
static int parse_text(yaml_doc *doc, const char *text, size_t len)
{
    diag_text dt = {.got = false};
    struct fy_diag *diag = quiet_diag(&dt);
    struct fy_parse_cfg cfg = {.flags = FYPCF_QUIET | FYPCF_DEFAULT_VERSION_1_2, .diag = diag};
    struct fy_parser *fyp = diag ? fy_parser_create(&cfg) : NULL;
    if (!diag || !fyp || fy_parser_set_string(fyp, text, len)) {
        if (fyp)
            fy_parser_destroy(fyp);
        if (diag)
            fy_diag_destroy(diag);
        return yaml_error(doc, NULL, "cannot start the YAML parser");
    }

    builder b = {.doc = doc, .text = text, .len = len};
    int rc = 0;
    struct fy_event *e;
    while (rc == 0 && (e = fy_parser_parse(fyp)) != NULL) {
        rc = on_event(&b, e);
        fy_parser_event_free(fyp, e);
    }
    if (rc == 0 && fy_parser_get_stream_error(fyp)) {
        /* libfyaml's own first error, its position counted from 1 already. */
        void *it = NULL;
        struct fy_diag_error *de;
        while ((de = fy_diag_errors_iterate(diag, &it)) != NULL && de->type < FYET_ERROR)
            ;
        if (de && de->line > 0 && de->column > 0) {
            rc = error_at(doc, de->line, de->column, de->msg);
        } else {
            int line, col;
            scan_position(text, len, &line, &col);
            char msg[300];
            snprintf(msg, sizeof msg, "invalid YAML: %s", de ? de->msg
                     : dt.got ? dt.msg : "libfyaml gave no reason");
            rc = error_at(doc, line, col, msg);
        }
        /* An unclosed bracket is often the cause: say where the last one opened. */
        for (int d = b.depth - 1; d >= 0; d--)
            if (b.flow[d]) {
                size_t used = strlen(doc->err);
                if (used + 1 < doc->errlen)
                    snprintf(doc->err + used, doc->errlen - used, " (inside the %s opened at "
                             "line %d, column %d)", b.stack[d]->kind == YAML_MAP
                             ? "{...} mapping" : "[...] list", b.stack[d]->line,
                             b.stack[d]->col);
                break;
            }
    }
    for (int i = 0; i < b.depth; i++)
        free(b.stack_anchor[i]);
    for (int i = 0; i < YAML_MAX_DEPTH; i++)
        yaml_names_free(&b.keys[i]);
    for (int i = 0; i < b.nanchors; i++)
        free(b.anchors[i].name);
    free(b.anchors);
    yaml_names_free(&b.anchor_index);
    fy_parser_destroy(fyp);
    fy_diag_destroy(diag);
    return rc;
}

static void doc_init(yaml_doc *doc, const char *path, char *err, size_t errlen)
{
    memset(doc, 0, sizeof *doc);
    doc->path = path;
    doc->err = err;
    doc->errlen = errlen;
    if (err && errlen)
        err[0] = '\0';
}

int yaml_load_text(yaml_doc *doc, const char *name, const char *text, size_t len, char *err,
                   size_t errlen)
{
    doc_init(doc, name, err, errlen);
    char why[256];
    size_t limit = yaml_max_input_bytes(why, sizeof why);
    if (!limit)
        return yaml_error(doc, NULL, "%s", why);
    if (len > limit)
        return yaml_error(doc, NULL, "the text is larger than the input limit of %zu bytes "
                          "(set MARIE_MAX_INPUT_BYTES to read larger files)", limit);
    if (yaml_check_text(name, text, len, err, errlen))
        return -1;
    int rc = parse_text(doc, text, len);
    if (rc)
        yaml_doc_free(doc);
    return rc;
}

int yaml_load_file(yaml_doc *doc, const char *path, char *err, size_t errlen)
{
    doc_init(doc, path, err, errlen);
    char why[256];
    size_t limit = yaml_max_input_bytes(why, sizeof why);
    if (!limit)
        return yaml_error(doc, NULL, "%s", why);
    char *text;
    size_t len;
    if (yaml_read_input(path, limit, &text, &len, err, errlen))
        return -1;
    int rc = yaml_check_text(path, text, len, err, errlen) ? -1 : parse_text(doc, text, len);
    free(text);
    if (rc)
        yaml_doc_free(doc);
    return rc;
}

void yaml_doc_free(yaml_doc *doc)
{
    for (yaml_block *b = doc->blocks, *next; b; b = next) {
        next = b->next;
        free(b);
    }
    doc->blocks = NULL;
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
