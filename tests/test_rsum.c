/* test_rsum.c - reproducible global sums on one rank: the same bits in any order of the
 * terms, exact for terms on the fixed-point grid, and a NaN for any non-finite term. */
#include <math.h>
#include <mpi.h>

#include "rsum.h"
#include "testutil.h"

static uint64_t bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

/* 1000 terms of mixed sign and magnitude, summed forwards, backwards and shuffled: the
 * same bits each time (a plain loop differs in the last bits between these orders). */
static void test_rsum_same_bits_in_any_order(void **state)
{
    (void)state;
    enum { N = 1000 };
    double v[N], r[N];
    uint64_t st = 12345;
    for (int i = 0; i < N; i++) v[i] = (tu_urand(&st) - 0.5) * pow(10.0, (double)(i % 7) - 3);
    for (int i = 0; i < N; i++) r[i] = v[N - 1 - i];
    const double a = rsum(v, N, 1, MPI_COMM_WORLD), b = rsum(r, N, 1, MPI_COMM_WORLD);
    for (int i = N - 1; i > 0; i--) { /* Fisher-Yates */
        int j = (int)(tu_urand(&st) * (i + 1));
        double t = r[i];
        r[i] = r[j];
        r[j] = t;
    }
    const double c = rsum(r, N, 1, MPI_COMM_WORLD);
    assert_true(bits(a) == bits(b) && bits(a) == bits(c));
    double plain = 0;
    for (int i = 0; i < N; i++) plain += v[i];
    report("1000 terms: rsum %.17g, plain loop %.17g (differs by %.3g)", a, plain, a - plain);
    assert_true(fabs(a - plain) < 1e-12 * fabs(plain) + 1e-15);
}

/* Every second entry (stride 2), and integers summed exactly. */
static void test_rsum_stride_and_exact_integers(void **state)
{
    (void)state;
    const double v[8] = {1, 100, 2, 200, 3, 300, -4, 400};
    assert_true(rsum(v, 4, 2, MPI_COMM_WORLD) == 2.0);
    assert_true(rsum(v + 1, 4, 2, MPI_COMM_WORLD) == 1000.0);
    const double z[3] = {0, 0, 0};
    assert_true(rsum(z, 3, 1, MPI_COMM_WORLD) == 0.0);
    assert_true(rsum(z, 0, 1, MPI_COMM_WORLD) == 0.0);
}

/* A NaN or an infinity anywhere gives NaN, the same bits wherever it stands and whatever
 * the other terms: a NaN is not skipped as the largest term's search would skip it, and
 * no non-finite value is converted to an integer. */
static void test_rsum_non_finite_term_gives_nan(void **state)
{
    (void)state;
    const double bad[3] = {NAN, INFINITY, -INFINITY};
    for (int b = 0; b < 3; b++)
        for (int at = 0; at < 3; at++) {
            double v[3] = {1.5, -2.25, 1e300};
            v[at] = bad[b];
            const double s = rsum(v, 3, 1, MPI_COMM_WORLD);
            if (!isnan(s)) fail_msg("term %d = %g: sum %.17g, expected NaN", at, bad[b], s);
            assert_true(bits(s) == bits(NAN));
        }
    const double only[1] = {NAN};
    assert_true(isnan(rsum(only, 1, 1, MPI_COMM_WORLD)));
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rsum_same_bits_in_any_order),
        cmocka_unit_test(test_rsum_stride_and_exact_integers),
        cmocka_unit_test(test_rsum_non_finite_term_gives_nan),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
