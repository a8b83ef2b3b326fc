/* rsum.c - reproducible global sums (see rsum.h). */
#include "rsum.h"

#include <math.h>
#include <stdint.h>

double rsum(const double *v, size_t n, size_t stride, MPI_Comm comm)
{
    /* largest |term|; a NaN or an infinity makes it +Inf (fmax alone would skip a NaN, which
     * would then reach the conversion to an integer below, undefined behaviour) */
    double mx = 0.0, gmx;
    for (size_t i = 0; i < n; i++) {
        const double a = fabs(v[i * stride]);
        mx = isfinite(a) ? fmax(mx, a) : INFINITY;
    }
    MPI_Allreduce(&mx, &gmx, 1, MPI_DOUBLE, MPI_MAX, comm);
    if (!isfinite(gmx)) return NAN; /* a non-finite term on some rank: the same NaN on every rank */
    if (!(gmx > 0.0)) {
        /* all zero: no order question */
        double loc = 0.0, g;
        for (size_t i = 0; i < n; i++) loc += v[i * stride];
        MPI_Allreduce(&loc, &g, 1, MPI_DOUBLE, MPI_SUM, comm);
        return g;
    }
    /* largest term -> [2^63, 2^64): every term has at most 64 bits before the point */
    const int e = ilogb(gmx) + 1;
    __int128 acc = 0;
    for (size_t i = 0; i < n; i++) acc += (__int128)ldexp(v[i * stride], 64 - e);
    /* 4 signed 32-bit limbs in int64: sums of up to 2^31 ranks cannot overflow them */
    int64_t limb[4], g[4];
    unsigned __int128 u = (unsigned __int128)acc;
    for (int k = 0; k < 3; k++) {
        limb[k] = (int64_t)(uint32_t)(u & 0xffffffffu);
        u >>= 32;
    }
    limb[3] = (int64_t)(int32_t)(uint32_t)(u & 0xffffffffu); /* top limb carries the sign */
    MPI_Allreduce(limb, g, 4, MPI_INT64_T, MPI_SUM, comm);
    __int128 tot = (__int128)g[3];
    for (int k = 2; k >= 0; k--) tot = tot * ((__int128)1 << 32) + g[k];
    return ldexp((double)tot, e - 64);
}
