#ifndef ISPH_GUTTER_H
#define ISPH_GUTTER_H
/* Gutter inflows ([gutter.NAME]): HEC-22's uniform gutter flow (eq. 4-2) in the triangle
 * between a street's curb face and its pavement, entering through a plane across the street:
 * a generated inflow whose lattice fills the triangle, with a velocity field whose section
 * mean delivers the flow exactly, and optionally the same section filled downstream at t = 0. */
#include <stdio.h>

#include "errors.h"
#include "scene.h"

/* HEC-22 eq. 4-2 in SI: Q = (0.376 / n) Sx^1.67 SL^0.5 T^2.67 (m^3/s; T in m). */
double gutter_flow(double n, double sx, double sl, double T);
/* Eq. 4-2 solved for the spread T (m) of a flow Q (m^3/s). */
double gutter_spread(double n, double sx, double sl, double Q);

/* One lattice slot of a gutter's inflow face: its place across the street (y) and above the
 * pavement (z), its speed along +x and the level of its column's free surface (m, m/s). */
struct gutter_slot {
    double y, z, u, top;
};

/* The slots of gutter gu's face on sc's lattice (dx), into *slots (allocated here, the caller
 * frees): the lattice points of the triangle (a column of the face holds round(h / dx)
 * particles, h its depth), each at its profile's speed, scaled so that the slots deliver
 * exactly Q = sum of u dx^2. Needs gu resolved by gutter_expand. Returns the count. */
int gutter_slots(const struct scene *sc, const struct scene_gutter *gu, struct gutter_slot **slots);

/* Resolve gutter gi on sc's street (its slopes, the section from its flow or spread) and
 * append its inflow and its fill blocks (marked generated). Returns ISPH_OK, or ISPH_ERR with
 * "FILE:LINE: gutter.NAME: what is wrong (what is allowed)" in e. */
int gutter_expand(struct scene *sc, int gi, struct err_msg *e);

/* --check: every gutter's section (Q, T, d, A, V, the Froude number V / sqrt(g d / 2)), its
 * face lattice and fill. */
void gutter_report(const struct scene *sc, FILE *f);

#endif
