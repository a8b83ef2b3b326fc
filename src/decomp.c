/* decomp.c - slabs and columns, partitioned by METIS (see decomp.h). */
#include "decomp.h"

#include <math.h>
#include <metis.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void decomp_init(struct decomp *d, MPI_Comm comm, int dim, const double lo[3], const double hi[3], int axis,
                 int axis2, double w, double threshold)
{
    memset(d, 0, sizeof *d);
    d->comm = comm;
    MPI_Comm_rank(comm, &d->rank);
    MPI_Comm_size(comm, &d->nranks);
    err_assert(axis >= 0 && axis < dim && w > 0.0);
    d->axis = axis;
    d->axis2 = axis2 >= 0 && axis2 < dim && axis2 != axis ? axis2 : -1;
    memcpy(d->lo, lo, sizeof d->lo);
    d->w = w;
    d->threshold = threshold;
    const double ns = ceil((hi[axis] - lo[axis]) / w);
    const double nc = d->axis2 >= 0 ? ceil((hi[d->axis2] - lo[d->axis2]) / w) : 1.0;
    if (ns * nc > 5e7) err_fatal("decomposition grid of %g x %g columns is too large", ns, nc);
    d->ns = ns < 1.0 ? 1 : (int)ns;
    d->nc_max = nc < 1.0 ? 1 : (int)nc;
    d->nc = 1;
    d->part = err_calloc((size_t)d->ns, sizeof *d->part); /* all on rank 0 until partitioned */
}

void decomp_free(struct decomp *d)
{
    free(d->part);
    memset(d, 0, sizeof *d);
}

static int clamp_index(double x, double lo, double w, int n)
{
    const double t = floor((x - lo) / w);
    return t < 0.0 ? 0 : t >= n ? n - 1 : (int)t;
}

int decomp_slab(const struct decomp *d, double x) { return clamp_index(x, d->lo[d->axis], d->w, d->ns); }

int decomp_column(const struct decomp *d, double y)
{
    return d->axis2 < 0 ? 0 : clamp_index(y, d->lo[d->axis2], d->w, d->nc_max);
}

int decomp_owner(const struct decomp *d, const double x[3])
{
    const int i = decomp_slab(d, x[d->axis]);
    const int j = d->nc > 1 ? decomp_column(d, x[d->axis2]) : 0;
    return d->part[(size_t)i * (size_t)d->nc + (size_t)j];
}

void decomp_load(const struct decomp *d, const struct part_store *s, const double *weight, double scale,
                 double *w)
{
    const size_t nf = (size_t)d->ns * (size_t)d->nc_max;
    double *loc = err_calloc(nf, sizeof *loc);
    for (size_t a = 0; a < s->n; a++) {
        const double *x = s->pos + 3 * a;
        const int j = d->axis2 < 0 ? 0 : decomp_column(d, x[d->axis2]);
        loc[(size_t)decomp_slab(d, x[d->axis]) * (size_t)d->nc_max + (size_t)j] +=
            scale * (weight ? weight[a] : 1.0);
    }
    MPI_Allreduce(loc, w, (int)nf, MPI_DOUBLE, MPI_SUM, d->comm);
    free(loc);
}

/* Largest part load over the mean, minus 1. */
static double predicted_imbalance(const double *load, const int *part, size_t nv, int np)
{
    double *pl = err_calloc((size_t)np, sizeof *pl), tot = 0.0, mx = 0.0;
    for (size_t v = 0; v < nv; v++) {
        pl[part[v]] += load[v];
        tot += load[v];
    }
    for (int p = 0; p < np; p++) mx = pl[p] > mx ? pl[p] : mx;
    free(pl);
    return tot > 0.0 ? mx / (tot / np) - 1.0 : 0.0;
}

/* Greedy contiguous split of a chain with no part above cap: returns the parts used.
 * A new part starts where the next loaded vertex would overflow the cap, or where the
 * loaded vertices left are no more than the parts still to come: then each of those gets
 * a part of its own. Without that reserve, a chain whose heaviest vertex sets the cap (one
 * slab fuller than the mean) would be packed into fewer parts than there are ranks and
 * leave the last ranks empty; with it no part is heavier (each loaded vertex alone is at
 * most the cap, which is at least the heaviest vertex) and every rank gets work while
 * there are loaded vertices for all. */
