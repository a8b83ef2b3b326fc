/* geometry_contact.c - boundary points on faces in contact with another solid removed
 * (the last step of geom_sample_scene, geometry.c).
 *
 * A point is dropped when its fluid side (p + 0.01 spacing n, wrapped on periodic axes) lies
 * strictly inside a solid box, solid cylinder or solid mesh (its own included: the end face
 * of a box spanning a periodic axis), or when it lies on a tank's wall (hollow box) and its
 * fluid side leaves the tank through a closed face. A curb standing on a floor or on a
 * tank's bottom would otherwise leave points with normals into the floor, and the signed
 * distance near the contact would have the wrong sign. */
#include "geometry.h"

#include "stl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Where another solid's material is: the interior of a solid box, cylinder or mesh, or the
 * outside of a tank (hollow box) behind one of its closed faces. */
struct material {
    int kind;                    /* SOLID_BOX, SOLID_CYLINDER or SOLID_MESH */
    const struct stl_mesh *mesh; /* mesh, shifted by p0 (its copy's offset) */
    int tank;                    /* hollow box */
    unsigned open_faces;         /* tank */
    double lo[3], hi[3];         /* box, or the cylinder's bounding box (m) */
    double p0[3], w[3], L, r;    /* cylinder: start, unit axis, length, radius (m) */
};

/* Does a point p whose fluid side is at q (= p + eps n) face into the material of s? */
static int faces_material(const struct material *s, int dim, const double p[3], const double q[3], double tol)
{
    if (s->tank) { /* p on the tank's walls, q out through a closed face */
        for (int a = 0; a < dim; a++)
            if (p[a] < s->lo[a] - tol || p[a] > s->hi[a] + tol) return 0;
        for (int a = 0; a < dim; a++) {
            if (q[a] < s->lo[a] && !((s->open_faces >> (2 * a)) & 1u)) return 1;
            if (q[a] > s->hi[a] && !((s->open_faces >> (2 * a + 1)) & 1u)) return 1;
        }
        return 0;
    }
    for (int a = 0; a < dim; a++)
        if (!(q[a] > s->lo[a] && q[a] < s->hi[a])) return 0;
    if (s->kind == SOLID_BOX) return 1;
    if (s->kind == SOLID_MESH) {
        double y[3] = {q[0] - s->p0[0], q[1] - s->p0[1], q[2] - s->p0[2]};
        return stl_inside(s->mesh, y);
    }
    double d[3] = {q[0] - s->p0[0], q[1] - s->p0[1], dim == 3 ? q[2] - s->p0[2] : 0};
    if (dim == 2) return d[0] * d[0] + d[1] * d[1] < s->r * s->r;
    double t = dot3(d, s->w);
    if (!(t > 0 && t < s->L)) return 0;
    return dot3(d, d) - t * t < s->r * s->r;
}

static int has_material(const struct scene_solid *so)
{
    return so->kind == SOLID_BOX || ((so->kind == SOLID_CYLINDER || so->kind == SOLID_MESH) && !so->hollow);
}

/* Material of every box, solid cylinder and solid mesh, all copies; caller frees. */
static struct material *collect_materials(const struct scene *sc, size_t *count)
{
    size_t n = 0;
    for (int i = 0; i < sc->nsolid; i++)
        if (has_material(&sc->solid[i])) n += (size_t)sc->solid[i].repeat;
    struct material *list = err_calloc(n ? n : 1, sizeof *list);
    n = 0;
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *so = &sc->solid[i];
        if (!has_material(so)) continue;
        for (int c = 0; c < so->repeat; c++) {
            struct material *s = &list[n++];
            s->kind = so->kind;
            s->tank = so->kind == SOLID_BOX && so->hollow;
            s->open_faces = so->open_faces;
            double sh[3] = {c * so->step[0], c * so->step[1], c * so->step[2]};
            if (so->kind == SOLID_BOX) {
                for (int a = 0; a < 3; a++) {
                    s->lo[a] = so->lo[a] + sh[a];
                    s->hi[a] = so->hi[a] + sh[a];
                }
                continue;
            }
            if (so->kind == SOLID_MESH) {
                s->mesh = stl_get(so->mesh);
                for (int a = 0; a < 3; a++) {
                    s->p0[a] = sh[a];
                    s->lo[a] = (s->mesh ? s->mesh->lo[a] : 0) + sh[a];
                    s->hi[a] = (s->mesh ? s->mesh->hi[a] : 0) + sh[a];
                }
                continue;
            }
            double L = 0;
            for (int a = 0; a < 3; a++) {
                s->p0[a] = so->p0[a] + sh[a];
                s->w[a] = so->p1[a] - so->p0[a];
                L += s->w[a] * s->w[a];
            }
            s->L = sqrt(L);
            s->r = so->radius;
            for (int a = 0; a < 3; a++) {
                if (sc->dim == 3) s->w[a] /= s->L; /* L > 0: checked when sampled */
                double e0 = s->p0[a], e1 = sc->dim == 3 ? s->p0[a] + s->L * s->w[a] : e0;
                s->lo[a] = fmin(e0, e1) - s->r;
                s->hi[a] = fmax(e0, e1) + s->r;
            }
        }
    }
    *count = n;
    return list;
}

