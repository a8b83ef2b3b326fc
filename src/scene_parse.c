/* scene_parse.c - one scene file's text into its sections and objects as raw text (a layer).
 *
 * Debian's libinih does not pass line numbers to the handler, so the text is pre-scanned
 * here with the same line rules as inih (comments, [section], key = value) to learn the
 * line of every header and every handler call, in order. The raw value strings are
 * collected per section/object (unknown and repeated keys are found here); they are
 * converted later, once the scene's bases are merged and dim is known (scene.c). */
#include <ctype.h>
#include <ini.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_internal.h"

/* ---------------------------------------------------------------- layers */

static void *grow(void *p, int *cap, int need, size_t sz)
{
    if (need <= *cap) return p;
    int nc = *cap ? 2 * *cap : 64;
    while (nc < need) nc *= 2;
    void *q = realloc(p, (size_t)nc * sz);
    if (!q) return NULL;
    *cap = nc;
    return q;
}

int scene_layer_init(struct scene_layer *ly, int file)
{
    ly->slot = calloc(64, sizeof *ly->slot);
    if (!ly->slot) return -1;
    ly->cap = 64;
    ly->nslot = NGLOBAL;
    for (int s = 0; s < NGLOBAL; s++) {
        ly->slot[s].kind = s;
        ly->slot[s].idx = -1;
        ly->slot[s].at.file = file;
        snprintf(ly->slot[s].label, sizeof ly->slot[s].label, "%s", scene_sec_name[s]);
    }
    return 0;
}

void scene_layer_free(struct scene_layer *ly)
{
    for (int i = 0; i < ly->nslot; i++)
        for (int j = 0; j < MAXK; j++) free(ly->slot[i].val[j]);
    free(ly->slot);
    ly->slot = NULL;
    ly->nslot = ly->cap = 0;
}

int scene_layer_find(const struct scene_layer *ly, const char *label)
{
    for (int i = 0; i < ly->nslot; i++)
        if (strcmp(ly->slot[i].label, label) == 0) return i;
    return -1;
}

struct scene_slot *scene_layer_add(struct scene_layer *ly)
{
    struct scene_slot *ns = grow(ly->slot, &ly->cap, ly->nslot + 1, sizeof *ly->slot);
    if (!ns) return NULL;
    ly->slot = ns;
    struct scene_slot *sl = &ly->slot[ly->nslot++];
    memset(sl, 0, sizeof *sl);
    sl->idx = -1;
    return sl;
}

int scene_is_solid(int kind) { return kind >= K_BOX && kind <= K_STL; }

int scene_check_count(struct scene_loader *ld, struct scene_pos at, const char *label, int kind, int count)
{
    const int maxn = (kind == K_STREET || kind == K_GRATE || kind == K_GUTTER || kind == K_INTERFACE)
                         ? SCENE_MAX_INLET
                         : SCENE_MAX_OBJ;
    if (count < maxn) return 0;
    scene_fail(ld, at, "%s: too many objects (allowed: at most %d %s)", label, maxn,
               scene_is_solid(kind) ? "solids (box, polygon, plane, cylinder, stl together)"
                                    : "of this kind");
    return -1;
}

/* ---------------------------------------------------------------- section headers */

/* A key = value line: its line and the slot it belongs to (-2: before any section, -1: in
 * a bad section). */
struct rec {
    int line;
    int slot;
};

/* The state of one file's parse. */
struct parse {
    struct scene_loader *ld;
    struct scene_layer *ly;
    int file;
    struct rec *rec; /* every key = value line, in the order inih calls the handler */
    int nrec, caprec, irec;
    int nobj[NSEC]; /* objects of this file per limit (solids counted under K_BOX) */
};

static struct scene_pos at_line(const struct parse *p, int line) { return (struct scene_pos){p->file, line}; }

static int valid_name(const char *n)
{
    if (!*n) return 0;
    for (; *n; n++)
        if (!isalnum((unsigned char)*n) && *n != '_' && *n != '-') return 0;
    return 1;
}

/* The kind of `sec` ("kind.NAME"), kind part cut to `cut` - 1 characters; -1 if none. */
static int object_kind(const char *sec, const char *dot, size_t cut, char *kind)
{
    snprintf(kind, cut, "%.*s", (int)(dot - sec), sec);
    for (int s = NGLOBAL; s < NSEC; s++)
        if (strcmp(scene_sec_name[s], kind) == 0) return s;
    return -1;
}

