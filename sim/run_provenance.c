/*
 * run_provenance.c - the provenance of a run in summary.json: enough to
 * trace a result to its inputs (SHA-256 of each file, nettle) and to run it
 * again (the overrides and the command).
 */
#include <nettle/sha2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "run_provenance_priv.h"

/* The SHA-256 of a file as 64 hex digits into hex (65 bytes); -1 if unreadable. */
static int sha256_file(const char *path, char hex[65])
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    struct sha256_ctx ctx;
    sha256_init(&ctx);
    unsigned char buf[65536];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0)
        sha256_update(&ctx, got, buf);
    int bad = ferror(f);
    fclose(f);
    if (bad)
        return -1;
    unsigned char d[SHA256_DIGEST_SIZE];
    sha256_digest(&ctx, sizeof d, d);
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
        snprintf(hex + 2 * i, 3, "%02x", d[i]);
    return 0;
}

/* Adds {role, path, sha256} unless the path is there already. */
static void add_input(json_t *inputs, const char *role, const char *path)
{
    if (!path || !path[0])
        return;
    size_t i;
    json_t *e;
    json_array_foreach(inputs, i, e)
    {
        if (!strcmp(json_string_value(json_object_get(e, "path")), path))
            return;
    }
    char hex[65];
    int bad = sha256_file(path, hex);
    json_array_append_new(inputs, json_pack("{s:s, s:s, s:o}", "role", role, "path", path, "sha256",
                                            bad ? json_null() : json_string(hex)));
}

/* A word of a shell command, quoted when it needs to be. */
static void append_word(char **cmd, size_t *len, const char *w)
{
    bool plain = w[0] && strspn(w, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                   "0123456789_-./=:,+") == strlen(w);
    size_t need = *len + 4 * strlen(w) + 4;
    char *c = realloc(*cmd, need);
    if (!c)
        return;
    *cmd = c;
    c += *len;
    *c++ = ' ';
    if (!plain)
        *c++ = '\'';
    for (const char *p = w; *p; p++) {
        if (!plain && *p == '\'') {
            memcpy(c, "'\\''", 4);
            c += 4;
        } else {
            *c++ = *p;
        }
    }
    if (!plain)
        *c++ = '\'';
    *c = '\0';
    *len = (size_t)(c - *cmd);
}

json_t *sim_run_provenance(const sim_scenario *sc, const world_db *w, const sim_run_def *def)
{
    json_t *p = json_object(), *ov = json_array(), *inputs = json_array();
    if (!p || !ov || !inputs) {
        json_decref(p);
        json_decref(ov);
        json_decref(inputs);
        return NULL;
    }
    json_object_set_new(p, "marie", json_string(MARIE_VERSION));
    json_object_set_new(p, "seed", json_integer((json_int_t)sc->seed));
    char *cmd = strdup("marie run");
    size_t len = cmd ? strlen(cmd) : 0;
    if (cmd)
        append_word(&cmd, &len, sc->path);
    for (int i = 0; i < def->noverrides; i++) {
        json_array_append_new(ov, json_string(def->overrides[i]));
        if (cmd) {
            append_word(&cmd, &len, "--set");
            append_word(&cmd, &len, def->overrides[i]);
        }
    }
    json_object_set_new(p, "overrides", ov);
    json_t *res = def->resolved ? json_loads(def->resolved, 0, NULL) : NULL;
    json_object_set_new(p, "resolved_scenario", res ? res : json_null());
    json_object_set_new(p, "command", cmd ? json_string(cmd) : json_null());
    free(cmd);
    add_input(inputs, "scenario", sc->path);
    add_input(inputs, "world", w->path);
    for (int i = 0; i < w->ntypes; i++)
        add_input(inputs, "robot type", w->types[i].path);
    for (int r = 0; r < sc->nrobots; r++)
        for (int k = 0; k < sc->robots[r].nplugins; k++)
            add_input(inputs, "plugin", sc->robots[r].plugins[k].path);
    json_object_set_new(p, "inputs", inputs);
    return p;
}
