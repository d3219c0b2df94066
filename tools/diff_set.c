/*
 * diff_set.c - `marie diff A/ B/`: the PNG files of two folders matched by
 * name, each pair compared, the contact sheet of those that fail, and
 * --update, which makes the reference folder A match B.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "diff_priv.h"

/* At most this many failing names go into a contact sheet (three cells each). */
enum { SHEET_MAX = 32, SHEET_CELL = 240, MAX_NAMES = 1000000 };

typedef struct name_list {
    char **v;
    int n, cap;
} name_list;

static void names_free(name_list *l)
{
    for (int i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
}

static int cmp_names(const void *x, const void *y)
{
    return strcmp(*(char *const *)x, *(char *const *)y);
}

static bool is_png_name(const char *s)
{
    size_t n = strlen(s);
    return n > 4 && s[0] != '.' && !strcmp(s + n - 4, ".png");
}

/* The regular *.png files directly in dir, sorted by name (bytes, not locale). */
static int list_pngs(const char *dir, name_list *l)
{
    DIR *d = opendir(dir);
    if (!d) {
        fprintf(stderr, "marie diff: cannot open folder %s: %s\n", dir, strerror(errno));
        return -1;
    }
    struct dirent *e;
    int rc = 0;
    while ((e = readdir(d))) {
        if (!is_png_name(e->d_name))
            continue;
        char path[4096];
        struct stat st;
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path ||
            stat(path, &st) || !S_ISREG(st.st_mode) || strlen(e->d_name) >= 256)
            continue;
        if (l->n == MAX_NAMES) {
            fprintf(stderr, "marie diff: %s holds more than %d PNG files\n", dir, MAX_NAMES);
            rc = -1;
            break;
        }
        if (l->n == l->cap) {
            int cap = l->cap ? 2 * l->cap : 64;
            char **v = realloc(l->v, sizeof *v * (size_t)cap);
            if (!v) {
                rc = -1;
                break;
            }
            l->v = v;
            l->cap = cap;
        }
        if (!(l->v[l->n] = strdup(e->d_name))) {
            rc = -1;
            break;
        }
        l->n++;
    }
    closedir(d);
    if (rc == 0)
        qsort(l->v, (size_t)l->n, sizeof *l->v, cmp_names);
    else if (errno == ENOMEM)
        fprintf(stderr, "marie diff: out of memory listing %s\n", dir);
    return rc;
}

/* What a failing name shows on the sheet: A, B and their diff image. */
typedef struct sheet_entry {
    render_image a, b, diff;
    char label[3][320];
} sheet_entry;

static void sheet_entry_free(sheet_entry *e)
{
    render_image_free(&e->a);
    render_image_free(&e->b);
    render_image_free(&e->diff);
}

/* Reads one side; on failure the item is unreadable and keeps the message. */
static int read_side(const diff_job *job, const char *dir, const char *name, render_image *im,
                     diff_item *it, int side)
{
    char path[4096], err[400];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    int rc = render_png_read_max(path, job->max_pixels, im, err, sizeof err);
    if (rc) {
        /* The first side's message is kept when both fail. */
        if (it->status != DIFF_UNREADABLE)
            snprintf(it->error, sizeof it->error, "%s%s", err,
                     rc == -2 ? " (--max-pixels N raises the limit)" : "");
        it->status = DIFF_UNREADABLE;
        return -1;
    }
    it->size[side][0] = im->width;
    it->size[side][1] = im->height;
    return 0;
}

/* Compares one name present on both sides; keeps the images for the sheet when it fails. */
static int compare_pair(const diff_job *job, const char *name, diff_item *it, sheet_entry *keep)
{
    render_image a = {0}, b = {0}, d = {0};
    /* Both sides are read whatever the first gave, so that --update knows
       whether B's file can replace a damaged reference. */
    int ra = read_side(job, job->a, name, &a, it, 0), rb = read_side(job, job->b, name, &b, it, 1);
    if (ra || rb) {
        render_image_free(&a);
        render_image_free(&b);
        return 0;
    }
    char err[512];
    if (render_diff(&a, &b, &job->def, &it->r, keep ? &d : NULL, err, sizeof err)) {
        it->status = DIFF_UNREADABLE;
        snprintf(it->error, sizeof it->error, "%s", err);
    } else
        it->status = !it->r.same_size ? DIFF_SIZE : it->r.pass ? DIFF_PASS : DIFF_FAIL;
    if (keep && (it->status == DIFF_FAIL || it->status == DIFF_SIZE)) {
        keep->a = a;
        keep->b = b;
        keep->diff = d;
        return 1;
    }
    render_image_free(&a);
    render_image_free(&b);
    render_image_free(&d);
    return 0;
}

/* One name that is on one side only: the sheet shows the side that has it. */
static int keep_single(const diff_job *job, const char *name, int side, sheet_entry *keep)
{
    char path[4096], err[512];
    snprintf(path, sizeof path, "%s/%s", side ? job->b : job->a, name);
    return render_png_read_max(path, job->max_pixels, side ? &keep->b : &keep->a, err,
                               sizeof err) == 0;
}

