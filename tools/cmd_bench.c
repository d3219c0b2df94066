/*
 * cmd_bench.c - `marie bench [--json] [--seconds S] [--world FILE] [--only LIST]`:
 * every speed figure of every layer, measured in one run of one process.
 */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "bench_priv.h"
#include "cmd_priv.h"
#include "world.h"

typedef struct figure {
    const char *key;   /* JSON key */
    const char *label; /* table label */
    const char *unit;
    size_t offset;     /* into bench_report */
    const char *target;/* the target, for the table */
} figure;

#define F(key, label, unit, target) {#key, label, unit, offsetof(bench_report, key), target}
static const figure figures[] = {
    F(plant_step_us, "plant step, 1 cart", "us/step", "<= 10"),
    F(plant_step_us_10, "plant step, 10 carts", "us/cart/step", "<= 10"),
    F(laser_rays_per_s, "laser through sensor layer", "rays/s", ">= bare"),
    F(laser_bare_rays_per_s, "laser bare rtcIntersect1", "rays/s", ""),
    F(laser_scan_us, "laser 361-beam scan", "us", ""),
    F(sonar_ping_us, "sonar ping", "us", ""),
    F(sonar_ring_us, "sonar 24-transducer ring scan", "us", "< 1000"),
    F(sonar_rays_per_s, "sonar model", "rays/s", ""),
    F(sonar_bare_rays_per_s, "sonar bare rtcIntersect1", "rays/s", ""),
    F(render_fps_640, "frames to PNG 640x480", "frames/s", ">= 100"),
    F(render_fps_1280, "frames to PNG 1280x720", "frames/s", ""),
    F(render_bare_fps_640, "bare clear+readback+PNG 640x480", "frames/s", ""),
    F(png_encode_speedup, "PNG encode speed-up vs libpng defaults", "x", ">= 3"),
    F(png_size_ratio, "PNG size vs libpng defaults", "x", "<= 1.5"),
    F(scenario_rtf, "reference scenario, no frames", "x real time", ">= 100"),
    F(scenario_rtf_frames, "reference scenario, 640x480 frames 10 Hz", "x real time", ">= 20"),
    F(peak_rss_mb, "reference scenario peak memory", "MB", "< 100"),
    F(api_step_overhead, "API stepping / internal loop (CPU time)", "ratio", "<= 1.05"),
    F(sweep_overhead, "sweep overhead per 1-second run", "fraction", "<= 0.05"),
    F(sweep_jobs_speedup, "sweep --jobs 2 over --jobs 1", "x runs/hour", ">= 1.8"),
    F(sweep_run_s, "sweep figures: simulated time of a run", "s", "1 s of wall"),
    F(serve_python_rtf, "reference scenario, 10 Hz Python module", "x real time", ">= 50"),
    F(serve_roundtrip_us, "lockstep exchange with a C module, ipc://", "us", "<= 50"),
    F(serve_zmq_floor_us, "bare libzmq round trip, ipc:// (the floor)", "us", ""),
};
#define NFIGURES (sizeof figures / sizeof figures[0])

static double get(const bench_report *r, const figure *f)
{
    return *(const double *)((const char *)r + f->offset);
}

static void help(FILE *f)
{
    fprintf(f,
            "usage: marie bench [--json] [--seconds S] [--world FILE] [--only LIST]\n\n"
            "Measures, in one run: the plant step (1 and 10 carts), the laser and the\n"
            "sonar through the sensor layer against a bare rtcIntersect1 loop over the same\n"
            "rays, frames per second written to PNG against a bare clear/read-back/libpng\n"
            "baseline, PNG encoding against libpng's defaults, and the real-time factor of\n"
            "the reference scenario (hall, one cart, 24-sonar ring, 361-beam laser at 10 Hz,\n"
            "physics 1 kHz, log 50 Hz) without and with 640x480 frames at 10 Hz, each the\n"
            "median of five runs.\n\n"
            "  --json        one JSON object instead of the table\n"
            "  --seconds S   time budget per figure (default 1)\n"
            "  --world FILE  world to measure the sensors and frames in (default: hall.yaml\n"
            "                from the first folder of MARIE_PATH that has it, else from the\n"
            "                data folder, PREFIX/share/marie/worlds)\n"
            "  --only LIST   comma-separated subset of plant,sensors,sonar,render,scenario,\n"
            "                sweep,serve_py,serve (serve_py: a python3 that imports zmq and\n"
            "                marie, $MARIE_PYTHON or the first on PATH; skipped with a note if\n"
            "                none; serve: marie-bench-module, built and installed with marie)\n");
}

static bool wanted(const char *only, const char *name)
{
    if (!only)
        return true;
    size_t n = strlen(name);
    for (const char *p = only; (p = strstr(p, name)); p += n)
        if ((p == only || p[-1] == ',') && (p[n] == ',' || p[n] == '\0'))
            return true;
    return false;
}

