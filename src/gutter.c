/* gutter.c - gutter inflows (see gutter.h).
 *
 * The section (HEC-22, FHWA-NHI-10-009, eq. 4-2 and the definitions beside it; the numbers
 * as scripts/hec22.py codes them): Q = (Ku / n) Sx^1.67 SL^0.5 T^2.67 with Ku = 0.376 (SI),
 * the depth at the curb d = T Sx, the area A = T^2 Sx / 2, V = Q / A. A gutter gives Q (then
 * T from eq. 4-2) or T (then Q); n is its own (0.016 unless given), Sx and SL the street's
 * unless given. The Froude number of the section is V / sqrt(g A / T) = V / sqrt(g d / 2)
 * (A / T, the hydraulic depth of a triangle).
 *
 * The face (street frame: x along the street, y across toward the curb face at y_curb, z
 * from the pavement at z_pav): the lattice of spacing dx on the plane x = position, columns
 * at y_j = y_curb - (j + 1/2) dx whose depth h_j = Sx (T - (j + 1/2) dx) holds the particles
 * of centres (k + 1/2) dx < h_j above the pavement, round(h_j / dx) of them (the lattice of
 * a fluid block, so that the section's area is A up to the rounding of each column). The
 * speeds, by gutter.profile:
 *   uniform  every slot at one speed (a plug at the section's mean, HEC-22's V);
 *   manning  depth-averaged, a column at u_j proportional to h_j^(2/3): the strip law
 *            u = (1/n) h^(2/3) SL^(1/2) that eq. 4-2 integrates (its 3/8 is the 0.376);
 *   log_law  manning's columns, each over its depth by the log law of the wall,
 *            u(z) = u_j ln(z / z0) / (ln(h_j / z0) - 1) (its depth average is u_j), with the
 *            wall law's roughness length z0 = ks / 30 + e^(-kappa B) nu / u* (wall_law.c) and
 *            u* = sqrt(g R SL), R = A / (wetted perimeter) of the section.
 * Then every speed is scaled by one factor so that the slots deliver Q exactly: a slot's
 * particles cross the face at u / dx per second, so the flow is sum(u) dx^2 = Q, counted in
 * whole particles like every inflow (sources.c). The section mean speed on the lattice is
 * Q / (slots dx^2), which differs from V by the lattice's area against A.
 *
 * The fill (gutter.fill > 0): the same lattice from the face to position + fill, as fluid
 * blocks (one per run of columns of equal depth, or per layer of it for log_law) at their
 * slots' mean speed, hydrostatic from their column's top: the street carries the section
 * at t = 0 instead of starting dry. */
#include "gutter.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define GUTTER_KU 0.376 /* eq. 4-2, SI */

#define GUTTER_ERR(gu, ...) err_set_at(e, sc->file, (gu)->line, "gutter", (gu)->name, __VA_ARGS__)

double gutter_flow(double n, double sx, double sl, double T)
{
    return GUTTER_KU / n * pow(sx, 1.67) * sqrt(sl) * pow(T, 2.67);
}

double gutter_spread(double n, double sx, double sl, double Q)
{
    return pow(Q * n / (GUTTER_KU * pow(sx, 1.67) * sqrt(sl)), 1.0 / 2.67);
}

static double gravity_norm(const struct scene *sc)
{
    return sqrt(sc->gravity[0] * sc->gravity[0] + sc->gravity[1] * sc->gravity[1] +
                sc->gravity[2] * sc->gravity[2]);
}

/* Particles in a column of depth h: the lattice centres (k + 1/2) dx below h. */
static int column_count(double h, double dx)
{
    int n = 0;
    while ((n + 0.5) * dx < h) n++;
    return n;
}

