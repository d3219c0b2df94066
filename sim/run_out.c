/*
 * run_out.c - the output folder of a run (its lock, its manifest, what
 * --force removes), files written in whole lines, files replaced whole, and
 * the exact fixed-point numbers of log.csv.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include "run_priv.h"

int sim_path_push(sim_path_series *s, double x, double y)
{
    if (s->n == s->cap) {
        int cap = s->cap ? 2 * s->cap : 1024;
        double *nx = realloc(s->x, (size_t)cap * sizeof *nx);
        if (!nx)
            return -1;
        s->x = nx;
        double *ny = realloc(s->y, (size_t)cap * sizeof *ny);
        if (!ny)
            return -1;
        s->y = ny;
        s->cap = cap;
    }
    s->x[s->n] = x;
    s->y[s->n++] = y;
    return 0;
}

void sim_path_free(sim_path_series *s)
{
    free(s->x);
    free(s->y);
    *s = (sim_path_series){0};
}

/* mkdir -p */
static int make_dirs(const char *dir)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s", dir) >= (int)sizeof tmp) {
        errno = ENAMETOOLONG;
        return -1;
    }
    for (char *p = tmp + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(tmp, 0777) && errno != EEXIST)
                return -1;
            *p = '/';
        }
    return mkdir(tmp, 0777) && errno != EEXIST ? -1 : 0;
}

/* Whether name is a frame's: six digits or more, then ".png". */
static bool frame_name(const char *name)
{
    size_t d = strspn(name, "0123456789");
    return d >= 6 && !strcmp(name + d, ".png");
}

/* Whether name is one the run keeps for itself (lock, manifest). */
static bool own_file(const char *name)
{
    return !strcmp(name, SIM_OUT_LOCK) || !strcmp(name, SIM_OUT_MANIFEST);
}

/* Whether a manifest line may name a file to remove: a plain name inside
   the folder (no '/', not a dot name of the folder itself), not the lock. */
static bool removable(const char *name)
{
    return name[0] && !strchr(name, '/') && strcmp(name, ".") && strcmp(name, "..") &&
           !own_file(name);
}

/* The first entry of dir but ".", "..", the lock and the manifest, into
   first; 1 if there is one, 0 if none, -1 when dir cannot be read. */
