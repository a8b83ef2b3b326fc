/* interface.c - the interface recorder of one-way nesting and its file (see interface.h).
 *
 * Recording, each step (iface_rec_step, called after the drift, before the periodic wrap):
 * a fluid particle whose coordinate along the interface's axis passed the plane (forward,
 * in the recorded direction: before behind the plane, after on or past it, as a gauge
 * counts; backward: before on or past it, after behind it) with its crossing point inside
 * the rectangle is kept with the step, the crossing time and point (linear between the old
 * and the new position), its new velocity, density, mass, id and direction, on the rank
 * that owns it.
 * Flushing, at every row of series.csv, before every checkpoint and at the end
 * (iface_rec_flush, collective):
 *  1. every rank's new crossings are gathered to rank 0 (MPI_Gatherv of whole records);
 *  2. rank 0 sorts all crossings by time, then id, then step: the file is the same on any
 *     number of ranks, the trajectory being the same;
 *  3. the file is written through snap_write_grids (no particles, one column per grid),
 *     to PATH.tmp renamed into place, so a killed run keeps the record of its last flush.
 * A restart reads the file back on rank 0 and keeps the crossings up to the checkpoint's
 * step (iface_rec_resume); the run then records what the uninterrupted run recorded.
 *
 * The file: a snapshot file (format "inletsph snapshot") of no particles with root
 * attributes time and step (the record is complete up to them), interface_version (2),
 * axis, sign, lo_x..hi_z (the rectangle, m), dx (m), rho0 (kg/m3), interval (s) and
 * n_records, and the datasets /grids/<column> of shape (n_records, 1), float64: step, t
 * (s), x, y, z (m), vx, vy, vz (m/s), rho (kg/m3), mass (kg), id (exact up to 2^53),
 * backward (1: crossed against the direction, 0: in it). A file of interface_version 1 has
 * no backward column and holds forward crossings only; it is read as such. */
#include "interface.h"

#include <hdf5.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "h5util.h"
#include "path.h"
#include "snapshot.h"

#define IFACE_VERSION 2
#define IFACE_NCOL 12
#define IFACE_NCOL_V1 11 /* the columns of a file of interface_version 1: no backward */
static const char *const COL_NAME[IFACE_NCOL] = {"step", "t",  "x",   "y",    "z",  "vx",
                                                 "vy",   "vz", "rho", "mass", "id", "backward"};
static const char *const COL_UNIT[IFACE_NCOL] = {"1",   "s",   "m",      "m",  "m", "m/s",
                                                 "m/s", "m/s", "kg/m^3", "kg", "1", "1"};
static const char *const COL_DESC[IFACE_NCOL] = {
    "step that moved the particle across",
    "crossing time",
    "crossing point x",
    "crossing point y",
    "crossing point z",
    "velocity x",
    "velocity y",
    "velocity z",
    "density",
    "mass",
    "global particle id",
    "1: crossed against the interface's direction, 0: in it",
};

/* ---------------------------------------------------------------- records */

static void list_add(struct iface_list *l, const struct iface_cross *c)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 256;
        l->r = err_realloc(l->r, l->cap * sizeof *l->r);
    }
    l->r[l->n++] = *c;
}

static int cmp_cross(const void *pa, const void *pb)
{
    const struct iface_cross *a = pa, *b = pb;
    if (a->t != b->t) return a->t < b->t ? -1 : 1;
    if (a->id != b->id) return a->id < b->id ? -1 : 1;
    return (a->step > b->step) - (a->step < b->step);
}

void iface_rec_init(struct iface_recorder *rc, const struct scene *sc)
{
    rc->n = sc->ninterface;
    rc->list = err_calloc((size_t)rc->n + 1, sizeof *rc->list);
}

void iface_rec_free(struct iface_recorder *rc)
{
    for (int q = 0; q < rc->n; q++) free(rc->list[q].r);
    free(rc->list);
    memset(rc, 0, sizeof *rc);
}

