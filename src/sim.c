/* sim.c - set-up and the time step (every rank runs this loop).
 *
 * One step (sim_step, symplectic Euler) starts from the ghosts and neighbour lists of x^n
 * and ends with those of x^{n+1}. Its phases, in the order every rank calls them; [C]
 * marks the collective calls, (SIM_T_*) the timer of sim.h each phase is charged to:
 *  1. force pass (eq. 1) from x^n, v^n, p^n and the eddy viscosity of the last density
 *     pass; the wall law's sample velocity (eq. 9) and the near-wall layer thickness,
 *     before the reduction of 2 so that a rank with more walls catches up (SIM_T_FORCE);
 *  2. time step from the acoustic CFL, force and viscous limits: the global minimum
 *     [C: MPI_Allreduce], shortened to land on t_stop; below dt_min the run stops
 *     (SIM_T_DT);
 *  3. kick: v^{n+1} (eq. 1, or eq. 8-10 within h_b of a wall) (SIM_T_WALL);
 *  4. ghost velocities: wall images through their map, periodic copies, then the halo's
 *     first exchange of the step [C: halo_refresh_velocity], the new velocities of the
 *     entries that 9e sent;
 *  5. density pass with v^{n+1}: rho^{n+1} (eq. 5), eddy viscosity (eq. 4), tangential
 *     divergence (eq. 10); spray drops at rho0, films not below it; equation of state
 *     (4-5: SIM_T_DENSITY);
 *  6. drift x^{n+1} = x^n + dt v^{n+1} (ghosts dropped first); gauges count crossings,
 *     interfaces record them (interface.c); periodic wrap; wall guard (wall distances at
 *     x^{n+1}, a particle too close to a wall pushed back);
 *  7. sources and sinks: inflow buffers advance and convert, rain arrives, new fluid
 *     particles find their wall, sinks and open faces remove; t and step advance;
 *  8. stability check [C: MPI_Allreduce; the lowest failing rank's message MPI_Bcast]
 *     (6-8: SIM_T_MOVE);
 *  9. neighbours at x^{n+1} (SIM_T_NEIGHBOURS; b-f are build_neighbours):
 *     a. mixing length from the nearest wall (mixing_length model);
 *     b. migration to the owners, the halo's second exchange [C: halo_migrate];
 *     c. balance check [C: balance.c]; after a new partition, this rank's boundary points
 *        are reloaded and the particles migrate again;
 *     d. owned particles sorted by cell; wall images; periodic ghosts;
 *     e. the halo's third exchange [C: halo_build]: entries within reach of another
 *        rank's columns are copied there;
 *     f. cells and neighbour lists over the owned particles and every ghost.
 * sim_setup ends with 9 and a density pass (the eddy viscosity of the first force pass);
 * sim_restore ends with a new partition and 9. */
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checkpoint.h"
#include "estimate.h"
#include "geometry.h"
#include "raindrop.h"
#include "rsum.h"
#include "stl.h"

/* The run stops as unstable if a density leaves rho0 (1 +- this): the Tait equation
 * with c0 >= 10 v_max keeps variations near 1 %, so 25 % means the state is lost. */
#define SIM_RHO_TOL 0.25

static double eos_rho_cb(const void *p, double pres) { return sph_density(p, pres); }

/* ---- inside-solid test by primitives (fluid filling) ---- */
static int inside_one(const struct scene *sc, const struct scene_solid *so, const double *x)
{
    const int dim = sc->dim;
    switch (so->kind) {
    case SOLID_BOX: {
        int in = 1;
        for (int k = 0; k < dim; k++)
            if (x[k] <= so->lo[k] || x[k] >= so->hi[k]) in = 0;
        if (!so->hollow) return in;
        /* a tank: solid beyond each closed face */
        for (int k = 0; k < dim; k++) {
            if (x[k] < so->lo[k] && !(so->open_faces & (1u << (2 * k)))) return 1;
            if (x[k] > so->hi[k] && !(so->open_faces & (1u << (2 * k + 1)))) return 1;
        }
        return 0;
    }
    case SOLID_CYLINDER: {
        double ax[3] = {0, 0, 0}, d[3], L2 = 0.0, t = 0.0;
        if (dim == 2) {
            double r2 = 0.0;
            for (int k = 0; k < 2; k++) r2 += (x[k] - so->p0[k]) * (x[k] - so->p0[k]);
            return so->hollow ? r2 > so->radius * so->radius : r2 < so->radius * so->radius;
        }
        for (int k = 0; k < 3; k++) {
            ax[k] = so->p1[k] - so->p0[k];
            d[k] = x[k] - so->p0[k];
            L2 += ax[k] * ax[k];
            t += d[k] * ax[k];
        }
        t /= L2;
        if (t < 0.0 || t > 1.0) return 0;
        double r2 = 0.0;
        for (int k = 0; k < 3; k++) {
            double e = d[k] - t * ax[k];
            r2 += e * e;
        }
        return so->hollow ? r2 > so->radius * so->radius : r2 < so->radius * so->radius;
    }
    case SOLID_PLANE: {
        double s = 0.0;
        for (int k = 0; k < dim; k++) s += (x[k] - so->p0[k]) * so->normal[k];
        return s < 0.0;
    }
    case SOLID_MESH: /* STL or generated mesh: parity of ray crossings */
        return so->hollow ? !stl_inside(stl_get(so->mesh), x) : stl_inside(stl_get(so->mesh), x);
    case SOLID_POLYGON:
    default:
        /* polygons are sheets: the fill only keeps clear of them by distance */
        return 0;
    }
}

