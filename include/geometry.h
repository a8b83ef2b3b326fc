#ifndef ISPH_GEOMETRY_H
#define ISPH_GEOMETRY_H
/* Sampling of the scene's solids into boundary points (paper section 2.3): points on every
 * solid surface with unit normals into the fluid, one surface id per face or curved sheet. */
#include "boundary.h"
#include "errors.h"
#include "scene.h"

/* Append boundary points for sc->solid[0..nsolid) and all their repeat copies to bp, spaced
 * at most `spacing` (m) along each sampling direction, clipped to the domain (widened by
 * 3 dx on non-periodic axes). Surface ids continue after those already in bp; point
 * solid = index in sc->solid; wvel = solid velocity (m/s). Points facing into another
 * solid (faces in contact, a box on a tank's wall) are dropped.
 * Does not build the link cells. Returns ISPH_OK, or ISPH_ERR with
 * "file:line: kind.name: what is wrong" in e (bp then holds what it held before). */
int geom_sample_scene(const struct scene *sc, double spacing, struct bnd_points *bp, struct err_msg *e);

/* The last step of geom_sample_scene: drop the points [first, bp->n) of bp that face into
 * another solid of sc (faces in contact; geometry_contact.c) and mark the patch sides of the
 * others past which a solid stands on the fluid side (bnd_shut_sides). spacing: the
 * sampling spacing (m); the fluid side of a point is 0.01 spacing off it. */
void geom_drop_contact_points(const struct scene *sc, struct bnd_points *bp, size_t first, double spacing);

/* The fluid's side of a 2-D polyline (polygon so, dim 2): +1 left of the direction from one
 * vertex to the next, -1 right, 0 where its normal picks no side. All segments share the side
 * of the length-weighted sum of their left normals dotted with so->normal, which keeps an
 * L-shaped polyline consistent. */
int geom_polyline_side(const struct scene_solid *so);

#endif
