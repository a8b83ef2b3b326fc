/* run.c - a whole run around the time loop: output folder, resolved parameters, CSV
 * time series, HDF5 snapshots and XDMF, frames, checkpoints, progress line, stop on
 * instability.
 *
 * run_scene takes a run through these phases, each a function over one struct run. Every
 * rank makes the same collective calls in the same order; a failure on any rank is agreed
 * on (all_ok) before the next collective call, and its message is printed by rank 0.
 *
 * run_open
 *   0. run_check_cadences: an output interval no run can keep to is refused.
 *   1. run_open_sim: the simulation from the scene (sim_setup) and the scene as checkpoints
 *      store it (ckpt_scene_text); with --restart, the state of a checkpoint of this scene
 *      and the last row before it (sim_restore; another scene or a t_end not after the
 *      checkpoint is refused).
 *   2. run_print_setup: rank 0 prints the scene, the particle and boundary-point counts,
 *      the memory estimate, the decomposition and the streets and grates. --check ends
 *      the run here.
 *   3. run_write_setup: rank 0 creates the output folder and writes params.ini and, with
 *      grates, inlet_geometry.csv.
 *   4. run_open_series: series.csv (created, or appended to on a restart, whose first row
 *      measures from the checkpoint's last row), with probes probes.csv (created or
 *      appended to alike), and the XDMF index (snapshots.xmf; a restart's:
 *      snapshots_from_STEP.xmf). A new run writes their first rows and snap_STEP.h5.
 *   5. run_open_frames: with render.dt > 0, the frame series in frames/; a new run draws
 *      its first frame.
 * run_loop
 *   6. Each step (sim_step, shortened to land on the next output time and on t_end; the
 *      k-th time of an interval: struct cadence), then in this order:
 *      a. a row of series.csv (every output.csv_dt, and at t_end) and the interfaces'
 *         records so far (interface_NAME.h5), then a row of probes.csv (every
 *         output.probe_dt, and at t_end);
 *      b. snap_STEP.h5 and its XDMF index (every output.snapshot_dt, and at t_end);
 *      c. the frames (every render.dt, and at t_end);
 *      d. the interfaces' records, then checkpoint.h5 with the scene and the last row
 *         (every output.checkpoint_dt, at t_end, and after a SIGTERM, SIGUSR1 or SIGUSR2 on
 *         any rank, which then ends the loop);
 *      e. the rebalance line and the progress line (unless -q).
 *      An unstable step ends the loop at once; a failed output, after its step.
 * run_finish
 *   7. After an unstable step: its message, a last row and snap_unstable.h5. Then the
 *      parallel costs (more than one rank); after a run that reached t_end, the "done" line
 *      and (with grates) inlet_summary.csv; the frames' cost line.
 * run_close
 *   8. Releases what phases 1-5 opened, in reverse order (frames, solids, series,
 *      simulation), whichever phase the run ended in.
 */
#include "run.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "advice.h"
#include "csvlog.h"
#include "geometry.h"
#include "inlet.h"
#include "inlet_stats.h"
#include "path.h"
#include "probe.h"
#include "render.h"
#include "sim.h"
#include "snapshot.h"

#define RUN_PATH 1024
/* --check's cost measurement: about this many seconds of stepping (advice.h) */
#define RUN_CHECK_WALL 1.5
#define RUN_FILE (RUN_PATH + 64) /* a file inside the output folder */

/* mkdir -p; ISPH_ERR with a message naming the folder (shortened if long, so that the
 * reason stays in the message). */
