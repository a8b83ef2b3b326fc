#ifndef ISPH_SCENE_H
#define ISPH_SCENE_H
/* Scene description: everything a run needs, read from an INI file (libinih).
 * SI units in every field; vectors always have 3 slots, of which the first `dim`
 * are used (2-D scenes use x and y, y up by convention; 3-D scenes z up). */
#include <stdint.h>

#include "errors.h"

#define SCENE_NAME_LEN 64
#define SCENE_MAX_OBJ 256 /* objects of each kind */
#define SCENE_MAX_POLY 16 /* vertices of a polygon */

enum visc_form {
    VISC_KM = 0,     /* Kajtar & Monaghan form (paper eq. 2-3), (v.r)/(r^2+eta^2) */
    VISC_MORRIS = 1, /* Morris et al. 1997 Laplacian form, (r.gradW)/(r^2+eta^2) v */
};
enum eddy_model {
    EDDY_SMAGORINSKY = 0,   /* nu_t = (Cs Delta)^2 |S| (paper eq. 4) */
    EDDY_MIXING_LENGTH = 1, /* nu_t = (kappa d_wall)^2 |S| (Prandtl), d_wall capped */
};
/* The delta-SPH term's density difference (sph.c). */
enum delta_form {
    DELTA_MOLTENI = 0,   /* rho_a - rho_b (Molteni & Colagrossi 2009) */
    DELTA_FOURTAKAS = 1, /* rho_a - rho_b less its hydrostatic part (Fourtakas et al. 2019) */
};
/* A near-wall particle with no fluid above it (a film one particle thick) in wall-law
 * mode (wall.c, sim.c): wall.film. */
enum film_normal {
    FILM_MOMENTUM = 0, /* normal velocity from the momentum equation, density >= rho0 (default) */
    FILM_EQ10 = 1,     /* from eq. 10 as for every near-wall particle (the paper, literally) */
};

/* The wall a particle sees past a surface's convex edge (boundary.c, wall.c): wall.edges. */
enum wall_edges {
    EDGES_PLANE = 0, /* the nearest point's plane carried on past the edge (default) */
    EDGES_EDGE = 1,  /* the edge: Euclidean distance to the points' grid cells, no wall law
                      * past the edge (experimental: docs/method.md) */
};

enum wall_mode {
    WALL_NO_SLIP = 0,   /* laminar: images carry the reversed velocity */
    WALL_FREE_SLIP = 1, /* images carry the mirrored velocity, no wall shear */
    WALL_LAW = 2,       /* paper eq. 7-10: free-slip images plus log-law shear T_B */
};
enum solid_kind {
    SOLID_BOX = 0,      /* axis-aligned box, fluid outside (mode solid) or inside (hollow tank) */
    SOLID_POLYGON = 1,  /* planar polygon, fluid on the side its normal points to */
    SOLID_CYLINDER = 2, /* finite cylinder (bar, pipe) between two axis points */
    SOLID_PLANE = 3,    /* infinite plane clipped to the domain */
    SOLID_MESH = 4,     /* closed triangle mesh (STL file, or built by inlet.c), fluid outside */
};
#define SCENE_PATH_LEN 256 /* file paths in a scene (STL) */
#define SCENE_MAX_INLET 16 /* streets, grates and gutters of each kind */
enum init_pressure { PRESS_HYDROSTATIC = 0, PRESS_ZERO = 1 };
/* [render] choices (names in src/scene_keys.c's key table, same order) */
enum render_camera_kind { RCAM_SIDE = 0, RCAM_TOP = 1, RCAM_ISO = 2, RCAM_CUSTOM = 3, RCAM_N = 4 };
enum render_field {
    RFIELD_SPEED = 0,    /* |v| (m/s) */
    RFIELD_PRESSURE = 1, /* p (Pa) */
    RFIELD_NUT = 2,      /* eddy viscosity nu_t (m^2/s) */
    RFIELD_HEIGHT = 3,   /* coordinate along the vertical axis (m) */
    RFIELD_RANK = 4,     /* owning MPI rank (1) */
};
enum render_colormap { RCMAP_VIRIDIS = 0, RCMAP_JET = 1, RCMAP_GRAY = 2 };

