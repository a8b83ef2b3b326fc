/* interface_replay.c - an inflow face replaying an interface file (see interface.h).
 *
 * The face is split into patches of ns x ns lattice slots (2-D: ns slots), ns the number of
 * this run's spacings nearest to the recording run's (at least 2): a patch is about one
 * recorded particle wide, which is as fine as the record resolves the flow. The outer
 * patches reach the face's edges, so the patches tile the face.
 *  1. Binning (iface_replay_open): a recorded crossing carries its mass over its footprint,
 *     a square of the recording dx centred on its crossing point (moved inside the face
 *     where it overhangs an edge), shared among the patches by overlap; per patch and
 *     recording interval this gives the net mass M (forward crossings less backward ones)
 *     and the mean velocity U of the forward crossings, weighted by their mass. The depth
 *     profile is where the crossings were: patches above the recorded water get no mass.
 *  2. Each step (iface_replay_advance), per patch: the mass owed over the step (M of the
 *     interval at a constant rate; an interval at the record's end is shorter) is added to
 *     the patch's accumulator. The rate to deliver, r = M / (T m) + acc / (T m) particles a
 *     second (the second term drains a remainder within one interval), at the normal speed
 *     Un of U needs n_act = ceil(r dx / Un) slots (at most the patch's): the lowest n_act
 *     slots of the patch move at max(Un, r dx / n_act), the others wait. A moving slot
 *     whose front particle would cross the face moves only if the accumulator holds that
 *     particle's mass, which it then gives: the mass delivered through a patch is the net
 *     mass recorded through it less the accumulator, which stays within a particle or two of
 *     0 while the flow lasts and falls below one particle's mass after the record ends. A
 *     backflow (M < 0) drives the accumulator below 0: the patch waits until the forward
 *     mass recorded after it has made up the deficit (the face cannot take fluid back).
 *  3. A slot's particles sit at face - sign ((L + 1/2) dx - D), L the layer of the id, D the
 *     distance the slot has moved: L < floor(D / dx + 1/2) have crossed. Every rank keeps
 *     D, the crossings and the accumulators of every slot and patch and takes the same
 *     decisions, so a rank moves and converts its own buffer particles without messages.
 * A buffer particle carries U with its normal part the slot's speed (0 while it waits), and
 * the hydrostatic pressure below its column's level: the top of the highest slot in use. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "interface.h"

struct iface_replay {
    int dim, axis, sign, vert; /* vert: the vertical axis if it lies in the face, else -1 */
    double face, dx, mass;     /* plane coordinate (m), spacing (m), particle mass (kg) */
    int nslot, nlayer;
    int nt, t[2], nq[2]; /* transverse axes and slots along each */
    int ns, np[2], npatch;
    int *patch;      /* per slot: its patch */
    int *order;      /* slots patch by patch, each patch's from the bottom up */
    int *first;      /* npatch + 1: each patch's slots in order[first[p] .. first[p + 1]) */
    int ncol, *col;  /* columns (slots above one another) and each slot's */
    double *zc;      /* per slot: its centre along the vertical (m) */
    double *edge[2]; /* patch edges along each transverse axis (np + 1 values, m) */
    int nint;
    double T, t_rec; /* recording interval, end of the record (s) */
    double rec_dx, rec_rho0;
    size_t nrec;
    double *M, *U;       /* per patch and interval: mass (kg), mean velocity (3, m/s) */
    double *acc, *given; /* per patch: mass owed, mass delivered (kg) */
    double *vlast;       /* per patch: the velocity of its last interval with mass (3) */
    double *D, *u;       /* per slot: distance moved (m), speed this step (m/s; 0: waits) */
    int64_t *c;          /* per slot: particles that crossed */
    double *vel;         /* per patch: velocity this step (3) */
    double *top;         /* per column: water level this step (m; NAN: none) */
    char path[SCENE_PATH_LEN];
};

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

/* Overlap of [a0, a1] with [b0, b1]. */
static double overlap(double a0, double a1, double b0, double b1)
{
    return fmax(0.0, fmin(a1, b1) - fmax(a0, b0));
}

