/* snapshot_xdmf.c - the XDMF index of the snapshots (see snapshot_xdmf.h).
 *
 * XDMF 2 (xdmf.org): a Temporal Collection grid with one Uniform grid per snapshot; its
 * Polyvertex topology has one vertex per particle, the geometry is /particles/pos and
 * every other F_OUT field of fields.def is a node-centred Attribute, each a DataItem
 * pointing into the HDF5 file by a path relative to the index. */
#include "snapshot_xdmf.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "particles.h"
#include "path.h"

/* Write s with the XML special characters escaped. */
static void xml_put(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&':
            fputs("&amp;", f);
            break;
        case '<':
            fputs("&lt;", f);
            break;
        case '>':
            fputs("&gt;", f);
            break;
        case '"':
            fputs("&quot;", f);
            break;
        default:
            fputc(*s, f);
        }
    }
}

static void xdmf_data_item(FILE *f, const struct part_field_desc *d, long n, const char *rel)
{
    if (d->ncomp == 1)
        fprintf(f, "          <DataItem Dimensions=\"%ld\"", n);
    else
        fprintf(f, "          <DataItem Dimensions=\"%ld %d\"", n, d->ncomp);
    fprintf(f, " NumberType=\"%s\" Precision=\"%zu\" Format=\"HDF\">", d->is_int ? "Int" : "Float",
            d->elem_size);
    xml_put(f, rel);
    fprintf(f, ":/particles/%s</DataItem>\n", d->name);
}

/* The Uniform grid of snapshot i (at time t, n particles, file rel relative to the index). */
static void xdmf_grid(FILE *f, int i, double t, long n, const char *rel, int fpos)
{
    fprintf(f, "      <Grid Name=\"t%06d\" GridType=\"Uniform\">\n", i);
    fprintf(f, "        <Time Value=\"%.17g\"/>\n", t);
    fprintf(f, "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%ld\"/>\n", n);
    fputs("        <Geometry GeometryType=\"XYZ\">\n", f);
    xdmf_data_item(f, &part_fields[fpos], n, rel);
    fputs("        </Geometry>\n", f);
    for (int k = 0; k < part_nfields; k++) {
        const struct part_field_desc *d = &part_fields[k];
        if (!(d->flags & F_OUT) || k == fpos) continue;
        const char *type = d->ncomp == 1 ? "Scalar" : d->ncomp == 3 ? "Vector" : "Matrix";
        fprintf(f, "        <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n", d->name, type);
        xdmf_data_item(f, d, n, rel);
        fputs("        </Attribute>\n", f);
    }
    fputs("      </Grid>\n", f);
}

int snap_xdmf_write(const char *xmf_path, const char *const *h5_files, const double *times,
                    const long *counts, int nfiles, int dim, struct err_msg *e)
{
    char sp[PATH_SHOWN];
    if (dim != 2 && dim != 3)
        return err_set(e, "%s: dim = %d (allowed: 2 or 3)", path_shown(xmf_path, sp), dim);
    if (nfiles < 0) return err_set(e, "%s: nfiles = %d (must be >= 0)", path_shown(xmf_path, sp), nfiles);
    int fpos = -1;
    for (int f = 0; f < part_nfields; f++)
        if (strcmp(part_fields[f].name, "pos") == 0 && (part_fields[f].flags & F_OUT)) fpos = f;
    if (fpos < 0 || part_fields[fpos].ncomp != 3)
        return err_set(e, "%s: field pos (3 components, F_OUT) needed for the geometry",
                       path_shown(xmf_path, sp));

    /* the index in memory, then written whole (path_write_whole: PATH.tmp and rename), so
     * that a full disk leaves the previous index, never part of one */
    char rel[2 * PATH_MAX], *buf = NULL;
    size_t len = 0;
    int rc = ISPH_OK;
    FILE *f = open_memstream(&buf, &len);
    if (!f) err_fatal("open_memstream: %s", strerror(errno));
    fputs("<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
          "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"2.0\">\n"
          "  <Domain>\n",
          f);
    fprintf(f, "    <Information Name=\"dim\" Value=\"%d\"/>\n", dim);
    fputs("    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", f);
    for (int i = 0; i < nfiles && rc == ISPH_OK; i++) {
        if (path_relative(xmf_path, h5_files[i], rel, sizeof rel) != 0) {
            char sh[PATH_SHOWN];
            rc = err_set(e, "%s: cannot express %s relative to its folder", path_shown(xmf_path, sp),
                         path_shown(h5_files[i], sh));
            break;
        }
        if (counts[i] <= 0) {
            /* the file is still referenced as a comment (no "--" allowed inside) */
            fputs("      <!-- no particles: ", f);
            for (const char *c = rel; *c; c++) fputc(*c == '-' && c[1] == '-' ? '_' : *c, f);
            fprintf(f, " at t = %.17g s -->\n", times[i]);
            continue;
        }
        xdmf_grid(f, i, times[i], counts[i], rel, fpos);
    }
    fputs("    </Grid>\n  </Domain>\n</Xdmf>\n", f);
    if (fclose(f) != 0) err_fatal("open_memstream: %s", strerror(errno));
    if (rc == ISPH_OK) rc = path_write_whole(xmf_path, buf, len, 0, e);
    free(buf);
    return rc;
}
