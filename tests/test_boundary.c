/* test_boundary.c - boundary-point store and link-cell search against brute force. */
#include <math.h>
#include <time.h>

#include "testutil.h"

#include "boundary.h"

static uint64_t rng_state = 88172645463325252ull;
static double urand(void) { return tu_urand(&rng_state); }
static double urange(double a, double b) { return a + (b - a) * urand(); }

static void random_unit(int dim, double n[3])
{
    double l;
    do {
        l = 0;
        for (int a = 0; a < 3; a++) {
            n[a] = a < dim ? urange(-1, 1) : 0;
            l += n[a] * n[a];
        }
    } while (l < 1e-3 || l > 1);
    for (int a = 0; a < 3; a++) n[a] /= sqrt(l);
}

/* Brute-force x - p with the minimum image; returns |x - p|^2. */
static double brute_diff(int dim, const int per[3], const double L[3], const double x[3], const double *p,
                         double d[3])
{
    double r2 = 0;
    for (int a = 0; a < 3; a++) {
        d[a] = a < dim ? x[a] - p[a] : 0;
        if (a < dim && per[a]) d[a] -= L[a] * round(d[a] / L[a]);
        r2 += d[a] * d[a];
    }
    return r2;
}

static long brute_nearest(const struct bnd_points *b, const int per[3], const double L[3], const double x[3],
                          double rmax, double *r2out)
{
    long best = -1;
    double br2 = rmax * rmax, d[3];
    for (size_t i = 0; i < b->n; i++) {
        double r2 = brute_diff(b->dim, per, L, x, b->pos + 3 * i, d);
        if (r2 < br2 || (r2 == br2 && best < 0)) {
            br2 = r2;
            best = (long)i;
        }
    }
    *r2out = br2;
    return best;
}

/* Fill b with npt random points in [plo, phi] (some outside the grid box on purpose). */
static void fill_random(struct bnd_points *b, size_t npt, const double plo[3], const double phi[3], int nsurf)
{
    for (size_t i = 0; i < npt; i++) {
        double p[3] = {0, 0, 0}, n[3], w[3] = {0, 0, 0};
        for (int a = 0; a < b->dim; a++) p[a] = urange(plo[a], phi[a]);
        random_unit(b->dim, n);
        bnd_add(b, p, n, w, (int)(urand() * nsurf), 0);
    }
}

/* Compare bnd_nearest with brute force on nq random queries in [qlo, qhi]. */
static void check_nearest(struct bnd_points *b, const int per[3], const double L[3], const double qlo[3],
                          const double qhi[3], size_t nq, double rmax)
{
    size_t found = 0;
    for (size_t q = 0; q < nq; q++) {
        double x[3] = {0, 0, 0};
        for (int a = 0; a < b->dim; a++) x[a] = urange(qlo[a], qhi[a]);
        struct bnd_hit h;
        bnd_nearest(b, x, rmax, &h);
        double r2;
        long ref = brute_nearest(b, per, L, x, rmax, &r2);
        assert_int_equal(h.idx, ref);
        if (ref < 0) continue;
        found++;
        double d[3];
        brute_diff(b->dim, per, L, x, b->pos + 3 * ref, d);
        double dist = 0;
        for (int a = 0; a < 3; a++) {
            assert_true(fabs(h.delta[a] - d[a]) < 1e-12);
            assert_true(h.normal[a] == b->normal[3 * ref + a]);
            dist += d[a] * b->normal[3 * ref + a];
        }
        assert_true(fabs(h.dist - dist) < 1e-12);
    }
    /* The test means something only if most queries find a point. */
    assert_true(found > nq / 2);
}

/* The same queries on grids of cells smaller than the reach (a half, as bnd_cell_for makes
 * them, and a third): a query then reads 2 or 3 cells each side per axis. */
static void check_nearest_fine_grids(struct bnd_points *b, const double lo[3], const double hi[3],
                                     const int per[3], const double L[3], const double qlo[3],
                                     const double qhi[3], size_t nq, double rmax)
{
    for (int split = 2; split <= 3; split++) {
        bnd_build_cells(b, lo, hi, rmax / split, per);
        check_nearest(b, per, L, qlo, qhi, nq, rmax);
    }
}

