/* sizing.c - what a run on N ranks holds at set-up, from one process (see sizing.h).
 *
 * For each rank count N:
 *  1. map: the load of the initial water (each fluid particle weighted as sim_setup
 *     weights its lattice point, balance_weight) partitioned for N parts;
 *  2. holders: every entry of the one-process set-up (owned particles, wall images,
 *     periodic copies) is held by the owner of its particle;
 *  3. halo: halo_targets of each entry for its holder, counted per receiving rank, and
 *     the (sender, receiver) pairs, counted once each;
 *  4. migration partners: the ranks owning a slab or column next to one of the rank's
 *     own (a particle moves less than a support per step);
 *  5. boundary points: those within four supports of the rank's slabs or columns (the
 *     reach of sim.c's filter), counted from a histogram per column of the map;
 *  6. memory: this process's bytes per entry, per owned particle's neighbour list and
 *     per boundary point, times the rank's counts. */
#include "sizing.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

/* What one rank holds. */
struct size_rank {
    long owned, ghosts; /* particles, and its own ghosts (wall images, periodic copies) */
    long halo;          /* halo entries received */
    long bpts;          /* boundary points kept */
    int to, from, mig;  /* ranks it sends halo entries to, receives them from, migrates to */
    int partners;       /* distinct ranks it exchanges with, all three exchanges */
};

/* Bytes of one process's set-up, per unit, for the memory of a rank. */
struct size_bytes {
    double entry, owned, bpoint;
};

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Pairs (a, b) encoded a * N + b: a growing list. */
struct pairs {
    int64_t *v;
    size_t n, cap;
};

static void pairs_put(struct pairs *p, int64_t x)
{
    if (p->n == p->cap) {
        p->cap = 2 * p->cap + 1024;
        p->v = err_realloc(p->v, p->cap * sizeof *p->v);
    }
    p->v[p->n++] = x;
}

/* Sort and count each distinct pair once: cnt_a[a]++ and cnt_b[b]++ (either may be NULL). */
static void pairs_count(struct pairs *p, int N, int *cnt_a, int *cnt_b)
{
    qsort(p->v, p->n, sizeof *p->v, cmp_i64);
    for (size_t q = 0; q < p->n; q++) {
        if (q > 0 && p->v[q] == p->v[q - 1]) continue;
        if (cnt_a) cnt_a[p->v[q] / N]++;
        if (cnt_b) cnt_b[p->v[q] % N]++;
    }
}

/* Step 1: the map of N ranks, into d (decomp_free it). */
static void size_map(const struct sim *m, int N, struct decomp *d)
{
    const struct scene *sc = m->sc;
    decomp_init(d, MPI_COMM_SELF, sc->dim, sc->lo, sc->hi, m->dec.axis, m->dec.axis2, m->dec.w,
                m->dec.threshold);
    d->nranks = N; /* partitioned for N parts on this one process */
    const size_t nf = (size_t)d->ns * (size_t)d->nc_max;
    double *w = err_malloc((m->s.n + 1) * sizeof *w), *load = err_malloc(nf * sizeof *load);
    for (size_t a = 0; a < m->s.n; a++)
        w[a] = m->s.type[a] == PT_FLUID ? balance_weight(m, m->s.wdist[a]) : 0.0;
    decomp_load(d, &m->s, w, 1.0, load);
    decomp_partition(d, load);
    free(w);
    free(load);
}

/* The particle an entry belongs to (a copy of a copy: followed to the particle). */
static size_t root_of(const struct part_store *s, size_t e)
{
    while (e >= s->n) e = (size_t)s->ghost_src[e - s->n];
    return e;
}

/* Steps 2 and 3. */
static void size_halo(const struct sim *m, const struct decomp *d, struct size_rank *r, struct pairs *all)
{
    const struct part_store *s = &m->s;
    const int N = d->nranks;
    int *tg = err_malloc((size_t)N * sizeof *tg), *to = err_calloc((size_t)N, sizeof *to);
    int *from = err_calloc((size_t)N, sizeof *from);
    struct pairs p = {0};
    for (size_t e = 0; e < s->n + s->n_ghost; e++) {
        const int hold = decomp_owner(d, s->pos + 3 * root_of(s, e));
        if (e < s->n)
            r[hold].owned++;
        else
            r[hold].ghosts++;
        const size_t nt = halo_targets(&m->halo, d, s->pos + 3 * e, hold, tg);
        for (size_t q = 0; q < nt; q++) {
            r[tg[q]].halo++;
            pairs_put(&p, (int64_t)hold * N + tg[q]);
        }
    }
    pairs_count(&p, N, to, from);
    for (int k = 0; k < N; k++) {
        r[k].to = to[k];
        r[k].from = from[k];
    }
    for (size_t q = 0; q < p.n; q++) {
        pairs_put(all, p.v[q]);
        pairs_put(all, (p.v[q] % N) * N + p.v[q] / N);
    }
    free(p.v);
    free(tg);
    free(to);
    free(from);
}

