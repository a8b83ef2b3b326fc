/* test_gutter.c - gutter inflows ([gutter.NAME]): HEC-22 eq. 4-2 and its inverse, the
 * section a gutter resolves to, its face lattice delivering Q exactly inside the triangle,
 * the profiles, the fill, the errors, and the resolved parameters loading back. */
#include <math.h>

#include "testutil.h"

#include "gutter.h"
#include "scene.h"

static struct scene the_scene, other_scene;

/* A 4 m street (Sx = 0.04, SL = 0.01) at dx = 1 cm with [gutter.g] of the keys `keys` (its
 * first key on line 14). Returns the loader's code, its message in e. */
static int load_gutter(struct scene *sc, const char *keys, struct err_msg *e)
{
    char text[2048];
    snprintf(text, sizeof text,
             "[scene]\ndim = 3\n[domain]\nlo = 0, 0, -0.05\nhi = 4, 1.6, 0.3\n[particles]\ndx = 1 cm\n"
             "[street.s]\nlo = 0, 0, -0.05\nhi = 4, 1.5, 0\nsl = 0.01\nsx = 0.04\n"
             "[gutter.g]\n%s"
             "[time]\nt_end = 1\n",
             keys);
    memset(e, 0, sizeof *e);
    return scene_load_string(sc, "gutter.ini", text, NULL, 0, e);
}

