/* fuzz_common.c - the input file and the checks every fuzz target shares. */
#define _GNU_SOURCE /* memfd_create() */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fuzz_priv.h"

#ifndef MARIE_SOURCE_DIR
#error "MARIE_SOURCE_DIR must name the source tree (tests/fuzz/CMakeLists.txt)"
#endif

void fuzz_fail(const char *what, const char *msg)
{
    fprintf(stderr, "fuzz: %s: %s\n", what, msg);
    abort();
}

/* One descriptor for the whole run: the loaders open it again by path. */
static int input_fd = -1;
static char input_path[64];

static void open_input(void)
{
    input_fd = memfd_create("marie-fuzz-input", MFD_CLOEXEC);
    if (input_fd < 0) {
        /* No memfd (an old kernel): an unlinked file of TMPDIR does as well. */
        const char *dir = getenv("TMPDIR");
        char tmpl[4096];
        snprintf(tmpl, sizeof tmpl, "%s/marie-fuzz-XXXXXX", dir && dir[0] ? dir : "/tmp");
        input_fd = mkstemp(tmpl);
        if (input_fd < 0)
            fuzz_fail("input file", strerror(errno));
        unlink(tmpl);
    }
    snprintf(input_path, sizeof input_path, "/proc/self/fd/%d", input_fd);
}

const char *fuzz_file(const void *data, size_t size)
{
    if (input_fd < 0)
        open_input();
    if (ftruncate(input_fd, 0))
        fuzz_fail("input file", strerror(errno));
    const char *p = data;
    for (size_t done = 0; done < size;) {
        ssize_t n = pwrite(input_fd, p + done, size - done, (off_t)done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            fuzz_fail("input file", n < 0 ? strerror(errno) : "short write");
        done += (size_t)n;
    }
    return input_path;
}

void fuzz_setup(void)
{
    if (setenv("MARIE_PATH", MARIE_SOURCE_DIR "/worlds:" MARIE_SOURCE_DIR "/tests/fixtures", 1))
        fuzz_fail("MARIE_PATH", strerror(errno));
}

void fuzz_check(int rc, const char *err, const char *what)
{
    static int verbose = -1;
    if (verbose < 0)
        verbose = getenv("MARIE_FUZZ_VERBOSE") != NULL;
    if (verbose)
        fprintf(stderr, "%s: %s\n", what, rc ? err : "accepted");
    if (rc != 0 && rc != -1) {
        char msg[64];
        snprintf(msg, sizeof msg, "returned %d (0 or -1 expected)", rc);
        fuzz_fail(what, msg);
    }
    if (rc && !err[0])
        fuzz_fail(what, "failed with an empty message");
}
