/*
 * repl.c - the interpreter of `marie repl`: the session (a world or a
 * scenario, its instance, the journal of what changed it), the splitting of
 * a line into words, the table of commands with their help, and the helpers
 * the commands share to read their arguments and to word their errors. The
 * commands themselves are in repl_robot.c (robots, sensors, time, frames),
 * repl_cart.c (virtual cart and PMC) and repl_state.c (save and load).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_priv.h"
#include "repl_priv.h"

/* --- messages and arguments ------------------------------------------------- */

static int vfail(repl_session *rs, int code, bool form, const char *fmt, va_list ap)
{
    const repl_cmd *c = rs->cmd;
    int n = snprintf(rs->err, sizeof rs->err, "%s: ", c ? c->name : "repl");
    if (n < 0 || (size_t)n >= sizeof rs->err)
        return code;
    int m = vsnprintf(rs->err + n, sizeof rs->err - (size_t)n, fmt, ap);
    if (m < 0 || (size_t)(n + m) >= sizeof rs->err || !form || !c)
        return code;
    n += m;
    snprintf(rs->err + n, sizeof rs->err - (size_t)n, c->units ? " (%s: %s)" : " (%s)", c->form,
             c->units);
    return code;
}

int repl_usage(repl_session *rs, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(rs, REPL_E_USAGE, true, fmt, ap);
    va_end(ap);
    return rc;
}

int repl_fail(repl_session *rs, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(rs, code, false, fmt, ap);
    va_end(ap);
    return rc;
}

int repl_nargs(repl_session *rs, int argc, int lo, int hi)
{
    int n = argc - 1;
    if (n < lo)
        return repl_usage(rs, "too few arguments: %d given", n);
    if (n > hi)
        return repl_usage(rs, "too many arguments: %d given", n);
    return REPL_OK;
}

int repl_number(repl_session *rs, const char *what, const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end)
        return repl_usage(rs, "%s '%s' is not a number", what, s);
    if (errno == ERANGE || !isfinite(v))
        return repl_usage(rs, "%s '%s' is not a finite number", what, s);
    *out = v;
    return REPL_OK;
}

int repl_integer(repl_session *rs, const char *what, const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 0);
    if (end == s || *end || errno)
        return repl_usage(rs, "%s '%s' is not a whole number", what, s);
    if (v < lo || v > hi)
        return repl_usage(rs, "%s %ld is outside %ld..%ld", what, v, lo, hi);
    *out = v;
    return REPL_OK;
}

int repl_robot(repl_session *rs, const char *s, int *robot)
{
    *robot = sim_robot_find(rs->s, s);
    if (*robot >= 0)
        return REPL_OK;
    char names[512] = "";
    size_t n = 0;
    for (int i = 0; i < sim_robot_count(rs->s) && n < sizeof names; i++)
        n += (size_t)snprintf(names + n, sizeof names - n, "%s%s", i ? ", " : "",
                              sim_robot_name(rs->s, i));
    return repl_usage(rs, "ROBOT '%s' is no robot of %s (robots: %s)", s, rs->w.path,
                      *names ? names : "none");
}

const char *repl_sensor_name(const repl_session *rs, int robot, int sensor)
{
    const world_sensor_def *d = sensors_def(sim_sensors(rs->s), robot, sensor);
    return d ? d->name : NULL;
}

int repl_sensor(repl_session *rs, int robot, const char *s, int *sensor)
{
    *sensor = sim_sensor_find(rs->s, robot, s);
    if (*sensor >= 0)
        return REPL_OK;
    return repl_usage(rs, "SENSOR '%s' is no sensor of %s ('sensors %s' lists them)", s,
                      sim_robot_name(rs->s, robot), sim_robot_name(rs->s, robot));
}

