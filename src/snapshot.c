/* snapshot.c - HDF5 snapshots and checkpoints (see snapshot.h).
 *
 * Collective write of one file (snap_write, snap_checkpoint_write):
 *  1. counts: MPI_Allreduce gives the global N, MPI_Exscan this rank's first row;
 *  2. rank 0 creates PATH.tmp as an empty HDF5 file with the disk for the whole file
 *     reserved (file_bound, create_reserved): a full disk shows here, before HDF5 writes
 *     anything; then every rank opens it with the MPI-IO driver and writes the same root
 *     attributes (metadata writes are collective, so the values must h5u_agree);
 *  3. per field: dataset (N) or (N, ncomp) without fill (the data overwrite it anyway),
 *     chunked with the Fletcher32 checksum, attributes unit/description, one collective
 *     H5Dwrite of rows [off, off + n); a rank with n = 0 takes part with empty selections
 *     (H5Sselect_none);
 *  4. close, rank 0 gives back the reserved disk past the file's end and renames PATH.tmp
 *     to PATH (atomic on POSIX), so a crash leaves the previous PATH or none, never a
 *     half-written one; after a failure it removes PATH.tmp. Checkpoints are fsync'ed
 *     first, so the rename never points at data still in the page cache.
 * After each step the ranks h5u_agree on success (MPI_Allreduce, then the message of the
 * lowest failing rank is broadcast), so an I/O failure on one rank makes every rank
 * return the same ISPH_ERR instead of hanging in the next collective call.
 * Reading is the same in reverse, each rank taking an even contiguous slice, which is
 * what lets a checkpoint written on P ranks be read on Q ranks; HDF5 checks the checksum
 * of every chunk it reads, and attributes are checked for kind and size before a read.
 * The layout of a checkpoint and the run state it carries: src/checkpoint.c. The XDMF
 * index over the snapshots: snapshot_xdmf.c; temporary names and the rename: path.c.
 */
#include "snapshot.h"

#include <hdf5.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5util.h"
#include "path.h"

#define SNAP_FORMAT "inletsph snapshot"
#define CKPT_FORMAT "inletsph checkpoint"
#define SNAP_FORMAT_VERSION 1
/* Snapshots carry the Fletcher32 checksum of their data too (checkpoints always do). */
#define SNAP_CHECKSUM 1
/* 2: the checkpoint stores the scene it was written for (/scene) and the state of the
 * series' last row; checkpoints of format 1 have neither and cannot be continued. */
#define CKPT_FORMAT_VERSION 2
/* The largest /scene text read back (a resolved scene is a few kB; a crafted file could
 * claim any size). */
#define SNAP_TEXT_MAX (1 << 24)

enum snap_kind { SK_SNAP, SK_CKPT };

static int crash_before_rename;

void snap_test_crash_before_rename(int on) { crash_before_rename = on; }

/* ---------------------------------------------------------------- attributes struct */

void snap_attrs_init(struct snap_attrs *a) { memset(a, 0, sizeof *a); }

static int name_valid(const char *name)
{
    size_t len = strlen(name);
    if (len == 0 || len >= SNAP_NAME_LEN) return 0;
    for (size_t i = 0; i < len; i++) {
        char c = name[i];
        int alpha = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
        int digit = c >= '0' && c <= '9';
        if (!alpha && !(digit && i > 0)) return 0;
    }
    return !(len >= 5 && strcmp(name + len - 5, "_unit") == 0);
}

int snap_attrs_set(struct snap_attrs *a, const char *name, double value, const char *unit, struct err_msg *e)
{
    if (!name_valid(name))
        return err_set(e,
                       "snapshot attribute '%s': invalid name ([A-Za-z_][A-Za-z0-9_]*, "
                       "at most %d characters, not ending in _unit)",
                       name, SNAP_NAME_LEN - 1);
    if (!unit) unit = "";
    if (strlen(unit) >= SNAP_UNIT_LEN)
        return err_set(e, "snapshot attribute '%s': unit '%s' too long (at most %d characters)", name, unit,
                       SNAP_UNIT_LEN - 1);
    int k = 0;
    while (k < a->n && strcmp(a->a[k].name, name) != 0) k++;
    if (k == a->n) {
        if (a->n == SNAP_MAX_ATTRS)
            return err_set(e, "snapshot attribute '%s': table full (at most %d)", name, SNAP_MAX_ATTRS);
        a->n++;
    }
    snprintf(a->a[k].name, sizeof a->a[k].name, "%s", name);
    snprintf(a->a[k].unit, sizeof a->a[k].unit, "%s", unit);
    a->a[k].value = value;
    return ISPH_OK;
}

int snap_attrs_get(const struct snap_attrs *a, const char *name, double *value, const char **unit,
                   struct err_msg *e)
{
    for (int k = 0; k < a->n; k++)
        if (strcmp(a->a[k].name, name) == 0) {
            *value = a->a[k].value;
            if (unit) *unit = a->a[k].unit;
            return ISPH_OK;
        }
    return err_set(e, "attribute '%s' missing", name);
}

