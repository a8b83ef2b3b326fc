/* csvlog.c - CSV time series written by the root rank (see csvlog.h). */
#include "csvlog.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A name that keeps the CSV parseable by any reader without quoting rules. */
static int csv_name_ok(const char *s, int allow_empty)
{
    if (!s) return allow_empty;
    if (!allow_empty && s[0] == '\0') return 0;
    return strpbrk(s, ",\"#\r\n") == NULL;
}

int csv_open(struct csv_log *c, const char *path, const char *const *columns,
             const char *const *units, int ncol, int is_root, struct err_msg *e)
{
    c->f = NULL;
    c->ncol = ncol;
    c->is_root = is_root;
    if (ncol < 1) return err_set(e, "%s: %d columns (need at least 1)", path, ncol);
    for (int k = 0; k < ncol; k++) {
        if (!csv_name_ok(columns[k], 0))
            return err_set(e, "%s: column %d name '%s' empty or contains , \" # or newline",
                           path, k + 1, columns[k] ? columns[k] : "(null)");
        if (units && !csv_name_ok(units[k], 1))
            return err_set(e, "%s: unit of column %s '%s' contains , \" # or newline", path,
                           columns[k], units[k]);
    }
    if (!is_root) return ISPH_OK;
    FILE *f = fopen(path, "w");
    if (!f) return err_set(e, "%s: cannot create: %s", path, strerror(errno));
    fputs("# inletsph time series\n# units: ", f);
    for (int k = 0; k < ncol; k++)
        fprintf(f, "%s%s", k ? "," : "", units && units[k] ? units[k] : "");
    fputc('\n', f);
    for (int k = 0; k < ncol; k++) fprintf(f, "%s%s", k ? "," : "", columns[k]);
    fputc('\n', f);
    if (fflush(f) != 0 || ferror(f)) {
        int err = errno;
        fclose(f);
        return err_set(e, "%s: cannot write header: %s", path, strerror(err));
    }
    c->f = f;
    return ISPH_OK;
}

/* Write f's buffered data to the disk (the rename that follows must not point at data
 * still in the page cache). */
static int flush_sync(FILE *f)
{
    return fflush(f) == 0 && !ferror(f) && fsync(fileno(f)) == 0 ? 0 : -1;
}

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
    if (rc == ISPH_OK && flush_sync(late) != 0) rc = err_set(e, "%s: writing failed: %s", superseded, strerror(errno));
    if (rc == ISPH_OK && flush_sync(keep) != 0) rc = err_set(e, "%s: writing failed: %s", tmp, strerror(errno));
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
    c->f = NULL;
    c->ncol = ncol;
    c->is_root = is_root;
    long moved = 0;
    if (n_moved) *n_moved = 0;
    if (!is_root) return ISPH_OK;
    if (csv_split_after(path, t_keep, superseded, &moved, e) != ISPH_OK) return ISPH_ERR;
    if (n_moved) *n_moved = moved;
    FILE *f = fopen(path, "a");
    if (!f) return err_set(e, "%s: cannot open for appending: %s", path, strerror(errno));
    c->f = f;
    return ISPH_OK;
}

int csv_row(struct csv_log *c, const double *values, struct err_msg *e)
{
    if (!c->is_root) return ISPH_OK;
    if (!c->f) return err_set(e, "csv log: row written after close or failed open");
    for (int k = 0; k < c->ncol; k++) fprintf(c->f, "%s%.10g", k ? "," : "", values[k]);
    fputc('\n', c->f);
    /* flush every row: the run may be killed (SLURM time limit) at any moment */
    if (fflush(c->f) != 0 || ferror(c->f))
        return err_set(e, "csv log: writing a row failed: %s", strerror(errno));
    return ISPH_OK;
}

int csv_close(struct csv_log *c, struct err_msg *e)
{
    if (!c->f) return ISPH_OK;
    int bad = ferror(c->f);
    int rc = fclose(c->f);
    c->f = NULL;
    if (rc != 0 || bad) return err_set(e, "csv log: closing failed: %s", strerror(errno));
    return ISPH_OK;
}
