/* mpi_snapshot.c - collective snapshot and checkpoint I/O on 1, 2, 3 ranks.
 * Run: mpirun -n 1|2|3 [--oversubscribe] tests/bin/mpi_snapshot
 * Every rank owns a different number of particles (rank 1 owns none), the ids are not in
 * rank order, and the content read back (gathered to rank 0, sorted by id) must equal the
 * content written, bit for bit. Exit status: number of failed checks (same on all ranks). */
#include <dirent.h>
#include <hdf5.h>
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "errors.h"
#include "mpiutil.h"
#include "particles.h"
#include "snapshot.h"

static int rank, size;

static double pattern(int f, int64_t id, int c)
{
    double v = (f + 1) * 1.0e3 + (double)id / 3.0 + c * 0.1 + sin((double)id) * 1e-9;
    return id % 13 == 0 ? -v * 1e-300 : v;
}

/* This rank's particles: n of them with ids counting down from the global end, so that
 * file order and id order differ. */
static void fill_store(struct part_store *s, size_t n, int dim)
{
    long long nl = (long long)n, off = 0, ntot = 0;
    err_mpi(MPI_Exscan(&nl, &off, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD));
    err_mpi(MPI_Allreduce(&nl, &ntot, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD));
    if (rank == 0) off = 0;
    part_init(s, dim);
    const double zero[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++) {
        int64_t id = ((int64_t)1 << 33) + ntot - 1 - off - (int64_t)i;
        part_add(s, zero, zero, 1000.0, 1e-3, id, (int)(id % 2));
    }
    for (int f = 0; f < part_nfields; f++) {
        const struct part_field_desc *d = &part_fields[f];
        if (d->is_int) continue; /* id and type set above */
        double *p = part_field_ptr(s, f);
        for (size_t i = 0; i < n; i++)
            for (int c = 0; c < d->ncomp; c++)
                p[i * (size_t)d->ncomp + (size_t)c] =
                    (d->ncomp == 3 && c >= dim) ? 0.0 : pattern(f, s->id[i], c);
    }
}

/* On rank 0: fields with flag equal byte for byte. */
static void compare(const struct part_store *a, const struct part_store *b, unsigned flag, const char *what)
{
    if (rank != 0) return;
    CHECK(a->n == b->n, "%s: %zu particles read, %zu written", what, b->n, a->n);
    CHECK(a->dim == b->dim, "%s: dim %d read, %d written", what, b->dim, a->dim);
    if (a->n != b->n) return;
    for (int f = 0; f < part_nfields; f++) {
        const struct part_field_desc *d = &part_fields[f];
        if (!(d->flags & flag)) continue;
        size_t bytes = a->n * (size_t)d->ncomp * d->elem_size;
        CHECK(bytes == 0 || memcmp(part_field_ptr(a, f), part_field_ptr(b, f), bytes) == 0,
              "%s: field %s differs", what, d->name);
    }
}

/* Even contiguous slices: rank r of p holds N / p particles, one more for r < N % p. */
static void check_even_slice(const struct part_store *s, long long ntot, MPI_Comm comm, const char *what)
{
    int r, p;
    err_mpi(MPI_Comm_rank(comm, &r));
    err_mpi(MPI_Comm_size(comm, &p));
    long long want = ntot / p + (r < ntot % p);
    CHECK((long long)s->n == want, "%s: slice of %zu particles, expected %lld", what, s->n, want);
}

static int count_tmp(const char *dir)
{
    DIR *dp = opendir(dir);
    int n = 0;
    struct dirent *de;
    while (dp && (de = readdir(dp))) {
        size_t len = strlen(de->d_name);
        n += len > 4 && strcmp(de->d_name + len - 4, ".tmp") == 0;
    }
    if (dp) closedir(dp);
    return n;
}

