/* mpi_decomp.c - the domain decomposition against one rank, on 1, 2 and 3 ranks.
 * Run: mpirun -n 1|2|3 [--oversubscribe] tests/bin/mpi_decomp [case1]
 * (with the argument case1 only the paper's case 1 runs: scripts/run_tests.sh runs that
 * on 4 ranks as well).
 * Rank 0 also runs every scene alone (MPI_COMM_SELF): the reference. Checks:
 *  - halo: every particle's neighbour list (keys, in order) equals the serial one;
 *  - migration and invariance: after N steps the same ids, and every field bit for bit,
 *    for a 3-D dam break, a periodic open channel with the wall law, a scene with inflow,
 *    rain and a sink, and the coarse 3-D inlet (street, grate bars, drop shaft with its
 *    sink, rain; mass balance exact on every rank count);
 *  - the paper's case 1 as run (runs/case1_baseline.ini): its first steps, every field
 *    bit for bit; from 3 ranks on its map uses columns, and a column boundary crosses the
 *    inflow face, where the initial state already has an eddy viscosity;
 *  - restart on another rank count: a checkpoint of the N-rank run continued on one rank
 *    ends bit for bit where the N-rank run ends, and the other way round;
 *  - rebalancing: a block of water sliding along a channel moves its load across the
 *    slabs; after every step the imbalance of particle counts (domain.balance = count) is
 *    within domain.rebalance (10 %). The other scenes balance measured work (the default),
 *    so their maps depend on timing, and the results still may not.
 * Exit status: number of failed checks (the same on every rank). */
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mpiutil.h"
#include "scene.h"
#include "sim.h"

static int rank, size;

static void load(struct scene *sc, const char *path, const char *const *ov, int nov)
{
    struct err_msg e = {{0}};
    if (scene_load(sc, path, ov, nov, &e) != ISPH_OK) err_fatal("%s", e.text);
}

static void load_text(struct scene *sc, const char *name, const char *text)
{
    struct err_msg e = {{0}};
    if (scene_load_string(sc, name, text, NULL, 0, &e) != ISPH_OK) err_fatal("%s", e.text);
}

static void setup(struct sim *m, const struct scene *sc, MPI_Comm comm)
{
    struct err_msg e = {{0}};
    if (sim_setup(m, sc, comm, &e) != ISPH_OK) err_fatal("%s", e.text);
}

static void steps(struct sim *m, int n)
{
    for (int k = 0; k < n; k++)
        if (sim_step(m) != ISPH_OK) err_fatal("%s", m->why);
}

/* Per owned particle: id, neighbour count and a hash of the neighbour keys in list order. */
struct nbr_sig {
    int64_t id, count;
    uint64_t hash;
};

static int cmp_sig(const void *a, const void *b)
{
    const int64_t x = ((const struct nbr_sig *)a)->id, y = ((const struct nbr_sig *)b)->id;
    return (x > y) - (x < y);
}

/* Signatures of all particles of m's comm on its rank 0, sorted by id; returns the count. */
static int gather_signatures(const struct sim *m, struct nbr_sig **out)
{
    const struct part_store *s = &m->s;
    struct nbr_sig *loc = calloc(s->n + 1, sizeof *loc);
    for (size_t a = 0; a < s->n; a++) {
        uint64_t h = 1469598103934665603ull; /* FNV-1a over the key bytes */
        for (size_t q = m->nl.start[a]; q < m->nl.start[a + 1]; q++) {
            const int64_t k = part_key(s, (size_t)m->nl.nbr[q]);
            for (int b = 0; b < 8; b++) h = (h ^ (uint64_t)((k >> (8 * b)) & 0xff)) * 1099511628211ull;
        }
        loc[a] = (struct nbr_sig){s->id[a], (int64_t)(m->nl.start[a + 1] - m->nl.start[a]), h};
    }
    int p, r, n = (int)s->n * (int)sizeof *loc;
    MPI_Comm_size(m->comm, &p);
    MPI_Comm_rank(m->comm, &r);
    int *cnt = calloc((size_t)p, sizeof *cnt), *dsp = calloc((size_t)p, sizeof *dsp), tot = 0;
    MPI_Gather(&n, 1, MPI_INT, cnt, 1, MPI_INT, 0, m->comm);
    for (int k = 0; k < p; k++) dsp[k] = tot, tot += cnt[k];
    *out = r == 0 ? malloc((size_t)tot + 1) : NULL;
    MPI_Gatherv(loc, n, MPI_BYTE, *out, cnt, dsp, MPI_BYTE, 0, m->comm);
    const int ns = tot / (int)sizeof *loc;
    if (r == 0) qsort(*out, (size_t)ns, sizeof **out, cmp_sig);
    free(loc);
    free(cnt);
    free(dsp);
    return ns;
}

