/* Open boundaries: an inflow face submerged by a pond that an outflow level holds
 * (tests/scenes/submerged_inflow_2d.ini, 2-D, dx = 1 cm). The face (4 cm, inflow.pressure =
 * follow) delivers Q = 0.01 m2/s into a channel 3 cm deep; the pond rises past the face's top
 * and settles at the sink's level, 8 cm, the face 4 cm under its surface. Checked:
 *  - the run stays stable to t = 4.5 s (every step succeeds, no wall penetration, density
 *    within 3 % of rho0: c0 = 10 m/s allows ~1 % from the flow, the rest is the noise of a
 *    pond 8 particles deep);
 *  - the face's net inflow (conversions less the water it took back from its buffer) is Q t
 *    within 2 %: the face converts whole layers (4 particles every dx/U = 0.04 s), so the
 *    count trails Q t by at most one layer, 0.9 % of Q t at t = 4.5 s; the other 1 % bounds
 *    the water taken back;
 *  - the pond's mean level over x = 0.15 - 0.45 m (its fluid particles times dx^2 over that
 *    length) is at the sink's level within dx/2 at t = 3, 3.75 and 4.5 s: the sink removes whole
 *    particles whose centre passes the level, so the top layer stands within dx/2 of it; the
 *    head that drives Q to the outlet (U^2/2g = 0.8 mm at the pond's 0.125 m/s) is smaller;
 *  - over [2.5, 4.5] s the sink passes Q within 5 %: the pond has settled but for a creep
 *    of its store by 2-4 particles a second (its level by under 1 mm/s), 2-4 % of Q, and
 *    the sink removes whole particles as they pass the level, a few at a time;
 *  - no water stands behind the face (what enters the buffer is taken back);
 *  - the mass balance is exact: initial + inflow = present + removed, to the particle.
 * The same run with the default rule (inflow.pressure = top) must fail the outflow check:
 * the pond pushes water back behind the face, where it stays. */
#include "validate_util.h"

/* Mean level (m) of the fluid between x0 and x1 (2-D: its particles' area over the length). */
static double pond_level(const struct sim *m, double x0, double x1)
{
    long n = 0;
    for (size_t a = 0; a < m->s.n; a++)
        if (m->s.type[a] == PT_FLUID && m->s.pos[3 * a] >= x0 && m->s.pos[3 * a] < x1) n++;
    long tot = 0;
    MPI_Allreduce(&n, &tot, 1, MPI_LONG, MPI_SUM, m->comm);
    return (double)tot * m->dx * m->dx / (x1 - x0);
}

static int64_t sink_count(const struct sim *m)
{
    int64_t n = m->src.n_sink[0], tot = 0;
    MPI_Allreduce(&n, &tot, 1, MPI_INT64_T, MPI_SUM, m->comm);
    return tot;
}

/* What one run of the scene measured. */
struct pond_run {
    double Q, level, tol, rho0, lvl[3], worst, q_out, v_in, v_exp, behind;
    long pen;
    struct sim_diag d;
};

/* Run the scene (with `ov`, one override or NULL) to 4.5 s: levels at 3, 3.75, 4.5 s, the
 * sink's flow over [2.5, 4.5] s, the face's net inflow, the water behind the face (m2). */