/* Step 4. */
static void size_migration(const struct sim *m, const struct decomp *d, struct size_rank *r,
                           struct pairs *all)
{
    const int N = d->nranks, ns = d->ns, nc = d->nc, wrap = m->sc->periodic[d->axis];
    int *mig = err_calloc((size_t)N, sizeof *mig);
    struct pairs p = {0};
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < nc; j++) {
            const int a = d->part[(size_t)i * nc + j];
            const int in = i + 1 < ns ? i + 1 : wrap ? 0 : -1;
            const int nb[2] = {in >= 0 ? d->part[(size_t)in * nc + j] : a,
                               j + 1 < nc ? d->part[(size_t)i * nc + j + 1] : a};
            for (int q = 0; q < 2; q++)
                if (nb[q] != a) {
                    pairs_put(&p, (int64_t)a * N + nb[q]);
                    pairs_put(&p, (int64_t)nb[q] * N + a);
                }
        }
    pairs_count(&p, N, mig, NULL);
    for (int k = 0; k < N; k++) r[k].mig = mig[k];
    for (size_t q = 0; q < p.n; q++) pairs_put(all, p.v[q]);
    free(p.v);
    free(mig);
}

/* Step 5 for one set of points: each rank's count of points in the columns within
 * `margin` (m) of its own, added to r[].bpts. */
static void size_points(const struct sim *m, const struct decomp *d, const struct bnd_points *b,
                        double margin, struct size_rank *r)
{
    const int ns = d->ns, ncm = d->nc_max, nc = d->nc, wrap = m->sc->periodic[d->axis];
    const size_t nf = (size_t)ns * (size_t)ncm;
    long *hist = err_calloc(nf, sizeof *hist);
    for (size_t i = 0; i < b->n; i++) {
        const double *x = b->pos + 3 * i;
        hist[(size_t)decomp_slab(d, x[d->axis]) * ncm +
             (size_t)decomp_column(d, x[d->axis2 < 0 ? 0 : d->axis2])]++;
    }
    /* a slab map keeps every column of the slabs within reach, a column map the columns
     * within reach of its own; stamp[c] = rank + 1 once c is counted for that rank */
    const int k = (int)ceil(margin / d->w), kc = nc > 1 ? k : ncm;
    int *stamp = err_calloc(nf, sizeof *stamp);
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < nc; j++) {
            const int owner = d->part[(size_t)i * nc + j], jc = nc > 1 ? j : 0;
            for (int di = -k; di <= k; di++) {
                int ii = i + di;
                if (wrap) ii = (ii % ns + ns) % ns;
                if (ii < 0 || ii >= ns) continue;
                for (int jj = jc - kc; jj <= jc + kc; jj++) {
                    if (jj < 0 || jj >= ncm) continue;
                    const size_t c = (size_t)ii * ncm + (size_t)jj;
                    if (stamp[c] == owner + 1) continue;
                    stamp[c] = owner + 1;
                    r[owner].bpts += hist[c];
                }
            }
        }
    free(stamp);
    free(hist);
}

