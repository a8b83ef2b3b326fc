/* grate_types.c - the catalogue of standard grates (see grate_types.h).
 *
 * Sources (docs/inlets.md has the same table):
 *  [C9B] HEC-22 (FHWA-NHI-10-009, 3rd ed., 2009, rev. 2013), Chart 9B: each grate's opening
 *        ratio and description, as Bentley's knowledge-base article KB0015595 ("How is the
 *        clear opening area of a grate inlet determined?") quotes them: P-50 "parallel bar
 *        grate with bar spacing 48 mm (1.875 in.) on center", 0.90; P-50 x 100 "... 48 mm on
 *        center, and with 10-mm (0.375-in.) diameter lateral rods spaced at 102 mm (4 in.) on
 *        center", 0.80; P-30 "29 mm (1.125 in.) on center", 0.60; curved vane "longitudinal
 *        bar spacing 82 mm (3.25 in.) on center and transverse bar spacing 114 mm (4.5 in.) on
 *        center", 0.35; 30 and 45 degree tilt bar "transverse bar spacing 102 mm (4 in.) on
 *        center", 0.34; reticuline "'honeycomb' pattern of lateral and longitudinal bearing
 *        bars", 0.80.
 *  [S]   SWMM 5.2.4, src/solver/inlet.c, GrateOpeningRatios ("Chart 9B of HEC-22"): the same
 *        ratios, except 0.17 "(assumed)" for its TILT_BAR-45 (tests/data/hec22_equations.md).
 *        The catalogue takes Chart 9B's 0.34 for both tilt bars.
 *  [N]   the tilt-bar grates' names, 45 deg-60 and 30 deg-85 (Autodesk Civil 3D's
 *        InletGrateType TiltBar4560, TiltBar3085): the tilt angle and, ASSUMED reading, the
 *        longitudinal bar spacing in mm.
 * Nothing read gives a bar's width or depth, a vane's shape or the reticuline's pitch:
 * those are ASSUMED below, and one width per direction is DERIVED so that the grate meets
 * Chart 9B's ratio (a derived width is an assumption too: the one the ratio implies).
 *
 * Layout on a grate's clear span Sx x Sy (the opening inside its frame), the rule of custom
 * grates (inlet.c): along each direction the nearest count of members for the nominal
 * pitch p, the gaps made equal. A member of fixed width w: n = round((S - (p - w)) / p).
 * A member whose width is derived from an open fraction r of that direction: the same count
 * for the nominal gap r p, n = round(S / p - r), then w = (1 - r) S / n, so that the span
 * has that fraction exactly (not only the nominal pattern: a 600 mm grate holds 5.3 pitches
 * of 114 mm, and a vane of the nominal width would leave it 8 % more open than Chart 9B).
 * The open area is the clear area in plan (a vertical view), the one Chart 9B's ratio is
 * of; members tilted or curved count with their footprint. */
#include "grate_types.h"

#include <math.h>
#include <string.h>

#include "stl.h"

#define DEG (3.14159265358979323846 / 180.0)
#define VANE_FACETS 8 /* flat facets of a vane's quarter circle */

struct type_def {
    double ratio;   /* [C9B] opening ratio */
    double long_p;  /* pitch of the bars along the flow (m) */
    double long_w;  /* their width (m); 0: derived from long_r */
    double long_r;  /* open fraction across the flow they leave, when their width is derived */
    double long_d;  /* their depth (m); 0: the members' across the flow (derived) */
    int cross;      /* enum grate_cross */
    double cross_p; /* pitch of the members across the flow (m) */
    double cross_e; /* their footprint along x (m); 0: derived from the ratio */
    double cross_t; /* thickness of a vane or tilt bar (m) */
    double cross_d; /* depth of a CROSS_BAR (m) */
    double tilt;    /* CROSS_TILT: degrees from the vertical */
};

