/* geometry.c - scene solids sampled into boundary points (paper section 2.3).
 *
 * Every surface is sampled at cell centres of a regular grid: a length L gets
 * n = ceil(L/spacing) intervals and points at (i + 1/2) L/n, so the spacing never exceeds
 * the request and faces meeting at an edge do not both put a point on it.
 *  - box: 2*dim faces, normals out of the box (solid) or into it (hollow tank, open_faces
 *    omitted); dry_faces are omitted too (faces no water reaches); faces are first clipped
 *    to the clip box (below).
 *  - polygon, 3-D: grid in the polygon's plane (u along its first edge), centres kept by the
 *    even-odd rule; 2-D: an open polyline, one surface per segment, all normals on the same
 *    side of the direction of travel, the side chosen so that they agree with the given
 *    normal (length-weighted), which keeps L-shaped polylines consistent.
 *  - plane: the convex polygon where the plane cuts the clip box, sampled like a polygon
 *    with u, v along the world axes most parallel to the plane (axis-aligned planes give
 *    axis-aligned grids); 2-D: the segment of the line inside the clip box.
 *  - cylinder, 3-D: side as rings (max(6, ceil(2 pi r/spacing)) points, ceil(L/spacing)
 *    rings); caps as concentric rings; 2-D: a circle about p0.
 * Clip box: the domain widened by 3 dx on non-periodic axes, exactly [lo, hi) on periodic
 * ones (so a wall along a periodic axis samples seamlessly across the period).
 * Last, points that face into another solid are removed (geometry_contact.c). */
#include "geometry.h"

#include "stl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GEOM_PI 3.14159265358979323846
#define GEOM_MIN_RING 6 /* fewest points on a ring: a circle, not a segment */

struct samp {
    const struct scene *sc;
    struct bnd_points *bp;
    int dim;
    double s;              /* requested spacing (m) */
    double clo[3], chi[3]; /* clip box (m) */
    int per[3];
    int surf;          /* id of the surface being sampled */
    size_t surf_first; /* its first point */
    int solid;
    double wv[3];           /* wall velocity (m/s) */
    size_t inside;          /* points generated before clipping (for "too small" checks) */
    double pu[3], phu, phv; /* patch of the points put next (bnd_set_patch); phu 0 = none */
};

static const char *kind_name(int kind)
{
    switch (kind) {
    case SOLID_BOX:
        return "box";
    case SOLID_POLYGON:
        return "polygon";
    case SOLID_CYLINDER:
        return "cylinder";
    case SOLID_PLANE:
        return "plane";
    case SOLID_MESH:
        return "stl";
    default:
        return "solid";
    }
}

#define GEOM_ERR(m, so, ...) \
    err_set_at(e, (m)->sc->file, (so)->line, kind_name((so)->kind), (so)->name, __VA_ARGS__)

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm3(const double a[3]) { return sqrt(dot3(a, a)); }

/* Intervals for length L: the fewest that keep the spacing <= s (1e-12: exact multiples). */
static long intervals(double L, double s)
{
    double n = ceil(L / s * (1 - 1e-12));
    return n < 1 ? 1 : (long)n;
}

/* Unit vector in the plane normal to n, along the world axis most perpendicular to n. */
static void plane_axis(const double n[3], double u[3])
{
    int k = 0;
    for (int a = 1; a < 3; a++)
        if (fabs(n[a]) < fabs(n[k])) k = a;
    double ek[3] = {0, 0, 0};
    ek[k] = 1;
    double c = dot3(ek, n);
    for (int a = 0; a < 3; a++) u[a] = ek[a] - c * n[a];
    double l = norm3(u);
    for (int a = 0; a < 3; a++) u[a] /= l;
}

/* Add a point if inside the clip box. */
static void put(struct samp *m, const double p[3], const double n[3])
{
    double q[3] = {p[0], p[1], m->dim == 3 ? p[2] : 0};
    double nn[3] = {n[0], n[1], m->dim == 3 ? n[2] : 0};
    m->inside++;
    for (int a = 0; a < m->dim; a++) {
        if (q[a] < m->clo[a] || q[a] > m->chi[a]) return;
        if (m->per[a] && q[a] >= m->chi[a]) return;
    }
    size_t i = bnd_add(m->bp, q, nn, m->wv, m->surf, m->solid);
    if (m->phu > 0.0) bnd_set_patch(m->bp, i, m->pu, m->phu, m->phv);
}

/* The patch (grid cell) of the points put next: half-extents hu along the unit tangent u,
 * hv along n x u (m); hu = 0 for samplings that are not a grid of cells (rings). */
