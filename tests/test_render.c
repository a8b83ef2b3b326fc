/* Off-screen frames: particles land on the pixels the camera puts them on, in the colour the
 * map gives their value; nothing else is drawn there; nearer particles hide farther ones;
 * sprites shrink with distance; solids are veils over the background; the presets frame the domain; PNG round trip.
 * The expected pixels are computed here from the camera by the pinhole formula, not by
 * calling the renderer's own projection. */
#include <math.h>

#include "render.h"
#include "scene.h"
#include "testutil.h"

#define W 320
#define H 240
#define TOL 3 /* per channel (0..255): rounding of the sprite texture and of blending */

static struct err_msg E;

/* Camera of the scene below: eye (0, 0, 2) looking at the origin, up +y, fov 60 degrees. */
static const char *SCENE =
    "[scene]\nname = t\ndim = 2\n[domain]\nlo = -1, -1\nhi = 1, 1\n[particles]\ndx = 0.05\n"
    "[fluid.a]\nlo = -0.5, -0.5\nhi = 0.5, 0.5\n[time]\nt_end = 1\n"
    "[render]\ndt = 0.1\nwidth = 320\nheight = 240\ncamera = custom\neye = 0, 0, 2\ntarget = 0, 0, 0\n"
    "up = 0, 1, 0\nfov = 60\npoint_size = 9\ncolor_by = speed\nmin = 0\nmax = 1\ncolormap = viridis\n";
static const double EYE_Z = 2.0, FOV = 60.0;

/* World point at depth z (eye at EYE_Z on the axis) that the pinhole camera maps onto the centre
 * of image pixel (col, row), row 0 at the top. */
static void point_at_pixel(int col, int row, double z, double p[3])
{
    const double t = tan(0.5 * FOV * 3.14159265358979323846 / 180.0), aspect = (double)W / H;
    const double nx = 2.0 * (col + 0.5) / W - 1.0, ny = 2.0 * (H - row - 0.5) / H - 1.0;
    const double d = EYE_Z - z;
    p[0] = nx * t * aspect * d;
    p[1] = ny * t * d;
    p[2] = z;
}

static const unsigned char *px(const unsigned char *rgb, int col, int row)
{
    return rgb + 3 * (row * W + col);
}

static void expect_rgb(const unsigned char *rgb, int col, int row, int r, int g, int b, const char *what)
{
    const unsigned char *p = px(rgb, col, row);
    printf("    %s at (%d, %d): %d %d %d (expected %d %d %d +- %d)\n", what, col, row, p[0], p[1], p[2], r, g,
           b, TOL);
    if (abs(p[0] - r) > TOL || abs(p[1] - g) > TOL || abs(p[2] - b) > TOL)
        fail_msg("%s at (%d, %d) is %d %d %d, expected %d %d %d", what, col, row, p[0], p[1], p[2], r, g, b);
}

static int is_bg(const unsigned char *p)
{
    return p[0] == RENDER_BG_R && p[1] == RENDER_BG_G && p[2] == RENDER_BG_B;
}

static void setup_view(struct render_view *v, const char *extra)
{
    static struct scene sc;
    char text[4096];
    snprintf(text, sizeof text, "%s%s", SCENE, extra ? extra : "");
    if (scene_load_string(&sc, "t.ini", text, NULL, 0, &E) != ISPH_OK) fail_msg("%s", E.text);
    assert_int_equal(render_view_init(v, &sc, sc.dx, 1), ISPH_OK);
    assert_int_equal(v->ncam, 1);
}

static void cloud_add(struct render_cloud *c, const double p[3], double val)
{
    c->pos = realloc(c->pos, 3 * (c->n + 1) * sizeof *c->pos);
    c->val = realloc(c->val, (c->n + 1) * sizeof *c->val);
    c->id = realloc(c->id, (c->n + 1) * sizeof *c->id);
    memcpy(c->pos + 3 * c->n, p, 3 * sizeof *p);
    c->val[c->n] = (float)val;
    c->id[c->n] = (int64_t)c->n;
    c->n++;
}

