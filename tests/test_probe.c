/* test_probe.c - probes ([probe.NAME], src/probe.c): the scene keys and their refusals with
 * file:line and probe.NAME.key; the kernel measures on lattices of particles (colour, level,
 * Shepard interpolation) and what probe_sample sums over (fluid particles and their own
 * images, not the halo nor the inflow buffer); probes.csv through the ./inletsph binary of
 * the repository root: its header and rows at k x probe_dt, its continuation on a restart
 * (rows past the checkpoint moved aside, as the series'), no file and no probe_dt without
 * probes, and the refusals of a too short interval and of a restart with other probes. */
#include "testutil.h"

#include <math.h>
#include <mpi.h>

#include "probe.h"
#include "scene.h"
#include "testscene.h"

static struct scene SC; /* large (objects arrays): keep it off the stack */
static struct err_msg E;

static int load(const char *text) { return scene_load_string(&SC, "t.ini", text, NULL, 0, &E); }

/* ---------------------------------------------------------------- scene keys */

static void test_probes_load_with_their_kind_point_and_interval(void **state)
{
    expect_ok(load(BASE2D "[probe.gauge_1]\nkind = level\npoint = 0.2, 0\n[probe.p]\nkind = Pressure\n"
                          "point = 50, 1 cm\n[probe.u]\nkind = velocity\npoint = 0.3, 0.1\n"));
    assert_int_equal(SC.nprobe, 3);
    assert_string_equal(SC.probe[0].name, "gauge_1");
    assert_int_equal(SC.probe[0].kind, PROBE_LEVEL);
    assert_int_equal(SC.probe[1].kind, PROBE_PRESSURE);
    assert_int_equal(SC.probe[2].kind, PROBE_VELOCITY);
    assert_true(SC.probe[1].point[0] == 0.5 && SC.probe[1].point[1] == 0.01 && SC.probe[1].point[2] == 0);
    assert_int_equal(SC.probe[1].line, 16);
    assert_true(SC.probe_dt == 0.01); /* the default */
    /* one column per component: level, pressure, and 2 velocity components in 2-D */
    assert_int_equal(probe_ncols(&SC), 4);
    const char *cols[4], *units[4];
    char names[4][PROBE_NAME];
    assert_int_equal(probe_columns(&SC, cols, units, names), 4);
    assert_string_equal(cols[0], "level_gauge_1");
    assert_string_equal(units[0], "m");
    assert_string_equal(cols[1], "p_p");
    assert_string_equal(units[1], "Pa");
    assert_string_equal(cols[2], "vx_u");
    assert_string_equal(cols[3], "vy_u");
    assert_string_equal(units[3], "m/s");
    expect_ok(load(BASE2D "[output]\nprobe_dt = 20 ms\n"));
    assert_true(SC.probe_dt == 0.02);
}