/* One table row for N ranks. */
static void size_row(const struct sim *m, const struct size_bytes *by, int N, FILE *out)
{
    struct decomp d;
    size_map(m, N, &d);
    struct size_rank *r = err_calloc((size_t)N, sizeof *r);
    struct pairs all = {0};
    size_halo(m, &d, r, &all);
    size_migration(m, &d, r, &all);
    int *partners = err_calloc((size_t)N, sizeof *partners);
    pairs_count(&all, N, partners, NULL);
    const double S = m->kern.support;
    size_points(m, &d, &m->bp, 4.0 * S, r);
    if (m->sp.eddy && m->sp.mixing) size_points(m, &d, &m->bp_far, m->sc->mixing_length_max + 2.0 * S, r);
    long omin = r[0].owned, omax = 0, hmax = 0, bmax = 0, osum = 0, hsum = 0;
    int pmax = 0, msgmax = 0;
    double memmax = 0.0, memsum = 0.0, fmax = 0.0;
    for (int k = 0; k < N; k++) {
        const struct size_rank *q = &r[k];
        omin = q->owned < omin ? q->owned : omin;
        omax = q->owned > omax ? q->owned : omax;
        hmax = q->halo > hmax ? q->halo : hmax;
        bmax = q->bpts > bmax ? q->bpts : bmax;
        osum += q->owned;
        hsum += q->halo;
        if (q->owned > 0 && (double)q->halo / q->owned > fmax) fmax = (double)q->halo / q->owned;
        pmax = partners[k] > pmax ? partners[k] : pmax;
        /* per step: the halo build's counts and data and the velocity refresh to each
         * halo destination, the migration's counts and data to each neighbour */
        const int msg = 3 * q->to + 2 * q->mig;
        msgmax = msg > msgmax ? msg : msgmax;
        const double mem = by->entry * (double)(q->owned + q->ghosts + q->halo) +
                           by->owned * (double)q->owned + by->bpoint * (double)q->bpts;
        memmax = mem > memmax ? mem : memmax;
        memsum += mem;
    }
    const double mean = (double)osum / N;
    char map[48];
    snprintf(map, sizeof map, "%d %s", d.ns * d.nc, d.nc > 1 ? "columns" : "slabs");
    fprintf(out,
            "  %5d  %-13s %8ld %9.0f %8ld  %6.1f %%  %9.0f %8ld  %6.2f %% %6.2f %%  %8d  %9d  %10ld  %10.1f "
            "%9.2f\n",
            N, map, omin, mean, omax, mean > 0 ? 100.0 * (omax / mean - 1.0) : 0.0, (double)hsum / N, hmax,
            osum > 0 ? 100.0 * hsum / osum : 0.0, 100.0 * fmax, pmax, msgmax, bmax, memmax / 1048576.0,
            memsum / 1073741824.0);
    if (N <= 16) {
        fprintf(out, "  %5s  halo entries per rank:", "");
        for (int k = 0; k < N; k++) fprintf(out, " %ld", r[k].halo);
        fprintf(out, "\n");
    }
    free(partners);
    free(all.v);
    free(r);
    decomp_free(&d);
}

int sizing_report(const struct scene *sc, const int *nranks, int n, FILE *out, struct err_msg *e)
{
    static struct sim m;
    if (sim_setup(&m, sc, MPI_COMM_SELF, e) != ISPH_OK) return ISPH_ERR;
    const struct part_store *s = &m.s;
    long nfluid = 0;
    for (size_t a = 0; a < s->n; a++) nfluid += s->type[a] == PT_FLUID;
    /* bytes per unit from this set-up: the field list per entry (owned, ghost or halo),
     * the neighbour list and cells per owned particle, the boundary points */
    const size_t nbp = m.bp.n + m.bp_far.n;
    struct size_bytes by = {(double)part_bytes_per_particle(), 0.0, 0.0};
    if (s->n)
        by.owned = (double)(sim_memory(&m) - s->cap * part_bytes_per_particle() - bnd_bytes(&m.bp) -
                            bnd_bytes(&m.bp_far)) /
                   (double)s->n;
    if (nbp) by.bpoint = (double)(bnd_bytes(&m.bp) + bnd_bytes(&m.bp_far)) / (double)nbp;
    fprintf(out,
            "inletsph: sizing '%s' (%s): %zu particles (%ld fluid), %zu ghosts, %zu boundary points, "
            "neighbours/particle %.1f\n"
            "  per rank at set-up, from the map a run on N ranks makes; memory from %.0f bytes per entry, "
            "%.0f per owned particle (neighbour list, cells), %.0f per boundary point:\n",
            sc->name, sc->file, s->n, nfluid, s->n_ghost, m.bp.n, nlist_mean(&m.nl), by.entry, by.owned,
            by.bpoint);
    fprintf(out, "  %5s  %-13s %8s %9s %8s  %8s  %9s %8s  %8s %8s  %8s  %9s  %10s  %10s %9s\n", "ranks",
            "map", "min", "mean", "max", "imbal.", "halo mean", "max", "halo %", "max %", "partners",
            "msgs/step", "bpoints max", "MiB max", "GiB all");
    for (int k = 0; k < n; k++) size_row(&m, &by, nranks[k], out);
    fprintf(out,
            "  particles and halo entries per rank; halo %% = all halo entries / all particles, max %% the "
            "highest rank's; partners, msgs/step (sent; halo build and refresh, migration) and boundary "
            "points: the highest rank's\n");
    sim_free(&m);
    return ISPH_OK;
}