static int inside_any(const struct scene *sc, const double x[3], int meshes)
{
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *so = &sc->solid[i];
        if (!meshes && so->kind == SOLID_MESH) continue;
        for (int r = 0; r < (so->repeat > 0 ? so->repeat : 1); r++) {
            double y[3];
            for (int k = 0; k < 3; k++) y[k] = x[k] - r * so->step[k];
            if (inside_one(sc, so, y)) return 1;
        }
    }
    return 0;
}

int sim_inside_solid(const struct scene *sc, const double x[3]) { return inside_any(sc, x, 1); }

static int in_solid_cb(const void *sc, const double x[3]) { return sim_inside_solid(sc, x); }
/* the primitives only: a mesh's test is a pass over its triangles */
static int in_primitive_cb(const void *sc, const double x[3]) { return inside_any(sc, x, 0); }

/* The largest speed the scene can make: v_ref, the fluid blocks' and inflows' speeds, the
 * rain's terminal speed and the free fall over the height of water and domain below it. */
double sim_largest_speed(const struct scene *sc)
{
    const int vert = scene_vertical_axis(sc);
    double g = 0.0;
    for (int k = 0; k < 3; k++) g += sc->gravity[k] * sc->gravity[k];
    g = sqrt(g);
    double v = sc->v_ref;
    double zmin = sc->hi[vert], zmax = sc->lo[vert];
    for (int i = 0; i < sc->nfluid; i++) {
        const double top =
            sc->fluid[i].surface > sc->fluid[i].lo[vert] ? sc->fluid[i].surface : sc->fluid[i].hi[vert];
        if (top > zmax) zmax = top;
        if (sc->fluid[i].lo[vert] < zmin) zmin = sc->fluid[i].lo[vert];
        double sp = 0.0;
        for (int k = 0; k < 3; k++) sp += sc->fluid[i].velocity[k] * sc->fluid[i].velocity[k];
        if (sqrt(sp) > v) v = sqrt(sp);
    }
    for (int i = 0; i < sc->ninflow; i++) {
        if (sc->inflow[i].hi[vert] > zmax) zmax = sc->inflow[i].hi[vert];
        if (sc->inflow[i].lo[vert] < zmin) zmin = sc->inflow[i].lo[vert];
        if (sc->inflow[i].velocity > v) v = sc->inflow[i].velocity;
    }
    for (int i = 0; i < sc->nrain; i++) {
        if (sc->rain[i].hi[vert] > zmax) zmax = sc->rain[i].hi[vert];
        double vt = sc->rain[i].terminal ? raindrop_terminal_velocity(sc->rain[i].drop_diameter) : 0.0;
        if (vt > v) v = vt;
    }
    /* free fall over the whole height of water and domain below it */
    if (sc->lo[vert] < zmin) zmin = sc->lo[vert];
    double vf = zmax > zmin ? sqrt(2.0 * g * (zmax - zmin)) : 0.0;
    if (vf > v) v = vf;
    if (v <= 0.0) v = 1.0;
    return v;
}

/* Speed of sound: the scene's, or 10 x the largest speed the scene can make. */
static double auto_c0(const struct scene *sc) { return sc->c0 > 0.0 ? sc->c0 : 10.0 * sim_largest_speed(sc); }

static int sim_owns(const void *ctx, const double x[3])
{
    const struct sim *m = ctx;
    return decomp_owner(&m->dec, x) == m->rank;
}

/* The initial lattice of the fluid blocks. Ids are lattice indices (block by block), so a
 * particle has the same id whichever rank makes it. count != NULL: add each valid lattice
 * point to the load map `count` (this rank tests every nranks-th point; the caller sums
 * over ranks); otherwise create the particles this rank owns. */
static void fill_fluid(struct sim *m, double *count)
{
    const struct scene *sc = m->sc;
    const int dim = sc->dim, vert = scene_vertical_axis(sc);
    const double dx = sc->dx;
    int64_t base = 0, made = 0;
    for (int b = 0; b < sc->nfluid; b++) {
        const struct scene_fluid *f = &sc->fluid[b];
        long n[3] = {1, 1, 1};
        for (int k = 0; k < dim; k++) n[k] = (long)floor((f->hi[k] - f->lo[k]) / dx + 1e-9);
        const double surf = f->surface > f->lo[vert] ? f->surface : f->hi[vert];
        for (long iz = 0; iz < n[2]; iz++)
            for (long iy = 0; iy < n[1]; iy++)
                for (long ix = 0; ix < n[0]; ix++) {
                    const int64_t id = base + (iz * n[1] + iy) * n[0] + ix;
                    double x[3] = {f->lo[0] + (ix + 0.5) * dx, f->lo[1] + (iy + 0.5) * dx,
                                   dim == 3 ? f->lo[2] + (iz + 0.5) * dx : 0.0};
                    if (count ? id % m->nranks != m->rank : !sim_owns(m, x)) continue;
                    if (sim_inside_solid(sc, x)) continue;
                    struct bnd_hit hit;
                    bnd_nearest(&m->bp, x, m->wp.support, &hit);
                    /* keep the lattice half a spacing clear of every wall */
                    if (hit.idx >= 0 && hit.dist < 0.5 * dx * (1.0 - 1e-6)) continue;
                    if (count) {
                        const struct decomp *d = &m->dec;
                        const int j = d->axis2 < 0 ? 0 : decomp_column(d, x[d->axis2]);
                        count[(size_t)decomp_slab(d, x[d->axis]) * (size_t)d->nc_max + (size_t)j] +=
                            balance_weight(m, hit.idx >= 0 ? hit.dist : 1e30);
                        continue;
                    }
                    double p = f->pressure == PRESS_HYDROSTATIC
                                   ? -m->sp.rho0 * sc->gravity[vert] * (surf - x[vert])
                                   : 0.0;
                    if (p < 0.0) p = 0.0;
                    size_t a = part_add(&m->s, x, f->velocity, sph_density(&m->sp, p), m->mass, id, PT_FLUID);
                    m->s.pres[a] = p;
                    made++;
                }
        base += (int64_t)n[0] * n[1] * n[2];
    }
    if (base >= (int64_t)1 << SRC_ID_SHIFT)
        err_fatal("%lld lattice points of fluid: more than ids allow", (long long)base);
    if (!count) m->n_initial = made;
}

