#ifndef ISPH_RUN_H
#define ISPH_RUN_H
/* A whole run: output folder, resolved parameters, CSV time series, HDF5 snapshots
 * with their XDMF index, checkpoints (periodic, final, and on SIGTERM/SIGUSR1/SIGUSR2, which
 * SLURM sends before a time limit or mpirun forwards), restarts of the same scene, the
 * progress line, and the stop on instability. */
#include <mpi.h>

#include "errors.h"
#include "scene.h"

#define RUN_EXIT_OK 0
#define RUN_EXIT_INPUT 1    /* bad command line, scene or output folder */
#define RUN_EXIT_UNSTABLE 2 /* the run went unstable; a final snapshot was written */

struct run_opts {
    const char *outdir;  /* output folder; NULL = out/<scene name> */
    int check;           /* 1: build the scene, print counts and memory, run nothing */
    int quiet;           /* 1: no progress line */
    const char *restart; /* checkpoint to continue from, or NULL */
};

/* Draw frames of sc's [render] settings from nsnap saved snapshots (collective), in the
 * given order, into o->outdir or <folder of the first snapshot>/render, as CAM_NNNNNN.png
 * numbered from 0. Returns RUN_EXIT_OK or RUN_EXIT_INPUT (message on rank 0). */
int run_render_snapshots(const struct scene *sc, const char *const *snaps, int nsnap,
                         const struct run_opts *o, MPI_Comm comm);

/* Run sc on comm; returns one of RUN_EXIT_* (identical on every rank); messages on rank 0. */
int run_scene(const struct scene *sc, const struct run_opts *o, MPI_Comm comm);

#endif
