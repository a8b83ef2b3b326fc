/* scene.c - scene file parser (INI via libinih), validation, resolved output.
 *
 * One static table of keys (KEYS below) drives defaults, parsing, validation,
 * scene_write_resolved() and the reference document docs/scene_reference.md
 * (scene_write_reference()). All struct fields are SI; the INI may use unit suffixes.
 *
 * Debian's libinih does not pass line numbers to the handler, so the text is pre-scanned
 * here with the same line rules as inih (comments, [section], key = value) to learn the
 * line of every header and every handler call, in order. Parsing has two phases: first
 * the raw value strings are collected per section/object (unknown and repeated keys are
 * found there), then, once dim is known, values are converted and checked. */
#define _XOPEN_SOURCE 700 /* realpath */
#include "scene.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "inlet.h"
#include "stl.h"

#define DOMAIN_TOL 1e-9 /* m: tolerance of the "inside the domain" checks */
#define MAXK 24         /* keys of one section kind at most */
#define WHY_LEN 512

/* ---------------------------------------------------------------- sections */

enum sec {
    S_SCENE, S_DOMAIN, S_PARTICLES, S_MATERIAL, S_PHYSICS, S_WALL, S_TIME, S_OUTPUT, S_RENDER,
    NGLOBAL,
    K_BOX = NGLOBAL, K_POLYGON, K_PLANE, K_CYLINDER, K_STL, K_FLUID, K_INFLOW, K_RAIN, K_SINK,
    K_GAUGE, K_STREET, K_GRATE,
    NSEC
};
static const char *const SEC_NAME[NSEC] = {
    "scene", "domain", "particles", "fluid", "physics", "wall", "time", "output", "render",
    "box", "polygon", "plane", "cylinder", "stl", "fluid", "inflow", "rain", "sink", "gauge",
    "street", "grate",
};
static const char *const SEC_DESC[NSEC] = {
    "run identity", "simulation box", "resolution", "fluid material", "forces and models",
    "wall treatment", "time stepping", "output intervals",
    "off-screen frames (PNG through OSMesa, see Frames and movies)",
    "axis-aligned box wall (tank or block)", "planar polygon wall (2-D: polyline)",
    "infinite plane wall", "cylinder wall (2-D: circle about p0)",
    "solid from an STL file (3-D; binary or ASCII, closed, fluid outside)", "block of fluid at t = 0",
    "inflow face", "rain region", "particle sink (drain inlet)", "flow-rate gauge plane",
    "street: pavement slab, slopes and curb (3-D; x along the street, curb on the +y side)",
    "grate inlet at the street's curb, with drop shaft, blockage, taper and raised strips (3-D)",
};

/* ---------------------------------------------------------------- units */

enum ukind { U_NONE, U_LEN, U_SPEED, U_FLOW, U_RAIN, U_DROP, U_TIME, U_DENS, U_VISC, U_ACC, NUNIT };
struct unit {
    const char *name;
    double f; /* SI value of one unit */
};
/* First entry = default unit (no suffix); the entry with f == 1 is the SI unit. */
static const struct unit UNITS[NUNIT][4] = {
    [U_NONE] = {{NULL, 0}},
    [U_LEN] = {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {NULL, 0}},
    [U_SPEED] = {{"m/s", 1.0}, {NULL, 0}},
    [U_FLOW] = {{"l/min", 1e-3 / 60.0}, {"l/s", 1e-3}, {"m3/s", 1.0}, {NULL, 0}},
    [U_RAIN] = {{"mm/h", 1e-3 / 3600.0}, {"mm/min", 1e-3 / 60.0}, {"m/s", 1.0}, {NULL, 0}},
    [U_DROP] = {{"mm", 1e-3}, {"m", 1.0}, {NULL, 0}},
    [U_TIME] = {{"s", 1.0}, {"ms", 1e-3}, {"min", 60.0}, {NULL, 0}},
    [U_DENS] = {{"kg/m3", 1.0}, {NULL, 0}},
    [U_VISC] = {{"m2/s", 1.0}, {NULL, 0}},
    [U_ACC] = {{"m/s2", 1.0}, {NULL, 0}},
};

static const char *unit_si(int u)
{
    for (int i = 0; u != U_NONE && UNITS[u][i].name; i++)
        if (UNITS[u][i].f == 1.0) return UNITS[u][i].name;
    return NULL;
}

static void unit_list(int u, char *buf, size_t n)
{
    buf[0] = '\0';
    if (u == U_NONE) {
        snprintf(buf, n, "no unit");
        return;
    }
    size_t l = 0;
    for (int i = 0; UNITS[u][i].name && l < n; i++)
        l += (size_t)snprintf(buf + l, n - l, "%s%s", i ? ", " : "", UNITS[u][i].name);
}

/* ---------------------------------------------------------------- key table */

enum ktype { T_DBL, T_INT, T_U64, T_BOOL, T_ENUM, T_VEC, T_AXES, T_FACES, T_DIR, T_POINTS, T_STR,
             T_VEC3, T_ENUMSET, T_PATH };
static const char *const TYPE_NAME[] = {
    "number", "integer", "integer", "bool", "enum", "vector", "axis list", "face list",
    "direction", "point list", "string", "3 numbers", "enum list", "file path",
};
enum req { OPT = 0, REQ = 1, REQ3D = 2, ONEOF = 3 }; /* ONEOF: inflow velocity | flow_rate */
enum rflag { GE = 1, GT = 2, LE = 4, LT = 8 };

struct key {
    int sec;
    const char *name;
    int type;
    int unit;          /* enum ukind; ranges and defaults are in the default unit */
    int req;           /* enum req */
    const char *def;   /* default as INI text (default unit); NULL = none or computed */
    int rf;            /* range flags (enum rflag) */
    double rlo, rhi;   /* range bounds (default unit) */
    const char *names; /* enum names, '|' separated, index = stored value */
    size_t off, off2;  /* field offset in struct scene or the object struct; off2: T_DIR sign, T_POINTS nvert */
    const char *desc;
};

#define SC(f) offsetof(struct scene, f)
#define SO(f) offsetof(struct scene_solid, f)
#define FL(f) offsetof(struct scene_fluid, f)
#define IN(f) offsetof(struct scene_inflow, f)
#define RA(f) offsetof(struct scene_rain, f)
#define SI(f) offsetof(struct scene_sink, f)
#define GA(f) offsetof(struct scene_gauge, f)
#define ST(f) offsetof(struct scene_street, f)
#define GR(f) offsetof(struct scene_grate, f)

