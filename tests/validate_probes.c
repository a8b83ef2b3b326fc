/* Probes against known answers (src/probe.c), each within the band of the validation that
 * checks the same quantity without probes:
 *  - hydrostatic tanks, 2-D and 3-D (tests/scenes/probes_tank_*.ini: the tank test's scenes,
 *    tests/validate_hydrostatic.c, with probes), after 0.5 s of still water (the scenes say
 *    why not the tank test's 2 s):
 *     - the pressure at points of known depth on the floor, inside the water, on a side wall
 *       and in a floor corner within the tank test's 5 % of rho0 g (H - z) (five times the
 *       ~1 % density noise of WCSPH with c0 = 10 v_max);
 *     - the level at the middle of the floor and in a floor corner within dx/2 of the
 *       still-water depth H: half a particle layer, the resolution of the particle measure
 *       the level replaces (a particle stands for dx of water: the dam-break validation
 *       puts the surface dx/2 above the highest particle);
 *     - the velocity inside the water below the tank test's 1 % of sqrt(g H), and none (NaN)
 *       in the air (2-D).
 *    The floor's pressure without the wall images (the Shepard average over the fluid half
 *    of the kernel, the value about 0.4 h inside the water) is reported, not asserted;
 *  - the dam break (tests/scenes/probes_dambreak_2d.ini, Martin & Moyce 1952): the level at
 *    the back wall, the residual column height H = h/(2a), against their Table 2 (tau =
 *    t sqrt(g/a)) up to the dam-break validation's t_end, within its band: half a reading
 *    step of the table (1/36), unshifted (tests/validate_dambreak.c says why).
 * The three runs take about 45 s on one core. */
#include "probe.h"
#include "validate_util.h"

#define MAXPROBE 16

/* The scene's probes measured now (probe_sample) into v, by name: the index of column
 * `col` ("p_floor") among probe_columns, or -1. */
static int column(const struct scene *sc, const char *col)
{
    const char *cols[3 * MAXPROBE], *units[3 * MAXPROBE];
    static char names[3 * MAXPROBE][PROBE_NAME];
    const int n = probe_columns(sc, cols, units, names);
    for (int c = 0; c < n; c++)
        if (strcmp(cols[c], col) == 0) return c;
    fail_msg("no column %s", col);
    return -1;
}

/* The pressure at probe q from the fluid particles alone (the wall images, whose keys carry
 * a reflection mask, left out); rank 0. */
static double pressure_without_images(const struct sim *m, int q)
{
    const struct scene *sc = m->sc;
    struct probe_measure pm;
    probe_measure_init(&pm, sc->dim, m->h, m->dx);
    struct probe_box b;
    for (int a = 0; a < 3; a++) {
        b.lo[a] = sc->probe[q].point[a] - pm.k.support;
        b.hi[a] = sc->probe[q].point[a] + pm.k.support;
    }
    struct probe_entry *e = NULL;
    const size_t n = probe_gather(&m->s, &b, 1, MPI_COMM_WORLD, &e);
    size_t k = 0;
    for (size_t j = 0; j < n; j++)
        if (!(e[j].key & PART_KEY_IMAGE)) e[k++] = e[j];
    double p = 0.0, v[3];
    probe_shepard(&pm, e, k, sc->probe[q].point, &p, v);
    free(e);
    return p;
}

