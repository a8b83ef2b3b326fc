/* render.c - off-screen frames through OSMesa, PNG through libpng.
 *
 * A frame of a run on any number of ranks:
 *   1. every rank computes the colour field of its owned particles (speed, pressure, nu_t,
 *      height or its rank); no halo is needed;
 *   2. MPI_Gather of the counts, then MPI_Gatherv of positions (3 doubles), values (float)
 *      and ids (int64) to rank 0: 36 bytes per particle per frame;
 *   3. rank 0 sorts by id, so the draw order, and with it every pixel where sprites overlap,
 *      is the same whatever the rank count and whoever owns which particle;
 *   4. rank 0 draws with OSMesa (llvmpipe: the CPU), adds the colour bar and the caption in
 *      software, and writes one PNG per camera; the other ranks wait at the next collective.
 * Cost on rank 0: 36 N bytes of memory for the gathered cloud, O(N log N) for the sort, and
 * the draw; the other ranks idle during the draw. Depth compositing of per-rank images
 * would spread the draw but needs a depth-buffer exchange; not done (docs/rendering.md).
 *
 * The scene is drawn with fixed-function GL of the compatibility profile: water as point
 * sprites with a sphere-shading texture, sized by distance (depth tested, so nearer
 * particles hide farther ones), then the boundary points blended at RENDER_SOLID_ALPHA without depth writes, so
 * solids show as veils through which the water stays visible. */
#include "render.h"

#define GL_GLEXT_PROTOTYPES /* glPointParameterfv (GL 1.4) */
#include <GL/gl.h>
#include <GL/osmesa.h>
#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "font5x7.h"
#include "path.h"

#define SPRITE_TEX 32            /* sprite texture size (texels) */
#define DEG 0.017453292519943295 /* radians per degree */
#define FRAME_MARGIN 1.08        /* presets: room around the domain box */
#define BAR_FRACTION 0.2         /* presets: right part of the image kept for the colour bar */
#define TOP_FRACTION 0.10        /* presets: top part kept for the caption */

struct render_ctx {
    OSMesaContext ctx;
    int w, h;
    unsigned char *buf; /* RGBA, rows bottom-up (OSMesa's order) */
    GLuint sprite;
};

static double wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* ---------------------------------------------------------------- vectors */

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static void unit3(double *a)
{
    double l = sqrt(dot3(a, a));
    if (l > 0)
        for (int k = 0; k < 3; k++) a[k] /= l;
}

/* Camera basis: forward f (eye to target), right r, true up u. */
static void cam_basis(const struct render_camera *c, double f[3], double r[3], double u[3])
{
    for (int k = 0; k < 3; k++) f[k] = c->target[k] - c->eye[k];
    unit3(f);
    cross3(f, c->up, r);
    unit3(r);
    cross3(r, f, u);
}

/* ---------------------------------------------------------------- view */

/* Preset camera looking along dir with up, framed so that the domain box fills the image
 * left of the colour bar and below the caption. */
static void frame_preset(struct render_camera *c, const char *name, const double dir[3], const double up[3],
                         double fov, const struct render_view *v)
{
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->fov = fov;
    double ctr[3], f[3] = {dir[0], dir[1], dir[2]}, r[3], u[3];
    unit3(f);
    cross3(f, up, r);
    unit3(r);
    cross3(r, f, u);
    double ax = 0, ay = 0, az = 0;
    for (int k = 0; k < 3; k++) ctr[k] = 0.5 * (v->lo[k] + v->hi[k]);
    for (int m = 0; m < 8; m++) {
        double p[3];
        for (int k = 0; k < 3; k++) p[k] = ((m >> k) & 1 ? v->hi[k] : v->lo[k]) - ctr[k];
        ax = fmax(ax, fabs(dot3(p, r)));
        ay = fmax(ay, fabs(dot3(p, u)));
        az = fmax(az, fabs(dot3(p, f)));
    }
    const double aspect = (double)v->width / v->height;
    const double tn = tan(0.5 * c->fov * DEG);
    const double fx = 1.0 - BAR_FRACTION, fy = 1.0 - TOP_FRACTION; /* usable fractions */
    double d = FRAME_MARGIN * fmax(ay / (tn * fy), ax / (tn * aspect * fx));
    if (!(d > 0)) d = 1.0;
    /* shift the camera so the box sits left of the bar and below the caption */
    const double sx = BAR_FRACTION * tn * aspect * d, sy = TOP_FRACTION * tn * d;
    for (int k = 0; k < 3; k++) {
        c->target[k] = ctr[k] + sx * r[k] + sy * u[k];
        c->eye[k] = c->target[k] - (d + az) * f[k];
        c->up[k] = u[k];
    }
}

