/* The geometric warnings of --check (advice.h, advice_geometry): solids the stability map
 * (docs/speed_accuracy.md) found the method cannot carry at this dx or with these wall
 * rules: plates thinner than a few particles between two pools, slots narrower than a few
 * particles, and convex edges that a sheet runs over. Each threshold is the map's measured
 * boundary, quoted where it is tested (tests/stability_*_check.sh). */
#include "advice.h"

#include <math.h>

#include "errors.h"
#include "geometry.h"
#include "grate_types.h"

/* A solid box the user gave (not a generated grate part, not a tank) */
static int advice_is_user_box(const struct scene_solid *b)
{
    return b->kind == SOLID_BOX && !b->hollow && !b->generated;
}

/* Copy c of box b (its repeat): its corners */
static void advice_copy(const struct scene_solid *b, int c, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) lo[k] = b->lo[k] + c * b->step[k], hi[k] = b->hi[k] + c * b->step[k];
}

/* The stability map's thin plates: still water 0.2 m | 0.1 m deep across a vertical plate
 * (dx = 5 mm) stayed at rest (the hydrostatic tank's 1 % of sqrt(g H)) only where the plate
 * was at least ADVICE_PLATE_DX thick; thinner, each side's kernel and wall images reach the
 * other side's water through it. --check sees the water it starts with: a solid box thinner
 * than that along an axis with initial fluid blocks against both of its faces across that
 * axis (within the kernel's support 2h), the two blocks and the box sharing a span in the
 * other axes. Water that arrives later (inflow, overtopping) it cannot foresee. */
#define ADVICE_PLATE_DX 6.0

/* 1 if fluid blocks lie against both faces of the box [blo, bhi] across axis a, wet at the
 * same place */
static int advice_wet_both(const struct scene *sc, const double blo[3], const double bhi[3], int a)
{
    const double reach = 2.0 * sc->h_factor * sc->dx;
    for (int i = 0; i < sc->nfluid; i++) {
        const struct scene_fluid *lo = &sc->fluid[i];
        if (lo->hi[a] > blo[a] + 1e-9 || lo->hi[a] < blo[a] - reach) continue;
        for (int j = 0; j < sc->nfluid; j++) {
            const struct scene_fluid *hi = &sc->fluid[j];
            if (hi->lo[a] < bhi[a] - 1e-9 || hi->lo[a] > bhi[a] + reach) continue;
            int shared = 1;
            for (int k = 0; k < sc->dim; k++)
                if (k != a && fmin(fmin(lo->hi[k], hi->hi[k]), bhi[k]) <= fmax(fmax(lo->lo[k], hi->lo[k]), blo[k]))
                    shared = 0;
            if (shared) return 1;
        }
    }
    return 0;
}

/* 1 if some copy of box b lies between fluid blocks across axis a */
static int advice_wet_copy(const struct scene *sc, const struct scene_solid *b, int a)
{
    for (int c = 0; c < b->repeat; c++) {
        double lo[3], hi[3];
        advice_copy(b, c, lo, hi);
        if (advice_wet_both(sc, lo, hi, a)) return 1;
    }
    return 0;
}

static void advice_plates(const struct scene *sc, FILE *out)
{
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *b = &sc->solid[i];
        if (!advice_is_user_box(b)) continue;
        for (int a = 0; a < sc->dim; a++) {
            const double t = (b->hi[a] - b->lo[a]) / sc->dx;
            if (t >= ADVICE_PLATE_DX * (1.0 - 1e-6) || !advice_wet_copy(sc, b, a)) continue;
            fprintf(out,
                    "  warning: box.%s is %.2g dx thick across %c with water on both sides: the stability "
                    "map's plate between two pools moved the still water (or stopped with exit 2) below %g dx; "
                    "thicken it or refine dx (docs/speed_accuracy.md, \"Thin plates\")\n",
                    b->name, t, "xyz"[a], ADVICE_PLATE_DX);
            break;
        }
    }
}

