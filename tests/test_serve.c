/*
 * test_serve.c - the module server end to end (docs/protocol.md): `marie
 * run` and `marie serve` of scenarios whose modules are programs of their
 * own, built here against the C client (tests/serve/drive_module.c, the
 * example examples/trajectory_module/) or speaking ZeroMQ directly
 * (tests/serve/raw_module.c), on the real plant, board and virtual cart.
 */
#include <jansson.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

/* A flat open floor, one MARIE cart at the origin heading +x. */
static const char world_text[] =
    "name: open\n"
    "materials:\n"
    "  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6,\n"
    "             friction: 0.9, color: [0.6, 0.6, 0.6]}\n"
    "floor: {extent: [[-5, -5], [20, 5]], material: concrete}\n"
    "robots:\n"
    "  - {name: cart1, type: marie, pose: [0, 0, 0]}\n";

static char dir[1024];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "%s/tests/serve-XXXXXX", MARIE_BINARY_DIR);
    if (!mkdtemp(dir))
        return -1;
    char path[4200];
    snprintf(path, sizeof path, "%s/open.yaml", dir);
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fputs(world_text, f);
    fclose(f);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) ? -1 : 0;
}

/* Writes DIR/NAME.yaml: the open world, the duration, then the modules text. */
static void scenario(const char *name, double duration, const char *modules)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s.yaml", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "world: open.yaml\nduration: %g\nsensors: {log: false}\nmodules:\n%s", duration,
            modules);
    fclose(f);
}

/* marie COMMAND DIR/NAME.yaml --out DIR/NAME [more]: the exit status. */
static int marie(const char *command, const char *name, const char *more)
{
    char cmd[32768];
    snprintf(cmd, sizeof cmd, "'%s' %s '%s/%s.yaml' --out '%s/%s' --quiet %s 2>'%s/%s.err'",
             MARIE_EXE, command, dir, name, dir, name, more, dir, name);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The whole of DIR/REL (malloc'd), or NULL. */
static char *slurp(const char *rel)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    size_t got = fread(s, 1, (size_t)n, f);
    s[got] = '\0';
    fclose(f);
    return s;
}

static json_t *summary(const char *name)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s/summary.json", dir, name);
    json_t *j = json_load_file(path, 0, NULL);
    assert_non_null(j);
    return j;
}

/* The true pose of the run's robot at the end. */
static double true_coord(json_t *sum, const char *k)
{
    json_t *r = json_array_get(json_object_get(sum, "robots"), 0);
    return json_number_value(json_object_get(json_object_get(r, "true_pose"), k));
}

/* log.csv's value of column col (0-based) at the row of cart1 nearest t. */
static double log_at(const char *name, double t, int col)
{
    char rel[256];
    snprintf(rel, sizeof rel, "%s/log.csv", name);
    char *text = slurp(rel);
    assert_non_null(text);
    double best = NAN, dt = INFINITY;
    for (char *line = strchr(text, '\n'); line && line[1]; line = strchr(line + 1, '\n')) {
        double rt = atof(line + 1);
        if (fabs(rt - t) < dt) {
            const char *p = line + 1;
            for (int c = 0; c < col && p; c++)
                p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL;
            if (p) {
                best = atof(p);
                dt = fabs(rt - t);
            }
        }
    }
    free(text);
    return best;
}

/* The time of the first event of a kind in events.csv whose line holds
   what, or -1. */
static double event_time(const char *name, const char *kind, const char *what)
{
    char rel[256];
    snprintf(rel, sizeof rel, "%s/events.csv", name);
    char *text = slurp(rel);
    assert_non_null(text);
    double t = -1;
    for (char *line = text; line && *line && t < 0; line = strchr(line, '\n')) {
        if (*line == '\n')
            line++;
        char *end = strchr(line, '\n');
        size_t n = end ? (size_t)(end - line) : strlen(line);
        char buf[2048];
        snprintf(buf, sizeof buf, "%.*s", (int)(n < sizeof buf ? n : sizeof buf - 1), line);
        char k[64];
        snprintf(k, sizeof k, ",%s,", kind);
        if (strstr(buf, k) && strstr(buf, what))
            t = atof(buf);
    }
    free(text);
    return t;
}

static void drive(char *buf, size_t len, const char *args, double rate, double latency,
                  const char *on_fault)
{
    snprintf(buf, len,
             "  - name: drive\n"
             "    command: [%s%s]\n"
             "    rate: %g\n"
             "    latency: %g\n"
             "    on_fault: %s\n",
             DRIVE_MODULE, args, rate, latency, on_fault);
}

/*
 * The stop comes from the same dead-reckoned position in both runs (x >=
 * 1 m at a 10 Hz tick); 100 ms more latency delays the start and the stop
 * alike, so the cart brakes 0.1 s of its travel later at 0.5 m/s: it
 * rests 0.05 m further on.
 */
