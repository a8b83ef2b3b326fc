#ifndef ISPH_PROBE_H
#define ISPH_PROBE_H
/* Probes: the water level, the pressure and the velocity at fixed points ([probe.NAME],
 * written to probes.csv by run.c), from kernel sums over the fluid near each point; the
 * level is also the grates' ponding measure (inlet.c). */
#include <mpi.h>
#include <stddef.h>
#include <stdint.h>

#include "kernel.h"
#include "particles.h"
#include "scene.h"

#define PROBE_NAME 96 /* room for one column name */

/* What the kernel sums read of one entry of the fluid: a fluid particle, a wall image the
 * solver made of one (wall.c), or a periodic copy of either. */
struct probe_entry {
    int64_t key; /* part_key: the order of every sum over the entries */
    int box;     /* the gathering box it was found in */
    double x[3]; /* position (m) */
    double vol;  /* mass / density (m^3; 2-D: m^2) */
    double p;    /* pressure (Pa) */
    double v[3]; /* velocity (m/s) */
};

/* An axis-aligned box (m); components past the scene's dim are ignored. */
struct probe_box {
    double lo[3], hi[3];
};

/* Every entry of the fluid inside each of the nbox boxes, from every rank of comm, on its
 * rank 0 in *out (malloc'ed; the caller frees it), sorted by box, then key: each rank's
 * owned fluid particles and the wall images and periodic copies it made of them (never the
 * halo, which are other ranks' entries), so that every entry comes once, and a sum over
 * the list in its order is the same on any number of ranks. An entry inside two boxes
 * comes once for each. Collective; returns the count on rank 0 and 0 on the others. */
size_t probe_gather(const struct part_store *s, const struct probe_box *box, int nbox, MPI_Comm comm,
                    struct probe_entry **out);

/* The kernel and the vertical step of the level search. */
struct probe_measure {
    struct kern k;
    int vert;  /* vertical axis: 1 in 2-D, 2 in 3-D */
    double dz; /* step of the upward search (m): dx / 2 */
};
void probe_measure_init(struct probe_measure *pm, int dim, double h, double dx);

/* Colour of the fluid at x: the kernel sum of the entries' volumes, sum_j V_j W(x - x_j, h)
 * (the Shepard denominator), 1 inside the water (within 0.5 % on the start lattice at
 * h = 1.3 dx), 1/2 at a flat free surface, 0 farther than 2h from any water. */
double probe_colour(const struct probe_measure *pm, const struct probe_entry *e, size_t n, const double x[3]);

/* Depth of water above x (m): going up the vertical through x, the colour first reaches
 * 1/2 at the bottom of the water (at x itself when x is under water) and falls back below
 * 1/2 at its free surface; the depth is the height of that surface above x (found to
 * dz / 256, then interpolated linearly). 0 if the colour stays below 1/2 above x. */
double probe_level(const struct probe_measure *pm, const struct probe_entry *e, size_t n, const double x[3]);

/* Shepard-normalised kernel interpolation at x: the pressure *p (Pa) and the velocity v
 * (m/s) as sum_j V_j f_j W / sum_j V_j W. Returns the denominator (the colour); where it
 * is 0 (no water within 2h) *p = 0 and v = NaN. */
double probe_shepard(const struct probe_measure *pm, const struct probe_entry *e, size_t n, const double x[3],
                     double *p, double v[3]);

/* The scene's probes as columns of probes.csv (after the time column): level_NAME (m),
 * p_NAME (Pa), vx_NAME, vy_NAME[, vz_NAME] (m/s), in the order of the probes. */
int probe_ncols(const struct scene *sc);
/* Names and units into cols[0..] and units[0..], the names kept in names (room for
 * probe_ncols); returns probe_ncols. */
int probe_columns(const struct scene *sc, const char **cols, const char **units, char (*names)[PROBE_NAME]);
/* Every probe of sc measured on s (collective over comm; s as a step leaves it: owned
 * particles and their ghosts): probe_ncols values into v on rank 0 (others untouched). */
void probe_sample(const struct scene *sc, const struct part_store *s, MPI_Comm comm, double *v);

#endif
