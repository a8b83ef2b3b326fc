/* mpi_interface.c - the interface recorder (src/interface.c) on 1, 2 and 3 ranks.
 * Run: mpirun -n 1|2|3 [--oversubscribe] tests/bin/mpi_interface
 * The scene is the recording channel of tests/scenes/nest_coarse_2d.ini to 0.8 s with three
 * interfaces, x = 0.3 m and x = 0.6 m along the flow and x = 0.45 m against it, which records
 * the flow as backward crossings (on more than one rank they lie in different ranks' slabs
 * as the water spreads along x and the slabs follow it). Checks:
 *  - the interface files of the whole run (run_scene) on N ranks hold what the one-rank
 *    run's hold (rank 0 alone on MPI_COMM_SELF), crossing for crossing and bit for bit,
 *    with the same completion time and step;
 *  - a run stopped at 0.4 s and restarted from its checkpoint to 0.8 s writes the same
 *    files as the uninterrupted run;
 *  - the records are not empty (the flow reached every interface), and the one against the
 *    flow holds backward crossings;
 *  - a fine run replaying that record (inflow.from, the fine half of
 *    tests/scenes/nest_fine_2d.ini to 0.7 s) stopped at 0.6 s and restarted from its
 *    checkpoint (which keeps the replay's state) writes the series and the last snapshot of
 *    the uninterrupted run, and both are those of the one-rank run (the snapshot compared
 *    particle by particle in id order, as the rows' order follows the ranks).
 * Exit status: number of failed checks (the same on every rank). */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "interface.h"
#include "mpiutil.h"
#include "run.h"
#include "scene.h"
#include "snapshot.h"

static int rank, size;

static const char *const SCENE =
    "[scene]\nname = mpi_interface\ndim = 2\n"
    "[domain]\nlo = 0, 0\nhi = 0.8, 0.1\n"
    "[particles]\ndx = 5 mm\n[fluid]\nc0 = 6.5\n"
    "[physics]\ngravity = 0.19616, -9.80804\n"
    "[plane.floor]\npoint = 0, 0\nnormal = 0, 1\n"
    "[inflow.street]\nlo = 0.02, 0\nhi = 0.02, 0.02\ndirection = +x\nvelocity = 0.5\n"
    "[sink.outlet]\nlo = 0.7, 0\nhi = 0.8, 0.1\n"
    "[interface.cut]\nlo = 0.3, 0\nhi = 0.3, 0.06\ndirection = +x\n"
    "[interface.far]\nlo = 0.6, 0\nhi = 0.6, 0.06\ndirection = +x\n"
    "[interface.back]\nlo = 0.45, 0\nhi = 0.45, 0.06\ndirection = -x\n"
    "[wall]\nmode = wall_law\n"
    "[time]\nt_end = 0.8\n"
    "[output]\ncsv_dt = 0.05\nsnapshot_dt = 0.4\ncheckpoint_dt = 0.2\n";

/* The fine half: nest_fine_2d.ini replaying the interface file %s, to t_end %s. */
static const char *const FINE = "[scene]\nname = mpi_replay\ndim = 2\n"
                                "[domain]\nlo = 0.28, 0\nhi = 0.55, 0.1\n"
                                "[particles]\ndx = 2.5 mm\n[fluid]\nc0 = 6.5\n"
                                "[physics]\ngravity = 0.19616, -9.80804\n"
                                "[plane.floor]\npoint = 0, 0\nnormal = 0, 1\n"
                                "[inflow.cut]\nlo = 0.3, 0\nhi = 0.3, 0.06\ndirection = +x\nfrom = %s\n"
                                "[sink.outlet]\nlo = 0.5, 0\nhi = 0.55, 0.1\n"
                                "[gauge.face]\naxis = x\nposition = 0.31\n"
                                "[wall]\nmode = wall_law\n"
                                "[time]\nt_end = %s\n"
                                "[output]\ncsv_dt = 0.01\nsnapshot_dt = 0.35\n";

static void load(struct scene *sc, const char *t_end)
{
    struct err_msg e = {{0}};
    char ov[64];
    snprintf(ov, sizeof ov, "time.t_end=%s", t_end);
    const char *o[] = {ov};
    if (scene_load_string(sc, "mpi_interface.ini", SCENE, o, 1, &e) != ISPH_OK) err_fatal("%s", e.text);
}

