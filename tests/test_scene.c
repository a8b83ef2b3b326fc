/* test_scene.c - scene parser: values, defaults, units, every rejection with its
 * file:line and section.key, overrides, resolved-file round trip, garbage input, scenes
 * built on a base scene. */
#include "testutil.h"

#include <errno.h>
#include <math.h>
#include <sys/stat.h>

#include "scene.h"
#include "testscene.h"

/* |a - b| <= tol in double precision (CMocka 1.1 has no assert_double_equal). */
#define assert_near(a, b, tol)                                                             \
    do {                                                                                   \
        double a_ = (a), b_ = (b);                                                         \
        if (!(fabs(a_ - b_) <= (tol))) fail_msg("%s = %.17g, expected %.17g", #a, a_, b_); \
    } while (0)

static struct scene SC, SC2; /* large (objects arrays): keep them off the stack */
static struct err_msg E;

#define BASE3D           \
    "[scene]\n"          \
    "dim = 3\n"          \
    "seed = 42\n"        \
    "[domain]\n"         \
    "lo = 0, 0, 0\n"     \
    "hi = 1, 0.5, 0.4\n" \
    "periodic = y\n"     \
    "[particles]\n"      \
    "dx = 2 cm\n"        \
    "[time]\n"           \
    "t_end = 500 ms\n"

static int load(const char *text) { return scene_load_string(&SC, "t.ini", text, NULL, 0, &E); }

static int load_ov(const char *text, const char *const *ov, int n)
{
    return scene_load_string(&SC, "t.ini", text, ov, n, &E);
}

static void test_valid_2d_scene_loads_values_and_defaults(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[box.tank]\nlo = 0, 0\nhi = 1, 0.5\nmode = hollow\nopen = +y\n"));
    assert_int_equal(SC.dim, 2);
    assert_string_equal(SC.name, "t");
    assert_int_equal(SC.seed, 1);
    assert_near(SC.hi[0], 1.0, 0);
    assert_near(SC.hi[1], 0.5, 0);
    assert_near(SC.hi[2], 0.0, 0);
    assert_near(SC.dx, 0.01, 0);
    assert_near(SC.h_factor, 1.3, 0);
    assert_near(scene_h(&SC), 0.013, 1e-15);
    assert_int_equal(scene_vertical_axis(&SC), 1);
    assert_near(SC.rho0, 998.2, 0);
    assert_near(SC.nu, 1.0034e-6, 0);
    assert_near(SC.gamma, 7, 0);
    assert_near(SC.gravity[0], 0, 0);
    assert_near(SC.gravity[1], -9.81, 0);
    assert_near(SC.gravity[2], 0, 0);
    assert_int_equal(SC.visc_form, VISC_MORRIS);
    assert_int_equal(SC.eddy_viscosity, 0);
    assert_near(SC.cs, 0.12, 0);
    assert_near(SC.delta_factor, 2.0, 0);
    assert_near(SC.delta_sph, 0.1, 0);
    assert_int_equal(SC.wall_mode, WALL_NO_SLIP);
    assert_near(SC.kappa, 0.41, 0);
    assert_near(SC.log_b, 5.2, 0);
    assert_near(SC.cfl, 0.2, 0);
    assert_near(SC.dt_max, 1e-3, 0);
    assert_near(SC.dt_min, 1e-9, 0);
    assert_near(SC.csv_dt, 0.01, 0);
    assert_near(SC.progress_dt, 2, 0);
    assert_int_equal(SC.nfluid, 1);
    assert_string_equal(SC.fluid[0].name, "water");
    assert_int_equal(SC.fluid[0].line, 10);
    assert_int_equal(SC.fluid[0].pressure, PRESS_HYDROSTATIC);
    assert_near(SC.fluid[0].surface, 0, 0);
    assert_int_equal(SC.nsolid, 1);
    assert_int_equal(SC.solid[0].kind, SOLID_BOX);
    assert_int_equal(SC.solid[0].hollow, 1);
    assert_int_equal(SC.solid[0].open_faces, 1u << 3);
    assert_int_equal(SC.solid[0].repeat, 1);
    assert_int_equal(SC.solid[0].line, 13);
}

static void test_valid_3d_scene_loads_with_gravity_on_z(void **state)
{
    (void)state;
    expect_ok(load(BASE3D
                   "[cylinder.bar]\np0 = 0.5, 0, 0.1\np1 = 0.5, 0.5, 0.1\nradius = 5 mm\ncaps = no\n"
                   "[rain.storm]\nlo = 0, 0, 0.3\nhi = 1, 0.5, 0.4\nintensity = 36\n"
                   "[gauge.g]\naxis = x\nposition = 0.5\n[sink.drain]\nlo = 0.9, 0, 0\nhi = 1, 0.5, 0.05\n"
                   "[plane.floor]\npoint = 0, 0, 0\nnormal = 0, 0, 2\n"));
    assert_int_equal(SC.dim, 3);
    assert_int_equal(SC.seed, 42);
    assert_int_equal(scene_vertical_axis(&SC), 2);
    assert_near(SC.gravity[2], -9.81, 0);
    assert_near(SC.gravity[1], 0, 0);
    assert_int_equal(SC.periodic[1], 1);
    assert_int_equal(SC.periodic[0], 0);
    assert_near(SC.dx, 0.02, 1e-17);
    assert_near(SC.t_end, 0.5, 1e-16);
    assert_int_equal(SC.nsolid, 2);
    assert_int_equal(SC.solid[0].kind, SOLID_CYLINDER);
    assert_near(SC.solid[0].radius, 0.005, 1e-18);
    assert_int_equal(SC.solid[0].caps, 0);
    assert_int_equal(SC.solid[1].kind, SOLID_PLANE);
    assert_near(SC.solid[1].normal[2], 1.0, 0);
    assert_int_equal(SC.nrain, 1);
    assert_near(SC.rain[0].drop_diameter, 0.002, 1e-18);
    assert_int_equal(SC.rain[0].terminal, 1);
    assert_near(SC.rain[0].t_end, 1e30, 0);
    assert_int_equal(SC.ngauge, 1);
    assert_near(SC.gauge[0].lo[2], 0.0, 0);
    assert_near(SC.gauge[0].hi[2], 0.4, 0); /* default: the domain */
    assert_int_equal(SC.nsink, 1);
}

static void test_units_convert_to_si(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[inflow.in]\nlo = 0, 0\nhi = 0, 0.1\ndirection = +x\nflow_rate = 20 l/min\n"
                          "[rain.a]\nlo = 0, 0.4\nhi = 1, 0.5\nintensity = 1 mm/min\ndrop_diameter = 3\n"
                          "[rain.b]\nlo = 0, 0.4\nhi = 1, 0.5\nintensity = 36 mm/h\nt_start = 0.5 min\n"
                          "[particles]\nh_factor = 1.5\n"));
    assert_near(SC.inflow[0].flow_rate, 20e-3 / 60, 1e-12);
    report("20 l/min -> %.6g m3/s", SC.inflow[0].flow_rate);
    assert_near(SC.inflow[0].velocity, 0, 0);
    assert_int_equal(SC.inflow[0].axis, 0);
    assert_int_equal(SC.inflow[0].sign, 1);
    assert_near(SC.rain[0].intensity, 1.6667e-5, 1e-9);
    assert_near(SC.rain[0].drop_diameter, 0.003, 1e-15);
    assert_near(SC.rain[1].intensity, 1e-5, 1e-18);
    assert_near(SC.rain[1].t_start, 30, 1e-12);
    expect_ok(
        load("[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 1\n[particles]\ndx = 1 cm\n[time]\nt_end = 1\n"
             "[fluid.w]\nlo = 0, 0\nhi = 1, 1\n"));
    assert_near(SC.dx, 0.01, 1e-18);
}

