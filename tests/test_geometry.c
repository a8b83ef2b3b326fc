/* test_geometry.c - scene solids sampled into boundary points. */
#include <math.h>

#include "testutil.h"

#include "boundary.h"
#include "geometry.h"
#include "scene.h"

#define GEOM_TEST_PI 3.14159265358979323846

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double urand(void) { return tu_urand(&rng_state); }
static double urange(double a, double b) { return a + (b - a) * urand(); }

/* Scenes are large; one static instance, reset by each test (scene.c is not used). */
static struct scene the_scene;

static struct scene *test_scene(int dim, double lo, double hi, double dx)
{
    struct scene *sc = &the_scene;
    memset(sc, 0, sizeof *sc);
    snprintf(sc->file, sizeof sc->file, "test.ini");
    sc->dim = dim;
    for (int a = 0; a < dim; a++) {
        sc->lo[a] = lo;
        sc->hi[a] = hi;
    }
    sc->dx = dx;
    return sc;
}

static struct scene_solid *add_solid(struct scene *sc, int kind, const char *name)
{
    struct scene_solid *so = &sc->solid[sc->nsolid++];
    memset(so, 0, sizeof *so);
    snprintf(so->name, sizeof so->name, "%s", name);
    so->line = 10 + sc->nsolid;
    so->kind = kind;
    so->repeat = 1;
    return so;
}

static void set3(double v[3], double x, double y, double z)
{
    v[0] = x;
    v[1] = y;
    v[2] = z;
}

static double vnorm(const double *v) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static int count_surfaces(const struct bnd_points *bp)
{
    int max = -1, n = 0;
    for (size_t i = 0; i < bp->n; i++)
        if (bp->surf[i] > max) max = bp->surf[i];
    int *seen = calloc((size_t)max + 2, sizeof *seen);
    for (size_t i = 0; i < bp->n; i++)
        if (!seen[bp->surf[i]]++) n++;
    free(seen);
    return n;
}

static long cnt(double L, double s) { return (long)ceil(L / s - 1e-9); }

/* Largest gap between sorted neighbours of coordinate `a` among points of surface `surf`. */
static double max_gap(const struct bnd_points *bp, int surf, int a, double lo, double hi)
{
    double xs[4096];
    int n = 0;
    for (size_t i = 0; i < bp->n; i++)
        if (bp->surf[i] == surf) xs[n++] = bp->pos[3 * i + a];
    for (int i = 1; i < n; i++) { /* insertion sort */
        double t = xs[i];
        int j = i - 1;
        while (j >= 0 && xs[j] > t) {
            xs[j + 1] = xs[j];
            j--;
        }
        xs[j + 1] = t;
    }
    double g = 2 * (xs[0] - lo);
    g = fmax(g, 2 * (hi - xs[n - 1]));
    for (int i = 1; i < n; i++) g = fmax(g, xs[i] - xs[i - 1]);
    return g;
}

static void test_geom_2d_hollow_box_open_top_gives_three_sides_inward(void **state)
{
    struct scene *sc = test_scene(2, 0, 1, 0.02);
    struct scene_solid *so = add_solid(sc, SOLID_BOX, "tank");
    set3(so->lo, 0.1, 0.1, 0);
    set3(so->hi, 0.9, 0.7, 0);
    so->hollow = 1;
    so->open_faces = 1u << 3; /* axis 1 (y), high face */
    struct bnd_points bp;
    bnd_init(&bp, 2);
    struct err_msg e;
    const double s = 0.03;
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    assert_int_equal(count_surfaces(&bp), 3);
    long nl = 0, nr = 0, nb = 0;
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        assert_true(p[2] == 0 && n[2] == 0);
        assert_true(fabs(vnorm(n) - 1) < 1e-14);
        assert_true(bp.solid[i] == 0);
        if (fabs(p[0] - 0.1) < 1e-14) {
            nl++;
            assert_true(n[0] == 1 && n[1] == 0); /* into the tank */
        } else if (fabs(p[0] - 0.9) < 1e-14) {
            nr++;
            assert_true(n[0] == -1 && n[1] == 0);
        } else {
            assert_true(fabs(p[1] - 0.1) < 1e-14); /* nothing on the open top */
            nb++;
            assert_true(n[0] == 0 && n[1] == 1);
        }
        assert_true(p[1] < 0.7);
    }
    assert_int_equal(nl, cnt(0.6, s));
    assert_int_equal(nr, cnt(0.6, s));
    assert_int_equal(nb, cnt(0.8, s));
    /* Spacing along each side (and twice the end gap) never exceeds the request. */
    for (size_t i = 0; i < bp.n; i++) {
        int vertical = fabs(bp.normal[3 * i]) > 0.5; /* a side wall: points along y */
        double g = vertical ? max_gap(&bp, bp.surf[i], 1, 0.1, 0.7) : max_gap(&bp, bp.surf[i], 0, 0.1, 0.9);
        assert_true(g <= s * (1 + 1e-9));
    }
    report("2-D tank 0.8 x 0.6 m open top, spacing %.3f m: %zu points (3 sides)", s, bp.n);
    bnd_free(&bp);
}

