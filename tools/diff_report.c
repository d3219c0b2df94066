/*
 * diff_report.c - what `marie diff` says of a comparison: a line per image
 * that does not pass and a summary (or, with --json, one JSON object), and
 * with --junit a JUnit XML report of one test case per image, the format CI
 * systems read (GitLab's junit reports, GitHub's test reporters, Jenkins).
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <jansson.h>

#include "diff_priv.h"

static const char *const status_word[] = {"pass", "fail", "size", "missing", "extra", "unreadable"};

/* One image's outcome in words (no newline). */
static void describe(const diff_item *it, char *buf, size_t len)
{
    switch (it->status) {
    case DIFF_PASS:
    case DIFF_FAIL: {
        char psnr[32];
        if (isinf(it->r.psnr))
            snprintf(psnr, sizeof psnr, "inf dB");
        else
            snprintf(psnr, sizeof psnr, "%.2f dB", it->r.psnr);
        snprintf(buf, len,
                 "%ld of %ld pixels differ (%.4f %%), largest channel difference %d, PSNR %s",
                 it->r.differing, it->r.pixels, 100.0 * it->r.fraction, it->r.max_diff, psnr);
        break;
    }
    case DIFF_SIZE:
        snprintf(buf, len, "sizes differ: A is %dx%d, B is %dx%d", it->size[0][0], it->size[0][1],
                 it->size[1][0], it->size[1][1]);
        break;
    case DIFF_MISSING:
        snprintf(buf, len, "missing in B (A has it)");
        break;
    case DIFF_EXTRA:
        snprintf(buf, len, "only in B (A lacks it)");
        break;
    case DIFF_UNREADABLE:
        snprintf(buf, len, "%s", it->error);
        break;
    }
}

typedef struct tally {
    int n, pass, fail, missing, extra, unreadable;
} tally;

static tally count(const diff_item *items, int n)
{
    tally t = {.n = n};
    for (int i = 0; i < n; i++) {
        switch (items[i].status) {
        case DIFF_PASS:
            t.pass++;
            break;
        case DIFF_FAIL:
        case DIFF_SIZE:
            t.fail++;
            break;
        case DIFF_MISSING:
            t.missing++;
            break;
        case DIFF_EXTRA:
            t.extra++;
            break;
        case DIFF_UNREADABLE:
            t.unreadable++;
            break;
        }
    }
    return t;
}

static void report_text(const diff_job *job, const diff_item *items, int n, FILE *f)
{
    char line[1024];
    for (int i = 0; i < n; i++) {
        if (items[i].status == DIFF_PASS)
            continue;
        describe(&items[i], line, sizeof line);
        fprintf(f, "%s: %s%s\n", items[i].name, items[i].status == DIFF_FAIL ? "FAIL " : "", line);
    }
    tally t = count(items, n);
    fprintf(f,
            "%d image%s: %d pass, %d fail, %d missing in B, %d only in B, %d unreadable "
            "(tolerance %d, max fraction %.6g)\n",
            t.n, t.n == 1 ? "" : "s", t.pass, t.fail, t.missing, t.extra, t.unreadable,
            job->def.tolerance, job->def.max_fraction);
    fprintf(f, "%s\n", t.pass == t.n && t.n > 0 ? "pass" : "FAIL");
}

static json_t *item_json(const diff_item *it)
{
    json_t *o = json_object();
    json_object_set_new(o, "name", json_string(it->name));
    json_object_set_new(o, "status", json_string(status_word[it->status]));
    for (int k = 0; k < 2; k++)
        if (it->size[k][0])
            json_object_set_new(o, k ? "size_b" : "size_a",
                                json_pack("[i, i]", it->size[k][0], it->size[k][1]));
    if (it->status == DIFF_PASS || it->status == DIFF_FAIL) {
        json_object_set_new(o, "pixels", json_integer(it->r.pixels));
        json_object_set_new(o, "differing", json_integer(it->r.differing));
        json_object_set_new(o, "fraction", json_real(it->r.fraction));
        json_object_set_new(o, "max_diff", json_integer(it->r.max_diff));
        /* JSON has no infinity: identical images have a PSNR of null. */
        json_object_set_new(o, "psnr_db", isinf(it->r.psnr) ? json_null() : json_real(it->r.psnr));
    }
    if (it->status == DIFF_UNREADABLE)
        json_object_set_new(o, "error", json_string(it->error));
    return o;
}

static int report_json(const diff_job *job, const diff_item *items, int n, FILE *f)
{
    tally t = count(items, n);
    json_t *list = json_array();
    for (int i = 0; i < n; i++)
        json_array_append_new(list, item_json(&items[i]));
    json_t *o = json_pack("{s:s, s:s, s:s, s:i, s:f, s:b, s:i, s:i, s:i, s:i, s:i, s:i, s:o}", "a",
                          job->a, "b", job->b, "kind", job->folders ? "folders" : "files",
                          "tolerance", job->def.tolerance, "max_fraction", job->def.max_fraction,
                          "pass", t.pass == t.n && t.n > 0, "images", t.n, "passed", t.pass,
                          "failed", t.fail, "missing", t.missing, "extra", t.extra, "unreadable",
                          t.unreadable, "results", list);
    char *s = o ? json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER) : NULL;
    json_decref(o);
    if (!s) {
        fprintf(stderr, "marie diff: out of memory for the JSON report\n");
        return -1;
    }
    fprintf(f, "%s\n", s);
    free(s);
    return 0;
}