static int make_dirs(const char *dir, struct err_msg *e)
{
    char p[RUN_PATH], sp[PATH_SHOWN];
    if (snprintf(p, sizeof p, "%s", dir) >= (int)sizeof p)
        return err_set(e, "%s: output folder path too long (%zu characters; at most %d)", path_shown(dir, sp),
                       strlen(dir), RUN_PATH - 1);
    for (char *c = p + 1;; c++) {
        if (*c == '/' || *c == '\0') {
            char keep = *c;
            *c = '\0';
            if (mkdir(p, 0777) != 0 && errno != EEXIST)
                return err_set(e, "%s: cannot create output folder: %s", path_shown(p, sp), strerror(errno));
            *c = keep;
            if (keep == '\0') break;
        }
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return err_set(e, "%s: not a folder", path_shown(dir, sp));
    return ISPH_OK;
}

/* SIGTERM / SIGUSR1 / SIGUSR2: finish the step, write a checkpoint, stop cleanly (mpirun
 * forwards SIGUSR1 and SIGUSR2 to the ranks, not SIGTERM: docs/running.md). */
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
    sigaction(SIGUSR2, &sa, NULL);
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

/* The outputs over time: series.csv, the snapshots and their XDMF index. */
struct series {
    struct csv_log csv;
    int ncol;
    double *gauge_prev; /* gauge volumes at the last row (m^3) */
    double t_prev;      /* time of the last row (s) */
    char **h5;          /* snapshot files so far */
    double *times;
    long *counts;
    int nsnap, capsnap;
    char xmf[64];           /* XDMF index file name in the output folder */
    struct inlet_stats inl; /* the inlet columns and the capture history (runs with grates) */
};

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

/* DIR/NAME.csv created with its header, or on a restart (restart = 1) appended to: nothing
 * written is lost; rows the run it continues wrote after this checkpoint move to their own
 * file, NAME_past_checkpoint_STEP.csv. */
static int csv_continue(struct csv_log *c, const struct sim *m, const char *dir, const char *name,
                        const char **cols, const char **units, int ncol, int root, int restart,
                        struct err_msg *e)
{
    char path[RUN_FILE], late[RUN_FILE];
    snprintf(path, sizeof path, "%s/%s.csv", dir, name);
    snprintf(late, sizeof late, "%s/%s_past_checkpoint_%ld.csv", dir, name, m->step);
    struct stat sb;
    long moved = 0;
    int rc = restart && stat(path, &sb) == 0 ? csv_open_append(c, path, ncol, root, m->t, late, &moved, e)
                                             : csv_open(c, path, cols, units, ncol, root, e);
    if (moved)
        printf("inletsph: %ld rows of %s were later than the checkpoint (t = %.9g s), moved to %s\n", moved,
               path, m->t, late);
    return rc;
}

/* series.csv and the state of its last row: from the state the run starts at, or with from
 * (a restart), from the last row of the run it continues. */
static int open_series(struct series *se, const struct sim *m, const char *dir, int root,
                       const struct ckpt_run *from, struct err_msg *e)
{
    static const char *base[] = {
        "time",         "step",        "dt",        "n_fluid",      "n_buffer",         "mass",
        "ekin",         "vmax",        "rho_min",   "rho_max",      "near_wall",        "clamped",
        "penetrations", "mass_inflow", "mass_rain", "mass_removed", "balance_particles"};
    static const char *bunit[] = {"s",     "1", "s", "1", "1",  "kg", "J",  "m/s", "kg/m3",
                                  "kg/m3", "1", "1", "1", "kg", "kg", "kg", "1"};
    const int nb = (int)(sizeof base / sizeof base[0]);
    const struct scene *sc = m->sc;
    int ncol = nb + 2 * sc->ngauge + inlet_stats_ncols(sc);
    const char **cols = err_calloc((size_t)ncol, sizeof *cols);
    const char **units = err_calloc((size_t)ncol, sizeof *units);
    char(*names)[INLET_STATS_NAME] =
        err_calloc((size_t)(2 * sc->ngauge + inlet_stats_ncols(sc) + 1), sizeof *names);
    for (int i = 0; i < nb; i++) {
        cols[i] = base[i];
        units[i] = bunit[i];
    }
    for (int q = 0; q < sc->ngauge; q++) {
        snprintf(names[2 * q], sizeof names[2 * q], "Q_%s", sc->gauge[q].name);
        snprintf(names[2 * q + 1], sizeof names[2 * q + 1], "V_%s", sc->gauge[q].name);
        cols[nb + 2 * q] = names[2 * q];
        units[nb + 2 * q] = "m3/s";
        cols[nb + 2 * q + 1] = names[2 * q + 1];
        units[nb + 2 * q + 1] = "m3";
    }
    inlet_stats_columns(sc, cols + nb + 2 * sc->ngauge, units + nb + 2 * sc->ngauge, names + 2 * sc->ngauge);
    const int append = from != NULL;
    int rc = csv_continue(&se->csv, m, dir, "series", cols, units, ncol, root, append, e);
    free(cols);
    free(units);
    free(names);
    se->ncol = ncol;
    se->gauge_prev = gauge_volumes(m);
    se->t_prev = m->t;
    inlet_stats_init(&se->inl, m);
    if (from) {
        /* the first row after a restart holds the flows since the last row written before
         * the checkpoint, over the time since that row, as the run it continues would have:
         * not everything since t = 0, nor only what passed since the checkpoint */
        memcpy(se->gauge_prev, from->row_gauge, (size_t)sc->ngauge * sizeof *se->gauge_prev);
        se->t_prev = from->row_time;
        se->inl.vin_prev = from->row_inflow;
        se->inl.vrain_prev = from->row_rain;
    }
    char path[RUN_FILE];
    snprintf(path, sizeof path, "%s/series.csv", dir);
    if (rc == ISPH_OK && append && root) rc = inlet_stats_reload(&se->inl, m, path, e);
    return rc;
}

/* probes.csv (scenes with probes): time, then every probe's columns (probe.h), created, or
 * continued on a restart as the series is. */
static int open_probes(struct csv_log *c, const struct sim *m, const char *dir, int root, int restart,
                       struct err_msg *e)
{
    const int ncol = 1 + probe_ncols(m->sc);
    const char **cols = err_calloc((size_t)ncol, sizeof *cols);
    const char **units = err_calloc((size_t)ncol, sizeof *units);
    char(*names)[PROBE_NAME] = err_calloc((size_t)ncol, sizeof *names);
    cols[0] = "time", units[0] = "s";
    probe_columns(m->sc, cols + 1, units + 1, names);
    const int rc = csv_continue(c, m, dir, "probes", cols, units, ncol, root, restart, e);
    free(cols);
    free(units);
    free(names);
    return rc;
}

/* One row of probes.csv: the time and every probe measured now (collective). */
static int write_probes(struct csv_log *c, const struct sim *m, struct err_msg *e)
{
    double *v = err_calloc((size_t)(1 + probe_ncols(m->sc)), sizeof *v);
    v[0] = m->t;
    probe_sample(m->sc, &m->s, m->comm, v + 1);
    const int rc = csv_row(c, v, e);
    free(v);
    return rc;
}

static int write_row(struct series *se, const struct sim *m, const struct sim_diag *d, struct err_msg *e)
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
    i += inlet_stats_row(&se->inl, m, d, dgv, span, v + i);
    free(dgv);
    se->t_prev = d->time;
    int rc = csv_row(&se->csv, v, e);
    free(v);
    free(gv);
    return rc;
}