static void test_latency(void **state)
{
    (void)state;
    char m[8192];
    drive(m, sizeof m, ", --stop-at, 1.0", 10, 0, "end");
    scenario("lat0", 6, m);
    drive(m, sizeof m, ", --stop-at, 1.0", 10, 0.1, "end");
    scenario("lat1", 6, m);
    assert_int_equal(marie("run", "lat0", ""), 0);
    assert_int_equal(marie("run", "lat1", ""), 0);
    json_t *s0 = summary("lat0"), *s1 = summary("lat1");
    double x0 = true_coord(s0, "x"), x1 = true_coord(s1, "x");
    print_message("rest at x = %.4f m (no latency), %.4f m (100 ms): %.4f m further\n", x0, x1,
                  x1 - x0);
    assert_float_equal(x1 - x0, 0.05, 0.01);
    /* Both came to rest past the stop mark: 0.5 m/s braked at 0.5 m/s^2 is 0.25 m. */
    assert_true(x0 > 1.2 && x0 < 1.4);
    json_decref(s0);
    json_decref(s1);
}

/* The same module and seed twice: the same bytes. */
static void test_identical(void **state)
{
    (void)state;
    char m[8192];
    drive(m, sizeof m, ", --stop-at, 1.5", 20, 0.05, "end");
    scenario("same", 4, m);
    assert_int_equal(marie("run", "same", ""), 0);
    char cmd[32768];
    snprintf(cmd, sizeof cmd, "mv '%s/same' '%s/same_a'", dir, dir);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(marie("run", "same", ""), 0);
    const char *files[] = {"log.csv", "events.csv"};
    for (int i = 0; i < 2; i++) {
        char a[256], b[256];
        snprintf(a, sizeof a, "same_a/%s", files[i]);
        snprintf(b, sizeof b, "same/%s", files[i]);
        char *ta = slurp(a), *tb = slurp(b);
        assert_non_null(ta);
        assert_non_null(tb);
        assert_true(strlen(ta) > 100 || i == 1);
        assert_string_equal(ta, tb);
        free(ta);
        free(tb);
    }
}

/*
 * kill -9 of the module at its tick 20 (t = 2.0 s, the cart at 0.5 m/s):
 * a module_fault event, the board's own stop (the control cycle dies: the
 * set-point runs 5 mm of the last period and 34 mm of braking, the wheels
 * coming to rest within 6 mm of it, docs/vcart.md; at 0.5 m/s they trail
 * the set-point by under 1 cm), and the run goes on to its end (on_fault:
 * continue): 33..55 mm from the fault to rest.
 */
static void test_kill_continue(void **state)
{
    (void)state;
    char m[8192];
    drive(m, sizeof m, ", --die-at, 20", 10, 0, "continue");
    scenario("kill", 4, m);
    assert_int_equal(marie("run", "kill", ""), 0);
    double t = event_time("kill", "module_fault", "killed by signal 9");
    assert_float_equal(t, 2.0, 1e-9);
    json_t *s = summary("kill");
    assert_string_equal(json_string_value(json_object_get(s, "status")), "completed");
    double x_fault = log_at("kill", t, 2), v_fault = log_at("kill", t, 8);
    double x_end = true_coord(s, "x"), v_end = log_at("kill", 4.0, 8);
    print_message("fault at t = %.3f s, x = %.4f m, v = %.3f m/s; at rest %.4f m further\n", t,
                  x_fault, v_fault, x_end - x_fault);
    assert_float_equal(v_fault, 0.5, 0.02);
    assert_float_equal(v_end, 0.0, 1e-3);
    assert_true(x_end - x_fault > 0.033 && x_end - x_fault < 0.055);
    json_decref(s);
}

/* The same with on_fault: end: the run stops there as a failure. */
static void test_kill_end(void **state)
{
    (void)state;
    char m[8192];
    drive(m, sizeof m, ", --die-at, 10", 10, 0, "end");
    scenario("killend", 3, m);
    assert_int_equal(marie("run", "killend", ""), 3);
    assert_float_equal(event_time("killend", "module_fault", "killed by signal 9"), 1.0, 1e-9);
    json_t *s = summary("killend");
    assert_string_equal(json_string_value(json_object_get(s, "status")), "failed");
    assert_float_equal(json_number_value(json_object_get(s, "sim_time")), 1.0, 1e-9);
    const char *error = json_string_value(json_object_get(s, "error"));
    assert_non_null(strstr(error, "module 'drive'"));
    assert_non_null(strstr(error, "killed by signal 9"));
    json_decref(s);
}

