/*
 * cmd_diff.c - `marie diff A.png B.png`: counts the pixels that differ,
 * the largest channel difference and the PSNR; the exit status says whether
 * the images are within tolerance, for CI.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "render.h"
#include "cmd_priv.h"

static void diff_usage(FILE *f)
{
    fprintf(f,
        "usage: marie diff A.png B.png [--tolerance N] [--max-fraction F] [--max-pixels N]\n"
        "                  [--out DIFF.png [--force]]\n\n"
        "Compares two PNG images pixel by pixel and prints the number of differing\n"
        "pixels, the largest channel difference (0..255) and the PSNR (dB, over R, G, B).\n\n"
        "  --tolerance N     a pixel differs when one of its R, G, B, A values differs by\n"
        "                    more than N, 0..255 (default 0)\n"
        "  --max-fraction F  pass when at most this fraction of the pixels differ, 0..1\n"
        "                    (default 0)\n"
        "  --max-pixels N    refuse an image of more than N pixels (width x height),\n"
        "                    checked from its header before it is read, 1..4294967296\n"
        "                    (default 67108864, 8192 x 8192)\n"
        "  --out DIFF.png    write an image of the differences (an existing file is\n"
        "                    kept unless --force):\n"
        "                    A in dim grey, differing pixels red (brighter = larger),\n"
        "                    pixels that differ within the tolerance yellow\n"
        "  --force           replace an existing DIFF.png\n\n"
        "Exit status: 0 within tolerance, 1 not (or the sizes differ), 2 unreadable\n"
        "input, an image over the pixel limit or bad usage, 3 the diff image could not\n"
        "be written.\n");
}

int cmd_diff(int argc, char **argv)
{
    const char *path[2] = {NULL, NULL}, *out = NULL;
    bool force = false;
    render_diff_def d = render_diff_default_def();
    long long max_pixels = RENDER_PNG_MAX_PIXELS_DEFAULT;
    int npath = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        bool takes = !strcmp(o, "--tolerance") || !strcmp(o, "--max-fraction") ||
                     !strcmp(o, "--max-pixels") || !strcmp(o, "--out");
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
            d.tolerance = (int)n;
        } else if (!strcmp(o, "--max-fraction")) {
            errno = 0;
            double v = strtod(argv[++i], &e);
            if (e == argv[i] || *e || errno || !(v >= 0.0 && v <= 1.0)) {
                fprintf(stderr, "marie diff: --max-fraction %s: a number 0..1\n", argv[i]);
                return 2;
            }
            d.max_fraction = v;
        } else if (!strcmp(o, "--max-pixels")) {
            errno = 0;
            long long n = strtoll(argv[++i], &e, 10);
            if (e == argv[i] || *e || errno || n < 1 || n > 65536LL * 65536LL) {
                fprintf(stderr, "marie diff: --max-pixels %s: an integer 1..%lld\n", argv[i],
                        65536LL * 65536LL);
                return 2;
            }
            max_pixels = n;
        } else if (!strcmp(o, "--out")) {
            out = argv[++i];
        } else if (!strcmp(o, "--force")) {
            force = true;
        } else if (o[0] == '-' && o[1]) {
            fprintf(stderr, "marie diff: unknown option '%s'\n", o);
            diff_usage(stderr);
            return 2;
        } else if (npath == 2) {
            fprintf(stderr, "marie diff: two images only ('%s' is a third)\n", o);
            return 2;
        } else {
            path[npath++] = o;
        }
    }
    if (npath != 2) {
        fprintf(stderr, "marie diff: two images needed\n");
        diff_usage(stderr);
        return 2;
    }
    if (out && !force && access(out, F_OK) == 0) {
        fprintf(stderr, "marie diff: %s exists; it is kept (use --force to replace it)\n", out);
        return 2;
    }
    char err[1024];
    render_image im[2] = {{0}};
    for (int k = 0; k < 2; k++) {
        int rc = render_png_read_max(path[k], max_pixels, &im[k], err, sizeof err);
        if (rc) {
            fprintf(stderr, "marie diff: %s%s\n", err,
                    rc == -2 ? " (--max-pixels N raises the limit)" : "");
            render_image_free(&im[0]);
            return 2;
        }
    }
    render_diff_result r;
    render_image dimg = {0};
    int status = 2;
    if (render_diff(&im[0], &im[1], &d, &r, out ? &dimg : NULL, err, sizeof err)) {
        fprintf(stderr, "marie diff: %s\n", err);
        goto done;
    }
    if (!r.same_size) {
        printf("sizes differ: %s is %dx%d, %s is %dx%d\n", path[0], im[0].width, im[0].height,
               path[1], im[1].width, im[1].height);
        status = 1;
        goto done;
    }
    printf("size: %dx%d\n", im[0].width, im[0].height);
    printf("differing pixels: %ld of %ld (%.4f %%), tolerance %d\n", r.differing, r.pixels,
           100.0 * r.fraction, d.tolerance);
    printf("largest channel difference: %d\n", r.max_diff);
    if (isinf(r.psnr))
        printf("PSNR: inf dB (identical)\n");
    else
        printf("PSNR: %.2f dB\n", r.psnr);
    printf("%s: fraction %.6g %s %.6g\n", r.pass ? "pass" : "FAIL", r.fraction,
           r.pass ? "<=" : ">", d.max_fraction);
    status = r.pass ? 0 : 1;
    if (out) {
        render_png_def png = render_png_default_def();
        if (render_png_write(out, &dimg, &png, err, sizeof err)) {
            fprintf(stderr, "marie diff: %s\n", err);
            status = 3;
        }
    }
done:
    render_image_free(&dimg);
    render_image_free(&im[0]);
    render_image_free(&im[1]);
    return status;
}
