/*
 * deflate.c - a zlib stream (RFC 1950/1951) encoder made for rendered frames.
 *
 * Rendered frames are mostly flat colour: zlib spends its time hashing every
 * byte to find matches that, in these images, are nearly always the pixel to
 * the left or one of the three pixels above. This encoder looks only there
 * (distances of one pixel, one row, one row plus or minus one pixel): on the
 * frames of docs/render.md it is twice as fast as libpng with zlib's fastest
 * level and, with Huffman codes made afresh for every band of rows, a little
 * smaller than zlib's level 2.
 *
 * Rows are converted and matched in bands of about 128 KiB (plus the row
 * before, which matches look back into); each band, or each 16384 tokens of
 * it, becomes one dynamic Huffman block, or stored blocks when that would be
 * smaller (noise).
 */
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <zlib.h>

#include "deflate_priv.h"

enum {
    MIN_MATCH = 3,
    MAX_MATCH = 258,
    WINDOW = 32768,        /* farthest distance deflate allows */
    BAND_BYTES = 131072,   /* rows converted and matched at a time */
    BLOCK_TOKENS = 16384,  /* a block ends here at the latest */
    LITLEN = 286,          /* literal/length alphabet: 0..255, 256 end, 257..285 lengths */
    DISTS = 30,
    CODELENS = 19,
    MAX_BITS = 15,         /* longest literal/length or distance code */
    MAX_CL_BITS = 7,       /* longest code-length code */
};