/* The slots' patches, columns and order (bottom up within a patch); g_rp is cmp_slot's
 * context (qsort has none; used at set-up only). */
static const struct iface_replay *g_rp;
static int cmp_slot(const void *pa, const void *pb)
{
    const int a = *(const int *)pa, b = *(const int *)pb;
    const struct iface_replay *r = g_rp;
    if (r->patch[a] != r->patch[b]) return r->patch[a] - r->patch[b];
    if (r->zc[a] != r->zc[b]) return r->zc[a] < r->zc[b] ? -1 : 1;
    return a - b;
}

static void layout(struct iface_replay *r, const struct scene_inflow *si, const double *slot_x)
{
    r->npatch = 1;
    for (int q = 0; q < r->nt; q++) {
        const int k = r->t[q];
        const double ext = si->hi[k] - si->lo[k];
        r->nq[q] = (int)floor(ext / r->dx + 0.5);
        if (r->nq[q] < 1) r->nq[q] = 1;
        r->np[q] = r->nq[q] / r->ns > 0 ? r->nq[q] / r->ns : 1;
        r->npatch *= r->np[q];
        r->edge[q] = err_malloc((size_t)(r->np[q] + 1) * sizeof *r->edge[q]);
        const double g0 = si->lo[k] + 0.5 * (ext - r->nq[q] * r->dx); /* the lattice's start */
        for (int i = 0; i <= r->np[q]; i++) r->edge[q][i] = g0 + i * r->ns * r->dx;
        r->edge[q][0] = si->lo[k];
        r->edge[q][r->np[q]] = si->hi[k];
    }
    r->patch = err_malloc((size_t)r->nslot * sizeof *r->patch);
    r->col = err_malloc((size_t)r->nslot * sizeof *r->col);
    r->zc = err_malloc((size_t)r->nslot * sizeof *r->zc);
    r->ncol = 1;
    for (int q = 0; q < r->nt; q++)
        if (r->t[q] != r->vert) r->ncol *= r->nq[q];
    for (int j = 0; j < r->nslot; j++) {
        int rem = j, p = 0, mul = 1, cl = 0, cmul = 1;
        for (int q = 0; q < r->nt; q++) {
            const int iq = rem % r->nq[q];
            rem /= r->nq[q];
            p += mul * clampi(iq / r->ns, 0, r->np[q] - 1);
            mul *= r->np[q];
            if (r->t[q] != r->vert) cl += cmul * iq, cmul *= r->nq[q];
        }
        r->patch[j] = p;
        r->col[j] = cl;
        r->zc[j] = r->vert >= 0 ? slot_x[3 * j + r->vert] : 0.0;
    }
    r->order = err_malloc((size_t)r->nslot * sizeof *r->order);
    for (int j = 0; j < r->nslot; j++) r->order[j] = j;
    g_rp = r;
    qsort(r->order, (size_t)r->nslot, sizeof *r->order, cmp_slot);
    r->first = err_calloc((size_t)r->npatch + 1, sizeof *r->first);
    for (int j = 0; j < r->nslot; j++) r->first[r->patch[j] + 1]++;
    for (int p = 0; p < r->npatch; p++) r->first[p + 1] += r->first[p];
}

/* Step 1: one crossing's mass and momentum shared among the patches by its footprint: a
 * forward crossing adds its mass to M, its mass to the weights W and its momentum to U; a
 * backward one subtracts its mass from M (the net flux) and leaves U alone. */
