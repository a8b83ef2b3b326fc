/* The command line on bad input: each case gives its clear error (file, line, key)
 * and a non-zero exit, never a crash; --help, --version and --check work. Runs the
 * ./inletsph binary of the repository root. */

#include <math.h>

#include "testutil.h"

/* Run a command, capture stdout+stderr into out, return the exit status (-1 if killed). */

static void expect(const char *cmd, int status, const char *const *needles)
{
    char out[8192];
    int rc = tu_run(cmd, out, sizeof out);
    printf("    $ %s -> %d\n    %s", cmd, rc, out);
    assert_int_equal(rc, status);
    for (; *needles; needles++) {
        if (!strstr(out, *needles)) fail_msg("'%s' not in the output", *needles);
    }
}

static void test_help_and_version(void **st)
{
    const char *h[] = {"usage: inletsph", "--check", "-P section.key=value", NULL};
    expect("./inletsph --help", 0, h);
    const char *v[] = {"inletsph 0.", NULL};
    expect("./inletsph --version", 0, v);
}

static void test_missing_scene_file_names_it(void **st)
{
    const char *n[] = {"tests/bad/no_such_scene.ini", NULL};
    expect("./inletsph tests/bad/no_such_scene.ini", 1, n);
}

static void test_no_scene_and_unknown_option_are_usage_errors(void **st)
{
    const char *n[] = {"no scene file", NULL};
    expect("./inletsph", 1, n);
    const char *u[] = {"unknown option '--frobnicate'", NULL};
    expect("./inletsph --frobnicate x.ini", 1, u);
}

static void test_malformed_scene_names_line(void **st)
{
    const char *n[] = {"tests/bad/malformed.ini:1:", NULL};
    expect("./inletsph --check tests/bad/malformed.ini", 1, n);
}

static void test_fluid_outside_domain_names_key(void **st)
{
    const char *n[] = {"tests/bad/fluid_outside.ini:", "fluid.water", "outside the domain", NULL};
    expect("./inletsph --check tests/bad/fluid_outside.ini", 1, n);
}

static void test_zero_and_negative_spacing_rejected(void **st)
{
    const char *n[] = {"tests/bad/negative_dx.ini:7:", "particles.dx", NULL};
    expect("./inletsph --check tests/bad/negative_dx.ini", 1, n);
    const char *z[] = {"tests/bad/zero_dx.ini:7:", "particles.dx", NULL};
    expect("./inletsph --check tests/bad/zero_dx.ini", 1, z);
}

static void test_wrong_unit_rejected(void **st)
{
    const char *n[] = {"tests/bad/wrong_unit.ini:7:", "particles.dx", "wrong unit", NULL};
    expect("./inletsph --check tests/bad/wrong_unit.ini", 1, n);
}

static void test_bad_sink_level_names_key(void **st)
{
    const char *n[] = {"tests/bad/sink_level_outside.ini:17:", "sink.outlet.level", "outside the box", NULL};
    expect("./inletsph --check tests/bad/sink_level_outside.ini", 1, n);
}

static void test_unknown_key_rejected(void **st)
{
    const char *n[] = {"tests/bad/unknown_key.ini:8:", "spacing", NULL};
    expect("./inletsph --check tests/bad/unknown_key.ini", 1, n);
}

/* inflow.from (one-way nesting): a missing file, a file that is not HDF5 and an HDF5 file
 * that is not an interface file (a snapshot) each name the scene file, line and key. */
