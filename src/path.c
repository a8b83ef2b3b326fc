/* path.c - temporary names, atomic replacement and relative paths (see path.h). */
#define _GNU_SOURCE /* fallocate and FALLOC_FL_KEEP_SIZE (Linux) */
#include "path.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

char *path_tmp_name(const char *path)
{
    size_t len = strlen(path) + 5;
    char *t = err_malloc(len);
    snprintf(t, len, "%s.tmp", path);
    return t;
}

const char *path_shown(const char *path, char *buf)
{
    const size_t len = strlen(path), head = 60, tail = PATH_SHOWN - 1 - head - 3;
    if (len < PATH_SHOWN) return path;
    snprintf(buf, PATH_SHOWN, "%.*s...%s", (int)head, path, path + len - tail);
    return buf;
}

/* Push file contents to disk (checkpoints); the directory sync is best effort because
 * some file systems refuse fsync on directories, and the rename is atomic regardless. */
static int sync_file_and_dir(const char *path)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0) return -1;
    int r = fsync(fd);
    if (close(fd) != 0) r = -1;
    if (r != 0) return -1;
    char dir[PATH_MAX];
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path) + (slash == path), path);
    int dfd = open(dir, O_RDONLY);
    if (dfd >= 0) {
        (void)fsync(dfd);
        (void)close(dfd);
    }
    return 0;
}

int path_replace(const char *tmp, const char *path, int sync, struct err_msg *e)
{
    char sp[PATH_SHOWN], st[PATH_SHOWN];
    if (sync && sync_file_and_dir(tmp) != 0)
        return err_set(e, "%s: cannot sync %s to disk: %s", path_shown(path, sp), path_shown(tmp, st),
                       strerror(errno));
    if (rename(tmp, path) != 0)
        return err_set(e, "%s: cannot rename %s into place: %s", path_shown(path, sp), path_shown(tmp, st),
                       strerror(errno));
    return ISPH_OK;
}

int path_write_all(int fd, const void *buf, size_t n)
{
    const char *p = buf;
    while (n > 0) {
        ssize_t k = write(fd, p, n);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) return -1;
        if (k == 0) return errno = EIO, -1;
        p += k;
        n -= (size_t)k;
    }
    return 0;
}

int path_write_whole(const char *path, const void *buf, size_t n, int sync, struct err_msg *e)
{
    char *tmp = path_tmp_name(path), sp[PATH_SHOWN];
    int rc = ISPH_OK, fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0 || path_write_all(fd, buf, n) != 0)
        rc = err_set(e, "%s: cannot write: %s", path_shown(path, sp), strerror(errno));
    if (fd >= 0 && close(fd) != 0 && rc == ISPH_OK)
        rc = err_set(e, "%s: cannot write: %s", path_shown(path, sp), strerror(errno));
    if (rc == ISPH_OK) rc = path_replace(tmp, path, sync, e);
    if (rc != ISPH_OK) (void)remove(tmp); /* best effort: the failure is already reported */
    free(tmp);
    return rc;
}

/* Take len bytes of disk for fd from offset 0 without changing its size; 0 also where the
 * file system cannot (nothing is reserved there), -1 with errno otherwise. */
static int reserve_blocks(int fd, long long len)
{
#ifdef FALLOC_FL_KEEP_SIZE
    while (len > 0 && fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, (off_t)len) != 0) {
        if (errno == EINTR) continue;
        return errno == EOPNOTSUPP || errno == ENOSYS ? 0 : -1;
    }
#else
    (void)fd, (void)len;
#endif
    return 0;
}

int path_create_reserved(const char *tmp, const void *head, size_t n, long long reserve, const char *shown,
                         struct err_msg *e)
{
    char st[PATH_SHOWN];
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0) return err_set(e, "%s: cannot create %s: %s", shown, path_shown(tmp, st), strerror(errno));
    int rc = ISPH_OK;
    if (reserve_blocks(fd, reserve) != 0)
        rc = err_set(e, "%s: cannot reserve %lld bytes of disk for %s: %s", shown, reserve,
                     path_shown(tmp, st), strerror(errno));
    else if (path_write_all(fd, head, n) != 0)
        rc = err_set(e, "%s: cannot write %s: %s", shown, path_shown(tmp, st), strerror(errno));
    if (close(fd) != 0 && rc == ISPH_OK)
        rc = err_set(e, "%s: cannot write %s: %s", shown, path_shown(tmp, st), strerror(errno));
    if (rc != ISPH_OK) (void)remove(tmp);
    return rc;
}

int path_trim(const char *tmp, const char *shown, struct err_msg *e)
{
    struct stat sb;
    char st[PATH_SHOWN];
    if (stat(tmp, &sb) != 0 || truncate(tmp, sb.st_size) != 0)
        return err_set(e, "%s: cannot trim %s to its size: %s", shown, path_shown(tmp, st), strerror(errno));
    return ISPH_OK;
}

#define PATH_MAX_PARTS 256

/* Split an absolute, lexically normalised form of p ("." and ".." resolved, no symlinks
 * followed) into components stored in buf; returns their count or -1. */
static int split_abs(const char *p, char *buf, size_t cap, char **part)
{
    size_t len;
    if (p[0] == '/') {
        len = (size_t)snprintf(buf, cap, "%s", p);
    } else {
        char cwd[PATH_MAX];
        if (!getcwd(cwd, sizeof cwd)) return -1;
        len = (size_t)snprintf(buf, cap, "%s/%s", cwd, p);
    }
    if (len >= cap) return -1;
    int n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, "/", &save); tok; tok = strtok_r(NULL, "/", &save)) {
        if (strcmp(tok, ".") == 0) continue;
        if (strcmp(tok, "..") == 0) {
            if (n > 0) n--;
            continue;
        }
        if (n == PATH_MAX_PARTS) return -1;
        part[n++] = tok;
    }
    return n;
}

int path_relative(const char *from, const char *file, char *out, size_t cap)
{
    char bx[2 * PATH_MAX], bf[2 * PATH_MAX];
    char *px[PATH_MAX_PARTS], *pf[PATH_MAX_PARTS];
    int nx = split_abs(from, bx, sizeof bx, px);
    int nf = split_abs(file, bf, sizeof bf, pf);
    if (nx < 1 || nf < 1) return -1;
    nx--; /* the folder of `from` */
    int k = 0;
    while (k < nx && k < nf - 1 && strcmp(px[k], pf[k]) == 0) k++;
    size_t len = 0;
    out[0] = '\0';
    for (int i = k; i < nx; i++) {
        if (len + 3 >= cap) return -1;
        memcpy(out + len, "../", 4);
        len += 3;
    }
    for (int i = k; i < nf; i++) {
        int w = snprintf(out + len, cap - len, "%s%s", pf[i], i + 1 < nf ? "/" : "");
        if (w < 0 || (size_t)w >= cap - len) return -1;
        len += (size_t)w;
    }
    return 0;
}