int render_view_init(struct render_view *v, const struct scene *sc, double dx, int nranks)
{
    memset(v, 0, sizeof *v);
    v->width = sc->render_width;
    v->height = sc->render_height;
    v->field = sc->render_color_by;
    v->cmap = sc->render_colormap;
    v->solids = sc->render_solids;
    memcpy(v->lo, sc->lo, sizeof v->lo);
    memcpy(v->hi, sc->hi, sizeof v->hi);
    if (sc->dim == 2) v->lo[2] = v->hi[2] = 0.0;
    snprintf(v->scene, sizeof v->scene, "%s", sc->name);
    /* automatic range: fixed for the whole run from the scene, so frames do not flicker */
    const int vert = scene_vertical_axis(sc);
    const double H = sc->hi[vert] - sc->lo[vert];
    const double g = sqrt(dot3(sc->gravity, sc->gravity));
    const double U = fmax(sqrt(2.0 * g * H), sc->v_ref);
    static const char *const LABEL[] = {"speed m/s", "pressure Pa", "nu_t m2/s", "height m", "rank"};
    v->label = LABEL[v->field];
    if (sc->render_max > sc->render_min) {
        v->vmin = sc->render_min;
        v->vmax = sc->render_max;
    } else {
        v->vmin = 0.0;
        switch (v->field) {
        case RFIELD_SPEED:
            v->vmax = U;
            break;
        case RFIELD_PRESSURE:
            v->vmax = sc->rho0 * g * H;
            break;
        case RFIELD_NUT: { /* (Cs Delta)^2 |S| with |S| ~ U / h */
            const double h = sc->h_factor * dx, D = sc->delta_factor * h;
            v->vmax = sc->cs * sc->cs * D * D * U / h;
            break;
        }
        case RFIELD_HEIGHT:
            v->vmin = sc->lo[vert], v->vmax = sc->hi[vert];
            break;
        case RFIELD_RANK:
            v->vmax = nranks > 1 ? nranks - 1 : 1;
            break;
        }
        if (!(v->vmax > v->vmin)) v->vmax = v->vmin + 1.0;
    }
    /* presets: 2-D scenes live in the x-y plane with y up, 3-D scenes have z up */
    const int d3 = sc->dim == 3;
    for (int k = 0; k < RCAM_N; k++) {
        if (!(sc->render_cameras & (1u << k))) continue;
        struct render_camera *c = &v->cam[v->ncam++];
        if (k == RCAM_SIDE) {
            const double f2[3] = {0, 0, -1}, u2[3] = {0, 1, 0}, f3[3] = {0, 1, 0}, u3[3] = {0, 0, 1};
            frame_preset(c, "side", d3 ? f3 : f2, d3 ? u3 : u2, sc->cam_fov, v);
        } else if (k == RCAM_TOP) {
            const double f2[3] = {0, -1, 0}, u2[3] = {0, 0, -1}, f3[3] = {0, 0, -1}, u3[3] = {0, 1, 0};
            frame_preset(c, "top", d3 ? f3 : f2, d3 ? u3 : u2, sc->cam_fov, v);
        } else if (k == RCAM_ISO) {
            const double f2[3] = {0.45, -0.3, -1}, u2[3] = {0, 1, 0}, f3[3] = {1, 1.2, -0.9},
                         u3[3] = {0, 0, 1};
            frame_preset(c, "iso", d3 ? f3 : f2, d3 ? u3 : u2, sc->cam_fov, v);
        } else {
            snprintf(c->name, sizeof c->name, "custom");
            memcpy(c->eye, sc->cam_eye, sizeof c->eye);
            memcpy(c->target, sc->cam_target, sizeof c->target);
            memcpy(c->up, sc->cam_up, sizeof c->up);
        }
        c->fov = sc->cam_fov;
    }
    v->point_size = sc->render_point_size;
    if (!(v->point_size > 0)) {
        /* dx (slightly more, so a lattice shows no gaps) as seen at the first camera's target */
        const struct render_camera *c = &v->cam[0];
        double d[3];
        for (int k = 0; k < 3; k++) d[k] = c->target[k] - c->eye[k];
        const double px_per_m = v->height / (2.0 * sqrt(dot3(d, d)) * tan(0.5 * c->fov * DEG));
        v->point_size = fmax(2.0, fmin(64.0, 1.15 * dx * px_per_m));
    }
    v->solid_size =
        fmax(1.0, 0.5 * v->point_size); /* boundary points lie dx/2 apart: one veil, not several */
    return ISPH_OK;
}

