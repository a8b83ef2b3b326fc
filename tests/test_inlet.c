/* test_inlet.c - drain-inlet building blocks: grate bars and open area, blockage,
 * taper, normals, STL import against the box primitive, errors, scene files in runs/. */
#include <glob.h>
#include <math.h>
#include <unistd.h>

#include "testutil.h"

#include "boundary.h"
#include "geometry.h"
#include "inlet.h"
#include "scene.h"
#include "sim.h"
#include "stl.h"

static struct scene the_scene, other_scene;

/* A small street with one grate; `extra` adds keys to [grate.g] (a few lines of INI). */
static void load_inlet(struct scene *sc, const char *extra, const char *const *ov, int nov)
{
    char text[4096];
    snprintf(text, sizeof text,
             "[scene]\ndim = 3\nseed = 7\n"
             "[domain]\nlo = 0, 0, -0.30\nhi = 0.45, 0.47, 0.34\n"
             "[particles]\ndx = 1 cm\n"
             "[street.s]\nlo = 0, 0, -0.05\nhi = 0.45, 0.32, 0\ncurb_height = 0.3\n"
             "[grate.g]\nposition = 0.10\nlength = 0.25\nwidth = 0.12\nframe = 1 cm\n"
             "bar_width = 1 cm\nbar_depth = 2 cm\nbar_spacing = 2 cm\nshaft_depth = 0.25\n%s"
             "[inflow.in]\nlo = 0, 0.04, 0\nhi = 0.45, 0.04, 0.01\ndirection = +y\nflow_rate = 20 l/min\n"
             "[time]\nt_end = 1\n",
             extra ? extra : "");
    struct err_msg e = {{0}};
    int rc = scene_load_string(sc, "inlet_test.ini", text, ov, nov, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
}

static int find_solid(const struct scene *sc, const char *name)
{
    for (int i = 0; i < sc->nsolid; i++)
        if (strcmp(sc->solid[i].name, name) == 0) return i;
    return -1;
}

/* 7 bars of 1 cm with nominal 2 cm gaps fit exactly in the 23 cm clear span; the open area
 * measured on a grid of the solids (inside tests) matches the reported one to the grid's
 * error: each of the gaps' edges (14 bar sides, 4 frame sides) misclassifies at most a
 * strip q/2 wide. */
static void test_grate_bar_count_and_open_area_ratio(void **state)
{
    (void)state;
    struct scene *sc = &the_scene;
    load_inlet(sc, NULL, NULL, 0);
    const struct scene_grate *g = &sc->grate[0];
    assert_int_equal(g->nbars, 7);
    assert_true(fabs(g->gap - 0.02) < 1e-12);
    assert_true(fabs(g->open_area - 0.16 * 0.10) < 1e-12);
    /* the same figures in the run's inlet_geometry.csv */
    struct err_msg e = {{0}};
    assert_int_equal(inlet_write_geometry(sc, tu_tmp("inlet_test_geometry.csv"), &e), ISPH_OK);
    FILE *f = fopen(tu_tmp("inlet_test_geometry.csv"), "r");
    assert_non_null(f);
    char line[512], name[64];
    int nb = 0;
    double L, W, gap, area;
    assert_non_null(fgets(line, sizeof line, f));
    assert_int_equal(fscanf(f, "%63[^,],%lf,%lf,%d,%lf,%lf", name, &L, &W, &nb, &gap, &area), 6);
    fclose(f);
    assert_string_equal(name, "g");
    assert_int_equal(nb, 7);
    assert_true(fabs(gap - 0.02) < 1e-9 && fabs(area - 0.016) < 1e-9 && L == 0.25 && W == 0.12);
    /* nominal spacing that does not fit: the nearest count, equal gaps */
    const char *ov[] = {"grate.g.bar_spacing=0.025"};
    load_inlet(&other_scene, NULL, ov, 1);
    const struct scene_grate *h = &other_scene.grate[0];
    assert_int_equal(h->nbars, (int)lround((0.23 - 0.025) / 0.035));
    assert_true(fabs((h->nbars + 1) * h->gap + h->nbars * 0.01 - 0.23) < 1e-12);
    /* measured: grid of spacing q over the opening, half-way down the bars */
    const double q = 0.5e-3, z = g->z_top - 0.5 * g->bar_depth;
    long open = 0, all = 0;
    for (double y = g->y0 + 0.5 * q; y < g->y1; y += q)
        for (double x = g->x0 + 0.5 * q; x < g->x1; x += q) {
            double p[3] = {x, y, z};
            all++;
            open += !sim_inside_solid(sc, p);
        }
    const double ratio = (double)open / all, want = g->open_area / (g->length * g->width);
    const double tol = (14 * 0.10 + 2 * 0.23 + 2 * 0.10) * 0.5 * q / (g->length * g->width);
    report("open-area ratio: reported %.5f, measured on a %.1f mm grid %.5f (tolerance %.5f)", want, q * 1e3,
           ratio, tol);
    assert_true(fabs(ratio - want) <= tol);
    /* parallel bars: spaced across the 10 cm clear width */
    const char *ov2[] = {"grate.g.bars=parallel"};
    load_inlet(&other_scene, NULL, ov2, 1);
    h = &other_scene.grate[0];
    assert_int_equal(h->nbars, (int)lround((0.10 - 0.02) / 0.03));
    assert_true(fabs(h->open_area - (0.10 - h->nbars * 0.01) * 0.23) < 1e-12);
    int b = find_solid(&other_scene, "g_bars");
    assert_true(b >= 0);
    assert_true(other_scene.solid[b].hi[0] - other_scene.solid[b].lo[0] > 0.2); /* along the curb */
}

/* 20 % of the open area covered by plates: measured on a 0.5 mm grid of the plate boxes
 * over the gaps; the same seed gives the same plates, another seed others. */
static void test_blockage_fraction_and_seed(void **state)
{
    (void)state;
    struct scene *sc = &the_scene;
    load_inlet(sc, "blockage = 0.2\nplate_size = 4 cm\n", NULL, 0);
    const struct scene_grate *g = &sc->grate[0];
    assert_true(g->nplates > 0);
    assert_true(fabs(g->blocked_area / g->open_area - 0.2) < 1e-9);
    const double q = 0.5e-3, zgap = g->z_top - 0.5 * g->bar_depth, zplate = g->z_top + 0.001;
    long open = 0, covered = 0;
    for (double y = g->y0 + 0.5 * q; y < g->y1; y += q)
        for (double x = g->x0 + 0.5 * q; x < g->x1; x += q) {
            double p[3] = {x, y, zgap}, r[3] = {x, y, zplate};
            if (sim_inside_solid(sc, p)) continue;
            open++;
            covered += sim_inside_solid(sc, r);
        }
    const double frac = (double)covered / open;
    /* a grid of spacing q misclassifies at most a strip q/2 wide along each edge: the plates'
     * edges (covered area) and the gaps' edges (open area, 2.06 m of them) */
    const double tol = (g->nplates * 4 * 0.04 + 0.2 * 2.06) * 0.5 * q / g->open_area;
    report("blockage: %d plates, requested 0.2000, measured %.4f (tolerance %.4f)", g->nplates, frac, tol);
    assert_true(fabs(frac - 0.2) <= tol);
    /* reproducible */
    load_inlet(&other_scene, "blockage = 0.2\nplate_size = 4 cm\n", NULL, 0);
    int p1 = find_solid(sc, "g_plate1"), p2 = find_solid(&other_scene, "g_plate1");
    assert_true(p1 >= 0 && p2 >= 0);
    assert_memory_equal(sc->solid[p1].lo, other_scene.solid[p2].lo, sizeof sc->solid[p1].lo);
    const char *ov[] = {"scene.seed=8"};
    load_inlet(&other_scene, "blockage = 0.2\nplate_size = 4 cm\n", ov, 1);
    p2 = find_solid(&other_scene, "g_plate1");
    assert_true(memcmp(sc->solid[p1].lo, other_scene.solid[p2].lo, sizeof sc->solid[p1].lo) != 0);
}

/* The taper's inclined surface: its boundary points lie on the plane from the pavement at
 * y = yf - L down to z = -drop at y = yf, with the normal at atan(drop / L) from vertical. */
static void test_taper_angle_and_surface(void **state)
{
    (void)state;
    struct scene *sc = &the_scene;
    load_inlet(sc, "taper_length = 8 cm\ntaper_drop = 2 cm\n", NULL, 0);
    const struct scene_grate *g = &sc->grate[0];
    assert_true(fabs(g->z_top + 0.02) < 1e-12);
    int w = find_solid(sc, "g_taper");
    assert_true(w >= 0);
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e = {{0}};
    assert_int_equal(geom_sample_scene(sc, 0.005, &bp, &e), ISPH_OK);
    const double L = 0.08, D = 0.02, yf = g->y0, want = atan2(D, L);
    long n = 0;
    for (size_t i = 0; i < bp.n; i++) {
        if (bp.solid[i] != w) continue;
        const double *p = bp.pos + 3 * i, *nn = bp.normal + 3 * i;
        /* everything of the wedge but its slope faces another solid and was dropped */
        double ang = acos(nn[2]);
        assert_true(fabs(ang - want) < 1e-9);
        assert_true(nn[1] > 0 && fabs(nn[0]) < 1e-12); /* toward the opening, up */
        double zplane = -D * (p[1] - (yf - L)) / L;
        assert_true(fabs(p[2] - zplane) < 1e-9);
        n++;
    }
    report("taper: %ld points on the slope, angle %.4f deg (drop/length %.3f)", n,
           want * 180 / 3.14159265358979, D / L);
    /* slope area / spacing^2 points, to the rounding of the grid */
    const double area = 0.25 * hypot(L, D);
    assert_true(n > 0.8 * area / (0.005 * 0.005) && n < 1.2 * area / (0.005 * 0.005));
    /* the lattice under the slope is solid, above it fluid */
    double under[3] = {0.2, yf - 0.5 * L, -0.5 * D * 0.5 - 0.005}, over[3] = {0.2, yf - 0.5 * L, 0.005};
    assert_true(sim_inside_solid(sc, under));
    assert_false(sim_inside_solid(sc, over));
    bnd_free(&bp);
}

/* Every boundary point of the inlet scenes (plain, blocked, tapered) has its fluid side
 * outside every solid, and (for boxes and meshes) its other side inside its own solid. */
static void test_inlet_normals_point_into_fluid(void **state)
{
    (void)state;
    const char *extra[3] = {
        NULL, "blockage = 0.2\n",
        "taper_length = 8 cm\ntaper_drop = 2 cm\nstrip_height = 5 cm\nstrip_length = 5 cm\n"};
    for (int c = 0; c < 3; c++) {
        struct scene *sc = &the_scene;
        load_inlet(sc, extra[c], NULL, 0);
        struct bnd_points bp;
        bnd_init(&bp, 3);
        struct err_msg e = {{0}};
        const double s = 0.005;
        assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
        long bad = 0, checked = 0;
        for (size_t i = 0; i < bp.n; i++) {
            double out[3], in[3];
            for (int k = 0; k < 3; k++) {
                out[k] = bp.pos[3 * i + k] + 0.1 * s * bp.normal[3 * i + k];
                in[k] = bp.pos[3 * i + k] - 0.1 * s * bp.normal[3 * i + k];
            }
            if (sim_inside_solid(sc, out)) bad++;
            const struct scene_solid *so = &sc->solid[bp.solid[i]];
            if (so->kind == SOLID_BOX || so->kind == SOLID_MESH) {
                checked++;
                if (!sim_inside_solid(sc, in)) bad++;
            }
        }
        report("inlet scene %d: %zu boundary points, %ld with the solid side checked, %ld wrong", c, bp.n,
               checked, bad);
        assert_int_equal(bad, 0);
        bnd_free(&bp);
    }
}

/* ---- STL ---- */

static void box_mesh(struct stl_mesh *m, const double lo[3], const double hi[3])
{
    memset(m, 0, sizeof *m);
    double v[8][3];
    for (int i = 0; i < 8; i++)
        for (int k = 0; k < 3; k++) v[i][k] = (i >> k) & 1 ? hi[k] : lo[k];
    /* faces as quads, counterclockwise seen from outside (outward normals, as the reader
     * requires) */
    static const int Q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (int f = 0; f < 6; f++) {
        stl_add_tri(m, v[Q[f][0]], v[Q[f][1]], v[Q[f][2]]);
        stl_add_tri(m, v[Q[f][0]], v[Q[f][2]], v[Q[f][3]]);
    }
}

static void write_ascii(const char *path, const struct stl_mesh *m)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "solid box\n");
    for (size_t t = 0; t < m->ntri; t++) {
        fprintf(f, "  facet normal 0 0 0\n    outer loop\n");
        for (int i = 0; i < 3; i++)
            fprintf(f, "      vertex %.17g %.17g %.17g\n", m->tri[t][i][0], m->tri[t][i][1], m->tri[t][i][2]);
        fprintf(f, "    endloop\n  endfacet\n");
    }
    fprintf(f, "endsolid box\n");
    fclose(f);
}

