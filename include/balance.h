#ifndef ISPH_BALANCE_H
#define ISPH_BALANCE_H
/* Load balancing of the domain decomposition: what a particle costs, the measured cost per
 * particle-step of each rank, and when a new partition is worth computing (domain.balance).
 * The functions read and update the run's struct sim (sim.h) and are collective. */

struct sim;

/* Balancing state of a run (in struct sim; all zero at set-up). */
struct balance {
    long step;     /* step of the last repartition */
    long wait;     /* steps before the next may be tried (grows while it cannot help) */
    double cost;   /* measured work per particle-step of this rank (s); 0 = not yet */
    double work0;  /* work (s) at the measuring window's start */
    double psteps; /* particle-steps (cost-weighted) in the window */
    int steps;     /* steps into the measuring window */
};

/* Static cost weight of a particle at wall distance d (m): 1, or more within one support
 * of a wall (domain.balance = time); 1 for everything with domain.balance = count. */
double balance_weight(const struct sim *m, double d);
/* Sum of the cost weights of the owned particles, and (if w != NULL) each one into w. */
double balance_weights(const struct sim *m, double *w);
/* New partition from the owned particles' cost now (collective); returns the imbalance the
 * new map predicts. The caller reloads what depends on the map (the boundary points). */
double balance_repartition(struct sim *m);
/* After migration: measure the cost, and repartition if the load has drifted past
 * domain.rebalance and the wait is over (collective). Returns 1 if it repartitioned. */
int balance_check(struct sim *m);
/* Imbalance of the ranks' loads (cost x weights) under the present map, recorded in
 * m->dec (collective). */
double balance_imbalance(struct sim *m);

#endif
