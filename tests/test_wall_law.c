/* test_wall_law.c - friction velocity from the smooth and rough wall laws (wall_law.h). */
#include "testutil.h"

#include "wall_law.h"

#include <float.h>
#include <math.h>
#include <time.h>

#define KAPPA 0.41
#define B_SMOOTH 5.2
#define NU 1.0e-6

static double rel(double a, double b) { return fabs(a - b) / fabs(b); }

/* Independent y+_c: bisection on y = ln(y)/kappa + B above the minimum at y = 1/kappa. */
static double yplus_c_bisect(double kappa, double B)
{
    double lo = 1.0 / kappa, hi = 1000.0;
    for (int i = 0; i < 200; i++) {
        double m = 0.5 * (lo + hi);
        if (m - log(m) / kappa - B < 0)
            lo = m;
        else
            hi = m;
    }
    return 0.5 * (lo + hi);
}

static void test_yplus_c_is_11_for_041_52(void **state)
{
    struct wall_law w;
    wall_law_init(&w, KAPPA, B_SMOOTH, 0.0, NU);
    double yc = yplus_c_bisect(KAPPA, B_SMOOTH);
    report("y+_c = %.10f (bisection %.10f)", w.yplus_c, yc);
    assert_true(fabs(w.yplus_c - 11.0) <= 0.1);
    assert_true(rel(w.yplus_c, yc) < 1e-10);
    /* The profile is continuous there. */
    assert_true(fabs(wall_law_u_plus(&w, yc) - (log(yc) / KAPPA + B_SMOOTH)) < 1e-9);
    wall_law_free(&w);
}

/* Synthetic (U, y) from a known u_tau and y+ on the profile; u_tau must come back. */
static double worst_recovery(struct wall_law *w, const double *yp, int n)
{
    const double utaus[] = {1e-4, 1e-3, 0.02, 0.3, 3.0};
    double worst = 0;
    for (size_t k = 0; k < sizeof utaus / sizeof utaus[0]; k++)
        for (int i = 0; i < n; i++) {
            double u = utaus[k], y = yp[i] * NU / u, U = u * wall_law_u_plus(w, yp[i]);
            double e = rel(wall_law_u_tau(w, U, y), u);
            if (e > worst) worst = e;
        }
    return worst;
}

static void test_u_tau_recovered_in_viscous_sublayer(void **state)
{
    struct wall_law w;
    wall_law_init(&w, KAPPA, B_SMOOTH, 0.0, NU);
    const double yp[] = {1, 5, 10};
    double e = worst_recovery(&w, yp, 3);
    report("sublayer y+ = 1, 5, 10: worst relative error in u_tau %.2e", e);
    assert_true(e < 1e-8);
    wall_law_free(&w);
}

static void test_u_tau_recovered_in_log_region(void **state)
{
    struct wall_law w;
    wall_law_init(&w, KAPPA, B_SMOOTH, 0.0, NU);
    const double yp[] = {30, 100, 1000, 1e4, 11.5, 1e6};
    double e = worst_recovery(&w, yp, 6);
    report("log region y+ = 11.5, 30, 100, 1e3, 1e4, 1e6: worst relative error in u_tau %.2e", e);
    assert_true(e < 1e-8);
    wall_law_free(&w);
}

/* Sweep U over decades at fixed y. u_tau(U) must be increasing with local slope
 * d ln u_tau / d ln U in (0, 1): 1/2 in the sublayer, kappa U+/(kappa U+ + 1) in the log
 * region (0.82 at y+_c), 1 - O(1/U+) on the fully rough branch. With steps of ~7e-4 in ln U a
 * jump of relative size 1e-3 at a switch would show as a slope above 1. */
static double sweep_max_slope(struct wall_law *w, double y, double U0, double U1, int n, double *min_slope)
{
    double q = pow(U1 / U0, 1.0 / n), U = U0, u = wall_law_u_tau(w, U, y), smax = 0, smin = 1e300;
    for (int i = 0; i < n; i++) {
        double U2 = U * q, u2 = wall_law_u_tau(w, U2, y);
        double slope = log(u2 / u) / log(q);
        if (slope > smax) smax = slope;
        if (slope < smin) smin = slope;
        U = U2;
        u = u2;
    }
    *min_slope = smin;
    return smax;
}