/* Exact signed distance to the box [lo, hi]: < 0 inside. */
static double box_sd(int dim, const double lo[3], const double hi[3], const double x[3])
{
    double out = 0, in = 1e30;
    for (int a = 0; a < dim; a++) {
        double d = fmax(lo[a] - x[a], x[a] - hi[a]);
        if (d > 0) out += d * d;
        in = fmin(in, fmin(x[a] - lo[a], hi[a] - x[a]));
    }
    return out > 0 ? sqrt(out) : -in;
}

static void test_geom_3d_solid_box_points_on_surface_normals_outward(void **state)
{
    struct scene *sc = test_scene(3, 0, 2, 0.02);
    struct scene_solid *so = add_solid(sc, SOLID_BOX, "block");
    set3(so->lo, 0.5, 0.6, 0.7);
    set3(so->hi, 1.5, 1.3, 1.0);
    set3(so->velocity, 0.25, 0, 0);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    const double s = 0.04;
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    long nx = cnt(1.0, s), ny = cnt(0.7, s), nz = cnt(0.3, s);
    long expect = 2 * (nx * ny + ny * nz + nx * nz);
    double area = 2 * (1.0 * 0.7 + 0.7 * 0.3 + 1.0 * 0.3);
    assert_int_equal((long)bp.n, expect);
    /* Within rounding of area / s^2: ceil adds at most one row per edge. */
    double ax = 1.0 / s + 1, ay = 0.7 / s + 1, az = 0.3 / s + 1;
    assert_true(bp.n >= area / (s * s) - 1e-9);
    assert_true(bp.n <= 2 * (ax * ay + ay * az + ax * az));
    assert_int_equal(count_surfaces(&bp), 6);
    double c[3] = {1.0, 0.95, 0.85}, patch_area = 0;
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        double dot = 0;
        for (int a = 0; a < 3; a++) dot += (p[a] - c[a]) * n[a];
        assert_true(dot > 0);
        assert_true(fabs(vnorm(n) - 1) < 1e-14);
        assert_true(fabs(box_sd(3, so->lo, so->hi, p)) < 1e-12);
        assert_true(bp.wvel[3 * i] == 0.25);
        /* the point's patch (its grid cell): a unit tangent, half-extents within s/2 */
        const double *u = bp.tu + 3 * i, *hh = bp.half + 2 * i;
        assert_true(fabs(vnorm(u) - 1) < 1e-14 && fabs(u[0] * n[0] + u[1] * n[1] + u[2] * n[2]) < 1e-14);
        assert_true(hh[0] > 0 && hh[0] <= 0.5 * s && hh[1] > 0 && hh[1] <= 0.5 * s);
        patch_area += 4 * hh[0] * hh[1];
    }
    /* the patches tile the faces: their rims at the edges lie on the edges (bnd_hit.edge) */
    assert_true(fabs(patch_area - area) < 1e-12 * area);
    report("3-D box 1.0 x 0.7 x 0.3 m, spacing %.2f m: %zu points (area/s^2 = %.0f)", s, bp.n,
           area / (s * s));
    bnd_free(&bp);
}

static void test_geom_3d_hollow_tank_normals_point_into_the_fluid(void **state)
{
    struct scene *sc = test_scene(3, 0, 1, 0.02);
    struct scene_solid *so = add_solid(sc, SOLID_BOX, "tank");
    set3(so->lo, 0.1, 0.2, 0.0);
    set3(so->hi, 0.9, 0.8, 0.5);
    so->hollow = 1;
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, 0.05, &bp, &e), ISPH_OK);
    assert_int_equal(count_surfaces(&bp), 6);
    double c[3] = {0.5, 0.5, 0.25};
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        double dot = 0;
        for (int a = 0; a < 3; a++) dot += (c[a] - p[a]) * n[a];
        assert_true(dot > 0);
    }
    size_t closed = bp.n;
    /* Open top (bit 2*2+1): one face fewer. */
    so->open_faces = 1u << 5;
    bnd_free(&bp);
    bnd_init(&bp, 3);
    assert_int_equal(geom_sample_scene(sc, 0.05, &bp, &e), ISPH_OK);
    assert_int_equal(count_surfaces(&bp), 5);
    assert_int_equal(bp.n, closed - cnt(0.8, 0.05) * cnt(0.6, 0.05));
    for (size_t i = 0; i < bp.n; i++) assert_true(bp.pos[3 * i + 2] < 0.5);
    bnd_free(&bp);
}