static void set_patch(struct samp *m, const double u[3], double hu, double hv)
{
    for (int a = 0; a < 3; a++) m->pu[a] = u ? u[a] : 0.0;
    m->phu = hu;
    m->phv = hv;
}

/* Close the current surface: the next one gets a new id if this one got points. */
static void surf_done(struct samp *m)
{
    if (m->bp->n > m->surf_first) m->surf++;
    m->surf_first = m->bp->n;
}

/* ---- box ---- */

static int sample_box(struct samp *m, const struct scene_solid *so, const double sh[3], struct err_msg *e)
{
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = so->lo[a] + sh[a];
        hi[a] = so->hi[a] + sh[a];
    }
    for (int a = 0; a < m->dim; a++)
        if (!(hi[a] > lo[a]))
            return GEOM_ERR(m, so, "zero or negative extent along axis %d (lo %g m, hi %g m)", a, lo[a],
                            hi[a]);
    for (int a = 0; a < m->dim; a++) {
        for (int side = 0; side < 2; side++) {
            if (so->hollow && ((so->open_faces >> (2 * a + side)) & 1u)) continue;
            if ((so->dry_faces >> (2 * a + side)) & 1u) continue;
            double c = side ? hi[a] : lo[a];
            if (c < m->clo[a] || c > m->chi[a]) continue;
            int t[2] = {-1, -1}, nt = 0;
            for (int b = 0; b < m->dim; b++)
                if (b != a) t[nt++] = b;
            double t0[2] = {0, 0}, len[2] = {0, 0};
            long cnt[2] = {1, 1};
            int empty = 0;
            for (int k = 0; k < nt; k++) {
                int b = t[k];
                t0[k] = fmax(lo[b], m->clo[b]);
                double t1 = fmin(hi[b], m->chi[b]);
                len[k] = t1 - t0[k];
                if (!(len[k] > 0))
                    empty = 1;
                else
                    cnt[k] = intervals(len[k], m->s);
            }
            if (empty) continue;
            double n[3] = {0, 0, 0}, u[3] = {0, 0, 0};
            n[a] = (side ? 1.0 : -1.0) * (so->hollow ? -1.0 : 1.0);
            u[t[0]] = 1.0;
            set_patch(m, u, 0.5 * len[0] / cnt[0], nt > 1 ? 0.5 * len[1] / cnt[1] : 0.0);
            for (long j = 0; j < cnt[1]; j++)
                for (long i = 0; i < cnt[0]; i++) {
                    double p[3] = {0, 0, 0};
                    p[a] = c;
                    p[t[0]] = t0[0] + (i + 0.5) * len[0] / cnt[0];
                    if (nt > 1) p[t[1]] = t0[1] + (j + 0.5) * len[1] / cnt[1];
                    put(m, p, n);
                }
            surf_done(m);
        }
    }
    return ISPH_OK;
}

/* ---- planar polygons (3-D) ---- */

/* Even-odd rule on a polygon given in plane coordinates. */
static int inside_poly(int nv, double (*uv)[2], double x, double y)
{
    int in = 0;
    for (int i = 0, j = nv - 1; i < nv; j = i++) {
        if ((uv[i][1] > y) != (uv[j][1] > y)) {
            double xc = uv[j][0] + (y - uv[j][1]) * (uv[i][0] - uv[j][0]) / (uv[i][1] - uv[j][1]);
            if (x < xc) in = !in;
        }
    }
    return in;
}

/* Sample the polygon vert[0..nv) lying in the plane through o spanned by unit u, v; points
 * get normal n. Returns the number of grid centres inside the polygon. */
static size_t sample_planar(struct samp *m, int nv, const double (*vert)[3], const double o[3],
                            const double u[3], const double v[3], const double n[3])
{
    double uv[SCENE_MAX_POLY > 12 ? SCENE_MAX_POLY : 12][2];
    double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
    for (int i = 0; i < nv; i++) {
        double d[3] = {vert[i][0] - o[0], vert[i][1] - o[1], vert[i][2] - o[2]};
        uv[i][0] = dot3(d, u);
        uv[i][1] = dot3(d, v);
        u0 = fmin(u0, uv[i][0]);
        u1 = fmax(u1, uv[i][0]);
        v0 = fmin(v0, uv[i][1]);
        v1 = fmax(v1, uv[i][1]);
    }
    long nu = intervals(u1 - u0, m->s), nw = intervals(v1 - v0, m->s);
    size_t before = m->inside;
    set_patch(m, u, 0.5 * (u1 - u0) / nu, 0.5 * (v1 - v0) / nw);
    for (long j = 0; j < nw; j++) {
        double y = v0 + (j + 0.5) * (v1 - v0) / nw;
        for (long i = 0; i < nu; i++) {
            double x = u0 + (i + 0.5) * (u1 - u0) / nu;
            if (!inside_poly(nv, uv, x, y)) continue;
            double p[3];
            for (int a = 0; a < 3; a++) p[a] = o[a] + x * u[a] + y * v[a];
            put(m, p, n);
        }
    }
    surf_done(m);
    return m->inside - before;
}

