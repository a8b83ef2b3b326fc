/* cells.c - link cells (counting sort by cell) and CSR neighbour lists. */
#include "cells.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"

#ifdef __AVX2__
#include <immintrin.h>
/* lane permutations that move the kept lanes of a 4-lane mask to the front: as 32-bit
 * lane indices for int32 (perm4) and for doubles taken as pairs of 32-bit lanes (perm8) */
static int32_t perm4[16][8], perm8[16][8];
static int perm_ready;
static void perm_init(void)
{
    if (perm_ready) return;
    for (int msk = 0; msk < 16; msk++) {
        int o = 0;
        for (int k = 0; k < 8; k++) perm4[msk][k] = perm8[msk][k] = 0;
        for (int lane = 0; lane < 4; lane++)
            if (msk & (1 << lane)) {
                perm4[msk][o] = lane;
                perm8[msk][2 * o] = 2 * lane;
                perm8[msk][2 * o + 1] = 2 * lane + 1;
                o++;
            }
    }
    perm_ready = 1;
}
#endif

void cells_init(struct cells *c, int dim)
{
    memset(c, 0, sizeof *c);
    c->dim = dim;
}

void cells_free(struct cells *c)
{
    free(c->start);
    free(c->order);
    free(c->key);
    free(c->oid);
    free(c->ox);
    int dim = c->dim;
    memset(c, 0, sizeof *c);
    c->dim = dim;
}

/* Grid over the bounding box of entries [0, n) with one empty layer around it. */
static void grid_setup(struct cells *c, const struct part_store *s, size_t n, double size)
{
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        lo[k] = n ? INFINITY : 0.0;
        hi[k] = n ? -INFINITY : 0.0;
    }
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < c->dim; k++) {
            double x = s->pos[3 * i + k];
            if (x < lo[k]) lo[k] = x;
            if (x > hi[k]) hi[k] = x;
        }
    c->size = size;
    size_t ncell = 1;
    for (int k = 0; k < 3; k++) {
        if (k < c->dim) {
            /* one empty layer of cells around the box, on the shared lattice */
            const double ilo = floor(lo[k] / size) - 1.0, ihi = floor(hi[k] / size) + 1.0;
            const double nk = ihi - ilo + 1.0;
            if (nk > 1e7 || fabs(ilo) > 1e9) err_fatal("cell grid too large along axis %d (%g cells)", k, nk);
            c->off[k] = (int)ilo;
            c->nc[k] = (int)nk;
            c->lo[k] = ilo * size;
        } else {
            c->off[k] = 0;
            c->lo[k] = 0.0;
            c->nc[k] = 1;
        }
        ncell *= (size_t)c->nc[k];
    }
    if (ncell > (size_t)1 << 31) err_fatal("cell grid of %zu cells is too large", ncell);
    c->ncell = ncell;
    if (c->cap_cell < ncell + 1) {
        c->start = err_realloc(c->start, (ncell + 1) * sizeof *c->start);
        c->cap_cell = ncell + 1;
    }
    if (c->cap_key < n) {
        c->key = err_realloc(c->key, n * sizeof *c->key);
        c->cap_key = n;
    }
    if (c->cap_order < n) {
        c->order = err_realloc(c->order, n * sizeof *c->order);
        c->cap_order = n;
    }
}

static inline size_t cell_of(const struct cells *c, const double *x)
{
    size_t key = 0;
    for (int k = c->dim - 1; k >= 0; k--) key = key * (size_t)c->nc[k] + (size_t)cells_coord(c, x[k], k);
    return key;
}

