/*
 * world_load.c - world files: materials, floor, obstacles and robots, with
 * the robot types they name looked up beside the world or in the database.
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "world_load_priv.h"

#define C_MAX WORLD_COORD_MAX

/* What the world reader carries besides the document. */
typedef struct loader {
    yaml_doc *doc;
    world_db *w;
    char dir[WORLD_PATH_MAX]; /* directory of the world file */
    yaml_names materials, regions, obstacles, robots, transponders; /* name -> index */
} loader;

static const yaml_field material_fields[] = {
    {"sound_reflectivity", offsetof(world_material, sound_reflectivity), 'd', 0, 1, false, 1},
    {"sound_roughness", offsetof(world_material, sound_roughness), 'd', 0, 1, false, 1},
    {"light_reflectivity", offsetof(world_material, light_reflectivity), 'd', 0, 1, false, 1},
    {"friction", offsetof(world_material, friction), 'd', 0, 10, false, 1},
    {"tyre_slip_stiffness", offsetof(world_material, tyre_slip_stiffness), 'd', 0, 1000, false, 1},
    {"tyre_cornering_stiffness", offsetof(world_material, tyre_cornering_stiffness), 'd', 0, 1000, false, 1},
    {"rolling_resistance", offsetof(world_material, rolling_resistance), 'd', 0, 0.5, false, 1},
    {"bore_friction", offsetof(world_material, bore_friction), 'd', 0, 10, false, 1},
    {"aligning_trail", offsetof(world_material, aligning_trail), 'd', 0, 1, false, 1},
    {NULL, 0, 0, 0, 0, false, 0},
};

static int read_materials(loader *L, const yaml_node *m)
{
    yaml_doc *doc = L->doc;
    static const char *const extra[] = {"color", NULL};
    if (yaml_expect_map(doc, m, "materials"))
        return -1;
    if (m->n == 0)
        return yaml_error(doc, m, "'materials' must name at least one material");
    L->w->materials = calloc((size_t)m->n, sizeof *L->w->materials);
    if (!L->w->materials)
        return yaml_error(doc, m, "out of memory");
    for (int i = 0; i < m->n; i++) {
        world_material *mat = &L->w->materials[i];
        /* Defaults: a matt, fairly hard surface; solid tyres on it as on
           concrete (docs/worlds.md gives the sources; the bore torque is
           asked for, not assumed). */
        *mat = (world_material){.sound_reflectivity = 0.9, .sound_roughness = 0.1,
                              .light_reflectivity = 0.5, .friction = 0.8,
                              .rolling_resistance = 0.01, .aligning_trail = 1.0 / 3};
        L->w->nmaterials = i + 1;
        if (yaml_string(doc, m->key[i], "material name", mat->name, sizeof mat->name))
            return -1;
        /* Keys are unique: the name is new. */
        if (yaml_names_add(&L->materials, mat->name, i) == -2)
            return yaml_error(doc, m->key[i], "out of memory");
        char what[WORLD_NAME_MAX + 16];
        snprintf(what, sizeof what, "material '%s'", mat->name);
        if (yaml_read_fields(doc, m->item[i], what, material_fields, mat, extra))
            return -1;
        const yaml_node *c = yaml_get(m->item[i], "color");
        if (!c)
            return yaml_error(doc, m->item[i], "material '%s': missing required field 'color' "
                                               "([r, g, b], each 0..1)", mat->name);
        double rgb[3];
        if (yaml_numbers(doc, c, "color", 3, rgb))
            return -1;
        for (int k = 0; k < 3; k++) {
            if (rgb[k] < 0.0 || rgb[k] > 1.0)
                return yaml_error(doc, c->item[k], "material '%s': 'color' components must be "
                                                   "0..1, got %g", mat->name, rgb[k]);
            mat->color[k] = (float)rgb[k];
        }
    }
    return 0;
}

