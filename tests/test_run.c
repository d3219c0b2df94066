/*
 * test_run.c - `marie run` end to end: scenarios on the real plant, PMC,
 * virtual cart, sensors and renderer; the log checked against the geometry
 * of the commanded path; determinism; located errors; interruption; runs
 * that go unphysical; the output folder (--force, one run at a time) and
 * what a killed run or a full disk leaves of it.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>
#include <jansson.h>

#include "sim.h"

#define FIX MARIE_SOURCE_DIR "/tests/fixtures/"

/* --- helpers ---------------------------------------------------------------- */

static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    buf[n] = '\0';
    fclose(f);
    if (len)
        *len = (size_t)n;
    return buf;
}

static void out_dir(char *dir, size_t len, const char *name)
{
    snprintf(dir, len, "%s/tests/run_out_%s", MARIE_BINARY_DIR, name);
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* Loads scenario and world and runs it into dir. Returns sim_run's status. */
static int run_scenario(const char *scenario, const char *dir, sim_run_result *res)
{
    char err[2048];
    sim_scenario sc;
    world_db w = {0};
    if (sim_scenario_load(scenario, &sc, err, sizeof err)) {
        fail_msg("%s", err);
    }
    if (world_load(sc.world, &w, err, sizeof err) || sim_scenario_bind(&sc, &w, err, sizeof err))
        fail_msg("%s", err);
    sim_run_def def = sim_run_default_def();
    def.out_dir = dir;
    int rc = sim_run(&sc, &w, &def, res, err, sizeof err);
    if (rc)
        print_message("run: %s\n", err);
    world_free(&w);
    sim_scenario_free(&sc);
    return rc;
}

/* The columns of log.csv that the tests read, for one robot. */
typedef struct log_rows {
    int n;
    double *t, *x, *y, *theta, *est_x, *est_y, *v;
    int *bumper_front, *exceptions;
} log_rows;

static int column(const char *header, const char *name)
{
    int idx = 0;
    size_t n = strlen(name);
    for (const char *p = header; *p; idx++) {
        const char *e = strpbrk(p, ",\n");
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == n && !strncmp(p, name, n))
            return idx;
        if (!e || *e == '\n')
            break;
        p = e + 1;
    }
    fail_msg("log.csv has no column %s", name);
    return -1;
}

static void read_log(const char *dir, log_rows *L)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/log.csv", dir);
    char *text = read_file(path, NULL);
    assert_non_null(text);
    int ct = column(text, "t"), cx = column(text, "x"), cy = column(text, "y"),
        cth = column(text, "theta"), cex = column(text, "est_x"), cey = column(text, "est_y"),
        cv = column(text, "v"), cb = column(text, "bumper_front"), ce = column(text, "exceptions");
    int rows = 0;
    for (char *p = text; *p; p++)
        rows += *p == '\n';
    memset(L, 0, sizeof *L);
    double **cols[] = {&L->t, &L->x, &L->y, &L->theta, &L->est_x, &L->est_y, &L->v};
    for (size_t i = 0; i < sizeof cols / sizeof cols[0]; i++)
        *cols[i] = calloc((size_t)rows, sizeof(double));
    L->bumper_front = calloc((size_t)rows, sizeof(int));
    L->exceptions = calloc((size_t)rows, sizeof(int));
    char *line = strchr(text, '\n') + 1;
    while (*line) {
        char *end = strchr(line, '\n');
        *end = '\0';
        double vals[40] = {0};
        int idx = 0;
        for (char *tok = line; tok && idx < 40; idx++) {
            vals[idx] = strtod(tok, NULL);
            tok = strchr(tok, ',');
            if (tok)
                tok++;
        }
        int k = L->n++;
        L->t[k] = vals[ct];
        L->x[k] = vals[cx];
        L->y[k] = vals[cy];
        L->theta[k] = vals[cth];
        L->est_x[k] = vals[cex];
        L->est_y[k] = vals[cey];
        L->v[k] = vals[cv];
        L->bumper_front[k] = (int)vals[cb];
        L->exceptions[k] = (int)vals[ce];
        line = end + 1;
    }
    free(text);
}

static void free_log(log_rows *L)
{
    free(L->t), free(L->x), free(L->y), free(L->theta), free(L->est_x), free(L->est_y);
    free(L->v), free(L->bumper_front), free(L->exceptions);
}

static bool is_png(const char *path)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    size_t n;
    char *data = read_file(path, &n);
    bool ok = data && n > 64 && !memcmp(data, sig, 8) && !memcmp(data + n - 8, "IEND", 4);
    free(data);
    return ok;
}

/*
 * Runs the marie program with argv (NULL-terminated, argv[0] the program),
 * PATH replaced by path_env unless NULL; returns its exit status, its stderr
 * in err.
 */
static int spawn_marie(const char *path_env, char *const *argv, char *err, size_t errlen)
{
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fd[1], 2);
        close(fd[0]);
        /* The rest of the environment stays (the sanitizers' options among it). */
        if (path_env)
            setenv("PATH", path_env, 1);
        execv(MARIE_EXE, argv);
        _exit(127);
    }
    close(fd[1]);
    size_t got = 0;
    ssize_t n;
    while (got + 1 < errlen && (n = read(fd[0], err + got, errlen - 1 - got)) > 0)
        got += (size_t)n;
    err[got] = '\0';
    close(fd[0]);
    int status;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

/* Runs marie with the arguments given (NULL-terminated). */
static int run_marie(char *err, size_t errlen, const char *arg, ...)
{
    const char *argv[16] = {MARIE_EXE};
    int argc = 1;
    va_list ap;
    va_start(ap, arg);
    for (const char *a = arg; a && argc < 15; a = va_arg(ap, const char *))
        argv[argc++] = a;
    va_end(ap);
    argv[argc] = NULL;
    return spawn_marie(NULL, (char *const *)argv, err, errlen);
}

/* --- the cart drove what it was told ------------------------------------------ */

static void test_circle_then_straight(void **state)
{
    (void)state;
    char dir[4096];
    out_dir(dir, sizeof dir, "circle");
    sim_run_result res;
    assert_int_equal(run_scenario(FIX "run_circle.yaml", dir, &res), 0);
    assert_true(res.real_time_factor > 0);
    log_rows L;
    read_log(dir, &L);
    assert_true(L.n > 1500);

    /* The circle: curvature 0.5 about (0, 2) from the start at the origin
       heading east. Its cruise (speed near 0.5 m/s, away from the ramps)
       keeps a radius of 2 m within 3 %. */
    int cruise = 0;
    for (int i = 0; i < L.n && L.t[i] < 25; i++) {
        if (L.t[i] < 2 || fabs(L.v[i] - 0.5) > 0.02)
            continue;
        double r = hypot(L.x[i] - 0.0, L.y[i] - 2.0);
        assert_true(fabs(r - 2.0) < 0.06);
        cruise++;
    }
    assert_true(cruise > 500);

    /* Back at the start after 4 pi m, then 3 m straight on heading east. */
    int back = -1;
    for (int i = 1; i < L.n; i++)
        if (L.t[i] > 20 && L.t[i] < 30 && fabs(L.v[i]) < 0.01 && fabs(L.v[i - 1]) < 0.01) {
            back = i;
            break;
        }
    double end_x = L.x[L.n - 1], end_y = L.y[L.n - 1];
    print_message("circle closes at (%.3f, %.3f); straight ends at (%.3f, %.3f), est (%.3f, %.3f)\n",
                  back >= 0 ? L.x[back] : NAN, back >= 0 ? L.y[back] : NAN, end_x, end_y,
                  L.est_x[L.n - 1], L.est_y[L.n - 1]);
    assert_true(fabs(end_x - 3.0) < 0.1);
    assert_true(fabs(end_y) < 0.1);
    assert_true(fabs(remainder(L.theta[L.n - 1], 2 * M_PI)) < 0.05);
    /* Dead reckoning on a high-friction floor stays within a few cm. */
    assert_true(hypot(L.est_x[L.n - 1] - end_x, L.est_y[L.n - 1] - end_y) < 0.05);
    free_log(&L);

    /* The events name both segments' ends and the script steps. */
    char path[4200];
    snprintf(path, sizeof path, "%s/events.csv", dir);
    char *ev = read_file(path, NULL);
    assert_non_null(ev);
    assert_non_null(strstr(ev, "t,robot,event,detail\n"));
    int completes = 0;
    for (char *p = ev; (p = strstr(p, ",segment_complete,")); p++)
        completes++;
    assert_int_equal(completes, 2);
    assert_non_null(strstr(ev, ",cart,script,"));
    free(ev);

    snprintf(path, sizeof path, "%s/path.png", dir);
    assert_true(is_png(path));
    snprintf(path, sizeof path, "%s/summary.json", dir);
    json_error_t je;
    json_t *sum = json_load_file(path, 0, &je);
    assert_non_null(sum);
    assert_true(json_is_true(json_object_get(sum, "completed")));
    assert_true(json_is_null(json_object_get(sum, "error")));
    assert_int_equal(json_integer_value(json_object_get(sum, "seed")), 7);
    json_decref(sum);
}

static void test_bumper_reaction(void **state)
{
    (void)state;
    char dir[4096];
    out_dir(dir, sizeof dir, "bumper");
    sim_run_result res;
    assert_int_equal(run_scenario(FIX "run_bumper.yaml", dir, &res), 0);
    log_rows L;
    read_log(dir, &L);
    /* The wall's face is at x = 8, the chassis front 0.8 m ahead of the
       origin: contact near x = 7.2; then the cart backs off 0.3 m. */
    int hit = -1;
    for (int i = 0; i < L.n && hit < 0; i++)
        if (L.bumper_front[i])
            hit = i;
    assert_true(hit > 0);
    assert_true(fabs(L.x[hit] - 7.2) < 0.05);
    double x_end = L.x[L.n - 1];
    assert_true(x_end < L.x[hit] - 0.2 && x_end > L.x[hit] - 0.45);
    /* The front-bumper exception latched at contact, held while backing
       off, and cleared by the reset once the bumper was free. */
    assert_int_equal(L.exceptions[hit + 1] & 1, 1);
    assert_int_equal(L.exceptions[L.n - 1], 0);
    free_log(&L);
    char path[4200];
    snprintf(path, sizeof path, "%s/events.csv", dir);
    char *ev = read_file(path, NULL);
    assert_non_null(strstr(ev, ",cart,bumper,"));
    assert_non_null(strstr(ev, "reset; bicycle length=0.3"));
    free(ev);
}

/* --- determinism ------------------------------------------------------------------ */

static void assert_same_file(const char *a, const char *b)
{
    size_t na, nb;
    char *da = read_file(a, &na), *db = read_file(b, &nb);
    assert_non_null(da);
    assert_non_null(db);
    assert_int_equal(na, nb);
    assert_memory_equal(da, db, na);
    free(da);
    free(db);
}