static void test_probe_refusals_name_the_line_and_key(void **state)
{
    expect_err(load(BASE2D "[probe.far]\nkind = level\npoint = 1.5, 0\n"),
               "t.ini:13: probe.far.point: outside the "
               "domain (x = 1.5 > domain.hi 1)");
    expect_err(load(BASE2D "[probe.low]\nkind = pressure\npoint = 0.5, -0.1\n"),
               "t.ini:13: probe.low.point: outside the domain (y = -0.1 < domain.lo 0)");
    expect_err(load(BASE2D "[probe.k]\nkind = depth\npoint = 0.5, 0\n"), "t.ini:14: probe.k.kind:",
               "level, pressure, "
               "velocity");
    expect_err(load(BASE2D "[probe.k]\npoint = 0.5, 0\n"), "t.ini:13: probe.k.kind: missing required key",
               "level, pressure, velocity");
    expect_err(load(BASE2D "[probe.k]\nkind = level\n"), "t.ini:13: probe.k.point: missing required key",
               "2 numbers in m");
    expect_err(load(BASE2D "[probe.k]\nkind = level\npoint = 0.5, 0, 0\n"), "t.ini:15: probe.k.point:");
    expect_err(load(BASE2D "[probe.k]\nkind = level\npoint = 0.5, 0\nheight = 2\n"), "t.ini:16:", "height");
    expect_err(load(BASE2D "[output]\nprobe_dt = 0\n"), "t.ini:14: output.probe_dt:", "> 0 s");
    /* -P moves a probe: the override is named */
    const char *ov[] = {"probe.k.point=2, 0"};
    expect_err(scene_load_string(&SC, "t.ini", BASE2D "[probe.k]\nkind = level\npoint = 0.5, 0\n", ov, 1, &E),
               "-P:1: probe.k.point: outside the domain");
    /* at most SCENE_MAX_OBJ probes */
    static char many[(SCENE_MAX_OBJ + 1) * 48 + 512];
    size_t l = (size_t)snprintf(many, sizeof many, "%s", BASE2D);
    for (int q = 0; q <= SCENE_MAX_OBJ; q++)
        l += (size_t)snprintf(many + l, sizeof many - l, "[probe.q%d]\nkind = level\npoint = 0.5, 0\n", q);
    expect_err(load(many), "probe.q256: too many objects (allowed: at most 256 of this kind)");
}

/* params.ini holds the probes, loads back to the same ones, and lists probe_dt only when
 * there are probes (the key does nothing without). */
static void test_resolved_scene_keeps_probes(void **state)
{
    const char *path = tu_tmp("probe_params.ini");
    expect_ok(load(BASE2D "[probe.a]\nkind = velocity\npoint = 0.125, 0.0625\n[output]\nprobe_dt = 0.03\n"));
    expect_ok(scene_write_resolved(&SC, path, &E));
    static struct scene back;
    expect_ok(scene_load(&back, path, NULL, 0, &E));
    assert_int_equal(back.nprobe, 1);
    assert_int_equal(back.probe[0].kind, PROBE_VELOCITY);
    assert_memory_equal(back.probe[0].point, SC.probe[0].point, sizeof back.probe[0].point);
    assert_true(back.probe_dt == 0.03);
    char out[256];
    assert_int_equal(tu_run("grep -c '^probe_dt = 0.03 s' $ISPH_TMP/probe_params.ini", out, sizeof out), 0);
    expect_ok(load(BASE2D));
    expect_ok(scene_write_resolved(&SC, path, &E));
    assert_int_not_equal(tu_run("grep -c probe $ISPH_TMP/probe_params.ini", out, sizeof out), 0);
}

/* ---------------------------------------------------------------- kernel measures */

/* Entries on the lattice of spacing dx filling [lo, hi] (particles at the cells' centres),
 * volume dx^dim, pressure p0 + p1 * z, velocity u; appended to e, keys counting up. */
static size_t lattice(struct probe_entry *e, size_t n, int dim, double dx, const double lo[3],
                      const double hi[3], double p0, double p1, const double u[3])
{
    const int nz = dim == 3 ? (int)lround((hi[2] - lo[2]) / dx) : 1;
    const int ny = (int)lround((hi[1] - lo[1]) / dx), nx = (int)lround((hi[0] - lo[0]) / dx);
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                struct probe_entry *q = &e[n];
                memset(q, 0, sizeof *q);
                q->key = (int64_t)n;
                q->x[0] = lo[0] + (i + 0.5) * dx;
                q->x[1] = lo[1] + (j + 0.5) * dx;
                q->x[2] = dim == 3 ? lo[2] + (k + 0.5) * dx : 0.0;
                q->vol = pow(dx, dim);
                q->p = p0 + p1 * q->x[dim - 1];
                memcpy(q->v, u, sizeof q->v);
                n++;
            }
    return n;
}

/* A layer of water D deep on a floor at height 0, with its mirror image below the floor
 * (what the wall images make of it): the colour is 1 inside, 1/2 at the surface, and the
 * level from the floor, from inside the water and from a floor corner is D. */