static int write_snapshot(struct series *se, const struct sim *m, const char *dir, const char *name,
                          struct err_msg *e)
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
        inlet_pond_map(sc, g, &m->s, m->comm, &pd[g]);
        snprintf(gd[g].name, sizeof gd[g].name, "pond_%s", sc->grate[g].name);
        gd[g].nx = pd[g].nx, gd[g].ny = pd[g].ny;
        gd[g].x0 = pd[g].x0, gd[g].y0 = pd[g].y0, gd[g].cx = pd[g].cx, gd[g].cy = pd[g].cy;
        gd[g].v = pd[g].depth;
        gd[g].unit = "m";
        gd[g].desc = "ponding depth: height of the free surface above the grate top at the cell's "
                     "centre, where the kernel-interpolated colour of the fluid falls below 1/2";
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
        rc = snap_xdmf_write(xmf, (const char *const *)se->h5, se->times, se->counts, se->nsnap, m->sc->dim,
                             e);
    }
    return all_ok(rc, m->comm) ? ISPH_OK : (rc == ISPH_OK ? err_set(e, "XDMF write failed on rank 0") : rc);
}

static void close_series(struct series *se)
{
    inlet_stats_free(&se->inl);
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
    if (t >= 3600)
        snprintf(buf, n, "%ldh%02ldm", t / 3600, (t / 60) % 60);
    else
        snprintf(buf, n, "%ldm%02lds", t / 60, t % 60);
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
        if (sl)
            snprintf(dir, sizeof dir, "%.*s/render", (int)(sl - snaps[0]), snaps[0]);
        else
            snprintf(dir, sizeof dir, "render");
    }
    /* the solids come from the scene (snapshots hold particles only) */
    struct bnd_points bp;
    bnd_init(&bp, sc->dim);
    int rc = geom_sample_scene(sc, scene_bp_spacing(sc), &bp, &e);
    if (rc == ISPH_OK && rank == 0) rc = make_dirs(dir, &e);
    struct render_series rs;
    memset(&rs, 0, sizeof rs);
    if (all_ok(rc, comm))
        rc = render_series_open(&rs, sc, sc->dx, &bp, dir, 0, comm, &e);
    else
        rc = ISPH_ERR;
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

/* Outputs at most this many of each kind up to t_end: 10^7 rows make a 4 GB series.csv. */
#define RUN_MAX_OUTPUTS 10000000L

/* An output interval no run can keep to is bad input: one shorter than time.dt_min (the
 * shortest step; every output time is landed on, so each would take steps of its own), or
 * one that gives more than RUN_MAX_OUTPUTS outputs up to t_end. ISPH_ERR naming the key. */