/* On rank 0: the file `name` of folder a against folder b's. */
static void compare(const char *a, const char *b, const char *name, const char *what)
{
    if (rank != 0) return;
    char pa[600], pb[600];
    snprintf(pa, sizeof pa, "%s/%s", a, name);
    snprintf(pb, sizeof pb, "%s/%s", b, name);
    struct iface_file fa, fb;
    struct err_msg e = {{0}};
    const int ra = iface_file_read(pa, &fa, &e);
    CHECK(ra == ISPH_OK, "%s", e.text);
    const int rb = iface_file_read(pb, &fb, &e);
    CHECK(rb == ISPH_OK, "%s", e.text);
    if (ra != ISPH_OK || rb != ISPH_OK) return;
    const int same = fa.n == fb.n && fa.step == fb.step && fa.t_recorded == fb.t_recorded &&
                     (fa.n == 0 || memcmp(fa.r, fb.r, fa.n * sizeof *fa.r) == 0);
    CHECK(same, "%s: %s differs (%zu crossings to step %lld vs %zu to step %lld)", name, what, fa.n,
          (long long)fa.step, fb.n, (long long)fb.step);
    CHECK(fa.n > 0, "%s: no crossings recorded", name);
    size_t nb = 0;
    for (size_t i = 0; i < fa.n; i++) nb += fa.r[i].backward != 0;
    CHECK(strcmp(name, "interface_back.h5") != 0 || nb > 0, "%s: no backward crossings recorded", name);
    printf("  %s, %zu crossings (%zu backward) to t = %g s (step %lld): %s %s\n", name, fa.n, nb,
           fa.t_recorded, (long long)fa.step, what, same ? "identical" : "DIFFERENT");
    iface_file_free(&fa);
    iface_file_free(&fb);
}

/* sc on rank 0 alone into DIR/PREFIXself, on every rank into DIR/PREFIXworld, and part then
 * its restart to sc's t_end into DIR/PREFIXrestarted: the three folders in out. */
static void run_four(const struct scene *sc, const struct scene *part, const char *dir, const char *prefix,
                     const char *what, char out[3][300])
{
    static const char *const NAME[3] = {"self", "world", "restarted"};
    for (int i = 0; i < 3; i++) snprintf(out[i], sizeof out[i], "%s/%s%s", dir, prefix, NAME[i]);
    char ck[400];
    snprintf(ck, sizeof ck, "%s/checkpoint.h5", out[2]);
    struct run_opts o = {.quiet = 1};
    if (rank == 0) {
        o.outdir = out[0];
        CHECK(run_scene(sc, &o, MPI_COMM_SELF) == RUN_EXIT_OK, "%s: the one-rank run failed", what);
    }
    o.outdir = out[1];
    CHECK(run_scene(sc, &o, MPI_COMM_WORLD) == RUN_EXIT_OK, "%s: the %d-rank run failed", what, size);
    o.outdir = out[2];
    CHECK(run_scene(part, &o, MPI_COMM_WORLD) == RUN_EXIT_OK, "%s: the run to %g s failed", what,
          part->t_end);
    o.restart = ck;
    CHECK(run_scene(sc, &o, MPI_COMM_WORLD) == RUN_EXIT_OK, "%s: the restart to %g s failed", what,
          sc->t_end);
}

static void load_fine(struct scene *sc, const char *from, const char *t_end)
{
    struct err_msg e = {{0}};
    static char text[4096];
    snprintf(text, sizeof text, FINE, from, t_end);
    if (scene_load_string(sc, "mpi_replay.ini", text, NULL, 0, &e) != ISPH_OK) err_fatal("%s", e.text);
}

/* Indices of s's particles in id order (qsort's comparator reads g_ids). */
static const int64_t *g_ids;
static int by_id(const void *a, const void *b)
{
    const int64_t x = g_ids[*(const size_t *)a], y = g_ids[*(const size_t *)b];
    return (x > y) - (x < y);
}
static size_t *id_order(const struct part_store *s)
{
    size_t *o = malloc((s->n + 1) * sizeof *o);
    for (size_t i = 0; i < s->n; i++) o[i] = i;
    g_ids = s->id;
    qsort(o, s->n, sizeof *o, by_id);
    return o;
}

/* 1 if the snapshots a and b hold the same particles, field for field and bit for bit, in
 * id order (this rank alone). */
