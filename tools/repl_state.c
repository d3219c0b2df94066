/*
 * repl_state.c - `save FILE` and `load FILE` of `marie repl`: the state of
 * the session's instance in a file. The simulation is deterministic (same
 * build, world, scenario and seed give the same bytes), so the state is
 * kept as what made it: the commands that changed the instance, in order,
 * which `load` runs again on a fresh instance. The file is text:
 *
 *   marie-repl-state 1
 *   source SOURCE            the world or scenario file as given
 *   digest HEX               FNV-1a 64 of its bytes, the world's and every
 *                            robot type file's, in that order
 *   seed N | seed default    the seed of the noise streams (--seed, or the
 *                            scenario's, or 1)
 *   time T                   s, the clock at the save (checked after the replay)
 *   commands N
 *   N lines, one command each
 *   end HEX                  FNV-1a 64 of every byte above this line
 *
 * `load` refuses a file of another version, one whose digest is not that
 * of the session's files (another world or scenario, or one changed since),
 * one whose end sum does not match, and one whose replay fails or does not
 * arrive at the saved time; the session is then as it was.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "repl_priv.h"

#define STATE_MAGIC "marie-repl-state"
#define STATE_VERSION 1
#define FNV_OFFSET 0xcbf29ce484222325ULL
#define FNV_PRIME 0x100000001b3ULL

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * FNV_PRIME;
    return h;
}

/* Adds a file's bytes to *h; -1 with err if it cannot be read. */
static int fnv_file(uint64_t *h, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    char buf[8192];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        *h = fnv(*h, buf, n);
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        snprintf(err, errlen, "%s: read error", path);
        return -1;
    }
    return 0;
}

/* The digest of the files the session was made of. */
static int session_digest(const repl_session *rs, uint64_t *h, char *err, size_t errlen)
{
    *h = FNV_OFFSET;
    if (fnv_file(h, rs->source, err, errlen) ||
        (rs->has_scenario && fnv_file(h, rs->w.path, err, errlen)))
        return -1;
    for (int i = 0; i < rs->w.ntypes; i++)
        if (rs->w.types[i].path[0] && fnv_file(h, rs->w.types[i].path, err, errlen))
            return -1;
    return 0;
}

