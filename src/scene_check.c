/* scene_check.c - checks across the keys of a converted scene: one per object kind, and of
 * the global sections (domain, particles, time, render).
 *
 * A check that finds a value wrong names where that value was given; a cross check (lo
 * against hi, an object against the domain) names the object's header, unless the value
 * came from elsewhere (a -P override, or a scene file built on the object's base), which is
 * then named instead. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "estimate.h"
#include "grate_types.h"
#include "interface.h"
#include "scene_internal.h"
#include "stl.h"

int scene_given(const struct scene_slot *sl, const char *key)
{
    int j = scene_find_key(sl->kind, key);
    return j >= 0 && sl->val[j] != NULL;
}

struct scene_pos scene_key_pos(const struct scene_slot *sl, const char *key)
{
    int j = scene_find_key(sl->kind, key);
    return (j >= 0 && sl->val[j]) ? sl->vat[j] : sl->at;
}

/* Position for a cross check: the object's header, or where the value was given if not in
 * the header's file (-P:N, or the file built on the object's base). */
static struct scene_pos obj_pos(const struct scene_slot *sl, const char *key)
{
    int j = scene_find_key(sl->kind, key);
    int elsewhere = j >= 0 && sl->val[j] && (sl->vat[j].line < 0 || sl->vat[j].file != sl->at.file);
    return elsewhere ? sl->vat[j] : sl->at;
}

/* lo < hi on every axis except `skip`. */
static void check_box(struct scene_loader *ld, const struct scene_slot *sl, const double *lo,
                      const double *hi, int skip)
{
    for (int a = 0; a < ld->sc->dim && !ld->failed; a++)
        if (a != skip && !(lo[a] < hi[a]))
            scene_fail(ld, obj_pos(sl, "hi"), "%s.hi: must be > lo along %s (%s = %g <= lo %g)", sl->label,
                       scene_axis_name(a), scene_axis_name(a), hi[a], lo[a]);
}

/* lo, hi inside the domain on every axis except `skip`. */
static void check_inside(struct scene_loader *ld, const struct scene_slot *sl, const double *lo,
                         const double *hi, int skip)
{
    const struct scene *sc = ld->sc;
    for (int a = 0; a < sc->dim && !ld->failed; a++) {
        if (a == skip) continue;
        if (lo[a] < sc->lo[a] - DOMAIN_TOL)
            scene_fail(ld, obj_pos(sl, "lo"), "%s.lo: outside the domain (%s = %g < domain.lo %g)", sl->label,
                       scene_axis_name(a), lo[a], sc->lo[a]);
        else if (hi[a] > sc->hi[a] + DOMAIN_TOL)
            scene_fail(ld, obj_pos(sl, "hi"), "%s.hi: outside the domain (%s = %g > domain.hi %g)", sl->label,
                       scene_axis_name(a), hi[a], sc->hi[a]);
    }
}

/* ---------------------------------------------------------------- reach of the solids */

/* Solids may reach past the domain (a floor wider than the tank, a wall through its side),
 * but not far: sampling a polygon or a cylinder walks its whole extent, so a vertex at
 * 1e6 m sampled for a minute. The reach: SCENE_NEAR domain extents past each side. */
static void near_box(const struct scene *sc, double nlo[3], double nhi[3])
{
    for (int a = 0; a < 3; a++) {
        const double L = sc->hi[a] - sc->lo[a];
        nlo[a] = sc->lo[a] - SCENE_NEAR * L;
        nhi[a] = sc->hi[a] + SCENE_NEAR * L;
    }
}

/* The box lo..hi (of a solid's first copy) within reach, then all repeat copies; a failure
 * names key[0] below the domain, key[1] above it (the copies: repeat). */
static void check_reach(struct scene_loader *ld, const struct scene_slot *sl, const char *const key[2],
                        const double *lo, const double *hi, int repeat, const double *step)
{
    const struct scene *sc = ld->sc;
    double nlo[3], nhi[3];
    near_box(sc, nlo, nhi);
    for (int copies = 0; copies < 2 && !ld->failed; copies++)
        for (int a = 0; a < sc->dim && !ld->failed; a++) {
            const double sh = copies ? (repeat - 1) * step[a] : 0.0;
            const double l = lo[a] + fmin(sh, 0.0), h = hi[a] + fmax(sh, 0.0);
            if (l >= nlo[a] && h <= nhi[a]) continue;
            const int low = !(l >= nlo[a]);
            const char *k = copies ? "repeat" : key[!low];
            scene_fail(ld, obj_pos(sl, k),
                       "%s.%s: %sreaches %s = %g m, too far %s the domain (allowed: %s from %g to %g m, "
                       "the domain and %g times its extent each side)",
                       sl->label, k, copies ? "the last copy " : "", scene_axis_name(a), low ? l : h,
                       low ? "below" : "above", scene_axis_name(a), nlo[a], nhi[a], SCENE_NEAR);
        }
}

