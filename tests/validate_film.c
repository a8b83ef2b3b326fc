/* A water sheet one particle thick flowing over a grate's front frame into the gaps
 * between its bars (tests/scenes/film_edge.ini: Case 1's front edge as a slot two bar
 * periods wide, dx = 1 cm, wall law). With the paper's rules eq. 10 sets the film
 * particles' normal velocity: the film goes into tension, its particles pair up and eq. 10
 * launches the pairs off the wall, or holds the sheet on the frame (wall.c,
 * wall_update_velocity; the film rules: wall.c and sim.c, wall.film; docs/method.md).
 * Criteria, checked at every step up to t = 0.8 s:
 *  - the density stays within RHO_TOL of rho0: c0 is 10 x the fastest speed the scene can
 *    make, so the Tait equation keeps density variations near 1 % (Monaghan 1994); the
 *    sheet itself moves at < 0.5 m/s. Measured on the slot: with the film rules and the
 *    spray rule counting fluid neighbours only (the default) the worst is 1001.19 kg/m^3
 *    (+0.30 %) at 0.381 s and 36 cm^3 pass the grate plane; with wall.edges = edge +0.40 %
 *    at 0.425 s, 40 cm^3; with wall.film = eq10 (the paper's rules:
 *    INLETSPH_P="wall.film=eq10" tests/bin/validate_film) -0.36 % at 0.727 s, but only
 *    4 cm^3 pass the grate plane. The spray rule counts fluid neighbours only: counting
 *    images, a particle left alone on a bar's top goes into tension with its images;
 *  - no particle inside a solid, mass balance exact;
 *  - the sheet drains into the gaps: more than DRAIN_MIN goes down through the grate plane
 *    by 0.8 s. 10 cm^3 is 2.5 times what the paper's rules pass (4 cm^3, the sheet held on
 *    the frame) and about a quarter of what the film rules pass (36-40 cm^3), so the test
 *    tells the two apart; it also keeps the criteria above from holding vacuously. */
#include "validate_util.h"

#define RHO_TOL 0.01    /* |rho/rho0 - 1| */
#define DRAIN_MIN 10e-6 /* m^3 down through the grate plane by t_end */

static void test_film_over_grate_edge_density_in_eos_range(void **st)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/film_edge.ini", NULL, 0);
    vu_setup(&m, &sc);
    long pen = 0, bad_balance = 0, steps = 0;
    double worst = 0.0, t_worst = 0.0, rho_worst = sc.rho0, t_out = -1.0;
    m.t_stop = sc.t_end;
    while (m.t < sc.t_end) {
        int rc = sim_step(&m);
        if (rc != ISPH_OK) fprintf(stderr, "%s\n", m.why);
        assert_int_equal(rc, ISPH_OK);
        pen += m.ws.penetrations;
        struct sim_diag d;
        sim_diag(&m, &d);
        if (d.balance != 0) bad_balance++;
        const double dev = fmax(fabs(d.rho_min / sc.rho0 - 1.0), fabs(d.rho_max / sc.rho0 - 1.0));
        if (dev > worst) {
            worst = dev;
            t_worst = m.t;
            rho_worst =
                fabs(d.rho_min / sc.rho0 - 1.0) > fabs(d.rho_max / sc.rho0 - 1.0) ? d.rho_min : d.rho_max;
        }
        if (dev > RHO_TOL && t_out < 0.0) t_out = m.t;
        steps++;
    }
    const double down = -(double)m.src.gauge_n[0] * m.src.vol;
    report("%ld steps to t = %g s: worst density %.2f kg/m^3 (%.3f %% of rho0) at t = %.4g s; first beyond "
           "%g %%: "
           "%s%.4g s; penetrations %ld; steps with a nonzero balance %ld; %.0f cm^3 down through the grate "
           "plane",
           steps, m.t, rho_worst, 100.0 * worst, t_worst, 100.0 * RHO_TOL,
           t_out < 0.0 ? "never " : "t = ", t_out < 0.0 ? 0.0 : t_out, pen, bad_balance, down * 1e6);
    vu_reported(rho_worst, "kg/m3", "density_worst");
    vu_reported(t_worst, "s", "density_worst_time");
    assert_true(vu_check(worst, VU_LE, RHO_TOL, "-", "density_deviation_max"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "penetrations"));
    assert_true(vu_check(bad_balance, VU_EQ, 0, "-", "steps_with_balance_error"));
    assert_true(vu_check(down, VU_GT, DRAIN_MIN, "m3", "volume_down_through_grate"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_film_over_grate_edge_density_in_eos_range),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
