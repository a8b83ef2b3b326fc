/* inlet_stats.c - what a run with grates measures: the inlet columns of every row of
 * series.csv (approach flows, sinks, and per grate the captured flow, the capture
 * efficiency and the ponding depth), the capture history those rows build, and the steady
 * capture efficiency over a window of that history (inlet_summary.csv). */
#include "inlet_stats.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "inlet.h"

/* Columns of the inlet measurements: per sink and the open faces (exact counts), then
 * per grate captured flow, capture efficiency and ponding depth (Q_captured, E, pond_mean,
 * pond_max, pond_around). */
#define INLET_COLS_PER_GRATE 5

int inlet_stats_ncols(const struct scene *sc)
{
    return sc->ngrate ? 3 + sc->nsink + INLET_COLS_PER_GRATE * sc->ngrate : 0;
}

int inlet_stats_columns(const struct scene *sc, const char **cols, const char **units,
                        char (*names)[INLET_STATS_NAME])
{
    if (!sc->ngrate) return 0;
    int c = 0, nm = 0;
    cols[c] = "Q_inflow", units[c++] = "m3/s";
    cols[c] = "Q_rain", units[c++] = "m3/s";
    cols[c] = "mass_left", units[c++] = "kg";
    for (int q = 0; q < sc->nsink; q++) {
        snprintf(names[nm], INLET_STATS_NAME, "mass_sink_%s", sc->sink[q].name);
        cols[c] = names[nm++], units[c++] = "kg";
    }
    static const char *what[INLET_COLS_PER_GRATE] = {"Q_captured_", "E_", "pond_mean_", "pond_max_",
                                                     "pond_around_"};
    static const char *wu[INLET_COLS_PER_GRATE] = {"m3/s", "1", "m", "m", "m"};
    for (int g = 0; g < sc->ngrate; g++)
        for (int w = 0; w < INLET_COLS_PER_GRATE; w++) {
            snprintf(names[nm], INLET_STATS_NAME, "%s%s", what[w], sc->grate[g].name);
            cols[c] = names[nm++], units[c++] = wu[w];
        }
    return c;
}

void inlet_stats_init(struct inlet_stats *st, const struct sim *m)
{
    struct sim_diag d0;
    sim_diag(m, &d0);
    st->vin_prev = (double)d0.n_inflow * m->src.vol;
    st->vrain_prev = (double)d0.n_rain * m->src.vol;
}

/* One row of the capture history inlet_stats_write_summary averages: its time (s) and the
 * volume each of the ngrate grates captured since the row before (m^3). */
static void win_push(struct inlet_stats *st, int ngrate, double t, const double *cap)
{
    if (st->nwin == st->capwin) {
        st->capwin = st->capwin ? 2 * st->capwin : 256;
        st->win_t = err_realloc(st->win_t, (size_t)st->capwin * sizeof *st->win_t);
        st->win_cap = err_realloc(st->win_cap, (size_t)st->capwin * ngrate * sizeof *st->win_cap);
    }
    st->win_t[st->nwin] = t;
    memcpy(st->win_cap + (size_t)st->nwin * ngrate, cap, (size_t)ngrate * sizeof *cap);
    st->nwin++;
}

/* The series' column names: where each grate's captured-volume gauge V_<gauge> is (col[g]). */
static int reload_header(const struct scene *sc, char *line, int *col, const char *path, long lineno,
                         struct err_msg *e)
{
    for (int g = 0; g < sc->ngrate; g++) col[g] = -1;
    int k = 0;
    for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), k++)
        for (int g = 0; g < sc->ngrate; g++)
            if (!strncmp(tok, "V_", 2) && !strcmp(tok + 2, sc->gauge[sc->grate[g].gauge_cap].name))
                col[g] = k;
    for (int g = 0; g < sc->ngrate; g++)
        if (col[g] < 0)
            return err_set(e, "%s:%ld: no column V_%s (allowed: the series this scene wrote)", path, lineno,
                           sc->gauge[sc->grate[g].gauge_cap].name);
    return ISPH_OK;
}

/* One row of the series: its time *t (s) and every grate's cumulative V_<gauge> into cur. */
static int reload_row(const struct scene *sc, const char *line, const int *col, double *t, double *cur,
                      const char *path, long lineno, struct err_msg *e)
{
    const char *c = line;
    char *end;
    *t = strtod(c, &end);
    if (end == c) return err_set(e, "%s:%ld: time: not a number", path, lineno);
    int k = 0, got = 0;
    for (; *c && got < sc->ngrate; k++) {
        const double v = strtod(c, &end);
        for (int g = 0; g < sc->ngrate; g++)
            if (col[g] == k) cur[g] = v, got++;
        c = strchr(end, ',');
        if (!c) break;
        c++;
    }
    if (got < sc->ngrate) return err_set(e, "%s:%ld: a row with fewer columns than its header", path, lineno);
    return ISPH_OK;
}