/* Keys of one section are contiguous and in the order written by scene_write_resolved. */
static const struct key KEYS[] = {
    {S_SCENE, "name", T_STR, U_NONE, OPT, NULL, 0, 0, 0, NULL, SC(name), 0,
     "run name (default: file name without .ini)"},
    {S_SCENE, "dim", T_INT, U_NONE, REQ, NULL, GE | LE, 2, 3, NULL, SC(dim), 0,
     "spatial dimension: 2 (x, y; y up) or 3 (x, y, z; z up)"},
    {S_SCENE, "seed", T_U64, U_NONE, OPT, "1", GE, 0, 0, NULL, SC(seed), 0,
     "random seed (rain drops and other random choices)"},

    {S_DOMAIN, "lo", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SC(lo), 0,
     "lower corner of the domain; particles leaving the domain are removed"},
    {S_DOMAIN, "hi", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SC(hi), 0,
     "upper corner of the domain (hi > lo on each axis)"},
    {S_DOMAIN, "periodic", T_AXES, U_NONE, OPT, "none", 0, 0, 0, NULL, SC(periodic), 0,
     "periodic axes: comma list of x, y, z (axis < dim) or none"},
    {S_DOMAIN, "split_axis", T_ENUM, U_NONE, OPT, "auto", 0, 0, 0, "auto|x|y|z", SC(split_axis), 0,
     "axis across which MPI ranks split the domain into slabs (< dim); auto = the longest "
     "horizontal extent of the domain"},
    {S_DOMAIN, "rebalance", T_DBL, U_NONE, OPT, "0.1", GT, 0, 0, NULL, SC(rebalance), 0,
     "load imbalance (max/mean - 1 of particles per rank) above which the ranks' slabs are "
     "recomputed and particles migrate"},
    {S_DOMAIN, "balance", T_ENUM, U_NONE, OPT, "time", 0, 0, 0, "time|count", SC(balance_mode), 0,
     "what balances the ranks: time = particles weighted by each rank's measured work per "
     "particle-step (near-wall particles cost more); count = particles"},

    {S_PARTICLES, "dx", T_DBL, U_LEN, REQ, NULL, GT, 0, 0, NULL, SC(dx), 0,
     "initial particle spacing (smaller than the smallest domain extent)"},
    {S_PARTICLES, "h_factor", T_DBL, U_NONE, OPT, "1.3", GE | LE, 1.0, 2.5, NULL, SC(h_factor), 0,
     "smoothing length h = h_factor * dx"},

    {S_MATERIAL, "rho0", T_DBL, U_DENS, OPT, "998.2", GT, 0, 0, NULL, SC(rho0), 0,
     "reference density (default: water at 20 C, IAPWS)"},
    {S_MATERIAL, "nu", T_DBL, U_VISC, OPT, "1.0034e-6", GE, 0, 0, NULL, SC(nu), 0,
     "kinematic viscosity (default: water at 20 C)"},
    {S_MATERIAL, "c0", T_DBL, U_SPEED, OPT, "0", GE, 0, 0, NULL, SC(c0), 0,
     "numerical speed of sound; 0 = automatic"},
    {S_MATERIAL, "gamma", T_DBL, U_NONE, OPT, "7", GE | LE, 1, 10, NULL, SC(gamma), 0,
     "Tait equation exponent"},
    {S_MATERIAL, "v_ref", T_DBL, U_SPEED, OPT, "0", GE, 0, 0, NULL, SC(v_ref), 0,
     "expected maximum speed for the automatic c0; 0 = sqrt(2 g H)"},

    {S_PHYSICS, "gravity", T_VEC, U_ACC, OPT, NULL, 0, 0, 0, NULL, SC(gravity), 0,
     "gravity vector; default 0, -9.81 in 2-D and 0, 0, -9.81 in 3-D"},
    {S_PHYSICS, "viscosity", T_ENUM, U_NONE, OPT, "morris", 0, 0, 0, "km|morris", SC(visc_form), 0,
     "laminar viscosity form: km (Kajtar & Monaghan) or morris (Morris et al. 1997)"},
    {S_PHYSICS, "eddy_viscosity", T_BOOL, U_NONE, OPT, "off", 0, 0, 0, NULL, SC(eddy_viscosity), 0,
     "Smagorinsky eddy viscosity"},
    {S_PHYSICS, "eddy_model", T_ENUM, U_NONE, OPT, "smagorinsky", 0, 0, 0, "smagorinsky|mixing_length",
     SC(eddy_model), 0,
     "eddy-viscosity length: smagorinsky (Cs Delta, eq. 4) or mixing_length (kappa x wall distance)"},
    {S_PHYSICS, "mixing_length_max", T_DBL, U_LEN, OPT, "0.1", GT, 0, 0, NULL, SC(mixing_length_max), 0,
     "mixing_length model: wall distances are searched up to this (m); l = kappa min(d, this)"},
    {S_PHYSICS, "cs", T_DBL, U_NONE, OPT, "0.12", GE | LE, 0, 0.5, NULL, SC(cs), 0,
     "Smagorinsky constant"},
    {S_PHYSICS, "delta_factor", T_DBL, U_NONE, OPT, "2.0", GT, 0, 0, NULL, SC(delta_factor), 0,
     "Smagorinsky filter width Delta = delta_factor * h"},
    {S_PHYSICS, "density_diffusion", T_BOOL, U_NONE, OPT, "off", 0, 0, 0, NULL,
     SC(density_diffusion), 0, "delta-SPH density diffusion"},
    {S_PHYSICS, "delta", T_DBL, U_NONE, OPT, "0.1", GE | LE, 0, 1, NULL, SC(delta_sph), 0,
     "delta-SPH coefficient (Molteni & Colagrossi 2009)"},
    {S_PHYSICS, "alpha", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 1, NULL, SC(alpha), 0,
     "Monaghan artificial viscosity coefficient (0 = off, the paper's method)"},

    {S_WALL, "mode", T_ENUM, U_NONE, OPT, "no_slip", 0, 0, 0, "no_slip|free_slip|wall_law",
     SC(wall_mode), 0, "wall condition: no_slip, free_slip or wall_law (log law)"},
    {S_WALL, "hb", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, SC(hb), 0,
     "near-wall layer thickness; 0 = dx"},
    {S_WALL, "edges", T_ENUM, U_NONE, OPT, "plane", 0, 0, 0, "plane|edge", SC(wall_edges), 0,
     "the wall past a surface's convex edge (a bar's top, the brink of an opening): plane = the surface's plane carried on (the nearest point's plane); edge = the edge itself (Euclidean distance, no wall law past it; experimental)"},
    {S_WALL, "tension", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SC(wall_tension), 0,
     "on = a wall image pulls like fluid where the water is in tension; off = a wall pushes but does not pull (a particle's pressure term with its images is not let below 0: water separates from a wall instead of clinging to it)"},
    {S_WALL, "layer_tension", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SC(layer_tension), 0,
     "on = water within h_b of a wall may go into tension (eq. 5 as everywhere); off = its density is not let below rho0, as for a film (a clump draining off a narrow bar top both ways stays at atmospheric pressure instead of collapsing in tension)"},
    {S_WALL, "film", T_ENUM, U_NONE, OPT, "momentum", 0, 0, 0, "momentum|eq10", SC(film_normal), 0,
     "wall law, a near-wall particle with no fluid above it (a film one particle thick): momentum = normal velocity from the momentum equation and density not below rho0; eq10 = as the others (paper)"},
    {S_WALL, "sample_height", T_DBL, U_LEN, OPT, "0", 0, 0, 0, NULL, SC(wall_sample), 0,
     "height above the wall at which the wall law reads the flow speed; 0 = 2 dx, negative = at the near-wall particle itself"},
    {S_WALL, "kappa", T_DBL, U_NONE, OPT, "0.41", GT, 0, 0, NULL, SC(kappa), 0,
     "von Karman constant"},
    {S_WALL, "log_b", T_DBL, U_NONE, OPT, "5.2", 0, 0, 0, NULL, SC(log_b), 0,
     "log-law constant B (smooth wall)"},
    {S_WALL, "ks", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, SC(ks), 0,
     "equivalent sand roughness; 0 = smooth"},
    {S_WALL, "bp_spacing", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, SC(bp_spacing), 0,
     "boundary-point spacing; 0 = dx/2"},

    {S_TIME, "t_end", T_DBL, U_TIME, REQ, NULL, GT, 0, 0, NULL, SC(t_end), 0,
     "simulated end time"},
    {S_TIME, "cfl", T_DBL, U_NONE, OPT, "0.2", GT | LE, 0, 1, NULL, SC(cfl), 0,
     "acoustic CFL number"},
    {S_TIME, "dt_max", T_DBL, U_TIME, OPT, "1e-3", GT, 0, 0, NULL, SC(dt_max), 0,
     "upper bound on the time step"},
    {S_TIME, "dt_min", T_DBL, U_TIME, OPT, "1e-9", GT, 0, 0, NULL, SC(dt_min), 0,
     "the run stops as unstable if dt falls below (<= dt_max)"},

    {S_OUTPUT, "snapshot_dt", T_DBL, U_TIME, OPT, "0", GE, 0, 0, NULL, SC(snapshot_dt), 0,
     "simulated time between HDF5 snapshots; 0 = final only"},
    {S_OUTPUT, "csv_dt", T_DBL, U_TIME, OPT, "0.01", GT, 0, 0, NULL, SC(csv_dt), 0,
     "simulated time between CSV rows"},
    {S_OUTPUT, "checkpoint_dt", T_DBL, U_TIME, OPT, "0", GE, 0, 0, NULL, SC(checkpoint_dt), 0,
     "simulated time between checkpoints (s); 0 = only at the end and on SIGTERM/SIGUSR1"},
    {S_OUTPUT, "progress_dt", T_DBL, U_TIME, OPT, "2", GT, 0, 0, NULL, SC(progress_dt), 0,
     "wall-clock seconds between progress lines"},

    {S_RENDER, "dt", T_DBL, U_TIME, OPT, "0", GE, 0, 0, NULL, SC(render_dt), 0,
     "simulated time between frames (frames land on multiples of it, and at the start and end); 0 = no frames"},
    {S_RENDER, "width", T_INT, U_NONE, OPT, "640", GE | LE, 16, 8192, NULL, SC(render_width), 0,
     "image width (px, even: libx264 yuv420p needs even sizes)"},
    {S_RENDER, "height", T_INT, U_NONE, OPT, "360", GE | LE, 16, 8192, NULL, SC(render_height), 0,
     "image height (px, even)"},
    {S_RENDER, "camera", T_ENUMSET, U_NONE, OPT, "side", 0, 0, 0, "side|top|iso|custom", SC(render_cameras), 0,
     "comma list of cameras, one frame series each; presets framed on the domain box (2-D side: the x-y plane "
     "straight on; 3-D side: looking along +y, top: down, iso: oblique); custom: eye, target, up, fov"},
    {S_RENDER, "eye", T_VEC3, U_LEN, OPT, NULL, 0, 0, 0, NULL, SC(cam_eye), 0,
     "custom camera position, 3 numbers also in 2-D (required with camera custom)"},
    {S_RENDER, "target", T_VEC3, U_LEN, OPT, NULL, 0, 0, 0, NULL, SC(cam_target), 0,
     "point the custom camera looks at (required with camera custom, distinct from eye)"},
    {S_RENDER, "up", T_VEC3, U_NONE, OPT, NULL, 0, 0, 0, NULL, SC(cam_up), 0,
     "custom camera up direction (not parallel to target - eye); default: the vertical axis"},
    {S_RENDER, "fov", T_DBL, U_NONE, OPT, "30", GE | LE, 1, 170, NULL, SC(cam_fov), 0,
     "vertical field of view of every camera (degrees)"},
    {S_RENDER, "color_by", T_ENUM, U_NONE, OPT, "speed", 0, 0, 0, "speed|pressure|nut|height|rank",
     SC(render_color_by), 0,
     "particle colour: speed (m/s), pressure (Pa), nut eddy viscosity (m2/s), height along the vertical (m), rank"},
    {S_RENDER, "colormap", T_ENUM, U_NONE, OPT, "viridis", 0, 0, 0, "viridis|jet|gray", SC(render_colormap), 0,
     "colour map from min to max"},
    {S_RENDER, "min", T_DBL, U_NONE, OPT, "0", 0, 0, 0, NULL, SC(render_min), 0,
     "value drawn with the first colour, in the field's SI unit; fixed for the run (no flicker). "
     "min = max = 0: from the scene (speed 0 to sqrt(2 g H), pressure 0 to rho0 g H, height the domain, rank 0 to ranks-1)"},
    {S_RENDER, "max", T_DBL, U_NONE, OPT, "0", 0, 0, 0, NULL, SC(render_max), 0,
     "value drawn with the last colour (> min unless both are 0)"},
    {S_RENDER, "point_size", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 64, NULL, SC(render_point_size), 0,
     "particle diameter on screen (px); 0 = 1.15 dx as seen at the first camera's target (2 to 64 px)"},
    {S_RENDER, "solids", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SC(render_solids), 0,
     "draw the boundary points of the solids semi-transparent"},

    {K_BOX, "lo", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SO(lo), 0, "lower corner"},
    {K_BOX, "hi", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SO(hi), 0, "upper corner (> lo)"},
    {K_BOX, "mode", T_ENUM, U_NONE, OPT, "solid", 0, 0, 0, "solid|hollow", SO(hollow), 0,
     "solid: fluid outside (block); hollow: fluid inside (tank)"},
    {K_BOX, "open", T_FACES, U_NONE, OPT, "none", 0, 0, 0, NULL, SO(open_faces), 0,
     "faces left open (hollow only): comma list of -x, +x, -y, +y, -z, +z or none"},
    {K_BOX, "velocity", T_VEC, U_SPEED, OPT, "0", 0, 0, 0, NULL, SO(velocity), 0,
     "wall velocity seen by no-slip images"},
    {K_BOX, "repeat", T_INT, U_NONE, OPT, "1", GE, 1, 0, NULL, SO(repeat), 0, "number of copies"},
    {K_BOX, "step", T_VEC, U_LEN, OPT, "0", 0, 0, 0, NULL, SO(step), 0, "offset between copies"},

    {K_POLYGON, "vertices", T_POINTS, U_LEN, REQ, NULL, 0, 0, 0, NULL, SO(vert), SO(nvert),
     "2 to 16 points separated by ';' (no space before ';'), each dim numbers separated by commas"},
    {K_POLYGON, "normal", T_VEC, U_NONE, REQ, NULL, 0, 0, 0, NULL, SO(normal), 0,
     "normal pointing into the fluid (nonzero; normalised on load)"},
    {K_POLYGON, "velocity", T_VEC, U_SPEED, OPT, "0", 0, 0, 0, NULL, SO(velocity), 0,
     "wall velocity seen by no-slip images"},
    {K_POLYGON, "repeat", T_INT, U_NONE, OPT, "1", GE, 1, 0, NULL, SO(repeat), 0, "number of copies"},
    {K_POLYGON, "step", T_VEC, U_LEN, OPT, "0", 0, 0, 0, NULL, SO(step), 0, "offset between copies"},

    {K_PLANE, "point", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SO(p0), 0, "a point on the plane"},
    {K_PLANE, "normal", T_VEC, U_NONE, REQ, NULL, 0, 0, 0, NULL, SO(normal), 0,
     "normal pointing into the fluid (nonzero; normalised on load)"},
    {K_PLANE, "velocity", T_VEC, U_SPEED, OPT, "0", 0, 0, 0, NULL, SO(velocity), 0,
     "wall velocity seen by no-slip images"},

    {K_CYLINDER, "p0", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SO(p0), 0,
     "first axis end point (2-D: centre)"},
    {K_CYLINDER, "p1", T_VEC, U_LEN, REQ3D, "0", 0, 0, 0, NULL, SO(p1), 0,
     "second axis end point (required in 3-D, distinct from p0; unused in 2-D)"},
    {K_CYLINDER, "radius", T_DBL, U_LEN, REQ, NULL, GT, 0, 0, NULL, SO(radius), 0, "radius"},
    {K_CYLINDER, "mode", T_ENUM, U_NONE, OPT, "solid", 0, 0, 0, "solid|hollow", SO(hollow), 0,
     "solid: fluid outside (bar); hollow: fluid inside (pipe)"},
    {K_CYLINDER, "caps", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SO(caps), 0,
     "sample the end discs (3-D)"},
    {K_CYLINDER, "velocity", T_VEC, U_SPEED, OPT, "0", 0, 0, 0, NULL, SO(velocity), 0,
     "wall velocity seen by no-slip images"},
    {K_CYLINDER, "repeat", T_INT, U_NONE, OPT, "1", GE, 1, 0, NULL, SO(repeat), 0, "number of copies"},
    {K_CYLINDER, "step", T_VEC, U_LEN, OPT, "0", 0, 0, 0, NULL, SO(step), 0, "offset between copies"},

    {K_STL, "file", T_PATH, U_NONE, REQ, NULL, 0, 0, 0, NULL, SO(path), 0,
     "STL file (binary or ASCII), relative to the scene file's folder; vertex order gives the outward normal"},
    {K_STL, "scale", T_DBL, U_NONE, OPT, "1", GT, 0, 0, NULL, SO(scale), 0,
     "length of one file unit in m (0.001 for a file in mm)"},
    {K_STL, "offset", T_VEC, U_LEN, OPT, "0", 0, 0, 0, NULL, SO(offset), 0,
     "added to every vertex after scaling"},
    {K_STL, "mode", T_ENUM, U_NONE, OPT, "solid", 0, 0, 0, "solid|hollow", SO(hollow), 0,
     "solid: fluid outside; hollow: fluid inside (normals flipped)"},
    {K_STL, "velocity", T_VEC, U_SPEED, OPT, "0", 0, 0, 0, NULL, SO(velocity), 0,
     "wall velocity seen by no-slip images"},
    {K_STL, "repeat", T_INT, U_NONE, OPT, "1", GE, 1, 0, NULL, SO(repeat), 0, "number of copies"},
    {K_STL, "step", T_VEC, U_LEN, OPT, "0", 0, 0, 0, NULL, SO(step), 0, "offset between copies"},

    {K_FLUID, "lo", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, FL(lo), 0,
     "lower corner of the block (inside the domain)"},
    {K_FLUID, "hi", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, FL(hi), 0,
     "upper corner of the block (inside the domain, > lo)"},
    {K_FLUID, "velocity", T_VEC, U_SPEED, OPT, "0", 0, 0, 0, NULL, FL(velocity), 0,
     "initial velocity"},
    {K_FLUID, "pressure", T_ENUM, U_NONE, OPT, "hydrostatic", 0, 0, 0, "hydrostatic|zero",
     FL(pressure), 0, "initial pressure: hydrostatic below surface, or zero"},
    {K_FLUID, "surface", T_DBL, U_LEN, OPT, "0", 0, 0, 0, NULL, FL(surface), 0,
     "free-surface level for the hydrostatic start; 0 (or <= lo) = hi along the vertical axis"},

    {K_INFLOW, "lo", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, IN(lo), 0,
     "lower corner of the face (equal to hi along exactly one axis)"},
    {K_INFLOW, "hi", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, IN(hi), 0, "upper corner of the face"},
    {K_INFLOW, "direction", T_DIR, U_NONE, REQ, NULL, 0, 0, 0, NULL, IN(axis), IN(sign),
     "flow direction +x, -x, +y, -y, +z or -z, normal to the face; not a periodic axis"},
    {K_INFLOW, "velocity", T_DBL, U_SPEED, ONEOF, NULL, GT, 0, 0, NULL, IN(velocity), 0,
     "inflow speed (give velocity or flow_rate, not both)"},
    {K_INFLOW, "flow_rate", T_DBL, U_FLOW, ONEOF, NULL, GT, 0, 0, NULL, IN(flow_rate), 0,
     "volume flow (2-D: per metre of width; stored in m3/s)"},
    {K_INFLOW, "t_start", T_DBL, U_TIME, OPT, "0", GE, 0, 0, NULL, IN(t_start), 0,
     "start of the active interval"},
    {K_INFLOW, "t_end", T_DBL, U_TIME, OPT, "1e30", GT, 0, 0, NULL, IN(t_end), 0,
     "end of the active interval (> t_start)"},

    {K_RAIN, "lo", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, RA(lo), 0,
     "lower corner of the region where drops appear"},
    {K_RAIN, "hi", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, RA(hi), 0, "upper corner of the region"},
    {K_RAIN, "intensity", T_DBL, U_RAIN, REQ, NULL, GT, 0, 0, NULL, RA(intensity), 0,
     "rainfall rate (stored in m/s)"},
    {K_RAIN, "drop_diameter", T_DBL, U_DROP, OPT, "2", GE | LE, 0.1, 6, NULL, RA(drop_diameter), 0,
     "drop diameter for the terminal velocity (stored in m)"},
    {K_RAIN, "initial_speed", T_ENUM, U_NONE, OPT, "terminal", 0, 0, 0, "zero|terminal",
     RA(terminal), 0, "drops start at rest or at the terminal velocity"},
    {K_RAIN, "t_start", T_DBL, U_TIME, OPT, "0", GE, 0, 0, NULL, RA(t_start), 0,
     "start of the active interval"},
    {K_RAIN, "t_end", T_DBL, U_TIME, OPT, "1e30", GT, 0, 0, NULL, RA(t_end), 0,
     "end of the active interval (> t_start)"},

    {K_SINK, "lo", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SI(lo), 0,
     "lower corner; particles entering the box are removed"},
    {K_SINK, "hi", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, SI(hi), 0, "upper corner"},

    {K_GAUGE, "axis", T_ENUM, U_NONE, REQ, NULL, 0, 0, 0, "x|y|z", GA(axis), 0,
     "normal axis of the gauge plane (< dim)"},
    {K_GAUGE, "position", T_DBL, U_LEN, REQ, NULL, 0, 0, 0, NULL, GA(position), 0,
     "plane coordinate along axis (inside the domain)"},
    {K_GAUGE, "lo", T_VEC, U_LEN, OPT, NULL, 0, 0, 0, NULL, GA(lo), 0,
     "lower corner of the plane's extent (default: domain lo)"},
    {K_GAUGE, "hi", T_VEC, U_LEN, OPT, NULL, 0, 0, 0, NULL, GA(hi), 0,
     "upper corner of the plane's extent (default: domain hi)"},

    {K_STREET, "lo", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, ST(lo), 0,
     "pavement slab lower corner: upstream end x, far edge y, slab bottom z (street frame)"},
    {K_STREET, "hi", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, ST(hi), 0,
     "pavement slab upper corner: downstream end x, curb face y, pavement surface z"},
    {K_STREET, "sl", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.2, NULL, ST(sl), 0,
     "longitudinal slope SL (m/m, falling along +x); tilts gravity, so physics.gravity must not be given"},
    {K_STREET, "sx", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.2, NULL, ST(sx), 0,
     "cross slope Sx (m/m, falling toward the curb, +y); tilts gravity"},
    {K_STREET, "curb_height", T_DBL, U_LEN, OPT, "0.15", GE, 0, 0, NULL, ST(curb_height), 0,
     "curb top above the pavement surface; 0 = no curb"},
    {K_STREET, "curb_width", T_DBL, U_LEN, OPT, "0.15", GT, 0, 0, NULL, ST(curb_width), 0,
     "curb thickness along y (behind the curb face)"},

    {K_GRATE, "position", T_DBL, U_LEN, REQ, NULL, 0, 0, 0, NULL, GR(position), 0,
     "x of the opening's upstream edge (inside the street, clear of its ends)"},
    {K_GRATE, "length", T_DBL, U_LEN, REQ, NULL, GT, 0, 0, NULL, GR(length), 0,
     "opening length along the curb (x)"},
    {K_GRATE, "width", T_DBL, U_LEN, REQ, NULL, GT, 0, 0, NULL, GR(width), 0,
     "opening width across the street (y), from the curb face"},
    {K_GRATE, "frame", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, GR(frame), 0,
     "width of the solid frame rim inside the opening (as deep as the bars)"},
    {K_GRATE, "bars", T_ENUM, U_NONE, OPT, "perpendicular", 0, 0, 0, "perpendicular|parallel", GR(bars), 0,
     "bar direction relative to the curb: perpendicular (bars along y, the paper's inlet) or parallel (along x)"},
    {K_GRATE, "bar_width", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, GR(bar_width), 0,
     "bar width; 0 = no bars (an open frame)"},
    {K_GRATE, "bar_depth", T_DBL, U_LEN, OPT, "0.03", GT, 0, 0, NULL, GR(bar_depth), 0,
     "bar and frame depth below the grate top (<= slab thickness - taper_drop)"},
    {K_GRATE, "bar_spacing", T_DBL, U_LEN, OPT, "0.03", GT, 0, 0, NULL, GR(bar_spacing), 0,
     "nominal clear spacing between bars; the bar count is the nearest that fits and the gaps are made equal"},
    {K_GRATE, "shaft_depth", T_DBL, U_LEN, OPT, "0.3", GT, 0, 0, NULL, GR(shaft_depth), 0,
     "depth of the drop shaft's bottom below the grate top; a sink 3 dx thick lies on the bottom"},
    {K_GRATE, "shaft_outlet", T_ENUM, U_NONE, OPT, "sink", 0, 0, 0, "sink|open", GR(shaft_outlet), 0,
     "shaft bottom: sink (a floor with a sink 3 dx thick on it, a free outfall) or open (no floor: the "
     "shaft ends at its depth into what the scene puts there, e.g. a downstream channel)"},
    {K_GRATE, "blockage", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.95, NULL, GR(blockage), 0,
     "fraction of the open area covered by thin plates (2 mm) placed at random from scene.seed; 0 = none"},
    {K_GRATE, "plate_size", T_DBL, U_LEN, OPT, "0.04", GT, 0, 0, NULL, GR(plate_size), 0,
     "side of the square blockage plates (the last plate is shortened to meet the fraction exactly)"},
    {K_GRATE, "taper_length", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, GR(taper_length), 0,
     "length (along y) of the inclined entrance in front of the opening; 0 = none"},
    {K_GRATE, "taper_drop", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, GR(taper_drop), 0,
     "drop of the inclined entrance; the grate top is lowered by it (a depressed inlet)"},
    {K_GRATE, "strip_height", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, GR(strip_height), 0,
     "height of the raised pavement strips on both sides of the opening along the curb; 0 = none"},
    {K_GRATE, "strip_length", T_DBL, U_LEN, OPT, "0.2", GT, 0, 0, NULL, GR(strip_length), 0,
     "length (along x) of each raised strip; their width is the opening's"},
    {K_GRATE, "steady_from", T_DBL, U_TIME, OPT, "0", GE, 0, 0, NULL, GR(steady_from), 0,
     "start of the window over which the steady capture efficiency is averaged; 0 = t_end / 2"},
    {K_GRATE, "map_margin", T_DBL, U_LEN, OPT, "0", GE, 0, 0, NULL, GR(map_margin), 0,
     "margin around the opening covered by the ponding map (clipped to the street); 0 = the opening's width"},
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

/* Every object struct starts with name[SCENE_NAME_LEN] and then int line. */
_Static_assert(offsetof(struct scene_solid, line) == SCENE_NAME_LEN, "object layout");
_Static_assert(offsetof(struct scene_fluid, line) == SCENE_NAME_LEN, "object layout");
_Static_assert(offsetof(struct scene_inflow, line) == SCENE_NAME_LEN, "object layout");
_Static_assert(offsetof(struct scene_rain, line) == SCENE_NAME_LEN, "object layout");
_Static_assert(offsetof(struct scene_sink, line) == SCENE_NAME_LEN, "object layout");
_Static_assert(offsetof(struct scene_gauge, line) == SCENE_NAME_LEN, "object layout");

static const char *const AXIS_NAMES[3] = {"x", "y", "z"};
static const char *axis_name_(int a) { return a >= 0 && a < 3 ? AXIS_NAMES[a] : "?"; }
static const char *const FACE_NAME[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};

/* First table index and count of the keys of section kind s. */
static void sec_keys(int s, int *first, int *n)
{
    *first = -1;
    *n = 0;
    for (int i = 0; i < NKEYS; i++)
        if (KEYS[i].sec == s) {
            if (*first < 0) *first = i;
            (*n)++;
        }
}

static int find_key(int s, const char *name)
{
    int f, n;
    sec_keys(s, &f, &n);
    for (int j = 0; j < n; j++)
        if (strcmp(KEYS[f + j].name, name) == 0) return j;
    return -1;
}

/* ---------------------------------------------------------------- small text helpers */

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
    return s;
}

