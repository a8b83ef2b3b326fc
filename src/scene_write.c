/* scene_write.c - a scene written out: the resolved parameters (params.ini, a loadable INI
 * file of every key in SI units) and the key reference docs/scene_reference.md, both from
 * the key table. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grate_types.h"
#include "scene_internal.h"

/* ---------------------------------------------------------------- values as text */

/* Shortest of %.15g..%.17g that reads back as exactly v (so write -> load is exact). */
static const char *fmt_num(double v, char *buf, size_t n)
{
    for (int p = 15; p <= 17; p++) {
        snprintf(buf, n, "%.*g", p, v);
        if (strtod(buf, NULL) == v) break;
    }
    return buf;
}

static void fmt_vec(char *buf, size_t n, const double *v, int dim, const char *sep)
{
    size_t l = 0;
    char t[32];
    buf[0] = '\0';
    for (int a = 0; a < dim && l < n; a++)
        l += (size_t)snprintf(buf + l, n - l, "%s%s", a ? sep : "", fmt_num(v[a], t, sizeof t));
}

/* Every formatter: the value of key k at base (struct) as INI text in SI units; si is the
 * key's SI unit name or NULL. */
typedef void (*fmt_fn)(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                       size_t n);

static void fmt_dbl(const struct scene_key *k, const char *base, int dim, const char *si, char *buf, size_t n)
{
    char t[64];
    snprintf(buf, n, "%s%s%s", fmt_num(*(const double *)(base + k->off), t, sizeof t), si ? " " : "",
             si ? si : "");
}

static void fmt_int(const struct scene_key *k, const char *base, int dim, const char *si, char *buf, size_t n)
{
    snprintf(buf, n, "%d", *(const int *)(base + k->off));
}

static void fmt_u64(const struct scene_key *k, const char *base, int dim, const char *si, char *buf, size_t n)
{
    snprintf(buf, n, "%llu", (unsigned long long)*(const uint64_t *)(base + k->off));
}

static void fmt_bool(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                     size_t n)
{
    snprintf(buf, n, "%s", *(const int *)(base + k->off) ? "on" : "off");
}

static void fmt_enum(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                     size_t n)
{
    char t[64];
    snprintf(buf, n, "%s", scene_enum_name(k->names, *(const int *)(base + k->off), t, sizeof t));
}

/* T_STR and T_PATH */
static void fmt_text(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                     size_t n)
{
    snprintf(buf, n, "%s", base + k->off);
}

static void fmt_vec_dim(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                        size_t n)
{
    char v[256];
    fmt_vec(v, sizeof v, (const double *)(base + k->off), dim, ", ");
    snprintf(buf, n, "%s%s%s", v, si ? " " : "", si ? si : "");
}

static void fmt_vec3(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                     size_t n)
{
    fmt_vec_dim(k, base, 3, si, buf, n);
}

static void fmt_enumset(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                        size_t n)
{
    const unsigned m = *(const unsigned *)(base + k->off);
    char t[64];
    size_t l = 0;
    buf[0] = '\0';
    for (int b = 0; b < 8; b++)
        if (((m >> b) & 1u) && l < n)
            l += (size_t)snprintf(buf + l, n - l, "%s%s", l ? ", " : "",
                                  scene_enum_name(k->names, b, t, sizeof t));
}

static void fmt_points(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                       size_t n)
{
    int nv = *(const int *)(base + k->off2);
    const double(*d)[3] = (const double(*)[3])(base + k->off);
    size_t l = 0;
    buf[0] = '\0';
    for (int i = 0; i < nv && l < n; i++) {
        char v[256];
        fmt_vec(v, sizeof v, d[i], dim, ",");
        l += (size_t)snprintf(buf + l, n - l, "%s%s", i ? ";" : "", v); /* no space before ';' */
    }
    if (l < n && si) snprintf(buf + l, n - l, " %s", si);
}

/* A comma list of the names of the set flags, or "none". */
static void fmt_names(const int *on, const char *const *names, int cnt, char *buf, size_t n)
{
    size_t l = 0;
    buf[0] = '\0';
    for (int b = 0; b < cnt; b++)
        if (on[b] && l < n) l += (size_t)snprintf(buf + l, n - l, "%s%s", l ? ", " : "", names[b]);
    if (!l) snprintf(buf, n, "none");
}

static void fmt_axes(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                     size_t n)
{
    static const char *const axes[3] = {"x", "y", "z"};
    fmt_names((const int *)(base + k->off), axes, 3, buf, n);
}

static void fmt_faces(const struct scene_key *k, const char *base, int dim, const char *si, char *buf,
                      size_t n)
{
    const unsigned m = *(const unsigned *)(base + k->off);
    int on[6];
    for (int b = 0; b < 6; b++) on[b] = (int)((m >> b) & 1u);
    fmt_names(on, scene_face_name, 6, buf, n);
}

