/* halo.c - migration and halo exchange (see halo.h).
 *
 * Messages are packed field by field (one memcpy run per field and rank), in the order
 * of fields.def, and exchanged with MPI_Alltoallv: counts first, then bytes. */
#include "halo.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"

/* pseudo-field index for the global keys of halo messages */
#define KEY_FIELD (-1)

void halo_init(struct halo *h, MPI_Comm comm, double support, double ysample)
{
    memset(h, 0, sizeof *h);
    MPI_Comm_size(comm, &h->nranks);
    h->support = support;
    h->ysample = ysample;
    const size_t P = (size_t)h->nranks;
    h->scount = err_calloc(P, sizeof *h->scount);
    h->sdispl = err_calloc(P, sizeof *h->sdispl);
    h->rcount = err_calloc(P, sizeof *h->rcount);
    h->rdispl = err_calloc(P, sizeof *h->rdispl);
    h->mark = err_calloc(P, sizeof *h->mark);
}

void halo_free(struct halo *h)
{
    free(h->scount);
    free(h->sdispl);
    free(h->rcount);
    free(h->rdispl);
    free(h->sidx);
    free(h->sbuf);
    free(h->rbuf);
    free(h->mark);
    free(h->ext_s);
    free(h->ext_c);
    free(h->pair_e);
    free(h->pair_r);
    memset(h, 0, sizeof *h);
}

/* ext[i] = max over points in cells i-1..i+1 (wrapping: conservative) of |n_k|. */
static double *wall_extent(const double *normal, const double *pos, size_t n, int k, double lo, double w,
                           int ncell)
{
    double *own = err_calloc((size_t)ncell, sizeof *own), *ext = err_calloc((size_t)ncell, sizeof *ext);
    for (size_t p = 0; p < n && k >= 0; p++) {
        const double t = floor((pos[3 * p + k] - lo) / w);
        const int i = t < 0 ? 0 : t >= ncell ? ncell - 1 : (int)t;
        const double c = fabs(normal[3 * p + k]);
        if (c > own[i]) own[i] = c;
    }
    for (int i = 0; i < ncell; i++)
        for (int d = -1; d <= 1; d++) {
            const int j = (i + d + ncell) % ncell;
            if (own[j] > ext[i]) ext[i] = own[j];
        }
    free(own);
    return ext;
}

void halo_set_walls(struct halo *h, const struct decomp *d, const double *normal, const double *pos,
                    size_t n)
{
    free(h->ext_s);
    free(h->ext_c);
    h->ext_s = wall_extent(normal, pos, n, d->axis, d->lo[d->axis], d->w, d->ns);
    h->ext_c = wall_extent(normal, pos, n, d->axis2, d->axis2 >= 0 ? d->lo[d->axis2] : 0.0, d->w, d->nc_max);
}

/* Distance from x to cell i of [lo + i w, lo + (i+1) w), the end cells open to infinity. */
static double cell_gap(double x, double lo, double w, int i, int ncell)
{
    const double a = lo + i * w, b = lo + (i + 1) * w;
    if (x < a && i > 0) return a - x;
    if (x >= b && i < ncell - 1) return x - b;
    return 0.0;
}

static size_t field_bytes(int f) { return part_fields[f].elem_size * (size_t)part_fields[f].ncomp; }

/* Bytes of one entry over the fields with any of `flags` (all fields if flags == 0),
 * plus the key if with_key. */
static size_t entry_bytes(unsigned flags, int with_key)
{
    size_t b = with_key ? sizeof(int64_t) : 0;
    for (int f = 0; f < part_nfields; f++)
        if (!flags || (part_fields[f].flags & flags)) b += field_bytes(f);
    return b;
}

static void grow(unsigned char **buf, size_t *cap, size_t need)
{
    if (need <= *cap) return;
    *cap = need + need / 2 + 4096;
    free(*buf);
    *buf = err_malloc(*cap);
}