static void check_neighbours(const char *what, const struct sim *par, const struct sim *ser)
{
    struct nbr_sig *a = NULL, *b = NULL;
    const int na = gather_signatures(par, &a);
    if (rank == 0) {
        const int nb = gather_signatures(ser, &b);
        CHECK(na == nb, "%s: %d particles on %d ranks, %d on one", what, na, size, nb);
        int bad = 0;
        for (int i = 0; i < na && i < nb; i++)
            if (a[i].id != b[i].id || a[i].count != b[i].count || a[i].hash != b[i].hash) bad++;
        CHECK(bad == 0, "%s: %d of %d particles have another neighbour list than on one rank", what, bad, na);
        printf("  %s: neighbour lists of %d particles equal to one rank's (keys in order): %s\n", what, na,
               bad ? "NO" : "yes");
        free(b);
    }
    free(a);
}

/* Every F_CKPT field of all particles equal bit for bit (rank 0 compares). */
static void check_same_state(const char *what, const struct sim *par, const struct sim *ser)
{
    struct part_store all, one;
    gather_sorted(&par->s, &all, par->comm);
    struct sim_diag dp, ds;
    sim_diag(par, &dp);
    if (rank == 0) {
        gather_sorted(&ser->s, &one, MPI_COMM_SELF);
        sim_diag(ser, &ds);
        CHECK(all.n == one.n, "%s: %zu particles on %d ranks, %zu on one", what, all.n, size, one.n);
        int bad_f = 0;
        for (int f = 0; f < part_nfields && all.n == one.n; f++) {
            if (!(part_fields[f].flags & F_CKPT)) continue;
            const size_t row = part_fields[f].elem_size * (size_t)part_fields[f].ncomp;
            if (memcmp(part_field_ptr(&all, f), part_field_ptr(&one, f), row * all.n) != 0) {
                CHECK(0, "%s: field %s differs from the one-rank run", what, part_fields[f].name);
                bad_f++;
            }
        }
        CHECK(dp.mass == ds.mass && dp.ekin == ds.ekin, "%s: mass %.17g / %.17g, ekin %.17g / %.17g", what,
              dp.mass, ds.mass, dp.ekin, ds.ekin);
        CHECK(dp.balance == 0 && ds.balance == 0, "%s: mass balance %lld / %lld particles", what,
              (long long)dp.balance, (long long)ds.balance);
        printf("  %s: step %ld, %zu particles (inflow %lld, rain %lld, removed %lld), balance %lld: %s\n",
               what, par->step, all.n, (long long)dp.n_inflow, (long long)dp.n_rain, (long long)dp.n_removed,
               (long long)dp.balance, bad_f ? "DIFFERENT" : "every field bit-identical to one rank");
        part_free(&one);
    }
    part_free(&all);
}

/* The scene on all ranks and on rank 0 alone, nsteps; halo checked after set-up and at
 * the end, every field at the end. */