static void test_deterministic(void **state)
{
    (void)state;
    char a[4096], b[4096], pa[4200], pb[4200];
    out_dir(a, sizeof a, "det_a");
    out_dir(b, sizeof b, "det_b");
    sim_run_result ra, rb;
    assert_int_equal(run_scenario(FIX "run_frames.yaml", a, &ra), 0);
    assert_int_equal(run_scenario(FIX "run_frames.yaml", b, &rb), 0);
    assert_int_equal(ra.frames, 11); /* t = 0, 0.2, ..., 2.0 */
    static const char *const files[] = {"log.csv", "events.csv", "sensors.jsonl",
                                        "frames/000000.png", "frames/000005.png",
                                        "frames/000010.png"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(pa, sizeof pa, "%s/%s", a, files[i]);
        snprintf(pb, sizeof pb, "%s/%s", b, files[i]);
        assert_same_file(pa, pb);
    }
    snprintf(pa, sizeof pa, "%s/frames/000010.png", a);
    assert_true(is_png(pa));
    /* Every sensors.jsonl line is a JSON object with its robot and time. */
    snprintf(pa, sizeof pa, "%s/sensors.jsonl", a);
    char *text = read_file(pa, NULL);
    int lines = 0;
    for (char *line = text, *end; (end = strchr(line, '\n')); line = end + 1, lines++) {
        json_error_t je;
        json_t *o = json_loadb(line, (size_t)(end - line), 0, &je);
        assert_non_null(o);
        assert_string_equal(json_string_value(json_object_get(o, "robot")), "cart");
        json_decref(o);
    }
    /* The laser at 10 Hz over 2 s: 21 samples; the bumper zone at its rate too. */
    assert_true(lines >= 21);
    free(text);
}

/* --- refusing what is wrong ---------------------------------------------------------- */

static void expect_bad(const char *file, int line, const char *words)
{
    char err[4096], dir[4096];
    out_dir(dir, sizeof dir, "bad");
    int rc = run_marie(err, sizeof err, "run", file, "--out", dir, NULL);
    print_message("%s", err);
    assert_int_equal(rc, 2);
    char where[4200];
    snprintf(where, sizeof where, "%s:%d:", file, line);
    assert_non_null(strstr(err, where));
    assert_non_null(strstr(err, words));
    /* Nothing ran: no output directory. */
    struct stat st;
    assert_int_not_equal(stat(dir, &st), 0);
}

/*
 * log.csv's numbers come from sim_format_fixed, not printf: they must be the
 * very characters "%.6f" and "%.5f" give, halves to even included (0.0078125
 * is 7812.5 millionths), for every value a run can log and beyond.
 */
static void test_format_fixed(void **state)
{
    (void)state;
    static const double special[] = {0.0, -0.0, 0.0078125, -0.0078125, 0.5, 1.5, 2.5,
                                     1e-7, -1e-7, 4.5e-6, 5.5e-6, 0.125, 3.0517578125e-05,
                                     123456.7890125, 2147483647.9999999, 2147483648.0,
                                     -2147483649.5, 99999.9999995, 1e300, NAN, INFINITY,
                                     -INFINITY, 9.87654321};
    char a[512], b[512];
    uint64_t x = 0x9e3779b97f4a7c15u;
    for (int k = 0; k < 200000; k++) {
        double v;
        if (k < (int)(sizeof special / sizeof special[0])) {
            v = special[k];
        } else {
            /* splitmix64: bit patterns of every magnitude, and dyadic ties */
            x += 0x9e3779b97f4a7c15u;
            uint64_t z = x;
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
            z ^= z >> 31;
            if (k % 3 == 0) {
                v = (double)(z % 2000000) / (double)(1u << (z >> 40) % 24) - 1e6;
            } else if (k % 3 == 1) {
                v = ((double)(z >> 11) / 9007199254740992.0 - 0.5) * 1e4;
            } else {
                memcpy(&v, &z, sizeof v);
                if (!isfinite(v))
                    continue;
            }
        }
        for (int d = 5; d <= 6; d++) {
            int n = sim_format_fixed(a, sizeof a, v, d);
            snprintf(b, sizeof b, "%.*f", d, v);
            if (strcmp(a, b))
                fail_msg("%.17g with %d decimals: %s, printf %s", v, d, a, b);
            assert_int_equal(n, (int)strlen(b));
        }
    }
}

static void test_bad_scenarios(void **state)
{
    (void)state;
    expect_bad(FIX "run_bad_type.yaml", 6, "'at' must be a number");
    expect_bad(FIX "run_bad_robot.yaml", 4, "robot 'ghost' is not in the world");
    expect_bad(FIX "run_bad_command.yaml", 6, "unknown key 'fly'");
    expect_bad(FIX "run_bad_nan.yaml", 6, "velocity");
    expect_bad(FIX "run_bad_size.yaml", 3, "'size' must be a list of 2 numbers");
    expect_bad(FIX "run_bad_inf.yaml", 5, "rear_left_wheel_radius");
    expect_bad(FIX "run_bad_seed.yaml", 4, "seed");
    expect_bad(FIX "run_bad_event.yaml", 6, "unknown event 'teleport'");
    expect_bad(FIX "run_bad_plant.yaml", 5, "unknown plant parameter 'wheel_size'");
    expect_bad(FIX "run_bad_frames_robot.yaml", 3, "frames: robot 'nobody' is not in the world");
    expect_bad(FIX "run_bad_sensor.yaml", 4, "no sensor 'cart/radar'");
}

static void test_refuses_non_empty_out(void **state)
{
    (void)state;
    char dir[4096], err[4096], path[4200];
    out_dir(dir, sizeof dir, "keep");
    assert_int_equal(mkdir(dir, 0777), 0);
    snprintf(path, sizeof path, "%s/results.txt", dir);
    FILE *f = fopen(path, "w");
    fputs("precious\n", f);
    fclose(f);
    assert_int_equal(run_marie(err, sizeof err, "run", FIX "run_frames.yaml", "--out", dir, NULL), 2);
    assert_non_null(strstr(err, "not empty"));
    char *kept = read_file(path, NULL);
    assert_string_equal(kept, "precious\n");
    free(kept);
}

/* `marie render --place` refuses the places `marie sense --place` refuses,
   in the same words: a cart inside an obstacle, a cart off the floor. */
static void test_place_refused(void **state)
{
    (void)state;
    char dir[4096], png[4200], err[4096], sense_err[4096];
    out_dir(dir, sizeof dir, "place");
    assert_int_equal(mkdir(dir, 0777), 0);
    snprintf(png, sizeof png, "%s/render.png", dir);
    static const char *const places[] = {"cart=8.1,0,0", "cart=19.9,0,0"};
    static const char *const what[] = {"is inside obstacle 'east_wall'",
                                       "reaches outside the floor"};
    for (int i = 0; i < 2; i++) {
        assert_int_equal(run_marie(err, sizeof err, "render", FIX "run_world.yaml", "--place",
                                   places[i], "--force", "--out", png, NULL),
                         2);
        assert_non_null(strstr(err, "marie render: robot 'cart'"));
        assert_non_null(strstr(err, what[i]));
        assert_int_equal(access(png, F_OK), -1);
        assert_int_equal(run_marie(sense_err, sizeof sense_err, "sense", FIX "run_world.yaml",
                                   "--place", places[i], NULL),
                         2);
        assert_string_equal(strstr(err, ": robot"), strstr(sense_err, ": robot"));
    }
    /* On free floor the same cart renders. */
    assert_int_equal(run_marie(err, sizeof err, "render", FIX "run_world.yaml", "--place",
                               "cart=4,0,0", "--force", "--out", png, NULL),
                     0);
    assert_true(is_png(png));
}

static void test_interrupted_run(void **state)
{
    (void)state;
    char dir[4096], path[4200];
    out_dir(dir, sizeof dir, "interrupt");
    pid_t pid = fork();
    if (pid == 0) {
        int devnull = open("/dev/null", 1);
        dup2(devnull, 2);
        execl(MARIE_EXE, MARIE_EXE, "run", FIX "run_long.yaml", "--out", dir, "--quiet",
              (char *)NULL);
        _exit(127);
    }
    /* Wait until the run has written its first rows, then interrupt it. */
    snprintf(path, sizeof path, "%s/log.csv", dir);
    struct stat st;
    for (int i = 0; i < 600 && (stat(path, &st) || st.st_size < 10000); i++) {
        struct timespec ts = {0, 50000000};
        nanosleep(&ts, NULL);
    }
    assert_int_equal(kill(pid, SIGINT), 0);
    int status;
    waitpid(pid, &status, 0);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 4);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    json_error_t je;
    json_t *sum = json_load_file(path, 0, &je);
    assert_non_null(sum);
    assert_true(json_is_false(json_object_get(sum, "completed")));
    assert_non_null(strstr(json_string_value(json_object_get(sum, "error")), "interrupted"));
    double t = json_real_value(json_object_get(sum, "sim_time"));
    assert_true(t > 0);
    json_decref(sum);
    /* The log was flushed: its last row is whole. */
    snprintf(path, sizeof path, "%s/log.csv", dir);
    size_t n;
    char *log = read_file(path, &n);
    assert_true(n > 10000 && log[n - 1] == '\n');
    free(log);
}

/* `marie run SCENARIO --out DIR` with PATH set to path_env. */
static int run_marie_path(const char *path_env, const char *scenario, const char *dir, char *err,
                          size_t errlen)
{
    char *const argv[] = {MARIE_EXE, "run", (char *)scenario, "--out", (char *)dir, NULL};
    return spawn_marie(path_env, argv, err, errlen);
}

static void test_video_without_ffmpeg(void **state)
{
    (void)state;
    char dir[4096], err[4096], path[4200];
    out_dir(dir, sizeof dir, "novideo");
    /* A PATH where no ffmpeg can be found. */
    assert_int_equal(run_marie_path("/nonexistent", FIX "run_video.yaml", dir, err, sizeof err), 0);
    assert_non_null(strstr(err, "ffmpeg is not installed"));
    snprintf(path, sizeof path, "%s/events.csv", dir);
    char *ev = read_file(path, NULL);
    assert_non_null(strstr(ev, ",,video,video.mp4 not written: ffmpeg is not installed"));
    free(ev);
    snprintf(path, sizeof path, "%s/frames/000010.png", dir);
    assert_true(is_png(path));
    snprintf(path, sizeof path, "%s/video.mp4", dir);
    struct stat st;
    assert_int_not_equal(stat(path, &st), 0);
}

