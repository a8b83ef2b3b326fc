/* checkpoint.c - what a restart needs, and the checkpoint file (see checkpoint.h).
 *
 * A checkpoint holds everything a step reads that is not rebuilt from the positions; the
 * ghosts, cells, neighbour lists, the decomposition and each rank's boundary points are
 * rebuilt on restart, on any number of ranks. The file (HDF5, written collectively by
 * snap_checkpoint_write through PATH.tmp, fsync'ed, renamed into place; snapshot.c):
 *
 *   /                      root attributes
 *     format               string "inletsph checkpoint"
 *     format_version       int64, 1
 *     dim                  int64, 2 or 3
 *     n_particles          int64, N (owned particles of all ranks; no ghosts)
 *     <state> and <state>_unit
 *                          float64 scalar and its unit (string), the run state below
 *   /particles             group: one dataset per F_CKPT field of fields.def, in the
 *                          stored precision, little-endian: pos, vel (N, 3) float64; rho,
 *                          mass, pres, nut (N) float64; id (N) int64; type (N) int32;
 *                          wdist (N), wnorm (N, 3) float64; wedge (N) int32; lmix, divt
 *                          (N) float64. Each with string attributes unit and description,
 *                          chunked (at most 4 MiB a chunk, set by N) with the Fletcher32
 *                          checksum, which HDF5 checks on reading (files without it load).
 *                          Rows: rank 0's particles, then rank 1's, ... in store order.
 *
 * Run state (root attributes; counts are exact as float64 up to 2^53):
 *   time (s), step (1)           the time and step reached
 *   n_initial, n_inflow, n_left  particles made at set-up, entered by inflow, left through
 *                                open faces (sums over ranks)
 *   n_sink<q>, gauge_n<q>        particles removed by sink q, net crossings of gauge q
 *                                (sums over ranks)
 *   n_rain                       rain particles released (the same on every rank)
 *   rain_acc<q> (m3)             volume rain box q owes but has not released
 *   rain_count<q>                drops box q has drawn: on restart the generator draws
 *                                as many again (dim numbers a drop) to continue its sequence
 * On restart the sums go to rank 0 (the others start from 0), so every sum over ranks,
 * and so the mass balance, continues unchanged. The state takes 6 + sinks + gauges +
 * 2 x rain boxes of the SNAP_MAX_ATTRS (32) pairs a file holds; more fail ckpt_write. */
#include "checkpoint.h"

#include <stdio.h>
#include <stdlib.h>

#include "path.h"
#include "sim.h"
#include "snapshot.h"

/* Run state as checkpoint attributes: the counters summed over ranks (collective). */
static int state_attrs(const struct sim *m, struct snap_attrs *a, struct err_msg *e)
{
    const struct src_state *st = &m->src;
    const int nsk = st->nsink, ng = st->ngauge;
    int64_t *ci = err_malloc((size_t)(4 + nsk) * 2 * sizeof *ci), *gi = ci + 4 + nsk;
    double *cd = err_malloc((size_t)(ng + 1) * 2 * sizeof *cd), *gd = cd + ng + 1;
    ci[0] = m->n_initial, ci[1] = st->n_inflow, ci[2] = st->n_left, ci[3] = 0;
    for (int q = 0; q < nsk; q++) ci[4 + q] = st->n_sink[q];
    for (int q = 0; q < ng; q++) cd[q] = (double)st->gauge_n[q];
    cd[ng] = 0.0;
    MPI_Allreduce(ci, gi, 4 + nsk, MPI_INT64_T, MPI_SUM, m->comm);
    MPI_Allreduce(cd, gd, ng + 1, MPI_DOUBLE, MPI_SUM, m->comm);
    snap_attrs_init(a);
    char name[SNAP_NAME_LEN];
    int rc = snap_attrs_set(a, "time", m->t, "s", e);
    rc |= snap_attrs_set(a, "step", (double)m->step, "1", e);
    rc |= snap_attrs_set(a, "n_initial", (double)gi[0], "1", e);
    rc |= snap_attrs_set(a, "n_inflow", (double)gi[1], "1", e);
    rc |= snap_attrs_set(a, "n_rain", (double)st->n_rain, "1", e);
    rc |= snap_attrs_set(a, "n_left", (double)gi[2], "1", e);
    for (int q = 0; q < nsk && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "n_sink%d", q);
        rc |= snap_attrs_set(a, name, (double)gi[4 + q], "1", e);
    }
    for (int q = 0; q < ng && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "gauge_n%d", q);
        rc |= snap_attrs_set(a, name, gd[q], "1", e);
    }
    for (int q = 0; q < st->nrain && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "rain_acc%d", q);
        rc |= snap_attrs_set(a, name, st->rain[q].acc, "m3", e);
        snprintf(name, sizeof name, "rain_count%d", q);
        rc |= snap_attrs_set(a, name, (double)st->rain[q].count, "1", e);
    }
    free(ci);
    free(cd);
    return rc == ISPH_OK ? ISPH_OK : ISPH_ERR;
}