double render_field_value(const struct part_store *s, size_t i, int field, int rank)
{
    const double *vv = s->vel + 3 * i;
    switch (field) {
    case RFIELD_SPEED:
        return sqrt(dot3(vv, vv));
    case RFIELD_PRESSURE:
        return s->pres[i];
    case RFIELD_NUT:
        return s->nut[i];
    case RFIELD_HEIGHT:
        return s->pos[3 * i + (s->dim - 1)];
    default:
        return rank;
    }
}

/* ---------------------------------------------------------------- colour maps */

/* viridis sampled at 17 points (matplotlib's table, rounded to 8 bits) */
static const unsigned char VIRIDIS[17][3] = {
    {68, 1, 84},    {72, 24, 106},  {71, 45, 123},  {66, 64, 134},  {59, 82, 139},  {51, 99, 141},
    {44, 114, 142}, {38, 130, 142}, {33, 145, 140}, {31, 160, 136}, {40, 174, 128}, {63, 188, 115},
    {94, 201, 98},  {132, 212, 75}, {173, 220, 48}, {216, 226, 25}, {253, 231, 37},
};
static const unsigned char JET[9][3] = {
    {0, 0, 128},   {0, 0, 255},   {0, 128, 255}, {0, 255, 255}, {128, 255, 128},
    {255, 255, 0}, {255, 128, 0}, {255, 0, 0},   {128, 0, 0},
};

void render_colormap(int cmap, double t, unsigned char rgb[3])
{
    if (!(t > 0)) t = 0; /* NaN too */
    if (t > 1) t = 1;
    if (cmap == RCMAP_GRAY) {
        rgb[0] = rgb[1] = rgb[2] = (unsigned char)lrint(40 + 215 * t);
        return;
    }
    const unsigned char(*tab)[3] = cmap == RCMAP_JET ? JET : VIRIDIS;
    const int n = cmap == RCMAP_JET ? 9 : 17;
    double x = t * (n - 1);
    int i = (int)x;
    if (i >= n - 1) i = n - 2;
    double a = x - i;
    for (int k = 0; k < 3; k++) rgb[k] = (unsigned char)lrint((1 - a) * tab[i][k] + a * tab[i + 1][k]);
}

/* ---------------------------------------------------------------- gather */

void render_cloud_free(struct render_cloud *c)
{
    free(c->pos);
    free(c->val);
    free(c->id);
    memset(c, 0, sizeof *c);
}

static void cloud_reserve(struct render_cloud *c, size_t n)
{
    if (n <= c->cap) return;
    size_t cap = c->cap ? c->cap : 1024;
    while (cap < n) cap *= 2;
    c->pos = err_realloc(c->pos, 3 * cap * sizeof *c->pos);
    c->val = err_realloc(c->val, cap * sizeof *c->val);
    c->id = err_realloc(c->id, cap * sizeof *c->id);
    c->cap = cap;
}

static const int64_t *sort_ids; /* qsort has no context argument */
static int by_id(const void *a, const void *b)
{
    int64_t x = sort_ids[*(const size_t *)a], y = sort_ids[*(const size_t *)b];
    return (x > y) - (x < y);
}

