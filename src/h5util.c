/* h5util.c - small HDF5 helpers of the snapshot module (see h5util.h). */
#include "h5util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- HDF5 error handling */

/* Kept here because the next HDF5 call (even a close) clears the error stack. */
char h5u_why[256];

static herr_t h5u_walk_cb(unsigned n, const H5E_error2_t *d, void *data)
{
    (void)data;
    if (n == 0 && d->desc) snprintf(h5u_why, sizeof h5u_why, "HDF5: %s", d->desc);
    return 0;
}

/* 1 if an HDF5 return value means success; otherwise note the reason and return 0. */
int h5u_ok(int64_t r)
{
    if (r >= 0) return 1;
    if (h5u_why[0] == '\0') H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5u_walk_cb, NULL);
    return 0;
}

/* Tier-1 message "FILE: OBJECT: WHAT failed (reason)"; resets the noted reason. */
int h5u_fail(struct err_msg *e, const char *file, const char *obj, const char *what)
{
    int rc = err_set(e, "%s: %s: %s failed%s%s%s", file, obj, what, h5u_why[0] ? " (" : "", h5u_why,
                     h5u_why[0] ? ")" : "");
    h5u_why[0] = '\0';
    return rc;
}

void h5u_quiet_begin(struct h5u_quiet *q)
{
    q->func = NULL;
    q->data = NULL;
    /* failures here only leave HDF5's own printing on: nothing to report */
    (void)H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data);
    (void)H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    h5u_why[0] = '\0';
}
void h5u_quiet_end(const struct h5u_quiet *q) { (void)H5Eset_auto2(H5E_DEFAULT, q->func, q->data); }

/* Make every rank return the same result: ISPH_OK, or ISPH_ERR with the message of the
 * lowest failing rank. Collective. */
int h5u_agree(int rc, MPI_Comm comm, struct err_msg *e)
{
    int rank, size, mine, first;
    err_mpi(MPI_Comm_rank(comm, &rank));
    err_mpi(MPI_Comm_size(comm, &size));
    mine = rc == ISPH_OK ? size : rank;
    err_mpi(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm));
    if (first == size) return ISPH_OK;
    err_mpi(MPI_Bcast(e->text, ERR_MSG_LEN, MPI_CHAR, first, comm));
    e->text[ERR_MSG_LEN - 1] = '\0';
    return ISPH_ERR;
}

/* ---------------------------------------------------------------- small HDF5 helpers */

hid_t h5u_field_mem_type(const struct part_field_desc *d)
{
    if (d->is_int)
        return d->elem_size == 8 ? H5T_NATIVE_INT64 : d->elem_size == 4 ? H5T_NATIVE_INT32 : H5I_INVALID_HID;
    return d->elem_size == 8 ? H5T_NATIVE_DOUBLE : d->elem_size == 4 ? H5T_NATIVE_FLOAT : H5I_INVALID_HID;
}

/* Little-endian IEEE/two's complement in the file whatever the host, in the stored width
 * (full precision: checkpoints restart bit for bit). */
hid_t h5u_field_file_type(const struct part_field_desc *d)
{
    if (d->is_int)
        return d->elem_size == 8 ? H5T_STD_I64LE : d->elem_size == 4 ? H5T_STD_I32LE : H5I_INVALID_HID;
    return d->elem_size == 8 ? H5T_IEEE_F64LE : d->elem_size == 4 ? H5T_IEEE_F32LE : H5I_INVALID_HID;
}

