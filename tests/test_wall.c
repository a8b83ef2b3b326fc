/* test_wall.c - the wall guard (wall.h), the pressure pull of wall images (wall.tension),
 * the film flag of the film rules (wall_layer_thickness), what may go into tension
 * (wall_no_tension, wall.layer_tension), the images at a convex edge and
 * beside a curb. */
#include <math.h>

#include "testutil.h"

#include "boundary.h"
#include "cells.h"
#include "kernel.h"
#include "particles.h"
#include "scene.h"
#include "sph.h"
#include "wall.h"

static uint64_t rng_state = 1234567ull;

/* A 2-D concave corner: the floor y = 0 (normal +y) and the wall x = 0 (normal +x), each
 * 1 m long, sampled at spacing s. */
static void corner_2d(struct bnd_points *b, double s)
{
    bnd_init(b, 2);
    const double up[3] = {0, 1, 0}, right[3] = {1, 0, 0};
    for (int i = 0; i < (int)(1.0 / s); i++) {
        const double pf[3] = {(i + 0.5) * s, 0, 0}, pw[3] = {0, (i + 0.5) * s, 0};
        bnd_add(b, pf, up, NULL, 0, 0);
        bnd_add(b, pw, right, NULL, 1, 0);
    }
    const double lo[3] = {-0.1, -0.1, 0}, hi[3] = {1.1, 1.1, 0};
    const int per[3] = {0, 0, 0};
    bnd_build_cells(b, lo, hi, 0.05, per);
}

/* Particles that end a drift within dmin of both walls of a corner (some inside a solid)
 * leave the guard outside dmin from both, with no velocity into a wall they were pushed
 * off, and still apart: the guard reflects each intrusion about the plane at dmin
 * (2 dmin - d). Setting them to dmin instead would put all of them on the one point
 * (dmin, dmin), and coincident particles stay coincident. (The on-grade
 * runs' clumps in such corners needed more than this: the images' pull, wall.tension.) */
static void test_guard_keeps_particles_in_a_concave_corner_apart(void **state)
{
    const double dx = 0.01, dmin = 0.25 * dx;
    struct bnd_points b;
    corner_2d(&b, 0.5 * dx);
    struct wall_params w = {.mode = WALL_NO_SLIP, .support = 2.6 * dx, .hb = dx, .dmin = dmin};
    struct part_store s;
    part_init(&s, 2);
    enum { N = 40 };
    double x0[N][2];
    for (int i = 0; i < N; i++) {
        const double x[3] = {dmin * (1.6 * tu_urand(&rng_state) - 0.3),
                             dmin * (1.6 * tu_urand(&rng_state) - 0.3), 0};
        const double v[3] = {-1.0, -0.5, 0};
        part_add(&s, x, v, 1000.0, 0.1, i, PT_FLUID);
        x0[i][0] = x[0];
        x0[i][1] = x[1];
    }
    struct wall_stats st = {0};
    wall_guard(&w, &b, &s, &st);
    assert_int_equal(st.penetrations, 0);
    assert_true(st.clamped > 0);
    double closest = 1e30;
    for (size_t a = 0; a < s.n; a++) {
        const double *x = s.pos + 3 * a, *v = s.vel + 3 * a;
        /* the walls are sampled at dx/2: the nearest point's plane is the wall's plane */
        assert_true(x[0] >= dmin - 1e-12 && x[1] >= dmin - 1e-12);
        /* pushed off a wall: no velocity into it left */
        if (x0[a][0] < dmin) assert_true(v[0] >= 0.0);
        if (x0[a][1] < dmin) assert_true(v[1] >= 0.0);
        for (size_t c = 0; c < a; c++)
            closest = fmin(closest, hypot(x[0] - s.pos[3 * c], x[1] - s.pos[3 * c + 1]));
    }
    print_message("    [measure] %d particles within dmin of a corner: %ld pushes, closest pair after "
                  "the guard %.3g dmin (clamping to dmin: 0)\n",
                  N, st.clamped, closest / dmin);
    /* 40 uniform points in a square of side 1.6 dmin: the closest pair is ~0.01 dmin apart;
     * the reflection keeps distances, so anything above round-off shows they stay apart */
    assert_true(closest > 1e-6 * dmin);
    part_free(&s);
    bnd_free(&b);
}

/* A 2-D convex edge, the brink of an opening at the origin: the pavement y = 0 for x < 0
 * (normal +y) and the shaft wall x = 0 for y < 0 (normal +x), 0.5 m each, sampled at s with
 * patches (wall.edges = edge). */
