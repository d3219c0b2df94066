/*
 * test_run.c - `marie run` end to end: scenarios on the real plant, PMC,
 * virtual cart, sensors and renderer; the log checked against the geometry
 * of the commanded path; determinism; located errors; interruption.
 */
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_format_fixed),
        cmocka_unit_test(test_bad_scenarios),
        cmocka_unit_test(test_refuses_non_empty_out),
        cmocka_unit_test(test_place_refused),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_bumper_reaction),
        cmocka_unit_test(test_circle_then_straight),
        cmocka_unit_test(test_interrupted_run),
        cmocka_unit_test(test_video_without_ffmpeg),
        cmocka_unit_test(test_video_with_ffmpeg),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