/* Reads a required material name and resolves it to an index. */
static int read_material_ref(loader *L, const yaml_node *m, const char *what, int *out)
{
    const yaml_node *n = yaml_get(m, "material");
    if (!n)
        return yaml_error(L->doc, m, "%s: missing required field 'material'", what);
    char name[WORLD_NAME_MAX];
    if (yaml_string(L->doc, n, "material", name, sizeof name))
        return -1;
    *out = yaml_names_find(&L->materials, name);
    if (*out < 0)
        return yaml_error(L->doc, n, "%s: unknown material '%s' (not in 'materials')", what, name);
    return 0;
}

static int read_grid(loader *L, const yaml_node *m, world_grid *g)
{
    yaml_doc *doc = L->doc;
    static const char *const keys[] = {"enabled", "spacing", "line_width", "orientation",
                                       "origin", NULL};
    if (yaml_expect_map(doc, m, "grid") || yaml_check_keys(doc, m, "floor grid", keys))
        return -1;
    *g = (world_grid){.enabled = true, .spacing = 1.0, .line_width = 0.02};
    const yaml_node *n;
    if ((n = yaml_get(m, "enabled")) && yaml_bool(doc, n, "enabled", &g->enabled))
        return -1;
    if (!yaml_get(m, "spacing"))
        return yaml_error(doc, m, "floor grid: missing required field 'spacing' (m)");
    if (yaml_opt_number(doc, m, "spacing", 0.01, 1000, false, 1, &g->spacing) ||
        yaml_opt_number(doc, m, "line_width", 1e-4, 100, false, 1, &g->line_width) ||
        yaml_opt_number(doc, m, "orientation", -360, 360, false, WORLD_DEG, &g->orientation))
        return -1;
    if (!(g->line_width < g->spacing))
        return yaml_error(doc, yaml_get(m, "line_width") ? yaml_get(m, "line_width") : m,
                          "floor grid: 'line_width' (%g m) must be below 'spacing' (%g m)",
                          g->line_width, g->spacing);
    if ((n = yaml_get(m, "origin"))) {
        double xy[2];
        static const double lo[2] = {-C_MAX, -C_MAX}, hi[2] = {C_MAX, C_MAX};
        static const char *const names[2] = {"x", "y"};
        if (yaml_numbers_within(doc, n, "origin", 2, lo, hi, names, xy))
            return -1;
        g->origin = (world_vec2){xy[0], xy[1]};
    }
    return 0;
}

static int read_transponders(loader *L, const yaml_node *s)
{
    yaml_doc *doc = L->doc;
    world_floor *f = &L->w->floor;
    static const char *const keys[] = {"id", "x", "y", NULL};
    if (yaml_expect_seq(doc, s, "transponders"))
        return -1;
    f->transponders = calloc((size_t)s->n + 1, sizeof *f->transponders);
    if (!f->transponders)
        return yaml_error(doc, s, "out of memory");
    for (int i = 0; i < s->n; i++) {
        const yaml_node *m = s->item[i];
        if (yaml_expect_map(doc, m, "transponder") ||
            yaml_check_keys(doc, m, "transponder", keys))
            return -1;
        static const char *const req[] = {"id", "x", "y"};
        for (int k = 0; k < 3; k++)
            if (!yaml_get(m, req[k]))
                return yaml_error(doc, m, "transponder: missing required field '%s'", req[k]);
        world_transponder *t = &f->transponders[i];
        long id;
        if (yaml_int(doc, yaml_get(m, "id"), "id", 0, INT_MAX, &id) ||
            yaml_number(doc, yaml_get(m, "x"), "x", &t->p.x) ||
            yaml_number(doc, yaml_get(m, "y"), "y", &t->p.y))
            return -1;
        t->id = (int)id;
        char key[16];
        snprintf(key, sizeof key, "%d", t->id);
        int first = yaml_names_add(&L->transponders, key, m->line);
        if (first == -2)
            return yaml_error(doc, m, "out of memory");
        if (first >= 0)
            return yaml_error(doc, yaml_get(m, "id"), "duplicate transponder id %d (first at "
                              "line %d)", t->id, first);
        if (t->p.x < f->min.x || t->p.x > f->max.x || t->p.y < f->min.y || t->p.y > f->max.y)
            return yaml_error(doc, m, "transponder %d at (%g, %g) lies outside the floor extent",
                              t->id, t->p.x, t->p.y);
        f->ntransponders = i + 1;
    }
    return 0;
}

