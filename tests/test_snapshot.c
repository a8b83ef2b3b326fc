/* test_snapshot.c - HDF5 snapshots, checkpoints, XDMF index and CSV log on one rank. */
#include "testutil.h"

#include <dirent.h>
#include <hdf5.h>
#include <math.h>
#include <mpi.h>
#include <sys/stat.h>
#include <unistd.h>

#include "csvlog.h"
#include "snapshot.h"

#define NPART 1000

static char dir[256]; /* scratch folder of this run */

static void path_in(char *out, size_t cap, const char *name)
{
    if ((size_t)snprintf(out, cap, "%s/%s", dir, name) >= cap) fail_msg("path too long");
}

/* A value with a different bit pattern for each (field, particle, component); includes
 * numbers that print badly (thirds, tiny, huge) so that any rounding would show. */
static double pattern(int f, int64_t id, int c)
{
    double v = (f + 1) * 1.0e3 + (double)id / 3.0 + c * 0.1 + sin((double)id) * 1e-9;
    if (id % 97 == 0) v = -v * 1e-300;
    if (id % 89 == 0) v = v * 1e300;
    return v;
}

/* n particles with ids id0.. and every field (F_OUT or not) set to a known pattern. */
static void fill_store(struct part_store *s, size_t n, int dim, int64_t id0)
{
    part_init(s, dim);
    const double zero[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++) part_add(s, zero, zero, 1000.0, 1e-3, id0 + (int64_t)i, 0);
    for (int f = 0; f < part_nfields; f++) {
        const struct part_field_desc *d = &part_fields[f];
        void *p = part_field_ptr(s, f);
        for (size_t i = 0; i < n; i++) {
            int64_t id = id0 + (int64_t)i;
            for (int c = 0; c < d->ncomp; c++) {
                size_t k = i * (size_t)d->ncomp + (size_t)c;
                if (strcmp(d->name, "id") == 0)
                    ((int64_t *)p)[k] = id + ((int64_t)1 << 40);
                else if (strcmp(d->name, "type") == 0)
                    ((int32_t *)p)[k] = (int32_t)(id % 2);
                else if (strcmp(d->name, "film") == 0)
                    ((int32_t *)p)[k] = (int32_t)((id / 2) % 2); /* a 0/1 flag */
                else if (strcmp(d->name, "wedge") == 0)
                    ((int32_t *)p)[k] = (int32_t)((id / 3) % 2); /* a 0/1 flag */
                else if (d->is_int)
                    fail_msg("new integer field %s: extend the test", d->name);
                else if (d->ncomp == 3 && c >= dim)
                    ((double *)p)[k] = 0.0;
                else
                    ((double *)p)[k] = pattern(f, id, c);
            }
        }
    }
}

/* Every field with flag equal byte for byte over the n owned particles. */
static void assert_fields_equal(const struct part_store *a, const struct part_store *b, unsigned flag)
{
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->dim, b->dim);
    for (int f = 0; f < part_nfields; f++) {
        const struct part_field_desc *d = &part_fields[f];
        if (!(d->flags & flag)) continue;
        size_t bytes = a->n * (size_t)d->ncomp * d->elem_size;
        if (bytes && memcmp(part_field_ptr(a, f), part_field_ptr(b, f), bytes) != 0)
            fail_msg("field %s differs after the round trip", d->name);
    }
}

static int count_tmp_files(void)
{
    DIR *dp = opendir(dir);
    assert_non_null(dp);
    int n = 0;
    struct dirent *de;
    while ((de = readdir(dp))) {
        size_t len = strlen(de->d_name);
        if (len > 4 && strcmp(de->d_name + len - 4, ".tmp") == 0) n++;
    }
    closedir(dp);
    return n;
}

static int file_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