static int run_check_cadences(const struct scene *sc, struct err_msg *e)
{
    const struct {
        const char *key, *what;
        double every;
    } c[] = {{"output.csv_dt", "rows", sc->csv_dt},
             {"output.snapshot_dt", "snapshots", sc->snapshot_dt},
             {"output.checkpoint_dt", "checkpoints", sc->checkpoint_dt},
             {"render.dt", "frames", sc->render_dt},
             {"output.probe_dt", "probe rows", sc->nprobe ? sc->probe_dt : 0.0}};
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        if (!(c[i].every > 0)) continue;
        if (c[i].every < sc->dt_min)
            return err_set(e,
                           "%s = %g s: shorter than time.dt_min = %g s, the shortest step (allowed: >= "
                           "time.dt_min, and at most %ld %s up to time.t_end)",
                           c[i].key, c[i].every, sc->dt_min, RUN_MAX_OUTPUTS, c[i].what);
        if (sc->t_end / c[i].every > (double)RUN_MAX_OUTPUTS)
            return err_set(e,
                           "%s = %g s: %.3g %s up to time.t_end = %g s (allowed: at most %ld, an interval "
                           ">= %g s)",
                           c[i].key, c[i].every, sc->t_end / c[i].every, c[i].what, sc->t_end,
                           RUN_MAX_OUTPUTS, sc->t_end / (double)RUN_MAX_OUTPUTS);
    }
    return ISPH_OK;
}

/* Output times over simulated time: the k-th of interval `every` is k x every in decimal,
 * rounded once to the nearest double (DBL_DIG significant digits, read back). That is the
 * number a scene file or -P gives for the same time: the third row at csv_dt = 0.05 is the
 * double of 0.15, not 0.05 + 0.05 + 0.05 = 0.15000000000000002, so a run with t_end = 0.15
 * ends on that row, and a restart, which finds k from its own time, lands on the times the
 * run it continues lands on. Every output (rows, snapshots, checkpoints, frames) uses this
 * one rule, in a running job and in a restart alike. */
struct cadence {
    double every; /* interval (s); <= 0: never */
    long k;       /* the next output is the k-th */
    double next;  /* its time (s); INFINITY: never */
};

static double cadence_time(double every, long k)
{
    char b[48];
    snprintf(b, sizeof b, "%.*g", DBL_DIG, (double)k * every);
    return strtod(b, NULL);
}

/* The next output after time t (s): the first k >= 1 whose time is later than t. */
static void cadence_pass(struct cadence *c, double t)
{
    if (!(c->every > 0)) {
        c->k = 0;
        c->next = INFINITY;
        return;
    }
    long k = t > 0 ? (long)floor(t / c->every) : 0; /* within one of the answer */
    while (k > 0 && cadence_time(c->every, k) > t) k--;
    while (cadence_time(c->every, k + 1) <= t) k++;
    c->k = k + 1;
    c->next = cadence_time(c->every, c->k);
}

static void cadence_start(struct cadence *c, double every, double t)
{
    c->every = every;
    cadence_pass(c, t);
}

/* The state of one run, from run_open to run_close. */
struct run {
    const struct scene *sc;
    const struct run_opts *o;
    MPI_Comm comm;
    int rank;
    struct err_msg e;
    char dir[RUN_PATH]; /* output folder */
    struct sim *m;
    struct sim_diag d; /* the last diagnostics taken */
    char decomp[1024]; /* the decomposition, as last described */
    long repartitions; /* repartitions described so far */
    /* what run_close releases (each flag set when its part is opened) */
    int have_sim, have_series, have_solids, have_frames, have_probes;
    struct series se;
    struct csv_log probes;   /* probes.csv: only with probes */
    struct bnd_points rbp;   /* the solids of the whole scene, for the frames */
    struct render_series rs; /* frames: only with render.dt > 0 */
    char *scene;             /* the scene as checkpoints store it (ckpt_scene_text) */
    struct ckpt_run from;    /* with --restart: the last row before the checkpoint */
    /* the loop */
    double t0;                                    /* wall clock at its start (s) */
    struct cadence csv, snap, ckpt, frame, probe; /* rows, snapshots, checkpoints, frames, probe rows */
    double next_progress;                         /* wall clock of the next progress line (s) */
    double psteps;                                /* particle-steps on this rank */
    char ckpt_path[RUN_FILE];                     /* checkpoint file */
    int signalled; /* 1: stopped by SIGTERM / SIGUSR1 / SIGUSR2 after a checkpoint */
};