void render_gather(size_t n, const double *pos, const float *val, const int64_t *id, MPI_Comm comm,
                   struct render_cloud *c)
{
    int rank, nr;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &nr);
    if (n > (size_t)(INT32_MAX / 3))
        err_fatal("render: %zu particles on one rank exceed MPI_Gatherv's int counts", n);
    int cnt = (int)n;
    int *counts = NULL, *displ = NULL, *c3 = NULL, *d3 = NULL;
    size_t total = 0;
    if (rank == 0) {
        counts = err_calloc((size_t)nr, sizeof *counts);
        displ = err_calloc((size_t)nr, sizeof *displ);
        c3 = err_calloc((size_t)nr, sizeof *c3);
        d3 = err_calloc((size_t)nr, sizeof *d3);
    }
    err_mpi(MPI_Gather(&cnt, 1, MPI_INT, counts, 1, MPI_INT, 0, comm));
    if (rank == 0) {
        for (int r = 0; r < nr; r++) {
            if (total + (size_t)counts[r] > (size_t)(INT32_MAX / 3))
                err_fatal("render: %zu particles exceed MPI_Gatherv's int displacements", total + counts[r]);
            displ[r] = (int)total;
            c3[r] = 3 * counts[r];
            d3[r] = 3 * displ[r];
            total += (size_t)counts[r];
        }
        cloud_reserve(c, total + 1);
    }
    /* gathered into the tail of spare arrays first, then permuted by id into c */
    double *gp = rank == 0 ? err_malloc(3 * (total + 1) * sizeof *gp) : NULL;
    float *gv = rank == 0 ? err_malloc((total + 1) * sizeof *gv) : NULL;
    int64_t *gi = rank == 0 ? err_malloc((total + 1) * sizeof *gi) : NULL;
    err_mpi(MPI_Gatherv(pos, 3 * cnt, MPI_DOUBLE, gp, c3, d3, MPI_DOUBLE, 0, comm));
    err_mpi(MPI_Gatherv(val, cnt, MPI_FLOAT, gv, counts, displ, MPI_FLOAT, 0, comm));
    err_mpi(MPI_Gatherv(id, cnt, MPI_INT64_T, gi, counts, displ, MPI_INT64_T, 0, comm));
    if (rank == 0) {
        size_t *ord = err_malloc((total + 1) * sizeof *ord);
        for (size_t i = 0; i < total; i++) ord[i] = i;
        sort_ids = gi;
        qsort(ord, total, sizeof *ord, by_id);
        for (size_t k = 0; k < total; k++) {
            size_t i = ord[k];
            memcpy(c->pos + 3 * k, gp + 3 * i, 3 * sizeof *gp);
            c->val[k] = gv[i];
            c->id[k] = gi[i];
        }
        c->n = total;
        free(ord);
    }
    free(gp);
    free(gv);
    free(gi);
    free(counts);
    free(displ);
    free(c3);
    free(d3);
}

/* ---------------------------------------------------------------- OSMesa */

struct render_ctx *render_open(int w, int h, struct err_msg *e)
{
    struct render_ctx *r = err_calloc(1, sizeof *r);
    r->w = w;
    r->h = h;
    r->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!r->ctx) {
        free(r);
        err_set(e, "render: OSMesaCreateContextExt failed (is libosmesa6 installed?)");
        return NULL;
    }
    r->buf = err_malloc((size_t)w * (size_t)h * 4);
    if (!OSMesaMakeCurrent(r->ctx, r->buf, GL_UNSIGNED_BYTE, w, h)) {
        OSMesaDestroyContext(r->ctx);
        free(r->buf);
        free(r);
        err_set(e, "render: OSMesaMakeCurrent failed for %d x %d px", w, h);
        return NULL;
    }
    /* sprite: a lit sphere seen from the front; shade 1 over the middle, so the centre
     * pixel of a particle carries exactly its colour-map colour */
    static unsigned char tex[SPRITE_TEX * SPRITE_TEX * 4];
    for (int j = 0; j < SPRITE_TEX; j++)
        for (int i = 0; i < SPRITE_TEX; i++) {
            double x = (i + 0.5) / (SPRITE_TEX / 2) - 1, y = (j + 0.5) / (SPRITE_TEX / 2) - 1;
            double r2 = x * x + y * y;
            unsigned char *t = tex + 4 * (j * SPRITE_TEX + i);
            if (r2 > 1.0) {
                t[0] = t[1] = t[2] = t[3] = 0;
                continue;
            }
            /* light from the upper left, towards the viewer; y runs up in texture space */
            double nz = sqrt(1.0 - r2), lam = (-0.35 * x + 0.35 * y + 0.87 * nz);
            double s = r2 < 0.04 ? 1.0 : fmin(1.0, 0.35 + 0.68 * fmax(0.0, lam));
            t[0] = t[1] = t[2] = (unsigned char)lrint(255 * s);
            t[3] = 255;
        }
    glGenTextures(1, &r->sprite);
    glBindTexture(GL_TEXTURE_2D, r->sprite);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, SPRITE_TEX, SPRITE_TEX, 0, GL_RGBA, GL_UNSIGNED_BYTE, tex);
    if (glGetError() != GL_NO_ERROR) {
        render_close(r);
        err_set(e, "render: OpenGL error while creating the sprite texture");
        return NULL;
    }
    return r;
}

