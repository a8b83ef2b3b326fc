/* probe.c - measurements at fixed points from the kernel sums of the fluid (see probe.h).
 *
 * The sums run over the fluid particles within the kernel support 2h of the point and over
 * the wall images the solver makes of them (wall.c: a mirror copy across the local wall
 * plane, its pressure continued hydrostatically into the wall, p' = p + rho0 g.(x' - x),
 * its velocity mirrored), never over boundary points or the inflow buffer. With the images
 * the kernel of a point on or near a wall is full, as in the water's interior:
 *  - level: the colour sum_j V_j W is 1 at a wet floor or wall and 1/2 at the free surface,
 *    so the search up the vertical starts at the floor point itself; without the images it
 *    is about 1/2 at a wet floor, and at the back wall of a dam break about 1/4 in the
 *    corner, where no threshold tells water from air;
 *  - pressure: the Shepard average of a hydrostatic field over a full kernel is its value at
 *    the point; over the fluid half alone it is the value at the half's centroid, about
 *    0.4 h inside the water: rho g 0.4 h too low on a floor, 7 % of the 3-D tank test's
 *    floor pressure at dx = 2 cm (tests/validate_probes.c measures both);
 *  - velocity: the normal component cancels with the images' at a wall (no flow through it)
 *    and the tangential one is the near-wall water's.
 *
 * Under MPI (probe_gather): each rank lists the entries it made (its owned particles and
 * their images and periodic copies, not the halo), rank 0 gathers them and sorts them by
 * key, and every sum runs in that order; the result is the same bit for bit on any number
 * of ranks, wherever the slab boundaries fall (tests/mpi_probe.c), and needs no halo. */
#include "probe.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"

#define PROBE_HALF 0.5 /* the colour at the free surface */
#define PROBE_BISECT 8 /* halvings of the step that brackets the surface: dz / 256 */

/* ---------------------------------------------------------------- gathering */

static int in_box(const struct probe_box *b, const double *x, int dim)
{
    for (int a = 0; a < dim; a++)
        if (!(x[a] >= b->lo[a] && x[a] <= b->hi[a])) return 0;
    return 1;
}

static int cmp_entry(const void *pa, const void *pb)
{
    const struct probe_entry *a = pa, *b = pb;
    if (a->box != b->box) return a->box < b->box ? -1 : 1;
    return (a->key > b->key) - (a->key < b->key);
}

