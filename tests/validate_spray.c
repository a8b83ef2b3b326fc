/* The spray rule (src/sim.c; docs/method.md, "Spray drops"): a particle with fewer fluid
 * neighbours than 1/8 of a full kernel's, rounded up (at h = 1.3 dx in 2-D: 2.65, so 2 or
 * fewer), keeps rho0: a drop at atmospheric pressure. The case is the one an outside tester's
 * 2-D dam break died of: a detached drop with two fluid neighbours whose continuity density
 * tripped the +-25 % abort (at a/dx = 100 the chart's dam break stopped so at 0.32 s).
 * tests/scenes/spray_drops_2d.ini: single-particle drops in a row at dx flying apart in free
 * fall, no wall anywhere. Criteria, at every step to 0.1 s:
 *  - a row of three (every drop two neighbours, the fourth 30 cm away with none): each keeps
 *    rho0 exactly, and flies ballistically, |v - (v0 + g t)| <= V_TOL. With no pressure the
 *    only force between drops is the laminar viscosity, nu |v_ab| / dx^2 ~ 0.01 m/s^2 while
 *    they are within the kernel (0.03 s): V_TOL = 1e-3 m/s bounds it. Rounded down (1/8 -> 2,
 *    spray only with 1 or no neighbour), the same row is not spray: measured, its drops'
 *    density leaves rho0 by up to 1.2 % as the tension pulls them back, and this test fails;
 *  - the row of four: the outer drops (two neighbours) keep rho0 exactly; the inner ones
 *    (three neighbours, above the threshold) follow the continuity equation, their density
 *    leaving rho0 by more than RHO_MOVED (measured: 2.3 %; the tension holds the four together,
 *    so none flies ballistically), so the rule's boundary is checked from both sides. */
#include "validate_util.h"

#define V_TOL 1e-3      /* m/s */
#define RHO_MOVED 0.005 /* |rho/rho0 - 1| the inner drops must reach */
#define NDROP 4

/* Runs the scene to t_end; per drop (by id) the largest |rho/rho0 - 1| and the largest
 * |v - (v0 + g t)| (m/s). */
static void run_drops(const char *const *ov, int nov, double dev_rho[NDROP], double dev_v[NDROP])
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/spray_drops_2d.ini", ov, nov);
    vu_setup(&m, &sc);
    assert_int_equal(m.s.n, NDROP);
    double v0[NDROP][2];
    for (size_t a = 0; a < m.s.n; a++) {
        assert_true(m.s.id[a] >= 0 && m.s.id[a] < NDROP);
        v0[m.s.id[a]][0] = m.s.vel[3 * a];
        v0[m.s.id[a]][1] = m.s.vel[3 * a + 1];
        dev_rho[m.s.id[a]] = dev_v[m.s.id[a]] = 0.0;
    }
    m.t_stop = sc.t_end;
    while (m.t < sc.t_end) {
        int rc = sim_step(&m);
        if (rc != ISPH_OK) fprintf(stderr, "%s\n", m.why);
        assert_int_equal(rc, ISPH_OK);
        assert_int_equal(m.s.n, NDROP);
        for (size_t a = 0; a < m.s.n; a++) {
            const int64_t k = m.s.id[a];
            const double *v = m.s.vel + 3 * a;
            const double ex = v[0] - (v0[k][0] + sc.gravity[0] * m.t);
            const double ey = v[1] - (v0[k][1] + sc.gravity[1] * m.t);
            dev_rho[k] = fmax(dev_rho[k], fabs(m.s.rho[a] / sc.rho0 - 1.0));
            dev_v[k] = fmax(dev_v[k], sqrt(ex * ex + ey * ey));
        }
    }
    for (int k = 0; k < NDROP; k++)
        report("drop %d (v0 %+.2f m/s): |rho/rho0 - 1| <= %.3g, |v - (v0 + g t)| <= %.3g m/s", k, v0[k][0],
               dev_rho[k], dev_v[k]);
    sim_free(&m);
}

static void test_drops_with_two_neighbours_are_spray(void **st)
{
    const char *ov[] = {"fluid.far.lo=0.3,0", "fluid.far.hi=0.31,0.01"};
    double rho[NDROP], v[NDROP];
    run_drops(ov, 2, rho, v);
    for (int k = 0; k < NDROP; k++) {
        assert_true(vu_check(rho[k], VU_EQ, 0.0, "-", "row3_drop%d_density_deviation", k));
        assert_true(vu_check(v[k], VU_LE, V_TOL, "m/s", "row3_drop%d_velocity_off_ballistic", k));
    }
}

static void test_drops_with_three_neighbours_follow_continuity(void **st)
{
    double rho[NDROP], v[NDROP];
    run_drops(NULL, 0, rho, v);
    /* ids in the scene's block order: left, mid, right, far */
    assert_true(vu_check(rho[0], VU_EQ, 0.0, "-", "row4_outer_left_density_deviation"));
    assert_true(vu_check(rho[3], VU_EQ, 0.0, "-", "row4_outer_right_density_deviation"));
    assert_true(vu_check(rho[1], VU_GT, RHO_MOVED, "-", "row4_inner_left_density_deviation"));
    assert_true(vu_check(rho[2], VU_GT, RHO_MOVED, "-", "row4_inner_right_density_deviation"));
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_drops_with_two_neighbours_are_spray),
        cmocka_unit_test(test_drops_with_three_neighbours_follow_continuity),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
