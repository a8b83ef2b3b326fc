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

#include "grate_types.h"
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
static void check_box(struct scene_loader *ld, const struct scene_slot *sl, const double *lo, const double *hi,
                      int skip)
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

/* A box of an object: lo < hi and inside the domain. */
static void check_region(struct scene_loader *ld, const struct scene_slot *sl, const double *lo, const double *hi)
{
    check_box(ld, sl, lo, hi, -1);
    check_inside(ld, sl, lo, hi, -1);
}

/* An active interval t_start < t_end (inflow, rain). */
static void check_interval(struct scene_loader *ld, const struct scene_slot *sl, double t_start, double t_end)
{
    if (!ld->failed && !(t_end > t_start))
        scene_fail(ld, scene_key_pos(sl, "t_end"), "%s.t_end: must be > t_start (got %g <= %g)", sl->label, t_end,
                   t_start);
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
    if (!o->hollow && o->open_faces)
        scene_fail(ld, scene_key_pos(sl, "open"),
                   "%s.open: open faces need mode = hollow (allowed: none with mode = solid)", sl->label);
}

/* Polygons and planes: a nonzero normal, made unit. */
static void check_normal(struct scene_loader *ld, const struct scene_slot *sl)
{
    if (normalise(ld->sc->solid[sl->idx].normal))
        scene_fail(ld, scene_key_pos(sl, "normal"), "%s.normal: zero vector (allowed: a nonzero vector)", sl->label);
}

static void check_cylinder(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_solid *o = &ld->sc->solid[sl->idx];
    if (ld->sc->dim == 3 && o->p0[0] == o->p1[0] && o->p0[1] == o->p1[1] && o->p0[2] == o->p1[2])
        scene_fail(ld, scene_key_pos(sl, "p1"), "%s.p1: equal to p0 (allowed: a point distinct from p0)", sl->label);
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
    o->mesh = stl_register(&mesh);
}

static void check_street(struct scene_loader *ld, const struct scene_slot *sl)
{
    if (!need_3d(ld, sl, "streets and grates"))
        check_box(ld, sl, ld->sc->street[sl->idx].lo, ld->sc->street[sl->idx].hi, -1);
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
        scene_fail(ld, scene_key_pos(sl, "bars"), "%s.bars: set by type = %s (parallel; allowed: leave it out, "
                   "or type = custom)", sl->label, type);
        return;
    }
    const char *key[3] = {"bar_width", "bar_spacing", "bar_depth"};
    double *field[3] = {&gr->bar_width, &gr->bar_spacing, &gr->bar_depth};
    const double value[3] = {L.long_w, L.gap_y, L.long_d};
    for (int k = 0; k < 3; k++) {
        if (scene_given(sl, key[k]) && !(fabs(*field[k] - value[k]) <= 1e-9 * value[k])) {
            scene_fail(ld, scene_key_pos(sl, key[k]), "%s.%s: set by type = %s (%.6g m here; allowed: leave it "
                       "out, or type = custom)", sl->label, key[k], type, value[k]);
            return;
        }
        *field[k] = value[k];
    }
    gr->bars = 1;
    const double gap = grate_type_min_gap(&L), dx = ld->sc->dx;
    if (gap < 4 * dx * (1 - 1e-9))
        scene_fail(ld, scene_key_pos(sl, "type"), "%s.type: gaps of %.2f dx at dx = %g cm; this grate needs dx <= "
                   "%.3g cm (4 dx per gap, docs/inlets.md)", sl->label, gap / dx, 100 * dx, 100 * gap / 4);
}

