#ifndef ISPH_MPIUTIL_H
#define ISPH_MPIUTIL_H
/* Helpers of the MPI test programs (tests/mpi_*.c): a check macro that counts failures
 * per rank, the start and end every program shares (MPI, a temporary folder, the summed
 * result), and gathering every rank's particles to rank 0 in id order. */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

#include "errors.h"
#include "particles.h"

static int failures;

#define CHECK(cond, ...)                                                         \
    do {                                                                         \
        if (!(cond)) {                                                           \
            failures++;                                                          \
            int r_;                                                              \
            MPI_Comm_rank(MPI_COMM_WORLD, &r_);                                  \
            printf("[rank %d] FAIL %s:%d: %s: ", r_, __FILE__, __LINE__, #cond); \
            printf(__VA_ARGS__);                                                 \
            printf("\n");                                                        \
            fflush(stdout);                                                      \
        }                                                                        \
    } while (0)

/* Start of an MPI test program `name`: MPI up, this rank and the size, and a fresh folder
 * /tmp/inletsph_<name>_XXXXXX made by rank 0 whose name every rank gets in dir. */
static inline void mu_begin(int *argc, char ***argv, const char *name, int *rank, int *size, char dir[256])
{
    err_mpi(MPI_Init(argc, argv));
    err_mpi(MPI_Comm_rank(MPI_COMM_WORLD, rank));
    err_mpi(MPI_Comm_size(MPI_COMM_WORLD, size));
    snprintf(dir, 256, "/tmp/inletsph_%s_XXXXXX", name);
    if (*rank == 0 && !mkdtemp(dir)) err_fatal("mkdtemp failed");
    err_mpi(MPI_Bcast(dir, 256, MPI_CHAR, 0, MPI_COMM_WORLD));
}

/* End of the program begun by mu_begin: the failed checks summed over the ranks, the folder
 * and all in it removed, one line printed by rank 0, MPI down. Returns the exit
 * status, the same on every rank: the number of failed checks (at most 100). */
static inline int mu_end(const char *name, const char *dir)
{
    int rank, size, total = 0;
    err_mpi(MPI_Comm_rank(MPI_COMM_WORLD, &rank));
    err_mpi(MPI_Comm_size(MPI_COMM_WORLD, &size));
    err_mpi(MPI_Allreduce(&failures, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD));
    if (rank == 0) {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd) != 0) printf("could not remove %s\n", dir);
        printf("%s on %d rank(s): %s (%d failed checks)\n", name, size, total ? "FAILED" : "passed", total);
    }
    err_mpi(MPI_Finalize());
    return total > 100 ? 100 : total;
}

struct mu_pair {
    int64_t id;
    size_t idx;
};
static inline int mu_cmp_pair(const void *a, const void *b)
{
    const int64_t x = ((const struct mu_pair *)a)->id, y = ((const struct mu_pair *)b)->id;
    return (x > y) - (x < y);
}

/* All particles of comm on its rank 0 (sorted by id); other ranks get an empty store. */
static inline void gather_sorted(const struct part_store *s, struct part_store *all, MPI_Comm comm)
{
    int r, p;
    err_mpi(MPI_Comm_rank(comm, &r));
    err_mpi(MPI_Comm_size(comm, &p));
    int n = (int)s->n, *counts = calloc((size_t)p, sizeof *counts);
    int *displs = calloc((size_t)p, sizeof *displs);
    err_mpi(MPI_Gather(&n, 1, MPI_INT, counts, 1, MPI_INT, 0, comm));
    int ntot = 0;
    for (int k = 0; k < p; k++) ntot += counts[k];
    part_init(all, s->dim);
    if (r == 0) {
        const double zero[3] = {0, 0, 0};
        for (int i = 0; i < ntot; i++) part_add(all, zero, zero, 0, 0, 0, 0);
    }
    for (int f = 0; f < part_nfields; f++) {
        const struct part_field_desc *d = &part_fields[f];
        int row = (int)(d->elem_size * (size_t)d->ncomp), off = 0;
        int *bc = calloc((size_t)p, sizeof *bc);
        for (int k = 0; k < p; k++) {
            bc[k] = counts[k] * row;
            displs[k] = off;
            off += bc[k];
        }
        static char dummy;
        void *src = s->n ? part_field_ptr(s, f) : &dummy;
        void *dst = r == 0 && ntot ? part_field_ptr(all, f) : &dummy;
        err_mpi(MPI_Gatherv(src, n * row, MPI_BYTE, dst, bc, displs, MPI_BYTE, 0, comm));
        free(bc);
    }
    if (r == 0 && ntot > 1) {
        /* sort by id */
        size_t *perm = malloc((size_t)ntot * sizeof *perm);
        struct mu_pair *pr = malloc((size_t)ntot * sizeof *pr);
        for (int i = 0; i < ntot; i++) pr[i] = (struct mu_pair){all->id[i], (size_t)i};
        qsort(pr, (size_t)ntot, sizeof *pr, mu_cmp_pair);
        for (int i = 0; i < ntot; i++) perm[i] = pr[i].idx;
        free(pr);
        part_permute(all, perm);
        free(perm);
    }
    free(counts);
    free(displs);
}

#endif