void render_close(struct render_ctx *r)
{
    if (!r) return;
    OSMesaDestroyContext(r->ctx);
    free(r->buf);
    free(r);
}

/* Column-major 4x4 matrices for glLoadMatrixd: perspective and look-at (as gluPerspective,
 * gluLookAt, which need GLU). The view is taken relative to `origin`, so vertices can be
 * floats close to 0 without losing precision in a large domain. */
static void set_matrices(const struct render_camera *c, double aspect, double znear, double zfar,
                         const double origin[3])
{
    double f[3], r[3], u[3];
    cam_basis(c, f, r, u);
    const double ft = 1.0 / tan(0.5 * c->fov * DEG);
    double P[16] = {0};
    P[0] = ft / aspect;
    P[5] = ft;
    P[10] = (zfar + znear) / (znear - zfar);
    P[11] = -1.0;
    P[14] = 2.0 * zfar * znear / (znear - zfar);
    double e[3];
    for (int k = 0; k < 3; k++) e[k] = c->eye[k] - origin[k];
    double M[16] = {r[0], u[0], -f[0], 0, r[1],        u[1],        -f[1],      0,
                    r[2], u[2], -f[2], 0, -dot3(r, e), -dot3(u, e), dot3(f, e), 1};
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(P);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(M);
}

static void draw_overlay(const struct render_view *v, const struct render_camera *cam, double t,
                         unsigned char *rgb)
{
    const int W = v->width, H = v->height;
    const int s = H >= 600 ? 3 : H >= 300 ? 2 : 1; /* font scale */
    const unsigned char ink[3] = {235, 235, 235};
    char cap[160];
    snprintf(cap, sizeof cap, "%s  t = %.4f s  (%s)", v->scene, t, cam->name);
    font5x7_draw(rgb, W, H, 4 * s, 4 * s, cap, s, ink);
    /* colour bar at the right: max at the top; labels left of it */
    const int bw = 6 * s, bh = (int)(0.6 * H), x1 = W - 6 * s, x0 = x1 - bw;
    const int y0 = (int)(0.25 * H), y1 = y0 + bh;
    for (int y = y0; y < y1 && y < H; y++) {
        unsigned char c[3];
        render_colormap(v->cmap, 1.0 - (double)(y - y0) / (bh - 1), c);
        for (int x = x0; x < x1; x++) memcpy(rgb + 3 * ((size_t)y * W + x), c, 3);
    }
    char lab[32];
    const int th = FONT5X7_HEIGHT * s;
    snprintf(lab, sizeof lab, "%.3g", v->vmax);
    font5x7_draw(rgb, W, H, x0 - 3 * s - font5x7_width(lab, s), y0, lab, s, ink);
    snprintf(lab, sizeof lab, "%.3g", 0.5 * (v->vmin + v->vmax));
    font5x7_draw(rgb, W, H, x0 - 3 * s - font5x7_width(lab, s), y0 + bh / 2 - th / 2, lab, s, ink);
    snprintf(lab, sizeof lab, "%.3g", v->vmin);
    font5x7_draw(rgb, W, H, x0 - 3 * s - font5x7_width(lab, s), y1 - th, lab, s, ink);
    font5x7_draw(rgb, W, H, x1 - font5x7_width(v->label, s), y0 - th - 4 * s, v->label, s, ink);
}

