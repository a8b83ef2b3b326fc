/* mpi_faults.c - damaged and crafted checkpoints read collectively on 1, 2, 3 ranks.
 * Run: mpirun -n 1|2|3 [--oversubscribe] tests/bin/mpi_faults
 * A flipped byte in any dataset's data (found through HDF5's own chunk address), and a root
 * attribute of many values where one is read, make every rank return ISPH_ERR with the same
 * message naming the file and the dataset or attribute, whichever rank reads the damaged
 * rows; nobody hangs, nobody crashes. Exit status: number of failed checks (same on all ranks). */
#include <hdf5.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "errors.h"
#include "mpiutil.h"
#include "particles.h"
#include "snapshot.h"

static int rank, size;

/* Rank 0: copy src to dst and flip the byte in the middle of dataset ds's first chunk. */
static void damaged_copy(const char *src, const char *dst, const char *ds)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "cp %s %s", src, dst);
    CHECK(system(cmd) == 0, "%s", cmd);
    hid_t f = H5Fopen(dst, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, ds, H5P_DEFAULT), sp = H5Dget_space(d);
    haddr_t off = HADDR_UNDEF;
    hsize_t coords[2], size = 0;
    unsigned mask;
    CHECK(H5Dget_chunk_info(d, sp, 0, coords, &mask, &off, &size) >= 0, "%s: %s is not chunked", dst, ds);
    H5Sclose(sp);
    H5Dclose(d);
    H5Fclose(f);
    FILE *fp = fopen(dst, "r+b");
    const long at = (long)off + (long)size / 2;
    fseek(fp, at, SEEK_SET);
    int c = fgetc(fp);
    fseek(fp, at, SEEK_SET);
    fputc(c ^ 0x5a, fp);
    fclose(fp);
}

/* The read of path fails on every rank with one message holding want. */
static void refused_everywhere(const char *path, const char *want)
{
    struct part_store r;
    struct snap_attrs st;
    struct err_msg e = {""};
    part_init(&r, 3);
    int rc = snap_checkpoint_read(path, &r, &st, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_ERR, "%s read without error", path);
    CHECK(strstr(e.text, path) && strstr(e.text, want), "message does not name %s and %s: %s", path, want,
          e.text);
    char first[ERR_MSG_LEN];
    memcpy(first, e.text, sizeof first);
    err_mpi(MPI_Bcast(first, ERR_MSG_LEN, MPI_CHAR, 0, MPI_COMM_WORLD));
    CHECK(strcmp(first, e.text) == 0, "messages differ between ranks: %s", e.text);
    if (rank == 0) printf("    refused: %s\n", e.text);
    part_free(&r);
}

int main(int argc, char **argv)
{
    char dir[256], ck[300], bad[300];
    mu_begin(&argc, &argv, "mpi_faults", &rank, &size, dir);
    snprintf(ck, sizeof ck, "%s/ckpt.h5", dir);
    snprintf(bad, sizeof bad, "%s/bad.h5", dir);

    /* a checkpoint of 500 particles per rank, the state one attribute */
    struct part_store s;
    struct snap_attrs st;
    struct err_msg e = {""};
    part_init(&s, 3);
    const double zero[3] = {0, 0, 0};
    for (int i = 0; i < 500; i++) part_add(&s, zero, zero, 1000.0 + i, 1e-3, 500 * rank + i, 0);
    snap_attrs_init(&st);
    snap_attrs_set(&st, "time", 0.5, "s", &e);
    CHECK(snap_checkpoint_write(ck, &s, &st, MPI_COMM_WORLD, &e) == ISPH_OK, "%s", e.text);

    /* a damaged byte in every dataset in turn, in the middle rows (not rank 0's on 2 or 3) */
    for (int f = 0; f < part_nfields; f++) {
        if (!(part_fields[f].flags & F_CKPT)) continue;
        char ds[96];
        snprintf(ds, sizeof ds, "/particles/%s", part_fields[f].name);
        if (rank == 0) damaged_copy(ck, bad, ds);
        err_mpi(MPI_Barrier(MPI_COMM_WORLD));
        refused_everywhere(bad, ds);
    }

    /* format as 1000 strings: refused before any read into one */
    if (rank == 0) {
        char cmd[700];
        snprintf(cmd, sizeof cmd, "cp %s %s", ck, bad);
        CHECK(system(cmd) == 0, "%s", cmd);
        hid_t fl = H5Fopen(bad, H5F_ACC_RDWR, H5P_DEFAULT), t = H5Tcopy(H5T_C_S1);
        hsize_t n = 1000;
        H5Tset_size(t, H5T_VARIABLE);
        H5Adelete(fl, "format");
        hid_t sp = H5Screate_simple(1, &n, NULL),
              a = H5Acreate2(fl, "format", t, sp, H5P_DEFAULT, H5P_DEFAULT);
        const char **v = malloc(n * sizeof *v);
        for (hsize_t i = 0; i < n; i++) v[i] = "inletsph checkpoint";
        CHECK(H5Awrite(a, t, v) >= 0, "crafting format");
        free(v);
        H5Aclose(a);
        H5Sclose(sp);
        H5Tclose(t);
        H5Fclose(fl);
    }
    err_mpi(MPI_Barrier(MPI_COMM_WORLD));
    refused_everywhere(bad, "attribute format");
    part_free(&s);

    return mu_end("mpi_faults", dir);
}
