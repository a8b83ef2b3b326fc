/* mpi_probe.c - probes (src/probe.c) on 1, 2 and 3 ranks against one rank.
 * Run: mpirun -n 1|2|3 [--oversubscribe] tests/bin/mpi_probe
 * Rank 0 also runs the scene alone (MPI_COMM_SELF): the reference. The scene is a wide,
 * low 2-D dam break (many slabs hold water, so the map is slabs across x); after set-up
 * on all ranks, a level, a pressure and a velocity probe are put on every boundary between
 * two ranks' slabs, and one of each in the middle of a slab away from them. Checks:
 *  - after N steps every probe reads on N ranks what it reads on one, bit for bit, and
 *    the kernel support of every boundary probe holds fluid owned by two ranks (so its
 *    sums need the other rank's particles: probe_gather brings them to rank 0);
 *  - probes.csv of the whole run (run_scene) on N ranks equals the one-rank run's byte for
 *    byte (so does series.csv);
 *  - the grate's ponding map (inlet_pond_map, the same level measure) of the coarse 3-D
 *    inlet scene, water standing on the grate, equals one rank's bit for bit.
 * Exit status: number of failed checks (the same on every rank). */
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "inlet.h"
#include "mpiutil.h"
#include "probe.h"
#include "run.h"
#include "scene.h"
#include "sim.h"

static int rank, size;

#define NSTEPS 300
#define MAXB 8 /* probe sites: the boundaries between ranks and one slab's middle */

static const char *SCENE = "[scene]\nname = mpi_probe\ndim = 2\n"
                           "[domain]\nlo = 0, 0\nhi = 0.8, 0.2\nbalance = count\n"
                           "[particles]\ndx = 0.005\n"
                           "[box.tank]\nlo = 0, 0\nhi = 0.8, 0.2\nmode = hollow\nopen = +y\n"
                           "[fluid.column]\nlo = 0, 0\nhi = 0.4, 0.08\n"
                           "[wall]\nmode = no_slip\n"
                           "[time]\nt_end = 0.03\n"
                           "[output]\ncsv_dt = 0.01\nprobe_dt = 0.005\nsnapshot_dt = 0\n";

static void load_text(struct scene *sc, const char *text)
{
    struct err_msg e = {{0}};
    if (scene_load_string(sc, "mpi_probe.ini", text, NULL, 0, &e) != ISPH_OK) err_fatal("%s", e.text);
}

static void setup(struct sim *m, const struct scene *sc, MPI_Comm comm)
{
    struct err_msg e = {{0}};
    if (sim_setup(m, sc, comm, &e) != ISPH_OK) err_fatal("%s", e.text);
}

/* The x of every boundary between two ranks' slabs of m's map (along its slab axis, x),
 * then the middle of the first slab of rank 0 with water: at most MAXB; returns the count. */
static int probe_sites(const struct sim *m, double *xs)
{
    const struct decomp *d = &m->dec;
    CHECK(d->axis == 0 && d->nc == 1, "the map is not slabs across x (axis %d, %d columns)", d->axis, d->nc);
    int n = 0;
    for (int i = 0; i + 1 < d->ns && n < MAXB - 1; i++)
        if (d->part[i * d->nc] != d->part[(i + 1) * d->nc]) xs[n++] = d->lo[0] + (i + 1) * d->w;
    xs[n++] = d->lo[0] + 4.5 * d->w; /* the water is 0.4 m long; a slab is 2h = 1.3 cm */
    return n;
}

/* The scene with a level probe on the floor, a pressure probe 2 cm up and a velocity
 * probe 4 cm up at each site. */
static void with_probes(struct scene *sc, const double *xs, int n)
{
    static char text[8192];
    size_t l = (size_t)snprintf(text, sizeof text, "%s", SCENE);
    for (int k = 0; k < n; k++)
        l += (size_t)snprintf(text + l, sizeof text - l,
                              "[probe.level%d]\nkind = level\npoint = %.17g, 0\n"
                              "[probe.p%d]\nkind = pressure\npoint = %.17g, 0.02\n"
                              "[probe.u%d]\nkind = velocity\npoint = %.17g, 0.04\n",
                              k, xs[k], k, xs[k], k, xs[k]);
    load_text(sc, text);
}

/* How many ranks own fluid within the kernel support of point x (collective). */
static int ranks_within_reach(const struct sim *m, const double x[3])
{
    const double r = m->kern.support;
    int mine = 0, all = 0;
    for (size_t a = 0; a < m->s.n && !mine; a++) {
        const double dx = m->s.pos[3 * a] - x[0], dy = m->s.pos[3 * a + 1] - x[1];
        if (m->s.type[a] == PT_FLUID && dx * dx + dy * dy < r * r) mine = 1;
    }
    err_mpi(MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD));
    return all;
}