/* RFC 1951 3.2.5: lengths 3..258 and distances 1..32768 as a symbol plus extra bits. */
static const uint16_t len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                      31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
static const uint8_t len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                      2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
static const uint16_t dist_base[DISTS] = {1,    2,    3,    4,    5,    7,     9,     13,    17,  25,
                                          33,   49,   65,   97,   129,  193,   257,   385,   513, 769,
                                          1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
static const uint8_t dist_extra[DISTS] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                          6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

/* Symbol lookups: length - 3, and (d - 1) or 256 + (d - 1) / 128 for longer distances. */
static uint8_t len_sym[MAX_MATCH - MIN_MATCH + 1];
static uint8_t dist_sym[512];
static pthread_once_t tables_once = PTHREAD_ONCE_INIT;

static void tables_init(void)
{
    for (int c = 0; c < 29; c++)
        for (int l = len_base[c]; l < len_base[c] + (1 << len_extra[c]) && l <= MAX_MATCH; l++)
            len_sym[l - MIN_MATCH] = (uint8_t)c;
    /* 258 has a code of its own (285), not 284 with extra bits 31. */
    len_sym[MAX_MATCH - MIN_MATCH] = 28;
    for (int c = 0; c < DISTS; c++)
        for (int d = dist_base[c]; d < dist_base[c] + (1 << dist_extra[c]); d++)
            dist_sym[d <= 256 ? d - 1 : 256 + ((d - 1) >> 7)] = (uint8_t)c;
}

static inline int dist_symbol(unsigned d)
{
    return dist_sym[d <= 256 ? d - 1 : 256 + ((d - 1) >> 7)];
}

int render_bytes_reserve(render_bytes *b, size_t n)
{
    if (b->cap - b->size >= n)
        return 0;
    size_t cap = b->cap ? b->cap : 65536;
    while (cap - b->size < n)
        cap *= 2;
    unsigned char *d = realloc(b->data, cap);
    if (!d)
        return -1;
    b->data = d;
    b->cap = cap;
    return 0;
}

/* --- Huffman codes ---------------------------------------------------------------------- */

typedef struct leaf {
    uint32_t freq;
    uint16_t sym;
} leaf;

static int leaf_cmp(const void *a, const void *b)
{
    const leaf *x = a, *y = b;
    if (x->freq != y->freq)
        return x->freq < y->freq ? -1 : 1;
    return x->sym < y->sym ? -1 : 1;
}

/*
 * Code lengths of at most `limit` bits for n symbols of the given
 * frequencies (0 for unused). Huffman's construction with two queues over
 * the sorted leaves; when a code comes out too long, the frequencies are
 * flattened and it is built again (rare, and deterministic).
 */
static void code_lengths(const uint32_t *freq, int n, int limit, uint8_t *len)
{
    leaf lv[LITLEN];
    uint32_t f[LITLEN];
    memcpy(f, freq, sizeof *f * (size_t)n);
    for (;;) {
        int m = 0;
        for (int i = 0; i < n; i++)
            if (f[i])
                lv[m++] = (leaf){f[i], (uint16_t)i};
        memset(len, 0, (size_t)n);
        if (m == 0)
            return;
        if (m == 1) {
            len[lv[0].sym] = 1;
            return;
        }
        qsort(lv, (size_t)m, sizeof *lv, leaf_cmp);
        /* Nodes 0..m-1 are the leaves in order, m.. the internal nodes as they are made. */
        uint64_t w[2 * LITLEN];
        int parent[2 * LITLEN], depth[2 * LITLEN];
        for (int i = 0; i < m; i++)
            w[i] = lv[i].freq;
        int next_leaf = 0, next_node = m, nodes = m;
        for (int k = 0; k < m - 1; k++) {
            int pick[2];
            for (int j = 0; j < 2; j++)
                pick[j] = next_leaf < m && (next_node >= nodes || w[next_leaf] <= w[next_node])
                              ? next_leaf++
                              : next_node++;
            w[nodes] = w[pick[0]] + w[pick[1]];
            parent[pick[0]] = parent[pick[1]] = nodes;
            nodes++;
        }
        depth[nodes - 1] = 0;
        int longest = 0;
        for (int i = nodes - 2; i >= 0; i--)
            depth[i] = depth[parent[i]] + 1;
        for (int i = 0; i < m; i++) {
            len[lv[i].sym] = (uint8_t)depth[i];
            if (depth[i] > longest)
                longest = depth[i];
        }
        if (longest <= limit)
            return;
        for (int i = 0; i < n; i++)
            if (f[i])
                f[i] = (f[i] >> 1) | 1;
    }
}

/*
 * Gives an unused symbol a count if fewer than two are used: a code of one
 * symbol cannot be complete, and inflaters refuse incomplete code-length codes.
 */
static void two_codes_at_least(uint32_t *freq, int n)
{
    int used = 0;
    for (int i = 0; i < n; i++)
        used += freq[i] != 0;
    for (int i = 0; i < n && used < 2; i++)
        if (!freq[i]) {
            freq[i] = 1;
            used++;
        }
}

/* Canonical codes (RFC 1951 3.2.2), bit-reversed: deflate sends them first bit first. */
static void canonical_codes(const uint8_t *len, int n, uint16_t *code)
{
    int count[MAX_BITS + 1] = {0}, next[MAX_BITS + 1];
    for (int i = 0; i < n; i++)
        count[len[i]]++;
    count[0] = 0;
    int c = 0;
    for (int b = 1; b <= MAX_BITS; b++) {
        c = (c + count[b - 1]) << 1;
        next[b] = c;
    }
    for (int i = 0; i < n; i++) {
        if (!len[i])
            continue;
        unsigned v = (unsigned)next[len[i]]++, r = 0;
        for (int k = 0; k < len[i]; k++, v >>= 1)
            r = (r << 1) | (v & 1);
        code[i] = (uint16_t)r;
    }
}

/* --- the encoder ------------------------------------------------------------------------ */

/* A token: a literal byte (< 256), or MATCH | length << 16 | distance (at most 32768). */
#define MATCH 0x80000000u

typedef struct encoder {
    render_bytes *out;
    unsigned char *p;      /* next output byte (room reserved per block) */
    uint64_t acc;          /* bits not yet written, first bit lowest */
    int nbits;
    uint32_t *tok;
    int ntok;
    uint32_t lit_freq[LITLEN], dist_freq[DISTS];
} encoder;

static inline void put_bits(encoder *e, uint32_t v, int n)
{
    e->acc |= (uint64_t)v << e->nbits;
    e->nbits += n;
    if (e->nbits >= 32) {
        e->p[0] = (unsigned char)e->acc;
        e->p[1] = (unsigned char)(e->acc >> 8);
        e->p[2] = (unsigned char)(e->acc >> 16);
        e->p[3] = (unsigned char)(e->acc >> 24);
        e->p += 4;
        e->acc >>= 32;
        e->nbits -= 32;
    }
}

/* Pads to a byte boundary and writes out what is pending. */
static void align_bytes(encoder *e)
{
    while (e->nbits > 0) {
        *e->p++ = (unsigned char)e->acc;
        e->acc >>= 8;
        e->nbits -= 8;
    }
    e->acc = 0;
    e->nbits = 0;
}

/* Reserves room for n more bytes, keeping e->p valid. */
static int reserve(encoder *e, size_t n)
{
    e->out->size = (size_t)(e->p - e->out->data);
    if (render_bytes_reserve(e->out, n + 16))
        return -1;
    e->p = e->out->data + e->out->size;
    return 0;
}

/* The code lengths of both alphabets, run-length coded with the code-length alphabet. */
typedef struct block_header {
    int hlit, hdist, hclen, nrle;
    uint8_t rle[LITLEN + DISTS], rle_extra[LITLEN + DISTS];
    uint8_t cl_len[CODELENS];
    uint16_t cl_code[CODELENS];
    long bits;
} block_header;

static const uint8_t cl_order[CODELENS] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5,
                                           11, 4, 12, 3, 13, 2, 14, 1, 15};