void iface_rec_step(struct iface_recorder *rc, const struct scene *sc, const struct part_store *s,
                    const double *old_pos, double t, double dt, long step)
{
    for (int q = 0; q < rc->n; q++) {
        const struct scene_interface *f = &sc->interface[q];
        const int k = f->axis;
        const double at = f->lo[k];
        for (size_t a = 0; a < s->n; a++) {
            if (s->type[a] != PT_FLUID) continue;
            const double *x0 = old_pos + 3 * a, *x1 = s->pos + 3 * a;
            const double d0 = f->sign * (x0[k] - at), d1 = f->sign * (x1[k] - at);
            const int fwd = d0 < 0.0 && d1 >= 0.0, back = d0 >= 0.0 && d1 < 0.0;
            if (!fwd && !back) continue;
            const double frac = -d0 / (d1 - d0);
            struct iface_cross c = {.step = step, .id = s->id[a], .backward = back, .t = t + frac * dt};
            int inside = 1;
            for (int j = 0; j < 3; j++) {
                c.x[j] = j == k ? at : x0[j] + frac * (x1[j] - x0[j]);
                if (j != k && j < sc->dim && (c.x[j] < f->lo[j] || c.x[j] > f->hi[j])) inside = 0;
                c.v[j] = s->vel[3 * a + j];
            }
            if (!inside) continue;
            c.rho = s->rho[a];
            c.mass = s->mass[a];
            list_add(&rc->list[q], &c);
        }
    }
}

/* Step 1-2: the crossings of every rank appended to rank 0's list, sorted. */
static void gather_list(struct iface_list *l, int rank, int nranks, MPI_Comm comm)
{
    const int bytes = (int)(l->n * sizeof *l->r);
    int *cnt = err_calloc((size_t)nranks, sizeof *cnt), *dis = err_calloc((size_t)nranks, sizeof *dis);
    err_mpi(MPI_Gather(&bytes, 1, MPI_INT, cnt, 1, MPI_INT, 0, comm));
    size_t total = 0;
    for (int p = 0; p < nranks; p++) {
        dis[p] = (int)total;
        total += (size_t)cnt[p];
    }
    char *buf = rank == 0 ? err_malloc(total + 1) : NULL;
    err_mpi(MPI_Gatherv(l->r, bytes, MPI_BYTE, buf, cnt, dis, MPI_BYTE, 0, comm));
    if (rank == 0) {
        /* rank 0's own crossings are in the list already: add the others' */
        for (int p = 1; p < nranks; p++)
            for (int i = 0; i < cnt[p] / (int)sizeof *l->r; i++)
                list_add(l, (const struct iface_cross *)(buf + dis[p]) + i);
        if (l->n > 1) qsort(l->r, l->n, sizeof *l->r, cmp_cross); /* l->r is NULL while empty */
    } else
        l->n = 0;
    free(buf);
    free(cnt);
    free(dis);
}

/* The root attributes of interface q's file. */
static int file_attrs(const struct scene *sc, int q, size_t n, struct snap_attrs *a, struct err_msg *e)
{
    const struct scene_interface *f = &sc->interface[q];
    static const char *const LO[3] = {"lo_x", "lo_y", "lo_z"}, *const HI[3] = {"hi_x", "hi_y", "hi_z"};
    snap_attrs_init(a);
    int rc = snap_attrs_set(a, "interface_version", IFACE_VERSION, "1", e);
    rc |= snap_attrs_set(a, "axis", f->axis, "1", e);
    rc |= snap_attrs_set(a, "sign", f->sign, "1", e);
    for (int k = 0; k < 3; k++) {
        rc |= snap_attrs_set(a, LO[k], f->lo[k], "m", e);
        rc |= snap_attrs_set(a, HI[k], f->hi[k], "m", e);
    }
    rc |= snap_attrs_set(a, "dx", sc->dx, "m", e);
    rc |= snap_attrs_set(a, "rho0", sc->rho0, "kg/m3", e);
    rc |= snap_attrs_set(a, "interval", f->interval, "s", e);
    rc |= snap_attrs_set(a, "n_records", (double)n, "1", e);
    return rc ? ISPH_ERR : ISPH_OK;
}

