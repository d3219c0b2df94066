/*
 * world_path.c - where worlds and robot types are found outside a world's
 * own folder: the folders of MARIE_PATH, then the installed data folder,
 * which is found at run time from where the world library itself is (its
 * shared object, or the program it is linked into). No path is compiled in.
 */
#define _GNU_SOURCE /* dladdr() */
#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/auxv.h>
#include <sys/stat.h>
#include <unistd.h>

#include "world_load_priv.h"

/* The data folder relative to the library folder and to the program
   folder of the install (../share/marie/worlds in the default layout). */
#ifndef MARIE_LIB_TO_DATA
#define MARIE_LIB_TO_DATA "../share/marie/worlds"
#endif
#ifndef MARIE_BIN_TO_DATA
#define MARIE_BIN_TO_DATA "../share/marie/worlds"
#endif

/* Any address inside the world library will do for dladdr(). */
static const char anchor = 0;

/* Appends to buf (size len, NUL-terminated); silently truncates. */
static void append(char *buf, size_t len, const char *fmt, ...)
{
    size_t used = strlen(buf);
    if (used + 1 >= len)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + used, len - used, fmt, ap);
    va_end(ap);
}

/* out = folder of the canonical path of file, then "/" rel; false if unknown or too long. */
static bool beside(const char *file, const char *rel, char *out, size_t len)
{
    char real[PATH_MAX];
    if (!file[0] || !realpath(file, real))
        return false;
    char *slash = strrchr(real, '/');
    if (!slash)
        return false;
    *slash = '\0';
    int n = snprintf(out, len, "%s/%s", real, rel);
    return n > 0 && (size_t)n < len;
}

/*
 * The data folder into out: 0. Otherwise -1 and why names the folders
 * tried ("neither A nor B is a folder").
 */
static int data_dir(char *out, size_t outlen, char *why, size_t whylen)
{
    char cand[2][PATH_MAX];
    int ncand = 0;
    /* The shared object holding this code, unless that is the program
       (the object holding the program's headers): then /proc/self/exe. */
    Dl_info lib, prog;
    void *phdr = (void *)(uintptr_t)getauxval(AT_PHDR);
    bool in_program = phdr && dladdr(phdr, &prog) && dladdr(&anchor, &lib) &&
                      prog.dli_fbase == lib.dli_fbase;
    if (!in_program && dladdr(&anchor, &lib) && lib.dli_fname &&
        beside(lib.dli_fname, MARIE_LIB_TO_DATA, cand[ncand], sizeof cand[0]))
        ncand++;
    if (beside("/proc/self/exe", MARIE_BIN_TO_DATA, cand[ncand], sizeof cand[0]))
        ncand++;
    for (int i = 0; i < ncand; i++) {
        char real[PATH_MAX];
        struct stat st;
        if (realpath(cand[i], real) && !stat(real, &st) && S_ISDIR(st.st_mode)) {
            if (strlen(real) >= outlen) {
                snprintf(why, whylen, "%s: path too long (at most %zu characters)", real,
                         outlen - 1);
                return -1;
            }
            memcpy(out, real, strlen(real) + 1);
            return 0;
        }
    }
    if (ncand == 0)
        snprintf(why, whylen, "the paths of the world library and of the program are unknown");
    else if (ncand == 1)
        snprintf(why, whylen, "%s is not a folder", cand[0]);
    else
        snprintf(why, whylen, "neither %s nor %s is a folder", cand[0], cand[1]);
    return -1;
}

int world_data_dir(char *out, size_t outlen, char *err, size_t errlen)
{
    char why[2 * PATH_MAX + 64];
    if (!data_dir(out, outlen, why, sizeof why))
        return 0;
    snprintf(err, errlen, "no data folder: %s", why);
    return -1;
}

/*
 * 1 if cand (m characters, from snprintf) is a readable file, copied to out;
 * 0 if not, with cand appended to looked.
 */
static int try_file(const char *cand, int m, char *out, size_t outlen, char *looked,
                    size_t lookedlen, bool first)
{
    struct stat st;
    bool fits = m > 0 && (size_t)m < PATH_MAX;
    if (fits && !stat(cand, &st) && !S_ISDIR(st.st_mode) && access(cand, R_OK) == 0) {
        if ((size_t)m < outlen) {
            memcpy(out, cand, (size_t)m + 1);
            return 1;
        }
        append(looked, lookedlen, "%s%s (path too long)", first ? "" : ", ", cand);
        return 0;
    }
    append(looked, lookedlen, "%s%s%s", first ? "" : ", ", cand, fits ? "" : " (path too long)");
    return 0;
}

int world_search_data(const char *name, char *out, size_t outlen, char *looked, size_t lookedlen)
{
    char cand[PATH_MAX];
    looked[0] = '\0';
    append(looked, lookedlen, "MARIE_PATH (");
    const char *env = getenv("MARIE_PATH");
    int nfolders = 0;
    for (const char *p = env ? env : ""; *p;) {
        size_t n = strcspn(p, ":");
        size_t k = n;
        while (k > 1 && p[k - 1] == '/') /* "a/" and "a" are one folder */
            k--;
        if (n > 0) {
            int m = snprintf(cand, sizeof cand, "%.*s/%s", (int)k, p, name);
            if (try_file(cand, m, out, outlen, looked, lookedlen, nfolders == 0))
                return 0;
            nfolders++;
        }
        p += n;
        if (*p == ':')
            p++;
    }
    append(looked, lookedlen, "%s) or the data folder (", nfolders ? "" : "not set");
    char dir[PATH_MAX], why[2 * PATH_MAX + 64];
    if (data_dir(dir, sizeof dir, why, sizeof why)) {
        append(looked, lookedlen, "none: %s)", why);
        return -1;
    }
    int m = snprintf(cand, sizeof cand, "%s/%s", dir, name);
    if (try_file(cand, m, out, outlen, looked, lookedlen, true))
        return 0;
    append(looked, lookedlen, ")");
    return -1;
}

int world_find_data(const char *name, char *out, size_t outlen, char *err, size_t errlen)
{
    char looked[4096];
    if (!world_search_data(name, out, outlen, looked, sizeof looked))
        return 0;
    snprintf(err, errlen, "no file %s in %s", name, looked);
    return -1;
}