/* Reserved root attribute names, written by this module itself. */
static int name_reserved(const char *name, enum snap_kind kind)
{
    static const char *const common[] = {"dim", "n_particles", "format", "format_version"};
    for (size_t i = 0; i < sizeof common / sizeof common[0]; i++)
        if (strcmp(name, common[i]) == 0) return 1;
    return kind == SK_SNAP && (strcmp(name, "time") == 0 || strcmp(name, "step") == 0);
}

static int attrs_check(const struct snap_attrs *a, enum snap_kind kind, const char *path, struct err_msg *e)
{
    if (!a) return ISPH_OK;
    if (a->n < 0 || a->n > SNAP_MAX_ATTRS)
        return err_set(e, "%s: attribute count %d out of range (0..%d)", path, a->n, SNAP_MAX_ATTRS);
    for (int k = 0; k < a->n; k++) {
        if (!name_valid(a->a[k].name))
            return err_set(e, "%s: attribute '%s': invalid name", path, a->a[k].name);
        if (name_reserved(a->a[k].name, kind))
            return err_set(e, "%s: attribute '%s': name reserved for the file's own metadata", path,
                           a->a[k].name);
    }
    return ISPH_OK;
}

/* ---------------------------------------------------------------- writing */

static int write_root_attrs(hid_t fid, enum snap_kind kind, const struct part_store *s, int64_t ntot,
                            double time, long step, const struct snap_attrs *attrs, const char *path,
                            struct err_msg *e)
{
    int rc = ISPH_OK;
    const char *obj = "/";
    char uname[SNAP_NAME_LEN + 8];
    if (kind == SK_SNAP) {
        obj = "attribute time";
        TRY(h5u_attr_double(fid, "time", time), "write");
        TRY(h5u_attr_str(fid, "time_unit", "s"), "write");
        obj = "attribute step";
        TRY(h5u_attr_i64(fid, "step", (int64_t)step), "write");
    }
    obj = "attribute dim";
    TRY(h5u_attr_i64(fid, "dim", s->dim), "write");
    obj = "attribute n_particles";
    TRY(h5u_attr_i64(fid, "n_particles", ntot), "write");
    obj = "attribute format";
    TRY(h5u_attr_str(fid, "format", kind == SK_SNAP ? SNAP_FORMAT : CKPT_FORMAT), "write");
    TRY(h5u_attr_i64(fid, "format_version", kind == SK_SNAP ? SNAP_FORMAT_VERSION : CKPT_FORMAT_VERSION),
        "write");
    for (int k = 0; attrs && k < attrs->n; k++) {
        obj = attrs->a[k].name;
        TRY(h5u_attr_double(fid, attrs->a[k].name, attrs->a[k].value), "write attribute");
        snprintf(uname, sizeof uname, "%s_unit", attrs->a[k].name);
        TRY(h5u_attr_str(fid, uname, attrs->a[k].unit), "write unit of attribute");
    }
done:
    return rc;
}

/* Rows per chunk of a checksummed dataset of ntot rows of row bytes: chunks of at most
 * 4 MiB, of even size (the last one is not mostly empty), set by ntot alone, so that the
 * file is the same whatever the number of ranks. */
static hsize_t chunk_rows(hsize_t ntot, size_t row)
{
    const hsize_t most = (hsize_t)(4u << 20) / row > 0 ? (hsize_t)(4u << 20) / row : 1;
    const hsize_t nchunk = (ntot + most - 1) / most;
    return (ntot + nchunk - 1) / nchunk;
}

/* Datasets with checksum: chunked, with HDF5's Fletcher32 filter, which HDF5 checks on every
 * read, so that damaged data are refused instead of loaded (parallel filtered writes need
 * collective transfers, which these are). Every file but an empty one. */
