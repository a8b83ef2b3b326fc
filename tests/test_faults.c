/* Faults of the disk and of the files a run reads, through ./inletsph: a full disk while a
 * snapshot, a checkpoint, a series row or a frame is written ends every rank with exit 1
 * and a message saying what failed and why, within a bounded time, leaves no *.tmp, and
 * leaves every file written before byte for byte as it was; a checkpoint with damaged data
 * or a crafted attribute is refused with a message naming the file and the dataset or
 * attribute; an over-long -o keeps the reason in its message.
 * The full disk is the shim tests/bin/libfullfs.so (LD_PRELOAD, no privileges) and, where
 * mounting is permitted (root), a real 300 kB tmpfs; without it those cases are skipped. */
#include "testutil.h"

#include <errno.h>
#include <hdf5.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include "snapshot.h"

#define SCENE "tests/scenes/hydrostatic_2d.ini"
/* the run before the fault: t_end 0.01 s, snapshots every 0.005 s, checkpoint at the end */
#define FIRST "-q -P time.t_end=0.01 -P output.snapshot_dt=0.005 -P render.dt=0.005 " SCENE

static char out[16384];

static int sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int sh(const char *fmt, ...)
{
    char cmd[1300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    return tu_run(cmd, out, sizeof out);
}

/* The run before the fault into $ISPH_TMP/name, and what it left: the digest of every file
 * but the series (name.md5) and the series itself (name.csv). params.ini is left out: every
 * run, a restart too, writes its own. */
static void first_run(const char *name)
{
    int rc = sh("rm -rf $ISPH_TMP/%s && ./inletsph -o $ISPH_TMP/%s " FIRST " && cd $ISPH_TMP/%s && "
                "find . -type f ! -name series.csv ! -name params.ini | sort | xargs md5sum > ../%s.md5 && "
                "cp series.csv ../%s.csv",
                name, name, name, name, name);
    if (rc != 0) printf("%s", out);
    assert_int_equal(rc, 0);
}

/* Restart the first run with `more` (keys) into the same folder on `ranks` ranks (0: without
 * mpirun), under `env` (the shim's variables, or nothing): every rank must exit 1 within
 * 60 s with `needle` in the message; no *.tmp left; the files of the first run as they were
 * and its series rows still at the head of series.csv, which ends with a whole line. */
static void fails_cleanly(const char *name, int ranks, const char *env, const char *more, const char *needle)
{
    char launch[256] = "timeout 60";
    if (ranks > 0)
        snprintf(launch, sizeof launch, "timeout 60 mpirun -n %d --oversubscribe%s", ranks,
                 env[0] ? " -x LD_PRELOAD -x ISPH_FULL_DIR -x ISPH_FULL_BYTES" : "");
    int rc = sh(
        "%s %s sh -c './inletsph -q -o $ISPH_TMP/%s --restart $ISPH_TMP/%s/checkpoint.h5 -P time.t_end=0.05 "
        "%s " SCENE "; echo \"rank ${OMPI_COMM_WORLD_RANK:-0} exit $?\"'",
        env, launch, name, name, more);
    printf("    %s on %d rank(s), %s:\n%s", name, ranks, more, out);
    assert_int_equal(rc, 0); /* the shell ran (each rank's status is in its line) */
    for (int r = 0; r < (ranks ? ranks : 1); r++) {
        char want[64];
        snprintf(want, sizeof want, "rank %d exit 1", r);
        if (!strstr(out, want)) fail_msg("'%s' not in the output", want);
    }
    if (!strstr(out, needle)) fail_msg("'%s' not in the output", needle);
    assert_int_equal(sh("test -z \"$(find $ISPH_TMP/%s/ -name '*.tmp')\"", name), 0);
    assert_int_equal(sh("cd $ISPH_TMP/%s && md5sum --quiet -c ../%s.md5", name, name), 0);
    assert_int_equal(sh("cmp -n $(stat -c %%s $ISPH_TMP/%s.csv) $ISPH_TMP/%s.csv $ISPH_TMP/%s/series.csv",
                        name, name, name),
                     0);
    assert_int_equal(
        sh("test \"$(tail -c 1 $ISPH_TMP/%s/series.csv | od -An -c | tr -d ' ')\" = '\\n'", name), 0);
}

/* The shim's disk: what the first run left plus `room` bytes. */
static void shim_env(char *env, size_t cap, const char *name, long room)
{
    char cwd[256];
    assert_non_null(getcwd(cwd, sizeof cwd));
    assert_int_equal(sh("du -B1 -s $ISPH_TMP/%s | cut -f1", name), 0);
    snprintf(env, cap, "LD_PRELOAD=%s/tests/bin/libfullfs.so ISPH_FULL_DIR=$ISPH_TMP/%s ISPH_FULL_BYTES=%ld",
             cwd, name, atol(out) + room);
}

/* One fault on 1 and 2 ranks: the disk full `room` bytes after the first run's files. */
static void full_disk(const char *name, long room, const char *more, const char *needle)
{
    char env[512];
    for (int ranks = 0; ranks <= 2; ranks += 2) {
        first_run(name);
        shim_env(env, sizeof env, name, room);
        fails_cleanly(name, ranks, env, more, needle);
    }
}

static void test_full_disk_on_a_snapshot_ends_every_rank_cleanly(void **st)
{
    /* the disk fills in the particles' data, then in the metadata written at close */
    full_disk("isph_fd_snap", 100000, "-P output.snapshot_dt=0.005", "No space left on device");
    full_disk("isph_fd_snap", 145000, "-P output.snapshot_dt=0.005", "snap_000000141.h5");
}

static void test_full_disk_on_a_checkpoint_keeps_the_previous_one(void **st)
{
    full_disk("isph_fd_ckpt", 225000, "-P output.snapshot_dt=0 -P output.checkpoint_dt=0.005",
              "No space left on device");
}

static void test_full_disk_on_the_series_leaves_no_half_row(void **st)
{
    full_disk("isph_fd_csv", 0, "-P output.snapshot_dt=0 -P output.csv_dt=0.0002", "series.csv: ");
}

static void test_full_disk_on_a_frame_ends_cleanly(void **st)
{
    full_disk("isph_fd_png", 8000, "-P output.snapshot_dt=0 -P render.dt=0.002", "frames/side_");
}

/* A real small file system: the first run is copied into a fresh tmpfs with `room` bytes
 * to spare, then restarted there. Skipped (not passed) where mounting is not permitted. */
static char mounted[600]; /* the tmpfs mounted now, unmounted by tmpfs_teardown */

static int tmpfs_teardown(void **st)
{
    if (mounted[0] && umount(mounted) != 0 && umount2(mounted, MNT_DETACH) != 0)
        fprintf(stderr, "cannot unmount %s: %s\n", mounted, strerror(errno));
    mounted[0] = '\0';
    return 0;
}

static void tmpfs_full(const char *name, long room, const char *more, const char *needle)
{
    for (int ranks = 0; ranks <= 2; ranks += 2) {
        first_run(name);
        snprintf(mounted, sizeof mounted, "%s/%s_fs", tu_tmpdir(), name);
        mkdir(mounted, 0755);
        assert_int_equal(sh("du -B1 -s $ISPH_TMP/%s | cut -f1", name), 0);
        char opt[64];
        snprintf(opt, sizeof opt, "size=%ld", (atol(out) + room + 4095) / 4096 * 4096);
        if (mount("tmpfs", mounted, "tmpfs", 0, opt) != 0) {
            printf("    SKIPPED: cannot mount a tmpfs at %s (%s): needs root\n", mounted, strerror(errno));
            mounted[0] = '\0';
            skip();
        }
        assert_int_equal(sh("cp -a $ISPH_TMP/%s/. %s/ && rm -rf $ISPH_TMP/%s && ln -s %s $ISPH_TMP/%s", name,
                            mounted, name, mounted, name),
                         0);
        fails_cleanly(name, ranks, "", more, needle);
        assert_int_equal(sh("rm -f $ISPH_TMP/%s", name), 0);
        tmpfs_teardown(NULL);
    }
}

static void test_full_tmpfs_ends_every_rank_cleanly(void **st)
{
    tmpfs_full("isph_tf_snap", 145000, "-P output.snapshot_dt=0.005", "No space left on device");
    tmpfs_full("isph_tf_csv", 0, "-P output.snapshot_dt=0 -P output.csv_dt=0.0002", "series.csv: ");
    tmpfs_full("isph_tf_png", 8000, "-P output.snapshot_dt=0 -P render.dt=0.002", "frames/side_");
}

/* ------------------------------------------------------------------ damaged checkpoints */

/* Flip a byte in the middle of the data of dataset ds of file p (HDF5's own address of its
 * storage: the contiguous offset, or the first chunk's). */
static void flip_data_byte(const char *p, const char *ds)
{
    hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t d = H5Dopen2(f, ds, H5P_DEFAULT);
    assert_true(d >= 0);
    haddr_t off = H5Dget_offset(d);
    hsize_t size = H5Dget_storage_size(d);
    if (off == HADDR_UNDEF) {
        hid_t sp = H5Dget_space(d);
        unsigned mask;
        hsize_t coords[2];
        assert_true(H5Dget_chunk_info(d, sp, 0, coords, &mask, &off, &size) >= 0);
        H5Sclose(sp);
    }
    H5Dclose(d);
    H5Fclose(f);
    assert_true(size > 0);
    FILE *fp = fopen(p, "r+b");
    assert_non_null(fp);
    long at = (long)off + (long)size / 2;
    assert_int_equal(fseek(fp, at, SEEK_SET), 0);
    int c = fgetc(fp);
    assert_int_equal(fseek(fp, at, SEEK_SET), 0);
    fputc(c ^ 0x5a, fp);
    fclose(fp);
}

static herr_t list_cb(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    char(*names)[64] = data;
    int k = 0;
    while (names[k][0]) k++;
    if (k < 31) snprintf(names[k], sizeof names[k], "%s", name);
    return 0;
}

static void test_damaged_checkpoint_data_is_refused(void **st)
{
    first_run("isph_bad_data");
    char ck[512], names[32][64];
    memset(names, 0, sizeof names);
    snprintf(ck, sizeof ck, "%s/isph_bad_data/checkpoint.h5", tu_tmpdir());
    hid_t f = H5Fopen(ck, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_true(H5Literate_by_name(f, "/particles", H5_INDEX_NAME, H5_ITER_INC, NULL, list_cb, names,
                                   H5P_DEFAULT) >= 0);
    H5Fclose(f);
    int refused = 0, n = 0;
    for (; n < 32 && names[n][0]; n++) {
        char bad[600], ds[96];
        snprintf(bad, sizeof bad, "%.256s/isph_bad_data/bad_%.63s.h5", tu_tmpdir(), names[n]);
        snprintf(ds, sizeof ds, "/particles/%.63s", names[n]);
        assert_int_equal(sh("cp %s %s", ck, bad), 0);
        flip_data_byte(bad, ds);
        int rc = sh(
            "timeout 60 ./inletsph -q -o $ISPH_TMP/isph_bad_run --restart %s -P time.t_end=0.01 " SCENE, bad);
        const int ok = rc == 1 && strstr(out, bad) && strstr(out, ds);
        printf("    %-22s exit %d%s", ds, rc, ok ? ": refused\n" : "\n");
        if (!ok) printf("%s", out);
        refused += ok;
    }
    report("%d of %d checkpoints with a flipped data byte refused", refused, n);
    assert_true(n >= 10);
    assert_int_equal(refused, n);
}

/* ------------------------------------------------------------------ crafted attributes */

/* Replace the root attribute name of file p by one of type t and nel elements (0: scalar),
 * every element the string s (or the integer 7 when t is an integer type). */
static void craft_attr(const char *p, const char *name, hid_t t, hsize_t nel, const char *s)
{
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    if (H5Aexists(f, name) > 0) assert_true(H5Adelete(f, name) >= 0);
    hid_t sp = nel ? H5Screate_simple(1, &nel, NULL) : H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    const size_t n = nel ? nel : 1, sz = H5Tget_size(t);
    const int vl = H5Tis_variable_str(t) > 0, str = H5Tget_class(t) == H5T_STRING;
    char *buf = calloc(n, vl ? sizeof(char *) : sz);
    for (size_t i = 0; i < n; i++) {
        if (vl)
            ((const char **)buf)[i] = s;
        else if (str)
            strncpy(buf + i * sz, s, sz);
        else
            ((int *)buf)[i] = 7;
    }
    assert_true(H5Awrite(a, t, buf) >= 0);
    free(buf);
    H5Aclose(a);
    H5Sclose(sp);
    H5Fclose(f);
}

static hid_t str_type(size_t size)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, size);
    return t;
}

