#ifndef ISPH_DECOMP_H
#define ISPH_DECOMP_H
/* Domain decomposition: which rank owns which part of the domain.
 *
 * The domain is cut across its main flow axis into slabs of one kernel support (2h)
 * width. METIS partitions the chain graph of the slabs (vertex weight: particles in the
 * slab, edge weight 1) into one part per rank. Where one slab alone holds more than a
 * rank's share (a drop shaft full of water), the slabs are cut once more, along the second
 * horizontal axis (2-D: the vertical), into columns, and METIS partitions the grid
 * graph of the columns; the same when too few slabs hold water to balance by slabs.
 * Slabs and columns beyond the domain box extend to infinity, so every point has an owner.
 * One rank is handled without METIS (METIS fails with one part).
 *
 * Every rank holds the same map (computed on rank 0 and broadcast), so the owner of a
 * position is a local lookup. Results do not depend on the map (cells.h, particles.h:
 * every sum runs in a global key order), so rebalancing changes speed, never the answer. */
#include <mpi.h>
#include <stddef.h>

#include "errors.h"
#include "particles.h"

struct decomp {
    MPI_Comm comm;
    int rank, nranks;
    int axis;          /* slab axis (0, 1, 2): the main flow direction */
    int axis2;         /* column axis (horizontal, != axis), or -1 in 1-D layouts */
    double lo[3];      /* low corner of column (0, 0) (m) */
    double w;          /* slab and column width (m): one kernel support */
    int ns;            /* slabs along axis */
    int nc_max;        /* columns along axis2 that the domain box can hold */
    int nc;            /* columns in use along axis2 (1 = slabs) */
    int *part;         /* ns * nc: rank of column (i, j) at i * nc + j */
    double threshold;  /* largest load imbalance accepted before repartitioning (1) */
    double imbalance;  /* max / mean - 1 of the ranks' loads at the last check (1) */
    long repartitions; /* partitions computed since set-up */
};

/* Slabs over the domain box [lo, hi] (m) across `axis` (0..2), columns along axis2 (-1:
 * none), width w (m); before the first decomp_partition, rank 0 owns everything. */
void decomp_init(struct decomp *d, MPI_Comm comm, int dim, const double lo[3], const double hi[3], int axis,
                 int axis2, double w, double threshold);
void decomp_free(struct decomp *d);

/* Slab / column index of a coordinate, clamped to the grid (beyond the box = the end one). */
int decomp_slab(const struct decomp *d, double x);
int decomp_column(const struct decomp *d, double y);
/* Rank owning position x (m). */
int decomp_owner(const struct decomp *d, const double x[3]);

/* Load per column over all ranks, in a fine map of ns * nc_max columns (collective): owned
 * particle a counts scale * weight[a] (weight NULL: 1 each). w must hold ns * nc_max
 * doubles. */
void decomp_load(const struct decomp *d, const struct part_store *s, const double *weight, double scale,
                 double *w);
/* New map from the load of decomp_load (collective, identical on every rank). Returns the
 * predicted imbalance (max / mean - 1). */
double decomp_partition(struct decomp *d, const double *load);
/* Imbalance of the ranks' loads (collective): max / mean - 1 (0 if all are 0). */
double decomp_imbalance(struct decomp *d, double load);

/* One line per rank-0 print: ranks, slabs or columns, particles per rank, imbalance. */
void decomp_describe(const struct decomp *d, size_t n_owned, char *buf, size_t len);

#endif
