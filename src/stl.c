/* stl.c - STL meshes (binary and ASCII) and the inside test of a closed mesh.
 *
 * Binary STL: 80-byte header, uint32 triangle count, then 50 bytes per triangle (normal,
 * three vertices as float32 little endian, uint16 attribute). A file is read as binary when
 * its size is exactly 84 + 50 n for the count n in its header; otherwise as ASCII
 * ("facet normal ... outer loop vertex x y z ... endloop endfacet"). The stored facet normal
 * is ignored: the vertex order (right-hand rule, outward) is what CAD exporters keep
 * consistent, and normals are recomputed from it.
 * Inside test: parity of the crossings of a ray in a fixed direction that no axis-aligned
 * edge or face is parallel to (Moller & Trumbore 1997 ray-triangle test). The parity is
 * right only for a closed surface, so a file is read only if every edge of its mesh is
 * shared by exactly two triangles (stl_check).
 * A file is refused before anything is allocated if it is not a regular file (a directory's
 * size is no file size) or if its triangles would not fit in this machine's memory; every
 * coordinate must be finite in the file and after scale and offset. */
#include "stl.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static struct stl_mesh *registry;
static int nreg, capreg;

/* Store triangle m->ntri (capacity already there) and widen the bounding box. */
static void put_tri(struct stl_mesh *m, const double a[3], const double b[3], const double c[3])
{
    const double *v[3] = {a, b, c};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {
            m->tri[m->ntri][i][k] = v[i][k];
            if (m->ntri == 0 && i == 0) m->lo[k] = m->hi[k] = v[i][k];
            if (v[i][k] < m->lo[k]) m->lo[k] = v[i][k];
            if (v[i][k] > m->hi[k]) m->hi[k] = v[i][k];
        }
    m->ntri++;
}

void stl_add_tri(struct stl_mesh *m, const double a[3], const double b[3], const double c[3])
{
    if (m->ntri == m->cap) { /* capacity doubles */
        m->cap = m->cap ? 2 * m->cap : 1;
        m->tri = err_realloc(m->tri, m->cap * sizeof *m->tri);
    }
    put_tri(m, a, b, c);
}

void stl_free(struct stl_mesh *m)
{
    free(m->tri);
    memset(m, 0, sizeof *m);
}

static float le_float(const unsigned char *p)
{
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t le_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* A coordinate finite in the file but not after scale and offset (both readers). */
static int scaled_bad(const char *path, size_t t, double x, double scale, double off, struct err_msg *e)
{
    return err_set(e,
                   "%s: triangle %zu: vertex coordinate %g times scale %g plus offset %g is not "
                   "a finite number (allowed: a scale and offset that keep it finite)",
                   path, t, x, scale, off);
}

/* The three vertices of binary record p (triangle t, from 1), scaled and moved into v. */
static int binary_record(const unsigned char *p, uint32_t t, double scale, const double off[3],
                         double v[3][3], const char *path, struct err_msg *e)
{
    p += 12; /* skip the normal */
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {
            const double x = (double)le_float(p + 12 * i + 4 * k);
            if (!isfinite(x))
                return err_set(e,
                               "%s: triangle %" PRIu32 ": vertex coordinate %g is not a finite "
                               "number (allowed: finite numbers)",
                               path, t, x);
            v[i][k] = x * scale + off[k];
            if (!isfinite(v[i][k])) return scaled_bad(path, t, x, scale, off[k], e);
        }
    return ISPH_OK;
}

/* Binary: cnt records after the 84-byte header, at f's position; the triangles are
 * allocated at once (cnt was checked against the file size, and is checked here against
 * the memory), then filled block by block. */
static int read_binary(FILE *f, uint32_t cnt, double scale, const double off[3], struct stl_mesh *m,
                       const char *path, struct err_msg *e)
{
    const double need = (double)cnt * sizeof *m->tri;
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0 && need > (double)pages * (double)page)
        return err_set(e,
                       "%s: %" PRIu32 " triangles need %.1f GB, more than this machine's %.1f GB "
                       "of memory (allowed: a mesh that fits)",
                       path, cnt, need * 1e-9, (double)pages * (double)page * 1e-9);
    m->tri = malloc(cnt ? (size_t)cnt * sizeof *m->tri : 1);
    if (!m->tri)
        return err_set(e, "%s: cannot allocate %.1f GB for %" PRIu32 " triangles", path, need * 1e-9, cnt);
    m->cap = cnt;
    enum { BLOCK = 1024 };
    unsigned char *rec = err_malloc(50 * BLOCK);
    int rc = ISPH_OK;
    for (uint32_t t = 0; t < cnt && rc == ISPH_OK;) {
        const uint32_t nb = cnt - t < BLOCK ? cnt - t : BLOCK;
        if (fread(rec, 50, nb, f) != nb) rc = err_set(e, "%s: cannot read STL file (short read)", path);
        for (uint32_t j = 0; j < nb && rc == ISPH_OK; j++, t++) {
            double v[3][3];
            rc = binary_record(rec + 50 * (size_t)j, t + 1, scale, off, v, path, e);
            if (rc == ISPH_OK) put_tri(m, v[0], v[1], v[2]);
        }
    }
    free(rec);
    return rc;
}

