/* run.c - a whole run around the time loop: output folder, resolved parameters, CSV
 * time series, HDF5 snapshots and XDMF, progress line, stop on instability. */
#include "run.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "csvlog.h"
#include "geometry.h"
#include "render.h"
#include "inlet.h"
#include "sim.h"
#include "snapshot.h"

#define RUN_PATH 1024
#define RUN_FILE (RUN_PATH + 64) /* a file inside the output folder */

/* mkdir -p; ISPH_ERR with a message naming the folder. */
static int make_dirs(const char *dir, struct err_msg *e)
{
    char p[RUN_PATH];
    if (snprintf(p, sizeof p, "%s", dir) >= (int)sizeof p) return err_set(e, "%s: path too long", dir);
    for (char *c = p + 1;; c++) {
        if (*c == '/' || *c == '\0') {
            char keep = *c;
            *c = '\0';
            if (mkdir(p, 0777) != 0 && errno != EEXIST)
                return err_set(e, "%s: cannot create output folder: %s", p, strerror(errno));
            *c = keep;
            if (keep == '\0') break;
        }
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return err_set(e, "%s: not a folder", dir);
    return ISPH_OK;
}

/* SIGTERM / SIGUSR1: finish the step, write a checkpoint, stop cleanly. */
static volatile sig_atomic_t stop_signal = 0;
static void on_signal(int sig) { stop_signal = sig; }

static void install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGUSR1, &sa, NULL);
}

static double wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Agree on success across ranks (an I/O error on one rank stops all cleanly). */
static int all_ok(int rc, MPI_Comm comm)
{
    int bad = rc != ISPH_OK, any;
    MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, comm);
    return !any;
}

struct series {
    struct csv_log csv;
    int ncol;
    double *gauge_prev; /* gauge volumes at the last row (m^3) */
    double t_prev;      /* time of the last row (s) */
    char **h5;          /* snapshot files so far */
    double *times;
    long *counts;
    int nsnap, capsnap;
    char xmf[64];       /* XDMF index file name in the output folder */
    /* inlet measurements (issue 4): the previous row's totals, and the steady window */
    double vin_prev, vrain_prev; /* inflow and rain volume at the last row (m^3) */
    int nwin, capwin;
    double *win_t, *win_cap; /* per row: its time and the volume each grate captured since the row before (m^3) */
};

/* Columns of the inlet measurements: per sink and the open faces (exact counts), then
 * per grate captured flow, capture efficiency and ponding depth (Q_captured, E, pond_mean,
 * pond_max, pond_around). */
#define INLET_COLS_PER_GRATE 5
static int inlet_cols(const struct scene *sc)
{
    return sc->ngrate ? 3 + sc->nsink + INLET_COLS_PER_GRATE * sc->ngrate : 0;
}

/* Net volume through every gauge since t = 0 (m^3; 2-D: m^2), summed over ranks
 * (collective); a new array of ngauge + 1 values. */
static double *gauge_volumes(const struct sim *m)
{
    const struct scene *sc = m->sc;
    double *gv = err_calloc((size_t)sc->ngauge + 1, sizeof *gv);
    int64_t *gn = err_calloc((size_t)sc->ngauge + 1, sizeof *gn);
    MPI_Allreduce(m->src.gauge_n, gn, sc->ngauge, MPI_INT64_T, MPI_SUM, m->comm);
    for (int q = 0; q < sc->ngauge; q++) gv[q] = (double)gn[q] * m->src.vol;
    free(gn);
    return gv;
}

/* One row of the capture history write_inlet_summary averages: its time (s) and the volume
 * each of the ngrate grates captured since the row before (m^3). */
static void win_push(struct series *se, int ngrate, double t, const double *cap)
{
    if (se->nwin == se->capwin) {
        se->capwin = se->capwin ? 2 * se->capwin : 256;
        se->win_t = err_realloc(se->win_t, (size_t)se->capwin * sizeof *se->win_t);
        se->win_cap = err_realloc(se->win_cap, (size_t)se->capwin * ngrate * sizeof *se->win_cap);
    }
    se->win_t[se->nwin] = t;
    memcpy(se->win_cap + (size_t)se->nwin * ngrate, cap, (size_t)ngrate * sizeof *cap);
    se->nwin++;
}