static void test_vector_unit_applies_to_all_components(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[sink.s]\nlo = 10, 0 cm\nhi = 200, 100 mm\n"));
    assert_near(SC.sink[0].lo[0], 0.1, 1e-16);
    assert_near(SC.sink[0].hi[0], 0.2, 1e-16);
    assert_near(SC.sink[0].hi[1], 0.1, 1e-16);
    expect_err(load(BASE2D "[sink.s]\nlo = 10 cm, 0\nhi = 0.2, 0.1\n"),
               "t.ini:14:", "sink.s.lo:", "last number");
}

static void test_wrong_unit_lists_allowed_units(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[rain.storm]\nlo = 0, 0.4\nhi = 1, 0.5\nintensity = 3 kg\n"),
               "t.ini:16: rain.storm.intensity: wrong unit 'kg' (allowed: mm/h, mm/min, m/s)");
    expect_err(load(BASE2D "[physics]\ncs = 0.1 m\n"),
               "t.ini:14: physics.cs: wrong unit 'm' (allowed: no unit)");
}

static void test_missing_file_reports_cannot_open(void **state)
{
    (void)state;
    expect_err(scene_load(&SC, "/nonexistent/x.ini", NULL, 0, &E),
               "/nonexistent/x.ini: cannot open: No such file");
}

static void test_ini_syntax_error_names_line(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[sink.s\nlo = 0, 0\n"), "t.ini:13:", "syntax error");
    expect_err(load(BASE2D "just words\n"), "t.ini:13:", "syntax error");
    expect_err(load("dim = 2\n" BASE2D), "t.ini:1:", "outside any section");
}

static void test_unknown_section_names_line_and_suggests(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[phyiscs]\ncs = 0.1\n"), "t.ini:13:", "[phyiscs]: unknown section", "'physics'");
    expect_err(load(BASE2D "[bx.a]\nlo = 0, 0\n"), "t.ini:13:", "unknown section", "'box'");
    expect_err(load(BASE2D "[box.a b]\nlo = 0, 0\n"), "t.ini:13:", "bad object name");
}

static void test_unknown_key_names_line_and_key(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[particles]\nh_factr = 1.2\n"), "t.ini:14: particles.h_factr: unknown key",
               "did you mean 'h_factor'", "allowed: dx, h_factor");
    expect_err(load(BASE2D "[fluid.water]\nvelocty = 1, 0\n"),
               "t.ini:14: fluid.water.velocty:", "'velocity'");
}

static void test_key_given_twice_in_section_rejected(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[particles]\ndx = 0.02\n"), "t.ini:14: particles.dx: key given twice",
               "first at t.ini:7");
    expect_err(load(BASE2D "[box.a]\nlo = 0, 0\nhi = 1, 1\nlo = 0, 0\n"),
               "t.ini:16: box.a.lo: key given twice");
}

static void test_same_header_again_continues_object(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[sink.s]\nlo = 0, 0\n[time]\ncfl = 0.3\n[sink.s]\nhi = 0.1, 0.1\n[sink.t]\nlo = "
                          "0, 0\nhi = 1, 0.1\n"));
    assert_int_equal(SC.nsink, 2);
    assert_int_equal(SC.sink[0].line, 13);
    assert_near(SC.sink[0].hi[0], 0.1, 0);
    assert_string_equal(SC.sink[1].name, "t");
    assert_near(SC.cfl, 0.3, 0);
}

static void test_missing_required_key_names_header_line(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[box.wall]\nlo = 0, 0\n"), "t.ini:13: box.wall.hi: missing required key");
    expect_err(load("[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 1\n[time]\nt_end = 1\n[fluid.w]\nlo = 0, "
                    "0\nhi = 1, 1\n"),
               "t.ini: particles.dx: missing required key");
    expect_ok(load(BASE2D "[domain]\n[particles]\n")); /* headers again, no keys: fine */
    expect_err(load("[scene]\n[domain]\nlo = 0, 0\n"),
               "t.ini:1: scene.dim: missing required key (allowed: 2, 3)");
}

static void test_unparseable_numbers_rejected(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[time]\ncfl = 0.01x\n"), "t.ini:14: time.cfl: not a number '0.01x'");
    expect_err(load(BASE2D "[time]\ncfl =\n"), "t.ini:14: time.cfl: empty value");
    expect_err(load(BASE2D "[time]\ncfl = nan\n"), "t.ini:14: time.cfl: not a finite number");
    expect_err(load(BASE2D "[time]\ndt_max = inf\n"), "t.ini:14: time.dt_max: not a finite number");
    expect_err(load(BASE2D "[box.a]\nlo = 0,, 0\nhi = 1, 1\n"), "t.ini:14: box.a.lo:");
    expect_err(load(BASE2D "[box.a]\nlo = 0, 0\nhi = 1, 1\nrepeat = 2.5\n"),
               "t.ini:16: box.a.repeat: not an integer");
}