static int write_field(hid_t grp, hid_t dxpl, const struct part_store *s, int f, hsize_t ntot, hsize_t off,
                       int checksum, const char *path, struct err_msg *e)
{
    const struct part_field_desc *d = &part_fields[f];
    int rc = ISPH_OK, ndims = d->ncomp == 1 ? 1 : 2;
    char obj[96];
    snprintf(obj, sizeof obj, "/particles/%s", d->name);
    hsize_t dims[2] = {ntot, (hsize_t)d->ncomp};
    hid_t fs = H5I_INVALID_HID, ms = H5I_INVALID_HID, ds = H5I_INVALID_HID;
    hid_t dcpl = H5I_INVALID_HID, ftype = h5u_field_file_type(d), mtype = h5u_field_mem_type(d);
    if (ftype < 0 || mtype < 0) {
        rc = err_set(e, "%s: %s: unsupported element type (%zu bytes, %s)", path, obj, d->elem_size,
                     d->is_int ? "integer" : "float");
        goto done;
    }
    TRY(fs = H5Screate_simple(ndims, dims, NULL), "create dataspace");
    TRY(dcpl = H5Pcreate(H5P_DATASET_CREATE), "create property list");
    /* Parallel HDF5 allocates early and would write fill values first: twice the I/O. */
    TRY(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "set fill time");
    if (checksum && ntot > 0) {
        const hsize_t chunk[2] = {chunk_rows(ntot, d->elem_size * (size_t)d->ncomp), (hsize_t)d->ncomp};
        TRY(H5Pset_chunk(dcpl, ndims, chunk), "set chunks");
        TRY(H5Pset_fletcher32(dcpl), "set the Fletcher32 checksum");
    }
    TRY(ds = H5Dcreate2(grp, d->name, ftype, fs, H5P_DEFAULT, dcpl, H5P_DEFAULT), "create dataset");
    TRY(h5u_attr_str(ds, "unit", d->unit), "write attribute unit");
    TRY(h5u_attr_str(ds, "description", d->desc), "write attribute description");
    if (ntot > 0) {
        static const double dummy[3]; /* a valid address for empty selections */
        const void *buf = s->n ? part_field_ptr(s, f) : (const void *)dummy;
        TRY(h5u_select_rows(fs, ndims, d->ncomp, off, (hsize_t)s->n, &ms), "select rows");
        TRY(H5Dwrite(ds, mtype, ms, fs, dxpl, buf), "write");
    }
done:
    CLOSE(ms, H5Sclose, "close memory space");
    CLOSE(ds, H5Dclose, "close dataset");
    CLOSE(dcpl, H5Pclose, "close property list");
    CLOSE(fs, H5Sclose, "close dataspace");
    return rc;
}