/* The slab axis: the scene's, or the longest horizontal extent of the domain. Not of the
 * fluid at t = 0: a dam break's column is wider than long, and its water then runs along
 * the domain; the domain is where water can go, and along a street it is the street's
 * axis. */
static int split_axis(const struct scene *sc)
{
    if (sc->split_axis > 0) return sc->split_axis - 1;
    const int vert = scene_vertical_axis(sc);
    int best = vert == 0 ? 1 : 0;
    for (int k = 0; k < sc->dim; k++)
        if (k != vert && sc->hi[k] - sc->lo[k] > sc->hi[best] - sc->lo[best]) best = k;
    return best;
}

/* 1 for the slabs (or columns) within `margin` (m) of one this rank owns, wrapping along
 * a periodic split axis; mask has ns * nc_max entries. */
static unsigned char *near_own(const struct sim *m, double margin)
{
    const struct decomp *d = &m->dec;
    const int ns = d->ns, ncm = d->nc_max, nc = d->nc;
    const int k = (int)ceil(margin / d->w), wrap = m->sc->periodic[d->axis];
    const int kc = nc > 1 ? k : ncm; /* slabs: every column of an owned slab */
    unsigned char *mask = err_calloc((size_t)ns * (size_t)ncm, 1);
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < nc; j++) {
            if (d->part[(size_t)i * (size_t)nc + (size_t)j] != m->rank) continue;
            for (int di = -k; di <= k; di++) {
                int ii = i + di;
                if (wrap) ii = (ii % ns + ns) % ns;
                if (ii < 0 || ii >= ns) continue;
                const int jc = nc > 1 ? j : 0;
                for (int jj = jc - kc; jj <= jc + kc; jj++)
                    if (jj >= 0 && jj < ncm) mask[(size_t)ii * (size_t)ncm + (size_t)jj] = 1;
            }
        }
    return mask;
}

/* Boundary points of `full` that this rank's queries can reach (all of them when mask
 * is NULL or with one rank), into m->bp and, for the mixing length, m->bp_far. Filtering
 * keeps the points' order and the cell lattice, so every nearest-point query returns what
 * it returns with all points.
 * Reach of the queries: the nearest wall of an owned particle and the image test (3
 * supports from the particle), plus one support of drift before migration. */
static void keep_boundary(struct sim *m, const struct bnd_points *full, const unsigned char *mask_near,
                          const unsigned char *mask_far)
{
    const struct scene *sc = m->sc;
    const struct decomp *d = &m->dec;
    bnd_free(&m->bp);
    bnd_init(&m->bp, sc->dim);
    bnd_free(&m->bp_far);
    bnd_init(&m->bp_far, sc->dim);
    const int far = m->sp.eddy && m->sp.mixing;
    m->bp.edges = m->bp_far.edges = sc->wall_edges == EDGES_EDGE;
    for (size_t i = 0; i < full->n; i++) {
        size_t c = 0;
        if (mask_near) {
            const double *x = full->pos + 3 * i;
            const int j = d->axis2 < 0 ? 0 : decomp_column(d, x[d->axis2]);
            c = (size_t)decomp_slab(d, x[d->axis]) * (size_t)d->nc_max + (size_t)j;
        }
        if (!mask_near || mask_near[c]) bnd_add_copy(&m->bp, full, i);
        if (far && (!mask_far || mask_far[c])) bnd_add_copy(&m->bp_far, full, i);
    }
    bnd_build_cells(&m->bp, sc->lo, sc->hi, bnd_cell_for(&m->bp, m->kern.support), sc->periodic);
    bnd_compact(&m->bp);
    if (far) {
        bnd_build_cells(&m->bp_far, sc->lo, sc->hi, bnd_cell_for(&m->bp_far, sc->mixing_length_max),
                        sc->periodic);
        bnd_compact(&m->bp_far);
    }
    if (!mask_near) m->n_bp_scene = (long)full->n;
}

/* Sample the scene's boundary points again and keep those near this rank's region
 * (after a new partition). */