/* A module silent past its timeout, and one that closes before the end:
   each a fault at the tick it left unanswered, and the run goes on. */
static void test_silent_and_bye(void **state)
{
    (void)state;
    char m[8192];
    snprintf(m, sizeof m,
             "  - {name: drive, command: [%s, --hang-at, 5], rate: 10, timeout: 0.5,\n"
             "     on_fault: continue}\n",
             DRIVE_MODULE);
    scenario("silent", 2, m);
    assert_int_equal(marie("run", "silent", ""), 0);
    assert_float_equal(event_time("silent", "module_fault", "gave no reply within 0.5 s"), 0.5,
                       1e-9);
    snprintf(m, sizeof m,
             "  - {name: drive, command: [%s, --bye-at, 7], rate: 10, on_fault: continue}\n",
             DRIVE_MODULE);
    scenario("bye", 2, m);
    assert_int_equal(marie("run", "bye", ""), 0);
    assert_float_equal(event_time("bye", "module_fault", "closed its connection (bye)"), 0.7, 1e-9);
}

/*
 * The board's registers at a tick (subscribe pmc): the left drive's encoder
 * against the dead-reckoned x, after 2 s straight: 16 motor turns of 2000
 * ticks per wheel turn of 0.2 pi m, 50929.6 ticks per metre (the dead
 * reckoning reads the same encoders, at the cart's cycle).
 */
static void test_pmc_inputs(void **state)
{
    (void)state;
    char m[8192];
    drive(m, sizeof m, ", --log-pmc, 20", 10, 0.05, "end");
    scenario("pmc", 2.5, m);
    assert_int_equal(marie("run", "pmc", ""), 0);
    char *text = slurp("pmc/events.csv");
    const char *at = strstr(text, "module 'drive': pmc 0: axis 0 at ");
    assert_non_null(at);
    long ticks = 0;
    double x = 0;
    assert_int_equal(sscanf(at, "module 'drive': pmc 0: axis 0 at %ld ticks, x %lf m", &ticks, &x),
                     2);
    print_message("axis 0 at %ld ticks, x %.4f m: %.1f ticks/m\n", ticks, x, ticks / x);
    assert_true(x > 0.7);
    assert_float_equal(ticks / x, 16 * 2000 / (0.2 * M_PI), 0.01 * 50929.6);
    free(text);
}

