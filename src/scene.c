/* scene.c - scene loader: a scene file and its bases, -P overrides, conversion, public API.
 *
 * Loading a scene, in order:
 *   1. the file's text is parsed into a layer: its sections and objects as raw text, with
 *      the file and line of every header and value (scene_parse.c);
 *   2. if its [scene] names a base, the base is loaded the same way first (with its own
 *      base before it), each file's errors naming that file and its lines;
 *   3. the layers are merged, bases first: a value replaces the same key of the same section
 *      or object, an object new to the scene is added after the ones before it;
 *   4. the -P overrides replace values of the merged scene;
 *   5. dim is converted first (vectors need it), then every value, then the checks across
 *      keys run (scene_check.c) and streets and grates are built (inlet.c).
 * A scene's name is its own: scene.name is not taken from a base, so a scene built on a
 * base without a name of its own is named after its file. */
#define _XOPEN_SOURCE 700 /* realpath */
#include "scene.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "inlet.h"
#include "scene_internal.h"

/* ---------------------------------------------------------------- errors and files */

void scene_loc(const struct scene_loader *ld, struct scene_pos at, char *buf, size_t n)
{
    if (at.line > 0)
        snprintf(buf, n, "%s:%d", ld->file[at.file], at.line);
    else if (at.line < 0)
        snprintf(buf, n, "-P:%d", -at.line);
    else
        snprintf(buf, n, "%s", ld->file[at.file]);
}

void scene_fail(struct scene_loader *ld, struct scene_pos at, const char *fmt, ...)
{
    int earlier = ld->phase1 && at.line > 0 && at.file == ld->errat.file && at.line < ld->errat.line;
    if (ld->failed && !earlier) return;
    char l[ERR_MSG_LEN], m[ERR_MSG_LEN];
    scene_loc(ld, at, l, sizeof l);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    err_set(ld->e, "%s: %s", l, m);
    ld->failed = 1;
    ld->errat = at;
}

void scene_path_beside(const char *file, const char *path, char *out, size_t n)
{
    const char *slash = strrchr(file, '/');
    if (path[0] == '/' || !slash)
        snprintf(out, n, "%s", path);
    else
        snprintf(out, n, "%.*s/%s", (int)(slash - file), file, path);
}

/* A scene file larger than this is refused before it is read: the largest scene of the
 * project is 8 kB, and a file that never ends (/dev/zero, a pipe) must not fill memory. */
#define SCENE_MAX_BYTES (16u << 20)

/* Line of byte `at` of text (1 = first). */
static int line_of(const char *text, size_t at)
{
    int line = 1;
    for (size_t i = 0; i < at; i++) line += text[i] == '\n';
    return line;
}

/* The whole of file `path` in *text (NUL-terminated); ISPH_ERR with "PATH: cannot ..." or
 * "PATH:LINE: ..." in e. Refused: what is not a regular file (a directory, a device such as
 * /dev/zero, a pipe), a file over SCENE_MAX_BYTES, and a NUL byte, which would end the text
 * for the parser and silently drop the rest of the file. */
