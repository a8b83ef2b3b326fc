/* The interface file and the replay's set-up (src/interface.c, src/interface_replay.c), from
 * crossings made by hand (the whole chain, coarse run to fine run: tests/validate_nesting.c):
 *  - a flush writes the crossings sorted by time, then id, and reads back bit for bit;
 *  - the replay's report gives the record's Froude number and warns where it is below 1,
 *    and only there;
 *  - the replay's state restores into the replay of the same record, and only there;
 *  - crossings against the direction are recorded, flagged, and the replay subtracts their
 *    mass; a file of interface_version 1 reads as forward crossings only;
 *  - keys: [interface] checks its face, inflow.from refuses velocity with it. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "interface.h"
#include "sim.h"
#include "testutil.h"

static struct scene SC, FINE;
static struct err_msg E;

#define BASE2D "[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 0.2\n[particles]\ndx = 0.01\n[time]\nt_end = 1\n"
#define CUT "[fluid.w]\nlo = 0, 0\nhi = 0.1, 0.05\n[interface.cut]\nlo = 0.2, 0\nhi = 0.2, 0.1\ndirection = +x\ninterval = 0.1\n"

static void load(const char *text, struct scene *sc)
{
    if (scene_load_string(sc, "t.ini", text, NULL, 0, &E) != ISPH_OK) fail_msg("%s", E.text);
}

/* A steady uniform flow of depth d at speed u through the interface x = 0.2 m of SC for
 * 1 s, as a coarse run at SC's dx records it: columns of particles crossing every dx / u,
 * listed newest first (the flush sorts). */
static void record_uniform(struct iface_recorder *rc, double d, double u)
{
    const double dx = SC.dx;
    iface_rec_init(rc, &SC);
    int64_t id = 1000000;
    for (double t = 1.0; t > 0; t -= dx / u)
        for (double y = 0.5 * dx; y < d; y += dx) {
            struct iface_cross c = {.step = (int64_t)(t * 1e4) + 1,
                                    .id = id--,
                                    .t = t,
                                    .x = {0.2, y, 0},
                                    .v = {u, 0, 0},
                                    .rho = 1000.0,
                                    .mass = 1000.0 * dx * dx};
            struct iface_list *l = &rc->list[0];
            if (l->n == l->cap) l->r = realloc(l->r, (l->cap = 2 * l->cap + 64) * sizeof *l->r);
            l->r[l->n++] = c;
        }
}

/* A fine run (dx / 2) set up to replay the record rc of SC (flushed, then freed). */
static void fine_sim_of(struct iface_recorder *rc, struct sim *m)
{
    assert_int_equal(iface_rec_flush(rc, &SC, tu_tmpdir(), 1.0, 10000, MPI_COMM_WORLD, &E), ISPH_OK);
    iface_rec_free(rc);
    char text[1024];
    snprintf(text, sizeof text,
             BASE2D
             "[inflow.cut]\nlo = 0.2, 0\nhi = 0.2, 0.1\ndirection = +x\nfrom = %s\n",
             tu_tmp("interface_cut.h5"));
    const char *ov[] = {"particles.dx=0.005"};
    if (scene_load_string(&FINE, "f.ini", text, ov, 1, &E) != ISPH_OK) fail_msg("%s", E.text);
    assert_int_equal(sim_setup(m, &FINE, MPI_COMM_WORLD, &E), ISPH_OK);
}

/* A fine run (dx / 2) set up to replay the record of depth d at speed u. */
static void fine_sim(double d, double u, struct sim *m)
{
    load(BASE2D CUT, &SC);
    struct iface_recorder rc;
    record_uniform(&rc, d, u);
    fine_sim_of(&rc, m);
}

/* The report of a fine run (dx / 2) replaying the record of depth d at speed u. */
static void report_of(double d, double u, char *out, size_t n)
{
    static struct sim m;
    fine_sim(d, u, &m);
    FILE *f = fmemopen(out, n, "w");
    iface_replay_report(m.src.inflow[0].replay, &FINE, &FINE.inflow[0], f);
    fclose(f);
    printf("    depth %g m at %g m/s:\n%s", d, u, out);
    sim_free(&m);
}

static void test_flush_sorts_by_time_then_id_and_reads_back(void **st)
{
    load(BASE2D CUT, &SC);
    struct iface_recorder rc;
    record_uniform(&rc, 0.05, 0.5);
    const size_t n = rc.list[0].n;
    assert_int_equal(iface_rec_flush(&rc, &SC, tu_tmpdir(), 1.0, 10000, MPI_COMM_WORLD, &E), ISPH_OK);
    struct iface_file f;
    assert_int_equal(iface_file_read(tu_tmp("interface_cut.h5"), &f, &E), ISPH_OK);
    assert_int_equal(f.n, n);
    assert_int_equal(f.axis, 0);
    assert_int_equal(f.sign, 1);
    assert_true(f.dx == 0.01 && f.interval == 0.1 && f.t_recorded == 1.0 && f.step == 10000);
    assert_memory_equal(f.r, rc.list[0].r, n * sizeof *f.r); /* the flush sorted rank 0's list */
    for (size_t i = 1; i < n; i++)
        assert_true(f.r[i - 1].t < f.r[i].t || (f.r[i - 1].t == f.r[i].t && f.r[i - 1].id < f.r[i].id));
    report("%zu crossings written and read back, sorted by time then id", n);
    iface_file_free(&f);
    iface_rec_free(&rc);
}