static void test_snapshot_uneven_counts(const char *dir, int dim)
{
    struct part_store s, r, all_w, all_r;
    struct err_msg e = {""};
    char path[512];
    snprintf(path, sizeof path, "%s/snap_%dd.h5", dir, dim);
    size_t n = rank == 1 ? 0 : (size_t)(50 + 37 * rank);
    fill_store(&s, n, dim);
    long long nl = (long long)n, ntot = 0;
    err_mpi(MPI_Allreduce(&nl, &ntot, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD));

    int rc = snap_write(path, &s, 0.5, 17, NULL, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "snap_write: %s", e.text);
    part_init(&r, 3);
    double t = 0;
    long step = 0;
    rc = snap_read(path, &r, &t, &step, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "snap_read: %s", e.text);
    CHECK(t == 0.5 && step == 17, "time %g step %ld", t, step);
    check_even_slice(&r, ntot, MPI_COMM_WORLD, "snapshot");
    gather_sorted(&s, &all_w, MPI_COMM_WORLD);
    gather_sorted(&r, &all_r, MPI_COMM_WORLD);
    compare(&all_w, &all_r, F_OUT, dim == 2 ? "snapshot 2-D" : "snapshot 3-D");
    if (rank == 0) CHECK(count_tmp(dir) == 0, "temporary files left in %s", dir);
    part_free(&s);
    part_free(&r);
    part_free(&all_w);
    part_free(&all_r);
}

/* A grid written with a snapshot (rank 0's values; the others pass a different array to
 * show that only rank 0's is used) reads back on rank 0 with serial HDF5: shape (ny, nx),
 * every value and the placement attributes exact; the particles still read back. */
static void test_snapshot_grid(const char *dir)
{
    struct part_store s, r;
    struct err_msg e = {""};
    char path[512];
    snprintf(path, sizeof path, "%s/snap_grid.h5", dir);
    fill_store(&s, (size_t)(20 + rank), 3);
    enum { NX = 7, NY = 5 };
    double v[NX * NY];
    for (int k = 0; k < NX * NY; k++) v[k] = rank == 0 ? 0.01 * k + 1.0 / 3.0 : -1.0;
    struct snap_grid g = {"pond_test", NX, NY, 0.25, -0.5, 0.01, 0.02, v, "m", "test grid"};
    int rc = snap_write_grids(path, &s, 1.5, 3, NULL, &g, 1, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "snap_write_grids: %s", e.text);
    part_init(&r, 3);
    rc = snap_read(path, &r, NULL, NULL, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "snap_read of a file with grids: %s", e.text);
    if (rank == 0 && rc == ISPH_OK) {
        hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
        hid_t d = f >= 0 ? H5Dopen2(f, "/grids/pond_test", H5P_DEFAULT) : -1;
        CHECK(d >= 0, "%s: no dataset /grids/pond_test", path);
        if (d >= 0) {
            hid_t sp = H5Dget_space(d);
            hsize_t dims[2] = {0, 0};
            CHECK(H5Sget_simple_extent_ndims(sp) == 2, "grid rank");
            H5Sget_simple_extent_dims(sp, dims, NULL);
            CHECK(dims[0] == NY && dims[1] == NX, "grid shape %llu x %llu", (unsigned long long)dims[0],
                  (unsigned long long)dims[1]);
            double back[NX * NY], want[NX * NY];
            for (int k = 0; k < NX * NY; k++) want[k] = 0.01 * k + 1.0 / 3.0;
            CHECK(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back) >= 0, "grid read");
            CHECK(memcmp(back, want, sizeof back) == 0, "grid values differ from rank 0's");
            const char *an[4] = {"x0", "y0", "cx", "cy"};
            const double av[4] = {0.25, -0.5, 0.01, 0.02};
            for (int k = 0; k < 4; k++) {
                double a = 0;
                hid_t at = H5Aopen(d, an[k], H5P_DEFAULT);
                CHECK(at >= 0 && H5Aread(at, H5T_NATIVE_DOUBLE, &a) >= 0 && a == av[k],
                      "grid attribute %s = %g (want %g)", an[k], a, av[k]);
                if (at >= 0) H5Aclose(at);
            }
            H5Sclose(sp);
            H5Dclose(d);
        }
        if (f >= 0) H5Fclose(f);
    }
    part_free(&s);
    part_free(&r);
}