static int read_text(const char *path, char **text, struct err_msg *e)
{
    FILE *f = fopen(path, "rb");
    if (!f) return err_set(e, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(f);
        return err_set(e, "%s: not a regular file (allowed: a scene file)", path);
    }
    if ((uintmax_t)st.st_size > SCENE_MAX_BYTES) {
        fclose(f);
        return err_set(e, "%s: %jd bytes (allowed: a scene file of at most %u MiB)", path,
                       (intmax_t)st.st_size, SCENE_MAX_BYTES >> 20);
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    int rerr = 0;
    while (buf && n <= SCENE_MAX_BYTES) {
        errno = 0;
        size_t r = fread(buf + n, 1, cap - n - 1, f);
        n += r;
        if (ferror(f)) rerr = errno ? errno : EIO;
        if (n + 1 < cap || rerr) break;
        char *nb = realloc(buf, cap * 2);
        if (!nb) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    fclose(f);
    if (!buf) return err_set(e, "%s: out of memory", path);
    const char *nul = memchr(buf, '\0', n);
    if (rerr || n > SCENE_MAX_BYTES || nul) {
        if (rerr)
            err_set(e, "%s: cannot read: %s", path, strerror(rerr));
        else if (nul)
            err_set(e, "%s:%d: a NUL byte (allowed: a text file without NUL bytes)", path,
                    line_of(buf, (size_t)(nul - buf)));
        else /* the file grew past the limit while it was read */
            err_set(e, "%s: more than %u MiB (allowed: a scene file of at most %u MiB)", path,
                    SCENE_MAX_BYTES >> 20, SCENE_MAX_BYTES >> 20);
        free(buf);
        return ISPH_ERR;
    }
    buf[n] = '\0';
    *text = buf;
    return ISPH_OK;
}

/* Add `name` to the loader's files (its identity: the real path where there is one). */
static int add_file(struct scene_loader *ld, const char *name)
{
    char real[4096];
    char *nm = strdup(name), *id = strdup(realpath(name, real) ? real : name);
    if (!nm || !id) {
        free(nm);
        free(id);
        return -1;
    }
    ld->file[ld->nfile] = nm;
    ld->id[ld->nfile] = id;
    return ld->nfile++;
}

/* ---------------------------------------------------------------- objects of struct scene */

static int *object_count(struct scene *sc, int kind)
{
    switch (kind) {
    case K_FLUID:
        return &sc->nfluid;
    case K_INFLOW:
        return &sc->ninflow;
    case K_RAIN:
        return &sc->nrain;
    case K_SINK:
        return &sc->nsink;
    case K_GAUGE:
        return &sc->ngauge;
    case K_STREET:
        return &sc->nstreet;
    case K_GRATE:
        return &sc->ngrate;
    case K_GUTTER:
        return &sc->ngutter;
    case K_PROBE:
        return &sc->nprobe;
    case K_INTERFACE:
        return &sc->ninterface;
    default:
        return &sc->nsolid; /* box, polygon, plane, cylinder, stl */
    }
}

/* Object idx of kind `kind`: its struct (the base of its keys' offsets), its name and line. */
struct object_ref {
    char *base;
    char *name; /* SCENE_NAME_LEN bytes */
    int *line;
};
#define OBJECT_REF(arr) ((struct object_ref){(char *)&sc->arr[idx], sc->arr[idx].name, &sc->arr[idx].line})
static struct object_ref object_at(struct scene *sc, int kind, int idx)
{
    switch (kind) {
    case K_FLUID:
        return OBJECT_REF(fluid);
    case K_INFLOW:
        return OBJECT_REF(inflow);
    case K_RAIN:
        return OBJECT_REF(rain);
    case K_SINK:
        return OBJECT_REF(sink);
    case K_GAUGE:
        return OBJECT_REF(gauge);
    case K_STREET:
        return OBJECT_REF(street);
    case K_GRATE:
        return OBJECT_REF(grate);
    case K_GUTTER:
        return OBJECT_REF(gutter);
    case K_PROBE:
        return OBJECT_REF(probe);
    case K_INTERFACE:
        return OBJECT_REF(interface);
    default:
        return OBJECT_REF(solid);
    }
}
#undef OBJECT_REF

static int solid_kind(int kind)
{
    switch (kind) {
    case K_BOX:
        return SOLID_BOX;
    case K_POLYGON:
        return SOLID_POLYGON;
    case K_PLANE:
        return SOLID_PLANE;
    case K_STL:
        return SOLID_MESH;
    default:
        return SOLID_CYLINDER;
    }
}

/* Apply the table defaults of section kind s to base (vectors "0" = zero vector). */
static void apply_defaults(int s, char *base)
{
    int f, n;
    scene_sec_keys(s, &f, &n);
    for (int j = 0; j < n; j++) {
        const struct scene_key *k = &scene_keys[f + j];
        if (!k->def) continue;
        if (k->type == T_VEC || k->type == T_VEC3) {
            memset(base + k->off, 0, 3 * sizeof(double));
            continue;
        }
        char why[WHY_LEN];
        if (scene_parse_value(k, k->def, 3, 0, base, why, sizeof why))
            err_fatal("scene key table: bad default for %s.%s: %s", scene_sec_name[s], k->name, why);
    }
}

/* A new object of the scene for slot `from` (header "kind.NAME"), with its defaults: the
 * merged scene's slot index, or -1. */
static int new_object(struct scene_loader *ld, const struct scene_slot *from)
{
    struct scene *sc = ld->sc;
    int *cnt = object_count(sc, from->kind);
    if (scene_check_count(ld, from->at, from->label, from->kind, *cnt)) return -1;
    struct scene_slot *sl = scene_layer_add(&ld->scene);
    if (!sl) {
        scene_fail(ld, from->at, "%s: out of memory", from->label);
        return -1;
    }
    sl->kind = from->kind;
    sl->idx = (*cnt)++;
    sl->at = from->at;
    snprintf(sl->label, sizeof sl->label, "%s", from->label);
    struct object_ref o = object_at(sc, sl->kind, sl->idx);
    if (scene_is_solid(sl->kind)) {
        sc->solid[sl->idx].repeat = 1; /* planes have no repeat key: one copy */
        sc->solid[sl->idx].mesh = -1;
    }
    apply_defaults(sl->kind, o.base);
    snprintf(o.name, SCENE_NAME_LEN, "%s", strchr(from->label, '.') + 1);
    *o.line = from->at.line;
    if (scene_is_solid(sl->kind)) sc->solid[sl->idx].kind = solid_kind(sl->kind);
    return ld->scene.nslot - 1;
}

/* ---------------------------------------------------------------- merging layers */

/* Whether the value of key j of section kind s in a layer enters the scene: base is read by
 * the loader, and a scene's name is its own (not a base's). */
static int merged_key(int s, int j, int own)
{
    int f, n;
    scene_sec_keys(s, &f, &n);
    const struct scene_key *k = &scene_keys[f + j];
    if (k->type == T_BASE) return 0;
    return own || s != S_SCENE || strcmp(k->name, "name") != 0;
}

/* Merge layer ly into the scene: its values replace the scene's, its new objects are added.
 * `own`: the layer of the scene file itself (file 0). */
static void merge_layer(struct scene_loader *ld, struct scene_layer *ly, int own)
{
    for (int i = 0; i < ly->nslot && !ld->failed; i++) {
        struct scene_slot *from = &ly->slot[i];
        int t = scene_layer_find(&ld->scene, from->label);
        if (t < 0 && (t = new_object(ld, from)) < 0) return;
        struct scene_slot *to = &ld->scene.slot[t];
        if (!to->at.line && from->at.line) to->at = from->at; /* a global section's first header */
        if (own) to->own_line = from->at.line;
        for (int j = 0; j < MAXK; j++) {
            if (!from->val[j] || !merged_key(from->kind, j, own)) continue;
            free(to->val[j]);
            to->val[j] = from->val[j];
            to->vat[j] = from->vat[j];
            from->val[j] = NULL;
        }
    }
}

/* The objects' line fields are lines of the scene file (inlet.c and geometry.c report with
 * sc->file): an object only a base has gets the line of the file's base key. */
static void set_object_lines(struct scene_loader *ld, int base_line)
{
    for (int i = NGLOBAL; i < ld->scene.nslot; i++) {
        const struct scene_slot *sl = &ld->scene.slot[i];
        *object_at(ld->sc, sl->kind, sl->idx).line = sl->own_line ? sl->own_line : base_line;
    }
}

/* ---------------------------------------------------------------- files and their bases */

static void load_file(struct scene_loader *ld, int file, const char *text);

/* "a.ini -> b.ini -> a.ini": the chain from file `from` on, closed by `path`. */
static void chain_text(const struct scene_loader *ld, int from, const char *path, char *buf, size_t n)
{
    size_t l = 0;
    buf[0] = '\0';
    for (int i = from; i < ld->nfile && l < n; i++)
        l += (size_t)snprintf(buf + l, n - l, "%s -> ", ld->file[i]);
    if (l < n) snprintf(buf + l, n - l, "%s", path);
}

/* If layer ly (of file `file`) names a base, load it and its own bases into the scene.
 * Returns the line of the base key, 0 if there is none. */
static int load_base(struct scene_loader *ld, const struct scene_layer *ly, int file)
{
    int f, n, j = scene_find_key(S_SCENE, "base");
    scene_sec_keys(S_SCENE, &f, &n);
    const struct scene_slot *ss = &ly->slot[S_SCENE];
    if (!ss->val[j]) return 0;
    const struct scene_pos at = ss->vat[j];
    char rel[SCENE_PATH_LEN], path[2 * SCENE_PATH_LEN + 600], why[WHY_LEN];
    if (scene_parse_value(&scene_keys[f + j], ss->val[j], 3, 1, rel, why, sizeof why)) {
        scene_fail(ld, at, "scene.base: %s", why);
        return 0;
    }
    scene_path_beside(ld->file[file], rel, path, sizeof path);
    struct err_msg e2 = {{0}};
    char *text = NULL, real[4096];
    if (read_text(path, &text, &e2) != ISPH_OK) {
        scene_fail(ld, at,
                   "scene.base: %s (allowed: a scene file; a relative path is read from the folder of the "
                   "file that names it)",
                   e2.text);
        return 0;
    }
    const char *id = realpath(path, real) ? real : path;
    for (int i = 0; i < ld->nfile; i++)
        if (strcmp(ld->id[i], id) == 0) {
            char chain[4 * ERR_MSG_LEN];
            chain_text(ld, i, path, chain, sizeof chain);
            scene_fail(ld, at, "scene.base: a cycle of bases: %s (allowed: a chain of bases that ends)",
                       chain);
            free(text);
            return 0;
        }
    int nf = ld->nfile < SCENE_MAX_FILES ? add_file(ld, path) : -1;
    if (nf < 0)
        scene_fail(ld, at, "scene.base: %s (allowed: at most %d files in a chain of bases)",
                   ld->nfile < SCENE_MAX_FILES ? "out of memory" : "too many bases", SCENE_MAX_FILES);
    else
        load_file(ld, nf, text);
    free(text);
    return at.line;
}

/* Load file `file` (its text): its bases first, then its own layer, merged into the scene. */
static void load_file(struct scene_loader *ld, int file, const char *text)
{
    struct scene_layer ly;
    if (scene_layer_init(&ly, file)) {
        scene_fail(ld, (struct scene_pos){file, 0}, "out of memory");
        return;
    }
    ld->phase1 = 1; /* the error with the smallest line of the file */
    scene_parse_text(ld, &ly, file, text);
    ld->phase1 = 0;
    int base_line = ld->failed ? 0 : load_base(ld, &ly, file);
    if (!ld->failed) merge_layer(ld, &ly, file == 0);
    if (!ld->failed && file == 0 && base_line) set_object_lines(ld, base_line);
    scene_layer_free(&ly);
}

/* ---------------------------------------------------------------- overrides */

/* Apply "section.key=value" / "kind.NAME.key=value" overrides. */
static void apply_overrides(struct scene_loader *ld, const char *const *ov, int nov)
{
    for (int i = 0; i < nov && !ld->failed; i++) {
        const struct scene_pos at = {0, -(i + 1)};
        char *buf = strdup(ov[i] ? ov[i] : "");
        if (!buf) {
            scene_fail(ld, at, "out of memory");
            return;
        }
        char *eq = strchr(buf, '=');
        char *lhs = buf, *val = NULL;
        if (eq) *eq = '\0', val = scene_trim(eq + 1);
        lhs = scene_trim(lhs);
        char *dot = strrchr(lhs, '.');
        if (!eq || !dot) {
            scene_fail(ld, at, "%s: bad override (allowed: section.key=value or kind.NAME.key=value)", lhs);
            free(buf);
            return;
        }
        *dot = '\0';
        const char *key = dot + 1;
        int si = scene_layer_find(&ld->scene, lhs);
        if (si < 0)
            scene_fail(ld, at,
                       "%s.%s: unknown section or object '%s' (allowed: a global section or an object "
                       "of the scene file)",
                       lhs, key, lhs);
        else if (si == S_SCENE && strcmp(key, "base") == 0)
            scene_fail(ld, at,
                       "scene.base: not an override (allowed: base in a scene file; -P applies to the "
                       "merged scene)");
        else
            scene_store_value(ld, &ld->scene.slot[si], key, val, at, 1);
        free(buf);
    }
}

/* ---------------------------------------------------------------- conversion */

/* What a "missing required key" message adds for a global section the scene never opens
 * (the message then names the file without a line). */
static const char *no_header(const struct scene_slot *sl)
{
    static char buf[SCENE_NAME_LEN + 48];
    if (sl->kind >= NGLOBAL || sl->at.line) return "";
    snprintf(buf, sizeof buf, ": the scene has no [%s] section", sl->label);
    return buf;
}

/* Convert every given value of slot sl; report missing required keys. */
static void convert_slot(struct scene_loader *ld, const struct scene_slot *sl, char *base)
{
    const int dim = ld->sc->dim;
    int f, n;
    scene_sec_keys(sl->kind, &f, &n);
    for (int j = 0; j < n && !ld->failed; j++) {
        const struct scene_key *k = &scene_keys[f + j];
        if (!sl->val[j]) {
            if (k->req == REQ || (k->req == REQ3D && dim == 3)) {
                char ex[160] = "";
                if (k->type == T_VEC || k->type == T_POINTS)
                    snprintf(ex, sizeof ex, "%d numbers%s%s", dim, k->unit ? " in " : "",
                             k->unit ? scene_units[k->unit][0].name : "");
                else if (k->type == T_ENUM)
                    scene_enum_list(k->names, ex, sizeof ex);
                else if (k->type == T_DIR)
                    snprintf(ex, sizeof ex, "+x, -x, +y, -y, +z, -z");
                else
                    scene_range_text(k, ex, sizeof ex);
                scene_fail(ld, sl->at, "%s.%s: missing required key%s (allowed: %s)", sl->label, k->name,
                           no_header(sl), ex);
            }
            continue;
        }
        char why[WHY_LEN];
        if (scene_parse_value(k, sl->val[j], dim, 1, base, why, sizeof why))
            scene_fail(ld, sl->vat[j], "%s.%s: %s", sl->label, k->name, why);
    }
}

/* dim first (vectors need it), then every section and object. */
static void convert_all(struct scene_loader *ld)
{
    struct scene *sc = ld->sc;
    const struct scene_slot *ss = &ld->scene.slot[S_SCENE];
    int f, n, j = scene_find_key(S_SCENE, "dim");
    scene_sec_keys(S_SCENE, &f, &n);
    char why[WHY_LEN];
    if (!ss->val[j])
        scene_fail(ld, ss->at, "scene.dim: missing required key%s (allowed: 2, 3)", no_header(ss));
    else if (scene_parse_value(&scene_keys[f + j], ss->val[j], 3, 1, (char *)sc, why, sizeof why))
        scene_fail(ld, ss->vat[j], "scene.dim: %s", why);
    for (int s = 0; s < NGLOBAL && !ld->failed; s++) convert_slot(ld, &ld->scene.slot[s], (char *)sc);
    for (int i = NGLOBAL; i < ld->scene.nslot && !ld->failed; i++) {
        const struct scene_slot *sl = &ld->scene.slot[i];
        convert_slot(ld, sl, object_at(sc, sl->kind, sl->idx).base);
    }
}

/* Defaults that depend on dim or on the file: gravity down the vertical axis, the name. */
static void computed_defaults(struct scene_loader *ld)
{
    struct scene *sc = ld->sc;
    if (!scene_given(&ld->scene.slot[S_PHYSICS], "gravity")) {
        sc->gravity[0] = sc->gravity[1] = sc->gravity[2] = 0.0;
        sc->gravity[sc->dim - 1] = -9.81;
    }
    if (!scene_given(&ld->scene.slot[S_SCENE], "name")) {
        const char *b = strrchr(sc->file, '/');
        b = b ? b + 1 : sc->file;
        size_t n = strlen(b);
        if (n > 4 && strcmp(b + n - 4, ".ini") == 0) n -= 4;
        if (n >= SCENE_NAME_LEN) n = SCENE_NAME_LEN - 1;
        memset(sc->name, 0, sizeof sc->name);
        for (size_t i = 0; i < n; i++)
            sc->name[i] = (isspace((unsigned char)b[i]) || b[i] == ';') ? '_' : b[i];
        if (!n) snprintf(sc->name, sizeof sc->name, "scene");
    }
}

/* ---------------------------------------------------------------- loading */

static void loader_free(struct scene_loader *ld)
{
    scene_layer_free(&ld->scene);
    for (int i = 0; i < ld->nfile; i++) {
        free(ld->file[i]);
        free(ld->id[i]);
    }
}

/* Core of scene_load / scene_load_string. */
static int load_text(struct scene *sc, const char *fname, const char *text, const char *const *ov, int nov,
                     struct err_msg *e)
{
    scene_defaults(sc);
    snprintf(sc->file, sizeof sc->file, "%s", fname ? fname : "(string)");
    sc->dim = 0; /* required: set by the file */
    struct scene_loader ld = {.sc = sc, .e = e};
    if (scene_layer_init(&ld.scene, 0) || add_file(&ld, sc->file) < 0) {
        loader_free(&ld);
        return err_set(e, "%s: out of memory", sc->file);
    }
    load_file(&ld, 0, text);
    if (!ld.failed) apply_overrides(&ld, ov, nov);
    if (!ld.failed) convert_all(&ld);
    if (!ld.failed) {
        computed_defaults(&ld);
        scene_check_globals(&ld);
    }
    if (!ld.failed) scene_check_objects(&ld);
    /* the inlet building blocks become boxes, a mesh, sinks and gauges (inlet.c) */
    if (!ld.failed && (sc->nstreet || sc->ngrate) &&
        inlet_expand(sc, scene_given(&ld.scene.slot[S_PHYSICS], "gravity"), e) != ISPH_OK)
        ld.failed = 1;
    if (!ld.failed && sc->nfluid + sc->ninflow + sc->nrain == 0)
        scene_fail(
            &ld, (struct scene_pos){0, 0},
            "no fluid: the scene needs at least one [fluid.NAME], [inflow.NAME] or [rain.NAME] section");
    if (!ld.failed) scene_check_estimate(&ld);
    loader_free(&ld);
    return ld.failed ? ISPH_ERR : ISPH_OK;
}

/* ---------------------------------------------------------------- public API */

void scene_defaults(struct scene *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->dim = 2;
    for (int s = 0; s < NGLOBAL; s++) apply_defaults(s, (char *)sc);
    snprintf(sc->name, sizeof sc->name, "scene");
    sc->gravity[1] = -9.81; /* 2-D default; 3-D scenes get it on z after dim is known */
}

int scene_load_string(struct scene *sc, const char *name, const char *text, const char *const *overrides,
                      int noverride, struct err_msg *e)
{
    return load_text(sc, name, text, overrides, noverride, e);
}

int scene_load(struct scene *sc, const char *path, const char *const *overrides, int noverride,
               struct err_msg *e)
{
    char *text = NULL;
    if (read_text(path, &text, e) != ISPH_OK) {
        scene_defaults(sc);
        return ISPH_ERR;
    }
    int rc = load_text(sc, path, text, overrides, noverride, e);
    free(text);
    return rc;
}

double scene_h(const struct scene *sc) { return sc->h_factor * sc->dx; }

int scene_vertical_axis(const struct scene *sc) { return sc->dim - 1; }

double scene_bp_spacing(const struct scene *sc)
{
    return sc->bp_spacing > 0.0 ? sc->bp_spacing : 0.5 * sc->dx;
}