struct scene_solid {
    char name[SCENE_NAME_LEN];
    int line;                       /* line of the section header in the scene file (for messages); an
                          * object only a base scene has: the line of the file's base key */
    int kind;                       /* enum solid_kind */
    double lo[3], hi[3];            /* box corners (m) */
    int hollow;                     /* box/cylinder: 1 = fluid inside (tank, pipe), 0 = fluid outside */
    unsigned open_faces;            /* hollow box: bit 2*axis (+0 low, +1 high) set = face omitted */
    unsigned dry_faces;             /* box, same bits: face not sampled because no water can reach it (the
                          * solid stays whole; set by inlet.c for the street slab's underside) */
    double p0[3], p1[3];            /* cylinder axis end points (m); plane: p0 = point */
    double radius;                  /* cylinder radius (m) */
    int caps;                       /* cylinder: 1 = end discs sampled */
    double normal[3];               /* polygon/plane: unit normal pointing into the fluid */
    int nvert;                      /* polygon vertices */
    double vert[SCENE_MAX_POLY][3]; /* polygon vertices (m) */
    double velocity[3];             /* wall velocity for no-slip images (m/s), e.g. Couette lid */
    int repeat;                     /* copies (>= 1) */
    double step[3];                 /* offset between copies (m) */
    char path[SCENE_PATH_LEN];      /* mesh: STL file (resolved against the scene's folder) */
    double scale;                   /* mesh: file unit in m (1e-3 for an STL in mm) */
    double offset[3];               /* mesh: added to every vertex after scaling (m) */
    int mesh;                       /* mesh: handle in the stl.h registry (-1 = none) */
    int generated;                  /* 1 = made by inlet_expand (not written to params.ini) */
};

/* A street (3-D, z up, x along the street, curb on the +y side). The pavement is
 * built flat in the street's own frame and gravity is tilted by the slopes (inlet.c). */
struct scene_street {
    char name[SCENE_NAME_LEN];
    int line;
    double lo[3], hi[3]; /* pavement slab: lo = (x0, y0, slab bottom), hi = (x1, curb face, surface) (m) */
    double sl, sx;       /* longitudinal slope (down along +x) and cross slope (down toward +y) (m/m) */
    double curb_height;  /* curb top above the surface (m) */
    double curb_width;   /* curb thickness along y (m) */
    int underside_dry;   /* set by inlet_expand: 1 = no water can reach the slab's underside,
                            * which is then not sampled */
};

/* A grate inlet at the street's curb, with its drop shaft, blockage, taper and strips. */
struct scene_grate {
    char name[SCENE_NAME_LEN];
    int line;
    double position;      /* x of the opening's upstream edge (m) */
    double length, width; /* opening along the curb (x) and across (y, from the curb face) (m) */
    double frame;         /* solid rim inside the opening (m) */
    int bars;             /* 0 = perpendicular to the curb (along y), 1 = parallel (along x) */
    double bar_width, bar_depth, bar_spacing; /* (m); spacing = nominal clear gap */
    double shaft_depth;                       /* shaft bottom below the grate top (m) */
    int shaft_outlet;                /* 0 = floor with a sink, 1 = open (ends into the scene's own solids) */
    double blockage;                 /* fraction of the open area covered by plates (0..0.95) */
    double plate_size;               /* side of the square blockage plates (m) */
    double taper_length, taper_drop; /* inclined entrance in front of the opening (m); 0 = none */
    double strip_height, strip_length; /* raised strips beside the opening along the curb (m) */
    double steady_from;                /* start of the steady averaging window (s); 0 = t_end / 2 */
    double map_margin;                 /* ponding map margin around the opening (m); 0 = width */
    int type;                          /* enum grate_type (grate_types.h): custom = the bar keys above; a
                            * catalogue type sets bars, bar_width, bar_spacing, bar_depth */
    /* derived by inlet_expand */
    int nbars;           /* bar count */
    double gap;          /* actual clear gap (m) */
    double open_area;    /* clear area between frame and bars (m^2) */
    double blocked_area; /* open area covered by plates (m^2) */
    int nplates;
    double z_top;          /* grate top (m) */
    double x0, x1, y0, y1; /* opening footprint (m) */
    int ncross;            /* catalogue grates: members across the flow (rods, vanes, tilt bars) */
    double gap_x;          /* their clear gap along x in plan (m) */
    int gauge_cap, gauge_front, gauge_back, gauge_carry,
        sink; /* indices of generated objects; sink -1 = none */
};