/* Every dimension with its source; the bars along the flow are flat bars on edge. */
static const struct type_def DEFS[GRATE_NTYPE] = {
    [GRATE_P50] = {.ratio = 0.90,     /* [C9B] */
                   .long_p = 0.048,   /* [C9B] 48 mm on centre */
                   .long_r = 0.90,    /* width DERIVED: Chart 9B's ratio across the bars */
                   .long_d = 0.05},   /* ASSUMED, as the on-grade study's bars */
    [GRATE_P50X100] = {.ratio = 0.80, /* [C9B] */
                       .long_p = 0.048,
                       .long_r = 0.90,
                       .long_d = 0.05, /* the P-50's bars */
                       .cross = CROSS_BAR,
                       .cross_p = 0.102,  /* [C9B] rods 102 mm on centre */
                       .cross_e = 0.010,  /* [C9B] 10 mm diameter; ASSUMED a square rod of that side */
                       .cross_d = 0.010}, /* ASSUMED: the rod's top flush with the grate's */
    [GRATE_P30] = {.ratio = 0.60,         /* [C9B] */
                   .long_p = 0.029,       /* [C9B] 29 mm on centre */
                   .long_r = 0.60,        /* width DERIVED */
                   .long_d = 0.05},       /* ASSUMED */
    [GRATE_RETICULINE] = {.ratio = 0.80,  /* [C9B] */
                          .long_p = 0.10, /* ASSUMED: 100 mm, bearing bars and lateral bars alike */
                          .long_r =
                              0.894427190999916, /* sqrt(0.80) each way (ASSUMED split); widths DERIVED */
                          .long_d = 0.05,        /* ASSUMED */
                          .cross = CROSS_BAR,
                          .cross_p = 0.10,
                          .cross_d = 0.025}, /* ASSUMED: lateral bars half as deep, from the top;
                                              * the honeycomb's zig-zag drawn straight (ASSUMED) */
    [GRATE_CURVED_VANE] = {.ratio = 0.35,    /* [C9B] */
                           .long_p = 0.082,  /* [C9B] 82 mm on centre */
                           .long_w = 0.010,  /* ASSUMED: 10 mm (3/8 in) bearing bars */
                           .cross = CROSS_VANE,
                           .cross_p = 0.114,  /* [C9B] 114 mm on centre */
                           .cross_t = 0.010}, /* ASSUMED: 10 mm vanes, a quarter circle (ASSUMED)
                                               * whose radius (the vane's depth) is DERIVED */
    [GRATE_TILT45] = {.ratio = 0.34,          /* [C9B] */
                      .long_p = 0.060,        /* [N] */
                      .long_w = 0.010,        /* ASSUMED */
                      .cross = CROSS_TILT,
                      .cross_p = 0.102, /* [C9B] 102 mm on centre */
                      .cross_t = 0.010, /* ASSUMED; the bars' depth DERIVED */
                      .tilt = 45},      /* [N]; ASSUMED from the vertical, leaning downstream */
    [GRATE_TILT30] = {.ratio = 0.34,
                      .long_p = 0.085, /* [C9B], [N] */
                      .long_w = 0.010,
                      .cross = CROSS_TILT,
                      .cross_p = 0.102,
                      .cross_t = 0.010,
                      .tilt = 30},
};

static const char *const NAMES[GRATE_NTYPE] = {"custom",     "P-50",        "P-50x100",    "P-30",
                                               "reticuline", "curved_vane", "tilt_bar_45", "tilt_bar_30"};

const char *grate_type_name(int t) { return t >= 0 && t < GRATE_NTYPE ? NAMES[t] : "?"; }

/* Nearest count of members of fixed width w at pitch p in span S (custom grates' rule). */
static int count_fixed(double S, double w, double p)
{
    long n = lround((S - (p - w)) / p);
    return n > 0 ? (int)n : 0;
}

/* Count for a derived width that leaves open fraction r at pitch p (at least one). */
static int count_derived(double S, double p, double r)
{
    long n = lround(S / p - r);
    return n > 1 ? (int)n : 1;
}