static void test_bnd_nearest_matches_brute_force_2d(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 2);
    double lo[3] = {0, 0, 0}, hi[3] = {1.0, 0.6, 0};
    double plo[3] = {-0.04, -0.04, 0}, phi[3] = {1.04, 0.64, 0};
    fill_random(&b, 2000, plo, phi, 1);
    int per[3] = {0, 0, 0};
    double L[3] = {1, 1, 1};
    bnd_build_cells(&b, lo, hi, 0.05, per);
    assert_int_equal(b.nc[2], 1);
    double qlo[3] = {-0.1, -0.1, 0}, qhi[3] = {1.1, 0.7, 0};
    check_nearest(&b, per, L, qlo, qhi, 2000, 0.05);
    check_nearest(&b, per, L, qlo, qhi, 500, 0.02); /* rmax below the cell size */
    check_nearest_fine_grids(&b, lo, hi, per, L, qlo, qhi, 1000, 0.05);
    bnd_free(&b);
}

static void test_bnd_nearest_matches_brute_force_3d(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 3);
    double lo[3] = {0, 0, 0}, hi[3] = {0.5, 0.4, 0.3};
    double plo[3] = {-0.03, -0.03, -0.03}, phi[3] = {0.53, 0.43, 0.33};
    fill_random(&b, 2000, plo, phi, 1);
    int per[3] = {0, 0, 0};
    double L[3] = {1, 1, 1};
    bnd_build_cells(&b, lo, hi, 0.06, per);
    double qlo[3] = {-0.08, -0.08, -0.08}, qhi[3] = {0.58, 0.48, 0.38};
    check_nearest(&b, per, L, qlo, qhi, 2000, 0.06);
    check_nearest_fine_grids(&b, lo, hi, per, L, qlo, qhi, 1000, 0.06);
    bnd_free(&b);
}

/* Few points in a large box: most queries have no point within reach and return at the
 * first cell (BND_CF_NEAR); those that have one must still find it, on grids of the reach
 * and of a half and a third of it, periodic or not. */
static void test_bnd_sparse_points_far_queries_match_brute_force(void **state)
{
    for (int p = 0; p < 2; p++) {
        struct bnd_points b;
        bnd_init(&b, 3);
        double lo[3] = {0, 0, 0}, hi[3] = {1.0, 0.8, 0.6};
        fill_random(&b, 25, lo, hi, 1);
        int per[3] = {p, 0, p};
        double L[3] = {1.0, 0.8, 0.6};
        const double rmax = 0.06;
        int found = 0, none = 0;
        for (int split = 1; split <= 3; split++) {
            bnd_build_cells(&b, lo, hi, rmax / split, per);
            for (int q = 0; q < 3000; q++) {
                double x[3] = {urange(-0.1, 1.1), urange(-0.1, 0.9), urange(-0.1, 0.7)};
                struct bnd_hit h;
                double r2;
                bnd_nearest(&b, x, rmax, &h);
                assert_int_equal(h.idx, brute_nearest(&b, per, L, x, rmax, &r2));
                if (h.idx >= 0)
                    found++;
                else
                    none++;
            }
        }
        report("sparse points (periodic %d): %d queries found a point, %d none", p, found, none);
        assert_true(found > 50 && none > 5000);
        bnd_free(&b);
    }
}

static void test_bnd_nearest_far_outside_grid_is_clamped_not_lost(void **state)
{
    /* Points and queries far beyond the box land in the edge cells and are still found. */
    struct bnd_points b;
    bnd_init(&b, 3);
    double p[3] = {5.0, -3.0, 0.1}, n[3] = {0, 0, 1}, w[3] = {0, 0, 0};
    bnd_add(&b, p, n, w, 0, 0);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&b, lo, hi, 0.1, per);
    double x[3] = {5.0, -3.0, 0.15};
    struct bnd_hit h;
    bnd_nearest(&b, x, 0.1, &h);
    assert_int_equal(h.idx, 0);
    assert_true(fabs(h.dist - 0.05) < 1e-12);
    bnd_free(&b);
}