/* A restart appends to the series of the run it continues, and the steady window of
 * write_inlet_summary may begin before the checkpoint: the capture history before it is
 * read back from the series' cumulative V_<gauge> columns (without it a window that begins
 * before the restart counted nothing there: a case run restarted at 3 s reported E 0.61
 * over 2..6 s where the series gives 0.74). Rows later than the checkpoint (a run killed
 * after its last checkpoint) have been moved out by csv_open_append; the span from the last
 * row to the checkpoint comes from the checkpoint's gauge totals gv.
 * Rank 0 only (it alone writes the series and the summary). */
static int win_reload(struct series *se, const struct sim *m, const char *path, const double *gv,
                      struct err_msg *e)
{
    const struct scene *sc = m->sc;
    FILE *f = fopen(path, "r");
    if (!f) return err_set(e, "%s: cannot read the series to continue: %s", path, strerror(errno));
    int *col = err_calloc((size_t)sc->ngrate, sizeof *col);
    double *prev = err_calloc((size_t)sc->ngrate, sizeof *prev), *cur = err_calloc((size_t)sc->ngrate, sizeof *cur),
           *cap = err_calloc((size_t)sc->ngrate, sizeof *cap);
    char *line = NULL;
    size_t cap_line = 0;
    int header = 0, have_prev = 0, rc = ISPH_OK;
    long lineno = 0;
    while (rc == ISPH_OK && getline(&line, &cap_line, f) > 0) {
        lineno++;
        if (line[0] == '#') continue;
        if (!header) { /* column names: where each grate's captured-volume gauge is */
            for (int g = 0; g < sc->ngrate; g++) col[g] = -1;
            int k = 0;
            for (char *tok = strtok(line, ",\n"); tok; tok = strtok(NULL, ",\n"), k++)
                for (int g = 0; g < sc->ngrate; g++)
                    if (!strncmp(tok, "V_", 2) && !strcmp(tok + 2, sc->gauge[sc->grate[g].gauge_cap].name)) col[g] = k;
            for (int g = 0; g < sc->ngrate && rc == ISPH_OK; g++)
                if (col[g] < 0)
                    rc = err_set(e, "%s:%ld: no column V_%s (allowed: the series this scene wrote)", path, lineno,
                                 sc->gauge[sc->grate[g].gauge_cap].name);
            header = 1;
            continue;
        }
        char *c = line, *end;
        const double t = strtod(c, &end);
        if (end == c) {
            rc = err_set(e, "%s:%ld: time: not a number", path, lineno);
            break;
        }
        int k = 0, got = 0;
        for (; *c && got < sc->ngrate; k++) {
            const double v = strtod(c, &end);
            for (int g = 0; g < sc->ngrate; g++)
                if (col[g] == k) cur[g] = v, got++;
            c = strchr(end, ',');
            if (!c) break;
            c++;
        }
        if (got < sc->ngrate) {
            rc = err_set(e, "%s:%ld: a row with fewer columns than its header", path, lineno);
            break;
        }
        if (have_prev) {
            for (int g = 0; g < sc->ngrate; g++) cap[g] = -(cur[g] - prev[g]);
            win_push(se, sc->ngrate, t, cap);
        }
        memcpy(prev, cur, (size_t)sc->ngrate * sizeof *cur);
        have_prev = 1;
        se->t_prev = t;
    }
    if (rc == ISPH_OK && have_prev && m->t > se->t_prev + 1e-12) {
        for (int g = 0; g < sc->ngrate; g++) cap[g] = -(gv[sc->grate[g].gauge_cap] - prev[g]);
        win_push(se, sc->ngrate, m->t, cap);
    }
    free(line);
    free(col);
    free(prev);
    free(cur);
    free(cap);
    fclose(f);
    return rc;
}