static void brink_2d(struct bnd_points *b, double s)
{
    bnd_init(b, 2);
    const double up[3] = {0, 1, 0}, right[3] = {1, 0, 0};
    for (int i = 0; i < (int)(0.5 / s); i++) {
        const double pf[3] = {-(i + 0.5) * s, 0, 0}, pw[3] = {0, -(i + 0.5) * s, 0};
        bnd_set_patch(b, bnd_add(b, pf, up, NULL, 0, 0), right, 0.5 * s, 0.0);
        bnd_set_patch(b, bnd_add(b, pw, right, NULL, 1, 0), up, 0.5 * s, 0.0);
    }
    b->edges = 1;
    const double lo[3] = {-0.6, -0.6, 0}, hi[3] = {0.6, 0.6, 0};
    const int per[3] = {0, 0, 0};
    bnd_build_cells(b, lo, hi, 0.05, per);
}

/* The wall images of one particle at (x0 + x dx, y dx) (free slip, dx = 1 cm), the solids'
 * own test `in_solid` (NULL: none). */
static size_t images_at(const struct bnd_points *b, double x0, double x, double y,
                        int (*in_solid)(const void *, const double *))
{
    const double dx = 0.01;
    struct sph_params sp = {.dim = 2, .rho0 = 1000.0, .gamma = 7.0, .B = 1e5};
    struct wall_params w = {
        .mode = WALL_FREE_SLIP, .support = 2.6 * dx, .hb = dx, .dmin = 0.25 * dx, .in_solid = in_solid};
    struct part_store s;
    part_init(&s, 2);
    const double p[3] = {x0 + x * dx, y * dx, 0}, v[3] = {3.0, 0, 0};
    part_add(&s, p, v, 1000.0, 0.1, 0, PT_FLUID);
    struct wall_image_map map = {0};
    wall_images(&w, &sp, b, &s, &map);
    const size_t n = s.n_ghost;
    wall_image_map_free(&map);
    part_free(&s);
    return n;
}

/* The same at (x dx, y dx) from the corner of corner_2d or brink_2d, no solids' test. */
static size_t images_of(const struct bnd_points *b, double x, double y)
{
    return images_at(b, 0.0, x, y, NULL);
}

/* An image through two planes stands only where both single images do. In a concave corner
 * all three stand (they fill the solid around the corner). Past the brink of an opening the
 * single images land in the fluid (over the opening, over the pavement) and are dropped, and
 * so must the double one: inside the slab's corner, under the water still on the pavement,
 * with the particle's velocity reversed in both components, it met the oncoming sheet head
 * on and shot it over the brink at up to 12 m/s (on-grade flow 2, studies/hec22_on_grade/hec22_on_grade.ini). */
static void test_no_corner_image_past_a_convex_edge(void **state)
{
    struct bnd_points b;
    corner_2d(&b, 0.005);
    assert_int_equal(images_of(&b, 0.4, 0.3), 3); /* floor, wall and the corner's double */
    bnd_free(&b);
    brink_2d(&b, 0.005);
    assert_int_equal(images_of(&b, -0.5, 0.4), 1); /* on the pavement: the pavement's */
    assert_int_equal(images_of(&b, 0.4, -0.3), 1); /* below the brink: the shaft wall's */
    assert_int_equal(images_of(&b, 0.3, 0.4), 0);  /* just past it: none */
    bnd_free(&b);
}

/* A 2-D curb on a pavement slab, as geom_sample_scene leaves them: the pavement y = 0 for
 * x < 0.5 (normal +y; its points under the curb removed, the last patch shut toward the
 * curb) and the curb's face x = 0.5 for 0 < y < 0.15 (normal -x, shut toward the pavement),
 * sampled at s with patches. */
static void curb_2d(struct bnd_points *b, double s)
{
    bnd_init(b, 2);
    const double up[3] = {0, 1, 0}, left[3] = {-1, 0, 0};
    const int nf = (int)(1.0 / s), nc = (int)(0.15 / s);
    for (int i = 0; i < nf; i++) {
        const double p[3] = {0.5 - (i + 0.5) * s, 0, 0}, u[3] = {1, 0, 0};
        const size_t k = bnd_add(b, p, up, NULL, 0, 0);
        bnd_set_patch(b, k, u, 0.5 * s, 0.0);
        if (i == 0) bnd_shut_sides(b, k, 1u); /* +u: the curb stands there */
    }
    for (int i = 0; i < nc; i++) {
        const double p[3] = {0.5, (i + 0.5) * s, 0}, u[3] = {0, 1, 0};
        const size_t k = bnd_add(b, p, left, NULL, 1, 1);
        bnd_set_patch(b, k, u, 0.5 * s, 0.0);
        if (i == 0) bnd_shut_sides(b, k, 2u); /* -u: the pavement */
    }
    b->edges = 1;
    const double lo[3] = {-0.6, -0.6, 0}, hi[3] = {1.1, 0.6, 0};
    const int per[3] = {0, 0, 0};
    bnd_build_cells(b, lo, hi, 0.05, per);
}

