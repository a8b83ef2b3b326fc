/* scene_keys.c - the scene's sections, units and key table, and lookups in them.
 *
 * One static table of keys (scene_keys below) drives defaults, parsing, validation,
 * scene_write_resolved() and the reference document docs/scene_reference.md
 * (scene_write_reference()). All struct fields are SI; the INI may use unit suffixes. */
#include <ctype.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "grate_types.h"
#include "scene_internal.h"

/* ---------------------------------------------------------------- sections */

const char *const scene_sec_name[NSEC] = {
    "scene",  "domain", "particles", "fluid",  "physics",  "wall",   "time",  "output",
    "render", "box",    "polygon",   "plane",  "cylinder", "stl",    "fluid", "inflow",
    "rain",   "sink",   "gauge",     "street", "grate",    "gutter", "probe", "interface",
};
const char *const scene_sec_desc[NSEC] = {
    "run identity",
    "simulation box",
    "resolution",
    "fluid material",
    "forces and models",
    "wall treatment",
    "time stepping",
    "output intervals",
    "off-screen frames (PNG through OSMesa, see Frames and movies)",
    "axis-aligned box wall (tank or block)",
    "planar polygon wall (2-D: polyline)",
    "infinite plane wall",
    "cylinder wall (2-D: circle about p0)",
    "solid from an STL file (3-D; binary or ASCII, closed, fluid outside)",
    "block of fluid at t = 0",
    "inflow face",
    "rain region",
    "particle sink (drain inlet)",
    "flow-rate gauge plane",
    "street: pavement slab, slopes and curb (3-D; x along the street, curb on the +y side)",
    "grate inlet at the street's curb, with drop shaft, blockage, taper and raised strips (3-D)",
    "gutter inflow on the street: HEC-22's uniform gutter flow (eq. 4-2) in the triangle between the curb "
    "face and the pavement (3-D)",
    "measuring point: water level, pressure or velocity, sampled into probes.csv (docs/running.md)",
    "interface plane of one-way nesting: every fluid particle crossing it is recorded into "
    "interface_NAME.h5, which a finer run replays as an inflow (inflow.from; docs/nesting.md)",
};

/* ---------------------------------------------------------------- units */