static int first_entry(int dirfd, char *first, size_t len)
{
    int fd = dup(dirfd);
    DIR *d = fd < 0 ? NULL : fdopendir(fd);
    if (!d) {
        if (fd >= 0)
            close(fd);
        return -1;
    }
    struct dirent *e;
    int found = 0;
    while (!found && (e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && !own_file(e->d_name)) {
            snprintf(first, len, "%s", e->d_name);
            found = 1;
        }
    closedir(d);
    return found;
}

/* Removes a regular file (or a link) name of dirfd; one that is not there is
   no error. 0, or -1 with errno. */
static int remove_file(int dirfd, const char *name)
{
    struct stat st;
    if (fstatat(dirfd, name, &st, AT_SYMLINK_NOFOLLOW))
        return errno == ENOENT ? 0 : -1;
    if (S_ISDIR(st.st_mode))
        return 0;
    return unlinkat(dirfd, name, 0) && errno != ENOENT ? -1 : 0;
}

/* Removes every frames/NNNNNN.png, and frames/ if that leaves it empty. */
static int remove_frames(int dirfd, char *err, size_t errlen, const char *dir)
{
    int fd = openat(dirfd, "frames", O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0)
        return errno == ENOENT || errno == ENOTDIR || errno == ELOOP ? 0 : -1;
    int scan = dup(fd);
    DIR *d = scan < 0 ? NULL : fdopendir(scan);
    if (!d) {
        if (scan >= 0)
            close(scan);
        close(fd);
        return -1;
    }
    struct dirent *e;
    int rc = 0;
    while (!rc && (e = readdir(d)))
        if (frame_name(e->d_name) && remove_file(fd, e->d_name)) {
            snprintf(err, errlen, "%s/frames/%s: cannot remove it: %s", dir, e->d_name,
                     strerror(errno));
            rc = 1;
        }
    closedir(d);
    close(fd);
    if (rc)
        return -2;
    /* Anything else in it is not marie's and stays, and frames/ with it. */
    if (unlinkat(dirfd, "frames", AT_REMOVEDIR) && errno != ENOTEMPTY && errno != EEXIST &&
        errno != ENOENT)
        return -1;
    return 0;
}

/* With --force: removes what the manifest of an earlier run lists, and the
   frames. 0, or -1 with a message. */
static int clear_earlier(int dirfd, const char *dir, char *err, size_t errlen)
{
    int fd = openat(dirfd, SIM_OUT_MANIFEST, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    FILE *f = fd < 0 ? NULL : fdopen(fd, "r");
    if (fd >= 0 && !f)
        close(fd);
    char line[4096];
    while (f && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (line[0] == '#' || !strcmp(line, SIM_OUT_FRAMES) || !removable(line))
            continue;
        if (remove_file(dirfd, line)) {
            snprintf(err, errlen, "%s/%s: cannot remove it (an earlier run's, --force): %s",
                     dir, line, strerror(errno));
            fclose(f);
            return -1;
        }
    }
    if (f)
        fclose(f);
    int rc = remove_frames(dirfd, err, errlen, dir);
    if (rc == -1)
        snprintf(err, errlen, "%s/frames: cannot clear it (--force): %s", dir, strerror(errno));
    return rc ? -1 : 0;
}

void sim_out_temp_path(char *buf, size_t len, const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    snprintf(buf, len, "%.*s.%s.tmp", (int)(base - path), path, base);
}

/* Writes all of data to fd; 0, or -1 with errno and what was written in
   *wrote (if not NULL). */
static int write_all(int fd, const char *data, size_t len, size_t *wrote)
{
    const char *start = data;
    if (wrote)
        *wrote = 0;
    while (len > 0) {
        ssize_t n = write(fd, data, len);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            if (n == 0)
                errno = ENOSPC;
            if (wrote)
                *wrote = (size_t)(data - start);
            return -1;
        }
        data += n;
        len -= (size_t)n;
    }
    if (wrote)
        *wrote = (size_t)(data - start);
    return 0;
}

int sim_out_replace(const char *path, const char *data, size_t len, char *err, size_t errlen)
{
    char tmp[4200];
    sim_out_temp_path(tmp, sizeof tmp, path);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    int rc = write_all(fd, data, len, NULL);
    int e = errno;
    if (close(fd) && !rc) {
        rc = -1;
        e = errno;
    }
    if (!rc && rename(tmp, path)) {
        rc = -1;
        e = errno;
    }
    if (rc) {
        unlink(tmp);
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(e));
    }
    return rc;
}

/* The new manifest: what this run writes. */
static int write_manifest(const char *dir, const char *const *names, int nnames, char *err,
                          size_t errlen)
{
    size_t cap = 256, len = 0;
    for (int i = 0; i < nnames; i++)
        cap += strlen(names[i]) + 1;
    char *text = malloc(cap);
    if (!text) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    len += (size_t)snprintf(text, cap, "# marie run: the files this run writes here; "
                            "--force removes them (docs/scenario.md)\n");
    for (int i = 0; i < nnames; i++)
        len += (size_t)snprintf(text + len, cap - len, "%s\n", names[i]);
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, SIM_OUT_MANIFEST);
    int rc = sim_out_replace(path, text, len, err, errlen);
    free(text);
    return rc;
}

/* The message of first_entry()'s result rc (1 or -1). */
static void not_empty(const char *dir, int rc, const char *first, char *err, size_t errlen)
{
    if (rc < 0)
        snprintf(err, errlen, "%s: cannot read: %s", dir, strerror(errno));
    else
        snprintf(err, errlen, "%s: directory is not empty (it holds '%s'); results there are "
                 "kept (use --force to replace an earlier run's, or another --out)", dir, first);
}

void sim_out_release(sim_out_dir *od)
{
    if (od->lock >= 0)
        close(od->lock);
    od->lock = -1;
}