static void test_geom_cylinder_normals_radial_and_unit(void **state)
{
    struct scene *sc = test_scene(3, -1, 1, 0.02);
    struct scene_solid *so = add_solid(sc, SOLID_CYLINDER, "bar");
    set3(so->p0, -0.3, -0.2, -0.1);
    set3(so->p1, 0.4, 0.3, 0.2);
    so->radius = 0.05;
    so->caps = 1;
    const double s = 0.01;
    for (int hollow = 0; hollow < 2; hollow++) {
        so->hollow = hollow;
        struct bnd_points bp;
        bnd_init(&bp, 3);
        struct err_msg e;
        assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
        assert_int_equal(count_surfaces(&bp), 3); /* side and two caps */
        double w[3], L = 0;
        for (int a = 0; a < 3; a++) {
            w[a] = so->p1[a] - so->p0[a];
            L += w[a] * w[a];
        }
        L = sqrt(L);
        for (int a = 0; a < 3; a++) w[a] /= L;
        size_t nside = 0, ncap = 0;
        for (size_t i = 0; i < bp.n; i++) {
            const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
            assert_true(fabs(vnorm(n) - 1) < 1e-12);
            double d[3], t = 0;
            for (int a = 0; a < 3; a++) {
                d[a] = p[a] - so->p0[a];
                t += d[a] * w[a];
            }
            double rad[3];
            for (int a = 0; a < 3; a++) rad[a] = d[a] - t * w[a];
            double ndw = n[0] * w[0] + n[1] * w[1] + n[2] * w[2];
            if (fabs(ndw) < 1e-12) { /* side: radial, p on the radius */
                nside++;
                assert_true(fabs(vnorm(rad) - so->radius) < 1e-12);
                double sg = hollow ? -1 : 1;
                for (int a = 0; a < 3; a++) assert_true(fabs(n[a] - sg * rad[a] / so->radius) < 1e-12);
                assert_true(t > 0 && t < L);
            } else { /* cap: axial, solid points away from the cylinder */
                ncap++;
                assert_true(fabs(fabs(ndw) - 1) < 1e-12);
                assert_true(vnorm(rad) < so->radius);
                int at_end = fabs(t - L) < 1e-12;
                assert_true(at_end || fabs(t) < 1e-12);
                double away = at_end ? 1 : -1;
                assert_true(ndw * away * (hollow ? -1 : 1) > 0);
            }
        }
        /* Cap density ~ 1/s^2: disc area pi r^2. */
        double per_cap = ncap / 2.0, ideal = GEOM_TEST_PI * so->radius * so->radius / (s * s);
        assert_true(per_cap > 0.8 * ideal && per_cap < 1.6 * ideal);
        if (!hollow)
            report("cylinder r %.2f m, length %.3f m, spacing %.2f m: side %zu, caps %zu "
                   "(disc area/s^2 = %.1f each)",
                   so->radius, L, s, nside, ncap, ideal);
        bnd_free(&bp);
    }
}

static void test_geom_2d_circle_normals_radial_and_unit(void **state)
{
    struct scene *sc = test_scene(2, 0, 1, 0.02);
    struct scene_solid *so = add_solid(sc, SOLID_CYLINDER, "pipe");
    set3(so->p0, 0.5, 0.4, 0);
    so->radius = 0.1;
    struct bnd_points bp;
    bnd_init(&bp, 2);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_OK);
    assert_int_equal((long)bp.n, cnt(2 * GEOM_TEST_PI * 0.1, 0.02));
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        double dx = p[0] - 0.5, dy = p[1] - 0.4;
        assert_true(fabs(hypot(dx, dy) - 0.1) < 1e-12);
        assert_true(fabs(n[0] - dx / 0.1) < 1e-12 && fabs(n[1] - dy / 0.1) < 1e-12);
        assert_true(n[2] == 0 && p[2] == 0);
    }
    bnd_free(&bp);
}

static void test_geom_repeat_makes_shifted_copies_with_distinct_surfaces(void **state)
{
    struct scene *sc = test_scene(3, 0, 1, 0.01);
    struct scene_solid *so = add_solid(sc, SOLID_BOX, "bars");
    set3(so->lo, 0.1, 0.1, 0.1);
    set3(so->hi, 0.15, 0.6, 0.2);
    struct bnd_points one, bp;
    bnd_init(&one, 3);
    bnd_init(&bp, 3);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, 0.02, &one, &e), ISPH_OK);
    so->repeat = 4;
    set3(so->step, 0.1, 0, 0);
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_OK);
    assert_int_equal(bp.n, 4 * one.n);
    assert_int_equal(count_surfaces(&bp), 4 * 6);
    /* Copy k is copy 0 shifted by k * step, point for point. */
    for (int k = 0; k < 4; k++)
        for (size_t i = 0; i < one.n; i++) {
            size_t j = k * one.n + i;
            assert_true(fabs(bp.pos[3 * j] - (one.pos[3 * i] + 0.1 * k)) < 1e-12);
            assert_true(bp.pos[3 * j + 1] == one.pos[3 * i + 1]);
            assert_true(bp.normal[3 * j] == one.normal[3 * i]);
            assert_true(bp.solid[j] == 0);
        }
    /* A second solid continues the surface numbering. */
    struct scene_solid *p = add_solid(sc, SOLID_PLANE, "floor");
    set3(p->p0, 0, 0, 0.05);
    set3(p->normal, 0, 0, 1);
    bnd_free(&bp);
    bnd_init(&bp, 3);
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_OK);
    assert_int_equal(count_surfaces(&bp), 4 * 6 + 1);
    assert_int_equal(bp.solid[bp.n - 1], 1);
    bnd_free(&bp);
    bnd_free(&one);
}

