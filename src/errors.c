/* errors.c - tier-1 messages and tier-2 fatal stops (see errors.h). */
#include "errors.h"

#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

int err_set(struct err_msg *e, const char *fmt, ...)
{
    if (e) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(e->text, sizeof e->text, fmt, ap);
        va_end(ap);
    }
    return ISPH_ERR;
}

int err_set_at(struct err_msg *e, const char *file, int line, const char *kind, const char *name,
               const char *fmt, ...)
{
    char what[ERR_MSG_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (name) return err_set(e, "%s:%d: %s.%s: %s", file, line, kind, name, what);
    return err_set(e, "%s:%d: %s: %s", file, line, kind, what);
}

int err_rank(void)
{
    int init = 0, fin = 0, r = 0;
    MPI_Initialized(&init);
    MPI_Finalized(&fin);
    if (init && !fin) MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

void err_fatal_at(const char *file, int line, const char *func, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "inletsph: [rank %d] %s:%d: %s(): ", err_rank(), file, line, func);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    fflush(stderr);
    int init = 0, fin = 0;
    MPI_Initialized(&init);
    MPI_Finalized(&fin);
    if (init && !fin) MPI_Abort(MPI_COMM_WORLD, 3);
    exit(3);
}

void *err_malloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) err_fatal("out of memory allocating %zu bytes", n);
    return p;
}

void *err_calloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size ? size : 1);
    if (!p) err_fatal("out of memory allocating %zu x %zu bytes", n, size);
    return p;
}

void *err_realloc(void *p, size_t n)
{
    void *q = realloc(p, n ? n : 1);
    if (!q) err_fatal("out of memory reallocating to %zu bytes", n);
    return q;
}