/* Copies of a solid: with repeat > 1, a step of at least the boundary-point spacing (closer
 * copies sample the same points again), and every copy within reach. */
static void check_solid_reach(struct scene_loader *ld, const struct scene_slot *sl, const char *const key[2],
                              const double *lo, const double *hi)
{
    const struct scene *sc = ld->sc;
    const struct scene_solid *o = &sc->solid[sl->idx];
    const double st = sqrt(o->step[0] * o->step[0] + o->step[1] * o->step[1] + o->step[2] * o->step[2]);
    if (o->repeat > 1 && !(st >= scene_bp_spacing(sc)))
        scene_fail(ld, scene_key_pos(sl, "step"),
                   "%s.step: copies %g m apart (allowed: with repeat > 1, a step of "
                   "at least the boundary-point spacing %g m)",
                   sl->label, st, scene_bp_spacing(sc));
    else
        check_reach(ld, sl, key, lo, hi, o->repeat, o->step);
}

/* A box of an object: lo < hi and inside the domain. */
static void check_region(struct scene_loader *ld, const struct scene_slot *sl, const double *lo,
                         const double *hi)
{
    check_box(ld, sl, lo, hi, -1);
    check_inside(ld, sl, lo, hi, -1);
}

/* An active interval t_start < t_end (inflow, rain). */
static void check_interval(struct scene_loader *ld, const struct scene_slot *sl, double t_start, double t_end)
{
    if (!ld->failed && !(t_end > t_start))
        scene_fail(ld, scene_key_pos(sl, "t_end"), "%s.t_end: must be > t_start (got %g <= %g)", sl->label,
                   t_end, t_start);
}

/* Objects that need a 3-D scene; 0 if it is one. */
static int need_3d(struct scene_loader *ld, const struct scene_slot *sl, const char *what)
{
    if (ld->sc->dim == 3) return 0;
    scene_fail(ld, sl->at, "%s: %s need dim = 3 (got %d)", sl->label, what, ld->sc->dim);
    return -1;
}

/* Normalise in place unless already unit length to rounding (keeps write/load exact). */
static int normalise(double *n)
{
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 0)) return -1;
    if (fabs(l - 1.0) > 4 * DBL_EPSILON)
        for (int a = 0; a < 3; a++) n[a] /= l;
    return 0;
}

/* ---------------------------------------------------------------- one check per object kind */

static void check_box_object(struct scene_loader *ld, const struct scene_slot *sl)
{
    struct scene_solid *o = &ld->sc->solid[sl->idx];
    check_box(ld, sl, o->lo, o->hi, -1);
    if (!ld->failed) check_solid_reach(ld, sl, (const char *const[2]){"lo", "hi"}, o->lo, o->hi);
    if (!ld->failed && !o->hollow && o->open_faces)
        scene_fail(ld, scene_key_pos(sl, "open"),
                   "%s.open: open faces need mode = hollow (allowed: none with mode = solid)", sl->label);
}

/* Polygons and planes: a nonzero normal, made unit. */
static void check_normal(struct scene_loader *ld, const struct scene_slot *sl)
{
    if (normalise(ld->sc->solid[sl->idx].normal))
        scene_fail(ld, scene_key_pos(sl, "normal"), "%s.normal: zero vector (allowed: a nonzero vector)",
                   sl->label);
}

/* A polygon: its normal, and its vertices (every copy) within reach. */
static void check_polygon(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_solid *o = &ld->sc->solid[sl->idx];
    check_normal(ld, sl);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < o->nvert; i++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], o->vert[i][a]);
            hi[a] = fmax(hi[a], o->vert[i][a]);
        }
    if (!ld->failed) check_solid_reach(ld, sl, (const char *const[2]){"vertices", "vertices"}, lo, hi);
}

static void check_cylinder(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_solid *o = &ld->sc->solid[sl->idx];
    if (ld->sc->dim == 3 && o->p0[0] == o->p1[0] && o->p0[1] == o->p1[1] && o->p0[2] == o->p1[2])
        scene_fail(ld, scene_key_pos(sl, "p1"), "%s.p1: equal to p0 (allowed: a point distinct from p0)",
                   sl->label);
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        const double q = ld->sc->dim == 3 ? o->p1[a] : o->p0[a];
        lo[a] = fmin(o->p0[a], q) - o->radius;
        hi[a] = fmax(o->p0[a], q) + o->radius;
    }
    const char *k = ld->sc->dim == 3 ? "p1" : "p0";
    if (!ld->failed) check_solid_reach(ld, sl, (const char *const[2]){k, k}, lo, hi);
}