static int open_series(struct series *se, const struct sim *m, const char *dir, int root,
                       int append, struct err_msg *e)
{
    static const char *base[] = {"time", "step", "dt", "n_fluid", "n_buffer", "mass", "ekin",
                                 "vmax", "rho_min", "rho_max", "near_wall", "clamped",
                                 "penetrations", "mass_inflow", "mass_rain", "mass_removed",
                                 "balance_particles"};
    static const char *bunit[] = {"s", "1", "s", "1", "1", "kg", "J", "m/s", "kg/m3", "kg/m3",
                                  "1", "1", "1", "kg", "kg", "kg", "1"};
    const int nb = (int)(sizeof base / sizeof base[0]);
    const struct scene *sc = m->sc;
    int ncol = nb + 2 * sc->ngauge + inlet_cols(sc);
    const char **cols = err_calloc((size_t)ncol, sizeof *cols);
    const char **units = err_calloc((size_t)ncol, sizeof *units);
    char (*names)[96] = err_calloc((size_t)(2 * sc->ngauge + inlet_cols(sc) + 1), sizeof *names);
    for (int i = 0; i < nb; i++) {
        cols[i] = base[i];
        units[i] = bunit[i];
    }
    for (int q = 0; q < sc->ngauge; q++) {
        snprintf(names[2 * q], 96, "Q_%s", sc->gauge[q].name);
        snprintf(names[2 * q + 1], 96, "V_%s", sc->gauge[q].name);
        cols[nb + 2 * q] = names[2 * q];
        units[nb + 2 * q] = "m3/s";
        cols[nb + 2 * q + 1] = names[2 * q + 1];
        units[nb + 2 * q + 1] = "m3";
    }
    if (sc->ngrate) {
        int c = nb + 2 * sc->ngauge, nm = 2 * sc->ngauge;
        cols[c] = "Q_inflow", units[c++] = "m3/s";
        cols[c] = "Q_rain", units[c++] = "m3/s";
        cols[c] = "mass_left", units[c++] = "kg";
        for (int q = 0; q < sc->nsink; q++) {
            snprintf(names[nm], 96, "mass_sink_%s", sc->sink[q].name);
            cols[c] = names[nm++], units[c++] = "kg";
        }
        static const char *what[INLET_COLS_PER_GRATE] = {"Q_captured_", "E_", "pond_mean_", "pond_max_",
                                                         "pond_around_"};
        static const char *wu[INLET_COLS_PER_GRATE] = {"m3/s", "1", "m", "m", "m"};
        for (int g = 0; g < sc->ngrate; g++)
            for (int w = 0; w < INLET_COLS_PER_GRATE; w++) {
                snprintf(names[nm], 96, "%s%s", what[w], sc->grate[g].name);
                cols[c] = names[nm++], units[c++] = wu[w];
            }
    }
    char path[RUN_FILE];
    snprintf(path, sizeof path, "%s/series.csv", dir);
    /* a restart appends to the series it continues: nothing written is lost; rows the
     * run it continues wrote after this checkpoint move to their own file */
    struct stat sb;
    char late[RUN_FILE];
    snprintf(late, sizeof late, "%s/series_past_checkpoint_%ld.csv", dir, m->step);
    long moved = 0;
    int rc = append && stat(path, &sb) == 0 ? csv_open_append(&se->csv, path, ncol, root, m->t, late, &moved, e)
                                            : csv_open(&se->csv, path, cols, units, ncol, root, e);
    if (moved)
        printf("inletsph: %ld rows of %s were later than the checkpoint (t = %.9g s), moved to %s\n", moved,
               path, m->t, late);
    free(cols);
    free(units);
    free(names);
    se->ncol = ncol;
    /* from the state the run starts at: a restart's first row then holds the flow since
     * the checkpoint, not everything since t = 0 */
    se->gauge_prev = gauge_volumes(m);
    if (rc == ISPH_OK && append && root && sc->ngrate) rc = win_reload(se, m, path, se->gauge_prev, e);
    se->t_prev = m->t;
    {
        struct sim_diag d0;
        sim_diag(m, &d0);
        se->vin_prev = (double)d0.n_inflow * m->src.vol;
        se->vrain_prev = (double)d0.n_rain * m->src.vol;
    }
    return rc;
}