/* Pack entries idx[0..n) field by field at out; returns bytes written. */
static size_t pack(const struct part_store *s, const size_t *idx, size_t n, unsigned flags,
                   int with_key, unsigned char *out)
{
    unsigned char *o = out;
    if (with_key)
        for (size_t q = 0; q < n; q++, o += sizeof(int64_t)) {
            const int64_t k = part_key(s, idx[q]);
            memcpy(o, &k, sizeof k);
        }
    for (int f = 0; f < part_nfields; f++) {
        if (flags && !(part_fields[f].flags & flags)) continue;
        const size_t fb = field_bytes(f);
        const unsigned char *src = part_field_ptr(s, f);
        for (size_t q = 0; q < n; q++, o += fb) memcpy(o, src + idx[q] * fb, fb);
    }
    return (size_t)(o - out);
}

/* Unpack n entries packed by pack() into entries [at, at + n) of s (capacity reserved);
 * keys, if present, into key[0..n). Returns bytes read. */
static size_t unpack(struct part_store *s, size_t at, size_t n, unsigned flags, int64_t *key,
                     const unsigned char *in)
{
    const unsigned char *p = in;
    if (key) {
        memcpy(key, p, n * sizeof *key);
        p += n * sizeof *key;
    }
    for (int f = 0; f < part_nfields; f++) {
        if (flags && !(part_fields[f].flags & flags)) continue;
        const size_t fb = field_bytes(f);
        unsigned char *dst = part_field_ptr(s, f);
        memcpy(dst + at * fb, p, n * fb);
        p += n * fb;
    }
    return (size_t)(p - in);
}

/* Exchange: per-rank entry counts scount (sdispl by prefix), bytes per entry eb; fills
 * rcount/rdispl and h->rbuf. Returns entries received. */
static size_t exchange(struct halo *h, MPI_Comm comm, size_t eb, size_t nsend, int counts_known)
{
    const int P = h->nranks;
    /* a refresh sends the same entries as the build before it: the counts are known */
    if (!counts_known) MPI_Alltoall(h->scount, 1, MPI_INT, h->rcount, 1, MPI_INT, comm);
    size_t nrecv = 0;
    for (int r = 0; r < P; r++) {
        h->rdispl[r] = (int)nrecv;
        nrecv += (size_t)h->rcount[r];
    }
    err_assert(nsend * eb < (size_t)INT_MAX && nrecv * eb < (size_t)INT_MAX);
    grow(&h->rbuf, &h->cap_rbuf, nrecv * eb + 1);
    int *sc = err_malloc(4 * (size_t)P * sizeof *sc), *sd = sc + P, *rc = sd + P, *rd = rc + P;
    for (int r = 0; r < P; r++) {
        sc[r] = h->scount[r] * (int)eb;
        sd[r] = h->sdispl[r] * (int)eb;
        rc[r] = h->rcount[r] * (int)eb;
        rd[r] = h->rdispl[r] * (int)eb;
    }
    MPI_Alltoallv(h->sbuf, sc, sd, MPI_BYTE, h->rbuf, rc, rd, MPI_BYTE, comm);
    free(sc);
    return nrecv;
}

/* Pack the send list (grouped by rank) into h->sbuf, one block per rank. */
static void pack_blocks(struct halo *h, const struct part_store *s, unsigned flags, int with_key, size_t eb)
{
    grow(&h->sbuf, &h->cap_sbuf, h->nsend * eb + 1);
    for (int r = 0; r < h->nranks; r++)
        pack(s, h->sidx + h->sdispl[r], (size_t)h->scount[r], flags, with_key,
             h->sbuf + (size_t)h->sdispl[r] * eb);
}

static void ensure_sidx(struct halo *h, size_t n)
{
    if (n <= h->cap_sidx) return;
    h->cap_sidx = n + n / 2 + 64;
    h->sidx = err_realloc(h->sidx, h->cap_sidx * sizeof *h->sidx);
}