static void test_bnd_nearest_periodic_uses_minimum_image_2d(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 2);
    double lo[3] = {0, 0, 0}, hi[3] = {1.0, 0.5, 0};
    double plo[3] = {0, -0.03, 0}, phi[3] = {1.0, 0.53, 0};
    fill_random(&b, 2000, plo, phi, 1);
    int per[3] = {1, 0, 0};
    double L[3] = {1.0, 0, 0};
    /* 1.0 / 0.07 is not an integer: cells get enlarged to 1/14 m. */
    bnd_build_cells(&b, lo, hi, 0.07, per);
    assert_int_equal(b.nc[0], 14);
    /* Queries beyond the periodic range too: they wrap. */
    double qlo[3] = {-0.2, -0.1, 0}, qhi[3] = {1.2, 0.6, 0};
    check_nearest(&b, per, L, qlo, qhi, 2000, 0.07);
    /* Queries hugging the periodic seam. */
    double slo[3] = {-0.02, -0.05, 0}, shi[3] = {0.02, 0.55, 0};
    check_nearest(&b, per, L, slo, shi, 500, 0.07);
    check_nearest_fine_grids(&b, lo, hi, per, L, qlo, qhi, 1000, 0.07);
    bnd_free(&b);
}

static void test_bnd_nearest_periodic_uses_minimum_image_3d(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 3);
    double lo[3] = {-0.2, 0, 0.1}, hi[3] = {0.3, 0.4, 0.5};
    double plo[3] = {-0.2, -0.02, 0.1}, phi[3] = {0.3, 0.42, 0.5};
    fill_random(&b, 2000, plo, phi, 1);
    int per[3] = {1, 0, 1};
    double L[3] = {0.5, 0, 0.4};
    bnd_build_cells(&b, lo, hi, 0.06, per);
    double qlo[3] = {-0.3, -0.08, 0.0}, qhi[3] = {0.4, 0.48, 0.6};
    check_nearest(&b, per, L, qlo, qhi, 2000, 0.06);
    check_nearest_fine_grids(&b, lo, hi, per, L, qlo, qhi, 1000, 0.06);
    bnd_free(&b);
}

static void test_bnd_nearest_periodic_axis_with_fewer_than_three_cells(void **state)
{
    /* Two cells along a periodic axis: the neighbour range must not visit a cell twice
     * (duplicates would be harmless for the nearest point, but it checks the wrap). */
    struct bnd_points b;
    bnd_init(&b, 3);
    double lo[3] = {0, 0, 0}, hi[3] = {0.1, 0.1, 0.5};
    double plo[3] = {0, 0, 0}, phi[3] = {0.1, 0.1, 0.5};
    fill_random(&b, 500, plo, phi, 1);
    int per[3] = {1, 1, 0};
    double L[3] = {0.1, 0.1, 0};
    bnd_build_cells(&b, lo, hi, 0.05, per);
    assert_int_equal(b.nc[0], 2);
    double qlo[3] = {-0.05, -0.05, -0.02}, qhi[3] = {0.15, 0.15, 0.52};
    check_nearest(&b, per, L, qlo, qhi, 1000, 0.05);
    /* 4 and 6 cells along the periodic axes with 2 and 3 read each side: each cell once */
    check_nearest_fine_grids(&b, lo, hi, per, L, qlo, qhi, 1000, 0.05);
    bnd_free(&b);
}

/* Brute-force per-surface query: nearest point per surface, sorted by (r2, idx). */
static int brute_per_surface(const struct bnd_points *b, const int per[3], const double L[3],
                             const double x[3], double rmax, long *idx, int nsurf, int max)
{
    long best[64];
    double br2[64], d[3];
    for (int s = 0; s < nsurf; s++) best[s] = -1;
    for (size_t i = 0; i < b->n; i++) {
        double r2 = brute_diff(b->dim, per, L, x, b->pos + 3 * i, d);
        int s = b->surf[i];
        if (r2 > rmax * rmax) continue;
        if (best[s] < 0 || r2 < br2[s]) {
            best[s] = (long)i;
            br2[s] = r2;
        }
    }
    int n = 0;
    double r2s[64];
    for (int s = 0; s < nsurf; s++) {
        if (best[s] < 0) continue;
        int j = n++;
        while (j > 0 && (br2[s] < r2s[j - 1] || (br2[s] == r2s[j - 1] && best[s] < idx[j - 1]))) {
            idx[j] = idx[j - 1];
            r2s[j] = r2s[j - 1];
            j--;
        }
        idx[j] = best[s];
        r2s[j] = br2[s];
    }
    return n < max ? n : max;
}