/* The message of a failed phase (rank 0); returns RUN_EXIT_INPUT. */
static int run_fail(const struct run *r)
{
    if (r->rank == 0) fprintf(stderr, "inletsph: %s\n", r->e.text);
    return RUN_EXIT_INPUT;
}

/* Phase 1: the simulation from the scene or, with --restart, from a checkpoint. */
static int run_open_sim(struct run *r)
{
    r->have_sim = 1; /* sim_free also releases what a failed set-up leaves */
    int rc = sim_setup(r->m, r->sc, r->comm, &r->e);
    /* what checkpoints store, and a restart compares with its checkpoint's */
    if (all_ok(rc, r->comm) && !(r->o->check && !r->o->restart)) {
        r->scene = ckpt_scene_text(r->sc, r->comm, &r->e);
        if (!r->scene) rc = ISPH_ERR;
    }
    r->from.scene = r->scene;
    r->from.row_gauge = err_calloc((size_t)r->sc->ngauge + 1, sizeof *r->from.row_gauge);
    if (all_ok(rc, r->comm) && r->o->restart) rc = sim_restore(r->m, &r->from, r->o->restart, &r->e);
    /* the interfaces' records up to the checkpoint, from the run folder */
    if (all_ok(rc, r->comm) && r->o->restart)
        rc = iface_rec_resume(&r->m->rec, r->sc, r->dir, r->m->step, r->comm, &r->e);
    return all_ok(rc, r->comm) ? ISPH_OK : ISPH_ERR;
}

/* Phase 2: what is about to run, on stdout (rank 0; collective). */
static void run_print_setup(struct run *r)
{
    const struct scene *sc = r->sc;
    const struct sim *m = r->m;
    if (r->o->restart && r->rank == 0)
        printf("inletsph: restarted from %s at t = %.9g s, step %ld\n", r->o->restart, m->t, m->step);
    sim_diag(m, &r->d);
    long nbp = m->n_bp_scene;
    unsigned long mem = (unsigned long)sim_memory(m), memsum = 0;
    MPI_Reduce(&mem, &memsum, 1, MPI_UNSIGNED_LONG, MPI_SUM, 0, r->comm);
    sim_describe_decomp(m, r->decomp, sizeof r->decomp);
    r->repartitions = m->dec.repartitions;
    if (r->rank == 0) {
        printf("inletsph: scene '%s' (%s), %d-D, dx = %g m, h = %g m, c0 = %g m/s\n", sc->name, sc->file,
               sc->dim, m->dx, m->h, m->sp.c0);
        printf("  fluid particles %ld, inflow buffer %ld, boundary points %ld, neighbours/particle %.1f\n",
               r->d.n_fluid, r->d.n_buffer, nbp, nlist_mean(&m->nl));
        printf("  memory estimate %.1f MiB (%zu bytes per particle in the field list), %d rank(s)\n",
               memsum / 1048576.0, part_bytes_per_particle(), m->nranks);
        printf("  decomposition: %s\n", r->decomp);
        if (sc->nstreet || sc->ngrate) inlet_report(sc, stdout);
        for (int i = 0; i < sc->ninflow; i++)
            if (m->src.inflow[i].replay)
                iface_replay_report(m->src.inflow[i].replay, sc, &sc->inflow[i], stdout);
        if (r->o->check) {
            advice_physics(sc, stdout);
            advice_chart(sc, m->sp.c0, stdout);
        }
        fflush(stdout);
    }
}

/* Phase 3: the output folder, params.ini and (with grates) inlet_geometry.csv; rank 0
 * writes, the others return ISPH_OK. */
static int run_write_setup(struct run *r)
{
    if (r->rank != 0) return ISPH_OK;
    /* the folder as given: r->dir holds at most RUN_PATH - 1 characters of it */
    int rc = make_dirs(r->o->outdir ? r->o->outdir : r->dir, &r->e);
    if (rc != ISPH_OK) return rc;
    char p[RUN_FILE];
    snprintf(p, sizeof p, "%s/params.ini", r->dir);
    rc = scene_write_resolved(r->sc, p, &r->e);
    if (rc == ISPH_OK && r->sc->ngrate) {
        snprintf(p, sizeof p, "%s/inlet_geometry.csv", r->dir);
        rc = inlet_write_geometry(r->sc, p, &r->e);
    }
    return rc;
}

/* Phase 4: series.csv, probes.csv (with probes) and the XDMF index; a new run (not a
 * restart) writes their first rows and its first snapshot. */