static void test_level_of_a_layer_is_its_depth(void **state)
{
    for (int dim = 2; dim <= 3; dim++) {
        /* 12 dx wide (the kernel reaches 2.6 dx), symmetric about x = 0 */
        const double dx = 0.01, h = 1.3 * dx, D = 8 * dx, half = 6 * dx;
        static struct probe_entry e[4000];
        const double lo[3] = {-half, dim == 3 ? -half : -D, -D}, hi[3] = {half, dim == 3 ? half : D, D};
        const double u[3] = {0.1, 0.2, 0.3};
        const size_t n = lattice(e, 0, dim, dx, lo, hi, 1000, -9800, u);
        struct probe_measure pm;
        probe_measure_init(&pm, dim, h, dx);
        const int v = dim - 1;
        double x[3] = {0, 0, 0};
        const double c_in = probe_colour(&pm, e, n, x);
        x[v] = D;
        const double c_top = probe_colour(&pm, e, n, x);
        x[v] = 0;
        const double lv = probe_level(&pm, e, n, x);
        x[v] = 0.3 * D;
        const double lv_in = probe_level(&pm, e, n, x);
        report(
            "%d-D: colour %.5f inside, %.5f at the surface; level %.6f m from the floor, %.6f m from 0.3 D "
            "(D = %g m, dx = %g m)",
            dim, c_in, c_top, lv, lv_in, D, dx);
        assert_true(fabs(c_in - 1) < 0.005 && fabs(c_top - 0.5) < 0.005);
        assert_true(fabs(lv - D) < 0.05 * dx);
        assert_true(fabs(lv_in - 0.7 * D) < 0.05 * dx);
        /* the pressure and velocity, linear and constant, at a lattice point inside */
        double p, w[3];
        x[v] = 3.5 * dx - D;
        if (dim == 3)
            x[0] = x[1] = 0.5 * dx;
        else
            x[0] = 0.5 * dx;
        assert_true(probe_shepard(&pm, e, n, x, &p, w) > 0.99);
        assert_true(fabs(p - (1000 - 9800 * x[v])) < 1e-9 * 1000);
        for (int a = 0; a < 3; a++) assert_true(fabs(w[a] - u[a]) < 1e-14);
    }
}

/* The level is the surface of the lowest water above the point: a layer from 5 dx to 10 dx
 * above a dry point reads 10 dx; nothing above, or water only below, reads 0; no water
 * within 2h gives pressure 0 and no velocity. */
static void test_level_of_dry_points_and_raised_water(void **state)
{
    const double dx = 0.01, h = 1.3 * dx;
    static struct probe_entry e[4000];
    const double lo[3] = {-0.06, 5 * dx, 0}, hi[3] = {0.06, 10 * dx, 0}, u[3] = {1, 0, 0};
    const size_t n = lattice(e, 0, 2, dx, lo, hi, 0, 0, u);
    struct probe_measure pm;
    probe_measure_init(&pm, 2, h, dx);
    const double at0[3] = {0, 0, 0}, above[3] = {0, 12 * dx, 0};
    const double lv = probe_level(&pm, e, n, at0);
    report("a layer from 5 dx to 10 dx over a dry point: level %.6f m (10 dx = %g m)", lv, 10 * dx);
    assert_true(fabs(lv - 10 * dx) < 0.1 * dx);
    assert_true(probe_level(&pm, e, n, above) == 0.0);
    assert_true(probe_level(&pm, e, 0, at0) == 0.0);
    double p = 1, w[3];
    assert_true(probe_shepard(&pm, e, n, (double[3]){0, 20 * dx, 0}, &p, w) == 0.0);
    assert_true(p == 0.0 && isnan(w[0]) && isnan(w[1]) && isnan(w[2]));
}

/* probe_sample sums over the owned fluid particles and this rank's images of them: an
 * image changes the reading, a halo copy (another rank's entry) and an inflow-buffer
 * particle do not. */