/* Writes a line and adds it to the sum. */
static void put(FILE *f, uint64_t *sum, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void put(FILE *f, uint64_t *sum, const char *fmt, ...)
{
    char line[REPL_LINE_MAX + 64];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    *sum = fnv(*sum, line, strlen(line));
    fputs(line, f);
}

int repl_cmd_save(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    int rc = repl_nargs(rs, argc, 1, 1);
    if (rc)
        return rc;
    char err[1024];
    uint64_t digest;
    if (session_digest(rs, &digest, err, sizeof err))
        return repl_fail(rs, REPL_E_RUNTIME, "%s", err);
    /* Never over an existing file ("x": created here or refused). */
    FILE *f = fopen(argv[1], "wx");
    if (!f)
        return repl_fail(rs, errno == EEXIST ? REPL_E_USAGE : REPL_E_RUNTIME, "FILE %s: %s",
                         argv[1], errno == EEXIST ? "exists: give another name" : strerror(errno));
    uint64_t sum = FNV_OFFSET;
    put(f, &sum, "%s %d\n", STATE_MAGIC, STATE_VERSION);
    put(f, &sum, "source %s\n", rs->source);
    put(f, &sum, "digest %016" PRIx64 "\n", digest);
    if (rs->has_seed)
        put(f, &sum, "seed %" PRIu64 "\n", rs->seed);
    else
        put(f, &sum, "seed default\n");
    put(f, &sum, "time %.9f\n", sim_time(rs->s));
    put(f, &sum, "commands %d\n", rs->njournal);
    for (int i = 0; i < rs->njournal; i++)
        put(f, &sum, "%s\n", rs->journal[i]);
    fprintf(f, "end %016" PRIx64 "\n", sum);
    if (fclose(f))
        return repl_fail(rs, REPL_E_RUNTIME, "FILE %s: %s", argv[1], strerror(errno));
    return REPL_OK;
}

/* A state file read whole: its lines, checked against its sum. */
typedef struct state_file {
    char *text;
    char **line;
    int nlines;
} state_file;

static void state_free(state_file *sf)
{
    free(sf->text);
    free(sf->line);
}

static int state_read(repl_session *rs, const char *path, state_file *sf)
{
    *sf = (state_file){0};
    FILE *f = fopen(path, "rb");
    if (!f)
        return repl_fail(rs, REPL_E_USAGE, "FILE %s: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    sf->text = malloc(cap);
    while (sf->text) {
        n += fread(sf->text + n, 1, cap - 1 - n, f);
        if (n < cap - 1 || cap >= (64u << 20))
            break;
        char *t = realloc(sf->text, cap *= 2);
        if (!t)
            free(sf->text);
        sf->text = t;
    }
    bool big = !feof(f);
    fclose(f);
    if (!sf->text)
        return repl_fail(rs, REPL_E_RUNTIME, "out of memory");
    if (big)
        return repl_fail(rs, REPL_E_USAGE, "FILE %s: larger than 64 MiB", path);
    sf->text[n] = '\0';
    if (memchr(sf->text, '\0', n))
        return repl_fail(rs, REPL_E_USAGE, "%s: not a state file (a NUL byte)", path);
    int lines = 0;
    for (size_t i = 0; i < n; i++)
        lines += sf->text[i] == '\n';
    sf->line = malloc(sizeof *sf->line * (size_t)(lines + 1));
    if (!sf->line)
        return repl_fail(rs, REPL_E_RUNTIME, "out of memory");
    for (char *p = sf->text; *p;) {
        char *nl = strchr(p, '\n');
        if (!nl)
            return repl_fail(rs, REPL_E_USAGE, "%s:%d: the last line has no end", path,
                             sf->nlines + 1);
        *nl = '\0';
        sf->line[sf->nlines++] = p;
        p = nl + 1;
    }
    return REPL_OK;
}

/* Checks the header and sum; *first gets the index of the first command. */
static int state_check(repl_session *rs, const char *path, const state_file *sf, int *first,
                       int *ncmd, double *t)
{
    char err[1024];
    uint64_t digest, want, sum = FNV_OFFSET, end;
    int version;
    char magic[32], seed[32], tail;
    if (sf->nlines < 7 || sscanf(sf->line[0], "%31s %d%c", magic, &version, &tail) != 2 ||
        strcmp(magic, STATE_MAGIC))
        return repl_fail(rs, REPL_E_USAGE, "%s:1: not a marie repl state file", path);
    if (version != STATE_VERSION)
        return repl_fail(rs, REPL_E_USAGE, "%s:1: version %d, this marie reads version %d", path,
                         version, STATE_VERSION);
    for (int i = 0; i < sf->nlines - 1; i++) {
        sum = fnv(sum, sf->line[i], strlen(sf->line[i]));
        sum = fnv(sum, "\n", 1);
    }
    if (sscanf(sf->line[sf->nlines - 1], "end %" SCNx64 "%c", &end, &tail) != 1 || end != sum)
        return repl_fail(rs, REPL_E_USAGE,
                         "%s:%d: the end sum does not match: the file is cut "
                         "short or was changed",
                         path, sf->nlines);
    if (sscanf(sf->line[2], "digest %" SCNx64 "%c", &want, &tail) != 1)
        return repl_fail(rs, REPL_E_USAGE, "%s:3: 'digest HEX' expected", path);
    if (session_digest(rs, &digest, err, sizeof err))
        return repl_fail(rs, REPL_E_RUNTIME, "%s", err);
    if (digest != want)
        return repl_fail(rs, REPL_E_USAGE,
                         "%s:3: saved from %s, which is not this session's "
                         "world and scenario (%s) or was changed since",
                         path, sf->line[1] + (strncmp(sf->line[1], "source ", 7) ? 0 : 7),
                         rs->source);
    char mine[32];
    if (rs->has_seed)
        snprintf(mine, sizeof mine, "%" PRIu64, rs->seed);
    else
        snprintf(mine, sizeof mine, "default");
    if (sscanf(sf->line[3], "seed %31s%c", seed, &tail) != 1 || strcmp(seed, mine))
        return repl_fail(rs, REPL_E_USAGE, "%s:4: saved with seed %s, this session has seed %s",
                         path, sf->line[3] + 5, mine);
    if (sscanf(sf->line[4], "time %lf%c", t, &tail) != 1)
        return repl_fail(rs, REPL_E_USAGE, "%s:5: 'time SECONDS' expected", path);
    if (sscanf(sf->line[5], "commands %d%c", ncmd, &tail) != 1 || *ncmd < 0 ||
        *ncmd != sf->nlines - 7)
        return repl_fail(rs, REPL_E_USAGE, "%s:6: 'commands N' with N the lines that follow", path);
    *first = 6;
    return REPL_OK;
}

/* Runs the saved commands on the fresh instance, printing nothing. */
static int replay(repl_session *rs, const char *path, const state_file *sf, int first, int n,
                  double t)
{
    FILE *null = fopen("/dev/null", "w");
    if (!null)
        return repl_fail(rs, REPL_E_RUNTIME, "/dev/null: %s", strerror(errno));
    rs->replaying = true;
    int rc = REPL_OK;
    for (int i = 0; i < n && !rc; i++) {
        if ((rc = repl_exec(rs, sf->line[first + i], null))) {
            char why[sizeof rs->err];
            strcpy(why, rs->err);
            rs->cmd = repl_find_command("load");
            repl_fail(rs, rc, "%s:%d: %s", path, first + i + 1, why);
        }
    }
    rs->replaying = false;
    fclose(null);
    rs->cmd = repl_find_command("load");
    char now[32], saved[32];
    snprintf(now, sizeof now, "%.9f", sim_time(rs->s));
    snprintf(saved, sizeof saved, "%.9f", t);
    if (!rc && strcmp(now, saved))
        rc = repl_fail(rs, REPL_E_USAGE, "%s: the commands lead to t %s s, not the saved %s s",
                       path, now, saved);
    return rc;
}

int repl_cmd_load(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    int rc = repl_nargs(rs, argc, 1, 1), first, n;
    double t;
    if (rc)
        return rc;
    if (rs->attached)
        return repl_fail(rs, REPL_E_USAGE,
                         "the instance is the server's (marie repl --connect): it is not replaced");
    state_file sf;
    if ((rc = state_read(rs, argv[1], &sf)) ||
        (rc = state_check(rs, argv[1], &sf, &first, &n, &t))) {
        state_free(&sf);
        return rc;
    }
    repl_saved old;
    repl_renew_begin(rs, &old);
    rc = repl_renew_make(rs);
    if (!rc)
        rc = replay(rs, argv[1], &sf, first, n, t);
    repl_renew_end(rs, &old, rc == REPL_OK);
    state_free(&sf);
    return rc;
}