static void reload_boundary(struct sim *m)
{
    if (m->nranks == 1) return;
    struct bnd_points full;
    struct err_msg e = {{0}};
    bnd_init(&full, m->sc->dim);
    if (geom_sample_scene(m->sc, scene_bp_spacing(m->sc), &full, &e) != ISPH_OK)
        err_fatal("boundary points could not be sampled again: %s", e.text); /* did at set-up */
    const double S = m->kern.support;
    unsigned char *mn = near_own(m, 4.0 * S), *mf = near_own(m, m->sc->mixing_length_max + 2.0 * S);
    keep_boundary(m, &full, mn, mf);
    free(mn);
    free(mf);
    bnd_free(&full);
}

/* Mixing length kappa min(d_wall, d_max) of every owned particle (mixing_length model). */
static void update_mixing_length(struct sim *m)
{
    if (!(m->sp.eddy && m->sp.mixing)) return;
    const double dmax = m->sc->mixing_length_max;
    for (size_t a = 0; a < m->s.n; a++) {
        struct bnd_hit hit;
        bnd_nearest(&m->bp_far, m->s.pos + 3 * a, dmax, &hit);
        double d = hit.idx >= 0 ? fabs(hit.dist) : dmax;
        m->s.lmix[a] = m->sc->kappa * (d < dmax ? d : dmax);
    }
}

/* Migration, ghosts and neighbour lists at the current positions (phases 9b-f of the
 * file comment): own ghosts first (wall images of owned particles, periodic copies), then
 * the halo of the other ranks' entries, then cells and lists over all of them. */
static void build_neighbours(struct sim *m)
{
    struct part_store *s = &m->s;
    part_clear_ghosts(s);
    halo_migrate(&m->halo, &m->dec, s);
    if (balance_check(m)) {
        /* a new map: the boundary points this rank keeps, then the particles, follow it */
        reload_boundary(m);
        halo_migrate(&m->halo, &m->dec, s);
        balance_imbalance(m);
    }
    cells_sort_owned(&m->cells, s, m->kern.support);
    if (s->n) memcpy(s->vvis, s->vel, 3 * s->n * sizeof *s->vel);
    wall_images(&m->wp, &m->sp, &m->bp, s, &m->img);
    wall_images_refresh(&m->img, s);
    periodic_ghosts(&m->per, s);
    halo_build(&m->halo, &m->dec, s);
    cells_build(&m->cells, s, 0.5 * m->kern.support);
    nlist_build_kern(&m->nl, &m->cells, s, &m->kern);
}

/* Ghost velocities after the owned velocities changed: images through their map, then
 * periodic copies in creation order (a copy of an image follows its refreshed image),
 * then the halo from the other ranks. */
static void refresh_ghost_velocities(struct sim *m)
{
    struct part_store *s = &m->s;
    if (s->n) memcpy(s->vvis, s->vel, 3 * s->n * sizeof *s->vel);
    wall_images_refresh(&m->img, s);
    for (size_t g = 0; g < s->n_ghost; g++)
        if (s->ghost_kind[g] == GK_PERIODIC) {
            const size_t a = (size_t)s->ghost_src[g], e = s->n + g;
            for (int k = 0; k < 3; k++) {
                s->vel[3 * e + k] = s->vel[3 * a + k];
                s->vvis[3 * e + k] = s->vvis[3 * a + k];
            }
        }
    halo_refresh_velocity(&m->halo, &m->dec, s);
}