/* The value of column c of crossing r. */
static double col_value(const struct iface_cross *r, int c)
{
    switch (c) {
    case 0:
        return (double)r->step;
    case 1:
        return r->t;
    case 8:
        return r->rho;
    case 9:
        return r->mass;
    case 10:
        return (double)r->id;
    case 11:
        return (double)r->backward;
    default:
        return c < 5 ? r->x[c - 2] : r->v[c - 5];
    }
}

static void col_set(struct iface_cross *r, int c, double v)
{
    switch (c) {
    case 0:
        r->step = (int64_t)v;
        break;
    case 1:
        r->t = v;
        break;
    case 8:
        r->rho = v;
        break;
    case 9:
        r->mass = v;
        break;
    case 10:
        r->id = (int64_t)v;
        break;
    case 11:
        r->backward = v != 0.0;
        break;
    default:
        if (c < 5)
            r->x[c - 2] = v;
        else
            r->v[c - 5] = v;
    }
}

static void file_path(const char *dir, const struct scene_interface *f, char *out, size_t n)
{
    snprintf(out, n, "%s/interface_%s.h5", dir, f->name);
}

int iface_rec_flush(struct iface_recorder *rc, const struct scene *sc, const char *dir, double t, long step,
                    MPI_Comm comm, struct err_msg *e)
{
    int rank, nranks;
    err_mpi(MPI_Comm_rank(comm, &rank));
    err_mpi(MPI_Comm_size(comm, &nranks));
    for (int q = 0; q < rc->n; q++) {
        struct iface_list *l = &rc->list[q];
        gather_list(l, rank, nranks, comm);
        long long n = (long long)l->n;
        err_mpi(MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, comm)); /* the grids' shape, on every rank */
        /* step 3: the columns as grids of one column each (rank 0 writes them) */
        double *col = err_malloc((size_t)(IFACE_NCOL * n + 1) * sizeof *col);
        struct snap_grid g[IFACE_NCOL];
        memset(g, 0, sizeof g);
        for (int c = 0; c < IFACE_NCOL; c++) {
            for (long long i = 0; rank == 0 && i < n; i++) col[c * n + i] = col_value(&l->r[i], c);
            snprintf(g[c].name, sizeof g[c].name, "%s", COL_NAME[c]);
            g[c].nx = 1, g[c].ny = (int)n, g[c].cx = g[c].cy = 1.0;
            g[c].v = col + c * n;
            g[c].unit = COL_UNIT[c];
            g[c].desc = COL_DESC[c];
        }
        struct snap_attrs a;
        struct part_store none;
        part_init(&none, sc->dim);
        char path[2048];
        file_path(dir, &sc->interface[q], path, sizeof path);
        int r = file_attrs(sc, q, (size_t)n, &a, e);
        if (r == ISPH_OK) r = snap_write_grids(path, &none, t, step, &a, g, IFACE_NCOL, comm, e);
        part_free(&none);
        free(col);
        if (r != ISPH_OK) return ISPH_ERR; /* the same on every rank (snap_write_grids agrees) */
    }
    return ISPH_OK;
}

int iface_rec_resume(struct iface_recorder *rc, const struct scene *sc, const char *dir, long step,
                     MPI_Comm comm, struct err_msg *e)
{
    int rank;
    err_mpi(MPI_Comm_rank(comm, &rank));
    int r = ISPH_OK;
    for (int q = 0; q < rc->n && rank == 0 && r == ISPH_OK; q++) {
        const struct scene_interface *f = &sc->interface[q];
        char path[2048];
        file_path(dir, f, path, sizeof path);
        struct iface_file in;
        if (iface_file_read(path, &in, e) != ISPH_OK) {
            char why[ERR_MSG_LEN / 2];
            snprintf(why, sizeof why, "%.500s", e->text);
            r = err_set(e,
                        "interface.%s: cannot continue its record: %s (allowed: the restart's output folder "
                        "holds the interface file of the run it continues)",
                        f->name, why);
            break;
        }
        if (in.step < step)
            r = err_set(e, "%s: complete up to step %lld only, the checkpoint is at step %ld", path,
                        (long long)in.step, step);
        else if (in.axis != f->axis || in.sign != f->sign)
            r = err_set(e, "%s: records another direction than interface.%s", path, f->name);
        rc->list[q].n = 0;
        for (size_t i = 0; i < in.n && r == ISPH_OK; i++)
            if (in.r[i].step <= step) list_add(&rc->list[q], &in.r[i]);
        iface_file_free(&in);
    }
    return h5u_agree(r, comm, e);
}