/* The solids of curb_2d: the slab below y = 0 and the curb 0.5 < x < 0.65, y < 0.15. */
static int curb_solid(const void *ctx, const double x[3])
{
    (void)ctx;
    return x[1] < 0.0 || (x[0] > 0.5 && x[0] < 0.65 && x[1] < 0.15);
}

/* Gutter flow beside a curb: a particle 2 dx from the curb's face and dx/2 above the
 * pavement has three images (the pavement's, the curb's and the corner's). Its curb image
 * lies 2 dx inside the curb, nearer to the rim of the pavement's last patch (1.8 dx, on its
 * fluid side: the slab's points under the curb are removed) than to the curb's face, so the
 * boundary points alone drop it, and with it the corner's; the solids' inside test keeps both
 * (without it the curb has no images of the gutter flow beside it: 856 particles of
 * runs/street.ini). */
static void test_curb_images_stand_inside_the_curb(void **state)
{
    struct bnd_points b;
    curb_2d(&b, 0.005);
    assert_int_equal(images_at(&b, 0.5, -2.0, 0.5, curb_solid), 3);
    assert_int_equal(images_at(&b, 0.5, -2.0, 0.5, NULL), 1);       /* the points' test alone */
    assert_int_equal(images_at(&b, 0.5, -0.5, 0.5, curb_solid), 3); /* in the corner */
    assert_int_equal(images_at(&b, 0.5, -5.0, 0.5, curb_solid), 1); /* beyond the curb's reach */
    bnd_free(&b);
}

/* Cell lists and kernel neighbour lists of s (2-D); free with nlist_free, cells_free. */
static void neighbours(struct cells *c, struct nlist *l, struct part_store *s, const struct kern *k)
{
    cells_init(c, 2);
    nlist_init(l);
    cells_build(c, s, 0.5 * k->support);
    nlist_build_kern(l, c, s, k);
}

/* The vertical acceleration (m/s^2) of one particle in tension (p = -10 kPa) alone at
 * 0.5 dx above a floor, from its pressure term with its own wall image (no gravity, no
 * viscosity). */
static double image_pull(int wall_pull)
{
    const double dx = 0.01;
    struct bnd_points b;
    corner_2d(&b, 0.5 * dx);
    struct kern k;
    kern_init(&k, 2, 1.3 * dx);
    struct sph_params sp = {.dim = 2, .rho0 = 1000.0, .gamma = 7.0, .B = 1e5, .wall_pull = wall_pull};
    struct wall_params w = {.mode = WALL_FREE_SLIP, .support = k.support, .hb = dx, .dmin = 0.25 * dx};
    struct part_store s;
    part_init(&s, 2);
    const double x[3] = {0.5, 0.5 * dx, 0}, v[3] = {0, 0, 0};
    const size_t a = part_add(&s, x, v, 980.0, 0.1, 0, PT_FLUID);
    s.pres[a] = -1e4;
    struct wall_image_map map = {0};
    wall_images(&w, &sp, &b, &s, &map);
    assert_int_equal(s.n_ghost, 1); /* the floor's image only: the side wall is 0.5 m away */
    struct cells c;
    struct nlist l;
    neighbours(&c, &l, &s, &k);
    sph_pass_force(&sp, &k, &s, &l);
    const double ay = s.acc[1];
    nlist_free(&l);
    cells_free(&c);
    wall_image_map_free(&map);
    part_free(&s);
    bnd_free(&b);
    return ay;
}

/* wall.tension = on: the image carries the particle's tension and pulls it onto the floor;
 * off: a wall pushes but does not pull, so the pair term with the image is 0. */
static void test_wall_images_pull_only_with_wall_tension_on(void **state)
{
    const double on = image_pull(1), off = image_pull(0);
    print_message(
        "    [measure] particle at p = -10 kPa, 0.5 dx above a floor: a_y = %.4g m/s^2 (wall.tension "
        "on), %.4g (off)\n",
        on, off);
    assert_true(on < -1.0); /* pulled down, toward the wall */
    assert_true(off == 0.0);
}

