/* Uniform open-channel flow on a slope S (2-D, periodic along x, depth H, wall law on):
 * the depth-averaged velocity within 15 % of the log law's U = u_tau (ln(H u_tau/nu)/kappa
 * + B - 1/kappa), u_tau = sqrt(g H S), at equilibrium: at t = 8 s (3 relaxation times
 * U H/(2 u_tau^2) = 2.6 s after a uniform start at 0.5 m/s), where U must also have stopped
 * changing (|dU/dt|/U below 0.5 %/s over the last 0.5 s). The same run with the wall law
 * off (no-slip images carrying the molecular and eddy viscosity) is reported, because that
 * difference is the reason the wall law exists. */
#include "validate_util.h"

#include "wall_law.h"

/* One run to t (s) with overrides ov; label names its RESULT lines. Returns the mean speed at t. */
static double run_channel(const char *label, const char *const *ov, int nov, double t, double *Ulog,
                          double *drift)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/open_channel.ini", ov, nov);
    vu_setup(&m, &sc);
    const double H = sc.fluid[0].hi[1] - sc.fluid[0].lo[1];
    const double g = sqrt(sc.gravity[0] * sc.gravity[0] + sc.gravity[1] * sc.gravity[1]);
    const double S = sc.gravity[0] / -sc.gravity[1];
    *Ulog = wall_law_channel_mean_speed(&m.law, H, sqrt(g * H * S));
    double U[2] = {0, 0};
    for (int k = 0; k < 2; k++) {
        const double tk = t - 0.5 + 0.5 * k;
        long pen = vu_run_to(&m, tk);
        assert_true(vu_check(pen, VU_EQ, 0, "-", "%s_penetrations_to_t%g", label, tk));
        for (size_t a = 0; a < m.s.n; a++) U[k] += m.s.vel[3 * a];
        U[k] /= (double)m.s.n;
    }
    *drift = (U[1] - U[0]) / 0.5 / U[1]; /* relative rate (1/s) */
    struct sim_diag d;
    sim_diag(&m, &d);
    assert_true(vu_check(d.balance, VU_EQ, 0, "-", "%s_balance", label));
    sim_free(&m);
    return U[1];
}

static void test_open_channel_mean_velocity_follows_the_log_law(void **st)
{
    double Ulog, drift, drift_off, dummy;
    const double U = run_channel("wall_law", NULL, 0, 8.0, &Ulog, &drift);
    const char *off[] = {"wall.mode=no_slip"};
    const double Uoff = run_channel("no_slip", off, 1, 8.0, &dummy, &drift_off);
    report("log law U = %.4f m/s; wall law on: %.4f m/s at t = 8 s (%+.1f %%, drifting %+.2f %%/s; "
           "tolerance 15 %%, 0.5 %%/s)",
           Ulog, U, 100 * (U - Ulog) / Ulog, 100 * drift);
    report("wall law off (no-slip): %.4f m/s (%+.1f %%, drifting %+.2f %%/s)", Uoff,
           100 * (Uoff - Ulog) / Ulog, 100 * drift_off);
    vu_reported(Ulog, "m/s", "log_law_U");
    vu_reported(U, "m/s", "wall_law_U");
    vu_reported(Uoff, "m/s", "no_slip_U");
    vu_reported(drift_off, "1/s", "no_slip_drift");
    assert_true(vu_check(fabs(U - Ulog), VU_LT, 0.15 * Ulog, "m/s", "wall_law_U_error"));
    /* equilibrium: below 0.5 %/s */
    assert_true(vu_check(fabs(drift), VU_LT, 0.005, "1/s", "wall_law_drift"));
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_channel_mean_velocity_follows_the_log_law),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
