/*
 * yaml_input.c - the input gate: what the YAML reader accepts before
 * libfyaml sees a byte. Regular files only, a size limit, UTF-8 text
 * without NUL bytes or control characters; each refusal located.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "yaml_doc.h"
#include "yaml_priv.h"

size_t yaml_max_input_bytes(char *err, size_t errlen)
{
    const char *s = getenv("MARIE_MAX_INPUT_BYTES");
    if (!s || !*s)
        return YAML_MAX_INPUT_DEFAULT;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (*s < '0' || *s > '9' || *end || errno == ERANGE || v == 0 || v > SIZE_MAX / 2) {
        if (err && errlen)
            snprintf(err, errlen, "MARIE_MAX_INPUT_BYTES='%.64s': must be a whole number of "
                     "bytes from 1 to %zu (unset: %zu)", s, SIZE_MAX / 2, YAML_MAX_INPUT_DEFAULT);
        return 0;
    }
    return (size_t)v;
}

static const char *file_kind(mode_t m)
{
    return S_ISDIR(m) ? "a folder" : S_ISFIFO(m) ? "a FIFO (named pipe)"
           : S_ISCHR(m) ? "a character device" : S_ISBLK(m) ? "a block device"
           : S_ISSOCK(m) ? "a socket" : "not a regular file";
}

static int too_big(const char *path, size_t limit, char *err, size_t errlen)
{
    snprintf(err, errlen, "%s:1:1: the file is larger than the input limit of %zu bytes "
             "(set MARIE_MAX_INPUT_BYTES to read larger files)", path, limit);
    return -1;
}

int yaml_read_input(const char *path, size_t limit, char **text, size_t *len, char *err,
                    size_t errlen)
{
    /* Non-blocking: opening a FIFO must not wait for a writer. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, errlen, "%s:1:1: cannot read the file: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st)) {
        snprintf(err, errlen, "%s:1:1: cannot read the file: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s:1:1: cannot read the file: it is %s; marie reads its YAML "
                 "from regular files only", path, file_kind(st.st_mode));
        close(fd);
        return -1;
    }
    if (st.st_size < 0 || (uintmax_t)st.st_size > limit) {
        close(fd);
        return too_big(path, limit, err, errlen);
    }
    /* The size can change while reading (or be 0, as in /proc): read at
       most one byte beyond the limit, growing as needed. */
    size_t cap = (size_t)st.st_size + 1, n = 0;
    if (cap < 4096)
        cap = 4096;
    if (cap > limit + 1)
        cap = limit + 1;
    char *buf = malloc(cap + 1);
    if (!buf) {
        close(fd);
        snprintf(err, errlen, "%s:1:1: out of memory reading the file", path);
        return -1;
    }
    for (;;) {
        if (n == cap) {
            if (cap > limit)
                break;
            size_t nc = cap > (limit + 1) / 2 ? limit + 1 : 2 * cap;
            char *nb = realloc(buf, nc + 1);
            if (!nb) {
                free(buf);
                close(fd);
                snprintf(err, errlen, "%s:1:1: out of memory reading the file", path);
                return -1;
            }
            buf = nb;
            cap = nc;
        }
        ssize_t got = read(fd, buf + n, cap - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            snprintf(err, errlen, "%s:1:1: cannot read the file: %s", path, strerror(errno));
            free(buf);
            close(fd);
            return -1;
        }
        if (got == 0)
            break;
        n += (size_t)got;
    }
    close(fd);
    if (n > limit) {
        free(buf);
        return too_big(path, limit, err, errlen);
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return 0;
}

void yaml_text_position(const char *text, size_t len, size_t pos, int *line, int *col)
{
    const unsigned char *s = (const unsigned char *)text;
    int l = 1, c = 1;
    if (pos > len)
        pos = len;
    for (size_t i = 0; i < pos; i++) {
        if (s[i] == '\n' || (s[i] == '\r' && !(i + 1 < len && s[i + 1] == '\n'))) {
            l++;
            c = 1;
        } else if (s[i] != '\r' && (s[i] & 0xc0) != 0x80) {
            c++;
        }
    }
    *line = l;
    *col = c;
}

static int refuse(const char *name, const char *text, size_t len, size_t pos, char *err,
                  size_t errlen, const char *what)
{
    int line, col;
    yaml_text_position(text, len, pos, &line, &col);
    snprintf(err, errlen, "%s:%d:%d: %s", name, line, col, what);
    return -1;
}