static void test_particles_drawn_at_projected_pixels_in_map_colours(void **st)
{
    struct render_view v;
    setup_view(&v, NULL);
    struct render_ctx *r = render_open(W, H, &E);
    if (!r) fail_msg("%s", E.text);
    /* three particles at chosen pixels, values 0, 0.5, 1: viridis' first, middle, last colour */
    const int cols[3] = {60, 150, 230}, rows[3] = {170, 100, 150};
    const double vals[3] = {0.0, 0.5, 1.0};
    const int want[3][3] = {{68, 1, 84}, {33, 145, 140}, {253, 231, 37}};
    struct render_cloud c = {0};
    for (int k = 0; k < 3; k++) {
        double p[3];
        point_at_pixel(cols[k], rows[k], 0.0, p);
        cloud_add(&c, p, vals[k]);
    }
    static unsigned char rgb[W * H * 3];
    assert_int_equal(render_draw(r, &v, 0, &c, 0, NULL, 0.5, rgb, &E), ISPH_OK);
    for (int k = 0; k < 3; k++) {
        expect_rgb(rgb, cols[k], rows[k], want[k][0], want[k][1], want[k][2], "particle centre");
        /* inside the 9 px sprite (radius 4.5): covered, shaded no darker than 0.35 */
        for (int d = -3; d <= 3; d += 6) {
            assert_false(is_bg(px(rgb, cols[k] + d, rows[k])));
            assert_false(is_bg(px(rgb, cols[k], rows[k] + d)));
        }
        /* just outside the sprite: background */
        assert_true(is_bg(px(rgb, cols[k] + 6, rows[k])));
        assert_true(is_bg(px(rgb, cols[k], rows[k] - 6)));
    }
    /* everywhere else (away from particles and from the caption and colour bar): background */
    long nbg = 0, nchk = 0;
    for (int y = 30; y < H; y++)
        for (int x = 0; x < W - 70; x++) {
            int near = 0;
            for (int k = 0; k < 3; k++) near |= abs(x - cols[k]) <= 6 && abs(y - rows[k]) <= 6;
            if (near) continue;
            nchk++;
            nbg += is_bg(px(rgb, x, y));
        }
    printf("    background pixels %ld of %ld checked\n", nbg, nchk);
    assert_int_equal(nbg, nchk);
    /* the caption and the colour bar are drawn */
    long ink = 0;
    for (int y = 0; y < 20; y++)
        for (int x = 0; x < 120; x++) ink += !is_bg(px(rgb, x, y));
    assert_true(ink > 50);
    render_cloud_free(&c);
    render_close(r);
}

static void test_nearer_particle_hides_farther_whatever_the_order(void **st)
{
    struct render_view v;
    setup_view(&v, NULL);
    struct render_ctx *r = render_open(W, H, &E);
    if (!r) fail_msg("%s", E.text);
    static unsigned char rgb[W * H * 3];
    for (int order = 0; order < 2; order++) {
        struct render_cloud c = {0};
        double pn[3], pf[3];
        point_at_pixel(101, 81, 0.5, pn);  /* nearer: value 1 (yellow) */
        point_at_pixel(101, 81, -0.5, pf); /* farther, on the same ray: value 0 (purple) */
        if (order == 0) {
            cloud_add(&c, pf, 0.0);
            cloud_add(&c, pn, 1.0);
        } else {
            cloud_add(&c, pn, 1.0);
            cloud_add(&c, pf, 0.0);
        }
        assert_int_equal(render_draw(r, &v, 0, &c, 0, NULL, 0.0, rgb, &E), ISPH_OK);
        expect_rgb(rgb, 101, 81, 253, 231, 37, "nearer particle");
        render_cloud_free(&c);
    }
    render_close(r);
}

/* Sprites shrink with distance: point_size 9 px holds at the target's distance (2 m); at
 * 3 m a sprite is 6 px wide, at 1.5 m 12 px. */
static void test_sprites_shrink_with_distance(void **st)
{
    struct render_view v;
    setup_view(&v, NULL);
    struct render_ctx *r = render_open(W, H, &E);
    if (!r) fail_msg("%s", E.text);
    static unsigned char rgb[W * H * 3];
    struct render_cloud c = {0};
    double pf[3], pn[3];
    point_at_pixel(100, 120, -1.0, pf); /* 3 m from the eye: radius 3 px */
    point_at_pixel(200, 120, 0.5, pn);  /* 1.5 m: radius 6 px */
    cloud_add(&c, pf, 0.5);
    cloud_add(&c, pn, 0.5);
    assert_int_equal(render_draw(r, &v, 0, &c, 0, NULL, 0.0, rgb, &E), ISPH_OK);
    int far_in = !is_bg(px(rgb, 102, 120)), far_out = is_bg(px(rgb, 104, 120));
    int near_in = !is_bg(px(rgb, 205, 120)), near_out = is_bg(px(rgb, 208, 120));
    printf("    far sprite covers +2 px: %d, not +4 px: %d; near sprite covers +5 px: %d, not +8 px: %d\n",
           far_in, far_out, near_in, near_out);
    assert_true(far_in && far_out && near_in && near_out);
    render_cloud_free(&c);
    render_close(r);
}