static int run_open_series(struct run *r)
{
    const struct sim *m = r->m;
    const int restart = r->o->restart != NULL;
    r->have_series = 1; /* close_series also releases a series opened in part */
    int rc = open_series(&r->se, m, r->dir, r->rank == 0, restart ? &r->from : NULL, &r->e);
    if (all_ok(rc, r->comm) && !restart) rc = write_row(&r->se, m, &r->d, &r->e);
    if (all_ok(rc, r->comm) && m->sc->nprobe) {
        r->have_probes = 1;
        rc = open_probes(&r->probes, m, r->dir, r->rank == 0, restart, &r->e);
        if (all_ok(rc, r->comm) && !restart) rc = write_probes(&r->probes, m, &r->e);
    }
    /* snapshots are numbered by step, so a restart adds files and overwrites none; its
     * XDMF index lists the snapshots of this run (snapshots_from_STEP.xmf) */
    char name[64];
    snprintf(name, sizeof name, "snap_%09ld.h5", m->step);
    if (restart)
        snprintf(r->se.xmf, sizeof r->se.xmf, "snapshots_from_%ld.xmf", m->step);
    else
        snprintf(r->se.xmf, sizeof r->se.xmf, "snapshots.xmf");
    if (all_ok(rc, r->comm) && !restart) rc = write_snapshot(&r->se, m, r->dir, name, &r->e);
    if (all_ok(rc, r->comm) && !restart)
        rc = iface_rec_flush(&r->m->rec, m->sc, r->dir, m->t, m->step, r->comm, &r->e);
    return all_ok(rc, r->comm) ? ISPH_OK : ISPH_ERR;
}

/* Phase 5: frames, only when asked (render.dt > 0), so a run without them pays nothing;
 * a new run draws its first frame. */
static int run_open_frames(struct run *r)
{
    const struct scene *sc = r->sc;
    const struct sim *m = r->m;
    /* the solids of the whole scene: a rank's own boundary points are only those near its
     * slabs (sampled again on rank 0, which draws) */
    bnd_init(&r->rbp, sc->dim);
    r->have_solids = 1;
    if (!(sc->render_dt > 0)) return ISPH_OK;
    r->have_frames = 1;
    char fdir[RUN_FILE];
    snprintf(fdir, sizeof fdir, "%s/frames", r->dir);
    /* frame files are numbered by frame time (k of the frame cadence), so a restart
     * continues the numbering */
    struct cadence fc;
    cadence_start(&fc, sc->render_dt, m->t);
    const long first = r->o->restart ? fc.k : 0;
    int rc = r->rank == 0 ? geom_sample_scene(sc, scene_bp_spacing(sc), &r->rbp, &r->e) : ISPH_OK;
    if (all_ok(rc, r->comm))
        rc =
            render_series_open(&r->rs, sc, m->dx, r->rank == 0 ? &r->rbp : NULL, fdir, first, r->comm, &r->e);
    else
        rc = ISPH_ERR; /* every rank, or the others would wait in the first frame's gather */
    if (rc == ISPH_OK && !r->o->restart) rc = render_series_frame(&r->rs, &m->s, m->t, r->comm, &r->e);
    return rc;
}

/* Phases 1-5. RUN_EXIT_OK or RUN_EXIT_INPUT (message on rank 0); --check stops after
 * phase 2. */
static int run_open(struct run *r)
{
    if (run_check_cadences(r->sc, &r->e) != ISPH_OK) return run_fail(r); /* the same on every rank */
    if (run_open_sim(r) != ISPH_OK) return run_fail(r);
    run_print_setup(r);
    if (r->o->check) return RUN_EXIT_OK;
    if (!all_ok(run_write_setup(r), r->comm)) return run_fail(r);
    if (run_open_series(r) != ISPH_OK) return run_fail(r);
    if (run_open_frames(r) != ISPH_OK) return run_fail(r);
    return RUN_EXIT_OK;
}

/* The clock, the output cadence and the signal handlers of the loop. */
static void run_loop_start(struct run *r)
{
    const struct scene *sc = r->sc;
    const double t = r->m->t;
    r->t0 = wall_seconds();
    /* the next output times after the current time (a restart continues the cadence) */
    cadence_start(&r->csv, sc->csv_dt, t);
    cadence_start(&r->snap, sc->snapshot_dt, t);
    cadence_start(&r->ckpt, sc->checkpoint_dt, t);
    cadence_start(&r->frame, r->have_frames ? sc->render_dt : 0.0, t);
    cadence_start(&r->probe, r->have_probes ? sc->probe_dt : 0.0, t);
    snprintf(r->ckpt_path, sizeof r->ckpt_path, "%s/checkpoint.h5", r->dir);
    install_signals();
    r->signalled = 0;
    r->next_progress = r->t0 + sc->progress_dt;
    r->psteps = 0.0;
}

