/* A free overfall above the splash-over velocity (tests/scenes/overfall_2d.ini: a sheet
 * 1.5 cm deep at 3 m/s runs off the brink of a slab into a pit, 2-D, dx = 5 mm, the wall
 * settings of the on-grade scenes). Where the water leaves the wall at a convex edge the
 * wall treatment is the most fragile, as at the brink of on-grade flow 2
 * (studies/hec22_on_grade/hec22_on_grade.ini). Criteria, checked at every step up to 0.3 s:
 *  - energy: no particle faster than Bernoulli allows, |v| <= (1 + E_TOL) sqrt(2 g (H - y))
 *    with H = U^2 / (2 g) + d the approach's head over the pavement (y = 0). The SPH flow
 *    loses head (viscosity, wall shear), so the slack is for the weak compressibility's
 *    pressure noise only. Measured: worst 1.045; with a double image past the edge (which
 *    src/wall.c, wall_images, drops) 2.66: the sheet shoots off the brink at up to 8 m/s;
 *  - the density within RHO_TOL of rho0 (c0 = 10 x the fastest speed, so the Tait equation
 *    keeps variations near 1 %, Monaghan 1994). Measured: -0.4 % / +0.4 %; with the double image
 *    -19 % / +15 %;
 *  - the jet is ballistic: at 0.2 and 0.3 s the mean height of the particles in each 5-cm
 *    window 5-30 cm past the brink is within Y_TOL of y_b - g X^2 / (2 u_b^2), from the mean
 *    height y_b and speed u_b of the water in the last 1 cm before the brink (X from the
 *    brink to the window's mean x). Y_TOL = dx: a window's mean over a jet 3 particles thick
 *    resolves its height to about dx / 2. Measured: within 2.3 mm; with the double image
 *    32 mm;
 *  - no particle inside a solid, the mass balance exact, water leaving through the domain's
 *    faces (so the criteria do not hold vacuously). */
#include "validate_util.h"

#define E_TOL 0.10
#define RHO_TOL 0.01
#define BRINK 0.4 /* m */

/* Worst deviation (m) of the jet's window means from the parabola of its brink state. */
static double nappe_error(const struct sim *m, double g)
{
    double ub = 0.0, yb = 0.0;
    long nb = 0;
    for (size_t a = 0; a < m->s.n; a++) {
        const double *x = m->s.pos + 3 * a;
        if (m->s.type[a] == PT_FLUID && x[0] > BRINK - 0.01 && x[0] < BRINK) {
            ub += m->s.vel[3 * a];
            yb += x[1];
            nb++;
        }
    }
    assert_true(nb > 0);
    ub /= nb;
    yb /= nb;
    double worst = 0.0;
    for (int w = 0; w < 5; w++) {
        const double x0 = BRINK + 0.05 * (w + 1), x1 = x0 + 0.05;
        double sx = 0.0, sy = 0.0;
        long n = 0;
        for (size_t a = 0; a < m->s.n; a++) {
            const double *x = m->s.pos + 3 * a;
            if (m->s.type[a] == PT_FLUID && x[0] > x0 && x[0] < x1) {
                sx += x[0];
                sy += x[1];
                n++;
            }
        }
        assert_true(n > 0); /* the jet reaches the domain's end */
        const double X = sx / n - BRINK, y = sy / n, yp = yb - g * X * X / (2.0 * ub * ub);
        report("t = %.2f s, window %.2f-%.2f m: jet mean height %+.4f m, ballistic %+.4f m (%+.1f mm; "
               "brink: u %.3f m/s, y %.4f m)",
               m->t, x0, x1, y, yp, 1e3 * (y - yp), ub, yb);
        worst = fmax(worst, fabs(y - yp));
    }
    return worst;
}

static void test_overfall_keeps_energy_density_and_a_ballistic_jet(void **st)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/overfall_2d.ini", NULL, 0);
    vu_setup(&m, &sc);
    const double g = fabs(sc.gravity[1]), U = sc.inflow[0].velocity;
    const double d = sc.inflow[0].hi[1] - sc.inflow[0].lo[1], H = U * U / (2.0 * g) + d;
    long pen = 0;
    double e_worst = 0.0, rho_lo = sc.rho0, rho_hi = sc.rho0, t_e = 0.0, y_worst = 0.0;
    const double t_check[2] = {0.2, sc.t_end};
    int next = 0;
    m.t_stop = t_check[0];
    while (m.t < sc.t_end) {
        int rc = sim_step(&m);
        if (rc != ISPH_OK) fprintf(stderr, "%s\n", m.why);
        assert_int_equal(rc, ISPH_OK);
        pen += m.ws.penetrations;
        for (size_t a = 0; a < m.s.n; a++) {
            if (m.s.type[a] != PT_FLUID) continue;
            const double *v = m.s.vel + 3 * a;
            const double e = sqrt(v[0] * v[0] + v[1] * v[1]) / sqrt(2.0 * g * (H - m.s.pos[3 * a + 1]));
            if (e > e_worst) {
                e_worst = e;
                t_e = m.t;
            }
            rho_lo = fmin(rho_lo, m.s.rho[a]);
            rho_hi = fmax(rho_hi, m.s.rho[a]);
        }
        if (next < 2 && m.t >= t_check[next] - 1e-12) {
            y_worst = fmax(y_worst, nappe_error(&m, g));
            if (++next < 2) m.t_stop = t_check[next];
        }
    }
    struct sim_diag dg;
    sim_diag(&m, &dg);
    report("worst |v| / sqrt(2 g (H - y)) = %.3f at t = %.4f s (H = %.4f m; tolerance 1 + %.2f)", e_worst,
           t_e, H, E_TOL);
    report("density %.2f .. %.2f kg/m^3 (%+.2f %% / %+.2f %% of rho0; tolerance %.0f %%)", rho_lo, rho_hi,
           100 * (rho_lo / sc.rho0 - 1), 100 * (rho_hi / sc.rho0 - 1), 100 * RHO_TOL);
    report("jet: worst window mean %.1f mm off the ballistic path (tolerance dx = %.1f mm)", 1e3 * y_worst,
           1e3 * sc.dx);
    report("balance: initial %lld + inflow %lld = present %ld + removed %lld (error %lld); penetrations %ld",
           (long long)dg.n_initial, (long long)dg.n_inflow, dg.n_fluid, (long long)dg.n_removed,
           (long long)dg.balance, pen);
    assert_true(vu_check(e_worst, VU_LT, 1.0 + E_TOL, "-", "speed_over_bernoulli_max"));
    assert_true(vu_check(rho_lo, VU_GT, sc.rho0 * (1 - RHO_TOL), "kg/m3", "density_min"));
    assert_true(vu_check(rho_hi, VU_LT, sc.rho0 * (1 + RHO_TOL), "kg/m3", "density_max"));
    assert_true(vu_check(y_worst, VU_LT, sc.dx, "m", "jet_height_error_max"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "penetrations"));
    assert_true(vu_check(dg.balance, VU_EQ, 0, "-", "balance"));
    assert_true(vu_check(dg.n_removed, VU_GT, 0, "-", "removed_particles"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_overfall_keeps_energy_density_and_a_ballistic_jet),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
