/* fullfs.c - LD_PRELOAD shim for tests/test_faults.c: a full disk under one folder, without
 * the privileges a small real file system (mount -t tmpfs) needs.
 *
 *   LD_PRELOAD=tests/bin/libfullfs.so ISPH_FULL_DIR=DIR ISPH_FULL_BYTES=N ./inletsph ...
 *
 * The regular files under DIR (any depth) may hold N bytes of disk in all, counted as a file
 * system counts them: allocated blocks (st_blocks), so that data written into blocks a file
 * already holds (fallocate'd ones included) needs nothing more, as on a real disk. A write or
 * fallocate that needs more blocks than are left fails with ENOSPC; a write that fits in part
 * writes that part, as write(2) does at the end of a disk. Every process (every MPI rank)
 * that loads the shim sees the same folder, so the ranks share the one disk. Calls on other
 * files pass through untouched. Only the system calls are caught (write, pwrite, writev,
 * pwritev, fallocate, posix_fallocate): glibc's stdio calls write internally, past the shim,
 * which is why the writers under test send their bytes with write(2). */
#define _GNU_SOURCE
#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#define BLOCK 4096LL

static char dir_real[PATH_MAX + 2]; /* DIR resolved, with a trailing '/'; empty: shim off */
static long long capacity;

static void shim_init(void)
{
    static int done;
    if (done) return;
    done = 1;
    const char *d = getenv("ISPH_FULL_DIR"), *n = getenv("ISPH_FULL_BYTES");
    char r[PATH_MAX];
    if (!d || !n || !realpath(d, r)) return;
    snprintf(dir_real, sizeof dir_real, "%s/", r);
    capacity = atoll(n);
}

/* 1 if fd is a regular file under DIR. */
static int fd_watched(int fd, struct stat *st)
{
    shim_init();
    if (!dir_real[0] || fstat(fd, st) != 0 || !S_ISREG(st->st_mode)) return 0;
    char link[64], target[PATH_MAX + 2];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t k = readlink(link, target, sizeof target - 1);
    if (k <= 0) return 0;
    target[k] = '\0';
    return strncmp(target, dir_real, strlen(dir_real)) == 0;
}

/* Bytes allocated to the regular files under p. */
static long long used_under(const char *p, int depth)
{
    long long sum = 0;
    DIR *dp = opendir(p);
    struct dirent *de;
    while (dp && (de = readdir(dp))) {
        if (!strcmp(de->d_name, ".") || !strcmp(de->d_name, "..")) continue;
        char sub[2 * PATH_MAX];
        struct stat st;
        snprintf(sub, sizeof sub, "%s/%s", p, de->d_name);
        if (lstat(sub, &st) != 0) continue;
        if (S_ISREG(st.st_mode))
            sum += (long long)st.st_blocks * 512;
        else if (S_ISDIR(st.st_mode) && depth < 8)
            sum += used_under(sub, depth + 1);
    }
    if (dp) closedir(dp);
    return sum;
}

static long long round_up(long long x) { return (x + BLOCK - 1) / BLOCK * BLOCK; }

/* How many of the len bytes at offset off of the watched file st fit on the disk: len, a
 * smaller count (the disk fills inside the range), or 0 (full). Blocks are taken to be
 * allocated from the start of the file (a sparse write is charged at most its own size). */
static long long fits(const struct stat *st, long long off, long long len)
{
    const long long have = (long long)st->st_blocks * 512;
    long long need = round_up(off + len) - have;
    if (need > round_up(len) + BLOCK) need = round_up(len) + BLOCK;
    if (need <= 0) return len;
    long long avail = capacity - used_under(dir_real, 0);
    if (avail >= need) return len;
    long long end = have + (avail > 0 ? avail / BLOCK * BLOCK : 0);
    return end > off ? (end - off < len ? end - off : len) : 0;
}

#define REAL(ret, name, ...)         \
    static ret (*real)(__VA_ARGS__); \
    if (!real) real = (ret(*)(__VA_ARGS__))dlsym(RTLD_NEXT, name)