int repl_named(repl_session *rs, int argc, char **argv, const char *const *names, const char **vals)
{
    int n = 0;
    while (names[n])
        vals[n++] = NULL;
    int next = 0;
    for (int i = 1; i < argc; i++) {
        const char *eq = strchr(argv[i], '=');
        int k = -1;
        if (eq) {
            for (int j = 0; j < n && k < 0; j++)
                if (strlen(names[j]) == (size_t)(eq - argv[i]) &&
                    !strncmp(names[j], argv[i], (size_t)(eq - argv[i])))
                    k = j;
            if (k < 0)
                return repl_usage(rs, "no argument called '%.*s'", (int)(eq - argv[i]), argv[i]);
        } else {
            while (next < n && vals[next])
                next++;
            if (next == n)
                return repl_usage(rs, "too many arguments at '%s'", argv[i]);
            k = next;
        }
        if (vals[k])
            return repl_usage(rs, "%s given twice", names[k]);
        vals[k] = eq ? eq + 1 : argv[i];
    }
    return REPL_OK;
}

int repl_sim_error(repl_session *rs, sim_status st, const char *err)
{
    if (sim_state(rs->s) != SIM_OK)
        return repl_fail(rs, REPL_E_RUNTIME, "the simulation stopped (%s): %s",
                         sim_status_name(sim_state(rs->s)), sim_error(rs->s));
    return repl_fail(rs, st == SIM_E_RUNTIME || st == SIM_E_NOMEM ? REPL_E_RUNTIME : REPL_E_USAGE,
                     "%s", err && *err ? err : sim_status_name(st));
}

/* --- help, log, quit ------------------------------------------------------ */

static void print_help_of(const repl_cmd *c, FILE *out)
{
    fprintf(out, "%s\n", c->form);
    if (c->units)
        fprintf(out, "  units: %s\n", c->units);
    fprintf(out, "%s", c->help);
}

static int cmd_help(repl_session *rs, int argc, char **argv, FILE *out)
{
    int rc = repl_nargs(rs, argc, 0, 1);
    if (rc)
        return rc;
    if (argc == 2) {
        const repl_cmd *c = repl_find_command(argv[1]);
        if (!c)
            return repl_usage(rs, "COMMAND '%s' is no command ('help' lists them)", argv[1]);
        print_help_of(c, out);
        return REPL_OK;
    }
    fprintf(out, "Commands (lengths m, times s, angles degrees; 'help COMMAND' for one):\n");
    for (const repl_cmd *c = repl_commands; c->name; c++)
        fprintf(out, "  %s\n", c->form);
    return REPL_OK;
}

static int cmd_log(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)out;
    int rc = repl_nargs(rs, argc, 1, 1);
    if (rc)
        return rc;
    if (strcmp(argv[1], "on") && strcmp(argv[1], "off"))
        return repl_usage(rs, "'%s' is neither on nor off", argv[1]);
    rs->log = !strcmp(argv[1], "on");
    return REPL_OK;
}

static int cmd_quit(repl_session *rs, int argc, char **argv, FILE *out)
{
    (void)argv;
    (void)out;
    int rc = repl_nargs(rs, argc, 0, 0);
    if (!rc)
        rs->quit = true;
    return rc;
}

/* --- the table -------------------------------------------------------------- */