/* Unknown header: suggest the nearest section name (objects compared by their kind part). */
static void unknown_section(struct parse *p, const char *sec, int line)
{
    const char *dot = strchr(sec, '.');
    char kind[48];
    if (dot) snprintf(kind, sizeof kind, "%.*s", (int)(dot - sec), sec);
    const char *best = NULL;
    int bd = 1 << 30;
    for (int s = 0; s < NSEC; s++) {
        int d = scene_edit_distance(dot && s >= NGLOBAL ? kind : sec, scene_sec_name[s]);
        if (d < bd) bd = d, best = scene_sec_name[s];
    }
    scene_fail(
        p->ld, at_line(p, line),
        "[%s]: unknown section; did you mean '%s'? (allowed: scene, domain, particles, fluid, physics, wall, "
        "time, output, render, box.NAME, polygon.NAME, plane.NAME, cylinder.NAME, stl.NAME, fluid.NAME, "
        "inflow.NAME, rain.NAME, sink.NAME, gauge.NAME, street.NAME, grate.NAME, probe.NAME)",
        sec, best);
}

/* A new object of kind s named by header `sec` at `line`: its slot index, or -1. */
static int new_object(struct parse *p, int s, const char *sec, const char *name, int line)
{
    if (!valid_name(name) || strlen(name) >= SCENE_NAME_LEN) {
        scene_fail(p->ld, at_line(p, line),
                   "[%s]: bad object name '%s' (allowed: 1 to %d letters, digits, _ and -)", sec, name,
                   SCENE_NAME_LEN - 1);
        return -1;
    }
    int *cnt = &p->nobj[scene_is_solid(s) ? K_BOX : s];
    if (scene_check_count(p->ld, at_line(p, line), sec, s, *cnt)) return -1;
    struct scene_slot *sl = scene_layer_add(p->ly);
    if (!sl) {
        scene_fail(p->ld, at_line(p, line), "%s: out of memory", sec);
        return -1;
    }
    (*cnt)++;
    sl->kind = s;
    sl->at = at_line(p, line);
    snprintf(sl->label, sizeof sl->label, "%s", sec);
    return p->ly->nslot - 1;
}

/* The slot of section header text `sec` (trimmed) at `line`: a global section, an object
 * seen before (a repeated header continues it) or a new object; -1 on error. */
static int section_slot(struct parse *p, const char *sec, int line)
{
    int i = scene_layer_find(p->ly, sec);
    if (i >= 0) {
        struct scene_slot *sl = &p->ly->slot[i];
        if (!sl->at.line) sl->at.line = line; /* globals exist before their header */
        return i;
    }
    const char *dot = strchr(sec, '.');
    char kind[32];
    int s = dot ? object_kind(sec, dot, sizeof kind, kind) : -1;
    if (s < 0) {
        unknown_section(p, sec, line);
        return -1;
    }
    return new_object(p, s, sec, dot + 1, line);
}

/* ---------------------------------------------------------------- pre-scan */

/* inih's scan for a character of `chars` or an inline ';' comment (a ';' after whitespace). */
static char *find_chars_or_comment(char *s, const char *chars)
{
    int was_space = 0;
    while (*s && (!chars || !strchr(chars, *s)) && !(was_space && *s == ';')) {
        was_space = isspace((unsigned char)*s);
        s++;
    }
    return s;
}

/* A "[section]" line: the slot keys below it go to (-1: a bad one). */
static int header_line(struct parse *p, char *s, int line)
{
    char *end = find_chars_or_comment(s + 1, "]");
    if (*end != ']') {
        scene_fail(p->ld, at_line(p, line), "syntax error: section header without ']' (allowed: [section])");
        return -1;
    }
    *end = '\0';
    return section_slot(p, scene_trim(s + 1), line);
}

/* A "key = value" line in slot cur: record its line for the handler; -1 out of memory. */
static int key_line(struct parse *p, char *s, int cur, int line)
{
    char *end = find_chars_or_comment(s, "=:");
    if (*end != '=' && *end != ':') {
        scene_fail(p->ld, at_line(p, line), "syntax error: expected 'key = value' (got '%.60s')", s);
        return 0;
    }
    struct rec *nr = grow(p->rec, &p->caprec, p->nrec + 1, sizeof *p->rec);
    if (!nr) {
        scene_fail(p->ld, at_line(p, line), "out of memory");
        return -1;
    }
    p->rec = nr;
    p->rec[p->nrec].line = line;
    p->rec[p->nrec].slot = cur;
    p->nrec++;
    if (cur == -2) {
        *end = '\0';
        scene_fail(p->ld, at_line(p, line),
                   "%s: key outside any section (allowed: keys after a [section] header)", scene_trim(s));
    }
    return 0;
}