/* The bars along the flow: count, width and the open fraction across the flow. */
static double lay_out_long(const struct type_def *d, struct grate_layout *L)
{
    const double S = L->span_y;
    if (d->long_w > 0) {
        L->nlong = count_fixed(S, d->long_w, d->long_p);
        L->long_w = d->long_w;
    } else {
        L->nlong = count_derived(S, d->long_p, d->long_r);
        L->long_w = (1 - d->long_r) * S / L->nlong;
    }
    L->gap_y = (S - L->nlong * L->long_w) / (L->nlong + 1);
    return (S - L->nlong * L->long_w) / S;
}

/* The members across the flow, given the open fraction r_y the bars leave: count,
 * footprint, and the thickness and depth of vanes and tilt bars. */
static int lay_out_cross(const struct type_def *d, double r_y, struct grate_layout *L, char *why, size_t n)
{
    const double S = L->span_x;
    L->cross = d->cross;
    L->tilt = d->tilt * DEG;
    L->cross_t = d->cross_t;
    if (d->cross == CROSS_NONE) {
        L->gap_x = S;
        return ISPH_OK;
    }
    if (d->cross_e > 0) {
        L->ncross = count_fixed(S, d->cross_e, d->cross_p);
        L->cross_e = d->cross_e;
    } else {
        /* the open fraction along the flow that makes the grate's ratio Chart 9B's */
        const double r_x = d->cross == CROSS_BAR ? d->long_r : d->ratio / r_y;
        L->ncross = count_derived(S, d->cross_p, r_x);
        L->cross_e = (1 - r_x) * S / L->ncross;
    }
    L->gap_x = (S - L->ncross * L->cross_e) / (L->ncross + 1);
    if (d->cross == CROSS_BAR) {
        L->cross_t = L->cross_e;
        L->cross_d = d->cross_d;
    } else if (d->cross == CROSS_VANE) {
        L->cross_d = L->cross_e; /* a quarter circle: its footprint is its radius and depth */
        if (!(L->cross_d > d->cross_t)) {
            snprintf(why, n,
                     "vanes of %g m footprint are thinner than their %g m thickness (allowed: a longer "
                     "grate)",
                     L->cross_e, d->cross_t);
            return ISPH_ERR;
        }
    } else {
        /* footprint = t / cos(tilt) + depth tan(tilt) */
        L->cross_d = (L->cross_e - d->cross_t / cos(L->tilt)) / tan(L->tilt);
        if (!(L->cross_d > 0)) {
            snprintf(why, n,
                     "tilt bars of %g m footprint leave no depth at %g degrees (allowed: a longer grate)",
                     L->cross_e, d->tilt);
            return ISPH_ERR;
        }
    }
    return ISPH_OK;
}

int grate_type_layout(const struct scene_grate *gr, struct grate_layout *L, char *why, size_t n)
{
    memset(L, 0, sizeof *L);
    if (gr->type <= GRATE_CUSTOM || gr->type >= GRATE_NTYPE) {
        snprintf(why, n, "not a catalogue grate");
        return ISPH_ERR;
    }
    const struct type_def *d = &DEFS[gr->type];
    L->type = gr->type;
    L->ratio = d->ratio;
    L->span_x = gr->length - 2 * gr->frame;
    L->span_y = gr->width - 2 * gr->frame;
    if (!(L->span_x > d->long_p && L->span_y > d->long_p)) {
        snprintf(why, n,
                 "a clear span of %g x %g m holds no pitch of %g m (allowed: a larger grate or a smaller "
                 "frame)",
                 L->span_x, L->span_y, d->long_p);
        return ISPH_ERR;
    }
    const double r_y = lay_out_long(d, L);
    if (lay_out_cross(d, r_y, L, why, n) != ISPH_OK) return ISPH_ERR;
    L->long_d = d->long_d > 0 ? d->long_d : L->cross_d; /* bearing bars as deep as the vanes */
    L->open_area = (L->span_y - L->nlong * L->long_w) * (L->span_x - L->ncross * L->cross_e);
    return ISPH_OK;
}

double grate_type_min_gap(const struct grate_layout *L)
{
    return L->ncross > 0 && L->gap_x < L->gap_y ? L->gap_x : L->gap_y;
}

