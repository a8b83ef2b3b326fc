#ifndef ISPH_CHECKPOINT_H
#define ISPH_CHECKPOINT_H
/* Checkpoints of a run: the particles and the run state (time, step, source counters, the
 * rain generators' positions, the replay state of faces replaying interface files) that a
 * step reads and cannot rebuild from the positions, the scene they belong to and the state
 * of the series' last row. The file format is described in src/checkpoint.c. */
#include <mpi.h>

#include "errors.h"
#include "scene.h"

struct sim;

/* What the run around the steps (run.c) keeps in a checkpoint besides the simulation: the
 * scene it runs, so that a checkpoint of another scene is refused, and the state at the
 * last row of series.csv, from which the first row after a restart measures its flows. */
struct ckpt_run {
    const char *scene;           /* the run's scene as ckpt_scene_text gives it */
    double row_time;             /* time of the last row (s) */
    double row_inflow, row_rain; /* inflow and rain volume up to that row (m^3; 2-D: m^2) */
    double *row_gauge;           /* volume through every gauge up to that row (the caller's
                                   * array of sc->ngauge values) */
};

/* The scene as a checkpoint stores and compares it (collective): scene_write_resolved's
 * keys as "section.key = value" lines, comments dropped, without the keys a restart may
 * change (time.t_end, output.*, render.*, scene.name). A new string, the same on every
 * rank; NULL with a message in e (on rank 0) if the temporary file cannot be written. */
char *ckpt_scene_text(const struct scene *sc, MPI_Comm comm, struct err_msg *e);

/* Write m's state to the checkpoint PATH (collective; HDF5 through
 * snap_checkpoint_write_scene) with run's scene and last row; run NULL: the scene made from
 * m->sc and no row state (a checkpoint a restart of a run cannot continue its series from).
 * Returns ISPH_OK, or ISPH_ERR with a message naming the file on every rank. */
int ckpt_write(const struct sim *m, const struct ckpt_run *run, const char *path, struct err_msg *e);
/* Replace m's particles and run state by those of the checkpoint PATH (collective; any
 * rank count: each rank holds a slice of the file's particles, not yet its own ones), and
 * fill run's last row. The caller repartitions and rebuilds the neighbours. ISPH_ERR on
 * every rank (the particles unchanged) if the file cannot be read, if its
 * scene is not run->scene (m->sc's with run NULL: the message names every key that
 * differs), if m->sc's t_end is not after its time, if state or row is incomplete, or if a
 * face replaying an interface file has no replay state in it or one of another record. */
int ckpt_read(struct sim *m, struct ckpt_run *run, const char *path, struct err_msg *e);

#endif