static int sample_polygon3(struct samp *m, const struct scene_solid *so, const double sh[3],
                           struct err_msg *e)
{
    int nv = so->nvert;
    if (nv < 3) return GEOM_ERR(m, so, "zero-area polygon: %d vertices (needs >= 3)", nv);
    double vert[SCENE_MAX_POLY][3];
    double size = 0;
    for (int i = 0; i < nv; i++)
        for (int a = 0; a < 3; a++) vert[i][a] = so->vert[i][a] + sh[a];
    for (int i = 1; i < nv; i++) {
        double d[3] = {vert[i][0] - vert[0][0], vert[i][1] - vert[0][1], vert[i][2] - vert[0][2]};
        size = fmax(size, norm3(d));
    }
    /* Newell's area vector about vertex 0. */
    double N[3] = {0, 0, 0};
    for (int i = 1; i + 1 < nv; i++) {
        double a[3], b[3], c[3];
        for (int k = 0; k < 3; k++) {
            a[k] = vert[i][k] - vert[0][k];
            b[k] = vert[i + 1][k] - vert[0][k];
        }
        cross3(a, b, c);
        for (int k = 0; k < 3; k++) N[k] += c[k];
    }
    double area = 0.5 * norm3(N);
    if (!(area > 1e-12 * size * size))
        return GEOM_ERR(m, so, "zero-area polygon (vertices coincide or are collinear)");
    double np[3] = {N[0] / (2 * area), N[1] / (2 * area), N[2] / (2 * area)};
    for (int i = 1; i < nv; i++) {
        double d[3] = {vert[i][0] - vert[0][0], vert[i][1] - vert[0][1], vert[i][2] - vert[0][2]};
        if (fabs(dot3(d, np)) > 1e-6 * size)
            return GEOM_ERR(m, so, "vertices are not coplanar (vertex %d is %g m off the plane)", i + 1,
                            fabs(dot3(d, np)));
    }
    double g = dot3(so->normal, np), gl = norm3(so->normal);
    if (!(gl > 0) || fabs(g) < 1e-6 * gl)
        return GEOM_ERR(m, so,
                        "normal (%g, %g, %g) lies in the polygon's plane or is zero "
                        "(give the fluid side)",
                        so->normal[0], so->normal[1], so->normal[2]);
    double n[3] = {g > 0 ? np[0] : -np[0], g > 0 ? np[1] : -np[1], g > 0 ? np[2] : -np[2]};
    /* u along the first edge of non-zero length. */
    double u[3] = {0, 0, 0}, v[3];
    for (int i = 1; i < nv; i++) {
        double d[3] = {vert[i][0] - vert[0][0], vert[i][1] - vert[0][1], vert[i][2] - vert[0][2]};
        double c = dot3(d, np);
        for (int a = 0; a < 3; a++) d[a] -= c * np[a];
        double l = norm3(d);
        if (l > 1e-9 * size) {
            for (int a = 0; a < 3; a++) u[a] = d[a] / l;
            break;
        }
    }
    cross3(np, u, v);
    if (sample_planar(m, nv, (const double(*)[3])vert, vert[0], u, v, n) == 0)
        return GEOM_ERR(m, so,
                        "polygon (area %g m^2) smaller than the boundary-point spacing "
                        "%g m: no sample point inside",
                        area, m->s);
    return ISPH_OK;
}

/* ---- polylines (2-D polygons) ---- */

int geom_polyline_side(const struct scene_solid *so)
{
    double side = 0, total = 0;
    for (int i = 0; i + 1 < so->nvert; i++) {
        double tx = so->vert[i + 1][0] - so->vert[i][0], ty = so->vert[i + 1][1] - so->vert[i][1];
        side += -ty * so->normal[0] + tx * so->normal[1]; /* length * (left normal . normal) */
        total += hypot(tx, ty);
    }
    if (!(fabs(side) > 1e-6 * total * hypot(so->normal[0], so->normal[1]))) return 0;
    return side > 0 ? 1 : -1;
}