static long long fd_offset(int fd, const struct stat *st)
{
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0 && (fl & O_APPEND)) return st->st_size;
    off_t o = lseek(fd, 0, SEEK_CUR);
    return o < 0 ? 0 : (long long)o;
}

ssize_t write(int fd, const void *buf, size_t n)
{
    REAL(ssize_t, "write", int, const void *, size_t);
    struct stat st;
    if (n && fd_watched(fd, &st)) {
        long long k = fits(&st, fd_offset(fd, &st), (long long)n);
        if (k == 0) return errno = ENOSPC, -1;
        n = (size_t)k;
    }
    return real(fd, buf, n);
}

static ssize_t shim_pwrite(const char *name, int fd, const void *buf, size_t n, off_t off)
{
    REAL(ssize_t, name, int, const void *, size_t, off_t);
    struct stat st;
    if (n && fd_watched(fd, &st)) {
        long long k = fits(&st, (long long)off, (long long)n);
        if (k == 0) return errno = ENOSPC, -1;
        n = (size_t)k;
    }
    return real(fd, buf, n, off);
}
ssize_t pwrite(int fd, const void *buf, size_t n, off_t off)
{
    return shim_pwrite("pwrite", fd, buf, n, off);
}
ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off)
{
    return shim_pwrite("pwrite64", fd, buf, n, off);
}

static long long iov_len(const struct iovec *v, int cnt)
{
    long long n = 0;
    for (int i = 0; i < cnt; i++) n += (long long)v[i].iov_len;
    return n;
}

/* Vectored writes are refused whole when they do not fit (short counts are legal but rare). */
ssize_t writev(int fd, const struct iovec *v, int cnt)
{
    REAL(ssize_t, "writev", int, const struct iovec *, int);
    struct stat st;
    long long n = iov_len(v, cnt);
    if (n && fd_watched(fd, &st) && fits(&st, fd_offset(fd, &st), n) < n) return errno = ENOSPC, -1;
    return real(fd, v, cnt);
}

static ssize_t shim_pwritev(const char *name, int fd, const struct iovec *v, int cnt, off_t off)
{
    REAL(ssize_t, name, int, const struct iovec *, int, off_t);
    struct stat st;
    long long n = iov_len(v, cnt);
    if (n && fd_watched(fd, &st) && fits(&st, (long long)off, n) < n) return errno = ENOSPC, -1;
    return real(fd, v, cnt, off);
}
ssize_t pwritev(int fd, const struct iovec *v, int cnt, off_t off)
{
    return shim_pwritev("pwritev", fd, v, cnt, off);
}
ssize_t pwritev64(int fd, const struct iovec *v, int cnt, off_t off)
{
    return shim_pwritev("pwritev64", fd, v, cnt, off);
}

static int shim_fallocate(const char *name, int fd, int mode, off_t off, off_t len)
{
    REAL(int, name, int, int, off_t, off_t);
    struct stat st;
    if (len > 0 && fd_watched(fd, &st) && fits(&st, (long long)off, (long long)len) < (long long)len)
        return errno = ENOSPC, -1;
    return real(fd, mode, off, len);
}
int fallocate(int fd, int mode, off_t off, off_t len)
{
    return shim_fallocate("fallocate", fd, mode, off, len);
}
int fallocate64(int fd, int mode, off_t off, off_t len)
{
    return shim_fallocate("fallocate64", fd, mode, off, len);
}

static int shim_posix_fallocate(const char *name, int fd, off_t off, off_t len)
{
    REAL(int, name, int, off_t, off_t);
    struct stat st;
    if (len > 0 && fd_watched(fd, &st) && fits(&st, (long long)off, (long long)len) < (long long)len)
        return ENOSPC;
    return real(fd, off, len);
}
int posix_fallocate(int fd, off_t off, off_t len)
{
    return shim_posix_fallocate("posix_fallocate", fd, off, len);
}
int posix_fallocate64(int fd, off_t off, off_t len)
{
    return shim_posix_fallocate("posix_fallocate64", fd, off, len);
}