static void test_wrong_vector_length_for_dim_rejected(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[sink.s]\nlo = 0, 0, 0\nhi = 1, 1\n"), "t.ini:14: sink.s.lo: expected 2",
               "got 3");
    expect_err(load(BASE3D "[fluid.w]\nlo = 0, 0\nhi = 1, 1, 1\n"), "t.ini:13: fluid.w.lo: expected 3",
               "got 2");
}

static void test_out_of_range_value_rejected(void **state)
{
    (void)state;
    const char *t = "[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 1\n[particles]\ndx = -0.01\n";
    expect_err(load(t), "t.ini:7: particles.dx: must be > 0 (got -0.01; allowed: > 0 m)");
    expect_err(load(BASE2D "[particles]\nh_factor = 3\n"), "t.ini:14: particles.h_factor: must be <= 2.5",
               "allowed: 1 to 2.5");
    expect_err(load(BASE2D "[time]\ncfl = 0\n"), "time.cfl: must be > 0", "allowed: > 0 and <= 1");
    expect_err(load(BASE2D "[rain.r]\nlo = 0, 0\nhi = 1, 0.5\nintensity = 1\ndrop_diameter = 7\n"),
               "t.ini:17: rain.r.drop_diameter: must be <= 6", "0.1 to 6 mm");
    expect_err(load("[scene]\ndim = 4\n"), "t.ini:2: scene.dim: must be <= 3");
}

static void test_bad_enum_lists_names(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[wall]\nmode = sticky\n"),
               "t.ini:14: wall.mode: unknown value 'sticky' (allowed: no_slip, free_slip, wall_law)");
    expect_err(load(BASE2D "[physics]\neddy_viscosity = maybe\n"),
               "t.ini:14: physics.eddy_viscosity: not a bool");
    expect_err(load(BASE2D "[domain]\n[inflow.i]\nlo = 0, 0\nhi = 0, 0.1\ndirection = up\nvelocity = 1\n"),
               "t.ini:17: inflow.i.direction: unknown direction 'up'");
}

static void test_bools_enums_and_lists_accept_all_spellings(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[physics]\neddy_viscosity = Yes\ndensity_diffusion = 1\nviscosity = "
                          "MORRIS\n[wall]\nmode = wall_law\n"
                          "[domain]\nperiodic = x, y\n"));
    assert_int_equal(SC.eddy_viscosity, 1);
    assert_int_equal(SC.density_diffusion, 1);
    assert_int_equal(SC.visc_form, VISC_MORRIS);
    assert_int_equal(SC.wall_mode, WALL_LAW);
    assert_int_equal(SC.periodic[0] + SC.periodic[1], 2);
    expect_err(load(BASE2D "[domain]\nperiodic = z\n"), "t.ini:14: domain.periodic:", "'z'");
}

static void test_too_many_objects_rejected(void **state)
{
    (void)state;
    size_t cap = 64 * 1024;
    char *t = malloc(cap);
    size_t l = (size_t)snprintf(t, cap, "%s", BASE2D);
    for (int i = 0; i <= SCENE_MAX_OBJ; i++)
        l += (size_t)snprintf(t + l, cap - l, "[sink.s%d]\nlo = 0, 0\nhi = 0.1, 0.1\n", i);
    expect_err(load(t), "t.ini:", "sink.s256: too many objects");
    char line[32];
    snprintf(line, sizeof line, "t.ini:%d:", 13 + 3 * SCENE_MAX_OBJ);
    expect_err(ISPH_ERR, line);
    free(t);
}

static void test_polygon_vertices_limits_and_normal_normalised(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[polygon.ramp]\nvertices = 0,0;0.5,0.1;1,0.1 ; a ramp\nnormal = 0, 3\n"));
    assert_int_equal(SC.solid[0].kind, SOLID_POLYGON);
    assert_int_equal(SC.solid[0].nvert, 3);
    assert_near(SC.solid[0].vert[1][0], 0.5, 0);
    assert_near(SC.solid[0].vert[2][1], 0.1, 0);
    assert_near(SC.solid[0].normal[1], 1.0, 0);
    char t[4096];
    size_t l = (size_t)snprintf(t, sizeof t, "%s[polygon.p]\nnormal = 0, 1\nvertices = 0,0", BASE2D);
    for (int i = 1; i <= SCENE_MAX_POLY; i++) l += (size_t)snprintf(t + l, sizeof t - l, ";%d,0", i);
    snprintf(t + l, sizeof t - l, "\n");
    expect_err(load(t), "t.ini:15: polygon.p.vertices: too many vertices");
    expect_err(load(BASE2D "[polygon.p]\nvertices = 0,0\nnormal = 0, 1\n"),
               "t.ini:14: polygon.p.vertices: too few");
    expect_err(load(BASE2D "[polygon.p]\nvertices = 0,0;1,0\nnormal = 0, 0\n"),
               "t.ini:15: polygon.p.normal: zero vector");
    expect_err(load(BASE2D "[polygon.p]\nvertices = 0,0;1\nnormal = 0, 1\n"),
               "t.ini:14: polygon.p.vertices: point 2:");
}

static void test_objects_outside_domain_name_axis_and_bound(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[fluid.column]\nlo = 0, 0\nhi = 0.5, 2.5\n"),
               "t.ini:13: fluid.column.hi: outside the domain (y = 2.5 > domain.hi 0.5)");
    expect_err(load(BASE2D "[sink.s]\nlo = -0.1, 0\nhi = 0.5, 0.1\n"),
               "t.ini:13: sink.s.lo: outside the domain (x = -0.1 < domain.lo 0)");
    expect_ok(load(BASE2D "[sink.s]\nlo = -1e-10, 0\nhi = 1.0000000001, 0.1\n")); /* within 1e-9 m */
    expect_err(load(BASE2D "[gauge.g]\naxis = x\nposition = 1.5\n"),
               "t.ini:13: gauge.g.position: outside the domain (x = 1.5 > domain.hi 1)");
    expect_err(load(BASE2D "[rain.r]\nlo = 0, 0.4\nhi = 1, 0.6\nintensity = 1\n"),
               "t.ini:13: rain.r.hi: outside the domain (y = 0.6");
}

static void test_lo_not_below_hi_rejected(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[box.b]\nlo = 0, 0.5\nhi = 1, 0.5\n"),
               "t.ini:13: box.b.hi: must be > lo along y");
    expect_err(
        load("[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, -1\n[particles]\ndx = 0.1\n[time]\nt_end = 1\n"),
        "t.ini:5: domain.hi: must be > domain.lo along y");
}

