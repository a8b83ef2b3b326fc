#ifndef ISPH_RSUM_H
#define ISPH_RSUM_H
/* Reproducible global sums: the same bits whatever the number of ranks and the order of
 * the terms. Floating-point addition is not associative, so a plain MPI_SUM of per-rank
 * partial sums changes in the last bits with the rank count; a run's series.csv would then
 * differ between 1 and 2 ranks although every particle is bit-identical.
 *
 * Each term is rounded once to a fixed-point grid of 2^-64 times the largest |term| (a
 * relative resolution of 5e-20 of the largest term), and the integers are summed exactly
 * (128-bit, reduced as 32-bit limbs), so the result depends only on the set of terms. */
#include <mpi.h>
#include <stddef.h>

/* Sum over all ranks of comm of v[0..n) on each rank, at stride `stride` doubles
 * (collective). A NaN or an infinity among the terms of any rank gives NaN on every rank. */
double rsum(const double *v, size_t n, size_t stride, MPI_Comm comm);

#endif