struct scene_fluid {
    char name[SCENE_NAME_LEN];
    int line;
    double lo[3], hi[3]; /* box filled on the dx lattice (m) */
    double velocity[3];  /* initial velocity (m/s) */
    int pressure;        /* enum init_pressure */
    double surface;      /* free-surface level for hydrostatic start (m); default hi[vertical] */
    int generated;       /* 1 = made by a [gutter]'s fill (not written to params.ini) */
};

enum balance_mode { BALANCE_TIME = 0, BALANCE_COUNT = 1 };

struct scene_inflow {
    char name[SCENE_NAME_LEN];
    int line;
    double lo[3], hi[3];       /* inflow face: a box of zero extent along `axis` (m) */
    int axis;                  /* flow axis 0..dim-1 */
    int sign;                  /* +1 or -1: direction of flow along axis */
    double velocity;           /* inflow speed (m/s); if 0, from flow_rate (a gutter's: its fastest slot) */
    double flow_rate;          /* volume flow (m^3/s; the INI key is in l/min); 0 = use velocity */
    double t_start, t_end;     /* active interval (s) */
    int gutter;                /* 1 + index of the [gutter] that made it (its face is that gutter's
                          * triangle, gutter.h); 0 = a face of its own */
    char from[SCENE_PATH_LEN]; /* interface file replayed by the face (interface.h; stored absolute);
                                * "" = none */
    int pressure;              /* enum inflow_pressure: the buffer's pressure rule */
};

/* [inflow] pressure (names in src/scene_keys.c's key table, same order). */
enum inflow_pressure {
    INFLOW_P_TOP = 0,    /* hydrostatic below the face's own top */
    INFLOW_P_FOLLOW = 1, /* from the fluid in front of the face (sources.c) */
};

/* [gutter] velocity profile (names in src/scene_keys.c's key table, same order). */
enum gutter_profile {
    GUTTER_UNIFORM = 0, /* every particle at V = Q / A (HEC-22's section mean) */
    GUTTER_MANNING = 1, /* depth-averaged: a column of depth h at (1/n) h^(2/3) SL^(1/2) */
    GUTTER_LOG_LAW = 2, /* those columns with the log law of wall.ks over their depth */
};

/* A gutter inflow on the street (gutter.c): HEC-22's uniform gutter flow in the triangle
 * between the curb face and the pavement, entering through the plane x = position along +x. */
struct scene_gutter {
    char name[SCENE_NAME_LEN];
    int line;
    double position;       /* x of the inflow face (m) */
    double flow, spread;   /* Q (m^3/s) or the spread T (m): exactly one > 0 */
    double n;              /* Manning's n */
    double sx, sl;         /* cross and longitudinal slope (m/m); 0 = the street's */
    int profile;           /* enum gutter_profile */
    double fill;           /* length downstream of the face filled with the section at t = 0 (m) */
    double t_start, t_end; /* active interval (s) */
    /* derived by gutter_expand */
    double sx_used, sl_used;      /* the slopes of the section */
    double Q, T, d, A, V, froude; /* HEC-22 eq. 4-2: flow, spread, depth at the curb, area, V = Q/A,
                                   * V / sqrt(g d / 2) */
    double y_curb, z_pav;         /* the curb face and the pavement (m) */
    int nslot;                    /* lattice slots on the face */
    int nfill;                    /* fluid blocks of the fill */
    int inflow;                   /* index of its inflow in sc->inflow */
};

struct scene_rain {
    char name[SCENE_NAME_LEN];
    int line;
    double lo[3], hi[3];  /* drops are created at random in this box (m) */
    double intensity;     /* rainfall rate (m/s; INI key in mm/h or mm/min) */
    double drop_diameter; /* (m; INI key in mm), used for the terminal velocity */
    int terminal;         /* 1 = drops start at the terminal velocity, 0 = at rest */
    double t_start, t_end;
};