int render_draw(struct render_ctx *r, const struct render_view *v, int cam, const struct render_cloud *c,
                size_t nbp, const double *bp, double t, unsigned char *rgb, struct err_msg *e)
{
    if (r->w != v->width || r->h != v->height)
        return err_set(e, "render: frame %d x %d px but context %d x %d px", v->width, v->height, r->w, r->h);
    const struct render_camera *cm = &v->cam[cam];
    if (!OSMesaMakeCurrent(r->ctx, r->buf, GL_UNSIGNED_BYTE, r->w, r->h))
        return err_set(e, "render: OSMesaMakeCurrent failed");
    /* clip planes around the domain box (whatever the camera) */
    double ctr[3], half = 0, de[3];
    for (int k = 0; k < 3; k++) {
        ctr[k] = 0.5 * (v->lo[k] + v->hi[k]);
        half += 0.25 * (v->hi[k] - v->lo[k]) * (v->hi[k] - v->lo[k]);
        de[k] = cm->eye[k] - ctr[k];
    }
    half = 1.5 * sqrt(half) + 1e-6; /* room for particles leaving the box */
    const double dist = sqrt(dot3(de, de));
    const double znear = fmax(dist - half, 1e-3 * (dist + half)), zfar = dist + half;

    glViewport(0, 0, r->w, r->h);
    glClearColor(RENDER_BG_R / 255.0f, RENDER_BG_G / 255.0f, RENDER_BG_B / 255.0f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    set_matrices(cm, (double)r->w / r->h, znear, zfar, ctr);
    glDisable(GL_LIGHTING);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_DITHER); /* dithering would make equal colours differ pixel to pixel */

    /* water: vertices relative to the box centre, colours from the fixed range */
    size_t n = c ? c->n : 0, nmax = n > nbp ? n : nbp;
    float *xyz = err_malloc(3 * (nmax + 1) * sizeof *xyz);
    unsigned char *col = err_malloc(3 * (n + 1));
    const double span = v->vmax - v->vmin;
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) xyz[3 * i + k] = (float)(c->pos[3 * i + k] - ctr[k]);
        render_colormap(v->cmap, (c->val[i] - v->vmin) / span, col + 3 * i);
    }
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, r->sprite);
    glEnable(GL_POINT_SPRITE);
    glTexEnvi(GL_POINT_SPRITE, GL_COORD_REPLACE, GL_TRUE);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glEnable(GL_ALPHA_TEST);
    glAlphaFunc(GL_GREATER, 0.5f); /* the round sprite: corners write neither colour nor depth */
    /* sprites shrink with distance as spheres would: point_size holds at the distance of the
     * camera's target, size = point_size * d_target / d (GL: size / sqrt(c d^2)) */
    double dt[3];
    for (int k = 0; k < 3; k++) dt[k] = cm->target[k] - cm->eye[k];
    const GLfloat att[3] = {0.0f, 0.0f, (GLfloat)(1.0 / dot3(dt, dt))};
    glPointParameterfv(GL_POINT_DISTANCE_ATTENUATION, att);
    glPointParameterf(GL_POINT_SIZE_MIN, 1.0f);
    glPointSize((float)v->point_size);
    glEnableClientState(GL_VERTEX_ARRAY);
    if (n) {
        glEnableClientState(GL_COLOR_ARRAY);
        glVertexPointer(3, GL_FLOAT, 0, xyz);
        glColorPointer(3, GL_UNSIGNED_BYTE, 0, col);
        glDrawArrays(GL_POINTS, 0, (GLsizei)n);
        glDisableClientState(GL_COLOR_ARRAY);
    }
    /* solids: blended veils, depth tested against the water but not written */
    if (v->solids && nbp) {
        for (size_t i = 0; i < nbp; i++)
            for (int k = 0; k < 3; k++) xyz[3 * i + k] = (float)(bp[3 * i + k] - ctr[k]);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        glAlphaFunc(GL_GREATER, 0.0f);
        glPointSize((float)v->solid_size);
        glColor4f(RENDER_SOLID_R / 255.0f, RENDER_SOLID_G / 255.0f, RENDER_SOLID_B / 255.0f,
                  (float)RENDER_SOLID_ALPHA);
        glVertexPointer(3, GL_FLOAT, 0, xyz);
        glDrawArrays(GL_POINTS, 0, (GLsizei)nbp);
        glDepthMask(GL_TRUE);
        glDisable(GL_BLEND);
    }
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisable(GL_POINT_SPRITE);
    glDisable(GL_TEXTURE_2D);
    glDisable(GL_ALPHA_TEST);
    glFinish();
    free(xyz);
    free(col);
    GLenum ge = glGetError();
    if (ge != GL_NO_ERROR) return err_set(e, "render: OpenGL error 0x%x while drawing", (unsigned)ge);
    /* OSMesa rows are bottom-up: flip into the top-down RGB image */
    for (int y = 0; y < r->h; y++) {
        const unsigned char *src = r->buf + 4 * (size_t)(r->h - 1 - y) * r->w;
        unsigned char *dst = rgb + 3 * (size_t)y * r->w;
        for (int x = 0; x < r->w; x++) memcpy(dst + 3 * x, src + 4 * x, 3);
    }
    draw_overlay(v, cm, t, rgb);
    return ISPH_OK;
}