void halo_migrate(struct halo *h, const struct decomp *d, struct part_store *s)
{
    err_assert(s->n_ghost == 0);
    const double t0 = MPI_Wtime();
    const int P = h->nranks, me = d->rank;
    if (P == 1) return;
    int *dest = err_malloc((s->n + 1) * sizeof *dest);
    memset(h->scount, 0, (size_t)P * sizeof *h->scount);
    size_t nsend = 0;
    for (size_t a = 0; a < s->n; a++) {
        dest[a] = decomp_owner(d, s->pos + 3 * a);
        if (dest[a] != me) {
            h->scount[dest[a]]++;
            nsend++;
        }
    }
    size_t off = 0;
    for (int r = 0; r < P; r++) {
        h->sdispl[r] = (int)off;
        off += (size_t)h->scount[r];
    }
    ensure_sidx(h, nsend + 1);
    int *cur = err_malloc((size_t)P * sizeof *cur);
    memcpy(cur, h->sdispl, (size_t)P * sizeof *cur);
    unsigned char *keep = err_malloc(s->n + 1);
    for (size_t a = 0; a < s->n; a++) {
        keep[a] = dest[a] == me;
        if (!keep[a]) h->sidx[cur[dest[a]]++] = a;
    }
    h->nsend = nsend;
    const size_t eb = entry_bytes(0, 0);
    pack_blocks(h, s, 0, 0, eb);
    const size_t nrecv = exchange(h, d->comm, eb, nsend, 0);
    if (nsend) part_compact(s, keep);
    const size_t at = s->n;
    part_reserve(s, at + nrecv);
    size_t q = 0;
    for (int r = 0; r < P; r++) {
        unpack(s, at + q, (size_t)h->rcount[r], 0, NULL, h->rbuf + (size_t)h->rdispl[r] * eb);
        q += (size_t)h->rcount[r];
    }
    s->n = at + nrecv;
    h->n_migrated += (long long)nsend;
    free(dest);
    free(cur);
    free(keep);
    h->t_migrate += MPI_Wtime() - t0;
}

/* The ranks != this one that own a column within reach of position x, each once, into
 * out (room for nranks); returns their number. */
static size_t halo_targets(const struct halo *h, const struct decomp *d, const double *x, int *out)
{
    /* candidate cells within the largest reach, each kept if x is within its own reach
     * (support, plus the wall-law sample offset of the walls there), with a margin of
     * 1e-9 support against rounding */
    const double S = h->support * (1.0 + 1e-9), R = S + h->ysample;
    const double xa = x[d->axis], lo = d->lo[d->axis];
    const int i0 = decomp_slab(d, xa - R), i1 = decomp_slab(d, xa + R);
    int j0 = 0, j1 = 0;
    const double xb = d->nc > 1 ? x[d->axis2] : 0.0, lo2 = d->nc > 1 ? d->lo[d->axis2] : 0.0;
    if (d->nc > 1) {
        j0 = decomp_column(d, xb - R);
        j1 = decomp_column(d, xb + R);
    }
    size_t m = 0;
    for (int i = i0; i <= i1; i++) {
        const double ri = S + h->ysample * (h->ext_s ? h->ext_s[i] : 1.0);
        if (cell_gap(xa, lo, d->w, i, d->ns) >= ri) continue;
        for (int j = j0; j <= j1; j++) {
            if (d->nc > 1) {
                const double rj = S + h->ysample * (h->ext_c ? h->ext_c[j] : 1.0);
                if (cell_gap(xb, lo2, d->w, j, d->nc_max) >= rj) continue;
            }
            const int r = d->part[(size_t)i * (size_t)d->nc + (size_t)j];
            if (r == d->rank) continue;
            int seen = 0;
            for (size_t q = 0; q < m; q++) seen |= out[q] == r;
            if (!seen) out[m++] = r;
        }
    }
    return m;
}

