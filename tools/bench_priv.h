/*
 * bench_priv.h - figures measured by `marie bench`, one function per module.
 *
 * Each bench_* function measures its module in this process and fills its
 * fields of the report; a field it cannot measure stays NAN. Times are wall
 * clock (CLOCK_MONOTONIC), taken over enough repetitions to last about
 * `seconds` in all.
 */
#ifndef MARIE_TOOLS_BENCH_H
#define MARIE_TOOLS_BENCH_H

#include "world.h"

typedef struct bench_report {
    double seconds;                /* budget per figure, s (input) */
    const char *world;             /* world file to measure in (input) */

    double plant_step_us;          /* one cart, flat floor, us per step at 1 kHz */
    double plant_step_us_10;       /* ten carts, us per cart per step */

    double laser_rays_per_s;       /* through the sensor layer */
    double laser_bare_rays_per_s;  /* bare rtcIntersect1 loop, same rays */
    double laser_scan_us;          /* one 361-beam scan */

    double sonar_ping_us;          /* one ping, default rays and reflections */
    double sonar_ring_us;          /* a 24-transducer ring scan */
    double sonar_rays_per_s;       /* rays traced per second by the sonar model */
    double sonar_bare_rays_per_s;  /* bare rtcIntersect1 loop, same rays */

    double render_fps_640;         /* render + read-back + PNG, 640x480 */
    double render_fps_1280;        /* the same at 1280x720 */
    double render_bare_fps_640;    /* clear + read-back + default libpng, 640x480 */
    double png_encode_speedup;     /* default libpng time / tuned time */
    double png_size_ratio;         /* tuned size / default size */

    double scenario_rtf;           /* reference scenario, no frames */
    double scenario_rtf_frames;    /* the same with 640x480 frames at 10 Hz */
    double peak_rss_mb;            /* peak resident memory of the process */
    double api_step_overhead;      /* CPU time stepping through sim_step() over the
                                      instance's own loop (sim_advance_to per 50 ms) */
    double sweep_overhead;         /* a sweep's time per 1-second run over a lone
                                      `marie run` of it, minus 1 */
    double sweep_jobs_speedup;     /* runs per hour of --jobs 2 over --jobs 1 */
    double sweep_run_s;            /* simulated seconds of each run of those figures */
    double serve_python_rtf;       /* reference scenario driven by a 10 Hz Python module */
    double serve_roundtrip_us;     /* one lockstep exchange with a C module over ipc:// */
    double serve_zmq_floor_us;     /* a bare libzmq round trip over ipc://, the same run */
} bench_report;

/* Clock in seconds (CLOCK_MONOTONIC). */
double bench_now(void);

/* n poses (m, m, rad) from robot 0's start, where the laser and sonar
   figures are measured: 0.5 m apart along x, turning a full circle over them. */
void bench_ray_poses(const world_db *w, int n, double *x, double *y, double *yaw);

int bench_plant(bench_report *r);
int bench_sensors(bench_report *r); /* laser_* */
int bench_sonar(bench_report *r);   /* sonar_* */
int bench_render(bench_report *r);  /* render_*, png_* */
int bench_scenario(bench_report *r);/* scenario_* */
int bench_sweep(bench_report *r);   /* sweep_* */
int bench_serve_py(bench_report *r);/* serve_python_rtf (bench_serve_py.c) */
int bench_serve(bench_report *r);   /* serve_roundtrip_us (bench_serve.c) */

#endif