static void check_per_surface(int dim, const int per[3], const double L[3], int max, double cell)
{
    enum { NSURF = 12 };
    struct bnd_points b;
    bnd_init(&b, dim);
    double lo[3] = {0, 0, 0}, hi[3] = {0.4, 0.4, dim == 3 ? 0.4 : 0};
    double plo[3] = {0, 0, 0}, phi[3] = {0.4, 0.4, dim == 3 ? 0.4 : 0};
    fill_random(&b, 2000, plo, phi, NSURF);
    bnd_build_cells(&b, lo, hi, cell, per);
    size_t multi = 0;
    for (int q = 0; q < 2000; q++) {
        double x[3] = {0, 0, 0};
        for (int a = 0; a < dim; a++) x[a] = urange(-0.05, 0.45);
        struct bnd_hit hits[NSURF];
        long ref[NSURF];
        int n = bnd_nearest_per_surface(&b, x, 0.08, hits, max);
        int nref = brute_per_surface(&b, per, L, x, 0.08, ref, NSURF, max);
        assert_int_equal(n, nref);
        for (int k = 0; k < n; k++) {
            assert_int_equal(hits[k].idx, ref[k]);
            double dist = 0;
            for (int a = 0; a < 3; a++) dist += hits[k].delta[a] * hits[k].normal[a];
            assert_true(fabs(dist - hits[k].dist) < 1e-12);
        }
        if (n > 1) multi++;
        /* The first entry is the overall nearest point. */
        struct bnd_hit h;
        bnd_nearest(&b, x, 0.08, &h);
        assert_int_equal(n > 0 ? hits[0].idx : -1, h.idx);
    }
    if (max > 1) assert_true(multi > 1000);
    bnd_free(&b);
}

static void test_bnd_per_surface_matches_brute_force(void **state)
{
    int none[3] = {0, 0, 0}, px[3] = {1, 0, 1};
    double L[3] = {0.4, 0.4, 0.4};
    /* cells of the reach (0.08 m), and of a half and a third of it */
    for (int split = 1; split <= 3; split++) {
        const double cell = 0.08 / split;
        check_per_surface(2, none, L, 12, cell);
        check_per_surface(3, none, L, 12, cell);
        check_per_surface(3, px, L, 12, cell);
        /* Fewer slots than surfaces in reach: keeps the `max` nearest surfaces. */
        check_per_surface(2, none, L, 3, cell);
        check_per_surface(3, px, L, 2, cell);
        check_per_surface(3, none, L, 1, cell);
    }
}

/* Unit cube [0,1]^3 faces sampled at cell centres of spacing s, outward normals. */
static void add_cube(struct bnd_points *b, double s)
{
    int n = (int)ceil(1.0 / s - 1e-9);
    int surf = 0;
    for (int a = 0; a < 3; a++)
        for (int side = 0; side < 2; side++, surf++) {
            int t0 = (a + 1) % 3, t1 = (a + 2) % 3;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++) {
                    double p[3], nn[3] = {0, 0, 0}, w[3] = {0, 0, 0};
                    p[a] = side;
                    p[t0] = (i + 0.5) / n;
                    p[t1] = (j + 0.5) / n;
                    nn[a] = side ? 1 : -1;
                    bnd_add(b, p, nn, w, surf, 0);
                }
        }
}

static double cube_signed_distance(const double x[3])
{
    double out = 0, in = 1e30;
    for (int a = 0; a < 3; a++) {
        double d = fmax(-x[a], x[a] - 1);
        if (d > 0) out += d * d;
        in = fmin(in, fmin(x[a], 1 - x[a]));
    }
    return out > 0 ? sqrt(out) : -in;
}

static void test_bnd_signed_distance_negative_inside_positive_outside_box(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 3);
    const double s = 0.05, cell = 0.2;
    add_cube(&b, s);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&b, lo, hi, cell, per);
    int tested = 0;
    while (tested < 3000) {
        double x[3] = {urange(-0.2, 1.2), urange(-0.2, 1.2), urange(-0.2, 1.2)};
        double sd = cube_signed_distance(x);
        /* Far enough from the surface for the sign to be defined by the sampling (within one
         * spacing of a convex edge the nearest point may belong to the other face), and near
         * enough to find a point. */
        if (fabs(sd) < s || fabs(sd) > 0.15) continue;
        struct bnd_hit h;
        bnd_nearest(&b, x, cell, &h);
        assert_true(h.idx >= 0);
        if (sd < 0)
            assert_true(h.dist < 0);
        else
            assert_true(h.dist > 0);
        tested++;
    }
    bnd_free(&b);
}

