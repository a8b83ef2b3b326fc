/* The physics validations' shared main, scene helpers and RESULT lines (validate_util.h). */
#include "validate_util.h"

#define VU_MAX_OV 64

static char vu_name[128] = "validate";
static char vu_env_buf[2048];
static const char *vu_env_ov[VU_MAX_OV];
static int vu_env_nov;

/* studies: INLETSPH_P="section.key=value;..." adds overrides after the test's own */
static void vu_read_env_overrides(void)
{
    const char *env = getenv("INLETSPH_P");
    if (!env) return;
    snprintf(vu_env_buf, sizeof vu_env_buf, "%s", env);
    for (char *t = strtok(vu_env_buf, ";"); t && vu_env_nov < VU_MAX_OV; t = strtok(NULL, ";"))
        vu_env_ov[vu_env_nov++] = t;
}

int vu_main(int argc, char **argv, const struct CMUnitTest *tests, size_t ntests)
{
    MPI_Init(&argc, &argv);
    const char *slash = argc > 0 ? strrchr(argv[0], '/') : NULL;
    if (argc > 0) snprintf(vu_name, sizeof vu_name, "%s", slash ? slash + 1 : argv[0]);
    vu_read_env_overrides();
    /* the group's name is the one cmocka_run_group_tests(tests, ...) prints */
    int rc = _cmocka_run_group_tests("tests", tests, ntests, NULL, NULL);
    MPI_Finalize();
    return rc;
}

void vu_load(struct scene *sc, const char *path, const char *const *ov, int nov)
{
    struct err_msg e = {{0}};
    const char *all[VU_MAX_OV];
    int n = 0;
    for (int i = 0; i < nov && n < VU_MAX_OV; i++) all[n++] = ov[i];
    for (int i = 0; i < vu_env_nov && n < VU_MAX_OV; i++) all[n++] = vu_env_ov[i];
    int rc = scene_load(sc, path, all, n, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
}

void vu_setup(struct sim *m, const struct scene *sc)
{
    struct err_msg e = {{0}};
    int rc = sim_setup(m, sc, MPI_COMM_WORLD, &e);
    if (rc != ISPH_OK) fprintf(stderr, "%s\n", e.text);
    assert_int_equal(rc, ISPH_OK);
}

long vu_run_to(struct sim *m, double t)
{
    long pen = 0;
    m->t_stop = t;
    while (m->t < t) {
        int rc = sim_step(m);
        if (rc != ISPH_OK) fprintf(stderr, "%s\n", m->why);
        assert_int_equal(rc, ISPH_OK);
        pen += m->ws.penetrations;
    }
    return pen;
}

int vu_read_csv(const char *path, const char *key, int ncol, double *out, int maxrow)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        fail();
    }
    char line[1024];
    int rows = 0, header = 1;
    while (fgets(line, sizeof line, f) && rows < maxrow) {
        if (line[0] == '#') continue;
        if (header) {
            header = 0;
            continue;
        }
        char *p = line;
        if (key) {
            char *comma = strchr(p, ',');
            if (!comma) continue;
            *comma = '\0';
            char *k = p;
            if (*k == '"') k++;
            if (strncmp(k, key, strlen(key)) != 0 || (k[strlen(key)] != '\0' && k[strlen(key)] != '"'))
                continue;
            p = comma + 1;
        }
        for (int c = 0; c < ncol; c++) {
            char *end;
            double v = strtod(p, &end);
            if (end == p) v = strncmp(p, "inf", 3) == 0 ? INFINITY : NAN;
            out[rows * ncol + c] = v;
            p = strchr(p, ',');
            if (!p) break;
            p++;
        }
        rows++;
    }
    fclose(f);
    return rows;
}

/* A number as the RESULT lines write it: integers in full (particle counts), others to 6
 * significant digits. */
static void vu_format(char *buf, size_t n, double v)
{
    if (v == floor(v) && fabs(v) < 1e15)
        snprintf(buf, n, "%.0f", v);
    else
        snprintf(buf, n, "%.6g", v);
}

int vu_check(double value, enum vu_op op, double limit, const char *unit, const char *fmt, ...)
{
    static const char *const band[] = {"<", "<=", ">", ">=", "=", "report"};
    const int pass = op == VU_LT   ? value < limit
                     : op == VU_LE ? value <= limit
                     : op == VU_GT ? value > limit
                     : op == VU_GE ? value >= limit
                     : op == VU_EQ ? value == limit
                                   : 1;
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank != 0) return pass;
    char q[160], v[32], l[32] = "";
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(q, sizeof q, fmt, ap);
    va_end(ap);
    vu_format(v, sizeof v, value);
    if (op != VU_REPORT) vu_format(l, sizeof l, limit);
    printf("RESULT %s %s %s band=%s%s unit=%s pass=%d\n", vu_name, q, v, band[op], l, unit, pass);
    fflush(stdout);
    return pass;
}