static void run_pond(struct pond_run *r, const char *ov)
{
    static struct scene sc;
    static struct sim m;
    const char *const o[1] = {ov};
    vu_load(&sc, "tests/scenes/submerged_inflow_2d.ini", ov ? o : NULL, ov ? 1 : 0);
    vu_setup(&m, &sc);
    const struct scene_inflow *in = &sc.inflow[0];
    const double vol = m.dx * m.dx, t_out = 2.5, t_lvl[3] = {3.0, 3.75, 4.5};
    r->Q = in->velocity * (in->hi[1] - in->lo[1]);
    r->level = sc.sink[0].level;
    r->rho0 = sc.rho0;
    r->tol = 0.5 * m.dx;
    r->worst = 0.0;
    r->pen = vu_run_to(&m, t_out);
    const int64_t out0 = sink_count(&m);
    for (int j = 0; j < 3; j++) {
        r->pen += vu_run_to(&m, t_lvl[j]);
        r->lvl[j] = pond_level(&m, 0.15, 0.45);
        if (fabs(r->lvl[j] - r->level) > r->worst) r->worst = fabs(r->lvl[j] - r->level);
    }
    r->q_out = (double)(sink_count(&m) - out0) * vol / (t_lvl[2] - t_out);
    r->behind = pond_level(&m, sc.lo[0], in->lo[0]) * (in->lo[0] - sc.lo[0]);
    sim_diag(&m, &r->d);
    r->v_in = (double)r->d.n_inflow * vol;
    r->v_exp = r->Q * m.t;
    report("face: net inflow %.6g m2 for Q t = %.6g m2 (%+.2f %%); water behind the face %.4g m2", r->v_in,
           r->v_exp, 100 * (r->v_in - r->v_exp) / r->v_exp, r->behind);
    report("pond level at 3, 3.75, 4.5 s: %.4f %.4f %.4f m for the sink's %.4f m", r->lvl[0], r->lvl[1],
           r->lvl[2], r->level);
    report("sink over [2.5, 4.5] s: %.5g m2/s for Q = %.5g m2/s (%+.2f %%)", r->q_out, r->Q,
           100 * (r->q_out - r->Q) / r->Q);
    report("density %.1f .. %.1f kg/m3; balance: initial %lld + inflow %lld = present %ld + removed %lld "
           "(error %lld)",
           r->d.rho_min, r->d.rho_max, (long long)r->d.n_initial, (long long)r->d.n_inflow, r->d.n_fluid,
           (long long)r->d.n_removed, (long long)r->d.balance);
    sim_free(&m);
}

static void test_submerged_face_delivers_and_pond_holds_the_level(void **st)
{
    struct pond_run r;
    run_pond(&r, NULL);
    const double rho0 = r.rho0;
    assert_true(vu_check(fabs(r.v_in - r.v_exp), VU_LT, 0.02 * r.v_exp, "m2", "openbc_inflow_error"));
    assert_true(vu_check(r.worst, VU_LT, r.tol, "m", "openbc_level_error"));
    assert_true(vu_check(fabs(r.q_out - r.Q), VU_LT, 0.05 * r.Q, "m2/s", "openbc_outflow_error"));
    assert_true(vu_check(fabs(r.d.rho_min - rho0), VU_LT, 0.03 * rho0, "kg/m3", "openbc_rho_min"));
    assert_true(vu_check(fabs(r.d.rho_max - rho0), VU_LT, 0.03 * rho0, "kg/m3", "openbc_rho_max"));
    assert_true(vu_check(r.behind, VU_EQ, 0, "m2", "openbc_water_behind_face"));
    assert_true(vu_check(r.d.balance, VU_EQ, 0, "-", "openbc_balance"));
    assert_true(vu_check(r.pen, VU_EQ, 0, "-", "openbc_penetrations"));
}

/* The same face with the default rule (hydrostatic to its own 4-cm top): the pond pushes
 * water back into the buffer, where it stays, and the sink passes far less than Q. This is
 * what the check above discriminates; it reports the deficit and asserts that it fails. */
static void test_top_rule_under_the_same_pond_backs_up(void **st)
{
    struct pond_run r;
    run_pond(&r, "inflow.face.pressure=top");
    vu_reported(r.behind, "m2", "openbc_top_water_behind_face");
    assert_true(vu_check(fabs(r.q_out - r.Q), VU_GT, 0.05 * r.Q, "m2/s", "openbc_top_outflow_error"));
    assert_true(vu_check(r.d.balance, VU_EQ, 0, "-", "openbc_top_balance"));
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_submerged_face_delivers_and_pond_holds_the_level),
        cmocka_unit_test(test_top_rule_under_the_same_pond_backs_up),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
