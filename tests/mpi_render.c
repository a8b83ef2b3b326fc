/* mpi_render.c - a frame does not depend on the rank count (run on 1, 2, 3 ranks).
 * Run: mpirun -n 1|2|3 [--oversubscribe] tests/bin/mpi_render
 * 3000 particles of a 2-D scene (all at z = 0, large sprites, so overlaps are decided by the
 * draw order alone) are dealt to the ranks by a hash of their id, each rank holding its share
 * in reverse order. The frame written by render_series_frame (gather, sort by id, draw, PNG)
 * is decoded and compared byte for byte with the frame drawn on rank 0 from the whole set in
 * id order without MPI. A control shows that the order matters here: the same particles
 * drawn in reverse id order give different pixels, so the equality is not automatic.
 * Exit status: number of failed checks (same on all ranks). */
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "errors.h"
#include "mpiutil.h"
#include "particles.h"
#include "render.h"
#include "scene.h"

static int rank, size;

#define N 3000

static const char *SCENE =
    "[scene]\nname = mpi_render\ndim = 2\n[domain]\nlo = 0, 0\nhi = 0.6, 0.3\n[particles]\ndx = 0.01\n"
    "[box.tank]\nlo = 0, 0\nhi = 0.6, 0.3\nmode = hollow\nopen = +y\n"
    "[fluid.a]\nlo = 0, 0\nhi = 0.1, 0.1\n[time]\nt_end = 1\n"
    "[render]\ndt = 0.1\nwidth = 320\nheight = 180\npoint_size = 10\ncolor_by = speed\nmin = 0\nmax = 2\n";

/* Particle with id k: position and velocity from a fixed generator, the same on every rank. */
static void particle(int64_t k, double p[3], double v[3])
{
    uint64_t s = 0x9E3779B97F4A7C15ull * (uint64_t)(k + 1);
    double u[4];
    for (int i = 0; i < 4; i++) {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        u[i] = (double)((s * 2685821657736338717ull) >> 11) * 0x1.0p-53;
    }
    p[0] = 0.02 + 0.56 * u[0];
    p[1] = 0.02 + 0.2 * u[1];
    p[2] = 0.0;
    v[0] = 2.0 * u[2];
    v[1] = 0.5 * u[3];
    v[2] = 0.0;
}

static int owner(int64_t k) { return (int)((uint64_t)(k * 2654435761u) % (uint64_t)size); }

int main(int argc, char **argv)
{
    char dir[256];
    mu_begin(&argc, &argv, "mpi_render", &rank, &size, dir);
    struct err_msg e = {{0}};
    static struct scene sc;
    if (scene_load_string(&sc, "mpi_render.ini", SCENE, NULL, 0, &e) != ISPH_OK) err_fatal("%s", e.text);

    /* this rank's share, in reverse id order */
    struct part_store s;
    part_init(&s, 2);
    for (int64_t k = N - 1; k >= 0; k--) {
        if (owner(k) != rank) continue;
        double p[3], v[3];
        particle(k, p, v);
        part_add(&s, p, v, 1000.0, 1.0, k, PT_FLUID);
    }
    struct bnd_points bp;
    bnd_init(&bp, 2);
    double q[3] = {0.3, 0.0, 0.0}, nrm[3] = {0, 1, 0}, wv[3] = {0, 0, 0};
    for (int i = 0; i <= 60; i++) { /* a floor of boundary points */
        q[0] = 0.01 * i;
        bnd_add(&bp, q, nrm, wv, 0, 0);
    }
    struct render_series rs;
    int rc = render_series_open(&rs, &sc, sc.dx, &bp, dir, 0, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "%s", e.text);
    rc = render_series_frame(&rs, &s, 0.125, MPI_COMM_WORLD, &e);
    CHECK(rc == ISPH_OK, "%s", e.text);

    if (rank == 0) {
        CHECK(rs.cloud.n == N, "gathered %zu particles, expected %d", rs.cloud.n, N);
        int sorted = 1;
        for (size_t i = 0; i < rs.cloud.n; i++) sorted &= rs.cloud.id[i] == (int64_t)i;
        CHECK(sorted, "gathered ids are not 0..N-1 in order");
        /* reference: the whole set in id order, drawn without MPI */
        struct render_cloud ref = {0}, rev = {0};
        ref.n = rev.n = N;
        ref.pos = malloc(3 * N * sizeof *ref.pos);
        ref.val = malloc(N * sizeof *ref.val);
        ref.id = malloc(N * sizeof *ref.id);
        rev.pos = malloc(3 * N * sizeof *rev.pos);
        rev.val = malloc(N * sizeof *rev.val);
        rev.id = malloc(N * sizeof *rev.id);
        for (int64_t k = 0; k < N; k++) {
            double p[3], v[3];
            particle(k, p, v);
            memcpy(ref.pos + 3 * k, p, sizeof p);
            ref.val[k] = (float)sqrt(v[0] * v[0] + v[1] * v[1]);
            ref.id[k] = k;
            memcpy(rev.pos + 3 * (N - 1 - k), p, sizeof p);
            rev.val[N - 1 - k] = ref.val[k];
            rev.id[N - 1 - k] = k;
        }
        const int W = rs.view.width, H = rs.view.height;
        unsigned char *a = malloc(3 * (size_t)W * H), *b = malloc(3 * (size_t)W * H);
        struct render_ctx *r = render_open(W, H, &e);
        CHECK(r != NULL, "%s", e.text);
        if (r) {
            render_draw(r, &rs.view, 0, &ref, bp.n, bp.pos, 0.125, a, &e);
            render_draw(r, &rs.view, 0, &rev, bp.n, bp.pos, 0.125, b, &e);
            render_close(r);
        }
        long differ = 0, water = 0;
        for (long i = 0; i < 3L * W * H; i++) differ += a[i] != b[i];
        for (long i = 0; i < (long)W * H; i++)
            water += a[3 * i] != RENDER_BG_R || a[3 * i + 1] != RENDER_BG_G || a[3 * i + 2] != RENDER_BG_B;
        printf("    control: reverse id order changes %ld of %ld bytes; %ld pixels not background\n", differ,
               3L * W * H, water);
        CHECK(differ > 100, "the control does not depend on the draw order (%ld bytes differ)", differ);
        CHECK(water > W * H / 10, "too few pixels drawn (%ld)", water);
        char path[400];
        snprintf(path, sizeof path, "%s/side_000000.png", dir);
        int w = 0, h = 0;
        unsigned char *png = NULL;
        rc = render_png_read(path, &w, &h, &png, &e);
        CHECK(rc == ISPH_OK, "%s", e.text);
        if (rc == ISPH_OK) {
            CHECK(w == W && h == H, "PNG is %d x %d", w, h);
            long d = 0;
            for (long i = 0; i < 3L * W * H; i++) d += png[i] != a[i];
            printf("    frame from %d rank(s) vs the serial reference: %ld bytes differ\n", size, d);
            CHECK(d == 0, "%ld bytes differ from the serial reference", d);
        }
        free(png);
        free(a);
        free(b);
        render_cloud_free(&ref);
        render_cloud_free(&rev);
        unlink(path);
        rmdir(dir);
    }
    render_series_close(&rs);
    part_free(&s);
    bnd_free(&bp);
    return mu_end("mpi_render", dir);
}
