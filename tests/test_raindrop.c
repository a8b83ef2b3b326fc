/* test_raindrop.c - terminal velocity of raindrops (raindrop.h) against Gunn & Kinzer (1949). */
#include "testutil.h"

#include "raindrop.h"

#include <math.h>

#define CSV TEST_DATA_DIR "/gunn_kinzer_1949_terminal_velocity.csv"
#define MAXROWS 64

struct gk_rows {
    int n;
    double d_mm[MAXROWS], vt_cm_s[MAXROWS], vt_m_s[MAXROWS], atlas[MAXROWS];
};

/* Read the CSV: '#' comment lines, one header line, then D_mm,vt_cm_s,vt_m_s,vt_atlas1973_m_s. */
static void read_csv(struct gk_rows *r)
{
    FILE *f = fopen(CSV, "r");
    assert_non_null(f);
    char line[512];
    int header = 0;
    r->n = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == '\n') continue;
        if (!header) {
            assert_non_null(strstr(line, "D_mm,vt_cm_s,vt_m_s"));
            header = 1;
            continue;
        }
        assert_true(r->n < MAXROWS);
        int k = r->n;
        assert_int_equal(
            sscanf(line, "%lf,%lf,%lf,%lf", &r->d_mm[k], &r->vt_cm_s[k], &r->vt_m_s[k], &r->atlas[k]), 4);
        r->n++;
    }
    fclose(f);
}

static void test_static_table_equals_csv(void **state)
{
    struct gk_rows r;
    read_csv(&r);
    assert_int_equal(r.n, (int)raindrop_table_size());
    for (int i = 0; i < r.n; i++) {
        assert_true(raindrop_table_d_mm(i) == r.d_mm[i]);
        assert_true(raindrop_table_vt_m_s(i) == r.vt_m_s[i]);
        assert_true(fabs(r.vt_cm_s[i] / 100.0 - r.vt_m_s[i]) < 1e-12); /* the CSV agrees with itself */
    }
    assert_true(isnan(raindrop_table_d_mm(r.n)));
    report("%d rows of Gunn & Kinzer Table 2 compiled in, identical to %s", r.n, CSV);
}

static void test_table_points_reproduced(void **state)
{
    double worst = 0;
    for (size_t i = 0; i < raindrop_table_size(); i++) {
        double v = raindrop_terminal_velocity(raindrop_table_d_mm(i) * 1e-3);
        double e = fabs(v - raindrop_table_vt_m_s(i)) / raindrop_table_vt_m_s(i);
        if (e > worst) worst = e;
    }
    report("table points reproduced to %.1e relative (D given in m, so mm -> m -> mm rounds)", worst);
    assert_true(worst < 1e-14);
}

static void test_two_mm_drop_falls_at_649(void **state)
{
    double v = raindrop_terminal_velocity(2e-3);
    report("D = 2 mm: %.15f m/s", v);
    assert_true(fabs(v - 6.49) < 1e-12);
}

static void test_between_points_monotone_and_between_neighbours(void **state)
{
    size_t n = raindrop_table_size();
    double prev = 0;
    int samples = 0;
    for (size_t i = 0; i + 1 < n; i++) {
        double d0 = raindrop_table_d_mm(i), d1 = raindrop_table_d_mm(i + 1);
        double v0 = raindrop_table_vt_m_s(i), v1 = raindrop_table_vt_m_s(i + 1);
        for (int k = 0; k <= 100; k++) {
            double v = raindrop_terminal_velocity((d0 + (d1 - d0) * k / 100.0) * 1e-3);
            assert_true(v >= v0 * (1 - 1e-14) && v <= v1 * (1 + 1e-14));
            assert_true(v >= prev * (1 - 1e-14));
            prev = v;
            samples++;
        }
    }
    report("%d samples: non-decreasing in D and within each pair of neighbours", samples);
}

static void test_clamped_outside_table_and_zero_for_no_drop(void **state)
{
    size_t n = raindrop_table_size();
    double vlo = raindrop_table_vt_m_s(0), vhi = raindrop_table_vt_m_s(n - 1);
    assert_true(raindrop_terminal_velocity(1e-6) == vlo);
    assert_true(raindrop_terminal_velocity(RAINDROP_D_MIN) == vlo);
    assert_true(raindrop_terminal_velocity(RAINDROP_D_MAX) == vhi);
    assert_true(raindrop_terminal_velocity(1e-2) == vhi);
    assert_true(raindrop_terminal_velocity(INFINITY) == vhi);
    assert_true(raindrop_terminal_velocity(0.0) == 0.0);
    assert_true(raindrop_terminal_velocity(-1e-3) == 0.0);
    assert_true(raindrop_terminal_velocity(NAN) == 0.0);
    assert_true(RAINDROP_D_MIN == raindrop_table_d_mm(0) * 1e-3);
    assert_true(fabs(RAINDROP_D_MAX - raindrop_table_d_mm(n - 1) * 1e-3) < 1e-18);
}

/* Information only: the sea-level fit of Atlas, Srivastava & Sekhon (1973) given in the CSV. */
static void test_interpolant_near_atlas_fit(void **state)
{
    double worst = 0, at = 0;
    for (double dmm = 0.5; dmm <= 5.8; dmm += 0.01) {
        double fit = 9.65 - 10.3 * exp(-0.6 * dmm);
        double e = fabs(raindrop_terminal_velocity(dmm * 1e-3) - fit);
        if (e > worst) {
            worst = e;
            at = dmm;
        }
    }
    report("Atlas et al. (1973) fit differs from the interpolated table by at most %.3f m/s "
           "(D = %.2f mm) on 0.5-5.8 mm",
           worst, at);
    assert_true(worst < 0.2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_table_equals_csv),
        cmocka_unit_test(test_table_points_reproduced),
        cmocka_unit_test(test_two_mm_drop_falls_at_649),
        cmocka_unit_test(test_between_points_monotone_and_between_neighbours),
        cmocka_unit_test(test_clamped_outside_table_and_zero_for_no_drop),
        cmocka_unit_test(test_interpolant_near_atlas_fit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
