/* main.c - the inletsph command line. */
#include <math.h>
#include <mpi.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "estimate.h"
#include "run.h"
#include "scene.h"
#include "sizing.h"
#include "version.h"

#define MAX_OVERRIDES 256

static void usage(FILE *f)
{
    fprintf(f, "usage: inletsph [options] SCENE.ini\n"
               "       mpirun -n N inletsph [options] SCENE.ini\n"
               "Storm water over streets and through drain inlets, by SPH (WCSPH + Smagorinsky +\n"
               "log-law wall function, Nakayama, Tan & Tan).\n\n"
               "options:\n"
               "  -h, --help              this text\n"
               "  -V, --version           version and build\n"
               "  --check                 parse and build the scene, print particle and\n"
               "                          boundary-point counts and the memory estimate, run nothing\n"
               "  --check -n N[,N...]     per rank for N ranks: particles, halo, messages, memory\n"
               "  --max-memory BYTES      refuse a scene whose estimate exceeds BYTES per node\n"
               "                          (suffixes k, M, G, T; default: the node's physical memory)\n"
               "  -o DIR                  output folder (default out/<scene name>)\n"
               "  -P section.key=value    override a scene key (objects: kind.NAME.key=value);\n"
               "                          may be repeated\n"
               "  -q, --quiet             no progress line\n"
               "  --restart FILE          continue from a checkpoint (DIR/checkpoint.h5), same scene;\n"
               "                          SIGTERM or SIGUSR1 writes one and stops cleanly\n"
               "  --render SNAP.h5        run nothing: draw the scene's [render] cameras from a saved\n"
               "                          snapshot (repeatable: one frame each, in order) into -o DIR\n"
               "                          (default: SNAP's folder/render)\n\n"
               "exit status: 0 done, 1 bad input, 2 the run went unstable, 3 internal error\n"
               "The scene keys are documented in docs/scene_reference.md.\n");
}

/* What the command line asks for. */
enum cli_action {
    CLI_RUN,       /* run the scene (or, with --check, build it), or --render its snapshots */
    CLI_HELP,      /* -h, --help */
    CLI_VERSION,   /* -V, --version */
    CLI_REFERENCE, /* --write-reference FILE */
    CLI_BAD        /* a bad command line, reported on rank 0 */
};

struct cli {
    enum cli_action action;
    struct run_opts run;
    const char *file; /* the scene */
    const char *overrides[MAX_OVERRIDES];
    int nover;
    const char *snaps[MAX_OVERRIDES]; /* --render snapshots, in order */
    int nsnap;
    const char *reference; /* --write-reference FILE */
    int sizes[64];         /* --check -n N,...: rank counts to size for */
    int nsize;
    double max_memory; /* --max-memory (bytes per node), 0 = the node's physical memory */
};

/* A bad command line: fmt (the whole line) on rank 0's stderr; returns 1 (parsing stops). */
static int cli_bad(struct cli *c, int rank, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int cli_bad(struct cli *c, int rank, const char *fmt, ...)
{
    if (rank == 0) {
        va_list ap;
        va_start(ap, fmt);
        vfprintf(stderr, fmt, ap);
        va_end(ap);
    }
    c->action = CLI_BAD;
    return 1;
}

/* -n N[,N...] into c->sizes; returns 1 if parsing stops (a bad list). */
static int cli_sizes(struct cli *c, const char *v, int rank)
{
    for (const char *p = v; *p;) {
        char *end;
        const long n = strtol(p, &end, 10);
        if (end == p || n < 1 || n > 1000000 || (*end && *end != ',') || c->nsize >= 64)
            return cli_bad(c, rank,
                           "inletsph: -n wants rank counts N[,N...] (1 to 1000000, up to 64): '%s'\n", v);
        c->sizes[c->nsize++] = (int)n;
        p = *end ? end + 1 : end;
    }
    return 0;
}

/* The options with a value (--restart, --render, -o, -P, -n): argv[*i] and its value, *i
 * advanced past it. Returns 1 if parsing stops (a bad command line), 0 otherwise. */
static int cli_value(struct cli *c, int argc, char **argv, int *i, int rank)
{
    const char *a = argv[*i];
    const int has_value = *i + 1 < argc;
    if (!strcmp(a, "--restart")) {
        if (!has_value) return cli_bad(c, rank, "inletsph: --restart needs a checkpoint file\n");
        c->run.restart = argv[++*i];
    } else if (!strcmp(a, "--render")) {
        if (!has_value) return cli_bad(c, rank, "inletsph: --render needs a snapshot file\n");
        if (c->nsnap >= MAX_OVERRIDES)
            return cli_bad(c, rank, "inletsph: more than %d --render snapshots\n", MAX_OVERRIDES);
        c->snaps[c->nsnap++] = argv[++*i];
    } else if (!has_value) {
        return cli_bad(c, rank, "inletsph: %s needs an argument (see --help)\n", a);
    } else if (!strcmp(a, "--max-memory")) {
        if (est_parse_bytes(argv[++*i], &c->max_memory))
            return cli_bad(c, rank,
                           "inletsph: --max-memory '%s': not a size (allowed: bytes > 0, with an optional "
                           "suffix k, M, G or T, e.g. 8G)\n",
                           argv[*i]);
    } else if (a[1] == 'o') {
        c->run.outdir = argv[++*i];
    } else if (a[1] == 'n') {
        return cli_sizes(c, argv[++*i], rank);
    } else {
        if (c->nover >= MAX_OVERRIDES)
            return cli_bad(c, rank, "inletsph: more than %d -P overrides\n", MAX_OVERRIDES);
        c->overrides[c->nover++] = argv[++*i];
    }
    return 0;
}

static int is_value_option(const char *a)
{
    return !strcmp(a, "--restart") || !strcmp(a, "--render") || !strcmp(a, "-o") || !strcmp(a, "-P") ||
           !strcmp(a, "-n") || !strcmp(a, "--max-memory");
}

/* One word of the command line, argv[*i] (with its value: *i advanced past it). Returns 1
 * if parsing stops there (-h, -V, --write-reference or a bad command line), 0 otherwise. */
static int cli_word(struct cli *c, int argc, char **argv, int *i, int rank)
{
    const char *a = argv[*i];
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
        c->action = CLI_HELP;
        return 1;
    }
    if (!strcmp(a, "-V") || !strcmp(a, "--version")) {
        c->action = CLI_VERSION;
        return 1;
    }
    if (!strcmp(a, "--write-reference") && *i + 1 < argc) {
        c->reference = argv[++*i];
        c->action = CLI_REFERENCE;
        return 1;
    }
    if (!strcmp(a, "--check"))
        c->run.check = 1;
    else if (!strcmp(a, "-q") || !strcmp(a, "--quiet"))
        c->run.quiet = 1;
    else if (is_value_option(a))
        return cli_value(c, argc, argv, i, rank);
    else if (a[0] == '-' && a[1] != '\0')
        return cli_bad(c, rank, "inletsph: unknown option '%s' (see --help)\n", a);
    else if (c->file)
        return cli_bad(c, rank, "inletsph: one scene file only ('%s' and '%s')\n", c->file, a);
    else
        c->file = a;
    return 0;
}