static int read_regions(loader *L, const yaml_node *s)
{
    yaml_doc *doc = L->doc;
    world_floor *f = &L->w->floor;
    static const char *const keys[] = {"name", "material", "polygon", NULL};
    if (yaml_expect_seq(doc, s, "regions"))
        return -1;
    f->regions = calloc((size_t)s->n + 1, sizeof *f->regions);
    if (!f->regions)
        return yaml_error(doc, s, "out of memory");
    for (int i = 0; i < s->n; i++) {
        const yaml_node *m = s->item[i], *n;
        world_region *r = &f->regions[i];
        if (yaml_expect_map(doc, m, "region") || yaml_check_keys(doc, m, "floor region", keys))
            return -1;
        snprintf(r->name, sizeof r->name, "region%d", i);
        if ((n = yaml_get(m, "name")) && yaml_string(doc, n, "name", r->name, sizeof r->name))
            return -1;
        int first = yaml_names_add(&L->regions, r->name, m->line);
        if (first == -2)
            return yaml_error(doc, m, "out of memory");
        if (first >= 0)
            return yaml_error(doc, n ? n : m, "duplicate floor region name '%s' (first at "
                              "line %d)", r->name, first);
        char what[WORLD_NAME_MAX + 16];
        snprintf(what, sizeof what, "floor region '%s'", r->name);
        if (read_material_ref(L, m, what, &r->material))
            return -1;
        if (!(n = yaml_get(m, "polygon")))
            return yaml_error(doc, m, "%s: missing required field 'polygon'", what);
        if (world_yaml_polygon(doc, n, "polygon", C_MAX, &r->shape))
            return -1;
        f->nregions = i + 1;
    }
    return 0;
}

static int read_floor(loader *L, const yaml_node *m)
{
    yaml_doc *doc = L->doc;
    world_floor *f = &L->w->floor;
    static const char *const keys[] = {"extent", "material", "regions", "grid",
                                       "transponders", NULL};
    if (yaml_expect_map(doc, m, "floor") || yaml_check_keys(doc, m, "floor", keys))
        return -1;
    const yaml_node *e = yaml_get(m, "extent"), *n;
    if (!e)
        return yaml_error(doc, m, "floor: missing required field 'extent' "
                                  "([[xmin, ymin], [xmax, ymax]] in m)");
    if (e->kind != YAML_SEQ || e->n != 2)
        return yaml_error(doc, e, "'extent' must be [[xmin, ymin], [xmax, ymax]] in m");
    double lo[2], hi[2];
    static const double cmin[2] = {-C_MAX, -C_MAX}, cmax[2] = {C_MAX, C_MAX};
    static const char *const names[2] = {"x", "y"};
    if (yaml_numbers_within(doc, e->item[0], "extent", 2, cmin, cmax, names, lo) ||
        yaml_numbers_within(doc, e->item[1], "extent", 2, cmin, cmax, names, hi))
        return -1;
    if (!(lo[0] < hi[0] && lo[1] < hi[1]))
        return yaml_error(doc, e, "'extent': the first corner must be below and left of the "
                                  "second, got [[%g, %g], [%g, %g]]", lo[0], lo[1], hi[0], hi[1]);
    f->min = (world_vec2){lo[0], lo[1]};
    f->max = (world_vec2){hi[0], hi[1]};
    if (read_material_ref(L, m, "floor", &f->material))
        return -1;
    if ((n = yaml_get(m, "regions")) && !yaml_is_null(n) && read_regions(L, n))
        return -1;
    if ((n = yaml_get(m, "grid")) && read_grid(L, n, &f->grid))
        return -1;
    if ((n = yaml_get(m, "transponders")) && !yaml_is_null(n) && read_transponders(L, n))
        return -1;
    return 0;
}