static void bin_crossing(struct iface_replay *r, const struct iface_cross *c, const struct scene_inflow *si,
                         double *W)
{
    double w[2][1024];
    int np[2] = {1, 1};
    for (int q = 0; q < r->nt; q++) {
        const int k = r->t[q];
        const double lo = si->lo[k], hi = si->hi[k];
        double a = c->x[k] - 0.5 * r->rec_dx, b = c->x[k] + 0.5 * r->rec_dx;
        if (b - a >= hi - lo)
            a = lo, b = hi;
        else if (a < lo)
            b += lo - a, a = lo;
        else if (b > hi)
            a -= b - hi, b = hi;
        np[q] = r->np[q];
        for (int i = 0; i < np[q]; i++) w[q][i] = overlap(a, b, r->edge[q][i], r->edge[q][i + 1]) / (b - a);
    }
    if (r->nt < 2) w[1][0] = 1.0;
    int kk = clampi((int)floor(c->t / r->T), 0, r->nint - 1);
    for (int i1 = 0; i1 < np[1]; i1++)
        for (int i0 = 0; i0 < np[0]; i0++) {
            const double f = w[0][i0] * w[1][i1];
            if (f <= 0.0) continue;
            const size_t pk = (size_t)(i0 + np[0] * i1) * (size_t)r->nint + (size_t)kk;
            if (c->backward) {
                r->M[pk] -= f * c->mass;
                continue;
            }
            r->M[pk] += f * c->mass;
            W[pk] += f * c->mass;
            for (int d = 0; d < 3; d++) r->U[3 * pk + d] += f * c->mass * c->v[d];
        }
}

struct iface_replay *iface_replay_open(const struct scene *sc, const struct scene_inflow *si, int nslot,
                                       int nlayer, const double *slot_x, double mass)
{
    struct err_msg e = {{0}};
    struct iface_file f;
    if (iface_file_read(si->from, &f, &e) != ISPH_OK) err_fatal("inflow.%s: %s", si->name, e.text);
    struct iface_replay *r = err_calloc(1, sizeof *r);
    snprintf(r->path, sizeof r->path, "%s", si->from);
    r->dim = sc->dim, r->axis = si->axis, r->sign = si->sign;
    r->vert = scene_vertical_axis(sc) == si->axis ? -1 : scene_vertical_axis(sc);
    r->face = si->lo[si->axis], r->dx = sc->dx, r->mass = mass;
    r->nslot = nslot, r->nlayer = nlayer;
    for (int k = 0; k < sc->dim; k++)
        if (k != si->axis) r->t[r->nt++] = k;
    r->ns = (int)floor(f.dx / sc->dx + 0.5);
    if (r->ns < 2) r->ns = 2;
    layout(r, si, slot_x);
    if (r->np[0] > 1024 || r->np[1] > 1024)
        err_fatal("inflow.%s: more than 1024 patches across the face", si->name);
    r->T = f.interval, r->t_rec = f.t_recorded, r->rec_dx = f.dx, r->rec_rho0 = f.rho0, r->nrec = f.n;
    r->nint = (int)ceil(r->t_rec / r->T - 1e-9);
    if (r->nint < 1) r->nint = 1;
    const size_t npk = (size_t)r->npatch * (size_t)r->nint;
    r->M = err_calloc(npk, sizeof *r->M);
    r->U = err_calloc(3 * npk, sizeof *r->U);
    double *W = err_calloc(npk, sizeof *W); /* forward mass: U's weights */
    for (size_t i = 0; i < f.n; i++) bin_crossing(r, &f.r[i], si, W);
    for (size_t pk = 0; pk < npk; pk++)
        for (int d = 0; d < 3; d++)
            if (W[pk] > 0) r->U[3 * pk + d] /= W[pk];
    free(W);
    iface_file_free(&f);
    r->acc = err_calloc((size_t)r->npatch, sizeof *r->acc);
    r->given = err_calloc((size_t)r->npatch, sizeof *r->given);
    r->vlast = err_calloc(3 * (size_t)r->npatch, sizeof *r->vlast);
    r->vel = err_calloc(3 * (size_t)r->npatch, sizeof *r->vel);
    r->D = err_calloc((size_t)nslot, sizeof *r->D);
    r->u = err_calloc((size_t)nslot, sizeof *r->u);
    r->c = err_calloc((size_t)nslot, sizeof *r->c);
    r->top = err_calloc((size_t)r->ncol, sizeof *r->top);
    for (int i = 0; i < r->ncol; i++) r->top[i] = NAN;
    return r;
}