int yaml_check_text(const char *name, const char *text, size_t len, char *err, size_t errlen)
{
    const unsigned char *s = (const unsigned char *)text;
    char what[256];
    if (len >= 2 && ((s[0] == 0xff && s[1] == 0xfe) || (s[0] == 0xfe && s[1] == 0xff))) {
        snprintf(what, sizeof what, "the file is UTF-16 text (it starts with the byte-order "
                 "mark 0x%02x 0x%02x): save it as UTF-8", s[0], s[1]);
        return refuse(name, text, len, 0, err, errlen, what);
    }
    if (len >= 4 && !s[0] && !s[1] && s[2] == 0xfe && s[3] == 0xff)
        return refuse(name, text, len, 0, err, errlen, "the file is UTF-32 text (it starts "
                      "with the byte-order mark 0x00 0x00 0xfe 0xff): save it as UTF-8");
    size_t i = 0;
    long items = 0; /* ',', '[' and '{' on the line so far */
    int open = 0;   /* '[' and '{' not closed yet */
    bool quoted = false;  /* a quote or a comment on the line so far */
    bool explicit = false; /* the line's first character is an explicit key's '?' */
    bool start = true;     /* nothing but blanks on the line so far */
    while (i < len) {
        unsigned c = s[i];
        if (c < 0x80) {
            /* libfyaml looks ahead to the end of an open flow collection: deeper
               than the tree takes, it would read the rest of the file first. */
            if ((c == '[' || c == '{') && ++open > YAML_MAX_OPEN_BRACKETS) {
                snprintf(what, sizeof what, "nesting too deep: more than %d brackets '[' and "
                         "'{' open at once (those in quoted strings count too)",
                         YAML_MAX_OPEN_BRACKETS);
                return refuse(name, text, len, i, err, errlen, what);
            }
            if ((c == ']' || c == '}') && open > 0)
                open--;
            if (c == '\n' || c == '\r') {
                items = 0;
                quoted = explicit = false;
                start = true;
            } else {
                if (c == '\'' || c == '"' || c == '#')
                    quoted = true;
                if (start && c == '?' && (i + 1 == len || s[i + 1] == ' ' || s[i + 1] == '\t'))
                    explicit = true;
                if (c != ' ' && c != '\t')
                    start = false;
            }
            /* Tabs where libfyaml 0.7.12 crashes freeing its parser (`? f:<TAB>-`,
               `? f:<TAB>? a`): before a block indicator '-' or '?', or anywhere on
               the line of an explicit key '?'. YAML takes spaces there; inside
               quotes or a comment a tab is text. */
            /* An explicit key's line takes no tab at all: a quote or a '#' inside
               its plain scalars is no quote or comment to the crash. */
            if (c == '\t' && explicit)
                return refuse(name, text, len, i, err, errlen,
                              "a tab on the line of an explicit key ('? '): the YAML "
                              "library fails on this form; use spaces");
            if (c == '\t' && !quoted) {
                size_t j = i;
                while (j < len && (s[j] == '\t' || s[j] == ' '))
                    j++;
                bool indicator = j < len && (s[j] == '-' || s[j] == '?') &&
                                 (j + 1 == len || s[j + 1] == ' ' || s[j + 1] == '\t' ||
                                  s[j + 1] == '\n' || s[j + 1] == '\r');
                if (indicator)
                    return refuse(name, text, len, i, err, errlen,
                                  "a tab before a block indicator ('-' or '?'): YAML takes "
                                  "spaces there (and the YAML library fails on this form); "
                                  "use spaces");
            }
            else if ((c == ',' || c == '[' || c == '{') && ++items > YAML_MAX_LINE_ITEMS) {
                snprintf(what, sizeof what, "more than %ld commas and opening brackets on one "
                         "line: the YAML library keeps a whole line of a flow list in memory; "
                         "break the list over several lines", (long)YAML_MAX_LINE_ITEMS);
                return refuse(name, text, len, i, err, errlen, what);
            }
            if (c == 0)
                return refuse(name, text, len, i, err, errlen,
                              "a NUL byte (0x00): the text must be UTF-8 without NUL bytes "
                              "(UTF-16 text and binary files hold them)");
            if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
                snprintf(what, sizeof what, "control character U+%04X (byte 0x%02x): YAML "
                         "text takes no control characters but tab, line feed and carriage "
                         "return", c, c);
                return refuse(name, text, len, i, err, errlen, what);
            }
            i++;
            continue;
        }
        /* A multi-byte sequence: lead byte, then 1 to 3 continuation bytes. */
        size_t n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3
                   : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
        if (!n) {
            snprintf(what, sizeof what, "byte 0x%02x is not valid UTF-8 (%s): marie reads "
                     "UTF-8 text only", c, c < 0xc0 ? "a continuation byte with no lead byte"
                     : c < 0xc2 ? "an overlong encoding" : "no UTF-8 sequence starts with it");
            return refuse(name, text, len, i, err, errlen, what);
        }
        uint32_t cp = c & (n == 2 ? 0x1f : n == 3 ? 0x0f : 0x07);
        for (size_t k = 1; k < n; k++) {
            if (i + k >= len || (s[i + k] & 0xc0) != 0x80) {
                snprintf(what, sizeof what, "byte 0x%02x starts a UTF-8 sequence of %zu bytes "
                         "that is cut short: marie reads UTF-8 text only", c, n);
                return refuse(name, text, len, i, err, errlen, what);
            }
            cp = cp << 6 | (s[i + k] & 0x3f);
        }
        const char *bad = NULL;
        if ((n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000))
            bad = "an overlong encoding";
        else if (cp >= 0xd800 && cp <= 0xdfff)
            bad = "a UTF-16 surrogate, not a character";
        else if (cp > 0x10ffff)
            bad = "beyond U+10FFFF";
        else if (cp == 0xfffe || cp == 0xffff)
            bad = "not a character";
        else if (cp >= 0x80 && cp <= 0x9f && cp != 0x85)
            bad = "a control character";
        if (bad) {
            snprintf(what, sizeof what, "U+%04X (bytes from 0x%02x) is %s: YAML text takes "
                     "printable UTF-8 only", (unsigned)cp, c, bad);
            return refuse(name, text, len, i, err, errlen, what);
        }
        i += n;
    }
    return 0;
}