int sim_setup(struct sim *m, const struct scene *sc, MPI_Comm comm, struct err_msg *e)
{
    memset(m, 0, sizeof *m);
    m->sc = sc;
    m->comm = comm;
    MPI_Comm_rank(comm, &m->rank);
    MPI_Comm_size(comm, &m->nranks);
    const int dim = sc->dim;
    m->dx = sc->dx;
    m->h = scene_h(sc);
    kern_init_kind(&m->kern, dim, m->h, sc->kernel);
    part_init(&m->s, dim);
    cells_init(&m->cells, dim);
    nlist_init(&m->nl);
    bnd_init(&m->bp, dim);

    struct sph_params *sp = &m->sp;
    sp->dim = dim;
    sp->rho0 = sc->rho0;
    sp->c0 = auto_c0(sc);
    sp->gamma = sc->gamma;
    sp->B = sc->rho0 * sp->c0 * sp->c0 / sc->gamma;
    sp->wall_pull = sc->wall_tension;
    sp->nu = sc->nu;
    sp->visc_form = sc->visc_form;
    sp->eddy = sc->eddy_viscosity;
    sp->mixing = sc->eddy_model == EDDY_MIXING_LENGTH;
    const double ls = sc->cs * sc->delta_factor * m->h;
    sp->ls2 = ls * ls;
    sp->diffusion = sc->density_diffusion;
    sp->delta_hc0 = sc->delta_sph * m->h * sp->c0;
    /* Fourtakas et al. (2019): the hydrostatic density difference of a pair, linearised
     * (rho_H(a) - rho_H(b) = rho0 g.r_ab / c0^2; relative error (gamma - 1) g r / (2 c0^2),
     * 1e-3 over a kernel support at c0 = 20 m/s), is taken out of delta-SPH's rho_a - rho_b,
     * so that still water diffuses nothing; the full gravity vector, as the wall images'
     * hydrostatic pressure (wall.c) */
    sp->delta_hydro = sc->delta_form == DELTA_FOURTAKAS;
    for (int k = 0; k < 3; k++)
        sp->drho_h[k] = sp->delta_hydro ? sc->rho0 * sc->gravity[k] / (sp->c0 * sp->c0) : 0.0;
    sp->eta2 = 0.01 * m->h * m->h;
    sp->av = sc->alpha * m->h * sp->c0;
    memcpy(sp->gravity, sc->gravity, sizeof sp->gravity);

    m->wp.mode = sc->wall_mode;
    m->wp.support = m->kern.support;
    m->wp.hb = sc->hb > 0.0 ? sc->hb : sc->dx;
    m->wp.layer = sc->dx;
    m->wp.dmin = 0.25 * sc->dx;
    m->wp.film_eq10 = sc->film_normal == FILM_EQ10;
    m->wp.layer_floor = !sc->layer_tension;
    m->wp.in_solid = in_solid_cb;
    m->wp.in_primitive = in_primitive_cb;
    m->wp.in_solid_ctx = m->sc;
    m->wp.ysample = sc->wall_sample > 0.0 ? sc->wall_sample : sc->wall_sample < 0.0 ? 0.0 : 2.0 * sc->dx;
    { /* gravity direction for the wall treatment under ceilings (wall.c) */
        const double gl = sqrt(sc->gravity[0] * sc->gravity[0] + sc->gravity[1] * sc->gravity[1] +
                               sc->gravity[2] * sc->gravity[2]);
        for (int k = 0; k < 3; k++) m->wp.gdir[k] = gl > 0.0 ? sc->gravity[k] / gl : 0.0;
    }
    wall_law_init(&m->law, sc->kappa, sc->log_b, sc->ks, sc->nu);

    m->per.dim = dim;
    m->per.support = m->kern.support;
    for (int k = 0; k < 3; k++) {
        m->per.on[k] = sc->periodic[k];
        m->per.lo[k] = sc->lo[k];
        m->per.hi[k] = sc->hi[k];
    }

    /* what the scene will allocate, before anything large is (the loader checked it for
     * the command line's ranks; this is for every caller, on this communicator) */
    if (est_check(sc, comm, e) != ISPH_OK) return ISPH_ERR;
    /* all boundary points first: the first partition needs the whole fluid fill */
    {
        struct bnd_points full;
        bnd_init(&full, dim);
        if (geom_sample_scene(sc, scene_bp_spacing(sc), &full, e) != ISPH_OK) {
            bnd_free(&full);
            return ISPH_ERR;
        }
        bnd_init(&m->bp_far, dim);
        keep_boundary(m, &full, NULL, NULL);
        bnd_free(&full);
    }

    m->mass = sc->rho0 * pow(sc->dx, dim);
    /* fewer fluid neighbours than 1/8 of a full kernel's = spray; rounded up, so that at
     * h = 1.3 dx a 2-D drop of three (two neighbours each, 1/8 being 2.65) is spray: 2 or
     * fewer in 2-D, 9 or fewer in 3-D (1/8 being 9.2) */
    {
        const double r = 2.0 * m->h / sc->dx;
        const double full = dim == 2 ? KERN_PI * r * r : 4.0 / 3.0 * KERN_PI * r * r * r;
        m->n_spray = (size_t)ceil(full / 8.0);
    }
    /* slabs of one support across the split axis; columns along the other horizontal
     * axis (2-D: the vertical) where one slab is too heavy for a rank */
    {
        const int ax = split_axis(sc), vert = scene_vertical_axis(sc);
        int ax2 = -1;
        for (int k = 0; k < dim; k++)
            if (k != ax && (k != vert || dim == 2)) ax2 = k;
        decomp_init(&m->dec, comm, dim, sc->lo, sc->hi, ax, ax2, m->kern.support, sc->rebalance);
        /* what a step reads around a particle: the kernel support, and the wall law's
         * sample point sample_height above the wall with the support around it */
        halo_init(&m->halo, comm, m->kern.support, m->wp.mode == WALL_LAW ? m->wp.ysample : 0.0);
        halo_set_walls(&m->halo, &m->dec, m->bp.normal, m->bp.pos, m->bp.n);
        const size_t nf = (size_t)m->dec.ns * (size_t)m->dec.nc_max;
        double *cnt = err_calloc(nf, sizeof *cnt), *load = err_malloc(nf * sizeof *load);
        fill_fluid(m, cnt);
        MPI_Allreduce(cnt, load, (int)nf, MPI_DOUBLE, MPI_SUM, comm);
        decomp_partition(&m->dec, load);
        free(cnt);
        free(load);
        reload_boundary(m);
    }
    fill_fluid(m, NULL);
    src_init(&m->src, sc, &m->s, m->mass, sc->rho0, sim_owns, m, comm);
    iface_rec_init(&m->rec, sc);
    for (size_t a = 0; a < m->s.n; a++)
        if (m->s.type[a] == PT_INFLOW) m->s.pres[a] = 0.0;
    wall_find(&m->wp, &m->bp, &m->s);
    update_mixing_length(m);
    build_neighbours(m);
    /* eddy viscosity and tangential divergence of the initial state */
    sph_pass_density(&m->sp, &m->kern, &m->s, &m->nl);
    /* the first force pass reads nut of the halo copies as one rank reads its own
     * particles: the value just computed (an inflow starts at speed, so it is not 0) */
    halo_refresh_nut(&m->halo, &m->dec, &m->s);
    return ISPH_OK;
}