static void test_sample_reads_fluid_and_own_images_only(void **state)
{
    expect_ok(load(BASE2D "[probe.p]\nkind = pressure\npoint = 0.5, 0.1\n[probe.l]\nkind = level\n"
                          "point = 0.5, 0.1\n"));
    struct part_store s;
    part_init(&s, 2);
    const double v0[3] = {0, 0, 0}, dx = SC.dx;
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 6; i++)
            part_add(&s, (double[3]){0.475 + i * dx, 0.095 + j * dx, 0}, v0, 1000, 1000 * dx * dx, j * 6 + i,
                     PT_FLUID);
    for (size_t a = 0; a < s.n; a++) s.pres[a] = 100.0;
    double ref[2], v[2];
    probe_sample(&SC, &s, MPI_COMM_WORLD, ref);
    assert_true(fabs(ref[0] - 100.0) < 1e-9);
    part_add(&s, (double[3]){0.5, 0.1, 0}, v0, 1000, 1000 * dx * dx, 99, PT_INFLOW);
    s.pres[s.n - 1] = 1e6;
    size_t g = part_add_ghost_raw(&s, GK_HALO, (int64_t)1000 << PART_KEY_SHIFT);
    s.pos[3 * g] = 0.5, s.pos[3 * g + 1] = 0.1, s.pos[3 * g + 2] = 0;
    s.rho[g] = 1000, s.mass[g] = 1000 * dx * dx, s.pres[g] = 1e6, s.type[g] = PT_FLUID;
    probe_sample(&SC, &s, MPI_COMM_WORLD, v);
    assert_memory_equal(v, ref, sizeof v);
    g = part_add_ghost(&s, 0, GK_WALL, 1);
    s.pos[3 * g] = 0.5, s.pos[3 * g + 1] = 0.085; /* an image below the first row */
    s.pres[g] = 1e6;
    probe_sample(&SC, &s, MPI_COMM_WORLD, v);
    report("pressure %.6g Pa and level %.6g m; with a wall image %.6g Pa and %.6g m", ref[0], ref[1], v[0],
           v[1]);
    assert_true(v[0] > ref[0]);
    part_free(&s);
}

/* ---------------------------------------------------------------- probes.csv */

#define TANK "tests/scenes/probes_tank_2d.ini"

static void test_probes_csv_has_a_row_every_probe_dt(void **state)
{
    char out[8192];
    tu_sh("rm -rf $ISPH_TMP/pA && ./inletsph -q -o $ISPH_TMP/pA -P time.t_end=0.1 -P "
          "output.probe_dt=0.025 " TANK " >/dev/null && cat $ISPH_TMP/pA/probes.csv",
          0, out, sizeof out);
    printf("%s", out);
    assert_non_null(strstr(out, "# units: s,Pa,Pa,Pa,Pa,m,m,m/s,m/s,m/s,m/s\n"));
    assert_non_null(strstr(out,
                           "\ntime,p_floor,p_inner,p_wall,p_corner,level_middle,level_side,vx_water,vy_water,"
                           "vx_air,vy_air\n"));
    tu_sh("cut -d, -f1 $ISPH_TMP/pA/probes.csv | tail -n +4 | tr '\\n' ' '", 0, out, sizeof out);
    assert_string_equal(out, "0 0.025 0.05 0.075 0.1 ");
    /* the level of the still water at t = 0: its depth, 0.3 m */
    tu_sh("awk -F, 'NR == 4 { print ($6 > 0.295 && $6 < 0.305 && $7 > 0.295 && $7 < 0.305) }' "
          "$ISPH_TMP/pA/probes.csv",
          0, out, sizeof out);
    assert_string_equal(out, "1\n");
}

/* A restart continues probes.csv: rows past the checkpoint (a run that went on after it)
 * move to probes_past_checkpoint_STEP.csv, and the file ends as the uninterrupted run's. */