struct scene_sink {
    char name[SCENE_NAME_LEN];
    int line;
    double lo[3], hi[3]; /* particles entering this box are removed (m) */
    double level;        /* an outflow's water level: only fluid above it is removed (m) */
    int has_level;       /* 1 = level given; 0 = the whole box removes */
    int generated;
};

struct scene_gauge {
    char name[SCENE_NAME_LEN];
    int line;
    int axis;            /* normal axis of the gauge plane */
    double position;     /* plane coordinate along axis (m) */
    double lo[3], hi[3]; /* extent in the other axes (m); default: whole domain */
    int generated;
};

/* A measuring point (probe.c), sampled every output.probe_dt into probes.csv. */
enum probe_kind {
    PROBE_LEVEL = 0,    /* depth of water above the point (m) */
    PROBE_PRESSURE = 1, /* pressure at the point (Pa) */
    PROBE_VELOCITY = 2, /* velocity at the point (m/s) */
};
struct scene_probe {
    char name[SCENE_NAME_LEN];
    int line;
    int kind;        /* enum probe_kind */
    double point[3]; /* (m); level: the floor point the depth is measured from */
};

/* An interface plane of one-way nesting (interface.h): the fluid crossing the rectangle along
 * sign * e_axis is recorded into interface_NAME.h5 in the run folder. */
struct scene_interface {
    char name[SCENE_NAME_LEN];
    int line;
    double lo[3], hi[3]; /* the rectangle: a box of zero extent along axis (m) */
    int axis, sign;      /* the recorded direction */
    double interval;     /* recording interval of the replay (s) */
};