/* The film flag (wall_layer_thickness) of a particle `height` spacings above a floor with
 * one more particle at (lateral, up) from it, in spacings: 2-D, wall law, h = h_b / dx =
 * 1.3; and in *no_tension what wall_no_tension says of it with wall.layer_tension = off
 * (layer_floor) or on. */
static int wall_flags(double height, double lateral, double up, int layer_floor, int *no_tension)
{
    const double dx = 0.01;
    struct bnd_points b;
    corner_2d(&b, 0.5 * dx);
    struct kern k;
    kern_init(&k, 2, 1.3 * dx);
    struct wall_params w = {.mode = WALL_LAW,
                            .support = k.support,
                            .hb = 1.3 * dx,
                            .dmin = 0.25 * dx,
                            .layer = dx,
                            .layer_floor = layer_floor};
    struct part_store s;
    part_init(&s, 2);
    const double xa[3] = {0.5, height * dx, 0}, xb[3] = {0.5 + lateral * dx, (height + up) * dx, 0},
                 v[3] = {0, 0, 0};
    const size_t a = part_add(&s, xa, v, 1000.0, 0.1, 0, PT_FLUID);
    if (up > -1.0) part_add(&s, xb, v, 1000.0, 0.1, 1, PT_FLUID);
    struct wall_stats st = {0};
    wall_guard(&w, &b, &s, &st); /* sets the wall distance and normal; nobody is within dmin */
    struct cells c;
    struct nlist l;
    neighbours(&c, &l, &s, &k);
    wall_layer_thickness(&w, &k, &s, &l);
    const int film = s.film[a];
    if (no_tension) *no_tension = wall_no_tension(&w, &s, a);
    nlist_free(&l);
    cells_free(&c);
    part_free(&s);
    bnd_free(&b);
    return film;
}

/* A film one particle thick keeps the film rules unless fluid is stacked over it: a
 * neighbour 0.8 dx higher but 1.5 dx to the side (a bump in the sheet, a drop beside it)
 * leaves it a film; one 1 dx higher within dx of its normal (a second layer) does not.
 * Taking the rules away for any fluid neighbour dx/2 higher lets Case 2's sheet implode and
 * eq. 10 launch it off the pavement (wall.c). */
static int film_flag(double lateral, double up) { return wall_flags(0.5, lateral, up, 0, NULL); }

static void test_film_is_lost_only_under_stacked_fluid(void **state)
{
    assert_int_equal(film_flag(0, -2), 1);    /* alone */
    assert_int_equal(film_flag(1.5, 0.8), 1); /* beside the column */
    assert_int_equal(film_flag(1.0, 0.0), 1); /* in the same layer */
    assert_int_equal(film_flag(0.5, 1.0), 0); /* stacked: a second layer */
    assert_int_equal(film_flag(0.0, 0.6), 0);
}

/* What may go into tension (wall_no_tension): a film always not (its density is floored
 * at rho0); water stacked two layers deep near a wall only with wall.layer_tension = on;
 * with off, not within h_b (1.3 dx here) of the wall, but beyond it as anywhere. The
 * clumps of 5 mm runs on bar tops were 2-3 particles deep (studies/case1_entrance/). */
static void test_near_wall_layer_tension_switch(void **state)
{
    int nt;
    assert_int_equal(wall_flags(0.5, 0, -2, 0, &nt), 1); /* a film: never in tension */
    assert_int_equal(nt, 1);
    assert_int_equal(wall_flags(0.5, 0, 1, 0, &nt), 0); /* stacked, layer_tension = on */
    assert_int_equal(nt, 0);
    assert_int_equal(wall_flags(0.5, 0, 1, 1, &nt), 0); /* stacked, off: inside h_b */
    assert_int_equal(nt, 1);
    assert_int_equal(wall_flags(1.2, 0, 1, 1, &nt), 0); /* still inside h_b */
    assert_int_equal(nt, 1);
    assert_int_equal(wall_flags(1.5, 0, 1, 1, &nt), 0); /* beyond h_b: free to go into tension */
    assert_int_equal(nt, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_guard_keeps_particles_in_a_concave_corner_apart),
        cmocka_unit_test(test_wall_images_pull_only_with_wall_tension_on),
        cmocka_unit_test(test_film_is_lost_only_under_stacked_fluid),
        cmocka_unit_test(test_near_wall_layer_tension_switch),
        cmocka_unit_test(test_no_corner_image_past_a_convex_edge),
        cmocka_unit_test(test_curb_images_stand_inside_the_curb),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