/* Does a point at p whose fluid side is at q face into a material of the list? On periodic
 * axes q is wrapped first: across a periodic face the fluid side is the other end of the
 * period, so the end face of a solid that spans the period (a street along a periodic
 * strip) faces into its own continuation, and would otherwise stand as a wall across the
 * flow. A tank's own walls are not tested against tanks. */
static int faces_any(const struct scene *sc, const struct material *list, size_t ns, int own_tank,
                     const double p[3], const double q0[3], double eps)
{
    double q[3] = {q0[0], q0[1], q0[2]};
    for (int a = 0; a < sc->dim; a++)
        if (sc->periodic[a]) {
            const double L = sc->hi[a] - sc->lo[a];
            q[a] -= L * floor((q[a] - sc->lo[a]) / L);
        }
    for (size_t k = 0; k < ns; k++)
        if (!(own_tank && list[k].tank) && faces_material(&list[k], sc->dim, p, q, eps)) return 1;
    return 0;
}

/* Drop points [first, n) that face into another solid's material. Tank walls are not tested
 * against other tanks: two tanks sharing a wall stay two compartments. */
void geom_drop_contact_points(const struct scene *sc, struct bnd_points *bp, size_t first, double spacing)
{
    size_t ns;
    struct material *list = collect_materials(sc, &ns);
    double eps = 0.01 * spacing;
    size_t keep = first;
    for (size_t i = first; i < bp->n; i++) {
        const struct scene_solid *own = &sc->solid[bp->solid[i]];
        int own_tank = own->kind == SOLID_BOX && own->hollow;
        double q[3];
        for (int a = 0; a < 3; a++) q[a] = bp->pos[3 * i + a] + eps * bp->normal[3 * i + a];
        const int drop = faces_any(sc, list, ns, own_tank, bp->pos + 3 * i, q, eps);
        if (drop) continue;
        if (keep != i) {
            memcpy(bp->pos + 3 * keep, bp->pos + 3 * i, 3 * sizeof *bp->pos);
            memcpy(bp->normal + 3 * keep, bp->normal + 3 * i, 3 * sizeof *bp->normal);
            memcpy(bp->wvel + 3 * keep, bp->wvel + 3 * i, 3 * sizeof *bp->wvel);
            bp->surf[keep] = bp->surf[i];
            bp->solid[keep] = bp->solid[i];
            memcpy(bp->tu + 3 * keep, bp->tu + 3 * i, 3 * sizeof *bp->tu);
            memcpy(bp->half + 2 * keep, bp->half + 2 * i, 2 * sizeof *bp->half);
            bp->shut[keep] = bp->shut[i];
        }
        /* the sides of its patch past which another solid stands on the fluid side, where
         * the next point of the grid would be (a concave corner, or the cut left by the
         * points just removed): not an edge */
        const double *n = bp->normal + 3 * keep, *u = bp->tu + 3 * keep, *hh = bp->half + 2 * keep;
        if (hh[0] > 0.0) {
            const double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2],
                                 n[0] * u[1] - n[1] * u[0]};
            for (int side = 0; side < 4; side++) {
                const double *dir = side < 2 ? u : v, sg = side % 2 ? -1.0 : 1.0, h = hh[side / 2];
                if (sc->dim == 2 && side >= 2) break;
                double qs[3];
                for (int a = 0; a < 3; a++)
                    qs[a] = bp->pos[3 * keep + a] + sg * 2.0 * h * dir[a] +
                            eps * n[a]; /* where the next point of the grid would stand */
                const int in = faces_any(sc, list, ns, own_tank, bp->pos + 3 * keep, qs, eps);
                if (in) bnd_shut_sides(bp, keep, 1u << side);
            }
        }
        keep++;
    }
    bp->n = keep;
    free(list);
}
