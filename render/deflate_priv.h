/*
 * deflate_priv.h - a zlib stream encoder made for rendered frames (deflate.c).
 */
#ifndef MARIE_RENDER_DEFLATE_H
#define MARIE_RENDER_DEFLATE_H

#include <stdbool.h>
#include <stddef.h>

#include "render.h"

/* A growing byte buffer. */
typedef struct render_bytes {
    unsigned char *data;
    size_t size, cap;
} render_bytes;

/* Makes room for n more bytes. 0, or -1 when out of memory. */
int render_bytes_reserve(render_bytes *b, size_t n);

/*
 * Appends to out the zlib stream of im's PNG scanlines: every row is filter
 * type 0 (none) followed by its R, G, B (and A if alpha) bytes. Same pixels,
 * same bytes. 0, or -1 when out of memory (out keeps what it had).
 */
int render_deflate_rows(const render_image *im, bool alpha, render_bytes *out);

#endif
