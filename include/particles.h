#ifndef ISPH_PARTICLES_H
#define ISPH_PARTICLES_H
/* Particle storage in structure-of-arrays form, driven by fields.def.
 * Entries [0, n) are owned particles; [n, n + n_ghost) are ghost copies (periodic
 * images, wall images, MPI halo) rebuilt every step and never integrated. */
#include <stddef.h>
#include <stdint.h>

#define F_OUT 1u
#define F_CKPT 2u
#define F_GHOST 4u

enum part_type {
    PT_FLUID = 0,  /* integrated by the SPH equations */
    PT_INFLOW = 1, /* inflow buffer: moves at the prescribed velocity, becomes fluid at the plane */
};

enum ghost_kind {
    GK_PERIODIC = 0, /* shifted copy across a periodic face */
    GK_WALL = 1,     /* mirror image across the local wall plane */
    GK_HALO = 2,     /* copy of a particle owned by another rank */
};

struct part_store {
    int dim;        /* 2 or 3 (components beyond dim are kept 0) */
    size_t n;       /* owned particles */
    size_t n_ghost; /* ghost entries after the owned ones */
    size_t cap;     /* allocated entries */
#define FIELD(name, ctype, ncomp, unit, desc, flags) ctype *name;
#include "fields.def"
    /* ghost bookkeeping, index g - n for ghost g */
    int64_t *ghost_src; /* local source index (periodic, wall) or -1 (halo) */
    int8_t *ghost_kind; /* enum ghost_kind */
    int64_t *ghost_key; /* global sort key (part_key) */
    size_t ghost_cap;
};

/* Global sort key of entry i, the same on every rank and for every rank count: link cells
 * order their entries by it, which fixes the summation order of every particle's sums.
 * Owned: id << 8. A ghost adds to its source's key a sub-code in the low 8 bits: bits 0-2
 * the wall-image reflection mask (1-7), bits 3-7 the periodic shifts (sum over axes k of
 * 3^k times 1 for +L, 2 for -L). Ids must stay in [0, PART_ID_MAX] (the snapshot and
 * checkpoint readers refuse others); the shift is done unsigned, so that the key of any id
 * is defined (a signed left shift of a negative id is undefined behaviour). */
#define PART_KEY_SHIFT 8
#define PART_KEY_IMAGE 7
#define PART_ID_MAX ((INT64_C(1) << 55) - 1) /* largest id whose keys stay below 2^63 */
static inline int64_t part_key(const struct part_store *s, size_t i)
{
    return i < s->n ? (int64_t)((uint64_t)s->id[i] << PART_KEY_SHIFT) : s->ghost_key[i - s->n];
}
/* 1 if entry i is a wall image (or a periodic or halo copy of one): not real fluid. */
static inline int part_is_image(const struct part_store *s, size_t i)
{
    return i >= s->n && (s->ghost_key[i - s->n] & PART_KEY_IMAGE) != 0;
}

/* Static description of a field, generated from fields.def. */
struct part_field_desc {
    const char *name, *unit, *desc;
    size_t elem_size; /* bytes of one component */
    int ncomp;
    unsigned flags;
    int is_int; /* 1 for integer types */
};
extern const struct part_field_desc part_fields[];
extern const int part_nfields;

/* Address of field f's array in s (as void*). */
void *part_field_ptr(const struct part_store *s, int f);

void part_init(struct part_store *s, int dim);
void part_free(struct part_store *s);
/* Ensure capacity for n_total entries (owned + ghosts); contents kept. */
void part_reserve(struct part_store *s, size_t n_total);
/* Append one owned particle (ghosts must be cleared first); returns its index. */
size_t part_add(struct part_store *s, const double pos[3], const double vel[3], double rho, double mass,
                int64_t id, int type);
/* Drop all ghost entries. */
void part_clear_ghosts(struct part_store *s);
/* Append a ghost copy of entry src (all F_GHOST fields), key part_key(src) + sub;
 * returns its index. */
size_t part_add_ghost(struct part_store *s, size_t src, int kind, int64_t sub);
/* Append an empty ghost entry of the given kind and key (a halo entry filled by the
 * caller); returns its index. */
size_t part_add_ghost_raw(struct part_store *s, int kind, int64_t key);
/* Remove owned particles with keep[i] == 0, preserving order; ghosts must be cleared. */
void part_compact(struct part_store *s, const unsigned char *keep);
/* Reorder owned particles: new index k holds old index perm[k]; ghosts must be cleared. */
void part_permute(struct part_store *s, const size_t *perm);
/* Check that the owned ids lie in [0, PART_ID_MAX] (a file read back may hold anything).
 * Returns ISPH_OK, or ISPH_ERR with "WHAT: particle id I in row R (allowed: ...)" in e,
 * R counted from `first_row` for entry 0. */
struct err_msg;
int part_check_ids(const struct part_store *s, const char *what, int64_t first_row, struct err_msg *e);
/* Bytes used per allocated entry, over all fields. */
size_t part_bytes_per_particle(void);

#endif
