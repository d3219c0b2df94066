/*
 * replay.c - a main() for a fuzz target without libFuzzer: runs
 * LLVMFuzzerTestOneInput once on each file named, or on each file of each
 * folder named (sorted by name), and fails if one crashes (the process
 * dies) or takes longer than --max-seconds. The ctests fuzz_replay_TARGET
 * run it over the seed corpus and the regression inputs in every build,
 * the AddressSanitizer one included (docs/fuzzing.md).
 *
 * usage: replay_TARGET [--max-seconds S] FILE|FOLDER...
 */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "fuzz_priv.h"

typedef struct tally {
    int inputs;
    double slowest;
    char slowest_name[4096];
    int too_slow;
} tally;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Reads a whole file into an allocation of exactly its size (so that an
   overread is one for AddressSanitizer). NULL with a message. */
static unsigned char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "replay: cannot open %s: %s\n", path, strerror(errno));
        return NULL;
    }
    size_t cap = 4096, n = 0;
    unsigned char *buf = malloc(cap);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        unsigned char *nb = realloc(buf, cap *= 2);
        if (!nb)
            free(buf);
        buf = nb;
    }
    int failed = ferror(f);
    fclose(f);
    unsigned char *exact = buf && !failed ? malloc(n ? n : 1) : NULL;
    if (exact)
        memcpy(exact, buf, n);
    free(buf);
    if (!exact)
        fprintf(stderr, "replay: cannot read %s\n", path);
    *len = n;
    return exact;
}

static int run_file(const char *path, double max_s, tally *t)
{
    size_t len;
    unsigned char *data = read_all(path, &len);
    if (!data)
        return -1;
    double t0 = now_s();
    LLVMFuzzerTestOneInput(data, len);
    double dt = now_s() - t0;
    free(data);
    t->inputs++;
    if (dt > t->slowest) {
        t->slowest = dt;
        snprintf(t->slowest_name, sizeof t->slowest_name, "%s", path);
    }
    if (dt > max_s) {
        fprintf(stderr, "replay: %s took %.3f s, more than %g s\n", path, dt, max_s);
        t->too_slow++;
    }
    return 0;
}

static int name_filter(const struct dirent *e)
{
    return e->d_name[0] != '.';
}

static int run_path(const char *path, double max_s, tally *t)
{
    struct stat st;
    if (stat(path, &st)) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode))
        return run_file(path, max_s, t);
    struct dirent **names;
    int n = scandir(path, &names, name_filter, alphasort);
    if (n < 0) {
        fprintf(stderr, "replay: cannot list %s: %s\n", path, strerror(errno));
        return -1;
    }
    int rc = 0;
    for (int i = 0; i < n; i++) {
        char file[4096];
        snprintf(file, sizeof file, "%s/%s", path, names[i]->d_name);
        struct stat fst;
        if (rc == 0 && !stat(file, &fst) && S_ISREG(fst.st_mode))
            rc = run_file(file, max_s, t);
        free(names[i]);
    }
    free(names);
    return rc;
}

int main(int argc, char **argv)
{
    double max_s = 1.0;
    int first = 1;
    if (argc > 2 && !strcmp(argv[1], "--max-seconds")) {
        char *e;
        max_s = strtod(argv[2], &e);
        if (e == argv[2] || *e || !(max_s > 0.0)) {
            fprintf(stderr, "replay: --max-seconds %s: a positive number\n", argv[2]);
            return 2;
        }
        first = 3;
    }
    if (first >= argc) {
        fprintf(stderr, "usage: %s [--max-seconds S] FILE|FOLDER...\n", argv[0]);
        return 2;
    }
    LLVMFuzzerInitialize(&argc, &argv);
    tally t = {0};
    for (int i = first; i < argc; i++)
        if (run_path(argv[i], max_s, &t))
            return 1;
    if (t.inputs == 0) {
        fprintf(stderr, "replay: no input in the files and folders named\n");
        return 1;
    }
    printf("%d inputs, slowest %.3f s (%s)\n", t.inputs, t.slowest, t.slowest_name);
    if (t.too_slow) {
        printf("%d inputs took more than %g s\n", t.too_slow, max_s);
        return 1;
    }
    return 0;
}
