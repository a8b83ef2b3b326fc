/* Frames end to end through ./inletsph: a short dam break writes PNG frames at render.dt;
 * the same frames from 1 and 2 ranks (decoded pixels compared byte for byte); --render from
 * a saved snapshot reproduces the frame drawn during the run at that time, also on 2 ranks,
 * which split the snapshot's particles between them; make_movie.sh
 * turns the frames into an H.264 MP4 with one video frame per PNG (ffprobe counts them);
 * the Figure 5 script draws a vector plot from a snapshot; a run without [render] writes no
 * frames and prints no render cost. */

#include "render.h"
#include "testutil.h"

static struct err_msg E;

/* 0.03 s of the 2-D dam break, frames every 0.01 s (4 frames: t = 0, 0.01, 0.02, 0.03) */
#define ARGS                                                                                  \
    "-q -P time.t_end=0.03 -P output.snapshot_dt=0.01 -P render.dt=0.01 -P render.width=320 " \
    "-P render.height=180 tests/scenes/dambreak_2d.ini"

/* Decoded pixels of two PNG files: number of differing bytes (-1 if sizes differ). */
static long png_diff(const char *a, const char *b)
{
    int wa, ha, wb, hb;
    unsigned char *pa = NULL, *pb = NULL;
    if (render_png_read(a, &wa, &ha, &pa, &E) != ISPH_OK) fail_msg("%s", E.text);
    if (render_png_read(b, &wb, &hb, &pb, &E) != ISPH_OK) fail_msg("%s", E.text);
    long d = 0;
    if (wa != wb || ha != hb)
        d = -1;
    else
        for (long i = 0; i < 3L * wa * ha; i++) d += pa[i] != pb[i];
    free(pa);
    free(pb);
    return d;
}

static void test_run_writes_frames_identical_on_one_and_two_ranks(void **st)
{
    char out[8192];
    int rc = tu_run("rm -rf $ISPH_TMP/isph_fr1 $ISPH_TMP/isph_fr2 && ./inletsph -o $ISPH_TMP/isph_fr1 " ARGS,
                    out, sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "inletsph: render: 4 image(s)"));
    assert_non_null(strstr(out, "ms per image"));
    rc = tu_run("timeout 120 mpirun -n 2 --oversubscribe ./inletsph -o $ISPH_TMP/isph_fr2 " ARGS, out,
                sizeof out);
    assert_int_equal(rc, 0);
    for (int k = 0; k < 4; k++) {
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/isph_fr1/frames/side_%06d.png", tu_tmpdir(), k);
        snprintf(b, sizeof b, "%s/isph_fr2/frames/side_%06d.png", tu_tmpdir(), k);
        long d = png_diff(a, b);
        printf("    frame %d: 1 rank vs 2 ranks: %ld bytes differ\n", k, d);
        assert_int_equal(d, 0);
    }
    /* consecutive frames differ: the water moved (the frames are not a still image) */
    assert_true(
        png_diff(tu_tmp("isph_fr1/frames/side_000000.png"), tu_tmp("isph_fr1/frames/side_000003.png")) > 100);
    assert_int_equal(tu_run("test ! -e $ISPH_TMP/isph_fr1/frames/side_000004.png", out, sizeof out), 0);
}