void sim_free(struct sim *m)
{
    part_free(&m->s);
    bnd_free(&m->bp);
    bnd_free(&m->bp_far);
    cells_free(&m->cells);
    nlist_free(&m->nl);
    src_free(&m->src);
    iface_rec_free(&m->rec);
    wall_law_free(&m->law);
    wall_image_map_free(&m->img);
    decomp_free(&m->dec);
    halo_free(&m->halo);
    free(m->old_pos);
    memset(m, 0, sizeof *m);
}

/* dt from the acoustic CFL, force and viscous conditions (global minimum). */
static double time_step(const struct sim *m)
{
    const struct part_store *s = &m->s;
    double vmax = 0.0, amax = 0.0, numax = m->sp.nu;
    for (size_t a = 0; a < s->n; a++) {
        if (s->type[a] != PT_FLUID) continue;
        const double *v = s->vel + 3 * a, *ac = s->acc + 3 * a;
        double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        double a2 = ac[0] * ac[0] + ac[1] * ac[1] + ac[2] * ac[2];
        if (v2 > vmax) vmax = v2;
        if (a2 > amax) amax = a2;
        if (m->sp.nu + s->nut[a] > numax) numax = m->sp.nu + s->nut[a];
    }
    vmax = sqrt(vmax);
    amax = sqrt(amax);
    const double h = m->h;
    double dt = m->sc->cfl * h / (m->sp.c0 + vmax);
    if (amax > 0.0) dt = fmin(dt, 0.25 * sqrt(h / amax));
    dt = fmin(dt, 0.125 * h * h / numax);
    dt = fmin(dt, m->sc->dt_max);
    double g;
    MPI_Allreduce(&dt, &g, 1, MPI_DOUBLE, MPI_MIN, m->comm);
    /* land exactly on an output time */
    if (m->t_stop > m->t && m->t_stop - m->t < g * 1.001) g = m->t_stop - m->t;
    return g;
}

static int check_state(struct sim *m)
{
    const struct part_store *s = &m->s;
    const double r0 = m->sp.rho0;
    long bad = -1;
    const char *what = NULL;
    for (size_t a = 0; a < s->n && bad < 0; a++) {
        const double *x = s->pos + 3 * a, *v = s->vel + 3 * a;
        if (!isfinite(x[0] + x[1] + x[2]) || !isfinite(v[0] + v[1] + v[2]) || !isfinite(s->rho[a])) {
            bad = (long)a;
            what = "a position, velocity or density is not a number";
        } else if (fabs(s->rho[a] / r0 - 1.0) > SIM_RHO_TOL) {
            bad = (long)a;
            what = "density far outside the equation of state's range (rho/rho0 - 1 beyond +-25 %)";
        }
    }
    int local = bad >= 0, any = 0;
    char msg[512] = "";
    if (local)
        snprintf(msg, sizeof msg,
                 "unstable at step %ld, t = %.6g s: particle id %lld at (%.6g, %.6g, %.6g): %s "
                 "(rho = %.6g kg/m^3, |v| = %.4g m/s)",
                 m->step, m->t, (long long)s->id[bad], s->pos[3 * bad], s->pos[3 * bad + 1],
                 s->pos[3 * bad + 2], what, s->rho[bad],
                 sqrt(s->vel[3 * bad] * s->vel[3 * bad] + s->vel[3 * bad + 1] * s->vel[3 * bad + 1] +
                      s->vel[3 * bad + 2] * s->vel[3 * bad + 2]));
    MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_MAX, m->comm);
    if (!any) return ISPH_OK;
    /* the lowest rank that saw it reports */
    int who = local ? m->rank : m->nranks, first;
    MPI_Allreduce(&who, &first, 1, MPI_INT, MPI_MIN, m->comm);
    if (m->rank == first) memcpy(m->why, msg, sizeof msg);
    MPI_Bcast(m->why, sizeof m->why, MPI_CHAR, first, m->comm);
    m->unstable = 1;
    return ISPH_ERR;
}

/* Wall-clock time of a phase of the step, accumulated (s). */
static double lap(struct sim *m, double t0, int phase)
{
    const double t = MPI_Wtime();
    m->t_phase[phase] += t - t0;
    return t;
}