int sim_out_claim(sim_out_dir *od, const char *dir, bool force, const char *const *names,
                  int nnames, bool frames, char *err, size_t errlen)
{
    od->lock = -1;
    snprintf(od->dir, sizeof od->dir, "%s", dir);
    struct stat st;
    if (!stat(dir, &st)) {
        if (!S_ISDIR(st.st_mode)) {
            snprintf(err, errlen, "%s: exists and is not a directory", dir);
            return -1;
        }
    } else if (make_dirs(dir)) {
        snprintf(err, errlen, "%s: cannot create: %s", dir, strerror(errno));
        return -1;
    }
    int dirfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirfd < 0) {
        snprintf(err, errlen, "%s: cannot open: %s", dir, strerror(errno));
        return -1;
    }
    /* A folder of other things is refused before anything is put into it. */
    char first[256];
    int rc = force ? 0 : first_entry(dirfd, first, sizeof first);
    if (rc) {
        not_empty(dir, rc, first, err, errlen);
        close(dirfd);
        return -1;
    }
    /* Whoever holds the lock owns the folder: from here on, what it holds
       cannot change under this run but by other programs than marie (a run
       that came in meanwhile is refused below). */
    int lock = openat(dirfd, SIM_OUT_LOCK, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (lock < 0) {
        snprintf(err, errlen, "%s: cannot create its lock file %s: %s", dir, SIM_OUT_LOCK,
                 strerror(errno));
        close(dirfd);
        return -1;
    }
    if (flock(lock, LOCK_EX | LOCK_NB)) {
        if (errno == EWOULDBLOCK) {
            char who[64] = "";
            ssize_t n = pread(lock, who, sizeof who - 1, 0);
            who[n > 0 ? n : 0] = '\0';
            long pid = 0;
            if (sscanf(who, "marie run, pid %ld", &pid) != 1 || pid <= 0)
                who[0] = '\0';
            else
                snprintf(who, sizeof who, " (pid %ld)", pid);
            snprintf(err, errlen, "%s: another marie run%s is writing into this folder (it "
                     "holds %s/%s); wait for it or choose another --out", dir, who, dir,
                     SIM_OUT_LOCK);
        } else
            snprintf(err, errlen, "%s: cannot lock %s: %s", dir, SIM_OUT_LOCK, strerror(errno));
        close(lock);
        close(dirfd);
        return -1;
    }
    /* Who holds it, for the message of a run refused. */
    char who[64];
    int wn = snprintf(who, sizeof who, "marie run, pid %ld\n", (long)getpid());
    if (ftruncate(lock, 0) == 0)
        write_all(lock, who, (size_t)wn, NULL); /* on a full disk it locks all the same */
    rc = force ? 0 : first_entry(dirfd, first, sizeof first);
    if (rc) {
        not_empty(dir, rc, first, err, errlen);
    } else {
        rc = force ? clear_earlier(dirfd, dir, err, errlen) : 0;
        if (!rc)
            rc = write_manifest(dir, names, nnames, err, errlen);
        if (!rc && frames && mkdirat(dirfd, "frames", 0777) && errno != EEXIST) {
            snprintf(err, errlen, "%s/frames: cannot create: %s", dir, strerror(errno));
            rc = -1;
        }
    }
    close(dirfd);
    if (rc) {
        close(lock);
        return -1;
    }
    od->lock = lock;
    return 0;
}

/* --- the guardian ---------------------------------------------------------------- */

/* Most bytes of the one message that hands the guardian its folder: 'W',
   then the paths of the files to mend, each ended by a NUL. */
#define GUARD_MSG 16384

/* The end (the index after its newline) of the last line in buf[0, n), or 0. */
static size_t last_line_end(const char *buf, size_t n)
{
    while (n > 0 && buf[n - 1] != '\n')
        n--;
    return n;
}

/* Cuts the file at path back to its last line end (to nothing without one). */
static void mend(const char *path)
{
    int fd = open(path, O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0)
        return;
    struct stat st;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
        char block[4096];
        off_t end = st.st_size, keep = 0;
        while (end > 0) {
            off_t at = end > (off_t)sizeof block ? end - (off_t)sizeof block : 0;
            ssize_t n = pread(fd, block, (size_t)(end - at), at);
            if (n != end - at) {
                keep = -1; /* unreadable: left as it is */
                break;
            }
            size_t k = last_line_end(block, (size_t)n);
            if (k > 0) {
                keep = at + (off_t)k;
                break;
            }
            end = at;
        }
        if (keep >= 0 && keep < st.st_size && ftruncate(fd, keep) != 0)
            keep = -1;
    }
    close(fd);
}

/*
 * The guardian's life, in a child of a process that may have threads: only
 * calls that are safe there (no allocation). It ends when told the run is
 * over, or, when the run's end of the socket closes without that (the run
 * was killed), once it has mended the files; the lock it shares goes with it.
 */