/* Pre-scan the text line by line with inih's rules: record every section header (creating
 * slots) and the line of every key = value line, in the order inih calls the handler. */
static void prescan(struct parse *p, const char *text)
{
    char *copy = strdup(text);
    if (!copy) {
        scene_fail(p->ld, at_line(p, 0), "out of memory");
        return;
    }
    int cur = -2; /* -2: before any section, -1: in a bad section */
    int line = 0;
    for (char *q = copy; *q;) {
        line++;
        char *eol = strchr(q, '\n');
        if (eol) *eol = '\0';
        char *s = q;
        if (line == 1 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB &&
            (unsigned char)s[2] == 0xBF)
            s += 3;
        s = scene_trim(s);
        if (*s == '[')
            cur = header_line(p, s, line);
        else if (*s && *s != ';' && *s != '#' && key_line(p, s, cur, line))
            break;
        if (!eol) break;
        q = eol + 1;
    }
    free(copy);
}

/* ---------------------------------------------------------------- values */

void scene_store_value(struct scene_loader *ld, struct scene_slot *sl, const char *name, const char *value,
                       struct scene_pos at, int is_override)
{
    int j = scene_find_key(sl->kind, name);
    if (j < 0) {
        int f, n, bd = 1 << 30;
        const char *best = "";
        char all[512];
        size_t l = 0;
        scene_sec_keys(sl->kind, &f, &n);
        all[0] = '\0';
        for (int i = 0; i < n; i++) {
            int d = scene_edit_distance(name, scene_keys[f + i].name);
            if (d < bd) bd = d, best = scene_keys[f + i].name;
            l += (size_t)snprintf(all + l, sizeof all - l, "%s%s", i ? ", " : "", scene_keys[f + i].name);
        }
        scene_fail(ld, at, "%s.%s: unknown key; did you mean '%s'? (allowed: %s)", sl->label, name, best,
                   all);
        return;
    }
    if (sl->val[j] && !is_override) {
        char l0[ERR_MSG_LEN];
        scene_loc(ld, sl->vat[j], l0, sizeof l0);
        scene_fail(ld, at, "%s.%s: key given twice in one section (first at %s; allowed: once)", sl->label,
                   name, l0);
        return;
    }
    char *v = strdup(value);
    if (!v) {
        scene_fail(ld, at, "%s.%s: out of memory", sl->label, name);
        return;
    }
    free(sl->val[j]);
    sl->val[j] = v;
    sl->vat[j] = at;
}

static int ini_cb(void *user, const char *section, const char *name, const char *value)
{
    struct parse *p = user;
    (void)section; /* taken from the pre-scan, which is not limited to inih's 50 characters */
    if (p->irec >= p->nrec) return 1; /* cannot happen: the pre-scan follows inih's rules */
    struct rec r = p->rec[p->irec++];
    if (r.slot < 0) return 1;
    scene_store_value(p->ld, &p->ly->slot[r.slot], name, value, at_line(p, r.line), 0);
    return 1;
}

void scene_parse_text(struct scene_loader *ld, struct scene_layer *ly, int file, const char *text)
{
    struct parse p = {.ld = ld, .ly = ly, .file = file};
    if (!text) text = "";
    prescan(&p, text);
    /* inih settings: no multi-line values (an indented key is a key), lines of any length. */
    bool ml = ini_allow_multiline, us = ini_use_stack, ar = ini_allow_realloc;
    int mx = ini_max_line;
    ini_allow_multiline = false;
    ini_use_stack = false;
    ini_allow_realloc = true;
    size_t tl = strlen(text);
    ini_max_line = tl + 16 < 1u << 30 ? (int)tl + 16 : 1 << 30;
    int rc = ini_parse_string(text, ini_cb, &p);
    ini_allow_multiline = ml;
    ini_use_stack = us;
    ini_allow_realloc = ar;
    ini_max_line = mx;
    if (rc > 0)
        scene_fail(ld, at_line(&p, rc), "syntax error (allowed: [section], key = value, ; comment)");
    else if (rc < 0)
        scene_fail(ld, at_line(&p, 0), "cannot parse (libinih error %d)", rc);
    free(p.rec);
}
