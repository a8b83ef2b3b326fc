/* scene_value.c - scene values: the text of one key converted into its field, in SI units.
 *
 * One parser per value type (enum ktype), chosen by the key's type. Each gets the trimmed
 * text and writes the field at base + k->off, or says in `why` what is wrong and what is
 * allowed. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_internal.h"

char *scene_trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
    return s;
}

/* ---------------------------------------------------------------- numbers */

/* A number with an optional unit suffix after whitespace. On success *num is the bare
 * number, *f the SI factor of its unit (default unit if none) and *has_unit set. */
static int parse_scalar(const char *txt, int u, double *num, double *f, int *has_unit, char *why, size_t wn)
{
    char ul[128];
    scene_unit_list(u, ul, sizeof ul);
    while (isspace((unsigned char)*txt)) txt++;
    if (!*txt) {
        snprintf(why, wn, "empty value (allowed: a number%s%s)", u ? " with optional unit: " : "",
                 u ? ul : "");
        return -1;
    }
    char *end;
    errno = 0;
    double v = strtod(txt, &end);
    if (end == txt || (*end && !isspace((unsigned char)*end))) {
        snprintf(why, wn, "not a number '%s' (allowed: a number%s%s)", txt,
                 u ? ", optionally followed by a space and a unit: " : "", u ? ul : "");
        return -1;
    }
    if (!isfinite(v)) {
        snprintf(why, wn, "not a finite number '%s' (allowed: a finite number)", txt);
        return -1;
    }
    while (isspace((unsigned char)*end)) end++;
    *num = v;
    *has_unit = 0;
    *f = u ? scene_units[u][0].f : 1.0;
    if (*end) {
        char us[64];
        snprintf(us, sizeof us, "%s", end);
        char *t = scene_trim(us);
        int ok = 0;
        for (int i = 0; u && scene_units[u][i].name; i++)
            if (strcmp(scene_units[u][i].name, t) == 0) {
                *f = scene_units[u][i].f;
                ok = 1;
            }
        if (!ok) {
            snprintf(why, wn, "wrong unit '%s' (allowed: %s)", t, ul);
            return -1;
        }
        *has_unit = 1;
    }
    return 0;
}

/* Check v (in the default unit) against the key's range. */
static int check_range(const struct scene_key *k, double v, const char *txt, char *why, size_t wn)
{
    const char *bad = NULL;
    double b = 0;
    if ((k->rf & GE) && !(v >= k->rlo)) bad = ">=", b = k->rlo;
    if ((k->rf & GT) && !(v > k->rlo)) bad = ">", b = k->rlo;
    if ((k->rf & LE) && !(v <= k->rhi)) bad = "<=", b = k->rhi;
    if ((k->rf & LT) && !(v < k->rhi)) bad = "<", b = k->rhi;
    if (!bad) return 0;
    char rt[160];
    scene_range_text(k, rt, sizeof rt);
    snprintf(why, wn, "must be %s %g (got %s; allowed: %s)", bad, b, txt, rt);
    return -1;
}

/* Check the n components v[i] * f (SI) of a vector against the key's range, each in the
 * default unit; `what` prefixes the component's name in the message ("point 2: "). */
static int check_components(const struct scene_key *k, const double *v, int n, double f, const char *what,
                            char *why, size_t wn)
{
    const double du = k->unit ? scene_units[k->unit][0].f : 1.0;
    for (int i = 0; i < n; i++) {
        char txt[96];
        snprintf(txt, sizeof txt, "%s%s = %g", what, scene_axis_name(i), v[i] * f / du);
        if (check_range(k, v[i] * f / du, txt, why, wn)) return -1;
    }
    return 0;
}

/* Split s in place at separator c; returns the number of parts (<= maxp; more -> maxp+1). */
static int split(char *s, char c, char **parts, int maxp)
{
    int n = 0;
    for (;;) {
        char *q = strchr(s, c);
        if (q) *q = '\0';
        if (n < maxp) parts[n] = scene_trim(s);
        n++;
        if (!q || n > maxp) return n;
        s = q + 1;
    }
}