static int sample_polyline(struct samp *m, const struct scene_solid *so, const double sh[3],
                           struct err_msg *e)
{
    int nv = so->nvert;
    if (nv < 2) return GEOM_ERR(m, so, "a 2-D polygon is a polyline and needs >= 2 vertices");
    for (int i = 0; i + 1 < nv; i++)
        if (!(hypot(so->vert[i + 1][0] - so->vert[i][0], so->vert[i + 1][1] - so->vert[i][1]) > 0))
            return GEOM_ERR(m, so, "zero-length segment between vertices %d and %d", i + 1, i + 2);
    const int sg = geom_polyline_side(so);
    if (!sg)
        return GEOM_ERR(m, so,
                        "normal (%g, %g) does not pick a side of the polyline "
                        "(give the fluid side)",
                        so->normal[0], so->normal[1]);
    for (int i = 0; i + 1 < nv; i++) {
        double a[2] = {so->vert[i][0] + sh[0], so->vert[i][1] + sh[1]};
        double tx = so->vert[i + 1][0] - so->vert[i][0], ty = so->vert[i + 1][1] - so->vert[i][1];
        double l = hypot(tx, ty);
        double n[3] = {-sg * ty / l, sg * tx / l, 0}, u[3] = {tx / l, ty / l, 0};
        long cnt = intervals(l, m->s);
        set_patch(m, u, 0.5 * l / cnt, 0.0);
        for (long k = 0; k < cnt; k++) {
            double f = (k + 0.5) / cnt;
            double p[3] = {a[0] + f * tx, a[1] + f * ty, 0};
            put(m, p, n);
        }
        surf_done(m);
    }
    return ISPH_OK;
}

/* ---- planes ---- */

static int sample_plane(struct samp *m, const struct scene_solid *so, const double sh[3], struct err_msg *e)
{
    double n[3] = {so->normal[0], so->normal[1], m->dim == 3 ? so->normal[2] : 0};
    double nl = norm3(n);
    if (!(nl > 0)) return GEOM_ERR(m, so, "zero normal (give the fluid side)");
    for (int a = 0; a < 3; a++) n[a] /= nl;
    double p0[3] = {so->p0[0] + sh[0], so->p0[1] + sh[1], m->dim == 3 ? so->p0[2] + sh[2] : 0};
    if (m->dim == 2) {
        /* Line p0 + t d, d = n rotated by +90 degrees; slab clip to the clip rectangle. */
        double d[2] = {-n[1], n[0]}, t0 = -INFINITY, t1 = INFINITY;
        for (int a = 0; a < 2; a++) {
            if (fabs(d[a]) < 1e-14) {
                if (p0[a] < m->clo[a] || p0[a] > m->chi[a]) t1 = -INFINITY;
                continue;
            }
            double ta = (m->clo[a] - p0[a]) / d[a], tb = (m->chi[a] - p0[a]) / d[a];
            t0 = fmax(t0, fmin(ta, tb));
            t1 = fmin(t1, fmax(ta, tb));
        }
        if (!(t1 > t0)) return GEOM_ERR(m, so, "the line does not cross the domain");
        long cnt = intervals(t1 - t0, m->s);
        const double u[3] = {d[0], d[1], 0};
        set_patch(m, u, 0.5 * (t1 - t0) / cnt, 0.0);
        for (long k = 0; k < cnt; k++) {
            double t = t0 + (k + 0.5) * (t1 - t0) / cnt;
            double p[3] = {p0[0] + t * d[0], p0[1] + t * d[1], 0};
            put(m, p, n);
        }
        surf_done(m);
        return ISPH_OK;
    }
    /* Cut of the plane with the 12 edges of the clip box, ordered by angle. */
    double u[3], v[3], poly[12][3], ang[12];
    int nv = 0;
    plane_axis(n, u);
    cross3(n, u, v);
    for (int a = 0; a < 3; a++) {
        int b = (a + 1) % 3, c = (a + 2) % 3;
        for (int k = 0; k < 4; k++) {
            double e0[3], e1[3];
            e0[a] = m->clo[a];
            e1[a] = m->chi[a];
            e0[b] = e1[b] = (k & 1) ? m->chi[b] : m->clo[b];
            e0[c] = e1[c] = (k & 2) ? m->chi[c] : m->clo[c];
            double d0[3] = {e0[0] - p0[0], e0[1] - p0[1], e0[2] - p0[2]};
            double d1[3] = {e1[0] - p0[0], e1[1] - p0[1], e1[2] - p0[2]};
            double f0 = dot3(d0, n), f1 = dot3(d1, n);
            if ((f0 > 0 && f1 > 0) || (f0 < 0 && f1 < 0) || f0 == f1) {
                if (f0 == 0 && f1 == 0 && nv + 2 <= 12) { /* edge lies in the plane */
                    memcpy(poly[nv++], e0, sizeof e0);
                    memcpy(poly[nv++], e1, sizeof e1);
                }
                continue;
            }
            double f = f0 / (f0 - f1);
            if (nv == 12) continue; /* cannot happen for a box; keeps poly[] safe */
            for (int q = 0; q < 3; q++) poly[nv][q] = e0[q] + f * (e1[q] - e0[q]);
            nv++;
        }
    }
    if (nv < 3) return GEOM_ERR(m, so, "the plane does not cross the domain");
    double cen[3] = {0, 0, 0};
    for (int i = 0; i < nv; i++)
        for (int a = 0; a < 3; a++) cen[a] += poly[i][a] / nv;
    for (int i = 0; i < nv; i++) {
        double d[3] = {poly[i][0] - cen[0], poly[i][1] - cen[1], poly[i][2] - cen[2]};
        ang[i] = atan2(dot3(d, v), dot3(d, u));
    }
    for (int i = 1; i < nv; i++) { /* insertion sort by angle */
        double t = ang[i], pt[3];
        memcpy(pt, poly[i], sizeof pt);
        int j = i - 1;
        while (j >= 0 && ang[j] > t) {
            ang[j + 1] = ang[j];
            memcpy(poly[j + 1], poly[j], sizeof pt);
            j--;
        }
        ang[j + 1] = t;
        memcpy(poly[j + 1], pt, sizeof pt);
    }
    if (sample_planar(m, nv, (const double(*)[3])poly, p0, u, v, n) == 0)
        return GEOM_ERR(m, so, "the plane only grazes the domain");
    return ISPH_OK;
}