/* Counting sort of entries [0, n) into c->order (stable: increasing index within a cell). */
static void counting_sort(struct cells *c, const struct part_store *s, size_t n)
{
    memset(c->start, 0, (c->ncell + 1) * sizeof *c->start);
    for (size_t i = 0; i < n; i++) {
        c->key[i] = cell_of(c, s->pos + 3 * i);
        c->start[c->key[i] + 1]++;
    }
    for (size_t q = 0; q < c->ncell; q++) c->start[q + 1] += c->start[q];
    /* place using a running cursor kept in a scratch copy of start */
    size_t *cur = err_malloc(c->ncell * sizeof *cur);
    memcpy(cur, c->start, c->ncell * sizeof *cur);
    for (size_t i = 0; i < n; i++) c->order[cur[c->key[i]]++] = i;
    free(cur);
}

/* Order the entries of every cell by global key (insertion sort: a few entries a cell),
 * so that the order, and with it every sum, is that of any other rank count. */
static void sort_cells_by_key(struct cells *c, const struct part_store *s)
{
    for (size_t q = 0; q < c->ncell; q++) {
        size_t *o = c->order + c->start[q];
        const size_t m = c->start[q + 1] - c->start[q];
        for (size_t i = 1; i < m; i++) {
            const size_t e = o[i];
            const int64_t ke = part_key(s, e);
            size_t j = i;
            while (j > 0 && part_key(s, o[j - 1]) > ke) {
                o[j] = o[j - 1];
                j--;
            }
            o[j] = e;
        }
    }
}

void cells_build(struct cells *c, const struct part_store *s, double size)
{
    size_t n = s->n + s->n_ghost;
    grid_setup(c, s, n, size);
    counting_sort(c, s, n);
    sort_cells_by_key(c, s);
    err_assert(n < (size_t)INT32_MAX);
    /* 4 padding entries after each array: vector loops read past the last candidate */
    if (c->cap_o < n + 4) {
        free(c->ox);
        c->cap_o = n + 4;
        c->oid = err_realloc(c->oid, c->cap_o * sizeof *c->oid);
        c->ox = err_malloc(3 * c->cap_o * sizeof *c->ox);
    }
    c->oy = c->ox + c->cap_o;
    c->oz = c->oy + c->cap_o;
    for (size_t q = n; q < n + 4; q++) {
        c->oid[q] = -1;
        c->ox[q] = c->oy[q] = c->oz[q] = 0.0;
    }
    for (size_t q = 0; q < n; q++) {
        const size_t j = c->order[q];
        c->oid[q] = (int32_t)j;
        c->ox[q] = s->pos[3 * j];
        c->oy[q] = s->pos[3 * j + 1];
        c->oz[q] = s->pos[3 * j + 2];
    }
}

void cells_sort_owned(struct cells *c, struct part_store *s, double size)
{
    err_assert(s->n_ghost == 0);
    grid_setup(c, s, s->n, size);
    counting_sort(c, s, s->n);
    part_permute(s, c->order);
}

void nlist_init(struct nlist *l) { memset(l, 0, sizeof *l); }

void nlist_free(struct nlist *l)
{
    free(l->start);
    free(l->nbr);
    free(l->f);
    free(l->tmp);
    memset(l, 0, sizeof *l);
}

/* The pair list (nbr, and f with the kernel factors) at room for cap pairs. */
static void resize_pairs(struct nlist *l, size_t cap, int with_f)
{
    l->nbr = err_realloc(l->nbr, cap * sizeof *l->nbr);
    l->cap_nbr = cap;
    if (with_f || l->cap_f > cap) {
        l->f = err_realloc(l->f, cap * sizeof *l->f);
        l->cap_f = cap;
    }
}

/* Room for need pairs while a build scans: half as much again, or the need and a fifth if
 * more, so that the first build grows geometrically; fit_pairs trims what the growth
 * overshot once the count is known. */
static void grow_pairs(struct nlist *l, size_t need, int with_f)
{
    if (need > l->cap_nbr) {
        const size_t half_more = l->cap_nbr + l->cap_nbr / 2, room = need + need / 5;
        resize_pairs(l, half_more > room ? half_more : room, with_f);
    } else if (with_f && l->cap_f < l->cap_nbr) {
        l->f = err_realloc(l->f, l->cap_nbr * sizeof *l->f);
        l->cap_f = l->cap_nbr;
    }
}