static void check_error(struct scene *sc, int dim, const char *want)
{
    struct bnd_points bp;
    bnd_init(&bp, dim);
    double p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
    bnd_add(&bp, p, n, NULL, 7, 0); /* the store keeps what it had on failure */
    struct err_msg e = {{0}};
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_ERR);
    printf("    message: %s\n", e.text);
    assert_non_null(strstr(e.text, want));
    assert_int_equal(bp.n, 1);
    bnd_free(&bp);
}

static void test_geom_degenerate_polygon_reports_file_and_line(void **state)
{
    struct scene *sc = test_scene(3, 0, 1, 0.01);
    struct scene_solid *so = add_solid(sc, SOLID_POLYGON, "lid");
    so->line = 42;
    so->nvert = 3; /* collinear */
    set3(so->vert[0], 0.1, 0.1, 0.5);
    set3(so->vert[1], 0.3, 0.2, 0.5);
    set3(so->vert[2], 0.5, 0.3, 0.5);
    set3(so->normal, 0, 0, 1);
    check_error(sc, 3, "test.ini:42: polygon.lid: zero-area");
    /* Not planar. */
    so->nvert = 4;
    set3(so->vert[2], 0.5, 0.5, 0.5);
    set3(so->vert[3], 0.1, 0.5, 0.6);
    check_error(sc, 3, "test.ini:42: polygon.lid: vertices are not coplanar");
    /* Normal in the plane. */
    set3(so->vert[3], 0.1, 0.5, 0.5);
    set3(so->normal, 1, 0, 0);
    check_error(sc, 3, "test.ini:42: polygon.lid: normal");
    /* 2-D: a repeated vertex makes a zero-length segment. */
    sc = test_scene(2, 0, 1, 0.01);
    so = add_solid(sc, SOLID_POLYGON, "curb");
    so->line = 7;
    so->nvert = 3;
    set3(so->vert[0], 0.1, 0.1, 0);
    set3(so->vert[1], 0.1, 0.1, 0);
    set3(so->vert[2], 0.5, 0.1, 0);
    set3(so->normal, 0, 1, 0);
    check_error(sc, 2, "test.ini:7: polygon.curb: zero-length segment");
}

static void test_geom_degenerate_box_cylinder_plane_are_errors(void **state)
{
    struct scene *sc = test_scene(3, 0, 1, 0.01);
    struct scene_solid *so = add_solid(sc, SOLID_BOX, "flat");
    so->line = 3;
    set3(so->lo, 0.1, 0.1, 0.1);
    set3(so->hi, 0.5, 0.5, 0.1);
    check_error(sc, 3, "test.ini:3: box.flat: zero or negative extent along axis 2");
    sc = test_scene(3, 0, 1, 0.01);
    so = add_solid(sc, SOLID_CYLINDER, "wire");
    so->line = 5;
    set3(so->p0, 0.1, 0.1, 0.1);
    set3(so->p1, 0.5, 0.1, 0.1);
    so->radius = 0.001;
    check_error(sc, 3, "test.ini:5: cylinder.wire: radius");
    so->radius = 0.05;
    set3(so->p1, 0.1, 0.1, 0.1);
    check_error(sc, 3, "test.ini:5: cylinder.wire: axis end points");
    sc = test_scene(3, 0, 1, 0.01);
    so = add_solid(sc, SOLID_PLANE, "sky");
    so->line = 9;
    set3(so->p0, 0, 0, 5);
    set3(so->normal, 0, 0, -1);
    check_error(sc, 3, "test.ini:9: plane.sky: the plane does not cross the domain");
    sc = test_scene(3, 0, 1, 0.01);
    so = add_solid(sc, SOLID_BOX, "far");
    so->line = 11;
    set3(so->lo, 3, 3, 3);
    set3(so->hi, 4, 4, 4);
    check_error(sc, 3, "test.ini:11: box.far: no boundary point lies inside the domain");
}