static int write_sheet(const diff_job *job, sheet_entry *e, int n, int failing)
{
    render_sheet_item *items = calloc((size_t)(3 * n), sizeof *items);
    if (!items) {
        fprintf(stderr, "marie diff: out of memory for the contact sheet\n");
        return -1;
    }
    for (int i = 0; i < n; i++) {
        render_image *im[3] = {&e[i].a, &e[i].b, &e[i].diff};
        for (int k = 0; k < 3; k++) {
            items[3 * i + k].image = im[k]->px ? im[k] : NULL;
            items[3 * i + k].label = e[i].label[k];
        }
    }
    char err[1024];
    render_image sheet;
    int rc = render_sheet(items, 3 * n, 3, SHEET_CELL, &sheet, err, sizeof err);
    free(items);
    if (rc) {
        fprintf(stderr, "marie diff: %s\n", err);
        return -1;
    }
    render_png_def png = render_png_default_def();
    unsigned char *data;
    size_t size;
    rc = render_png_encode(&sheet, &png, &data, &size, err, sizeof err);
    render_image_free(&sheet);
    if (rc == 0) {
        rc = diff_write_file(job->out, data, size, err, sizeof err);
        free(data);
    }
    if (rc)
        fprintf(stderr, "marie diff: %s\n", err);
    else if (!job->json)
        printf("contact sheet: %s (%d failing image%s%s)\n", job->out, failing,
               failing == 1 ? "" : "s", failing > n ? ", the first shown" : "");
    return rc;
}

/* --update: B's image copied over A's for every name that does not pass. */
static int update(const diff_job *job, const diff_item *items, int n)
{
    int rc = 0;
    for (int i = 0; i < n; i++) {
        const diff_item *it = &items[i];
        if (it->status == DIFF_PASS || it->status == DIFF_MISSING)
            continue;
        if (it->status == DIFF_UNREADABLE && it->size[1][0] == 0) {
            fprintf(stderr, "marie diff: --update: %s/%s cannot be read: %s/%s kept\n", job->b,
                    it->name, job->a, it->name);
            continue;
        }
        char src[4096], dst[4096], err[1024];
        snprintf(src, sizeof src, "%s/%s", job->b, it->name);
        snprintf(dst, sizeof dst, "%s/%s", job->a, it->name);
        if (diff_copy_file(src, dst, err, sizeof err)) {
            fprintf(stderr, "marie diff: --update: %s\n", err);
            rc = -1;
        } else
            fprintf(stderr, "marie diff: updated %s from %s\n", dst, src);
    }
    return rc;
}

int diff_folders(const diff_job *job)
{
    name_list la = {0}, lb = {0};
    diff_item *items = NULL;
    sheet_entry *sheet = NULL;
    int status = DIFF_EXIT_INPUT, n = 0, nsheet = 0, failing = 0;
    if (list_pngs(job->a, &la) || list_pngs(job->b, &lb))
        goto done;
    items = calloc((size_t)(la.n + lb.n) + 1, sizeof *items);
    sheet = job->out ? calloc(SHEET_MAX, sizeof *sheet) : NULL;
    if (!items || (job->out && !sheet)) {
        fprintf(stderr, "marie diff: out of memory\n");
        goto done;
    }
    /* Both lists are sorted: one merge pass gives every name once, in order. */
    for (int i = 0, j = 0; i < la.n || j < lb.n;) {
        int c = i == la.n ? 1 : j == lb.n ? -1 : strcmp(la.v[i], lb.v[j]);
        diff_item *it = &items[n++];
        const char *name = c <= 0 ? la.v[i] : lb.v[j];
        snprintf(it->name, sizeof it->name, "%s", name);
        sheet_entry *keep = sheet && nsheet < SHEET_MAX ? &sheet[nsheet] : NULL;
        int kept = 0;
        if (c == 0) {
            kept = compare_pair(job, name, it, keep);
            i++, j++;
        } else {
            it->status = c < 0 ? DIFF_MISSING : DIFF_EXTRA;
            kept = keep ? keep_single(job, name, c > 0, keep) : 0;
            c < 0 ? i++ : j++;
        }
        if (it->status != DIFF_PASS && it->status != DIFF_UNREADABLE)
            failing++;
        if (kept) {
            const char *what = it->status == DIFF_MISSING ? "missing in B"
                               : it->status == DIFF_EXTRA ? "only in B"
                               : it->status == DIFF_SIZE  ? "sizes differ"
                                                          : NULL;
            snprintf(keep->label[0], sizeof keep->label[0], "%s: A", name);
            snprintf(keep->label[1], sizeof keep->label[1], "%s: B", name);
            if (what)
                snprintf(keep->label[2], sizeof keep->label[2], "%s: %s", name, what);
            else
                snprintf(keep->label[2], sizeof keep->label[2], "%s: %ld px differ", name,
                         it->r.differing);
            nsheet++;
        }
    }
    bool unreadable = false, pass = true;
    for (int i = 0; i < n; i++) {
        unreadable |= items[i].status == DIFF_UNREADABLE;
        pass &= items[i].status == DIFF_PASS;
    }
    status = unreadable ? DIFF_EXIT_INPUT : pass ? DIFF_EXIT_PASS : DIFF_EXIT_FAIL;
    int rep = diff_report(job, items, n, stdout);
    if (rep)
        status = rep == -2 ? DIFF_EXIT_INPUT : DIFF_EXIT_WRITE;
    if (job->out && nsheet > 0) {
        if (!job->force && access(job->out, F_OK) == 0) {
            fprintf(stderr, "marie diff: %s exists; it is kept (use --force to replace it)\n",
                    job->out);
            status = DIFF_EXIT_INPUT;
        } else if (write_sheet(job, sheet, nsheet, failing))
            status = DIFF_EXIT_WRITE;
    } else if (job->out && !job->json)
        printf("contact sheet: none (no failing image)\n");
    if (job->update && status != DIFF_EXIT_WRITE) {
        status = update(job, items, n) ? DIFF_EXIT_WRITE : unreadable ? status : DIFF_EXIT_PASS;
    }
done:
    for (int i = 0; sheet && i < nsheet; i++)
        sheet_entry_free(&sheet[i]);
    free(sheet);
    free(items);
    names_free(&la);
    names_free(&lb);
    return status;
}