const repl_cmd repl_commands[] = {
    {"place", "place ROBOT X Y YAW", "m m degrees",
     "  Moves ROBOT to (X, Y) heading YAW, at rest; refused where its outline would\n"
     "  leave the floor or meet an obstacle or another robot. The virtual cart's\n"
     "  dead-reckoned and commanded pose are set to the same pose.\n",
     repl_cmd_place, true},
    {"mount", "mount ROBOT NAME LIKE X Y Z YAW [PITCH] [RATE]", "- - - m m m degrees degrees Hz",
     "  Mounts a sensor called NAME on ROBOT at (X, Y, Z) in the robot frame,\n"
     "  heading YAW: LIKE is a sensor kind (ideal, laser, sonar, collision,\n"
     "  gridline, transponder), with that kind's defaults, or the name of one of\n"
     "  the robot's sensors, whose settings are copied. It samples from the next\n"
     "  instant on at RATE (default: LIKE's).\n",
     repl_cmd_mount, true},
    {"unmount", "unmount ROBOT SENSOR", NULL,
     "  Unmounts a sensor: it stops sampling; its slot is not reused.\n", repl_cmd_unmount, true},
    {"sensors", "sensors ROBOT", NULL,
     "  Lists the robot's mounted sensors: slot, name, kind, pose in the robot\n"
     "  frame (m, degrees) and rate (Hz).\n",
     repl_cmd_sensors, false},
    {"read", "read ROBOT [SENSOR|PREFIX*] [--json]", NULL,
     "  Prints the latest reading of one sensor, of those whose names start with\n"
     "  PREFIX (sonar* for the ring), or of every sensor of ROBOT, as\n"
     "  `marie sense` prints it (SI, angles in radians); --json: one JSON array,\n"
     "  an object per reading, as `marie sense --json`. A sensor samples at its\n"
     "  own rate: step the clock to have a reading (t < 0 before the first).\n",
     repl_cmd_read, false},
    {"truth", "truth ROBOT [--json]", NULL,
     "  Prints the robot's ground truth as of the last physics step: pose, speed,\n"
     "  yaw rate, steering, motor speeds, encoders, bumpers (text in m, degrees;\n"
     "  JSON in SI, radians).\n",
     repl_cmd_truth, false},
    {"step", "step [DURATION]", "s",
     "  Runs the clock on by DURATION (default one physics step).\n", repl_cmd_step, true},
    {"run", "run until TIME | run until event NAME [TIMEOUT]", "s",
     "  Runs the clock to TIME, or until an event of kind NAME (bumper,\n"
     "  following_error, segment_complete, limit, invalid_command, script,\n"
     "  controller, ...) is logged, for at most TIMEOUT more seconds (default 60).\n",
     repl_cmd_run, true},
    {"time", "time", NULL, "  Prints the simulated time (s) and the physics step (s).\n",
     repl_cmd_time, false},
    {"bicycle", "bicycle ROBOT LENGTH VELOCITY ACCELERATION CURVATURE [CURVATURE_RATE]",
     "m m/s m/s^2 1/m 1/(m s)",
     "  Gives the virtual cart a bicycle segment (vcart_bicycle): LENGTH of path\n"
     "  at VELOCITY (signed) reached at ACCELERATION, curvature ramped to\n"
     "  CURVATURE at CURVATURE_RATE (0 or absent: the cart's limit). Arguments by\n"
     "  position or by name (length=, velocity=, acceleration=, curvature=,\n"
     "  curvature_rate=).\n",
     repl_cmd_bicycle, true},
    {"wheelchair", "wheelchair ROBOT LENGTH VELOCITY ACCELERATION TURN_RATE [TURN_ACCEL] [ANGLE]",
     "m m/s m/s^2 degrees/s degrees/s^2 degrees",
     "  Gives the virtual cart a wheelchair segment (vcart_wheelchair): the same\n"
     "  motion as a yaw rate; with VELOCITY 0, ANGLE is the heading change\n"
     "  asked. By position or by name (length=, velocity=, acceleration=,\n"
     "  turn_rate=, turn_accel=, angle=).\n",
     repl_cmd_wheelchair, true},
    {"stop", "stop ROBOT [ACCELERATION]", "m/s^2",
     "  Smooth stop where the cart is (vcart_stop), at ACCELERATION (default the\n"
     "  cart's largest).\n",
     repl_cmd_stop, true},
    {"reset", "reset ROBOT [front|rear|left|right|bumpers|following|all]", NULL,
     "  Clears latched exceptions of the virtual cart (default all); a bumper\n"
     "  still pressed stays latched.\n",
     repl_cmd_reset, true},
    {"status", "status ROBOT [--json]", NULL,
     "  The virtual cart: mode (moving, idle, detached), segment (speed,\n"
     "  curvature, path left), exceptions, bumpers, and its dead-reckoned pose.\n",
     repl_cmd_status, false},
    {"pmc", "pmc ROBOT AXIS CALL [ARG]...", NULL,
     "  One call of the PMC driver (pmc.h) on axis AXIS (0 left drive, 1 right\n"
     "  drive, 2 steering; 'all' for start), arguments by position or NAME=VALUE,\n"
     "  in the driver's units (ticks, ticks/s, ticks/s^2, s):\n"
     "    set_filter kp ki kd il derivative_interval\n"
     "    get_filter\n"
     "    load_trajectory mode(position|velocity) acceleration velocity [position]\n"
     "                    [relative(0|1)]\n"
     "    start            (the axis, or 'all': axes 0, 1 and 2 at once)\n"
     "    stop [kind(smooth|abrupt|motor_off)]\n"
     "    define_home | set_index_position | read_index_position\n"
     "    set_breakpoint position [relative(0|1)]\n"
     "    set_position_error_limit ticks [stop(0|1)]\n"
     "    read_position | read_desired_position | read_velocity\n"
     "    read_desired_velocity | read_integration_sum | read_output | read_status\n"
     "    reset_status [bits]  (default every interrupt bit, 0x7e)\n"
     "  The virtual cart commands the same axes every cycle: detach it first\n"
     "  ('pmc ROBOT all detach') to drive the board alone.\n",
     repl_cmd_pmc, true},
    {"regs", "regs ROBOT", NULL,
     "  Each axis's LM628 registers and status byte, in the chip's units (counts,\n"
     "  counts/sample x 2^16, ...) and in SI (motor rad and rad/s; wheel m and m/s\n"
     "  for the drives, knuckle degrees for the steering).\n",
     repl_cmd_regs, false},
    {"render", "render VIEW FILE.png [ROBOT] [WIDTHxHEIGHT]", NULL,
     "  Draws the instance now (top, chase, fixed or sensors view; followed\n"
     "  ROBOT, default the first; default 640x480) to a PNG file; an existing\n"
     "  file is not overwritten.\n",
     repl_cmd_render, false},
    {"save", "save FILE", NULL,
     "  Writes the instance's state to FILE (not overwriting one): the world or\n"
     "  scenario it was made of, with a digest of its files, and every command\n"
     "  that changed it, which the simulation's determinism turns back into\n"
     "  the same state, bit for bit.\n",
     repl_cmd_save, false},
    {"load", "load FILE", NULL,
     "  Puts the instance in the state saved in FILE; refused for a file saved\n"
     "  from another world or scenario, or one changed since.\n",
     repl_cmd_load, false},
    {"log", "log on|off", NULL,
     "  With on, events (script steps, bumpers, segment ends, ...) are printed\n"
     "  as they happen: 'event T ROBOT KIND: DETAIL'.\n",
     cmd_log, false},
    {"help", "help [COMMAND]", NULL, "  The commands, or one command's form, units and use.\n",
     cmd_help, false},
    {"quit", "quit", NULL, "  Ends the session (so does end of input).\n", cmd_quit, false},
    {NULL, NULL, NULL, NULL, NULL, false},
};

