/* Uniform open-channel flow on a slope S (2-D, periodic along x, depth H, wall law on),
 * started at the log law's depth-averaged velocity U_log = u_tau (ln(H u_tau/nu)/kappa + B
 * - 1/kappa), u_tau = sqrt(g H S), must stay there: at t = 4 s the mean velocity within
 * 15 % of U_log and no longer changing, |dU/dt|/U below 0.5 %/s (the least-squares slope of
 * U sampled every 0.1 s over the last second). The drift bound is the sharper test: a flow
 * whose own equilibrium U_eq lay elsewhere relaxes toward it over tau = U H / (2 u_tau^2) =
 * 2.7 s, drifting at |U_eq - U_log| / U / tau e^(-t/tau), 0.1/s x |U_eq - U_log| / U at
 * 3-4 s: the bound holds only for U_eq within about 5 % of U_log. (The uniform start's
 * near-wall shear dips U by 1 % in its first 0.5 s; U is back within 0.2 % of U_log by 2 s.)
 * The channel is 2 cm long (20 dx, 7.7 h: the flow is uniform along x, so the length only
 * sets how many particles average U; from a start at 0.5 m/s it reaches the 5 cm channel's
 * U at 8 s to 1e-4 m/s).
 * The control: the same start with the wall law off (no-slip images carrying the molecular
 * and eddy viscosity) must fall below half of U_log by 4 s, because that difference is the
 * reason the wall law exists (at 8 s it is 72 % below). */
#include "validate_util.h"

#include "wall_law.h"

#define CH_T 4.0    /* s: the time of the check */
#define CH_NSAMP 11 /* samples of U over the last second, 0.1 s apart */

/* U_log of the scene's channel (m/s), from its slope, depth and wall-law constants. */
static double channel_log_law(const struct scene *sc)
{
    struct wall_law law;
    wall_law_init(&law, sc->kappa, sc->log_b, sc->ks, sc->nu);
    const double H = sc->fluid[0].hi[1] - sc->fluid[0].lo[1];
    const double g = sqrt(sc->gravity[0] * sc->gravity[0] + sc->gravity[1] * sc->gravity[1]);
    const double S = sc->gravity[0] / -sc->gravity[1];
    const double U = wall_law_channel_mean_speed(&law, H, sqrt(g * H * S));
    wall_law_free(&law);
    return U;
}

/* One run to CH_T with wall mode `mode`, started at U_log; label names its RESULT lines.
 * Returns the mean speed at CH_T and its relative rate of change over the last second. */
static double run_channel(const char *label, const char *mode, double *Ulog, double *drift)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/open_channel.ini", NULL, 0);
    *Ulog = channel_log_law(&sc);
    char u0[64], wm[64];
    snprintf(u0, sizeof u0, "fluid.water.velocity=%.9g,0", *Ulog);
    snprintf(wm, sizeof wm, "wall.mode=%s", mode);
    const char *ov[] = {"domain.hi=0.02,0.03", "fluid.water.hi=0.02,0.01", u0, wm};
    vu_load(&sc, "tests/scenes/open_channel.ini", ov, 4);
    vu_setup(&m, &sc);
    double t[CH_NSAMP], U[CH_NSAMP];
    long pen = 0;
    for (int k = 0; k < CH_NSAMP; k++) {
        t[k] = CH_T - 1.0 + 0.1 * k;
        pen += vu_run_to(&m, t[k]);
        U[k] = 0.0;
        for (size_t a = 0; a < m.s.n; a++) U[k] += m.s.vel[3 * a];
        U[k] /= (double)m.s.n;
    }
    assert_true(vu_check(pen, VU_EQ, 0, "-", "%s_penetrations_to_t%g", label, CH_T));
    double tm = 0.0, um = 0.0, stt = 0.0, stu = 0.0;
    for (int k = 0; k < CH_NSAMP; k++) tm += t[k] / CH_NSAMP, um += U[k] / CH_NSAMP;
    for (int k = 0; k < CH_NSAMP; k++) stt += (t[k] - tm) * (t[k] - tm), stu += (t[k] - tm) * (U[k] - um);
    *drift = stu / stt / U[CH_NSAMP - 1]; /* relative rate (1/s) */
    struct sim_diag d;
    sim_diag(&m, &d);
    assert_true(vu_check(d.balance, VU_EQ, 0, "-", "%s_balance", label));
    sim_free(&m);
    return U[CH_NSAMP - 1];
}

static void test_open_channel_mean_velocity_follows_the_log_law(void **st)
{
    double Ulog, drift, drift_off;
    const double U = run_channel("wall_law", "wall_law", &Ulog, &drift);
    const double Uoff = run_channel("no_slip", "no_slip", &Ulog, &drift_off);
    report("log law U = %.4f m/s (the start); wall law on: %.4f m/s at t = %g s (%+.1f %%, drifting %+.2f %%/s; "
           "tolerance 15 %%, 0.5 %%/s)",
           Ulog, U, CH_T, 100 * (U - Ulog) / Ulog, 100 * drift);
    report("wall law off (no-slip): %.4f m/s (%+.1f %%, drifting %+.2f %%/s; must be below half of U_log)", Uoff,
           100 * (Uoff - Ulog) / Ulog, 100 * drift_off);
    vu_reported(Ulog, "m/s", "log_law_U");
    vu_reported(U, "m/s", "wall_law_U");
    vu_reported(drift_off, "1/s", "no_slip_drift");
    assert_true(vu_check(fabs(U - Ulog), VU_LT, 0.15 * Ulog, "m/s", "wall_law_U_error"));
    assert_true(vu_check(fabs(drift), VU_LT, 0.005, "1/s", "wall_law_drift"));
    assert_true(vu_check(Uoff, VU_LT, 0.5 * Ulog, "m/s", "no_slip_U"));
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_channel_mean_velocity_follows_the_log_law),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