/* ---------------------------------------------------------------- reading */

static int read_column(hid_t fid, int c, size_t n, double *out, const char *path, struct err_msg *e)
{
    int rc = ISPH_OK;
    char obj[64];
    snprintf(obj, sizeof obj, "/grids/%s", COL_NAME[c]);
    hid_t ds = H5I_INVALID_HID, fs = H5I_INVALID_HID;
    hsize_t dims[2] = {0, 0};
    TRY(ds = H5Dopen2(fid, obj, H5P_DEFAULT), "open dataset");
    TRY(fs = H5Dget_space(ds), "get dataspace");
    if (H5Sget_simple_extent_ndims(fs) != 2 || H5Sget_simple_extent_dims(fs, dims, NULL) < 0 ||
        dims[0] != n || dims[1] != 1) {
        rc = err_set(e, "%s: %s: shape (%llu, %llu) (allowed: (n_records = %zu, 1))", path, obj,
                     (unsigned long long)dims[0], (unsigned long long)dims[1], n);
        goto done;
    }
    if (n > 0) TRY(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), "read");
done:
    CLOSE(fs, H5Sclose, "close dataspace");
    CLOSE(ds, H5Dclose, "close dataset");
    return rc;
}

/* The root attributes into f. */
static int read_attrs(hid_t fid, struct iface_file *f, double *nrec, int *ncol, const char *path,
                      struct err_msg *e)
{
    static const char *const LO[3] = {"lo_x", "lo_y", "lo_z"}, *const HI[3] = {"hi_x", "hi_y", "hi_z"};
    int rc = ISPH_OK;
    const char *obj = "interface_version";
    double v = 0, ax = 0, sg = 0;
    int64_t dim = 0, step = 0;
    if (H5Aexists(fid, obj) <= 0)
        return err_set(e,
                       "%s: not an interface file (no attribute interface_version; allowed: the "
                       "interface_NAME.h5 that an [interface.NAME] of a coarser run writes)",
                       path);
    TRY(h5u_attr_read_double(fid, obj, &v), "read");
    if (v != IFACE_VERSION && v != 1)
        return err_set(e, "%s: interface_version %g (allowed: 1 or %d)", path, v, IFACE_VERSION);
    *ncol = v == 1 ? IFACE_NCOL_V1 : IFACE_NCOL;
    obj = "dim";
    TRY(h5u_attr_read_i64(fid, obj, &dim), "read");
    obj = "step";
    TRY(h5u_attr_read_i64(fid, obj, &step), "read");
    obj = "time";
    TRY(h5u_attr_read_double(fid, obj, &f->t_recorded), "read");
    obj = "axis";
    TRY(h5u_attr_read_double(fid, obj, &ax), "read");
    obj = "sign";
    TRY(h5u_attr_read_double(fid, obj, &sg), "read");
    for (int k = 0; k < 3; k++) {
        obj = LO[k];
        TRY(h5u_attr_read_double(fid, obj, &f->lo[k]), "read");
        obj = HI[k];
        TRY(h5u_attr_read_double(fid, obj, &f->hi[k]), "read");
    }
    obj = "dx";
    TRY(h5u_attr_read_double(fid, obj, &f->dx), "read");
    obj = "rho0";
    TRY(h5u_attr_read_double(fid, obj, &f->rho0), "read");
    obj = "interval";
    TRY(h5u_attr_read_double(fid, obj, &f->interval), "read");
    obj = "n_records";
    TRY(h5u_attr_read_double(fid, obj, nrec), "read");
    f->dim = (int)dim, f->axis = (int)ax, f->sign = sg < 0 ? -1 : 1, f->step = step;
    if ((dim != 2 && dim != 3) || !(ax >= 0 && ax < dim) || !(*nrec >= 0 && *nrec < 1e15) ||
        !(f->interval > 0) || !(f->dx > 0))
        rc = err_set(e, "%s: inconsistent attributes (dim %lld, axis %g, n_records %g, interval %g, dx %g)",
                     path, (long long)dim, ax, *nrec, f->interval, f->dx);
done:
    return rc;
}