const repl_cmd *repl_find_command(const char *name)
{
    for (const repl_cmd *c = repl_commands; c->name; c++)
        if (!strcmp(c->name, name))
            return c;
    return NULL;
}

/* --- lines ------------------------------------------------------------------- */

/* Splits buf in place into words; -1 for an open quote or too many words. */
static int split(char *buf, char **argv, int *argc, char *err, size_t errlen)
{
    int n = 0;
    char *p = buf;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')
            p++;
        if (!*p || *p == '#')
            break;
        if (n == REPL_ARGS_MAX) {
            snprintf(err, errlen, "more than %d words on the line", REPL_ARGS_MAX);
            return -1;
        }
        if (*p == '"') {
            char *end = strchr(p + 1, '"');
            if (!end) {
                snprintf(err, errlen, "a quote opened at column %d is not closed",
                         (int)(p - buf) + 1);
                return -1;
            }
            *end = '\0';
            argv[n++] = p + 1;
            p = end + 1;
            continue;
        }
        argv[n++] = p;
        while (*p && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n')
            p++;
        if (*p)
            *p++ = '\0';
    }
    *argc = n;
    return 0;
}

static int journal_add(repl_session *rs, const char *line)
{
    if (rs->njournal == rs->capjournal) {
        int cap = rs->capjournal ? 2 * rs->capjournal : 32;
        char **j = realloc(rs->journal, sizeof *j * (size_t)cap);
        if (!j)
            return -1;
        rs->journal = j;
        rs->capjournal = cap;
    }
    char *copy = strdup(line);
    if (!copy)
        return -1;
    copy[strcspn(copy, "\r\n")] = '\0';
    rs->journal[rs->njournal++] = copy;
    return 0;
}