/* The grate's own rules need its street: inlet_expand (inlet.c); a catalogue type's here. */
static void check_grate(struct scene_loader *ld, const struct scene_slot *sl)
{
    if (need_3d(ld, sl, "streets and grates")) return;
    struct scene_grate *gr = &ld->sc->grate[sl->idx];
    if (gr->type != GRATE_CUSTOM) check_grate_type(ld, sl, gr);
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
        scene_fail(ld, both ? scene_key_pos(sl, "spread") : sl->at, "%s.%s: %s (allowed: exactly one of flow, "
                   "spread > 0)", sl->label, both ? "spread" : "flow", both ? "both flow and spread given"
                   : "neither flow nor spread given");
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
static void check_inflow(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene *sc = ld->sc;
    const struct scene_inflow *o = &sc->inflow[sl->idx];
    int hv = scene_given(sl, "velocity"), hf = scene_given(sl, "flow_rate");
    if (hv == hf) {
        scene_fail(ld, hv ? scene_key_pos(sl, "flow_rate") : sl->at,
                   "%s.%s: %s (allowed: exactly one of velocity, flow_rate)", sl->label, hv ? "flow_rate" : "velocity",
                   hv ? "both velocity and flow_rate given" : "neither velocity nor flow_rate given");
        return;
    }
    int zero = -1, nzero = 0;
    for (int a = 0; a < sc->dim; a++)
        if (o->lo[a] == o->hi[a]) zero = a, nzero++;
    if (nzero != 1) {
        scene_fail(ld, obj_pos(sl, "hi"),
                   "%s.hi: the face must have zero extent along exactly one axis (%d axes with lo = hi; allowed: 1)",
                   sl->label, nzero);
        return;
    }
    const char *ax = scene_axis_name(o->axis);
    if (o->axis != zero) {
        scene_fail(ld, scene_key_pos(sl, "direction"), "%s.direction: axis %s is not the face normal (allowed: +%s or -%s)",
                   sl->label, ax, scene_axis_name(zero), scene_axis_name(zero));
        return;
    }
    if (sc->periodic[o->axis]) {
        scene_fail(ld, scene_key_pos(sl, "direction"),
                   "%s.direction: inflow along periodic axis %s (allowed: a non-periodic axis)", sl->label, ax);
        return;
    }
    check_box(ld, sl, o->lo, o->hi, zero);
    check_inside(ld, sl, o->lo, o->hi, -1);
    check_interval(ld, sl, o->t_start, o->t_end);
}

static void check_rain(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_rain *o = &ld->sc->rain[sl->idx];
    check_region(ld, sl, o->lo, o->hi);
    check_interval(ld, sl, o->t_start, o->t_end);
}

static void check_sink(struct scene_loader *ld, const struct scene_slot *sl)
{
    const struct scene_sink *o = &ld->sc->sink[sl->idx];
    check_region(ld, sl, o->lo, o->hi);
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
        scene_fail(ld, obj_pos(sl, "position"), "%s.position: outside the domain (%s = %g %s domain.%s %g)", sl->label,
                   scene_axis_name(a), o->position, below ? "<" : ">", below ? "lo" : "hi", below ? sc->lo[a] : sc->hi[a]);
        return;
    }
    check_box(ld, sl, o->lo, o->hi, a);
    check_inside(ld, sl, o->lo, o->hi, a);
}

typedef void (*check_fn)(struct scene_loader *ld, const struct scene_slot *sl);
static const check_fn CHECK[NSEC] = {
    [K_BOX] = check_box_object, [K_POLYGON] = check_normal, [K_PLANE] = check_normal,
    [K_CYLINDER] = check_cylinder, [K_STL] = check_stl,     [K_FLUID] = check_fluid,
    [K_INFLOW] = check_inflow,  [K_RAIN] = check_rain,      [K_SINK] = check_sink,
    [K_GAUGE] = check_gauge,    [K_STREET] = check_street,  [K_GRATE] = check_grate,
    [K_GUTTER] = check_gutter,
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
        scene_fail(ld, scene_key_pos(r, "width"), "render.width: must be even (got %d px; allowed: even 16 to 8192 px, "
                   "libx264 yuv420p needs even sizes)", sc->render_width);
    else if (sc->render_height % 2)
        scene_fail(ld, scene_key_pos(r, "height"), "render.height: must be even (got %d px; allowed: even 16 to 8192 px, "
                   "libx264 yuv420p needs even sizes)", sc->render_height);
    else if ((scene_given(r, "min") || scene_given(r, "max")) && !(sc->render_min == 0 && sc->render_max == 0) &&
             !(sc->render_max > sc->render_min))
        scene_fail(ld, scene_key_pos(r, scene_given(r, "max") ? "max" : "min"),
                   "render.max: must be > render.min (got max %g <= min %g; "
                   "allowed: max > min, or both 0 for the automatic range)", sc->render_max, sc->render_min);
}

