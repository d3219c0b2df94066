/*
 * fuzz_priv.h - what the fuzz targets of tests/fuzz share (docs/fuzzing.md).
 *
 * Each target is one file, fuzz_TARGET.c, defining libFuzzer's two entry
 * points. It is linked twice: with libFuzzer's main in the clang tree
 * (MARIE_FUZZ=ON), and with replay.c in every build, which feeds it the
 * seed corpus and the regression inputs, so that those also run under gcc
 * and its AddressSanitizer build.
 */
#ifndef MARIE_FUZZ_PRIV_H
#define MARIE_FUZZ_PRIV_H

#include <stddef.h>
#include <stdint.h>

/* libFuzzer's entry points: once at start, then once per input. */
int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/*
 * The path of a file holding exactly these bytes, for the loaders, which
 * take paths: /proc/self/fd/N of one memfd (or of an unlinked temporary
 * file), rewritten at every call. Aborts on failure.
 */
const char *fuzz_file(const void *data, size_t size);

/*
 * Robot types are looked for as the test suites find them: MARIE_PATH is
 * set to the source tree's worlds/ and tests/fixtures/ (worlds/robots/ and
 * tests/fixtures/robots/ hold the types).
 */
void fuzz_setup(void);

/*
 * The loaders' contract: 0, or -1 with a message. Aborts (a crash for
 * libFuzzer) on any other status, or on a failure that left err empty.
 * With MARIE_FUZZ_VERBOSE set, prints each result to stderr.
 */
void fuzz_check(int rc, const char *err, const char *what);

/* Aborts with a message: a broken invariant is a crash for libFuzzer. */
void fuzz_fail(const char *what, const char *msg);

#endif