herr_t h5u_attr_write(hid_t obj, const char *name, hid_t ftype, hid_t mtype, const void *buf)
{
    herr_t st = -1;
    hid_t sp = H5Screate(H5S_SCALAR), a = H5I_INVALID_HID;
    if (!h5u_ok(sp)) return -1;
    a = H5Acreate2(obj, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (h5u_ok(a) && h5u_ok(H5Awrite(a, mtype, buf))) st = 0;
    if (a >= 0 && !h5u_ok(H5Aclose(a))) st = -1;
    if (!h5u_ok(H5Sclose(sp))) st = -1;
    return st;
}

herr_t h5u_attr_double(hid_t obj, const char *name, double v)
{
    return h5u_attr_write(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

herr_t h5u_attr_i64(hid_t obj, const char *name, int64_t v)
{
    return h5u_attr_write(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v);
}

/* Variable-length UTF-8 string: h5py returns it as str, not bytes. */
herr_t h5u_attr_str(hid_t obj, const char *name, const char *v)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (!h5u_ok(t)) return -1;
    herr_t st = -1;
    if (h5u_ok(H5Tset_size(t, H5T_VARIABLE)) && h5u_ok(H5Tset_cset(t, H5T_CSET_UTF8)))
        st = h5u_attr_write(obj, name, t, t, &v);
    if (!h5u_ok(H5Tclose(t))) st = -1;
    return st;
}

/* Refuse (-1, reason noted) an attribute that is not one value: a read into one value of
 * an attribute with more would write past it. */
herr_t h5u_attr_one_value(hid_t a)
{
    hid_t sp = H5Aget_space(a);
    if (!h5u_ok(sp)) return -1;
    hssize_t np = H5Sget_simple_extent_npoints(sp);
    herr_t st = h5u_ok(np) ? 0 : -1;
    if (st == 0 && np != 1) {
        snprintf(h5u_why, sizeof h5u_why, "%lld values where one is expected", (long long)np);
        st = -1;
    }
    if (!h5u_ok(H5Sclose(sp))) st = -1;
    return st;
}

/* Numeric scalar attribute converted by HDF5 to the memory type mtype. */
herr_t h5u_attr_read(hid_t obj, const char *name, hid_t mtype, void *v)
{
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (!h5u_ok(a)) return -1;
    herr_t st = h5u_attr_one_value(a) == 0 && h5u_ok(H5Aread(a, mtype, v)) ? 0 : -1;
    if (!h5u_ok(H5Aclose(a))) st = -1;
    return st;
}

/* As a double (also reads integers). */
herr_t h5u_attr_read_double(hid_t obj, const char *name, double *v)
{
    return h5u_attr_read(obj, name, H5T_NATIVE_DOUBLE, v);
}

herr_t h5u_attr_read_i64(hid_t obj, const char *name, int64_t *v)
{
    return h5u_attr_read(obj, name, H5T_NATIVE_INT64, v);
}

/* The memory type for reading string attribute a of file type t into cap bytes: a string
 * of t's length kind and character set (HDF5 does not convert between them), or -1 with
 * the reason noted when t is not a string, not ASCII or UTF-8, or fixed and cap bytes or
 * longer. Checked before any read, so that a crafted file cannot make one write past the
 * buffer. */
hid_t h5u_str_mem_type(hid_t t, size_t cap, int *vl)
{
    if (H5Tget_class(t) != H5T_STRING) {
        snprintf(h5u_why, sizeof h5u_why, "not a string");
        return -1;
    }
    htri_t v = H5Tis_variable_str(t);
    H5T_cset_t cs = H5Tget_cset(t);
    size_t sz = H5Tget_size(t);
    if (!h5u_ok(v) || !h5u_ok(cs)) return -1;
    if (cs != H5T_CSET_ASCII && cs != H5T_CSET_UTF8) {
        snprintf(h5u_why, sizeof h5u_why, "a string in character set %d (ASCII or UTF-8 expected)", (int)cs);
        return -1;
    }
    if (!v && (sz == 0 || sz >= cap)) {
        snprintf(h5u_why, sizeof h5u_why, "a string of %zu bytes (at most %zu)", sz, cap - 1);
        return -1;
    }
    hid_t mt = H5Tcopy(H5T_C_S1);
    if (!h5u_ok(mt)) return -1;
    if (!h5u_ok(H5Tset_size(mt, v ? H5T_VARIABLE : sz)) || !h5u_ok(H5Tset_cset(mt, cs))) {
        H5Tclose(mt);
        return -1;
    }
    *vl = v > 0;
    return mt;
}

/* One string, fixed or variable length, of fewer than cap bytes into out; anything else
 * (another class, more than one value, a longer string) is refused with the reason noted. */
herr_t h5u_attr_read_str(hid_t obj, const char *name, char *out, size_t cap)
{
    herr_t st = -1;
    int vl = 0;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT), t = H5I_INVALID_HID, mt = H5I_INVALID_HID;
    out[0] = '\0';
    if (!h5u_ok(a)) return -1;
    if (h5u_attr_one_value(a) != 0 || !h5u_ok(t = H5Aget_type(a)) ||
        !h5u_ok(mt = h5u_str_mem_type(t, cap, &vl)))
        goto done;
    if (vl) {
        char *p = NULL;
        if (h5u_ok(H5Aread(a, mt, &p))) {
            st = 0;
            if (p && strlen(p) >= cap) {
                snprintf(h5u_why, sizeof h5u_why, "a string of %zu bytes (at most %zu)", strlen(p), cap - 1);
                st = -1;
            } else {
                snprintf(out, cap, "%s", p ? p : "");
            }
        }
        if (p) H5free_memory(p);
    } else {
        char *buf = err_calloc(cap, 1); /* h5u_str_mem_type: the string is shorter than cap */
        if (h5u_ok(H5Aread(a, mt, buf))) {
            snprintf(out, cap, "%s", buf);
            st = 0;
        }
        free(buf);
    }
done:
    if (mt >= 0 && !h5u_ok(H5Tclose(mt))) st = -1;
    if (t >= 0 && !h5u_ok(H5Tclose(t))) st = -1;
    if (!h5u_ok(H5Aclose(a))) st = -1;
    return st;
}

/* MPI-IO file access with collective metadata (one rank reads, the others receive).
 * Open MPI 4.1's MPI-IO (OMPIO) overflows a fixed buffer in its "lockedfile" shared file
 * pointer component for file names over about 240 characters and aborts; HDF5 uses no
 * shared file pointer, so that component is left out unless the user chose the components
 * (OMPI_MCA_sharedfp set). Open MPI reads it at the first file open; other MPIs ignore it. */
hid_t h5u_fapl_mpio(MPI_Comm comm)
{
    (void)setenv("OMPI_MCA_sharedfp", "^lockedfile", 0);
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (!h5u_ok(fapl)) return H5I_INVALID_HID;
    if (!h5u_ok(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL)) ||
        !h5u_ok(H5Pset_all_coll_metadata_ops(fapl, 1)) || !h5u_ok(H5Pset_coll_metadata_write(fapl, 1))) {
        H5Pclose(fapl);
        return H5I_INVALID_HID;
    }
    return fapl;
}