static void make_header(const uint8_t *lit_len, const uint8_t *dist_len, block_header *h)
{
    h->hlit = LITLEN;
    while (h->hlit > 257 && !lit_len[h->hlit - 1])
        h->hlit--;
    h->hdist = DISTS;
    while (h->hdist > 1 && !dist_len[h->hdist - 1])
        h->hdist--;
    uint8_t all[LITLEN + DISTS];
    int n = h->hlit + h->hdist;
    memcpy(all, lit_len, (size_t)h->hlit);
    memcpy(all + h->hlit, dist_len, (size_t)h->hdist);
    uint32_t freq[CODELENS] = {0};
    h->nrle = 0;
    /* 16 repeats the previous length 3..6 times, 17 and 18 give runs of 3..10 and 11..138 zeros. */
    for (int i = 0; i < n;) {
        int v = all[i], run = 1;
        while (i + run < n && all[i + run] == v)
            run++;
        if (v == 0 && run >= 3) {
            int k = run > 138 ? 138 : run;
            h->rle[h->nrle] = k >= 11 ? 18 : 17;
            h->rle_extra[h->nrle++] = (uint8_t)(k >= 11 ? k - 11 : k - 3);
            freq[k >= 11 ? 18 : 17]++;
            i += k;
            continue;
        }
        h->rle[h->nrle] = (uint8_t)v;
        h->rle_extra[h->nrle++] = 0;
        freq[v]++;
        i++;
        for (run--; v != 0 && run >= 3;) {
            int k = run > 6 ? 6 : run;
            h->rle[h->nrle] = 16;
            h->rle_extra[h->nrle++] = (uint8_t)(k - 3);
            freq[16]++;
            i += k;
            run -= k;
        }
    }
    two_codes_at_least(freq, CODELENS);
    code_lengths(freq, CODELENS, MAX_CL_BITS, h->cl_len);
    canonical_codes(h->cl_len, CODELENS, h->cl_code);
    h->hclen = CODELENS;
    while (h->hclen > 4 && !h->cl_len[cl_order[h->hclen - 1]])
        h->hclen--;
    static const uint8_t rle_bits[CODELENS] = {[16] = 2, [17] = 3, [18] = 7};
    h->bits = 3 + 5 + 5 + 4 + 3L * h->hclen;
    for (int i = 0; i < h->nrle; i++)
        h->bits += h->cl_len[h->rle[i]] + rle_bits[h->rle[i]];
}

/* Stored blocks of raw bytes (at most 65535 each), for data that does not compress. */
static void put_stored(encoder *e, const unsigned char *raw, size_t n)
{
    while (n > 0) {
        size_t k = n > 65535 ? 65535 : n;
        put_bits(e, 0, 3); /* not final, stored */
        align_bytes(e);
        e->p[0] = (unsigned char)k;
        e->p[1] = (unsigned char)(k >> 8);
        e->p[2] = (unsigned char)~k;
        e->p[3] = (unsigned char)(~k >> 8);
        memcpy(e->p + 4, raw, k);
        e->p += 4 + k;
        raw += k;
        n -= k;
    }
}