/* The wall law's roughness length for the section's friction velocity (log_law). */
static double roughness_length(const struct scene *sc, const struct scene_gutter *gu)
{
    const double wet = sqrt(gu->T * gu->T + gu->d * gu->d) + gu->d; /* pavement and curb face */
    const double ustar = sqrt(gravity_norm(sc) * gu->A / wet * gu->sl_used);
    return sc->ks / 30.0 + exp(-sc->kappa * sc->log_b) * sc->nu / ustar;
}

int gutter_slots(const struct scene *sc, const struct scene_gutter *gu, struct gutter_slot **slots)
{
    const double dx = sc->dx;
    const int ncol = (int)ceil(gu->T / dx) + 1;
    const int cap = ncol * (column_count(gu->d, dx) + 1);
    struct gutter_slot *s = err_calloc((size_t)cap + 1, sizeof *s);
    const double z0 = gu->profile == GUTTER_LOG_LAW ? roughness_length(sc, gu) : 0.0;
    int m = 0;
    double sum = 0;
    for (int j = 0; j < ncol; j++) {
        const double yc = (j + 0.5) * dx, h = gu->sx_used * (gu->T - yc);
        const int nk = column_count(h, dx);
        for (int k = 0; k < nk; k++) {
            double u = 1.0;
            if (gu->profile != GUTTER_UNIFORM) u = pow(h, 2.0 / 3.0);
            if (gu->profile == GUTTER_LOG_LAW) u *= log((k + 0.5) * dx / z0) / (log(h / z0) - 1.0);
            s[m].y = gu->y_curb - yc;
            s[m].z = gu->z_pav + (k + 0.5) * dx;
            s[m].u = u;
            s[m].top = gu->z_pav + nk * dx;
            sum += u;
            m++;
        }
    }
    /* one factor for all: the slots deliver Q = sum(u) dx^2 */
    const double c = sum > 0 ? gu->Q / (sum * dx * dx) : 0.0;
    for (int i = 0; i < m; i++) s[i].u *= c;
    *slots = s;
    return m;
}

/* Slopes, flow and spread, depth, area, speed and Froude number of gutter gu on street S. */
static int resolve_section(const struct scene *sc, const struct scene_street *S, struct scene_gutter *gu,
                           struct err_msg *e)
{
    gu->sx_used = gu->sx > 0 ? gu->sx : S->sx;
    gu->sl_used = gu->sl > 0 ? gu->sl : S->sl;
    if (!(gu->sx_used > 0))
        return GUTTER_ERR(gu,
                          "sx: no cross slope (the street's sx is 0; allowed: sx > 0 here or on the street)");
    if (!(gu->sl_used > 0))
        return GUTTER_ERR(gu, "sl: no longitudinal slope, so no uniform gutter flow (the street's sl is 0; "
                              "allowed: sl > 0 here or on the street)");
    gu->Q = gu->flow > 0 ? gu->flow : gutter_flow(gu->n, gu->sx_used, gu->sl_used, gu->spread);
    gu->T = gu->spread > 0 ? gu->spread : gutter_spread(gu->n, gu->sx_used, gu->sl_used, gu->flow);
    gu->d = gu->T * gu->sx_used;
    gu->A = 0.5 * gu->T * gu->T * gu->sx_used;
    gu->V = gu->Q / gu->A;
    gu->froude = gu->V / sqrt(gravity_norm(sc) * 0.5 * gu->d);
    gu->y_curb = S->hi[1];
    gu->z_pav = S->hi[2];
    return ISPH_OK;
}