/* A restart appends to the series of the run it continues, and the steady window of
 * inlet_stats_write_summary may begin before the checkpoint: the capture history before it
 * is read back from the series' cumulative V_<gauge> columns (without it, a window that
 * begins before the restart counts nothing there: a case restarted at 3 s would give E 0.61
 * over 2..6 s where the series gives 0.74). Rows later than the checkpoint (a run killed after
 * its last checkpoint) have been moved out by csv_open_append. What passed between the last
 * row and the checkpoint is not pushed here: the restart's first row holds it, measured from
 * that last row (the checkpoint's row state), as the run it continues would have. */
int inlet_stats_reload(struct inlet_stats *st, const struct sim *m, const char *path, struct err_msg *e)
{
    const struct scene *sc = m->sc;
    if (!sc->ngrate) return ISPH_OK;
    FILE *f = fopen(path, "r");
    if (!f) return err_set(e, "%s: cannot read the series to continue: %s", path, strerror(errno));
    int *col = err_calloc((size_t)sc->ngrate, sizeof *col);
    double *prev = err_calloc((size_t)sc->ngrate, sizeof *prev),
           *cur = err_calloc((size_t)sc->ngrate, sizeof *cur),
           *cap = err_calloc((size_t)sc->ngrate, sizeof *cap);
    char *line = NULL;
    size_t cap_line = 0;
    int header = 0, have_prev = 0, rc = ISPH_OK;
    long lineno = 0;
    while (rc == ISPH_OK && getline(&line, &cap_line, f) > 0) {
        lineno++;
        if (line[0] == '#') continue;
        if (!header) {
            rc = reload_header(sc, line, col, path, lineno, e);
            header = 1;
            continue;
        }
        double t;
        rc = reload_row(sc, line, col, &t, cur, path, lineno, e);
        if (rc != ISPH_OK) break;
        if (have_prev) {
            for (int g = 0; g < sc->ngrate; g++) cap[g] = -(cur[g] - prev[g]);
            win_push(st, sc->ngrate, t, cap);
        }
        memcpy(prev, cur, (size_t)sc->ngrate * sizeof *cur);
        have_prev = 1;
    }
    free(line);
    free(col);
    free(prev);
    free(cur);
    free(cap);
    fclose(f);
    return rc;
}

int inlet_stats_row(struct inlet_stats *st, const struct sim *m, const struct sim_diag *d, const double *dgv,
                    double span, double *v)
{
    const struct scene *sc = m->sc;
    if (!sc->ngrate) return 0;
    int i = 0;
    /* every count is summed over ranks; captured = downward volume through the grate plane */
    const double vol = m->src.vol;
    const double vin = (double)d->n_inflow * vol, vrain = (double)d->n_rain * vol;
    const double dapp = (vin - st->vin_prev) + (vrain - st->vrain_prev);
    v[i++] = span > 0.0 ? (vin - st->vin_prev) / span : 0.0;
    v[i++] = span > 0.0 ? (vrain - st->vrain_prev) / span : 0.0;
    st->vin_prev = vin, st->vrain_prev = vrain;
    int64_t nl = m->src.n_left, nla = 0;
    MPI_Allreduce(&nl, &nla, 1, MPI_INT64_T, MPI_SUM, m->comm);
    v[i++] = (double)nla * m->mass;
    int64_t *ns = err_calloc((size_t)sc->nsink + 1, sizeof *ns);
    MPI_Allreduce(m->src.n_sink, ns, sc->nsink, MPI_INT64_T, MPI_SUM, m->comm);
    for (int q = 0; q < sc->nsink; q++) v[i++] = (double)ns[q] * m->mass;
    free(ns);
    double *cap = err_calloc((size_t)sc->ngrate, sizeof *cap);
    for (int g = 0; g < sc->ngrate; g++) {
        const double dcap = -dgv[sc->grate[g].gauge_cap];
        struct inlet_pond pd;
        inlet_pond_map(sc, g, &m->s, m->comm, &pd);
        v[i++] = span > 0.0 ? dcap / span : 0.0;
        v[i++] = dapp > 0.0 ? dcap / dapp : 0.0;
        v[i++] = pd.mean;
        v[i++] = pd.max;
        v[i++] = pd.around;
        inlet_pond_free(&pd);
        cap[g] = dcap;
    }
    if (span > 0.0) win_push(st, sc->ngrate, d->time, cap);
    free(cap);
    return i;
}

/* Volume the scene's inflows and rain deliver over [t0, t1] at their prescribed rates (m^3);
 * a face replaying an interface file (interface.h) at the rate recorded. */
