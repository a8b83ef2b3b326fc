#ifndef ISPH_ESTIMATE_H
#define ISPH_ESTIMATE_H
/* What a scene will allocate, estimated from the scene alone before anything is allocated,
 * and the memory it must fit in: the node's physical memory or --max-memory. The scene
 * loader refuses a scene over it (scene_check.c, naming the key that drives it), sim_setup
 * checks again before it samples or fills, and --check prints it. */
#include <mpi.h>
#include <stdio.h>

#include "errors.h"
#include "scene.h"

/* Hard limits of the grids (not of memory): the decomposition's columns (decomp.c refuses
 * more) and the link cells of smoothing length h over the domain (cells.c's grid holds at
 * most 2^31 cells). */
#define EST_MAX_COLUMNS 5e7
#define EST_MAX_CELLS 2147483648.0
/* Bytes every rank holds whatever the scene: the MPI library, HDF5, the program (the
 * resident size of --check on the smallest test scene, rounded up). */
#define EST_BASE_BYTES (72.0 * 1048576.0)

/* What drives the estimate: its largest term. */
enum est_driver {
    EST_DRIVER_FLUID,  /* the fluid blocks: particles.dx */
    EST_DRIVER_INFLOW, /* inflow `obj`: its velocity or flow rate, over time.t_end */
    EST_DRIVER_RAIN,   /* rain `obj`: its intensity, over time.t_end */
    EST_DRIVER_SOLID,  /* boundary points, most of them on solid `obj`: dx or wall.bp_spacing */
    EST_DRIVER_GRID,   /* the grids over the domain: particles.dx */
    EST_DRIVER_MIXING, /* the mixing length's wall grid: physics.mixing_length_max */
};

struct est {
    double n_fluid, n_inflow, n_rain; /* particles the fluid blocks, inflows and rain bring */
    double n_particles;  /* at most at once: their sum, bounded by the domain's volume / dx^dim */
    double n_bp;         /* boundary points (sampling grid points of every solid and copy) */
    double n_cells;      /* link cells of the grids over the domain */
    double n_columns;    /* columns of the decomposition */
    double n_ids;        /* largest particle count of one id range (fluid lattice, an inflow, a rain) */
    double bytes_shared; /* divided among the ranks: particles, ghosts, neighbour lists */
    double bytes_rank;   /* held by every rank: boundary points at set-up, the grids over the domain */
    int driver;          /* enum est_driver */
    int obj;             /* the object of the driver (index in its array), -1 if none */
};

/* Estimate what scene sc allocates (pure: no MPI, no allocation). */
void est_scene(const struct scene *sc, struct est *es);
/* A grid or id range the scene would exceed, whatever the memory: -1 with what is wrong
 * and allowed in why, or 0. */
int est_hard_limit(const struct scene *sc, const struct est *es, char *why, size_t n);
/* Bytes of one node running `on_node` of `nranks` ranks. */
double est_node_bytes(const struct est *es, int nranks, int on_node);

/* The limit: bytes of one node, from --max-memory (est_set_limit, > 0) or the node's
 * physical memory (sysconf); `*what` says which. */
double est_limit(const char **what);
void est_set_limit(double bytes);
/* The ranks the scene runs on (set by the command line before it loads a scene; default 1
 * of 1): the loader's check uses them. */
void est_set_ranks(int nranks, int on_node);
void est_ranks(int *nranks, int *on_node);
/* Ranks of comm on this rank's node (collective). */
int est_ranks_on_node(MPI_Comm comm);

/* "8G", "512M", "64k", "1e9" (bytes; suffixes k, M, G, T of 1024, an optional B or iB):
 * 0 and the value in *bytes, or -1. */
int est_parse_bytes(const char *s, double *bytes);
/* One line on f: particles, boundary points, bytes per node against the limit. */
void est_print(FILE *f, const struct est *es, int nranks, int on_node);
/* Whether the estimate of sc fits the limit on this node of comm (collective: every rank
 * returns the same); ISPH_ERR with "FILE: key: ..." in e otherwise. */
int est_check(const struct scene *sc, MPI_Comm comm, struct err_msg *e);
/* The key (as "section.key" or "kind.NAME.key") that drives es, into buf. */
void est_driver_key(const struct scene *sc, const struct est *es, char *buf, size_t n);
/* "about X GiB per node (N particles, M boundary points, R ranks on the node), more than
 * the limit L (what)" into buf, for the messages of the loader and est_check. */
void est_excess_text(const struct est *es, int nranks, int on_node, char *buf, size_t n);

#endif
