/* test_stl.c - the STL reader's refusals (directories, non-finite vertices, open meshes,
 * triangle counts larger than memory) and the closed-mesh check, on files written into
 * the scratch folder. The reader's agreement with the box primitive: test_inlet.c. */
#include <math.h>
#include <unistd.h>

#include "errors.h"
#include "stl.h"
#include "testutil.h"

static const double ZERO[3] = {0, 0, 0};

/* The box [lo, hi] as 12 triangles, counterclockwise seen from outside (outward normals by
 * the right-hand rule) when `outward`, else every triangle reversed (inside out). */
static void box(struct stl_mesh *m, const double lo[3], const double hi[3], int outward)
{
    memset(m, 0, sizeof *m);
    double v[8][3];
    for (int i = 0; i < 8; i++)
        for (int k = 0; k < 3; k++) v[i][k] = (i >> k) & 1 ? hi[k] : lo[k];
    /* vertex i has bit k set where coordinate k is at hi; quads counterclockwise from outside */
    static const int Q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (int f = 0; f < 6; f++) {
        const double *a = v[Q[f][0]], *b = v[Q[f][1]], *c = v[Q[f][2]], *d = v[Q[f][3]];
        if (outward) {
            stl_add_tri(m, a, b, c);
            stl_add_tri(m, a, c, d);
        } else {
            stl_add_tri(m, a, c, b);
            stl_add_tri(m, a, d, c);
        }
    }
}

static void unit_box(struct stl_mesh *m, int outward)
{
    box(m, (double[3]){0.25, 0.125, 0.0625}, (double[3]){0.5, 0.4375, 0.3125}, outward);
}

/* One triangle as an ASCII STL. */
static const char *ONE_ASCII = "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0.25 0 0\n"
                               "  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid t\n";

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* Run ./inletsph --check on a scene in the scratch folder (ini_name) with one [stl.part] of
 * file = `file` (line 14); its output in out. Returns the exit status. */
static int check_stl_scene(const char *ini_name, const char *file, char *out, size_t n)
{
    char scene[1024], cmd[1200];
    snprintf(scene, sizeof scene,
             "[scene]\ndim = 3\n[domain]\nlo = 0, 0, 0\nhi = 1, 1, 1\n[particles]\ndx = 0.05\n"
             "[time]\nt_end = 1\n[fluid.w]\nlo = 0.6, 0.6, 0.6\nhi = 0.7, 0.7, 0.7\n"
             "[stl.part]\nfile = %s\n",
             file);
    write_text(tu_tmp(ini_name), scene);
    snprintf(cmd, sizeof cmd, "./inletsph --check %s", tu_tmp(ini_name));
    int st = tu_run(cmd, out, n);
    out[strcspn(out, "\n")] = '\0'; /* the first line: the message */
    report("exit %d: %s", st, out);
    return st;
}

/* stl_read must refuse path with a message holding every one of parts. */
static void expect_refused(const char *path, const char *const *parts, int nparts)
{
    struct stl_mesh m;
    struct err_msg e = {{0}};
    int rc = stl_read(path, 1.0, ZERO, &m, &e);
    if (rc == ISPH_OK) fail_msg("%s: accepted (%zu triangles)", path, m.ntri);
    report("%s", e.text);
    for (int i = 0; i < nparts; i++)
        if (!strstr(e.text, parts[i])) fail_msg("message '%s' lacks '%s'", e.text, parts[i]);
    assert_int_equal((int)m.ntri, 0);
    assert_null(m.tri);
}

/* The outward box reads back: the same 12 triangles and box (the ASCII reader against the
 * box primitive: test_inlet.c). */
static void test_stl_closed_box_reads_back(void **state)
{
    (void)state;
    struct stl_mesh m, r;
    struct err_msg e = {{0}};
    unit_box(&m, 1);
    assert_int_equal(stl_write_binary(tu_tmp("box.stl"), &m, &e), ISPH_OK);
    if (stl_read(tu_tmp("box.stl"), 1.0, ZERO, &r, &e) != ISPH_OK) fail_msg("%s", e.text);
    assert_int_equal((int)r.ntri, 12);
    assert_memory_equal(r.tri, m.tri, 12 * sizeof *m.tri); /* corners exact in float32 */
    assert_memory_equal(r.lo, m.lo, sizeof m.lo);
    assert_memory_equal(r.hi, m.hi, sizeof m.hi);
    stl_free(&r);
    stl_free(&m);
}

