/* Fuzz the checkpoint reader (ckpt_read, as --restart reads one) through a file, into the
 * simulation of a small scene set up once (tests/fuzz/ckpt_scene.ini); a checkpoint it
 * accepts replaces the particles, as on a restart. Inputs capped as for snapshots. */
#include "checkpoint.h"
#include "fuzz.h"
#include "scene.h"
#include "sim.h"

#define FUZZ_H5_MAX (64 * 1024)

static struct scene sc;
static struct sim m;
static int ready;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_mpi_init();
    struct err_msg e = {{0}};
    if (scene_load(&sc, "tests/fuzz/ckpt_scene.ini", NULL, 0, &e) != ISPH_OK ||
        sim_setup(&m, &sc, MPI_COMM_SELF, &e) != ISPH_OK) {
        fprintf(stderr, "fuzz_checkpoint: %s (run from the repository root)\n", e.text);
        exit(1);
    }
    ready = 1;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!ready || size > FUZZ_H5_MAX) return 0;
    const char *path = fuzz_file(data, size, "h5");
    if (!path) return 0;
    struct err_msg e = {{0}};
    (void)ckpt_read(&m, NULL, path, &e); /* the scene compared with the harness's own */
    return 0;
}