void halo_build(struct halo *h, const struct decomp *d, struct part_store *s)
{
    const double t0 = MPI_Wtime();
    const int P = h->nranks;
    h->first = s->n + s->n_ghost;
    h->nrecv = 0;
    if (P == 1) return;
    const size_t nloc = s->n + s->n_ghost;
    memset(h->scount, 0, (size_t)P * sizeof *h->scount);
    int *tg = h->mark;
    /* slabs with no other rank's slab within reach send nothing: skip their entries
     * without the per-entry search (most of them); with columns every slab is searched */
    const int ks = (int)ceil((h->support * (1.0 + 1e-9) + h->ysample) / d->w) + 1;
    unsigned char *near = err_calloc((size_t)d->ns, 1);
    for (int i = 0; i < d->ns; i++)
        for (int j = i - ks; j <= i + ks && !near[i]; j++)
            for (int c = 0; c < d->nc && j >= 0 && j < d->ns; c++)
                if (d->nc > 1 || d->part[(size_t)j * (size_t)d->nc + (size_t)c] != d->rank) near[i] = 1;
    /* one search per entry: (entry, rank) pairs, then grouped by rank in entry order */
    size_t np = 0;
    for (size_t e = 0; e < nloc; e++) {
        if (!near[decomp_slab(d, s->pos[3 * e + d->axis])]) continue;
        const size_t m = halo_targets(h, d, s->pos + 3 * e, tg);
        if (np + m > h->cap_pair) {
            h->cap_pair = 2 * (np + m) + 1024;
            h->pair_e = err_realloc(h->pair_e, h->cap_pair * sizeof *h->pair_e);
            h->pair_r = err_realloc(h->pair_r, h->cap_pair * sizeof *h->pair_r);
        }
        for (size_t q = 0; q < m; q++) {
            h->pair_e[np] = e;
            h->pair_r[np++] = tg[q];
            h->scount[tg[q]]++;
        }
    }
    free(near);
    size_t off = 0;
    for (int r = 0; r < P; r++) {
        h->sdispl[r] = (int)off;
        off += (size_t)h->scount[r];
    }
    h->nsend = off;
    ensure_sidx(h, off + 1);
    int *cur = err_malloc((size_t)P * sizeof *cur);
    memcpy(cur, h->sdispl, (size_t)P * sizeof *cur);
    for (size_t q = 0; q < np; q++) h->sidx[cur[h->pair_r[q]]++] = h->pair_e[q];
    free(cur);
    const size_t eb = entry_bytes(F_GHOST, 1);
    pack_blocks(h, s, F_GHOST, 1, eb);
    const size_t nrecv = exchange(h, d->comm, eb, h->nsend, 0);
    part_reserve(s, nloc + nrecv);
    int64_t *key = err_malloc((nrecv + 1) * sizeof *key);
    size_t q = 0;
    for (int r = 0; r < P; r++) {
        unpack(s, nloc + q, (size_t)h->rcount[r], F_GHOST, key + q, h->rbuf + (size_t)h->rdispl[r] * eb);
        q += (size_t)h->rcount[r];
    }
    for (size_t k = 0; k < nrecv; k++) part_add_ghost_raw(s, GK_HALO, key[k]);
    free(key);
    h->nrecv = nrecv;
    h->n_halo_sum += (long long)nrecv;
    h->builds++;
    h->t_halo += MPI_Wtime() - t0;
}

/* Send again nf double fields (arrays arr[f] of ncomp[f] components) of the entries of
 * the last halo_build, as the owners hold them now. */
static void refresh(struct halo *h, const struct decomp *d, double *const *arr, const int *ncomp, int nf)
{
    if (h->nranks == 1) return;
    const double t0 = MPI_Wtime();
    size_t eb = 0;
    for (int f = 0; f < nf; f++) eb += (size_t)ncomp[f] * sizeof(double);
    grow(&h->sbuf, &h->cap_sbuf, h->nsend * eb + 1);
    for (size_t q = 0; q < h->nsend; q++) {
        unsigned char *o = h->sbuf + q * eb;
        for (int f = 0; f < nf; f++) {
            const size_t fb = (size_t)ncomp[f] * sizeof(double);
            memcpy(o, arr[f] + (size_t)ncomp[f] * h->sidx[q], fb);
            o += fb;
        }
    }
    const size_t nrecv = exchange(h, d->comm, eb, h->nsend, 1);
    err_assert(nrecv == h->nrecv);
    for (size_t q = 0; q < nrecv; q++) {
        const unsigned char *in = h->rbuf + q * eb;
        for (int f = 0; f < nf; f++) {
            const size_t fb = (size_t)ncomp[f] * sizeof(double);
            memcpy(arr[f] + (size_t)ncomp[f] * (h->first + q), in, fb);
            in += fb;
        }
    }
    h->t_halo += MPI_Wtime() - t0;
}

void halo_refresh_velocity(struct halo *h, const struct decomp *d, struct part_store *s)
{
    refresh(h, d, (double *const[]){s->vel, s->vvis}, (const int[]){3, 3}, 2);
}

void halo_refresh_nut(struct halo *h, const struct decomp *d, struct part_store *s)
{
    refresh(h, d, (double *const[]){s->nut}, (const int[]){1}, 1);
}