int repl_exec(repl_session *rs, const char *line, FILE *out)
{
    char buf[REPL_LINE_MAX];
    char *argv[REPL_ARGS_MAX + 1];
    int argc;
    rs->cmd = NULL;
    rs->err[0] = '\0';
    if (strlen(line) >= sizeof buf)
        return repl_fail(rs, REPL_E_USAGE, "a line is at most %d characters", REPL_LINE_MAX - 1);
    strcpy(buf, line);
    char why[256];
    if (split(buf, argv, &argc, why, sizeof why))
        return repl_fail(rs, REPL_E_USAGE, "%s", why);
    if (argc == 0)
        return REPL_OK;
    argv[argc] = NULL;
    const repl_cmd *c = repl_find_command(argv[0]);
    if (!c)
        return repl_fail(rs, REPL_E_USAGE, "'%s' is no command ('help' lists them)", argv[0]);
    rs->cmd = c;
    rs->out = out;
    rs->unchanged = false;
    int rc = c->run(rs, argc, argv, out);
    fflush(out);
    if (!rc && c->journal && !rs->unchanged && journal_add(rs, line))
        return repl_fail(rs, REPL_E_RUNTIME, "out of memory");
    return rc;
}

/* --- the session ----------------------------------------------------------- */

/* Events as they happen, while `log on`. */
static int on_event(void *ctx, sim_instance *s, const sim_event *ev, char *err, size_t errlen)
{
    (void)err;
    (void)errlen;
    repl_session *rs = ctx;
    if (rs->log && !rs->replaying && rs->out)
        fprintf(rs->out, "event %.6f %s %s: %s\n", ev->t,
                ev->robot >= 0 ? sim_robot_name(s, ev->robot) : "-", ev->kind,
                ev->detail ? ev->detail : "");
    return 0;
}

/* The events writer of the session's instance. */
static int attach_events(repl_session *rs, char *err, size_t errlen)
{
    sim_writer_def wd = {.name = "repl events", .ctx = rs, .on_event = on_event};
    rs->events = sim_writer_create(&wd);
    if (!rs->events || sim_attach_writer(rs->s, rs->events, err, errlen)) {
        snprintf(err, errlen, "out of memory");
        return REPL_E_RUNTIME;
    }
    return REPL_OK;
}

/* The instance of the session's world and scenario, with the events writer. */
static int make_instance(repl_session *rs, bool has_seed, uint64_t seed, char *err, size_t errlen)
{
    sim_def def = sim_default_def();
    def.has_seed = has_seed;
    def.seed = seed;
    sim_status st =
        sim_create(&rs->w, rs->has_scenario ? &rs->sc : NULL, &def, &rs->s, err, errlen);
    if (st)
        return st == SIM_E_NOMEM || st == SIM_E_RUNTIME ? REPL_E_RUNTIME : REPL_E_USAGE;
    return attach_events(rs, err, errlen);
}

