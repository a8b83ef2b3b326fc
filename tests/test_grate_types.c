/* test_grate_types.c - the catalogue of standard grates ([grate] type): each type's pitches
 * against the published ones and its open-area ratio against HEC-22 Chart 9B's, the built
 * solids against the layout, the refusal of gaps under 4 dx, the keys a type sets, and the
 * resolved parameters loading back. */
#include <math.h>

#include "testutil.h"

#include "advice.h"
#include "grate_types.h"
#include "scene.h"
#include "sim.h"

static struct scene the_scene, other_scene;

/* A street with one 0.6 x 0.6 m grate of type `type` (no frame) at dx; `extra` adds keys to
 * [grate.g]. Returns the loader's code, its message in e. The grate's type key is on line 12. */
static int load_type(struct scene *sc, const char *type, double dx, const char *extra, struct err_msg *e)
{
    char text[2048];
    snprintf(text, sizeof text,
             "[scene]\ndim = 3\n[domain]\nlo = 0, 0, -0.40\nhi = 1.2, 1.0, 0.20\n[particles]\ndx = %.17g\n"
             "[grate.g]\nposition = 0.3\nlength = 0.6\nwidth = 0.6\ntype = %s\nshaft_depth = 0.25\n%s"
             "[street.s]\nlo = 0, 0, -0.10\nhi = 1.2, 0.9, 0\nsl = 0.01\nsx = 0.04\ncurb_height = 0.15\n"
             "[fluid.w]\nlo = 0.05, 0.2, 0\nhi = 0.25, 0.9, 0.02\n[time]\nt_end = 0.1\n",
             dx, type, extra ? extra : "");
    memset(e, 0, sizeof *e);
    return scene_load_string(sc, "grates.ini", text, NULL, 0, e);
}