/* The section and its inflow buffer on the street and in the domain. */
static int check_place(const struct scene *sc, const struct scene_street *S, const struct scene_gutter *gu,
                       struct err_msg *e)
{
    const double dx = sc->dx, buffer = (ceil(2.0 * scene_h(sc) / dx) + 1) * dx; /* sources.c's layers */
    if (gu->T > S->hi[1] - S->lo[1] + 1e-12)
        return GUTTER_ERR(gu,
                          "spread T = %.4g m is wider than the street (%.4g m; allowed: a smaller flow or "
                          "spread, or a wider street)",
                          gu->T, S->hi[1] - S->lo[1]);
    if (!(gu->d < S->curb_height))
        return GUTTER_ERR(gu,
                          "depth at the curb d = %.4g m reaches the curb top (curb_height %.4g m; allowed: "
                          "d < curb_height)",
                          gu->d, S->curb_height);
    if (gu->position - buffer < S->lo[0] - 1e-12 || gu->position + gu->fill > S->hi[0] + 1e-12)
        return GUTTER_ERR(
            gu,
            "position %.4g m: the face's buffer (%.4g m upstream) and its fill (%.4g m "
            "downstream) must lie on the street, x = %.4g to %.4g m (allowed: %.4g <= position <= %.4g)",
            gu->position, buffer, gu->fill, S->lo[0], S->hi[0], S->lo[0] + buffer, S->hi[0] - gu->fill);
    const double tol = 1e-9; /* as the scene's "inside the domain" checks */
    if (gu->position - buffer < sc->lo[0] - tol || gu->position + gu->fill > sc->hi[0] + tol ||
        gu->y_curb - gu->T < sc->lo[1] - tol || gu->y_curb > sc->hi[1] + tol ||
        gu->z_pav + gu->d > sc->hi[2] + tol)
        return GUTTER_ERR(
            gu, "the section, its buffer or its fill leave the domain (allowed: inside the domain)");
    if (column_count(gu->d, dx) == 0)
        return GUTTER_ERR(
            gu, "depth at the curb d = %.4g m holds no particle at dx = %g m (allowed: d >= dx / 2)", gu->d,
            dx);
    return ISPH_OK;
}

/* The generated inflow of gutter gi (its face's bounding box; sources.c takes the slots). */
static int add_inflow(struct scene *sc, int gi, double umax, struct err_msg *e)
{
    struct scene_gutter *gu = &sc->gutter[gi];
    if (sc->ninflow >= SCENE_MAX_OBJ) return GUTTER_ERR(gu, "too many inflows (allowed: %d)", SCENE_MAX_OBJ);
    struct scene_inflow *in = &sc->inflow[sc->ninflow];
    memset(in, 0, sizeof *in);
    memcpy(in->name, gu->name, sizeof in->name);
    in->line = gu->line;
    const double lo[3] = {gu->position, gu->y_curb - gu->T, gu->z_pav};
    const double hi[3] = {gu->position, gu->y_curb, gu->z_pav + gu->d};
    memcpy(in->lo, lo, sizeof lo);
    memcpy(in->hi, hi, sizeof hi);
    in->axis = 0;
    in->sign = 1;
    in->flow_rate = gu->Q;
    in->velocity = umax; /* for the automatic c0 */
    in->t_start = gu->t_start;
    in->t_end = gu->t_end;
    in->gutter = gi + 1;
    gu->inflow = sc->ninflow++;
    return ISPH_OK;
}

/* One fill block: columns y0..y1, layers z0..z1 of a column whose surface is at top. */
static int add_fill_block(struct scene *sc, struct scene_gutter *gu, double y0, double y1, double z0,
                          double z1, double top, double u)
{
    if (sc->nfluid >= SCENE_MAX_OBJ) return -1;
    struct scene_fluid *f = &sc->fluid[sc->nfluid++];
    memset(f, 0, sizeof *f);
    char owner[SCENE_NAME_LEN];
    memcpy(owner, gu->name, sizeof owner);
    snprintf(f->name, sizeof f->name, "%.40s_fill%d", owner, gu->nfill + 1);
    f->line = gu->line;
    const double lo[3] = {gu->position, y0, z0}, hi[3] = {gu->position + gu->fill, y1, z1};
    memcpy(f->lo, lo, sizeof lo);
    memcpy(f->hi, hi, sizeof hi);
    f->velocity[0] = u;
    f->pressure = PRESS_HYDROSTATIC;
    f->surface = top;
    f->generated = 1;
    gu->nfill++;
    return 0;
}