int ckpt_write(const struct sim *m, const char *path, struct err_msg *e)
{
    struct snap_attrs a;
    if (state_attrs(m, &a, e) != ISPH_OK) return ISPH_ERR; /* same on every rank */
    return snap_checkpoint_write(path, &m->s, &a, m->comm, e);
}

static int get_attr(const struct snap_attrs *a, const char *name, double *v, struct err_msg *e)
{
    return snap_attrs_get(a, name, v, NULL, e);
}

/* The run state from the attributes a into m: time, step and the counters (their sums on
 * rank 0), and the rain generators advanced to where they were. ISPH_ERR naming the first
 * attribute missing. */
static int state_apply(struct sim *m, const struct snap_attrs *a, struct err_msg *e)
{
    struct src_state *st = &m->src;
    double v;
    char name[SNAP_NAME_LEN];
    int rc = get_attr(a, "time", &m->t, e);
    if (rc == ISPH_OK) rc = get_attr(a, "step", &v, e), m->step = (long)v;
    if (rc == ISPH_OK) rc = get_attr(a, "n_initial", &v, e), m->n_initial = m->rank == 0 ? (int64_t)v : 0;
    if (rc == ISPH_OK) rc = get_attr(a, "n_inflow", &v, e), st->n_inflow = m->rank == 0 ? (int64_t)v : 0;
    if (rc == ISPH_OK) rc = get_attr(a, "n_rain", &v, e), st->n_rain = (int64_t)v;
    if (rc == ISPH_OK) rc = get_attr(a, "n_left", &v, e), st->n_left = m->rank == 0 ? (int64_t)v : 0;
    for (int q = 0; q < st->nsink && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "n_sink%d", q);
        rc = get_attr(a, name, &v, e);
        st->n_sink[q] = m->rank == 0 ? (int64_t)v : 0;
    }
    for (int q = 0; q < st->ngauge && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "gauge_n%d", q);
        rc = get_attr(a, name, &v, e);
        st->gauge_n[q] = m->rank == 0 ? (int64_t)v : 0;
    }
    for (int q = 0; q < st->nrain && rc == ISPH_OK; q++) {
        snprintf(name, sizeof name, "rain_acc%d", q);
        rc = get_attr(a, name, &st->rain[q].acc, e);
        snprintf(name, sizeof name, "rain_count%d", q);
        if (rc == ISPH_OK) rc = get_attr(a, name, &v, e);
        /* replay the drops drawn so far, so the generator continues where it was */
        st->rain[q].count = (int64_t)v;
        for (int64_t c = 0; c < st->rain[q].count * st->dim; c++) gsl_rng_uniform(st->rain[q].rng);
    }
    return rc;
}

int ckpt_read(struct sim *m, const char *path, struct err_msg *e)
{
    struct snap_attrs a;
    struct part_store in;
    part_init(&in, m->s.dim);
    /* every rank reads a slice; the particles then migrate to their owners */
    int rc = snap_checkpoint_read(path, &in, &a, m->comm, e);
    char sp[PATH_SHOWN];
    if (rc == ISPH_OK && in.dim != m->s.dim)
        rc = err_set(e, "%s: checkpoint is %d-D, the scene %d-D", path_shown(path, sp), in.dim, m->s.dim);
    int bad = rc != ISPH_OK, any;
    MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, m->comm);
    if (any) {
        if (!bad) err_set(e, "%s: checkpoint could not be read on another rank", path_shown(path, sp));
        part_free(&in);
        return ISPH_ERR;
    }
    if (state_apply(m, &a, e) != ISPH_OK) {
        char why[ERR_MSG_LEN / 2]; /* err_set must not read the text it writes */
        snprintf(why, sizeof why, "%.511s", e->text);
        part_free(&in);
        return err_set(e, "%s: not a checkpoint of this scene (%s)", path_shown(path, sp), why);
    }
    part_free(&m->s);
    m->s = in;
    return ISPH_OK;
}
