/* halo.c - migration and halo exchange (see halo.h).
 *
 * Messages are packed field by field (one memcpy run per field and rank), in the order
 * of fields.def, one block per destination rank in rank order. A rank talks only to the
 * ranks it has entries for and to those that have entries for it (slab neighbours, column
 * neighbours, the ranks across a periodic face, after a repartition the old owners), so
 * its cost per exchange does not grow with the rank count:
 *  1. counts (migration, halo build: who sends is not known to the receiver): each rank
 *     sends its entry count to every rank it has entries for with a synchronous send
 *     (MPI_Issend) and receives counts from any rank (MPI_Iprobe) until a non-blocking
 *     barrier completes, entered once its own sends were all received: then every count
 *     sent to it has arrived (the NBX algorithm, Hoefler, Siebert & Lumsdaine 2010). The
 *     counts of two consecutive exchanges go under alternating tags, since a rank may start
 *     the next one while another still probes for this one's;
 *  2. data: a receive posted per sending rank at its block of the receive buffer (blocks
 *     in rank order), a send per receiving rank, then MPI_Waitall;
 *  3. unpacking in rank order of the senders, so the received entries come in the order
 *     an all-to-all exchange gives.
 * A velocity or nut refresh sends to and receives from the ranks of the last halo build,
 * with its counts: step 2 only. The exchanges use a communicator of their own (a
 * duplicate), so that no other message can match their tags. */
#include "halo.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "errors.h"

/* pseudo-field index for the global keys of halo messages */
#define KEY_FIELD (-1)

/* Message tags: the counts of step 1 (two, alternating), the data of step 2. */
#define TAG_COUNT 1
#define TAG_DATA 3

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
    h->to = err_calloc(P, sizeof *h->to);
    h->from = err_calloc(P, sizeof *h->from);
    h->cur = err_calloc(P, sizeof *h->cur);
    h->req = err_calloc(2 * P, sizeof *h->req);
    MPI_Comm_dup(comm, &h->comm);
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
    free(h->to);
    free(h->from);
    free(h->cur);
    free(h->req);
    if (h->comm != MPI_COMM_NULL && h->nranks) MPI_Comm_free(&h->comm);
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

void halo_set_walls(struct halo *h, const struct decomp *d, const double *normal, const double *pos, size_t n)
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
static size_t pack(const struct part_store *s, const size_t *idx, size_t n, unsigned flags, int with_key,
                   unsigned char *out)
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

static int cmp_int(const void *a, const void *b)
{
    const int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Start a send list: the counts of the last one back to 0. */
static void send_reset(struct halo *h)
{
    for (int q = 0; q < h->nto; q++) h->scount[h->to[q]] = 0;
    h->nto = 0;
}

/* One more entry for rank r. */
static void send_add(struct halo *h, int r)
{
    if (h->scount[r]++ == 0) h->to[h->nto++] = r;
}

/* The destinations in rank order and their blocks (sdispl); returns the entries. */
static size_t send_layout(struct halo *h)
{
    qsort(h->to, (size_t)h->nto, sizeof *h->to, cmp_int);
    size_t off = 0;
    for (int q = 0; q < h->nto; q++) {
        h->sdispl[h->to[q]] = (int)off;
        off += (size_t)h->scount[h->to[q]];
    }
    return off;
}

/* Step 1 of the file comment: h->from and h->rcount from the other ranks' send lists. */
static void counts_sparse(struct halo *h)
{
    const int tag = TAG_COUNT + (int)(h->rounds++ & 1);
    for (int q = 0; q < h->nfrom; q++) h->rcount[h->from[q]] = 0;
    h->nfrom = 0;
    for (int q = 0; q < h->nto; q++)
        MPI_Issend(&h->scount[h->to[q]], 1, MPI_INT, h->to[q], tag, h->comm, &h->req[q]);
    h->n_msgs += h->nto;
    MPI_Request barrier = MPI_REQUEST_NULL;
    int in_barrier = 0, done = 0;
    while (!done) {
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, tag, h->comm, &flag, &st);
        if (flag) {
            const int r = st.MPI_SOURCE;
            MPI_Recv(&h->rcount[r], 1, MPI_INT, r, tag, h->comm, MPI_STATUS_IGNORE);
            h->from[h->nfrom++] = r;
        }
        if (in_barrier) {
            MPI_Test(&barrier, &done, MPI_STATUS_IGNORE);
        } else {
            int sent = 0;
            MPI_Testall(h->nto, h->req, &sent, MPI_STATUSES_IGNORE);
            if (sent) {
                MPI_Ibarrier(h->comm, &barrier);
                in_barrier = 1;
            }
        }
    }
    qsort(h->from, (size_t)h->nfrom, sizeof *h->from, cmp_int);
}

/* Step 2: the blocks of h->sbuf (eb bytes per entry) to h->to, those of h->from into
 * h->rbuf in rank order (rdispl). Returns the entries received. */
