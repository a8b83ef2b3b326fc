/* The SPH kernels (cubic spline and Wendland C2): each integrates to 1 and its gradient
 * matches finite differences, in 2-D and 3-D; both vanish beyond 2h; the AVX2 form of W
 * gives the scalar values bit for bit. */
#include <math.h>

#include "kernel.h"
#include "testutil.h"

static const char *kind_name(int kind) { return kind == KERN_WENDLAND ? "Wendland C2" : "cubic spline"; }

/* Midpoint-rule integral of W over the support on a lattice of spacing h/n. */
static double integral(int kind, int dim, double h, int n)
{
    struct kern k;
    kern_init_kind(&k, dim, h, kind);
    const double d = h / n;
    const int m = 2 * n;
    double sum = 0.0;
    for (int i = -m; i < m; i++)
        for (int j = -m; j < m; j++)
            for (int l = (dim == 3 ? -m : 0); l < (dim == 3 ? m : 1); l++) {
                double x = (i + 0.5) * d, y = (j + 0.5) * d, z = dim == 3 ? (l + 0.5) * d : 0.0;
                sum += kern_w(&k, sqrt(x * x + y * y + z * z));
            }
    return sum * pow(d, dim);
}

static void test_kernel_integrates_to_one_2d(void **st)
{
    for (int kind = KERN_CUBIC; kind <= KERN_WENDLAND; kind++) {
        double I = integral(kind, 2, 0.013, 200);
        report("%s: 2-D integral of W = %.8f", kind_name(kind), I);
        /* midpoint rule with 400^2 cells: error O((h/n)^2) ~ 1e-5 */
        assert_true(fabs(I - 1.0) < 1e-4);
    }
}

static void test_kernel_integrates_to_one_3d(void **st)
{
    for (int kind = KERN_CUBIC; kind <= KERN_WENDLAND; kind++) {
        double I = integral(kind, 3, 0.5, 50);
        report("%s: 3-D integral of W = %.8f", kind_name(kind), I);
        assert_true(fabs(I - 1.0) < 1e-3);
    }
}

static void check_gradient(int kind, int dim)
{
    struct kern k;
    const double h = 0.02;
    kern_init_kind(&k, dim, h, kind);
    srand(7);
    double worst = 0.0;
    for (int t = 0; t < 2000; t++) {
        double r = (0.02 + 1.96 * rand() / (double)RAND_MAX) * h;
        /* skip the neighbourhood of q = 1 and 2 where the cubic's second derivative jumps */
        if (fabs(r / h - 1.0) < 1e-3 || r / h > 1.999) continue;
        const double e = 1e-7 * h;
        const double fd = (kern_w(&k, r + e) - kern_w(&k, r - e)) / (2 * e);
        const double an = kern_f(&k, r) * r; /* dW/dr = F r */
        const double scale = k.sg * h;       /* magnitude of dW/dr */
        const double err = fabs(fd - an) / scale;
        if (err > worst) worst = err;
    }
    report("%s, %d-D: max |dW/dr - finite difference| = %.2e of sigma/h^(d+1)", kind_name(kind), dim, worst);
    assert_true(worst < 1e-6);
}

static void test_kernel_gradient_matches_finite_differences_2d(void **st)
{
    check_gradient(KERN_CUBIC, 2);
    check_gradient(KERN_WENDLAND, 2);
}
static void test_kernel_gradient_matches_finite_differences_3d(void **st)
{
    check_gradient(KERN_CUBIC, 3);
    check_gradient(KERN_WENDLAND, 3);
}

static void test_kernel_vanishes_beyond_support(void **st)
{
    struct kern k;
    kern_init(&k, 3, 0.01);
    assert_true(kern_w(&k, 0.02) == 0.0);
    assert_true(kern_f(&k, 0.0200001) == 0.0);
    assert_true(kern_w(&k, 0.0199) > 0.0);
    /* F is finite at r = 0 (-3 sigma/h^(d+2)) */
    assert_true(fabs(kern_f(&k, 0.0) + 3.0 * k.sg) < 1e-9 * k.sg);
    kern_init_kind(&k, 3, 0.01, KERN_WENDLAND);
    assert_true(kern_w(&k, 0.02) == 0.0 && kern_f(&k, 0.0200001) == 0.0);
    assert_true(kern_w(&k, 0.0199) > 0.0);
    /* Wendland: W(0) = sigma/h^d, F(0) = -5 sigma/h^(d+2) */
    assert_true(fabs(kern_w(&k, 0.0) - k.sw) < 1e-12 * k.sw);
    assert_true(fabs(kern_f(&k, 0.0) + 5.0 * k.sg) < 1e-9 * k.sg);
}

static void test_kernel_avx2_w_is_the_scalar_w(void **st)
{
#ifdef __AVX2__
    for (int kind = KERN_CUBIC; kind <= KERN_WENDLAND; kind++) {
        struct kern k;
        kern_init_kind(&k, 3, 0.013, kind);
        for (int i = 0; i < 1000; i += 4) {
            double r[4], w[4];
            for (int j = 0; j < 4; j++) r[j] = (i + j) * 3e-5; /* 0 to 2.3 h */
            _mm256_storeu_pd(w, kern_w4(&k, _mm256_loadu_pd(r)));
            for (int j = 0; j < 4; j++) assert_true(w[j] == kern_w(&k, r[j]));
        }
    }
#else
    report("built without AVX2: kern_w4 not compiled");
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kernel_integrates_to_one_2d),
        cmocka_unit_test(test_kernel_integrates_to_one_3d),
        cmocka_unit_test(test_kernel_gradient_matches_finite_differences_2d),
        cmocka_unit_test(test_kernel_gradient_matches_finite_differences_3d),
        cmocka_unit_test(test_kernel_vanishes_beyond_support),
        cmocka_unit_test(test_kernel_avx2_w_is_the_scalar_w),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