/* Read the mesh now (errors name the key) and register it. */
static void check_stl(struct scene_loader *ld, const struct scene_slot *sl)
{
    struct scene_solid *o = &ld->sc->solid[sl->idx];
    if (need_3d(ld, sl, "STL solids")) return;
    /* a relative path is read from the folder of the scene file that gives it; stored
     * absolute so that the resolved params.ini loads from anywhere */
    char full[2 * SCENE_PATH_LEN + 600], real[4096];
    scene_path_beside(ld->file[scene_key_pos(sl, "file").file], o->path, full, sizeof full);
    struct err_msg e2 = {{0}};
    struct stl_mesh mesh;
    if (stl_read(full, o->scale, o->offset, &mesh, &e2) != ISPH_OK) {
        scene_fail(ld, scene_key_pos(sl, "file"), "%s.file: %s", sl->label, e2.text);
        return;
    }
    if (realpath(full, real) && strlen(real) < SCENE_PATH_LEN) {
        memset(o->path, 0, sizeof o->path);
        memcpy(o->path, real, strlen(real));
    }
    double lo[3], hi[3];
    memcpy(lo, mesh.lo, sizeof lo);
    memcpy(hi, mesh.hi, sizeof hi);
    o->mesh = stl_register(&mesh);
    check_solid_reach(ld, sl, (const char *const[2]){"offset", "offset"}, lo, hi);
}

/* A street: lo < hi, and the slab with its curb within reach of the domain (inlet.c then
 * places it; its own rules are there). */
static void check_street(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_street *o = &ld->sc->street[sl->idx];
    if (need_3d(ld, sl, "streets and grates")) return;
    check_box(ld, sl, o->lo, o->hi, -1);
    const double lo[3] = {o->lo[0], o->lo[1], o->lo[2]};
    const double hi[3] = {o->hi[0], o->hi[1] + o->curb_width, o->hi[2] + o->curb_height};
    const double none[3] = {0, 0, 0};
    if (!ld->failed) check_reach(ld, sl, (const char *const[2]){"lo", "hi"}, lo, hi, 1, none);
}

/* A catalogue grate: its type sets bars, bar_width, bar_spacing and bar_depth (a value given
 * that is not the type's is refused, so that a resolved params.ini loads again), and its gaps
 * need 4 dx (the gap rule, docs/inlets.md, studies/grate_orifice/). */
static void check_grate_type(struct scene_loader *ld, const struct scene_slot *sl, struct scene_grate *gr)
{
    struct grate_layout L;
    char why[WHY_LEN];
    const char *type = grate_type_name(gr->type);
    if (grate_type_layout(gr, &L, why, sizeof why) != ISPH_OK) {
        scene_fail(ld, scene_key_pos(sl, "type"), "%s.type: %s", sl->label, why);
        return;
    }
    if (scene_given(sl, "bars") && gr->bars != 1) {
        scene_fail(ld, scene_key_pos(sl, "bars"),
                   "%s.bars: set by type = %s (parallel; allowed: leave it out, "
                   "or type = custom)",
                   sl->label, type);
        return;
    }
    const char *key[3] = {"bar_width", "bar_spacing", "bar_depth"};
    double *field[3] = {&gr->bar_width, &gr->bar_spacing, &gr->bar_depth};
    const double value[3] = {L.long_w, L.gap_y, L.long_d};
    for (int k = 0; k < 3; k++) {
        if (scene_given(sl, key[k]) && !(fabs(*field[k] - value[k]) <= 1e-9 * value[k])) {
            scene_fail(ld, scene_key_pos(sl, key[k]),
                       "%s.%s: set by type = %s (%.6g m here; allowed: leave it "
                       "out, or type = custom)",
                       sl->label, key[k], type, value[k]);
            return;
        }
        *field[k] = value[k];
    }
    gr->bars = 1;
    const double gap = grate_type_min_gap(&L), dx = ld->sc->dx;
    if (gap < 4 * dx * (1 - 1e-9))
        scene_fail(ld, scene_key_pos(sl, "type"),
                   "%s.type: gaps of %.2f dx at dx = %g cm; this grate needs dx <= "
                   "%.3g cm (4 dx per gap, docs/inlets.md)",
                   sl->label, gap / dx, 100 * dx, 100 * gap / 4);
}