static void test_render_from_snapshot_matches_the_run_frame(void **st)
{
    char out[8192];
    /* the second snapshot is the state at t = 0.01 s, where frame 1 was drawn */
    int rc = tu_run("rm -rf $ISPH_TMP/isph_frR && s=$(ls $ISPH_TMP/isph_fr1/snap_*.h5 | sed -n 2p) && "
                    "./inletsph --render $s -o $ISPH_TMP/isph_frR -P render.width=320 -P render.height=180 "
                    "tests/scenes/dambreak_2d.ini",
                    out, sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 0);
    long d = png_diff(tu_tmp("isph_frR/side_000000.png"), tu_tmp("isph_fr1/frames/side_000001.png"));
    printf("    --render vs in-run frame at t = 0.01 s: %ld bytes differ\n", d);
    assert_int_equal(d, 0);
    /* on 2 ranks each reads half the snapshot: a real split of the particles, same pixels */
    rc = tu_run("rm -rf $ISPH_TMP/isph_frR2 && s=$(ls $ISPH_TMP/isph_fr1/snap_*.h5 | sed -n 2p) && timeout "
                "120 mpirun -n 2 "
                "--oversubscribe ./inletsph --render $s -o $ISPH_TMP/isph_frR2 -P render.width=320 -P "
                "render.height=180 "
                "tests/scenes/dambreak_2d.ini",
                out, sizeof out);
    assert_int_equal(rc, 0);
    d = png_diff(tu_tmp("isph_frR2/side_000000.png"), tu_tmp("isph_frR/side_000000.png"));
    printf("    --render on 2 ranks (snapshot split between them) vs 1 rank: %ld bytes differ\n", d);
    assert_int_equal(d, 0);
    rc = tu_run(
        "./inletsph --render $ISPH_TMP/isph_no_such.h5 -o $ISPH_TMP/isph_frR tests/scenes/dambreak_2d.ini",
        out, sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(out, "isph_no_such.h5"));
}

static void test_make_movie_encodes_every_frame(void **st)
{
    char out[8192];
    int rc = tu_run("rm -f $ISPH_TMP/isph_fr1/side.mp4 && scripts/make_movie.sh $ISPH_TMP/isph_fr1 10", out,
                    sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 0);
    rc = tu_run(
        "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
        "stream=codec_name,pix_fmt,width,height,nb_read_frames -of csv=p=0 $ISPH_TMP/isph_fr1/side.mp4",
        out, sizeof out);
    printf("    ffprobe: %s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "h264,320,180,yuv420p,4"));
    rc = tu_run("scripts/make_movie.sh $ISPH_TMP/isph_no_frames_here", out, sizeof out);
    assert_int_not_equal(rc, 0);
}

/* The Figure 5 script draws arrows from a snapshot: a PNG with more than background in it. */
static void test_fig5_script_draws_vectors(void **st)
{
    char out[8192];
    int rc = tu_run(
        "s=$(ls $ISPH_TMP/isph_fr1/snap_*.h5 | tail -1) && /usr/bin/python3 scripts/fig5_vectors.py $s "
        "-o $ISPH_TMP/isph_fr1/fig5.png",
        out, sizeof out);
    printf("    %s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "1250 arrows"));
    int w, h;
    unsigned char *p = NULL;
    if (render_png_read(tu_tmp("isph_fr1/fig5.png"), &w, &h, &p, &E) != ISPH_OK) fail_msg("%s", E.text);
    long dark = 0; /* arrows, axes and text on the white figure */
    for (long i = 0; i < (long)w * h; i++) dark += p[3 * i] < 128;
    free(p);
    printf("    fig5.png %d x %d px, %ld dark pixels\n", w, h, dark);
    assert_true(dark > 1000);
    rc = tu_run("/usr/bin/python3 scripts/fig5_vectors.py $ISPH_TMP/isph_no_such.h5", out, sizeof out);
    assert_int_equal(rc, 1);
}

static void test_no_render_section_no_frames(void **st)
{
    char out[8192];
    int rc = tu_run("rm -rf $ISPH_TMP/isph_fr0 && ./inletsph -q -o $ISPH_TMP/isph_fr0 -P time.t_end=0.01 "
                    "tests/scenes/dambreak_2d.ini",
                    out, sizeof out);
    assert_int_equal(rc, 0);
    assert_null(strstr(out, "render:"));
    assert_int_equal(tu_run("test ! -e $ISPH_TMP/isph_fr0/frames", out, sizeof out), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_run_writes_frames_identical_on_one_and_two_ranks),
        cmocka_unit_test(test_render_from_snapshot_matches_the_run_frame),
        cmocka_unit_test(test_make_movie_encodes_every_frame),
        cmocka_unit_test(test_fig5_script_draws_vectors),
        cmocka_unit_test(test_no_render_section_no_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