static int read_obstacles(loader *L, const yaml_node *s)
{
    yaml_doc *doc = L->doc;
    world_db *w = L->w;
    static const char *const keys[] = {"name", "polygon", "z", "material", NULL};
    if (yaml_expect_seq(doc, s, "obstacles"))
        return -1;
    w->obstacles = calloc((size_t)s->n + 1, sizeof *w->obstacles);
    if (!w->obstacles)
        return yaml_error(doc, s, "out of memory");
    for (int i = 0; i < s->n; i++) {
        const yaml_node *m = s->item[i], *n;
        world_obstacle *o = &w->obstacles[i];
        if (yaml_expect_map(doc, m, "obstacle") || yaml_check_keys(doc, m, "obstacle", keys))
            return -1;
        o->line = m->line;
        o->col = m->col;
        snprintf(o->name, sizeof o->name, "obstacle%d", i);
        if ((n = yaml_get(m, "name")) && yaml_string(doc, n, "name", o->name, sizeof o->name))
            return -1;
        int first = yaml_names_add(&L->obstacles, o->name, i);
        if (first == -2)
            return yaml_error(doc, m, "out of memory");
        if (first >= 0)
            return yaml_error(doc, n ? n : m, "duplicate obstacle name '%s' (first at line %d)",
                              o->name, w->obstacles[first].line);
        char what[WORLD_NAME_MAX + 16];
        snprintf(what, sizeof what, "obstacle '%s'", o->name);
        if (!(n = yaml_get(m, "polygon")))
            return yaml_error(doc, m, "%s: missing required field 'polygon'", what);
        if (world_yaml_polygon(doc, n, "polygon", C_MAX, &o->shape))
            return -1;
        w->nobstacles = i + 1;
        if (!(n = yaml_get(m, "z")))
            return yaml_error(doc, m, "%s: missing required field 'z' ([bottom, top] in m)", what);
        double z[2];
        if (yaml_numbers(doc, n, "z", 2, z))
            return -1;
        if (z[0] < 0.0)
            return yaml_error(doc, n->item[0], "%s: 'z' bottom must be >= 0 m (the floor), got %g",
                              what, z[0]);
        if (z[1] > C_MAX)
            return yaml_error(doc, n->item[1], "%s: 'z' top must be at most %g m, got %g", what,
                              C_MAX, z[1]);
        if (!(z[0] < z[1]))
            return yaml_error(doc, n, "%s: 'z' bottom (%g m) must be below top (%g m)", what,
                              z[0], z[1]);
        o->z_bottom = z[0];
        o->z_top = z[1];
        if (read_material_ref(L, m, what, &o->material))
            return -1;
    }
    return 0;
}

/* True if a readable file exists at path. */
static bool readable(const char *path)
{
    return path[0] && access(path, R_OK) == 0;
}

/* out = a b c d (concatenated); "" if it does not fit in WORLD_PATH_MAX. */
static void join(char *out, const char *a, const char *b, const char *c, const char *d)
{
    const char *parts[4] = {a, b, c, d};
    size_t used = 0;
    out[0] = '\0';
    for (int i = 0; i < 4; i++) {
        size_t n = strlen(parts[i]);
        if (used + n >= WORLD_PATH_MAX) {
            out[0] = '\0';
            return;
        }
        memcpy(out + used, parts[i], n + 1);
        used += n;
    }
}

