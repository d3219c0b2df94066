/*
 * yaml_names.c - a set of names with a value each, in an open-addressing
 * hash table: duplicate keys, anchors and names found in constant time, so
 * that a large file is read in time proportional to its size.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "yaml_doc.h"

struct yaml_name_slot {
    char *name; /* NULL: empty */
    uint64_t hash;
    int value;
};

static uint64_t hash_name(const char *s)
{
    /* FNV-1a, then a 64-bit finaliser to spread the low bits. */
    uint64_t h = 0xcbf29ce484222325u;
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 0x100000001b3u;
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdu;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53u;
    h ^= h >> 33;
    return h;
}

/* The slot holding name, or the empty slot where it would go. */
static struct yaml_name_slot *lookup(const yaml_names *s, const char *name, uint64_t h)
{
    size_t mask = s->cap - 1;
    for (size_t i = (size_t)h & mask;; i = (i + 1) & mask) {
        struct yaml_name_slot *e = &s->slot[i];
        if (!e->name || (e->hash == h && !strcmp(e->name, name)))
            return e;
    }
}

static int grow(yaml_names *s)
{
    size_t cap = s->cap ? 2 * s->cap : 64;
    struct yaml_name_slot *slot = calloc(cap, sizeof *slot);
    if (!slot)
        return -1;
    yaml_names bigger = {.slot = slot, .cap = cap, .n = s->n};
    for (size_t i = 0; i < s->cap; i++)
        if (s->slot[i].name)
            *lookup(&bigger, s->slot[i].name, s->slot[i].hash) = s->slot[i];
    free(s->slot);
    *s = bigger;
    return 0;
}

/* The slot of name, added (with value -1) if absent; NULL when out of memory. */
static struct yaml_name_slot *slot_of(yaml_names *s, const char *name, bool *added)
{
    if (2 * (s->n + 1) > s->cap && grow(s))
        return NULL;
    uint64_t h = hash_name(name);
    struct yaml_name_slot *e = lookup(s, name, h);
    *added = !e->name;
    if (*added) {
        size_t len = strlen(name) + 1;
        if (!(e->name = malloc(len)))
            return NULL;
        memcpy(e->name, name, len);
        e->hash = h;
        e->value = -1;
        s->n++;
    }
    return e;
}

int yaml_names_add(yaml_names *s, const char *name, int value)
{
    bool added;
    struct yaml_name_slot *e = slot_of(s, name, &added);
    if (!e)
        return -2;
    if (!added)
        return e->value;
    e->value = value;
    return -1;
}

int yaml_names_set(yaml_names *s, const char *name, int value)
{
    bool added;
    struct yaml_name_slot *e = slot_of(s, name, &added);
    if (!e)
        return -2;
    e->value = value;
    return 0;
}

int yaml_names_find(const yaml_names *s, const char *name)
{
    if (!s->cap)
        return -1;
    const struct yaml_name_slot *e = lookup(s, name, hash_name(name));
    return e->name ? e->value : -1;
}

void yaml_names_free(yaml_names *s)
{
    for (size_t i = 0; i < s->cap; i++)
        free(s->slot[i].name);
    free(s->slot);
    memset(s, 0, sizeof *s);
}
