#ifndef ISPH_ADVICE_H
#define ISPH_ADVICE_H
/* What ./inletsph --check says about a scene beyond its geometry (docs/running.md):
 *  - the physics switched on, in one line;
 *  - the cost, measured: a few steps of this build on this scene and these ranks, timed,
 *    and from them the step, the particle-steps per second per core, the core-seconds per
 *    simulated second and the wall time to t_end;
 *  - the speed-accuracy chart's findings (docs/speed_accuracy.md) where this scene sets an
 *    option the chart found costs time without changing its answers, or the reverse, and
 *    the stability map's warnings (CFL and c0 outside the region found stable). */
#include <stdio.h>

#include "scene.h"
#include "sim.h"

/* The first-steps measurement of advice_measure. */
struct advice_cost {
    long steps;         /* steps timed (after the untimed first ones) */
    double wall;        /* their wall time (s, rank 0's clock) */
    double sim_time;    /* simulated time they covered (s) */
    double psteps;      /* particle-steps in them, all ranks */
    double particles;   /* particles owned at the end, all ranks (fluid and inflow buffer) */
    int nranks;
    int unstable;       /* 1: a step failed (why in the sim) */
};

/* One line: dimension, viscous form, eddy viscosity, delta-SPH, artificial viscosity, wall
 * mode and edges, and the sources and inlets (rank 0 prints). */
void advice_physics(const struct scene *sc, FILE *out);
/* Step the sim for about wall_s seconds (at least a few steps, at most to t_end) and time
 * it; collective (the stop is rank 0's clock, broadcast). The sim is advanced: call it
 * last, when the run is not going to continue. */
void advice_measure(struct sim *m, const struct scene *sc, double wall_s, struct advice_cost *c);
/* The cost lines from c (rank 0 prints). */
void advice_cost_print(const struct scene *sc, const struct advice_cost *c, FILE *out);
/* Warnings of the stability map and findings of the chart for the options sc sets, one line
 * each (rank 0 prints); c0 is the run's speed of sound (m/s). */
void advice_chart(const struct scene *sc, double c0, FILE *out);
/* The stability map's geometric warnings (advice_geometry.c; advice_chart calls it): solid
 * boxes leaving slots under 4 dx, plates under 6 dx between two pools, and, with
 * wall.layer_tension on, 2-D polylines turning 15-85 degrees away from their water and the
 * tilt-bar grates' bar tops (rank 0 prints). */
void advice_geometry(const struct scene *sc, FILE *out);

#endif
