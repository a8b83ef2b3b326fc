#ifndef ISPH_INTERFACE_H
#define ISPH_INTERFACE_H
/* One-way nesting (docs/nesting.md): a coarse run records the fluid crossing an interface
 * plane ([interface.NAME]) into interface_NAME.h5; a fine run replays that file as the flow
 * of an inflow face (inflow.from), at its own dx. The recorder is src/interface.c, the
 * replay src/interface_replay.c. */
#include <mpi.h>
#include <stdint.h>
#include <stdio.h>

#include "errors.h"
#include "particles.h"
#include "scene.h"

/* One recorded crossing: the particle as it crossed the plane. */
struct iface_cross {
    int64_t step;     /* the step that moved it across (1 = the first step) */
    int64_t id;       /* global particle id */
    int64_t backward; /* 1: it crossed against the direction, 0: in it */
    double t;         /* crossing time, linear within the step (s) */
    double x[3];      /* crossing point on the plane, linear within the step (m) */
    double v[3];      /* velocity it crossed with (m/s) */
    double rho, mass; /* (kg/m^3, kg) */
};

/* The crossings of one interface: on rank 0 every crossing recorded so far, in file order
 * after a flush; on the other ranks those since the last flush. */
struct iface_list {
    struct iface_cross *r;
    size_t n, cap;
};

struct iface_recorder {
    int n;                   /* interfaces of the scene */
    struct iface_list *list; /* one per interface */
};

/* An interface file read back (iface_file_read). */
struct iface_file {
    int dim, axis, sign;   /* the scene's dimension and the recorded direction sign * e_axis */
    double lo[3], hi[3];   /* the interface rectangle (m) */
    double dx, rho0;       /* the recording run's spacing (m) and reference density (kg/m^3) */
    double interval;       /* recording interval (s) */
    double t_recorded;     /* the record is complete up to this time (s) */
    int64_t step;          /* ... and this step */
    size_t n;              /* crossings */
    struct iface_cross *r; /* in file order: by time, then id */
};

/* Recorder of the scene's interfaces (nothing to do without any). */
void iface_rec_init(struct iface_recorder *rc, const struct scene *sc);
void iface_rec_free(struct iface_recorder *rc);
/* Record the fluid particles of s that crossed an interface, in its direction or against
 * it, between old_pos and their positions after the drift of step `step` from t over dt. */
void iface_rec_step(struct iface_recorder *rc, const struct scene *sc, const struct part_store *s,
                    const double *old_pos, double t, double dt, long step);
/* Gather every rank's crossings to rank 0 and write DIR/interface_NAME.h5 of each interface,
 * complete up to time t and step (collective; snap_write_grids: PATH.tmp renamed into place).
 * ISPH_OK, or ISPH_ERR with a message naming the file on every rank. */
int iface_rec_flush(struct iface_recorder *rc, const struct scene *sc, const char *dir, double t, long step,
                    MPI_Comm comm, struct err_msg *e);
/* After a restart at `step`: the crossings of DIR/interface_NAME.h5 up to that step back
 * on rank 0 (collective). ISPH_ERR on every rank if a file is missing, not an interface
 * file of this interface, or complete only up to an earlier step. */
int iface_rec_resume(struct iface_recorder *rc, const struct scene *sc, const char *dir, long step,
                     MPI_Comm comm, struct err_msg *e);

/* Read an interface file whole (this rank alone). ISPH_ERR with "PATH: what is wrong" for a
 * missing file, a file that is not HDF5 or not an interface file, or inconsistent columns. */
int iface_file_read(const char *path, struct iface_file *f, struct err_msg *e);
void iface_file_free(struct iface_file *f);
/* The interface file PATH against inflow face o of sc (scene check): read, same dimension,
 * direction and rectangle, at least one crossing; sets o->velocity to the largest recorded
 * speed (for c0 and the memory estimate). ISPH_OK, or ISPH_ERR with what is wrong in why. */
int iface_check_face(const char *path, const struct scene *sc, struct scene_inflow *o, char *why, size_t n);

/* ---- the replay (interface_replay.c) ---- */

struct iface_replay;
/* The replay of si->from on an inflow face of nslot lattice slots at slot_x (nslot x 3,
 * the first layer's centres), nlayer layers deep, of particles of `mass` (kg). Every rank
 * holds the whole replay state and takes the same decisions. Stops all ranks if the file
 * cannot be read (the scene check read it). */
struct iface_replay *iface_replay_open(const struct scene *sc, const struct scene_inflow *si, int nslot,
                                       int nlayer, const double *slot_x, double mass);
void iface_replay_free(struct iface_replay *r);
/* Advance the replay over the step from t over dt: the mass owed to each patch, and which
 * slots move at what speed and which front particles become fluid. */
void iface_replay_advance(struct iface_replay *r, double t, double dt);
/* The buffer particle k = id - id_base of the face: its coordinate along the face normal,
 * its velocity (v, 3 values) and the water level of its column (*top, NAN: none) this step;
 * returns 1 if it crosses the face this step (it becomes fluid). */
int iface_replay_buffer(const struct iface_replay *r, int64_t k, double *xn, double *v, double *top);
/* The replay's state that the steps change (what a checkpoint keeps), as doubles: the sizes
 * and the record's signature (crossings, end, mass), then per patch its accumulator, mass
 * delivered and velocities, per slot its distance moved, speed and crossed particles, per
 * column its water level. Writes them to v (v NULL: nothing) and returns their count. */
size_t iface_replay_state(const struct iface_replay *r, double *v);
/* Restore the n values v of iface_replay_state into r. ISPH_ERR with what differs in why (n
 * bytes), r unchanged, if they are of another face's or another record's replay. */
int iface_replay_restore(struct iface_replay *r, const double *v, size_t n, char *why, size_t nwhy);
/* Mass recorded through the face over [t0, t1] (kg). */
double iface_replay_recorded(const struct iface_replay *r, double t0, double t1);
/* Mass recorded through the face up to time t and mass delivered so far (kg), summed over
 * the patches; the largest remainder owed to one patch (kg). Returns the patch count. */
int iface_replay_mass(const struct iface_replay *r, double t, double *recorded, double *delivered,
                       double *owed_max);
/* What the replay replays and, where the recorded flow is subcritical (Froude < 1), the
 * warning that one-way nesting misses the backwater; lines of two spaces' indent to f. */
void iface_replay_report(const struct iface_replay *r, const struct scene *sc, const struct scene_inflow *si,
                         FILE *f);

#endif