/* ---- cylinders and circles ---- */

static long ring_count(double r, double s)
{
    long k = intervals(2 * GEOM_PI * r, s);
    return k < GEOM_MIN_RING ? GEOM_MIN_RING : k;
}

static int sample_cylinder(struct samp *m, const struct scene_solid *so, const double sh[3],
                           struct err_msg *e)
{
    set_patch(m, NULL, 0.0, 0.0); /* rings, not a grid of cells: no edge test */
    double r = so->radius, sg = so->hollow ? -1.0 : 1.0;
    if (!(r >= 0.25 * m->s))
        return GEOM_ERR(m, so,
                        "radius %g m too small to sample at spacing %g m (needs >= "
                        "spacing/4)",
                        r, m->s);
    double p0[3] = {so->p0[0] + sh[0], so->p0[1] + sh[1], m->dim == 3 ? so->p0[2] + sh[2] : 0};
    if (m->dim == 2) {
        long k = ring_count(r, m->s);
        for (long j = 0; j < k; j++) {
            double th = (j + 0.5) * 2 * GEOM_PI / k;
            double c = cos(th), s = sin(th);
            double p[3] = {p0[0] + r * c, p0[1] + r * s, 0}, n[3] = {sg * c, sg * s, 0};
            put(m, p, n);
        }
        surf_done(m);
        return ISPH_OK;
    }
    double w[3] = {so->p1[0] - so->p0[0], so->p1[1] - so->p0[1], so->p1[2] - so->p0[2]};
    double L = norm3(w);
    if (!(L > 1e-9 * (norm3(so->p0) + norm3(so->p1) + r)))
        return GEOM_ERR(m, so, "axis end points p0 and p1 coincide");
    for (int a = 0; a < 3; a++) w[a] /= L;
    double u[3], v[3];
    plane_axis(w, u);
    cross3(w, u, v);
    long k = ring_count(r, m->s), na = intervals(L, m->s);
    for (long i = 0; i < na; i++) {
        double z = (i + 0.5) * L / na;
        for (long j = 0; j < k; j++) {
            double th = (j + 0.5) * 2 * GEOM_PI / k, c = cos(th), s = sin(th), p[3], n[3];
            for (int a = 0; a < 3; a++) {
                double rad = c * u[a] + s * v[a];
                p[a] = p0[a] + z * w[a] + r * rad;
                n[a] = sg * rad;
            }
            put(m, p, n);
        }
    }
    surf_done(m);
    if (!so->caps) return ISPH_OK;
    long nr = intervals(r, m->s);
    double dr = r / nr;
    for (int end = 0; end < 2; end++) {
        /* Solid: away from the cylinder; hollow: into it. */
        double out = end ? 1.0 : -1.0, n[3];
        for (int a = 0; a < 3; a++) n[a] = sg * out * w[a];
        for (long i = 0; i < nr; i++) {
            double rho = (i + 0.5) * dr;
            long kr = intervals(2 * GEOM_PI * rho, dr);
            for (long j = 0; j < kr; j++) {
                double th = (j + 0.5) * 2 * GEOM_PI / kr, c = cos(th), s = sin(th), p[3];
                for (int a = 0; a < 3; a++) p[a] = p0[a] + (end ? L : 0) * w[a] + rho * (c * u[a] + s * v[a]);
                put(m, p, n);
            }
        }
        surf_done(m);
    }
    return ISPH_OK;
}