void iface_replay_free(struct iface_replay *r)
{
    if (!r) return;
    free(r->patch), free(r->order), free(r->first), free(r->col), free(r->zc);
    free(r->edge[0]), free(r->edge[1]);
    free(r->M), free(r->U), free(r->acc), free(r->given), free(r->vlast), free(r->vel);
    free(r->D), free(r->u), free(r->c), free(r->top);
    free(r);
}

/* Length of interval k (the last one ends with the record). */
static double interval_len(const struct iface_replay *r, int k)
{
    return fmin(r->T, r->t_rec - k * r->T) > 0 ? fmin(r->T, r->t_rec - k * r->T) : r->T;
}

/* Mass patch p is owed over [t0, t1] (kg). */
static double owed(const struct iface_replay *r, int p, double t0, double t1)
{
    double m = 0.0;
    const int k0 = clampi((int)floor(t0 / r->T), 0, r->nint - 1),
              k1 = clampi((int)floor(t1 / r->T), 0, r->nint - 1);
    for (int k = k0; k <= k1; k++) {
        const double a = k * r->T, L = interval_len(r, k);
        const double ov = overlap(t0, t1, a, a + L);
        if (ov > 0) m += r->M[(size_t)p * (size_t)r->nint + (size_t)k] * ov / L;
    }
    return m;
}

/* Step 2 for patch p: the slots' speeds and crossings this step. */
static void advance_patch(struct iface_replay *r, int p, double t, double dt)
{
    r->acc[p] += owed(r, p, t, t + dt);
    const double tm = t + 0.5 * dt;
    const int k = clampi((int)floor(tm / r->T), 0, r->nint - 1);
    const size_t pk = (size_t)p * (size_t)r->nint + (size_t)k;
    if (tm < r->t_rec && r->M[pk] > 0) memcpy(r->vlast + 3 * p, r->U + 3 * pk, 3 * sizeof *r->vlast);
    const double *U = r->vlast + 3 * p;
    const double rate = ((tm < r->t_rec ? r->M[pk] / interval_len(r, k) : 0.0) + r->acc[p] / r->T) / r->mass;
    const int n = r->first[p + 1] - r->first[p];
    const double Un = r->sign * U[r->axis];
    int nact = 0;
    double speed = 0.0;
    if (rate > 0 && r->acc[p] > 0) {
        nact = Un > 0 ? clampi((int)ceil(rate * r->dx / Un), 1, n) : n;
        speed = fmax(Un, rate * r->dx / nact);
    }
    memcpy(r->vel + 3 * p, U, 3 * sizeof *r->vel);
    for (int i = 0; i < n; i++) {
        const int j = r->order[r->first[p] + i];
        r->u[j] = 0.0;
        if (i >= nact) continue;
        if (r->vert >= 0) { /* the column's level: the top of its highest slot in use */
            const double z = r->zc[j] + 0.5 * r->dx;
            if (isnan(r->top[r->col[j]]) || z > r->top[r->col[j]]) r->top[r->col[j]] = z;
        }
        const double D = r->D[j] + speed * dt;
        const int64_t cn = (int64_t)floor(D / r->dx + 0.5), kc = cn - r->c[j];
        if (kc > 0 && r->acc[p] < kc * r->mass * (1.0 - 1e-9)) continue; /* waits for the mass */
        r->D[j] = D;
        r->c[j] = cn;
        r->acc[p] -= kc * r->mass;
        r->given[p] += kc * r->mass;
        r->u[j] = speed;
    }
}

void iface_replay_advance(struct iface_replay *r, double t, double dt)
{
    for (int i = 0; i < r->ncol; i++) r->top[i] = NAN;
    for (int p = 0; p < r->npatch; p++) advance_patch(r, p, t, dt);
}

int iface_replay_buffer(const struct iface_replay *r, int64_t k, double *xn, double *v, double *top)
{
    const int j = (int)(k % r->nslot);
    const int64_t L = k / r->nslot;
    *xn = r->face - r->sign * ((L + 0.5) * r->dx - r->D[j]);
    const double *U = r->vel + 3 * r->patch[j];
    for (int d = 0; d < 3; d++) v[d] = r->u[j] > 0 ? U[d] : 0.0;
    v[r->axis] = r->sign * r->u[j];
    *top = r->top[r->col[j]];
    return L < r->c[j];
}