static int streq_ci(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b)) return 0;
    return *a == *b;
}

/* Index of `v` among the '|' separated `names` (case-insensitive), or -1. */
static int enum_index(const char *names, const char *v)
{
    int i = 0;
    const char *p = names;
    while (*p) {
        const char *q = strchr(p, '|');
        size_t n = q ? (size_t)(q - p) : strlen(p);
        char buf[64];
        snprintf(buf, sizeof buf, "%.*s", (int)n, p);
        if (streq_ci(buf, v)) return i;
        i++;
        if (!q) break;
        p = q + 1;
    }
    return -1;
}

static const char *enum_name(const char *names, int idx, char *buf, size_t n)
{
    const char *p = names;
    for (int i = 0; i < idx && p; i++) {
        p = strchr(p, '|');
        if (p) p++;
    }
    if (!p) {
        snprintf(buf, n, "?");
        return buf;
    }
    const char *q = strchr(p, '|');
    snprintf(buf, n, "%.*s", (int)(q ? (size_t)(q - p) : strlen(p)), p);
    return buf;
}

/* "a|b|c" -> "a, b, c" */
static void enum_list(const char *names, char *buf, size_t n)
{
    size_t l = 0;
    buf[0] = '\0';
    for (const char *p = names; *p && l + 2 < n; p++) {
        if (*p == '|') {
            buf[l++] = ',';
            buf[l++] = ' ';
        } else
            buf[l++] = *p;
    }
    buf[l < n ? l : n - 1] = '\0';
}

