/*
 * plugin.c - controller plugins: the shared objects a scenario names under
 * robots.NAME.controllers, loaded into the instance and run as controllers
 * on its clock (sim.h, "controller plugins"; docs/scenario.md).
 *
 * Each is opened with dlopen(RTLD_NOW | RTLD_LOCAL): every symbol it needs
 * is bound at once (a plugin calling a function the program does not have
 * fails here, not in the middle of a run), and its own symbols stay out of
 * the way of other plugins'. Its calls into marie resolve in the program,
 * which exports them.
 */
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sim_priv.h"

typedef int (*plugin_init_fn)(const sim_plugin_info *info, void **ctx, char *err,
                              size_t errlen);
typedef void (*plugin_fini_fn)(void *ctx);

/* The entry's place in the scenario, for messages. */
static int where(char *buf, size_t len, const sim_scenario *sc, const sim_plugin_entry *e)
{
    return snprintf(buf, len, "%s:%d:%d: plugin %s", sc->path, e->line, e->col, e->path);
}

/* A readable regular file, or -1 with the located reason. */
static int check_file(const sim_scenario *sc, const sim_plugin_entry *e, char *err,
                      size_t errlen)
{
    char at[WORLD_PATH_MAX * 2 + 64];
    where(at, sizeof at, sc, e);
    struct stat st;
    if (stat(e->path, &st)) {
        snprintf(err, errlen, "%s: %s", at,
                 errno == ENOENT ? "no such file" : strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: not a regular file (a plugin is a shared object)", at);
        return -1;
    }
    if (access(e->path, R_OK)) {
        snprintf(err, errlen, "%s: cannot be read: %s", at, strerror(errno));
        return -1;
    }
    return 0;
}

int sim_scenario_check_plugins(const sim_scenario *sc, char *err, size_t errlen)
{
    for (int i = 0; sc && i < sc->nrobots; i++)
        for (int k = 0; k < sc->robots[i].nplugins; k++)
            if (check_file(sc, &sc->robots[i].plugins[k], err, errlen))
                return -1;
    return 0;
}

/* The controller's name: the object's file name, as events and messages show it. */
static void plugin_name(char *buf, size_t len, const char *path)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    size_t n = strlen(base);
    n = n < len ? n : len - 1;
    memcpy(buf, base, n);
    buf[n] = '\0';
}

