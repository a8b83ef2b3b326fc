/* estimate.c - what a scene will allocate, from the scene alone (see estimate.h).
 *
 * The terms, each an upper estimate of what sim_setup and the run hold (src/sim.c):
 *  - particles at most at once: the fluid blocks' lattices, what the inflows bring over
 *    time.t_end (face lattice x speed x active time / dx, plus their buffers) and the rain
 *    (intensity x plan area x active time / dx^dim), their sum bounded by the domain's
 *    volume / dx^dim (particles leaving the domain are removed); each particle with its
 *    ghosts (wall images, periodic and halo copies), the store's spare room and its
 *    neighbour list (a full kernel's neighbours, index and kernel factor);
 *  - boundary points: every solid's sampling grid, copy by copy (boxes and planes clipped to
 *    the domain as geometry.c clips them; polygons, cylinders and meshes whole), each held
 *    up to three times while a rank sets up (the full set, the kept set, a new sample after
 *    the first partition) with its sort arrays, and once more for the mixing length;
 *  - grids over the domain: the boundary points' link cells (half the query's reach), the
 *    mixing length's, the particles' link cells (h) and the decomposition's columns.
 * Particles and their lists are divided among the ranks; every rank holds the boundary
 * points and the grids over the whole domain while it sets up, so a node holds those once
 * per rank on it, with EST_BASE_BYTES per rank. */
#define _DEFAULT_SOURCE /* sysconf's _SC_PHYS_PAGES */
#include "estimate.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "particles.h"
#include "sources.h"
#include "stl.h"

#define EST_PI 3.14159265358979323846
/* bytes: a boundary point's arrays (boundary.h: 14 doubles, 2 int32, 1 byte) held 3 times,
 * with its two sort arrays; a link cell of the boundary grids (start, flag, fill, near
 * flags); a particles' link cell (start, counting sort); a decomposition column (load
 * maps, owner, masks, METIS graph) */
#define EST_BP_BYTES (3.0 * 121.0 + 16.0)
#define EST_BP_FAR_BYTES (121.0 + 16.0)
#define EST_BCELL_BYTES 19.0
#define EST_CELL_BYTES 16.0
#define EST_COLUMN_BYTES 64.0
/* a particle's entries in the store: itself, its ghosts and the room the store grows into */
#define EST_STORE_FACTOR 4.0

static double g_limit;                  /* --max-memory (bytes), 0 = physical memory */
static int g_nranks = 1, g_on_node = 1; /* ranks the scene runs on */

void est_set_limit(double bytes) { g_limit = bytes; }

void est_set_ranks(int nranks, int on_node)
{
    g_nranks = nranks > 0 ? nranks : 1;
    g_on_node = on_node > 0 && on_node <= g_nranks ? on_node : 1;
}

void est_ranks(int *nranks, int *on_node)
{
    *nranks = g_nranks;
    *on_node = g_on_node;
}

double est_limit(const char **what)
{
    if (g_limit > 0) {
        if (what) *what = "--max-memory";
        return g_limit;
    }
    if (what) *what = "this node's physical memory";
    const long pages = sysconf(_SC_PHYS_PAGES), psize = sysconf(_SC_PAGESIZE);
    return pages > 0 && psize > 0 ? (double)pages * (double)psize : INFINITY;
}

int est_ranks_on_node(MPI_Comm comm)
{
    MPI_Comm node;
    int n = 1;
    if (MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node) != MPI_SUCCESS) return 1;
    MPI_Comm_size(node, &n);
    MPI_Comm_free(&node);
    return n;
}

/* ---------------------------------------------------------------- particles */

/* Intervals of length L at spacing <= s (geometry.c's rule). */
static double intervals(double L, double s)
{
    const double n = ceil(L / s * (1 - 1e-12));
    return n < 1 ? 1 : n;
}

static double fluid_lattice(const struct scene *sc)
{
    double n = 0;
    for (int b = 0; b < sc->nfluid; b++) {
        double m = 1;
        for (int k = 0; k < sc->dim; k++)
            m *= floor((sc->fluid[b].hi[k] - sc->fluid[b].lo[k]) / sc->dx + 1e-9);
        n += m;
    }
    return n;
}

/* Active time of an interval t0..t1 within the run. */
static double active(const struct scene *sc, double t0, double t1)
{
    return fmax(0.0, fmin(t1, sc->t_end) - t0);
}