/* ASCII: every "vertex x y z" in order; three make a triangle. */
static int read_ascii(char *buf, double scale, const double off[3], struct stl_mesh *m, const char *path,
                      struct err_msg *e)
{
    double v[3][3];
    int nv = 0;
    long line = 1;
    for (char *p = buf; *p;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') {
            if (*p == '\n') line++;
            p++;
        }
        if (!*p) break;
        char *w = p;
        while (*p && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') p++;
        size_t wl = (size_t)(p - w);
        if (wl == 6 && strncmp(w, "vertex", 6) == 0) {
            for (int k = 0; k < 3; k++) {
                char *end;
                errno = 0;
                double x = strtod(p, &end);
                if (end == p || !isfinite(x))
                    return err_set(e,
                                   "%s:%ld: bad vertex coordinate (allowed: three numbers after "
                                   "'vertex')",
                                   path, line);
                v[nv][k] = x * scale + off[k];
                if (!isfinite(v[nv][k])) return scaled_bad(path, m->ntri + 1, x, scale, off[k], e);
                p = end;
            }
            if (++nv == 3) {
                stl_add_tri(m, v[0], v[1], v[2]);
                nv = 0;
            }
        }
    }
    if (nv != 0) return err_set(e, "%s: truncated ASCII STL (a facet with %d vertices)", path, nv);
    return ISPH_OK;
}

int stl_read(const char *path, double scale, const double offset[3], struct stl_mesh *m, struct err_msg *e)
{
    memset(m, 0, sizeof *m);
    FILE *f = fopen(path, "rb");
    if (!f) return err_set(e, "%s: cannot open STL file: %s", path, strerror(errno));
    struct stat st;
    int rc = ISPH_OK;
    if (fstat(fileno(f), &st) != 0)
        rc = err_set(e, "%s: cannot read STL file: %s", path, strerror(errno));
    else if (S_ISDIR(st.st_mode))
        rc = err_set(e, "%s: is a directory (allowed: an STL file)", path);
    else if (!S_ISREG(st.st_mode))
        rc = err_set(e, "%s: not a regular file (allowed: an STL file)", path);
    if (rc != ISPH_OK) {
        fclose(f);
        return rc;
    }
    const uint64_t sz = (uint64_t)st.st_size;
    unsigned char head[84];
    const size_t nhead = fread(head, 1, sz < 84 ? (size_t)sz : 84, f);
    /* binary when the size is exactly 84 + 50 x the header's count: the count is then
     * bounded by the file size, which is checked before anything is allocated */
    const uint32_t cnt = nhead == 84 ? le_u32(head + 80) : 0;
    if (nhead == 84 && sz == 84 + 50 * (uint64_t)cnt) {
        rc = read_binary(f, cnt, scale, offset, m, path, e);
    } else if (nhead >= 5 && strncmp((const char *)head, "solid", 5) == 0) {
        char *buf = sz < SIZE_MAX ? malloc((size_t)sz + 1) : NULL;
        if (!buf)
            rc = err_set(e, "%s: cannot allocate %.1f GB for the ASCII STL file", path, (double)sz * 1e-9);
        else if (fseek(f, 0, SEEK_SET) != 0 || fread(buf, 1, (size_t)sz, f) != (size_t)sz)
            rc = err_set(e, "%s: cannot read STL file (short read)", path);
        if (rc == ISPH_OK) {
            buf[sz] = '\0';
            rc = read_ascii(buf, scale, offset, m, path, e);
        }
        free(buf);
    } else {
        rc = err_set(e,
                     "%s: not an STL file (binary size %" PRIu64 " does not match 84 + 50 x count, "
                     "and no ASCII 'solid' header)",
                     path, sz);
    }
    fclose(f);
    if (rc == ISPH_OK && m->ntri == 0) rc = err_set(e, "%s: STL file has no triangles", path);
    if (rc == ISPH_OK) rc = stl_check(m, 1, path, e);
    if (rc != ISPH_OK) stl_free(m);
    return rc;
}

