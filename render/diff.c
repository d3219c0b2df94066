/* diff.c - pixel comparison of two images, for golden-image tests and CI. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"

render_diff_def render_diff_default_def(void)
{
    return (render_diff_def){.tolerance = 0, .max_fraction = 0.0};
}

static int channel(uint32_t p, int shift)
{
    return (int)((p >> shift) & 0xffu);
}

/* The diff image's pixel: grey of a at a third of its brightness, or a marker colour. */
static uint32_t diff_pixel(uint32_t pa, int maxd, int tolerance)
{
    if (maxd > tolerance) {
        /* Brighter red for larger differences, never too dark to see. */
        int v = 128 + maxd / 2;
        return 0xff000000u | (uint32_t)v << 16;
    }
    if (maxd > 0)
        return 0xffc0c000u;
    int grey = (channel(pa, 16) * 77 + channel(pa, 8) * 150 + channel(pa, 0) * 29) >> 8;
    grey /= 3;
    return 0xff000000u | (uint32_t)grey << 16 | (uint32_t)grey << 8 | (uint32_t)grey;
}

int render_diff(const render_image *a, const render_image *b, const render_diff_def *d,
                render_diff_result *res, render_image *diff, char *err, size_t errlen)
{
    memset(res, 0, sizeof *res);
    if (diff)
        memset(diff, 0, sizeof *diff);
    if (!a || !b || !a->px || !b->px) {
        snprintf(err, errlen, "image diff: missing image");
        return -1;
    }
    if (d->tolerance < 0 || d->tolerance > 255 || !(d->max_fraction >= 0.0) ||
        !(d->max_fraction <= 1.0)) {
        snprintf(err, errlen, "image diff: tolerance %d must be 0..255 and the fraction "
                              "%g must be 0..1", d->tolerance, d->max_fraction);
        return -1;
    }
    if (a->width != b->width || a->height != b->height) {
        res->psnr = NAN;
        res->fraction = NAN;
        return 0;
    }
    res->same_size = true;
    if (diff && render_image_alloc(diff, a->width, a->height, err, errlen))
        return -1;
    double sq = 0.0;
    for (int y = 0; y < a->height; y++) {
        const uint32_t *ra = (const uint32_t *)((const unsigned char *)a->px + (size_t)y * (size_t)a->stride);
        const uint32_t *rb = (const uint32_t *)((const unsigned char *)b->px + (size_t)y * (size_t)b->stride);
        uint32_t *rd = diff ? (uint32_t *)((unsigned char *)diff->px + (size_t)y * (size_t)diff->stride) : NULL;
        /* Squared errors of one row stay exact in an integer. */
        uint64_t rowsq = 0;
        for (int x = 0; x < a->width; x++) {
            int maxd = 0;
            for (int s = 0; s < 32; s += 8) {
                int c = abs(channel(ra[x], s) - channel(rb[x], s));
                if (c > maxd)
                    maxd = c;
                if (s < 24)
                    rowsq += (uint64_t)(c * c);
            }
            if (maxd > d->tolerance)
                res->differing++;
            if (maxd > res->max_diff)
                res->max_diff = maxd;
            if (rd)
                rd[x] = diff_pixel(ra[x], maxd, d->tolerance);
        }
        sq += (double)rowsq;
    }
    res->pixels = (long)a->width * a->height;
    res->fraction = (double)res->differing / (double)res->pixels;
    double mse = sq / (3.0 * (double)res->pixels);
    res->psnr = mse > 0.0 ? 10.0 * log10(255.0 * 255.0 / mse) : INFINITY;
    res->pass = res->fraction <= d->max_fraction;
    return 0;
}
