/* Link cells and neighbour lists: the lists equal an O(N^2) search on random particles
 * (owned and ghosts), in 2-D and 3-D, and sorting by cell keeps every particle. */
#include <math.h>
#include <mpi.h>

#include "cells.h"
#include "testutil.h"

static void fill_random(struct part_store *s, int dim, size_t n, size_t nghost, double L)
{
    part_init(s, dim);
    srand(11 + dim);
    for (size_t i = 0; i < n; i++) {
        double x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
        for (int k = 0; k < dim; k++) x[k] = L * rand() / (double)RAND_MAX;
        part_add(s, x, v, 1000.0, 1.0, (int64_t)i, PT_FLUID);
    }
    for (size_t g = 0; g < nghost; g++) {
        size_t src = (size_t)rand() % n;
        size_t gi = part_add_ghost(s, src, GK_PERIODIC, 8);
        for (int k = 0; k < dim; k++) s->pos[3 * gi + k] += 0.3 * L * (rand() / (double)RAND_MAX - 0.5);
    }
}

static void check_lists(int dim)
{
    struct part_store s;
    const double L = 1.0, R = 0.07;
    fill_random(&s, dim, dim == 2 ? 3000 : 4000, 500, L);
    struct cells c;
    struct nlist l;
    cells_init(&c, dim);
    nlist_init(&l);
    cells_build(&c, &s, R);
    nlist_build(&l, &c, &s, R);
    const size_t nall = s.n + s.n_ghost;
    long total = 0;
    for (size_t i = 0; i < s.n; i++) {
        /* brute force set */
        long cnt = 0;
        for (size_t j = 0; j < nall; j++) {
            if (j == i) continue;
            double d2 = 0;
            for (int k = 0; k < 3; k++) d2 += pow(s.pos[3 * i + k] - s.pos[3 * j + k], 2);
            if (d2 < R * R) {
                cnt++;
                int found = 0;
                for (size_t q = l.start[i]; q < l.start[i + 1]; q++)
                    if ((size_t)l.nbr[q] == j) found = 1;
                if (!found) fail_msg("particle %zu: neighbour %zu missing", i, j);
            }
        }
        assert_int_equal((long)(l.start[i + 1] - l.start[i]), cnt);
        total += cnt;
    }
    report("%d-D: %zu owned + %zu ghosts, %ld pairs, %.1f neighbours each: equal to O(N^2)", dim, s.n,
           s.n_ghost, total, nlist_mean(&l));
    cells_free(&c);
    nlist_free(&l);
    part_free(&s);
}

static void test_neighbour_lists_equal_brute_force_2d(void **st) { check_lists(2); }
static void test_neighbour_lists_equal_brute_force_3d(void **st) { check_lists(3); }

static void test_sort_by_cell_keeps_every_particle(void **st)
{
    struct part_store s;
    fill_random(&s, 3, 5000, 0, 1.0);
    struct cells c;
    cells_init(&c, 3);
    cells_sort_owned(&c, &s, 0.05);
    unsigned char *seen = calloc(5000, 1);
    long prev = -1;
    int sorted = 1;
    for (size_t i = 0; i < s.n; i++) {
        seen[s.id[i]]++;
        /* cell keys must be non-decreasing after the sort */
        long key = 0;
        for (int k = 2; k >= 0; k--) {
            int ik = (int)((s.pos[3 * i + k] - c.lo[k]) / c.size);
            key = key * c.nc[k] + ik;
        }
        if (key < prev) sorted = 0;
        prev = key;
    }
    for (int i = 0; i < 5000; i++) assert_int_equal(seen[i], 1);
    assert_true(sorted);
    free(seen);
    cells_free(&c);
    part_free(&s);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_neighbour_lists_equal_brute_force_2d),
        cmocka_unit_test(test_neighbour_lists_equal_brute_force_3d),
        cmocka_unit_test(test_sort_by_cell_keeps_every_particle),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
