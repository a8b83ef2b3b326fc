/* checkpoint.c - what a restart needs, and the checkpoint file (see checkpoint.h).
 *
 * A checkpoint holds everything a step reads that is not rebuilt from the positions; the
 * ghosts, cells, neighbour lists, the decomposition and each rank's boundary points are
 * rebuilt on restart, on any number of ranks. It also holds the scene it was written for
 * and the state of the series' last row. The file (HDF5, written collectively by
 * snap_checkpoint_write_scene through PATH.tmp, fsync'ed, renamed into place; snapshot.c):
 *
 *   /                      root attributes
 *     format               string "inletsph checkpoint"
 *     format_version       int64, 2 (1: without /scene and the row state; refused)
 *     dim                  int64, 2 or 3
 *     n_particles          int64, N (owned particles of all ranks; no ghosts)
 *     <state> and <state>_unit
 *                          float64 scalar and its unit (string), the run state below
 *   /scene                 string: the resolved scene (ckpt_scene_text), one
 *                          "section.key = value" line per key, without the keys a restart
 *                          may change (time.t_end, output.*, render.*, scene.name); then,
 *                          for each face replaying an interface file, one line
 *                          "[replay] inflow.NAME N v1 ... vN": the N values of its replay
 *                          state (iface_replay_state) in C's hexadecimal floating notation
 *                          (%a, exact), the same on every rank, so rank 0 writes them
 *   /particles             group: one dataset per F_CKPT field of fields.def, in the
 *                          stored precision, little-endian: pos, vel (N, 3) float64; rho,
 *                          mass, pres, nut (N) float64; id (N) int64; type (N) int32;
 *                          wdist (N), wnorm (N, 3) float64; wedge (N) int32; lmix, divt
 *                          (N) float64. Each with string attributes unit and description,
 *                          chunked (at most 4 MiB a chunk, set by N) with the Fletcher32
 *                          checksum, which HDF5 checks on reading (files without it load).
 *                          Rows: rank 0's particles, then rank 1's, ... in store order.
 *
 * Run state (root attributes; counts are exact as float64 up to 2^53):
 *   time (s), step (1)           the time and step reached
 *   n_initial, n_inflow, n_left  particles made at set-up, entered by inflow, left through
 *                                open faces (sums over ranks)
 *   n_sink<q>, gauge_n<q>        particles removed by sink q, net crossings of gauge q
 *                                (sums over ranks)
 *   n_rain                       rain particles released (the same on every rank)
 *   rain_acc<q> (m3)             volume rain box q owes but has not released
 *   rain_count<q>                drops box q has drawn: on restart the generator draws
 *                                as many again (dim numbers a drop) to continue its sequence
 *   row_time (s)                 time of the last row of series.csv (struct ckpt_run)
 *   row_inflow, row_rain (m3)    inflow and rain volume up to that row
 *   row_gauge<q> (m3)            volume through gauge q up to that row: the restart's first
 *                                row divides the flow since that row by the time since it
 * On restart the sums go to rank 0 (the others start from 0), so every sum over ranks,
 * and so the mass balance, continues unchanged. The state takes 9 + sinks + 2 x gauges +
 * 2 x rain boxes of the SNAP_MAX_ATTRS (256) pairs a file holds; more fail ckpt_write.
 *
 * A restart compares the stored scene with the scene it is given, key by key, and refuses
 * any difference naming the keys; then a t_end at or before the checkpoint's time; then a
 * face replaying an interface file without its replay line, or with the state of another
 * record's replay. */
#include "checkpoint.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "path.h"
#include "sim.h"
#include "snapshot.h"

/* ---- the scene a checkpoint belongs to ---- */

/* Keys a restart may change: they do not change the trajectory up to the checkpoint. */
static int key_may_change(const char *key)
{
    return !strncmp(key, "output.", 7) || !strncmp(key, "render.", 7) || !strcmp(key, "time.t_end") ||
           !strcmp(key, "scene.name");
}

static char *trim(char *p)
{
    while (*p == ' ' || *p == '\t') p++;
    char *q = p + strlen(p);
    while (q > p && (q[-1] == ' ' || q[-1] == '\t' || q[-1] == '\n' || q[-1] == '\r')) *--q = '\0';
    return p;
}

/* Append "SECTION.KEY = VALUE\n" for one line of a resolved scene (comments dropped; a
 * section header sets sec) to the text *out of length *len, capacity *cap. */