static void test_checkpoint_any_rank_count(const char *dir)
{
    struct part_store s, r, all_w, all_r;
    struct snap_attrs st, back;
    struct err_msg e = {""};
    char path[512];
    snprintf(path, sizeof path, "%s/ckpt.h5", dir);
    size_t n = rank == 1 ? 0 : (size_t)(20 + 101 * rank);
    fill_store(&s, n, 2);
    long long nl = (long long)n, ntot = 0;
    err_mpi(MPI_Allreduce(&nl, &ntot, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD));
    snap_attrs_init(&st);
    CHECK(snap_attrs_set(&st, "time", 0.1 / 3, "s", &e) == ISPH_OK, "%s", e.text);
    CHECK(snap_attrs_set(&st, "mass_in", 7.0, "kg", &e) == ISPH_OK, "%s", e.text);

    int rc = snap_checkpoint_write(path, &s, &st, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "checkpoint write: %s", e.text);
    gather_sorted(&s, &all_w, MPI_COMM_WORLD);

    /* same number of ranks */
    part_init(&r, 3);
    rc = snap_checkpoint_read(path, &r, &back, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "checkpoint read: %s", e.text);
    check_even_slice(&r, ntot, MPI_COMM_WORLD, "checkpoint");
    double v = 0;
    CHECK(snap_attrs_get(&back, "time", &v, NULL, &e) == ISPH_OK && v == 0.1 / 3, "time %g", v);
    CHECK(back.n == 2, "%d state entries", back.n);
    gather_sorted(&r, &all_r, MPI_COMM_WORLD);
    compare(&all_w, &all_r, F_CKPT, "checkpoint on the same ranks");
    part_free(&r);
    part_free(&all_r);

    /* another number of ranks: rank 0 alone, and the odd ranks together */
    if (rank == 0) {
        part_init(&r, 3);
        rc = snap_checkpoint_read(path, &r, NULL, MPI_COMM_SELF, &e);
        CHECK(rc == ISPH_OK, "checkpoint read on 1 rank: %s", e.text);
        gather_sorted(&r, &all_r, MPI_COMM_SELF);
        compare(&all_w, &all_r, F_CKPT, "checkpoint on 1 rank");
        part_free(&r);
        part_free(&all_r);
    }
    MPI_Comm odd;
    err_mpi(MPI_Comm_split(MPI_COMM_WORLD, rank % 2, rank, &odd));
    if (rank % 2 == 1) {
        part_init(&r, 3);
        rc = snap_checkpoint_read(path, &r, NULL, odd, &e);
        CHECK(rc == ISPH_OK, "checkpoint read on odd ranks: %s", e.text);
        check_even_slice(&r, ntot, odd, "checkpoint on odd ranks");
        part_free(&r);
    }
    err_mpi(MPI_Comm_free(&odd));
    part_free(&s);
    part_free(&all_w);
}

static void test_all_ranks_empty(const char *dir)
{
    struct part_store s, r;
    struct err_msg e = {""};
    char path[512];
    snprintf(path, sizeof path, "%s/empty.h5", dir);
    part_init(&s, 3);
    CHECK(snap_write(path, &s, 0, 0, NULL, MPI_COMM_WORLD, &e) == ISPH_OK, "%s", e.text);
    part_init(&r, 3);
    CHECK(snap_read(path, &r, NULL, NULL, MPI_COMM_WORLD, &e) == ISPH_OK, "%s", e.text);
    CHECK(r.n == 0, "%zu particles read from an empty snapshot", r.n);
    part_free(&s);
    part_free(&r);
}

/* A failure returns on every rank with the same message (no hang, no abort). */
static void test_failure_is_reported_on_every_rank(const char *dir)
{
    struct part_store s;
    struct err_msg e = {""};
    char path[512];
    snprintf(path, sizeof path, "%s/no_such_dir/snap.h5", dir);
    fill_store(&s, rank == 1 ? 0 : 10, 3);
    int rc = snap_write(path, &s, 0, 0, NULL, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_ERR, "write into a missing folder succeeded");
    CHECK(strstr(e.text, path) != NULL, "message does not name the file: %s", e.text);
    char first[ERR_MSG_LEN];
    memcpy(first, e.text, sizeof first);
    err_mpi(MPI_Bcast(first, ERR_MSG_LEN, MPI_CHAR, 0, MPI_COMM_WORLD));
    CHECK(strcmp(first, e.text) == 0, "messages differ between ranks: %s", e.text);
    if (rank == 0) printf("    expected error: %s\n", e.text);
    part_free(&s);
}

int main(int argc, char **argv)
{
    char dir[256];
    mu_begin(&argc, &argv, "mpi_snapshot", &rank, &size, dir);

    test_snapshot_uneven_counts(dir, 3);
    test_snapshot_uneven_counts(dir, 2);
    test_snapshot_grid(dir);
    test_checkpoint_any_rank_count(dir);
    test_all_ranks_empty(dir);
    test_failure_is_reported_on_every_rank(dir);

    return mu_end("mpi_snapshot", dir);
}