/* Particles inflow i brings: its buffer (sources.c: the face lattice, one support and a
 * layer deep) and what enters over the run. */
static double inflow_particles(const struct scene *sc, int i)
{
    const struct scene_inflow *o = &sc->inflow[i];
    double slots = 1, area = 1;
    for (int k = 0; k < sc->dim; k++) {
        if (k == o->axis) continue;
        const double n = fmax(1.0, floor((o->hi[k] - o->lo[k]) / sc->dx + 0.5));
        slots *= n;
        area *= n * sc->dx;
    }
    const double U = o->flow_rate > 0 ? o->flow_rate / area : o->velocity;
    const double layers = ceil(2.0 * scene_h(sc) / sc->dx) + 1;
    return slots * (layers + U * active(sc, o->t_start, o->t_end) / sc->dx);
}

static double rain_particles(const struct scene *sc, int i)
{
    const struct scene_rain *o = &sc->rain[i];
    double plan = 1;
    for (int k = 0; k < sc->dim; k++)
        if (k != scene_vertical_axis(sc)) plan *= o->hi[k] - o->lo[k];
    return o->intensity * plan * active(sc, o->t_start, o->t_end) / pow(sc->dx, sc->dim);
}

/* ---------------------------------------------------------------- boundary points */

/* The clip box of geometry.c: the domain, 3 dx wider on non-periodic axes. */
static void clip_box(const struct scene *sc, double clo[3], double chi[3])
{
    for (int a = 0; a < 3; a++) {
        const double pad = a < sc->dim && sc->periodic[a] ? 0 : 3 * sc->dx;
        clo[a] = sc->lo[a] - pad;
        chi[a] = sc->hi[a] + pad;
    }
}

/* One copy of a box, shifted by sh: its faces clipped to the clip box (sample_box). */
static double box_points(const struct scene *sc, const struct scene_solid *so, const double sh[3], double s)
{
    double clo[3], chi[3], n = 0;
    clip_box(sc, clo, chi);
    for (int a = 0; a < sc->dim; a++)
        for (int side = 0; side < 2; side++) {
            const unsigned bit = 1u << (2 * a + side);
            if ((so->hollow && (so->open_faces & bit)) || (so->dry_faces & bit)) continue;
            const double c = (side ? so->hi[a] : so->lo[a]) + sh[a];
            if (c < clo[a] || c > chi[a]) continue;
            double m = 1;
            for (int b = 0; b < sc->dim; b++) {
                if (b == a) continue;
                const double len = fmin(so->hi[b] + sh[b], chi[b]) - fmax(so->lo[b] + sh[b], clo[b]);
                m *= len > 0 ? intervals(len, s) : 0;
            }
            n += m;
        }
    return n;
}

/* A polygon: 2-D its segments; 3-D the grid over its extent in its plane (sample_planar
 * walks the whole grid, inside or not), bounded by the square of its vertices' diagonal. */
static double polygon_points(const struct scene *sc, const struct scene_solid *so, double s)
{
    double n = 0, lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < so->nvert; i++) {
        if (sc->dim == 2 && i + 1 < so->nvert)
            n +=
                intervals(hypot(so->vert[i + 1][0] - so->vert[i][0], so->vert[i + 1][1] - so->vert[i][1]), s);
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], so->vert[i][a]);
            hi[a] = fmax(hi[a], so->vert[i][a]);
        }
    }
    if (sc->dim == 2) return n;
    const double d =
        intervals(sqrt(pow(hi[0] - lo[0], 2) + pow(hi[1] - lo[1], 2) + pow(hi[2] - lo[2], 2)), s);
    return d * d;
}

/* A plane: the part inside the clip box; its area at most A_k / |n_k| for every axis k
 * (A_k the box's cross-section normal to k), twice that for the grid's bounding box. */
static double plane_points(const struct scene *sc, const struct scene_solid *so, double s)
{
    double clo[3], chi[3], L[3];
    clip_box(sc, clo, chi);
    for (int a = 0; a < 3; a++) L[a] = a < sc->dim ? chi[a] - clo[a] : 1.0;
    double best = INFINITY;
    for (int k = 0; k < sc->dim; k++) {
        /* 2-D: the line's length within the rectangle, at most L_k / |t_k| along its direction t */
        const double c = sc->dim == 2 ? fabs(so->normal[1 - k]) : fabs(so->normal[k]);
        const double A = sc->dim == 2 ? L[k] : L[0] * L[1] * L[2] / L[k];
        if (c > 1e-12) best = fmin(best, A / c);
    }
    if (!isfinite(best)) return 0;
    return sc->dim == 2 ? intervals(best, s) : 2.0 * best / (s * s) + 4.0 * intervals(sqrt(best), s);
}