static void fmt_dir(const struct scene_key *k, const char *base, int dim, const char *si, char *buf, size_t n)
{
    int ax = *(const int *)(base + k->off), sg = *(const int *)(base + k->off2);
    snprintf(buf, n, "%c%s", sg < 0 ? '-' : '+', scene_axis_name(ax));
}

/* T_BASE is not written: the resolved scene is whole. */
static const fmt_fn FMT[NTYPE] = {
    [T_DBL] = fmt_dbl,         [T_INT] = fmt_int,       [T_U64] = fmt_u64,   [T_BOOL] = fmt_bool,
    [T_ENUM] = fmt_enum,       [T_VEC] = fmt_vec_dim,   [T_AXES] = fmt_axes, [T_FACES] = fmt_faces,
    [T_DIR] = fmt_dir,         [T_POINTS] = fmt_points, [T_STR] = fmt_text,  [T_VEC3] = fmt_vec3,
    [T_ENUMSET] = fmt_enumset, [T_PATH] = fmt_text,
};

/* ---------------------------------------------------------------- params.ini */

static void write_section(FILE *f, int s, const char *label, const char *base, const struct scene *sc)
{
    int first, n;
    scene_sec_keys(s, &first, &n);
    fprintf(f, "\n[%s]\n", label);
    for (int j = 0; j < n; j++) {
        const struct scene_key *k = &scene_keys[first + j];
        if (k->type == T_BASE) continue; /* the resolved scene loads alone */
        /* the probes' interval has no effect without probes, and is listed only with them */
        if (s == S_OUTPUT && !sc->nprobe && strcmp(k->name, "probe_dt") == 0) continue;
        if (s == K_GRATE && !strcmp(k->name, "type") &&
            ((const struct scene_grate *)base)->type == GRATE_CUSTOM)
            continue; /* the default: the bar keys above are the whole grate */
        if (s == K_INFLOW && !strcmp(k->name, "from") && !((const struct scene_inflow *)base)->from[0])
            continue; /* no file: a face of its own */
        if (s == K_INFLOW && !strcmp(k->name, "pressure") &&
            ((const struct scene_inflow *)base)->pressure == INFLOW_P_TOP)
            continue; /* the default */
        if (s == K_SINK && !strcmp(k->name, "level") && !((const struct scene_sink *)base)->has_level)
            continue; /* the whole box removes */
        if (s == K_INFLOW && k->req == ONEOF && ((const struct scene_inflow *)base)->from[0]) {
            fprintf(f, "; %s: not used (from given)\n", k->name);
            continue;
        }
        if (s == K_INFLOW && k->req == ONEOF) {
            /* exactly one of velocity / flow_rate may be written */
            const struct scene_inflow *o = (const struct scene_inflow *)base;
            int use_flow = o->flow_rate != 0.0;
            if (strcmp(k->name, "flow_rate") == 0 ? !use_flow : use_flow) {
                fprintf(f, "; %s: not used (%s given)\n", k->name, use_flow ? "flow_rate" : "velocity");
                continue;
            }
        }
        char v[2048];
        FMT[k->type](k, base, sc->dim, scene_unit_si(k->unit), v, sizeof v);
        fprintf(f, "%s = %s ; %s\n", k->name, v, k->desc);
    }
}

int scene_write_resolved(const struct scene *sc, const char *path, struct err_msg *e)
{
    FILE *f = fopen(path, "w");
    if (!f) return err_set(e, "%s: cannot open for writing: %s", path, strerror(errno));
    fprintf(f, "; Resolved scene parameters of %s, every key with its SI unit (inletsph).\n", sc->file);
    for (int s = 0; s < NGLOBAL; s++) write_section(f, s, scene_sec_name[s], (const char *)sc, sc);
    char label[SCENE_NAME_LEN + 16];
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *o = &sc->solid[i];
        if (o->generated) continue; /* made again from [street]/[grate] on load */
        int s = o->kind == SOLID_BOX       ? K_BOX
                : o->kind == SOLID_POLYGON ? K_POLYGON
                : o->kind == SOLID_PLANE   ? K_PLANE
                : o->kind == SOLID_MESH    ? K_STL
                                           : K_CYLINDER;
        snprintf(label, sizeof label, "%s.%s", scene_sec_name[s], o->name);
        write_section(f, s, label, (const char *)o, sc);
    }