/* After a build of m pairs: the room kept is m and a fifth (at least the first block),
 * trimmed only once it exceeds m and a quarter. The count moves little from step to step
 * (the street's by at most 0.2 % a step over its first 300, case 1's by 14 % at most where
 * its inflow enters, 0.02 % on average), so the next builds fit in that fifth without a
 * reallocation (case 1: 3 in 3 000 steps), and a falling count is trimmed once per 4 % it
 * falls, not every step; the unused room is at most a quarter of the pairs in use. */
static void fit_pairs(struct nlist *l, size_t m, int with_f)
{
    size_t room = m + m / 5;
    if (room < 4096) room = 4096;
    if (l->cap_nbr > room && l->cap_nbr > m + m / 4) resize_pairs(l, room, with_f);
}

/* Room for the n + 1 row starts, the 2 nall per-particle factors and a first block of pairs. */
static void nlist_reserve(struct nlist *l, size_t n, size_t nall, int with_f)
{
    if (l->cap_start < n + 1) {
        l->start = err_realloc(l->start, (n + 1) * sizeof *l->start);
        l->cap_start = n + 1;
    }
    if (l->cap_tmp < 2 * nall) {
        free(l->tmp);
        l->tmp = err_malloc((2 * nall + 1) * sizeof *l->tmp);
        l->cap_tmp = 2 * nall;
    }
    grow_pairs(l, 4096, with_f);
}

/* The position of a particle whose neighbours are sought, its index and the search radius. */
struct probe {
    double x0, x1, x2;
    int32_t self;
    double r2max;
};

/* The cells' copies of the candidates in `order` (struct cells: oid, ox, oy, oz), taken once
 * per build: read through c, they would be loaded again after every row's stores. */
struct cands {
    const int32_t *id;
    const double *x, *y, *z;
};

/* Append the candidates [a, b) of the cells' order that lie within the radius of p, p itself
 * excluded, to l->nbr from pair m (with their r^2 to l->f if with_f); returns the new count.
 * Every candidate is written and the count advanced only for the kept ones: no branch. */
static inline size_t scan_range(struct nlist *l, const struct cands o, size_t a, size_t b,
                                const struct probe p, int with_f, size_t m)
{
    int32_t *nbr = l->nbr;
    double *f = l->f;
    const int32_t *oid = o.id;
    const double *ox = o.x, *oy = o.y, *oz = o.z;
#ifdef __AVX2__
    /* 4 candidates at a time; the kept ones are packed to the front and
     * stored (the lanes beyond are overwritten by the next store) */
    const __m256d X0 = _mm256_set1_pd(p.x0), X1 = _mm256_set1_pd(p.x1), X2 = _mm256_set1_pd(p.x2),
                  R2 = _mm256_set1_pd(p.r2max);
    const __m128i S = _mm_set1_epi32(p.self);
    for (size_t q = a; q < b; q += 4) {
        const __m256d d0 = _mm256_sub_pd(X0, _mm256_loadu_pd(ox + q));
        const __m256d d1 = _mm256_sub_pd(X1, _mm256_loadu_pd(oy + q));
        const __m256d d2 = _mm256_sub_pd(X2, _mm256_loadu_pd(oz + q));
        const __m256d r2 =
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(d0, d0), _mm256_mul_pd(d1, d1)), _mm256_mul_pd(d2, d2));
        const __m128i ids = _mm_loadu_si128((const __m128i *)(oid + q));
        int bits = _mm256_movemask_pd(_mm256_cmp_pd(r2, R2, _CMP_LT_OQ)) &
                   ~_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(ids, S)));
        if (b - q < 4) bits &= (1 << (b - q)) - 1;
        const __m256i p4 = _mm256_loadu_si256((const __m256i *)perm4[bits]);
        _mm_storeu_si128((__m128i *)(nbr + m), _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
                                                   _mm256_castsi128_si256(ids), p4)));
        if (with_f) {
            const __m256i p8 = _mm256_loadu_si256((const __m256i *)perm8[bits]);
            _mm256_storeu_pd(f + m, _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(r2), p8)));
        }
        m += (size_t)__builtin_popcount((unsigned)bits);
    }