static void must_load(struct scene *sc, const char *keys)
{
    struct err_msg e;
    const int rc = load_gutter(sc, keys, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
}

static void must_fail(const char *keys, const char *const *want, int nwant)
{
    struct err_msg e;
    assert_int_equal(load_gutter(&other_scene, keys, &e), ISPH_ERR);
    for (int i = 0; i < nwant; i++)
        if (!strstr(e.text, want[i])) fail_msg("message \"%s\" lacks \"%s\"", e.text, want[i]);
}

/* Eq. 4-2 in SI for runs/street.ini's section (T = 2 m, Sx = 0.04, SL = 0.01, n = 0.016:
 * 69.2 l/s, its header) and the spread of a flow inverting it. */
static void test_equation_4_2_and_its_inverse(void **state)
{
    (void)state;
    const double Q = gutter_flow(0.016, 0.04, 0.01, 2.0);
    assert_true(fabs(Q - 0.376 / 0.016 * pow(0.04, 1.67) * 0.1 * pow(2.0, 2.67)) < 1e-15);
    assert_true(fabs(Q - 0.0692) < 5e-5);
    assert_true(fabs(gutter_spread(0.016, 0.04, 0.01, Q) - 2.0) < 1e-12);
    assert_true(fabs(gutter_spread(0.013, 0.02, 0.03, 0.05) -
                     pow(0.05 * 0.013 / (0.376 * pow(0.02, 1.67) * sqrt(0.03)), 1 / 2.67)) < 1e-12);
}

/* A flow of 30 l/s: the section of eq. 4-2 (d = T Sx, A = T^2 Sx / 2, V = Q / A, Froude
 * V / sqrt(g d / 2)), one generated inflow whose slots lie in the triangle, have the
 * lattice's area A within the rounding of each column (half a particle each) and deliver
 * Q exactly; the manning profile's columns go as h^(2/3), the log law's speed grows up a
 * column and delivers the same Q. */
static void test_section_and_face_lattice(void **state)
{
    (void)state;
    must_load(&the_scene, "position = 0.1\nflow = 30 l/s\nprofile = manning\n");
    const struct scene *sc = &the_scene;
    const struct scene_gutter *gu = &sc->gutter[0];
    const double T = gutter_spread(0.016, 0.04, 0.01, 0.03);
    assert_true(fabs(gu->Q - 0.03) < 1e-15 && fabs(gu->T - T) < 1e-15);
    assert_true(fabs(gu->d - T * 0.04) < 1e-15 && fabs(gu->A - 0.5 * T * T * 0.04) < 1e-15);
    assert_true(fabs(gu->V - 0.03 / gu->A) < 1e-12);
    assert_true(fabs(gu->froude - gu->V / sqrt(9.81 * gu->d / 2)) < 1e-9);
    assert_true(gu->n == 0.016 && gu->y_curb == 1.5 && gu->z_pav == 0);
    assert_int_equal(sc->ninflow, 1);
    assert_int_equal(sc->inflow[0].gutter, 1);
    assert_true(sc->inflow[0].flow_rate == 0.03 && sc->inflow[0].lo[0] == 0.1);

    struct gutter_slot *s;
    const int n = gutter_slots(sc, gu, &s);
    assert_int_equal(n, gu->nslot);
    const double dx = sc->dx;
    double q = 0;
    int ncol = 0;
    for (int i = 0; i < n; i++) {
        const double y = gu->y_curb - s[i].y, z = s[i].z - gu->z_pav;
        assert_true(y > 0 && y < gu->T && z > 0 && z < 0.04 * (gu->T - y) + 0.5 * dx);
        assert_true(s[i].top >= s[i].z);
        q += s[i].u * dx * dx;
        if (i == 0 || s[i].y != s[i - 1].y) ncol++;
        /* manning: u / h^(2/3) the same in every column (h = Sx (T - y) at the column's centre) */
        const double c = s[i].u / pow(0.04 * (gu->T - y), 2.0 / 3.0),
                     c0 = s[0].u / pow(0.04 * (gu->T - 0.5 * dx), 2.0 / 3.0);
        assert_true(fabs(c / c0 - 1) < 1e-12);
    }
    free(s);
    report(
        "30 l/s: T = %.4g m, d = %.4g m (%.1f dx), %d slots in %d columns, lattice %.5g m2 for A = %.5g m2",
        gu->T, gu->d, gu->d / dx, n, ncol, n * dx * dx, gu->A);
    assert_true(fabs(q - 0.03) < 1e-14);
    assert_true(fabs(n * dx * dx - gu->A) <= 0.5 * ncol * dx * dx);

    /* log_law: the same Q, faster up each column (slots come column by column, bottom up) */
    must_load(&other_scene, "position = 0.1\nflow = 30 l/s\nprofile = log_law\n");
    const int m = gutter_slots(&other_scene, &other_scene.gutter[0], &s);
    q = 0;
    for (int i = 0; i < m; i++) {
        q += s[i].u * dx * dx;
        if (i > 0 && s[i].y == s[i - 1].y) assert_true(s[i].u > s[i - 1].u);
    }
    free(s);
    assert_true(fabs(q - 0.03) < 1e-14);
}

/* The fill: fluid blocks inside the triangle from the face on (generated, so not written),
 * at the slots' speed: the resolved file loads back to the same
 * gutter, inflow and blocks. */
static void test_fill_and_resolved_round_trip(void **state)
{
    (void)state;
    must_load(&the_scene, "position = 0.2\nspread = 0.8 m\nfill = 1 m\n");
    const struct scene_gutter *gu = &the_scene.gutter[0];
    assert_true(gu->nfill > 0 && the_scene.nfluid == gu->nfill);
    for (int i = 0; i < the_scene.nfluid; i++) {
        const struct scene_fluid *f = &the_scene.fluid[i];
        assert_true(f->generated && f->lo[0] == 0.2 && f->hi[0] == 1.2);
        assert_true(f->lo[1] >= gu->y_curb - gu->T - 1e-12 && f->hi[1] <= gu->y_curb + 1e-12);
        /* uniform: every slot at the lattice's mean Q / (slots dx^2), V up to the lattice's area */
        assert_true(f->hi[2] <= gu->d + 0.5 * the_scene.dx);
        assert_true(fabs(f->velocity[0] - gu->Q / (gu->nslot * the_scene.dx * the_scene.dx)) < 1e-12);
    }
    struct err_msg e = {{0}};
    assert_int_equal(scene_write_resolved(&the_scene, tu_tmp("gutter_resolved.ini"), &e), ISPH_OK);
    const int rc = scene_load(&other_scene, tu_tmp("gutter_resolved.ini"), NULL, 0, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
    assert_int_equal(other_scene.ngutter, 1);
    assert_int_equal(other_scene.ninflow, the_scene.ninflow);
    assert_int_equal(other_scene.nfluid, the_scene.nfluid);
    assert_true(other_scene.gutter[0].Q == gu->Q && other_scene.gutter[0].nslot == gu->nslot);
}

/* Errors name the file, the line and the key, and say what is allowed. */
static void test_gutter_errors(void **state)
{
    (void)state;
    must_fail("position = 0.1\nflow = 30 l/s\nspread = 1\n",
              (const char *[]){"gutter.ini:16:", "gutter.g.spread", "exactly one of flow, spread"}, 3);
    must_fail("position = 0.1\n", (const char *[]){"gutter.ini:13:", "gutter.g", "neither flow nor spread"},
              3);
    must_fail("position = 0.02\nflow = 30 l/s\n", (const char *[]){"gutter.ini:13:", "gutter.g", "buffer"},
              3);
    must_fail("position = 0.1\nspread = 1.6\n", (const char *[]){"gutter.g", "wider than the street"}, 2);
    must_fail("position = 0.1\nspread = 1.4\nsx = 0.15\n",
              (const char *[]){"gutter.g", "reaches the curb top"}, 2);
    must_fail("position = 0.1\nspread = 0.1\n", (const char *[]){"gutter.g", "holds no particle"}, 2);
    must_fail("position = 0.1\nflow = 30 l/s\nt_start = 2\nt_end = 1\n",
              (const char *[]){"gutter.g", "t_end"}, 2);
    struct err_msg e = {{0}};
    assert_int_equal(scene_load_string(&other_scene, "g2.ini",
                                       "[scene]\ndim = 3\n[domain]\nlo = 0, 0, 0\nhi = 1, 1, 1\n[particles]\n"
                                       "dx = 0.1\n[time]\nt_end = 1\n[gutter.g]\nposition = 0.5\nflow = 1\n",
                                       NULL, 0, &e),
                     ISPH_ERR);
    assert_non_null(strstr(e.text, "needs a [street.NAME]"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_equation_4_2_and_its_inverse),
        cmocka_unit_test(test_section_and_face_lattice),
        cmocka_unit_test(test_fill_and_resolved_round_trip),
        cmocka_unit_test(test_gutter_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
