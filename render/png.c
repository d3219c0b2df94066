/*
 * png.c - PNG encoding (frames through libdeflate, or libpng with zlib) and
 * decoding, with libpng.
 *
 * libpng reports errors by longjmp: every function here sets its jump point
 * before the first libpng call and frees everything on the way out.
 */
#include <errno.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libdeflate.h>
#include <png.h>
#include <zlib.h>

#include "render.h"

render_png_def render_png_default_def(void)
{
    return (render_png_def){
        .libpng_defaults = false,
        .encoder = RENDER_PNG_ENCODER_FRAMES,
        .filter = RENDER_PNG_FILTER_NONE,
        .level = 2,
        .strategy = RENDER_PNG_STRATEGY_DEFAULT,
        .alpha = false,
    };
}

/* Where libpng's messages end up before the longjmp. */
typedef struct png_io {
    char *err;
    size_t errlen;
    const char *what;      /* file name, or "PNG encoder" */
    unsigned char *data;   /* encoder output */
    size_t size, cap;
    FILE *f;               /* decoder input */
    long long max_pixels;  /* decoder: the limit on width x height */
    bool too_large;        /* decoder: refused for the limit */
} png_io;

static void on_error(png_structp png, png_const_charp msg)
{
    png_io *io = png_get_error_ptr(png);
    snprintf(io->err, io->errlen, "%s: %s", io->what, msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    /* Warnings (unknown chunks, gamma oddities) do not change the pixels we read. */
    (void)png;
    (void)msg;
}

static void on_write(png_structp png, png_bytep bytes, size_t n)
{
    png_io *io = png_get_io_ptr(png);
    if (io->size + n > io->cap) {
        size_t cap = io->cap ? io->cap : 65536;
        while (cap < io->size + n)
            cap *= 2;
        unsigned char *d = realloc(io->data, cap);
        if (!d)
            png_error(png, "out of memory for the encoded image");
        io->data = d;
        io->cap = cap;
    }
    memcpy(io->data + io->size, bytes, n);
    io->size += n;
}

static void on_flush(png_structp png)
{
    (void)png;
}

static int filter_flags(render_png_filter f)
{
    switch (f) {
    case RENDER_PNG_FILTER_NONE: return PNG_FILTER_NONE;
    case RENDER_PNG_FILTER_SUB: return PNG_FILTER_SUB;
    case RENDER_PNG_FILTER_UP: return PNG_FILTER_UP;
    case RENDER_PNG_FILTER_AVG: return PNG_FILTER_AVG;
    case RENDER_PNG_FILTER_PAETH: return PNG_FILTER_PAETH;
    case RENDER_PNG_FILTER_ADAPTIVE: return PNG_ALL_FILTERS;
    }
    return -1;
}

/* The libpng part of the encoder: everything between setjmp and the end. */
static int encode(png_structp png, png_infop info, const render_image *im,
                  const render_png_def *d, png_io *io)
{
    if (setjmp(png_jmpbuf(png)))
        return -1;
    png_set_write_fn(png, io, on_write, on_flush);
    if (!d->libpng_defaults) {
        png_set_filter(png, PNG_FILTER_TYPE_BASE, filter_flags(d->filter));
        png_set_compression_level(png, d->level);
        png_set_compression_strategy(png, d->strategy == RENDER_PNG_STRATEGY_RLE        ? Z_RLE
                                          : d->strategy == RENDER_PNG_STRATEGY_FILTERED ? Z_FILTERED
                                                                                        : Z_DEFAULT_STRATEGY);
        /* Fewer, larger zlib calls. */
        png_set_compression_buffer_size(png, 1 << 17);
    }
    png_set_IHDR(png, info, (png_uint_32)im->width, (png_uint_32)im->height, 8,
                 d->alpha ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    png_write_info(png, info);
    /* Our words are 0xAARRGGBB: B,G,R,A bytes on little-endian, A,R,G,B on big-endian. */
#if __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    if (d->alpha)
        png_set_swap_alpha(png);
    else
        png_set_filler(png, 0, PNG_FILLER_BEFORE);
#else
    png_set_bgr(png);
    if (!d->alpha)
        png_set_filler(png, 0, PNG_FILLER_AFTER);
#endif
    for (int y = 0; y < im->height; y++)
        png_write_row(png, (png_const_bytep)im->px + (size_t)y * (size_t)im->stride);
    png_write_end(png, NULL);
    return 0;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* Ends the chunk whose type starts at p + at and whose data is n bytes: its
   length before, its CRC after. Returns the offset past the CRC. */
static size_t end_chunk(unsigned char *p, size_t at, size_t n)
{
    put_be32(p + at - 4, (uint32_t)n);
    put_be32(p + at + 4 + n, libdeflate_crc32(0, p + at, n + 4));
    return at + 4 + n + 4;
}

/* Starts a chunk of the given type at offset o. Returns the type's offset. */
static size_t begin_chunk(unsigned char *p, size_t o, const char *type)
{
    memcpy(p + o + 4, type, 4);
    return o + 4;
}

/*
 * What a frame's encoding needs besides the image: libdeflate's compressor
 * and the scanline and output buffers. Fresh ones cost more than the
 * compression itself (the kernel zeroes every page on first touch), so they
 * are kept between frames in a small pool shared by the threads that write
 * frames, and freed when the program ends.
 */
typedef struct frame_buffers {
    struct libdeflate_compressor *c;
    unsigned char *raw, *out;
    size_t raw_cap, out_cap;
    struct frame_buffers *next;
} frame_buffers;

enum { POOL_MAX = 4, FRAME_LEVEL = 1 };
static pthread_mutex_t pool_lock = PTHREAD_MUTEX_INITIALIZER;
static frame_buffers *pool;
static int pool_n;

static void buffers_free(frame_buffers *fb)
{
    if (!fb)
        return;
    libdeflate_free_compressor(fb->c);
    free(fb->raw);
    free(fb->out);
    free(fb);
}

static frame_buffers *buffers_take(void)
{
    pthread_mutex_lock(&pool_lock);
    frame_buffers *fb = pool;
    if (fb) {
        pool = fb->next;
        pool_n--;
    }
    pthread_mutex_unlock(&pool_lock);
    if (fb)
        return fb;
    if (!(fb = calloc(1, sizeof *fb)) || !(fb->c = libdeflate_alloc_compressor(FRAME_LEVEL))) {
        free(fb);
        return NULL;
    }
    return fb;
}

static void buffers_give(frame_buffers *fb)
{
    pthread_mutex_lock(&pool_lock);
    if (pool_n < POOL_MAX) {
        fb->next = pool;
        pool = fb;
        pool_n++;
        fb = NULL;
    }
    pthread_mutex_unlock(&pool_lock);
    buffers_free(fb);
}

__attribute__((destructor)) static void pool_free(void)
{
    while (pool) {
        frame_buffers *fb = pool;
        pool = fb->next;
        buffers_free(fb);
    }
    pool_n = 0;
}

/* Makes *buf hold n bytes at least. 0, or -1 when out of memory. */
static int reserve(unsigned char **buf, size_t *cap, size_t n)
{
    if (*cap >= n)
        return 0;
    unsigned char *b = realloc(*buf, n);
    if (!b)
        return -1;
    *buf = b;
    *cap = n;
    return 0;
}

/*
 * The scanlines of a frame as PNG stores them: every row is filter type 0
 * (none) then its R, G, B (and A) bytes. Rendered frames are mostly flat
 * colour, which the compressor finds as matches one pixel to the left or one
 * row above whatever the filter; none is the fastest (docs/render.md).
 */
static void scanlines(const render_image *im, bool alpha, unsigned char *buf)
{
    size_t bpp = alpha ? 4 : 3, row = 1 + bpp * (size_t)im->width;
    for (int y = 0; y < im->height; y++) {
        const uint32_t *px = (const uint32_t *)((const unsigned char *)im->px +
                                                (size_t)y * (size_t)im->stride);
        unsigned char *o = buf + (size_t)y * row;
        *o++ = 0;
        for (int x = 0; x < im->width; x++) {
            uint32_t c = px[x];
            o[0] = (unsigned char)(c >> 16);
            o[1] = (unsigned char)(c >> 8);
            o[2] = (unsigned char)c;
            if (alpha)
                o[3] = (unsigned char)(c >> 24);
            o += bpp;
        }
    }
}

/*
 * The PNG of the frame encoder: signature, IHDR, one IDAT with the zlib
 * stream of libdeflate at level 1, IEND. No other chunk, so the same pixels
 * give the same bytes (with the same libdeflate).
 */
static int encode_frame(const render_image *im, bool alpha, unsigned char **data, size_t *size,
                        char *err, size_t errlen)
{
    static const unsigned char signature[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
    size_t nraw = (1 + (alpha ? 4u : 3u) * (size_t)im->width) * (size_t)im->height;
    frame_buffers *fb = buffers_take();
    if (!fb || reserve(&fb->raw, &fb->raw_cap, nraw))
        goto oom;
    size_t bound = libdeflate_zlib_compress_bound(fb->c, nraw);
    /* signature, IHDR (12 + 13), IDAT head and CRC (12), IEND (12) */
    if (reserve(&fb->out, &fb->out_cap, 8 + 25 + 12 + bound + 12))
        goto oom;
    scanlines(im, alpha, fb->raw);
    unsigned char *p = fb->out;
    memcpy(p, signature, 8);
    size_t at = begin_chunk(p, 8, "IHDR");
    put_be32(p + at + 4, (uint32_t)im->width);
    put_be32(p + at + 8, (uint32_t)im->height);
    /* 8 bits per sample, RGB (2) or RGBA (6), deflate, adaptive filtering method, no interlace. */
    const unsigned char ihdr_tail[5] = {8, alpha ? 6 : 2, 0, 0, 0};
    memcpy(p + at + 12, ihdr_tail, 5);
    size_t o = end_chunk(p, at, 13);
    at = begin_chunk(p, o, "IDAT");
    size_t z = libdeflate_zlib_compress(fb->c, fb->raw, nraw, p + at + 4, bound);
    if (!z)
        goto oom;
    o = end_chunk(p, at, z);
    at = begin_chunk(p, o, "IEND");
    o = end_chunk(p, at, 0);
    if (!(*data = malloc(o)))
        goto oom;
    memcpy(*data, p, o);
    *size = o;
    buffers_give(fb);
    return 0;
oom:
    if (fb)
        buffers_give(fb);
    snprintf(err, errlen, "PNG encoder: out of memory for a %dx%d image", im->width, im->height);
    return -1;
}

int render_png_encode(const render_image *im, const render_png_def *d, unsigned char **data,
                      size_t *size, char *err, size_t errlen)
{
    *data = NULL;
    *size = 0;
    if (!im || !im->px || im->width < 1 || im->height < 1 || im->stride < 4 * im->width) {
        snprintf(err, errlen, "PNG encoder: empty or malformed image");
        return -1;
    }
    if (!d->libpng_defaults &&
        (d->level < 0 || d->level > 9 || filter_flags(d->filter) < 0 ||
         (d->strategy != RENDER_PNG_STRATEGY_DEFAULT && d->strategy != RENDER_PNG_STRATEGY_FILTERED &&
          d->strategy != RENDER_PNG_STRATEGY_RLE) ||
         (d->encoder != RENDER_PNG_ENCODER_FRAMES && d->encoder != RENDER_PNG_ENCODER_LIBPNG))) {
        snprintf(err, errlen,
                 "PNG encoder: zlib level %d, filter %d, strategy %d or encoder %d out of range",
                 d->level, (int)d->filter, (int)d->strategy, (int)d->encoder);
        return -1;
    }
    if (!d->libpng_defaults && d->encoder == RENDER_PNG_ENCODER_FRAMES)
        return encode_frame(im, d->alpha, data, size, err, errlen);
    png_io io = {.err = err, .errlen = errlen, .what = "PNG encoder"};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &io, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        snprintf(err, errlen, "PNG encoder: out of memory");
        return -1;
    }
    int rc = encode(png, info, im, d, &io);
    png_destroy_write_struct(&png, &info);
    if (rc) {
        free(io.data);
        return -1;
    }
    *data = io.data;
    *size = io.size;
    return 0;
}

int render_png_write(const char *path, const render_image *im, const render_png_def *d,
                     char *err, size_t errlen)
{
    unsigned char *data;
    size_t size;
    if (render_png_encode(im, d, &data, &size, err, errlen))
        return -1;
    FILE *f = fopen(path, "wb");
    if (!f) {
        snprintf(err, errlen, "cannot create %s: %s", path, strerror(errno));
        free(data);
        return -1;
    }
    size_t n = fwrite(data, 1, size, f);
    int werr = ferror(f) ? errno : 0;
    free(data);
    if (fclose(f) != 0 || n != size) {
        snprintf(err, errlen, "cannot write %s: %s", path, strerror(werr ? werr : errno));
        /* A broken image is no image: a full disk leaves none behind. */
        remove(path);
        return -1;
    }
    return 0;
}

/* The libpng part of the decoder. rows and out->px are freed by the caller. */
static int decode(png_structp png, png_infop info, png_io *io, render_image *out,
                  png_bytep **rows)
{
    if (setjmp(png_jmpbuf(png)))
        return -1;
    png_init_io(png, io->f);
    png_set_sig_bytes(png, 8);
    /* libpng's own limit (a million pixels a side) would refuse some sizes
       before ours, with another message: leave the size to the check below. */
    png_set_user_limits(png, 0x7fffffffu, 0x7fffffffu);
    /* Skip every ancillary chunk but tRNS unread: the pixels do not depend
       on them (no gamma or colour management is applied), and libpng
       allocates the length a text or ICC chunk declares, up to 2 GiB, before
       it finds the file shorter (its limit on chunk memory, a "benign" error
       on reading, only warns). */
    png_set_keep_unknown_chunks(png, PNG_HANDLE_CHUNK_NEVER, NULL, -1);
    png_read_info(png, info);
    png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    /* The size from the header, before anything of the image's size is allocated. */
    if ((unsigned long long)w * h > (unsigned long long)io->max_pixels) {
        char msg[160];
        snprintf(msg, sizeof msg, "%lux%lu pixels (%llu) is more than the limit of %lld pixels",
                 (unsigned long)w, (unsigned long)h, (unsigned long long)w * h, io->max_pixels);
        io->too_large = true;
        png_error(png, msg);
    }
    if (w > 65536 || h > 65536)
        png_error(png, "image larger than 65536 pixels on a side");
    int type = png_get_color_type(png, info);
    /* Everything becomes 8-bit RGBA, then our native 0xAARRGGBB words. */
    png_set_expand(png);
    png_set_scale_16(png);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(png);
    if (!(type & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
#if __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    png_set_swap_alpha(png);
#else
    png_set_bgr(png);
#endif
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != (size_t)w * 4)
        png_error(png, "unexpected row layout after conversion to RGBA");
    if (render_image_alloc(out, (int)w, (int)h, io->err, io->errlen))
        png_error(png, "out of memory for the image");
    *rows = malloc(sizeof **rows * h);
    if (!*rows)
        png_error(png, "out of memory for the row table");
    for (png_uint_32 y = 0; y < h; y++)
        (*rows)[y] = (png_bytep)out->px + (size_t)y * (size_t)out->stride;
    png_read_image(png, *rows);
    png_read_end(png, NULL);
    return 0;
}

int render_png_read(const char *path, render_image *out, char *err, size_t errlen)
{
    return render_png_read_max(path, RENDER_PNG_MAX_PIXELS_DEFAULT, out, err, errlen);
}

int render_png_read_max(const char *path, long long max_pixels, render_image *out, char *err,
                        size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (max_pixels < 1) {
        snprintf(err, errlen, "%s: pixel limit %lld: must be at least 1", path, max_pixels);
        return -1;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "cannot open %s: %s", path, strerror(errno));
        return -1;
    }
    unsigned char sig[8];
    size_t n = fread(sig, 1, sizeof sig, f);
    if (n != sizeof sig || png_sig_cmp(sig, 0, sizeof sig)) {
        snprintf(err, errlen, "%s: not a PNG file (no PNG signature)", path);
        fclose(f);
        return -1;
    }
    png_io io = {.err = err, .errlen = errlen, .what = path, .f = f, .max_pixels = max_pixels};
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &io, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        fclose(f);
        snprintf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    png_bytep *rows = NULL;
    int rc = decode(png, info, &io, out, &rows);
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    fclose(f);
    if (rc) {
        render_image_free(out);
        if (io.too_large)
            return -2;
        /* libpng says "Read Error" when the file ends early; say it plainly. */
        if (strstr(err, "Read Error"))
            snprintf(err, errlen, "%s: truncated PNG (the file ends before the image data)", path);
        return -1;
    }
    return 0;
}