/* [render] the custom camera: eye and target given and distinct, up not along the view. */
static void check_render_camera(struct scene_loader *ld, const struct scene_slot *r)
{
    const struct scene *sc = ld->sc;
    if (!scene_given(r, "eye") || !scene_given(r, "target")) {
        const char *k = !scene_given(r, "eye") ? "eye" : "target";
        scene_fail(ld, scene_key_pos(r, "camera"), "render.%s: missing, needed by camera = custom (allowed: 3 numbers in m)", k);
        return;
    }
    double d[3], l2 = 0, u2 = 0, c2 = 0;
    for (int a = 0; a < 3; a++) {
        d[a] = sc->cam_target[a] - sc->cam_eye[a];
        l2 += d[a] * d[a];
        u2 += sc->cam_up[a] * sc->cam_up[a];
    }
    if (!(l2 > 0)) {
        scene_fail(ld, scene_key_pos(r, "target"), "render.target: equal to render.eye (allowed: a point distinct from eye)");
        return;
    }
    if (!(u2 > 0)) {
        scene_fail(ld, scene_key_pos(r, "up"), "render.up: zero vector (allowed: a nonzero direction not parallel to target - eye)");
        return;
    }
    const double *u = sc->cam_up;
    double cx = d[1] * u[2] - d[2] * u[1], cy = d[2] * u[0] - d[0] * u[2], cz = d[0] * u[1] - d[1] * u[0];
    c2 = cx * cx + cy * cy + cz * cz;
    if (c2 < 1e-12 * l2 * u2) /* sin(angle) < 1e-6: no right-hand direction for the image */
        scene_fail(ld, scene_key_pos(r, "up"), "render.up: parallel to the view direction target - eye (allowed: a direction "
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

void scene_check_globals(struct scene_loader *ld)
{
    const struct scene *sc = ld->sc;
    const struct scene_slot *dom = &ld->scene.slot[S_DOMAIN], *par = &ld->scene.slot[S_PARTICLES],
                            *tim = &ld->scene.slot[S_TIME];
    for (int a = 0; a < sc->dim && !ld->failed; a++)
        if (!(sc->hi[a] > sc->lo[a]))
            scene_fail(ld, scene_key_pos(dom, "hi"), "domain.hi: must be > domain.lo along %s (%s = %g <= lo %g)",
                       scene_axis_name(a), scene_axis_name(a), sc->hi[a], sc->lo[a]);
    if (ld->failed) return;
    double ext = INFINITY;
    int ea = 0;
    for (int a = 0; a < sc->dim; a++)
        if (sc->hi[a] - sc->lo[a] < ext) ext = sc->hi[a] - sc->lo[a], ea = a;
    if (!(sc->dx < ext)) {
        scene_fail(ld, scene_key_pos(par, "dx"), "particles.dx: must be smaller than the smallest domain extent (got %g m; "
                   "allowed: < %g m, the extent along %s)", sc->dx, ext, scene_axis_name(ea));
        return;
    }
    if (sc->split_axis > sc->dim)
        scene_fail(ld, scene_key_pos(dom, "split_axis"), "domain.split_axis: axis %s in a %d-D scene (allowed: auto, %s)",
                   scene_axis_name(sc->split_axis - 1), sc->dim, sc->dim == 2 ? "x, y" : "x, y, z");
    if (sc->dt_min > sc->dt_max)
        scene_fail(ld, scene_key_pos(tim, "dt_min"), "time.dt_min: must be <= dt_max (got %g s > %g s)", sc->dt_min,
                   sc->dt_max);
    if (!ld->failed) check_render(ld);
}
