/*
 * cmd_common.c - what the subcommands share: --place (one parser, and one
 * check of where the robots then stand), telling a scenario from a world,
 * and the clock and poses of `marie bench`.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "world.h"
#include "yaml_doc.h"
#include "bench_priv.h"
#include "cmd_priv.h"

/* Parses one finite number ending at a ',' or the end of the string. */
static int parse_number(const char **s, double *out, char end)
{
    char *e;
    errno = 0;
    double v = strtod(*s, &e);
    if (e == *s || errno == ERANGE || !isfinite(v) || *e != end)
        return -1;
    *out = v;
    *s = end ? e + 1 : e;
    return 0;
}

/* Parses NAME=x,y,yaw_deg. 0 on success, -1 on bad input. */
static int parse_place(const char *arg, char *name, size_t name_len, double *x, double *y,
                       double *yaw_rad)
{
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || (size_t)(eq - arg) >= name_len)
        return -1;
    memcpy(name, arg, (size_t)(eq - arg));
    name[eq - arg] = '\0';
    const char *s = eq + 1;
    double yaw_deg;
    if (parse_number(&s, x, ',') || parse_number(&s, y, ',') || parse_number(&s, &yaw_deg, '\0'))
        return -1;
    *yaw_rad = yaw_deg * WORLD_DEG;
    return 0;
}

int cmd_place(const char *cmd, world_db *w, const char *arg)
{
    char name[WORLD_NAME_MAX];
    double x, y, yaw;
    if (parse_place(arg, name, sizeof name, &x, &y, &yaw)) {
        fprintf(stderr, "marie %s: --place takes NAME=x,y,yaw_deg with finite numbers, got '%s'\n",
                cmd, arg);
        return 2;
    }
    int r = world_find_robot(w, name);
    if (r < 0) {
        fprintf(stderr, "marie %s: --place %s: no robot '%s' in %s (robots:", cmd, arg, name,
                w->path);
        for (int i = 0; i < w->nrobots; i++)
            fprintf(stderr, "%s %s", i ? "," : "", w->robots[i].name);
        fprintf(stderr, ")\n");
        return 2;
    }
    w->robots[r].x = x;
    w->robots[r].y = y;
    w->robots[r].yaw = yaw;
    return 0;
}

int cmd_check_placement(const char *cmd, const world_db *w)
{
    for (int r = 0; r < w->nrobots; r++) {
        const world_robot *rb = &w->robots[r];
        world_place_conflict why;
        int rc = world_place_check(w, r, rb->x, rb->y, rb->yaw, NULL, w->nrobots, &why);
        if (rc < 0) {
            fprintf(stderr, "marie %s: out of memory checking where '%s' stands\n", cmd,
                    rb->name);
            return 3;
        }
        if (rc == 0)
            continue;
        const double yaw_deg = rb->yaw * 180.0 / M_PI;
        if (why.off_floor)
            fprintf(stderr,
                    "marie %s: robot '%s' at x %g m, y %g m, yaw %g deg reaches outside the "
                    "floor (x %g..%g m, y %g..%g m); place it on the floor with --place %s=x,y,yaw\n",
                    cmd, rb->name, rb->x, rb->y, yaw_deg, w->floor.min.x, w->floor.max.x,
                    w->floor.min.y, w->floor.max.y, rb->name);
        else if (why.obstacle >= 0)
            fprintf(stderr,
                    "marie %s: robot '%s' at x %g m, y %g m, yaw %g deg is inside obstacle '%s' "
                    "(%s:%d); place it on free floor with --place %s=x,y,yaw\n",
                    cmd, rb->name, rb->x, rb->y, yaw_deg, w->obstacles[why.obstacle].name,
                    w->path, w->obstacles[why.obstacle].line, rb->name);
        else
            fprintf(stderr,
                    "marie %s: robots '%s' and '%s' overlap; move one with --place NAME=x,y,yaw\n",
                    cmd, rb->name, why.robot >= 0 ? w->robots[why.robot].name : "?");
        return 2;
    }
    return 0;
}

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void bench_ray_poses(const world_db *w, int n, double *x, double *y, double *yaw)
{
    for (int k = 0; k < n; k++) {
        x[k] = w->robots[0].x + 0.5 * k;
        y[k] = w->robots[0].y;
        yaw[k] = w->robots[0].yaw + 2.0 * M_PI * k / n;
    }
}

bool cmd_is_scenario(const char *path)
{
    char err[2048];
    yaml_doc doc;
    if (yaml_load_file(&doc, path, err, sizeof err))
        return false; /* the world loader reports the problem */
    bool yes = doc.root && doc.root->kind == YAML_MAP && yaml_get(doc.root, "world");
    yaml_doc_free(&doc);
    return yes;
}