static void invariance(const char *what, const struct scene *sc, int nsteps, int moves, int *nc_out,
                       double *imb_out)
{
    static struct sim par, ser;
    setup(&par, sc, MPI_COMM_WORLD);
    if (rank == 0) setup(&ser, sc, MPI_COMM_SELF);
    check_neighbours(what, &par, &ser);
    steps(&par, nsteps);
    if (rank == 0) steps(&ser, nsteps);
    check_neighbours(what, &par, &ser);
    check_same_state(what, &par, &ser);
    long long mig = 0;
    MPI_Allreduce(&par.halo.n_migrated, &mig, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    if (size > 1 && rank == 0) {
        /* the scenes are chosen so that water crosses rank boundaries within nsteps */
        if (moves) CHECK(mig > 0, "%s: no particle migrated", what);
        printf("  %s: t = %.3f s, rank 0 owns %zu, halo %zu; %lld particles migrated over all ranks\n", what,
               par.t, par.s.n, par.halo.nrecv, mig);
    }
    if (nc_out) *nc_out = par.dec.nc;
    if (imb_out) *imb_out = decomp_imbalance(&par.dec, (double)par.s.n);
    sim_free(&par);
    if (rank == 0) sim_free(&ser);
}

/* The layer moves at the inflow's speed: over the 1500 steps (0.126 s) every particle within
 * 6 cm upstream of a rank boundary crosses it, wherever the timed map puts that boundary
 * (a layer at rest left no particle migrating when the boundary fell where only the rain
 * stirred the water). */
static const char *SOURCES_SCENE =
    "[scene]\nname = decomp_sources\ndim = 2\n"
    "[domain]\nlo = 0, 0\nhi = 0.6, 0.12\n"
    "[particles]\ndx = 0.005\n"
    "[physics]\ngravity = 0.19616, -9.80804\n"
    "[plane.floor]\npoint = 0, 0\nnormal = 0, 1\n"
    "[inflow.street]\nlo = 0.02, 0\nhi = 0.02, 0.02\ndirection = +x\nvelocity = 0.5\n"
    "[rain.storm]\nlo = 0.05, 0.1\nhi = 0.55, 0.11\nintensity = 20000 mm/h\ninitial_speed = zero\n"
    "[sink.outlet]\nlo = 0.5, 0\nhi = 0.6, 0.12\n"
    "[fluid.layer]\nlo = 0.02, 0\nhi = 0.5, 0.01\nvelocity = 0.5, 0\n"
    "[wall]\nmode = wall_law\n"
    "[time]\nt_end = 1\n";

static void test_invariance(void)
{
    static struct scene sc;
    const char *ov3[] = {"particles.dx=0.03"};
    load(&sc, "bench/dambreak3d.ini", ov3, 1);
    invariance("3-D dam break", &sc, 500, 1, NULL, NULL);
    {
        /* boundary points are distributed too: a rank keeps those its queries reach */
        static struct sim m;
        setup(&m, &sc, MPI_COMM_WORLD);
        long kept = (long)m.bp.n, least;
        MPI_Allreduce(&kept, &least, 1, MPI_LONG, MPI_MIN, MPI_COMM_WORLD);
        if (rank == 0)
            printf("  3-D dam break: the smallest share is %ld of %ld boundary points\n", least,
                   m.n_bp_scene);
        if (size > 1)
            CHECK(least < m.n_bp_scene, "every rank holds all %ld boundary points", m.n_bp_scene);
        else
            CHECK(least == m.n_bp_scene, "one rank holds %ld of %ld boundary points", least, m.n_bp_scene);
        sim_free(&m);
    }
    load(&sc, "tests/scenes/open_channel.ini", NULL, 0);
    invariance("periodic open channel, wall law", &sc, 100, 1, NULL, NULL);
    load_text(&sc, "decomp_sources", SOURCES_SCENE);
    invariance("inflow, rain and sink", &sc, 1500, 1, NULL, NULL);
    load(&sc, "tests/scenes/inlet_coarse.ini", NULL, 0);
    invariance("3-D street with a grate, shaft, taper mesh and rain", &sc, 600, 1, NULL, NULL);
    /* slabs along the flow (x; auto cuts across y, the longer side, where no particle
     * crosses a boundary in 100 steps) and the map by particle count, not by measured time
     * (timings differ between builds, an ASan build's most): the check needs particles to
     * migrate between ranks */
    const char *along[] = {"domain.split_axis=x", "domain.balance=count"};
    load(&sc, "tests/scenes/gutter_street.ini", along, 2);
    invariance("3-D street fed by a gutter inflow (HEC-22 section, fill)", &sc, 100, 1, NULL, NULL);
}

/* Water standing in a shaft narrower than one slab: slabs cannot share it between ranks,
 * so the map must switch to columns (cut along the vertical in 2-D), and the result stays
 * that of one rank. */
static void test_columns_split_a_shaft(void)
{
    static struct scene sc;
    load_text(&sc, "decomp_shaft",
              "[scene]\nname = decomp_shaft\ndim = 2\n"
              "[domain]\nlo = 0, 0\nhi = 0.3, 0.4\nbalance = count\n"
              "[particles]\ndx = 0.005\n"
              "[box.shaft]\nlo = 0.105, 0\nhi = 0.115, 0.4\nmode = hollow\nopen = +y\n"
              "[fluid.water]\nlo = 0.105, 0\nhi = 0.115, 0.3\n"
              "[wall]\nmode = free_slip\n"
              "[time]\nt_end = 1\n");
    int nc = 0;
    double imb = 0.0;
    invariance("shaft narrower than a slab", &sc, 300, 0, &nc, &imb);
    if (rank == 0) printf("  shaft: %d column(s) per slab, imbalance %.1f %%\n", nc, 100 * imb);
    if (size > 1) {
        CHECK(nc > 1, "the shaft is one slab: the map should use columns (nc = %d)", nc);
        CHECK(imb <= sc.rebalance + 1e-12, "shaft: imbalance %.3f above %.3f", imb, sc.rebalance);
    }
}

/* The paper's case 1 as its scene file runs it. Its inflow starts at full speed, so the
 * eddy viscosity of the set-up is not 0 along the inflow face; on 3 ranks and more the
 * map uses columns, one of whose boundaries crosses that face, and the first step's
 * force pass reads the set-up's nut of halo copies of particles across it. */
static void test_paper_case1(void)
{
    static struct scene sc;
    load(&sc, "runs/case1_baseline.ini", NULL, 0);
    int nc = 0;
    invariance("paper's case 1", &sc, 20, 0, &nc, NULL);
    if (rank == 0) printf("  paper's case 1: %d column(s) per slab\n", nc);
}

/* Checkpoint after k steps on `from`, continue m steps on `to`; compare with `from`
 * continuing. */
static void restart_across(const char *what, const struct scene *sc, const char *path, int from_world)
{
    static struct sim a, b;
    const int k = 300, m = 300;
    struct err_msg e = {{0}};
    MPI_Comm from = from_world ? MPI_COMM_WORLD : MPI_COMM_SELF,
             to = from_world ? MPI_COMM_SELF : MPI_COMM_WORLD;
    const int in_from = from_world || rank == 0, in_to = !from_world || rank == 0;
    if (in_from) {
        setup(&a, sc, from);
        steps(&a, k);
        if (sim_checkpoint(&a, NULL, path, &e) != ISPH_OK) err_fatal("%s", e.text);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    if (in_to) {
        setup(&b, sc, to);
        if (sim_restore(&b, NULL, path, &e) != ISPH_OK) err_fatal("%s", e.text);
        steps(&b, m);
    }
    if (in_from) steps(&a, m);
    /* compare: the parallel one is gathered over WORLD, the serial one on rank 0 */
    const struct sim *par = from_world ? &a : &b, *ser = from_world ? &b : &a;
    check_same_state(what, par, ser);
    if (in_from) sim_free(&a);
    if (in_to) sim_free(&b);
}

static void test_restart_other_rank_count(const char *dir)
{
    static struct scene sc;
    load_text(&sc, "decomp_sources", SOURCES_SCENE);
    char path[512];
    snprintf(path, sizeof path, "%s/ck_world.h5", dir);
    restart_across("checkpoint of N ranks continued on 1", &sc, path, 1);
    snprintf(path, sizeof path, "%s/ck_self.h5", dir);
    restart_across("checkpoint of 1 rank continued on N", &sc, path, 0);
}

/* A 1 m block of water sliding at 1.5 m/s along a frictionless 3 m channel, light rain on
 * the dry part ahead: the load moves across the slabs and the ranks must follow it. */
static void test_rebalancing_follows_the_water(void)
{
    static struct scene sc;
    load_text(&sc, "decomp_rebalance",
              "[scene]\nname = decomp_rebalance\ndim = 2\n"
              "[domain]\nlo = 0, 0\nhi = 3, 0.2\nbalance = count\n"
              "[particles]\ndx = 0.01\n"
              "[plane.floor]\npoint = 0, 0\nnormal = 0, 1\n"
              "[fluid.block]\nlo = 0.1, 0\nhi = 1.1, 0.04\nvelocity = 1.5, 0\npressure = hydrostatic\n"
              "[rain.ahead]\nlo = 1.5, 0.15\nhi = 2.9, 0.16\nintensity = 3000 mm/h\ninitial_speed = zero\n"
              "[wall]\nmode = free_slip\n"
              "[time]\nt_end = 1\n");
    static struct sim m;
    setup(&m, &sc, MPI_COMM_WORLD);
    double worst = 0.0;
    long worst_step = 0;
    const int n = 1200;
    for (int k = 0; k < n; k++) {
        steps(&m, 1);
        if (m.dec.imbalance > worst) worst = m.dec.imbalance, worst_step = m.step;
    }
    struct sim_diag d;
    sim_diag(&m, &d);
    if (rank == 0)
        printf("  rebalancing: %d steps to t = %.3f s, %ld partitions, worst imbalance after a step %.1f %% "
               "(step %ld; threshold %.0f %%), %ld particles\n",
               n, m.t, m.dec.repartitions, 100 * worst, worst_step, 100 * sc.rebalance, d.n_fluid);
    CHECK(worst <= sc.rebalance + 1e-12, "imbalance %.3f above the threshold %.3f at step %ld", worst,
          sc.rebalance, worst_step);
    if (size > 1)
        CHECK(m.dec.repartitions > 1, "the load moved but no repartition (%ld)", m.dec.repartitions);
    CHECK(d.balance == 0, "mass balance %lld", (long long)d.balance);
    sim_free(&m);
}

int main(int argc, char **argv)
{
    char dir[256];
    mu_begin(&argc, &argv, "mpi_decomp", &rank, &size, dir);

    if (argc > 1 && strcmp(argv[1], "case1") == 0) {
        test_paper_case1();
    } else {
        test_invariance();
        test_paper_case1();
        test_columns_split_a_shaft();
        test_restart_other_rank_count(dir);
        test_rebalancing_follows_the_water();
    }

    return mu_end("mpi_decomp", dir);
}