static void test_video_with_ffmpeg(void **state)
{
    (void)state;
    struct stat st;
    if (stat("/usr/bin/ffmpeg", &st)) {
        print_message("ffmpeg is not installed: the video path is not exercised here\n");
        skip();
    }
    char dir[4096], err[4096], path[4200];
    out_dir(dir, sizeof dir, "video");
    assert_int_equal(run_marie_path("/usr/bin:/bin", FIX "run_video.yaml", dir, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/video.mp4", dir);
    assert_int_equal(stat(path, &st), 0);
    assert_true(st.st_size > 1000);
}

/* --- controller plugins, sequencing, sensor conditions ------------------------------ */

/*
 * The scenarios of these tests are written at run time into folders beside
 * the plugins the suite builds (MARIE_PLUGIN_DIR, tests/plugins/), so that
 * a plugin is named as a scenario names one: relative to its folder.
 */
#define PLUG_WORLD FIX "plug_world.yaml"

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* A fresh folder MARIE_PLUGIN_DIR/../plug_NAME; its path in dir. */
static void plug_dir(char *dir, size_t len, const char *name)
{
    snprintf(dir, len, "%s/../plug_%s", MARIE_PLUGIN_DIR, name);
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir);
    assert_int_equal(system(cmd), 0);
}

/*
 * Writes DIR/scenario.yaml: the plug world, a duration, and the robot cart's
 * block (lines from the 6th on, indented by the caller). Its path in path.
 */
static void write_scenario(char *path, size_t len, const char *dir, double duration,
                           const char *cart)
{
    snprintf(path, len, "%s/scenario.yaml", dir);
    char text[8192];
    snprintf(text, sizeof text,
             "# written by test_run\n"
             "world: %s\n"
             "duration: %g\n"
             "robots:\n"
             "  cart:\n"
             "%s",
             PLUG_WORLD, duration, cart);
    write_text(path, text);
}

/* Runs marie with the arguments given (NULL-terminated); stdout and stderr in out. */
static int run_marie_out(char *out, size_t outlen, const char *arg, ...)
{
    const char *argv[16] = {MARIE_EXE};
    int argc = 1;
    va_list ap;
    va_start(ap, arg);
    for (const char *a = arg; a && argc < 15; a = va_arg(ap, const char *))
        argv[argc++] = a;
    va_end(ap);
    argv[argc] = NULL;
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fd[1], 1);
        dup2(fd[1], 2);
        close(fd[0]);
        execv(MARIE_EXE, (char *const *)argv);
        _exit(127);
    }
    close(fd[1]);
    size_t got = 0;
    ssize_t n;
    while (got + 1 < outlen && (n = read(fd[0], out + got, outlen - 1 - got)) > 0)
        got += (size_t)n;
    out[got] = '\0';
    close(fd[0]);
    int status;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

/* Loads and binds a scenario and its world (both to be freed by the caller). */
static void load_bound(const char *scenario, sim_scenario *sc, world_db *w)
{
    char err[2048];
    if (sim_scenario_load(scenario, sc, err, sizeof err))
        fail_msg("%s", err);
    memset(w, 0, sizeof *w);
    if (world_load(sc->world, w, err, sizeof err) || sim_scenario_bind(sc, w, err, sizeof err))
        fail_msg("%s", err);
}

/* The time of the nth (0-based) line of events.csv holding words; -1 if none. */
static double event_time(const char *events, const char *words, int nth)
{
    for (const char *line = events; *line;) {
        const char *end = strchr(line, '\n');
        size_t n = end ? (size_t)(end - line) : strlen(line);
        const char *hit = strstr(line, words);
        if (hit && hit < line + n && nth-- == 0)
            return strtod(line, NULL);
        line += n + (end ? 1 : 0);
    }
    return -1;
}

static int count_of(const char *text, const char *words)
{
    int n = 0;
    for (const char *p = text; (p = strstr(p, words)); p++)
        n++;
    return n;
}

/* The row of log.csv at time t (the first at or after it). */
static int row_at(const log_rows *L, double t)
{
    for (int i = 0; i < L->n; i++)
        if (L->t[i] >= t - 1e-9)
            return i;
    return L->n - 1;
}

static char *read_events(const char *dir)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/events.csv", dir);
    char *ev = read_file(path, NULL);
    assert_non_null(ev);
    return ev;
}

/* The plugin's controller block: args given, everything else as in these tests. */
#define HOLD_ENTRY(args)                                                                      \
    "    controllers:\n"                                                                      \
    "      - {plugin: ../plugins/hold.so, rate: 20, latency: 0.05, args: " args "}\n"

static void test_plugin_drives(void **state)
{
    (void)state;
    char dir[4096], scen[4200], out[4300], text[16384];
    plug_dir(dir, sizeof dir, "drive");
    write_scenario(scen, sizeof scen, dir, 8,
                   HOLD_ENTRY("{length: 1.5, velocity: 0.4, tags: [left, 2, true, \"3\"], "
                              "gains: {kp: 2}}"));
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(run_marie_out(text, sizeof text, "run", scen, "--out", out, "--quiet", NULL),
                     0);
    /* Its args reached it: two numbers and a list, each item with its kind. */
    char *ev = read_events(out);
    print_message("%s", ev);
    assert_non_null(strstr(ev, "0.050000,cart,controller,hold: bicycle length=1.5 velocity=0.4 "
                               "at tick 0.000 now 0.050; tags left:string 2:number true:bool "
                               "3:string\n"));
    assert_int_equal(count_of(ev, ",segment_complete,"), 1);
    assert_int_equal(count_of(ev, "hold: segment complete seen"), 1);
    free(ev);
    /* The cart drove the segment: 1.5 m straight on. */
    log_rows L;
    read_log(out, &L);
    assert_true(L.x[0] < 0.001);
    assert_true(fabs(L.x[L.n - 1] - 1.5) < 0.02);
    assert_true(fabs(L.y[L.n - 1]) < 0.01);
    free_log(&L);

    /* The same through the C API, in this process: the plugin calls into it. */
    sim_scenario sc;
    world_db w;
    load_bound(scen, &sc, &w);
    assert_int_equal(sc.robots[0].nplugins, 1);
    const sim_plugin_entry *e = &sc.robots[0].plugins[0];
    assert_int_equal(e->line, 7);
    assert_int_equal(e->col, 9);
    assert_true(e->rate == 20 && e->latency == 0.05 && e->phase == 0 && !e->truth);
    char want[8400];
    snprintf(want, sizeof want, "%s/../plugins/hold.so", dir);
    assert_string_equal(e->path, want);
    sim_instance *s = NULL;
    char err[2048];
    assert_int_equal(sim_create(&w, &sc, NULL, &s, err, sizeof err), SIM_OK);
    assert_int_equal(sim_advance_to(s, 8), SIM_OK);
    sim_truth tr;
    assert_int_equal(sim_robot_truth(s, 0, &tr), SIM_OK);
    assert_true(fabs(tr.state.x - 1.5) < 0.02);
    assert_int_equal(sim_event_count(s, "segment_complete"), 1);
    sim_destroy(s);
    /* Without the scripts, the plugins are neither loaded nor refused. */
    sim_def def = sim_default_def();
    def.script = false;
    def.plugins = false;
    assert_int_equal(sim_create(&w, &sc, &def, &s, err, sizeof err), SIM_OK);
    assert_int_equal(sim_advance_to(s, 1), SIM_OK);
    assert_int_equal(sim_robot_truth(s, 0, &tr), SIM_OK);
    assert_true(fabs(tr.state.x) < 0.001);
    sim_destroy(s);
    world_free(&w);
    sim_scenario_free(&sc);

    /* `marie check` says it is a scenario and lists the plugin it would load. */
    assert_int_equal(run_marie_out(text, sizeof text, "check", scen, NULL), 0);
    print_message("%s", text);
    assert_non_null(strstr(text, "scenario: "));
    assert_non_null(strstr(text, "plugins: 1,"));
    /* 4 args: length, velocity, tags, gains */
    snprintf(want, sizeof want, "  robot cart: rate 20 Hz, latency 0.05 s, phase 0 s, 4 args: "
             "%s/../plugins/hold.so\n", dir);
    assert_non_null(strstr(text, want));
    /* ... and refuses one whose plugin is missing, loading none. */
    write_scenario(scen, sizeof scen, dir, 8,
                   "    controllers:\n      - {plugin: ./gone.so}\n");
    assert_int_equal(run_marie_out(text, sizeof text, "check", scen, NULL), 2);
    snprintf(want, sizeof want, "%s:7:9: plugin %s/gone.so: no such file", scen, dir);
    assert_non_null(strstr(text, want));
}

/* A plugin step that fails stops the run as a runtime failure (exit 3). */
static void test_plugin_step_fails(void **state)
{
    (void)state;
    char dir[4096], scen[4200], out[4300], text[16384];
    plug_dir(dir, sizeof dir, "stepfail");
    write_scenario(scen, sizeof scen, dir, 2, HOLD_ENTRY("{tags: [], step_fail: true}"));
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(run_marie_out(text, sizeof text, "run", scen, "--out", out, "--quiet", NULL),
                     3);
    assert_non_null(strstr(text, "controller 'hold.so' of robot cart at t = 0.050000 s: asked to "
                                 "fail at its step"));
}

static void test_plugin_refused(void **state)
{
    (void)state;
    static const struct {
        const char *name, *entry, *words;
        bool no_plugins;
    } cases[] = {
        {"missing", "{plugin: ./missing.so}", "/plug_missing/missing.so: no such file", false},
        {"text", "{plugin: ./text.so}", "/plug_text/text.so: cannot be loaded: ", false},
        {"nosym", "{plugin: ../plugins/nosym.so}", "nosym.so: no symbol marie_controller_abi",
         false},
        {"oldabi", "{plugin: ../plugins/oldabi.so}",
         "oldabi.so: built for plugin ABI 2, this marie has ABI 1", false},
        {"init", "{plugin: ../plugins/hold.so, args: {fail: the map is missing}}",
         "hold.so: init failed: the map is missing", false},
        {"init_args", "{plugin: ../plugins/hold.so, args: {length: fast, tags: []}}",
         "hold.so: init failed: args: 'length' (line 7, column 53) must be a number, got a "
         "string 'fast'", false},
        {"rate", "{plugin: ../plugins/hold.so, rate: 5000, args: {tags: []}}",
         "hold.so: rate 5000 Hz is above the physics rate 1000 Hz", false},
        {"no_plugins", "{plugin: ../plugins/hold.so, args: {tags: []}}",
         "hold.so refused (--no-plugins)", true},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char dir[4096], scen[4200], out[4300], text[16384], cart[1024], where[4300];
        plug_dir(dir, sizeof dir, cases[i].name);
        snprintf(text, sizeof text, "%s/text.so", dir);
        write_text(text, "this is a text file, not a shared object: it only has the name of "
                         "one, which dlopen is not fooled by\n");
        snprintf(cart, sizeof cart, "    controllers:\n      - %s\n", cases[i].entry);
        write_scenario(scen, sizeof scen, dir, 2, cart);
        snprintf(out, sizeof out, "%s/out", dir);
        snprintf(where, sizeof where, "%s:7:9: plugin ", scen);
        /* marie run: exit 2, the entry located, nothing written. */
        int rc = cases[i].no_plugins
                     ? run_marie_out(text, sizeof text, "run", scen, "--out", out, "--quiet",
                                     "--no-plugins", NULL)
                     : run_marie_out(text, sizeof text, "run", scen, "--out", out, "--quiet",
                                     NULL);
        print_message("%s: %s", cases[i].name, text);
        assert_int_equal(rc, 2);
        assert_non_null(strstr(text, where));
        assert_non_null(strstr(text, cases[i].words));
        struct stat st;
        assert_int_not_equal(stat(out, &st), 0);
        /* The C API: SIM_E_PLUGIN, the same words, no instance. */
        sim_scenario sc;
        world_db w;
        load_bound(scen, &sc, &w);
        sim_def def = sim_default_def();
        def.plugins = !cases[i].no_plugins;
        sim_instance *s = (sim_instance *)&sc;
        char err[2048];
        assert_int_equal(sim_create(&w, &sc, &def, &s, err, sizeof err), SIM_E_PLUGIN);
        assert_null(s);
        assert_non_null(strstr(err, where));
        assert_non_null(strstr(err, cases[i].words));
        world_free(&w);
        sim_scenario_free(&sc);
    }
}

