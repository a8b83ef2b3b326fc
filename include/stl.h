#ifndef ISPH_STL_H
#define ISPH_STL_H
/* Triangle meshes of solids: STL files (binary and ASCII) read into metres, and meshes built
 * in memory (the tapered entrance's wedge). Kept in a process-wide registry so that a scene
 * (a flat struct) refers to a mesh by a small integer handle. */
#include <stddef.h>

#include "errors.h"

struct stl_mesh {
    size_t ntri, cap;    /* triangles, and room for them */
    double (*tri)[3][3]; /* vertices (m); order gives the outward normal (right-hand rule) */
    double lo[3], hi[3]; /* bounding box (m) */
};

/* Read an STL file (binary or ASCII, told apart by size and the "solid"/"facet" words),
 * scale every coordinate by `scale` (file unit -> m), then add `offset` (m). Returns ISPH_OK,
 * or ISPH_ERR with "PATH: what is wrong" in e (missing file, a directory or other non-regular
 * file, truncated, a NaN or infinite coordinate, more triangles than memory holds, no
 * triangles, a mesh not closed and outward as stl_check(m, 1) requires: the scene reference
 * says "closed, fluid outside", and a file wound inside out or inconsistently is a broken
 * export the user should know about, although the sampler would orient faces by the inside
 * test). */
int stl_read(const char *path, double scale, const double offset[3], struct stl_mesh *m, struct err_msg *e);
/* Check that m is closed: every edge (between vertices of equal coordinates) shared by
 * exactly two triangles, triangles with a repeated vertex left out. With `outward`, also
 * each edge run once each way and a positive signed volume (the vertex order gives the
 * outward normal). Returns ISPH_OK, or ISPH_ERR with "WHAT: what is wrong" in e. */
int stl_check(const struct stl_mesh *m, int outward, const char *what, struct err_msg *e);
/* Append one triangle (m). */
void stl_add_tri(struct stl_mesh *m, const double a[3], const double b[3], const double c[3]);
void stl_free(struct stl_mesh *m);
/* Move m into the registry (m is emptied); returns its handle (>= 0). */
int stl_register(struct stl_mesh *m);
/* Mesh of a handle, or NULL. */
const struct stl_mesh *stl_get(int handle);
/* 1 if x lies inside the closed mesh (parity of crossings of a ray), else 0. */
int stl_inside(const struct stl_mesh *m, const double x[3]);
/* Write m as a binary STL (tests, and to export generated meshes). */
int stl_write_binary(const char *path, const struct stl_mesh *m, struct err_msg *e);

#endif