static void check_tank(const char *path, double H)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, path, NULL, 0);
    assert_true(sc.nprobe <= MAXPROBE);
    vu_setup(&m, &sc);
    vu_run_to(&m, sc.t_end);
    double v[3 * MAXPROBE];
    probe_sample(&sc, &m.s, MPI_COMM_WORLD, v);
    const double p_floor_fluid = pressure_without_images(&m, 0);
    const int vert = scene_vertical_axis(&sc);
    const double g = fabs(sc.gravity[vert]), rg = sc.rho0 * g;
    const char *q = sc.name;
    static const char *const pname[] = {"floor", "inner", "wall", "corner"};
    for (int k = 0; k < 4; k++) {
        char col[64];
        snprintf(col, sizeof col, "p_%s", pname[k]);
        const struct scene_probe *pr = &sc.probe[k];
        const double ref = rg * (H - pr->point[vert]), p = v[column(&sc, col)];
        report("%s: pressure at %s (depth %.3g m): %.2f Pa against rho0 g (H - z) = %.2f Pa (%+.2f %%)", q,
               pname[k], H - pr->point[vert], p, ref, 100 * (p - ref) / ref);
        assert_true(vu_check(fabs(p - ref) / ref, VU_LT, 0.05, "-", "%s_probe_pressure_%s", q, pname[k]));
    }
    const double ref0 = rg * (H - sc.probe[0].point[vert]);
    report("%s: floor pressure from the fluid particles alone (no wall images): %.2f Pa (%+.2f %%), %.2f h "
           "of water "
           "less",
           q, p_floor_fluid, 100 * (p_floor_fluid - ref0) / ref0, (ref0 - p_floor_fluid) / rg / m.h);
    vu_reported((p_floor_fluid - ref0) / ref0, "-", "%s_probe_pressure_floor_without_images", q);
    static const char *const lname[] = {"middle", "side"};
    for (int k = 0; k < 2; k++) {
        char col[64];
        snprintf(col, sizeof col, "level_%s", lname[k]);
        const double lv = v[column(&sc, col)];
        report("%s: level at %s %.5f m against the still-water depth %.5f m (%+.3f dx)", q, lname[k], lv, H,
               (lv - H) / m.dx);
        assert_true(vu_check(fabs(lv - H), VU_LT, 0.5 * m.dx, "m", "%s_probe_level_%s", q, lname[k]));
    }
    double sp = 0.0;
    for (int a = 0; a < sc.dim; a++) {
        char col[64];
        snprintf(col, sizeof col, "v%c_water", "xyz"[a]);
        sp += v[column(&sc, col)] * v[column(&sc, col)];
    }
    report("%s: speed at the water probe %.3g m/s (%.3f %% of sqrt(g H))", q, sqrt(sp),
           100 * sqrt(sp) / sqrt(g * H));
    assert_true(vu_check(sqrt(sp), VU_LT, 0.01 * sqrt(g * H), "m/s", "%s_probe_speed", q));
    if (sc.dim == 2) assert_true(isnan(v[column(&sc, "vx_air")]) && isnan(v[column(&sc, "vy_air")]));
    sim_free(&m);
}

static void test_probes_in_the_hydrostatic_tank_2d(void **st)
{
    check_tank("tests/scenes/probes_tank_2d.ini", 0.3);
}
static void test_probes_in_the_hydrostatic_tank_3d(void **st)
{
    check_tank("tests/scenes/probes_tank_3d.ini", 0.16);
}

/* The level at the back wall every 0.01 in tau against the table. */
static void test_back_wall_level_follows_martin_moyce(void **st)
{
    static struct scene sc;
    static struct sim m;
    double col[32 * 2];
    const int ncol =
        vu_read_csv(TEST_DATA_DIR "/martin_moyce_1952_column_height_n2eq2.csv", NULL, 2, col, 32);
    assert_true(ncol >= 10);
    vu_load(&sc, "tests/scenes/probes_dambreak_2d.ini", NULL, 0);
    vu_setup(&m, &sc);
    const double a = sc.fluid[0].hi[0] - sc.fluid[0].lo[0], h0 = sc.fluid[0].hi[1] - sc.fluid[0].lo[1];
    const double tscale = sqrt(fabs(sc.gravity[1]) / a);
    const int back = column(&sc, "level_back");
    double worst = 0.0;
    int nh = 0;
    for (int r = 0; r < ncol; r++) {
        const double tau = col[2 * r], H = col[2 * r + 1];
        if (tau / tscale > sc.t_end) break;
        vu_run_to(&m, tau / tscale);
        double v[MAXPROBE];
        probe_sample(&sc, &m.s, MPI_COMM_WORLD, v);
        const double Hs = v[back] / h0;
        report("tau = %.2f: measured H = %.3f; the back-wall level probe %.3f (%+.3f)", tau, H, Hs, Hs - H);
        worst = fmax(worst, fabs(Hs - H));
        nh++;
    }
    report("back-wall level probe, %d readings: worst |H error| %.3f (tolerance 1/36 = %.3f)", nh, worst,
           1.0 / 36.0);
    assert_true(vu_check(nh, VU_GE, 10, "-", "probe_column_readings"));
    assert_true(vu_check(worst, VU_LT, 1.0 / 36.0, "-", "probe_column_max"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_probes_in_the_hydrostatic_tank_2d),
        cmocka_unit_test(test_probes_in_the_hydrostatic_tank_3d),
        cmocka_unit_test(test_back_wall_level_follows_martin_moyce),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