/* The args tree of a scenario, read with sim_arg_get and sim_arg_number. */
static void test_plugin_args(void **state)
{
    (void)state;
    char dir[4096], scen[4200];
    plug_dir(dir, sizeof dir, "args");
    write_scenario(scen, sizeof scen, dir, 1,
                   "    controllers:\n"
                   "      - plugin: ../plugins/hold.so\n"
                   "        truth: true\n"
                   "        args:\n"
                   "          gain: -2.5e-1\n"
                   "          name: \"12\"\n"
                   "          flag: false\n"
                   "          none: ~\n"
                   "          list: [1, two, [3]]\n"
                   "          nested: {a: {b: 7}}\n");
    sim_scenario sc;
    world_db w;
    load_bound(scen, &sc, &w);
    const sim_plugin_entry *e = &sc.robots[0].plugins[0];
    assert_true(e->truth);
    assert_true(e->rate == 10 && e->latency == 0);
    const sim_arg *a = &e->args;
    assert_int_equal(a->kind, SIM_ARG_MAP);
    assert_int_equal(a->n, 6);
    const sim_arg *g = sim_arg_get(a, "gain");
    assert_non_null(g);
    assert_int_equal(g->kind, SIM_ARG_NUMBER);
    assert_true(g->number == -0.25);
    assert_string_equal(g->string, "-2.5e-1");
    assert_string_equal(g->key, "gain");
    assert_int_equal(g->line, 10);
    assert_int_equal(g->col, 17);
    const sim_arg *nm = sim_arg_get(a, "name");
    assert_int_equal(nm->kind, SIM_ARG_STRING); /* quoted: a string, whatever it reads */
    assert_string_equal(nm->string, "12");
    assert_int_equal(sim_arg_get(a, "flag")->kind, SIM_ARG_BOOL);
    assert_false(sim_arg_get(a, "flag")->boolean);
    assert_int_equal(sim_arg_get(a, "none")->kind, SIM_ARG_NULL);
    const sim_arg *l = sim_arg_get(a, "list");
    assert_int_equal(l->kind, SIM_ARG_LIST);
    assert_int_equal(l->n, 3);
    assert_true(l->items[0].kind == SIM_ARG_NUMBER && l->items[0].number == 1);
    assert_null(l->items[0].key);
    assert_true(l->items[1].kind == SIM_ARG_STRING && !strcmp(l->items[1].string, "two"));
    assert_true(l->items[2].kind == SIM_ARG_LIST && l->items[2].n == 1);
    const sim_arg *b = sim_arg_get(sim_arg_get(sim_arg_get(a, "nested"), "a"), "b");
    assert_non_null(b);
    assert_true(b->number == 7);
    assert_int_equal(b->line, 15);
    assert_null(sim_arg_get(a, "absent"));
    assert_null(sim_arg_get(l, "gain")); /* not a map */
    assert_null(sim_arg_get(NULL, "gain"));

    double v = 0;
    char err[256];
    assert_int_equal(sim_arg_number(a, "gain", 9, -1, 1, &v, err, sizeof err), 0);
    assert_true(v == -0.25);
    assert_int_equal(sim_arg_number(a, "absent", 9, -1, 1, &v, err, sizeof err), 0);
    assert_true(v == 9);
    assert_int_equal(sim_arg_number(a, "gain", 9, 0, 1, &v, err, sizeof err), -1);
    assert_string_equal(err, "args: 'gain' (line 10, column 17) is -0.25, outside 0..1");
    assert_int_equal(sim_arg_number(a, "name", 9, 0, 1, &v, err, sizeof err), -1);
    assert_string_equal(err, "args: 'name' (line 11, column 18) must be a number, got a string "
                             "'12'");
    assert_int_equal(sim_arg_number(a, "list", 9, 0, 1, &v, err, sizeof err), -1);
    assert_non_null(strstr(err, "must be a number, got a list"));
    world_free(&w);
    sim_scenario_free(&sc);

    /* NaN, infinity and overflow are refused where they are written. */
    static const char *const bad[] = {".nan", "-.inf", "1e999", "nan"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char cart[512];
        snprintf(cart, sizeof cart, "    controllers:\n"
                                    "      - {plugin: ../plugins/hold.so, args: {k: [1, %s]}}\n",
                 bad[i]);
        write_scenario(scen, sizeof scen, dir, 1, cart);
        char where[4300];
        snprintf(where, sizeof where, "%s:7:52: 'args.k[1]' must be a finite number", scen);
        assert_int_not_equal(sim_scenario_load(scen, &sc, err, sizeof err), 0);
        print_message("%s\n", err);
        assert_non_null(strstr(err, where));
    }
}

static void test_after_previous(void **state)
{
    (void)state;
    char dir[4096], scen[4200], out[4300], text[16384];
    plug_dir(dir, sizeof dir, "after");
    write_scenario(scen, sizeof scen, dir, 16,
                   "    script:\n"
                   "      - {at: 0, bicycle: {length: 1, velocity: 0.5, acceleration: 0.25}}\n"
                   "      - {after: previous, bicycle: {length: 1, velocity: 0.5, acceleration: 0.25}}\n"
                   "      - {at: 11, bicycle: {length: 5, velocity: 0.5, acceleration: 0.25}}\n"
                   "      - {at: 13, stop: true}\n"
                   "      - {after: previous, reset: true}\n"
                   "      - {after: previous, bicycle: {length: 0.3, velocity: -0.3, acceleration: 0.25}}\n");
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(run_marie_out(text, sizeof text, "run", scen, "--out", out, "--quiet", NULL),
                     0);
    char *ev = read_events(out);
    print_message("%s", ev);
    /* The second step only once the first has completed: 1 m from rest to
       rest at 0.5 m/s and 0.25 m/s^2 takes 4 s. */
    double done1 = event_time(ev, ",segment_complete,", 0);
    double step2 = event_time(ev, "(line 8); after line 7", 0);
    assert_true(fabs(done1 - 4.0) < 0.02);
    assert_true(step2 == done1);
    assert_int_equal(count_of(ev, "0.000000,cart,script,"), 1);
    double done2 = event_time(ev, ",segment_complete,", 1);
    assert_true(fabs(done2 - 8.0) < 0.05);
    /* After a stop: at its end, the cart at rest; a reset alone completes at
       once, and the step after it follows in the same instant. */
    double stop = event_time(ev, "stop (line 10)", 0);
    double stopped = event_time(ev, ",segment_complete,", 2);
    double reset = event_time(ev, "reset (line 11); after line 10", 0);
    double back = event_time(ev, "(line 12); after line 11", 0);
    assert_true(stop == 13.0);
    assert_true(stopped > 13.0 && stopped < 14.0);
    assert_true(reset == stopped && back == stopped);
    free(ev);
    log_rows L;
    read_log(out, &L);
    assert_true(fabs(L.x[row_at(&L, 10.9)] - 2.0) < 0.03);
    int rest = row_at(&L, stopped);
    assert_true(fabs(L.v[rest]) < 0.02);
    assert_true(fabs(L.x[L.n - 1] - (L.x[rest] - 0.3)) < 0.02);
    free_log(&L);
}

static void test_sensor_condition(void **state)
{
    (void)state;
    char dir[4096], scen[4200], out[4300], text[16384];
    plug_dir(dir, sizeof dir, "sensor");
    /* Towards the wall; stop when the range ahead falls below 1 m, back off
       1 m, drive on again: the condition fires once per approach. */
    write_scenario(scen, sizeof scen, dir, 20,
                   "    script:\n"
                   "      - {at: 0, bicycle: {length: 20, velocity: 0.5, acceleration: 0.25}}\n"
                   "      - {on: {sensor: front, below: 1.0}, stop: true}\n"
                   "      - {after: previous, bicycle: {length: 1, velocity: -0.3, acceleration: 0.25}}\n"
                   "      - {after: previous, bicycle: {length: 20, velocity: 0.5, acceleration: 0.25}}\n"
                   "      - {on: {sensor: laser, below: 0.5}, stop: true}\n");
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(run_marie_out(text, sizeof text, "run", scen, "--out", out, "--quiet", NULL),
                     0);
    char *ev = read_events(out);
    print_message("%s", ev);
    log_rows L;
    read_log(out, &L);

    /* By hand: the wall's face at x = 6 m, the range finder 0.8 m ahead of
       the robot frame, so the range crosses 1 m at x = 4.2 m; readings come
       every 0.1 s at 0.5 m/s, so the first one below is taken within 0.05 m
       after; then a stop at the cart's max_acceleration, v^2 / (2 a) on, and
       up to one control cycle (0.01 s) before it starts. */
    sim_scenario sc;
    world_db w;
    load_bound(scen, &sc, &w);
    vcart_def vd;
    sim_vcart_def_from_type(&vd, &w.types[w.robots[0].type]);
    double a = vd.max_acceleration, v = 0.5, cross = 6.0 - 0.8 - 1.0;
    double brake = v * v / (2 * a), period = 0.1;
    world_free(&w);
    sim_scenario_free(&sc);

    /* Once per crossing: the range stays below 1 m for seconds each time. */
    int fired = count_of(ev, "stop (line 8); front ");
    int crossings = 0;
    for (int i = 1; i < L.n; i++)
        crossings += 6.0 - 0.8 - L.x[i] < 1.0 && 6.0 - 0.8 - L.x[i - 1] >= 1.0;
    print_message("fired %d times, the log crosses 1 m %d times; a = %g m/s^2\n", fired,
                  crossings, a);
    assert_int_equal(fired, 2);
    assert_int_equal(fired, crossings);
    /* The laser's shortest beam never falls below 0.5 m: the cart stops before. */
    assert_int_equal(count_of(ev, "; laser "), 0);
    for (int k = 0; k < fired; k++) {
        double t = event_time(ev, "stop (line 8); front ", k);
        double x = L.x[row_at(&L, t)];
        print_message("fire %d at t = %.3f s, x = %.4f m\n", k, t, x);
        assert_true(x >= cross - 0.005 && x <= cross + v * period + 0.01);
        /* At rest where the hand computation says. */
        double rest = event_time(ev, "(line 9); after line 8", k);
        double xr = L.x[row_at(&L, rest)];
        print_message("at rest at t = %.3f s, x = %.4f m (by hand %.4f .. %.4f m)\n", rest, xr,
                      cross + brake, cross + brake + v * (period + 0.01));
        assert_true(xr >= cross + brake - 0.02);
        assert_true(xr <= cross + brake + v * (period + 0.01) + 0.02);
    }
    /* The reading that fired it is in the event: below 1 m by less than a period's travel. */
    const char *p = strstr(ev, "; front ");
    assert_non_null(p);
    double reading = strtod(p + strlen("; front "), NULL);
    assert_true(reading < 1.0 && reading > 1.0 - v * period - 0.01);
    free(ev);
    free_log(&L);
}