static void scene_line(char *line, char *sec, size_t nsec, char **out, size_t *len, size_t *cap)
{
    for (char *c = line; *c; c++) /* an inline comment: ';' at the start or after a blank */
        if (*c == ';' && (c == line || c[-1] == ' ' || c[-1] == '\t')) {
            *c = '\0';
            break;
        }
    char *l = trim(line), *eq = strchr(l, '=');
    if (l[0] == '[') {
        char *end = strchr(l, ']');
        if (end) *end = '\0';
        snprintf(sec, nsec, "%s", l + 1);
        return;
    }
    if (!eq) return;
    *eq = '\0';
    char key[256];
    snprintf(key, sizeof key, "%s.%s", sec, trim(l));
    if (key_may_change(key)) return;
    const char *val = trim(eq + 1);
    const size_t need = strlen(key) + strlen(val) + 5;
    if (*len + need >= *cap) {
        *cap = 2 * (*cap + need);
        *out = err_realloc(*out, *cap);
    }
    *len += (size_t)sprintf(*out + *len, "%s = %s\n", key, val);
}

/* The scene as ckpt_scene_text gives it, on this rank: scene_write_resolved into a
 * temporary file, read back line by line. NULL with a message in e. */
static char *scene_text_here(const struct scene *sc, struct err_msg *e)
{
    const char *dir = getenv("TMPDIR");
    char path[1024];
    snprintf(path, sizeof path, "%s/inletsph_scene_XXXXXX", dir && *dir ? dir : "/tmp");
    const int fd = mkstemp(path);
    if (fd < 0) {
        err_set(e, "%s: cannot create a temporary file for the resolved scene: %s", path, strerror(errno));
        return NULL;
    }
    close(fd);
    FILE *f = NULL;
    if (scene_write_resolved(sc, path, e) == ISPH_OK && !(f = fopen(path, "r")))
        err_set(e, "%s: cannot read back the resolved scene: %s", path, strerror(errno));
    char *out = NULL, *line = NULL, sec[128] = "";
    size_t len = 0, cap = 0, lcap = 0;
    if (f) {
        out = err_calloc(cap = 4096, 1);
        while (getline(&line, &lcap, f) > 0) scene_line(line, sec, sizeof sec, &out, &len, &cap);
        fclose(f);
    }
    free(line);
    unlink(path);
    return out;
}

char *ckpt_scene_text(const struct scene *sc, MPI_Comm comm, struct err_msg *e)
{
    int rank;
    MPI_Comm_rank(comm, &rank);
    char *text = rank == 0 ? scene_text_here(sc, e) : NULL;
    long len = text ? (long)strlen(text) : -1;
    MPI_Bcast(&len, 1, MPI_LONG, 0, comm);
    if (len < 0) {
        if (rank != 0) err_set(e, "the resolved scene could not be made on rank 0");
        return NULL;
    }
    if (rank != 0) text = err_malloc((size_t)len + 1);
    MPI_Bcast(text, (int)len + 1, MPI_CHAR, 0, comm);
    return text;
}

/* The "KEY = VALUE" lines of a scene text as a NULL-terminated array into the copy *buf
 * (both freed by the caller). */
static char **scene_lines(const char *text, char **buf)
{
    const size_t len = strlen(text);
    *buf = err_malloc(len + 1);
    memcpy(*buf, text, len + 1);
    int n = 0, cap = 64;
    char **v = err_malloc((size_t)cap * sizeof *v);
    for (char *l = strtok(*buf, "\n"); l; l = strtok(NULL, "\n")) {
        if (n + 1 >= cap) v = err_realloc(v, (size_t)(cap *= 2) * sizeof *v);
        v[n++] = l;
    }
    v[n] = NULL;
    return v;
}

/* Length of the key of line l ("KEY = VALUE"), and of its section or object: the key up to
 * its last dot ("box.tank" of "box.tank.lo"). */
static size_t key_len(const char *l) { return strcspn(l, " "); }
static size_t section_len(const char *l)
{
    size_t s = key_len(l);
    while (s > 0 && l[s - 1] != '.') s--;
    return s > 0 ? s - 1 : 0;
}

/* The value of the key of line l in lines, or NULL. */
static const char *find_value(char *const *lines, const char *l)
{
    const size_t k = key_len(l);
    for (; *lines; lines++)
        if (!strncmp(*lines, l, k) && !strncmp(*lines + k, " = ", 3)) return *lines + k + 3;
    return NULL;
}

