/* Sources and sinks:
 *  - an inflow of Q into a sloping channel that ends in a sink gives, at steady state, a
 *    flow through a gauge plane within 2 % of Q, and the mass balance closes exactly;
 *  - rain of intensity I on a closed box of plan area A releases I A t (exact to one
 *    particle) and the water that has landed is I A (t - t_fall) within 1 %. */
#include "validate_util.h"

static void test_inflow_reaches_gauge_at_the_prescribed_rate(void **st)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/inflow_channel.ini", NULL, 0);
    vu_setup(&m, &sc);
    const double Q = sc.inflow[0].velocity * (sc.inflow[0].hi[1] - sc.inflow[0].lo[1]);
    /* the channel has filled by t = 2 s (particle count steady within 1 %) */
    const double t0 = 2.0, t1 = sc.t_end;
    long pen = vu_run_to(&m, t0);
    const double v0 = (double)m.src.gauge_n[0] * m.src.vol;
    pen += vu_run_to(&m, t1);
    const double q = ((double)m.src.gauge_n[0] * m.src.vol - v0) / (t1 - t0);
    struct sim_diag d;
    sim_diag(&m, &d);
    report("inflow Q = %.5g m2/s; gauge mean over [%.1f, %.1f] s = %.5g m2/s (%+.2f %%, tolerance 2 %%)", Q,
           t0, t1, q, 100 * (q - Q) / Q);
    report("balance: initial %lld + inflow %lld + rain %lld = present %ld + removed %lld (error %lld)",
           (long long)d.n_initial, (long long)d.n_inflow, (long long)d.n_rain, d.n_fluid,
           (long long)d.n_removed, (long long)d.balance);
    vu_reported(q, "m2/s", "inflow_gauge_mean");
    assert_true(vu_check(fabs(q - Q), VU_LT, 0.02 * Q, "m2/s", "inflow_gauge_error"));
    assert_true(vu_check(d.n_inflow, VU_GT, 0, "-", "inflow_particles"));
    assert_true(vu_check(d.n_removed, VU_GT, 0, "-", "inflow_removed_particles"));
    assert_true(vu_check(d.balance, VU_EQ, 0, "-", "inflow_balance"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "inflow_penetrations"));
    sim_free(&m);
}

static void test_rain_collects_intensity_times_area(void **st)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/rain_box.ini", NULL, 0);
    vu_setup(&m, &sc);
    const struct scene_rain *r = &sc.rain[0];
    const double A = r->hi[0] - r->lo[0]; /* plan "area" per metre of width (m) */
    const double rate = r->intensity * A; /* m2/s */
    const double vol = m.dx * m.dx;
    const double yc = 0.25; /* water below this height has landed (splashes stay below) */
    const double g = fabs(sc.gravity[1]);
    const double tfall = sqrt(2.0 * (0.5 * (r->lo[1] + r->hi[1]) - yc) / g);
    long pen = vu_run_to(&m, sc.t_end);
    struct sim_diag d;
    sim_diag(&m, &d);
    const double released = (double)d.n_rain * vol, expect_rel = rate * sc.t_end;
    long landed = 0;
    for (size_t a = 0; a < m.s.n; a++)
        if (m.s.pos[3 * a + 1] < yc) landed++;
    const double got = landed * vol, expect = rate * (sc.t_end - tfall);
    report("released %.6g m2 for I A t = %.6g m2 (%lld particles)", released, expect_rel,
           (long long)d.n_rain);
    report("landed %.6g m2, expected I A (t - t_fall) = %.6g m2 (%+.2f %%, tolerance 1 %%)", got, expect,
           100 * (got - expect) / expect);
    /* the release is exact to one particle */
    assert_true(vu_check(fabs(released - expect_rel), VU_LE, vol * (1 + 1e-9), "m2", "rain_release_error"));
    assert_true(vu_check(fabs(got - expect), VU_LT, 0.01 * expect, "m2", "rain_landed_error"));
    assert_true(vu_check(d.balance, VU_EQ, 0, "-", "rain_balance"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "rain_penetrations"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_inflow_reaches_gauge_at_the_prescribed_rate),
        cmocka_unit_test(test_rain_collects_intensity_times_area),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