/* ---- triangle meshes (STL) ----
 * Triangles are grouped by plane (same unit normal and offset to 1e-9 of the mesh size);
 * each group is one surface, sampled on the grid of sample_box when its normal is an axis
 * (tangent axes in increasing order, from the group's bounding box clipped to the clip box,
 * so an STL box gives exactly the box primitive's points) and on the grid of
 * sample_planar otherwise; a grid centre is kept if it lies in one of the group's
 * triangles. Normals: out of the mesh (fluid outside), into it if hollow; "out" is decided by
 * the inside test, so a file wound the wrong way still gives the right side. */

static int in_tri2(const double p[2], const double a[2], const double b[2], const double c[2], double tol)
{
    double d1 = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    double d2 = (c[0] - b[0]) * (p[1] - b[1]) - (c[1] - b[1]) * (p[0] - b[0]);
    double d3 = (a[0] - c[0]) * (p[1] - c[1]) - (a[1] - c[1]) * (p[0] - c[0]);
    int neg = d1 < -tol || d2 < -tol || d3<-tol, pos = d1> tol || d2 > tol || d3 > tol;
    return !(neg && pos);
}

/* Unit normal nrm[t] and plane offset off[t] of every triangle t of me; grp[t] = -2 for a
 * degenerate triangle (no area to sample), -1 for the others (no group yet). */
static void mesh_normals(const struct stl_mesh *me, double size, double (*nrm)[3], double *off, int *grp)
{
    for (size_t t = 0; t < me->ntri; t++) {
        double e1[3], e2[3], c[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = me->tri[t][1][k] - me->tri[t][0][k];
            e2[k] = me->tri[t][2][k] - me->tri[t][0][k];
        }
        cross3(e1, e2, c);
        double l = norm3(c);
        grp[t] = -1;
        if (!(l > 1e-12 * size * size)) { /* degenerate: no area to sample */
            grp[t] = -2;
            continue;
        }
        for (int k = 0; k < 3; k++) nrm[t][k] = c[k] / l;
        /* snap normals that are axes to rounding, so axis planes take the box grid */
        for (int k = 0; k < 3; k++)
            if (fabs(fabs(nrm[t][k]) - 1) < 1e-12) {
                double sg = nrm[t][k] > 0 ? 1 : -1;
                nrm[t][0] = nrm[t][1] = nrm[t][2] = 0;
                nrm[t][k] = sg;
            }
        off[t] = dot3(nrm[t], me->tri[t][0]);
    }
}

/* Number the planes of the nt triangles: grp[t] = the group of the first triangle with the
 * same normal and offset (to tol); returns the number of groups. */
static int mesh_groups(size_t nt, double (*nrm)[3], const double *off, int *grp, double tol)
{
    int ng = 0;
    for (size_t t = 0; t < nt; t++) {
        if (grp[t] != -1) continue;
        grp[t] = ng;
        for (size_t u = t + 1; u < nt; u++)
            if (grp[u] == -1 && fabs(nrm[u][0] - nrm[t][0]) < 1e-9 && fabs(nrm[u][1] - nrm[t][1]) < 1e-9 &&
                fabs(nrm[u][2] - nrm[t][2]) < 1e-9 && fabs(off[u] - off[t]) < tol)
                grp[u] = ng;
        ng++;
    }
    return ng;
}

/* One plane of a mesh: its triangles in plane coordinates (u, v from origin o; for an axis
 * normal, the tangent axes tb in increasing order) and their bounding box. */
struct mesh_plane {
    const double *n; /* unit normal of the triangles */
    double nn[3];    /* normal of the points: into the fluid */
    int ax, tb[2];   /* axis of the normal, -1 if none; tangent axes */
    double u[3], v[3], o[3];
    size_t nl;
    double (*uv)[3][2];    /* nl triangles */
    double u0, u1, v0, v1; /* bounding box, clipped to the clip box when ax >= 0 */
};

/* The side of the points of the plane of triangle t0: out of the mesh (into it if hollow, sg
 * = -1), "out" decided by the inside test, not the winding (the reader requires outward
 * winding, but generated meshes and hollow solids are oriented here the same way): points
 * just off the triangle along n must be outside. */
