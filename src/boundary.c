/* boundary.c - boundary-point store and its link-cell search (paper section 2.3).
 *
 * The grid (bnd_build_cells):
 *  1. Non-periodic axes: the grid starts one cell below lo and ends at least one cell above
 *     hi; positions are clamped to the first/last cell, so points and queries outside the
 *     box are still found (clamping is monotone and moves indices by at most what the
 *     geometry does, so two positions within one cell size stay in adjacent cells).
 *  2. Periodic axes: nc = floor((hi-lo)/cell) cells of size (hi-lo)/nc >= cell, exactly
 *     spanning [lo, hi); indices wrap and position differences use the minimum image.
 *     The per-axis size is not stored: it is period[a]/nc[a] (struct fixed by boundary.h).
 *  3. Counting sort of the point indices by cell into order[], cell_start[]; within a cell
 *     indices stay increasing, and ties in distance go to the lowest index.
 * Queries read the home cell first, then those of the 3^dim - 1 neighbours (all cells once
 * if a periodic axis has < 3) that can still hold a closer point; they never allocate. */
#include "boundary.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"

void bnd_init(struct bnd_points *b, int dim)
{
    memset(b, 0, sizeof *b);
    b->dim = dim;
    b->nc[0] = b->nc[1] = b->nc[2] = 1;
}

void bnd_free(struct bnd_points *b)
{
    free(b->pos);
    free(b->normal);
    free(b->wvel);
    free(b->surf);
    free(b->solid);
    free(b->tu);
    free(b->half);
    free(b->shut);
    free(b->cell_start);
    free(b->order);
    bnd_init(b, b->dim);
}

static void bnd_reserve(struct bnd_points *b, size_t n)
{
    if (n <= b->cap) return;
    size_t cap = b->cap ? b->cap : 256;
    while (cap < n) cap += cap / 2;
    b->pos = err_realloc(b->pos, cap * 3 * sizeof *b->pos);
    b->normal = err_realloc(b->normal, cap * 3 * sizeof *b->normal);
    b->wvel = err_realloc(b->wvel, cap * 3 * sizeof *b->wvel);
    b->surf = err_realloc(b->surf, cap * sizeof *b->surf);
    b->solid = err_realloc(b->solid, cap * sizeof *b->solid);
    b->tu = err_realloc(b->tu, cap * 3 * sizeof *b->tu);
    b->half = err_realloc(b->half, cap * 2 * sizeof *b->half);
    b->shut = err_realloc(b->shut, cap * sizeof *b->shut);
    b->cap = cap;
}

size_t bnd_add(struct bnd_points *b, const double p[3], const double n[3], const double wv[3],
               int surf, int solid)
{
    bnd_reserve(b, b->n + 1);
    size_t i = b->n++;
    for (int a = 0; a < 3; a++) {
        b->pos[3 * i + a] = p[a];
        b->normal[3 * i + a] = n[a];
        b->wvel[3 * i + a] = wv ? wv[a] : 0.0;
        b->tu[3 * i + a] = 0.0;
    }
    b->half[2 * i] = b->half[2 * i + 1] = 0.0;
    b->shut[i] = 0;
    b->surf[i] = surf;
    b->solid[i] = solid;
    return i;
}

void bnd_set_patch(struct bnd_points *b, size_t i, const double u[3], double hu, double hv)
{
    err_assert(i < b->n && hu >= 0.0 && hv >= 0.0);
    memcpy(b->tu + 3 * i, u, 3 * sizeof *u);
    b->half[2 * i] = hu;
    b->half[2 * i + 1] = hv;
    b->pmax = fmax(b->pmax, hypot(hu, hv));
}

void bnd_shut_sides(struct bnd_points *b, size_t i, unsigned bits)
{
    err_assert(i < b->n);
    b->shut[i] |= (uint8_t)(bits & 15u);
}

