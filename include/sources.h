#ifndef ISPH_SOURCES_H
#define ISPH_SOURCES_H
/* Sources and sinks (paper sections 2.2 and 5): inflow planes, rain, sink boxes, the
 * domain's open faces, and gauge planes that measure the flow through them. Every
 * particle that enters or leaves is counted, so the mass balance closes exactly:
 * initial + injected + rain = present + removed (in particles of equal mass). */
#include <gsl/gsl_rng.h>
#include <mpi.h>
#include <stdint.h>

#include "gutter.h"
#include "interface.h"
#include "particles.h"
#include "scene.h"

/* Global ids: initial particles count from 0; each source owns a range of 2^44 ids. */
#define SRC_ID_SHIFT 44

struct src_inflow {
    int axis, sign;        /* flow along sign * e_axis */
    double face;           /* coordinate of the inflow plane along axis (m) */
    double U;              /* inflow speed (m/s) */
    double top;            /* free-surface level of the inflow face (m), for its pressure */
    int nslot;             /* lattice columns on the face */
    int nlayer;            /* buffer layers behind the face (cover the kernel support) */
    double t_start, t_end; /* active interval (s) */
    int64_t id_base;
    struct gutter_slot *slot;    /* a gutter's face (gutter.h): nslot places, speeds and column
                               * tops; NULL = the face's rectangle lattice, all at U */
    struct iface_replay *replay; /* a face replaying an interface file (interface.h); NULL = none */
    int follow;                  /* 1 = buffer pressure from the fluid in front (inflow.pressure) */
};

struct src_rain {
    double lo[3], hi[3];
    double rate; /* volume per unit time (m^3/s; 2-D: m^2/s per metre) */
    double v0;   /* initial fall speed (m/s) */
    double acc;  /* volume owed but not yet released (m^3) */
    double t_start, t_end;
    gsl_rng *rng;
    int64_t count, id_base;
};

struct src_state {
    int dim, vert;
    double dx, vol, mass; /* spacing (m), particle volume (m^d), mass (kg) */
    int ninflow, nrain, nsink, ngauge;
    /* ownership: a particle created at x is kept by this rank iff owns(owns_ctx, x)
     * (NULL: every particle); every rank makes the same decisions otherwise */
    int (*owns)(const void *ctx, const double x[3]);
    const void *owns_ctx;
    struct src_inflow *inflow;
    struct src_rain *rain;
    /* faces with inflow.pressure = follow: their buffers sample the fluid in front of them,
     * gathered from every rank of comm */
    int nfollow;
    double h; /* smoothing length (m), for the sample's kernel */
    MPI_Comm comm;
    /* particle counts (exact): entered by inflow and rain, removed by each sink and
     * through the domain's faces */
    int64_t n_inflow, n_rain, n_left;
    int64_t *n_sink;
    int64_t *gauge_n; /* cumulative signed particle crossings of each gauge (x vol = m^3):
                            * counted, not summed as volumes, so totals are exact on any rank count */
};

/* Set up the sources of sc and create the inflow buffer particles this rank owns (ids
 * from the inflow ranges); mass (kg) of one particle. Every rank draws the same rain and
 * keeps the drops it owns. owns may be NULL (one rank); comm holds the ranks that share
 * the scene (the following faces gather their sample over it). */
void src_init(struct src_state *st, const struct scene *sc, struct part_store *s, double mass, double rho0,
              int (*owns)(const void *ctx, const double x[3]), const void *owns_ctx, MPI_Comm comm);
void src_free(struct src_state *st);
/* Inflow buffer: move at U, become fluid at the plane, refill from behind; set the
 * buffer's pressure (hydrostatic to the face's top, or followed from the fluid in front)
 * and its density with `eos_rho` (density for a pressure). Collective over st->comm when
 * a face follows. */
void src_inflow_step(struct src_state *st, const struct scene *sc, struct part_store *s, double t, double dt,
                     double rho0, const double g[3], double (*eos_rho)(const void *, double),
                     const void *eos);
/* Release the rain owed over dt as particles in the rain boxes. */
void src_rain_step(struct src_state *st, struct part_store *s, double t, double dt, double rho0);
/* Remove fluid in sinks (above a sink's level if it has one), outside the domain
 * (non-periodic axes) and inside a following face's buffer (taken off the inflow count);
 * counts them. */
void src_remove(struct src_state *st, const struct scene *sc, struct part_store *s);
/* Add to the gauges the volume of fluid that crossed between old and new positions. */
void src_gauges(struct src_state *st, const struct scene *sc, const struct part_store *s,
                const double *old_pos);

#endif