/* This rank's entries inside the boxes into *out; returns their count. */
static size_t list_local(const struct part_store *s, const struct probe_box *box, int nbox,
                         struct probe_entry **out)
{
    const int dim = s->dim;
    /* the boxes' hull: most entries are outside it */
    struct probe_box hull = {{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
    for (int b = 0; b < nbox; b++)
        for (int a = 0; a < dim; a++) {
            hull.lo[a] = fmin(hull.lo[a], box[b].lo[a]);
            hull.hi[a] = fmax(hull.hi[a], box[b].hi[a]);
        }
    struct probe_entry *loc = NULL;
    size_t n = 0, cap = 0;
    for (size_t i = 0; i < s->n + s->n_ghost; i++) {
        if (i >= s->n && s->ghost_kind[i - s->n] == GK_HALO) continue; /* its own rank lists it */
        const double *x = s->pos + 3 * i;
        if (s->type[i] != PT_FLUID || !in_box(&hull, x, dim)) continue;
        for (int b = 0; b < nbox; b++) {
            if (!in_box(&box[b], x, dim)) continue;
            if (n == cap) {
                cap = cap ? 2 * cap : 256;
                loc = err_realloc(loc, cap * sizeof *loc);
            }
            struct probe_entry *e = &loc[n++];
            memset(e, 0, sizeof *e); /* the padding too: the bytes go over MPI */
            e->key = part_key(s, i);
            e->box = b;
            for (int k = 0; k < 3; k++) {
                e->x[k] = x[k];
                e->v[k] = s->vel[3 * i + k];
            }
            e->vol = s->mass[i] / s->rho[i];
            e->p = s->pres[i];
        }
    }
    *out = loc;
    return n;
}

size_t probe_gather(const struct part_store *s, const struct probe_box *box, int nbox, MPI_Comm comm,
                    struct probe_entry **out)
{
    int rank, size;
    err_mpi(MPI_Comm_rank(comm, &rank));
    err_mpi(MPI_Comm_size(comm, &size));
    struct probe_entry *loc = NULL;
    const size_t nloc = list_local(s, box, nbox, &loc);
    if (nloc > (size_t)INT32_MAX) err_fatal("probe_gather: %zu entries on one rank", nloc);
    int nl = (int)nloc, *cnt = NULL, *dsp = NULL;
    if (rank == 0) {
        cnt = err_calloc((size_t)size, sizeof *cnt);
        dsp = err_calloc((size_t)size, sizeof *dsp);
    }
    err_mpi(MPI_Gather(&nl, 1, MPI_INT, cnt, 1, MPI_INT, 0, comm));
    size_t tot = 0;
    if (rank == 0)
        for (int r = 0; r < size; r++) {
            if (tot + (size_t)cnt[r] > (size_t)INT32_MAX) err_fatal("probe_gather: more than 2^31 entries");
            dsp[r] = (int)tot;
            tot += (size_t)cnt[r];
        }
    MPI_Datatype et;
    err_mpi(MPI_Type_contiguous((int)sizeof(struct probe_entry), MPI_BYTE, &et));
    err_mpi(MPI_Type_commit(&et));
    struct probe_entry *all = rank == 0 ? err_calloc(tot + 1, sizeof *all) : NULL;
    static struct probe_entry none;
    err_mpi(MPI_Gatherv(nl ? loc : &none, nl, et, all, cnt, dsp, et, 0, comm));
    err_mpi(MPI_Type_free(&et));
    free(loc);
    free(cnt);
    free(dsp);
    if (rank == 0) qsort(all, tot, sizeof *all, cmp_entry);
    *out = all;
    return tot;
}

/* ---------------------------------------------------------------- kernel measures */

void probe_measure_init(struct probe_measure *pm, int dim, double h, double dx)
{
    kern_init(&pm->k, dim, h);
    pm->vert = dim - 1;
    pm->dz = 0.5 * dx;
}

/* Distance from x to entry e (m), or a value >= the support when it is beyond. */
static inline double dist(const struct probe_measure *pm, const struct probe_entry *e, const double x[3])
{
    double d2 = 0.0;
    for (int a = 0; a < pm->k.dim; a++) d2 += (x[a] - e->x[a]) * (x[a] - e->x[a]);
    return d2 < pm->k.support * pm->k.support ? sqrt(d2) : pm->k.support;
}

double probe_colour(const struct probe_measure *pm, const struct probe_entry *e, size_t n, const double x[3])
{
    double c = 0.0;
    for (size_t j = 0; j < n; j++) {
        const double r = dist(pm, &e[j], x);
        if (r < pm->k.support) c += e[j].vol * kern_w(&pm->k, r);
    }
    return c;
}

double probe_level(const struct probe_measure *pm, const struct probe_entry *e, size_t n, const double x[3])
{
    const int v = pm->vert;
    double top = -INFINITY; /* above top + 2h the colour is 0 */
    for (size_t j = 0; j < n; j++) top = fmax(top, e[j].x[v]);
    top += pm->k.support;
    double y[3] = {x[0], x[1], x[2]};
    const double z0 = x[v];
    double c = probe_colour(pm, e, n, y);
    long k = 0;
    /* the bottom of the lowest water above x: x itself when it is under water */
    while (c < PROBE_HALF) {
        if (!(y[v] <= top)) return 0.0;
        y[v] = z0 + (double)++k * pm->dz;
        c = probe_colour(pm, e, n, y);
    }
    /* its free surface: the first step above which the colour is below 1/2, halved */
    double zlo, clo;
    do {
        zlo = y[v], clo = c;
        y[v] = z0 + (double)++k * pm->dz;
        c = probe_colour(pm, e, n, y);
    } while (c >= PROBE_HALF);
    double zhi = y[v], chi = c;
    for (int i = 0; i < PROBE_BISECT; i++) {
        y[v] = 0.5 * (zlo + zhi);
        c = probe_colour(pm, e, n, y);
        if (c >= PROBE_HALF)
            zlo = y[v], clo = c;
        else
            zhi = y[v], chi = c;
    }
    return zlo + (clo - PROBE_HALF) / (clo - chi) * (zhi - zlo) - z0;
}

double probe_shepard(const struct probe_measure *pm, const struct probe_entry *e, size_t n, const double x[3],
                     double *p, double v[3])
{
    double w = 0.0, wp = 0.0, wv[3] = {0.0, 0.0, 0.0};
    for (size_t j = 0; j < n; j++) {
        const double r = dist(pm, &e[j], x);
        if (!(r < pm->k.support)) continue;
        const double f = e[j].vol * kern_w(&pm->k, r);
        w += f;
        wp += f * e[j].p;
        for (int a = 0; a < 3; a++) wv[a] += f * e[j].v[a];
    }
    *p = w > 0.0 ? wp / w : 0.0;
    for (int a = 0; a < 3; a++) v[a] = w > 0.0 ? wv[a] / w : NAN;
    return w;
}

/* ---------------------------------------------------------------- the scene's probes */

static int probe_width(const struct scene *sc, int q)
{
    return sc->probe[q].kind == PROBE_VELOCITY ? sc->dim : 1;
}

int probe_ncols(const struct scene *sc)
{
    int n = 0;
    for (int q = 0; q < sc->nprobe; q++) n += probe_width(sc, q);
    return n;
}

int probe_columns(const struct scene *sc, const char **cols, const char **units, char (*names)[PROBE_NAME])
{
    static const char *const comp[3] = {"vx_", "vy_", "vz_"};
    int c = 0;
    for (int q = 0; q < sc->nprobe; q++) {
        const struct scene_probe *pr = &sc->probe[q];
        for (int a = 0; a < probe_width(sc, q); a++) {
            const char *what = pr->kind == PROBE_LEVEL      ? "level_"
                               : pr->kind == PROBE_PRESSURE ? "p_"
                                                            : comp[a];
            snprintf(names[c], PROBE_NAME, "%s%s", what, pr->name);
            cols[c] = names[c];
            units[c++] = pr->kind == PROBE_LEVEL ? "m" : pr->kind == PROBE_PRESSURE ? "Pa" : "m/s";
        }
    }
    return c;
}

void probe_sample(const struct scene *sc, const struct part_store *s, MPI_Comm comm, double *v)
{
    if (!sc->nprobe) return;
    struct probe_measure pm;
    probe_measure_init(&pm, sc->dim, scene_h(sc), sc->dx);
    /* what reaches a point: the kernel support around it; a level's whole column above */
    struct probe_box *box = err_calloc((size_t)sc->nprobe, sizeof *box);
    for (int q = 0; q < sc->nprobe; q++) {
        for (int a = 0; a < 3; a++) {
            box[q].lo[a] = sc->probe[q].point[a] - pm.k.support;
            box[q].hi[a] = sc->probe[q].point[a] + pm.k.support;
        }
        if (sc->probe[q].kind == PROBE_LEVEL) box[q].hi[pm.vert] = INFINITY;
    }
    struct probe_entry *e = NULL;
    const size_t n = probe_gather(s, box, sc->nprobe, comm, &e);
    int rank;
    err_mpi(MPI_Comm_rank(comm, &rank));
    size_t first = 0;
    for (int q = 0, i = 0; q < sc->nprobe && rank == 0; q++) {
        size_t last = first;
        while (last < n && e[last].box == q) last++;
        const struct scene_probe *pr = &sc->probe[q];
        double p, u[3];
        if (pr->kind == PROBE_LEVEL) {
            v[i++] = probe_level(&pm, e + first, last - first, pr->point);
        } else {
            probe_shepard(&pm, e + first, last - first, pr->point, &p, u);
            if (pr->kind == PROBE_PRESSURE)
                v[i++] = p;
            else
                for (int a = 0; a < sc->dim; a++) v[i++] = u[a];
        }
        first = last;
    }
    free(e);
    free(box);
}