/* The command line into c, word by word until a word that ends it; a run needs a scene. */
static void cli_parse(struct cli *c, int argc, char **argv, int rank)
{
    memset(c, 0, sizeof *c);
    c->action = CLI_RUN;
    for (int i = 1; i < argc; i++)
        if (cli_word(c, argc, argv, &i, rank)) return;
    if (c->nsize && !c->run.check) {
        cli_bad(c, rank, "inletsph: -n is an option of --check\n");
        return;
    }
    if (!c->file) {
        if (rank == 0) {
            fprintf(stderr, "inletsph: no scene file given\n");
            usage(stderr);
        }
        c->action = CLI_BAD;
    }
}

/* Load the scene with its -P overrides (its memory estimate checked for the ranks of
 * this run, unless it only draws snapshots), then draw its --render snapshots or run it;
 * --check prints the estimate first. A scene refused on any rank (the nodes' memories may differ) is refused on all,
 * with the message of the lowest such rank. */
static int cli_run(const struct cli *c, int rank)
{
    static struct scene sc;
    struct err_msg e = {{0}};
    int nranks = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &nranks);
    const int on_node = est_ranks_on_node(MPI_COMM_WORLD);
    est_set_ranks(nranks, on_node);
    est_set_limit(c->nsnap ? INFINITY : c->max_memory); /* --render builds no simulation */
    const int bad = scene_load(&sc, c->file, c->overrides, c->nover, &e) != ISPH_OK ? rank : nranks;
    int first = nranks;
    MPI_Allreduce(&bad, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first < nranks) {
        if (rank == first) fprintf(stderr, "inletsph: %s\n", e.text);
        return RUN_EXIT_INPUT;
    }
    if (c->nsnap) return run_render_snapshots(&sc, c->snaps, c->nsnap, &c->run, MPI_COMM_WORLD);
    if (c->nsize) { /* sized on rank 0 alone; every rank returns its status */
        int rc = RUN_EXIT_OK;
        if (rank == 0 && sizing_report(&sc, c->sizes, c->nsize, stdout, &e) != ISPH_OK) {
            fprintf(stderr, "inletsph: %s\n", e.text);
            rc = RUN_EXIT_INPUT;
        }
        MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
        return rc;
    }
    if (c->run.check && rank == 0) {
        struct est es;
        est_scene(&sc, &es);
        est_print(stdout, &es, nranks, on_node);
        fflush(stdout);
    }
    return run_scene(&sc, &c->run, MPI_COMM_WORLD);
}

/* Do what c asks; returns the exit status (RUN_EXIT_*). */
static int cli_dispatch(const struct cli *c, int rank)
{
    switch (c->action) {
    case CLI_HELP:
        if (rank == 0) usage(stdout);
        return RUN_EXIT_OK;
    case CLI_VERSION:
        if (rank == 0) printf("inletsph %s (%s)\n", ISPH_VERSION, ISPH_BUILD);
        return RUN_EXIT_OK;
    case CLI_REFERENCE: { /* maintainers: regenerate docs/scene_reference.md from the key table */
        struct err_msg e = {{0}};
        if (rank == 0 && scene_write_reference(c->reference, &e) != ISPH_OK) {
            fprintf(stderr, "inletsph: %s\n", e.text);
            return RUN_EXIT_INPUT;
        }
        return RUN_EXIT_OK;
    }
    case CLI_BAD:
        return RUN_EXIT_INPUT;
    case CLI_RUN:
        break;
    }
    return cli_run(c, rank);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    struct cli c;
    cli_parse(&c, argc, argv, rank);
    const int rc = cli_dispatch(&c, rank);
    MPI_Finalize();
    return rc;
}
