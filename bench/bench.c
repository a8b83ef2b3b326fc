/* bench.c - particle-steps per second per core of a scene, for a fixed number of steps.
 * Usage: bench SCENE.ini STEPS REPEATS [section.key=value ...]
 * Prints the median over REPEATS runs (each from a fresh set-up) and the bytes per
 * particle (resident field list + neighbour list), so two versions compare as a ratio.
 * On more than one rank it also prints the halo, the exchange shares, the work of each rank
 * and, with BENCH_PHASES=1 in the environment, every rank's time per phase of the step,
 * its halo entries and the point-to-point messages it sent per step. */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "scene.h"
#include "sim.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    int rank, nranks;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &nranks);
    if (argc < 4) {
        if (rank == 0) fprintf(stderr, "usage: bench SCENE.ini STEPS REPEATS [section.key=value ...]\n");
        MPI_Finalize();
        return 1;
    }
    const int steps = atoi(argv[2]), reps = atoi(argv[3]);
    static struct scene sc;
    struct err_msg e = {{0}};
    if (scene_load(&sc, argv[1], (const char *const *)argv + 4, argc - 4, &e) != ISPH_OK) {
        if (rank == 0) fprintf(stderr, "bench: %s\n", e.text);
        MPI_Finalize();
        return 1;
    }
    double rate[64], share_h[64], share_m[64], halo_frac[64], phase[SIM_NPHASE] = {0};
    long npart = 0;
    double bpp = 0.0, nb = 0.0;
    static struct sim m;
    for (int r = 0; r < reps && r < 64; r++) {
        if (sim_setup(&m, &sc, MPI_COMM_WORLD, &e) != ISPH_OK) {
            if (rank == 0) fprintf(stderr, "bench: %s\n", e.text);
            MPI_Abort(MPI_COMM_WORLD, 1);
        }
        struct sim_diag d;
        sim_diag(&m, &d);
        npart = d.n_fluid;
        const long long msgs0 = m.halo.n_msgs;
        MPI_Barrier(MPI_COMM_WORLD);
        const double t0 = now();
        double ps = 0.0;
        for (int s = 0; s < steps; s++) {
            ps += (double)m.s.n;
            if (sim_step(&m) != ISPH_OK) {
                if (rank == 0) fprintf(stderr, "bench: %s\n", m.why);
                MPI_Abort(MPI_COMM_WORLD, 2);
            }
        }
        MPI_Barrier(MPI_COMM_WORLD);
        const double wall = now() - t0;
        double psall;
        MPI_Allreduce(&ps, &psall, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        rate[r] = psall / wall / nranks;
        /* parallel overheads: the slowest rank's exchange times over the wall time, and
         * the halo (entries received) over the owned particles, summed over ranks */
        double loc[2] = {m.halo.t_halo, m.halo.t_migrate}, mx[2];
        MPI_Allreduce(loc, mx, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        share_h[r] = mx[0] / wall;
        share_m[r] = mx[1] / wall;
        double hn[2] = {(double)m.halo.nrecv, (double)m.s.n}, ghn[2];
        MPI_Allreduce(hn, ghn, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        halo_frac[r] = ghn[1] > 0 ? ghn[0] / ghn[1] : 0.0;
        /* phases of the step (set-up excluded: sim_setup's build is not in t_phase, the
         * first step's is; slowest rank, share of the wall time, last repeat) */
        double pm[SIM_NPHASE];
        MPI_Allreduce(m.t_phase, pm, SIM_NPHASE, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        for (int k = 0; k < SIM_NPHASE; k++) phase[k] = pm[k] / wall;
        /* work of each rank: the step without waiting at dt and without exchanges */
        double work = -m.halo.t_halo - m.halo.t_migrate;
        for (int k = 0; k < SIM_NPHASE; k++)
            if (k != SIM_T_DT) work += m.t_phase[k];
        if (getenv("BENCH_PHASES")) {
            for (int k = 0; k < SIM_NPHASE; k++) printf("rank %d phase %d %.3f\n", rank, k, m.t_phase[k]);
            printf("rank %d halo %.3f migrate %.3f\n", rank, m.halo.t_halo, m.halo.t_migrate);
            /* the exchanges' messages (counts and data, not the barrier's) and partners */
            printf("rank %d owned %zu halo entries %zu from %d ranks, sends to %d; messages per step %.2f\n",
                   rank, m.s.n, m.halo.nrecv, m.halo.nfrom, m.halo.nto,
                   steps > 0 ? (double)(m.halo.n_msgs - msgs0) / steps : 0.0);
        }
        double nw = 0;
        for (size_t a = 0; a < m.s.n; a++) nw += m.s.wdist[a] < m.kern.support;
        double mine[3] = {work, (double)m.nl.start[m.s.n], nw};
        double *wr = rank == 0 ? malloc(3 * (size_t)nranks * sizeof *wr) : NULL;
        MPI_Gather(mine, 3, MPI_DOUBLE, wr, 3, MPI_DOUBLE, 0, MPI_COMM_WORLD);
        if (rank == 0 && nranks > 1 && r == reps - 1) {
            printf("%-22s work per rank (s, exchanges and waits excluded):", sc.name);
            for (int k = 0; k < nranks; k++) printf(" %.3f", wr[3 * k]);
            printf(" of %.3f s wall; neighbour pairs per rank:", wall);
            for (int k = 0; k < nranks; k++) printf(" %.0f", wr[3 * k + 1]);
            printf("; within a support of a wall:");
            for (int k = 0; k < nranks; k++) printf(" %.0f", wr[3 * k + 2]);
            printf("\n");
        }
        free(wr);
        bpp = (double)sim_memory(&m) / (double)(m.s.n ? m.s.n : 1);
        nb = nlist_mean(&m.nl);
        sim_free(&m);
    }
    qsort(rate, (size_t)reps, sizeof rate[0], cmp);
    qsort(share_h, (size_t)reps, sizeof share_h[0], cmp);
    qsort(share_m, (size_t)reps, sizeof share_m[0], cmp);
    qsort(halo_frac, (size_t)reps, sizeof halo_frac[0], cmp);
    if (rank == 0 && nranks > 1)
        printf("%-22s ranks %d: halo %.1f %% of owned particles, halo exchange %.1f %% and migration %.1f %% "
               "of the wall time (slowest rank, medians)\n",
               sc.name, nranks, 100 * halo_frac[reps / 2], 100 * share_h[reps / 2], 100 * share_m[reps / 2]);
    if (rank == 0) {
        static const char *const pn[SIM_NPHASE] = {"force", "dt", "wall", "density", "move", "neighbours"};
        printf("%-22s phases (slowest rank, %% of wall):", sc.name);
        for (int k = 0; k < SIM_NPHASE; k++) printf(" %s %.1f", pn[k], 100 * phase[k]);
        printf("\n");
        printf("%-22s %2d-D  h/dx %.3f  particles %8ld  neighbours %6.1f  ranks %d  steps %d x %d:"
               "  median %.4g particle-steps/s per core (min %.4g, max %.4g)  %.0f bytes/particle\n",
               sc.name, sc.dim, sc.h_factor, npart, nb, nranks, steps, reps, rate[reps / 2],
               rate[0], rate[reps - 1], bpp);
    }
    MPI_Finalize();
    return 0;
}