static void mesh_plane_side(struct mesh_plane *pl, const struct stl_mesh *me, size_t t0, double size,
                            double sg)
{
    const double *n = pl->n;
    static const double bw[3][3] = {{0.21, 0.33, 0.46}, {0.58, 0.27, 0.15}, {0.12, 0.71, 0.17}};
    int votes = 0;
    for (int r = 0; r < 3; r++) { /* majority of three: a ray grazing an edge miscounts */
        double cq[3];
        for (int k = 0; k < 3; k++)
            cq[k] = bw[r][0] * me->tri[t0][0][k] + bw[r][1] * me->tri[t0][1][k] +
                    bw[r][2] * me->tri[t0][2][k] + 1e-6 * size * n[k];
        votes += stl_inside(me, cq);
    }
    const double out = votes >= 2 ? -1 : 1;
    for (int k = 0; k < 3; k++) pl->nn[k] = sg * out * n[k] + 0.0; /* no -0 */
}

/* The plane's coordinates (the box grid's axes for an axis normal, else plane_axis from the
 * copy's first vertex) and its nl triangles list[..] (shifted by sh) in them. */
static void mesh_plane_coords(struct mesh_plane *pl, const struct samp *m, const struct stl_mesh *me,
                              const size_t *list, size_t nl, const double sh[3])
{
    const double *n = pl->n;
    pl->ax = -1;
    for (int k = 0; k < 3; k++)
        if (fabs(n[k]) == 1.0) pl->ax = k;
    for (int k = 0; k < 3; k++) pl->u[k] = pl->v[k] = pl->o[k] = 0;
    pl->tb[0] = pl->tb[1] = 0;
    if (pl->ax >= 0) {
        int q = 0;
        for (int b = 0; b < 3; b++)
            if (b != pl->ax) pl->tb[q++] = b;
        pl->u[pl->tb[0]] = 1;
        pl->v[pl->tb[1]] = 1;
    } else {
        plane_axis(n, pl->u);
        cross3(n, pl->u, pl->v);
        for (int k = 0; k < 3; k++) pl->o[k] = me->tri[list[0]][0][k] + sh[k];
    }
    /* triangles in plane coordinates, and their bounding box */
    pl->nl = nl;
    pl->uv = err_calloc(nl, sizeof *pl->uv);
    double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
    for (size_t i = 0; i < nl; i++)
        for (int j = 0; j < 3; j++) {
            double d[3];
            for (int k = 0; k < 3; k++) d[k] = me->tri[list[i]][j][k] + sh[k] - pl->o[k];
            pl->uv[i][j][0] = dot3(d, pl->u);
            pl->uv[i][j][1] = dot3(d, pl->v);
            u0 = fmin(u0, pl->uv[i][j][0]);
            u1 = fmax(u1, pl->uv[i][j][0]);
            v0 = fmin(v0, pl->uv[i][j][1]);
            v1 = fmax(v1, pl->uv[i][j][1]);
        }
    if (pl->ax >= 0) { /* clipped like a box face */
        u0 = fmax(u0, m->clo[pl->tb[0]]);
        u1 = fmin(u1, m->chi[pl->tb[0]]);
        v0 = fmax(v0, m->clo[pl->tb[1]]);
        v1 = fmin(v1, m->chi[pl->tb[1]]);
    }
    pl->u0 = u0, pl->u1 = u1, pl->v0 = v0, pl->v1 = v1;
}

/* Points at the grid centres of the plane's bounding box that lie in one of its triangles
 * (c: the plane's coordinate along an axis normal; tol: in_tri2's tolerance, m^2). */
static void mesh_plane_points(struct samp *m, const struct mesh_plane *pl, double c, double tol)
{
    const double u0 = pl->u0, u1 = pl->u1, v0 = pl->v0, v1 = pl->v1;
    const int ax = pl->ax;
    if (!(u1 > u0 && v1 > v0)) return;
    long cu = intervals(u1 - u0, m->s), cv = intervals(v1 - v0, m->s);
    double pu[3] = {0, 0, 0};
    if (ax >= 0)
        pu[pl->tb[0]] = 1.0;
    else
        memcpy(pu, pl->u, sizeof pu);
    set_patch(m, pu, 0.5 * (u1 - u0) / cu, 0.5 * (v1 - v0) / cv);
    for (long j = 0; j < cv; j++)
        for (long i = 0; i < cu; i++) {
            double q2[2] = {u0 + (i + 0.5) * (u1 - u0) / cu, v0 + (j + 0.5) * (v1 - v0) / cv};
            int in = 0;
            for (size_t t = 0; t < pl->nl && !in; t++)
                in = in_tri2(q2, pl->uv[t][0], pl->uv[t][1], pl->uv[t][2], tol);
            if (!in) continue;
            double p[3];
            if (ax >= 0) {
                p[ax] = c;
                p[pl->tb[0]] = q2[0];
                p[pl->tb[1]] = q2[1];
            } else {
                for (int k = 0; k < 3; k++) p[k] = pl->o[k] + q2[0] * pl->u[k] + q2[1] * pl->v[k];
            }
            put(m, p, pl->nn);
        }
}