/* The state a step changes, in the order iface_replay_state lists it: per patch the
 * accumulator, the mass delivered, the last velocity and this step's (3 + 3); per slot the
 * distance moved, the speed this step and the particles that crossed (exact as a double up
 * to 2^53); per column the water level. After a header of the sizes and the record's
 * signature (crossings, its end, its mass), so that a state is restored only into the
 * replay of the same record on the same face. */
#define STATE_HEAD 6

/* The header: sizes and the record's signature. */
static void state_head(const struct iface_replay *r, double *h)
{
    double m = 0.0;
    for (size_t i = 0; i < (size_t)r->npatch * (size_t)r->nint; i++) m += r->M[i];
    h[0] = r->npatch, h[1] = r->nslot, h[2] = r->ncol, h[3] = (double)r->nrec, h[4] = r->t_rec, h[5] = m;
}

/* The double arrays of the state, in order (the slots' counts follow them). */
static int state_arrays(const struct iface_replay *r, double **p, size_t *n)
{
    const size_t np = (size_t)r->npatch, ns = (size_t)r->nslot;
    double *a[] = {r->acc, r->given, r->vlast, r->vel, r->D, r->u};
    const size_t len[] = {np, np, 3 * np, 3 * np, ns, ns};
    memcpy(p, a, sizeof a);
    memcpy(n, len, sizeof len);
    return 6;
}

size_t iface_replay_state(const struct iface_replay *r, double *v)
{
    const size_t ns = (size_t)r->nslot, nc = (size_t)r->ncol;
    const size_t n = STATE_HEAD + 8 * (size_t)r->npatch + 3 * ns + nc;
    if (!v) return n;
    double *arr[6];
    size_t len[6];
    state_head(r, v);
    v += STATE_HEAD;
    for (int i = 0; i < state_arrays(r, arr, len); i++) memcpy(v, arr[i], len[i] * sizeof *v), v += len[i];
    for (size_t j = 0; j < ns; j++) *v++ = (double)r->c[j];
    memcpy(v, r->top, nc * sizeof *v);
    return n;
}

int iface_replay_restore(struct iface_replay *r, const double *v, size_t n, char *why, size_t nwhy)
{
    const size_t ns = (size_t)r->nslot, nc = (size_t)r->ncol;
    double h[STATE_HEAD], *arr[6];
    size_t len[6];
    state_head(r, h);
    if (n != iface_replay_state(r, NULL)) {
        snprintf(why, nwhy, "%zu values where this face's replay has %zu", n, iface_replay_state(r, NULL));
        return ISPH_ERR;
    }
    if (memcmp(h, v, sizeof h) != 0) {
        snprintf(
            why, nwhy,
            "a replay of %.0f patches, %.0f slots and a record of %.0f crossings to t = %g s, %.9g kg, "
            "where this face has %d patches, %d slots and a record of %zu crossings to t = %g s, %.9g kg",
            v[0], v[1], v[3], v[4], v[5], r->npatch, r->nslot, r->nrec, r->t_rec, h[5]);
        return ISPH_ERR;
    }
    v += STATE_HEAD;
    for (int i = 0; i < state_arrays(r, arr, len); i++) memcpy(arr[i], v, len[i] * sizeof *v), v += len[i];
    for (size_t j = 0; j < ns; j++) r->c[j] = (int64_t)*v++;
    memcpy(r->top, v, nc * sizeof *v);
    return ISPH_OK;
}

double iface_replay_recorded(const struct iface_replay *r, double t0, double t1)
{
    double m = 0.0;
    for (int p = 0; p < r->npatch; p++) m += owed(r, p, t0, t1);
    return m;
}

int iface_replay_mass(const struct iface_replay *r, double t, double *recorded, double *delivered,
                      double *owed_max)
{
    *recorded = *delivered = *owed_max = 0.0;
    for (int p = 0; p < r->npatch; p++) {
        *recorded += owed(r, p, 0.0, t);
        *delivered += r->given[p];
        *owed_max = fmax(*owed_max, r->acc[p]);
    }
    return r->npatch;
}