struct scene {
    char file[512];            /* scene file path (for messages) */
    char name[SCENE_NAME_LEN]; /* [scene] name */
    int dim;                   /* [scene] dim: 2 or 3 */
    uint64_t seed;             /* [scene] seed for rain and other random choices */
    /* [domain] */
    double lo[3], hi[3]; /* domain box (m); particles leaving it are removed */
    int periodic[3];     /* 1 = periodic along that axis */
    int split_axis;      /* MPI slab axis: 0 = auto, 1 + axis otherwise */
    double rebalance;    /* imbalance (max/mean - 1) that triggers repartitioning */
    int balance_mode;    /* enum balance_mode: what a rank's load is */
    /* [particles] */
    double dx;       /* initial particle spacing (m) */
    double h_factor; /* h = h_factor * dx */
    /* [fluid] material */
    double rho0;  /* reference density (kg/m^3) */
    double nu;    /* kinematic viscosity (m^2/s) */
    double c0;    /* numerical speed of sound (m/s); 0 = automatic */
    double gamma; /* Tait exponent */
    double v_ref; /* expected maximum speed for automatic c0 (m/s); 0 = from sqrt(2 g H) */
    /* [physics] */
    double gravity[3];        /* (m/s^2) */
    int visc_form;            /* enum visc_form */
    int kernel;               /* enum kern_kind (kernel.h): cubic spline or Wendland C2 */
    int eddy_viscosity;       /* Smagorinsky eq. 4 on/off */
    int eddy_model;           /* enum eddy_model */
    double mixing_length_max; /* reach of the mixing-length wall distance (m) */
    double cs;                /* Smagorinsky constant */
    double delta_factor;      /* filter width Delta = delta_factor * h (paper: 2) */
    int density_diffusion;    /* delta-SPH on/off */
    int delta_form;           /* enum delta_form */
    double delta_sph;         /* delta coefficient (Molteni & Colagrossi 2009) */
    double alpha;             /* Monaghan artificial viscosity coefficient; 0 = off */
    /* [wall] */
    int wall_mode;     /* enum wall_mode */
    double hb;         /* near-wall layer thickness h_b (m); 0 = dx */
    int film_normal;   /* enum film_normal: the normal velocity of one-particle films */
    int wall_edges;    /* enum wall_edges: the wall past a convex edge */
    int wall_tension;  /* 0: image pairs repel only (a wall does not pull) */
    int layer_tension; /* 0: density within h_b of a wall not below rho0 */
    double
        wall_sample; /* height above the wall where the wall law reads the velocity (m); 0 = 2 dx, < 0 = at the particle */
    double kappa;      /* von Karman constant */
    double log_b;      /* log-law constant B (smooth wall) */
    double ks;         /* equivalent sand roughness (m); 0 = smooth */
    double bp_spacing; /* boundary-point spacing (m); 0 = dx/2 */
    /* [time] */
    double t_end;  /* end time (s) */
    double cfl;    /* acoustic CFL number */
    double dt_max; /* upper bound on dt (s) */
    double dt_min; /* the run stops as unstable if dt falls below (s) */
    /* [output] */
    double snapshot_dt;   /* simulated time between HDF5 snapshots (s); 0 = only last */
    double csv_dt;        /* simulated time between CSV rows (s) */
    double progress_dt;   /* wall-clock seconds between progress lines */
    double checkpoint_dt; /* simulated time between checkpoints (s); 0 = end only */
    double probe_dt;      /* simulated time between rows of probes.csv (s) */
    /* [render] off-screen frames (src/render.c) */
    double render_dt;                            /* simulated time between frames (s); 0 = no frames */
    int render_width, render_height;             /* image size (px, even: libx264 yuv420p) */
    unsigned render_cameras;                     /* bit set of enum render_camera_kind */
    double cam_eye[3], cam_target[3], cam_up[3]; /* custom camera (m; up: direction) */
    double cam_fov;                              /* vertical field of view (degrees) */
    int render_color_by;                         /* enum render_field */
    int render_colormap;                         /* enum render_colormap */
    double render_min, render_max;               /* colour range in the field's SI unit; equal = automatic */
    double render_point_size;                    /* particle diameter on screen (px); 0 = automatic */
    int render_solids;                           /* 1 = draw boundary points semi-transparent */
    /* objects */
    int nsolid, nfluid, ninflow, nrain, nsink, ngauge;
    struct scene_solid solid[SCENE_MAX_OBJ];
    struct scene_fluid fluid[SCENE_MAX_OBJ];
    struct scene_inflow inflow[SCENE_MAX_OBJ];
    struct scene_rain rain[SCENE_MAX_OBJ];
    struct scene_sink sink[SCENE_MAX_OBJ];
    struct scene_gauge gauge[SCENE_MAX_OBJ];
    int nstreet, ngrate, ngutter;
    struct scene_street street[SCENE_MAX_INLET];
    struct scene_grate grate[SCENE_MAX_INLET];
    int nprobe;
    struct scene_probe probe[SCENE_MAX_OBJ];
    struct scene_gutter gutter[SCENE_MAX_INLET];
    int ninterface;
    struct scene_interface interface[SCENE_MAX_INLET];
};

/* Set every default. */
void scene_defaults(struct scene *sc);
/* Parse file `path` with `noverride` "section.key=value" overrides applied after the file.
 * A file whose [scene] has `base = OTHER.ini` (relative to its folder) is read after OTHER
 * (and OTHER's own base): its keys replace OTHER's, its objects are added, the overrides
 * apply last; scene.name is not taken from a base. Returns ISPH_OK, or ISPH_ERR with
 * "file:line: key: what is wrong (what is allowed)" in e, naming the file (a base or the
 * scene file) and line where the wrong value or header is. */
int scene_load(struct scene *sc, const char *path, const char *const *overrides, int noverride,
               struct err_msg *e);
/* Same from a string (tests); `name` stands for the file in messages and its folder is
 * where a base is read from. */
int scene_load_string(struct scene *sc, const char *name, const char *text, const char *const *overrides,
                      int noverride, struct err_msg *e);
/* Write the fully resolved parameters, defaults included, as a loadable INI file (a scene
 * built on a base is written whole, without base). */
int scene_write_resolved(const struct scene *sc, const char *path, struct err_msg *e);

/* Write the scene-key reference (Markdown) generated from the key table. */
int scene_write_reference(const char *path, struct err_msg *e);

/* Derived quantities. */
double scene_h(const struct scene *sc);          /* smoothing length (m) */
int scene_vertical_axis(const struct scene *sc); /* 1 in 2-D, 2 in 3-D */
double scene_bp_spacing(const struct scene *sc); /* boundary-point spacing (m): bp_spacing or dx/2 */

#endif
