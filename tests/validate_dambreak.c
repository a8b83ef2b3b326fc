/* Dam break, 2-D (Martin & Moyce 1952, column width a, height 2a): the surge front
 * Z = x_front/a against T = t sqrt(2 g/a), within 10 % of the tabulated measurements
 * (series MM_table_a2.25in) up to T = 3, and the residual column height at the back wall
 * H = h/(2a) against tau = t sqrt(g/a) (their Table 2, the same experiment). The front is
 * the largest x of the fluid plus half a spacing (a particle stands for dx of fluid), so
 * that Z(0) = 1 exactly; the column height the highest particle within dx of the back
 * wall plus half a spacing.
 *
 * Time origin: the experiment's T = 0 is when the gate began to lift, while the model
 * column is released at once. The measured front hardly moves for T < 0.84 (1.11 -> 1.22)
 * and then runs at the simulated speed; the test takes the delay dT in [0, 0.5] (0.5 is
 * 27 ms for a = 2.25 in, the gate time scale) that minimises the worst front error, reports
 * it and the unshifted errors, and asserts the shifted ones. The column height is compared
 * unshifted: it is where a release delay would show as well (H falls 0.3 per unit of tau,
 * so the front's delay would put it 4-9 % high), and it does not: what lags
 * in the experiment is the front alone, not the whole release (README, dam break).
 * INLETSPH_P="particles.dx=0.002" runs another resolution (the note reports a/50). */
#include "validate_util.h"

#define NS 400

/* A series sampled every 0.01 in T (Zs, Hs below) at T, linearly interpolated; both start
 * at 1 (the column at rest), which they also are before T = 0. */
static double sampled(const double *v, double T)
{
    if (T <= 0.0) return 1.0;
    const int i = (int)(T / 0.01);
    return v[i] + (v[i + 1] - v[i]) * (T / 0.01 - i);
}

static void test_dambreak_front_and_column_match_martin_moyce(void **st)
{
    static struct scene sc;
    static struct sim m;
    double ref[64 * 3];
    int nref =
        vu_read_csv(TEST_DATA_DIR "/martin_moyce_1952_surge_front_n2eq2.csv", "MM_table_a2.25in", 3, ref, 64);
    assert_true(nref >= 10);
    double col[32 * 2];
    int ncol = vu_read_csv(TEST_DATA_DIR "/martin_moyce_1952_column_height_n2eq2.csv", NULL, 2, col, 32);
    assert_true(ncol >= 10);
    vu_load(&sc, "tests/scenes/dambreak_2d.ini", NULL, 0);
    vu_setup(&m, &sc);
    const double a = sc.fluid[0].hi[0] - sc.fluid[0].lo[0];
    const double g = fabs(sc.gravity[1]), tscale = sqrt(2.0 * g / a);
    /* simulated front every 0.01 in T */
    const double h0 = sc.fluid[0].hi[1] - sc.fluid[0].lo[1];
    static double Zs[NS], Hs[NS];
    long pen = 0;
    int ns = 0;
    for (int k = 0; k < NS; k++) {
        if (k > 0) pen += vu_run_to(&m, 0.01 * k / tscale);
        double xmax = -1e30, ymax = -1e30;
        for (size_t q = 0; q < m.s.n; q++) {
            const double *x = m.s.pos + 3 * q;
            if (x[0] > xmax) xmax = x[0];
            if (x[0] < sc.fluid[0].lo[0] + m.dx && x[1] > ymax) ymax = x[1];
        }
        Zs[k] = (xmax + 0.5 * m.dx - sc.fluid[0].lo[0]) / a;
        Hs[k] = (ymax + 0.5 * m.dx - sc.fluid[0].lo[1]) / h0;
        ns = k + 1;
        if (0.01 * k > 3.5) break;
    }
    /* worst relative error over the points with T <= 3 for a delay dT */
    double best = 1e30, best_dt = 0.0, err0 = 0.0;
    for (int j = 0; j <= 50; j++) {
        const double dT = 0.01 * j;
        double worst = 0.0;
        for (int r = 0; r < nref; r++) {
            const double T = ref[3 * r], Z = ref[3 * r + 1];
            if (T > 3.0) continue;
            const double e = fabs(sampled(Zs, T - dT) - Z) / Z;
            if (e > worst) worst = e;
        }
        if (j == 0) err0 = worst;
        if (worst < best) {
            best = worst;
            best_dt = dT;
        }
    }
    for (int r = 0; r < nref; r++) {
        const double T = ref[3 * r], Z = ref[3 * r + 1];
        if (T > 3.0) continue;
        report("T = %.2f: measured Z = %.3f; simulated %.3f (%+.1f %%), with the delay %.3f (%+.1f %%)", T, Z,
               sampled(Zs, T), 100 * (sampled(Zs, T) - Z) / Z, sampled(Zs, T - best_dt),
               100 * (sampled(Zs, T - best_dt) - Z) / Z);
    }
    /* the column height, unshifted: within half a reading step of the table (its H are
     * multiples of 1/18, 0.5 in of the 9-in column, so a reading is good to 1/36) */
    double hworst = 0.0, hworst_d = 0.0;
    int nh = 0;
    for (int r = 0; r < ncol; r++) {
        const double tau = col[2 * r], H = col[2 * r + 1], T = sqrt(2.0) * tau;
        if (T > 0.01 * (ns - 2)) continue; /* beyond the run */
        const double Hsim = sampled(Hs, T), Hdel = sampled(Hs, T - best_dt);
        report("tau = %.2f: measured H = %.3f; simulated %.3f (%+.3f), with the front's delay %.3f (%+.3f)",
               tau, H, Hsim, Hsim - H, Hdel, Hdel - H);
        hworst = fmax(hworst, fabs(Hsim - H));
        hworst_d = fmax(hworst_d, fabs(Hdel - H));
        nh++;
    }
    report(
        "column height at the back wall, %d readings: worst |H error| %.3f unshifted, %.3f with the front's "
        "delay (tolerance 1/36 = %.3f, unshifted)",
        nh, hworst, hworst_d, 1.0 / 36.0);
    vu_reported(hworst_d, "-", "column_delayed_max");
    assert_true(vu_check(nh, VU_GE, 10, "-", "column_readings"));
    assert_true(vu_check(hworst, VU_LT, 1.0 / 36.0, "-", "column_unshifted_max"));
    struct sim_diag d;
    sim_diag(&m, &d);
    report("dx = a/%.0f, %ld particles, %ld steps: worst error %.1f %% unshifted; fitted delay dT = %.2f "
           "(%.1f ms at this a), worst error then %.1f %% (tolerance 10 %%); penetrations %ld",
           a / m.dx, d.n_fluid, m.step, 100 * err0, best_dt, 1e3 * best_dt / tscale, 100 * best, pen);
    vu_reported(a / m.dx, "-", "a_over_dx");
    vu_reported(err0, "-", "front_unshifted_max");
    assert_true(vu_check(best, VU_LT, 0.10, "-", "front_delayed_max"));
    assert_true(vu_check(best_dt, VU_LT, 0.5, "-", "front_delay"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "penetrations"));
    assert_true(vu_check(d.balance, VU_EQ, 0, "-", "balance"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dambreak_front_and_column_match_martin_moyce),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