static void test_solids_are_semi_transparent_and_can_be_switched_off(void **st)
{
    struct render_view v;
    setup_view(&v, NULL);
    struct render_ctx *r = render_open(W, H, &E);
    if (!r) fail_msg("%s", E.text);
    double bp[3];
    point_at_pixel(120, 140, 0.0, bp);
    static unsigned char rgb[W * H * 3];
    assert_int_equal(render_draw(r, &v, 0, NULL, 1, bp, 0.0, rgb, &E), ISPH_OK);
    const double a = RENDER_SOLID_ALPHA;
    expect_rgb(rgb, 120, 140, (int)lrint(a * RENDER_SOLID_R + (1 - a) * RENDER_BG_R),
               (int)lrint(a * RENDER_SOLID_G + (1 - a) * RENDER_BG_G),
               (int)lrint(a * RENDER_SOLID_B + (1 - a) * RENDER_BG_B), "boundary point over the background");
    v.solids = 0;
    assert_int_equal(render_draw(r, &v, 0, NULL, 1, bp, 0.0, rgb, &E), ISPH_OK);
    assert_true(is_bg(px(rgb, 120, 140)));
    render_close(r);
}

/* The presets put every corner of the domain inside the image, left of the colour bar and
 * below the caption (pinhole projection of the preset's own eye, target, up and fov). */
static void check_corners_inside(const struct render_view *v, int cam, int dim)
{
    const struct render_camera *c = &v->cam[cam];
    double f[3], r[3], u[3];
    for (int k = 0; k < 3; k++) f[k] = c->target[k] - c->eye[k];
    double lf = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; k++) f[k] /= lf;
    r[0] = f[1] * c->up[2] - f[2] * c->up[1];
    r[1] = f[2] * c->up[0] - f[0] * c->up[2];
    r[2] = f[0] * c->up[1] - f[1] * c->up[0];
    double lr = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (int k = 0; k < 3; k++) r[k] /= lr;
    u[0] = r[1] * f[2] - r[2] * f[1];
    u[1] = r[2] * f[0] - r[0] * f[2];
    u[2] = r[0] * f[1] - r[1] * f[0];
    const double t = tan(0.5 * c->fov * 3.14159265358979323846 / 180.0),
                 aspect = (double)v->width / v->height;
    for (int m = 0; m < (dim == 3 ? 8 : 4); m++) {
        double p[3], q[3];
        for (int k = 0; k < 3; k++) p[k] = ((m >> k) & 1) ? v->hi[k] : v->lo[k];
        for (int k = 0; k < 3; k++) q[k] = p[k] - c->eye[k];
        double z = q[0] * f[0] + q[1] * f[1] + q[2] * f[2];
        double x = (q[0] * r[0] + q[1] * r[1] + q[2] * r[2]) / (z * t * aspect);
        double y = (q[0] * u[0] + q[1] * u[1] + q[2] * u[2]) / (z * t);
        double col = (x + 1) / 2 * v->width, row = (1 - y) / 2 * v->height;
        printf("    %s corner %d -> pixel (%.1f, %.1f)\n", c->name, m, col, row);
        assert_true(z > 0);
        assert_true(col >= 0 && col <= 0.82 * v->width);
        assert_true(row >= 0.08 * v->height && row <= v->height);
    }
}

static void test_presets_frame_the_domain_box(void **st)
{
    static struct scene sc;
    const char *ov[] = {"render.camera=side,top,iso"};
    if (scene_load(&sc, "bench/dambreak3d.ini", ov, 1, &E) != ISPH_OK) fail_msg("%s", E.text);
    struct render_view v;
    render_view_init(&v, &sc, sc.dx, 1);
    assert_int_equal(v.ncam, 3);
    for (int k = 0; k < 3; k++) check_corners_inside(&v, k, 3);
    /* 2-D side: the x-y plane straight on (looking along -z, y up) */
    if (scene_load(&sc, "tests/scenes/dambreak_2d.ini", NULL, 0, &E) != ISPH_OK) fail_msg("%s", E.text);
    render_view_init(&v, &sc, sc.dx, 1);
    assert_string_equal(v.cam[0].name, "side");
    assert_true(v.cam[0].eye[2] > 0 && v.cam[0].target[2] == 0);
    assert_true(fabs(v.cam[0].up[1] - 1.0) < 1e-12);
    check_corners_inside(&v, 0, 2);
}