static void must_load(struct scene *sc, const char *type, double dx, const char *extra)
{
    struct err_msg e;
    const int rc = load_type(sc, type, dx, extra, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
}

static void must_fail(const char *type, double dx, const char *extra, const char *const *want, int nwant)
{
    struct err_msg e;
    assert_int_equal(load_type(&other_scene, type, dx, extra, &e), ISPH_ERR);
    for (int i = 0; i < nwant; i++)
        if (!strstr(e.text, want[i])) fail_msg("message \"%s\" lacks \"%s\"", e.text, want[i]);
}

/* The published figures each type is held to: HEC-22 Chart 9B's opening ratio and the
 * centre-to-centre pitches its descriptions give (0: not published, the type's own). */
static const struct {
    int type;
    const char *name;
    double ratio, pitch_along, pitch_across; /* across: of the bars along the flow (y) */
} PUBLISHED[] = {
    {GRATE_P50, "P-50", 0.90, 0, 0.048},
    {GRATE_P50X100, "P-50x100", 0.80, 0.102, 0.048},
    {GRATE_P30, "P-30", 0.60, 0, 0.029},
    {GRATE_RETICULINE, "reticuline", 0.80, 0, 0},
    {GRATE_CURVED_VANE, "curved_vane", 0.35, 0.114, 0.082},
    {GRATE_TILT45, "tilt_bar_45", 0.34, 0.102, 0},
    {GRATE_TILT30, "tilt_bar_30", 0.34, 0.102, 0},
};
#define NPUB ((int)(sizeof PUBLISHED / sizeof PUBLISHED[0]))

/* Every type on a 0.6 x 0.6 m grate: the open-area ratio within 5 % of Chart 9B's (the
 * layout rounds the member counts); a pitch within the rounding of its count, n members where
 * the span holds n* nominal ones (|n - n*| <= 1/2): members of fixed width then have the pitch
 * p (n* + 1) / (n + 1), at most 0.5 / (n + 1) off, and members whose width is derived from an
 * open fraction r at most (0.5 + r (1 - r) / (n + 1)) / n off; the bound below is the larger
 * (a 600 mm span holds 6.4 vane-grate bars at 82 mm: 6, at 87 mm); gaps of at least 4 dx at
 * the dx the type needs. */
static double pitch_bound(int n) { return (0.5 + 0.25 / (n + 1)) / n + 1e-12; }
static void test_catalogue_meets_published_ratio_and_pitch(void **state)
{
    (void)state;
    for (int i = 0; i < NPUB; i++) {
        struct grate_layout L;
        char why[256];
        must_load(&the_scene, PUBLISHED[i].name, 0.004, NULL);
        const struct scene_grate *g = &the_scene.grate[0];
        assert_int_equal(g->type, PUBLISHED[i].type);
        assert_string_equal(grate_type_name(g->type), PUBLISHED[i].name);
        assert_int_equal(grate_type_layout(g, &L, why, sizeof why), ISPH_OK);
        const double ratio = g->open_area / (g->length * g->width);
        const double py = L.long_w + L.gap_y, px = L.cross_e + L.gap_x;
        report("%-11s ratio %.4f (Chart 9B %.2f), %d bars at %.1f mm, %d across at %.1f mm, min gap %.1f mm",
               PUBLISHED[i].name, ratio, PUBLISHED[i].ratio, L.nlong, 1e3 * py, L.ncross,
               L.ncross ? 1e3 * px : 0.0, 1e3 * grate_type_min_gap(&L));
        assert_true(fabs(ratio / PUBLISHED[i].ratio - 1) < 0.05);
        assert_true(fabs(g->open_area - L.open_area) < 1e-12);
        if (PUBLISHED[i].pitch_across > 0)
            assert_true(fabs(py / PUBLISHED[i].pitch_across - 1) <= pitch_bound(L.nlong));
        if (PUBLISHED[i].pitch_along > 0)
            assert_true(fabs(px / PUBLISHED[i].pitch_along - 1) <= pitch_bound(L.ncross));
        assert_true(grate_type_min_gap(&L) >= 4 * 0.004);
        assert_int_equal(g->nbars, L.nlong);
        assert_true(g->bars == 1); /* along the flow */
        assert_true(g->bar_width == L.long_w && g->bar_spacing == L.gap_y && g->bar_depth == L.long_d);
    }
}

/* The solids built for a type have the layout's open area: a 1 mm grid over the opening,
 * a point open when none of 64 points on its vertical through the grate's depth is inside a
 * solid (the open area is the plan's); each member's edges misclassify at most half a grid
 * step of its length (and a tilted member's thin ends, where it is less than 1/64 of the
 * depth tall, at most as much again: inside that tolerance at 45 degrees). */
static double measured_ratio(const struct scene *sc, const struct grate_layout *L, double q, double *tol)
{
    const struct scene_grate *g = &sc->grate[0];
    const double depth = fmax(L->long_d, L->cross_d);
    long open = 0, all = 0;
    for (double y = g->y0 + 0.5 * q; y < g->y1; y += q)
        for (double x = g->x0 + 0.5 * q; x < g->x1; x += q) {
            int shut = 0;
            for (int k = 0; k < 64 && !shut; k++) {
                const double p[3] = {x, y, g->z_top - (k + 0.5) / 64 * depth};
                shut = sim_inside_solid(sc, p);
            }
            all++;
            open += !shut;
        }
    const double edges = 2 * L->nlong * L->span_x + 2 * L->ncross * L->span_y;
    *tol = edges * 0.5 * q / (g->length * g->width);
    return (double)open / all;
}

static void test_built_solids_have_the_layout_open_area(void **state)
{
    (void)state;
    const char *types[] = {"P-50x100", "curved_vane", "tilt_bar_45"};
    for (int i = 0; i < 3; i++) {
        struct grate_layout L;
        char why[256];
        must_load(&the_scene, types[i], 0.004, NULL);
        assert_int_equal(grate_type_layout(&the_scene.grate[0], &L, why, sizeof why), ISPH_OK);
        double tol;
        const double got = measured_ratio(&the_scene, &L, 1e-3, &tol);
        const double want = L.open_area / (the_scene.grate[0].length * the_scene.grate[0].width);
        report("%-11s built: open-area ratio on a 1 mm grid %.4f, layout %.4f (tolerance %.4f)", types[i],
               got, want, tol);
        assert_true(fabs(got - want) <= tol);
    }
}

/* Gaps under 4 dx are refused at the type key, with the dx the grate needs; 4 dx pass. */
static void test_unresolved_gaps_are_refused_with_the_dx_needed(void **state)
{
    (void)state;
    struct grate_layout L;
    char why[256], need[64];
    must_load(&the_scene, "P-50", 0.01, NULL);
    assert_int_equal(grate_type_layout(&the_scene.grate[0], &L, why, sizeof why), ISPH_OK);
    const double gap = grate_type_min_gap(&L);
    snprintf(need, sizeof need, "needs dx <= %.3g cm", 100 * gap / 4);
    must_fail("P-50", 0.012, NULL, (const char *[]){"grates.ini:12:", "grate.g.type", "gaps of", need}, 4);
    must_fail("P-30", 0.01, NULL, (const char *[]){"grates.ini:12:", "grate.g.type", "4 dx per gap"}, 3);
    must_load(&the_scene, "P-50", gap / 4, NULL); /* exactly 4 dx */
}

/* A type sets the bar keys: the same value given is accepted (a resolved file), another is
 * refused at its own line; custom (the default) keeps every bar key. */
static void test_type_sets_the_bar_keys(void **state)
{
    (void)state;
    must_fail("P-50", 0.01, "bar_width = 2 cm\n",
              (const char *[]){"grates.ini:14:", "grate.g.bar_width", "set by type = P-50"}, 3);
    must_fail("P-50", 0.01, "bars = perpendicular\n", (const char *[]){"grates.ini:14:", "grate.g.bars"}, 2);
    must_load(&the_scene, "custom", 0.01, "bars = parallel\nbar_width = 2 cm\nbar_spacing = 4 cm\n");
    const struct scene_grate *g = &the_scene.grate[0];
    assert_int_equal(g->type, GRATE_CUSTOM);
    assert_true(g->bar_width == 0.02 && g->bar_spacing == 0.04 && g->ncross == 0);
    assert_int_equal(g->nbars, (int)lround((0.6 - 0.04) / 0.06));
}

/* --check's advice_geometry on catalogue grates: the tilt bars' top edges (45 and 60 degrees
 * down their downstream faces) are warned about with wall.layer_tension on, by angle; not with
 * it off, nor a P-50 (no members across the flow) or the curved vanes (a smooth turn). */
static void test_tilt_bar_edges_are_warned_about(void **state)
{
    (void)state;
    const struct {
        const char *type, *extra, *want; /* want NULL: no warning */
    } cases[] = {
        {"tilt_bar_45", NULL, "grate.g (tilt_bar_45): each tilt bar's top turns 45 degrees"},
        {"tilt_bar_30", NULL, "grate.g (tilt_bar_30): each tilt bar's top turns 60 degrees"},
        {"tilt_bar_45", "[wall]\nlayer_tension = off\n", NULL},
        {"P-50", NULL, NULL},
        {"curved_vane", NULL, NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        must_load(&the_scene, cases[i].type, 0.004, cases[i].extra);
        char buf[4096] = "";
        FILE *f = fmemopen(buf, sizeof buf - 1, "w");
        assert_non_null(f);
        advice_geometry(&the_scene, f);
        fclose(f);
        report("%-11s %s: %s", cases[i].type, cases[i].extra ? "layer_tension off" : "defaults",
               *buf ? "warned" : "no warning");
        if (cases[i].want)
            assert_non_null(strstr(buf, cases[i].want));
        else
            assert_null(strstr(buf, "Convex edges"));
    }
}

/* The resolved parameters of a catalogue grate load back to the same grate and solids. */
static void test_catalogue_resolved_round_trip(void **state)
{
    (void)state;
    must_load(&the_scene, "curved_vane", 0.004, NULL);
    struct err_msg e = {{0}};
    assert_int_equal(scene_write_resolved(&the_scene, tu_tmp("grates_resolved.ini"), &e), ISPH_OK);
    const int rc = scene_load(&other_scene, tu_tmp("grates_resolved.ini"), NULL, 0, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
    assert_int_equal(other_scene.grate[0].type, GRATE_CURVED_VANE);
    assert_int_equal(other_scene.nsolid, the_scene.nsolid);
    assert_true(other_scene.grate[0].open_area == the_scene.grate[0].open_area);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_catalogue_meets_published_ratio_and_pitch),
        cmocka_unit_test(test_built_solids_have_the_layout_open_area),
        cmocka_unit_test(test_unresolved_gaps_are_refused_with_the_dx_needed),
        cmocka_unit_test(test_type_sets_the_bar_keys),
        cmocka_unit_test(test_catalogue_resolved_round_trip),
        cmocka_unit_test(test_tilt_bar_edges_are_warned_about),
    };
    MPI_Init(NULL, NULL);
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
