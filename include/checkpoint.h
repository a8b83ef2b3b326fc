#ifndef ISPH_CHECKPOINT_H
#define ISPH_CHECKPOINT_H
/* Checkpoints of a run: the particles and the run state (time, step, source counters, the
 * rain generators' positions) that a step reads and cannot rebuild from the positions.
 * The file format is described in src/checkpoint.c. */
#include "errors.h"

struct sim;

/* Write m's state to the checkpoint PATH (collective; HDF5 through snap_checkpoint_write).
 * Returns ISPH_OK, or ISPH_ERR with a message naming the file on every rank. */
int ckpt_write(const struct sim *m, const char *path, struct err_msg *e);
/* Replace m's particles and run state by those of the checkpoint PATH (collective; any
 * rank count: each rank holds a slice of the file's particles, not yet its own ones).
 * The caller repartitions and rebuilds the neighbours. ISPH_ERR on every rank if the
 * file cannot be read or is not a checkpoint of this scene (the particles then stay). */
int ckpt_read(struct sim *m, const char *path, struct err_msg *e);

#endif