/* ---- closed-mesh check ----
 * Vertices are numbered by value (a file repeats each vertex in every triangle on it), each
 * triangle gives its three edges as (lower number, higher number, direction), and the
 * edges sorted by their two numbers must come in pairs. Outward also needs the two of a
 * pair to run opposite ways (a consistent orientation) and the signed volume, the sum over
 * triangles of the tetrahedra between the triangle and the box centre (divergence
 * theorem), to be positive. A triangle with a repeated vertex has no area and is left out,
 * as the sampler leaves it out. */

struct vtx {
    double x[3];
    size_t at; /* corner 3 t + i */
};
struct edge {
    size_t lo, hi; /* vertex numbers, lo < hi */
    size_t tri;
    int corner; /* runs from corner `corner` of tri to the next corner */
    int up;     /* 1 if that is from lo to hi */
};

static int cmp_vtx(const void *pa, const void *pb)
{
    const struct vtx *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (a->x[k] != b->x[k]) return a->x[k] < b->x[k] ? -1 : 1;
    return 0;
}

static int cmp_edge(const void *pa, const void *pb)
{
    const struct edge *a = pa, *b = pb;
    if (a->lo != b->lo) return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi) return a->hi < b->hi ? -1 : 1;
    return a->tri < b->tri ? -1 : a->tri > b->tri;
}

/* Vertex number of every corner (id[3 t + i]): equal coordinates, equal numbers. */
static size_t *number_vertices(const struct stl_mesh *m)
{
    const size_t nv = 3 * m->ntri;
    struct vtx *v = err_malloc(nv * sizeof *v);
    for (size_t q = 0; q < nv; q++) {
        memcpy(v[q].x, m->tri[q / 3][q % 3], sizeof v[q].x);
        v[q].at = q;
    }
    qsort(v, nv, sizeof *v, cmp_vtx);
    size_t *id = err_malloc(nv * sizeof *id), n = 0;
    for (size_t q = 0; q < nv; q++) {
        if (q > 0 && cmp_vtx(&v[q - 1], &v[q]) != 0) n++;
        id[v[q].at] = n;
    }
    free(v);
    return id;
}

/* The edges of the triangles with three distinct vertices, sorted; their count in *ne. */
static struct edge *sorted_edges(const struct stl_mesh *m, size_t *ne)
{
    size_t *id = number_vertices(m);
    struct edge *ed = err_malloc(3 * m->ntri * sizeof *ed);
    size_t n = 0;
    for (size_t t = 0; t < m->ntri; t++) {
        const size_t *c = id + 3 * t;
        if (c[0] == c[1] || c[1] == c[2] || c[2] == c[0]) continue;
        for (int i = 0; i < 3; i++) {
            const size_t a = c[i], b = c[(i + 1) % 3];
            ed[n++] = (struct edge){a < b ? a : b, a < b ? b : a, t, i, a < b};
        }
    }
    free(id);
    qsort(ed, n, sizeof *ed, cmp_edge);
    *ne = n;
    return ed;
}

/* Signed volume (m^3): positive when the vertex order gives outward normals. */
static double signed_volume(const struct stl_mesh *m)
{
    double c[3], vol = 0;
    for (int k = 0; k < 3; k++) c[k] = 0.5 * (m->lo[k] + m->hi[k]);
    for (size_t t = 0; t < m->ntri; t++) {
        double a[3], b[3], d[3];
        for (int k = 0; k < 3; k++) {
            a[k] = m->tri[t][0][k] - c[k];
            b[k] = m->tri[t][1][k] - c[k];
            d[k] = m->tri[t][2][k] - c[k];
        }
        vol += a[0] * (b[1] * d[2] - b[2] * d[1]) + a[1] * (b[2] * d[0] - b[0] * d[2]) +
               a[2] * (b[0] * d[1] - b[1] * d[0]);
    }
    return vol / 6;
}