/* The stability map's narrow gaps: a 2-D slot between two plates 1 dx wide clogged (at most 8
 * particles through), 2 dx passed a third to a half of the 8-dx slot's discharge, 4 dx 0.66-0.83
 * of it, 6 dx within 5 %. --check sees the gaps between two solid boxes of the scene's own (not
 * the generated grates, which the gap rule refuses below 4 dx): boxes apart by less than
 * ADVICE_GAP_DX along one axis and overlapping along the others, the slot's middle not inside
 * a third box. */
#define ADVICE_GAP_DX 4.0

/* 1 if the point x lies inside a solid box (any copy) other than the two copies that make the
 * slot: a third box filling the gap */
static int advice_filled(const struct scene *sc, int pi, int pc, int qi, int qc, const double x[3])
{
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *b = &sc->solid[i];
        if (b->kind != SOLID_BOX || b->hollow) continue;
        for (int c = 0; c < b->repeat; c++) {
            if ((i == pi && c == pc) || (i == qi && c == qc)) continue;
            double lo[3], hi[3];
            advice_copy(b, c, lo, hi);
            int in = 1;
            for (int k = 0; k < sc->dim; k++) in &= x[k] > lo[k] && x[k] < hi[k];
            if (in) return 1;
        }
    }
    return 0;
}

/* The slot between copy pc of box pi and copy qc of box qi: its width (m) and axis, or -1
 * where they are not apart along exactly one axis with a span across it */
static int advice_slot(const struct scene *sc, int pi, int pc, int qi, int qc, double *gap, double mid[3])
{
    double plo[3], phi[3], qlo[3], qhi[3];
    advice_copy(&sc->solid[pi], pc, plo, phi);
    advice_copy(&sc->solid[qi], qc, qlo, qhi);
    int axis = -1;
    for (int k = 0; k < sc->dim; k++) {
        const double d = fmax(qlo[k] - phi[k], plo[k] - qhi[k]);
        mid[k] = 0.5 * (fmax(plo[k], qlo[k]) + fmin(phi[k], qhi[k]));
        if (d > -1e-9 * sc->dx && d <= 1e-9 * sc->dx) return -1; /* touching: no span across */
        if (d > 0.0) {
            if (axis >= 0) return -1; /* apart along two axes: a corner, not a slot */
            axis = k, *gap = d;
        }
    }
    return axis;
}

/* The narrowest open slot between the copies of boxes i and j (i == j: between a box's own
 * copies), its axis (-1: none under ADVICE_GAP_DX) and the number of such slots */
static int advice_narrowest(const struct scene *sc, int i, int j, double *narrow, int *count)
{
    int axis = -1;
    *count = 0;
    for (int ci = 0; ci < sc->solid[i].repeat; ci++)
        for (int cj = j == i ? ci + 1 : 0; cj < sc->solid[j].repeat; cj++) {
            double gap = 0.0, mid[3] = {0.0, 0.0, 0.0};
            const int a = advice_slot(sc, i, ci, j, cj, &gap, mid);
            if (a < 0 || gap >= ADVICE_GAP_DX * sc->dx * (1.0 - 1e-6) || advice_filled(sc, i, ci, j, cj, mid))
                continue;
            if (axis < 0 || gap < *narrow) *narrow = gap, axis = a;
            ++*count;
        }
    return axis;
}

static void advice_gaps(const struct scene *sc, FILE *out)
{
    for (int i = 0; i < sc->nsolid; i++)
        for (int j = i; j < sc->nsolid && advice_is_user_box(&sc->solid[i]); j++) {
            double gap = 0.0;
            int n = 0;
            const int axis = advice_is_user_box(&sc->solid[j]) ? advice_narrowest(sc, i, j, &gap, &n) : -1;
            if (axis < 0) continue;
            fprintf(out,
                    "  warning: box.%s and box.%s leave %d gap(s) under %g dx, the narrowest %.2g dx wide across "
                    "%c: the stability map's slot clogged at 1 dx and passed 0.35-0.48 of the 8-dx discharge at "
                    "2 dx, 0.66-0.83 at 4 dx, within 5 %% at 6 dx (docs/speed_accuracy.md, \"Narrow gaps\")\n",
                    sc->solid[i].name, sc->solid[j].name, n, ADVICE_GAP_DX, gap / sc->dx, "xyz"[axis]);
        }
}


