/* test_decomp.c - the slab map on one process, for N ranks (as `--check -n N` makes it):
 * contiguous parts, the least possible heaviest part, and no rank left without work while
 * there are loaded slabs for all. */
#include <mpi.h>

#include "decomp.h"
#include "testutil.h"

/* A map of ns slabs of width 1 m along x for np ranks from the load per slab; returns the
 * load of each rank in pl (np entries) and checks that each rank's slabs are one
 * contiguous run (METIS or the chain split, whichever is better, may number them in any
 * order). */
static void map_slabs(const double *load, int ns, int np, double *pl)
{
    struct decomp d;
    decomp_init(&d, MPI_COMM_SELF, 2, (double[3]){0, 0, 0}, (double[3]){ns, 1, 1}, 0, -1, 1.0, 0.1);
    d.nranks = np; /* partitioned for np parts on this one process, as sizing.c does */
    decomp_partition(&d, load);
    assert_int_equal(d.nc, 1);
    int *seen = test_calloc((size_t)np, sizeof *seen);
    for (int p = 0; p < np; p++) pl[p] = 0.0;
    for (int i = 0; i < ns; i++) {
        const int p = d.part[i];
        assert_true(p >= 0 && p < np);
        if (i == 0 || p != d.part[i - 1]) { /* a new run: its rank must not have had one */
            assert_false(seen[p]);
            seen[p] = 1;
        }
        pl[p] += load[i];
    }
    test_free(seen);
    decomp_free(&d);
}

/* One slab holding more than the mean (a ponded inlet on a long street): its load sets the
 * heaviest part, and every other rank must still get some of the rest. 50 slabs of 1 and
 * one of 40 in the middle, on 10 ranks: the heaviest part is 40 (the slab alone, the least
 * any split can do); a greedy fill to that cap alone would use 3 ranks and leave 7 empty. */
static void test_decomp_heavy_slab_leaves_no_rank_empty(void **state)
{
    (void)state;
    enum { NS = 51, NP = 10 };
    double load[NS], pl[NP], mx = 0.0;
    for (int i = 0; i < NS; i++) load[i] = i == 25 ? 40.0 : 1.0;
    map_slabs(load, NS, NP, pl);
    int empty = 0;
    for (int p = 0; p < NP; p++) {
        empty += pl[p] <= 0.0;
        mx = pl[p] > mx ? pl[p] : mx;
    }
    report("heaviest part %g (least possible 40), %d of %d ranks empty", mx, empty, NP);
    assert_int_equal(empty, 0);
    assert_true(mx == 40.0);
}

/* Fewer loaded slabs than ranks (dry slabs around 3 wet ones, 5 ranks): each wet slab on a
 * rank of its own, the rest empty, and no crash. */
static void test_decomp_fewer_loaded_slabs_than_ranks(void **state)
{
    (void)state;
    enum { NS = 12, NP = 5 };
    double load[NS] = {0, 0, 3, 0, 0, 2, 0, 0, 0, 4, 0, 0}, pl[NP], mx = 0.0;
    map_slabs(load, NS, NP, pl);
    int loaded = 0;
    for (int p = 0; p < NP; p++) {
        loaded += pl[p] > 0.0;
        mx = pl[p] > mx ? pl[p] : mx;
    }
    assert_int_equal(loaded, 3);
    assert_true(mx == 4.0);
}

/* Uniform slabs divide evenly: 40 slabs of 1 on 8 ranks are 5 each. */
static void test_decomp_uniform_slabs_divide_evenly(void **state)
{
    (void)state;
    enum { NS = 40, NP = 8 };
    double load[NS], pl[NP];
    for (int i = 0; i < NS; i++) load[i] = 1.0;
    map_slabs(load, NS, NP, pl);
    for (int p = 0; p < NP; p++) assert_true(pl[p] == 5.0);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_decomp_heavy_slab_leaves_no_rank_empty),
        cmocka_unit_test(test_decomp_fewer_loaded_slabs_than_ranks),
        cmocka_unit_test(test_decomp_uniform_slabs_divide_evenly),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    MPI_Finalize();
    return rc;
}