static void test_geom_3d_polygon_sampled_inside_its_outline(void **state)
{
    struct scene *sc = test_scene(3, 0, 1, 0.01);
    struct scene_solid *so = add_solid(sc, SOLID_POLYGON, "ramp");
    /* A 0.4 m x 0.5 m rectangle tilted about x, and given with a normal that only roughly
     * points to the fluid side: the plane's own normal is used, oriented by it. */
    double c = cos(0.3), sn = sin(0.3);
    set3(so->vert[0], 0.2, 0.2, 0.2);
    set3(so->vert[1], 0.6, 0.2, 0.2);
    set3(so->vert[2], 0.6, 0.2 + 0.5 * c, 0.2 + 0.5 * sn);
    set3(so->vert[3], 0.2, 0.2 + 0.5 * c, 0.2 + 0.5 * sn);
    so->nvert = 4;
    set3(so->normal, 0, 0, 1);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_OK);
    assert_int_equal((long)bp.n, cnt(0.4, 0.02) * cnt(0.5, 0.02));
    double n0[3] = {0, -sn, c};
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        for (int a = 0; a < 3; a++) assert_true(fabs(n[a] - n0[a]) < 1e-12);
        double d[3] = {p[0] - 0.2, p[1] - 0.2, p[2] - 0.2};
        assert_true(fabs(d[0] * n0[0] + d[1] * n0[1] + d[2] * n0[2]) < 1e-12);
        double along = d[1] * c + d[2] * sn;
        assert_true(d[0] > 0 && d[0] < 0.4 && along > 0 && along < 0.5);
    }
    /* An L-shaped (non-convex) outline: only centres inside it. */
    bnd_free(&bp);
    bnd_init(&bp, 3);
    so->nvert = 6;
    set3(so->vert[0], 0.2, 0.2, 0.3);
    set3(so->vert[1], 0.6, 0.2, 0.3);
    set3(so->vert[2], 0.6, 0.4, 0.3);
    set3(so->vert[3], 0.4, 0.4, 0.3);
    set3(so->vert[4], 0.4, 0.6, 0.3);
    set3(so->vert[5], 0.2, 0.6, 0.3);
    set3(so->normal, 0, 0, -1);
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_OK);
    assert_int_equal(bp.n, 20 * 10 + 10 * 10);
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i;
        assert_true(bp.normal[3 * i + 2] == -1);
        assert_true(!(p[0] > 0.4 && p[1] > 0.4));
    }
    bnd_free(&bp);
}

static void test_geom_2d_polyline_normals_stay_on_the_fluid_side(void **state)
{
    /* A curb profile: street, curb face, sidewalk; fluid above. The vertical segment's
     * normal is perpendicular to the given normal and still comes out on the fluid side. */
    struct scene *sc = test_scene(2, 0, 1, 0.01);
    struct scene_solid *so = add_solid(sc, SOLID_POLYGON, "curb");
    so->nvert = 4;
    set3(so->vert[0], 0.0, 0.1, 0);
    set3(so->vert[1], 0.5, 0.1, 0);
    set3(so->vert[2], 0.5, 0.25, 0);
    set3(so->vert[3], 1.0, 0.25, 0);
    set3(so->normal, 0, 1, 0);
    struct bnd_points bp;
    bnd_init(&bp, 2);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_OK);
    assert_int_equal(count_surfaces(&bp), 3);
    assert_int_equal((long)bp.n, 2 * cnt(0.5, 0.02) + cnt(0.15, 0.02));
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        if (fabs(p[0] - 0.5) < 1e-12)
            assert_true(n[0] == -1 && n[1] == 0);
        else
            assert_true(n[0] == 0 && n[1] == 1);
    }
    bnd_free(&bp);
}

static void test_geom_plane_clipped_to_the_widened_domain(void **state)
{
    const double dx = 0.02, s = 0.05;
    struct scene *sc = test_scene(3, 0, 1, dx);
    struct scene_solid *so = add_solid(sc, SOLID_PLANE, "floor");
    set3(so->p0, 0, 0, 0.1);
    set3(so->normal, 0, 0, 1);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    long n1 = cnt(1 + 6 * dx, s);
    assert_int_equal((long)bp.n, n1 * n1);
    for (size_t i = 0; i < bp.n; i++) {
        assert_true(fabs(bp.pos[3 * i + 2] - 0.1) < 1e-12 && bp.normal[3 * i + 2] == 1);
        assert_true(bp.pos[3 * i] > -3 * dx && bp.pos[3 * i] < 1 + 3 * dx);
    }
    /* Periodic in x: exactly [0, 1) along x, spacing uniform across the seam. */
    sc->periodic[0] = 1;
    bnd_free(&bp);
    bnd_init(&bp, 3);
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    assert_int_equal((long)bp.n, cnt(1, s) * n1);
    double xmin = 1, xmax = 0;
    for (size_t i = 0; i < bp.n; i++) {
        xmin = fmin(xmin, bp.pos[3 * i]);
        xmax = fmax(xmax, bp.pos[3 * i]);
    }
    assert_true(fabs(xmin + (1 - xmax) - 1.0 / cnt(1, s)) < 1e-12);
    /* A tilted plane: points on the plane, inside the clip box, normal as given. */
    sc->periodic[0] = 0;
    double nn[3] = {0.3, -0.2, 0.9}, l = vnorm(nn);
    for (int a = 0; a < 3; a++) so->normal[a] = nn[a] / l;
    set3(so->p0, 0.5, 0.5, 0.4);
    bnd_free(&bp);
    bnd_init(&bp, 3);
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    double area = 0;
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i;
        double d = 0;
        for (int a = 0; a < 3; a++) {
            d += (p[a] - so->p0[a]) * so->normal[a];
            assert_true(fabs(bp.normal[3 * i + a] - so->normal[a]) < 1e-12);
            assert_true(p[a] >= -3 * dx - 1e-12 && p[a] <= 1 + 3 * dx + 1e-12);
        }
        assert_true(fabs(d) < 1e-12);
    }
    /* The cut of a plane with a cube of side 1.12 m that is nearly horizontal has an area
     * of about 1.12^2 / |n_z|. */
    area = 1.12 * 1.12 / so->normal[2];
    assert_true(bp.n > 0.9 * area / (s * s) && bp.n < 1.2 * area / (s * s));
    report("tilted plane: %zu points, area/s^2 = %.0f", bp.n, area / (s * s));
    bnd_free(&bp);
}