static void guard(int sock)
{
    static char paths[GUARD_MSG], buf[GUARD_MSG];
    size_t plen = 0;
    int lock = -1;
    for (;;) {
        union {
            struct cmsghdr h;
            char space[CMSG_SPACE(sizeof(int))];
        } ctl;
        struct iovec iov = {.iov_base = buf, .iov_len = sizeof buf};
        struct msghdr msg = {.msg_iov = &iov, .msg_iovlen = 1, .msg_control = ctl.space,
                             .msg_controllen = sizeof ctl.space};
        ssize_t n = recvmsg(sock, &msg, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n > 0 && buf[0] == 'D')
            _exit(0);
        if (n <= 0)
            break;
        if (buf[0] == 'W') {
            for (struct cmsghdr *c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
                if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_RIGHTS)
                    memcpy(&lock, CMSG_DATA(c), sizeof lock);
            plen = (size_t)n - 1;
            memcpy(paths, buf + 1, plen);
            paths[plen < sizeof paths ? plen : sizeof paths - 1] = '\0';
        }
    }
    for (size_t i = 0; i < plen; i += strlen(paths + i) + 1)
        mend(paths + i);
    (void)lock;
    _exit(0);
}

void sim_out_guard_start(sim_out_guard *g)
{
    g->pid = -1;
    g->sock = -1;
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv))
        return;
    pid_t pid = fork();
    if (pid == 0) {
        /* Ctrl-C and the like are the run's to handle: the guardian waits. */
        struct sigaction ign = {.sa_handler = SIG_IGN};
        sigemptyset(&ign.sa_mask);
        static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE};
        for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++)
            sigaction(sigs[i], &ign, NULL);
        /* Nothing of the run's but its socket: no pipe or file is held open. */
        int sock = sv[1] == 3 ? 3 : dup2(sv[1], 3);
        if (sock != 3)
            _exit(1);
        for (int fd = 0; fd < 3; fd++)
            close(fd);
        if (syscall(SYS_close_range, 4u, ~0u, 0u) != 0)
            for (int fd = 4; fd < 1024; fd++)
                close(fd);
        guard(3);
    }
    close(sv[1]);
    if (pid < 0) {
        close(sv[0]);
        return;
    }
    g->pid = pid;
    g->sock = sv[0];
}

int sim_out_guard_watch(sim_out_guard *g, const sim_out_dir *od, const char *const *names,
                        int nnames)
{
    if (g->sock < 0 || od->lock < 0)
        return -1;
    char buf[GUARD_MSG];
    size_t len = 0;
    buf[len++] = 'W';
    for (int i = 0; i < nnames; i++) {
        int k = snprintf(buf + len, sizeof buf - len, "%s/%s", od->dir, names[i]);
        if (k < 0 || (size_t)k + 1 > sizeof buf - len)
            return -1;
        len += (size_t)k + 1;
    }
    union {
        struct cmsghdr h;
        char space[CMSG_SPACE(sizeof(int))];
    } ctl;
    memset(&ctl, 0, sizeof ctl);
    struct iovec iov = {.iov_base = buf, .iov_len = len};
    struct msghdr msg = {.msg_iov = &iov, .msg_iovlen = 1, .msg_control = ctl.space,
                         .msg_controllen = sizeof ctl.space};
    struct cmsghdr *c = CMSG_FIRSTHDR(&msg);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_RIGHTS;
    c->cmsg_len = CMSG_LEN(sizeof(int));
    memcpy(CMSG_DATA(c), &od->lock, sizeof od->lock);
    return sendmsg(g->sock, &msg, MSG_NOSIGNAL) == (ssize_t)len ? 0 : -1;
}

void sim_out_guard_stop(sim_out_guard *g)
{
    if (g->sock >= 0) {
        /* Should it be gone already, there is nothing to tell it. */
        ssize_t told = send(g->sock, "D", 1, MSG_NOSIGNAL);
        (void)told;
        close(g->sock);
    }
    if (g->pid > 0)
        while (waitpid((pid_t)g->pid, NULL, 0) < 0 && errno == EINTR)
            ;
    g->sock = -1;
    g->pid = -1;
}

/* --- files in whole lines ------------------------------------------------------ */

int sim_out_file_open(sim_out_file *f, const char *path, size_t limit, char *err,
                      size_t errlen)
{
    *f = (sim_out_file){.fd = -1, .limit = limit};
    snprintf(f->path, sizeof f->path, "%s", path);
    f->cap = limit > 4096 ? limit + limit / 4 : 8192;
    if (!(f->buf = malloc(f->cap))) {
        snprintf(err, errlen, "out of memory for %s", path);
        return -1;
    }
    f->fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (f->fd < 0) {
        snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
        free(f->buf);
        f->buf = NULL;
        return -1;
    }
    return 0;
}

