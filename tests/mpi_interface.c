/* mpi_interface.c - the interface recorder (src/interface.c) on 1, 2 and 3 ranks.
 * Run: mpirun -n 1|2|3 [--oversubscribe] tests/bin/mpi_interface
 * The scene is the recording channel of tests/scenes/nest_coarse_2d.ini to 0.8 s with two
 * interfaces, x = 0.3 m and x = 0.6 m (on more than one rank they lie in different ranks'
 * slabs as the water spreads along x and the slabs follow it). Checks:
 *  - the interface files of the whole run (run_scene) on N ranks hold what the one-rank
 *    run's hold (rank 0 alone on MPI_COMM_SELF), crossing for crossing and bit for bit,
 *    with the same completion time and step;
 *  - a run stopped at 0.4 s and restarted from its checkpoint to 0.8 s writes the same
 *    files as the uninterrupted run;
 *  - the record is not empty (the flow reached both interfaces).
 * Exit status: number of failed checks (the same on every rank). */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "interface.h"
#include "mpiutil.h"
#include "run.h"
#include "scene.h"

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
    "[wall]\nmode = wall_law\n"
    "[time]\nt_end = 0.8\n"
    "[output]\ncsv_dt = 0.05\nsnapshot_dt = 0.4\ncheckpoint_dt = 0.2\n";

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
    printf("  %s, %zu crossings to t = %g s (step %lld): %s %s\n", name, fa.n, fa.t_recorded,
           (long long)fa.step, what, same ? "identical" : "DIFFERENT");
    iface_file_free(&fa);
    iface_file_free(&fb);
}

int main(int argc, char **argv)
{
    err_mpi(MPI_Init(&argc, &argv));
    err_mpi(MPI_Comm_rank(MPI_COMM_WORLD, &rank));
    err_mpi(MPI_Comm_size(MPI_COMM_WORLD, &size));
    char dir[256] = "/tmp/inletsph_mpi_interface_XXXXXX";
    if (rank == 0 && !mkdtemp(dir)) err_fatal("mkdtemp failed");
    err_mpi(MPI_Bcast(dir, sizeof dir, MPI_CHAR, 0, MPI_COMM_WORLD));
    char self[300], world[300], rest[300], ck[400];
    snprintf(self, sizeof self, "%s/self", dir);
    snprintf(world, sizeof world, "%s/world", dir);
    snprintf(rest, sizeof rest, "%s/restarted", dir);
    snprintf(ck, sizeof ck, "%s/checkpoint.h5", rest);

    static struct scene sc, half;
    load(&sc, "0.8");
    load(&half, "0.4");
    struct run_opts o = {.quiet = 1};
    if (rank == 0) {
        o.outdir = self;
        CHECK(run_scene(&sc, &o, MPI_COMM_SELF) == RUN_EXIT_OK, "the one-rank run failed");
    }
    o.outdir = world;
    CHECK(run_scene(&sc, &o, MPI_COMM_WORLD) == RUN_EXIT_OK, "the %d-rank run failed", size);
    o.outdir = rest;
    CHECK(run_scene(&half, &o, MPI_COMM_WORLD) == RUN_EXIT_OK, "the run to 0.4 s failed");
    o.restart = ck;
    CHECK(run_scene(&sc, &o, MPI_COMM_WORLD) == RUN_EXIT_OK, "the restart to 0.8 s failed");
    char what[64];
    snprintf(what, sizeof what, "on %d rank(s) and on one:", size);
    compare(world, self, "interface_cut.h5", what);
    compare(world, self, "interface_far.h5", what);
    compare(rest, world, "interface_cut.h5", "restarted at 0.4 s and uninterrupted:");
    compare(rest, world, "interface_far.h5", "restarted at 0.4 s and uninterrupted:");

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
