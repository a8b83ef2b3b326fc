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
#include "inlet_stats.h"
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
    int ncol = nb + 2 * sc->ngauge + inlet_stats_ncols(sc);
    const char **cols = err_calloc((size_t)ncol, sizeof *cols);
    const char **units = err_calloc((size_t)ncol, sizeof *units);
    char (*names)[INLET_STATS_NAME] = err_calloc((size_t)(2 * sc->ngauge + inlet_stats_ncols(sc) + 1), sizeof *names);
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
    if (rc == ISPH_OK && append && root) rc = inlet_stats_reload(&se->inl, m, path, se->gauge_prev, e);
    se->t_prev = m->t;
    inlet_stats_init(&se->inl, m);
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
    i += inlet_stats_row(&se->inl, m, d, dgv, span, v + i);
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
    if (status == RUN_EXIT_OK && !signalled) {
        char p[RUN_FILE];
        snprintf(p, sizeof p, "%s/inlet_summary.csv", dir);
        inlet_stats_write_summary(&se.inl, &m, p);
    }
    if (rendering) {
        render_series_report(&rs, rank);
        render_series_close(&rs);
    }
    bnd_free(&rbp);
    close_series(&se);
    sim_free(&m);
    return status;
}