/* Ends the current block: its tokens, whose raw bytes are raw[0..n), become one block. */
static int end_block(encoder *e, const unsigned char *raw, size_t n)
{
    if (n == 0)
        return 0;
    e->lit_freq[256] = 1;
    two_codes_at_least(e->lit_freq, LITLEN);
    two_codes_at_least(e->dist_freq, DISTS);
    uint8_t lit_len[LITLEN], dist_len[DISTS];
    uint16_t lit_code[LITLEN], dist_code[DISTS];
    code_lengths(e->lit_freq, LITLEN, MAX_BITS, lit_len);
    code_lengths(e->dist_freq, DISTS, MAX_BITS, dist_len);
    canonical_codes(lit_len, LITLEN, lit_code);
    canonical_codes(dist_len, DISTS, dist_code);
    block_header h;
    make_header(lit_len, dist_len, &h);
    long bits = h.bits;
    for (int i = 0; i < LITLEN; i++)
        bits += (long)e->lit_freq[i] * (lit_len[i] + (i > 256 ? len_extra[i - 257] : 0));
    for (int i = 0; i < DISTS; i++)
        bits += (long)e->dist_freq[i] * (dist_len[i] + dist_extra[i]);
    size_t stored = n + 5 * (n / 65535 + 1);
    if (reserve(e, (size_t)bits / 8 < stored ? stored : (size_t)bits / 8 + 8))
        return -1;
    if ((size_t)bits / 8 >= stored) {
        put_stored(e, raw, n);
    } else {
        put_bits(e, 2 << 1, 3); /* not final, dynamic Huffman codes */
        put_bits(e, (uint32_t)(h.hlit - 257), 5);
        put_bits(e, (uint32_t)(h.hdist - 1), 5);
        put_bits(e, (uint32_t)(h.hclen - 4), 4);
        for (int i = 0; i < h.hclen; i++)
            put_bits(e, h.cl_len[cl_order[i]], 3);
        for (int i = 0; i < h.nrle; i++) {
            int s = h.rle[i];
            put_bits(e, h.cl_code[s], h.cl_len[s]);
            if (s >= 16)
                put_bits(e, h.rle_extra[i], s == 16 ? 2 : s == 17 ? 3 : 7);
        }
        for (int i = 0; i < e->ntok; i++) {
            uint32_t t = e->tok[i];
            if (!(t & MATCH)) {
                put_bits(e, lit_code[t], lit_len[t]);
                continue;
            }
            unsigned l = (t >> 16) & 0x1ff, d = t & 0xffff;
            int ls = len_sym[l - MIN_MATCH], ds = dist_symbol(d);
            put_bits(e, lit_code[257 + ls], lit_len[257 + ls]);
            put_bits(e, l - len_base[ls], len_extra[ls]);
            put_bits(e, dist_code[ds], dist_len[ds]);
            put_bits(e, d - dist_base[ds], dist_extra[ds]);
        }
        put_bits(e, lit_code[256], lit_len[256]);
    }
    e->ntok = 0;
    memset(e->lit_freq, 0, sizeof e->lit_freq);
    memset(e->dist_freq, 0, sizeof e->dist_freq);
    return 0;
}

/* How many bytes from a and b agree, up to max. */
static inline unsigned match_length(const unsigned char *a, const unsigned char *b, unsigned max)
{
    unsigned n = 0;
    while (n + 8 <= max) {
        uint64_t x, y;
        memcpy(&x, a + n, 8);
        memcpy(&y, b + n, 8);
        if (x != y) {
            /* The first differing byte: the lowest on little-endian machines, the
               highest otherwise. */
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
            return n + (unsigned)(__builtin_ctzll(x ^ y) >> 3);
#else
            return n + (unsigned)(__builtin_clzll(x ^ y) >> 3);
#endif
        }
        n += 8;
    }
    while (n < max && a[n] == b[n])
        n++;
    return n;
}

/*
 * adler32 (RFC 1950) of n more bytes. Eight bytes at a time: their sum and
 * their sum weighted 8, 7, ..., 1 come from two multiplications of 16-bit
 * lanes (no lane can overflow into the next): 1.5 to 2 times as fast as
 * zlib's byte loop.
 */