static int chain_fill(const double *load, size_t nv, int np, double cap, int *part)
{
    size_t loaded = 0; /* loaded vertices from v on */
    for (size_t v = 0; v < nv; v++) loaded += load[v] > 0.0;
    int p = 0;
    double acc = 0.0;
    for (size_t v = 0; v < nv; v++) {
        if (load[v] > 0.0) {
            if (acc > 0.0 && p + 1 < np && (acc + load[v] > cap || loaded <= (size_t)(np - 1 - p)))
                p++, acc = 0.0;
            loaded--;
        }
        acc += load[v];
        if (part) part[v] = p;
    }
    return acc > cap ? np + 1 : p + 1;
}

/* The contiguous split of a chain that minimises the heaviest part (bisection on the cap).
 * On the chain of slabs it is optimal among contiguous splits, which METIS's multilevel
 * heuristic is not; decomp_partition keeps the better of the two. */
static void chain_split(const double *load, size_t nv, int np, int *part)
{
    double lo = 0.0, hi = 0.0;
    for (size_t v = 0; v < nv; v++) {
        hi += load[v];
        lo = load[v] > lo ? load[v] : lo;
    }
    for (int it = 0; it < 60 && hi - lo > 1e-9 * (hi + 1.0); it++) {
        const double mid = 0.5 * (lo + hi);
        if (chain_fill(load, nv, np, mid, NULL) <= np)
            hi = mid;
        else
            lo = mid;
    }
    chain_fill(load, nv, np, hi, part);
}

/* METIS k-way partition of the ns x nc grid graph (4-neighbour), contiguous parts. */
static int metis_grid(const double *load, int ns, int nc, int np, double threshold, int *part)
{
    const idx_t nv = (idx_t)ns * nc;
    if (nv < np) return -1;
    idx_t *xadj = err_malloc(((size_t)nv + 1) * sizeof *xadj);
    idx_t *adj = err_malloc(4 * (size_t)nv * sizeof *adj);
    idx_t *vw = err_malloc((size_t)nv * sizeof *vw), *pt = err_malloc((size_t)nv * sizeof *pt);
    double tot = 0.0;
    for (idx_t v = 0; v < nv; v++) tot += load[v];
    /* integer weights: particles scaled up to ~1e9 in total (fits METIS's 32-bit idx_t,
     * and a few particles still outweigh the +1 that keeps every vertex weight positive) */
    const double sc = tot > 0.0 ? fmin(1e9 / tot, 1e4) : 1.0;
    idx_t m = 0;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < nc; j++) {
            const idx_t v = (idx_t)i * nc + j;
            xadj[v] = m;
            vw[v] = (idx_t)(load[v] * sc) + 1;
            if (i > 0) adj[m++] = v - nc;
            if (j > 0) adj[m++] = v - 1;
            if (j + 1 < nc) adj[m++] = v + 1;
            if (i + 1 < ns) adj[m++] = v + nc;
        }
    xadj[nv] = m;
    idx_t opt[METIS_NOPTIONS];
    METIS_SetDefaultOptions(opt);
    opt[METIS_OPTION_CONTIG] = 1;
    opt[METIS_OPTION_SEED] = 1;
    /* allowed imbalance in thousandths: half the rebalancing threshold, so that a fresh
     * partition leaves room before the next one is due */
    opt[METIS_OPTION_UFACTOR] = (idx_t)(500.0 * threshold) > 1 ? (idx_t)(500.0 * threshold) : 1;
    idx_t ncon = 1, npart = np, cut = 0;
    const int rc = METIS_PartGraphKway((idx_t[]){nv}, &ncon, xadj, adj, vw, NULL, NULL, &npart, NULL, NULL,
                                       opt, &cut, pt);
    for (idx_t v = 0; v < nv; v++) part[v] = (int)pt[v];
    free(xadj);
    free(adj);
    free(vw);
    free(pt);
    return rc == METIS_OK ? 0 : -1;
}