/* Parse `cnt` numbers separated by commas from s; a unit after the last one applies to
 * all. *f returns the factor (caller applies it, so points can share one suffix). */
static int parse_numbers(char *s, int u, int cnt, int unit_ok, double *out, double *f, char *why, size_t wn)
{
    char *parts[4];
    int n = split(s, ',', parts, 3);
    if (n != cnt) {
        snprintf(why, wn, "expected %d comma-separated numbers for dim = %d (got %s%d)", cnt, cnt,
                 n > 3 ? "more than " : "", n > 3 ? 3 : n);
        return -1;
    }
    *f = u ? scene_units[u][0].f : 1.0;
    for (int i = 0; i < n; i++) {
        double fi;
        int hu;
        if (parse_scalar(parts[i], u, &out[i], &fi, &hu, why, wn)) return -1;
        if (hu && (i < n - 1 || !unit_ok)) {
            snprintf(why, wn, "unit after '%s' (allowed: one unit after the last number only)", parts[i]);
            return -1;
        }
        if (hu) *f = fi;
    }
    return 0;
}

/* ---------------------------------------------------------------- one parser per type */

/* Every parser: key k, trimmed text s (may be cut up in place), dim, range check if rc,
 * the struct at base; 0, or -1 with the message in why. */
typedef int (*parse_fn)(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why,
                        size_t wn);

static int parse_dbl(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    double v, f;
    int hu;
    if (parse_scalar(s, k->unit, &v, &f, &hu, why, wn)) return -1;
    double si = v * f;
    double vd = k->unit ? si / scene_units[k->unit][0].f : si;
    if (rc && check_range(k, vd, s, why, wn)) return -1;
    *(double *)(base + k->off) = si;
    return 0;
}

static int parse_int(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    char *end;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (!*s || *end || errno || v < -1000000000LL || v > 1000000000LL) {
        snprintf(why, wn, "not an integer '%s' (allowed: an integer)", s);
        return -1;
    }
    if (rc && check_range(k, (double)v, s, why, wn)) return -1;
    *(int *)(base + k->off) = (int)v;
    return 0;
}

static int parse_u64(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    char *end;
    errno = 0;
    unsigned long long uv = strtoull(s, &end, 10);
    if (!*s || *end || errno || strchr(s, '-')) {
        snprintf(why, wn, "not an integer '%s' (allowed: an integer >= 0)", s);
        return -1;
    }
    *(uint64_t *)(base + k->off) = (uint64_t)uv;
    return 0;
}

static int parse_bool(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    static const char *const yes[] = {"on", "yes", "true", "1"}, *const no[] = {"off", "no", "false", "0"};
    for (int i = 0; i < 4; i++) {
        int v = scene_streq_ci(s, yes[i]) ? 1 : scene_streq_ci(s, no[i]) ? 0 : -1;
        if (v >= 0) {
            *(int *)(base + k->off) = v;
            return 0;
        }
    }
    snprintf(why, wn, "not a bool '%s' (allowed: on, off, yes, no, true, false, 1, 0)", s);
    return -1;
}

static int parse_enum(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    int i = scene_enum_index(k->names, s);
    if (i < 0) {
        char l[128];
        scene_enum_list(k->names, l, sizeof l);
        snprintf(why, wn, "unknown value '%s' (allowed: %s)", s, l);
        return -1;
    }
    *(int *)(base + k->off) = i;
    return 0;
}

/* dim numbers; the unused components are 0. */
static int parse_vec(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    double v[3] = {0, 0, 0}, f;
    if (parse_numbers(s, k->unit, dim, 1, v, &f, why, wn)) return -1;
    if (rc && check_components(k, v, dim, f, "", why, wn)) return -1;
    double *d = (double *)(base + k->off);
    for (int i = 0; i < 3; i++) d[i] = i < dim ? v[i] * f : 0.0;
    return 0;
}

