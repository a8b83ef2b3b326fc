#ifndef ISPH_VALIDATE_UTIL_H
#define ISPH_VALIDATE_UTIL_H
/* Shared by the physics validations (tests/validate_util.c, linked into each): their main,
 * loading and running a scene, reading reference CSVs, and the machine-readable results. */
#include <math.h>
#include <mpi.h>

#include "scene.h"
#include "sim.h"
#include "testutil.h"

/* The whole main of a validation: MPI_Init; the overrides of INLETSPH_P="section.key=value;..."
 * (studies run another resolution or rule through it; vu_load adds them after the test's
 * own); the program's name for the RESULT lines (argv[0] without its folder); the CMocka
 * group, which prints the pass/fail summary; MPI_Finalize. Returns the exit code: the number
 * of failed tests. */
int vu_main(int argc, char **argv, const struct CMUnitTest *tests, size_t ntests);

/* Load a scene file with overrides (then INLETSPH_P's); fails the test with the parser's
 * message. */
void vu_load(struct scene *sc, const char *path, const char *const *ov, int nov);

/* sim_setup on MPI_COMM_WORLD; fails the test with its message. */
void vu_setup(struct sim *m, const struct scene *sc);

/* Step until time t (s); fails the test if the run goes unstable. Returns penetrations seen. */
long vu_run_to(struct sim *m, double t);

/* Read numeric CSV columns (lines starting with '#' skipped, header skipped). Selects
 * rows whose first field equals `key` when key != NULL (then columns count after it).
 * Returns rows read into out[row * ncol + c]; fails the test if the file cannot be opened. */
int vu_read_csv(const char *path, const char *key, int ncol, double *out, int maxrow);

/* Machine-readable results. vu_check prints, on rank 0, one line
 *     RESULT <validation> <quantity> <value> band=<band> unit=<unit> pass=<0|1>
 * (scripts/validation_report.py collects them into docs/validation.md) and returns pass, for
 * assert_true. It compares value with limit exactly as the test asserts it: VU_LT is
 * value < limit (band "<limit"), VU_LE <=, VU_GT >, VU_GE >=, VU_EQ == (band "=limit");
 * VU_REPORT is a quantity the test only reports (band=report, pass=1; vu_reported). The
 * quantity's name is printf's fmt with its arguments; it and unit carry no spaces (unit "-":
 * a ratio or a count). */
enum vu_op { VU_LT, VU_LE, VU_GT, VU_GE, VU_EQ, VU_REPORT };
int vu_check(double value, enum vu_op op, double limit, const char *unit, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
#define vu_reported(value, unit, ...) ((void)vu_check(value, VU_REPORT, 0.0, unit, __VA_ARGS__))

#endif