static void test_scene_without_fluid_source_rejected(void **state)
{
    (void)state;
    expect_err(
        load("[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 1\n[particles]\ndx = 0.1\n[time]\nt_end = 1\n"),
        "t.ini: no fluid");
}

static void test_dx_not_below_smallest_extent_rejected(void **state)
{
    (void)state;
    const char *t =
        "[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 0.5\n[particles]\ndx = 0.6\n[time]\nt_end = 1\n"
        "[fluid.w]\nlo = 0, 0\nhi = 1, 0.5\n";
    expect_err(load(t), "t.ini:7: particles.dx: must be smaller than the smallest domain extent", "along y");
}

static void test_inflow_rules(void **state)
{
    (void)state;
    const char *face = "[inflow.i]\nlo = 0, 0\nhi = 0, 0.1\ndirection = +x\n";
    char t[2048];
    snprintf(t, sizeof t, "%s%svelocity = 0.5\n", BASE2D, face);
    expect_ok(load(t));
    assert_near(SC.inflow[0].velocity, 0.5, 0);
    assert_near(SC.inflow[0].flow_rate, 0, 0);
    assert_near(SC.inflow[0].t_end, 1e30, 0);
    snprintf(t, sizeof t, "%s%s", BASE2D, face);
    expect_err(load(t), "t.ini:13: inflow.i.velocity: neither velocity nor flow_rate", "exactly one");
    snprintf(t, sizeof t, "%s%svelocity = 0.5\nflow_rate = 1\n", BASE2D, face);
    expect_err(load(t), "t.ini:18: inflow.i.flow_rate: both");
    snprintf(t, sizeof t, "%s[inflow.i]\nlo = 0, 0\nhi = 0, 0.1\ndirection = -y\nvelocity = 1\n", BASE2D);
    expect_err(load(t), "t.ini:16: inflow.i.direction: axis y is not the face normal (allowed: +x or -x)");
    snprintf(t, sizeof t, "%s[inflow.i]\nlo = 0, 0\nhi = 0.1, 0.1\ndirection = +x\nvelocity = 1\n", BASE2D);
    expect_err(load(t), "t.ini:13: inflow.i.hi: the face must have zero extent along exactly one axis");
    snprintf(t, sizeof t, "%s[domain]\nperiodic = x\n%svelocity = 1\n", BASE2D, face);
    expect_err(load(t), "t.ini:18: inflow.i.direction: inflow along periodic axis x");
    snprintf(t, sizeof t, "%s%svelocity = 1\nt_start = 2\nt_end = 1\n", BASE2D, face);
    expect_err(load(t), "t.ini:19: inflow.i.t_end: must be > t_start");
    /* an inflow alone is a fluid source */
    expect_ok(
        load("[scene]\ndim = 2\n[domain]\nlo = 0, 0\nhi = 1, 1\n[particles]\ndx = 0.1\n[time]\nt_end = 1\n"
             "[inflow.i]\nlo = 0, 0\nhi = 0, 0.1\ndirection = +x\nvelocity = 1\n"));
}

static void test_open_boundary_keys(void **state)
{
    (void)state;
    const char *face = "[inflow.i]\nlo = 0, 0\nhi = 0, 0.1\ndirection = +x\nvelocity = 0.5\n";
    char t[2048];
    snprintf(t, sizeof t, "%s%s", BASE2D, face);
    expect_ok(load(t));
    assert_int_equal(SC.inflow[0].pressure, INFLOW_P_TOP);
    snprintf(t, sizeof t, "%s%spressure = follow\n", BASE2D, face);
    expect_ok(load(t));
    assert_int_equal(SC.inflow[0].pressure, INFLOW_P_FOLLOW);
    snprintf(t, sizeof t, "%s%spressure = pond\n", BASE2D, face);
    expect_err(load(t), "t.ini:18: inflow.i.pressure:", "'pond'");
    snprintf(t, sizeof t,
             "%s[inflow.i]\nlo = 0, 0\nhi = 0, 0.1\ndirection = +x\nfrom = none.h5\npressure = follow\n",
             BASE2D);
    expect_err(load(t), "t.ini:18: inflow.i.pressure: follow on a face replaying an interface file");
    const char *sink = "[sink.s]\nlo = 0.8, 0\nhi = 1, 0.5\n";
    snprintf(t, sizeof t, "%s%s", BASE2D, sink);
    expect_ok(load(t));
    assert_int_equal(SC.sink[0].has_level, 0);
    snprintf(t, sizeof t, "%s%slevel = 8 cm\n", BASE2D, sink);
    expect_ok(load(t));
    assert_int_equal(SC.sink[0].has_level, 1);
    assert_near(SC.sink[0].level, 0.08, 1e-15);
    snprintf(t, sizeof t, "%s%slevel = 0.6\n", BASE2D, sink);
    expect_err(load(t), "t.ini:16: sink.s.level: 0.6 m outside the box's y = 0 .. 0.5 m");
    snprintf(t, sizeof t, "%s%slevel = 5 l/s\n", BASE2D, sink);
    expect_err(load(t), "t.ini:16: sink.s.level:");
}

static void test_box_open_faces_need_hollow(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[box.t]\nlo = 0, 0\nhi = 1, 0.5\nmode = hollow\nopen = -x, +y\n"));
    assert_int_equal(SC.solid[0].open_faces, (1u << 0) | (1u << 3));
    expect_err(load(BASE2D "[box.t]\nlo = 0, 0\nhi = 1, 0.5\nopen = +y\n"),
               "t.ini:16: box.t.open: open faces need mode = hollow");
    expect_err(load(BASE2D "[box.t]\nlo = 0, 0\nhi = 1, 0.5\nmode = hollow\nopen = +z\n"),
               "t.ini:17: box.t.open:", "'+z'");
}

static void test_gauge_defaults_to_domain_and_axis_below_dim(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[gauge.g]\naxis = y\nposition = 0.25\n"));
    assert_int_equal(SC.gauge[0].axis, 1);
    assert_near(SC.gauge[0].lo[0], 0, 0);
    assert_near(SC.gauge[0].hi[0], 1, 0);
    expect_err(load(BASE2D "[gauge.g]\naxis = z\nposition = 0.25\n"),
               "t.ini:14: gauge.g.axis: axis z in a 2-D scene");
    expect_err(load(BASE2D "[gauge.g]\naxis = x\n"), "t.ini:13: gauge.g.position: missing required key");
}

