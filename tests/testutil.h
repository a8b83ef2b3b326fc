#ifndef ISPH_TESTUTIL_H
#define ISPH_TESTUTIL_H
/* Shared by the tests: CMocka headers in the order it needs, and small helpers. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
/* clang-format off */
#include <cmocka.h>
/* clang-format on */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

/* Directory of the test data, relative to the repository root (tests run from there). */
#define TEST_DATA_DIR "tests/data"

/* Print a measured error against a reference so that a reader sees how close it is. */
#define report(...)                                                                            \
    do {                                                                                       \
        printf("    [measure] ");                                                              \
        printf(__VA_ARGS__);                                                                   \
        printf("\n");                                                                          \
        fflush(stdout);                                                                        \
    } while (0)

/* Deterministic uniform numbers in [0, 1) (xorshift64*), state kept by the caller. */
static inline double tu_urand(uint64_t *st)
{
    *st ^= *st >> 12;
    *st ^= *st << 25;
    *st ^= *st >> 27;
    return (double)((*st * 2685821657736338717ull) >> 11) * 0x1.0p-53;
}

/* Run a shell command with stderr joined to stdout; its output (truncated to n - 1 bytes)
 * into out. Returns the exit status, or -1 if a signal ended it. */
static inline int tu_run(const char *cmd, char *out, size_t n)
{
    char full[1400];
    snprintf(full, sizeof full, "%s 2>&1", cmd);
    FILE *p = popen(full, "r");
    assert_non_null(p);
    size_t k = fread(out, 1, n - 1, p);
    out[k] = '\0';
    int st = pclose(p);
    if (WIFSIGNALED(st)) return -1;
    return WEXITSTATUS(st);
}

#endif