static double prescribed_volume(const struct sim *m, double t0, double t1)
{
    const struct scene *sc = m->sc;
    double v = 0;
    for (int i = 0; i < sc->ninflow; i++) {
        const struct scene_inflow *f = &sc->inflow[i];
        if (m->src.inflow[i].replay) {
            const double a = fmax(t0, f->t_start), b = fmin(t1, f->t_end);
            if (b > a) v += iface_replay_recorded(m->src.inflow[i].replay, a, b) * m->src.vol / m->src.mass;
            continue;
        }
        double q = f->flow_rate;
        if (!(q > 0)) { /* from the speed and the face area */
            q = f->velocity;
            for (int k = 0; k < sc->dim; k++)
                if (k != f->axis) q *= f->hi[k] - f->lo[k];
        }
        const double a = fmax(t0, f->t_start), b = fmin(t1, f->t_end);
        if (b > a) v += q * (b - a);
    }
    for (int i = 0; i < sc->nrain; i++) {
        const struct scene_rain *r = &sc->rain[i];
        double area = 1;
        for (int k = 0; k < sc->dim - 1; k++) area *= r->hi[k] - r->lo[k];
        const double a = fmax(t0, r->t_start), b = fmin(t1, r->t_end);
        if (b > a) v += r->intensity * area * (b - a);
    }
    return v;
}

/* E = captured volume / approach volume (inflow + rain at their prescribed rates) over the
 * window; its uncertainty from 4 batch means (rows are correlated, batches less so):
 * std / sqrt(4). */
void inlet_stats_write_summary(const struct inlet_stats *st, const struct sim *m, const char *path)
{
    const struct scene *sc = m->sc;
    if (!sc->ngrate || m->rank != 0) return;
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "inletsph: %s: cannot write: %s\n", path, strerror(errno));
        return;
    }
    fprintf(f, "# steady capture efficiency E = captured / (inflow + rain at their prescribed rates) over "
               "the window; "
               "err = std of 4 batch means / 2\n");
    fprintf(f, "grate,t_from_s,t_to_s,E,E_err,Q_captured_m3s,Q_approach_m3s,open_area_m2,open_ratio,blocked_"
               "fraction\n");
    for (int g = 0; g < sc->ngrate; g++) {
        const struct scene_grate *gr = &sc->grate[g];
        const double t1 = m->t, t0 = gr->steady_from > 0 && gr->steady_from < t1 ? gr->steady_from : 0.5 * t1;
        double cap = 0, bc[4] = {0}, ba[4];
        for (int r = 0; r < st->nwin; r++) {
            if (st->win_t[r] <= t0 + 1e-12) continue;
            int b = (int)(4 * (st->win_t[r] - t0) / (t1 - t0) - 1e-9);
            if (b < 0) b = 0;
            if (b > 3) b = 3;
            cap += st->win_cap[(size_t)r * sc->ngrate + g];
            bc[b] += st->win_cap[(size_t)r * sc->ngrate + g];
        }
        /* the approach volume from the prescribed rates, not the counts: the inflow enters
         * whole lattice layers at a time, which makes counted batches lumpy (the counts
         * deliver the rate exactly on average) */
        for (int k = 0; k < 4; k++)
            ba[k] = prescribed_volume(m, t0 + k * (t1 - t0) / 4, t0 + (k + 1) * (t1 - t0) / 4);
        const double app = ba[0] + ba[1] + ba[2] + ba[3];
        double E = app > 0 ? cap / app : 0, mean = 0, var = 0;
        int nb = 0;
        double eb[4];
        for (int b = 0; b < 4; b++)
            if (ba[b] > 0) eb[nb++] = bc[b] / ba[b];
        for (int b = 0; b < nb; b++) mean += eb[b] / nb;
        for (int b = 0; b < nb; b++) var += (eb[b] - mean) * (eb[b] - mean) / (nb > 1 ? nb - 1 : 1);
        double err = nb > 1 ? sqrt(var / nb) : 0;
        const double span = t1 > t0 ? t1 - t0 : 1;
        fprintf(f, "%s,%.9g,%.9g,%.6g,%.3g,%.6g,%.6g,%.6g,%.6g,%.6g\n", gr->name, t0, t1, E, err, cap / span,
                app / span, gr->open_area, gr->open_area / (gr->length * gr->width),
                gr->open_area > 0 ? gr->blocked_area / gr->open_area : 0);
        printf("inletsph: grate %s: steady capture efficiency E = %.4f +- %.4f over t = %g..%g s "
               "(captured %.4g m3/s of %.4g m3/s approaching)\n",
               gr->name, E, err, t0, t1, cap / span, app / span);
    }
    fclose(f);
}

void inlet_stats_free(struct inlet_stats *st)
{
    free(st->win_t);
    free(st->win_cap);
    st->win_t = st->win_cap = NULL;
    st->nwin = st->capwin = 0;
}