static void test_split_axis_and_rebalance_checked(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[domain]\nsplit_axis = y\nrebalance = 0.05\n"));
    assert_int_equal(SC.split_axis, 2); /* 1 + axis */
    assert_near(SC.rebalance, 0.05, 0);
    expect_ok(load(BASE2D));
    assert_int_equal(SC.split_axis, 0); /* auto */
    assert_near(SC.rebalance, 0.1, 0);
    expect_err(load(BASE2D "[domain]\nsplit_axis = z\n"),
               "t.ini:14: domain.split_axis: axis z in a 2-D scene");
    expect_err(load(BASE2D "[domain]\nsplit_axis = w\n"), "t.ini:14: domain.split_axis: unknown value 'w'");
    expect_err(load(BASE2D "[domain]\nrebalance = 0\n"), "t.ini:14: domain.rebalance");
}

static void test_cylinder_needs_distinct_p1_in_3d_only(void **state)
{
    (void)state;
    expect_ok(load(BASE2D "[cylinder.c]\np0 = 0.5, 0.25\nradius = 1 cm\nmode = hollow\n"));
    assert_int_equal(SC.solid[0].hollow, 1);
    assert_int_equal(SC.solid[0].caps, 1);
    expect_err(load(BASE3D "[cylinder.c]\np0 = 0, 0, 0\nradius = 0.1\n"),
               "t.ini:12: cylinder.c.p1: missing required key");
    expect_err(load(BASE3D "[cylinder.c]\np0 = 0, 0, 0\np1 = 0, 0, 0\nradius = 0.1\n"),
               "t.ini:14: cylinder.c.p1: equal to p0");
}

static void test_overrides_apply_after_file(void **state)
{
    (void)state;
    const char *ov[] = {"particles.dx=0.005", "fluid.water.hi = 0.4, 0.3", "physics.eddy_viscosity=on",
                        "scene.name=run7",    "fluid.water.velocity=1, 0", "fluid.rho0=1000 kg/m3"};
    expect_ok(load_ov(BASE2D, ov, 6));
    assert_near(SC.dx, 0.005, 0);
    assert_near(SC.fluid[0].hi[0], 0.4, 0);
    assert_near(SC.fluid[0].velocity[0], 1, 0);
    assert_int_equal(SC.eddy_viscosity, 1);
    assert_string_equal(SC.name, "run7");
    assert_near(SC.rho0, 1000, 0);
    const char *ov3[] = {"output.csv_dt = 5 ms"}; /* a section the file does not have */
    expect_ok(load_ov(BASE2D, ov3, 1));
    assert_near(SC.csv_dt, 0.005, 1e-18);
}

static void test_bad_overrides_rejected_with_position(void **state)
{
    (void)state;
    const char *a[] = {"particles.dx=0.005", "particles.dx=-1"};
    expect_err(load_ov(BASE2D, a, 2), "-P:2: particles.dx: must be > 0");
    const char *b[] = {"particles.dz=1"};
    expect_err(load_ov(BASE2D, b, 1), "-P:1: particles.dz: unknown key", "'dx'");
    const char *c[] = {"fluid.lake.lo=0, 0"};
    expect_err(load_ov(BASE2D, c, 1), "-P:1: fluid.lake.lo: unknown section or object");
    const char *d[] = {"nodot=1"};
    expect_err(load_ov(BASE2D, d, 1), "-P:1:", "bad override");
    const char *f[] = {"physics.gravity=0, 0, 0"};
    expect_err(load_ov(BASE2D, f, 1), "-P:1: physics.gravity: expected 2");
}

static int same_scene(struct scene *a, struct scene *b)
{
    /* file and lines legitimately differ between the original and the resolved file */
    memset(a->file, 0, sizeof a->file);
    memset(b->file, 0, sizeof b->file);
    for (int i = 0; i < SCENE_MAX_OBJ; i++) {
        a->solid[i].line = b->solid[i].line = 0;
        a->fluid[i].line = b->fluid[i].line = 0;
        a->inflow[i].line = b->inflow[i].line = 0;
        a->rain[i].line = b->rain[i].line = 0;
        a->sink[i].line = b->sink[i].line = 0;
        a->gauge[i].line = b->gauge[i].line = 0;
    }
    const unsigned char *pa = (const unsigned char *)a, *pb = (const unsigned char *)b;
    for (size_t i = 0; i < sizeof *a; i++)
        if (pa[i] != pb[i]) {
            printf("    first difference at byte %zu of struct scene\n", i);
            return 0;
        }
    return 1;
}

static void round_trip(const char *text, const char *out)
{
    expect_ok(load(text));
    expect_ok(scene_write_resolved(&SC, out, &E));
    if (scene_load(&SC2, out, NULL, 0, &E) != ISPH_OK) fail_msg("reload of %s: %s", out, E.text);
    assert_string_equal(SC2.file, out);
    assert_true(same_scene(&SC, &SC2));
    remove(out);
}

static void test_write_resolved_round_trip_is_identical(void **state)
{
    (void)state;
    round_trip(
        BASE2D
        "[scene]\n[box.t]\nlo = 0, 0\nhi = 1, 0.5\nmode = hollow\nopen = +y\nrepeat = 3\nstep = 0.1, 0\n"
        "[polygon.p]\nvertices = 0,0;0.3,0.1;1,0.1 cm\nnormal = 1, 3\nvelocity = 0.1, 0.2\n"
        "[plane.pl]\npoint = 0, 0.1\nnormal = 0.3, 0.7\n[cylinder.c]\np0 = 0.5, 0.25\nradius = 1 cm\n"
        "[fluid.w2]\nlo = 0.1, 0.1\nhi = 0.3, 0.3\nsurface = 0.25\npressure = zero\n"
        "[inflow.i]\nlo = 0, 0.1\nhi = 0, 0.2\ndirection = +x\nflow_rate = 20 l/min\n"
        "[inflow.j]\nlo = 1, 0.1\nhi = 1, 0.2\ndirection = -x\nvelocity = 0.3\nt_end = 2 min\n"
        "[rain.r]\nlo = 0, 0.4\nhi = 1, 0.5\nintensity = 1 mm/min\ndrop_diameter = 1.7\n"
        "[sink.s]\nlo = 0.9, 0\nhi = 1, 0.01\n[gauge.g]\naxis = x\nposition = 0.333333333333333333\n"
        "[physics]\ngravity = 0.19616, -9.80804\nviscosity = morris\n[wall]\nmode = wall_law\nks = 0.1 mm\n",
        tu_tmp("test_scene_rt2.ini"));
}