/* First entry = default unit (no suffix); the entry with f == 1 is the SI unit. */
const struct scene_unit scene_units[NUNIT][4] = {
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

const char *scene_unit_si(int u)
{
    for (int i = 0; u != U_NONE && scene_units[u][i].name; i++)
        if (scene_units[u][i].f == 1.0) return scene_units[u][i].name;
    return NULL;
}

void scene_unit_list(int u, char *buf, size_t n)
{
    buf[0] = '\0';
    if (u == U_NONE) {
        snprintf(buf, n, "no unit");
        return;
    }
    size_t l = 0;
    for (int i = 0; scene_units[u][i].name && l < n; i++)
        l += (size_t)snprintf(buf + l, n - l, "%s%s", i ? ", " : "", scene_units[u][i].name);
}

/* ---------------------------------------------------------------- key table */

const char *const scene_type_name[NTYPE] = {
    "number",    "integer",    "integer", "bool",      "enum",      "vector",    "axis list", "face list",
    "direction", "point list", "string",  "3 numbers", "enum list", "file path", "file path",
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
#define GU(f) offsetof(struct scene_gutter, f)
#define PR(f) offsetof(struct scene_probe, f)
#define IF(f) offsetof(struct scene_interface, f)

/* Keys of one section are contiguous and in the order written by scene_write_resolved. */
const struct scene_key scene_keys[] = {
    {S_SCENE, "name", T_STR, U_NONE, OPT, NULL, 0, 0, 0, NULL, SC(name), 0,
     "run name (default: file name without .ini)"},
    {S_SCENE, "dim", T_INT, U_NONE, REQ, NULL, GE | LE, 2, 3, NULL, SC(dim), 0,
     "spatial dimension: 2 (x, y; y up) or 3 (x, y, z; z up)"},
    {S_SCENE, "seed", T_U64, U_NONE, OPT, "1", GE, 0, 0, NULL, SC(seed), 0,
     "random seed (rain drops and other random choices)"},
    {S_SCENE, "base", T_BASE, U_NONE, OPT, NULL, 0, 0, 0, NULL, 0, 0,
     "base scene file (default: none), relative to the folder of the file that names it: it is read "
     "first, then this file's keys replace its keys (same section or object, same key) and this "
     "file's objects are added; -P overrides apply last. A base may have its own base (not in a "
     "cycle); errors in it name it and its lines. scene.name is not taken from the base: the scene "
     "is named by its own name key or file. params.ini holds the merged scene, without base"},

    {S_DOMAIN, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SC(lo), 0,
     "lower corner of the domain; particles leaving the domain are removed"},
    {S_DOMAIN, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SC(hi), 0,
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

    {S_MATERIAL, "rho0", T_DBL, U_DENS, OPT, "998.2", GT | LE, 0, 1e5, NULL, SC(rho0), 0,
     "reference density (default: water at 20 C, IAPWS)"},
    {S_MATERIAL, "nu", T_DBL, U_VISC, OPT, "1.0034e-6", GE | LE, 0, 1, NULL, SC(nu), 0,
     "kinematic viscosity (default: water at 20 C)"},
    {S_MATERIAL, "c0", T_DBL, U_SPEED, OPT, "0", GE | LE, 0, 1e5, NULL, SC(c0), 0,
     "numerical speed of sound; 0 = automatic"},
    {S_MATERIAL, "gamma", T_DBL, U_NONE, OPT, "7", GE | LE, 1, 10, NULL, SC(gamma), 0,
     "Tait equation exponent"},
    {S_MATERIAL, "v_ref", T_DBL, U_SPEED, OPT, "0", GE | LE, 0, SCENE_SPEED_MAX, NULL, SC(v_ref), 0,
     "expected maximum speed for the automatic c0; 0 = sqrt(2 g H)"},

    {S_PHYSICS, "gravity", T_VEC, U_ACC, OPT, NULL, GE | LE, -1000, 1000, NULL, SC(gravity), 0,
     "gravity vector; default 0, -9.81 in 2-D and 0, 0, -9.81 in 3-D"},
    {S_PHYSICS, "kernel", T_ENUM, U_NONE, OPT, "cubic", 0, 0, 0, "cubic|wendland", SC(kernel), 0,
     "SPH kernel, support 2h: cubic (the M4 spline, paper eq. 6) or wendland (Wendland C2: particles at rest "
     "do not pair; docs/speed_accuracy.md, \"Long runs\")"},
    {S_PHYSICS, "viscosity", T_ENUM, U_NONE, OPT, "morris", 0, 0, 0, "km|morris", SC(visc_form), 0,
     "laminar viscosity form: km (Kajtar & Monaghan) or morris (Morris et al. 1997)"},
    {S_PHYSICS, "eddy_viscosity", T_BOOL, U_NONE, OPT, "off", 0, 0, 0, NULL, SC(eddy_viscosity), 0,
     "Smagorinsky eddy viscosity"},
    {S_PHYSICS, "eddy_model", T_ENUM, U_NONE, OPT, "smagorinsky", 0, 0, 0, "smagorinsky|mixing_length",
     SC(eddy_model), 0,
     "eddy-viscosity length: smagorinsky (Cs Delta, eq. 4) or mixing_length (kappa x wall distance)"},
    {S_PHYSICS, "mixing_length_max", T_DBL, U_LEN, OPT, "0.1", GT | LE, 0, 1000, NULL, SC(mixing_length_max),
     0, "mixing_length model: wall distances are searched up to this (m); l = kappa min(d, this)"},
    {S_PHYSICS, "cs", T_DBL, U_NONE, OPT, "0.12", GE | LE, 0, 0.5, NULL, SC(cs), 0, "Smagorinsky constant"},
    {S_PHYSICS, "delta_factor", T_DBL, U_NONE, OPT, "2.0", GT | LE, 0, 10, NULL, SC(delta_factor), 0,
     "Smagorinsky filter width Delta = delta_factor * h"},
    {S_PHYSICS, "density_diffusion", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SC(density_diffusion), 0,
     "delta-SPH density diffusion (on: the speed-accuracy chart and the stability map, "
     "docs/speed_accuracy.md)"},
    {S_PHYSICS, "delta_form", T_ENUM, U_NONE, OPT, "molteni", 0, 0, 0, "molteni|fourtakas", SC(delta_form), 0,
     "delta-SPH's density difference: molteni (rho_a - rho_b) or fourtakas (less its hydrostatic part rho0 "
     "g.r_ab / c0^2, Fourtakas et al. 2019)"},
    {S_PHYSICS, "delta", T_DBL, U_NONE, OPT, "0.1", GE | LE, 0, 1, NULL, SC(delta_sph), 0,
     "delta-SPH coefficient (Molteni & Colagrossi 2009)"},
    {S_PHYSICS, "alpha", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 1, NULL, SC(alpha), 0,
     "Monaghan artificial viscosity coefficient (0 = off, the paper's method)"},

    {S_WALL, "mode", T_ENUM, U_NONE, OPT, "no_slip", 0, 0, 0, "no_slip|free_slip|wall_law", SC(wall_mode), 0,
     "wall condition: no_slip, free_slip or wall_law (log law)"},
    {S_WALL, "hb", T_DBL, U_LEN, OPT, "0", GE | LE, 0, 1000, NULL, SC(hb), 0,
     "near-wall layer thickness; 0 = dx"},
    {S_WALL, "edges", T_ENUM, U_NONE, OPT, "plane", 0, 0, 0, "plane|edge", SC(wall_edges), 0,
     "the wall past a surface's convex edge (a bar's top, the brink of an opening): plane = the surface's "
     "plane carried on (the nearest point's plane); edge = the edge itself (Euclidean distance, no wall law "
     "past it; experimental)"},
    {S_WALL, "tension", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SC(wall_tension), 0,
     "on = a wall image pulls like fluid where the water is in tension; off = a wall pushes but does not "
     "pull (a particle's pressure term with its images is not let below 0: water separates from a wall "
     "instead of clinging to it)"},
    {S_WALL, "layer_tension", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SC(layer_tension), 0,
     "on = water within h_b of a wall may go into tension (eq. 5 as everywhere); off = its density is not "
     "let below rho0, as for a film (a clump draining off a narrow bar top both ways stays at atmospheric "
     "pressure instead of collapsing in tension)"},
    {S_WALL, "film", T_ENUM, U_NONE, OPT, "momentum", 0, 0, 0, "momentum|eq10", SC(film_normal), 0,
     "wall law, a near-wall particle with no fluid above it (a film one particle thick): momentum = normal "
     "velocity from the momentum equation and density not below rho0; eq10 = as the others (paper)"},
    {S_WALL, "sample_height", T_DBL, U_LEN, OPT, "0", GE | LE, -1000, 1000, NULL, SC(wall_sample), 0,
     "height above the wall at which the wall law reads the flow speed; 0 = 2 dx, negative = at the "
     "near-wall particle itself"},
    {S_WALL, "kappa", T_DBL, U_NONE, OPT, "0.41", GT | LE, 0, 1, NULL, SC(kappa), 0, "von Karman constant"},
    {S_WALL, "log_b", T_DBL, U_NONE, OPT, "5.2", GE | LE, -100, 100, NULL, SC(log_b), 0,
     "log-law constant B (smooth wall)"},
    {S_WALL, "ks", T_DBL, U_LEN, OPT, "0", GE | LE, 0, 1, NULL, SC(ks), 0,
     "equivalent sand roughness; 0 = smooth"},
    {S_WALL, "bp_spacing", T_DBL, U_LEN, OPT, "0", GE | LE, 0, 1000, NULL, SC(bp_spacing), 0,
     "boundary-point spacing; 0 = dx/2"},

    {S_TIME, "t_end", T_DBL, U_TIME, REQ, NULL, GT | LE, 0, 1e7, NULL, SC(t_end), 0, "simulated end time"},
    {S_TIME, "cfl", T_DBL, U_NONE, OPT, "0.2", GT | LE, 0, 1, NULL, SC(cfl), 0, "acoustic CFL number"},
    {S_TIME, "dt_max", T_DBL, U_TIME, OPT, "1e-3", GT | LE, 0, 1e3, NULL, SC(dt_max), 0,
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
    {S_OUTPUT, "probe_dt", T_DBL, U_TIME, OPT, "0.01", GT, 0, 0, NULL, SC(probe_dt), 0,
     "simulated time between rows of probes.csv (at k x probe_dt, as every output); used only by "
     "scenes with [probe.NAME] objects"},

    {S_RENDER, "dt", T_DBL, U_TIME, OPT, "0", GE, 0, 0, NULL, SC(render_dt), 0,
     "simulated time between frames (frames land on multiples of it, and at the start and end); 0 = no "
     "frames"},
    {S_RENDER, "width", T_INT, U_NONE, OPT, "640", GE | LE, 16, 8192, NULL, SC(render_width), 0,
     "image width (px, even: libx264 yuv420p needs even sizes)"},
    {S_RENDER, "height", T_INT, U_NONE, OPT, "360", GE | LE, 16, 8192, NULL, SC(render_height), 0,
     "image height (px, even)"},
    {S_RENDER, "camera", T_ENUMSET, U_NONE, OPT, "side", 0, 0, 0, "side|top|iso|custom", SC(render_cameras),
     0,
     "comma list of cameras, one frame series each; presets framed on the domain box (2-D side: the x-y "
     "plane "
     "straight on; 3-D side: looking along +y, top: down, iso: oblique); custom: eye, target, up, fov"},
    {S_RENDER, "eye", T_VEC3, U_LEN, OPT, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SC(cam_eye),
     0, "custom camera position, 3 numbers also in 2-D (required with camera custom)"},
    {S_RENDER, "target", T_VEC3, U_LEN, OPT, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     SC(cam_target), 0, "point the custom camera looks at (required with camera custom, distinct from eye)"},
    {S_RENDER, "up", T_VEC3, U_NONE, OPT, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SC(cam_up),
     0, "custom camera up direction (not parallel to target - eye); default: the vertical axis"},
    {S_RENDER, "fov", T_DBL, U_NONE, OPT, "30", GE | LE, 1, 170, NULL, SC(cam_fov), 0,
     "vertical field of view of every camera (degrees)"},
    {S_RENDER, "color_by", T_ENUM, U_NONE, OPT, "speed", 0, 0, 0, "speed|pressure|nut|height|rank",
     SC(render_color_by), 0,
     "particle colour: speed (m/s), pressure (Pa), nut eddy viscosity (m2/s), height along the vertical (m), "
     "rank"},
    {S_RENDER, "colormap", T_ENUM, U_NONE, OPT, "viridis", 0, 0, 0, "viridis|jet|gray", SC(render_colormap),
     0, "colour map from min to max"},
    {S_RENDER, "min", T_DBL, U_NONE, OPT, "0", GE | LE, -1e15, 1e15, NULL, SC(render_min), 0,
     "value drawn with the first colour, in the field's SI unit; fixed for the run (no flicker). "
     "min = max = 0: from the scene (speed 0 to sqrt(2 g H), pressure 0 to rho0 g H, height the domain, rank "
     "0 to ranks-1)"},
    {S_RENDER, "max", T_DBL, U_NONE, OPT, "0", GE | LE, -1e15, 1e15, NULL, SC(render_max), 0,
     "value drawn with the last colour (> min unless both are 0)"},
    {S_RENDER, "point_size", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 64, NULL, SC(render_point_size), 0,
     "particle diameter on screen (px); 0 = 1.15 dx as seen at the first camera's target (2 to 64 px)"},
    {S_RENDER, "solids", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SC(render_solids), 0,
     "draw the boundary points of the solids semi-transparent"},

    {K_BOX, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(lo), 0,
     "lower corner"},
    {K_BOX, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(hi), 0,
     "upper corner (> lo)"},
    {K_BOX, "mode", T_ENUM, U_NONE, OPT, "solid", 0, 0, 0, "solid|hollow", SO(hollow), 0,
     "solid: fluid outside (block); hollow: fluid inside (tank)"},
    {K_BOX, "open", T_FACES, U_NONE, OPT, "none", 0, 0, 0, NULL, SO(open_faces), 0,
     "faces left open (hollow only): comma list of -x, +x, -y, +y, -z, +z or none"},
    {K_BOX, "velocity", T_VEC, U_SPEED, OPT, "0", GE | LE, -SCENE_SPEED_MAX, SCENE_SPEED_MAX, NULL,
     SO(velocity), 0, "wall velocity seen by no-slip images"},
    {K_BOX, "repeat", T_INT, U_NONE, OPT, "1", GE | LE, 1, SCENE_MAX_REPEAT, NULL, SO(repeat), 0,
     "number of copies"},
    {K_BOX, "step", T_VEC, U_LEN, OPT, "0", GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(step), 0,
     "offset between copies"},

    {K_POLYGON, "vertices", T_POINTS, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     SO(vert), SO(nvert),
     "2 to 16 points separated by ';' (no space before ';'), each dim numbers separated by commas"},
    {K_POLYGON, "normal", T_VEC, U_NONE, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     SO(normal), 0, "normal pointing into the fluid (nonzero; normalised on load)"},
    {K_POLYGON, "velocity", T_VEC, U_SPEED, OPT, "0", GE | LE, -SCENE_SPEED_MAX, SCENE_SPEED_MAX, NULL,
     SO(velocity), 0, "wall velocity seen by no-slip images"},
    {K_POLYGON, "repeat", T_INT, U_NONE, OPT, "1", GE | LE, 1, SCENE_MAX_REPEAT, NULL, SO(repeat), 0,
     "number of copies"},
    {K_POLYGON, "step", T_VEC, U_LEN, OPT, "0", GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(step), 0,
     "offset between copies"},

    {K_PLANE, "point", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(p0), 0,
     "a point on the plane"},
    {K_PLANE, "normal", T_VEC, U_NONE, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     SO(normal), 0, "normal pointing into the fluid (nonzero; normalised on load)"},
    {K_PLANE, "velocity", T_VEC, U_SPEED, OPT, "0", GE | LE, -SCENE_SPEED_MAX, SCENE_SPEED_MAX, NULL,
     SO(velocity), 0, "wall velocity seen by no-slip images"},

    {K_CYLINDER, "p0", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(p0), 0,
     "first axis end point (2-D: centre)"},
    {K_CYLINDER, "p1", T_VEC, U_LEN, REQ3D, "0", GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(p1), 0,
     "second axis end point (required in 3-D, distinct from p0; unused in 2-D)"},
    {K_CYLINDER, "radius", T_DBL, U_LEN, REQ, NULL, GT | LE, 0, SCENE_COORD_MAX, NULL, SO(radius), 0,
     "radius"},
    {K_CYLINDER, "mode", T_ENUM, U_NONE, OPT, "solid", 0, 0, 0, "solid|hollow", SO(hollow), 0,
     "solid: fluid outside (bar); hollow: fluid inside (pipe)"},
    {K_CYLINDER, "caps", T_BOOL, U_NONE, OPT, "on", 0, 0, 0, NULL, SO(caps), 0, "sample the end discs (3-D)"},
    {K_CYLINDER, "velocity", T_VEC, U_SPEED, OPT, "0", GE | LE, -SCENE_SPEED_MAX, SCENE_SPEED_MAX, NULL,
     SO(velocity), 0, "wall velocity seen by no-slip images"},
    {K_CYLINDER, "repeat", T_INT, U_NONE, OPT, "1", GE | LE, 1, SCENE_MAX_REPEAT, NULL, SO(repeat), 0,
     "number of copies"},
    {K_CYLINDER, "step", T_VEC, U_LEN, OPT, "0", GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(step),
     0, "offset between copies"},

    {K_STL, "file", T_PATH, U_NONE, REQ, NULL, 0, 0, 0, NULL, SO(path), 0,
     "STL file (binary or ASCII), relative to the scene file's folder; vertex order gives the outward "
     "normal"},
    {K_STL, "scale", T_DBL, U_NONE, OPT, "1", GE | LE, 1e-9, 1e9, NULL, SO(scale), 0,
     "length of one file unit in m (0.001 for a file in mm)"},
    {K_STL, "offset", T_VEC, U_LEN, OPT, "0", GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(offset), 0,
     "added to every vertex after scaling"},
    {K_STL, "mode", T_ENUM, U_NONE, OPT, "solid", 0, 0, 0, "solid|hollow", SO(hollow), 0,
     "solid: fluid outside; hollow: fluid inside (normals flipped)"},
    {K_STL, "velocity", T_VEC, U_SPEED, OPT, "0", GE | LE, -SCENE_SPEED_MAX, SCENE_SPEED_MAX, NULL,
     SO(velocity), 0, "wall velocity seen by no-slip images"},
    {K_STL, "repeat", T_INT, U_NONE, OPT, "1", GE | LE, 1, SCENE_MAX_REPEAT, NULL, SO(repeat), 0,
     "number of copies"},
    {K_STL, "step", T_VEC, U_LEN, OPT, "0", GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SO(step), 0,
     "offset between copies"},

    {K_FLUID, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, FL(lo), 0,
     "lower corner of the block (inside the domain)"},
    {K_FLUID, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, FL(hi), 0,
     "upper corner of the block (inside the domain, > lo)"},
    {K_FLUID, "velocity", T_VEC, U_SPEED, OPT, "0", GE | LE, -SCENE_SPEED_MAX, SCENE_SPEED_MAX, NULL,
     FL(velocity), 0, "initial velocity"},
    {K_FLUID, "pressure", T_ENUM, U_NONE, OPT, "hydrostatic", 0, 0, 0, "hydrostatic|zero", FL(pressure), 0,
     "initial pressure: hydrostatic below surface, or zero"},
    {K_FLUID, "surface", T_DBL, U_LEN, OPT, "0", GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     FL(surface), 0,
     "free-surface level for the hydrostatic start; 0 (or <= lo) = hi along the vertical axis"},

    {K_INFLOW, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, IN(lo), 0,
     "lower corner of the face (equal to hi along exactly one axis)"},
    {K_INFLOW, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, IN(hi), 0,
     "upper corner of the face"},
    {K_INFLOW, "direction", T_DIR, U_NONE, REQ, NULL, 0, 0, 0, NULL, IN(axis), IN(sign),
     "flow direction +x, -x, +y, -y, +z or -z, normal to the face; not a periodic axis"},
    {K_INFLOW, "velocity", T_DBL, U_SPEED, ONEOF, NULL, GT | LE, 0, SCENE_SPEED_MAX, NULL, IN(velocity), 0,
     "inflow speed (give velocity or flow_rate, not both)"},
    {K_INFLOW, "flow_rate", T_DBL, U_FLOW, ONEOF, NULL, GT, 0, 0, NULL, IN(flow_rate), 0,
     "volume flow (2-D: per metre of width; stored in m3/s)"},
    {K_INFLOW, "t_start", T_DBL, U_TIME, OPT, "0", GE | LE, 0, 1e30, NULL, IN(t_start), 0,
     "start of the active interval"},
    {K_INFLOW, "t_end", T_DBL, U_TIME, OPT, "1e30", GT | LE, 0, 1e30, NULL, IN(t_end), 0,
     "end of the active interval (> t_start)"},
    {K_INFLOW, "from", T_PATH, U_NONE, OPT, NULL, 0, 0, 0, NULL, IN(from), 0,
     "interface file of a coarser run (interface_NAME.h5 of an [interface.NAME]), relative to the scene "
     "file's folder: the face replays its recorded flow at this scene's dx (docs/nesting.md); then neither "
     "velocity nor flow_rate, and lo, hi, direction those of the interface. Default: none"},
    {K_INFLOW, "pressure", T_ENUM, U_NONE, OPT, "top", 0, 0, 0, "top|follow", IN(pressure), 0,
     "buffer pressure: top = hydrostatic below the face's own top (zero for a vertical flow); follow = "
     "taken from the fluid in front of the face (a Shepard average over one kernel support of the "
     "buffer particle's mirror point, carried hydrostatically to the particle), so that a face submerged "
     "by backwater stays stable; fluid that enters the buffer is removed and taken off the inflow count. "
     "Not with from"},

    {K_RAIN, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, RA(lo), 0,
     "lower corner of the region where drops appear"},
    {K_RAIN, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, RA(hi), 0,
     "upper corner of the region"},
    {K_RAIN, "intensity", T_DBL, U_RAIN, REQ, NULL, GT | LE, 0, 1e6, NULL, RA(intensity), 0,
     "rainfall rate (stored in m/s)"},
    {K_RAIN, "drop_diameter", T_DBL, U_DROP, OPT, "2", GE | LE, 0.1, 6, NULL, RA(drop_diameter), 0,
     "drop diameter for the terminal velocity (stored in m)"},
    {K_RAIN, "initial_speed", T_ENUM, U_NONE, OPT, "terminal", 0, 0, 0, "zero|terminal", RA(terminal), 0,
     "drops start at rest or at the terminal velocity"},
    {K_RAIN, "t_start", T_DBL, U_TIME, OPT, "0", GE | LE, 0, 1e30, NULL, RA(t_start), 0,
     "start of the active interval"},
    {K_RAIN, "t_end", T_DBL, U_TIME, OPT, "1e30", GT | LE, 0, 1e30, NULL, RA(t_end), 0,
     "end of the active interval (> t_start)"},

    {K_SINK, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SI(lo), 0,
     "lower corner; particles entering the box are removed"},
    {K_SINK, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SI(hi), 0,
     "upper corner"},
    {K_SINK, "level", T_DBL, U_LEN, OPT, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, SI(level), 0,
     "outflow at a prescribed water level (default: none, the whole box removes): only fluid in the box "
     "above this level along the vertical axis is removed, so the water below it stays and a pond "
     "draining into the box is held at the level; between the box's lower and upper corner"},

    {K_GAUGE, "axis", T_ENUM, U_NONE, REQ, NULL, 0, 0, 0, "x|y|z", GA(axis), 0,
     "normal axis of the gauge plane (< dim)"},
    {K_GAUGE, "position", T_DBL, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     GA(position), 0, "plane coordinate along axis (inside the domain)"},
    {K_GAUGE, "lo", T_VEC, U_LEN, OPT, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, GA(lo), 0,
     "lower corner of the plane's extent (default: domain lo)"},
    {K_GAUGE, "hi", T_VEC, U_LEN, OPT, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, GA(hi), 0,
     "upper corner of the plane's extent (default: domain hi)"},

    {K_STREET, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, ST(lo), 0,
     "pavement slab lower corner: upstream end x, far edge y, slab bottom z (street frame)"},
    {K_STREET, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, ST(hi), 0,
     "pavement slab upper corner: downstream end x, curb face y, pavement surface z"},
    {K_STREET, "sl", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.2, NULL, ST(sl), 0,
     "longitudinal slope SL (m/m, falling along +x); tilts gravity, so physics.gravity must not be given"},
    {K_STREET, "sx", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.2, NULL, ST(sx), 0,
     "cross slope Sx (m/m, falling toward the curb, +y); tilts gravity"},
    {K_STREET, "curb_height", T_DBL, U_LEN, OPT, "0.15", GE | LE, 0, SCENE_COORD_MAX, NULL, ST(curb_height),
     0, "curb top above the pavement surface; 0 = no curb"},
    {K_STREET, "curb_width", T_DBL, U_LEN, OPT, "0.15", GT | LE, 0, SCENE_COORD_MAX, NULL, ST(curb_width), 0,
     "curb thickness along y (behind the curb face)"},

    {K_GRATE, "position", T_DBL, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     GR(position), 0, "x of the opening's upstream edge (inside the street, clear of its ends)"},
    {K_GRATE, "length", T_DBL, U_LEN, REQ, NULL, GT | LE, 0, SCENE_COORD_MAX, NULL, GR(length), 0,
     "opening length along the curb (x)"},
    {K_GRATE, "width", T_DBL, U_LEN, REQ, NULL, GT | LE, 0, SCENE_COORD_MAX, NULL, GR(width), 0,
     "opening width across the street (y), from the curb face"},
    {K_GRATE, "frame", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GR(frame), 0,
     "width of the solid frame rim inside the opening (as deep as the bars)"},
    {K_GRATE, "bars", T_ENUM, U_NONE, OPT, "perpendicular", 0, 0, 0, "perpendicular|parallel", GR(bars), 0,
     "bar direction relative to the curb: perpendicular (bars along y, the paper's inlet) or parallel (along "
     "x)"},
    {K_GRATE, "bar_width", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GR(bar_width), 0,
     "bar width; 0 = no bars (an open frame)"},
    {K_GRATE, "bar_depth", T_DBL, U_LEN, OPT, "0.03", GT | LE, 0, SCENE_COORD_MAX, NULL, GR(bar_depth), 0,
     "bar and frame depth below the grate top (<= slab thickness - taper_drop)"},
    {K_GRATE, "bar_spacing", T_DBL, U_LEN, OPT, "0.03", GT | LE, 0, SCENE_COORD_MAX, NULL, GR(bar_spacing), 0,
     "nominal clear spacing between bars; the bar count is the nearest that fits and the gaps are made "
     "equal"},
    {K_GRATE, "shaft_depth", T_DBL, U_LEN, OPT, "0.3", GT | LE, 0, SCENE_COORD_MAX, NULL, GR(shaft_depth), 0,
     "depth of the drop shaft's bottom below the grate top; a sink 3 dx thick lies on the bottom"},
    {K_GRATE, "shaft_outlet", T_ENUM, U_NONE, OPT, "sink", 0, 0, 0, "sink|open", GR(shaft_outlet), 0,
     "shaft bottom: sink (a floor with a sink 3 dx thick on it, a free outfall) or open (no floor: the "
     "shaft ends at its depth into what the scene puts there, e.g. a downstream channel)"},
    {K_GRATE, "blockage", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.95, NULL, GR(blockage), 0,
     "fraction of the open area covered by thin plates (2 mm) placed at random from scene.seed; 0 = none"},
    {K_GRATE, "plate_size", T_DBL, U_LEN, OPT, "0.04", GT | LE, 0, SCENE_COORD_MAX, NULL, GR(plate_size), 0,
     "side of the square blockage plates (the last plate is shortened to meet the fraction exactly)"},
    {K_GRATE, "taper_length", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GR(taper_length), 0,
     "length (along y) of the inclined entrance in front of the opening; 0 = none"},
    {K_GRATE, "taper_drop", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GR(taper_drop), 0,
     "drop of the inclined entrance; the grate top is lowered by it (a depressed inlet)"},
    {K_GRATE, "strip_height", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GR(strip_height), 0,
     "height of the raised pavement strips on both sides of the opening along the curb; 0 = none"},
    {K_GRATE, "strip_length", T_DBL, U_LEN, OPT, "0.2", GT | LE, 0, SCENE_COORD_MAX, NULL, GR(strip_length),
     0, "length (along x) of each raised strip; their width is the opening's"},
    {K_GRATE, "steady_from", T_DBL, U_TIME, OPT, "0", GE | LE, 0, 1e7, NULL, GR(steady_from), 0,
     "start of the window over which the steady capture efficiency is averaged; 0 = t_end / 2"},
    {K_GRATE, "map_margin", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GR(map_margin), 0,
     "margin around the opening covered by the ponding map (clipped to the street); 0 = the opening's width"},
    {K_GRATE, "type", T_ENUM, U_NONE, OPT, "custom", 0, 0, 0, GRATE_TYPE_NAMES, GR(type), 0,
     "custom = the bars of bars, bar_width, bar_spacing and bar_depth; otherwise a standard grate of "
     "HEC-22's "
     "Chart 9B laid out on length x width (docs/inlets.md: each dimension and its source), whose type sets "
     "those four keys (another value given is refused) and which is refused where dx leaves its gaps under 4 "
     "dx"},

    {K_GUTTER, "position", T_DBL, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL,
     GU(position), 0,
     "x of the inflow face on the street; the flow enters along +x; the face's buffer (2 h + dx upstream) "
     "and the fill lie on the street"},
    {K_GUTTER, "flow", T_DBL, U_FLOW, OPT, "0", GE | LE, 0, 6e7, NULL, GU(flow), 0,
     "gutter flow Q (give flow or spread, not both); 0 = from spread by HEC-22 eq. 4-2"},
    {K_GUTTER, "spread", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GU(spread), 0,
     "spread T, the flow's width from the curb face (give flow or spread, not both); 0 = from flow by eq. "
     "4-2"},
    {K_GUTTER, "n", T_DBL, U_NONE, OPT, "0.016", GT | LE, 0, 0.1, NULL, GU(n), 0,
     "Manning's n of eq. 4-2 (HEC-22 Table 4-1: 0.016 rough asphalt, 0.013 smooth); the walls' own "
     "roughness is wall.ks"},
    {K_GUTTER, "sx", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.2, NULL, GU(sx), 0,
     "cross slope Sx of the section (depth at the curb d = T Sx); 0 = the street's"},
    {K_GUTTER, "sl", T_DBL, U_NONE, OPT, "0", GE | LE, 0, 0.2, NULL, GU(sl), 0,
     "longitudinal slope SL of eq. 4-2; 0 = the street's (another value makes a flow the street does not "
     "carry uniformly)"},
    {K_GUTTER, "profile", T_ENUM, U_NONE, OPT, "uniform", 0, 0, 0, "uniform|manning|log_law", GU(profile), 0,
     "velocity over the section, scaled to deliver Q exactly: uniform = one speed, HEC-22's V = Q / A; "
     "manning = a column of depth h at (1/n) h^(2/3) SL^(1/2), uniform over its depth; log_law = those "
     "columns with the log law of wall.ks over their depth"},
    {K_GUTTER, "fill", T_DBL, U_LEN, OPT, "0", GE | LE, 0, SCENE_COORD_MAX, NULL, GU(fill), 0,
     "length of street downstream of the face holding the section at t = 0 (fluid blocks at the slots' "
     "speeds, hydrostatic); 0 = the street starts dry"},
    {K_GUTTER, "t_start", T_DBL, U_TIME, OPT, "0", GE | LE, 0, 1e30, NULL, GU(t_start), 0,
     "start of the active interval"},
    {K_GUTTER, "t_end", T_DBL, U_TIME, OPT, "1e30", GT | LE, 0, 1e30, NULL, GU(t_end), 0,
     "end of the active interval (> t_start)"},

    {K_PROBE, "kind", T_ENUM, U_NONE, REQ, NULL, 0, 0, 0, "level|pressure|velocity", PR(kind), 0,
     "what the probe measures, from the kernel sums (h, support 2h) of the fluid particles and their wall "
     "images near the point: level = the depth of water above the point, where the colour (the kernel sum "
     "of the particles' volumes, 1 in the water) falls below 0.5 going up the vertical (m, column "
     "level_NAME); pressure = the Shepard-normalised kernel interpolation of the pressure (Pa, p_NAME; 0 "
     "with no water within 2h); velocity = the same of the velocity (m/s, vx_NAME, vy_NAME and in 3-D "
     "vz_NAME; nan with no water within 2h)"},
    {K_PROBE, "point", T_VEC, U_LEN, REQ, NULL, 0, 0, 0, NULL, PR(point), 0,
     "where the probe measures (inside the domain; on or near a wall is fine); level: the floor point "
     "under the water, the depth being measured from its height"},

    {K_INTERFACE, "lo", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, IF(lo), 0,
     "lower corner of the interface rectangle (equal to hi along exactly one axis, the plane's normal), "
     "as an inflow face"},
    {K_INTERFACE, "hi", T_VEC, U_LEN, REQ, NULL, GE | LE, -SCENE_COORD_MAX, SCENE_COORD_MAX, NULL, IF(hi), 0,
     "upper corner of the interface rectangle (inside the domain)"},
    {K_INTERFACE, "direction", T_DIR, U_NONE, REQ, NULL, 0, 0, 0, NULL, IF(axis), IF(sign),
     "the direction of the flow to record (+x, -x, +y, -y, +z or -z, normal to the rectangle); "
     "crossings against it are recorded as backward and the replay subtracts their mass"},
    {K_INTERFACE, "interval", T_DBL, U_TIME, OPT, "0.1", GT | LE, 0, 1e30, NULL, IF(interval), 0,
     "recording interval: the replaying run delivers the mass recorded through each patch of its face "
     "over each interval, at the interval's mean velocity"},
};
const int scene_nkeys = (int)(sizeof scene_keys / sizeof scene_keys[0]);

static const char *const AXIS_NAMES[3] = {"x", "y", "z"};
const char *scene_axis_name(int a) { return a >= 0 && a < 3 ? AXIS_NAMES[a] : "?"; }
const char *const scene_face_name[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};

/* First table index and count of the keys of section kind s. */
void scene_sec_keys(int s, int *first, int *n)
{
    *first = -1;
    *n = 0;
    for (int i = 0; i < scene_nkeys; i++)
        if (scene_keys[i].sec == s) {
            if (*first < 0) *first = i;
            (*n)++;
        }
}

int scene_find_key(int s, const char *name)
{
    int f, n;
    scene_sec_keys(s, &f, &n);
    for (int j = 0; j < n; j++)
        if (strcmp(scene_keys[f + j].name, name) == 0) return j;
    return -1;
}

/* ---------------------------------------------------------------- enum names */

int scene_streq_ci(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b)) return 0;
    return *a == *b;
}

/* Index of `v` among the '|' separated `names` (case-insensitive), or -1. */
int scene_enum_index(const char *names, const char *v)
{
    int i = 0;
    const char *p = names;
    while (*p) {
        const char *q = strchr(p, '|');
        size_t n = q ? (size_t)(q - p) : strlen(p);
        char buf[64];
        snprintf(buf, sizeof buf, "%.*s", (int)n, p);
        if (scene_streq_ci(buf, v)) return i;
        i++;
        if (!q) break;
        p = q + 1;
    }
    return -1;
}

const char *scene_enum_name(const char *names, int idx, char *buf, size_t n)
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
void scene_enum_list(const char *names, char *buf, size_t n)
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

int scene_edit_distance(const char *a, const char *b)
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

/* Text of the allowed range, in the default unit. */
void scene_range_text(const struct scene_key *k, char *buf, size_t n)
{
    const char *un = k->unit ? scene_units[k->unit][0].name : NULL;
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