static void test_script_refused(void **state)
{
    (void)state;
    static const struct {
        const char *name, *steps, *words;
        int line;
    } cases[] = {
        {"nosensor", "      - {on: {sensor: radar, below: 1}, stop: true}\n",
         "robot 'cart' (type plug_cart) has no sensor 'radar' (its range sensors and lasers: "
         "front, laser)", 7},
        {"bumper", "      - {on: {sensor: bumper, below: 1}, stop: true}\n",
         "sensor 'bumper' of robot 'cart' is a collision sensor", 7},
        {"both", "      - {on: {sensor: front, below: 1, above: 2}, stop: true}\n",
         "exactly one of 'below' or 'above'", 7},
        {"nan", "      - {on: {sensor: front, below: .nan}, stop: true}\n",
         "'below' must be a finite number", 7},
        {"first", "      - {after: previous, stop: true}\n", "needs a step before it", 7},
        {"next",
         "      - {at: 0, stop: true}\n      - {after: next, stop: true}\n",
         "'after' takes 'previous'", 8},
        {"two", "      - {at: 0, after: previous, stop: true}\n",
         "exactly one of 'at' (s), 'on'", 7},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char dir[4096], scen[4200], cart[1024];
        plug_dir(dir, sizeof dir, cases[i].name);
        snprintf(cart, sizeof cart, "    script:\n%s", cases[i].steps);
        write_scenario(scen, sizeof scen, dir, 1, cart);
        expect_bad(scen, cases[i].line, cases[i].words);
    }
}

/* --- the input gate and the limits, end to end ---------------------------------------- */

/*
 * Runs marie with the arguments (NULL-terminated), killed by SIGALRM after
 * `seconds` so that a hang fails the test; returns its exit status (128 +
 * the signal when killed), its stderr in err, and prints how long it took.
 */
static int run_marie_within(int seconds, char *err, size_t errlen, const char *arg, ...)
{
    const char *argv[16] = {MARIE_EXE};
    int argc = 1;
    va_list ap;
    va_start(ap, arg);
    for (const char *a = arg; a && argc < 15; a = va_arg(ap, const char *))
        argv[argc++] = a;
    va_end(ap);
    argv[argc] = NULL;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fd[1], 2);
        close(fd[0]);
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 1);
        alarm((unsigned)seconds); /* kept across exec: a hung marie dies */
        execv(MARIE_EXE, (char *const *)argv);
        _exit(127);
    }
    close(fd[1]);
    size_t got = 0;
    ssize_t n;
    while (got + 1 < errlen && (n = read(fd[0], err + got, errlen - 1 - got)) > 0)
        got += (size_t)n;
    err[got] = '\0';
    close(fd[0]);
    int status;
    waitpid(pid, &status, 0);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    print_message("%.3f s: %s", (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec -
                  t0.tv_nsec), err);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/* A folder for the files a test writes, with robots/ in it; its real path. */
static void gate_dir(char *dir, size_t len, const char *name)
{
    char made[4096];
    out_dir(made, sizeof made, name);
    char cmd[8400];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/robots'", made);
    assert_int_equal(system(cmd), 0);
    assert_non_null(realpath(made, dir));
    assert_true(strlen(dir) < len);
}

static void put_file(const char *dir, const char *name, const char *data, size_t n)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

static void put_text(const char *dir, const char *name, const char *text)
{
    put_file(dir, name, text, strlen(text));
}

/* `marie ARGS... FILE`: exit 2 within the time, and stderr starts "FILE:LINE:COL: " and holds words. */
static void expect_located(const char *cmd, const char *file, const char *extra, int line,
                           int col, const char *where, const char *words)
{
    char err[8192], prefix[4400];
    int rc = extra ? run_marie_within(20, err, sizeof err, cmd, file, extra, NULL)
                   : run_marie_within(20, err, sizeof err, cmd, file, NULL);
    assert_int_equal(rc, 2);
    snprintf(prefix, sizeof prefix, "%s:%d:%d: ", where ? where : file, line, col);
    if (strncmp(err, prefix, strlen(prefix)) || !strstr(err, words))
        fail_msg("expected '%s...%s', got '%s'", prefix, words, err);
}

static void test_input_reproducers(void **state)
{
    (void)state;
    char dir[4096], path[4300], path2[4300];
    gate_dir(dir, sizeof dir, "gate");
#define PUT(name, lit) put_file(dir, name, lit, sizeof lit - 1)
#define AT(name) (snprintf(path, sizeof path, "%s/%s", dir, name), path)
    /* A NUL byte ended the document: the world loaded without 'bogus'. */
    PUT("nul.yaml", "materials:\n  c: {color: [1,1,1]}\nfloor: {extent: [[0,0],[9,9]], "
                    "material: c}\n\0\nbogus: 1\n");
    expect_located("check", AT("nul.yaml"), NULL, 4, 1, NULL, "a NUL byte");
    /* After `duration`, it dropped the whole script. */
    PUT("w.yaml", "materials: {c: {color: [1, 1, 1]}}\nfloor: {extent: [[-9, -9], [9, 9]], "
                  "material: c}\nrobots:\n  - {name: cart, type: x, pose: [0, 0, 0]}\n");
    PUT("robots/x.yaml", "name: x\n");
    PUT("nul_s.yaml", "world: w.yaml\nduration: 1\0\nrobots:\n  cart:\n    script: []\n");
    expect_located("check", AT("nul_s.yaml"), NULL, 2, 12, NULL, "a NUL byte");
    expect_located("run", AT("nul_s.yaml"), "--dry-run", 2, 12, NULL, "a NUL byte");
    /* libfyaml crashed freeing its parser on a tab before a list item's '-'
       after an explicit key; quoted, the same bytes are text. */
    PUT("tab_dash.yaml", "? f:\t-\t\t\t");
    expect_located("check", AT("tab_dash.yaml"), NULL, 1, 5, NULL, "explicit key");
    PUT("tab_q.yaml", "? f:\t? a\n");
    expect_located("check", AT("tab_q.yaml"), NULL, 1, 5, NULL, "explicit key");
    PUT("tab_item.yaml", "a:\n\t- b\n");
    expect_located("check", AT("tab_item.yaml"), NULL, 2, 1, NULL, "a tab before a block indicator");
    PUT("tab_key.yaml", "? f:\tx\n");
    PUT("tab_hash.yaml", "? fw###ts:\t? a\n");
    expect_located("check", AT("tab_hash.yaml"), NULL, 1, 11, NULL, "explicit key");
    expect_located("check", AT("tab_key.yaml"), NULL, 1, 5, NULL, "explicit key");
    PUT("tab_quoted.yaml", "materials:\n  c: {color: [1,1,1]}\nfloor: {extent: [[0,0],[9,9]], "
                           "material: c}\nname: \"a\t- b\"\n");
    {
        char e[4096];
        assert_int_equal(run_marie(e, sizeof e, "check", AT("tab_quoted.yaml"), NULL), 0);
    }
    /* libfyaml looped for ever at 100 % CPU on '%' and a byte of no UTF-8. */
    PUT("pct.yaml", "%\xff");
    expect_located("check", AT("pct.yaml"), NULL, 1, 2, NULL, "byte 0xff is not valid UTF-8");
    PUT("pct_s.yaml", "world: w.yaml\nduration: 1\n%\xff");
    expect_located("run", AT("pct_s.yaml"), "--dry-run", 3, 2, NULL, "byte 0xff");
    PUT("robots/pct.yaml", "%\x80");
    PUT("pct_w.yaml", "materials: {c: {color: [1, 1, 1]}}\nfloor: {extent: [[-9, -9], [9, 9]], "
                      "material: c}\nrobots:\n  - {name: cart, type: pct, pose: [0, 0, 0]}\n");
    snprintf(path2, sizeof path2, "%s/robots/pct.yaml", dir);
    expect_located("check", AT("pct_w.yaml"), NULL, 1, 2, path2, "byte 0x80");
    /* A FIFO blocked for ever; /dev/zero and /dev/urandom were read until memory ran out. */
    assert_int_equal(mkfifo(AT("fifo.yaml"), 0600), 0);
    expect_located("check", AT("fifo.yaml"), NULL, 1, 1, NULL, "it is a FIFO");
    expect_located("check", "/dev/zero", NULL, 1, 1, NULL, "it is a character device");
    expect_located("check", "/dev/urandom", NULL, 1, 1, NULL, "it is a character device");
    expect_located("check", dir, NULL, 1, 1, NULL, "it is a folder");
    PUT("fifo_s.yaml", "world: fifo.yaml\nduration: 1\n");
    snprintf(path2, sizeof path2, "%s/fifo.yaml", dir);
    expect_located("run", AT("fifo_s.yaml"), "--dry-run", 1, 1, path2, "FIFO");
    /* Files with no location before: empty, UTF-16. */
    PUT("empty.yaml", "");
    expect_located("check", AT("empty.yaml"), NULL, 1, 1, NULL, "the world file is empty");
    PUT("utf16.yaml", "\xff\xfem\0a\0");
    expect_located("check", AT("utf16.yaml"), NULL, 1, 1, NULL, "UTF-16");
    /* Syntax errors a line late, or without a reason. */
    PUT("at.yaml", "x: 1\ny: @z\n");
    expect_located("check", AT("at.yaml"), NULL, 2, 4, NULL, "plain scalar cannot start with '@'");
    PUT("fold.yaml", "a: >0\n");
    expect_located("check", AT("fold.yaml"), NULL, 1, 4, NULL, "indentation indicator 0");
    expect_located("check", MARIE_SOURCE_DIR "/tests/fixtures/world_syntax.yaml", NULL, 6, 3,
                   NULL, "wrongly indented flow sequence");
    /* A scenario whose world is missing names the scenario's line. */
    PUT("lost.yaml", "# the world is elsewhere\nworld: nowhere.yaml\nduration: 1\n");
    expect_located("check", AT("lost.yaml"), NULL, 2, 8, NULL, "cannot read the world file");
    expect_located("run", AT("lost.yaml"), "--dry-run", 2, 8, NULL, "No such file");
    /* ... and a world that is bad says which scenario wanted it. */
    PUT("bad_w.yaml", "materials: {c: {color: [1, 1, 2]}}\n");
    PUT("bad_s.yaml", "world: bad_w.yaml\nduration: 1\n");
    char err[8192];
    assert_int_equal(run_marie_within(20, err, sizeof err, "run", AT("bad_s.yaml"), "--dry-run",
                                      NULL), 2);
    assert_non_null(strstr(err, "bad_w.yaml:1:31: material 'c': 'color'"));
    assert_non_null(strstr(err, "(world of the scenario at"));
    assert_non_null(strstr(err, "bad_s.yaml:1:8)"));
    /* 1e300 as a coordinate gave a line without a column. */
    PUT("far.yaml", "materials: {c: {color: [1, 1, 1]}}\nfloor: {extent: [[0, 0], [10, 10]], "
                    "material: c}\nobstacles:\n  - {name: o, z: [0, 1], material: c, polygon: "
                    "[[1, 1], [1e300, 1], [1, 2]]}\n");
    expect_located("check", AT("far.yaml"), NULL, 4, 58, NULL, "'polygon' x must be from -10000 "
                   "to 10000, got 1e300");
    /* The size limit applies to every file marie reads. */
    assert_int_equal(setenv("MARIE_MAX_INPUT_BYTES", "20", 1), 0);
    expect_located("check", AT("w.yaml"), NULL, 1, 1, NULL, "larger than the input limit of 20 "
                   "bytes");
    assert_int_equal(unsetenv("MARIE_MAX_INPUT_BYTES"), 0);
#undef PUT
#undef AT
}

