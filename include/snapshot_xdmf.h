#ifndef ISPH_SNAPSHOT_XDMF_H
#define ISPH_SNAPSHOT_XDMF_H
/* The XDMF index of a run's HDF5 snapshots (snapshot.h), through which ParaView and VisIt
 * open the whole run as one time series. */
#include "errors.h"

/* XDMF temporal collection of Polyvertex grids over nfiles snapshots (call on one rank):
 * geometry from /particles/pos, one attribute per other F_OUT field; times in s; counts =
 * global particles per file; h5_files as paths usable from the current directory, written
 * relative to the folder of xmf_path. Rewritten whole through xmf_path.tmp + rename, so a
 * partial run always opens. Files with 0 particles are left out (ParaView rejects empty
 * arrays). dim (2 or 3) is recorded as Information. ISPH_ERR with a message naming
 * xmf_path. */
int snap_xdmf_write(const char *xmf_path, const char *const *h5_files, const double *times,
                    const long *counts, int nfiles, int dim, struct err_msg *e);

#endif