int cmd_bench(int argc, char **argv)
{
    bool json = false;
    const char *only = NULL;
    bench_report r;
    for (size_t i = 0; i < NFIGURES; i++)
        *(double *)((char *)&r + figures[i].offset) = NAN;
    r.seconds = 1.0;
    r.world = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--json")) {
            json = true;
        } else if (!strcmp(argv[i], "--seconds") && i + 1 < argc) {
            char *end;
            r.seconds = strtod(argv[++i], &end);
            if (*end || !isfinite(r.seconds) || r.seconds <= 0 || r.seconds > 600) {
                fprintf(stderr, "marie bench: --seconds takes a number of seconds in (0, 600]\n");
                return 2;
            }
        } else if (!strcmp(argv[i], "--world") && i + 1 < argc) {
            r.world = argv[++i];
        } else if (!strcmp(argv[i], "--only") && i + 1 < argc) {
            only = argv[++i];
        } else {
            fprintf(stderr, "marie bench: unexpected argument '%s'\n", argv[i]);
            help(stderr);
            return 2;
        }
    }
    static char found[WORLD_PATH_MAX];
    char err[8192];
    if (!r.world) {
        if (world_find_data("hall.yaml", found, sizeof found, err, sizeof err)) {
            fprintf(stderr, "marie bench: no --world given and %s\n", err);
            return 2;
        }
        r.world = found;
    }
    if (access(r.world, R_OK)) {
        fprintf(stderr, "marie bench: cannot read the world %s\n", r.world);
        return 2;
    }

    /* The scenario runs first: its runs are forked children, and a child
       forked after Embree's task scheduler has run in this process can wait
       forever inside it (its worker threads are not copied by fork). */
    static const struct {
        const char *name;
        int (*fn)(bench_report *);
    } parts[] = {
        {"scenario", bench_scenario}, {"serve_py", bench_serve_py},
        {"serve", bench_serve},
        {"plant", bench_plant}, {"sensors", bench_sensors},
        {"sonar", bench_sonar}, {"render", bench_render}, {"sweep", bench_sweep},
    };
    enum { NPARTS = sizeof parts / sizeof parts[0] };
    /* Every name of --only must be a part: a misspelt one measures nothing. */
    for (const char *p = only; p && *p;) {
        size_t n = strcspn(p, ",");
        bool known = false;
        for (size_t i = 0; i < NPARTS && !known; i++)
            known = strlen(parts[i].name) == n && !strncmp(p, parts[i].name, n);
        if (!known) {
            fprintf(stderr, "marie bench: --only: unknown part '%.*s' (expected a comma-separated "
                            "list of:", (int)n, p);
            for (size_t i = 0; i < NPARTS; i++)
                fprintf(stderr, "%s %s", i ? "," : "", parts[i].name);
            fprintf(stderr, ")\n");
            return 2;
        }
        p += n + (p[n] == ',');
    }
    int failures = 0;
    for (size_t i = 0; i < NPARTS; i++) {
        if (!wanted(only, parts[i].name))
            continue;
        if (!json)
            fprintf(stderr, "measuring %s...\n", parts[i].name);
        if (parts[i].fn(&r)) {
            fprintf(stderr, "marie bench: %s failed\n", parts[i].name);
            failures++;
        }
    }

    if (json) {
        printf("{");
        for (size_t i = 0; i < NFIGURES; i++) {
            double v = get(&r, &figures[i]);
            printf(i ? ", \"%s\": " : "\"%s\": ", figures[i].key);
            if (isfinite(v))
                printf("%.6g", v);
            else
                printf("null");
        }
        double lr = r.laser_rays_per_s / r.laser_bare_rays_per_s;
        double sr = r.sonar_rays_per_s / r.sonar_bare_rays_per_s;
        double fr = r.render_fps_640 / r.render_bare_fps_640;
        printf(", \"laser_ratio\": ");
        isfinite(lr) ? printf("%.6g", lr) : printf("null");
        printf(", \"sonar_ratio\": ");
        isfinite(sr) ? printf("%.6g", sr) : printf("null");
        printf(", \"render_ratio_640\": ");
        isfinite(fr) ? printf("%.6g", fr) : printf("null");
        double zr = r.serve_roundtrip_us / r.serve_zmq_floor_us;
        printf(", \"serve_ratio_zmq\": ");
        isfinite(zr) ? printf("%.6g", zr) : printf("null");
        printf("}\n");
    } else {
        printf("%-44s %14s  %-14s %s\n", "figure", "value", "unit", "target");
        for (size_t i = 0; i < NFIGURES; i++) {
            double v = get(&r, &figures[i]);
            if (isfinite(v))
                printf("%-44s %14.4g  %-14s %s\n", figures[i].label, v, figures[i].unit,
                       figures[i].target);
            else
                printf("%-44s %14s  %-14s %s\n", figures[i].label, "-", figures[i].unit,
                       figures[i].target);
        }
        printf("\nratios measured in this run:\n");
        printf("  laser layer / bare Embree       %.3g\n", r.laser_rays_per_s / r.laser_bare_rays_per_s);
        printf("  sonar model / bare Embree       %.3g\n", r.sonar_rays_per_s / r.sonar_bare_rays_per_s);
        printf("  frames 640x480 / bare baseline  %.3g\n", r.render_fps_640 / r.render_bare_fps_640);
        printf("  serve exchange / bare libzmq    %.3g\n", r.serve_roundtrip_us / r.serve_zmq_floor_us);
    }
    return failures ? 3 : 0;
}
