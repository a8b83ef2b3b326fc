/* Restarts and stops, through the ./inletsph binary of the repository root: a run stopped
 * and restarted ends where the uninterrupted run ends (series.csv byte for byte, particles
 * bit for bit) at decimal output intervals and after a checkpoint between two rows; a
 * checkpoint of another scene, an old checkpoint, a t_end before the checkpoint and output
 * intervals too short to reach t_end are refused with exit 1 and the key named; under
 * mpirun, SIGUSR1 to mpirun, SIGTERM to the ranks and SIGTERM to a job script that forwards
 * SIGUSR1 stop with a checkpoint and exit 0. */

#include "testutil.h"

/* The scene: the 2-D channel with its gauge moved near the inflow face, so that water crosses
 * it from about 0.03 s on, between any two rows. */
#define SCENE "-P gauge.mid.position=0.04 tests/scenes/inflow_channel.ini"

/* Like tu_sh, then every needle must be in the output. */
static void expect(const char *cmd, int want, const char *const *needles)
{
    char out[8192];
    tu_sh(cmd, want, out, sizeof out);
    printf("    $ %s -> %d\n      %s", cmd, want, out);
    for (; *needles; needles++)
        if (!strstr(out, *needles)) fail_msg("'%s' not in the output", *needles);
}