static int edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63) la = 63;
    if (lb > 63) lb = 63;
    int d[64][64];
    for (size_t i = 0; i <= la; i++) d[i][0] = (int)i;
    for (size_t j = 0; j <= lb; j++) d[0][j] = (int)j;
    for (size_t i = 1; i <= la; i++)
        for (size_t j = 1; j <= lb; j++) {
            int c = d[i - 1][j - 1] + (tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]));
            if (d[i - 1][j] + 1 < c) c = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < c) c = d[i][j - 1] + 1;
            d[i][j] = c;
        }
    return d[la][lb];
}

/* ---------------------------------------------------------------- value parsing */

/* A number with an optional unit suffix after whitespace. On success *num is the bare
 * number, *f the SI factor of its unit (default unit if none) and *has_unit set. */
static int parse_scalar(const char *txt, int u, double *num, double *f, int *has_unit, char *why,
                        size_t wn)
{
    char ul[128];
    unit_list(u, ul, sizeof ul);
    while (isspace((unsigned char)*txt)) txt++;
    if (!*txt) {
        snprintf(why, wn, "empty value (allowed: a number%s%s)", u ? " with optional unit: " : "",
                 u ? ul : "");
        return -1;
    }
    char *end;
    errno = 0;
    double v = strtod(txt, &end);
    if (end == txt || (*end && !isspace((unsigned char)*end))) {
        snprintf(why, wn, "not a number '%s' (allowed: a number%s%s)", txt,
                 u ? ", optionally followed by a space and a unit: " : "", u ? ul : "");
        return -1;
    }
    if (!isfinite(v)) {
        snprintf(why, wn, "not a finite number '%s' (allowed: a finite number)", txt);
        return -1;
    }
    while (isspace((unsigned char)*end)) end++;
    *num = v;
    *has_unit = 0;
    *f = u ? UNITS[u][0].f : 1.0;
    if (*end) {
        char us[64];
        snprintf(us, sizeof us, "%s", end);
        char *t = trim(us);
        int ok = 0;
        for (int i = 0; u && UNITS[u][i].name; i++)
            if (strcmp(UNITS[u][i].name, t) == 0) {
                *f = UNITS[u][i].f;
                ok = 1;
            }
        if (!ok) {
            snprintf(why, wn, "wrong unit '%s' (allowed: %s)", t, ul);
            return -1;
        }
        *has_unit = 1;
    }
    return 0;
}

/* Text of the allowed range, in the default unit. */
static void range_text(const struct key *k, char *buf, size_t n)
{
    const char *un = k->unit ? UNITS[k->unit][0].name : NULL;
    char r[128] = "";
    if ((k->rf & (GE | GT)) && (k->rf & (LE | LT))) {
        if ((k->rf & GE) && (k->rf & LE))
            snprintf(r, sizeof r, "%g to %g", k->rlo, k->rhi);
        else
            snprintf(r, sizeof r, "%s %g and %s %g", (k->rf & GE) ? ">=" : ">", k->rlo,
                     (k->rf & LE) ? "<=" : "<", k->rhi);
    } else if (k->rf & (GE | GT))
        snprintf(r, sizeof r, "%s %g", (k->rf & GE) ? ">=" : ">", k->rlo);
    else if (k->rf & (LE | LT))
        snprintf(r, sizeof r, "%s %g", (k->rf & LE) ? "<=" : "<", k->rhi);
    else
        snprintf(r, sizeof r, "any");
    snprintf(buf, n, "%s%s%s", r, un ? " " : "", un ? un : "");
}

/* Check v (in the default unit) against the key's range. */
static int check_range(const struct key *k, double v, const char *txt, char *why, size_t wn)
{
    const char *bad = NULL;
    double b = 0;
    if ((k->rf & GE) && !(v >= k->rlo)) bad = ">=", b = k->rlo;
    if ((k->rf & GT) && !(v > k->rlo)) bad = ">", b = k->rlo;
    if ((k->rf & LE) && !(v <= k->rhi)) bad = "<=", b = k->rhi;
    if ((k->rf & LT) && !(v < k->rhi)) bad = "<", b = k->rhi;
    if (!bad) return 0;
    char rt[160];
    range_text(k, rt, sizeof rt);
    snprintf(why, wn, "must be %s %g (got %s; allowed: %s)", bad, b, txt, rt);
    return -1;
}

/* Split s in place at separator c; returns the number of parts (<= maxp; more -> maxp+1). */
static int split(char *s, char c, char **parts, int maxp)
{
    int n = 0;
    for (;;) {
        char *q = strchr(s, c);
        if (q) *q = '\0';
        if (n < maxp) parts[n] = trim(s);
        n++;
        if (!q || n > maxp) return n;
        s = q + 1;
    }
}

/* Parse `cnt` numbers separated by commas from s; a unit after the last one applies to
 * all. *f returns the factor (caller applies it, so points can share one suffix). */
static int parse_numbers(char *s, int u, int cnt, int unit_ok, double *out, double *f, char *why,
                         size_t wn)
{
    char *parts[4];
    int n = split(s, ',', parts, 3);
    if (n != cnt) {
        snprintf(why, wn, "expected %d comma-separated numbers for dim = %d (got %s%d)", cnt, cnt,
                 n > 3 ? "more than " : "", n > 3 ? 3 : n);
        return -1;
    }
    *f = u ? UNITS[u][0].f : 1.0;
    for (int i = 0; i < n; i++) {
        double fi;
        int hu;
        if (parse_scalar(parts[i], u, &out[i], &fi, &hu, why, wn)) return -1;
        if (hu && (i < n - 1 || !unit_ok)) {
            snprintf(why, wn, "unit after '%s' (allowed: one unit after the last number only)", parts[i]);
            return -1;
        }
        if (hu) *f = fi;
    }
    return 0;
}

/* Convert text `txt` for key k into the field at base + k->off. Range checked if `rc`. */
static int parse_value(const struct key *k, const char *txt, int dim, int rc, char *base, char *why,
                       size_t wn)
{
    char tmp[64];
    size_t len = strlen(txt);
    char *buf = malloc(len + 1);
    if (!buf) {
        snprintf(why, wn, "out of memory");
        return -1;
    }
    memcpy(buf, txt, len + 1);
    char *s = trim(buf);
    int rcode = -1;
    void *fp = base + k->off;

    switch (k->type) {
    case T_DBL: {
        double v, f;
        int hu;
        if (parse_scalar(s, k->unit, &v, &f, &hu, why, wn)) break;
        double si = v * f;
        double vd = k->unit ? si / UNITS[k->unit][0].f : si;
        if (rc && check_range(k, vd, s, why, wn)) break;
        *(double *)fp = si;
        rcode = 0;
        break;
    }
    case T_INT:
    case T_U64: {
        char *end;
        errno = 0;
        long long v = 0;
        unsigned long long uv = 0;
        if (k->type == T_INT)
            v = strtoll(s, &end, 10);
        else
            uv = strtoull(s, &end, 10);
        if (!*s || *end || errno || (k->type == T_U64 && strchr(s, '-')) ||
            (k->type == T_INT && (v < -1000000000LL || v > 1000000000LL))) {
            snprintf(why, wn, "not an integer '%s' (allowed: %s)", s,
                     k->type == T_U64 ? "an integer >= 0" : "an integer");
            break;
        }
        if (k->type == T_U64) {
            *(uint64_t *)fp = (uint64_t)uv;
            rcode = 0;
            break;
        }
        if (rc && check_range(k, (double)v, s, why, wn)) break;
        *(int *)fp = (int)v;
        rcode = 0;
        break;
    }
    case T_BOOL: {
        static const char *const yes[] = {"on", "yes", "true", "1"}, *const no[] = {"off", "no", "false", "0"};
        for (int i = 0; i < 4; i++) {
            if (streq_ci(s, yes[i])) *(int *)fp = 1, rcode = 0;
            if (streq_ci(s, no[i])) *(int *)fp = 0, rcode = 0;
        }
        if (rcode) snprintf(why, wn, "not a bool '%s' (allowed: on, off, yes, no, true, false, 1, 0)", s);
        break;
    }
    case T_ENUM: {
        int i = enum_index(k->names, s);
        if (i < 0) {
            char l[128];
            enum_list(k->names, l, sizeof l);
            snprintf(why, wn, "unknown value '%s' (allowed: %s)", s, l);
            break;
        }
        *(int *)fp = i;
        rcode = 0;
        break;
    }
    case T_VEC: {
        double v[3] = {0, 0, 0}, f;
        if (parse_numbers(s, k->unit, dim, 1, v, &f, why, wn)) break;
        double *d = fp;
        for (int i = 0; i < 3; i++) d[i] = i < dim ? v[i] * f : 0.0;
        rcode = 0;
        break;
    }
    case T_VEC3: { /* always 3 numbers: a camera lives in 3-D space also in a 2-D scene */
        double v[3] = {0, 0, 0}, f;
        if (parse_numbers(s, k->unit, 3, 1, v, &f, why, wn)) {
            /* parse_numbers words its message for dim vectors; say what this key wants */
            if (strstr(why, "expected 3 comma-separated numbers"))
                snprintf(why, wn, "expected 3 comma-separated numbers (x, y, z; also in 2-D)");
            break;
        }
        double *d = fp;
        for (int i = 0; i < 3; i++) d[i] = v[i] * f;
        rcode = 0;
        break;
    }
    case T_ENUMSET: {
        char *parts[9];
        int n = split(s, ',', parts, 8);
        unsigned m = 0;
        int i;
        for (i = 0; i < n && i < 8; i++) {
            int j = enum_index(k->names, parts[i]);
            if (j < 0) break;
            m |= 1u << j;
        }
        if (i < n || !m) {
            char l[128];
            enum_list(k->names, l, sizeof l);
            snprintf(why, wn, "%s '%s' (allowed: a comma list of %s)", i < 8 ? "unknown value" : "too many entries",
                     i < n && i < 8 ? parts[i] : s, l);
            break;
        }
        *(unsigned *)fp = m;
        rcode = 0;
        break;
    }
    case T_POINTS: {
        char *pts[SCENE_MAX_POLY + 1];
        int n = split(s, ';', pts, SCENE_MAX_POLY);
        if (n < 2 || n > SCENE_MAX_POLY) {
            snprintf(why, wn, "%s (got %s%d points; allowed: 2 to %d points separated by ';')",
                     n < 2 ? "too few vertices" : "too many vertices", n > SCENE_MAX_POLY ? "more than " : "",
                     n > SCENE_MAX_POLY ? SCENE_MAX_POLY : n, SCENE_MAX_POLY);
            break;
        }
        double v[SCENE_MAX_POLY][3] = {{0}}, f = 1.0;
        int i;
        for (i = 0; i < n; i++) {
            char w2[WHY_LEN - 32];
            if (parse_numbers(pts[i], k->unit, dim, i == n - 1, v[i], &f, w2, sizeof w2)) {
                snprintf(why, wn, "point %d: %.*s", i + 1, (int)sizeof w2, w2);
                break;
            }
        }
        if (i < n) break;
        double (*d)[3] = fp;
        for (i = 0; i < SCENE_MAX_POLY; i++)
            for (int a = 0; a < 3; a++) d[i][a] = (i < n && a < dim) ? v[i][a] * f : 0.0;
        *(int *)(base + k->off2) = n;
        rcode = 0;
        break;
    }
    case T_AXES:
    case T_FACES: {
        int nn = k->type == T_AXES ? 3 : 6;
        const char *const *nm = k->type == T_AXES ? AXIS_NAMES : FACE_NAME;
        const char *allowed = k->type == T_AXES ? (dim == 2 ? "x, y or none" : "x, y, z or none")
                              : (dim == 2 ? "-x, +x, -y, +y or none" : "-x, +x, -y, +y, -z, +z or none");
        int set[6] = {0};
        if (!streq_ci(s, "none")) {
            char *parts[7];
            int n = split(s, ',', parts, 6);
            int i;
            for (i = 0; i < n && i < 6; i++) {
                int j, hit = -1;
                for (j = 0; j < nn; j++)
                    if (streq_ci(parts[i], nm[j])) hit = j;
                int ax = k->type == T_AXES ? hit : hit / 2;
                if (hit < 0 || ax >= dim) break;
                set[hit] = 1;
            }
            if (i < n) {
                snprintf(why, wn, "%s '%s' (allowed: comma list of %s)",
                         i < 6 ? "unknown or unused axis" : "too many entries", i < 6 ? parts[i] : s, allowed);
                break;
            }
        }
        if (k->type == T_AXES)
            for (int a = 0; a < 3; a++) ((int *)fp)[a] = set[a];
        else {
            unsigned m = 0;
            for (int b = 0; b < 6; b++)
                if (set[b]) m |= 1u << b;
            *(unsigned *)fp = m;
        }
        rcode = 0;
        break;
    }
    case T_DIR: {
        int hit = -1;
        for (int j = 0; j < 2 * dim; j++)
            if (streq_ci(s, FACE_NAME[j])) hit = j;
        if (hit < 0) {
            snprintf(why, wn, "unknown direction '%s' (allowed: %s)", s,
                     dim == 2 ? "+x, -x, +y, -y" : "+x, -x, +y, -y, +z, -z");
            break;
        }
        *(int *)fp = hit / 2;
        *(int *)(base + k->off2) = (hit % 2) ? +1 : -1;
        rcode = 0;
        break;
    }
    case T_PATH:
        if (!*s || strlen(s) >= SCENE_PATH_LEN) {
            snprintf(why, wn, "%s (allowed: 1 to %d characters)", *s ? "too long" : "empty",
                     SCENE_PATH_LEN - 1);
            break;
        }
        memset(fp, 0, SCENE_PATH_LEN);
        memcpy(fp, s, strlen(s));
        rcode = 0;
        break;
    case T_STR:
        if (!*s || strlen(s) >= SCENE_NAME_LEN) {
            snprintf(why, wn, "%s (allowed: 1 to %d characters)", *s ? "too long" : "empty",
                     SCENE_NAME_LEN - 1);
            break;
        }
        memset(tmp, 0, sizeof tmp); /* zero tail: equal names give equal bytes */
        snprintf(tmp, sizeof tmp, "%s", s);
        memcpy(fp, tmp, SCENE_NAME_LEN);
        rcode = 0;
        break;
    }
    free(buf);
    return rcode;
}