/* A box spanning a periodic axis continues across the seam: it has no face there (its end
 * faces would stand as a wall across the flow). One that ends short of the far side keeps
 * its end face on the seam: water lies beyond it, at the other end of the period. */
static void test_geom_box_spanning_a_periodic_axis_has_no_seam_face(void **state)
{
    const double s = 0.01;
    for (int reach = 0; reach < 2; reach++) {
        struct scene *sc = test_scene(3, 0, 0.1, s);
        sc->periodic[0] = 1;
        struct scene_solid *so = add_solid(sc, SOLID_BOX, "street");
        set3(so->lo, 0, 0, 0);
        set3(so->hi, reach ? 0.1 : 0.07, 0.1, 0.02);
        struct bnd_points bp;
        bnd_init(&bp, 3);
        struct err_msg e;
        assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
        size_t seam = 0, top = 0;
        for (size_t i = 0; i < bp.n; i++) {
            if (fabs(bp.normal[3 * i]) > 0.5 && (bp.pos[3 * i] < 1e-12 || bp.pos[3 * i] > 0.1 - 1e-12))
                seam++;
            if (bp.normal[3 * i + 2] > 0.5) top++;
        }
        if (reach)
            assert_int_equal(seam, 0);
        else
            assert_int_equal(seam, cnt(0.1, s) * cnt(0.02, s)); /* the end face at x = 0 */
        assert_int_equal(top, cnt(reach ? 0.1 : 0.07, s) * cnt(0.1, s));
        bnd_free(&bp);
    }
}

/* A patch side is shut where another solid stands on the fluid side one point further on
 * (a concave corner: a curb on a floor), open where the surface ends at a convex edge (the
 * curb's top edges): only open sides make edges (bnd_hit.edge). */
static void test_geom_patch_sides_shut_at_concave_corners_open_at_convex_edges(void **state)
{
    const double s = 0.01;
    struct scene *sc = test_scene(3, 0, 0.2, s);
    struct scene_solid *fl = add_solid(sc, SOLID_BOX, "floor");
    set3(fl->lo, -0.1, -0.1, -0.05);
    set3(fl->hi, 0.3, 0.3, 0);
    struct scene_solid *cu = add_solid(sc, SOLID_BOX, "curb");
    set3(cu->lo, 0.1, -0.1, -0.05);
    set3(cu->hi, 0.15, 0.3, 0.05);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    int floor_next = 0, curb_foot = 0, curb_top = 0;
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        if (p[1] < 0.05 || p[1] > 0.15) continue; /* away from the clip box's ends */
        const unsigned sh = bp.shut[i];
        if (n[2] > 0.5 && p[2] == 0 && fabs(p[0] - 0.095) < 1e-9) { /* floor, last row before the curb */
            floor_next++;
            assert_true(sh != 0);
        }
        if (n[0] < -0.5 && fabs(p[2] - 0.005) < 1e-9) { /* curb face, lowest row above the floor */
            curb_foot++;
            assert_true(sh != 0);
        }
        if (n[2] > 0.5 && fabs(p[2] - 0.05) < 1e-9) { /* curb top: both long edges convex */
            curb_top++;
            assert_int_equal(sh, 0);
        }
    }
    assert_true(floor_next > 5 && curb_foot > 5 && curb_top > 5);
    bnd_free(&bp);
}

static void test_geom_box_wall_beyond_the_domain_is_clipped(void **state)
{
    const double dx = 0.01;
    struct scene *sc = test_scene(3, 0, 1, dx);
    struct scene_solid *so = add_solid(sc, SOLID_BOX, "ground");
    set3(so->lo, -5, -5, -1);
    set3(so->hi, 5, 5, 0.2);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, 0.02, &bp, &e), ISPH_OK);
    /* Only the top face cuts the widened domain. */
    assert_int_equal(count_surfaces(&bp), 1);
    assert_int_equal((long)bp.n, cnt(1 + 6 * dx, 0.02) * cnt(1 + 6 * dx, 0.02));
    bnd_free(&bp);
}