/* Recursive removal of the scratch folder (only files and folders we created). */
static void rm_tree(const char *p)
{
    struct stat st;
    if (lstat(p, &st) != 0) return;
    if (S_ISDIR(st.st_mode)) {
        DIR *dp = opendir(p);
        struct dirent *de;
        while (dp && (de = readdir(dp))) {
            if (!strcmp(de->d_name, ".") || !strcmp(de->d_name, "..")) continue;
            char sub[1024];
            snprintf(sub, sizeof sub, "%s/%s", p, de->d_name);
            rm_tree(sub);
        }
        if (dp) closedir(dp);
        rmdir(p);
    } else {
        unlink(p);
    }
}

/* String attribute of an HDF5 object (variable-length, as the writer makes them). */
static void h5_attr_str(hid_t obj, const char *name, char *out, size_t cap)
{
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    assert_true(a >= 0);
    hid_t t = H5Aget_type(a);
    assert_true(H5Tis_variable_str(t) > 0);
    char *p = NULL;
    assert_true(H5Aread(a, t, &p) >= 0);
    snprintf(out, cap, "%s", p);
    H5free_memory(p);
    H5Tclose(t);
    H5Aclose(a);
}

static double h5_attr_double(hid_t obj, const char *name)
{
    double v = NAN;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0);
    H5Aclose(a);
    return v;
}

/* ------------------------------------------------------------------ snapshots */

static void test_snapshot_round_trip_is_bit_exact(void **state)
{
    (void)state;
    struct part_store s, r;
    struct err_msg e = {""};
    char p[512];
    path_in(p, sizeof p, "snap_0001.h5");
    fill_store(&s, NPART, 3, 0);
    assert_int_equal(snap_write(p, &s, 0.125, 42, NULL, MPI_COMM_WORLD, &e), ISPH_OK);

    part_init(&r, 2); /* dim comes from the file */
    double t = 0;
    long step = 0;
    if (snap_read(p, &r, &t, &step, MPI_COMM_WORLD, &e) != ISPH_OK) fail_msg("%s", e.text);
    assert_true(t == 0.125);
    assert_int_equal(step, 42);
    assert_fields_equal(&s, &r, F_OUT);
    /* not in a snapshot: part_add's defaults */
    assert_true(r.mass[0] == 0.0);
    assert_int_equal(count_tmp_files(), 0);
    part_free(&s);
    part_free(&r);
}