int sim_step(struct sim *m)
{
    struct part_store *s = &m->s;
    double t0 = MPI_Wtime();
    /* 1. forces at x^n with p^n, v^n and the eddy viscosity of the last density pass */
    sph_pass_force(&m->sp, &m->kern, s, &m->nl);
    for (size_t a = 0; a < s->n; a++)
        if (s->type[a] != PT_FLUID) s->acc[3 * a] = s->acc[3 * a + 1] = s->acc[3 * a + 2] = 0.0;
    /* the speed the wall law reads (eq. 9), in the resolved flow above the near-wall layer,
     * and the layer thickness: neither needs dt, and doing this wall work before the global
     * dt reduction lets a rank with more walls and fewer pairs catch up there instead of
     * waiting (measured on 2 ranks: 0.5 s of 6.9 s waited at the reduction otherwise) */
    wall_sample_velocity(&m->wp, &m->kern, &m->cells, s);
    wall_layer_thickness(&m->wp, &m->kern, s, &m->nl);
    t0 = lap(m, t0, SIM_T_FORCE);
    /* 2. time step (global minimum) */
    const double dt = time_step(m);
    t0 = lap(m, t0, SIM_T_DT);
    m->dt = dt;
    const int truncated = m->t_stop > m->t && dt == m->t_stop - m->t;
    if (dt < m->sc->dt_min && !truncated) {
        snprintf(m->why, sizeof m->why,
                 "unstable at step %ld, t = %.6g s: time step %.3g s fell below dt_min = %.3g s", m->step,
                 m->t, dt, m->sc->dt_min);
        m->unstable = 1;
        return ISPH_ERR;
    }
    memset(&m->ws, 0, sizeof m->ws);
    /* 3. kick: v^{n+1} (eq. 1, or eq. 8-10 near walls) */
    for (size_t a = 0; a < s->n; a++)
        if (s->type[a] == PT_FLUID) m->ws.near_wall += wall_update_velocity(&m->wp, &m->law, s, a, dt);
    t0 = lap(m, t0, SIM_T_WALL);
    /* 4-5. density with the new velocities (eq. 5): updating v with rho^n and rho with
     * v^{n+1} is the symplectic Euler pair, stable for the acoustic oscillation where
     * updating both from the old state (forward Euler) grows without bound */
    refresh_ghost_velocities(m);
    sph_pass_density(&m->sp, &m->kern, s, &m->nl);
    for (size_t a = 0; a < s->n; a++)
        if (s->type[a] == PT_FLUID) {
            /* spray: a drop with almost no neighbours is at atmospheric pressure; the
             * continuity equation, which needs a full kernel, would otherwise drive the
             * density of a separating pair of drops far from rho0. Its wall images are not
             * water: a drop left alone on a bar's top has a dozen of them, and counted as
             * neighbours they kept it out of this rule while its density fell and the
             * tension pulled it into the bar (tests/validate_film.c) */
            size_t nfluid = 0;
            for (size_t q = m->nl.start[a]; q < m->nl.start[a + 1] && nfluid < m->n_spray; q++)
                nfluid += !part_is_image(s, (size_t)m->nl.nbr[q]);
            if (nfluid < m->n_spray)
                s->rho[a] = m->sp.rho0;
            else
                s->rho[a] += dt * s->drho[a];
            /* films, and the near-wall layer with wall.layer_tension = off (wall.c) */
            if (s->rho[a] < m->sp.rho0 && wall_no_tension(&m->wp, s, a)) s->rho[a] = m->sp.rho0;
            s->pres[a] = sph_pressure(&m->sp, s->rho[a]);
        }
    t0 = lap(m, t0, SIM_T_DENSITY);
    /* 6. drift with v^{n+1}; gauges and interfaces see the crossings; periodic wrap; wall guard */
    part_clear_ghosts(s);
    if (m->old_cap < s->n) {
        m->old_cap = s->n + s->n / 2 + 16;
        m->old_pos = err_realloc(m->old_pos, 3 * m->old_cap * sizeof *m->old_pos);
    }
    if (s->n) memcpy(m->old_pos, s->pos, 3 * s->n * sizeof *s->pos);
    for (size_t a = 0; a < s->n; a++)
        if (s->type[a] == PT_FLUID)
            for (int k = 0; k < 3; k++) s->pos[3 * a + k] += dt * s->vel[3 * a + k];
    src_gauges(&m->src, m->sc, s, m->old_pos);
    iface_rec_step(&m->rec, m->sc, s, m->old_pos, m->t, dt, m->step + 1);
    periodic_wrap(&m->per, s);
    wall_guard_images(&m->wp, &m->bp, s, &m->ws, &m->img);
    /* 7. sources and sinks */
    const size_t n_before = s->n;
    src_inflow_step(&m->src, m->sc, s, m->t, dt, m->sp.rho0, m->sp.gravity, eos_rho_cb, &m->sp);
    src_rain_step(&m->src, s, m->t, dt, m->sp.rho0);
    for (size_t a = 0; a < s->n; a++) {
        /* new particles, and buffer particles that became fluid (marked -1e30) */
        if (a < n_before && s->wdist[a] != -1e30) continue;
        wall_find_one(&m->wp, &m->bp, s, a);
    }
    src_remove(&m->src, m->sc, s);
    m->t = truncated ? m->t_stop : m->t + dt;
    m->step++;
    /* 8. stability, then 9. ghosts and neighbours at x^{n+1} for the next step */
    if (check_state(m) != ISPH_OK) return ISPH_ERR;
    t0 = lap(m, t0, SIM_T_MOVE);
    update_mixing_length(m);
    build_neighbours(m);
    lap(m, t0, SIM_T_NEIGHBOURS);
    return ISPH_OK;
}