static uint32_t adler_update(uint32_t adler, const unsigned char *b, size_t n)
{
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    const uint64_t lanes = 0x00ff00ff00ff00ffull, ones = 0x0001000100010001ull;
    const uint64_t w_even = 2 | 4ull << 16 | 6ull << 32 | 8ull << 48;
    const uint64_t w_odd = 1 | 3ull << 16 | 5ull << 32 | 7ull << 48;
    uint64_t s1 = adler & 0xffff, s2 = adler >> 16;
    while (n >= 8) {
        /* 64-bit sums grow slowly enough to be reduced once every 64 KiB. */
        size_t k = n < 65536 ? n & ~(size_t)7 : 65536;
        for (const unsigned char *end = b + k; b < end; b += 8) {
            uint64_t x;
            memcpy(&x, b, 8);
            uint64_t even = x & lanes, odd = (x >> 8) & lanes;
            s2 += 8 * s1 + ((even * w_even) >> 48) + ((odd * w_odd) >> 48);
            s1 += ((even + odd) * ones) >> 48;
        }
        n -= k;
        s1 %= 65521;
        s2 %= 65521;
    }
    for (; n > 0; n--) {
        s1 += *b++;
        s2 += s1;
    }
    return (uint32_t)(s2 % 65521 << 16 | s1 % 65521);
#else
    return (uint32_t)adler32((uLong)adler, b, (uInt)n);
#endif
}

/*
 * PNG bytes of one row: filter type 0, then R, G, B (and A) of every pixel.
 * The image ends at `last` (its last pixel), as far as reading ahead goes.
 */
static void convert_row(const uint32_t *px, int w, bool alpha, unsigned char *d,
                        const uint32_t *last)
{
    *d++ = 0;
    if (alpha) {
        for (int x = 0; x < w; x++, d += 4) {
            uint32_t v = px[x];
            d[0] = (unsigned char)(v >> 16);
            d[1] = (unsigned char)(v >> 8);
            d[2] = (unsigned char)v;
            d[3] = (unsigned char)(v >> 24);
        }
        return;
    }
    int x = 0;
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    /* Four pixels at a time: each byte-swapped word is A, R, G, B in memory, so
       shifted right by 8 its low three bytes are R, G, B; twelve bytes in two stores. */
    for (; x + 4 <= w; x += 4, d += 12) {
        /* The image was just written on another core: ask for it 2 KiB ahead. */
        if (last - (px + x) > 512)
            __builtin_prefetch(px + x + 512);
        uint64_t q0 = __builtin_bswap32(px[x]) >> 8, q1 = __builtin_bswap32(px[x + 1]) >> 8;
        uint64_t q2 = __builtin_bswap32(px[x + 2]) >> 8, q3 = __builtin_bswap32(px[x + 3]) >> 8;
        uint64_t lo = q0 | q1 << 24 | q2 << 48;
        uint32_t hi = (uint32_t)(q2 >> 16 | q3 << 8);
        memcpy(d, &lo, 8);
        memcpy(d + 8, &hi, 4);
    }
#endif
    for (; x < w; x++, d += 3) {
        uint32_t v = px[x];
        d[0] = (unsigned char)(v >> 16);
        d[1] = (unsigned char)(v >> 8);
        d[2] = (unsigned char)v;
    }
}

/*
 * Tokens for buf[from..to), which starts at a row: at each pixel the
 * longest match at one of the candidate distances, the earlier candidate on
 * a tie (the pixel to the left first: its distance needs no extra bits).
 * Where none reaches three bytes the pixel goes out as literals; matches are
 * only looked for where pixels start (and at filter bytes), which keeps the
 * search cheap where the image is busy. Ends a block whenever the tokens
 * fill up.
 */
