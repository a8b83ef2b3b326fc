#ifndef ISPH_SNAPSHOT_H
#define ISPH_SNAPSHOT_H
/* HDF5 output: snapshots (fields flagged F_OUT) and checkpoints (F_CKPT, the state needed
 * to restart; its layout in src/checkpoint.c). The XDMF index through which ParaView/VisIt
 * open a whole run is snapshot_xdmf.h, included here for the writers of snapshots.
 * Files are written collectively with MPI-IO to PATH.tmp, with their disk reserved first,
 * and renamed into place, so a crash or a full disk never leaves a half-written file under
 * PATH. Every dataset carries a Fletcher32 checksum, checked on reading. All failures are
 * tier 1 (ISPH_ERR + message naming file and dataset or attribute), returned identically on
 * every rank of comm. */
#include <mpi.h>

#include "errors.h"
#include "particles.h"
#include "snapshot_xdmf.h"

#define SNAP_MAX_ATTRS 256 /* key/value pairs per file */
#define SNAP_NAME_LEN 64   /* bytes of a key, with the NUL */
#define SNAP_UNIT_LEN 32   /* bytes of a unit, with the NUL */

/* One root attribute: value in SI units, unit as text ("kg", "s", "1"). */
struct snap_attr {
    char name[SNAP_NAME_LEN];
    double value;
    char unit[SNAP_UNIT_LEN];
};
/* Key/value doubles for the root of a file: run totals in snapshots (mass injected, kg),
 * the run state in checkpoints (time, step, dt, next output time, mass counters). */
struct snap_attrs {
    int n;
    struct snap_attr a[SNAP_MAX_ATTRS];
};

void snap_attrs_init(struct snap_attrs *a);
/* Add or replace name = value [unit]. Names are [A-Za-z_][A-Za-z0-9_]*, not ending in
 * "_unit" (that suffix holds units in the file). ISPH_ERR if invalid, too long or full. */
int snap_attrs_set(struct snap_attrs *a, const char *name, double value, const char *unit, struct err_msg *e);
/* Value (and unit, if unit != NULL) of name; ISPH_ERR if absent. */
int snap_attrs_get(const struct snap_attrs *a, const char *name, double *value, const char **unit,
                   struct err_msg *e);

/* Snapshot of the owned particles [0, s->n) of every rank of comm (collective).
 * Datasets /particles/<field> for each F_OUT field, shape (N) or (N, ncomp), vectors always
 * 3 components (0 beyond dim), attributes "unit" and "description". Root attributes:
 * time (s) and time_unit, step, dim, n_particles (global), format, format_version, and each
 * entry of attrs (may be NULL) with <name>_unit. Names time, step, dim, n_particles,
 * format, format_version are reserved. Returns ISPH_OK or ISPH_ERR on every rank. */
int snap_write(const char *path, const struct part_store *s, double time, long step,
               const struct snap_attrs *attrs, MPI_Comm comm, struct err_msg *e);

/* A 2-D field on a regular grid over the plane (x, y), stored with a snapshot as the
 * dataset /grids/<name> of shape (ny, nx), row j at y0 + (j + 1/2) cy, column i at
 * x0 + (i + 1/2) cx, with attributes x0, y0, cx, cy (m), unit and description.
 * v (ny * nx values, row-major) must be the same on every rank: rank 0 writes it. */
struct snap_grid {
    char name[SNAP_NAME_LEN];
    int nx, ny;
    double x0, y0, cx, cy; /* (m) */
    const double *v;
    const char *unit, *desc;
};

/* snap_write plus ngrid grids (collective; grid may be NULL when ngrid is 0). */
int snap_write_grids(const char *path, const struct part_store *s, double time, long step,
                     const struct snap_attrs *attrs, const struct snap_grid *grid, int ngrid, MPI_Comm comm,
                     struct err_msg *e);

/* Read a snapshot back (collective): each rank gets an even contiguous slice of the global
 * arrays (file order). s must be initialised (part_init); its contents are replaced, dim is
 * taken from the file, fields not in the file get part_add's defaults (0, wdist 1e30).
 * time (s) and step may be NULL. ISPH_ERR if a field is missing or has the wrong shape. */
int snap_read(const char *path, struct part_store *s, double *time, long *step, MPI_Comm comm,
              struct err_msg *e);

/* The user attributes (not time/step) of a snapshot or the state of a checkpoint,
 * read by this rank alone (not collective). */
int snap_read_attrs(const char *path, struct snap_attrs *attrs, struct err_msg *e);

/* Checkpoint (collective): like snap_write with the F_CKPT fields, in the stored precision,
 * and state as root attributes (dim, n_particles, format, format_version reserved). The
 * file is synced to disk before the rename, so a crash keeps the previous checkpoint. */
int snap_checkpoint_write(const char *path, const struct part_store *s, const struct snap_attrs *state,
                          MPI_Comm comm, struct err_msg *e);
/* Read a checkpoint on any number of ranks (collective): even contiguous slice per rank,
 * as snap_read; state (may be NULL) receives the run state. ISPH_ERR if PATH is not an
 * inletsph checkpoint or a F_CKPT field is missing. */
int snap_checkpoint_read(const char *path, struct part_store *s, struct snap_attrs *state, MPI_Comm comm,
                         struct err_msg *e);

/* A checkpoint with a text: snap_checkpoint_write plus scene (NUL-terminated, the same on
 * every rank) as the string dataset /scene; checkpoint.c stores the scene it was written
 * for there. Collective; ISPH_ERR as snap_checkpoint_write. */
int snap_checkpoint_write_scene(const char *path, const struct part_store *s, const struct snap_attrs *state,
                                const char *scene, MPI_Comm comm, struct err_msg *e);
/* snap_checkpoint_read plus the text of /scene into *scene (allocated, on every rank; NULL if
 * the file has none). ISPH_ERR (and *scene NULL) as snap_checkpoint_read. */
int snap_checkpoint_read_scene(const char *path, struct part_store *s, struct snap_attrs *state, char **scene,
                               MPI_Comm comm, struct err_msg *e);

/* Test hook: when on, writers stop after closing PATH.tmp and before the rename, as a crash
 * there would, and return ISPH_ERR ("simulated crash"). */
void snap_test_crash_before_rename(int on);

#endif