static void test_u_tau_continuous_across_yplus_c(void **state)
{
    struct wall_law w;
    wall_law_init(&w, KAPPA, B_SMOOTH, 0.0, NU);
    double y = 2e-3;
    /* At the switch: Re = U y/nu = y+_c^2. Both sides agree to O(eps). */
    double Uc = w.yplus_c * w.yplus_c * NU / y;
    double lo = wall_law_u_tau(&w, Uc * (1 - 1e-12), y), hi = wall_law_u_tau(&w, Uc * (1 + 1e-12), y);
    report("at y+_c: u_tau below/above differ by %.2e (relative)", rel(hi, lo));
    assert_true(rel(hi, lo) < 1e-10);
    assert_true(rel(lo, w.yplus_c * NU / y) < 1e-10);
    double smin, smax = sweep_max_slope(&w, y, Uc * 1e-3, Uc * 1e3, 20000, &smin);
    report("sweep across y+_c: d ln u_tau / d ln U in [%.6f, %.6f]", smin, smax);
    assert_true(smin > 0.0);
    assert_true(smax <= 1.0);
    wall_law_free(&w);
}

static void test_u_tau_zero_for_zero_speed_and_invalid_input(void **state)
{
    struct wall_law w, r;
    wall_law_init(&w, KAPPA, B_SMOOTH, 0.0, NU);
    wall_law_init(&r, KAPPA, B_SMOOTH, 2e-3, NU);
    struct wall_law *laws[] = {&w, &r};
    for (int k = 0; k < 2; k++) {
        assert_true(wall_law_u_tau(laws[k], 0.0, 0.01) == 0.0);
        assert_true(wall_law_u_tau(laws[k], -1.0, 0.01) == 0.0);
        assert_true(wall_law_u_tau(laws[k], 1.0, 0.0) == 0.0);
        assert_true(wall_law_u_tau(laws[k], 1.0, -0.01) == 0.0);
        assert_true(wall_law_u_tau(laws[k], NAN, 0.01) == 0.0);
        assert_true(wall_law_u_tau(laws[k], 1.0, NAN) == 0.0);
        assert_true(wall_law_u_tau(laws[k], INFINITY, 0.01) == 0.0);
    }
    wall_law_free(&w);
    wall_law_free(&r);
}

/* Huge and tiny inputs: finite, positive, and (where the numbers allow a check) on the law. */
static void test_u_tau_finite_for_extreme_inputs(void **state)
{
    const double Us[] = {1e-300, 1e-30, 1e-8, 1.0, 1e8, 1e30, 1e300, DBL_MAX, 5e-324};
    const double ys[] = {1e-300, 1e-30, 1e-8, 1.0, 1e8, 1e30, 1e300, DBL_MAX, 5e-324};
    const double kss[] = {0.0, 1e-3, 1e-200, 1e200};
    int n = 0, checked = 0;
    double worst = 0;
    for (size_t k = 0; k < sizeof kss / sizeof kss[0]; k++) {
        struct wall_law w;
        wall_law_init(&w, KAPPA, B_SMOOTH, kss[k], NU);
        for (size_t i = 0; i < sizeof Us / sizeof Us[0]; i++)
            for (size_t j = 0; j < sizeof ys / sizeof ys[0]; j++) {
                double u = wall_law_u_tau(&w, Us[i], ys[j]);
                assert_false(isnan(u));
                assert_true(u >= 0.0);
                /* 0 or inf only where the sublayer value sqrt(U nu/y) itself under/overflows. */
                double lsub = 0.5 * (log(Us[i]) + log(NU) - log(ys[j]));
                if (u == 0.0) assert_true(lsub < log(DBL_TRUE_MIN));
                if (isinf(u)) assert_true(lsub > log(DBL_MAX));
                if (u > 0.0 && isfinite(u)) n++;
                /* Smooth wall: U+ = U/u_tau against the profile at y+ = y u_tau/nu. */
                double yp = ys[j] * u / NU, up = Us[i] / u;
                if (kss[k] == 0.0 && isfinite(u) && isfinite(yp) && yp > 1e-3 && isfinite(up)) {
                    double e = rel(up, wall_law_u_plus(&w, yp));
                    if (e > worst) worst = e;
                    checked++;
                }
            }
        wall_law_free(&w);
    }
    report("%d of 324 extreme (U, y, ks) combinations finite and > 0 (the rest under/overflow "
           "legitimately); %d smooth ones on the law to %.1e",
           n, checked, worst);
    assert_true(n > 300);
    assert_true(checked > 20);
    assert_true(worst < 1e-9);
}

