#ifndef ISPH_H5UTIL_H
#define ISPH_H5UTIL_H
/* Small HDF5 helpers shared by the snapshot and checkpoint readers and writers
 * (snapshot.c): failures turned into messages, one agreed result on every rank, scalar and
 * string attributes checked for kind and size before they are read, the MPI-IO property
 * lists, row selections. Internal to the snapshot module (not a public header). */
#include <hdf5.h>
#include <mpi.h>
#include <stdint.h>

#include "errors.h"
#include "particles.h"

/* The most specific reason for the last failure: the library's ("HDF5: ..."), or the
 * module's own when it refuses what it finds in a file; "" when none is noted. */
extern char h5u_why[256];

/* Inside functions with locals rc, e, path, obj and a label done. */
#define TRY(expr, what)                        \
    do {                                       \
        if (!h5u_ok(expr)) {                   \
            rc = h5u_fail(e, path, obj, what); \
            goto done;                         \
        }                                      \
    } while (0)

/* Close h if open; a failure turns rc into an error unless one is already set. */
#define CLOSE(h, fn, what)                                                                  \
    do {                                                                                    \
        if ((h) >= 0 && !h5u_ok(fn(h)) && rc == ISPH_OK) rc = h5u_fail(e, path, obj, what); \
        (h) = H5I_INVALID_HID;                                                              \
    } while (0)

/* HDF5 prints its error stack by default; we turn failures into messages instead. */
struct h5u_quiet {
    H5E_auto2_t func;
    void *data;
};
/* 1 if an HDF5 return value means success; otherwise note the reason and return 0. */
int h5u_ok(int64_t r);
/* Tier-1 message "FILE: OBJECT: WHAT failed (reason)"; resets the noted reason. */
int h5u_fail(struct err_msg *e, const char *file, const char *obj, const char *what);
void h5u_quiet_begin(struct h5u_quiet *q);
void h5u_quiet_end(const struct h5u_quiet *q);
/* Make every rank return the same result: ISPH_OK, or ISPH_ERR with the message of the
 * lowest failing rank. Collective. */
int h5u_agree(int rc, MPI_Comm comm, struct err_msg *e);
hid_t h5u_field_mem_type(const struct part_field_desc *d);
/* Little-endian IEEE/two's complement in the file whatever the host, in the stored width
 * (full precision: checkpoints restart bit for bit). */
hid_t h5u_field_file_type(const struct part_field_desc *d);
herr_t h5u_attr_write(hid_t obj, const char *name, hid_t ftype, hid_t mtype, const void *buf);
herr_t h5u_attr_double(hid_t obj, const char *name, double v);
herr_t h5u_attr_i64(hid_t obj, const char *name, int64_t v);
/* Variable-length UTF-8 string: h5py returns it as str, not bytes. */
herr_t h5u_attr_str(hid_t obj, const char *name, const char *v);
/* Refuse (-1, reason noted) an attribute that is not one value: a read into one value of
 * an attribute with more would write past it. */
herr_t h5u_attr_one_value(hid_t a);
/* Numeric scalar attribute converted by HDF5 to the memory type mtype. */
herr_t h5u_attr_read(hid_t obj, const char *name, hid_t mtype, void *v);
/* As a double (also reads integers). */
herr_t h5u_attr_read_double(hid_t obj, const char *name, double *v);
herr_t h5u_attr_read_i64(hid_t obj, const char *name, int64_t *v);
/* The memory type for reading string attribute a of file type t into cap bytes: a string
 * of t's length kind and character set (HDF5 does not convert between them), or -1 with
 * the reason noted when t is not a string, not ASCII or UTF-8, or fixed and cap bytes or
 * longer. Checked before any read, so that a crafted file cannot make one write past the
 * buffer. */
hid_t h5u_str_mem_type(hid_t t, size_t cap, int *vl);
/* One string, fixed or variable length, of fewer than cap bytes into out; anything else
 * (another class, more than one value, a longer string) is refused with the reason noted. */
herr_t h5u_attr_read_str(hid_t obj, const char *name, char *out, size_t cap);
/* MPI-IO file access with collective metadata (one rank reads, the others receive).
 * Open MPI 4.1's MPI-IO (OMPIO) overflows a fixed buffer in its "lockedfile" shared file
 * pointer component for file names over about 240 characters and aborts; HDF5 uses no
 * shared file pointer, so that component is left out unless the user chose the components
 * (OMPI_MCA_sharedfp set). Open MPI reads it at the first file open; other MPIs ignore it. */
hid_t h5u_fapl_mpio(MPI_Comm comm);
hid_t h5u_dxpl_collective(void);
/* File space selection of rows [off, off + n) of a (N) or (N, ncomp) dataset, and the
 * matching memory space; n = 0 selects nothing in both (still a valid collective call). */
int h5u_select_rows(hid_t fspace, int ndims, int ncomp, hsize_t off, hsize_t n, hid_t *mspace);

#endif