/* Each crafted copy of the checkpoint: read in this process (so that make asan watches the
 * reader) and restarted from, both refused with a message naming the file and attribute. */
static void test_crafted_attributes_are_refused(void **st)
{
    first_run("isph_craft");
    char ck[512], bad[600];
    snprintf(ck, sizeof ck, "%s/isph_craft/checkpoint.h5", tu_tmpdir());
    snprintf(bad, sizeof bad, "%s/isph_craft/crafted.h5", tu_tmpdir());
    const char *fmt = "inletsph checkpoint";
    struct {
        const char *attr;
        hid_t type;
        hsize_t nel;
        const char *s;
    } c[] = {
        {"format", str_type(H5T_VARIABLE), 1000, fmt}, /* many strings where one is read */
        {"format", str_type(32), 500, fmt},
        {"format", H5T_NATIVE_INT, 0, NULL}, /* not a string */
        {"format", str_type(16384), 0, fmt}, /* longer than any format name */
        {"time_unit", str_type(H5T_VARIABLE), 1000, "s"},
        {"time_unit", str_type(64), 16, "s"},
    };
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        assert_int_equal(sh("cp %s %s", ck, bad), 0);
        craft_attr(bad, c[k].attr, c[k].type, c[k].nel, c[k].s);
        struct snap_attrs a;
        struct err_msg e = {""};
        int rc = snap_read_attrs(bad, &a, &e);
        printf("    %s (%zu elements): %s\n", c[k].attr, (size_t)c[k].nel, rc == ISPH_OK ? "read" : e.text);
        assert_int_equal(rc, ISPH_ERR);
        assert_non_null(strstr(e.text, bad));
        assert_non_null(strstr(e.text, c[k].attr));
        rc = sh("timeout 60 ./inletsph -q -o $ISPH_TMP/isph_craft_run --restart %s -P time.t_end=0.01 " SCENE,
                bad);
        printf("    restart: exit %d\n%s", rc, out);
        assert_int_equal(rc, 1);
        assert_non_null(strstr(out, c[k].attr));
    }
}