/* Blended rough law, direct form: U+ = ln(y/(ks/30 + beta nu/u_tau))/kappa. */
static double rough_U(double u, double y, double ks)
{
    return u * log(y / (ks / 30.0 + exp(-KAPPA * B_SMOOTH) * NU / u)) / KAPPA;
}

static void test_u_tau_recovered_on_fully_rough_wall(void **state)
{
    const double ks = 2e-3; /* coarse asphalt */
    struct wall_law w;
    wall_law_init(&w, KAPPA, B_SMOOTH, ks, NU);
    const double us[] = {0.05, 0.1, 0.3}; /* ks+ = 100, 200, 600 */
    const double ys[] = {2e-3, 5e-3, 1e-2, 3e-2};
    double worst = 0, worst_nik = 0, bound = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            double u = us[i], y = ys[j];
            double e = rel(wall_law_u_tau(&w, rough_U(u, y, ks), y), u);
            if (e > worst) worst = e;
            /* Pure Nikuradse fully rough law U+ = ln(30 y/ks)/kappa: differs from the blend by
             * dU+ = ln(1 + 30 beta/ks+)/kappa, i.e. by about dU+/(U+ + 1/kappa) in u_tau. */
            double Unik = u * log(30.0 * y / ks) / KAPPA;
            double ksp = ks * u / NU, dup = log1p(30.0 * exp(-KAPPA * B_SMOOTH) / ksp) / KAPPA;
            double b = dup / (Unik / u);
            double en = rel(wall_law_u_tau(&w, Unik, y), u);
            if (en > worst_nik) worst_nik = en;
            if (b > bound) bound = b;
            assert_true(fabs(en - b) <= 0.01 * b);
        }
    report("rough ks = 2 mm, ks+ = 100-600: blend recovered to %.2e; Nikuradse U+ = ln(30y/ks)/kappa "
           "recovered to %.2e (viscous part of y0 allows %.2e)",
           worst, worst_nik, bound);
    assert_true(worst < 1e-8);
    assert_true(worst_nik < 0.02);
    wall_law_free(&w);
}

static void test_u_tau_rough_profile_consistent_and_recovered(void **state)
{
    /* Through the profile function (transitional ks+ included): u_tau comes back. */
    const double ks = 1e-3;
    struct wall_law w;
    wall_law_init(&w, KAPPA, B_SMOOTH, ks, NU);
    double worst = 0;
    for (double u = 1e-4; u < 2.0; u *= 1.7)
        for (double y = 1e-5; y < 0.1; y *= 1.9) {
            double yp = y * u / NU, ksp = ks * u / NU;
            double U = u * wall_law_u_plus_rough(&w, yp, ksp);
            double e = rel(wall_law_u_tau(&w, U, y), u);
            if (e > worst) worst = e;
        }
    report("rough ks = 1 mm via u_plus_rough, ks+ 0.1-2000, y 1e-5..0.1 m: worst %.2e", worst);
    assert_true(worst < 1e-8);
    wall_law_free(&w);
}