static int sample_mesh(struct samp *m, const struct scene_solid *so, const double sh[3], struct err_msg *e)
{
    const struct stl_mesh *me = stl_get(so->mesh);
    if (!me || me->ntri == 0) return GEOM_ERR(m, so, "no mesh loaded");
    if (m->dim != 3) return GEOM_ERR(m, so, "meshes need dim = 3");
    double size = 0;
    for (int k = 0; k < 3; k++) size = fmax(size, me->hi[k] - me->lo[k]);
    const double tol = 1e-9 * size;
    size_t nt = me->ntri;
    double(*nrm)[3] = err_calloc(nt, sizeof *nrm);
    double *off = err_calloc(nt, sizeof *off);
    int *grp = err_calloc(nt, sizeof *grp);
    mesh_normals(me, size, nrm, off, grp);
    const int ng = mesh_groups(nt, nrm, off, grp, tol);
    const double sg = so->hollow ? -1.0 : 1.0;
    size_t *list = err_calloc(nt, sizeof *list);
    for (int gi = 0; gi < ng; gi++) {
        size_t nl = 0;
        for (size_t t = 0; t < nt; t++)
            if (grp[t] == gi) list[nl++] = t;
        struct mesh_plane pl = {.n = nrm[list[0]]};
        mesh_plane_side(&pl, me, list[0], size, sg);
        mesh_plane_coords(&pl, m, me, list, nl, sh);
        const int a = pl.ax >= 0 ? pl.ax : 0;
        mesh_plane_points(m, &pl, me->tri[list[0]][0][a] + sh[a], tol * size);
        surf_done(m);
        free(pl.uv);
    }
    free(list);
    free(nrm);
    free(off);
    free(grp);
    return ISPH_OK;
}

int geom_sample_scene(const struct scene *sc, double spacing, struct bnd_points *bp, struct err_msg *e)
{
    if (sc->dim != 2 && sc->dim != 3) return err_set(e, "%s: dim %d (allowed: 2, 3)", sc->file, sc->dim);
    if (!(spacing > 0)) return err_set(e, "%s: boundary-point spacing %g m (must be > 0)", sc->file, spacing);
    err_assert(bp->dim == sc->dim);
    struct samp m = {.sc = sc, .bp = bp, .dim = sc->dim, .s = spacing, .surf = 0};
    size_t first = bp->n;
    for (size_t i = 0; i < bp->n; i++)
        if (bp->surf[i] >= m.surf) m.surf = bp->surf[i] + 1;
    m.surf_first = bp->n;
    double pad = 3 * (sc->dx > 0 ? sc->dx : spacing);
    for (int a = 0; a < 3; a++) {
        m.per[a] = a < sc->dim && sc->periodic[a];
        m.clo[a] = sc->lo[a] - (m.per[a] ? 0 : pad);
        m.chi[a] = sc->hi[a] + (m.per[a] ? 0 : pad);
    }
    int rc = ISPH_OK;
    for (int i = 0; i < sc->nsolid && rc == ISPH_OK; i++) {
        const struct scene_solid *so = &sc->solid[i];
        if (so->repeat < 1) {
            rc = GEOM_ERR(&m, so, "repeat %d (must be >= 1)", so->repeat);
            break;
        }
        m.solid = i;
        memcpy(m.wv, so->velocity, sizeof m.wv);
        size_t n0 = bp->n;
        for (int c = 0; c < so->repeat && rc == ISPH_OK; c++) {
            double sh[3] = {c * so->step[0], c * so->step[1], c * so->step[2]};
            switch (so->kind) {
            case SOLID_BOX:
                rc = sample_box(&m, so, sh, e);
                break;
            case SOLID_POLYGON:
                rc = sc->dim == 3 ? sample_polygon3(&m, so, sh, e) : sample_polyline(&m, so, sh, e);
                break;
            case SOLID_CYLINDER:
                rc = sample_cylinder(&m, so, sh, e);
                break;
            case SOLID_PLANE:
                rc = sample_plane(&m, so, sh, e);
                break;
            case SOLID_MESH:
                rc = sample_mesh(&m, so, sh, e);
                break;
            default:
                rc = GEOM_ERR(&m, so, "unknown solid kind %d", so->kind);
            }
        }
        if (rc == ISPH_OK && bp->n == n0) rc = GEOM_ERR(&m, so, "no boundary point lies inside the domain");
    }
    if (rc != ISPH_OK) {
        bp->n = first;
        return rc;
    }
    geom_drop_contact_points(sc, bp, first, spacing);
    return ISPH_OK;
}
