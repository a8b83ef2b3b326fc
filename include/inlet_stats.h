#ifndef ISPH_INLET_STATS_H
#define ISPH_INLET_STATS_H
/* The measurements of a run with grates: the per-row inlet columns of series.csv and the
 * capture history behind the steady capture efficiency written to inlet_summary.csv. */
#include "errors.h"
#include "scene.h"
#include "sim.h"

#define INLET_STATS_NAME 96 /* room for one column name */

/* The previous row's approach totals and the capture history of every grate. */
struct inlet_stats {
    double vin_prev, vrain_prev; /* inflow and rain volume at the last row (m^3) */
    int nwin, capwin;
    double *win_t,
        *win_cap; /* per row: its time and the volume each grate captured since the row before (m^3) */
};

/* Number of inlet columns in a row of series.csv: 0 without grates. */
int inlet_stats_ncols(const struct scene *sc);

/* Names and units of the inlet columns into cols[0..] and units[0..]; the names built here
 * are kept in names (room for nsink + 5 * ngrate). Returns the number of columns filled
 * (inlet_stats_ncols). */
int inlet_stats_columns(const struct scene *sc, const char **cols, const char **units,
                        char (*names)[INLET_STATS_NAME]);

/* Start from the state m stands at (collective): the first row then holds the inflow and
 * rain since that state. The capture history must be empty (zeroed struct). */
void inlet_stats_init(struct inlet_stats *st, const struct sim *m);

/* A restart: read the capture history up to the series' last row back from the series at
 * path (its V_<gauge> columns); the first row after the restart adds the rest. Rank 0 only
 * (it alone writes the series and the summary). ISPH_OK, or ISPH_ERR with "PATH:LINE: what
 * is wrong" in e. No-op without grates. */
int inlet_stats_reload(struct inlet_stats *st, const struct sim *m, const char *path, struct err_msg *e);

/* The inlet columns of the row at d->time into v (collective): Q_inflow, Q_rain, mass_left,
 * mass_sink_* and, per grate, Q_captured, E, pond_mean, pond_max, pond_around. dgv: every
 * gauge's volume since the last row (m^3), span: the time since it (s). Returns the number
 * of values written (0 without grates). */
int inlet_stats_row(struct inlet_stats *st, const struct sim *m, const struct sim_diag *d, const double *dgv,
                    double span, double *v);

/* Steady capture efficiency of every grate over [steady_from, m->t] (default: the second
 * half) into the CSV file path, and printed. Rank 0 only; a file that cannot be written is
 * reported on stderr. No-op without grates. */
void inlet_stats_write_summary(const struct inlet_stats *st, const struct sim *m, const char *path);

void inlet_stats_free(struct inlet_stats *st);

#endif