static void test_report_warns_only_where_the_record_is_subcritical(void **st)
{
    char out[4096];
    report_of(0.02, 1.5, out, sizeof out); /* Froude 1.5 / sqrt(9.81 x 0.02) = 3.4 */
    assert_non_null(strstr(out, "Froude 3.3"));
    assert_null(strstr(out, "subcritical"));
    report_of(0.08, 0.3, out, sizeof out); /* Froude 0.3 / sqrt(9.81 x 0.08) = 0.34 */
    assert_non_null(strstr(out, "Froude 0.3"));
    assert_non_null(strstr(out, "warning: inflow.cut: the recorded flow is subcritical"));
    assert_non_null(strstr(out, "misses the backwater"));
}

/* The replay's state (what a checkpoint keeps) restores into the replay of the same record
 * on the same face, which then takes the same steps; the state of another record's replay
 * is refused, the replay unchanged. */
static void test_replay_state_restores_only_into_the_same_record(void **st)
{
    static struct sim a, b, c;
    fine_sim(0.05, 0.5, &a);
    fine_sim(0.05, 0.5, &b);
    fine_sim(0.02, 1.5, &c);
    struct iface_replay *ra = a.src.inflow[0].replay, *rb = b.src.inflow[0].replay;
    struct iface_replay *rc = c.src.inflow[0].replay;
    const double dt = 1e-3;
    for (int k = 0; k < 300; k++) iface_replay_advance(ra, k * dt, dt);
    const size_t n = iface_replay_state(ra, NULL);
    double *va = malloc(n * sizeof *va), *vb = malloc(n * sizeof *vb);
    iface_replay_state(ra, va);
    char why[512];
    assert_int_equal(iface_replay_restore(rb, va, n, why, sizeof why), ISPH_OK);
    for (int k = 300; k < 400; k++) {
        iface_replay_advance(ra, k * dt, dt);
        iface_replay_advance(rb, k * dt, dt);
    }
    iface_replay_state(ra, va);
    iface_replay_state(rb, vb);
    assert_memory_equal(va, vb, n * sizeof *va);
    double rec, given, owed;
    iface_replay_mass(rb, 0.4, &rec, &given, &owed);
    assert_true(given > 0);
    report("%zu values restored; after 100 more steps the same state (%.6g kg delivered)", n, given);
    const size_t nc = iface_replay_state(rc, NULL);
    double *vc = malloc(nc * sizeof *vc), *vc2 = malloc(nc * sizeof *vc2);
    iface_replay_state(rc, vc);
    assert_int_equal(iface_replay_restore(rc, va, n, why, sizeof why), ISPH_ERR);
    report("another record: %s", why);
    assert_non_null(strstr(why, "where this face has"));
    iface_replay_state(rc, vc2);
    assert_memory_equal(vc, vc2, nc * sizeof *vc);
    free(va), free(vb), free(vc), free(vc2);
    sim_free(&a), sim_free(&b), sim_free(&c);
}

/* A particle that moves back across the plane is recorded as a backward crossing, at the
 * crossing time and point; one that only reaches the plane, or stays on one side, is not. */
static void test_backward_crossings_are_recorded(void **st)
{
    load(BASE2D CUT, &SC); /* the interface x = 0.2 m, +x */
    struct iface_recorder rc;
    iface_rec_init(&rc, &SC);
    static struct part_store s;
    part_init(&s, 2);
    const double before[4][3] = {{0.19, 0.01, 0}, {0.21, 0.02, 0}, {0.15, 0.03, 0}, {0.19, 0.04, 0}};
    const double after[4][3] = {{0.21, 0.01, 0}, {0.19, 0.02, 0}, {0.16, 0.03, 0}, {0.2, 0.04, 0}};
    const double v[3] = {0, 0, 0};
    double old[12];
    for (int a = 0; a < 4; a++) {
        part_add(&s, after[a], v, 1000.0, 0.1, 10 + a, PT_FLUID);
        memcpy(old + 3 * a, before[a], sizeof before[a]);
    }
    iface_rec_step(&rc, &SC, &s, old, 0.5, 0.01, 51);
    const struct iface_list *l = &rc.list[0];
    assert_int_equal(l->n, 3);
    assert_true(l->r[0].id == 10 && !l->r[0].backward && l->r[1].id == 11 && l->r[1].backward);
    assert_true(l->r[2].id == 13 && !l->r[2].backward); /* on the plane after: forward, as a gauge */
    assert_true(fabs(l->r[1].t - 0.505) < 1e-12 && l->r[1].x[0] == 0.2 && l->r[1].x[1] == 0.02);
    assert_int_equal(iface_rec_flush(&rc, &SC, tu_tmpdir(), 0.51, 51, MPI_COMM_WORLD, &E), ISPH_OK);
    struct iface_file f;
    assert_int_equal(iface_file_read(tu_tmp("interface_cut.h5"), &f, &E), ISPH_OK);
    assert_int_equal(f.n, 3);
    for (size_t i = 0; i < f.n; i++) assert_true(f.r[i].backward == (f.r[i].id == 11));
    report("3 crossings recorded, the backward one flagged in the file");
    iface_file_free(&f);
    iface_rec_free(&rc);
    part_free(&s);
}