size_t bnd_add_copy(struct bnd_points *b, const struct bnd_points *src, size_t i)
{
    size_t j = bnd_add(b, src->pos + 3 * i, src->normal + 3 * i, src->wvel + 3 * i, src->surf[i], src->solid[i]);
    bnd_set_patch(b, j, src->tu + 3 * i, src->half[2 * i], src->half[2 * i + 1]);
    b->shut[j] = src->shut[i];
    return j;
}

/* Cell index of coordinate x along axis a (clamped or wrapped). inv = 1 / cell size. */
static inline int cell_coord(const struct bnd_points *b, int a, double x, double inv)
{
    int nc = b->nc[a];
    double t = floor((x - b->lo[a]) * inv);
    if (b->periodic[a]) {
        t = fmod(t, (double)nc);
        if (t < 0) t += nc;
        int i = (int)t;
        return i >= nc ? nc - 1 : i; /* guard fmod round-off */
    }
    if (!(t >= 0)) return 0; /* also catches NaN */
    if (t > nc - 1) return nc - 1;
    return (int)t;
}

/* Inverse cell size per axis. */
static inline void cell_inv(const struct bnd_points *b, double inv[3])
{
    for (int a = 0; a < 3; a++)
        inv[a] = b->periodic[a] ? b->nc[a] / b->period[a] : 1.0 / b->cell;
}

void bnd_build_cells(struct bnd_points *b, const double lo[3], const double hi[3], double cell,
                     const int periodic[3])
{
    err_assert(cell > 0 && (b->dim == 2 || b->dim == 3));
    free(b->cell_start);
    free(b->order);
    b->cell = cell;
    for (int a = 0; a < 3; a++) {
        b->periodic[a] = 0;
        b->period[a] = 0;
        if (a >= b->dim) {
            b->lo[a] = 0;
            b->nc[a] = 1;
            continue;
        }
        double len = hi[a] - lo[a];
        err_assert(len >= 0);
        if (periodic && periodic[a]) {
            err_assert(len > 0);
            double n = floor(len / cell * (1 + 1e-12)); /* 1e-12: exact multiples stay */
            if (n < 1) n = 1;
            err_assert(n < 1e9);
            b->periodic[a] = 1;
            b->period[a] = len;
            b->lo[a] = lo[a];
            b->nc[a] = (int)n;
        } else {
            double n = ceil(len / cell) + 2; /* one padding cell each side */
            err_assert(n < 1e9);
            b->lo[a] = lo[a] - cell;
            b->nc[a] = (int)n;
        }
    }
    size_t ncell = (size_t)b->nc[0] * (size_t)b->nc[1] * (size_t)b->nc[2];
    b->cell_start = err_calloc(ncell + 1, sizeof *b->cell_start);
    b->order = err_malloc((b->n ? b->n : 1) * sizeof *b->order);
    size_t *key = err_malloc((b->n ? b->n : 1) * sizeof *key);
    double inv[3];
    cell_inv(b, inv);
    for (size_t i = 0; i < b->n; i++) {
        const double *p = b->pos + 3 * i;
        size_t c = 0;
        for (int a = b->dim - 1; a >= 0; a--)
            c = c * (size_t)b->nc[a] + (size_t)cell_coord(b, a, p[a], inv[a]);
        key[i] = c;
        b->cell_start[c + 1]++;
    }
    for (size_t c = 0; c < ncell; c++) b->cell_start[c + 1] += b->cell_start[c];
    /* Fill in increasing index order: stable, so the lowest index comes first per cell. */
    size_t *fill = err_malloc((ncell ? ncell : 1) * sizeof *fill);
    memcpy(fill, b->cell_start, ncell * sizeof *fill);
    for (size_t i = 0; i < b->n; i++) b->order[fill[key[i]]++] = i;
    free(fill);
    free(key);
}

static inline int wrap(int i, int n)
{
    return i < 0 ? i + n : (i >= n ? i - n : i);
}