/* A directory given as the STL file: refused by the reader, and by the command line with
 * exit status 1 and "FILE:LINE: stl.NAME.file: PATH: is a directory" (it asked for a
 * 2^63-byte buffer, ftell's answer for a directory). */
static void test_stl_directory_is_refused(void **state)
{
    (void)state;
    char out[4096];
    assert_int_equal(check_stl_scene("dir_stl.ini", tu_tmpdir(), out, sizeof out), 1);
    char want[600];
    snprintf(want, sizeof want, "dir_stl.ini:14: stl.part.file: %s: is a directory", tu_tmpdir());
    if (!strstr(out, want)) fail_msg("output lacks '%s'", want);
    expect_refused(tu_tmpdir(), (const char *[]){tu_tmpdir(), "is a directory"}, 2);
}

/* A NaN or an infinity among a binary file's vertices is refused with the triangle named,
 * as ASCII files refuse them; so is a finite coordinate that the scale makes infinite. */
static void test_stl_binary_non_finite_vertex_is_refused(void **state)
{
    (void)state;
    struct stl_mesh m;
    struct err_msg e = {{0}};
    unit_box(&m, 1);
    const float bad[2] = {NAN, INFINITY};
    for (int b = 0; b < 2; b++) {
        assert_int_equal(stl_write_binary(tu_tmp("nan.stl"), &m, &e), ISPH_OK);
        FILE *f = fopen(tu_tmp("nan.stl"), "r+b");
        assert_non_null(f);
        /* triangle 5 (counted from 1), its second vertex's y */
        assert_int_equal(fseek(f, 84 + 50 * 4 + 12 + 12 + 4, SEEK_SET), 0);
        assert_int_equal((int)fwrite(&bad[b], 4, 1, f), 1);
        fclose(f);
        expect_refused(tu_tmp("nan.stl"), (const char *[]){"nan.stl", "triangle 5", "not a finite number"},
                       3);
    }
    /* finite in the file, infinite after scale and offset: 0.25e308 + 1.7e308 */
    const double far[3] = {1.7e308, 0, 0};
    struct stl_mesh r;
    write_text(tu_tmp("big_ascii.stl"), ONE_ASCII);
    assert_int_equal(stl_write_binary(tu_tmp("big.stl"), &m, &e), ISPH_OK);
    const char *files[2] = {tu_tmp("big_ascii.stl"), tu_tmp("big.stl")};
    for (int k = 0; k < 2; k++) {
        if (stl_read(files[k], 1e308, far, &r, &e) == ISPH_OK) fail_msg("%s: accepted", files[k]);
        report("%s", e.text);
        assert_non_null(strstr(e.text, "triangle 1:"));
        assert_non_null(strstr(e.text, "not a finite number"));
    }
    stl_free(&m);
}

/* Open surfaces are refused, naming the edge and a triangle on it: one triangle, a box
 * with a triangle missing, a box with a triangle twice (an edge in three triangles). */
static void test_stl_open_meshes_are_refused(void **state)
{
    (void)state;
    struct stl_mesh m;
    struct err_msg e = {{0}};
    memset(&m, 0, sizeof m);
    stl_add_tri(&m, (double[3]){0.25, 0, 0}, (double[3]){1, 0, 0}, (double[3]){0, 1, 0});
    assert_int_equal(stl_write_binary(tu_tmp("one.stl"), &m, &e), ISPH_OK);
    write_text(tu_tmp("one_ascii.stl"), ONE_ASCII);
    const char *open1[] = {"not closed", "belongs to 1 triangle", "triangle 1", "exactly two"};
    expect_refused(tu_tmp("one.stl"), open1, 4);
    expect_refused(tu_tmp("one_ascii.stl"), open1, 4);
    stl_free(&m);
    unit_box(&m, 1);
    m.ntri = 11; /* the last triangle dropped */
    assert_int_equal(stl_write_binary(tu_tmp("holed.stl"), &m, &e), ISPH_OK);
    expect_refused(tu_tmp("holed.stl"), (const char *[]){"holed.stl", "not closed", "belongs to 1 triangle"},
                   3);
    m.ntri = 12;
    stl_add_tri(&m, m.tri[0][0], m.tri[0][1], m.tri[0][2]);
    assert_int_equal(stl_write_binary(tu_tmp("tripled.stl"), &m, &e), ISPH_OK);
    expect_refused(tu_tmp("tripled.stl"), (const char *[]){"not closed", "belongs to 3 triangles"}, 2);
    stl_free(&m);
}