static void test_snapshot_has_units_descriptions_and_root_attributes(void **state)
{
    (void)state;
    struct part_store s;
    struct snap_attrs at;
    struct err_msg e = {""};
    char p[512], buf[256];
    path_in(p, sizeof p, "snap_attrs.h5");
    fill_store(&s, 10, 3, 100);
    snap_attrs_init(&at);
    assert_int_equal(snap_attrs_set(&at, "mass_injected", 1.5, "kg", &e), ISPH_OK);
    assert_int_equal(snap_attrs_set(&at, "mass_removed", 0.25, "kg", &e), ISPH_OK);
    assert_int_equal(snap_attrs_set(&at, "mass_injected", 2.5, "kg", &e), ISPH_OK); /* replace */
    assert_int_equal(at.n, 2);
    assert_int_equal(snap_write(p, &s, 3.0, 7, &at, MPI_COMM_WORLD, &e), ISPH_OK);

    hid_t fid = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(fid >= 0);
    assert_true(h5_attr_double(fid, "time") == 3.0);
    assert_true(h5_attr_double(fid, "step") == 7.0);
    assert_true(h5_attr_double(fid, "dim") == 3.0);
    assert_true(h5_attr_double(fid, "n_particles") == 10.0);
    assert_true(h5_attr_double(fid, "mass_injected") == 2.5);
    h5_attr_str(fid, "time_unit", buf, sizeof buf);
    assert_string_equal(buf, "s");
    h5_attr_str(fid, "mass_injected_unit", buf, sizeof buf);
    assert_string_equal(buf, "kg");
    int nout = 0;
    for (int f = 0; f < part_nfields; f++) {
        const struct part_field_desc *d = &part_fields[f];
        char name[128];
        snprintf(name, sizeof name, "/particles/%s", d->name);
        htri_t has = H5Lexists(fid, name, H5P_DEFAULT);
        assert_int_equal(has > 0, (d->flags & F_OUT) != 0);
        if (!has) continue;
        nout++;
        hid_t ds = H5Dopen2(fid, name, H5P_DEFAULT);
        assert_true(ds >= 0);
        h5_attr_str(ds, "unit", buf, sizeof buf);
        assert_string_equal(buf, d->unit);
        h5_attr_str(ds, "description", buf, sizeof buf);
        assert_string_equal(buf, d->desc);
        hid_t sp = H5Dget_space(ds);
        hsize_t dims[2] = {0, 0};
        int nd = H5Sget_simple_extent_dims(sp, dims, NULL);
        assert_int_equal(nd, d->ncomp == 1 ? 1 : 2);
        assert_int_equal(dims[0], 10);
        if (nd == 2) assert_int_equal(dims[1], d->ncomp);
        H5Sclose(sp);
        H5Dclose(ds);
    }
    assert_true(nout > 0);
    H5Fclose(fid);

    struct snap_attrs back;
    assert_int_equal(snap_read_attrs(p, &back, &e), ISPH_OK);
    assert_int_equal(back.n, 2); /* time and step are not user attributes */
    double v = 0;
    const char *unit = NULL;
    assert_int_equal(snap_attrs_get(&back, "mass_injected", &v, &unit, &e), ISPH_OK);
    assert_true(v == 2.5);
    assert_string_equal(unit, "kg");
    assert_int_equal(snap_attrs_get(&back, "mass_removed", &v, NULL, &e), ISPH_OK);
    assert_true(v == 0.25);
    assert_int_equal(snap_attrs_get(&back, "nothing", &v, NULL, &e), ISPH_ERR);
    part_free(&s);
}

static void test_snapshot_2d_writes_three_components_with_zero_third(void **state)
{
    (void)state;
    struct part_store s, r;
    struct err_msg e = {""};
    char p[512];
    path_in(p, sizeof p, "snap_2d.h5");
    fill_store(&s, 50, 2, 0);
    assert_int_equal(snap_write(p, &s, 0.0, 0, NULL, MPI_COMM_WORLD, &e), ISPH_OK);
    part_init(&r, 3);
    assert_int_equal(snap_read(p, &r, NULL, NULL, MPI_COMM_WORLD, &e), ISPH_OK);
    assert_int_equal(r.dim, 2);
    assert_fields_equal(&s, &r, F_OUT);
    for (size_t i = 0; i < r.n; i++) {
        assert_true(r.pos[3 * i + 2] == 0.0);
        assert_true(r.vel[3 * i + 2] == 0.0);
    }
    part_free(&s);
    part_free(&r);
}

static void test_snapshot_with_zero_particles_round_trips(void **state)
{
    (void)state;
    struct part_store s, r;
    struct err_msg e = {""};
    char p[512];
    path_in(p, sizeof p, "snap_empty.h5");
    part_init(&s, 3);
    if (snap_write(p, &s, 1.0, 1, NULL, MPI_COMM_WORLD, &e) != ISPH_OK) fail_msg("%s", e.text);
    fill_store(&r, 5, 3, 0); /* previous contents are replaced */
    if (snap_read(p, &r, NULL, NULL, MPI_COMM_WORLD, &e) != ISPH_OK) fail_msg("%s", e.text);
    assert_int_equal(r.n, 0);
    part_free(&s);
    part_free(&r);
}