/* x - p with the minimum image on periodic axes; returns |x - p|^2. */
static inline double diff(const struct bnd_points *b, const double x[3], const double *p,
                          double d[3])
{
    double r2 = 0;
    for (int a = 0; a < b->dim; a++) {
        double t = x[a] - p[a];
        if (b->periodic[a]) {
            double L = b->period[a];
            if (t > 0.5 * L || t < -0.5 * L) t -= L * floor(t / L + 0.5);
        }
        d[a] = t;
        r2 += t * t;
    }
    for (int a = b->dim; a < 3; a++) d[a] = 0;
    return r2;
}

/* Where x (x - p = d) stands against point i's patch: its normal distance dn, and how far
 * its foot lies outside the patch along the tangents u and v = n x u (signed, 0 inside:
 * ou, ov), v returned. 0 if the point has no patch or b->edges is off. */
static int patch_offset(const struct bnd_points *b, size_t i, const double d[3], double *dn,
                        double *ou, double *ov, double v[3])
{
    const double *n = b->normal + 3 * i, *u = b->tu + 3 * i, *half = b->half + 2 * i;
    if (!b->edges || !(half[0] > 0.0)) return 0;
    v[0] = n[1] * u[2] - n[2] * u[1];
    v[1] = n[2] * u[0] - n[0] * u[2];
    v[2] = n[0] * u[1] - n[1] * u[0];
    double s = 0.0, tu = 0.0, tv = 0.0;
    for (int a = 0; a < 3; a++) {
        s += d[a] * n[a];
        tu += d[a] * u[a]; /* the tangential part of d: u, v are normal to n */
        tv += d[a] * v[a];
    }
    const double eu = fabs(tu) - half[0], ev = fabs(tv) - half[1];
    const unsigned shut = b->shut[i];
    const int su = tu > 0.0 ? 1 : 2, sv = tv > 0.0 ? 4 : 8; /* the side the foot is past */
    *dn = s;
    /* a foot on the line between two patches (where the guard leaves a particle in a
     * corner) may round to either: a millionth of the patch is not past it */
    *ou = eu > 1e-6 * half[0] && !(shut & su) ? copysign(eu, tu) : 0.0;
    *ov = ev > 1e-6 * half[1] && !(shut & sv) ? copysign(ev, tv) : 0.0;
    return 1;
}

/* Squared distance from x to point i's patch, on either side of it; to the point itself if
 * it has no patch. The ranking of candidates. */
static double patch_r2(const struct bnd_points *b, size_t i, const double d[3])
{
    double dn, ou, ov, v[3];
    if (!patch_offset(b, i, d, &dn, &ou, &ov, v)) return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    return dn * dn + ou * ou + ov * ov;
}

/* The hit of point i for x - p = d. On the fluid side, if the foot of x falls outside the
 * point's patch, the wall x sees is the edge of the surface, not the surface's plane
 * carried on past it: the distance is then the Euclidean one to the patch's rim and the
 * normal points from the rim to x. Without this a particle over a gap beside a bar's top,
 * or just past the brink of an opening, stood "on a floor" that is not there, and the
 * near-wall treatment (eq. 7-10, the guard) held it at that height (docs/inlet_status.md).
 * The patches of a face's grid tile the face, so their rims at a convex edge lie on the
 * edge, where those of the other face meet them: both faces give the same rim point and
 * normal. Behind the surface (dist <= 0) nothing changes: penetration tests and the guard's
 * push-out see the plane. */
static void fill_hit(const struct bnd_points *b, size_t i, const double d[3], struct bnd_hit *h)
{
    const double *n = b->normal + 3 * i, *u = b->tu + 3 * i;
    h->idx = (long)i;
    h->edge = 0;
    h->dist = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
    memcpy(h->delta, d, sizeof h->delta);
    memcpy(h->normal, n, sizeof h->normal);
    double dn, ou, ov, v[3];
    if (!patch_offset(b, i, d, &dn, &ou, &ov, v) || !(dn > 0.0) || (ou == 0.0 && ov == 0.0)) return;
    const double r = sqrt(dn * dn + ou * ou + ov * ov);
    for (int a = 0; a < 3; a++) h->normal[a] = (dn * n[a] + ou * u[a] + ov * v[a]) / r;
    h->dist = r;
    h->edge = 1;
}