#else
    const double xi0 = p.x0, xi1 = p.x1, xi2 = p.x2, r2max = p.r2max;
    const int32_t self = p.self;
    if (with_f) {
        for (size_t q = a; q < b; q++) {
            const double dx0 = xi0 - ox[q], dx1 = xi1 - oy[q], dx2b = xi2 - oz[q];
            const double r2 = dx0 * dx0 + dx1 * dx1 + dx2b * dx2b;
            const int32_t j = oid[q];
            nbr[m] = j;
            f[m] = r2;
            m += (size_t)((r2 < r2max) & (j != self));
        }
    } else {
        for (size_t q = a; q < b; q++) {
            const double dx0 = xi0 - ox[q], dx1 = xi1 - oy[q], dx2b = xi2 - oz[q];
            const double r2 = dx0 * dx0 + dx1 * dx1 + dx2b * dx2b;
            const int32_t j = oid[q];
            nbr[m] = j;
            m += (size_t)((r2 < r2max) & (j != self));
        }
    }
#endif
    return m;
}

/* Append the neighbours of p to l from pair m, reaching `reach` cells from its cell ic;
 * returns the new pair count. */
static inline size_t scan_cells(struct nlist *l, const struct cells *c, const struct cands o,
                                const struct probe p, const int ic[3], int reach, int with_f, size_t m)
{
    const double size = c->size, r2max = p.r2max;
    /* squared distances to the x slabs of the cells of a row, relative to ic[0] */
    double dx2[2 * 8 + 1];
    const int rx = reach <= 8 ? reach : 8;
    for (int d = -rx; d <= rx; d++) dx2[d + rx] = cells_slab_d2(p.x0, c->lo[0] + (ic[0] + d) * size, size);
    const int z0 = c->dim == 3 ? ic[2] - reach : 0, z1 = c->dim == 3 ? ic[2] + reach : 0;
    for (int cz = z0; cz <= z1; cz++) {
        if (cz < 0 || cz >= c->nc[2]) continue;
        const double dz2 = c->dim == 3 ? cells_slab_d2(p.x2, c->lo[2] + cz * size, size) : 0.0;
        if (dz2 >= r2max) continue;
        for (int cy = ic[1] - reach; cy <= ic[1] + reach; cy++) {
            if (cy < 0 || cy >= c->nc[1]) continue;
            const double dyz2 = dz2 + cells_slab_d2(p.x1, c->lo[1] + cy * size, size);
            if (dyz2 >= r2max) continue;
            /* the cells along x of one row are contiguous in `order` */
            int cx0 = ic[0] - reach < 0 ? 0 : ic[0] - reach;
            int cx1 = ic[0] + reach >= c->nc[0] ? c->nc[0] - 1 : ic[0] + reach;
            if (reach <= 8) {
                while (cx0 < ic[0] && dyz2 + dx2[cx0 - ic[0] + rx] >= r2max) cx0++;
                while (cx1 > ic[0] && dyz2 + dx2[cx1 - ic[0] + rx] >= r2max) cx1--;
            }
            size_t row = ((size_t)cz * (size_t)c->nc[1] + (size_t)cy) * (size_t)c->nc[0];
            const size_t a = c->start[row + (size_t)cx0], b = c->start[row + (size_t)cx1 + 1];
            if (m + (b - a) + 8 > l->cap_nbr) grow_pairs(l, m + (b - a) + 8, with_f);
            m = scan_range(l, o, a, b, p, with_f, m);
        }
    }
    return m;
}

/* Kernel factors kern_f(sqrt(r2)) in place of the r2 of pairs [q, m), for the cubic spline
 * the same operations in the same order as kern_f_sel. */