/* ---------------------------------------------------------------- parse state */

struct slot {
    int kind;             /* enum sec */
    int idx;              /* index in the scene's array of that kind (objects) */
    int line;             /* first header line; 0 = section absent */
    char label[SCENE_NAME_LEN + 16]; /* "particles" or "fluid.column" */
    char *val[MAXK];      /* raw value text per local key, NULL = not given */
    int vline[MAXK];      /* >0 file line, <0 minus override position */
};

struct rec {
    int line;
    int slot; /* -1: not in a usable section */
};

struct state {
    struct scene *sc;
    const char *fname;
    struct err_msg *e;
    struct slot *slot;
    int nslot, capslot;
    struct rec *rec;
    int nrec, caprec, irec;
    int phase1;  /* keep the error with the smallest line, else the first */
    int failed, errline;
};

static void loc(const struct state *st, int line, char *buf, size_t n)
{
    if (line > 0)
        snprintf(buf, n, "%s:%d", st->fname, line);
    else if (line < 0)
        snprintf(buf, n, "-P:%d", -line);
    else
        snprintf(buf, n, "%s", st->fname);
}

static void fail(struct state *st, int line, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void fail(struct state *st, int line, const char *fmt, ...)
{
    if (st->failed && !(st->phase1 && line > 0 && line < st->errline)) return;
    char l[600], m[ERR_MSG_LEN];
    loc(st, line, l, sizeof l);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, sizeof m, fmt, ap);
    va_end(ap);
    err_set(st->e, "%s: %s", l, m);
    st->failed = 1;
    st->errline = line;
}

static void *grow(void *p, int *cap, int need, size_t sz)
{
    if (need <= *cap) return p;
    int nc = *cap ? 2 * *cap : 64;
    while (nc < need) nc *= 2;
    void *q = realloc(p, (size_t)nc * sz);
    if (!q) return NULL;
    *cap = nc;
    return q;
}

static char *obj_base(struct scene *sc, int kind, int idx)
{
    switch (kind) {
    case K_BOX: case K_POLYGON: case K_PLANE: case K_CYLINDER: case K_STL: return (char *)&sc->solid[idx];
    case K_STREET: return (char *)&sc->street[idx];
    case K_GRATE: return (char *)&sc->grate[idx];
    case K_FLUID: return (char *)&sc->fluid[idx];
    case K_INFLOW: return (char *)&sc->inflow[idx];
    case K_RAIN: return (char *)&sc->rain[idx];
    case K_SINK: return (char *)&sc->sink[idx];
    case K_GAUGE: return (char *)&sc->gauge[idx];
    default: return (char *)sc;
    }
}

/* Apply the table defaults of section kind s to base (vectors "0" = zero vector). */
static void apply_defaults(int s, char *base)
{
    int f, n;
    sec_keys(s, &f, &n);
    for (int j = 0; j < n; j++) {
        const struct key *k = &KEYS[f + j];
        if (!k->def) continue;
        if (k->type == T_VEC || k->type == T_VEC3) {
            memset(base + k->off, 0, 3 * sizeof(double));
            continue;
        }
        char why[WHY_LEN];
        if (parse_value(k, k->def, 3, 0, base, why, sizeof why))
            err_fatal("scene key table: bad default for %s.%s: %s", SEC_NAME[s], k->name, why);
    }
}

static int is_solid(int kind) { return kind >= K_BOX && kind <= K_STL; }

static int valid_name(const char *n)
{
    if (!*n) return 0;
    for (; *n; n++)
        if (!isalnum((unsigned char)*n) && *n != '_' && *n != '-') return 0;
    return 1;
}

/* Find or create the slot of section header text `sec` (trimmed) at `line`; -1 on error. */
static int section_slot(struct state *st, const char *sec, int line)
{
    for (int i = 0; i < st->nslot; i++)
        if (strcmp(st->slot[i].label, sec) == 0) {
            if (!st->slot[i].line) st->slot[i].line = line; /* globals exist before their header */
            return i;
        }
    const char *dot = strchr(sec, '.');
    if (!dot) {
        for (int s = 0; s < NGLOBAL; s++)
            if (strcmp(SEC_NAME[s], sec) == 0) {
                st->slot[s].line = line;
                return s;
            }
    } else {
        char kind[32];
        snprintf(kind, sizeof kind, "%.*s", (int)(dot - sec), sec);
        const char *name = dot + 1;
        for (int s = NGLOBAL; s < NSEC; s++) {
            if (strcmp(SEC_NAME[s], kind) != 0) continue;
            if (!valid_name(name) || strlen(name) >= SCENE_NAME_LEN) {
                fail(st, line, "[%s]: bad object name '%s' (allowed: 1 to %d letters, digits, _ and -)",
                     sec, name, SCENE_NAME_LEN - 1);
                return -1;
            }
            struct scene *sc = st->sc;
            int *cnt = is_solid(s) ? &sc->nsolid : s == K_FLUID ? &sc->nfluid : s == K_INFLOW ? &sc->ninflow
                     : s == K_RAIN ? &sc->nrain : s == K_SINK ? &sc->nsink : s == K_STREET ? &sc->nstreet
                     : s == K_GRATE ? &sc->ngrate : &sc->ngauge;
            const int maxn = (s == K_STREET || s == K_GRATE) ? SCENE_MAX_INLET : SCENE_MAX_OBJ;
            if (*cnt >= maxn) {
                fail(st, line, "%s: too many objects (allowed: at most %d %s)", sec, maxn,
                     is_solid(s) ? "solids (box, polygon, plane, cylinder, stl together)" : "of this kind");
                return -1;
            }
            struct slot *ns = grow(st->slot, &st->capslot, st->nslot + 1, sizeof *st->slot);
            if (!ns) {
                fail(st, line, "%s: out of memory", sec);
                return -1;
            }
            st->slot = ns;
            struct slot *sl = &st->slot[st->nslot];
            memset(sl, 0, sizeof *sl);
            sl->kind = s;
            sl->idx = (*cnt)++;
            sl->line = line;
            snprintf(sl->label, sizeof sl->label, "%s", sec);
            char *base = obj_base(sc, s, sl->idx);
            if (is_solid(s)) {
                sc->solid[sl->idx].repeat = 1; /* planes have no repeat key: one copy */
                sc->solid[sl->idx].mesh = -1;
            }
            apply_defaults(s, base);
            snprintf(base, SCENE_NAME_LEN, "%s", name); /* name is the first member of each object */
            *(int *)(base + SCENE_NAME_LEN) = line; /* `line` follows `name` in each object */
            if (is_solid(s))
                sc->solid[sl->idx].kind = s == K_BOX ? SOLID_BOX : s == K_POLYGON ? SOLID_POLYGON
                                        : s == K_PLANE ? SOLID_PLANE : s == K_STL ? SOLID_MESH : SOLID_CYLINDER;
            return st->nslot++;
        }
    }
    /* Unknown: suggest the nearest section. */
    const char *best = NULL;
    int bd = 1 << 30;
    char cand[48];
    for (int s = 0; s < NSEC; s++) {
        int d = edit_distance(dot && s >= NGLOBAL ? (snprintf(cand, sizeof cand, "%.*s", (int)(dot - sec), sec), cand) : sec,
                              SEC_NAME[s]);
        if (d < bd) bd = d, best = SEC_NAME[s];
    }
    fail(st, line,
         "[%s]: unknown section; did you mean '%s'? (allowed: scene, domain, particles, fluid, physics, wall, "
         "time, output, render, box.NAME, polygon.NAME, plane.NAME, cylinder.NAME, stl.NAME, fluid.NAME, "
         "inflow.NAME, rain.NAME, sink.NAME, gauge.NAME, street.NAME, grate.NAME)",
         sec, best);
    return -1;
}

/* inih's scan for a character of `chars` or an inline ';' comment (a ';' after whitespace). */
static char *find_chars_or_comment(char *s, const char *chars)
{
    int was_space = 0;
    while (*s && (!chars || !strchr(chars, *s)) && !(was_space && *s == ';')) {
        was_space = isspace((unsigned char)*s);
        s++;
    }
    return s;
}

/* Pre-scan the text line by line with inih's rules: record every section header (creating
 * slots) and the line of every key = value line, in the order inih calls the handler. */
static int prescan(struct state *st, const char *text)
{
    char *copy = strdup(text);
    if (!copy) {
        fail(st, 0, "out of memory");
        return -1;
    }
    int cur = -2; /* -2: before any section, -1: in a bad section */
    int line = 0;
    char *p = copy;
    while (*p) {
        line++;
        char *eol = strchr(p, '\n');
        if (eol) *eol = '\0';
        char *s = p;
        if (line == 1 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB && (unsigned char)s[2] == 0xBF)
            s += 3;
        s = trim(s);
        if (*s == ';' || *s == '#' || !*s) {
            /* comment or blank */
        } else if (*s == '[') {
            char *end = find_chars_or_comment(s + 1, "]");
            if (*end == ']') {
                *end = '\0';
                char *sec = trim(s + 1);
                cur = section_slot(st, sec, line);
            } else {
                fail(st, line, "syntax error: section header without ']' (allowed: [section])");
                cur = -1;
            }
        } else {
            char *end = find_chars_or_comment(s, "=:");
            if (*end == '=' || *end == ':') {
                struct rec *nr = grow(st->rec, &st->caprec, st->nrec + 1, sizeof *st->rec);
                if (!nr) {
                    fail(st, line, "out of memory");
                    break;
                }
                st->rec = nr;
                st->rec[st->nrec].line = line;
                st->rec[st->nrec].slot = cur;
                st->nrec++;
                if (cur == -2) {
                    *end = '\0';
                    fail(st, line, "%s: key outside any section (allowed: keys after a [section] header)", trim(s));
                }
            } else {
                fail(st, line, "syntax error: expected 'key = value' (got '%.60s')", s);
            }
        }
        if (!eol) break;
        p = eol + 1;
    }
    free(copy);
    return 0;
}

