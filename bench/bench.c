/* bench.c - particle-steps per second per core of a scene, for a fixed number of steps.
 * Usage: bench SCENE.ini STEPS REPEATS [section.key=value ...]
 * Prints the median over REPEATS runs (each from a fresh set-up), the bytes per particle
 * (sim_memory_parts over every rank, by what holds them), and the share of the compute
 * roof: flop per pair (sph_flop_per_pair) x pairs per second per core over the core's
 * peak (BENCH_PEAK_GFLOPS, default 39.2: 2.45 GHz x 16 double flop per cycle, two 256-bit
 * FMA units), so two versions compare as a ratio. A last line starting with "|" is the
 * row of make bench's table.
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

#define MAX_REPS 64

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* VmRSS of this process (bytes), from /proc/self/status; 0 where there is none. */
static double rss_bytes(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = 0.0;
    while (f && fgets(line, sizeof line, f))
        if (strncmp(line, "VmRSS:", 6) == 0) kb = atof(line + 6);
    if (f) fclose(f);
    return 1024.0 * kb;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* What the repeats measure; each array is sorted for its median at the end. */
struct bench {
    int rank, nranks, steps, reps;
    double rate[MAX_REPS], pair_rate[MAX_REPS], share_h[MAX_REPS], share_m[MAX_REPS], halo_frac[MAX_REPS];
    double phase[SIM_NPHASE];
    long npart;
    long long msgs0; /* the halo's point-to-point messages sent before the timed steps */
    double nb, flop_pair;
    /* bytes per owned entry, summed over ranks: total, then by struct sim_mem's parts */
    double bpp, parts[7];
    double rss; /* growth of the resident sets over the first repeat per particle (bytes) */
};

/* Bytes of every rank's arrays per owned particle of all ranks (after the last step), and
 * on the first repeat the growth of the resident set of the ranks' processes over the
 * set-up and the steps, drss, as a check of the accounting. */
static void measure_memory(struct bench *b, const struct sim *m, double drss, int first)
{
    struct sim_mem mm;
    sim_memory_parts(m, &mm);
    double loc[10] = {(double)mm.fields, (double)mm.pairs,
                      (double)mm.cells,  (double)mm.boundary,
                      (double)mm.images, (double)mm.halo,
                      (double)mm.other,  (double)mm.total,
                      (double)m->s.n,    drss},
           g[10];
    MPI_Allreduce(loc, g, 10, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    const double n = g[8] > 0 ? g[8] : 1.0;
    for (int k = 0; k < 7; k++) b->parts[k] = g[k] / n;
    b->bpp = g[7] / n;
    if (first) b->rss = g[9] / n;
}

/* The exchanges' shares, the halo, the phases and each rank's work of repeat r. */
static void measure_parallel(struct bench *b, const struct sim *m, const char *name, int r, double wall)
{
    /* parallel overheads: the slowest rank's exchange times over the wall time, and
     * the halo (entries received) over the owned particles, summed over ranks */
    double loc[2] = {m->halo.t_halo, m->halo.t_migrate}, mx[2];
    MPI_Allreduce(loc, mx, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    b->share_h[r] = mx[0] / wall;
    b->share_m[r] = mx[1] / wall;
    double hn[2] = {(double)m->halo.nrecv, (double)m->s.n}, ghn[2];
    MPI_Allreduce(hn, ghn, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    b->halo_frac[r] = ghn[1] > 0 ? ghn[0] / ghn[1] : 0.0;
    /* phases of the step (set-up excluded: sim_setup's build is not in t_phase, the
     * first step's is; slowest rank, share of the wall time, last repeat) */
    double pm[SIM_NPHASE];
    MPI_Allreduce(m->t_phase, pm, SIM_NPHASE, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    for (int k = 0; k < SIM_NPHASE; k++) b->phase[k] = pm[k] / wall;
    /* work of each rank: the step without waiting at dt and without exchanges */
    double work = -m->halo.t_halo - m->halo.t_migrate;
    for (int k = 0; k < SIM_NPHASE; k++)
        if (k != SIM_T_DT) work += m->t_phase[k];
    if (getenv("BENCH_PHASES")) {
        for (int k = 0; k < SIM_NPHASE; k++) printf("rank %d phase %d %.3f\n", b->rank, k, m->t_phase[k]);
        printf("rank %d halo %.3f migrate %.3f\n", b->rank, m->halo.t_halo, m->halo.t_migrate);
        /* the exchanges' messages (counts and data, not the barrier's) and partners */
        printf("rank %d owned %zu halo entries %zu from %d ranks, sends to %d; messages per step %.2f\n",
               b->rank, m->s.n, m->halo.nrecv, m->halo.nfrom, m->halo.nto,
               b->steps > 0 ? (double)(m->halo.n_msgs - b->msgs0) / b->steps : 0.0);
    }
    double nw = 0;
    for (size_t a = 0; a < m->s.n; a++) nw += m->s.wdist[a] < m->kern.support;
    double mine[3] = {work, (double)m->nl.start[m->s.n], nw};
    double *wr = b->rank == 0 ? malloc(3 * (size_t)b->nranks * sizeof *wr) : NULL;
    MPI_Gather(mine, 3, MPI_DOUBLE, wr, 3, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (b->rank == 0 && b->nranks > 1 && r == b->reps - 1) {
        printf("%-22s work per rank (s, exchanges and waits excluded):", name);
        for (int k = 0; k < b->nranks; k++) printf(" %.3f", wr[3 * k]);
        printf(" of %.3f s wall; neighbour pairs per rank:", wall);
        for (int k = 0; k < b->nranks; k++) printf(" %.0f", wr[3 * k + 1]);
        printf("; within a support of a wall:");
        for (int k = 0; k < b->nranks; k++) printf(" %.0f", wr[3 * k + 2]);
        printf("\n");
    }
    free(wr);
}

/* Repeat r: a fresh set-up, then the timed steps. */
static void run_repeat(struct bench *b, const struct scene *sc, int r)
{
    static struct sim m;
    struct err_msg e = {{0}};
    const double rss0 = rss_bytes();
    if (sim_setup(&m, sc, MPI_COMM_WORLD, &e) != ISPH_OK) {
        if (b->rank == 0) fprintf(stderr, "bench: %s\n", e.text);
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    struct sim_diag d;
    sim_diag(&m, &d);
    b->npart = d.n_fluid;
    b->flop_pair = sph_flop_per_pair(&m.sp);
    b->msgs0 = m.halo.n_msgs;
    MPI_Barrier(MPI_COMM_WORLD);
    const double t0 = now();
    double ps[2] = {0.0, 0.0}; /* particle-steps, pairs (the list each step's passes read) */
    for (int s = 0; s < b->steps; s++) {
        ps[0] += (double)m.s.n;
        ps[1] += (double)m.nl.start[m.s.n];
        if (sim_step(&m) != ISPH_OK) {
            if (b->rank == 0) fprintf(stderr, "bench: %s\n", m.why);
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
    }
    MPI_Barrier(MPI_COMM_WORLD);
    const double wall = now() - t0;
    double psall[2];
    MPI_Allreduce(ps, psall, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    b->rate[r] = psall[0] / wall / b->nranks;
    b->pair_rate[r] = psall[1] / wall / b->nranks;
    measure_parallel(b, &m, sc->name, r, wall);
    measure_memory(b, &m, rss_bytes() - rss0, r == 0);
    b->nb = nlist_mean(&m.nl);
    sim_free(&m);
}

static void print_results(struct bench *b, const struct scene *sc)
{
    const int reps = b->reps, mid = reps / 2;
    double *sorted[] = {b->rate, b->pair_rate, b->share_h, b->share_m, b->halo_frac};
    for (size_t k = 0; k < sizeof sorted / sizeof sorted[0]; k++)
        qsort(sorted[k], (size_t)reps, sizeof *sorted[k], cmp);
    if (b->rank != 0) return;
    if (b->nranks > 1)
        printf("%-22s ranks %d: halo %.1f %% of owned particles, halo exchange %.1f %% and migration %.1f %% "
               "of the wall time (slowest rank, medians)\n",
               sc->name, b->nranks, 100 * b->halo_frac[mid], 100 * b->share_h[mid], 100 * b->share_m[mid]);
    static const char *const pn[SIM_NPHASE] = {"force", "dt", "wall", "density", "move", "neighbours"};
    printf("%-22s phases (slowest rank, %% of wall):", sc->name);
    for (int k = 0; k < SIM_NPHASE; k++) printf(" %s %.1f", pn[k], 100 * b->phase[k]);
    printf("\n");
    const double *p = b->parts;
    printf("%-22s bytes/particle %.0f: fields %.0f, pairs %.0f, cells %.0f, boundary points %.0f, "
           "wall images %.0f, halo %.0f, other %.0f (the resident set grew by %.0f over the first repeat)\n",
           sc->name, b->bpp, p[0], p[1], p[2], p[3], p[4], p[5], p[6], b->rss);
    const char *pk = getenv("BENCH_PEAK_GFLOPS");
    const double peak = (pk && atof(pk) > 0 ? atof(pk) : 39.2) * 1e9;
    const double gflops = b->flop_pair * b->pair_rate[mid];
    printf(
        "%-22s pairs %.4g /s per core x %.0f flop/pair = %.3g Gflop/s: %.1f %% of the roof (%.1f Gflop/s)\n",
        sc->name, b->pair_rate[mid], b->flop_pair, gflops / 1e9, 100 * gflops / peak, peak / 1e9);
    printf("%-22s %2d-D  h/dx %.3f  particles %8ld  neighbours %6.1f  ranks %d  steps %d x %d:"
           "  median %.4g particle-steps/s per core (min %.4g, max %.4g)  %.0f bytes/particle\n",
           sc->name, sc->dim, sc->h_factor, b->npart, b->nb, b->nranks, b->steps, reps, b->rate[mid],
           b->rate[0], b->rate[reps - 1], b->bpp);
    printf("| %s | %.3g | %ld | %.0f | %d | %.3g | %.0f | %.0f / %.0f / %.0f / %.0f / %.0f / %.0f / %.0f | "
           "%.0f | %.1f %% |\n",
           sc->name, sc->h_factor, b->npart, b->nb, b->nranks, b->rate[mid], b->bpp, p[0], p[1], p[2], p[3],
           p[4], p[5], p[6], b->flop_pair, 100 * gflops / peak);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    static struct bench b;
    MPI_Comm_rank(MPI_COMM_WORLD, &b.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &b.nranks);
    if (argc < 4) {
        if (b.rank == 0) fprintf(stderr, "usage: bench SCENE.ini STEPS REPEATS [section.key=value ...]\n");
        MPI_Finalize();
        return 1;
    }
    b.steps = atoi(argv[2]);
    b.reps = atoi(argv[3]);
    if (b.reps < 1) b.reps = 1;
    if (b.reps > MAX_REPS) b.reps = MAX_REPS;
    static struct scene sc;
    struct err_msg e = {{0}};
    if (scene_load(&sc, argv[1], (const char *const *)argv + 4, argc - 4, &e) != ISPH_OK) {
        if (b.rank == 0) fprintf(stderr, "bench: %s\n", e.text);
        MPI_Finalize();
        return 1;
    }
    for (int r = 0; r < b.reps; r++) run_repeat(&b, &sc, r);
    print_results(&b, &sc);
    MPI_Finalize();
    return 0;
}