static int write_row(struct series *se, const struct sim *m, const struct sim_diag *d,
                     struct err_msg *e)
{
    const struct scene *sc = m->sc;
    double *v = err_calloc((size_t)se->ncol, sizeof *v);
    double *gv = gauge_volumes(m);
    int i = 0;
    v[i++] = d->time;
    v[i++] = (double)d->step;
    v[i++] = d->dt;
    v[i++] = (double)d->n_fluid;
    v[i++] = (double)d->n_buffer;
    v[i++] = d->mass;
    v[i++] = d->ekin;
    v[i++] = d->vmax;
    v[i++] = d->rho_min;
    v[i++] = d->rho_max;
    v[i++] = (double)d->near_wall;
    v[i++] = (double)d->clamped;
    v[i++] = (double)d->penetrations;
    v[i++] = (double)d->n_inflow * m->mass;
    v[i++] = (double)d->n_rain * m->mass;
    v[i++] = (double)d->n_removed * m->mass;
    v[i++] = (double)d->balance;
    const double span = d->time - se->t_prev;
    double *dgv = err_calloc((size_t)sc->ngauge + 1, sizeof *dgv);
    for (int q = 0; q < sc->ngauge; q++) {
        dgv[q] = gv[q] - se->gauge_prev[q];
        v[i++] = span > 0.0 ? dgv[q] / span : 0.0;
        v[i++] = gv[q];
        se->gauge_prev[q] = gv[q];
    }
    if (sc->ngrate) {
        /* every count is summed over ranks; captured = downward volume through the grate plane */
        const double vol = m->src.vol;
        const double vin = (double)d->n_inflow * vol, vrain = (double)d->n_rain * vol;
        const double dapp = (vin - se->vin_prev) + (vrain - se->vrain_prev);
        v[i++] = span > 0.0 ? (vin - se->vin_prev) / span : 0.0;
        v[i++] = span > 0.0 ? (vrain - se->vrain_prev) / span : 0.0;
        se->vin_prev = vin, se->vrain_prev = vrain;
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
            inlet_pond_map(sc, g, &m->s, vol, m->comm, &pd);
            v[i++] = span > 0.0 ? dcap / span : 0.0;
            v[i++] = dapp > 0.0 ? dcap / dapp : 0.0;
            v[i++] = pd.mean;
            v[i++] = pd.max;
            v[i++] = pd.around;
            inlet_pond_free(&pd);
            cap[g] = dcap;
        }
        if (span > 0.0) win_push(se, sc->ngrate, d->time, cap);
        free(cap);
    }
    free(dgv);
    se->t_prev = d->time;
    int rc = csv_row(&se->csv, v, e);
    free(v);
    free(gv);
    return rc;
}

static int write_snapshot(struct series *se, const struct sim *m, const char *dir,
                          const char *name, struct err_msg *e)
{
    char path[RUN_FILE];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    struct sim_diag d;
    sim_diag(m, &d);
    struct snap_attrs at;
    snap_attrs_init(&at);
    snap_attrs_set(&at, "mass_inflow", (double)d.n_inflow * m->mass, "kg", NULL);
    snap_attrs_set(&at, "mass_rain", (double)d.n_rain * m->mass, "kg", NULL);
    snap_attrs_set(&at, "mass_removed", (double)d.n_removed * m->mass, "kg", NULL);
    snap_attrs_set(&at, "dx", m->dx, "m", NULL);
    snap_attrs_set(&at, "h", m->h, "m", NULL);
    /* every grate's ponding map goes into the snapshot as /grids/pond_NAME */
    const struct scene *sc = m->sc;
    struct inlet_pond *pd = err_calloc((size_t)sc->ngrate + 1, sizeof *pd);
    struct snap_grid *gd = err_calloc((size_t)sc->ngrate + 1, sizeof *gd);
    for (int g = 0; g < sc->ngrate; g++) {
        inlet_pond_map(sc, g, &m->s, m->src.vol, m->comm, &pd[g]);
        snprintf(gd[g].name, sizeof gd[g].name, "pond_%s", sc->grate[g].name);
        gd[g].nx = pd[g].nx, gd[g].ny = pd[g].ny;
        gd[g].x0 = pd[g].x0, gd[g].y0 = pd[g].y0, gd[g].cx = pd[g].cx, gd[g].cy = pd[g].cy;
        gd[g].v = pd[g].depth;
        gd[g].unit = "m";
        gd[g].desc = "ponding depth: fluid volume per column above the grate top, divided by the "
                     "cell area";
    }
    const int wrc = snap_write_grids(path, &m->s, m->t, m->step, &at, gd, sc->ngrate, m->comm, e);
    for (int g = 0; g < sc->ngrate; g++) inlet_pond_free(&pd[g]);
    free(pd);
    free(gd);
    if (wrc != ISPH_OK) return ISPH_ERR;
    if (se->nsnap == se->capsnap) {
        se->capsnap = se->capsnap ? 2 * se->capsnap : 64;
        se->h5 = err_realloc(se->h5, (size_t)se->capsnap * sizeof *se->h5);
        se->times = err_realloc(se->times, (size_t)se->capsnap * sizeof *se->times);
        se->counts = err_realloc(se->counts, (size_t)se->capsnap * sizeof *se->counts);
    }
    se->h5[se->nsnap] = strdup(path);
    se->times[se->nsnap] = m->t;
    se->counts[se->nsnap] = d.n_fluid + d.n_buffer;
    se->nsnap++;
    int rc = ISPH_OK;
    if (m->rank == 0) {
        char xmf[RUN_FILE];
        snprintf(xmf, sizeof xmf, "%s/%s", dir, se->xmf);
        rc = snap_xdmf_write(xmf, (const char *const *)se->h5, se->times, se->counts, se->nsnap,
                             m->sc->dim, e);
    }
    return all_ok(rc, m->comm) ? ISPH_OK : (rc == ISPH_OK ? err_set(e, "XDMF write failed on rank 0") : rc);
}