static void test_bad_inflow_from_file_names_key(void **st)
{
    const char *m[] = {"tests/bad/inflow_from_missing.ini:13: inflow.cut.from:", "no_such_interface.h5",
                       "no such file", NULL};
    expect("./inletsph --check tests/bad/inflow_from_missing.ini", 1, m);
    const char *h[] = {"tests/bad/inflow_from_not_interface.ini:13: inflow.cut.from:", "not an HDF5 file",
                       NULL};
    expect("./inletsph --check tests/bad/inflow_from_not_interface.ini", 1, h);
    const char *ok[] = {"done", NULL};
    expect("./inletsph -q -o $ISPH_TMP/nest_snap -P time.t_end=0.001 tests/scenes/hydrostatic_2d.ini", 0, ok);
    const char *s[] = {"-P:1: inflow.cut.from:", "not an interface file", NULL};
    expect("./inletsph --check -P inflow.cut.from=$ISPH_TMP/nest_snap/snap_000000000.h5 "
           "tests/bad/inflow_from_missing.ini",
           1, s);
    const char *v[] = {"-P:1: inflow.cut.velocity: given with from", NULL};
    expect("./inletsph --check -P inflow.cut.velocity=1 tests/bad/inflow_from_missing.ini", 1, v);
}

static void test_bad_override_rejected(void **st)
{
    const char *n[] = {"-P:1:", "particles.dx", NULL};
    expect("./inletsph --check -P particles.dx=-1 tests/scenes/hydrostatic_2d.ini", 1, n);
}

static void test_bad_render_camera_and_colour_keys_rejected(void **st)
{
    const char *c[] = {"tests/bad/render_camera.ini:15: render.camera: unknown value 'birdseye'",
                       "allowed: a comma list of side, top, iso, custom", NULL};
    expect("./inletsph --check tests/bad/render_camera.ini", 1, c);
    const char *k[] = {"tests/bad/render_color.ini:15: render.color_by: unknown value 'vorticity'",
                       "allowed: speed, pressure, nut, height, rank", NULL};
    expect("./inletsph --check tests/bad/render_color.ini", 1, k);
    const char *u[] = {"tests/bad/render_up.ini:18: render.up: parallel to the view direction", NULL};
    expect("./inletsph --check tests/bad/render_up.ini", 1, u);
    const char *m[] = {"-P:1: render.colormap: unknown value 'rainbow'", NULL};
    expect("./inletsph --check -P render.colormap=rainbow tests/scenes/hydrostatic_2d.ini", 1, m);
}

static void test_check_prints_counts_and_memory(void **st)
{
    const char *n[] = {"fluid particles 1500", "boundary points", "memory estimate", NULL};
    expect("./inletsph --check tests/scenes/hydrostatic_2d.ini", 0, n);
}

/* --check's physics line, the chart's findings for the options set, and the cost measured
 * over the first steps (advice.c). The tank starts at rest, so its step is the acoustic
 * CFL limit cfl h / (c0 + |v|max) with |v|max below 0.1 % of c0 over the first steps (the
 * force limit 0.25 sqrt(h/g) = 9 ms and the viscous one are far larger): dt = 0.2 x 0.013 m
 * / 24.2611 m/s within 1 %. */
static void test_check_measures_the_cost_and_quotes_the_chart(void **st)
{
    const char *n[] = {"physics: 2-D; cubic spline kernel, h = 1.3 dx; viscosity morris",
                       "artificial viscosity alpha = 0.05", "walls: free slip",
                       "chart: delta-SPH is off", "warning: delta-SPH off and wall.layer_tension on",
                       "chart: CFL 0.2", "particle-steps/s per core",
                       "core-seconds per simulated second at 1500 particles", NULL};
    char out[8192];
    expect("./inletsph --check tests/scenes/hydrostatic_2d.ini", 0, n);
    tu_sh("./inletsph --check tests/scenes/hydrostatic_2d.ini", 0, out, sizeof out);
    const char *d = strstr(out, "): dt = ");
    assert_non_null(d);
    const double dt = atof(d + strlen("): dt = ")), want = 0.2 * 0.013 / 24.2611;
    printf("    measured dt %.6g s, acoustic CFL limit %.6g s\n", dt, want);
    assert_true(fabs(dt / want - 1.0) < 0.01);
    /* the options the chart measured: set, the finding is quoted; at the chart's best, silent */
    const char *h[] = {"chart: h = 1.732 dx", "chart: no-slip walls with the eddy viscosity", NULL};
    expect("./inletsph --check -P particles.h_factor=1.732 -P wall.mode=no_slip -P physics.eddy_viscosity=on "
           "tests/scenes/hydrostatic_2d.ini",
           0, h);
    tu_sh("./inletsph --check -P time.cfl=0.4 -P physics.density_diffusion=on tests/scenes/hydrostatic_2d.ini", 0,
          out, sizeof out);
    assert_null(strstr(out, "chart:"));
    assert_null(strstr(out, "warning:"));
}