#define WRITE_OBJS(arr, cnt, s)                                                       \
    for (int i = 0; i < sc->cnt; i++) {                                               \
        if (s == K_SINK && sc->sink[i].generated) continue;                           \
        if (s == K_GAUGE && sc->gauge[i].generated) continue;                         \
        if (s == K_INFLOW && sc->inflow[i].gutter) continue; /* made by a [gutter] */ \
        if (s == K_FLUID && sc->fluid[i].generated) continue;                         \
        snprintf(label, sizeof label, "%s.%s", scene_sec_name[s], sc->arr[i].name);   \
        write_section(f, s, label, (const char *)&sc->arr[i], sc);                    \
    }
    WRITE_OBJS(fluid, nfluid, K_FLUID)
    WRITE_OBJS(inflow, ninflow, K_INFLOW)
    WRITE_OBJS(rain, nrain, K_RAIN)
    WRITE_OBJS(sink, nsink, K_SINK)
    WRITE_OBJS(gauge, ngauge, K_GAUGE)
    WRITE_OBJS(street, nstreet, K_STREET)
    WRITE_OBJS(grate, ngrate, K_GRATE)
    WRITE_OBJS(gutter, ngutter, K_GUTTER)
    WRITE_OBJS(probe, nprobe, K_PROBE)
    WRITE_OBJS(interface, ninterface, K_INTERFACE)
#undef WRITE_OBJS
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) return err_set(e, "%s: cannot write: %s", path, strerror(errno ? errno : EIO));
    return ISPH_OK;
}

/* ---------------------------------------------------------------- docs/scene_reference.md */

/* The reference's text before the tables: an example, the syntax, the checks, the limits. */
static void write_reference_intro(FILE *f)
{
    fprintf(
        f,
        "# Scene file reference\n\n"
        "Generated from the key table in `src/scene_keys.c` (`scene_write_reference`); a unit test\n"
        "checks that this file matches it. Scene files are INI files read with libinih.\n\n"
        "## Example\n\n"
        "```ini\n"
        "; 2-D dam break: a water column collapses in an open tank.\n"
        "[scene]\n"
        "dim = 2\n"
        "[domain]\n"
        "lo = 0, 0\n"
        "hi = 60, 30 cm          ; one unit after the last component applies to all\n"
        "[particles]\n"
        "dx = 4 mm\n"
        "[box.tank]\n"
        "lo = 0, 0\n"
        "hi = 0.6, 0.3\n"
        "mode = hollow\n"
        "open = +y\n"
        "[fluid.column]\n"
        "lo = 0, 0\n"
        "hi = 0.1, 0.2\n"
        "[inflow.gutter]\n"
        "lo = 0.5, 0.25\n"
        "hi = 0.5, 0.28          ; zero extent along x: the face\n"
        "direction = -x\n"
        "flow_rate = 20 l/min    ; 2-D: per metre of width\n"
        "[sink.inlet]\n"
        "lo = 0.3, 0\n"
        "hi = 0.35, 0.01\n"
        "[probe.back]            ; probes.csv: level_back (m) every output.probe_dt\n"
        "kind = level\n"
        "point = 0, 0            ; on the floor at the back wall: the column's height\n"
        "[time]\n"
        "t_end = 250 ms\n"
        "```\n\n"
        "## Syntax\n\n"
        "- `[section]` for the global sections, `[kind.NAME]` for objects (NAME: letters, digits,\n"
        "  `_`, `-`). Each distinct NAME is one object, in file order; repeating a header continues\n"
        "  the same object. A key may be given once per section.\n"
        "- `;` starts a comment: at the start of a line, or after whitespace inside a line.\n"
        "  Lines starting with `#` are comments too.\n"
        "- Numbers may carry a unit after a space (`dx = 1 cm`); without one the key's default\n"
        "  unit (first in the unit column) applies. Values are stored in SI units.\n"
        "- Vectors have `dim` comma-separated numbers; in 2-D the third component is 0.\n"
        "- Bools: on, off, yes, no, true, false, 1, 0. Enum names and bools ignore case.\n"
        "- Polygon vertices: points separated by `;` with no space before the `;`\n"
        "  (a `;` after a space starts a comment), e.g. `vertices = 0,0;1,0;1,0.5`.\n"
        "- Overrides on the command line: `-P section.key=value` or `-P kind.NAME.key=value`,\n"
        "  applied after the file with the same checks; errors are reported as `-P:N:`.\n"
        "- Errors read `FILE:LINE: section.key: what is wrong (what is allowed)`.\n"
        "- `[scene] base = OTHER.ini` builds the scene on another scene file (a relative path is\n"
        "  read from the folder of the file that names it). The base is read first; then the\n"
        "  file's own keys replace the base's (same section or object, same key), its objects\n"
        "  are added after the base's (an object of the same kind and name as one of the base\n"
        "  changes only the keys it gives), and `-P` overrides apply last. A base may have its\n"
        "  own base; a cycle is an error at the `base` key that closes it. Errors in a base name\n"
        "  the base file and its lines. `scene.name` is not taken from a base: the scene is named\n"
        "  by its own `name` key or its own file. The resolved `params.ini` holds the merged\n"
        "  scene, without `base`, and loads alone.\n\n"
        "Checks after parsing: lo < hi on every axis of every box (except the inflow face axis);\n"
        "fluid blocks, rain regions, sinks, inflow faces, gauge planes and probe points inside the domain\n"
        "(tolerance 1e-9 m); at least one fluid, inflow or rain object; dx smaller than the\n"
        "smallest domain extent; no inflow along a periodic axis; dt_min <= dt_max;\n"
        "t_end > t_start for inflows and rain; open faces only on hollow boxes; a sink's level within\n"
        "its box; inflow.pressure = follow not with inflow.from.\n\n"
        "Limits: %d objects of each kind (solids: box, polygon, plane, cylinder and stl together),\n"
        "%d polygon vertices, %d streets, %d grates and %d gutters.\n\n"
        "Streets and grates are built from the other objects when the scene is loaded\n"
        "(`src/inlet.c`): the pavement slab, curb, frame, bars, strips and plates become boxes,\n"
        "the tapered entrance a closed mesh, the drop shaft four walls and a floor (one-sided\n"
        "polygons facing in) with a sink on its floor (no floor and no sink with `shaft_outlet =\n"
        "open`), and every grate gets gauges `NAME_captured` (grate plane),\n"
        "`NAME_front`, `NAME_back` (the halves of the opening, away from and next to the curb)\n"
        "and `NAME_carryover` (the plane x = downstream edge of the opening). The street is flat\n"
        "in its own frame and gravity is tilted by SL and Sx. `--check` prints each grate's bar\n"
        "count, gaps, open area and open-area ratio, and blockage. The slab's and the curb's\n"
        "bottom faces are not sampled into boundary points when no water can reach them (every\n"
        "shaft closed, no fluid block, inflow face or rain box below the slab, z not periodic;\n"
        "`--check` says which): at dx = 4 cm they were 46 %% of the street's points.\n\n"
        "A grate's `type` other than `custom` builds a standard grate's bars from the catalogue\n"
        "(`src/grate_types.c`; docs/inlets.md lists each dimension and its source): bars, bar_width,\n"
        "bar_spacing and bar_depth are then the type's, and a scene whose dx leaves its gaps\n"
        "under 4 dx is refused. A `[gutter.NAME]` becomes an inflow whose face is HEC-22's\n"
        "triangular gutter section between the street's curb face and its pavement (`src/gutter.c`),\n"
        "and with `fill` the fluid blocks of the same section downstream of it; `--check` prints its\n"
        "Q, T, d, A, V and Froude number.\n",
        SCENE_MAX_OBJ, SCENE_MAX_POLY, SCENE_MAX_INLET, SCENE_MAX_INLET, SCENE_MAX_INLET);
}