/* Phase 6 a-c: the row, the snapshot and the frame due after this step, in that order.
 * ISPH_OK, or ISPH_ERR on the ranks that saw a failure (message in r->e). */
static int run_step_outputs(struct run *r, int last)
{
    const struct sim *m = r->m;
    int rc = ISPH_OK;
    if (m->t >= r->csv.next || last) {
        sim_diag(m, &r->d);
        if (write_row(&r->se, m, &r->d, &r->e) != ISPH_OK) rc = ISPH_ERR;
        cadence_pass(&r->csv, m->t);
        /* only the root writes the CSV: agree before the collective snapshot */
        if (!all_ok(rc, r->comm)) rc = ISPH_ERR;
        if (rc == ISPH_OK) rc = iface_rec_flush(&r->m->rec, m->sc, r->dir, m->t, m->step, r->comm, &r->e);
    }
    if (r->have_probes && (m->t >= r->probe.next || last) && rc == ISPH_OK) {
        if (write_probes(&r->probes, m, &r->e) != ISPH_OK) rc = ISPH_ERR;
        cadence_pass(&r->probe, m->t);
        if (!all_ok(rc, r->comm)) rc = ISPH_ERR;
    }
    if ((m->t >= r->snap.next || last) && rc == ISPH_OK) {
        char name[64];
        snprintf(name, sizeof name, "snap_%09ld.h5", m->step);
        if (write_snapshot(&r->se, m, r->dir, name, &r->e) != ISPH_OK) rc = ISPH_ERR;
        cadence_pass(&r->snap, m->t);
    }
    if (r->have_frames && (m->t >= r->frame.next || last) && rc == ISPH_OK) {
        if (render_series_frame(&r->rs, &m->s, m->t, r->comm, &r->e) != ISPH_OK) rc = ISPH_ERR;
        cadence_pass(&r->frame, m->t);
    }
    return rc;
}

/* Phase 6 e: the rebalance line and the progress line (rank 0, unless quiet). */
static void run_step_report(struct run *r)
{
    const struct scene *sc = r->sc;
    const struct sim *m = r->m;
    if (m->dec.repartitions != r->repartitions) { /* the same on every rank */
        r->repartitions = m->dec.repartitions;
        sim_describe_decomp(m, r->decomp, sizeof r->decomp);
        if (!r->o->quiet && r->rank == 0) printf("step %7ld  rebalanced: %s\n", m->step, r->decomp);
    }
    const double now = wall_seconds();
    if (!r->o->quiet && r->rank == 0 && now >= r->next_progress) {
        char eta[32];
        fmt_time((now - r->t0) / m->t * (sc->t_end - m->t), eta, sizeof eta);
        printf("step %7ld  t = %.4f / %g s  dt = %.3g s  particles %zu  left ~%s\n", m->step, m->t, sc->t_end,
               m->dt, m->s.n, eta);
        fflush(stdout);
        r->next_progress = now + sc->progress_dt;
    }
}

/* Phase 6: step to t_end. RUN_EXIT_OK (at t_end, or stopped by a signal: r->signalled),
 * RUN_EXIT_UNSTABLE, or RUN_EXIT_INPUT (an output failed; message on rank 0). */
static int run_loop(struct run *r)
{
    const struct scene *sc = r->sc;
    struct sim *m = r->m;
    run_loop_start(r);
    while (m->t < sc->t_end) {
        r->psteps += (double)m->s.n;
        /* land exactly on the next output time and on t_end */
        m->t_stop = fmin(
            fmin(fmin(fmin(fmin(r->csv.next, r->snap.next), r->ckpt.next), r->frame.next), r->probe.next),
            sc->t_end);
        if (sim_step(m) != ISPH_OK) return RUN_EXIT_UNSTABLE;
        const int last = m->t >= sc->t_end;
        if (!all_ok(run_step_outputs(r, last), r->comm)) return run_fail(r);
        /* a signal on any rank stops all at the end of this step */
        int sig = stop_signal, anysig = 0;
        MPI_Allreduce(&sig, &anysig, 1, MPI_INT, MPI_MAX, r->comm);
        if (m->t >= r->ckpt.next || last || anysig) {
            /* with the last row, from which a restart's first row measures its flows */
            const struct ckpt_run cr = {r->scene, r->se.t_prev, r->se.inl.vin_prev, r->se.inl.vrain_prev,
                                        r->se.gauge_prev};
            /* the interfaces' records up to here first: a restart from this checkpoint finds them */
            if (iface_rec_flush(&m->rec, sc, r->dir, m->t, m->step, r->comm, &r->e) != ISPH_OK)
                return run_fail(r);
            if (sim_checkpoint(m, &cr, r->ckpt_path, &r->e) != ISPH_OK) return run_fail(r);
            cadence_pass(&r->ckpt, m->t);
        }
        if (anysig) {
            if (r->rank == 0)
                printf("inletsph: stopped by signal %d at step %ld, t = %.9g s; checkpoint %s "
                       "(continue with --restart %s)\n",
                       anysig, m->step, m->t, r->ckpt_path, r->ckpt_path);
            r->signalled = 1;
            return RUN_EXIT_OK;
        }
        run_step_report(r);
    }
    return RUN_EXIT_OK;
}