/* The stability map's dam break (advice.c): c0 = 4 v (v = sqrt(2 g 0.2 m) = 1.98 m/s) is
 * below the 10 v that held with delta-SPH off and the 5 v that held with it on; CFL 0.9 is
 * beyond the largest mapped (0.8); c0 = 6 v with delta-SPH on and CFL 0.8 are inside. */
static void test_check_warns_outside_the_dam_break_stability_map(void **st)
{
    const char *off[] = {"went unstable in its impact below 10 x with delta-SPH off", "CFL 0.9 is above 0.8",
                         NULL};
    expect("./inletsph --check -P fluid.c0=7.92 -P time.cfl=0.9 tests/scenes/dambreak_2d.ini", 0, off);
    const char *on[] = {"below 5 x with delta-SPH on", NULL};
    expect("./inletsph --check -P fluid.c0=7.92 -P physics.density_diffusion=on "
           "tests/scenes/dambreak_2d.ini",
           0, on);
    char out[8192];
    tu_sh("./inletsph --check -P fluid.c0=11.9 -P physics.density_diffusion=on -P time.cfl=0.8 "
          "tests/scenes/dambreak_2d.ini",
          0, out, sizeof out);
    assert_null(strstr(out, "went unstable in its impact"));
    assert_null(strstr(out, "CFL 0.8 is above"));
}

/* The stability map's thin plates (advice.c): the plate between two pools, 1 dx thick,
 * is warned about with its thickness and axis; at 6 dx (the map's first still plate) and
 * with the deep block moved away from the plate (water on one side only) it is not. */
static void test_check_warns_on_a_thin_plate_between_two_pools(void **st)
{
    const char *n[] = {"warning: box.plate is 1 dx thick across x with water on both sides", "Thin plates",
                       NULL};
    expect("./inletsph --check tests/scenes/plate_levels_2d.ini", 0, n);
    char out[8192];
    tu_sh("./inletsph --check -P box.plate.hi=0.23,0.28 -P fluid.right.lo=0.23,0 "
          "tests/scenes/plate_levels_2d.ini",
          0, out, sizeof out);
    assert_null(strstr(out, "Thin plates"));
    tu_sh("./inletsph --check -P fluid.left.hi=0.1,0.2 tests/scenes/plate_levels_2d.ini", 0, out, sizeof out);
    assert_null(strstr(out, "Thin plates"));
}

/* The stability map's jets (advice.c): with c0 = 20 m/s the jet at 4 m/s (4.51 m/s at the
 * domain's floor, 0.22 m below the face) stopped at its impact and is warned about; at 2 m/s
 * (6.9 x) it ran and is not, nor is 8 m/s with the automatic c0 (80 m/s). */
static void test_check_warns_on_a_jet_too_fast_for_c0(void **st)
{
    const char *n[] = {"warning: inflow.jet's water can reach 4.51 m/s (4 m/s and a 0.22 m fall)",
                       "is 4.4 x that", "Jets and impacts", NULL};
    expect("./inletsph --check -P inflow.jet.velocity=4 -P fluid.c0=20 tests/scenes/jet_impact_2d.ini", 0, n);
    char out[8192];
    tu_sh("./inletsph --check -P inflow.jet.velocity=2 -P fluid.c0=20 tests/scenes/jet_impact_2d.ini", 0, out,
          sizeof out);
    assert_null(strstr(out, "Jets and impacts"));
    tu_sh("./inletsph --check -P inflow.jet.velocity=8 tests/scenes/jet_impact_2d.ini", 0, out, sizeof out);
    assert_null(strstr(out, "Jets and impacts"));
}