static void test_write_resolved_round_trip_3d_and_unwritable_path(void **state)
{
    (void)state;
    expect_err(load(BASE2D "[gauge.g]\naxis = x\nposition = 1/3\n"), "not a number '1/3'");
    char t[4096];
    size_t l =
        (size_t)snprintf(t, sizeof t, "%s[polygon.p]\nnormal = 0.1, 0.2, 0.3\nvertices = 0,0,0", BASE3D);
    for (int i = 1; i < SCENE_MAX_POLY; i++)
        l += (size_t)snprintf(t + l, sizeof t - l, ";%.15g,0.%d,0.%d", 1.0 / 7 * i, i, i);
    snprintf(t + l, sizeof t - l,
             "\n[cylinder.c]\np0 = 0, 0, 0\np1 = 0.1, 0.2, 0.3\nradius = 0.01\n"
             "[inflow.i]\nlo = 0, 0, 0\nhi = 0, 0.1, 0.1\ndirection = +x\nvelocity = 1\n");
    round_trip(t, tu_tmp("test_scene_rt3.ini"));
    expect_ok(load(BASE2D));
    expect_err(scene_write_resolved(&SC, "/nonexistent/dir/x.ini", &E),
               "/nonexistent/dir/x.ini: cannot open");
}

static void test_every_scene_file_in_tests_scenes_loads(void **state)
{
    (void)state;
    static const char *const files[] = {"couette",    "dambreak_2d",    "hydrostatic_2d", "hydrostatic_3d",
                                        "poiseuille", "inflow_channel", "rain_box"};
    char path[256];
    int tested = 0;
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(path, sizeof path, "tests/scenes/%s.ini", files[i]);
        FILE *f = fopen(path, "r");
        if (!f) continue; /* a scene may be renamed by its owner; the rest must load */
        fclose(f);
        if (scene_load(&SC, path, NULL, 0, &E) != ISPH_OK) fail_msg("%s", E.text);
        assert_string_equal(SC.name, files[i]);
        tested++;
    }
    assert_true(tested >= 5);
    /* spot checks */
    expect_ok(scene_load(&SC, "tests/scenes/dambreak_2d.ini", NULL, 0, &E));
    assert_int_equal(SC.solid[0].open_faces, 1u << 3);
    assert_near(SC.fluid[0].hi[1], 0.2, 0);
    expect_ok(scene_load(&SC, "tests/scenes/couette.ini", NULL, 0, &E));
    assert_int_equal(SC.periodic[0], 1);
    assert_near(SC.solid[1].velocity[0], 2.5e-5, 0);
    assert_near(SC.solid[1].normal[1], -1, 0);
    assert_int_equal(SC.solid[1].repeat, 1);
}

static void test_indented_keys_comments_and_crlf(void **state)
{
    (void)state;
    expect_ok(load(
        "\xEF\xBB\xBF; comment\r\n# hash comment\r\n[scene]\r\n  dim = 2 ; two\r\n[domain]\r\n\tlo = 0, 0\r\n"
        "hi = 1, 1\r\n[particles]\r\ndx: 0.1\r\n[time]\r\nt_end = 1\r\n[ fluid.w ]\r\nlo = 0, 0\r\nhi = 1, "
        "1\r\n"
        "[scene]\r\nname = a#b\r\n"));
    assert_int_equal(SC.dim, 2);
    assert_near(SC.dx, 0.1, 0);
    assert_string_equal(SC.name, "a#b");
    assert_int_equal(SC.fluid[0].line, 12);
}

static void test_garbage_input_is_rejected_without_crash(void **state)
{
    (void)state;
    static const char *const junk[] = {
        "",
        "\n\n\n",
        "[",
        "]",
        "=",
        "[]\n=\n",
        "[scene]\ndim = 2\n[domain]\nlo = ,\n",
        "[scene]\ndim=\xff\xfe\n",
        "[.]\n",
        "[box.]\n",
        "[scene.x.y]\na=b\n",
        "[scene]\ndim = 3\n[domain]\nlo=1e400,0,0\n",
        "[scene]\ndim = 99999999999999999999\n",
        "[scene]\ndim = 2\n[polygon.p]\nvertices=;;;;;;;;;;;;;;;;;;;;;\n",
        "[scene]\ndim = 2\n[box.a]\nopen = -x,-x,-x,-x,-x,-x,-x,-x\n",
        "\0[scene]",
        "[scene]\n\n\n\ndim = 2 ;;;;\n",
    };
    for (size_t i = 0; i < sizeof junk / sizeof junk[0]; i++) {
        E.text[0] = '\0';
        assert_int_equal(load(junk[i]), ISPH_ERR);
        assert_true(strlen(E.text) > 5);
    }
    /* pseudo-random bytes, and one very long line */
    unsigned s = 12345;
    char buf[600];
    for (int r = 0; r < 300; r++) {
        size_t n = (size_t)(r % 500) + 1;
        for (size_t i = 0; i < n; i++) {
            s = s * 1103515245u + 12345u;
            const char alphabet[] = "[]=;:,.#\n \t-+0123456789abcdexyz";
            buf[i] = (r & 1) ? (char)((s >> 16) % 255 + 1) : alphabet[(s >> 16) % (sizeof alphabet - 1)];
        }
        buf[n] = '\0';
        (void)load(buf);
    }
    size_t big = 200000;
    char *t = malloc(big + 64);
    memcpy(t, "[scene]\nname = ", 15);
    memset(t + 15, 'a', big);
    strcpy(t + 15 + big, "\ndim = 2\n");
    expect_err(load(t), "t.ini:2: scene.name: too long");
    free(t);
    assert_int_equal(scene_load_string(&SC, "n.ini", NULL, NULL, 0, &E), ISPH_ERR);
}