/* The readings after NSTEPS on all ranks against rank 0 alone. */
static void test_samples_match_one_rank(const struct scene *sc, int nsites)
{
    static struct sim par, ser;
    setup(&par, sc, MPI_COMM_WORLD);
    if (rank == 0) setup(&ser, sc, MPI_COMM_SELF);
    for (int k = 0; k < NSTEPS; k++) {
        if (sim_step(&par) != ISPH_OK) err_fatal("%s", par.why);
        if (rank == 0 && sim_step(&ser) != ISPH_OK) err_fatal("%s", ser.why);
    }
    const int nc = probe_ncols(sc);
    double *vp = err_calloc((size_t)nc, sizeof *vp), *vs = err_calloc((size_t)nc, sizeof *vs);
    probe_sample(sc, &par.s, MPI_COMM_WORLD, vp);
    if (rank == 0) probe_sample(sc, &ser.s, MPI_COMM_SELF, vs);
    int shared = 0;
    for (int q = 0; q < sc->nprobe; q++) {
        const int two = ranks_within_reach(&par, sc->probe[q].point) > 1;
        shared += two;
        if (rank == 0)
            printf("  probe %s at x = %.4f m: fluid of %s within 2h\n", sc->probe[q].name,
                   sc->probe[q].point[0], two ? "two ranks" : "one rank");
    }
    if (rank == 0) {
        CHECK(memcmp(vp, vs, (size_t)nc * sizeof *vp) == 0, "the probes on %d ranks differ from one rank's",
              size);
        for (int c = 0; c < nc; c++)
            if (memcmp(&vp[c], &vs[c], sizeof *vp) != 0)
                printf("    column %d: %.17g vs %.17g\n", c, vp[c], vs[c]);
        printf("  t = %.4f s after %d steps: %d probes (%d columns), %d of them reach two ranks' fluid: %s\n",
               par.t, NSTEPS, sc->nprobe, nc, shared,
               memcmp(vp, vs, (size_t)nc * sizeof *vp) ? "DIFFERENT" : "bit-identical");
    }
    /* 3 probes per boundary site; the last site is inside one slab */
    if (size > 1) CHECK(shared >= 3 * (nsites - 1), "only %d probes reach fluid of two ranks", shared);
    free(vp);
    free(vs);
    sim_free(&par);
    if (rank == 0) sim_free(&ser);
}

/* probes.csv (and series.csv) of run_scene on all ranks against rank 0 alone. */
static void test_probes_csv_matches_one_rank(const struct scene *sc, const char *dir)
{
    char self[300], world[300];
    snprintf(self, sizeof self, "%s/self", dir);
    snprintf(world, sizeof world, "%s/world", dir);
    struct run_opts o = {.quiet = 1};
    if (rank == 0) {
        o.outdir = self;
        CHECK(run_scene(sc, &o, MPI_COMM_SELF) == RUN_EXIT_OK, "the one-rank run failed");
    }
    o.outdir = world;
    CHECK(run_scene(sc, &o, MPI_COMM_WORLD) == RUN_EXIT_OK, "the %d-rank run failed", size);
    if (rank != 0) return;
    static const char *const files[] = {"probes.csv", "series.csv"};
    for (int f = 0; f < 2; f++) {
        char cmd[800];
        snprintf(cmd, sizeof cmd, "cmp %s/%s %s/%s", self, files[f], world, files[f]);
        const int rc = system(cmd);
        CHECK(rc == 0, "%s on %d ranks differs from one rank's", files[f], size);
        printf("  %s of the run to %g s on %d rank(s): %s\n", files[f], sc->t_end, size,
               rc ? "DIFFERENT" : "byte-identical to one rank's");
    }
}

/* The ponding map after a few steps on all ranks against rank 0 alone. */
static void test_ponding_map_matches_one_rank(void)
{
    static struct scene sc;
    static struct sim par, ser;
    struct err_msg e = {{0}};
    if (scene_load(&sc, "tests/scenes/inlet_coarse.ini", NULL, 0, &e) != ISPH_OK) err_fatal("%s", e.text);
    setup(&par, &sc, MPI_COMM_WORLD);
    if (rank == 0) setup(&ser, &sc, MPI_COMM_SELF);
    for (int k = 0; k < 50; k++) {
        if (sim_step(&par) != ISPH_OK) err_fatal("%s", par.why);
        if (rank == 0 && sim_step(&ser) != ISPH_OK) err_fatal("%s", ser.why);
    }
    struct inlet_pond pp, ps;
    inlet_pond_map(&sc, 0, &par.s, MPI_COMM_WORLD, &pp);
    if (rank == 0) {
        inlet_pond_map(&sc, 0, &ser.s, MPI_COMM_SELF, &ps);
        const size_t nc = (size_t)pp.nx * pp.ny;
        const int same =
            pp.nx == ps.nx && pp.ny == ps.ny && memcmp(pp.depth, ps.depth, nc * sizeof *pp.depth) == 0;
        CHECK(same, "the ponding map on %d ranks differs from one rank's", size);
        printf("  ponding map of the coarse inlet, %d x %d cells, at t = %.4f s: mean %.4f m, max %.4f m "
               "over the "
               "opening, %.4f m around: %s\n",
               pp.nx, pp.ny, par.t, pp.mean, pp.max, pp.around,
               same ? "bit-identical to one rank's" : "DIFFERENT");
        CHECK(pp.mean > 0.0, "no water on the grate");
        inlet_pond_free(&ps);
        sim_free(&ser);
    }
    inlet_pond_free(&pp);
    sim_free(&par);
}

int main(int argc, char **argv)
{
    char dir[256];
    mu_begin(&argc, &argv, "mpi_probe", &rank, &size, dir);

    static struct scene sc;
    static struct sim m;
    double xs[MAXB];
    load_text(&sc, SCENE);
    setup(&m, &sc, MPI_COMM_WORLD);
    const int nsites = probe_sites(&m, xs);
    sim_free(&m);
    if (size > 1) CHECK(nsites == size, "%d boundaries between %d ranks' slabs", nsites - 1, size);
    with_probes(&sc, xs, nsites);
    test_samples_match_one_rank(&sc, nsites);
    test_probes_csv_matches_one_rank(&sc, dir);
    test_ponding_map_matches_one_rank();

    return mu_end("mpi_probe", dir);
}
