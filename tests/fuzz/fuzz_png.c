/*
 * fuzz_png.c - the PNG reader of `marie diff`: render_png_read_max(), then
 * render_diff() of what it read against itself, which must find no
 * difference.
 *
 * Before the bytes are read, the CRC of every whole chunk is set right, so
 * that mutations reach the chunk readers and the decoder rather than
 * stopping at the CRC check (what libpng's own fuzzer does with
 * png_set_crc_action). The limit is 4 Mpx, not the reader's default of
 * 64 Mpx, so that one input stays well under libFuzzer's timeout of 1 s;
 * a size over the limit takes the same path at any limit.
 */
#include <stdlib.h>
#include <string.h>

#include "fuzz_priv.h"
#include "render.h"

#define FUZZ_PNG_MAX_PIXELS (1LL << 22)

/* CRC-32 of PNG chunks (ISO 3309, as zlib's crc32). */
static uint32_t png_crc(const uint8_t *p, size_t n)
{
    static uint32_t table[256];
    if (!table[1])
        for (uint32_t i = 0; i < 256; i++) {
            uint32_t c = i;
            for (int k = 0; k < 8; k++)
                c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
            table[i] = c;
        }
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++)
        c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
    return c ^ 0xffffffffu;
}

/* Rewrites the CRC of every chunk that is whole, from the signature on. */
static void fix_crcs(uint8_t *b, size_t size)
{
    size_t at = 8;
    while (at + 12 <= size) {
        uint32_t len = (uint32_t)b[at] << 24 | (uint32_t)b[at + 1] << 16 |
                       (uint32_t)b[at + 2] << 8 | b[at + 3];
        if (len > size - at - 12)
            break;
        uint32_t c = png_crc(b + at + 4, (size_t)len + 4);
        uint8_t *p = b + at + 8 + len;
        p[0] = (uint8_t)(c >> 24);
        p[1] = (uint8_t)(c >> 16);
        p[2] = (uint8_t)(c >> 8);
        p[3] = (uint8_t)c;
        at += (size_t)len + 12;
    }
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t *copy = malloc(size ? size : 1);
    if (!copy)
        return 0;
    memcpy(copy, data, size);
    fix_crcs(copy, size);
    const char *path = fuzz_file(copy, size);
    free(copy);
    char err[2048] = "";
    render_image im;
    int rc = render_png_read_max(path, FUZZ_PNG_MAX_PIXELS, &im, err, sizeof err);
    if (rc && im.px)
        fuzz_fail("render_png_read_max", "failed but left pixels in the image");
    if (rc == -2) { /* over the limit: said so, nothing allocated */
        if (!strstr(err, "is more than the limit of"))
            fuzz_fail("render_png_read_max", "refused for its size without saying so");
        return 0;
    }
    fuzz_check(rc, err, "render_png_read_max");
    if (rc)
        return 0;
    if (im.width < 1 || im.height < 1 || (long long)im.width * im.height > FUZZ_PNG_MAX_PIXELS)
        fuzz_fail("render_png_read_max", "an image of a size it should have refused");
    render_diff_def d = render_diff_default_def();
    render_diff_result r;
    render_image diff;
    err[0] = '\0';
    rc = render_diff(&im, &im, &d, &r, &diff, err, sizeof err);
    fuzz_check(rc, err, "render_diff");
    if (!rc && (!r.pass || r.differing || r.max_diff))
        fuzz_fail("render_diff", "an image differs from itself");
    render_image_free(&diff);
    render_image_free(&im);
    return 0;
}
