/*
 * study_priv.h - `marie study`: the cases of a study (the nominal plant,
 * each discrepancy, their combination) as a sweep, and its report
 * (docs/study.md).
 */
#ifndef MARIE_TOOLS_STUDY_PRIV_H
#define MARIE_TOOLS_STUDY_PRIV_H

#include "sweep_priv.h"
#include "world.h"

#define STUDY_MAX_CASES 18
#define STUDY_MAX_SEEDS 32

/* Run c * nseeds + k is case c on seed k; case 0 is the nominal plant. */
typedef struct study {
    sweep_plan plan;
    char robot[WORLD_NAME_MAX];
    int ncases;
    char name[STUDY_MAX_CASES][96];
    char value[STUDY_MAX_CASES][SWEEP_MAX_AXES][SWEEP_TEXT]; /* per case, per axis; "" unset */
    int nseeds;
    long seed[STUDY_MAX_SEEDS]; /* -1: the scenario's own */
} study;

/*
 * From the runs in dir: study.csv (per case and seed: distance, the dead
 * reckoning's and the control model's position and heading errors at the
 * end and at the worst), error_vs_distance.csv, plots/ (error against
 * distance, path overlays) and report.md. 0, or -1 with a message.
 */
int study_report(const study *s, const char *dir, char *err, size_t errlen);

#endif