static int cmp_pt(const void *a, const void *b)
{
    const double *p = a, *q = b;
    for (int k = 0; k < 6; k++)
        if (p[k] != q[k]) return p[k] < q[k] ? -1 : 1;
    return 0;
}

/* Sorted (position, normal) rows of bp. */
static double *rows(const struct bnd_points *bp)
{
    double *r = malloc(bp->n * 6 * sizeof *r);
    for (size_t i = 0; i < bp->n; i++)
        for (int k = 0; k < 3; k++) {
            r[6 * i + k] = bp->pos[3 * i + k];
            r[6 * i + 3 + k] = bp->normal[3 * i + k];
        }
    qsort(r, bp->n, 6 * sizeof *r, cmp_pt);
    return r;
}

static void sample_text(struct scene *sc, const char *text, struct bnd_points *bp)
{
    struct err_msg e = {{0}};
    int rc = scene_load_string(sc, tu_tmp("stl_test.ini"), text, NULL, 0, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
    bnd_init(bp, 3);
    rc = geom_sample_scene(sc, 0.5 * sc->dx, bp, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
}

/* A box written as a binary and as an ASCII STL gives exactly the box primitive's boundary
 * points and normals (corners exact in float32, so binary is exact too). */
static void test_stl_box_equals_box_primitive(void **state)
{
    (void)state;
    const double lo[3] = {0.25, 0.125, 0.0625}, hi[3] = {0.5, 0.4375, 0.3125};
    struct stl_mesh m;
    box_mesh(&m, lo, hi);
    struct err_msg e = {{0}};
    assert_int_equal(stl_write_binary(tu_tmp("inlet_test_box.stl"), &m, &e), ISPH_OK);
    write_ascii(tu_tmp("inlet_test_box_ascii.stl"), &m);
    /* inside test of the mesh */
    double pin[3] = {0.3, 0.2, 0.1}, pout[3] = {0.6, 0.2, 0.1}, pedge[3] = {0.25 - 1e-9, 0.2, 0.1};
    assert_true(stl_inside(&m, pin));
    assert_false(stl_inside(&m, pout));
    assert_false(stl_inside(&m, pedge));
    stl_free(&m);
    const char *head = "[scene]\ndim = 3\n[domain]\nlo = 0, 0, 0\nhi = 1, 1, 1\n[particles]\ndx = 0.02\n"
                       "[time]\nt_end = 1\n[fluid.w]\nlo = 0.6, 0.6, 0.6\nhi = 0.7, 0.7, 0.7\n";
    char t1[2048], t2[2048], t3[2048];
    snprintf(t1, sizeof t1, "%s[box.b]\nlo = 0.25, 0.125, 0.0625\nhi = 0.5, 0.4375, 0.3125\n", head);
    snprintf(t2, sizeof t2, "%s[stl.b]\nfile = %s\n", head, tu_tmp("inlet_test_box.stl"));
    snprintf(t3, sizeof t3, "%s[stl.b]\nfile = inlet_test_box_ascii.stl\n",
             head); /* relative to the scene file's folder, the scratch folder */
    struct bnd_points a, b, c;
    sample_text(&the_scene, t1, &a);
    sample_text(&other_scene, t2, &b);
    assert_int_equal(a.n, b.n);
    double *ra = rows(&a), *rb = rows(&b);
    for (size_t i = 0; i < 6 * a.n; i++)
        if (ra[i] != rb[i]) {
            fprintf(stderr, "row %zu col %zu: box %.17g stl %.17g\n", i / 6, i % 6, ra[i], rb[i]);
            break;
        }
    assert_memory_equal(ra, rb, a.n * 6 * sizeof *ra);
    sample_text(&other_scene, t3, &c);
    assert_int_equal(a.n, c.n);
    double *rc = rows(&c);
    assert_memory_equal(ra, rc, a.n * 6 * sizeof *ra);
    /* and the same patches (grid cells): the same edges (bnd_hit.edge). The tangent may
     * differ in sign only */
    for (size_t i = 0; i < a.n; i++) {
        assert_true(fabs(a.half[2 * i] - b.half[2 * i]) < 1e-12 &&
                    fabs(a.half[2 * i + 1] - b.half[2 * i + 1]) < 1e-12);
        double dot = 0;
        for (int k = 0; k < 3; k++) dot += a.tu[3 * i + k] * b.tu[3 * i + k];
        assert_true(fabs(fabs(dot) - 1) < 1e-12);
    }
    /* one surface per face, as the box */
    int sa = 0, sb = 0;
    for (size_t i = 0; i < a.n; i++) sa = a.surf[i] > sa ? a.surf[i] : sa;
    for (size_t i = 0; i < b.n; i++) sb = b.surf[i] > sb ? b.surf[i] : sb;
    assert_int_equal(sa, sb);
    report("STL box (binary and ASCII) = box primitive: %zu points, %d surfaces, identical", a.n, sa + 1);
    /* scale and offset: a box in mm moved by 0.1 m is the moved box */
    box_mesh(&m, (double[3]){250, 125, 62.5}, (double[3]){500, 437.5, 312.5});
    assert_int_equal(stl_write_binary(tu_tmp("inlet_test_box_mm.stl"), &m, &e), ISPH_OK);
    stl_free(&m);
    snprintf(t2, sizeof t2, "%s[stl.b]\nfile = %s\nscale = 0.001\noffset = 0.125, 0, 0\n", head,
             tu_tmp("inlet_test_box_mm.stl"));
    snprintf(t1, sizeof t1, "%s[box.b]\nlo = 0.375, 0.125, 0.0625\nhi = 0.625, 0.4375, 0.3125\n", head);
    struct bnd_points d, f;
    sample_text(&the_scene, t1, &d);
    sample_text(&other_scene, t2, &f);
    assert_int_equal(d.n, f.n);
    double *rd = rows(&d), *rf = rows(&f);
    double worst = 0;
    for (size_t i = 0; i < 6 * d.n; i++) worst = fmax(worst, fabs(rd[i] - rf[i]));
    report("STL in mm with scale and offset: worst difference %.3g m (float32 of 0.001 scaling)", worst);
    assert_true(worst < 1e-9);
    free(ra), free(rb), free(rc), free(rd), free(rf);
    bnd_free(&a), bnd_free(&b), bnd_free(&c), bnd_free(&d), bnd_free(&f);
}

/* Mesh solids of sc that are closed and outward (stl_check with outward); fails on others. */
static int outward_meshes(const struct scene *sc)
{
    int n = 0;
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *so = &sc->solid[i];
        if (so->kind != SOLID_MESH) continue;
        struct err_msg e = {{0}};
        const struct stl_mesh *me = stl_get(so->mesh);
        assert_non_null(me);
        if (stl_check(me, 1, so->name, &e) != ISPH_OK) fail_msg("%s", e.text);
        n++;
    }
    return n;
}

/* The taper's wedge is built in memory, not read from a file, and is held to more than a
 * file: closed, each edge run once each way, positive volume (the vertex order gives the
 * outward normal); in the small scene and in runs/case3_tapered.ini. */
static void test_generated_wedge_is_closed_and_outward(void **state)
{
    (void)state;
    load_inlet(&the_scene, "taper_length = 8 cm\ntaper_drop = 2 cm\n", NULL, 0);
    assert_int_equal(outward_meshes(&the_scene), 1);
    struct err_msg e = {{0}};
    if (scene_load(&other_scene, "runs/case3_tapered.ini", NULL, 0, &e) != ISPH_OK) fail_msg("%s", e.text);
    const int n = outward_meshes(&other_scene);
    report("runs/case3_tapered.ini: %d generated mesh(es), closed and outward", n);
    assert_true(n >= 1);
}

static void expect_error(const char *text, const char *const *parts, int nparts)
{
    struct err_msg e = {{0}};
    int rc = scene_load_string(&the_scene, "bad_inlet.ini", text, NULL, 0, &e);
    if (rc == ISPH_OK) fail_msg("accepted: %s", text);
    for (int i = 0; i < nparts; i++)
        if (!strstr(e.text, parts[i])) fail_msg("message '%s' lacks '%s'", e.text, parts[i]);
}

static void test_inlet_and_stl_errors_name_file_line_key(void **state)
{
    (void)state;
    const char *head =
        "[scene]\ndim = 3\n[domain]\nlo = 0, 0, -0.3\nhi = 0.45, 0.47, 0.34\n[particles]\ndx = 0.01\n"
        "[time]\nt_end = 1\n[fluid.w]\nlo = 0, 0, 0\nhi = 0.1, 0.1, 0.01\n";
    char t[2048];
    snprintf(t, sizeof t, "%s[stl.part]\nfile = /nonexistent/kerb.stl\n", head);
    expect_error(
        t, (const char *[]){"bad_inlet.ini:14:", "stl.part.file", "/nonexistent/kerb.stl", "cannot open"}, 4);
    snprintf(t, sizeof t, "%s[grate.g]\nposition = 0.1\nlength = 0.2\nwidth = 0.1\n", head);
    expect_error(t, (const char *[]){"bad_inlet.ini:13:", "grate", "needs a [street.NAME]"}, 3);
    snprintf(t, sizeof t,
             "%s[street.s]\nlo = 0, 0, -0.05\nhi = 0.45, 0.32, 0\n[grate.g]\nposition = 0.1\nlength = 0.2\n"
             "width = 0.1\nbar_depth = 0.08\n",
             head);
    expect_error(t, (const char *[]){"bad_inlet.ini:16:", "grate.g", "exceeds the slab thickness"}, 3);
    snprintf(t, sizeof t,
             "%s[street.s]\nlo = 0, 0, -0.05\nhi = 0.45, 0.32, 0\n[grate.g]\nposition = 0.4\nlength = 0.2\n"
             "width = 0.1\n",
             head);
    expect_error(t, (const char *[]){"grate.g", "not inside the street"}, 2);
    snprintf(
        t, sizeof t,
        "%s[physics]\ngravity = 0, 0, -9.81\n[street.s]\nlo = 0, 0, -0.05\nhi = 0.45, 0.32, 0\nsx = 0.02\n",
        head);
    expect_error(t, (const char *[]){"street.s", "tilt gravity"}, 2);
    snprintf(t, sizeof t, "%s[grate.g]\nposition = 0.1\nlength = 0.2\nwidth = 0.1\nblockage = 1.5\n", head);
    expect_error(t, (const char *[]){"bad_inlet.ini:17:", "grate.g.blockage"}, 2);
    /* a file that is not an STL */
    FILE *f = fopen(tu_tmp("inlet_test_junk.stl"), "w");
    fprintf(f, "hello\n");
    fclose(f);
    snprintf(t, sizeof t, "%s[stl.part]\nfile = %s\n", head, tu_tmp("inlet_test_junk.stl"));
    expect_error(t, (const char *[]){"stl.part.file", "not an STL file"}, 2);
    /* 2-D */
    expect_error(
        "[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 1\n[particles]\ndx = 0.1\n[time]\nt_end = 1\n"
        "[fluid.w]\nlo = 0, 0\nhi = 0.5, 0.5\n[street.s]\nlo = 0, 0\nhi = 1, 0.5\n",
        (const char *[]){"street.s", "dim = 3"}, 2);
}

/* Slopes tilt gravity to |g| = 9.81 with the pavement normal along the frame's z, and the
 * resolved parameters (generated objects left out) load back to the same scene. */
static void test_street_gravity_and_resolved_round_trip(void **state)
{
    (void)state;
    const char *ov[] = {"street.s.sl=0.01", "street.s.sx=0.02"};
    load_inlet(&the_scene, "blockage = 0.2\ntaper_length = 8 cm\ntaper_drop = 2 cm\n", ov, 2);
    const double *g = the_scene.gravity;
    assert_true(fabs(sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) - 9.81) < 1e-12);
    /* tan of the gravity's angle in the x-z plane is SL, in y it is Sx / sqrt(1 + SL^2) */
    assert_true(fabs(g[0] / -g[2] - 0.01 * sqrt(1 + 0.01 * 0.01 + 0.02 * 0.02) / sqrt(1 + 0.01 * 0.01)) <
                1e-12);
    assert_true(g[1] > 0 && g[0] > 0);
    struct err_msg e = {{0}};
    assert_int_equal(scene_write_resolved(&the_scene, tu_tmp("inlet_resolved.ini"), &e), ISPH_OK);
    int rc = scene_load(&other_scene, tu_tmp("inlet_resolved.ini"), NULL, 0, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
    assert_int_equal(other_scene.nsolid, the_scene.nsolid);
    assert_int_equal(other_scene.ngauge, the_scene.ngauge);
    assert_int_equal(other_scene.nsink, the_scene.nsink);
    assert_memory_equal(other_scene.gravity, the_scene.gravity, sizeof the_scene.gravity);
    for (int i = 0; i < the_scene.nsolid; i++)
        if (the_scene.solid[i].kind == SOLID_BOX)
            assert_memory_equal(other_scene.solid[i].lo, the_scene.solid[i].lo, sizeof the_scene.solid[i].lo);
}

/* Layers of particles over the plan box [x0, x1] x [y0, y1]: nk of them above the height
 * z (k + 1/2 dx over it) and their mirror images below it (what the wall images of the
 * grate top and the pavement make of them); ids from *id on. */
static void pond_layers(struct part_store *s, double x0, double x1, double y0, double y1, double z, int nk,
                        double dx, long *id)
{
    const double v0[3] = {0, 0, 0};
    for (int k = -nk; k < nk; k++)
        for (double y = y0 + 0.5 * dx; y < y1; y += dx)
            for (double x = x0 + 0.5 * dx; x < x1; x += dx)
                part_add(s, (double[3]){x, y, z + (k + 0.5) * dx}, v0, 1000, 1000 * dx * dx * dx, (*id)++,
                         PT_FLUID);
}

/* Ponding depth: a layer 6 dx deep over the whole map reads 6 dx in every cell (the
 * kernel-interpolated level above the grate top), and water in the shaft deeper than 2h
 * below the grate top changes nothing; the same layer over the opening alone reads 6 dx
 * at the opening's middle and 0 in the map's corner, farther than 2h from it. The map's
 * cells meet the opening's edges exactly. */
static void test_ponding_depth_is_the_level_above_the_grate(void **state)
{
    (void)state;
    struct scene *sc = &the_scene;
    load_inlet(sc, NULL, NULL, 0);
    const struct scene_grate *g = &sc->grate[0];
    const double dx = sc->dx, r = 2.6 * dx, D = 6 * dx;
    struct part_store s;
    part_init(&s, 3);
    long id = 0;
    struct inlet_pond p;
    inlet_pond_map(sc, 0, &s, MPI_COMM_WORLD, &p);
    assert_true(p.mean == 0 && p.max == 0 && p.around == 0);
    assert_true(fabs(p.x0 + p.i0 * p.cx - g->x0) < 1e-12 && fabs(p.x0 + p.i1 * p.cx - g->x1) < 1e-12);
    assert_true(fabs(p.y0 + p.j0 * p.cy - g->y0) < 1e-12 && fabs(p.y0 + p.j1 * p.cy - g->y1) < 1e-12);
    assert_true(p.i0 > 0); /* the test scene's street extends upstream of the opening */
    const double X1 = p.x0 + p.nx * p.cx, Y1 = p.y0 + p.ny * p.cy;
    inlet_pond_free(&p);
    pond_layers(&s, p.x0 - r, X1 + r, p.y0 - r, Y1 + r, g->z_top, 6, dx, &id);
    inlet_pond_map(sc, 0, &s, MPI_COMM_WORLD, &p);
    double lo = 1e30, hi = -1e30;
    for (int c = 0; c < p.nx * p.ny; c++) lo = fmin(lo, p.depth[c]), hi = fmax(hi, p.depth[c]);
    report("a layer 6 dx deep: map %d x %d cells of %.4g x %.4g m, depths %.6f to %.6f m (6 dx = %g m); mean "
           "%.6f, "
           "max %.6f, around %.6f m",
           p.nx, p.ny, p.cx, p.cy, lo, hi, D, p.mean, p.max, p.around);
    assert_true(fabs(lo - D) < 0.05 * dx && fabs(hi - D) < 0.05 * dx);
    assert_true(fabs(p.mean - D) < 0.05 * dx && fabs(p.around - D) < 0.05 * dx);
    const double *before = p.depth;
    p.depth = NULL;
    const double v0[3] = {0, 0, 0};
    part_add(&s, (double[3]){0.5 * (g->x0 + g->x1), 0.5 * (g->y0 + g->y1), g->z_top - D - 3 * dx}, v0, 1000,
             1000 * dx * dx * dx, id++, PT_FLUID);
    struct inlet_pond p2;
    inlet_pond_map(sc, 0, &s, MPI_COMM_WORLD, &p2);
    assert_memory_equal(p2.depth, before, (size_t)p.nx * p.ny * sizeof *before);
    inlet_pond_free(&p2);
    free((double *)before);
    part_free(&s);
    part_init(&s, 3);
    pond_layers(&s, g->x0, g->x1, g->y0, g->y1, g->z_top, 6, dx, &id);
    inlet_pond_map(sc, 0, &s, MPI_COMM_WORLD, &p2);
    const double mid = p2.depth[(size_t)((p2.j0 + p2.j1) / 2) * p2.nx + (p2.i0 + p2.i1) / 2];
    report("the layer over the opening alone: %.6f m at its middle, %.6f m in the map's corner; mean %.6f, "
           "around "
           "%.6f m",
           mid, p2.depth[0], p2.mean, p2.around);
    assert_true(fabs(mid - D) < 0.05 * dx);
    assert_true(p2.depth[0] == 0.0 && p2.around < p2.mean);
    inlet_pond_free(&p2);
    part_free(&s);
}

/* The street's curb-overflow gauge: the plane across the middle of the curb top, from the
 * curb top up, along the whole street. */
static void test_curb_overflow_gauge_plane(void **state)
{
    (void)state;
    load_inlet(&the_scene, NULL, NULL, 0);
    const struct scene *sc = &the_scene;
    int q = -1;
    for (int i = 0; i < sc->ngauge; i++)
        if (strcmp(sc->gauge[i].name, "s_curb_overflow") == 0) q = i;
    assert_true(q >= 0);
    const struct scene_gauge *g = &sc->gauge[q];
    const struct scene_street *st = &sc->street[0];
    assert_int_equal(g->axis, 1);
    assert_true(fabs(g->position - (st->hi[1] + 0.5 * st->curb_width)) < 1e-12);
    assert_true(fabs(g->lo[2] - (st->hi[2] + st->curb_height)) < 1e-12 && g->hi[2] == sc->hi[2]);
    assert_true(g->lo[0] == st->lo[0] && g->hi[0] == st->hi[0]);
}

/* shaft_outlet = open: the shaft keeps its four walls but has no floor and no sink, so
 * its water stays in the scene (a downstream channel); an open shaft that ends inside the
 * slab is rejected. */
static void test_open_shaft_has_no_floor_or_sink(void **state)
{
    (void)state;
    load_inlet(&the_scene, NULL, NULL, 0);
    load_inlet(&other_scene, "shaft_outlet = open\n", NULL, 0);
    assert_int_equal(the_scene.grate[0].sink >= 0, 1);
    assert_int_equal(other_scene.grate[0].sink, -1);
    assert_int_equal(other_scene.nsink, the_scene.nsink - 1);
    assert_int_equal(other_scene.nsolid, the_scene.nsolid - 1);
    assert_true(find_solid(&the_scene, "g_shaft_bottom") >= 0);
    assert_int_equal(find_solid(&other_scene, "g_shaft_bottom"), -1);
    assert_true(find_solid(&other_scene, "g_shaft_front") >= 0);
    char t[4096];
    snprintf(t, sizeof t,
             "[scene]\ndim = 3\n[domain]\nlo = 0, 0, -0.3\nhi = 0.45, 0.47, 0.34\n[particles]\ndx = 0.01\n"
             "[time]\nt_end = 1\n[fluid.w]\nlo = 0, 0, 0\nhi = 0.1, 0.1, 0.01\n"
             "[street.s]\nlo = 0, 0, -0.05\nhi = 0.45, 0.32, 0\n[grate.g]\nposition = 0.1\nlength = 0.2\n"
             "width = 0.1\nshaft_depth = 0.04\nshaft_outlet = open\n");
    expect_error(t, (const char *[]){"bad_inlet.ini:16:", "grate.g", "open shaft must end below the slab"},
                 3);
}

/* Points on the slab's underside z = Z0 with their normal down, and the area they stand for. */
static long underside_points(const struct scene *sc, double s)
{
    struct bnd_points bp;
    bnd_init(&bp, 3);
    struct err_msg e = {{0}};
    assert_int_equal(geom_sample_scene(sc, s, &bp, &e), ISPH_OK);
    long n = 0;
    for (size_t i = 0; i < bp.n; i++)
        if (fabs(bp.pos[3 * i + 2] - sc->street[0].lo[2]) < 1e-12 && bp.normal[3 * i + 2] < -0.5) n++;
    bnd_free(&bp);
    return n;
}

/* The slab's (and the curb's) underside is left unsampled only where no water can reach it:
 * closed shafts and no source below it. An open shaft, or a fluid block below the slab,
 * keeps it, with a point per spacing^2 of the slab's and curb's bottom less the opening. The
 * slab stays solid either way (the fill and the inside tests do not depend on sampling). */
static void test_slab_underside_sampled_only_where_water_can_reach(void **state)
{
    (void)state;
    const double s = 0.005;
    load_inlet(&the_scene, NULL, NULL, 0);
    assert_int_equal(the_scene.street[0].underside_dry, 1);
    const long dry = underside_points(&the_scene, s);
    const double in_slab[3] = {0.05, 0.1, -0.025};
    assert_true(sim_inside_solid(&the_scene, in_slab));

    load_inlet(&other_scene, "shaft_outlet = open\n", NULL, 0);
    assert_int_equal(other_scene.street[0].underside_dry, 0);
    const long open = underside_points(&other_scene, s);
    assert_true(sim_inside_solid(&other_scene, in_slab));

    /* a fluid block under the slab, beside the (closed) shaft */
    load_inlet(&other_scene, "[fluid.below]\nlo = 0.38, 0.05, -0.29\nhi = 0.44, 0.15, -0.25\n", NULL, 0);
    assert_int_equal(other_scene.street[0].underside_dry, 0);
    const long below = underside_points(&other_scene, s);

    const struct scene_street *S = &the_scene.street[0];
    const struct scene_grate *g = &the_scene.grate[0];
    const double area = (S->hi[0] - S->lo[0]) * (S->hi[1] - S->lo[1] + S->curb_width) - g->length * g->width;
    report("slab underside: %ld points closed, %ld with an open shaft, %ld with fluid below (area %.4f m2 "
           "= %.0f points at %g m)",
           dry, open, below, area, area / (s * s), s);
    assert_int_equal(dry, 0);
    /* each piece's grid rounds its intervals up (n = ceil(L / s)): at most one extra row and
     * column per piece, a few per cent here */
    assert_true(open >= area / (s * s) && open < 1.1 * area / (s * s));
    assert_int_equal(below, open);
}

/* Every scene in runs/ loads, and every study scene in studies/ (every .ini file there, so
 * that a new scene is covered); the scenes in runs/ each have a grate. */
static void load_all(const char *pattern, size_t at_least, int need_grate)
{
    glob_t gl;
    assert_int_equal(glob(pattern, 0, NULL, &gl), 0);
    report("%zu scenes in %s", gl.gl_pathc, pattern);
    assert_true(gl.gl_pathc >= at_least);
    for (size_t i = 0; i < gl.gl_pathc; i++) {
        struct err_msg e = {{0}};
        int rc = scene_load(&the_scene, gl.gl_pathv[i], NULL, 0, &e);
        if (rc != ISPH_OK) fprintf(stderr, "%s: %s\n", gl.gl_pathv[i], e.text);
        assert_int_equal(rc, ISPH_OK);
        if (need_grate) assert_true(the_scene.ngrate >= 1);
    }
    globfree(&gl);
}

static void test_run_scenes_load(void **state)
{
    (void)state;
    load_all("runs/*.ini", 5, 1);
    load_all("studies/*/*.ini", 7, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grate_bar_count_and_open_area_ratio),
        cmocka_unit_test(test_blockage_fraction_and_seed),
        cmocka_unit_test(test_taper_angle_and_surface),
        cmocka_unit_test(test_inlet_normals_point_into_fluid),
        cmocka_unit_test(test_stl_box_equals_box_primitive),
        cmocka_unit_test(test_inlet_and_stl_errors_name_file_line_key),
        cmocka_unit_test(test_generated_wedge_is_closed_and_outward),
        cmocka_unit_test(test_street_gravity_and_resolved_round_trip),
        cmocka_unit_test(test_ponding_depth_is_the_level_above_the_grate),
        cmocka_unit_test(test_curb_overflow_gauge_plane),
        cmocka_unit_test(test_open_shaft_has_no_floor_or_sink),
        cmocka_unit_test(test_slab_underside_sampled_only_where_water_can_reach),
        cmocka_unit_test(test_run_scenes_load),
    };
    MPI_Init(NULL, NULL); /* inlet_pond_map reduces over ranks */
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