/* The grate's own rules need its street: inlet_expand (inlet.c). Here a catalogue type's
 * bars and gaps, then what bounds the solids it makes: at most SCENE_MAX_REPEAT bars across
 * the opening. */
static void check_grate(struct scene_loader *ld, const struct scene_slot *sl)
{
    struct scene_grate *o = &ld->sc->grate[sl->idx];
    if (need_3d(ld, sl, "streets and grates")) return;
    if (o->type != GRATE_CUSTOM) {
        check_grate_type(ld, sl, o);
        return; /* the type's pitch is a few centimetres */
    }
    const double span = fmax(o->length, o->width), pitch = o->bar_width + o->bar_spacing;
    if (o->bar_width > 0 && !(pitch * SCENE_MAX_REPEAT >= span))
        scene_fail(ld, scene_key_pos(sl, scene_given(sl, "bar_spacing") ? "bar_spacing" : "bar_width"),
                   "%s.%s: bar_width + bar_spacing = %g m makes more than %d bars across %g m (allowed: "
                   "bar_width + bar_spacing >= %g m)",
                   sl->label, scene_given(sl, "bar_spacing") ? "bar_spacing" : "bar_width", pitch,
                   SCENE_MAX_REPEAT, span, span / SCENE_MAX_REPEAT);
}

/* A gutter: 3-D, on a street, exactly one of flow and spread; the section's own rules need
 * the street: gutter_expand (gutter.c). */
static void check_gutter(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_gutter *o = &ld->sc->gutter[sl->idx];
    if (need_3d(ld, sl, "gutters")) return;
    if (!ld->sc->nstreet) {
        scene_fail(ld, sl->at, "%s: a gutter needs a [street.NAME] (allowed: one street)", sl->label);
        return;
    }
    if ((o->flow > 0) == (o->spread > 0)) {
        const int both = o->flow > 0;
        scene_fail(ld, both ? scene_key_pos(sl, "spread") : sl->at,
                   "%s.%s: %s (allowed: exactly one of flow, "
                   "spread > 0)",
                   sl->label, both ? "spread" : "flow",
                   both ? "both flow and spread given" : "neither flow nor spread given");
        return;
    }
    check_interval(ld, sl, o->t_start, o->t_end);
}

static void check_fluid(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_fluid *o = &ld->sc->fluid[sl->idx];
    check_region(ld, sl, o->lo, o->hi);
}

/* Exactly one of velocity and flow_rate; a face of zero extent along the flow axis, which
 * is not periodic; inside the domain. */
/* A face lo..hi of an inflow or interface: zero extent along exactly one axis, which is the
 * axis of its direction. 0, or -1 after scene_fail. */
static int check_face(struct scene_loader *ld, const struct scene_slot *sl, const double *lo,
                      const double *hi, int axis)
{
    int zero = -1, nzero = 0;
    for (int a = 0; a < ld->sc->dim; a++)
        if (lo[a] == hi[a]) zero = a, nzero++;
    if (nzero != 1) {
        scene_fail(
            ld, obj_pos(sl, "hi"),
            "%s.hi: the face must have zero extent along exactly one axis (%d axes with lo = hi; allowed: 1)",
            sl->label, nzero);
        return -1;
    }
    if (axis != zero) {
        scene_fail(ld, scene_key_pos(sl, "direction"),
                   "%s.direction: axis %s is not the face normal (allowed: +%s or -%s)", sl->label,
                   scene_axis_name(axis), scene_axis_name(zero), scene_axis_name(zero));
        return -1;
    }
    return 0;
}

/* An inflow replaying an interface file (inflow.from): no velocity or flow rate of its own,
 * the file read and matched against the face (interface.h); the path stored absolute, so
 * that the resolved params.ini loads from anywhere. */
static void check_inflow_from(struct scene_loader *ld, const struct scene_slot *sl)
{
    struct scene_inflow *o = &ld->sc->inflow[sl->idx];
    if (scene_given(sl, "velocity") || scene_given(sl, "flow_rate")) {
        const char *k = scene_given(sl, "velocity") ? "velocity" : "flow_rate";
        scene_fail(ld, scene_key_pos(sl, k),
                   "%s.%s: given with from (allowed: from alone, its flow is the file's, or exactly one of "
                   "velocity, flow_rate)",
                   sl->label, k);
        return;
    }
    char full[2 * SCENE_PATH_LEN + 600], real[4096], why[ERR_MSG_LEN];
    scene_path_beside(ld->file[scene_key_pos(sl, "from").file], o->from, full, sizeof full);
    if (iface_check_face(full, ld->sc, o, why, sizeof why) != ISPH_OK) {
        scene_fail(ld, scene_key_pos(sl, "from"), "%s.from: %s", sl->label, why);
        return;
    }
    if (realpath(full, real) && strlen(real) < SCENE_PATH_LEN) {
        memset(o->from, 0, sizeof o->from);
        memcpy(o->from, real, strlen(real));
    }
}