static size_t exchange(struct halo *h, size_t eb, size_t nsend)
{
    size_t nrecv = 0;
    for (int q = 0; q < h->nfrom; q++) {
        h->rdispl[h->from[q]] = (int)nrecv;
        nrecv += (size_t)h->rcount[h->from[q]];
    }
    err_assert(nsend * eb < (size_t)INT_MAX && nrecv * eb < (size_t)INT_MAX);
    grow(&h->rbuf, &h->cap_rbuf, nrecv * eb + 1);
    MPI_Request *rq = h->req;
    for (int q = 0; q < h->nfrom; q++) {
        const int r = h->from[q];
        MPI_Irecv(h->rbuf + (size_t)h->rdispl[r] * eb, h->rcount[r] * (int)eb, MPI_BYTE, r, TAG_DATA, h->comm,
                  rq++);
    }
    for (int q = 0; q < h->nto; q++) {
        const int r = h->to[q];
        MPI_Isend(h->sbuf + (size_t)h->sdispl[r] * eb, h->scount[r] * (int)eb, MPI_BYTE, r, TAG_DATA, h->comm,
                  rq++);
    }
    MPI_Waitall((int)(rq - h->req), h->req, MPI_STATUSES_IGNORE);
    h->n_msgs += h->nto;
    return nrecv;
}

/* Pack the send list (grouped by rank) into h->sbuf, one block per rank. */
static void pack_blocks(struct halo *h, const struct part_store *s, unsigned flags, int with_key, size_t eb)
{
    grow(&h->sbuf, &h->cap_sbuf, h->nsend * eb + 1);
    for (int q = 0; q < h->nto; q++) {
        const int r = h->to[q];
        pack(s, h->sidx + h->sdispl[r], (size_t)h->scount[r], flags, with_key,
             h->sbuf + (size_t)h->sdispl[r] * eb);
    }
}

static void ensure_sidx(struct halo *h, size_t n)
{
    if (n <= h->cap_sidx) return;
    h->cap_sidx = n + n / 2 + 64;
    h->sidx = err_realloc(h->sidx, h->cap_sidx * sizeof *h->sidx);
}

/* Unpack the blocks received by the last exchange, in rank order of their senders, into
 * entries [at, at + received) of s; keys (if key) into key[0..received). */
static void unpack_blocks(const struct halo *h, struct part_store *s, size_t at, unsigned flags, int64_t *key,
                          size_t eb)
{
    for (int q = 0; q < h->nfrom; q++) {
        const int r = h->from[q];
        const size_t o = (size_t)h->rdispl[r];
        unpack(s, at + o, (size_t)h->rcount[r], flags, key ? key + o : NULL, h->rbuf + o * eb);
    }
}

/* Pair np of the send list: entry e to rank r (the list grows as needed). */
static void pair_put(struct halo *h, size_t np, size_t e, int r)
{
    if (np >= h->cap_pair) {
        h->cap_pair = 2 * np + 1024;
        h->pair_e = err_realloc(h->pair_e, h->cap_pair * sizeof *h->pair_e);
        h->pair_r = err_realloc(h->pair_r, h->cap_pair * sizeof *h->pair_r);
    }
    h->pair_e[np] = e;
    h->pair_r[np] = r;
    send_add(h, r);
}

/* h->sidx from the np (entry, rank) pairs in entry order: grouped by destination in rank
 * order, in entry order within a destination. */
static void send_list(struct halo *h, size_t np)
{
    h->nsend = send_layout(h);
    ensure_sidx(h, h->nsend + 1);
    for (int q = 0; q < h->nto; q++) h->cur[h->to[q]] = h->sdispl[h->to[q]];
    for (size_t q = 0; q < np; q++) h->sidx[h->cur[h->pair_r[q]]++] = h->pair_e[q];
}

void halo_migrate(struct halo *h, const struct decomp *d, struct part_store *s)
{
    err_assert(s->n_ghost == 0);
    const double t0 = MPI_Wtime();
    if (h->nranks == 1) return;
    unsigned char *keep = err_malloc(s->n + 1);
    send_reset(h);
    size_t np = 0;
    for (size_t a = 0; a < s->n; a++) {
        const int r = decomp_owner(d, s->pos + 3 * a);
        keep[a] = r == d->rank;
        if (!keep[a]) pair_put(h, np++, a, r);
    }
    send_list(h, np);
    const size_t eb = entry_bytes(0, 0);
    pack_blocks(h, s, 0, 0, eb);
    counts_sparse(h);
    const size_t nrecv = exchange(h, eb, h->nsend);
    if (h->nsend) part_compact(s, keep);
    const size_t at = s->n;
    part_reserve(s, at + nrecv);
    unpack_blocks(h, s, at, 0, NULL, eb);
    s->n = at + nrecv;
    h->n_migrated += (long long)h->nsend;
    free(keep);
    h->t_migrate += MPI_Wtime() - t0;
}

size_t halo_targets(const struct halo *h, const struct decomp *d, const double *x, int rank, int *out)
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
            if (r == rank) continue;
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
    h->first = s->n + s->n_ghost;
    h->nrecv = 0;
    if (h->nranks == 1) return;
    const size_t nloc = s->n + s->n_ghost;
    send_reset(h);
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
        const size_t m = halo_targets(h, d, s->pos + 3 * e, d->rank, tg);
        for (size_t q = 0; q < m; q++) pair_put(h, np++, e, tg[q]);
    }
    free(near);
    send_list(h, np);
    const size_t eb = entry_bytes(F_GHOST, 1);
    pack_blocks(h, s, F_GHOST, 1, eb);
    counts_sparse(h);
    const size_t nrecv = exchange(h, eb, h->nsend);
    part_reserve(s, nloc + nrecv);
    int64_t *key = err_malloc((nrecv + 1) * sizeof *key);
    unpack_blocks(h, s, nloc, F_GHOST, key, eb);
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
    /* the same entries as the build before it: its ranks and counts */
    const size_t nrecv = exchange(h, eb, h->nsend);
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