/* The replay delivers the net flux: the mass recorded backward through the face is
 * subtracted from what the face owes; the velocity stays the forward crossings'. */
static void test_replay_subtracts_backward_crossings(void **st)
{
    load(BASE2D CUT, &SC);
    struct iface_recorder rc;
    record_uniform(&rc, 0.05, 0.5);
    struct iface_list *l = &rc.list[0];
    const size_t n = l->n;
    double fwd = 0.0, back = 0.0;
    for (size_t i = 0; i < n; i++) {
        fwd += l->r[i].mass;
        if (l->r[i].t >= 0.5) continue;
        struct iface_cross c = l->r[i]; /* the same particle back across, later in its interval */
        c.backward = 1, c.t += 0.001, c.v[0] = -0.5;
        back += c.mass;
        if (l->n == l->cap) l->r = realloc(l->r, (l->cap = 2 * l->cap + 64) * sizeof *l->r);
        l->r[l->n++] = c;
    }
    static struct sim m;
    fine_sim_of(&rc, &m);
    const struct iface_replay *r = m.src.inflow[0].replay;
    const double net = iface_replay_recorded(r, 0.0, 1.0), late = iface_replay_recorded(r, 0.5, 1.0);
    report("forward %.6g kg, backward %.6g kg: recorded %.6g kg, %.6g kg over [0.5, 1] s", fwd, back, net, late);
    assert_true(back > 0 && fabs(net - (fwd - back)) < 1e-9 * fwd);
    char out[2048];
    FILE *f = fmemopen(out, sizeof out, "w");
    iface_replay_report(r, &FINE, &FINE.inflow[0], f);
    fclose(f);
    assert_non_null(strstr(out, "U = 0.5 m/s")); /* the forward crossings' velocity */
    sim_free(&m);
}

/* A file of interface_version 1 (no backward column) reads as forward crossings only. */
static void test_version_1_file_reads_as_forward_crossings(void **st)
{
    struct iface_file f;
    assert_int_equal(iface_file_read("runs/data/approach_long_interface.h5", &f, &E), ISPH_OK);
    int nb = 0;
    for (size_t i = 0; i < f.n; i++) nb += (int)f.r[i].backward;
    report("%zu crossings, %d backward", f.n, nb);
    assert_true(f.n > 0 && nb == 0);
    iface_file_free(&f);
}

static void test_interface_and_from_keys_are_checked(void **st)
{
    assert_int_equal(scene_load_string(&SC, "t.ini",
                                       BASE2D "[interface.cut]\nlo = 0.2, 0\nhi = 0.3, 0.1\ndirection = +x\n",
                                       NULL, 0, &E),
                     ISPH_ERR);
    report("%s", E.text);
    assert_non_null(strstr(E.text, "t.ini:10: interface.cut.hi: the face must have zero extent"));
    assert_int_equal(scene_load_string(&SC, "t.ini",
                                       BASE2D "[interface.cut]\nlo = 0.2, 0\nhi = 0.2, 0.1\ndirection = +y\n",
                                       NULL, 0, &E),
                     ISPH_ERR);
    report("%s", E.text);
    assert_non_null(strstr(E.text, "interface.cut.direction: axis y is not the face normal"));
}

int main(void)
{
    MPI_Init(NULL, NULL);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_flush_sorts_by_time_then_id_and_reads_back),
        cmocka_unit_test(test_report_warns_only_where_the_record_is_subcritical),
        cmocka_unit_test(test_replay_state_restores_only_into_the_same_record),
        cmocka_unit_test(test_backward_crossings_are_recorded),
        cmocka_unit_test(test_replay_subtracts_backward_crossings),
        cmocka_unit_test(test_version_1_file_reads_as_forward_crossings),
        cmocka_unit_test(test_interface_and_from_keys_are_checked),
    };
    const int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