static void test_snapshot_failure_names_file_and_leaves_nothing(void **state)
{
    (void)state;
    struct part_store s;
    struct err_msg e = {""};
    char p[512];
    path_in(p, sizeof p, "no_such_folder/snap.h5");
    fill_store(&s, 5, 3, 0);
    assert_int_equal(snap_write(p, &s, 0.0, 0, NULL, MPI_COMM_WORLD, &e), ISPH_ERR);
    report("error: %s", e.text);
    assert_non_null(strstr(e.text, p));
    assert_false(file_exists(p));

    path_in(p, sizeof p, "does_not_exist.h5");
    assert_int_equal(snap_read(p, &s, NULL, NULL, MPI_COMM_WORLD, &e), ISPH_ERR);
    report("error: %s", e.text);
    assert_non_null(strstr(e.text, "does_not_exist.h5"));
    assert_int_equal(s.n, 5); /* untouched */
    part_free(&s);
}

static void test_snapshot_rejects_reserved_and_invalid_attribute_names(void **state)
{
    (void)state;
    struct snap_attrs at;
    struct err_msg e = {""};
    struct part_store s;
    char p[512];
    snap_attrs_init(&at);
    assert_int_equal(snap_attrs_set(&at, "bad name", 1, "kg", &e), ISPH_ERR);
    assert_int_equal(snap_attrs_set(&at, "x_unit", 1, "kg", &e), ISPH_ERR);
    assert_int_equal(snap_attrs_set(&at, "9lives", 1, "", &e), ISPH_ERR);
    for (int k = 0; k < SNAP_MAX_ATTRS; k++) {
        char n[16];
        snprintf(n, sizeof n, "a%d", k);
        assert_int_equal(snap_attrs_set(&at, n, k, NULL, &e), ISPH_OK);
    }
    assert_int_equal(snap_attrs_set(&at, "one_more", 1, "", &e), ISPH_ERR);
    report("error: %s", e.text);

    snap_attrs_init(&at);
    assert_int_equal(snap_attrs_set(&at, "time", 1, "s", &e), ISPH_OK); /* fine in a checkpoint */
    part_init(&s, 3);
    path_in(p, sizeof p, "reserved.h5");
    assert_int_equal(snap_write(p, &s, 0.0, 0, &at, MPI_COMM_WORLD, &e), ISPH_ERR);
    report("error: %s", e.text);
    assert_non_null(strstr(e.text, "reserved"));
    assert_false(file_exists(p));
    part_free(&s);
}

/* ------------------------------------------------------------------ checkpoints */

static void make_state(struct snap_attrs *st, double t, long step)
{
    struct err_msg e;
    snap_attrs_init(st);
    assert_int_equal(snap_attrs_set(st, "time", t, "s", &e), ISPH_OK);
    assert_int_equal(snap_attrs_set(st, "step", (double)step, "1", &e), ISPH_OK);
    assert_int_equal(snap_attrs_set(st, "dt", 1.0 / 3.0 * 1e-4, "s", &e), ISPH_OK);
    assert_int_equal(snap_attrs_set(st, "mass_injected", 12.25, "kg", &e), ISPH_OK);
}

static void assert_state_equal(const struct snap_attrs *a, const struct snap_attrs *b)
{
    assert_int_equal(a->n, b->n);
    for (int k = 0; k < a->n; k++) {
        double v;
        const char *u;
        struct err_msg e;
        assert_int_equal(snap_attrs_get(b, a->a[k].name, &v, &u, &e), ISPH_OK);
        assert_memory_equal(&v, &a->a[k].value, sizeof v);
        assert_string_equal(u, a->a[k].unit);
    }
}

static void test_checkpoint_round_trip_restores_state_bit_exact(void **state)
{
    (void)state;
    struct part_store s, r;
    struct snap_attrs st, back;
    struct err_msg e = {""};
    char p[512];
    path_in(p, sizeof p, "ckpt.h5");
    fill_store(&s, NPART, 3, 5000);
    make_state(&st, 0.75, 1234);
    if (snap_checkpoint_write(p, &s, &st, MPI_COMM_WORLD, &e) != ISPH_OK) fail_msg("%s", e.text);
    part_init(&r, 3);
    if (snap_checkpoint_read(p, &r, &back, MPI_COMM_WORLD, &e) != ISPH_OK) fail_msg("%s", e.text);
    assert_fields_equal(&s, &r, F_CKPT);
    assert_state_equal(&st, &back);
    assert_int_equal(count_tmp_files(), 0);
    part_free(&s);
    part_free(&r);
}