/* The fill: for each run of columns of equal depth (the slots come column by column from the
 * curb), one block at the run's mean speed, or one per layer for log_law. */
static int add_fill(struct scene *sc, struct scene_gutter *gu, const struct gutter_slot *s, int m, double dx)
{
    const int layers = gu->profile == GUTTER_LOG_LAW;
    int i = 0;
    while (i < m) {
        int r = i; /* the run: the slots up to the first of another column depth */
        while (r < m && s[r].top == s[i].top) r++;
        const int nk = (int)lround((s[i].top - gu->z_pav) / dx), ncol = (r - i) / nk;
        const double y1 = s[i].y + 0.5 * dx, y0 = y1 - ncol * dx;
        for (int k = 0; k < (layers ? nk : 1); k++) {
            double u = 0;
            int cnt = 0;
            for (int q = i; q < r; q++)
                if (!layers || lround((s[q].z - gu->z_pav) / dx - 0.5) == k) u += s[q].u, cnt++;
            const double z0 = layers ? gu->z_pav + k * dx : gu->z_pav;
            const double z1 = layers ? z0 + dx : s[i].top;
            if (add_fill_block(sc, gu, y0, y1, z0, z1, s[i].top, u / cnt)) return -1;
        }
        i = r;
    }
    return 0;
}

int gutter_expand(struct scene *sc, int gi, struct err_msg *e)
{
    struct scene_gutter *gu = &sc->gutter[gi];
    if (!sc->nstreet) return GUTTER_ERR(gu, "a gutter needs a [street.NAME] (allowed: one street)");
    const struct scene_street *S = &sc->street[0];
    if (resolve_section(sc, S, gu, e) != ISPH_OK || check_place(sc, S, gu, e) != ISPH_OK) return ISPH_ERR;
    struct gutter_slot *s = NULL;
    gu->nslot = gutter_slots(sc, gu, &s);
    double umax = 0;
    for (int i = 0; i < gu->nslot; i++) umax = fmax(umax, s[i].u);
    int rc = add_inflow(sc, gi, umax, e);
    gu->nfill = 0;
    if (rc == ISPH_OK && gu->fill >= sc->dx && add_fill(sc, gu, s, gu->nslot, sc->dx))
        rc = GUTTER_ERR(gu, "fill: too many fluid blocks (allowed: %d in all)", SCENE_MAX_OBJ);
    free(s);
    return rc;
}

void gutter_report(const struct scene *sc, FILE *f)
{
    static const char *const prof[] = {"uniform", "manning", "log_law"};
    const double dx = sc->dx;
    for (int i = 0; i < sc->ngutter; i++) {
        const struct scene_gutter *gu = &sc->gutter[i];
        const double lat = gu->nslot * dx * dx;
        fprintf(f,
                "  gutter %s: face x = %g m, Sx = %g, SL = %g, n = %g: Q = %.4g m3/s (%.4g l/s), T = %.4g m, "
                "d = %.4g m at the curb (%.2f dx), A = %.4g m2, V = %.4g m/s, Froude V/sqrt(g d/2) = %.3f\n",
                gu->name, gu->position, gu->sx_used, gu->sl_used, gu->n, gu->Q, 1e3 * gu->Q, gu->T, gu->d,
                gu->d / dx, gu->A, gu->V, gu->froude);
        fprintf(
            f,
            "    face lattice: %d slots, %.4g m2 (%+.1f %% of A), mean speed %.4g m/s; profile %s; the slots "
            "deliver Q exactly\n",
            gu->nslot, lat, 100 * (lat / gu->A - 1), gu->Q / lat, prof[gu->profile]);
        if (gu->nfill)
            fprintf(f, "    fill: the section from x = %g to %g m at t = 0 (%d fluid blocks)\n", gu->position,
                    gu->position + gu->fill, gu->nfill);
    }
}
