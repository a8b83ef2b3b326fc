#ifndef ISPH_SIM_H
#define ISPH_SIM_H
/* The time loop that every rank runs (one rank is the serial case): set-up from a
 * scene, one step (its phases: src/sim.c), diagnostics. Load balancing lives in balance.h,
 * the checkpoint's contents in checkpoint.h, output and the terminal in run.h. */
#include <mpi.h>

#include "balance.h"
#include "boundary.h"
#include "cells.h"
#include "checkpoint.h"
#include "decomp.h"
#include "halo.h"
#include "interface.h"
#include "kernel.h"
#include "particles.h"
#include "periodic.h"
#include "scene.h"
#include "sources.h"
#include "sph.h"
#include "wall.h"
#include "wall_law.h"

struct sim_diag {
    double time, dt; /* (s) */
    long step;
    long n_fluid, n_buffer;  /* fluid particles, inflow-buffer particles */
    double mass;             /* total fluid mass (kg) */
    double ekin;             /* kinetic energy of the fluid (J; 2-D: J/m) */
    double vmax;             /* largest fluid speed (m/s) */
    double rho_min, rho_max; /* (kg/m^3) */
    long near_wall, clamped, penetrations;
    int64_t n_initial, n_inflow, n_rain, n_removed; /* particle counts for the balance */
    int64_t balance; /* initial + inflow + rain - present - removed: exactly 0 */
};

/* Phases of a step, timed (sim.t_phase) for the benchmark's breakdown. */
enum sim_phase {
    SIM_T_FORCE,      /* force pass, wall-law sampling and layer thickness */
    SIM_T_DT,         /* time step: the global minimum (waits for the slowest rank) */
    SIM_T_WALL,       /* kick (eq. 1, or eq. 7-10 near walls) */
    SIM_T_DENSITY,    /* ghost velocities (halo refresh) and density pass */
    SIM_T_MOVE,       /* drift, guard, sources, sinks, stability check */
    SIM_T_NEIGHBOURS, /* mixing length, migration, ghosts, halo, cells, lists */
    SIM_NPHASE
};

struct sim {
    const struct scene *sc;
    MPI_Comm comm;
    int rank, nranks;
    struct part_store s;
    struct bnd_points bp;     /* boundary points this rank's queries reach (all on one rank) */
    long n_bp_scene;          /* boundary points of the whole scene */
    struct bnd_points bp_far; /* the same points in cells of mixing_length_max, for d_wall */
    struct cells cells;
    struct nlist nl;
    struct kern kern;
    struct sph_params sp;
    struct wall_params wp;
    struct wall_law law;
    struct wall_image_map img;
    struct periodic per;
    struct src_state src;
    struct iface_recorder rec; /* crossings of the interfaces (interface.h) */
    struct decomp dec;         /* which rank owns which slabs */
    struct halo halo;          /* migration and halo exchange */
    struct balance bal;        /* measured costs and when to repartition (balance.h) */
    double h, dx, mass;        /* smoothing length (m), spacing (m), particle mass (kg) */
    double t, dt;              /* time and last step (s) */
    long step;
    double t_stop; /* if > t, the next step is shortened to end exactly here (s) */
    int64_t n_initial;
    size_t n_spray;       /* fewer fluid neighbours than this: spray (rho kept at rho0) */
    struct wall_stats ws; /* of the last step */
    double *old_pos;      /* scratch for the gauges */
    size_t old_cap;
    double t_phase[SIM_NPHASE]; /* wall-clock per phase since set-up (s) */
    /* set when the run goes unstable */
    int unstable;
    char why[512];
};

/* Build particles, boundary points and sources from sc; compute the first forces.
 * Returns ISPH_ERR with a message for a scene that cannot be built. */
int sim_setup(struct sim *m, const struct scene *sc, MPI_Comm comm, struct err_msg *e);
void sim_free(struct sim *m);
/* One time step. Returns ISPH_OK, or ISPH_ERR if the run went unstable (m->why says
 * the step, time, particle id and position). Collective. */
int sim_step(struct sim *m);
/* Global diagnostics of the current state. Collective. */
void sim_diag(const struct sim *m, struct sim_diag *d);
/* Write the full state (particles and counters) to a checkpoint with run's scene and last
 * row (collective; run may be NULL: checkpoint.h; the file's layout: src/checkpoint.c). */
int sim_checkpoint(const struct sim *m, const struct ckpt_run *run, const char *path, struct err_msg *e);
/* Replace the state set up from the scene by a checkpoint's (collective) and fill run's last
 * row (run may be NULL); the run then continues exactly as the one that wrote it. ISPH_ERR
 * for a checkpoint of another scene or a t_end not after its time (ckpt_read). */
int sim_restore(struct sim *m, struct ckpt_run *run, const char *path, struct err_msg *e);
/* The decomposition as one line (rank 0; empty on the others). Collective. */
void sim_describe_decomp(const struct sim *m, char *buf, size_t len);
/* Bytes this rank holds in its simulation arrays, by what holds them: the allocated
 * capacities (what the allocator was asked for), not the process's resident set. */
struct sim_mem {
    size_t fields;   /* fields.def per entry (owned and ghost) and the ghost bookkeeping */
    size_t pairs;    /* neighbour lists: start, neighbour indices, kernel factor, pass scratch */
    size_t cells;    /* the particles' link cells and their ordered copies of the positions */
    size_t boundary; /* boundary points and their link cells (near and far stores) */
    size_t images;   /* wall images' velocity maps */
    size_t halo;     /* halo and migration buffers */
    size_t other;    /* decomposition, sources, gauges' scratch */
    size_t total;
};
void sim_memory_parts(const struct sim *m, struct sim_mem *mm);
/* The total of sim_memory_parts (bytes, this rank; --check's memory estimate). */
size_t sim_memory(const struct sim *m);

/* The largest speed the scene can make (m/s); the automatic c0 is 10 x this. */
double sim_largest_speed(const struct scene *sc);

/* Inside-solid test by the primitives of the scene (used to fill fluid blocks). */
int sim_inside_solid(const struct scene *sc, const double x[3]);

#endif