/* Store raw value `value` of key `name` in slot si (from file line `line` or override). */
static void store_value(struct state *st, int si, const char *name, const char *value, int line,
                        int is_override)
{
    struct slot *sl = &st->slot[si];
    int j = find_key(sl->kind, name);
    if (j < 0) {
        int f, n, bd = 1 << 30;
        const char *best = "";
        char all[512];
        size_t l = 0;
        sec_keys(sl->kind, &f, &n);
        all[0] = '\0';
        for (int i = 0; i < n; i++) {
            int d = edit_distance(name, KEYS[f + i].name);
            if (d < bd) bd = d, best = KEYS[f + i].name;
            l += (size_t)snprintf(all + l, sizeof all - l, "%s%s", i ? ", " : "", KEYS[f + i].name);
        }
        fail(st, line, "%s.%s: unknown key; did you mean '%s'? (allowed: %s)", sl->label, name, best, all);
        return;
    }
    if (sl->val[j] && !is_override) {
        char l0[600];
        loc(st, sl->vline[j], l0, sizeof l0);
        fail(st, line, "%s.%s: key given twice in one section (first at %s; allowed: once)", sl->label,
             name, l0);
        return;
    }
    char *v = strdup(value);
    if (!v) {
        fail(st, line, "%s.%s: out of memory", sl->label, name);
        return;
    }
    free(sl->val[j]);
    sl->val[j] = v;
    sl->vline[j] = line;
}

static int ini_cb(void *user, const char *section, const char *name, const char *value)
{
    struct state *st = user;
    (void)section; /* taken from the pre-scan, which is not limited to inih's 50 characters */
    if (st->irec >= st->nrec) return 1; /* cannot happen: the pre-scan follows inih's rules */
    struct rec r = st->rec[st->irec++];
    if (r.slot < 0) return 1;
    store_value(st, r.slot, name, value, r.line, 0);
    return 1;
}

/* Apply "section.key=value" / "kind.NAME.key=value" overrides. */
static void apply_overrides(struct state *st, const char *const *ov, int nov)
{
    for (int i = 0; i < nov && !st->failed; i++) {
        int line = -(i + 1);
        char *buf = strdup(ov[i] ? ov[i] : "");
        if (!buf) {
            fail(st, line, "out of memory");
            return;
        }
        char *eq = strchr(buf, '=');
        char *lhs = buf, *val = NULL;
        if (eq) *eq = '\0', val = trim(eq + 1);
        lhs = trim(lhs);
        char *dot = strrchr(lhs, '.');
        if (!eq || !dot) {
            fail(st, line, "%s: bad override (allowed: section.key=value or kind.NAME.key=value)", lhs);
            free(buf);
            return;
        }
        *dot = '\0';
        const char *key = dot + 1;
        int si = -1;
        for (int s = 0; s < st->nslot; s++)
            if ((s < NGLOBAL || st->slot[s].line) && strcmp(st->slot[s].label, lhs) == 0) si = s;
        if (si < 0)
            fail(st, line, "%s.%s: unknown section or object '%s' (allowed: a global section or an object "
                 "of the scene file)", lhs, key, lhs);
        else
            store_value(st, si, key, val, line, 1);
        free(buf);
    }
}

/* ---------------------------------------------------------------- conversion and checks */

static int given(const struct slot *sl, const char *key)
{
    int j = find_key(sl->kind, key);
    return j >= 0 && sl->val[j] != NULL;
}

/* Convert every given value of slot sl; report missing required keys. */
static void convert_slot(struct state *st, struct slot *sl, char *base)
{
    int f, n;
    sec_keys(sl->kind, &f, &n);
    for (int j = 0; j < n && !st->failed; j++) {
        const struct key *k = &KEYS[f + j];
        if (!sl->val[j]) {
            if (k->req == REQ || (k->req == REQ3D && st->sc->dim == 3)) {
                char ex[160] = "";
                if (k->type == T_VEC || k->type == T_POINTS)
                    snprintf(ex, sizeof ex, "%d numbers%s%s", st->sc->dim, k->unit ? " in " : "",
                             k->unit ? UNITS[k->unit][0].name : "");
                else if (k->type == T_ENUM)
                    enum_list(k->names, ex, sizeof ex);
                else if (k->type == T_DIR)
                    snprintf(ex, sizeof ex, "+x, -x, +y, -y, +z, -z");
                else
                    range_text(k, ex, sizeof ex);
                fail(st, sl->line, "%s.%s: missing required key (allowed: %s)", sl->label, k->name, ex);
            }
            continue;
        }
        char why[WHY_LEN];
        if (parse_value(k, sl->val[j], st->sc->dim, 1, base, why, sizeof why))
            fail(st, sl->vline[j], "%s.%s: %s", sl->label, k->name, why);
    }
}

static int key_line(const struct slot *sl, const char *key)
{
    int j = find_key(sl->kind, key);
    return (j >= 0 && sl->val[j]) ? sl->vline[j] : sl->line;
}

/* Line for a cross check: the object's header, or -P:N if the value came from an override. */
static int obj_line(const struct slot *sl, const char *key)
{
    int j = find_key(sl->kind, key);
    return (j >= 0 && sl->val[j] && sl->vline[j] < 0) ? sl->vline[j] : sl->line;
}

/* lo < hi on every axis except `skip`. */
static void check_box(struct state *st, const struct slot *sl, const double *lo, const double *hi, int skip)
{
    for (int a = 0; a < st->sc->dim && !st->failed; a++)
        if (a != skip && !(lo[a] < hi[a]))
            fail(st, obj_line(sl, "hi"), "%s.hi: must be > lo along %s (%s = %g <= lo %g)", sl->label, axis_name_(a),
                 axis_name_(a), hi[a], lo[a]);
}

/* lo, hi inside the domain on every axis except `skip`. */
static void check_inside(struct state *st, const struct slot *sl, const double *lo, const double *hi, int skip)
{
    const struct scene *sc = st->sc;
    for (int a = 0; a < sc->dim && !st->failed; a++) {
        if (a == skip) continue;
        if (lo[a] < sc->lo[a] - DOMAIN_TOL)
            fail(st, obj_line(sl, "lo"), "%s.lo: outside the domain (%s = %g < domain.lo %g)", sl->label, axis_name_(a),
                 lo[a], sc->lo[a]);
        else if (hi[a] > sc->hi[a] + DOMAIN_TOL)
            fail(st, obj_line(sl, "hi"), "%s.hi: outside the domain (%s = %g > domain.hi %g)", sl->label, axis_name_(a),
                 hi[a], sc->hi[a]);
    }
}

/* Normalise in place unless already unit length to rounding (keeps write/load exact). */
static int normalise(double *n)
{
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 0)) return -1;
    if (fabs(l - 1.0) > 4 * DBL_EPSILON)
        for (int a = 0; a < 3; a++) n[a] /= l;
    return 0;
}

static void check_objects(struct state *st)
{
    struct scene *sc = st->sc;
    const int dim = sc->dim;
    for (int i = NGLOBAL; i < st->nslot && !st->failed; i++) {
        struct slot *sl = &st->slot[i];
        switch (sl->kind) {
        case K_BOX: {
            struct scene_solid *o = &sc->solid[sl->idx];
            check_box(st, sl, o->lo, o->hi, -1);
            if (!o->hollow && o->open_faces)
                fail(st, key_line(sl, "open"), "%s.open: open faces need mode = hollow (allowed: none with mode = solid)",
                     sl->label);
            break;
        }
        case K_POLYGON:
        case K_PLANE: {
            struct scene_solid *o = &sc->solid[sl->idx];
            if (normalise(o->normal))
                fail(st, key_line(sl, "normal"), "%s.normal: zero vector (allowed: a nonzero vector)", sl->label);
            break;
        }
        case K_CYLINDER: {
            struct scene_solid *o = &sc->solid[sl->idx];
            if (dim == 3 && o->p0[0] == o->p1[0] && o->p0[1] == o->p1[1] && o->p0[2] == o->p1[2])
                fail(st, key_line(sl, "p1"), "%s.p1: equal to p0 (allowed: a point distinct from p0)", sl->label);
            break;
        }
        case K_STL: {
            struct scene_solid *o = &sc->solid[sl->idx];
            if (dim != 3) {
                fail(st, sl->line, "%s: STL solids need dim = 3 (got %d)", sl->label, dim);
                break;
            }
            /* a relative path is read from the scene file's folder; stored absolute so that
             * the resolved params.ini loads from anywhere */
            char full[2 * SCENE_PATH_LEN + 600], real[4096];
            const char *slash = strrchr(sc->file, '/');
            if (o->path[0] == '/' || !slash)
                snprintf(full, sizeof full, "%s", o->path);
            else
                snprintf(full, sizeof full, "%.*s/%s", (int)(slash - sc->file), sc->file, o->path);
            struct err_msg e2 = {{0}};
            struct stl_mesh mesh;
            if (stl_read(full, o->scale, o->offset, &mesh, &e2) != ISPH_OK) {
                fail(st, key_line(sl, "file"), "%s.file: %s", sl->label, e2.text);
                break;
            }
            if (realpath(full, real) && strlen(real) < SCENE_PATH_LEN) {
                memset(o->path, 0, sizeof o->path);
                memcpy(o->path, real, strlen(real));
            }
            o->mesh = stl_register(&mesh);
            break;
        }
        case K_STREET:
        case K_GRATE:
            if (dim != 3) fail(st, sl->line, "%s: streets and grates need dim = 3 (got %d)", sl->label, dim);
            else if (sl->kind == K_STREET)
                check_box(st, sl, sc->street[sl->idx].lo, sc->street[sl->idx].hi, -1);
            break;
        case K_FLUID: {
            struct scene_fluid *o = &sc->fluid[sl->idx];
            check_box(st, sl, o->lo, o->hi, -1);
            check_inside(st, sl, o->lo, o->hi, -1);
            break;
        }
        case K_INFLOW: {
            struct scene_inflow *o = &sc->inflow[sl->idx];
            int hv = given(sl, "velocity"), hf = given(sl, "flow_rate");
            if (hv == hf) {
                fail(st, hv ? key_line(sl, "flow_rate") : sl->line, "%s.%s: %s (allowed: exactly one of velocity, flow_rate)",
                     sl->label, hv ? "flow_rate" : "velocity", hv ? "both velocity and flow_rate given" : "neither velocity nor flow_rate given");
                break;
            }
            int zero = -1, nzero = 0;
            for (int a = 0; a < dim; a++)
                if (o->lo[a] == o->hi[a]) zero = a, nzero++;
            if (nzero != 1) {
                fail(st, obj_line(sl, "hi"), "%s.hi: the face must have zero extent along exactly one axis (%d axes with lo = hi; allowed: 1)",
                     sl->label, nzero);
                break;
            }
            if (o->axis != zero) {
                fail(st, key_line(sl, "direction"), "%s.direction: axis %s is not the face normal (allowed: +%s or -%s)",
                     sl->label, axis_name_(o->axis), axis_name_(zero), axis_name_(zero));
                break;
            }
            if (sc->periodic[o->axis]) {
                fail(st, key_line(sl, "direction"), "%s.direction: inflow along periodic axis %s (allowed: a non-periodic axis)",
                     sl->label, axis_name_(o->axis));
                break;
            }
            check_box(st, sl, o->lo, o->hi, zero);
            check_inside(st, sl, o->lo, o->hi, -1);
            if (!st->failed && !(o->t_end > o->t_start))
                fail(st, key_line(sl, "t_end"), "%s.t_end: must be > t_start (got %g <= %g)", sl->label, o->t_end, o->t_start);
            break;
        }
        case K_RAIN: {
            struct scene_rain *o = &sc->rain[sl->idx];
            check_box(st, sl, o->lo, o->hi, -1);
            check_inside(st, sl, o->lo, o->hi, -1);
            if (!st->failed && !(o->t_end > o->t_start))
                fail(st, key_line(sl, "t_end"), "%s.t_end: must be > t_start (got %g <= %g)", sl->label, o->t_end, o->t_start);
            break;
        }
        case K_SINK: {
            struct scene_sink *o = &sc->sink[sl->idx];
            check_box(st, sl, o->lo, o->hi, -1);
            check_inside(st, sl, o->lo, o->hi, -1);
            break;
        }
        case K_GAUGE: {
            struct scene_gauge *o = &sc->gauge[sl->idx];
            if (o->axis >= dim) {
                fail(st, key_line(sl, "axis"), "%s.axis: axis %s in a %d-D scene (allowed: %s)", sl->label,
                     axis_name_(o->axis), dim, dim == 2 ? "x, y" : "x, y, z");
                break;
            }
            if (!given(sl, "lo")) memcpy(o->lo, sc->lo, sizeof o->lo);
            if (!given(sl, "hi")) memcpy(o->hi, sc->hi, sizeof o->hi);
            int a = o->axis;
            if (o->position < sc->lo[a] - DOMAIN_TOL || o->position > sc->hi[a] + DOMAIN_TOL) {
                fail(st, obj_line(sl, "position"), "%s.position: outside the domain (%s = %g %s domain.%s %g)", sl->label, axis_name_(a),
                     o->position, o->position < sc->lo[a] ? "<" : ">", o->position < sc->lo[a] ? "lo" : "hi",
                     o->position < sc->lo[a] ? sc->lo[a] : sc->hi[a]);
                break;
            }
            check_box(st, sl, o->lo, o->hi, a);
            check_inside(st, sl, o->lo, o->hi, a);
            break;
        }
        }
    }
}