/* The ranking distance of wall.edges = edge, written from its definition: squared distance
 * from x to the rectangle of half-sides hu, hv about point i in its plane (u, v = n x u);
 * the point itself if it has no patch. No shut sides here. */
static double brute_patch_r2(const struct bnd_points *b, size_t i, const double x[3])
{
    const double *p = b->pos + 3 * i, *n = b->normal + 3 * i, *u = b->tu + 3 * i;
    const double hu = b->half[2 * i], hv = b->half[2 * i + 1];
    const double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
    double d[3], dn = 0, tu = 0, tv = 0;
    for (int a = 0; a < 3; a++) {
        d[a] = x[a] - p[a];
        dn += d[a] * n[a];
        tu += d[a] * u[a];
        tv += d[a] * v[a];
    }
    if (!(hu > 0)) return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double ou = fabs(tu) > hu * (1 + 1e-6) ? fabs(tu) - hu : 0;
    const double ov = fabs(tv) > hv * (1 + 1e-6) ? fabs(tv) - hv : 0;
    return dn * dn + ou * ou + ov * ov;
}

/* With edges the link-cell search prunes candidates by centre distance before it computes
 * patch distances, and caches each kept surface's distance: the result must be that of a
 * brute-force ranking by patch distance, index for index (random patches do not tie, so the
 * centre-distance key of the ranking plays no part here: see the coplanar test below). */
static void test_bnd_edges_ranking_matches_brute_force(void **state)
{
    enum { NS = 6, NP = 3000, MAXH = 4 };
    struct bnd_points b;
    bnd_init(&b, 3);
    for (int i = 0; i < NP; i++) {
        double p[3], n[3], w[3] = {0, 0, 0}, r[3], u[3];
        for (int a = 0; a < 3; a++) p[a] = urange(0, 0.4);
        random_unit(3, n);
        random_unit(3, r); /* u: r without its normal part */
        const double rn = r[0] * n[0] + r[1] * n[1] + r[2] * n[2];
        double l = 0;
        for (int a = 0; a < 3; a++) {
            u[a] = r[a] - rn * n[a];
            l += u[a] * u[a];
        }
        for (int a = 0; a < 3; a++) u[a] /= sqrt(l);
        size_t k = bnd_add(&b, p, n, w, (int)(urand() * NS), 0);
        if (i % 7) bnd_set_patch(&b, k, u, urange(0.002, 0.01), urange(0.002, 0.01));
    }
    b.edges = 1;
    double lo[3] = {0, 0, 0}, hi[3] = {0.4, 0.4, 0.4};
    int per[3] = {0, 0, 0};
    /* grid 0: cells of 0.06 m and rmax = cell - 2 pmax, where no patch can hide beyond the
     * searched cells; grid 1: bnd_cell_for's (the reach rmax + pmax in 2) and the full rmax */
    int found = 0, multi = 0;
    for (int g = 0; g < 2; g++) {
        bnd_build_cells(&b, lo, hi, g ? bnd_cell_for(&b, 0.06) : 0.06, per);
        const double rmax = g ? 0.06 : 0.06 - 2 * b.pmax;
        assert_true(rmax > 0.02);
        for (int q = 0; q < 3000; q++) {
            double x[3] = {urange(0, 0.4), urange(0, 0.4), urange(0, 0.4)};
            long ref = -1, sref[NS];
            double br = rmax * rmax, sr[NS];
            for (int k = 0; k < NS; k++) sref[k] = -1, sr[k] = rmax * rmax;
            for (size_t i = 0; i < b.n; i++) {
                const double r2 = brute_patch_r2(&b, i, x);
                if (r2 < br) br = r2, ref = (long)i;
                const int s = b.surf[i];
                if (r2 <= sr[s] && (sref[s] < 0 || r2 < sr[s])) sr[s] = r2, sref[s] = (long)i;
            }
            struct bnd_hit h, hits[MAXH];
            bnd_nearest(&b, x, rmax, &h);
            assert_int_equal(h.idx, ref);
            found += ref >= 0;
            /* the brute per-surface list: nearest first, the first MAXH */
            long want[NS];
            int nw = 0;
            for (int k = 0; k < NS; k++)
                if (sref[k] >= 0) want[nw++] = k;
            for (int i = 1; i < nw; i++)
                for (int j = i; j > 0 && sr[want[j]] < sr[want[j - 1]]; j--) {
                    long t = want[j];
                    want[j] = want[j - 1];
                    want[j - 1] = t;
                }
            const int nh = bnd_nearest_per_surface(&b, x, rmax, hits, MAXH);
            assert_int_equal(nh, nw < MAXH ? nw : MAXH);
            for (int k = 0; k < nh; k++) assert_int_equal(hits[k].idx, sref[want[k]]);
            multi += nh > 1;
        }
    }
    report("edges ranking: %d of 2 x 3000 queries hit, %d with several surfaces, pmax %.4f m", found, multi,
           b.pmax);
    assert_true(found > 4000 && multi > 2000);
    bnd_free(&b);
}

