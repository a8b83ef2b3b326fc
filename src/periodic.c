/* periodic.c - periodic wrapping and periodic ghost copies. */
#include "periodic.h"

#include <math.h>

void periodic_wrap(const struct periodic *p, struct part_store *s)
{
    for (int k = 0; k < p->dim; k++) {
        if (!p->on[k]) continue;
        const double L = p->hi[k] - p->lo[k];
        for (size_t a = 0; a < s->n; a++) {
            double *x = s->pos + 3 * a + k;
            if (*x < p->lo[k] || *x >= p->hi[k]) {
                *x -= L * floor((*x - p->lo[k]) / L);
                if (*x >= p->hi[k]) *x -= L; /* round-off at the upper face */
                if (*x < p->lo[k]) *x = p->lo[k];
            }
        }
    }
}

void periodic_ghosts(const struct periodic *p, struct part_store *s)
{
    for (int k = 0; k < p->dim; k++) {
        if (!p->on[k]) continue;
        const double L = p->hi[k] - p->lo[k];
        /* key sub-codes (particles.h): 3^k for the +L copy, 2 3^k for the -L copy */
        const int64_t code = (int64_t)(k == 0 ? 1 : k == 1 ? 3 : 9) << 3;
        const size_t nall = s->n + s->n_ghost;
        for (size_t a = 0; a < nall; a++) {
            const double x = s->pos[3 * a + k];
            /* both tests: in a domain shorter than two supports a particle needs both */
            if (x < p->lo[k] + p->support) {
                size_t g = part_add_ghost(s, a, GK_PERIODIC, code);
                s->pos[3 * g + k] += L;
            }
            if (x >= p->hi[k] - p->support) {
                size_t g = part_add_ghost(s, a, GK_PERIODIC, 2 * code);
                s->pos[3 * g + k] -= L;
            }
        }
    }
}

void periodic_delta(const struct periodic *p, const double *a, const double *b, double d[3])
{
    for (int k = 0; k < 3; k++) {
        d[k] = a[k] - b[k];
        if (k < p->dim && p->on[k]) {
            const double L = p->hi[k] - p->lo[k];
            d[k] -= L * nearbyint(d[k] / L);
        }
    }
}