/* One grid dataset under grp, written whole by rank 0 (the others select nothing). */
static int write_grid(hid_t grp, hid_t dxpl, const struct snap_grid *g, int rank, const char *path,
                      struct err_msg *e)
{
    int rc = ISPH_OK;
    char obj[96];
    snprintf(obj, sizeof obj, "/grids/%s", g->name);
    hsize_t dims[2] = {(hsize_t)g->ny, (hsize_t)g->nx};
    hid_t fs = H5I_INVALID_HID, ms = H5I_INVALID_HID, ds = H5I_INVALID_HID;
    TRY(fs = H5Screate_simple(2, dims, NULL), "create dataspace");
    TRY(ds = H5Dcreate2(grp, g->name, H5T_IEEE_F64LE, fs, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        "create dataset");
    TRY(h5u_attr_str(ds, "unit", g->unit ? g->unit : "1"), "write attribute unit");
    TRY(h5u_attr_str(ds, "description", g->desc ? g->desc : ""), "write attribute description");
    TRY(h5u_attr_double(ds, "x0", g->x0), "write attribute x0");
    TRY(h5u_attr_double(ds, "y0", g->y0), "write attribute y0");
    TRY(h5u_attr_double(ds, "cx", g->cx), "write attribute cx");
    TRY(h5u_attr_double(ds, "cy", g->cy), "write attribute cy");
    if (rank == 0) {
        TRY(ms = H5Screate_simple(2, dims, NULL), "create memory space");
    } else {
        TRY(H5Sselect_none(fs), "select none");
        TRY(ms = H5Scopy(fs), "create memory space");
    }
    static const double dummy[1];
    /* an empty grid has no storage to write to (HDF5 refuses the write) */
    if (g->nx > 0 && g->ny > 0)
        TRY(H5Dwrite(ds, H5T_NATIVE_DOUBLE, ms, fs, dxpl, rank == 0 ? g->v : dummy), "write");
done:
    CLOSE(ms, H5Sclose, "close memory space");
    CLOSE(ds, H5Dclose, "close dataset");
    CLOSE(fs, H5Sclose, "close dataspace");
    return rc;
}

/* An upper bound of the bytes of a file of ntot rows: the data exactly, with the 4-byte
 * checksum of each chunk, and the metadata: 16 kB, 6 kB a dataset (object header, its
 * attributes and their strings in the global heap, a chunk index) and 512 bytes an
 * attribute, about four times what HDF5 1.10 takes (measured: 11 kB and 1 kB a dataset). */
static long long file_bound(unsigned flag, long long ntot, int checksum, const struct snap_attrs *attrs,
                            const struct snap_grid *grid, int ngrid, const char *text)
{
    long long b = 16384 + 512LL * (8 + 2 * (attrs ? attrs->n : 0));
    for (int f = 0; f < part_nfields; f++) {
        const struct part_field_desc *d = &part_fields[f];
        if (!(d->flags & flag)) continue;
        const long long row = (long long)(d->elem_size * (size_t)d->ncomp);
        b += 6144 + ntot * row;
        if (checksum && ntot > 0) b += 4 * (ntot / (long long)chunk_rows((hsize_t)ntot, (size_t)row) + 1);
    }
    for (int k = 0; k < ngrid; k++) b += 6144 + 8LL * grid[k].nx * grid[k].ny;
    if (text) b += 6144 + (long long)strlen(text) + 1;
    return b;
}

/* Step 2 on rank 0: PATH.tmp as an empty HDF5 file, made in memory (the core driver, no
 * backing store) and written by path_create_reserved with the disk for the whole file
 * reserved, so that a full disk shows here, before HDF5 has written anything. HDF5 1.10
 * cannot recover from a failed metadata write: on several ranks, the ranks whose write
 * failed leave the collective calls of H5Fclose that the others wait in; on one, the file
 * left half-closed crashes H5close in MPI_Finalize. */
static int create_reserved(const char *tmp, long long bound, const char *path, struct err_msg *e)
{
    int rc = ISPH_OK;
    const char *obj = "file";
    void *img = NULL;
    ssize_t n = -1;
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), fid = H5I_INVALID_HID;
    TRY(fapl, "set up an empty file in memory");
    TRY(H5Pset_fapl_core(fapl, 4096, 0), "set up an empty file in memory");
    TRY(fid = H5Fcreate("inletsph-empty", H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "make an empty file in memory");
    TRY(H5Fflush(fid, H5F_SCOPE_LOCAL), "make an empty file in memory");
    TRY(n = H5Fget_file_image(fid, NULL, 0), "make an empty file in memory");
    img = err_malloc((size_t)n);
    TRY(H5Fget_file_image(fid, img, (size_t)n), "make an empty file in memory");
done:
    CLOSE(fid, H5Fclose, "close the empty file in memory");
    CLOSE(fapl, H5Pclose, "close access property list");
    if (rc == ISPH_OK) rc = path_create_reserved(tmp, img, (size_t)n, bound, path, e);
    free(img);
    return rc;
}

/* The text of a checkpoint as the scalar string dataset /scene, written by rank 0 (the
 * others select nothing; the same text on every rank, as the dataset's size must h5u_agree). */
static int write_text(hid_t fid, hid_t dxpl, const char *text, int rank, const char *path, struct err_msg *e)
{
    int rc = ISPH_OK;
    const char *obj = "/scene";
    hid_t t = H5I_INVALID_HID, fs = H5I_INVALID_HID, ms = H5I_INVALID_HID, ds = H5I_INVALID_HID;
    TRY(t = H5Tcopy(H5T_C_S1), "create string type");
    TRY(H5Tset_size(t, strlen(text) + 1), "set string size");
    TRY(fs = H5Screate(H5S_SCALAR), "create dataspace");
    TRY(ds = H5Dcreate2(fid, "scene", t, fs, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create dataset");
    TRY(ms = H5Scopy(fs), "create memory space");
    if (rank != 0) {
        TRY(H5Sselect_none(fs), "select none");
        TRY(H5Sselect_none(ms), "select none");
    }
    TRY(H5Dwrite(ds, t, ms, fs, dxpl, text), "write");
done:
    CLOSE(ms, H5Sclose, "close memory space");
    CLOSE(ds, H5Dclose, "close dataset");
    CLOSE(fs, H5Sclose, "close dataspace");
    CLOSE(t, H5Tclose, "close string type");
    return rc;
}

/* Step 3: the datasets into the open file fid, their groups closed again. Returns the
 * agreed result. */
static int write_datasets(hid_t fid, const struct part_store *s, unsigned flag, int checksum, long long ntot,
                          long long off, const struct snap_grid *grid, int ngrid, const char *text, int rank,
                          MPI_Comm comm, const char *path, struct err_msg *e)
{
    int rc = ISPH_OK;
    const char *obj = "/particles";
    hid_t grp = H5I_INVALID_HID, dxpl = H5I_INVALID_HID, gg = H5I_INVALID_HID;
    if (!h5u_ok(grp = H5Gcreate2(fid, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)))
        rc = h5u_fail(e, path, obj, "create group");
    if (rc == ISPH_OK && !h5u_ok(dxpl = h5u_dxpl_collective()))
        rc = h5u_fail(e, path, obj, "set up collective transfer");
    rc = h5u_agree(rc, comm, e);
    for (int f = 0; f < part_nfields && rc == ISPH_OK; f++) {
        if (!(part_fields[f].flags & flag)) continue;
        rc = write_field(grp, dxpl, s, f, (hsize_t)ntot, (hsize_t)off, checksum, path, e);
        rc = h5u_agree(rc, comm, e);
    }
    if (ngrid > 0 && rc == ISPH_OK) {
        obj = "/grids";
        if (!h5u_ok(gg = H5Gcreate2(fid, "grids", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)))
            rc = h5u_fail(e, path, obj, "create group");
        rc = h5u_agree(rc, comm, e);
        for (int k = 0; k < ngrid && rc == ISPH_OK; k++)
            rc = h5u_agree(write_grid(gg, dxpl, &grid[k], rank, path, e), comm, e);
    }
    CLOSE(gg, H5Gclose, "close group /grids");
    if (text && rc == ISPH_OK) rc = h5u_agree(write_text(fid, dxpl, text, rank, path, e), comm, e);
    obj = "/particles";
    CLOSE(dxpl, H5Pclose, "close transfer property list");
    CLOSE(grp, H5Gclose, "close group /particles");
    return h5u_agree(rc, comm, e);
}

/* Step 4 on rank 0 after the close: the reserved disk past the file's end given back and
 * the file renamed into place (synced first for checkpoints), or PATH.tmp removed. */
static int put_in_place(int rc, const char *tmp, const char *file, enum snap_kind kind, const char *path,
                        struct err_msg *e)
{
    if (rc == ISPH_OK) rc = path_trim(tmp, path, e);
    if (rc == ISPH_OK && crash_before_rename)
        return err_set(e, "%s: simulated crash before rename (test hook)", path);
    if (rc == ISPH_OK) rc = path_replace(tmp, file, kind == SK_CKPT, e);
    if (rc != ISPH_OK) (void)remove(tmp); /* best effort: the failure is already reported */
    return rc;
}

static int write_file(const char *file, const struct part_store *s, enum snap_kind kind, double time,
                      long step, const struct snap_attrs *attrs, const struct snap_grid *grid, int ngrid,
                      const char *text, MPI_Comm comm, struct err_msg *e)
{
    struct err_msg local;
    struct h5u_quiet q;
    char shown[PATH_SHOWN];
    const char *path = path_shown(file, shown); /* for messages */
    int rank, rc;
    if (!e) e = &local;
    e->text[0] = '\0';
    err_mpi(MPI_Comm_rank(comm, &rank));
    const unsigned flag = kind == SK_SNAP ? F_OUT : F_CKPT;
    const int checksum = kind == SK_CKPT || SNAP_CHECKSUM;

    rc = attrs_check(attrs, kind, path, e);
    if (rc == ISPH_OK && s->dim != 2 && s->dim != 3)
        rc = err_set(e, "%s: store dimension %d (allowed: 2 or 3)", path, s->dim);
    if (h5u_agree(rc, comm, e) != ISPH_OK) return ISPH_ERR;

    /* 1. counts */
    long long n = (long long)s->n, ntot = 0, off = 0;
    err_mpi(MPI_Allreduce(&n, &ntot, 1, MPI_LONG_LONG, MPI_SUM, comm));
    err_mpi(MPI_Exscan(&n, &off, 1, MPI_LONG_LONG, MPI_SUM, comm));
    if (rank == 0) off = 0; /* MPI_Exscan leaves rank 0's result undefined */

    /* 2. the reserved file on rank 0, opened by every rank, and the root metadata */
    h5u_quiet_begin(&q);
    char *tmp = path_tmp_name(file);
    const char *obj = "file";
    hid_t fapl = H5I_INVALID_HID, fid = H5I_INVALID_HID;
    if (rank == 0)
        rc = create_reserved(tmp, file_bound(flag, ntot, checksum, attrs, grid, ngrid, text), path, e);
    rc = h5u_agree(rc, comm, e);
    if (rc == ISPH_OK && !h5u_ok(fapl = h5u_fapl_mpio(comm)))
        rc = h5u_fail(e, path, obj, "set up MPI-IO access");
    if (rc == ISPH_OK && !h5u_ok(fid = H5Fopen(tmp, H5F_ACC_RDWR, fapl)))
        rc = h5u_fail(e, path, obj, "open temporary file");
    if (rc == ISPH_OK) rc = write_root_attrs(fid, kind, s, ntot, time, step, attrs, path, e);
    rc = h5u_agree(rc, comm, e);

    /* 3. one dataset per field, the grids and the text */
    if (rc == ISPH_OK)
        rc = write_datasets(fid, s, flag, checksum, ntot, off, grid, ngrid, text, rank, comm, path, e);

    /* 4. close (H5Fclose is collective and flushes), then rename on rank 0 */
    obj = "file";
    CLOSE(fid, H5Fclose, "close temporary file");
    CLOSE(fapl, H5Pclose, "close access property list");
    h5u_quiet_end(&q);
    rc = h5u_agree(rc, comm, e);
    if (rank == 0) rc = put_in_place(rc, tmp, file, kind, path, e);
    rc = h5u_agree(rc, comm, e);
    free(tmp);
    return rc;
}

int snap_write(const char *path, const struct part_store *s, double time, long step,
               const struct snap_attrs *attrs, MPI_Comm comm, struct err_msg *e)
{
    return write_file(path, s, SK_SNAP, time, step, attrs, NULL, 0, NULL, comm, e);
}

int snap_write_grids(const char *path, const struct part_store *s, double time, long step,
                     const struct snap_attrs *attrs, const struct snap_grid *grid, int ngrid, MPI_Comm comm,
                     struct err_msg *e)
{
    return write_file(path, s, SK_SNAP, time, step, attrs, grid, ngrid, NULL, comm, e);
}

int snap_checkpoint_write(const char *path, const struct part_store *s, const struct snap_attrs *state,
                          MPI_Comm comm, struct err_msg *e)
{
    return write_file(path, s, SK_CKPT, 0.0, 0, state, NULL, 0, NULL, comm, e);
}

int snap_checkpoint_write_scene(const char *path, const struct part_store *s, const struct snap_attrs *state,
                                const char *scene, MPI_Comm comm, struct err_msg *e)
{
    return write_file(path, s, SK_CKPT, 0.0, 0, state, NULL, 0, scene, comm, e);
}

/* ---------------------------------------------------------------- reading */

struct attr_iter {
    struct snap_attrs *out;
    enum snap_kind kind;
    int full; /* set when more than SNAP_MAX_ATTRS were found */
};

/* Collect scalar floating-point root attributes (the user's key/value pairs) and their
 * <name>_unit strings; the module's own metadata is skipped by name. */
static herr_t attr_iter_cb(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)info;
    struct attr_iter *it = data;
    if (!name_valid(name) || name_reserved(name, it->kind)) return 0;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (!h5u_ok(a)) return -1;
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    int ok = h5u_ok(t) && h5u_ok(sp);
    int take = ok && H5Tget_class(t) == H5T_FLOAT && H5Sget_simple_extent_type(sp) == H5S_SCALAR;
    if (t >= 0 && !h5u_ok(H5Tclose(t))) ok = 0;
    if (sp >= 0 && !h5u_ok(H5Sclose(sp))) ok = 0;
    if (!h5u_ok(H5Aclose(a))) ok = 0;
    if (!ok) return -1;
    if (!take) return 0;
    if (it->out->n == SNAP_MAX_ATTRS) {
        it->full = 1;
        return 1; /* stop: more pairs than the table holds */
    }
    struct snap_attr *p = &it->out->a[it->out->n];
    snprintf(p->name, sizeof p->name, "%s", name);
    p->unit[0] = '\0';
    if (h5u_attr_read_double(loc, name, &p->value) < 0) return -1;
    char uname[SNAP_NAME_LEN + 8];
    snprintf(uname, sizeof uname, "%s_unit", name);
    htri_t has = H5Aexists(loc, uname);
    if (!h5u_ok(has)) return -1;
    if (has && h5u_attr_read_str(loc, uname, p->unit, sizeof p->unit) < 0) {
        char why[128];
        snprintf(why, sizeof why, "%.127s", h5u_why);
        snprintf(h5u_why, sizeof h5u_why, "attribute %.*s: %.127s", SNAP_NAME_LEN + 8, uname, why);
        return -1;
    }
    it->out->n++;
    return 0;
}

static int read_user_attrs(hid_t fid, enum snap_kind kind, struct snap_attrs *out, const char *path,
                           struct err_msg *e)
{
    int rc = ISPH_OK;
    const char *obj = "root attributes";
    struct attr_iter it = {out, kind, 0};
    snap_attrs_init(out);
    TRY(H5Aiterate2(fid, H5_INDEX_NAME, H5_ITER_INC, NULL, attr_iter_cb, &it), "read");
    if (it.full) rc = err_set(e, "%s: more than %d key/value attributes", path, SNAP_MAX_ATTRS);
done:
    return rc;
}

/* Check the format attribute and read dim, n_particles (and time, step, user attributes). */
static int read_root(hid_t fid, enum snap_kind kind, int *dim, int64_t *ntot, double *time, long *step,
                     struct snap_attrs *attrs, const char *path, struct err_msg *e)
{
    int rc = ISPH_OK;
    const char *obj = "attribute format";
    const char *want = kind == SK_SNAP ? SNAP_FORMAT : CKPT_FORMAT;
    char fmt[64];
    htri_t has;
    TRY(has = H5Aexists(fid, "format"), "look up");
    if (!has) return err_set(e, "%s: not an %s (no format attribute)", path, want);
    TRY(h5u_attr_read_str(fid, "format", fmt, sizeof fmt), "read");
    if (strcmp(fmt, want) != 0) return err_set(e, "%s: is a '%s' file, expected '%s'", path, fmt, want);
    int64_t v;
    obj = "attribute format_version";
    TRY(h5u_attr_read_i64(fid, "format_version", &v), "read");
    const int version = kind == SK_SNAP ? SNAP_FORMAT_VERSION : CKPT_FORMAT_VERSION;
    if (kind == SK_CKPT && v >= 1 && v < version)
        return err_set(e,
                       "%s: checkpoint format_version %lld: written by an older inletsph, which does "
                       "not store the scene a checkpoint belongs to, so it cannot be checked against "
                       "this scene (this build reads version %d; run the scene again from t = 0)",
                       path, (long long)v, version);
    if (v != version)
        return err_set(e, "%s: format_version %lld (this build reads %d)", path, (long long)v, version);
    obj = "attribute dim";
    TRY(h5u_attr_read_i64(fid, "dim", &v), "read");
    if (v != 2 && v != 3) return err_set(e, "%s: attribute dim = %lld (allowed: 2 or 3)", path, (long long)v);
    *dim = (int)v;
    obj = "attribute n_particles";
    TRY(h5u_attr_read_i64(fid, "n_particles", ntot), "read");
    if (*ntot < 0)
        return err_set(e, "%s: attribute n_particles = %lld (must be >= 0)", path, (long long)*ntot);
    if (kind == SK_SNAP) {
        double t;
        obj = "attribute time";
        TRY(h5u_attr_read_double(fid, "time", &t), "read");
        obj = "attribute step";
        TRY(h5u_attr_read_i64(fid, "step", &v), "read");
        if (time) *time = t;
        if (step) *step = (long)v;
    }
    if (attrs) rc = read_user_attrs(fid, kind, attrs, path, e);
done:
    return rc;
}

static int read_field(hid_t grp, hid_t dxpl, struct part_store *s, int f, hsize_t ntot, hsize_t off,
                      const char *path, struct err_msg *e)
{
    const struct part_field_desc *d = &part_fields[f];
    int rc = ISPH_OK, want_nd = d->ncomp == 1 ? 1 : 2;
    char obj[96];
    snprintf(obj, sizeof obj, "/particles/%s", d->name);
    hid_t fs = H5I_INVALID_HID, ms = H5I_INVALID_HID, ds = H5I_INVALID_HID;
    hid_t mtype = h5u_field_mem_type(d);
    htri_t has;
    if (mtype < 0) {
        rc = err_set(e, "%s: %s: unsupported element type", path, obj);
        goto done;
    }
    TRY(has = H5Lexists(grp, d->name, H5P_DEFAULT), "look up");
    if (!has) {
        rc = err_set(e, "%s: %s: dataset missing", path, obj);
        goto done;
    }
    TRY(ds = H5Dopen2(grp, d->name, H5P_DEFAULT), "open dataset");
    TRY(fs = H5Dget_space(ds), "get dataspace");
    int nd;
    hsize_t dims[2] = {0, 0};
    TRY(nd = H5Sget_simple_extent_ndims(fs), "get rank");
    if (nd != want_nd) {
        rc = err_set(e, "%s: %s: rank %d, expected %d", path, obj, nd, want_nd);
        goto done;
    }
    TRY(H5Sget_simple_extent_dims(fs, dims, NULL), "get shape");
    if (dims[0] != ntot || (nd == 2 && dims[1] != (hsize_t)d->ncomp)) {
        rc = err_set(e, "%s: %s: shape (%llu, %llu), expected (%llu, %d) (n_particles, ncomp)", path, obj,
                     (unsigned long long)dims[0], (unsigned long long)(nd == 2 ? dims[1] : 1),
                     (unsigned long long)ntot, d->ncomp);
        goto done;
    }
    if (ntot > 0) {
        static double dummy[3];
        void *buf = s->n ? part_field_ptr(s, f) : (void *)dummy;
        TRY(h5u_select_rows(fs, nd, d->ncomp, off, (hsize_t)s->n, &ms), "select rows");
        TRY(H5Dread(ds, mtype, ms, fs, dxpl, buf), "read");
    }
done:
    CLOSE(ms, H5Sclose, "close memory space");
    CLOSE(fs, H5Sclose, "close dataspace");
    CLOSE(ds, H5Dclose, "close dataset");
    return rc;
}

/* The text of a checkpoint (/scene) into *text (allocated; NULL if the file has none).
 * Every rank reads it. */
static int read_text(hid_t fid, hid_t dxpl, char **text, const char *path, struct err_msg *e)
{
    int rc = ISPH_OK;
    const char *obj = "/scene";
    hid_t t = H5I_INVALID_HID, ds = H5I_INVALID_HID, fs = H5I_INVALID_HID;
    htri_t has;
    *text = NULL;
    TRY(has = H5Lexists(fid, "scene", H5P_DEFAULT), "look up");
    if (!has) return ISPH_OK;
    TRY(ds = H5Dopen2(fid, "scene", H5P_DEFAULT), "open dataset");
    TRY(t = H5Dget_type(ds), "get type");
    TRY(fs = H5Dget_space(ds), "get dataspace");
    size_t n = H5Tget_size(t);
    if (H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) != 0 || n == 0 || n > SNAP_TEXT_MAX ||
        H5Sget_simple_extent_type(fs) != H5S_SCALAR) {
        rc = err_set(e,
                     "%s: %s: not a fixed-length string of at most %d bytes (allowed: what inletsph "
                     "writes)",
                     path, obj, SNAP_TEXT_MAX);
        goto done;
    }
    *text = err_calloc(n + 1, 1);
    TRY(H5Dread(ds, t, H5S_ALL, H5S_ALL, dxpl, *text), "read");
done:
    CLOSE(fs, H5Sclose, "close dataspace");
    CLOSE(t, H5Tclose, "close type");
    CLOSE(ds, H5Dclose, "close dataset");
    if (rc != ISPH_OK) {
        free(*text);
        *text = NULL;
    }
    return rc;
}

static int read_file(const char *file, struct part_store *s, enum snap_kind kind, double *time, long *step,
                     struct snap_attrs *attrs, char **text, MPI_Comm comm, struct err_msg *e)
{
    struct err_msg local;
    struct h5u_quiet q;
    char shown[PATH_SHOWN];
    const char *path = path_shown(file, shown); /* for messages */
    int rank, size, rc = ISPH_OK, dim = 0;
    int64_t ntot = 0;
    if (!e) e = &local;
    e->text[0] = '\0';
    err_mpi(MPI_Comm_rank(comm, &rank));
    err_mpi(MPI_Comm_size(comm, &size));
    unsigned flag = kind == SK_SNAP ? F_OUT : F_CKPT;