static void test_geom_faces_in_contact_are_removed(void **state)
{
    /* A curb block standing on a floor block: the block's bottom and the floor under it
     * face into each other's solid and must go. */
    struct scene *sc = test_scene(3, 0, 1, 0.01);
    struct scene_solid *f = add_solid(sc, SOLID_BOX, "floor");
    set3(f->lo, -1, -1, -1);
    set3(f->hi, 2, 2, 0.1);
    struct scene_solid *c = add_solid(sc, SOLID_BOX, "curb");
    set3(c->lo, 0.3, -1, 0.1);
    set3(c->hi, 0.5, 2, 0.25);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    const double s = 0.02;
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        if (bp.solid[i] == 0)
            assert_false(p[0] > 0.3 && p[0] < 0.5); /* floor under the curb */
        else
            assert_false(n[2] < 0); /* curb bottom */
    }
    /* Signed distance right next to the foot of the curb is positive. */
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&bp, lo, hi, 0.05, per);
    for (int k = 0; k < 2000; k++) {
        double x[3] = {urange(0.2, 0.6), urange(0, 1), urange(0.11, 0.3)};
        if (x[0] > 0.3 - s && x[0] < 0.5 + s && x[2] < 0.25 + s) continue; /* near/in curb */
        struct bnd_hit h;
        bnd_nearest(&bp, x, 0.05, &h);
        if (h.idx >= 0) assert_true(h.dist > 0);
    }
    bnd_free(&bp);
}

static void test_geom_box_on_tank_bottom_and_wall_loses_contact_faces(void **state)
{
    /* A 2-D street tank with a curb on its bottom, pushed against the right wall, and a
     * second tank beside it: the curb's bottom and right side face the tank's material and
     * go, so does the tank under and beside the curb; the shared wall of the two tanks stays
     * (two compartments). */
    struct scene *sc = test_scene(2, 0, 2, 0.01);
    struct scene_solid *t = add_solid(sc, SOLID_BOX, "street");
    set3(t->lo, 0, 0, 0);
    set3(t->hi, 1, 0.5, 0);
    t->hollow = 1;
    t->open_faces = 1u << 3;
    struct scene_solid *c = add_solid(sc, SOLID_BOX, "curb");
    set3(c->lo, 0.8, 0, 0);
    set3(c->hi, 1, 0.15, 0);
    struct scene_solid *t2 = add_solid(sc, SOLID_BOX, "shaft");
    set3(t2->lo, 1, 0, 0);
    set3(t2->hi, 1.5, 0.5, 0);
    t2->hollow = 1;
    struct bnd_points bp;
    bnd_init(&bp, 2);
    struct err_msg e;
    const double s = 0.02;
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    long curb_top = 0, curb_left = 0, street_right = 0, shaft_left = 0;
    for (size_t i = 0; i < bp.n; i++) {
        const double *p = bp.pos + 3 * i, *n = bp.normal + 3 * i;
        if (bp.solid[i] == 1) {
            assert_false(n[1] < 0 || n[0] > 0); /* bottom (on the floor), right (on the wall) */
            curb_top += n[1] > 0;
            curb_left += n[0] < 0;
        } else if (bp.solid[i] == 0) {
            assert_false(p[0] > 0.8 && p[1] < 0.15); /* tank under or beside the curb */
            street_right += n[0] < 0;
        } else {
            shaft_left += n[0] > 0;
        }
    }
    assert_int_equal(curb_top, cnt(0.2, s));
    assert_int_equal(curb_left, cnt(0.15, s));
    assert_int_equal(street_right, cnt(0.5, s) - 7); /* less y = 0.01 .. 0.13 beside the curb */
    assert_int_equal(shaft_left, cnt(0.5, s));
    /* Signed distance near the foot of the curb and above it is positive. */
    double lo[3] = {0, 0, 0}, hi[3] = {2, 2, 0};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&bp, lo, hi, 0.05, per);
    for (int k = 0; k < 4000; k++) {
        double x[3] = {urange(0.6, 0.999), urange(0.001, 0.3), 0};
        if (x[0] > 0.8 - s && x[1] < 0.15 + s) continue; /* in or within a spacing of the curb */
        if (x[0] > 1 - s || x[1] < s) continue;          /* within a spacing of the tank */
        struct bnd_hit h;
        bnd_nearest(&bp, x, 0.05, &h);
        if (h.idx >= 0) assert_true(h.dist > 0);
    }
    bnd_free(&bp);
}

static void check_signed_distance(int dim)
{
    struct scene *sc = test_scene(dim, 0, 1, 0.01);
    struct scene_solid *so = add_solid(sc, SOLID_BOX, "block");
    /* Sides that are not multiples of the spacing: faces get different spacings. */
    set3(so->lo, 0.3, 0.35, dim == 3 ? 0.2 : 0);
    set3(so->hi, 0.7034, 0.6071, dim == 3 ? 0.4513 : 0);
    struct bnd_points bp;
    bnd_init(&bp, dim);
    struct err_msg e;
    const double s = 0.01, cell = 0.04;
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, dim == 3 ? 1 : 0};
    int per[3] = {0, 0, 0};
    bnd_build_cells(&bp, lo, hi, cell, per);
    int tested = 0, band = 0, wrong = 0;
    double worst = 0;
    while (tested < 5000) {
        double x[3] = {urange(0.2, 0.8), urange(0.25, 0.7), dim == 3 ? urange(0.1, 0.55) : 0};
        double sd = box_sd(dim, so->lo, so->hi, x);
        if (fabs(sd) > 0.7 * cell) continue; /* nearest point then within reach */
        struct bnd_hit h;
        bnd_nearest(&bp, x, cell, &h);
        assert_true(h.idx >= 0);
        if (fabs(sd) < s) { /* within a spacing: convex edges may flip it; measured only */
            band++;
            if ((h.dist > 0) != (sd > 0)) {
                wrong++;
                worst = fmax(worst, fabs(h.dist));
            }
            continue;
        }
        if (sd < 0)
            assert_true(h.dist < 0);
        else
            assert_true(h.dist > 0);
        tested++;
    }
    report("%d-D box: sign right for all %d samples beyond one spacing; within one spacing "
           "%d of %d wrong (|dist| <= %.3g spacings)",
           dim, tested, wrong, band, worst / s);
    bnd_free(&bp);
}

