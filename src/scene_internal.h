#ifndef ISPH_SCENE_INTERNAL_H
#define ISPH_SCENE_INTERNAL_H
/* Shared by the scene module's files (scene_*.c), not by the rest of the program: the key
 * table, the value parsers, the raw text of a scene between reading and conversion, the
 * loader's error reporting, and the checks.
 *
 *   scene_keys.c   sections, units and the key table (KEYS), key and enum lookups
 *   scene_value.c  text -> field, one parser per value type
 *   scene_parse.c  one file's text -> its sections and objects as raw text (a layer)
 *   scene.c        the loader: base scenes, merging, -P overrides, conversion, public API
 *   scene_check.c  checks across keys, one per object kind, and of the global sections
 *   scene_write.c  params.ini (scene_write_resolved) and docs/scene_reference.md */
#include <stddef.h>

#include "scene.h"

#define DOMAIN_TOL 1e-9 /* m: tolerance of the "inside the domain" checks */

/* Limits of the values (key table ranges and scene_check.c's relative checks). Why: a value
 * far outside any scene (a coordinate of 1e308 m, a million copies of a box) reached the
 * solver's own invariants or its memory instead of a message naming the key. */
#define SCENE_COORD_MAX 1e6     /* m: |coordinate| of the domain and of every point */
#define SCENE_SPEED_MAX 1e3     /* m/s: |velocity| of walls, fluid and inflow */
#define SCENE_MAX_REPEAT 10000  /* copies of one solid (every test for "inside a solid" reads them all) */
#define SCENE_MAX_DOMAIN_DX 1e6 /* the domain's extent along each axis, in dx */
#define SCENE_MIN_DX 1e-6       /* m: particles.dx (the kernel's 1/h^dim stays finite) */
#define SCENE_NEAR 10.0         /* solids reach at most this many domain extents past the domain */
#define MAXK 24                 /* keys of one section kind at most */
#define WHY_LEN 512

/* ---------------------------------------------------------------- sections */

enum sec {
    S_SCENE,
    S_DOMAIN,
    S_PARTICLES,
    S_MATERIAL,
    S_PHYSICS,
    S_WALL,
    S_TIME,
    S_OUTPUT,
    S_RENDER,
    NGLOBAL,
    K_BOX = NGLOBAL,
    K_POLYGON,
    K_PLANE,
    K_CYLINDER,
    K_STL,
    K_FLUID,
    K_INFLOW,
    K_RAIN,
    K_SINK,
    K_GAUGE,
    K_STREET,
    K_GRATE,
    K_GUTTER,
    K_PROBE,
    K_INTERFACE,
    NSEC
};
extern const char *const scene_sec_name[NSEC];
extern const char *const scene_sec_desc[NSEC];

/* ---------------------------------------------------------------- units */

enum ukind { U_NONE, U_LEN, U_SPEED, U_FLOW, U_RAIN, U_DROP, U_TIME, U_DENS, U_VISC, U_ACC, NUNIT };
struct scene_unit {
    const char *name;
    double f; /* SI value of one unit */
};
/* First entry = default unit (no suffix); the entry with f == 1 is the SI unit. */
extern const struct scene_unit scene_units[NUNIT][4];

const char *scene_unit_si(int u);                 /* SI unit's name, NULL for U_NONE */
void scene_unit_list(int u, char *buf, size_t n); /* "m, cm, mm" or "no unit" */

/* ---------------------------------------------------------------- key table */

/* T_BASE is a file path that is not a field of struct scene: the loader reads it (base scene). */
enum ktype {
    T_DBL,
    T_INT,
    T_U64,
    T_BOOL,
    T_ENUM,
    T_VEC,
    T_AXES,
    T_FACES,
    T_DIR,
    T_POINTS,
    T_STR,
    T_VEC3,
    T_ENUMSET,
    T_PATH,
    T_BASE,
    NTYPE
};
extern const char *const scene_type_name[NTYPE];
enum req { OPT = 0, REQ = 1, REQ3D = 2, ONEOF = 3 }; /* ONEOF: inflow velocity | flow_rate */
enum rflag { GE = 1, GT = 2, LE = 4, LT = 8 };

struct scene_key {
    int sec;
    const char *name;
    int type;
    int unit;          /* enum ukind; ranges and defaults are in the default unit */
    int req;           /* enum req */
    const char *def;   /* default as INI text (default unit); NULL = none or computed */
    int rf;            /* range flags (enum rflag) */
    double rlo, rhi;   /* range bounds (default unit) */
    const char *names; /* enum names, '|' separated, index = stored value */
    size_t off,
        off2; /* field offset in struct scene or the object struct; off2: T_DIR sign, T_POINTS nvert */
    const char *desc;
};
extern const struct scene_key scene_keys[];
extern const int scene_nkeys;

/* First table index and count of the keys of section kind s. */
void scene_sec_keys(int s, int *first, int *n);
/* Index of key `name` among the keys of section kind s, or -1. */
int scene_find_key(int s, const char *name);
/* Text of the key's allowed range, in the default unit ("> 0 m", "0.1 to 6 mm", "any"). */
void scene_range_text(const struct scene_key *k, char *buf, size_t n);