    h5u_quiet_begin(&q);
    const char *obj = "file";
    hid_t fapl = H5I_INVALID_HID, fid = H5I_INVALID_HID, grp = H5I_INVALID_HID;
    hid_t dxpl = H5I_INVALID_HID;
    if (!h5u_ok(fapl = h5u_fapl_mpio(comm))) rc = h5u_fail(e, path, obj, "set up MPI-IO access");
    if (rc == ISPH_OK && !h5u_ok(fid = H5Fopen(file, H5F_ACC_RDONLY, fapl)))
        rc = h5u_fail(e, path, obj, "open");
    if (rc == ISPH_OK) rc = read_root(fid, kind, &dim, &ntot, time, step, attrs, path, e);
    obj = "/particles";
    if (rc == ISPH_OK && !h5u_ok(grp = H5Gopen2(fid, "particles", H5P_DEFAULT)))
        rc = h5u_fail(e, path, obj, "open group");
    if (rc == ISPH_OK && !h5u_ok(dxpl = h5u_dxpl_collective()))
        rc = h5u_fail(e, path, obj, "set up collective transfer");
    rc = h5u_agree(rc, comm, e);

    if (rc == ISPH_OK) {
        /* even contiguous slice: the first ntot % size ranks take one more */
        int64_t base = ntot / size, extra = ntot % size;
        int64_t nloc = base + (rank < extra), off = rank * base + (rank < extra ? rank : extra);
        const double zero[3] = {0, 0, 0};
        s->n = 0;
        s->n_ghost = 0;
        s->dim = dim;
        part_reserve(s, (size_t)nloc);
        for (int64_t i = 0; i < nloc; i++) part_add(s, zero, zero, 0.0, 0.0, 0, PT_FLUID);
        for (int f = 0; f < part_nfields && rc == ISPH_OK; f++) {
            if (!(part_fields[f].flags & flag)) continue;
            rc = read_field(grp, dxpl, s, f, (hsize_t)ntot, (hsize_t)off, path, e);
            rc = h5u_agree(rc, comm, e);
        }
        /* ids become sort keys (part_key): a damaged file's negative id is refused here */
        if (rc == ISPH_OK) rc = h5u_agree(part_check_ids(s, path, off, e), comm, e);
        if (rc == ISPH_OK && text) rc = h5u_agree(read_text(fid, dxpl, text, path, e), comm, e);
        if (rc != ISPH_OK) s->n = 0; /* no half-read store */
    }

