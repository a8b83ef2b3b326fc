#ifndef ISPH_TESTSCENE_H
#define ISPH_TESTSCENE_H
/* Scene fixtures of the unit tests that load scene text (test_scene.c, test_probe.c): a
 * minimal valid 2-D scene, and checks of a load's status against the struct err_msg E
 * that the including file defines. */
#include <string.h>

#include "scene.h"
#include "testutil.h"

/* A minimal valid 2-D scene, 12 lines; text appended to it starts on line 13. */
#define BASE2D        \
    "[scene]\n"       \
    "dim = 2\n"       \
    "[domain]\n"      \
    "lo = 0, 0\n"     \
    "hi = 1, 0.5\n"   \
    "[particles]\n"   \
    "dx = 0.01\n"     \
    "[time]\n"        \
    "t_end = 1\n"     \
    "[fluid.water]\n" \
    "lo = 0, 0\n"     \
    "hi = 0.5, 0.2\n"

/* Expect rejection with every fragment in the message. */
#define expect_err(rc, ...)                                                                           \
    do {                                                                                              \
        const char *frags_[] = {__VA_ARGS__};                                                         \
        assert_int_equal((rc), ISPH_ERR);                                                             \
        for (size_t i_ = 0; i_ < sizeof frags_ / sizeof frags_[0]; i_++)                              \
            if (!strstr(E.text, frags_[i_])) fail_msg("message '%s' lacks '%s'", E.text, frags_[i_]); \
    } while (0)

#define expect_ok(rc)                                                  \
    do {                                                               \
        if ((rc) != ISPH_OK) fail_msg("unexpected error: %s", E.text); \
    } while (0)

#endif
