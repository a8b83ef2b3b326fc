/* Fuzz the STL reader (binary and ASCII) through a file, as a scene's [stl.NAME] reads it,
 * then the closed-mesh check and the inside test on what it accepts. */
#include "fuzz.h"
#include "stl.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_mpi_init();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, "stl");
    if (!path) return 0;
    const double offset[3] = {0, 0, 0}, x[3] = {0.1, 0.2, 0.3};
    struct stl_mesh m;
    struct err_msg e = {{0}};
    if (stl_read(path, 1e-3, offset, &m, &e) == ISPH_OK) {
        (void)stl_check(&m, 1, "fuzz", &e);
        (void)stl_inside(&m, x);
        stl_free(&m);
    }
    return 0;
}