    obj = "file";
    CLOSE(dxpl, H5Pclose, "close transfer property list");
    CLOSE(grp, H5Gclose, "close group /particles");
    CLOSE(fid, H5Fclose, "close");
    CLOSE(fapl, H5Pclose, "close access property list");
    h5u_quiet_end(&q);
    return h5u_agree(rc, comm, e);
}

int snap_read(const char *path, struct part_store *s, double *time, long *step, MPI_Comm comm,
              struct err_msg *e)
{
    return read_file(path, s, SK_SNAP, time, step, NULL, NULL, comm, e);
}

int snap_checkpoint_read(const char *path, struct part_store *s, struct snap_attrs *state, MPI_Comm comm,
                         struct err_msg *e)
{
    return read_file(path, s, SK_CKPT, NULL, NULL, state, NULL, comm, e);
}

int snap_checkpoint_read_scene(const char *path, struct part_store *s, struct snap_attrs *state, char **scene,
                               MPI_Comm comm, struct err_msg *e)
{
    *scene = NULL;
    const int rc = read_file(path, s, SK_CKPT, NULL, NULL, state, scene, comm, e);
    if (rc != ISPH_OK) {
        free(*scene);
        *scene = NULL;
    }
    return rc;
}

int snap_read_attrs(const char *file, struct snap_attrs *attrs, struct err_msg *e)
{
    struct h5u_quiet q;
    int rc = ISPH_OK;
    const char *obj = "file";
    char fmt[64], shown[PATH_SHOWN];
    const char *path = path_shown(file, shown); /* for messages */
    h5u_quiet_begin(&q);
    snap_attrs_init(attrs);
    hid_t fid = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
    TRY(fid, "open");
    obj = "attribute format";
    TRY(h5u_attr_read_str(fid, "format", fmt, sizeof fmt), "read");
    if (strcmp(fmt, SNAP_FORMAT) != 0 && strcmp(fmt, CKPT_FORMAT) != 0) {
        rc = err_set(e, "%s: format '%s' is not an inletsph file", path, fmt);
        goto done;
    }
    rc = read_user_attrs(fid, strcmp(fmt, SNAP_FORMAT) == 0 ? SK_SNAP : SK_CKPT, attrs, path, e);
done:
    obj = "file";
    CLOSE(fid, H5Fclose, "close");
    h5u_quiet_end(&q);
    return rc;
}
