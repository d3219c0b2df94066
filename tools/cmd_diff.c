/*
 * cmd_diff.c - `marie diff A B`: two images, or two folders of images
 * matched by name (diff_set.c): the pixels that differ, the largest channel
 * difference and the PSNR of each; the exit status says whether all are
 * within tolerance, for CI; reports as text, JSON or JUnit XML (diff_report.c).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <sys/stat.h>

#include "cmd_priv.h"
#include "diff_priv.h"
#include "render.h"

static void diff_usage(FILE *f)
{
    fprintf(f,
        "usage: marie diff A B [--tolerance N] [--max-fraction F] [--max-pixels N]\n"
        "                  [--out FILE.png] [--json] [--junit FILE.xml] [--update] [--force]\n\n"
        "Compares two PNG images pixel by pixel, or two folders of PNG images matched\n"
        "by file name (A the reference, such as goldens; B what is tested), and prints\n"
        "for each image the number of differing pixels, the largest channel difference\n"
        "(0..255) and the PSNR (dB, over R, G, B); an image of A missing in B, or one\n"
        "of B that A lacks, fails.\n\n"
        "  --tolerance N     a pixel differs when one of its R, G, B, A values differs by\n"
        "                    more than N, 0..255 (default 0)\n"
        "  --max-fraction F  an image passes when at most this fraction of its pixels\n"
        "                    differ, 0..1 (default 0)\n"
        "  --max-pixels N    refuse an image of more than N pixels (width x height),\n"
        "                    checked from its header before it is read, 1..4294967296\n"
        "                    (default 67108864, 8192 x 8192)\n"
        "  --out FILE.png    two images: an image of the differences (A in dim grey,\n"
        "                    differing pixels red, brighter = larger, pixels that differ\n"
        "                    within the tolerance yellow); two folders: a contact sheet\n"
        "                    of the images that fail, A, B and their differences side\n"
        "                    by side (the first 32)\n"
        "  --json            the result as one JSON object on stdout\n"
        "  --junit FILE.xml  a JUnit XML report, one test case per image\n"
        "  --update          make A match B on purpose: B's image is copied over A's for\n"
        "                    every image that does not pass or that A lacks (images only\n"
        "                    in A are reported and kept); exit 0 once done\n"
        "  --force           replace an existing --out or --junit file\n\n"
        "The comparison is made and reported even when an output exists: the file is\n"
        "then kept (unless --force) and the exit status is 2.\n\n"
        "Exit status: 0 every image within tolerance, 1 not (sizes differ, images\n"
        "missing or extra), 2 unreadable input, an image over the pixel limit, an\n"
        "existing output kept, or bad usage, 3 an output could not be written.\n");
}

/* Two images: the text of before, or the JSON; the diff image; --update. */
static int diff_files(const diff_job *job)
{
    char err[1024];
    render_image im[2] = {{0}};
    for (int k = 0; k < 2; k++) {
        int rc = render_png_read_max(k ? job->b : job->a, job->max_pixels, &im[k], err, sizeof err);
        if (rc) {
            fprintf(stderr, "marie diff: %s%s\n", err,
                    rc == -2 ? " (--max-pixels N raises the limit)" : "");
            render_image_free(&im[0]);
            return DIFF_EXIT_INPUT;
        }
    }
    diff_item it = {.size = {{im[0].width, im[0].height}, {im[1].width, im[1].height}}};
    snprintf(it.name, sizeof it.name, "%s", job->b);
    render_image dimg = {0};
    int status = DIFF_EXIT_INPUT;
    if (render_diff(&im[0], &im[1], &job->def, &it.r, job->out ? &dimg : NULL, err, sizeof err)) {
        fprintf(stderr, "marie diff: %s\n", err);
        goto done;
    }
    it.status = !it.r.same_size ? DIFF_SIZE : it.r.pass ? DIFF_PASS : DIFF_FAIL;
    if (job->json) {
        /* diff_report() below */
    } else if (!it.r.same_size) {
        printf("sizes differ: %s is %dx%d, %s is %dx%d\n", job->a, im[0].width, im[0].height,
               job->b, im[1].width, im[1].height);
    } else {
        printf("size: %dx%d\n", im[0].width, im[0].height);
        printf("differing pixels: %ld of %ld (%.4f %%), tolerance %d\n", it.r.differing,
               it.r.pixels, 100.0 * it.r.fraction, job->def.tolerance);
        printf("largest channel difference: %d\n", it.r.max_diff);
        if (isinf(it.r.psnr))
            printf("PSNR: inf dB (identical)\n");
        else
            printf("PSNR: %.2f dB\n", it.r.psnr);
        printf("%s: fraction %.6g %s %.6g\n", it.r.pass ? "pass" : "FAIL", it.r.fraction,
               it.r.pass ? "<=" : ">", job->def.max_fraction);
    }
    status = it.r.pass ? DIFF_EXIT_PASS : DIFF_EXIT_FAIL;
    int rep = diff_report(job, &it, 1, stdout);
    if (rep)
        status = rep == -2 ? DIFF_EXIT_INPUT : DIFF_EXIT_WRITE;
    if (job->out && it.r.same_size) {
        render_png_def png = render_png_default_def();
        if (!job->force && access(job->out, F_OK) == 0) {
            fprintf(stderr, "marie diff: %s exists; it is kept (use --force to replace it)\n",
                    job->out);
            status = DIFF_EXIT_INPUT;
        } else if (render_png_write(job->out, &dimg, &png, err, sizeof err)) {
            fprintf(stderr, "marie diff: %s\n", err);
            status = DIFF_EXIT_WRITE;
        }
    }
    if (job->update && status != DIFF_EXIT_WRITE && it.status != DIFF_PASS) {
        if (diff_copy_file(job->b, job->a, err, sizeof err)) {
            fprintf(stderr, "marie diff: --update: %s\n", err);
            status = DIFF_EXIT_WRITE;
        } else {
            fprintf(stderr, "marie diff: updated %s from %s\n", job->a, job->b);
            status = DIFF_EXIT_PASS;
        }
    }
done:
    render_image_free(&dimg);
    render_image_free(&im[0]);
    render_image_free(&im[1]);
    return status;
}