hid_t h5u_dxpl_collective(void)
{
    hid_t dxpl = H5Pcreate(H5P_DATASET_XFER);
    if (!h5u_ok(dxpl)) return H5I_INVALID_HID;
    if (!h5u_ok(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE))) {
        H5Pclose(dxpl);
        return H5I_INVALID_HID;
    }
    return dxpl;
}

/* File space selection of rows [off, off + n) of a (N) or (N, ncomp) dataset, and the
 * matching memory space; n = 0 selects nothing in both (still a valid collective call). */
int h5u_select_rows(hid_t fspace, int ndims, int ncomp, hsize_t off, hsize_t n, hid_t *mspace)
{
    hsize_t start[2] = {off, 0}, count[2] = {n, (hsize_t)ncomp};
    *mspace = H5I_INVALID_HID;
    if (n == 0) {
        hsize_t one[2] = {1, (hsize_t)ncomp};
        if (!h5u_ok(H5Sselect_none(fspace))) return -1;
        *mspace = H5Screate_simple(ndims, one, NULL);
        if (!h5u_ok(*mspace)) return -1;
        return h5u_ok(H5Sselect_none(*mspace)) ? 0 : -1;
    }
    if (!h5u_ok(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, NULL, count, NULL))) return -1;
    *mspace = H5Screate_simple(ndims, count, NULL);
    return h5u_ok(*mspace) ? 0 : -1;
}
