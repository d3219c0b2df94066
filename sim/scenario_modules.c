/*
 * scenario_modules.c - a scenario's `modules:`: the processes that drive
 * its robots over the module protocol (docs/protocol.md), each with its
 * command (or none: started by hand), robot, rate, latency, phase, reply
 * timeout and what a fault of it does to the run.
 */
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "modules_priv.h"
#include "scenario_priv.h"

/* Longest word of a command, bytes. */
#define MODULE_WORD_MAX 4096
/* Most words of a command. */
#define MODULE_WORDS_MAX 256

/* A first word ./x or ../x is x beside the scenario file. */
static char *command_word(const char *scenario, const char *word, bool first)
{
    if (!first || !(strncmp(word, "./", 2) == 0 || strncmp(word, "../", 3) == 0))
        return strdup(word);
    char tmp[WORLD_PATH_MAX];
    snprintf(tmp, sizeof tmp, "%s", scenario);
    const char *dir = dirname(tmp);
    size_t len = strlen(dir) + strlen(word) + 2;
    char *out = malloc(len);
    if (out)
        snprintf(out, len, "%s/%s", dir, word[1] == '/' ? word + 2 : word);
    return out;
}

static int parse_command(yaml_doc *c, const yaml_node *n, const char *scenario, sim_module_entry *e)
{
    if (yaml_expect_seq(c, n, "command"))
        return -1;
    if (n->n < 1 || n->n > MODULE_WORDS_MAX)
        return yaml_error(c, n, "'command' has %d words: 1..%d", n->n, MODULE_WORDS_MAX);
    e->argv = calloc((size_t)n->n + 1, sizeof *e->argv);
    if (!e->argv)
        return yaml_error(c, n, "out of memory");
    for (int i = 0; i < n->n; i++) {
        const yaml_node *w = n->item[i];
        if (w->kind != YAML_SCALAR)
            return yaml_error(c, w, "'command' word %d must be a string", i);
        size_t len = strlen(w->text);
        if (len == 0 || len >= MODULE_WORD_MAX)
            return yaml_error(c, w, "'command' word %d has %zu bytes: 1..%d", i, len,
                              MODULE_WORD_MAX - 1);
        if (!(e->argv[i] = command_word(scenario, w->text, i == 0)))
            return yaml_error(c, w, "out of memory");
        e->argc = i + 1;
    }
    return 0;
}

static int parse_entry(yaml_doc *c, const yaml_node *m, const char *scenario, sim_module_entry *e)
{
    static const char *const keys[] = {"name",  "command", "robot",    "rate", "latency",
                                       "phase", "timeout", "on_fault", NULL};
    e->line = m->line;
    e->col = m->col;
    e->rate = 10;
    e->timeout = 10;
    e->robot_index = -1;
    if (yaml_expect_map(c, m, "modules entry") || yaml_check_keys(c, m, "a module", keys))
        return -1;
    const yaml_node *n;
    if (!(n = yaml_get(m, "name")))
        return yaml_error(c, m, "a module needs 'name'");
    if (yaml_string(c, n, "name", e->name, sizeof e->name))
        return -1;
    for (const char *p = e->name; *p; p++)
        if (!(*p == '_' || *p == '-' || *p == '.' || (*p >= '0' && *p <= '9') ||
              (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z')) ||
            (p == e->name && *p == '.'))
            return yaml_error(c, n,
                              "module name '%s': letters, digits, '_', '-' and '.' "
                              "only, not starting with '.' (it names a file)",
                              e->name);
    if ((n = yaml_get(m, "command")) && parse_command(c, n, scenario, e))
        return -1;
    if ((n = yaml_get(m, "robot")) && yaml_string(c, n, "robot", e->robot, sizeof e->robot))
        return -1;
    if ((n = yaml_get(m, "rate")) && sim_number_in(c, n, "rate", 1e-3, 1e5, &e->rate))
        return -1;
    if ((n = yaml_get(m, "latency"))) {
        if (yaml_number(c, n, "latency", &e->latency))
            return -1;
        if (e->latency < 0 || e->latency >= 10)
            return yaml_error(c, n, "'latency' is %g s, outside 0..10 s (10 excluded)", e->latency);
    }
    if ((n = yaml_get(m, "phase")) && sim_number_in(c, n, "phase", 0, 1e7, &e->phase))
        return -1;
    if ((n = yaml_get(m, "timeout")) && sim_number_in(c, n, "timeout", 1e-3, 86400, &e->timeout))
        return -1;
    if ((n = yaml_get(m, "on_fault"))) {
        char word[16];
        if (yaml_string(c, n, "on_fault", word, sizeof word) ||
            (strcmp(word, "end") && strcmp(word, "continue")))
            return yaml_error(c, n, "'on_fault' must be end or continue");
        e->on_fault_continue = !strcmp(word, "continue");
    }
    return 0;
}

int sim_scenario_parse_modules(yaml_doc *c, const yaml_node *n, sim_scenario *sc)
{
    if (yaml_is_null(n))
        return 0;
    if (yaml_expect_seq(c, n, "modules"))
        return -1;
    /* Every entry counted from the start: a half-built one is freed too. */
    sc->modules = calloc((size_t)(n->n ? n->n : 1), sizeof *sc->modules);
    if (!sc->modules)
        return yaml_error(c, n, "out of memory");
    sc->nmodules = n->n;
    for (int i = 0; i < n->n; i++) {
        if (parse_entry(c, n->item[i], sc->path, &sc->modules[i]))
            return -1;
        for (int k = 0; k < i; k++)
            if (!strcmp(sc->modules[k].name, sc->modules[i].name))
                return yaml_error(c, n->item[i],
                                  "a second module named '%s' (the first at "
                                  "line %d)",
                                  sc->modules[i].name, sc->modules[k].line);
    }
    return 0;
}

void sim_scenario_free_modules(sim_scenario *sc)
{
    for (int i = 0; sc->modules && i < sc->nmodules; i++) {
        for (int k = 0; k < sc->modules[i].argc; k++)
            free(sc->modules[i].argv[k]);
        free(sc->modules[i].argv);
    }
    free(sc->modules);
    sc->modules = NULL;
    sc->nmodules = 0;
}

int sim_scenario_bind_modules(sim_scenario *sc, const world_db *w, char *err, size_t errlen)
{
    for (int i = 0; i < sc->nmodules; i++) {
        sim_module_entry *e = &sc->modules[i];
        if (!e->robot[0]) {
            if (w->nrobots != 1) {
                snprintf(err, errlen,
                         "%s:%d:%d: module '%s' names no robot, and the world %s "
                         "has %d: say which (robot: NAME)",
                         sc->path, e->line, e->col, e->name, sc->world, w->nrobots);
                return -1;
            }
            e->robot_index = 0;
            continue;
        }
        e->robot_index = world_find_robot(w, e->robot);
        if (e->robot_index < 0) {
            snprintf(err, errlen, "%s:%d:%d: module '%s': robot '%s' is not in the world %s",
                     sc->path, e->line, e->col, e->name, e->robot, sc->world);
            return -1;
        }
    }
    return 0;
}