int sim_out_put(sim_out_file *f, const char *s, size_t n)
{
    if (f->error)
        return -1;
    if (f->len + n > f->cap) {
        /* A line longer than the buffer: it grows (it is written whole). */
        size_t cap = 2 * f->cap > f->len + n ? 2 * f->cap : f->len + n;
        char *b = realloc(f->buf, cap);
        if (!b) {
            f->error = ENOMEM;
            return -1;
        }
        f->buf = b;
        f->cap = cap;
    }
    memcpy(f->buf + f->len, s, n);
    f->len += n;
    return 0;
}

int sim_out_csv_field(sim_out_file *f, const char *s)
{
    if (!strpbrk(s, ",\"\n"))
        return sim_out_put(f, s, strlen(s));
    int rc = sim_out_put(f, "\"", 1);
    for (; *s; s++) {
        if (*s == '"')
            rc |= sim_out_put(f, "\"", 1);
        rc |= sim_out_put(f, s, 1);
    }
    return rc | sim_out_put(f, "\"", 1);
}

static void failure(const sim_out_file *f, char *err, size_t errlen)
{
    snprintf(err, errlen, "%s: write failed: %s", f->path, strerror(f->error));
}

/* Writes the lines held. */
static int flush_lines(sim_out_file *f, char *err, size_t errlen)
{
    if (!f->error && f->len && f->fd >= 0) {
        size_t wrote;
        if (write_all(f->fd, f->buf, f->len, &wrote)) {
            f->error = errno;
            /* Of what the disk took of the chunk, the whole lines stay: the
               file ends at its last line end. */
            f->done += (long long)last_line_end(f->buf, wrote);
            if (ftruncate(f->fd, (off_t)f->done) == 0)
                lseek(f->fd, (off_t)f->done, SEEK_SET);
        } else {
            f->done += (long long)f->len;
        }
    }
    f->len = 0;
    if (f->error) {
        failure(f, err, errlen);
        return -1;
    }
    return 0;
}

int sim_out_line_end(sim_out_file *f, char *err, size_t errlen)
{
    if (f->len >= f->limit || f->error)
        return flush_lines(f, err, errlen);
    return 0;
}

int sim_out_file_close(sim_out_file *f, char *err, size_t errlen)
{
    if (f->fd < 0 && !f->buf)
        return f->error ? (failure(f, err, errlen), -1) : 0;
    int rc = f->fd >= 0 ? flush_lines(f, err, errlen) : -1;
    if (f->fd >= 0 && close(f->fd) && !rc) {
        f->error = errno;
        failure(f, err, errlen);
        rc = -1;
    }
    f->fd = -1;
    free(f->buf);
    f->buf = NULL;
    /* Nothing of 0 bytes claims to be a result. */
    if (rc && f->done == 0)
        unlink(f->path);
    return rc;
}

/*
 * log.csv prints some thirty numbers per robot and row; printf's exact
 * conversion was a few percent of a whole run. The value times 10^d is
 * formed exactly as hi + lo (10^d is exact in double and fma gives the
 * product's rounding error), then rounded half to even as printf does in
 * the default rounding mode, and printed with integer arithmetic.
 */
int sim_format_fixed(char *buf, size_t len, double v, int decimals)
{
    static const double scale_of[] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6};
    static const uint64_t ten_to[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
    double a = fabs(v);
    if (!(a < 2147483648.0) || decimals < 0 || decimals > 6 || len < 32)
        return snprintf(buf, len, "%.*f", decimals, v);
    double hi = a * scale_of[decimals];
    double lo = fma(a, scale_of[decimals], -hi);
    double whole_part = floor(hi), frac = hi - whole_part;
    uint64_t q = (uint64_t)whole_part;
    /* frac is exact and lo below half an ulp of hi: only frac == 0.5 needs lo. */
    if (frac > 0.5 || (frac == 0.5 && (lo > 0.0 || (lo == 0.0 && (q & 1)))))
        q++;
    char tmp[32], *e = tmp + sizeof tmp, *p = e;
    uint64_t whole = q / ten_to[decimals], digits = q % ten_to[decimals];
    for (int i = 0; i < decimals; i++, digits /= 10)
        *--p = (char)('0' + digits % 10);
    if (decimals)
        *--p = '.';
    do {
        *--p = (char)('0' + whole % 10);
        whole /= 10;
    } while (whole);
    if (signbit(v))
        *--p = '-';
    size_t n = (size_t)(e - p);
    memcpy(buf, p, n);
    buf[n] = '\0';
    return (int)n;
}