int stl_check(const struct stl_mesh *m, int outward, const char *what, struct err_msg *e)
{
    if (m->ntri == 0) return err_set(e, "%s: mesh has no triangles", what);
    size_t ne;
    struct edge *ed = sorted_edges(m, &ne);
    int rc = ISPH_OK;
    for (size_t i = 0, j; i < ne && rc == ISPH_OK; i = j) {
        for (j = i + 1; j < ne && ed[j].lo == ed[i].lo && ed[j].hi == ed[i].hi; j++) continue;
        const double *p = m->tri[ed[i].tri][ed[i].corner], *q = m->tri[ed[i].tri][(ed[i].corner + 1) % 3];
        if (j - i != 2)
            rc = err_set(e,
                         "%s: mesh not closed: the edge (%g, %g, %g)-(%g, %g, %g) m belongs to %zu "
                         "triangle%s, triangle %zu among them (allowed: a closed surface, every edge "
                         "shared by exactly two triangles)",
                         what, p[0], p[1], p[2], q[0], q[1], q[2], j - i, j - i == 1 ? "" : "s",
                         ed[i].tri + 1);
        else if (outward && ed[i].up == ed[i + 1].up)
            rc = err_set(e,
                         "%s: mesh not consistently oriented: the edge (%g, %g, %g)-(%g, %g, %g) m runs "
                         "the same way in triangles %zu and %zu (allowed: each edge run once each way, "
                         "the vertex order giving the outward normal)",
                         what, p[0], p[1], p[2], q[0], q[1], q[2], ed[i].tri + 1, ed[i + 1].tri + 1);
    }
    free(ed);
    if (rc != ISPH_OK || !outward) return rc;
    const double vol = signed_volume(m);
    if (vol < 0)
        return err_set(e,
                       "%s: mesh inside out: signed volume %.4g m^3 (the vertex order of each "
                       "triangle gives its outward normal by the right-hand rule, counterclockwise "
                       "seen from outside; allowed: every triangle's vertices in the other order)",
                       what, vol);
    if (!(vol > 0)) return err_set(e, "%s: mesh encloses no volume (signed volume %g m^3)", what, vol);
    return ISPH_OK;
}

int stl_register(struct stl_mesh *m)
{
    if (nreg == capreg) {
        capreg = capreg ? 2 * capreg : 16;
        registry = err_realloc(registry, (size_t)capreg * sizeof *registry);
    }
    registry[nreg] = *m;
    memset(m, 0, sizeof *m);
    return nreg++;
}

const struct stl_mesh *stl_get(int handle) { return handle >= 0 && handle < nreg ? &registry[handle] : NULL; }

/* Moller-Trumbore: does the ray o + t d (t > 0) cross triangle v? */
static int ray_hits(const double o[3], const double d[3], const double v[3][3])
{
    double e1[3], e2[3], p[3], q[3], s[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = v[1][k] - v[0][k];
        e2[k] = v[2][k] - v[0][k];
        s[k] = o[k] - v[0][k];
    }
    p[0] = d[1] * e2[2] - d[2] * e2[1];
    p[1] = d[2] * e2[0] - d[0] * e2[2];
    p[2] = d[0] * e2[1] - d[1] * e2[0];
    double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (det == 0.0) return 0;
    double inv = 1.0 / det;
    double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) * inv;
    if (u < 0.0 || u > 1.0) return 0;
    q[0] = s[1] * e1[2] - s[2] * e1[1];
    q[1] = s[2] * e1[0] - s[0] * e1[2];
    q[2] = s[0] * e1[1] - s[1] * e1[0];
    double w = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv;
    if (w < 0.0 || u + w > 1.0) return 0;
    double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv;
    return t > 0.0;
}

int stl_inside(const struct stl_mesh *m, const double x[3])
{
    if (!m) return 0;
    for (int k = 0; k < 3; k++)
        if (!(x[k] > m->lo[k] && x[k] < m->hi[k])) return 0;
    /* irrational-ish direction: never parallel to an axis-aligned face or edge, so a lattice
     * point does not graze a shared edge */
    static const double d[3] = {1.0, 0.41421356237309503, 0.23205080756887719}; /* 1, sqrt2-1, sqrt3-1.5 */
    int in = 0;
    for (size_t t = 0; t < m->ntri; t++) in ^= ray_hits(x, d, (const double(*)[3])m->tri[t]);
    return in;
}

int stl_write_binary(const char *path, const struct stl_mesh *m, struct err_msg *e)
{
    FILE *f = fopen(path, "wb");
    if (!f) return err_set(e, "%s: cannot open for writing: %s", path, strerror(errno));
    unsigned char hdr[84] = "inletsph binary STL";
    uint32_t n = (uint32_t)m->ntri;
    for (int i = 0; i < 4; i++) hdr[80 + i] = (unsigned char)(n >> (8 * i));
    fwrite(hdr, 1, 84, f);
    for (size_t t = 0; t < m->ntri; t++) {
        unsigned char rec[50] = {0};
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                float v = (float)m->tri[t][i][k];
                memcpy(rec + 12 + 12 * i + 4 * k, &v, 4); /* little endian host (x86) */
            }
        fwrite(rec, 1, 50, f);
    }
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) return err_set(e, "%s: cannot write", path);
    return ISPH_OK;
}
