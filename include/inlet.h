#ifndef ISPH_INLET_H
#define ISPH_INLET_H
/* Drain-inlet scenes: a street (slab, slopes, curb) and grate inlets (frame, bars, drop
 * shaft with a sink, blockage plates, tapered entrance, raised strips) built from the
 * scene's primitives (boxes, polygons, a mesh, sinks, gauges), and the measurements every
 * inlet run writes (ponding depth). */
#include <mpi.h>
#include <stdio.h>

#include "errors.h"
#include "particles.h"
#include "scene.h"

/* Append to sc the boxes, mesh, sinks and gauges of its [street] and [grate] objects (marked
 * generated) and tilt gravity by the street's slopes (unless physics.gravity was given: then
 * it must equal the tilted vector). Returns ISPH_OK, or ISPH_ERR with
 * "FILE:LINE: grate.NAME: what is wrong (what is allowed)" in e. */
int inlet_expand(struct scene *sc, int gravity_given, struct err_msg *e);

/* Gravity (m/s^2) of a street frame with slopes sl (down along +x) and sx (down along +y):
 * the pavement is the plane z = 0 of that frame, |g| = g0. */
void inlet_tilted_gravity(double sl, double sx, double g0, double g[3]);

/* Print every grate's bar count, gap, open area, open-area ratio and blockage (--check). */
void inlet_report(const struct scene *sc, FILE *f);

/* Every grate's derived geometry as CSV (one row per grate: name, length, width, bar count,
 * clear gap, open and blocked area, grate top, opening footprint, the street's plan area and
 * dx; SI units), for scripts that compare a run with HEC-22. ISPH_ERR with the path in e
 * if it cannot be written. */
int inlet_write_geometry(const struct scene *sc, const char *path, struct err_msg *e);

/* Ponding depth map of grate `g`: a grid of cells of about dx x dx whose edges fall on the
 * opening's edges, over the opening plus map_margin on every side, clipped to the street's
 * plan. A cell's depth is the height of the free surface above the grate top at the cell's
 * centre (m), the level probes' measure (probe_level: going up from the grate top, where
 * the colour of the fluid and its wall images falls below 1/2): over the opening the water
 * on the grate, elsewhere the surface of the water on the pavement or a tapered entrance,
 * which over a raised strip or a depressed pavement is its height above the grate top, not
 * its thickness; 0 where the colour stays below 1/2 (dry, or a film too thin for it). */
struct inlet_pond {
    int nx, ny;            /* cells along x and y */
    double x0, y0, cx, cy; /* grid origin and cell size (m) */
    int i0, i1, j0, j1;    /* the opening's cells: [i0, i1) x [j0, j1) */
    double *depth;         /* ny * nx depths, row-major (m); the same on every rank */
    double mean, max;      /* over the opening's cells (m) */
    double around;         /* mean over the cells outside the opening (m); 0 if none */
};

/* Fill p from s as a step leaves it (owned particles and their ghosts; the depth array is
 * allocated here, inlet_pond_free releases it). Collective over comm. */
void inlet_pond_map(const struct scene *sc, int g, const struct part_store *s, MPI_Comm comm,
                    struct inlet_pond *p);
void inlet_pond_free(struct inlet_pond *p);

#endif