static void check_inflow(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene *sc = ld->sc;
    const struct scene_inflow *o = &sc->inflow[sl->idx];
    int hv = scene_given(sl, "velocity"), hf = scene_given(sl, "flow_rate");
    if (hv == hf && !scene_given(sl, "from")) {
        scene_fail(ld, hv ? scene_key_pos(sl, "flow_rate") : sl->at,
                   "%s.%s: %s (allowed: exactly one of velocity, flow_rate)", sl->label,
                   hv ? "flow_rate" : "velocity",
                   hv ? "both velocity and flow_rate given" : "neither velocity nor flow_rate given");
        return;
    }
    if (check_face(ld, sl, o->lo, o->hi, o->axis)) return;
    const int zero = o->axis;
    const char *ax = scene_axis_name(o->axis);
    if (sc->periodic[o->axis]) {
        scene_fail(ld, scene_key_pos(sl, "direction"),
                   "%s.direction: inflow along periodic axis %s (allowed: a non-periodic axis)", sl->label,
                   ax);
        return;
    }
    check_box(ld, sl, o->lo, o->hi, zero);
    check_inside(ld, sl, o->lo, o->hi, -1);
    check_interval(ld, sl, o->t_start, o->t_end);
    if (!ld->failed && scene_given(sl, "from") && o->pressure == INFLOW_P_FOLLOW)
        scene_fail(ld, scene_key_pos(sl, "pressure"),
                   "%s.pressure: follow on a face replaying an interface file (allowed: top with from)",
                   sl->label);
    if (!ld->failed && scene_given(sl, "from")) {
        check_inflow_from(ld, sl);
        return;
    }
    /* a flow rate through a face the size of a particle would enter at any speed */
    double area = 1.0;
    for (int a = 0; a < sc->dim; a++)
        if (a != zero) area *= fmax(o->hi[a] - o->lo[a], sc->dx);
    if (!ld->failed && hf && !(o->flow_rate <= SCENE_SPEED_MAX * area))
        scene_fail(ld, scene_key_pos(sl, "flow_rate"),
                   "%s.flow_rate: %g m3/s through a face of %g m%s enters at "
                   "%g m/s (allowed: at most %g m/s, %g l/min)",
                   sl->label, o->flow_rate, area, sc->dim == 3 ? "2" : "", o->flow_rate / area,
                   SCENE_SPEED_MAX, SCENE_SPEED_MAX * area * 6e4);
}

/* An interface rectangle: a face across its direction, inside the domain. */
static void check_interface(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_interface *o = &ld->sc->interface[sl->idx];
    if (check_face(ld, sl, o->lo, o->hi, o->axis)) return;
    check_box(ld, sl, o->lo, o->hi, o->axis);
    check_inside(ld, sl, o->lo, o->hi, -1);
}

static void check_rain(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_rain *o = &ld->sc->rain[sl->idx];
    check_region(ld, sl, o->lo, o->hi);
    check_interval(ld, sl, o->t_start, o->t_end);
}

static void check_sink(struct scene_loader *ld, const struct scene_slot *sl)
{
    struct scene_sink *o = &ld->sc->sink[sl->idx];
    check_region(ld, sl, o->lo, o->hi);
    o->has_level = scene_given(sl, "level");
    const int v = scene_vertical_axis(ld->sc);
    if (!ld->failed && o->has_level && (o->level < o->lo[v] || o->level > o->hi[v]))
        scene_fail(ld, scene_key_pos(sl, "level"),
                   "%s.level: %g m outside the box's %s = %g .. %g m (allowed: "
                   "within the box)",
                   sl->label, o->level, scene_axis_name(v), o->lo[v], o->hi[v]);
}

/* An axis < dim, the plane inside the domain; lo and hi default to the domain's. */
static void check_gauge(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene *sc = ld->sc;
    struct scene_gauge *o = &ld->sc->gauge[sl->idx];
    const int a = o->axis;
    if (a >= sc->dim) {
        scene_fail(ld, scene_key_pos(sl, "axis"), "%s.axis: axis %s in a %d-D scene (allowed: %s)", sl->label,
                   scene_axis_name(a), sc->dim, sc->dim == 2 ? "x, y" : "x, y, z");
        return;
    }
    if (!scene_given(sl, "lo")) memcpy(o->lo, sc->lo, sizeof o->lo);
    if (!scene_given(sl, "hi")) memcpy(o->hi, sc->hi, sizeof o->hi);
    if (o->position < sc->lo[a] - DOMAIN_TOL || o->position > sc->hi[a] + DOMAIN_TOL) {
        int below = o->position < sc->lo[a];
        scene_fail(ld, obj_pos(sl, "position"), "%s.position: outside the domain (%s = %g %s domain.%s %g)",
                   sl->label, scene_axis_name(a), o->position, below ? "<" : ">", below ? "lo" : "hi",
                   below ? sc->lo[a] : sc->hi[a]);
        return;
    }
    check_box(ld, sl, o->lo, o->hi, a);
    check_inside(ld, sl, o->lo, o->hi, a);
}