static void test_colormaps_endpoints_and_clamping(void **st)
{
    unsigned char c[3];
    render_colormap(RCMAP_VIRIDIS, 0.0, c);
    assert_true(c[0] == 68 && c[1] == 1 && c[2] == 84);
    render_colormap(RCMAP_VIRIDIS, 7.0, c); /* clamped to 1 */
    assert_true(c[0] == 253 && c[1] == 231 && c[2] == 37);
    render_colormap(RCMAP_VIRIDIS, NAN, c); /* NaN drawn as the minimum, not garbage */
    assert_true(c[0] == 68 && c[1] == 1 && c[2] == 84);
    render_colormap(RCMAP_JET, 1.0, c);
    assert_true(c[0] == 128 && c[1] == 0 && c[2] == 0);
    render_colormap(RCMAP_GRAY, 0.5, c);
    assert_true(c[0] == c[1] && c[1] == c[2]);
}

static void test_png_round_trip_is_exact(void **st)
{
    static unsigned char a[W * H * 3];
    uint64_t s = 7;
    for (size_t i = 0; i < sizeof a; i++) a[i] = (unsigned char)(256 * tu_urand(&s));
    assert_int_equal(render_png_write(tu_tmp("test_render_rt.png"), W, H, a, &E), ISPH_OK);
    int w, h;
    unsigned char *b = NULL;
    assert_int_equal(render_png_read(tu_tmp("test_render_rt.png"), &w, &h, &b, &E), ISPH_OK);
    assert_int_equal(w, W);
    assert_int_equal(h, H);
    assert_memory_equal(a, b, sizeof a);
    free(b);
    assert_int_equal(render_png_write("/proc/no/such.png", W, H, a, &E), ISPH_ERR);
    assert_non_null(strstr(E.text, "/proc/no/such.png"));
}

static void test_render_keys_checked_with_file_line_and_key(void **st)
{
    static struct scene sc;
    char text[4096];
    /* the scene file gives camera already: a second one in the same section is refused */
    snprintf(text, sizeof text, "%scamera = sideways\n", SCENE);
    assert_int_equal(scene_load_string(&sc, "t.ini", text, NULL, 0, &E), ISPH_ERR);
    printf("    %s\n", E.text);
    assert_non_null(strstr(E.text, "t.ini:28: render.camera: key given twice"));
    const char *ov[][2] = {
        {"render.camera=sideways", "-P:1: render.camera: unknown value 'sideways'"},
        {"render.color_by=velocity",
         "-P:1: render.color_by: unknown value 'velocity' (allowed: speed, pressure, nut, height, rank)"},
        {"render.colormap=rainbow", "-P:1: render.colormap: unknown value 'rainbow'"},
        {"render.up=0,0,-3", "-P:1: render.up: parallel to the view direction"},
        {"render.target=0,0,2", "-P:1: render.target: equal to render.eye"},
        {"render.eye=0,0", "-P:1: render.eye: expected 3 comma-separated numbers"},
        {"render.fov=180", "-P:1: render.fov: must be <= 170"},
        {"render.width=321", "-P:1: render.width: must be even"},
        {"render.max=-1", "-P:1: render.max: must be > render.min"},
    };
    for (size_t i = 0; i < sizeof ov / sizeof ov[0]; i++) {
        const char *o[] = {ov[i][0]};
        assert_int_equal(scene_load_string(&sc, "t.ini", SCENE, o, 1, &E), ISPH_ERR);
        printf("    %s -> %s\n", ov[i][0], E.text);
        if (!strstr(E.text, ov[i][1])) fail_msg("'%s' not in '%s'", ov[i][1], E.text);
    }
    /* custom camera without eye: named, on the camera line of the file */
    const char *noeye =
        "[scene]\ndim = 3\n[domain]\nlo = 0, 0, 0\nhi = 1, 1, 1\n[particles]\ndx = 0.1\n"
        "[fluid.a]\nlo = 0, 0, 0\nhi = 0.5, 0.5, 0.5\n[time]\nt_end = 1\n[render]\ncamera = iso, custom\n";
    assert_int_equal(scene_load_string(&sc, "n.ini", noeye, NULL, 0, &E), ISPH_ERR);
    printf("    %s\n", E.text);
    assert_non_null(strstr(E.text, "n.ini:14: render.eye: missing, needed by camera = custom"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_particles_drawn_at_projected_pixels_in_map_colours),
        cmocka_unit_test(test_nearer_particle_hides_farther_whatever_the_order),
        cmocka_unit_test(test_sprites_shrink_with_distance),
        cmocka_unit_test(test_solids_are_semi_transparent_and_can_be_switched_off),
        cmocka_unit_test(test_presets_frame_the_domain_box),
        cmocka_unit_test(test_colormaps_endpoints_and_clamping),
        cmocka_unit_test(test_png_round_trip_is_exact),
        cmocka_unit_test(test_render_keys_checked_with_file_line_and_key),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