static void test_u_tau_rough_continuous_and_above_smooth(void **state)
{
    const double ks = 1e-3;
    struct wall_law w, s;
    wall_law_init(&w, KAPPA, B_SMOOTH, ks, NU);
    wall_law_init(&s, KAPPA, B_SMOOTH, 0.0, NU);
    /* y from inside the regularised layer (y < r_min ks/30) to far out. */
    const double ys[] = {1e-5, 5e-5, 1e-4, 1e-3, 1e-2, 5e-2};
    double gmin = 1e300, gmax = 0, below = 0;
    for (int j = 0; j < 6; j++) {
        double smin, smax = sweep_max_slope(&w, ys[j], 1e-9, 1e2, 20000, &smin);
        if (smin < gmin) gmin = smin;
        if (smax > gmax) gmax = smax;
        for (double U = 1e-9; U < 1e2; U *= 1.3) {
            double d = wall_law_u_tau(&s, U, ys[j]) / wall_law_u_tau(&w, U, ys[j]) - 1.0;
            if (d > below) below = d;
        }
    }
    report("rough sweeps U 1e-9..1e2 m/s: d ln u_tau / d ln U in [%.6f, %.6f]; smooth exceeds "
           "rough by at most %.1e",
           gmin, gmax, below);
    assert_true(gmin > 0.0);
    assert_true(gmax <= 1.0 + 1e-6);
    assert_true(below < 1e-12);
    /* ks -> 0 recovers the smooth law. */
    struct wall_law t;
    wall_law_init(&t, KAPPA, B_SMOOTH, 1e-15, NU);
    double worst = 0;
    for (double U = 1e-6; U < 10; U *= 1.5) {
        double e = rel(wall_law_u_tau(&t, U, 0.01), wall_law_u_tau(&s, U, 0.01));
        if (e > worst) worst = e;
    }
    report("ks = 1e-15 m against smooth: %.2e", worst);
    assert_true(worst < 1e-8);
    wall_law_free(&t);
    wall_law_free(&w);
    wall_law_free(&s);
}

/* (1/H) * integral of u_tau ln(y/y0)/kappa from y0 to H, trapezoid rule in ln y. */
static double log_profile_mean(double H, double u, double y0, int n)
{
    double a = log(y0), b = log(H), d = (b - a) / n, sum = 0;
    for (int i = 0; i <= n; i++) {
        double t = a + i * d, y = exp(t), f = u * (t - a) / KAPPA * y;
        sum += (i == 0 || i == n) ? 0.5 * f : f;
    }
    return sum * d / H;
}

static void test_channel_mean_speed_is_depth_average_of_log_profile(void **state)
{
    const double kss[] = {0.0, 2e-3};
    for (int k = 0; k < 2; k++) {
        struct wall_law w;
        wall_law_init(&w, KAPPA, B_SMOOTH, kss[k], NU);
        const double H = 0.05, u = 0.02;
        double y0 = exp(-KAPPA * B_SMOOTH) * NU / u + kss[k] / 30.0; /* where the log law is 0 */
        double closed = wall_law_channel_mean_speed(&w, H, u);
        if (kss[k] == 0.0) /* the formula as usually written */
            assert_true(rel(closed, u * (log(H * u / NU) / KAPPA + B_SMOOTH - 1 / KAPPA)) < 1e-14);
        double num = log_profile_mean(H, u, y0, 200000);
        /* From y0 rather than 0 the integral misses the negative part: + u y0/(kappa H). */
        double tail = u * y0 / (KAPPA * H);
        report("ks = %g: closed %.10f m/s, trapezoid from y0 %.10f, y0 tail %.2e, rest %.2e", kss[k], closed,
               num, tail, fabs(num - closed - tail));
        assert_true(fabs(num - (closed + tail)) < 1e-9 * closed);
        assert_true(tail < 1e-3 * closed);
        wall_law_free(&w);
    }
    struct wall_law w;
    wall_law_init(&w, KAPPA, B_SMOOTH, 0.0, NU);
    assert_true(wall_law_channel_mean_speed(&w, 0.0, 0.02) == 0.0);
    assert_true(wall_law_channel_mean_speed(&w, 0.05, 0.0) == 0.0);
    assert_true(wall_law_channel_mean_speed(&w, 1e-9, 1e-3) == 0.0); /* no log layer */
    wall_law_free(&w);
}

