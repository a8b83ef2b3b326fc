/* A gutter inflow holds its section: over a plain street with no grate
 * (tests/scenes/gutter_street.ini: HEC-22 eq. 4-2 with n = 0.016, Sx = 0.08, SL = 0.02,
 * T = 2 m, so Q = 311.5 l/s, d = 16 cm = 4 dx at dx = 4 cm, Froude 2.2), 1 m downstream of the
 * face the section's depth at the curb d and spread T are within 5 % of the injected ones and
 * the flow within 1 % of Q, averaged over 0.7-1 s (the street carries the section from t = 0
 * through gutter.fill; by 0.7 s the water between the face and the gauge has stopped
 * draining: the particle count is steady within 0.5 %).
 *
 * How the section is measured: the particles of a window 4 dx long centred 1 m downstream of
 * the face. The lattice has no sharp free surface, so the triangle is read from its moments:
 * its area A = N dx^3 / window length, its spread T = 3 y_mean (a triangle's centroid lies T/3
 * from the curb face) and its depth at the curb d = 2 A / T (the triangle of that area and
 * spread). On the face's own lattice these read T 1.2 % short and d 1.2 % deep of HEC-22's
 * values (a column holds round(h / dx) particles), which is reported. The flow is the gauge's
 * count at the same place over the same interval.
 *
 * Why 5 % and 1 %: the section's required bands. The flow is exact in the long run (every
 * particle that enters crosses the gauge, the mass balance is exact), so its band measures how
 * steady the section is; the depth measures the street's friction against Manning's n = 0.016
 * (the wall law with ks = 1 mm at 4 particles of depth: over the metre the section loses about
 * 3 % of its area, the water speeding up) and the lattice. Measured: T -0.6 %, d -2.1 %, flow
 * +0.4 % (profile manning); the run is about 1.5 minutes of one core. */
#include <string.h>

#include "gutter.h"
#include "validate_util.h"

struct section {
    double A, T, d, dcurb; /* area, spread, curb depth by the moments, depth of the 2 dx by the curb */
};

/* The moments of the fluid particles with x in [x0, x1) (all ranks), y measured from the curb
 * face y_curb. */
static struct section measure(const struct sim *m, double x0, double x1, double y_curb)
{
    double acc[3] = {0, 0, 0}; /* count, sum of distances from the curb, count within 2 dx of it */
    for (size_t a = 0; a < m->s.n; a++) {
        const double *p = m->s.pos + 3 * a;
        if (m->s.type[a] != PT_FLUID || p[0] < x0 || p[0] >= x1) continue;
        acc[0] += 1;
        acc[1] += y_curb - p[1];
        if (y_curb - p[1] < 2 * m->dx) acc[2] += 1;
    }
    MPI_Allreduce(MPI_IN_PLACE, acc, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    const double vol = m->dx * m->dx * m->dx, len = x1 - x0;
    struct section s = {.A = acc[0] * vol / len};
    s.T = acc[0] > 0 ? 3 * acc[1] / acc[0] : 0;
    s.d = s.T > 0 ? 2 * s.A / s.T : 0;
    s.dcurb = acc[2] * vol / (2 * m->dx * len);
    return s;
}

static int gauge_index(const struct scene *sc, const char *name)
{
    for (int i = 0; i < sc->ngauge; i++)
        if (!strcmp(sc->gauge[i].name, name)) return i;
    fail_msg("no gauge %s", name);
    return -1;
}

/* The same moments on the face's lattice (the injected section as the particles carry it). */
static struct section injected(const struct scene *sc, const struct scene_gutter *gu)
{
    struct gutter_slot *s;
    const int n = gutter_slots(sc, gu, &s);
    double sy = 0;
    for (int i = 0; i < n; i++) sy += gu->y_curb - s[i].y;
    free(s);
    struct section r = {.A = n * sc->dx * sc->dx, .T = 3 * sy / n};
    r.d = 2 * r.A / r.T;
    return r;
}

static void test_gutter_inflow_holds_its_section(void **st)
{
    static struct scene sc;
    static struct sim m;
    vu_load(&sc, "tests/scenes/gutter_street.ini", NULL, 0);
    vu_setup(&m, &sc);
    const struct scene_gutter *gu = &sc.gutter[0];
    const int gi = gauge_index(&sc, "x1");
    const double xg = sc.gauge[gi].position, half = 2 * sc.dx; /* the window: 4 dx about the gauge */
    const double t0 = 0.7, t1 = sc.t_end, every = 0.02;
    assert_true(fabs(xg - gu->position - 1.0) < 1e-9);
    const struct section inj = injected(&sc, gu);

    long pen = vu_run_to(&m, t0);
    const double n0 = (double)m.src.gauge_n[gi] * m.src.vol;
    struct section mean = {0, 0, 0, 0};
    int ns = 0;
    for (double t = t0; t < t1 + 1e-9; t += every) {
        pen += vu_run_to(&m, t);
        const struct section s = measure(&m, xg - half, xg + half, gu->y_curb);
        mean.A += s.A, mean.T += s.T, mean.d += s.d, mean.dcurb += s.dcurb;
        ns++;
    }
    mean.A /= ns, mean.T /= ns, mean.d /= ns, mean.dcurb /= ns;
    const double q = ((double)m.src.gauge_n[gi] * m.src.vol - n0) / (m.t - t0);
    struct sim_diag dg;
    sim_diag(&m, &dg);

    report("injected (HEC-22 eq. 4-2): Q = %.5g m3/s, T = %.4g m, d = %.4g m, A = %.4g m2; on the face's "
           "lattice by the moments: T = %.4g m, d = %.4g m, A = %.4g m2",
           gu->Q, gu->T, gu->d, gu->A, inj.T, inj.d, inj.A);
    report("1 m downstream, mean of %d samples over [%.2g, %.2g] s: T = %.4g m (%+.2f %%), d = %.4g m "
           "(%+.2f %%), A = %.4g m2 (%+.2f %%); depth of the 2 dx by the curb %.4g m",
           ns, t0, t1, mean.T, 100 * (mean.T / gu->T - 1), mean.d, 100 * (mean.d / gu->d - 1), mean.A,
           100 * (mean.A / gu->A - 1), mean.dcurb);
    report("gauge flow %.5g m3/s (%+.2f %% of Q; tolerance 1 %%)", q, 100 * (q / gu->Q - 1));
    vu_reported(inj.T, "m", "gutter_face_lattice_T");
    vu_reported(inj.d, "m", "gutter_face_lattice_d");
    vu_reported(mean.A, "m2", "gutter_A_1m");
    vu_reported(mean.dcurb, "m", "gutter_curb_band_depth_1m");
    vu_reported(q, "m3/s", "gutter_Q_1m");
    assert_true(vu_check(fabs(mean.T / gu->T - 1), VU_LT, 0.05, "-", "gutter_T_error_1m"));
    assert_true(vu_check(fabs(mean.d / gu->d - 1), VU_LT, 0.05, "-", "gutter_d_error_1m"));
    assert_true(vu_check(fabs(q / gu->Q - 1), VU_LT, 0.01, "-", "gutter_Q_error_1m"));
    assert_true(vu_check(dg.balance, VU_EQ, 0, "-", "gutter_balance"));
    assert_true(vu_check(pen, VU_EQ, 0, "-", "gutter_penetrations"));
    sim_free(&m);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gutter_inflow_holds_its_section),
    };
    return vu_main(argc, argv, tests, sizeof tests / sizeof tests[0]);
}