/* The world and scenario are copied by value: the session only reads them,
   and their storage stays the caller's (attached: never freed here). */
int repl_attach(repl_session *rs, sim_instance *s, const world_db *w, const sim_scenario *sc,
                const char *path, char *err, size_t errlen)
{
    memset(rs, 0, sizeof *rs);
    rs->attached = true;
    snprintf(rs->source, sizeof rs->source, "%s", path);
    rs->w = *w;
    rs->has_world = true;
    if (sc)
        rs->sc = *sc;
    rs->has_scenario = sc != NULL;
    rs->s = s;
    return attach_events(rs, err, errlen);
}

int repl_open(repl_session *rs, const char *path, bool has_seed, uint64_t seed, char *err,
              size_t errlen)
{
    memset(rs, 0, sizeof *rs);
    rs->has_seed = has_seed;
    rs->seed = seed;
    if (strlen(path) >= sizeof rs->source) {
        snprintf(err, errlen, "%s: the path is longer than %d characters", path,
                 WORLD_PATH_MAX - 1);
        return REPL_E_USAGE;
    }
    strcpy(rs->source, path);
    if (cmd_is_scenario(path)) {
        if (sim_scenario_load(path, &rs->sc, err, errlen))
            return REPL_E_USAGE;
        rs->has_scenario = true;
        if (sim_scenario_load_world(&rs->sc, &rs->w, err, errlen)) {
            repl_close(rs);
            return REPL_E_USAGE;
        }
        rs->has_world = true;
        if (sim_scenario_bind(&rs->sc, &rs->w, err, errlen)) {
            repl_close(rs);
            return REPL_E_USAGE;
        }
    } else if (world_load(path, &rs->w, err, errlen)) {
        return REPL_E_USAGE;
    } else {
        rs->has_world = true;
    }
    int rc = make_instance(rs, has_seed, seed, err, errlen);
    if (rc)
        repl_close(rs);
    return rc;
}

void repl_close(repl_session *rs)
{
    if (!rs->attached)
        sim_destroy(rs->s);
    sim_writer_destroy(rs->events);
    rs->s = NULL;
    rs->events = NULL;
    if (rs->has_scenario && !rs->attached)
        sim_scenario_free(&rs->sc);
    rs->has_scenario = false;
    if (rs->has_world && !rs->attached)
        world_free(&rs->w);
    rs->has_world = false;
    for (int i = 0; i < rs->njournal; i++)
        free(rs->journal[i]);
    free(rs->journal);
    rs->journal = NULL;
    rs->njournal = rs->capjournal = 0;
}

void repl_renew_begin(repl_session *rs, repl_saved *old)
{
    *old = (repl_saved){rs->s, rs->events, rs->journal, rs->njournal, rs->capjournal};
    rs->s = NULL;
    rs->events = NULL;
    rs->journal = NULL;
    rs->njournal = rs->capjournal = 0;
}

int repl_renew_make(repl_session *rs)
{
    char err[1024];
    int rc = make_instance(rs, rs->has_seed, rs->seed, err, sizeof err);
    return rc ? repl_fail(rs, rc, "%s", err) : REPL_OK;
}

/* Frees the journal and instance of one side. */
static void drop(sim_instance *s, sim_writer *events, char **journal, int n)
{
    sim_writer_destroy(events);
    sim_destroy(s);
    for (int i = 0; i < n; i++)
        free(journal[i]);
    free(journal);
}

void repl_renew_end(repl_session *rs, repl_saved *old, bool keep_new)
{
    if (keep_new) {
        drop(old->s, old->events, old->journal, old->njournal);
        return;
    }
    drop(rs->s, rs->events, rs->journal, rs->njournal);
    rs->s = old->s;
    rs->events = old->events;
    rs->journal = old->journal;
    rs->njournal = old->njournal;
    rs->capjournal = old->capjournal;
}
