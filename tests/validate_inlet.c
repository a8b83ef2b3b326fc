/* Coarse drain-inlet run (tests/scenes/inlet_coarse.ini, 3-D at dx = 2 cm):
 *  - the mass balance is exact at every step, and by routes: initial + inflow + rain =
 *    present + shaft sink + open faces (bypass), in particles;
 *  - no particle is ever inside a solid (wall guard count 0 each step, and the inside test
 *    of every particle at the end);
 *  - the grate gauge agrees with particle counting exactly: the net volume down through the
 *    grate plane = (particles below it + particles the shaft's sink removed - particles below
 *    it at t = 0) x volume, since the opening is the only way below; the front and back
 *    halves add up to the whole;
 *  - water is captured, bypasses and rain arrives (so none of the above holds vacuously). */
#include "validate_util.h"

static void test_coarse_inlet_balance_gauges_no_penetration(void **st)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/inlet_coarse.ini", NULL, 0);
    vu_setup(&m, &sc);
    const struct scene_grate *g = &sc.grate[0];
    long pen = 0, bad_balance = 0, steps = 0, below0 = 0;
    for (size_t a = 0; a < m.s.n; a++)
        if (m.s.type[a] == PT_FLUID && m.s.pos[3 * a + 2] < g->z_top) below0++;
    m.t_stop = sc.t_end;
    while (m.t < sc.t_end) {
        int rc = sim_step(&m);
        if (rc != ISPH_OK) fprintf(stderr, "%s\n", m.why);
        assert_int_equal(rc, ISPH_OK);
        pen += m.ws.penetrations;
        struct sim_diag d;
        sim_diag(&m, &d);
        if (d.balance != 0) bad_balance++;
        steps++;
    }
    struct sim_diag d;
    sim_diag(&m, &d);
    const double vol = m.src.vol;
    long below = 0, inside = 0;
    for (size_t a = 0; a < m.s.n; a++) {
        if (m.s.type[a] != PT_FLUID) continue;
        if (m.s.pos[3 * a + 2] < g->z_top) below++;
        if (sim_inside_solid(&sc, m.s.pos + 3 * a)) inside++;
    }
    const int64_t n_sink = m.src.n_sink[g->sink], n_left = m.src.n_left;
    const double cap = -(double)m.src.gauge_n[g->gauge_cap] * vol;
    const double fb = -(double)(m.src.gauge_n[g->gauge_front] + m.src.gauge_n[g->gauge_back]) * vol;
    report("%ld steps to t = %g s: initial %lld + inflow %lld + rain %lld = present %ld + shaft %lld + "
           "open faces %lld (balance %lld, steps with a nonzero balance %ld)",
           steps, m.t, (long long)d.n_initial, (long long)d.n_inflow, (long long)d.n_rain, d.n_fluid,
           (long long)n_sink, (long long)n_left, (long long)d.balance, bad_balance);
    report("grate gauge %.0f particles down; counted below the grate %ld + sunk %lld - below at t = 0 %ld = "
           "%lld; "
           "front + back %.0f",
           cap / vol, below, (long long)n_sink, below0, (long long)(below + n_sink - below0), fb / vol);
    report("penetrations %ld, particles inside a solid at the end %ld", pen, inside);
    assert_true(vu_check(bad_balance, VU_EQ, 0, "-", "steps_with_balance_error"));
    assert_true(vu_check(d.n_initial + d.n_inflow + d.n_rain, VU_EQ, d.n_fluid + n_sink + n_left, "-",
                         "particles_in_by_routes"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "penetrations"));
    assert_true(vu_check(inside, VU_EQ, 0, "-", "inside_a_solid_at_end"));
    /* gauges count particle crossings: compare in particles */
    assert_true(vu_check(llround(cap / vol), VU_EQ, below + n_sink - below0, "-", "grate_gauge_particles"));
    assert_true(vu_check(cap, VU_GT, 0, "m3", "captured_volume"));
    assert_true(vu_check(llround(fb / vol), VU_EQ, llround(cap / vol), "-", "front_plus_back_particles"));
    assert_true(vu_check(n_sink, VU_GT, 0, "-", "shaft_sink_particles"));
    assert_true(vu_check(n_left, VU_GT, 0, "-", "open_face_particles"));
    assert_true(vu_check(d.n_rain, VU_GT, 0, "-", "rain_particles"));
    assert_true(vu_check(d.n_inflow, VU_GT, 0, "-", "inflow_particles"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coarse_inlet_balance_gauges_no_penetration),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