/* Writes the canonical path of file into out: a type is identified by it however it was named. */
static void canonical(const char *file, char *out)
{
    char real[PATH_MAX];
    if (!realpath(file, real) || strlen(real) >= WORLD_PATH_MAX)
        join(out, file, "", "", "");
    else
        join(out, real, "", "", "");
}

/*
 * Finds the file of robot type `ref` (see docs/worlds.md for the search
 * order) and writes its canonical path. 0, or -1 with the error at node n.
 */
static int find_type_file(loader *L, const yaml_node *n, const char *ref, char *out)
{
    char cand[WORLD_PATH_MAX];
    size_t len = strlen(ref);
    if (strchr(ref, '/') || (len > 5 && !strcmp(ref + len - 5, ".yaml"))) {
        if (ref[0] == '/')
            join(cand, ref, "", "", "");
        else
            join(cand, L->dir, "/", ref, "");
        if (readable(cand)) {
            canonical(cand, out);
            return 0;
        }
        return yaml_error(L->doc, n, "unknown robot type '%s': no file at %s", ref,
                          cand[0] ? cand : "(path too long)");
    }
    /* A name: beside the world, then MARIE_PATH, then the data folder. */
    join(cand, L->dir, "/robots/", ref, ".yaml");
    if (readable(cand)) {
        canonical(cand, out);
        return 0;
    }
    char name[WORLD_PATH_MAX], found[WORLD_PATH_MAX], looked[4096];
    join(name, "robots/", ref, ".yaml", "");
    if (!world_search_data(name, found, sizeof found, looked, sizeof looked)) {
        canonical(found, out);
        return 0;
    }
    return yaml_error(L->doc, n, "unknown robot type '%s': no file at %s (beside the world), "
                                 "in %s", ref, cand[0] ? cand : "(path too long)", looked);
}

/* Index of the robot type named by node n, loading its file on first use. */
static int resolve_type(loader *L, const yaml_node *n, const char *robot, int *out)
{
    world_db *w = L->w;
    char ref[WORLD_PATH_MAX], file[WORLD_PATH_MAX];
    if (yaml_string(L->doc, n, "type", ref, sizeof ref) || find_type_file(L, n, ref, file))
        return -1;
    for (int i = 0; i < w->ntypes; i++)
        if (!strcmp(w->types[i].path, file)) {
            *out = i;
            return 0;
        }
    world_robot_type *types = realloc(w->types, sizeof *types * (size_t)(w->ntypes + 1));
    if (!types)
        return yaml_error(L->doc, n, "out of memory");
    w->types = types;
    world_robot_type t;
    if (world_robot_type_load(file, &t, L->doc->err, L->doc->errlen)) {
        /* Keep the type file's located message; say which robot wanted it. */
        size_t used = strlen(L->doc->err);
        if (used + 1 < L->doc->errlen)
            snprintf(L->doc->err + used, L->doc->errlen - used,
                     " (robot type '%s' of robot '%s' at %s:%d:%d)", ref, robot, L->doc->path,
                     n->line, n->col);
        return -1;
    }
    for (int i = 0; i < w->ntypes; i++)
        if (!strcmp(w->types[i].name, t.name)) {
            yaml_error(L->doc, n, "robot type name '%s' of %s is already used by %s",
                       t.name, file, w->types[i].path);
            world_robot_type_free(&t);
            return -1;
        }
    w->types[w->ntypes] = t;
    *out = w->ntypes++;
    return 0;
}

