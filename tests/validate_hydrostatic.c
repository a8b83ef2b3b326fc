/* Hydrostatic tank (2-D, and 3-D coarse): after 2 s of still water the interior pressure
 * must be rho g (H - z) within 5 %, the spurious speed below 1 % of sqrt(g H), no particle
 * inside a wall, the mass exactly what it was, and the particles still spaced: no two
 * closer than dx/2. The last is the pairing instability's test (Dehnen & Aly 2012): with
 * the cubic spline at h = 1.732 dx the 2-D tank's particles clump in pairs, the least
 * spacing falling from dx to 0.76 dx at 1 s and 0.001 dx at 2 s, 40 % of them within dx/2
 * of another (scripts/pairing.py, docs/speed_accuracy.md); at the default h = 1.3 dx the
 * least spacing is 1.000 dx at 1.5 s and 0.86 dx at 2 s (a particle by a wall). */
#include "validate_util.h"

/* The least distance between two fluid particles of m (m), by brute force (test tanks of
 * a few thousand particles). */
static double least_spacing(const struct sim *m)
{
    double d2min = INFINITY;
    for (size_t a = 0; a < m->s.n; a++)
        for (size_t b = a + 1; b < m->s.n; b++) {
            if (m->s.type[a] != PT_FLUID || m->s.type[b] != PT_FLUID) continue;
            const double *x = m->s.pos + 3 * a, *y = m->s.pos + 3 * b;
            const double d2 = (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                              (x[2] - y[2]) * (x[2] - y[2]);
            if (d2 < d2min) d2min = d2;
        }
    return sqrt(d2min);
}

/* Checks one tank; H is the still-water depth (m); ov: nov overrides; name: the RESULT lines'
 * prefix (NULL: the scene's name); vtol: the largest speed allowed, in sqrt(g H). */
static void check_tank(const char *path, double H, const char *const *ov, int nov, const char *name,
                       double vtol)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, path, ov, nov);
    vu_setup(&m, &sc);
    struct sim_diag d0, d1;
    sim_diag(&m, &d0);
    long pen = vu_run_to(&m, sc.t_end);
    sim_diag(&m, &d1);
    const int vert = scene_vertical_axis(&sc);
    const double g = fabs(sc.gravity[vert]), rho0 = sc.rho0, h = m.h;
    /* interior: farther than the kernel support 2h from every wall and from the surface,
     * where the kernel sums are complete */
    double err_max = 0.0, err2 = 0.0;
    long n = 0;
    for (size_t a = 0; a < m.s.n; a++) {
        const double *x = m.s.pos + 3 * a;
        const double depth = H - x[vert];
        if (m.s.wdist[a] < 2.0 * h || depth < 2.0 * h) continue;
        const double p_ref = rho0 * g * depth;
        const double rel = fabs(m.s.pres[a] - p_ref) / p_ref;
        if (rel > err_max) err_max = rel;
        err2 += rel * rel;
        n++;
    }
    const double vscale = sqrt(g * H);
    const char *q = name ? name : sc.name;
    report("%s: %ld interior particles, pressure error vs rho g (H - z): max %.2f %%, rms %.2f %% "
           "(tolerance 5 %%)",
           q, n, 100 * err_max, 100 * sqrt(err2 / (n ? n : 1)));
    report("%s: max speed %.3g m/s = %.3f %% of sqrt(gH) (tolerance %g %%); penetrations %ld; "
           "mass %.17g -> %.17g kg; %ld steps",
           q, d1.vmax, 100 * d1.vmax / vscale, 100 * vtol, pen, d0.mass, d1.mass, m.step);
    vu_reported(sqrt(err2 / (n ? n : 1)), "-", "%s_pressure_error_rms", q);
    assert_true(vu_check(n, VU_GT, 0, "-", "%s_interior_particles", q));
    /* 5 %: five times the ~1 % density noise WCSPH with c0 = 10 v_max carries */
    assert_true(vu_check(err_max, VU_LT, 0.05, "-", "%s_pressure_error_max", q));
    assert_true(vu_check(d1.vmax, VU_LT, vtol * vscale, "m/s", "%s_speed_max", q));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "%s_penetrations", q));
    assert_true(vu_check(d1.penetrations, VU_EQ, 0, "-", "%s_penetrations_at_end", q));
    assert_true(vu_check(d1.n_fluid, VU_EQ, d0.n_fluid, "-", "%s_fluid_particles", q));
    assert_true(vu_check(d1.mass, VU_EQ, d0.mass, sc.dim == 2 ? "kg/m" : "kg", "%s_mass", q));
    assert_true(vu_check(d1.balance, VU_EQ, 0, "-", "%s_balance", q));
    /* dx/2: pairs closer than that are the instability; a lattice at rest keeps about dx */
    assert_true(vu_check(least_spacing(&m) / sc.dx, VU_GT, 0.5, "dx", "%s_least_spacing", q));
    sim_free(&m);
}

static void test_hydrostatic_tank_2d(void **st)
{
    check_tank("tests/scenes/hydrostatic_2d.ini", 0.3, NULL, 0, NULL, 0.01);
}
static void test_hydrostatic_tank_3d(void **st)
{
    check_tank("tests/scenes/hydrostatic_3d.ini", 0.16, NULL, 0, NULL, 0.01);
}

/* delta-SPH in Fourtakas et al.'s (2019) form takes the hydrostatic part out of the density
 * difference, so still water diffuses nothing: the 2-D tank's largest speed at 2 s is
 * 1.1e-4 m/s with it (0.0066 % of sqrt(gH)) against 7.3e-4 m/s (0.042 %) with the Molteni
 * form (INLETSPH_P="physics.delta_form=molteni" tests/bin/validate_hydrostatic). 0.025 % lies
 * 3.8 x above the first and 1.7 x below the second: the Molteni form fails it. */
static void test_hydrostatic_tank_2d_fourtakas(void **st)
{
    static const char *const ov[] = {"physics.density_diffusion=on", "physics.delta_form=fourtakas"};
    check_tank("tests/scenes/hydrostatic_2d.ini", 0.3, ov, 2, "hydrostatic_2d_fourtakas", 2.5e-4);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hydrostatic_tank_2d),
        cmocka_unit_test(test_hydrostatic_tank_3d),
        cmocka_unit_test(test_hydrostatic_tank_2d_fourtakas),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