static double ring(double r, double s) { return fmax(6.0, intervals(2 * EST_PI * r, s)); }

/* A cylinder: rings along its axis and, with caps, the end discs' rings (sample_cylinder). */
static double cylinder_points(const struct scene *sc, const struct scene_solid *so, double s)
{
    if (sc->dim == 2) return ring(so->radius, s);
    const double L =
        sqrt(pow(so->p1[0] - so->p0[0], 2) + pow(so->p1[1] - so->p0[1], 2) + pow(so->p1[2] - so->p0[2], 2));
    double n = ring(so->radius, s) * intervals(L, s);
    if (so->caps) {
        const double nr = intervals(so->radius, s);
        n += 2.0 * (EST_PI * nr * nr + 7.0 * nr); /* sum over i < nr of ceil(2 pi (i + 1/2)) */
    }
    return n;
}

/* A mesh: twice its area over s^2 (each plane's grid reaches past its triangles), and one
 * point per triangle. */
static double mesh_points(const struct scene_solid *so, double s)
{
    const struct stl_mesh *m = stl_get(so->mesh);
    if (!m) return 0;
    double area = 0;
    for (size_t t = 0; t < m->ntri; t++) {
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = m->tri[t][1][k] - m->tri[t][0][k];
            e2[k] = m->tri[t][2][k] - m->tri[t][0][k];
        }
        const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                     cz = e1[0] * e2[1] - e1[1] * e2[0];
        area += 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
    }
    return 2.0 * area / (s * s) + (double)m->ntri;
}

/* Boundary points of solid i, every copy. */
static double solid_points(const struct scene *sc, int i)
{
    const struct scene_solid *so = &sc->solid[i];
    const double s = scene_bp_spacing(sc);
    const int rep = so->repeat > 0 ? so->repeat : 1;
    double one = 0;
    switch (so->kind) {
    case SOLID_BOX: {
        double n = 0;
        for (int c = 0; c < rep; c++) {
            const double sh[3] = {c * so->step[0], c * so->step[1], c * so->step[2]};
            n += box_points(sc, so, sh, s);
        }
        return n;
    }
    case SOLID_POLYGON:
        one = polygon_points(sc, so, s);
        break;
    case SOLID_PLANE:
        return plane_points(sc, so, s);
    case SOLID_CYLINDER:
        one = cylinder_points(sc, so, s);
        break;
    case SOLID_MESH:
        one = mesh_points(so, s);
        break;
    default:
        break;
    }
    return rep * one;
}

/* ---------------------------------------------------------------- grids */

/* Cells of size `cell` over the domain, padded (boundary.c, cells.c: a layer each side). */
static double grid_cells(const struct scene *sc, double cell, double pad)
{
    double n = 1;
    for (int a = 0; a < sc->dim; a++) n *= ceil((sc->hi[a] - sc->lo[a]) / cell) + pad;
    return n;
}

/* Columns of the decomposition (sim.c: slabs of one support across the split axis, columns
 * along the other horizontal axis, in 2-D the vertical). */
static double columns(const struct scene *sc)
{
    const double S = 2.0 * scene_h(sc);
    const int vert = scene_vertical_axis(sc);
    int ax = sc->split_axis > 0 ? sc->split_axis - 1 : (vert == 0 ? 1 : 0);
    if (sc->split_axis <= 0)
        for (int k = 0; k < sc->dim; k++)
            if (k != vert && sc->hi[k] - sc->lo[k] > sc->hi[ax] - sc->lo[ax]) ax = k;
    double n = ceil((sc->hi[ax] - sc->lo[ax]) / S);
    for (int k = 0; k < sc->dim; k++)
        if (k != ax && (k != vert || sc->dim == 2)) return n * ceil((sc->hi[k] - sc->lo[k]) / S);
    return n;
}

/* ---------------------------------------------------------------- the estimate */

/* A term of the estimate and what it is; the largest names the driver. */
static void consider(struct est *es, double bytes, int driver, int obj, double *best)
{
    if (bytes > *best) {
        *best = bytes;
        es->driver = driver;
        es->obj = obj;
    }
}