static void test_checkpoint_interrupted_write_keeps_previous_readable(void **state)
{
    (void)state;
    struct part_store a, b, r;
    struct snap_attrs sa, sb, back;
    struct err_msg e = {""};
    char p[512], tmp[600];
    path_in(p, sizeof p, "ckpt_interrupt.h5");
    snprintf(tmp, sizeof tmp, "%s.tmp", p);
    fill_store(&a, 300, 3, 0);
    make_state(&sa, 1.0, 100);
    assert_int_equal(snap_checkpoint_write(p, &a, &sa, MPI_COMM_WORLD, &e), ISPH_OK);

    /* 1. a crash in the middle of the HDF5 write: truncated garbage in PATH.tmp */
    FILE *f = fopen(tmp, "w");
    assert_non_null(f);
    fputs("\x89HDF\r\n\x1a\n garbage, cut short", f);
    fclose(f);
    part_init(&r, 3);
    assert_int_equal(snap_checkpoint_read(p, &r, &back, MPI_COMM_WORLD, &e), ISPH_OK);
    assert_fields_equal(&a, &r, F_CKPT);
    assert_state_equal(&sa, &back);

    /* 2. a crash after the complete temporary file, before the rename */
    fill_store(&b, 400, 3, 10000);
    make_state(&sb, 2.0, 200);
    snap_test_crash_before_rename(1);
    assert_int_equal(snap_checkpoint_write(p, &b, &sb, MPI_COMM_WORLD, &e), ISPH_ERR);
    snap_test_crash_before_rename(0);
    report("error: %s", e.text);
    assert_true(file_exists(tmp));
    assert_int_equal(snap_checkpoint_read(p, &r, &back, MPI_COMM_WORLD, &e), ISPH_OK);
    assert_fields_equal(&a, &r, F_CKPT);
    assert_state_equal(&sa, &back);

    /* 3. the next write replaces the stale temporary and the checkpoint */
    assert_int_equal(snap_checkpoint_write(p, &b, &sb, MPI_COMM_WORLD, &e), ISPH_OK);
    assert_false(file_exists(tmp));
    assert_int_equal(snap_checkpoint_read(p, &r, &back, MPI_COMM_WORLD, &e), ISPH_OK);
    assert_fields_equal(&b, &r, F_CKPT);
    assert_state_equal(&sb, &back);
    part_free(&a);
    part_free(&b);
    part_free(&r);
}

static void test_checkpoint_read_rejects_a_snapshot(void **state)
{
    (void)state;
    struct part_store s;
    struct err_msg e = {""};
    char p[512];
    path_in(p, sizeof p, "not_a_ckpt.h5");
    fill_store(&s, 20, 3, 0);
    assert_int_equal(snap_write(p, &s, 0.0, 0, NULL, MPI_COMM_WORLD, &e), ISPH_OK);
    assert_int_equal(snap_checkpoint_read(p, &s, NULL, MPI_COMM_WORLD, &e), ISPH_ERR);
    report("error: %s", e.text);
    assert_non_null(strstr(e.text, "checkpoint"));
    assert_int_equal(s.n, 20);
    part_free(&s);
}

/* ------------------------------------------------------------------ XDMF */

static char *slurp(const char *p)
{
    FILE *f = fopen(p, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static int count_sub(const char *s, const char *sub)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, sub)); p += strlen(sub)) n++;
    return n;
}

