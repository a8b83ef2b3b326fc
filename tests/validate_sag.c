/* Grate in a sag against HEC-22: studies/hec22_sag/hec22_sag.ini coarsened for CI (dx = 5 cm,
 * 0.62 s): a pond 0.45 m deep released over the 600 x 450 mm opening drains into the shaft.
 *  - head d(t): the pond's mean level, (initial volume - captured volume) / street area; the
 *    grate plane is the pond's only way out and its gauge counts every crossing, so this
 *    is exact;
 *  - captured flow Q(t): centred difference of the gauge's volume over +-0.1 s;
 *  - HEC-22 (tests/data/hec22_equations.md 1.7): Q = min(Cw P d^1.5, Co A sqrt(2 g d)),
 *    Cw = 1.66, Co = 0.67, P = L + 2 W, A = L W (an open frame). Over t = 0.25 - 0.5 s the
 *    head falls from about 0.39 to 0.30 m, through the orifice regime into the transition
 *    (d_t = 0.32 m).
 * Tolerance: +-15 %. The count noise of Q is ~4 % (about 700 particles of 1.25e-4 m3 cross
 * in 0.2 s), the head's error under 1 %, the quasi-steady approximation
 * (opening / pond area = 0.19) ~4 %: 15 % is wide enough not to fail by chance and narrow
 * enough to catch a choked opening (Q / HEC-22 = 0.1 - 0.2 when the clear gaps are 2 dx
 * wide, studies/grate_orifice/grate_orifice_2d.ini). Measured at this resolution: 0.942 - 0.976.
 * Also: exact mass balance, no penetration, no particle inside a solid at the end. */
#include "validate_util.h"

#define NMAX 200000

static void test_sag_grate_follows_hec22_orifice_law(void **st)
{
    static struct scene sc;
    static struct sim m;
    static double tt[NMAX], vc[NMAX];
    const char *ov[] = {"particles.dx=0.05", "grate.inlet.shaft_depth=0.28", "time.t_end=0.62"};
    vu_load(&sc, "studies/hec22_sag/hec22_sag.ini", ov, 3);
    vu_setup(&m, &sc);
    const struct scene_grate *g = &sc.grate[0];
    const struct scene_street *s = &sc.street[0];
    const double area = (s->hi[0] - s->lo[0]) * (s->hi[1] - s->lo[1]);
    const double P = g->length + 2 * g->width, A = g->open_area;
    struct sim_diag d;
    sim_diag(&m, &d);
    const double v0 = (double)d.n_fluid * m.src.vol;
    long pen = 0, bad_balance = 0, n = 0;
    m.t_stop = sc.t_end;
    tt[n] = m.t, vc[n++] = 0;
    while (m.t < sc.t_end && n < NMAX) {
        int rc = sim_step(&m);
        if (rc != ISPH_OK) fprintf(stderr, "%s\n", m.why);
        assert_int_equal(rc, ISPH_OK);
        pen += m.ws.penetrations;
        sim_diag(&m, &d);
        if (d.balance != 0) bad_balance++;
        tt[n] = m.t, vc[n++] = -(double)m.src.gauge_n[g->gauge_cap] * m.src.vol;
    }
    /* the captured volume at time t, interpolated between steps */
    double worst = 0;
    for (double t0 = 0.25; t0 <= 0.5 + 1e-9; t0 += 0.05) {
        double va = 0, vb = 0, vm = 0;
        for (long k = 1; k < n; k++) {
            const double f[3] = {t0 - 0.1, t0 + 0.1, t0};
            double *o[3] = {&va, &vb, &vm};
            for (int q = 0; q < 3; q++)
                if (tt[k - 1] <= f[q] && f[q] <= tt[k])
                    *o[q] = vc[k - 1] + (vc[k] - vc[k - 1]) * (f[q] - tt[k - 1]) / (tt[k] - tt[k - 1]);
        }
        const double Q = (vb - va) / 0.2, h = (v0 - vm) / area;
        const double qw = 1.66 * P * pow(h, 1.5), qo = 0.67 * A * sqrt(2 * 9.81 * h);
        const double r = Q / fmin(qw, qo);
        report("t = %.2f s: head %.3f m, Q = %.4f m3/s; HEC-22 weir %.4f, orifice %.4f: Q / min = %.3f (%s)",
               t0, h, Q, qw, qo, r, qo < qw ? "orifice" : "weir");
        vu_reported(r, "-", "Q_over_hec22_t%.2f", t0);
        if (fabs(r - 1) > worst) worst = fabs(r - 1);
    }
    long inside = 0;
    for (size_t a = 0; a < m.s.n; a++)
        if (m.s.type[a] == PT_FLUID && sim_inside_solid(&sc, m.s.pos + 3 * a)) inside++;
    report("worst |Q / HEC-22 - 1| = %.3f (tolerance 0.15); %ld steps, balance errors %ld, penetrations %ld, "
           "inside a solid %ld",
           worst, n - 1, bad_balance, pen, inside);
    assert_true(vu_check(worst, VU_LT, 0.15, "-", "Q_over_hec22_error_max"));
    assert_true(vu_check(bad_balance, VU_EQ, 0, "-", "steps_with_balance_error"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "penetrations"));
    assert_true(vu_check(inside, VU_EQ, 0, "-", "inside_a_solid_at_end"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sag_grate_follows_hec22_orifice_law),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