void est_scene(const struct scene *sc, struct est *es)
{
    memset(es, 0, sizeof *es);
    es->obj = -1;
    const int d = sc->dim;
    const double h = scene_h(sc), S = 2.0 * h, r = S / sc->dx;
    const double nbrs = d == 2 ? EST_PI * r * r : 4.0 / 3.0 * EST_PI * r * r * r;
    const double per = EST_STORE_FACTOR * (double)part_bytes_per_particle() + 1.5 * nbrs * 12.0;
    const int far = sc->eddy_viscosity && sc->eddy_model == EDDY_MIXING_LENGTH;
    double best = -1, vol = 1;
    for (int a = 0; a < d; a++) vol *= (sc->hi[a] - sc->lo[a]) / sc->dx;
    es->n_fluid = fluid_lattice(sc);
    es->n_ids = es->n_fluid;
    consider(es, es->n_fluid * per, EST_DRIVER_FLUID, -1, &best);
    for (int i = 0; i < sc->ninflow; i++) {
        const double n = inflow_particles(sc, i);
        es->n_inflow += n;
        es->n_ids = fmax(es->n_ids, n);
        consider(es, fmin(n, vol) * per, EST_DRIVER_INFLOW, i, &best);
    }
    for (int i = 0; i < sc->nrain; i++) {
        const double n = rain_particles(sc, i);
        es->n_rain += n;
        es->n_ids = fmax(es->n_ids, n);
        consider(es, fmin(n, vol) * per, EST_DRIVER_RAIN, i, &best);
    }
    es->n_particles = fmax(es->n_fluid, fmin(es->n_fluid + es->n_inflow + es->n_rain, vol));
    double most = -1;
    int imost = -1;
    for (int i = 0; i < sc->nsolid; i++) {
        const double n = solid_points(sc, i);
        es->n_bp += n;
        if (n > most) most = n, imost = i;
    }
    const double bp_bytes = es->n_bp * (EST_BP_BYTES + (far ? EST_BP_FAR_BYTES : 0.0));
    consider(es, bp_bytes, EST_DRIVER_SOLID, imost, &best);
    const double bcells = grid_cells(sc, 0.5 * S, 2),
                 fcells = far ? grid_cells(sc, 0.5 * sc->mixing_length_max, 2) : 0;
    const double cells = grid_cells(sc, h, 3);
    es->n_columns = columns(sc);
    es->n_cells = bcells + fcells + cells;
    consider(es, (bcells + cells) * EST_BCELL_BYTES + es->n_columns * EST_COLUMN_BYTES, EST_DRIVER_GRID, -1,
             &best);
    consider(es, fcells * EST_BCELL_BYTES, EST_DRIVER_MIXING, -1, &best);
    es->bytes_shared = es->n_particles * per + cells * EST_CELL_BYTES;
    es->bytes_rank = bp_bytes + (bcells + fcells) * EST_BCELL_BYTES + es->n_columns * EST_COLUMN_BYTES;
}

int est_hard_limit(const struct scene *sc, const struct est *es, char *why, size_t n)
{
    const double cells = grid_cells(sc, scene_h(sc), 3);
    if (es->n_columns > EST_MAX_COLUMNS)
        snprintf(why, n,
                 "the decomposition needs %.3g columns of one kernel support (allowed: at most %g, a coarser "
                 "dx or a smaller domain)",
                 es->n_columns, EST_MAX_COLUMNS);
    else if (cells > EST_MAX_CELLS)
        snprintf(why, n,
                 "the domain holds %.3g link cells of h (allowed: at most %.3g, a coarser dx or a smaller "
                 "domain)",
                 cells, EST_MAX_CELLS);
    else if (es->n_ids >= (double)((int64_t)1 << SRC_ID_SHIFT))
        snprintf(
            why, n,
            "%.3g particles of one source over the run (allowed: fewer than 2^%d, the ids of one source)",
            es->n_ids, SRC_ID_SHIFT);
    else
        return 0;
    return -1;
}

double est_node_bytes(const struct est *es, int nranks, int on_node)
{
    return on_node * (es->bytes_rank + EST_BASE_BYTES) + es->bytes_shared * on_node / nranks;
}

/* ---------------------------------------------------------------- reporting */

