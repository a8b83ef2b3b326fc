#ifndef ISPH_PATH_H
#define ISPH_PATH_H
/* File names and folders for the output writers: a file is written whole to PATH.tmp and
 * renamed into place, so a crash leaves the previous PATH or none, never half of one. */
#include <stddef.h>

#include "errors.h"

/* "PATH.tmp" (malloc'ed; the caller frees it): one per output file, so that outputs never
 * share a temporary. */
char *path_tmp_name(const char *path);
/* Rename tmp to path (atomic on POSIX); with sync, tmp's contents and its folder are
 * pushed to disk first, so that path never names data still in the page cache. Returns
 * ISPH_OK, or ISPH_ERR with "PATH: cannot sync/rename ...: reason" (tmp is left). */
int path_replace(const char *tmp, const char *path, int sync, struct err_msg *e);
/* Path of file relative to the folder holding `from` (both as given, relative to the
 * working directory; resolved lexically, no symbolic link followed), into out (cap
 * bytes). Returns 0, or -1 if a path is too long or the working directory unknown. */
int path_relative(const char *from, const char *file, char *out, size_t cap);

#endif