/* 1 if some key of lines is in the section or object of line l. */
static int has_section(char *const *lines, const char *l)
{
    const size_t s = section_len(l);
    for (; *lines; lines++)
        if (!strncmp(*lines, l, s) && (*lines)[s] == '.') return 1;
    return 0;
}

/* The keys of the lines a that differ from the lines b, appended to out (n bytes) while they
 * fit: "KEY A (checkpoint) vs B (scene)", "none" for a key missing on one side, an object or
 * section missing on one side named once ("[box.tank] only in the checkpoint"). first: a is
 * the checkpoint's (keys on both sides with other values are reported in this pass);
 * otherwise a is the scene's and only its keys missing from the checkpoint are. Returns the
 * number of differences. */
static int diff_pass(char *const *a, char *const *b, int first, char *out, size_t n)
{
    int nd = 0;
    for (int i = 0; a[i]; i++) {
        const size_t k = key_len(a[i]), s = section_len(a[i]);
        const char *va = a[i] + k + 3, *vb = find_value(b, a[i]);
        if (vb && (!first || !strcmp(va, vb))) continue;
        const int whole = !vb && !has_section(b, a[i]);
        if (whole && i > 0 && section_len(a[i - 1]) == s && !strncmp(a[i - 1], a[i], s + 1))
            continue; /* the rest of an object already named */
        char one[600];
        if (whole)
            snprintf(one, sizeof one, "[%.*s] only in the %s", (int)s, a[i], first ? "checkpoint" : "scene");
        else
            snprintf(one, sizeof one, "%.*s %s (checkpoint) vs %s (scene)", (int)k, a[i], first ? va : "none",
                     first ? (vb ? vb : "none") : va);
        nd++;
        const size_t len = strlen(out);
        if (len + strlen(one) + 8 < n)
            snprintf(out + len, n - len, "%s%s", len ? "; " : "", one);
        else if (len + 8 < n && !strstr(out, "; ..."))
            snprintf(out + len, n - len, "; ...");
    }
    return nd;
}

/* ISPH_OK if the checkpoint's scene text ck is the scene now; otherwise ISPH_ERR naming the
 * keys that differ. */
static int scene_check(const char *path, const char *ck, const char *now, struct err_msg *e)
{
    if (!ck)
        return err_set(e,
                       "%s: the checkpoint does not store the scene it was written for (allowed: a "
                       "checkpoint written by inletsph)",
                       path);
    if (!strcmp(ck, now)) return ISPH_OK;
    char *bc, *bn, d[ERR_MSG_LEN] = "";
    char **lc = scene_lines(ck, &bc), **ln = scene_lines(now, &bn);
    const size_t room = ERR_MSG_LEN - 160 - strnlen(path, 300);
    const int nd = diff_pass(lc, ln, 1, d, room) + diff_pass(ln, lc, 0, d, room);
    free(lc);
    free(ln);
    free(bc);
    free(bn);
    return err_set(e,
                   "%.300s: written for another scene: %s (%d difference%s; allowed to differ: "
                   "time.t_end after the checkpoint, output.*, render.*, scene.name)",
                   path, d, nd, nd == 1 ? "" : "s");
}

/* Run state as checkpoint attributes: the counters summed over ranks (collective). */
static int state_attrs(const struct sim *m, struct snap_attrs *a, struct err_msg *e)
{
    const struct src_state *st = &m->src;
    const int nsk = st->nsink, ng = st->ngauge;
    int64_t *ci = err_malloc((size_t)(4 + nsk) * 2 * sizeof *ci), *gi = ci + 4 + nsk;
    double *cd = err_malloc((size_t)(ng + 1) * 2 * sizeof *cd), *gd = cd + ng + 1;
    ci[0] = m->n_initial, ci[1] = st->n_inflow, ci[2] = st->n_left, ci[3] = 0;
    for (int q = 0; q < nsk; q++) ci[4 + q] = st->n_sink[q];
    for (int q = 0; q < ng; q++) cd[q] = (double)st->gauge_n[q];
    cd[ng] = 0.0;
    MPI_Allreduce(ci, gi, 4 + nsk, MPI_INT64_T, MPI_SUM, m->comm);
    MPI_Allreduce(cd, gd, ng + 1, MPI_DOUBLE, MPI_SUM, m->comm);
    snap_attrs_init(a);
    char name[SNAP_NAME_LEN];
    int rc = snap_attrs_set(a, "time", m->t, "s", e);
    rc |= snap_attrs_set(a, "step", (double)m->step, "1", e);
    rc |= snap_attrs_set(a, "n_initial", (double)gi[0], "1", e);
    rc |= snap_attrs_set(a, "n_inflow", (double)gi[1], "1", e);
    rc |= snap_attrs_set(a, "n_rain", (double)st->n_rain, "1", e);
    rc |= snap_attrs_set(a, "n_left", (double)gi[2], "1", e);
    for (int q = 0; q < nsk && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "n_sink%d", q);
        rc |= snap_attrs_set(a, name, (double)gi[4 + q], "1", e);
    }
    for (int q = 0; q < ng && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "gauge_n%d", q);
        rc |= snap_attrs_set(a, name, gd[q], "1", e);
    }
    for (int q = 0; q < st->nrain && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "rain_acc%d", q);
        rc |= snap_attrs_set(a, name, st->rain[q].acc, "m3", e);
        snprintf(name, sizeof name, "rain_count%d", q);
        rc |= snap_attrs_set(a, name, (double)st->rain[q].count, "1", e);
    }
    free(ci);
    free(cd);
    return rc == ISPH_OK ? ISPH_OK : ISPH_ERR;
}