/* The stability map's narrow gaps (advice.c): a slot 1 dx wide between the two floor plates
 * is warned about, the scene's own 4 dx is not; in the film scene the repeated bars' copies
 * (2 cm = 2 dx apart) are, and the street and the bar, whose 1-dx gap the frame fills, are
 * not. */
static void test_check_warns_on_a_slot_under_4_dx(void **st)
{
    const char *n[] = {"warning: box.floor_left and box.floor_right leave 1 gap(s) under 4 dx, the narrowest 1 dx "
                       "wide across x",
                       "Narrow gaps", NULL};
    expect("./inletsph --check -P box.floor_left.hi=0.1475,0 -P box.floor_right.lo=0.1525,-0.005 "
           "tests/scenes/gap_slot_2d.ini",
           0, n);
    char out[16384];
    tu_sh("./inletsph --check tests/scenes/gap_slot_2d.ini", 0, out, sizeof out);
    assert_null(strstr(out, "Narrow gaps"));
    const char *f[] = {"box.bar and box.bar leave 1 gap(s) under 4 dx, the narrowest 2 dx wide across x", NULL};
    expect("./inletsph --check tests/scenes/film_edge.ini", 0, f);
    tu_sh("./inletsph --check tests/scenes/film_edge.ini", 0, out, sizeof out);
    assert_null(strstr(out, "box.street and box.bar"));
}

/* The stability map's convex edges (advice_geometry.c): the edge scene's floor turning 30
 * degrees down is warned about with the angle and the vertex; not with wall.layer_tension =
 * off (the map's remedy), nor at 90 degrees (a brink: the nappe separated), nor where the
 * floor turns up towards its water (a concave bend). */
static void test_check_warns_on_a_sloping_convex_edge(void **st)
{
    const char *n[] = {"warning: polygon.floor turns 30 degrees away from its water at vertex 2 (0, 0)",
                       "Convex edges", NULL};
    expect("./inletsph --check tests/scenes/edge_nappe_2d.ini", 0, n);
    char out[16384];
    const char *quiet[] = {"-P wall.layer_tension=off", "-P 'polygon.floor.vertices=-0.22,0;0,0;0,-0.2'",
                           "-P 'polygon.floor.vertices=-0.22,0;0,0;0.3,0.05'"};
    for (int i = 0; i < 3; i++) {
        char cmd[256];
        snprintf(cmd, sizeof cmd, "./inletsph --check %s tests/scenes/edge_nappe_2d.ini", quiet[i]);
        tu_sh(cmd, 0, out, sizeof out);
        assert_null(strstr(out, "Convex edges"));
    }
}

/* The stability map's falling sheets (advice.c): the sheet 10 dx wide at 0.5 m/s thins to
 * 1.5 dx over the 0.52 m fall and is warned about; at 1 m/s (3 dx) it held and is not. */
static void test_check_warns_on_a_sheet_falling_too_thin(void **st)
{
    const char *n[] = {"warning: inflow.top's water, 10 dx wide at 0.5 m/s, thins to 1.5 dx", "Falling sheets",
                       NULL};
    expect("./inletsph --check -P inflow.top.velocity=0.5 tests/scenes/jet_fall_2d.ini", 0, n);
    char out[16384];
    tu_sh("./inletsph --check tests/scenes/jet_fall_2d.ini", 0, out, sizeof out);
    assert_null(strstr(out, "Falling sheets"));
}

static void test_unwritable_output_folder_is_clean_error(void **st)
{
    const char *n[] = {"/proc/inletsph_no", NULL};
    expect("./inletsph -q -o /proc/inletsph_no/x -P time.t_end=0.001 tests/scenes/hydrostatic_2d.ini", 1, n);
}

/* Two ranks split the channel between them and must still give the serial time series
 * byte for byte (every particle is bit-identical and the global sums are reproducible),
 * finish (no collective left hanging) and exit 0. */
