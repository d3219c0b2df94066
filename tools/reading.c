/*
 * reading.c - one sensor reading in words or as JSON: what `marie sense`
 * and `marie repl`'s `read` print, from one function each, so that the same
 * reading gives the same characters in both.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "reading_priv.h"

static void print_num(FILE *f, double v, const char *unit)
{
    if (isfinite(v))
        fprintf(f, "%.6g %s", v, unit);
    else
        fprintf(f, "none");
}

/* What a collision zone touches, named as sensors_surface_name() names it. */
static const char *surface_name(const world_db *w, int obstacle, int robot)
{
    if (obstacle >= 0 && obstacle < w->nobstacles)
        return w->obstacles[obstacle].name;
    if (robot >= 0 && robot < w->nrobots)
        return w->robots[robot].name;
    return "floor";
}

static void print_laser(FILE *f, const sensors_reading *r)
{
    int nret = 0, nearest = -1;
    for (int i = 0; i < r->nbeams; i++)
        if (isfinite(r->ranges[i])) {
            nret++;
            if (nearest < 0 || r->ranges[i] < r->ranges[nearest])
                nearest = i;
        }
    fprintf(f, "%d beams, %d returns", r->nbeams, nret);
    if (nearest >= 0)
        fprintf(f, ", nearest %.6g m at %.6g rad", r->ranges[nearest], r->angles[nearest]);
    fprintf(f, "\n  ranges (m, - for no return):");
    for (int i = 0; i < r->nbeams; i++)
        isfinite(r->ranges[i]) ? fprintf(f, " %.4g", r->ranges[i]) : fprintf(f, " -");
    fprintf(f, "\n");
}

void reading_print_text(FILE *f, const world_db *w, const char *sensor, const sensors_reading *r)
{
    fprintf(f,
            "%s/%s (%s) at x %.6g m, y %.6g m, z %.6g m, yaw %.6g rad: ", w->robots[r->robot].name,
            sensor, world_sensor_kind_name(r->kind), r->mount[0], r->mount[1], r->mount[2],
            r->mount[3]);
    switch (r->kind) {
    case WORLD_SENSOR_IDEAL:
        fprintf(f, "range ");
        print_num(f, r->range, "m");
        fprintf(f, "\n");
        break;
    case WORLD_SENSOR_SONAR:
        fprintf(f, "range ");
        print_num(f, r->range, "m");
        fprintf(f, ", %d echo%s\n", r->nechoes, r->nechoes == 1 ? "" : "es");
        break;
    case WORLD_SENSOR_LASER:
        print_laser(f, r);
        break;
    case WORLD_SENSOR_COLLISION:
        if (!r->contact)
            fprintf(f, "no contact\n");
        else if (r->contact_obstacle >= 0 || r->contact_robot >= 0)
            fprintf(f, "contact with %s\n", surface_name(w, r->contact_obstacle, r->contact_robot));
        else
            fprintf(f, "contact\n");
        break;
    case WORLD_SENSOR_GRIDLINE:
        if (r->on_line)
            fprintf(f, "on line %d of family %d, offset %.6g m", r->line, r->line_family,
                    r->offset);
        else
            fprintf(f, "no line");
        fprintf(f, ", %d crossing%s\n", r->crossings, r->crossings == 1 ? "" : "s");
        break;
    case WORLD_SENSOR_TRANSPONDER:
        if (r->found)
            fprintf(f, "transponder %d at x %.6g m, y %.6g m (robot frame)\n", r->id, r->rel_x,
                    r->rel_y);
        else
            fprintf(f, "no transponder in range\n");
        break;
    default:
        fprintf(f, "\n");
        break;
    }
}

int reading_print_json(FILE *f, const sensors_sim *ss, int n, const sensors_reading *const *r)
{
    size_t cap = 0;
    char *buf = NULL;
    fprintf(f, "[");
    for (int i = 0; i < n; i++) {
        if (sensors_reading_json_grow(ss, r[i], true, &buf, &cap) < 0) {
            free(buf);
            return -1;
        }
        fprintf(f, "%s\n%s", i ? "," : "", buf);
    }
    fprintf(f, "\n]\n");
    free(buf);
    return 0;
}