/* What check accepted and run then refused, or aborted on: now check refuses it, located. */
static void test_limit_reproducers(void **state)
{
    (void)state;
    static const struct {
        const char *type; /* robots/x.yaml */
        int line, col;
        const char *words;
    } cases[] = {
        {"model: {control_rate: 1e12}\n", 1, 23, "'control_rate' must be at least 1 and at most "
         "10000, got 1e12"},
        {"pmc: {clock: 2e7}\n", 1, 14, "'clock' must be at least 1e+06 and at most 8e+06"},
        {"pmc: {clock: 9e5}\n", 1, 14, "'clock' must be at least 1e+06"},
        {"chassis: {rear_wheel_radius: 1e6}\n", 1, 30, "'rear_wheel_radius' must be at least "
         "0.01 and at most 1, got 1e6"},
        {"chassis: {com: [1e6, 0]}\n", 1, 17, "'com' x must be from -100 to 100, got 1e6"},
        {"sensors:\n  - {name: s, type: ideal, pose: [1e20, 0, 0.3, 0]}\n", 2, 35,
         "'pose' x must be from -100 to 100, got 1e20"},
        {"chassis: {mass: 1e160}\n", 1, 17, "'mass' must be at least 0.1 and at most 1000, got "
         "1e160"},
        {"sensors:\n  - {name: s, type: laser, rate: 1e10}\n", 2, 34, "'rate' must be at least "
         "0.001 and at most 100000, got 1e10"},
        {"sensors:\n  - {name: s, type: sonar, rate: 1e-11}\n", 2, 34, "got 1e-11"},
        {"chassis: {mass: 1e-300, rear_wheel_mass: 1e-300}\n", 1, 17, "got 1e-300"},
        {"chassis: {steer_arm_length: 0.2, steer_arm_angle: -80}\n", 1, 10,
         "the steering linkage locks 7.1 deg left of straight"},
    };
    char dir[4096], world[4300], scen[4300], type[4300], err[8192];
    gate_dir(dir, sizeof dir, "limits");
    put_text(dir, "w.yaml", "materials: {c: {color: [1, 1, 1]}}\nfloor: {extent: [[-9, -9], "
                            "[9, 9]], material: c}\nrobots:\n  - {name: cart, type: x, pose: [0, "
                            "0, 0]}\n");
    put_text(dir, "s.yaml", "world: w.yaml\nduration: 1\nrobots:\n  cart:\n    script:\n"
                            "      - {at: 0, bicycle: {length: 1, velocity: 0.5, acceleration: "
                            "0.25}}\n");
    snprintf(world, sizeof world, "%s/w.yaml", dir);
    snprintf(scen, sizeof scen, "%s/s.yaml", dir);
    snprintf(type, sizeof type, "%s/robots/x.yaml", dir);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[512];
        snprintf(text, sizeof text, "name: x\n%s", cases[i].type);
        put_text(dir, "robots/x.yaml", text);
        expect_located("check", world, NULL, cases[i].line + 1, cases[i].col, type, cases[i].words);
        expect_located("check", scen, NULL, cases[i].line + 1, cases[i].col, type, cases[i].words);
        expect_located("run", scen, "--dry-run", cases[i].line + 1, cases[i].col, type,
                       cases[i].words);
        /* Nothing ran. */
        assert_int_equal(run_marie_within(60, err, sizeof err, "run", scen, "--out", dir,
                                          "--force", NULL), 2);
    }
    /* Plant overrides that lock the steering linkage: at the scenario's `plant:`. */
    put_text(dir, "robots/x.yaml", "name: x\n");
    put_text(dir, "lock.yaml", "world: w.yaml\nduration: 1\nrobots:\n  cart:\n    plant: "
                               "{steer_arm_length: 0.2, steer_arm_angle: 50}\n");
    snprintf(scen, sizeof scen, "%s/lock.yaml", dir);
    expect_located("check", scen, NULL, 5, 12, NULL, "plant: robot 'cart': the steering linkage "
                   "locks 6.0 deg right of straight");
    expect_located("run", scen, "--dry-run", 5, 12, NULL, "the steering linkage locks");
    /* A valid scenario: dry run 0, nothing written. */
    snprintf(scen, sizeof scen, "%s/s.yaml", dir);
    assert_int_equal(run_marie_within(60, err, sizeof err, "run", scen, "--dry-run", NULL), 0);
    assert_non_null(strstr(err, "is valid"));
    assert_int_equal(run_marie_within(60, err, sizeof err, "check", "--quiet", scen, NULL), 0);
}

/* Script steps the virtual cart refuses: found by check and --dry-run, not while running. */
static void test_script_limits(void **state)
{
    (void)state;
    static const struct {
        const char *step;
        const char *words;
    } cases[] = {
        {"{at: 0, bicycle: {length: 1, velocity: 3, acceleration: 0.25}}",
         "bicycle segment: velocity 3 m/s exceeds the cart's limit max_speed 1.5 m/s"},
        {"{at: 0, wheelchair: {angle: 90, velocity: 0, acceleration: 0.25}}",
         "wheelchair segment: a turn by angle 1.5708 rad at velocity 0 needs a turn_rate"},
        {"{on: bumper, bicycle: {length: 1, velocity: -0.2, acceleration: 5}}",
         "acceleration 5 m/s^2 exceeds the cart's limit max_acceleration 1 m/s^2"},
        {"{at: 1, bicycle: {length: 1, velocity: 0.5, acceleration: 0.2, curvature: 3}}",
         "curvature 3 1/m exceeds the cart's limit"},
        {"{at: 1, bicycle: {length: -1, velocity: 0.5, acceleration: 0.2}}",
         "length -1 m is below zero"},
        {"{at: 1, wheelchair: {length: 1, velocity: 0.5, acceleration: 0.2, turn_rate: 200}}",
         "turn_rate 3.49066 rad/s exceeds the cart's limit"},
    };
    char dir[4096], scen[4300], out[4300], err[8192];
    gate_dir(dir, sizeof dir, "script");
    put_text(dir, "w.yaml", "materials: {c: {color: [1, 1, 1]}}\nfloor: {extent: [[-9, -9], "
                            "[9, 9]], material: c}\nrobots:\n  - {name: cart, type: marie, "
                            "pose: [0, 0, 0]}\n");
    snprintf(scen, sizeof scen, "%s/s.yaml", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[1024];
        snprintf(text, sizeof text, "world: w.yaml\nduration: 1\nrobots:\n  cart:\n    script:\n"
                 "      - {at: 0, stop: true}\n      - %s\n", cases[i].step);
        put_text(dir, "s.yaml", text);
        expect_located("check", scen, NULL, 7, 9, NULL, cases[i].words);
        expect_located("run", scen, "--dry-run", 7, 9, NULL, cases[i].words);
        assert_int_equal(run_marie_within(60, err, sizeof err, "run", scen, "--out", out, NULL),
                         2);
        assert_non_null(strstr(err, "its virtual cart refuses this step"));
        struct stat st;
        assert_int_not_equal(stat(out, &st), 0);
    }
}

/* --- physical sanity ------------------------------------------------------------ */

/* A cart of 1000 kg with no command stands still: no speed, no drift, its
   heading unchanged (it used to sink, flip its heading to pi and drift). */
static void test_heavy_cart_stands(void **state)
{
    (void)state;
    char dir[4096], path[4200];
    out_dir(dir, sizeof dir, "heavy");
    sim_run_result res;
    assert_int_equal(run_scenario(FIX "run_heavy.yaml", dir, &res), 0);
    log_rows L;
    read_log(dir, &L);
    assert_true(L.n >= 200);
    for (int i = 0; i < L.n; i++) {
        assert_true(fabs(L.v[i]) < 1e-3);
        assert_true(fabs(L.theta[i] - L.theta[0]) < 1e-6);
        assert_true(hypot(L.x[i] - L.x[0], L.y[i] - L.y[0]) < 1e-4);
    }
    free_log(&L);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    json_error_t je;
    json_t *sum = json_load_file(path, 0, &je);
    assert_non_null(sum);
    assert_true(json_is_true(json_object_get(sum, "completed")));
    json_decref(sum);
}

/* A run that goes unphysical (a cart tipping over in a curve) stops with exit
   3, and says which robot, when and what, in stderr and in summary.json. */
static void test_unphysical_run_fails(void **state)
{
    (void)state;
    char dir[4096], err[4096], path[4200];
    out_dir(dir, sizeof dir, "tip");
    assert_int_equal(run_marie(err, sizeof err, "run", FIX "run_tip.yaml", "--out", dir,
                               "--quiet", NULL),
                     3);
    print_message("%s", err);
    const char *why = strstr(err, "robot 'cart' went unphysical at t = ");
    assert_non_null(why);
    assert_non_null(strstr(why, "the chassis is tilted"));
    double t = atof(why + strlen("robot 'cart' went unphysical at t = "));
    assert_true(t > 0.5 && t < 10);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    json_error_t je;
    json_t *sum = json_load_file(path, 0, &je);
    assert_non_null(sum);
    assert_true(json_is_false(json_object_get(sum, "completed")));
    assert_string_equal(json_string_value(json_object_get(sum, "status")), "failed");
    char *nl = strchr(why, '\n');
    assert_non_null(nl);
    *nl = '\0';
    assert_string_equal(json_string_value(json_object_get(sum, "error")), why);
    json_decref(sum);
}

/* --- outputs that survive ------------------------------------------------------- */

/* Regular files of dir and its sub-folders of 0 bytes; their paths in report. */
static int empty_files(const char *dir, char *report, size_t len)
{
    char cmd[4400];
    snprintf(cmd, sizeof cmd, "find '%s' -type f -size 0", dir);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t got = fread(report, 1, len - 1, p);
    report[got] = '\0';
    pclose(p);
    int n = 0;
    for (size_t i = 0; i < got; i++)
        n += report[i] == '\n';
    return n;
}

/* Frames NNNNNN.png in dir/frames (0 without the folder); other files in others. */
static int count_frames(const char *dir, int *others)
{
    char sub[4200];
    snprintf(sub, sizeof sub, "%s/frames", dir);
    DIR *d = opendir(sub);
    int n = 0;
    if (others)
        *others = 0;
    if (!d)
        return 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        size_t digits = strspn(e->d_name, "0123456789");
        if (digits == 6 && !strcmp(e->d_name + 6, ".png"))
            n++;
        else if (others)
            (*others)++;
    }
    closedir(d);
    return n;
}

/*
 * Checks that a CSV file, if it exists, holds whole records only: it ends
 * with a newline, and every record (quotes respected) has the header's
 * number of fields. Returns the records after the header (-1 if no file).
 */
static int check_whole_csv(const char *path)
{
    size_t n;
    char *text = read_file(path, &n);
    if (!text)
        return -1;
    if (n == 0) {
        free(text);
        return 0;
    }
    if (text[n - 1] != '\n')
        fail_msg("%s ends in the middle of a line", path);
    int fields = 1, header = -1, records = 0;
    bool quoted = false;
    for (size_t i = 0; i < n; i++) {
        char c = text[i];
        if (c == '"')
            quoted = !quoted;
        else if (c == ',' && !quoted)
            fields++;
        else if (c == '\n' && !quoted) {
            if (header < 0)
                header = fields;
            else if (fields != header)
                fail_msg("%s: record %d has %d fields, the header %d", path, records + 1,
                         fields, header);
            else
                records++;
            fields = 1;
        }
    }
    assert_false(quoted);
    free(text);
    return records;
}