static void test_two_ranks_give_the_serial_result(void **st)
{
    char out[8192];
    const char *base = "-q -P time.t_end=0.02 -P output.csv_dt=0.005 tests/scenes/inflow_channel.ini";
    char cmd[512];
    /* fresh folders: a snapshot left by an earlier run must not stand in for this one's */
    snprintf(cmd, sizeof cmd,
             "rm -rf $ISPH_TMP/isph_cli_n1 $ISPH_TMP/isph_cli_n2 && ./inletsph -o $ISPH_TMP/isph_cli_n1 %s",
             base);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(cmd, sizeof cmd,
             "timeout 120 mpirun -n 2 --oversubscribe ./inletsph -o $ISPH_TMP/isph_cli_n2 %s", base);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    assert_int_equal(
        tu_run("cmp $ISPH_TMP/isph_cli_n1/series.csv $ISPH_TMP/isph_cli_n2/series.csv", out, sizeof out), 0);
    /* snapshots are named by step: check the last one the two ranks wrote */
    assert_int_equal(
        tu_run("s=$(ls $ISPH_TMP/isph_cli_n2/snap_*.h5 | tail -1) && test -n \"$s\" && "
               "/usr/bin/python3 scripts/check_snapshot.py $s $ISPH_TMP/isph_cli_n2/snapshots.xmf",
               out, sizeof out),
        0);
}

/* A run stopped at t1 and restarted from its checkpoint ends where the uninterrupted run
 * ends: the series row by row and the inlet summary (if any), the particles by h5diff, bit for bit, or within a relative
 * 1e-9 when rel is set (the 3-D inlet scene: its restart differs in the last bits, a known
 * weakness, README). */
static void restart_matches(const char *scene, double t1, double t2, int rel)
{
    char out[8192], cmd[2048];
    const char *P = "-q -P output.csv_dt=0.005";
    snprintf(
        cmd, sizeof cmd,
        "rm -rf $ISPH_TMP/isph_rA $ISPH_TMP/isph_rC && ./inletsph %s -o $ISPH_TMP/isph_rA -P time.t_end=%g "
        "%s && "
        "./inletsph %s -o $ISPH_TMP/isph_rA --restart $ISPH_TMP/isph_rA/checkpoint.h5 -P time.t_end=%g %s && "
        "./inletsph %s -o $ISPH_TMP/isph_rC -P time.t_end=%g %s",
        P, t1, scene, P, t2, scene, P, t2, scene);
    assert_int_equal(tu_run(cmd, out, sizeof out), 0);
    snprintf(cmd, sizeof cmd,
             "cmp $ISPH_TMP/isph_rA/series.csv $ISPH_TMP/isph_rC/series.csv && "
             "{ test ! -f $ISPH_TMP/isph_rC/inlet_summary.csv || cmp $ISPH_TMP/isph_rA/inlet_summary.csv "
             "$ISPH_TMP/isph_rC/inlet_summary.csv; } && "
             "f=$(cd $ISPH_TMP/isph_rC && ls snap_*.h5 | tail -1) && "
             "h5diff -r %s $ISPH_TMP/isph_rA/$f $ISPH_TMP/isph_rC/$f /particles && h5diff %s "
             "$ISPH_TMP/isph_rA/$f $ISPH_TMP/isph_rC/$f "
             "/particles/pos",
             rel ? "-p 1e-9" : "", rel ? "-p 1e-9" : "");
    int rc = tu_run(cmd, out, sizeof out);
    printf("    %s: restart vs uninterrupted: %s", scene, rc == 0 ? "identical\n" : out);
    assert_int_equal(rc, 0);
}

static void test_restart_continues_bit_for_bit(void **st)
{
    restart_matches("tests/scenes/inflow_channel.ini", 0.01, 0.02, 0);
    restart_matches("tests/scenes/rain_box.ini", 0.01, 0.02, 0);
    /* water goes through the grate's gauges from 0.11 s: a restart's first row must hold
     * the flow since the checkpoint, not all of it since t = 0; and the steady summary's
     * window (t_end / 2 = 0.085 s to 0.17 s) begins before the restart, so its E needs the
     * capture history read back from the series (inlet_summary.csv identical) */
    restart_matches("tests/scenes/inlet_coarse.ini", 0.16, 0.17, 1);
    /* a gutter's inflow slots carry their own fractional particles across the checkpoint */
    restart_matches("tests/scenes/gutter_street.ini", 0.03, 0.05, 0);
}