/* Past a convex edge the hit is the edge: in 2-D, past the last point of a segment sampled
 * at spacing s (patches s/2 on either side of each point, the last rim at the segment's
 * end), the distance and normal are those to the end point of the segment, exactly. */
static void test_bnd_edge_hit_is_the_segment_end_2d(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 2);
    const double s = 0.05, n[3] = {0, 1, 0};
    for (int i = 0; i < 20; i++) {
        double p[3] = {(i + 0.5) * s, 0, 0};
        const double u[3] = {1, 0, 0};
        bnd_set_patch(&b, bnd_add(&b, p, n, NULL, 0, 0), u, 0.5 * s, 0.0);
    }
    b.edges = 1;
    double lo[3] = {-0.2, -0.2, 0}, hi[3] = {1.2, 0.2, 0};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&b, lo, hi, 0.1, per);
    for (int q = 0; q < 2000; q++) {
        double x[3] = {urange(-0.05, 1.05), urange(0.001, 0.05), 0};
        struct bnd_hit h;
        bnd_nearest(&b, x, 0.1, &h);
        assert_true(h.idx >= 0);
        const double over = x[0] < 0 ? -x[0] : x[0] > 1 ? x[0] - 1 : 0;
        assert_int_equal(h.edge, over > 0);
        assert_true(fabs(h.dist - (sqrt(x[1] * x[1] + over * over))) < 1e-12);
        const double nx = (x[0] < 0 ? -over : over) / h.dist, ny = x[1] / h.dist;
        assert_true(fabs(h.normal[0] - (nx)) < 1e-12);
        assert_true(fabs(h.normal[1] - (ny)) < 1e-12);
    }
    /* behind the segment nothing changes: the plane's signed distance */
    double x[3] = {1.02, -0.01, 0};
    struct bnd_hit h;
    bnd_nearest(&b, x, 0.1, &h);
    assert_int_equal(h.edge, 0);
    assert_true(fabs(h.dist - (-0.01)) < 1e-12);
    bnd_free(&b);
}

/* A sampled cube (3-D) whose points carry their grid cells as patches: outside it the hit's
 * distance is the Euclidean distance to the cube (to round-off: the cells tile the faces
 * exactly and their rims lie on the edges), past an edge the hit is an edge, over the middle
 * of a face it is the face's plane. The plane distance alone is off by up to 0.8 s here
 * (sqrt(2) - 1 of 0.1 m past an edge). */