/* Steady capture efficiency of every grate over [steady_from, t_end] (default: the second
 * half): E = captured volume / approach volume (inflow + rain at their prescribed rates)
 * over the window; its uncertainty from 4 batch means (rows are correlated, batches less
 * so): std / sqrt(4).
 * Written to inlet_summary.csv and printed. */
/* Volume the scene's inflows and rain deliver over [t0, t1] at their prescribed rates (m^3). */
static double prescribed_volume(const struct scene *sc, double t0, double t1)
{
    double v = 0;
    for (int i = 0; i < sc->ninflow; i++) {
        const struct scene_inflow *f = &sc->inflow[i];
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

static void write_inlet_summary(const struct series *se, const struct sim *m, const char *dir)
{
    const struct scene *sc = m->sc;
    if (!sc->ngrate || m->rank != 0) return;
    char path[RUN_FILE];
    snprintf(path, sizeof path, "%s/inlet_summary.csv", dir);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "inletsph: %s: cannot write: %s\n", path, strerror(errno));
        return;
    }
    fprintf(f, "# steady capture efficiency E = captured / (inflow + rain at their prescribed rates) over the window; "
               "err = std of 4 batch means / 2\n");
    fprintf(f, "grate,t_from_s,t_to_s,E,E_err,Q_captured_m3s,Q_approach_m3s,open_area_m2,open_ratio,blocked_fraction\n");
    for (int g = 0; g < sc->ngrate; g++) {
        const struct scene_grate *gr = &sc->grate[g];
        const double t1 = m->t, t0 = gr->steady_from > 0 && gr->steady_from < t1 ? gr->steady_from : 0.5 * t1;
        double cap = 0, bc[4] = {0}, ba[4];
        for (int r = 0; r < se->nwin; r++) {
            if (se->win_t[r] <= t0 + 1e-12) continue;
            int b = (int)(4 * (se->win_t[r] - t0) / (t1 - t0) - 1e-9);
            if (b < 0) b = 0;
            if (b > 3) b = 3;
            cap += se->win_cap[(size_t)r * sc->ngrate + g];
            bc[b] += se->win_cap[(size_t)r * sc->ngrate + g];
        }
        /* the approach volume from the prescribed rates, not the counts: the inflow enters
         * whole lattice layers at a time, which makes counted batches lumpy (the counts
         * deliver the rate exactly on average) */
        for (int k = 0; k < 4; k++) ba[k] = prescribed_volume(sc, t0 + k * (t1 - t0) / 4, t0 + (k + 1) * (t1 - t0) / 4);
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
               "(captured %.4g m3/s of %.4g m3/s approaching)\n", gr->name, E, err, t0, t1, cap / span, app / span);
    }
    fclose(f);
}

static void close_series(struct series *se)
{
    free(se->win_t);
    free(se->win_cap);
    csv_close(&se->csv, NULL);
    for (int i = 0; i < se->nsnap; i++) free(se->h5[i]);
    free(se->h5);
    free(se->times);
    free(se->counts);
    free(se->gauge_prev);
}

static void fmt_time(double s, char *buf, size_t n)
{
    if (!isfinite(s) || s < 0) {
        snprintf(buf, n, "?");
        return;
    }
    long t = (long)(s + 0.5);
    if (t >= 3600) snprintf(buf, n, "%ldh%02ldm", t / 3600, (t / 60) % 60);
    else snprintf(buf, n, "%ldm%02lds", t / 60, t % 60);
}