static inline void kern_factors(double *f, size_t q, size_t m, const struct kern *k)
{
    if (k->kind == KERN_WENDLAND) { /* one by one: the vector form is the cubic spline's */
        for (; q < m; q++) f[q] = kern_f(k, sqrt(f[q]));
        return;
    }
#ifdef __AVX2__
    const __m256d IH = _mm256_set1_pd(k->inv_h), SG = _mm256_set1_pd(k->sg),
                  NSG75 = _mm256_set1_pd(-k->sg * 0.75), TWO = _mm256_set1_pd(2.0), ONE = _mm256_set1_pd(1.0),
                  M3 = _mm256_set1_pd(-3.0), C225 = _mm256_set1_pd(2.25), ZERO = _mm256_setzero_pd();
    for (; q + 4 <= m; q += 4) {
        const __m256d qq = _mm256_mul_pd(_mm256_sqrt_pd(_mm256_loadu_pd(f + q)), IH);
        const __m256d t = _mm256_sub_pd(TWO, qq);
        const __m256d in = _mm256_mul_pd(SG, _mm256_add_pd(M3, _mm256_mul_pd(C225, qq)));
        const __m256d out = _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(NSG75, t), t), qq);
        __m256d F = _mm256_blendv_pd(out, in, _mm256_cmp_pd(qq, ONE, _CMP_LT_OQ));
        F = _mm256_blendv_pd(F, ZERO, _mm256_cmp_pd(qq, TWO, _CMP_GE_OQ));
        _mm256_storeu_pd(f + q, F);
    }
#endif
    for (; q < m; q++) f[q] = kern_f_sel(k, sqrt(f[q]));
}

/* Neighbour lists within radius, with the kernel factors of k when k != NULL. Inline: each
 * of the two callers gets its own copy, in which with_f is a constant. */
static inline void build_lists(struct nlist *l, const struct cells *c, const struct part_store *s,
                               double radius, const struct kern *k)
{
    const size_t n = s->n, nall = s->n + s->n_ghost;
    const double r2max = radius * radius;
    const int with_f = k != NULL;
    /* cells smaller than the radius cut the volume searched: reach 2 with cells of
     * half the radius visits (5/6)^d x 8 ... = 125 h^3 instead of 216 h^3 in 3-D;
     * rows and end cells of rows wholly beyond the radius are skipped */
    const int reach = (int)ceil(radius / c->size * (1.0 - 1e-12));
    err_assert(nall < (size_t)INT32_MAX);
    nlist_reserve(l, n, nall, with_f);
    l->n = n;
    l->f_ok = 0;
    size_t m = 0;
    l->start[0] = 0;
    const struct cands o = {c->oid, c->ox, c->oy, c->oz};
#ifdef __AVX2__
    perm_init();
#endif
    for (size_t i = 0; i < n; i++) {
        const double *xi = s->pos + 3 * i;
        const struct probe p = {xi[0], xi[1], xi[2], (int32_t)i, r2max};
        int ic[3] = {0, 0, 0};
        for (int kk = 0; kk < c->dim; kk++) ic[kk] = cells_coord(c, xi[kk], kk);
        m = scan_cells(l, c, o, p, ic, reach, with_f, m);
        if (with_f) kern_factors(l->f, l->start[i], m, k);
        l->start[i + 1] = m;
    }
    fit_pairs(l, m, with_f);
    if (with_f) {
        l->f_ok = 1;
        l->f_h = k->h;
    }
}

void nlist_build(struct nlist *l, const struct cells *c, const struct part_store *s, double radius)
{
    build_lists(l, c, s, radius, NULL);
}

void nlist_build_kern(struct nlist *l, const struct cells *c, const struct part_store *s,
                      const struct kern *k)
{
    build_lists(l, c, s, k->support, k);
}

double nlist_mean(const struct nlist *l) { return l->n ? (double)l->start[l->n] / (double)l->n : 0.0; }