/* ---- members across the flow as solids ---- */

/* A closed mesh from a profile in the (x, z) plane extruded over y in [y0, y1]. The profile
 * is a band between two chains of k + 1 points, o (one face) and i (the other), its outline
 * o_0 .. o_k, i_k .. i_0; each cap is the strip of quads (o_j, o_j+1, i_j+1, i_j), so the band
 * may be curved. Wound outward (the orientation turned by the sign of the volume). */
static void band_mesh(struct stl_mesh *m, const double (*o)[2], const double (*in)[2], int k, double y0,
                      double y1)
{
    const int nv = 2 * (k + 1);
    double loop[2 * (VANE_FACETS + 1)][2];
    for (int j = 0; j <= k; j++) {
        memcpy(loop[j], o[j], sizeof loop[j]);
        memcpy(loop[nv - 1 - j], in[j], sizeof loop[j]);
    }
    const size_t t0 = m->ntri;
    for (int q = 0; q < nv; q++) { /* sides: edge q -> q+1 of the outline */
        const double *p = loop[q], *r = loop[(q + 1) % nv];
        const double a[3] = {p[0], y0, p[1]}, b[3] = {r[0], y0, r[1]};
        const double c[3] = {r[0], y1, r[1]}, d[3] = {p[0], y1, p[1]};
        stl_add_tri(m, a, b, c);
        stl_add_tri(m, a, c, d);
    }
    for (int j = 0; j < k; j++) { /* caps: at y1 the outline's turn, at y0 the reverse */
        const double *q4[4] = {o[j], o[j + 1], in[j + 1], in[j]};
        double A[4][3], B[4][3];
        for (int s = 0; s < 4; s++) {
            A[s][0] = B[s][0] = q4[s][0], A[s][2] = B[s][2] = q4[s][1];
            A[s][1] = y0, B[s][1] = y1;
        }
        stl_add_tri(m, B[0], B[1], B[2]);
        stl_add_tri(m, B[0], B[2], B[3]);
        stl_add_tri(m, A[0], A[2], A[1]);
        stl_add_tri(m, A[0], A[3], A[2]);
    }
    double vol = 0; /* signed volume (divergence theorem): negative = wound inward */
    for (size_t t = t0; t < m->ntri; t++) {
        const double(*v)[3] = m->tri[t];
        vol += v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1]) -
               v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0]) +
               v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
    }
    if (vol < 0)
        for (size_t t = t0; t < m->ntri; t++) {
            double tmp[3];
            memcpy(tmp, m->tri[t][1], sizeof tmp);
            memcpy(m->tri[t][1], m->tri[t][2], sizeof tmp);
            memcpy(m->tri[t][2], tmp, sizeof tmp);
        }
}

/* The first member's profile: a vane (quarter circle of outer radius R = depth, thickness t,
 * horizontal at the top at x0, vertical at the bottom at x0 + R: the convex face up and
 * downstream, ASSUMED) or a tilt bar (top from x0 to x0 + t / cos, leaning downstream with
 * depth). Returns k, the chains' facets. */
static int member_profile(const struct grate_layout *L, double x0, double zt, double (*o)[2], double (*in)[2])
{
    if (L->cross == CROSS_VANE) {
        const double R = L->cross_d, t = L->cross_t;
        for (int j = 0; j <= VANE_FACETS; j++) {
            const double f = 0.5 * 3.14159265358979323846 * j / VANE_FACETS, s = sin(f), c = cos(f);
            o[j][0] = x0 + R * s, o[j][1] = zt - R + R * c;
            in[j][0] = x0 + (R - t) * s, in[j][1] = zt - R + (R - t) * c;
        }
        /* the ends exact: the top at zt, the bottom at zt - R */
        o[0][1] = zt, o[VANE_FACETS][0] = x0 + R, o[VANE_FACETS][1] = in[VANE_FACETS][1] = zt - R;
        return VANE_FACETS;
    }
    const double top = L->cross_t / cos(L->tilt), run = L->cross_d * tan(L->tilt), zb = zt - L->cross_d;
    o[0][0] = x0, o[0][1] = zt, o[1][0] = x0 + run, o[1][1] = zb;
    in[0][0] = x0 + top, in[0][1] = zt, in[1][0] = x0 + run + top, in[1][1] = zb;
    return 1;
}