/* Refuses a robot off the floor, inside an obstacle or on an earlier robot. */
static int check_placement(loader *L, const yaml_node *at, int k)
{
    const world_db *w = L->w;
    const world_robot *r = &w->robots[k];
    world_place_conflict why;
    int rc = world_place_check(w, k, r->x, r->y, r->yaw, NULL, k, &why);
    if (rc < 0)
        return yaml_error(L->doc, at, "out of memory");
    if (rc == 0)
        return 0;
    if (why.off_floor)
        return yaml_error(L->doc, at, "robot '%s' at (%g, %g) reaches outside the floor extent",
                          r->name, r->x, r->y);
    if (why.obstacle >= 0)
        return yaml_error(L->doc, at, "robot '%s' at (%g, %g) overlaps obstacle '%s' "
                                      "(line %d); move the robot to free floor",
                          r->name, r->x, r->y, w->obstacles[why.obstacle].name,
                          w->obstacles[why.obstacle].line);
    return yaml_error(L->doc, at, "robot '%s' at (%g, %g) overlaps robot '%s' (line %d)", r->name,
                      r->x, r->y, w->robots[why.robot].name, w->robots[why.robot].line);
}

static int read_robots(loader *L, const yaml_node *s)
{
    yaml_doc *doc = L->doc;
    world_db *w = L->w;
    static const char *const keys[] = {"name", "type", "pose", NULL};
    if (yaml_expect_seq(doc, s, "robots"))
        return -1;
    w->robots = calloc((size_t)s->n + 1, sizeof *w->robots);
    if (!w->robots)
        return yaml_error(doc, s, "out of memory");
    for (int i = 0; i < s->n; i++) {
        const yaml_node *m = s->item[i], *n;
        world_robot *r = &w->robots[i];
        if (yaml_expect_map(doc, m, "robot") || yaml_check_keys(doc, m, "robot", keys))
            return -1;
        static const char *const req[] = {"name", "type", "pose"};
        for (int k = 0; k < 3; k++)
            if (!yaml_get(m, req[k]))
                return yaml_error(doc, m, "robot: missing required field '%s'", req[k]);
        r->line = m->line;
        n = yaml_get(m, "name");
        if (yaml_string(doc, n, "name", r->name, sizeof r->name))
            return -1;
        int first = yaml_names_add(&L->robots, r->name, i);
        if (first == -2)
            return yaml_error(doc, m, "out of memory");
        if (first >= 0)
            return yaml_error(doc, n, "duplicate robot name '%s' (first at line %d)",
                              r->name, w->robots[first].line);
        if ((first = yaml_names_find(&L->obstacles, r->name)) >= 0)
            return yaml_error(doc, n, "robot name '%s' is already the name of an obstacle "
                                      "(line %d)", r->name, w->obstacles[first].line);
        double pose[3];
        const yaml_node *pn = yaml_get(m, "pose");
        static const double lo[3] = {-C_MAX, -C_MAX, -360}, hi[3] = {C_MAX, C_MAX, 360};
        static const char *const names[3] = {"x", "y", "yaw"};
        if (yaml_numbers_within(doc, pn, "pose", 3, lo, hi, names, pose) ||
            resolve_type(L, yaml_get(m, "type"), r->name, &r->type))
            return -1;
        r->x = pose[0];
        r->y = pose[1];
        r->yaw = pose[2] * WORLD_DEG;
        w->nrobots = i + 1;
        if (check_placement(L, pn, i))
            return -1;
    }
    return 0;
}

static int read_world(loader *L, const yaml_node *root)
{
    yaml_doc *doc = L->doc;
    static const char *const keys[] = {"name", "description", "materials", "floor",
                                       "obstacles", "robots", NULL};
    if (!root)
        return yaml_error(doc, NULL, "the world file is empty");
    if (yaml_expect_map(doc, root, "world") || yaml_check_keys(doc, root, "a world", keys))
        return -1;
    const yaml_node *n;
    if ((n = yaml_get(root, "name")) &&
        yaml_string(doc, n, "name", L->w->name, sizeof L->w->name))
        return -1;
    if ((n = yaml_get(root, "description")) && n->kind != YAML_SCALAR)
        return yaml_error(doc, n, "'description' must be text");
    if (!(n = yaml_get(root, "materials")))
        return yaml_error(doc, root, "missing required field 'materials'");
    if (read_materials(L, n))
        return -1;
    if (!(n = yaml_get(root, "floor")))
        return yaml_error(doc, root, "missing required field 'floor'");
    if (read_floor(L, n))
        return -1;
    if ((n = yaml_get(root, "obstacles")) && !yaml_is_null(n) && read_obstacles(L, n))
        return -1;
    if ((n = yaml_get(root, "robots")) && !yaml_is_null(n) && read_robots(L, n))
        return -1;
    return 0;
}