void sim_diag(const struct sim *m, struct sim_diag *d)
{
    const struct part_store *s = &m->s;
    memset(d, 0, sizeof *d);
    /* mass and kinetic energy per fluid particle, summed reproducibly (rsum.h) */
    double *term = err_malloc((2 * s->n + 2) * sizeof *term);
    size_t nt = 0;
    double mx[3] = {0.0, -1e300, -1e300}; /* vmax, -rho_min, rho_max */
    long cnt[5] = {0, 0, m->ws.near_wall, m->ws.clamped, m->ws.penetrations};
    for (size_t a = 0; a < s->n; a++) {
        if (s->type[a] != PT_FLUID) {
            cnt[1]++;
            continue;
        }
        cnt[0]++;
        const double *v = s->vel + 3 * a;
        const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        term[2 * nt] = s->mass[a];
        term[2 * nt + 1] = 0.5 * s->mass[a] * v2;
        nt++;
        if (sqrt(v2) > mx[0]) mx[0] = sqrt(v2);
        if (-s->rho[a] > mx[1]) mx[1] = -s->rho[a];
        if (s->rho[a] > mx[2]) mx[2] = s->rho[a];
    }
    double gl[2] = {rsum(term, nt, 2, m->comm), rsum(term + 1, nt, 2, m->comm)}, gmx[3];
    free(term);
    long gcnt[5];
    MPI_Allreduce(mx, gmx, 3, MPI_DOUBLE, MPI_MAX, m->comm);
    MPI_Allreduce(cnt, gcnt, 5, MPI_LONG, MPI_SUM, m->comm);
    d->time = m->t;
    d->dt = m->dt;
    d->step = m->step;
    d->n_fluid = gcnt[0];
    d->n_buffer = gcnt[1];
    d->near_wall = gcnt[2];
    d->clamped = gcnt[3];
    d->penetrations = gcnt[4];
    d->mass = gl[0];
    d->ekin = gl[1];
    d->vmax = gmx[0];
    d->rho_min = -gmx[1];
    d->rho_max = gmx[2];
    /* source counters are identical on every rank only after a reduction */
    int64_t sc[3] = {m->src.n_inflow, m->src.n_left, 0};
    for (int q = 0; q < m->src.nsink; q++) sc[2] += m->src.n_sink[q];
    int64_t gsc[3];
    MPI_Allreduce(sc, gsc, 3, MPI_INT64_T, MPI_SUM, m->comm);
    int64_t n0 = m->n_initial;
    MPI_Allreduce(&n0, &d->n_initial, 1, MPI_INT64_T, MPI_SUM, m->comm);
    d->n_inflow = gsc[0];
    d->n_rain = m->src.n_rain; /* drawn identically on every rank */
    d->n_removed = gsc[1] + gsc[2];
    d->balance = d->n_initial + d->n_inflow + d->n_rain - d->n_fluid - d->n_removed;
}

void sim_describe_decomp(const struct sim *m, char *buf, size_t len)
{
    decomp_describe(&m->dec, m->s.n, buf, len);
    if (m->rank != 0 || m->nranks == 1) return;
    const size_t l = strlen(buf);
    snprintf(buf + l, len - l, ", halo %zu entries on rank 0", m->halo.nrecv);
}

void sim_memory_parts(const struct sim *m, struct sim_mem *mm)
{
    const struct part_store *s = &m->s;
    const struct nlist *nl = &m->nl;
    const struct cells *c = &m->cells;
    const struct halo *h = &m->halo;
    mm->fields = s->cap * part_bytes_per_particle() +
                 s->ghost_cap * (sizeof *s->ghost_src + sizeof *s->ghost_kind + sizeof *s->ghost_key);
    mm->pairs = nl->cap_nbr * sizeof *nl->nbr + nl->cap_start * sizeof *nl->start +
                nl->cap_f * sizeof *nl->f + (nl->tmp ? (nl->cap_tmp + 1) * sizeof *nl->tmp : 0);
    mm->cells = c->cap_cell * sizeof *c->start + c->cap_order * sizeof *c->order +
                c->cap_key * sizeof *c->key + c->cap_o * (sizeof *c->oid + 3 * sizeof *c->ox);
    mm->boundary = bnd_bytes(&m->bp) + bnd_bytes(&m->bp_far);
    mm->images = wall_image_map_bytes(&m->img);
    mm->halo = h->cap_sidx * sizeof *h->sidx + h->cap_sbuf + h->cap_rbuf +
               h->cap_pair * (sizeof *h->pair_e + sizeof *h->pair_r) +
               (size_t)h->nranks * 5 * sizeof *h->scount + /* scount, sdispl, rcount, rdispl, mark */
               (size_t)(m->dec.ns + m->dec.nc_max) * sizeof *h->ext_s;
    mm->other =
        (size_t)m->dec.ns * (size_t)m->dec.nc_max * sizeof *m->dec.part + 3 * m->old_cap * sizeof *m->old_pos;
    mm->total = mm->fields + mm->pairs + mm->cells + mm->boundary + mm->images + mm->halo + mm->other;
}

size_t sim_memory(const struct sim *m)
{
    struct sim_mem mm;
    sim_memory_parts(m, &mm);
    return mm.total;
}

/* ---- checkpoints (checkpoint.c) ---- */

int sim_checkpoint(const struct sim *m, const struct ckpt_run *run, const char *path, struct err_msg *e)
{
    return ckpt_write(m, run, path, e);
}

int sim_restore(struct sim *m, struct ckpt_run *run, const char *path, struct err_msg *e)
{
    if (ckpt_read(m, run, path, e) != ISPH_OK) return ISPH_ERR;
    /* a map for the particles read (each rank holds a slice of the file), its boundary
     * points, then migration, ghosts and neighbours as after a step */
    balance_repartition(m);
    reload_boundary(m);
    build_neighbours(m);
    return ISPH_OK;
}