int grate_type_add_cross(struct scene *sc, const struct scene_grate *gr, const struct grate_layout *L,
                         double a_lo, double c_lo, double c_hi, double zt)
{
    if (L->ncross <= 0) return 0;
    if (sc->nsolid >= SCENE_MAX_OBJ) return -1;
    struct scene_solid *so = &sc->solid[sc->nsolid++];
    memset(so, 0, sizeof *so);
    snprintf(so->name, sizeof so->name, "%.40s_%s", gr->name, L->cross == CROSS_BAR ? "cross_bars" : "vanes");
    so->line = gr->line;
    so->mesh = -1;
    so->scale = 1;
    so->generated = 1;
    so->repeat = L->ncross;
    so->step[0] = L->cross_e + L->gap_x;
    const double x0 = a_lo + L->gap_x;
    if (L->cross == CROSS_BAR) {
        so->kind = SOLID_BOX;
        const double lo[3] = {x0, c_lo, zt - L->cross_d}, hi[3] = {x0 + L->cross_e, c_hi, zt};
        memcpy(so->lo, lo, sizeof lo);
        memcpy(so->hi, hi, sizeof hi);
        return 0;
    }
    double o[VANE_FACETS + 1][2], in[VANE_FACETS + 1][2];
    const int k = member_profile(L, x0, zt, o, in);
    struct stl_mesh m = {0};
    band_mesh(&m, (const double(*)[2])o, (const double(*)[2])in, k, c_lo, c_hi);
    so->kind = SOLID_MESH;
    so->mesh = stl_register(&m);
    snprintf(so->path, sizeof so->path, "(generated %s)", L->cross == CROSS_VANE ? "vane" : "tilt bar");
    return 0;
}

double grate_type_clear_x(const struct grate_layout *L, double a_lo, double x0, double x1)
{
    double clear = x1 - x0;
    for (int k = 0; k < L->ncross; k++) {
        const double m0 = a_lo + L->gap_x + k * (L->cross_e + L->gap_x), m1 = m0 + L->cross_e;
        const double ov = fmin(x1, m1) - fmax(x0, m0);
        if (ov > 0) clear -= ov;
    }
    return clear;
}

void grate_type_report(const struct scene_grate *gr, const struct grate_layout *L, double dx, FILE *f)
{
    static const char *const what[] = {"", "cross bars", "curved vanes", "tilt bars"};
    const double area = gr->length * gr->width;
    fprintf(f, "  grate %s: type %s, %g x %g m, frame %g m; Chart 9B opening ratio %.2f\n", gr->name,
            grate_type_name(gr->type), gr->length, gr->width, gr->frame, L->ratio);
    fprintf(f, "    %d bars along the flow, %.4g m wide (%.2f dx), %.4g m deep; gaps %.4g m (%.2f dx)\n",
            L->nlong, L->long_w, L->long_w / dx, L->long_d, L->gap_y, L->gap_y / dx);
    if (L->ncross > 0) {
        fprintf(f, "    %d %s across the flow, %.4g m in plan (%.2f dx), %.4g m thick, %.4g m deep",
                L->ncross, what[L->cross], L->cross_e, L->cross_e / dx, L->cross_t, L->cross_d);
        if (L->cross == CROSS_TILT) fprintf(f, ", %g degrees from the vertical", L->tilt / DEG);
        fprintf(f, "; gaps %.4g m (%.2f dx) in plan\n", L->gap_x, L->gap_x / dx);
    }
    fprintf(f, "    open area %.6g m2 of %.6g m2: open-area ratio %.4f (Chart 9B %.2f, %+.1f %%)\n",
            L->open_area, area, L->open_area / area, L->ratio, 100 * (L->open_area / area / L->ratio - 1));
}
