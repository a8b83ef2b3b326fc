/* Hostile input: astronomical values, scenes too large for the machine, NUL bytes and
 * files that are not files. Each is refused with exit 1, the file, line and key in the
 * message, within seconds (no invariant broken, no out-of-memory, no hang). Runs the
 * ./inletsph binary of the repository root with the scenes of tests/bad/. */

#include <time.h>

#include "testutil.h"

#define HOSTILE_SECONDS 15.0 /* a refusal takes well under a second; the machine may be busy */

/* Run `args` (after ./inletsph --check, under a 60 s timeout): exit 1, every needle in the
 * output, within HOSTILE_SECONDS. */
static void refused(const char *args, const char *const *needles)
{
    char cmd[1200], out[8192];
    snprintf(cmd, sizeof cmd, "timeout 60 ./inletsph --check -o \"$ISPH_TMP/out\" %s", args);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    const int rc = tu_run(cmd, out, sizeof out);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    const double s = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    printf("    $ %s -> %d in %.2f s\n    %s", cmd, rc, s, out);
    assert_int_equal(rc, 1);
    for (; *needles; needles++)
        if (!strstr(out, *needles)) fail_msg("'%s' not in the output", *needles);
    if (s > HOSTILE_SECONDS) fail_msg("took %.1f s (allowed: %.0f s)", s, HOSTILE_SECONDS);
}

#define REFUSED(args, ...) refused(args, (const char *const[]){__VA_ARGS__, NULL})

static void test_astronomical_coordinates_refused_by_range(void **st)
{
    REFUSED("tests/bad/domain_huge.ini", "tests/bad/domain_huge.ini:5: domain.lo: must be >= -1e+06",
            "allowed: -1e+06 to 1e+06 m");
    REFUSED("-P domain.lo=0,-1e308 tests/scenes/dambreak_2d.ini", "-P:1: domain.lo: must be >= -1e+06");
    REFUSED("tests/bad/street_far.ini", "tests/bad/street_far.ini:11: street.main.hi: must be <= 1e+06");
    REFUSED("tests/bad/polygon_far.ini",
            "tests/bad/polygon_far.ini:9: polygon.floor.vertices: reaches x = 1e+06 m",
            "allowed: x from -5 to 5.5 m");
}

static void test_objects_far_beyond_the_domain_refused(void **st)
{
    REFUSED("tests/bad/street_beyond.ini",
            "tests/bad/street_beyond.ini:10: street.main.hi: reaches x = 100000 m",
            "too far above the domain");
    REFUSED("tests/bad/repeat_far.ini",
            "tests/bad/repeat_far.ini:10: box.bar.repeat: the last copy reaches x = 50.2");
    REFUSED("-P box.tank.repeat=2 tests/scenes/dambreak_2d.ini", "box.tank.step: copies 0 m apart");
}

static void test_repeat_bounded(void **st)
{
    REFUSED("tests/bad/repeat_huge.ini", "tests/bad/repeat_huge.ini:14: box.tank.repeat: must be <= 10000");
    REFUSED("-P box.tank.repeat=1000000000 tests/scenes/dambreak_2d.ini",
            "-P:1: box.tank.repeat: must be <= 10000");
}

static void test_tiny_lengths_that_size_grids_refused(void **st)
{
    REFUSED("tests/bad/mixing_tiny.ini", "tests/bad/mixing_tiny.ini:12: physics.mixing_length_max: 1e-300 m",
            "allowed: with eddy_model = mixing_length, dx = 0.004 m to the domain's largest extent 0.6 m");
    REFUSED("-P particles.dx=1e-9 tests/scenes/dambreak_2d.ini", "-P:1: particles.dx: must be >= 1e-06 m");
    REFUSED("-P wall.bp_spacing=1e-9 tests/scenes/dambreak_2d.ini", "-P:1: wall.bp_spacing: 1e-09 m");
    REFUSED("-P wall.sample_height=1e300 tests/scenes/dambreak_2d.ini",
            "-P:1: wall.sample_height: must be <= 1000");
}

static void test_scene_over_memory_refused_before_allocating(void **st)
{
    REFUSED("-P particles.dx=1e-5 tests/scenes/dambreak_2d.ini",
            "-P:1: particles.dx: "
            "the scene needs about",
            "more than", "this node's physical memory");
    REFUSED("-P particles.dx=0.001 runs/street.ini", "-P:1: particles.dx: the scene needs about");
    REFUSED("tests/bad/rain_flood.ini",
            "tests/bad/rain_flood.ini:17: rain.storm.intensity: must be <= 1e+06");
    REFUSED("--max-memory 1G tests/bad/rain_long.ini",
            "tests/bad/rain_long.ini:18: rain.storm.intensity: the scene "
            "needs about",
            "(--max-memory)");
    REFUSED("--max-memory 1k tests/scenes/dambreak_2d.ini",
            "tests/scenes/dambreak_2d.ini:10: particles.dx: the scene "
            "needs about");
}

static void test_max_memory_option(void **st)
{
    REFUSED("--max-memory lots tests/scenes/dambreak_2d.ini", "--max-memory 'lots': not a size");
    char out[8192];
    assert_int_equal(
        tu_run("./inletsph --check --max-memory 8G tests/scenes/dambreak_2d.ini", out, sizeof out), 0);
    if (!strstr(out, "estimate before building") || !strstr(out, "limit 8.0 GiB (--max-memory)"))
        fail_msg("no estimate before building: %s", out);
}

static void test_nul_byte_and_non_files_refused(void **st)
{
    REFUSED("tests/bad/nul_byte.ini", "tests/bad/nul_byte.ini:11: a NUL byte");
    REFUSED("/dev/zero", "/dev/zero: not a regular file");
    REFUSED("tests/bad", "tests/bad: not a regular file");
}

static void test_missing_section_and_key_named(void **st)
{
    REFUSED("tests/bad/no_particles.ini", "tests/bad/no_particles.ini: particles.dx: missing required key: "
                                          "the scene has no [particles] section");
    REFUSED("tests/bad/fluid_no_hi.ini",
            "tests/bad/fluid_no_hi.ini:9: fluid.column.hi: missing required key");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_astronomical_coordinates_refused_by_range),
        cmocka_unit_test(test_objects_far_beyond_the_domain_refused),
        cmocka_unit_test(test_repeat_bounded),
        cmocka_unit_test(test_tiny_lengths_that_size_grids_refused),
        cmocka_unit_test(test_scene_over_memory_refused_before_allocating),
        cmocka_unit_test(test_max_memory_option),
        cmocka_unit_test(test_nul_byte_and_non_files_refused),
        cmocka_unit_test(test_missing_section_and_key_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