/* A fine run replaying an interface file (docs/nesting.md) restarts bit for bit: the
 * checkpoint keeps the replay's state (accumulators, slot distances). A checkpoint without
 * that state (its /scene text cut to the scene's lines, by h5py) is refused with a message
 * naming the file and the face, exit 1. */
static void test_restart_of_a_replaying_run_continues_bit_for_bit(void **st)
{
    char out[8192];
    assert_int_equal(tu_run("rm -rf $ISPH_TMP/isph_nest && ./inletsph -q -o $ISPH_TMP/isph_nest -P "
                            "time.t_end=0.8 tests/scenes/nest_coarse_2d.ini",
                            out, sizeof out),
                     0);
    const char *fine =
        "-P inflow.cut.from=$ISPH_TMP/isph_nest/interface_cut.h5 tests/scenes/nest_fine_2d.ini";
    restart_matches(fine, 0.6, 0.7, 0);
    const char *strip = "import sys, h5py, numpy as np\n"
                        "f = h5py.File(sys.argv[1], 'r+')\n"
                        "t = f['scene'][()].split(b'\\0')[0]\n"
                        "assert b'[replay] inflow.cut ' in t\n"
                        "del f['scene']\n"
                        "keep = [l for l in t.splitlines(True) if not l.startswith(b'[replay] ')]\n"
                        "f['scene'] = np.bytes_(b''.join(keep))\n";
    FILE *f = fopen(tu_tmp("strip_replay.py"), "w");
    assert_non_null(f);
    fputs(strip, f);
    fclose(f);
    assert_int_equal(tu_run("cp $ISPH_TMP/isph_rA/checkpoint.h5 $ISPH_TMP/isph_rA/no_replay.h5 && "
                            "/usr/bin/python3 $ISPH_TMP/strip_replay.py $ISPH_TMP/isph_rA/no_replay.h5",
                            out, sizeof out),
                     0);
    const char *n[] = {"no_replay.h5: --restart: inflow.cut replays an interface file",
                       "does not hold the replay's state", NULL};
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "./inletsph -q -o $ISPH_TMP/isph_rA --restart $ISPH_TMP/isph_rA/no_replay.h5 "
             "-P time.t_end=0.8 %s",
             fine);
    expect(cmd, 1, n);
}

/* A run that went on past its last checkpoint (killed, or unstable) and is restarted from
 * that checkpoint: the series must be one trajectory again (equal to the uninterrupted
 * run's, not the dead run's rows followed by the restart's), and the dead run's rows after
 * the checkpoint are kept in series_past_checkpoint_STEP.csv, not lost. */
static void test_restart_moves_rows_past_the_checkpoint_aside(void **st)
{
    char out[8192];
    const char *P = "-q -P output.csv_dt=0.005", *scene = "tests/scenes/rain_box.ini";
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "rm -rf $ISPH_TMP/isph_rK $ISPH_TMP/isph_rU && ./inletsph %s -o $ISPH_TMP/isph_rK -P "
             "time.t_end=0.01 %s && "
             "cp $ISPH_TMP/isph_rK/checkpoint.h5 $ISPH_TMP/isph_rK/ck1.h5 && "
             "./inletsph %s -o $ISPH_TMP/isph_rK --restart $ISPH_TMP/isph_rK/checkpoint.h5 -P "
             "time.t_end=0.02 %s && "
             "./inletsph %s -o $ISPH_TMP/isph_rK --restart $ISPH_TMP/isph_rK/ck1.h5 -P time.t_end=0.02 %s && "
             "./inletsph %s -o $ISPH_TMP/isph_rU -P time.t_end=0.02 %s",
             P, scene, P, scene, P, scene, P, scene);
    const int rc = tu_run(cmd, out, sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "later than the checkpoint"));
    /* the series as if never interrupted; the moved rows are the uninterrupted run's rows
     * after 0.01 s (the dead run was the same trajectory), under the same three header lines */
    assert_int_equal(tu_run("cmp $ISPH_TMP/isph_rK/series.csv $ISPH_TMP/isph_rU/series.csv", out, sizeof out),
                     0);
    assert_int_equal(tu_run("f=$(ls $ISPH_TMP/isph_rK/series_past_checkpoint_*.csv) && "
                            "test $(grep -vc '^#' $f) -gt 2 && "
                            "awk -F, 'FNR<=3 || $1 > 0.01 + 1e-9' $ISPH_TMP/isph_rU/series.csv | cmp - $f",
                            out, sizeof out),
                     0);
}

