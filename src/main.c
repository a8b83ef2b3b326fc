/* main.c - the inletsph command line. */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "run.h"
#include "scene.h"
#include "version.h"

#define MAX_OVERRIDES 256

static void usage(FILE *f)
{
    fprintf(f,
            "usage: inletsph [options] SCENE.ini\n"
            "       mpirun -n N inletsph [options] SCENE.ini\n"
            "Storm water over streets and through drain inlets, by SPH (WCSPH + Smagorinsky +\n"
            "log-law wall function, Nakayama, Tan & Tan).\n\n"
            "options:\n"
            "  -h, --help              this text\n"
            "  -V, --version           version and build\n"
            "  --check                 parse and build the scene, print particle and\n"
            "                          boundary-point counts and the memory estimate, run nothing\n"
            "  -o DIR                  output folder (default out/<scene name>)\n"
            "  -P section.key=value    override a scene key (objects: kind.NAME.key=value);\n"
            "                          may be repeated\n"
            "  -q, --quiet             no progress line\n"
            "  --restart FILE          continue from a checkpoint (DIR/checkpoint.h5), same scene;\n"
            "                          SIGTERM or SIGUSR1 writes one and stops cleanly\n"
            "  --render SNAP.h5        run nothing: draw the scene's [render] cameras from a saved\n"
            "                          snapshot (repeatable: one frame each, in order) into -o DIR\n"
            "                          (default: SNAP's folder/render)\n\n"
            "exit status: 0 done, 1 bad input, 2 the run went unstable, 3 internal error\n"
            "The scene keys are documented in README.md (Scene reference).\n");
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    struct run_opts o = {0};
    const char *overrides[MAX_OVERRIDES];
    int nover = 0;
    const char *file = NULL;
    const char *snaps[MAX_OVERRIDES];
    int nsnap = 0;
    int rc = RUN_EXIT_OK, done = 0;
    for (int i = 1; i < argc && !done; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            if (rank == 0) usage(stdout);
            done = 1;
        } else if (!strcmp(a, "-V") || !strcmp(a, "--version")) {
            if (rank == 0) printf("inletsph %s (%s)\n", ISPH_VERSION, ISPH_BUILD);
            done = 1;
        } else if (!strcmp(a, "--write-reference") && i + 1 < argc) {
            /* maintainers: regenerate docs/scene_reference.md from the key table */
            struct err_msg e = {{0}};
            if (rank == 0 && scene_write_reference(argv[++i], &e) != ISPH_OK) {
                fprintf(stderr, "inletsph: %s\n", e.text);
                rc = RUN_EXIT_INPUT;
            }
            done = 1;
        } else if (!strcmp(a, "--check")) {
            o.check = 1;
        } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) {
            o.quiet = 1;
        } else if (!strcmp(a, "--restart")) {
            if (i + 1 >= argc) {
                if (rank == 0) fprintf(stderr, "inletsph: --restart needs a checkpoint file\n");
                rc = RUN_EXIT_INPUT;
                done = 1;
            } else {
                o.restart = argv[++i];
            }
        } else if (!strcmp(a, "--render")) {
            if (i + 1 >= argc) {
                if (rank == 0) fprintf(stderr, "inletsph: --render needs a snapshot file\n");
                rc = RUN_EXIT_INPUT;
                done = 1;
            } else if (nsnap >= MAX_OVERRIDES) {
                if (rank == 0) fprintf(stderr, "inletsph: more than %d --render snapshots\n", MAX_OVERRIDES);
                rc = RUN_EXIT_INPUT;
                done = 1;
            } else {
                snaps[nsnap++] = argv[++i];
            }
        } else if (!strcmp(a, "-o") || !strcmp(a, "-P")) {
            if (i + 1 >= argc) {
                if (rank == 0) fprintf(stderr, "inletsph: %s needs an argument (see --help)\n", a);
                rc = RUN_EXIT_INPUT;
                done = 1;
            } else if (a[1] == 'o') {
                o.outdir = argv[++i];
            } else if (nover >= MAX_OVERRIDES) {
                if (rank == 0) fprintf(stderr, "inletsph: more than %d -P overrides\n", MAX_OVERRIDES);
                rc = RUN_EXIT_INPUT;
                done = 1;
            } else {
                overrides[nover++] = argv[++i];
            }
        } else if (a[0] == '-' && a[1] != '\0') {
            if (rank == 0) fprintf(stderr, "inletsph: unknown option '%s' (see --help)\n", a);
            rc = RUN_EXIT_INPUT;
            done = 1;
        } else if (file) {
            if (rank == 0) fprintf(stderr, "inletsph: one scene file only ('%s' and '%s')\n", file, a);
            rc = RUN_EXIT_INPUT;
            done = 1;
        } else {
            file = a;
        }
    }
    if (!done) {
        if (!file) {
            if (rank == 0) {
                fprintf(stderr, "inletsph: no scene file given\n");
                usage(stderr);
            }
            rc = RUN_EXIT_INPUT;
        } else {
            static struct scene sc;
            struct err_msg e = {{0}};
            if (scene_load(&sc, file, overrides, nover, &e) != ISPH_OK) {
                if (rank == 0) fprintf(stderr, "inletsph: %s\n", e.text);
                rc = RUN_EXIT_INPUT;
            } else if (nsnap) {
                rc = run_render_snapshots(&sc, snaps, nsnap, &o, MPI_COMM_WORLD);
            } else {
                rc = run_scene(&sc, &o, MPI_COMM_WORLD);
            }
        }
    }
    MPI_Finalize();
    return rc;
}