static void test_xdmf_references_datasets_that_exist(void **state)
{
    (void)state;
    struct part_store s;
    struct err_msg e = {""};
    char sub[256], xmf[512], files[3][512];
    const long counts[3] = {30, 0, 45};
    const double times[3] = {0.0, 0.5, 1.0 / 3.0};
    path_in(sub, sizeof sub, "out");
    assert_int_equal(mkdir(sub, 0755), 0);
    path_in(xmf, sizeof xmf, "run.xmf");
    const char *names[3];
    for (int i = 0; i < 3; i++) {
        snprintf(files[i], sizeof files[i], "%s/./snap_%04d.h5", sub, i);
        names[i] = files[i];
        fill_store(&s, (size_t)counts[i], 3, 0);
        assert_int_equal(snap_write(files[i], &s, times[i], i, NULL, MPI_COMM_WORLD, &e), ISPH_OK);
        part_free(&s);
        /* rewritten after every snapshot, as the run does */
        if (snap_xdmf_write(xmf, names, times, counts, i + 1, 3, &e) != ISPH_OK) fail_msg("%s", e.text);
    }
    assert_int_equal(count_tmp_files(), 0);
    char *x = slurp(xmf);
    assert_non_null(strstr(x, "GridType=\"Collection\" CollectionType=\"Temporal\""));
    assert_int_equal(count_sub(x, "GridType=\"Uniform\""), 2); /* the empty file is left out */
    assert_int_equal(count_sub(x, "TopologyType=\"Polyvertex\""), 2);
    assert_int_equal(count_sub(x, "<Time Value=\""), 2);
    assert_non_null(strstr(x, "<Time Value=\"0.33333333333333331\"/>"));
    assert_non_null(strstr(x, "NumberOfElements=\"45\""));

    /* every "file:/dataset" reference: relative to the xmf folder, the dataset exists */
    int nref = 0;
    for (const char *p = x; (p = strstr(p, ":/particles/")); p++) {
        const char *start = p;
        while (start > x && start[-1] != '>') start--;
        const char *end = strchr(p, '<');
        assert_non_null(end);
        char file[512], dset[128], full[1024];
        snprintf(file, sizeof file, "%.*s", (int)(p - start), start);
        snprintf(dset, sizeof dset, "%.*s", (int)(end - p - 1), p + 1);
        assert_true(file[0] != '/'); /* relative */
        assert_true(strncmp(file, "out/snap_", 9) == 0);
        snprintf(full, sizeof full, "%s/%s", dir, file);
        hid_t fid = H5Fopen(full, H5F_ACC_RDONLY, H5P_DEFAULT);
        if (fid < 0) fail_msg("xmf references %s, which does not open", full);
        if (H5Lexists(fid, dset, H5P_DEFAULT) <= 0) fail_msg("%s has no %s", full, dset);
        H5Fclose(fid);
        nref++;
    }
    int nout = 0;
    for (int f = 0; f < part_nfields; f++) nout += (part_fields[f].flags & F_OUT) != 0;
    assert_int_equal(nref, 2 * nout); /* geometry plus one attribute per other field */
    free(x);
}

static void test_xdmf_paths_are_relative_to_its_folder(void **state)
{
    (void)state;
    struct err_msg e = {""};
    char a[512], xmf[512], h5[512];
    path_in(a, sizeof a, "a");
    assert_int_equal(mkdir(a, 0755), 0);
    path_in(xmf, sizeof xmf, "a/run.xmf");
    path_in(h5, sizeof h5, "b/../b/s.h5"); /* need not exist for the index */
    const char *names[1] = {h5};
    const double t[1] = {0};
    const long n[1] = {7};
    assert_int_equal(snap_xdmf_write(xmf, names, t, n, 1, 2, &e), ISPH_OK);
    char *x = slurp(xmf);
    assert_non_null(strstr(x, ">../b/s.h5:/particles/pos<"));
    assert_non_null(strstr(x, "<Information Name=\"dim\" Value=\"2\"/>"));
    free(x);
    assert_int_equal(snap_xdmf_write(xmf, names, t, n, 1, 4, &e), ISPH_ERR);
    path_in(xmf, sizeof xmf, "missing/run.xmf");
    assert_int_equal(snap_xdmf_write(xmf, names, t, n, 1, 3, &e), ISPH_ERR);
    report("error: %s", e.text);
}