static void test_bnd_edge_distance_is_euclidean_outside_a_cube(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 3);
    const double s = 0.05, cell = 0.2;
    add_cube(&b, s);
    const double half = 0.5 / ceil(1.0 / s - 1e-9);
    for (size_t i = 0; i < b.n; i++) {
        int a = 0;
        for (int k = 1; k < 3; k++)
            if (fabs(b.normal[3 * i + k]) > fabs(b.normal[3 * i + a])) a = k;
        double u[3] = {0, 0, 0};
        u[(a + 1) % 3] = 1.0;
        bnd_set_patch(&b, i, u, half, half);
    }
    b.edges = 1;
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&b, lo, hi, cell, per);
    int tested = 0, edges = 0, faces = 0;
    double worst = 0;
    while (tested < 4000) {
        double x[3] = {urange(-0.15, 1.15), urange(-0.15, 1.15), urange(-0.15, 1.15)};
        double sd = cube_signed_distance(x);
        if (!(sd > 0.002 && sd < 0.14)) continue;
        struct bnd_hit h;
        bnd_nearest(&b, x, cell, &h);
        assert_true(h.idx >= 0);
        int outside = 0, margin = 1;
        for (int a = 0; a < 3; a++) {
            outside += x[a] < 0 || x[a] > 1;
            if (x[a] >= 0 && x[a] <= 1 && fmin(x[a], 1 - x[a]) < 2 * s) margin = 0;
        }
        if (outside == 1 && margin) { /* over the middle of a face */
            assert_int_equal(h.edge, 0);
            faces++;
        }
        if (outside >= 2) {
            assert_int_equal(h.edge, 1);
            edges++;
        }
        worst = fmax(worst, fabs(h.dist - sd));
        assert_true(fabs(h.dist - sd) < 1e-12);
        double nx[3], r = 0; /* the normal points from the cube's nearest point to x */
        for (int a = 0; a < 3; a++) {
            nx[a] = x[a] < 0 ? x[a] : x[a] > 1 ? x[a] - 1 : 0;
            r += nx[a] * nx[a];
        }
        for (int a = 0; a < 3; a++) assert_true(fabs(h.normal[a] - nx[a] / sqrt(r)) < 1e-9);
        tested++;
    }
    report("cube, spacing %.2f m: worst |distance - Euclidean| = %.1e m (%d over faces, %d past edges)", s,
           worst, faces, edges);
    assert_true(faces > 500 && edges > 500);
    bnd_free(&b);
}

static void test_bnd_empty_store_returns_no_hit(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 3);
    double x[3] = {0.5, 0.5, 0.5};
    struct bnd_hit h, hits[4];
    bnd_nearest(&b, x, 0.1, &h); /* before any build */
    assert_int_equal(h.idx, -1);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&b, lo, hi, 0.1, per);
    bnd_nearest(&b, x, 0.1, &h);
    assert_int_equal(h.idx, -1);
    assert_int_equal(bnd_nearest_per_surface(&b, x, 0.1, hits, 4), 0);
    /* A point out of reach is no hit either. */
    double p[3] = {0.5, 0.5, 0.7}, n[3] = {0, 0, 1};
    bnd_add(&b, p, n, NULL, 0, 0);
    bnd_build_cells(&b, lo, hi, 0.1, per);
    bnd_nearest(&b, x, 0.1, &h);
    assert_int_equal(h.idx, -1);
    assert_int_equal(bnd_nearest_per_surface(&b, x, 0.1, hits, 4), 0);
    bnd_free(&b);
}

static void test_bnd_ties_go_to_the_lowest_index(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 2);
    double n[3] = {0, 1, 0}, w[3] = {0, 0, 0};
    /* Exactly the same distance (binary fractions) from x; the grid puts them in
     * different cells, so the order of the cell visit must not matter. */
    double p[4][3] = {{0.625, 0.5, 0}, {0.375, 0.5, 0}, {0.5, 0.625, 0}, {0.5, 0.375, 0}};
    for (int k = 3; k >= 0; k--) bnd_add(&b, p[k], n, w, k, 0); /* index 0 = p[3] */
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 0};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&b, lo, hi, 0.2, per);
    double x[3] = {0.5, 0.5, 0};
    struct bnd_hit h;
    bnd_nearest(&b, x, 0.2, &h);
    assert_int_equal(h.idx, 0);
    bnd_free(&b);
}

/* Two coplanar pieces of floor in contact along x = 0.5 (the street's slab boxes), each
 * sampled at spacing s with patches, the sides at the contact shut. A shut side reaches one
 * more half-extent (s/2): within it a rim patch of the far piece ties with the patch under x
 * (both at the height of x), and the hit must be the point under x on every grid, not the far
 * piece's lowest index; beyond it the far piece's patches are farther than the floor (they
 * do not reach on under the water: the thin plate of case 2, runs/case2_blocked.ini). */