/* Phase 7, after an unstable step: the last state, as a row and snap_unstable.h5. */
static void run_write_unstable(struct run *r)
{
    const struct sim *m = r->m;
    if (r->rank == 0) fprintf(stderr, "inletsph: %s\n", m->why);
    sim_diag(m, &r->d);
    write_row(&r->se, m, &r->d, &r->e);
    if (write_snapshot(&r->se, m, r->dir, "snap_unstable.h5", &r->e) != ISPH_OK && r->rank == 0)
        fprintf(stderr, "inletsph: %s\n", r->e.text);
    else if (r->rank == 0)
        fprintf(stderr, "inletsph: final state written to %s/snap_unstable.h5\n", r->dir);
}

/* Phase 7: after the loop ended with status (collective). */
static void run_finish(struct run *r, int status)
{
    const struct sim *m = r->m;
    if (status == RUN_EXIT_UNSTABLE) run_write_unstable(r);
    const double wall = wall_seconds() - r->t0;
    double ps_all = 0.0;
    MPI_Reduce(&r->psteps, &ps_all, 1, MPI_DOUBLE, MPI_SUM, 0, r->comm);
    sim_diag(m, &r->d); /* collective: every rank */
    double cost[2] = {m->halo.t_halo, m->halo.t_migrate}, cmax[2];
    MPI_Reduce(cost, cmax, 2, MPI_DOUBLE, MPI_MAX, 0, r->comm);
    if (r->rank == 0 && m->nranks > 1 && wall > 0)
        printf("inletsph: parallel costs (slowest rank): halo exchange %.2f s (%.1f %%), migration %.2f s "
               "(%.1f %%), %ld repartitions\n",
               cmax[0], 100 * cmax[0] / wall, cmax[1], 100 * cmax[1] / wall, m->dec.repartitions);
    if (status == RUN_EXIT_OK && !r->signalled) {
        if (r->rank == 0)
            printf("inletsph: done, %ld steps to t = %g s in %.1f s wall; %.3g particle-steps/s per core;"
                   " mass balance %lld particles; output in %s\n",
                   m->step, m->t, wall, wall > 0 ? ps_all / wall / m->nranks : 0.0, (long long)r->d.balance,
                   r->dir);
        char p[RUN_FILE];
        snprintf(p, sizeof p, "%s/inlet_summary.csv", r->dir);
        inlet_stats_write_summary(&r->se.inl, m, p);
    }
    if (r->have_frames) render_series_report(&r->rs, r->rank);
}

/* Phase 8: release what was opened, in reverse order, whichever phase the run ended in. */
static void run_close(struct run *r)
{
    if (r->have_frames) render_series_close(&r->rs);
    if (r->have_solids) bnd_free(&r->rbp);
    if (r->have_probes) csv_close(&r->probes, NULL);
    if (r->have_series) close_series(&r->se);
    if (r->have_sim) sim_free(r->m);
    free(r->from.row_gauge);
    free(r->scene);
}

int run_scene(const struct scene *sc, const struct run_opts *o, MPI_Comm comm)
{
    static struct sim m;
    struct run r;
    memset(&r, 0, sizeof r);
    r.sc = sc, r.o = o, r.comm = comm, r.m = &m;
    MPI_Comm_rank(comm, &r.rank);
    if (o->outdir)
        snprintf(r.dir, sizeof r.dir, "%s", o->outdir);
    else
        snprintf(r.dir, sizeof r.dir, "out/%s", sc->name);
    int status = run_open(&r);
    if (status == RUN_EXIT_OK && o->check) { /* last: the measurement advances the sim */
        struct advice_cost c;
        advice_measure(&m, sc, RUN_CHECK_WALL, &c);
        if (r.rank == 0) advice_cost_print(sc, &c, stdout);
    }
    if (status == RUN_EXIT_OK && !o->check) {
        status = run_loop(&r);
        run_finish(&r, status);
    }
    run_close(&r);
    return status;
}
