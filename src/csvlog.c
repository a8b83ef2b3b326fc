/* csvlog.c - CSV time series written by the root rank (see csvlog.h). */
#include "csvlog.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "path.h"

/* A name that keeps the CSV parseable by any reader without quoting rules. */
static int csv_name_ok(const char *s, int allow_empty)
{
    if (!s) return allow_empty;
    if (!allow_empty && s[0] == '\0') return 0;
    return strpbrk(s, ",\"#\r\n") == NULL;
}

/* The log open on fd for path (root rank). */
static void csv_attach(struct csv_log *c, int fd, const char *path)
{
    c->fd = fd;
    c->path = err_malloc(strlen(path) + 1);
    memcpy(c->path, path, strlen(path) + 1);
}

int csv_open(struct csv_log *c, const char *path, const char *const *columns, const char *const *units,
             int ncol, int is_root, struct err_msg *e)
{
    char sp[PATH_SHOWN];
    c->fd = -1;
    c->path = NULL;
    c->ncol = ncol;
    c->is_root = is_root;
    if (ncol < 1) return err_set(e, "%s: %d columns (need at least 1)", path_shown(path, sp), ncol);
    for (int k = 0; k < ncol; k++) {
        if (!csv_name_ok(columns[k], 0))
            return err_set(e, "%s: column %d name '%s' empty or contains , \" # or newline",
                           path_shown(path, sp), k + 1, columns[k] ? columns[k] : "(null)");
        if (units && !csv_name_ok(units[k], 1))
            return err_set(e, "%s: unit of column %s '%s' contains , \" # or newline", path_shown(path, sp),
                           columns[k], units[k]);
    }
    if (!is_root) return ISPH_OK;
    /* the header in memory, then one write: the disk takes it whole or not at all */
    char *head = NULL;
    size_t n = 0;
    FILE *m = open_memstream(&head, &n);
    if (!m) err_fatal("open_memstream: %s", strerror(errno));
    fputs("# inletsph time series\n# units: ", m);
    for (int k = 0; k < ncol; k++) fprintf(m, "%s%s", k ? "," : "", units && units[k] ? units[k] : "");
    fputc('\n', m);
    for (int k = 0; k < ncol; k++) fprintf(m, "%s%s", k ? "," : "", columns[k]);
    fputc('\n', m);
    if (fclose(m) != 0) err_fatal("open_memstream: %s", strerror(errno));
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0666), rc = ISPH_OK;
    if (fd < 0)
        rc = err_set(e, "%s: cannot create: %s", path_shown(path, sp), strerror(errno));
    else if (path_write_all(fd, head, n) != 0) {
        rc = err_set(e, "%s: cannot write header: %s", path_shown(path, sp), strerror(errno));
        close(fd);
        (void)remove(path); /* a series without its header is no series */
    }
    free(head);
    if (rc == ISPH_OK) csv_attach(c, fd, path);
    return rc;
}

/* Write f's buffered data to the disk (the rename that follows must not point at data
 * still in the page cache). */
static int flush_sync(FILE *f) { return fflush(f) == 0 && !ferror(f) && fsync(fileno(f)) == 0 ? 0 : -1; }

/* The split of csv_open_append: rows of path later than t_keep go to superseded, the rest
 * to path.tmp, which then replaces path. Nothing is changed if no row is later. */