/* stl_check: what the reader requires of every file (closed), and what a mesh built in
 * memory must also satisfy (outward: each edge run once each way, positive volume). */
static void test_stl_check_closed_and_outward(void **state)
{
    (void)state;
    struct stl_mesh m;
    struct err_msg e = {{0}};
    unit_box(&m, 1);
    if (stl_check(&m, 1, "box", &e) != ISPH_OK) fail_msg("%s", e.text);
    stl_free(&m);
    /* inside out: closed but not outward, and refused by the reader too */
    unit_box(&m, 0);
    assert_int_equal(stl_check(&m, 0, "box", &e), ISPH_OK);
    assert_int_equal(stl_write_binary(tu_tmp("inside_out.stl"), &m, &e), ISPH_OK);
    expect_refused(tu_tmp("inside_out.stl"), (const char *[]){"inside_out.stl", "mesh inside out"}, 2);
    assert_int_equal(stl_check(&m, 1, "box", &e), ISPH_ERR);
    report("%s", e.text);
    const char *io[] = {"box: mesh inside out", "signed volume -0.01953 m^3", "vertex order",
                        "outward normal"};
    for (int i = 0; i < 4; i++)
        if (!strstr(e.text, io[i])) fail_msg("message '%s' lacks '%s'", e.text, io[i]);
    /* one triangle turned: closed, not consistently oriented */
    double t[3][3];
    memcpy(t, m.tri[3], sizeof t);
    memcpy(m.tri[3][1], t[2], sizeof t[2]);
    memcpy(m.tri[3][2], t[1], sizeof t[1]);
    assert_int_equal(stl_check(&m, 0, "box", &e), ISPH_OK);
    assert_int_equal(stl_check(&m, 1, "box", &e), ISPH_ERR);
    report("%s", e.text);
    assert_non_null(strstr(e.text, "not consistently oriented"));
    assert_true(strstr(e.text, "triangles 4 and") || strstr(e.text, "and 4 "));
    stl_free(&m);
    /* two boxes (two closed shells) are closed; a zero-area triangle (a repeated vertex)
     * does not open a mesh */
    unit_box(&m, 1);
    struct stl_mesh b2;
    box(&b2, (double[3]){2, 2, 2}, (double[3]){3, 3, 3}, 1);
    for (size_t k = 0; k < b2.ntri; k++) stl_add_tri(&m, b2.tri[k][0], b2.tri[k][1], b2.tri[k][2]);
    stl_add_tri(&m, m.tri[0][0], m.tri[0][0], m.tri[0][1]);
    if (stl_check(&m, 1, "boxes", &e) != ISPH_OK) fail_msg("%s", e.text);
    stl_free(&b2);
    stl_free(&m);
}

/* A binary file whose header counts 2^32 - 1 triangles and whose size matches (a sparse
 * file of 200 GB): refused with the memory needed before anything is allocated or read,
 * with exit status 1 from the command line (it stopped all ranks, out of memory). */
static void test_stl_huge_binary_is_refused_before_allocating(void **state)
{
    (void)state;
    const char *p = tu_tmp("huge.stl");
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    unsigned char hdr[84] = "huge";
    hdr[80] = hdr[81] = hdr[82] = hdr[83] = 0xff;
    assert_int_equal((int)fwrite(hdr, 1, 84, f), 84);
    fclose(f);
    assert_int_equal(truncate(p, (off_t)(84 + 50 * (uint64_t)UINT32_MAX)), 0);
    expect_refused(p, (const char *[]){"huge.stl", "4294967295 triangles", "GB"}, 3);
    char out[4096];
    assert_int_equal(check_stl_scene("huge_stl.ini", "huge.stl", out, sizeof out), 1);
    assert_non_null(strstr(out, "huge_stl.ini:14: stl.part.file:"));
    assert_int_equal(unlink(p), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stl_closed_box_reads_back),
        cmocka_unit_test(test_stl_directory_is_refused),
        cmocka_unit_test(test_stl_binary_non_finite_vertex_is_refused),
        cmocka_unit_test(test_stl_open_meshes_are_refused),
        cmocka_unit_test(test_stl_check_closed_and_outward),
        cmocka_unit_test(test_stl_huge_binary_is_refused_before_allocating),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