/* A probe's point inside the domain (probe.c reads the fluid within 2h of it, which may
 * reach past the domain only through periodic faces). */
static void check_probe(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene *sc = ld->sc;
    const double *x = sc->probe[sl->idx].point;
    for (int a = 0; a < sc->dim && !ld->failed; a++)
        if (x[a] < sc->lo[a] - DOMAIN_TOL || x[a] > sc->hi[a] + DOMAIN_TOL) {
            const int below = x[a] < sc->lo[a];
            scene_fail(ld, obj_pos(sl, "point"), "%s.point: outside the domain (%s = %g %s domain.%s %g)",
                       sl->label, scene_axis_name(a), x[a], below ? "<" : ">", below ? "lo" : "hi",
                       below ? sc->lo[a] : sc->hi[a]);
        }
}

typedef void (*check_fn)(struct scene_loader *ld, const struct scene_slot *sl);
static const check_fn CHECK[NSEC] = {
    [K_BOX] = check_box_object,    [K_POLYGON] = check_polygon, [K_PLANE] = check_normal,
    [K_CYLINDER] = check_cylinder, [K_STL] = check_stl,         [K_FLUID] = check_fluid,
    [K_INFLOW] = check_inflow,     [K_RAIN] = check_rain,       [K_SINK] = check_sink,
    [K_GAUGE] = check_gauge,       [K_STREET] = check_street,   [K_GRATE] = check_grate,
    [K_GUTTER] = check_gutter,     [K_PROBE] = check_probe,     [K_INTERFACE] = check_interface,
};

void scene_check_objects(struct scene_loader *ld)
{
    for (int i = NGLOBAL; i < ld->scene.nslot && !ld->failed; i++) {
        const struct scene_slot *sl = &ld->scene.slot[i];
        CHECK[sl->kind](ld, sl);
    }
}

/* ---------------------------------------------------------------- global sections */

/* [render] size and colour range: even sizes, max > min unless both are 0. */
static void check_render_range(struct scene_loader *ld, const struct scene_slot *r)
{
    const struct scene *sc = ld->sc;
    if (sc->render_width % 2)
        scene_fail(ld, scene_key_pos(r, "width"),
                   "render.width: must be even (got %d px; allowed: even 16 to 8192 px, "
                   "libx264 yuv420p needs even sizes)",
                   sc->render_width);
    else if (sc->render_height % 2)
        scene_fail(ld, scene_key_pos(r, "height"),
                   "render.height: must be even (got %d px; allowed: even 16 to 8192 px, "
                   "libx264 yuv420p needs even sizes)",
                   sc->render_height);
    else if ((scene_given(r, "min") || scene_given(r, "max")) &&
             !(sc->render_min == 0 && sc->render_max == 0) && !(sc->render_max > sc->render_min))
        scene_fail(ld, scene_key_pos(r, scene_given(r, "max") ? "max" : "min"),
                   "render.max: must be > render.min (got max %g <= min %g; "
                   "allowed: max > min, or both 0 for the automatic range)",
                   sc->render_max, sc->render_min);
}

