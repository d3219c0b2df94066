/*
 * yaml_set.c - overrides of a loaded document: a value set at a dotted
 * path, before a loader reads the tree, so that every check of the file
 * applies to it and its messages name the override rather than a line.
 */
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "yaml_doc.h"
#include "yaml_priv.h"

/* Path components at most (the tree nests no deeper). */
#define SET_MAX_DEPTH YAML_MAX_OPEN_BRACKETS

static yaml_node *new_node(yaml_doc *doc, yaml_kind kind, const char *origin)
{
    yaml_node *n = yaml_alloc(doc, sizeof *n);
    if (!n)
        return NULL;
    memset(n, 0, sizeof *n);
    n->kind = kind;
    n->size = 1;
    n->plain = true;
    n->origin = origin;
    return n;
}

static char *copy_text(yaml_doc *doc, const char *s, size_t len)
{
    char *t = yaml_alloc(doc, len + 1);
    if (t) {
        memcpy(t, s, len);
        t[len] = '\0';
    }
    return t;
}

/* Adds key (a new scalar) with value to mapping m; -1 when out of memory. */
static int map_append(yaml_doc *doc, yaml_node *m, yaml_node *key, yaml_node *value)
{
    if (m->n == m->cap) {
        if (m->cap > INT_MAX / 2)
            return -1;
        int cap = m->cap ? 2 * m->cap : 4;
        yaml_node **item = yaml_alloc(doc, sizeof *item * (size_t)cap);
        yaml_node **keys = yaml_alloc(doc, sizeof *keys * (size_t)cap);
        if (!item || !keys)
            return -1;
        if (m->n) {
            memcpy(item, m->item, sizeof *item * (size_t)m->n);
            memcpy(keys, m->key, sizeof *keys * (size_t)m->n);
        }
        m->item = item;
        m->key = keys;
        m->cap = cap;
    }
    m->key[m->n] = key;
    m->item[m->n] = value;
    m->n++;
    return 0;
}

/* Every node of the value's subtree is the override's. */
static void mark(yaml_node *n, const char *origin, int depth)
{
    if (!n || depth > SET_MAX_DEPTH || n->origin == origin)
        return;
    n->origin = origin;
    for (int i = 0; i < n->n; i++) {
        if (n->kind == YAML_MAP)
            mark(n->key[i], origin, depth + 1);
        mark(n->item[i], origin, depth + 1);
    }
}

/* Parses the value as a document of its own and moves its memory into doc. */
static yaml_node *parse_value(yaml_doc *doc, const char *value, const char *origin)
{
    yaml_doc v;
    if (yaml_load_text(&v, origin, value, strlen(value), doc->err, doc->errlen))
        return NULL;
    yaml_node *root = v.root;
    yaml_adopt(doc, &v);
    if (!root && (root = new_node(doc, YAML_SCALAR, origin)))
        root->text = copy_text(doc, "", 0);
    if (!root || (root->kind == YAML_SCALAR && !root->text)) {
        yaml_error(doc, NULL, "out of memory");
        return NULL;
    }
    mark(root, origin, 0);
    return root;
}

/* The item of sequence s that component c (a whole number) names, or NULL. */
static yaml_node **seq_slot(yaml_node *s, const char *c, size_t len)
{
    if (!len || len > 9 || strspn(c, "0123456789") < len)
        return NULL;
    long i = strtol(c, NULL, 10);
    return i < s->n ? &s->item[i] : NULL;
}

/* The slot of key c in mapping m, added (with an empty mapping) when absent. */
static yaml_node **map_slot(yaml_doc *doc, yaml_node *m, const char *c, size_t len,
                            const char *origin)
{
    for (int i = 0; i < m->n; i++)
        if (strlen(m->key[i]->text) == len && !memcmp(m->key[i]->text, c, len))
            return &m->item[i];
    yaml_node *key = new_node(doc, YAML_SCALAR, origin), *map = new_node(doc, YAML_MAP, origin);
    if (!key || !map || !(key->text = copy_text(doc, c, len)) || map_append(doc, m, key, map))
        return NULL;
    return &m->item[m->n - 1];
}

int yaml_set_path(yaml_doc *doc, const char *path, const char *value, const char *origin)
{
    /* What a message names: the override, not a line of the file. */
    const yaml_node here = {.origin = origin}, *at = &here;
    if (!path[0] || path[0] == '.' || path[strlen(path) - 1] == '.' || strstr(path, ".."))
        return yaml_error(doc, at,
                          "'%s' is not a dotted path of the scenario's fields (an "
                          "empty component)",
                          path);
    yaml_node *v = parse_value(doc, value, origin);
    if (!v)
        return -1;
    yaml_node **slot = &doc->root;
    int depth = 0;
    for (const char *c = path; *c; depth++) {
        size_t len = strcspn(c, ".");
        yaml_node *cur = *slot;
        if (depth >= SET_MAX_DEPTH)
            return yaml_error(doc, at, "'%s' nests deeper than %d levels", path, SET_MAX_DEPTH);
        /* Absent or empty ("plant:" alone): a mapping of the override's. */
        if (!cur || yaml_is_null(cur)) {
            if (!(cur = *slot = new_node(doc, YAML_MAP, origin)))
                return yaml_error(doc, at, "out of memory");
        }
        if (cur->kind == YAML_SCALAR)
            return yaml_error(doc, at,
                              "'%.*s' is a value ('%s'), not a mapping: it has no "
                              "'%.*s'",
                              (int)(c - path - 1 > 0 ? c - path - 1 : 0), path, cur->text, (int)len,
                              c);
        if (cur->kind == YAML_SEQ) {
            if (!(slot = seq_slot(cur, c, len)))
                return yaml_error(doc, at,
                                  "'%.*s' is a list of %d item%s: '%.*s' is not "
                                  "the number of one (from 0)",
                                  (int)(c - path - 1), path, cur->n, cur->n == 1 ? "" : "s",
                                  (int)len, c);
        } else if (!(slot = map_slot(doc, cur, c, len, origin))) {
            return yaml_error(doc, at, "out of memory");
        }
        c += len + (c[len] == '.');
    }
    *slot = v;
    return 0;
}
