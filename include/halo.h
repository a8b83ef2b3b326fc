#ifndef ISPH_HALO_H
#define ISPH_HALO_H
/* Particle exchange between ranks: migration of owned particles to the rank that owns
 * their position, and halo copies of the entries near a rank's region.
 *
 * The halo is built after each rank has made the ghosts of its own particles (wall images
 * and periodic copies): every entry (owned or ghost) within `reach` of another rank's
 * columns is copied there as a GK_HALO ghost carrying its global key. So each rank sees,
 * within reach of its own particles, exactly the entries a single rank would see, and the
 * sums come out the same (see cells.h). reach is the kernel support plus what the step
 * reads further away (the wall law's sample point, wall.sample_height). */
#include <mpi.h>

#include "decomp.h"
#include "particles.h"

struct halo {
    double reach;        /* (m) */
    int nranks;
    int *scount, *sdispl, *rcount, *rdispl; /* entries per rank, for the last halo build */
    size_t *sidx;        /* local entries sent, grouped by destination rank */
    size_t nsend, cap_sidx;
    size_t first, nrecv; /* halo entries are [first, first + nrecv) */
    unsigned char *sbuf, *rbuf;
    size_t cap_sbuf, cap_rbuf;
    int *mark;           /* scratch per rank */
    /* costs, accumulated since set-up */
    double t_halo, t_migrate; /* wall-clock (s) */
    long long n_migrated;     /* particles sent to another rank */
    long long n_halo_sum;     /* sum over builds of nrecv, for the mean halo size */
    long builds;
};

void halo_init(struct halo *h, MPI_Comm comm, double reach);
void halo_free(struct halo *h);
/* Send owned particles whose position another rank owns there (all fields); ghosts must
 * be cleared. Collective. */
void halo_migrate(struct halo *h, const struct decomp *d, struct part_store *s);
/* Append the halo of this rank (F_GHOST fields and keys of the other ranks' entries near
 * its columns) after its own ghosts. Collective. */
void halo_build(struct halo *h, const struct decomp *d, struct part_store *s);
/* Send again the velocities (vel, vvis) of the entries of the last halo_build, after the
 * owners changed them. Collective. */
void halo_refresh_velocity(struct halo *h, const struct decomp *d, struct part_store *s);

#endif
