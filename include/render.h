#ifndef ISPH_RENDER_H
#define ISPH_RENDER_H
/* Off-screen frames: water particles as shaded sprites coloured by a field, solids
 * as semi-transparent boundary points, a colour bar and a caption, drawn through OSMesa (no
 * X server, no GPU) and written as PNG. Under MPI the owned particles are gathered to rank 0
 * and drawn there (see src/render.c for the steps and the cost). */
#include <mpi.h>
#include <stddef.h>
#include <stdint.h>

#include "boundary.h"
#include "errors.h"
#include "particles.h"
#include "scene.h"

/* Background colour of every frame (RGB 0..255): what a pixel with nothing on it holds. */
#define RENDER_BG_R 24
#define RENDER_BG_G 26
#define RENDER_BG_B 32
/* Colour and opacity of the solids' boundary points. */
#define RENDER_SOLID_R 205
#define RENDER_SOLID_G 205
#define RENDER_SOLID_B 215
#define RENDER_SOLID_ALPHA 0.35

struct render_camera {
    char name[16];            /* side, top, iso or custom: frame file prefix */
    double eye[3], target[3]; /* (m) */
    double up[3];             /* direction, not parallel to target - eye */
    double fov;               /* vertical field of view (degrees) */
};

/* Everything fixed for a whole run, derived from the scene. */
struct render_view {
    int width, height; /* px */
    int field, cmap;   /* enum render_field, enum render_colormap */
    double vmin, vmax; /* colour range in the field's SI unit (vmax > vmin) */
    double point_size; /* water sprite diameter (px) */
    double solid_size; /* boundary point diameter (px) */
    int solids;        /* draw the boundary points */
    int ncam;
    struct render_camera cam[RCAM_N];
    double lo[3], hi[3]; /* domain box (m): presets are framed on it, clip planes from it */
    char scene[SCENE_NAME_LEN];
    const char *label; /* field name and unit for the colour bar, e.g. "speed m/s" */
};

/* Particles gathered on rank 0, sorted by id. */
struct render_cloud {
    size_t n, cap;
    double *pos; /* 3 per particle (m) */
    float *val;  /* colour field (SI unit of the field) */
    int64_t *id;
};

struct render_ctx; /* an OSMesa context with its colour buffer */

/* Cameras, range, sizes from sc (presets framed on the domain box); nranks sets the
 * automatic range of color_by = rank. Returns ISPH_OK. */
int render_view_init(struct render_view *v, const struct scene *sc, double dx, int nranks);
/* Value of field (enum render_field) for owned particle i of s on rank `rank`. */
double render_field_value(const struct part_store *s, size_t i, int field, int rank);
/* Map t in [0, 1] (clamped) to RGB with colour map cmap. */
void render_colormap(int cmap, double t, unsigned char rgb[3]);

/* Gather n particles of this rank (positions, values, ids) into c on rank 0, sorted by id, so
 * the frame does not depend on the rank count (collective; c untouched on other ranks). */
void render_gather(size_t n, const double *pos, const float *val, const int64_t *id, MPI_Comm comm,
                   struct render_cloud *c);
void render_cloud_free(struct render_cloud *c);

/* OSMesa context for w x h frames. NULL with a message in e if OSMesa fails. */
struct render_ctx *render_open(int w, int h, struct err_msg *e);
void render_close(struct render_ctx *r);
/* Draw one frame of view v through camera cam: water c, nbp boundary points bp (3 per point,
 * m; may be 0), caption with simulated time t (s). rgb receives width x height x 3 bytes,
 * rows top first. ISPH_ERR with a message if the size differs from the context's. */
int render_draw(struct render_ctx *r, const struct render_view *v, int cam, const struct render_cloud *c,
                size_t nbp, const double *bp, double t, unsigned char *rgb, struct err_msg *e);

/* 8-bit RGB PNG (libpng), written to PATH.tmp and renamed. ISPH_ERR naming the file. */
int render_png_write(const char *path, int w, int h, const unsigned char *rgb, struct err_msg *e);
/* Decode an 8-bit RGB or RGBA PNG into *rgb (malloc'd, w x h x 3, rows top first). */
int render_png_read(const char *path, int *w, int *h, unsigned char **rgb, struct err_msg *e);

/* Frames during a run (or from snapshots): the view, the context on rank 0, timers. */
struct render_series {
    struct render_view view;
    struct render_ctx *ctx;    /* rank 0 only */
    struct render_cloud cloud; /* rank 0 only */
    unsigned char *rgb;        /* rank 0 only */
    const struct bnd_points *bp;
    char dir[1024];                 /* folder of the PNG files */
    long next_index;                /* number of the next frame file */
    int nframes;                    /* frame times drawn (each with every camera) */
    double t_last;                  /* simulated time of the last frame (s) */
    double s_gather, s_draw, s_png; /* wall seconds spent */
    size_t n_last;                  /* particles in the last frame */
};

/* Prepare frames of sc into folder dir (created) with boundary points bp (may be NULL);
 * first_index numbers the first file. Collective; ISPH_ERR on every rank if OSMesa or the
 * folder fails on rank 0. */
int render_series_open(struct render_series *rs, const struct scene *sc, double dx,
                       const struct bnd_points *bp, const char *dir, long first_index, MPI_Comm comm,
                       struct err_msg *e);
/* Draw the owned particles of s at time t with every camera into DIR/CAM_NNNNNN.png
 * (collective). ISPH_ERR on every rank if writing fails on rank 0. */
int render_series_frame(struct render_series *rs, const struct part_store *s, double t, MPI_Comm comm,
                        struct err_msg *e);
/* One line with the cost per frame (rank 0 prints). */
void render_series_report(const struct render_series *rs, int rank);
void render_series_close(struct render_series *rs);

#endif
