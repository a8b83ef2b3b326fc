/* One-way nesting (docs/nesting.md): the sloping 2-D channel of
 * tests/scenes/nest_coarse_2d.ini (2 cm deep at 0.5 m/s entering at x = 0.02 m, slope 2 %,
 * dx = 5 mm) recorded at its interface x = 0.3 m, and replayed at dx = 2.5 mm by
 * tests/scenes/nest_fine_2d.ini, whose face is that interface:
 *  - the mass the fine face delivers is the mass recorded through it up to t_end, exact to
 *    one fine particle per patch (what the patches' accumulators may still owe), and the
 *    flow through a gauge 1 cm past the face over the steady window [1.3, 1.8] s is the
 *    record's within 1 % (the fluid takes 0.015 s from the face to the gauge, and the
 *    accumulators hold at most a particle or two: 1 % of the window's 790 particles);
 *  - the depth (volume per length) and mean velocity over x = 0.38 to 0.43 m in that window
 *    are the coarse run's within 5 %: both resolve the same supercritical flow (Froude 1.7,
 *    which the face's downstream cannot change), the depth with 3 coarse and 6 fine
 *    particles; 5 % is about what halving dx moves either by in this channel.
 * The fine run's mass balance closes exactly. */
#include <string.h>

#include "interface.h"
#include "validate_util.h"

#define T0 1.3
#define T1 1.8
#define DT_SAMPLE 0.05
#define X0 0.38
#define X1 0.43

/* Volume per length (m) and mean x velocity (m/s) of the fluid in X0..X1, over every rank. */
static void sample(const struct sim *m, double *depth, double *u)
{
    double loc[2] = {0, 0}, glob[2];
    for (size_t a = 0; a < m->s.n; a++) {
        if (m->s.type[a] != PT_FLUID) continue;
        const double x = m->s.pos[3 * a];
        if (x < X0 || x >= X1) continue;
        loc[0] += 1.0;
        loc[1] += m->s.vel[3 * a];
    }
    MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    *depth = glob[0] * m->dx * m->dx / (X1 - X0);
    *u = glob[0] > 0 ? glob[1] / glob[0] : 0.0;
}

/* Run m to T1, averaging the samples of [T0, T1]. */
static void run_sampled(struct sim *m, double *depth, double *u)
{
    int n = 0;
    *depth = *u = 0.0;
    vu_run_to(m, T0);
    for (double t = T0; t <= T1 + 1e-9; t += DT_SAMPLE) {
        vu_run_to(m, t);
        double d, v;
        sample(m, &d, &v);
        *depth += d, *u += v, n++;
    }
    *depth /= n, *u /= n;
}

static void test_replayed_channel_matches_the_record_and_the_coarse_flow(void **st)
{
    static struct scene sc, sf;
    static struct sim m;
    struct err_msg e = {{0}};
    /* the coarse run, recording */
    vu_load(&sc, "tests/scenes/nest_coarse_2d.ini", NULL, 0);
    vu_setup(&m, &sc);
    double dc, uc;
    run_sampled(&m, &dc, &uc);
    const int wrote = iface_rec_flush(&m.rec, &sc, tu_tmpdir(), m.t, m.step, MPI_COMM_WORLD, &e);
    if (wrote != ISPH_OK) printf("    %s\n", e.text);
    assert_int_equal(wrote, ISPH_OK);
    sim_free(&m);
    /* the fine run, replaying; a face other than the interface's is refused */
    char from[600];
    snprintf(from, sizeof from, "inflow.cut.from=%s", tu_tmp("interface_cut.h5"));
    const char *bad[] = {from, "inflow.cut.hi=0.3,0.05"};
    assert_int_equal(scene_load(&sf, "tests/scenes/nest_fine_2d.ini", bad, 2, &e), ISPH_ERR);
    report("a face to y = 0.05 m: %s", e.text);
    assert_non_null(strstr(e.text, "inflow.cut.from:"));
    assert_non_null(strstr(e.text, "the interface rectangle's y runs from 0 to 0.06 m"));
    const char *ov[] = {from};
    vu_load(&sf, "tests/scenes/nest_fine_2d.ini", ov, 1);
    vu_setup(&m, &sf);
    const struct iface_replay *rp = m.src.inflow[0].replay;
    assert_non_null(rp);
    vu_run_to(&m, T0);
    double rec0, del0, owed0, rec1, del1, owed1;
    iface_replay_mass(rp, m.t, &rec0, &del0, &owed0);
    const double g0 = (double)m.src.gauge_n[0];
    double df, uf;
    run_sampled(&m, &df, &uf);
    const int npatch = iface_replay_mass(rp, m.t, &rec1, &del1, &owed1);
    int64_t gl[2] = {m.src.gauge_n[0], 0}, gg[2];
    MPI_Allreduce(gl, gg, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    double g0g;
    MPI_Allreduce(&g0, &g0g, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    const double mf = m.mass, q_rec = (rec1 - rec0) / (T1 - T0),
                 q_gauge = ((double)gg[0] - g0g) * mf / (T1 - T0);
    struct sim_diag d;
    sim_diag(&m, &d);
    report("mass recorded through the face to t = %.2f s %.6g kg, delivered %.6g kg (%+.2f fine particles; "
           "%d patches; the most one patch owes %.3g particles)",
           m.t, rec1, del1, (del1 - rec1) / mf, npatch, owed1 / mf);
    report("flow over [%.1f, %.1f] s: recorded %.5g kg/s, gauge 1 cm past the face %.5g kg/s (%+.2f %%)", T0,
           T1, q_rec, q_gauge, 100 * (q_gauge - q_rec) / q_rec);
    report(
        "x = %.2f..%.2f m: depth coarse %.5g m, fine %.5g m (%+.2f %%); velocity coarse %.5g m/s, fine %.5g "
        "m/s (%+.2f %%)",
        X0, X1, dc, df, 100 * (df - dc) / dc, uc, uf, 100 * (uf - uc) / uc);
    assert_true(vu_check(fabs(del1 - rec1) / mf, VU_LE, npatch, "-", "nest_mass_error_particles"));
    assert_true(vu_check(fabs(q_gauge - q_rec) / q_rec, VU_LT, 0.01, "-", "nest_gauge_flow_error"));
    assert_true(vu_check(fabs(df - dc) / dc, VU_LT, 0.05, "-", "nest_depth_error"));
    assert_true(vu_check(fabs(uf - uc) / uc, VU_LT, 0.05, "-", "nest_velocity_error"));
    assert_true(vu_check(d.balance, VU_EQ, 0, "-", "nest_balance"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_replayed_channel_matches_the_record_and_the_coarse_flow),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