/* One table per section kind: key, type, unit, default, range, meaning. */
static void write_reference_tables(FILE *f)
{
    for (int s = 0; s < NSEC; s++) {
        int first, n;
        scene_sec_keys(s, &first, &n);
        fprintf(f, "\n## [%s%s]: %s\n\n", scene_sec_name[s], s >= NGLOBAL ? ".NAME" : "", scene_sec_desc[s]);
        fprintf(f, "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n");
        for (int j = 0; j < n; j++) {
            const struct scene_key *k = &scene_keys[first + j];
            char unit[96], def[96], range[160], type[160];
            if (k->unit)
                scene_unit_list(k->unit, unit, sizeof unit);
            else
                snprintf(unit, sizeof unit, "-");
            if (k->req == REQ)
                snprintf(def, sizeof def, "REQUIRED");
            else if (k->req == REQ3D)
                snprintf(def, sizeof def, "REQUIRED in 3-D");
            else if (k->req == ONEOF)
                snprintf(def, sizeof def, "velocity, flow_rate or from REQUIRED");
            else if (!k->def)
                snprintf(def, sizeof def, "see meaning");
            else
                snprintf(def, sizeof def, "%s", k->def);
            if (k->type == T_ENUM) {
                char l[96];
                scene_enum_list(k->names, l, sizeof l);
                snprintf(type, sizeof type, "enum: %s", l);
            } else
                snprintf(type, sizeof type, "%s", scene_type_name[k->type]);
            if (k->rf)
                scene_range_text(k, range, sizeof range);
            else
                snprintf(range, sizeof range, "-");
            fprintf(f, "| %s | %s | %s | %s | %s | %s |\n", k->name, type, unit, def, range, k->desc);
        }
    }
}

/* Reference document (docs/scene_reference.md) generated from the key table, so that the
 * two cannot disagree; a unit test compares it with the file in the repository. */
int scene_write_reference(const char *path, struct err_msg *e)
{
    FILE *f = fopen(path, "w");
    if (!f) return err_set(e, "%s: cannot open for writing: %s", path, strerror(errno));
    write_reference_intro(f);
    write_reference_tables(f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) return err_set(e, "%s: cannot write", path);
    return ISPH_OK;
}