/* Always 3 numbers: a camera lives in 3-D space also in a 2-D scene. */
static int parse_vec3(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    double v[3] = {0, 0, 0}, f;
    if (parse_numbers(s, k->unit, 3, 1, v, &f, why, wn)) {
        /* parse_numbers words its message for dim vectors; say what this key wants */
        if (strstr(why, "expected 3 comma-separated numbers"))
            snprintf(why, wn, "expected 3 comma-separated numbers (x, y, z; also in 2-D)");
        return -1;
    }
    if (rc && check_components(k, v, 3, f, "", why, wn)) return -1;
    double *d = (double *)(base + k->off);
    for (int i = 0; i < 3; i++) d[i] = v[i] * f;
    return 0;
}

/* A comma list of enum names as a bit set (at most 8 entries, at least one). */
static int parse_enumset(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why,
                         size_t wn)
{
    char *parts[9];
    int n = split(s, ',', parts, 8);
    unsigned m = 0;
    int i;
    for (i = 0; i < n && i < 8; i++) {
        int j = scene_enum_index(k->names, parts[i]);
        if (j < 0) break;
        m |= 1u << j;
    }
    if (i < n || !m) {
        char l[128];
        scene_enum_list(k->names, l, sizeof l);
        snprintf(why, wn, "%s '%s' (allowed: a comma list of %s)",
                 i < 8 ? "unknown value" : "too many entries", i < n && i < 8 ? parts[i] : s, l);
        return -1;
    }
    *(unsigned *)(base + k->off) = m;
    return 0;
}

/* 2 to SCENE_MAX_POLY points separated by ';'; one unit after the last applies to all. */
static int parse_points(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    char *pts[SCENE_MAX_POLY + 1];
    int n = split(s, ';', pts, SCENE_MAX_POLY);
    if (n < 2 || n > SCENE_MAX_POLY) {
        snprintf(why, wn, "%s (got %s%d points; allowed: 2 to %d points separated by ';')",
                 n < 2 ? "too few vertices" : "too many vertices", n > SCENE_MAX_POLY ? "more than " : "",
                 n > SCENE_MAX_POLY ? SCENE_MAX_POLY : n, SCENE_MAX_POLY);
        return -1;
    }
    double v[SCENE_MAX_POLY][3] = {{0}}, f = 1.0;
    for (int i = 0; i < n; i++) {
        char w2[WHY_LEN - 32];
        if (parse_numbers(pts[i], k->unit, dim, i == n - 1, v[i], &f, w2, sizeof w2)) {
            snprintf(why, wn, "point %d: %.*s", i + 1, (int)sizeof w2, w2);
            return -1;
        }
    }
    for (int i = 0; i < n && rc; i++) {
        char pt[24];
        snprintf(pt, sizeof pt, "point %d: ", i + 1);
        if (check_components(k, v[i], dim, f, pt, why, wn)) return -1;
    }
    double(*d)[3] = (double(*)[3])(base + k->off);
    for (int i = 0; i < SCENE_MAX_POLY; i++)
        for (int a = 0; a < 3; a++) d[i][a] = (i < n && a < dim) ? v[i][a] * f : 0.0;
    *(int *)(base + k->off2) = n;
    return 0;
}

/* "none" or a comma list of axis names (faces: the 6 face names), each of an axis < dim;
 * set[i] = 1 for every name i given. */
static int parse_name_list(char *s, int dim, int faces, int set[6], char *why, size_t wn)
{
    const int nn = faces ? 6 : 3;
    const char *allowed = !faces ? (dim == 2 ? "x, y or none" : "x, y, z or none")
                                 : (dim == 2 ? "-x, +x, -y, +y or none" : "-x, +x, -y, +y, -z, +z or none");
    if (scene_streq_ci(s, "none")) return 0;
    char *parts[7];
    int n = split(s, ',', parts, 6);
    int i;
    for (i = 0; i < n && i < 6; i++) {
        int hit = -1;
        for (int j = 0; j < nn; j++)
            if (scene_streq_ci(parts[i], faces ? scene_face_name[j] : scene_axis_name(j))) hit = j;
        int ax = faces ? hit / 2 : hit;
        if (hit < 0 || ax >= dim) break;
        set[hit] = 1;
    }
    if (i < n) {
        snprintf(why, wn, "%s '%s' (allowed: comma list of %s)",
                 i < 6 ? "unknown or unused axis" : "too many entries", i < 6 ? parts[i] : s, allowed);
        return -1;
    }
    return 0;
}