static void test_reference_doc_matches_key_table(void **state)
{
    (void)state;
    const char *out = tu_tmp("test_scene_reference.md");
    expect_ok(scene_write_reference(out, &E));
    FILE *a = fopen(out, "rb"), *b = fopen("docs/scene_reference.md", "rb");
    assert_non_null(a);
    if (!b) fail_msg("docs/scene_reference.md missing: regenerate it with scene_write_reference()");
    int ca, cb, same = 1;
    do {
        ca = fgetc(a);
        cb = fgetc(b);
        if (ca != cb) same = 0;
    } while (same && ca != EOF);
    fclose(a);
    fclose(b);
    if (!same) fail_msg("docs/scene_reference.md differs from the key table: regenerate it (see %s)", out);
    remove(out);
    /* the example scene at the top of the reference must load */
    b = fopen("docs/scene_reference.md", "rb");
    assert_non_null(b);
    static char doc[65536];
    size_t n = fread(doc, 1, sizeof doc - 1, b);
    fclose(b);
    doc[n] = '\0';
    char *start = strstr(doc, "```ini\n");
    assert_non_null(start);
    start += 7;
    char *end = strstr(start, "```");
    assert_non_null(end);
    *end = '\0';
    expect_ok(scene_load_string(&SC, "example.ini", start, NULL, 0, &E));
    assert_near(SC.dx, 0.004, 1e-18);
    assert_int_equal(SC.ninflow, 1);
}

/* ---------------------------------------------------------------- base scenes */