static void no_hit(struct bnd_hit *h)
{
    memset(h, 0, sizeof *h);
    h->idx = -1;
}

/* The (up to 3^dim, distinct) cells around x, the home cell first, each with a lower bound
 * on |x - p|^2 for its points (0 for the home cell); returns how many. */
static int near_cells(const struct bnd_points *b, const double x[3], size_t cells[27],
                      double bound[27])
{
    double inv[3];
    int nax[3], ci[3][3];
    double cb[3][3];
    cell_inv(b, inv);
    for (int a = 0; a < 3; a++) {
        int nc = b->nc[a];
        nax[a] = 1;
        ci[a][0] = 0;
        cb[a][0] = 0;
        if (a >= b->dim) continue;
        int ic = cell_coord(b, a, x[a], inv[a]);
        ci[a][0] = ic;
        if (b->periodic[a] && nc < 3) { /* every cell once, no bound */
            for (int k = 1; k < nc; k++) {
                ci[a][nax[a]] = (ic + k) % nc;
                cb[a][nax[a]++] = 0;
            }
            continue;
        }
        /* Distances (m) from x to the lower and upper faces of its cell. */
        double t = (x[a] - b->lo[a]) * inv[a];
        if (b->periodic[a]) t -= nc * floor(t / nc);
        double dl = fmax(0, (t - ic) / inv[a]), du = fmax(0, (ic + 1 - t) / inv[a]);
        if (b->periodic[a] || ic > 0) {
            ci[a][nax[a]] = ic > 0 ? ic - 1 : nc - 1;
            cb[a][nax[a]++] = dl * dl;
        }
        if (b->periodic[a] || ic < nc - 1) {
            ci[a][nax[a]] = ic < nc - 1 ? ic + 1 : 0;
            cb[a][nax[a]++] = du * du;
        }
    }
    int nn = 0;
    for (int k = 0; k < nax[2]; k++)
        for (int j = 0; j < nax[1]; j++)
            for (int l = 0; l < nax[0]; l++) {
                cells[nn] = ((size_t)ci[2][k] * (size_t)b->nc[1] + (size_t)ci[1][j]) *
                                (size_t)b->nc[0] + (size_t)ci[0][l];
                /* 1 - 1e-9: round-off must never make a bound exceed a true distance. */
                bound[nn++] = (cb[2][k] + cb[1][j] + cb[0][l]) * (1 - 1e-9);
            }
    return nn;
}

static void check_query(const struct bnd_points *b, double rmax)
{
    err_assert(b->cell_start != NULL); /* bnd_build_cells not called */
    size_t ncell = (size_t)b->nc[0] * (size_t)b->nc[1] * (size_t)b->nc[2];
    err_assert(b->cell_start[ncell] == b->n); /* points added after the build */
    err_assert(rmax <= b->cell * (1 + 1e-12)); /* else 3^dim cells miss points */
}

/* The squared centre distance beyond which a point's patch cannot come within sqrt(r2)
 * of x: |x - p| - pmax bounds the distance to the patch from below (pmax is the largest
 * patch's half-diagonal) unless a side of the patch is shut; the margin covers round-off,
 * so no candidate that could tie is skipped. */
static inline double patch_lim2(const struct bnd_points *b, double r2)
{
    const double l = (sqrt(r2) + b->pmax) * (1 + 1e-9);
    return l * l;
}