/* Loads one entry's object, starts it and adds it as a controller of robot. */
static sim_status load_one(sim_instance *s, const sim_robot_script *rs,
                           const sim_plugin_entry *e, char *err, size_t errlen)
{
    const sim_scenario *sc = s->sc;
    char at[WORLD_PATH_MAX * 2 + 64];
    where(at, sizeof at, sc, e);
    if (!s->def.plugins) {
        snprintf(err, errlen, "%s refused (--no-plugins)", at);
        return SIM_E_PLUGIN;
    }
    if (check_file(sc, e, err, errlen))
        return SIM_E_PLUGIN;
    /* What sim_add_controller() would refuse, refused before any of its code runs. */
    double max_rate = (double)SIM_NS / (double)s->dt;
    if (e->rate > max_rate) {
        snprintf(err, errlen, "%s: rate %g Hz is above the physics rate %g Hz", at, e->rate,
                 max_rate);
        return SIM_E_PLUGIN;
    }
    dlerror();
    void *h = dlopen(e->path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *why = dlerror();
        snprintf(err, errlen, "%s: cannot be loaded: %s", at, why ? why : "dlopen failed");
        return SIM_E_PLUGIN;
    }
    /* Kept from here on, closed by sim_destroy whatever happens next. */
    s->plugins[s->nplugins++] = h;

    static const char *const needed[] = {"marie_controller_abi", "marie_controller_init",
                                         "marie_controller_step"};
    void *sym[3];
    for (int i = 0; i < 3; i++) {
        dlerror();
        sym[i] = dlsym(h, needed[i]);
        if (!sym[i] || dlerror()) {
            snprintf(err, errlen, "%s: no symbol %s (a controller plugin exports "
                     "marie_controller_abi, marie_controller_init, marie_controller_step and "
                     "optionally marie_controller_fini: sim.h)", at, needed[i]);
            return SIM_E_PLUGIN;
        }
    }
    int abi = *(const int *)sym[0];
    if (abi != SIM_PLUGIN_ABI) {
        snprintf(err, errlen, "%s: built for plugin ABI %d, this marie has ABI %d: rebuild it "
                 "against this marie's sim.h", at, abi, SIM_PLUGIN_ABI);
        return SIM_E_PLUGIN;
    }
    plugin_init_fn init;
    sim_controller_fn step;
    plugin_fini_fn fini;
    /* POSIX makes a data pointer from dlsym callable; C has no cast for it. */
    memcpy(&init, &sym[1], sizeof init);
    memcpy(&step, &sym[2], sizeof step);
    void *f = dlsym(h, "marie_controller_fini");
    memcpy(&fini, &f, sizeof fini);

    sim_plugin_info info = {.abi = SIM_PLUGIN_ABI, .path = e->path, .robot = rs->robot,
                            .robot_name = s->w->robots[rs->robot].name, .rate = e->rate,
                            .latency = e->latency, .args = &e->args, .instance = s};
    void *ctx = NULL;
    char msg[1024] = "";
    if (init(&info, &ctx, msg, sizeof msg)) {
        snprintf(err, errlen, "%s: init failed: %s", at, msg[0] ? msg : "(it gave no reason)");
        return SIM_E_PLUGIN;
    }
    if (s->status) {
        /* init stopped the instance through sim_fail(). */
        if (fini)
            fini(ctx);
        snprintf(err, errlen, "%s: init failed: %s", at, s->error);
        return SIM_E_PLUGIN;
    }
    char name[64];
    plugin_name(name, sizeof name, e->path);
    sim_controller_def def = sim_controller_default_def();
    def.name = name;
    def.robot = rs->robot;
    def.rate = e->rate;
    def.phase = e->phase;
    def.latency = e->latency;
    def.truth = e->truth;
    def.step = step;
    def.ctx = ctx;
    def.fini = fini;
    sim_status st = sim_add_controller(s, &def, NULL, msg, sizeof msg);
    if (st) {
        if (fini)
            fini(ctx);
        snprintf(err, errlen, "%s: %s", at, msg);
        return SIM_E_PLUGIN;
    }
    return SIM_OK;
}

sim_status sim_plugins_load(sim_instance *s, char *err, size_t errlen)
{
    const sim_scenario *sc = s->sc;
    if (!s->script || !sc)
        return SIM_OK;
    int total = 0;
    for (int i = 0; i < sc->nrobots; i++)
        total += sc->robots[i].nplugins;
    if (!total)
        return SIM_OK;
    if (!(s->plugins = calloc((size_t)total, sizeof *s->plugins))) {
        snprintf(err, errlen, "out of memory");
        return SIM_E_NOMEM;
    }
    for (int i = 0; i < sc->nrobots; i++) {
        const sim_robot_script *rs = &sc->robots[i];
        if (rs->nplugins && (rs->robot < 0 || rs->robot >= s->nrobots)) {
            snprintf(err, errlen, "%s:%d:%d: robot '%s' is not bound to the world (call "
                     "sim_scenario_bind)", sc->path, rs->line, rs->col, rs->name);
            return SIM_E_INPUT;
        }
        for (int k = 0; k < rs->nplugins; k++) {
            sim_status st = load_one(s, rs, &rs->plugins[k], err, errlen);
            if (st)
                return st;
        }
    }
    return SIM_OK;
}

void sim_plugins_unload(sim_instance *s)
{
    for (int i = 0; i < s->nplugins; i++)
        dlclose(s->plugins[i]);
    free(s->plugins);
    s->plugins = NULL;
    s->nplugins = 0;
}