/* An ipc endpoint on a file that is no socket leaves the file alone. */
static void test_endpoint_file(void **state)
{
    (void)state;
    scenario("ep", 1, "  - {name: drive}\n");
    char path[2048], more[4200];
    snprintf(path, sizeof path, "%s/precious.txt", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("keep me\n", f);
    fclose(f);
    snprintf(more, sizeof more, "--endpoint 'ipc://%s'", path);
    assert_int_equal(marie("serve", "ep", more), 2);
    char *err = slurp("ep.err");
    assert_non_null(strstr(err, "precious.txt exists and is not a socket: it is not replaced"));
    free(err);
    char *kept = slurp("precious.txt");
    assert_string_equal(kept, "keep me\n");
    free(kept);
}

/*
 * Nothing listens beyond loopback unless asked: marie serve refuses a
 * tcp:// host that is no loopback address before it binds anything.
 */
static void test_loopback_only(void **state)
{
    (void)state;
    static const char *const refused[] = {"0.0.0.0", "10.1.2.3", "example.com", "[::]", "*"};
    scenario("any", 1, "  - {name: drive}\n");
    for (size_t i = 0; i < sizeof refused / sizeof *refused; i++) {
        char more[128], want[128];
        snprintf(more, sizeof more, "--endpoint 'tcp://%s:5555'", refused[i]);
        assert_int_equal(marie("serve", "any", more), 2);
        char *msg = slurp("any.err");
        snprintf(want, sizeof want, "%s is not a loopback address", refused[i]);
        if (!strstr(msg, want))
            fail_msg("%s: %s", more, msg);
        free(msg);
    }
}

/* A module that is no program is refused before anything runs. */
static void test_no_program(void **state)
{
    (void)state;
    scenario("noprog", 1, "  - {name: drive, command: [./no_such_module]}\n");
    assert_int_equal(marie("run", "noprog", ""), 2);
    char *err = slurp("noprog.err");
    assert_non_null(strstr(err, "noprog.yaml:5:5: module 'drive': cannot start"));
    assert_non_null(strstr(err, "no_such_module: No such file or directory"));
    free(err);
}

/* A message that is not JSON, one over 65536 bytes and a reply with an
   unknown call: each an error reply and a `module` event, and the run goes
   on. */
static void test_malformed(void **state)
{
    (void)state;
    char m[8192];
    snprintf(m, sizeof m, "  - {name: raw, command: [%s], rate: 10}\n", RAW_MODULE);
    scenario("raw", 1, m);
    assert_int_equal(marie("run", "raw", ""), 0);
    char *err = slurp("raw/module-raw.stderr");
    assert_non_null(err);
    assert_string_equal(err, "error malformed\nerror oversized\nerror invalid\n");
    free(err);
    assert_float_equal(event_time("raw", "module", "malformed message refused: not JSON"), 0, 0);
    assert_float_equal(event_time("raw", "module",
                                  "oversized message refused: message of "
                                  "70000 bytes"),
                       0, 0);
    assert_float_equal(event_time("raw", "module", "invalid message refused: calls[0].call"), 0, 0);
    json_t *s = summary("raw");
    assert_string_equal(json_string_value(json_object_get(s, "status")), "completed");
    json_decref(s);
}

/* The C example reaches its last waypoint. */
static void test_example(void **state)
{
    (void)state;
    char path[4200];
    snprintf(path, sizeof path, "%s/traj.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f,
            "world: %s/examples/trajectory/yard.yaml\nduration: 40\nsensors: {log: false}\n"
            "modules:\n  - name: traj\n    command: [%s, --speed, 0.6, --acceleration, 0.5, "
            "--lookahead, 1.2, \"-4,0\", \"-2,1.2\", \"0,1\", \"3,0\", \"5,1.5\"]\n"
            "    robot: cart1\n    rate: 20\n    latency: 0.02\n",
            MARIE_SOURCE_DIR, TRAJ_MODULE);
    fclose(f);
    assert_int_equal(marie("run", "traj", ""), 0);
    json_t *s = summary("traj");
    double x = true_coord(s, "x"), y = true_coord(s, "y");
    print_message("the cart rests at %.3f, %.3f m; the goal is 5, 1.5 m\n", x, y);
    assert_true(hypot(x - 5, y - 1.5) < 0.15);
    assert_true(event_time("traj", "module", "route done") > 10);
    json_decref(s);
}

/* --no-modules refuses a scenario naming module commands; check lists them. */
static void test_refused(void **state)
{
    (void)state;
    char m[8192];
    drive(m, sizeof m, "", 10, 0, "end");
    scenario("refused", 1, m);
    assert_int_equal(marie("run", "refused", "--no-modules"), 2);
    char *err = slurp("refused.err");
    assert_non_null(strstr(err, "refused.yaml:5:5: module 'drive' runs the command"));
    assert_non_null(strstr(err, "--no-modules"));
    free(err);
    char cmd[32768];
    snprintf(cmd, sizeof cmd, "'%s' check '%s/refused.yaml' > '%s/check.txt'", MARIE_EXE, dir, dir);
    assert_int_equal(system(cmd), 0);
    char *out = slurp("check.txt");
    assert_non_null(strstr(out, "modules: 1, 1 started by marie run"));
    assert_non_null(strstr(out, DRIVE_MODULE));
    free(out);
}

/* A module started by hand against a waiting marie serve. */
static void test_by_hand(void **state)
{
    (void)state;
    scenario("hand", 2, "  - {name: drive, rate: 10}\n");
    char cmd[32768];
    snprintf(cmd, sizeof cmd,
             "'%s' serve '%s/hand.yaml' --out '%s/hand' --quiet "
             "--endpoint 'ipc://%s/h.sock' --connect-timeout 20 2>'%s/hand.err' & "
             "MARIE_ENDPOINT='ipc://%s/h.sock' MARIE_MODULE=drive '%s' "
             "--stop-at 0.5 2>'%s/hand.module'; wait $!",
             MARIE_EXE, dir, dir, dir, dir, dir, DRIVE_MODULE, dir);
    assert_int_equal(system(cmd), 0);
    char *err = slurp("hand.err");
    assert_non_null(strstr(err, "waiting for module drive (robot cart1) at ipc://"));
    free(err);
    char *mod = slurp("hand.module");
    assert_string_equal(mod, "drive_module: end completed at 2.000 s\n");
    free(mod);
    json_t *s = summary("hand");
    assert_string_equal(json_string_value(json_object_get(s, "status")), "completed");
    assert_true(true_coord(s, "x") > 0.5);
    json_decref(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_latency),        cmocka_unit_test(test_identical),
        cmocka_unit_test(test_kill_continue),  cmocka_unit_test(test_kill_end),
        cmocka_unit_test(test_malformed),      cmocka_unit_test(test_example),
        cmocka_unit_test(test_refused),        cmocka_unit_test(test_by_hand),
        cmocka_unit_test(test_silent_and_bye), cmocka_unit_test(test_no_program),
        cmocka_unit_test(test_pmc_inputs),     cmocka_unit_test(test_endpoint_file),
        cmocka_unit_test(test_loopback_only),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