/* [render]: even sizes, a range with max > min, a custom camera that can see. */
static void check_render(struct state *st)
{
    struct scene *sc = st->sc;
    struct slot *r = &st->slot[S_RENDER];
    if (sc->render_width % 2)
        fail(st, key_line(r, "width"), "render.width: must be even (got %d px; allowed: even 16 to 8192 px, "
             "libx264 yuv420p needs even sizes)", sc->render_width);
    else if (sc->render_height % 2)
        fail(st, key_line(r, "height"), "render.height: must be even (got %d px; allowed: even 16 to 8192 px, "
             "libx264 yuv420p needs even sizes)", sc->render_height);
    else if ((given(r, "min") || given(r, "max")) && !(sc->render_min == 0 && sc->render_max == 0) &&
             !(sc->render_max > sc->render_min))
        fail(st, key_line(r, given(r, "max") ? "max" : "min"), "render.max: must be > render.min (got max %g <= min %g; "
             "allowed: max > min, or both 0 for the automatic range)", sc->render_max, sc->render_min);
    if (st->failed) return;
    if (!given(r, "up")) {
        sc->cam_up[0] = sc->cam_up[1] = sc->cam_up[2] = 0.0;
        sc->cam_up[scene_vertical_axis(sc)] = 1.0;
    }
    if (!(sc->render_cameras & (1u << RCAM_CUSTOM))) return;
    if (!given(r, "eye") || !given(r, "target")) {
        const char *k = !given(r, "eye") ? "eye" : "target";
        fail(st, key_line(r, "camera"), "render.%s: missing, needed by camera = custom (allowed: 3 numbers in m)", k);
        return;
    }
    double d[3], l2 = 0, u2 = 0, c2 = 0;
    for (int a = 0; a < 3; a++) {
        d[a] = sc->cam_target[a] - sc->cam_eye[a];
        l2 += d[a] * d[a];
        u2 += sc->cam_up[a] * sc->cam_up[a];
    }
    if (!(l2 > 0)) {
        fail(st, key_line(r, "target"), "render.target: equal to render.eye (allowed: a point distinct from eye)");
        return;
    }
    if (!(u2 > 0)) {
        fail(st, key_line(r, "up"), "render.up: zero vector (allowed: a nonzero direction not parallel to target - eye)");
        return;
    }
    const double *u = sc->cam_up;
    double cx = d[1] * u[2] - d[2] * u[1], cy = d[2] * u[0] - d[0] * u[2], cz = d[0] * u[1] - d[1] * u[0];
    c2 = cx * cx + cy * cy + cz * cz;
    if (c2 < 1e-12 * l2 * u2) /* sin(angle) < 1e-6: no right-hand direction for the image */
        fail(st, key_line(r, "up"), "render.up: parallel to the view direction target - eye (allowed: a direction "
             "not parallel to it, e.g. the vertical axis)");
}

static void check_globals(struct state *st)
{
    struct scene *sc = st->sc;
    struct slot *dom = &st->slot[S_DOMAIN], *par = &st->slot[S_PARTICLES], *tim = &st->slot[S_TIME];
    for (int a = 0; a < sc->dim && !st->failed; a++)
        if (!(sc->hi[a] > sc->lo[a]))
            fail(st, key_line(dom, "hi"), "domain.hi: must be > domain.lo along %s (%s = %g <= lo %g)", axis_name_(a),
                 axis_name_(a), sc->hi[a], sc->lo[a]);
    if (st->failed) return;
    double ext = INFINITY;
    int ea = 0;
    for (int a = 0; a < sc->dim; a++)
        if (sc->hi[a] - sc->lo[a] < ext) ext = sc->hi[a] - sc->lo[a], ea = a;
    if (!(sc->dx < ext)) {
        fail(st, key_line(par, "dx"), "particles.dx: must be smaller than the smallest domain extent (got %g m; "
             "allowed: < %g m, the extent along %s)", sc->dx, ext, axis_name_(ea));
        return;
    }
    if (sc->split_axis > sc->dim)
        fail(st, key_line(dom, "split_axis"), "domain.split_axis: axis %s in a %d-D scene (allowed: auto, %s)",
             axis_name_(sc->split_axis - 1), sc->dim, sc->dim == 2 ? "x, y" : "x, y, z");
    if (sc->dt_min > sc->dt_max)
        fail(st, key_line(tim, "dt_min"), "time.dt_min: must be <= dt_max (got %g s > %g s)", sc->dt_min, sc->dt_max);
    if (!st->failed) check_render(st);
}

/* Core of scene_load / scene_load_string. */
static int load_text(struct scene *sc, const char *fname, const char *text, const char *const *ov, int nov,
                     struct err_msg *e)
{
    scene_defaults(sc);
    snprintf(sc->file, sizeof sc->file, "%s", fname ? fname : "(string)");
    sc->dim = 0; /* required: set by the file */
    struct state st = {.sc = sc, .fname = sc->file, .e = e, .phase1 = 1};
    st.slot = calloc(64, sizeof *st.slot);
    if (!st.slot) return err_set(e, "%s: out of memory", sc->file);
    st.capslot = 64;
    st.nslot = NGLOBAL;
    for (int s = 0; s < NGLOBAL; s++) {
        st.slot[s].kind = s;
        st.slot[s].idx = -1;
        snprintf(st.slot[s].label, sizeof st.slot[s].label, "%s", SEC_NAME[s]);
    }
    if (!text) text = "";

    prescan(&st, text);
    /* inih settings: no multi-line values (an indented key is a key), lines of any length. */
    bool ml = ini_allow_multiline, us = ini_use_stack, ar = ini_allow_realloc;
    int mx = ini_max_line;
    ini_allow_multiline = false;
    ini_use_stack = false;
    ini_allow_realloc = true;
    size_t tl = strlen(text);
    ini_max_line = tl + 16 < 1u << 30 ? (int)tl + 16 : 1 << 30;
    int rc = ini_parse_string(text, ini_cb, &st);
    ini_allow_multiline = ml;
    ini_use_stack = us;
    ini_allow_realloc = ar;
    ini_max_line = mx;
    if (rc > 0) fail(&st, rc, "syntax error (allowed: [section], key = value, ; comment)");
    else if (rc < 0) fail(&st, 0, "cannot parse (libinih error %d)", rc);

    st.phase1 = 0;
    if (!st.failed) apply_overrides(&st, ov, nov);

    /* dim first: vectors need it. */
    if (!st.failed) {
        struct slot *ss = &st.slot[S_SCENE];
        int j = find_key(S_SCENE, "dim");
        char why[WHY_LEN];
        if (!ss->val[j])
            fail(&st, ss->line, "scene.dim: missing required key (allowed: 2, 3)");
        else if (parse_value(&KEYS[j], ss->val[j], 3, 1, (char *)sc, why, sizeof why))
            fail(&st, ss->vline[j], "scene.dim: %s", why);
    }
    for (int s = 0; s < NGLOBAL && !st.failed; s++) convert_slot(&st, &st.slot[s], (char *)sc);
    for (int i = NGLOBAL; i < st.nslot && !st.failed; i++)
        convert_slot(&st, &st.slot[i], obj_base(sc, st.slot[i].kind, st.slot[i].idx));

    if (!st.failed) {
        if (!given(&st.slot[S_PHYSICS], "gravity")) {
            sc->gravity[0] = sc->gravity[1] = sc->gravity[2] = 0.0;
            sc->gravity[sc->dim - 1] = -9.81;
        }
        if (!given(&st.slot[S_SCENE], "name")) {
            const char *b = strrchr(sc->file, '/');
            b = b ? b + 1 : sc->file;
            size_t n = strlen(b);
            if (n > 4 && strcmp(b + n - 4, ".ini") == 0) n -= 4;
            if (n >= SCENE_NAME_LEN) n = SCENE_NAME_LEN - 1;
            memset(sc->name, 0, sizeof sc->name);
            for (size_t i = 0; i < n; i++) sc->name[i] = (isspace((unsigned char)b[i]) || b[i] == ';') ? '_' : b[i];
            if (!n) snprintf(sc->name, sizeof sc->name, "scene");
        }
        check_globals(&st);
    }
    if (!st.failed) check_objects(&st);
    if (!st.failed && (sc->nstreet || sc->ngrate)) {
        /* the inlet building blocks become boxes, a mesh, sinks and gauges (inlet.c) */
        if (inlet_expand(sc, given(&st.slot[S_PHYSICS], "gravity"), e) != ISPH_OK) {
            st.failed = 1;
        }
    }
    if (!st.failed && sc->nfluid + sc->ninflow + sc->nrain == 0)
        fail(&st, 0, "no fluid: the scene needs at least one [fluid.NAME], [inflow.NAME] or [rain.NAME] section");

    for (int i = 0; i < st.nslot; i++)
        for (int j = 0; j < MAXK; j++) free(st.slot[i].val[j]);
    free(st.slot);
    free(st.rec);
    return st.failed ? ISPH_ERR : ISPH_OK;
}

/* ---------------------------------------------------------------- public API */

void scene_defaults(struct scene *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->dim = 2;
    for (int s = 0; s < NGLOBAL; s++) apply_defaults(s, (char *)sc);
    snprintf(sc->name, sizeof sc->name, "scene");
    sc->gravity[1] = -9.81; /* 2-D default; 3-D scenes get it on z after dim is known */
}

int scene_load_string(struct scene *sc, const char *name, const char *text, const char *const *overrides,
                      int noverride, struct err_msg *e)
{
    return load_text(sc, name, text, overrides, noverride, e);
}

int scene_load(struct scene *sc, const char *path, const char *const *overrides, int noverride,
               struct err_msg *e)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        int er = errno;
        scene_defaults(sc);
        return err_set(e, "%s: cannot open: %s", path, strerror(er));
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    int rerr = 0;
    while (buf) {
        errno = 0;
        size_t r = fread(buf + n, 1, cap - n - 1, f);
        n += r;
        if (ferror(f)) rerr = errno ? errno : EIO; /* e.g. EISDIR for a directory */
        if (n + 1 < cap || rerr) break;
        char *nb = realloc(buf, cap * 2);
        if (!nb) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    fclose(f);
    if (!buf) return err_set(e, "%s: out of memory", path);
    if (rerr) {
        free(buf);
        scene_defaults(sc);
        return err_set(e, "%s: cannot read: %s", path, strerror(rerr));
    }
    buf[n] = '\0';
    int rc = load_text(sc, path, buf, overrides, noverride, e);
    free(buf);
    return rc;
}

double scene_h(const struct scene *sc) { return sc->h_factor * sc->dx; }

int scene_vertical_axis(const struct scene *sc) { return sc->dim - 1; }

double scene_bp_spacing(const struct scene *sc) { return sc->bp_spacing > 0.0 ? sc->bp_spacing : 0.5 * sc->dx; }

/* ---------------------------------------------------------------- output */

/* Shortest of %.15g..%.17g that reads back as exactly v (so write -> load is exact). */
static const char *fmt_num(double v, char *buf, size_t n)
{
    for (int p = 15; p <= 17; p++) {
        snprintf(buf, n, "%.*g", p, v);
        if (strtod(buf, NULL) == v) break;
    }
    return buf;
}

static void fmt_vec(char *buf, size_t n, const double *v, int dim, const char *sep)
{
    size_t l = 0;
    char t[32];
    buf[0] = '\0';
    for (int a = 0; a < dim && l < n; a++)
        l += (size_t)snprintf(buf + l, n - l, "%s%s", a ? sep : "", fmt_num(v[a], t, sizeof t));
}

