/* particles.c - structure-of-arrays storage generated from fields.def. */
#include "particles.h"

#include <stdlib.h>
#include <string.h>

#include "errors.h"

#define IS_INT_int64_t 1
#define IS_INT_int32_t 1
#define IS_INT_double 0
#define IS_INT_float 0
#define IS_INT(t) IS_INT_##t

const struct part_field_desc part_fields[] = {
#define FIELD(name, ctype, ncomp, unit, desc, flags) \
    {#name, unit, desc, sizeof(ctype), ncomp, flags, IS_INT(ctype)},
#include "fields.def"
};
const int part_nfields = sizeof part_fields / sizeof part_fields[0];

void *part_field_ptr(const struct part_store *s, int f)
{
    int k = 0;
#define FIELD(name, ctype, ncomp, unit, desc, flags) \
    if (k++ == f) return (void *)s->name;
#include "fields.def"
    err_fatal("no field %d", f);
}

void part_init(struct part_store *s, int dim)
{
    memset(s, 0, sizeof *s);
    s->dim = dim;
}

void part_free(struct part_store *s)
{
#define FIELD(name, ctype, ncomp, unit, desc, flags) free(s->name);
#include "fields.def"
    free(s->ghost_src);
    free(s->ghost_kind);
    free(s->ghost_key);
    int dim = s->dim;
    memset(s, 0, sizeof *s);
    s->dim = dim;
}

void part_reserve(struct part_store *s, size_t n_total)
{
    if (n_total <= s->cap) return;
    size_t cap = s->cap ? s->cap : 1024;
    while (cap < n_total) cap += cap / 2;
#define FIELD(name, ctype, ncomp, unit, desc, flags)               \
    s->name = err_realloc(s->name, cap * (ncomp) * sizeof(ctype)); \
    memset(s->name + s->cap * (ncomp), 0, (cap - s->cap) * (ncomp) * sizeof(ctype));
#include "fields.def"
    s->cap = cap;
}

static void ghost_reserve(struct part_store *s, size_t ng)
{
    if (ng <= s->ghost_cap) return;
    size_t cap = s->ghost_cap ? s->ghost_cap : 1024;
    while (cap < ng) cap += cap / 2;
    s->ghost_src = err_realloc(s->ghost_src, cap * sizeof *s->ghost_src);
    s->ghost_kind = err_realloc(s->ghost_kind, cap * sizeof *s->ghost_kind);
    s->ghost_key = err_realloc(s->ghost_key, cap * sizeof *s->ghost_key);
    s->ghost_cap = cap;
}

size_t part_add(struct part_store *s, const double pos[3], const double vel[3], double rho, double mass,
                int64_t id, int type)
{
    err_assert(s->n_ghost == 0);
    part_reserve(s, s->n + 1);
    size_t i = s->n++;
#define FIELD(name, ctype, ncomp, unit, desc, flags) \
    memset(s->name + i * (ncomp), 0, (ncomp) * sizeof(ctype));
#include "fields.def"
    for (int k = 0; k < 3; k++) {
        s->pos[3 * i + k] = k < s->dim ? pos[k] : 0.0;
        s->vel[3 * i + k] = k < s->dim ? vel[k] : 0.0;
    }
    s->rho[i] = rho;
    s->mass[i] = mass;
    s->id[i] = id;
    s->type[i] = type;
    s->wdist[i] = 1e30;
    return i;
}

void part_clear_ghosts(struct part_store *s) { s->n_ghost = 0; }

size_t part_add_ghost(struct part_store *s, size_t src, int kind, int64_t sub)
{
    size_t g = s->n + s->n_ghost;
    part_reserve(s, g + 1);
    ghost_reserve(s, s->n_ghost + 1);
#define FIELD(name, ctype, ncomp, unit, desc, flags) \
    if ((flags)&F_GHOST) memcpy(s->name + g * (ncomp), s->name + src * (ncomp), (ncomp) * sizeof(ctype));
#include "fields.def"
    s->ghost_src[s->n_ghost] = (int64_t)src;
    s->ghost_kind[s->n_ghost] = (int8_t)kind;
    s->ghost_key[s->n_ghost] = part_key(s, src) + sub;
    s->n_ghost++;
    return g;
}

size_t part_add_ghost_raw(struct part_store *s, int kind, int64_t key)
{
    size_t g = s->n + s->n_ghost;
    part_reserve(s, g + 1);
    ghost_reserve(s, s->n_ghost + 1);
    s->ghost_src[s->n_ghost] = -1;
    s->ghost_kind[s->n_ghost] = (int8_t)kind;
    s->ghost_key[s->n_ghost] = key;
    s->n_ghost++;
    return g;
}

void part_compact(struct part_store *s, const unsigned char *keep)
{
    err_assert(s->n_ghost == 0);
    size_t j = 0;
    for (size_t i = 0; i < s->n; i++) {
        if (!keep[i]) continue;
        if (j != i) {
#define FIELD(name, ctype, ncomp, unit, desc, flags) \
    memcpy(s->name + j * (ncomp), s->name + i * (ncomp), (ncomp) * sizeof(ctype));
#include "fields.def"
        }
        j++;
    }
    s->n = j;
}

void part_permute(struct part_store *s, const size_t *perm)
{
    err_assert(s->n_ghost == 0);
    size_t n = s->n;
    if (n == 0) return;
    size_t maxb = 0;
#define FIELD(name, ctype, ncomp, unit, desc, flags) \
    if ((ncomp) * sizeof(ctype) > maxb) maxb = (ncomp) * sizeof(ctype);
#include "fields.def"
    unsigned char *tmp = err_malloc(n * maxb);
#define FIELD(name, ctype, ncomp, unit, desc, flags)                                       \
    {                                                                                      \
        ctype *t = (ctype *)tmp;                                                           \
        for (size_t k = 0; k < n; k++)                                                     \
            memcpy(t + k * (ncomp), s->name + perm[k] * (ncomp), (ncomp) * sizeof(ctype)); \
        memcpy(s->name, t, n *(ncomp) * sizeof(ctype));                                    \
    }
#include "fields.def"
    free(tmp);
}

int part_check_ids(const struct part_store *s, const char *what, int64_t first_row, struct err_msg *e)
{
    for (size_t i = 0; i < s->n; i++)
        if (s->id[i] < 0 || s->id[i] > PART_ID_MAX)
            return err_set(e, "%s: particle id %lld in row %lld (allowed: 0 to %lld)", what,
                           (long long)s->id[i], (long long)(first_row + (int64_t)i), (long long)PART_ID_MAX);
    return ISPH_OK;
}

size_t part_bytes_per_particle(void)
{
    size_t b = 0;
#define FIELD(name, ctype, ncomp, unit, desc, flags) b += (ncomp) * sizeof(ctype);
#include "fields.def"
    return b;
}