static int csv_split_after(const char *path, double t_keep, const char *superseded, long *n_moved,
                           struct err_msg *e)
{
    *n_moved = 0;
    FILE *in = fopen(path, "r");
    if (!in) return err_set(e, "%s: cannot read the series to continue: %s", path, strerror(errno));
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    long lineno = 0, first_late = 0;
    const double tol = 1e-9 * (t_keep > 1.0 ? t_keep : 1.0);
    /* pass 1: is any row later than t_keep? (a series is in time order) */
    while ((len = getline(&line, &cap, in)) > 0) {
        lineno++;
        char *end;
        const double t = strtod(line, &end);
        if (line[0] == '#' || end == line) continue; /* comments and the column names */
        if (t > t_keep + tol) {
            first_late = lineno;
            break;
        }
    }
    if (!first_late) {
        free(line);
        fclose(in);
        return ISPH_OK;
    }
    rewind(in);
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        free(line);
        fclose(in);
        return err_set(e, "%s: path too long", path);
    }
    struct stat sb;
    const int sup_new = stat(superseded, &sb) != 0;
    FILE *keep = fopen(tmp, "w"), *late = fopen(superseded, "a");
    int rc = ISPH_OK;
    if (!keep || !late) rc = err_set(e, "%s: cannot write: %s", !keep ? tmp : superseded, strerror(errno));
    lineno = 0;
    while (rc == ISPH_OK && (len = getline(&line, &cap, in)) > 0) {
        lineno++;
        char *end;
        strtod(line, &end);
        const int header = line[0] == '#' || end == line;
        if (header && lineno < first_late) {
            /* the header lines go to both files, to the superseded rows only once */
            fputs(line, keep);
            if (sup_new) fputs(line, late);
        } else if (lineno < first_late) {
            fputs(line, keep);
        } else {
            fputs(line, late);
            (*n_moved)++;
        }
    }
    free(line);
    fclose(in);
    /* the superseded rows are on the disk before the series loses them */
    if (rc == ISPH_OK && flush_sync(late) != 0)
        rc = err_set(e, "%s: writing failed: %s", superseded, strerror(errno));
    if (rc == ISPH_OK && flush_sync(keep) != 0)
        rc = err_set(e, "%s: writing failed: %s", tmp, strerror(errno));
    if (late) fclose(late);
    if (keep) fclose(keep);
    if (rc == ISPH_OK && rename(tmp, path) != 0)
        rc = err_set(e, "%s: cannot replace with %s: %s", path, tmp, strerror(errno));
    if (rc != ISPH_OK) remove(tmp);
    return rc;
}

int csv_open_append(struct csv_log *c, const char *path, int ncol, int is_root, double t_keep,
                    const char *superseded, long *n_moved, struct err_msg *e)
{
    char sp[PATH_SHOWN];
    c->fd = -1;
    c->path = NULL;
    c->ncol = ncol;
    c->is_root = is_root;
    long moved = 0;
    if (n_moved) *n_moved = 0;
    if (!is_root) return ISPH_OK;
    if (csv_split_after(path, t_keep, superseded, &moved, e) != ISPH_OK) return ISPH_ERR;
    if (n_moved) *n_moved = moved;
    int fd = open(path, O_WRONLY | O_APPEND);
    if (fd < 0) return err_set(e, "%s: cannot open for appending: %s", path_shown(path, sp), strerror(errno));
    csv_attach(c, fd, path);
    return ISPH_OK;
}

int csv_row(struct csv_log *c, const double *values, struct err_msg *e)
{
    if (!c->is_root) return ISPH_OK;
    if (c->fd < 0) return err_set(e, "csv log: row written after close or failed open");
    char *row = err_malloc(32 * (size_t)c->ncol + 2), sp[PATH_SHOWN];
    size_t n = 0;
    for (int k = 0; k < c->ncol; k++) n += (size_t)snprintf(row + n, 32, "%s%.10g", k ? "," : "", values[k]);
    row[n++] = '\n';
    /* one write per row: the run may be killed (SLURM time limit) at any moment; a row the
     * disk takes in part is cut off again, so that the series never ends in half a row */
    const off_t end = lseek(c->fd, 0, SEEK_END);
    int rc = ISPH_OK;
    if (end < 0 || path_write_all(c->fd, row, n) != 0) {
        rc = err_set(e, "%s: writing a row failed: %s", path_shown(c->path, sp), strerror(errno));
        if (end >= 0 && ftruncate(c->fd, end) != 0)
            rc = err_set(e, "%s: writing a row failed and cutting it off again too: %s",
                         path_shown(c->path, sp), strerror(errno));
    }
    free(row);
    return rc;
}

int csv_close(struct csv_log *c, struct err_msg *e)
{
    if (c->fd < 0) return ISPH_OK;
    char sp[PATH_SHOWN];
    int rc = close(c->fd) == 0
                 ? ISPH_OK
                 : err_set(e, "%s: closing failed: %s", path_shown(c->path, sp), strerror(errno));
    c->fd = -1;
    free(c->path);
    c->path = NULL;
    return rc;
}