/* ------------------------------------------------------------------ CSV */

static void test_csv_writes_header_units_and_flushed_rows(void **state)
{
    (void)state;
    struct csv_log c;
    struct err_msg e = {""};
    char p[512];
    path_in(p, sizeof p, "series.csv");
    const char *cols[3] = {"time", "mass_in", "capture"};
    const char *units[3] = {"s", "kg", NULL};
    assert_int_equal(csv_open(&c, p, cols, units, 3, 1, &e), ISPH_OK);
    const double r1[3] = {0.0, 1.0 / 3.0, 1e-20}, r2[3] = {0.5, 12345678901.0, -2.5};
    assert_int_equal(csv_row(&c, r1, &e), ISPH_OK);
    char *x = slurp(p); /* flushed: visible before close */
    assert_string_equal(x, "# inletsph time series\n# units: s,kg,\ntime,mass_in,capture\n"
                           "0,0.3333333333,1e-20\n");
    free(x);
    assert_int_equal(csv_row(&c, r2, &e), ISPH_OK);
    assert_int_equal(csv_close(&c, &e), ISPH_OK);
    assert_int_equal(csv_close(&c, &e), ISPH_OK); /* twice is harmless */
    x = slurp(p);
    assert_non_null(strstr(x, "\n0.5,1.23456789e+10,-2.5\n")); /* 10 digits */
    free(x);
    assert_int_equal(csv_row(&c, r2, &e), ISPH_ERR); /* after close */

    /* other ranks do nothing */
    path_in(p, sizeof p, "not_root.csv");
    assert_int_equal(csv_open(&c, p, cols, units, 3, 0, &e), ISPH_OK);
    assert_int_equal(csv_row(&c, r1, &e), ISPH_OK);
    assert_int_equal(csv_close(&c, &e), ISPH_OK);
    assert_false(file_exists(p));

    const char *bad[2] = {"time", "a,b"};
    assert_int_equal(csv_open(&c, p, bad, NULL, 2, 1, &e), ISPH_ERR);
    report("error: %s", e.text);
    path_in(p, sizeof p, "missing/series.csv");
    assert_int_equal(csv_open(&c, p, cols, NULL, 3, 1, &e), ISPH_ERR);
    report("error: %s", e.text);
}

/* ------------------------------------------------------------------ main */

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/inletsph_test_snapshot_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    if (getenv("ISPH_KEEP_TEST_OUTPUT"))
        printf("output kept in %s\n", dir);
    else
        rm_tree(dir);
    return 0;
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_snapshot_round_trip_is_bit_exact),
        cmocka_unit_test(test_snapshot_has_units_descriptions_and_root_attributes),
        cmocka_unit_test(test_snapshot_2d_writes_three_components_with_zero_third),
        cmocka_unit_test(test_snapshot_with_zero_particles_round_trips),
        cmocka_unit_test(test_snapshot_failure_names_file_and_leaves_nothing),
        cmocka_unit_test(test_snapshot_rejects_reserved_and_invalid_attribute_names),
        cmocka_unit_test(test_checkpoint_round_trip_restores_state_bit_exact),
        cmocka_unit_test(test_checkpoint_interrupted_write_keeps_previous_readable),
        cmocka_unit_test(test_checkpoint_read_rejects_a_snapshot),
        cmocka_unit_test(test_xdmf_references_datasets_that_exist),
        cmocka_unit_test(test_xdmf_paths_are_relative_to_its_folder),
        cmocka_unit_test(test_csv_writes_header_units_and_flushed_rows),
    };
    int fails = cmocka_run_group_tests(tests, setup, teardown);
    MPI_Finalize();
    return fails;
}
