#ifndef ISPH_PERIODIC_H
#define ISPH_PERIODIC_H
/* Periodic boundaries: positions wrap into the domain, and every entry within the
 * kernel support of a periodic face gets a shifted ghost on the other side. */
#include "particles.h"

struct periodic {
    int dim;
    int on[3]; /* periodic along axis */
    double lo[3], hi[3];
    double support; /* ghost layer thickness (m) */
};

/* Wrap owned particles into [lo, hi) along periodic axes. */
void periodic_wrap(const struct periodic *p, struct part_store *s);
/* Append GK_PERIODIC ghosts of all entries (owned and ghosts made so far), axis by
 * axis, so that edges and corners get their diagonal copies too. */
void periodic_ghosts(const struct periodic *p, struct part_store *s);
/* Minimum-image difference a - b along periodic axes (m). */
void periodic_delta(const struct periodic *p, const double *a, const double *b, double d[3]);

#endif
