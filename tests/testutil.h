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
#define report(...)               \
    do {                          \
        printf("    [measure] "); \
        printf(__VA_ARGS__);      \
        printf("\n");             \
        fflush(stdout);           \
    } while (0)

/* Deterministic uniform numbers in [0, 1) (xorshift64*), state kept by the caller. */
static inline double tu_urand(uint64_t *st)
{
    *st ^= *st >> 12;
    *st ^= *st << 25;
    *st ^= *st >> 27;
    return (double)((*st * 2685821657736338717ull) >> 11) * 0x1.0p-53;
}

/* A scratch folder of this test process (TMPDIR or /tmp, isph_test_XXXXXX), made on first
 * use and removed at exit (kept if ISPH_KEEP_TMP is set). Shell commands run by tu_run see
 * it as $ISPH_TMP. Why: fixed names in /tmp let a test pass on a stale file of an earlier
 * run and let two suites run at once overwrite each other. */
static char tu_tmp_dir[256];
static void tu_tmp_cleanup(void)
{
    if (!tu_tmp_dir[0] || getenv("ISPH_KEEP_TMP")) return;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tu_tmp_dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", tu_tmp_dir);
}
static inline const char *tu_tmpdir(void)
{
    if (!tu_tmp_dir[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(tu_tmp_dir, sizeof tu_tmp_dir, "%s/isph_test_XXXXXX", base && *base ? base : "/tmp");
        if (!mkdtemp(tu_tmp_dir)) {
            perror(tu_tmp_dir);
            exit(2);
        }
        setenv("ISPH_TMP", tu_tmp_dir, 1);
        atexit(tu_tmp_cleanup);
    }
    return tu_tmp_dir;
}

/* The path of `name` in the scratch folder; 8 rotating buffers, so that a call may take a
 * few such paths at once. */
static inline const char *tu_tmp(const char *name)
{
    static char buf[8][512];
    static int k;
    char *b = buf[k++ & 7];
    snprintf(b, sizeof buf[0], "%s/%s", tu_tmpdir(), name);
    return b;
}

/* Run a shell command with stderr joined to stdout; its output (truncated to n - 1 bytes)
 * into out. Returns the exit status, or -1 if a signal ended it. */
static inline int tu_run(const char *cmd, char *out, size_t n)
{
    char full[1400];
    tu_tmpdir(); /* $ISPH_TMP */
    const int w = snprintf(full, sizeof full, "%s 2>&1", cmd);
    assert_true(w > 0 && (size_t)w < sizeof full); /* a cut command would run something else */
    FILE *p = popen(full, "r");
    assert_non_null(p);
    size_t k = fread(out, 1, n - 1, p);
    out[k] = '\0';
    int st = pclose(p);
    if (WIFSIGNALED(st)) return -1;
    return WEXITSTATUS(st);
}

/* tu_run of cmd, failing the test with the command, its status and its output unless the
 * status is want; out (n bytes) gets the output, or NULL when the caller does not read it. */
static inline void tu_sh(const char *cmd, int want, char *out, size_t n)
{
    char local[8192];
    if (!out) out = local, n = sizeof local;
    const int rc = tu_run(cmd, out, n);
    if (rc != want) {
        printf("    $ %s\n    -> %d (expected %d)\n%s\n", cmd, rc, want, out);
        fail_msg("exit status %d, expected %d", rc, want);
    }
}

#endif
