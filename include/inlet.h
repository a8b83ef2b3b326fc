#ifndef ISPH_INLET_H
#define ISPH_INLET_H
/* Drain-inlet scenes (issue 4): a street (slab, slopes, curb) and grate inlets (frame, bars,
 * drop shaft with a sink, blockage plates, tapered entrance, raised strips) built from the
 * existing primitives, and the measurements every inlet run writes (ponding depth). */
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

/* Ponding depth over grate `g` (m): the opening is cut into columns of about dx x dx, each
 * column's depth is the volume of the fluid particles above the grate top in it divided
 * by its area; mean and max over the columns. Collective over comm. */
void inlet_ponding(const struct scene *sc, int g, const struct part_store *s, double vol,
                   MPI_Comm comm, double *mean, double *max);

#endif