/* The stability map's convex edges: a 2-D sheet 2.4 cm deep at 2 m/s (dx = 4 mm) running off
 * an edge where the floor turns down by theta. With wall.layer_tension on it clung to the
 * slope at 15 and 30 degrees and stopped with exit 2 at 45-75 (delta-SPH on: it ran, but
 * clung at 15-60, partly at 75): the near-wall layer goes into tension and pulls the sheet
 * round the edge.
 * At 90 degrees (a box's brink) it left as the ballistic nappe; with layer_tension off it
 * separated at every angle. --check sees the vertices of a 2-D polyline where the surface
 * turns away from its water by ADVICE_EDGE_MIN to ADVICE_EDGE_MAX degrees (bends under 15
 * degrees are not mapped); an edge between two solids, 3-D polygons and meshes it does not
 * see. */
#define ADVICE_EDGE_MIN 15.0
#define ADVICE_EDGE_MAX 85.0

static void advice_edges(const struct scene *sc, FILE *out)
{
    if (sc->dim != 2 || !sc->layer_tension) return;
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *p = &sc->solid[i];
        const int side = p->kind == SOLID_POLYGON ? geom_polyline_side(p) : 0;
        for (int k = 1; side && k + 1 < p->nvert; k++) {
            const double ax = p->vert[k][0] - p->vert[k - 1][0], ay = p->vert[k][1] - p->vert[k - 1][1];
            const double bx = p->vert[k + 1][0] - p->vert[k][0], by = p->vert[k + 1][1] - p->vert[k][1];
            const double cross = ax * by - ay * bx;
            const double turn = atan2(fabs(cross), ax * bx + ay * by) * (180.0 / 3.14159265358979323846);
            /* water on the left (side +1): a clockwise turn (cross < 0) turns away from it */
            if (side * cross >= 0.0 || turn < ADVICE_EDGE_MIN || turn > ADVICE_EDGE_MAX) continue;
            fprintf(out,
                    "  warning: polygon.%s turns %.0f degrees away from its water at vertex %d (%g, %g): the "
                    "stability map's sheet off a convex edge clung to the slope at 15-30 degrees and stopped with "
                    "exit 2 at 45-75 with wall.layer_tension on (delta-SPH on: clung at 15-60, partly at 75); "
                    "wall.layer_tension = off let it separate at every angle (docs/speed_accuracy.md, "
                    "\"Convex edges\")\n",
                    p->name, turn, k + 1, p->vert[k][0], p->vert[k][1]);
        }
    }
}

/* A catalogue grate's tilt bars: each member's top meets its downstream face at 90 degrees
 * less its tilt from the vertical (tilt_bar_45: 45, tilt_bar_30: 60; grate_types.c), a convex
 * edge that the water running over the top turns down, with the polyline's rule (ASSUMED to
 * carry over: the map is 2-D, the bar's edge runs straight across the flow, so its section
 * along the flow is the map's). The curved vanes turn smoothly, not at an edge: not mapped. */
static void advice_tilt_bars(const struct scene *sc, FILE *out)
{
    if (!sc->layer_tension) return;
    for (int i = 0; i < sc->ngrate; i++) {
        const struct scene_grate *gr = &sc->grate[i];
        struct grate_layout L;
        char why[256];
        if (gr->type == GRATE_CUSTOM || grate_type_layout(gr, &L, why, sizeof why) != ISPH_OK ||
            L.cross != CROSS_TILT)
            continue;
        const double turn = 90.0 - L.tilt * (180.0 / 3.14159265358979323846);
        if (turn < ADVICE_EDGE_MIN || turn > ADVICE_EDGE_MAX) continue;
        fprintf(out,
                "  warning: grate.%s (%s): each tilt bar's top turns %.0f degrees down its downstream face with "
                "wall.layer_tension on: the stability map's sheet off a convex edge stopped with exit 2 at 45-75 "
                "degrees (clung at 15-30); wall.layer_tension = off let it separate (docs/speed_accuracy.md, "
                "\"Convex edges\")\n",
                gr->name, grate_type_name(gr->type), turn);
    }
}

void advice_geometry(const struct scene *sc, FILE *out)
{
    advice_gaps(sc, out);
    advice_plates(sc, out);
    advice_edges(sc, out);
    advice_tilt_bars(sc, out);
}