/* ------------------------------------------------------------------ messages */

/* A checkpoint without one of the scene's state attributes: the message says which. */
static void test_checkpoint_of_another_scene_names_what_is_missing(void **st)
{
    first_run("isph_other");
    char bad[600];
    snprintf(bad, sizeof bad, "%s/isph_other/other.h5", tu_tmpdir());
    assert_int_equal(sh("cp $ISPH_TMP/isph_other/checkpoint.h5 %s", bad), 0);
    hid_t f = H5Fopen(bad, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0 && H5Adelete(f, "n_left") >= 0 && H5Adelete(f, "n_left_unit") >= 0);
    H5Fclose(f);
    /* t_end after the checkpoint's time, so that the state is what the restart refuses */
    int rc = sh("timeout 60 ./inletsph -q -o $ISPH_TMP/isph_other_run --restart %s -P time.t_end=0.02 " SCENE,
                bad);
    printf("    exit %d\n%s", rc, out);
    assert_int_equal(rc, 1);
    char want[700];
    snprintf(want, sizeof want, "%s: not a checkpoint of this scene (attribute 'n_left' missing)", bad);
    assert_non_null(strstr(out, want));
}

/* A path of about 1 100 characters: the message still says what failed and why. */
static void test_long_output_path_keeps_the_reason(void **st)
{
    int rc = sh("p=$ISPH_TMP/long; for i in $(seq 18); do p=$p/$(printf '%%060d' $i); done; "
                "./inletsph -q -o $p -P time.t_end=0.001 " SCENE);
    printf("    exit %d\n%s", rc, out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(out, "too long"));
    assert_non_null(strstr(out, "000018"));
    /* about 1 000 characters under a file, not a folder: the reason is the system's */
    rc = sh("touch $ISPH_TMP/plain && p=$ISPH_TMP/plain; for i in $(seq 16); do p=$p/$(printf '%%060d' $i); "
            "done; "
            "./inletsph -q -o $p -P time.t_end=0.001 " SCENE);
    printf("    exit %d\n%s", rc, out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(out, "Not a directory"));
    /* 400 characters that can be written: the run works (MPI-IO takes the long name) */
    rc = sh("p=$ISPH_TMP/ok; for i in $(seq 6); do p=$p/$(printf '%%060d' $i); done; "
            "./inletsph -q -o $p -P time.t_end=0.001 " SCENE " && ls $p/snap_000000000.h5");
    printf("    exit %d\n%s", rc, out);
    assert_int_equal(rc, 0);
}

int main(void)
{
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_disk_on_a_snapshot_ends_every_rank_cleanly),
        cmocka_unit_test(test_full_disk_on_a_checkpoint_keeps_the_previous_one),
        cmocka_unit_test(test_full_disk_on_the_series_leaves_no_half_row),
        cmocka_unit_test(test_full_disk_on_a_frame_ends_cleanly),
        cmocka_unit_test_teardown(test_full_tmpfs_ends_every_rank_cleanly, tmpfs_teardown),
        cmocka_unit_test(test_damaged_checkpoint_data_is_refused),
        cmocka_unit_test(test_crafted_attributes_are_refused),
        cmocka_unit_test(test_checkpoint_of_another_scene_names_what_is_missing),
        cmocka_unit_test(test_long_output_path_keeps_the_reason),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