extern const char *const scene_face_name[6]; /* "-x", "+x", ..., "+z": bit 2*axis + (0 low, 1 high) */
const char *scene_axis_name(int a);          /* "x", "y", "z" ("?" out of range) */

/* Enum names are '|' separated ("a|b|c"), compared without case. */
int scene_streq_ci(const char *a, const char *b);
int scene_enum_index(const char *names, const char *v);                       /* or -1 */
const char *scene_enum_name(const char *names, int idx, char *buf, size_t n); /* "?" if none */
void scene_enum_list(const char *names, char *buf, size_t n);                 /* "a, b, c" */
int scene_edit_distance(const char *a, const char *b); /* Levenshtein, no case, first 63 chars */

/* ---------------------------------------------------------------- values (scene_value.c) */

char *scene_trim(char *s); /* in place; returns the first non-space character */
/* Convert text `txt` for key k into the field at base + k->off (SI). Range checked if `rc`.
 * Returns 0, or -1 with what is wrong and what is allowed in why. */
int scene_parse_value(const struct scene_key *k, const char *txt, int dim, int rc, char *base, char *why,
                      size_t wn);

/* ---------------------------------------------------------------- raw scene text */

/* Where a value or a section header was written. */
struct scene_pos {
    int file; /* index in the loader's list of files: 0 = the scene file loaded, then its bases */
    int line; /* > 0: line of that file; < 0: the -line'th -P override; 0: no line (the file) */
};

/* One section or object as raw text, before conversion. */
struct scene_slot {
    int kind;                        /* enum sec */
    int idx;                         /* merged objects: index in the scene's array of its kind; else -1 */
    struct scene_pos at;             /* first header; line 0 = no header seen */
    int own_line;                    /* merged objects: header line in file 0, 0 = only in a base */
    char label[SCENE_NAME_LEN + 16]; /* "particles" or "fluid.column" */
    char *val[MAXK];                 /* raw value text per key of the kind, NULL = not given */
    struct scene_pos vat[MAXK];      /* where each value was given */
};

/* The sections and objects of one file (or of the merged scene) in order of first header.
 * The first NGLOBAL slots are the global sections, present whether or not a header is. */
struct scene_layer {
    struct scene_slot *slot;
    int nslot, cap;
};

#define SCENE_MAX_FILES 16 /* a scene file and its chain of bases */

struct scene_loader {
    struct scene *sc;
    struct err_msg *e;
    char *file[SCENE_MAX_FILES]; /* file names for messages; [0] is sc->file */
    char *id[SCENE_MAX_FILES];   /* the same, as real paths where they exist (cycle check) */
    int nfile;
    struct scene_layer scene; /* bases, then the file, then -P, merged */
    int phase1;               /* keep the error with the smallest line of a file, else the first */
    int failed;
    struct scene_pos errat;
};

/* The NGLOBAL global slots of a layer of file `file` (index in the loader's list); -1 out of memory. */
int scene_layer_init(struct scene_layer *ly, int file);
void scene_layer_free(struct scene_layer *ly);
int scene_layer_find(const struct scene_layer *ly, const char *label); /* slot index or -1 */
struct scene_slot *scene_layer_add(struct scene_layer *ly);            /* zeroed; NULL out of memory */
int scene_is_solid(int kind); /* box, polygon, plane, cylinder, stl: one array, one limit */
/* A scene holding `count` objects of kind s may take one more: 0, or -1 after scene_fail
 * ("LABEL: too many objects") at `at`. */
int scene_check_count(struct scene_loader *ld, struct scene_pos at, const char *label, int kind, int count);

/* Parse the text of file `file` (index in ld->file) into ly: headers, keys, unknown and
 * repeated keys, bad sections (errors through scene_fail, file lines). */
void scene_parse_text(struct scene_loader *ld, struct scene_layer *ly, int file, const char *text);
/* Store raw `value` of key `name` in slot sl, given at `at`: an unknown key and (unless
 * is_override) a key given twice are errors. */
void scene_store_value(struct scene_loader *ld, struct scene_slot *sl, const char *name, const char *value,
                       struct scene_pos at, int is_override);

/* Record an error at `at` ("FILE:LINE: ..."); in phase 1 an earlier line of the same file
 * replaces a later one, otherwise the first error stays. */
void scene_fail(struct scene_loader *ld, struct scene_pos at, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void scene_loc(const struct scene_loader *ld, struct scene_pos at, char *buf, size_t n);
/* `path` as read from beside `file` (relative paths from file's folder) into out. */
void scene_path_beside(const char *file, const char *path, char *out, size_t n);

/* ---------------------------------------------------------------- checks (scene_check.c) */

int scene_given(const struct scene_slot *sl, const char *key);
struct scene_pos scene_key_pos(const struct scene_slot *sl, const char *key); /* value, else header */
void scene_check_globals(struct scene_loader *ld);
void scene_check_objects(struct scene_loader *ld);
/* Last: the memory the scene needs (estimate.c) against the limit for the ranks of
 * est_ranks, before anything is allocated; the message names the key that drives it. */
void scene_check_estimate(struct scene_loader *ld);

#endif
