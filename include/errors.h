#ifndef ISPH_ERRORS_H
#define ISPH_ERRORS_H
/* Two tiers of errors (DESIGN.md section 3).
 * Tier 1: input, scene and I/O functions return ISPH_OK or ISPH_ERR and leave a
 *         message "file:line: key: what is wrong (what is allowed)" in an err_msg.
 * Tier 2: broken invariants and MPI/HDF5 failures call err_fatal(), which prints rank,
 *         file, function and line and aborts all ranks. */
#include <stdarg.h>
#include <stddef.h>

#define ISPH_OK 0
#define ISPH_ERR (-1)

#define ERR_MSG_LEN 1024
struct err_msg {
    char text[ERR_MSG_LEN];
};

/* Format a tier-1 message into e (e may be NULL); returns ISPH_ERR for `return err_set(...)`. */
int err_set(struct err_msg *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The same with the input's place in front: "FILE:LINE: KIND.NAME: message", or
 * "FILE:LINE: KIND: message" when name is NULL (KIND: "grate", "box", ...). Returns ISPH_ERR. */
int err_set_at(struct err_msg *e, const char *file, int line, const char *kind, const char *name,
               const char *fmt, ...) __attribute__((format(printf, 6, 7)));

/* Tier 2: print "[rank R] file:line: func(): message" and abort every rank. */
void err_fatal_at(const char *file, int line, const char *func, const char *fmt, ...)
    __attribute__((format(printf, 4, 5), noreturn));
#define err_fatal(...) err_fatal_at(__FILE__, __LINE__, __func__, __VA_ARGS__)

/* Check an invariant; on failure stop all ranks with the condition text. */
#define err_assert(cond)                                       \
    do {                                                       \
        if (!(cond)) err_fatal("invariant broken: %s", #cond); \
    } while (0)

/* Check an MPI return code. */
#define err_mpi(call)                                                                    \
    do {                                                                                 \
        int err_mpi_rc_ = (call);                                                        \
        if (err_mpi_rc_ != 0) err_fatal("MPI call failed (%d): %s", err_mpi_rc_, #call); \
    } while (0)

/* Allocation that never returns NULL (tier 2 on failure). */
void *err_malloc(size_t n);
void *err_calloc(size_t n, size_t size);
void *err_realloc(void *p, size_t n);

/* This rank's number for messages (0 before MPI_Init). */
int err_rank(void);

#endif