/* The state of the series' last row as checkpoint attributes. */
static int row_attrs(const struct sim *m, const struct ckpt_run *run, struct snap_attrs *a, struct err_msg *e)
{
    char name[SNAP_NAME_LEN];
    int rc = snap_attrs_set(a, "row_time", run->row_time, "s", e);
    if (rc == ISPH_OK) rc = snap_attrs_set(a, "row_inflow", run->row_inflow, "m3", e);
    if (rc == ISPH_OK) rc = snap_attrs_set(a, "row_rain", run->row_rain, "m3", e);
    for (int q = 0; q < m->src.ngauge && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "row_gauge%d", q);
        rc = snap_attrs_set(a, name, run->row_gauge[q], "m3", e);
    }
    return rc;
}

/* ---- the replay state of faces replaying interface files ---- */

#define REPLAY_TAG "[replay] "
#define REPLAY_MAX_VALUES (1 << 22) /* values a line may hold: the text is at most 16 MiB */

/* scene followed by one line REPLAY_TAG "inflow.NAME N v1 ... vN" per face replaying an
 * interface file (iface_replay_state, each value in C's hexadecimal notation, exact); a new
 * string, the same on every rank (every rank holds the same replay state). NULL: no such
 * face, the text is scene alone. */
static char *text_with_replay(const struct sim *m, const char *scene)
{
    char *out = NULL;
    size_t len = strlen(scene), cap = 0;
    for (int i = 0; i < m->src.ninflow; i++) {
        const struct iface_replay *r = m->src.inflow[i].replay;
        if (!r) continue;
        const size_t n = iface_replay_state(r, NULL);
        double *v = err_malloc(n * sizeof *v);
        iface_replay_state(r, v);
        const size_t need = len + 64 + strlen(m->sc->inflow[i].name) + 32 * n;
        if (need > cap) {
            const int first = out == NULL;
            out = err_realloc(out, cap = 2 * need);
            if (first) memcpy(out, scene, len + 1);
        }
        len += (size_t)sprintf(out + len, REPLAY_TAG "inflow.%s %zu", m->sc->inflow[i].name, n);
        for (size_t k = 0; k < n; k++) len += (size_t)sprintf(out + len, " %a", v[k]);
        out[len++] = '\n';
        out[len] = '\0';
        free(v);
    }
    return out;
}

/* The replay lines of a checkpoint's text cut off (*text keeps the scene): a pointer to the
 * first one's "inflow.NAME ...", or NULL if the text has none. */
static const char *cut_replay(char *text)
{
    if (!text) return NULL;
    char *p = text;
    if (strncmp(text, REPLAY_TAG, strlen(REPLAY_TAG))) { /* not at the start: after a newline */
        p = strstr(text, "\n" REPLAY_TAG);
        if (!p) return NULL;
        p++;
    }
    *p = '\0';
    return p + strlen(REPLAY_TAG);
}

/* The n values after name (its line of the replay lines) into *v (allocated): ISPH_OK, or
 * ISPH_ERR with *v NULL if the line is missing or malformed (*bad: 1 malformed). */