int iface_file_read(const char *path, struct iface_file *f, struct err_msg *e)
{
    memset(f, 0, sizeof *f);
    if (access(path, R_OK) != 0) return err_set(e, "%s: cannot read the interface file (no such file)", path);
    struct h5u_quiet qt;
    h5u_quiet_begin(&qt);
    int rc = ISPH_OK;
    const char *obj = "file";
    double nrec = 0;
    double *col = NULL;
    int ncol = IFACE_NCOL;
    hid_t fid = H5I_INVALID_HID;
    if (H5Fis_hdf5(path) <= 0) {
        rc = err_set(e, "%s: not an HDF5 file (allowed: the interface_NAME.h5 of an [interface.NAME])", path);
        goto done;
    }
    TRY(fid = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT), "open");
    if ((rc = read_attrs(fid, f, &nrec, &ncol, path, e)) != ISPH_OK) goto done;
    f->n = (size_t)nrec;
    f->r = err_calloc(f->n + 1, sizeof *f->r);
    col = err_malloc((f->n + 1) * sizeof *col);
    for (int c = 0; c < ncol && rc == ISPH_OK; c++) {
        rc = read_column(fid, c, f->n, col, path, e);
        for (size_t i = 0; rc == ISPH_OK && i < f->n; i++) col_set(&f->r[i], c, col[i]);
    }
done:
    CLOSE(fid, H5Fclose, "close");
    h5u_quiet_end(&qt);
    free(col);
    if (rc != ISPH_OK) iface_file_free(f);
    return rc;
}

void iface_file_free(struct iface_file *f)
{
    free(f->r);
    memset(f, 0, sizeof *f);
}

/* Coordinates equal to the rounding of a scene's values (m). */
#define IFACE_TOL 1e-6

int iface_check_face(const char *path, const struct scene *sc, struct scene_inflow *o, char *why, size_t n)
{
    struct err_msg e = {{0}};
    struct iface_file f;
    if (iface_file_read(path, &f, &e) != ISPH_OK) {
        snprintf(why, n, "%s", e.text);
        return ISPH_ERR;
    }
    static const char *const AX[3] = {"x", "y", "z"};
    int rc = ISPH_ERR;
    const char *ax = AX[f.axis];
    if (f.dim != sc->dim)
        snprintf(why, n, "%s: recorded in a %d-D scene (allowed: an interface of a %d-D scene)", path, f.dim,
                 sc->dim);
    else if (f.axis != o->axis || f.sign != o->sign)
        snprintf(why, n, "%s: records the direction %s%s, the face's direction is %s%s (allowed: the same)",
                 path, f.sign > 0 ? "+" : "-", ax, o->sign > 0 ? "+" : "-", AX[o->axis]);
    else if (f.n == 0)
        snprintf(why, n, "%s: records no crossings up to t = %g s (allowed: a record the flow reached)", path,
                 f.t_recorded);
    else {
        rc = ISPH_OK;
        for (int k = 0; k < sc->dim && rc == ISPH_OK; k++)
            if (fabs(f.lo[k] - o->lo[k]) > IFACE_TOL || fabs(f.hi[k] - o->hi[k]) > IFACE_TOL) {
                snprintf(why, n,
                         "%s: the interface rectangle's %s runs from %g to %g m, the face's from %g to %g m "
                         "(allowed: the face lo, hi equal to the interface's)",
                         path, AX[k], f.lo[k], f.hi[k], o->lo[k], o->hi[k]);
                rc = ISPH_ERR;
            }
    }
    double vmax = 0.0;
    for (size_t i = 0; i < f.n; i++) {
        const double *v = f.r[i].v;
        vmax = fmax(vmax, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    }
    o->velocity = vmax;
    iface_file_free(&f);
    return rc;
}
