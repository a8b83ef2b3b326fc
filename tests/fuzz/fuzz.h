#ifndef ISPH_FUZZ_H
#define ISPH_FUZZ_H
/* Shared by the fuzz harnesses of tests/fuzz/ (libFuzzer's entry points, also driven by
 * replay.c without libFuzzer): MPI started once, and the input written to a file for the
 * readers that take a path. */
#include <mpi.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* MPI for the harness's process (a singleton), finalised at exit. */
static void fuzz_mpi_finalize(void) { MPI_Finalize(); }
static inline void fuzz_mpi_init(void)
{
    int on = 0;
    MPI_Initialized(&on);
    if (on) return;
    MPI_Init(NULL, NULL);
    atexit(fuzz_mpi_finalize);
}

/* The input as the file fuzz_PID.EXT in TMPDIR (or /tmp), rewritten for every input;
 * returns its path, NULL if it cannot be written. */
static inline const char *fuzz_file(const uint8_t *data, size_t size, const char *ext)
{
    static char path[512];
    if (!path[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(path, sizeof path, "%s/isph_fuzz_%ld.%s", t && *t ? t : "/tmp", (long)getpid(), ext);
    }
    FILE *f = fopen(path, "wb");
    if (!f) return NULL;
    const int ok = fwrite(data, 1, size, f) == size;
    if (fclose(f) != 0 || !ok) return NULL;
    return path;
}

#endif