static int replay_values(const char *lines, const char *name, double **v, size_t *n, int *bad)
{
    const size_t k = strlen(name);
    *v = NULL, *bad = 0;
    const char *l = lines;
    while (l && !(!strncmp(l, name, k) && l[k] == ' ')) {
        l = strstr(l, "\n" REPLAY_TAG);
        if (l) l += 1 + strlen(REPLAY_TAG);
    }
    if (!l) return ISPH_ERR;
    char *end;
    *n = (size_t)strtoull(l + k, &end, 10);
    *bad = end == l + k || *n == 0 || *n > REPLAY_MAX_VALUES;
    if (*bad) return ISPH_ERR;
    *v = err_malloc(*n * sizeof **v);
    for (size_t i = 0; i < *n && !*bad; i++) { /* " VALUE" each, on this line */
        const char *p = end;
        const int sep = p[0] == ' ' && p[1] != ' ' && p[1] != '\n';
        if (sep) (*v)[i] = strtod(p, &end);
        *bad = !sep || end == p;
    }
    if (!*bad) *bad = *end != '\n' && *end != '\0';
    if (!*bad) return ISPH_OK;
    free(*v);
    *v = NULL;
    return ISPH_ERR;
}

/* The replay state of every face of m replaying an interface file from the checkpoint's
 * replay lines (NULL: none). ISPH_ERR naming the file and the face if one is missing (a
 * checkpoint written without it), malformed, or of another record. */
static int replay_apply(struct sim *m, const char *lines, const char *path, struct err_msg *e)
{
    for (int i = 0; i < m->src.ninflow; i++) {
        struct iface_replay *r = m->src.inflow[i].replay;
        if (!r) continue;
        const struct scene_inflow *si = &m->sc->inflow[i];
        char name[SCENE_NAME_LEN + 16], why[ERR_MSG_LEN / 2];
        snprintf(name, sizeof name, "inflow.%s", si->name);
        double *v;
        size_t n = 0;
        int bad;
        if (replay_values(lines, name, &v, &n, &bad) != ISPH_OK)
            return bad ? err_set(e, "%s: the replay state of %s is malformed", path, name)
                       : err_set(e,
                                 "%s: --restart: %s replays an interface file, and the checkpoint does not "
                                 "hold the replay's state (allowed: a checkpoint written by a run of this "
                                 "scene that keeps it, or the run from t = 0)",
                                 path, name);
        const int rc = iface_replay_restore(r, v, n, why, sizeof why);
        free(v);
        if (rc != ISPH_OK)
            return err_set(e, "%s: the replay state of %s is of another record: %s", path, name, why);
    }
    return ISPH_OK;
}

int ckpt_write(const struct sim *m, const struct ckpt_run *run, const char *path, struct err_msg *e)
{
    struct snap_attrs a;
    if (state_attrs(m, &a, e) != ISPH_OK) return ISPH_ERR; /* same on every rank */
    if (run && row_attrs(m, run, &a, e) != ISPH_OK) return ISPH_ERR;
    char *own = run ? NULL : ckpt_scene_text(m->sc, m->comm, e);
    const char *scene = run ? run->scene : own;
    char *text = scene ? text_with_replay(m, scene) : NULL;
    const int rc =
        scene ? snap_checkpoint_write_scene(path, &m->s, &a, text ? text : scene, m->comm, e) : ISPH_ERR;
    free(text);
    free(own);
    return rc;
}

static int get_attr(const struct snap_attrs *a, const char *name, double *v, struct err_msg *e)
{
    return snap_attrs_get(a, name, v, NULL, e);
}

/* The run state from the attributes a into m: time, step and the counters (their sums on
 * rank 0), and the rain generators advanced to where they were. ISPH_ERR naming the first
 * attribute missing. */
