/* Start-up Poiseuille and Couette flow (2-D, no-slip walls) against the series solutions
 * of Morris, Fox & Zhu (1997) in tests/data/morris1997_poiseuille_couette_startup.csv:
 * the velocity profile within 5 % (L2 over the particles, relative to the reference peak)
 * at t = 0.0225, 0.045, 0.1125, 0.225 s and at steady state (t = 1 s = 10 decay times of
 * the slowest mode, where the transient is below 5e-5 of the peak). This verifies the
 * constant of the viscous term and the no-slip wall images. */
#include "validate_util.h"

#define MAXREF 256

/* reference rows of one case: t, y, y/L, u */
static int load_ref(const char *key, double *ref)
{
    return vu_read_csv(TEST_DATA_DIR "/morris1997_poiseuille_couette_startup.csv", key, 4, ref, MAXREF);
}

/* Linear interpolation of the reference at time t (inf for steady) and height y. */
static double ref_u(const double *ref, int nref, double t, double y, double *peak)
{
    double yl = -1, ul = 0, yr = -1, ur = 0;
    *peak = 0.0;
    for (int r = 0; r < nref; r++) {
        const double *row = ref + 4 * r;
        if (!(row[0] == t || (isinf(t) && isinf(row[0])))) continue;
        if (fabs(row[3]) > *peak) *peak = fabs(row[3]);
        if (row[1] <= y && (yl < 0 || row[1] > yl)) {
            yl = row[1];
            ul = row[3];
        }
        if (row[1] >= y && (yr < 0 || row[1] < yr)) {
            yr = row[1];
            ur = row[3];
        }
    }
    if (yl < 0 || yr < 0) fail_msg("no reference at t = %g, y = %g", t, y);
    return yr > yl ? ul + (ur - ul) * (y - yl) / (yr - yl) : ul;
}

static void check_case(const char *path, const char *key, const char *const *ov, int nov)
{
    static struct scene sc;
    static struct sim m;
    static double ref[MAXREF * 4];
    const int nref = load_ref(key, ref);
    assert_true(nref > 50);
    vu_load(&sc, path, ov, nov);
    vu_setup(&m, &sc);
    const double times[] = {0.0225, 0.045, 0.1125, 0.225, INFINITY};
    const char *vis = sc.visc_form == VISC_MORRIS ? "morris" : "km";
    for (int k = 0; k < 5; k++) {
        vu_run_to(&m, isinf(times[k]) ? 1.0 : times[k]);
        double e2 = 0.0, peak = 0.0;
        for (size_t a = 0; a < m.s.n; a++) {
            double u = ref_u(ref, nref, times[k], m.s.pos[3 * a + 1], &peak);
            double du = m.s.vel[3 * a] - u;
            e2 += du * du;
        }
        const double l2 = sqrt(e2 / (double)m.s.n) / peak;
        report("%s (%s viscosity) t = %-6g s: L2 error %.2f %% of the peak %.3g m/s (tolerance 5 %%)", key,
               sc.visc_form == VISC_MORRIS ? "Morris" : "Kajtar-Monaghan", times[k], 100 * l2, peak);
        char when[16] = "steady";
        if (!isinf(times[k])) snprintf(when, sizeof when, "t%g", times[k]);
        assert_true(vu_check(l2, VU_LT, 0.05, "-", "%s_%s_l2_error_%s", key, vis, when));
    }
    struct sim_diag d;
    sim_diag(&m, &d);
    assert_true(vu_check(d.penetrations, VU_EQ, 0, "-", "%s_%s_penetrations", key, vis));
    assert_true(vu_check(d.balance, VU_EQ, 0, "-", "%s_%s_balance", key, vis));
    sim_free(&m);
}

static void test_poiseuille_startup_matches_series_morris(void **st)
{
    check_case("tests/scenes/poiseuille.ini", "poiseuille", NULL, 0);
}
/* The Kajtar-Monaghan form's lattice sum at h = 1.3 dx is 0.863 of the Laplacian in 2-D
 * (0.956 at 1.732 dx; README, viscous term), so it is verified at h = 1.732 dx. */
static void test_poiseuille_startup_matches_series_km(void **st)
{
    const char *ov[] = {"physics.viscosity=km", "particles.h_factor=1.732"};
    check_case("tests/scenes/poiseuille.ini", "poiseuille", ov, 2);
}
static void test_couette_startup_matches_series(void **st)
{
    check_case("tests/scenes/couette.ini", "couette", NULL, 0);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_poiseuille_startup_matches_series_morris),
        cmocka_unit_test(test_poiseuille_startup_matches_series_km),
        cmocka_unit_test(test_couette_startup_matches_series),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