static void test_bnd_coplanar_contact_ties_go_to_the_point_under_x(void **state)
{
    struct bnd_points b;
    bnd_init(&b, 3);
    const double s = 0.05, n[3] = {0, 0, 1}, u[3] = {1, 0, 0};
    for (int piece = 0; piece < 2; piece++)
        for (int i = 0; i < 10; i++)
            for (int j = 0; j < 10; j++) {
                const double p[3] = {piece * 0.5 + (i + 0.5) * s, (j + 0.5) * s, 0};
                const size_t k = bnd_add(&b, p, n, NULL, piece, piece);
                bnd_set_patch(&b, k, u, 0.5 * s, 0.5 * s);
                if (piece == 0 && i == 9) bnd_shut_sides(&b, k, 1u); /* +u at the contact */
                if (piece == 1 && i == 0) bnd_shut_sides(&b, k, 2u); /* -u at the contact */
            }
    b.edges = 1;
    double lo[3] = {0, 0, -0.2}, hi[3] = {1, 0.5, 0.2};
    int per[3] = {0, 0, 0};
    const double rmax = 0.3;
    for (int g = 0; g < 2; g++) {
        bnd_build_cells(&b, lo, hi, g ? bnd_cell_for(&b, rmax) : rmax, per);
        int tied = 0;
        for (int q = 0; q < 500; q++) {
            double x[3] = {urange(0.5, 0.55), urange(0.01, 0.49), urange(0.005, 0.1)};
            const int i = (int)floor((x[0] - 0.5) / s), j = (int)floor(x[1] / s);
            const long under = 100 + 10 * i + j;
            struct bnd_hit h, hits[4];
            bnd_nearest(&b, x, rmax, &h);
            assert_int_equal(h.idx, under);
            assert_int_equal(h.edge, 0);
            assert_true(fabs(h.dist - x[2]) < 1e-12);
            const int nh = bnd_nearest_per_surface(&b, x, rmax, hits, 4);
            assert_true(nh >= 1);
            assert_int_equal(hits[0].idx, under);
            /* the far piece's rim patch ties at the same distance within its reach past the
             * shut side (x < 0.525), and is farther beyond it */
            const int far = hits[1].idx < 100 ? 1 : 0;
            assert_true(nh == 2 && hits[far].idx < 100);
            const double beyond = x[0] - (0.5 + 0.5 * s);
            if (beyond <= 0) {
                assert_true(fabs(hits[far].dist - x[2]) < 1e-12);
                tied++;
            } else {
                assert_true(fabs(hits[far].dist - hypot(x[2], beyond)) < 1e-12);
            }
        }
        report("coplanar contact, grid %d: %d of 500 queries with a tying rim patch", g, tied);
        assert_true(tied > 100 && tied < 400);
    }
    bnd_free(&b);
}

static void test_bnd_query_speed(void **state)
{
    /* Not a pass/fail benchmark: prints queries per second for a sampled cube. */
    struct bnd_points b;
    bnd_init(&b, 3);
    add_cube(&b, 0.01); /* 60 000 points, spacing 0.01 m */
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&b, lo, hi, 0.02, per); /* cell = reach = 2 spacings (h_b ~ dx) */
    const int nq = 400000;
    double sum = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int q = 0; q < nq; q++) {
        double x[3] = {urand(), urand(), urange(-0.01, 0.03)};
        struct bnd_hit h;
        bnd_nearest(&b, x, 0.02, &h);
        sum += h.idx >= 0 ? h.dist : 0;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double sec = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    report("bnd_nearest: %.2f M queries/s near a floor of %zu points (checksum %.3f)", nq / sec * 1e-6, b.n,
           sum);
    bnd_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bnd_nearest_matches_brute_force_2d),
        cmocka_unit_test(test_bnd_nearest_matches_brute_force_3d),
        cmocka_unit_test(test_bnd_sparse_points_far_queries_match_brute_force),
        cmocka_unit_test(test_bnd_nearest_far_outside_grid_is_clamped_not_lost),
        cmocka_unit_test(test_bnd_nearest_periodic_uses_minimum_image_2d),
        cmocka_unit_test(test_bnd_nearest_periodic_uses_minimum_image_3d),
        cmocka_unit_test(test_bnd_nearest_periodic_axis_with_fewer_than_three_cells),
        cmocka_unit_test(test_bnd_per_surface_matches_brute_force),
        cmocka_unit_test(test_bnd_signed_distance_negative_inside_positive_outside_box),
        cmocka_unit_test(test_bnd_edge_hit_is_the_segment_end_2d),
        cmocka_unit_test(test_bnd_edges_ranking_matches_brute_force),
        cmocka_unit_test(test_bnd_edge_distance_is_euclidean_outside_a_cube),
        cmocka_unit_test(test_bnd_empty_store_returns_no_hit),
        cmocka_unit_test(test_bnd_ties_go_to_the_lowest_index),
        cmocka_unit_test(test_bnd_coplanar_contact_ties_go_to_the_point_under_x),
        cmocka_unit_test(test_bnd_query_speed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
