#ifndef ISPH_WALL_H
#define ISPH_WALL_H
/* Solid walls seen by the particles through the boundary points (paper section 2.2-2.3):
 *  - nearest wall of every particle (distance, normal) by link cells;
 *  - wall images: each particle within 2h of a surface is mirrored across the surface's
 *    local tangent plane, so the kernel sums near a wall are complete (the image-particle
 *    method the paper cites, ref. 9) and carry the wall condition (no-slip or slip);
 *  - the near-wall treatment of eq. 7-10 with the log-law wall shear;
 *  - a last guard that no particle ends a step inside a solid. */
#include "boundary.h"
#include "cells.h"
#include "kernel.h"
#include "particles.h"
#include "sph.h"
#include "wall_law.h"

struct wall_params {
    int mode;        /* enum wall_mode (scene.h) */
    double support;  /* kernel support 2h (m): reach of the wall search */
    double hb;       /* near-wall layer h_b (m), eq. 7 */
    double layer;    /* thickness of fluid one near-wall particle stands for (m), eq. 9 */
    double dmin;     /* closest approach allowed to a wall (m) */
    double ysample;  /* height above the wall where eq. 9 reads the speed (m); 0 = at the particle */
    double gdir[3];  /* unit gravity direction (0 if none): ceilings release the normal velocity */
    int film_eq10;   /* 1: eq. 10 and eq. 5 unchanged for one-particle films (wall.film = eq10) */
    int layer_floor; /* 1: density within h_b of a wall not below rho0 (wall.layer_tension = off) */
    /* 1 if x (m) lies inside a solid of the scene (sim_inside_solid); NULL: the boundary
     * points alone decide whether an image stands in a solid (wall_images) */
    int (*in_solid)(const void *ctx, const double x[3]);
    /* 1 if x lies inside a box, cylinder or plane's half-space of the scene: a cheap test
     * that may miss a mesh's inside but never answers 1 outside every solid; NULL: none */
    int (*in_primitive)(const void *ctx, const double x[3]);
    const void *in_solid_ctx; /* passed to both */
};

/* Counters of one step. */
struct wall_stats {
    long near_wall;    /* owned fluid particles with 0 < distance < h_b */
    long clamped;      /* particles pushed out by the guard */
    long penetrations; /* particles inside a solid after the guard (must stay 0) */
};

/* Each particle's per-surface hits (bnd_nearest_per_surface) where the guard left it, kept by
 * position: wall_images, at the same positions against the same points and radius after the
 * particles migrated and were sorted, reads them instead of querying again (the same
 * position, point set and radius give the same answer: bnd_points.stamp). */
struct wall_hit_memo {
    uint64_t stamp;      /* bnd_points.stamp of the queries; 0: none kept */
    double rmax;         /* their radius (m) */
    size_t n, cap;       /* positions kept */
    double *pos;         /* 3 per position (m) */
    uint32_t *first;     /* n + 1: position e's points are idx[first[e] .. first[e + 1]) */
    int32_t *idx;        /* boundary point indices, nearest first */
    size_t cap_idx;
    uint32_t *slot;      /* open addressing by position: entry + 1, 0 empty */
    size_t nslot;        /* a power of 2, more than twice the positions */
};

/* How each wall image's velocities follow its source's: v' = R v + c. The image's `vel`
 * (continuity, pressure) is always the mirror image, so that a wall adds no spurious
 * divergence; its `vvis` (viscous terms, velocity gradient) is the mirror for slip walls
 * and the antisymmetric 2 v_wall - v for no-slip walls (as Adami et al. 2012 do). */
struct wall_image_map {
    size_t n, cap;
    size_t *ghost; /* entry index of the image */
    double *R;     /* 9 per image, row-major: vel */
    double *c;     /* 3 per image (m/s): vel */
    /* vvis: the map of vel for slip walls (not stored); for no-slip walls R = -I after an
     * odd number of reflections and I after an even one, so only c is stored, and the
     * parity */
    int no_slip;  /* 1: cv and odd are in use */
    double *cv;   /* 3 per image (m/s): vvis, no-slip walls */
    uint8_t *odd; /* 1 per image: reflected through an odd number of planes, no-slip walls */
    struct wall_hit_memo memo; /* wall_guard_images's hits, read by wall_images */
};
/* Bytes held by the map. */
size_t wall_image_map_bytes(const struct wall_image_map *map);
void wall_image_map_free(struct wall_image_map *map);

/* Nearest wall of every owned particle into s->wdist, s->wnorm (1e30 and 0 if none within 2h). */
void wall_find(const struct wall_params *w, const struct bnd_points *bp, struct part_store *s);
/* The same for particle a alone. */
void wall_find_one(const struct wall_params *w, const struct bnd_points *bp, struct part_store *s, size_t a);
/* Append wall images of the owned particles (and existing ghosts) as GK_WALL ghosts. */
void wall_images(const struct wall_params *w, const struct sph_params *sp, const struct bnd_points *bp,
                 struct part_store *s, struct wall_image_map *map);
/* Set the images' velocities from their sources' current velocities. */
void wall_images_refresh(const struct wall_image_map *map, struct part_store *s);
/* Velocity of the flow at the height ysample above the wall, under every near-wall particle's
 * foot point (Shepard interpolation over fluid entries, wall images excluded), into s->usamp.
 * Needs the cells of the current positions (owned and ghosts). */
void wall_sample_velocity(const struct wall_params *w, const struct kern *k, const struct cells *c,
                          struct part_store *s);
/* Thickness of fluid each near-wall particle stands for, from the near-wall particles
 * around it: sum_b V_b W_{d-1}(tangential distance), a (d-1)-dimensional kernel sum, so
 * that the wall shear of a patch of wall is shared by however many particles sit on it
 * (a single layer of spacing dx gives dx). Into s->wlay. */
void wall_layer_thickness(const struct wall_params *w, const struct kern *k, struct part_store *s,
                          const struct nlist *l);
/* Velocity update of owned fluid particle a over dt: eq. 8 (tangential, with the wall
 * shear T_B of eq. 9) and eq. 10 (normal) if it is within h_b of a wall in wall-law mode,
 * otherwise v += dt a. Returns 1 if the near-wall treatment was applied. */
int wall_update_velocity(const struct wall_params *w, const struct wall_law *law, struct part_store *s,
                         size_t a, double dt);
/* 1 if owned fluid particle a may not go into tension (its density is not let below rho0
 * by the continuity update): a film one particle thick (s->film, unless wall.film = eq10)
 * or, with wall.layer_tension = off, any particle within h_b of a wall. */
int wall_no_tension(const struct wall_params *w, const struct part_store *s, size_t a);
/* After the drift: refresh s->wdist/wnorm at the new positions, push a particle closer
 * than dmin out to 2 dmin - dist (its intrusion reflected about dmin; the velocity into the
 * wall removed) and count what happened. */
void wall_guard(const struct wall_params *w, const struct bnd_points *bp, struct part_store *s,
                struct wall_stats *st);
/* wall_guard, keeping each fluid particle's per-surface hits at its final position in
 * map->memo for the next wall_images with map. */
void wall_guard_images(const struct wall_params *w, const struct bnd_points *bp, struct part_store *s,
                       struct wall_stats *st, struct wall_image_map *map);

#endif