/* SIGTERM (what SLURM sends before the limit) ends the step, writes a checkpoint that
 * restarts, and exits 0 with a message. */
static void test_sigterm_writes_checkpoint_and_stops(void **st)
{
    char out[8192];
    int rc = tu_run("rm -rf $ISPH_TMP/isph_sig && (./inletsph -q -o $ISPH_TMP/isph_sig "
                    "tests/scenes/rain_box.ini & pid=$!; "
                    "sleep 2; kill -TERM $pid; wait $pid)",
                    out, sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "stopped by signal 15"));
    rc = tu_run("./inletsph -q -o $ISPH_TMP/isph_sig --restart $ISPH_TMP/isph_sig/checkpoint.h5 "
                "tests/scenes/rain_box.ini",
                out, sizeof out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "restarted from"));
}

static void test_restart_from_garbage_is_clean_error(void **st)
{
    char out[8192];
    int rc = tu_run(
        "./inletsph -q -o $ISPH_TMP/isph_bad --restart tests/scenes/rain_box.ini tests/scenes/rain_box.ini",
        out, sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(out, "tests/scenes/rain_box.ini"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_and_version),
        cmocka_unit_test(test_missing_scene_file_names_it),
        cmocka_unit_test(test_no_scene_and_unknown_option_are_usage_errors),
        cmocka_unit_test(test_malformed_scene_names_line),
        cmocka_unit_test(test_fluid_outside_domain_names_key),
        cmocka_unit_test(test_zero_and_negative_spacing_rejected),
        cmocka_unit_test(test_wrong_unit_rejected),
        cmocka_unit_test(test_unknown_key_rejected),
        cmocka_unit_test(test_bad_sink_level_names_key),
        cmocka_unit_test(test_bad_override_rejected),
        cmocka_unit_test(test_bad_render_camera_and_colour_keys_rejected),
        cmocka_unit_test(test_bad_inflow_from_file_names_key),
        cmocka_unit_test(test_check_prints_counts_and_memory),
        cmocka_unit_test(test_check_measures_the_cost_and_quotes_the_chart),
        cmocka_unit_test(test_check_warns_outside_the_dam_break_stability_map),
        cmocka_unit_test(test_check_warns_on_a_thin_plate_between_two_pools),
        cmocka_unit_test(test_check_warns_on_a_jet_too_fast_for_c0),
        cmocka_unit_test(test_check_warns_on_a_slot_under_4_dx),
        cmocka_unit_test(test_check_warns_on_a_sloping_convex_edge),
        cmocka_unit_test(test_check_warns_on_a_sheet_falling_too_thin),
        cmocka_unit_test(test_unwritable_output_folder_is_clean_error),
        cmocka_unit_test(test_two_ranks_give_the_serial_result),
        cmocka_unit_test(test_restart_continues_bit_for_bit),
        cmocka_unit_test(test_restart_of_a_replaying_run_continues_bit_for_bit),
        cmocka_unit_test(test_restart_moves_rows_past_the_checkpoint_aside),
        cmocka_unit_test(test_sigterm_writes_checkpoint_and_stops),
        cmocka_unit_test(test_restart_from_garbage_is_clean_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
