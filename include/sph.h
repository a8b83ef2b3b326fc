#ifndef ISPH_SPH_H
#define ISPH_SPH_H
/* The SPH equations of the paper, section 2.1: continuity (eq. 5), momentum (eq. 1)
 * with the viscous (eq. 2) and sub-particle turbulent (eq. 3) terms, Smagorinsky eddy
 * viscosity (eq. 4), Tait equation of state, optional delta-SPH density diffusion. */
#include "cells.h"
#include "kernel.h"
#include "particles.h"

struct sph_params {
    int dim;
    double rho0;       /* reference density (kg/m^3) */
    double c0;         /* numerical speed of sound (m/s) */
    double gamma;      /* Tait exponent */
    double B;          /* Tait stiffness rho0 c0^2 / gamma (Pa) */
    double nu;         /* molecular kinematic viscosity (m^2/s) */
    int visc_form;     /* enum visc_form (scene.h) */
    int eddy;          /* 1: Smagorinsky eddy viscosity on */
    double ls2;        /* (Cs Delta)^2, Delta = delta_factor h (m^2) */
    int mixing;        /* 1: length from s->lmix (mixing_length model) instead of ls2 */
    int diffusion;     /* 1: delta-SPH on */
    double delta_hc0;  /* delta h c0 (m^2/s) */
    int delta_hydro;   /* 1: delta-SPH's difference less its hydrostatic part (Fourtakas et al. 2019) */
    double drho_h[3];  /* rho0 g / c0^2 (kg/m^4): the hydrostatic density gradient */
    double eta2;       /* 0.01 h^2 (m^2): keeps the viscous terms finite at r -> 0 */
    double av;         /* Monaghan artificial viscosity alpha h c0 (m^2/s); 0 = off */
    int wall_pull;     /* 0: the pressure term of a pair with a wall image is not below 0 */
    double gravity[3]; /* (m/s^2) */
};

/* Tait equation of state p = B((rho/rho0)^gamma - 1) (Pa). */
double sph_pressure(const struct sph_params *p, double rho);
/* Inverse of the Tait equation (kg/m^3). */
double sph_density(const struct sph_params *p, double pres);

/* Pass 1 over the owned particles: density rate (eq. 5, plus delta-SPH), velocity
 * gradient -> eddy viscosity nut (eq. 4) and the tangential divergence divt used by
 * eq. 10 (with the wall normal in s->wnorm). */
void sph_pass_density(const struct sph_params *p, const struct kern *k, struct part_store *s,
                      const struct nlist *l);
/* Pass 2: acceleration (eq. 1) of the owned particles, gravity included. Needs nut of
 * the ghosts refreshed after pass 1. */
void sph_pass_force(const struct sph_params *p, const struct kern *k, struct part_store *s,
                    const struct nlist *l);
/* Floating-point operations per neighbour-list entry of one step: the kernel factor of the
 * list build and the two passes' pair loops (how they are counted: sph.c). */
double sph_flop_per_pair(const struct sph_params *p);

#endif