void bnd_nearest(const struct bnd_points *b, const double x[3], double rmax, struct bnd_hit *hit)
{
    no_hit(hit);
    if (b->n == 0) return;
    check_query(b, rmax);
    double best = rmax * rmax, bd[3] = {0, 0, 0};
    size_t bi = (size_t)-1;
    size_t cells[27];
    double bound[27];
    int ncl = near_cells(b, x, cells, bound);
    for (int q = 0; q < ncl; q++) {
        /* a patch lies at most pmax nearer than its point; strict: an equal point may
         * still win the tie */
        const double lim = b->edges ? sqrt(best) + b->pmax : 0.0;
        if (bound[q] > (b->edges ? lim * lim : best)) continue;
        for (size_t s = b->cell_start[cells[q]]; s < b->cell_start[cells[q] + 1]; s++) {
            size_t i = b->order[s];
            double d[3];
            const double rc = diff(b, x, b->pos + 3 * i, d);
            /* a patch is no nearer than its point less pmax: points beyond the best by
             * more than that cannot win, and need no patch distance (patch distances were
             * 53 % of a step of runs/street.ini with edges before this test). Not for a
             * patch with a shut side: it reaches on along that side (patch_offset) */
            if (b->edges && !b->shut[i] && rc > patch_lim2(b, best)) continue;
            const double r2 = b->edges ? patch_r2(b, i, d) : rc;
            if (r2 < best || (r2 == best && i < bi)) {
                best = r2;
                bi = i;
                memcpy(bd, d, sizeof bd);
            }
        }
    }
    if (bi != (size_t)-1) fill_hit(b, bi, bd, hit);
}

/* Total order of candidates: distance, then index. */
static inline int closer(double r2a, long ia, double r2b, long ib)
{
    return r2a < r2b || (r2a == r2b && ia < ib);
}

int bnd_nearest_per_surface(const struct bnd_points *b, const double x[3], double rmax,
                            struct bnd_hit *hits, int max)
{
    if (b->n == 0 || max <= 0) return 0;
    check_query(b, rmax);
    double r2max = rmax * rmax;
    int nh = 0;
    /* Bounded list of the best `max` surfaces. An evicted surface was the worst in the list,
     * and the worst never grows afterwards, so if it comes back its new entry is already
     * below its old best: the running minimum per kept surface stays exact. */
    size_t cells[27];
    double bound[27];
    int ncl = near_cells(b, x, cells, bound);
    const double lim = (rmax + (b->edges ? b->pmax : 0.0)) * (rmax + (b->edges ? b->pmax : 0.0));
    /* the ranking distance of each kept hit (patch distance with edges), so that no
     * candidate recomputes it */
    double hr2[BND_MAX_HITS];
    err_assert(max <= BND_MAX_HITS);
    for (int q = 0; q < ncl; q++) {
        if (bound[q] > lim) continue;
        for (size_t sp = b->cell_start[cells[q]]; sp < b->cell_start[cells[q] + 1]; sp++) {
            size_t i = b->order[sp];
            double d[3];
            const double rc = diff(b, x, b->pos + 3 * i, d);
            int s = b->surf[i], k;
            for (k = 0; k < nh; k++)
                if (b->surf[hits[k].idx] == s) break;
            /* as in bnd_nearest: a point too far to beat its surface's hit (or rmax) */
            if (b->edges && !b->shut[i] && rc > patch_lim2(b, k < nh ? hr2[k] : r2max)) continue;
            const double r2 = b->edges ? patch_r2(b, i, d) : rc;
            if (r2 > r2max) continue;
            if (k < nh) {
                if (closer(r2, (long)i, hr2[k], hits[k].idx)) {
                    fill_hit(b, i, d, &hits[k]);
                    hr2[k] = r2;
                }
            } else if (nh < max) {
                hr2[nh] = r2;
                fill_hit(b, i, d, &hits[nh++]);
            } else {
                int w = 0;
                for (k = 1; k < nh; k++)
                    if (closer(hr2[w], hits[w].idx, hr2[k], hits[k].idx)) w = k;
                if (closer(r2, (long)i, hr2[w], hits[w].idx)) {
                    fill_hit(b, i, d, &hits[w]);
                    hr2[w] = r2;
                }
            }
        }
    }
    /* Insertion sort, nearest first (nh is small). */
    for (int k = 1; k < nh; k++) {
        struct bnd_hit t = hits[k];
        double r2 = hr2[k];
        int j = k - 1;
        while (j >= 0 && closer(r2, t.idx, hr2[j], hits[j].idx)) {
            hits[j + 1] = hits[j];
            hr2[j + 1] = hr2[j];
            j--;
        }
        hits[j + 1] = t;
        hr2[j + 1] = r2;
    }
    return nh;
}
