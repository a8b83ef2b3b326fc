#ifndef ISPH_KERNEL_H
#define ISPH_KERNEL_H
/* The SPH kernels, support 2h, normalised to integrate to 1 in 2-D and 3-D.
 * Cubic spline (paper eq. 6, the default): the paper writes W = (1/6)[(2-q)^3 - 4(1-q)^3]
 * (0 <= q < 1), (1/6)(2-q)^3 (1 <= q < 2; the transcription's "0 <= q <= 1" there is a
 * typo), which is (2/3) of the usual M4 shape 1 - 3/2 q^2 + 3/4 q^3; we use the M4 shape
 * with the M4 constants 10/(7 pi) (2-D) and 1/pi (3-D).
 * Wendland C2 (Wendland 1995; the kernel of DualSPHysics): W = sigma (1 - q/2)^4 (2q + 1),
 * sigma = 7/(4 pi) (2-D), 21/(16 pi) (3-D) over h^d; its Fourier transform is positive, so
 * particles at rest do not pair as they do under the B-splines (Dehnen & Aly 2012). */
#include <math.h>

#define KERN_PI 3.14159265358979323846

enum kern_kind { KERN_CUBIC = 0, KERN_WENDLAND = 1 };

struct kern {
    int kind; /* enum kern_kind */
    int dim;
    double h;       /* smoothing length (m) */
    double inv_h;   /* 1/h (1/m) */
    double sw;      /* sigma / h^d: W = sw * shape(q) (1/m^d) */
    double sg;      /* sigma / h^(d+2): (1/r) dW/dr = sg * dshape(q)/q (1/m^(d+2)) */
    double support; /* 2h (m) */
};

static inline void kern_init_kind(struct kern *k, int dim, double h, int kind)
{
    const double sigma = kind == KERN_WENDLAND ? (dim == 2 ? 7.0 / (4.0 * KERN_PI) : 21.0 / (16.0 * KERN_PI))
                                               : (dim == 2 ? 10.0 / (7.0 * KERN_PI) : 1.0 / KERN_PI);
    k->kind = kind;
    k->dim = dim;
    k->h = h;
    k->inv_h = 1.0 / h;
    k->sw = sigma / pow(h, dim);
    k->sg = sigma / pow(h, dim + 2);
    k->support = 2.0 * h;
}

/* The cubic spline (measurements that keep it whatever the run's kernel: probes, the
 * followed pressure's Shepard average). */
static inline void kern_init(struct kern *k, int dim, double h) { kern_init_kind(k, dim, h, KERN_CUBIC); }

/* Wendland C2's W and F at q < 2 (the callers test q >= 2) */
static inline double kern_wendland_w(const struct kern *k, double q)
{
    const double t = 1.0 - 0.5 * q, t2 = t * t;
    return k->sw * t2 * t2 * (2.0 * q + 1.0);
}
static inline double kern_wendland_f(const struct kern *k, double q)
{
    const double t = 1.0 - 0.5 * q;
    return -5.0 * k->sg * t * t * t;
}

/* W(r) (1/m^d). */
static inline double kern_w(const struct kern *k, double r)
{
    const double q = r * k->inv_h;
    if (q >= 2.0) return 0.0;
    if (k->kind == KERN_WENDLAND) return kern_wendland_w(k, q);
    if (q < 1.0) return k->sw * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    const double t = 2.0 - q;
    return k->sw * 0.25 * t * t * t;
}

/* F(r) = (1/r) dW/dr (1/m^(d+2)), finite at r = 0, so that grad_a W_ab = F(r_ab) (r_a - r_b). */
static inline double kern_f(const struct kern *k, double r)
{
    const double q = r * k->inv_h;
    if (q >= 2.0) return 0.0;
    if (k->kind == KERN_WENDLAND) return kern_wendland_f(k, q);
    if (q < 1.0) return k->sg * (-3.0 + 2.25 * q);
    const double t = 2.0 - q;
    return -k->sg * 0.75 * t * t / q;
}

/* kern_f of the cubic spline without branches (the same value, bit for bit), for loops the
 * compiler can vectorise: both pieces are evaluated and one is selected. */
static inline double kern_f_sel(const struct kern *k, double r)
{
    const double q = r * k->inv_h;
    const double t = 2.0 - q;
    const double in = k->sg * (-3.0 + 2.25 * q);
    const double out = -k->sg * 0.75 * t * t / q;
    const double f = q < 1.0 ? in : out;
    return q >= 2.0 ? 0.0 : f;
}

#ifdef __AVX2__
#include <immintrin.h>

/* kern_w of 4 distances, the same operations in the same order (so the same values, bit for
 * bit): both pieces evaluated and one selected (the Wendland kernel: one by one). */
static inline __m256d kern_w4(const struct kern *k, __m256d r)
{
    if (k->kind == KERN_WENDLAND) {
        double v[4];
        _mm256_storeu_pd(v, r);
        for (int i = 0; i < 4; i++) v[i] = kern_w(k, v[i]);
        return _mm256_loadu_pd(v);
    }
    const __m256d q = _mm256_mul_pd(r, _mm256_set1_pd(k->inv_h));
    const __m256d sw = _mm256_set1_pd(k->sw), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
    /* sw (1 - 1.5 q q + 0.75 q q q) */
    const __m256d a = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(1.5), q), q);
    const __m256d b = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(0.75), q), q), q);
    const __m256d in = _mm256_mul_pd(sw, _mm256_add_pd(_mm256_sub_pd(one, a), b));
    /* sw 0.25 t t t */
    const __m256d t = _mm256_sub_pd(two, q);
    const __m256d out =
        _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(sw, _mm256_set1_pd(0.25)), t), t), t);
    const __m256d wv = _mm256_blendv_pd(out, in, _mm256_cmp_pd(q, one, _CMP_LT_OQ));
    return _mm256_blendv_pd(wv, _mm256_setzero_pd(), _mm256_cmp_pd(q, two, _CMP_GE_OQ));
}
#endif /* __AVX2__ */

#endif