/* Write `text` to `name` in the scratch folder; its path. */
static const char *write_scene(const char *name, const char *text)
{
    const char *path = tu_tmp(name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return path;
}

/* A base of BASE2D's 12 lines, then a tank (lines 13-16) and a sink (lines 17-19). */
#define BASE_OF_DERIVED \
    BASE2D "[box.tank]\nlo = 0, 0\nhi = 1, 0.5\nmode = hollow\n[sink.drain]\nlo = 0.9, 0\nhi = 1, 0.05\n"
/* Built on it: a scalar, a vector, keys of two objects of the base, and a new object. */
#define DERIVED       \
    "[scene]\n"       \
    "base = b.ini\n"  \
    "[particles]\n"   \
    "dx = 0.02\n"     \
    "[domain]\n"      \
    "hi = 1.2, 0.6\n" \
    "[fluid.water]\n" \
    "hi = 0.6, 0.3\n" \
    "[sink.drain]\n"  \
    "hi = 1, 0.02\n"  \
    "[gauge.g]\n"     \
    "axis = x\n"      \
    "position = 0.5\n"

static const char *write_derived(void)
{
    write_scene("b.ini", BASE_OF_DERIVED);
    return write_scene("d.ini", DERIVED);
}

static void test_base_keys_are_overridden_and_objects_added(void **state)
{
    (void)state;
    expect_ok(scene_load(&SC, write_derived(), NULL, 0, &E));
    assert_near(SC.dx, 0.02, 0);   /* scalar of the file */
    assert_near(SC.hi[0], 1.2, 0); /* vector of the file */
    assert_near(SC.hi[1], 0.6, 0);
    assert_near(SC.lo[0], 0, 0); /* the base's */
    assert_near(SC.t_end, 1, 0);
    assert_int_equal(SC.dim, 2);
    assert_int_equal(SC.nfluid, 1); /* an object of the base, one key replaced */
    assert_near(SC.fluid[0].hi[0], 0.6, 0);
    assert_near(SC.fluid[0].hi[1], 0.3, 0);
    assert_near(SC.fluid[0].lo[1], 0, 0);
    assert_int_equal(SC.nsink, 1);
    assert_near(SC.sink[0].lo[0], 0.9, 0);
    assert_near(SC.sink[0].hi[1], 0.02, 0);
    assert_int_equal(SC.nsolid, 1); /* the base's alone */
    assert_int_equal(SC.solid[0].hollow, 1);
    assert_int_equal(SC.ngauge, 1); /* added by the file */
    assert_near(SC.gauge[0].position, 0.5, 0);
    assert_string_equal(SC.name, "d"); /* its own file's name */
    /* objects' lines are lines of the file: its header, else its base key */
    assert_int_equal(SC.fluid[0].line, 7);
    assert_int_equal(SC.sink[0].line, 9);
    assert_int_equal(SC.gauge[0].line, 11);
    assert_int_equal(SC.solid[0].line, 2);
}

static void test_base_chain_reads_paths_beside_each_file(void **state)
{
    (void)state;
    char sub[600];
    snprintf(sub, sizeof sub, "%s", tu_tmp("sub"));
    assert_true(mkdir(sub, 0700) == 0 || errno == EEXIST);
    write_scene("sub/c.ini", BASE2D "[scene]\nname = from_base\n[time]\ncfl = 0.1\ndt_max = 2e-4\n");
    write_scene("sub/b.ini", "[scene]\nbase = c.ini\n[time]\nt_end = 2\ncfl = 0.3\n");
    const char *a = write_scene("a.ini", "[scene]\nbase = sub/b.ini\n[time]\nt_end = 3\n");
    expect_ok(scene_load(&SC, a, NULL, 0, &E));
    assert_near(SC.t_end, 3, 0);       /* a */
    assert_near(SC.cfl, 0.3, 0);       /* b over c */
    assert_near(SC.dt_max, 2e-4, 0);   /* c */
    assert_near(SC.dx, 0.01, 0);       /* c */
    assert_string_equal(SC.name, "a"); /* a base's name is not inherited */
    expect_ok(scene_load(&SC, tu_tmp("sub/c.ini"), NULL, 0, &E));
    assert_string_equal(SC.name, "from_base");
    expect_ok(
        scene_load(&SC, write_scene("named.ini", "[scene]\nbase = sub/b.ini\nname = own\n"), NULL, 0, &E));
    assert_string_equal(SC.name, "own");
}

static void test_base_cycle_refused_with_file_line(void **state)
{
    (void)state;
    expect_err(scene_load(&SC, "tests/bad/base_cycle_a.ini", NULL, 0, &E),
               "tests/bad/base_cycle_b.ini:3: scene.base: a cycle of bases: tests/bad/base_cycle_a.ini -> "
               "tests/bad/base_cycle_b.ini -> tests/bad/base_cycle_a.ini");
    const char *self = write_scene("self.ini", BASE2D "[scene]\nbase = self.ini\n");
    char msg[1200];
    snprintf(msg, sizeof msg, "%s:14: scene.base: a cycle of bases: %s -> %s", self, self, self);
    expect_err(scene_load(&SC, self, NULL, 0, &E), msg);
}

static void test_missing_base_refused_at_base_key(void **state)
{
    (void)state;
    expect_err(
        scene_load(&SC, "tests/bad/base_missing.ini", NULL, 0, &E),
        "tests/bad/base_missing.ini:3: scene.base: tests/bad/no_such_base.ini: cannot open: No such file");
    expect_err(load(BASE2D "[scene]\nbase =\n"), "t.ini:14: scene.base: empty");
    expect_err(load(BASE2D "[scene]\nbase = a.ini\nbase = b.ini\n"), "t.ini:15: scene.base: key given twice");
}

static void test_error_in_base_names_base_file_and_line(void **state)
{
    (void)state;
    expect_err(scene_load(&SC, "tests/bad/base_bad_value.ini", NULL, 0, &E),
               "tests/bad/negative_dx.ini:7: particles.dx: must be > 0");
    expect_err(scene_load(&SC, "tests/bad/base_unknown_key.ini", NULL, 0, &E),
               "tests/bad/unknown_key.ini:8: particles.spacing: unknown key");
    /* the file's own value over a base object: the file's line */
    write_scene("b.ini", BASE_OF_DERIVED);
    char path[600];
    snprintf(path, sizeof path, "%s",
             write_scene("d2.ini", "[scene]\nbase = b.ini\n[fluid.water]\nhi = 0.5, 2.5\n"));
    char msg[700];
    snprintf(msg, sizeof msg, "%s:4: fluid.water.hi: outside the domain (y = 2.5 > domain.hi 0.5)", path);
    expect_err(scene_load(&SC, path, NULL, 0, &E), msg);
    /* the base's own cross check: the base's header line */
    write_scene("b3.ini", BASE2D "[box.b]\nlo = 0, 0.5\nhi = 1, 0.5\n");
    snprintf(msg, sizeof msg, "%s:13: box.b.hi: must be > lo along y", tu_tmp("b3.ini"));
    expect_err(scene_load(&SC, write_scene("d3.ini", "[scene]\nbase = b3.ini\n"), NULL, 0, &E), msg);
}

static void test_overrides_apply_after_base(void **state)
{
    (void)state;
    const char *ov[] = {"particles.dx=0.005", "sink.drain.hi=1, 0.03", "fluid.water.velocity=1, 0"};
    expect_ok(scene_load(&SC, write_derived(), ov, 3, &E));
    assert_near(SC.dx, 0.005, 0);
    assert_near(SC.sink[0].hi[1], 0.03, 0);
    assert_near(SC.fluid[0].velocity[0], 1, 0);
    assert_near(SC.fluid[0].hi[0], 0.6, 0);
    const char *bad[] = {"scene.base=other.ini"};
    expect_err(scene_load(&SC, write_derived(), bad, 1, &E), "-P:1: scene.base: not an override");
}

static void test_resolved_derived_scene_loads_alone_and_equal(void **state)
{
    (void)state;
    expect_ok(scene_load(&SC, write_derived(), NULL, 0, &E));
    const char *out = tu_tmp("params_d.ini");
    expect_ok(scene_write_resolved(&SC, out, &E));
    FILE *f = fopen(out, "rb");
    assert_non_null(f);
    static char txt[65536];
    txt[fread(txt, 1, sizeof txt - 1, f)] = '\0';
    fclose(f);
    assert_null(strstr(txt, "\nbase"));
    if (scene_load(&SC2, out, NULL, 0, &E) != ISPH_OK) fail_msg("reload of %s: %s", out, E.text);
    assert_string_equal(SC2.name, "d");
    assert_true(same_scene(&SC, &SC2));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_valid_2d_scene_loads_values_and_defaults),
        cmocka_unit_test(test_valid_3d_scene_loads_with_gravity_on_z),
        cmocka_unit_test(test_units_convert_to_si),
        cmocka_unit_test(test_vector_unit_applies_to_all_components),
        cmocka_unit_test(test_wrong_unit_lists_allowed_units),
        cmocka_unit_test(test_missing_file_reports_cannot_open),
        cmocka_unit_test(test_ini_syntax_error_names_line),
        cmocka_unit_test(test_unknown_section_names_line_and_suggests),
        cmocka_unit_test(test_unknown_key_names_line_and_key),
        cmocka_unit_test(test_key_given_twice_in_section_rejected),
        cmocka_unit_test(test_same_header_again_continues_object),
        cmocka_unit_test(test_missing_required_key_names_header_line),
        cmocka_unit_test(test_unparseable_numbers_rejected),
        cmocka_unit_test(test_wrong_vector_length_for_dim_rejected),
        cmocka_unit_test(test_out_of_range_value_rejected),
        cmocka_unit_test(test_bad_enum_lists_names),
        cmocka_unit_test(test_bools_enums_and_lists_accept_all_spellings),
        cmocka_unit_test(test_too_many_objects_rejected),
        cmocka_unit_test(test_polygon_vertices_limits_and_normal_normalised),
        cmocka_unit_test(test_objects_outside_domain_name_axis_and_bound),
        cmocka_unit_test(test_lo_not_below_hi_rejected),
        cmocka_unit_test(test_scene_without_fluid_source_rejected),
        cmocka_unit_test(test_dx_not_below_smallest_extent_rejected),
        cmocka_unit_test(test_inflow_rules),
        cmocka_unit_test(test_open_boundary_keys),
        cmocka_unit_test(test_box_open_faces_need_hollow),
        cmocka_unit_test(test_gauge_defaults_to_domain_and_axis_below_dim),
        cmocka_unit_test(test_split_axis_and_rebalance_checked),
        cmocka_unit_test(test_cylinder_needs_distinct_p1_in_3d_only),
        cmocka_unit_test(test_overrides_apply_after_file),
        cmocka_unit_test(test_bad_overrides_rejected_with_position),
        cmocka_unit_test(test_write_resolved_round_trip_is_identical),
        cmocka_unit_test(test_write_resolved_round_trip_3d_and_unwritable_path),
        cmocka_unit_test(test_every_scene_file_in_tests_scenes_loads),
        cmocka_unit_test(test_indented_keys_comments_and_crlf),
        cmocka_unit_test(test_garbage_input_is_rejected_without_crash),
        cmocka_unit_test(test_reference_doc_matches_key_table),
        cmocka_unit_test(test_base_keys_are_overridden_and_objects_added),
        cmocka_unit_test(test_base_chain_reads_paths_beside_each_file),
        cmocka_unit_test(test_base_cycle_refused_with_file_line),
        cmocka_unit_test(test_missing_base_refused_at_base_key),
        cmocka_unit_test(test_error_in_base_names_base_file_and_line),
        cmocka_unit_test(test_overrides_apply_after_base),
        cmocka_unit_test(test_resolved_derived_scene_loads_alone_and_equal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