static inline int tokenize(encoder *e, const unsigned char *buf, size_t from, size_t to,
                           const size_t *dist, int ndist, size_t row, unsigned bpp)
{
    size_t p = from, block = from, col = from % row;
    while (p < to) {
        unsigned max = to - p < MAX_MATCH ? (unsigned)(to - p) : MAX_MATCH, best = 0;
        int bi = -1;
        for (int c = 0; c < ndist; c++) {
            if (dist[c] > p)
                continue;
            unsigned l = match_length(buf + p, buf + p - dist[c], max);
            if (l > best) {
                best = l;
                bi = c;
                if (l == max)
                    break;
            }
        }
        size_t n;
        if (best >= MIN_MATCH) {
            unsigned d = (unsigned)dist[bi];
            e->tok[e->ntok++] = MATCH | best << 16 | d;
            e->lit_freq[257 + len_sym[best - MIN_MATCH]]++;
            e->dist_freq[dist_symbol(d)]++;
            n = best;
        } else {
            /* Up to the next pixel (or the first pixel after a filter byte). */
            n = col == 0 ? 1 : bpp - (col - 1) % bpp;
            if (n > to - p)
                n = to - p;
            for (size_t k = 0; k < n; k++) {
                e->tok[e->ntok++] = buf[p + k];
                e->lit_freq[buf[p + k]]++;
            }
        }
        p += n;
        for (col += n; col >= row;)
            col -= row;
        if (e->ntok >= BLOCK_TOKENS) {
            if (end_block(e, buf + block, p - block))
                return -1;
            block = p;
        }
    }
    return end_block(e, buf + block, p - block);
}

int render_deflate_rows(const render_image *im, bool alpha, render_bytes *out)
{
    pthread_once(&tables_once, tables_init);
    int bpp = alpha ? 4 : 3;
    size_t row = 1 + (size_t)bpp * (size_t)im->width;
    size_t band = BAND_BYTES / row > 1 ? BAND_BYTES / row : 1;
    if (band > (size_t)im->height)
        band = (size_t)im->height;
    /* The previous row stays in front of each band, for the matches above. */
    unsigned char *buf = malloc(row * (band + 1));
    /* A block may overrun BLOCK_TOKENS by the literals of one pixel. */
    encoder e = {.out = out, .tok = malloc(sizeof *e.tok * (BLOCK_TOKENS + 8))};
    size_t size0 = out->size;
    if (!buf || !e.tok || render_bytes_reserve(out, 64)) {
        free(buf);
        free(e.tok);
        return -1;
    }
    e.p = out->data + out->size;
    /* zlib header: deflate, 32 KiB window, no dictionary, "fastest" (RFC 1950). */
    *e.p++ = 0x78;
    *e.p++ = 0x01;
    /* The pixel to the left, and the pixels above-right, above and above-left. */
    size_t cand[4] = {(size_t)bpp, row - (size_t)bpp, row, row + (size_t)bpp};
    int ncand = 0;
    for (int k = 0; k < 4; k++)
        if (cand[k] <= WINDOW)
            cand[ncand++] = cand[k];
    uint32_t adler = 1;
    size_t have = 0; /* bytes in buf before the band: 0, or the previous row */
    int rc = 0;
    const uint32_t *last = (const uint32_t *)((const unsigned char *)im->px +
                                              (size_t)(im->height - 1) * (size_t)im->stride) +
                           (im->width - 1);
    for (int y0 = 0; y0 < im->height && !rc; y0 += (int)band) {
        int n = im->height - y0 < (int)band ? im->height - y0 : (int)band;
        for (int k = 0; k < n; k++)
            convert_row((const uint32_t *)((const unsigned char *)im->px +
                                           (size_t)(y0 + k) * (size_t)im->stride),
                        im->width, alpha, buf + have + (size_t)k * row, last);
        size_t end = have + (size_t)n * row;
        adler = adler_update(adler, buf + have, end - have);
        /* Specialised for the two pixel sizes, so that the pixel arithmetic is cheap. */
        rc = alpha ? tokenize(&e, buf, have, end, cand, ncand, row, 4)
                   : tokenize(&e, buf, have, end, cand, ncand, row, 3);
        memmove(buf, buf + end - row, row);
        have = row;
    }
    /* An empty final block with the fixed codes (BFINAL 1, BTYPE 01, end code 0000000). */
    if (!rc && !(rc = reserve(&e, 16))) {
        put_bits(&e, 1 | 1 << 1, 3);
        put_bits(&e, 0, 7);
        align_bytes(&e);
        for (int s = 24; s >= 0; s -= 8)
            *e.p++ = (unsigned char)(adler >> s);
        out->size = (size_t)(e.p - out->data);
    }
    if (rc)
        out->size = size0;
    free(buf);
    free(e.tok);
    return rc;
}
