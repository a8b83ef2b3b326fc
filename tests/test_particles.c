/* test_particles.c - particle ids and sort keys: the key is defined for any id, and the
 * snapshot and checkpoint readers refuse ids outside [0, PART_ID_MAX]. */
#include <mpi.h>

#include "errors.h"
#include "particles.h"
#include "snapshot.h"
#include "testutil.h"

static void store_with_ids(struct part_store *s, const int64_t *id, int n)
{
    const double zero[3] = {0, 0, 0};
    part_init(s, 3);
    for (int i = 0; i < n; i++) {
        const double x[3] = {0.01 * i, 0, 0};
        part_add(s, x, zero, 1000.0, 1e-6, id[i], PT_FLUID);
    }
}

/* Owned keys are id * 2^8 for ids in range, and the key of any id (a negative one from a
 * damaged file included) is computed without undefined behaviour: under UBSan (make asan)
 * a signed left shift of a negative value stops this test. */
static void test_part_key_is_id_times_256_and_defined_for_any_id(void **state)
{
    (void)state;
    const int64_t id[6] = {0, 1, 12345, PART_ID_MAX, -1, INT64_MIN};
    struct part_store s;
    store_with_ids(&s, id, 6);
    for (int i = 0; i < 4; i++) assert_true(part_key(&s, (size_t)i) == id[i] * 256);
    assert_true(part_key(&s, 3) > 0); /* the largest id keeps the key positive */
    assert_true(part_key(&s, 4) == -256);
    assert_true(part_key(&s, 5) == 0); /* high bits shifted out */
    part_free(&s);
}

static void test_part_check_ids_accepts_range_and_names_first_bad_row(void **state)
{
    (void)state;
    struct err_msg e = {{0}};
    const int64_t good[3] = {0, 7, PART_ID_MAX};
    struct part_store s;
    store_with_ids(&s, good, 3);
    assert_int_equal(part_check_ids(&s, "f.h5", 0, &e), ISPH_OK);
    part_free(&s);
    const int64_t bad[4] = {3, 4, -5, -6};
    store_with_ids(&s, bad, 4);
    assert_int_equal(part_check_ids(&s, "f.h5", 100, &e), ISPH_ERR);
    const char *want[] = {"f.h5", "id -5", "row 102", "allowed: 0 to 36028797018963967"};
    for (int k = 0; k < 4; k++)
        if (!strstr(e.text, want[k])) fail_msg("message '%s' lacks '%s'", e.text, want[k]);
    part_free(&s);
    const int64_t big[1] = {PART_ID_MAX + 1};
    store_with_ids(&s, big, 1);
    assert_int_equal(part_check_ids(&s, "f.h5", 0, &e), ISPH_ERR);
    part_free(&s);
}

/* A checkpoint and a snapshot holding a negative id (as a crafted file would) are refused
 * on reading, with the file, the id and its row named; nothing is left in the store. */
static void test_readers_refuse_negative_particle_ids(void **state)
{
    (void)state;
    struct err_msg e = {{0}};
    const int64_t id[3] = {0, -3, 2};
    struct part_store s, r;
    store_with_ids(&s, id, 3);
    struct snap_attrs st;
    snap_attrs_init(&st);
    const char *ck = tu_tmp("negative_id_ckpt.h5"), *sn = tu_tmp("negative_id_snap.h5");
    if (snap_checkpoint_write(ck, &s, &st, MPI_COMM_WORLD, &e) != ISPH_OK) fail_msg("%s", e.text);
    if (snap_write(sn, &s, 0.5, 10, NULL, MPI_COMM_WORLD, &e) != ISPH_OK) fail_msg("%s", e.text);
    part_init(&r, 3);
    struct snap_attrs back;
    assert_int_equal(snap_checkpoint_read(ck, &r, &back, MPI_COMM_WORLD, &e), ISPH_ERR);
    report("checkpoint: %s", e.text);
    const char *want[] = {"negative_id_ckpt.h5", "id -3", "row 1", "allowed: 0 to"};
    for (int k = 0; k < 4; k++)
        if (!strstr(e.text, want[k])) fail_msg("message '%s' lacks '%s'", e.text, want[k]);
    assert_int_equal((int)r.n, 0);
    double t;
    assert_int_equal(snap_read(sn, &r, &t, NULL, MPI_COMM_WORLD, &e), ISPH_ERR);
    assert_non_null(strstr(e.text, "negative_id_snap.h5"));
    assert_non_null(strstr(e.text, "id -3"));
    assert_int_equal((int)r.n, 0);
    part_free(&s);
    part_free(&r);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_part_key_is_id_times_256_and_defined_for_any_id),
        cmocka_unit_test(test_part_check_ids_accepts_range_and_names_first_bad_row),
        cmocka_unit_test(test_readers_refuse_negative_particle_ids),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
