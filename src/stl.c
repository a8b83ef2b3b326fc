/* stl.c - STL meshes (binary and ASCII) and the inside test of a closed mesh.
 *
 * Binary STL: 80-byte header, uint32 triangle count, then 50 bytes per triangle (normal,
 * three vertices as float32 little endian, uint16 attribute). A file is read as binary when
 * its size is exactly 84 + 50 n for the count n in its header; otherwise as ASCII
 * ("facet normal ... outer loop vertex x y z ... endloop endfacet"). The stored facet normal
 * is ignored: the vertex order (right-hand rule, outward) is what CAD exporters keep
 * consistent, and normals are recomputed from it.
 * Inside test: parity of the crossings of a ray in a fixed direction that no axis-aligned
 * edge or face is parallel to (Moller & Trumbore 1997 ray-triangle test). */
#include "stl.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static struct stl_mesh *registry;
static int nreg, capreg;

void stl_add_tri(struct stl_mesh *m, const double a[3], const double b[3], const double c[3])
{
    if ((m->ntri & (m->ntri - 1)) == 0) /* capacity doubles at powers of two */
        m->tri = err_realloc(m->tri, (m->ntri ? 2 * m->ntri : 1) * sizeof *m->tri);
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

static int read_binary(const unsigned char *buf, size_t n, double scale, const double off[3],
                       struct stl_mesh *m)
{
    uint32_t cnt = (uint32_t)buf[80] | (uint32_t)buf[81] << 8 | (uint32_t)buf[82] << 16 |
                   (uint32_t)buf[83] << 24;
    (void)n;
    for (uint32_t t = 0; t < cnt; t++) {
        const unsigned char *p = buf + 84 + 50 * (size_t)t + 12; /* skip the normal */
        double v[3][3];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) v[i][k] = (double)le_float(p + 12 * i + 4 * k) * scale + off[k];
        stl_add_tri(m, v[0], v[1], v[2]);
    }
    return 0;
}

/* ASCII: every "vertex x y z" in order; three make a triangle. */
static int read_ascii(char *buf, double scale, const double off[3], struct stl_mesh *m,
                      const char *path, struct err_msg *e)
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
                    return err_set(e, "%s:%ld: bad vertex coordinate (allowed: three numbers after "
                                      "'vertex')", path, line);
                v[nv][k] = x * scale + off[k];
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

int stl_read(const char *path, double scale, const double offset[3], struct stl_mesh *m,
             struct err_msg *e)
{
    memset(m, 0, sizeof *m);
    FILE *f = fopen(path, "rb");
    if (!f) return err_set(e, "%s: cannot open STL file: %s", path, strerror(errno));
    if (fseek(f, 0, SEEK_END) != 0) {
        fclose(f);
        return err_set(e, "%s: cannot read STL file", path);
    }
    long sz = ftell(f);
    rewind(f);
    if (sz < 0) {
        fclose(f);
        return err_set(e, "%s: cannot read STL file", path);
    }
    unsigned char *buf = err_malloc((size_t)sz + 1);
    size_t got = fread(buf, 1, (size_t)sz, f);
    fclose(f);
    if (got != (size_t)sz) {
        free(buf);
        return err_set(e, "%s: cannot read STL file (short read)", path);
    }
    buf[sz] = '\0';
    int rc = ISPH_OK;
    int binary = 0;
    if (sz >= 84) {
        uint32_t cnt = (uint32_t)buf[80] | (uint32_t)buf[81] << 8 | (uint32_t)buf[82] << 16 |
                       (uint32_t)buf[83] << 24;
        binary = (uint64_t)sz == 84 + 50 * (uint64_t)cnt;
    }
    if (binary) {
        read_binary(buf, (size_t)sz, scale, offset, m);
    } else if (sz >= 5 && strncmp((char *)buf, "solid", 5) == 0) {
        rc = read_ascii((char *)buf, scale, offset, m, path, e);
    } else {
        rc = err_set(e, "%s: not an STL file (binary size %ld does not match 84 + 50 x count, "
                        "and no ASCII 'solid' header)", path, sz);
    }
    free(buf);
    if (rc == ISPH_OK && m->ntri == 0) rc = err_set(e, "%s: STL file has no triangles", path);
    if (rc != ISPH_OK) stl_free(m);
    return rc;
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

const struct stl_mesh *stl_get(int handle)
{
    return handle >= 0 && handle < nreg ? &registry[handle] : NULL;
}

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