static int same_particles(const char *a, const char *b)
{
    struct part_store sa, sb;
    struct err_msg e = {{0}};
    part_init(&sa, 2);
    part_init(&sb, 2);
    int same = snap_read(a, &sa, NULL, NULL, MPI_COMM_SELF, &e) == ISPH_OK &&
               snap_read(b, &sb, NULL, NULL, MPI_COMM_SELF, &e) == ISPH_OK && sa.n == sb.n && sa.n > 0;
    CHECK(same, "%s against %s: %s (%zu and %zu particles)", a, b, e.text, sa.n, sb.n);
    size_t *oa = same ? id_order(&sa) : NULL, *ob = same ? id_order(&sb) : NULL;
    for (int f = 0; f < part_nfields && same; f++) {
        if (!(part_fields[f].flags & F_OUT)) continue;
        const size_t row = part_fields[f].elem_size * (size_t)part_fields[f].ncomp;
        const char *pa = part_field_ptr(&sa, f), *pb = part_field_ptr(&sb, f);
        for (size_t i = 0; i < sa.n && same; i++) same = !memcmp(pa + oa[i] * row, pb + ob[i] * row, row);
        CHECK(same, "%s against %s: field %s differs", a, b, part_fields[f].name);
    }
    free(oa);
    free(ob);
    part_free(&sa);
    part_free(&sb);
    return same;
}

/* On rank 0: run folder a's series.csv and last snapshot against folder b's. */
static void compare_runs(const char *a, const char *b, const char *what)
{
    if (rank != 0) return;
    char cmd[1400], snap[300] = "", pa[700], pb[700];
    snprintf(cmd, sizeof cmd, "cmp -s %s/series.csv %s/series.csv", a, b);
    const int series = system(cmd) == 0;
    CHECK(series, "%s: series.csv differs (%s)", what, cmd);
    snprintf(cmd, sizeof cmd, "cd %s && ls snap_*.h5 | tail -1", b);
    FILE *p = popen(cmd, "r");
    if (p && fgets(snap, sizeof snap, p)) snap[strcspn(snap, "\n")] = '\0';
    if (p) pclose(p);
    snprintf(pa, sizeof pa, "%s/%s", a, snap);
    snprintf(pb, sizeof pb, "%s/%s", b, snap);
    const int same = snap[0] && same_particles(pa, pb);
    printf("  replay: %s: series %s, %s %s\n", what, series ? "identical" : "DIFFERENT", snap,
           same ? "identical" : "DIFFERENT");
}

/* The replay of world's interface_cut.h5 on N ranks, to 0.7 s and stopped at 0.6 s and
 * restarted, and on one rank. */
static void test_replay_restart(const char *dir, const char *world)
{
    char from[400], out[3][300];
    snprintf(from, sizeof from, "%s/interface_cut.h5", world);
    static struct scene sc, part;
    load_fine(&sc, from, "0.7");
    load_fine(&part, from, "0.6");
    run_four(&sc, &part, dir, "fine_", "replay", out);
    compare_runs(out[2], out[1], "restarted at 0.6 s and uninterrupted");
    compare_runs(out[1], out[0], "on N ranks and on one");
}

int main(int argc, char **argv)
{
    err_mpi(MPI_Init(&argc, &argv));
    err_mpi(MPI_Comm_rank(MPI_COMM_WORLD, &rank));
    err_mpi(MPI_Comm_size(MPI_COMM_WORLD, &size));
    char dir[256] = "/tmp/inletsph_mpi_interface_XXXXXX";
    if (rank == 0 && !mkdtemp(dir)) err_fatal("mkdtemp failed");
    err_mpi(MPI_Bcast(dir, sizeof dir, MPI_CHAR, 0, MPI_COMM_WORLD));
    static struct scene sc, half;
    load(&sc, "0.8");
    load(&half, "0.4");
    char out[3][300];
    run_four(&sc, &half, dir, "", "recording", out);
    const char *self = out[0], *world = out[1], *rest = out[2];
    char what[64];
    snprintf(what, sizeof what, "on %d rank(s) and on one:", size);
    compare(world, self, "interface_cut.h5", what);
    compare(world, self, "interface_far.h5", what);
    compare(world, self, "interface_back.h5", what);
    compare(rest, world, "interface_cut.h5", "restarted at 0.4 s and uninterrupted:");
    compare(rest, world, "interface_far.h5", "restarted at 0.4 s and uninterrupted:");
    compare(rest, world, "interface_back.h5", "restarted at 0.4 s and uninterrupted:");
    test_replay_restart(dir, world);

    int total = 0;
    err_mpi(MPI_Allreduce(&failures, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD));
    if (rank == 0) {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
        if (system(cmd) != 0) printf("could not remove %s\n", dir);
        printf("mpi_interface on %d rank(s): %s (%d failed checks)\n", size, total ? "FAILED" : "passed",
               total);
    }
    err_mpi(MPI_Finalize());
    return total > 100 ? 100 : total;
}