static void test_params_check_rejects_bad_constants(void **state)
{
    struct err_msg e;
    assert_int_equal(wall_law_params_check(KAPPA, B_SMOOTH, 0.0, NU, &e), ISPH_OK);
    assert_int_equal(wall_law_params_check(0.0, B_SMOOTH, 0.0, NU, &e), ISPH_ERR);
    assert_int_equal(wall_law_params_check(KAPPA, 0.2, 0.0, NU, &e), ISPH_ERR);
    assert_non_null(strstr(e.text, "B ="));
    assert_int_equal(wall_law_params_check(KAPPA, B_SMOOTH, -1e-3, NU, &e), ISPH_ERR);
    assert_int_equal(wall_law_params_check(KAPPA, B_SMOOTH, 0.0, 0.0, &e), ISPH_ERR);
    assert_int_equal(wall_law_params_check(KAPPA, NAN, 0.0, NU, &e), ISPH_ERR);
}

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * t.tv_sec + t.tv_nsec;
}

/* Cost per call on realistic near-wall inputs (printed, not asserted). */
static void test_u_tau_cost_per_call(void **state)
{
    enum { N = 1 << 12, REP = 200 };
    static double U[N], Y[N];
    unsigned x = 12345;
    struct {
        const char *what;
        double ks, ulo, uhi;
    } cases[] = {
        {"smooth, log region (U 0.05-2 m/s, y 1-26 mm)", 0.0, 0.05, 2.0},
        {"smooth, sublayer (U 1e-5-1e-4 m/s, y 1-26 mm)", 0.0, 1e-5, 1e-4},
        {"rough ks = 2 mm (U 0.05-2 m/s, y 1-26 mm)", 2e-3, 0.05, 2.0},
    };
    for (int c = 0; c < 3; c++) {
        for (int i = 0; i < N; i++) {
            x = 1664525u * x + 1013904223u;
            double r1 = (x >> 8) / 16777216.0;
            x = 1664525u * x + 1013904223u;
            double r2 = (x >> 8) / 16777216.0;
            U[i] = cases[c].ulo * pow(cases[c].uhi / cases[c].ulo, r1);
            Y[i] = 1e-3 + 0.025 * r2;
        }
        struct wall_law w;
        wall_law_init(&w, KAPPA, B_SMOOTH, cases[c].ks, NU);
        volatile double sink = 0;
        double t0 = now_ns();
        for (int r = 0; r < REP; r++)
            for (int i = 0; i < N; i++) sink += wall_law_u_tau(&w, U[i], Y[i]);
        double ns = (now_ns() - t0) / ((double)N * REP);
        report("wall_law_u_tau %s: %.1f ns per call", cases[c].what, ns);
        assert_false(isnan(sink));
        wall_law_free(&w);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_yplus_c_is_11_for_041_52),
        cmocka_unit_test(test_u_tau_recovered_in_viscous_sublayer),
        cmocka_unit_test(test_u_tau_recovered_in_log_region),
        cmocka_unit_test(test_u_tau_continuous_across_yplus_c),
        cmocka_unit_test(test_u_tau_zero_for_zero_speed_and_invalid_input),
        cmocka_unit_test(test_u_tau_finite_for_extreme_inputs),
        cmocka_unit_test(test_u_tau_recovered_on_fully_rough_wall),
        cmocka_unit_test(test_u_tau_rough_profile_consistent_and_recovered),
        cmocka_unit_test(test_u_tau_rough_continuous_and_above_smooth),
        cmocka_unit_test(test_channel_mean_speed_is_depth_average_of_log_profile),
        cmocka_unit_test(test_params_check_rejects_bad_constants),
        cmocka_unit_test(test_u_tau_cost_per_call),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