int run_render_snapshots(const struct scene *sc, const char *const *snaps, int nsnap,
                         const struct run_opts *o, MPI_Comm comm)
{
    int rank;
    MPI_Comm_rank(comm, &rank);
    struct err_msg e = {{0}};
    char dir[RUN_PATH];
    if (o->outdir) {
        snprintf(dir, sizeof dir, "%s", o->outdir);
    } else {
        const char *sl = strrchr(snaps[0], '/');
        if (sl) snprintf(dir, sizeof dir, "%.*s/render", (int)(sl - snaps[0]), snaps[0]);
        else snprintf(dir, sizeof dir, "render");
    }
    /* the solids come from the scene (snapshots hold particles only) */
    struct bnd_points bp;
    bnd_init(&bp, sc->dim);
    int rc = geom_sample_scene(sc, scene_bp_spacing(sc), &bp, &e);
    if (rc == ISPH_OK && rank == 0) rc = make_dirs(dir, &e);
    struct render_series rs;
    memset(&rs, 0, sizeof rs);
    if (all_ok(rc, comm)) rc = render_series_open(&rs, sc, sc->dx, &bp, dir, 0, comm, &e);
    else rc = ISPH_ERR;
    int opened = rc == ISPH_OK;
    struct part_store s;
    part_init(&s, sc->dim);
    for (int i = 0; i < nsnap && rc == ISPH_OK; i++) {
        double t = 0;
        rc = snap_read(snaps[i], &s, &t, NULL, comm, &e);
        if (rc == ISPH_OK && s.dim != sc->dim)
            rc = err_set(&e, "%s: a %d-D snapshot for a %d-D scene (%s)", snaps[i], s.dim, sc->dim, sc->file);
        if (!all_ok(rc, comm)) rc = ISPH_ERR;
        if (rc == ISPH_OK) rc = render_series_frame(&rs, &s, t, comm, &e);
    }
    if (rc != ISPH_OK && rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
    if (opened) {
        render_series_report(&rs, rank);
        render_series_close(&rs);
    }
    part_free(&s);
    bnd_free(&bp);
    return rc == ISPH_OK ? RUN_EXIT_OK : RUN_EXIT_INPUT;
}

int run_scene(const struct scene *sc, const struct run_opts *o, MPI_Comm comm)
{
    int rank;
    MPI_Comm_rank(comm, &rank);
    struct err_msg e = {{0}};
    char dir[RUN_PATH];
    if (o->outdir) snprintf(dir, sizeof dir, "%s", o->outdir);
    else snprintf(dir, sizeof dir, "out/%s", sc->name);

    static struct sim m;
    int rc = sim_setup(&m, sc, comm, &e);
    if (all_ok(rc, comm) && o->restart) rc = sim_restore(&m, o->restart, &e);
    if (!all_ok(rc, comm)) {
        if (rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
        sim_free(&m);
        return RUN_EXIT_INPUT;
    }
    if (o->restart && rank == 0)
        printf("inletsph: restarted from %s at t = %.9g s, step %ld\n", o->restart, m.t, m.step);
    struct sim_diag d;
    sim_diag(&m, &d);
    long nbp = m.n_bp_scene;
    unsigned long mem = (unsigned long)sim_memory(&m), memsum = 0;
    MPI_Reduce(&mem, &memsum, 1, MPI_UNSIGNED_LONG, MPI_SUM, 0, comm);
    char decomp[1024];
    sim_describe_decomp(&m, decomp, sizeof decomp);
    long repartitions = m.dec.repartitions;
    if (rank == 0) {
        printf("inletsph: scene '%s' (%s), %d-D, dx = %g m, h = %g m, c0 = %g m/s\n", sc->name,
               sc->file, sc->dim, m.dx, m.h, m.sp.c0);
        printf("  fluid particles %ld, inflow buffer %ld, boundary points %ld, neighbours/particle %.1f\n",
               d.n_fluid, d.n_buffer, nbp, nlist_mean(&m.nl));
        printf("  memory estimate %.1f MiB (%zu bytes per particle in the field list), %d rank(s)\n",
               memsum / 1048576.0, part_bytes_per_particle(), m.nranks);
        printf("  decomposition: %s\n", decomp);
        if (sc->nstreet || sc->ngrate) inlet_report(sc, stdout);
        fflush(stdout);
    }
    if (o->check) {
        sim_free(&m);
        return RUN_EXIT_OK;
    }
    rc = ISPH_OK;
    if (rank == 0) {
        rc = make_dirs(dir, &e);
        if (rc == ISPH_OK) {
            char p[RUN_FILE];
            snprintf(p, sizeof p, "%s/params.ini", dir);
            rc = scene_write_resolved(sc, p, &e);
            if (rc == ISPH_OK && sc->ngrate) {
                snprintf(p, sizeof p, "%s/inlet_geometry.csv", dir);
                rc = inlet_write_geometry(sc, p, &e);
            }
        }
    }
    if (!all_ok(rc, comm)) {
        if (rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
        sim_free(&m);
        return RUN_EXIT_INPUT;
    }
    struct series se;
    memset(&se, 0, sizeof se);
    rc = open_series(&se, &m, dir, rank == 0, o->restart != NULL, &e);
    if (all_ok(rc, comm) && !o->restart) rc = write_row(&se, &m, &d, &e);
    /* snapshots are numbered by step, so a restart adds files and overwrites none; its
     * XDMF index lists the snapshots of this run (snapshots_from_STEP.xmf) */
    char name[64];
    snprintf(name, sizeof name, "snap_%09ld.h5", m.step);
    if (o->restart) snprintf(se.xmf, sizeof se.xmf, "snapshots_from_%ld.xmf", m.step);
    else snprintf(se.xmf, sizeof se.xmf, "snapshots.xmf");
    if (all_ok(rc, comm) && !o->restart) rc = write_snapshot(&se, &m, dir, name, &e);
    if (!all_ok(rc, comm)) {
        if (rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
        close_series(&se);
        sim_free(&m);
        return RUN_EXIT_INPUT;
    }
    /* frames: only when asked (render.dt > 0), so a run without them pays nothing */
    struct render_series rs;
    memset(&rs, 0, sizeof rs);
    const int rendering = sc->render_dt > 0;
    /* the solids of the whole scene: a rank's own boundary points are only those near its
     * slabs (sampled again on rank 0, which draws) */
    struct bnd_points rbp;
    bnd_init(&rbp, sc->dim);
    double next_frame = INFINITY;
    if (rendering) {
        char fdir[RUN_FILE];
        snprintf(fdir, sizeof fdir, "%s/frames", dir);
        /* frame files are numbered by frame time, so a restart continues the numbering */
        long first = o->restart ? (long)floor(m.t / sc->render_dt + 1e-9) + 1 : 0;
        rc = rank == 0 ? geom_sample_scene(sc, scene_bp_spacing(sc), &rbp, &e) : ISPH_OK;
        if (all_ok(rc, comm)) rc = render_series_open(&rs, sc, m.dx, rank == 0 ? &rbp : NULL, fdir, first, comm, &e);
        if (rc == ISPH_OK && !o->restart) rc = render_series_frame(&rs, &m.s, m.t, comm, &e);
        if (rc != ISPH_OK) {
            if (rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
            render_series_close(&rs);
            bnd_free(&rbp);
            close_series(&se);
            sim_free(&m);
            return RUN_EXIT_INPUT;
        }
        next_frame = sc->render_dt * (floor(m.t / sc->render_dt + 1e-9) + 1);
    }
    const double t0 = wall_seconds();
    /* next output times after the current time (a restart continues the cadence) */
    double next_csv = sc->csv_dt > 0 ? sc->csv_dt * (floor(m.t / sc->csv_dt + 1e-9) + 1) : INFINITY;
    double next_snap = sc->snapshot_dt > 0 ? sc->snapshot_dt * (floor(m.t / sc->snapshot_dt + 1e-9) + 1) : INFINITY;
    double next_ckpt = sc->checkpoint_dt > 0 ? sc->checkpoint_dt * (floor(m.t / sc->checkpoint_dt + 1e-9) + 1) : INFINITY;
    char ckpt[RUN_FILE];
    snprintf(ckpt, sizeof ckpt, "%s/checkpoint.h5", dir);
    install_signals();
    int signalled = 0;
    double next_progress = t0 + sc->progress_dt;
    double psteps = 0.0; /* particle-steps on this rank */
    int status = RUN_EXIT_OK;
    while (m.t < sc->t_end) {
        psteps += (double)m.s.n;
        /* land exactly on the next output time and on t_end */
        m.t_stop = fmin(fmin(fmin(fmin(next_csv, next_snap), next_ckpt), next_frame), sc->t_end);
        if (sim_step(&m) != ISPH_OK) {
            status = RUN_EXIT_UNSTABLE;
            break;
        }
        const int last = m.t >= sc->t_end;
        if (m.t >= next_csv || last) {
            sim_diag(&m, &d);
            if (write_row(&se, &m, &d, &e) != ISPH_OK) status = RUN_EXIT_INPUT;
            while (next_csv <= m.t) next_csv += sc->csv_dt;
            /* only the root writes the CSV: agree before the collective snapshot */
            if (!all_ok(status == RUN_EXIT_OK ? ISPH_OK : ISPH_ERR, comm)) status = RUN_EXIT_INPUT;
        }
        if ((m.t >= next_snap || last) && status == RUN_EXIT_OK) {
            snprintf(name, sizeof name, "snap_%09ld.h5", m.step);
            if (write_snapshot(&se, &m, dir, name, &e) != ISPH_OK) status = RUN_EXIT_INPUT;
            while (next_snap <= m.t) next_snap += sc->snapshot_dt;
        }
        if (rendering && (m.t >= next_frame || last) && status == RUN_EXIT_OK) {
            if (render_series_frame(&rs, &m.s, m.t, comm, &e) != ISPH_OK) status = RUN_EXIT_INPUT;
            while (next_frame <= m.t) next_frame += sc->render_dt;
        }
        if (!all_ok(status == RUN_EXIT_OK ? ISPH_OK : ISPH_ERR, comm)) {
            if (rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
            status = RUN_EXIT_INPUT;
            break;
        }
        /* a signal on any rank stops all at the end of this step */
        int sig = stop_signal, anysig = 0;
        MPI_Allreduce(&sig, &anysig, 1, MPI_INT, MPI_MAX, comm);
        if (m.t >= next_ckpt || last || anysig) {
            if (sim_checkpoint(&m, ckpt, &e) != ISPH_OK) {
                if (rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
                status = RUN_EXIT_INPUT;
                break;
            }
            while (next_ckpt <= m.t) next_ckpt += sc->checkpoint_dt;
        }
        if (anysig) {
            if (rank == 0)
                printf("inletsph: stopped by signal %d at step %ld, t = %.9g s; checkpoint %s "
                       "(continue with --restart %s)\n", anysig, m.step, m.t, ckpt, ckpt);
            signalled = 1;
            break;
        }
        if (m.dec.repartitions != repartitions) { /* the same on every rank */
            repartitions = m.dec.repartitions;
            sim_describe_decomp(&m, decomp, sizeof decomp);
            if (!o->quiet && rank == 0) printf("step %7ld  rebalanced: %s\n", m.step, decomp);
        }
        const double now = wall_seconds();
        if (!o->quiet && rank == 0 && now >= next_progress) {
            char eta[32];
            fmt_time((now - t0) / m.t * (sc->t_end - m.t), eta, sizeof eta);
            printf("step %7ld  t = %.4f / %g s  dt = %.3g s  particles %zu  left ~%s\n", m.step,
                   m.t, sc->t_end, m.dt, m.s.n, eta);
            fflush(stdout);
            next_progress = now + sc->progress_dt;
        }
    }
    if (status == RUN_EXIT_UNSTABLE) {
        if (rank == 0) fprintf(stderr, "inletsph: %s\n", m.why);
        sim_diag(&m, &d);
        write_row(&se, &m, &d, &e);
        if (write_snapshot(&se, &m, dir, "snap_unstable.h5", &e) != ISPH_OK && rank == 0)
            fprintf(stderr, "inletsph: %s\n", e.text);
        else if (rank == 0)
            fprintf(stderr, "inletsph: final state written to %s/snap_unstable.h5\n", dir);
    }
    const double wall = wall_seconds() - t0;
    double ps_all = 0.0;
    MPI_Reduce(&psteps, &ps_all, 1, MPI_DOUBLE, MPI_SUM, 0, comm);
    sim_diag(&m, &d); /* collective: every rank */
    double cost[2] = {m.halo.t_halo, m.halo.t_migrate}, cmax[2];
    MPI_Reduce(cost, cmax, 2, MPI_DOUBLE, MPI_MAX, 0, comm);
    if (rank == 0 && m.nranks > 1 && wall > 0)
        printf("inletsph: parallel costs (slowest rank): halo exchange %.2f s (%.1f %%), migration %.2f s "
               "(%.1f %%), %ld repartitions\n",
               cmax[0], 100 * cmax[0] / wall, cmax[1], 100 * cmax[1] / wall, m.dec.repartitions);
    if (rank == 0 && status == RUN_EXIT_OK && !signalled) {
        printf("inletsph: done, %ld steps to t = %g s in %.1f s wall; %.3g particle-steps/s per core;"
               " mass balance %lld particles; output in %s\n",
               m.step, m.t, wall, wall > 0 ? ps_all / wall / m.nranks : 0.0, (long long)d.balance, dir);
    }
    if (status == RUN_EXIT_OK && !signalled) write_inlet_summary(&se, &m, dir);
    if (rendering) {
        render_series_report(&rs, rank);
        render_series_close(&rs);
    }
    bnd_free(&rbp);
    close_series(&se);
    sim_free(&m);
    return status;
}