/* 1 a folder, 0 a file or anything else that opens as one, -1 missing (message printed). */
static int is_folder(const char *path)
{
    struct stat st;
    if (stat(path, &st)) {
        fprintf(stderr, "marie diff: cannot open %s: %s\n", path, strerror(errno));
        return -1;
    }
    return S_ISDIR(st.st_mode) ? 1 : 0;
}

int cmd_diff(int argc, char **argv)
{
    const char *path[2] = {NULL, NULL};
    diff_job job = {.def = render_diff_default_def(), .max_pixels = RENDER_PNG_MAX_PIXELS_DEFAULT};
    int npath = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        bool takes = !strcmp(o, "--tolerance") || !strcmp(o, "--max-fraction") ||
                     !strcmp(o, "--max-pixels") || !strcmp(o, "--out") || !strcmp(o, "--junit");
        if (takes && i + 1 >= argc) {
            fprintf(stderr, "marie diff: %s needs a value\n", o);
            return 2;
        }
        char *e;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            diff_usage(stdout);
            return 0;
        } else if (!strcmp(o, "--tolerance")) {
            errno = 0;
            long n = strtol(argv[++i], &e, 10);
            if (e == argv[i] || *e || errno || n < 0 || n > 255) {
                fprintf(stderr, "marie diff: --tolerance %s: an integer 0..255\n", argv[i]);
                return 2;
            }
            job.def.tolerance = (int)n;
        } else if (!strcmp(o, "--max-fraction")) {
            errno = 0;
            double v = strtod(argv[++i], &e);
            if (e == argv[i] || *e || errno || !(v >= 0.0 && v <= 1.0)) {
                fprintf(stderr, "marie diff: --max-fraction %s: a number 0..1\n", argv[i]);
                return 2;
            }
            job.def.max_fraction = v;
        } else if (!strcmp(o, "--max-pixels")) {
            errno = 0;
            long long n = strtoll(argv[++i], &e, 10);
            if (e == argv[i] || *e || errno || n < 1 || n > 65536LL * 65536LL) {
                fprintf(stderr, "marie diff: --max-pixels %s: an integer 1..%lld\n", argv[i],
                        65536LL * 65536LL);
                return 2;
            }
            job.max_pixels = n;
        } else if (!strcmp(o, "--out")) {
            job.out = argv[++i];
        } else if (!strcmp(o, "--junit")) {
            job.junit = argv[++i];
        } else if (!strcmp(o, "--json")) {
            job.json = true;
        } else if (!strcmp(o, "--update")) {
            job.update = true;
        } else if (!strcmp(o, "--force")) {
            job.force = true;
        } else if (o[0] == '-' && o[1]) {
            fprintf(stderr, "marie diff: unknown option '%s'\n", o);
            diff_usage(stderr);
            return 2;
        } else if (npath == 2) {
            fprintf(stderr, "marie diff: two images or two folders only ('%s' is a third)\n", o);
            return 2;
        } else {
            path[npath++] = o;
        }
    }
    if (npath != 2) {
        fprintf(stderr, "marie diff: two images or two folders needed\n");
        diff_usage(stderr);
        return 2;
    }
    job.a = path[0];
    job.b = path[1];
    int fa = is_folder(job.a), fb = fa < 0 ? -1 : is_folder(job.b);
    if (fa < 0 || fb < 0)
        return 2;
    if (fa != fb) {
        fprintf(stderr, "marie diff: %s is a %s and %s a %s: compare two images or two folders\n",
                job.a, fa ? "folder" : "file", job.b, fb ? "folder" : "file");
        return 2;
    }
    job.folders = fa;
    return job.folders ? diff_folders(&job) : diff_files(&job);
}
