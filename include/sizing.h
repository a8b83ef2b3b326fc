#ifndef ISPH_SIZING_H
#define ISPH_SIZING_H
/* Sizing a parallel job from one process (./inletsph --check -n N[,N...] SCENE.ini): the
 * decomposition a run on N ranks makes at set-up, and what each rank then holds.
 *
 * The scene is set up once on this process alone, with every particle, ghost and
 * boundary point. For each N the map is partitioned as sim_setup partitions it on N ranks
 * (the same load of the initial water, the same METIS and chain split), so it is that
 * run's map, not a model. Each entry's holder is the owner of the particle it belongs to
 * (a wall image or periodic copy: the owner of its particle); its halo targets are those
 * halo_build sends it to. Per rank: owned particles, halo entries received, the ranks it
 * exchanges with, point-to-point messages per step, boundary points kept (within four
 * supports of its slabs or columns) and memory, scaled from this process's bytes per
 * particle, per neighbour list entry and per boundary point. The run's later
 * repartitions follow the water and the measured cost, so this is the start of a run. */
#include <stdio.h>

#include "errors.h"
#include "scene.h"

/* Print the table for the n rank counts nranks[] to out. Needs MPI (uses MPI_COMM_SELF);
 * call on one rank. Returns ISPH_ERR with e set if the scene cannot be built. */
int sizing_report(const struct scene *sc, const int *nranks, int n, FILE *out, struct err_msg *e);

#endif