int world_load(const char *path, world_db *out, char *err, size_t errlen)
{
    if (strlen(path) >= WORLD_PATH_MAX) {
        snprintf(err, errlen, "%s:1:1: path too long (at most %d characters)", path,
                 WORLD_PATH_MAX - 1);
        return -1;
    }
    yaml_doc doc;
    if (yaml_load_file(&doc, path, err, errlen))
        return -1;
    world_db w;
    memset(&w, 0, sizeof w);
    snprintf(w.path, sizeof w.path, "%s", path);
    /* Default name: the file name without its directory and extension. */
    const char *b = strrchr(path, '/');
    snprintf(w.name, sizeof w.name, "%s", b ? b + 1 : path);
    char *dot = strrchr(w.name, '.');
    if (dot && dot != w.name)
        *dot = '\0';
    loader L = {.doc = &doc, .w = &w};
    snprintf(L.dir, sizeof L.dir, "%s", path);
    char *slash = strrchr(L.dir, '/');
    if (slash == L.dir)
        slash[1] = '\0';
    else if (slash)
        *slash = '\0';
    else
        snprintf(L.dir, sizeof L.dir, ".");
    int rc = read_world(&L, doc.root);
    yaml_names_free(&L.materials);
    yaml_names_free(&L.regions);
    yaml_names_free(&L.obstacles);
    yaml_names_free(&L.robots);
    yaml_names_free(&L.transponders);
    yaml_doc_free(&doc);
    if (rc) {
        world_free(&w);
        return -1;
    }
    *out = w;
    return 0;
}

int world_yaml_polygon(yaml_doc *doc, const yaml_node *n, const char *field, double max_abs,
                       world_polygon *out)
{
    if (yaml_expect_seq(doc, n, field))
        return -1;
    if (n->n < 3)
        return yaml_error(doc, n, "'%s' needs at least 3 vertices [x, y], got %d", field, n->n);
    world_vec2 *v = malloc(sizeof *v * (size_t)n->n);
    if (!v)
        return yaml_error(doc, n, "out of memory");
    for (int i = 0; i < n->n; i++) {
        double xy[2];
        const yaml_node *p = n->item[i];
        if (p->kind != YAML_SEQ || p->n != 2) {
            free(v);
            return yaml_error(doc, p, "vertex %d of '%s' must be a pair [x, y] in metres", i,
                              field);
        }
        const double lo[2] = {-max_abs, -max_abs}, hi[2] = {max_abs, max_abs};
        static const char *const names[2] = {"x", "y"};
        if (yaml_numbers_within(doc, p, field, 2, lo, hi, names, xy)) {
            free(v);
            return -1;
        }
        v[i] = (world_vec2){xy[0], xy[1]};
    }
    double area = world_polygon_area(v, n->n);
    if (world_polygon_self_intersects(v, n->n) || area == 0.0) {
        free(v);
        return yaml_error(doc, n,
                          "'%s' is not a simple polygon: its edges cross, touch or repeat "
                          "a vertex; list the vertices once each, in order around the outline",
                          field);
    }
    /* Store counter-clockwise: outward normals and the sensors rely on it. */
    if (area < 0.0)
        for (int i = 0, j = n->n - 1; i < j; i++, j--) {
            world_vec2 t = v[i];
            v[i] = v[j];
            v[j] = t;
        }
    out->n = n->n;
    out->v = v;
    return 0;
}
