/* Fuzz the snapshot reader (HDF5, as --render reads a snapshot) through a file: the
 * particles and the user attributes. HDF5 itself is not instrumented, so most of the time
 * goes to its parsing: inputs are capped at FUZZ_H5_MAX bytes. */
#include "fuzz.h"
#include "particles.h"
#include "snapshot.h"

#define FUZZ_H5_MAX (64 * 1024)

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_mpi_init();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > FUZZ_H5_MAX) return 0;
    const char *path = fuzz_file(data, size, "h5");
    if (!path) return 0;
    struct part_store s;
    struct err_msg e = {{0}};
    double t;
    long step;
    part_init(&s, 3);
    (void)snap_read(path, &s, &t, &step, MPI_COMM_SELF, &e);
    part_free(&s);
    struct snap_attrs a;
    snap_attrs_init(&a);
    (void)snap_read_attrs(path, &a, &e);
    return 0;
}