static void test_geom_signed_distance_negative_inside_solid_box(void **state)
{
    check_signed_distance(2);
    check_signed_distance(3);
}

static void test_geom_point_counts_small_example(void **state)
{
    /* One of each primitive in a 1 m cube at spacing 0.05 m, for the record. */
    struct scene *sc = test_scene(3, 0, 1, 0.025);
    struct scene_solid *b = add_solid(sc, SOLID_BOX, "box");
    set3(b->lo, 0.1, 0.1, 0.1);
    set3(b->hi, 0.3, 0.4, 0.2);
    struct scene_solid *t = add_solid(sc, SOLID_BOX, "tank");
    set3(t->lo, 0, 0, 0);
    set3(t->hi, 1, 1, 0.5);
    t->hollow = 1;
    t->open_faces = 1u << 5;
    struct scene_solid *p = add_solid(sc, SOLID_POLYGON, "triangle");
    p->nvert = 3;
    set3(p->vert[0], 0.5, 0.5, 0.3);
    set3(p->vert[1], 0.9, 0.5, 0.3);
    set3(p->vert[2], 0.5, 0.9, 0.3);
    set3(p->normal, 0, 0, 1);
    struct scene_solid *c = add_solid(sc, SOLID_CYLINDER, "bar");
    set3(c->p0, 0.6, 0.2, 0.1);
    set3(c->p1, 0.6, 0.8, 0.1);
    c->radius = 0.02;
    c->caps = 1;
    c->repeat = 3;
    set3(c->step, 0.1, 0, 0);
    struct scene_solid *pl = add_solid(sc, SOLID_PLANE, "lid");
    set3(pl->p0, 0, 0, 0.9);
    set3(pl->normal, 0, 0, -1);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e;
    assert_int_equal(geom_sample_scene(sc, 0.05, &bp, &e), ISPH_OK);
    size_t per_solid[5] = {0};
    for (size_t i = 0; i < bp.n; i++) per_solid[bp.solid[i]]++;
    report("spacing 0.05 m: box 0.2x0.3x0.1 %zu, tank 1x1x0.5 open top %zu, triangle legs 0.4 "
           "%zu, 3 bars r 0.02 x 0.6 with caps %zu, plane %zu; %d surfaces",
           per_solid[0], per_solid[1], per_solid[2], per_solid[3], per_solid[4], count_surfaces(&bp));
    assert_int_equal(per_solid[0], 2 * (4 * 6 + 6 * 2 + 4 * 2));
    bnd_free(&bp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_geom_2d_hollow_box_open_top_gives_three_sides_inward),
        cmocka_unit_test(test_geom_3d_solid_box_points_on_surface_normals_outward),
        cmocka_unit_test(test_geom_3d_hollow_tank_normals_point_into_the_fluid),
        cmocka_unit_test(test_geom_cylinder_normals_radial_and_unit),
        cmocka_unit_test(test_geom_2d_circle_normals_radial_and_unit),
        cmocka_unit_test(test_geom_repeat_makes_shifted_copies_with_distinct_surfaces),
        cmocka_unit_test(test_geom_degenerate_polygon_reports_file_and_line),
        cmocka_unit_test(test_geom_degenerate_box_cylinder_plane_are_errors),
        cmocka_unit_test(test_geom_3d_polygon_sampled_inside_its_outline),
        cmocka_unit_test(test_geom_2d_polyline_normals_stay_on_the_fluid_side),
        cmocka_unit_test(test_geom_plane_clipped_to_the_widened_domain),
        cmocka_unit_test(test_geom_box_spanning_a_periodic_axis_has_no_seam_face),
        cmocka_unit_test(test_geom_patch_sides_shut_at_concave_corners_open_at_convex_edges),
        cmocka_unit_test(test_geom_box_wall_beyond_the_domain_is_clipped),
        cmocka_unit_test(test_geom_faces_in_contact_are_removed),
        cmocka_unit_test(test_geom_box_on_tank_bottom_and_wall_loses_contact_faces),
        cmocka_unit_test(test_geom_signed_distance_negative_inside_solid_box),
        cmocka_unit_test(test_geom_point_counts_small_example),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