/* Axes: one int flag per axis. */
static int parse_axes(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    int set[6] = {0};
    if (parse_name_list(s, dim, 0, set, why, wn)) return -1;
    for (int a = 0; a < 3; a++) ((int *)(base + k->off))[a] = set[a];
    return 0;
}

/* Faces: a bit set, bit 2*axis + (0 low, 1 high). */
static int parse_faces(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    int set[6] = {0};
    if (parse_name_list(s, dim, 1, set, why, wn)) return -1;
    unsigned m = 0;
    for (int b = 0; b < 6; b++)
        if (set[b]) m |= 1u << b;
    *(unsigned *)(base + k->off) = m;
    return 0;
}

/* +x, -x, ...: the axis at k->off, the sign (+1, -1) at k->off2. */
static int parse_dir(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    int hit = -1;
    for (int j = 0; j < 2 * dim; j++)
        if (scene_streq_ci(s, scene_face_name[j])) hit = j;
    if (hit < 0) {
        snprintf(why, wn, "unknown direction '%s' (allowed: %s)", s,
                 dim == 2 ? "+x, -x, +y, -y" : "+x, -x, +y, -y, +z, -z");
        return -1;
    }
    *(int *)(base + k->off) = hit / 2;
    *(int *)(base + k->off2) = (hit % 2) ? +1 : -1;
    return 0;
}

/* A path of SCENE_PATH_LEN bytes (T_PATH, and T_BASE into the loader's buffer). */
static int parse_path(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    if (!*s || strlen(s) >= SCENE_PATH_LEN) {
        snprintf(why, wn, "%s (allowed: 1 to %d characters)", *s ? "too long" : "empty", SCENE_PATH_LEN - 1);
        return -1;
    }
    memset(base + k->off, 0, SCENE_PATH_LEN);
    memcpy(base + k->off, s, strlen(s));
    return 0;
}

static int parse_str(const struct scene_key *k, char *s, int dim, int rc, char *base, char *why, size_t wn)
{
    if (!*s || strlen(s) >= SCENE_NAME_LEN) {
        snprintf(why, wn, "%s (allowed: 1 to %d characters)", *s ? "too long" : "empty", SCENE_NAME_LEN - 1);
        return -1;
    }
    char tmp[64];
    memset(tmp, 0, sizeof tmp); /* zero tail: equal names give equal bytes */
    snprintf(tmp, sizeof tmp, "%s", s);
    memcpy(base + k->off, tmp, SCENE_NAME_LEN);
    return 0;
}

static const parse_fn PARSE[NTYPE] = {
    [T_DBL] = parse_dbl,         [T_INT] = parse_int,       [T_U64] = parse_u64,   [T_BOOL] = parse_bool,
    [T_ENUM] = parse_enum,       [T_VEC] = parse_vec,       [T_AXES] = parse_axes, [T_FACES] = parse_faces,
    [T_DIR] = parse_dir,         [T_POINTS] = parse_points, [T_STR] = parse_str,   [T_VEC3] = parse_vec3,
    [T_ENUMSET] = parse_enumset, [T_PATH] = parse_path,     [T_BASE] = parse_path,
};

int scene_parse_value(const struct scene_key *k, const char *txt, int dim, int rc, char *base, char *why,
                      size_t wn)
{
    char *buf = strdup(txt);
    if (!buf) {
        snprintf(why, wn, "out of memory");
        return -1;
    }
    int r = PARSE[k->type](k, scene_trim(buf), dim, rc, base, why, wn);
    free(buf);
    return r;
}
