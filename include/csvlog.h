#ifndef ISPH_CSVLOG_H
#define ISPH_CSVLOG_H
/* CSV time series (mass balance, capture rate, ...): one row per call, written at once so
 * a crash loses no row already written, and whole: a row the disk cannot take is cut off
 * again. Only the root rank writes; values arrive reduced. */
#include "errors.h"

struct csv_log {
    int fd;      /* -1 when closed or on non-root ranks */
    char *path;  /* for messages (malloc'ed while open) */
    int ncol;    /* values per row */
    int is_root; /* 0: every call is a no-op returning ISPH_OK */
};

/* Create path (truncating) with the lines "# inletsph time series", "# units: u1,u2,..."
 * and "c1,c2,..." (read with pandas.read_csv(path, comment='#')). units may be NULL or hold
 * NULLs (empty unit). Column names must be non-empty without ',', '"', '#' or newlines.
 * On is_root = 0 nothing is opened. ISPH_ERR on invalid names or if the file cannot be
 * written. */
int csv_open(struct csv_log *c, const char *path, const char *const *columns, const char *const *units,
             int ncol, int is_root, struct err_msg *e);
/* Reopen an existing series (restart at time t_keep, s) to append rows with the same ncol
 * columns. Rows later than t_keep (the first column; those of a run that went on past its
 * last checkpoint and was killed or went unstable, which the restart recomputes) are moved
 * to superseded (created with the series' header lines, or appended to) and the series is
 * rewritten without them (temporary file, fsync, rename), so that it stays one trajectory
 * in time order and nothing written is lost. *n_moved (may be NULL): rows moved. */
int csv_open_append(struct csv_log *c, const char *path, int ncol, int is_root, double t_keep,
                    const char *superseded, long *n_moved, struct err_msg *e);
/* Append one row of ncol values ("%.10g", SI units as declared) with one write; ISPH_ERR
 * naming the file and the reason if the write fails (disk full), the file then cut back
 * to the rows before it. */
int csv_row(struct csv_log *c, const double *values, struct err_msg *e);
/* Close the file (safe to call twice); ISPH_ERR if closing fails. */
int csv_close(struct csv_log *c, struct err_msg *e);

#endif