/* Value of key k at base as INI text in SI units. */
static void fmt_value(const struct key *k, const char *base, int dim, char *buf, size_t n)
{
    const void *fp = base + k->off;
    const char *si = unit_si(k->unit);
    char t[64];
    switch (k->type) {
    case T_DBL: snprintf(buf, n, "%s%s%s", fmt_num(*(const double *)fp, t, sizeof t), si ? " " : "", si ? si : ""); break;
    case T_INT: snprintf(buf, n, "%d", *(const int *)fp); break;
    case T_U64: snprintf(buf, n, "%llu", (unsigned long long)*(const uint64_t *)fp); break;
    case T_BOOL: snprintf(buf, n, "%s", *(const int *)fp ? "on" : "off"); break;
    case T_ENUM: snprintf(buf, n, "%s", enum_name(k->names, *(const int *)fp, t, sizeof t)); break;
    case T_STR: case T_PATH: snprintf(buf, n, "%s", (const char *)fp); break;
    case T_VEC: {
        char v[256];
        fmt_vec(v, sizeof v, fp, dim, ", ");
        snprintf(buf, n, "%s%s%s", v, si ? " " : "", si ? si : "");
        break;
    }
    case T_VEC3: {
        char v[256];
        fmt_vec(v, sizeof v, fp, 3, ", ");
        snprintf(buf, n, "%s%s%s", v, si ? " " : "", si ? si : "");
        break;
    }
    case T_ENUMSET: {
        size_t l = 0;
        buf[0] = '\0';
        for (int b = 0; b < 8; b++)
            if (((*(const unsigned *)fp >> b) & 1u) && l < n)
                l += (size_t)snprintf(buf + l, n - l, "%s%s", l ? ", " : "", enum_name(k->names, b, t, sizeof t));
        break;
    }
    case T_POINTS: {
        int nv = *(const int *)(base + k->off2);
        const double (*d)[3] = fp;
        size_t l = 0;
        buf[0] = '\0';
        for (int i = 0; i < nv && l < n; i++) {
            char v[256];
            fmt_vec(v, sizeof v, d[i], dim, ",");
            l += (size_t)snprintf(buf + l, n - l, "%s%s", i ? ";" : "", v); /* no space before ';' */
        }
        if (l < n && si) snprintf(buf + l, n - l, " %s", si);
        break;
    }
    case T_AXES:
    case T_FACES: {
        size_t l = 0;
        buf[0] = '\0';
        for (int b = 0; b < (k->type == T_AXES ? 3 : 6); b++) {
            int on = k->type == T_AXES ? ((const int *)fp)[b] : (int)((*(const unsigned *)fp >> b) & 1u);
            if (on && l < n)
                l += (size_t)snprintf(buf + l, n - l, "%s%s", l ? ", " : "", k->type == T_AXES ? axis_name_(b) : FACE_NAME[b]);
        }
        if (!l) snprintf(buf, n, "none");
        break;
    }
    case T_DIR: {
        int ax = *(const int *)fp, sg = *(const int *)(base + k->off2);
        snprintf(buf, n, "%c%s", sg < 0 ? '-' : '+', axis_name_(ax));
        break;
    }
    }
}

static void write_section(FILE *f, int s, const char *label, const char *base, const struct scene *sc)
{
    int first, n;
    sec_keys(s, &first, &n);
    fprintf(f, "\n[%s]\n", label);
    for (int j = 0; j < n; j++) {
        const struct key *k = &KEYS[first + j];
        if (s == K_INFLOW && k->req == ONEOF) {
            /* exactly one of velocity / flow_rate may be written */
            const struct scene_inflow *o = (const struct scene_inflow *)base;
            int use_flow = o->flow_rate != 0.0;
            if (strcmp(k->name, "flow_rate") == 0 ? !use_flow : use_flow) {
                fprintf(f, "; %s: not used (%s given)\n", k->name, use_flow ? "flow_rate" : "velocity");
                continue;
            }
        }
        char v[2048];
        fmt_value(k, base, sc->dim, v, sizeof v);
        fprintf(f, "%s = %s ; %s\n", k->name, v, k->desc);
    }
}

int scene_write_resolved(const struct scene *sc, const char *path, struct err_msg *e)
{
    FILE *f = fopen(path, "w");
    if (!f) return err_set(e, "%s: cannot open for writing: %s", path, strerror(errno));
    fprintf(f, "; Resolved scene parameters of %s, every key with its SI unit (inletsph).\n", sc->file);
    for (int s = 0; s < NGLOBAL; s++) write_section(f, s, SEC_NAME[s], (const char *)sc, sc);
    char label[SCENE_NAME_LEN + 16];
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *o = &sc->solid[i];
        if (o->generated) continue; /* made again from [street]/[grate] on load */
        int s = o->kind == SOLID_BOX ? K_BOX : o->kind == SOLID_POLYGON ? K_POLYGON
              : o->kind == SOLID_PLANE ? K_PLANE : o->kind == SOLID_MESH ? K_STL : K_CYLINDER;
        snprintf(label, sizeof label, "%s.%s", SEC_NAME[s], o->name);
        write_section(f, s, label, (const char *)o, sc);
    }
#define WRITE_OBJS(arr, cnt, s)                                                          \
    for (int i = 0; i < sc->cnt; i++) {                                                  \
        if (s == K_SINK && sc->sink[i].generated) continue;                              \
        if (s == K_GAUGE && sc->gauge[i].generated) continue;                            \
        snprintf(label, sizeof label, "%s.%s", SEC_NAME[s], sc->arr[i].name);            \
        write_section(f, s, label, (const char *)&sc->arr[i], sc);                       \
    }
    WRITE_OBJS(fluid, nfluid, K_FLUID)
    WRITE_OBJS(inflow, ninflow, K_INFLOW)
    WRITE_OBJS(rain, nrain, K_RAIN)
    WRITE_OBJS(sink, nsink, K_SINK)
    WRITE_OBJS(gauge, ngauge, K_GAUGE)
    WRITE_OBJS(street, nstreet, K_STREET)
    WRITE_OBJS(grate, ngrate, K_GRATE)
#undef WRITE_OBJS
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) return err_set(e, "%s: cannot write: %s", path, strerror(errno ? errno : EIO));
    return ISPH_OK;
}

/* Reference document (docs/scene_reference.md) generated from the key table, so that the
 * two cannot disagree; a unit test compares it with the file in the repository. */
int scene_write_reference(const char *path, struct err_msg *e)
{
    FILE *f = fopen(path, "w");
    if (!f) return err_set(e, "%s: cannot open for writing: %s", path, strerror(errno));
    fprintf(f,
            "# Scene file reference\n\n"
            "Generated from the key table in `src/scene.c` (`scene_write_reference`); a unit test\n"
            "checks that this file matches it. Scene files are INI files read with libinih.\n\n"
            "## Example\n\n"
            "```ini\n"
            "; 2-D dam break: a water column collapses in an open tank.\n"
            "[scene]\n"
            "dim = 2\n"
            "[domain]\n"
            "lo = 0, 0\n"
            "hi = 60, 30 cm          ; one unit after the last component applies to all\n"
            "[particles]\n"
            "dx = 4 mm\n"
            "[box.tank]\n"
            "lo = 0, 0\n"
            "hi = 0.6, 0.3\n"
            "mode = hollow\n"
            "open = +y\n"
            "[fluid.column]\n"
            "lo = 0, 0\n"
            "hi = 0.1, 0.2\n"
            "[inflow.gutter]\n"
            "lo = 0.5, 0.25\n"
            "hi = 0.5, 0.28          ; zero extent along x: the face\n"
            "direction = -x\n"
            "flow_rate = 20 l/min    ; 2-D: per metre of width\n"
            "[sink.inlet]\n"
            "lo = 0.3, 0\n"
            "hi = 0.35, 0.01\n"
            "[time]\n"
            "t_end = 250 ms\n"
            "```\n\n"
            "## Syntax\n\n"
            "- `[section]` for the global sections, `[kind.NAME]` for objects (NAME: letters, digits,\n"
            "  `_`, `-`). Each distinct NAME is one object, in file order; repeating a header continues\n"
            "  the same object. A key may be given once per section.\n"
            "- `;` starts a comment: at the start of a line, or after whitespace inside a line.\n"
            "  Lines starting with `#` are comments too.\n"
            "- Numbers may carry a unit after a space (`dx = 1 cm`); without one the key's default\n"
            "  unit (first in the unit column) applies. Values are stored in SI units.\n"
            "- Vectors have `dim` comma-separated numbers; in 2-D the third component is 0.\n"
            "- Bools: on, off, yes, no, true, false, 1, 0. Enum names and bools ignore case.\n"
            "- Polygon vertices: points separated by `;` with no space before the `;`\n"
            "  (a `;` after a space starts a comment), e.g. `vertices = 0,0;1,0;1,0.5`.\n"
            "- Overrides on the command line: `-P section.key=value` or `-P kind.NAME.key=value`,\n"
            "  applied after the file with the same checks; errors are reported as `-P:N:`.\n"
            "- Errors read `FILE:LINE: section.key: what is wrong (what is allowed)`.\n\n"
            "Checks after parsing: lo < hi on every axis of every box (except the inflow face axis);\n"
            "fluid blocks, rain regions, sinks, inflow faces and gauge planes inside the domain\n"
            "(tolerance 1e-9 m); at least one fluid, inflow or rain object; dx smaller than the\n"
            "smallest domain extent; no inflow along a periodic axis; dt_min <= dt_max;\n"
            "t_end > t_start for inflows and rain; open faces only on hollow boxes.\n\n"
            "Limits: %d objects of each kind (solids: box, polygon, plane, cylinder and stl together),\n"
            "%d polygon vertices, %d streets and %d grates.\n\n"
            "Streets and grates (issue 4) are built from the other objects when the scene is loaded\n"
            "(`src/inlet.c`): the pavement slab, curb, frame, bars, strips and plates become boxes,\n"
            "the tapered entrance a closed mesh, the drop shaft four walls and a floor (one-sided\n"
            "polygons facing in) with a sink on its floor (no floor and no sink with `shaft_outlet =\n"
            "open`), and every grate gets gauges `NAME_captured` (grate plane),\n"
            "`NAME_front`, `NAME_back` (the halves of the opening, away from and next to the curb)\n"
            "and `NAME_carryover` (the plane x = downstream edge of the opening). The street is flat\n"
            "in its own frame and gravity is tilted by SL and Sx. `--check` prints each grate's bar\n"
            "count, gaps, open area and open-area ratio, and blockage. The slab's and the curb's\n"
            "bottom faces are not sampled into boundary points when no water can reach them (every\n"
            "shaft closed, no fluid block, inflow face or rain box below the slab, z not periodic;\n"
            "`--check` says which): at dx = 4 cm they were 46 %% of the street's points.\n",
            SCENE_MAX_OBJ, SCENE_MAX_POLY, SCENE_MAX_INLET, SCENE_MAX_INLET);
    for (int s = 0; s < NSEC; s++) {
        int first, n;
        sec_keys(s, &first, &n);
        fprintf(f, "\n## [%s%s]: %s\n\n", SEC_NAME[s], s >= NGLOBAL ? ".NAME" : "", SEC_DESC[s]);
        fprintf(f, "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n");
        for (int j = 0; j < n; j++) {
            const struct key *k = &KEYS[first + j];
            char unit[96], def[96], range[160], type[160];
            if (k->unit) unit_list(k->unit, unit, sizeof unit);
            else snprintf(unit, sizeof unit, "-");
            if (k->req == REQ) snprintf(def, sizeof def, "REQUIRED");
            else if (k->req == REQ3D) snprintf(def, sizeof def, "REQUIRED in 3-D");
            else if (k->req == ONEOF) snprintf(def, sizeof def, "velocity or flow_rate REQUIRED");
            else if (!k->def) snprintf(def, sizeof def, "see meaning");
            else snprintf(def, sizeof def, "%s", k->def);
            if (k->type == T_ENUM) {
                char l[96];
                enum_list(k->names, l, sizeof l);
                snprintf(type, sizeof type, "enum: %s", l);
            } else
                snprintf(type, sizeof type, "%s", TYPE_NAME[k->type]);
            if (k->rf) range_text(k, range, sizeof range);
            else snprintf(range, sizeof range, "-");
            fprintf(f, "| %s | %s | %s | %s | %s | %s |\n", k->name, type, unit, def, range, k->desc);
        }
    }
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) return err_set(e, "%s: cannot write", path);
    return ISPH_OK;
}