/* ---------------------------------------------------------------- PNG */

/* libpng's error hook: its message for render_png_write, then back to its setjmp. */
static void png_fail(png_structp p, png_const_charp msg)
{
    snprintf(png_get_error_ptr(p), 128, "%s", msg);
    png_longjmp(p, 1);
}

int render_png_write(const char *path, int w, int h, const unsigned char *rgb, struct err_msg *e)
{
    /* the image in memory, then written whole (path_write_whole: PATH.tmp and rename), so
     * that a full disk leaves no part of a frame */
    char *buf = NULL, why[128] = "", sp[PATH_SHOWN];
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    if (!f) return err_set(e, "%s: cannot encode: %s", path_shown(path, sp), strerror(errno));
    png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, why, png_fail, NULL);
    png_infop info = p ? png_create_info_struct(p) : NULL;
    if (!p || !info || setjmp(png_jmpbuf(p))) {
        png_destroy_write_struct(&p, &info);
        fclose(f);
        free(buf);
        return err_set(e, "%s: libpng failed to encode the image%s%s", path_shown(path, sp),
                       why[0] ? ": " : "", why);
    }
    png_init_io(p, f);
    png_set_compression_level(p, 3); /* frames are mostly background: fast levels compress well */
    png_set_IHDR(p, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(p, info);
    for (int y = 0; y < h; y++) png_write_row(p, (png_const_bytep)(rgb + 3 * (size_t)y * w));
    png_write_end(p, NULL);
    png_destroy_write_struct(&p, &info);
    int rc = fclose(f) == 0 ? path_write_whole(path, buf, n, 0, e)
                            : err_set(e, "%s: cannot encode: %s", path_shown(path, sp), strerror(errno));
    free(buf);
    return rc;
}

int render_png_read(const char *path, int *w, int *h, unsigned char **rgb, struct err_msg *e)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path))
        return err_set(e, "%s: cannot read PNG: %s", path, im.message);
    im.format = PNG_FORMAT_RGB;
    unsigned char *buf = err_malloc(PNG_IMAGE_SIZE(im));
    if (!png_image_finish_read(&im, NULL, buf, 0, NULL)) {
        free(buf);
        return err_set(e, "%s: cannot decode PNG: %s", path, im.message);
    }
    *w = (int)im.width;
    *h = (int)im.height;
    *rgb = buf;
    return ISPH_OK;
}

/* ---------------------------------------------------------------- series */

static int agree(int rc, MPI_Comm comm)
{
    int bad = rc != ISPH_OK, any = 0;
    err_mpi(MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, comm));
    return any ? ISPH_ERR : ISPH_OK;
}

