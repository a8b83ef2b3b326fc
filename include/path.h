#ifndef ISPH_PATH_H
#define ISPH_PATH_H
/* File names and folders for the output writers: a file is written whole to PATH.tmp and
 * renamed into place, so a crash leaves the previous PATH or none, never half of one. */
#include <stddef.h>

#include "errors.h"

/* Bytes of a path as path_shown prints it, with the NUL. */
#define PATH_SHOWN 256

/* "PATH.tmp" (malloc'ed; the caller frees it): one per output file, so that outputs never
 * share a temporary. */
char *path_tmp_name(const char *path);
/* path for a message: path itself, or, when it is longer than PATH_SHOWN - 1 characters,
 * its head and tail around "..." in buf (PATH_SHOWN bytes), so that a message naming an
 * over-long path still has room for what failed and why. */
const char *path_shown(const char *path, char *buf);
/* Rename tmp to path (atomic on POSIX); with sync, tmp's contents and its folder are
 * pushed to disk first, so that path never names data still in the page cache. Returns
 * ISPH_OK, or ISPH_ERR with "PATH: cannot sync/rename ...: reason" (tmp is left). */
int path_replace(const char *tmp, const char *path, int sync, struct err_msg *e);
/* Write the n bytes of buf to fd, going on after short writes. 0, or -1 with errno set. */
int path_write_all(int fd, const void *buf, size_t n);
/* Write the n bytes of buf as the file path: to PATH.tmp, then path_replace (sync as
 * there). ISPH_OK, or ISPH_ERR with a message naming path and the reason; PATH.tmp is
 * then removed and path is as it was. */
int path_write_whole(const char *path, const void *buf, size_t n, int sync, struct err_msg *e);
/* Create tmp (truncating it) holding the n bytes of head, with `reserve` bytes of disk
 * taken for it beyond its end, its size unchanged (fallocate, FALLOC_FL_KEEP_SIZE), so
 * that the writes that fill it later find their blocks already taken: a full disk shows
 * here, before any of them. Where the file system cannot reserve space (EOPNOTSUPP) it is
 * not reserved. ISPH_OK, or ISPH_ERR with "SHOWN: cannot reserve N bytes of disk for TMP:
 * reason" (shown: the final file's name for messages); tmp is then removed. */
int path_create_reserved(const char *tmp, const void *head, size_t n, long long reserve, const char *shown,
                         struct err_msg *e);
/* Give back the disk reserved past the end of tmp (truncate it to its own size). ISPH_OK,
 * or ISPH_ERR with a message naming shown. */
int path_trim(const char *tmp, const char *shown, struct err_msg *e);
/* Path of file relative to the folder holding `from` (both as given, relative to the
 * working directory; resolved lexically, no symbolic link followed), into out (cap
 * bytes). Returns 0, or -1 if a path is too long or the working directory unknown. */
int path_relative(const char *from, const char *file, char *out, size_t cap);

#endif