/* The same for a JSON Lines file: every line one JSON object. */
static int check_whole_jsonl(const char *path)
{
    size_t n;
    char *text = read_file(path, &n);
    if (!text)
        return -1;
    if (n > 0 && text[n - 1] != '\n')
        fail_msg("%s ends in the middle of a line", path);
    int lines = 0;
    for (char *line = text, *end; (end = strchr(line, '\n')); line = end + 1, lines++) {
        json_error_t je;
        json_t *o = json_loadb(line, (size_t)(end - line), 0, &je);
        if (!json_is_object(o))
            fail_msg("%s: line %d is not a JSON object: %s", path, lines + 1, je.text);
        json_decref(o);
    }
    free(text);
    return lines;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/*
 * --force over an earlier, longer run leaves none of its frames, nor the
 * files it wrote that this run does not write, and keeps what is not
 * marie's; without --force nothing is touched; with --no-frames the old
 * frames go as well.
 */
static void test_force_replaces_earlier_run(void **state)
{
    (void)state;
    char dir[4096], err[4096], path[4200];
    out_dir(dir, sizeof dir, "force");
    assert_int_equal(run_marie(err, sizeof err, "run", FIX "run_frames.yaml", "--out", dir,
                               "--quiet", NULL),
                     0);
    assert_int_equal(count_frames(dir, NULL), 11);
    snprintf(path, sizeof path, "%s/notes.txt", dir);
    write_file(path, "mine\n");
    snprintf(path, sizeof path, "%s/frames/README", dir);
    write_file(path, "mine too\n");

    assert_int_equal(run_marie(err, sizeof err, "run", FIX "run_frames_short.yaml", "--out",
                               dir, "--quiet", NULL),
                     2);
    assert_non_null(strstr(err, "not empty"));
    assert_int_equal(count_frames(dir, NULL), 11);

    assert_int_equal(run_marie(err, sizeof err, "run", FIX "run_frames_short.yaml", "--out",
                               dir, "--quiet", "--force", NULL),
                     0);
    int others;
    assert_int_equal(count_frames(dir, &others), 3);
    assert_int_equal(others, 1);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    json_error_t je;
    json_t *sum = json_load_file(path, 0, &je);
    assert_non_null(sum);
    assert_int_equal(json_integer_value(json_object_get(sum, "frames")), 3);
    json_decref(sum);
    /* The earlier run's sensors.jsonl went (this run writes none). */
    snprintf(path, sizeof path, "%s/sensors.jsonl", dir);
    assert_int_equal(access(path, F_OK), -1);
    snprintf(path, sizeof path, "%s/notes.txt", dir);
    char *kept = read_file(path, NULL);
    assert_string_equal(kept, "mine\n");
    free(kept);

    assert_int_equal(run_marie(err, sizeof err, "run", FIX "run_frames_short.yaml", "--out",
                               dir, "--quiet", "--force", "--no-frames", NULL),
                     0);
    assert_int_equal(count_frames(dir, &others), 0);
    assert_int_equal(others, 1);
    snprintf(path, sizeof path, "%s/frames/README", dir);
    kept = read_file(path, NULL);
    assert_string_equal(kept, "mine too\n");
    free(kept);
}

/* Starts `marie run scenario --out dir --quiet [extra]` with stderr to /dev/null. */
static pid_t start_marie(const char *scenario, const char *dir, const char *extra)
{
    pid_t pid = fork();
    if (pid == 0) {
        int devnull = open("/dev/null", O_WRONLY);
        dup2(devnull, 2);
        execl(MARIE_EXE, MARIE_EXE, "run", scenario, "--out", dir, "--quiet", extra,
              (char *)NULL);
        _exit(127);
    }
    assert_true(pid > 0);
    return pid;
}

static int wait_exit(pid_t pid)
{
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/* Waits (up to 30 s) until path exists. */
static void wait_for(const char *path)
{
    struct stat st;
    for (int i = 0; i < 3000 && stat(path, &st); i++) {
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    assert_int_equal(stat(path, &st), 0);
}

/* A run into a folder another run is writing into is refused at once; of
   two runs started together into one empty folder, one runs. */
static void test_one_run_per_folder(void **state)
{
    (void)state;
    char dir[4096], err[4096], path[4200];
    out_dir(dir, sizeof dir, "lock");
    pid_t first = start_marie(FIX "run_long.yaml", dir, NULL);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    wait_for(path);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    assert_int_equal(run_marie(err, sizeof err, "run", FIX "run_long.yaml", "--out", dir,
                               "--quiet", "--force", NULL),
                     2);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    print_message("%s", err);
    assert_non_null(strstr(err, dir));
    assert_non_null(strstr(err, "another marie run"));
    assert_true((double)(t1.tv_sec - t0.tv_sec) < 20);
    assert_int_equal(kill(first, SIGINT), 0);
    assert_int_equal(wait_exit(first), 4);

    for (int round = 0; round < 4; round++) {
        out_dir(dir, sizeof dir, "lock_race");
        assert_int_equal(mkdir(dir, 0777), 0);
        pid_t a = start_marie(FIX "run_frames_short.yaml", dir, NULL);
        pid_t b = start_marie(FIX "run_frames_short.yaml", dir, NULL);
        int ra = wait_exit(a), rb = wait_exit(b);
        assert_true((ra == 0 && rb == 2) || (ra == 2 && rb == 0));
        assert_int_equal(count_frames(dir, NULL), 3);
    }
}

/* The script steps of run_kill.yaml: one every half second up to 20 s. */
#define KILL_STEPS 41

/* Waits until no run holds dir's lock: a killed run's guardian has mended
   its files by then (docs/scenario.md). */
static void wait_unlocked(const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/.marie-lock", dir);
    int fd = open(path, O_RDWR | O_CLOEXEC);
    assert_true(fd >= 0);
    assert_int_equal(flock(fd, LOCK_EX), 0);
    close(fd);
}

/*
 * SIGKILL at random instants (seeded): every CSV and JSONL file holds whole
 * lines, events.csv every event up to the last row of log.csv, and
 * summary.json says the run did not complete.
 */
static void test_killed_run_leaves_whole_lines(void **state)
{
    (void)state;
    unsigned short seed[3] = {0x6d61, 0x7269, 0x6521};
    for (int round = 0; round < 4; round++) {
        char dir[4096], path[4200];
        out_dir(dir, sizeof dir, "kill");
        pid_t pid = start_marie(FIX "run_kill.yaml", dir, NULL);
        snprintf(path, sizeof path, "%s/summary.json", dir);
        wait_for(path);
        /* The run is under way: its t = 0 comes right after the summary. */
        long ms = 50 + (long)(erand48(seed) * 300);
        struct timespec ts = {ms / 1000, (ms % 1000) * 1000000};
        nanosleep(&ts, NULL);
        assert_int_equal(kill(pid, SIGKILL), 0);
        assert_int_equal(wait_exit(pid), 128 + SIGKILL);
        wait_unlocked(dir);

        snprintf(path, sizeof path, "%s/log.csv", dir);
        int rows = check_whole_csv(path);
        snprintf(path, sizeof path, "%s/sensors.jsonl", dir);
        int readings = check_whole_jsonl(path);
        snprintf(path, sizeof path, "%s/events.csv", dir);
        int events = check_whole_csv(path);
        print_message("killed after %ld ms: %d log rows, %d readings, %d events\n", ms, rows,
                      readings, events);
        /* Every event up to the last row logged, t = 0's among them. */
        char *ev = read_file(path, NULL);
        assert_non_null(ev);
        log_rows L = {0};
        double last = 0;
        if (rows > 0) {
            read_log(dir, &L);
            last = L.t[L.n - 1];
            free_log(&L);
        }
        for (int k = 0; k < KILL_STEPS && 0.5 * k <= last + 1e-9; k++) {
            char line[64];
            snprintf(line, sizeof line, "%.6f,cart,script,", 0.5 * k);
            if (!strstr(ev, line))
                fail_msg("events.csv lacks the event at t = %g s (log to %g s)", 0.5 * k, last);
        }
        assert_non_null(strstr(ev, "\n0.000000,cart,script,"));
        free(ev);
        snprintf(path, sizeof path, "%s/summary.json", dir);
        json_error_t je;
        json_t *sum = json_load_file(path, 0, &je);
        assert_non_null(sum);
        assert_true(json_is_false(json_object_get(sum, "completed")));
        assert_string_equal(json_string_value(json_object_get(sum, "status")), "running");
        json_decref(sum);
    }
}

/*
 * `marie run` with every file limited to limit bytes (RLIMIT_FSIZE: writes
 * beyond it fail with EFBIG as on a full disk; SIGXFSZ ignored). Returns its
 * exit status, its stderr in err.
 */
static int run_limited(const char *scenario, const char *dir, rlim_t limit, char *err,
                       size_t errlen)
{
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fd[1], 2);
        close(fd[0]);
        struct rlimit rl = {limit, limit};
        signal(SIGXFSZ, SIG_IGN);
        if (setrlimit(RLIMIT_FSIZE, &rl))
            _exit(126);
        execl(MARIE_EXE, MARIE_EXE, "run", scenario, "--out", dir, "--quiet", (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    size_t got = 0;
    ssize_t n;
    while (got + 1 < errlen && (n = read(fd[0], err + got, errlen - 1 - got)) > 0)
        got += (size_t)n;
    err[got] = '\0';
    close(fd[0]);
    return wait_exit(pid);
}

/* Occurrences of word in text. */
static int occurrences(const char *text, const char *word)
{
    int n = 0;
    for (const char *p = text; (p = strstr(p, word)); p += strlen(word))
        n++;
    return n;
}

/*
 * A full disk: exit 3 with the first failure, no file of 0 bytes, no broken
 * frame or plot, the CSV and JSONL files cut at line ends, and a
 * summary.json that parses and says the run did not complete.
 */
static void test_full_disk(void **state)
{
    (void)state;
    static const rlim_t limits[] = {20 * 1024, 1024};
    for (size_t k = 0; k < sizeof limits / sizeof limits[0]; k++) {
        char dir[4096], err[4096], path[4200], empty[4096];
        out_dir(dir, sizeof dir, "full");
        int rc = run_limited(FIX "run_frames.yaml", dir, limits[k], err, sizeof err);
        print_message("files limited to %lu bytes: %s", (unsigned long)limits[k], err);
        assert_int_equal(rc, 3);
        /* The first failure, named once; the summary's own, if it failed, after it. */
        const char *first = strstr(err, "File too large");
        assert_non_null(first);
        int named = occurrences(err, "File too large");
        assert_true(named == 1 || (named == 2 && strstr(err, "summary.json still says")));
        if (empty_files(dir, empty, sizeof empty))
            fail_msg("files of 0 bytes left: %s", empty);
        int nframes = count_frames(dir, NULL);
        for (int i = 0; i < nframes; i++) {
            snprintf(path, sizeof path, "%s/frames/%06d.png", dir, i);
            if (access(path, F_OK) == 0 && !is_png(path))
                fail_msg("%s is a broken frame", path);
        }
        snprintf(path, sizeof path, "%s/path.png", dir);
        assert_true(access(path, F_OK) != 0 || is_png(path));
        snprintf(path, sizeof path, "%s/log.csv", dir);
        check_whole_csv(path);
        snprintf(path, sizeof path, "%s/events.csv", dir);
        check_whole_csv(path);
        snprintf(path, sizeof path, "%s/sensors.jsonl", dir);
        check_whole_jsonl(path);
        snprintf(path, sizeof path, "%s/summary.json", dir);
        json_error_t je;
        json_t *sum = json_load_file(path, 0, &je);
        assert_non_null(sum);
        assert_true(json_is_false(json_object_get(sum, "completed")));
        const char *status = json_string_value(json_object_get(sum, "status"));
        if (strcmp(status, "running")) {
            assert_string_equal(status, "failed");
            assert_non_null(strstr(json_string_value(json_object_get(sum, "error")),
                                   "File too large"));
        }
        json_decref(sum);
    }
}

/* The first frame of a scenario in dir: its pixels differ from another's? */
static bool frames_differ(const char *a, const char *b)
{
    char cmd[9000];
    snprintf(cmd, sizeof cmd, "cmp -s '%s/frames/000000.png' '%s/frames/000000.png'", a, b);
    int st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) <= 1);
    return WEXITSTATUS(st) == 1;
}

/*
 * frames.sensors and frames.overlay: `sensors: false` and a list of names
 * are taken (and draw what they say), a name that matches no sensor and a
 * corner that is none are located errors; `marie help CMD` is `marie CMD
 * --help`; `marie bench --only` refuses a part it does not have.
 */
#define AT(name) (snprintf(path, sizeof path, "%s/%s", dir, name), path)
static void test_frame_switches_and_small_things(void **state)
{
    (void)state;
    char dir[4096], path[4300], out[8][4300], text[16384];
    gate_dir(dir, sizeof dir, "frame_switches");
    static const char *const frames[8] = {
        "{rate: 5, size: [64, 48], view: top}",
        "{rate: 5, size: [64, 48], view: top, sensors: false, overlay: false}",
        "{rate: 5, size: [64, 48], view: top, sensors: [laser, 'sonar*'], overlay: bottom_right}",
        /* Without the overlay, what the patterns choose, against all and none. */
        "{rate: 5, size: [320, 240], view: top, overlay: false}",
        "{rate: 5, size: [320, 240], view: top, overlay: false, sensors: ['*']}",
        "{rate: 5, size: [320, 240], view: top, overlay: false, sensors: [laser]}",
        "{rate: 5, size: [320, 240], view: top, overlay: false, sensors: ['sonar*']}",
        "{rate: 5, size: [320, 240], view: top, overlay: false, sensors: false}",
    };
    for (int k = 0; k < 8; k++) {
        char name[32], scen[1024];
        snprintf(name, sizeof name, "frames_%d.yaml", k);
        snprintf(scen, sizeof scen, "world: %srender_world.yaml\nduration: 0.2\n"
                 "sensors: {log: false}\nframes: %s\n", FIX, frames[k]);
        put_text(dir, name, scen);
        snprintf(out[k], sizeof out[k], "%s/out_%d", dir, k);
        char err[4096];
        assert_int_equal(run_marie(err, sizeof err, "run", AT(name), "--out", out[k], NULL), 0);
    }
    assert_true(frames_differ(out[0], out[1]));
    assert_true(frames_differ(out[0], out[2]));
    assert_true(frames_differ(out[1], out[2]));
    /* '*' is every sensor: the default's frame, byte for byte; the laser alone
       and the sonars alone each draw something, and not the same thing. */
    assert_false(frames_differ(out[3], out[4]));
    assert_true(frames_differ(out[5], out[7]) && frames_differ(out[6], out[7]));
    assert_true(frames_differ(out[5], out[6]));
    assert_true(frames_differ(out[5], out[3]) && frames_differ(out[6], out[3]));
    put_text(dir, "bad_pattern.yaml", "world: " FIX "render_world.yaml\nduration: 0.2\n"
             "frames: {sensors: [laser, lazer]}\n");
    expect_located("check", AT("bad_pattern.yaml"), NULL, 3, 27, NULL,
                   "'lazer' matches no sensor of any robot");
    put_text(dir, "bad_corner.yaml", "world: " FIX "render_world.yaml\nduration: 0.2\n"
             "frames: {overlay: middle}\n");
    expect_located("check", AT("bad_corner.yaml"), NULL, 3, 19, NULL,
                   "'overlay' is true, false or a corner");
    put_text(dir, "bad_list.yaml", "world: " FIX "render_world.yaml\nduration: 0.2\n"
             "frames: {sensors: []}\n");
    expect_located("check", AT("bad_list.yaml"), NULL, 3, 19, NULL, "'sensors' lists 0 names");

    char help[16384];
    assert_int_equal(run_marie_out(text, sizeof text, "help", "run", NULL), 0);
    assert_int_equal(run_marie_out(help, sizeof help, "run", "--help", NULL), 0);
    assert_string_equal(text, help);
    assert_int_equal(run_marie_out(text, sizeof text, "help", "nope", NULL), 2);
    assert_non_null(strstr(text, "unknown command 'nope'"));
    assert_int_equal(run_marie_out(text, sizeof text, "bench", "--only", "plant,nope", NULL), 2);
    assert_non_null(strstr(text, "--only: unknown part 'nope'"));
}
#undef AT

/* The text of a file (malloc'ed). */
static char *file_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *t = malloc((size_t)n + 1);
    assert_non_null(t);
    assert_int_equal(fread(t, 1, (size_t)n, f), (size_t)n);
    t[n] = '\0';
    fclose(f);
    return t;
}

/*
 * No silent model mismatch: a copy of the MARIE type with another
 * wheelbase gets a control model with that wheelbase (the file's model
 * gives no geometry), its dead reckoning stays true, and `marie check`
 * says the model is as the plant; the model's wheelbase given on purpose
 * is listed as a difference, and so is a scenario's plant override.
 */
#define AT(name) (snprintf(path, sizeof path, "%s/%s", dir, name), path)
static void test_model_follows_plant(void **state)
{
    (void)state;
    char dir[4096], path[4600], text[16384];
    gate_dir(dir, sizeof dir, "model_plant");
    char *type = file_text(MARIE_SOURCE_DIR "/worlds/robots/marie.yaml");
    const char *wb = "  wheelbase: 0.65 ";
    char *at = strstr(type, wb);
    assert_non_null(at);
    memcpy(at + strlen("  wheelbase: "), "0.70", 4);
    put_text(dir, "robots/long.yaml", type);
    char *name = strstr(type, "name: marie\n");
    assert_non_null(name);
    memcpy(name, "name: long \n", strlen("name: long \n"));
    put_text(dir, "long_world.yaml",
             "materials: {c: {color: [0.5, 0.5, 0.5]}}\n"
             "floor: {extent: [[-20, -20], [20, 20]], material: c}\n"
             "robots:\n  - {name: cart1, type: long, pose: [0, 0, 0]}\n");
    assert_int_equal(run_marie_out(text, sizeof text, "check", AT("long_world.yaml"), NULL), 0);
    assert_non_null(strstr(text, "control model: as the plant"));
    put_text(dir, "arc.yaml", "world: long_world.yaml\nduration: 8\nsensors: {log: false}\n"
                              "robots:\n  cart1:\n    script:\n"
                              "      - {at: 0, bicycle: {length: 3, velocity: 0.5, "
                              "acceleration: 0.5, curvature: 0.5}}\n");
    char out[4400], err[4096];
    snprintf(out, sizeof out, "%s/arc_out", dir);
    assert_int_equal(run_marie(err, sizeof err, "run", AT("arc.yaml"), "--out", out, NULL), 0);
    snprintf(path, sizeof path, "%s/summary.json", out);
    json_error_t je;
    json_t *sum = json_load_file(path, 0, &je);
    assert_non_null(sum);
    double dr = json_real_value(json_object_get(
        json_object_get(json_array_get(json_object_get(sum, "robots"), 0), "dead_reckoning_error"),
        "position"));
    json_decref(sum);
    /* A 3 m arc: with the model at the old 0.65 m the estimate strays by
       decimetres; following the plant it stays within a centimetre. */
    assert_true(dr < 0.01);
    /* The model's wheelbase given on purpose: listed. */
    char *model = strstr(type, "model:\n");
    assert_non_null(model);
    size_t head = (size_t)(model - type) + strlen("model:\n");
    char *mis = malloc(strlen(type) + 64);
    assert_non_null(mis);
    memcpy(mis, type, head);
    strcpy(mis + head, "  wheelbase: 0.65\n");
    strcat(mis, type + head);
    put_text(dir, "robots/long.yaml", mis);
    assert_int_equal(run_marie_out(text, sizeof text, "check", AT("long_world.yaml"), NULL), 0);
    assert_non_null(strstr(text, "control model differs from the plant:\n"
                                 "      wheelbase: model 0.65 m, plant 0.7 m\n"));
    put_text(dir, "robots/long.yaml", type);
    put_text(dir, "over.yaml", "world: long_world.yaml\nduration: 1\nrobots:\n  cart1:\n"
                               "    plant: {rear_left_wheel_radius: 0.101, steer_offset: 1}\n");
    assert_int_equal(run_marie_out(text, sizeof text, "check", AT("over.yaml"), NULL), 0);
    assert_non_null(strstr(text, "wheel_radius (left rear): model 0.1 m, plant 0.101 m"));
    assert_non_null(strstr(text, "steer_offset: model 0 deg, plant 1 deg"));
    free(mis);
    free(type);
}
#undef AT

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_format_fixed),
        cmocka_unit_test(test_input_reproducers),
        cmocka_unit_test(test_frame_switches_and_small_things),
        cmocka_unit_test(test_model_follows_plant),
        cmocka_unit_test(test_limit_reproducers),
        cmocka_unit_test(test_script_limits),
        cmocka_unit_test(test_bad_scenarios),
        cmocka_unit_test(test_refuses_non_empty_out),
        cmocka_unit_test(test_place_refused),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_bumper_reaction),
        cmocka_unit_test(test_circle_then_straight),
        cmocka_unit_test(test_interrupted_run),
        cmocka_unit_test(test_video_without_ffmpeg),
        cmocka_unit_test(test_video_with_ffmpeg),
        cmocka_unit_test(test_heavy_cart_stands),
        cmocka_unit_test(test_unphysical_run_fails),
        cmocka_unit_test(test_force_replaces_earlier_run),
        cmocka_unit_test(test_one_run_per_folder),
        cmocka_unit_test(test_killed_run_leaves_whole_lines),
        cmocka_unit_test(test_full_disk),
        cmocka_unit_test(test_plugin_drives),
        cmocka_unit_test(test_plugin_step_fails),
        cmocka_unit_test(test_plugin_refused),
        cmocka_unit_test(test_plugin_args),
        cmocka_unit_test(test_after_previous),
        cmocka_unit_test(test_sensor_condition),
        cmocka_unit_test(test_script_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