/* A growing text; once out of memory it stays empty (data NULL, failed). */
typedef struct text {
    char *data;
    size_t len, cap;
    bool failed;
} text;

static void add_bytes(text *t, const char *s, size_t n)
{
    if (t->failed)
        return;
    if (t->len + n + 1 > t->cap) {
        size_t nc = t->cap ? 2 * t->cap : 4096;
        while (nc < t->len + n + 1)
            nc *= 2;
        char *d = realloc(t->data, nc);
        if (!d) {
            free(t->data);
            *t = (text){.failed = true};
            return;
        }
        t->data = d;
        t->cap = nc;
    }
    memcpy(t->data + t->len, s, n);
    t->len += n;
    t->data[t->len] = '\0';
}

static void add(text *t, const char *s)
{
    add_bytes(t, s, strlen(s));
}

/* s with XML's five special characters escaped, and control characters
   (which XML 1.0 cannot hold) as '?'. */
static void add_escaped(text *t, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '<':
            add(t, "&lt;");
            break;
        case '>':
            add(t, "&gt;");
            break;
        case '&':
            add(t, "&amp;");
            break;
        case '"':
            add(t, "&quot;");
            break;
        case '\'':
            add(t, "&apos;");
            break;
        default:
            add_bytes(t, (unsigned char)*s < 0x20 && *s != '\t' ? "?" : s, 1);
        }
    }
}

static char *junit_xml(const diff_job *job, const diff_item *items, int n, size_t *out_len)
{
    tally c = count(items, n);
    text t = {0};
    char head[512], msg[1024];
    int failures = c.fail + c.missing + c.extra;
    snprintf(head, sizeof head,
             "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
             "<testsuites name=\"marie diff\" tests=\"%d\" failures=\"%d\" errors=\"%d\">\n"
             "  <testsuite name=\"",
             c.n, failures, c.unreadable);
    add(&t, head);
    add_escaped(&t, job->b);
    snprintf(head, sizeof head, "\" tests=\"%d\" failures=\"%d\" errors=\"%d\" skipped=\"0\">\n",
             c.n, failures, c.unreadable);
    add(&t, head);
    for (int i = 0; i < n; i++) {
        const diff_item *it = &items[i];
        add(&t, "    <testcase classname=\"marie.diff\" name=\"");
        add_escaped(&t, it->name);
        describe(it, msg, sizeof msg);
        if (it->status == DIFF_PASS) {
            add(&t, "\">\n      <system-out>");
            add_escaped(&t, msg);
            add(&t, "</system-out>\n    </testcase>\n");
            continue;
        }
        const char *tag = it->status == DIFF_UNREADABLE ? "error" : "failure";
        snprintf(head, sizeof head, "\">\n      <%s type=\"%s\" message=\"", tag,
                 status_word[it->status]);
        add(&t, head);
        add_escaped(&t, msg);
        add(&t, "\"/>\n    </testcase>\n");
    }
    add(&t, "  </testsuite>\n</testsuites>\n");
    *out_len = t.len;
    return t.data;
}

int diff_report(const diff_job *job, const diff_item *items, int n, FILE *f)
{
    if (job->json) {
        if (report_json(job, items, n, f))
            return -1;
    } else if (job->folders)
        report_text(job, items, n, f);
    if (!job->junit)
        return 0;
    if (!job->force && access(job->junit, F_OK) == 0) {
        fprintf(stderr, "marie diff: %s exists; it is kept (use --force to replace it)\n",
                job->junit);
        return -2;
    }
    size_t len = 0;
    char *xml = junit_xml(job, items, n, &len), err[1024];
    if (!xml) {
        fprintf(stderr, "marie diff: out of memory for the JUnit report\n");
        return -1;
    }
    int rc = diff_write_file(job->junit, xml, len, err, sizeof err);
    free(xml);
    if (rc)
        fprintf(stderr, "marie diff: %s\n", err);
    return rc;
}

int diff_write_file(const char *path, const void *data, size_t len, char *err, size_t errlen)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid()) >= (int)sizeof tmp) {
        snprintf(err, errlen, "%s: path too long", path);
        return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        snprintf(err, errlen, "cannot create %s: %s", tmp, strerror(errno));
        return -1;
    }
    const char *p = data;
    size_t done = 0;
    while (done < len) {
        ssize_t w = write(fd, p + done, len - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            snprintf(err, errlen, "cannot write %s: %s", path, strerror(w < 0 ? errno : ENOSPC));
            close(fd);
            unlink(tmp);
            return -1;
        }
        done += (size_t)w;
    }
    if (close(fd) || rename(tmp, path)) {
        snprintf(err, errlen, "cannot write %s: %s", path, strerror(errno));
        unlink(tmp);
        return -1;
    }
    return 0;
}

int diff_copy_file(const char *src, const char *dst, char *err, size_t errlen)
{
    FILE *f = fopen(src, "rb");
    if (!f) {
        snprintf(err, errlen, "cannot open %s: %s", src, strerror(errno));
        return -1;
    }
    char *data = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len == cap) {
            size_t nc = cap ? 2 * cap : 65536;
            char *d = realloc(data, nc);
            if (!d) {
                snprintf(err, errlen, "%s: out of memory", src);
                free(data);
                fclose(f);
                return -1;
            }
            data = d;
            cap = nc;
        }
        size_t r = fread(data + len, 1, cap - len, f);
        len += r;
        if (r == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    int rc = bad ? -1 : diff_write_file(dst, data, len, err, errlen);
    if (bad)
        snprintf(err, errlen, "cannot read %s", src);
    free(data);
    return rc;
}