/* Slab map (nc = 1): the better of METIS and the optimal contiguous split. */
static double partition_slabs(const double *slab, size_t ns, int np, double threshold, int *part)
{
    const int ok = metis_grid(slab, (int)ns, 1, np, threshold, part) == 0;
    double imb = ok ? predicted_imbalance(slab, part, ns, np) : INFINITY;
    int *alt = err_malloc(ns * sizeof *alt);
    chain_split(slab, ns, np, alt);
    const double ia = predicted_imbalance(slab, alt, ns, np);
    if (ia < imb) {
        memcpy(part, alt, ns * sizeof *part);
        imb = ia;
    }
    free(alt);
    return imb;
}

double decomp_partition(struct decomp *d, const double *load)
{
    const int np = d->nranks;
    const size_t ns = (size_t)d->ns, ncm = (size_t)d->nc_max;
    double *slab = err_calloc(ns, sizeof *slab);
    for (size_t i = 0; i < ns; i++)
        for (size_t j = 0; j < ncm; j++) slab[i] += load[i * ncm + j];
    int nc = 1, *part = err_calloc(ns, sizeof *part);
    double imb = 0.0;
    if (d->rank == 0 && np > 1) {
        imb = partition_slabs(slab, ns, np, d->threshold, part);
        /* columns only where slabs cannot balance the load (a slab too heavy for a rank,
         * or too few loaded slabs): slabs keep the halo small */
        if (imb > d->threshold && ncm > 1) {
            int *pc = err_malloc(ns * ncm * sizeof *pc);
            double ic = INFINITY;
            if (metis_grid(load, d->ns, (int)ncm, np, d->threshold, pc) == 0)
                ic = predicted_imbalance(load, pc, ns * ncm, np);
            if (ic < imb) {
                free(part);
                part = pc;
                imb = ic;
                nc = (int)ncm;
            } else {
                free(pc);
            }
        }
    }
    MPI_Bcast(&nc, 1, MPI_INT, 0, d->comm);
    if (d->rank != 0 && nc > 1) part = err_realloc(part, ns * (size_t)nc * sizeof *part);
    MPI_Bcast(part, (int)(ns * (size_t)nc), MPI_INT, 0, d->comm);
    MPI_Bcast(&imb, 1, MPI_DOUBLE, 0, d->comm);
    free(d->part);
    d->part = part;
    d->nc = nc;
    d->repartitions++;
    free(slab);
    return imb;
}

double decomp_imbalance(struct decomp *d, double load)
{
    /* one collective for both the maximum and the sum */
    double *all = err_malloc((size_t)d->nranks * sizeof *all), mx = 0.0, tot = 0.0;
    MPI_Allgather(&load, 1, MPI_DOUBLE, all, 1, MPI_DOUBLE, d->comm);
    for (int r = 0; r < d->nranks; r++) {
        tot += all[r];
        mx = all[r] > mx ? all[r] : mx;
    }
    free(all);
    d->imbalance = tot > 0.0 ? mx / (tot / d->nranks) - 1.0 : 0.0;
    return d->imbalance;
}

void decomp_describe(const struct decomp *d, size_t n_owned, char *buf, size_t len)
{
    long long n = (long long)n_owned;
    long long *all = d->rank == 0 ? err_malloc((size_t)d->nranks * sizeof *all) : NULL;
    MPI_Gather(&n, 1, MPI_LONG_LONG, all, 1, MPI_LONG_LONG, 0, d->comm);
    if (d->rank != 0) {
        if (len) buf[0] = '\0';
        return;
    }
    long long tot = 0, mx = 0;
    for (int r = 0; r < d->nranks; r++) {
        tot += all[r];
        mx = all[r] > mx ? all[r] : mx;
    }
    int o = snprintf(buf, len, "%d rank%s, %d %s of %.3g m across %c, particles per rank:", d->nranks,
                     d->nranks > 1 ? "s" : "", d->ns * d->nc, d->nc > 1 ? "columns" : "slabs", d->w,
                     "xyz"[d->axis]);
    for (int r = 0; r < d->nranks && r < 16 && o > 0 && (size_t)o < len; r++)
        o += snprintf(buf + o, len - (size_t)o, " %lld", all[r]);
    if (d->nranks > 16 && o > 0 && (size_t)o < len) o += snprintf(buf + o, len - (size_t)o, " ...");
    if (o > 0 && (size_t)o < len)
        snprintf(buf + o, len - (size_t)o, ", imbalance %.1f %%",
                 tot > 0 ? 100.0 * ((double)mx / ((double)tot / d->nranks) - 1.0) : 0.0);
    free(all);
}