static void test_restart_continues_probes_csv(void **state)
{
    char out[8192];
    tu_sh("rm -rf $ISPH_TMP/pB $ISPH_TMP/pC && P='-q -P output.probe_dt=0.02 -P output.csv_dt=0.02' && "
          "./inletsph $P -o $ISPH_TMP/pC -P time.t_end=0.1 " TANK " >/dev/null && "
          "./inletsph $P -o $ISPH_TMP/pB -P time.t_end=0.04 " TANK " >/dev/null && "
          "cp $ISPH_TMP/pB/checkpoint.h5 $ISPH_TMP/pB/early.h5 && "
          "./inletsph $P -o $ISPH_TMP/pB --restart $ISPH_TMP/pB/checkpoint.h5 -P time.t_end=0.08 " TANK
          " >/dev/null && "
          "./inletsph $P -o $ISPH_TMP/pB --restart $ISPH_TMP/pB/early.h5 -P time.t_end=0.1 " TANK,
          0, out, sizeof out);
    printf("%s", out);
    assert_non_null(strstr(out, "2 rows of "));
    assert_non_null(strstr(out, "probes.csv were later than the checkpoint (t = 0.04 s), moved to "));
    tu_sh("cmp $ISPH_TMP/pB/probes.csv $ISPH_TMP/pC/probes.csv && cmp $ISPH_TMP/pB/series.csv "
          "$ISPH_TMP/pC/series.csv "
          "&& tail -n +4 $ISPH_TMP/pB/probes_past_checkpoint_*.csv | cut -d, -f1 | tr '\\n' ' '",
          0, out, sizeof out);
    assert_string_equal(out, "0.06 0.08 ");
    /* another probe is another scene: the checkpoint refuses it, naming the key */
    tu_sh("./inletsph -q -o $ISPH_TMP/pB --restart $ISPH_TMP/pB/checkpoint.h5 -P time.t_end=0.2 "
          "-P probe.floor.point=0.3,0 " TANK,
          1, out, sizeof out);
    assert_non_null(strstr(out, "probe.floor.point 0.25, 0 m (checkpoint) vs 0.3, 0 m (scene)"));
}

static void test_no_probes_no_file_and_short_interval_refused(void **state)
{
    char out[8192];
    tu_sh("rm -rf $ISPH_TMP/pD && ./inletsph -q -o $ISPH_TMP/pD -P time.t_end=0.01 "
          "tests/scenes/hydrostatic_2d.ini "
          ">/dev/null && ls $ISPH_TMP/pD && grep -c probe $ISPH_TMP/pD/params.ini",
          1, out, sizeof out);
    assert_null(strstr(out, "probes.csv"));
    assert_non_null(strstr(out, "series.csv"));
    tu_sh("./inletsph -q -o $ISPH_TMP/pE -P output.probe_dt=1e-12 " TANK, 1, out, sizeof out);
    assert_non_null(strstr(out, "output.probe_dt = 1e-12 s: shorter than time.dt_min"));
    /* without probes the interval is not used, so not checked */
    tu_sh("./inletsph -q --check -P output.probe_dt=1e-12 tests/scenes/hydrostatic_2d.ini", 0, out,
          sizeof out);
}

int main(void)
{
    MPI_Init(NULL, NULL); /* probe_sample gathers over ranks */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_probes_load_with_their_kind_point_and_interval),
        cmocka_unit_test(test_probe_refusals_name_the_line_and_key),
        cmocka_unit_test(test_resolved_scene_keeps_probes),
        cmocka_unit_test(test_level_of_a_layer_is_its_depth),
        cmocka_unit_test(test_level_of_dry_points_and_raised_water),
        cmocka_unit_test(test_sample_reads_fluid_and_own_images_only),
        cmocka_unit_test(test_probes_csv_has_a_row_every_probe_dt),
        cmocka_unit_test(test_restart_continues_probes_csv),
        cmocka_unit_test(test_no_probes_no_file_and_short_interval_refused),
    };
    const int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