int est_parse_bytes(const char *s, double *bytes)
{
    char *end;
    const double v = strtod(s, &end);
    if (end == s || !(v > 0) || !isfinite(v)) return -1;
    double f = 1;
    const char *u = "kKMGT", *p = *end ? strchr(u, *end) : NULL;
    if (p) {
        f = pow(1024.0, p - u < 2 ? 1 : (double)(p - u));
        end++;
        if (*end == 'i') end++;
    }
    if (*end == 'B') end++;
    if (*end) return -1;
    *bytes = v * f;
    return isfinite(*bytes) ? 0 : -1;
}

/* Bytes as "3.0 KiB", "12.3 MiB" or "4.5 GiB". */
static const char *size_text(double b, char *buf, size_t n)
{
    if (b >= 1024.0 * 1048576.0)
        snprintf(buf, n, "%.1f GiB", b / (1024.0 * 1048576.0));
    else if (b >= 1048576.0)
        snprintf(buf, n, "%.1f MiB", b / 1048576.0);
    else
        snprintf(buf, n, "%.1f KiB", b / 1024.0);
    return buf;
}

void est_print(FILE *f, const struct est *es, int nranks, int on_node)
{
    const char *what;
    char b1[32], b2[32];
    const double lim = est_limit(&what);
    fprintf(f,
            "inletsph: estimate before building: %.4g particles at most (fluid %.4g, inflow %.4g, rain "
            "%.4g), %.4g "
            "boundary points, %s on this node (%d of %d rank(s)); limit %s (%s)\n",
            es->n_particles, es->n_fluid, es->n_inflow, es->n_rain, es->n_bp,
            size_text(est_node_bytes(es, nranks, on_node), b1, sizeof b1), on_node, nranks,
            isfinite(lim) ? size_text(lim, b2, sizeof b2) : "none", what);
}

void est_driver_key(const struct scene *sc, const struct est *es, char *buf, size_t n)
{
    switch (es->driver) {
    case EST_DRIVER_INFLOW:
        snprintf(buf, n, "inflow.%s.%s", sc->inflow[es->obj].name,
                 sc->inflow[es->obj].flow_rate > 0 ? "flow_rate" : "velocity");
        break;
    case EST_DRIVER_RAIN:
        snprintf(buf, n, "rain.%s.intensity", sc->rain[es->obj].name);
        break;
    case EST_DRIVER_SOLID:
        if (sc->bp_spacing > 0)
            snprintf(buf, n, "wall.bp_spacing");
        else
            snprintf(buf, n, "particles.dx");
        break;
    case EST_DRIVER_MIXING:
        snprintf(buf, n, "physics.mixing_length_max");
        break;
    default:
        snprintf(buf, n, "particles.dx");
    }
}

void est_excess_text(const struct est *es, int nranks, int on_node, char *buf, size_t n)
{
    const char *what;
    char b1[32], b2[32];
    const double lim = est_limit(&what);
    snprintf(
        buf, n,
        "the scene needs about %s per node (%.3g particles, %.3g boundary points, %.3g grid cells; %d of "
        "%d rank(s) on the node), more than %s (%s) (allowed: a scene that fits: a coarser dx, fewer "
        "particles, "
        "fewer ranks per node, or a larger --max-memory)",
        size_text(est_node_bytes(es, nranks, on_node), b1, sizeof b1), es->n_particles, es->n_bp, es->n_cells,
        on_node, nranks, size_text(lim, b2, sizeof b2), what);
}

int est_check(const struct scene *sc, MPI_Comm comm, struct err_msg *e)
{
    int nranks = 1, rank = 0;
    MPI_Comm_size(comm, &nranks);
    MPI_Comm_rank(comm, &rank);
    const int on_node = est_ranks_on_node(comm);
    struct est es;
    est_scene(sc, &es);
    char key[SCENE_NAME_LEN + 32], text[ERR_MSG_LEN];
    est_driver_key(sc, &es, key, sizeof key);
    struct {
        double ratio;
        int rank;
    } mine = {est_node_bytes(&es, nranks, on_node) / est_limit(NULL), rank}, worst;
    MPI_Allreduce(&mine, &worst, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm);
    if (worst.ratio > 1.0) {
        int on = on_node;
        MPI_Bcast(&on, 1, MPI_INT, worst.rank, comm); /* the message of the node that is short */
        est_excess_text(&es, nranks, on, text, sizeof text);
        return err_set(e, "%s: %s: %s", sc->file, key, text);
    }
    if (est_hard_limit(sc, &es, text, sizeof text)) /* the same on every rank */
        return err_set(e, "%s: particles.dx: %s", sc->file, text);
    return ISPH_OK;
}