/* Write text to the file name in the scratch folder. */
static void write_tmp(const char *name, const char *text)
{
    FILE *f = fopen(tu_tmp(name), "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* A helper script in the scratch folder (h5py): "same A B" compares the particles of two
 * HDF5 files matched by id (the row order follows the rank map), exit 0 if every field is
 * bit-identical; "time F" prints a file's time attribute exactly; "old F" turns a checkpoint
 * into one of format 1 (no stored scene). */
static void write_h5_helper(void)
{
    static const char *py = "import sys, h5py, numpy as np\n"
                            "c = sys.argv[1]\n"
                            "if c == 'time':\n"
                            "    print(repr(float(h5py.File(sys.argv[2], 'r').attrs['time'])))\n"
                            "elif c == 'old':\n"
                            "    f = h5py.File(sys.argv[2], 'r+')\n"
                            "    f.attrs['format_version'] = np.int64(1)\n"
                            "    if 'scene' in f: del f['scene']\n"
                            "    for k in [k for k in f.attrs if k.startswith('row_')]: del f.attrs[k]\n"
                            "else:\n"
                            "    a, b = (h5py.File(p, 'r')['particles'] for p in sys.argv[2:4])\n"
                            "    oa, ob = np.argsort(a['id'][()]), np.argsort(b['id'][()])\n"
                            "    bad = [k for k in a if a[k].shape != b[k].shape or\n"
                            "           not np.array_equal(a[k][()][oa], b[k][()][ob])]\n"
                            "    print('differ: ' + ' '.join(bad) if bad else 'identical')\n"
                            "    sys.exit(1 if bad else 0)\n";
    write_tmp("isph_h5.py", py);
}

/* The run in folder A (stopped, then restarted to t_end) against the uninterrupted run in
 * folder C: series.csv byte for byte, the last snapshot and the checkpoint bit for bit. */
static void same_as_uninterrupted(const char *A, const char *C)
{
    char cmd[1024], out[8192];
    snprintf(cmd, sizeof cmd, "cmp $ISPH_TMP/%s/series.csv $ISPH_TMP/%s/series.csv", A, C);
    const int rc = tu_run(cmd, out, sizeof out);
    if (rc != 0) {
        snprintf(cmd, sizeof cmd,
                 "diff $ISPH_TMP/%s/series.csv $ISPH_TMP/%s/series.csv | cut -c1-160 | head -8", A, C);
        tu_run(cmd, out, sizeof out);
        printf("    series.csv of the restarted run (<) and the uninterrupted run (>):\n%s", out);
        fail_msg("%s/series.csv differs from %s/series.csv", A, C);
    }
    snprintf(cmd, sizeof cmd,
             "f=$(cd $ISPH_TMP/%s && ls snap_*.h5 | tail -1) && /usr/bin/python3 $ISPH_TMP/isph_h5.py same "
             "$ISPH_TMP/%s/$f $ISPH_TMP/%s/$f && /usr/bin/python3 $ISPH_TMP/isph_h5.py same "
             "$ISPH_TMP/%s/checkpoint.h5 $ISPH_TMP/%s/checkpoint.h5",
             C, A, C, A, C);
    tu_sh(cmd, 0, NULL, 0);
    printf("    %s (restarted) and %s (uninterrupted): series, last snapshot and checkpoint identical\n", A,
           C);
}

/* Output times are k x interval wherever they are computed: a run to t1 restarted to t2
 * lands where one run to t2 lands, at intervals that are not exact in binary (0.05 summed
 * three times is 0.15000000000000002, the time 0.15 of the scene file is 0.15). */
static void restart_at(double csv, double snap, double ckpt, double t1, double t2)
{
    char cmd[1400], P[160];
    snprintf(P, sizeof P, "-q -P output.csv_dt=%g -P output.snapshot_dt=%g -P output.checkpoint_dt=%g", csv,
             snap, ckpt);
    snprintf(cmd, sizeof cmd,
             "rm -rf $ISPH_TMP/dA $ISPH_TMP/dC && ./inletsph %s -o $ISPH_TMP/dA -P time.t_end=%g %s && "
             "./inletsph %s -o $ISPH_TMP/dA --restart $ISPH_TMP/dA/checkpoint.h5 -P time.t_end=%g %s && "
             "./inletsph %s -o $ISPH_TMP/dC -P time.t_end=%g %s",
             P, t1, SCENE, P, t2, SCENE, P, t2, SCENE);
    tu_sh(cmd, 0, NULL, 0);
    printf("    intervals %g / %g / %g s, stopped at %g s, restarted to %g s\n", csv, snap, ckpt, t1, t2);
    same_as_uninterrupted("dA", "dC");
}

static void test_restart_at_decimal_intervals_is_bit_identical(void **st)
{
    write_h5_helper();
    restart_at(0.01, 0.05, 0.01, 0.1, 0.13);
    restart_at(0.05, 0.1, 0.05, 0.15, 0.2);
    restart_at(0.1, 0.1, 0.1, 0.3, 0.35);
}

/* A checkpoint between two rows (every 63/4096 s, rows every 1/64 s: none coincide before
 * 0.98 s; both exact in binary, so only the rows are tested here): the run is killed after
 * water crossed the gauge, and its restart's first row must hold the flow since the last
 * row of the series, over the time since that row, as the uninterrupted run's does. */
static void test_first_row_after_restart_has_the_flow_since_the_last_row(void **st)
{
    write_h5_helper();
    char cmd[1024], out[8192];
    const char *P = "-q -P output.csv_dt=0.015625 -P output.checkpoint_dt=0.015380859375";
    snprintf(
        cmd, sizeof cmd,
        "rm -rf $ISPH_TMP/gA $ISPH_TMP/gC && (./inletsph %s -o $ISPH_TMP/gA -P time.t_end=0.98 %s & p=$!; "
        "for i in $(seq 1500); do awk -F, '!/^#/ && $1 + 0 >= 0.1 {f = 1} END {exit !f}' "
        "$ISPH_TMP/gA/series.csv "
        "2>/dev/null && break; sleep 0.02; done; kill -KILL $p; wait $p; exit 0)",
        P, SCENE);
    tu_sh(cmd, 0, NULL, 0);
    tu_sh("/usr/bin/python3 $ISPH_TMP/isph_h5.py time $ISPH_TMP/gA/checkpoint.h5", 0, out, sizeof out);
    const double tc = atof(out), t2 = tc + 0.05;
    printf("    killed after t = 0.1 s; its last checkpoint at t = %.17g s, restarted to %.17g s\n", tc, t2);
    assert_true(tc > 0.05 && tc < 0.9);
    snprintf(cmd, sizeof cmd,
             "./inletsph %s -o $ISPH_TMP/gA --restart $ISPH_TMP/gA/checkpoint.h5 -P time.t_end=%.17g %s && "
             "./inletsph %s -o $ISPH_TMP/gC -P time.t_end=%.17g %s",
             P, t2, SCENE, P, t2, SCENE);
    tu_sh(cmd, 0, NULL, 0);
    /* water crossed the gauge between the last row and the checkpoint */
    snprintf(cmd, sizeof cmd,
             "awk -F, '/^time/ {for (i = 1; i <= NF; i++) if ($i == \"V_mid\") c = i; next} !/^#/ && $1 + 0 "
             "<= %.17g "
             "{v = $c} !/^#/ && $1 + 0 > %.17g && !d {d = 1; exit !($c != v)}' $ISPH_TMP/gC/series.csv",
             tc, tc);
    tu_sh(cmd, 0, NULL, 0);
    same_as_uninterrupted("gA", "gC");
}

/* A checkpoint continues only the scene it was written for: another scene, another dx and
 * an inflow scene's checkpoint given to the dam break are refused naming the keys; a t_end
 * at or before the checkpoint is refused naming time.t_end; t_end and the output and render
 * keys may change. */
static void test_checkpoint_of_another_scene_is_refused(void **st)
{
    tu_sh("rm -rf $ISPH_TMP/sA $ISPH_TMP/sB && ./inletsph -q -o $ISPH_TMP/sA -P time.t_end=0.001 "
          "tests/scenes/dambreak_2d.ini && ./inletsph -q -o $ISPH_TMP/sB -P time.t_end=0.001 "
          "tests/scenes/inflow_channel.ini",
          0, NULL, 0);
    const char *tank[] = {"checkpoint.h5: written for another scene:",
                          "particles.dx 0.004 m (checkpoint) vs 0.01 m (scene)", NULL};
    expect("./inletsph -q -o $ISPH_TMP/sX --restart $ISPH_TMP/sA/checkpoint.h5 -P time.t_end=0.01 "
           "tests/scenes/hydrostatic_2d.ini",
           1, tank);
    const char *dx[] = {"written for another scene: particles.dx 0.004 m (checkpoint) vs 0.008 m (scene)",
                        NULL};
    expect("./inletsph -q -o $ISPH_TMP/sA --restart $ISPH_TMP/sA/checkpoint.h5 -P time.t_end=0.01 "
           "-P particles.dx=0.008 tests/scenes/dambreak_2d.ini",
           1, dx);
    const char *inflow[] = {"written for another scene:", "inflow.street", NULL};
    expect("./inletsph -q -o $ISPH_TMP/sX --restart $ISPH_TMP/sB/checkpoint.h5 -P time.t_end=0.01 "
           "tests/scenes/dambreak_2d.ini",
           1, inflow);
    const char *tend[] = {"time.t_end", "0.0005", "not after the checkpoint's time", NULL};
    expect("./inletsph -q -o $ISPH_TMP/sA --restart $ISPH_TMP/sA/checkpoint.h5 -P time.t_end=0.0005 "
           "tests/scenes/dambreak_2d.ini",
           1, tend);
    const char *tsame[] = {"time.t_end", NULL};
    expect("./inletsph -q -o $ISPH_TMP/sA --restart $ISPH_TMP/sA/checkpoint.h5 -P time.t_end=0.001 "
           "tests/scenes/dambreak_2d.ini",
           1, tsame);
    const char *ok[] = {"restarted from", NULL};
    expect("./inletsph -q -o $ISPH_TMP/sA --restart $ISPH_TMP/sA/checkpoint.h5 -P time.t_end=0.0015 "
           "-P output.csv_dt=0.0005 -P output.snapshot_dt=0 -P render.width=320 tests/scenes/dambreak_2d.ini",
           0, ok);
}

/* A checkpoint of the format before the stored scene cannot be checked: refused, saying why. */
static void test_old_checkpoint_is_refused_clearly(void **st)
{
    write_h5_helper();
    tu_sh("rm -rf $ISPH_TMP/oA && ./inletsph -q -o $ISPH_TMP/oA -P time.t_end=0.001 "
          "tests/scenes/dambreak_2d.ini && "
          "/usr/bin/python3 $ISPH_TMP/isph_h5.py old $ISPH_TMP/oA/checkpoint.h5",
          0, NULL, 0);
    const char *n[] = {"checkpoint.h5: checkpoint format_version 1", "does not store the scene", NULL};
    expect("./inletsph -q -o $ISPH_TMP/oA --restart $ISPH_TMP/oA/checkpoint.h5 -P time.t_end=0.002 "
           "tests/scenes/dambreak_2d.ini",
           1, n);
}

/* An output interval shorter than the shortest step, or one that makes more outputs than a
 * run can write, is bad input (it ran for ever), with or without --restart. */
static void test_output_interval_too_short_is_refused(void **st)
{
    tu_sh("rm -rf $ISPH_TMP/iA && ./inletsph -q -o $ISPH_TMP/iA -P time.t_end=0.001 "
          "tests/scenes/dambreak_2d.ini",
          0, NULL, 0);
    const char *csv[] = {"output.csv_dt", "1e-17", "time.dt_min", NULL};
    expect("timeout 20 ./inletsph -q -o $ISPH_TMP/iA -P time.t_end=0.01 -P output.csv_dt=1e-17 "
           "tests/scenes/dambreak_2d.ini",
           1, csv);
    expect("timeout 20 ./inletsph -q -o $ISPH_TMP/iA --restart $ISPH_TMP/iA/checkpoint.h5 -P time.t_end=0.01 "
           "-P output.csv_dt=1e-17 tests/scenes/dambreak_2d.ini",
           1, csv);
    const char *snap[] = {"output.snapshot_dt", NULL}, *ck[] = {"output.checkpoint_dt", NULL},
               *fr[] = {"render.dt", NULL};
    expect(
        "timeout 20 ./inletsph -q -o $ISPH_TMP/iA -P output.snapshot_dt=1e-12 tests/scenes/dambreak_2d.ini",
        1, snap);
    expect(
        "timeout 20 ./inletsph -q -o $ISPH_TMP/iA -P output.checkpoint_dt=1e-12 tests/scenes/dambreak_2d.ini",
        1, ck);
    expect("timeout 20 ./inletsph -q -o $ISPH_TMP/iA -P render.dt=1e-12 tests/scenes/dambreak_2d.ini", 1, fr);
    const char *many[] = {"output.csv_dt", "rows", "time.t_end", NULL};
    expect("timeout 20 ./inletsph -q -o $ISPH_TMP/iA -P time.t_end=1000 -P output.csv_dt=1e-6 "
           "tests/scenes/dambreak_2d.ini",
           1, many);
}

/* A helper script in the scratch folder: "stop.sh DIR MODE ARGS..." starts
 * mpirun -n 2 ./inletsph ARGS -o $ISPH_TMP/DIR, waits until its series reaches 0.1 s, stops it
 * by MODE and returns the job's exit status. usr1: SIGUSR1 to mpirun; ranks: SIGTERM to the
 * ranks (mpirun's children on this host); script: SIGTERM to a job script that starts mpirun
 * and turns SIGTERM into SIGUSR1 for it (the lines of docs/running.md). */
static void write_stop_helper(void)
{
    static const char *sh_text =
        "d=$ISPH_TMP/$1; mode=$2; shift 2; rm -rf \"$d\"\n"
        "if [ $mode = script ]; then\n"
        "  bash -c 'mpirun -n 2 --oversubscribe ./inletsph \"$@\" &\n"
        "m=$!\n"
        "trap \"kill -USR1 $m\" TERM\n"
        "while kill -0 $m 2>/dev/null; do wait $m; s=$?; done\n"
        "exit $s' job \"$@\" -o \"$d\" &\n"
        "else\n"
        "  mpirun -n 2 --oversubscribe ./inletsph \"$@\" -o \"$d\" &\n"
        "fi\n"
        "J=$!\n"
        "for i in $(seq 1200); do\n"
        "  awk -F, '!/^#/ && $1 + 0 >= 0.1 {f = 1} END {exit !f}' \"$d/series.csv\" 2>/dev/null && break\n"
        "  sleep 0.05\n"
        "done\n"
        "case $mode in\n"
        "  usr1) kill -USR1 $J ;;\n"
        "  ranks) kill -TERM $(pgrep -P $J) ;;\n"
        "  script) kill -TERM $J ;;\n"
        "esac\n"
        "wait $J\n";
    write_tmp("stop.sh", sh_text);
}

/* Stop a 2-rank run by MODE (stop.sh), check the message, the checkpoint and exit 0,
 * restart it to t_end on 2 ranks and compare with the uninterrupted run in sC. */
static void stop_and_restart(const char *dir, const char *mode, const char *sig)
{
    char cmd[1024], out[8192];
    const char *P = "-q -P output.csv_dt=0.01 -P time.t_end=0.35";
    snprintf(cmd, sizeof cmd, "timeout 120 bash $ISPH_TMP/stop.sh %s %s %s %s", dir, mode, P, SCENE);
    const int rc = tu_run(cmd, out, sizeof out);
    printf("    stop.sh %s: exit %d\n%s", mode, rc, out);
    assert_int_equal(rc, 0);
    char want[64];
    snprintf(want, sizeof want, "stopped by signal %s at step", sig);
    if (!strstr(out, want)) fail_msg("'%s' not in the output", want);
    if (!strstr(out, "(continue with --restart")) fail_msg("no restart hint in the output");
    if (strstr(out, "inletsph: done")) fail_msg("the run reached t_end before the signal");
    snprintf(cmd, sizeof cmd,
             "test -s $ISPH_TMP/%s/checkpoint.h5 && timeout 120 mpirun -n 2 --oversubscribe "
             "./inletsph %s -o $ISPH_TMP/%s --restart $ISPH_TMP/%s/checkpoint.h5 %s",
             dir, P, dir, dir, SCENE);
    tu_sh(cmd, 0, out, sizeof out);
    same_as_uninterrupted(dir, "sC");
}

static void test_signals_under_mpirun_stop_with_a_checkpoint(void **st)
{
    write_h5_helper();
    write_stop_helper();
    tu_sh("rm -rf $ISPH_TMP/sC && ./inletsph -q -P output.csv_dt=0.01 -P time.t_end=0.35 -o "
          "$ISPH_TMP/sC " SCENE,
          0, NULL, 0);
    stop_and_restart("u1", "usr1", "10");   /* Open MPI forwards SIGUSR1 to every rank */
    stop_and_restart("t1", "ranks", "15");  /* SIGTERM straight to the ranks */
    stop_and_restart("w1", "script", "10"); /* SIGTERM to the job script */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_restart_at_decimal_intervals_is_bit_identical),
        cmocka_unit_test(test_first_row_after_restart_has_the_flow_since_the_last_row),
        cmocka_unit_test(test_checkpoint_of_another_scene_is_refused),
        cmocka_unit_test(test_old_checkpoint_is_refused_clearly),
        cmocka_unit_test(test_output_interval_too_short_is_refused),
        cmocka_unit_test(test_signals_under_mpirun_stop_with_a_checkpoint),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
