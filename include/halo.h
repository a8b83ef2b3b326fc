#ifndef ISPH_HALO_H
#define ISPH_HALO_H
/* Particle exchange between ranks: migration of owned particles to the rank that owns
 * their position, and halo copies of the entries near a rank's region.
 *
 * The halo is built after each rank has made the ghosts of its own particles (wall images
 * and periodic copies): every entry (owned or ghost) within `reach` of another rank's
 * columns is copied there as a GK_HALO ghost carrying its global key. So each rank sees,
 * within reach of its own particles, exactly the entries a single rank would see, and the
 * sums come out the same (see cells.h). The reach is the kernel support, plus, next to
 * walls, how far the wall law's sample point (wall.sample_height along the wall normal)
 * moves across the slab or column boundary: ysample |n_axis| for the normals of the walls
 * in and beside that slab. Along a floor or a side wall parallel to the split axis that
 * is nothing, so the halo stays one support thick where most of the water is.
 *
 * A rank exchanges messages only with the ranks it has entries for and those that have
 * entries for it, plus a non-blocking barrier per count exchange (halo.c), so the cost of
 * an exchange does not grow with the number of ranks. */
#include <mpi.h>

#include "decomp.h"
#include "particles.h"

struct halo {
    double support;        /* kernel support (m) */
    double ysample;        /* wall-law sample height (m); 0 without the wall law */
    double *ext_s, *ext_c; /* per slab / column: largest |n| component along the axis of the
                            * walls in it and its neighbours (1) */
    int nranks;
    MPI_Comm comm;                          /* a duplicate of the simulation's, for the exchanges alone */
    int *scount, *sdispl, *rcount, *rdispl; /* entries per rank and block offsets (dense,
                                             * set for the ranks of to and from only) */
    int *to, nto;                           /* ranks this rank sends to in the last exchange, in rank order */
    int *from, nfrom;                       /* ranks it receives from, in rank order; both lists are those of
                          * the last halo build when a refresh uses them */
    int *cur;                               /* scratch per rank */
    MPI_Request *req;                       /* one per message of an exchange */
    unsigned long rounds;                   /* count exchanges so far (their tags alternate) */
    size_t *sidx;                           /* local entries sent, grouped by destination rank */
    size_t nsend, cap_sidx;
    size_t first, nrecv; /* halo entries are [first, first + nrecv) */
    unsigned char *sbuf, *rbuf;
    size_t cap_sbuf, cap_rbuf;
    int *mark;      /* scratch per rank */
    size_t *pair_e; /* scratch: (entry, rank) pairs of a halo build */
    int *pair_r;
    size_t cap_pair;
    /* costs, accumulated since set-up */
    double t_halo, t_migrate; /* wall-clock (s) */
    long long n_migrated;     /* particles sent to another rank */
    long long n_halo_sum;     /* sum over builds of nrecv, for the mean halo size */
    long long n_msgs;         /* point-to-point messages sent (counts and data) */
    long builds;
};

void halo_init(struct halo *h, MPI_Comm comm, double support, double ysample);
/* The wall normals that extend the reach, from the boundary points (after decomp_init). */
void halo_set_walls(struct halo *h, const struct decomp *d, const double *normal, const double *pos,
                    size_t n);
void halo_free(struct halo *h);
/* Send owned particles whose position another rank owns there (all fields); ghosts must
 * be cleared. Collective. */
void halo_migrate(struct halo *h, const struct decomp *d, struct part_store *s);
/* Append the halo of this rank (F_GHOST fields and keys of the other ranks' entries near
 * its columns) after its own ghosts. Collective. */
void halo_build(struct halo *h, const struct decomp *d, struct part_store *s);
/* The ranks other than `rank` that own a slab or column within reach of position x (m),
 * each once, into out (room for d->nranks): where halo_build sends an entry at x that
 * `rank` holds. Returns their number. */
size_t halo_targets(const struct halo *h, const struct decomp *d, const double *x, int rank, int *out);
/* Send again the velocities (vel, vvis) of the entries of the last halo_build, after the
 * owners changed them. Collective. */
void halo_refresh_velocity(struct halo *h, const struct decomp *d, struct part_store *s);
/* Send again nut of the same entries after the owners computed it; ghosts go as their
 * rank holds them, so each rank still sees what one rank would. Collective. */
void halo_refresh_nut(struct halo *h, const struct decomp *d, struct part_store *s);

#endif
