/* balance.c - load balancing by measured cost (see balance.h).
 *
 * A rank's load is the sum over its particles of cost x weight: the weight is static
 * (1, more near walls), the cost is measured per rank over a window of steps
 * (domain.balance = time) or 1 (domain.balance = count). After each migration:
 *  1. measure: add this step's weighted particles to the window; at the window's end,
 *     cost = work in the window / particle-steps in it, shared by MPI_Allreduce so that a
 *     rank without particles takes the mean of the others;
 *  2. decide: decomp_imbalance of the loads (collective); under domain.rebalance, or
 *     before the wait since the last repartition is over, nothing more;
 *  3. repartition: decomp_load and decomp_partition (METIS on rank 0, broadcast); the wait
 *     starts again, or doubles if even the new map cannot get under the threshold;
 *  4. the next window measures the new map.
 * The caller (sim.c) then reloads the boundary points of the new map and migrates again.
 * A partition changes which rank computes what, never the result (decomp.h). */
#include "balance.h"

#include <stdlib.h>

#include "sim.h"

/* Cost of a particle within one support of a wall relative to one in the interior: the
 * per-surface nearest-point queries, the images and the wall law. Measured on the 3-D
 * dam-break benchmark from the work of two ranks with different shares of near-wall
 * particles (work = a N + b N_wall gave b/a = 1.5). */
#define BALANCE_COST_NEAR_WALL 1.5

/* Steps over which a rank's cost per particle is measured. */
#define BALANCE_WINDOW 20

double balance_weight(const struct sim *m, double d)
{
    if (m->sc->balance_mode == BALANCE_COUNT) return 1.0;
    return d > 0.0 && d < m->kern.support ? 1.0 + BALANCE_COST_NEAR_WALL : 1.0;
}

double balance_weights(const struct sim *m, double *w)
{
    double sum = 0.0;
    for (size_t a = 0; a < m->s.n; a++) {
        const double c = balance_weight(m, m->s.wdist[a]);
        if (w) w[a] = c;
        sum += c;
    }
    return sum;
}

/* Cost per unit weight: the measured one, or 1 before the first measurement. */
static double cost_scale(const struct sim *m) { return m->bal.cost > 0.0 ? m->bal.cost : 1.0; }

/* Work of this rank since set-up (s): the step's wall-clock time without the wait for the
 * global dt and without the exchanges. */
static double work_so_far(const struct sim *m)
{
    double work = -m->halo.t_halo - m->halo.t_migrate;
    for (int k = 0; k < SIM_NPHASE; k++)
        if (k != SIM_T_DT) work += m->t_phase[k];
    return work;
}

double balance_repartition(struct sim *m)
{
    const size_t nf = (size_t)m->dec.ns * (size_t)m->dec.nc_max;
    double *load = err_malloc(nf * sizeof *load), *w = err_malloc((m->s.n + 1) * sizeof *w);
    balance_weights(m, w);
    decomp_load(&m->dec, &m->s, w, cost_scale(m), load);
    free(w);
    const double imb = decomp_partition(&m->dec, load);
    free(load);
    m->bal.step = m->step;
    return imb;
}

double balance_imbalance(struct sim *m)
{
    return decomp_imbalance(&m->dec, cost_scale(m) * balance_weights(m, NULL));
}

/* Measured-cost balancing (domain.balance = time): every BALANCE_WINDOW steps each rank
 * takes its work (work_so_far) per particle-step over the window; a particle then weighs
 * its rank's cost. Near-wall particles cost more (images, wall queries), and a core slowed
 * by another job makes its particles dearer, so both are balanced. A rank without
 * particles takes the mean of the others. Collective. */
static void measure_cost(struct sim *m)
{
    struct balance *b = &m->bal;
    if (m->sc->balance_mode != BALANCE_TIME) return;
    b->psteps += balance_weights(m, NULL);
    if (++b->steps < BALANCE_WINDOW) return;
    const double work = work_so_far(m);
    const double c = b->psteps > 0.0 ? (work - b->work0) / b->psteps : 0.0;
    double in[2] = {c, c > 0.0 ? 1.0 : 0.0}, sum[2];
    MPI_Allreduce(in, sum, 2, MPI_DOUBLE, MPI_SUM, m->comm);
    if (sum[1] > 0.0) b->cost = c > 0.0 ? c : sum[0] / sum[1];
    b->work0 = work;
    b->psteps = 0.0;
    b->steps = 0;
}

/* Repartition when the load has drifted past the threshold (after migration, so that the
 * imbalance left after a step is the one a new partition achieves). The load is particles
 * x measured cost (or particles). A partition that cannot get under the threshold (too
 * few slabs for the load) is not recomputed every step: the wait doubles. With measured
 * costs the wait is at least one measuring window, so that the costs of the new map are
 * known before it is judged. */
int balance_check(struct sim *m)
{
    struct balance *b = &m->bal;
    if (m->nranks == 1) return 0;
    measure_cost(m);
    const double imb = balance_imbalance(m);
    if (imb <= m->dec.threshold || m->step - b->step < b->wait) return 0;
    const double pred = balance_repartition(m);
    const long base = m->sc->balance_mode == BALANCE_TIME ? 2 * BALANCE_WINDOW : 10;
    b->wait = pred <= m->dec.threshold ? base : b->wait < base ? 2 * base : 2 * b->wait;
    if (b->wait > 1000) b->wait = 1000;
    /* the next window measures the new map */
    b->steps = 0;
    b->psteps = 0.0;
    b->work0 = work_so_far(m);
    return 1;
}