/* [render] the custom camera: eye and target given and distinct, up not along the view. */
static void check_render_camera(struct scene_loader *ld, const struct scene_slot *r)
{
    const struct scene *sc = ld->sc;
    if (!scene_given(r, "eye") || !scene_given(r, "target")) {
        const char *k = !scene_given(r, "eye") ? "eye" : "target";
        scene_fail(ld, scene_key_pos(r, "camera"),
                   "render.%s: missing, needed by camera = custom (allowed: 3 numbers in m)", k);
        return;
    }
    double d[3], l2 = 0, u2 = 0, c2 = 0;
    for (int a = 0; a < 3; a++) {
        d[a] = sc->cam_target[a] - sc->cam_eye[a];
        l2 += d[a] * d[a];
        u2 += sc->cam_up[a] * sc->cam_up[a];
    }
    if (!(l2 > 0)) {
        scene_fail(ld, scene_key_pos(r, "target"),
                   "render.target: equal to render.eye (allowed: a point distinct from eye)");
        return;
    }
    if (!(u2 > 0)) {
        scene_fail(ld, scene_key_pos(r, "up"),
                   "render.up: zero vector (allowed: a nonzero direction not parallel to target - eye)");
        return;
    }
    const double *u = sc->cam_up;
    double cx = d[1] * u[2] - d[2] * u[1], cy = d[2] * u[0] - d[0] * u[2], cz = d[0] * u[1] - d[1] * u[0];
    c2 = cx * cx + cy * cy + cz * cz;
    if (c2 < 1e-12 * l2 * u2) /* sin(angle) < 1e-6: no right-hand direction for the image */
        scene_fail(ld, scene_key_pos(r, "up"),
                   "render.up: parallel to the view direction target - eye (allowed: a direction "
                   "not parallel to it, e.g. the vertical axis)");
}

/* [render]: even sizes, a range with max > min, a custom camera that can see. */
static void check_render(struct scene_loader *ld)
{
    struct scene *sc = ld->sc;
    const struct scene_slot *r = &ld->scene.slot[S_RENDER];
    check_render_range(ld, r);
    if (ld->failed) return;
    if (!scene_given(r, "up")) {
        sc->cam_up[0] = sc->cam_up[1] = sc->cam_up[2] = 0.0;
        sc->cam_up[scene_vertical_axis(sc)] = 1.0;
    }
    if (sc->render_cameras & (1u << RCAM_CUSTOM)) check_render_camera(ld, r);
}

/* Lengths that size a search or a grid, against dx and the domain: the mixing length's
 * reach (its wall-distance cells are a fraction of it, and a rank keeps the boundary points
 * that far around its slabs), the wall law's sample height (the halo reaches that far), the
 * boundary-point spacing (points per area). */
static void check_lengths(struct scene_loader *ld)
{
    const struct scene *sc = ld->sc;
    const struct scene_slot *phy = &ld->scene.slot[S_PHYSICS], *wal = &ld->scene.slot[S_WALL];
    double ext = 0;
    for (int a = 0; a < sc->dim; a++) ext = fmax(ext, sc->hi[a] - sc->lo[a]);
    if (sc->eddy_viscosity && sc->eddy_model == EDDY_MIXING_LENGTH &&
        !(sc->mixing_length_max >= sc->dx && sc->mixing_length_max <= ext))
        scene_fail(ld, scene_key_pos(phy, "mixing_length_max"),
                   "physics.mixing_length_max: %g m (allowed: with "
                   "eddy_model = mixing_length, dx = %g m to the domain's largest extent %g m)",
                   sc->mixing_length_max, sc->dx, ext);
    else if (!(fabs(sc->wall_sample) <= ext))
        scene_fail(ld, scene_key_pos(wal, "sample_height"),
                   "wall.sample_height: %g m is more than the domain's "
                   "largest extent (allowed: -%g to %g m)",
                   sc->wall_sample, ext, ext);
    else if (sc->bp_spacing != 0 && !(sc->bp_spacing >= 0.01 * sc->dx && sc->bp_spacing <= 2 * sc->dx))
        scene_fail(ld, scene_key_pos(wal, "bp_spacing"),
                   "wall.bp_spacing: %g m (allowed: 0 for dx/2, or %g to %g m, "
                   "dx/100 to 2 dx)",
                   sc->bp_spacing, 0.01 * sc->dx, 2 * sc->dx);
}