static int state_apply(struct sim *m, const struct snap_attrs *a, struct err_msg *e)
{
    struct src_state *st = &m->src;
    double v;
    char name[SNAP_NAME_LEN];
    int rc = get_attr(a, "time", &m->t, e);
    if (rc == ISPH_OK) rc = get_attr(a, "step", &v, e), m->step = (long)v;
    if (rc == ISPH_OK) rc = get_attr(a, "n_initial", &v, e), m->n_initial = m->rank == 0 ? (int64_t)v : 0;
    if (rc == ISPH_OK) rc = get_attr(a, "n_inflow", &v, e), st->n_inflow = m->rank == 0 ? (int64_t)v : 0;
    if (rc == ISPH_OK) rc = get_attr(a, "n_rain", &v, e), st->n_rain = (int64_t)v;
    if (rc == ISPH_OK) rc = get_attr(a, "n_left", &v, e), st->n_left = m->rank == 0 ? (int64_t)v : 0;
    for (int q = 0; q < st->nsink && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "n_sink%d", q);
        rc = get_attr(a, name, &v, e);
        st->n_sink[q] = m->rank == 0 ? (int64_t)v : 0;
    }
    for (int q = 0; q < st->ngauge && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "gauge_n%d", q);
        rc = get_attr(a, name, &v, e);
        st->gauge_n[q] = m->rank == 0 ? (int64_t)v : 0;
    }
    for (int q = 0; q < st->nrain && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "rain_acc%d", q);
        rc = get_attr(a, name, &st->rain[q].acc, e);
        snprintf(name, sizeof name, "rain_count%d", q);
        if (rc == ISPH_OK) rc = get_attr(a, name, &v, e);
        /* replay the drops drawn so far, so the generator continues where it was */
        st->rain[q].count = (int64_t)v;
        for (int64_t c = 0; c < st->rain[q].count * st->dim; c++) gsl_rng_uniform(st->rain[q].rng);
    }
    return rc;
}

/* The state of the series' last row from the attributes a into run. */
static int row_apply(const struct sim *m, const struct snap_attrs *a, struct ckpt_run *run, struct err_msg *e)
{
    char name[SNAP_NAME_LEN];
    int rc = get_attr(a, "row_time", &run->row_time, e);
    if (rc == ISPH_OK) rc = get_attr(a, "row_inflow", &run->row_inflow, e);
    if (rc == ISPH_OK) rc = get_attr(a, "row_rain", &run->row_rain, e);
    for (int q = 0; q < m->src.ngauge && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "row_gauge%d", q);
        rc = get_attr(a, name, &run->row_gauge[q], e);
    }
    return rc;
}

/* After the file is read: its scene against this one, t_end against its time, then the run
 * state into m, the last row into run (if given) and the replay state of the faces that
 * replay interface files. The same result on every rank (every
 * rank read the same attributes and text). */
static int ckpt_apply(struct sim *m, const struct snap_attrs *a, char *stored, const char *scene,
                      struct ckpt_run *run, const char *path, struct err_msg *e)
{
    const char *replay = cut_replay(stored);
    double t = 0;
    if (scene_check(path, stored, scene, e) != ISPH_OK) return ISPH_ERR;
    if (get_attr(a, "time", &t, e) == ISPH_OK && !(m->sc->t_end > t))
        return err_set(e,
                       "%s: time.t_end = %.9g s is not after the checkpoint's time %.9g s (allowed: a later "
                       "t_end, e.g. -P time.t_end=%.3g)",
                       path, m->sc->t_end, t, 2 * t);
    if (state_apply(m, a, e) != ISPH_OK || (run && row_apply(m, a, run, e) != ISPH_OK)) {
        char why[ERR_MSG_LEN / 2]; /* err_set must not read the text it writes */
        snprintf(why, sizeof why, "%.511s", e->text);
        return err_set(e, "%s: not a checkpoint of this scene (%s)", path, why);
    }
    return replay_apply(m, replay, path, e);
}

int ckpt_read(struct sim *m, struct ckpt_run *run, const char *path, struct err_msg *e)
{
    struct snap_attrs a;
    struct part_store in;
    char *own = run ? NULL : ckpt_scene_text(m->sc, m->comm, e), *stored = NULL;
    const char *scene = run ? run->scene : own;
    int rc = scene ? ISPH_OK : ISPH_ERR;
    part_init(&in, m->s.dim);
    /* every rank reads a slice; the particles then migrate to their owners */
    char sp[PATH_SHOWN];
    if (rc == ISPH_OK) rc = snap_checkpoint_read_scene(path, &in, &a, &stored, m->comm, e);
    if (rc == ISPH_OK && in.dim != m->s.dim)
        rc = err_set(e, "%s: checkpoint is %d-D, the scene %d-D", path_shown(path, sp), in.dim, m->s.dim);
    int bad = rc != ISPH_OK, any;
    MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, m->comm);
    if (any && !bad) err_set(e, "%s: checkpoint could not be read on another rank", path_shown(path, sp));
    if (!any) rc = ckpt_apply(m, &a, stored, scene, run, path_shown(path, sp), e);
    free(own);
    free(stored);
    if (any || rc != ISPH_OK) {
        part_free(&in);
        return ISPH_ERR;
    }
    part_free(&m->s);
    m->s = in;
    return ISPH_OK;
}
