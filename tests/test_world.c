/*
 * test_world.c - the world database: the YAML loader's errors (each with the
 * file, line and column of the offending node and the field's name), the
 * example worlds, robot types and their lookup, defaults.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "world.h"

#define DEG (M_PI / 180.0)
#define FIXTURES MARIE_SOURCE_DIR "/tests/fixtures/"
#define WORLDS MARIE_SOURCE_DIR "/worlds/"

/* |a - b| <= tol, printing both values when not. */
#define assert_near(a, b, tol)                                                          \
    do {                                                                                \
        double a_ = (a), b_ = (b);                                                      \
        if (!(fabs(a_ - b_) <= (tol)))                                                  \
            fail_msg("%s = %.17g, expected %.17g (tolerance %g)", #a, a_, b_, (double)(tol)); \
    } while (0)

/* Field by field: padding bytes of copied structs are unspecified. */
static void assert_motor_equal(const world_motor_def *a, const world_motor_def *b)
{
    assert_near(a->resistance, b->resistance, 0.0);
    assert_near(a->inductance, b->inductance, 0.0);
    assert_near(a->torque_constant, b->torque_constant, 0.0);
    assert_near(a->emf_constant, b->emf_constant, 0.0);
    assert_near(a->rotor_inertia, b->rotor_inertia, 0.0);
    assert_near(a->gear_ratio, b->gear_ratio, 0.0);
    assert_near(a->gear_efficiency, b->gear_efficiency, 0.0);
    assert_near(a->supply_voltage, b->supply_voltage, 0.0);
    assert_near(a->static_friction, b->static_friction, 0.0);
    assert_near(a->kinetic_friction, b->kinetic_friction, 0.0);
    assert_near(a->viscous_friction, b->viscous_friction, 0.0);
    assert_int_equal(a->encoder_ticks, b->encoder_ticks);
}

static void assert_pid_equal(const world_pid_def *a, const world_pid_def *b)
{
    assert_int_equal(a->kp, b->kp);
    assert_int_equal(a->ki, b->ki);
    assert_int_equal(a->kd, b->kd);
    assert_int_equal(a->il, b->il);
    assert_int_equal(a->ds, b->ds);
}

/*
 * Loads a malformed fixture and checks that the message starts with
 * "PATH:LINE:COL: " (col 0: any column) and names the given words.
 */
static void expect_error(const char *name, int line, int col, const char *word1,
                         const char *word2)
{
    char path[1024], err[2048] = "", prefix[1100];
    snprintf(path, sizeof path, FIXTURES "%s", name);
    world_db w;
    world_db before;
    memset(&w, 0x5a, sizeof w);
    memcpy(&before, &w, sizeof w);
    int rc = world_load(path, &w, err, sizeof err);
    print_message("%s -> %s\n", name, err);
    assert_int_equal(rc, -1);
    /* A failed load leaves the output untouched. */
    assert_memory_equal(&w, &before, sizeof w);
    if (col > 0)
        snprintf(prefix, sizeof prefix, "%s:%d:%d: ", path, line, col);
    else
        snprintf(prefix, sizeof prefix, "%s:%d:", path, line);
    assert_true(strncmp(err, prefix, strlen(prefix)) == 0);
    if (word1)
        assert_non_null(strstr(err, word1));
    if (word2)
        assert_non_null(strstr(err, word2));
}

static void test_unknown_key(void **state)
{
    (void)state;
    expect_error("world_unknown_key.yaml", 12, 5, "unknown key 'heigth'", "obstacle");
}

static void test_wrong_type(void **state)
{
    (void)state;
    expect_error("world_wrong_type.yaml", 10, 8, "'z'", "list of 2 numbers");
    expect_error("world_quoted_number.yaml", 3, 46, "'friction'", "quoted");
    /* Refused, not misread: found by fuzz_world (docs/fuzzing.md). */
    expect_error("world_quote_pairs.yaml", 3, 8, "two escaped quotes", "double quotes");
    expect_error("world_quoted_cr.yaml", 3, 9, "cannot read this string", "double quotes");
}

static void test_missing_field(void **state)
{
    (void)state;
    /* The obstacle's mapping starts at its first key. */
    expect_error("world_missing_field.yaml", 8, 5, "missing required field 'z'", "'box'");
    expect_error("world_missing_color.yaml", 3, 10, "'color'", "stone");
}

static void test_polygons(void **state)
{
    (void)state;
    expect_error("world_polygon_short.yaml", 9, 14, "'polygon'", "at least 3");
    expect_error("world_polygon_selfx.yaml", 9, 14, "'polygon'", "not a simple polygon");
}

static void test_bottom_top(void **state)
{
    (void)state;
    expect_error("world_bottom_top.yaml", 10, 8, "'z'", "below");
}

static void test_reflectivity_range(void **state)
{
    (void)state;
    expect_error("world_reflectivity.yaml", 5, 25, "'light_reflectivity'", "at most 1");
}

static void test_non_finite(void **state)
{
    (void)state;
    expect_error("world_nan.yaml", 10, 12, "'z'", "finite");
    /* The fourth vertex's y: "    polygon: [[1, 1], [2, 1], [2, 2], [1, " is 42 chars. */
    expect_error("world_inf.yaml", 9, 43, "'polygon'", "finite");
    expect_error("world_huge.yaml", 10, 12, "'z'", "1e999");
}

static void test_unknown_names(void **state)
{
    (void)state;
    expect_error("world_unknown_material.yaml", 11, 15, "unknown material 'rock'", NULL);
    expect_error("world_unknown_type.yaml", 14, 11, "unknown robot type 'tank'",
                 "robots/tank.yaml");
}

static void test_duplicates(void **state)
{
    (void)state;
    expect_error("world_duplicate_name.yaml", 12, 11, "duplicate obstacle name 'box'",
                 "line 8");
    expect_error("world_duplicate_robot.yaml", 16, 11, "duplicate robot name 'cart'",
                 "line 13");
}

static void test_robot_in_obstacle(void **state)
{
    (void)state;
    /* Turned by 180 degrees, the cart at x 2.5 spans x 1.7..2.7: into the box (x 1..2). */
    expect_error("world_robot_in_obstacle.yaml", 15, 11, "robot 'cart'", "obstacle 'box'");

    /* Facing +x it spans 2.3..3.3, clear; a shelf above its 0.5 m top is no obstacle. */
    char err[1024];
    world_db w;
    assert_int_equal(world_load(FIXTURES "world_robot_clear.yaml", &w, err, sizeof err), 0);
    assert_int_equal(w.nrobots, 2);
    assert_int_equal(w.nobstacles, 2);
    world_free(&w);
}

static void test_syntax_error(void **state)
{
    (void)state;
    /* The missing ']' is found at "material" (6:3), where the list cannot go
       on; the note names where it opened. (This test expected line 7 of the
       6-line file: the loader added one to libfyaml's positions, which count
       from 1 already.) */
    expect_error("world_syntax.yaml", 6, 3, "line 5, column 11", "wrongly indented");
}

/* --- the input gate, positions, limits, large inputs ------------------------------ */

/* A folder of its own for files a test writes (NUL bytes, bad UTF-8). */
static void temp_dir(char *dir, size_t len, const char *name)
{
    snprintf(dir, len, "%s/tests/world_out_%s", MARIE_BINARY_DIR, name);
    char cmd[2200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s/robots'", dir, dir);
    assert_int_equal(system(cmd), 0);
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* Loads path as a world: -1 with a message starting "path:LINE:COL: " and holding word. */
static void expect_load_error(const char *path, int line, int col, const char *word)
{
    char err[4096] = "", prefix[2200];
    world_db w;
    int rc = world_load(path, &w, err, sizeof err);
    print_message("-> %s\n", err);
    assert_int_equal(rc, -1);
    snprintf(prefix, sizeof prefix, "%s:%d:%d: ", path, line, col);
    if (strncmp(err, prefix, strlen(prefix)))
        fail_msg("expected '%s...', got '%s'", prefix, err);
    if (word && !strstr(err, word))
        fail_msg("expected '%s' in '%s'", word, err);
}

/* Writes n bytes as DIR/NAME and loads it as a world expecting the error. */
static void expect_bytes_error(const char *dir, const char *name, const char *data, size_t n,
                               int line, int col, const char *word)
{
    char path[2200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    write_bytes(path, data, n);
    expect_load_error(path, line, col, word);
}

#define BYTES(s) s, sizeof s - 1

static void test_input_gate(void **state)
{
    (void)state;
    /* A hang (a FIFO, libfyaml's loop on '%' and a bad byte) fails the suite. */
    alarm(60);
    char dir[2048], path[2200];
    temp_dir(dir, sizeof dir, "gate");
    /* The NUL byte once ended the document: 'bogus' after it was never read. */
    expect_bytes_error(dir, "nul.yaml", BYTES("materials:\n  c: {color: [1,1,1]}\nfloor: {extent: "
                       "[[0,0],[9,9]], material: c}\n\0\nbogus: 1\n"), 4, 1, "NUL byte");
    expect_bytes_error(dir, "nul_script.yaml", BYTES("duration: 1\0\nscript: []\n"), 1, 12,
                       "NUL byte");
    /* libfyaml looped for ever on these. */
    expect_bytes_error(dir, "pct_ff.yaml", BYTES("%\xff"), 1, 2, "byte 0xff is not valid UTF-8");
    expect_bytes_error(dir, "pct_80.yaml", BYTES("%\x80"), 1, 2, "byte 0x80 is not valid UTF-8");
    expect_bytes_error(dir, "pct_cut.yaml", BYTES("%\xe2\x80"), 1, 2, "cut short");
    expect_bytes_error(dir, "pct_surrogate.yaml", BYTES("%\xed\xa0\x80"), 1, 2, "surrogate");
    expect_bytes_error(dir, "pct_overlong.yaml", BYTES("%\xc0\x80"), 1, 2, "overlong");
    /* A byte 0x80..0xff at the start of a token ended the document too. */
    expect_bytes_error(dir, "token.yaml", BYTES("materials:\n  c: {color: [1,1,1]}\n\xe9" "floor: 1\n"),
                       3, 1, "byte 0xe9");
    /* Columns count characters, as libfyaml's do: 'é' is one. */
    expect_bytes_error(dir, "after_utf8.yaml", BYTES("name: \xc3\xa9t\xe9\n"), 1, 9, "byte 0xe9");
    expect_bytes_error(dir, "control.yaml", BYTES("name: a\x07" "b\n"), 1, 8, "U+0007");
    expect_bytes_error(dir, "c1.yaml", BYTES("name: a\xc2\x9b" "b\n"), 1, 8, "U+009B");
    expect_bytes_error(dir, "utf16.yaml", BYTES("\xff\xfen\0a\0"), 1, 1, "UTF-16");
    expect_bytes_error(dir, "utf16le.yaml", BYTES("n\0a\0m\0e\0"), 1, 2, "NUL byte");
    expect_bytes_error(dir, "empty.yaml", "", 0, 1, 1, "the world file is empty");
    /* Not regular files: refused before a byte is read, none blocks. */
    expect_load_error(dir, 1, 1, "it is a folder");
    snprintf(path, sizeof path, "%s/fifo.yaml", dir);
    assert_int_equal(mkfifo(path, 0600), 0);
    expect_load_error(path, 1, 1, "it is a FIFO");
    expect_load_error("/dev/zero", 1, 1, "it is a character device");
    expect_load_error("/dev/urandom", 1, 1, "it is a character device");
    /* The size limit: 16 MiB unless MARIE_MAX_INPUT_BYTES says otherwise. */
    snprintf(path, sizeof path, "%s/big.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "# %0*d\n", 200, 0);
    fclose(f);
    assert_int_equal(setenv("MARIE_MAX_INPUT_BYTES", "100", 1), 0);
    expect_load_error(path, 1, 1, "larger than the input limit of 100 bytes");
    assert_int_equal(setenv("MARIE_MAX_INPUT_BYTES", "lots", 1), 0);
    expect_load_error(path, 1, 1, "MARIE_MAX_INPUT_BYTES='lots'");
    assert_int_equal(unsetenv("MARIE_MAX_INPUT_BYTES"), 0);
    expect_load_error(path, 1, 1, "the world file is empty");
    /* A robot type that is not a regular file: its own message, then who wanted it. */
    char world[2200], fifo[2200];
    snprintf(fifo, sizeof fifo, "%s/robots/pipe.yaml", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    snprintf(world, sizeof world, "%s/pipe_world.yaml", dir);
    f = fopen(world, "w");
    assert_non_null(f);
    fputs("materials: {c: {color: [1, 1, 1]}}\nfloor: {extent: [[-5, -5], [5, 5]], material: c}\n"
          "robots:\n  - {name: cart, type: pipe, pose: [0, 0, 0]}\n", f);
    fclose(f);
    expect_load_error(fifo, 1, 1, "it is a FIFO");
    char err[4096];
    world_db w;
    assert_int_equal(world_load(world, &w, err, sizeof err), -1);
    print_message("-> %s\n", err);
    assert_non_null(strstr(err, "robots/pipe.yaml:1:1: cannot read the file: it is a FIFO"));
    assert_non_null(strstr(err, "pipe_world.yaml:4:24)"));
    alarm(0);
}

static void test_syntax_positions(void **state)
{
    (void)state;
    alarm(60);
    char dir[2048];
    temp_dir(dir, sizeof dir, "syntax");
    /* Once reported at 3:5, a line and a column late. */
    expect_bytes_error(dir, "at.yaml", BYTES("x: 1\ny: @z\n"), 2, 4,
                       "plain scalar cannot start with '@'");
    /* Once "invalid YAML" alone: libfyaml gives no position, the scanner's stop does. */
    expect_bytes_error(dir, "fold.yaml", BYTES("a: >0\n"), 1, 4, "indentation indicator 0");
    expect_bytes_error(dir, "tab.yaml", BYTES("a:\n\t- 1\n"), 2, 1, "tab");
    expect_bytes_error(dir, "quote.yaml", BYTES("a: \"x\n"), 1, 5, "without closing quote");
    expect_bytes_error(dir, "second.yaml", BYTES("a: 1\n...\nb\n"), 3, 1, "only one YAML document");
    expect_bytes_error(dir, "crlf.yaml", BYTES("x: 1\r\ny: @z\r\n"), 2, 4, "'@'");
    /* A directive libfyaml does not know is a warning, and the file empty. */
    expect_bytes_error(dir, "directive.yaml", BYTES("%FOO\n"), 1, 1, "empty");
    /* What would make libfyaml read far ahead or keep much in memory: a
       flow collection nested deeper than the tree takes, a line of a flow
       list with more than 2^18 entries. */
    char *deep = malloc(200);
    assert_non_null(deep);
    for (int i = 0; i < 100; i++)
        memcpy(deep + 2 * i, "[\n", 2);
    expect_bytes_error(dir, "deep.yaml", deep, 200, 65, 1, "nesting too deep");
    free(deep);
    size_t wide_n = 2 + 2 * (size_t)(1 << 18) + 4;
    char *wide = malloc(wide_n);
    assert_non_null(wide);
    memcpy(wide, "a: [", 4);
    for (size_t i = 0; i < (size_t)(1 << 18); i++)
        memcpy(wide + 4 + 2 * i, "0,", 2);
    wide[wide_n - 2] = ']';
    wide[wide_n - 1] = '\n';
    expect_bytes_error(dir, "wide.yaml", wide, wide_n, 1, 4 + 2 * (1 << 18),
                       "more than 262144 commas and opening brackets on one line");
    free(wide);
    /* Aliases share their nodes; what they repeat is bounded all the same. */
    char *bomb = malloc(1 << 16);
    assert_non_null(bomb);
    int n = snprintf(bomb, 1 << 16, "a: &a [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n");
    for (int i = 1; i <= 8; i++)
        n += snprintf(bomb + n, (size_t)(1 << 16) - (size_t)n, "%c: &%c [*%c, *%c, *%c, *%c, *%c, "
                      "*%c, *%c, *%c, *%c, *%c]\n", 'a' + i, 'a' + i, 'a' + i - 1, 'a' + i - 1,
                      'a' + i - 1, 'a' + i - 1, 'a' + i - 1, 'a' + i - 1, 'a' + i - 1,
                      'a' + i - 1, 'a' + i - 1, 'a' + i - 1);
        /* 1.2 million repeated by the lines of b to f, 1.1 million more by each *f:
       the third on line g goes past 2^22. */
    expect_bytes_error(dir, "bomb.yaml", bomb, (size_t)n, 7, 16, "aliases repeat more than");
    free(bomb);
    alarm(0);
}

/* The quadratic checks once were: 15 s for 100 000 keys, 5 s for 40 000 vertices. */
static void test_large_inputs(void **state)
{
    (void)state;
    alarm(120);
    char dir[2048], path[2200];
    temp_dir(dir, sizeof dir, "large");
    const int keys = 100000;
    size_t cap = (size_t)keys * 40 + 4096, n = 0;
    char *text = malloc(cap);
    assert_non_null(text);
    n += (size_t)snprintf(text + n, cap - n, "materials:\n");
    for (int i = 0; i < keys; i++)
        n += (size_t)snprintf(text + n, cap - n, "  m%d: {color: [1, 1, 1]}\n", i);
    n += (size_t)snprintf(text + n, cap - n, "  m77777: {color: [0, 0, 0]}\n");
    snprintf(path, sizeof path, "%s/keys.yaml", dir);
    clock_t t0 = clock();
    expect_bytes_error(dir, "keys.yaml", text, n, keys + 2, 3,
                       "duplicate key 'm77777' (first given at line 77779)");
    double keys_s = (double)(clock() - t0) / CLOCKS_PER_SEC;

    /* A circle of 40 000 vertices, simple; then the same with two vertices swapped. */
    const int nv = 40000;
    cap = (size_t)nv * 48 + 4096;
    text = realloc(text, cap);
    assert_non_null(text);
    for (int bad = 0; bad < 2; bad++) {
        n = (size_t)snprintf(text, cap, "materials: {c: {color: [1, 1, 1]}}\n"
                             "floor: {extent: [[-20, -20], [20, 20]], material: c}\n"
                             "obstacles:\n  - {name: ring, z: [0, 1], material: c, polygon: [");
        for (int i = 0; i < nv; i++) {
            int k = bad && i == 100 ? 200 : bad && i == 200 ? 100 : i;
            n += (size_t)snprintf(text + n, cap - n, "%s[%.9f, %.9f]", i ? ", " : "",
                                  5 * cos(2 * M_PI * k / nv), 5 * sin(2 * M_PI * k / nv));
        }
        n += (size_t)snprintf(text + n, cap - n, "]}\n");
        snprintf(path, sizeof path, "%s/ring%d.yaml", dir, bad);
        write_bytes(path, text, n);
        t0 = clock();
        char err[2048];
        world_db w;
        if (bad) {
            expect_load_error(path, 4, 51, "not a simple polygon");
        } else {
            if (world_load(path, &w, err, sizeof err))
                fail_msg("%s", err);
            assert_int_equal(w.obstacles[0].shape.n, nv);
            world_mesh m;
            assert_int_equal(world_mesh_world(&w, &m, err, sizeof err), 0);
            assert_int_equal(m.ntris, 2 * nv + 2 * (nv - 2));
            world_mesh_free(&m);
            world_free(&w);
        }
        print_message("40 000 vertices (%s): %.3f s\n", bad ? "crossed" : "simple",
                      (double)(clock() - t0) / CLOCKS_PER_SEC);
    }
    print_message("100 000 keys: %.3f s\n", keys_s);
    free(text);
    alarm(0);
}

/* The brute-force rule the sweep must agree with: every pair of non-adjacent edges. */
static double orient3(world_vec2 a, world_vec2 b, world_vec2 c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

static bool within(world_vec2 a, world_vec2 b, world_vec2 c)
{
    return fmin(a.x, b.x) <= c.x && c.x <= fmax(a.x, b.x) && fmin(a.y, b.y) <= c.y &&
           c.y <= fmax(a.y, b.y);
}

static bool brute_meet(world_vec2 a, world_vec2 b, world_vec2 c, world_vec2 d)
{
    double d1 = orient3(c, d, a), d2 = orient3(c, d, b), d3 = orient3(a, b, c),
           d4 = orient3(a, b, d);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
        return true;
    return (d1 == 0 && within(c, d, a)) || (d2 == 0 && within(c, d, b)) ||
           (d3 == 0 && within(a, b, c)) || (d4 == 0 && within(a, b, d));
}

static bool brute_self_intersects(const world_vec2 *v, int n)
{
    for (int i = 0; i < n; i++) {
        world_vec2 a = v[i], b = v[(i + 1) % n], c = v[(i + 2) % n];
        if (a.x == b.x && a.y == b.y)
            return true;
        if (orient3(a, b, c) == 0 && (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y) < 0)
            return true;
        for (int j = i + 2; j < n; j++)
            if (!(i == 0 && j == n - 1) && brute_meet(a, b, v[j], v[(j + 1) % n]))
                return true;
    }
    return false;
}

static uint32_t xorshift(uint32_t *x)
{
    *x ^= *x << 13;
    *x ^= *x >> 17;
    *x ^= *x << 5;
    return *x;
}

static void test_sweep_matches_pairs(void **state)
{
    (void)state;
    /* Random polygons above the pairwise size (64): on a small integer grid,
       so that collinear, touching and repeated vertices are common, and
       star-shaped ones (mostly simple), some with a vertex repeated or moved. */
    world_vec2 v[160];
    uint32_t x = 12345;
#define NEXT() xorshift(&x)
    int simple = 0, crossed = 0;
    for (int it = 0; it < 20000; it++) {
        int n = 65 + (int)(NEXT() % 90), mode = (int)(NEXT() % 3);
        for (int i = 0; i < n; i++) {
            if (mode == 0) {
                v[i] = (world_vec2){(double)(NEXT() % 12), (double)(NEXT() % 12)};
            } else {
                double a = 2 * M_PI * i / n, r = 3 + (double)(NEXT() % 700) / 100.0;
                v[i] = (world_vec2){round(r * cos(a) * (mode == 1 ? 1 : 100)) / (mode == 1 ? 1 : 100),
                                    round(r * sin(a) * (mode == 1 ? 1 : 100)) / (mode == 1 ? 1 : 100)};
            }
        }
        if (NEXT() % 5 == 0)
            v[NEXT() % (uint32_t)n] = v[NEXT() % (uint32_t)n];
        if (NEXT() % 5 == 0) {
            int k = (int)(NEXT() % (uint32_t)n);
            v[k].x = v[(k + 1) % n].x;
        }
        bool want = brute_self_intersects(v, n), got = world_polygon_self_intersects(v, n);
        if (want != got)
            fail_msg("case %d (n %d, mode %d): pairwise says %d, the sweep %d", it, n, mode, want,
                     got);
        simple += !want;
        crossed += want;
    }
#undef NEXT
    print_message("%d simple, %d self-intersecting: all agree\n", simple, crossed);
    assert_true(simple > 1000 && crossed > 1000);
}

/* Writes DIR/robots/x.yaml and loads it, expecting "FILE:LINE:COL: " and word. */
static void expect_type_text(const char *dir, const char *text, int line, int col,
                             const char *word)
{
    char path[2200], err[4096] = "", prefix[2300];
    snprintf(path, sizeof path, "%s/robots/x.yaml", dir);
    write_bytes(path, text, strlen(text));
    world_robot_type t;
    int rc = world_robot_type_load(path, &t, err, sizeof err);
    print_message("%s-> %s\n", text, err);
    if (rc == 0)
        world_robot_type_free(&t);
    assert_int_equal(rc, -1);
    snprintf(prefix, sizeof prefix, "%s:%d:%d: ", path, line, col);
    if (strncmp(err, prefix, strlen(prefix)) || !strstr(err, word))
        fail_msg("expected '%s...%s', got '%s'", prefix, word, err);
}

static void test_limits(void **state)
{
    (void)state;
    char dir[2048];
    temp_dir(dir, sizeof dir, "limits");
    /* What `marie run` refused without a location, or aborted on. */
    expect_type_text(dir, "model: {control_rate: 1e12}\n", 1, 23,
                     "'control_rate' must be at least 1 and at most 10000, got 1e12");
    expect_type_text(dir, "model: {control_rate: 2500}\n", 1, 23,
                     "at most half the PMC's servo rate, clock / 4096 = 1953.12 Hz");
    expect_type_text(dir, "pmc: {clock: 2e7}\n", 1, 14, "'clock' must be at least 1e+06 and "
                     "at most 8e+06, got 2e7");
    expect_type_text(dir, "pmc: {clock: 5e5}\n", 1, 14, "'clock'");
    expect_type_text(dir, "chassis: {rear_wheel_radius: 1e6}\n", 1, 30,
                     "'rear_wheel_radius' must be at least 0.01 and at most 1, got 1e6");
    expect_type_text(dir, "chassis: {com: [1e6, 0]}\n", 1, 17,
                     "'com' x must be from -100 to 100, got 1e6");
    expect_type_text(dir, "chassis: {com: [0.9, 0]}\n", 1, 16, "must lie over the wheels");
    expect_type_text(dir, "chassis: {mass: 1e160}\n", 1, 17,
                     "'mass' must be at least 0.1 and at most 1000, got 1e160");
    expect_type_text(dir, "chassis: {mass: 1e-300}\n", 1, 17, "got 1e-300");
    expect_type_text(dir, "chassis: {rear_wheel_mass: 1e-300}\n", 1, 28, "'rear_wheel_mass'");
    expect_type_text(dir, "chassis: {com_height: 0}\n", 1, 23, "'com_height' must be above 0");
    expect_type_text(dir, "chassis: {max_steer_angle: 88}\n", 1, 28, "at most 85");
    expect_type_text(dir, "chassis: {steer_arm_length: 0.3, steer_arm_angle: 60}\n", 1, 29,
                     "no room for a tie rod");
    expect_type_text(dir, "pmc: {position_error_limit: 40000}\n", 1, 29, "from 1 to 32767");
    expect_type_text(dir, "model: {steer_encoder_ticks: 10000000}\n", 1, 30,
                     "more than the PMC's velocity register holds");
    expect_type_text(dir, "sensors: [{name: s, type: ideal, pose: [1e20, 0, 0.3, 0]}]\n", 1, 41,
                     "'pose' x must be from -100 to 100, got 1e20");
    expect_type_text(dir, "sensors: [{name: s, type: ideal, rate: 1e10}]\n", 1, 40,
                     "'rate' must be at least 0.001 and at most 100000, got 1e10");
    expect_type_text(dir, "sensors: [{name: s, type: ideal, rate: 1e-11}]\n", 1, 40, "got 1e-11");
    expect_type_text(dir, "sensors: [{name: s, type: sonar, speed_of_sound: 1e-300}]\n", 1, 50,
                     "'speed_of_sound'");
    expect_type_text(dir, "shape: [[0, 0], [1e300, 0], [0, 1]]\n", 1, 18,
                     "'shape' x must be from -100 to 100, got 1e300");
    /* A coordinate of 1e300 once gave a line without a column. */
    char path[2200];
    snprintf(path, sizeof path, "%s/far.yaml", dir);
    const char *far = "materials: {c: {color: [1, 1, 1]}}\nfloor: {extent: [[0, 0], [10, 10]], "
                      "material: c}\nobstacles:\n  - {name: o, z: [0, 1], material: c, polygon: "
                      "[[1, 1], [1e300, 1], [1, 2]]}\n";
    write_bytes(path, far, strlen(far));
    expect_load_error(path, 4, 58, "'polygon' x must be from -10000 to 10000, got 1e300");
}

static void test_robot_type_error(void **state)
{
    (void)state;
    char err[2048];
    world_db w;
    assert_int_equal(world_load(FIXTURES "world_bad_type.yaml", &w, err, sizeof err), -1);
    print_message("%s\n", err);
    /* The location is in the type file; the note says which robot wanted it. */
    const char *expect = FIXTURES "robots/world_bad_sensor.yaml:7:11: ";
    assert_true(strncmp(err, expect, strlen(expect)) == 0);
    assert_non_null(strstr(err, "radar"));
    assert_non_null(strstr(err, "world_bad_type.yaml:9:11"));
}

static void test_missing_file(void **state)
{
    (void)state;
    char err[1024];
    world_db w;
    assert_int_equal(world_load(FIXTURES "world_no_such_file.yaml", &w, err, sizeof err), -1);
    assert_non_null(strstr(err, "world_no_such_file.yaml"));
    assert_non_null(strstr(err, "cannot read"));
}

/* Loads a robot-type fixture expecting "PATH:LINE:COL: " and a word. */
static void expect_type_error(const char *name, int line, int col, const char *word)
{
    char path[1024], err[2048] = "", prefix[1100];
    snprintf(path, sizeof path, FIXTURES "robots/%s", name);
    world_robot_type t;
    assert_int_equal(world_robot_type_load(path, &t, err, sizeof err), -1);
    print_message("%s -> %s\n", name, err);
    snprintf(prefix, sizeof prefix, "%s:%d:%d: ", path, line, col);
    assert_true(strncmp(err, prefix, strlen(prefix)) == 0);
    assert_non_null(strstr(err, word));
}

static void test_robot_type_checks(void **state)
{
    (void)state;
    expect_type_error("world_bad_friction.yaml", 3, 3, "kinetic_friction");
    expect_type_error("world_bad_ring.yaml", 2, 13, "'centre'");
    expect_type_error("world_bad_sensor.yaml", 7, 11, "radar");
}

static void test_minimal_world(void **state)
{
    (void)state;
    char err[1024];
    world_db w;
    /* Empty optional lists ("obstacles:" and "robots: ~") are simply empty. */
    assert_int_equal(world_load(FIXTURES "world_minimal.yaml", &w, err, sizeof err), 0);
    assert_string_equal(w.name, "world_minimal");
    assert_int_equal(w.nobstacles, 0);
    assert_int_equal(w.nrobots, 0);
    assert_int_equal(w.ntypes, 0);
    /* Material defaults where the file gives only a colour. */
    assert_near(w.materials[0].sound_reflectivity, 0.9, 0.0);
    assert_near(w.materials[0].sound_roughness, 0.1, 0.0);
    assert_near(w.materials[0].light_reflectivity, 0.5, 0.0);
    assert_near(w.materials[0].friction, 0.8, 0.0);
    world_mesh m;
    assert_int_equal(world_mesh_world(&w, &m, err, sizeof err), 0);
    assert_int_equal(m.ntris, 0);
    world_mesh_free(&m);
    world_free(&w);
}

/* Every polygon of the world is stored counter-clockwise. */
static void assert_all_ccw(const world_db *w)
{
    for (int i = 0; i < w->nobstacles; i++)
        assert_true(world_polygon_area(w->obstacles[i].shape.v, w->obstacles[i].shape.n) > 0.0);
    for (int i = 0; i < w->floor.nregions; i++)
        assert_true(world_polygon_area(w->floor.regions[i].shape.v, w->floor.regions[i].shape.n) >
                    0.0);
    for (int i = 0; i < w->ntypes; i++)
        assert_true(world_polygon_area(w->types[i].shape.v, w->types[i].shape.n) > 0.0);
}

static void test_hall(void **state)
{
    (void)state;
    char err[1024];
    world_db w;
    assert_int_equal(world_load(WORLDS "hall.yaml", &w, err, sizeof err), 0);
    assert_string_equal(w.name, "hall");
    assert_int_equal(w.nmaterials, 7);
    assert_int_equal(w.nobstacles, 21);
    assert_int_equal(w.ntypes, 1);
    assert_int_equal(w.nrobots, 2);
    assert_int_equal(w.floor.nregions, 1);
    assert_false(w.floor.grid.enabled);
    assert_all_ccw(&w);

    /* The 30 m x 20 m floor. */
    assert_near(w.floor.max.x - w.floor.min.x, 30.0, 0.0);
    assert_near(w.floor.max.y - w.floor.min.y, 20.0, 0.0);

    /* The glass wall barely returns laser light. */
    int glass = world_find_material(&w, "glass");
    assert_true(glass >= 0);
    assert_near(w.materials[glass].light_reflectivity, 0.05, 0.0);
    assert_true(w.materials[glass].color[2] > 0.0f);
    assert_int_equal(world_find_material(&w, "unobtainium"), -1);

    /* Pillar 1 is 0.5 m square from 0 to 3 m; the table top floats at 0.70..0.75. */
    const world_obstacle *p = &w.obstacles[4];
    assert_string_equal(p->name, "pillar1");
    assert_near(world_polygon_area(p->shape.v, p->shape.n), 0.25, 1e-12);
    assert_near(p->z_top, 3.0, 0.0);
    const world_obstacle *top = NULL;
    for (int i = 0; i < w.nobstacles; i++)
        if (!strcmp(w.obstacles[i].name, "table_top"))
            top = &w.obstacles[i];
    assert_non_null(top);
    assert_near(top->z_bottom, 0.70, 0.0);
    assert_near(top->z_top, 0.75, 0.0);

    /* The L-shaped press: area 3 x 1 + 1 x 2 = 5 m^2. */
    const world_obstacle *press = &w.obstacles[11];
    assert_string_equal(press->name, "press");
    assert_int_equal(press->shape.n, 6);
    assert_near(world_polygon_area(press->shape.v, press->shape.n), 5.0, 1e-12);

    /* Degrees in the file, radians in memory. */
    int c2 = world_find_robot(&w, "cart2");
    assert_int_equal(c2, 1);
    assert_near(w.robots[c2].yaw, M_PI / 2.0, 1e-15);
    assert_near(w.robots[c2].x, -6.0, 0.0);
    assert_int_equal(world_find_robot(&w, "cart3"), -1);

    /* Oil under (-0.5, -5); plain floor elsewhere. */
    int oil = world_find_material(&w, "oil");
    assert_int_equal(world_floor_material_at(&w, -0.5, -5.0), oil);
    assert_near(w.materials[oil].friction, 0.2, 0.0);
    assert_int_equal(world_floor_material_at(&w, 5.0, 5.0), world_find_material(&w, "floor"));

    /* Both carts share the one marie type with its 32 sensors. */
    const world_robot_type *t = &w.types[w.robots[0].type];
    assert_int_equal(w.robots[0].type, w.robots[1].type);
    assert_string_equal(t->name, "marie");
    assert_int_equal(world_find_type(&w, "marie"), 0);
    assert_int_equal(t->nsensors, 32);
    world_free(&w);
    assert_int_equal(w.nobstacles, 0);
    world_free(&w); /* safe twice */
}

static void test_other_worlds(void **state)
{
    (void)state;
    char err[1024];
    world_db w;
    assert_int_equal(world_load(WORLDS "corridor.yaml", &w, err, sizeof err), 0);
    assert_int_equal(w.nrobots, 1);
    assert_all_ccw(&w);
    world_free(&w);

    assert_int_equal(world_load(WORLDS "gridfloor.yaml", &w, err, sizeof err), 0);
    assert_true(w.floor.grid.enabled);
    assert_near(w.floor.grid.spacing, 1.0, 0.0);
    assert_near(w.floor.grid.line_width, 0.02, 0.0);
    assert_int_equal(w.floor.ntransponders, 9);
    assert_int_equal(w.floor.transponders[4].id, 5);
    assert_near(w.floor.transponders[2].p.x, 3.0, 0.0);
    assert_near(w.floor.transponders[2].p.y, -3.0, 0.0);
    assert_near(w.robots[0].yaw, M_PI / 4.0, 1e-15);
    for (int i = 0; i < w.nmaterials; i++)
        for (int k = 0; k < 3; k++)
            assert_true(w.materials[i].color[k] >= 0.0f && w.materials[i].color[k] <= 1.0f);
    world_free(&w);
}

static void test_lookup_and_ccw(void **state)
{
    (void)state;
    char err[1024];
    world_db w;
    assert_int_equal(world_load(FIXTURES "world_lookup.yaml", &w, err, sizeof err), 0);
    /* "marie" is not beside the fixture: it comes from the project's worlds/robots. */
    char real[PATH_MAX];
    assert_non_null(realpath(WORLDS "robots/marie.yaml", real));
    assert_int_equal(w.ntypes, 2);
    assert_string_equal(w.types[w.robots[0].type].path, real);
    /* "world_tiny" by name and by relative path is one type, found beside the world. */
    assert_non_null(realpath(FIXTURES "robots/world_tiny.yaml", real));
    assert_int_equal(w.robots[1].type, w.robots[2].type);
    assert_string_equal(w.types[w.robots[1].type].path, real);
    assert_string_equal(w.types[w.robots[1].type].name, "tiny");
    assert_near(w.robots[1].yaw, -M_PI / 4.0, 1e-15);
    assert_near(w.floor.grid.orientation, 30.0 * DEG, 1e-15);

    /* The clockwise rectangle (10,10) (10,12) (13,12) (13,10) is stored reversed. */
    const world_polygon *s = &w.obstacles[0].shape;
    assert_near(world_polygon_area(s->v, s->n), 6.0, 1e-12);
    const double ex[4] = {13, 13, 10, 10}, ey[4] = {10, 12, 12, 10};
    for (int i = 0; i < 4; i++) {
        assert_near(s->v[i].x, ex[i], 0.0);
        assert_near(s->v[i].y, ey[i], 0.0);
    }
    world_free(&w);
}

/*
 * A type not beside the world: in MARIE_PATH's folders in order, then in
 * the data folder (in the build tree, a link to the source's worlds/); an
 * error lists every place looked at.
 */
static void test_search_path(void **state)
{
    (void)state;
    char err[4096], real[PATH_MAX], dir[WORLD_PATH_MAX], file[WORLD_PATH_MAX];
    world_db w;

    /* The data folder is the project's worlds/, reached through the build tree. */
    assert_int_equal(unsetenv("MARIE_PATH"), 0);
    assert_int_equal(world_data_dir(dir, sizeof dir, err, sizeof err), 0);
    assert_non_null(realpath(WORLDS, real));
    assert_string_equal(dir, real);
    assert_int_equal(world_find_data("hall.yaml", file, sizeof file, err, sizeof err), 0);
    assert_string_equal(file, strcat(real, "/hall.yaml"));

    /* world_tiny is in no robots/ but the fixtures': not found, and the
       message names the world's folder, MARIE_PATH and the data folder. */
    assert_int_equal(world_load(FIXTURES "path/world_path.yaml", &w, err, sizeof err), -1);
    assert_non_null(strstr(err, "unknown robot type 'world_tiny'"));
    assert_non_null(strstr(err, "path/robots/world_tiny.yaml (beside the world)"));
    assert_non_null(strstr(err, "MARIE_PATH (not set)"));
    assert_non_null(strstr(err, "worlds/robots/world_tiny.yaml)"));

    /* Empty entries are skipped, a missing folder is passed over, the first
       folder that has the file wins; marie itself still comes from the data folder. */
    assert_int_equal(setenv("MARIE_PATH", "::" FIXTURES "nowhere:" FIXTURES ":" WORLDS, 1), 0);
    assert_int_equal(world_load(FIXTURES "path/world_path.yaml", &w, err, sizeof err), 0);
    assert_non_null(realpath(FIXTURES "robots/world_tiny.yaml", real));
    assert_string_equal(w.types[w.robots[1].type].path, real);
    assert_non_null(realpath(WORLDS "robots/marie.yaml", real));
    assert_string_equal(w.types[w.robots[0].type].path, real);
    world_free(&w);

    /* Not found anywhere: every folder of MARIE_PATH is listed, in order. */
    assert_int_equal(setenv("MARIE_PATH", FIXTURES "a:" FIXTURES "b/", 1), 0);
    assert_int_equal(world_find_data("robots/none.yaml", file, sizeof file, err, sizeof err), -1);
    assert_non_null(strstr(err, "no file robots/none.yaml in MARIE_PATH (" FIXTURES
                                "a/robots/none.yaml, " FIXTURES "b/robots/none.yaml) or the "
                                "data folder ("));
    assert_int_equal(unsetenv("MARIE_PATH"), 0);
}

static void test_marie_file_matches_defaults(void **state)
{
    (void)state;
    char err[1024];
    world_robot_type f, d;
    assert_int_equal(world_robot_type_load(WORLDS "robots/marie.yaml", &f, err, sizeof err), 0);
    world_robot_type_default(&d);
    assert_string_equal(f.name, d.name);
    assert_int_equal(f.shape.n, d.shape.n);
    assert_memory_equal(f.shape.v, d.shape.v, sizeof *d.shape.v * (size_t)d.shape.n);
    assert_near(f.shape_bottom, d.shape_bottom, 0.0);
    assert_near(f.shape_top, d.shape_top, 0.0);
    /* Numbers written in degrees round-trip to within a few ulps. */
    const double *a = (const double *)&f.chassis, *b = (const double *)&d.chassis;
    for (size_t i = 0; i < sizeof f.chassis / sizeof(double); i++)
        assert_near(a[i], b[i], 1e-14);
    assert_motor_equal(&f.drive_motor, &d.drive_motor);
    assert_motor_equal(&f.steer_motor, &d.steer_motor);
    assert_near(f.pmc.clock_hz, d.pmc.clock_hz, 0.0);
    assert_int_equal(f.pmc.dac_bits, d.pmc.dac_bits);
    assert_int_equal(f.pmc.position_error_limit, d.pmc.position_error_limit);
    for (int k = 0; k < WORLD_AXES; k++)
        assert_pid_equal(&f.pmc.pid[k], &d.pmc.pid[k]);
    assert_int_equal(f.model.drive_encoder_ticks, d.model.drive_encoder_ticks);
    assert_int_equal(f.model.steer_encoder_ticks, d.model.steer_encoder_ticks);
    assert_near(f.model.wheelbase, d.model.wheelbase, 0.0);
    assert_near(f.model.wheel_radius, d.model.wheel_radius, 0.0);
    assert_near(f.model.steer_arm_angle, d.model.steer_arm_angle, 1e-15);
    assert_near(f.model.max_curvature, d.model.max_curvature, 1e-15);
    assert_near(f.model.max_steer_rate, d.model.max_steer_rate, 1e-15);
    assert_near(f.model.following_error, d.model.following_error, 0.0);
    assert_near(f.model.control_rate, d.model.control_rate, 0.0);

    /* The default has no sensors; the file has 8 + a ring of 24. */
    assert_int_equal(d.nsensors, 0);
    assert_int_equal(f.nsensors, 32);
    const world_sensor_def *laser = &f.sensors[0];
    assert_int_equal(laser->kind, WORLD_SENSOR_LASER);
    assert_near(laser->u.laser.fov, M_PI, 1e-15);
    assert_int_equal(laser->u.laser.beams, 361);
    assert_near(laser->x, 0.75, 0.0);
    assert_near(laser->z, 0.3, 0.0);

    /* Ring on the 1.0 x 0.6 outline seen from (0.3, 0): 15 degrees apart. */
    const world_sensor_def *s0 = &f.sensors[8], *s3 = &f.sensors[11], *s6 = &f.sensors[14],
                         *s12 = &f.sensors[20];
    assert_string_equal(s0->name, "sonar0");
    assert_near(s0->x, 0.8, 1e-12);
    assert_near(s0->y, 0.0, 1e-12);
    /* At 45 degrees the ray from (0.3, 0) meets the side y = 0.3 at x = 0.6. */
    assert_near(s3->x, 0.6, 1e-12);
    assert_near(s3->y, 0.3, 1e-12);
    assert_near(s3->yaw, M_PI / 4.0, 1e-15);
    assert_near(s6->x, 0.3, 1e-12);
    assert_near(s6->y, 0.3, 1e-12);
    assert_near(s12->x, -0.2, 1e-12);
    assert_near(s12->z, 0.4, 0.0);
    assert_int_equal(s0->u.sonar.group, 0);
    assert_int_equal(f.sensors[8 + 5].u.sonar.group, 1);
    assert_int_equal(f.sensors[8 + 23].u.sonar.group, 3);
    assert_near(s3->u.sonar.frequency, 49400.0, 0.0);
    assert_int_equal(s3->u.sonar.max_reflections, 3);
    world_robot_type_free(&f);
    world_robot_type_free(&d);
}

static void test_type_overrides(void **state)
{
    (void)state;
    char err[1024];
    world_robot_type t, d;
    assert_int_equal(world_robot_type_load(FIXTURES "robots/world_tiny.yaml", &t, err, sizeof err),
                     0);
    world_robot_type_default(&d);
    assert_string_equal(t.name, "tiny");
    /* Given: shape (stored CCW), wheelbase, steer stop in degrees. */
    assert_near(world_polygon_area(t.shape.v, t.shape.n), 0.08, 1e-12);
    assert_near(t.chassis.wheelbase, 0.4, 0.0);
    assert_near(t.chassis.max_steer_angle, 30.0 * DEG, 1e-15);
    /* Not given: the MARIE defaults. */
    assert_near(t.chassis.rear_track, d.chassis.rear_track, 0.0);
    assert_motor_equal(&t.drive_motor, &d.drive_motor);
    /* The control model follows the plant it was not told about. */
    assert_near(t.model.wheelbase, 0.4, 0.0);
    assert_near(t.model.max_curvature, tan(35.0 * DEG) / 0.4, 1e-15);
    /* drive sets both wheels, right then refines its ki. */
    assert_int_equal(t.pmc.pid[WORLD_AXIS_LEFT].kp, 10);
    assert_int_equal(t.pmc.pid[WORLD_AXIS_LEFT].ki, d.pmc.pid[WORLD_AXIS_LEFT].ki);
    assert_int_equal(t.pmc.pid[WORLD_AXIS_RIGHT].kp, 10);
    assert_int_equal(t.pmc.pid[WORLD_AXIS_RIGHT].ki, 5);
    assert_pid_equal(&t.pmc.pid[WORLD_AXIS_STEER], &d.pmc.pid[WORLD_AXIS_STEER]);

    assert_int_equal(t.nsensors, 2 + 4);
    const world_sensor_def *scan = &t.sensors[0];
    assert_near(scan->yaw, M_PI / 2.0, 1e-15);
    assert_near(scan->u.laser.fov, M_PI / 2.0, 1e-15);
    assert_near(scan->pitch, -10.0 * DEG, 1e-15);
    assert_int_equal(scan->u.laser.beams, 91);
    assert_near(scan->u.laser.max_range, 20.0, 0.0); /* kind default kept */
    assert_int_equal(t.sensors[1].u.collision.zone, WORLD_ZONE_LEFT);
    assert_near(t.sensors[1].u.collision.margin, 0.05, 0.0);
    assert_near(t.sensors[1].rate, 100.0, 0.0);

    /* Ring of 4 on a 0.5 m circle round (0.2, 0), first at 45 degrees. */
    for (int i = 0; i < 4; i++) {
        const world_sensor_def *s = &t.sensors[2 + i];
        double a = (45.0 + 90.0 * i) * DEG;
        char name[16];
        snprintf(name, sizeof name, "ring%d", i);
        assert_string_equal(s->name, name);
        assert_int_equal(s->kind, WORLD_SENSOR_SONAR);
        assert_near(s->x, 0.2 + 0.5 * cos(a), 1e-12);
        assert_near(s->y, 0.5 * sin(a), 1e-12);
        assert_near(s->z, 0.25, 0.0);
        assert_near(s->yaw, a, 1e-12);
        assert_int_equal(s->u.sonar.group, i % 2);
    }
    world_robot_type_free(&t);
    world_robot_type_free(&d);
}

static void test_defaults(void **state)
{
    (void)state;
    world_robot_type t;
    world_robot_type_default(&t);
    /* The trapezoid angle aims the arms at the rear axle centre: atan(0.22 / 0.65). */
    assert_near(t.chassis.steer_arm_angle, 18.698982804181117 * DEG, 1e-15);
    assert_near(t.chassis.max_steer_angle, M_PI / 4.0, 1e-15);
    /* 35 degrees of bicycle steering: within what the linkage reaches. */
    assert_near(t.model.max_curvature, tan(35.0 * DEG) / 0.65, 1e-15);
    assert_near(world_polygon_area(t.shape.v, t.shape.n), 0.6, 1e-12);
    assert_true(world_polygon_contains(t.shape.v, t.shape.n, 0.0, 0.0));
    assert_false(world_polygon_contains(t.shape.v, t.shape.n, -0.25, 0.0));
    /* LM628 sample: 2048 / 8 MHz = 256 us. */
    assert_near(2048.0 / t.pmc.clock_hz, 256e-6, 1e-18);
    assert_int_equal(t.pmc.pid[WORLD_AXIS_STEER].kd, 600);
    world_robot_type_free(&t);
    world_robot_type_free(&t);

    world_sensor_def s;
    world_sensor_default(&s, WORLD_SENSOR_SONAR);
    /* Polaroid 6500: ka = 2 pi f a / c = 17.4 at 343 m/s. */
    double ka = 2.0 * M_PI * s.u.sonar.frequency * s.u.sonar.radius / 343.0;
    assert_near(ka, 17.37, 0.01);
    assert_near(s.u.sonar.max_range, 10.7, 0.0);
    assert_near(s.rate, 10.0, 0.0);
    world_sensor_default(&s, WORLD_SENSOR_TRANSPONDER);
    assert_near(s.rate, 100.0, 0.0);
    assert_near(s.u.transponder.radius, 0.3, 0.0);
    world_sensor_default(&s, WORLD_SENSOR_GRIDLINE);
    assert_near(s.u.gridline.width, 0.1, 0.0);
    world_sensor_default(&s, WORLD_SENSOR_IDEAL);
    assert_int_equal(s.u.laser.beams, 1);
    assert_near(s.u.laser.range_noise, 0.0, 0.0);

    const char *names[] = {"ideal", "laser", "sonar", "collision", "gridline", "transponder"};
    for (int k = 0; k < WORLD_SENSOR_KINDS; k++)
        assert_string_equal(world_sensor_kind_name((world_sensor_kind)k), names[k]);
    assert_string_equal(world_sensor_kind_name(WORLD_SENSOR_KINDS), "unknown");
}

static void test_deterministic(void **state)
{
    (void)state;
    /* Two loads of the same file give identical numbers. */
    char err[1024];
    world_db a, b;
    assert_int_equal(world_load(WORLDS "hall.yaml", &a, err, sizeof err), 0);
    assert_int_equal(world_load(WORLDS "hall.yaml", &b, err, sizeof err), 0);
    for (int i = 0; i < a.nobstacles; i++)
        assert_memory_equal(a.obstacles[i].shape.v, b.obstacles[i].shape.v,
                            sizeof(world_vec2) * (size_t)a.obstacles[i].shape.n);
    for (int i = 0; i < a.types[0].nsensors; i++) {
        const world_sensor_def *p = &a.types[0].sensors[i], *q = &b.types[0].sensors[i];
        assert_string_equal(p->name, q->name);
        assert_memory_equal(&p->x, &q->x, sizeof p->x);
        assert_memory_equal(&p->y, &q->y, sizeof p->y);
        assert_memory_equal(&p->yaw, &q->yaw, sizeof p->yaw);
    }
    world_free(&a);
    world_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unknown_key),
        cmocka_unit_test(test_wrong_type),
        cmocka_unit_test(test_missing_field),
        cmocka_unit_test(test_polygons),
        cmocka_unit_test(test_bottom_top),
        cmocka_unit_test(test_reflectivity_range),
        cmocka_unit_test(test_non_finite),
        cmocka_unit_test(test_unknown_names),
        cmocka_unit_test(test_duplicates),
        cmocka_unit_test(test_robot_in_obstacle),
        cmocka_unit_test(test_syntax_error),
        cmocka_unit_test(test_input_gate),
        cmocka_unit_test(test_syntax_positions),
        cmocka_unit_test(test_large_inputs),
        cmocka_unit_test(test_sweep_matches_pairs),
        cmocka_unit_test(test_limits),
        cmocka_unit_test(test_robot_type_error),
        cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_robot_type_checks),
        cmocka_unit_test(test_minimal_world),
        cmocka_unit_test(test_hall),
        cmocka_unit_test(test_other_worlds),
        cmocka_unit_test(test_lookup_and_ccw),
        cmocka_unit_test(test_search_path),
        cmocka_unit_test(test_marie_file_matches_defaults),
        cmocka_unit_test(test_type_overrides),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_deterministic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