void iface_replay_report(const struct iface_replay *r, const struct scene *sc, const struct scene_inflow *si,
                         FILE *f)
{
    double mtot = 0.0;
    for (size_t i = 0; i < (size_t)r->npatch * (size_t)r->nint; i++) mtot += r->M[i];
    fprintf(
        f,
        "  inflow.%s: replays %s: %zu crossings to t = %g s at dx = %g m, %d intervals of %g s, %d patches "
        "of %d slot%s a side; recorded mass %.6g kg\n",
        si->name, r->path, r->nrec, r->t_rec, r->rec_dx, r->nint, r->T, r->npatch, r->ns,
        r->ns == 1 ? "" : "s", mtot);
    if (sc->t_end > r->t_rec * (1 + 1e-9))
        fprintf(f,
                "  warning: inflow.%s: the record ends at t = %g s, before time.t_end = %g s: the face "
                "delivers what it still owes, then nothing\n",
                si->name, r->t_rec, sc->t_end);
    if (r->vert < 0) return; /* a horizontal face: no depth across it */
    /* Froude number of each column of patches over the record's second half: depth = q / U,
     * q the recorded volume flow per width, U its mass-weighted normal speed */
    double g = 0.0;
    for (int d = 0; d < 3; d++) g += sc->gravity[d] * sc->gravity[d];
    g = sqrt(g);
    const int qh = r->nt == 2 ? (r->t[0] == r->vert ? 1 : 0) : -1; /* the horizontal transverse axis */
    const int nc = qh >= 0 ? r->np[qh] : 1;
    const int k0 = r->nint / 2;
    int nsub = 0, ncol = 0;
    double frmin = INFINITY, frmean = 0.0, flow_sub = 0.0, flow = 0.0, submin = INFINITY;
    for (int c = 0; c < nc; c++) {
        double m = 0.0, mu = 0.0;
        for (int p = 0; p < r->npatch; p++) {
            const int pc = qh < 0 ? 0 : (qh == 0 ? p % r->np[0] : p / r->np[0]);
            if (pc != c) continue;
            for (int k = k0; k < r->nint; k++) {
                const size_t pk = (size_t)p * (size_t)r->nint + (size_t)k;
                m += r->M[pk];
                mu += r->M[pk] * r->sign * r->U[3 * pk + r->axis];
            }
        }
        if (!(m > 0) || !(mu > 0)) continue;
        const double width = qh < 0 ? 1.0 : r->edge[qh][c + 1] - r->edge[qh][c];
        const double U = mu / m, q = m / r->rec_rho0 / (r->t_rec - k0 * r->T) / width, d = q / U;
        const double fr = U / sqrt(g * d);
        flow += m, ncol++, frmean += m * fr, frmin = fmin(frmin, fr);
        if (fr < 1.0) nsub++, flow_sub += m, submin = fmin(submin, fr);
        if (qh < 0)
            fprintf(f, "  inflow.%s: recorded flow over t >= %g s: U = %.4g m/s, depth %.4g m, Froude %.3g\n",
                    si->name, k0 * r->T, U, d, fr);
    }
    if (qh >= 0 && ncol)
        fprintf(
            f,
            "  inflow.%s: recorded flow over t >= %g s: Froude at least %.3g across %d columns of patches "
            "(flow-weighted mean %.3g)\n",
            si->name, k0 * r->T, frmin, ncol, frmean / flow);
    if (nsub)
        fprintf(
            f,
            "  warning: inflow.%s: the recorded flow is subcritical (Froude %.3g < 1 in %d column%s of "
            "patches carrying %.0f %% of the flow, t >= %g s): one-way nesting misses the backwater, what "
            "this run does downstream of its face does not reach back into the recorded flow "
            "(docs/nesting.md)\n",
            si->name, submin, nsub, nsub == 1 ? "" : "s", 100.0 * flow_sub / flow, k0 * r->T);
}
