#ifndef ISPH_GRATE_TYPES_H
#define ISPH_GRATE_TYPES_H
/* The catalogue of standard grates ([grate.NAME] type = P-50 ... tilt_bar_30): each type's
 * bar pattern from published dimensions (HEC-22 Chart 9B; every dimension and its source in
 * grate_types.c and docs/inlets.md), laid out on a grate's L x W and built as boxes and
 * meshes. type = custom (the default) is the grate of the bar keys, built by inlet.c. */
#include <stdio.h>

#include "scene.h"

/* [grate] type (names in GRATE_TYPE_NAMES, same order; custom first: the default). */
enum grate_type {
    GRATE_CUSTOM = 0,
    GRATE_P50 = 1,
    GRATE_P50X100 = 2,
    GRATE_P30 = 3,
    GRATE_RETICULINE = 4,
    GRATE_CURVED_VANE = 5,
    GRATE_TILT45 = 6,
    GRATE_TILT30 = 7,
    GRATE_NTYPE = 8,
};
#define GRATE_TYPE_NAMES "custom|P-50|P-50x100|P-30|reticuline|curved_vane|tilt_bar_45|tilt_bar_30"

/* The members across the flow of a catalogue grate (spaced along x, spanning y). */
enum grate_cross {
    CROSS_NONE = 0,
    CROSS_BAR = 1,  /* a box: the P-50x100's rods, the reticuline's lateral bars */
    CROSS_VANE = 2, /* a quarter-circle band, convex face up and downstream (a mesh) */
    CROSS_TILT = 3, /* a flat bar tilted from the vertical, its top upstream (a mesh) */
};

/* A catalogue grate laid out on its clear span (the opening inside its frame): bars along
 * the flow (x) spaced across it (y), and members across the flow spaced along it; every
 * size in m. */
struct grate_layout {
    int type;
    double ratio;            /* HEC-22 Chart 9B's opening ratio of the type */
    double span_x, span_y;   /* clear span along and across the flow */
    int nlong;               /* bars along the flow */
    double long_w, long_d;   /* their width and depth */
    double gap_y;            /* clear gap between them (and the frame) */
    int cross;               /* enum grate_cross */
    int ncross;              /* members across the flow */
    double cross_e;          /* their plan footprint along x */
    double cross_t, cross_d; /* their thickness and depth */
    double tilt;             /* CROSS_TILT: angle from the vertical (rad) */
    double gap_x;            /* clear gap between them along x (in plan) */
    double open_area;        /* clear plan area of the span */
};

/* The catalogue's name of type t ("P-50"), "?" out of range. */
const char *grate_type_name(int t);

/* Lay out catalogue grate gr (type != custom) on its length, width and frame. Returns
 * ISPH_OK, or ISPH_ERR with what does not fit in why (the span too short for one member). */
int grate_type_layout(const struct scene_grate *gr, struct grate_layout *lay, char *why, size_t n);

/* The smallest clear gap of the layout in plan (m): what the 4-dx rule applies to. */
double grate_type_min_gap(const struct grate_layout *lay);

/* Append to sc the members across the flow of catalogue grate gr (its bars along the flow are
 * inlet.c's), over the opening x a_lo..a_hi (inside the frame) and y c_lo..c_hi, from the grate
 * top zt down: one box or one mesh repeated ncross times. Returns 0, or -1 if no solid is
 * left. */
int grate_type_add_cross(struct scene *sc, const struct scene_grate *gr, const struct grate_layout *lay,
                         double a_lo, double c_lo, double c_hi, double zt);

/* Clear length along x, in plan, of the interval [x0, x1] of the span starting at a_lo (the
 * members' footprints taken out); x1 - x0 for a grate without members across the flow. */
double grate_type_clear_x(const struct grate_layout *lay, double a_lo, double x0, double x1);

/* --check: the catalogue grate's members and gaps in m and in dx, and its open ratio against
 * Chart 9B's. */
void grate_type_report(const struct scene_grate *gr, const struct grate_layout *lay, double dx, FILE *f);

#endif