void scene_check_globals(struct scene_loader *ld)
{
    const struct scene *sc = ld->sc;
    const struct scene_slot *dom = &ld->scene.slot[S_DOMAIN], *par = &ld->scene.slot[S_PARTICLES],
                            *tim = &ld->scene.slot[S_TIME];
    for (int a = 0; a < sc->dim && !ld->failed; a++)
        if (!(sc->hi[a] > sc->lo[a]))
            scene_fail(ld, scene_key_pos(dom, "hi"),
                       "domain.hi: must be > domain.lo along %s (%s = %g <= lo %g)", scene_axis_name(a),
                       scene_axis_name(a), sc->hi[a], sc->lo[a]);
    if (ld->failed) return;
    double ext = INFINITY;
    int ea = 0;
    for (int a = 0; a < sc->dim; a++)
        if (sc->hi[a] - sc->lo[a] < ext) ext = sc->hi[a] - sc->lo[a], ea = a;
    if (!(sc->dx < ext)) {
        scene_fail(ld, scene_key_pos(par, "dx"),
                   "particles.dx: must be smaller than the smallest domain extent (got %g m; "
                   "allowed: < %g m, the extent along %s)",
                   sc->dx, ext, scene_axis_name(ea));
        return;
    }
    if (!(sc->dx >= SCENE_MIN_DX))
        scene_fail(ld, scene_key_pos(par, "dx"),
                   "particles.dx: must be >= %g m (got %g m; allowed: %g m to the "
                   "smallest domain extent)",
                   SCENE_MIN_DX, sc->dx, SCENE_MIN_DX);
    for (int a = 0; a < sc->dim && !ld->failed; a++)
        if (!((sc->hi[a] - sc->lo[a]) / sc->dx <= SCENE_MAX_DOMAIN_DX))
            scene_fail(ld, scene_key_pos(par, "dx"),
                       "particles.dx: the domain is %.3g dx across along %s (allowed: "
                       "at most %g dx per axis, dx >= %g m)",
                       (sc->hi[a] - sc->lo[a]) / sc->dx, scene_axis_name(a), SCENE_MAX_DOMAIN_DX,
                       (sc->hi[a] - sc->lo[a]) / SCENE_MAX_DOMAIN_DX);
    if (!ld->failed) check_lengths(ld);
    if (ld->failed) return;
    if (sc->split_axis > sc->dim)
        scene_fail(ld, scene_key_pos(dom, "split_axis"),
                   "domain.split_axis: axis %s in a %d-D scene (allowed: auto, %s)",
                   scene_axis_name(sc->split_axis - 1), sc->dim, sc->dim == 2 ? "x, y" : "x, y, z");
    if (sc->dt_min > sc->dt_max)
        scene_fail(ld, scene_key_pos(tim, "dt_min"), "time.dt_min: must be <= dt_max (got %g s > %g s)",
                   sc->dt_min, sc->dt_max);
    if (!ld->failed) check_render(ld);
}

/* ---------------------------------------------------------------- memory */

/* The slot of object idx of section kind `kind` (solids: any solid kind), or NULL. */
static const struct scene_slot *object_slot(const struct scene_loader *ld, int kind, int idx)
{
    for (int i = NGLOBAL; i < ld->scene.nslot; i++) {
        const struct scene_slot *sl = &ld->scene.slot[i];
        const int same = kind == K_BOX ? scene_is_solid(sl->kind) : sl->kind == kind;
        if (same && sl->idx == idx) return sl;
    }
    return NULL;
}

/* Where the key that drives estimate es was given, and its name. */
static struct scene_pos driver_pos(const struct scene_loader *ld, const struct est *es, char *key, size_t n)
{
    const struct scene *sc = ld->sc;
    est_driver_key(sc, es, key, n);
    const struct scene_slot *sl = NULL;
    switch (es->driver) {
    case EST_DRIVER_INFLOW:
        if ((sl = object_slot(ld, K_INFLOW, es->obj))) return scene_key_pos(sl, strrchr(key, '.') + 1);
        break;
    case EST_DRIVER_RAIN:
        if ((sl = object_slot(ld, K_RAIN, es->obj))) return scene_key_pos(sl, "intensity");
        break;
    case EST_DRIVER_SOLID:
        /* copies of one solid of the scene file: its repeat */
        if (es->obj >= 0 && sc->solid[es->obj].repeat > 1 && (sl = object_slot(ld, K_BOX, es->obj))) {
            snprintf(key, n, "%s.repeat", sl->label);
            return scene_key_pos(sl, "repeat");
        }
        if (sc->bp_spacing > 0) return scene_key_pos(&ld->scene.slot[S_WALL], "bp_spacing");
        break;
    case EST_DRIVER_MIXING:
        return scene_key_pos(&ld->scene.slot[S_PHYSICS], "mixing_length_max");
    default:
        break;
    }
    return scene_key_pos(&ld->scene.slot[S_PARTICLES], "dx");
}

void scene_check_estimate(struct scene_loader *ld)
{
    struct est es;
    est_scene(ld->sc, &es);
    int nranks, on_node;
    est_ranks(&nranks, &on_node);
    char key[SCENE_NAME_LEN + 48], why[ERR_MSG_LEN];
    const struct scene_pos at = driver_pos(ld, &es, key, sizeof key);
    if (est_node_bytes(&es, nranks, on_node) > est_limit(NULL)) {
        est_excess_text(&es, nranks, on_node, why, sizeof why);
        scene_fail(ld, at, "%s: %s", key, why);
    } else if (est_hard_limit(ld->sc, &es, why, sizeof why))
        scene_fail(ld, scene_key_pos(&ld->scene.slot[S_PARTICLES], "dx"), "particles.dx: %s", why);
}