int render_series_open(struct render_series *rs, const struct scene *sc, double dx,
                       const struct bnd_points *bp, const char *dir, long first_index, MPI_Comm comm,
                       struct err_msg *e)
{
    int rank, nr;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &nr);
    memset(rs, 0, sizeof *rs);
    render_view_init(&rs->view, sc, dx, nr);
    rs->bp = bp;
    rs->next_index = first_index;
    rs->t_last = -INFINITY;
    int rc = ISPH_OK;
    if (snprintf(rs->dir, sizeof rs->dir, "%s", dir) >= (int)sizeof rs->dir)
        rc = err_set(e, "%s: path too long", dir);
    if (rank == 0 && rc == ISPH_OK) {
        if (mkdir(dir, 0777) != 0 && errno != EEXIST)
            rc = err_set(e, "%s: cannot create the frame folder: %s", dir, strerror(errno));
        if (rc == ISPH_OK) {
            rs->ctx = render_open(rs->view.width, rs->view.height, e);
            if (!rs->ctx) rc = ISPH_ERR;
        }
        rs->rgb = err_malloc(3 * (size_t)rs->view.width * rs->view.height);
    }
    if (agree(rc, comm) != ISPH_OK) {
        if (rc == ISPH_OK) err_set(e, "render: set-up failed on rank 0");
        render_series_close(rs);
        return ISPH_ERR;
    }
    return ISPH_OK;
}

int render_series_frame(struct render_series *rs, const struct part_store *s, double t, MPI_Comm comm,
                        struct err_msg *e)
{
    int rank;
    MPI_Comm_rank(comm, &rank);
    double t0 = wall_seconds();
    float *val = err_malloc((s->n + 1) * sizeof *val);
    for (size_t i = 0; i < s->n; i++) val[i] = (float)render_field_value(s, i, rs->view.field, rank);
    render_gather(s->n, s->pos, val, s->id, comm, &rs->cloud);
    free(val);
    double t1 = wall_seconds();
    rs->s_gather += t1 - t0;
    int rc = ISPH_OK;
    if (rank == 0) {
        const size_t nbp = rs->bp ? rs->bp->n : 0;
        const double *bpp = rs->bp ? rs->bp->pos : NULL;
        for (int k = 0; k < rs->view.ncam && rc == ISPH_OK; k++) {
            double a = wall_seconds();
            rc = render_draw(rs->ctx, &rs->view, k, &rs->cloud, nbp, bpp, t, rs->rgb, e);
            double b = wall_seconds();
            rs->s_draw += b - a;
            if (rc != ISPH_OK) break;
            char path[1200];
            snprintf(path, sizeof path, "%s/%s_%06ld.png", rs->dir, rs->view.cam[k].name, rs->next_index);
            rc = render_png_write(path, rs->view.width, rs->view.height, rs->rgb, e);
            rs->s_png += wall_seconds() - b;
        }
        rs->n_last = rs->cloud.n;
    }
    rs->next_index++;
    rs->nframes++;
    rs->t_last = t;
    if (agree(rc, comm) != ISPH_OK) {
        if (rc == ISPH_OK) err_set(e, "render: writing a frame failed on rank 0");
        return ISPH_ERR;
    }
    return ISPH_OK;
}

void render_series_report(const struct render_series *rs, int rank)
{
    if (rank != 0 || rs->nframes == 0) return;
    const int nimg = rs->nframes * rs->view.ncam;
    const double tot = rs->s_gather + rs->s_draw + rs->s_png;
    printf(
        "inletsph: render: %d image(s) (%d frame time(s) x %d camera(s)) of %d x %d px, %zu particles in the "
        "last; %.1f ms per image (gather %.1f, draw %.1f, PNG %.1f), %.2f s in all; frames in %s\n",
        nimg, rs->nframes, rs->view.ncam, rs->view.width, rs->view.height, rs->n_last, 1e3 * tot / nimg,
        1e3 * rs->s_gather / nimg, 1e3 * rs->s_draw / nimg, 1e3 * rs->s_png / nimg, tot, rs->dir);
    fflush(stdout);
}

void render_series_close(struct render_series *rs)
{
    render_close(rs->ctx);
    rs->ctx = NULL;
    render_cloud_free(&rs->cloud);
    free(rs->rgb);
    rs->rgb = NULL;
}
